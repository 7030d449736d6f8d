//! Controller synthesis: mixed H2/Hinf output feedback via LMIs (thesis chapter 4, MATLAB
//! `hinfmix`), Hinf by Riccati equations (Glover-Doyle), switching LQG (section 5.6), the
//! weighting designs 1 to 3 (section 4.2) and discretisation for the run-time controller.
//!
//! The LMI solver (Clarabel with PSD cones) is the feature `lmi`: natively with the system
//! OpenBLAS, on `wasm32` with the pure-Rust routines of [`lapack_shim`] (the page's design
//! worker). A build without it (the page's main thread) hands the LMI to the worker through
//! [`lmi_job`]; Riccati Hinf and LQG work everywhere.
//!
//! Layer: above `plant` (the design plants) and `lti`; nothing here knows the engine or the
//! scenarios.

pub mod analysis;
pub mod design;
pub mod genplant;
pub mod hinf_riccati;
pub mod lapack_shim;
#[cfg(feature = "lmi")]
pub mod lmi;
pub mod lmi_job;
pub mod lqg;
pub mod spec;
pub mod tf_text;
pub mod weights;

pub use analysis::{
    DeltaMCheck, DeltaMCover, LoopResponse, MODE_WINDOW_FRACTION, close_loop, delta_m_cover,
    gain_reduction, log_frequencies_hz, loop_response, small_gain_margin, static_gain,
};
pub use design::{
    Design, LoopCheck, check_loop, check_loop_full_order, design_controller, generalized_for,
    riccati_form, velocity_feedback,
};
pub use genplant::{
    GeneralizedPlant, GeneralizedPlantJson, achieved_h2_norm, build_generalized, weight_ss,
};
pub use lqg::{DEFAULT_LQG, SwitchingLqg};
pub use spec::{
    ControllerSpec, CustomSystem, DesignMethod, LqgSpec, TransferFunctionJson, WeightFilter,
    WeightSpec,
};
pub use weights::{
    WeightFrequencies, WeightSet, default_weights, low_pass_weight, modal_weight, resolved_weights,
    weight_frequencies, weights_state_space, with_cover,
};

use thiserror::Error;

use crate::lti::ControlError;

/// Everything that can go wrong in a synthesis. No synthesis returns an unstable controller as
/// a success.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum SynthesisError {
    /// The problem is ill-posed (rank conditions, dimensions, impossible weights).
    #[error("ill-posed synthesis problem: {0}")]
    IllPosed(String),
    /// No controller meets the constraints.
    #[error("infeasible: {0}")]
    Infeasible(String),
    /// The conic solver failed.
    #[error("SDP solver: {0}")]
    Solver(String),
    /// A numerical step failed (Riccati, reconstruction, ...).
    #[error("numerical failure: {0}")]
    Numerical(String),
    /// A user's controller (method `custom`) that cannot run: the message names the field.
    #[error("{0}")]
    BadController(String),
    /// A controller or closed loop turned out unstable.
    #[error("unstable: {0}")]
    Unstable(String),
    /// The method is not available on this target.
    #[error("not available: {0}")]
    Unavailable(String),
    /// This build has no LMI solver: the request is to be solved elsewhere (the page's Web
    /// Worker) and its solution handed back with [`lmi_job::supply`].
    #[error("the LMI synthesis is solved outside this build (the page's design worker)")]
    SolveElsewhere(Box<lmi_job::LmiRequest>),
    /// Bad input value.
    #[error(transparent)]
    Range(#[from] crate::validate::RangeError),
    /// Error of the control toolkit.
    #[error(transparent)]
    Control(#[from] ControlError),
}
