// Slider-to-redraw latency of one or more builds of the page, measured from outside the page the
// same way for each (a measuring tool, not a test):
//   node web/tools/latency.mjs [--rounds N] [--scenario paper-3] URL [URL ...]
// Each round opens every URL in turn (A B A B ...: the machine's drift hits them alike), waits
// for the exact run, then moves the gamma slider as tests/e2e/latency.test.mjs does (30 arrow-key
// steps 50 ms apart, two mouse drags of 40 moves 25 ms apart) and waits for rest. It records in
// the page each input event (its time stamp and the slider's value) and each finished run (the
// time body[data-runs] changed, whether it was exact, the gamma of the run on screen), and
// derives per input: the time to the first run on screen that answers it (a run of its value or
// of a later input's: a preview or an exact run) and the time to the first *exact* run that
// answers it. Prints p50 and p95 of both over all inputs, the main thread's tasks over 50 ms
// (PerformanceObserver 'longtask') and the load average. Needs only the page's test contract
// (window.__impedanceLab: idle(), exact, shownParam), so it measures older builds as well.
import { launch, mouseDrag } from '../../tests/e2e/helpers.mjs';
import { loadavg } from 'node:os';

const args = process.argv.slice(2);
let rounds = 3;
let scenario = 'paper-3';
const urls = [];
for (let i = 0; i < args.length; i++) {
  if (args[i] === '--rounds') rounds = Number(args[++i]);
  else if (args[i] === '--scenario') scenario = args[++i];
  else urls.push(args[i].replace(/\/$/, ''));
}
if (urls.length === 0) urls.push('http://127.0.0.1:8080');
const SLIDER = 'controller.gamma';
const pause = (ms) => new Promise((r) => setTimeout(r, ms));
const pct = (s, p) => (s.length ? s[Math.min(s.length - 1, Math.max(0, Math.ceil((p / 100) * s.length) - 1))] : NaN);
const f1 = (x) => (Number.isFinite(x) ? x.toFixed(1) : 'n/a');

const browser = await launch();

/** Installs the recorders before the page's own scripts run. */
function recorders(slider) {
  window.__rec = { inputs: [], runs: [], long: [], on: false };
  new PerformanceObserver((l) => {
    for (const e of l.getEntries()) if (window.__rec.on) window.__rec.long.push(e.duration);
  }).observe({ type: 'longtask', buffered: true });
  document.addEventListener('input', (ev) => {
    if (window.__rec.on && ev.target?.dataset?.param === slider) {
      window.__rec.inputs.push({ t: ev.timeStamp, v: Number(ev.target.value) });
    }
  }, true);
  const watch = () => new MutationObserver(() => {
    const lab = window.__impedanceLab;
    if (!window.__rec.on || !lab) return;
    window.__rec.runs.push({ t: performance.now(), exact: lab.exact, v: Number(lab.shownParam(slider)) });
  }).observe(document.body, { attributes: true, attributeFilter: ['data-runs'] });
  if (document.body) watch();
  else document.addEventListener('DOMContentLoaded', watch);
}

/** One session on one URL: the inputs, the runs and the long tasks. */
async function session(url) {
  const context = await browser.newContext({ viewport: { width: 1400, height: 1000 } });
  const page = await context.newPage();
  await page.addInitScript(recorders, SLIDER);
  await page.goto(`${url}/?scenario=${scenario}`);
  await page.waitForFunction(() => document.body.dataset.ready === '1' && window.__impedanceLab?.idle?.(), null, { timeout: 60000 });
  await pause(300);
  const sel = `input[type=range][data-param="${SLIDER}"]`;
  const slider = page.locator(sel);
  await slider.scrollIntoViewIfNeeded();
  await page.evaluate(() => { window.__rec.on = true; });
  await slider.focus();
  for (let i = 0; i < 30; i++) {
    await page.keyboard.press(i < 15 ? 'ArrowRight' : 'ArrowLeft');
    await pause(50);
  }
  await page.waitForFunction(() => window.__impedanceLab.idle(), null, { timeout: 60000 });
  const box = await slider.boundingBox();
  const y = box.y + box.height / 2;
  const x0 = box.x + box.width * 0.2;
  const x1 = box.x + box.width * 0.8;
  for (const [from, to] of [[x0, x1], [x1, x0 + box.width * 0.1]]) {
    await mouseDrag(page, y, from, to);
    await page.waitForFunction(() => window.__impedanceLab.idle(), null, { timeout: 60000 });
  }
  const rec = await page.evaluate(() => { window.__rec.on = false; return window.__rec; });
  await context.close();
  return rec;
}

/** Per input: ms to the first run (any, and exact) on screen that answers it. */
function latencies({ inputs, runs }) {
  const first = [];
  const exact = [];
  const same = (a, b) => Math.abs(a - b) <= 1e-9 * Math.max(1, Math.abs(a));
  for (let i = 0; i < inputs.length; i++) {
    const { t } = inputs[i];
    const answers = (r) => r.t > t && inputs.some((x, j) => j >= i && x.t < r.t && same(x.v, r.v));
    const any = runs.find(answers);
    const ex = runs.find((r) => r.exact && answers(r));
    if (any) first.push(any.t - t);
    if (ex) exact.push(ex.t - t);
  }
  return { first, exact };
}

try {
  const acc = urls.map(() => ({ first: [], exact: [], long: [], inputs: 0 }));
  for (let r = 0; r < rounds; r++) {
    for (let u = 0; u < urls.length; u++) {
      const rec = await session(urls[u]);
      const l = latencies(rec);
      acc[u].first.push(...l.first);
      acc[u].exact.push(...l.exact);
      acc[u].long.push(...rec.long);
      acc[u].inputs += rec.inputs.length;
    }
  }
  console.log(`${scenario}, ${rounds} rounds alternating, gamma slider (30 arrow keys, 2 drags of 40 moves); per input, ms to the run on screen that answers it:`);
  for (let u = 0; u < urls.length; u++) {
    const a = acc[u];
    const first = [...a.first].sort((x, y) => x - y);
    const exact = [...a.exact].sort((x, y) => x - y);
    console.log(`  ${urls[u]}: ${a.inputs} inputs; first run (preview or exact) p50 ${f1(pct(first, 50))} p95 ${f1(pct(first, 95))}; ` +
      `exact run p50 ${f1(pct(exact, 50))} p95 ${f1(pct(exact, 95))} (${exact.length} answered); ` +
      `main-thread tasks over 50 ms: ${a.long.length}${a.long.length ? ` (max ${f1(Math.max(...a.long))} ms)` : ''}`);
  }
  console.log(`  load ${loadavg().map((x) => x.toFixed(2)).join(' ')}`);
} finally {
  await browser.close();
}
