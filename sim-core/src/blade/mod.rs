//! Structural models of the blade element: equivalent beam and lumped N-element model
//! (thesis chapter 2), corrected where the printed equations are wrong (`docs/model.md`,
//! section 1).
//!
//! - [`BladeSpec`]: configuration (hollow, MR-filled, MR patch, PZT patch), parameter set
//!   ([`ParamSet::Calibrated`] reproduces Table 2.1, [`ParamSet::Table52`] is the Table 5.2
//!   rectangle), point mass, damping, optional G* and magnet springs.
//! - [`beam_model`]: exact cantilever modes, or Rayleigh-Ritz on them for non-uniform blades.
//! - [`lumped_model`]: N rigid elements with bending springs (correct clamp spring 2 EI/dL).
//! - [`ModalModel`]: frequencies, damping, mass-normalised mode shapes, deflection, modal
//!   state space (eqs 2.22 to 2.25 and 2.47 to 2.50), reduction by [`ModalModel::truncate`].
//! - [`multiplicative_uncertainty`]: Delta_m of eq 4.7.
//! - [`static_compliance_m_n`], [`critical_negative_stiffness_n_m`]: statics (magnet stability).

mod beam;
pub mod cantilever;
mod eigen;
mod lumped;
mod modal;
mod params;
mod spec;
mod statics;
mod uncertainty;

pub use beam::{beam_model, beam_model_modes, beam_model_with_basis};
pub use lumped::{LumpedMatrices, MAX_ELEMENTS, lumped_matrices, lumped_model};
pub use modal::{BladeInput, ModalModel, ModelKind, ShapeTable};
pub use params::{
    ALUMINIUM_DENSITY_KG_M3, ALUMINIUM_YOUNGS_MODULUS_PA, BLADE_LENGTH_M, BladeParams,
    FILL_VOLUME_M3, MRF122EG_DENSITY_KG_M3, MrPatchParams, ParamSet, ParseNameError,
    PztPatchParams, TABLE52_THICKNESS_M, TABLE52_WIDTH_M,
};
pub use spec::{BladeConfig, BladeSpec, MAX_POINT_MASS_RATIO, PointSpring, RayleighDamping};
pub use statics::{critical_negative_stiffness_n_m, static_compliance_m_n};
pub use uncertainty::multiplicative_uncertainty;

use crate::lti::ControlError;
use crate::validate::RangeError;

/// Full-order bandwidth of the thesis, Hz (section 2.1.1: every mode up to 1 kHz).
pub const FULL_ORDER_MAX_FREQ_HZ: f64 = 1000.0;
/// Largest accepted `max_freq_hz`.
pub const MAX_FREQ_HZ: f64 = 1.0e7;

/// What can go wrong when building a blade model.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum BladeError {
    /// A user-supplied value out of range (names field, value, range).
    #[error(transparent)]
    Range(#[from] RangeError),
    /// The stiffness is not positive definite (e.g. a magnet's negative stiffness above the
    /// critical value): the open-loop blade is statically unstable.
    #[error(
        "the blade is statically unstable: lowest eigenvalue {eigenvalue_rad2_s2:.4e} rad2/s2 (negative stiffness too large)"
    )]
    Unstable {
        /// The lowest eigenvalue omega^2, rad2/s2 (<= 0).
        eigenvalue_rad2_s2: f64,
    },
    /// No mode lies below the requested maximum frequency.
    #[error("no mode below max_freq_hz = {max_freq_hz} Hz (the first is at {first_hz:.3} Hz)")]
    NoModes {
        /// The requested limit, Hz.
        max_freq_hz: f64,
        /// The first natural frequency, Hz.
        first_hz: f64,
    },
    /// A numerical failure (should not happen for valid input).
    #[error("numerical failure: {0}")]
    Numerical(String),
    /// Building the state space failed.
    #[error(transparent)]
    Control(#[from] ControlError),
}

#[cfg(test)]
mod tests;
