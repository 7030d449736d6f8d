//! Algebraic Riccati equations (python-control `care`, `dare`), also for an indefinite `R`.
//!
//! # Methods
//! - **CARE** (`care`, `care_g`): the equation is brought to `A'X + XA - X G X + Q = 0`. The
//!   state is balanced by a diagonal power-of-two scaling of `A` (Parlett-Reinsch) and `Q`, `G`
//!   are scaled to equal norm (this maps `x` to the well-scaled `(omega q, q_dot)`-like
//!   coordinates on lightly damped modal plants in physical units). The matrix sign function of
//!   the Hamiltonian `H = [[A, -G], [-Q, -A']]` is computed by Newton's iteration
//!   `Z <- (Z/c + c Z^-1) / 2` with determinant scaling `c = |det Z|^(1/2n)` (Byers 1987,
//!   Higham, *Functions of Matrices*, ch. 5). The stable invariant subspace is the null space of
//!   `sign(H) + I`; `X` is the least-squares (QR) solution of
//!   `[W12; W22 + I] X = -[W11 + I; W21]`, symmetrised, then polished by Newton-Kleinman steps
//!   (one Lyapunov solve each, see [`super::lyap`]) while the residual decreases. No ordered
//!   Schur form is needed (nalgebra has none). Works for any symmetric `G` (so for an
//!   indefinite `R`, as Hinf synthesis needs).
//! - **DARE** (`dare`): the structure-preserving doubling algorithm (SDA; Chu, Fan, Lin 2005)
//!   on `A`, `G = B R^-1 B'`, `H = Q` (cross term `S` eliminated first), which converges
//!   quadratically to the stabilising solution whenever the symplectic pencil has no
//!   eigenvalue on the unit circle; then Newton (defect-correction) steps with [`super::dlyap`].
//!
//! Every result is checked: `X` finite, the closed loop strictly stable, and the relative
//! residual (Frobenius norm of the equation divided by the sum of the norms of its terms)
//! below `1e-8`; otherwise [`ControlError::NoStabilizingSolution`].

use nalgebra::{Complex, DMatrix};

use super::ControlError;
use super::linalg::{
    balance, check_shape, check_square, eigenvalues, inverse, scale_similarity, symmetrize,
};
use super::lyapunov::{dlyap, lyap};

/// The stabilising solution of an algebraic Riccati equation.
#[derive(Debug, Clone, PartialEq)]
pub struct RiccatiSolution {
    /// The stabilising solution `X` (symmetric), python-control's `X` (or `S` of `lqr`).
    pub x: DMatrix<f64>,
    /// The gain, python-control's `G` (or `K` of `lqr`): `R^-1 (B'X + S')` (CARE) or
    /// `(B'XB + R)^-1 (B'XA + S')` (DARE); an empty `0 x n` matrix for [`care_g`].
    pub gain: DMatrix<f64>,
    /// Closed-loop eigenvalues, python-control's `L` (or `E` of `lqr`): of `A - B gain`
    /// (`A - G X` for [`care_g`]).
    pub poles: Vec<Complex<f64>>,
    /// Relative residual: Frobenius norm of the equation's left side divided by the sum of
    /// the Frobenius norms of its terms.
    pub residual: f64,
}

/// Largest relative residual accepted as a solution.
const MAX_RESIDUAL: f64 = 1e-8;

fn check_sizes(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    q: &DMatrix<f64>,
    r: &DMatrix<f64>,
    s: Option<&DMatrix<f64>>,
) -> Result<(usize, usize), ControlError> {
    let n = a.nrows();
    check_square("A", a, n)?;
    if b.nrows() != n {
        return Err(ControlError::Dimension(format!(
            "B has {} rows, A has {n}",
            b.nrows()
        )));
    }
    let m = b.ncols();
    check_shape("B", b, n, m)?;
    check_square("Q", q, n)?;
    check_square("R", r, m)?;
    if let Some(s) = s {
        check_shape("S", s, n, m)?;
    }
    if n == 0 {
        return Err(ControlError::Dimension("the system has no states".into()));
    }
    Ok((n, m))
}

