// Where the page's main thread spends a slider drag (a measuring tool, not a test):
//   node web/tools/trace.mjs [base-url] [--scenario paper-3] [--profile] [--save trace.json]
// Opens the page, waits for the exact run, then records a Chromium performance trace (CDP
// Tracing, through playwright-core's browser.startTracing) over one mouse drag of the gamma
// slider (40 moves, 25 ms apart, as tests/e2e/latency.test.mjs drags) and the page coming to
// rest. Prints, for the renderer's main thread: the tasks (count, p50, p95, max, those over
// 50 ms) and the self time by trace event (input dispatch, timers, script, style, layout,
// paint, GC, ...). With --profile, a V8 CPU profile of the same drag gives the self time by
// function (the wasm functions by their Rust names). --save writes the raw trace (open it in
// Chromium's DevTools, Performance panel).
import { launch, mouseDrag } from '../../tests/e2e/helpers.mjs';
import { loadavg } from 'node:os';
import { writeFileSync } from 'node:fs';

const args = process.argv.slice(2);
const flag = (name) => {
  const i = args.indexOf(name);
  if (i < 0) return null;
  const v = args[i + 1];
  args.splice(i, 2);
  return v;
};
const scenario = flag('--scenario') || 'paper-3';
const save = flag('--save');
const withProfile = args.includes('--profile');
const base = (args.find((a) => !a.startsWith('--')) || 'http://127.0.0.1:8080').replace(/\/$/, '');
const pause = (ms) => new Promise((r) => setTimeout(r, ms));
const pct = (s, p) => (s.length ? s[Math.min(s.length - 1, Math.max(0, Math.ceil((p / 100) * s.length) - 1))] : NaN);
const f1 = (x) => (Number.isFinite(x) ? x.toFixed(1) : 'n/a');

const browser = await launch();

/** One drag of the gamma slider, as the e2e latency test drags, then rest. */
async function drag(page) {
  const slider = page.locator('input[type=range][data-param="controller.gamma"]');
  await slider.scrollIntoViewIfNeeded();
  const box = await slider.boundingBox();
  const y = box.y + box.height / 2;
  const from = box.x + box.width * 0.2;
  const to = box.x + box.width * 0.8;
  await mouseDrag(page, y, from, to);
  await page.waitForFunction(() => window.__impedanceLab.idle(), null, { timeout: 60000 });
}

/** Self time by event name and the top-level tasks of the renderer's main thread. */
function summarise(events) {
  const threadName = new Map();
  for (const e of events) {
    if (e.ph === 'M' && e.name === 'thread_name') threadName.set(`${e.pid}:${e.tid}`, e.args.name);
  }
  // The page's renderer: the main thread with the most complete events.
  const counts = new Map();
  for (const e of events) {
    const key = `${e.pid}:${e.tid}`;
    if (e.ph === 'X' && threadName.get(key) === 'CrRendererMain') counts.set(key, (counts.get(key) || 0) + 1);
  }
  const main = [...counts.entries()].sort((a, b) => b[1] - a[1])[0]?.[0];
  const xs = events
    .filter((e) => `${e.pid}:${e.tid}` === main && e.ph === 'X' && typeof e.dur === 'number')
    .sort((a, b) => a.ts - b.ts || b.dur - a.dur);
  const self = new Map();
  const stack = [];
  const tasks = [];
  for (const e of xs) {
    while (stack.length && stack[stack.length - 1].ts + stack[stack.length - 1].dur <= e.ts) stack.pop();
    const parent = stack[stack.length - 1];
    if (parent) parent.child += Math.min(e.dur, parent.ts + parent.dur - e.ts);
    else if (e.name === 'ThreadControllerImpl::RunTask' || e.name === 'RunTask') tasks.push(e.dur / 1000);
    const item = { ts: e.ts, dur: e.dur, name: e.name, child: 0 };
    stack.push(item);
    e._item = item;
  }
  for (const e of xs) {
    const s = (e._item.dur - e._item.child) / 1000;
    self.set(e.name, (self.get(e.name) || 0) + s);
  }
  return { tasks: tasks.sort((a, b) => a - b), self: [...self.entries()].sort((a, b) => b[1] - a[1]) };
}

/** Self time by function of a V8 CPU profile, ms. */
function profileSelf(profile) {
  const byId = new Map(profile.nodes.map((n) => [n.id, n]));
  const dt = new Map();
  for (let i = 0; i < profile.samples.length; i++) {
    const id = profile.samples[i];
    dt.set(id, (dt.get(id) || 0) + (profile.timeDeltas[i] || 0) / 1000);
  }
  const self = new Map();
  let total = 0;
  for (const [id, ms] of dt) {
    const n = byId.get(id);
    const name = n.callFrame.functionName || `(${n.callFrame.url.split('/').pop() || 'anonymous'})`;
    self.set(name, (self.get(name) || 0) + ms);
    total += ms;
  }
  return { total, top: [...self.entries()].sort((a, b) => b[1] - a[1]) };
}

try {
  const context = await browser.newContext({ viewport: { width: 1400, height: 1000 } });
  const page = await context.newPage();
  await page.goto(`${base}/?scenario=${scenario}`);
  await page.waitForFunction(() => document.body.dataset.ready === '1' && window.__impedanceLab?.exact === true, null, { timeout: 60000 });
  await page.waitForFunction(() => window.__impedanceLab.idle(), null, { timeout: 60000 });
  await pause(300);

  await browser.startTracing(page, {
    categories: ['devtools.timeline', 'disabled-by-default-devtools.timeline', 'v8', 'v8.execute', 'blink', 'toplevel', 'loading'],
  });
  const t0 = Date.now();
  await drag(page);
  const wall = Date.now() - t0;
  const buf = await browser.stopTracing();
  if (save) writeFileSync(save, buf);
  const { traceEvents } = JSON.parse(buf.toString());
  const { tasks, self } = summarise(traceEvents);
  const busy = tasks.reduce((a, b) => a + b, 0);
  console.log(`${scenario}: one drag of 40 moves, ${wall} ms wall; main thread: ${tasks.length} tasks, busy ${f1(busy)} ms; ` +
    `task p50 ${f1(pct(tasks, 50))} p95 ${f1(pct(tasks, 95))} max ${f1(tasks[tasks.length - 1])} ms; over 50 ms: ${tasks.filter((t) => t > 50).length}`);
  console.log('main thread self time by trace event, ms (top 18):');
  for (const [name, ms] of self.slice(0, 18)) console.log(`  ${f1(ms).padStart(8)}  ${name}`);

  if (withProfile) {
    const cdp = await context.newCDPSession(page);
    await cdp.send('Profiler.enable');
    await cdp.send('Profiler.setSamplingInterval', { interval: 100 });
    await cdp.send('Profiler.start');
    await drag(page);
    const { profile } = await cdp.send('Profiler.stop');
    const { total, top } = profileSelf(profile);
    console.log(`V8 CPU profile of a second drag (main thread, ${f1(total)} ms sampled), self time by function, ms (top 30):`);
    for (const [name, ms] of top.slice(0, 30)) console.log(`  ${f1(ms).padStart(8)}  ${name.slice(0, 140)}`);
  }
  console.log(`load ${loadavg().map((x) => x.toFixed(2)).join(' ')}`);
  await context.close();
} finally {
  await browser.close();
}
