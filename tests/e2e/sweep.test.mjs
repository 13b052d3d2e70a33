// The Sweep panel: a map's cells arrive and are drawn as they come, they equal `impedance-lab
// sweep`'s rows byte for byte, a click on a cell loads its setup into the main view, Cancel stops
// the workers, Monte Carlo draws its arms and an envelope equal to the CLI's, the URL round-trips
// the sweep, hostile sweep fields are reported, and without its workers the page computes the
// cells itself. The 20 x 20 map at dt = 1e-3 is timed from the click to the last cell and
// reported in tests/e2e/out/sweep.json (never asserted: speed belongs to benchmarks).
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { execFileSync } from 'node:child_process';
import { mkdtempSync, readFileSync, rmSync, existsSync, writeFileSync } from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import {
  launch, openPage, waitIdle, shot, download, text, numberValue, sameNumber, setSlider, pageUrl, OUT_DIR, T_RUN,
} from './helpers.mjs';

const CLI = process.env.IMPEDANCE_CLI || path.resolve('target/release/impedance-lab');

let browser;
let tmp;
before(async () => {
  browser = await launch();
  tmp = mkdtempSync(path.join(os.tmpdir(), 'impedance-sweep-'));
});
after(async () => {
  await browser?.close();
  if (tmp) rmSync(tmp, { recursive: true, force: true });
});

const pause = (ms) => new Promise((r) => setTimeout(r, ms));

/** `impedance-lab sweep ARGS --out FILE` (plus `--envelope` when asked); returns the files' text. */
function cliSweep(args, { envelope = false } = {}) {
  assert.ok(existsSync(CLI), `the CLI binary ${CLI} exists (cargo build --release -p impedance-lab)`);
  const out = path.join(tmp, `sweep-${Math.random().toString(36).slice(2)}.csv`);
  const env = out.replace(/\.csv$/, '-envelope.csv');
  const all = ['sweep', ...args, '--out', out, ...(envelope ? ['--envelope', env, '--envelope-png', env + '.png'] : [])];
  execFileSync(CLI, all, { stdio: ['ignore', 'ignore', 'inherit'] });
  return { rows: readFileSync(out, 'utf8'), envelope: envelope ? readFileSync(env, 'utf8') : null };
}

/** The fields of one CSV line (RFC 4180 quotes). */
function fields(line) {
  const out = [''];
  let quoted = false;
  for (let i = 0; i < line.length; i++) {
    const c = line[i];
    if (c === '"' && quoted && line[i + 1] === '"') {
      out[out.length - 1] += '"';
      i++;
    } else if (c === '"') quoted = !quoted;
    else if (c === ',' && !quoted) out.push('');
    else out[out.length - 1] += c;
  }
  return out;
}

/** A sweep CSV as { header, rows: [{ name: text }] }. */
function table(csv) {
  const lines = csv.trim().split('\n');
  const header = lines[0].split(',');
  const rows = lines.slice(1).map((l) => Object.fromEntries(fields(l).map((v, k) => [header[k], v])));
  return { header, rows };
}

function firstDifference(a, b) {
  const la = a.split('\n');
  const lb = b.split('\n');
  for (let i = 0; i < Math.max(la.length, lb.length); i++) {
    if (la[i] !== lb[i]) return `line ${i + 1}:\n  page: ${la[i]}\n  cli:  ${lb[i]}`;
  }
  return '(same lines)';
}

const sweepState = (page) => page.evaluate(() => ({ ...window.__impedanceLab.sweep }));

/** Opens the Sweep panel (when the URL did not) and clicks Run. */
async function start(page) {
  const open = await page.evaluate(() => document.querySelector('#sweep-panel').open);
  if (!open) await page.click('#sweep-panel > summary');
  await page.locator('#sweep-start').scrollIntoViewIfNeeded();
  await page.click('#sweep-start');
}

/** Waits until the sweep has finished and its canvases show every cell. */
async function waitDrawn(page, timeout = 5 * T_RUN) {
  await page.waitForFunction(
    () => {
      const s = window.__impedanceLab.sweep;
      return s.state === 'failed' || (s.state === 'done' && s.drawnMs !== null);
    },
    null,
    { timeout },
  );
  const s = await sweepState(page);
  assert.equal(s.state, 'done', `the sweep finished: ${s.message}`);
  return s;
}

