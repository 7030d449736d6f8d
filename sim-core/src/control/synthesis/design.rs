//! From a design plant and a [`ControllerSpec`] to a checked, discretised controller: weights
//! from the modes (section 4.2), synthesis, independent recomputation of the achieved norms,
//! continuous and discrete closed-loop stability, per-mode gain reduction on the full-order
//! model.

// web_time: std::time::Instant panics on wasm32-unknown-unknown (no clock); same type natively.
use web_time::Instant;

use nalgebra::DMatrix;

use super::SynthesisError;
use super::genplant::{GeneralizedPlant, build_generalized, weight_ss};
use super::linalg::{
    eigenvalues, feedback_u_first, freqresp, h2_norm, hinf_norm, lft_lower, spectral_abscissa,
    spectral_radius, tustin, zoh,
};
use super::lqg::{SwitchingLqg, lqg_design};
use super::riccati::hinf_riccati;
use super::spec::{ControllerSpec, Method, WeightFilter, WeightSpec};
use crate::control::{Controller, LtiController, StateSpace};

/// The plant a controller is designed on and evaluated on. Both systems: inputs
/// `[u (actuator command), d (disturbance force, N)]`, one output `y` (measured displacement, m).
#[derive(Debug, Clone)]
pub struct DesignPlant {
    /// Reduced (design) model, usually 2 modes.
    pub reduced: StateSpace,
    /// Full-order (evaluation) model.
    pub full: StateSpace,
    /// Indices of reduced-model states that are velocities (switching LQG split, 5.21).
    pub velocity_states: Vec<usize>,
}

impl DesignPlant {
    /// The reduced and full-order plants of the plant assembly (`sim_core::plant`).
    pub fn from_plant_spec(spec: &crate::plant::PlantSpec) -> Result<Self, SynthesisError> {
        let (r, f) = crate::plant::design_plants(spec)
            .map_err(|e| SynthesisError::IllPosed(format!("plant assembly: {e}")))?;
        Ok(Self {
            reduced: r.ss,
            full: f.ss,
            velocity_states: r.velocity_states,
        })
    }
}

/// A finished design with its checks.
#[derive(Debug, Clone)]
pub struct Design {
    /// Method used.
    pub method: Method,
    /// Continuous controller `u = K y`.
    pub continuous: StateSpace,
    /// Discretised controller (Tustin) at the spec's rate.
    pub discrete: StateSpace,
    /// Guaranteed Hinf bound (NaN when the method gives none).
    pub gamma_bound: f64,
    /// Guaranteed H2 bound (NaN when the method gives none).
    pub h2_bound: f64,
    /// Achieved closed-loop Hinf norm of `T_inf` on the generalised plant (recomputed).
    pub achieved_hinf: f64,
    /// Achieved closed-loop H2 norm of `T_2` on the generalised plant (recomputed).
    pub achieved_h2: f64,
    /// `alpha achieved_hinf^2 + beta achieved_h2^2` (4.2).
    pub objective: f64,
    /// Continuous closed loop with the full-order plant stable, and the discrete one too.
    pub closed_loop_stable: bool,
    /// Discrete closed-loop spectral radius (full-order plant, ZOH).
    pub discrete_spectral_radius: f64,
    /// Open-loop resonance frequencies of the full-order model, Hz.
    pub mode_freqs_hz: Vec<f64>,
    /// Reduction of the disturbance-to-displacement peak at each mode, dB (positive = less).
    pub gain_reduction_db: Vec<f64>,
    /// Synthesis wall time, ms.
    pub solve_ms: f64,
    /// The generalised plant (None for LQG).
    pub generalized: Option<GeneralizedPlant>,
    /// Switching LQG parts (method lqg).
    pub lqg: Option<SwitchingLqg>,
}

impl Design {
    /// The run-time controller: the discrete LTI controller, or the switching LQG.
    pub fn runtime_controller(&self) -> Result<Box<dyn Controller>, SynthesisError> {
        if let Some(l) = &self.lqg {
            return Ok(Box::new(l.clone()));
        }
        Ok(Box::new(LtiController::new(self.discrete.clone())?))
    }
}

