// The lab (issue 10): hands-on mode (a drag pulls the end effector, it springs back, a stiffer K
// yields less, pause and reset, a divergence stops the loop), the anatomy of (47) (switching a
// term off changes the run and on restores it; the assumptions and impedance panels), every
// lesson step (it loads, highlights its plot, and its question reveals the answer), and
// presenter mode (no overflow at 1024x768, the step's controls only). Screenshots of each go to
// tests/e2e/out/; the hands-on frames' work is written to out/handson-frames.json (a report,
// never a failure: speed belongs to benchmarks).
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { writeFileSync } from 'node:fs';
import path from 'node:path';
import {
  launch, openPage, shot, waitIdle, waitExact, setSlider, redrawAfter, snapshot, changed, cliRun, OUT_DIR, T_RUN,
} from './helpers.mjs';

/** The hand spring's stiffness, N/m (crates/web/src/handson.rs HAND_STIFFNESS). */
const HAND = 500;
/** Springs in series: the share of the pointer's offset the arm follows against Kd (and a wall). */
const follows = (...arm) => HAND / (HAND + arm.reduce((a, b) => a + b, 0));

let browser;
before(async () => {
  browser = await launch();
});
after(async () => {
  await browser?.close();
});

const SIZES = [
  [1600, 1000],
  [1280, 720],
  [1024, 768],
  [390, 844],
];

/** The hands-on loop's published state. */
const live = (page) => page.evaluate(() => window.__impedanceLab.handsOn);

/** Waits until the loop's time passes `t` (simulated seconds). */
async function waitLiveTime(page, t) {
  await page.waitForFunction((x) => window.__impedanceLab.handsOn.t > x, t, { timeout: T_RUN });
}

/** Opens hands-on mode through its button and waits for the loop to rest at its held point. */
async function openHandsOn(page) {
  await page.getByRole('button', { name: /Hands-on/ }).click();
  await page.waitForFunction(() => window.__impedanceLab.handsOn.running === true, null, { timeout: T_RUN });
  await waitLiveTime(page, (await live(page)).t + 0.8);
}

/** The arm canvas's box, CSS px. */
async function armBox(page) {
  const b = await page.locator('canvas[data-live="arm"]').boundingBox();
  assert.ok(b && b.width > 100 && b.height > 100, `the arm canvas is on screen: ${JSON.stringify(b)}`);
  return b;
}

/**
 * Grabs the end effector, moves the pointer `dx` CSS px to the right, holds it for `hold`
 * simulated seconds and returns { rest, pulled, pointer } (end-effector positions in px) with the
 * pointer still down; `release()` lets go.
 */
async function pull(page, dx, hold, shotName) {
  const box = await armBox(page);
  const rest = (await live(page)).ee_px;
  await page.mouse.move(box.x + rest[0], box.y + rest[1]);
  await page.mouse.down();
  await page.mouse.move(box.x + rest[0] + dx, box.y + rest[1], { steps: 8 });
  await page.waitForFunction(() => window.__impedanceLab.handsOn.grabbed === true, null, { timeout: T_RUN });
  const t0 = (await live(page)).t;
  await waitLiveTime(page, t0 + hold);
  const state = await live(page);
  if (shotName) await shot(page, shotName);
  return { rest, pulled: state.ee_px, pointer: [rest[0] + dx, rest[1]], fe: state.fe };
}