/** Sets a number box like a user (value, then change). */
async function setBox(page, sel, value) {
  await page.evaluate(
    ([s, v]) => {
      const el = document.querySelector(s);
      if (!el) throw new Error('no box ' + s);
      el.value = String(v);
      el.dispatchEvent(new Event('input', { bubbles: true }));
      el.dispatchEvent(new Event('change', { bubbles: true }));
    },
    [sel, value],
  );
}

/** The viewport point of the middle of a map cell (i across, j up), from the published frame. */
async function cellPoint(page, i, j, fx = 0.5, fy = 0.5) {
  const s = await sweepState(page);
  const box = await page.locator('canvas[data-sweep-plot="map"]').boundingBox();
  const { left, top, width, height } = s.frame;
  const w = width / s.shape.nx;
  const h = height / s.shape.ny;
  return { x: box.x + left + (i + fx) * w, y: box.y + top + height - (j + fy) * h, box };
}

/** The RGB of the map canvas at a viewport point. */
async function pixelAt(page, x, y) {
  return page.evaluate(
    ([px, py]) => {
      const c = document.querySelector('canvas[data-sweep-plot="map"]');
      const r = c.getBoundingClientRect();
      const k = c.width / r.width;
      const d = c.getContext('2d').getImageData(Math.floor((px - r.left) * k), Math.floor((py - r.top) * k), 1, 1).data;
      return [d[0], d[1], d[2]];
    },
    [x, y],
  );
}

/** The share of a canvas's pixels that are not white. */
function inked(page, sel) {
  return page.evaluate((s) => {
    const c = document.querySelector(s);
    const d = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
    let n = 0;
    for (let i = 0; i < d.length; i += 4) if (d[i] < 250 || d[i + 1] < 250 || d[i + 2] < 250) n++;
    return n / (d.length / 4);
  }, sel);
}

const SMALL = [
  ['scenario', 'paper-1'],
  ['sim.dt', '0.001'],
  ['sim.duration', '1'],
  ['sweep.mode', 'grid'],
  ['sweep.x', 'controller.alpha:log:50:1000:4'],
  ['sweep.y', 'controller.gamma:20:200:3'],
  ['sweep.metric', 'torque_peak_nm_1'],
];
const SMALL_CLI = [
  '--scenario', 'paper-1', '--set', 'sim.dt=0.001', '--set', 'sim.duration=1',
  '--grid', 'controller.alpha=log:50:1000:4', '--grid', 'controller.gamma=20:200:3',
];
const q = (pairs) => '?' + pairs.map(([k, v]) => `${k}=${encodeURIComponent(v)}`).join('&');

