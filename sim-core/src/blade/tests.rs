//! Tests of the blade models against closed forms, the thesis's Table 2.1 and each other.
#![allow(clippy::needless_range_loop)]

use super::cantilever::{beta_l, euler_bernoulli_freq_hz, tip_mass_beta_l};
use super::*;

/// Input 0 to output 0 at `f` Hz, by the toolkit's evaluator.
fn frequency_response_siso(sys: &crate::lti::StateSpace, f: f64) -> nalgebra::Complex<f64> {
    crate::lti::FrequencyEvaluator::new(sys)
        .expect("evaluator")
        .response_siso(std::f64::consts::TAU * f, 0, 0)
}

/// Thesis Table 2.1, experimental columns: hollow and MR filled, Hz.
const TABLE21_HOLLOW_HZ: [f64; 5] = [9.5, 59.5, 167.0, 326.0, 531.5];
const TABLE21_FILLED_HZ: [f64; 5] = [7.0, 43.25, 122.75, 239.25, 394.50];
/// Thesis Table 2.1, lumped model of the MR-filled equivalent beam, Hz.
const TABLE21_LUMPED_FILLED_HZ: [f64; 5] = [7.44, 44.37, 125.17, 239.90, 376.94];

fn rel(a: f64, b: f64) -> f64 {
    (a - b) / b
}

#[test]
fn table52_beam_is_exact_euler_bernoulli() {
    // Literature beta_n L (independent of our root finder).
    let reference = [
        1.875_104_068_711_961,
        4.694_091_132_974_175,
        7.854_757_438_237_613,
        10.995_540_734_875_47,
        14.137_168_391_046_47,
    ];
    let p = BladeParams::for_set(ParamSet::Table52);
    for config in [BladeConfig::Hollow, BladeConfig::MrFilled] {
        let spec = BladeSpec::new(config, ParamSet::Table52);
        let m = beam_model(&spec, FULL_ORDER_MAX_FREQ_HZ).expect("model");
        let mu = p.mass_per_length_kg_m
            + if config == BladeConfig::MrFilled {
                p.fluid_mass_per_length_kg_m
            } else {
                0.0
            };
        let f = m.freq_hz();
        for (n, bl) in reference.iter().enumerate() {
            let exact = bl * bl / (2.0 * std::f64::consts::PI * 0.64)
                * (70e9 * 0.035 * 0.0074f64.powi(3) / 12.0 / mu).sqrt();
            assert!(
                rel(f[n], exact).abs() < 1e-6,
                "{config} mode {}: {} vs {exact}",
                n + 1,
                f[n]
            );
        }
        // Every mode below 1 kHz and none above.
        assert!(*f.last().expect("modes") < 1000.0);
        let next = euler_bernoulli_freq_hz(beta_l(f.len() + 1), 0.8, p.bending_stiffness_n_m2, mu);
        assert!(next >= 1000.0, "{next}");
    }
}

#[test]
fn calibrated_reproduces_table_2_1() {
    for (config, table) in [
        (BladeConfig::Hollow, TABLE21_HOLLOW_HZ),
        (BladeConfig::MrFilled, TABLE21_FILLED_HZ),
    ] {
        let spec = BladeSpec::new(config, ParamSet::Calibrated);
        let f = beam_model_modes(&spec, 5).expect("model").freq_hz();
        for n in 0..5 {
            let tol = if n < 4 { 0.015 } else { 0.02 };
            let e = rel(f[n], table[n]);
            eprintln!(
                "{config} mode {}: ours {:.3} thesis {} ({:+.2} %)",
                n + 1,
                f[n],
                table[n],
                100.0 * e
            );
            assert!(
                e.abs() < tol,
                "{config} mode {}: {} vs {}",
                n + 1,
                f[n],
                table[n]
            );
        }
    }
}

#[test]
fn table52_reproduces_hollow_but_not_filled() {
    let f = beam_model_modes(&BladeSpec::new(BladeConfig::Hollow, ParamSet::Table52), 5)
        .expect("model")
        .freq_hz();
    // "within about 1.5 %" (docs/model.md §1): mode 3 is 1.52 % low.
    for n in 0..5 {
        assert!(
            rel(f[n], TABLE21_HOLLOW_HZ[n]).abs() < 0.016,
            "mode {}: {}",
            n + 1,
            f[n]
        );
    }
    let f = beam_model_modes(&BladeSpec::new(BladeConfig::MrFilled, ParamSet::Table52), 1)
        .expect("model")
        .freq_hz();
    // docs/model.md §1: the rectangle is too heavy for 87 mL to cause the measured drop.
    assert!(rel(f[0], TABLE21_FILLED_HZ[0]) > 0.1, "{}", f[0]);
}

