//! The `controller` section of presets and scenarios: which synthesis, which weights.

use serde::{Deserialize, Serialize};

use crate::validate::{RangeError, check_range};

/// How the controller is made (the `method` of a scenario's `controller` section).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum DesignMethod {
    /// Mixed H2/Hinf output feedback by LMIs (thesis chapter 4, MATLAB `hinfmix`).
    Mixed,
    /// Hinf central controller by Riccati equations (Glover-Doyle), gamma iteration.
    Hinf,
    /// LQG with the positive-current switching algorithm (section 5.6).
    Lqg,
    /// Band-limited direct velocity feedback (not a thesis controller; the classical damping
    /// controller of a flexible structure, kept as a cheap reference).
    #[serde(alias = "velocity_feedback")]
    VelocityFeedback,
    /// The user's own controller `u = K y` ([`ControllerSpec::system`]), designed elsewhere
    /// (python-control, MATLAB) and checked here like the thesis's designs.
    Custom,
    /// No control.
    Off,
}

impl DesignMethod {
    /// Every method, in the order the app lists them.
    pub const ALL: [Self; 6] = [
        Self::Off,
        Self::Mixed,
        Self::Hinf,
        Self::Lqg,
        Self::VelocityFeedback,
        Self::Custom,
    ];

    /// The id used in files, on the command line and in the JS API (`mixed`, `hinf`, `lqg`,
    /// `velocity-feedback`, `custom`, `off`).
    pub fn id(self) -> &'static str {
        match self {
            Self::Mixed => "mixed",
            Self::Hinf => "hinf",
            Self::Lqg => "lqg",
            Self::VelocityFeedback => "velocity-feedback",
            Self::Custom => "custom",
            Self::Off => "off",
        }
    }

    /// Parses an id of [`Self::id`] (old snake_case ids too).
    pub fn from_id(id: &str) -> Option<Self> {
        let id = if id == "velocity_feedback" {
            "velocity-feedback"
        } else {
            id
        };
        Self::ALL.into_iter().find(|m| m.id() == id)
    }

    /// Whether the method uses a weighting design 1 to 3 (mixed and Riccati Hinf).
    pub fn uses_weights(self) -> bool {
        matches!(self, Self::Mixed | Self::Hinf)
    }
}