test('hands-on: a drag pulls the end effector toward the pointer and it springs back after the release', { timeout: 3 * T_RUN }, async () => {
  const { page, context, log } = await openPage(browser, '?scenario=paper-1', { viewport: { width: 1280, height: 800 } });
  try {
    await openHandsOn(page);
    assert.equal(await page.locator('main.plots canvas[data-live]').count(), 5, 'the arm and four scrolling plots');
    const p = await pull(page, 80, 1.5, 'handson-pull');
    const moved = p.pulled[0] - p.rest[0];
    // The hand's 500 N/m in series with Kd = 100 N/m: the arm follows 500 / 600 of the 80 px.
    const want = 80 * follows(100);
    assert.ok(Math.abs(moved - want) <= 0.05 * want, `the end effector follows ${moved.toFixed(1)} px of 80 px: springs in series say ${want.toFixed(1)} px (5 %)`);
    assert.ok(Math.abs(p.pulled[1] - p.rest[1]) < 0.2 * moved, 'along the pull');
    assert.ok(p.fe[0] < -1, `the hand's force on the arm shows in Fe: ${p.fe}`);
    const t1 = (await live(page)).t;
    await page.mouse.up();
    await page.waitForFunction(() => window.__impedanceLab.handsOn.grabbed === false, null, { timeout: T_RUN });
    await waitLiveTime(page, t1 + 2);
    const back = (await live(page)).ee_px;
    assert.ok(Math.abs(back[0] - p.rest[0]) < 0.1 * moved, `springs back: ${back[0].toFixed(1)} px against rest ${p.rest[0].toFixed(1)} px`);
    await shot(page, 'handson-release');
    // Pause stops the loop's time, reset takes it back to zero.
    await page.click('#live-pause');
    await page.waitForFunction(() => window.__impedanceLab.handsOn.running === false, null, { timeout: T_RUN });
    const paused = (await live(page)).t;
    await page.waitForTimeout(400);
    assert.equal((await live(page)).t, paused, 'paused: the time stands still');
    await page.click('#live-pause');
    await page.click('#live-reset');
    await page.waitForFunction((t) => window.__impedanceLab.handsOn.t < t, paused, { timeout: T_RUN });
    // The speeds: 0.1x runs too.
    await page.selectOption('#live-speed', '0.1');
    const slow = (await live(page)).t;
    await waitLiveTime(page, slow + 0.05);
    // The frames' work and intervals, after the first five (the mode's first layout and canvases).
    const h = await live(page);
    const stats = (xs) => {
      const s = xs.slice(5).sort((a, b) => a - b);
      const q = (f) => s[Math.min(s.length - 1, Math.floor(f * s.length))];
      return { count: s.length, p50: q(0.5), p95: q(0.95), max: s[s.length - 1], over33: s.filter((x) => x > 33).length };
    };
    const report = { first: h.workMs[0], work: stats(h.workMs), interval: stats(h.intervalMs) };
    writeFileSync(path.join(OUT_DIR, 'handson-frames.json'), JSON.stringify(report, null, 1));
    const f = (x) => `${x.toFixed(1)} ms`;
    console.log(`# hands-on frames (report only): work p50 ${f(report.work.p50)}, p95 ${f(report.work.p95)}, max ${f(report.work.max)} (first frame ${f(report.first)}); interval p50 ${f(report.interval.p50)}, max ${f(report.interval.max)}, ${report.interval.over33} of ${report.interval.count} over 33 ms`);
    assert.deepEqual(log.pageErrors, [], 'no page error');
    assert.deepEqual(log.consoleErrors, [], 'no console error');
  } finally {
    await context.close();
  }
});

test('hands-on: a stiffer K gives a smaller displacement for the same pull, at once on the running loop', { timeout: 3 * T_RUN }, async () => {
  const { page, context, log } = await openPage(browser, '?scenario=paper-1', { viewport: { width: 1280, height: 800 } });
  try {
    await openHandsOn(page);
    const soft = await pull(page, 80, 1.5);
    await page.mouse.up();
    await waitLiveTime(page, (await live(page)).t + 2);
    const t = (await live(page)).t;
    await setSlider(page, 'impedance.stiffness', 1000);
    assert.ok((await live(page)).t >= t, 'the loop carries on: no restart');
    await waitLiveTime(page, t + 1);
    const stiff = await pull(page, 80, 1.5, 'handson-stiff');
    await page.mouse.up();
    const a = soft.pulled[0] - soft.rest[0];
    const b = stiff.pulled[0] - stiff.rest[0];
    // Springs in series: (500 / 1500) / (500 / 600) = 0.4 of the soft arm's displacement.
    const want = follows(1000) / follows(100);
    assert.ok(Math.abs(b / a - want) <= 0.05 * want, `Kd = 1000 N/m yields ${b.toFixed(1)} px, Kd = 100 N/m ${a.toFixed(1)} px: a ratio of ${(b / a).toFixed(3)}, springs in series say ${want.toFixed(3)} (5 %)`);
    assert.ok(Math.abs(b - 80 * follows(1000)) <= 0.05 * 80 * follows(1000), `Kd = 1000 N/m: ${b.toFixed(1)} px of 80`);
    assert.deepEqual(log.pageErrors, [], 'no page error');
  } finally {
    await context.close();
  }
});

