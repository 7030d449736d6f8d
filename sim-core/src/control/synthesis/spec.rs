//! The `controller` section of presets and scenarios: which synthesis, which weights.

use serde::{Deserialize, Serialize};

use crate::validate::{RangeError, check_range};

/// Synthesis method.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Method {
    /// Mixed H2/Hinf output feedback by LMIs (thesis chapter 4, MATLAB `hinfmix`).
    Mixed,
    /// Hinf central controller by Riccati equations (Glover-Doyle), gamma iteration.
    Hinf,
    /// LQG with the positive-current switching algorithm (section 5.6).
    Lqg,
    /// No control.
    Off,
}

/// A weighting filter of (4.6), (4.12), (4.14).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "lowercase", deny_unknown_fields)]
pub enum WeightFilter {
    /// `gain (s^2 + 2 zeta_num w_num s + w_num^2) / (s^2 + 2 zeta_den w_den s + w_den^2)`,
    /// times `w_r / (s + w_r)` when `rolloff_rad_s` is set; frequencies default to the last
    /// controlled mode (numerator) and the first neglected mode (denominator), section 4.2.
    Modal {
        /// Gain k.
        gain: f64,
        /// Numerator damping (assumed; not given in the thesis).
        zeta_num: f64,
        /// Denominator damping (assumed; not given in the thesis).
        zeta_den: f64,
        /// Numerator frequency, rad/s (`null` = last controlled mode).
        #[serde(default)]
        omega_num_rad_s: Option<f64>,
        /// Denominator frequency, rad/s (`null` = first neglected mode).
        #[serde(default)]
        omega_den_rad_s: Option<f64>,
        /// Optional first-order roll-off corner, rad/s (`null` = none). Makes the weight
        /// strictly proper, which the Riccati Hinf design needs where the weighted signal has a
        /// feedthrough from the noise (D11 = 0).
        #[serde(default)]
        rolloff_rad_s: Option<f64>,
    },
    /// `gain sigma / (s + omega)`.
    LowPass {
        /// Gain k.
        gain: f64,
        /// Numerator constant sigma of (4.6).
        sigma: f64,
        /// Corner frequency, rad/s.
        omega_rad_s: f64,
    },
}

/// Weights of a Design-1/2/3 generalised plant (on the plant normalised to unit static gain).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WeightSpec {
    /// Noise scaling epsilon of (4.4).
    pub epsilon: f64,
    /// W1.
    pub w1: WeightFilter,
    /// W2.
    pub w2: WeightFilter,
    /// We.
    pub we: WeightFilter,
}

/// LQG weights for the switching controller (5.15, 5.19), on the reduced model with states
/// scaled as (omega q, q_dot).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LqgSpec {
    /// State weight on the displacement-like states, relative to the measured output: Q =
    /// q_output C^T C + q_velocity I_v (assumed structure).
    pub q_output: f64,
    /// State weight on the velocity states.
    pub q_velocity: f64,
    /// Input weight R.
    pub r: f64,
    /// Process noise spectrum W (enters through the disturbance input, Gamma = B_d).
    pub process_noise: f64,
    /// Measurement noise spectrum V.
    pub measurement_noise: f64,
}

fn default_design() -> u8 {
    1
}
fn default_rate() -> f64 {
    2000.0
}
fn one() -> f64 {
    1.0
}
fn default_modes() -> usize {
    2
}
fn default_backoff() -> f64 {
    0.05
}
fn yes() -> bool {
    true
}

/// The `controller` section of a preset: method, weighting design, objective weights, rate.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ControllerSpec {
    /// Synthesis method.
    pub method: Method,
    /// Weighting structure 1, 2 or 3 (thesis 4.2); default 1.
    #[serde(default = "default_design")]
    pub design: u8,
    /// Controller sample rate, Hz; default 2000 (dSpace 1104 class).
    #[serde(default = "default_rate")]
    pub sample_rate_hz: f64,
    /// Weight of `||T_inf||^2` in (4.2); default 1.
    #[serde(default = "one")]
    pub alpha: f64,
    /// Weight of `||T_2||^2` in (4.2); default 1.
    #[serde(default = "one")]
    pub beta: f64,
    /// Modes of the design model; default 2.
    #[serde(default = "default_modes")]
    pub reduced_modes: usize,
    /// Relative back-off of the optimal bounds before reconstruction; default 0.05.
    #[serde(default = "default_backoff")]
    pub backoff: f64,
    /// Weights; `None` = the defaults of the design, placed at the plant's modes.
    #[serde(default)]
    pub weights: Option<WeightSpec>,
    /// LQG weights; `None` = defaults.
    #[serde(default)]
    pub lqg: Option<LqgSpec>,
    /// Switching (positive-current) algorithm for LQG, Cases I-IV (5.24-5.29); default true.
    #[serde(default = "yes")]
    pub positive_current: bool,
    /// Name of a precomputed design in `assets/controllers/` to use instead of synthesis.
    #[serde(default)]
    pub shipped: Option<String>,
}

