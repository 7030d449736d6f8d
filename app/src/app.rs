//! The app: frame layout, keyboard shortcuts, persistence, the shared state, the debug
//! overlay.

use crate::model::Model;
use crate::panels::controls::ControlsPanel;
use crate::panels::{Panel, PanelContext, all_panels};
use crate::settings::{BladeLabels, Settings};
use crate::shared::{Command, Shared, StateSnapshot};

/// eframe storage key of the settings.
pub const APP_KEY: &str = "bladesim-settings";
/// Wall-clock budget for the simulation steps of one frame [s] (half of a 60 fps frame).
pub const SIM_BUDGET_S: f64 = 0.008;
/// Share of a slow frame's interval the steps may use instead [`SIM_BUDGET_S`] (docs/web.md):
/// a page drawing 6 frames per second on a loaded machine keeps real time with 40 ms of steps
/// in a 160 ms frame, which the 8 ms budget alone cut short.
pub const SIM_BUDGET_FRAME_SHARE: f64 = 0.25;
/// Zoom of presentation mode (text about 22 points, readable from the back of a room).
pub const PRESENTATION_ZOOM: f32 = 1.6;
/// Width below which the layout switches to the phone layout [points].
pub const NARROW_WIDTH: f32 = 720.0;

/// Frame-time statistics for the debug overlay and the JS API.
#[derive(Clone, Debug, Default)]
pub struct FrameStats {
    /// Wall-clock time between the last two frames [ms].
    pub frame_time_ms: f64,
    /// Exponential mean of the frame time [ms].
    pub mean_frame_time_ms: f64,
    /// eframe's CPU time estimate of the previous frame [ms].
    pub cpu_ms: f64,
    /// Frames drawn.
    pub frames: u64,
    /// Simulated seconds per wall-clock second, exponential mean.
    pub realtime_factor: f64,
    /// Share of recent frames whose steps hit the CPU budget, exponential mean (0 to 1).
    pub budget_hit_share: f64,
}

/// The bladesim app.
pub struct BladeApp {
    /// Current settings.
    pub settings: Settings,
    /// Simulation runs.
    pub model: Model,
    controls: ControlsPanel,
    panels: Vec<Box<dyn Panel>>,
    open: Vec<bool>,
    help: Vec<bool>,
    shared: Shared,
    /// Frame statistics.
    pub stats: FrameStats,
    /// Wall-clock budget for the simulation steps of one frame [s] (default [`SIM_BUDGET_S`]).
    pub sim_budget_s: f64,
    message: Option<String>,
    settings_error: Option<String>,
    last_time_s: Option<f64>,
    last_fragment: String,
    show_controls_narrow: bool,
    show_controls_help: bool,
    renderer: String,
    /// egui's painter: `wgpu` or `glow` (software WebGL).
    painter: &'static str,
    /// The zoom factor last set (presentation mode).
    zoom_applied: Option<f32>,
    /// The lesson step whose panels were last opened.
    lesson_shown: Option<(String, usize)>,
    /// The lesson step changed: scroll its first named panel into view this frame.
    scroll_to_step_panel: bool,
    /// The design challenge's state (`state().challenge`) and its design cache.
    challenge: Option<Result<crate::challenges::ChallengeState, String>>,
    challenge_tracker: crate::challenges::ChallengeTracker,
    /// What the last frame drew, for `state().plots` and `state().panels`.
    plots_drawn: Vec<crate::panels::report::PlotReport>,
    panels_drawn: Vec<crate::panels::report::PanelReport>,
    /// The shown step's text, look-at, question and answer with the model's numbers filled in
    /// ([`crate::lesson_numbers`]), made when the step is shown.
    lesson_texts: [String; 4],
    /// The step's action tried on its set-up (`None`: the step has none).
    lesson_action: Option<Result<Vec<crate::lessons::ActionOutcome>, String>>,
    /// This frame's [`Self::action_state`], computed once for the lesson bar and the state.
    action_now: Option<crate::lessons::ActionState>,
    /// A patch a panel asked for this frame ([`PanelContext::patch`]).
    panel_patch: Option<serde_json::Value>,
    /// The settings when the sandbox was entered: leaving it with a controller the checks
    /// refuse brings their controller back.
    before_sandbox: Option<Settings>,
    /// The student's typed answer to the step's check, and the check of the settings'
    /// `lesson_answer` with the settings it was made for (made again when they change).
    answer_text: String,
    lesson_check: Option<(Settings, Result<crate::lessons::CheckResult, String>)>,
    /// Whether the lesson step's answer is shown.
    show_answer: bool,
    sound_on: bool,
    /// The stored settings text (with bad fields) and the settings read from it: saved back
    /// unchanged until the user changes something, so a bad field is not lost to the defaults.
    kept_storage: Option<(String, Settings)>,
}

impl std::fmt::Debug for BladeApp {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("BladeApp")
            .field("settings", &self.settings)
            .field("model", &self.model)
            .finish_non_exhaustive()
    }
}

