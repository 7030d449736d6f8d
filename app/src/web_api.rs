//! The JavaScript API `window.bladesim` (wasm32 only), for the browser tests and for teaching
//! pages that embed the simulator.
//!
//! Installed when the wasm module is initialised, over the app's shared handle
//! [`crate::shared::global`]:
//!
//! - `bladesim.state()` -> JSON string, the app's `StateSnapshot` (simulated time, tip
//!   displacement, RMS over the last second, blade/actuator/controller, air speed, frame time,
//!   error, ...; see `app/src/shared.rs`).
//! - `bladesim.set(json)` -> `""` on success, otherwise a readable error naming the field, the
//!   value and what is allowed (the app's `Settings::patched`). Accepts a JSON string or a
//!   plain object. A bad patch changes nothing.
//! - `bladesim.version` (the crate version), `bladesim.shareUrl()` (the page URL with the
//!   settings in its fragment, which the app keeps current).
//! - `bladesim.csv()` -> the main run's recorded samples as CSV, as the page's export writes
//!   them and `bladesim simulate --csv` does for the same scenario.
//! - `bladesim.benchmark(preset, sim_seconds)` -> JSON string: runs the `sim_core` scenario
//!   flat out in this thread and reports the real-time factor (the web budget); a short run
//!   goes on until the clock has ticked 2 ms (`sim_s` says how long it ran), and a run that
//!   would block the page more than a second is refused.
//! - `bladesim.debugPanic()`: panics on purpose (the browser test that a panic shows a
//!   readable message in the page instead of a frozen canvas).
//!
//! A panic hook calls the page's `window.bladesimPanic(message)` (index.html shows it).

use wasm_bindgen::closure::Closure;
use wasm_bindgen::prelude::*;

/// Calls `window[name](arg)` if the page defines that function (index.html does).
fn call_page(name: &str, arg: &str) {
    let Some(window) = web_sys::window() else {
        return;
    };
    if let Ok(f) = js_sys::Reflect::get(&window, &JsValue::from_str(name))
        && let Some(f) = f.dyn_ref::<js_sys::Function>()
    {
        let _ = f.call1(&JsValue::NULL, &JsValue::from_str(arg));
    }
}

/// Shows panics in the page at once (index.html also polls `WebHandle::has_panicked`).
/// eframe's `WebRunner` installs its own hook later, which logs to the console and chains to
/// this one; before that, this hook logs too.
fn install_panic_hook() {
    std::panic::set_hook(Box::new(|info| {
        let msg = info.to_string();
        web_sys::console::error_1(&JsValue::from_str(&msg));
        call_page("bladesimPanic", &msg);
    }));
}

/// Milliseconds from the page's monotonic clock.
fn now_ms() -> f64 {
    web_sys::window()
        .and_then(|w| w.performance())
        .map_or_else(js_sys::Date::now, |p| p.now())
}

/// Whether the page draws through egui's glow painter: `?renderer=glow`, or a software
/// rasteriser without `?renderer=webgl2|webgpu` (the page's glue sets
/// `bladesimGraphics.software`). On software WebGL a full-screen fill costs egui-wgpu about
/// five times what it costs glow (docs/web.md); the blade view then uses its CPU painter.
pub fn use_glow_painter() -> bool {
    let search = web_sys::window()
        .and_then(|w| w.location().search().ok())
        .unwrap_or_default();
    if search.contains("renderer=glow") {
        return true;
    }
    if search.contains("renderer=webgl2") || search.contains("renderer=webgpu") {
        return false;
    }
    web_sys::window()
        .and_then(|w| js_sys::Reflect::get(&w, &"bladesimGraphics".into()).ok())
        .and_then(|g| js_sys::Reflect::get(&g, &"software".into()).ok())
        .and_then(|v| v.as_bool())
        .unwrap_or(false)
}

/// Which wgpu backends the app should try: `?renderer=webgl2` or `?renderer=webgpu` in the page
/// URL forces one; otherwise WebGPU where the browser offers it, WebGL2 as the fallback.
pub fn wgpu_backends() -> eframe::wgpu::Backends {
    let search = web_sys::window()
        .and_then(|w| w.location().search().ok())
        .unwrap_or_default();
    if search.contains("renderer=webgl2") {
        eframe::wgpu::Backends::GL
    } else if search.contains("renderer=webgpu") {
        eframe::wgpu::Backends::BROWSER_WEBGPU
    } else {
        eframe::wgpu::Backends::BROWSER_WEBGPU | eframe::wgpu::Backends::GL
    }
}

/// `bladesim.set` argument as JSON text: a string as it is, anything else through
/// `JSON.stringify`. Any JavaScript value gives text or an error, never a throw: `undefined`,
/// functions and symbols stringify to `undefined`, BigInts and cyclic objects throw.
fn json_arg(arg: &JsValue) -> Result<String, String> {
    const EXPECTED: &str =
        "expected a settings object like {\"air_speed_m_s\": 12} or its JSON text";
    if let Some(s) = arg.as_string() {
        return Ok(s);
    }
    if arg.is_undefined() || arg.is_function() || arg.is_symbol() || arg.is_bigint() {
        let kind = arg.js_typeof().as_string().unwrap_or_default();
        return Err(format!("bladesim.set: got {kind}; {EXPECTED}"));
    }
    match js_sys::JSON::stringify(arg) {
        Ok(text) => JsValue::from(text)
            .as_string()
            .ok_or_else(|| format!("bladesim.set: the argument has no JSON form; {EXPECTED}")),
        Err(_) => Err(format!(
            "bladesim.set: the argument cannot be written as JSON (a BigInt or a cycle); {EXPECTED}"
        )),
    }
}

