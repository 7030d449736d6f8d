//! The JavaScript API `window.bladesim` (owned by the "web" engineer; this placeholder only
//! keeps the wasm build compiling until their file lands; see /work/coord/API-app.md and
//! `crate::shared`).

/// wgpu backends for the web: WebGPU with the WebGL2 fallback.
pub fn wgpu_backends() -> eframe::egui_wgpu::wgpu::Backends {
    eframe::egui_wgpu::wgpu::Backends::BROWSER_WEBGPU | eframe::egui_wgpu::wgpu::Backends::GL
}
