//! User settings: what the user chose (not what the simulation computed).
//!
//! [`Settings`] is (de)serialised with serde: to JSON (eframe storage, the JavaScript API) and
//! to a URL fragment (`#v=1&blade=mr-patch&controller=mixed&design=1&air_speed_m_s=10&...`, see
//! [`Settings::to_fragment`]). Every field has a default (`#[serde(default)]`), so old or
//! partial inputs load.

use serde::{Deserialize, Serialize};
use sim_core::synthesis::{CustomSystem, LqgSpec, WeightSpec};
use sim_core::validate::check_range;

/// Blade configuration (thesis chapters 3 and 5): sim-core's, with its CLI/scenario ids
/// (kebab-case; the old snake_case ids are aliases).
pub use sim_core::blade::BladeConfig;
/// Controller method (thesis chapters 4, 5): sim-core's, with the scenario's
/// `controller.method` ids. The weighting design (1, 2, 3) of `mixed` and `hinf` is
/// [`Settings::design`]. Old ids still read: `design1|design2|design3` (mixed; the number sets
/// [`Settings::design`]), `switching_lqg`, `switching-lqg`, `velocity_feedback`.
pub use sim_core::synthesis::DesignMethod;

/// The UI's names of a blade configuration.
pub trait BladeLabels {
    /// Label shown in the UI.
    fn label(self) -> &'static str;
    /// Name of the actuator acting on this configuration.
    fn actuator_label(self) -> &'static str;
}

impl BladeLabels for BladeConfig {
    fn label(self) -> &'static str {
        match self {
            Self::Hollow => "Hollow",
            Self::MrFilled => "MR-filled",
            Self::MrPatch => "MR patch",
            Self::PztPatch => "PZT patch",
        }
    }

    fn actuator_label(self) -> &'static str {
        match self {
            Self::Hollow => "none",
            Self::MrFilled | Self::MrPatch => "electromagnet",
            Self::PztPatch => "PZT",
        }
    }
}

/// The UI's names of a controller method.
pub trait MethodLabels {
    /// Label of the method alone.
    fn label(self) -> &'static str;
    /// Label of a radio button / run: "H2/Hinf Design 2" for mixed, else [`Self::label`].
    fn label_with_design(self, design: u8) -> String;
}

impl MethodLabels for DesignMethod {
    fn label(self) -> &'static str {
        match self {
            Self::Off => "Off",
            Self::Mixed => "Mixed H2/Hinf",
            Self::Hinf => "Hinf (Riccati)",
            Self::Lqg => "Switching LQG",
            Self::VelocityFeedback => "Velocity feedback (built-in)",
            Self::Custom => "Your controller",
        }
    }

    fn label_with_design(self, design: u8) -> String {
        match self {
            Self::Mixed => design_label(design),
            _ => self.label().to_owned(),
        }
    }
}

/// The choices of the controller radio buttons, in UI order: (method, weighting design).
/// For `hinf` the design is the one currently set (None here).
pub const CONTROLLER_UI: [(DesignMethod, Option<u8>); 8] = [
    (DesignMethod::Off, None),
    (DesignMethod::Mixed, Some(1)),
    (DesignMethod::Mixed, Some(2)),
    (DesignMethod::Mixed, Some(3)),
    (DesignMethod::Hinf, None),
    (DesignMethod::Lqg, None),
    (DesignMethod::VelocityFeedback, None),
    (DesignMethod::Custom, None),
];

/// The radio label of mixed H2/Hinf with weighting design `design`.
pub fn design_label(design: u8) -> String {
    format!("H2/Hinf Design {design}")
}

/// Control schedule of a run.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum Schedule {
    /// Control on all the time.
    #[default]
    Continuous,
    /// Control switched on and off repeatedly (the thesis's 30 s "repeated control" runs,
    /// section 5.4). Period: [`Settings::repeat_period_s`].
    Repeated,
}

/// Thesis experiment presets: the scenario presets of `sim_core::scenario` (same ids as the
/// CLI's `--preset`), plus `custom` and the app-only `power-comparison`
/// (compare mode). Old snake_case ids are aliases.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
pub enum Preset {
    /// The user's own settings.
    #[default]
    #[serde(rename = "custom")]
    Custom,
    /// MR patch, mixed H2/Hinf, 10 m/s, 17.2 deg (section 5.2, Table 5.1).
    #[serde(rename = "mr-patch-h2hinf", alias = "mr_patch")]
    MrPatch,
    /// MR patch at 19 deg (section 5.2 robustness).
    #[serde(rename = "mr-patch-h2hinf-aoa19")]
    MrPatchAoa19,
    /// MR patch with added mass (section 5.2 robustness).
    #[serde(rename = "mr-patch-h2hinf-added-mass")]
    MrPatchAddedMass,
    /// PZT patch, mixed H2/Hinf, 10 m/s, 17.2 deg (section 5.3, Table 5.3).
    #[serde(rename = "pzt-patch-h2hinf", alias = "pzt_patch")]
    PztPatch,
    /// PZT patch at 19 deg.
    #[serde(rename = "pzt-patch-h2hinf-aoa19")]
    PztPatchAoa19,
    /// PZT patch with added mass.
    #[serde(rename = "pzt-patch-h2hinf-added-mass")]
    PztPatchAddedMass,
    /// MR-filled blade, mixed H2/Hinf, 10 m/s (section 5.5, Table 5.5).
    #[serde(rename = "mr-filled-h2hinf", alias = "mr_filled")]
    MrFilled,
    /// MR-filled at 19 deg.
    #[serde(rename = "mr-filled-h2hinf-aoa19")]
    MrFilledAoa19,
    /// MR-filled with added mass.
    #[serde(rename = "mr-filled-h2hinf-added-mass")]
    MrFilledAddedMass,
    /// MR-filled blade, switching LQG (section 5.6).
    #[serde(rename = "mr-filled-switching-lqg", alias = "switching_lqg")]
    SwitchingLqg,
    /// Switching LQG at 15 m/s.
    #[serde(rename = "mr-filled-switching-lqg-15ms")]
    SwitchingLqg15,
    /// Switching LQG at 19 deg.
    #[serde(rename = "mr-filled-switching-lqg-aoa19")]
    SwitchingLqgAoa19,
    /// Switching LQG with added mass (6 %).
    #[serde(rename = "mr-filled-switching-lqg-added-mass")]
    SwitchingLqgAddedMass,
    /// MR patch, repeated control (Fig. 5.9; 2 s on, 2 s off, assumed).
    #[serde(rename = "mr-patch-h2hinf-repeated")]
    MrPatchRepeated,
    /// PZT patch, repeated control (Fig. 5.18).
    #[serde(rename = "pzt-patch-h2hinf-repeated")]
    PztPatchRepeated,
    /// MR-filled blade, repeated control (Fig. 5.26).
    #[serde(rename = "mr-filled-h2hinf-repeated")]
    MrFilledRepeated,
    /// Switching LQG, repeated control (Fig. 5.36).
    #[serde(rename = "mr-filled-switching-lqg-repeated")]
    SwitchingLqgRepeated,
    /// Repeated control for the power comparison, MR patch vs PZT patch (section 5.4,
    /// Table 5.4); app only (compare mode), built on `mr-patch-h2hinf`.
    #[serde(rename = "power-comparison", alias = "power_comparison")]
    PowerComparison,
}