/// Damping ratio the velocity feedback adds to mode 1 by default (assumed: 10 %, a clearly
/// visible effect).
pub const DEFAULT_VF_ADDED_DAMPING: f64 = 0.1;
/// Default corner of the velocity feedback's filter, Hz. Assumed: 30 Hz, between modes 1 and
/// 2, so that mode 2 (in antiphase at the non-collocated sensor) is rolled off: the former
/// 150 Hz destabilised mode 2 on every blade (closed-loop pole at Re = +1.3 rad/s on the MR
/// patch), which nothing checked before. With 30 Hz: modes 1 / 2 reduced by about 20 / 5 dB.
pub const DEFAULT_VF_FILTER_HZ: f64 = 30.0;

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
        /// (4.8) over the full-order model's band (`null` = off): times a second-order peak
        /// at every full-order mode above the design band, as high as `cover_margin` times
        /// `|Delta_m| / |W|` there and damped as the mode ([`super::weights::weights_state_space`]).
        #[serde(default)]
        cover_margin: Option<f64>,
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
    /// Process noise spectrum W. It enters through the control input, Gamma = B_u (assumed: the
    /// thesis leaves Gamma of (5.14) open).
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
/// The weight of `||T_2||^2` in (4.2): 0.01 (assumed; the thesis gives none: the Hinf part,
/// robustness and disturbance rejection, dominates and the H2 control-cost part regularises).
fn default_beta() -> f64 {
    0.01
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
    pub method: DesignMethod,
    /// Weighting structure 1, 2 or 3 (thesis 4.2); default 1.
    #[serde(default = "default_design")]
    pub design: u8,
    /// Controller sample rate, Hz; default 2000 (dSpace 1104 class).
    #[serde(default = "default_rate")]
    pub sample_rate_hz: f64,
    /// Weight of `||T_inf||^2` in (4.2); default 1.
    #[serde(default = "one")]
    pub alpha: f64,
    /// Weight of `||T_2||^2` in (4.2); default 0.01 (assumed, see `default_beta`).
    #[serde(default = "default_beta")]
    pub beta: f64,
    /// Modes of the design model; default 2.
    #[serde(default = "default_modes")]
    pub reduced_modes: usize,
    /// Relative back-off of the optimal bounds before reconstruction; default 0.05.
    #[serde(default = "default_backoff")]
    pub backoff: f64,
    /// Weights; `None` = the defaults of the design in `weight_set`, placed at the plant's
    /// modes.
    #[serde(default)]
    pub weights: Option<WeightSpec>,
    /// The family of default weights when `weights` is `None`; `None` = the method's own
    /// ([`super::weights::WeightSet::default_for`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub weight_set: Option<super::weights::WeightSet>,
    /// LQG weights; `None` = defaults.
    #[serde(default)]
    pub lqg: Option<LqgSpec>,
    /// Switching (positive-current) algorithm for LQG, Cases I-IV (5.24-5.29); default true.
    /// It applies to a magnet without bias (the square-law command, section 5.6); with a bias
    /// current or a PZT the command takes both signs and the LQG runs linear (assumed).
    #[serde(default = "yes")]
    pub positive_current: bool,
    /// Name of a precomputed design in `assets/controllers/` to use instead of synthesis.
    #[serde(default)]
    pub shipped: Option<String>,
    /// Preset whose plant the controller is designed on (`None`: this scenario's own): the
    /// robustness presets run the nominal controller on their perturbed plant.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub designed_on: Option<String>,
    /// Velocity feedback: damping ratio added to mode 1 (0 to 1); `None` =
    /// [`DEFAULT_VF_ADDED_DAMPING`].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub added_damping_ratio: Option<f64>,
    /// Velocity feedback: corner of the velocity filter, Hz (1 Hz to 0.4 x the sample rate);
    /// `None` = [`DEFAULT_VF_FILTER_HZ`].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub filter_hz: Option<f64>,
    /// The controller of method `custom`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub system: Option<CustomSystem>,
}

/// Largest state count of a custom controller (a guard against pasted nonsense; any
/// observer-based controller of the full-order plant has far fewer).
pub const CUSTOM_MAX_STATES: usize = 200;

/// A user's controller `u = K y`: input the sensor displacement (m), output the command (A of
/// coil current about the bias, or V on the PZT), positive feedback, as `bladesim design
/// --json` exports the thesis's designs (`controller`, `controller_discrete`). Continuous, or
/// discrete at the run's control rate.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(untagged, try_from = "serde_json::Value")]
pub enum CustomSystem {
    /// State space in `bladesim lti`'s SYS.json form.
    StateSpace(crate::lti::SysJson),
    /// A transfer function `num / den` of `s` (or of `z` with `dt`), coefficients in
    /// descending powers.
    TransferFunction(TransferFunctionJson),
}

/// `{"num": [..], "den": [..], "dt": null}`: a SISO transfer function.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TransferFunctionJson {
    /// Numerator coefficients, descending powers.
    pub num: Vec<f64>,
    /// Denominator coefficients, descending powers.
    pub den: Vec<f64>,
    /// Sample time, s (`null`: continuous).
    #[serde(default)]
    pub dt: Option<f64>,
}

impl TryFrom<serde_json::Value> for CustomSystem {
    type Error = String;

