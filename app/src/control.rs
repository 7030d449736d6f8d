//! The thesis controllers in the app: from the user's choice to a checked run-time controller
//! of `sim_core::control::synthesis`, designed on the real plant of the run's scenario
//! (`sim_core::scenario::design::plant_spec`), with what the UI shows about it
//! ([`DesignInfo`]) and the frequency responses of the Bode panel ([`bode`]).
//!
//! Where a design comes from:
//! - a **shipped** design (`assets/controllers/<preset>.<method>.json`) when one exists for the
//!   run's base preset, method and weighting design, the weights are the defaults, and it
//!   stabilises the run's full-order plant (checked here, as `sim_core::scenario::design`
//!   does);
//! - otherwise a **live** design: Riccati Hinf and LQG take milliseconds and run on the UI
//!   thread; the mixed H2/Hinf LMI takes seconds and runs natively on a worker thread
//!   ([`start`] returns [`Job::Pending`]); on wasm32 there is no LMI solver, so `mixed`
//!   without a usable shipped design is an error.
//!
//! Every design result (also a failure) is cached per (plant, spec, rate) for the process, so
//! a rebuild of the runs (new air speed, reset) does not design again. A design that fails
//! or does not stabilise the full-order plant is an error shown in the app, never run.

use std::collections::HashMap;
use std::sync::{Arc, Mutex, OnceLock};

use nalgebra::{Complex, DMatrix};
use sim_core::control::synthesis::design::{default_weights, shipped_controller};
use sim_core::control::synthesis::linalg::{eigenvalues, freqresp};
use sim_core::control::synthesis::lqg::DEFAULT_LQG;
use sim_core::control::synthesis::{
    ControllerSpec, DesignPlant, LqgSpec, Method, SwitchingLqg, WeightSpec, design_controller,
    weight_ss,
};
use sim_core::control::{Controller, LtiController, StateSpace, SysJson};
use sim_core::scenario::design::{
    LQG_DESIGN_CURRENT_A, plant_spec, shipped_mixed_name, shipped_text, stabilises,
};
use sim_core::scenario::{ActuatorSection, ControllerSection, Scenario};

use crate::settings::{BladeConfig, ControllerChoice, Settings};

/// What a run's controller is to be.
#[derive(Clone, Debug, PartialEq)]
pub enum Request {
    /// No controller; with a warning when the user asked for one that cannot act.
    None(Option<String>),
    /// sim-core's built-in velocity feedback.
    VelocityFeedback,
    /// A thesis design.
    Synthesis(Box<ControllerSpec>),
}

/// The controller request of the settings for a run of `blade` built on the scenario preset
/// `base_preset`. The spec starts from the preset's own controller section when it is a
/// synthesis (so alpha, beta, back-off, reduced modes and, for the same method and weighting
/// design, the shipped design and weights are the preset's), with the user's method, design
/// and the weights edited in the design panel ([`Settings::weights`],
/// [`Settings::lqg_weights`]) on top.
pub fn request(settings: &Settings, blade: BladeConfig, base_preset: &str) -> Request {
    let method = match settings.controller {
        ControllerChoice::Off => return Request::None(None),
        _ if blade == BladeConfig::Hollow => {
            return Request::None(Some(
                "the hollow blade has no actuator: running without control".to_owned(),
            ));
        }
        ControllerChoice::VelocityFeedback => return Request::VelocityFeedback,
        ControllerChoice::Mixed => Method::Mixed,
        ControllerChoice::Hinf => Method::Hinf,
        ControllerChoice::Lqg => Method::Lqg,
    };
    let design = settings.design.clamp(1, 3);
    let preset_spec = Scenario::preset(base_preset)
        .ok()
        .and_then(|sc| match sc.controller {
            ControllerSection::Synthesis(s) if s.method != Method::Off => Some(*s),
            _ => None,
        });
    let mut spec = match preset_spec {
        Some(p) => {
            let same = p.method == method && (method == Method::Lqg || p.design == design);
            ControllerSpec {
                method,
                design,
                weights: if same && p.design == design {
                    p.weights
                } else {
                    None
                },
                lqg: if method == Method::Lqg { p.lqg } else { None },
                shipped: if same { p.shipped.clone() } else { None },
                ..p
            }
        }
        None => {
            let mut s = ControllerSpec::new(method);
            s.design = design;
            s
        }
    };
    if spec.shipped.is_none() {
        spec.shipped = shipped_name(base_preset, method, design);
    }
    if method == Method::Lqg {
        // The positive-current switching (5.24-5.29) is the thesis's answer to a magnet run
        // without bias (section 5.6); with a bias current the command is a deviation about it
        // and may be negative, so the LQG runs linear (assumed; the thesis gives no biased
        // switching LQG). The PZT takes both signs of voltage.
        spec.positive_current = zero_bias(settings, blade);
    }
    // Edited weights of this method: designed live, not the shipped design.
    if method == Method::Lqg {
        if let Some(l) = settings.lqg_weights {
            spec.lqg = Some(l);
            spec.shipped = None;
        }
    } else if let Some(w) = settings.weights {
        spec.weights = Some(w);
        spec.shipped = None;
    }
    Request::Synthesis(Box::new(spec))
}

