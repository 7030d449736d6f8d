//! `bladesim force` end to end.

mod common;

use common::{json, run};

#[test]
fn force_reproduces_table_3_1_at_3_a() {
    let v = json(&[
        "--json",
        "force",
        "--actuator",
        "mr-patch",
        "--current",
        "3",
    ]);
    let fe = v["electromagnet_force_n"].as_f64().expect("number");
    let ft = v["transmitted_force_n"].as_f64().expect("number");
    assert!((fe - 3.88).abs() < 0.01 * 3.88, "{fe}");
    assert!((ft - 2.58).abs() < 0.05 * 2.58, "{ft}");
}

#[test]
fn force_scales_with_gap_and_filled_blade_works() {
    let a = json(&[
        "--json",
        "force",
        "--actuator",
        "mr-filled",
        "--current",
        "2",
        "--gap-m",
        "0.001",
    ]);
    let b = json(&[
        "--json",
        "force",
        "--actuator",
        "mr-filled",
        "--current",
        "2",
        "--gap-m",
        "0.002",
    ]);
    let fa = a["electromagnet_force_n"].as_f64().expect("number");
    let fb = b["electromagnet_force_n"].as_f64().expect("number");
    // 1/g^2 (the iron saturation at 65 N changes this by < 1e-6 at 1.7 N).
    assert!((fa / fb - 4.0).abs() < 1e-5);
    assert!((fa - 1.71).abs() < 0.01 * 1.71);
}

#[test]
fn bad_current_is_named() {
    let (ok, _, err) = run(&["force", "--current", "20"]);
    assert!(!ok);
    assert!(
        err.contains("--current = 20") && err.contains("17"),
        "{err}"
    );
    let (ok, _, err) = run(&["force", "--actuator", "pzt", "--current", "1"]);
    assert!(!ok && err.contains("pzt"), "{err}");
}

#[test]
fn text_output_mentions_the_forces() {
    let (ok, out, _) = run(&["force", "--current", "5"]);
    assert!(ok);
    assert!(
        out.contains("electromagnet force") && out.contains("transmitted"),
        "{out}"
    );
}
