//! Linear-quadratic regulator and Kalman gains (python-control `lqr`, `dlqr`, `lqe`, `dlqe`).

use nalgebra::{Complex, DMatrix};

use super::ControlError;
use super::linalg::{check_shape, check_square, eigenvalues, inverse};
use super::riccati::{RiccatiSolution, care, dare};

/// Continuous LQR (python-control `lqr(A, B, Q, R, N)`): minimises
/// `int x'Qx + u'Ru + 2 x'N u dt` with `u = -K x`. Returns the CARE solution: `gain` is `K`,
/// `x` is `S`, `poles` is `E` (eigenvalues of `A - B K`).
pub fn lqr(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    q: &DMatrix<f64>,
    r: &DMatrix<f64>,
    n: Option<&DMatrix<f64>>,
) -> Result<RiccatiSolution, ControlError> {
    care(a, b, q, r, n)
}

/// Discrete LQR (python-control `dlqr(A, B, Q, R, N)`): `u[k] = -K x[k]`, via [`dare`].
pub fn dlqr(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    q: &DMatrix<f64>,
    r: &DMatrix<f64>,
    n: Option<&DMatrix<f64>>,
) -> Result<RiccatiSolution, ControlError> {
    dare(a, b, q, r, n)
}

/// A Kalman filter gain.
#[derive(Debug, Clone, PartialEq)]
pub struct Kalman {
    /// Estimator gain `L`.
    pub l: DMatrix<f64>,
    /// Error covariance `P` (symmetric).
    pub p: DMatrix<f64>,
    /// Estimator poles, eigenvalues of `A - L C`.
    pub poles: Vec<Complex<f64>>,
    /// Relative residual of the underlying Riccati equation.
    pub residual: f64,
}

fn check_lqe(
    a: &DMatrix<f64>,
    g: &DMatrix<f64>,
    c: &DMatrix<f64>,
    qn: &DMatrix<f64>,
    rn: &DMatrix<f64>,
    nn: Option<&DMatrix<f64>>,
) -> Result<(), ControlError> {
    let n = a.nrows();
    check_square("A", a, n)?;
    check_shape("G", g, n, g.ncols())?;
    check_shape("C", c, c.nrows(), n)?;
    check_square("QN", qn, g.ncols())?;
    check_square("RN", rn, c.nrows())?;
    if let Some(nn) = nn {
        check_shape("NN", nn, g.ncols(), c.nrows())?;
    }
    Ok(())
}

/// Continuous Kalman gain (python-control `lqe(A, G, C, QN, RN, NN)`) for
/// `x' = A x + B u + G w`, `y = C x + v`, `E{ww'} = QN`, `E{vv'} = RN`, `E{wv'} = NN`:
/// `P` solves `A P + P A' - (P C' + G NN) RN^-1 (C P + NN' G') + G QN G' = 0`,
/// `L = (P C' + G NN) RN^-1`, estimator `x^' = A x^ + B u + L (y - C x^)`.
pub fn lqe(
    a: &DMatrix<f64>,
    g: &DMatrix<f64>,
    c: &DMatrix<f64>,
    qn: &DMatrix<f64>,
    rn: &DMatrix<f64>,
    nn: Option<&DMatrix<f64>>,
) -> Result<Kalman, ControlError> {
    check_lqe(a, g, c, qn, rn, nn)?;
    kalman_by_duality(a, g, c, qn, rn, nn, care)
}

/// Discrete Kalman gain (python-control `dlqe(A, G, C, QN, RN, NN)`): `P` solves the DARE
/// `A P A' - P - (A P C' + G NN)(C P C' + RN)^-1 (C P A' + NN' G') + G QN G' = 0` and
/// `L = (A P C' + G NN)(C P C' + RN)^-1` (python-control's convention: the gain of the
/// one-step predictor `x^[k+1] = A x^[k] + B u[k] + L (y[k] - C x^[k])`), poles of `A - L C`.
pub fn dlqe(
    a: &DMatrix<f64>,
    g: &DMatrix<f64>,
    c: &DMatrix<f64>,
    qn: &DMatrix<f64>,
    rn: &DMatrix<f64>,
    nn: Option<&DMatrix<f64>>,
) -> Result<Kalman, ControlError> {
    check_lqe(a, g, c, qn, rn, nn)?;
    inverse(rn, "RN (measurement noise covariance)")?;
    kalman_by_duality(a, g, c, qn, rn, nn, dare)
}

/// A Riccati solver of the shape of [`care`] and [`dare`].
type RiccatiSolver = fn(
    &DMatrix<f64>,
    &DMatrix<f64>,
    &DMatrix<f64>,
    &DMatrix<f64>,
    Option<&DMatrix<f64>>,
) -> Result<RiccatiSolution, ControlError>;

/// The Kalman gain as the dual regulator problem `(A', C', G QN G', RN, G NN)` solved by
/// `riccati` ([`care`] or [`dare`]): `L` is the transposed gain, `P` the solution.
fn kalman_by_duality(
    a: &DMatrix<f64>,
    g: &DMatrix<f64>,
    c: &DMatrix<f64>,
    qn: &DMatrix<f64>,
    rn: &DMatrix<f64>,
    nn: Option<&DMatrix<f64>>,
    riccati: RiccatiSolver,
) -> Result<Kalman, ControlError> {
    let s = nn.map(|nn| g * nn);
    let sol = riccati(
        &a.transpose(),
        &c.transpose(),
        &(g * qn * g.transpose()),
        rn,
        s.as_ref(),
    )?;
    let l = sol.gain.transpose();
    let poles = eigenvalues(&(a - &l * c))?;
    Ok(Kalman {
        l,
        p: sol.x,
        poles,
        residual: sol.residual,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lqr_closed_loop_is_stable_on_lightly_damped_modes() {
        // three modes in (omega q, q_dot) coordinates, zeta = 0.005
        let ws = [
            2.0 * std::f64::consts::PI * 7.0,
            2.0 * std::f64::consts::PI * 45.0,
            2.0 * std::f64::consts::PI * 1000.0,
        ];
        let n = 2 * ws.len();
        let mut a = DMatrix::zeros(n, n);
        let mut b = DMatrix::zeros(n, 1);
        for (i, w) in ws.iter().enumerate() {
            a[(2 * i, 2 * i + 1)] = *w;
            a[(2 * i + 1, 2 * i)] = -*w;
            a[(2 * i + 1, 2 * i + 1)] = -2.0 * 0.005 * w;
            b[(2 * i + 1, 0)] = 1.0 / 0.24;
        }
        let q = DMatrix::identity(n, n);
        let r = DMatrix::from_element(1, 1, 1e-2);
        let sol = lqr(&a, &b, &q, &r, None).unwrap();
        assert!(sol.poles.iter().all(|p| p.re < 0.0));
        assert!(sol.residual < 1e-12, "{}", sol.residual);
        assert_eq!(sol.x, sol.x.transpose());
        // optimal cost is positive definite
        assert!(sol.x.clone().cholesky().is_some());
        let kal = lqe(
            &a,
            &b,
            &DMatrix::from_fn(1, n, |_, j| if j % 2 == 0 { 1.0 } else { 0.0 }),
            &DMatrix::from_element(1, 1, 1.0),
            &DMatrix::from_element(1, 1, 1e-3),
            None,
        )
        .unwrap();
        assert!(kal.poles.iter().all(|p| p.re < 0.0));
        assert_eq!(kal.l.shape(), (n, 1));
    }
}