test('a map: its cells equal the CLI\'s rows, the heatmap shows them, and a click loads a cell into the main view', { timeout: 5 * T_RUN }, async () => {
  const { page, context, log } = await openPage(browser, q(SMALL));
  try {
    assert.equal(await page.locator('#messages > *').count(), 0, 'no message about the URL');
    assert.equal(await page.evaluate(() => document.querySelector('#sweep-panel').open), true, 'the URL opens the panel');
    assert.equal(await page.inputValue('#sweep-x-path'), 'controller.alpha');
    assert.equal(await page.inputValue('#sweep-x-count'), '4');
    assert.equal(await page.isChecked('#sweep-x-log'), true);
    assert.equal(await page.inputValue('#sweep-y-path'), 'controller.gamma');
    assert.equal(await page.isChecked('#sweep-y-log'), false);
    assert.match(await text(page, '#sweep-plan'), /^12 runs of the setup in force/);
    assert.equal((await sweepState(page)).state, 'idle');

    await start(page);
    const s = await waitDrawn(page);
    assert.equal(s.mode, 'grid');
    assert.deepEqual([s.done, s.total, s.shape], [12, 12, { nx: 4, ny: 3 }]);
    assert.ok(s.workers >= 1, `Web Workers computed it (${s.workers})`);
    assert.equal(s.drawnCells[s.drawnCells.length - 1], 12, 'the last draw shows every cell');
    assert.match(await text(page, '#sweep-status'), /^Done: 12 cells in [0-9.]+ s/);

    // Every cell is the CLI's row, byte for byte; the export is the same text.
    const csv = await page.evaluate(() => window.__impedanceLab.sweep.csv());
    const cli = cliSweep(SMALL_CLI).rows;
    assert.ok(csv === cli, `the page's rows differ from the CLI's at ${firstDifference(csv, cli)}`);
    const exported = await download(page, '#sweep-export-csv');
    assert.equal(exported.name, 'impedance-lab-sweep.csv');
    assert.equal(exported.bytes.toString('utf8'), cli, 'Export CSV writes the same rows');

    // The heatmap: the cell of the least value has viridis' low end, the greatest its high end
    // (sampled away from the cell's printed value and the base setup's frame).
    const { rows } = table(cli);
    const values = rows.map((r) => (r.error === '' ? Number(r.torque_peak_nm_1) : NaN));
    const good = values.filter(Number.isFinite);
    assert.ok(good.length >= 2, `cells with a value: ${values}`);
    const lo = values.indexOf(Math.min(...good));
    const hi = values.indexOf(Math.max(...good));
    const at = async (k) => {
      const p = await cellPoint(page, Math.floor(k / 3), k % 3, 0.12, 0.12);
      return pixelAt(page, p.x, p.y);
    };
    assert.ok(lo !== hi, `the torque peaks differ: ${values}`);
    assert.deepEqual(await at(lo), [68, 1, 84], `cell ${lo}, the least torque peak, is dark purple`);
    assert.deepEqual(await at(hi), [253, 231, 37], `cell ${hi}, the greatest, is yellow`);
    const failed = values.findIndex((v) => !Number.isFinite(v));
    if (failed >= 0) assert.deepEqual(await at(failed), [232, 232, 232], `cell ${failed}, a failed run, is light grey`);

    // A click on cell (2, 1): run index 2 * 3 + 1 = 7.
    const cell = rows[7];
    assert.equal(cell.index, '7');
    const p = await cellPoint(page, 2, 1, 0.3, 0.7);
    const before = await page.evaluate(() => window.__impedanceLab.runs);
    await page.mouse.click(p.x, p.y);
    await page.waitForFunction((b) => window.__impedanceLab.runs > b, before, { timeout: T_RUN });
    await waitIdle(page);
    const after = await sweepState(page);
    assert.equal(after.selected, 7, 'the clicked cell is the one loaded');
    for (const key of ['controller.alpha', 'controller.gamma']) {
      const shown = await page.evaluate((k) => window.__impedanceLab.shownParam(k), key);
      assert.ok(sameNumber(shown, cell[key]), `the run on screen has ${key} = ${cell[key]} (${shown})`);
      assert.ok(sameNumber(await numberValue(page, key), cell[key]), `the ${key} box shows ${cell[key]}`);
    }
    assert.equal(await page.evaluate(() => window.__impedanceLab.exact), true, 'the exact run of the cell');
    const maxError = await page.evaluate(() => document.querySelector('#metrics tbody tr td').textContent.trim());
    assert.equal(maxError, Number(cell.max_error_mm_1).toFixed(2), 'the run on screen has the cell\'s max |e1|');
    assert.match(await text(page, '#sweep-readout'), /^Under the pointer: controller\.alpha = .*Click to load it\.$/);
    await page.mouse.move(5, 5);
    await page.waitForFunction(() => /^On screen below: controller\.alpha = /.test(document.querySelector('#sweep-readout').textContent), null, { timeout: 10_000 });
    assert.ok(new URL(page.url()).searchParams.get('controller.alpha'), 'the URL has the cell\'s alpha');
    assert.equal(new URL(page.url()).searchParams.get('sweep.x'), 'controller.alpha:log:50:1000:4', 'and still the sweep');
    assert.equal(await text(page, '#error'), '', 'no simulation error');
    assert.deepEqual(log.pageErrors, [], 'no page error');
    assert.deepEqual(log.consoleErrors, [], 'no console error');
  } finally {
    await context.close();
  }
});