test('hands-on: a touch drag pulls the arm, and it springs back when the finger lifts', { timeout: 3 * T_RUN }, async () => {
  const { page, context, log } = await openPage(browser, '?scenario=paper-1', { viewport: { width: 390, height: 844 }, hasTouch: true });
  try {
    await openHandsOn(page);
    const box = await armBox(page);
    await page.locator('canvas[data-live="arm"]').scrollIntoViewIfNeeded();
    const b = await page.locator('canvas[data-live="arm"]').boundingBox();
    const rest = (await live(page)).ee_px;
    const [x0, y0] = [b.x + rest[0], b.y + rest[1]];
    const dx = 0.25 * box.width;
    // Playwright's touchscreen only taps: the drag is the same touch input through the browser's
    // own protocol (Input.dispatchTouchEvent), which the page sees as touch pointer events.
    const cdp = await context.newCDPSession(page);
    const touch = (type, x, y) => cdp.send('Input.dispatchTouchEvent', { type, touchPoints: type === 'touchEnd' ? [] : [{ x, y }] });
    await touch('touchStart', x0, y0);
    for (let i = 1; i <= 8; i++) await touch('touchMove', x0 + (dx * i) / 8, y0);
    await page.waitForFunction(() => window.__impedanceLab.handsOn.grabbed === true, null, { timeout: T_RUN });
    await waitLiveTime(page, (await live(page)).t + 1.5);
    const pulled = (await live(page)).ee_px;
    await shot(page, 'handson-touch-390x844');
    const moved = pulled[0] - rest[0];
    const want = dx * follows(100);
    assert.ok(Math.abs(moved - want) <= 0.05 * want, `a touch drag of ${dx.toFixed(1)} px pulls the arm ${moved.toFixed(1)} px: springs in series say ${want.toFixed(1)} px (5 %)`);
    await touch('touchEnd');
    await page.waitForFunction(() => window.__impedanceLab.handsOn.grabbed === false, null, { timeout: T_RUN });
    await waitLiveTime(page, (await live(page)).t + 2);
    const back = (await live(page)).ee_px;
    assert.ok(Math.abs(back[0] - rest[0]) < 0.1 * moved, `springs back: ${back[0].toFixed(1)} px against rest ${rest[0].toFixed(1)} px`);
    assert.deepEqual(log.pageErrors, [], 'no page error');
  } finally {
    await context.close();
  }
});

test('hands-on: a divergence stops the loop with its message; the tab stays responsive', { timeout: 3 * T_RUN }, async () => {
  const { page, context, log } = await openPage(browser, '?scenario=paper-3&mode=hands-on', { viewport: { width: 1280, height: 800 } });
  try {
    await page.waitForFunction(() => window.__impedanceLab.handsOn.running === true, null, { timeout: T_RUN });
    await page.check('#live-paper');
    await page.locator('#sampled-loop').scrollIntoViewIfNeeded();
    await page.check('#sampled-loop');
    await page.locator('#p-rate').evaluate((el) => {
      el.value = '4'; // 250 Hz
      el.dispatchEvent(new Event('input', { bubbles: true }));
      el.dispatchEvent(new Event('change', { bubbles: true }));
    });
    await page.waitForFunction(() => /^Divergence/.test(window.__impedanceLab.handsOn.error || ''), null, { timeout: T_RUN });
    const s = await live(page);
    assert.equal(s.running, false, 'stopped');
    await page.waitForFunction(() => /Stopped/.test(document.querySelector('#live-status').textContent), null, { timeout: T_RUN });
    assert.match(await page.textContent('#live-status'), /Divergence/, 'the status says what happened');
    assert.match(await page.textContent('#rate-verdict'), /unstable/, 'the linear model agrees');
    await shot(page, 'handson-divergence');
    // Back to 1 kHz and reset: it runs again.
    await page.locator('#p-rate').evaluate((el) => {
      el.value = '2';
      el.dispatchEvent(new Event('change', { bubbles: true }));
    });
    await page.click('#live-reset');
    await page.waitForFunction(() => window.__impedanceLab.handsOn.running === true && !window.__impedanceLab.handsOn.error, null, { timeout: T_RUN });
    assert.deepEqual(log.pageErrors, [], 'no page error');
  } finally {
    await context.close();
  }
});

test('hands-on mode at four sizes: no overflow, the arm on screen', { timeout: 4 * T_RUN }, async () => {
  for (const [w, h] of SIZES) {
    const { page, context, log } = await openPage(browser, '?scenario=paper-3', { viewport: { width: w, height: h } });
    try {
      await openHandsOn(page);
      await page.click('#live-demo');
      await page.waitForFunction(() => window.__impedanceLab.handsOn.grabbed === true, null, { timeout: T_RUN });
      await waitLiveTime(page, (await live(page)).t + 1);
      await shot(page, `handson-${w}x${h}`);
      const o = await overflow(page);
      assert.deepEqual(o, [], `${w}x${h}: nothing sticks out sideways`);
      assert.deepEqual(log.pageErrors, [], 'no page error');
    } finally {
      await context.close();
    }
  }
});

