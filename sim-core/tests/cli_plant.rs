//! `bladesim plant` end to end: its output is a SYS.json that `bladesim lti` could read.

mod common;

use common::{json, run};

#[test]
fn reduced_mr_patch_plant_is_a_sys_json() {
    let v = json(&[
        "--json",
        "plant",
        "--blade",
        "mr-patch",
        "--actuator",
        "mr-patch",
        "--order",
        "reduced",
        "--bias-current",
        "2",
    ]);
    let sys: sim_core::lti::SysJson = serde_json::from_value(v.clone()).expect("SYS.json format");
    assert_eq!(sys.a.len(), 5);
    assert_eq!(sys.b[0].len(), 2);
    assert_eq!(sys.c.len(), 1);
    assert!(sys.dt.is_none());
    assert_eq!(v["inputs"][0], "control_current_a");
    assert_eq!(v["inputs"][1], "disturbance_force_n");
    assert_eq!(v["outputs"][0], "sensor_displacement_m");
    assert_eq!(v["state_names"][0], "wq1");
    // First mode frequency sits in A's (1,0) entry (scaled states): about 2 pi 9 Hz, lowered by K_w.
    let w1 = -sys.a[1][0];
    assert!(
        w1 > 2.0 * std::f64::consts::PI * 7.0 && w1 < 2.0 * std::f64::consts::PI * 10.0,
        "{w1}"
    );
}

#[test]
fn full_pzt_plant_and_bad_input() {
    let v = json(&["--json", "plant", "--actuator", "pzt", "--order", "full"]);
    assert_eq!(v["inputs"][0], "pzt_voltage_v");
    assert!(v["a"].as_array().expect("rows").len() >= 8);
    let (ok, _, err) = run(&["plant", "--actuator", "mr-filled", "--bias-current", "30"]);
    assert!(!ok && err.contains("--bias-current = 30"), "{err}");
    let (ok, _, err) = run(&["plant", "--blade", "steel", "--actuator", "mr-filled"]);
    assert!(!ok && err.contains("--blade"), "{err}");
    // Text output reports the critical bias current.
    let (ok, out, _) = run(&["plant", "--actuator", "mr-patch"]);
    assert!(ok && out.contains("critical bias current"), "{out}");
}

#[test]
fn a_bias_above_the_critical_current_is_refused_as_simulate_refuses_it() {
    // Above it the linearisation would be about a spurious equilibrium (issue 28).
    for (blade, bias) in [
        ("mr-filled", "17"),
        ("mr-filled", "4.2"),
        ("mr-patch", "4.5"),
    ] {
        let out = run(&[
            "plant",
            "--blade",
            blade,
            "--actuator",
            blade,
            "--bias-current",
            bias,
        ]);
        let (ok, _, err) = out;
        assert!(!ok, "{blade} at {bias} A");
        assert!(
            err.contains("--bias-current") && err.contains("critical bias current"),
            "{err}"
        );
    }
    // Just below it the plant is given.
    let v = json(&[
        "--json",
        "plant",
        "--blade",
        "mr-patch",
        "--actuator",
        "mr-patch",
        "--bias-current",
        "3.9",
    ]);
    assert!(v["a"].is_array(), "{v}");
}
