//! Actuators: electromagnet on an MR patch or the MR-filled blade, coil and current driver,
//! PZT patch, optical displacement sensor (thesis chapter 3, section 5.3).
//!
//! Sign convention shared by every actuator and by [`crate::plant`]: the blade displacement
//! `w` (m) is positive **towards the electromagnet**; a force (N) is positive along `+w`.
//! The electromagnet therefore only produces forces `>= 0` (it only pulls), and its
//! linearised stiffness `K_w` enters the blade equations as a negative stiffness.
//!
//! - [`electromagnet`]: force laws (3.1), (3.4), the fitted transmission of Table 3.1,
//!   contact at a closed gap, linearisation (3.2)/(3.5), critical bias current.
//! - [`coil`]: coil R, L behind the 0..17 A current driver (section 5.2), exact discrete step.
//! - [`pzt`]: PZT patch moment (5.2) and capacitance.
//! - [`sensor`]: optical displacement sensor with seeded Gaussian noise.

pub mod coil;
pub mod electromagnet;
pub mod pzt;
pub mod sensor;

pub use coil::Coil;
pub use electromagnet::{
    Electromagnet, MagnetForce, MagnetLinearization, MrTarget, TABLE_3_1, Table31Row, Transmission,
    VACUUM_PERMEABILITY, table_3_1_comparison,
};
pub use pzt::PztPatch;
pub use sensor::{OpticalSensor, SensorParams};

use serde::{Deserialize, Serialize};
use thiserror::Error;

use crate::validate::RangeError;

/// Errors of the actuator models (bad parameters or an operating point outside the model).
#[derive(Debug, Clone, PartialEq, Error)]
pub enum ActuatorError {
    /// A parameter outside its allowed range.
    #[error(transparent)]
    Range(#[from] RangeError),
    /// Two parameters that do not fit together (e.g. a PZT patch running past the blade end).
    #[error("{0}")]
    Inconsistent(String),
    /// A linearisation was asked at a point where the gap is closed (blade touching the magnet).
    #[error(
        "the gap is closed at the bias point (gap {gap_m} m <= minimum gap {min_gap_m} m): no linearisation"
    )]
    GapClosed {
        /// Air gap at the bias point (m).
        gap_m: f64,
        /// Contact (minimum) gap of the model (m).
        min_gap_m: f64,
    },
}

/// Which actuator drives the blade (the `--actuator` of `bladesim force` / `bladesim plant`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum ActuatorKind {
    /// Electromagnet over the MR layer patch (section 3.1, 5.2). Input: coil current (A).
    #[default]
    MrPatch,
    /// Electromagnet over the MR-fluid-filled blade (section 3.2, 5.5). Input: coil current (A).
    MrFilled,
    /// PZT patch P-876.A12 (section 5.3). Input: voltage (V).
    Pzt,
    /// No actuator (the bare blade of Table 2.1).
    None,
}

impl ActuatorKind {
    /// The name used on the command line and in files (`mr-patch`, `mr-filled`, `pzt`,
    /// `none`).
    pub fn name(self) -> &'static str {
        match self {
            Self::MrPatch => "mr-patch",
            Self::MrFilled => "mr-filled",
            Self::Pzt => "pzt",
            Self::None => "none",
        }
    }

    /// Parses a name of [`Self::name`].
    pub fn from_name(name: &str) -> Option<Self> {
        [Self::MrPatch, Self::MrFilled, Self::Pzt, Self::None]
            .into_iter()
            .find(|k| k.name() == name)
    }

    /// Whether the actuator is the electromagnet (on the MR patch or the MR-filled blade).
    pub fn is_magnet(self) -> bool {
        matches!(self, Self::MrPatch | Self::MrFilled)
    }
}