/** Elements sticking out of the viewport sideways. */
function overflow(page) {
  return page.evaluate(() => {
    const w = document.documentElement.clientWidth;
    const out = [];
    if (document.documentElement.scrollWidth > w) out.push(`scrollWidth ${document.documentElement.scrollWidth} > ${w}`);
    for (const el of document.querySelectorAll('body *')) {
      const r = el.getBoundingClientRect();
      if (r.width === 0 || r.height === 0) continue;
      if (r.right > w + 0.5 || r.left < -0.5) out.push(`${el.tagName.toLowerCase()}#${el.id}.${el.className}: ${r.left.toFixed(0)}..${r.right.toFixed(0)}`);
    }
    return out.slice(0, 10);
  });
}

test('the anatomy of (47): switching a term off changes the run, on restores its value', { timeout: 4 * T_RUN }, async () => {
  const { page, context, log } = await openPage(browser, '?scenario=paper-1&controller.gamma=40');
  try {
    await waitIdle(page);
    for (const name of ['terms1', 'terms2']) {
      const spec = (await page.evaluate(() => window.__impedanceLab.plots)).find((p) => p.name === name);
      assert.ok(spec && /terms of \(47\)/.test(spec.title), `${name}: titled "terms of (47)"`);
      assert.deepEqual(spec.series.map((s) => s.column.replace(/\d$/, '')), ['tm', 'tf', 'tg', 'u', 'ur'], `${name}: five terms`);
    }
    const shown = (p) => page.evaluate((x) => window.__impedanceLab.shownParam(x), p);
    const cases = [
      ['term-u', 'controller.rho', '0.1', '0.0'],
      ['term-gamma', 'controller.gamma', '40.0', '0.0'],
      ['term-ur', 'controller.eta', '2.0', '0.0'],
      ['term-model', 'controller.model_feedforward', 'true', 'false'],
    ];
    for (const [id, p, on, off] of cases) {
      assert.equal(await shown(p), on, `${p} before`);
      const before = await snapshot(page);
      await page.locator(`#${id}`).scrollIntoViewIfNeeded();
      await redrawAfter(page, () => page.uncheck(`#${id}`));
      await waitIdle(page);
      assert.equal(await shown(p), off, `${id} off sets ${p}`);
      const after = await snapshot(page);
      const diff = changed(before, after);
      assert.ok(diff.includes('terms1') && diff.includes('error'), `${id} off changes the run: ${diff}`);
      if (id === 'term-u') await shot(page, 'anatomy-u-off');
      await redrawAfter(page, () => page.check(`#${id}`));
      await waitIdle(page);
      assert.equal(await shown(p), on, `${id} on restores ${p} = ${on}`);
    }
    // The assumptions: the bound |p - p^| <= rho fails with the paper's model, holds with a perfect one.
    assert.match(await page.textContent('#assumption-verdict'), /does not hold/);
    assert.equal(await page.textContent('#param-error'), '2.395');
    // The impedance panel: free space determines no axis.
    assert.equal(await page.locator('#impedance tr.undetermined').count(), 2, 'no force: both axes greyed');
    await page.locator('#assumptions').scrollIntoViewIfNeeded();
    await shot(page, 'anatomy-panels');
    assert.deepEqual(log.pageErrors, [], 'no page error');
  } finally {
    await context.close();
  }
  const perfect = '?scenario=paper-3&estimate.l1=0.38&estimate.l2=0.29&estimate.m1=1.4&estimate.m2=0.8&estimate.g=9.8&wall.stiffness=5000';
  const p2 = await openPage(browser, perfect);
  try {
    await waitIdle(p2.page);
    assert.match(await p2.page.textContent('#assumption-verdict'), /The bound holds/);
    await p2.page.waitForFunction(() => document.querySelectorAll('#impedance tbody tr').length === 2, null, { timeout: T_RUN });
    const x = await p2.page.evaluate(() => {
      const tr = document.querySelector('#impedance tr[data-axis="0"]');
      return { undetermined: tr.classList.contains('undetermined'), text: tr.textContent };
    });
    assert.equal(x.undetermined, false, `a stiff wall determines the x axis: ${x.text}`);
    // The achieved impedance is the CLI's fit of the same run, as the panel writes it.
    const sets = [...new URLSearchParams(perfect)].filter(([k]) => k !== 'scenario');
    const m = JSON.parse((await cliRun('paper-3', sets, ['metrics'])).metrics.toString('utf8'));
    const a = m.apparent_impedance[0];
    assert.ok(Math.abs(a.stiffness - 100) < 3, `the CLI's fit: K = ${a.stiffness} near the desired 100 N/m`);
    for (const [want, got] of [[1, a.mass], [60, a.damping], [100, a.stiffness]]) {
      assert.ok(x.text.includes(`${want} / ${got.toFixed(1)}`), `the panel shows ${want} / ${got.toFixed(1)}: ${x.text}`);
    }
    await p2.page.locator('#impedance').scrollIntoViewIfNeeded();
    await shot(p2.page, 'anatomy-impedance-determined');
  } finally {
    await p2.context.close();
  }
});

