//! The JavaScript API `window.bladesim` and the web start-up glue.
//!
//! The app and this module meet at one shared handle, [`Bridge`]: every frame the app drains the
//! [`Command`]s queued by JavaScript and publishes a [`Snapshot`] of what it shows. JavaScript
//! sees (wasm32 only, installed by [`start_web`]):
//!
//! - `bladesim.state()` -> JSON string: the last [`Snapshot`] plus frame statistics measured
//!   here (`frames`, `fps`, `frame_interval_ms`, `first_frame_ms`), `renderer`, `version`.
//! - `bladesim.set(json)` -> `""` on success, otherwise a readable error naming the field, the
//!   value and what is allowed. Keys: `air_speed_m_s` (0 to 20 m/s), `controller`, `blade`,
//!   `preset` (one of the ids the app lists in `state().controllers` etc.), `paused`,
//!   `all_panels` (bool). A patch is checked whole before anything is applied.
//! - `bladesim.version`, `bladesim.shareUrl()`, `bladesim.benchmark(sim_seconds)`.
//!
//! The settings that `set` accepts (except `paused` and `all_panels`) persist across reloads
//! (localStorage) and travel in the page URL (`#s=<json>`), so a copied link restores them.
//!
//! The bridge itself has no web dependency, so native tests and `egui_kittest` can drive it.

use serde::{Deserialize, Serialize};
use std::collections::VecDeque;
use std::sync::{Arc, Mutex, MutexGuard};

/// Highest air speed the app's slider offers (issue 7: "air speed slider (0 to 20 m/s)").
pub const MAX_AIR_SPEED_M_S: f64 = 20.0;

/// What the app shows, published by the app once per frame.
#[derive(Clone, Debug, Default, Serialize, PartialEq)]
pub struct Snapshot {
    /// Simulated time since the last reset, s.
    pub sim_time_s: f64,
    /// Blade tip displacement now, m.
    pub tip_displacement_m: f64,
    /// Root-mean-square tip displacement over the last simulated second, m.
    pub tip_rms_1s_m: f64,
    /// Active blade configuration id (one of `blades`).
    pub blade: String,
    /// Active actuator id (follows from the blade configuration).
    pub actuator: String,
    /// Active controller id (one of `controllers`).
    pub controller: String,
    /// Active preset id (one of `presets`), empty when the settings were changed by hand.
    pub preset: String,
    /// Air speed of the jet, m/s.
    pub air_speed_m_s: f64,
    /// Whether the simulation is paused.
    pub paused: bool,
    /// Whether every panel is open.
    pub all_panels: bool,
    /// CPU time the app spent on its last frame, ms.
    pub frame_time_ms: f64,
    /// Real-time factor of the running simulation (simulated s per wall-clock s), if measured.
    pub real_time_factor: Option<f64>,
    /// The error the app currently shows, if any.
    pub error: Option<String>,
    /// Allowed blade configuration ids.
    pub blades: Vec<String>,
    /// Allowed controller ids.
    pub controllers: Vec<String>,
    /// Allowed preset ids.
    pub presets: Vec<String>,
}

/// A change requested from JavaScript, applied by the app in its next frame.
#[derive(Clone, Debug, PartialEq)]
pub enum Command {
    /// Load a preset (applied before any other command of the same patch).
    Preset(String),
    /// Switch the blade configuration.
    Blade(String),
    /// Switch the controller.
    Controller(String),
    /// Set the air speed, m/s (already checked to lie in 0 to [`MAX_AIR_SPEED_M_S`]).
    AirSpeed(f64),
    /// Pause (true) or run (false).
    Paused(bool),
    /// Open (true) or close (false) every panel.
    AllPanels(bool),
}

/// The keys `bladesim.set` accepts; every key is optional.
#[derive(Clone, Debug, Default, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Patch {
    /// Preset id.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub preset: Option<String>,
    /// Blade configuration id.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub blade: Option<String>,
    /// Controller id.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub controller: Option<String>,
    /// Air speed, m/s.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub air_speed_m_s: Option<f64>,
    /// Paused.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub paused: Option<bool>,
    /// Every panel open.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub all_panels: Option<bool>,
}

impl Patch {
    /// The persistable part of a snapshot: what a reload or a shared link restores.
    pub fn persisted_from(s: &Snapshot) -> Self {
        let non_empty = |v: &str| (!v.is_empty()).then(|| v.to_owned());
        Self {
            preset: non_empty(&s.preset),
            blade: non_empty(&s.blade),
            controller: non_empty(&s.controller),
            air_speed_m_s: Some(s.air_speed_m_s),
            paused: None,
            all_panels: None,
        }
    }
}

