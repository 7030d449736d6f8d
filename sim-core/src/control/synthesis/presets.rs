//! Design presets of the thesis (stand-in table until the scenario presets in `assets/presets/`
//! carry blade, actuator and controller sections): name -> (stand-in plant, controller spec),
//! with the thesis's measured reductions.

use super::spec::{ControllerSpec, Method};
use super::standin::StandinKind;

/// A design preset.
#[derive(Debug, Clone)]
pub struct DesignPreset {
    /// Preset name.
    pub name: &'static str,
    /// Which stand-in blade/actuator.
    pub kind: StandinKind,
    /// Controller section.
    pub spec: ControllerSpec,
    /// Thesis gain reduction at modes 1 and 2, dB (Tables 5.1, 5.3, 5.5; section 5.6.6).
    pub thesis_reduction_db: [f64; 2],
}

/// The names of every design preset.
pub const PRESET_NAMES: [&str; 4] = [
    "mr-patch-h2hinf",
    "pzt-patch-h2hinf",
    "mr-filled-h2hinf",
    "mr-filled-switching-lqg",
];

/// Looks a preset up by name.
pub fn design_preset(name: &str) -> Option<DesignPreset> {
    let (kind, method, thesis) = match name {
        // Table 5.1
        "mr-patch-h2hinf" => (StandinKind::MrPatch, Method::Mixed, [36.15, 9.67]),
        // Table 5.3
        "pzt-patch-h2hinf" => (StandinKind::PztPatch, Method::Mixed, [29.82, 14.19]),
        // Table 5.5
        "mr-filled-h2hinf" => (StandinKind::MrFilled, Method::Mixed, [15.83, 13.07]),
        // Section 5.6.6
        "mr-filled-switching-lqg" => (StandinKind::MrFilled, Method::Lqg, [18.53, 9.36]),
        _ => return None,
    };
    let name = PRESET_NAMES.iter().find(|n| **n == name)?;
    Some(DesignPreset {
        name,
        kind,
        spec: ControllerSpec::new(method),
        thesis_reduction_db: thesis,
    })
}
