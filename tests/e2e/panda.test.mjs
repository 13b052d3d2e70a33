// URDF arms in the browser (issue 18): the arm picker and its URL field, the worker's run and its
// CSV against the CLI's byte for byte, a URDF file opened and dropped (a broken one's error in the
// CLI's words, the page still usable), the 3-D view's orbit, the layout at four sizes, and
// hands-on with the Panda: grab the tool in the live 3-D view, pull, release (springs in series
// with the hand), a slider on the running loop, pause, reset and the demonstration pull.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { execFileSync } from 'node:child_process';
import { readFileSync, mkdtempSync, writeFileSync, rmSync } from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { launch, openPage, download, query, cliRun, firstDifference, shot, OUT_DIR, T_RUN } from './helpers.mjs';

const ROOT = path.resolve(path.dirname(new URL(import.meta.url).pathname), '../..');
const UR5 = path.join(ROOT, 'crates/core/robots/ur5/ur5_robot.urdf');
// The page's UR5 start (crates/web/src/robot/setup.rs, UR5_Q0) as the CLI's --set.
const UR5_SETS = [['robot.model', 'ur5'], ['robot.q0', '[0.2,-1.0,1.5,-0.5,1.2,0.3]'], ['robot.q_rest', 'null']];

let browser;
before(async () => {
  browser = await launch();
});
after(async () => {
  await browser?.close();
});

/** Waits until the URDF arm's run of the setup in force is on screen and nothing computes. */
async function armSettled(page, runsBefore = 0) {
  await page.waitForFunction(
    (n) => {
      const l = window.__impedanceLab;
      return l && l.arm && l.arm.runs > n && l.arm.current && l.idle();
    },
    runsBefore,
    { timeout: T_RUN },
  );
}

async function armRuns(page) {
  return page.evaluate(() => (window.__impedanceLab.arm ? window.__impedanceLab.arm.runs : 0));
}

/** The 3-D view's pixels as a data URL. */
async function viewPixels(page) {
  return page.evaluate(() => document.querySelector('canvas[data-arm-view]').toDataURL());
}

/** Whether a canvas has more than one colour in its middle row (it is drawn). */
async function drawn(page, sel) {
  return page.evaluate((s) => {
    const c = document.querySelector(s);
    if (!c || c.width === 0 || c.height === 0) return false;
    const d = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
    const seen = new Set();
    for (let i = 0; i < d.length; i += 4 * 97) seen.add(`${d[i]},${d[i + 1]},${d[i + 2]}`);
    return seen.size > 3;
  }, sel);
}

const CSV_CASES = [
  ['panda-free', [], [['robot.model', 'panda']]],
  ['panda-table', [['controller.gamma', '40'], ['impedance.stiffness', '[300,300,0]']], [['robot.model', 'panda']]],
  ['panda-adaptive', [['plant.payload_mass', '2.5']], [['robot.model', 'panda']]],
  ['panda-free', [], [['robot.model', 'ur5']], UR5_SETS],
];

for (const [scenario, sets, arm, cliBase = []] of CSV_CASES) {
  const label = `${arm[0][1]} ${scenario}${sets.length ? ' with ' + sets.map(([k, v]) => `${k}=${v}`).join(' ') : ''}`;
  test(`the URDF arm's CSV equals impedance-lab run --csv: ${label}`, { timeout: 4 * T_RUN }, async () => {
    const expected = (await cliRun(scenario, [...cliBase, ...sets], ['csv'])).csv;
    const { page, context, log } = await openPage(browser, query([...arm, ['scenario', scenario], ...sets]));
    try {
      await armSettled(page);
      assert.equal(await page.locator('#messages > *').count(), 0, 'no message about the query');
      assert.equal(await page.locator('#arm-error').isHidden(), true, 'no error');
      const got = await download(page, '#arm-export-csv');
      assert.equal(got.name, 'impedance-lab.csv');
      assert.ok(got.bytes.equals(expected), `CSV differs from the CLI's at ${firstDifference(got.bytes, expected)}`);
      assert.deepEqual(log.pageErrors, []);
    } finally {
      await context.close();
    }
  });
}

