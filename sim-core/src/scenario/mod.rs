//! Scenarios (serde JSON) and the presets shipped in `assets/presets/` (thesis chapter 5).
//!
//! A [`Scenario`] describes one experiment: blade, actuator, sensor, controller, load, schedule,
//! rates, duration and seed. It maps to one [`PlantSpec`] ([`Scenario::plant_spec`]), whose
//! [`PlantModel`] both the engine steps and the controller is designed on
//! ([`design::design`]); [`Scenario::build`] validates it and turns it into a
//! [`crate::sim::Simulation`] and its initial [`crate::sim::SimState`]. Unknown fields are
//! errors; out-of-range values are errors naming the field, the value and the allowed range.
//! Ids are kebab-case (`mr-filled`, `table-5-2`); the old snake_case ids still read.
//!
//! Layer: the top of the crate (above `sim`, `synthesis` and `plant`).

pub mod challenge;
mod choices;
pub mod design;
mod error;
pub mod measure;
pub mod presets;
mod run;
pub mod seeds;
pub mod shipped;
pub mod sweep;

use serde::{Deserialize, Serialize};

use crate::actuator::{ActuatorKind, SensorParams};
use crate::aero::{AeroParams, Polar};
use crate::blade::{self, BladeConfig, BladeSpec};
use crate::plant::{PlantModel, PlantSpec, SQUARE_LAW_DESIGN_CURRENT_A};
use crate::sim::{RunTiming, Schedule, SimConfig};
use crate::synthesis::{ControllerSpec, DesignMethod};
use crate::validate::check_range;

pub use choices::Choices;
pub use error::{DesignError, ScenarioError};
pub use presets::{base_preset, preset_names};
pub use run::{Recording, Run};

/// What fills the blade (the scenario's `blade.configuration`; section 2, section 5.5). With
/// the actuator section it gives the blade configuration ([`Scenario::blade_config`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum BladeFill {
    /// The hollow blade (with the MR or PZT patch on its surface, sections 5.2, 5.3).
    Hollow,
    /// The blade filled with 87 mL of MRF-122EG (section 5.5, 5.6).
    #[serde(alias = "mr_filled")]
    MrFilled,
}

/// Blade section of a scenario.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BladeSection {
    /// Hollow or MR-filled.
    pub configuration: BladeFill,
    /// Parameter set (`calibrated`, `table-5-2`), default calibrated (docs/model.md §1).
    #[serde(default = "default_parameter_set")]
    pub parameter_set: blade::ParamSet,
    /// Added point mass as a fraction of the aluminium blade's own mass (robustness tests:
    /// 0.12, 0.06), 0 to 1.
    #[serde(default)]
    pub added_mass_fraction: f64,
    /// Position of the added mass, m (default the tip, as in Fig 5.38).
    #[serde(default = "default_tip_m")]
    pub added_mass_position_m: f64,
    /// Modal damping ratio of every mode (not given in the thesis; default 1 %, docs/model.md
    /// §1), 0 to 0.2.
    #[serde(default = "default_zeta")]
    pub zeta: f64,
    /// Modes below this frequency are simulated, Hz (default 1000: "all modes below 1 kHz").
    #[serde(default = "default_max_freq_hz")]
    pub max_freq_hz: f64,
    /// The structural model the engine steps and the controller is designed on: `beam` (the
    /// equivalent beam of section 2.1, default) or `lumped` (section 2.2).
    #[serde(default)]
    pub model: StructuralModel,
    /// Rigid elements of the lumped model (the thesis's 7; 2 to 1000); unused by the beam.
    #[serde(default = "default_elements")]
    pub elements: usize,
}

/// The structural model of a scenario's blade (`blade.model`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum StructuralModel {
    /// The equivalent beam (section 2.1): exact cantilever modes.
    #[default]
    Beam,
    /// The lumped model (section 2.2): `blade.elements` rigid elements with bending springs.
    Lumped,
}

fn default_elements() -> usize {
    7
}

