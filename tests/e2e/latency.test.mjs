// Slider-to-redraw latency: keyboard steps and mouse drags on a slider, the page's own latency
// records (window.__impedanceLab.exactLatencies for exact runs, .latencies for previews: from the
// earliest input a run answers to its canvases on screen drawn), their p50 and p95 apart, and the
// main thread's long tasks (over 50 ms) while the slider moves, into tests/e2e/out/latency.json.
// The figures are reported, never asserted (speed belongs to benchmarks); what is asserted can
// fail: every answered input was recorded, the page comes to rest, and the final redraw is the
// exact run of the slider's final value on every canvas.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { writeFileSync } from 'node:fs';
import { loadavg } from 'node:os';
import path from 'node:path';
import {
  launch, mouseDrag, openPage, sliderSel, sliderValue, sameNumber, waitIdle, plotSpecs, percentile, text, OUT_DIR, T_RUN,
} from './helpers.mjs';

const SLIDER = 'controller.gamma';

let browser;
before(async () => {
  browser = await launch();
});
after(async () => {
  await browser?.close();
});

const pause = (ms) => new Promise((r) => setTimeout(r, ms));

/** The page at rest shows the exact run of the slider's value, drawn on every canvas. */
async function assertFinal(page, canvases, when) {
  await waitIdle(page);
  const lab = await page.evaluate((p) => ({
    exact: window.__impedanceLab.exact,
    shown: window.__impedanceLab.shownParam(p),
    last: window.__impedanceLab.lastRedraw,
  }), SLIDER);
  const value = await sliderValue(page, SLIDER);
  assert.equal(lab.exact, true, `${when}: the exact run`);
  assert.ok(sameNumber(lab.shown, value), `${when}: the run on screen has gamma ${lab.shown}, the slider ${value}`);
  assert.equal(lab.last.reason, 'run', `${when}: the last redraw is the run's`);
  assert.deepEqual([...lab.last.canvases].sort(), [...canvases].sort(), `${when}: every canvas drawn`);
  assert.equal(await text(page, '#error'), '', `${when}: no error`);
}

/** p50, p95 and max of a list of ms. */
function figures(list) {
  const sorted = [...list].sort((a, b) => a - b);
  return {
    count: sorted.length,
    p50: percentile(sorted, 50),
    p95: percentile(sorted, 95),
    max: sorted.length ? sorted[sorted.length - 1] : null,
    latencies: list,
  };
}

