// The LMI solver module (sim-core built for wasm32-wasip1 with the feature `worker`, see
// sim-core/src/design_worker.rs): instantiation with the few WASI calls Rust's std makes, and
// solve(requestJson) -> answerJson. Used by web/design-worker.js (the page) and by node tests.

/** Instantiates the module from its bytes; `onProgress(iterations)` hears the solver. */
export async function instantiateLmi(bytes, onProgress = () => {}) {
  let memory;
  const view = () => new DataView(memory.buffer);
  const ERRNO_SUCCESS = 0;
  const ERRNO_BADF = 8;
  const wasi = {
    random_get(ptr, len) {
      crypto.getRandomValues(new Uint8Array(memory.buffer, ptr, len));
      return ERRNO_SUCCESS;
    },
    environ_sizes_get(countPtr, sizePtr) {
      view().setUint32(countPtr, 0, true);
      view().setUint32(sizePtr, 0, true);
      return ERRNO_SUCCESS;
    },
    environ_get() {
      return ERRNO_SUCCESS;
    },
    clock_time_get(_id, _precision, outPtr) {
      const ns = BigInt(Math.round(performance.now() * 1e6));
      view().setBigUint64(outPtr, ns, true);
      return ERRNO_SUCCESS;
    },
    fd_write(fd, iovs, iovsLen, writtenPtr) {
      // stdout/stderr (a panic message) to the console.
      let text = "";
      let n = 0;
      for (let i = 0; i < iovsLen; i++) {
        const p = view().getUint32(iovs + 8 * i, true);
        const l = view().getUint32(iovs + 8 * i + 4, true);
        text += new TextDecoder().decode(new Uint8Array(memory.buffer, p, l));
        n += l;
      }
      if (text.trim()) (fd === 2 ? console.error : console.log)(`[lmi] ${text.trimEnd()}`);
      view().setUint32(writtenPtr, n, true);
      return ERRNO_SUCCESS;
    },
    fd_close() {
      return ERRNO_BADF;
    },
    fd_prestat_get() {
      return ERRNO_BADF;
    },
    fd_prestat_dir_name() {
      return ERRNO_BADF;
    },
    proc_exit(code) {
      throw new Error(`LMI module exited with code ${code}`);
    },
  };
  const { instance } = await WebAssembly.instantiate(bytes, {
    wasi_snapshot_preview1: wasi,
    bladesim: { lmi_progress: (n) => onProgress(n) },
  });
  memory = instance.exports.memory;
  const e = instance.exports;
  return {
    /** Solves a request (JSON text); returns the answer as JSON text. */
    solve(requestJson) {
      const bytesIn = new TextEncoder().encode(requestJson);
      const ptr = e.bladesim_alloc(bytesIn.length);
      new Uint8Array(memory.buffer, ptr, bytesIn.length).set(bytesIn);
      e.bladesim_solve_lmi(ptr, bytesIn.length);
      const out = new Uint8Array(memory.buffer, e.bladesim_result_ptr(), e.bladesim_result_len());
      return new TextDecoder().decode(out.slice());
    },
  };
}