/// A Riccati problem with its cross term eliminated (shared by [`care`] and [`dare`]).
struct Reduced {
    /// `R^-1`.
    rinv: DMatrix<f64>,
    /// The cross term `S` (zeros when not given).
    s0: DMatrix<f64>,
    /// `A_s = A - B R^-1 S'`.
    a_s: DMatrix<f64>,
    /// `Q_s = Q - S R^-1 S'` (symmetrised).
    q_s: DMatrix<f64>,
    /// `G = B R^-1 B'` (symmetrised).
    g: DMatrix<f64>,
}

/// Checks the sizes, inverts `R` (`r_name` names it in the error) and eliminates the cross
/// term: the equation in `(A_s, G, Q_s)` has no `S`.
fn eliminate_cross_term(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    q: &DMatrix<f64>,
    r: &DMatrix<f64>,
    s: Option<&DMatrix<f64>>,
    r_name: &str,
) -> Result<Reduced, ControlError> {
    let (n, m) = check_sizes(a, b, q, r, s)?;
    let rinv = inverse(r, r_name)?;
    let s0 = s.cloned().unwrap_or_else(|| DMatrix::zeros(n, m));
    let a_s = a - b * &rinv * s0.transpose();
    let q_s = symmetrize(&(q - &s0 * &rinv * s0.transpose()));
    let g = symmetrize(&(b * &rinv * b.transpose()));
    Ok(Reduced {
        rinv,
        s0,
        a_s,
        q_s,
        g,
    })
}

/// Continuous algebraic Riccati equation (python-control `care(A, B, Q, R, S)`):
/// `A'X + XA - (XB + S) R^-1 (B'X + S') + Q = 0`, stabilising solution (`A - B gain` stable),
/// `gain = R^-1 (B'X + S')`. `R` must be symmetric and nonsingular, possibly indefinite.
pub fn care(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    q: &DMatrix<f64>,
    r: &DMatrix<f64>,
    s: Option<&DMatrix<f64>>,
) -> Result<RiccatiSolution, ControlError> {
    let Reduced {
        rinv,
        s0,
        a_s,
        q_s,
        g,
    } = eliminate_cross_term(a, b, q, r, s, "R (CARE input weight)")?;
    let x = care_core(&a_s, &g, &q_s)?;
    let gain = &rinv * (b.transpose() * &x + s0.transpose());
    let acl = a - b * &gain;
    let poles = eigenvalues(&acl)?;
    check_stable_c(&poles)?;
    let xb_s = &x * b + &s0;
    let lhs = a.transpose() * &x + &x * a - &xb_s * &rinv * xb_s.transpose() + q;
    let scale =
        2.0 * (a.transpose() * &x).norm() + (&xb_s * &rinv * xb_s.transpose()).norm() + q.norm();
    let residual = rel(lhs.norm(), scale);
    check_residual(residual)?;
    Ok(RiccatiSolution {
        x,
        gain,
        poles,
        residual,
    })
}

/// Continuous Riccati equation in Hamiltonian form `A'X + XA - X G X + Q = 0` with symmetric
/// `G` and `Q` of any sign (Glover-Doyle Hinf: `G = B2 B2' - gamma^-2 B1 B1'`), stabilising
/// solution (`A - G X` stable). `gain` is empty (`0 x n`).
pub fn care_g(
    a: &DMatrix<f64>,
    g: &DMatrix<f64>,
    q: &DMatrix<f64>,
) -> Result<RiccatiSolution, ControlError> {
    let n = a.nrows();
    check_square("A", a, n)?;
    check_square("G", g, n)?;
    check_square("Q", q, n)?;
    if n == 0 {
        return Err(ControlError::Dimension("the system has no states".into()));
    }
    let g = symmetrize(g);
    let q = symmetrize(q);
    let x = care_core(a, &g, &q)?;
    let poles = eigenvalues(&(a - &g * &x))?;
    check_stable_c(&poles)?;
    let residual = care_residual(a, &g, &q, &x);
    check_residual(residual)?;
    Ok(RiccatiSolution {
        x,
        gain: DMatrix::zeros(0, n),
        poles,
        residual,
    })
}

