//! The bridge between the app and the outside (the JavaScript API in `web_api.rs`, tests).
//!
//! [`Shared`] is a cheap clonable handle (`Arc<Mutex<..>>`). The app publishes a
//! [`StateSnapshot`] at the end of every frame and drains the queued settings changes at the
//! start of the next one. [`Shared::set_json`] validates synchronously and returns the error
//! string for bad input, so `window.bladesim.set(json)` can return it at once.
//! [`global`] is the handle of the running app (one app per page on the web).

use std::sync::{Arc, Mutex, OnceLock, RwLock};

use serde::{Deserialize, Serialize};

use crate::elide::elide_input;
use crate::settings::Settings;

/// What the app is doing now, as published after each frame.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct StateSnapshot {
    /// App version (`CARGO_PKG_VERSION`).
    pub version: String,
    /// Whether a simulation engine is running (false: `error` says why).
    pub engine_available: bool,
    /// Simulated time of the controlled run [s].
    pub sim_time_s: f64,
    /// Tip displacement of the controlled run [m].
    pub tip_displacement_m: f64,
    /// Whether the blade of the controlled run touches the magnet now (its last step); the
    /// contact fraction and the first contact of the run are in `metrics`.
    pub in_contact: bool,
    /// RMS about the mean of the tip displacement over the last simulated second [m]
    /// (sim-core's `Recorder::recent`).
    pub tip_rms_1s_m: f64,
    /// The same for the uncontrolled twin on the same disturbance [m].
    pub tip_rms_1s_uncontrolled_m: f64,
    /// The main run's metrics so far: sim-core's `Metrics`, the keys of `bladesim simulate
    /// --json` (`rms_controlled_m`, `reduction_db`, ... over the metrics window).
    pub metrics: sim_core::sim::Metrics,
    /// Last control input (A for the electromagnet, V for the PZT).
    pub control_input: f64,
    /// Blade configuration id (e.g. `mr-patch`).
    pub blade: String,
    /// Actuator (`electromagnet`, `PZT`, `none`).
    pub actuator: String,
    /// Controller method id (`off`, `mixed`, `hinf`, `lqg`, `velocity-feedback`, `custom`).
    pub controller: String,
    /// Weighting design 1-3 of `mixed` and `hinf`.
    pub design: u8,
    /// Where the main run's controller comes from: `none`, `velocity-feedback`, `custom`
    /// (your controller), `shipped`
    /// (assets/controllers), `live` (designed in this process), `pending` (designing on a
    /// worker thread), `failed` (then `error` says why and the run is without control).
    pub controller_source: String,
    /// Weights W1, W2, We and epsilon of the running mixed or Hinf design (the defaults
    /// included), in the form `set({"weights": ...})` takes; `null` for other controllers.
    pub design_weights: Option<sim_core::synthesis::WeightSpec>,
    /// Achieved closed-loop Hinf and H2 norms of the running mixed or Hinf design on its
    /// generalised plant (`null` when none).
    pub design_achieved_norms: Option<[f64; 2]>,
    /// Solver iterations so far of a mixed design running in the page's design worker.
    pub design_progress_iterations: Option<u32>,
    /// Reduction of the disturbance-to-displacement peak at each mode of the full-order plant
    /// with the running controller, dB: `bladesim design --json`'s `gain_reduction_db`.
    pub design_gain_reduction_db: Option<Vec<f64>>,
    /// The robustness map's progress while its panel is open: `[cells done, cells in all,
    /// compute time so far in ms]` (`null` before the panel first draws).
    pub robustness_map: Option<[f64; 3]>,
    /// Air speed [m/s].
    pub air_speed_m_s: f64,
    /// Sensor position along the blade [m].
    pub sensor_position_m: f64,
    /// Bias current of the electromagnet [A].
    pub bias_current_a: f64,
    /// Added mass [% of the blade's mass].
    pub added_mass_pct: f64,
    /// Sandbox: your controller runs even when the checks refuse it.
    pub sandbox: bool,
    /// The structural model the runs step: `beam` or `lumped-N` (N elements).
    pub blade_model: String,
    /// Disturbance seed (a new seed restarts the runs).
    pub seed: u64,
    /// Paused.
    pub paused: bool,
    /// Wall-clock time between the last two frames [ms].
    pub frame_time_ms: f64,
    /// CPU time of the last frame (eframe's estimate) [ms].
    pub frame_cpu_ms: f64,
    /// Simulation steps run in the last frame.
    pub steps_last_frame: u64,
    /// Simulated seconds per wall-clock second over the last frames (real-time factor of the
    /// requested speed, not the maximum).
    pub realtime_factor: f64,
    /// The page's "behind real time" notice, when the steps do not fit in the CPU budget.
    pub behind_real_time: Option<String>,
    /// The app's clock at this frame (egui's input time) [s]: with `sim_time_s`, simulated
    /// over wall time between two frames without the error of reading at arbitrary moments.
    pub wall_time_s: f64,
    /// Presentation mode (large fonts and numbers, for a projector).
    pub presentation: bool,
    /// The numbers presentation mode shows large (`tip_rms_mm`, `tip_rms_uncontrolled_mm`,
    /// `reduction_db`, `mean_power_w`).
    pub key_numbers: Option<crate::model::KeyNumbers>,
    /// The guided lessons (`id`, `title`, `steps`).
    pub lessons: Vec<crate::lessons::LessonInfo>,
    /// The Control ON/OFF toggle (`set({"control_on": false})`, key C).
    pub control_on: bool,
    /// The lesson being followed (empty: none).
    pub lesson: String,
    /// Its step (1 to its number of steps; 0 without a lesson).
    pub lesson_step: usize,
    /// The step's text, look-at, question and answer as shown, the model's numbers filled in.
    pub lesson_texts: Option<[String; 4]>,
    /// The check of the student's answer (`set({"lesson_answer": x})`): `{expected, given,
    /// correct}`, the expected value the model's for the running settings.
    pub lesson_check: Option<crate::lessons::CheckResult>,
    /// The step's action (what the student is asked to change): `{done, outcomes: [{value,
    /// before, after, holds}], error}`; `null` when the step has none.
    pub lesson_action: Option<crate::lessons::ActionState>,
    /// The design challenge being worked on (`set({"challenge": ID})`): `{id, passed,
    /// criteria: [{metric, value, limit, passed}], done, t_s, duration_s}`, the result of
    /// `bladesim check --json` once `done`; `null` without a challenge (or while its design is
    /// being solved).
    pub challenge: Option<crate::challenges::ChallengeState>,
    /// Every plot drawn in the last frame: `{id, x_range, y_range, data_x_range,
    /// data_y_range}` (ranges `[min, max]` in the plot's units; data ranges where known).
    pub plots: Vec<crate::panels::report::PlotReport>,
    /// Every panel of the page in the last frame: `{id, open, rect, on_screen, errors}`.
    pub panels: Vec<crate::panels::report::PanelReport>,
    /// Frames drawn so far.
    pub frames: u64,
    /// Last error (bad input, engine failure), if any.
    pub error: Option<String>,
    /// Allowed controller method ids.
    pub controllers: Vec<String>,
    /// Allowed blade ids.
    pub blades: Vec<String>,
    /// Allowed preset ids.
    pub presets: Vec<String>,
    /// Renderer backend (`webgpu`, `webgl2`, `vulkan`, `gl`, ... or `none` in tests).
    pub renderer: String,
    /// egui's painter: `wgpu`, or `glow` on a software rasteriser (or `?renderer=glow`).
    pub painter: String,
    /// Current settings as a URL fragment body (see [`Settings::to_fragment`]).
    pub fragment: String,
}

