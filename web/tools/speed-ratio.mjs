// Native vs wasm speed of one full paper-3 run, measured in one go on this machine:
//   bash scripts/build-web.sh && cargo build --release -p impedance-core --example smoke
//   node web/tools/speed-ratio.mjs
// Runs the exported `simulate_flat` of pkg/ (the page's own wasm, as the worker runs it) in Node,
// and the native example binary, alternately, and prints the medians and their ratio.
import { readFileSync } from 'node:fs';
import { execFileSync } from 'node:child_process';
import { initSync, simulate_flat } from '../../pkg/impedance_web.js';

initSync({ module: readFileSync(new URL('../../pkg/impedance_web_bg.wasm', import.meta.url)) });
const params = JSON.stringify({ scenario: 'paper-3' });
const native = new URL('../../target/release/examples/smoke', import.meta.url).pathname;
const rounds = Number(process.env.ROUNDS || 15);
const wasm = [], nat = [];
for (let i = 0; i < rounds; i++) {
  const t0 = performance.now();
  simulate_flat(params);
  wasm.push(performance.now() - t0);
  const out = execFileSync(native, ['paper-3'], { encoding: 'utf8' });
  const m = /paper-3 ([0-9.]+)(ms|µs|s) /.exec(out);
  if (m) nat.push(Number(m[1]) * (m[2] === 's' ? 1000 : m[2] === 'µs' ? 0.001 : 1));
}
const median = (a) => [...a].sort((x, y) => x - y)[Math.floor(a.length / 2)];
const w = median(wasm), n = median(nat);
console.log(`paper-3 full run (5 s, dt 1e-4), median of ${rounds}: native ${n.toFixed(1)} ms, wasm (Node ${process.version}) ${w.toFixed(1)} ms, ratio wasm/native ${(w / n).toFixed(2)}`);