/** Waits for the run of a lesson step to be on screen (the exact run, or the live loop). */
async function waitStep(page, name, step) {
  await page.waitForFunction(
    ([n, s]) => {
      const l = window.__impedanceLab.lesson;
      return !!l && l.name === n && l.step === s && !!document.querySelector(`#lesson-card[data-step="${s}"]`);
    },
    [name, step],
    { timeout: T_RUN },
  );
  const mode = await page.evaluate(() => window.__impedanceLab.lesson.mode);
  if (mode === 'hands-on') {
    await page.waitForFunction(() => window.__impedanceLab.handsOn.running === true, null, { timeout: T_RUN });
  } else {
    await waitIdle(page);
  }
  return mode;
}

/** Whether a shown JSON text equals an expected one (numbers compared as numbers). */
/** JSON, or the text itself for a name written bare (`controller.kind` = adaptive). */
function parsed(t) {
  try {
    return JSON.parse(t);
  } catch {
    return t;
  }
}

function sameJson(a, b) {
  const x = parsed(a);
  const y = parsed(b);
  return JSON.stringify(x) === JSON.stringify(y) || (Array.isArray(x) && Array.isArray(y) && x.length === y.length && x.every((v, i) => v === y[i]));
}

// Every chart on screen keeps a readable drawing area: its canvas's data-plot-area (the plotting
// area inside the title, the legend and the axes, CSS px, written by the page at each drawing)
// at least PLOT_AREA_MIN px high. A projector's layout that squeezes a plot under a banner, a
// second plot or a panel (or a legend of three rows) fails here. A canvas without a run to show
// (a step whose setup diverges at once: "No run to show yet") has no plotting area ("none").
const PLOT_AREA_MIN = 150;

async function plotAreas(page, where) {
  const read = () => page.evaluate(() => [...document.querySelectorAll('canvas[data-plot], canvas[data-live]')]
    .filter((c) => c.dataset.plot !== 'arm' && c.dataset.live !== 'arm' && c.checkVisibility() && c.clientHeight > 0)
    .filter((c) => c.dataset.plotArea !== 'none')
    .map((c) => ({ plot: c.dataset.plot || c.dataset.live, css: c.clientHeight, area: c.dataset.plotArea || null })));
  // The canvases are drawn again once the layout settles (a resize redraws): wait for that; a
  // wait that ends without it is not a pass, the areas read then are the verdict.
  await page.waitForFunction((min) => [...document.querySelectorAll('canvas[data-plot], canvas[data-live]')]
    .filter((c) => c.dataset.plot !== 'arm' && c.dataset.live !== 'arm' && c.checkVisibility() && c.clientHeight > 0)
    .every((c) => {
      if (c.dataset.plotArea === 'none') return true;
      const h = Number((c.dataset.plotArea || '').split(' ')[1]);
      return h >= min && h <= c.clientHeight;
    }), PLOT_AREA_MIN, { timeout: 5000 }).catch(() => {});
  const areas = await read();
  // The area lies inside its canvas: one larger than the canvas on screen was drawn for
  // another layout, and does not count.
  return areas
    .filter((a) => { const h = Number((a.area || '').split(' ')[1]); return !(h >= PLOT_AREA_MIN && h <= a.css); })
    .map((a) => `${where}: plot ${a.plot}: drawing area ${a.area ?? 'not drawn'} px in a canvas ${a.css} px high`);
}