/// Frame statistics measured by the bridge from the publish times.
#[derive(Debug, Default)]
struct FrameStats {
    frames: u64,
    first_frame_ms: Option<f64>,
    recent_ms: VecDeque<f64>,
}

#[derive(Debug, Default)]
struct Inner {
    snapshot: Snapshot,
    commands: Vec<Command>,
    stats: FrameStats,
    renderer: String,
}

/// Shared handle between the app and JavaScript. Cheap to clone.
#[derive(Clone, Debug, Default)]
pub struct Bridge {
    inner: Arc<Mutex<Inner>>,
}

impl Bridge {
    /// A bridge with nothing published yet.
    pub fn new() -> Self {
        Self::default()
    }

    fn lock(&self) -> MutexGuard<'_, Inner> {
        // A poisoned lock only means a panic elsewhere; the data is plain values, keep going.
        self.inner.lock().unwrap_or_else(|e| e.into_inner())
    }

    /// Publishes what the app shows this frame (call once per frame).
    pub fn publish(&self, snapshot: Snapshot) {
        self.publish_at(snapshot, now_ms());
    }

    fn publish_at(&self, snapshot: Snapshot, t_ms: f64) {
        let mut inner = self.lock();
        inner.snapshot = snapshot;
        let stats = &mut inner.stats;
        stats.frames += 1;
        stats.first_frame_ms.get_or_insert(t_ms);
        stats.recent_ms.push_back(t_ms);
        while stats
            .recent_ms
            .front()
            .is_some_and(|&t0| t_ms - t0 > 1000.0)
        {
            stats.recent_ms.pop_front();
        }
    }

    /// Takes the commands queued since the last call, in the order to apply them.
    pub fn drain_commands(&self) -> Vec<Command> {
        std::mem::take(&mut self.lock().commands)
    }

    /// The last published snapshot.
    pub fn snapshot(&self) -> Snapshot {
        self.lock().snapshot.clone()
    }

    /// Number of frames published so far.
    pub fn frames(&self) -> u64 {
        self.lock().stats.frames
    }

    /// Records which renderer the app runs on (e.g. `"webgl2"`, `"webgpu"`).
    pub fn set_renderer(&self, renderer: &str) {
        renderer.clone_into(&mut self.lock().renderer);
    }

    /// `bladesim.state()`: the snapshot plus frame statistics, as a JSON string.
    pub fn state_json(&self) -> String {
        let inner = self.lock();
        let mut v = serde_json::to_value(&inner.snapshot).unwrap_or_default();
        let stats = &inner.stats;
        let n = stats.recent_ms.len();
        let (fps, interval_ms) = match (stats.recent_ms.front(), stats.recent_ms.back()) {
            (Some(&a), Some(&b)) if n >= 2 && b > a => {
                let interval = (b - a) / (n - 1) as f64;
                (1000.0 / interval, interval)
            }
            _ => (0.0, 0.0),
        };
        if let Some(map) = v.as_object_mut() {
            map.insert("version".into(), version().into());
            map.insert("frames".into(), stats.frames.into());
            map.insert("fps".into(), fps.into());
            map.insert("frame_interval_ms".into(), interval_ms.into());
            map.insert("first_frame_ms".into(), stats.first_frame_ms.into());
            map.insert("renderer".into(), inner.renderer.clone().into());
        }
        v.to_string()
    }

    /// `bladesim.set(json)`: checks the whole patch, then queues its commands.
    ///
    /// # Errors
    /// A readable message naming the bad field and what it allows; nothing is queued then.
    pub fn set_json(&self, json: &str) -> Result<(), String> {
        let patch: Patch =
            serde_json::from_str(json).map_err(|e| format!("bladesim.set: bad JSON: {e}"))?;
        self.set_patch(&patch)
    }

    /// Checks and queues a patch (see [`Bridge::set_json`]).
    ///
    /// # Errors
    /// A readable message naming the bad field and what it allows; nothing is queued then.
    pub fn set_patch(&self, patch: &Patch) -> Result<(), String> {
        let mut inner = self.lock();
        let s = &inner.snapshot;
        let mut cmds = Vec::new();
        if let Some(p) = &patch.preset {
            one_of("preset", p, &s.presets)?;
            cmds.push(Command::Preset(p.clone()));
        }
        if let Some(b) = &patch.blade {
            one_of("blade", b, &s.blades)?;
            cmds.push(Command::Blade(b.clone()));
        }
        if let Some(c) = &patch.controller {
            one_of("controller", c, &s.controllers)?;
            cmds.push(Command::Controller(c.clone()));
        }
        if let Some(v) = patch.air_speed_m_s {
            let v =
                sim_core::validate::check_range("air_speed_m_s", v, 0.0, MAX_AIR_SPEED_M_S, "m/s")
                    .map_err(|e| e.to_string())?;
            cmds.push(Command::AirSpeed(v));
        }
        if let Some(p) = patch.paused {
            cmds.push(Command::Paused(p));
        }
        if let Some(p) = patch.all_panels {
            cmds.push(Command::AllPanels(p));
        }
        inner.commands.extend(cmds);
        Ok(())
    }
}

