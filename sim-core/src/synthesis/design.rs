//! From a design plant and a [`ControllerSpec`] to a checked, discretised controller: weights
//! from the modes (section 4.2), synthesis, independent recomputation of the achieved norms,
//! continuous and discrete closed-loop stability, per-mode gain reduction on the full-order
//! model.

// web_time: std::time::Instant panics on wasm32-unknown-unknown (no clock); same type natively.
use web_time::Instant;

use nalgebra::DMatrix;

use super::SynthesisError;
use super::analysis::{close_loop, gain_reduction, static_gain};
use super::genplant::{GeneralizedPlant, build_generalized};
use super::hinf_riccati::hinf_riccati;
use super::lqg::{SwitchingLqg, lqg_design};
use super::spec::{ControllerSpec, DesignMethod};
use super::weights::{resolved_weights, weights_state_space};
use crate::lti::{
    Controller, Discretization, LtiController, StateSpace, balanced_realization, block, c2d,
    d2c_tustin, spectral_abscissa, spectral_radius,
};
use crate::plant::DesignPlant;

/// A finished design with its checks.
#[derive(Debug, Clone)]
pub struct Design {
    /// Method used.
    pub method: DesignMethod,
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
    let g0 = static_gain(&plant.reduced)?;
    let pr = balanced_realization(&siso_u(&plant.reduced, g0)?);
    let (ws, f) = resolved_weights(plant, spec)?;
    let [w1, w2, we] = weights_state_space(plant, &ws, &f)?;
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

/// Designs a controller for `plant` as `spec` says, and checks it.
pub fn design_controller(
    plant: &DesignPlant,
    spec: &ControllerSpec,
) -> Result<Design, SynthesisError> {
    spec.validate()?;
    let t0 = Instant::now();
    // The LMI's own time, when it ran elsewhere (the page's design worker).
    let mut lmi_ms = f64::NAN;
    let dt = 1.0 / spec.sample_rate_hz;
    // A custom controller given in discrete time (it runs as given).
    let mut given_discrete = None;
    let (k, gamma_bound, h2_bound, generalized, lqg) = match spec.method {
        DesignMethod::Off => {
            return Err(SynthesisError::IllPosed(
                "method \"off\" designs no controller".into(),
            ));
        }
        DesignMethod::VelocityFeedback => {
            let (zeta, filter_hz) = spec.velocity_feedback();
            (
                velocity_feedback(plant, zeta, filter_hz)?,
                f64::NAN,
                f64::NAN,
                None,
                None,
            )
        }
        DesignMethod::Lqg => {
            let l = lqg_design(plant, spec)?;
            (
                l.continuous_equivalent()?,
                f64::NAN,
                f64::NAN,
                None,
                Some(l),
            )
        }
        DesignMethod::Hinf => {
            let (g, g0) = generalized_for(plant, spec)?;
            let g = riccati_form(g);
            let sol = hinf_riccati(&g, 1e-3, spec.backoff)?;
            let k = unnormalise(&sol.controller, g0)?;
            (k, sol.gamma, f64::NAN, Some((g, sol.controller)), None)
        }
        DesignMethod::Custom => {
            // A discrete controller runs as given; its continuous equivalent (the inverse of
            // the Tustin map) is what the checks and the Bode plot analyse, as for every design.
            let k = spec.custom_system()?;
            let k = if k.is_discrete() {
                let kc = d2c_tustin(&k)?;
                given_discrete = Some(k);
                kc
            } else {
                k
            };
            (k, f64::NAN, f64::NAN, None, None)
        }
        DesignMethod::Mixed => {
            let (g, g0) = generalized_for(plant, spec)?;
            let request = super::lmi_job::LmiRequest::new(
                &g,
                &super::lmi_job::LmiOptions {
                    backoff: spec.backoff,
                    ..Default::default()
                },
            );
            let sol = super::lmi_job::solve(&request)?;
            lmi_ms = sol.solve_ms;
            let k = unnormalise(&sol.controller, g0)?;
            (
                k,
                sol.gamma_bound,
                sol.h2_bound,
                Some((g, sol.controller)),
                None,
            )
        }
    };
    let solve_ms = (t0.elapsed().as_secs_f64() * 1e3).max(lmi_ms);
    // Achieved norms on the generalised plant (normalised controller).
    let (mut achieved_hinf, mut achieved_h2) = (f64::NAN, f64::NAN);
    if let Some((g, kn)) = &generalized {
        (achieved_hinf, achieved_h2) = g.achieved_norms(kn)?;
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
    // Tustin for the synthesised controllers; ZOH for the velocity feedback's filter (the
    // exact step of its state-variable filter).
    let how = if spec.method == DesignMethod::VelocityFeedback {
        Discretization::Zoh
    } else {
        Discretization::Tustin
    };
    let kd = match given_discrete {
        Some(given) => StateSpace {
            dt: Some(dt),
            ..given
        },
        None => c2d(&k, dt, how)?,
    };
    let check = if spec.method == DesignMethod::Custom {
        // Not designed on the reduced model: checked on the full-order plant only.
        check_loop_full_order(plant, &k, &kd)?
    } else {
        check_loop(plant, &k, &kd)?
    };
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
        discrete_spectral_radius: check.discrete_spectral_radius,
        mode_freqs_hz: check.mode_freqs_hz,
        gain_reduction_db: check.gain_reduction_db,
        solve_ms,
        generalized: generalized.map(|(g, _)| g),
        lqg,
    })
}