test('the picker switches to the Panda and back, with robot.model in the URL', { timeout: 4 * T_RUN }, async () => {
  const { page, context, log } = await openPage(browser, '');
  try {
    assert.equal(await page.evaluate(() => window.__impedanceLab.shownParam('robot.model')), 'planar');
    assert.ok(await page.locator('canvas[data-plot="x1"]').isVisible(), 'the planar plots');
    await page.selectOption('#robot-model', 'panda');
    await armSettled(page);
    await page.waitForFunction(() => location.search.includes('robot.model=panda'), null, { timeout: T_RUN });
    assert.match(page.url(), /robot\.model=panda&scenario=panda-free/);
    assert.equal(await page.evaluate(() => window.__impedanceLab.shownParam('robot.model')), 'panda');
    assert.ok(await page.locator('canvas[data-plot="x1"]').isHidden(), 'the planar plots are hidden');
    assert.ok(await drawn(page, 'canvas[data-arm-view]'), 'the 3-D view is drawn');
    for (const name of ['x', 'y', 'z', 'force', 'orientation', 'torques', 'lyapunov', 'eta', 'terms']) {
      assert.ok(await drawn(page, `canvas[data-arm-plot="${name}"]`), `plot ${name} is drawn`);
    }
    // The scenarios follow the arm: the Panda has the table, the UR5 not.
    const options = async () => page.$$eval('#arm-scenario option', (o) => o.map((x) => x.value));
    assert.deepEqual(await options(), ['panda-free', 'panda-table', 'panda-adaptive']);
    const n = await armRuns(page);
    await page.selectOption('#robot-model', 'ur5');
    await armSettled(page, n);
    assert.deepEqual(await options(), ['panda-free', 'panda-adaptive']);
    assert.equal(await page.evaluate(() => window.__impedanceLab.shownParam('robot.model')), 'ur5');
    // A slider changes the run: Kd on every axis.
    const m = await armRuns(page);
    await page.locator('input[data-arm-param="impedance.stiffness"]').fill('500');
    await armSettled(page, m);
    assert.equal(await page.evaluate(() => window.__impedanceLab.shownParam('impedance.stiffness')), '[500.0,500.0,500.0]');
    await page.waitForFunction(() => location.search.includes('impedance.stiffness='), null, { timeout: T_RUN });
    await page.selectOption('#robot-model', 'planar');
    await page.waitForFunction(() => location.search.startsWith('?scenario=paper-1'), null, { timeout: T_RUN });
    assert.ok(await page.locator('canvas[data-plot="x1"]').isVisible(), 'the planar plots are back');
    assert.deepEqual(log.pageErrors, []);
  } finally {
    await context.close();
  }
});

/** Drops a file with `name` and `text` on the arm picker, as a user's drag and drop does. */
async function dropFile(page, name, text) {
  const dt = await page.evaluateHandle(([n, t]) => {
    const d = new DataTransfer();
    d.items.add(new File([t], n, { type: 'text/xml' }));
    return d;
  }, [name, text]);
  await page.dispatchEvent('#robot-group', 'dragover', { dataTransfer: dt });
  await page.dispatchEvent('#robot-group', 'drop', { dataTransfer: dt });
}

test('a dropped UR5 URDF runs; a broken one shows the CLI\'s error and the page stays usable', { timeout: 4 * T_RUN }, async () => {
  const { page, context, log } = await openPage(browser, '?robot.model=panda');
  const dir = mkdtempSync(path.join(os.tmpdir(), 'impedance-urdf-'));
  try {
    await armSettled(page);
    let n = await armRuns(page);
    await dropFile(page, 'ur5_robot.urdf', readFileSync(UR5, 'utf8'));
    await page.waitForFunction(() => window.__impedanceLab.shownParam('robot.model') === 'ur5_robot.urdf', null, { timeout: T_RUN });
    await armSettled(page, n);
    assert.ok(await page.locator('#robot-url-note').isVisible(), 'the note that a file is not in the URL');
    assert.doesNotMatch(page.url(), /robot\.model/, 'a file is not in the URL');
    assert.equal(await page.locator('#robot-model option[value="file"]').textContent(), 'file: ur5_robot.urdf');
    // A broken file: a joint whose child link is missing. The CLI's words for it:
    const broken = readFileSync(UR5, 'utf8').replace('<child link="shoulder_link"/>', '<child link="no_such_link"/>');
    assert.notEqual(broken, readFileSync(UR5, 'utf8'));
    const file = path.join(dir, 'broken.urdf');
    writeFileSync(file, broken);
    let cli = '';
    try {
      execFileSync(process.env.IMPEDANCE_CLI, ['inspect', '--urdf', file], { stdio: ['ignore', 'pipe', 'pipe'] });
    } catch (e) {
      cli = e.stderr.toString();
    }
    const words = cli.split('\n').map((l) => l.trim()).filter((l) => l.includes('no_such_link'));
    assert.ok(words.length > 0, `the CLI names the link: ${cli}`);
    await dropFile(page, 'broken.urdf', broken);
    await page.waitForFunction(() => !document.querySelector('#arm-error').hidden, null, { timeout: T_RUN });
    const shown = await page.locator('#arm-error').textContent();
    const cause = words[words.length - 1].replace(/^(error: |Caused by:\s*)/i, '').replace(/^\d+: /, '');
    assert.ok(shown.includes(cause.replace(file, 'broken.urdf')), `the page says ${JSON.stringify(shown)}; the CLI ${JSON.stringify(cause)}`);
    await shot(page, 'panda-broken-urdf');
    // Still usable: the UR5 file's run stays, and the Panda can be picked.
    assert.equal(await page.evaluate(() => window.__impedanceLab.shownParam('robot.model')), 'ur5_robot.urdf');
    n = await armRuns(page);
    await page.selectOption('#robot-model', 'panda');
    await armSettled(page, n);
    assert.equal(await page.evaluate(() => window.__impedanceLab.shownParam('robot.model')), 'panda');
    assert.ok(await page.locator('#arm-error').isHidden(), 'the error is cleared by the next arm');
    assert.deepEqual(log.pageErrors, []);
  } finally {
    rmSync(dir, { recursive: true, force: true });
    await context.close();
  }
});

