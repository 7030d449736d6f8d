//! Electromagnet coil behind the current driver (thesis section 5.2: R = 0.7 ohm,
//! L = 1.12 mH, Advanced Motion Controls MC1XAZ01 current driver, 0..17 A).
//!
//! The driver is modelled as a first-order lag of the coil time constant `tau = L / R`
//! (1.6 ms) towards the commanded current, clamped to the driver range; the step is the exact
//! solution over `dt` for a command held constant (zero-order hold).

use serde::{Deserialize, Serialize};

use super::ActuatorError;
use crate::validate::check_range;

/// Coil and current driver.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields, default)]
pub struct Coil {
    /// Coil resistance (ohm): 0.7 ohm (section 5.2).
    pub resistance_ohm: f64,
    /// Coil inductance (H): 1.12 mH (section 5.2).
    pub inductance_h: f64,
    /// Smallest driver current (A): 0 A (section 5.2, "0-17A range"; the magnet only pulls).
    pub min_current_a: f64,
    /// Largest driver current (A): 17 A (section 5.2).
    pub max_current_a: f64,
}

impl Default for Coil {
    fn default() -> Self {
        Self {
            resistance_ohm: 0.7,
            inductance_h: 1.12e-3,
            min_current_a: 0.0,
            max_current_a: 17.0,
        }
    }
}

impl Coil {
    /// Checks the parameters.
    pub fn validate(&self) -> Result<(), ActuatorError> {
        check_range("resistance_ohm", self.resistance_ohm, 1e-6, 1e3, "ohm")?;
        check_range("inductance_h", self.inductance_h, 1e-9, 10.0, "H")?;
        check_range(
            "min_current_a",
            self.min_current_a,
            0.0,
            self.max_current_a,
            "A",
        )?;
        check_range("max_current_a", self.max_current_a, 0.0, 100.0, "A")?;
        Ok(())
    }

    /// Time constant `tau = L / R` (s): 1.6 ms with the thesis values.
    pub fn time_constant_s(&self) -> f64 {
        self.inductance_h / self.resistance_ohm
    }

    /// The command the driver can follow: clamped to its range; NaN gives the minimum.
    pub fn clamp_command_a(&self, command_a: f64) -> f64 {
        if command_a.is_nan() {
            self.min_current_a
        } else {
            command_a.clamp(self.min_current_a, self.max_current_a)
        }
    }

    /// The fraction `1 - exp(-dt / tau)` by which the current closes on its command over one
    /// step of `dt_s` (precomputed by the engine; [`Self::advance_a`] uses it).
    pub fn step_fraction(&self, dt_s: f64) -> f64 {
        let dt = if dt_s.is_finite() { dt_s.max(0.0) } else { 0.0 };
        1.0 - (-dt / self.time_constant_s()).exp()
    }

    /// Exact step of `di/dt = (i_cmd - i) / tau` with the (clamped) command held, given the
    /// step's [`Self::step_fraction`]: `i_next = i + (i_cmd - i) (1 - exp(-dt / tau))`.
    #[inline]
    pub fn advance_a(&self, current_a: f64, command_a: f64, step_fraction: f64) -> f64 {
        let target = self.clamp_command_a(command_a);
        let i = if current_a.is_finite() {
            current_a
        } else {
            target
        };
        i + (target - i) * step_fraction
    }

    /// Exact step of `di/dt = (i_cmd - i) / tau` over `dt_s` with the (clamped) command held:
    /// `i_next = i_cmd + (i - i_cmd) exp(-dt / tau)`.
    pub fn step_current_a(&self, current_a: f64, command_a: f64, dt_s: f64) -> f64 {
        self.advance_a(current_a, command_a, self.step_fraction(dt_s))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn time_constant_is_1_6_ms() {
        assert!((Coil::default().time_constant_s() - 1.6e-3).abs() < 1e-12);
    }

    #[test]
    fn exact_step_composes_and_matches_closed_form() {
        let c = Coil::default();
        // Two half steps equal one full step (exact discretisation).
        let one = c.step_current_a(1.0, 5.0, 1e-3);
        let two = c.step_current_a(c.step_current_a(1.0, 5.0, 0.5e-3), 5.0, 0.5e-3);
        assert!((one - two).abs() < 1e-13);
        // After one time constant 63.2 % of the step is reached.
        let i = c.step_current_a(0.0, 10.0, 1.6e-3);
        assert!((i - 10.0 * (1.0 - (-1.0f64).exp())).abs() < 1e-12);
        // Driver range 0..17 A.
        assert!((c.step_current_a(0.0, 100.0, 1.0) - 17.0).abs() < 1e-9);
        assert!(c.step_current_a(3.0, -5.0, 1.0).abs() < 1e-9);
        assert_eq!(
            c.step_current_a(3.0, f64::NAN, 1.0),
            c.step_current_a(3.0, 0.0, 1.0)
        );
    }
}
