//! Scenarios (serde JSON) and the presets shipped in `assets/presets/` (thesis chapter 5).
//!
//! A [`Scenario`] describes one experiment: blade, actuator, sensor, controller, load, schedule,
//! rates, duration and seed. [`Scenario::build`] validates it and turns it into a
//! [`Simulation`] and its initial [`SimState`]. Unknown fields are errors; out-of-range values
//! are errors naming the field, the value and the allowed range.

pub mod builtin;
pub mod design;

use serde::{Deserialize, Serialize};
use thiserror::Error;

use crate::aero::{AeroParams, Polar};
use crate::blade::{self, BladeConfig, BladeError, BladeSpec, ModalModel};
use crate::control::Controller;
use crate::control::synthesis::{ControllerSpec, Method};
use crate::sim::{
    ActuatorParams, ElectromagnetParams, Geometry, ModalPoints, PztParams, Schedule, SimConfig,
    SimError, SimState, Simulation,
};
use crate::validate::{RangeError, check_range};

pub use builtin::VelocityFeedback;

/// Errors of scenario parsing, validation and building.
#[derive(Debug, Error)]
pub enum ScenarioError {
    /// The JSON text is not a valid scenario (syntax, unknown field, wrong type).
    #[error("invalid scenario JSON: {0}")]
    Json(#[from] serde_json::Error),
    /// A value is out of its allowed range.
    #[error(transparent)]
    Range(#[from] RangeError),
    /// No preset of that name.
    #[error("unknown preset `{name}`; presets: {known}")]
    UnknownPreset {
        /// The requested name.
        name: String,
        /// The known names, comma-separated.
        known: String,
    },
    /// The engine refused the configuration.
    #[error(transparent)]
    Sim(#[from] SimError),
    /// The blade model refused the blade section.
    #[error("blade: {0}")]
    Blade(#[from] BladeError),
    /// Another inconsistency (the message names the fields).
    #[error("{0}")]
    Invalid(String),
}

/// Blade configuration (section 2, section 5.5).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum BladeConfiguration {
    /// The hollow blade (with the MR or PZT patch on its surface, sections 5.2, 5.3).
    Hollow,
    /// The blade filled with 87 mL of MRF-122EG (section 5.5, 5.6).
    MrFilled,
}

/// Named parameter set of the equivalent beam (MODEL-NOTES 1).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ParameterSet {
    /// EI = 35.65 N m^2, mu_hollow = 0.3041 kg/m, mu_fluid = 0.2588 kg/m: reproduces both
    /// columns of Table 2.1 within about 1.5 % (MODEL-NOTES 1). Default.
    Calibrated,
    /// Table 5.2's solid rectangle b = 35 mm, h = 7.4 mm, rho = 2780 kg/m^3, E = 70 GPa, plus
    /// the same fluid mass per length.
    #[serde(rename = "table_5_2")]
    Table52,
}

/// Blade section of a scenario.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BladeSection {
    /// Hollow or MR-filled.
    pub configuration: BladeConfiguration,
    /// Parameter set, default calibrated.
    #[serde(default = "default_parameter_set")]
    pub parameter_set: ParameterSet,
    /// Added point mass as a fraction of the aluminium blade's own mass (robustness tests:
    /// 0.12, 0.06), 0 to 1.
    #[serde(default)]
    pub added_mass_fraction: f64,
    /// Position of the added mass, m (default the tip, as in Fig 5.38).
    #[serde(default = "default_tip_m")]
    pub added_mass_position_m: f64,
    /// Modal damping ratio of every mode (MODEL-NOTES 1: not given; default 1 %), 0 to 0.2.
    #[serde(default = "default_zeta")]
    pub zeta: f64,
    /// Modes below this frequency are simulated, Hz (default 1000: "all modes below 1 kHz").
    #[serde(default = "default_max_freq_hz")]
    pub max_freq_hz: f64,
}

fn default_parameter_set() -> ParameterSet {
    ParameterSet::Calibrated
}
fn default_tip_m() -> f64 {
    BLADE_LENGTH_M
}
fn default_zeta() -> f64 {
    0.01
}
fn default_max_freq_hz() -> f64 {
    1000.0
}

/// Free length of the blade, m (Table 5.2).
pub const BLADE_LENGTH_M: f64 = 0.8;

/// Actuator section of a scenario.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum ActuatorSection {
    /// Electromagnet acting on an MR patch (hollow blade) or on the MR-filled blade.
    Electromagnet {
        /// Position of the magnet pole along the blade, m (not given in the thesis; assumed).
        position_m: f64,
        /// Gap at the static equilibrium (bias and steady load on), m (thesis: 1 mm).
        #[serde(default = "default_gap_m")]
        gap_m: f64,
        /// Bias current i0, A (0 to 17).
        bias_current_a: f64,
    },
    /// PZT patch between `start_m` and `end_m` (Table 5.2: 50 mm long).
    Pzt {
        /// Patch start, m (assumed 10 mm from the clamp).
        start_m: f64,
        /// Patch end, m.
        end_m: f64,
    },
}