test('dragging the 3-D view orbits it, the wheel zooms, and the named views differ', { timeout: 2 * T_RUN }, async () => {
  const { page, context } = await openPage(browser, '?robot.model=panda&scenario=panda-table');
  try {
    await armSettled(page);
    const box = await page.locator('canvas[data-arm-view]').boundingBox();
    const before = await viewPixels(page);
    await page.mouse.move(box.x + box.width * 0.8, box.y + box.height * 0.8);
    await page.mouse.down();
    for (let i = 1; i <= 10; i++) await page.mouse.move(box.x + box.width * 0.8 - 12 * i, box.y + box.height * 0.8 - 3 * i);
    await page.mouse.up();
    await page.waitForTimeout(100);
    const orbited = await viewPixels(page);
    assert.notEqual(orbited, before, 'the drag changed the view');
    await page.mouse.wheel(0, -400);
    await page.waitForTimeout(100);
    assert.notEqual(await viewPixels(page), orbited, 'the wheel zoomed');
    const views = [];
    for (const b of ['#view-front', '#view-side', '#view-top']) {
      await page.click(b);
      await page.waitForTimeout(100);
      views.push(await viewPixels(page));
    }
    assert.equal(new Set(views).size, 3, 'front, side and top differ');
    await page.click('#view-front');
    await shot(page, 'panda-front');
  } finally {
    await context.close();
  }
});

test('a stiffer Kd gives a smaller deflection for the same push', { timeout: 3 * T_RUN }, async () => {
  // 20 N down on the tool from 1 s to 3 s: the deflection settles at F / Kd (docs/model.md §18).
  const push = [['push.force', '[0,0,-20]'], ['push.start', '1'], ['push.duration', '2']];
  const { page, context } = await openPage(browser, query([['robot.model', 'panda'], ['scenario', 'panda-free'], ['trajectory.amplitude', '[0,0,0]'], ...push]));
  try {
    await armSettled(page);
    // The largest |x3 - xd3| of the exported run, mm.
    const deflection = async () => {
      const csv = (await download(page, '#arm-export-csv')).bytes.toString('utf8').trim().split('\n');
      const head = csv[0].split(',');
      const [x, xd] = [head.indexOf('x3'), head.indexOf('xd3')];
      return Math.max(...csv.slice(1).map((l) => { const r = l.split(',').map(Number); return Math.abs(r[x] - r[xd]) * 1e3; }));
    };
    const soft = await deflection();
    const n = await armRuns(page);
    await page.locator('input[data-arm-param="impedance.stiffness"]').fill('400');
    await armSettled(page, n);
    const stiff = await deflection();
    // F / Kd: 200 mm at 100 N/m, 50 mm at 400 N/m (the peak overshoots a little).
    assert.ok(soft > 150 && soft < 260, `soft: ${soft} mm`);
    assert.ok(stiff > 35 && stiff < 70, `stiff: ${stiff} mm`);
  } finally {
    await context.close();
  }
});

for (const [w, h] of [[1024, 768], [1280, 720], [390, 844], [1600, 1000]]) {
  test(`at ${w}x${h} nothing overflows; the 3-D view and a plot are drawn`, { timeout: 2 * T_RUN }, async () => {
    const { page, context } = await openPage(browser, '?robot.model=panda&scenario=panda-table', { viewport: { width: w, height: h } });
    try {
      await armSettled(page);
      const over = await page.evaluate(() => document.documentElement.scrollWidth - document.documentElement.clientWidth);
      assert.ok(over <= 0, `the page is ${over} px wider than the window`);
      assert.ok(await drawn(page, 'canvas[data-arm-view]'));
      assert.ok(await drawn(page, 'canvas[data-arm-plot="z"]'));
      await page.locator('canvas[data-arm-view]').scrollIntoViewIfNeeded();
      assert.ok(await page.locator('canvas[data-arm-view]').isVisible());
      await shot(page, `panda-${w}x${h}`);
    } finally {
      await context.close();
    }
  });
}

/** The hand spring's stiffness, N/m (crates/web/src/handson.rs HAND_STIFFNESS). */
const HAND = 500;
/** Springs in series: the share of the pointer's offset the tool follows against Kd. */
const follows = (kd) => HAND / (HAND + kd);

/** The hands-on loop's published state. */
const live = (page) => page.evaluate(() => window.__impedanceLab.handsOn);

/** Waits until the loop's time passes `t` (simulated seconds). */
async function waitLiveTime(page, t) {
  await page.waitForFunction((x) => window.__impedanceLab.handsOn.t > x, t, { timeout: T_RUN });
}

/** Opens hands-on mode with the URDF arm `robot` on the page and lets it settle for 1 s. */
async function openArmHandsOn(page, robot) {
  await page.click('#mode-hands-on');
  await page.waitForFunction(
    (r) => { const h = window.__impedanceLab.handsOn; return h.running === true && h.robot === r && h.tool_px && Number.isFinite(h.tool_px[0]); },
    robot,
    { timeout: T_RUN },
  );
  await waitLiveTime(page, (await live(page)).t + 1.0);
}

/**
 * Grabs the tool in the live 3-D view, moves the pointer `dx` CSS px to the right, holds it for
 * `hold` simulated seconds and returns { rest, pulled, restTool, tool, fe } with the pointer still down.
 */
async function pullTool(page, dx, hold, shotName) {
  const box = await page.locator('canvas[data-live="arm"]').boundingBox();
  assert.ok(box && box.width > 100 && box.height > 100, `the live canvas is on screen: ${JSON.stringify(box)}`);
  const before = await live(page);
  const rest = before.tool_px;
  await page.mouse.move(box.x + rest[0], box.y + rest[1]);
  await page.mouse.down();
  await page.mouse.move(box.x + rest[0] + dx, box.y + rest[1], { steps: 8 });
  await page.waitForFunction(() => window.__impedanceLab.handsOn.grabbed === true, null, { timeout: T_RUN });
  await waitLiveTime(page, (await live(page)).t + hold);
  const s = await live(page);
  if (shotName) await shot(page, shotName);
  return { rest, pulled: s.tool_px, restTool: before.tool, tool: s.tool, fe: s.fe };
}