/// `bladesim.benchmark(preset, sim_seconds)`: the real-time factor of a `sim_core` scenario.
/// Arguments of any JavaScript type are checked ([`crate::shared::benchmark_args`]).
fn benchmark(preset: &JsValue, sim_seconds: &JsValue) -> String {
    match crate::shared::benchmark_args(preset.as_string(), sim_seconds.as_f64())
        .and_then(|(p, s)| run_benchmark(&p, s))
    {
        Ok(v) => v.to_string(),
        Err(e) => serde_json::json!({ "error": crate::elide::elide_input(&e) }).to_string(),
    }
}

/// Longest a benchmark may block the page, ms: a run that would take longer is refused.
const MAX_BLOCK_MS: f64 = 1000.0;
/// Shortest wall time a benchmark measures, ms: a short run goes on until the clock has ticked
/// this much, so the factor is never 0 / 0.
const MIN_WALL_MS: f64 = 2.0;

fn run_benchmark(preset: &str, sim_seconds: f64) -> Result<serde_json::Value, String> {
    use sim_core::scenario::Scenario;
    let scenario = Scenario::preset(preset).map_err(|e| e.to_string())?;
    let (sim, mut state) = scenario.build().map_err(|e| e.to_string())?;
    let dt_s = sim.plant_dt_s();
    let wanted = (sim_seconds / dt_s).round().max(1.0) as u64;
    // A pilot of the first steps tells how long the whole would block the page.
    let pilot = wanted.min(2000);
    let t0 = now_ms();
    let mut sum_sq = 0.0;
    let mut steps = 0u64;
    loop {
        let out = sim.step(&mut state);
        sum_sq += out.tip_m * out.tip_m;
        steps += 1;
        if steps == pilot && pilot < wanted {
            let per_step_ms = (now_ms() - t0) / steps as f64;
            let estimate_ms = per_step_ms * wanted as f64;
            if estimate_ms > MAX_BLOCK_MS {
                return Err(format!(
                    "benchmark: {sim_seconds} simulated s of `{preset}` would block the page about \
                     {:.1} s (allowed up to {:.0} s): ask for at most {:.0} s",
                    estimate_ms * 1e-3,
                    MAX_BLOCK_MS * 1e-3,
                    (sim_seconds * MAX_BLOCK_MS / estimate_ms).floor().max(0.01)
                ));
            }
        }
        // Past the wanted steps the clock is read every 64 steps until it has ticked.
        if steps >= wanted && (steps - wanted).is_multiple_of(64) && now_ms() - t0 >= MIN_WALL_MS {
            break;
        }
    }
    let wall_ms = now_ms() - t0;
    let sim_s = steps as f64 * dt_s;
    Ok(serde_json::json!({
        "preset": preset,
        "steps": steps,
        "sim_s": sim_s,
        "wall_ms": wall_ms,
        "real_time_factor": sim_s / (wall_ms * 1e-3),
        "tip_rms_m": (sum_sq / steps as f64).sqrt(),
    }))
}

fn install_js_api() -> Result<(), JsValue> {
    let window = web_sys::window().ok_or("no window")?;
    let api = js_sys::Object::new();
    let put = |k: &str, v: &JsValue| js_sys::Reflect::set(&api, &JsValue::from_str(k), v);

    let state = Closure::<dyn Fn() -> String>::new(|| crate::shared::global().state_json());
    put("state", &state.into_js_value())?;

    let set = Closure::<dyn Fn(JsValue) -> String>::new(|arg: JsValue| {
        match json_arg(&arg).and_then(|json| crate::shared::global().set_json(&json)) {
            Ok(()) => String::new(),
            Err(e) => e,
        }
    });
    put("set", &set.into_js_value())?;

    let csv = Closure::<dyn Fn() -> String>::new(|| crate::shared::global().csv());
    put("csv", &csv.into_js_value())?;

    let share = Closure::<dyn Fn() -> String>::new(|| {
        web_sys::window()
            .and_then(|w| w.location().href().ok())
            .unwrap_or_default()
    });
    put("shareUrl", &share.into_js_value())?;

    let bench =
        Closure::<dyn Fn(JsValue, JsValue) -> String>::new(|preset: JsValue, s: JsValue| {
            benchmark(&preset, &s)
        });
    put("benchmark", &bench.into_js_value())?;

    let debug_panic = Closure::<dyn Fn()>::new(|| {
        panic!("bladesim.debugPanic() was called (test of the crash message)");
    });
    put("debugPanic", &debug_panic.into_js_value())?;

    put("version", &JsValue::from_str(env!("CARGO_PKG_VERSION")))?;
    js_sys::Reflect::set(&window, &JsValue::from_str("bladesim"), &api)?;
    Ok(())
}

/// Runs when the wasm module is initialised: installs the panic hook and `window.bladesim`.
#[wasm_bindgen(start)]
pub fn install() {
    install_panic_hook();
    if let Err(e) = install_js_api() {
        web_sys::console::error_1(&JsValue::from_str(&format!(
            "bladesim: could not install window.bladesim: {e:?}"
        )));
    }
}
