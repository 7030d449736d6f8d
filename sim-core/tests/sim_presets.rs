//! Every shipped preset: builds, stays stable, and its controller reduces the vibration.
#![allow(clippy::unwrap_used)] // test helpers: a failed unwrap is a failed test

use sim_core::lti::eigenvalues;
use sim_core::scenario::design::design_plant;
use sim_core::scenario::seeds::{consecutive_seeds, run_seeds};
use sim_core::scenario::{Recording, Scenario};
use sim_core::sim::{Metrics, Schedule};

fn metrics(name: &str) -> Metrics {
    let sc = Scenario::preset(name).unwrap();
    sc.run(Recording::MetricsOnly).unwrap().recorder.metrics()
}

#[test]
fn continuous_presets_measure_after_three_open_loop_mode_1_time_constants() {
    // docs/model.md §7: the metrics window opens once the uncontrolled blade's mode 1 (the
    // slowest, about 1 % damping) has had three time constants 1 / (zeta w) to settle, and the
    // presets run 60 s.
    for name in Scenario::preset_names() {
        let sc = Scenario::preset(name).unwrap();
        assert!(sc.duration_s >= 60.0, "{name}: {} s", sc.duration_s);
        let Schedule::Continuous { start_s } = sc.schedule else {
            continue;
        };
        let plant = design_plant(&sc).unwrap();
        // mode 1: the complex pole pair of lowest frequency (the coil's real pole excluded)
        let tau_s = eigenvalues(&plant.full.a)
            .unwrap()
            .into_iter()
            .filter(|l| l.im > 1.0)
            .min_by(|a, b| a.norm().total_cmp(&b.norm()))
            .map(|l| -1.0 / l.re)
            .unwrap();
        assert!(
            tau_s > 1.0 && tau_s < 3.0,
            "{name}: mode-1 time constant {tau_s} s"
        );
        assert!(
            start_s + sc.settle_s >= 3.0 * tau_s,
            "{name}: window from {} s, 3 tau = {} s",
            start_s + sc.settle_s,
            3.0 * tau_s
        );
    }
}

#[test]
fn repeated_presets_switch_the_control_on_and_off() {
    // 2 s on, 2 s off from 8 s (assumed): off, the coil sits at its bias (no control command).
    for name in [
        "mr-patch-h2hinf-repeated",
        "mr-filled-switching-lqg-repeated",
    ] {
        let mut sc = Scenario::preset(name).unwrap();
        sc.duration_s = 20.0;
        let run = sc.run(Recording::Full).unwrap();
        let bias_a = match sc.actuator {
            sim_core::scenario::ActuatorSection::Electromagnet { bias_current_a, .. } => {
                bias_current_a
            }
            _ => unreachable!("{name} has a magnet"),
        };
        let (mut on, mut off) = (0, 0);
        for o in run.recorder.samples() {
            let phase = (o.t_s - 8.0).rem_euclid(4.0);
            if o.t_s < 8.0 || (phase > 2.01 && phase < 3.99) {
                assert!(!o.control_on, "{name}: on at {} s", o.t_s);
                // the coil's lag has decayed 10 ms after a switch-off
                if o.t_s < 8.0 || phase > 2.02 {
                    assert!(
                        (o.coil_current_a - bias_a).abs() < 1e-6,
                        "{name}: {} A at {} s",
                        o.coil_current_a,
                        o.t_s
                    );
                }
                off += 1;
            } else if phase > 0.01 && phase < 1.99 {
                assert!(o.control_on, "{name}: off at {} s", o.t_s);
                on += 1;
            }
        }
        assert!(on > 5000 && off > 10_000, "{name}: {on} on, {off} off");
        assert!(run.recorder.metrics().reduction_db > 3.0, "{name}");
    }
}

#[test]
fn seed_statistics_are_the_runs_of_each_seed() {
    let mut sc = Scenario::preset("mr-patch-h2hinf").unwrap();
    sc.duration_s = 20.0;
    let r = run_seeds(&sc, &consecutive_seeds(3, 4)).unwrap();
    assert_eq!(r.seeds, vec![3, 4, 5, 6]);
    for (seed, m) in r.seeds.iter().zip(&r.runs) {
        let one = Scenario {
            seed: *seed,
            ..sc.clone()
        };
        assert_eq!(
            one.run(Recording::MetricsOnly).unwrap().recorder.metrics(),
            *m
        );
    }
    let mean = r.runs.iter().map(|m| m.reduction_db).sum::<f64>() / 4.0;
    assert!((r.reduction_db.mean - mean).abs() < 1e-12);
    let [lo, hi] = r.reduction_db.ci95.unwrap();
    assert!(lo < mean && mean < hi && hi - lo > 0.01, "{lo} {hi}");
    // the seeds differ: a random load
    assert!(r.reduction_db.max - r.reduction_db.min > 0.01);
    assert!(r.all_stable);
}

