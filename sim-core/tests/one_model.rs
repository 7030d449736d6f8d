//! One physical model: the design plant is the linearisation of exactly what the engine steps.
//! The engine's actuator law is differentiated numerically about the operating point and
//! compared with the design plant (input gain, negative stiffness, modal frequencies); the
//! uncontrolled twin's first resonance in a long run (H1 estimate of tip over load) is the
//! design plant's first mode.

#![allow(clippy::unwrap_used)] // test helpers

use nalgebra::DMatrix;
use sim_core::lti::natural_frequencies_rad_s;
use sim_core::plant::ActuatorModel;
use sim_core::scenario::Scenario;
use sim_core::scenario::design::design_plant;
use sim_core::sim::spectrum::transfer_h1;
use sim_core::sim::{Recorder, Schedule, Simulation};
use sim_core::synthesis::{ControllerSpec, DesignMethod};

/// The actuated blades' nominal presets.
const PRESETS: [&str; 3] = ["mr-patch-h2hinf", "pzt-patch-h2hinf", "mr-filled-h2hinf"];

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs().max(f64::MIN_POSITIVE)
}

/// The engine's actuator law differentiated by central differences about the operating point:
/// (negative stiffness dF/dw at the pole, N/m; input gain dF/du, N per A or N m per V).
fn engine_derivatives(sim: &Simulation) -> (f64, f64) {
    let (u0, hu) = match &sim.config().actuator {
        ActuatorModel::Magnet(d) => (d.bias_current_a, 1e-6),
        ActuatorModel::Pzt(_) => (0.0, 1e-3),
        ActuatorModel::None => panic!("no actuator"),
    };
    let hw = 1e-9;
    let f = |u: f64, w: f64| sim.actuator_input(u, w, 0.0);
    let k_w = (f(u0, hw) - f(u0, -hw)) / (2.0 * hw);
    let k_u = (f(u0 + hu, 0.0) - f(u0 - hu, 0.0)) / (2.0 * hu);
    (k_w, k_u)
}

/// The nominal presets on the beam, and each on the lumped model (docs/model.md §1: the same
/// modal interface; 14 elements carry the 50 mm PZT patch, 7 the magnets).
fn scenarios() -> Vec<Scenario> {
    let mut v = Vec::new();
    for name in PRESETS {
        let sc = Scenario::preset(name).unwrap();
        let mut lumped = sc.clone();
        lumped.blade.model = sim_core::scenario::StructuralModel::Lumped;
        lumped.blade.elements = if name.starts_with("pzt") { 14 } else { 7 };
        v.push(sc);
        v.push(lumped);
    }
    v
}

#[test]
fn the_design_plant_is_the_linearisation_of_the_engine() {
    for sc in scenarios() {
        let name = format!("{} ({:?})", sc.name, sc.blade.model);
        let sim = Simulation::new(sc.sim_config().unwrap()).unwrap();
        let lumped = sc.blade.model == sim_core::scenario::StructuralModel::Lumped;
        assert_eq!(
            matches!(
                sim.blade_model().unwrap().kind,
                sim_core::blade::ModelKind::Lumped { .. }
            ),
            lumped,
            "{name}"
        );
        let plant = design_plant(&sc).unwrap();
        let (k_w, k_u) = engine_derivatives(&sim);
        let m = &sim.config().modes;
        let full = &plant.full;
        let n = m.n_modes();
        let coil = full.nstates() == 2 * n + 1;
        // The design plant's modal coupling a[2i+1][2j] = K_w phi_i phi_j / omega_j and input
        // column (the coil state's column, or B) b_i = K_u phi_i.
        for i in 0..n {
            let input = if coil {
                full.a[(2 * i + 1, 2 * n)]
            } else {
                full.b[(2 * i + 1, 0)]
            };
            let phi_u = match &sim.config().actuator {
                ActuatorModel::Pzt(_) => m.phi_actuator[i],
                _ => m.phi_gap[i],
            };
            assert!(
                rel(input, k_u * phi_u) < 1e-6,
                "{name} mode {i}: input {input} vs engine {}",
                k_u * phi_u
            );
            for j in 0..n {
                let coupling = full.a[(2 * i + 1, 2 * j)];
                let engine = k_w * m.phi_gap[i] * m.phi_gap[j] / m.omega_rad_s[j]
                    - if i == j { m.omega_rad_s[i] } else { 0.0 };
                let scale = m.omega_rad_s[i].max(1.0);
                assert!(
                    (coupling - engine).abs() < 1e-6 * scale,
                    "{name} ({i}, {j}): plant {coupling} vs engine {engine}"
                );
            }
        }
        // Modal frequencies: the engine's linearised stiffness Omega^2 - K_w phi phi^T against
        // the design plant's, K_ij = -omega_j a[2i+1][2j] (undamped), and the plant's damped
        // resonances |lambda|, which modal damping of 1 % moves by O(zeta^2).
        let sorted_sqrt = |k: DMatrix<f64>| {
            let mut w: Vec<f64> = k
                .symmetric_eigen()
                .eigenvalues
                .iter()
                .map(|l| l.sqrt())
                .collect();
            w.sort_by(f64::total_cmp);
            w
        };
        let engine_w = sorted_sqrt(DMatrix::from_fn(n, n, |i, j| {
            let d = if i == j {
                m.omega_rad_s[i].powi(2)
            } else {
                0.0
            };
            d - k_w * m.phi_gap[i] * m.phi_gap[j]
        }));
        let plant_k = DMatrix::from_fn(n, n, |i, j| -m.omega_rad_s[j] * full.a[(2 * i + 1, 2 * j)]);
        let plant_w = sorted_sqrt(0.5 * (&plant_k + plant_k.transpose()));
        let damped = natural_frequencies_rad_s(&full.a).unwrap();
        for ((e, p), d) in engine_w.iter().zip(&plant_w).zip(&damped) {
            assert!(
                rel(*p, *e) < 1e-6,
                "{name}: plant mode {p} rad/s vs engine {e} rad/s"
            );
            assert!(
                rel(*d, *e) < 1e-3,
                "{name}: damped {d} rad/s vs engine {e} rad/s"
            );
        }
        eprintln!(
            "{name}: engine K_w {k_w:.3} N/m, K_u {k_u:.6}, first mode {:.4} Hz",
            engine_w[0] / std::f64::consts::TAU
        );
    }
}