test('hands-on with the Panda: run, pull and release; a stiffer Kd yields less, at once', { timeout: 4 * T_RUN }, async () => {
  const { page, context, log } = await openPage(browser, '?robot.model=panda&scenario=panda-free', { viewport: { width: 1280, height: 800 } });
  try {
    await armSettled(page);
    // From the front the screen's right is the world's y: the pull is along one impedance axis.
    await page.click('#view-front');
    await openArmHandsOn(page, 'panda');
    assert.equal(await page.evaluate(() => window.__impedanceLab.shownParam('robot.model')), 'panda');
    assert.ok(await page.locator('canvas[data-arm-view]').isHidden(), "the run's 3-D view gives way to the live one");
    assert.equal((await live(page)).tool.length, 3);
    const p = await pullTool(page, 80, 1.5, 'panda-handson-pull');
    const moved = p.pulled[0] - p.rest[0];
    // The hand's 500 N/m in series with Kd = 100 N/m: the tool follows 500 / 600 of the 80 px.
    const want = 80 * follows(100);
    assert.ok(Math.abs(moved - want) <= 0.05 * want, `the tool follows ${moved.toFixed(1)} px of 80 px: springs in series say ${want.toFixed(1)} px (5 %)`);
    assert.ok(Math.abs(p.pulled[1] - p.rest[1]) < 0.1 * moved, `along the pull: ${p.pulled[1] - p.rest[1]} px`);
    const f = Math.hypot(...p.fe);
    assert.ok(f > 5, `the hand's force shows in Fe: ${p.fe}`);
    const t1 = (await live(page)).t;
    await page.mouse.up();
    await page.waitForFunction(() => window.__impedanceLab.handsOn.grabbed === false, null, { timeout: T_RUN });
    await waitLiveTime(page, t1 + 2);
    const back = (await live(page)).tool_px;
    assert.ok(Math.hypot(back[0] - p.rest[0], back[1] - p.rest[1]) < 0.1 * moved, `springs back: ${back} against rest ${p.rest}`);
    await shot(page, 'panda-handson-release');
    // A slider acts on the running loop: Kd = 1000 N/m, the time carries on.
    const t2 = (await live(page)).t;
    await page.locator('input[data-arm-param="impedance.stiffness"]').fill('1000');
    await page.waitForFunction(() => window.__impedanceLab.shownParam('impedance.stiffness') === '[1000.0,1000.0,1000.0]', null, { timeout: T_RUN });
    assert.ok((await live(page)).t >= t2, 'the loop carries on: no restart');
    await waitLiveTime(page, (await live(page)).t + 1);
    // The same hand, 40 px: 80 px pull with some 60 N against Kd = 1000 N/m, and the arm then
    // yields more than springs in series and creeps (measured: 31 px after 1.5 s where the
    // series says 26.7, 41 px after 3 s; the joints' effort limits, probably, not checked).
    const s = await pullTool(page, 40, 1.5, 'panda-handson-stiff');
    await page.mouse.up();
    const b = s.pulled[0] - s.rest[0];
    const ratio = follows(1000) / follows(100);
    const soft40 = (moved / 80) * 40;
    assert.ok(Math.abs(b / soft40 - ratio) <= 0.06 * ratio, `Kd = 1000 N/m yields ${b.toFixed(1)} px of 40, 100 N/m ${soft40.toFixed(1)} px: ${(b / soft40).toFixed(3)}, springs in series say ${ratio.toFixed(3)}`);
    // Pause stops the time, reset takes it back, the demonstration pull pulls.
    await page.click('#live-pause');
    await page.waitForFunction(() => window.__impedanceLab.handsOn.running === false, null, { timeout: T_RUN });
    const paused = (await live(page)).t;
    await page.waitForTimeout(300);
    assert.equal((await live(page)).t, paused, 'paused: the time stands still');
    await page.click('#live-pause');
    await page.click('#live-reset');
    await page.waitForFunction((t) => window.__impedanceLab.handsOn.t < t, paused, { timeout: T_RUN });
    await waitLiveTime(page, 1.0);
    const calm = await live(page);
    await page.click('#live-demo');
    await page.waitForFunction(() => window.__impedanceLab.handsOn.grabbed === true, null, { timeout: T_RUN });
    await waitLiveTime(page, calm.t + 1.2);
    const demo = await live(page);
    assert.ok(demo.tool_px[0] - calm.tool_px[0] > 3, `the demonstration pulls to the right: ${demo.tool_px[0] - calm.tool_px[0]} px`);
    assert.deepEqual(log.pageErrors, [], 'no page error');
    assert.deepEqual(log.consoleErrors, [], 'no console error');
  } finally {
    await context.close();
  }
});

/** The live arm plots (crates/web/src/robot/plots.rs ArmPlot::LIVE), as `canvas[data-live="arm-NAME"]`. */
const LIVE_ARM_PLOTS = ['arm-x', 'arm-y', 'arm-z', 'arm-force', 'arm-torques'];

