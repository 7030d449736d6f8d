//! Dense linear-algebra building blocks the control toolkit needs and nalgebra does not offer:
//! balancing, quasi-triangular Lyapunov/Stein solvers, eigenvalues without panics.

use nalgebra::{Complex, DMatrix, DVector, linalg::Schur};

use super::ControlError;

/// Real Schur form `M = Q T Q'` (T quasi upper triangular), without panicking on failure.
pub(crate) fn schur(m: &DMatrix<f64>) -> Result<(DMatrix<f64>, DMatrix<f64>), ControlError> {
    if m.iter().any(|v| !v.is_finite()) {
        return Err(ControlError::NonFinite("Schur input"));
    }
    Schur::try_new(m.clone(), f64::EPSILON, 100_000)
        .map(Schur::unpack)
        .ok_or_else(|| ControlError::NotConverged("real Schur (QR) iteration".into()))
}

/// Eigenvalues of a square matrix (after balancing), in the order the Schur form gives them.
/// A matrix with a non-finite entry is an error (balancing it would not terminate).
pub(crate) fn eigenvalues(m: &DMatrix<f64>) -> Result<Vec<Complex<f64>>, ControlError> {
    if m.nrows() == 0 {
        return Ok(Vec::new());
    }
    if m.iter().any(|v| !v.is_finite()) {
        return Err(ControlError::NonFinite("eigenvalue input"));
    }
    let d = balance(m);
    let mb = scale_similarity(m, &d);
    let s = Schur::try_new(mb, f64::EPSILON, 100_000)
        .ok_or_else(|| ControlError::NotConverged("eigenvalue (QR) iteration".into()))?;
    Ok(s.complex_eigenvalues().iter().copied().collect())
}

/// Diagonal balancing of a square matrix (Parlett-Reinsch, powers of 2, no permutations, as
/// LAPACK `dgebal` with job 'S'): returns `d` such that `diag(d)^-1 M diag(d)` has rows and
/// columns of similar norms. Powers of two keep the scaling exact.
pub(crate) fn balance(m: &DMatrix<f64>) -> DVector<f64> {
    let n = m.nrows();
    let mut d = DVector::from_element(n, 1.0);
    let mut b = m.clone();
    let radix = 2.0_f64;
    for _sweep in 0..100 {
        let mut converged = true;
        for i in 0..n {
            let mut c = 0.0;
            let mut r = 0.0;
            for j in 0..n {
                if j != i {
                    c += b[(j, i)].abs();
                    r += b[(i, j)].abs();
                }
            }
            if c == 0.0 || r == 0.0 {
                continue;
            }
            let s = c + r;
            let mut f = 1.0;
            let mut cc = c;
            let mut rr = r;
            while cc < rr / radix {
                cc *= radix;
                rr /= radix;
                f *= radix;
            }
            while cc >= rr * radix {
                cc /= radix;
                rr *= radix;
                f /= radix;
            }
            if (cc + rr) < 0.95 * s {
                converged = false;
                d[i] *= f;
                for j in 0..n {
                    b[(i, j)] /= f;
                    b[(j, i)] *= f;
                }
            }
        }
        if converged {
            break;
        }
    }
    d
}

/// `diag(d)^-1 M diag(d)`.
pub(crate) fn scale_similarity(m: &DMatrix<f64>, d: &DVector<f64>) -> DMatrix<f64> {
    DMatrix::from_fn(m.nrows(), m.ncols(), |i, j| m[(i, j)] * d[j] / d[i])
}

/// Diagonal blocks (start, size) of a quasi upper triangular matrix.
fn blocks(t: &DMatrix<f64>) -> Vec<(usize, usize)> {
    let n = t.nrows();
    let mut out = Vec::new();
    let mut i = 0;
    while i < n {
        if i + 1 < n && t[(i + 1, i)] != 0.0 {
            out.push((i, 2));
            i += 2;
        } else {
            out.push((i, 1));
            i += 1;
        }
    }
    out
}

/// Solves the small Kronecker system `M vec(Y) = vec(R)` (at most 4 x 4).
fn small_solve(
    m: DMatrix<f64>,
    r: &DMatrix<f64>,
    what: &str,
) -> Result<DMatrix<f64>, ControlError> {
    let (p, q) = r.shape();
    let rhs = DVector::from_iterator(p * q, r.iter().copied());
    let sol = m
        .full_piv_lu()
        .solve(&rhs)
        .filter(|s| s.iter().all(|v| v.is_finite()))
        .ok_or_else(|| ControlError::Singular(what.to_owned()))?;
    Ok(DMatrix::from_column_slice(p, q, sol.as_slice()))
}