/// Whether the run is an electromagnet without bias current.
fn zero_bias(settings: &Settings, blade: BladeConfig) -> bool {
    matches!(blade, BladeConfig::MrPatch | BladeConfig::MrFilled) && settings.bias_current_a <= 0.0
}

/// Id of a method in file names and the UI (`mixed`, `hinf`, `lqg`).
pub fn method_id(m: Method) -> &'static str {
    match m {
        Method::Mixed => "mixed",
        Method::Hinf => "hinf",
        Method::Lqg => "lqg",
        Method::Off => "off",
    }
}

/// The shipped design for a preset, method and weighting design, if `assets/controllers/`
/// has one: mixed H2/Hinf Designs 1 to 3 (the LMI solver is not built for the web). Riccati
/// Hinf and the switching LQG are designed live in milliseconds, as
/// `sim_core::scenario::design` does (the LQG file is for reference).
pub fn shipped_name(base_preset: &str, method: Method, design: u8) -> Option<String> {
    if method != Method::Mixed {
        return None;
    }
    let name = shipped_mixed_name(base_preset, design);
    let text = shipped_text(&name)?;
    let v: serde_json::Value = serde_json::from_str(text).ok()?;
    (v["design"].as_u64() == Some(u64::from(design))).then_some(name)
}

/// What the UI shows about a finished design.
#[derive(Clone, Debug)]
pub struct DesignInfo {
    /// Method.
    pub method: Method,
    /// Weighting design 1-3 (mixed, Hinf).
    pub design: u8,
    /// The shipped design used (`assets/controllers/<name>.json`), None if designed live.
    pub shipped: Option<String>,
    /// Why a shipped design was not used, if one was asked for.
    pub note: Option<String>,
    /// Synthesis time [ms] (of the original design for a shipped one).
    pub solve_ms: f64,
    /// Guaranteed Hinf bound gamma (NaN when the method gives none).
    pub gamma_bound: f64,
    /// Guaranteed H2 bound (NaN when the method gives none).
    pub h2_bound: f64,
    /// Achieved closed-loop Hinf norm of T_inf on the generalised plant (recomputed).
    pub achieved_hinf: f64,
    /// Achieved closed-loop H2 norm of T_2 on the generalised plant (recomputed).
    pub achieved_h2: f64,
    /// Open-loop resonances of the full-order plant [Hz].
    pub mode_freqs_hz: Vec<f64>,
    /// Reduction of the disturbance-to-displacement peak at each mode [dB] (positive = less).
    pub gain_reduction_db: Vec<f64>,
    /// Continuous controller `u = K y` (for the Bode panel).
    pub continuous: StateSpace,
    /// The design plant (reduced and full-order).
    pub plant: DesignPlant,
    /// The weights of the design (the defaults placed at the modes when not overridden);
    /// None for LQG.
    pub weights: Option<WeightSpec>,
    /// The LQG weights (LQG only).
    pub lqg: Option<LqgSpec>,
    /// LQG with the positive-current switching (5.24-5.29).
    pub positive_current: bool,
    /// Last controlled mode [rad/s] (default numerator frequency of modal weights).
    pub w_last_rad_s: f64,
    /// First neglected mode [rad/s] (default denominator frequency of modal weights).
    pub w_next_rad_s: f64,
}

impl DesignInfo {
    /// Title: "H2/Hinf Design 1", "Hinf (Riccati), weights of Design 2", "Switching LQG".
    pub fn title(&self) -> String {
        match self.method {
            Method::Mixed => crate::settings::design_label(self.design),
            Method::Hinf => format!("Hinf (Riccati), weights of Design {}", self.design),
            Method::Lqg if self.positive_current => {
                "Switching LQG (positive current, no bias)".to_owned()
            }
            Method::Lqg => "LQG (linear about the bias current)".to_owned(),
            Method::Off => "off".to_owned(),
        }
    }

    /// Where it comes from: "shipped design assets/controllers/x.json" or "designed live".
    pub fn source(&self) -> String {
        match &self.shipped {
            Some(n) => format!(
                "shipped design assets/controllers/{n}.json (solved in {} when made)",
                fmt_ms(self.solve_ms)
            ),
            None => format!("designed live in {}", fmt_ms(self.solve_ms)),
        }
    }

