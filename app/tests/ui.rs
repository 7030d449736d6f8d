//! UI tests with egui_kittest: find controls by label, change them, assert on the app state.

use app::BladeApp;
use app::panels::controls::labels;
use app::settings::{DesignMethod, MethodLabels, Settings};
use app::shared::Shared;
use egui_kittest::Harness;
use egui_kittest::kittest::Queryable;

fn harness(size: [f32; 2]) -> Harness<'static, BladeApp> {
    let app = BladeApp::with_settings(Settings::default(), Shared::default());
    let mut h = Harness::builder()
        .with_size(egui::Vec2::new(size[0], size[1]))
        .build_ui_state(|ui, app: &mut BladeApp| app.show(ui, None), app);
    h.run_steps(2);
    h
}

#[test]
fn air_speed_slider_changes_the_setting() {
    let mut h = harness([1280.0, 720.0]);
    assert_eq!(h.state().settings.air_speed_m_s, 10.0);
    h.get_by_role_and_label(egui::accesskit::Role::Slider, labels::AIR_SPEED)
        .set_value_accesskit(15.0);
    h.run_steps(2);
    assert_eq!(h.state().settings.air_speed_m_s, 15.0);
    assert_eq!(h.state().shared().snapshot().air_speed_m_s, 15.0);
}

#[test]
fn controller_radio_switches_the_controller() {
    let mut h = harness([1280.0, 720.0]);
    assert_eq!(h.state().settings.controller, DesignMethod::Off);
    h.get_by_label(DesignMethod::Lqg.label()).click();
    h.run_steps(2);
    assert_eq!(h.state().settings.controller, DesignMethod::Lqg);
    let snap = h.state().shared().snapshot();
    assert_eq!(snap.controller, "lqg");
    assert_eq!(snap.controller_source, "live", "{:?}", snap.error);
    assert!(
        snap.fragment.contains("controller=lqg"),
        "{}",
        snap.fragment
    );
    // What runs is shown next to the radio buttons; where it comes from behind "details".
    assert!(
        h.query_by_label_contains("MR patch: LQG (linear about the bias current)")
            .is_some()
    );
    assert!(h.query_by_label_contains("designed live").is_none());
    h.get_by_label("details").click();
    h.run_steps(2);
    assert!(h.query_by_label_contains("designed live").is_some());
    // The Hinf radio shows the weighting-design choice.
    h.get_by_label(DesignMethod::Hinf.label()).click();
    h.run_steps(2);
    h.get_by_label("Design 3").click();
    h.run_steps(2);
    assert_eq!(
        (h.state().settings.controller, h.state().settings.design),
        (DesignMethod::Hinf, 3)
    );
}

#[test]
fn pause_button_and_space_toggle_pause() {
    let mut h = harness([1280.0, 720.0]);
    assert!(!h.state().settings.paused);
    h.get_by_label(labels::PAUSE).click();
    h.run_steps(2);
    assert!(h.state().settings.paused);
    h.key_press(egui::Key::Space);
    h.run_steps(2);
    assert!(!h.state().settings.paused);
}