impl Preset {
    /// All presets, in UI order.
    pub const ALL: [Self; 19] = [
        Self::Custom,
        Self::MrPatch,
        Self::MrPatchAoa19,
        Self::MrPatchAddedMass,
        Self::PztPatch,
        Self::PztPatchAoa19,
        Self::PztPatchAddedMass,
        Self::MrFilled,
        Self::MrFilledAoa19,
        Self::MrFilledAddedMass,
        Self::SwitchingLqg,
        Self::SwitchingLqg15,
        Self::SwitchingLqgAoa19,
        Self::SwitchingLqgAddedMass,
        Self::MrPatchRepeated,
        Self::PztPatchRepeated,
        Self::MrFilledRepeated,
        Self::SwitchingLqgRepeated,
        Self::PowerComparison,
    ];

    /// The id (`"mr-patch-h2hinf"`, ...).
    pub fn id(self) -> String {
        serde_json::to_value(self)
            .ok()
            .and_then(|v| v.as_str().map(str::to_owned))
            .unwrap_or_default()
    }

    /// The sim-core scenario preset this preset loads (None: custom).
    pub fn scenario_id(self) -> Option<String> {
        match self {
            Self::Custom => None,
            Self::PowerComparison => Some("mr-patch-h2hinf".to_owned()),
            other => Some(other.id()),
        }
    }

    /// Label shown in the UI.
    pub fn label(self) -> &'static str {
        match self {
            Self::Custom => "Custom",
            Self::MrPatch => "5.2 MR patch",
            Self::MrPatchAoa19 => "5.2 MR patch, 19 deg",
            Self::MrPatchAddedMass => "5.2 MR patch, added mass",
            Self::PztPatch => "5.3 PZT patch",
            Self::PztPatchAoa19 => "5.3 PZT patch, 19 deg",
            Self::PztPatchAddedMass => "5.3 PZT patch, added mass",
            Self::MrFilled => "5.5 MR-filled",
            Self::MrFilledAoa19 => "5.5 MR-filled, 19 deg",
            Self::MrFilledAddedMass => "5.5 MR-filled, added mass",
            Self::SwitchingLqg => "5.6 Switching LQG",
            Self::SwitchingLqg15 => "5.6 Switching LQG, 15 m/s",
            Self::SwitchingLqgAoa19 => "5.6 Switching LQG, 19 deg",
            Self::SwitchingLqgAddedMass => "5.6 Switching LQG, added mass",
            Self::MrPatchRepeated => "5.2 MR patch, repeated control",
            Self::PztPatchRepeated => "5.3 PZT patch, repeated control",
            Self::MrFilledRepeated => "5.5 MR-filled, repeated control",
            Self::SwitchingLqgRepeated => "5.6 Switching LQG, repeated control",
            Self::PowerComparison => "5.4 Power MR vs PZT",
        }
    }
}

/// Rewrites old ids in a settings JSON object that carry more than an alias can: the
/// controller ids `design1|design2|design3` become `controller: "mixed"` with `design: N`,
/// `switching_lqg` and `switching-lqg` become `lqg`.
fn normalize_old_ids(obj: &mut serde_json::Map<String, serde_json::Value>) {
    let Some(c) = obj.get("controller").and_then(|c| c.as_str()) else {
        return;
    };
    if let Some(n) = c.strip_prefix("design").and_then(|n| n.parse::<u8>().ok()) {
        obj.insert("controller".into(), "mixed".into());
        obj.insert("design".into(), n.into());
    } else if c == "switching_lqg" || c == "switching-lqg" {
        obj.insert("controller".into(), "lqg".into());
    }
}