fn rel(num: f64, scale: f64) -> f64 {
    if scale > 0.0 { num / scale } else { num }
}

fn care_residual(a: &DMatrix<f64>, g: &DMatrix<f64>, q: &DMatrix<f64>, x: &DMatrix<f64>) -> f64 {
    let ax = a.transpose() * x;
    let xgx = x * g * x;
    let lhs = &ax + ax.transpose() - &xgx + q;
    rel(lhs.norm(), 2.0 * ax.norm() + xgx.norm() + q.norm())
}

fn check_residual(residual: f64) -> Result<(), ControlError> {
    if residual.is_finite() && residual <= MAX_RESIDUAL {
        Ok(())
    } else {
        Err(ControlError::NoStabilizingSolution(format!(
            "relative residual {residual:.2e} exceeds {MAX_RESIDUAL:.0e}"
        )))
    }
}

fn check_stable_c(poles: &[Complex<f64>]) -> Result<(), ControlError> {
    if let Some(p) = poles.iter().find(|p| p.re.is_nan() || p.re >= 0.0) {
        return Err(ControlError::NoStabilizingSolution(format!(
            "closed-loop eigenvalue {:.6e}{:+.6e}j is not in the open left half plane",
            p.re, p.im
        )));
    }
    Ok(())
}

fn check_stable_d(poles: &[Complex<f64>]) -> Result<(), ControlError> {
    if let Some(p) = poles.iter().find(|p| p.norm().is_nan() || p.norm() >= 1.0) {
        return Err(ControlError::NoStabilizingSolution(format!(
            "closed-loop eigenvalue {:.6e}{:+.6e}j is not inside the unit circle",
            p.re, p.im
        )));
    }
    Ok(())
}

/// Sign-function solver of `A'X + XA - XGX + Q = 0` with balancing and Newton polishing.
fn care_core(
    a: &DMatrix<f64>,
    g: &DMatrix<f64>,
    q: &DMatrix<f64>,
) -> Result<DMatrix<f64>, ControlError> {
    let n = a.nrows();
    // state scaling x = T x~, T = diag(d): A~ = T^-1 A T, G~ = T^-1 G T^-1, Q~ = T Q T
    let d = balance(a);
    let at = scale_similarity(a, &d);
    let gt = DMatrix::from_fn(n, n, |i, j| g[(i, j)] / (d[i] * d[j]));
    let qt = DMatrix::from_fn(n, n, |i, j| q[(i, j)] * d[i] * d[j]);
    // scalar scaling: Q -> alpha Q, G -> G / alpha, X -> alpha X
    let (gn, qn) = (gt.norm(), qt.norm());
    let alpha = if gn > 0.0 && qn > 0.0 {
        (gn / qn).sqrt()
    } else {
        1.0
    };
    let gs = &gt / alpha;
    let qs = &qt * alpha;
    let mut xs = sign_solve(&at, &gs, &qs)?;
    // Newton-Kleinman polishing (defect correction): (A - GX)' D + D (A - GX) + Res = 0
    let mut res_norm = care_residual(&at, &gs, &qs, &xs);
    for _ in 0..4 {
        if res_norm < 1e-15 {
            break;
        }
        let ak = &at - &gs * &xs;
        let ax = at.transpose() * &xs;
        let res = symmetrize(&(&ax + ax.transpose() - &xs * &gs * &xs + &qs));
        let Ok(delta) = lyap(&ak.transpose(), &res) else {
            break;
        };
        let xn = symmetrize(&(&xs + delta));
        let rn = care_residual(&at, &gs, &qs, &xn);
        if rn.is_finite() && rn < res_norm {
            xs = xn;
            let improved = rn < 0.5 * res_norm;
            res_norm = rn;
            if !improved {
                break;
            }
        } else {
            break;
        }
    }
    // back: X = T^-1 X~ T^-1 / alpha
    let x = DMatrix::from_fn(n, n, |i, j| xs[(i, j)] / (d[i] * d[j] * alpha));
    if x.iter().any(|v| !v.is_finite()) {
        return Err(ControlError::NoStabilizingSolution(
            "the solution is not finite".into(),
        ));
    }
    Ok(symmetrize(&x))
}

