//! # sim-core
//!
//! Physics, control and simulation core of **bladesim**, an interactive simulator of active
//! vibration control of a wind-turbine blade element with magnetorheological (MR) fluid
//! (F. C. Bolat, *Active vibration control of a blade containing magnetorheological fluid*,
//! PhD thesis, Gebze Technical University).
//!
//! One module per physical idea (see `../shared/STYLE.md`):
//! - [`control`]: linear-systems toolkit in python-control vocabulary, and controller synthesis.
//! - [`blade`]: structural models of the blade (thesis chapter 2).
//! - [`actuator`]: electromagnet on MR fluid, coil and driver, PZT patch, sensor (chapter 3, 5.3).
//! - [`aero`]: stalled air-jet load (section 5.1).
//! - [`power`]: actuator power (section 5.4).
//! - [`plant`]: assembly of blade + actuator + sensor + disturbance into a plant.
//! - [`sim`]: fixed-step simulation engine.
//! - [`scenario`]: serde scenarios and the presets shipped in `assets/`.
//!
//! This crate knows nothing of any UI and builds for `wasm32-unknown-unknown`.
//! All quantities are SI; names carry units (`gap_m`, `coil_current_a`).
#![warn(missing_docs)]

pub mod actuator;
pub mod aero;
pub mod blade;
pub mod control;
pub mod plant;
pub mod power;
pub mod scenario;
pub mod sim;
pub mod validate;
