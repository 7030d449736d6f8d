//! Helpers shared by the `bladesim` command-line tests (`tests/cli_*.rs`).
// Each test crate uses the helpers it needs; the others are not dead code.
#![allow(dead_code)]

use std::process::Command;

/// Runs `bladesim` with `args`: (exit success, stdout, stderr).
pub fn run(args: &[&str]) -> (bool, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_bladesim"))
        .args(args)
        .output()
        .expect("bladesim runs");
    (
        out.status.success(),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// Runs `bladesim` with `args`, asserts success and parses stdout as one JSON object.
pub fn json(args: &[&str]) -> serde_json::Value {
    let (ok, out, err) = run(args);
    assert!(ok, "failed: {err}");
    serde_json::from_str(&out).expect("one JSON object")
}
