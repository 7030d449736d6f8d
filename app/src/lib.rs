//! # bladesim app
//!
//! The interactive simulator (egui/eframe with the wgpu renderer), native and in the browser,
//! over `sim-core`. The modules, bottom to top; each imports only modules above it in this
//! list (`tests/layers.rs` keeps it so):
//!
//! - [`elide`]: error messages that never echo a huge input back.
//! - [`lessons`]: the lesson files as data (steps, patches, actions, checks).
//! - [`settings`]: what the user chose, as data plus its codecs (storage, share link); its
//!   check builds no plant.
//! - [`engine`]: settings to scenario (one rule, through sim-core's `with_choices`), whether
//!   they can run ([`engine::admit`]), and the engine runs.
//! - `design_worker` (web only): the page's design worker for LMIs.
//! - [`control`]: design jobs (at once, on a thread, or in the design worker), cancelled when
//!   stale.
//! - [`robustness`]: the robustness map, computed a few cells per frame.
//! - [`lesson_numbers`]: the numbers a lesson quotes, its actions and answer checks, computed
//!   on the model.
//! - [`model`] (runs, histories, the fixed-step accumulator, the one place a settings change
//!   reaches the runs: [`model::Model::apply`]), [`challenges`], [`sound`].
//! - [`platform`], [`export`]: files, downloads and links, native or web.
//! - [`panels`]: one type per panel behind [`panels::Panel`].
//! - [`shared`]: the bridge used by the JavaScript API and tests; `web_api` (web only).
//! - the app frame [`BladeApp`]; `web` (web only): the page's entry point.

mod app;
pub mod challenges;
pub mod control;
pub mod elide;
pub mod engine;
pub mod export;
pub mod lesson_numbers;
pub mod lessons;
pub mod model;
pub mod panels;
pub mod platform;
pub mod robustness;
pub mod settings;
pub mod shared;
pub mod sound;

#[cfg(target_arch = "wasm32")]
mod design_worker;
#[cfg(target_arch = "wasm32")]
mod web;
// The JavaScript API `window.bladesim` (owned by the "web" engineer).
#[cfg(target_arch = "wasm32")]
mod web_api;

pub use app::{APP_KEY, BladeApp, FrameStats, SIM_BUDGET_S};

/// App version.
pub const VERSION: &str = env!("CARGO_PKG_VERSION");

/// Native window and renderer options (wgpu renderer).
#[cfg(not(target_arch = "wasm32"))]
pub fn native_options() -> eframe::NativeOptions {
    eframe::NativeOptions {
        renderer: eframe::Renderer::Wgpu,
        depth_buffer: panels::blade_gpu::DEPTH_BITS,
        viewport: egui::ViewportBuilder::default()
            .with_title("bladesim")
            .with_inner_size([1280.0, 720.0])
            .with_min_inner_size([320.0, 480.0]),
        ..Default::default()
    }
}