#[test]
fn lumped_converges_to_beam_as_one_over_n_squared() {
    let spec = BladeSpec::new(BladeConfig::MrFilled, ParamSet::Calibrated);
    let beam = beam_model_modes(&spec, 3).expect("beam").freq_hz();
    let err = |n: usize| -> Vec<f64> {
        let f = lumped_model(&spec, n, 1e5).expect("lumped").freq_hz();
        (0..3).map(|k| rel(f[k], beam[k])).collect()
    };
    let e50 = err(50);
    for k in 0..3 {
        assert!(e50[k].abs() < 0.005, "N=50 mode {}: {:+.3e}", k + 1, e50[k]);
    }
    // Rate: halving dL divides the error by about 4 (second order).
    let (e20, e40, e80) = (err(20), err(40), err(80));
    for k in 0..3 {
        let r1 = e20[k] / e40[k];
        let r2 = e40[k] / e80[k];
        eprintln!(
            "mode {}: err N=20 {:+.3e}, 40 {:+.3e}, 80 {:+.3e}; ratios {r1:.3} {r2:.3}",
            k + 1,
            e20[k],
            e40[k],
            e80[k]
        );
        assert!((3.6..4.4).contains(&r2), "mode {} ratio {r2}", k + 1);
    }
}

#[test]
fn thesis_clamp_spring_would_converge_only_as_one_over_n() {
    // Sanity check of the docs/model.md claim with our own matrices: replacing the clamp spring
    // 2 EI/dL by EI/dL (the printed model) makes mode 1 about 12 % low at N = 7.
    let spec = BladeSpec::new(BladeConfig::Hollow, ParamSet::Calibrated);
    let n = 7;
    let mut mats = lumped_matrices(&spec, n).expect("mats");
    let p = spec.parameters();
    let dx = p.length_m / n as f64;
    // Clamp spring contributes K_0 / dx^2 to K[0][0]; halve it.
    let k0 = 2.0 * p.bending_stiffness_n_m2 / dx;
    mats.stiffness[(0, 0)] -= 0.5 * k0 / (dx * dx);
    let (lambda, _) = eigen::generalized_eigen(&mats.stiffness, &mats.mass).expect("eig");
    let f1 = lambda[0].sqrt() / (2.0 * std::f64::consts::PI);
    let beam = beam_model_modes(&spec, 1).expect("beam").freq_hz()[0];
    let e = rel(f1, beam);
    assert!((-0.14..-0.10).contains(&e), "{e}");
}

#[test]
fn lumped_static_tip_compliance_closed_form() {
    let spec = BladeSpec::new(BladeConfig::Hollow, ParamSet::Calibrated);
    let ei = spec.parameters().bending_stiffness_n_m2;
    let l = 0.8f64;
    let exact = l.powi(3) / (3.0 * ei);
    for n in [2usize, 7, 50] {
        let mats = lumped_matrices(&spec, n).expect("mats");
        let f = mats.force_vector(l);
        let w = mats.stiffness.clone().lu().solve(&f).expect("solve");
        let tip = w[n - 1];
        let expect = exact * (1.0 + 0.5 / (n * n) as f64);
        assert!(rel(tip, expect).abs() < 1e-9, "N={n}: {tip} vs {expect}");
        // The same from the modal model (all modes).
        let m = lumped_model(&spec, n, 1e5).expect("model");
        assert_eq!(m.n_modes(), n);
        assert!(rel(m.static_compliance_m_n(l, l), expect).abs() < 1e-8);
    }
    // The beam model's modal sum converges to L^3/(3 EI) from below.
    let m = beam_model_modes(&spec, 60).expect("beam");
    let c = m.static_compliance_m_n(l, l);
    assert!(
        rel(c, exact) < 0.0 && rel(c, exact) > -1e-5,
        "{}",
        rel(c, exact)
    );
}

