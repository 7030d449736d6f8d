//! The symmetric-definite generalized eigenproblem K x = lambda M x.

use nalgebra::{DMatrix, SymmetricEigen};

use super::BladeError;

/// Solves K x = lambda M x for symmetric K and symmetric positive definite M.
///
/// Robust path: symmetric diagonal scaling D = diag(M)^-1/2 (equilibrates elements of very
/// different mass), Cholesky M' = L L^T, standard symmetric eigenproblem of L^-1 K' L^-T
/// (explicitly symmetrised), eigenvalues sorted ascending (nalgebra leaves them unsorted),
/// eigenvectors mapped back x = D L^-T y, so that X^T M X = I and X^T K X = diag(lambda).
pub(crate) fn generalized_eigen(
    k: &DMatrix<f64>,
    m: &DMatrix<f64>,
) -> Result<(Vec<f64>, DMatrix<f64>), BladeError> {
    let n = m.nrows();
    if k.nrows() != n || k.ncols() != n || m.ncols() != n || n == 0 {
        return Err(BladeError::Numerical(format!(
            "eigenproblem dimensions K {}x{}, M {}x{}",
            k.nrows(),
            k.ncols(),
            m.nrows(),
            m.ncols()
        )));
    }
    let d: Vec<f64> = (0..n)
        .map(|i| {
            let v = m[(i, i)];
            if v > 0.0 { 1.0 / v.sqrt() } else { 1.0 }
        })
        .collect();
    let ms = DMatrix::from_fn(n, n, |i, j| 0.5 * (m[(i, j)] + m[(j, i)]) * d[i] * d[j]);
    let ks = DMatrix::from_fn(n, n, |i, j| 0.5 * (k[(i, j)] + k[(j, i)]) * d[i] * d[j]);
    let chol = ms
        .cholesky()
        .ok_or_else(|| BladeError::Numerical("mass matrix is not positive definite".to_owned()))?;
    let l = chol.l();
    let lk = l
        .solve_lower_triangular(&ks)
        .ok_or_else(|| BladeError::Numerical("singular Cholesky factor".to_owned()))?;
    let a = l
        .solve_lower_triangular(&lk.transpose())
        .ok_or_else(|| BladeError::Numerical("singular Cholesky factor".to_owned()))?;
    let a = 0.5 * (&a + a.transpose());
    let eig = SymmetricEigen::new(a);
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by(|&i, &j| eig.eigenvalues[i].total_cmp(&eig.eigenvalues[j]));
    let values: Vec<f64> = order.iter().map(|&i| eig.eigenvalues[i]).collect();
    let y = DMatrix::from_fn(n, n, |r, c| eig.eigenvectors[(r, order[c])]);
    let x = l
        .transpose()
        .solve_upper_triangular(&y)
        .ok_or_else(|| BladeError::Numerical("singular Cholesky factor".to_owned()))?;
    let x = DMatrix::from_fn(n, n, |r, c| x[(r, c)] * d[r]);
    if values.iter().any(|v| !v.is_finite()) || x.iter().any(|v| !v.is_finite()) {
        return Err(BladeError::Numerical(
            "eigenproblem produced non-finite values".to_owned(),
        ));
    }
    Ok((values, x))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn two_dof_closed_form() {
        // m = diag(1, 2), k = [[3, -1], [-1, 1]]: det(k - l m) = 2 l^2 - 7 l + 2 = 0.
        let m = DMatrix::from_row_slice(2, 2, &[1.0, 0.0, 0.0, 2.0]);
        let k = DMatrix::from_row_slice(2, 2, &[3.0, -1.0, -1.0, 1.0]);
        let (l, x) = generalized_eigen(&k, &m).expect("eig");
        let disc = (49.0f64 - 16.0).sqrt();
        assert!((l[0] - (7.0 - disc) / 4.0).abs() < 1e-14);
        assert!((l[1] - (7.0 + disc) / 4.0).abs() < 1e-14);
        let xtmx = x.transpose() * &m * &x;
        let xtkx = x.transpose() * &k * &x;
        assert!((xtmx - DMatrix::identity(2, 2)).norm() < 1e-14);
        assert!((xtkx[(0, 1)]).abs() < 1e-14 && (xtkx[(1, 1)] - l[1]).abs() < 1e-13);
    }

    #[test]
    fn indefinite_mass_is_an_error() {
        let m = DMatrix::from_row_slice(2, 2, &[1.0, 2.0, 2.0, 1.0]);
        let k = DMatrix::identity(2, 2);
        assert!(generalized_eigen(&k, &m).is_err());
    }
}