/// Solves `T Y + Y T' = F` for quasi upper triangular `T` (Bartels-Stewart back substitution).
pub(crate) fn tri_lyap(t: &DMatrix<f64>, f: &DMatrix<f64>) -> Result<DMatrix<f64>, ControlError> {
    let n = t.nrows();
    let bl = blocks(t);
    let mut y = DMatrix::<f64>::zeros(n, n);
    for &(j0, bj) in bl.iter().rev() {
        let tjj = t.view((j0, j0), (bj, bj)).clone_owned();
        // F_{:,J} - sum_{L>J} Y_{:,L} T_{J,L}'
        let mut col = f.columns(j0, bj).clone_owned();
        if j0 + bj < n {
            let yl = y.columns(j0 + bj, n - j0 - bj);
            let tjl = t.view((j0, j0 + bj), (bj, n - j0 - bj));
            col -= yl * tjl.transpose();
        }
        for &(i0, bi) in bl.iter().rev() {
            let tii = t.view((i0, i0), (bi, bi)).clone_owned();
            let mut rhs = col.rows(i0, bi).clone_owned();
            if i0 + bi < n {
                let tik = t.view((i0, i0 + bi), (bi, n - i0 - bi));
                let ykj = y.view((i0 + bi, j0), (n - i0 - bi, bj));
                rhs -= tik * ykj;
            }
            let m = DMatrix::identity(bj, bj).kronecker(&tii)
                + tjj.kronecker(&DMatrix::identity(bi, bi));
            let yij = small_solve(
                m,
                &rhs,
                "Lyapunov equation: A has eigenvalues with l_i + l_j = 0",
            )?;
            y.view_mut((i0, j0), (bi, bj)).copy_from(&yij);
        }
    }
    Ok(y)
}

/// Solves `T Y T' - Y = F` for quasi upper triangular `T` (Stein equation, O(n^3)).
pub(crate) fn tri_stein(t: &DMatrix<f64>, f: &DMatrix<f64>) -> Result<DMatrix<f64>, ControlError> {
    let n = t.nrows();
    let bl = blocks(t);
    let mut y = DMatrix::<f64>::zeros(n, n);
    for &(j0, bj) in bl.iter().rev() {
        let tjj = t.view((j0, j0), (bj, bj)).clone_owned();
        // R_J = sum_{L>J} Y_{:,L} T_{J,L}',  rhs0 = F_{:,J} - T R_J
        let mut col = f.columns(j0, bj).clone_owned();
        if j0 + bj < n {
            let yl = y.columns(j0 + bj, n - j0 - bj);
            let tjl = t.view((j0, j0 + bj), (bj, n - j0 - bj));
            let rj = yl * tjl.transpose();
            col -= t * rj;
        }
        // V_K = Y_KJ T_JJ' for computed row blocks
        let mut v = DMatrix::<f64>::zeros(n, bj);
        for &(i0, bi) in bl.iter().rev() {
            let tii = t.view((i0, i0), (bi, bi)).clone_owned();
            let mut rhs = col.rows(i0, bi).clone_owned();
            if i0 + bi < n {
                let tik = t.view((i0, i0 + bi), (bi, n - i0 - bi));
                let vk = v.rows(i0 + bi, n - i0 - bi);
                rhs -= tik * vk;
            }
            let m = tjj.kronecker(&tii) - DMatrix::identity(bi * bj, bi * bj);
            let yij = small_solve(
                m,
                &rhs,
                "Stein equation: A has eigenvalues with l_i l_j = 1",
            )?;
            v.rows_mut(i0, bi).copy_from(&(&yij * tjj.transpose()));
            y.view_mut((i0, j0), (bi, bj)).copy_from(&yij);
        }
    }
    Ok(y)
}

/// `(M + M') / 2`.
pub(crate) fn symmetrize(m: &DMatrix<f64>) -> DMatrix<f64> {
    (m + m.transpose()) * 0.5
}

/// Checks that a matrix is square of size `n` and finite.
pub(crate) fn check_square(
    name: &'static str,
    m: &DMatrix<f64>,
    n: usize,
) -> Result<(), ControlError> {
    if m.nrows() != n || m.ncols() != n {
        return Err(ControlError::Dimension(format!(
            "{name} is {}x{}, must be {n}x{n}",
            m.nrows(),
            m.ncols()
        )));
    }
    if m.iter().any(|v| !v.is_finite()) {
        return Err(ControlError::NonFinite(name));
    }
    Ok(())
}

/// Checks a matrix shape and finiteness.
pub(crate) fn check_shape(
    name: &'static str,
    m: &DMatrix<f64>,
    rows: usize,
    cols: usize,
) -> Result<(), ControlError> {
    if m.nrows() != rows || m.ncols() != cols {
        return Err(ControlError::Dimension(format!(
            "{name} is {}x{}, must be {rows}x{cols}",
            m.nrows(),
            m.ncols()
        )));
    }
    if m.iter().any(|v| !v.is_finite()) {
        return Err(ControlError::NonFinite(name));
    }
    Ok(())
}

/// Inverse via LU, with a singularity check on the reciprocal condition estimate.
pub(crate) fn inverse(m: &DMatrix<f64>, what: &str) -> Result<DMatrix<f64>, ControlError> {
    let inv = m
        .clone()
        .try_inverse()
        .filter(|x| x.iter().all(|v| v.is_finite()))
        .ok_or_else(|| ControlError::Singular(what.to_owned()))?;
    let cond = m.norm() * inv.norm();
    if cond.is_nan() || cond >= 1e15 {
        return Err(ControlError::Singular(format!(
            "{what} (condition number {cond:.1e})"
        )));
    }
    Ok(inv)
}
