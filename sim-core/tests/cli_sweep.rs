//! `bladesim sweep`: the robustness map, its JSON, and its refusals.

fn bladesim(args: &[&str]) -> std::process::Output {
    std::process::Command::new(env!("CARGO_BIN_EXE_bladesim"))
        .args(args)
        .output()
        .expect("run bladesim")
}

#[test]
fn sweep_prints_one_cell_per_combination_with_the_nominal_design_at_the_nominal_cell() {
    let out = bladesim(&[
        "sweep",
        "--preset",
        "mr-patch-h2hinf",
        "--added-mass-pct",
        "0:12:3",
        "--air-speed",
        "8:12:2",
        "--json",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("one JSON object");
    let cells = v["cells"].as_array().expect("cells");
    assert_eq!(cells.len(), 6);
    for c in cells {
        for k in ["added_mass_pct", "air_speed_m_s", "reduction_db", "stable"] {
            assert!(c.get(k).is_some(), "cell has {k}: {c}");
        }
    }
    // Added mass slowest: the first two cells are the nominal blade (Table 5.1's design).
    assert_eq!(cells[0]["added_mass_pct"], 0.0);
    assert_eq!(cells[1]["air_speed_m_s"], 12.0);
    let design = bladesim(&["design", "--preset", "mr-patch-h2hinf", "--json"]);
    let d: serde_json::Value = serde_json::from_slice(&design.stdout).expect("design JSON");
    let nominal = d["gain_reduction_db"][0].as_f64().expect("mode 1");
    let cell = cells[0]["reduction_db"][0].as_f64().expect("cell mode 1");
    assert!(
        (cell - nominal).abs() < 1e-6,
        "{cell} vs the design's {nominal}"
    );
    assert!(
        cells.iter().all(|c| c["stable"] == true),
        "Design-1 holds to 12 % added mass"
    );
}

#[test]
fn a_moved_sensor_can_destabilise_the_nominal_loop_and_bad_ranges_are_refused() {
    let out = bladesim(&[
        "sweep",
        "--preset",
        "mr-patch-h2hinf",
        "--added-mass-pct",
        "0:0:1",
        "--sensor-position",
        "0.5:0.7:2",
        "--json",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("JSON");
    let cells = v["cells"].as_array().expect("cells");
    assert_eq!(cells[0]["sensor_position_m"], 0.5);
    assert_eq!(cells[0]["stable"], false, "{}", cells[0]);
    assert!(cells[0]["reduction_db"][0].is_null());
    assert_eq!(cells[1]["stable"], true);
    let bad = bladesim(&[
        "sweep",
        "--preset",
        "mr-patch-h2hinf",
        "--added-mass-pct",
        "0:500:3",
    ]);
    assert!(!bad.status.success());
    let e = String::from_utf8_lossy(&bad.stderr);
    assert!(e.contains("--added-mass-pct") && e.contains("500"), "{e}");
    let bad = bladesim(&[
        "sweep",
        "--preset",
        "mr-patch-h2hinf",
        "--air-speed",
        "5:x:3",
    ]);
    assert!(String::from_utf8_lossy(&bad.stderr).contains("'x' is not a number"));
}

#[test]
fn a_sweep_over_the_cap_is_refused_naming_it() {
    let out = bladesim(&[
        "sweep",
        "--preset",
        "mr-patch-h2hinf",
        "--added-mass-pct",
        "0:20:50",
        "--air-speed",
        "5:15:50",
        "--sensor-position",
        "0.5:0.8:50",
    ]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success(), "{err}");
    assert!(
        err.contains("125000 cells") && err.contains("at most 2500"),
        "{err}"
    );
}
