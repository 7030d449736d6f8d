//! The design service: a scenario (plant, controller section, rates) to a checked run-time
//! controller and what a user is shown about it. The CLI (`design`, `bode`, `simulate`,
//! `reproduce`), the engine's scenarios and the app all get their controllers here, so they
//! run the same closed loop.
//!
//! - The design plant is the linearisation of the scenario's [`PlantModel`], the model the
//!   engine steps ([`DesignPlant::of_model`]).
//! - `off`: no controller. `velocity-feedback`, `hinf`, `lqg`: designed now (milliseconds).
//!   `custom`: the user's controller, checked now (docs/model.md §6).
//!   `mixed`: the shipped design the spec names (`assets/controllers/`) when it passes the
//!   checks on this plant, else the LMI (seconds; the page's build has no solver and hands
//!   the LMI to its design worker, [`SynthesisError::SolveElsewhere`]).
//! - Every controller passes [`check_loop`] (continuous and discrete closed-loop stability on
//!   the full-order plant; a custom one without the reduced plant) before it runs; a failure
//!   is an error, never run.
//! - The command limits and estimators of the run are part of the design: the driver's
//!   coil-current range, and for the switching LQG the square-law
//!   output with its gap estimate.
//! - One cache per process, keyed by the design plant, the controller section and the rate:
//!   a rebuilt run (new air speed, new seed) never designs again; failures are cached too.

use std::collections::HashMap;
use std::sync::{Arc, Mutex, OnceLock};

use super::shipped::{ShippedDesign, ShippedError};
use super::{DesignError, Scenario};
use crate::lti::{Controller, LimitedController, LtiController, StateSpace};
use crate::plant::{DesignPlant, PlantModel, PlantSpec, SQUARE_LAW_DESIGN_CURRENT_A};
use crate::synthesis::{
    ControllerSpec, CustomSystem, DeltaMCheck, DesignMethod, GeneralizedPlant, LoopResponse,
    LqgSpec, SwitchingLqg, SynthesisError, WeightFrequencies, WeightSpec, check_loop,
    delta_m_cover, design_controller, loop_response, resolved_weights, weights_state_space,
};

/// Where a design came from.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum DesignSource {
    /// A shipped design of `assets/controllers/`, checked on the scenario's plant.
    Shipped(String),
    /// Designed in this process.
    Live,
}

impl DesignSource {
    /// `shipped` or `live` (the app's `state().controller_source`).
    pub fn id(&self) -> &'static str {
        match self {
            Self::Shipped(_) => "shipped",
            Self::Live => "live",
        }
    }
}

#[derive(Debug, Clone)]
enum Runtime {
    /// A discrete LTI controller, its command clamped to `[min, max]`.
    Lti(Box<StateSpace>, f64, f64),
    /// The switching LQG (its own limits and estimators).
    Lqg(Box<SwitchingLqg>),
}

