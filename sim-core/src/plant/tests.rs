use super::*;
use crate::blade::BladeConfig;
use crate::blade::beam_model;
use nalgebra::DMatrix;

fn dc_gain(ss: &StateSpace, input: usize) -> f64 {
    // y = -C A^-1 B u at s = 0.
    let inv = ss.a.clone().try_inverse().expect("A invertible");
    -(&ss.c * inv * ss.b.column(input))[(0, 0)]
}

fn hollow(actuator: ActuatorKind) -> PlantSpec {
    PlantSpec::new(BladeConfig::Hollow, actuator)
}

fn ei() -> f64 {
    BladeSpec::new(BladeConfig::Hollow, ParamSet::Calibrated)
        .parameters()
        .bending_stiffness_n_m2
}

/// Cantilever deflection at x due to a unit point force at a (Euler-Bernoulli, closed form).
fn point_compliance(x: f64, a: f64, ei: f64) -> f64 {
    let (x, a) = if x <= a { (x, a) } else { (a, x) };
    x * x * (3.0 * a - x) / (6.0 * ei)
}

#[test]
fn disturbance_dc_gain_matches_cantilever_closed_form() {
    let mut spec = hollow(ActuatorKind::MrPatch);
    spec.bias_current_a = 0.0;
    spec.max_freq_hz = 20_000.0; // many modes for a converged static gain
    let p = build_plant(&spec, Order::Full).expect("plant");
    let g = dc_gain(&p.ss, 1);
    // Uniform load over [0.75, 0.8], sensor at 0.7 m: average of the point compliance.
    let n = 2000;
    let expect: f64 = (0..n)
        .map(|k| point_compliance(0.7, 0.75 + 0.05 * (k as f64 + 0.5) / n as f64, ei()))
        .sum::<f64>()
        / n as f64;
    assert!((g / expect - 1.0).abs() < 2e-3, "{g} vs {expect}");
    // No magnet force at zero bias: K_i = 0, K_w = 0.
    assert_eq!(dc_gain(&p.ss, 0), 0.0);
}

#[test]
fn magnet_dc_gain_is_sherman_morrison_of_the_negative_stiffness() {
    let spec = hollow(ActuatorKind::MrPatch);
    let p = build_plant(&spec, Order::Full).expect("plant");
    let lin = p.magnet.expect("MR plant");
    let xm = spec.magnet.position_m;
    let c_mm = p.modes.static_compliance_m_n(xm, xm);
    let c_sm = p.modes.static_compliance_m_n(xm, spec.sensor.position_m);
    let expect = lin.k_i_n_a * c_sm / (1.0 - lin.k_w_n_m * c_mm);
    let g = dc_gain(&p.ss, 0);
    assert!((g / expect - 1.0).abs() < 1e-9, "{g} vs {expect}");
    // Reduced plant: 2 modes + coil state, inputs [u, d], one output.
    let r = build_plant(&spec, Order::Reduced).expect("plant");
    assert_eq!(r.ss.nstates(), 5);
    assert_eq!(r.ss.ninputs(), 2);
    assert_eq!(r.ss.noutputs(), 1);
    assert_eq!(r.velocity_states, vec![1, 3]);
    assert_eq!(r.ss.state_names[4], "coil_current_a");
    // Without the coil lag the same DC gain, one state fewer.
    let nolag = build_plant(
        &PlantSpec {
            coil_lag: false,
            ..spec.clone()
        },
        Order::Full,
    )
    .expect("plant");
    assert_eq!(nolag.ss.nstates(), p.ss.nstates() - 1);
    assert!((dc_gain(&nolag.ss, 0) / g - 1.0).abs() < 1e-9);
}

#[test]
fn critical_bias_current_separates_stable_from_unstable() {
    let spec = hollow(ActuatorKind::MrPatch);
    let p = build_plant(&spec, Order::Full).expect("plant");
    let xm = spec.magnet.position_m;
    // Static stiffness of a cantilever at x: 3 EI / x^3.
    let kc = p.critical_stiffness_n_m.expect("MR");
    assert!((kc / (3.0 * ei() / xm.powi(3)) - 1.0).abs() < 5e-3, "{kc}");
    let ic = p.critical_bias_current_a.expect("reachable");
    let below = build_plant(
        &PlantSpec {
            bias_current_a: 0.98 * ic,
            ..spec.clone()
        },
        Order::Full,
    )
    .expect("plant");
    let above = build_plant(
        &PlantSpec {
            bias_current_a: 1.02 * ic,
            ..spec.clone()
        },
        Order::Full,
    )
    .expect("plant");
    assert!(
        below.open_loop_stable(),
        "{}",
        below.min_stiffness_eigenvalue_rad2_s2
    );
    assert!(
        !above.open_loop_stable(),
        "{}",
        above.min_stiffness_eigenvalue_rad2_s2
    );
    // An unstable pole appears in A too.
    let eig = above.ss.a.complex_eigenvalues();
    assert!(eig.iter().any(|e| e.re > 0.0));
    assert!(below.ss.a.complex_eigenvalues().iter().all(|e| e.re < 0.0));
    // Thesis linearisation: closed form, smaller (no transmission loss).
    let th = p.critical_bias_current_thesis_a.expect("MR");
    assert!(th < ic);
    let k = spec.magnet.force_constant_n_m2_a2;
    assert!((th - (kc * 1e-9 / (2.0 * k)).sqrt()).abs() < 1e-12);
}

