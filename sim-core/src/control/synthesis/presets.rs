//! Design presets of the thesis (stand-in table until the scenario presets in `assets/presets/`
//! carry blade, actuator and controller sections): name -> (stand-in plant, controller spec),
//! with the thesis's measured reductions.

use super::spec::{ControllerSpec, Method, WeightFilter, WeightSpec};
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
    let mut spec = ControllerSpec::new(method);
    // alpha, beta of (4.2) are not given in the thesis (assumed): the Hinf part (robustness and
    // disturbance rejection) dominates, the H2 control-cost part regularises.
    spec.beta = 0.01;
    if kind == StandinKind::PztPatch {
        // The root PZT moment drives the higher modes strongly (slope difference grows with the
        // mode number): a 10x larger W1 keeps the full-order loop stable (assumed, tuned).
        let modal = |gain: f64| WeightFilter::Modal {
            gain,
            zeta_num: 0.5,
            zeta_den: 0.015,
            omega_num_rad_s: None,
            omega_den_rad_s: None,
        };
        spec.weights = Some(WeightSpec {
            epsilon: 0.05,
            w1: modal(5.0),
            w2: modal(0.5),
            // 1.3 x the second mode of the hollow stand-in blade (58 Hz), rad/s.
            we: WeightFilter::LowPass {
                gain: 2.0,
                sigma: 474.0,
                omega_rad_s: 474.0,
            },
        });
    }
    Some(DesignPreset {
        name,
        kind,
        spec,
        thesis_reduction_db: thesis,
    })
}
