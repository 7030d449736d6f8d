//! The scenario's controller: the thesis's designs from `sim_core::control::synthesis`, made on
//! the real plant (`sim_core::plant`) of the scenario's blade and actuator.
//!
//! - `method: "off"`: no controller.
//! - `method: "velocity-feedback"`: the built-in band-limited velocity feedback
//!   ([`super::VelocityFeedback`]), kept as a cheap extra method.
//! - `mixed` / `hinf` / `lqg`: [`ControllerSpec`] of the synthesis module. Building the
//!   scenario designs the controller on the design plant of the scenario
//!   ([`plant_spec`]). Fast paths: a `shipped` design (`assets/controllers/`) is used when it
//!   stabilises the scenario's full-order plant (checked here; it was made on another plant
//!   otherwise it is refused natively in favour of a live design); natively every live design
//!   is cached per (plant, spec), so the mixed LMI (seconds) runs once per process. On wasm32
//!   the LMI solver is absent: `mixed` needs a `shipped` design that passes the check; `hinf`
//!   (Riccati) and `lqg` run live everywhere (milliseconds).
//!
//! A design that fails or does not stabilise the full-order plant is an error, never run.

use std::collections::HashMap;
use std::sync::{Mutex, OnceLock};

use nalgebra::DMatrix;

use super::{ActuatorSection, BladeConfiguration, Scenario, ScenarioError};
use crate::actuator::ActuatorKind;
use crate::blade::BladeConfig;
use crate::control::synthesis::design::{LimitedController, shipped_controller};
use crate::control::synthesis::{ControllerSpec, DesignPlant, Method, design_controller};
use crate::control::{Controller, LtiController, StateSpace};
use crate::plant::PlantSpec;

/// Design current used to linearise the magnet for a switching-LQG design when the scenario's
/// bias is zero (the thesis runs switching LQG without bias, section 5.6, but a force
/// `k i^2 / w^2` has no linear authority at `i = 0`). Assumed: 2 A, the plant module's default
/// bias (middle of Table 3.1's range).
pub const LQG_DESIGN_CURRENT_A: f64 = 2.0;

/// Fraction of the critical bias current (the current whose negative stiffness `2 k i^2 / g^3`
/// equals the blade's static stiffness at the magnet, at the nominal gap) that the coil current
/// may reach under control. Assumed: 0.75, so the controller cannot pull the blade into the
/// magnet statically (snap-in of `k i^2 / g^2`); the command is clamped at
/// `0.75 i_crit - i0` above the bias (and the driver clamps the current at 0 below).
///
/// The clamp has no anti-windup: every shipped controller is itself stable (slowest pole at
/// Re = -11 rad/s, asserted by `shipped_controllers_are_stable_so_the_clamp_cannot_wind_up`),
/// so its state stays bounded while the command is clamped and forgets the episode within
/// about 0.1 s after it.
pub const MAX_CURRENT_FRACTION_OF_CRITICAL: f64 = 0.75;

/// The coil-current limit of [`MAX_CURRENT_FRACTION_OF_CRITICAL`] for the scenario's magnet,
/// A (`None` for a PZT or when the plant cannot be built).
pub fn coil_current_limit_a(pspec: &PlantSpec) -> Option<f64> {
    crate::plant::build_plant(pspec, crate::plant::Order::Full)
        .ok()?
        .critical_bias_current_a
        .filter(|i| i.is_finite() && *i > 0.0)
        .map(|i| MAX_CURRENT_FRACTION_OF_CRITICAL * i)
}

/// The deflection at the magnet over the reduced design model's states (`psi_n(x_m) /
/// omega_n` on the scaled displacement states `omega_n q_n`, 0 on velocities and the coil),
/// and the nominal gap, m: the switching LQG's gap estimate (MR-filled blade: gap `w0 - w`, 3.4).
fn gap_row(pspec: &PlantSpec) -> Option<(Vec<f64>, f64)> {
    let p = crate::plant::build_plant(pspec, crate::plant::Order::Reduced).ok()?;
    let magnet = pspec.effective_magnet();
    let psi = p.modes.force_input(magnet.position_m);
    let mut row = vec![0.0; p.ss.nstates()];
    for (k, (ps, w)) in psi.iter().zip(&p.modes.omega_rad_s).enumerate() {
        if 2 * k < row.len() {
            row[2 * k] = ps / w;
        }
    }
    Some((row, magnet.nominal_gap_m))
}

