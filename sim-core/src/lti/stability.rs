//! Eigenvalue-based stability measures of a state matrix (one eigenvalue path for the crate:
//! the balanced real Schur form of [`super::linalg`]).

use nalgebra::{Complex, DMatrix};

use super::ControlError;

/// Eigenvalues of a real square matrix (balanced real Schur form); an error instead of a
/// panic when the iteration fails or an entry is not finite.
pub fn eigenvalues(a: &DMatrix<f64>) -> Result<Vec<Complex<f64>>, ControlError> {
    super::linalg::eigenvalues(a)
}

/// Largest real part of the eigenvalues of `a` (continuous stability: `< 0` is stable);
/// `+inf` when the eigenvalues cannot be computed, so a failure never passes for stable.
pub fn spectral_abscissa(a: &DMatrix<f64>) -> f64 {
    match eigenvalues(a) {
        Ok(ev) => ev.iter().map(|l| l.re).fold(f64::NEG_INFINITY, f64::max),
        Err(_) => f64::INFINITY,
    }
}

/// Largest eigenvalue modulus of `a` (discrete stability: `< 1` is stable); `+inf` when the
/// eigenvalues cannot be computed.
pub fn spectral_radius(a: &DMatrix<f64>) -> f64 {
    match eigenvalues(a) {
        Ok(ev) => ev.iter().map(|l| l.norm()).fold(0.0, f64::max),
        Err(_) => f64::INFINITY,
    }
}

/// Undamped natural frequencies `|lambda|` (rad/s) of the oscillatory eigenvalues of `a`
/// (those with `Im > 0`), ascending: the resonances of a lightly damped modal plant.
pub fn natural_frequencies_rad_s(a: &DMatrix<f64>) -> Result<Vec<f64>, ControlError> {
    let mut w: Vec<f64> = eigenvalues(a)?
        .iter()
        .filter(|l| l.im > 0.0)
        .map(|l| l.norm())
        .collect();
    w.sort_by(f64::total_cmp);
    Ok(w)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn oscillator_abscissa_radius_and_frequency() {
        // x'' + 2 zeta w x' + w^2 x = 0 with w = 3, zeta = 0.1: Re = -0.3, |lambda| = 3.
        let a = DMatrix::from_row_slice(2, 2, &[0.0, 1.0, -9.0, -0.6]);
        assert!((spectral_abscissa(&a) + 0.3).abs() < 1e-12);
        assert!((spectral_radius(&a) - 3.0).abs() < 1e-12);
        let w = natural_frequencies_rad_s(&a).unwrap();
        assert_eq!(w.len(), 1);
        assert!((w[0] - 3.0).abs() < 1e-12);
        let bad = DMatrix::from_element(2, 2, f64::NAN);
        assert_eq!(spectral_abscissa(&bad), f64::INFINITY);
    }
}