fn default_parameter_set() -> blade::ParamSet {
    blade::ParamSet::Calibrated
}
fn default_tip_m() -> f64 {
    blade::BLADE_LENGTH_M
}
fn default_zeta() -> f64 {
    0.01
}
fn default_max_freq_hz() -> f64 {
    1000.0
}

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
    /// PZT patch from `start_m` (Table 5.2: 50 mm active length).
    Pzt {
        /// Patch start, m (assumed 10 mm from the clamp).
        start_m: f64,
        /// Patch end, m: must be `start_m` plus the active length (50 mm, Table 5.2); optional.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        end_m: Option<f64>,
    },
    /// No actuator: the bare blade (Table 2.1's hollow or MR-filled blade).
    None,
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
    /// Noise standard deviation per controller sample, m (default: the sensor's, 1 um,
    /// assumed; `actuator::SensorParams`).
    #[serde(default = "default_noise_m")]
    pub noise_std_m: f64,
}

fn default_noise_m() -> f64 {
    SensorParams::default().noise_rms_m
}

/// Load section (section 5.1).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LoadSection {
    /// Air speed of the nozzle, m/s (thesis: 10 and 15), 0 to 30.
    pub air_speed_m_s: f64,
    /// Angle of attack, degrees (thesis: 17.2 and 19; stall near 14), 0 to 30.
    pub aoa_deg: f64,
    /// Load length L_N at the tip, m (not given; assumed 50 mm, docs/model.md §3).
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
    /// Controller: how it is made (`method` "off" | "mixed" | "hinf" | "lqg" |
    /// "velocity-feedback"; see [`design`]).
    pub controller: ControllerSpec,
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
    /// Switch control on without a kick (the controller follows the loop while off,
    /// [`crate::sim::SimConfig::bumpless`]); `false` starts it from zero state as the thesis's
    /// time histories do (docs/model.md §7).
    #[serde(default = "yes")]
    pub bumpless_switch: bool,
}

fn yes() -> bool {
    true
}

fn default_settle_s() -> f64 {
    0.5
}

/// Time after each switch-on of repeated control left out of its metrics, s: about four
/// closed-loop mode-1 time constants of the weakest design (the switching LQG, about 0.1 s);
/// the continuous presets wait 8 s instead, three open-loop mode-1 time constants (docs/model.md
/// §7).
pub const REPEATED_SETTLE_S: f64 = 0.5;