test('the lessons: a list of at least eleven; every step, in presenter mode at 1024x768, loads, highlights its plot and reveals its answer', { timeout: 90 * T_RUN }, async () => {
  const { page, context } = await openPage(browser, '', { viewport: { width: 1280, height: 800 } });
  let names;
  try {
    names = await page.evaluate(() => window.__impedanceLab.lessons);
    assert.ok(names.length >= 11, `eleven lessons or more: ${names}`);
    // The list gives each lesson's objectives.
    const objectives = await page.locator('#lesson-list .objectives').count();
    assert.equal(objectives, names.length, 'every lesson lists its objectives');
    await page.getByRole('button', { name: 'Lessons' }).click();
    assert.equal(await page.locator('#lesson-list .lesson-open').count(), names.length, 'the list shows every lesson');
    await shot(page, 'lessons-list');
    await page.click(`.lesson-open[data-lesson="${names[0]}"]`);
    await waitStep(page, names[0], 1);
    assert.match(page.url(), new RegExp(`lesson=${names[0]}&step=1`), 'the URL names the step');
  } finally {
    await context.close();
  }
  const squeezed = [];
  for (const name of names) {
    for (let step = 1; ; step++) {
      const { page, context, log } = await openPage(browser, `?lesson=${name}&step=${step}&present=1`, { viewport: { width: 1024, height: 768 }, wait: false });
      try {
        await page.waitForFunction(() => document.body.dataset.ready === '1', null, { timeout: T_RUN });
        const mode = await waitStep(page, name, step);
        const info = await page.evaluate(() => window.__impedanceLab.lesson);
        // What to look at is highlighted (and veiled until the pick when the run shows the answer).
        const looks = await page.evaluate(() => [...document.querySelectorAll('.card.highlight')].filter((el) => el.checkVisibility()).map((el) => el.dataset.card));
        assert.ok(looks.length > 0, `${name} ${step}: a highlighted plot or panel`);
        const veiled = await page.locator('.card.veiled').count();
        assert.equal(veiled > 0, info.veils, `${name} ${step}: veiled until the pick: ${info.veils}`);
        assert.ok((await page.textContent('#lesson-text')).length > 20, 'the step has its text');
        if (info.kind !== 'choice') {
          // A numeric prediction or a design task (course.test.mjs grades them right and wrong):
          // its input on the projector's screen, and a wrong answer graded so.
          const input = info.kind === 'numeric' ? '#lesson-number' : '#lesson-check-task';
          for (const sel of ['#lesson-question', input]) {
            const b = await page.locator(sel).first().boundingBox();
            assert.ok(b && b.y >= 0 && b.y + b.height <= 768.5, `${name} ${step}: ${sel} on screen at 1024x768: ${JSON.stringify(b)}`);
          }
          if (info.kind === 'numeric') {
            await page.fill('#lesson-number', '-1000');
            await page.click('#lesson-predict');
            await page.waitForSelector('#lesson-explain', { timeout: T_RUN });
            const explain = await page.textContent('#lesson-explain');
            assert.match(explain, /^Not quite\. The run gives /, `${name} ${step}: ${explain}`);
            assert.doesNotMatch(explain, /[{}]|could not be computed|NaN/, `${name} ${step}: a filled-in explanation: ${explain}`);
            assert.equal(await page.locator('.card.veiled').count(), 0, 'nothing veiled once typed');
          } else {
            await page.click('#lesson-check-task');
            await page.waitForSelector('#lesson-task-verdict[data-met="false"]', { timeout: T_RUN });
          }
          await shot(page, `lesson-${name}-${step}-present-1024x768`);
          squeezed.push(...(await plotAreas(page, `${name} ${step}`)));
          assert.deepEqual(log.pageErrors, [], 'no page error');
          if (!(await page.locator('#lesson-next').count())) break;
          continue;
        }
        // The projector shows the question and its first choice without scrolling.
        for (const sel of ['#lesson-question', '#lesson-card .choice']) {
          const b = await page.locator(sel).first().boundingBox();
          assert.ok(b && b.y >= 0 && b.y + b.height <= 768.5, `${name} ${step}: ${sel} on screen at 1024x768: ${JSON.stringify(b)}`);
        }
        // The pick: the right answer on odd steps, a wrong one on even steps.
        const choices = await page.locator('#lesson-card .choice').count();
        const pickN = step % 2 === 1 ? info.answer : (info.answer % choices) + 1;
        await page.click(`#lesson-card .choice[data-choice-index="${pickN}"]`);
        await page.waitForSelector('#lesson-explain', { timeout: T_RUN });
        const explain = await page.textContent('#lesson-explain');
        assert.ok(explain.startsWith(pickN === info.answer ? 'Right.' : 'Not quite.'), `${name} ${step}: the verdict: ${explain}`);
        // The explanation's numbers are filled in from the step's runs (the engine's template).
        assert.doesNotMatch(explain, /[{}]|could not be computed|NaN/, `${name} ${step}: a filled-in explanation: ${explain}`);
        if (name === 'contact-force' && step === 1) {
          await waitIdle(page);
          const steady = await page.evaluate(() => {
            const tr = [...document.querySelectorAll('#metrics tbody tr')].find((r) => /steady Fe1/.test(r.textContent));
            return tr ? tr.querySelector('td').textContent.trim() : null;
          });
          assert.ok(steady && explain.includes(`settles at ${steady} N`), `the explanation quotes the run's steady force ${steady}: ${explain}`);
        }
        assert.equal(await page.locator(`#lesson-card .choice.right[data-choice-index="${info.answer}"]`).count(), 1, 'the answer is marked');
        assert.equal(await page.locator('.card.veiled').count(), 0, 'nothing veiled after the pick');
        // The run shows it: the reveal's parameters are in the run on screen (or the live loop pulls).
        const reveal = Object.entries(info.reveal);
        if (mode === 'runs' && reveal.length > 0) {
          await page.waitForFunction(
            // The final run only: a preview of the reveal (a 1 ms step) may diverge where the
            // exact run does not, so an error counts once nothing is left to compute.
            (pairs) => window.__impedanceLab.idle() && (pairs.every(([p, v]) => {
              const j = (t) => { try { return JSON.parse(t); } catch { return t; } };
              const s = window.__impedanceLab.shownParam(p);
              return s !== null && JSON.stringify(j(s)) === JSON.stringify(j(v)) || (s !== null && Number(j(s)) === Number(j(v)));
            }) || /Divergence/.test(document.querySelector('#error').textContent)),
            reveal,
            { timeout: T_RUN },
          );
          for (const [p, v] of reveal) {
            const err = await page.textContent('#error');
            if (/Divergence/.test(err)) {
              assert.match(explain, /diverge/i, `${name} ${step}: a divergence the explanation announces`);
              continue;
            }
            const s = await page.evaluate((x) => window.__impedanceLab.shownParam(x), p);
            assert.ok(sameJson(s, v) || Number(parsed(s)) === Number(parsed(v)), `${name} ${step}: ${p} = ${s}, revealed ${v}`);
          }
        }
        if (mode === 'hands-on') {
          await page.waitForFunction(() => window.__impedanceLab.handsOn.grabbed === true, null, { timeout: T_RUN });
          await waitLiveTime(page, (await live(page)).t + 1.5);
        }
        await shot(page, `lesson-${name}-${step}-present-1024x768`);
        squeezed.push(...(await plotAreas(page, `${name} ${step}`)));
        assert.deepEqual(log.pageErrors, [], 'no page error');
        const last = !(await page.locator('#lesson-next').count());
        if (last) break;
      } finally {
        await context.close();
      }
    }
  }
  // After the whole walk, so that one run lists every squeezed plot (and leaves every screenshot).
  assert.deepEqual(squeezed, [], `every plot on the projector keeps a drawing area of ${PLOT_AREA_MIN} px or more`);
});

