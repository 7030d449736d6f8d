//! The simulation side of the app: runs, their histories, fixed-step stepping.
//!
//! The simulation advances at the engine's fixed plant step, decoupled from the frame rate
//! ("Fix Your Timestep"): each frame adds `sim_speed * frame_dt` to an accumulator and runs
//! whole steps; the number of steps per frame is capped by a wall-clock budget so a frame
//! never exceeds it (then the simulation runs slower than requested, and the real-time
//! factor in the debug overlay shows it).

use std::collections::VecDeque;

use web_time::Instant;

use std::sync::Arc;

use crate::control::{Job, Made, Request};
use crate::engine::{EngineRun, Sample, base_preset, build_run};
use crate::settings::{BladeConfig, ControllerChoice, Settings};

/// History window kept for the plots [s].
pub const HISTORY_S: f64 = 10.0;
/// Rate at which samples are recorded for plots and RMS [Hz] (well above the 5th mode's
/// 531 Hz is not needed for display; 2 kHz keeps modes 1-3 exact enough for the RMS).
pub const RECORD_RATE_HZ: f64 = 2000.0;
/// Largest frame interval fed to the accumulator [s] (after a stall, do not catch up).
pub const MAX_FRAME_DT_S: f64 = 0.1;

/// Recorded samples of one run (decimated to [`RECORD_RATE_HZ`]).
#[derive(Clone, Debug, Default)]
pub struct History {
    /// Samples, oldest first, covering at most [`HISTORY_S`].
    pub samples: VecDeque<Sample>,
    /// Energy used by the actuator since the start [J].
    pub energy_j: f64,
}

impl History {
    fn push(&mut self, s: Sample) {
        self.samples.push_back(s);
        while let Some(first) = self.samples.front() {
            if s.t_s - first.t_s > HISTORY_S {
                self.samples.pop_front();
            } else {
                break;
            }
        }
    }

    /// RMS of the tip displacement over the last `window_s` seconds [m] (0 if empty).
    pub fn tip_rms_m(&self, window_s: f64) -> f64 {
        let Some(last) = self.samples.back() else {
            return 0.0;
        };
        let (mut sum, mut n) = (0.0, 0usize);
        for s in self.samples.iter().rev() {
            if last.t_s - s.t_s > window_s {
                break;
            }
            sum += s.tip_m * s.tip_m;
            n += 1;
        }
        if n == 0 { 0.0 } else { (sum / n as f64).sqrt() }
    }

    /// Mean actuator power over the last `window_s` seconds [W].
    pub fn mean_power_w(&self, window_s: f64) -> f64 {
        let Some(last) = self.samples.back() else {
            return 0.0;
        };
        let v: Vec<f64> = self
            .samples
            .iter()
            .rev()
            .take_while(|s| last.t_s - s.t_s <= window_s)
            .map(|s| s.power_w)
            .collect();
        if v.is_empty() {
            0.0
        } else {
            v.iter().sum::<f64>() / v.len() as f64
        }
    }

    /// Latest sample.
    pub fn last(&self) -> Sample {
        self.samples.back().copied().unwrap_or_default()
    }
}

/// The state of a run's controller.
#[derive(Clone, Debug, Default)]
pub enum ControllerState {
    /// No controller (off, or nothing to drive).
    #[default]
    None,
    /// sim-core's built-in velocity feedback.
    VelocityFeedback,
    /// A thesis design runs.
    Design(Arc<Made>),
    /// A design is running on a worker thread; the previous controller (if any) keeps
    /// running meanwhile.
    Pending {
        /// What is being designed.
        what: String,
        /// When it started (wall clock).
        since: Instant,
        /// The job.
        job: Job,
    },
    /// The design failed: the run is WITHOUT control.
    Failed(String),
}

/// One run with its label and history.
pub struct Run {
    /// Label in plots ("controlled", "uncontrolled", "PZT patch", ...).
    pub label: String,
    /// Blade configuration.
    pub blade: BladeConfig,
    /// The engine run.
    pub engine: Box<dyn EngineRun>,
    /// Recorded samples of the controlled run.
    pub history: History,
    /// Recorded samples of the uncontrolled twin (same disturbance, control off).
    pub twin: History,
    /// The run's controller.
    pub controller: ControllerState,
    record_every: u64,
    steps: u64,
    last: [Sample; 2],
}

impl std::fmt::Debug for Run {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Run")
            .field("label", &self.label)
            .field("blade", &self.blade)
            .field("steps", &self.steps)
            .finish_non_exhaustive()
    }
}

