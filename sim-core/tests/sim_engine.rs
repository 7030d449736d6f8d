//! Engine tests against closed forms and conservation laws, determinism, robustness.
#![allow(clippy::unwrap_used)] // test helpers: a failed unwrap is a failed test

use sim_core::actuator::{PztPatch, SensorParams};
use sim_core::aero::Polar;
use sim_core::plant::{ActuatorModel, Geometry, ModalPoints, PlantModel};
use sim_core::scenario::{ActuatorSection, Scenario};
use sim_core::sim::{Recorder, RunTiming, Schedule, SimConfig, Simulation};
use sim_core::synthesis::{ControllerSpec, DesignMethod};

fn pzt_idle_config(omega: Vec<f64>, zeta: Vec<f64>) -> SimConfig {
    let n = omega.len();
    let ones: Vec<f64> = (0..n).map(|k| 1.0 + 0.1 * k as f64).collect();
    SimConfig {
        modes: ModalPoints {
            omega_rad_s: omega,
            zeta,
            phi_actuator: ones.clone(),
            phi_sensor: ones.clone(),
            phi_tip: ones.clone(),
            phi_load: ones.clone(),
            phi_gap: vec![0.0; n],
        },
        blade: None,
        geometry: Geometry {
            length_m: 0.8,
            actuator_span_m: (0.01, 0.06),
            sensor_position_m: 0.5,
        },
        actuator: ActuatorModel::Pzt(PztPatch::default()),
        sensor: SensorParams {
            noise_rms_m: 0.0,
            ..SensorParams::default()
        },
        load: sim_core::aero::AeroParams {
            air_speed_m_s: 0.0,
            ..Default::default()
        },
        polar: Polar::default_polar(),
        plant_rate_hz: 10_000.0,
        control_rate_hz: 2_000.0,
        schedule: Schedule::Off,
        settle_s: 0.0,
        seed: 0,
        bumpless: false,
    }
}

#[test]
fn undamped_unforced_energy_is_conserved_over_a_million_steps() {
    // Frequencies of the filled blade's modes below 1 kHz, rad/s.
    let omega = vec![44.0, 276.0, 773.0, 1515.0, 2505.0, 3741.0, 5226.0];
    let n = omega.len();
    let sim = Simulation::new(pzt_idle_config(omega, vec![0.0; n])).unwrap();
    let mut state = sim.initial_state(None);
    let q0: Vec<f64> = (0..n).map(|k| 1e-3 / (k + 1) as f64).collect();
    let v0: Vec<f64> = (0..n).map(|k| 0.05 * (k as f64 - 2.0)).collect();
    state.set_modal_state(&q0, &v0);
    let e0 = sim.modal_energy_j(&state);
    let mut worst: f64 = 0.0;
    for k in 0..1_000_000u32 {
        sim.step(&mut state);
        if k % 1000 == 0 {
            worst = worst.max((sim.modal_energy_j(&state) - e0).abs() / e0);
        }
    }
    worst = worst.max((sim.modal_energy_j(&state) - e0).abs() / e0);
    assert!(state.stable());
    assert_eq!(state.steps(), 1_000_000);
    assert!(worst < 1e-9, "relative energy drift {worst:e}");
}

#[test]
fn free_decay_matches_the_analytic_damped_response() {
    let w: f64 = std::f64::consts::TAU * 9.5;
    let z: f64 = 0.02;
    let sim = Simulation::new(pzt_idle_config(vec![w], vec![z])).unwrap();
    let mut state = sim.initial_state(None);
    let q0 = 2e-3;
    state.set_modal_state(&[q0], &[0.0]);
    let sigma = z * w;
    let wd = w * (1.0 - z * z).sqrt();
    let dt = sim.plant_dt_s();
    let mut worst: f64 = 0.0;
    for k in 1..=20_000 {
        let out = sim.step(&mut state);
        let t = k as f64 * dt;
        let exact = q0 * (-sigma * t).exp() * ((wd * t).cos() + sigma / wd * (wd * t).sin());
        // phi_tip = 1 for the single mode
        worst = worst.max((out.tip_m - exact).abs());
        assert!((out.t_s - t).abs() < 1e-12);
    }
    assert!(worst < 1e-12, "max error {worst:e} m (amplitude {q0} m)");
}

