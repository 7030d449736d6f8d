//! Design presets of the thesis on the real plant assembly: the scenario preset
//! (`assets/presets/<name>.json`, [`Scenario::preset`]) gives the blade, actuator, sensor and
//! load; [`plant_spec_for`] turns it into a [`PlantSpec`] of `sim_core::plant` (reduced 2-mode +
//! full-order design plants); the controller section comes from a name -> [`ControllerSpec`]
//! table here until the scenario's `controller` section carries a `ControllerSpec` (branch
//! wire-sim, REQUESTS.md 17:20).

use super::SynthesisError;
use super::design::DesignPlant;
use super::spec::{ControllerSpec, Method};
use crate::plant::PlantSpec;
use crate::scenario::Scenario;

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

/// Sensor position used for the designs, m, in place of the scenario presets' 0.5 m (assumed
/// there). Measured on branch wire-design (17:26 UTC): with the sensor at 0.5 m every Riccati
/// Hinf and LMI mixed design on the real full-order plants (mr-patch, pzt-patch, mr-filled) is
/// rejected as unstable (mode 3 is strongly observable there and not in the 2-mode design
/// model: spillover), and switching LQG spills 2.2 dB onto mode 3. At 0.7 m
/// (`actuator::SensorParams` default, near the node of mode 3 at x/L = 0.868) the plant
/// assembly's own tests design stable loops. Requested from wire-sim (REQUESTS.md 17:28):
/// sensor.position_m = 0.7 in the thesis presets; then this override goes.
pub const DESIGN_SENSOR_POSITION_M: f64 = 0.7;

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
    let mut spec = ControllerSpec::new(method);
    // alpha, beta of (4.2) are not given in the thesis (assumed): the Hinf part (robustness and
    // disturbance rejection) dominates, the H2 control-cost part regularises.
    spec.beta = 0.01;
    spec.sample_rate_hz = scenario.rates.control_hz;
    // The same scenario -> plant mapping the simulator's designs use.
    let mut plant = crate::scenario::design::plant_spec(&scenario, &spec);
    plant.sensor.position_m = DESIGN_SENSOR_POSITION_M;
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