fn default_gap_m() -> f64 {
    1e-3
}

/// Sensor section.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SensorSection {
    /// Position of the optical displacement sensor, m (not given; assumed).
    pub position_m: f64,
    /// Noise standard deviation, m (assumed 1 um for an optical triangulation sensor).
    #[serde(default = "default_noise_m")]
    pub noise_std_m: f64,
}

fn default_noise_m() -> f64 {
    1e-6
}

/// Controller section: the synthesis module's [`ControllerSpec`] (`method` "off" | "mixed" |
/// "hinf" | "lqg", DECISIONS 1), or the built-in velocity feedback (`method`
/// "velocity-feedback"). See [`design`] for how the controller is made.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(untagged)]
pub enum ControllerSection {
    /// Band-limited direct velocity feedback ([`VelocityFeedback`]), its gain chosen to add
    /// `added_damping_ratio` to mode 1 (linearised at the bias for the magnet).
    VelocityFeedback(VelocityFeedbackSection),
    /// A thesis design (or off).
    Synthesis(Box<ControllerSpec>),
}

/// Parameters of the built-in velocity feedback.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct VelocityFeedbackSection {
    /// Always "velocity-feedback".
    pub method: VelocityFeedbackMethod,
    /// Damping ratio added to mode 1, 0 to 1.
    pub added_damping_ratio: f64,
    /// Corner of the velocity filter, Hz.
    pub filter_hz: f64,
}

/// The id of the built-in velocity feedback.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum VelocityFeedbackMethod {
    /// "velocity-feedback" (old files: "velocity_feedback").
    #[serde(rename = "velocity-feedback", alias = "velocity_feedback")]
    VelocityFeedback,
}

impl<'de> Deserialize<'de> for ControllerSection {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        use serde::de::Error;
        // Dispatch on `method` so that errors come from the right type (not "no variant").
        let v = serde_json::Value::deserialize(d)?;
        let m = v.get("method").and_then(|m| m.as_str()).unwrap_or("");
        if m == "velocity-feedback" || m == "velocity_feedback" {
            serde_json::from_value(v)
                .map(ControllerSection::VelocityFeedback)
                .map_err(D::Error::custom)
        } else {
            serde_json::from_value(v)
                .map(|s| ControllerSection::Synthesis(Box::new(s)))
                .map_err(D::Error::custom)
        }
    }
}

impl ControllerSection {
    /// No controller.
    pub fn off() -> Self {
        ControllerSection::Synthesis(Box::new(ControllerSpec::new(Method::Off)))
    }

    /// Whether the section says off.
    pub fn is_off(&self) -> bool {
        matches!(self, ControllerSection::Synthesis(s) if s.method == Method::Off)
    }
}

/// Load section (section 5.1).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LoadSection {
    /// Air speed of the nozzle, m/s (thesis: 10 and 15), 0 to 30.
    pub air_speed_m_s: f64,
    /// Angle of attack, degrees (thesis: 17.2 and 19; stall near 14), 0 to 30.
    pub aoa_deg: f64,
    /// Load length L_N at the tip, m (not given; MODEL-NOTES 3 default 50 mm).
    #[serde(default = "default_load_length_m")]
    pub load_length_m: f64,
}

