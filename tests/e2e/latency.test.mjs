// Slider-to-redraw latency: keyboard steps and mouse drags on a slider, the page's own latency
// records (window.__impedanceLab.latencies), p50 and p95. Reports only: it never fails on a number
// (speed belongs to benchmarks); it fails only when no latency was recorded at all.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { writeFileSync } from 'node:fs';
import path from 'node:path';
import { launch, openPage, sliderSel, waitExact, percentile, text, OUT_DIR, T_RUN } from './helpers.mjs';

const SLIDER = 'controller.gamma';

let browser;
before(async () => {
  browser = await launch();
});
after(async () => {
  await browser?.close();
});

const pause = (ms) => new Promise((r) => setTimeout(r, ms));

test('slider-to-redraw latency (report only)', { timeout: 5 * T_RUN }, async () => {
  const { page, context } = await openPage(browser);
  try {
    const start = await page.evaluate(() => window.__impedanceLab.latencies.length);
    const slider = page.locator(sliderSel(SLIDER));

    // 30 keyboard steps, about 50 ms apart (the pace of a held arrow key).
    await slider.focus();
    for (let i = 0; i < 30; i++) {
      await page.keyboard.press(i < 15 ? 'ArrowRight' : 'ArrowLeft');
      await pause(50);
    }
    await waitExact(page);
    const afterKeys = await page.evaluate(() => window.__impedanceLab.latencies.length);

    // Mouse drags across the slider and back, 40 moves each, about 25 ms apart.
    const box = await slider.boundingBox();
    assert.ok(box, 'the slider is visible');
    const y = box.y + box.height / 2;
    const x0 = box.x + box.width * 0.2;
    const x1 = box.x + box.width * 0.8;
    for (const [from, to] of [[x0, x1], [x1, x0]]) {
      await page.mouse.move(from, y);
      await page.mouse.down();
      for (let i = 1; i <= 40; i++) {
        await page.mouse.move(from + ((to - from) * i) / 40, y);
        await pause(25);
      }
      await page.mouse.up();
      await waitExact(page);
    }

    const all = await page.evaluate(() => window.__impedanceLab.latencies.slice());
    const lat = all.slice(start).map(Number).filter(Number.isFinite);
    const sorted = [...lat].sort((a, b) => a - b);
    const report = {
      slider: SLIDER,
      count: lat.length,
      keyboard: afterKeys - start,
      mouse: all.length - afterKeys,
      p50: percentile(sorted, 50),
      p95: percentile(sorted, 95),
      max: sorted.length ? sorted[sorted.length - 1] : null,
      sim_ms: await text(page, '#sim-ms'),
      draw_ms: await text(page, '#draw-ms'),
      latencies: lat,
    };
    writeFileSync(path.join(OUT_DIR, 'latency.json'), JSON.stringify(report, null, 2) + '\n');
    console.log(
      `latency: ${report.count} redraws (${report.keyboard} keyboard, ${report.mouse} mouse), ` +
        `p50 ${report.p50?.toFixed(1)} ms, p95 ${report.p95?.toFixed(1)} ms, max ${report.max?.toFixed(1)} ms; ` +
        `exact run: sim ${report.sim_ms} ms, draw ${report.draw_ms} ms`,
    );
    assert.ok(lat.length > 0, 'the page recorded slider-to-redraw latencies');
  } finally {
    await context.close();
  }
});
