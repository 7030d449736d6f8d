//! Errors of scenarios and of the design service.

use thiserror::Error;

use super::shipped::ShippedError;
use crate::blade::BladeError;
use crate::plant::PlantError;
use crate::sim::SimError;
use crate::synthesis::SynthesisError;
use crate::validate::RangeError;
use crate::validate::json::JsonError;

impl From<JsonError> for ScenarioError {
    fn from(e: JsonError) -> Self {
        Self::Json(e)
    }
}

impl From<BladeError> for ScenarioError {
    fn from(e: BladeError) -> Self {
        Self::Blade(e)
    }
}

impl From<PlantError> for ScenarioError {
    fn from(e: PlantError) -> Self {
        Self::Plant(e)
    }
}

/// Errors of scenario parsing, validation and building.
#[derive(Debug, Error)]
pub enum ScenarioError {
    /// The JSON text is not a valid scenario (syntax, unknown field, wrong type); the message
    /// names the JSON path of the offending value.
    #[error("invalid scenario JSON: {0}")]
    Json(JsonError),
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
    /// The blade model refused the blade section. (Not a `#[source]`: the message already
    /// includes it, and `{:#}` would print it twice.)
    #[error("blade: {0}")]
    Blade(BladeError),
    /// The plant assembly refused the scenario (its message included, not a `#[source]`).
    #[error("plant: {0}")]
    Plant(PlantError),
    /// The controller could not be made (the message names the method and why).
    #[error(transparent)]
    Design(#[from] DesignError),
    /// The bias current is above the critical current of this configuration: the magnet's
    /// negative stiffness exceeds the blade's, so the open loop pulls the blade onto the magnet
    /// (refused rather than simulated: the linear designs and the metrics assume a stable
    /// equilibrium at the gap).
    #[error(
        "actuator.bias_current_a = {bias_a} A is above the critical bias current {critical_a:.3} A \
         of this configuration ({config} blade, this magnet position, gap and modes): the open \
         loop is statically unstable and the blade would rest on the magnet; use a bias below \
         {critical_a:.3} A"
    )]
    BiasAboveCritical {
        /// The requested bias current, A.
        bias_a: f64,
        /// The critical bias current of the configuration (`PlantModel::critical_bias_current_a`), A.
        critical_a: f64,
        /// The blade configuration (`mr-filled`, `mr-patch`).
        config: String,
    },
    /// Another inconsistency (the message names the fields).
    #[error("{0}")]
    Invalid(String),
}

/// Why a controller could not be made.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum DesignError {
    /// The plant could not be built or linearised.
    #[error("controller ({method}): design plant: {message}")]
    Plant {
        /// The method asked for.
        method: &'static str,
        /// What went wrong.
        message: String,
    },
    /// The synthesis failed, or its controller does not pass the checks.
    #[error("controller ({method}): {error}{note}")]
    Synthesis {
        /// The method asked for.
        method: &'static str,
        /// What went wrong.
        error: SynthesisError,
        /// Why a shipped design was not used, if one was asked for.
        note: String,
    },
    /// The named shipped design could not be read.
    #[error("controller ({method}): {error}")]
    Shipped {
        /// The method asked for.
        method: &'static str,
        /// What went wrong.
        error: ShippedError,
    },
}

impl DesignError {
    /// The LMI request of a design this build hands to a solver elsewhere (the page's design
    /// worker), if that is why it stopped.
    pub fn solve_elsewhere(&self) -> Option<&crate::synthesis::lmi_job::LmiRequest> {
        match self {
            Self::Synthesis {
                error: SynthesisError::SolveElsewhere(r),
                ..
            } => Some(r),
            _ => None,
        }
    }

    /// Whether the design stopped to hand its LMI to a solver elsewhere.
    pub fn is_solve_elsewhere(&self) -> bool {
        self.solve_elsewhere().is_some()
    }
}