test('a lesson\'s objectives, the teacher\'s switch (answer and notes) and its printable page', { timeout: 4 * T_RUN }, async () => {
  const { page, context, log } = await openPage(browser, '?lesson=real-robot&step=3', { viewport: { width: 1280, height: 800 }, wait: false });
  try {
    await page.waitForFunction(() => document.body.dataset.ready === '1', null, { timeout: T_RUN });
    await waitStep(page, 'real-robot', 3);
    const info = await page.evaluate(() => window.__impedanceLab.lesson);
    await page.click('#lesson-objectives summary');
    assert.match(await page.textContent('#lesson-objectives'), /μ_max/, 'the objectives name the hold\'s rule');
    assert.match(await page.textContent('#lesson-objectives'), /Take first: Contact/, 'and the lesson to take first');
    assert.equal(await page.locator('#lesson-teacher').count(), 0, 'no answer before the switch');
    await page.click('#lesson-teacher-switch');
    assert.equal(await page.getAttribute('#lesson-teacher-switch', 'aria-pressed'), 'true');
    assert.match(await page.textContent('#lesson-teacher'), new RegExp(`^Answer: ${info.answer}\\.`), 'the answer, by number');
    assert.match(await page.textContent('#lesson-teacher'), /Common mistakes/, 'the teacher\'s notes');
    assert.equal(await page.locator(`#lesson-card .choice.key[data-choice-index="${info.answer}"]`).count(), 1, 'the answer marked for the teacher');
    await shot(page, 'lesson-teacher');
    await page.click('#lesson-print');
    await page.waitForSelector('#lesson-printable');
    const steps = await page.locator('#lesson-printable .print-step').count();
    assert.equal(steps, 8, 'every step on the printable page');
    assert.equal(await page.locator('#lesson-printable .answer-key').count(), 8, 'with the answers, the teacher\'s switch being on');
    await page.emulateMedia({ media: 'print' });
    await shot(page, 'lesson-printable', { fullPage: true });
    await page.emulateMedia({ media: 'screen' });
    await page.click('#lesson-print-close');
    assert.equal(await page.locator('#lesson-printable').count(), 0, 'closed');
    assert.deepEqual(log.pageErrors, [], 'no page error');
  } finally {
    await context.close();
  }
});

