//! Block matrices and balanced realisations (state bases in which solvers are well scaled).

use nalgebra::DMatrix;

use super::stability::spectral_abscissa;
use super::{ControlError, StateSpace};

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

/// State-space realisation of the SISO transfer function `num(s) / den(s)` (or of `z` when
/// `dt` is set), coefficients in descending powers: the controllable canonical form of
/// scipy's `tf2ss`. Leading zeros of `num` are dropped; the function must be proper.
///
/// Errors: an empty or zero denominator, non-finite coefficients, or `num` of higher degree
/// than `den`.
pub fn tf2ss(num: &[f64], den: &[f64], dt: Option<f64>) -> Result<StateSpace, ControlError> {
    if num.iter().chain(den).any(|v| !v.is_finite()) {
        return Err(ControlError::NonFinite("transfer function coefficients"));
    }
    let den: Vec<f64> = den.iter().copied().skip_while(|v| *v == 0.0).collect();
    let num: Vec<f64> = num.iter().copied().skip_while(|v| *v == 0.0).collect();
    let Some(&lead) = den.first() else {
        return Err(ControlError::Argument(
            "transfer function: the denominator is zero".into(),
        ));
    };
    let n = den.len() - 1;
    if num.len() > den.len() {
        return Err(ControlError::Argument(format!(
            "transfer function: the numerator has degree {}, the denominator {n}; a controller \
             must be proper",
            num.len() - 1
        )));
    }
    // num padded to den's length, both divided by den's leading coefficient.
    let mut b = vec![0.0; den.len() - num.len()];
    b.extend(num.iter().map(|v| v / lead));
    let a: Vec<f64> = den.iter().map(|v| v / lead).collect();
    let d = b[0];
    let am = DMatrix::from_fn(n, n, |i, j| {
        if i == 0 {
            -a[j + 1]
        } else if j + 1 == i {
            1.0
        } else {
            0.0
        }
    });
    let bm = DMatrix::from_fn(n, 1, |i, _| if i == 0 { 1.0 } else { 0.0 });
    let cm = DMatrix::from_fn(1, n, |_, j| b[j + 1] - d * a[j + 1]);
    StateSpace::new(am, bm, cm, DMatrix::from_element(1, 1, d), dt)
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
    fn tf2ss_has_the_transfer_function() {
        // (2 s^2 + 3 s + 5) / (4 s^2 + 2 s + 8) at a few frequencies, evaluated directly.
        let (num, den) = ([0.0, 2.0, 3.0, 5.0], [4.0, 2.0, 8.0]);
        let sys = tf2ss(&num, &den, None).unwrap();
        assert_eq!(sys.nstates(), 2);
        let f = crate::lti::FrequencyEvaluator::new(&sys).unwrap();
        for w in [0.0, 0.3, 1.4, 10.0, 1e3] {
            let s = nalgebra::Complex::new(0.0, w);
            let poly = |c: &[f64]| {
                c.iter()
                    .fold(nalgebra::Complex::new(0.0, 0.0), |acc, v| acc * s + v)
            };
            let want = poly(&num) / poly(&den);
            let got = f.response_siso(w, 0, 0);
            assert!(
                (got - want).norm() <= 1e-12 * want.norm(),
                "w {w}: {got} vs {want}"
            );
        }
        // A static gain, a discrete one, and what is refused.
        assert_eq!(tf2ss(&[3.0], &[2.0], None).unwrap().d[(0, 0)], 1.5);
        assert_eq!(
            tf2ss(&[1.0], &[1.0, -0.5], Some(0.01)).unwrap().dt,
            Some(0.01)
        );
        assert!(tf2ss(&[1.0, 0.0, 0.0], &[1.0, 1.0], None).is_err());
        assert!(tf2ss(&[1.0], &[0.0, 0.0], None).is_err());
        assert!(tf2ss(&[f64::NAN], &[1.0], None).is_err());
    }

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
