//! # bladesim app
//!
//! The interactive simulator (egui/eframe with the wgpu renderer), native and in the browser,
//! over `sim-core`. Layout: [`settings`] (what the user chose, serde, URL fragment),
//! [`model`] (runs, histories, fixed-step accumulator), [`engine`] (adapter to `sim_core::sim`),
//! [`panels`] (one type per panel behind [`panels::Panel`]), [`shared`] (the bridge used by the
//! JavaScript API and tests), and the app frame [`BladeApp`].

mod app;
pub mod challenges;
pub mod control;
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