/** Where the labelled line `label` of live plot `name` ended when it was last drawn: [t, y]. */
const lineEnd = (h, name, label) => (h.plots[name] || []).find((l) => l.label === label)?.last;

test('hands-on with the Panda scrolls its plots: they end at the tool, the pull shows on y', { timeout: 4 * T_RUN }, async () => {
  const { page, context, log } = await openPage(browser, '?robot.model=panda&scenario=panda-free', { viewport: { width: 1600, height: 1000 } });
  try {
    await armSettled(page);
    await page.click('#view-front');
    await openArmHandsOn(page, 'panda');
    // At 1600 px the plots fill the right half beside the live arm, on the first screen.
    const arm = await page.locator('canvas[data-live="arm"]').boundingBox();
    const x = await page.locator('canvas[data-live="arm-x"]').boundingBox();
    assert.ok(x && x.x >= arm.x + arm.width && x.y < 1000 && x.y + x.height <= 1000, `the x plot beside the arm: ${JSON.stringify({ arm, x })}`);
    await page.waitForFunction((names) => names.every((n) => window.__impedanceLab.handsOn.plots[n]), LIVE_ARM_PLOTS, { timeout: T_RUN });
    for (const name of LIVE_ARM_PLOTS) {
      await page.locator(`canvas[data-live="${name}"]`).scrollIntoViewIfNeeded();
      assert.ok(await drawn(page, `canvas[data-live="${name}"]`), `live plot ${name} is drawn`);
    }
    await page.locator('canvas[data-live="arm"]').scrollIntoViewIfNeeded();
    const rest = await live(page);
    const restY = lineEnd(rest, 'arm-y', 'X (y)');
    assert.ok(Math.abs(restY[1] - rest.tool[1] * 1e3) < 0.5, `at rest the y plot ends at the tool: ${restY} against ${rest.tool[1] * 1e3} mm`);
    // Pull 80 px to the right (the world's y from the front): the y plot's line follows the tool.
    const p = await pullTool(page, 80, 1.5);
    const pulled = await live(page);
    const dTool = (pulled.tool[1] - p.restTool[1]) * 1e3;
    const dPlot = lineEnd(pulled, 'arm-y', 'X (y)')[1] - restY[1];
    assert.ok(Math.abs(dTool) > 20, `the tool moved along y: ${dTool} mm`);
    assert.ok(Math.sign(dPlot) === Math.sign(dTool) && Math.abs(dPlot - dTool) < 0.15 * Math.abs(dTool), `the y plot moved ${dPlot.toFixed(1)} mm with the tool's ${dTool.toFixed(1)} mm`);
    assert.ok(Math.abs(lineEnd(pulled, 'arm-force', '|Fe|')[1]) > 5, 'the pull shows in |Fe|');
    // Paused: every plot catches up once with the newest sample, and ends exactly at it.
    await page.mouse.up();
    await page.click('#live-pause');
    await page.waitForFunction(() => window.__impedanceLab.handsOn.running === false, null, { timeout: T_RUN });
    const f0 = (await live(page)).frames;
    await page.waitForFunction((n) => window.__impedanceLab.handsOn.frames > n + 8, f0, { timeout: T_RUN });
    const h = await live(page);
    const ends = ['x', 'y', 'z'].map((a) => lineEnd(h, `arm-${a}`, `X (${a})`));
    ends.forEach((e, k) => {
      assert.ok(Math.abs(e[1] - h.tool[k] * 1e3) < 1e-9, `plot ${'xyz'[k]} ends at ${e[1]} mm, the tool is at ${h.tool[k] * 1e3} mm`);
      assert.equal(e[0], ends[0][0], 'every plot ends at the same sample');
    });
    assert.ok(Math.abs(h.t - ends[0][0]) < 0.002, `the plots end at the loop's time ${h.t}: ${ends[0][0]}`);
    const fe = lineEnd(h, 'arm-force', '|Fe|')[1];
    assert.ok(Math.abs(fe - Math.hypot(...h.fe)) < 1e-9 * Math.max(1, fe), `|Fe| ends at ${fe}, the force is ${h.fe}`);
    assert.deepEqual(
      (h.plots['arm-torques'] || []).map((l) => l.label).filter((l) => l.startsWith('τ')),
      ['τ1', 'τ2', 'τ3', 'τ4', 'τ5', 'τ6', 'τ7'],
      "the Panda's seven torques",
    );
    assert.ok(h.plots['arm-torques'].some((l) => l.label === 'effort limits'), 'against the effort limits');
    // The x plot's span is the last 5 s, as the planar arm's.
    assert.ok(ends[0][0] > 3, `the loop ran: ${ends[0][0]} s`);
    await shot(page, 'panda-handson-plots-1600x1000');
    assert.deepEqual(log.pageErrors, [], 'no page error');
    assert.deepEqual(log.consoleErrors, [], 'no console error');
  } finally {
    await context.close();
  }
});