/// A checked controller of a scenario and what the UI and the CLI show about it.
#[derive(Debug, Clone)]
pub struct ControllerDesign {
    /// How it was made.
    pub method: DesignMethod,
    /// Weighting design 1 to 3 (mixed and Hinf).
    pub design: u8,
    /// Shipped or designed now.
    pub source: DesignSource,
    /// Why a shipped design was asked for and not used.
    pub note: Option<String>,
    /// Synthesis time, ms (of the original synthesis for a shipped design).
    pub solve_ms: f64,
    /// Guaranteed Hinf bound (NaN when the method gives none).
    pub gamma_bound: f64,
    /// Guaranteed H2 bound (NaN when the method gives none).
    pub h2_bound: f64,
    /// Achieved closed-loop Hinf norm of `T_inf` on the generalised plant (NaN when none).
    pub achieved_hinf: f64,
    /// Achieved closed-loop H2 norm of `T_2` on the generalised plant (NaN when none).
    pub achieved_h2: f64,
    /// `alpha ||T_inf||^2 + beta ||T_2||^2` (4.2) (NaN when none).
    pub objective: f64,
    /// Spectral radius of the discrete closed loop on the full-order plant.
    pub discrete_spectral_radius: f64,
    /// Open-loop resonances of the full-order plant, Hz.
    pub mode_freqs_hz: Vec<f64>,
    /// Reduction of the disturbance-to-displacement peak at each mode, dB (positive = less).
    pub gain_reduction_db: Vec<f64>,
    /// Continuous controller `u = K y` (analysis, Bode).
    pub continuous: StateSpace,
    /// The discrete controller at the run's rate (for the switching LQG: its linear part).
    pub discrete: StateSpace,
    /// The design plant (reduced and full-order linearisations of the run's model).
    pub plant: DesignPlant,
    /// The weights used (the defaults placed at the modes unless edited); mixed and Hinf.
    pub weights: Option<WeightSpec>,
    /// Where the weights sit (mixed and Hinf).
    pub weight_frequencies: Option<WeightFrequencies>,
    /// The weights as state space on the design plant, `[w1, w2, we]`
    /// (`synthesis::weights_state_space`; mixed and Hinf).
    pub weight_systems: Option<[StateSpace; 3]>,
    /// The LQG weights used (LQG only).
    pub lqg: Option<LqgSpec>,
    /// LQG with the positive-current switching (5.24 to 5.29).
    pub positive_current: bool,
    /// Limits on the command, A about the bias or V (what the run clamps it to).
    pub command_limits: (f64, f64),
    /// The generalised plant of a live mixed or Hinf design (for `--export-generalized`).
    pub generalized: Option<GeneralizedPlant>,
    runtime: Runtime,
}

impl ControllerDesign {
    /// A fresh run-time controller (zero state) with the run's limits and estimators.
    pub fn controller(&self) -> Result<Box<dyn Controller>, DesignError> {
        Ok(match &self.runtime {
            Runtime::Lti(k, min, max) => {
                let c = LtiController::new((**k).clone()).map_err(|e| DesignError::Synthesis {
                    method: self.method.id(),
                    error: e.into(),
                    note: String::new(),
                })?;
                Box::new(LimitedController::new(Box::new(c), *min, *max))
            }
            Runtime::Lqg(l) => Box::new((**l).clone()),
        })
    }

    /// The frequency responses of the closed loop (Bode, Delta_m, |W1|) at `freqs_hz`.
    pub fn loop_response(&self, freqs_hz: &[f64]) -> Result<LoopResponse, SynthesisError> {
        loop_response(
            &self.plant,
            Some(&self.continuous),
            self.robust_weight(),
            freqs_hz,
        )
    }

    /// The robust-stability weight ([`WeightSpec::robust_index`]) as state space.
    fn robust_weight(&self) -> Option<&StateSpace> {
        let w = self.weight_systems.as_ref()?;
        Some(&w[WeightSpec::robust_index(self.design)])
    }

    /// The weights as state space (`w1`, `w2`, `we`; mixed and Hinf designs), in the form of
    /// `bladesim lti`'s SYS.json.
    pub fn weights_state_space(&self) -> Option<&[StateSpace; 3]> {
        self.weight_systems.as_ref()
    }

    /// (4.8) for the design's robust-stability weight ([`WeightSpec::robust_weight`]) over the
    /// design band and the full-order model's band; `None` without weights.
    pub fn delta_m_cover(&self) -> Result<Option<DeltaMCheck>, SynthesisError> {
        self.robust_weight()
            .map(|w| delta_m_cover(&self.plant, w))
            .transpose()
    }

    /// The small-gain certificate `max |Delta_m T|` of this loop
    /// ([`crate::synthesis::small_gain_margin`]): below 1, robustly stable against the
    /// neglected modes.
    pub fn small_gain_margin(&self) -> Result<f64, SynthesisError> {
        crate::synthesis::small_gain_margin(&self.plant, &self.continuous)
    }

    /// This design (made on another plant) checked and evaluated on `model`'s plant: the
    /// checks of [`check_loop`] and the per-mode reduction there; the run-time controller is
    /// unchanged.
    pub fn evaluated_on(self, model: &PlantModel) -> Result<Self, DesignError> {
        let method = self.method.id();
        let plant = DesignPlant::of_model(model).map_err(|e| DesignError::Plant {
            method,
            message: e.to_string(),
        })?;
        let check = check_loop(&plant, &self.continuous, &self.discrete).map_err(|e| {
            DesignError::Synthesis {
                method,
                error: e,
                note: " (the nominal design on this perturbed plant)".into(),
            }
        })?;
        Ok(Self {
            discrete_spectral_radius: check.discrete_spectral_radius,
            mode_freqs_hz: check.mode_freqs_hz,
            gain_reduction_db: check.gain_reduction_db,
            plant,
            ..self
        })
    }
}

