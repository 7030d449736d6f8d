//! Lyapunov equations (python-control `lyap`, `dlyap`).
//!
//! Method: Bartels-Stewart. `A = U T U'` by nalgebra's real Schur form (T quasi upper
//! triangular), the transformed equation is solved block by block (1x1 and 2x2 diagonal
//! blocks, each a Kronecker system of size at most 4) in O(n^3), then `X = U Y U'` and
//! symmetrised. Works for any `A` without eigenvalue pairs `l_i + l_j = 0` (continuous) or
//! `l_i l_j = 1` (discrete); stability is not required.

use nalgebra::DMatrix;

use super::ControlError;
use super::linalg::{check_square, schur, symmetrize, tri_lyap, tri_stein};

/// Solves the continuous Lyapunov equation `A X + X A' + Q = 0` (python-control `lyap(A, Q)`).
/// For symmetric `Q` the returned `X` is symmetric.
pub fn lyap(a: &DMatrix<f64>, q: &DMatrix<f64>) -> Result<DMatrix<f64>, ControlError> {
    let n = a.nrows();
    check_square("A", a, n)?;
    check_square("Q", q, n)?;
    if n == 0 {
        return Ok(DMatrix::zeros(0, 0));
    }
    let (u, t) = schur(a)?;
    let f = -(u.transpose() * q * &u);
    let y = tri_lyap(&t, &f)?;
    let x = &u * y * u.transpose();
    Ok(if is_symmetric(q) { symmetrize(&x) } else { x })
}

/// Solves the discrete Lyapunov (Stein) equation `A X A' - X + Q = 0` (python-control
/// `dlyap(A, Q)`). For symmetric `Q` the returned `X` is symmetric.
pub fn dlyap(a: &DMatrix<f64>, q: &DMatrix<f64>) -> Result<DMatrix<f64>, ControlError> {
    let n = a.nrows();
    check_square("A", a, n)?;
    check_square("Q", q, n)?;
    if n == 0 {
        return Ok(DMatrix::zeros(0, 0));
    }
    let (u, t) = schur(a)?;
    let f = -(u.transpose() * q * &u);
    let y = tri_stein(&t, &f)?;
    let x = &u * y * u.transpose();
    Ok(if is_symmetric(q) { symmetrize(&x) } else { x })
}

fn is_symmetric(q: &DMatrix<f64>) -> bool {
    let scale = q.amax().max(f64::MIN_POSITIVE);
    (q - q.transpose()).amax() <= 1e-14 * scale
}

#[cfg(test)]
mod tests {
    use super::*;

    fn test_matrix(n: usize, stable: bool) -> DMatrix<f64> {
        // deterministic pseudo-random matrix with complex and real eigenvalues
        let mut a = DMatrix::from_fn(n, n, |i, j| {
            (((i * 7 + j * 13 + 3) % 17) as f64 - 8.0) / 8.0
        });
        let shift = if stable { 4.0 } else { 0.37 };
        for i in 0..n {
            a[(i, i)] -= shift;
        }
        a
    }

    #[test]
    fn scalar_closed_form() {
        // a x + x a + q = 0 -> x = -q / (2a)
        let x = lyap(
            &DMatrix::from_element(1, 1, -3.0),
            &DMatrix::from_element(1, 1, 2.0),
        )
        .unwrap();
        assert!((x[(0, 0)] - 1.0 / 3.0).abs() < 1e-15);
        // a x a - x + q = 0 -> x = q / (1 - a^2)
        let x = dlyap(
            &DMatrix::from_element(1, 1, 0.5),
            &DMatrix::from_element(1, 1, 3.0),
        )
        .unwrap();
        assert!((x[(0, 0)] - 4.0).abs() < 1e-14);
    }

    #[test]
    fn residuals_are_small_and_solutions_symmetric() {
        for n in [2, 5, 9, 16] {
            for stable in [true, false] {
                let a = test_matrix(n, stable);
                let b = DMatrix::from_fn(n, 2, |i, j| (i + 2 * j) as f64 / n as f64 + 0.1);
                let q = &b * b.transpose();
                let x = lyap(&a, &q).unwrap();
                let res = &a * &x + &x * a.transpose() + &q;
                assert!(
                    res.norm() < 1e-11 * (1.0 + q.norm() + 2.0 * (&a * &x).norm()),
                    "n={n}: {}",
                    res.norm()
                );
                assert_eq!(x, x.transpose());
                let ad = &a
                    * (0.9
                        / (a.complex_eigenvalues()
                            .iter()
                            .map(|l| l.norm())
                            .fold(0.0, f64::max)));
                let x = dlyap(&ad, &q).unwrap();
                let res = &ad * &x * ad.transpose() - &x + &q;
                assert!(
                    res.norm() < 1e-11 * (1.0 + q.norm() + x.norm()),
                    "n={n}: {}",
                    res.norm()
                );
                assert_eq!(x, x.transpose());
            }
        }
    }

    #[test]
    fn singular_equation_is_reported() {
        // eigenvalues +1 and -1: l1 + l2 = 0
        let a = DMatrix::from_row_slice(2, 2, &[1.0, 0.0, 0.0, -1.0]);
        assert!(matches!(
            lyap(&a, &DMatrix::identity(2, 2)),
            Err(ControlError::Singular(_))
        ));
        let a = DMatrix::from_row_slice(2, 2, &[1.0, 0.0, 0.0, 0.3]);
        assert!(matches!(
            dlyap(&a, &DMatrix::identity(2, 2)),
            Err(ControlError::Singular(_))
        ));
    }
}
