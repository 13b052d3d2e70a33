// Slider-to-redraw latency of the dashboard (a measuring tool, not a test):
//   node web/tools/latency.mjs [base-url] [scenario...]
// For each scenario: open the page, wait for the exact run, send 40 input events on
// controller.gamma 30 ms apart (setting the slider's value and dispatching `input`), wait for the
// exact run again, and print p50/p95/max of window.__impedanceLab.latencies, the preview's sim/draw
// ms and the worker's exact-run ms (refineMs), with the load average.
import { chromium } from 'playwright-core';
import { loadavg } from 'node:os';

const base = (process.argv[2] || 'http://127.0.0.1:8080').replace(/\/$/, '');
const scenarios = process.argv.length > 3 ? process.argv.slice(3) : ['paper-1', 'paper-3'];
const pct = (s, p) => (s.length ? s[Math.min(s.length - 1, Math.floor((p / 100) * s.length))] : NaN);
const pause = (ms) => new Promise((r) => setTimeout(r, ms));

const browser = await chromium.launch({
  executablePath: '/usr/bin/chromium',
  headless: true,
  args: ['--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run',
    '--disable-background-networking', '--disable-component-update', '--disable-sync'],
});
try {
  for (const sc of scenarios) {
    const context = await browser.newContext({ viewport: { width: 1400, height: 1000 } });
    const page = await context.newPage();
    // Tasks over 50 ms on the main thread (the page must never block that long).
    await page.addInitScript(() => {
      window.__longTasks = [];
      new PerformanceObserver((l) => { for (const e of l.getEntries()) window.__longTasks.push(e.duration); })
        .observe({ type: 'longtask', buffered: true });
    });
    await page.goto(`${base}/?scenario=${sc}`);
    await page.waitForFunction(() => document.body.dataset.ready === '1' && window.__impedanceLab?.exact === true, null, { timeout: 60000 });
    await pause(300);
    const sel = 'input[type=range][data-param="controller.gamma"]';
    const { min, max } = await page.$eval(sel, (el) => ({ min: +el.min, max: +el.max }));
    const start = await page.evaluate(() => window.__impedanceLab.latencies.length);
    await page.evaluate(() => { window.__longTasks.length = 0; });
    const sims = [];
    const draws = [];
    for (let i = 0; i < 40; i++) {
      const v = min + ((max - min) * (0.3 + 0.4 * (i / 39)));
      await page.$eval(sel, (el, v) => { el.value = String(v); el.dispatchEvent(new Event('input', { bubbles: true })); }, v);
      await pause(30);
      const s = await page.evaluate(() => [window.__impedanceLab.lastSimMs, window.__impedanceLab.lastDrawMs, window.__impedanceLab.exact]);
      if (!s[2]) { sims.push(s[0]); draws.push(s[1]); }
    }
    const r0 = await page.evaluate(() => window.__impedanceLab.refineMs.length);
    await page.waitForFunction((r0) => window.__impedanceLab.exact === true && window.__impedanceLab.refineMs.length > r0, r0, { timeout: 60000 });
    const lab = await page.evaluate(() => ({ long: window.__longTasks.slice(), lat: window.__impedanceLab.latencies.slice(), refine: window.__impedanceLab.refineMs.slice(), sim: window.__impedanceLab.lastSimMs, draw: window.__impedanceLab.lastDrawMs }));
    const lat = lab.lat.slice(start).sort((a, b) => a - b);
    const med = (a) => pct([...a].sort((x, y) => x - y), 50);
    console.log(`${sc}: ${lat.length} redraws, latency p50 ${pct(lat, 50).toFixed(1)} p95 ${pct(lat, 95).toFixed(1)} max ${lat[lat.length - 1].toFixed(1)} ms; ` +
      `preview sim p50 ${med(sims).toFixed(1)} draw p50 ${med(draws).toFixed(1)} ms; exact: worker sim ${lab.sim.toFixed(1)} ms, draw ${lab.draw.toFixed(1)} ms; ` +
      `long tasks (>50 ms) while dragging and refining: ${lab.long.length ? lab.long.map((x) => x.toFixed(0)).join(',') + ' ms' : 'none'}; ` +
      `load ${loadavg().map((x) => x.toFixed(2)).join(' ')}`);
    await context.close();
  }
} finally {
  await browser.close();
}
