//! Tests of the blade models against closed forms, the thesis's Table 2.1 and each other.
#![allow(clippy::needless_range_loop)]

use super::cantilever::{beta_l, euler_bernoulli_freq_hz, tip_mass_beta_l};
use super::*;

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
    // "within about 1.5 %" (MODEL-NOTES 1): mode 3 is 1.52 % low.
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
    // MODEL-NOTES 1: the rectangle is too heavy for 87 mL to cause the measured drop.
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
    // Sanity check of the MODEL-NOTES claim with our own matrices: replacing the clamp spring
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