#[test]
fn lumped_matrices_match_hand_derivation_n3() {
    // N = 3 uniform: M = dm/6 [[4,1,0],[1,4,1],[0,1,2]], K = EI/dL^3 [[2+1+4..]] derived by hand:
    // hinge 0: 2k (w1)^2; hinge 1: k (w2 - 2 w1)^2; hinge 2: k (w3 - 2 w2 + w1)^2, k = EI/dL^3.
    let spec = BladeSpec::new(BladeConfig::Hollow, ParamSet::Calibrated);
    let p = spec.parameters();
    let mats = lumped_matrices(&spec, 3).expect("mats");
    let dx = p.length_m / 3.0;
    let dm = p.mass_per_length_kg_m * dx;
    let m_ref = [[4.0, 1.0, 0.0], [1.0, 4.0, 1.0], [0.0, 1.0, 2.0]];
    let k_ref = [
        [2.0 + 4.0 + 1.0, -2.0 - 2.0, 1.0],
        [-4.0, 1.0 + 4.0, -2.0],
        [1.0, -2.0, 1.0],
    ];
    let k = p.bending_stiffness_n_m2 / dx.powi(3);
    for i in 0..3 {
        for j in 0..3 {
            assert!(
                (mats.mass[(i, j)] - dm / 6.0 * m_ref[i][j]).abs() < 1e-15,
                "M {i}{j}"
            );
            assert!(
                (mats.stiffness[(i, j)] - k * k_ref[i][j]).abs() < 1e-9 * k,
                "K {i}{j}"
            );
        }
    }
}

#[test]
fn tip_mass_matches_exact_frequency_equation() {
    for (params, ratio) in [
        (ParamSet::Calibrated, 0.12),
        (ParamSet::Table52, 0.06),
        (ParamSet::Calibrated, 1.0),
    ] {
        let spec = BladeSpec::new(BladeConfig::Hollow, params).with_tip_mass_ratio(ratio);
        let p = spec.parameters();
        let free = beam_model_modes(&BladeSpec::new(BladeConfig::Hollow, params), 4)
            .expect("free")
            .freq_hz();
        let beam = beam_model_modes(&spec, 4).expect("beam").freq_hz();
        let lumped = lumped_model(&spec, 200, 1e5).expect("lumped").freq_hz();
        for n in 0..4 {
            let exact = euler_bernoulli_freq_hz(
                tip_mass_beta_l(n + 1, ratio),
                p.length_m,
                p.bending_stiffness_n_m2,
                p.mass_per_length_kg_m,
            );
            assert!(beam[n] < free[n]);
            eprintln!(
                "r={ratio} mode {}: exact {exact:.5} beam {:+.2e} lumped {:+.2e}",
                n + 1,
                rel(beam[n], exact),
                rel(lumped[n], exact)
            );
            assert!(
                rel(beam[n], exact).abs() < 2e-4,
                "r={ratio} mode {}: {} vs {exact}",
                n + 1,
                beam[n]
            );
            assert!(
                rel(lumped[n], exact).abs() < 2e-4,
                "lumped r={ratio} mode {}",
                n + 1
            );
        }
    }
}

#[test]
fn mode_shapes_are_mass_orthonormal() {
    let specs = [
        BladeSpec::new(BladeConfig::Hollow, ParamSet::Calibrated),
        BladeSpec::new(BladeConfig::MrFilled, ParamSet::Table52).with_tip_mass_ratio(0.12),
        BladeSpec::new(BladeConfig::MrPatch, ParamSet::Calibrated),
        BladeSpec::new(BladeConfig::PztPatch, ParamSet::Calibrated),
    ];
    for spec in &specs {
        for m in [
            beam_model(spec, FULL_ORDER_MAX_FREQ_HZ).expect("beam"),
            lumped_model(spec, 7, 1e5).expect("lumped"),
            lumped_model(spec, 40, FULL_ORDER_MAX_FREQ_HZ).expect("lumped"),
        ] {
            let mm = m.modal_mass_matrix();
            let err = (&mm - nalgebra::DMatrix::identity(m.n_modes(), m.n_modes())).amax();
            assert!(err < 1e-8, "{} {:?}: {err:e}", spec.config, m.kind);
            for k in 0..m.n_modes() {
                assert!(m.shape(k, m.length_m) > 0.0 && m.shape(k, 0.0).abs() < 1e-12);
            }
        }
    }
}

#[test]
fn patches_shift_frequencies_the_right_way() {
    let hollow = beam_model_modes(&BladeSpec::default(), 3)
        .expect("hollow")
        .freq_hz();
    let mr = beam_model_modes(
        &BladeSpec::new(BladeConfig::MrPatch, ParamSet::Calibrated),
        3,
    )
    .expect("mr")
    .freq_hz();
    let pzt = beam_model_modes(
        &BladeSpec::new(BladeConfig::PztPatch, ParamSet::Calibrated),
        3,
    )
    .expect("pzt")
    .freq_hz();
    // Mass only: every mode lower.
    for n in 0..3 {
        assert!(mr[n] < hollow[n]);
    }
    // Stiffness near the clamp where mode 1 bends most: mode 1 higher.
    assert!(pzt[0] > hollow[0], "{} {}", pzt[0], hollow[0]);
    // Rayleigh quotient check of the MR patch on mode 1 (small perturbation):
    // df/f = -1/2 m_p psi1(x)^2 averaged over the patch.
    let h = beam_model_modes(&BladeSpec::default(), 1).expect("h");
    let mp = MrPatchParams::thesis();
    let n = 200;
    let avg: f64 = (0..n)
        .map(|i| {
            let x = mp.start_m() + (i as f64 + 0.5) / n as f64 * mp.length_m();
            h.shape(0, x).powi(2)
        })
        .sum::<f64>()
        / n as f64;
    let predicted = -0.5 * mp.mass_kg() * avg;
    let e = rel(mr[0], hollow[0]);
    assert!(rel(e, predicted).abs() < 0.02, "{e} vs {predicted}");
}

