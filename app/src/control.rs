//! The app's side of the controllers, a thin adapter over sim-core's design service
//! (`sim_core::scenario::design`): the user's choice goes into the run's scenario
//! ([`Scenario::with_controller`]), the service makes and checks the controller (shipped or
//! live, limits and estimators, one cache), and the app only runs a long synthesis (a mixed LMI
//! without a usable shipped design) on a worker thread natively or in the page's design worker
//! ([`crate::design_worker`]), and labels the result.

use std::collections::HashMap;
use std::sync::{Arc, OnceLock};

use sim_core::scenario::Scenario;
use sim_core::scenario::design::{ControllerDesign, DesignSource, design_if_fast};
use sim_core::synthesis::DesignMethod;

use crate::settings::{MethodLabels, design_label};

/// Result of a design: the checked design (`None`: no controller) or a readable error.
pub type DesignResult = Result<Option<Arc<ControllerDesign>>, String>;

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

/// What a cancelled design reports.
pub const CANCELLED: &str = "design cancelled";

#[cfg(not(target_arch = "wasm32"))]
fn run(sc: &Scenario) -> DesignResult {
    sim_core::scenario::design::design(sc).map_err(|e| e.to_string())
}

/// The design jobs of one model, a value its owner holds (no process-wide state): the ones
/// running on a worker (thread or the page's design worker), by scenario, so a second request
/// joins the first and a switch cancels the ones no longer wanted.
#[derive(Debug, Default)]
pub struct Jobs {
    running: HashMap<String, Arc<OnceLock<DesignResult>>>,
}

impl Jobs {
    /// Starts the design of the scenario's controller: at once when it is fast or cached
    /// ([`Job::Ready`]); a long synthesis (a mixed LMI without a usable shipped design) runs on
    /// a worker thread natively and in the page's design worker on the web ([`Job::Pending`]).
    pub fn start(&mut self, sc: &Scenario) -> Job {
        match design_if_fast(sc, false) {
            Ok(Some(d)) => return Job::Ready(Ok(d)),
            Err(e) => return Job::Ready(Err(e.to_string())),
            Ok(None) => {}
        }
        self.forget_finished();
        let key = job_key(sc);
        if let Some(slot) = self.running.get(&key) {
            return Job::Pending(slot.clone());
        }
        let slot = Arc::new(OnceLock::new());
        self.running.insert(key, slot.clone());
        #[cfg(target_arch = "wasm32")]
        {
            let out = slot.clone();
            crate::design_worker::start(
                sc,
                Box::new(move |r| {
                    let _ = out.set(r);
                }),
            );
        }
        #[cfg(not(target_arch = "wasm32"))]
        {
            let (sc, out) = (sc.clone(), slot.clone());
            WORKER_THREADS.fetch_add(1, std::sync::atomic::Ordering::SeqCst);
            let spawned = std::thread::Builder::new()
                .name("bladesim-design".into())
                .spawn(move || {
                    // A cancelled design's slot is filled already: the result goes unheard.
                    let _ = out.set(run(&sc));
                    WORKER_THREADS.fetch_sub(1, std::sync::atomic::Ordering::SeqCst);
                });
            if let Err(e) = spawned {
                WORKER_THREADS.fetch_sub(1, std::sync::atomic::Ordering::SeqCst);
                let _ = slot.set(Err(format!("design: could not start a worker thread: {e}")));
            }
        }
        Job::Pending(slot)
    }

    /// Cancels the running designs that no longer apply: those of a scenario not in `wanted`
    /// (a switch of controller, weights, preset or blade), so only the latest requests run. In
    /// the page one design worker runs them all: when any must go it is stopped, and the
    /// designs still wanted start anew on their next [`Self::start`].
    pub fn cancel_stale(&mut self, wanted: &[Scenario]) {
        self.forget_finished();
        let keep: Vec<String> = wanted.iter().map(job_key).collect();
        let stale: Vec<String> = self
            .running
            .keys()
            .filter(|k| !keep.contains(k))
            .cloned()
            .collect();
        if stale.is_empty() {
            return;
        }
        #[cfg(target_arch = "wasm32")]
        {
            self.cancel();
        }
        #[cfg(not(target_arch = "wasm32"))]
        for k in stale {
            if let Some(slot) = self.running.remove(&k) {
                let _ = slot.set(Err(CANCELLED.to_owned()));
            }
        }
    }

