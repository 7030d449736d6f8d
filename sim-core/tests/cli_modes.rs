//! Integration tests of `bladesim modes`.

use std::process::Command;

fn bladesim(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_bladesim"))
        .args(args)
        .output()
        .expect("run bladesim")
}

fn json(args: &[&str]) -> serde_json::Value {
    let out = bladesim(args);
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("one JSON object on stdout")
}

fn freqs(v: &serde_json::Value) -> Vec<f64> {
    v["frequencies_hz"]
        .as_array()
        .expect("array")
        .iter()
        .map(|f| f.as_f64().expect("number"))
        .collect()
}

#[test]
fn hollow_beam_default_matches_table_2_1() {
    let v = json(&["--json", "modes", "--blade", "hollow"]);
    assert_eq!(v["model"], "beam");
    assert_eq!(v["params"], "calibrated");
    let f = freqs(&v);
    assert_eq!(f.len(), 5);
    for (ours, thesis) in f.iter().zip([9.5, 59.5, 167.0, 326.0, 531.5]) {
        assert!((ours / thesis - 1.0).abs() < 0.02, "{ours} vs {thesis}");
    }
    let m = v["blade_mass_kg"].as_f64().expect("mass");
    assert!((m - 0.3041 * 0.8).abs() < 1e-9, "{m}");
}

#[test]
fn lumped_filled_with_tip_mass() {
    let v = json(&[
        "modes",
        "--blade",
        "mr-filled",
        "--model",
        "lumped",
        "--elements",
        "7",
        "--tip-mass-ratio",
        "0.12",
        "--modes",
        "3",
        "--json",
    ]);
    assert_eq!(v["model"], "lumped");
    assert_eq!(v["elements"], 7);
    let f = freqs(&v);
    assert_eq!(f.len(), 3);
    let plain = freqs(&json(&[
        "--json",
        "modes",
        "--blade",
        "mr-filled",
        "--model",
        "lumped",
    ]));
    for k in 0..3 {
        assert!(f[k] < plain[k]);
    }
}

#[test]
fn table52_params_and_text_output() {
    let out = bladesim(&["modes", "--blade", "pzt-patch", "--params", "table-5.2"]);
    assert!(out.status.success());
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        text.contains("Table 5.2") && text.contains("mode  1:"),
        "{text}"
    );
}

#[test]
fn bad_values_fail_with_clear_errors() {
    let cases: [(&[&str], &str); 5] = [
        (
            &["modes", "--model", "lumped", "--elements", "1"],
            "--elements = 1",
        ),
        (
            &["modes", "--tip-mass-ratio", "-0.1"],
            // issue 17: was reported as `point_mass_ratio`
            "--tip-mass-ratio = -0.1",
        ),
        (&["modes", "--blade", "wooden"], "unknown blade 'wooden'"),
        (&["modes", "--params", "table52"], "unknown parameter set"),
        (&["modes", "--modes", "0"], "--modes = 0"),
    ];
    for (args, msg) in cases {
        let out = bladesim(args);
        assert!(!out.status.success(), "{args:?} succeeded");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(msg), "{args:?}: {err}");
        assert!(out.stdout.is_empty(), "{args:?} printed to stdout");
    }
}