#[test]
fn the_twin_resonates_at_the_design_plants_first_mode() {
    for name in PRESETS {
        let mut sc = Scenario::preset(name).unwrap();
        sc.controller = ControllerSpec::new(DesignMethod::Off);
        sc.schedule = Schedule::Off;
        // 300 s: the H1 estimate's scatter over seeds is about 0.1 % (0.3 % at 120 s).
        let seconds = 300.0;
        let (sim, mut state) = sc.build().unwrap();
        let steps = (seconds / sim.plant_dt_s()).round() as u64;
        let rate = sc.rates.record_hz;
        let mut rec = Recorder::new(sim.plant_dt_s(), rate, (seconds * rate) as usize + 2);
        sim.run_steps(&mut state, steps, &mut rec);
        assert!(rec.metrics().stable, "{name}");
        // H1 estimate of tip over load: the resonance without the load spectrum's shape.
        let twin: Vec<f64> = rec.samples().map(|o| o.tip_uncontrolled_m).collect();
        let load: Vec<f64> = rec.samples().map(|o| o.load_force_n).collect();
        let psd = transfer_h1(&load, &twin, rate, 16_384);
        let plant = design_plant(&sc).unwrap();
        let f1 = natural_frequencies_rad_s(&plant.full.a).unwrap()[0] / std::f64::consts::TAU;
        let peak = psd.peak_hz(0.7 * f1, 1.3 * f1).unwrap();
        eprintln!(
            "{name}: twin resonance {peak:.4} Hz, design plant mode 1 {f1:.4} Hz ({:+.3} %)",
            100.0 * (peak / f1 - 1.0)
        );
        assert!(
            rel(peak, f1) < 0.005,
            "{name}: twin {peak} Hz vs design plant {f1} Hz"
        );
    }
}

#[test]
fn the_reduced_model_keeps_the_full_models_first_resonances() {
    // With a bias the magnet's negative stiffness couples the blade modes; the reduced model is
    // the first modes of the full linearisation, so its resonances are the full model's (the
    // retained blade modes coupled among themselves were 0.1 to 0.3 % off, which made
    // |Delta_m| about 0.3 at mode 1).
    for name in PRESETS {
        let sc = Scenario::preset(name).unwrap();
        let plant = design_plant(&sc).unwrap();
        let wr = natural_frequencies_rad_s(&plant.reduced.a).unwrap();
        let wf = natural_frequencies_rad_s(&plant.full.a).unwrap();
        assert_eq!(wr.len(), 2, "{name}");
        for k in 0..2 {
            assert!(
                rel(wr[k], wf[k]) < 1e-4,
                "{name} mode {}: reduced {} vs full {} rad/s",
                k + 1,
                wr[k],
                wf[k]
            );
        }
    }
}

#[test]
fn linear_modes_are_the_linear_plants_resonances_with_and_without_the_magnet() {
    let model = Scenario::preset("mr-filled-h2hinf")
        .and_then(|s| s.plant_model())
        .expect("MR-filled plant");
    let bare = model.linear_modes(false, 41).expect("modes without magnet");
    let blade_hz = model.modes.freq_hz();
    for (a, b) in bare.freq_hz.iter().zip(&blade_hz) {
        assert!(
            (a - b).abs() < 1e-9 * b,
            "without the magnet {a} vs the blade's {b}"
        );
    }
    let with = model.linear_modes(true, 41).expect("modes with magnet");
    assert!(
        with.freq_hz[0] < 0.95 * bare.freq_hz[0],
        "{} vs {}",
        with.freq_hz[0],
        bare.freq_hz[0]
    );
    let plant = sim_core::plant::DesignPlant::of_model(&model).expect("design plant");
    let (freqs, _) =
        sim_core::synthesis::gain_reduction(&plant.full, &sim_core::lti::StateSpace::gain(0.0))
            .expect("open-loop resonances");
    let resonance = freqs[0];
    assert!(
        (with.freq_hz[0] - resonance).abs() < 0.01 * resonance,
        "{} vs the plant's {resonance}",
        with.freq_hz[0]
    );
    for s in with.shapes.iter().chain(&bare.shapes) {
        assert_eq!(s.len(), 41);
        assert!(
            s[0].abs() < 1e-9 && (s[40] - 1.0).abs() < 1e-12,
            "clamped, tip 1"
        );
    }
}