#[test]
fn js_bridge_set_applies_next_frame_and_rejects_bad_input() {
    let mut h = harness([1280.0, 720.0]);
    let shared = h.state().shared().clone();
    let err = shared.set_json(r#"{"air_speed_m_s": 99}"#).unwrap_err();
    assert!(err.contains("air_speed_m_s"), "{err}");
    shared
        .set_json(r#"{"air_speed_m_s": 12.5, "controller": "hinf"}"#)
        .unwrap();
    h.run_steps(2);
    assert_eq!(h.state().settings.air_speed_m_s, 12.5);
    assert_eq!(h.state().settings.controller, DesignMethod::Hinf);
    let state: serde_json::Value = serde_json::from_str(&shared.state_json()).unwrap();
    assert_eq!(state["air_speed_m_s"], 12.5);
    assert!(
        state["fragment"]
            .as_str()
            .unwrap()
            .contains("controller=hinf")
    );
}

#[test]
fn phone_sized_window_shows_controls_on_request() {
    let mut h = harness([380.0, 800.0]);
    assert!(
        h.query_by_role_and_label(egui::accesskit::Role::Slider, labels::AIR_SPEED)
            .is_none(),
        "controls hidden at first on a phone"
    );
    h.get_by_label("Controls").click();
    h.run_steps(2);
    h.get_by_role_and_label(egui::accesskit::Role::Slider, labels::AIR_SPEED)
        .set_value_accesskit(5.0);
    h.run_steps(2);
    assert_eq!(h.state().settings.air_speed_m_s, 5.0);
}

#[test]
fn every_panel_opens_without_panicking() {
    let mut h = harness([1280.0, 720.0]);
    let names = h.state().panel_names();
    for n in &names {
        assert!(h.state_mut().set_panel_open(n, true));
    }
    h.state_mut().settings.debug_overlay = true;
    h.run_steps(3);
    for n in names {
        assert!(h.query_by_label(n).is_some(), "panel header {n}");
    }
    assert!(h.state().stats.frames >= 3);
}

/// Runs `seconds` of simulated time through the UI loop (10x speed, no wall-clock cap).
fn run_sim(h: &mut Harness<'static, BladeApp>, seconds: f64) {
    h.state_mut().sim_budget_s = 10.0;
    h.state_mut().settings.sim_speed = 10.0;
    let t0 = h.state().model.time_s();
    let mut guard = 0;
    while h.state().model.time_s() < t0 + seconds && guard < 1000 {
        h.step();
        guard += 1;
    }
}

#[test]
fn switching_the_controller_on_lowers_the_tip_rms() {
    let mut h = harness([1280.0, 720.0]);
    // Switched on early: from about t = 5 s the default load drives the blade to about 5 mm
    // RMS, where the saturated actuator (coil current 0 to 2 i0 about the bias) can no longer
    // pull a running vibration down (it holds it down when on before).
    run_sim(&mut h, 1.0);
    let before = h.state().shared().snapshot();
    assert!(before.engine_available, "{:?}", before.error);
    assert!(before.tip_rms_1s_m > 0.0);
    // Without control the run and its twin see the same disturbance: equal RMS.
    let ratio = before.tip_rms_1s_m / before.tip_rms_1s_uncontrolled_m;
    assert!((ratio - 1.0).abs() < 0.05, "uncontrolled ratio {ratio}");

    // A thesis controller: the switching LQG (section 5.6), designed live in milliseconds.
    h.get_by_label(DesignMethod::Lqg.label()).click();
    h.run_steps(1);
    assert_eq!(h.state().settings.controller, DesignMethod::Lqg);
    assert_eq!(h.state().shared().snapshot().controller_source, "live");
    run_sim(&mut h, 2.0);
    let after = h.state().shared().snapshot();
    assert!(
        after.sim_time_s > before.sim_time_s + 1.9,
        "the run went on (no reset)"
    );
    assert!(
        after.tip_rms_1s_m < 0.8 * after.tip_rms_1s_uncontrolled_m,
        "controlled {} vs uncontrolled {}",
        after.tip_rms_1s_m,
        after.tip_rms_1s_uncontrolled_m
    );
}

/// Tip deflection of the main run now, m.
fn tip_now_m(h: &Harness<'static, BladeApp>) -> f64 {
    let e = &h.state().model.runs[0].engine;
    let mut out = [0.0];
    e.deflection_m(&[e.length_m()], &mut out);
    out[0]
}

#[test]
fn bias_added_mass_and_sensor_change_the_running_simulation() {
    let mut h = harness([1280.0, 720.0]);
    run_sim(&mut h, 1.5);
    for (label, value) in [
        (labels::BIAS, 3.0),
        (labels::ADDED_MASS, 10.0),
        (labels::SENSOR, 0.6),
    ] {
        // Paused, so the deflection is compared at one instant.
        h.state_mut().settings.paused = true;
        let t_before = h.state().model.time_s();
        let tip_before = tip_now_m(&h);
        h.get_by_role_and_label(egui::accesskit::Role::Slider, label)
            .set_value_accesskit(value);
        h.run_steps(1);
        let s = h.state();
        assert!(s.model.error.is_none(), "{label}: {:?}", s.model.error);
        assert_eq!(s.model.time_s(), t_before, "{label}: no restart");
        let sc = s.model.runs[0].engine.scenario();
        let moved = match label {
            labels::BIAS => matches!(sc.actuator,
                sim_core::scenario::ActuatorSection::Electromagnet { bias_current_a, .. }
                    if bias_current_a == 3.0),
            labels::ADDED_MASS => (sc.blade.added_mass_fraction - 0.10).abs() < 1e-12,
            _ => sc.sensor.position_m == 0.6,
        };
        assert!(moved, "{label}: the running engine has the new plant");
        // The blade is where it was: its deflection carries over to the new modes.
        let tip_after = tip_now_m(&h);
        assert!(
            (tip_after - tip_before).abs() <= 0.02 * tip_before.abs() + 1e-7,
            "{label}: tip {tip_before} -> {tip_after} m"
        );
        h.state_mut().settings.paused = false;
        run_sim(&mut h, 0.5);
        assert!(
            h.state().model.time_s() > t_before + 0.4,
            "{label}: time goes on"
        );
        assert!(
            h.state().model.error.is_none(),
            "{label}: {:?}",
            h.state().model.error
        );
    }
}

#[test]
fn air_speed_slider_changes_the_load() {
    let mut h = harness([1280.0, 720.0]);
    h.get_by_role_and_label(egui::accesskit::Role::Slider, labels::AIR_SPEED)
        .set_value_accesskit(5.0);
    h.run_steps(1);
    run_sim(&mut h, 3.0);
    let slow = h.state().shared().snapshot();
    assert!(slow.tip_rms_1s_uncontrolled_m > 0.0, "{:?}", slow.error);
    h.get_by_role_and_label(egui::accesskit::Role::Slider, labels::AIR_SPEED)
        .set_value_accesskit(15.0);
    let t_before = h.state().model.time_s();
    h.run_steps(1);
    assert!(
        h.state().model.time_s() >= t_before,
        "a new load changes the running simulation: time goes on"
    );
    run_sim(&mut h, 3.0);
    let fast = h.state().shared().snapshot();
    assert_eq!(fast.air_speed_m_s, 15.0);
    // The stalled-flow load grows with v^2: the tip moves much more at 15 m/s than at 5.
    assert!(
        fast.tip_rms_1s_uncontrolled_m > 3.0 * slow.tip_rms_1s_uncontrolled_m,
        "5 m/s: {} m, 15 m/s: {} m",
        slow.tip_rms_1s_uncontrolled_m,
        fast.tip_rms_1s_uncontrolled_m
    );
}

#[test]
fn velocity_feedback_also_lowers_the_tip_rms() {
    let mut h = harness([1280.0, 720.0]);
    h.get_by_label(DesignMethod::VelocityFeedback.label())
        .click();
    h.run_steps(1);
    run_sim(&mut h, 3.0);
    let s = h.state().shared().snapshot();
    assert_eq!(s.controller, "velocity-feedback");
    assert!(
        s.tip_rms_1s_m < 0.8 * s.tip_rms_1s_uncontrolled_m,
        "controlled {} vs uncontrolled {}",
        s.tip_rms_1s_m,
        s.tip_rms_1s_uncontrolled_m
    );
}

#[test]
fn bode_closed_loop_is_below_open_loop_at_mode_1() {
    let mut h = harness([1280.0, 720.0]);
    assert!(
        h.state_mut()
            .set_panel_open("Bode (frequency response)", true)
    );
    h.run_steps(2);
    let open_only = app::panels::bode::bode_data(&h.state().settings, &h.state().model)
        .unwrap()
        .response;
    assert!(
        open_only.closed_mag_db.is_empty(),
        "no controller: open loop only"
    );
    h.get_by_label(DesignMethod::Lqg.label()).click();
    h.run_steps(2);
    let b = app::panels::bode::bode_data(&h.state().settings, &h.state().model)
        .unwrap()
        .response;
    let i = b.freq_hz.iter().position(|f| *f >= b.modes_hz[0]).unwrap();
    assert!(
        b.closed_mag_db[i] < b.open_mag_db[i] - 10.0,
        "mode 1 ({} Hz): closed {} dB, open {} dB",
        b.modes_hz[0],
        b.closed_mag_db[i],
        b.open_mag_db[i]
    );
    // The panel says which controller closes the loop.
    assert!(
        h.query_by_label_contains("closed loop: LQG (linear about the bias current)")
            .is_some()
    );
    h.get_by_label(app::panels::bode::labels::SHOW_UNCERTAINTY)
        .click();
    h.run_steps(2);
}

#[test]
fn bode_delta_m_view_reports_whether_4_8_holds() {
    let mut h = harness([1280.0, 720.0]);
    assert!(
        h.state_mut()
            .set_panel_open("Bode (frequency response)", true)
    );
    // The MR patch's calibrated Design-1 (shipped): (4.8) holds over the design band only.
    h.get_by_label(&app::settings::design_label(1)).click();
    h.run_steps(2);
    let cover = app::panels::bode::bode_data(&h.state().settings, &h.state().model)
        .unwrap()
        .cover
        .expect("a weighted design has a (4.8) check");
    assert!(
        cover.design_band.holds && !cover.full_band.holds,
        "{cover:?}"
    );
    // The checkbox may sit below the visible part of the panel: click it by its accessibility
    // action.
    h.get_by_label(app::panels::bode::labels::SHOW_UNCERTAINTY)
        .click_accesskit();
    h.run_steps(2);
    assert!(h.query_by_label_contains("design band (").is_some());
    assert!(h.query_by_label_contains("(4.8) holds").is_some());
    assert!(h.query_by_label_contains("(4.8) does not hold").is_some());
}

#[test]
fn a_failed_design_is_an_error_not_a_silent_no_control() {
    let mut h = harness([1280.0, 720.0]);
    h.state_mut().settings.lqg_weights = Some(sim_core::synthesis::LqgSpec {
        measurement_noise: 0.0,
        ..sim_core::synthesis::DEFAULT_LQG
    });
    h.get_by_label(DesignMethod::Lqg.label()).click();
    h.run_steps(2);
    let s = h.state().shared().snapshot();
    assert_eq!(s.controller_source, "failed");
    let e = s.error.unwrap_or_default();
    assert!(
        e.contains("measurement_noise") && e.contains("WITHOUT control"),
        "{e}"
    );
    assert!(h.query_by_label_contains("WITHOUT control").is_some());
}

#[test]
fn design_panel_redesigns_lqg_with_edited_weights() {
    use app::panels::design::labels as d;
    let mut h = harness([1280.0, 900.0]);
    // Only the design panel open, so that its buttons are on screen for clicks.
    for n in h.state().panel_names() {
        h.state_mut().set_panel_open(n, n == "Controller design");
    }
    h.get_by_label(DesignMethod::Lqg.label()).click();
    h.run_steps(2);
    let before = h.state().model.main_design().unwrap().lqg.unwrap();
    h.get_by_role_and_label(egui::accesskit::Role::SpinButton, d::LQG_R)
        .set_value_accesskit(before.r * 100.0);
    h.run_steps(2);
    h.get_by_label(d::REDESIGN).click();
    h.run_steps(2);
    let m = h.state().model.main_design().unwrap().clone();
    let after = m.lqg.unwrap();
    assert!(
        (after.r / before.r - 100.0).abs() < 1e-6,
        "R {} -> {}",
        before.r,
        after.r
    );
    assert_eq!(
        m.source,
        sim_core::scenario::design::DesignSource::Live,
        "edited weights: designed live"
    );
    assert_eq!(h.state().settings.lqg_weights, Some(after));
    // The edited weights are part of the share link.
    let link = h.state().settings.to_fragment();
    let restored = Settings::from_fragment(&link).unwrap();
    assert_eq!(restored.lqg_weights, Some(after));
    // Back to the defaults.
    h.get_by_label(d::DEFAULTS).click();
    h.run_steps(2);
    assert!(h.state().settings.lqg_weights.is_none() && h.state().settings.weights.is_none());
    let m = h.state().model.main_design().unwrap().clone();
    assert_eq!(m.lqg.unwrap().r, before.r);
}

#[test]
fn sound_tone_is_quieter_with_the_controller_on() {
    let mut h = harness([1280.0, 720.0]);
    h.get_by_label(labels::SOUND).click();
    h.run_steps(1);
    assert!(h.state().settings.sound, "sound checkbox");
    run_sim(&mut h, 1.0);
    let (loud, f) = app::sound::tone(&h.state().model).unwrap();
    assert!(loud > 0.0 && f > 100.0 && f < 500.0, "gain {loud}, {f} Hz");
    h.get_by_label(DesignMethod::Lqg.label()).click();
    h.run_steps(1);
    run_sim(&mut h, 1.5);
    let (quiet, _) = app::sound::tone(&h.state().model).unwrap();
    assert!(
        quiet < 0.7 * loud,
        "gain without control {loud}, with LQG {quiet}"
    );
}

#[test]
fn plots_offer_png_export() {
    let mut h = harness([1280.0, 720.0]);
    for n in h.state().panel_names() {
        h.state_mut()
            .set_panel_open(n, n == "Bode (frequency response)");
    }
    h.run_steps(3);
    assert!(h.query_by_label(app::export::SAVE_PNG).is_some());
}

#[test]
fn save_png_writes_the_plot_as_a_png_file() {
    // The harness renders with wgpu (lavapipe in CI) to answer the screenshot request.
    let dir = std::env::temp_dir().join(format!("bladesim-png-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    app::platform::set_save_dir(dir.clone());
    let mut h = harness([1280.0, 900.0]);
    for n in h.state().panel_names() {
        h.state_mut()
            .set_panel_open(n, n == "Tip motion and control input");
    }
    h.run_steps(30);
    h.get_by_label(app::export::SAVE_PNG).click();
    h.run_steps(4);
    let path = dir.join("bladesim-time.png");
    assert!(
        h.query_by_label_contains("saved ").is_some(),
        "no 'saved' message"
    );
    let bytes = std::fs::read(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let mut reader = png::Decoder::new(std::io::Cursor::new(bytes))
        .read_info()
        .unwrap();
    let mut buf = vec![0; reader.output_buffer_size().unwrap()];
    let info = reader.next_frame(&mut buf).unwrap();
    // The plot, not the whole window, and not blank.
    assert!(
        (200..1280).contains(&info.width) && (100..900).contains(&info.height),
        "{}x{}",
        info.width,
        info.height
    );
    let mut colours: Vec<&[u8]> = buf[..info.buffer_size()].chunks(4).collect();
    colours.sort_unstable();
    colours.dedup();
    assert!(colours.len() > 10, "only {} colours", colours.len());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn stored_settings_with_a_bad_field_are_kept_until_the_user_changes_something() {
    // issue 17: one bad stored field dropped them all and the auto-save wrote the defaults
    let raw = r#"{"air_speed_m_s": 15, "bias_current_a": 99}"#;
    let (s, warnings) = Settings::from_json_fieldwise(raw);
    assert_eq!(s.air_speed_m_s, 15.0);
    assert!(
        warnings.len() == 1 && warnings[0].contains("bias_current_a"),
        "{warnings:?}"
    );
    let mut app = BladeApp::with_settings(s, Shared::default());
    app.keep_storage(raw.to_owned());
    assert_eq!(app.storage_text(), raw);
    assert_eq!(app.storage_text(), raw, "kept over several auto-saves");
    app.settings.air_speed_m_s = 12.0;
    let saved = app.storage_text();
    assert!(saved.contains("\"air_speed_m_s\":12"), "{saved}");
    app.settings.air_speed_m_s = 15.0;
    assert_ne!(
        app.storage_text(),
        raw,
        "once changed, the app's own settings are saved"
    );
}

#[test]
fn set_while_paused_applies_at_the_next_frame_and_state_reports_contact() {
    let mut h = harness([1280.0, 720.0]);
    let shared = h.state().shared().clone();
    shared.set_json(r#"{"paused": true}"#).unwrap();
    h.run_steps(1);
    assert!(h.state().settings.paused);
    shared.set_json(r#"{"air_speed_m_s": 14}"#).unwrap();
    h.run_steps(1);
    let snap = shared.snapshot();
    assert!(snap.paused && snap.air_speed_m_s == 14.0, "{snap:?}");
    // `in_contact` and the contact metrics are part of state()
    let v: serde_json::Value = serde_json::from_str(&shared.state_json()).unwrap();
    assert_eq!(v["in_contact"], false);
    assert!(v["metrics"]["contact_fraction"].is_number(), "{v}");
    assert!(v["metrics"].get("first_contact_s").is_some(), "{v}");
}

#[test]
fn the_figures_panel_makes_a_thesis_figure_from_sim_core() {
    use app::panels::figures::labels as f;
    let mut h = harness([1280.0, 900.0]);
    for n in h.state().panel_names() {
        h.state_mut().set_panel_open(n, n == "Thesis figures");
    }
    h.run_steps(2);
    assert!(h.query_by_label_contains("making figure").is_none());
    h.get_by_label(f::MAKE).click();
    h.run_steps(1);
    h.run_steps(3);
    // The default figure, 5.7 (MR patch spectra): its thesis caption and our numbers shown,
    // the figure the same as sim-core's.
    assert!(
        h.query_by_label_contains("Figure 5.7: Experimental frequency responses")
            .is_some()
    );
    assert!(
        h.query_by_label_contains("Ours: mr-patch-h2hinf: H1 of tip over load")
            .is_some()
    );
    let made = sim_core::figures::figure("5.7").unwrap();
    assert!(
        h.query_by_label_contains(&format!("Ours: {}", made.ours))
            .is_some()
    );
}

#[test]
fn the_lumped_model_runs_the_engine_and_the_design_on_its_modes() {
    let mut h = harness([1280.0, 900.0]);
    h.get_by_label(labels::LUMPED_MODEL).click();
    h.run_steps(3);
    let s = &h.state().settings;
    assert_eq!(s.blade_model, sim_core::scenario::StructuralModel::Lumped);
    let snap = h.state().shared().snapshot();
    assert_eq!(snap.blade_model, "lumped-7");
    assert!(snap.error.is_none(), "{:?}", snap.error);
    // The run's scenario is the lumped one, and its design plant has the lumped model's modes
    // (7 elements: mode 1 of the MR patch 8.20 Hz, below the beam's).
    let sc = app::engine::scenario(s, s.blade).unwrap();
    assert_eq!(sc.blade.model, sim_core::scenario::StructuralModel::Lumped);
    assert_eq!(sc.blade.elements, 7);
    let lumped = sim_core::scenario::design::design_plant(&sc).unwrap();
    let beam = sim_core::scenario::design::design_plant(&sim_core::scenario::Scenario {
        blade: sim_core::scenario::BladeSection {
            model: sim_core::scenario::StructuralModel::Beam,
            ..sc.blade.clone()
        },
        ..sc.clone()
    })
    .unwrap();
    let f1 = |p: &sim_core::plant::DesignPlant| {
        sim_core::lti::natural_frequencies_rad_s(&p.full.a).unwrap()[0] / std::f64::consts::TAU
    };
    assert!(
        f1(&lumped) < f1(&beam) - 0.05,
        "{} vs {}",
        f1(&lumped),
        f1(&beam)
    );
    let t0 = h.state().model.time_s();
    h.run_steps(5);
    assert!(h.state().model.time_s() > t0);
}

/// Whether the settings show every field of a lesson step's patch (a preset is checked by the
/// fields it sets, not by its name: a later field of the patch may change it).
fn shows_patch(
    settings: &Settings,
    patch: &serde_json::Map<String, serde_json::Value>,
) -> Result<(), String> {
    let now = serde_json::to_value(settings).map_err(|e| e.to_string())?;
    for (k, v) in patch {
        if k == "preset" {
            continue;
        }
        if now.get(k) != Some(v) {
            return Err(format!("{k}: {:?}, the step sets {v}", now.get(k)));
        }
    }
    Ok(())
}

#[test]
fn every_step_of_every_lesson_sets_the_simulator_up_and_opens_its_panels() {
    let mut h = harness([1280.0, 720.0]);
    let shared = h.state().shared().clone();
    let lessons = app::lessons::all();
    assert_eq!(lessons.len(), 8);
    for l in lessons {
        for (i, step) in l.steps.iter().enumerate() {
            let k = i + 1;
            let patch = serde_json::json!({ "lesson": l.id, "lesson_step": k }).to_string();
            shared
                .set_json(&patch)
                .unwrap_or_else(|e| panic!("{} step {k}: {e}", l.id));
            h.run_steps(3);
            let s = &h.state().settings;
            assert_eq!((s.lesson.as_str(), s.lesson_step), (l.id.as_str(), k));
            shows_patch(s, &step.set).unwrap_or_else(|e| panic!("{} step {k}: {e}", l.id));
            for p in &step.panels {
                assert!(
                    h.state().panel_open(p),
                    "{} step {k}: panel {p} is not open",
                    l.id
                );
            }
            // The question with the model's numbers filled in for this step.
            let [_, _, question, _] = app::lesson_numbers::filled(step, &h.state().settings);
            assert!(
                !question.contains('{') && h.query_by_label_contains(&question).is_some(),
                "{} step {k}: question shown: {question}",
                l.id
            );
            let state: serde_json::Value = serde_json::from_str(&shared.state_json()).unwrap();
            assert_eq!(state["lesson"], l.id.as_str());
            assert_eq!(state["lesson_step"], k);
            assert!(
                state["error"].is_null(),
                "{} step {k}: {}",
                l.id,
                state["error"]
            );
        }
    }
    // The lesson bar's buttons: back one step, then leave.
    h.get_by_label("< Previous").click();
    h.run_steps(2);
    assert_eq!(h.state().settings.lesson_step, lessons[7].steps.len() - 1);
    h.get_by_label("Leave the lesson").click();
    h.run_steps(2);
    assert_eq!(
        (
            h.state().settings.lesson.as_str(),
            h.state().settings.lesson_step
        ),
        ("", 0)
    );
    // Bad addresses are refused with the field named, and change nothing.
    let e = shared
        .set_json(r#"{"lesson": "modes", "lesson_step": 9}"#)
        .unwrap_err();
    assert!(
        e.contains("lesson_step") && e.contains("allowed 1 to 3"),
        "{e}"
    );
    let e = shared.set_json(r#"{"lesson": "nope"}"#).unwrap_err();
    assert!(e.contains("lesson") && e.contains("modes"), "{e}");
}

#[test]
fn a_steps_action_done_by_the_student_shows_what_moved() {
    let mut h = harness([1280.0, 720.0]);
    let shared = h.state().shared().clone();
    shared
        .set_json(r#"{"lesson": "robust", "lesson_step": 2}"#)
        .unwrap();
    h.run_steps(3);
    let state = |_: &Harness<'static, BladeApp>| -> serde_json::Value {
        serde_json::from_str(&shared.state_json()).unwrap()
    };
    let before = state(&h);
    assert_eq!(
        before["lesson_action"]["done"], false,
        "{}",
        before["lesson_action"]
    );
    assert!(h.query_by_label_contains("Your turn").is_some());
    // The student switches to Design 2, as the step asks.
    shared.set_json(r#"{"design": 2}"#).unwrap();
    h.run_steps(3);
    let after = state(&h);
    let a = &after["lesson_action"];
    assert_eq!(a["done"], true, "{a}");
    let outcomes = a["outcomes"].as_array().unwrap();
    assert_eq!(outcomes.len(), 2);
    for o in outcomes {
        assert_eq!(o["holds"], true, "{o}");
    }
    // Mode 2's peak reduction rose: the page prints before -> after.
    let (b, x) = (
        outcomes[1]["before"].as_f64().unwrap(),
        outcomes[1]["after"].as_f64().unwrap(),
    );
    assert!(x > b, "{b} -> {x}");
    assert!(h.query_by_label_contains("You did it").is_some());
    assert_eq!(h.query_all_by_label_contains("(as expected)").count(), 2);
}

#[test]
fn the_sandbox_runs_a_refused_controller_and_leaving_it_restores_the_last_that_passed() {
    let mut h = harness([1280.0, 720.0]);
    let shared = h.state().shared().clone();
    shared.set_json(r#"{"preset": "mr-patch-h2hinf"}"#).unwrap();
    h.run_steps(3);
    run_sim(&mut h, 1.5);
    // A large positive gain: the checks refuse it (the loop is unstable).
    let bad = r#"{"controller": "custom", "custom_controller": "tf([3e4], [1])"}"#;
    let e = shared.set_json(bad).unwrap_err();
    assert!(e.contains("unstable") || e.contains("stab"), "{e}");
    let state = || -> serde_json::Value { serde_json::from_str(&shared.state_json()).unwrap() };
    h.run_steps(2);
    assert_eq!(state()["controller"], "mixed", "a refusal changes nothing");
    // In the sandbox it runs, and the page says why the checks refuse it.
    shared.set_json(r#"{"sandbox": true}"#).unwrap();
    shared.set_json(bad).unwrap();
    h.run_steps(3);
    assert_eq!(
        state()["controller_source"],
        "sandbox",
        "{}",
        state()["error"]
    );
    assert!(h.query_by_label_contains("SANDBOX").is_some());
    run_sim(&mut h, 3.0);
    let m = h.state().model.runs[0].recorder().metrics();
    assert!(
        !m.stable || m.control_made_worse,
        "the refused loop misbehaves: {}",
        m.outcome()
    );
    // Leaving the sandbox brings the last controller that passed back.
    shared.set_json(r#"{"sandbox": false}"#).unwrap();
    h.run_steps(3);
    let s = state();
    assert_eq!(
        (s["controller"].as_str(), s["sandbox"].as_bool()),
        (Some("mixed"), Some(false))
    );
    assert_ne!(s["controller_source"], "sandbox");
}

#[test]
fn a_lesson_link_opens_its_step() {
    let s = Settings::from_fragment("#lesson=electromagnet&step=2").unwrap();
    assert_eq!((s.lesson.as_str(), s.lesson_step), ("electromagnet", 2));
    // The step asks the student to raise the bias to 3 A: it starts at 2 A.
    assert_eq!(s.bias_current_a, 2.0);
    let s = Settings::from_fragment("#lesson=load").unwrap();
    assert_eq!(s.lesson_step, 1);
    assert!(Settings::from_fragment("#lesson=load&step=4").is_err());
}

#[test]
fn presentation_mode_toggles_by_key_and_by_set_and_shows_the_runs_numbers() {
    let mut h = harness([1920.0, 1080.0]);
    let shared = h.state().shared().clone();
    shared
        .set_json(r#"{"preset": "mr-patch-h2hinf", "paused": false}"#)
        .unwrap();
    run_sim(&mut h, 1.5);
    shared
        .set_json(r#"{"presentation": true, "paused": true}"#)
        .unwrap();
    h.run_steps(3);
    assert!(h.state().settings.presentation);
    let k = h.state().model.key_numbers().expect("key numbers");
    assert!(
        k.tip_rms_uncontrolled_mm > k.tip_rms_mm && k.reduction_db > 3.0,
        "{k:?}"
    );
    for text in [
        format!("{:.3} mm", k.tip_rms_mm),
        format!("{:.3} mm", k.tip_rms_uncontrolled_mm),
        format!("{:.1} dB", k.reduction_db),
        k.run_reduction_db
            .map_or_else(|| h.state().model.settling_text(), |r| format!("{r:.1} dB")),
        format!("{:.3} W", k.mean_power_w),
    ] {
        assert!(
            h.query_by_label(&text).is_some(),
            "presentation shows {text}"
        );
    }
    let state: serde_json::Value = serde_json::from_str(&shared.state_json()).unwrap();
    assert_eq!(state["presentation"], true);
    assert_eq!(state["key_numbers"]["reduction_db"], k.reduction_db);
    // The P key toggles it off again.
    h.key_press(egui::Key::P);
    h.run_steps(2);
    assert!(!h.state().settings.presentation);
}

#[test]
fn in_presentation_mode_the_controls_float_over_the_page_and_push_nothing() {
    let mut h = harness([1920.0, 1080.0]);
    let shared = h.state().shared().clone();
    shared
        .set_json(r#"{"preset": "mr-patch-h2hinf", "presentation": true, "paused": true}"#)
        .unwrap();
    h.run_steps(4);
    let panel_rect = |h: &Harness<'static, BladeApp>, id: &str| {
        h.state()
            .snapshot()
            .panels
            .iter()
            .find(|p| p.id == id)
            .and_then(|p| p.rect)
            .expect("panel reported")
    };
    let before = panel_rect(&h, "Tip motion and control input");
    h.get_by_label("Controls").click();
    h.run_steps(3);
    assert!(
        h.query_by_role_and_label(egui::accesskit::Role::Slider, labels::AIR_SPEED)
            .is_some(),
        "the controls are open"
    );
    let after = panel_rect(&h, "Tip motion and control input");
    assert_eq!(before, after, "opening the controls moved the tip plots");
    let snap = h.state().snapshot();
    let tip = snap
        .panels
        .iter()
        .find(|p| p.id == "Tip motion and control input");
    assert!(
        tip.is_some_and(|p| p.open && p.errors.is_empty()),
        "{tip:?}"
    );
    assert!(
        snap.plots.iter().any(|p| p.id == "tip_controlled"),
        "{:?}",
        snap.plots
    );
}

#[test]
fn mode_shapes_panel_shows_the_linear_plants_modes() {
    let mut h = harness([1280.0, 720.0]);
    let shared = h.state().shared().clone();
    shared
        .set_json(r#"{"blade": "mr-filled", "controller": "off"}"#)
        .unwrap();
    h.run_steps(2);
    // Only this panel open, so its controls are on screen to be clicked.
    for n in h.state().panel_names() {
        h.state_mut().set_panel_open(n, n == "Mode shapes");
    }
    h.run_steps(3);
    let model = h.state().model.runs[0].scenario.plant_model().unwrap();
    let with = model.linear_modes(true, 81).unwrap();
    let text = format!(
        "MR-filled: mode 1 at {:.2} Hz (with the bias's negative stiffness)",
        with.freq_hz[0]
    );
    assert!(h.query_by_label(&text).is_some(), "{text}");
    h.get_by_label("mode 2").click();
    h.run_steps(2);
    let text = format!(
        "MR-filled: mode 2 at {:.2} Hz (with the bias's negative stiffness)",
        with.freq_hz[1]
    );
    assert!(h.query_by_label(&text).is_some(), "{text}");
    h.get_by_label("with the magnet's negative stiffness (bias current)")
        .click();
    h.run_steps(3);
    let bare = model.linear_modes(false, 81).unwrap();
    let text = format!("MR-filled: mode 2 at {:.2} Hz", bare.freq_hz[1]);
    assert!(h.query_by_label(&text).is_some(), "{text}");
}

#[test]
fn robustness_map_fills_in_over_frames_and_is_bladesim_sweeps_map() {
    let mut h = harness([1280.0, 720.0]);
    let shared = h.state().shared().clone();
    shared.set_json(r#"{"preset": "mr-patch-h2hinf"}"#).unwrap();
    h.run_steps(3);
    for n in h.state().panel_names() {
        h.state_mut().set_panel_open(n, n == "Robustness map");
    }
    let mut frames = 0;
    loop {
        h.step();
        frames += 1;
        let (done, total) = h.state().model.robustness.progress();
        if total > 0 && done == total {
            break;
        }
        assert!(
            frames < 2000,
            "map not done after {frames} frames ({done} of {total})"
        );
    }
    let m = &h.state().model.robustness;
    let axes = m.axes.clone().expect("axes");
    let mut base = h.state().model.runs[0].scenario.clone();
    base.blade.added_mass_fraction = 0.0;
    let cli = sim_core::scenario::sweep::sweep(&base, &axes).expect("sweep");
    assert_eq!(m.cells, cli, "the page's map is bladesim sweep's");
    assert_eq!(m.cells.len(), 42);
    assert!(m.cells.iter().any(|c| c.stable) && m.cells.iter().any(|c| !c.stable));
}

/// A file dropped on the window, as eframe hands it to the app natively.
#[derive(Debug)]
struct FileOnDisk(std::path::PathBuf);

impl egui::DroppedFile for FileOnDisk {
    fn path(&self) -> &std::path::Path {
        &self.0
    }

    fn bytes(&self) -> Result<Vec<u8>, String> {
        std::fs::read(&self.0).map_err(|e| e.to_string())
    }
}

#[test]
fn your_own_controller_runs_from_the_design_panel_and_a_refused_one_changes_nothing() {
    use app::panels::design::labels as d;
    let fixtures = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../sim-core/tests/fixtures/custom"
    );
    let lqg = std::fs::read_to_string(format!("{fixtures}/lqg-discrete.json")).unwrap();
    let expected: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(format!("{fixtures}/lqg-expected.json")).unwrap(),
    )
    .unwrap();
    // Tall enough that the design panel's last section is on screen for the clicks.
    let mut h = harness([1280.0, 1600.0]);
    let shared = h.state().shared().clone();
    shared.set_json(r#"{"preset": "mr-patch-h2hinf"}"#).unwrap();
    for n in h.state().panel_names() {
        h.state_mut()
            .set_panel_open(n, n == "Controller design" || n.starts_with("Bode"));
    }
    h.run_steps(2);
    let running = h.state().model.main_design().unwrap().method;
    let text = |h: &mut Harness<'static, BladeApp>, t: &str| {
        let node =
            h.get_by_role_and_label(egui::accesskit::Role::MultilineTextInput, d::CUSTOM_TEXT);
        node.focus();
        h.run_steps(1);
        h.get_by_role_and_label(egui::accesskit::Role::MultilineTextInput, d::CUSTOM_TEXT)
            .type_text(t);
        h.run_steps(2);
    };
    // A loop gain of 10^4 is refused in the panel; the thesis's design keeps running.
    text(&mut h, r#"{"num": [1e8], "den": [1]}"#);
    h.get_by_label(d::RUN_CUSTOM).click();
    h.run_steps(2);
    assert!(h.query_by_label_contains("Not run").is_some());
    assert_eq!(h.state().settings.controller, running);
    assert_eq!(h.state().model.main_design().unwrap().method, running);

    // A file dropped on the window fills the box.
    h.input_mut()
        .dropped_files
        .push(std::sync::Arc::new(FileOnDisk(
            format!("{fixtures}/lqg-discrete.json").into(),
        )));
    h.run_steps(2);
    let boxed = h
        .get_by_role_and_label(egui::accesskit::Role::MultilineTextInput, d::CUSTOM_TEXT)
        .value()
        .unwrap_or_default();
    assert_eq!(boxed, lqg);

    // The python-control LQG runs, with python-control's per-mode reduction.
    shared
        .set_json(&serde_json::json!({"controller": "custom", "custom_controller": serde_json::from_str::<serde_json::Value>(&lqg).unwrap()}).to_string())
        .unwrap();
    h.run_steps(2);
    let snap = h.state().shared().snapshot();
    assert_eq!(snap.controller, "custom");
    assert_eq!(snap.controller_source, "custom");
    let ours = snap.design_gain_reduction_db.unwrap();
    for (k, want) in expected["gain_reduction_db"]
        .as_array()
        .unwrap()
        .iter()
        .enumerate()
    {
        let want = want.as_f64().unwrap();
        assert!(
            (ours[k] - want).abs() < 0.01,
            "mode {}: {} vs {want}",
            k + 1,
            ours[k]
        );
    }
    // The Bode panel shows it beside the thesis's design.
    let bode = app::panels::bode::bode_data(&h.state().settings, &h.state().model).unwrap();
    let (label, mag) = bode.reference.expect("the thesis's design beside yours");
    assert!(label.starts_with("thesis H2/Hinf Design 1"), "{label}");
    assert_eq!(mag.len(), bode.response.closed_mag_db.len());
    assert_ne!(mag, bode.response.closed_mag_db);
    // It is part of the share link while it runs.
    let restored = Settings::from_fragment(&h.state().settings.to_fragment()).unwrap();
    assert_eq!(
        restored.custom_controller,
        h.state().settings.custom_controller
    );
    let mut off = h.state().settings.clone();
    off.controller = DesignMethod::Off;
    assert!(!off.to_fragment().contains("custom_controller"));

    // Through set(): a wrong size and an unstable loop are refused, naming why; nothing changes.
    for (bad, why) in [
        (
            r#"{"a": [[-1]], "b": [[1, 1]], "c": [[1]], "d": [[0, 0]]}"#,
            "1 input",
        ),
        (r#"{"num": [-1e8], "den": [1]}"#, "unstable"),
        (
            r#"{"num": [1], "den": [1], "dt": 0.01}"#,
            "controller.system.dt",
        ),
    ] {
        let patch = format!(r#"{{"custom_controller": {bad}}}"#);
        let err = shared.set_json(&patch).unwrap_err();
        assert!(err.contains(why), "{bad}: {err}");
    }
    h.run_steps(2);
    assert_eq!(h.state().shared().snapshot().controller_source, "custom");
}

#[test]
fn every_control_on_screen_is_reachable_by_the_tab_key() {
    use egui::accesskit::Role;
    use egui_kittest::kittest::NodeT;
    // The side panel's controls, the top bar and the open panels' controls: each takes the
    // keyboard focus by Tab alone, in some order, and has a label. Every panel is open.
    let mut h = harness([1600.0, 4000.0]);
    for n in h.state().panel_names() {
        h.state_mut().set_panel_open(n, true);
    }
    h.run_steps(2);
    let interactive = [
        Role::Button,
        Role::RadioButton,
        Role::CheckBox,
        Role::Slider,
        Role::SpinButton,
        Role::ComboBox,
        Role::TextInput,
        Role::MultilineTextInput,
        Role::Link,
    ];
    let controls: Vec<(String, String)> = h
        .query_all_by(|n| interactive.contains(&n.role()) && !n.is_disabled() && !n.is_hidden())
        .map(|n| {
            let a = n.accesskit_node();
            (
                format!("{:?}", a.id()),
                a.label().unwrap_or_else(|| format!("{:?}", a.role())),
            )
        })
        .collect();
    assert!(controls.len() > 20, "{} controls", controls.len());
    let mut reached = std::collections::HashSet::new();
    for _ in 0..3 * controls.len() {
        h.key_press(egui::Key::Tab);
        h.run_steps(1);
        if let Some(n) = h.query_by(|n| n.is_focused()) {
            reached.insert(format!("{:?}", n.accesskit_node().id()));
        }
    }
    let missed: Vec<&String> = controls
        .iter()
        .filter(|(id, _)| !reached.contains(id))
        .map(|(_, l)| l)
        .collect();
    assert!(missed.is_empty(), "not reachable by Tab: {missed:?}");
    // Each has a name for a screen reader (AccessKit): none is known by its role alone.
    let unnamed: Vec<&String> = controls
        .iter()
        .map(|(_, l)| l)
        .filter(|l| interactive.iter().any(|r| **l == format!("{r:?}")))
        .collect();
    assert!(unnamed.is_empty(), "controls without a label: {unnamed:?}");
}

#[test]
fn the_your_controller_lessons_numbers_are_the_models() {
    // Lesson 8's step 1 quotes the model's reductions ({peak_reduction_db:N}); step 2's action
    // raises them; the refused controllers name their unstable poles.
    let mut h = harness([1280.0, 720.0]);
    let shared = h.state().shared().clone();
    let reduction = |h: &mut Harness<'static, BladeApp>, patch: &str| {
        shared.set_json(patch).unwrap();
        h.run_steps(3);
        h.state()
            .shared()
            .snapshot()
            .design_gain_reduction_db
            .unwrap()
    };
    let r = reduction(&mut h, r#"{"lesson": "your-controller", "lesson_step": 1}"#);
    assert!(
        (r[0] - 19.18).abs() < 0.005 && (r[1] - 4.45).abs() < 0.005,
        "{r:?}"
    );
    // Step 2 leaves the student's action undone: the step-1 controller runs until the
    // numerator is made ten times larger, which raises both reductions.
    let before = reduction(&mut h, r#"{"lesson": "your-controller", "lesson_step": 2}"#);
    assert_eq!(before, r, "step 2 starts where step 1 ended");
    let after = reduction(
        &mut h,
        r#"{"custom_controller": {"num": [-1800000, 0], "den": [1, 264, 35530]}}"#,
    );
    assert!(
        after[0] > before[0] + 10.0 && after[1] > before[1] + 5.0,
        "{before:?} -> {after:?}"
    );
    for (num, pole) in [("-18000000", "152.9"), ("180000", "3.72")] {
        let patch =
            format!(r#"{{"custom_controller": {{"num": [{num}, 0], "den": [1, 264, 35530]}}}}"#);
        let e = shared.set_json(&patch).unwrap_err();
        assert!(e.contains("unstable") && e.contains(pole), "{num}: {e}");
    }
}

#[test]
fn the_bode_panel_draws_the_open_loop_on_every_blade_of_the_modes_lesson() {
    // The hollow blade has no actuator: no W1 or Delta_m, but the open loop is drawn.
    let mut h = harness([1280.0, 720.0]);
    let shared = h.state().shared().clone();
    for k in 1..=3 {
        let patch = format!(r#"{{"lesson": "modes", "lesson_step": {k}}}"#);
        shared.set_json(&patch).unwrap();
        h.run_steps(3);
        let bode = app::panels::bode::bode_data(&h.state().settings, &h.state().model)
            .unwrap_or_else(|e| panic!("modes step {k}: {e}"));
        assert!(
            bode.response.open_mag_db.iter().all(|m| m.is_finite()),
            "modes step {k}"
        );
    }
}

#[test]
fn a_typed_answer_is_checked_against_the_models_value_for_the_running_settings() {
    let mut h = harness([1280.0, 720.0]);
    let shared = h.state().shared().clone();
    shared
        .set_json(r#"{"lesson": "electromagnet", "lesson_step": 2}"#)
        .unwrap();
    h.run_steps(3);
    let state = |h: &Harness<'static, BladeApp>| -> serde_json::Value {
        serde_json::from_str(&h.state().shared().state_json()).unwrap()
    };
    assert!(state(&h)["lesson_check"].is_null(), "no answer yet");
    // The first mode at the step's 2 A bias, from the model.
    let f2: f64 = app::lesson_numbers::fill("{mode_hz:1}", &h.state().settings)
        .unwrap()
        .parse()
        .unwrap();
    shared
        .set_json(&format!(r#"{{"lesson_answer": {f2}}}"#))
        .unwrap();
    h.run_steps(3);
    let c = &state(&h)["lesson_check"];
    assert_eq!(
        (c["correct"].as_bool(), c["given"].as_f64()),
        (Some(true), Some(f2)),
        "{c}"
    );
    // The student raises the bias as asked: the same number is now wrong (the mode moved).
    shared.set_json(r#"{"bias_current_a": 3.0}"#).unwrap();
    h.run_steps(3);
    let c = &state(&h)["lesson_check"];
    assert_eq!(c["correct"], false, "{c}");
    assert!(c["expected"].as_f64().unwrap() < f2, "{c}");
    // A bad answer is refused and changes nothing; another step forgets the answer.
    assert!(shared.set_json(r#"{"lesson_answer": "nine"}"#).is_err());
    shared
        .set_json(r#"{"lesson": "electromagnet", "lesson_step": 3}"#)
        .unwrap();
    h.run_steps(3);
    assert!(state(&h)["lesson_check"].is_null());
    assert!(h.state().settings.lesson_answer.is_none());
}

#[test]
fn the_control_toggle_switches_the_running_controller_without_a_restart_or_a_kick() {
    let mut h = harness([1280.0, 720.0]);
    let shared = h.state().shared().clone();
    shared
        .set_json(r#"{"preset": "mr-patch-h2hinf", "paused": false}"#)
        .unwrap();
    run_sim(&mut h, 2.0);
    assert!(
        h.state().model.runs[0].last().control_on,
        "control on at 1 s"
    );
    // Off: time goes on, the controller is held back.
    shared.set_json(r#"{"control_on": false}"#).unwrap();
    let t_off = h.state().model.time_s();
    run_sim(&mut h, 1.5);
    assert!(h.state().model.time_s() > t_off + 1.0, "no restart");
    assert!(!h.state().model.runs[0].last().control_on);
    let state: serde_json::Value = serde_json::from_str(&shared.state_json()).unwrap();
    assert_eq!(state["control_on"], false);
    // On again: in the second after the switch the tip stays within 1.2 times the twin's peak.
    shared.set_json(r#"{"control_on": true}"#).unwrap();
    h.run_steps(1);
    let t_on = h.state().model.time_s();
    run_sim(&mut h, 1.2);
    let rec = h.state().model.runs[0].recorder();
    let (mut peak, mut twin) = (0.0f64, 0.0f64);
    for s in rec
        .samples()
        .filter(|s| s.t_s > t_on && s.t_s <= t_on + 1.0)
    {
        assert!(s.control_on, "on after the switch at {}", s.t_s);
        peak = peak.max(s.tip_m.abs());
        twin = twin.max(s.tip_uncontrolled_m.abs());
    }
    assert!(twin > 0.0 && peak <= 1.2 * twin, "peak {peak} twin {twin}");
}

#[test]
fn a_challenge_runs_to_its_duration_and_is_judged_as_bladesim_check_judges_it() {
    use sim_core::scenario::challenge::{Challenge, design_values, evaluate, observed};
    let mut h = harness([1280.0, 720.0]);
    let shared = h.state().shared().clone();
    shared
        .set_json(r#"{"challenge": "heavier-blade", "paused": false}"#)
        .unwrap();
    h.run_steps(2);
    assert_eq!(h.state().settings.preset.id(), "mr-patch-h2hinf-added-mass");
    // Run past the duration: the run stops there.
    run_sim(&mut h, 12.0);
    let snap = h.state().snapshot();
    let page = snap.challenge.expect("state().challenge");
    assert!(page.done && (page.t_s - 10.0).abs() < 1e-3, "{page:?}");
    // The CLI's run: the preset for the challenge's duration, the same evaluate().
    let ch = Challenge::shipped("heavier-blade").unwrap();
    let mut sc = sim_core::scenario::Scenario::preset(&ch.preset).unwrap();
    sc.duration_s = ch.duration_s;
    let d = sim_core::scenario::design::design(&sc).unwrap();
    let run = sc.run(sim_core::scenario::Recording::MetricsOnly).unwrap();
    let values = d.as_deref().map(design_values);
    let cli = evaluate(&ch, &observed(&run.recorder.metrics(), values.as_ref())).unwrap();
    assert_eq!(page.result.passed, cli.passed);
    for (p, c) in page.result.criteria.iter().zip(&cli.criteria) {
        assert_eq!(p.passed, c.passed, "{p:?} vs {c:?}");
        match (p.value.as_f64(), c.value.as_f64()) {
            (Some(a), Some(b)) => assert!((a - b).abs() <= 1e-9 * b.abs().max(1.0), "{a} vs {b}"),
            _ => assert_eq!(p.value, c.value),
        }
    }
    // The bar says so; a new controller runs the challenge again from t = 0.
    assert!(h.query_by_label_contains("PASSED").is_some());
    shared.set_json(r#"{"controller": "lqg"}"#).unwrap();
    h.run_steps(2);
    let t = h.state().model.time_s();
    assert!(
        t < 5.0,
        "a new controller restarts the challenge (t = {t} s)"
    );
    // Leaving it lets the run go on past the duration.
    shared.set_json(r#"{"challenge": ""}"#).unwrap();
    h.run_steps(1);
    assert!(h.state().snapshot().challenge.is_none());
}
