//! `bladesim design` and `bladesim bode` end to end.

#![allow(clippy::unwrap_used)] // test helpers

mod common;

use common::run as bladesim;

#[test]
fn design_mixed_reports_bounds_norms_and_reductions() {
    let dir = std::env::temp_dir().join(format!("bladesim-gp-{}.json", std::process::id()));
    let path = dir.to_string_lossy().into_owned();
    let (ok, out, err) = bladesim(&[
        "--json",
        "design",
        "--preset",
        "mr-filled-h2hinf",
        "--export-generalized",
        &path,
    ]);
    assert!(ok, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    let gamma = v["gamma_bound"].as_f64().unwrap();
    let hinf = v["achieved_hinf"].as_f64().unwrap();
    let nu = v["h2_bound"].as_f64().unwrap();
    let h2 = v["achieved_h2"].as_f64().unwrap();
    assert!(hinf <= gamma * 1.001, "{hinf} > {gamma}");
    assert!(h2 <= nu * 1.001, "{h2} > {nu}");
    assert_eq!(v["closed_loop_stable"], true);
    let margin = v["small_gain_margin"].as_f64().unwrap();
    assert!(margin > 0.0 && margin < 1.0, "small-gain margin {margin}");
    let red: Vec<f64> = v["gain_reduction_db"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    assert!(red.len() >= 3);
    assert!(red[0] > 10.0 && red[1] > 5.0, "{red:?}");
    assert!(
        v["plant_source"]
            .as_str()
            .unwrap()
            .contains("sim_core::plant"),
        "{v}"
    );
    for r in &red[2..] {
        assert!(r.abs() < 1.0, "spillover: {red:?}");
    }
    assert!(v["controller"]["a"].is_array());
    assert!(v["plant"]["a"].is_array());
    let g: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&dir).unwrap()).unwrap();
    for key in [
        "A", "B1", "B2", "C1", "D11", "D12", "C2", "D21", "D22", "Cy", "Dy1", "alpha", "beta",
    ] {
        assert!(!g[key].is_null(), "{key} missing");
    }
    let _ = std::fs::remove_file(&dir);
}

#[test]
fn design_unknown_preset_is_a_clear_error() {
    let (ok, _, err) = bladesim(&["design", "--preset", "nope"]);
    assert!(!ok);
    assert!(
        err.contains("unknown preset") && err.contains("mr-patch-h2hinf"),
        "{err}"
    );
}

#[test]
fn bode_closed_loop_is_below_open_loop_at_mode_one() {
    let args = |l: &'static str| {
        vec![
            "--json",
            "bode",
            "--preset",
            "mr-filled-h2hinf",
            "--loop",
            l,
            "--fmin-hz",
            "1",
            "--fmax-hz",
            "100",
            "--points",
            "300",
        ]
    };
    let (ok, open, err) = bladesim(&args("open"));
    assert!(ok, "{err}");
    let (ok, closed, err) = bladesim(&args("closed"));
    assert!(ok, "{err}");
    let o: serde_json::Value = serde_json::from_str(&open).unwrap();
    let c: serde_json::Value = serde_json::from_str(&closed).unwrap();
    let peak = |v: &serde_json::Value| {
        v["mag_db"]
            .as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_f64().unwrap())
            .fold(f64::NEG_INFINITY, f64::max)
    };
    assert_eq!(o["freq_hz"].as_array().unwrap().len(), 300);
    assert!(peak(&c) < peak(&o) - 3.0);
}

#[test]
fn bode_rejects_bad_range() {
    let (ok, _, err) = bladesim(&[
        "bode",
        "--preset",
        "mr-filled-h2hinf",
        "--fmin-hz",
        "100",
        "--fmax-hz",
        "10",
    ]);
    assert!(!ok);
    assert!(err.contains("--fmax-hz = 10"), "{err}");
}

