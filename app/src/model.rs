//! The simulation side of the app: runs, their histories, fixed-step stepping.
//!
//! The simulation advances at the engine's fixed plant step, decoupled from the frame rate
//! ("Fix Your Timestep"): each frame adds `sim_speed * frame_dt` to an accumulator and runs
//! whole steps; the number of steps per frame is capped by a wall-clock budget so a frame
//! never exceeds it (then the simulation runs slower than requested, and the real-time
//! factor in the debug overlay shows it).

use std::sync::{Arc, RwLock, RwLockReadGuard};

use sim_core::scenario::Scenario;
use sim_core::scenario::design::ControllerDesign;
use sim_core::sim::{Recorder, StepOutput};
use web_time::Instant;

use crate::control::Job;
use crate::engine::{EngineRun, build_run};
use crate::settings::{BladeConfig, BladeLabels, DesignMethod, MethodLabels, Settings};

/// History window kept for the plots [s].
pub const HISTORY_S: f64 = 10.0;
/// Largest frame interval fed to the accumulator [s]: a slow frame (software WebGL at a few
/// frames per second) is caught up in full, a stall or a hidden tab is not. What bounds the
/// steps of one frame is the CPU budget of [`Model::advance`], not this interval.
pub const MAX_FRAME_DT_S: f64 = 1.0;
/// Window of the "recent" statistics (RMS, mean power) the UI shows [s].
pub const RECENT_S: f64 = 1.0;

/// The state of a run's controller.
#[derive(Clone, Debug, Default)]
pub enum ControllerState {
    /// No controller (off, or nothing to drive).
    #[default]
    None,
    /// A checked design of sim-core's design service runs.
    Design(Arc<ControllerDesign>),
    /// Sandbox: your controller runs although the checks refuse it, for the reason given.
    Sandbox(String),
    /// A design is running on a worker thread; the previous controller (if any) keeps
    /// running meanwhile.
    Pending {
        /// What is being designed.
        what: String,
        /// When it started (wall clock).
        since: Instant,
        /// The job.
        job: Job,
        /// The design that runs meanwhile (and again if this one is cancelled).
        previous: Option<Arc<ControllerDesign>>,
    },
    /// The design failed: the run is WITHOUT control.
    Failed(String),
}

/// See [`Model::key_numbers`].
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct KeyNumbers {
    /// Tip RMS about the mean, controlled [mm].
    pub tip_rms_mm: f64,
    /// Tip RMS about the mean, uncontrolled twin [mm].
    pub tip_rms_uncontrolled_mm: f64,
    /// `20 log10(uncontrolled / controlled)` over the last [`RECENT_S`] [dB] (0 before there
    /// is motion).
    pub reduction_db: f64,
    /// The run's reduction over its metrics window (since control came on and settled), the
    /// `reduction_db` of `bladesim simulate --json` [dB]; `None` before the window begins.
    #[serde(default)]
    pub run_reduction_db: Option<f64>,
    /// Mean actuator power [W].
    pub mean_power_w: f64,
}

impl KeyNumbers {
    /// The key numbers of a recording: a window of it and the run's metrics.
    pub fn of(w: &sim_core::sim::WindowStats, run: &sim_core::sim::Metrics) -> Self {
        Self {
            tip_rms_mm: w.rms_controlled_m * 1e3,
            tip_rms_uncontrolled_mm: w.rms_uncontrolled_m * 1e3,
            reduction_db: w.reduction_db(),
            run_reduction_db: (run.window_steps > 0).then_some(run.reduction_db),
            mean_power_w: w.mean_power_w,
        }
    }
}

/// One run with its label and recording.
pub struct Run {
    /// Label in plots ("controlled", "uncontrolled", "PZT patch", ...).
    pub label: String,
    /// Blade configuration.
    pub blade: BladeConfig,
    /// The engine run.
    pub engine: Box<dyn EngineRun>,
    /// The run's scenario with the current controller section.
    pub scenario: Scenario,
    /// Recorded samples (sim-core's recorder at the scenario's record rate, the last
    /// [`HISTORY_S`]) and the run's metrics: the same as `bladesim simulate` records. Shared
    /// with the JS API's `csv()` ([`crate::shared::Shared::csv`]); a read-write lock, so any
    /// number of readers (the panels of one frame) can hold it at once.
    recorder: Arc<RwLock<Recorder>>,
    /// The run's controller.
    pub controller: ControllerState,
    last: StepOutput,
}

impl std::fmt::Debug for Run {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Run")
            .field("label", &self.label)
            .field("blade", &self.blade)
            .field("t_s", &self.last.t_s)
            .finish_non_exhaustive()
    }
}