#[test]
fn beam_and_lumped_agree_for_patches() {
    for config in [BladeConfig::MrPatch, BladeConfig::PztPatch] {
        let spec = BladeSpec::new(config, ParamSet::Calibrated);
        let b = beam_model_modes(&spec, 3).expect("beam").freq_hz();
        let l = lumped_model(&spec, 400, 1e5).expect("lumped").freq_hz();
        for n in 0..3 {
            assert!(
                rel(l[n], b[n]).abs() < 1e-3,
                "{config} mode {}: {} vs {}",
                n + 1,
                l[n],
                b[n]
            );
        }
    }
}

#[test]
fn table_2_1_comparison_with_both_models() {
    // Prints the comparison for the report; asserts the lumped model's accuracy at N = 7
    // (second order in dL, from below: 2, 4, 7, 9, 11 % of the experiment for modes 1-5) and the
    // converged lumped model like the beam.
    for (config, table) in [
        (BladeConfig::Hollow, TABLE21_HOLLOW_HZ),
        (BladeConfig::MrFilled, TABLE21_FILLED_HZ),
    ] {
        let spec = BladeSpec::new(config, ParamSet::Calibrated);
        let beam = beam_model_modes(&spec, 5).expect("beam").freq_hz();
        let l7 = lumped_model(&spec, 7, 1e5).expect("lumped").freq_hz();
        let l400 = lumped_model(&spec, 400, 1e5).expect("lumped").freq_hz();
        for n in 0..5 {
            let thesis_lumped = if config == BladeConfig::MrFilled {
                format!("{:.2}", TABLE21_LUMPED_FILLED_HZ[n])
            } else {
                "-".to_owned()
            };
            eprintln!(
                "{config} mode {}: experiment {:.2} | beam {:.3} ({:+.2} %) | lumped N=7 {:.3} ({:+.2} %) | lumped N=400 {:.3} ({:+.2} %) | thesis lumped {thesis_lumped}",
                n + 1,
                table[n],
                beam[n],
                100.0 * rel(beam[n], table[n]),
                l7[n],
                100.0 * rel(l7[n], table[n]),
                l400[n],
                100.0 * rel(l400[n], table[n]),
            );
            let tol7 = [0.02, 0.04, 0.07, 0.09, 0.11][n];
            assert!(l7[n] < beam[n], "lumped N=7 converges from below");
            assert!(
                rel(l7[n], table[n]).abs() < tol7,
                "{config} N=7 mode {}",
                n + 1
            );
            let tol = if n < 4 { 0.015 } else { 0.02 };
            assert!(
                rel(l400[n], table[n]).abs() < tol,
                "{config} N=400 mode {}",
                n + 1
            );
        }
    }
}

#[test]
fn statics_closed_form_and_critical_spring() {
    let spec = BladeSpec::default();
    let ei = spec.parameters().bending_stiffness_n_m2;
    let (a, b) = (0.3, 0.8);
    let c = static_compliance_m_n(&spec, a, b).expect("c");
    assert!(rel(c, a * a * (3.0 * b - a) / (6.0 * ei)).abs() < 1e-13);
    assert!((static_compliance_m_n(&spec, b, a).expect("c") - c).abs() < 1e-18); // Maxwell
    // PZT patch: stiffer root, smaller tip compliance; beam modal sum agrees.
    let pzt = BladeSpec::new(BladeConfig::PztPatch, ParamSet::Calibrated);
    let cp = static_compliance_m_n(&pzt, 0.8, 0.8).expect("c");
    assert!(cp < 0.8f64.powi(3) / (3.0 * ei));
    // The Ritz basis has continuous curvature while the patch ends make it jump: slow
    // (about 1 / basis size) convergence, 8e-4 with the default basis.
    let m = beam_model_modes(&pzt, 40).expect("beam");
    assert!(rel(m.static_compliance_m_n(0.8, 0.8), cp).abs() < 1e-3);
    let lm = lumped_model(&pzt, 400, 1e7).expect("lumped");
    assert!(rel(lm.static_compliance_m_n(0.8, 0.8), cp).abs() < 1e-5);
    // A negative point spring just below the critical value is stable, just above unstable;
    // the lowest frequency goes to zero as the critical value is approached.
    let x = 0.2286;
    let kc = critical_negative_stiffness_n_m(&pzt, x).expect("kc");
    for (factor, stable) in [(0.99, true), (1.01, false)] {
        let mut s = pzt.clone();
        s.point_springs.push(PointSpring {
            position_m: x,
            stiffness_n_m: -factor * kc,
        });
        let beam = beam_model_modes(&s, 2);
        let lumped = lumped_model(&s, 200, 1e5);
        assert_eq!(beam.is_ok(), stable, "beam {factor}: {beam:?}");
        assert_eq!(lumped.is_ok(), stable, "lumped {factor}");
        if stable {
            let f1 = beam.expect("stable").freq_hz()[0];
            let f0 = beam_model_modes(&pzt, 1).expect("beam").freq_hz()[0];
            assert!(f1 < 0.2 * f0, "{f1} {f0}");
        } else {
            assert!(matches!(beam, Err(BladeError::Unstable { .. })));
        }
    }
}