#[test]
fn design_and_bode_take_every_preset_and_a_scenario_file_like_simulate() {
    // `reference` used to be "unknown preset" for design and bode.
    for args in [
        &["--json", "design", "--preset", "reference"][..],
        &[
            "--json",
            "bode",
            "--preset",
            "reference",
            "--loop",
            "closed",
            "--points",
            "50",
        ][..],
        &[
            "--json",
            "design",
            "--preset",
            "mr-filled-switching-lqg-15ms",
        ][..],
    ] {
        let (ok, out, err) = bladesim(args);
        assert!(ok, "{args:?}: {err}");
        let v: serde_json::Value = serde_json::from_str(&out).unwrap();
        assert!(v["preset"].is_string(), "{v}");
    }
    // The same scenario from a file: the same controller as the preset, and bode's closed loop
    // lies below its open loop at mode 1.
    let text = sim_core::scenario::Scenario::preset("mr-patch-h2hinf")
        .unwrap()
        .to_json_string();
    let path = std::env::temp_dir().join(format!("bladesim-sc-{}.json", std::process::id()));
    std::fs::write(&path, text).unwrap();
    let file = path.to_string_lossy().into_owned();
    let design = |src: &[&str]| -> serde_json::Value {
        let mut args = vec!["--json", "design"];
        args.extend_from_slice(src);
        let (ok, out, err) = bladesim(&args);
        assert!(ok, "{err}");
        serde_json::from_str(&out).unwrap()
    };
    let a = design(&["--scenario", &file]);
    let b = design(&["--preset", "mr-patch-h2hinf"]);
    assert_eq!(a["gain_reduction_db"], b["gain_reduction_db"]);
    assert_eq!(a["source"], "shipped");
    let (ok, out, err) = bladesim(&[
        "--json",
        "bode",
        "--scenario",
        &file,
        "--loop",
        "closed",
        "--points",
        "400",
    ]);
    assert!(ok, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    let f = |k: &str| -> Vec<f64> {
        v[k].as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_f64().unwrap())
            .collect()
    };
    let (freq, closed, open) = (f("freq_hz"), f("mag_db"), f("open_mag_db"));
    let mode1 = f("modes_hz")[0];
    let i = freq.iter().position(|x| *x >= mode1).unwrap();
    assert!(
        closed[i] < open[i] - 10.0,
        "mode 1: {} vs {}",
        closed[i],
        open[i]
    );
    assert_eq!(f("delta_m_db").len(), freq.len());
    let _ = std::fs::remove_file(&path);
    // Exactly one source.
    let (ok, _, err) = bladesim(&["design", "--preset", "reference", "--scenario", &file]);
    assert!(!ok && err.contains("--scenario"), "{err}");
}

#[test]
fn the_order_of_the_flags_never_picks_a_design_made_for_another_sensor() {
    // The sensor at 0.6 m with or without the controller flags: one live design for 0.6 m,
    // never the shipped one made for 0.7 m.
    let base = [
        "design",
        "--preset",
        "mr-patch-h2hinf",
        "--sensor-position-m",
        "0.6",
        "--json",
    ];
    let mut runs = Vec::new();
    for extra in [&[][..], &["--design", "1"], &["--method", "mixed"]] {
        let mut args = base.to_vec();
        args.extend_from_slice(extra);
        let v = common::json(&args);
        assert_eq!(v["source"], "live", "{extra:?}: {v}");
        runs.push(v["gain_reduction_db"].clone());
    }
    assert!(runs.iter().all(|r| *r == runs[0]), "{runs:?}");
    let r1 = runs[0][0].as_f64().unwrap();
    let r2 = runs[0][1].as_f64().unwrap();
    // The live design for 0.6 m (issue 25): 38.52 / -3.19 dB.
    assert!(
        (r1 - 38.52).abs() < 0.05 && (r2 + 3.19).abs() < 0.05,
        "{r1} {r2}"
    );
    // At the preset's own 0.7 m the shipped design runs.
    let v = common::json(&[
        "design",
        "--preset",
        "mr-patch-h2hinf",
        "--design",
        "1",
        "--json",
    ]);
    assert_eq!(v["source"], "shipped", "{v}");
}