/// A request queued for the app.
#[derive(Clone, Debug, PartialEq)]
pub enum Command {
    /// Replace the settings (already validated).
    SetSettings(Box<Settings>),
    /// Reset the simulation.
    Reset,
    /// Advance one simulation step (when paused).
    Step,
}

#[derive(Debug, Default)]
struct Inner {
    snapshot: StateSnapshot,
    settings: Settings,
    commands: Vec<Command>,
    /// The main run's recorder (for [`Shared::csv`]).
    recorder: Option<Arc<RwLock<sim_core::sim::Recorder>>>,
    /// The app's context, woken when a command is queued: a paused page draws no frames, so
    /// a queued `set()` would otherwise wait for the next mouse move.
    repaint: Option<egui::Context>,
}

/// Checks the arguments of `bladesim.benchmark(preset, sim_seconds)` as JavaScript gave them
/// (`None`: not a string, not a number): the preset name and the simulated seconds.
pub fn benchmark_args(
    preset: Option<String>,
    sim_seconds: Option<f64>,
) -> Result<(String, f64), String> {
    let preset = preset.ok_or_else(|| {
        "benchmark(preset, sim_seconds): preset must be a string such as \"reference\"".to_owned()
    })?;
    let sim_seconds = sim_seconds.ok_or_else(|| {
        "benchmark(preset, sim_seconds): sim_seconds must be a number of seconds, 0.01 to 600"
            .to_owned()
    })?;
    let sim_seconds = sim_core::validate::check_range("sim_seconds", sim_seconds, 0.01, 600.0, "s")
        .map_err(|e| format!("benchmark: {e}"))?;
    if sim_core::scenario::Scenario::preset(&preset).is_err() {
        return Err(elide_input(&format!(
            "benchmark: unknown preset `{preset}`; presets: {}",
            sim_core::scenario::Scenario::preset_names().join(", ")
        )));
    }
    Ok((preset, sim_seconds))
}

