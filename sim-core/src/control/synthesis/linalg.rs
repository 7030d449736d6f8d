//! Small linear-systems routines the synthesis needs: Lyapunov and Riccati solvers, H2 and Hinf
//! norms, frequency response, lower LFT, Tustin and ZOH discretisation.
//!
//! Hand-written here because nalgebra offers no ordered Schur form or Riccati solver (see
//! `MODEL-NOTES.md` section 5) and the shared toolkit in `control` was not available when the
//! synthesis was written; these serve as the synthesis's own independent checks.
//! Riccati equations use the matrix-sign-function method (Newton iteration with determinant
//! scaling), which works with indefinite quadratic terms (Hinf).

use nalgebra::{Complex, DMatrix, DVector};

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

/// `(M + M^T) / 2`.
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

/// Solves the continuous Lyapunov equation `A P + P A^T + W = 0` (Kronecker form; fine for the
/// small closed loops of the synthesis, n <= 40).
pub fn lyap(a: &DMatrix<f64>, w: &DMatrix<f64>) -> Result<DMatrix<f64>, SynthesisError> {
    let n = a.nrows();
    let eye = DMatrix::<f64>::identity(n, n);
    let k = eye.kronecker(a) + a.kronecker(&eye);
    let rhs = DVector::from_iterator(n * n, w.iter().map(|v| -v));
    let sol = k
        .lu()
        .solve(&rhs)
        .ok_or_else(|| SynthesisError::Numerical("Lyapunov equation is singular".into()))?;
    Ok(sym(&DMatrix::from_column_slice(n, n, sol.as_slice())))
}