impl Run {
    fn new(label: String, blade: BladeConfig, engine: Box<dyn EngineRun>) -> Self {
        let scenario = engine.scenario().clone();
        let record_hz = scenario.rates.record_hz;
        let capacity = (HISTORY_S * record_hz).ceil() as usize + 1;
        Self {
            label,
            blade,
            recorder: Arc::new(RwLock::new(Recorder::new(
                engine.dt_s(),
                record_hz,
                capacity,
            ))),
            scenario,
            engine,
            controller: ControllerState::None,
            last: StepOutput::default(),
        }
    }

    fn step(&mut self) -> Result<(), String> {
        let out = self.engine.step()?;
        self.recorder
            .write()
            .unwrap_or_else(std::sync::PoisonError::into_inner)
            .push(&out);
        self.last = out;
        Ok(())
    }

    /// The run's recorder (read access).
    pub fn recorder(&self) -> RwLockReadGuard<'_, Recorder> {
        // A panic while holding the lock leaves a recorder that is still consistent.
        self.recorder
            .read()
            .unwrap_or_else(std::sync::PoisonError::into_inner)
    }

    /// A handle on the run's recorder (for the JS API).
    pub fn recorder_handle(&self) -> Arc<RwLock<Recorder>> {
        self.recorder.clone()
    }

    /// Latest output (at full rate, not decimated).
    pub fn last(&self) -> StepOutput {
        self.last
    }

    /// The control input of an output: coil current (A) for the magnet, voltage (V) for the
    /// PZT.
    pub fn input(&self, o: &StepOutput) -> f64 {
        if self.blade == BladeConfig::PztPatch {
            o.voltage_v
        } else {
            o.coil_current_a
        }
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
    /// The robustness map of the running design (computed while its panel is open).
    pub robustness: crate::robustness::RobustnessMap,
    /// Simulated time at which the runs stop (a challenge's duration; `None`: they go on).
    pub stop_at_s: Option<f64>,
    /// The design jobs of these runs (running LMIs, cancelled when stale).
    jobs: crate::control::Jobs,
    /// The settings' sandbox: a refused custom controller runs anyway.
    sandbox: bool,
    /// The exaggeration the blade view drew last (the automatic one while "auto" is on), so
    /// the slider shows the factor the student sees.
    pub drawn_exaggeration: Option<f64>,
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
        for blade in crate::engine::blades(settings) {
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

    /// Takes the runs from settings `before` to `after`, the one place a settings change
    /// reaches them: new runs when the system changes, the running simulation moved onto the
    /// new plant when only the bias, added mass or sensor position moved, the new controller
    /// switched in. The air jet follows every frame ([`Self::set_load`]).
    pub fn apply(&mut self, before: &Settings, after: &Settings) {
        if before.needs_rebuild(after) {
            self.rebuild(after);
        } else if before.plant_changed(after) {
            self.retarget(after);
        } else if before.controller_changed(after) {
            self.set_controller(after);
        }
    }

    /// Moves every run onto the plant of `settings` without a restart (time, histories and
    /// the blade's motion go on; the running controller runs until the design for the new
    /// plant is installed); a run that cannot be moved restarts them all.
    pub fn retarget(&mut self, settings: &Settings) {
        for run in &mut self.runs {
            let moved =
                crate::engine::scenario(settings, run.blade).and_then(|sc| run.engine.retarget(sc));
            if moved.is_err() {
                self.rebuild(settings);
                return;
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
        self.sandbox = settings.sandbox;
        self.controller_generation += 1;
        // Designs of an earlier choice that still run are cancelled: only the latest runs.
        let wanted: Vec<_> = self
            .runs
            .iter()
            .filter_map(|r| crate::engine::scenario(settings, r.blade).ok())
            .collect();
        self.jobs.cancel_stale(&wanted);
        let label = if settings.controller == DesignMethod::Off {
            "no control".to_owned()
        } else {
            settings.controller.label_with_design(settings.design)
        };
        for run in &mut self.runs {
            run.label = format!("{}, {label}", run.blade.label());
            if run.blade == BladeConfig::Hollow && settings.controller != DesignMethod::Off {
                self.warning =
                    Some("the hollow blade has no actuator: running without control".to_owned());
            }
            match crate::engine::scenario(settings, run.blade) {
                Ok(sc) => {
                    let job = self.jobs.start(&sc);
                    run.scenario = sc;
                    let previous = match &run.controller {
                        ControllerState::Design(d) => Some(d.clone()),
                        ControllerState::Pending { previous, .. } => previous.clone(),
                        _ => None,
                    };
                    run.controller = ControllerState::Pending {
                        what: format!("{label} for the {}", run.blade.label()),
                        since: Instant::now(),
                        job,
                        previous,
                    };
                    Self::finish_design(run, self.sandbox);
                }
                Err(e) => {
                    run.engine.install(None);
                    run.controller = ControllerState::Failed(e);
                }
            }
        }
    }

    /// Installs the controller of a finished design job of `run`; returns whether it did.
    fn finish_design(run: &mut Run, sandbox: bool) -> bool {
        let ControllerState::Pending { job, previous, .. } = &run.controller else {
            return false;
        };
        let Some(result) = job.poll() else {
            return false;
        };
        if result
            .as_ref()
            .is_err_and(|e| e == crate::control::CANCELLED)
        {
            // Cancelled: the controller that ran meanwhile (still installed) stays.
            run.controller = match previous {
                Some(d) => ControllerState::Design(d.clone()),
                None => ControllerState::None,
            };
            return true;
        }
        let made = result.and_then(|d| match d {
            Some(d) => d
                .controller()
                .map(|c| Some((d, c)))
                .map_err(|e| e.to_string()),
            None => Ok(None),
        });
        match made {
            Ok(Some((d, c))) => {
                run.engine.install(Some(c));
                run.controller = ControllerState::Design(d);
            }
            Ok(None) => {
                run.engine.install(None);
                run.controller = ControllerState::None;
            }
            Err(e) if sandbox && run.scenario.controller.method == DesignMethod::Custom => {
                // The sandbox runs the refused controller, and says why it was refused.
                match sim_core::scenario::design::unchecked_custom(&run.scenario) {
                    Ok(c) => {
                        run.engine.install(Some(c));
                        run.controller = ControllerState::Sandbox(e);
                    }
                    Err(built) => {
                        run.engine.install(None);
                        run.controller = ControllerState::Failed(built.to_string());
                    }
                }
            }
            Err(e) => {
                run.engine.install(None);
                run.controller = ControllerState::Failed(e);
            }
        }
        true
    }

    /// The settings' air jet on every run whose load differs (call every frame: cheap): the
    /// runs go on, time included.
    pub fn set_load(&mut self, air_speed_m_s: f64, aoa_deg: f64) {
        for run in &mut self.runs {
            let l = &run.scenario.load;
            if (l.air_speed_m_s, l.aoa_deg) == (air_speed_m_s, aoa_deg) {
                continue;
            }
            match run.engine.set_load(air_speed_m_s, aoa_deg) {
                Ok(()) => {
                    run.scenario.load.air_speed_m_s = air_speed_m_s;
                    run.scenario.load.aoa_deg = aoa_deg;
                }
                Err(e) => self.warning = Some(e),
            }
        }
    }

    /// The Control ON/OFF toggle on every run (call every frame: cheap).
    pub fn set_control_on(&mut self, on: bool) {
        for run in &mut self.runs {
            run.engine.set_control_on(on);
        }
    }

    /// Installs the controllers of designs finished on worker threads (call every frame).
    pub fn poll_designs(&mut self) {
        let mut changed = false;
        for run in &mut self.runs {
            changed |= Self::finish_design(run, self.sandbox);
        }
        if changed {
            self.controller_generation += 1;
        }
    }

    /// Cancels the designs still running: each run keeps the controller it ran meanwhile.
    pub fn cancel_designs(&mut self) {
        self.jobs.cancel();
        self.poll_designs();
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

    /// The main run's design, if a design runs.
    pub fn main_design(&self) -> Option<&Arc<ControllerDesign>> {
        match &self.runs.first()?.controller {
            ControllerState::Design(m) => Some(m),
            _ => None,
        }
    }

    /// The numbers a class is shown large (presentation mode, the time plots): the main
    /// run's tip RMS about the mean over the last [`RECENT_S`], controlled and uncontrolled
    /// twin, the reduction in dB, and the actuator's mean power.
    pub fn key_numbers(&self) -> Option<KeyNumbers> {
        let run = self.runs.first()?;
        let rec = run.recorder();
        Some(KeyNumbers::of(&rec.recent(RECENT_S), &rec.metrics()))
    }

    /// Whether runs exist.
    pub fn available(&self) -> bool {
        !self.runs.is_empty()
    }

    /// Plant step of the main run [s].
    pub fn dt_s(&self) -> Option<f64> {
        self.runs.first().map(|r| r.engine.dt_s())
    }

    /// What the key number "reduction since control came on" says before its window begins:
    /// the window starts the scenario's settle time after each switch-on, as in `bladesim
    /// simulate`, so the class knows how long to wait.
    pub fn settling_text(&self) -> String {
        match self.runs.first() {
            Some(r) => format!("settling ({:.0} s after switch-on)", r.scenario.settle_s),
            None => "settling".to_owned(),
        }
    }

    /// Whether the runs have reached [`Self::stop_at_s`] (a challenge's run is over).
    pub fn stopped(&self) -> bool {
        let dt = self.runs.first().map_or(0.0, |r| r.engine.dt_s());
        self.stop_at_s
            .is_some_and(|stop| self.time_s() >= stop - 0.5 * dt)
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
            // A challenge's run ends at its duration, the step `bladesim check` ends on.
            if self.stopped() {
                self.accumulator_s = 0.0;
                break;
            }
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