fn run(sc: &Scenario, seconds: f64) -> (Vec<f64>, sim_core::sim::Metrics) {
    let (sim, mut state) = sc.build().unwrap();
    let n = (seconds / sim.plant_dt_s()) as u64;
    let mut rec = Recorder::new(sim.plant_dt_s(), 10_000.0, n as usize + 1);
    sim.run_steps(&mut state, n, &mut rec);
    let tips = rec.samples().map(|o| o.tip_m).collect();
    (tips, rec.metrics())
}

#[test]
fn same_seed_is_bit_identical_and_another_seed_differs() {
    let sc = Scenario::preset("reference").unwrap();
    let (a, ma) = run(&sc, 1.5);
    let (b, mb) = run(&sc, 1.5);
    assert_eq!(a.len(), b.len());
    assert!(a.iter().zip(&b).all(|(x, y)| x.to_bits() == y.to_bits()));
    assert_eq!(ma, mb);
    let mut other = sc.clone();
    other.seed = sc.seed + 1;
    let (c, _) = run(&other, 1.5);
    let differing = a.iter().zip(&c).filter(|(x, y)| x != y).count();
    assert!(
        differing > a.len() / 2,
        "only {differing} of {} samples differ",
        a.len()
    );
}

#[test]
fn extreme_inputs_never_panic_or_show_nan() {
    let base = Scenario::preset("mr-filled-h2hinf").unwrap();
    for &v in &[0.0, 30.0] {
        for &aoa in &[0.0, 30.0] {
            for &mass in &[0.0, 0.5] {
                for &(bias, gap) in &[(0.0, 1e-3), (17.0, 1e-3), (17.0, 1e-4), (5.0, 1e-4)] {
                    let mut sc = base.clone();
                    sc.load.air_speed_m_s = v;
                    sc.load.aoa_deg = aoa;
                    sc.blade.added_mass_fraction = mass;
                    sc.schedule = Schedule::Continuous { start_s: 0.1 };
                    sc.actuator = ActuatorSection::Electromagnet {
                        position_m: 0.2,
                        gap_m: gap,
                        bias_current_a: bias,
                    };
                    let built = sc.build();
                    let Ok((sim, mut state)) = built else {
                        // zero bias: no authority for the velocity feedback; above the
                        // critical current: the open loop is unstable. Both refused cleanly.
                        let err = built.err().map(|e| e.to_string()).unwrap_or_default();
                        assert!(
                            bias == 0.0 || err.contains("above the critical bias current"),
                            "{err}"
                        );
                        continue;
                    };
                    let mut rec = Recorder::new(sim.plant_dt_s(), 1000.0, 1000);
                    sim.run_steps(&mut state, 5000, &mut rec);
                    let m = rec.metrics();
                    for o in rec.samples() {
                        for x in [o.tip_m, o.sensor_m, o.coil_current_a, o.gap_m, o.power_w] {
                            assert!(x.is_finite(), "v {v} aoa {aoa} mass {mass} bias {bias}");
                        }
                        assert!(o.coil_current_a >= 0.0 && o.coil_current_a <= 17.0 + 1e-9);
                        // the blade never goes far through the magnet face (penalty contact)
                        assert!(o.gap_m > -2e-4, "gap {} m", o.gap_m);
                    }
                    let out = state.last_output();
                    assert!(out.tip_m.is_finite() && m.rms_controlled_m.is_finite());
                }
            }
        }
    }
}