impl Run {
    fn new(label: String, blade: BladeConfig, engine: Box<dyn EngineRun>) -> Self {
        let dt = engine.dt_s();
        let record_every = ((1.0 / RECORD_RATE_HZ) / dt).round().max(1.0) as u64;
        Self {
            label,
            blade,
            engine,
            history: History::default(),
            twin: History::default(),
            controller: ControllerState::None,
            record_every,
            steps: 0,
            last: [Sample::default(); 2],
        }
    }

    fn step(&mut self) -> Result<(), String> {
        let [s, twin] = self.engine.step()?;
        self.history.energy_j += s.power_w * self.engine.dt_s();
        self.steps += 1;
        self.last = [s, twin];
        if self.steps.is_multiple_of(self.record_every) {
            self.history.push(s);
            self.twin.push(twin);
        }
        Ok(())
    }

    /// Latest sample of the controlled run (at full rate, not decimated).
    pub fn last(&self) -> Sample {
        self.last[0]
    }

    /// Latest sample of the uncontrolled twin.
    pub fn last_twin(&self) -> Sample {
        self.last[1]
    }
}

/// All runs of the current settings and the stepping state.
#[derive(Debug, Default)]
pub struct Model {
    /// Runs: `[0]` the main run (with its uncontrolled twin), then compare runs.
    pub runs: Vec<Run>,
    /// Why there are no runs, or the last engine error.
    pub error: Option<String>,
    /// A warning about the runs (e.g. the hollow blade has no actuator).
    pub warning: Option<String>,
    /// Counts controller changes (the Bode panel recomputes when it changes).
    pub controller_generation: u64,
    accumulator_s: f64,
    /// Steps run in the last frame.
    pub steps_last_frame: u64,
    /// Simulated time advanced in the last frame [s].
    pub sim_advance_last_frame_s: f64,
    /// Whether the last frame hit the wall-clock budget.
    pub budget_hit: bool,
}

impl Model {
    /// Builds the runs for `settings`.
    pub fn new(settings: &Settings) -> Self {
        let mut model = Self::default();
        model.rebuild(settings);
        model
    }

    /// Rebuilds every run (after a settings change or a reset); histories restart. The
    /// controllers are installed as [`Self::set_controller`] does.
    pub fn rebuild(&mut self, settings: &Settings) {
        self.runs.clear();
        self.error = None;
        self.warning = None;
        self.accumulator_s = 0.0;
        let mut wanted = vec![settings.blade];
        for blade in &settings.compare {
            if !wanted.contains(blade) {
                wanted.push(*blade);
            }
        }
        for blade in wanted {
            match build_run(settings, blade) {
                Ok(engine) => self
                    .runs
                    .push(Run::new(blade.label().to_owned(), blade, engine)),
                Err(e) => {
                    self.error = Some(e);
                    self.runs.clear();
                    return;
                }
            }
        }
        self.set_controller(settings);
    }

    /// Switches every run's controller to the one of `settings` (with its edited weights)
    /// without restarting: designs that are cached or fast are installed
    /// now; natively a mixed LMI design runs on a worker thread and is installed by
    /// [`Self::poll_designs`] when done (the previous controller runs meanwhile).
    pub fn set_controller(&mut self, settings: &Settings) {
        self.warning = None;
        self.controller_generation += 1;
        let label = if settings.controller == ControllerChoice::Off {
            "no control".to_owned()
        } else {
            settings.controller.label_with_design(settings.design)
        };
        for run in &mut self.runs {
            run.label = format!("{}, {label}", run.blade.label());
            match crate::control::request(settings, run.blade, base_preset(run.blade)) {
                Request::None(w) => {
                    run.engine.install(None);
                    run.controller = ControllerState::None;
                    self.warning = self.warning.take().or(w);
                }
                Request::VelocityFeedback => match run.engine.velocity_feedback() {
                    Ok(c) => {
                        run.engine.install(Some(c));
                        run.controller = ControllerState::VelocityFeedback;
                    }
                    Err(e) => {
                        run.engine.install(None);
                        run.controller = ControllerState::Failed(e);
                    }
                },
                Request::Synthesis(spec) => {
                    let job = crate::control::start(
                        run.engine.scenario(),
                        &spec,
                        run.engine.control_dt_s(),
                    );
                    run.controller = ControllerState::Pending {
                        what: format!("{label} for the {}", run.blade.label()),
                        since: Instant::now(),
                        job,
                    };
                    Self::finish_design(run);
                }
            }
        }
    }

