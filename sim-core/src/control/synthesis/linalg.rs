//! Small linear-systems routines the synthesis needs: Lyapunov and Riccati solvers, H2 and Hinf
//! norms, frequency response, lower LFT, Tustin and ZOH discretisation.
//!
//! Thin wrappers over the shared toolkit in `control` (Riccati `care_g`, `lyap`, norms, `lft`,
//! `c2d`) with the synthesis's error type, plus what the toolkit lacks here: a balanced
//! realisation, spectral abscissa/radius and the u-first feedback used for evaluation.

use nalgebra::{Complex, DMatrix};

use super::SynthesisError;
use crate::control::StateSpace;

type C64 = Complex<f64>;

/// Block matrix from a grid of blocks; every row of blocks must have matching heights.
pub(crate) fn block(rows: &[&[&DMatrix<f64>]]) -> DMatrix<f64> {
    let nr: usize = rows.iter().map(|r| r[0].nrows()).sum();
    let nc: usize = rows[0].iter().map(|b| b.ncols()).sum();
    let mut m = DMatrix::zeros(nr, nc);
    let mut r0 = 0;
    for r in rows {
        let mut c0 = 0;
        for b in *r {
            m.view_mut((r0, c0), (b.nrows(), b.ncols())).copy_from(*b);
            c0 += b.ncols();
        }
        r0 += r[0].nrows();
    }
    m
}

/// `(M + M^T) / 2` (used by the LMI code, which is absent on wasm32).
#[cfg(not(target_arch = "wasm32"))]
pub(crate) fn sym(m: &DMatrix<f64>) -> DMatrix<f64> {
    (m + m.transpose()) * 0.5
}

/// Eigenvalues of a real square matrix.
pub fn eigenvalues(a: &DMatrix<f64>) -> Vec<C64> {
    if a.nrows() == 0 {
        return Vec::new();
    }
    a.clone().complex_eigenvalues().iter().copied().collect()
}

/// Largest real part of the eigenvalues (continuous stability margin; < 0 is stable).
pub fn spectral_abscissa(a: &DMatrix<f64>) -> f64 {
    eigenvalues(a)
        .iter()
        .map(|l| l.re)
        .fold(f64::NEG_INFINITY, f64::max)
}

/// Largest eigenvalue modulus (discrete stability: < 1 is stable).
pub fn spectral_radius(a: &DMatrix<f64>) -> f64 {
    eigenvalues(a).iter().map(|l| l.norm()).fold(0.0, f64::max)
}

/// Solves the continuous Lyapunov equation `A P + P A^T + W = 0` (the toolkit's `lyap`).
pub fn lyap(a: &DMatrix<f64>, w: &DMatrix<f64>) -> Result<DMatrix<f64>, SynthesisError> {
    Ok(crate::control::lyap(a, w)?)
}

/// H2 norm of a continuous stable system (the toolkit's `h2_norm`; infinite when `D != 0`).
pub fn h2_norm(sys: &StateSpace) -> Result<f64, SynthesisError> {
    if spectral_abscissa(&sys.a) >= 0.0 {
        return Err(SynthesisError::Unstable(
            "H2 norm of an unstable system".into(),
        ));
    }
    // A feedthrough at round-off level (the LMI's D_hat from its equality constraint) counts
    // as zero; a real one makes the H2 norm infinite.
    let tol = 1e-10 * (1.0 + sys.c.norm() + sys.b.norm());
    if sys.d.iter().all(|v| v.abs() <= tol) && sys.d.iter().any(|v| *v != 0.0) {
        let mut clean = sys.clone();
        clean.d.fill(0.0);
        return Ok(crate::control::h2_norm(&clean)?);
    }
    Ok(crate::control::h2_norm(sys)?)
}

/// Frequency response `C (jw I - A)^-1 B + D` at `w` rad/s.
pub fn freqresp(sys: &StateSpace, w_rad_s: f64) -> DMatrix<C64> {
    let n = sys.nstates();
    let mut m = DMatrix::<C64>::from_fn(n, n, |i, j| C64::new(-sys.a[(i, j)], 0.0));
    for i in 0..n {
        m[(i, i)] += C64::new(0.0, w_rad_s);
    }
    let b = sys.b.map(|v| C64::new(v, 0.0));
    let c = sys.c.map(|v| C64::new(v, 0.0));
    let d = sys.d.map(|v| C64::new(v, 0.0));
    match m.lu().solve(&b) {
        Some(x) => c * x + d,
        None => DMatrix::from_element(sys.noutputs(), sys.ninputs(), C64::new(f64::INFINITY, 0.0)),
    }
}