#[test]
fn state_space_scaled_and_unscaled_agree_and_match_statics() {
    let spec = BladeSpec::new(BladeConfig::MrFilled, ParamSet::Calibrated);
    let m = beam_model(&spec, FULL_ORDER_MAX_FREQ_HZ).expect("beam");
    assert_eq!(m.n_modes(), 7); // 6.96 .. 825 Hz
    let (xa, xs) = (0.2286, 0.8);
    let s1 = m.state_space(&[xa, 0.8], xs, false).expect("ss");
    let s2 = m.state_space(&[xa, 0.8], xs, true).expect("ss");
    assert_eq!((s1.nstates(), s1.ninputs(), s1.noutputs()), (14, 2, 1));
    for f in [0.0, 3.0, 9.0, 44.0, 300.0] {
        let g1 = frequency_response_siso(&s1, f);
        let g2 = frequency_response_siso(&s2, f);
        assert!((g1 - g2).norm() < 1e-12 * g1.norm(), "{f}: {g1} {g2}");
    }
    // DC gain = modal static compliance, close to the exact one.
    let g0 = frequency_response_siso(&s2, 0.0).re;
    assert!(rel(g0, m.static_compliance_m_n(xa, xs)).abs() < 1e-12);
    let exact = static_compliance_m_n(&spec, xa, xs).expect("c");
    assert!(rel(g0, exact).abs() < 1e-3, "{g0} {exact}");
    // Poles: -zeta w +- j w sqrt(1 - zeta^2); scaled A is better conditioned.
    let poles = s2.a.clone().complex_eigenvalues();
    let w1 = m.omega_rad_s[0];
    assert!(
        poles
            .iter()
            .any(|p| (p.im - w1 * (1.0f64 - 1e-4).sqrt()).abs() < 1e-9 * w1
                && (p.re + 0.01 * w1).abs() < 1e-9 * w1)
    );
    let cond = |a: &nalgebra::DMatrix<f64>| {
        let sv = a.clone().svd(false, false).singular_values;
        sv.max() / sv.min()
    };
    assert!(
        cond(&s2.a) < 1e-2 * cond(&s1.a),
        "{} {}",
        cond(&s2.a),
        cond(&s1.a)
    );
    // Modal coordinates and deflection from a state vector.
    let state: Vec<f64> = (0..14)
        .map(|i| {
            if i % 2 == 0 {
                1e-3 * (i + 1) as f64
            } else {
                0.0
            }
        })
        .collect();
    let q = m.modal_coordinates(&state, true);
    let y = (&s2.c * nalgebra::DVector::from_vec(state.clone()))[0];
    assert!((m.deflection_m(xs, &q) - y).abs() < 1e-15);
    // Bad positions are errors, not panics.
    assert!(matches!(
        m.state_space(&[0.9], 0.8, true),
        Err(BladeError::Range(_))
    ));
}