    /// One line with the norms and the attenuation of modes 1 and 2.
    pub fn norms(&self) -> String {
        let mut parts = Vec::new();
        if self.gamma_bound.is_finite() {
            parts.push(format!("gamma bound {:.3}", self.gamma_bound));
        }
        if self.achieved_hinf.is_finite() {
            parts.push(format!("achieved ||T_inf|| {:.3}", self.achieved_hinf));
        }
        if self.h2_bound.is_finite() {
            parts.push(format!("H2 bound {:.3}", self.h2_bound));
        }
        if self.achieved_h2.is_finite() {
            parts.push(format!("achieved ||T_2|| {:.3}", self.achieved_h2));
        }
        for (i, (f, r)) in self
            .mode_freqs_hz
            .iter()
            .zip(&self.gain_reduction_db)
            .take(3)
            .enumerate()
        {
            parts.push(format!("mode {} ({f:.1} Hz) {:+.1} dB", i + 1, -r));
        }
        parts.join(", ")
    }
}

fn fmt_ms(ms: f64) -> String {
    if ms < 10.0 {
        format!("{ms:.2} ms")
    } else if ms < 10_000.0 {
        format!("{ms:.0} ms")
    } else {
        format!("{:.1} s", ms / 1e3)
    }
}

#[derive(Debug)]
enum Runtime {
    Lti(Box<StateSpace>),
    Lqg(Box<SwitchingLqg>),
}

/// A finished, checked design: the run-time controller's data and its [`DesignInfo`].
#[derive(Debug)]
pub struct Made {
    /// What the UI shows.
    pub info: DesignInfo,
    runtime: Runtime,
}

impl Made {
    /// A fresh run-time controller (zero state).
    pub fn controller(&self) -> Result<Box<dyn Controller>, String> {
        match &self.runtime {
            Runtime::Lti(k) => LtiController::new((**k).clone())
                .map(|c| Box::new(c) as Box<dyn Controller>)
                .map_err(|e| e.to_string()),
            Runtime::Lqg(l) => Ok(Box::new((**l).clone())),
        }
    }
}

/// Result of a design: the design or a readable error.
pub type DesignResult = Result<Arc<Made>, String>;

/// A design that is done or still running on a worker thread.
#[derive(Clone, Debug)]
pub enum Job {
    /// Done (or failed).
    Ready(DesignResult),
    /// Running; the slot is filled when done.
    Pending(Arc<OnceLock<DesignResult>>),
}

impl Job {
    /// The result, once there is one.
    pub fn poll(&self) -> Option<DesignResult> {
        match self {
            Job::Ready(r) => Some(r.clone()),
            Job::Pending(slot) => slot.get().cloned(),
        }
    }
}

fn cache() -> &'static Mutex<HashMap<String, DesignResult>> {
    static C: OnceLock<Mutex<HashMap<String, DesignResult>>> = OnceLock::new();
    C.get_or_init(|| Mutex::new(HashMap::new()))
}

type Slots = HashMap<String, Arc<OnceLock<DesignResult>>>;
fn in_flight() -> &'static Mutex<Slots> {
    static F: OnceLock<Mutex<Slots>> = OnceLock::new();
    F.get_or_init(|| Mutex::new(HashMap::new()))
}

fn key(sc: &Scenario, spec: &ControllerSpec, control_dt_s: f64) -> String {
    format!(
        "{}|{}|{control_dt_s}",
        serde_json::to_string(&plant_spec(sc, spec)).unwrap_or_default(),
        serde_json::to_string(spec).unwrap_or_default()
    )
}

/// Whether a design of `spec` runs on a worker thread (natively, the mixed LMI).
pub fn runs_on_thread(spec: &ControllerSpec) -> bool {
    cfg!(not(target_arch = "wasm32")) && spec.method == Method::Mixed
}