impl WeightFilter {
    /// Checks every parameter (`field` prefixes the names in the error, e.g. `weights.w1`).
    /// Ranges: gains 0 to 1e6, damping 1e-4 to 10, frequencies 1e-2 to 1e7 rad/s, sigma 0 to
    /// 1e7 (wide enough for any sensible weight, narrow enough to keep the plant finite).
    pub fn validate(&self, field: &str) -> Result<(), RangeError> {
        match *self {
            Self::Modal {
                gain,
                zeta_num,
                zeta_den,
                omega_num_rad_s,
                omega_den_rad_s,
                rolloff_rad_s,
            } => {
                check_range(&format!("{field}.gain"), gain, 0.0, 1e6, "")?;
                check_range(&format!("{field}.zeta_num"), zeta_num, 1e-4, 10.0, "")?;
                check_range(&format!("{field}.zeta_den"), zeta_den, 1e-4, 10.0, "")?;
                for (name, w) in [
                    ("omega_num_rad_s", omega_num_rad_s),
                    ("omega_den_rad_s", omega_den_rad_s),
                    ("rolloff_rad_s", rolloff_rad_s),
                ] {
                    if let Some(w) = w {
                        check_range(&format!("{field}.{name}"), w, 1e-2, 1e7, "rad/s")?;
                    }
                }
            }
            Self::LowPass {
                gain,
                sigma,
                omega_rad_s,
            } => {
                check_range(&format!("{field}.gain"), gain, 0.0, 1e6, "")?;
                check_range(&format!("{field}.sigma"), sigma, 0.0, 1e7, "")?;
                check_range(
                    &format!("{field}.omega_rad_s"),
                    omega_rad_s,
                    1e-2,
                    1e7,
                    "rad/s",
                )?;
            }
        }
        Ok(())
    }
}

impl WeightSpec {
    /// Checks epsilon (1e-6 to 1e3) and the three filters; errors are prefixed with `field`.
    pub fn validate(&self, field: &str) -> Result<(), RangeError> {
        check_range(&format!("{field}.epsilon"), self.epsilon, 1e-6, 1e3, "")?;
        self.w1.validate(&format!("{field}.w1"))?;
        self.w2.validate(&format!("{field}.w2"))?;
        self.we.validate(&format!("{field}.we"))
    }
}

impl LqgSpec {
    /// Checks the weights: state weights and process noise 0 to 1e15, R and the measurement
    /// noise 1e-15 to 1e15 (both must be positive for the Riccati equations to be solvable).
    pub fn validate(&self, field: &str) -> Result<(), RangeError> {
        for (name, v) in [
            ("q_output", self.q_output),
            ("q_velocity", self.q_velocity),
            ("process_noise", self.process_noise),
        ] {
            check_range(&format!("{field}.{name}"), v, 0.0, 1e15, "")?;
        }
        check_range(&format!("{field}.r"), self.r, 1e-15, 1e15, "")?;
        check_range(
            &format!("{field}.measurement_noise"),
            self.measurement_noise,
            1e-15,
            1e15,
            "",
        )?;
        Ok(())
    }
}

impl ControllerSpec {
    /// A spec with every default for `method`.
    pub fn new(method: Method) -> Self {
        Self {
            method,
            design: 1,
            sample_rate_hz: 2000.0,
            alpha: 1.0,
            beta: 1.0,
            reduced_modes: 2,
            backoff: 0.05,
            weights: None,
            lqg: None,
            positive_current: true,
            shipped: None,
        }
    }

    /// Checks the ranges of every field (errors name field, value and range).
    pub fn validate(&self) -> Result<(), RangeError> {
        check_range("controller.design", f64::from(self.design), 1.0, 3.0, "")?;
        check_range(
            "controller.sample_rate_hz",
            self.sample_rate_hz,
            100.0,
            1e6,
            "Hz",
        )?;
        check_range("controller.alpha", self.alpha, 0.0, 1e12, "")?;
        check_range("controller.beta", self.beta, 0.0, 1e12, "")?;
        check_range(
            "controller.reduced_modes",
            self.reduced_modes as f64,
            1.0,
            10.0,
            "",
        )?;
        check_range("controller.backoff", self.backoff, 0.0, 1.0, "")?;
        if let Some(w) = &self.weights {
            w.validate("controller.weights")?;
        }
        if let Some(l) = &self.lqg {
            l.validate("controller.lqg")?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::control::synthesis::design::default_weights;
    use crate::control::synthesis::lqg::DEFAULT_LQG;

    #[test]
    fn default_weights_of_every_design_are_valid() {
        for design in 1..=3 {
            let w = default_weights(design, 40.0, 250.0, 700.0);
            assert_eq!(w.validate("weights"), Ok(()), "design {design}");
        }
        assert_eq!(DEFAULT_LQG.validate("lqg"), Ok(()));
    }

    #[test]
    fn bad_weights_name_the_field_and_value() {
        let mut spec = ControllerSpec::new(Method::Mixed);
        let mut w = default_weights(1, 40.0, 250.0, 700.0);
        w.w1 = WeightFilter::LowPass {
            gain: -1.0,
            sigma: 1.0,
            omega_rad_s: 10.0,
        };
        spec.weights = Some(w);
        let err = spec.validate().unwrap_err();
        assert_eq!(err.field, "controller.weights.w1.gain");
        assert_eq!(err.value, -1.0);

        let mut spec = ControllerSpec::new(Method::Lqg);
        spec.lqg = Some(LqgSpec {
            r: 0.0,
            ..DEFAULT_LQG
        });
        let err = spec.validate().unwrap_err();
        assert_eq!(err.field, "controller.lqg.r");
        assert!(
            err.to_string()
                .starts_with("controller.lqg.r = 0 is out of range"),
            "{err}"
        );
    }
}