for (const [w, h] of [[1600, 1000], [1280, 720], [1024, 768], [390, 844]]) {
  test(`hands-on with the Panda at ${w}x${h}: nothing overflows, the pull is on screen`, { timeout: 2 * T_RUN }, async () => {
    const { page, context } = await openPage(browser, '?robot.model=panda&scenario=panda-table', { viewport: { width: w, height: h } });
    try {
      await armSettled(page);
      await openArmHandsOn(page, 'panda');
      await page.locator('canvas[data-live="arm"]').scrollIntoViewIfNeeded();
      const calm = await live(page);
      await page.click('#live-demo');
      await page.waitForFunction(() => window.__impedanceLab.handsOn.grabbed === true, null, { timeout: T_RUN });
      await waitLiveTime(page, calm.t + 0.8);
      const over = await page.evaluate(() => document.documentElement.scrollWidth - document.documentElement.clientWidth);
      assert.ok(over <= 0, `the page is ${over} px wider than the window`);
      await page.locator('canvas[data-live="arm"]').scrollIntoViewIfNeeded();
      assert.ok(await drawn(page, 'canvas[data-live="arm"]'), 'the live view is drawn');
      await page.waitForFunction(() => window.__impedanceLab.handsOn.plots['arm-x'], null, { timeout: T_RUN });
      await page.locator('canvas[data-live="arm-x"]').scrollIntoViewIfNeeded();
      assert.ok(await drawn(page, 'canvas[data-live="arm-x"]'), 'the live x plot is drawn');
      await page.locator('canvas[data-live="arm"]').scrollIntoViewIfNeeded();
      assert.doesNotMatch(await page.locator('#lede').textContent(), /two-link/, 'the header names the URDF arm');
      await shot(page, `panda-handson-${w}x${h}`);
      // The frames' work (simulation and drawing) after the first five: a report, never a failure.
      await waitLiveTime(page, (await live(page)).t + 1.5);
      const { workMs, intervalMs } = await live(page);
      const stats = (xs) => {
        const s = xs.slice(5).sort((a, b) => a - b);
        const q = (f) => s[Math.min(s.length - 1, Math.floor(f * s.length))];
        return { count: s.length, p50: q(0.5), p95: q(0.95), max: s[s.length - 1] };
      };
      const report = { size: `${w}x${h}`, work: stats(workMs), interval: stats(intervalMs) };
      writeFileSync(path.join(OUT_DIR, `panda-handson-frames-${w}x${h}.json`), JSON.stringify(report, null, 1));
      const f = (x) => `${x.toFixed(1)} ms`;
      console.log(`# Panda hands-on frames at ${w}x${h} (report only): work p50 ${f(report.work.p50)}, p95 ${f(report.work.p95)}, max ${f(report.work.max)}; interval p50 ${f(report.interval.p50)} over ${report.work.count} frames`);
    } finally {
      await context.close();
    }
  });
}

/** The run on screen's parameters as { 'dotted.path[i]': value }, every leaf (a URDF arm's). */
async function armParams(page) {
  const sections = ['robot', 'plant', 'estimate', 'impedance', 'controller', 'wall', 'push', 'trajectory', 'sim', 'sensor'];
  const tree = await page.evaluate((s) => Object.fromEntries(s.map((k) => [k, JSON.parse(window.__impedanceLab.shownParam(k))])), sections);
  const out = {};
  const walk = (v, p) => {
    if (Array.isArray(v)) v.forEach((x, i) => walk(x, `${p}[${i}]`));
    else if (v !== null && typeof v === 'object') for (const [k, x] of Object.entries(v)) walk(x, p ? `${p}.${k}` : k);
    else out[p] = v;
  };
  walk(tree, '');
  return out;
}

/** Moves the arm's slider `param` to `value` and returns the parameters of the run on screen that changed. */
async function moveArm(page, param, value) {
  const before = await armParams(page);
  const n = await armRuns(page);
  await page.locator(`input[data-arm-param="${param}"]`).fill(String(value));
  await armSettled(page, n);
  const after = await armParams(page);
  return Object.keys(after).filter((k) => JSON.stringify(after[k]) !== JSON.stringify(before[k]));
}

/** The exported run's rows as objects of numbers. */
async function armCsv(page) {
  const lines = (await download(page, '#arm-export-csv')).bytes.toString('utf8').trim().split('\n');
  const head = lines[0].split(',');
  return lines.slice(1).map((l) => Object.fromEntries(l.split(',').map((v, i) => [head[i], Number(v)])));
}

/** |e_o| in mrad at the sample nearest `t`. */
const eoAt = (rows, t) => {
  const r = rows.reduce((a, b) => (Math.abs(b.t - t) < Math.abs(a.t - t) ? b : a));
  return Math.hypot(r.eo1, r.eo2, r.eo3) * 1e3;
};