/// Clonable handle to the app's published state and command queue.
#[derive(Clone, Debug, Default)]
pub struct Shared {
    inner: Arc<Mutex<Inner>>,
}

impl Shared {
    fn lock(&self) -> std::sync::MutexGuard<'_, Inner> {
        // A panic while holding the lock leaves data that is still consistent for us.
        self.inner
            .lock()
            .unwrap_or_else(std::sync::PoisonError::into_inner)
    }

    /// The last published snapshot.
    pub fn snapshot(&self) -> StateSnapshot {
        self.lock().snapshot.clone()
    }

    /// The last published snapshot as JSON (`window.bladesim.state()`).
    pub fn state_json(&self) -> String {
        serde_json::to_string(&self.snapshot()).unwrap_or_default()
    }

    /// The settings as last published by the app, or as queued by [`Self::set_json`].
    pub fn settings(&self) -> Settings {
        self.lock().settings.clone()
    }

    /// Applies a partial settings JSON object, e.g. `{"air_speed_m_s": 15, "controller":
    /// "mixed", "design": 2, "paused": false}` or `{"preset": "mr-patch-h2hinf"}`. Returns the error text for bad
    /// input (unknown field, bad enum name, out-of-range value); nothing changes then.
    /// The change applies at the app's next frame, which is asked for at once (also when
    /// paused). An error quotes at most [`MAX_QUOTE_CHARS`] characters of the input.
    pub fn set_json(&self, json: &str) -> Result<(), String> {
        let mut inner = self.lock();
        let next = inner
            .settings
            .patched(json)
            .and_then(|s| crate::engine::admit_change(&inner.settings, &s).map(|()| s))
            .map_err(|e| elide_input(&e))?;
        inner.settings = next.clone();
        inner.commands.push(Command::SetSettings(Box::new(next)));
        let repaint = inner.repaint.clone();
        drop(inner);
        if let Some(ctx) = repaint {
            ctx.request_repaint();
        }
        Ok(())
    }

    /// Queues a command (and asks the app for a frame to apply it).
    pub fn push(&self, command: Command) {
        let mut inner = self.lock();
        inner.commands.push(command);
        let repaint = inner.repaint.clone();
        drop(inner);
        if let Some(ctx) = repaint {
            ctx.request_repaint();
        }
    }

    /// App side: the context to wake when a command is queued.
    pub fn set_repaint_context(&self, ctx: &egui::Context) {
        self.lock().repaint = Some(ctx.clone());
    }

    /// App side: takes the queued commands.
    pub fn take_commands(&self) -> Vec<Command> {
        std::mem::take(&mut self.lock().commands)
    }

    /// App side: publishes the state after a frame, with the main run's recorder.
    pub fn publish(
        &self,
        snapshot: StateSnapshot,
        settings: &Settings,
        recorder: Option<Arc<RwLock<sim_core::sim::Recorder>>>,
    ) {
        let mut inner = self.lock();
        inner.snapshot = snapshot;
        inner.recorder = recorder;
        if inner.commands.is_empty() {
            inner.settings = settings.clone();
        }
    }

    /// The main run's recorded samples as CSV (`window.bladesim.csv()`): sim-core's
    /// `Recorder::to_csv`, the columns and sample times of `bladesim simulate --csv`. Empty
    /// before the first frame.
    pub fn csv(&self) -> String {
        let recorder = self.lock().recorder.clone();
        recorder.map_or_else(String::new, |r| {
            r.read()
                .unwrap_or_else(std::sync::PoisonError::into_inner)
                .to_csv()
        })
    }
}