test('slider-to-redraw latency (figures reported; correctness asserted)', { timeout: 5 * T_RUN }, async () => {
  const { page, context } = await openPage(browser);
  try {
    const canvases = (await plotSpecs(page)).map((p) => p.name);
    // Tasks over 50 ms on the main thread from now on (the page must never block that long).
    await page.evaluate(() => {
      window.__longTasks = [];
      new PerformanceObserver((l) => {
        for (const e of l.getEntries()) window.__longTasks.push(e.duration);
      }).observe({ type: 'longtask' });
    });
    const counts = () => page.evaluate(() => ({
      exact: window.__impedanceLab.exactLatencies.length,
      preview: window.__impedanceLab.latencies.length,
      runs: window.__impedanceLab.runs,
    }));
    const start = await counts();
    const slider = page.locator(sliderSel(SLIDER));
    await slider.scrollIntoViewIfNeeded();

    // 30 keyboard steps, about 50 ms apart (the pace of a held arrow key): 15 up, 15 down.
    const v0 = await sliderValue(page, SLIDER);
    await slider.focus();
    for (let i = 0; i < 30; i++) {
      await page.keyboard.press(i < 15 ? 'ArrowRight' : 'ArrowLeft');
      await pause(50);
    }
    await assertFinal(page, canvases, 'after the keys');
    assert.ok(sameNumber(await sliderValue(page, SLIDER), v0), 'back where the keys started');
    const afterKeys = await counts();

    // Mouse drags across the slider and back, 40 moves each, about 25 ms apart.
    const box = await slider.boundingBox();
    assert.ok(box, 'the slider is visible');
    const y = box.y + box.height / 2;
    const x0 = box.x + box.width * 0.2;
    const x1 = box.x + box.width * 0.8;
    for (const [from, to] of [[x0, x1], [x1, x0 + box.width * 0.1]]) {
      const before = await sliderValue(page, SLIDER);
      await mouseDrag(page, y, from, to);
      assert.ok(!sameNumber(await sliderValue(page, SLIDER), before), 'the drag moved the slider');
      await assertFinal(page, canvases, 'after a drag');
    }
    const end = await counts();

    const lab = await page.evaluate(() => ({
      exact: window.__impedanceLab.exactLatencies.slice(),
      preview: window.__impedanceLab.latencies.slice(),
      long: window.__longTasks.slice(),
    }));
    const exact = lab.exact.slice(start.exact).map(Number);
    const preview = lab.preview.slice(start.preview).map(Number);
    const all = [...exact, ...preview];
    assert.ok(all.length > 0, 'the page recorded slider-to-redraw latencies');
    assert.ok(all.every((l) => Number.isFinite(l) && l > 0), `every latency is a positive time: ${all}`);
    // Each of the 3 input bursts ended with an exact run that answered its last input.
    assert.ok(exact.length >= 3, `at least one exact run answered each burst: ${exact.length}`);
    assert.ok(end.runs > start.runs, 'runs were drawn');
    const report = {
      slider: SLIDER,
      exact: figures(exact),
      preview: figures(preview),
      keyboard: { exact: afterKeys.exact - start.exact, preview: afterKeys.preview - start.preview },
      mouse: { exact: end.exact - afterKeys.exact, preview: end.preview - afterKeys.preview },
      longTasks: { count: lab.long.length, max: lab.long.length ? Math.max(...lab.long) : null, durations: lab.long },
      sim_ms: await text(page, '#sim-ms'),
      draw_ms: await text(page, '#draw-ms'),
      load: loadavg(),
    };
    writeFileSync(path.join(OUT_DIR, 'latency.json'), JSON.stringify(report, null, 2) + '\n');
    const f = (x) => (x == null ? 'n/a' : `${x.toFixed(1)} ms`);
    const line = (name, r) => `${name} ${r.count} (p50 ${f(r.p50)}, p95 ${f(r.p95)}, max ${f(r.max)})`;
    console.log(
      `latency: ${line('exact', report.exact)}; ${line('preview', report.preview)}; ` +
        `long tasks (> 50 ms) ${report.longTasks.count}; exact run: sim ${report.sim_ms} ms, draw ${report.draw_ms} ms; ` +
        `load ${report.load.map((x) => x.toFixed(2)).join(' ')}`,
    );
  } finally {
    await context.close();
  }
});

