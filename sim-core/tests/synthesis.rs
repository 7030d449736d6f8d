//! Synthesis on small problems with known answers: LMI vs Riccati (pure Hinf, pure H2), bounds
//! vs achieved norms, stability, error paths.

#![allow(clippy::unwrap_used)] // test helpers

use nalgebra::DMatrix;
use sim_core::lti::{StateSpace, spectral_abscissa};
use sim_core::synthesis::achieved_h2_norm as h2_norm;
use sim_core::synthesis::hinf_riccati::{h2_riccati, hinf_riccati};
use sim_core::synthesis::lmi::{LmiOptions, mixed_h2_hinf};

fn hinf_norm(sys: &StateSpace) -> Result<f64, sim_core::lti::ControlError> {
    sim_core::lti::hinf_norm(sys).map(|(n, _)| n)
}

fn lft_lower(
    p: &StateSpace,
    k: &StateSpace,
    _nu: usize,
    _ny: usize,
) -> Result<StateSpace, sim_core::lti::ControlError> {
    p.lft(k)
}
use sim_core::synthesis::{
    GeneralizedPlant, SynthesisError, WeightFilter, build_generalized, weight_ss,
};

/// A 2-mode lightly damped plant (modes at 1 and 3 rad/s, 2 % damping), states (w q, q').
fn two_mode() -> StateSpace {
    let (w1, w2, z) = (1.0, 3.0, 0.02);
    let a = DMatrix::from_row_slice(
        4,
        4,
        &[
            0.0,
            w1,
            0.0,
            0.0,
            -w1,
            -2.0 * z * w1,
            0.0,
            0.0,
            0.0,
            0.0,
            0.0,
            w2,
            0.0,
            0.0,
            -w2,
            -2.0 * z * w2,
        ],
    );
    let b = DMatrix::from_row_slice(4, 1, &[0.0, 1.0, 0.0, 0.8]);
    let c = DMatrix::from_row_slice(1, 4, &[1.0 / w1, 0.0, -0.5 / w2, 0.0]);
    StateSpace::new(a, b, c, DMatrix::zeros(1, 1), None).unwrap()
}

fn design1(alpha: f64, beta: f64) -> GeneralizedPlant {
    let p = two_mode();
    let w1 = weight_ss(
        &WeightFilter::Modal {
            gain: 0.3,
            zeta_num: 0.5,
            zeta_den: 0.1,
            omega_num_rad_s: None,
            omega_den_rad_s: None,
            rolloff_rad_s: None,
            cover_margin: None,
        },
        3.0,
        8.0,
    )
    .unwrap();
    let w2 = w1.clone();
    let we = weight_ss(
        &WeightFilter::LowPass {
            gain: 2.0,
            sigma: 4.0,
            omega_rad_s: 4.0,
        },
        3.0,
        8.0,
    )
    .unwrap();
    build_generalized(1, &p, &w1, &w2, &we, 0.1, alpha, beta).unwrap()
}

#[test]
fn lmi_pure_hinf_matches_riccati_optimum() {
    let g = design1(1.0, 0.0);
    let ric = hinf_riccati(&g, 1e-5, 0.0).unwrap();
    let lmi = mixed_h2_hinf(
        &g,
        &LmiOptions {
            backoff: 0.01,
            ..Default::default()
        },
    )
    .unwrap();
    let gamma_lmi_opt = lmi.objective.sqrt();
    eprintln!(
        "riccati gamma_opt {} lmi {} bound {}",
        ric.gamma_opt, gamma_lmi_opt, lmi.gamma_bound
    );
    assert!((gamma_lmi_opt - ric.gamma_opt).abs() < 0.01 * ric.gamma_opt);
    // achieved <= bound, both controllers
    let cl = lft_lower(&g.hinf_plant().unwrap(), &lmi.controller, 1, 1).unwrap();
    assert!(spectral_abscissa(&cl.a) < 0.0);
    let achieved = hinf_norm(&cl).unwrap();
    eprintln!("lmi achieved {achieved}");
    assert!(achieved <= lmi.gamma_bound * 1.001);
    assert!(achieved >= ric.gamma_opt * 0.999);
    let clr = lft_lower(&g.hinf_plant().unwrap(), &ric.controller, 1, 1).unwrap();
    let achieved_r = hinf_norm(&clr).unwrap();
    eprintln!("riccati achieved {achieved_r} gamma {}", ric.gamma);
    assert!(achieved_r <= ric.gamma * 1.001);
}

