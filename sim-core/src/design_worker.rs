//! The page's design worker (feature `worker`, built for `wasm32-wasip1`): this crate as its
//! own small wasm module with the LMI solver, run by `web/design-worker.js` in a Web Worker, so
//! a mixed H2/Hinf synthesis runs off the page's main thread (which keeps drawing) and the
//! page's bundle carries no solver. It solves [`crate::synthesis::lmi_job`] requests only; the
//! rest of the design runs on the main thread through the one design path.
//!
//! WASI, not `wasm32-unknown-unknown`: the BLAS/LAPACK bindings Clarabel calls through need
//! `libc`'s C types, which `libc` defines for WASI only. The interface is plain C ABI (the
//! worker script supplies the few WASI calls std makes): write the request's UTF-8 bytes into
//! [`bladesim_alloc`]'s buffer, call [`bladesim_solve_lmi`], read the answer at
//! [`bladesim_result_ptr`] / [`bladesim_result_len`].

#![allow(unsafe_code)]

use std::sync::Mutex;

use crate::synthesis::lmi_job;

#[link(wasm_import_module = "bladesim")]
unsafe extern "C" {
    /// The running count of solver iterations (progress), to the worker script.
    safe fn lmi_progress(iterations: u32);
}

static RESULT: Mutex<Vec<u8>> = Mutex::new(Vec::new());

fn tell(iterations: u32) {
    lmi_progress(iterations);
}

/// A buffer of `len` bytes for the request (owned by the module until the next solve).
#[unsafe(no_mangle)]
pub extern "C" fn bladesim_alloc(len: usize) -> *mut u8 {
    let mut v = vec![0u8; len];
    let p = v.as_mut_ptr();
    std::mem::forget(v);
    p
}

/// Solves the request of `len` bytes at `ptr` (from [`bladesim_alloc`], freed here); the
/// answer (solution JSON or `{"error": ...}`) is then at [`bladesim_result_ptr`].
///
/// # Safety
/// `ptr` must come from `bladesim_alloc(len)` and not be used afterwards.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn bladesim_solve_lmi(ptr: *mut u8, len: usize) {
    // SAFETY: the caller passes back a buffer of `bladesim_alloc(len)`, a Vec of that length.
    let bytes = unsafe { Vec::from_raw_parts(ptr, len, len) };
    let request = String::from_utf8_lossy(&bytes);
    lmi_job::set_progress_observer(Some(tell));
    let out = lmi_job::solve_json_text(&request);
    lmi_job::set_progress_observer(None);
    if let Ok(mut r) = RESULT.lock() {
        *r = out.into_bytes();
    }
}

/// Address of the last answer.
#[unsafe(no_mangle)]
pub extern "C" fn bladesim_result_ptr() -> *const u8 {
    RESULT.lock().map_or(std::ptr::null(), |r| r.as_ptr())
}

/// Length in bytes of the last answer.
#[unsafe(no_mangle)]
pub extern "C" fn bladesim_result_len() -> usize {
    RESULT.lock().map_or(0, |r| r.len())
}
