//! Multiplicative uncertainty of a reduced-order model (thesis eq 4.7).

use nalgebra::{Complex, DMatrix, DVector};

use super::BladeError;
use crate::lti::StateSpace;
use crate::validate::check_range;

/// Frequency response of a continuous system from input 0 to output 0 at `freq_hz`:
/// C (j w I - A)^-1 B + D, by a complex LU solve (small systems).
pub fn frequency_response_siso(sys: &StateSpace, freq_hz: f64) -> Result<Complex<f64>, BladeError> {
    check_range("freq_hz", freq_hz, 0.0, 1.0e7, "Hz")?;
    if sys.ninputs() == 0 || sys.noutputs() == 0 {
        return Err(BladeError::Numerical(
            "frequency response needs at least one input and one output".to_owned(),
        ));
    }
    let n = sys.nstates();
    let jw = Complex::new(0.0, 2.0 * std::f64::consts::PI * freq_hz);
    let d = Complex::new(sys.d[(0, 0)], 0.0);
    if n == 0 {
        return Ok(d);
    }
    let m = DMatrix::from_fn(n, n, |i, j| {
        let a = Complex::new(-sys.a[(i, j)], 0.0);
        if i == j { a + jw } else { a }
    });
    let b = DVector::from_fn(n, |i, _| Complex::new(sys.b[(i, 0)], 0.0));
    let x = m.lu().solve(&b).ok_or_else(|| {
        BladeError::Numerical(format!("j w I - A is singular at {freq_hz} Hz (a pole)"))
    })?;
    let y: Complex<f64> = (0..n).map(|i| x[i] * sys.c[(0, i)]).sum();
    Ok(y + d)
}

/// |Delta_m(j w)| = |(P_full - P_reduced) / P_reduced| (eq 4.7) at each frequency, for input
/// 0 to output 0 of both systems (same actuator and sensor location).
pub fn multiplicative_uncertainty(
    full: &StateSpace,
    reduced: &StateSpace,
    freqs_hz: &[f64],
) -> Result<Vec<f64>, BladeError> {
    freqs_hz
        .iter()
        .map(|&f| {
            let pf = frequency_response_siso(full, f)?;
            let pr = frequency_response_siso(reduced, f)?;
            if pr.norm() == 0.0 {
                return Err(BladeError::Numerical(format!(
                    "reduced model has a transmission zero at {f} Hz: Delta_m is unbounded"
                )));
            }
            Ok(((pf - pr) / pr).norm())
        })
        .collect()
}