/// Shipped designs embedded in the binary (`assets/controllers/*.json`).
pub fn shipped_text(name: &str) -> Option<&'static str> {
    macro_rules! shipped {
        ($($n:literal),* $(,)?) => {
            match name {
                $($n => Some(include_str!(concat!("../../../assets/controllers/", $n, ".json"))),)*
                _ => None,
            }
        };
    }
    shipped!(
        "mr-filled-h2hinf.mixed",
        "mr-filled-h2hinf.mixed-d2",
        "mr-filled-h2hinf.mixed-d3",
        "mr-filled-switching-lqg.lqg",
        "mr-patch-h2hinf.mixed",
        "mr-patch-h2hinf.mixed-d2",
        "mr-patch-h2hinf.mixed-d3",
        "pzt-patch-h2hinf.mixed",
        "pzt-patch-h2hinf.mixed-d2",
        "pzt-patch-h2hinf.mixed-d3",
    )
}

/// Name of the shipped mixed H2/Hinf design of weighting `design` (1 to 3) for the design
/// preset `preset` (e.g. `mr-patch-h2hinf`): `P.mixed` for Design-1 (the one the presets
/// name), `P.mixed-d2` and `P.mixed-d3` for the others (`assets/controllers/generate.sh`).
pub fn shipped_mixed_name(preset: &str, design: u8) -> String {
    if design == 1 {
        format!("{preset}.mixed")
    } else {
        format!("{preset}.mixed-d{design}")
    }
}

/// The plant-assembly description of a scenario (blade, actuator, sensor, bias, load length)
/// for control design.
pub fn plant_spec(sc: &Scenario, spec: &ControllerSpec) -> PlantSpec {
    let blade = sc.blade_spec();
    let kind = match (&sc.actuator, sc.blade.configuration) {
        (ActuatorSection::Pzt { .. }, _) => ActuatorKind::Pzt,
        (ActuatorSection::Electromagnet { .. }, BladeConfiguration::MrFilled) => {
            ActuatorKind::MrFilled
        }
        (ActuatorSection::Electromagnet { .. }, BladeConfiguration::Hollow) => {
            ActuatorKind::MrPatch
        }
    };
    let config: BladeConfig = blade.config;
    let mut p = PlantSpec::new(config, kind);
    p.blade = blade;
    p.sensor.position_m = sc.sensor.position_m;
    p.load_length_m = sc.load.load_length_m;
    p.reduced_modes = spec.reduced_modes;
    p.max_freq_hz = sc.blade.max_freq_hz;
    if let ActuatorSection::Electromagnet {
        position_m,
        gap_m,
        bias_current_a,
    } = &sc.actuator
    {
        p.magnet.position_m = *position_m;
        p.magnet.nominal_gap_m = *gap_m;
        p.bias_current_a = if spec.method == Method::Lqg && *bias_current_a <= 0.0 {
            LQG_DESIGN_CURRENT_A
        } else {
            *bias_current_a
        };
    }
    p
}

/// Whether the continuous controller `k` (`u = K y`) stabilises the plant `g` (inputs
/// `[u, d]`, output `y`): every closed-loop eigenvalue has a negative real part.
pub fn stabilises(g: &StateSpace, k: &StateSpace) -> bool {
    let n = g.a.nrows();
    let m = k.a.nrows();
    let bu = g.b.columns(0, 1);
    let dk = k.d[(0, 0)];
    let mut a = DMatrix::zeros(n + m, n + m);
    a.view_mut((0, 0), (n, n))
        .copy_from(&(&g.a + bu * dk * &g.c));
    a.view_mut((0, n), (n, m)).copy_from(&(bu * &k.c));
    a.view_mut((n, 0), (m, n)).copy_from(&(&k.b * &g.c));
    a.view_mut((n, n), (m, m)).copy_from(&k.a);
    let ev = a.complex_eigenvalues();
    ev.iter().all(|e| e.re.is_finite() && e.re < 0.0)
}

fn cache() -> &'static Mutex<HashMap<String, StateSpace>> {
    static C: OnceLock<Mutex<HashMap<String, StateSpace>>> = OnceLock::new();
    C.get_or_init(|| Mutex::new(HashMap::new()))
}

/// Where the scenario's controller came from.
#[derive(Debug, Clone, PartialEq)]
pub enum DesignSource {
    /// A shipped design of `assets/controllers/`, checked on the scenario's plant.
    Shipped(String),
    /// Synthesised now (or taken from this process's cache).
    Live,
}

/// A run-time controller and where it came from.
pub type BuiltController = (Box<dyn Controller>, DesignSource);

