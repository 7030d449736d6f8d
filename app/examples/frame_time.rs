//! Measures the CPU time of one app frame (UI layout + tessellation-free egui pass + the
//! simulation steps of a 60 fps frame) headless with egui_kittest, all panels open, at
//! 1280x720. No GPU rendering is included. Run: `cargo run -p app --example frame_time`.

use app::BladeApp;
use app::settings::{DesignMethod, Settings};
use app::shared::Shared;
use egui_kittest::Harness;

fn main() {
    let settings = Settings {
        controller: DesignMethod::VelocityFeedback,
        all_panels: true,
        ..Settings::default()
    };
    let app = BladeApp::with_settings(settings, Shared::default());
    let mut h = Harness::builder()
        .with_size(egui::Vec2::new(1280.0, 720.0))
        .with_step_dt(1.0 / 60.0)
        .build_ui_state(|ui, app: &mut BladeApp| app.show(ui, None), app);
    // Warm up: fill the plot histories (10 s window) at 10x speed.
    h.state_mut().settings.sim_speed = 10.0;
    h.state_mut().sim_budget_s = 1.0;
    while h.state().model.time_s() < 10.5 {
        h.step();
    }
    h.state_mut().settings.sim_speed = 1.0;
    h.state_mut().sim_budget_s = app::SIM_BUDGET_S;
    let n = 120;
    let mut times: Vec<f64> = (0..n)
        .map(|_| {
            let t = std::time::Instant::now();
            h.step();
            t.elapsed().as_secs_f64() * 1e3
        })
        .collect();
    times.sort_by(f64::total_cmp);
    println!(
        "frame CPU time over {n} frames (all panels, 1280x720, sim 1x): median {:.2} ms, p95 {:.2} ms, max {:.2} ms; steps/frame {}",
        times[n / 2],
        times[n * 95 / 100],
        times[n - 1],
        h.state().model.steps_last_frame
    );
}