fn natural_freqs(a: &DMatrix<f64>) -> Vec<f64> {
    let mut w: Vec<f64> = eigenvalues(a)
        .iter()
        .filter(|l| l.im > 0.0)
        .map(|l| l.norm())
        .collect();
    w.sort_by(f64::total_cmp);
    w
}

/// Default weights of a design (normalised plant), placed at `w_first` (first controlled mode),
/// `w_last` (last controlled mode) and `w_next` (first neglected mode), rad/s. Gains and
/// dampings are assumed (the thesis gives no numbers).
///
/// - W1, W2 (control effort, Design-1): the modal shape of section 4.2 chosen from Delta_m,
///   numerator at the last controlled mode, denominator at the first neglected one, so the
///   controller rolls off before the neglected modes (no spillover).
/// - We (Design-1 performance on the measurement, assumed): a second-order weight rising
///   between the controlled modes, numerator at `2 w_first` (zeta 1), denominator at `w_last`
///   (zeta 0.5), gain 0.5: about (w_last / 2 w_first)^2 more weight at mode 2 than at mode 1, so
///   both modes are attenuated by similar amounts as in Tables 5.1, 5.3, 5.5 instead of mode 1
///   taking all the loop gain. Measured on the real plants (sensor at 0.7 m): the low-pass
///   performance weight of the first version gave 40 / 11 dB on the MR-filled blade with an unstable
///   controller that drove the magnet into saturation and contact in the simulation, and made
///   Clarabel stop with a NumericalError on the MR-patch and PZT problems; this weight gives
///   stable controllers with gain margin above 3 and solves all three. It rolls off at the
///   first neglected mode (strictly proper, so the Riccati Hinf design applies too).
/// - Design-2 and Design-3: the same two shapes, placed on the signals of (4.11) and (4.13),
///   see the comments in the body.
pub fn default_weights(design: u8, w_first: f64, w_last: f64, w_next: f64) -> WeightSpec {
    let modal = |gain: f64| WeightFilter::Modal {
        gain,
        zeta_num: 0.5,
        zeta_den: 0.015,
        omega_num_rad_s: Some(w_last),
        omega_den_rad_s: Some(w_next),
        rolloff_rad_s: None,
    };
    // Second-order performance weight of Design-1 (see above), `gain` assumed per design;
    // with the roll-off at the first neglected mode where the weighted signal has a
    // feedthrough from the noise.
    let performance = |gain: f64, rolloff: bool| WeightFilter::Modal {
        gain,
        zeta_num: 1.0,
        zeta_den: 0.5,
        omega_num_rad_s: Some(2.0 * w_first),
        omega_den_rad_s: Some(w_last),
        rolloff_rad_s: rolloff.then_some(w_next),
    };
    match design {
        // Design-2 (4.11, Figure 4.3): We on u is the robust-stability / effort weight from
        // Delta_m (the modal shape, gain 1, assumed); W1 on y_p and W2 on y are the
        // performance weights. The thesis's low-pass W1, W2 (4.12) gave unstable controllers
        // (first version); in the spirit of the Design-1 fix they are the second-order
        // performance weight, W1 gain 0.25 and W2 gain 0.5 (assumed: measured on the three
        // blades, Riccati Hinf lifts no mode 3+ by more than 0.1 dB, modes 1/2 about 25/16 dB).
        // W2 filters y = y_p + eps n and so rolls off (finite H2 norm, D21 = 0).
        2 => WeightSpec {
            epsilon: 0.05,
            w1: performance(0.25, false),
            w2: performance(0.5, true),
            we: modal(1.0),
        },
        // Design-3 (4.13, Figure 4.4): the control signal is penalised only in the H2 channel,
        // W2 on u, the modal Delta_m weight of (4.14) (gain 0.5 as in Design-1, assumed). With
        // no control penalty in the Hinf channel, the robust-stability weight must sit there:
        // W1 on y_p (W1 eps T, W1 Tc) is the same modal Delta_m shape (gain 1, assumed;
        // (4.8) |Delta_m| <= |W1|) instead of the low-pass of (4.14), which let the PZT design
        // lift modes 4 to 6 by up to 3 dB or go unstable in discrete time; a roll-off at
        // 3 times the first neglected mode (assumed) keeps it strictly proper. We on y is the
        // second-order performance weight, gain 0.5 (assumed), rolled off (D11 = 0).
        3 => WeightSpec {
            epsilon: 0.05,
            w1: WeightFilter::Modal {
                gain: 1.0,
                zeta_num: 0.5,
                zeta_den: 0.015,
                omega_num_rad_s: Some(w_last),
                omega_den_rad_s: Some(w_next),
                rolloff_rad_s: Some(3.0 * w_next),
            },
            w2: modal(0.5),
            we: performance(0.5, true),
        },
        _ => WeightSpec {
            epsilon: 0.05,
            w1: modal(0.5),
            w2: modal(0.5),
            we: performance(0.5, true),
        },
    }
}