/// Everything the user chose. Serialised to storage, to JSON and to the URL.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct Settings {
    /// Preset last applied (`custom` once the user changes something).
    pub preset: Preset,
    /// Blade configuration.
    pub blade: BladeConfig,
    /// Controller method.
    pub controller: DesignMethod,
    /// Weighting design 1, 2 or 3 (thesis 4.2) of the mixed H2/Hinf and Hinf controllers.
    pub design: u8,
    /// Air-jet speed at the nozzle [m/s], 0 to 20 (thesis uses 10 and 15, section 5.1).
    pub air_speed_m_s: f64,
    /// Angle of attack [deg], 0 to 30 (thesis: 17.2 and 19 deg, above stall at about 14).
    pub aoa_deg: f64,
    /// Added tip mass as a fraction of the blade mass [%], 0 to 30 (thesis robustness tests:
    /// 12 %, 6 % for the switching test).
    pub added_mass_pct: f64,
    /// Electromagnet bias current i0 [A], 0 to 17 (driver range, section 3).
    pub bias_current_a: f64,
    /// Position of the displacement sensor along the blade [m], 0.1 to 0.8 (the thesis gives
    /// none; presets 0.7 m, near the node of mode 3). Moving it designs the controller anew.
    pub sensor_position_m: f64,
    /// Structural model the engine steps and the controller is designed on: the equivalent
    /// beam (section 2.1) or the lumped model (section 2.2).
    pub blade_model: sim_core::scenario::StructuralModel,
    /// Rigid elements of the lumped model, 2 to 50 (the thesis's 7; the PZT patch needs 14).
    pub lumped_elements: usize,
    /// Control schedule.
    pub schedule: Schedule,
    /// Period of the repeated schedule [s] (on for half, off for half), 0.5 to 30.
    pub repeat_period_s: f64,
    /// Simulated seconds per wall-clock second, 0.01 to 10.
    pub sim_speed: f64,
    /// Paused.
    pub paused: bool,
    /// The big Control ON/OFF toggle: off holds the designed controller back (the run goes
    /// on, the controller follows the loop), on lets it act again without a kick.
    pub control_on: bool,
    /// Deflection exaggeration in the blade view, 1 to 500 (1 = true scale), used when
    /// `auto_exaggeration` is off.
    pub exaggeration: f64,
    /// The blade view picks the exaggeration itself, so the uncontrolled twin's tip sweeps
    /// about a tenth of the blade's length with the magnet and gap in view.
    pub auto_exaggeration: bool,
    /// Disturbance seed (same seed: same disturbance for every run).
    pub seed: u64,
    /// Compare mode: run these configurations side by side (empty: off).
    pub compare: Vec<BladeConfig>,
    /// Show the debug overlay (frame time).
    pub debug_overlay: bool,
    /// Sound of the tip motion (off by default).
    pub sound: bool,
    /// Open every panel (for frame-time budgets).
    pub all_panels: bool,
    /// Weights W1, W2, We and epsilon of the mixed and Hinf designs as edited in the design
    /// panel (`None`: the defaults of the weighting design). They belong to one weighting
    /// design: changing `design` drops them.
    pub weights: Option<WeightSpec>,
    /// LQG weights as edited in the design panel (`None`: the defaults).
    pub lqg_weights: Option<LqgSpec>,
    /// Your own controller, run when `controller` is `custom`: a SYS.json or a transfer
    /// function `{"num", "den", "dt"}` of the sensor displacement, as `bladesim simulate
    /// --controller` reads (sim-core's `CustomSystem`). Kept when another controller runs.
    pub custom_controller: Option<CustomSystem>,
    /// Presentation mode (a projector): large fonts, the key numbers large, no side panel.
    pub presentation: bool,
    /// The guided lesson being followed (`crate::lessons`; empty: none).
    pub lesson: String,
    /// Its step, 1 to the number of steps (0 without a lesson); the URL's `step=`.
    pub lesson_step: usize,
    /// The student's answer to the step's check (`set({"lesson_answer": x})`), in the check's
    /// unit; cleared when the step changes.
    pub lesson_answer: Option<f64>,
    /// The design challenge being worked on (`assets/challenges/`, `bladesim check`; empty:
    /// none): its preset runs to its duration and its criteria are judged there.
    pub challenge: String,
    /// Sandbox: your own controller runs even when the design service's checks refuse it (an
    /// unstable loop, a driver at its limit), so a student sees what the checks prevent; off
    /// by default. Leaving it restores the last controller that passed.
    pub sandbox: bool,
}

impl Default for Settings {
    fn default() -> Self {
        Self {
            preset: Preset::Custom,
            blade: BladeConfig::MrPatch,
            controller: DesignMethod::Off,
            design: 1,
            air_speed_m_s: 10.0,
            aoa_deg: 17.2,
            added_mass_pct: 0.0,
            bias_current_a: 2.0,
            sensor_position_m: 0.7,
            blade_model: sim_core::scenario::StructuralModel::Beam,
            lumped_elements: 7,
            schedule: Schedule::Continuous,
            repeat_period_s: 10.0,
            sim_speed: 1.0,
            paused: false,
            control_on: true,
            exaggeration: 20.0,
            auto_exaggeration: true,
            seed: 1,
            compare: Vec::new(),
            debug_overlay: false,
            sound: false,
            all_panels: false,
            weights: None,
            lqg_weights: None,
            custom_controller: None,
            presentation: false,
            lesson: String::new(),
            lesson_step: 0,
            challenge: String::new(),
            lesson_answer: None,
            sandbox: false,
        }
    }
}

/// Allowed ranges of the numeric settings: (field, min, max, unit).
pub const RANGES: [(&str, f64, f64, &str); 9] = [
    ("air_speed_m_s", 0.0, 20.0, "m/s"),
    ("aoa_deg", 0.0, 30.0, "deg"),
    ("added_mass_pct", 0.0, 30.0, "%"),
    ("bias_current_a", 0.0, 17.0, "A"),
    ("sensor_position_m", 0.1, 0.8, "m"),
    ("repeat_period_s", 0.5, 30.0, "s"),
    ("sim_speed", 0.01, 10.0, ""),
    ("exaggeration", 1.0, 500.0, ""),
    ("lumped_elements", 2.0, 50.0, ""),
];

