//! Errors of the control toolkit.

use thiserror::Error;

/// Everything that can go wrong in the control toolkit. Messages name the problem.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum ControlError {
    /// Matrix dimensions that do not fit together.
    #[error("dimension mismatch: {0}")]
    Dimension(String),
    /// A matrix holds NaN or infinity.
    #[error("matrix {0} has a non-finite entry")]
    NonFinite(&'static str),
    /// Operation needs a continuous (or discrete) system and got the other kind.
    #[error("time domain mismatch: {0}")]
    Domain(String),
    /// An invalid argument (sample time, frequency, weight, ...).
    #[error("invalid argument: {0}")]
    Argument(String),
    /// The operation needs a stable system (e.g. H2 or Hinf norm) and got an unstable one.
    #[error("unstable system: {0}")]
    Unstable(String),
    /// A Riccati equation has no stabilising solution (Hamiltonian or symplectic eigenvalues
    /// on the stability boundary, not stabilisable/detectable, ...).
    #[error("no stabilising solution: {0}")]
    NoStabilizingSolution(String),
    /// A matrix that must be inverted is singular (or numerically so).
    #[error("singular matrix: {0}")]
    Singular(String),
    /// An iteration did not converge.
    #[error("no convergence: {0}")]
    NotConverged(String),
}
