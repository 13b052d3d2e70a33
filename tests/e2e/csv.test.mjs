// The exported CSV equals the CLI's CSV byte for byte for the same parameters.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { execFileSync } from 'node:child_process';
import { mkdtempSync, readFileSync, rmSync, existsSync } from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { launch, openPage, download, query, text, T_RUN } from './helpers.mjs';

const CLI = process.env.IMPEDANCE_CLI || path.resolve('target/release/impedance-lab');

let browser;
let tmp;
before(async () => {
  browser = await launch();
  tmp = mkdtempSync(path.join(os.tmpdir(), 'impedance-csv-'));
});
after(async () => {
  await browser?.close();
  if (tmp) rmSync(tmp, { recursive: true, force: true });
});

function cliCsv(scenario, sets, terms = false) {
  assert.ok(existsSync(CLI), `the CLI binary ${CLI} exists (cargo build --release -p impedance-lab)`);
  const file = path.join(tmp, `${scenario}-${sets.length}${terms ? '-terms' : ''}.csv`);
  const args = ['run', '--scenario', scenario];
  for (const [k, v] of sets) args.push('--set', `${k}=${v}`);
  args.push('--csv', file);
  if (terms) args.push('--terms');
  execFileSync(CLI, args, { stdio: ['ignore', 'ignore', 'inherit'] });
  return readFileSync(file);
}

function firstDifference(a, b) {
  const la = a.toString('utf8').split('\n');
  const lb = b.toString('utf8').split('\n');
  for (let i = 0; i < Math.max(la.length, lb.length); i++) {
    if (la[i] !== lb[i]) return `line ${i + 1}:\n  page: ${la[i]}\n  cli:  ${lb[i]}`;
  }
  return `(same lines; ${a.length} vs ${b.length} bytes)`;
}

const CASES = [
  ['paper-1', []],
  ['paper-3', [['controller.gamma', '40'], ['impedance.stiffness', '[300,300]'], ['wall.stiffness', '2000']]],
  ['paper-4', [['controller.adaptation_gain', '2.5'], ['controller.torque_limit', '50']]],
];

for (const [scenario, sets] of CASES) {
  const label = sets.length ? `${scenario} with ${sets.map(([k, v]) => `${k}=${v}`).join(' ')}` : `${scenario} defaults`;
  test(`the page's CSV equals the CLI's: ${label}`, { timeout: 3 * T_RUN }, async () => {
    const expected = cliCsv(scenario, sets);
    const { page, context } = await openPage(browser, query([['scenario', scenario], ...sets]));
    try {
      assert.equal(await text(page, '#error'), '', 'no simulation error');
      assert.equal(await page.locator('#messages > *').count(), 0, 'no message about the query');
      const got = await download(page, '#export-csv');
      assert.equal(got.name, 'impedance-lab.csv');
      assert.ok(got.bytes.equals(expected), `CSV differs from the CLI's at ${firstDifference(got.bytes, expected)}`);
    } finally {
      await context.close();
    }
  });
}

test("the page's CSV with the terms of (47) equals the CLI's run --csv F --terms", { timeout: 3 * T_RUN }, async () => {
  const sets = [['controller.rho', '0'], ['controller.force_map', 'inverse']];
  const expected = cliCsv('paper-3', sets, true);
  const { page, context } = await openPage(browser, query([['scenario', 'paper-3'], ...sets]));
  try {
    const got = await download(page, '#export-csv-terms');
    assert.equal(got.name, 'impedance-lab-terms.csv');
    assert.ok(got.bytes.equals(expected), `CSV differs from the CLI's at ${firstDifference(got.bytes, expected)}`);
  } finally {
    await context.close();
  }
});