/// Scales the u -> y channel of `p` by `1/g0` (output), returning the normalised SISO plant.
fn siso_u(p: &StateSpace, scale: f64) -> Result<StateSpace, SynthesisError> {
    Ok(StateSpace::new(
        p.a.clone(),
        p.b.columns(0, 1).into_owned(),
        &p.c / scale,
        DMatrix::zeros(1, 1),
        None,
    )?)
}

/// Builds the generalised plant of `spec` for `plant` (normalised plant, static gain 1) and
/// returns it with the normalisation gain `g0` (m per unit command).
pub fn generalized_for(
    plant: &DesignPlant,
    spec: &ControllerSpec,
) -> Result<(GeneralizedPlant, f64), SynthesisError> {
    let g0 = freqresp(&plant.reduced, 0.0)[(0, 0)].norm();
    if !(g0.is_finite() && g0 > 0.0) {
        return Err(SynthesisError::IllPosed(
            "design plant has no finite non-zero static gain u -> y".into(),
        ));
    }
    let pr = super::linalg::balance(&siso_u(&plant.reduced, g0)?);
    let wr = natural_freqs(&plant.reduced.a);
    let wf = natural_freqs(&plant.full.a);
    let (Some(&w_first), Some(&w_last)) = (wr.first(), wr.last()) else {
        return Err(SynthesisError::IllPosed(
            "reduced plant has no lightly damped mode".into(),
        ));
    };
    let w_next = wf
        .iter()
        .copied()
        .find(|w| *w > 1.2 * w_last)
        .unwrap_or(3.0 * w_last);
    let ws = spec
        .weights
        .unwrap_or_else(|| default_weights(spec.design, w_first, w_last, w_next));
    let w1 = weight_ss(&ws.w1, w_last, w_next)?;
    let w2 = weight_ss(&ws.w2, w_last, w_next)?;
    let we = weight_ss(&ws.we, w_last, w_next)?;
    let g = build_generalized(
        spec.design,
        &pr,
        &w1,
        &w2,
        &we,
        ws.epsilon,
        spec.alpha,
        spec.beta,
    )?;
    Ok((g, g0))
}

/// Reduction (dB) of the d -> y peak near each open-loop resonance of the full-order model.
pub fn gain_reduction(
    full: &StateSpace,
    k: &StateSpace,
) -> Result<(Vec<f64>, Vec<f64>), SynthesisError> {
    let cl = feedback_u_first(full, k)?;
    let ol = StateSpace::new(
        full.a.clone(),
        full.b.columns(1, 1).into_owned(),
        full.c.clone(),
        full.d.columns(1, 1).into_owned(),
        None,
    )?;
    let clz = StateSpace::new(
        cl.a,
        cl.b,
        cl.c.rows(0, 1).into_owned(),
        cl.d.rows(0, 1).into_owned(),
        None,
    )?;
    let wf = natural_freqs(&full.a);
    let mut freqs = Vec::new();
    let mut red = Vec::new();
    for w in wf {
        // open-loop peak: search around the natural frequency
        let mut ol_peak: f64 = 0.0;
        let mut cl_peak: f64 = 0.0;
        for k in 0..=200 {
            let wk = w * (0.85 + 0.3 * k as f64 / 200.0);
            ol_peak = ol_peak.max(freqresp(&ol, wk)[(0, 0)].norm());
            cl_peak = cl_peak.max(freqresp(&clz, wk)[(0, 0)].norm());
        }
        freqs.push(w / (2.0 * std::f64::consts::PI));
        red.push(20.0 * (ol_peak / cl_peak).log10());
    }
    Ok((freqs, red))
}