test('the classical law on the Panda: picked on the page, in the URL, its terms plotted, its CSV the CLI\'s', { timeout: 4 * T_RUN }, async () => {
  const expected = await cliRun('panda-free', [['controller.kind', 'classical']], ['csv', 'csvTerms']);
  const { page, context, log } = await openPage(browser, '?robot.model=panda&scenario=panda-free');
  try {
    await armSettled(page);
    const kinds = await page.$$eval('#arm-controller-kind option', (o) => o.map((x) => x.value));
    assert.deepEqual(kinds, ['robust', 'adaptive', 'classical'], 'the planar page\'s three laws');
    assert.equal(await page.inputValue('#arm-controller-kind'), 'robust');
    assert.match(await page.locator('#lede').textContent(), /robust impedance controller \(47\)/, 'the header names (47)');
    assert.ok(await page.locator('input[data-arm-param="controller.gamma"]').isVisible(), '(47)\'s gains under (47)');
    const termsBefore = await page.evaluate(() => document.querySelector('canvas[data-arm-plot="terms"]').toDataURL());
    const n = await armRuns(page);
    await page.selectOption('#arm-controller-kind', 'classical');
    await armSettled(page, n);
    assert.equal(await page.evaluate(() => window.__impedanceLab.shownParam('controller.kind')), 'classical');
    const lede = await page.locator('#lede').textContent();
    assert.match(lede, /classical impedance controller \(§19\)/, 'the header names the law in force');
    assert.doesNotMatch(lede, /\(47\)|\(57\)/, 'and not the laws not in force');
    await page.waitForFunction(() => location.search.includes('controller.kind=classical'), null, { timeout: T_RUN });
    assert.match(page.url(), /robot\.model=panda&scenario=panda-free&controller\.kind=classical/);
    // The law's own controls: no gains of (47), the null-space damping of §19.
    assert.ok(await page.locator('input[data-arm-param="controller.gamma"]').isHidden(), 'γ does not act under §19');
    assert.ok(await page.locator('input[data-arm-param="controller.null_damping"]').isVisible(), 'd_null is offered');
    assert.match(await page.locator('#arm-controls').textContent(), /N m\/rad/, 'k_null in N m/rad under §19');
    // Its rotational damping stops where the 1 ms step keeps the wrist from chattering.
    assert.equal(await page.$eval('input[data-arm-param="impedance.rot_damping"]', (e) => e.max), '15');
    // |S_q|, V and eta belong to (47)/(57): a note in place of a flat line.
    for (const name of ['lyapunov', 'eta']) {
      assert.ok(await page.locator(`canvas[data-arm-plot="${name}"]`).isHidden(), `${name}: no flat line under §19`);
      assert.match(await page.locator(`[data-arm-plot-unused="${name}"]`).textContent(), /not used by the classical law/);
    }
    // The terms plot shows the law's three terms; the metrics still show.
    assert.ok(await drawn(page, 'canvas[data-arm-plot="terms"]'), 'the terms plot is drawn');
    const termsAfter = await page.evaluate(() => document.querySelector('canvas[data-arm-plot="terms"]').toDataURL());
    assert.notEqual(termsAfter, termsBefore, 'the terms plot changed with the law');
    const metrics = await page.$$eval('#arm-metrics tbody tr', (r) => r.map((x) => x.textContent));
    assert.ok(metrics.length >= 8 && metrics.some((m) => m.startsWith('max |e| x, y, z (mm)')), `metrics: ${metrics}`);
    // The CSVs, byte for byte the CLI's (the terms: tm, tk, tn per joint).
    const got = await download(page, '#arm-export-csv');
    assert.ok(got.bytes.equals(expected.csv), `CSV differs from the CLI's at ${firstDifference(got.bytes, expected.csv)}`);
    const terms = await download(page, '#arm-export-csv-terms');
    assert.ok(terms.bytes.equals(expected.csvTerms), `terms CSV differs at ${firstDifference(terms.bytes, expected.csvTerms)}`);
    const head = terms.bytes.toString('utf8').split('\n')[0].split(',');
    assert.ok(head.includes('tk7') && head.includes('tn1') && !head.includes('tg1'), `the terms of §19: ${head.slice(-22)}`);
    // The URL brings the law back.
    await page.goto(page.url());
    await armSettled(page);
    assert.equal(await page.inputValue('#arm-controller-kind'), 'classical');
    await page.locator('#arm-controller-kind').scrollIntoViewIfNeeded();
    await shot(page, 'panda-classical');
    assert.deepEqual(log.pageErrors, []);
  } finally {
    await context.close();
  }
});