impl Scenario {
    /// Names of the shipped presets.
    pub fn preset_names() -> &'static [&'static str] {
        preset_names()
    }

    /// A shipped preset.
    pub fn preset(name: &str) -> Result<Self, ScenarioError> {
        let text = presets::preset_text(name).ok_or_else(|| ScenarioError::UnknownPreset {
            name: name.to_owned(),
            known: preset_names().join(", "),
        })?;
        Self::from_json_str(text)
    }

    /// Parses and validates a scenario. A leading UTF-8 BOM is skipped; a wrong type names its
    /// JSON path; every struct must be a JSON object (not an array read by position).
    pub fn from_json_str(text: &str) -> Result<Self, ScenarioError> {
        let s: Scenario = crate::validate::json::from_str(text)?;
        s.validate()?;
        Ok(s)
    }

    /// The scenario with repeated control, `on_s` on and `off_s` off from its current start
    /// (1 s if it had no control), each on-phase's first [`REPEATED_SETTLE_S`] left out of the
    /// metrics (or its own settle time, or a quarter of `on_s`, if shorter). The one rule of
    /// the CLI's `--schedule repeated`, `reproduce`'s Table 5.4 runs and the page's repeated
    /// schedule.
    pub fn with_repeated_control(&self, on_s: f64, off_s: f64) -> Self {
        let start_s = match self.schedule {
            Schedule::Continuous { start_s } | Schedule::Repeated { start_s, .. } => start_s,
            Schedule::Off => 1.0,
        };
        let mut sc = self.clone();
        sc.schedule = Schedule::Repeated {
            start_s,
            on_s,
            off_s,
        };
        sc.settle_s = sc.settle_s.min(REPEATED_SETTLE_S).min(0.25 * on_s);
        sc
    }

    /// The scenario with its sensor at `position_m`, validated (a rejected position leaves
    /// `self` as it was). The design service uses a shipped design only on the plant it was
    /// made for, so a moved sensor gets a controller designed for its position.
    pub fn with_sensor_position_m(&self, position_m: f64) -> Result<Self, ScenarioError> {
        self.with_choices(&Choices {
            sensor_position_m: Some(position_m),
            ..Choices::default()
        })
    }

    /// Pretty JSON of the scenario.
    pub fn to_json_string(&self) -> String {
        serde_json::to_string_pretty(self).unwrap_or_default()
    }

    /// Why no step of the run would count for the controlled metrics, if so: control must stay
    /// on for longer than `settle_s` within the run. A run without a window is allowed (a
    /// short run for its time series); its reductions are zero and callers say why.
    pub fn metrics_window_warning(&self) -> Option<String> {
        let (start_s, on_s) = match self.schedule {
            Schedule::Off => return None,
            Schedule::Continuous { start_s } => (start_s, f64::INFINITY),
            Schedule::Repeated { start_s, on_s, .. } => (start_s, on_s),
        };
        if self.settle_s >= on_s {
            Some(format!(
                "settle_s = {} s is not shorter than schedule.on_s = {on_s} s: no step of an \
                 on-phase counts for the metrics",
                self.settle_s
            ))
        } else if start_s + self.settle_s >= self.duration_s {
            Some(format!(
                "duration_s = {} s leaves no metrics window: control starts at {start_s} s and \
                 settles for settle_s = {} s; give a duration above {} s or a shorter settle_s",
                self.duration_s,
                self.settle_s,
                start_s + self.settle_s
            ))
        } else {
            None
        }
    }

    /// Checks every value against its allowed range.
    pub fn validate(&self) -> Result<(), ScenarioError> {
        let l = blade::BLADE_LENGTH_M;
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
        if b.model == StructuralModel::Lumped {
            check_range(
                "blade.elements",
                b.elements as f64,
                2.0,
                blade::MAX_ELEMENTS as f64,
                "",
            )?;
        }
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
                let length = blade::PztPatchParams::thesis().length_m;
                check_range("actuator.start_m", *start_m, 0.0, l - length, "m")?;
                if let Some(end) = end_m {
                    let e = start_m + length;
                    check_range("actuator.end_m", *end, e - 1e-9, e + 1e-9, "m")?;
                }
            }
            ActuatorSection::None => {}
        }
        check_range("sensor.position_m", self.sensor.position_m, 0.01, l, "m")?;
        check_range(
            "sensor.noise_std_m",
            self.sensor.noise_std_m,
            0.0,
            1e-3,
            "m",
        )?;
        self.controller.validate()?;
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
        if self.controller.method != DesignMethod::Off
            && (self.controller.sample_rate_hz / self.rates.control_hz - 1.0).abs() > 1e-9
        {
            return Err(ScenarioError::Invalid(format!(
                "controller.sample_rate_hz = {} must equal rates.control_hz = {}",
                self.controller.sample_rate_hz, self.rates.control_hz
            )));
        }
        Ok(())
    }

    /// The blade configuration: the hollow blade with the MR patch (electromagnet) or the PZT
    /// patch, the MR-filled blade, or a bare blade without an actuator.
    pub fn blade_config(&self) -> BladeConfig {
        match (self.blade.configuration, &self.actuator) {
            (BladeFill::MrFilled, _) => BladeConfig::MrFilled,
            (BladeFill::Hollow, ActuatorSection::Electromagnet { .. }) => BladeConfig::MrPatch,
            (BladeFill::Hollow, ActuatorSection::Pzt { .. }) => BladeConfig::PztPatch,
            (BladeFill::Hollow, ActuatorSection::None) => BladeConfig::Hollow,
        }
    }

    /// The actuator that drives the blade.
    pub fn actuator_kind(&self) -> ActuatorKind {
        match (&self.actuator, self.blade.configuration) {
            (ActuatorSection::Electromagnet { .. }, BladeFill::MrFilled) => ActuatorKind::MrFilled,
            (ActuatorSection::Electromagnet { .. }, BladeFill::Hollow) => ActuatorKind::MrPatch,
            (ActuatorSection::Pzt { .. }, _) => ActuatorKind::Pzt,
            (ActuatorSection::None, _) => ActuatorKind::None,
        }
    }

    /// The blade model's description of this scenario's blade (`sim_core::blade`).
    pub fn blade_spec(&self) -> BladeSpec {
        let config = self.blade_config();
        let mut spec = BladeSpec::new(config, self.blade.parameter_set);
        spec.point_mass_ratio = self.blade.added_mass_fraction;
        spec.point_mass_position_m = Some(self.blade.added_mass_position_m);
        spec.damping_ratio = self.blade.zeta;
        spec.patch_position_m = match &self.actuator {
            ActuatorSection::Electromagnet { position_m, .. } if config == BladeConfig::MrPatch => {
                Some(*position_m)
            }
            ActuatorSection::Pzt { start_m, .. } => Some(*start_m),
            _ => None,
        };
        spec
    }

    /// The one plant description of the scenario: blade, actuator (magnet position, gap, bias),
    /// sensor (position, noise, seed), load length, the modes of the design model and the
    /// command law of its controller. Both the engine ([`Self::sim_config`]) and the design
    /// plant ([`design::design`]) are built from it.
    pub fn plant_spec(&self) -> PlantSpec {
        let mut p = PlantSpec::new(self.blade_config(), self.actuator_kind());
        p.blade = self.blade_spec();
        p.sensor.position_m = self.sensor.position_m;
        p.sensor.noise_rms_m = self.sensor.noise_std_m;
        p.sensor.seed = self.seed;
        p.load_length_m = self.load.load_length_m;
        p.reduced_modes = self.controller.reduced_modes;
        p.max_freq_hz = self.blade.max_freq_hz;
        p.lumped_elements =
            (self.blade.model == StructuralModel::Lumped).then_some(self.blade.elements);
        if let ActuatorSection::Electromagnet {
            position_m,
            gap_m,
            bias_current_a,
        } = &self.actuator
        {
            p.magnet.position_m = *position_m;
            p.magnet.nominal_gap_m = *gap_m;
            p.bias_current_a = *bias_current_a;
            // A magnet without bias under LQG: the square-law command (section 5.6).
            if self.controller.method == DesignMethod::Lqg && *bias_current_a <= 0.0 {
                p.square_law_current_a = Some(SQUARE_LAW_DESIGN_CURRENT_A);
            }
        }
        p
    }

    /// The physical model of the scenario ([`Self::plant_spec`]). A bias current above the
    /// configuration's critical current ([`PlantModel::critical_bias_current_a`], the one
    /// computation every caller uses) is refused: [`ScenarioError::BiasAboveCritical`].
    pub fn plant_model(&self) -> Result<PlantModel, ScenarioError> {
        self.validate()?;
        let model = PlantModel::new(&self.plant_spec())?;
        if let (ActuatorSection::Electromagnet { bias_current_a, .. }, Some(critical_a)) =
            (&self.actuator, model.critical_bias_current_a())
            && *bias_current_a > critical_a
        {
            return Err(ScenarioError::BiasAboveCritical {
                bias_a: *bias_current_a,
                critical_a,
                config: self.blade_config().to_string(),
            });
        }
        Ok(model)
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

    /// The engine configuration of this scenario (validated), from its plant model.
    pub fn sim_config(&self) -> Result<SimConfig, ScenarioError> {
        Ok(self.sim_config_of(&self.plant_model()?))
    }

    fn sim_config_of(&self, model: &PlantModel) -> SimConfig {
        SimConfig::new(
            model,
            self.load_params(),
            Polar::default_polar(),
            RunTiming {
                plant_rate_hz: self.rates.plant_hz,
                control_rate_hz: self.rates.control_hz,
                schedule: self.schedule,
                settle_s: self.settle_s,
                seed: self.seed,
                bumpless: self.bumpless_switch,
            },
        )
    }
}