fn one_of(field: &str, value: &str, allowed: &[String]) -> Result<(), String> {
    if allowed.iter().any(|a| a == value) {
        Ok(())
    } else if allowed.is_empty() {
        Err(format!(
            "{field} = \"{value}\": the app has not published its {field} list yet"
        ))
    } else {
        Err(format!(
            "{field} = \"{value}\" is not allowed: one of {}",
            allowed.join(", ")
        ))
    }
}

/// The app's version as `bladesim.version` reports it.
pub fn version() -> &'static str {
    env!("CARGO_PKG_VERSION")
}

#[cfg(not(target_arch = "wasm32"))]
fn now_ms() -> f64 {
    use std::sync::OnceLock;
    use std::time::Instant;
    static START: OnceLock<Instant> = OnceLock::new();
    START.get_or_init(Instant::now).elapsed().as_secs_f64() * 1e3
}

#[cfg(target_arch = "wasm32")]
fn now_ms() -> f64 {
    // Milliseconds since navigation start, so the first publish time is the time to first frame.
    web_sys::window()
        .and_then(|w| w.performance())
        .map_or_else(js_sys::Date::now, |p| p.now())
}

#[cfg(target_arch = "wasm32")]
pub use web::{share_url, start_web};

#[cfg(target_arch = "wasm32")]
mod web {
    use super::{Bridge, Patch};
    use eframe::wasm_bindgen::{JsCast as _, JsValue, closure::Closure};
    use std::cell::RefCell;

    const STORAGE_KEY: &str = "bladesim.settings";
    const HASH_PREFIX: &str = "#s=";

    thread_local! {
        /// Settings JSON last written to the URL and localStorage.
        static LAST_PERSISTED: RefCell<String> = const { RefCell::new(String::new()) };
    }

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

    fn install_panic_hook() {
        std::panic::set_hook(Box::new(|info| {
            console_error_panic_hook::hook(info);
            call_page("bladesimPanic", &info.to_string());
        }));
    }

    /// The current page URL with the given settings in its hash.
    fn url_with(settings_json: &str) -> Option<String> {
        let location = web_sys::window()?.location();
        let href = location.href().ok()?;
        let base = href.split('#').next().unwrap_or_default().to_owned();
        let encoded = js_sys::encode_uri_component(settings_json);
        Some(format!("{base}{HASH_PREFIX}{encoded}"))
    }

    /// A link that restores the current settings (`bladesim.shareUrl()`).
    pub fn share_url(bridge: &Bridge) -> String {
        let json =
            serde_json::to_string(&Patch::persisted_from(&bridge.snapshot())).unwrap_or_default();
        url_with(&json).unwrap_or_default()
    }

    /// Settings from the URL hash, else from localStorage.
    fn saved_settings() -> Option<(String, &'static str)> {
        let window = web_sys::window()?;
        let hash = window.location().hash().ok().unwrap_or_default();
        if let Some(enc) = hash.strip_prefix(HASH_PREFIX) {
            let json = js_sys::decode_uri_component(enc).ok()?.as_string()?;
            return Some((json, "URL"));
        }
        let storage = window.local_storage().ok()??;
        storage
            .get_item(STORAGE_KEY)
            .ok()?
            .map(|json| (json, "saved settings"))
    }

    /// Writes changed settings to localStorage and the URL hash.
    fn persist(bridge: &Bridge) {
        let json =
            serde_json::to_string(&Patch::persisted_from(&bridge.snapshot())).unwrap_or_default();
        let changed = LAST_PERSISTED.with(|last| {
            let mut last = last.borrow_mut();
            let changed = *last != json;
            if changed {
                last.clone_from(&json);
            }
            changed
        });
        if !changed {
            return;
        }
        let Some(window) = web_sys::window() else {
            return;
        };
        if let Ok(Some(storage)) = window.local_storage() {
            let _ = storage.set_item(STORAGE_KEY, &json);
        }
        if let (Ok(history), Some(url)) = (window.history(), url_with(&json)) {
            let _ = history.replace_state_with_url(&JsValue::NULL, "", Some(&url));
        }
    }