impl BladeApp {
    /// Creates the app from eframe's creation context: settings from the URL fragment (web),
    /// else from storage, else defaults. Publishes to [`crate::shared::global`].
    pub fn new(cc: &eframe::CreationContext<'_>) -> Self {
        // Stored settings field by field: bad fields fall back to their defaults with a
        // warning, and the stored text is kept until the user changes something.
        let stored_raw = cc.storage.and_then(|s| s.get_string(APP_KEY));
        let (stored, mut warnings) = match &stored_raw {
            Some(json) => {
                let (s, mut w) = Settings::from_json_fieldwise(json);
                let (s, more) = crate::engine::admit_stored(s);
                w.extend(more);
                (Some(s), w)
            }
            None => (None, Vec::new()),
        };
        let mut from_storage = true;
        let settings = match crate::platform::initial_fragment().map(|f| {
            Settings::from_fragment(&f)
                .and_then(|s| crate::engine::admit(&s).map(|()| s))
                .map_err(|e| format!("link: {e}"))
        }) {
            Some(Ok(s)) => {
                from_storage = false;
                warnings.clear();
                s
            }
            Some(Err(e)) => {
                warnings.insert(0, e);
                stored.unwrap_or_default()
            }
            None => stored.unwrap_or_default(),
        };
        let error = (!warnings.is_empty()).then(|| warnings.join("; "));
        let gpu = crate::panels::blade_gpu::init(cc.wgpu_render_state.as_ref());
        crate::panels::blade_gpu::set_available(&cc.egui_ctx, gpu);
        let mut app = Self::with_settings(settings, crate::shared::global().clone());
        if from_storage && error.is_some() {
            app.kept_storage = stored_raw.map(|raw| (raw, app.settings.clone()));
        }
        app.settings_error = error;
        #[cfg(target_arch = "wasm32")]
        if cc.gl.is_some() {
            app.renderer = "webgl2".to_owned();
            app.painter = "glow";
        }
        if let Some(rs) = cc.wgpu_render_state.as_ref() {
            app.renderer = match rs.adapter.get_info().backend {
                eframe::egui_wgpu::wgpu::Backend::BrowserWebGpu => "webgpu".to_owned(),
                eframe::egui_wgpu::wgpu::Backend::Gl if cfg!(target_arch = "wasm32") => {
                    "webgl2".to_owned()
                }
                other => other.to_string().to_lowercase(),
            };
        }
        app
    }

    /// Creates the app with given settings, publishing to `shared` (tests use their own).
    pub fn with_settings(settings: Settings, shared: Shared) -> Self {
        let panels = all_panels();
        let open = panels.iter().enumerate().map(|(i, _)| i < 2).collect();
        let help = vec![false; panels.len()];
        Self {
            model: Model::new(&settings),
            settings,
            controls: ControlsPanel,
            panels,
            open,
            help,
            shared,
            stats: FrameStats::default(),
            sim_budget_s: SIM_BUDGET_S,
            message: None,
            settings_error: None,
            last_time_s: None,
            last_fragment: String::new(),
            show_controls_narrow: false,
            show_controls_help: false,
            renderer: "none".to_owned(),
            painter: "wgpu",
            zoom_applied: None,
            lesson_shown: None,
            scroll_to_step_panel: false,
            challenge: None,
            challenge_tracker: Default::default(),
            plots_drawn: Vec::new(),
            panels_drawn: Vec::new(),
            lesson_texts: Default::default(),
            lesson_action: None,
            action_now: None,
            panel_patch: None,
            before_sandbox: None,
            answer_text: String::new(),
            lesson_check: None,
            show_answer: false,
            sound_on: false,
            kept_storage: None,
        }
    }

    /// The shared handle this app publishes to.
    pub fn shared(&self) -> &Shared {
        &self.shared
    }

    /// Opens or closes a panel by name; returns false if there is no such panel.
    pub fn set_panel_open(&mut self, name: &str, open: bool) -> bool {
        match self.panels.iter().position(|p| p.name() == name) {
            Some(i) => {
                self.open[i] = open;
                true
            }
            None => false,
        }
    }

    /// Whether the panel `name` is open.
    pub fn panel_open(&self, name: &str) -> bool {
        self.panels
            .iter()
            .position(|p| p.name() == name)
            .is_some_and(|i| self.open[i])
    }

