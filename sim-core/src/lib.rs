//! # sim-core
//!
//! Physics, control and simulation core of **bladesim**, an interactive simulator of active
//! vibration control of a wind-turbine blade element with magnetorheological (MR) fluid
//! (F. C. Bolat, *Active vibration control of a blade containing magnetorheological fluid*,
//! PhD thesis, Gebze Technical University).
//!
//! One module per physical idea, in layers that point one way (each imports only those above
//! it in this list); every equation and assumed number is in `docs/model.md`:
//! - [`validate`]: range errors that name the field (used by every layer).
//! - [`lti`]: linear-systems toolkit in python-control vocabulary (the ground floor).
//! - [`blade`]: structural models of the blade (thesis chapter 2).
//! - [`actuator`]: electromagnet on MR fluid, coil and driver, PZT patch, sensor (chapter 3, 5.3).
//! - [`aero`]: stalled air-jet load (section 5.1).
//! - [`power`]: actuator power (section 5.4).
//! - [`plant`]: the one physical model of blade + actuator + sensor + load, and its
//!   linearisation (the design plant).
//! - [`synthesis`]: controller synthesis and closed-loop analysis on the design plant
//!   (chapter 4, section 5.6).
//! - [`sim`]: fixed-step simulation engine stepping the plant model.
//! - [`scenario`]: serde scenarios, the presets shipped in `assets/`, and the design service
//!   that turns a scenario into its checked controller.
//! - [`figures`]: the thesis's figures that the model can produce, as data (the CLI draws
//!   them, the app plots them).
//!
//! This crate knows nothing of any UI and builds for `wasm32-unknown-unknown`.
//! All quantities are SI; names carry units (`gap_m`, `coil_current_a`).
#![warn(missing_docs)]

pub mod actuator;
pub mod aero;
pub mod blade;
#[cfg(all(target_os = "wasi", feature = "worker"))]
pub mod design_worker;
pub mod envelope;
pub mod figures;
pub mod lti;
pub mod plant;
pub mod power;
pub mod scenario;
pub mod sim;
pub mod synthesis;
pub mod validate;
