//! Every shipped preset: builds, stays stable, and its controller reduces the vibration.
#![allow(clippy::unwrap_used)] // test helpers: a failed unwrap is a failed test

use sim_core::scenario::Scenario;
use sim_core::sim::{Metrics, Recorder};

fn metrics(name: &str) -> Metrics {
    let sc = Scenario::preset(name).unwrap();
    let (sim, mut state) = sc.build().unwrap();
    let n = (sc.duration_s / sim.plant_dt_s()).round() as u64;
    let mut rec = Recorder::new(sim.plant_dt_s(), 100.0, 1000);
    sim.run_steps(&mut state, n, &mut rec);
    rec.metrics()
}

#[test]
fn controlled_rms_is_below_uncontrolled_for_every_preset() {
    assert!(Scenario::preset_names().len() >= 14);
    for name in Scenario::preset_names() {
        let m = metrics(name);
        assert!(m.stable, "{name} unstable");
        assert!(m.window_steps > 10_000, "{name}: metrics window too short");
        assert!(
            m.rms_controlled_m < m.rms_uncontrolled_m,
            "{name}: controlled {} >= uncontrolled {}",
            m.rms_controlled_m,
            m.rms_uncontrolled_m
        );
        assert!(m.rms_uncontrolled_m > 0.0 && m.reduction_db > 0.0, "{name}");
    }
}

#[test]
fn mr_patch_uses_more_power_than_pzt_patch() {
    // Table 5.4: MR patch 6.31 W, PZT patch 2.26 W (ordering only).
    let mr = metrics("mr-patch-h2hinf");
    let pzt = metrics("pzt-patch-h2hinf");
    assert!(mr.mean_power_w > pzt.mean_power_w, "{mr:?} vs {pzt:?}");
    assert!(pzt.mean_power_w > 0.0);
}

#[test]
fn presets_round_trip_through_json() {
    for name in Scenario::preset_names() {
        let sc = Scenario::preset(name).unwrap();
        assert_eq!(&sc.name, name);
        let back = Scenario::from_json_str(&sc.to_json_string()).unwrap();
        assert_eq!(back, sc);
    }
}

#[test]
fn invalid_scenarios_are_rejected_with_a_clear_message() {
    let good = Scenario::preset("reference").unwrap().to_json_string();
    let bad_speed = good.replace("\"air_speed_m_s\": 10.0", "\"air_speed_m_s\": 45.0");
    assert_ne!(bad_speed, good);
    let err = Scenario::from_json_str(&bad_speed).unwrap_err().to_string();
    assert_eq!(
        err,
        "load.air_speed_m_s = 45 is out of range: allowed 0 to 30 m/s"
    );
    let unknown = good.replacen("\"seed\"", "\"sede\": 1, \"seed\"", 1);
    let err = Scenario::from_json_str(&unknown).unwrap_err().to_string();
    assert!(err.contains("unknown field `sede`"), "{err}");
    let bias = good.replace("\"bias_current_a\": 2.0", "\"bias_current_a\": 20.0");
    let err = Scenario::from_json_str(&bias).unwrap_err().to_string();
    assert!(
        err.contains("actuator.bias_current_a = 20") && err.contains("0 to 17 A"),
        "{err}"
    );
    let rates = good.replace("\"control_hz\": 2000.0", "\"control_hz\": 3000.0");
    let err = Scenario::from_json_str(&rates).unwrap_err().to_string();
    assert!(err.contains("integer multiple"), "{err}");
    assert!(Scenario::from_json_str("{ not json").is_err());
    let err = Scenario::preset("nope").unwrap_err().to_string();
    assert!(err.contains("unknown preset `nope`") && err.contains("reference"));
}

#[test]
fn ids_are_kebab_case_and_old_snake_case_ids_still_read() {
    let good = Scenario::preset("mr-filled-h2hinf")
        .unwrap()
        .to_json_string();
    assert!(good.contains("\"configuration\": \"mr-filled\""), "{good}");
    let old = good
        .replace("\"mr-filled\"", "\"mr_filled\"")
        .replace("\"calibrated\"", "\"table_5_2\"");
    let sc = Scenario::from_json_str(&old).unwrap();
    assert_eq!(sc.blade_config(), sim_core::blade::BladeConfig::MrFilled);
    assert_eq!(sc.blade.parameter_set, sim_core::blade::ParamSet::Table52);
    assert!(sc.to_json_string().contains("\"table-5-2\""));
    let vf = good.replace(
        "\"method\": \"mixed\"",
        "\"method\": \"velocity_feedback\", \"added_damping_ratio\": 0.1, \"filter_hz\": 30.0",
    );
    let sc = Scenario::from_json_str(&vf).unwrap();
    assert_eq!(
        sc.controller.method,
        sim_core::synthesis::DesignMethod::VelocityFeedback
    );
}

#[test]
fn moving_the_sensor_designs_for_the_new_position_and_refuses_a_place_off_the_blade() {
    let sc = Scenario::preset("mr-patch-h2hinf").unwrap();
    assert_eq!(sc.sensor.position_m, 0.7);
    // The same place (a slider's 0.70): the shipped design, made for 0.7 m, stays.
    let same = sc.with_sensor_position_m(0.7000000000000001).unwrap();
    assert_eq!(same.controller.shipped, sc.controller.shipped);
    assert!(same.controller.shipped.is_some());
    // Another place: the shipped design is dropped, the controller designed for it.
    let moved = sc.with_sensor_position_m(0.6).unwrap();
    assert_eq!(
        (moved.sensor.position_m, moved.controller.shipped.as_deref()),
        (0.6, None)
    );
    // Off the blade: an error naming the field and its range.
    let err = sc.with_sensor_position_m(0.95).unwrap_err().to_string();
    assert!(
        err.contains("sensor.position_m") && err.contains("0.95"),
        "{err}"
    );
}