    /// Titles of the panels, in order.
    pub fn panel_names(&self) -> Vec<&'static str> {
        self.panels.iter().map(|p| p.name()).collect()
    }

    fn apply_commands(&mut self) {
        for c in self.shared.take_commands() {
            match c {
                Command::SetSettings(s) => self.apply_settings(*s),
                Command::Reset => self.model.rebuild(&self.settings),
                Command::Step => {
                    self.settings.paused = true;
                    self.model.single_step();
                }
            }
        }
    }

    /// Makes `s` the settings: new runs or a new controller when they need them.
    fn apply_settings(&mut self, s: Settings) {
        let mut s = s.weights_for_design(&self.settings);
        if s.sandbox && !self.settings.sandbox {
            self.before_sandbox = Some(self.settings.clone());
        }
        if !s.sandbox && self.settings.sandbox {
            // Leaving the sandbox: a controller the checks refuse gives way to the last one
            // that passed.
            if let Some(b) = self.before_sandbox.take()
                && crate::engine::admit(&s).is_err()
            {
                s.take_controller_from(&b);
            }
        }
        let before = std::mem::replace(&mut self.settings, s);
        self.settings_error = None;
        self.model.apply(&before, &self.settings);
    }

    /// The challenge of the settings judged on the runs as they are; the runs stop at its
    /// duration.
    fn update_challenge(&mut self) {
        let Ok(ch) = sim_core::scenario::challenge::Challenge::shipped(&self.settings.challenge)
        else {
            self.challenge = None;
            self.model.stop_at_s = None;
            return;
        };
        self.model.stop_at_s = Some(ch.duration_s);
        self.challenge = Some(self.challenge_tracker.state(&ch, &self.model));
    }

    /// The challenge bar: what to achieve, each criterion with its value, and the verdict.
    fn challenge_ui(&mut self, ui: &mut egui::Ui, max_body_h: f32) {
        let Ok(ch) = sim_core::scenario::challenge::Challenge::shipped(&self.settings.challenge)
        else {
            return;
        };
        let mut leave = false;
        let mut again = false;
        egui::Frame::group(ui.style()).show(ui, |ui| {
            ui.horizontal_wrapped(|ui| {
                ui.strong(format!("Challenge: {}", ch.title));
                match &self.challenge {
                    Some(Ok(s)) if s.done => {
                        let (text, colour) = if s.result.passed {
                            ("PASSED", egui::Color32::from_rgb(0, 140, 70))
                        } else {
                            ("not passed", ui.visuals().warn_fg_color)
                        };
                        ui.colored_label(
                            colour,
                            egui::RichText::new(format!(
                                "{text} (judged at {:.1} s, the run bladesim check makes)",
                                s.t_s
                            ))
                            .strong(),
                        );
                    }
                    Some(Ok(s)) => {
                        ui.label(format!(
                            "running: t = {:.1} of {:.0} s",
                            s.t_s, s.duration_s
                        ));
                    }
                    Some(Err(e)) => {
                        ui.label(format!("waiting: {e}"));
                    }
                    None => {}
                }
                again = ui.button("Run again").clicked();
                leave = ui.button("Leave the challenge").clicked();
            });
            egui::ScrollArea::vertical()
                .id_salt("challenge_body")
                .max_height(max_body_h)
                .min_scrolled_height(max_body_h)
                .show(ui, |ui| {
                    ui.label(&ch.text);
                    ui.label(
                        "Your controller: the Controller design panel (your own K(s)) or the \
                         controls (a thesis design, edited weights); each change runs the \
                         challenge again from t = 0.",
                    );
                    if let Some(Ok(s)) = &self.challenge {
                        for c in &s.result.criteria {
                            let colour = if c.passed {
                                ui.visuals().text_color()
                            } else {
                                ui.visuals().warn_fg_color
                            };
                            ui.colored_label(colour, crate::challenges::criterion_line(c));
                        }
                    }
                });
        });
        if again {
            self.model.rebuild(&self.settings);
        }
        if leave {
            self.apply_patch(&serde_json::json!({ "challenge": "" }));
        }
    }

    /// Applies a settings patch as `set` would (a lesson step, a challenge); an error becomes
    /// the message.
    fn apply_patch(&mut self, patch: &serde_json::Value) {
        match self
            .settings
            .patched(&patch.to_string())
            .and_then(|s| crate::engine::admit_change(&self.settings, &s).map(|()| s))
        {
            Ok(s) => self.apply_settings(s),
            Err(e) => self.message = Some(e),
        }
    }

    /// Goes to step `k` of lesson `id` (`""`: leaves the lesson), as `set` would.
    fn go_to_lesson(&mut self, id: &str, k: usize) {
        self.apply_patch(&serde_json::json!({ "lesson": id, "lesson_step": k }));
    }

    /// Opens the panels of the current lesson step when the step changed (and closes the
    /// others, so the step shows what it talks about).
    fn follow_lesson(&mut self) {
        let at = (self.settings.lesson.clone(), self.settings.lesson_step);
        if self.lesson_shown.as_ref() == Some(&at) {
            return;
        }
        self.lesson_shown = Some(at);
        self.show_answer = false;
        self.scroll_to_step_panel = true;
        if let Ok(step) = crate::lessons::step(&self.settings.lesson, self.settings.lesson_step) {
            for (i, p) in self.panels.iter().enumerate() {
                self.open[i] = step.panels.iter().any(|n| n == p.name());
            }
            let at_step = self
                .settings
                .at_lesson_step()
                .unwrap_or_else(|_| self.settings.clone());
            self.lesson_texts = crate::lesson_numbers::filled(step, &at_step);
            self.lesson_action = crate::lesson_numbers::try_action(step, &at_step);
        } else {
            self.lesson_action = None;
        }
    }

    /// Checks the settings' `lesson_answer` against the step's check for the running settings
    /// (the model's value moves with them), once per change.
    fn check_lesson_answer(&mut self) {
        if self
            .lesson_check
            .as_ref()
            .is_some_and(|(s, _)| *s == self.settings)
        {
            return;
        }
        let step = crate::lessons::step(&self.settings.lesson, self.settings.lesson_step).ok();
        self.lesson_check = step
            .and_then(|st| crate::lesson_numbers::check_answer(st, &self.settings))
            .map(|r| (self.settings.clone(), r));
    }

    /// The key numbers in large type (presentation mode).
    fn key_numbers_ui(&self, ui: &mut egui::Ui) {
        let Some(k) = self.model.key_numbers() else {
            return;
        };
        let big = |ui: &mut egui::Ui, what: &str, value: String| {
            ui.vertical(|ui| {
                ui.label(what);
                ui.label(egui::RichText::new(value).size(34.0).strong());
            });
            ui.add_space(24.0);
        };
        ui.horizontal_wrapped(|ui| {
            big(ui, "tip RMS, controlled", format!("{:.3} mm", k.tip_rms_mm));
            big(
                ui,
                "tip RMS, uncontrolled twin",
                format!("{:.3} mm", k.tip_rms_uncontrolled_mm),
            );
            big(
                ui,
                "reduction since control came on",
                k.run_reduction_db
                    .map_or_else(|| self.model.settling_text(), |r| format!("{r:.1} dB")),
            );
            big(ui, "(last 1 s)", format!("{:.1} dB", k.reduction_db));
            big(
                ui,
                "actuator mean power",
                format!("{:.3} W", k.mean_power_w),
            );
        });
        ui.separator();
    }

    /// A notice when the main run is not stable over its metrics window (diverged, on the
    /// magnet) or control made the vibration worse: sim-core's one verdict, as `simulate` says.
    fn verdict_ui(&self, ui: &mut egui::Ui) {
        let Some(run) = self.model.runs.first() else {
            return;
        };
        let m = run.recorder().metrics();
        if m.stable && !m.control_made_worse {
            return;
        }
        ui.colored_label(ui.visuals().error_fg_color, m.outcome());
    }

    /// The lesson bar: where the lesson is, what to look at, the question, and the way on.
    fn lesson_ui(&mut self, ui: &mut egui::Ui, max_body_h: f32) {
        let Some(lesson) = crate::lessons::find(&self.settings.lesson) else {
            return;
        };
        let k = self.settings.lesson_step;
        let Some(step) = lesson.steps.get(k.wrapping_sub(1)) else {
            return;
        };
        let n = lesson.steps.len();
        let mut go = None;
        egui::Frame::group(ui.style()).show(ui, |ui| {
            // Where the lesson is and the way on stay in view; the step's text scrolls.
            ui.horizontal_wrapped(|ui| {
                ui.strong(&lesson.title);
                ui.label(format!("step {k} of {n}: {}", step.title));
                if ui
                    .add_enabled(k > 1, egui::Button::new("< Previous"))
                    .clicked()
                {
                    go = Some((lesson.id.clone(), k - 1));
                }
                if ui.add_enabled(k < n, egui::Button::new("Next >")).clicked() {
                    go = Some((lesson.id.clone(), k + 1));
                }
                let label = if self.show_answer {
                    "Hide the answer"
                } else {
                    "Show the answer"
                };
                if ui.button(label).clicked() {
                    self.show_answer = !self.show_answer;
                }
                if ui.button("Leave the lesson").clicked() {
                    go = Some((String::new(), 0));
                }
            });
            // min_scrolled_height: a long text gets the whole height before it scrolls.
            egui::ScrollArea::vertical()
                .max_height(max_body_h)
                .min_scrolled_height(max_body_h)
                .show(ui, |ui| self.lesson_body(ui, step));
        });
        if let Some((id, k)) = go {
            self.go_to_lesson(&id, k);
        }
    }

    /// The lesson step's text, look-at, question, answer and answer check.
    fn lesson_body(&mut self, ui: &mut egui::Ui, step: &crate::lessons::LessonStep) {
        {
            let [text, look_at, question, answer] = &self.lesson_texts;
            ui.label(text);
            ui.label(egui::RichText::new(format!("Look at: {look_at}")).italics());
            ui.label(egui::RichText::new(format!("Question: {question}")).strong());
            if self.show_answer {
                ui.label(format!("Answer: {answer}"));
            }
            if let Some(state) = &self.action_now {
                action_ui(ui, state);
            }
            if let Some(check) = &step.check {
                ui.horizontal_wrapped(|ui| {
                    ui.label(format!("{} [{}]:", check.prompt, check.unit));
                    let edit = ui.add(
                        egui::TextEdit::singleline(&mut self.answer_text)
                            .desired_width(80.0)
                            .hint_text("your answer"),
                    );
                    let enter = edit.lost_focus() && ui.input(|i| i.key_pressed(egui::Key::Enter));
                    if ui.button("Check my answer").clicked() || enter {
                        match self.answer_text.trim().replace(',', ".").parse::<f64>() {
                            Ok(v) if v.is_finite() => self.settings.lesson_answer = Some(v),
                            _ => {
                                self.message = Some(format!(
                                    "lesson_answer: '{}' is not a number",
                                    self.answer_text.trim()
                                ));
                            }
                        }
                    }
                });
                match &self.lesson_check {
                    Some((_, Ok(c))) if c.correct => {
                        ui.label(format!(
                            "Correct: the model gives {} {} (you typed {}).",
                            c.expected, check.unit, c.given
                        ));
                    }
                    Some((_, Ok(c))) => {
                        ui.colored_label(
                            ui.visuals().warn_fg_color,
                            format!(
                                "Not quite: {} {} is more than {} % from the model's value; \
                                 look again.",
                                c.given, check.unit, check.tolerance_pct
                            ),
                        );
                    }
                    Some((_, Err(e))) => {
                        ui.colored_label(ui.visuals().warn_fg_color, e);
                    }
                    None => {}
                }
            }
        }
    }

    /// The step's action: what it changes (before and after, on the step's set-up) and
    /// whether the student has done it.
    fn action_state(&self) -> Option<crate::lessons::ActionState> {
        let step = crate::lessons::step(&self.settings.lesson, self.settings.lesson_step).ok()?;
        let tried = self.lesson_action.as_ref()?;
        let (outcomes, error) = match tried {
            Ok(o) => (o.clone(), None),
            Err(e) => (Vec::new(), Some(e.clone())),
        };
        Some(crate::lessons::ActionState {
            done: crate::lesson_numbers::action_done(step, &self.settings),
            outcomes,
            error,
        })
    }

    fn shortcuts(&mut self, ctx: &egui::Context) -> (bool, bool) {
        if ctx.egui_wants_keyboard_input() {
            return (false, false);
        }
        let (mut step, mut reset) = (false, false);
        ctx.input(|i| {
            if i.key_pressed(egui::Key::Space) {
                self.settings.paused = !self.settings.paused;
            }
            if i.key_pressed(egui::Key::S) {
                self.settings.paused = true;
                step = true;
            }
            if i.key_pressed(egui::Key::C) {
                self.settings.control_on = !self.settings.control_on;
            }
            if i.key_pressed(egui::Key::R) {
                reset = true;
            }
            if i.key_pressed(egui::Key::P) {
                self.settings.presentation = !self.settings.presentation;
            }
        });
        (step, reset)
    }

    /// One frame of the UI and the simulation, inside `ui` (eframe's root ui or a test
    /// harness's). `cpu_ms` is eframe's CPU time of the previous frame, if known.
    pub fn show(&mut self, ui: &mut egui::Ui, cpu_ms: Option<f32>) {
        let ctx = ui.ctx().clone();
        self.shared.set_repaint_context(&ctx);
        self.apply_commands();
        self.follow_lesson();
        self.check_lesson_answer();
        self.action_now = self.action_state();
        let (mut step, mut rebuild) = self.shortcuts(&ctx);

        // Frame timing.
        let now = ctx.input(|i| i.time);
        let frame_dt_s = self.last_time_s.map_or(0.0, |t| (now - t).max(0.0));
        self.last_time_s = Some(now);
        self.stats.frames += 1;
        self.stats.frame_time_ms = frame_dt_s * 1e3;
        self.stats.mean_frame_time_ms = if self.stats.mean_frame_time_ms == 0.0 {
            self.stats.frame_time_ms
        } else {
            0.95 * self.stats.mean_frame_time_ms + 0.05 * self.stats.frame_time_ms
        };
        self.stats.cpu_ms = cpu_ms.map_or(0.0, |c| f64::from(c) * 1e3);

        // Simulation first, then draw what it computed.
        self.model.poll_designs();
        self.model.set_control_on(self.settings.control_on);
        self.model
            .set_load(self.settings.air_speed_m_s, self.settings.aoa_deg);
        if self.model.design_pending() {
            // Keep polling a design running on a worker thread even when paused.
            ctx.request_repaint_after(std::time::Duration::from_millis(100));
        }
        if !self.settings.paused {
            let budget_s = self
                .sim_budget_s
                .max(SIM_BUDGET_FRAME_SHARE * frame_dt_s.min(crate::model::MAX_FRAME_DT_S));
            self.model
                .advance(frame_dt_s, self.settings.sim_speed, budget_s);
        } else {
            self.model.steps_last_frame = 0;
            self.model.sim_advance_last_frame_s = 0.0;
        }
        if frame_dt_s > 0.0 {
            let rtf = self.model.sim_advance_last_frame_s / frame_dt_s;
            self.stats.realtime_factor = 0.9 * self.stats.realtime_factor + 0.1 * rtf;
            let hit = if self.model.budget_hit { 1.0 } else { 0.0 };
            self.stats.budget_hit_share = 0.9 * self.stats.budget_hit_share + 0.1 * hit;
        }

        // Presentation mode: everything 1.6 times larger, the controls behind a button (as
        // on a phone), the key numbers large on top.
        let zoom = if self.settings.presentation {
            PRESENTATION_ZOOM
        } else {
            1.0
        };
        if self.zoom_applied != Some(zoom) {
            ctx.set_zoom_factor(zoom);
            self.zoom_applied = Some(zoom);
        }
        let narrow = ui.available_width() < NARROW_WIDTH || self.settings.presentation;
        let mut cx_rebuild = false;
        let mut cx_step = false;

        // Panels without a fill: the frame is cleared to the panel colour instead
        // (`clear_color`), which saves a full-screen layer of blended pixels (docs/web.md).
        let style = ui.style().clone();
        let no_fill = |f: egui::Frame| f.fill(egui::Color32::TRANSPARENT);
        egui::Panel::top("top_bar")
            .frame(no_fill(egui::Frame::side_top_panel(&style)))
            .show(ui, |ui| {
                ui.horizontal_wrapped(|ui| {
                    ui.heading("bladesim");
                    // The one switch a lecturer needs, always in view (presentation too).
                    let (text, fill) = if self.settings.control_on {
                        ("Control ON", egui::Color32::from_rgb(0, 110, 60))
                    } else {
                        ("Control OFF", egui::Color32::from_rgb(150, 40, 40))
                    };
                    let toggle = ui
                        .add(
                            egui::Button::new(
                                egui::RichText::new(text)
                                    .size(20.0)
                                    .strong()
                                    .color(egui::Color32::WHITE),
                            )
                            .fill(fill),
                        )
                        .on_hover_text(
                            "Switch the controller's action on or off (key C); the run goes on",
                        );
                    if toggle.clicked() {
                        self.settings.control_on = !self.settings.control_on;
                    }
                    ui.label("active vibration control of an MR-fluid blade");
                    if narrow {
                        ui.toggle_value(&mut self.show_controls_narrow, "Controls");
                    }
                    let mut lesson_go = None;
                    ui.menu_button("Lessons", |ui| {
                        for l in crate::lessons::all() {
                            if ui.button(&l.title).clicked() {
                                lesson_go = Some(l.id.clone());
                            }
                        }
                    });
                    if let Some(id) = lesson_go {
                        self.go_to_lesson(&id, 1);
                    }
                    let mut challenge_go = None;
                    ui.menu_button("Challenges", |ui| {
                        for id in sim_core::scenario::challenge::CHALLENGE_IDS {
                            if let Ok(c) = sim_core::scenario::challenge::Challenge::shipped(id)
                                && ui.button(&c.title).clicked()
                            {
                                challenge_go = Some(*id);
                            }
                        }
                    });
                    if let Some(id) = challenge_go {
                        self.apply_patch(&serde_json::json!({ "challenge": id }));
                    }
                    ui.menu_button("Panels", |ui| {
                        for (i, p) in self.panels.iter().enumerate() {
                            ui.checkbox(&mut self.open[i], p.name());
                        }
                    });
                    let status = if self.model.stopped() {
                        "stopped: the challenge's run is over"
                    } else if self.settings.paused {
                        "paused"
                    } else {
                        "running"
                    };
                    ui.label(format!("t = {:.2} s ({status})", self.model.time_s()));
                    if let Some(text) = self.behind_text() {
                        ui.colored_label(ui.visuals().warn_fg_color, text);
                    }
                });
                if let Some(e) = &self.settings_error {
                    ui.colored_label(ui.visuals().error_fg_color, e);
                }
                if let Some(m) = self.message.clone() {
                    ui.horizontal(|ui| {
                        ui.label(m);
                        if ui.small_button("x").clicked() {
                            self.message = None;
                        }
                    });
                }
            });

        // The lesson bar stays pinned under the top bar while the panels scroll.
        if crate::lessons::find(&self.settings.lesson).is_some() {
            let max_h = (ctx.content_rect().height() * 0.3).max(100.0);
            egui::Panel::top("lesson_bar")
                .frame(no_fill(egui::Frame::side_top_panel(&style)))
                .show(ui, |ui| self.lesson_ui(ui, max_h));
        }

        if !self.settings.challenge.is_empty() {
            let max_h = (ctx.content_rect().height() * 0.25).max(90.0);
            egui::Panel::top("challenge_bar")
                .frame(no_fill(egui::Frame::side_top_panel(&style)))
                .show(ui, |ui| self.challenge_ui(ui, max_h));
        }

        let controls_ui = |ui: &mut egui::Ui, this: &mut Self| {
            let mut cx = PanelContext {
                settings: &mut this.settings,
                model: &mut this.model,
                rebuild: false,
                step: false,
                message: &mut this.message,
                patch: &mut this.panel_patch,
            };
            this.controls.ui(ui, &mut cx);
            if ui.small_button("? help").clicked() {
                this.show_controls_help = !this.show_controls_help;
            }
            if this.show_controls_help {
                ui.label(this.controls.help());
            }
            (cx.rebuild, cx.step)
        };

        if !narrow {
            egui::Panel::left("controls")
                .frame(no_fill(egui::Frame::side_top_panel(&style)))
                .resizable(true)
                .default_size(270.0)
                // Content never pushes the controls wider than this (the page keeps its width).
                .size_range(200.0..=420.0)
                .show(ui, |ui| {
                    egui::ScrollArea::vertical().show(ui, |ui| {
                        let (r, s) = controls_ui(ui, self);
                        cx_rebuild |= r;
                        cx_step |= s;
                    });
                });
        }

        // On a narrow screen and in presentation mode the controls float over the page (an
        // overlay on the right), so opening them does not push the blade and plots away.
        if narrow && self.show_controls_narrow {
            let mut open = true;
            let height = (ctx.content_rect().height() - 90.0).max(120.0);
            egui::Window::new("Controls")
                .open(&mut open)
                .anchor(egui::Align2::RIGHT_TOP, egui::vec2(-8.0, 56.0))
                .default_width(300.0)
                .max_height(height)
                .collapsible(false)
                .resizable(false)
                .show(&ctx, |ui| {
                    egui::ScrollArea::vertical().show(ui, |ui| {
                        let (r, s) = controls_ui(ui, self);
                        cx_rebuild |= r;
                        cx_step |= s;
                    });
                });
            self.show_controls_narrow = open;
        }

        egui::CentralPanel::default()
            .frame(no_fill(egui::Frame::central_panel(&style)))
            .show(ui, |ui| {
                egui::ScrollArea::vertical().show(ui, |ui| {
                    if self.settings.presentation {
                        self.key_numbers_ui(ui);
                    }
                    self.verdict_ui(ui);
                    if self.settings.all_panels {
                        self.open.iter_mut().for_each(|o| *o = true);
                    }
                    let visible = ui.clip_rect();
                    let step_panels =
                        crate::lessons::step(&self.settings.lesson, self.settings.lesson_step)
                            .map(|s| s.panels.clone())
                            .unwrap_or_default();
                    self.panels_drawn.clear();
                    let _ = crate::panels::report::take_errors(ui.ctx());
                    // A lesson step's panels come first, in the step's order, so what it talks
                    // about is together at the top.
                    let mut order: Vec<usize> = step_panels
                        .iter()
                        .filter_map(|n| self.panels.iter().position(|p| p.name() == n))
                        .collect();
                    let rest: Vec<usize> = (0..self.panels.len())
                        .filter(|i| !order.contains(i))
                        .collect();
                    order.extend(rest);
                    for i in order {
                        let name = self.panels[i].name();
                        let header = egui::CollapsingHeader::new(name)
                            .id_salt(name)
                            .open(Some(self.open[i]));
                        let resp = header.show(ui, |ui| {
                            if ui.small_button("? what am I looking at").clicked() {
                                self.help[i] = !self.help[i];
                            }
                            if self.help[i] {
                                ui.label(self.panels[i].help());
                            }
                            let mut cx = PanelContext {
                                settings: &mut self.settings,
                                model: &mut self.model,
                                rebuild: false,
                                step: false,
                                message: &mut self.message,
                                patch: &mut self.panel_patch,
                            };
                            self.panels[i].ui(ui, &mut cx);
                            (cx.rebuild, cx.step)
                        });
                        if resp.header_response.clicked() {
                            self.open[i] = !self.open[i];
                        }
                        // A new lesson step brings its first named panel to the top.
                        if self.scroll_to_step_panel
                            && self.open[i]
                            && step_panels.iter().any(|n| n == name)
                        {
                            resp.header_response.scroll_to_me(Some(egui::Align::TOP));
                            self.scroll_to_step_panel = false;
                        }
                        self.panels_drawn.push(crate::panels::report::panel_report(
                            name,
                            self.open[i],
                            resp.header_response.rect,
                            resp.body_response.as_ref().map(|b| b.rect),
                            visible,
                            crate::panels::report::take_errors(ui.ctx()),
                        ));
                        if let Some((r, s)) = resp.body_returned {
                            cx_rebuild |= r;
                            cx_step |= s;
                        }
                    }
                });
            });

        self.scroll_to_step_panel = false;
        self.plots_drawn = crate::panels::report::take_plots(&ctx);
        rebuild |= cx_rebuild;
        step |= cx_step;
        if let Some(p) = self.panel_patch.take() {
            self.apply_patch(&p);
        }
        if rebuild {
            self.model.rebuild(&self.settings);
        }
        if step {
            self.model.single_step();
        }

        if self.settings.debug_overlay {
            self.debug_overlay(&ctx);
        }

        // Sound of the tip motion (web only; silence when off or paused).
        let tone = (self.settings.sound && !self.settings.paused)
            .then(|| crate::sound::tone(&self.model))
            .flatten();
        if tone.is_some() || self.sound_on {
            crate::sound::play(tone);
            self.sound_on = tone.is_some();
        }

        let fragment = self.settings.to_fragment();
        if fragment != self.last_fragment {
            crate::platform::set_fragment(&fragment);
            self.last_fragment = fragment;
        }
        self.update_challenge();
        self.shared.publish(
            self.snapshot(),
            &self.settings,
            self.model
                .runs
                .first()
                .map(crate::model::Run::recorder_handle),
        );
        if !self.settings.paused {
            ctx.request_repaint();
        }
    }

    /// "behind real time" with the achieved speed, when the steps of recent frames did not fit
    /// in the CPU budget per frame (the simulation then runs slower than asked).
    pub fn behind_text(&self) -> Option<String> {
        let asked = self.settings.sim_speed;
        let achieved = self.stats.realtime_factor;
        (!self.settings.paused
            && self.stats.budget_hit_share > 0.5
            && achieved.is_finite()
            && achieved < 0.95 * asked)
            .then(|| {
                format!(
                    "behind real time: x{achieved:.2} of the x{asked:.2} asked (this machine cannot step faster)"
                )
            })
    }

    fn debug_overlay(&self, ctx: &egui::Context) {
        egui::Area::new(egui::Id::unique("debug_overlay"))
            .anchor(egui::Align2::RIGHT_BOTTOM, egui::Vec2::new(-8.0, -8.0))
            .show(ctx, |ui| {
                egui::Frame::popup(ui.style()).show(ui, |ui| {
                    ui.monospace(format!(
                        "frame {:6.2} ms (mean {:6.2}), cpu {:5.2} ms\nsteps/frame {:5}, real-time x{:.2}{}\nframes {}",
                        self.stats.frame_time_ms,
                        self.stats.mean_frame_time_ms,
                        self.stats.cpu_ms,
                        self.model.steps_last_frame,
                        self.stats.realtime_factor,
                        if self.model.budget_hit { " (budget hit)" } else { "" },
                        self.stats.frames
                    ));
                });
            });
    }

    /// What [`eframe::App::save`] stores: the settings as JSON, or the stored text read at
    /// start (bad fields included) while the settings are still the ones read from it.
    pub fn storage_text(&mut self) -> String {
        match &self.kept_storage {
            Some((raw, loaded)) if *loaded == self.settings => raw.clone(),
            _ => {
                self.kept_storage = None;
                self.settings.to_json()
            }
        }
    }

    /// Keeps `raw` (the stored settings text) as what is saved until the settings change from
    /// the ones now in use (see [`Self::storage_text`]).
    pub fn keep_storage(&mut self, raw: String) {
        self.kept_storage = Some((raw, self.settings.clone()));
    }

    /// The state as published to the JS API.
    pub fn snapshot(&self) -> StateSnapshot {
        let run = self.model.runs.first();
        let recent = run.map(|r| r.recorder().recent(crate::model::RECENT_S));
        StateSnapshot {
            version: crate::VERSION.to_owned(),
            engine_available: self.model.available(),
            sim_time_s: self.model.time_s(),
            tip_displacement_m: run.map_or(0.0, |r| r.last().tip_m),
            in_contact: run.is_some_and(|r| r.last().in_contact),
            tip_rms_1s_m: recent.as_ref().map_or(0.0, |w| w.rms_controlled_m),
            tip_rms_1s_uncontrolled_m: recent.as_ref().map_or(0.0, |w| w.rms_uncontrolled_m),
            control_input: run.map_or(0.0, |r| r.input(&r.last())),
            metrics: run.map(|r| r.recorder().metrics()).unwrap_or_default(),
            blade: self.settings.blade.as_str().to_owned(),
            actuator: self.settings.blade.actuator_label().to_owned(),
            controller: self.settings.controller.id().to_owned(),
            design: self.settings.design,
            controller_source: controller_source(&self.model),
            design_weights: self.model.main_design().and_then(|d| d.weights),
            design_achieved_norms: self
                .model
                .main_design()
                .map(|d| [d.achieved_hinf, d.achieved_h2])
                .filter(|n| n.iter().all(|v| v.is_finite())),
            design_progress_iterations: crate::control::progress_iterations(),
            design_gain_reduction_db: self
                .model
                .main_design()
                .map(|d| d.gain_reduction_db.clone()),
            robustness_map: self.model.robustness.axes.is_some().then(|| {
                let (done, total) = self.model.robustness.progress();
                [done as f64, total as f64, self.model.robustness.compute_ms]
            }),
            air_speed_m_s: self.settings.air_speed_m_s,
            sensor_position_m: self.settings.sensor_position_m,
            bias_current_a: self.settings.bias_current_a,
            added_mass_pct: self.settings.added_mass_pct,
            sandbox: self.settings.sandbox,
            blade_model: match self.settings.blade_model {
                sim_core::scenario::StructuralModel::Beam => "beam".to_owned(),
                sim_core::scenario::StructuralModel::Lumped => {
                    format!("lumped-{}", self.settings.lumped_elements)
                }
            },
            seed: self.settings.seed,
            paused: self.settings.paused,
            frame_time_ms: self.stats.frame_time_ms,
            frame_cpu_ms: self.stats.cpu_ms,
            steps_last_frame: self.model.steps_last_frame,
            realtime_factor: self.stats.realtime_factor,
            behind_real_time: self.behind_text(),
            wall_time_s: self.last_time_s.unwrap_or(0.0),
            presentation: self.settings.presentation,
            key_numbers: self.model.key_numbers(),
            lessons: crate::lessons::infos(),
            control_on: self.settings.control_on,
            lesson: self.settings.lesson.clone(),
            lesson_step: self.settings.lesson_step,
            lesson_texts: (!self.settings.lesson.is_empty()).then(|| self.lesson_texts.clone()),
            lesson_action: self.action_now.clone(),
            challenge: self.challenge.clone().and_then(Result::ok),
            plots: self.plots_drawn.clone(),
            panels: self.panels_drawn.clone(),
            lesson_check: self
                .lesson_check
                .as_ref()
                .and_then(|(_, r)| r.as_ref().ok().cloned()),
            frames: self.stats.frames,
            error: self
                .settings_error
                .clone()
                .or_else(|| self.model.error.clone())
                .or_else(|| self.model.design_error()),
            fragment: self.last_fragment.clone(),
            controllers: ids(&crate::settings::DesignMethod::ALL),
            blades: ids(&crate::settings::BladeConfig::ALL),
            presets: ids(&crate::settings::Preset::ALL),
            renderer: self.renderer.clone(),
            painter: self.painter.to_owned(),
        }
    }
}