#[test]
fn moment_pair_matches_beam_theory() {
    // A constant moment M on [x1, x2] of a uniform cantilever bends only that segment:
    // tip deflection M / EI * int_x1^x2 (L - x) dx.
    let spec = BladeSpec::default();
    let ei = spec.parameters().bending_stiffness_n_m2;
    let (x1, x2, l) = (0.01, 0.06, 0.8);
    let exact = (l * (x2 - x1) - 0.5 * (x2 * x2 - x1 * x1)) / ei;
    let m = beam_model_modes(&spec, 80).expect("beam");
    let g = m.moment_pair_input(x1, x2);
    let tip: f64 = (0..m.n_modes())
        .map(|n| g[n] * m.shape(n, l) / m.omega_rad_s[n].powi(2))
        .sum();
    assert!(rel(tip, exact).abs() < 1e-3, "{tip} {exact}");
    let lm = lumped_model(&spec, 400, 1e7).expect("lumped");
    let g = lm.moment_pair_input(x1, x2);
    let tip: f64 = (0..lm.n_modes())
        .map(|n| g[n] * lm.shape(n, l) / lm.omega_rad_s[n].powi(2))
        .sum();
    assert!(rel(tip, exact).abs() < 1e-2, "lumped {tip} {exact}");
    // In the state space: DC gain of the moment input equals the same value.
    let ss = m
        .state_space_io(
            &[BladeInput::MomentPair {
                start_m: x1,
                end_m: x2,
            }],
            &[l],
            true,
        )
        .expect("ss");
    let g0 = frequency_response_siso(&ss, 0.0).re;
    assert!(rel(g0, exact).abs() < 1e-3);
}

#[test]
fn rayleigh_damping_is_exact_in_modal_coordinates() {
    // Physical second-order system with C = chi M + gamma K: its eigenvalues must equal
    // -zeta_n w_n +- j w_n sqrt(1 - zeta_n^2) with zeta_n = chi/(2 w_n) + gamma w_n / 2.
    let mut spec = BladeSpec::new(BladeConfig::PztPatch, ParamSet::Calibrated);
    let r = RayleighDamping {
        chi_1_s: 0.8,
        gamma_s: 2e-5,
    };
    spec.rayleigh = Some(r);
    let n = 7;
    let mats = lumped_matrices(&spec, n).expect("mats");
    let c = mats.rayleigh_damping(r.chi_1_s, r.gamma_s);
    let minv = mats.mass.clone().try_inverse().expect("inverse");
    let mut a = nalgebra::DMatrix::zeros(2 * n, 2 * n);
    a.view_mut((0, n), (n, n))
        .copy_from(&nalgebra::DMatrix::identity(n, n));
    a.view_mut((n, 0), (n, n))
        .copy_from(&(-&minv * &mats.stiffness));
    a.view_mut((n, n), (n, n)).copy_from(&(-&minv * &c));
    let poles = a.complex_eigenvalues();
    let m = lumped_model(&spec, n, 1e5).expect("model");
    for k in 0..n {
        let (w, z) = (m.omega_rad_s[k], m.zeta[k]);
        assert!((z - r.zeta(w)).abs() < 1e-15);
        let hit = poles.iter().any(|p| {
            (p.re + z * w).abs() < 1e-7 * w && (p.im - w * (1.0 - z * z).sqrt()).abs() < 1e-7 * w
        });
        assert!(hit, "mode {k}: w {w} zeta {z}");
    }
}

#[test]
fn per_mode_damping_override() {
    let spec = BladeSpec {
        damping_ratios: Some(vec![0.003, 0.02]),
        ..BladeSpec::default()
    };
    let m = beam_model_modes(&spec, 3).expect("beam");
    assert_eq!(m.zeta, vec![0.003, 0.02, 0.01]);
}

#[test]
fn multiplicative_uncertainty_of_the_reduced_model() {
    let spec = BladeSpec::new(BladeConfig::MrPatch, ParamSet::Calibrated);
    let full = beam_model(&spec, FULL_ORDER_MAX_FREQ_HZ).expect("beam");
    let red = full.truncate(2);
    assert_eq!(red.n_modes(), 2);
    assert_eq!(red.freq_hz(), full.freq_hz()[..2].to_vec());
    let x = spec.parameters().mr_patch.center_m;
    let pf = full.state_space(&[x], 0.8, true).expect("ss");
    let pr = red.state_space(&[x], 0.8, true).expect("ss");
    let f3 = full.freq_hz()[2];
    let freqs = [1.0, 5.0, f3];
    let dm = multiplicative_uncertainty(&pf, &pr, &freqs).expect("dm");
    // Small at low frequency (the neglected modes' static contribution), large at mode 3.
    assert!(dm[0] < 0.05 && dm[1] < 0.05, "{dm:?}");
    assert!(dm[2] > 10.0, "{dm:?}");
    // Independent check at 1 Hz: direct sums of modal transfer functions.
    let h = |m: &ModalModel, f: f64| -> nalgebra::Complex<f64> {
        let s = nalgebra::Complex::new(0.0, 2.0 * std::f64::consts::PI * f);
        (0..m.n_modes())
            .map(|n| {
                let (w, z) = (m.omega_rad_s[n], m.zeta[n]);
                m.shape(n, x) * m.shape(n, 0.8) / (s * s + 2.0 * z * w * s + w * w)
            })
            .sum()
    };
    let direct = ((h(&full, 1.0) - h(&red, 1.0)) / h(&red, 1.0)).norm();
    assert!(rel(dm[0], direct).abs() < 1e-9, "{} {direct}", dm[0]);
}