    /// An app wrapper that restores saved settings before the first frame and persists them.
    struct Persisting {
        app: Box<dyn eframe::App>,
        bridge: Bridge,
        restored: bool,
    }

    impl eframe::App for Persisting {
        fn logic(&mut self, ctx: &egui::Context, frame: &mut eframe::Frame) {
            self.app.logic(ctx, frame);
        }

        fn ui(&mut self, ui: &mut egui::Ui, frame: &mut eframe::Frame) {
            self.app.ui(ui, frame);
            if self.bridge.frames() == 0 {
                return;
            }
            if !self.restored {
                // The app has published its lists; now the saved settings can be checked.
                self.restored = true;
                if let Some((json, from)) = saved_settings()
                    && let Err(e) = self.bridge.set_json(&json)
                {
                    log::warn!("ignoring {from} ({json}): {e}");
                }
                return;
            }
            persist(&self.bridge);
        }

        fn save(&mut self, storage: &mut dyn eframe::Storage) {
            self.app.save(storage);
        }
    }

    fn install_js_api(bridge: &Bridge) -> Result<(), JsValue> {
        let window = web_sys::window().ok_or("no window")?;
        let api = js_sys::Object::new();
        let set = |k: &str, v: &JsValue| js_sys::Reflect::set(&api, &JsValue::from_str(k), v);

        let b = bridge.clone();
        let state = Closure::<dyn Fn() -> String>::new(move || b.state_json());
        set("state", &state.into_js_value())?;

        let b = bridge.clone();
        let set_fn = Closure::<dyn Fn(JsValue) -> String>::new(move |arg: JsValue| {
            let json = match arg.as_string() {
                Some(s) => s,
                None => match js_sys::JSON::stringify(&arg) {
                    Ok(s) => String::from(s),
                    Err(_) => return "bladesim.set: argument is not JSON".to_owned(),
                },
            };
            match b.set_json(&json) {
                Ok(()) => String::new(),
                Err(e) => e,
            }
        });
        set("set", &set_fn.into_js_value())?;

        let b = bridge.clone();
        let share = Closure::<dyn Fn() -> String>::new(move || share_url(&b));
        set("shareUrl", &share.into_js_value())?;

        let debug_panic = Closure::<dyn Fn()>::new(|| {
            // Deliberate, for the browser test that a panic shows a message in the page.
            panic!("bladesim.debugPanic() was called (test of the crash message)");
        });
        set("debugPanic", &debug_panic.into_js_value())?;

        set("version", &JsValue::from_str(super::version()))?;
        js_sys::Reflect::set(&window, &JsValue::from_str("bladesim"), &api)?;
        Ok(())
    }