/// `state().controller_source`: "none" | "velocity-feedback" | "custom" | "shipped" | "live" |
/// "pending" | "failed" | "sandbox" (of the main run).
fn controller_source(model: &Model) -> String {
    use crate::model::ControllerState as S;
    match model.runs.first().map(|r| &r.controller) {
        None | Some(S::None) => "none",
        Some(S::Design(d)) if d.method == sim_core::synthesis::DesignMethod::VelocityFeedback => {
            "velocity-feedback"
        }
        Some(S::Design(d)) if d.method == sim_core::synthesis::DesignMethod::Custom => "custom",
        Some(S::Design(d)) => d.source.id(),
        Some(S::Pending { .. }) => "pending",
        Some(S::Failed(_)) => "failed",
        Some(S::Sandbox(_)) => "sandbox",
    }
    .to_owned()
}

fn ids<T: serde::Serialize>(items: &[T]) -> Vec<String> {
    items
        .iter()
        .filter_map(|i| serde_json::to_value(i).ok()?.as_str().map(str::to_owned))
        .collect()
}

impl eframe::App for BladeApp {
    fn clear_color(&self, visuals: &egui::Visuals) -> [f32; 4] {
        visuals.panel_fill.to_normalized_gamma_f32()
    }

    fn ui(&mut self, ui: &mut egui::Ui, frame: &mut eframe::Frame) {
        let cpu = frame.info().cpu_usage;
        self.show(ui, cpu);
    }