/// The open-loop responses of a scenario's plant (no controller) with `|W1|` of the default
/// weights of weighting design `design` where such a design exists: a blade without an
/// actuator, or a plant whose Delta_m is unbounded, gets the open loop alone.
pub fn open_loop_response(
    sc: &Scenario,
    design: u8,
    freqs_hz: &[f64],
) -> Result<LoopResponse, super::ScenarioError> {
    let plant = design_plant(sc)?;
    let mut spec = ControllerSpec::new(DesignMethod::Mixed);
    spec.design = design.clamp(1, 3);
    let w1 = (sc.actuator_kind() != crate::actuator::ActuatorKind::None)
        .then(|| resolved_weights(&plant, &spec).ok())
        .flatten()
        .and_then(|(w, f)| weights_state_space(&plant, &w, &f).ok())
        .map(|w| w[WeightSpec::robust_index(spec.design)].clone());
    match loop_response(&plant, None, w1.as_ref(), freqs_hz) {
        Ok(r) => Ok(r),
        Err(_) if w1.is_some() => Ok(loop_response(&plant, None, None, freqs_hz)
            .map_err(|e| synthesis_error(&spec, e, None))?),
        Err(e) => Err(synthesis_error(&spec, e, None).into()),
    }
}

/// The design plant of a scenario: the reduced and full-order linearisations of its model.
pub fn design_plant(sc: &Scenario) -> Result<DesignPlant, super::ScenarioError> {
    let model = sc.plant_model()?;
    DesignPlant::of_model(&model).map_err(|e| {
        DesignError::Plant {
            method: sc.controller.method.id(),
            message: e.to_string(),
        }
        .into()
    })
}

fn synthesis_error(spec: &ControllerSpec, e: SynthesisError, note: Option<&str>) -> DesignError {
    DesignError::Synthesis {
        method: spec.method.id(),
        error: e,
        note: note.map_or(String::new(), |n| format!(" ({n})")),
    }
}

type Cached = Result<Arc<ControllerDesign>, DesignError>;

fn cache() -> &'static Mutex<HashMap<String, Cached>> {
    static C: OnceLock<Mutex<HashMap<String, Cached>>> = OnceLock::new();
    C.get_or_init(|| Mutex::new(HashMap::new()))
}

/// The cache key: the plant (without what does not change the design plant: the sensor's
/// noise and seed), the controller section and the rate.
fn key(pspec: &PlantSpec, spec: &ControllerSpec) -> String {
    let mut p = pspec.clone();
    p.sensor.noise_rms_m = 0.0;
    p.sensor.seed = 0;
    format!(
        "{}|{}",
        serde_json::to_string(&p).unwrap_or_default(),
        serde_json::to_string(spec).unwrap_or_default()
    )
}

/// The scenario's controller design (`None` when its controller section says off), from the
/// cache when this process made it before.
pub fn design(sc: &Scenario) -> Result<Option<Arc<ControllerDesign>>, super::ScenarioError> {
    Ok(design_if_fast(sc, true)?.flatten())
}

