//! Linear-systems toolkit in python-control vocabulary (`ss`, `c2d`, `bode`, `lqr`, `care`, ...):
//! the ground floor of the crate, which imports nothing else of it.
//!
//! - [`StateSpace`]: `poles`, `is_stable`, `dcgain`, `series`, `parallel`, `feedback`, `lft`
//!   (lower LFT), `subsystem`; state ordering as python-control.
//! - [`c2d`] (ZOH by the matrix exponential of the augmented matrix, Tustin).
//! - [`FrequencyEvaluator`], [`frequency_response`], [`bode`]: modal form (O(n) per frequency)
//!   or Hessenberg form (O(n^2)), prepared once.
//! - [`care`], [`care_g`], [`dare`]: stabilising solutions (also for an indefinite `R`) by the
//!   matrix sign function / doubling algorithm with Newton polishing, with a relative residual.
//! - [`lyap`], [`dlyap`] (Bartels-Stewart), [`lqr`], [`dlqr`], [`lqe`], [`dlqe`].
//! - [`h2_norm`] (Gramian), [`hinf_norm`] (Bruinsma-Steinbuch, with the peak frequency).
//!
//! Checked against python-control 0.10.2 / slycot 0.7.1 / scipy fixtures
//! (`sim-core/tests/fixtures/control/`), including a lightly damped modal plant (7 Hz to 1 kHz,
//! zeta = 0.005) in physical units and in scaled `(omega q, q_dot)` states.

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
mod realization;
mod riccati;
mod stability;
mod statespace;

pub use controller::{Controller, LimitedController, LtiController};
pub use discretize::{Discretization, c2d, d2c_tustin};
pub use error::ControlError;
pub use freq::{Bode, FrequencyEvaluator, bode, frequency_response, unwrap_deg};
pub use lqr::{Kalman, dlqe, dlqr, lqe, lqr};
pub use lyapunov::{dlyap, lyap};
pub use norms::{h2_norm, hinf_norm, hinf_norm_tol};
pub use realization::{balanced_realization, block, tf2ss};
pub use riccati::{RiccatiSolution, care, care_g, dare};
pub use stability::{eigenvalues, natural_frequencies_rad_s, spectral_abscissa, spectral_radius};
pub use statespace::{StateSpace, SysJson};
