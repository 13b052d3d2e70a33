// Native vs wasm speed of one full paper-3 run (5 s at dt = 1e-4), measured in one go on this
// machine, in Node and in headless Chromium:
//   bash scripts/build-web.sh && cargo build --release -p impedance-core --example smoke
//   node web/tools/speed-ratio.mjs [--rounds N] [--no-chromium] [--no-native] [--pkg DIR]...
// Each round runs, one after the other: the native example (a fresh process timing one run), then
// every module's exported `simulate_flat` (the worker's own call: parameters in, every sample out
// as a Float64Array) in Node, then the same in a module Web Worker of headless Chromium, as the page
// runs it. Prints each side's median and the ratios to native, with the load average.
//
// --pkg DIR (repeatable; default pkg/) compares other builds of the page's module in the same run
// (a directory holding impedance_web.js and impedance_web_bg.wasm); with more than one, each is also
// given as the median of its per-round ratios to the first (a pair shares the machine's load of its
// round). --no-native skips the native example (no release build of it). The first rounds warm the JIT
// up (WARMUP, default 3): the page's worker runs many runs, so the figures are of tiered-up code.
import { readFileSync } from 'node:fs';
import { execFileSync } from 'node:child_process';
import { createServer } from 'node:http';
import { loadavg } from 'node:os';
import path from 'node:path';
import { fileURLToPath, pathToFileURL } from 'node:url';

const root = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '../..');
const args = process.argv.slice(2);
const pkgs = [];
let rounds = Number(process.env.ROUNDS || 15);
let chromium = true;
let withNative = true;
for (let i = 0; i < args.length; i++) {
  if (args[i] === '--pkg') pkgs.push(path.resolve(args[++i]));
  else if (args[i] === '--rounds') rounds = Number(args[++i]);
  else if (args[i] === '--no-chromium') chromium = false;
  else if (args[i] === '--no-native') withNative = false;
  else throw new Error(`unknown argument ${args[i]}`);
}
if (pkgs.length === 0) pkgs.push(path.join(root, 'pkg'));
const warmup = Number(process.env.WARMUP ?? 3);
const params = JSON.stringify({ scenario: 'paper-3' });
const native = path.join(root, 'target/release/examples/smoke');
const label = (dir) => path.relative(root, dir) || dir;

function nativeMs() {
  const out = execFileSync(native, ['paper-3'], { encoding: 'utf8' });
  const m = /paper-3 ([0-9.]+)(ms|µs|s) /.exec(out);
  if (!m) throw new Error(`no time in the example's output: ${out.slice(0, 200)}`);
  return Number(m[1]) * (m[2] === 's' ? 1000 : m[2] === 'µs' ? 0.001 : 1);
}

// Node: one instance of each module.
const nodeRuns = [];
for (const dir of pkgs) {
  const mod = await import(pathToFileURL(path.join(dir, 'impedance_web.js')).href + `?v=${nodeRuns.length}`);
  mod.initSync({ module: readFileSync(path.join(dir, 'impedance_web_bg.wasm')) });
  nodeRuns.push(() => {
    const t0 = performance.now();
    mod.simulate_flat(params);
    return performance.now() - t0;
  });
}