test('the rotational sliders and the torque push: each changes exactly its own parameter, and the orientation plot', { timeout: 8 * T_RUN }, async () => {
  // Held still, no payload: the tool's orientation answers the torque alone.
  const q = query([['robot.model', 'panda'], ['scenario', 'panda-free'], ['trajectory.amplitude', '[0,0,0]'], ['plant.payload_mass', '0']]);
  const { page, context, log } = await openPage(browser, q);
  const orientation = () => page.evaluate(() => document.querySelector('canvas[data-arm-plot="orientation"]').toDataURL());
  try {
    await armSettled(page);
    // The push beside its force: 0.5 N m about z from 0.5 s to the end.
    await page.click('#arm-push summary');
    assert.deepEqual(await moveArm(page, 'push.torque[2]', 0.5), ['push.torque[2]']);
    assert.deepEqual(await moveArm(page, 'push.start', 0.5), ['push.start']);
    let plot = await orientation();
    assert.deepEqual(await moveArm(page, 'push.duration', 4.5), ['push.duration']);
    assert.notEqual(await orientation(), plot, 'the torque push shows on the orientation plot');
    // One slider for the three axes; the per-axis sliders one click away.
    plot = await orientation();
    const soft = await armCsv(page);
    assert.deepEqual(await moveArm(page, 'impedance.rot_stiffness', 40), ['impedance.rot_stiffness[0]', 'impedance.rot_stiffness[1]', 'impedance.rot_stiffness[2]']);
    assert.notEqual(await orientation(), plot, 'K_o changes the orientation plot');
    const stiff = await armCsv(page);
    const peak = (rows) => Math.max(...rows.map((r) => Math.hypot(r.eo1, r.eo2, r.eo3)));
    assert.notEqual(peak(stiff), peak(soft), 'K_o changes e_o');
    plot = await orientation();
    assert.deepEqual(await moveArm(page, 'impedance.rot_mass', 0.5), ['impedance.rot_mass[0]', 'impedance.rot_mass[1]', 'impedance.rot_mass[2]']);
    assert.notEqual(await orientation(), plot, 'M_o changes the orientation plot');
    assert.deepEqual(await moveArm(page, 'controller.null_stiffness', 20), ['controller.null_stiffness']);
    // Under §19 the rotational spring acts on e_o = sin θ k against R_d: at rest K_o |e_o| = T.
    let n = await armRuns(page);
    await page.selectOption('#arm-controller-kind', 'classical');
    await armSettled(page, n);
    const at40 = eoAt(await armCsv(page), 4.9);
    assert.ok(Math.abs(at40 - 1e3 * (0.5 / 40)) < 0.05 * 12.5, `|e_o| at K_o = 40: ${at40} mrad`);
    assert.deepEqual(await moveArm(page, 'impedance.rot_stiffness', 10), ['impedance.rot_stiffness[0]', 'impedance.rot_stiffness[1]', 'impedance.rot_stiffness[2]']);
    const at10 = eoAt(await armCsv(page), 4.9);
    assert.ok(Math.abs(at10 - 1e3 * (0.5 / 10)) < 0.05 * 50, `|e_o| at K_o = 10: ${at10} mrad`);
    // The per-axis sliders, one click away. (A high B_o on the wrist's small inertia needs a
    // shorter step under §19 than the scenario's 1 ms: B_o,z = 20 chatters there, 3 does not.)
    const perAxis = 'input[data-arm-param="impedance.rot_damping[2]"]';
    assert.ok(await page.locator(perAxis).isHidden(), 'the per-axis slider is folded away');
    await page.click(`details:has(${perAxis}) summary`);
    plot = await orientation();
    assert.deepEqual(await moveArm(page, 'impedance.rot_damping[2]', 3), ['impedance.rot_damping[2]']);
    assert.notEqual(await orientation(), plot, 'B_o z changes the orientation plot');
    assert.deepEqual(await moveArm(page, 'controller.null_damping', 12), ['controller.null_damping']);
    await page.locator('#arm-push').scrollIntoViewIfNeeded();
    await shot(page, 'panda-rotational');
    assert.deepEqual(log.pageErrors, []);
  } finally {
    await context.close();
  }
});

test('the Sweep panel of the Panda: a 3-run grid on the workers equals impedance-lab sweep --grid', { timeout: 4 * T_RUN }, async () => {
  const grid = 'plant.payload_mass=0:2:3';
  const dir = mkdtempSync(path.join(os.tmpdir(), 'impedance-arm-sweep-'));
  const { page, context, log } = await openPage(browser, '?robot.model=panda&scenario=panda-free');
  try {
    const out = path.join(dir, 'sweep.csv');
    execFileSync(process.env.IMPEDANCE_CLI, ['sweep', '--scenario', 'panda-free', '--grid', grid, '--out', out], { stdio: ['ignore', 'ignore', 'inherit'] });
    const expected = readFileSync(out);
    await armSettled(page);
    await page.locator('#arm-sweep').scrollIntoViewIfNeeded();
    await page.selectOption('#arm-sweep-path', 'plant.payload_mass');
    const type = (sel, v) => page.evaluate(([s, x]) => {
      const el = document.querySelector(s);
      el.value = x;
      el.dispatchEvent(new Event('change', { bubbles: true }));
    }, [sel, v]);
    await type('#arm-sweep-start', '0');
    await type('#arm-sweep-stop', '2');
    await type('#arm-sweep-count', '3');
    await page.click('#arm-sweep-run');
    await page.waitForFunction(() => ['done', 'failed'].includes(window.__impedanceLab.armSweep.state), null, { timeout: 3 * T_RUN });
    const s = await page.evaluate(() => ({ ...window.__impedanceLab.armSweep, csv: window.__impedanceLab.armSweep.csv() }));
    assert.equal(s.state, 'done', s.message);
    assert.deepEqual([s.done, s.total], [3, 3]);
    assert.equal(s.csv, expected.toString('utf8'), `the page's sweep CSV differs from the CLI's at ${firstDifference(Buffer.from(s.csv), expected)}`);
    // The metric column on the page is the CLI's, run by run (and it varies with the payload).
    const head = expected.toString('utf8').split('\n')[0].split(',');
    const at = head.indexOf('max_error_after_50ms_mm');
    const want = expected.toString('utf8').trim().split('\n').slice(1).map((l) => l.split(',')[at]);
    const shown = await page.$$eval('#arm-sweep-table tbody tr td:nth-child(2)', (t) => t.map((x) => x.textContent));
    assert.equal(shown.length, 3);
    // The table shows 6 significant digits of each (the CSV above keeps them all).
    shown.forEach((x, k) => assert.ok(Math.abs(Number(x) - Number(want[k])) <= 5e-6 * Math.abs(Number(want[k])), `run ${k}: ${x} against ${want[k]}`));
    assert.equal(new Set(want).size, 3, `the payload changes the metric: ${want}`);
    const got = await download(page, '#arm-sweep-csv');
    assert.ok(got.bytes.equals(expected), 'the exported CSV is the CLI\'s');
    await shot(page, 'panda-sweep');
    assert.deepEqual(log.pageErrors, []);
  } finally {
    rmSync(dir, { recursive: true, force: true });
    await context.close();
  }
});