/// Matrix sign function of the Hamiltonian and the stable-subspace solve.
fn sign_solve(
    a: &DMatrix<f64>,
    g: &DMatrix<f64>,
    q: &DMatrix<f64>,
) -> Result<DMatrix<f64>, ControlError> {
    let n = a.nrows();
    let nn = 2 * n;
    let mut z = DMatrix::<f64>::zeros(nn, nn);
    z.view_mut((0, 0), (n, n)).copy_from(a);
    z.view_mut((0, n), (n, n)).copy_from(&(-g));
    z.view_mut((n, 0), (n, n)).copy_from(&(-q));
    z.view_mut((n, n), (n, n)).copy_from(&(-a.transpose()));
    let no_solution = || {
        ControlError::NoStabilizingSolution(
            "the Hamiltonian matrix has eigenvalues on (or numerically at) the imaginary axis"
                .into(),
        )
    };
    let mut scaling = true;
    let mut converged = false;
    let mut prev_change = f64::INFINITY;
    for _iter in 0..100 {
        let lu = z.clone().lu();
        let c = if scaling {
            let logdet: f64 = lu.u().diagonal().iter().map(|v| v.abs().ln()).sum();
            let c = (logdet / nn as f64).exp();
            if c.is_finite() && c > 0.0 { c } else { 1.0 }
        } else {
            1.0
        };
        let Some(zinv) = lu.try_inverse() else {
            return Err(no_solution());
        };
        if zinv.iter().any(|v| !v.is_finite()) {
            return Err(no_solution());
        }
        let zn = (&z / c + &zinv * c) * 0.5;
        let change = (&zn - &z).norm() / zn.norm();
        z = zn;
        if change < 1e-2 {
            scaling = false;
        }
        if change < 1e-13 || (change < 1e-8 && change >= prev_change) {
            converged = true;
            break;
        }
        prev_change = change;
    }
    if !converged || z.iter().any(|v| !v.is_finite()) {
        return Err(no_solution());
    }
    // [W12; W22 + I] X = -[W11 + I; W21]
    let mut m = DMatrix::<f64>::zeros(nn, n);
    m.view_mut((0, 0), (n, n))
        .copy_from(&z.view((0, n), (n, n)));
    m.view_mut((n, 0), (n, n))
        .copy_from(&(z.view((n, n), (n, n)) + DMatrix::identity(n, n)));
    let mut rhs = DMatrix::<f64>::zeros(nn, n);
    rhs.view_mut((0, 0), (n, n))
        .copy_from(&(-(z.view((0, 0), (n, n)) + DMatrix::identity(n, n))));
    rhs.view_mut((n, 0), (n, n))
        .copy_from(&(-z.view((n, 0), (n, n))));
    let qr = m.qr();
    let r = qr.r();
    let rmax = r.diagonal().amax();
    let rmin = r
        .diagonal()
        .iter()
        .map(|v| v.abs())
        .fold(f64::INFINITY, f64::min);
    if rmin.is_nan() || rmin <= 1e-13 * rmax {
        return Err(ControlError::NoStabilizingSolution(
            "the stable invariant subspace is not a graph (not stabilisable or not detectable)"
                .into(),
        ));
    }
    let qtb = qr.q().transpose() * rhs;
    let x = r.solve_upper_triangular(&qtb).ok_or_else(no_solution)?;
    Ok(symmetrize(&x))
}