fn default_load_length_m() -> f64 {
    0.05
}

/// Rates section.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RatesSection {
    /// Plant rate, Hz (default 10 kHz).
    #[serde(default = "default_plant_hz")]
    pub plant_hz: f64,
    /// Controller rate, Hz (default 2 kHz, dSpace 1104 class).
    #[serde(default = "default_control_hz")]
    pub control_hz: f64,
    /// Rate of the recorded time series, Hz (default 1 kHz).
    #[serde(default = "default_record_hz")]
    pub record_hz: f64,
}

impl Default for RatesSection {
    fn default() -> Self {
        Self {
            plant_hz: default_plant_hz(),
            control_hz: default_control_hz(),
            record_hz: default_record_hz(),
        }
    }
}

fn default_plant_hz() -> f64 {
    10_000.0
}
fn default_control_hz() -> f64 {
    2_000.0
}
fn default_record_hz() -> f64 {
    1_000.0
}

/// One experiment.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scenario {
    /// Short name (the preset name for presets).
    pub name: String,
    /// What the scenario reproduces, with its source in the thesis.
    #[serde(default)]
    pub description: String,
    /// Blade.
    pub blade: BladeSection,
    /// Actuator.
    pub actuator: ActuatorSection,
    /// Sensor.
    pub sensor: SensorSection,
    /// Controller.
    pub controller: ControllerSection,
    /// Aerodynamic load.
    pub load: LoadSection,
    /// When control is on.
    pub schedule: Schedule,
    /// Rates.
    #[serde(default)]
    pub rates: RatesSection,
    /// Simulated time, s (0.01 to 3600).
    pub duration_s: f64,
    /// Time after each switch-on left out of the controlled metrics, s.
    #[serde(default = "default_settle_s")]
    pub settle_s: f64,
    /// Seed of the load and sensor-noise streams.
    #[serde(default)]
    pub seed: u64,
}

fn default_settle_s() -> f64 {
    0.5
}

macro_rules! presets {
    ($($name:literal),* $(,)?) => {
        /// Names of the presets shipped in `assets/presets/`.
        const PRESET_NAMES: &[&str] = &[$($name),*];
        fn preset_text(name: &str) -> Option<&'static str> {
            match name {
                $($name => Some(include_str!(concat!("../../../assets/presets/", $name, ".json"))),)*
                _ => None,
            }
        }
    };
}

presets!(
    "reference",
    "mr-patch-h2hinf",
    "mr-patch-h2hinf-aoa19",
    "mr-patch-h2hinf-added-mass",
    "pzt-patch-h2hinf",
    "pzt-patch-h2hinf-aoa19",
    "pzt-patch-h2hinf-added-mass",
    "mr-filled-h2hinf",
    "mr-filled-h2hinf-aoa19",
    "mr-filled-h2hinf-added-mass",
    "mr-filled-switching-lqg",
    "mr-filled-switching-lqg-15ms",
    "mr-filled-switching-lqg-aoa19",
    "mr-filled-switching-lqg-added-mass",
);