/// H2 norm of a continuous stable system (infinite when `D != 0`).
pub fn h2_norm(sys: &StateSpace) -> Result<f64, SynthesisError> {
    if spectral_abscissa(&sys.a) >= 0.0 {
        return Err(SynthesisError::Unstable(
            "H2 norm of an unstable system".into(),
        ));
    }
    if sys.d.iter().any(|v| v.abs() > 1e-12 * (1.0 + sys.c.norm())) {
        return Ok(f64::INFINITY);
    }
    let p = lyap(&sys.a, &(&sys.b * sys.b.transpose()))?;
    let t = (&sys.c * p * sys.c.transpose()).trace();
    Ok(t.max(0.0).sqrt())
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

/// Largest singular value of a complex matrix.
fn sigma_max(m: &DMatrix<C64>) -> f64 {
    if m.iter().any(|v| !v.re.is_finite() || !v.im.is_finite()) {
        return f64::INFINITY;
    }
    m.clone()
        .singular_values()
        .iter()
        .copied()
        .fold(0.0, f64::max)
}

/// Hinf norm of a continuous stable system: frequency-grid lower bound, then the
/// Bruinsma-Steinbuch iteration on the Hamiltonian's imaginary-axis eigenvalues.
pub fn hinf_norm(sys: &StateSpace) -> Result<f64, SynthesisError> {
    if spectral_abscissa(&sys.a) >= 0.0 {
        return Err(SynthesisError::Unstable(
            "Hinf norm of an unstable system".into(),
        ));
    }
    // Grid: log-spaced, plus the pole frequencies (peaks of lightly damped modes).
    let poles = eigenvalues(&sys.a);
    let wmax = poles.iter().map(|p| p.norm()).fold(1.0, f64::max) * 10.0;
    let wmin = poles
        .iter()
        .map(|p| p.norm())
        .filter(|v| *v > 0.0)
        .fold(wmax, f64::min)
        / 10.0;
    let mut grid: Vec<f64> = (0..400)
        .map(|k| wmin * (wmax / wmin).powf(k as f64 / 399.0))
        .collect();
    grid.push(0.0);
    for p in &poles {
        if p.im.abs() > 0.0 {
            let wd = p.im.abs();
            grid.push(wd);
            grid.push((wd * wd - p.re * p.re).max(0.0).sqrt());
        }
    }
    let mut best = sigma_max(&sys.d.map(|v| C64::new(v, 0.0)));
    for w in grid {
        best = best.max(sigma_max(&freqresp(sys, w)));
    }
    if !best.is_finite() {
        return Err(SynthesisError::Numerical(
            "non-finite frequency response".into(),
        ));
    }
    // Bruinsma-Steinbuch refinement.
    let n = sys.nstates();
    let mut lb = best;
    for _ in 0..30 {
        let gamma = lb * (1.0 + 2e-6);
        let dtd = sys.d.transpose() * &sys.d;
        let r = DMatrix::<f64>::identity(dtd.nrows(), dtd.ncols()) * (gamma * gamma) - &dtd;
        let Some(ri) = r.clone().try_inverse() else {
            break;
        };
        let s = DMatrix::<f64>::identity(sys.noutputs(), sys.noutputs()) * (gamma * gamma)
            - &sys.d * sys.d.transpose();
        let Some(si) = s.try_inverse() else { break };
        let a11 = &sys.a + &sys.b * &ri * sys.d.transpose() * &sys.c;
        let a12 = &sys.b * &ri * sys.b.transpose() * gamma;
        let a21 = -(sys.c.transpose() * &si * &sys.c) * gamma;
        let a22 = -a11.transpose();
        let h = block(&[&[&a11, &a12], &[&a21, &a22]]);
        let ev = eigenvalues(&h);
        let scale = ev.iter().map(|l| l.norm()).fold(1.0, f64::max);
        let mut ws: Vec<f64> = ev
            .iter()
            .filter(|l| l.re.abs() < 1e-7 * scale && l.im >= 0.0)
            .map(|l| l.im)
            .collect();
        if ws.is_empty() || n == 0 {
            break;
        }
        ws.sort_by(f64::total_cmp);
        let mut improved = lb;
        if ws.len() == 1 {
            improved = improved.max(sigma_max(&freqresp(sys, ws[0])));
        }
        for pair in ws.windows(2) {
            let mid = 0.5 * (pair[0] + pair[1]);
            improved = improved.max(sigma_max(&freqresp(sys, mid)));
        }
        if improved <= lb * (1.0 + 1e-6) {
            break;
        }
        lb = improved;
    }
    Ok(lb)
}

/// Matrix sign function by scaled Newton iteration.
fn sign_function(h: &DMatrix<f64>) -> Result<DMatrix<f64>, SynthesisError> {
    let n = h.nrows();
    let mut z = h.clone();
    for _ in 0..100 {
        let lu = z.clone().lu();
        let det = lu.determinant();
        let zi = lu.try_inverse().ok_or_else(|| {
            SynthesisError::Numerical(
                "Hamiltonian has eigenvalues on the imaginary axis (sign iteration singular)"
                    .into(),
            )
        })?;
        let c = if det.is_finite() && det != 0.0 {
            det.abs().powf(-1.0 / n as f64)
        } else {
            1.0
        };
        let next = (&z * c + zi / c) * 0.5;
        let diff = (&next - &z).norm() / next.norm().max(1e-300);
        z = next;
        if diff < 1e-13 {
            return Ok(z);
        }
    }
    if z.iter().all(|v| v.is_finite()) {
        Ok(z)
    } else {
        Err(SynthesisError::Numerical("sign iteration diverged".into()))
    }
}

/// Stabilising solution of `A^T X + X A - X G X + Q = 0` (G, Q symmetric; G may be indefinite).
/// Errors when the Hamiltonian has imaginary-axis eigenvalues or no stabilising solution exists.
pub fn care_g(
    a: &DMatrix<f64>,
    g: &DMatrix<f64>,
    q: &DMatrix<f64>,
) -> Result<DMatrix<f64>, SynthesisError> {
    let n = a.nrows();
    let h = block(&[&[a, &(-g)], &[&(-q), &(-a.transpose())]]);
    let w = sign_function(&h)?;
    let eye = DMatrix::<f64>::identity(n, n);
    let w11 = w.view((0, 0), (n, n)).into_owned();
    let w12 = w.view((0, n), (n, n)).into_owned();
    let w21 = w.view((n, 0), (n, n)).into_owned();
    let w22 = w.view((n, n), (n, n)).into_owned();
    let lhs = block(&[&[&w12], &[&(w22 + &eye)]]);
    let rhs = -block(&[&[&(w11 + &eye)], &[&w21]]);
    let x = lhs
        .svd(true, true)
        .solve(&rhs, 1e-14)
        .map_err(|e| SynthesisError::Numerical(format!("Riccati least squares: {e}")))?;
    let mut x = sym(&x);
    if x.iter().any(|v| !v.is_finite()) {
        return Err(SynthesisError::Numerical(
            "Riccati solution not finite".into(),
        ));
    }
    // Newton (Kleinman) refinement: (A - G X)^T X+ + X+ (A - G X) + Q + X G X = 0.
    let resid = |x: &DMatrix<f64>| (a.transpose() * x + x * a - x * g * x + q).norm();
    let mut r0 = resid(&x);
    for _ in 0..6 {
        let acl = a - g * &x;
        if spectral_abscissa(&acl) >= 0.0 {
            break;
        }
        let Ok(xn) = lyap(&acl.transpose(), &(q + &x * g * &x)) else {
            break;
        };
        let r1 = resid(&xn);
        if r1.is_nan() || r1 >= r0 {
            break;
        }
        x = xn;
        r0 = r1;
    }
    let acl = a - g * &x;
    if spectral_abscissa(&acl) >= 0.0 {
        return Err(SynthesisError::Numerical(
            "Riccati equation has no stabilising solution".into(),
        ));
    }
    let res = a.transpose() * &x + &x * a - &x * g * &x + q;
    let scale = (a.transpose() * &x).norm() + q.norm() + (&x * g * &x).norm() + 1e-300;
    if res.norm() > 1e-6 * scale {
        return Err(SynthesisError::Numerical(format!(
            "Riccati residual {:.2e} too large",
            res.norm() / scale
        )));
    }
    Ok(x)
}

/// Lower LFT of plant `P` (inputs `[w, u]`, outputs `[z, y]`, `nu` controls, `ny` measurements)
/// with controller `K` (`u = K y`). Errors when `I - D22 Dk` is singular.
pub fn lft_lower(
    p: &StateSpace,
    k: &StateSpace,
    nu: usize,
    ny: usize,
) -> Result<StateSpace, SynthesisError> {
    let nw = p.ninputs() - nu;
    let nz = p.noutputs() - ny;
    let b1 = p.b.columns(0, nw).into_owned();
    let b2 = p.b.columns(nw, nu).into_owned();
    let c1 = p.c.rows(0, nz).into_owned();
    let c2 = p.c.rows(nz, ny).into_owned();
    let d11 = p.d.view((0, 0), (nz, nw)).into_owned();
    let d12 = p.d.view((0, nw), (nz, nu)).into_owned();
    let d21 = p.d.view((nz, 0), (ny, nw)).into_owned();
    let d22 = p.d.view((nz, nw), (ny, nu)).into_owned();
    // u = Ck xk + Dk y, y = C2 x + D21 w + D22 u  =>  (I - Dk D22) u = Ck xk + Dk C2 x + Dk D21 w
    let m = DMatrix::<f64>::identity(nu, nu) - &k.d * &d22;
    let mi = m
        .try_inverse()
        .ok_or_else(|| SynthesisError::IllPosed("I - Dk D22 is singular".into()))?;
    // u = Ux x + Uk xk + Uw w
    let ux = &mi * &k.d * &c2;
    let uk = &mi * &k.c;
    let uw = &mi * &k.d * &d21;
    // y = C2 x + D21 w + D22 u
    let yx = &c2 + &d22 * &ux;
    let yk = &d22 * &uk;
    let yw = &d21 + &d22 * &uw;
    let a = block(&[
        &[&(&p.a + &b2 * &ux), &(&b2 * &uk)],
        &[&(&k.b * &yx), &(&k.a + &k.b * &yk)],
    ]);
    let b = block(&[&[&(&b1 + &b2 * &uw)], &[&(&k.b * &yw)]]);
    let c = block(&[&[&(&c1 + &d12 * &ux), &(&d12 * &uk)]]);
    let d = &d11 + &d12 * &uw;
    StateSpace::new(a, b, c, d, p.dt).map_err(SynthesisError::from)
}

/// Tustin (bilinear) discretisation; maps the open left half plane into the unit disc.
pub fn tustin(sys: &StateSpace, dt: f64) -> Result<StateSpace, SynthesisError> {
    let n = sys.nstates();
    let eye = DMatrix::<f64>::identity(n, n);
    let m = &eye - &sys.a * (dt / 2.0);
    let mi = m
        .try_inverse()
        .ok_or_else(|| SynthesisError::Numerical("Tustin: I - A dt/2 singular".into()))?;
    let ad = &mi * (&eye + &sys.a * (dt / 2.0));
    let bd = &mi * &sys.b * dt;
    let cd = &sys.c * &mi;
    let dd = &sys.d + &sys.c * &mi * &sys.b * (dt / 2.0);
    StateSpace::new(ad, bd, cd, dd, Some(dt)).map_err(SynthesisError::from)
}

/// Zero-order-hold discretisation via the matrix exponential of `[[A, B], [0, 0]] dt`.
pub fn zoh(sys: &StateSpace, dt: f64) -> Result<StateSpace, SynthesisError> {
    let n = sys.nstates();
    let m = sys.ninputs();
    let mut aug = DMatrix::<f64>::zeros(n + m, n + m);
    aug.view_mut((0, 0), (n, n)).copy_from(&(&sys.a * dt));
    aug.view_mut((0, n), (n, m)).copy_from(&(&sys.b * dt));
    let e = aug.exp();
    let ad = e.view((0, 0), (n, n)).into_owned();
    let bd = e.view((0, n), (n, m)).into_owned();
    StateSpace::new(ad, bd, sys.c.clone(), sys.d.clone(), Some(dt)).map_err(SynthesisError::from)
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
