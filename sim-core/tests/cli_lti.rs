//! Integration tests of `bladesim lti`.

use std::path::PathBuf;
use std::process::Command;

use serde_json::Value;

fn write(name: &str, content: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("bladesim-cli-lti-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let p = dir.join(name);
    std::fs::write(&p, content).expect("write");
    p
}

/// Runs `bladesim --json lti --input FILE ARGS...`; returns (success, stdout, stderr).
fn run(file: &PathBuf, args: &[&str]) -> (bool, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_bladesim"))
        .arg("--json")
        .arg("lti")
        .arg("--input")
        .arg(file)
        .args(args)
        .output()
        .expect("run bladesim");
    (
        out.status.success(),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

fn ok_json(file: &PathBuf, args: &[&str]) -> Value {
    let (ok, stdout, stderr) = run(file, args);
    assert!(ok, "failed: {stderr}");
    assert_eq!(
        stdout.trim().lines().count(),
        1,
        "exactly one JSON line: {stdout}"
    );
    serde_json::from_str(stdout.trim()).expect("stdout is one JSON object")
}

fn f(v: &Value) -> f64 {
    v.as_f64().expect("number")
}

// G = w^2 / (s^2 + 2 z w s + w^2), w = 10 rad/s, z = 0.1
const SECOND_ORDER: &str = r#"{"a": [[0, 1], [-100, -2]], "b": [[0], [100]], "c": [[1, 0]], "d": [[0]], "dt": null,
  "q": [[1, 0], [0, 1]], "r": [[0.1]]}"#;

#[test]
fn poles_of_second_order() {
    let file = write("so_poles.json", SECOND_ORDER);
    let v = ok_json(&file, &["--op", "poles"]);
    let re: Vec<f64> = serde_json::from_value(v["poles_re"].clone()).unwrap();
    let im: Vec<f64> = serde_json::from_value(v["poles_im"].clone()).unwrap();
    assert_eq!(re.len(), 2);
    let wd = (100.0f64 - 1.0).sqrt();
    for (r, i) in re.iter().zip(&im) {
        assert!((r + 1.0).abs() < 1e-12);
        assert!((i.abs() - wd).abs() < 1e-12);
    }
}

#[test]
fn bode_at_resonance_and_channel_selection() {
    let file = write("so_bode.json", SECOND_ORDER);
    let fres = 10.0 / (2.0 * std::f64::consts::PI);
    let arg = format!("0.01,{fres},100");
    let v = ok_json(&file, &["--op", "bode", "--freqs-hz", &arg]);
    let mag: Vec<f64> = serde_json::from_value(v["mag_db"].clone()).unwrap();
    let ph: Vec<f64> = serde_json::from_value(v["phase_deg"].clone()).unwrap();
    assert!((mag[1] - 20.0 * 5.0f64.log10()).abs() < 1e-10, "{mag:?}");
    assert!((ph[1] + 90.0).abs() < 1e-9);
    assert!(mag[0].abs() < 1e-3 && mag[2] < -70.0, "{mag:?}");
    assert!(ph[2] < -178.0 && ph[2] > -180.0, "unwrapped phase {ph:?}");
    // out-of-range channel is refused with a message naming it
    let (ok, _, err) = run(
        &file,
        &["--op", "bode", "--freqs-hz", "1", "--input-index", "3"],
    );
    assert!(!ok);
    assert!(err.contains("input index 3"), "{err}");
    let (ok, _, err) = run(&file, &["--op", "bode"]);
    assert!(!ok && err.contains("--freqs-hz"), "{err}");
}

#[test]
fn norms_closed_form_and_infinite_h2() {
    let file = write("so_norms.json", SECOND_ORDER);
    let v = ok_json(&file, &["--op", "norms"]);
    // H2^2 = w / (4 z) = 25; Hinf = 1/(2 z sqrt(1 - z^2)) at w sqrt(1 - 2 z^2)
    assert!((f(&v["h2"]) - 5.0).abs() < 1e-10);
    let exact = 1.0 / (2.0 * 0.1 * (1.0f64 - 0.01).sqrt());
    assert!((f(&v["hinf"]) - exact).abs() < 1e-9 * exact);
    let fpk = 10.0 * (1.0f64 - 0.02).sqrt() / (2.0 * std::f64::consts::PI);
    assert!((f(&v["hinf_peak_hz"]) - fpk).abs() < 1e-4 * fpk);
    let with_d = write(
        "so_d.json",
        r#"{"a": [[-1]], "b": [[1]], "c": [[1]], "d": [[0.5]], "dt": null}"#,
    );
    let v = ok_json(&with_d, &["--op", "norms"]);
    assert!(v["h2"].is_null());
    assert!((f(&v["hinf"]) - 1.5).abs() < 1e-9);
}

#[test]
fn c2d_zoh_and_tustin() {
    let file = write(
        "fo.json",
        r#"{"a": [[-3]], "b": [[2]], "c": [[1]], "d": [[0]], "dt": null}"#,
    );
    let v = ok_json(&file, &["--op", "c2d", "--dt", "0.01"]);
    assert_eq!(f(&v["dt"]), 0.01);
    assert!((f(&v["a"][0][0]) - (-0.03f64).exp()).abs() < 1e-15);
    assert!((f(&v["b"][0][0]) - 2.0 * (1.0 - (-0.03f64).exp()) / 3.0).abs() < 1e-15);
    let v = ok_json(
        &file,
        &["--op", "c2d", "--dt", "0.01", "--method", "tustin"],
    );
    assert!((f(&v["a"][0][0]) - 0.985 / 1.015).abs() < 1e-15);
    // the output is itself a valid SYS.json: its poles are inside the unit circle
    let disc = write("fo_d.json", &v.to_string());
    let p = ok_json(&disc, &["--op", "poles"]);
    assert!(f(&p["poles_re"][0]).abs() < 1.0);
    let (ok, _, err) = run(&file, &["--op", "c2d", "--dt", "-1"]);
    assert!(!ok && err.contains("dt = -1"), "{err}");
    let (ok, _, err) = run(&file, &["--op", "c2d"]);
    assert!(!ok && err.contains("--dt"), "{err}");
}

#[test]
fn lqr_and_care_double_integrator() {
    // A = [[0,1],[0,0]], B = [0;1], Q = I, R = 1: P = [[sqrt3, 1],[1, sqrt3]], K = [1, sqrt3]
    let file = write(
        "di.json",
        r#"{"a": [[0, 1], [0, 0]], "b": [[0], [1]], "c": [[1, 0]], "d": [[0]], "dt": null, "q": [[1, 0], [0, 1]], "r": [[1]]}"#,
    );
    let s3 = 3f64.sqrt();
    let v = ok_json(&file, &["--op", "lqr"]);
    assert!((f(&v["k"][0][0]) - 1.0).abs() < 1e-12);
    assert!((f(&v["k"][0][1]) - s3).abs() < 1e-12);
    assert!((f(&v["p"][0][0]) - s3).abs() < 1e-12);
    let v = ok_json(&file, &["--op", "care"]);
    assert!((f(&v["x"][1][1]) - s3).abs() < 1e-12);
    assert!((f(&v["x"][0][1]) - 1.0).abs() < 1e-12);
    assert!(f(&v["residual"]) < 1e-14);
}

#[test]
fn errors_name_the_problem() {
    let cases: [(&str, &str, &[&str], &str); 6] = [
        (
            "bad_json.json",
            "{\"a\": [[0, 1],\n [1, 0]",
            &["--op", "poles"],
            "line 2",
        ),
        (
            "bad_size.json",
            r#"{"a": [[0, 1], [-1, 0]], "b": [[0], [1], [2]], "c": [[1, 0]], "d": [[0]]}"#,
            &["--op", "poles"],
            "B has 3 rows",
        ),
        (
            "unstable.json",
            r#"{"a": [[1]], "b": [[1]], "c": [[1]], "d": [[0]]}"#,
            &["--op", "norms"],
            "unstable",
        ),
        (
            "no_solution.json",
            r#"{"a": [[1, 0], [0, -1]], "b": [[0], [1]], "c": [[1, 0]], "d": [[0]], "q": [[1, 0], [0, 1]], "r": [[1]]}"#,
            &["--op", "care"],
            "no stabilising solution",
        ),
        (
            "no_q.json",
            r#"{"a": [[-1]], "b": [[1]], "c": [[1]], "d": [[0]]}"#,
            &["--op", "lqr"],
            "\"q\"",
        ),
        (
            "unknown_field.json",
            r#"{"a": [[-1]], "b": [[1]], "c": [[1]], "d": [[0]], "x": 1}"#,
            &["--op", "poles"],
            "unknown field",
        ),
    ];
    for (name, content, args, needle) in cases {
        let file = write(name, content);
        let (ok, stdout, stderr) = run(&file, args);
        assert!(!ok, "{name} should fail");
        assert!(stdout.is_empty(), "{name}: nothing on stdout: {stdout}");
        assert!(stderr.contains(needle), "{name}: {stderr}");
    }
    let (ok, _, err) = run(&PathBuf::from("/nonexistent/sys.json"), &["--op", "poles"]);
    assert!(!ok && err.contains("cannot read"), "{err}");
}