test('the 20 x 20 map at dt = 1e-3: drawn as its cells arrive, every cell the CLI\'s, timed (reported, not asserted)', { timeout: 8 * T_RUN }, async () => {
  const load = [os.loadavg()];
  const { page, context, log } = await openPage(browser, '?scenario=paper-1&sim.dt=0.001', { viewport: { width: 1600, height: 1000 } });
  try {
    await waitIdle(page);
    const plan = await text(page, '#sweep-plan');
    assert.match(plan, /^400 runs of the setup in force, each 5 s at sim.dt = 1 ms/, 'the default map is 20 x 20');
    await start(page);
    const s = await waitDrawn(page);
    load.push(os.loadavg());
    assert.deepEqual([s.done, s.total, s.shape], [400, 400, { nx: 20, ny: 20 }]);
    assert.ok(s.drawnCells.some((n) => n > 0 && n < 400), `drawn while cells arrived: ${s.drawnCells.slice(0, 20)}`);
    assert.ok(s.drawnCells.every((n, k) => k === 0 || n >= s.drawnCells[k - 1]), 'each draw shows at least the cells of the one before');
    assert.equal(s.drawnCells[s.drawnCells.length - 1], 400);
    const csv = await page.evaluate(() => window.__impedanceLab.sweep.csv());
    const cli = cliSweep([
      '--scenario', 'paper-1', '--set', 'sim.dt=0.001',
      '--grid', 'controller.alpha=log:25:2500:20', '--grid', 'controller.gamma=log:10:1000:20',
    ]).rows;
    assert.ok(csv === cli, `the page's 400 rows differ from the CLI's at ${firstDifference(csv, cli)}`);
    const { rows } = table(cli);
    assert.equal(s.failed, rows.filter((r) => r.error !== '').length, 'the failed count is the CLI\'s');
    // The base setup (alpha 250, gamma 100) is framed in black: the frame's left edge lies
    // between cells 9 and 10 across (250 sits at 9.5 on a log axis of 20 values from 25 to 2500).
    const hc = await page.evaluate(() => navigator.hardwareConcurrency);
    const report = {
      grid: '20x20',
      scenario: 'paper-1',
      dt: 1e-3,
      cells: s.total,
      failed: s.failed,
      workers: s.workers,
      hardware_concurrency: hc,
      first_click_to_last_cell_ms: s.ms,
      first_click_to_drawn_ms: s.drawnMs,
      draws: s.drawnCells.length,
      load_before: load[0],
      load_after: load[1],
    };
    writeFileSync(path.join(OUT_DIR, 'sweep.json'), JSON.stringify(report, null, 2) + '\n');
    console.log(`sweep: 20x20 at dt = 1e-3 on ${s.workers} workers: ${s.ms.toFixed(0)} ms from the click to the last cell, ${s.drawnMs.toFixed(0)} ms to drawn (load ${load[0].map((x) => x.toFixed(2)).join(' ')})`);
    await shot(page, 'sweep-map-1600x1000');
    assert.deepEqual(log.pageErrors, [], 'no page error');
  } finally {
    await context.close();
  }
});

test('Cancel stops the workers: no cell arrives after it, and a new sweep runs', { timeout: 5 * T_RUN }, async () => {
  // paper-1 at its own step (dt = 1e-4): each cell is a 50,000-step run, the 400 take many seconds.
  const { page, context, log } = await openPage(browser, '?scenario=paper-1');
  try {
    await start(page);
    await page.waitForFunction(() => window.__impedanceLab.sweep.done >= 2, null, { timeout: T_RUN });
    await page.click('#sweep-cancel');
    const s = await sweepState(page);
    assert.equal(s.state, 'cancelled');
    assert.equal(s.workers, 0, 'the workers are terminated');
    assert.ok(s.done < s.total, `cancelled before the end (${s.done} of ${s.total})`);
    assert.ok(s.ms > 0, 'the time to the cancel');
    // A running worker would deliver a cell every few tens of ms: wait for a few hundred of them.
    await pause(1500);
    const later = await sweepState(page);
    assert.equal(later.done, s.done, 'no cell arrived after the cancel');
    assert.match(await text(page, '#sweep-status'), /^Cancelled after \d+ of 400 cells/);
    assert.equal(await page.isDisabled('#sweep-cancel'), true);
    assert.equal(await page.isDisabled('#sweep-export-csv'), true, 'no export of a partial sweep');
    assert.equal(await page.evaluate(() => window.__impedanceLab.sweep.csv()), null);
    // A new, small sweep on new workers.
    await setBox(page, '#sweep-x-count', 2);
    await setBox(page, '#sweep-y-count', 2);
    assert.match(await text(page, '#sweep-plan'), /^4 runs/);
    await start(page);
    const again = await waitDrawn(page);
    assert.deepEqual([again.done, again.total], [4, 4]);
    assert.ok(again.workers >= 1, 'new workers');
    await shot(page, 'sweep-after-cancel');
    assert.deepEqual(log.pageErrors, [], 'no page error');
  } finally {
    await context.close();
  }
});

