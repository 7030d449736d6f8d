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
}
