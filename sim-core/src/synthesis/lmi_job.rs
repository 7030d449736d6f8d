//! An LMI synthesis as data: the request (the generalised plant and the options of
//! [`super::lmi::mixed_h2_hinf`]) and its solution, both JSON, so the solve can run elsewhere
//! (the page's Web Worker) and its result be handed back to the one design path
//! ([`super::design_controller`]), which then finishes the design exactly as natively.
//!
//! [`solve`] is what the design path calls: a solution handed back with [`supply`] for this
//! request, else the solver when this build has it (feature `lmi`), else
//! [`SynthesisError::SolveElsewhere`] carrying the request.

use std::collections::HashMap;
use std::sync::{Mutex, OnceLock};

use serde::{Deserialize, Serialize};

use super::SynthesisError;
use super::genplant::{GeneralizedPlant, GeneralizedPlantJson};
use crate::lti::{StateSpace, SysJson};

/// Where the bounded-real LMI carries `gamma^2`. Alone the two forms are equivalent
/// (`||T_inf|| < gamma`); sharing the Lyapunov matrices X, Y with the H2 LMIs they are
/// different relaxations of (4.2), and on the blade problems the output form reaches an
/// objective about three times lower (docs/model.md §6; `tests/fixtures/lmi`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum BoundedRealForm {
    /// `[.. B^T .. -gamma^2 I ; C .. D .. -I]`: the disturbance block scaled.
    GammaSquaredOnInput,
    /// `[.. B^T .. -I ; C .. D .. -gamma^2 I]`: the output block scaled (the default).
    GammaSquaredOnOutput,
}

/// Options of the LMI synthesis.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct LmiOptions {
    /// Form of the bounded-real LMI.
    pub form: BoundedRealForm,
    /// Relative back-off of the optimal gamma^2 and trace(Q) in the second stage, used only when
    /// the optimum's `I - XY` is too ill-conditioned to rebuild from (e.g. 0.05).
    pub backoff: f64,
    /// Strictness margin of the LMIs.
    pub margin: f64,
    /// Upper bound on the eigenvalues of X and Y (keeps the SDP bounded).
    pub bound: f64,
}

impl Default for LmiOptions {
    fn default() -> Self {
        Self {
            form: BoundedRealForm::GammaSquaredOnOutput,
            backoff: 0.05,
            margin: 1e-7,
            bound: 1e4,
        }
    }
}

/// Result of an LMI synthesis.
#[derive(Debug, Clone, PartialEq)]
pub struct LmiSolution {
    /// The controller `u = K y` (continuous).
    pub controller: StateSpace,
    /// Guaranteed Hinf bound gamma of the reconstructed controller.
    pub gamma_bound: f64,
    /// Guaranteed H2 bound `sqrt(trace(Q))`.
    pub h2_bound: f64,
    /// Optimal objective `alpha gamma^2 + beta trace(Q)` of the LMIs.
    pub objective: f64,
    /// Condition number of `I - XY` used in the reconstruction.
    pub cond_i_minus_xy: f64,
    /// Clarabel iterations (both solves).
    pub iterations: u32,
    /// Wall time of the solve where it ran, ms.
    pub solve_ms: f64,
}

/// An LMI synthesis to run: the generalised plant and the options.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LmiRequest {
    /// The generalised plant (normalised, as the design path builds it).
    pub plant: GeneralizedPlantJson,
    /// The solver options.
    pub options: LmiOptions,
}

impl LmiRequest {
    /// The request of a synthesis of `g` with `options`.
    pub fn new(g: &GeneralizedPlant, options: &LmiOptions) -> Self {
        Self {
            plant: g.to_json(),
            options: *options,
        }
    }

    /// The request as JSON text (also the key of [`supply`]).
    pub fn to_json_text(&self) -> String {
        serde_json::to_string(self).unwrap_or_default()
    }
}

/// JSON form of an [`LmiSolution`] (what the worker sends back).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LmiSolutionJson {
    /// The controller, as `bladesim lti`'s SYS.json.
    pub controller: SysJson,
    /// See [`LmiSolution::gamma_bound`].
    pub gamma_bound: f64,
    /// See [`LmiSolution::h2_bound`].
    pub h2_bound: f64,
    /// See [`LmiSolution::objective`].
    pub objective: f64,
    /// See [`LmiSolution::cond_i_minus_xy`].
    pub cond_i_minus_xy: f64,
    /// See [`LmiSolution::iterations`].
    pub iterations: u32,
    /// See [`LmiSolution::solve_ms`].
    pub solve_ms: f64,
}

impl LmiSolution {
    /// The JSON form.
    pub fn to_json(&self) -> LmiSolutionJson {
        LmiSolutionJson {
            controller: self.controller.to_json(),
            gamma_bound: self.gamma_bound,
            h2_bound: self.h2_bound,
            objective: self.objective,
            cond_i_minus_xy: self.cond_i_minus_xy,
            iterations: self.iterations,
            solve_ms: self.solve_ms,
        }
    }

    /// From the JSON form, checking the controller's dimensions.
    pub fn from_json(j: &LmiSolutionJson) -> Result<Self, SynthesisError> {
        Ok(Self {
            controller: j.controller.to_state_space()?,
            gamma_bound: j.gamma_bound,
            h2_bound: j.h2_bound,
            objective: j.objective,
            cond_i_minus_xy: j.cond_i_minus_xy,
            iterations: j.iterations,
            solve_ms: j.solve_ms,
        })
    }
}

