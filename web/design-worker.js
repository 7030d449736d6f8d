// The page's design worker: solves the LMI of a mixed H2/Hinf design off the main thread, so
// the page keeps drawing. Messages in: {id, request} (JSON text of sim-core's LmiRequest).
// Messages out: {id, progress} (solver iterations so far), then {id, answer, ms} (JSON text of
// the solution or {"error": ...}). Cancel = terminate the worker (the page makes a new one).
import { instantiateLmi } from "./lmi-wasi.mjs";

let current = null;
const ready = fetch(new URL("./bladesim_lmi.wasm", import.meta.url))
  .then((r) => {
    if (!r.ok) throw new Error(`bladesim_lmi.wasm: HTTP ${r.status}`);
    return r.arrayBuffer();
  })
  .then((bytes) => instantiateLmi(bytes, (n) => self.postMessage({ id: current, progress: n })));

self.onmessage = async (ev) => {
  const { id, request } = ev.data;
  current = id;
  const t0 = performance.now();
  try {
    const lmi = await ready;
    const answer = lmi.solve(request);
    self.postMessage({ id, answer, ms: performance.now() - t0 });
  } catch (e) {
    self.postMessage({ id, answer: JSON.stringify({ error: `design worker: ${e}` }), ms: performance.now() - t0 });
  }
};
