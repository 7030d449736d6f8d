//! `bladesim simulate` end to end.
#![allow(clippy::unwrap_used)] // test helpers: a failed unwrap is a failed test

use std::process::Command;

mod common;

fn bladesim(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_bladesim"))
        .args(args)
        .output()
        .expect("bladesim runs")
}

#[test]
fn simulate_preset_prints_the_metrics_as_json() {
    let v = common::json(&[
        "simulate",
        "--preset",
        "reference",
        "--duration",
        "3",
        "--settle-s",
        "0.5",
        "--json",
    ]);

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
fn seeds_give_the_mean_and_its_95_percent_interval() {
    let v = common::json(&[
        "simulate",
        "--preset",
        "mr-patch-h2hinf",
        "--duration",
        "20",
        "--seed",
        "7",
        "--seeds",
        "3",
        "--json",
    ]);
    assert_eq!(v["seeds"], serde_json::json!([7, 8, 9]));
    let per: Vec<f64> = v["reduction_db_per_seed"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    // the first seed is the single run the other fields report
    assert_eq!(per[0], v["reduction_db"].as_f64().unwrap());
    let mean = per.iter().sum::<f64>() / 3.0;
    assert!((v["reduction_db_mean"].as_f64().unwrap() - mean).abs() < 1e-12);
    let ci = v["reduction_db_ci95"].as_array().unwrap();
    let (lo, hi) = (ci[0].as_f64().unwrap(), ci[1].as_f64().unwrap());
    // t(0.975, 2) = 4.303: the half width is 4.303 s / sqrt(3)
    let s = (per.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / 2.0).sqrt();
    assert!(
        ((hi - lo) / 2.0 - 4.302_653 * s / 3f64.sqrt()).abs() < 1e-5,
        "{lo} {hi} {s}"
    );
    let (ok, _, err) = common::run(&["simulate", "--preset", "reference", "--seeds", "0"]);
    assert!(
        !ok && err.contains("--seeds = 0 is out of range (1 to 1000)"),
        "{err}"
    );
}

#[test]
fn a_duration_without_a_metrics_window_names_the_fields() {
    let v = common::json(&[
        "simulate",
        "--preset",
        "mr-patch-h2hinf",
        "--duration",
        "5",
        "--json",
    ]);
    let w = v["warning"].as_str().unwrap();
    assert!(
        w.contains("duration_s = 5 s leaves no metrics window") && w.contains("settle_s = 8 s"),
        "{w}"
    );
    assert_eq!(v["reduction_db"], 0.0);
    let v = common::json(&[
        "simulate",
        "--preset",
        "mr-patch-h2hinf",
        "--duration",
        "5",
        "--settle-s",
        "0.5",
        "--json",
    ]);
    assert!(
        v["warning"].is_null() && v["reduction_db"].as_f64().unwrap() > 3.0,
        "{v}"
    );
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
            "--settle-s",
            "0.5",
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
        err.contains("--air-speed = 99") && err.contains("0 to 30 m/s"),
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

#[test]
fn contact_with_the_magnet_is_a_reported_outcome() {
    // issue 17: at 30 m/s and 30 deg the blade sits on the magnet most of the run and
    // `stable` was true, with contact only in the CSV's `in_contact` column
    let v = common::json(&[
        "simulate",
        "--preset",
        "reference",
        "--air-speed",
        "30",
        "--aoa-deg",
        "30",
        "--duration",
        "2",
        "--settle-s",
        "0.5",
        "--json",
    ]);

    // Over the metrics window (from 1.5 s).
    let fraction = v["contact_fraction"].as_f64().unwrap();
    assert!(fraction > 0.5 && fraction <= 1.0, "{v}");
    let first = v["first_contact_s"].as_f64().unwrap();
    assert!((1.5..2.0).contains(&first), "{v}");
    assert_eq!(v["ends_in_contact"], true, "{v}");
    let saturated = v["saturated_fraction"].as_f64().unwrap();
    assert!((0.0..=1.0).contains(&saturated), "{v}");
    // `stable` is not true without a word: either the run ends off the magnet and the
    // outcome says it touched, or it ends on it and is not stable
    let outcome = v["outcome"].as_str().unwrap();
    if v["ends_in_contact"] == true {
        assert_eq!(v["stable"], false, "{v}");
        assert!(outcome.contains("ends on the magnet"), "{outcome}");
    } else {
        assert!(outcome.contains("touched the magnet"), "{outcome}");
    }
    assert_eq!(v["diverged"], false);

    // a quiet run never touches and says so
    let out = bladesim(&[
        "simulate",
        "--preset",
        "reference",
        "--duration",
        "2",
        "--json",
    ]);
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["contact_fraction"].as_f64(), Some(0.0), "{v}");
    assert!(v["first_contact_s"].is_null(), "{v}");
    assert_eq!(v["stable"], true);
    assert_eq!(
        v["outcome"].as_str().map(|s| s.starts_with("stable;")),
        Some(true)
    );
}

/// The MR patch's Design-1 preset at `air_speed` m/s as a scenario file, switched on from a
/// zero controller state (`bumpless_switch: false`, the thesis's form) or bumpless.
fn mr_patch_at(air_speed: f64, bumpless: bool, tag: &str) -> std::path::PathBuf {
    let text = include_str!("../../assets/presets/mr-patch-h2hinf.json");
    let mut v: serde_json::Value = serde_json::from_str(text).unwrap();
    v["load"]["air_speed_m_s"] = serde_json::json!(air_speed);
    v["bumpless_switch"] = serde_json::json!(bumpless);
    v["duration_s"] = serde_json::json!(3.0);
    v["settle_s"] = serde_json::json!(0.5);
    let path = std::env::temp_dir().join(format!(
        "bladesim-{tag}-{}-{air_speed}-{bumpless}.json",
        std::process::id()
    ));
    std::fs::write(&path, v.to_string()).unwrap();
    path
}

#[test]
fn a_run_bouncing_on_the_magnet_is_never_stable_whatever_its_last_step() {
    // Switched on from a zero state at 20 m/s the MR patch's Design-1 pulls the blade onto the
    // magnet and it keeps bouncing there; `stable` once came from the last plant step alone.
    let file = mr_patch_at(20.0, false, "bounce");
    let args = ["simulate", "--scenario", file.to_str().unwrap(), "--json"];
    let v = common::json(&args);
    assert!(v["contact_fraction"].as_f64().unwrap() > 0.0, "{v}");
    assert_eq!(v["stable"], false, "{v}");
    assert_ne!(v["verdict"], "stable", "{v}");
    assert!(v["contact_s"].as_f64().unwrap() > 0.0, "{v}");
    assert!(
        v["outcome"].as_str().unwrap().starts_with("NOT STABLE"),
        "{v}"
    );
    // The same rule over seeds.
    let mut seeds = args.to_vec();
    seeds.extend(["--seeds", "2"]);
    let v = common::json(&seeds);
    assert_eq!(v["seed_statistics"]["all_stable"], false, "{v}");
    std::fs::remove_file(file).ok();
}

#[test]
fn a_bumpless_switch_on_does_not_kick_the_blade_onto_the_magnet() {
    // Bumpless (the default): in the second after the switch-on at 1 s the controlled tip's
    // peak stays within 1.2 times the twin's, and the loop is stable where the cold start
    // pulled the blade in (18 to 30 m/s).
    for speed in [10.0, 20.0, 30.0] {
        let file = mr_patch_at(speed, true, "bumpless");
        let csv = file.with_extension("csv");
        let v = common::json(&[
            "simulate",
            "--scenario",
            file.to_str().unwrap(),
            "--csv",
            csv.to_str().unwrap(),
            "--json",
        ]);
        assert_eq!(v["stable"], true, "{speed} m/s: {v}");
        let text = std::fs::read_to_string(&csv).unwrap();
        let (mut peak, mut twin) = (0.0f64, 0.0f64);
        for line in text.lines().skip(1) {
            let f: Vec<f64> = line.split(',').map(|x| x.parse().unwrap()).collect();
            if (1.0..2.0).contains(&f[0]) {
                peak = peak.max(f[1].abs());
                twin = twin.max(f[3].abs());
            }
        }
        assert!(
            peak <= 1.2 * twin,
            "{speed} m/s: peak {peak} against twin {twin}"
        );
        std::fs::remove_file(file).ok();
        std::fs::remove_file(csv).ok();
    }
}

#[test]
fn scenario_file_errors_name_the_json_path_once_and_accept_a_bom() {
    let dir = std::env::temp_dir().join(format!("bladesim-cli-json-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let good = String::from_utf8(
        bladesim(&[
            "--json",
            "simulate",
            "--preset",
            "reference",
            "--duration",
            "0.01",
        ])
        .stdout,
    )
    .unwrap();
    assert!(!good.is_empty());
    // the preset's own text, as a user would save it
    let sc = sim_core::scenario::Scenario::preset("reference").unwrap();
    let text = sc.to_json_string();
    let run_file = |name: &str, body: &str| {
        let file = dir.join(name);
        std::fs::write(&file, body).unwrap();
        let out = bladesim(&[
            "simulate",
            "--scenario",
            file.to_str().unwrap(),
            "--duration",
            "0.05",
        ]);
        (
            out.status.success(),
            String::from_utf8_lossy(&out.stderr).into_owned(),
        )
    };
    // a UTF-8 BOM (Windows editors) is accepted
    let (ok, err) = run_file("bom.json", &format!("\u{feff}{text}"));
    assert!(ok, "{err}");
    // a wrong type names its JSON path, and the message is printed once
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    let mut bad = v.clone();
    bad["blade"]["zeta"] = serde_json::Value::Null;
    let (ok, err) = run_file("null.json", &bad.to_string());
    assert!(
        !ok && err.contains("blade.zeta: invalid type: null"),
        "{err}"
    );
    assert_eq!(err.matches("invalid type").count(), 1, "{err}");
    // a struct given as an array (read by position before) is refused
    let mut bad = v.clone();
    bad["rates"] = serde_json::json!([10000, 2000, 1000]);
    let (ok, err) = run_file("array.json", &bad.to_string());
    assert!(
        !ok && err.contains("rates") && err.contains("found an array"),
        "{err}"
    );
    std::fs::remove_dir_all(&dir).ok();
}