/// Designs a controller for `plant` as `spec` says, and checks it.
pub fn design_controller(
    plant: &DesignPlant,
    spec: &ControllerSpec,
) -> Result<Design, SynthesisError> {
    spec.validate()?;
    let t0 = Instant::now();
    let dt = 1.0 / spec.sample_rate_hz;
    let (k, gamma_bound, h2_bound, generalized, lqg) = match spec.method {
        Method::Off => {
            return Err(SynthesisError::IllPosed(
                "method \"off\" designs no controller".into(),
            ));
        }
        Method::Lqg => {
            let l = lqg_design(plant, spec)?;
            (
                l.continuous_equivalent()?,
                f64::NAN,
                f64::NAN,
                None,
                Some(l),
            )
        }
        Method::Hinf => {
            let (g, g0) = generalized_for(plant, spec)?;
            let g = riccati_form(g);
            let sol = hinf_riccati(&g, 1e-3, spec.backoff)?;
            let k = unnormalise(&sol.controller, g0)?;
            (k, sol.gamma, f64::NAN, Some((g, sol.controller)), None)
        }
        Method::Mixed => {
            #[cfg(not(target_arch = "wasm32"))]
            {
                let (g, g0) = generalized_for(plant, spec)?;
                let sol = super::lmi::mixed_h2_hinf(
                    &g,
                    &super::lmi::LmiOptions {
                        backoff: spec.backoff,
                        ..Default::default()
                    },
                )?;
                let k = unnormalise(&sol.controller, g0)?;
                (
                    k,
                    sol.gamma_bound,
                    sol.h2_bound,
                    Some((g, sol.controller)),
                    None,
                )
            }
            #[cfg(target_arch = "wasm32")]
            {
                return Err(SynthesisError::Unavailable(
                    "LMI synthesis needs BLAS/LAPACK and is not built for wasm32: use a shipped design (assets/controllers/) or method \"hinf\"".into(),
                ));
            }
        }
    };
    let solve_ms = t0.elapsed().as_secs_f64() * 1e3;
    // Achieved norms on the generalised plant (normalised controller).
    let (mut achieved_hinf, mut achieved_h2) = (f64::NAN, f64::NAN);
    if let Some((g, kn)) = &generalized {
        let cl_inf = lft_lower(&g.hinf_plant()?, kn, 1, 1)?;
        let cl_2 = lft_lower(&g.h2_plant()?, kn, 1, 1)?;
        if spectral_abscissa(&cl_inf.a) >= 0.0 {
            return Err(SynthesisError::Unstable(
                "controller does not stabilise the generalised plant".into(),
            ));
        }
        achieved_hinf = hinf_norm(&cl_inf)?;
        achieved_h2 = h2_norm(&cl_2)?;
        if gamma_bound.is_finite() && achieved_hinf > gamma_bound * (1.0 + 1e-3) {
            return Err(SynthesisError::Numerical(format!(
                "achieved Hinf norm {achieved_hinf:.4} exceeds the bound {gamma_bound:.4}"
            )));
        }
        if h2_bound.is_finite() && achieved_h2 > h2_bound * (1.0 + 1e-3) {
            return Err(SynthesisError::Numerical(format!(
                "achieved H2 norm {achieved_h2:.4} exceeds the bound {h2_bound:.4}"
            )));
        }
    }
    // Continuous closed loop on the reduced and full models.
    for (name, p) in [("reduced", &plant.reduced), ("full-order", &plant.full)] {
        let cl = feedback_u_first(p, &k)?;
        if spectral_abscissa(&cl.a) >= 0.0 {
            return Err(SynthesisError::Unstable(format!(
                "continuous closed loop with the {name} plant is unstable"
            )));
        }
    }
    // Discrete.
    let kd = tustin(&k, dt)?;
    let pd = zoh(&plant.full, dt)?;
    let cld = feedback_u_first(&pd, &kd)?;
    let rho = spectral_radius(&cld.a);
    if rho >= 1.0 {
        return Err(SynthesisError::Unstable(format!(
            "discrete closed loop at {} Hz is unstable (spectral radius {rho:.6})",
            spec.sample_rate_hz
        )));
    }
    let (mode_freqs_hz, gain_reduction_db) = gain_reduction(&plant.full, &k)?;
    let objective = spec.alpha * achieved_hinf.powi(2) + spec.beta * achieved_h2.powi(2);
    let lqg = lqg.map(|mut l| {
        l.set_dt(dt);
        l
    });
    Ok(Design {
        method: spec.method,
        continuous: k,
        discrete: kd,
        gamma_bound,
        h2_bound,
        achieved_hinf,
        achieved_h2,
        objective,
        closed_loop_stable: true,
        discrete_spectral_radius: rho,
        mode_freqs_hz,
        gain_reduction_db,
        solve_ms,
        generalized: generalized.map(|(g, _)| g),
        lqg,
    })
}

