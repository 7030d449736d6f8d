//! Web entry point (the eframe_template pattern).

use wasm_bindgen::prelude::*;

/// The page's fonts: egui's Ubuntu-Light for all text, with egui's icons. The page leaves out
/// egui's Hack monospace font (0.31 MB of wasm, against the bundle budget of docs/web.md); its
/// few monospace texts are set in Ubuntu-Light.
fn fonts() -> egui::FontDefinitions {
    use std::sync::Arc;

    use egui::{FontData, FontDefinitions, FontFamily, FontTweak};
    let mut f = FontDefinitions::empty();
    f.font_data.insert(
        "Ubuntu-Light".to_owned(),
        Arc::new(FontData::from_static(epaint_default_fonts::UBUNTU_LIGHT)),
    );
    // egui's own tweak of its icon font.
    f.font_data.insert(
        "egui-icons".to_owned(),
        Arc::new(
            FontData::from_static(epaint_default_fonts::EGUI_ICONS).tweak(FontTweak {
                scale: 0.90,
                ..Default::default()
            }),
        ),
    );
    for family in [FontFamily::Proportional, FontFamily::Monospace] {
        f.families.insert(
            family,
            vec!["Ubuntu-Light".to_owned(), "egui-icons".to_owned()],
        );
    }
    f
}

/// Handle to the app running in a canvas, for JavaScript.
#[wasm_bindgen]
pub struct WebHandle {
    runner: eframe::WebRunner,
}

// eframe::WebRunner has no Debug (the derive did not compile for wasm32; fix by "web").
impl std::fmt::Debug for WebHandle {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("WebHandle").finish_non_exhaustive()
    }
}

#[wasm_bindgen]
impl WebHandle {
    /// Installs a panic hook that logs to the console; call `start` next.
    #[wasm_bindgen(constructor)]
    pub fn new() -> Self {
        eframe::WebLogger::init(log::LevelFilter::Info).ok();
        Self {
            runner: eframe::WebRunner::new(),
        }
    }

    /// Starts the app in `canvas`.
    #[wasm_bindgen]
    pub async fn start(&self, canvas: web_sys::HtmlCanvasElement) -> Result<(), JsValue> {
        let mut options = eframe::WebOptions {
            depth_buffer: crate::panels::blade_gpu::DEPTH_BITS,
            ..Default::default()
        };
        if crate::web_api::use_glow_painter() {
            options.renderer = eframe::Renderer::Glow;
        }
        // Backends chosen by the web glue (`?renderer=webgl2|webgpu`; default WebGPU with the
        // WebGL2 fallback).
        if let eframe::egui_wgpu::WgpuSetup::CreateNew(setup) = &mut options.wgpu_options.wgpu_setup
        {
            setup.instance_descriptor.backends = crate::web_api::wgpu_backends();
        }
        self.runner
            .start(
                canvas,
                options,
                Box::new(|cc| {
                    cc.egui_ctx.set_fonts(fonts());
                    Ok(Box::new(crate::BladeApp::new(cc)))
                }),
            )
            .await
    }

    /// Stops the app.
    #[wasm_bindgen]
    pub fn destroy(&self) {
        self.runner.destroy();
    }

    /// Whether the app panicked.
    #[wasm_bindgen]
    pub fn has_panicked(&self) -> bool {
        self.runner.has_panicked()
    }

    /// The panic message, if the app panicked.
    #[wasm_bindgen]
    pub fn panic_message(&self) -> Option<String> {
        self.runner.panic_summary().map(|s| s.message())
    }

    /// The panic call stack, if the app panicked.
    #[wasm_bindgen]
    pub fn panic_callstack(&self) -> Option<String> {
        self.runner.panic_summary().map(|s| s.callstack())
    }
}