#[test]
fn g_star_stiffens_and_damps_the_filled_blade() {
    let mut spec = BladeSpec::new(BladeConfig::MrFilled, ParamSet::Calibrated);
    let plain = beam_model_modes(&spec, 3).expect("beam");
    spec.include_g_star = true;
    let g = beam_model_modes(&spec, 3).expect("beam");
    let gl = lumped_model(&spec, 300, 1e5).expect("lumped");
    for n in 0..3 {
        assert!(g.omega_rad_s[n] > plain.omega_rad_s[n]);
        assert!(g.zeta[n] > plain.zeta[n]);
        assert!(rel(gl.omega_rad_s[n], g.omega_rad_s[n]).abs() < 1e-3);
        assert!((gl.zeta[n] - g.zeta[n]).abs() < 1e-3 * g.zeta[n]);
        // Added loss: Im/Re of G* over 2 times the share of the tension term in omega^2.
        let share = 1.0 - (plain.omega_rad_s[n] / g.omega_rad_s[n]).powi(2);
        let eta = 63773.5 / 6.125e5;
        // (share from the plain mode shape: first order only, hence 5 %.)
        assert!(rel(g.zeta[n] - 0.01, 0.5 * eta * share).abs() < 0.05);
    }
    eprintln!(
        "G*: f {:?} (without {:?}), zeta {:?}",
        g.freq_hz(),
        plain.freq_hz(),
        g.zeta
    );
}

#[test]
fn ritz_converges_to_the_extrapolated_lumped_model() {
    // Reference: Richardson extrapolation of the lumped model (error exactly O(1/N^2)),
    // (4 f(2N) - f(N)) / 3 with N = 150.
    for (config, tol_default) in [(BladeConfig::MrPatch, 1e-7), (BladeConfig::PztPatch, 1e-3)] {
        let spec = BladeSpec::new(config, ParamSet::Calibrated);
        let a = lumped_model(&spec, 150, 1e5).expect("l").freq_hz();
        let b = lumped_model(&spec, 300, 1e5).expect("l").freq_hz();
        let reference: Vec<f64> = (0..3).map(|k| (4.0 * b[k] - a[k]) / 3.0).collect();
        let mut last = [f64::INFINITY; 3];
        for nb in [10, 20, 40, 80] {
            let f = beam_model_with_basis(&spec, 3, nb).expect("beam").freq_hz();
            for k in 0..3 {
                // Rayleigh-Ritz: from above, monotone in the basis size.
                assert!(
                    f[k] <= last[k] + 1e-12 * f[k],
                    "{config} nb={nb} mode {}",
                    k + 1
                );
                assert!(
                    rel(f[k], reference[k]) > -1e-6,
                    "{config} nb={nb} mode {}",
                    k + 1
                );
                last[k] = f[k];
            }
        }
        let f = beam_model_modes(&spec, 3).expect("beam").freq_hz();
        for k in 0..3 {
            let e = rel(f[k], reference[k]);
            assert!(e.abs() < tol_default, "{config} mode {}: {e:e}", k + 1);
        }
    }
}

#[test]
fn lumped_flexibility_is_the_inverse_stiffness() {
    let spec = BladeSpec::new(BladeConfig::PztPatch, ParamSet::Calibrated).with_tip_mass_ratio(0.1);
    let mats = lumped_matrices(&spec, 9).expect("mats");
    let f = mats.flexibility.clone().expect("closed form");
    let err = (&mats.stiffness * &f - nalgebra::DMatrix::identity(9, 9)).amax();
    assert!(err < 1e-10, "{err}");
    // Both eigen paths agree.
    let (l1, x1) = eigen::generalized_eigen(&mats.stiffness, &mats.mass).expect("k");
    let (l2, x2) = eigen::eigen_from_flexibility(&f, &mats.mass).expect("f");
    for i in 0..9 {
        assert!(rel(l1[i], l2[i]).abs() < 1e-10, "{i}");
        let dot = (x1.column(i).transpose() * &mats.mass * x2.column(i))[(0, 0)];
        assert!((dot.abs() - 1.0).abs() < 1e-9, "{i} {dot}");
    }
}

