//! User settings: what the user chose (not what the simulation computed).
//!
//! [`Settings`] is (de)serialised with serde: to JSON (eframe storage, the JavaScript API) and
//! to a URL fragment (`#v=1&blade=mr_patch&controller=design1&air_speed_m_s=10&...`, see
//! [`Settings::to_fragment`]). Every field has a default (`#[serde(default)]`), so old or
//! partial inputs load.

use serde::{Deserialize, Serialize};
use sim_core::validate::check_range;

/// Blade configuration (thesis chapters 3 and 5).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum BladeConfig {
    /// Hollow aluminium blade, no actuator (Table 2.1 "hollow").
    Hollow,
    /// Blade filled with 87 mL MRF-122EG, electromagnet acting on the blade (section 3.2, 5.5).
    MrFilled,
    /// MR layer patch with an electromagnet (section 3.1, 5.2).
    #[default]
    MrPatch,
    /// PZT patch P-876.A12 (section 5.3).
    PztPatch,
}

impl BladeConfig {
    /// All configurations, in UI order.
    pub const ALL: [Self; 4] = [Self::Hollow, Self::MrFilled, Self::MrPatch, Self::PztPatch];

    /// Label shown in the UI.
    pub fn label(self) -> &'static str {
        match self {
            Self::Hollow => "Hollow",
            Self::MrFilled => "MR-filled",
            Self::MrPatch => "MR patch",
            Self::PztPatch => "PZT patch",
        }
    }

    /// Name of the actuator acting on this configuration.
    pub fn actuator_label(self) -> &'static str {
        match self {
            Self::Hollow => "none",
            Self::MrFilled | Self::MrPatch => "electromagnet",
            Self::PztPatch => "PZT",
        }
    }
}

/// Controller choice (thesis chapters 4, 5).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum ControllerChoice {
    /// No control.
    #[default]
    Off,
    /// Mixed H2/Hinf, weighting Design-1 (eqs 4.4-4.6).
    Design1,
    /// Mixed H2/Hinf, weighting Design-2 (eqs 4.9-4.11).
    Design2,
    /// Mixed H2/Hinf, weighting Design-3 (eqs 4.12-4.14).
    Design3,
    /// Riccati (central) Hinf controller.
    Hinf,
    /// Band-limited direct velocity feedback built into sim-core (adds 10 % damping to mode 1;
    /// not one of the thesis's controllers).
    VelocityFeedback,
    /// Switching LQG with the positive-current algorithm (section 5.6).
    SwitchingLqg,
}

impl ControllerChoice {
    /// All choices, in UI order.
    pub const ALL: [Self; 7] = [
        Self::Off,
        Self::Design1,
        Self::Design2,
        Self::Design3,
        Self::Hinf,
        Self::SwitchingLqg,
        Self::VelocityFeedback,
    ];

    /// Label shown in the UI.
    pub fn label(self) -> &'static str {
        match self {
            Self::Off => "Off",
            Self::Design1 => "H2/Hinf Design 1",
            Self::Design2 => "H2/Hinf Design 2",
            Self::Design3 => "H2/Hinf Design 3",
            Self::Hinf => "Hinf (Riccati)",
            Self::SwitchingLqg => "Switching LQG",
            Self::VelocityFeedback => "Velocity feedback (built-in)",
        }
    }
}

/// Control schedule of a run.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum Schedule {
    /// Control on all the time.
    #[default]
    Continuous,
    /// Control switched on and off repeatedly (the thesis's 30 s "repeated control" runs,
    /// section 5.4). Period: [`Settings::repeat_period_s`].
    Repeated,
}

/// Thesis experiment presets.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum Preset {
    /// The user's own settings.
    #[default]
    Custom,
    /// MR patch, Design 1, 10 m/s, 17.2 deg (section 5.2, Table 5.1).
    MrPatch,
    /// PZT patch, mixed H2/Hinf, 10 m/s, 17.2 deg (section 5.3, Table 5.3).
    PztPatch,
    /// MR-filled blade, mixed H2/Hinf, 10 m/s (section 5.5, Table 5.5).
    MrFilled,
    /// MR-filled blade, switching LQG (section 5.6).
    SwitchingLqg,
    /// Repeated control for the power comparison (section 5.4, Table 5.4).
    PowerComparison,
}