/// [`design`] when it is fast: cached, not a mixed LMI, or a shipped design that passes the
/// checks; `Ok(None)` when it would run a long synthesis (the app runs that on a worker
/// thread with [`design`]). With `live = true` it always designs.
pub fn design_if_fast(
    sc: &Scenario,
    live: bool,
) -> Result<Option<Option<Arc<ControllerDesign>>>, super::ScenarioError> {
    if sc.controller.method == DesignMethod::Off {
        return Ok(Some(None));
    }
    let model = sc.plant_model()?;
    let k = key(&model.spec, &sc.controller);
    if let Some(r) = cache().lock().ok().and_then(|c| c.get(&k).cloned()) {
        return Ok(Some(Some(r?)));
    }
    let live = live || sc.controller.method != DesignMethod::Mixed;
    let r = match &sc.controller.designed_on {
        None => make(&model, &sc.controller, live),
        Some(p) => {
            // The nominal design, then checked and evaluated on this scenario's plant.
            let nominal = Scenario::preset(p)?.plant_model()?;
            let spec = ControllerSpec {
                designed_on: None,
                ..sc.controller.clone()
            };
            make(&nominal, &spec, live).and_then(|d| d.map(|d| d.evaluated_on(&model)).transpose())
        }
    };
    let Some(r) = r.transpose() else {
        return Ok(None);
    };
    let r = r.map(Arc::new);
    // An LMI handed to the page's design worker is not a result: the next call, once the
    // solution is supplied, designs.
    if !r.as_ref().is_err_and(DesignError::is_solve_elsewhere)
        && let Ok(mut c) = cache().lock()
    {
        c.insert(k, r.clone());
    }
    Ok(Some(Some(r?)))
}

/// Whether the shipped design `name` was made for this exact plant and this controller
/// section (weights, alpha, beta, reduced modes, rate): its preset with its method and design
/// chosen, as `assets/controllers/generate.sh` made it. The one rule that decides shipped or
/// live, whatever order a user's choices came in ([`Scenario::with_choices`]).
fn made_for(name: &str, model: &PlantModel, spec: &ControllerSpec) -> Result<(), String> {
    let d = ShippedDesign::load(name).map_err(|e| e.to_string())?;
    let made = Scenario::preset(&d.preset)
        .map_err(|e| e.to_string())?
        .with_controller(&ControllerChoice::of(d.method, d.design));
    let quiet = |p: &PlantSpec| {
        let mut p = p.clone();
        p.sensor.noise_rms_m = 0.0;
        p.sensor.seed = 0;
        p
    };
    let (ours, theirs) = (quiet(&model.spec), quiet(&made.plant_spec()));
    if ours != theirs {
        let what = if ours.sensor.position_m != theirs.sensor.position_m {
            format!("the sensor at {} m", theirs.sensor.position_m)
        } else if ours.bias_current_a != theirs.bias_current_a {
            format!("a {} A bias", theirs.bias_current_a)
        } else if ours.blade != theirs.blade {
            "another blade (mass, model or parameters)".to_owned()
        } else {
            "another plant".to_owned()
        };
        return Err(format!("shipped design `{name}` was made for {what}"));
    }
    let bare = |s: &ControllerSpec| ControllerSpec {
        shipped: None,
        designed_on: None,
        ..s.clone()
    };
    if bare(spec) != bare(&made.controller) {
        return Err(format!(
            "shipped design `{name}` was made with other weights or controller settings"
        ));
    }
    Ok(())
}

/// The shipped design `name` checked on `plant` at the spec's rate.
fn shipped_on(
    name: &str,
    plant: &DesignPlant,
    spec: &ControllerSpec,
) -> Result<
    (
        ShippedDesign,
        StateSpace,
        StateSpace,
        crate::synthesis::LoopCheck,
    ),
    String,
> {
    let d = ShippedDesign::load(name).map_err(|e| e.to_string())?;
    if d.method != spec.method || (spec.method.uses_weights() && d.design != spec.design) {
        return Err(format!(
            "shipped design `{name}` is a {} design {}, not the {} design {} asked for",
            d.method.id(),
            d.design,
            spec.method.id(),
            spec.design
        ));
    }
    let (k, kd) = (
        d.continuous().map_err(|e| e.to_string())?,
        d.discrete().map_err(|e| e.to_string())?,
    );
    if kd
        .dt
        .is_none_or(|dt| (dt * spec.sample_rate_hz - 1.0).abs() > 1e-9)
    {
        return Err(format!(
            "shipped design `{name}` has another sample rate than the run ({} Hz)",
            spec.sample_rate_hz
        ));
    }
    let check = check_loop(plant, &k, &kd).map_err(|e| {
        format!("shipped design `{name}` does not pass the checks on this plant: {e}")
    })?;
    Ok((d, k, kd, check))
}

