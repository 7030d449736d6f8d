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

/// Runs `bladesim --json lti ...` and fails the test if it does not finish within 30 s (the
/// issue's `c2d --dt 1e307` never returned).
fn run_bounded(file: &PathBuf, args: &[&str]) -> (bool, String, String) {
    let mut child = Command::new(env!("CARGO_BIN_EXE_bladesim"))
        .arg("--json")
        .arg("lti")
        .arg("--input")
        .arg(file)
        .args(args)
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .expect("run bladesim");
    let start = std::time::Instant::now();
    loop {
        if child.try_wait().expect("wait").is_some() {
            break;
        }
        if start.elapsed().as_secs() > 30 {
            let _ = child.kill();
            panic!("bladesim lti {args:?} did not return within 30 s");
        }
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    let out = child.wait_with_output().expect("output");
    (
        out.status.success(),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

fn matrix_json(n: usize, entry: impl Fn(usize, usize) -> f64) -> String {
    let rows: Vec<Vec<f64>> = (0..n)
        .map(|i| (0..n).map(|j| entry(i, j)).collect())
        .collect();
    serde_json::to_string(&rows).expect("json")
}

/// SYS.json with state matrix `a` (n x n), B = 1, C = 1, D = 0, Q = I, R = 1.
fn sys_with(n: usize, a: &str) -> String {
    let ones_col: Vec<Vec<f64>> = (0..n).map(|_| vec![1.0]).collect();
    let ones_row = vec![vec![1.0; n]];
    format!(
        r#"{{"a": {a}, "b": {}, "c": {}, "d": [[0]], "dt": null, "q": {}, "r": [[1]]}}"#,
        serde_json::to_string(&ones_col).expect("json"),
        serde_json::to_string(&ones_row).expect("json"),
        matrix_json(n, |i, j| if i == j { 1.0 } else { 0.0 })
    )
}

#[test]
fn huge_sample_times_return_at_once_with_the_reason() {
    let file = write("so_c2d_huge.json", SECOND_ORDER);
    for dt in ["1e307", "1e308", "1e40"] {
        let (ok, stdout, stderr) = run_bounded(&file, &["--op", "c2d", "--dt", dt]);
        assert!(!ok, "dt {dt}: {stdout}");
        assert!(stderr.contains("dt·A overflows"), "dt {dt}: {stderr}");
    }
    // entries of 1e300 with dt = 1e10
    let big = r#"{"a": [[-1e300, 0], [0, -1e300]], "b": [[1], [1]], "c": [[1, 1]], "d": [[0]], "dt": null}"#;
    let file = write("big_c2d.json", big);
    let (ok, _, stderr) = run_bounded(&file, &["--op", "c2d", "--dt", "1e10"]);
    assert!(!ok && stderr.contains("dt·A overflows"), "{stderr}");
}

#[test]
fn clustered_eigenvalues_work_in_every_op() {
    // the issue's 10x10 symmetric matrix: -1 on the diagonal, 0.01 elsewhere (and larger)
    for n in [10, 30, 60] {
        let a = matrix_json(n, |i, j| if i == j { -1.0 } else { 0.01 });
        let file = write(&format!("clustered_{n}.json"), &sys_with(n, &a));
        let v = ok_json(&file, &["--op", "poles"]);
        let mut re: Vec<f64> = serde_json::from_value(v["poles_re"].clone()).unwrap();
        re.sort_by(f64::total_cmp);
        assert!((re[0] + 1.01).abs() < 1e-12, "n {n}: {re:?}");
        assert!((re[n - 1] - (-1.0 + 0.01 * (n - 1) as f64)).abs() < 1e-12);
        let (ok, _, stderr) = run_bounded(&file, &["--op", "norms"]);
        assert!(ok, "norms n {n}: {stderr}");
        if n <= 30 {
            for op in ["lqr", "care"] {
                let (ok, stdout, stderr) = run_bounded(&file, &["--op", op]);
                assert!(ok, "{op} n {n}: {stderr}");
                assert!(
                    !stdout.contains("null") && !stdout.contains("NaN"),
                    "{stdout}"
                );
            }
        }
    }
}

#[test]
fn entries_near_f64_max_are_errors_never_nan() {
    // finite entries of 1e308: the eigenvalues overflow; every op fails with a reason or
    // prints finite numbers, and never prints NaN with exit status 0
    let a = matrix_json(3, |_, _| 1e308);
    let file = write("max_entries.json", &sys_with(3, &a));
    for args in [
        vec!["--op", "poles"],
        vec!["--op", "norms"],
        vec!["--op", "lqr"],
        vec!["--op", "care"],
        vec!["--op", "c2d", "--dt", "0.001"],
        vec!["--op", "bode", "--freqs-hz", "1,10"],
    ] {
        let (ok, stdout, stderr) = run_bounded(&file, &args);
        assert!(
            !stdout.contains("NaN") && !stdout.contains("null"),
            "{args:?}: {stdout}"
        );
        if !ok {
            assert!(
                stderr.starts_with("error: ") && stderr.len() > 10,
                "{args:?}: {stderr}"
            );
        }
    }
    let (ok, _, stderr) = run_bounded(&file, &["--op", "poles"]);
    assert!(!ok && stderr.contains("overflow"), "{stderr}");
}