impl Preset {
    /// All presets, in UI order.
    pub const ALL: [Self; 6] = [
        Self::Custom,
        Self::MrPatch,
        Self::PztPatch,
        Self::MrFilled,
        Self::SwitchingLqg,
        Self::PowerComparison,
    ];

    /// Label shown in the UI.
    pub fn label(self) -> &'static str {
        match self {
            Self::Custom => "Custom",
            Self::MrPatch => "5.2 MR patch",
            Self::PztPatch => "5.3 PZT patch",
            Self::MrFilled => "5.5 MR-filled",
            Self::SwitchingLqg => "5.6 Switching LQG",
            Self::PowerComparison => "5.4 Power MR vs PZT",
        }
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
    /// Controller.
    pub controller: ControllerChoice,
    /// Air-jet speed at the nozzle [m/s], 0 to 20 (thesis uses 10 and 15, section 5.1).
    pub air_speed_m_s: f64,
    /// Angle of attack [deg], 0 to 30 (thesis: 17.2 and 19 deg, above stall at about 14).
    pub aoa_deg: f64,
    /// Added tip mass as a fraction of the blade mass [%], 0 to 30 (thesis robustness tests:
    /// 12 %, 6 % for the switching test).
    pub added_mass_pct: f64,
    /// Electromagnet bias current i0 [A], 0 to 17 (driver range, section 3).
    pub bias_current_a: f64,
    /// Control schedule.
    pub schedule: Schedule,
    /// Period of the repeated schedule [s] (on for half, off for half), 0.5 to 30.
    pub repeat_period_s: f64,
    /// Simulated seconds per wall-clock second, 0.01 to 10.
    pub sim_speed: f64,
    /// Paused.
    pub paused: bool,
    /// Deflection exaggeration in the blade view, 1 to 500 (1 = true scale).
    pub exaggeration: f64,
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
}

impl Default for Settings {
    fn default() -> Self {
        Self {
            preset: Preset::Custom,
            blade: BladeConfig::MrPatch,
            controller: ControllerChoice::Off,
            air_speed_m_s: 10.0,
            aoa_deg: 17.2,
            added_mass_pct: 0.0,
            bias_current_a: 2.0,
            schedule: Schedule::Continuous,
            repeat_period_s: 10.0,
            sim_speed: 1.0,
            paused: false,
            exaggeration: 20.0,
            seed: 1,
            compare: Vec::new(),
            debug_overlay: false,
            sound: false,
            all_panels: false,
        }
    }
}

/// Allowed ranges of the numeric settings: (field, min, max, unit).
pub const RANGES: [(&str, f64, f64, &str); 7] = [
    ("air_speed_m_s", 0.0, 20.0, "m/s"),
    ("aoa_deg", 0.0, 30.0, "deg"),
    ("added_mass_pct", 0.0, 30.0, "%"),
    ("bias_current_a", 0.0, 17.0, "A"),
    ("repeat_period_s", 0.5, 30.0, "s"),
    ("sim_speed", 0.01, 10.0, ""),
    ("exaggeration", 1.0, 500.0, ""),
];

impl Settings {
    /// Checks every numeric field against [`RANGES`]; the error names field, value and range.
    pub fn validate(&self) -> Result<(), String> {
        let values = [
            self.air_speed_m_s,
            self.aoa_deg,
            self.added_mass_pct,
            self.bias_current_a,
            self.repeat_period_s,
            self.sim_speed,
            self.exaggeration,
        ];
        for ((field, min, max, unit), value) in RANGES.iter().zip(values) {
            check_range(field, value, *min, *max, unit).map_err(|e| e.to_string())?;
        }
        if self.compare.len() > 3 {
            return Err(format!(
                "compare: {} configurations given, allowed 0 to 3",
                self.compare.len()
            ));
        }
        Ok(())
    }