#[test]
fn magnet_touching_the_blade_is_held_in_contact() {
    // Bias well above the critical current (but below the iron's saturation, where the pull
    // no longer grows as the gap closes): the equilibrium is unstable and the blade snaps to
    // the magnet; the penalty contact must hold it there without NaN.
    let mut sc = Scenario::preset("mr-filled-h2hinf").unwrap();
    sc.schedule = Schedule::Off;
    // no controller: the preset's mixed design cannot be made for this unstable plant
    sc.controller = ControllerSpec::new(DesignMethod::Off);
    let at = |bias_current_a: f64| ActuatorSection::Electromagnet {
        position_m: 0.4,
        gap_m: 1e-3,
        bias_current_a,
    };
    sc.actuator = at(0.0);
    let i_crit = sc.build().unwrap().0.critical_bias_current_a().unwrap();
    // A scenario refuses this bias (issue 17); the engine itself simulates it physically.
    sc.actuator = at(1.5 * i_crit);
    assert!(sc.build().is_err());
    let mut spec = sc.plant_spec();
    spec.bias_current_a = 1.5 * i_crit;
    let model = PlantModel::new(&spec).unwrap();
    let timing = RunTiming {
        plant_rate_hz: sc.rates.plant_hz,
        control_rate_hz: sc.rates.control_hz,
        schedule: sc.schedule,
        settle_s: sc.settle_s,
        seed: sc.seed,
        bumpless: sc.bumpless_switch,
    };
    let config = SimConfig::new(&model, sc.load_params(), Polar::default_polar(), timing);
    let sim = Simulation::new(config).unwrap();
    let mut state = sim.initial_state(None);
    let mut rec = Recorder::new(sim.plant_dt_s(), 10_000.0, 20_000);
    sim.run_steps(&mut state, 10_000, &mut rec);
    let contact = rec.samples().filter(|o| o.in_contact).count();
    assert!(contact > 100, "expected contact, got {contact} samples");
    assert!(
        rec.samples()
            .all(|o| o.tip_m.is_finite() && o.gap_m > -2e-4)
    );
}

#[test]
fn switching_the_controller_at_run_time_keeps_the_current_continuous() {
    let sc = Scenario::preset("reference").unwrap();
    let (sim, mut state) = sc.build().unwrap();
    let mut rec = Recorder::new(sim.plant_dt_s(), 10_000.0, 40_000);
    sim.run_steps(&mut state, 15_000, &mut rec);
    let new = sc.controller().unwrap();
    state.set_controller(new);
    sim.run_steps(&mut state, 5_000, &mut rec);
    state.set_override(Some(false));
    sim.run_steps(&mut state, 5_000, &mut rec);
    let v: Vec<_> = rec.samples().copied().collect();
    let max_jump = v
        .windows(2)
        .map(|w| (w[1].coil_current_a - w[0].coil_current_a).abs())
        .fold(0.0, f64::max);
    // The coil lag (tau = 1.6 ms) limits a step of at most ~17 A to 17 * (1 - e^{-0.1/1.6}).
    assert!(max_jump < 1.1, "current jumped by {max_jump} A in one step");
    assert!(v[14_000].control_on && !v[24_000].control_on);
    assert!(state.stable());
}

#[test]
fn multirate_controller_holds_its_command_between_samples() {
    let sc = Scenario::preset("pzt-patch-h2hinf").unwrap();
    let (sim, mut state) = sc.build().unwrap();
    let ratio = (sim.control_dt_s() / sim.plant_dt_s()).round() as usize;
    assert_eq!(ratio, 5);
    let mut rec = Recorder::new(sim.plant_dt_s(), 10_000.0, 30_000);
    sim.run_steps(&mut state, 20_000, &mut rec);
    let v: Vec<_> = rec.samples().copied().collect();
    let start = 10_000; // step index on the controller grid, control on since 1 s
    for k in (start..start + 500).step_by(ratio) {
        for j in 1..ratio {
            assert_eq!(v[k].command.to_bits(), v[k + j].command.to_bits());
        }
    }
    assert!(v[start..start + 500].iter().any(|o| o.command != 0.0));
}

#[test]
fn repeated_schedule_switches_control_on_and_off() {
    let mut sc = Scenario::preset("mr-patch-h2hinf").unwrap();
    sc.schedule = Schedule::Repeated {
        start_s: 0.5,
        on_s: 0.5,
        off_s: 0.5,
    };
    let (sim, mut state) = sc.build().unwrap();
    let mut rec = Recorder::new(sim.plant_dt_s(), 1000.0, 10_000);
    sim.run_steps(&mut state, 25_000, &mut rec);
    let v: Vec<_> = rec.samples().copied().collect();
    let on = |t: f64| v[(t * 1000.0) as usize].control_on;
    assert!(!on(0.25) && on(0.75) && !on(1.25) && on(1.75) && !on(2.25));
}

