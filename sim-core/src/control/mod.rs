//! Linear-systems toolkit in python-control vocabulary (`ss`, `c2d`, `bode`, `lqr`, `care`, ...)
//! and controller synthesis ([`synthesis`]).

mod controller;
mod discretize;
mod error;
#[cfg(test)]
mod fixture_tests;
mod freq;
mod interconnect;
mod linalg;
mod lqr;
mod lyapunov;
mod norms;
mod riccati;
mod statespace;
pub mod synthesis;

pub use controller::{Controller, LtiController};
pub use discretize::{Method, c2d};
pub use error::ControlError;
pub use freq::{Bode, FrequencyEvaluator, bode, frequency_response};
pub use lqr::{Kalman, dlqe, dlqr, lqe, lqr};
pub use lyapunov::{dlyap, lyap};
pub use norms::{h2_norm, hinf_norm, hinf_norm_tol};
pub use riccati::{RiccatiSolution, care, care_g, dare};
pub use statespace::{StateSpace, SysJson};