    fn save(&mut self, storage: &mut dyn eframe::Storage) {
        // JSON, not eframe::set_value's RON: the web build has no RON (eframe's `persistence`
        // feature is off on wasm32 for size, see app/Cargo.toml).
        storage.set_string(APP_KEY, self.storage_text());
    }

    fn auto_save_interval(&self) -> std::time::Duration {
        std::time::Duration::from_secs(2)
    }

    #[cfg(target_arch = "wasm32")]
    fn as_any_mut(&mut self) -> Option<&mut dyn std::any::Any> {
        Some(&mut *self)
    }
}

/// The step's action in the lesson bar: once the student has done it, each number before
/// and after with whether it moved as the step says.
fn action_ui(ui: &mut egui::Ui, state: &crate::lessons::ActionState) {
    if let Some(e) = &state.error {
        ui.colored_label(ui.visuals().warn_fg_color, format!("This step's task: {e}"));
        return;
    }
    if !state.done {
        ui.label(
            egui::RichText::new(
                "Your turn: make the change the step asks for; the page then shows what moved.",
            )
            .strong(),
        );
        return;
    }
    let good = egui::Color32::from_rgb(0, 140, 70);
    ui.colored_label(
        good,
        egui::RichText::new("You did it. What changed:").strong(),
    );
    for o in &state.outcomes {
        let what = crate::lesson_numbers::describe(&o.value);
        let text = match o.before {
            Some(b) => format!("{what}: {} -> {}", short(b), short(o.after)),
            None => format!("{what}: now {}", short(o.after)),
        };
        if o.holds {
            ui.colored_label(good, format!("{text} (as expected)"));
        } else {
            ui.colored_label(
                ui.visuals().warn_fg_color,
                format!("{text} (not as the step says)"),
            );
        }
    }
}

/// A number as the lesson bar prints it: 4 significant digits.
fn short(x: f64) -> String {
    let digits = (3 - x.abs().max(1e-12).log10().floor() as i32).clamp(0, 6) as usize;
    format!("{x:.digits$}")
}