    /// A transfer function when the object has `num`, else SYS.json: the error is that form's.
    fn try_from(v: serde_json::Value) -> Result<Self, String> {
        // A string is the text of a MATLAB or python-control call, `"tf([..], [..])"`.
        if let serde_json::Value::String(text) = &v {
            return match super::tf_text::parse_tf_call(text) {
                Some(tf) => tf.map(Self::TransferFunction),
                None => Err(format!(
                    "'{text}': a controller as text is a call tf([num], [den][, dt])"
                )),
            };
        }
        if v.get("num").is_some() || v.get("den").is_some() {
            serde_json::from_value(v)
                .map(Self::TransferFunction)
                .map_err(|e| format!("transfer function {{\"num\", \"den\", \"dt\"}}: {e}"))
        } else {
            serde_json::from_value(v)
                .map(Self::StateSpace)
                .map_err(|e| format!("SYS.json {{\"a\", \"b\", \"c\", \"d\", \"dt\"}}: {e}"))
        }
    }
}

impl CustomSystem {
    /// Parses a pasted controller: a MATLAB or python-control call `tf([..], [..][, dt])`
    /// ([`super::tf_text`]), else the JSON of a SYS.json or a transfer function.
    pub fn from_text(text: &str) -> Result<Self, String> {
        match super::tf_text::parse_tf_call(text) {
            Some(tf) => tf.map(Self::TransferFunction),
            None => Self::from_json_text(text),
        }
    }

    /// Parses the JSON text of a SYS.json or a transfer function (a file, a pasted text).
    pub fn from_json_text(text: &str) -> Result<Self, String> {
        let v: serde_json::Value =
            serde_json::from_str(text).map_err(|e| format!("controller JSON: {e}"))?;
        Self::try_from(v)
    }

    /// The controller as state space, checked as a controller of a run at `sample_rate_hz`:
    /// one input and one output, finite entries, at most [`CUSTOM_MAX_STATES`] states, and a
    /// discrete one sampled at the run's rate. Errors name the field (`controller.system`).
    pub fn to_state_space(&self, sample_rate_hz: f64) -> Result<crate::lti::StateSpace, String> {
        let field = "controller.system";
        // The size first: a long denominator would allocate its companion matrix.
        let order = match self {
            Self::StateSpace(s) => s.a.len(),
            Self::TransferFunction(t) => t.den.len().saturating_sub(1),
        };
        if order > CUSTOM_MAX_STATES {
            return Err(format!(
                "{field}: {order} states, allowed 0 to {CUSTOM_MAX_STATES}"
            ));
        }
        let ss = match self {
            Self::StateSpace(s) => s.to_state_space(),
            Self::TransferFunction(t) => crate::lti::tf2ss(&t.num, &t.den, t.dt),
        }
        .map_err(|e| format!("{field}: {e}"))?;
        if ss.ninputs() != 1 || ss.noutputs() != 1 {
            return Err(format!(
                "{field}: {} input(s) and {} output(s); a controller u = K y has 1 input (the \
                 sensor displacement, m) and 1 output (the command, A or V)",
                ss.ninputs(),
                ss.noutputs()
            ));
        }
        if let Some(dt) = ss.dt
            && (dt * sample_rate_hz - 1.0).abs() > 1e-6
        {
            return Err(format!(
                "{field}.dt = {dt} s: a discrete controller runs at the control rate, allowed \
                 dt = {} s (1 / {sample_rate_hz} Hz), or null for a continuous one",
                1.0 / sample_rate_hz
            ));
        }
        Ok(ss)
    }
}

/// Allowed range of a weight's gain (wide enough for any sensible weight, narrow enough to
/// keep the generalised plant finite); the design panel's editors use the same ranges.
pub const WEIGHT_GAIN_RANGE: (f64, f64) = (0.0, 1e6);
/// Allowed range of a weight's damping ratios.
pub const WEIGHT_DAMPING_RANGE: (f64, f64) = (1e-4, 10.0);
/// Allowed range of a weight's frequencies, rad/s.
pub const WEIGHT_OMEGA_RANGE_RAD_S: (f64, f64) = (1e-2, 1e7);
/// Allowed range of a modal weight's (4.8) cover margin.
pub const COVER_MARGIN_RANGE: (f64, f64) = (0.1, 100.0);
/// Allowed range of a low-pass weight's numerator constant sigma.
pub const WEIGHT_SIGMA_RANGE: (f64, f64) = (0.0, 1e7);
/// Allowed range of the noise scaling epsilon of (4.4).
pub const EPSILON_RANGE: (f64, f64) = (1e-6, 1e3);
/// Allowed range of the LQG state weights and process noise.
pub const LQG_WEIGHT_RANGE: (f64, f64) = (0.0, 1e15);
/// Allowed range of the LQG input weight R and measurement noise V (positive, so the Riccati
/// equations are solvable).
pub const LQG_POSITIVE_RANGE: (f64, f64) = (1e-15, 1e15);