/// Builds the run-time controller of a synthesis spec on the scenario's real plant.
pub fn controller_for(
    sc: &Scenario,
    spec: &ControllerSpec,
    control_dt_s: f64,
) -> Result<Option<BuiltController>, ScenarioError> {
    if spec.method == Method::Off {
        return Ok(None);
    }
    spec.validate()?;
    if (spec.sample_rate_hz * control_dt_s - 1.0).abs() > 1e-9 {
        return Err(ScenarioError::Invalid(format!(
            "controller.sample_rate_hz = {} must equal rates.control_hz = {}",
            spec.sample_rate_hz,
            1.0 / control_dt_s
        )));
    }
    let pspec = plant_spec(sc, spec);
    let plant = DesignPlant::from_plant_spec(&pspec)
        .map_err(|e| ScenarioError::Invalid(format!("controller: design plant: {e}")))?;
    let err = |e: String| ScenarioError::Invalid(format!("controller ({:?}): {e}", spec.method));
    // Command limits for the magnet (MAX_CURRENT_FRACTION_OF_CRITICAL); none for the PZT (the
    // engine clamps its driver voltage).
    let bias_a = match &sc.actuator {
        ActuatorSection::Electromagnet { bias_current_a, .. } => Some(*bias_current_a),
        ActuatorSection::Pzt { .. } => None,
    };
    let i_lim = bias_a.and_then(|_| coil_current_limit_a(&pspec));
    let limit = |c: Box<dyn Controller>| -> Box<dyn Controller> {
        match (bias_a, i_lim) {
            (Some(i0), Some(il)) => Box::new(LimitedController::new(c, -i0, il - i0)),
            _ => c,
        }
    };

    // Shipped fast path (LTI designs only: the switching LQG needs its run-time object).
    if let Some(name) = &spec.shipped
        && spec.method != Method::Lqg
    {
        let text = shipped_text(name).ok_or_else(|| {
            err(format!(
                "controller.shipped = `{name}` is not a design in assets/controllers/"
            ))
        })?;
        let v: serde_json::Value =
            serde_json::from_str(text).map_err(|e| err(format!("shipped `{name}`: {e}")))?;
        let cont: Option<StateSpace> =
            serde_json::from_value::<crate::control::SysJson>(v["controller"].clone())
                .ok()
                .and_then(|s| s.to_state_space().ok());
        let disc = shipped_controller(text).map_err(|e| err(e.to_string()))?;
        let rate_ok = disc
            .dt
            .is_some_and(|dt| (dt / control_dt_s - 1.0).abs() < 1e-9);
        if rate_ok && cont.as_ref().is_some_and(|k| stabilises(&plant.full, k)) {
            let c = LtiController::new(disc).map_err(|e| err(e.to_string()))?;
            return Ok(Some((
                limit(Box::new(c)),
                DesignSource::Shipped(name.clone()),
            )));
        }
        if cfg!(target_arch = "wasm32") && spec.method == Method::Mixed {
            return Err(err(format!(
                "shipped design `{name}` does not stabilise this scenario's full-order plant \
                 (or has another sample rate), and the LMI solver is not available on wasm32; \
                 use method \"hinf\""
            )));
        }
    }

    let key = format!(
        "{}|{}",
        serde_json::to_string(&pspec).unwrap_or_default(),
        serde_json::to_string(spec).unwrap_or_default()
    );
    if spec.method != Method::Lqg
        && let Ok(c) = cache().lock()
        && let Some(k) = c.get(&key)
    {
        let c = LtiController::new(k.clone()).map_err(|e| err(e.to_string()))?;
        return Ok(Some((limit(Box::new(c)), DesignSource::Live)));
    }
    let design = design_controller(&plant, spec).map_err(|e| err(e.to_string()))?;
    if !design.closed_loop_stable {
        return Err(err(
            "the design does not stabilise the full-order plant".into()
        ));
    }
    if spec.method != Method::Lqg
        && let Ok(mut c) = cache().lock()
    {
        c.insert(key, design.discrete.clone());
    }
    // Switching LQG on a magnet without bias: square-law output (SwitchingLqg::with_square_law),
    // its coil current limited inside (the Kalman filter sees the limited command).
    let c: Box<dyn Controller> = match (&design.lqg, bias_a) {
        (Some(l), Some(i0)) if i0 <= 0.0 => {
            let mut l = l.clone().with_square_law(LQG_DESIGN_CURRENT_A);
            if let Some((row, w0)) = gap_row(&pspec) {
                l = l.with_gap_estimate(&row, w0);
            }
            Box::new(match i_lim {
                Some(il) => l.with_max_command(il),
                None => l,
            })
        }
        (Some(l), Some(i0)) => Box::new(match i_lim {
            Some(il) => l.clone().with_max_command(il - i0),
            None => l.clone(),
        }),
        _ => limit(
            design
                .runtime_controller()
                .map_err(|e| err(e.to_string()))?,
        ),
    };
    Ok(Some((c, DesignSource::Live)))
}
