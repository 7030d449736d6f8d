//! `bladesim aero` end to end.

mod common;

use common::{json, run};

fn num(v: &serde_json::Value, key: &str) -> f64 {
    v[key]
        .as_f64()
        .unwrap_or_else(|| panic!("{key} missing in {v}"))
}

#[test]
fn aero_forces_follow_eq_5_1() {
    let a = json(&["--json", "aero", "--air-speed", "10", "--aoa-deg", "17.2"]);
    let b = json(&["--json", "aero", "--air-speed", "15", "--aoa-deg", "17.2"]);
    let q = 0.5 * 1.225 * 100.0 * 0.05 * 0.035;
    assert!((num(&a, "drag_n") - num(&a, "drag_coefficient") * q).abs() < 1e-12);
    assert!((num(&a, "lift_n") - num(&a, "lift_coefficient") * q).abs() < 1e-12);
    assert!((num(&b, "drag_n") / num(&a, "drag_n") - 2.25).abs() < 1e-9);
    assert!(num(&a, "fluctuation_rms_n") > 0.0);
    assert!((num(&b, "shedding_hz") / num(&a, "shedding_hz") - 1.5).abs() < 1e-9);
    let below = json(&["--json", "aero", "--air-speed", "10", "--aoa-deg", "10"]);
    assert_eq!(num(&below, "fluctuation_rms_n"), 0.0);
}

#[test]
fn user_polar_file_is_used_and_bad_files_name_the_line() {
    let dir = std::env::temp_dir().join(format!("bladesim-cli-aero-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let good = dir.join("good.dat");
    std::fs::write(&good, "  alpha CL CD\n 0 0.0 0.1\n 90 0.0 1.1\n").expect("write");
    let v = json(&[
        "--json",
        "aero",
        "--air-speed",
        "10",
        "--aoa-deg",
        "45",
        "--polar",
        good.to_str().expect("utf8"),
    ]);
    assert!((num(&v, "drag_coefficient") - 0.6).abs() < 1e-12);
    let bad = dir.join("bad.dat");
    std::fs::write(&bad, "0 0.0 0.1\n10 x 0.2\n").expect("write");
    let (ok, _, err) = run(&[
        "aero",
        "--air-speed",
        "10",
        "--aoa-deg",
        "5",
        "--polar",
        bad.to_str().expect("utf8"),
    ]);
    assert!(!ok && err.contains("line 2"), "{err}");
    let (ok, _, err) = run(&["aero", "--air-speed", "10", "--aoa-deg", "95"]);
    assert!(!ok && err.contains("--aoa-deg = 95"), "{err}");
}