const MC = [
  ['scenario', 'paper-3'],
  ['sim.dt', '0.001'],
  ['sim.duration', '1'],
  ['sweep.mode', 'montecarlo'],
  ['sweep.runs', '12'],
  ['sweep.spread', '20'],
  ['sweep.seed', '5'],
  ['sweep.metric', 'force_peak_n'],
];

/** The CLI's --sample specs of +-20 % around paper-3's plant (m1 1.4, m2 0.8, l1 0.38, l2 0.29). */
function samples(p) {
  const plant = [['plant.m1', 1.4], ['plant.m2', 0.8], ['plant.l1', 0.38], ['plant.l2', 0.29]];
  return plant.flatMap(([k, v]) => ['--sample', `${k}=uniform:${v * (1 - p / 100)}:${v * (1 + p / 100)}`]);
}

test('Monte Carlo: N arms drawn with their envelope, rows and envelope equal to the CLI\'s', { timeout: 5 * T_RUN }, async () => {
  const { page, context, log } = await openPage(browser, q(MC), { viewport: { width: 1600, height: 1000 } });
  try {
    assert.equal(await page.locator('#messages > *').count(), 0, 'no message about the URL');
    assert.equal(await page.inputValue('#sweep-mode'), 'montecarlo');
    assert.equal(await page.inputValue('#sweep-runs'), '12');
    await start(page);
    const s = await waitDrawn(page);
    assert.deepEqual([s.mode, s.done, s.total, s.shape], ['montecarlo', 12, 12, null]);
    const cli = cliSweep(['-s', 'paper-3', '--set', 'sim.dt=0.001', '--set', 'sim.duration=1', '--runs', '12', '--seed', '5', ...samples(20)], { envelope: true });
    const csv = await page.evaluate(() => window.__impedanceLab.sweep.csv());
    assert.ok(csv === cli.rows, `the page's arms differ from the CLI's at ${firstDifference(csv, cli.rows)}`);
    const ok = table(cli.rows).rows.filter((r) => r.error === '').length;
    assert.ok(ok > 0, 'some arms ran');
    assert.equal(s.curves, ok, 'every arm that ran is drawn as a line');

    // The envelope: the CLI's at every sample time, reduced to the page's columns.
    const env = await page.evaluate(() => window.__impedanceLab.sweep.envelope());
    assert.equal(env.runs, ok);
    const lines = cli.envelope.trim().split('\n');
    const head = lines[0].split(',');
    const col = (name) => head.indexOf(name);
    const bins = { x1: [], fe1: [] };
    for (const line of lines.slice(1)) {
      const v = line.split(',').map(Number);
      const c = Math.min(env.columns - 1, Math.floor((v[0] / env.tEnd) * env.columns));
      for (const sig of ['x1', 'fe1']) {
        const b = (bins[sig][c] ??= { min: Infinity, max: -Infinity, mean: 0, n: 0 });
        b.min = Math.min(b.min, v[col(`${sig}_min`)]);
        b.max = Math.max(b.max, v[col(`${sig}_max`)]);
        b.mean += v[col(`${sig}_mean`)];
        b.n += 1;
      }
    }
    let compared = 0;
    for (const sig of ['x1', 'fe1']) {
      for (let c = 0; c < env.columns; c++) {
        const b = bins[sig][c];
        if (!b) {
          assert.equal(env[sig].min[c], null, `${sig} column ${c}: no sample, no value`);
          continue;
        }
        assert.equal(env[sig].min[c], b.min, `${sig} column ${c}: min`);
        assert.equal(env[sig].max[c], b.max, `${sig} column ${c}: max`);
        const m = b.mean / b.n;
        assert.ok(Math.abs(env[sig].mean[c] - m) <= 1e-9 * Math.max(1, Math.abs(m)), `${sig} column ${c}: mean ${env[sig].mean[c]} vs ${m}`);
        compared++;
      }
    }
    assert.ok(compared > 100, `compared ${compared} columns`);
    // The arms differ: the envelope has a width somewhere.
    assert.ok(env.fe1.max.some((v, c) => v !== null && v > env.fe1.min[c]), 'the arms differ');

    for (const sig of ['x1', 'fe1']) {
      const share = await inked(page, `canvas[data-sweep-plot="${sig}"]`);
      assert.ok(share > 0.02, `the ${sig} chart is drawn (${(share * 100).toFixed(1)} % inked)`);
    }
    assert.match(await text(page, '#sweep-summary'), /^force_peak_n over \d+ arms: min [0-9.]+, mean [0-9.]+, max [0-9.]+ N; the base setup: [0-9.]+ N\.$/);
    assert.match(await text(page, '#sweep-status'), /^Done: 12 arms in /);
    await shot(page, 'sweep-montecarlo-1600x1000');
    // The whole run of X1 too, then the view back.
    await page.selectOption('select[data-sweep-view="x1"]', 'full');
    await page.waitForFunction((d) => window.__impedanceLab.sweep.draws > d, s.draws, { timeout: T_RUN });
    assert.deepEqual(log.pageErrors, [], 'no page error');
    assert.deepEqual(log.consoleErrors, [], 'no console error');
  } finally {
    await context.close();
  }
});

