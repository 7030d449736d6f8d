//! `bladesim simulate` end to end.
#![allow(clippy::unwrap_used)] // test helpers: a failed unwrap is a failed test

use std::process::Command;

fn bladesim(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_bladesim"))
        .args(args)
        .output()
        .expect("bladesim runs")
}

#[test]
fn simulate_preset_prints_the_metrics_as_json() {
    let out = bladesim(&[
        "simulate",
        "--preset",
        "reference",
        "--duration",
        "3",
        "--json",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    for key in [
        "rms_uncontrolled_m",
        "rms_controlled_m",
        "mean_uncontrolled_m",
        "mean_controlled_m",
        "reduction_db",
        "peak_m",
        "mean_power_w",
        "energy_j",
        "max_current_a",
        "max_voltage_v",
        "wall_s",
        "real_time_factor",
    ] {
        assert!(
            v[key].as_f64().is_some_and(f64::is_finite),
            "{key}: {}",
            v[key]
        );
    }
    assert_eq!(v["stable"], true);
    assert_eq!(v["steps"], 30_000);
    assert!(v["rms_controlled_m"].as_f64() < v["rms_uncontrolled_m"].as_f64());
    assert!(v["reduction_db"].as_f64().unwrap() > 0.0);
}

#[test]
fn schedule_off_gives_no_reduction_and_seed_changes_the_result() {
    let run = |extra: &[&str]| {
        let mut args = vec![
            "simulate",
            "--preset",
            "mr-patch-h2hinf",
            "--duration",
            "2",
            "--json",
        ];
        args.extend_from_slice(extra);
        let out = bladesim(&args);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        serde_json::from_slice::<serde_json::Value>(&out.stdout).unwrap()
    };
    let off = run(&["--schedule", "off"]);
    assert_eq!(off["rms_controlled_m"], off["rms_uncontrolled_m"]);
    assert_eq!(off["reduction_db"].as_f64(), Some(0.0));
    let a = run(&["--seed", "7"]);
    let b = run(&["--seed", "7"]);
    let c = run(&["--seed", "8"]);
    assert_eq!(a["rms_controlled_m"], b["rms_controlled_m"]);
    assert_ne!(a["rms_controlled_m"], c["rms_controlled_m"]);
}

#[test]
fn csv_has_a_header_and_one_row_per_recorded_sample() {
    let dir = std::env::temp_dir().join(format!("bladesim-cli-sim-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let csv = dir.join("run.csv");
    let out = bladesim(&[
        "simulate",
        "--preset",
        "pzt-patch-h2hinf",
        "--duration",
        "0.5",
        "--schedule",
        "repeated",
        "--csv",
        csv.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = std::fs::read_to_string(&csv).unwrap();
    let mut lines = text.lines();
    let header = lines.next().unwrap();
    assert!(header.starts_with("t_s,tip_m,sensor_m,tip_uncontrolled_m"));
    let rows: Vec<&str> = lines.collect();
    assert_eq!(rows.len(), 500); // 1 kHz record rate over 0.5 s
    let cols = header.split(',').count();
    assert!(rows.iter().all(|r| r.split(',').count() == cols));
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn bad_input_is_an_error_naming_the_field() {
    let out = bladesim(&["simulate", "--preset", "reference", "--air-speed", "99"]);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("load.air_speed_m_s = 99") && err.contains("0 to 30 m/s"),
        "{err}"
    );
    let out = bladesim(&["simulate", "--preset", "nope"]);
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("unknown preset"));
    let dir = std::env::temp_dir().join(format!("bladesim-cli-bad-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("bad.json");
    std::fs::write(&file, r#"{"name": "x", "colour": 3}"#).unwrap();
    let out = bladesim(&["simulate", "--scenario", file.to_str().unwrap()]);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("unknown field `colour`"), "{err}");
    std::fs::remove_dir_all(&dir).ok();
}