    /// Applies a preset (thesis experiment) and records it in `preset`.
    pub fn apply_preset(&mut self, preset: Preset) {
        let keep = Self {
            exaggeration: self.exaggeration,
            debug_overlay: self.debug_overlay,
            sound: self.sound,
            all_panels: self.all_panels,
            sim_speed: self.sim_speed,
            ..Self::default()
        };
        *self = keep;
        self.preset = preset;
        match preset {
            Preset::Custom => {}
            Preset::MrPatch => {
                self.blade = BladeConfig::MrPatch;
                self.controller = ControllerChoice::Design1;
            }
            Preset::PztPatch => {
                self.blade = BladeConfig::PztPatch;
                self.controller = ControllerChoice::Design1;
            }
            Preset::MrFilled => {
                self.blade = BladeConfig::MrFilled;
                self.controller = ControllerChoice::Design1;
            }
            Preset::SwitchingLqg => {
                self.blade = BladeConfig::MrFilled;
                self.controller = ControllerChoice::SwitchingLqg;
            }
            Preset::PowerComparison => {
                self.blade = BladeConfig::MrPatch;
                self.controller = ControllerChoice::Design1;
                self.schedule = Schedule::Repeated;
                self.compare = vec![BladeConfig::MrPatch, BladeConfig::PztPatch];
            }
        }
    }

    /// Whether going from `self` to `other` needs new simulation runs (changes of the view, of
    /// the stepping and of the controller do not: the controller is switched in the running
    /// simulation, see [`crate::model::Model::set_controller`]).
    pub fn needs_rebuild(&self, other: &Self) -> bool {
        let strip = |s: &Self| Self {
            paused: false,
            sim_speed: 1.0,
            exaggeration: 1.0,
            debug_overlay: false,
            sound: false,
            all_panels: false,
            preset: Preset::Custom,
            controller: ControllerChoice::Off,
            ..s.clone()
        };
        strip(self) != strip(other)
    }

    /// Serialises to JSON.
    pub fn to_json(&self) -> String {
        serde_json::to_string(self).unwrap_or_default()
    }

    /// Parses a complete or partial JSON object (missing fields take their defaults) and
    /// validates it.
    pub fn from_json(json: &str) -> Result<Self, String> {
        let s: Self = serde_json::from_str(json).map_err(|e| format!("settings JSON: {e}"))?;
        s.validate()?;
        Ok(s)
    }

    /// Applies a partial JSON object on top of `self` (only the given fields change);
    /// unknown fields and bad values are errors, and `self` is unchanged on error.
    pub fn patched(&self, json: &str) -> Result<Self, String> {
        let patch: serde_json::Value =
            serde_json::from_str(json).map_err(|e| format!("settings JSON: {e}"))?;
        let serde_json::Value::Object(patch) = patch else {
            return Err("settings JSON: expected an object like {\"air_speed_m_s\": 12}".into());
        };
        let mut base = serde_json::to_value(self).map_err(|e| e.to_string())?;
        let Some(obj) = base.as_object_mut() else {
            return Err("settings: internal serialisation error".into());
        };
        let mut preset = None;
        for (key, value) in patch {
            if key == "preset" {
                preset = Some(
                    serde_json::from_value::<Preset>(value.clone())
                        .map_err(|e| format!("preset: {e} (got {value})"))?,
                );
                continue;
            }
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
        if let Some(p) = preset {
            s.apply_preset(p);
        }
        s.validate()?;
        Ok(s)
    }

    /// Encodes as a URL fragment body (no leading `#`): `key=value` pairs joined by `&`,
    /// values percent-encoded, lists joined by `,`. Example:
    /// `v=1&blade=mr_patch&controller=design1&air_speed_m_s=10&...`.
    pub fn to_fragment(&self) -> String {
        let mut out = vec![format!("v={FRAGMENT_VERSION}")];
        if let Ok(serde_json::Value::Object(obj)) = serde_json::to_value(self) {
            for (k, v) in obj {
                let text = match v {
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
        let s: Self = serde_json::from_value(serde_json::Value::Object(obj))
            .map_err(|e| format!("URL: {e}"))?;
        s.validate()?;
        Ok(s)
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
            controller: ControllerChoice::SwitchingLqg,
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
        let p = s.patched(r#"{"preset": "switching_lqg"}"#).unwrap();
        assert_eq!(p.controller, ControllerChoice::SwitchingLqg);
        assert_eq!(p.blade, BladeConfig::MrFilled);
    }

    #[test]
    fn percent_coding_round_trip() {
        for s in ["a b&c=d%", "ünï", "%", "%4", "plain"] {
            assert_eq!(percent_decode(&percent_encode(s)), s);
        }
    }
}
