//! Input validation shared by every module: errors that name the field, the value and the
//! allowed range, so that bad user input never panics and always explains itself.

use thiserror::Error;

pub mod json;

/// A user-supplied value outside its allowed range (or not a finite number).
#[derive(Debug, Clone, PartialEq, Error)]
#[error("{field} = {value} is out of range: allowed {min} to {max}{unit_suffix}", unit_suffix = unit_suffix(unit))]
pub struct RangeError {
    /// Name of the field as the user wrote it (e.g. `load.air_speed_m_s`).
    pub field: String,
    /// The offending value.
    pub value: f64,
    /// Smallest allowed value (inclusive).
    pub min: f64,
    /// Largest allowed value (inclusive).
    pub max: f64,
    /// Unit of the field, or an empty string.
    pub unit: &'static str,
}

fn unit_suffix(unit: &str) -> String {
    if unit.is_empty() {
        String::new()
    } else {
        format!(" {unit}")
    }
}

/// Checks that `value` is finite and lies in `[min, max]`; returns it unchanged if so.
///
/// ```
/// use sim_core::validate::check_range;
/// assert!(check_range("air_speed_m_s", 12.0, 0.0, 30.0, "m/s").is_ok());
/// let err = check_range("air_speed_m_s", 40.0, 0.0, 30.0, "m/s").unwrap_err();
/// assert_eq!(err.to_string(), "air_speed_m_s = 40 is out of range: allowed 0 to 30 m/s");
/// ```
pub fn check_range(
    field: &str,
    value: f64,
    min: f64,
    max: f64,
    unit: &'static str,
) -> Result<f64, RangeError> {
    if value.is_finite() && value >= min && value <= max {
        Ok(value)
    } else {
        Err(RangeError {
            field: field.to_owned(),
            value,
            min,
            max,
            unit,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nan_is_rejected_and_named() {
        let err = check_range("gap_m", f64::NAN, 0.0, 0.01, "m").unwrap_err();
        assert!(err.to_string().starts_with("gap_m = NaN"));
    }

    #[test]
    fn bounds_are_inclusive() {
        assert_eq!(check_range("x", 1.0, 1.0, 2.0, ""), Ok(1.0));
        assert_eq!(check_range("x", 2.0, 1.0, 2.0, ""), Ok(2.0));
        assert!(check_range("x", 2.000_001, 1.0, 2.0, "").is_err());
    }
}