/// Discrete algebraic Riccati equation (python-control `dare(A, B, Q, R, S)`):
/// `A'XA - X - (A'XB + S)(B'XB + R)^-1 (B'XA + S') + Q = 0`, stabilising solution,
/// `gain = (B'XB + R)^-1 (B'XA + S')`. `R` symmetric nonsingular, possibly indefinite.
pub fn dare(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    q: &DMatrix<f64>,
    r: &DMatrix<f64>,
    s: Option<&DMatrix<f64>>,
) -> Result<RiccatiSolution, ControlError> {
    let Reduced {
        s0, a_s, q_s, g, ..
    } = eliminate_cross_term(a, b, q, r, s, "R (DARE input weight)")?;
    let mut x = sda(&a_s, &g, &q_s)?;
    let residual_of = |x: &DMatrix<f64>| -> Option<(f64, DMatrix<f64>, DMatrix<f64>)> {
        let w = b.transpose() * x * b + r;
        let winv = w.clone().try_inverse()?;
        let axb_s = a.transpose() * x * b + &s0;
        let lhs = a.transpose() * x * a - x - &axb_s * &winv * axb_s.transpose() + q;
        let scale = (a.transpose() * x * a).norm()
            + x.norm()
            + (&axb_s * &winv * axb_s.transpose()).norm()
            + q.norm();
        let gain = &winv * axb_s.transpose();
        Some((rel(lhs.norm(), scale), symmetrize(&lhs), gain))
    };
    let Some((mut res, mut lhs, mut gain)) = residual_of(&x) else {
        return Err(ControlError::NoStabilizingSolution(
            "B'XB + R is singular".into(),
        ));
    };
    // Newton (defect correction): Ak' D Ak - D + Res = 0
    for _ in 0..4 {
        if res < 1e-15 {
            break;
        }
        let ak = a - b * &gain;
        let Ok(delta) = dlyap(&ak.transpose(), &lhs) else {
            break;
        };
        let xn = symmetrize(&(&x + delta));
        match residual_of(&xn) {
            Some((rn, ln, gn)) if rn.is_finite() && rn < res => {
                let improved = rn < 0.5 * res;
                x = xn;
                res = rn;
                lhs = ln;
                gain = gn;
                if !improved {
                    break;
                }
            }
            _ => break,
        }
    }
    let poles = eigenvalues(&(a - b * &gain))?;
    check_stable_d(&poles)?;
    check_residual(res)?;
    Ok(RiccatiSolution {
        x,
        gain,
        poles,
        residual: res,
    })
}

