//! Equivalent-beam model (thesis section 2.1): exact cantilever modes for a uniform blade, and
//! an assumed-modes Rayleigh-Ritz solution on the exact cantilever modes when patches, a point
//! mass, point springs or the G* term make the blade non-uniform.
//!
//! Rayleigh-Ritz: w(x) = sum_j a_j phi_j(x), phi_j the cantilever modes of the uniform base
//! (mass-normalised with the base mass per length mu0). Then
//! M = I + int dmu phi phi^T + sum_p m_p phi(x_p) phi(x_p)^T,
//! K = diag(omega_j^2) + int dEI phi'' phi''^T + sum_s k_s phi(x_s) phi(x_s)^T + int T phi' phi'^T,
//! and K a = lambda M a. The basis is complete for the clamped-free problem, so the
//! eigenvalues converge from above as the basis grows (the free-end shear of a tip mass is
//! reached in the limit; see the tip-mass test for the rate). The basis holds 40 modes more
//! than the requested ones, at least 60.

use nalgebra::DMatrix;

use super::cantilever::{CantileverMode, gauss_points};
use super::eigen::generalized_eigen;
use super::modal::{ModalModel, ModelKind, Shapes};
use super::spec::{BladeSpec, Segment, Structure};
use super::{BladeError, MAX_FREQ_HZ};
use crate::validate::check_range;

/// Smallest Rayleigh-Ritz basis.
const MIN_BASIS: usize = 60;
/// Basis modes beyond the requested ones.
const EXTRA_BASIS: usize = 40;

/// Equivalent-beam model with every mode below `max_freq_hz` (full order: 1000 Hz, section
/// 2.1.1; reduced order: `.truncate(2)`, eq 2.26).
pub fn beam_model(spec: &BladeSpec, max_freq_hz: f64) -> Result<ModalModel, BladeError> {
    check_range("max_freq_hz", max_freq_hz, 0.1, MAX_FREQ_HZ, "Hz")?;
    build(spec, Target::BelowHz(max_freq_hz), None)
}

/// Equivalent-beam model with the first `n_modes` modes.
pub fn beam_model_modes(spec: &BladeSpec, n_modes: usize) -> Result<ModalModel, BladeError> {
    check_range("modes", n_modes as f64, 1.0, 100.0, "")?;
    build(spec, Target::Count(n_modes), None)
}

/// Equivalent-beam model with the first `n_modes` modes from a Rayleigh-Ritz basis of exactly
/// `n_basis` cantilever modes (for convergence studies).
pub fn beam_model_with_basis(
    spec: &BladeSpec,
    n_modes: usize,
    n_basis: usize,
) -> Result<ModalModel, BladeError> {
    check_range("modes", n_modes as f64, 1.0, 100.0, "")?;
    check_range("n_basis", n_basis as f64, n_modes as f64, 400.0, "")?;
    build(spec, Target::Count(n_modes), Some(n_basis))
}

#[derive(Debug, Clone, Copy)]
enum Target {
    BelowHz(f64),
    Count(usize),
}