// Chromium: a static server of the modules and a worker harness; one worker per module.
let browser;
let server;
const chromeRuns = [];
if (chromium) {
  const { chromium: pw } = await import('playwright-core');
  const harness = `
    const { pkg } = Object.fromEntries(new URL(self.location).searchParams);
    const mod = await import(pkg + '/impedance_web.js');
    await mod.default({ module_or_path: pkg + '/impedance_web_bg.wasm' });
    self.onmessage = (e) => {
      const t0 = performance.now();
      mod.simulate_flat(e.data);
      self.postMessage(performance.now() - t0);
    };
    self.postMessage('ready');`;
  server = createServer((req, res) => {
    const url = new URL(req.url, 'http://x');
    if (url.pathname === '/harness.js') {
      res.writeHead(200, { 'content-type': 'text/javascript' });
      return res.end(harness);
    }
    if (url.pathname === '/') {
      res.writeHead(200, { 'content-type': 'text/html' });
      return res.end('<!doctype html><title>speed</title>');
    }
    const m = /^\/pkg(\d+)\/(impedance_web\.js|impedance_web_bg\.wasm)$/.exec(url.pathname);
    if (!m || !pkgs[Number(m[1])]) {
      res.writeHead(404);
      return res.end();
    }
    const type = m[2].endsWith('.js') ? 'text/javascript' : 'application/wasm';
    res.writeHead(200, { 'content-type': type });
    res.end(readFileSync(path.join(pkgs[Number(m[1])], m[2])));
  });
  await new Promise((r) => server.listen(0, '127.0.0.1', r));
  const base = `http://127.0.0.1:${server.address().port}`;
  browser = await pw.launch({
    executablePath: process.env.CHROMIUM || '/usr/bin/chromium',
    headless: true,
    args: ['--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run',
      '--disable-background-networking', '--disable-component-update', '--disable-sync'],
  });
  const page = await browser.newPage();
  await page.goto(base + '/');
  await page.evaluate(async (n) => {
    window.workers = [];
    for (let i = 0; i < n; i++) {
      const w = new Worker(`/harness.js?pkg=/pkg${i}`, { type: 'module' });
      await new Promise((ok, fail) => {
        w.onmessage = (e) => (e.data === 'ready' ? ok() : fail(new Error(String(e.data))));
        w.onerror = (e) => fail(new Error(e.message || 'worker failed'));
      });
      window.workers.push(w);
    }
  }, pkgs.length);
  pkgs.forEach((_, i) => chromeRuns.push(() => page.evaluate(([i, p]) => new Promise((ok) => {
    const w = window.workers[i];
    w.onmessage = (e) => ok(e.data);
    w.postMessage(p);
  }), [i, params])));
}

try {
  const nat = [];
  const node = pkgs.map(() => []);
  const chrome = pkgs.map(() => []);
  for (let r = 0; r < warmup + rounds; r++) {
    const keep = r >= warmup;
    if (withNative) {
      const n = nativeMs();
      if (keep) nat.push(n);
    }
    for (let i = 0; i < pkgs.length; i++) {
      const w = nodeRuns[i]();
      if (keep) node[i].push(w);
    }
    for (let i = 0; i < chromeRuns.length; i++) {
      const c = await chromeRuns[i]();
      if (keep) chrome[i].push(c);
    }
  }
  const median = (a) => [...a].sort((x, y) => x - y)[Math.floor(a.length / 2)];
  const n = withNative ? median(nat) : NaN;
  const f = (x) => x.toFixed(1);
  // The fastest run of each side: the least disturbed by the machine's other work.
  const best = (a) => `${f(Math.min(...a))} fastest`;
  const version = chromium ? browser.version() : '';
  const nativeText = withNative ? `native ${f(n)} ms (${best(nat)})` : 'native not run';
  console.log(`paper-3 full run (5 s, dt 1e-4), medians of ${rounds} alternating rounds (after ${warmup} warm-up): ${nativeText}`);
  // The median of the per-round ratios of a module's time to the first module's.
  const paired = (runs, i) => median(runs[i].map((x, r) => x / runs[0][r])).toFixed(3);
  for (let i = 0; i < pkgs.length; i++) {
    const w = median(node[i]);
    const toNative = (x) => (withNative ? `, ratio ${(x / n).toFixed(2)}` : '');
    let line = `  ${label(pkgs[i])}: wasm in Node ${process.version} ${f(w)} ms (${best(node[i])})${toNative(w)}`;
    if (i > 0) line += `, paired ratio to ${label(pkgs[0])} ${paired(node, i)}`;
    if (chromium) {
      const c = median(chrome[i]);
      line += `; in Chromium ${version} (module worker) ${f(c)} ms (${best(chrome[i])})${toNative(c)}`;
      if (i > 0) line += `, paired ratio to ${label(pkgs[0])} ${paired(chrome, i)}`;
    }
    console.log(line);
  }
  console.log(`  load ${loadavg().map((x) => x.toFixed(2)).join(' ')}`);
} finally {
  await browser?.close();
  server?.close();
}