test('screenshots at a projector\'s 1024x768: the map and Monte Carlo', { timeout: 5 * T_RUN }, async () => {
  for (const [name, pairs] of [
    ['sweep-map-1024x768', [['scenario', 'paper-1'], ['sim.dt', '0.001'], ['sweep.mode', 'grid']]],
    ['sweep-montecarlo-1024x768', [...MC.filter(([k]) => k !== 'sim.duration' && k !== 'sweep.runs'), ['sweep.runs', '40']]],
  ]) {
    const { page, context, log } = await openPage(browser, q(pairs), { viewport: { width: 1024, height: 768 } });
    try {
      await start(page);
      await waitDrawn(page);
      if (name.includes('map')) {
        // Load the cell at (12, 14) to show its frame and its run below.
        const p = await cellPoint(page, 12, 14);
        await page.mouse.click(p.x, p.y);
        await waitIdle(page);
        await page.waitForFunction(() => window.__impedanceLab.sweep.selected === 12 * 20 + 14, null, { timeout: T_RUN });
        await page.mouse.move(p.x, p.y + 80);
      }
      // Nothing sticks out sideways.
      const o = await page.evaluate(() => ({ sw: document.documentElement.scrollWidth, w: document.documentElement.clientWidth }));
      assert.ok(o.sw <= o.w, `no horizontal scrolling: ${o.sw} > ${o.w}`);
      await shot(page, name);
      assert.deepEqual(log.pageErrors, [], 'no page error');
    } finally {
      await context.close();
    }
  }
});

test('the URL holds the sweep: edits go into it, it survives a slider, and it reopens the same sweep', { timeout: 3 * T_RUN }, async () => {
  const { page, context, log } = await openPage(browser, '?scenario=paper-1&sweep.mode=grid&sweep.x=controller.alpha:50:500:20&sweep.metric=settle_time_s_1');
  let url;
  try {
    const search = () => new URL(page.url()).searchParams;
    assert.equal(search().get('sweep.x'), 'controller.alpha:50:500:20', 'the page keeps the sweep in its URL');
    assert.equal(await page.inputValue('#sweep-x-start'), '50');
    assert.equal(await page.inputValue('#sweep-x-stop'), '500');
    assert.equal(await page.isChecked('#sweep-x-log'), false);
    await page.selectOption('#sweep-metric', 'torque_peak_nm_1');
    await page.selectOption('#sweep-y-path', 'none');
    await setBox(page, '#sweep-x-count', 7);
    await page.check('#sweep-x-log');
    await page.waitForFunction(() => new URLSearchParams(location.search).get('sweep.y') === 'none', null, { timeout: 10_000 });
    assert.equal(search().get('sweep.metric'), 'torque_peak_nm_1');
    assert.equal(search().get('sweep.x'), 'controller.alpha:log:50:500:7');
    // A slider's edit rewrites the URL: the sweep stays in it.
    await setSlider(page, 'controller.gamma', 40);
    await page.waitForFunction(() => new URLSearchParams(location.search).get('controller.gamma') === '40.0', null, { timeout: T_RUN });
    assert.equal(search().get('sweep.x'), 'controller.alpha:log:50:500:7');
    url = page.url();
    assert.deepEqual(log.pageErrors, [], 'no page error');
  } finally {
    await context.close();
  }
  const again = await openPage(browser, new URL(url).search);
  try {
    const p = again.page;
    assert.equal(await p.locator('#messages > *').count(), 0, 'no message about the URL');
    assert.equal(await p.evaluate(() => document.querySelector('#sweep-panel').open), true);
    assert.equal(await p.inputValue('#sweep-mode'), 'grid');
    assert.equal(await p.inputValue('#sweep-x-path'), 'controller.alpha');
    assert.equal(await p.inputValue('#sweep-x-count'), '7');
    assert.equal(await p.isChecked('#sweep-x-log'), true);
    assert.equal(await p.inputValue('#sweep-y-path'), 'none');
    assert.equal(await p.inputValue('#sweep-metric'), 'torque_peak_nm_1');
    assert.equal(await numberValue(p, 'controller.gamma'), '40');
    assert.match(await text(p, '#sweep-plan'), /^7 runs/);
  } finally {
    await again.context.close();
  }
});