test("the Panda's slider-to-screen latency, preview and exact (figures reported; the answered run asserted)", { timeout: 8 * T_RUN }, async () => {
  // At 1024x768: 10 single inputs (each then left to rest), 30 arrow-key steps 50 ms apart and
  // two mouse drags of 40 moves 25 ms apart on the gamma slider of panda-free. The page's own
  // records: `latencies` (a preview on screen, from the earliest input no preview answered
  // yet), `exactLatencies` (an exact run on screen, from the earliest input it answers) and
  // `arm.restMs` (an exact run on screen, from the last input it answers: the slider's rest).
  const PARAM = 'controller.gamma';
  const sel = `input[data-arm-param="${PARAM}"]`;
  const { page, context } = await openPage(browser, '?robot.model=panda&scenario=panda-free', { viewport: { width: 1024, height: 768 } });
  try {
    const settled = () => page.waitForFunction(() => {
      const l = window.__impedanceLab;
      return l && l.arm && l.arm.runs > 0 && l.arm.current && l.arm.exact && l.idle();
    }, null, { timeout: T_RUN });
    /** At rest, the exact run of the slider's value is on screen, badged so. */
    const assertRest = async (when) => {
      await settled();
      const shown = await page.evaluate((p) => window.__impedanceLab.shownParam(p), PARAM);
      const dt = await page.evaluate(() => window.__impedanceLab.shownParam('sim.dt'));
      const value = await page.locator(sel).inputValue();
      assert.ok(sameNumber(shown, value), `${when}: the run on screen has gamma ${shown}, the slider ${value}`);
      assert.ok(sameNumber(dt, '0.001'), `${when}: the exact run's step on screen: ${dt}`);
      assert.equal((await text(page, 'header .status .badge')).trim(), 'exact run', `${when}: the badge`);
      assert.equal(await text(page, '#arm-error'), '', `${when}: no error`);
    };
    await settled();
    const slider = page.locator(sel);
    await slider.scrollIntoViewIfNeeded();
    const records = () => page.evaluate(() => ({
      preview: window.__impedanceLab.latencies.length,
      exact: window.__impedanceLab.exactLatencies.length,
      rest: (window.__impedanceLab.arm.restMs || []).length,
    }));
    const start = await records();
    // Single inputs, each left to rest: the first answer and the exact run after it.
    for (let i = 0; i < 10; i++) {
      await page.evaluate(([s, x]) => {
        const el = document.querySelector(s);
        el.value = String(x);
        el.dispatchEvent(new Event('input', { bubbles: true }));
      }, [sel, 20 + 5 * i]);
      await assertRest(`input ${i}`);
    }
    const afterSingle = await records();
    await slider.focus();
    for (let i = 0; i < 30; i++) {
      await page.keyboard.press(i < 15 ? 'ArrowRight' : 'ArrowLeft');
      await pause(50);
    }
    await assertRest('after the keys');
    const box = await slider.boundingBox();
    assert.ok(box, 'the slider is visible');
    const y = box.y + box.height / 2;
    for (const [from, to] of [[0.2, 0.8], [0.8, 0.3]]) {
      const before = await slider.inputValue();
      await mouseDrag(page, y, box.x + box.width * from, box.x + box.width * to);
      assert.ok(!sameNumber(await slider.inputValue(), before), 'the drag moved the slider');
      await assertRest('after a drag');
    }
    const lab = await page.evaluate(() => ({
      preview: window.__impedanceLab.latencies.slice(),
      exact: window.__impedanceLab.exactLatencies.slice(),
      rest: (window.__impedanceLab.arm.restMs || []).slice(),
      simMs: window.__impedanceLab.arm.simMs,
    }));
    const preview = lab.preview.slice(start.preview).map(Number);
    const exact = lab.exact.slice(start.exact).map(Number);
    const rest = lab.rest.slice(start.rest).map(Number);
    // The first answer of each input: a preview's, or the exact run's when no preview came.
    const all = [...preview, ...exact];
    assert.ok(all.every((l) => Number.isFinite(l) && l > 0), `every latency is a positive time: ${all}`);
    assert.ok(exact.length >= 13, `an exact run answered each single input and each burst: ${exact.length}`);
    assert.equal(rest.length, exact.length, 'each exact run drawn has its time from rest');
    const report = {
      slider: PARAM,
      robot: 'panda',
      viewport: '1024x768',
      preview: figures(preview),
      exact: figures(exact),
      restToExact: figures(rest),
      single: { preview: afterSingle.preview - start.preview, exact: afterSingle.exact - start.exact },
      lastSimMs: lab.simMs,
      load: loadavg(),
    };
    writeFileSync(path.join(OUT_DIR, 'latency-panda.json'), JSON.stringify(report, null, 2) + '\n');
    const f = (x) => (x == null ? 'n/a' : `${x.toFixed(1)} ms`);
    const line = (name, r) => `${name} ${r.count} (p50 ${f(r.p50)}, p95 ${f(r.p95)}, max ${f(r.max)})`;
    console.log(`# Panda latency (report only): ${line('preview', report.preview)}; ${line('exact', report.exact)}; ${line('rest to exact', report.restToExact)}; load ${report.load.map((x) => x.toFixed(2)).join(' ')}`);
  } finally {
    await context.close();
  }
});
