// A URDF arm's slider-to-answer time (a measuring tool, not a test):
//   node web/tools/arm-latency.mjs [--rounds N] [--query '?robot.model=panda&scenario=panda-free'] URL
// Opens the page with the arm, waits for its run, then per round sets the Kd slider to a new
// value (one input event, as a click on the track sends) and waits until the exact run of that
// value is on screen (window.__impedanceLab.arm: current, exact, runs). Prints, over the rounds,
// p50 and p95 of the time from the input to the exact run on screen, of the page's own records
// of the first answer on screen (a preview's, `latencies`, or the exact run's when no preview
// came) and of the worker's simulation time of the exact run (arm.simMs).
import { launch } from '../../tests/e2e/helpers.mjs';
import { loadavg } from 'node:os';

const args = process.argv.slice(2);
let rounds = 10;
let q = '?robot.model=panda&scenario=panda-free';
let url = 'http://127.0.0.1:8080';
for (let i = 0; i < args.length; i++) {
  if (args[i] === '--rounds') rounds = Number(args[++i]);
  else if (args[i] === '--query') q = args[++i];
  else url = args[i].replace(/\/$/, '');
}
const pct = (s, p) => (s.length ? s[Math.min(s.length - 1, Math.max(0, Math.ceil((p / 100) * s.length) - 1))] : NaN);
const browser = await launch();
try {
  const page = await browser.newPage({ viewport: { width: 1024, height: 768 } });
  await page.goto(url + '/index.html' + q);
  const settled = (n) => page.waitForFunction((k) => {
    const l = window.__impedanceLab;
    return l && l.arm && l.arm.runs > k && l.arm.current && l.arm.exact && l.idle();
  }, n, { timeout: 120000 });
  await settled(0);
  const answer = [];
  const first = [];
  const sim = [];
  for (let r = 0; r < rounds; r++) {
    const n = await page.evaluate(() => window.__impedanceLab.arm.runs);
    const before = await page.evaluate(() => [window.__impedanceLab.latencies.length, window.__impedanceLab.exactLatencies.length]);
    const value = String(150 + 50 * (r % 8));
    const t0 = await page.evaluate((v) => {
      const el = document.querySelector('input[data-arm-param="impedance.stiffness"]');
      el.value = v;
      const t = performance.now();
      el.dispatchEvent(new Event('input', { bubbles: true }));
      return t;
    }, value);
    await settled(n);
    const t1 = await page.evaluate(() => performance.now());
    answer.push(t1 - t0);
    const rec = await page.evaluate(([p, e]) => [window.__impedanceLab.latencies.slice(p), window.__impedanceLab.exactLatencies.slice(e)], before);
    first.push(rec[0].length ? rec[0][0] : rec[1][0]);
    sim.push(await page.evaluate(() => window.__impedanceLab.arm.simMs));
  }
  answer.sort((a, b) => a - b);
  first.sort((a, b) => a - b);
  sim.sort((a, b) => a - b);
  const f = (x) => x.toFixed(0);
  console.log(`${q}: input to the first run on screen (preview or exact) p50 ${f(pct(first, 50))} ms, p95 ${f(pct(first, 95))} ms; `
    + `input to the exact run on screen p50 ${f(pct(answer, 50))} ms, p95 ${f(pct(answer, 95))} ms; `
    + `the worker's simulation p50 ${f(pct(sim, 50))} ms, p95 ${f(pct(sim, 95))} ms over ${rounds} rounds; load ${loadavg().map((x) => x.toFixed(2)).join(' ')}`);
} finally {
  await browser.close();
}