/// What [`check_loop`] measured of a controller on a design plant.
#[derive(Debug, Clone, PartialEq)]
pub struct LoopCheck {
    /// Spectral radius of the discrete closed loop (full-order plant, ZOH), < 1.
    pub discrete_spectral_radius: f64,
    /// Open-loop resonance frequencies of the full-order model, Hz.
    pub mode_freqs_hz: Vec<f64>,
    /// Reduction of the disturbance-to-displacement peak at each mode, dB (positive = less).
    pub gain_reduction_db: Vec<f64>,
}

/// The checks every controller passes before it runs, designed now or shipped: the
/// continuous controller `k` stabilises the reduced and the full-order plant, its discrete
/// form `kd` the ZOH-discretised full-order plant at its sample time; then the per-mode gain
/// reduction on the full-order plant. An unstable loop is an error naming which.
pub fn check_loop(
    plant: &DesignPlant,
    k: &StateSpace,
    kd: &StateSpace,
) -> Result<LoopCheck, SynthesisError> {
    continuous_stable("reduced", &plant.reduced, k)?;
    check_loop_full_order(plant, k, kd)
}

fn continuous_stable(name: &str, p: &StateSpace, k: &StateSpace) -> Result<(), SynthesisError> {
    let cl = close_loop(p, k)?;
    let abscissa = spectral_abscissa(&cl.a);
    if abscissa.is_nan() || abscissa >= 0.0 {
        return Err(SynthesisError::Unstable(format!(
            "continuous closed loop with the {name} plant is unstable (largest real part of a \
             pole {abscissa:.4} 1/s)"
        )));
    }
    Ok(())
}

/// [`check_loop`] without the reduced plant: the checks of a controller not designed on the
/// reduced model (method `custom`).
pub fn check_loop_full_order(
    plant: &DesignPlant,
    k: &StateSpace,
    kd: &StateSpace,
) -> Result<LoopCheck, SynthesisError> {
    continuous_stable("full-order", &plant.full, k)?;
    let dt = kd.dt.ok_or_else(|| {
        SynthesisError::IllPosed("the run-time controller must be discrete".into())
    })?;
    let pd = c2d(&plant.full, dt, Discretization::Zoh)?;
    let cld = close_loop(&pd, kd)?;
    let rho = spectral_radius(&cld.a);
    if rho.is_nan() || rho >= 1.0 {
        return Err(SynthesisError::Unstable(format!(
            "discrete closed loop at {:.0} Hz is unstable (spectral radius {rho:.6})",
            1.0 / dt
        )));
    }
    let (mode_freqs_hz, gain_reduction_db) = gain_reduction(&plant.full, k)?;
    Ok(LoopCheck {
        discrete_spectral_radius: rho,
        mode_freqs_hz,
        gain_reduction_db,
    })
}

/// Band-limited direct velocity feedback `u = -g v_hat` on the measurement: `v_hat` is the
/// velocity of the state-variable filter `x'' + 2 zeta_f w_f x' + w_f^2 x = w_f^2 y`
/// (`zeta_f = 0.7`, `w_f = 2 pi filter_hz`), so `K(s) = -g w_f^2 s / (s^2 + 2 zeta_f w_f s +
/// w_f^2)`. The gain adds `added_damping_ratio` to mode 1 of the reduced plant: with mode 1
/// of `G_u` close to `r / (s^2 + 2 zeta w s + w^2)`, `r = -2 zeta w^2 Im G_u(j w)` and the loop
/// `s^2 + (2 zeta w + g r) s + w^2` gives `g = 2 dzeta w / r`.
pub fn velocity_feedback(
    plant: &DesignPlant,
    added_damping_ratio: f64,
    filter_hz: f64,
) -> Result<StateSpace, SynthesisError> {
    let mode1 = crate::lti::eigenvalues(&plant.reduced.a)?
        .into_iter()
        .filter(|l| l.im > 0.0)
        .min_by(|a, b| a.norm().total_cmp(&b.norm()))
        .ok_or_else(|| SynthesisError::IllPosed("the plant has no lightly damped mode".into()))?;
    let (w, zeta) = (mode1.norm(), -mode1.re / mode1.norm());
    let g = crate::lti::FrequencyEvaluator::new(&plant.reduced)?.response_siso(w, 0, 0);
    let r = -2.0 * zeta * w * w * g.im;
    if !(r.is_finite() && r.abs() > 1e-300) {
        return Err(SynthesisError::IllPosed(
            "velocity feedback: the actuator has no authority over mode 1 (zero bias current or \
             actuator at a node)"
                .into(),
        ));
    }
    let gain = 2.0 * added_damping_ratio * w / r;
    let wf = filter_hz * std::f64::consts::TAU;
    Ok(StateSpace::new(
        DMatrix::from_row_slice(2, 2, &[0.0, 1.0, -wf * wf, -1.4 * wf]),
        DMatrix::from_row_slice(2, 1, &[0.0, wf * wf]),
        DMatrix::from_row_slice(1, 2, &[0.0, -gain]),
        DMatrix::zeros(1, 1),
        None,
    )?)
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
    g.c1 = block(&[&[&g.c1], &[&g.c2]]);
    g.d11 = block(&[&[&g.d11], &[&g.d21]]);
    g.d12 = block(&[&[&g.d12], &[&g.d22]]);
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