fn supplied() -> &'static Mutex<HashMap<String, LmiSolution>> {
    static S: OnceLock<Mutex<HashMap<String, LmiSolution>>> = OnceLock::new();
    S.get_or_init(|| Mutex::new(HashMap::new()))
}

static OBSERVER: Mutex<Option<fn(u32)>> = Mutex::new(None);
static ITERATIONS: std::sync::atomic::AtomicU32 = std::sync::atomic::AtomicU32::new(0);

/// Sets the function told the running count of solver iterations of the LMI syntheses of this
/// process (the page's design worker posts it as progress); `None` stops telling.
pub fn set_progress_observer(observer: Option<fn(u32)>) {
    if let Ok(mut o) = OBSERVER.lock() {
        *o = observer;
    }
}

/// Counts one solver iteration (called by the solver's per-iteration callback).
pub fn report_iteration(_iteration_of_this_solve: u32) {
    let n = ITERATIONS.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1;
    if let Some(f) = OBSERVER.lock().ok().and_then(|o| *o) {
        f(n);
    }
}

/// Hands back the solution of `request` solved elsewhere; the next [`solve`] of the same
/// request returns it.
pub fn supply(request: &LmiRequest, solution: LmiSolution) {
    if let Ok(mut s) = supplied().lock() {
        s.insert(request.to_json_text(), solution);
    }
}

/// The solution of `request`: handed back by [`supply`], else solved here when this build has
/// the solver, else [`SynthesisError::SolveElsewhere`] with the request.
pub fn solve(request: &LmiRequest) -> Result<LmiSolution, SynthesisError> {
    if let Some(s) = supplied()
        .lock()
        .ok()
        .and_then(|s| s.get(&request.to_json_text()).cloned())
    {
        return Ok(s);
    }
    solve_here(request)
}

/// Solves `request` with this build's solver.
#[cfg(feature = "lmi")]
pub fn solve_here(request: &LmiRequest) -> Result<LmiSolution, SynthesisError> {
    let t0 = web_time::Instant::now();
    let g = GeneralizedPlant::from_json(&request.plant)?;
    let mut s = super::lmi::mixed_h2_hinf(&g, &request.options)?;
    s.solve_ms = t0.elapsed().as_secs_f64() * 1e3;
    Ok(s)
}

/// Without the solver: the request goes back to the caller to be solved elsewhere.
#[cfg(not(feature = "lmi"))]
pub fn solve_here(request: &LmiRequest) -> Result<LmiSolution, SynthesisError> {
    Err(SynthesisError::SolveElsewhere(Box::new(request.clone())))
}

/// A request as JSON text to the solution as JSON text, or `{"error": "..."}`: the Web
/// Worker's entry point (solved with this build's solver).
pub fn solve_json_text(request: &str) -> String {
    ITERATIONS.store(0, std::sync::atomic::Ordering::Relaxed);
    let out = serde_json::from_str::<LmiRequest>(request)
        .map_err(|e| SynthesisError::IllPosed(format!("LMI request: {e}")))
        .and_then(|r| solve_here(&r));
    match out {
        Ok(s) => serde_json::to_string(&s.to_json()).unwrap_or_default(),
        Err(e) => serde_json::json!({ "error": e.to_string() }).to_string(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::DMatrix;

    fn request() -> LmiRequest {
        let one = |v: f64| DMatrix::from_element(1, 1, v);
        let g = GeneralizedPlant {
            a: one(-1.0),
            b1: one(1.0),
            b2: one(1.0),
            c1: one(1.0),
            d11: one(0.0),
            d12: one(0.1),
            c2: one(1.0),
            d21: one(0.0),
            d22: one(0.1),
            cy: one(1.0),
            dy1: one(0.1),
            alpha: 1.0,
            beta: 0.01,
        };
        LmiRequest::new(&g, &LmiOptions::default())
    }

    #[test]
    fn a_supplied_solution_is_returned_for_its_request_only() {
        let r = request();
        let sol = LmiSolution {
            controller: StateSpace::gain(-2.5),
            gamma_bound: 0.5,
            h2_bound: 0.25,
            objective: 0.3,
            cond_i_minus_xy: 3.0,
            iterations: 17,
            solve_ms: 12.0,
        };
        supply(&r, sol.clone());
        assert_eq!(solve(&r).ok(), Some(sol));
        let mut other = r.clone();
        other.options.backoff = 0.1;
        // Not supplied: solved here (feature `lmi`) or sent back, never the other's solution.
        match solve(&other) {
            Ok(s) => assert_ne!(s.iterations, 17),
            Err(SynthesisError::SolveElsewhere(req)) => assert_eq!(*req, other),
            Err(e) => panic!("unexpected {e}"),
        }
    }

    #[test]
    fn requests_and_solutions_round_trip_through_json() {
        let r = request();
        let back: LmiRequest = serde_json::from_str(&r.to_json_text()).expect("request JSON");
        assert_eq!(back, r);
        let bad = solve_json_text("{\"plant\": 3}");
        assert!(
            bad.contains("\"error\"") && bad.contains("LMI request"),
            "{bad}"
        );
    }
}