/// The coil-current limit of the command (A): the driver's maximum (0 to 17 A, section 5.2),
/// `None` for a PZT. No tighter clamp: pulling the blade onto the magnet is contact, which the
/// engine models and reports (the first round's 0.75 x critical current was an assumption).
fn coil_current_limit_a(model: &PlantModel) -> Option<f64> {
    model
        .actuator
        .magnet()
        .map(|d| d.coil.max_current_a)
        .filter(|i| i.is_finite() && *i > 0.0)
}

/// The command about the bias a controller of `model` may ask for: down to 0 A of coil
/// current, up to the driver's limit (unlimited without a magnet).
fn command_limits(model: &PlantModel) -> (f64, f64) {
    let bias_a = model.actuator.magnet().map(|d| d.bias_current_a);
    match (bias_a, coil_current_limit_a(model)) {
        (Some(i0), Some(il)) => (-i0, il - i0),
        (Some(i0), None) => (-i0, f64::INFINITY),
        _ => (f64::NEG_INFINITY, f64::INFINITY),
    }
}

/// The scenario's own controller (method `custom`) as it would run, without the design
/// service's checks: the page's sandbox, where a student runs a controller the checks refuse
/// and watches what it does. The driver's limits hold as for a checked design; errors only
/// when it cannot be built at all (not one input and one output, not finite, a discrete one
/// at another rate).
pub fn unchecked_custom(sc: &Scenario) -> Result<Box<dyn Controller>, super::ScenarioError> {
    let spec = &sc.controller;
    let err = |e: SynthesisError| DesignError::Synthesis {
        method: spec.method.id(),
        error: e,
        note: String::new(),
    };
    let k = spec.custom_system().map_err(err)?;
    let kd = if k.is_discrete() {
        k
    } else {
        crate::lti::c2d(
            &k,
            1.0 / spec.sample_rate_hz,
            crate::lti::Discretization::Tustin,
        )
        .map_err(|e| err(e.into()))?
    };
    let (min, max) = command_limits(&sc.plant_model()?);
    let c = LtiController::new(kd).map_err(|e| err(e.into()))?;
    Ok(Box::new(LimitedController::new(Box::new(c), min, max)))
}