/// Starts the design of `spec` on the scenario's plant: cached or fast designs are
/// [`Job::Ready`] at once; natively the mixed LMI runs on a worker thread ([`Job::Pending`]).
/// A design already running for the same key is joined, not started again.
pub fn start(sc: &Scenario, spec: &ControllerSpec, control_dt_s: f64) -> Job {
    let k = key(sc, spec, control_dt_s);
    if let Ok(c) = cache().lock()
        && let Some(r) = c.get(&k)
    {
        return Job::Ready(r.clone());
    }
    if !runs_on_thread(spec) {
        let r = design(sc, spec, control_dt_s);
        if let Ok(mut c) = cache().lock() {
            c.insert(k, r.clone());
        }
        return Job::Ready(r);
    }
    let Ok(mut flying) = in_flight().lock() else {
        return Job::Ready(Err("design: internal lock poisoned".into()));
    };
    if let Some(slot) = flying.get(&k) {
        return Job::Pending(slot.clone());
    }
    let slot = Arc::new(OnceLock::new());
    flying.insert(k.clone(), slot.clone());
    drop(flying);
    let (sc, spec, out) = (sc.clone(), spec.clone(), slot.clone());
    let spawned = std::thread::Builder::new()
        .name("bladesim-design".into())
        .spawn(move || {
            let r = design(&sc, &spec, control_dt_s);
            if let Ok(mut c) = cache().lock() {
                c.insert(k.clone(), r.clone());
            }
            let _ = out.set(r);
            if let Ok(mut f) = in_flight().lock() {
                f.remove(&k);
            }
        });
    if let Err(e) = spawned {
        return Job::Ready(Err(format!("design: could not start a worker thread: {e}")));
    }
    Job::Pending(slot)
}

/// Lightly damped natural frequencies [rad/s] of `a`, ascending.
fn natural_freqs(a: &DMatrix<f64>) -> Vec<f64> {
    let mut w: Vec<f64> = eigenvalues(a)
        .iter()
        .filter(|l| l.im > 0.0)
        .map(|l| l.norm())
        .collect();
    w.sort_by(f64::total_cmp);
    w
}

/// (first, last) controlled mode and the first neglected mode [rad/s], as the synthesis
/// places its default weights (`synthesis::design::generalized_for`).
pub fn weight_frequencies(plant: &DesignPlant) -> Option<(f64, f64, f64)> {
    let wr = natural_freqs(&plant.reduced.a);
    let wf = natural_freqs(&plant.full.a);
    let (first, last) = (*wr.first()?, *wr.last()?);
    let next = wf
        .iter()
        .copied()
        .find(|w| *w > 1.2 * last)
        .unwrap_or(3.0 * last);
    Some((first, last, next))
}

/// The design plant of a scenario for `spec` (reduced and full-order models).
pub fn design_plant(sc: &Scenario, spec: &ControllerSpec) -> Result<DesignPlant, String> {
    DesignPlant::from_plant_spec(&plant_spec(sc, spec))
        .map_err(|e| format!("design plant of `{}`: {e}", sc.name))
}

/// Designs (or loads the shipped design of) `spec` on the scenario's plant, synchronously.
pub fn design(sc: &Scenario, spec: &ControllerSpec, control_dt_s: f64) -> DesignResult {
    let what = format!("{} design", method_id(spec.method));
    let err = |e: String| format!("{what} failed: {e}");
    spec.validate().map_err(|e| err(e.to_string()))?;
    let plant = design_plant(sc, spec).map_err(err)?;
    let (_, w_last, w_next) = weight_frequencies(&plant)
        .ok_or_else(|| err("the reduced plant has no lightly damped mode".into()))?;
    let weights = (spec.method != Method::Lqg).then(|| {
        spec.weights.unwrap_or_else(|| {
            let (first, _, _) = weight_frequencies(&plant).unwrap_or_default();
            default_weights(spec.design, first, w_last, w_next)
        })
    });
    let lqg = (spec.method == Method::Lqg).then(|| spec.lqg.unwrap_or(DEFAULT_LQG));
    let mut note = None;
    if let Some(name) = &spec.shipped {
        match shipped(name, &plant, control_dt_s) {
            Ok((info, disc)) => {
                let made = Made {
                    info: DesignInfo {
                        design: spec.design,
                        plant,
                        weights,
                        lqg,
                        w_last_rad_s: w_last,
                        w_next_rad_s: w_next,
                        ..info
                    },
                    runtime: Runtime::Lti(Box::new(disc)),
                };
                return Ok(Arc::new(made));
            }
            Err(e) if cfg!(target_arch = "wasm32") && spec.method == Method::Mixed => {
                return Err(err(format!(
                    "{e}; the LMI solver for a live mixed design is not built for the web: \
                     choose Hinf (Riccati) or Switching LQG"
                )));
            }
            Err(e) => note = Some(format!("{e}: designed live instead")),
        }
    } else if cfg!(target_arch = "wasm32") && spec.method == Method::Mixed {
        return Err(err(
            "no shipped mixed H2/Hinf design for this blade and weighting design (or the \
             weights were edited), and the LMI solver is not built for the web: choose Hinf \
             (Riccati) or Switching LQG"
                .into(),
        ));
    }
    let mut spec = spec.clone();
    spec.sample_rate_hz = 1.0 / control_dt_s;
    let with_note = |e: String| match &note {
        Some(n) => err(format!("{e} ({n})")),
        None => err(e),
    };
    let d = live_design(&plant, &spec).map_err(with_note)?;
    if !d.closed_loop_stable {
        return Err(with_note(
            "the design does not stabilise the full-order plant (unstable closed loop)".into(),
        ));
    }
    // Switching LQG on a magnet without bias: square-law output, as sim_core::scenario::design
    // does (SwitchingLqg::with_square_law at the design current).
    let no_bias = matches!(
        &sc.actuator,
        ActuatorSection::Electromagnet { bias_current_a, .. } if *bias_current_a <= 0.0
    );
    let runtime = match &d.lqg {
        Some(l) if no_bias => {
            Runtime::Lqg(Box::new(l.clone().with_square_law(LQG_DESIGN_CURRENT_A)))
        }
        Some(l) => Runtime::Lqg(Box::new(l.clone())),
        None => Runtime::Lti(Box::new(d.discrete.clone())),
    };
    Ok(Arc::new(Made {
        info: DesignInfo {
            method: spec.method,
            design: spec.design,
            shipped: None,
            note,
            solve_ms: d.solve_ms,
            gamma_bound: d.gamma_bound,
            h2_bound: d.h2_bound,
            achieved_hinf: d.achieved_hinf,
            achieved_h2: d.achieved_h2,
            mode_freqs_hz: d.mode_freqs_hz.clone(),
            gain_reduction_db: d.gain_reduction_db.clone(),
            continuous: d.continuous.clone(),
            plant,
            weights,
            lqg,
            positive_current: spec.method == Method::Lqg && spec.positive_current,
            w_last_rad_s: w_last,
            w_next_rad_s: w_next,
        },
        runtime,
    }))
}