static GLOBAL: OnceLock<Shared> = OnceLock::new();

/// The handle of the app running in this process/page (created on first use; the app
/// created with [`crate::BladeApp::new`] publishes to it).
pub fn global() -> &'static Shared {
    GLOBAL.get_or_init(Shared::default)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn set_json_validates_and_queues() {
        let s = Shared::default();
        assert!(s.set_json(r#"{"air_speed_m_s": -1}"#).is_err());
        assert!(s.take_commands().is_empty());
        s.set_json(r#"{"air_speed_m_s": 15}"#).unwrap();
        assert_eq!(s.settings().air_speed_m_s, 15.0);
        let cmds = s.take_commands();
        assert_eq!(cmds.len(), 1);
        assert!(matches!(&cmds[0], Command::SetSettings(x) if x.air_speed_m_s == 15.0));
    }

    #[test]
    fn set_json_asks_the_paused_app_for_a_frame() {
        // issue 17: after set({"paused": true}) a set() waited for the next mouse move
        let s = Shared::default();
        let ctx = egui::Context::default();
        let asked = Arc::new(std::sync::atomic::AtomicUsize::new(0));
        let counter = asked.clone();
        ctx.set_request_repaint_callback(move |_| {
            counter.fetch_add(1, std::sync::atomic::Ordering::SeqCst);
        });
        s.set_repaint_context(&ctx);
        // each set() while paused asks for one frame; a frame in between (the app applying
        // the patch) consumes the request
        for patch in [r#"{"paused": true}"#, r#"{"air_speed_m_s": 12}"#] {
            // frames until egui itself asks for none (its first frames do)
            for _ in 0..10 {
                let mut out = ctx.run_ui(egui::RawInput::default(), |_| {});
                out.textures_delta.clear();
                if !ctx.has_requested_repaint() {
                    break;
                }
            }
            assert!(!ctx.has_requested_repaint());
            let before = asked.load(std::sync::atomic::Ordering::SeqCst);
            s.set_json(patch).unwrap();
            assert!(
                asked.load(std::sync::atomic::Ordering::SeqCst) > before,
                "{patch}"
            );
        }
        // a rejected patch queues nothing
        let n = asked.load(std::sync::atomic::Ordering::SeqCst);
        assert!(s.set_json("[]").is_err());
        assert_eq!(asked.load(std::sync::atomic::Ordering::SeqCst), n);
    }

    #[test]
    fn errors_quote_at_most_100_characters_of_the_input() {
        let s = Shared::default();
        let long = "x".repeat(1_000_000);
        for patch in [
            format!(r#"{{"preset": "{long}"}}"#),
            format!(r#"{{"{long}": 1}}"#),
            format!(r#"{{"blade": "{long}"}}"#),
            format!(r#"{{"air_speed_m_s": "{long}"}}"#),
        ] {
            let err = s.set_json(&patch).unwrap_err();
            assert!(
                err.len() <= crate::elide::MAX_ERROR_CHARS + 100,
                "{} chars",
                err.len()
            );
            assert!(
                !err.contains(&"x".repeat(crate::elide::MAX_QUOTE_CHARS + 1)),
                "{err}"
            );
        }
        // short messages are unchanged
        assert_eq!(
            elide_input("unknown setting 'speed'"),
            "unknown setting 'speed'"
        );
    }

    #[test]
    fn benchmark_arguments_are_checked() {
        // issue 17: benchmark({}, 1) trapped the wasm module
        assert!(
            benchmark_args(None, Some(1.0))
                .unwrap_err()
                .contains("preset must be a string")
        );
        assert!(
            benchmark_args(Some("reference".into()), None)
                .unwrap_err()
                .contains("number")
        );
        assert!(benchmark_args(Some("reference".into()), Some(f64::NAN)).is_err());
        assert!(benchmark_args(Some("reference".into()), Some(1e9)).is_err());
        let err = benchmark_args(Some("y".repeat(5000)), Some(1.0)).unwrap_err();
        assert!(err.contains("unknown preset") && err.len() < 1000, "{err}");
        assert_eq!(
            benchmark_args(Some("reference".into()), Some(2.0)),
            Ok(("reference".to_owned(), 2.0))
        );
    }
}
