//! Multiplicative uncertainty of a reduced-order model (thesis eq 4.7).

use super::BladeError;
use crate::lti::{FrequencyEvaluator, StateSpace};
use crate::validate::check_range;

/// |Delta_m(j w)| = |(P_full - P_reduced) / P_reduced| (eq 4.7) at each frequency (Hz), for
/// input 0 to output 0 of both systems (same actuator and sensor location), evaluated with the
/// toolkit's [`FrequencyEvaluator`].
pub fn multiplicative_uncertainty(
    full: &StateSpace,
    reduced: &StateSpace,
    freqs_hz: &[f64],
) -> Result<Vec<f64>, BladeError> {
    for (sys, what) in [(full, "full"), (reduced, "reduced")] {
        if sys.ninputs() == 0 || sys.noutputs() == 0 {
            return Err(BladeError::Numerical(format!(
                "Delta_m needs an input and an output of the {what} model"
            )));
        }
    }
    let (ef, er) = (
        FrequencyEvaluator::new(full)?,
        FrequencyEvaluator::new(reduced)?,
    );
    freqs_hz
        .iter()
        .map(|&f| {
            check_range("freq_hz", f, 0.0, 1.0e7, "Hz")?;
            let w = std::f64::consts::TAU * f;
            let (pf, pr) = (ef.response_siso(w, 0, 0), er.response_siso(w, 0, 0));
            let finite = pf.re.is_finite() && pf.im.is_finite() && pr.re.is_finite();
            if !finite || pr.norm() == 0.0 {
                return Err(BladeError::Numerical(format!(
                    "the reduced model has a transmission zero or a pole at {f} Hz: Delta_m is unbounded"
                )));
            }
            Ok(((pf - pr) / pr).norm())
        })
        .collect()
}
