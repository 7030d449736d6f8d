//! Block matrices and balanced realisations (state bases in which solvers are well scaled).

use nalgebra::DMatrix;

use super::StateSpace;
use super::stability::spectral_abscissa;

/// Block matrix from a grid of blocks; every row of blocks must have matching heights.
pub fn block(rows: &[&[&DMatrix<f64>]]) -> DMatrix<f64> {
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

/// Balanced realisation of a stable continuous system (equal, diagonal controllability and
/// observability Gramians, python-control `balred` without truncation): a well-scaled state
/// basis for the LMI and Riccati solvers. Falls back to the input system when it is unstable
/// or a Gramian is not positive definite.
pub fn balanced_realization(sys: &StateSpace) -> StateSpace {
    let attempt = || -> Option<StateSpace> {
        if sys.dt.is_some() || spectral_abscissa(&sys.a) >= 0.0 {
            return None;
        }
        let wc = super::lyap(&sys.a, &(&sys.b * sys.b.transpose())).ok()?;
        let wo = super::lyap(&sys.a.transpose(), &(sys.c.transpose() * &sys.c)).ok()?;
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn balanced_gramians_are_equal_and_the_transfer_function_is_kept() {
        let a = DMatrix::from_row_slice(2, 2, &[0.0, 1.0, -400.0, -2.0]);
        let sys = StateSpace::new(
            a,
            DMatrix::from_row_slice(2, 1, &[0.0, 1e3]),
            DMatrix::from_row_slice(1, 2, &[1e-3, 0.0]),
            DMatrix::zeros(1, 1),
            None,
        )
        .unwrap();
        let b = balanced_realization(&sys);
        let wc = crate::lti::lyap(&b.a, &(&b.b * b.b.transpose())).unwrap();
        let wo = crate::lti::lyap(&b.a.transpose(), &(b.c.transpose() * &b.c)).unwrap();
        assert!((&wc - &wo).norm() < 1e-9 * wc.norm());
        assert!(wc[(0, 1)].abs() < 1e-9 * wc.norm());
        let g0 = sys.dcgain().unwrap()[(0, 0)];
        assert!((b.dcgain().unwrap()[(0, 0)] - g0).abs() < 1e-12 * g0.abs());
        let blk = block(&[&[&DMatrix::identity(1, 1), &DMatrix::zeros(1, 2)]]);
        assert_eq!(blk.shape(), (1, 3));
    }
}