test('hostile sweep fields in the URL are reported and ignored', { timeout: 2 * T_RUN }, async () => {
  const hostile = '?sweep.x=%3Cimg%20src%3Dx%20onerror%3Dalert(1)%3E&sweep.runs=1e9&sweep.metric=%22%3E%3Cscript%3E&sweep.y=controller.gamma:log:0:5:3&sweep.seed=-1&sweep.spread=500';
  const { page, context, log } = await openPage(browser, hostile);
  try {
    const messages = await page.locator('#messages > *').allTextContents();
    assert.equal(messages.length, 6, `one message per bad field: ${messages}`);
    assert.ok(messages.every((m) => /^URL: sweep\.\w+ = `.*` ignored \(.+\); using /.test(m)), messages.join('\n'));
    assert.deepEqual(log.dialogs, [], 'no dialog');
    assert.equal(await page.locator('img[src="x"]').count(), 0, 'no injected element');
    assert.equal(await page.inputValue('#sweep-x-path'), 'controller.alpha', 'the default x axis');
    assert.equal(await page.inputValue('#sweep-metric'), 'settle_time_s_1', 'the default metric');
    assert.match(await text(page, '#sweep-plan'), /^400 runs/);
    assert.deepEqual(log.pageErrors, [], 'no page error');
  } finally {
    await context.close();
  }
});

test('a sweep that cannot start says why, and without its workers the page computes the cells itself', { timeout: 3 * T_RUN }, async () => {
  const context = await browser.newContext({ viewport: { width: 1400, height: 1000 } });
  try {
    const page = await context.newPage();
    const warnings = [];
    page.on('console', (m) => warnings.push(m.text()));
    await page.route('**/web/sweep-worker.js', (r) => r.fulfill({ status: 404, body: 'gone' }));
    await page.goto((await pageUrl()) + q([...SMALL.filter(([k]) => k !== 'sweep.y'), ['sweep.y', 'controller.alpha:1:2:2']]));
    await waitIdle(page);
    assert.match(await text(page, '#sweep-plan'), /^Cannot start: .*varied twice/);
    await start(page);
    await page.waitForFunction(() => window.__impedanceLab.sweep.state === 'failed', null, { timeout: T_RUN });
    assert.match(await text(page, '#sweep-status'), /^The sweep cannot start: .*varied twice/);
    await page.selectOption('#sweep-y-path', 'controller.gamma');
    await setBox(page, '#sweep-y-start', 20);
    await setBox(page, '#sweep-y-stop', 200);
    await setBox(page, '#sweep-y-count', 3);
    await page.uncheck('#sweep-y-log');
    await start(page);
    const s = await waitDrawn(page);
    assert.equal(s.workers, 0, 'no worker');
    assert.match(s.message, /page's thread/);
    assert.ok(warnings.some((w) => /sweep worker/.test(w)), `the page says so: ${warnings}`);
    const csv = await page.evaluate(() => window.__impedanceLab.sweep.csv());
    const cli = cliSweep(SMALL_CLI).rows;
    assert.ok(csv === cli, `the page's rows differ from the CLI's at ${firstDifference(csv, cli)}`);
  } finally {
    await context.close();
  }
});