#[test]
fn the_smallest_gap_is_the_closest_approach_to_the_magnet() {
    let mut sc = Scenario::preset("mr-patch-h2hinf").unwrap();
    sc.duration_s = 10.0;
    sc.load.aoa_deg = 19.0;
    sc.schedule = Schedule::Off;
    let run = sc.run(Recording::Full).unwrap();
    let m = run.recorder.metrics();
    let sampled = run
        .recorder
        .samples()
        .map(|o| o.gap_m)
        .fold(f64::INFINITY, f64::min);
    let w0 = run.sim.nominal_gap_m().unwrap();
    // every plant step counts, the samples are a tenth of them
    assert!(
        m.min_gap_m <= sampled && m.min_gap_m > sampled - 2e-6,
        "{} vs {sampled}",
        m.min_gap_m
    );
    assert!(
        m.min_gap_m < w0 - 1e-5 && m.min_gap_m > 0.5 * w0,
        "{} of {w0}",
        m.min_gap_m
    );
}

#[test]
fn a_run_without_a_metrics_window_says_why() {
    let mut sc = Scenario::preset("mr-patch-h2hinf").unwrap();
    assert_eq!(sc.metrics_window_warning(), None);
    sc.duration_s = 6.0;
    let w = sc.metrics_window_warning().unwrap();
    assert!(
        w.contains("duration_s = 6 s") && w.contains("settle_s = 8 s"),
        "{w}"
    );
    assert_eq!(
        sc.run(Recording::MetricsOnly)
            .unwrap()
            .recorder
            .metrics()
            .window_steps,
        0
    );
    let rep = Scenario::preset("mr-patch-h2hinf-repeated").unwrap();
    assert_eq!(rep.metrics_window_warning(), None);
    let rep = Scenario {
        settle_s: 2.0,
        ..rep
    };
    let w = rep.metrics_window_warning().unwrap();
    assert!(
        w.contains("settle_s = 2 s") && w.contains("schedule.on_s = 2 s"),
        "{w}"
    );
    // the shared repeated schedule keeps a window whatever the preset's settle time
    let r = Scenario::preset("mr-patch-h2hinf")
        .unwrap()
        .with_repeated_control(1.0, 1.0);
    assert!(r.metrics_window_warning().is_none() && r.settle_s <= 0.25);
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
    // The same place (a slider's 0.70): the shipped design, made for 0.7 m, runs.
    let same = sc.with_sensor_position_m(0.7000000000000001).unwrap();
    assert_eq!(same, sc);
    let fast = |s: &Scenario| sim_core::scenario::design::design_if_fast(s, false).unwrap();
    assert!(matches!(
        fast(&same),
        Some(Some(d)) if matches!(d.source, sim_core::scenario::design::DesignSource::Shipped(_))
    ));
    // Another place: the design service designs for it (an LMI), whatever the scenario's
    // `shipped` names.
    let moved = sc.with_sensor_position_m(0.6).unwrap();
    assert_eq!(moved.sensor.position_m, 0.6);
    assert!(
        fast(&moved).is_none(),
        "the shipped design is not made for 0.6 m"
    );
    // Off the blade: an error naming the field and its range.
    let err = sc.with_sensor_position_m(0.95).unwrap_err().to_string();
    assert!(
        err.contains("sensor.position_m") && err.contains("0.95"),
        "{err}"
    );
}

#[test]
fn the_lumped_model_is_a_scenario_choice_with_clear_limits() {
    // "model": "lumped" with "elements": N runs through the same modal interface (N modes
    // below 1 kHz at most); the PZT patch needs a node under it; N is range-checked.
    let text = Scenario::preset("mr-patch-h2hinf")
        .unwrap()
        .to_json_string();
    assert!(text.contains("\"model\": \"beam\"") && text.contains("\"elements\": 7"));
    let lumped = text.replace("\"model\": \"beam\"", "\"model\": \"lumped\"");
    assert_ne!(lumped, text);
    let sc = Scenario::from_json_str(&lumped).unwrap();
    assert_eq!(sc.blade.model, sim_core::scenario::StructuralModel::Lumped);
    let m = sc.run(Recording::MetricsOnly).unwrap().recorder.metrics();
    assert!(m.stable && m.reduction_db > 3.0, "{m:?}");
    let bad = lumped.replace("\"elements\": 7", "\"elements\": 1");
    let err = Scenario::from_json_str(&bad).unwrap_err().to_string();
    assert_eq!(err, "blade.elements = 1 is out of range: allowed 2 to 1000");
    let mut pzt = Scenario::preset("pzt-patch-h2hinf").unwrap();
    pzt.blade.model = sim_core::scenario::StructuralModel::Lumped;
    pzt.blade.elements = 7;
    let err = pzt.plant_model().unwrap_err().to_string();
    assert!(
        err.contains("lies within one element") && err.contains("at least 14 elements"),
        "{err}"
    );
    pzt.blade.elements = 14;
    assert!(pzt.plant_model().is_ok());
}