/// The generalised plant the Riccati Hinf design uses. The DGKF formulas need a control
/// penalty on the Hinf channel (`D12` full column rank). Design-3 (4.13) penalises the control
/// signal only in its H2 channel (`W2 K S`, `W2 T`), so its Hinf channel has `D12 = 0`; for the
/// Riccati design the H2 outputs are then appended to the Hinf outputs (pure Hinf on
/// `[z_inf; z_2]`, the H2 part treated as an Hinf constraint), and the achieved norms reported
/// are those of that stacked channel. Plants with a usable `D12` are returned unchanged.
pub fn riccati_form(mut g: GeneralizedPlant) -> GeneralizedPlant {
    let r1 = g.d12.transpose() * &g.d12;
    let scale = g.d22.norm().max(1.0);
    let rank_ok = r1
        .clone()
        .symmetric_eigen()
        .eigenvalues
        .iter()
        .all(|l| *l > 1e-12 * scale * scale);
    if rank_ok || g.d22.norm() == 0.0 {
        return g;
    }
    g.c1 = super::linalg::block(&[&[&g.c1], &[&g.c2]]);
    g.d11 = super::linalg::block(&[&[&g.d11], &[&g.d21]]);
    g.d12 = super::linalg::block(&[&[&g.d12], &[&g.d22]]);
    g
}

/// `u = K~ (y / g0)`: scales the controller input by `1/g0`.
fn unnormalise(k: &StateSpace, g0: f64) -> Result<StateSpace, SynthesisError> {
    Ok(StateSpace::new(
        k.a.clone(),
        &k.b / g0,
        k.c.clone(),
        &k.d / g0,
        None,
    )?)
}

/// A run-time controller whose command is clamped to `[min, max]` (A or V). Used for the
/// magnet: the command is limited so the coil current stays below a fraction of the critical
/// bias current, where the magnet's negative stiffness would pull the blade in (snap-in of
/// `k i^2 / g^2`), see `scenario::design`.
#[derive(Debug)]
pub struct LimitedController {
    inner: Box<dyn Controller>,
    min: f64,
    max: f64,
}

impl LimitedController {
    /// Wraps `inner`; `min <= max` (NaN bounds mean unlimited).
    pub fn new(inner: Box<dyn Controller>, min: f64, max: f64) -> Self {
        let min = if min.is_nan() { f64::NEG_INFINITY } else { min };
        let max = if max.is_nan() {
            f64::INFINITY
        } else {
            max.max(min)
        };
        Self { inner, min, max }
    }
}

impl Controller for LimitedController {
    fn dt_s(&self) -> f64 {
        self.inner.dt_s()
    }
    fn step(&mut self, y: f64) -> f64 {
        self.inner.step(y).clamp(self.min, self.max)
    }
    fn reset(&mut self) {
        self.inner.reset();
    }
}

/// Reads the discrete controller of a shipped design (a file of `assets/controllers/`, the
/// output of `bladesim --json design`): `controller_discrete` as SYS.json. Used where the LMI
/// solver is absent (wasm32).
pub fn shipped_controller(json: &str) -> Result<StateSpace, SynthesisError> {
    let v: serde_json::Value = serde_json::from_str(json)
        .map_err(|e| SynthesisError::IllPosed(format!("shipped design is not JSON: {e}")))?;
    let sys: crate::control::SysJson = serde_json::from_value(v["controller_discrete"].clone())
        .map_err(|e| {
            SynthesisError::IllPosed(format!(
                "shipped design has no valid controller_discrete: {e}"
            ))
        })?;
    let k = sys.to_state_space()?;
    if k.dt.is_none() {
        return Err(SynthesisError::IllPosed(
            "shipped controller_discrete has no sample time".into(),
        ));
    }
    Ok(k)
}