#[test]
fn deflection_along_the_blade_agrees_with_the_recorded_points() {
    let sc = Scenario::preset("mr-filled-h2hinf").unwrap();
    let (sim, mut state) = sc.build().unwrap();
    let mut last = *state.last_output();
    for _ in 0..3000 {
        last = sim.step(&mut state);
    }
    let tip = sim.deflection_m(&state, sim.length_m()).unwrap();
    let sensor = sim.deflection_m(&state, sc.sensor.position_m).unwrap();
    let twin = sim
        .deflection_uncontrolled_m(&state, sim.length_m())
        .unwrap();
    assert!(tip != 0.0);
    assert!((tip - last.tip_m).abs() <= 1e-12 * tip.abs().max(1e-9));
    assert!((sensor - last.sensor_m).abs() <= 1e-12 * sensor.abs().max(1e-9));
    assert!((twin - last.tip_uncontrolled_m).abs() <= 1e-12 * twin.abs().max(1e-9));
    assert!(sim.deflection_m(&state, 0.0).unwrap().abs() < 1e-15); // clamped
    assert!((sim.actuator_position_m() - 0.2286).abs() < 1e-12);
    assert_eq!(sim.nominal_gap_m(), Some(1e-3));
}

#[test]
fn pzt_extremes_stay_finite_and_within_the_driver_limits() {
    let base = Scenario::preset("pzt-patch-h2hinf").unwrap();
    for &(v, aoa, mass) in &[
        (0.0, 0.0, 0.0),
        (30.0, 30.0, 0.5),
        (30.0, 14.0, 0.0),
        (15.0, 30.0, 0.5),
    ] {
        let mut sc = base.clone();
        sc.load.air_speed_m_s = v;
        sc.load.aoa_deg = aoa;
        sc.blade.added_mass_fraction = mass;
        sc.schedule = Schedule::Continuous { start_s: 0.05 };
        let (sim, mut state) = sc.build().unwrap();
        let mut rec = Recorder::new(sim.plant_dt_s(), 2000.0, 2000);
        sim.run_steps(&mut state, 5000, &mut rec);
        for o in rec.samples() {
            assert!(o.tip_m.is_finite() && o.power_w.is_finite() && o.voltage_v.is_finite());
            assert!((-100.0..=400.0).contains(&o.voltage_v), "{}", o.voltage_v);
        }
        assert!(rec.metrics().stable, "v {v} aoa {aoa} mass {mass}");
    }
}

#[test]
fn the_engine_load_is_aero_load_with_the_scenario_seed() {
    // One physics copy: the engine's load sequence is `aero::AeroLoad` stepped alone with the
    // scenario's parameters and seed, bit for bit.
    let sc = Scenario::preset("reference").unwrap();
    let (sim, mut state) = sc.build().unwrap();
    let polar = Polar::default_polar();
    let mut alone = sim_core::aero::AeroLoad::new(sc.load_params(), &polar).unwrap();
    assert_eq!(sc.load_params().seed, sc.seed);
    for _ in 0..5000 {
        let out = sim.step(&mut state);
        assert_eq!(out.load_force_n, alone.next_force_n(sim.plant_dt_s()));
    }
    assert_eq!(
        state.load_forces().bending_n,
        sim.steady_reference_force_n()
    );
}

#[test]
fn set_load_changes_the_load_while_running_and_stays_deterministic() {
    let sc = Scenario::preset("mr-filled-h2hinf").unwrap();
    let load_rms = |to_15: bool| {
        let (sim, mut state) = sc.build().unwrap();
        let mut before = Vec::new();
        let mut after = Vec::new();
        let mut tips = Vec::new();
        for k in 0..40_000 {
            if k == 20_000 && to_15 {
                sim.set_load(&mut state, 15.0, 19.0).unwrap();
            }
            let o = sim.step(&mut state);
            assert!(o.tip_m.is_finite() && o.tip_uncontrolled_m.is_finite());
            tips.push(o.tip_m);
            let f = o.load_force_n - state.load_forces().bending_n;
            if k < 20_000 { &mut before } else { &mut after }.push(f);
        }
        let rms = |x: &[f64]| (x.iter().map(|v| v * v).sum::<f64>() / x.len() as f64).sqrt();
        (rms(&before), rms(&after), tips)
    };
    let (b0, a0, tips0) = load_rms(false);
    let (b1, a1, tips1) = load_rms(true);
    assert_eq!(b0, b1, "identical before the change");
    assert!(
        (a0 / b0 - 1.0).abs() < 0.3,
        "unchanged load stays: {b0} {a0}"
    );
    // 15 m/s at 19 deg: fluctuation coefficient 0.15 * 5 vs 0.15 * 3.2 and 2.25 x the
    // dynamic pressure: about 3.5 x the RMS.
    assert!(a1 / a0 > 2.5, "{a0} -> {a1}");
    // Deterministic: the same change at the same step gives the same bits.
    let (_, _, tips1b) = load_rms(true);
    assert_eq!(tips1, tips1b);
    assert_ne!(tips0, tips1);
}