fn check_in(
    field: String,
    v: f64,
    (min, max): (f64, f64),
    unit: &'static str,
) -> Result<f64, RangeError> {
    check_range(&field, v, min, max, unit)
}

impl WeightFilter {
    /// Checks every parameter against the `WEIGHT_*` ranges (`field` prefixes the names in
    /// the error, e.g. `weights.w1`).
    pub fn validate(&self, field: &str) -> Result<(), RangeError> {
        match *self {
            Self::Modal {
                gain,
                zeta_num,
                zeta_den,
                omega_num_rad_s,
                omega_den_rad_s,
                rolloff_rad_s,
                cover_margin,
            } => {
                check_in(format!("{field}.gain"), gain, WEIGHT_GAIN_RANGE, "")?;
                if let Some(m) = cover_margin {
                    check_in(format!("{field}.cover_margin"), m, COVER_MARGIN_RANGE, "")?;
                }
                check_in(
                    format!("{field}.zeta_num"),
                    zeta_num,
                    WEIGHT_DAMPING_RANGE,
                    "",
                )?;
                check_in(
                    format!("{field}.zeta_den"),
                    zeta_den,
                    WEIGHT_DAMPING_RANGE,
                    "",
                )?;
                for (name, w) in [
                    ("omega_num_rad_s", omega_num_rad_s),
                    ("omega_den_rad_s", omega_den_rad_s),
                    ("rolloff_rad_s", rolloff_rad_s),
                ] {
                    if let Some(w) = w {
                        check_in(
                            format!("{field}.{name}"),
                            w,
                            WEIGHT_OMEGA_RANGE_RAD_S,
                            "rad/s",
                        )?;
                    }
                }
            }
            Self::LowPass {
                gain,
                sigma,
                omega_rad_s,
            } => {
                check_in(format!("{field}.gain"), gain, WEIGHT_GAIN_RANGE, "")?;
                check_in(format!("{field}.sigma"), sigma, WEIGHT_SIGMA_RANGE, "")?;
                check_in(
                    format!("{field}.omega_rad_s"),
                    omega_rad_s,
                    WEIGHT_OMEGA_RANGE_RAD_S,
                    "rad/s",
                )?;
            }
        }
        Ok(())
    }
}

impl WeightSpec {
    /// The robust-stability weight of weighting design `design`, the one (4.8) asks to cover
    /// Delta_m: W1 in Designs 1 and 3, We (on the control signal) in Design-2.
    pub fn robust_weight(&self, design: u8) -> &WeightFilter {
        [&self.w1, &self.w2, &self.we][Self::robust_index(design)]
    }

    /// The robust-stability weight of weighting design `design`, to change.
    pub fn robust_weight_mut(&mut self, design: u8) -> &mut WeightFilter {
        match Self::robust_index(design) {
            0 => &mut self.w1,
            1 => &mut self.w2,
            _ => &mut self.we,
        }
    }

    /// Which of `[w1, w2, we]` is the robust-stability weight of weighting design `design`.
    pub fn robust_index(design: u8) -> usize {
        if design == 2 { 2 } else { 0 }
    }

    /// Checks epsilon ([`EPSILON_RANGE`]) and the three filters; errors are prefixed with
    /// `field`.
    pub fn validate(&self, field: &str) -> Result<(), RangeError> {
        check_in(format!("{field}.epsilon"), self.epsilon, EPSILON_RANGE, "")?;
        self.w1.validate(&format!("{field}.w1"))?;
        self.w2.validate(&format!("{field}.w2"))?;
        self.we.validate(&format!("{field}.we"))
    }
}