test('presenter mode at 1024x768: no overflow, large type, the step\'s controls only', { timeout: 6 * T_RUN }, async () => {
  for (const [w, h] of SIZES) {
    const { page, context, log } = await openPage(browser, '?lesson=contact-force&step=1&present=1', { viewport: { width: w, height: h }, wait: false });
    try {
      await page.waitForFunction(() => document.body.dataset.ready === '1', null, { timeout: T_RUN });
      await waitStep(page, 'contact-force', 1);
      assert.equal(await page.getByRole('button', { name: 'Presenter' }).getAttribute('aria-pressed'), 'true');
      assert.deepEqual(await overflow(page), [], `${w}x${h}: nothing sticks out sideways`);
      const font = await page.evaluate(() => parseFloat(getComputedStyle(document.querySelector('#lesson-text')).fontSize));
      assert.ok(font >= 19, `large type: ${font} px`);
      const visible = await page.evaluate(() =>
        [...document.querySelectorAll('aside input[type=range]')].filter((el) => el.checkVisibility()).map((el) => el.dataset.param || el.id),
      );
      assert.deepEqual(visible.sort(), ['impedance.stiffness', 'wall.stiffness'], 'only the step\'s controls');
      if (w === 1024) {
        // The step and the highlighted plot on one screen, nothing clipped.
        for (const sel of ['#lesson-text', '#lesson-question', '#lesson-card .choices', '.card.highlight canvas']) {
          const b = await page.locator(sel).first().boundingBox();
          assert.ok(b && b.y >= 0 && b.y + b.height <= h + 0.5 && b.x >= 0 && b.x + b.width <= w + 0.5, `${sel} on screen at 1024x768: ${JSON.stringify(b)}`);
        }
        const clipped = await page.evaluate(() =>
          [...document.querySelectorAll('#lesson-card *')].filter((el) => el.scrollWidth > el.clientWidth + 1 && getComputedStyle(el).overflowX !== 'visible').map((el) => el.tagName),
        );
        assert.deepEqual(clipped, [], 'no clipped text in the step');
        await page.click('#lesson-card .choice[data-choice-index="2"]');
        await page.waitForSelector('#lesson-explain', { timeout: T_RUN });
        await shot(page, 'presenter-1024x768');
        const b = await page.locator('#lesson-explain').boundingBox();
        assert.ok(b.y + b.height <= h + 0.5, `the explanation on screen too: ${JSON.stringify(b)}`);
      } else {
        await shot(page, `presenter-${w}x${h}`);
      }
      assert.deepEqual(log.pageErrors, [], 'no page error');
    } finally {
      await context.close();
    }
  }
  // A hands-on step in presenter mode: the arm gets the room to be grabbed.
  {
    const { page, context, log } = await openPage(browser, '?lesson=feel-impedance&step=1&present=1', { viewport: { width: 1024, height: 768 }, wait: false });
    try {
      await page.waitForFunction(() => document.body.dataset.ready === '1', null, { timeout: T_RUN });
      await waitStep(page, 'feel-impedance', 1);
      assert.deepEqual(await overflow(page), [], 'hands-on in presenter mode: nothing sticks out sideways');
      const arm = await armBox(page);
      assert.ok(arm.height >= 250 && arm.y + arm.height <= 768, `the arm canvas is large and on screen: ${JSON.stringify(arm)}`);
      await page.click('#lesson-card .choice[data-choice-index="2"]');
      await page.waitForFunction(() => window.__impedanceLab.handsOn.grabbed === true, null, { timeout: T_RUN });
      await waitLiveTime(page, (await live(page)).t + 1.5);
      await shot(page, 'presenter-hands-on-1024x768');
      assert.deepEqual(log.pageErrors, [], 'no page error');
    } finally {
      await context.close();
    }
  }
  // The Presenter control switches it on a plain page.
  const { page, context } = await openPage(browser, '?scenario=paper-3', { viewport: { width: 1024, height: 768 } });
  try {
    await page.getByRole('button', { name: 'Presenter' }).click();
    await page.waitForFunction(() => document.querySelector('#app').classList.contains('present'));
    assert.match(page.url(), /present=1/);
    assert.deepEqual(await overflow(page), [], 'presenter without a lesson: no overflow');
    await shot(page, 'presenter-no-lesson-1024x768');
  } finally {
    await context.close();
  }
});