impl Settings {
    /// Checks every numeric field against [`RANGES`]; the error names field, value and range.
    pub fn validate(&self) -> Result<(), String> {
        let values = [
            self.air_speed_m_s,
            self.aoa_deg,
            self.added_mass_pct,
            self.bias_current_a,
            self.sensor_position_m,
            self.repeat_period_s,
            self.sim_speed,
            self.exaggeration,
            self.lumped_elements as f64,
        ];
        for ((field, min, max, unit), value) in RANGES.iter().zip(values) {
            check_range(field, value, *min, *max, unit).map_err(|e| e.to_string())?;
        }
        if !(1..=3).contains(&self.design) {
            return Err(format!(
                "design: {} is not a weighting design, allowed 1 to 3",
                self.design
            ));
        }
        if let Some(w) = &self.weights {
            w.validate("weights").map_err(|e| e.to_string())?;
        }
        if let Some(l) = &self.lqg_weights {
            l.validate("lqg_weights").map_err(|e| e.to_string())?;
        }
        if let Some(a) = self.lesson_answer
            && !a.is_finite()
        {
            return Err(format!("lesson_answer: {a} is not a number"));
        }
        if !self.lesson.is_empty() {
            crate::lessons::step(&self.lesson, self.lesson_step)?;
        } else if self.lesson_step != 0 {
            return Err(format!(
                "lesson_step: {} without a lesson; set \"lesson\" too",
                self.lesson_step
            ));
        }
        if !self.challenge.is_empty() {
            sim_core::scenario::challenge::Challenge::shipped(&self.challenge)
                .map_err(|e| format!("challenge: {e}"))?;
        }
        if self.compare.len() > 3 {
            return Err(format!(
                "compare: {} configurations given, allowed 0 to 3",
                self.compare.len()
            ));
        }
        // Whether the runs can start (the bias, your controller) is checked where a patch is
        // applied (`crate::engine::admit`): a plain data check builds no plant.
        Ok(())
    }

    /// Applies a preset (thesis experiment) and records it in `preset`: the blade, controller,
    /// load, bias, schedule and seed of the sim-core scenario preset of the same id (values
    /// outside the app's ranges are clamped into them), view settings kept.
    pub fn apply_preset(&mut self, preset: Preset) {
        let keep = Self {
            // A preset changes the experiment, not whether the page runs (issue 28 item 8).
            paused: self.paused,
            exaggeration: self.exaggeration,
            auto_exaggeration: self.auto_exaggeration,
            debug_overlay: self.debug_overlay,
            sound: self.sound,
            all_panels: self.all_panels,
            sim_speed: self.sim_speed,
            presentation: self.presentation,
            lesson: self.lesson.clone(),
            lesson_step: self.lesson_step,
            challenge: self.challenge.clone(),
            custom_controller: self.custom_controller.clone(),
            ..Self::default()
        };
        *self = keep;
        self.preset = preset;
        if let Some(id) = preset.scenario_id()
            && let Ok(sc) = sim_core::scenario::Scenario::preset(&id)
        {
            self.take_scenario(&sc);
        }
        if preset == Preset::PowerComparison {
            self.schedule = Schedule::Repeated;
            self.compare = vec![BladeConfig::MrPatch, BladeConfig::PztPatch];
        }
    }

    /// Copies what the app can show of a sim-core scenario into the settings.
    fn take_scenario(&mut self, sc: &sim_core::scenario::Scenario) {
        use sim_core::scenario::ActuatorSection;
        let clamp = |field: &str, v: f64| {
            RANGES
                .iter()
                .find(|r| r.0 == field)
                .map_or(v, |r| v.clamp(r.1, r.2))
        };
        self.blade = sc.blade_config();
        if let ActuatorSection::Electromagnet { bias_current_a, .. } = &sc.actuator {
            self.bias_current_a = clamp("bias_current_a", *bias_current_a);
        }
        self.sensor_position_m = clamp("sensor_position_m", sc.sensor.position_m);
        self.blade_model = sc.blade.model;
        self.lumped_elements = clamp("lumped_elements", sc.blade.elements as f64) as usize;
        self.controller = sc.controller.method;
        self.design = sc.controller.design.clamp(1, 3);
        self.air_speed_m_s = clamp("air_speed_m_s", sc.load.air_speed_m_s);
        self.aoa_deg = clamp("aoa_deg", sc.load.aoa_deg);
        self.added_mass_pct = clamp("added_mass_pct", sc.blade.added_mass_fraction * 100.0);
        self.schedule = match sc.schedule {
            sim_core::sim::Schedule::Repeated { on_s, off_s, .. } => {
                self.repeat_period_s = clamp("repeat_period_s", on_s + off_s);
                Schedule::Repeated
            }
            _ => Schedule::Continuous,
        };
        self.seed = sc.seed;
    }

    /// Whether going from `self` to `other` needs new simulation runs (changes of the view, of
    /// the stepping and of the controller do not: the controller is switched in the running
    /// simulation, see [`crate::model::Model::set_controller`]).
    pub fn needs_rebuild(&self, other: &Self) -> bool {
        let strip = |s: &Self| Self {
            paused: false,
            control_on: true,
            // The load changes the running simulation (`Model::set_load`), and so do the bias,
            // the added mass and the sensor position (`Model::retarget`).
            air_speed_m_s: 0.0,
            aoa_deg: 0.0,
            bias_current_a: 0.0,
            added_mass_pct: 0.0,
            sensor_position_m: 0.0,
            sim_speed: 1.0,
            exaggeration: 1.0,
            auto_exaggeration: true,
            debug_overlay: false,
            sound: false,
            all_panels: false,
            preset: Preset::Custom,
            controller: DesignMethod::Off,
            design: 1,
            weights: None,
            lqg_weights: None,
            custom_controller: None,
            presentation: false,
            lesson: String::new(),
            lesson_step: 0,
            lesson_answer: None,
            challenge: String::new(),
            sandbox: false,
            ..s.clone()
        };
        // A challenge judges one run from t = 0: a new controller or plant starts it again.
        (!other.challenge.is_empty()
            && (self.controller_changed(other) || self.plant_changed(other)))
            || strip(self) != strip(other)
    }