impl LqgSpec {
    /// Checks the weights: state weights and process noise in [`LQG_WEIGHT_RANGE`], R and the
    /// measurement noise in [`LQG_POSITIVE_RANGE`].
    pub fn validate(&self, field: &str) -> Result<(), RangeError> {
        for (name, v) in [
            ("q_output", self.q_output),
            ("q_velocity", self.q_velocity),
            ("process_noise", self.process_noise),
        ] {
            check_in(format!("{field}.{name}"), v, LQG_WEIGHT_RANGE, "")?;
        }
        check_in(format!("{field}.r"), self.r, LQG_POSITIVE_RANGE, "")?;
        check_in(
            format!("{field}.measurement_noise"),
            self.measurement_noise,
            LQG_POSITIVE_RANGE,
            "",
        )?;
        Ok(())
    }
}

impl ControllerSpec {
    /// A spec with every default for `method`.
    pub fn new(method: DesignMethod) -> Self {
        Self {
            method,
            design: 1,
            sample_rate_hz: 2000.0,
            alpha: 1.0,
            beta: default_beta(),
            reduced_modes: 2,
            backoff: 0.05,
            weights: None,
            weight_set: None,
            lqg: None,
            positive_current: true,
            shipped: None,
            designed_on: None,
            added_damping_ratio: None,
            filter_hz: None,
            system: None,
        }
    }

    /// The velocity feedback's added damping ratio and filter corner (Hz), defaults applied.
    pub fn velocity_feedback(&self) -> (f64, f64) {
        (
            self.added_damping_ratio.unwrap_or(DEFAULT_VF_ADDED_DAMPING),
            self.filter_hz.unwrap_or(DEFAULT_VF_FILTER_HZ),
        )
    }

    /// The controller of method `custom` as state space, checked by
    /// [`CustomSystem::to_state_space`] at the spec's rate.
    pub fn custom_system(&self) -> Result<crate::lti::StateSpace, super::SynthesisError> {
        let sys = self.system.as_ref().ok_or_else(|| {
            super::SynthesisError::BadController(
                "controller.system: method \"custom\" needs a system (SYS.json or \
                 {\"num\", \"den\", \"dt\"})"
                    .into(),
            )
        })?;
        sys.to_state_space(self.sample_rate_hz)
            .map_err(super::SynthesisError::BadController)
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
        if let Some(z) = self.added_damping_ratio {
            check_range("controller.added_damping_ratio", z, 0.0, 1.0, "")?;
        }
        if let Some(f) = self.filter_hz {
            check_range(
                "controller.filter_hz",
                f,
                1.0,
                0.4 * self.sample_rate_hz,
                "Hz",
            )?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::synthesis::lqg::DEFAULT_LQG;
    use crate::synthesis::weights::{WeightSet, default_weights};

    #[test]
    fn default_weights_of_every_design_are_valid() {
        for design in 1..=3 {
            let w = default_weights(WeightSet::Thesis, design, 40.0, 250.0, 700.0);
            assert_eq!(w.validate("weights"), Ok(()), "design {design}");
        }
        assert_eq!(DEFAULT_LQG.validate("lqg"), Ok(()));
    }

    #[test]
    fn bad_weights_name_the_field_and_value() {
        let mut spec = ControllerSpec::new(DesignMethod::Mixed);
        let mut w = default_weights(WeightSet::Thesis, 1, 40.0, 250.0, 700.0);
        w.w1 = WeightFilter::LowPass {
            gain: -1.0,
            sigma: 1.0,
            omega_rad_s: 10.0,
        };
        spec.weights = Some(w);
        let err = spec.validate().unwrap_err();
        assert_eq!(err.field, "controller.weights.w1.gain");
        assert_eq!(err.value, -1.0);

        let mut spec = ControllerSpec::new(DesignMethod::Lqg);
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
