//! Design presets of the thesis on the real plant assembly: the scenario preset
//! (`assets/presets/<name>.json`, [`Scenario::preset`]) gives the blade, actuator, sensor and
//! load and the controller section; [`crate::scenario::design::plant_spec`] turns it into a
//! [`PlantSpec`] of `sim_core::plant` (reduced 2-mode + full-order design plants). The thesis's
//! reductions per design are kept here.

use super::SynthesisError;
use super::design::DesignPlant;
use super::spec::{ControllerSpec, Method};
use crate::plant::PlantSpec;
use crate::scenario::{ControllerSection, Scenario};

/// A design preset: scenario (plant data) + controller spec + the thesis's reductions.
#[derive(Debug, Clone)]
pub struct DesignPreset {
    /// Preset name (a scenario preset id).
    pub name: &'static str,
    /// The scenario preset the plant is built from.
    pub scenario: Scenario,
    /// The plant-assembly spec derived from the scenario.
    pub plant: PlantSpec,
    /// Controller section.
    pub spec: ControllerSpec,
    /// Thesis gain reduction at modes 1 and 2, dB (Tables 5.1, 5.3, 5.5; section 5.6.6);
    /// for the `-aoa19` / `-added-mass` / `-15ms` variants the nominal design's figures.
    pub thesis_reduction_db: [f64; 2],
}

/// The names of the thesis designs (the nominal scenario presets).
pub const PRESET_NAMES: [&str; 4] = [
    "mr-patch-h2hinf",
    "pzt-patch-h2hinf",
    "mr-filled-h2hinf",
    "mr-filled-switching-lqg",
];

/// Looks a preset up by name: every scenario preset whose name starts with one of
/// [`PRESET_NAMES`] (so `-aoa19`, `-added-mass`, `-15ms` variants too).
pub fn design_preset(name: &str) -> Option<DesignPreset> {
    let base = PRESET_NAMES
        .iter()
        .copied()
        .filter(|b| name.starts_with(b))
        .max_by_key(|b| b.len())?;
    let (method, thesis) = match base {
        // Table 5.1
        "mr-patch-h2hinf" => (Method::Mixed, [36.15, 9.67]),
        // Table 5.3
        "pzt-patch-h2hinf" => (Method::Mixed, [29.82, 14.19]),
        // Table 5.5
        "mr-filled-h2hinf" => (Method::Mixed, [15.83, 13.07]),
        // Section 5.6.6
        _ => (Method::Lqg, [18.53, 9.36]),
    };
    let name = Scenario::preset_names()
        .iter()
        .copied()
        .find(|n| *n == name)?;
    let scenario = Scenario::preset(name).ok()?;
    // The scenario's own controller section when it names a synthesis method; otherwise (a
    // preset still on the built-in velocity feedback) the thesis method with the presets'
    // objective weights: alpha, beta of (4.2) are not given in the thesis (assumed: the Hinf
    // part, robustness and disturbance rejection, dominates; the H2 control-cost part
    // regularises).
    let spec = match &scenario.controller {
        ControllerSection::Synthesis(s) if s.method != Method::Off => (**s).clone(),
        _ => {
            let mut s = ControllerSpec::new(method);
            s.beta = 0.01;
            s.sample_rate_hz = scenario.rates.control_hz;
            s
        }
    };
    // The same scenario -> plant mapping the simulator's designs use (sensor at the preset's
    // 0.7 m).
    let plant = crate::scenario::design::plant_spec(&scenario, &spec);
    Some(DesignPreset {
        name,
        scenario,
        plant,
        spec,
        thesis_reduction_db: thesis,
    })
}

impl DesignPreset {
    /// The design plants (reduced + full order) of this preset, from `sim_core::plant`.
    pub fn design_plant(&self) -> Result<DesignPlant, SynthesisError> {
        let mut p = self.plant.clone();
        p.reduced_modes = self.spec.reduced_modes;
        DesignPlant::from_plant_spec(&p)
    }
}