    /// Whether going from `self` to `other` changes what runs (the system, the controller, the
    /// load or the plant): the preset no longer describes it.
    pub fn changes_the_run(&self, other: &Self) -> bool {
        self.needs_rebuild(other)
            || self.controller_changed(other)
            || self.load_changed(other)
            || self.plant_changed(other)
    }

    /// `self` running `other`'s controller: the fields [`Self::controller_changed`] compares
    /// (method, weighting design, edited weights, your controller).
    pub fn take_controller_from(&mut self, other: &Self) {
        self.controller = other.controller;
        self.design = other.design;
        self.weights = other.weights;
        self.lqg_weights = other.lqg_weights;
        self.custom_controller = other.custom_controller.clone();
    }

    /// Whether going from `self` to `other` changes the bias, the added mass or the sensor
    /// position: the running simulation moves onto the new plant without a restart.
    pub fn plant_changed(&self, other: &Self) -> bool {
        self.bias_current_a != other.bias_current_a
            || self.added_mass_pct != other.added_mass_pct
            || self.sensor_position_m != other.sensor_position_m
    }

    /// Whether going from `self` to `other` changes the air jet (air speed, angle of attack):
    /// the running simulation takes the new load without a restart.
    pub fn load_changed(&self, other: &Self) -> bool {
        self.air_speed_m_s != other.air_speed_m_s || self.aoa_deg != other.aoa_deg
    }

    /// Whether going from `self` to `other` changes the controller (method, weighting design
    /// or edited weights): the running simulation switches controller.
    pub fn controller_changed(&self, other: &Self) -> bool {
        self.controller != other.controller
            || self.design != other.design
            || self.weights != other.weights
            || self.lqg_weights != other.lqg_weights
            || (other.controller == DesignMethod::Custom
                && self.custom_controller != other.custom_controller)
            || self.sandbox != other.sandbox
    }

    /// `self` with the edited weights dropped when `before` had another weighting design and
    /// the same weights (edited weights belong to one design; weights given together with a
    /// new design, as a shared link does, are kept).
    pub fn weights_for_design(mut self, before: &Self) -> Self {
        if self.design != before.design && self.weights == before.weights {
            self.weights = None;
        }
        self
    }

    /// Serialises to JSON.
    pub fn to_json(&self) -> String {
        serde_json::to_string(self).unwrap_or_default()
    }

    /// Parses a complete or partial JSON object (missing fields take their defaults) and
    /// validates it.
    pub fn from_json(json: &str) -> Result<Self, String> {
        let mut v: serde_json::Value =
            serde_json::from_str(json).map_err(|e| format!("settings JSON: {e}"))?;
        if let Some(obj) = v.as_object_mut() {
            normalize_old_ids(obj);
        }
        let s: Self = serde_json::from_value(v).map_err(|e| format!("settings JSON: {e}"))?;
        s.validate()?;
        Ok(s)
    }

    /// Reads stored settings field by field: each field that reads and validates is kept,
    /// each bad or unknown field falls back to its default and gets a warning naming it (a
    /// stored bias of 99 A, or a value a later version rejects, no longer drops them all).
    /// Text that is not a JSON object gives the defaults and one warning.
    pub fn from_json_fieldwise(json: &str) -> (Self, Vec<String>) {
        let json = json.strip_prefix('\u{feff}').unwrap_or(json);
        let stored = match serde_json::from_str::<serde_json::Value>(json) {
            Ok(serde_json::Value::Object(obj)) => obj,
            Ok(_) => {
                return (
                    Self::default(),
                    vec!["stored settings: not a JSON object; defaults used".to_owned()],
                );
            }
            Err(e) => {
                return (
                    Self::default(),
                    vec![format!("stored settings: not JSON ({e}); defaults used")],
                );
            }
        };
        let mut stored = stored;
        normalize_old_ids(&mut stored);
        let mut good = match serde_json::to_value(Self::default()) {
            Ok(serde_json::Value::Object(obj)) => obj,
            _ => return (Self::default(), Vec::new()),
        };
        let mut warnings = Vec::new();
        for (key, value) in stored {
            if !good.contains_key(&key) {
                warnings.push(crate::elide::elide_input(&format!(
                    "stored setting '{key}' is unknown; ignored"
                )));
                continue;
            }
            let mut candidate = good.clone();
            candidate.insert(key.clone(), value.clone());
            let checked = sim_core::validate::json::from_value::<Self>(&serde_json::Value::Object(
                candidate.clone(),
            ))
            .map_err(|e| e.to_string())
            .and_then(|s| s.validate().map(|()| s));
            match checked {
                Ok(_) => good = candidate,
                Err(e) => warnings.push(crate::elide::elide_input(&format!(
                    "stored setting '{key}' = {value} is invalid ({e}); its default {} is used",
                    good.get(&key).map_or_else(String::new, ToString::to_string)
                ))),
            }
        }
        let settings = serde_json::from_value(serde_json::Value::Object(good)).unwrap_or_default();
        (settings, warnings)
    }

