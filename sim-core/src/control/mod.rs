//! Linear-systems toolkit in python-control vocabulary (`ss`, `c2d`, `bode`, `lqr`, `care`, ...)
//! and controller synthesis ([`synthesis`]).

mod controller;
mod error;
mod statespace;
pub mod synthesis;

pub use controller::{Controller, LtiController};
pub use error::ControlError;
pub use statespace::{StateSpace, SysJson};