fn build(
    spec: &BladeSpec,
    target: Target,
    n_basis: Option<usize>,
) -> Result<ModalModel, BladeError> {
    spec.validate()?;
    let s = spec.structure();
    let (l, mu0, ei0) = (
        s.length_m,
        s.base_mass_per_length_kg_m,
        s.base_bending_stiffness_n_m2,
    );
    let base_omega = |j: usize| {
        let bl = super::cantilever::beta_l(j);
        bl * bl / (l * l) * (ei0 / mu0).sqrt()
    };
    let two_pi = 2.0 * std::f64::consts::PI;
    // Number of base modes that certainly covers the target.
    let n_req = match target {
        Target::Count(n) => n,
        Target::BelowHz(f) => {
            (1..)
                .take_while(|&j| base_omega(j) < two_pi * f * 1.5)
                .count()
                + 1
        }
    };
    let nb = if s.is_uniform() {
        n_req
    } else {
        n_basis.unwrap_or((n_req + EXTRA_BASIS).max(MIN_BASIS))
    };
    let basis: Vec<CantileverMode> = (1..=nb).map(|j| CantileverMode::new(j, l)).collect();
    let scale = 1.0 / (mu0 * l).sqrt();
    let (lambda, coeffs, k_loss) = if s.is_uniform() {
        let lambda: Vec<f64> = (1..=nb).map(|j| base_omega(j).powi(2)).collect();
        (lambda, DMatrix::identity(nb, nb), None)
    } else {
        let (m, k, k_im) = assemble(&s, &basis, scale, &base_omega);
        let (lambda, x) = generalized_eigen(&k, &m)?;
        (lambda, x, k_im)
    };
    if lambda[0] <= 0.0 {
        return Err(BladeError::Unstable {
            eigenvalue_rad2_s2: lambda[0],
        });
    }
    let omega: Vec<f64> = lambda.iter().map(|v| v.sqrt()).collect();
    let n_keep = match target {
        Target::Count(n) => n.min(nb),
        Target::BelowHz(f) => omega.iter().take_while(|w| **w < two_pi * f).count(),
    };
    if n_keep == 0 {
        return Err(BladeError::NoModes {
            max_freq_hz: match target {
                Target::BelowHz(f) => f,
                Target::Count(_) => 0.0,
            },
            first_hz: omega[0] / two_pi,
        });
    }
    let mut coeffs = coeffs.columns(0, n_keep).into_owned();
    // Tip value positive.
    for n in 0..n_keep {
        let tip: f64 = basis
            .iter()
            .enumerate()
            .map(|(j, b)| coeffs[(j, n)] * b.value(l))
            .sum();
        if tip < 0.0 {
            coeffs.column_mut(n).neg_mut();
        }
    }
    let mut zeta = Vec::with_capacity(n_keep);
    for (n, &w) in omega.iter().enumerate().take(n_keep) {
        let mut z = spec.zeta(n, w);
        if let Some(ki) = &k_loss {
            // Imaginary stiffness of G*: modal loss factor eta_n = a^T K_im a / omega_n^2
            // (first-order perturbation of the complex eigenvalue omega_n^2 (1 + i eta_n));
            // equivalent viscous damping at resonance zeta = eta / 2.
            let a = coeffs.column(n);
            z += 0.5 * (a.transpose() * ki * a)[(0, 0)] / (w * w);
        }
        zeta.push(z);
    }
    Ok(ModalModel {
        length_m: l,
        omega_rad_s: omega[..n_keep].to_vec(),
        zeta,
        blade_mass_kg: s.total_mass_kg(),
        kind: ModelKind::Beam,
        config: spec.config,
        params: spec.params,
        shapes: Shapes::Ritz {
            basis,
            scale,
            coeffs,
        },
        structure: s,
    })
}

/// Rayleigh-Ritz mass, stiffness and imaginary (G* loss) stiffness matrices.
fn assemble(
    s: &Structure,
    basis: &[CantileverMode],
    scale: f64,
    base_omega: &dyn Fn(usize) -> f64,
) -> (DMatrix<f64>, DMatrix<f64>, Option<DMatrix<f64>>) {
    let nb = basis.len();
    let mut m = DMatrix::identity(nb, nb);
    let mut k = DMatrix::from_diagonal(&nalgebra::DVector::from_fn(nb, |j, _| {
        base_omega(j + 1).powi(2)
    }));
    let beta_max = basis.last().map_or(1.0, |b| b.beta_per_m);
    let eval_all = |x: f64| -> Vec<[f64; 4]> {
        basis
            .iter()
            .map(|b| {
                let e = b.eval(x);
                [e[0] * scale, e[1] * scale, e[2] * scale, e[3] * scale]
            })
            .collect()
    };
    // Adds w * v[deriv] v[deriv]^T over a segment.
    let add_segment = |target: &mut DMatrix<f64>, seg: &Segment, deriv: usize, value: f64| {
        let (a, b) = (seg.start_m, seg.end_m);
        let pieces = 2 + (2.0 * beta_max * (b - a) / std::f64::consts::PI).ceil() as usize;
        for (x, wt) in gauss_points(a, b, pieces) {
            let e = eval_all(x);
            for i in 0..nb {
                let vi = wt * value * e[i][deriv];
                for j in 0..nb {
                    target[(i, j)] += vi * e[j][deriv];
                }
            }
        }
    };
    for seg in &s.mass_segments {
        add_segment(&mut m, seg, 0, seg.value.0);
    }
    for seg in &s.stiffness_segments {
        add_segment(&mut k, seg, 2, seg.value.0);
    }
    let mut k_im = None;
    for seg in &s.tension_segments {
        add_segment(&mut k, seg, 1, seg.value.0);
        let ki = k_im.get_or_insert_with(|| DMatrix::zeros(nb, nb));
        add_segment(ki, seg, 1, seg.value.1);
    }
    for &(x, mass) in &s.point_masses {
        let e = eval_all(x);
        for i in 0..nb {
            for j in 0..nb {
                m[(i, j)] += mass * e[i][0] * e[j][0];
            }
        }
    }
    for &(x, stiff) in &s.springs {
        let e = eval_all(x);
        for i in 0..nb {
            for j in 0..nb {
                k[(i, j)] += stiff * e[i][0] * e[j][0];
            }
        }
    }
    (m, k, k_im)
}