    /// Applies a partial JSON object on top of `self` (only the given fields change);
    /// unknown fields and bad values are errors, and `self` is unchanged on error.
    pub fn patched(&self, json: &str) -> Result<Self, String> {
        let patch: serde_json::Value =
            serde_json::from_str(json).map_err(|e| format!("settings JSON: {e}"))?;
        let serde_json::Value::Object(mut patch) = patch else {
            return Err("settings JSON: expected an object like {\"air_speed_m_s\": 12}".into());
        };
        normalize_old_ids(&mut patch);
        let mut patch_rest = patch.clone();
        patch_rest.remove("challenge");
        // A preset applies first; the other fields of the same patch then change it.
        let mut start = self.clone();
        let with_preset = patch.contains_key("preset");
        let names_step = patch.contains_key("lesson_step");
        let patch_names_answer = patch.contains_key("lesson_answer");
        if let Some(value) = patch.remove("preset") {
            let p = serde_json::from_value::<Preset>(value.clone())
                .map_err(|e| format!("preset: {e} (got {value})"))?;
            start.apply_preset(p);
        }
        let mut base = serde_json::to_value(&start).map_err(|e| e.to_string())?;
        let Some(obj) = base.as_object_mut() else {
            return Err("settings: internal serialisation error".into());
        };
        for (key, value) in patch {
            if !obj.contains_key(&key) {
                return Err(format!(
                    "unknown setting '{key}'; known: {}",
                    obj.keys().cloned().collect::<Vec<_>>().join(", ")
                ));
            }
            obj.insert(key, value);
        }
        let mut s: Self =
            serde_json::from_value(base).map_err(|e| format!("settings JSON: {e}"))?;
        // Naming a lesson without a step starts it; no lesson has no step.
        if s.lesson != self.lesson && !names_step {
            s.lesson_step = 1;
        }
        // An answer belongs to its step.
        if (&s.lesson, s.lesson_step) != (&self.lesson, self.lesson_step) && !patch_names_answer {
            s.lesson_answer = None;
        }
        if s.lesson.is_empty() {
            s.lesson_step = 0;
        }
        // Naming a challenge starts it on its preset (fields of the same patch on top).
        if s.challenge != self.challenge && !s.challenge.is_empty() && !with_preset {
            let ch = sim_core::scenario::challenge::Challenge::shipped(&s.challenge)
                .map_err(|e| format!("challenge: {e}"))?;
            let preset = serde_json::from_value::<Preset>(serde_json::json!(ch.preset))
                .map_err(|e| format!("challenge {}: preset {}: {e}", ch.id, ch.preset))?;
            let mut with = self.clone();
            with.apply_preset(preset);
            with.challenge = s.challenge.clone();
            return with.patched(&serde_json::Value::Object(patch_rest).to_string());
        }
        // Changing the run without naming a preset leaves the preset (as the controls do).
        if !with_preset && self.changes_the_run(&s) {
            s.preset = Preset::Custom;
        }
        s.validate()?;
        if (&s.lesson, s.lesson_step) != (&self.lesson, self.lesson_step) {
            s = s.at_lesson_step()?;
        }
        Ok(s)
    }

    /// `self` set up as its lesson step says (the step's settings patch on top), lesson and
    /// step kept; unchanged without a lesson.
    pub fn at_lesson_step(&self) -> Result<Self, String> {
        if self.lesson.is_empty() {
            return Ok(self.clone());
        }
        let step = crate::lessons::step(&self.lesson, self.lesson_step)?;
        let mut patch = step.set.clone();
        patch.remove("lesson");
        patch.remove("lesson_step");
        let mut s = self.patched(&serde_json::Value::Object(patch).to_string())?;
        s.lesson = self.lesson.clone();
        s.lesson_step = self.lesson_step;
        Ok(s)
    }

    /// Encodes as a URL fragment body (no leading `#`): `key=value` pairs joined by `&`,
    /// values percent-encoded, lists joined by `,`. Example:
    /// `v=1&blade=mr-patch&controller=mixed&design=1&air_speed_m_s=10&...`.
    pub fn to_fragment(&self) -> String {
        let mut out = vec![format!("v={FRAGMENT_VERSION}")];
        if let Ok(serde_json::Value::Object(obj)) = serde_json::to_value(self) {
            for (k, v) in obj {
                // A custom controller that does not run is kept in storage, not in links.
                if k == "custom_controller" && self.controller != DesignMethod::Custom {
                    continue;
                }
                let text = match v {
                    // Absent keys take their defaults; only the unset options are null.
                    serde_json::Value::Null => continue,
                    serde_json::Value::String(s) => s,
                    serde_json::Value::Array(items) => items
                        .iter()
                        .map(|i| i.as_str().map_or_else(|| i.to_string(), str::to_owned))
                        .collect::<Vec<_>>()
                        .join(","),
                    other => other.to_string(),
                };
                out.push(format!("{k}={}", percent_encode(&text)));
            }
        }
        out.join("&")
    }

    /// Decodes a URL fragment (with or without the leading `#`) produced by
    /// [`Self::to_fragment`]; missing keys take their defaults, unknown keys are errors.
    pub fn from_fragment(fragment: &str) -> Result<Self, String> {
        let fragment = fragment.trim_start_matches('#');
        let defaults = serde_json::to_value(Self::default()).map_err(|e| e.to_string())?;
        let Some(defaults) = defaults.as_object() else {
            return Err("settings: internal serialisation error".into());
        };
        let mut obj = serde_json::Map::new();
        for pair in fragment.split('&').filter(|p| !p.is_empty()) {
            let (k, v) = pair.split_once('=').unwrap_or((pair, ""));
            let v = percent_decode(v);
            if k == "v" {
                if v != FRAGMENT_VERSION.to_string() {
                    return Err(format!(
                        "URL: format version {v} not supported (this app reads v={FRAGMENT_VERSION})"
                    ));
                }
                continue;
            }
            // `#lesson=modes&step=2`: `step` is the lesson step.
            let k = if k == "step" { "lesson_step" } else { k };
            let Some(default) = defaults.get(k) else {
                return Err(format!("URL: unknown setting '{k}'"));
            };
            let value = match default {
                serde_json::Value::String(_) => serde_json::Value::String(v),
                serde_json::Value::Array(_) => serde_json::Value::Array(
                    v.split(',')
                        .filter(|s| !s.is_empty())
                        .map(|s| serde_json::Value::String(s.to_owned()))
                        .collect(),
                ),
                _ => serde_json::from_str(&v)
                    .map_err(|_| format!("URL: setting '{k}' has a bad value '{v}'"))?,
            };
            obj.insert(k.to_owned(), value);
        }
        normalize_old_ids(&mut obj);
        if obj.contains_key("lesson") && !obj.contains_key("lesson_step") {
            obj.insert("lesson_step".into(), 1.into());
        }
        let s: Self = serde_json::from_value(serde_json::Value::Object(obj))
            .map_err(|e| format!("URL: {e}"))?;
        s.validate()?;
        // A lesson link sets the simulator up as its step says.
        s.at_lesson_step()
    }
}