/// Makes and checks the design of `spec` on `model` (uncached); `Ok(None)` when only a
/// synthesis would make it and `live` is false.
fn make(
    model: &PlantModel,
    spec: &ControllerSpec,
    live: bool,
) -> Result<Option<ControllerDesign>, DesignError> {
    let method = spec.method.id();
    spec.validate()
        .map_err(|e| synthesis_error(spec, e.into(), None))?;
    let plant = DesignPlant::of_model(model).map_err(|e| DesignError::Plant {
        method,
        message: e.to_string(),
    })?;
    let (weights, weight_frequencies, weight_systems) = if spec.method.uses_weights() {
        let (w, f) = resolved_weights(&plant, spec).map_err(|e| synthesis_error(spec, e, None))?;
        let ss = weights_state_space(&plant, &w, &f).map_err(|e| synthesis_error(spec, e, None))?;
        (Some(w), Some(f), Some(ss))
    } else {
        (None, None, None)
    };
    let drive = model.actuator.magnet();
    let i_lim = coil_current_limit_a(model);
    let command_limits = command_limits(model);
    let square_law = model.spec.square_law_current_a;
    let mut base = ControllerDesign {
        method: spec.method,
        design: spec.design,
        source: DesignSource::Live,
        note: None,
        solve_ms: f64::NAN,
        gamma_bound: f64::NAN,
        h2_bound: f64::NAN,
        achieved_hinf: f64::NAN,
        achieved_h2: f64::NAN,
        objective: f64::NAN,
        discrete_spectral_radius: f64::NAN,
        mode_freqs_hz: Vec::new(),
        gain_reduction_db: Vec::new(),
        continuous: StateSpace::gain(0.0),
        discrete: StateSpace::gain(0.0),
        plant: plant.clone(),
        weights,
        weight_frequencies,
        weight_systems,
        lqg: (spec.method == DesignMethod::Lqg)
            .then(|| spec.lqg.unwrap_or(crate::synthesis::DEFAULT_LQG)),
        positive_current: spec.method == DesignMethod::Lqg
            && spec.positive_current
            && square_law.is_some(),
        command_limits,
        generalized: None,
        runtime: Runtime::Lti(Box::new(StateSpace::gain(0.0)), 0.0, 0.0),
    };

    // Shipped fast path (LTI designs only: the switching LQG needs its run-time object).
    let mut note = None;
    if let Some(name) = spec
        .shipped
        .as_deref()
        .filter(|_| spec.method != DesignMethod::Lqg)
    {
        if let Err(error @ ShippedError::Unknown(_)) = ShippedDesign::load(name) {
            return Err(DesignError::Shipped { method, error });
        }
        match made_for(name, model, spec).and_then(|()| shipped_on(name, &plant, spec)) {
            Ok((d, k, kd, check)) => {
                let num = |v: Option<f64>| v.unwrap_or(f64::NAN);
                return Ok(Some(ControllerDesign {
                    source: DesignSource::Shipped(name.to_owned()),
                    solve_ms: d.solve_ms,
                    gamma_bound: num(d.gamma_bound),
                    h2_bound: num(d.h2_bound),
                    achieved_hinf: num(d.achieved_hinf),
                    achieved_h2: num(d.achieved_h2),
                    objective: num(d.objective),
                    discrete_spectral_radius: check.discrete_spectral_radius,
                    mode_freqs_hz: check.mode_freqs_hz,
                    gain_reduction_db: check.gain_reduction_db,
                    continuous: k,
                    runtime: Runtime::Lti(Box::new(kd.clone()), command_limits.0, command_limits.1),
                    discrete: kd,
                    ..base
                }));
            }
            Err(e) => note = Some(format!("{e}: designed live instead")),
        }
    }
    if !live {
        return Ok(None);
    }
    let mut live = spec.clone();
    live.positive_current = base.positive_current;
    // The weights resolved above, so the synthesis does not place and size the defaults again.
    live.weights = base.weights;
    let d =
        design_controller(&plant, &live).map_err(|e| synthesis_error(spec, e, note.as_deref()))?;
    let runtime = match (&d.lqg, drive) {
        (Some(l), Some(drive)) if square_law.is_some() => {
            let i_d = square_law.unwrap_or(SQUARE_LAW_DESIGN_CURRENT_A);
            // The deflection at the magnet over the reduced model's states (psi / omega on
            // the scaled displacements): the gap estimate of the square law.
            let pts = model.points.truncate(model.spec.reduced_modes);
            let mut row = vec![0.0; plant.reduced.nstates()];
            for (k, (p, w)) in pts.phi_gap.iter().zip(&pts.omega_rad_s).enumerate() {
                row[2 * k] = p / w;
            }
            let mut l = l
                .clone()
                .with_square_law(i_d)
                .with_gap_estimate(&row, drive.magnet.nominal_gap_m);
            if let Some(il) = i_lim {
                l = l.with_max_command(il);
            }
            Runtime::Lqg(Box::new(l))
        }
        (Some(l), _) => Runtime::Lqg(Box::new(l.clone().with_max_command(command_limits.1))),
        (None, _) => Runtime::Lti(
            Box::new(d.discrete.clone()),
            command_limits.0,
            command_limits.1,
        ),
    };
    base.note = note;
    Ok(Some(ControllerDesign {
        solve_ms: d.solve_ms,
        gamma_bound: d.gamma_bound,
        h2_bound: d.h2_bound,
        achieved_hinf: d.achieved_hinf,
        achieved_h2: d.achieved_h2,
        objective: d.objective,
        discrete_spectral_radius: d.discrete_spectral_radius,
        mode_freqs_hz: d.mode_freqs_hz,
        gain_reduction_db: d.gain_reduction_db,
        continuous: d.continuous,
        discrete: d.discrete,
        generalized: d.generalized,
        runtime,
        ..base
    }))
}