/// A live design. Natively `synthesis::design_controller`. On wasm32 that function panics
/// (it times itself with `std::time::Instant`, which wasm32 lacks; reported to synth), so the
/// web designs the LQG with `synthesis::lqg::lqg_design` and checks it here (continuous
/// closed loop with the full-order plant, per-mode reduction), and has no live Hinf.
fn live_design(
    plant: &DesignPlant,
    spec: &ControllerSpec,
) -> Result<sim_core::control::synthesis::Design, String> {
    #[cfg(not(target_arch = "wasm32"))]
    {
        design_controller(plant, spec).map_err(|e| e.to_string())
    }
    #[cfg(target_arch = "wasm32")]
    {
        let _ = design_controller;
        if spec.method != Method::Lqg {
            return Err(
                "live Hinf/mixed designs are not available in the web build yet \
                 (sim-core's design_controller uses std::time, which panics on wasm32): \
                 choose Switching LQG or a shipped H2/Hinf Design 1"
                    .into(),
            );
        }
        let t0 = web_time::Instant::now();
        let l = sim_core::control::synthesis::lqg::lqg_design(plant, spec)
            .map_err(|e| e.to_string())?;
        let k = l.continuous_equivalent().map_err(|e| e.to_string())?;
        let stable = stabilises(&plant.full, &k);
        let (mode_freqs_hz, gain_reduction_db) =
            sim_core::control::synthesis::design::gain_reduction(&plant.full, &k)
                .map_err(|e| e.to_string())?;
        let discrete = sim_core::control::synthesis::linalg::tustin(&k, 1.0 / spec.sample_rate_hz)
            .map_err(|e| e.to_string())?;
        Ok(sim_core::control::synthesis::Design {
            method: Method::Lqg,
            continuous: k,
            discrete,
            gamma_bound: f64::NAN,
            h2_bound: f64::NAN,
            achieved_hinf: f64::NAN,
            achieved_h2: f64::NAN,
            objective: f64::NAN,
            closed_loop_stable: stable,
            discrete_spectral_radius: f64::NAN,
            mode_freqs_hz,
            gain_reduction_db,
            solve_ms: t0.elapsed().as_secs_f64() * 1e3,
            generalized: None,
            lqg: Some(l),
        })
    }
}

