// A Web Worker of the page's sweep pool: computes the cells it is given, one answer per cell.
// The protocol is documented in crates/web/src/pool.rs: the page sends { id, kind: 'cells', spec,
// indices }; the worker answers each cell with { id, kind: 'cell', index, line, failure, trace, ms }
// (trace transferred, not copied) or { id, kind: 'cell', index, error }, and a refused spec with
// { id, kind: 'cells', error }. The page cancels a sweep by terminating its workers.
import init, { SweepJob } from '../pkg/impedance_web.js';

const ready = init();
let job = null;
let jobId = null;

const message = (err) => String(err && err.message ? err.message : err);

self.onmessage = async (event) => {
  const msg = event.data || {};
  const { id, kind } = msg;
  try {
    await ready;
    if (kind !== 'cells') throw new Error(`unknown request kind ${JSON.stringify(String(kind))}`);
    if (job === null || jobId !== id) {
      if (job !== null) job.free();
      job = null;
      job = new SweepJob(String(msg.spec));
      jobId = id;
    }
  } catch (err) {
    self.postMessage({ id, kind, error: message(err) });
    return;
  }
  for (const index of Array.isArray(msg.indices) ? msg.indices : []) {
    const t0 = performance.now();
    try {
      const out = job.run(index);
      const trace = out.trace;
      self.postMessage(
        { id, kind: 'cell', index, line: out.line, failure: out.failure, trace, ms: performance.now() - t0 },
        [trace.buffer],
      );
    } catch (err) {
      self.postMessage({ id, kind: 'cell', index, error: message(err) });
    }
  }
};