impl Scenario {
    /// Names of the shipped presets.
    pub fn preset_names() -> &'static [&'static str] {
        PRESET_NAMES
    }

    /// A shipped preset.
    pub fn preset(name: &str) -> Result<Self, ScenarioError> {
        let text = preset_text(name).ok_or_else(|| ScenarioError::UnknownPreset {
            name: name.to_owned(),
            known: PRESET_NAMES.join(", "),
        })?;
        Self::from_json_str(text)
    }

    /// Parses and validates a scenario.
    pub fn from_json_str(text: &str) -> Result<Self, ScenarioError> {
        let s: Scenario = serde_json::from_str(text)?;
        s.validate()?;
        Ok(s)
    }

    /// Pretty JSON of the scenario.
    pub fn to_json_string(&self) -> String {
        serde_json::to_string_pretty(self).unwrap_or_default()
    }

    /// Checks every value against its allowed range.
    pub fn validate(&self) -> Result<(), ScenarioError> {
        let l = BLADE_LENGTH_M;
        let b = &self.blade;
        check_range(
            "blade.added_mass_fraction",
            b.added_mass_fraction,
            0.0,
            1.0,
            "",
        )?;
        check_range(
            "blade.added_mass_position_m",
            b.added_mass_position_m,
            0.0,
            l,
            "m",
        )?;
        check_range("blade.zeta", b.zeta, 0.0, 0.2, "")?;
        check_range("blade.max_freq_hz", b.max_freq_hz, 1.0, 5000.0, "Hz")?;
        match &self.actuator {
            ActuatorSection::Electromagnet {
                position_m,
                gap_m,
                bias_current_a,
            } => {
                check_range("actuator.position_m", *position_m, 0.01, l, "m")?;
                check_range("actuator.gap_m", *gap_m, 1e-4, 0.01, "m")?;
                check_range("actuator.bias_current_a", *bias_current_a, 0.0, 17.0, "A")?;
            }
            ActuatorSection::Pzt { start_m, end_m } => {
                check_range("actuator.start_m", *start_m, 0.0, l - 0.005, "m")?;
                check_range("actuator.end_m", *end_m, *start_m + 0.005, l, "m")?;
            }
        }
        check_range("sensor.position_m", self.sensor.position_m, 0.01, l, "m")?;
        check_range(
            "sensor.noise_std_m",
            self.sensor.noise_std_m,
            0.0,
            1e-3,
            "m",
        )?;
        if let ControllerSection::Synthesis(spec) = &self.controller {
            spec.validate()?;
        }
        if let ControllerSection::VelocityFeedback(VelocityFeedbackSection {
            added_damping_ratio,
            filter_hz,
            ..
        }) = &self.controller
        {
            check_range(
                "controller.added_damping_ratio",
                *added_damping_ratio,
                0.0,
                1.0,
                "",
            )?;
            check_range(
                "controller.filter_hz",
                *filter_hz,
                1.0,
                0.4 * self.rates.control_hz,
                "Hz",
            )?;
        }
        check_range(
            "load.air_speed_m_s",
            self.load.air_speed_m_s,
            0.0,
            30.0,
            "m/s",
        )?;
        check_range("load.aoa_deg", self.load.aoa_deg, 0.0, 30.0, "deg")?;
        check_range(
            "load.load_length_m",
            self.load.load_length_m,
            0.001,
            0.2,
            "m",
        )?;
        match self.schedule {
            Schedule::Off => {}
            Schedule::Continuous { start_s } => {
                check_range("schedule.start_s", start_s, 0.0, 3600.0, "s")?;
            }
            Schedule::Repeated {
                start_s,
                on_s,
                off_s,
            } => {
                check_range("schedule.start_s", start_s, 0.0, 3600.0, "s")?;
                check_range("schedule.on_s", on_s, 0.001, 3600.0, "s")?;
                check_range("schedule.off_s", off_s, 0.0, 3600.0, "s")?;
            }
        }
        check_range(
            "rates.plant_hz",
            self.rates.plant_hz,
            1000.0,
            200_000.0,
            "Hz",
        )?;
        check_range(
            "rates.control_hz",
            self.rates.control_hz,
            10.0,
            self.rates.plant_hz,
            "Hz",
        )?;
        check_range(
            "rates.record_hz",
            self.rates.record_hz,
            1.0,
            self.rates.plant_hz,
            "Hz",
        )?;
        let ratio = self.rates.plant_hz / self.rates.control_hz;
        if (ratio - ratio.round()).abs() > 1e-9 * ratio {
            return Err(ScenarioError::Invalid(format!(
                "rates.plant_hz = {} must be an integer multiple of rates.control_hz = {}",
                self.rates.plant_hz, self.rates.control_hz
            )));
        }
        check_range("duration_s", self.duration_s, 0.01, 3600.0, "s")?;
        check_range("settle_s", self.settle_s, 0.0, 3600.0, "s")?;
        Ok(())
    }

    /// The blade model's description of this scenario's blade (`sim_core::blade`): the hollow
    /// blade carries the MR patch (electromagnet) or the PZT patch; the filled blade has none.
    pub fn blade_spec(&self) -> BladeSpec {
        let config = match (self.blade.configuration, &self.actuator) {
            (BladeConfiguration::Hollow, ActuatorSection::Electromagnet { .. }) => {
                BladeConfig::MrPatch
            }
            (BladeConfiguration::Hollow, ActuatorSection::Pzt { .. }) => BladeConfig::PztPatch,
            (BladeConfiguration::MrFilled, _) => BladeConfig::MrFilled,
        };
        let params = match self.blade.parameter_set {
            ParameterSet::Calibrated => blade::ParamSet::Calibrated,
            ParameterSet::Table52 => blade::ParamSet::Table52,
        };
        let mut spec = BladeSpec::new(config, params);
        spec.point_mass_ratio = self.blade.added_mass_fraction;
        spec.point_mass_position_m = Some(self.blade.added_mass_position_m);
        spec.damping_ratio = self.blade.zeta;
        spec.patch_position_m = match (config, &self.actuator) {
            (BladeConfig::MrPatch, ActuatorSection::Electromagnet { position_m, .. }) => {
                Some(*position_m)
            }
            (BladeConfig::PztPatch, ActuatorSection::Pzt { start_m, .. }) => Some(*start_m),
            _ => None,
        };
        spec
    }

    /// The full-order blade model (every mode below `blade.max_freq_hz`, equivalent beam).
    pub fn blade_model(&self) -> Result<ModalModel, ScenarioError> {
        let spec = self.blade_spec();
        spec.validate()?;
        Ok(blade::beam_model(&spec, self.blade.max_freq_hz)?)
    }

    /// The engine's modal description of this scenario, from the blade model.
    pub fn modal_points(&self, model: &ModalModel) -> ModalPoints {
        let n = model.n_modes();
        let l = model.length_m;
        let load_start = l - self.load.load_length_m;
        let at = |x: f64| model.force_input(x);
        let (phi_actuator, phi_gap) = match &self.actuator {
            ActuatorSection::Electromagnet { position_m, .. } => (at(*position_m), at(*position_m)),
            ActuatorSection::Pzt { start_m, end_m } => {
                (model.moment_pair_input(*start_m, *end_m), vec![0.0; n])
            }
        };
        // Mean shape over the load length (Simpson, 17 points).
        let m = 16;
        let h = (l - load_start) / m as f64;
        let phi_load = (0..n)
            .map(|k| {
                let mut acc = 0.0;
                for i in 0..=m {
                    let w = if i == 0 || i == m {
                        1.0
                    } else if i % 2 == 1 {
                        4.0
                    } else {
                        2.0
                    };
                    acc += w * model.shape(k, load_start + i as f64 * h);
                }
                acc * h / 3.0 / (l - load_start)
            })
            .collect();
        ModalPoints {
            zeta: model.zeta.clone(),
            omega_rad_s: model.omega_rad_s.clone(),
            phi_actuator,
            phi_sensor: at(self.sensor.position_m),
            phi_tip: at(l),
            phi_load,
            phi_gap,
        }
    }

    /// The aerodynamic load of this scenario for the engine: [`crate::aero::AeroParams`] (eq
    /// 5.1 with the shipped polar, stalled-flow buffeting and shedding; every assumed constant
    /// documented there) with the scenario's air speed, angle of attack, load length and seed.
    pub fn load_params(&self) -> AeroParams {
        AeroParams {
            air_speed_m_s: self.load.air_speed_m_s,
            aoa_deg: self.load.aoa_deg,
            load_length_m: self.load.load_length_m,
            seed: self.seed,
            ..AeroParams::default()
        }
    }

    /// The actuator law of this scenario.
    pub fn actuator_params(&self, modes: &ModalPoints) -> ActuatorParams {
        match &self.actuator {
            ActuatorSection::Electromagnet {
                gap_m,
                bias_current_a,
                ..
            } => ActuatorParams::Electromagnet(ElectromagnetParams {
                nominal_gap_m: *gap_m,
                bias_current_a: *bias_current_a,
                transmission: if self.blade.configuration == BladeConfiguration::Hollow {
                    crate::actuator::Electromagnet::patch().transmission
                } else {
                    crate::actuator::Transmission::lossless()
                },
                ..ElectromagnetParams::default()
            }),
            ActuatorSection::Pzt { .. } => {
                // -e31 b_p z_m (5.2) with E_p = 62 GPa (Table 5.2 prints 6.2 GPa; MODEL-NOTES 2),
                // capacitance 90 nF and the -100..400 V driver, from `actuator::PztPatch`.
                let patch = crate::actuator::PztPatch::default();
                ActuatorParams::Pzt(PztParams {
                    moment_per_volt_n_m_v: patch.moment_per_volt_n_m_v(),
                    min_voltage_v: patch.min_voltage_v,
                    max_voltage_v: patch.max_voltage_v,
                    capacitance_f: patch.capacitance_f,
                    power_freq_hz: modes.omega_rad_s[0] / std::f64::consts::TAU,
                })
            }
        }
    }

    /// The engine configuration of this scenario (validated).
    pub fn sim_config(&self) -> Result<SimConfig, ScenarioError> {
        self.validate()?;
        let model = self.blade_model()?;
        let modes = self.modal_points(&model);
        let (a, b) = match &self.actuator {
            ActuatorSection::Electromagnet { position_m, .. } => (*position_m, *position_m),
            ActuatorSection::Pzt { start_m, end_m } => (*start_m, *end_m),
        };
        Ok(SimConfig {
            geometry: Geometry {
                length_m: model.length_m,
                actuator_span_m: (a, b),
                sensor_position_m: self.sensor.position_m,
            },
            blade: Some(model),
            actuator: self.actuator_params(&modes),
            load: self.load_params(),
            polar: Polar::default_polar(),
            sensor_noise_std_m: self.sensor.noise_std_m,
            plant_rate_hz: self.rates.plant_hz,
            control_rate_hz: self.rates.control_hz,
            schedule: self.schedule,
            settle_s: self.settle_s,
            seed: self.seed,
            modes,
        })
    }

    /// The scenario's controller for the engine `sim` (None if the section says off).
    pub fn controller(
        &self,
        sim: &Simulation,
    ) -> Result<Option<Box<dyn Controller>>, ScenarioError> {
        match &self.controller {
            ControllerSection::Synthesis(spec) => {
                Ok(design::controller_for(self, spec, sim.control_dt_s())?.map(|(c, _)| c))
            }
            ControllerSection::VelocityFeedback(VelocityFeedbackSection {
                added_damping_ratio,
                filter_hz,
                ..
            }) => {
                let cfg = sim.config();
                let m = &cfg.modes;
                // Modal control gain of mode 1 per command unit, times the sensor shape.
                let b1 = match &cfg.actuator {
                    ActuatorParams::Electromagnet(e) => m.phi_gap[0] * e.current_gain_n_a(),
                    ActuatorParams::Pzt(p) => m.phi_actuator[0] * p.moment_per_volt_n_m_v,
                };
                let bc = b1 * m.phi_sensor[0];
                if bc.abs() < 1e-300 || !bc.is_finite() {
                    return Err(ScenarioError::Invalid(
                        "controller.velocity_feedback: the actuator has no authority over mode 1 \
                         (zero bias current or actuator at a node)"
                            .into(),
                    ));
                }
                // q1'' + (2 zeta w1 + g b1 c1) q1' + ... : g = 2 dzeta w1 / (b1 c1).
                let gain = 2.0 * added_damping_ratio * m.omega_rad_s[0] / bc;
                Ok(Some(Box::new(VelocityFeedback::new(
                    gain,
                    *filter_hz,
                    sim.control_dt_s(),
                ))))
            }
        }
    }

    /// Validates and builds the engine and its initial state (with the controller).
    pub fn build(&self) -> Result<(Simulation, SimState), ScenarioError> {
        let sim = Simulation::new(self.sim_config()?)?;
        let controller = self.controller(&sim)?;
        let state = sim.initial_state(controller);
        Ok((sim, state))
    }
}