/// Loads a shipped design and checks it on `plant` (sample rate, full-order stability).
fn shipped(
    name: &str,
    plant: &DesignPlant,
    control_dt_s: f64,
) -> Result<(DesignInfo, StateSpace), String> {
    let text = shipped_text(name)
        .ok_or_else(|| format!("`{name}` is not a design in assets/controllers/"))?;
    let v: serde_json::Value =
        serde_json::from_str(text).map_err(|e| format!("shipped `{name}`: {e}"))?;
    let cont = serde_json::from_value::<SysJson>(v["controller"].clone())
        .map_err(|e| format!("shipped `{name}`: controller: {e}"))?
        .to_state_space()
        .map_err(|e| format!("shipped `{name}`: controller: {e}"))?;
    let disc = shipped_controller(text).map_err(|e| format!("shipped `{name}`: {e}"))?;
    if !disc
        .dt
        .is_some_and(|dt| (dt / control_dt_s - 1.0).abs() < 1e-9)
    {
        return Err(format!(
            "shipped design `{name}` has another sample rate than the run ({} Hz)",
            1.0 / control_dt_s
        ));
    }
    if !stabilises(&plant.full, &cont) {
        return Err(format!(
            "shipped design `{name}` does not stabilise this run's full-order plant (it was \
             made on another plant)"
        ));
    }
    let num = |k: &str| v[k].as_f64().unwrap_or(f64::NAN);
    let list = |k: &str| -> Vec<f64> {
        v[k].as_array()
            .map(|a| a.iter().filter_map(serde_json::Value::as_f64).collect())
            .unwrap_or_default()
    };
    let method = match v["method"].as_str() {
        Some("mixed") => Method::Mixed,
        Some("lqg") => Method::Lqg,
        _ => Method::Hinf,
    };
    Ok((
        DesignInfo {
            method,
            design: v["design"].as_u64().unwrap_or(1) as u8,
            shipped: Some(name.to_owned()),
            note: None,
            solve_ms: num("solve_ms"),
            gamma_bound: num("gamma_bound"),
            h2_bound: num("h2_bound"),
            achieved_hinf: num("achieved_hinf"),
            achieved_h2: num("achieved_h2"),
            mode_freqs_hz: list("mode_freqs_hz"),
            gain_reduction_db: list("gain_reduction_db"),
            continuous: cont,
            plant: plant.clone(),
            weights: None,
            lqg: None,
            positive_current: false,
            w_last_rad_s: f64::NAN,
            w_next_rad_s: f64::NAN,
        },
        disc,
    ))
}

/// Open- and closed-loop frequency responses for the Bode panel.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct BodeData {
    /// Frequencies [Hz] (log spaced).
    pub freq_hz: Vec<f64>,
    /// Open-loop magnitude, disturbance force to measured displacement [dB re 1 m/N].
    pub open_mag_db: Vec<f64>,
    /// Open-loop phase [deg].
    pub open_phase_deg: Vec<f64>,
    /// Closed-loop magnitude [dB] (empty without a thesis controller).
    pub closed_mag_db: Vec<f64>,
    /// Closed-loop phase [deg].
    pub closed_phase_deg: Vec<f64>,
    /// Natural frequencies of the full-order plant [Hz].
    pub modes_hz: Vec<f64>,
    /// Multiplicative uncertainty |Delta_m| = |(G_full - G_red) / G_red| (4.7) on the
    /// command-to-measurement channel [dB].
    pub delta_m_db: Vec<f64>,
    /// |W1| [dB] of the design's weights (empty for LQG).
    pub w1_db: Vec<f64>,
    /// What the closed loop is made with.
    pub controller_source: String,
}

fn db(x: f64) -> f64 {
    20.0 * x.max(1e-300).log10()
}

fn unwrap_deg(prev: &mut Option<f64>, z: Complex<f64>) -> f64 {
    let mut ph = z.im.atan2(z.re).to_degrees();
    if let Some(p) = *prev {
        while ph - p > 180.0 {
            ph -= 360.0;
        }
        while ph - p < -180.0 {
            ph += 360.0;
        }
    }
    *prev = Some(ph);
    ph
}

/// Points of the Bode grid.
pub const BODE_POINTS: usize = 400;

/// Frequency responses on the full-order plant `plant.full` (inputs `[u, d]`, output the
/// measured displacement y): open loop `G_d`, closed loop `G_d / (1 - G_u K)` with the
/// continuous controller `u = K y` when given, Delta_m between the full and reduced models,
/// |W1| when weights are given. 1 Hz to 1 kHz.
pub fn bode(
    plant: &DesignPlant,
    controller: Option<&StateSpace>,
    w1: Option<&StateSpace>,
    controller_source: String,
) -> BodeData {
    let (f0, f1) = (1.0f64, 1000.0f64);
    let freq_hz: Vec<f64> = (0..BODE_POINTS)
        .map(|i| f0 * (f1 / f0).powf(i as f64 / (BODE_POINTS - 1) as f64))
        .collect();
    let mut d = BodeData {
        modes_hz: natural_freqs(&plant.full.a)
            .iter()
            .map(|w| w / std::f64::consts::TAU)
            .filter(|f| *f <= f1)
            .collect(),
        controller_source,
        ..BodeData::default()
    };
    let (mut po, mut pc) = (None, None);
    for f in &freq_hz {
        let w = f * std::f64::consts::TAU;
        let g = freqresp(&plant.full, w);
        let (gu, gd) = (g[(0, 0)], g[(0, 1)]);
        d.open_mag_db.push(db(gd.norm()));
        d.open_phase_deg.push(unwrap_deg(&mut po, gd));
        if let Some(k) = controller {
            let kk = freqresp(k, w)[(0, 0)];
            let cl = gd / (Complex::new(1.0, 0.0) - gu * kk);
            d.closed_mag_db.push(db(cl.norm()));
            d.closed_phase_deg.push(unwrap_deg(&mut pc, cl));
        }
        let gr = freqresp(&plant.reduced, w)[(0, 0)];
        d.delta_m_db.push(db(((gu - gr) / gr).norm()));
        if let Some(w1) = w1 {
            d.w1_db.push(db(freqresp(w1, w)[(0, 0)].norm()));
        }
    }
    d.freq_hz = freq_hz;
    d
}

