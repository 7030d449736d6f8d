//! Linear-systems toolkit in python-control vocabulary (`ss`, `c2d`, `bode`, `lqr`, `care`, ...)
//! and controller synthesis ([`synthesis`]).

mod error;
mod statespace;
pub mod synthesis;

pub use error::ControlError;
pub use statespace::{StateSpace, SysJson};
