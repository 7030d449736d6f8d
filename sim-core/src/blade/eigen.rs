//! The symmetric-definite generalized eigenproblem K x = lambda M x.

use nalgebra::{DMatrix, SymmetricEigen};

use super::BladeError;

/// Eigenvalues and eigenvectors (columns).
type EigenPairs = (Vec<f64>, DMatrix<f64>);

/// Solves K x = lambda M x for symmetric K and symmetric positive definite M; eigenvalues
/// ascending, eigenvectors with X^T M X = I and X^T K X = diag(lambda).
///
/// Robust path for the low modes: when K is positive definite (a stable blade) the problem is
/// solved in flexibility form, M x = (1 / lambda) K x. A dense symmetric eigensolver has
/// absolute errors of about eps times the largest eigenvalue, so in stiffness form the lowest
/// frequency of a fine lumped model (lambda_max / lambda_1 ~ N^4) loses about eps N^4 in
/// relative accuracy (1e-4 at N = 1000); in flexibility form the low modes are the large
/// eigenvalues and keep full relative accuracy. If K is not positive definite (a negative
/// spring), the stiffness form is used, so a negative lowest eigenvalue is still reported.
///
/// Both forms: symmetric diagonal scaling D (equilibrates entries of very different size),
/// Cholesky of the definite matrix, the standard symmetric eigenproblem (explicitly
/// symmetrised; nalgebra's SymmetricEigen leaves the eigenvalues unsorted, so they are sorted
/// here), and back substitution.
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
    if let Some((mu, x)) = definite_pencil(m, k)? {
        // M x = mu K x, X^T K X = I, X^T M X = diag(mu): lambda = 1 / mu, rescale to M-norm.
        if mu.iter().all(|v| *v > 0.0) {
            let mut pairs: Vec<(f64, usize)> =
                mu.iter().enumerate().map(|(i, v)| (1.0 / v, i)).collect();
            pairs.sort_by(|a, b| a.0.total_cmp(&b.0));
            let values = pairs.iter().map(|p| p.0).collect();
            let xs = DMatrix::from_fn(n, n, |r, c| {
                let (lambda, i) = pairs[c];
                x[(r, i)] * lambda.sqrt()
            });
            return Ok((values, xs));
        }
    }
    let (values, x) = definite_pencil(k, m)?
        .ok_or_else(|| BladeError::Numerical("mass matrix is not positive definite".to_owned()))?;
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by(|&i, &j| values[i].total_cmp(&values[j]));
    Ok((
        order.iter().map(|&i| values[i]).collect(),
        DMatrix::from_fn(n, n, |r, c| x[(r, order[c])]),
    ))
}

/// Solves K x = lambda M x given the flexibility F = K^-1 directly (better conditioned than
/// K: its entries are smooth, no cancellation): eigen of L^T F L with M = L L^T gives
/// mu = 1 / lambda and y = L^T x. Sorted ascending in lambda, X^T M X = I.
pub(crate) fn eigen_from_flexibility(
    f: &DMatrix<f64>,
    m: &DMatrix<f64>,
) -> Result<(Vec<f64>, DMatrix<f64>), BladeError> {
    let n = m.nrows();
    let singular = || BladeError::Numerical("mass matrix is not positive definite".to_owned());
    let l = m.clone().cholesky().ok_or_else(singular)?.l();
    let c = l.transpose() * f * &l;
    let c = 0.5 * (&c + c.transpose());
    let eig = SymmetricEigen::new(c);
    if eig.eigenvalues.iter().any(|v| !(v.is_finite() && *v > 0.0)) {
        return Err(BladeError::Numerical(
            "flexibility matrix is not positive definite".to_owned(),
        ));
    }
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by(|&i, &j| eig.eigenvalues[j].total_cmp(&eig.eigenvalues[i]));
    let x = l
        .transpose()
        .solve_upper_triangular(&eig.eigenvectors)
        .ok_or_else(singular)?;
    Ok((
        order.iter().map(|&i| 1.0 / eig.eigenvalues[i]).collect(),
        DMatrix::from_fn(n, n, |r, c| x[(r, order[c])]),
    ))
}

/// Solves A x = l B x with B symmetric positive definite (`None` if B is not): unsorted
/// eigenvalues and eigenvectors with X^T B X = I.
fn definite_pencil(a: &DMatrix<f64>, b: &DMatrix<f64>) -> Result<Option<EigenPairs>, BladeError> {
    let n = b.nrows();
    let d: Vec<f64> = (0..n)
        .map(|i| {
            let v = b[(i, i)];
            if v > 0.0 { 1.0 / v.sqrt() } else { 1.0 }
        })
        .collect();
    let bs = DMatrix::from_fn(n, n, |i, j| 0.5 * (b[(i, j)] + b[(j, i)]) * d[i] * d[j]);
    let as_ = DMatrix::from_fn(n, n, |i, j| 0.5 * (a[(i, j)] + a[(j, i)]) * d[i] * d[j]);
    let Some(chol) = bs.cholesky() else {
        return Ok(None);
    };
    let singular = || BladeError::Numerical("singular Cholesky factor".to_owned());
    let l = chol.l();
    let la = l.solve_lower_triangular(&as_).ok_or_else(singular)?;
    let c = l
        .solve_lower_triangular(&la.transpose())
        .ok_or_else(singular)?;
    let c = 0.5 * (&c + c.transpose());
    let eig = SymmetricEigen::new(c);
    let x = l
        .transpose()
        .solve_upper_triangular(&eig.eigenvectors)
        .ok_or_else(singular)?;
    let x = DMatrix::from_fn(n, n, |r, c| x[(r, c)] * d[r]);
    let values: Vec<f64> = eig.eigenvalues.iter().copied().collect();
    if values.iter().any(|v| !v.is_finite()) || x.iter().any(|v| !v.is_finite()) {
        return Err(BladeError::Numerical(
            "eigenproblem produced non-finite values".to_owned(),
        ));
    }
    Ok(Some((values, x)))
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
    fn negative_stiffness_is_reported() {
        let m = DMatrix::identity(2, 2);
        let k = DMatrix::from_row_slice(2, 2, &[-1.0, 0.0, 0.0, 4.0]);
        let (l, x) = generalized_eigen(&k, &m).expect("eig");
        assert!((l[0] + 1.0).abs() < 1e-15 && (l[1] - 4.0).abs() < 1e-15);
        assert!((x[(0, 0)].abs() - 1.0).abs() < 1e-15);
    }

    #[test]
    fn indefinite_mass_is_an_error() {
        let m = DMatrix::from_row_slice(2, 2, &[1.0, 2.0, 2.0, 1.0]);
        let k = DMatrix::identity(2, 2);
        assert!(generalized_eigen(&k, &m).is_err());
    }
}