#[test]
fn pzt_dc_gain_matches_moment_pair_closed_form() {
    let mut spec = hollow(ActuatorKind::Pzt);
    spec.max_freq_hz = 50_000.0;
    let p = build_plant(&spec, Order::Full).expect("plant");
    assert!(p.magnet.is_none());
    assert_eq!(p.ss.input_names[0], "pzt_voltage_v");
    let pzt = spec.effective_pzt();
    let (l1, l2) = pzt.ends_m();
    // Curvature M/EI on [l1, l2], rigid rotation beyond: w(x_s) = (M/EI)(l2-l1)(x_s-(l1+l2)/2).
    let xs = spec.sensor.position_m;
    let expect = pzt.moment_per_volt_n_m_v() / ei() * (l2 - l1) * (xs - 0.5 * (l1 + l2));
    let g = dc_gain(&p.ss, 0);
    assert!((g / expect - 1.0).abs() < 0.01, "{g} vs {expect}");
}

#[test]
fn thesis_linearisation_option_and_validation() {
    let spec = PlantSpec {
        linearization: Linearization::Thesis,
        ..hollow(ActuatorKind::MrFilled)
    };
    let p = build_plant(&spec, Order::Reduced).expect("plant");
    let lin = p.magnet.expect("MR");
    let th = spec.magnet.linearize_thesis(2.0);
    assert_eq!(lin, th);
    let bad = PlantSpec {
        bias_current_a: 18.0,
        ..spec.clone()
    };
    assert!(
        build_plant(&bad, Order::Full)
            .unwrap_err()
            .to_string()
            .contains("bias_current_a")
    );
    let mut bad = spec.clone();
    bad.sensor.position_m = 0.9;
    assert!(
        build_plant(&bad, Order::Full)
            .unwrap_err()
            .to_string()
            .contains("sensor.position_m")
    );
    // serde round trip with unknown fields rejected.
    let text = serde_json::to_string(&spec).expect("serialize");
    let back: PlantSpec = serde_json::from_str(&text).expect("deserialize");
    assert_eq!(back, spec);
    assert!(serde_json::from_str::<PlantSpec>(r#"{"bias": 1}"#).is_err());
}

#[test]
fn distributed_input_is_the_mean_of_the_shape() {
    let spec = hollow(ActuatorKind::MrPatch);
    let model = beam_model(&spec.blade, 1000.0).expect("model");
    let d = distributed_force_input(&model, 0.75, 0.8);
    for (n, dn) in d.iter().enumerate() {
        let m = 4000;
        let mean: f64 = (0..m)
            .map(|k| model.shape(n, 0.75 + 0.05 * (k as f64 + 0.5) / m as f64))
            .sum::<f64>()
            / m as f64;
        assert!(
            (dn - mean).abs() < 1e-6 * mean.abs().max(1.0),
            "mode {n}: {dn} vs {mean}"
        );
    }
}

/// Tip response of the uncontrolled blade (magnet unbiased) to the air-jet load, by exact ZOH
/// stepping of the full linear plant; returns the RMS tip displacement (m) after 2 s settling.
fn uncontrolled_tip_rms_m(air_speed_m_s: f64, aoa_deg: f64, seconds: f64) -> f64 {
    use crate::aero::{AeroLoad, AeroParams, Polar};
    let mut spec = PlantSpec::new(BladeConfig::MrPatch, ActuatorKind::MrPatch);
    spec.bias_current_a = 0.0;
    spec.sensor.position_m = 0.8;
    let p = build_plant(&spec, Order::Full).expect("plant");
    let dt = 1e-4;
    let n = p.ss.nstates();
    let phi = (&p.ss.a * dt).exp();
    let ainv = p.ss.a.clone().try_inverse().expect("A invertible");
    let gam = &ainv * (&phi - DMatrix::identity(n, n)) * p.ss.b.column(1);
    let polar = Polar::default_polar();
    let params = AeroParams {
        air_speed_m_s,
        aoa_deg,
        ..AeroParams::default()
    };
    let mut load = AeroLoad::new(params, &polar).expect("load");
    let mean = load.forces().bending_n;
    let mut x = nalgebra::DVector::zeros(n);
    let (mut s2, mut count) = (0.0, 0usize);
    let steps = (seconds / dt) as usize;
    for k in 0..steps {
        // Fluctuating part only (the steady part gives a static offset).
        let f = load.force_n() - mean;
        x = &phi * &x + &gam * f;
        load.next_force_n(dt);
        if k as f64 * dt > 2.0 {
            let y = (&p.ss.c * &x)[(0, 0)];
            s2 += y * y;
            count += 1;
        }
    }
    (s2 / count as f64).sqrt()
}

#[test]
fn uncontrolled_tip_vibration_is_in_the_mm_range_at_10_m_s() {
    // Calibration of the assumed fluctuation magnitude (aero::AeroParams::fluctuation_coeff_per_deg
    // docs): a few tenths of a mm RMS at the tip at 10 m/s, 17.2 deg, so that the blade point
    // under the magnet (2L/7) stays well inside the 1 mm gap as in the thesis's experiments
    // (section 5.4); more at 19 deg.
    let r10 = uncontrolled_tip_rms_m(10.0, 17.2, 40.0);
    assert!(r10 > 0.1e-3 && r10 < 1.0e-3, "tip RMS {r10}");
    let r19 = uncontrolled_tip_rms_m(10.0, 19.0, 40.0);
    assert!(r19 > r10, "{r19} vs {r10}");
    eprintln!(
        "uncontrolled tip RMS: 10 m/s 17.2 deg {:.3} mm, 19 deg {:.3} mm",
        r10 * 1e3,
        r19 * 1e3
    );
}