#[test]
fn g_star_first_order_damping_matches_complex_eigenvalues() {
    // Exact complex eigenvalues lambda = omega^2 (1 + i eta) of M^-1 (K_re + i K_im) for the
    // lumped model versus the first-order values the model uses (omega^2 = real-part
    // eigenvalue, zeta = zeta_0 + eta / 2).
    let mut spec = BladeSpec::new(BladeConfig::MrFilled, ParamSet::Calibrated);
    spec.include_g_star = true;
    spec.damping_ratio = 0.0;
    let n = 30;
    let mats = lumped_matrices(&spec, n).expect("mats");
    let ki = mats.loss_stiffness.clone().expect("G* loss");
    let minv = mats.mass.clone().try_inverse().expect("inverse");
    let a = nalgebra::DMatrix::from_fn(n, n, |i, j| {
        nalgebra::Complex::new((&minv * &mats.stiffness)[(i, j)], (&minv * &ki)[(i, j)])
    });
    let mut lambda: Vec<nalgebra::Complex<f64>> = a
        .schur()
        .eigenvalues()
        .expect("complex Schur form is triangular")
        .iter()
        .copied()
        .collect();
    lambda.sort_by(|x, y| x.re.total_cmp(&y.re));
    let m = lumped_model(&spec, n, 1e5).expect("model");
    for k in 0..3 {
        let (w, z) = (m.omega_rad_s[k], m.zeta[k]);
        let exact_zeta = 0.5 * lambda[k].im / lambda[k].re;
        assert!(
            rel(w * w, lambda[k].re).abs() < 1e-3,
            "mode {}: {} {}",
            k + 1,
            w * w,
            lambda[k].re
        );
        assert!(
            rel(z, exact_zeta).abs() < 1e-2,
            "mode {}: {z} {exact_zeta}",
            k + 1
        );
    }
}

#[test]
fn shape_table_matches_direct_evaluation() {
    for m in [
        beam_model(
            &BladeSpec::new(BladeConfig::PztPatch, ParamSet::Calibrated),
            1000.0,
        )
        .expect("b"),
        lumped_model(&BladeSpec::default(), 7, 1e5).expect("l"),
    ] {
        let t = m.shape_table(33);
        assert_eq!(t.x_m.len(), 33);
        assert_eq!(t.x_m[32], m.length_m);
        let q: Vec<f64> = (0..m.n_modes()).map(|n| 1e-3 / (n + 1) as f64).collect();
        let w = t.deflection_m(&q);
        for (i, x) in t.x_m.iter().enumerate() {
            assert!((w[i] - m.deflection_m(*x, &q)).abs() < 1e-15);
        }
        assert!(w[0].abs() < 1e-15);
    }
}

#[test]
fn transfer_matrix_fixture() {
    // Exact frequencies of the piecewise-uniform blade by the transfer-matrix method (scipy),
    // sim-core/tests/fixtures/blade/make_fixtures.py.
    let text = include_str!("../../tests/fixtures/blade/transfer_matrix.json");
    let v: serde_json::Value = serde_json::from_str(text).expect("fixture");
    let cases = v["cases"].as_object().expect("cases");
    assert_eq!(cases.len(), 5);
    for (name, freqs) in cases {
        let reference: Vec<f64> = freqs
            .as_array()
            .expect("list")
            .iter()
            .map(|f| f.as_f64().expect("number"))
            .collect();
        let (config, ratio) = match name.as_str() {
            "mr-patch-tip-mass-0.12" => (BladeConfig::MrPatch, 0.12),
            other => (other.parse::<BladeConfig>().expect("config"), 0.0),
        };
        let spec = BladeSpec::new(config, ParamSet::Calibrated).with_tip_mass_ratio(ratio);
        let beam = beam_model_modes(&spec, 5).expect("beam").freq_hz();
        let lumped = lumped_model(&spec, 200, 1e5).expect("lumped").freq_hz();
        // Rayleigh-Ritz converges slowly across the PZT patch's stiffness step (see
        // ritz_converges_to_the_extrapolated_lumped_model) and, less so, with a tip mass.
        let tol_beam = if config == BladeConfig::PztPatch {
            1e-3
        } else if ratio > 0.0 {
            1e-5
        } else {
            1e-6
        };
        for n in 0..5 {
            let (eb, el) = (rel(beam[n], reference[n]), rel(lumped[n], reference[n]));
            eprintln!(
                "{name} mode {}: reference {:.4} beam {eb:+.1e} lumped(200) {el:+.1e}",
                n + 1,
                reference[n]
            );
            assert!(
                eb.abs() < tol_beam && eb > -1e-9,
                "{name} beam mode {}: {eb:e}",
                n + 1
            );
            assert!(
                el.abs() < 3e-4 && el < 0.0,
                "{name} lumped mode {}: {el:e}",
                n + 1
            );
        }
    }
}