/// Structure-preserving doubling for `X = A'X(I + GX)^-1 A + Q`.
fn sda(a: &DMatrix<f64>, g: &DMatrix<f64>, q: &DMatrix<f64>) -> Result<DMatrix<f64>, ControlError> {
    let n = a.nrows();
    let eye = DMatrix::<f64>::identity(n, n);
    let (mut ak, mut gk, mut hk) = (a.clone(), g.clone(), q.clone());
    for _ in 0..200 {
        let w = &eye + &gk * &hk;
        let lu = w.lu();
        let (Some(w_a), Some(w_g)) = (lu.solve(&ak), lu.solve(&gk)) else {
            return Err(ControlError::NoStabilizingSolution(
                "doubling iteration: I + G H became singular".into(),
            ));
        };
        let a_next = &ak * &w_a;
        let g_next = symmetrize(&(&gk + &ak * &w_g * ak.transpose()));
        let h_next = symmetrize(&(&hk + ak.transpose() * &hk * &w_a));
        let change = (&h_next - &hk).norm() / h_next.norm().max(f64::MIN_POSITIVE);
        ak = a_next;
        gk = g_next;
        hk = h_next;
        if hk.iter().any(|v| !v.is_finite()) {
            break;
        }
        if change < 1e-15 || ak.norm() < 1e-300 {
            return Ok(hk);
        }
        if change < 1e-13 && ak.norm() < 1e-8 * (1.0 + a.norm()) {
            return Ok(hk);
        }
    }
    Err(ControlError::NoStabilizingSolution(
        "doubling iteration did not converge: symplectic eigenvalues on the unit circle".into(),
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn m(r: usize, c: usize, v: &[f64]) -> DMatrix<f64> {
        DMatrix::from_row_slice(r, c, v)
    }

    #[test]
    fn scalar_care_closed_form() {
        // 2 a x - b^2 x^2 / r + q = 0 -> x = r (a + sqrt(a^2 + b^2 q / r)) / b^2
        for (a, b, q, r) in [
            (1.0, 1.0, 1.0, 1.0),
            (-2.0, 0.5, 3.0, 0.1),
            (5.0, 2.0, 1e-3, 4.0),
        ] {
            let sol = care(
                &m(1, 1, &[a]),
                &m(1, 1, &[b]),
                &m(1, 1, &[q]),
                &m(1, 1, &[r]),
                None,
            )
            .unwrap();
            let x = r * (a + (a * a + b * b * q / r).sqrt()) / (b * b);
            assert!(
                (sol.x[(0, 0)] - x).abs() < 1e-12 * x.abs(),
                "{} vs {x}",
                sol.x[(0, 0)]
            );
            assert!((sol.gain[(0, 0)] - b * x / r).abs() < 1e-12 * (b * x / r).abs());
            assert!(sol.poles[0].re < 0.0);
        }
    }

    #[test]
    fn scalar_dare_closed_form() {
        // x = a^2 x - a^2 b^2 x^2 / (b^2 x + r) + q  ->  b^2 x^2 + (r - a^2 r - b^2 q) x - q r = 0
        for (a, b, q, r) in [
            (1.2, 1.0, 1.0, 1.0),
            (0.5, 0.3, 2.0, 0.7),
            (0.999, 0.01, 1.0, 1.0),
        ] {
            let sol = dare(
                &m(1, 1, &[a]),
                &m(1, 1, &[b]),
                &m(1, 1, &[q]),
                &m(1, 1, &[r]),
                None,
            )
            .unwrap();
            let (qa, qb, qc) = (b * b, r - a * a * r - b * b * q, -q * r);
            let x = (-qb + (qb * qb - 4.0 * qa * qc).sqrt()) / (2.0 * qa);
            assert!(
                (sol.x[(0, 0)] - x).abs() < 1e-10 * x.abs(),
                "{} vs {x}",
                sol.x[(0, 0)]
            );
            assert!(sol.poles[0].norm() < 1.0);
        }
    }

    #[test]
    fn double_integrator_care_closed_form() {
        // A = [[0,1],[0,0]], B = [0;1], Q = I, R = 1: X = [[sqrt3, 1], [1, sqrt3]]
        let s3 = 3f64.sqrt();
        let sol = care(
            &m(2, 2, &[0.0, 1.0, 0.0, 0.0]),
            &m(2, 1, &[0.0, 1.0]),
            &DMatrix::identity(2, 2),
            &m(1, 1, &[1.0]),
            None,
        )
        .unwrap();
        let x = m(2, 2, &[s3, 1.0, 1.0, s3]);
        assert!((&sol.x - &x).norm() < 1e-12, "{}", sol.x);
        assert!(sol.residual < 1e-14);
    }

    #[test]
    fn indefinite_r_scalar() {
        // a=-1, B=[1 1], R = diag(-4, 1): G = 1 - 1/4 = 0.75; -2x - 0.75 x^2 + 1 = 0
        let sol = care(
            &m(1, 1, &[-1.0]),
            &m(1, 2, &[1.0, 1.0]),
            &m(1, 1, &[1.0]),
            &m(2, 2, &[-4.0, 0.0, 0.0, 1.0]),
            None,
        )
        .unwrap();
        let x = (-2.0 + (4.0f64 + 3.0).sqrt()) / 1.5;
        assert!((sol.x[(0, 0)] - x).abs() < 1e-13);
    }

    #[test]
    fn no_stabilising_solution_is_reported() {
        // unstabilisable: unstable mode with no input
        let r = care(
            &m(2, 2, &[1.0, 0.0, 0.0, -1.0]),
            &m(2, 1, &[0.0, 1.0]),
            &DMatrix::identity(2, 2),
            &m(1, 1, &[1.0]),
            None,
        );
        assert!(
            matches!(r, Err(ControlError::NoStabilizingSolution(_))),
            "{r:?}"
        );
        // undetectable imaginary-axis mode: A = [[0,1],[-1,0]], Q = 0 -> Hamiltonian eigenvalues on the axis
        let r = care(
            &m(2, 2, &[0.0, 1.0, -1.0, 0.0]),
            &m(2, 1, &[0.0, 1.0]),
            &DMatrix::zeros(2, 2),
            &m(1, 1, &[1.0]),
            None,
        );
        assert!(
            matches!(r, Err(ControlError::NoStabilizingSolution(_))),
            "{r:?}"
        );
        // singular R
        let r = care(
            &m(1, 1, &[-1.0]),
            &m(1, 1, &[1.0]),
            &m(1, 1, &[1.0]),
            &m(1, 1, &[0.0]),
            None,
        );
        assert!(matches!(r, Err(ControlError::Singular(_))), "{r:?}");
        let r = dare(
            &m(2, 2, &[1.5, 0.0, 0.0, 0.5]),
            &m(2, 1, &[0.0, 1.0]),
            &DMatrix::identity(2, 2),
            &m(1, 1, &[1.0]),
            None,
        );
        assert!(
            matches!(r, Err(ControlError::NoStabilizingSolution(_))),
            "{r:?}"
        );
    }
}

#[cfg(test)]
mod lightly_damped_tests {
    use super::*;

    /// `modes` modes log-spaced 7 Hz .. 1 kHz, zeta = 0.005, modal mass 0.24 kg; physical
    /// (q, q_dot) or scaled (omega q, q_dot) states. Returns (A, B, C, T) with x_phys = T x_scaled.
    fn plant(
        modes: usize,
        scaled: bool,
    ) -> (DMatrix<f64>, DMatrix<f64>, DMatrix<f64>, DMatrix<f64>) {
        let n = 2 * modes;
        let (mut a, mut b, mut c, mut t) = (
            DMatrix::zeros(n, n),
            DMatrix::zeros(n, 2),
            DMatrix::zeros(1, n),
            DMatrix::identity(n, n),
        );
        for i in 0..modes {
            let w = 2.0
                * std::f64::consts::PI
                * 7.0
                * (1000.0f64 / 7.0).powf(i as f64 / (modes - 1) as f64);
            let phi = if i % 2 == 0 { 2.0 } else { -2.0 };
            t[(2 * i, 2 * i)] = 1.0 / w;
            if scaled {
                a[(2 * i, 2 * i + 1)] = w;
                a[(2 * i + 1, 2 * i)] = -w;
                c[(0, 2 * i)] = phi / w;
            } else {
                a[(2 * i, 2 * i + 1)] = 1.0;
                a[(2 * i + 1, 2 * i)] = -w * w;
                c[(0, 2 * i)] = phi;
            }
            a[(2 * i + 1, 2 * i + 1)] = -0.01 * w;
            b[(2 * i + 1, 0)] = phi / 0.24;
            b[(2 * i + 1, 1)] = (0.3 + 0.1 * i as f64).sin() / 0.24;
        }
        (a, b, c, t)
    }

    #[test]
    fn forty_state_physical_matches_scaled_lqr_and_hinf_riccati() {
        let (ap, bp, cp, t) = plant(20, false);
        let (as_, bs, cs, _) = plant(20, true);
        let ti = t.clone().try_inverse().unwrap();
        // LQR-type: Q = 1e6 C'C, R = 1e-2 I
        let r = DMatrix::identity(2, 2) * 1e-2;
        let xp = care(&ap, &bp, &(cp.transpose() * &cp * 1e6), &r, None).unwrap();
        let xs = care(&as_, &bs, &(cs.transpose() * &cs * 1e6), &r, None).unwrap();
        let x_from_s = ti.transpose() * &xs.x * &ti;
        let e = (&xp.x - &x_from_s).norm() / x_from_s.norm();
        assert!(e < 1e-9, "physical vs scaled: {e:e}");
        assert!(
            xp.residual < 1e-12 && xs.residual < 1e-12,
            "{:e} {:e}",
            xp.residual,
            xs.residual
        );
        assert!(xp.poles.iter().all(|p| p.re < 0.0));
        // Hinf-type (care_g with indefinite G = B2 B2' - gamma^-2 B1 B1'), gamma = 2
        let g = |b: &DMatrix<f64>| {
            let b1 = b.columns(0, 1);
            let b2 = b.columns(1, 1);
            b2 * b2.transpose() - b1 * b1.transpose() / 4.0
        };
        let hp = care_g(&ap, &g(&bp), &(cp.transpose() * &cp)).unwrap();
        let hs = care_g(&as_, &g(&bs), &(cs.transpose() * &cs)).unwrap();
        let h_from_s = ti.transpose() * &hs.x * &ti;
        let e = (&hp.x - &h_from_s).norm() / h_from_s.norm();
        assert!(e < 1e-9, "care_g physical vs scaled: {e:e}");
        assert!(hp.poles.iter().all(|p| p.re < 0.0));
        // care with R = diag(-gamma^2, 1) is the same equation
        let ci = care(
            &ap,
            &bp,
            &(cp.transpose() * &cp),
            &DMatrix::from_diagonal(&nalgebra::DVector::from_vec(vec![-4.0, 1.0])),
            None,
        )
        .unwrap();
        let e = (&ci.x - &hp.x).norm() / hp.x.norm();
        assert!(e < 1e-10, "care indefinite vs care_g: {e:e}");
    }
}

#[cfg(test)]
mod robustness_tests {
    use super::*;
    use crate::lti::{Discretization, StateSpace, c2d};

    fn modal(modes: usize, zeta: f64) -> (DMatrix<f64>, DMatrix<f64>, DMatrix<f64>) {
        let n = 2 * modes;
        let (mut a, mut b, mut c) = (
            DMatrix::zeros(n, n),
            DMatrix::zeros(n, 1),
            DMatrix::zeros(1, n),
        );
        for i in 0..modes {
            let w = 2.0
                * std::f64::consts::PI
                * 7.0
                * (1000.0f64 / 7.0).powf(i as f64 / (modes - 1) as f64);
            let phi = if i % 2 == 0 { 2.0 } else { -2.0 };
            a[(2 * i, 2 * i + 1)] = 1.0;
            a[(2 * i + 1, 2 * i)] = -w * w;
            a[(2 * i + 1, 2 * i + 1)] = -2.0 * zeta * w;
            b[(2 * i + 1, 0)] = phi / 0.24;
            c[(0, 2 * i)] = phi;
        }
        (a, b, c)
    }

    #[test]
    fn expensive_control_on_very_lightly_damped_plant() {
        // closed-loop poles stay within a hair of the open-loop ones (Re = -zeta w)
        for (zeta, qscale) in [(0.005, 1e-6), (1e-4, 1e-3), (0.005, 1e9)] {
            let (a, b, c) = modal(20, zeta);
            let sol = care(
                &a,
                &b,
                &(c.transpose() * &c * qscale),
                &DMatrix::from_element(1, 1, 1.0),
                None,
            )
            .unwrap();
            assert!(
                sol.residual < 1e-12,
                "zeta {zeta} q {qscale}: residual {:e}",
                sol.residual
            );
            assert!(sol.poles.iter().all(|p| p.re < 0.0));
            // the solution is positive semidefinite: the optimal cost x'Xx >= 0
            let e = nalgebra::SymmetricEigen::new(sol.x.clone()).eigenvalues;
            assert!(e.iter().all(|l| *l >= -1e-9 * e.amax()), "zeta {zeta}: {e}");
        }
    }

    #[test]
    fn dare_on_discretised_physical_plant() {
        let (a, b, c) = modal(20, 0.005);
        let sys = StateSpace::new(a, b, c, DMatrix::zeros(1, 1), None).unwrap();
        for dt in [1e-4, 5e-4] {
            let d = c2d(&sys, dt, Discretization::Zoh).unwrap();
            let sol = dare(
                &d.a,
                &d.b,
                &(d.c.transpose() * &d.c * 1e6),
                &DMatrix::from_element(1, 1, 1e-2),
                None,
            )
            .unwrap();
            assert!(sol.residual < 1e-10, "dt {dt}: residual {:e}", sol.residual);
            assert!(sol.poles.iter().all(|p| p.norm() < 1.0));
        }
    }
}
