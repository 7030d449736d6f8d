//! Shipped controller designs (`assets/controllers/*.json`): the output of `bladesim --json
//! design` for the thesis presets, embedded in the binary so that the web build (no LMI
//! solver) runs the mixed H2/Hinf designs. [`ShippedDesign`] is the file's typed form.

use serde::{Deserialize, Serialize};

use crate::lti::{StateSpace, SysJson};
use crate::synthesis::DesignMethod;

/// One shipped design file (the JSON of `bladesim --json design`, without the `plant` key).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ShippedDesign {
    /// The preset it was designed for.
    pub preset: String,
    /// How it was made.
    pub method: DesignMethod,
    /// Weighting design 1 to 3.
    pub design: u8,
    /// The continuous controller `u = K y`.
    pub controller: SysJson,
    /// The discretised controller that runs.
    pub controller_discrete: SysJson,
    /// Its sample rate, Hz.
    pub sample_rate_hz: f64,
    /// Guaranteed Hinf bound (`null` when the method gives none).
    #[serde(default)]
    pub gamma_bound: Option<f64>,
    /// Guaranteed H2 bound.
    #[serde(default)]
    pub h2_bound: Option<f64>,
    /// Achieved closed-loop Hinf norm on the generalised plant.
    #[serde(default)]
    pub achieved_hinf: Option<f64>,
    /// Achieved closed-loop H2 norm on the generalised plant.
    #[serde(default)]
    pub achieved_h2: Option<f64>,
    /// `alpha ||T_inf||^2 + beta ||T_2||^2` (4.2).
    #[serde(default)]
    pub objective: Option<f64>,
    /// Synthesis time when it was made, ms.
    pub solve_ms: f64,
    /// Every other key of the file (stability, per-mode reduction, ...), kept as written.
    #[serde(flatten)]
    pub rest: serde_json::Map<String, serde_json::Value>,
}

/// Errors of reading a shipped design.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ShippedError {
    /// No design of that name in `assets/controllers/`.
    #[error("controller.shipped = `{0}` is not a design in assets/controllers/")]
    Unknown(String),
    /// The file does not parse.
    #[error("shipped design `{name}`: {message}")]
    Invalid {
        /// The design's name.
        name: String,
        /// What is wrong.
        message: String,
    },
}

macro_rules! shipped {
    ($($n:literal),* $(,)?) => {
        /// Names of the shipped designs.
        pub const SHIPPED_NAMES: &[&str] = &[$($n),*];

        /// The JSON text of a shipped design.
        pub fn shipped_text(name: &str) -> Option<&'static str> {
            match name {
                $($n => Some(include_str!(concat!("../../../assets/controllers/", $n, ".json"))),)*
                _ => None,
            }
        }
    };
}

shipped!(
    "mr-filled-h2hinf.mixed",
    "mr-filled-h2hinf.mixed-d2",
    "mr-filled-h2hinf.mixed-d3",
    "mr-filled-switching-lqg.lqg",
    "mr-patch-h2hinf.mixed",
    "mr-patch-h2hinf.mixed-d2",
    "mr-patch-h2hinf.mixed-d3",
    "pzt-patch-h2hinf.mixed",
    "pzt-patch-h2hinf.mixed-d2",
    "pzt-patch-h2hinf.mixed-d3",
);

/// Name of the shipped mixed H2/Hinf design of weighting `design` (1 to 3) for the design
/// preset `preset` (e.g. `mr-patch-h2hinf`): `P.mixed` for Design-1 (the one the presets
/// name), `P.mixed-d2` and `P.mixed-d3` for the others (`assets/controllers/generate.sh`).
pub fn shipped_mixed_name(preset: &str, design: u8) -> String {
    if design == 1 {
        format!("{preset}.mixed")
    } else {
        format!("{preset}.mixed-d{design}")
    }
}

impl ShippedDesign {
    /// Reads the shipped design `name`.
    pub fn load(name: &str) -> Result<Self, ShippedError> {
        let text = shipped_text(name).ok_or_else(|| ShippedError::Unknown(name.to_owned()))?;
        Self::from_json_str(name, text)
    }

    /// Parses a design file's text (`name` for the messages).
    pub fn from_json_str(name: &str, text: &str) -> Result<Self, ShippedError> {
        let invalid = |message: String| ShippedError::Invalid {
            name: name.to_owned(),
            message,
        };
        let d: Self = serde_json::from_str(text).map_err(|e| invalid(e.to_string()))?;
        let k = d.discrete().map_err(|e| invalid(e.to_string()))?;
        if k.dt.is_none() {
            return Err(invalid("controller_discrete has no sample time".into()));
        }
        d.continuous().map_err(|e| invalid(e.to_string()))?;
        Ok(d)
    }

    /// The continuous controller.
    pub fn continuous(&self) -> Result<StateSpace, crate::lti::ControlError> {
        self.controller.to_state_space()
    }

    /// The discrete controller.
    pub fn discrete(&self) -> Result<StateSpace, crate::lti::ControlError> {
        self.controller_discrete.to_state_space()
    }

    /// The shipped mixed design of weighting `design` for `preset`, if one exists.
    pub fn mixed_for(preset: &str, design: u8) -> Option<String> {
        let name = shipped_mixed_name(preset, design);
        Self::load(&name)
            .ok()
            .filter(|d| d.method == DesignMethod::Mixed && d.design == design)
            .map(|_| name)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_shipped_file_reads_and_names_its_method_and_design() {
        for name in SHIPPED_NAMES {
            let d = ShippedDesign::load(name).unwrap_or_else(|e| panic!("{e}"));
            assert!((1..=3).contains(&d.design), "{name}");
            assert!(d.discrete().unwrap().dt.is_some());
            assert!(name.starts_with(&d.preset), "{name}: preset {}", d.preset);
        }
        assert_eq!(
            ShippedDesign::mixed_for("pzt-patch-h2hinf", 3).as_deref(),
            Some("pzt-patch-h2hinf.mixed-d3")
        );
        assert!(ShippedDesign::mixed_for("reference", 1).is_none());
        assert!(matches!(
            ShippedDesign::load("nope"),
            Err(ShippedError::Unknown(_))
        ));
        let bad = ShippedDesign::from_json_str("x", "{}").unwrap_err();
        assert!(bad.to_string().contains("shipped design `x`"), "{bad}");
    }
}