/// Version of the URL fragment format (`v=` key).
pub const FRAGMENT_VERSION: u32 = 1;

fn percent_encode(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for b in s.bytes() {
        if b.is_ascii_alphanumeric() || matches!(b, b'-' | b'_' | b'.' | b',' | b'~') {
            out.push(b as char);
        } else {
            out.push_str(&format!("%{b:02X}"));
        }
    }
    out
}

fn percent_decode(s: &str) -> String {
    let bytes = s.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        if bytes[i] == b'%' && i + 2 < bytes.len() {
            let hex = |c: u8| (c as char).to_digit(16);
            if let (Some(h), Some(l)) = (hex(bytes[i + 1]), hex(bytes[i + 2])) {
                out.push((h * 16 + l) as u8);
                i += 3;
                continue;
            }
        }
        out.push(if bytes[i] == b'+' { b' ' } else { bytes[i] });
        i += 1;
    }
    String::from_utf8_lossy(&out).into_owned()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fragment_round_trip() {
        let s = Settings {
            air_speed_m_s: 15.0,
            controller: DesignMethod::Lqg,
            compare: vec![BladeConfig::MrPatch, BladeConfig::PztPatch],
            paused: true,
            ..Default::default()
        };
        let f = s.to_fragment();
        assert!(f.starts_with("v=1&"), "{f}");
        assert_eq!(Settings::from_fragment(&format!("#{f}")), Ok(s));
    }

    #[test]
    fn fragment_rejects_bad_input() {
        assert!(Settings::from_fragment("v=1&air_speed_m_s=99").is_err());
        assert!(Settings::from_fragment("v=1&nonsense=1").is_err());
        assert!(Settings::from_fragment("v=1&controller=magic").is_err());
        assert!(Settings::from_fragment("v=2").is_err());
        let partial = Settings::from_fragment("v=1&aoa_deg=19").unwrap();
        assert_eq!(partial.aoa_deg, 19.0);
        assert_eq!(partial.blade, Settings::default().blade);
    }

    #[test]
    fn stored_settings_are_read_field_by_field_with_warnings() {
        // issue 17: one bad field dropped every stored setting without a word
        let stored = r#"{"air_speed_m_s": 15, "bias_current_a": 99, "aoa_deg": 19,
                         "blade": "steel", "colour": 1, "seed": 7}"#;
        assert!(Settings::from_json(stored).is_err());
        let (s, warnings) = Settings::from_json_fieldwise(stored);
        assert_eq!((s.air_speed_m_s, s.aoa_deg, s.seed), (15.0, 19.0, 7));
        let d = Settings::default();
        assert_eq!((s.bias_current_a, s.blade), (d.bias_current_a, d.blade));
        assert_eq!(warnings.len(), 3, "{warnings:?}");
        for (w, field) in warnings.iter().zip(["bias_current_a", "blade", "colour"]) {
            assert!(w.contains(&format!("'{field}'")), "{w}");
        }
        assert!(
            warnings[0].contains("99") && warnings[0].contains("default 2"),
            "{}",
            warnings[0]
        );
        // good stored settings read back whole and silently; junk gives defaults and a warning
        let good = Settings {
            air_speed_m_s: 12.0,
            preset: Preset::MrFilled,
            ..Settings::default()
        };
        assert_eq!(
            Settings::from_json_fieldwise(&good.to_json()),
            (good, Vec::new())
        );
        let (s, w) = Settings::from_json_fieldwise("[1, 2]");
        assert_eq!((s, w.len()), (Settings::default(), 1));
        let (s, w) = Settings::from_json_fieldwise("\u{feff}{\"seed\": 3}");
        assert_eq!((s.seed, w.len()), (3, 0));
    }

    #[test]
    fn patch_changes_only_given_fields() {
        let s = Settings::default();
        let p = s
            .patched(r#"{"air_speed_m_s": 15, "paused": true}"#)
            .unwrap();
        assert_eq!(p.air_speed_m_s, 15.0);
        assert!(p.paused);
        assert_eq!(p.blade, s.blade);
        let err = s.patched(r#"{"air_speed_m_s": 25}"#).unwrap_err();
        assert!(err.contains("air_speed_m_s") && err.contains("25"), "{err}");
        assert!(
            s.patched(r#"{"speed": 1}"#)
                .unwrap_err()
                .contains("unknown")
        );
        assert!(s.patched("[1]").is_err());
        assert!(s.patched("not json").is_err());
        let p = s
            .patched(r#"{"preset": "mr-filled-switching-lqg"}"#)
            .unwrap();
        assert_eq!(p.preset, Preset::SwitchingLqg);
        assert_eq!(p.blade, BladeConfig::MrFilled);
        let sc = sim_core::scenario::Scenario::preset("mr-filled-switching-lqg").unwrap();
        assert_eq!(p.air_speed_m_s, sc.load.air_speed_m_s);
        // The old snake_case id is an alias.
        assert_eq!(s.patched(r#"{"preset": "switching_lqg"}"#).unwrap(), p);
        // Fields given with a preset apply after it.
        let q = s
            .patched(r#"{"preset": "mr-filled-switching-lqg", "air_speed_m_s": 15, "seed": 9}"#)
            .unwrap();
        assert_eq!(
            (q.preset, q.air_speed_m_s, q.seed),
            (Preset::SwitchingLqg, 15.0, 9)
        );
    }

    #[test]
    fn a_bias_the_engine_cannot_run_is_refused_and_not_stored() {
        // issue 28 item 5: 4.5 A on the MR patch was accepted, stored, and left the page dead
        let s = Settings::default();
        for (blade, bias) in [("mr-patch", 4.5), ("mr-patch", 4.2), ("mr-filled", 17.0)] {
            let patch =
                format!(r#"{{"blade": "{blade}", "controller": "off", "bias_current_a": {bias}}}"#);
            // The data check passes (no plant is built); admitting it is refused.
            let patched = s.patched(&patch).unwrap();
            let err = crate::engine::admit(&patched).unwrap_err();
            assert!(
                err.contains("bias_current_a") && err.contains("critical"),
                "{blade} {bias}: {err}"
            );
            // stored, it falls back to the default bias with a warning naming the field
            let stored = format!(r#"{{"blade": "{blade}", "bias_current_a": {bias}}}"#);
            let (read, mut warnings) = Settings::from_json_fieldwise(&stored);
            let (read, more) = crate::engine::admit_stored(read);
            warnings.extend(more);
            assert_eq!(read.bias_current_a, s.bias_current_a, "{warnings:?}");
            assert!(
                warnings.iter().any(|w| w.contains("'bias_current_a'")),
                "{warnings:?}"
            );
            assert!(crate::engine::admit(&read).is_ok());
            assert_eq!(
                serde_json::to_value(read.blade).unwrap(),
                blade,
                "the other fields are kept"
            );
        }
        // a preset keeps a paused page paused (issue 28 item 8)
        let paused = Settings {
            paused: true,
            ..Settings::default()
        };
        assert!(
            paused
                .patched(r#"{"preset": "mr-filled-h2hinf"}"#)
                .unwrap()
                .paused
        );
        // a bias below the critical current still runs
        assert!(
            s.patched(r#"{"blade": "mr-patch", "bias_current_a": 3}"#)
                .is_ok()
        );
    }

    #[test]
    fn ids_are_the_cli_ids_and_old_ids_are_aliases() {
        let s = Settings {
            blade: BladeConfig::MrPatch,
            controller: DesignMethod::VelocityFeedback,
            preset: Preset::MrFilledAddedMass,
            ..Default::default()
        };
        let f = s.to_fragment();
        assert!(f.contains("blade=mr-patch"), "{f}");
        assert!(f.contains("controller=velocity-feedback"), "{f}");
        assert!(f.contains("preset=mr-filled-h2hinf-added-mass"), "{f}");
        // Every scenario preset id of the CLI (except the reference run) is an app preset.
        for id in sim_core::scenario::Scenario::preset_names() {
            if *id != "reference" {
                assert!(
                    Preset::ALL.iter().any(|p| p.id() == *id),
                    "preset {id} missing in the app"
                );
            }
        }
        let old = Settings::from_fragment("v=1&blade=mr_filled&controller=design3").unwrap();
        assert_eq!(old.blade, BladeConfig::MrFilled);
        assert_eq!((old.controller, old.design), (DesignMethod::Mixed, 3));
        let p = Settings::default()
            .patched(r#"{"controller": "switching_lqg", "blade": "pzt_patch"}"#)
            .unwrap();
        assert_eq!(
            (p.controller, p.blade),
            (DesignMethod::Lqg, BladeConfig::PztPatch)
        );
        let p = Settings::default()
            .patched(r#"{"controller": "design2"}"#)
            .unwrap();
        assert_eq!((p.controller, p.design), (DesignMethod::Mixed, 2));
        let err = Settings::default().patched(r#"{"design": 4}"#).unwrap_err();
        assert!(err.contains("design") && err.contains('4'), "{err}");
    }

    #[test]
    fn edited_weights_travel_in_the_link_and_belong_to_one_design() {
        use sim_core::synthesis::{DEFAULT_LQG, WeightSet, default_weights};
        let mut w = default_weights(WeightSet::Thesis, 2, 40.0, 250.0, 700.0);
        w.epsilon = 0.125;
        let s = Settings {
            controller: DesignMethod::Hinf,
            design: 2,
            weights: Some(w),
            lqg_weights: Some(LqgSpec {
                r: 3.5,
                ..DEFAULT_LQG
            }),
            ..Default::default()
        };
        let f = s.to_fragment();
        assert!(f.contains("weights=") && f.contains("lqg_weights="), "{f}");
        assert_eq!(Settings::from_fragment(&f), Ok(s.clone()));
        assert_eq!(Settings::from_json(&s.to_json()), Ok(s.clone()));
        // Unset weights are not written (short links).
        assert!(!Settings::default().to_fragment().contains("weights"));
        // A new design drops the weights edited for the old one; weights sent with the new
        // design (a link) are kept.
        let other = Settings {
            design: 3,
            ..s.clone()
        };
        assert_eq!(other.clone().weights_for_design(&s).weights, None);
        let sent = Settings {
            weights: Some(default_weights(WeightSet::Thesis, 3, 40.0, 250.0, 700.0)),
            ..other
        };
        assert!(sent.clone().weights_for_design(&s).weights.is_some());
        // Editing weights switches the controller without new runs.
        assert!(!s.needs_rebuild(&sent) && s.controller_changed(&sent));
        // Bad weights are refused with the field and the value.
        let err = s
            .patched(r#"{"lqg_weights": {"q_output": 1, "q_velocity": 0, "r": -2, "process_noise": 1, "measurement_noise": 0.1}}"#)
            .unwrap_err();
        assert!(err.contains("lqg_weights.r = -2"), "{err}");
        let bad = f.replace("0.125", "-0.125");
        let err = Settings::from_fragment(&bad).unwrap_err();
        assert!(err.contains("weights.epsilon = -0.125"), "{err}");
    }

    #[test]
    fn percent_coding_round_trip() {
        for s in ["a b&c=d%", "ünï", "%", "%4", "plain"] {
            assert_eq!(percent_decode(&percent_encode(s)), s);
        }
    }
}