#[test]
fn set_load_rejects_out_of_range_values_and_sweeps_without_nan() {
    let sc = Scenario::preset("mr-patch-h2hinf").unwrap();
    let (sim, mut state) = sc.build().unwrap();
    let e = sim
        .set_load(&mut state, 31.0, 17.2)
        .unwrap_err()
        .to_string();
    assert!(e.contains("load.air_speed_m_s = 31"), "{e}");
    let e = sim
        .set_load(&mut state, 10.0, -1.0)
        .unwrap_err()
        .to_string();
    assert!(e.contains("load.aoa_deg = -1"), "{e}");
    assert_eq!(state.load_params().air_speed_m_s, 10.0);
    for v in [0.0, 5.0, 10.0, 20.0, 30.0] {
        for a in [0.0, 10.0, 14.0, 17.2, 25.0, 30.0] {
            sim.set_load(&mut state, v, a).unwrap();
            for _ in 0..500 {
                let o = sim.step(&mut state);
                for x in [o.tip_m, o.load_force_n, o.power_w, o.gap_m] {
                    assert!(x.is_finite(), "v {v} aoa {a}");
                }
            }
        }
    }
}

#[test]
fn a_subnormal_angle_of_attack_runs_every_step() {
    // issue 17: aoa 1e-320 deg gave an infinite shedding frequency, a NaN load and 0 steps
    for aoa in [1e-320, 1e-300, 0.0] {
        let mut sc = Scenario::preset("reference").unwrap();
        sc.load.aoa_deg = aoa;
        let (sim, mut state) = sc.build().unwrap();
        let mut rec = Recorder::new(sim.plant_dt_s(), 1000.0, 1000);
        sim.run_steps(&mut state, 2000, &mut rec);
        let m = rec.metrics();
        assert_eq!(m.steps, 2000, "aoa {aoa}");
        assert!(
            !m.diverged && m.rms_uncontrolled_m.is_finite(),
            "aoa {aoa}: {m:?}"
        );
    }
}

#[test]
fn a_bias_above_the_critical_current_is_refused_naming_it() {
    // issue 17: 17 A (critical about 4 A) ran and left the tip 65 mm from rest, no contact.
    // The refusal names the critical current of that configuration, the plant model's.
    for preset in ["mr-filled-h2hinf", "mr-patch-h2hinf"] {
        let base = Scenario::preset(preset).unwrap();
        let critical = base
            .plant_model()
            .unwrap()
            .critical_bias_current_a()
            .unwrap();
        assert!((3.0..5.0).contains(&critical), "{preset}: {critical}");
        for bias in [critical + 0.01, 17.0] {
            let mut sc = base.clone();
            if let ActuatorSection::Electromagnet { bias_current_a, .. } = &mut sc.actuator {
                *bias_current_a = bias;
            }
            let err = sc.build().err().map(|e| e.to_string()).unwrap_or_default();
            assert!(
                err.contains("above the critical bias current")
                    && err.contains(&format!("{critical:.3} A")),
                "{preset} {bias}: {err}"
            );
        }
        // just below the critical current: the scenario builds
        let mut sc = base.clone();
        if let ActuatorSection::Electromagnet { bias_current_a, .. } = &mut sc.actuator {
            *bias_current_a = critical - 0.05;
        }
        assert!(sc.sim_config().is_ok(), "{preset}");
    }
}
