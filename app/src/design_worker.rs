//! The page's design worker (web only): a mixed H2/Hinf design whose LMI this build cannot
//! solve (the page's bundle has no solver) sends the LMI request to `web/design-worker.js`, a
//! Web Worker running sim-core's solver module; the solution comes back, is handed to the
//! design service ([`lmi_job::supply`]) and the design is finished by the same path as natively
//! (the design service again). The page keeps drawing meanwhile. The caller (the app's design
//! jobs) hands in what to do with the result, so this module imports nothing of the app.

use std::cell::{Cell, RefCell};
use std::collections::HashMap;
use std::sync::Arc;

use sim_core::scenario::design::{ControllerDesign, design};
use sim_core::scenario::{Scenario, ScenarioError};
use sim_core::synthesis::lmi_job::{self, LmiRequest, LmiSolution, LmiSolutionJson};
use wasm_bindgen::JsCast;
use wasm_bindgen::prelude::*;

/// A design's result: the checked design (`None`: no controller) or a readable error.
pub type DesignResult = Result<Option<Arc<ControllerDesign>>, String>;

/// What the caller does with a design's result.
pub type Done = Box<dyn FnOnce(DesignResult)>;

fn run(sc: &Scenario) -> DesignResult {
    design(sc).map_err(|e| e.to_string())
}

/// The worker script, next to index.html.
const WORKER_URL: &str = "./design-worker.js";

struct Waiting {
    scenario: Scenario,
    request: LmiRequest,
    done: Done,
}

type OnMessage = Closure<dyn FnMut(web_sys::MessageEvent)>;

thread_local! {
    static WORKER: RefCell<Option<(web_sys::Worker, OnMessage)>> = const { RefCell::new(None) };
    static WAITING: RefCell<HashMap<u32, Waiting>> = RefCell::new(HashMap::new());
    static NEXT_ID: Cell<u32> = const { Cell::new(1) };
    static PROGRESS: Cell<Option<u32>> = const { Cell::new(None) };
}

/// Designs `sc` and calls `done` with the result: at once when no LMI is left to solve, else
/// when the worker has solved it.
pub fn start(sc: &Scenario, done: Done) {
    let request = match design(sc) {
        Ok(d) => return done(Ok(d)),
        Err(ScenarioError::Design(e)) => match e.solve_elsewhere() {
            Some(r) => r.clone(),
            None => return done(Err(e.to_string())),
        },
        Err(e) => return done(Err(e.to_string())),
    };
    let id = NEXT_ID.with(|n| {
        let id = n.get();
        n.set(id.wrapping_add(1).max(1));
        id
    });
    if let Err(e) = post(id, &request) {
        return done(Err(format!("design worker: {e}")));
    }
    PROGRESS.with(|p| p.set(Some(0)));
    WAITING.with(|w| {
        w.borrow_mut().insert(
            id,
            Waiting {
                scenario: sc.clone(),
                request,
                done,
            },
        );
    });
}

/// Stops the worker (cancel): what it was solving is dropped; the next design makes a new one.
pub fn stop() {
    if let Some((w, _)) = WORKER.with(|w| w.borrow_mut().take()) {
        w.terminate();
    }
    WAITING.with(|w| w.borrow_mut().clear());
    PROGRESS.with(|p| p.set(None));
}

/// Solver iterations so far of the design the worker runs (`None` when none runs).
pub fn progress() -> Option<u32> {
    PROGRESS.with(Cell::get)
}

fn post(id: u32, request: &LmiRequest) -> Result<(), String> {
    let msg = js_sys::Object::new();
    let set =
        |k: &str, v: JsValue| js_sys::Reflect::set(&msg, &JsValue::from_str(k), &v).map(|_| ());
    set("id", JsValue::from(id)).map_err(js_text)?;
    set("request", JsValue::from_str(&request.to_json_text())).map_err(js_text)?;
    WORKER.with(|cell| {
        let mut cell = cell.borrow_mut();
        if cell.is_none() {
            *cell = Some(new_worker()?);
        }
        let (w, _) = cell.as_ref().ok_or("no worker")?;
        w.post_message(&msg).map_err(js_text)
    })
}

fn new_worker() -> Result<(web_sys::Worker, OnMessage), String> {
    let opts = web_sys::WorkerOptions::new();
    opts.set_type(web_sys::WorkerType::Module);
    let w = web_sys::Worker::new_with_options(WORKER_URL, &opts).map_err(js_text)?;
    let on = Closure::<dyn FnMut(web_sys::MessageEvent)>::new(on_message);
    w.set_onmessage(Some(on.as_ref().unchecked_ref()));
    Ok((w, on))
}

fn on_message(ev: web_sys::MessageEvent) {
    let data = ev.data();
    let get = |k: &str| js_sys::Reflect::get(&data, &JsValue::from_str(k)).ok();
    let Some(id) = get("id").and_then(|v| v.as_f64()) else {
        return;
    };
    let id = id as u32;
    if let Some(n) = get("progress").and_then(|v| v.as_f64()) {
        PROGRESS.with(|p| p.set(Some(n as u32)));
        return;
    }
    let Some(answer) = get("answer").and_then(|v| v.as_string()) else {
        return;
    };
    // A cancelled design's answer finds nobody waiting.
    let Some(w) = WAITING.with(|m| m.borrow_mut().remove(&id)) else {
        return;
    };
    let result = solution(&answer).and_then(|s| {
        lmi_job::supply(&w.request, s);
        run(&w.scenario)
    });
    (w.done)(result);
    if WAITING.with(|m| m.borrow().is_empty()) {
        PROGRESS.with(|p| p.set(None));
    }
}

/// The worker's answer: a solution, or its error.
fn solution(answer: &str) -> Result<LmiSolution, String> {
    match serde_json::from_str::<LmiSolutionJson>(answer) {
        Ok(j) => LmiSolution::from_json(&j).map_err(|e| e.to_string()),
        Err(_) => Err(serde_json::from_str::<serde_json::Value>(answer)
            .ok()
            .and_then(|v| v.get("error")?.as_str().map(str::to_owned))
            .unwrap_or_else(|| format!("design worker: unreadable answer {:.100}", answer))),
    }
}

fn js_text(v: JsValue) -> String {
    v.as_string()
        .or_else(|| js_sys::JSON::stringify(&v).ok().map(String::from))
        .unwrap_or_else(|| "JavaScript error".to_owned())
}
