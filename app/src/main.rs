//! Native entry point: `cargo run --release -p app`.

#[cfg(not(target_arch = "wasm32"))]
fn main() -> eframe::Result<()> {
    eframe::run_native(
        "bladesim",
        app::native_options(),
        Box::new(|cc| Ok(Box::new(app::BladeApp::new(cc)))),
    )
}

// On wasm32 the library's `WebHandle` is the entry point; this binary is empty there.
#[cfg(target_arch = "wasm32")]
fn main() {}