#[test]
fn lmi_pure_h2_matches_h2_optimal_controller() {
    // H2 channel z2 = [We y; 0.3 u] (a standard LQG cost: Design-1's H2 channel alone, W2 u,
    // has the trivial optimum K = 0).
    let mut g = design1(0.0, 1.0);
    let n = g.n();
    let mut c2 = DMatrix::zeros(2, n);
    c2.row_mut(0).copy_from(&g.c1.row(1));
    g.c2 = c2;
    g.d21 = DMatrix::zeros(2, 2);
    g.d22 = DMatrix::from_row_slice(2, 1, &[0.0, 0.3]);
    let k2 = h2_riccati(&g).unwrap();
    let cl = lft_lower(&g.h2_plant().unwrap(), &k2, 1, 1).unwrap();
    let h2_opt = h2_norm(&cl).unwrap();
    let lmi = mixed_h2_hinf(
        &g,
        &LmiOptions {
            backoff: 0.01,
            ..Default::default()
        },
    )
    .unwrap();
    let cll = lft_lower(&g.h2_plant().unwrap(), &lmi.controller, 1, 1).unwrap();
    let achieved = h2_norm(&cll).unwrap();
    eprintln!(
        "h2 opt {h2_opt} lmi opt {} bound {} achieved {achieved}",
        lmi.objective.sqrt(),
        lmi.h2_bound
    );
    assert!((lmi.objective.sqrt() - h2_opt).abs() < 0.01 * h2_opt);
    assert!(achieved <= lmi.h2_bound * 1.001);
    assert!(achieved >= h2_opt * 0.999);
}

#[test]
fn mixed_design_meets_both_bounds() {
    let g = design1(1.0, 1.0);
    let lmi = mixed_h2_hinf(&g, &LmiOptions::default()).unwrap();
    let cli = lft_lower(&g.hinf_plant().unwrap(), &lmi.controller, 1, 1).unwrap();
    let cl2 = lft_lower(&g.h2_plant().unwrap(), &lmi.controller, 1, 1).unwrap();
    let hinf = hinf_norm(&cli).unwrap();
    let h2 = h2_norm(&cl2).unwrap();
    eprintln!(
        "mixed: gamma {} >= {hinf}, nu {} >= {h2}, cond {}",
        lmi.gamma_bound, lmi.h2_bound, lmi.cond_i_minus_xy
    );
    assert!(hinf <= lmi.gamma_bound * 1.001);
    assert!(h2 <= lmi.h2_bound * 1.001);
    assert!(lmi.objective <= (lmi.gamma_bound.powi(2) + lmi.h2_bound.powi(2)) * 1.0001);
}

#[test]
fn unstabilisable_plant_is_a_clear_error() {
    // An unstable mode that u cannot reach: no controller exists.
    let mut g = design1(1.0, 1.0);
    g.a[(0, 0)] = 0.5; // destabilise mode 1 ...
    g.a[(0, 1)] = 0.0;
    g.a[(1, 0)] = 0.0;
    g.b2[(0, 0)] = 0.0; // ... and cut it off from u
    g.b2[(1, 0)] = 0.0;
    let e = mixed_h2_hinf(&g, &LmiOptions::default()).unwrap_err();
    eprintln!("{e}");
    assert!(matches!(
        e,
        SynthesisError::Infeasible(_) | SynthesisError::Solver(_) | SynthesisError::Numerical(_)
    ));
    let e2 = hinf_riccati(&g, 1e-3, 0.0).unwrap_err();
    eprintln!("{e2}");
}