/// The Bode data of a design (closed loop, W1 of its weights).
pub fn bode_of(made: &Made) -> BodeData {
    let i = &made.info;
    let w1 = i
        .weights
        .and_then(|w| weight_ss(&w.w1, i.w_last_rad_s, i.w_next_rad_s).ok());
    bode(
        &i.plant,
        Some(&i.continuous),
        w1.as_ref(),
        format!("{}, {}", i.title(), i.source()),
    )
}

/// The Bode data without a thesis controller: open loop, Delta_m and the default W1 of the
/// settings' weighting design on the scenario's plant.
pub fn bode_open(sc: &Scenario, design: u8, why: &str) -> Result<BodeData, String> {
    let mut spec = ControllerSpec::new(Method::Hinf);
    spec.design = design.clamp(1, 3);
    let plant = design_plant(sc, &spec)?;
    let w1 = weight_frequencies(&plant)
        .and_then(|(a, b, c)| weight_ss(&default_weights(spec.design, a, b, c).w1, b, c).ok());
    Ok(bode(&plant, None, w1.as_ref(), why.to_owned()))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::engine::{base_preset, scenario};

    fn spec_for(settings: &Settings, blade: BladeConfig) -> ControllerSpec {
        match request(settings, blade, base_preset(blade)) {
            Request::Synthesis(s) => *s,
            other => panic!("not a synthesis request: {other:?}"),
        }
    }

    fn settings(blade: BladeConfig, controller: ControllerChoice) -> Settings {
        Settings {
            blade,
            controller,
            ..Settings::default()
        }
    }

    #[test]
    fn lqg_design_lowers_the_closed_loop_at_mode_1() {
        let s = settings(BladeConfig::MrPatch, ControllerChoice::Lqg);
        let sc = scenario(&s, s.blade).unwrap();
        let spec = spec_for(&s, s.blade);
        let m = design(&sc, &spec, 1.0 / 2000.0).unwrap();
        assert_eq!(m.info.method, Method::Lqg);
        assert!(
            m.info.shipped.is_none(),
            "the switching LQG is designed live"
        );
        assert!(
            m.info.gain_reduction_db[0] > 10.0,
            "{:?}",
            m.info.gain_reduction_db
        );
        let b = bode_of(&m);
        assert_eq!(b.closed_mag_db.len(), b.freq_hz.len());
        assert!(b.w1_db.is_empty(), "LQG has no W1");
        // At the first resonance of the full-order plant the closed loop is far lower.
        let f1 = b.modes_hz[0];
        let i = b.freq_hz.iter().position(|f| *f >= f1).unwrap();
        let (ol, cl) = (
            b.open_mag_db[i - 1..=i]
                .iter()
                .copied()
                .fold(f64::MIN, f64::max),
            b.closed_mag_db[i - 1..=i]
                .iter()
                .copied()
                .fold(f64::MIN, f64::max),
        );
        assert!(
            cl < ol - 10.0,
            "mode 1 at {f1} Hz: open {ol} dB, closed {cl} dB"
        );
        // The run-time controller is built fresh each time.
        let mut c = m.controller().unwrap();
        assert!(c.step(1e-3).is_finite());
    }

    #[test]
    fn open_loop_bode_has_delta_m_and_w1() {
        let s = settings(BladeConfig::MrPatch, ControllerChoice::Off);
        let sc = scenario(&s, s.blade).unwrap();
        let b = bode_open(&sc, 1, "off").unwrap();
        assert!(b.closed_mag_db.is_empty());
        assert_eq!(b.w1_db.len(), b.freq_hz.len());
        assert!(b.modes_hz.len() >= 3, "{:?}", b.modes_hz);
        // Delta_m (4.7): small where the 2-mode model is good (1 Hz), large at mode 3,
        // which the reduced model leaves out.
        let at = |f: f64| b.freq_hz.iter().position(|x| *x >= f).unwrap();
        let i3 = at(b.modes_hz[2]);
        let peak3 = b.delta_m_db[i3 - 2..(i3 + 2).min(b.freq_hz.len())]
            .iter()
            .copied()
            .fold(f64::MIN, f64::max);
        assert!(
            b.delta_m_db[0] < -10.0,
            "Delta_m at 1 Hz {} dB",
            b.delta_m_db[0]
        );
        assert!(peak3 > 0.0, "Delta_m near mode 3 {peak3} dB");
        assert!(b.open_mag_db.iter().all(|v| v.is_finite()));
    }

    #[test]
    fn designs_are_cached_and_failures_are_errors() {
        let s = settings(BladeConfig::PztPatch, ControllerChoice::Lqg);
        let sc = scenario(&s, s.blade).unwrap();
        let spec = spec_for(&s, s.blade);
        let (Job::Ready(Ok(a)), Job::Ready(Ok(b))) = (
            start(&sc, &spec, 1.0 / 2000.0),
            start(&sc, &spec, 1.0 / 2000.0),
        ) else {
            panic!("LQG designs at once");
        };
        assert!(Arc::ptr_eq(&a, &b), "second request from the cache");
        // Bad weights: an error naming the field, not a silent no-control.
        let o = Settings {
            lqg_weights: Some(LqgSpec {
                measurement_noise: 0.0,
                ..DEFAULT_LQG
            }),
            ..s.clone()
        };
        let Request::Synthesis(bad) = request(&o, s.blade, base_preset(s.blade)) else {
            panic!("synthesis request");
        };
        assert!(
            bad.shipped.is_none(),
            "edited weights never use a shipped design"
        );
        let e = design(&sc, &bad, 1.0 / 2000.0).unwrap_err();
        assert!(e.contains("measurement_noise"), "{e}");
    }

    #[test]
    fn every_blade_and_weighting_design_of_mixed_has_a_shipped_design() {
        // The web build has no LMI solver: each (blade, Design 1-3) must find its file and
        // run it (the shipped design passes the check on the app's plant, no live LMI).
        for blade in [
            BladeConfig::MrPatch,
            BladeConfig::PztPatch,
            BladeConfig::MrFilled,
        ] {
            for weighting in 1..=3u8 {
                let s = Settings {
                    design: weighting,
                    ..settings(blade, ControllerChoice::Mixed)
                };
                let spec = spec_for(&s, blade);
                let name = spec.shipped.clone().unwrap_or_default();
                assert_eq!(
                    name,
                    shipped_mixed_name(base_preset(blade), weighting),
                    "{blade:?} design {weighting}"
                );
                let sc = scenario(&s, blade).unwrap();
                let m = design(&sc, &spec, 1.0 / 2000.0)
                    .unwrap_or_else(|e| panic!("{blade:?} design {weighting}: {e}"));
                assert_eq!(m.info.shipped.as_deref(), Some(name.as_str()));
                assert_eq!(m.info.design, weighting);
                assert!(
                    m.info.gain_reduction_db[0] > 20.0,
                    "{:?}",
                    m.info.gain_reduction_db
                );
                // Edited weights: no shipped design (designed live, natively on a worker).
                let edited = Settings {
                    weights: m.info.weights,
                    ..s
                };
                assert_eq!(spec_for(&edited, blade).shipped, None);
            }
        }
    }

    #[test]
    fn mixed_design_runs_on_a_worker_thread_natively() {
        let s = settings(BladeConfig::MrPatch, ControllerChoice::Mixed);
        let sc = scenario(&s, s.blade).unwrap();
        let mut spec = spec_for(&s, s.blade);
        // An invalid back-off fails at once inside the worker: tests the thread path
        // without a seconds-long LMI.
        spec.backoff = 2.0;
        spec.shipped = None;
        let job = start(&sc, &spec, 1.0 / 2000.0);
        assert!(matches!(job, Job::Pending(_)), "{job:?}");
        let t = std::time::Instant::now();
        let r = loop {
            if let Some(r) = job.poll() {
                break r;
            }
            assert!(t.elapsed().as_secs() < 60, "worker never finished");
            std::thread::sleep(std::time::Duration::from_millis(5));
        };
        let e = r.unwrap_err();
        assert!(e.contains("backoff"), "{e}");
        // Now cached: ready at once.
        assert!(matches!(
            start(&sc, &spec, 1.0 / 2000.0),
            Job::Ready(Err(_))
        ));
    }
}