/// The user's choice of controller on top of a scenario: method, weighting design and the
/// weights edited in a design panel (the app and the CLI's `--method`/`--design` flags).
#[derive(Debug, Clone, PartialEq)]
pub struct ControllerChoice {
    /// How the controller is made.
    pub method: DesignMethod,
    /// Weighting design 1 to 3 (mixed, Hinf).
    pub design: u8,
    /// Edited weights of the mixed and Hinf designs (`None`: the defaults).
    pub weights: Option<WeightSpec>,
    /// Edited LQG weights (`None`: the defaults).
    pub lqg: Option<LqgSpec>,
    /// The user's controller of method `custom`.
    pub custom: Option<CustomSystem>,
}

impl ControllerChoice {
    /// The choice of `method` with weighting design `design`, default weights, no custom
    /// controller.
    pub fn of(method: DesignMethod, design: u8) -> Self {
        Self {
            method,
            design,
            weights: None,
            lqg: None,
            custom: None,
        }
    }
}

impl Scenario {
    /// This scenario with `choice` as its controller. The controller section starts from the
    /// scenario's own when it names a method (so alpha, beta, back-off, reduced modes, and,
    /// for the same method and weighting design, the shipped design and weights are the
    /// scenario's), with the chosen method and design on top; a mixed design without a
    /// shipped one of its own takes the shipped design of its blade's nominal preset when one
    /// exists. Edited weights are designed live, never from a shipped file.
    pub fn with_controller(&self, choice: &ControllerChoice) -> Scenario {
        let mut sc = self.clone();
        let own = &self.controller;
        let method = choice.method;
        let design = choice.design.clamp(1, 3);
        let same = own.method == method && (method == DesignMethod::Lqg || own.design == design);
        let mut spec = if own.method == DesignMethod::Off {
            let mut s = ControllerSpec::new(method);
            s.sample_rate_hz = self.rates.control_hz;
            s
        } else {
            ControllerSpec {
                method,
                design,
                weights: if same { own.weights } else { None },
                lqg: if method == DesignMethod::Lqg {
                    own.lqg
                } else {
                    None
                },
                shipped: if same { own.shipped.clone() } else { None },
                ..own.clone()
            }
        };
        spec.design = design;
        if method == DesignMethod::Mixed && spec.shipped.is_none() {
            let base = super::base_preset(self.blade_config());
            spec.shipped = ShippedDesign::mixed_for(base, design);
            // With the weights it was made with (the preset's own for its design, else the
            // defaults), so the weights reported are the running controller's.
            if spec.shipped.is_some()
                && spec.weights.is_none()
                && let Ok(p) = Scenario::preset(base)
                && p.controller.method == method
                && p.controller.design == design
            {
                spec.weights = p.controller.weights;
            }
        }
        if method == DesignMethod::Lqg {
            if let Some(l) = choice.lqg {
                spec.lqg = Some(l);
            }
        } else if method.uses_weights()
            && let Some(w) = choice.weights
        {
            spec.weights = Some(w);
            spec.shipped = None;
        }
        if method != DesignMethod::Custom {
            // Your controller's system belongs to method `custom` only.
            spec.system = None;
        }
        if method == DesignMethod::Custom {
            spec = ControllerSpec::new(DesignMethod::Custom);
            spec.sample_rate_hz = self.rates.control_hz;
            spec.system.clone_from(&choice.custom);
        }
        // Off, or a bare blade without an actuator: no controller.
        if method == DesignMethod::Off
            || self.actuator_kind() == crate::actuator::ActuatorKind::None
        {
            spec = ControllerSpec::new(DesignMethod::Off);
            spec.sample_rate_hz = self.rates.control_hz;
        }
        sc.controller = spec;
        sc
    }

    /// This scenario running the user's controller `system` (method `custom`, at the
    /// scenario's control rate), checked now: the design service's checks on the full-order
    /// plant. The error names the field, or says which loop is unstable.
    pub fn with_custom_controller(
        &self,
        system: CustomSystem,
    ) -> Result<(Scenario, Arc<ControllerDesign>), super::ScenarioError> {
        let mut choice = ControllerChoice::of(DesignMethod::Custom, 1);
        choice.custom = Some(system);
        let sc = self.with_controller(&choice);
        let d = design(&sc)?.ok_or_else(|| DesignError::Plant {
            method: "custom",
            message: "this blade has no actuator to run a controller".into(),
        })?;
        Ok((sc, d))
    }
}