    /// Cancels the designs still running: their jobs report [`CANCELLED`] (natively the thread
    /// finishes unheard; on the web the design worker is stopped and made anew on the next
    /// design).
    pub fn cancel(&mut self) {
        #[cfg(target_arch = "wasm32")]
        crate::design_worker::stop();
        for (_, slot) in self.running.drain() {
            let _ = slot.set(Err(CANCELLED.to_owned()));
        }
    }

    /// Drops the jobs that have their result (their holders keep the slot).
    fn forget_finished(&mut self) {
        self.running.retain(|_, slot| slot.get().is_none());
    }
}

/// The key of a scenario's design job: its plant and its controller section.
fn job_key(sc: &Scenario) -> String {
    format!(
        "{}|{}",
        serde_json::to_string(&sc.plant_spec()).unwrap_or_default(),
        serde_json::to_string(&sc.controller).unwrap_or_default()
    )
}

/// Native design threads still running (a cancelled one runs to its end unheard).
#[cfg(not(target_arch = "wasm32"))]
static WORKER_THREADS: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);

/// Native design threads still running (tests wait for them before the process ends).
#[cfg(not(target_arch = "wasm32"))]
pub fn running_worker_threads() -> usize {
    WORKER_THREADS.load(std::sync::atomic::Ordering::SeqCst)
}

/// Progress of a design in the page's design worker: solver iterations so far (`None`
/// natively, or when none runs).
pub fn progress_iterations() -> Option<u32> {
    #[cfg(target_arch = "wasm32")]
    {
        crate::design_worker::progress()
    }
    #[cfg(not(target_arch = "wasm32"))]
    {
        None
    }
}

