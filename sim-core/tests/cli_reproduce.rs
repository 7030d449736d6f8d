//! `bladesim reproduce` end to end.
#![allow(clippy::unwrap_used)] // test code: a failed unwrap is a failed test

use std::process::Command;

fn reproduce(json: bool) -> std::process::Output {
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_bladesim"));
    cmd.args(["reproduce", "--power-run-s", "4"]);
    if json {
        cmd.arg("--json");
    }
    cmd.output().expect("bladesim runs")
}

#[test]
fn every_thesis_table_is_listed_with_our_value_or_a_reason() {
    let out = reproduce(true);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let rows = v["rows"].as_array().unwrap();
    for table in ["2.1", "3.1", "5.1/5.3", "5.3", "5.4", "5.5", "5.6"] {
        assert!(
            rows.iter().any(|r| r["table"] == table),
            "table {table} missing"
        );
    }
    for r in rows {
        let thesis = r["thesis"].as_f64().unwrap();
        match r["ours"].as_f64() {
            Some(ours) => {
                let d = r["difference"].as_f64().unwrap();
                assert!((ours - thesis - d).abs() < 1e-9);
            }
            None => assert!(r["note"].as_str().unwrap().contains("not available")),
        }
    }
    // Table 2.1 is reproduced within 1.5 % by the calibrated beam (MODEL-NOTES 1).
    for r in rows.iter().filter(|r| r["table"] == "2.1") {
        let p = r["difference_percent"].as_f64().unwrap();
        assert!(p.abs() < 1.5, "{r}");
    }
    // The thesis's reductions 18.53 / 9.36 dB appear.
    assert!(rows.iter().any(|r| r["thesis"].as_f64() == Some(18.53)));
    assert!(rows.iter().any(|r| r["thesis"].as_f64() == Some(9.36)));
}

#[test]
fn markdown_table_has_a_header() {
    let out = reproduce(false);
    assert!(out.status.success());
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.starts_with("| Table | Quantity | Thesis | Ours | Difference | Note |"));
    assert!(text.contains("| 5.4 | MR patch total power | 6.31 W |"));
}