    /// Installs the controller of a finished design job of `run`; returns whether it did.
    fn finish_design(run: &mut Run) -> bool {
        let ControllerState::Pending { job, .. } = &run.controller else {
            return false;
        };
        let Some(result) = job.poll() else {
            return false;
        };
        match result.and_then(|m| m.controller().map(|c| (m, c))) {
            Ok((made, c)) => {
                run.engine.install(Some(c));
                run.controller = ControllerState::Design(made);
            }
            Err(e) => {
                run.engine.install(None);
                run.controller = ControllerState::Failed(e);
            }
        }
        true
    }

    /// Installs the controllers of designs finished on worker threads (call every frame).
    pub fn poll_designs(&mut self) {
        let mut changed = false;
        for run in &mut self.runs {
            changed |= Self::finish_design(run);
        }
        if changed {
            self.controller_generation += 1;
        }
    }

    /// Whether a design is still running.
    pub fn design_pending(&self) -> bool {
        self.runs
            .iter()
            .any(|r| matches!(r.controller, ControllerState::Pending { .. }))
    }

    /// The first design error of the runs (a run whose controller failed runs WITHOUT
    /// control).
    pub fn design_error(&self) -> Option<String> {
        self.runs.iter().find_map(|r| match &r.controller {
            ControllerState::Failed(e) => Some(format!(
                "{}: {e}; this run is WITHOUT control",
                r.blade.label()
            )),
            _ => None,
        })
    }

    /// The main run's design, if a thesis design runs.
    pub fn main_design(&self) -> Option<&Arc<Made>> {
        match &self.runs.first()?.controller {
            ControllerState::Design(m) => Some(m),
            _ => None,
        }
    }

    /// Whether runs exist.
    pub fn available(&self) -> bool {
        !self.runs.is_empty()
    }

    /// Plant step of the main run [s].
    pub fn dt_s(&self) -> Option<f64> {
        self.runs.first().map(|r| r.engine.dt_s())
    }

    /// Simulated time of the main run [s].
    pub fn time_s(&self) -> f64 {
        self.runs.first().map_or(0.0, |r| r.last().t_s)
    }

    /// Advances every run by one fixed step.
    pub fn single_step(&mut self) {
        for run in &mut self.runs {
            if let Err(e) = run.step() {
                self.error = Some(e);
            }
        }
    }

    /// Advances the simulation for a frame of `frame_dt_s` wall-clock seconds at `speed`
    /// simulated seconds per second, spending at most `budget_s` wall-clock seconds.
    pub fn advance(&mut self, frame_dt_s: f64, speed: f64, budget_s: f64) {
        self.poll_designs();
        self.steps_last_frame = 0;
        self.sim_advance_last_frame_s = 0.0;
        self.budget_hit = false;
        let Some(dt) = self.dt_s() else {
            return;
        };
        if self.error.is_some() {
            return;
        }
        self.accumulator_s += frame_dt_s.clamp(0.0, MAX_FRAME_DT_S) * speed;
        let start = Instant::now();
        let mut steps = 0u64;
        while self.accumulator_s >= dt {
            self.single_step();
            if self.error.is_some() {
                break;
            }
            self.accumulator_s -= dt;
            steps += 1;
            if steps.is_multiple_of(32) && start.elapsed().as_secs_f64() > budget_s {
                self.budget_hit = true;
                self.accumulator_s = 0.0;
                break;
            }
        }
        self.steps_last_frame = steps;
        self.sim_advance_last_frame_s = steps as f64 * dt;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn history_rms_of_a_sine() {
        let mut h = History::default();
        for i in 0..4000 {
            let t = i as f64 / 2000.0;
            h.push(Sample {
                t_s: t,
                tip_m: 2.0 * (2.0 * std::f64::consts::PI * 10.0 * t).sin(),
                ..Sample::default()
            });
        }
        // RMS of A sin = A / sqrt(2) over whole periods.
        assert!(
            (h.tip_rms_m(1.0) - 2.0 / 2f64.sqrt()).abs() < 0.01,
            "{}",
            h.tip_rms_m(1.0)
        );
    }

    #[test]
    fn history_window_is_bounded() {
        let mut h = History::default();
        for i in 0..30_000 {
            h.push(Sample {
                t_s: i as f64 / 1000.0,
                ..Sample::default()
            });
        }
        let span = h.last().t_s - h.samples.front().map_or(0.0, |s| s.t_s);
        assert!(
            span <= HISTORY_S + 1e-9 && span > HISTORY_S - 0.01,
            "{span}"
        );
    }
}
