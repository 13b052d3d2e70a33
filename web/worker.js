// The exact run, off the main thread: the page posts { id, params } (a parameter JSON), the worker
// answers { id, data } (Float64Array, 31 numbers per sample: Column::ALL) or { id, error } (the error's text).
import init, { simulate_flat } from '../pkg/impedance_web.js';

const ready = init();

self.onmessage = async (event) => {
  const { id, params } = event.data;
  try {
    await ready;
    const t0 = performance.now();
    const data = simulate_flat(params);
    const ms = performance.now() - t0;
    self.postMessage({ id, data, ms }, [data.buffer]);
  } catch (err) {
    self.postMessage({ id, error: String(err && err.message ? err.message : err), ms: 0 });
  }
};