/// Title: "H2/Hinf Design 1", "Hinf (Riccati), weights of Design 2", "Switching LQG ...".
pub fn title(d: &ControllerDesign) -> String {
    match d.method {
        DesignMethod::Mixed => design_label(d.design),
        DesignMethod::Hinf => format!("Hinf (Riccati), weights of Design {}", d.design),
        DesignMethod::Lqg if d.positive_current => {
            "Switching LQG (positive current, no bias)".to_owned()
        }
        DesignMethod::Lqg => "LQG (linear about the bias current)".to_owned(),
        m => m.label().to_owned(),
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

/// Where it comes from: "shipped design assets/controllers/x.json ..." or "designed live ...".
pub fn source(d: &ControllerDesign) -> String {
    match &d.source {
        DesignSource::Shipped(n) => format!(
            "shipped design assets/controllers/{n}.json (solved in {} when made)",
            fmt_ms(d.solve_ms)
        ),
        DesignSource::Live if d.method == DesignMethod::Custom => format!(
            "your controller ({} states), checked on the full-order plant",
            d.discrete.nstates()
        ),
        DesignSource::Live => format!("designed live in {}", fmt_ms(d.solve_ms)),
    }
}

/// One line a student reads: the peak reduction at modes 1 to 3 (the Bode's numbers).
pub fn reductions(d: &ControllerDesign) -> String {
    let mut parts = Vec::new();
    for (i, (f, r)) in d
        .mode_freqs_hz
        .iter()
        .zip(&d.gain_reduction_db)
        .take(3)
        .enumerate()
    {
        parts.push(format!("mode {} ({f:.1} Hz) {:+.1} dB", i + 1, -r));
    }
    if parts.is_empty() {
        return String::new();
    }
    format!("peak reduction: {}", parts.join(", "))
}

/// The solver's line (behind a "details" fold): norms and bounds, and the command limits.
pub fn norms(d: &ControllerDesign) -> String {
    let mut parts = Vec::new();
    for (name, v) in [
        ("gamma bound", d.gamma_bound),
        ("achieved ||T_inf||", d.achieved_hinf),
        ("H2 bound", d.h2_bound),
        ("achieved ||T_2||", d.achieved_h2),
    ] {
        if v.is_finite() {
            parts.push(format!("{name} {v:.3}"));
        }
    }
    let (lo, hi) = d.command_limits;
    if lo.is_finite() || hi.is_finite() {
        parts.push(format!("command limited to {lo:.2} .. {hi:.2}"));
    }
    parts.join(", ")
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::settings::{BladeConfig, Settings};
    use sim_core::scenario::design::design;

    fn scenario(controller: DesignMethod, weights: bool) -> Scenario {
        edited(controller, weights, 1.01)
    }

    /// The MR patch's scenario with `controller`; with `weights`, its design's epsilon times
    /// `factor` (edited weights: never from a shipped file).
    fn edited(controller: DesignMethod, weights: bool, factor: f64) -> Scenario {
        let mut s = Settings {
            blade: BladeConfig::MrPatch,
            controller,
            ..Settings::default()
        };
        if weights {
            // Edited weights: never from a shipped file.
            let sc = crate::engine::scenario(&s, s.blade).expect("scenario");
            let d = design(&sc).expect("design").expect("a controller");
            s.weights = d.weights.map(|mut w| {
                w.epsilon *= factor;
                w
            });
        }
        crate::engine::scenario(&s, s.blade).expect("scenario")
    }

    #[test]
    fn fast_designs_are_ready_and_a_live_lmi_runs_on_one_worker_thread() {
        // The jobs are a value the test holds, as the model holds its own.
        let mut jobs = Jobs::default();
        // Riccati Hinf: milliseconds, at once; the second request comes from the cache.
        let sc = scenario(DesignMethod::Hinf, false);
        let (Job::Ready(Ok(Some(a))), Job::Ready(Ok(Some(b)))) = (jobs.start(&sc), jobs.start(&sc))
        else {
            panic!("Hinf designs at once");
        };
        assert!(Arc::ptr_eq(&a, &b), "second request from sim-core's cache");
        // The shipped mixed design: at once.
        let sc = scenario(DesignMethod::Mixed, false);
        let Job::Ready(Ok(Some(d))) = jobs.start(&sc) else {
            panic!("the shipped mixed design is fast");
        };
        assert!(matches!(d.source, DesignSource::Shipped(_)));
        // Edited mixed weights: an LMI on a worker thread; a second request joins it.
        let sc = scenario(DesignMethod::Mixed, true);
        assert_eq!(sc.controller.shipped, None);
        let (Job::Pending(x), Job::Pending(y)) = (jobs.start(&sc), jobs.start(&sc)) else {
            panic!("a live LMI runs on a worker thread");
        };
        assert!(Arc::ptr_eq(&x, &y), "one worker per design");
        // Another edit while it runs: the first request no longer applies and is cancelled at
        // once (issue 28 item 6); the latest runs on.
        let sc2 = edited(DesignMethod::Mixed, true, 1.02);
        let Job::Pending(z) = jobs.start(&sc2) else {
            panic!("a second live LMI");
        };
        jobs.cancel_stale(std::slice::from_ref(&sc2));
        assert!(
            matches!(x.get(), Some(Err(e)) if e == CANCELLED),
            "the stale design is cancelled: {:?}",
            x.get()
        );
        assert!(z.get().is_none(), "the latest design still runs");
        jobs.cancel_stale(std::slice::from_ref(&sc2));
        assert!(z.get().is_none(), "a wanted design is never cancelled");
        let x = z;
        // Wait for the worker: a test process that exits while the LMI runs tears down the
        // BLAS and thread pools under it (a SIGSEGV after every test had passed, seen in CI).
        let t0 = std::time::Instant::now();
        while x.get().is_none() {
            assert!(
                t0.elapsed().as_secs() < 300,
                "the worker's LMI never finished"
            );
            std::thread::sleep(std::time::Duration::from_millis(20));
        }
        let done = x.get().expect("filled");
        assert!(
            matches!(done, Ok(Some(d)) if d.source == DesignSource::Live),
            "{done:?}"
        );
        while running_worker_threads() > 0 {
            assert!(t0.elapsed().as_secs() < 300, "a cancelled LMI never ended");
            std::thread::sleep(std::time::Duration::from_millis(20));
        }
    }

    #[test]
    fn labels_say_what_runs_and_where_it_came_from() {
        let sc = scenario(DesignMethod::Mixed, false);
        let d = design(&sc).expect("design").expect("a controller");
        assert_eq!(title(&d), "H2/Hinf Design 1");
        assert!(
            source(&d).starts_with("shipped design assets/controllers/mr-patch-h2hinf.mixed.json")
        );
        let n = norms(&d);
        assert!(
            n.contains("gamma bound") && n.contains("command limited to -2.00"),
            "{n}"
        );
        // what the class reads: the peak reductions, no solver data
        let r = reductions(&d);
        assert!(
            r.starts_with("peak reduction: mode 1") && !r.contains("gamma"),
            "{r}"
        );
    }
}