/// Hinf norm of a continuous stable system (the toolkit's `hinf_norm`, Bruinsma-Steinbuch).
pub fn hinf_norm(sys: &StateSpace) -> Result<f64, SynthesisError> {
    if spectral_abscissa(&sys.a) >= 0.0 {
        return Err(SynthesisError::Unstable(
            "Hinf norm of an unstable system".into(),
        ));
    }
    Ok(crate::control::hinf_norm(sys)?.0)
}

/// Stabilising solution of `A^T X + X A - X G X + Q = 0` (G, Q symmetric; G may be indefinite),
/// the toolkit's `care_g`. Errors when no stabilising solution exists.
pub fn care_g(
    a: &DMatrix<f64>,
    g: &DMatrix<f64>,
    q: &DMatrix<f64>,
) -> Result<DMatrix<f64>, SynthesisError> {
    Ok(crate::control::care_g(a, g, q)?.x)
}

/// Lower LFT of plant `P` (inputs `[w, u]`, outputs `[z, y]`, `nu` controls, `ny` measurements)
/// with controller `K` (`u = K y`): the toolkit's `StateSpace::lft`.
pub fn lft_lower(
    p: &StateSpace,
    k: &StateSpace,
    nu: usize,
    ny: usize,
) -> Result<StateSpace, SynthesisError> {
    if k.noutputs() != nu || k.ninputs() != ny {
        return Err(SynthesisError::IllPosed(format!(
            "controller is {}x{}, the plant has {nu} controls and {ny} measurements",
            k.noutputs(),
            k.ninputs()
        )));
    }
    Ok(p.lft(k)?)
}

/// Tustin (bilinear) discretisation (the toolkit's `c2d`).
pub fn tustin(sys: &StateSpace, dt: f64) -> Result<StateSpace, SynthesisError> {
    Ok(crate::control::c2d(
        sys,
        dt,
        crate::control::Method::Tustin,
    )?)
}

/// Zero-order-hold discretisation (the toolkit's `c2d`).
pub fn zoh(sys: &StateSpace, dt: f64) -> Result<StateSpace, SynthesisError> {
    Ok(crate::control::c2d(sys, dt, crate::control::Method::Zoh)?)
}

/// Closed loop of plant `G` (one input `u` first, then disturbances; output `y` first) with a
/// SISO controller `u = K y`; both continuous or both discrete with the same `dt`. Returns the
/// loop from the remaining inputs of `G` to all outputs of `G`.
pub(crate) fn feedback_u_first(
    g: &StateSpace,
    k: &StateSpace,
) -> Result<StateSpace, SynthesisError> {
    // Reorder to the LFT layout: inputs [w, u], outputs [z, y], with z = all outputs.
    let nw = g.ninputs() - 1;
    let b = block(&[&[
        &g.b.columns(1, nw).into_owned(),
        &g.b.columns(0, 1).into_owned(),
    ]]);
    let c = block(&[&[&g.c], &[&g.c.rows(0, 1).into_owned()]]);
    let dw = g.d.columns(1, nw).into_owned();
    let du = g.d.columns(0, 1).into_owned();
    let d = block(&[
        &[&dw, &du],
        &[&dw.rows(0, 1).into_owned(), &du.rows(0, 1).into_owned()],
    ]);
    let p = StateSpace::new(g.a.clone(), b, c, d, g.dt)?;
    lft_lower(&p, k, 1, 1)
}

/// Balanced realisation of a stable system (equal, diagonal controllability and observability
/// Gramians): a well-scaled state basis for the LMI and Riccati solvers. Falls back to the input
/// system when a Gramian is not positive definite.
pub fn balance(sys: &StateSpace) -> StateSpace {
    let attempt = || -> Option<StateSpace> {
        if spectral_abscissa(&sys.a) >= 0.0 {
            return None;
        }
        let wc = lyap(&sys.a, &(&sys.b * sys.b.transpose())).ok()?;
        let wo = lyap(&sys.a.transpose(), &(sys.c.transpose() * &sys.c)).ok()?;
        let lc = wc.cholesky()?.l();
        let lo = wo.cholesky()?.l();
        let svd = (lo.transpose() * &lc).svd(true, true);
        let (u, vt) = (svd.u?, svd.v_t?);
        let s = &svd.singular_values;
        if s.min() <= 0.0 {
            return None;
        }
        let sinv_half = DMatrix::from_diagonal(&s.map(|v| 1.0 / v.sqrt()));
        // x = T z, T = Lc V S^-1/2, T^-1 = S^-1/2 U^T Lo^T
        let t = &lc * vt.transpose() * &sinv_half;
        let ti = &sinv_half * u.transpose() * lo.transpose();
        StateSpace::new(
            &ti * &sys.a * &t,
            &ti * &sys.b,
            &sys.c * &t,
            sys.d.clone(),
            sys.dt,
        )
        .ok()
    };
    attempt().unwrap_or_else(|| sys.clone())
}