    /// Which wgpu backends to try: `?renderer=webgl2` or `?renderer=webgpu` in the page URL
    /// forces one; otherwise WebGPU where the browser offers it, WebGL2 as the fallback.
    fn backends() -> eframe::wgpu::Backends {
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

    /// Starts the app in the page's `#bladesim_canvas`, installs `window.bladesim`, and
    /// reports start-up failures and panics in the page (through `bladesimShowError` and
    /// `bladesimPanic`, defined by index.html).
    pub fn start_web(
        make_app: impl FnOnce(
            &eframe::CreationContext<'_>,
            Bridge,
        )
            -> Result<Box<dyn eframe::App>, Box<dyn std::error::Error + Send + Sync>>
        + 'static,
    ) {
        install_panic_hook();
        eframe::WebLogger::init(log::LevelFilter::Warn).ok();
        let bridge = Bridge::new();
        if let Err(e) = install_js_api(&bridge) {
            log::error!("could not install window.bladesim: {e:?}");
        }
        wasm_bindgen_futures::spawn_local(async move {
            let canvas = web_sys::window()
                .and_then(|w| w.document())
                .and_then(|d| d.get_element_by_id("bladesim_canvas"))
                .and_then(|e| e.dyn_into::<web_sys::HtmlCanvasElement>().ok());
            let Some(canvas) = canvas else {
                call_page(
                    "bladesimShowError",
                    "The page has no canvas #bladesim_canvas.",
                );
                return;
            };
            let mut options = eframe::WebOptions::default();
            if let eframe::egui_wgpu::WgpuSetup::CreateNew(create) =
                &mut options.wgpu_options.wgpu_setup
            {
                create.instance_descriptor.backends = backends();
            }
            let runner = eframe::WebRunner::new();
            let app_bridge = bridge.clone();
            let result = runner
                .start(
                    canvas,
                    options,
                    Box::new(move |cc| {
                        if let Some(rs) = &cc.wgpu_render_state {
                            let renderer = match rs.adapter.get_info().backend {
                                eframe::wgpu::Backend::BrowserWebGpu => "webgpu",
                                eframe::wgpu::Backend::Gl => "webgl2",
                                _ => "other",
                            };
                            app_bridge.set_renderer(renderer);
                        }
                        let app = make_app(cc, app_bridge.clone())?;
                        Ok(Box::new(Persisting {
                            app,
                            bridge: app_bridge,
                            restored: false,
                        }))
                    }),
                )
                .await;
            match result {
                Ok(()) => call_page("bladesimLoaded", ""),
                Err(e) => {
                    let msg = e.as_string().unwrap_or_else(|| format!("{e:?}"));
                    call_page(
                        "bladesimShowError",
                        &format!("bladesim could not start its renderer (WebGPU or WebGL2): {msg}"),
                    );
                }
            }
        });
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn published() -> Bridge {
        let b = Bridge::new();
        b.publish(Snapshot {
            controller: "off".into(),
            controllers: vec!["off".into(), "hinf".into()],
            presets: vec!["reference".into()],
            blades: vec!["mr_patch".into()],
            air_speed_m_s: 10.0,
            ..Snapshot::default()
        });
        b
    }

    #[test]
    fn good_patch_queues_commands_in_apply_order() {
        let b = published();
        b.set_json(r#"{"air_speed_m_s": 15, "controller": "hinf", "preset": "reference"}"#)
            .expect("valid patch");
        assert_eq!(
            b.drain_commands(),
            vec![
                Command::Preset("reference".into()),
                Command::Controller("hinf".into()),
                Command::AirSpeed(15.0)
            ]
        );
        assert!(b.drain_commands().is_empty(), "drain empties the queue");
    }

    #[test]
    fn bad_input_names_field_and_queues_nothing() {
        let b = published();
        let err = b
            .set_json(r#"{"controller": "hinf", "air_speed_m_s": 25}"#)
            .expect_err("out of range");
        assert_eq!(
            err,
            "air_speed_m_s = 25 is out of range: allowed 0 to 20 m/s"
        );
        assert!(b.drain_commands().is_empty(), "a bad patch applies nothing");

        let err = b.set_json(r#"{"controller": "pid"}"#).expect_err("unknown");
        assert!(
            err.contains("controller = \"pid\"") && err.contains("off, hinf"),
            "{err}"
        );
        let err = b.set_json(r#"{"speed": 3}"#).expect_err("unknown key");
        assert!(err.contains("unknown field `speed`"), "{err}");
        let err = b.set_json("not json").expect_err("not json");
        assert!(err.starts_with("bladesim.set: bad JSON"), "{err}");
        let err = b
            .set_json(r#"{"air_speed_m_s": "fast"}"#)
            .expect_err("type");
        assert!(err.contains("invalid type"), "{err}");
    }

    #[test]
    fn state_json_has_snapshot_and_frame_stats() {
        let b = Bridge::new();
        for i in 0..11 {
            b.publish_at(
                Snapshot {
                    sim_time_s: f64::from(i) * 0.1,
                    ..Snapshot::default()
                },
                f64::from(i) * 20.0,
            );
        }
        let v: serde_json::Value = serde_json::from_str(&b.state_json()).expect("json");
        assert_eq!(v["frames"], 11);
        assert!((v["frame_interval_ms"].as_f64().expect("num") - 20.0).abs() < 1e-9);
        assert!((v["fps"].as_f64().expect("num") - 50.0).abs() < 1e-9);
        assert!((v["sim_time_s"].as_f64().expect("num") - 1.0).abs() < 1e-12);
        assert_eq!(v["first_frame_ms"], 0.0);
        assert_eq!(v["version"], version());
    }

    #[test]
    fn persisted_settings_round_trip_through_set() {
        let b = published();
        let json = serde_json::to_string(&Patch::persisted_from(&b.snapshot())).expect("json");
        assert_eq!(json, r#"{"controller":"off","air_speed_m_s":10.0}"#);
        b.set_json(&json).expect("saved settings are valid input");
        assert_eq!(
            b.drain_commands(),
            vec![Command::Controller("off".into()), Command::AirSpeed(10.0)]
        );
    }
}
