//! Method `custom`: a controller designed elsewhere runs on the blade, checked and evaluated
//! like the thesis's designs, and a controller that cannot run is refused with its reason.
#![allow(clippy::unwrap_used)] // test helpers: a failed unwrap is a failed test

mod common;

use sim_core::lti::SysJson;
use sim_core::scenario::design::design_plant;
use sim_core::scenario::{Recording, Scenario};
use sim_core::synthesis::{CustomSystem, DesignMethod, TransferFunctionJson};

const FIXTURES: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/fixtures/custom");

fn fixture(name: &str) -> String {
    std::fs::read_to_string(format!("{FIXTURES}/{name}")).unwrap()
}

fn json(name: &str) -> serde_json::Value {
    serde_json::from_str(&fixture(name)).unwrap()
}

#[test]
fn the_fixture_plant_is_the_preset_design_plant() {
    // The python-control LQG was designed on this plant: if the model changes, the fixture
    // must be made again (tests/fixtures/custom/make_fixture.py).
    let stored: SysJson = serde_json::from_str(&fixture("plant-mr-patch-h2hinf.json")).unwrap();
    let stored = stored.to_state_space().unwrap();
    let now = design_plant(&Scenario::preset("mr-patch-h2hinf").unwrap())
        .unwrap()
        .full;
    for (name, x, y) in [
        ("a", &stored.a, &now.a),
        ("b", &stored.b, &now.b),
        ("c", &stored.c, &now.c),
    ] {
        assert!(
            (x - y).amax() <= 1e-9 * y.amax(),
            "plant {name} changed: regenerate the fixture"
        );
    }
}

#[test]
fn a_python_control_lqg_is_checked_as_python_control_computes_it() {
    let want = json("lqg-expected.json");
    let want_db: Vec<f64> = serde_json::from_value(want["gain_reduction_db"].clone()).unwrap();
    let want_rho = want["discrete_spectral_radius"].as_f64().unwrap();
    let sc = Scenario::preset("mr-patch-h2hinf").unwrap();
    for file in ["lqg-continuous.json", "lqg-discrete.json"] {
        let system = CustomSystem::from_json_text(&fixture(file)).unwrap();
        let (custom, d) = sc.with_custom_controller(system).unwrap();
        assert_eq!(custom.controller.method, DesignMethod::Custom);
        assert_eq!(d.gain_reduction_db.len(), want_db.len(), "{file}");
        for (k, (ours, theirs)) in d.gain_reduction_db.iter().zip(&want_db).enumerate() {
            assert!(
                (ours - theirs).abs() < 0.01,
                "{file} mode {}: {ours:.4} dB vs python-control {theirs:.4} dB",
                k + 1
            );
        }
        assert!(
            (d.discrete_spectral_radius - want_rho).abs() < 1e-6,
            "{file}: spectral radius {} vs {want_rho}",
            d.discrete_spectral_radius
        );
        // The run's command limits are the driver's, as for the thesis's designs.
        assert_eq!(d.command_limits, (-2.0, 15.0));
    }
}

#[test]
fn the_thesis_design_entered_as_custom_runs_the_same_simulation() {
    // `bladesim design --json` exports the running controller; entered again as a custom
    // controller it is the same closed loop, sample for sample.
    let mut sc = Scenario::preset("mr-patch-h2hinf").unwrap();
    sc.duration_s = 12.0;
    let d = sim_core::scenario::design::design(&sc).unwrap().unwrap();
    let system = CustomSystem::StateSpace(d.discrete.to_json());
    let (custom, _) = sc.with_custom_controller(system).unwrap();
    let a = sc.run(Recording::MetricsOnly).unwrap().recorder.metrics();
    let b = custom
        .run(Recording::MetricsOnly)
        .unwrap()
        .recorder
        .metrics();
    assert!(a.reduction_db > 5.0, "{a:?}");
    assert_eq!(a, b);
}

#[test]
fn a_transfer_function_is_a_controller_too() {
    // The velocity feedback of the design service, written as its transfer function
    // -g wf^2 s / (s^2 + 2 zeta_f wf s + wf^2), gives the same per-mode reduction.
    let sc = Scenario::preset("mr-patch-h2hinf")
        .unwrap()
        .with_controller(&sim_core::scenario::design::ControllerChoice::of(
            DesignMethod::VelocityFeedback,
            1,
        ));
    let vf = sim_core::scenario::design::design(&sc).unwrap().unwrap();
    let k = &vf.continuous;
    assert_eq!(k.nstates(), 2);
    // From the state space: num = C adj(sI - A) B + D det(sI - A) for a 2-state system.
    let (a, b, c) = (&k.a, &k.b, &k.c);
    let den = vec![
        1.0,
        -(a[(0, 0)] + a[(1, 1)]),
        a[(0, 0)] * a[(1, 1)] - a[(0, 1)] * a[(1, 0)],
    ];
    let cb = (c * b)[(0, 0)];
    let s0 = c[(0, 0)] * (a[(0, 1)] * b[(1, 0)] - a[(1, 1)] * b[(0, 0)])
        + c[(0, 1)] * (a[(1, 0)] * b[(0, 0)] - a[(0, 0)] * b[(1, 0)]);
    let d0 = k.d[(0, 0)];
    let num = vec![d0, cb + d0 * den[1], s0 + d0 * den[2]];
    let system = CustomSystem::TransferFunction(TransferFunctionJson { num, den, dt: None });
    let (_, d) = Scenario::preset("mr-patch-h2hinf")
        .unwrap()
        .with_custom_controller(system)
        .unwrap();
    for (x, y) in d.gain_reduction_db.iter().zip(&vf.gain_reduction_db) {
        assert!((x - y).abs() < 1e-6, "{x} vs {y}");
    }
    assert!(vf.gain_reduction_db[0] > 10.0);
}

fn refused(system: CustomSystem) -> String {
    Scenario::preset("mr-patch-h2hinf")
        .unwrap()
        .with_custom_controller(system)
        .expect_err("refused")
        .to_string()
}

fn gain(k: f64, dt: Option<f64>) -> CustomSystem {
    CustomSystem::TransferFunction(TransferFunctionJson {
        num: vec![k],
        den: vec![1.0],
        dt,
    })
}

#[test]
fn a_controller_that_cannot_run_is_refused_with_its_reason() {
    // Two inputs.
    let two = SysJson {
        a: vec![vec![-1.0]],
        b: vec![vec![1.0, 1.0]],
        c: vec![vec![1.0]],
        d: vec![vec![0.0, 0.0]],
        dt: None,
        q: None,
        r: None,
        inputs: None,
        outputs: None,
        state_names: None,
    };
    let e = refused(CustomSystem::StateSpace(two.clone()));
    assert!(
        e.contains("controller.system") && e.contains("1 input"),
        "{e}"
    );
    // A non-finite entry.
    let mut nan = two;
    nan.b = vec![vec![f64::NAN]];
    nan.d = vec![vec![0.0]];
    let e = refused(CustomSystem::StateSpace(nan));
    assert!(
        e.contains("controller.system") && e.contains("finite"),
        "{e}"
    );
    // Too many states (refused before any matrix is built).
    let e = refused(CustomSystem::TransferFunction(TransferFunctionJson {
        num: vec![1.0],
        den: vec![1.0; 1_000_001],
        dt: None,
    }));
    assert!(e.contains("1000000 states, allowed 0 to 200"), "{e}");
    // Sampled at another rate than the loop's 2 kHz.
    let e = refused(gain(1.0, Some(1e-3)));
    assert!(
        e.contains("controller.system.dt = 0.001") && e.contains("0.0005"),
        "{e}"
    );
    // A loop gain of 10^4: unstable either way round.
    for k in [1e8, -1e8] {
        let e = refused(gain(k, None));
        assert!(e.contains("unstable"), "gain {k}: {e}");
    }
    // Improper, and no system at all.
    let e = refused(CustomSystem::TransferFunction(TransferFunctionJson {
        num: vec![1.0, 0.0],
        den: vec![1.0],
        dt: None,
    }));
    assert!(e.contains("proper"), "{e}");
    let mut sc = Scenario::preset("mr-patch-h2hinf").unwrap();
    sc.controller = sim_core::synthesis::ControllerSpec::new(DesignMethod::Custom);
    let e = sim_core::scenario::design::design(&sc)
        .unwrap_err()
        .to_string();
    assert!(e.contains("needs a system"), "{e}");
    // A JSON text that is neither form says which form it was read as.
    let e = CustomSystem::from_json_text(r#"{"num": [1], "den": [1], "x": 2}"#).unwrap_err();
    assert!(e.contains("transfer function") && e.contains('x'), "{e}");
    let e = CustomSystem::from_json_text(r#"{"a": [[1]]}"#).unwrap_err();
    assert!(e.contains("SYS.json"), "{e}");
}

#[test]
fn a_scenario_file_may_name_a_custom_controller() {
    let preset = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../assets/presets/mr-patch-h2hinf.json"
    );
    let mut v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(preset).unwrap()).unwrap();
    v["controller"] = serde_json::json!({"method": "custom", "system": json("lqg-discrete.json")});
    let sc = Scenario::from_json_str(&v.to_string()).unwrap();
    let d = sim_core::scenario::design::design(&sc).unwrap().unwrap();
    assert_eq!(d.method, DesignMethod::Custom);
    assert!(d.gain_reduction_db[0] > 30.0, "{:?}", d.gain_reduction_db);
}

#[test]
fn the_cli_runs_a_custom_controller_and_names_the_flag_when_it_cannot() {
    let k = format!("{FIXTURES}/lqg-discrete.json");
    let want = json("lqg-expected.json");
    let d = common::json(&[
        "design",
        "--preset",
        "mr-patch-h2hinf",
        "--controller",
        &k,
        "--json",
    ]);
    assert_eq!(d["method"], "custom");
    let ours = d["gain_reduction_db"][0].as_f64().unwrap();
    let theirs = want["gain_reduction_db"][0].as_f64().unwrap();
    assert!((ours - theirs).abs() < 0.01, "{ours} vs {theirs}");
    let s = common::json(&[
        "simulate",
        "--preset",
        "mr-patch-h2hinf",
        "--controller",
        &k,
        "--duration",
        "12",
        "--json",
    ]);
    assert!(s["reduction_db"].as_f64().unwrap() > 5.0, "{s}");
    // The robustness map of your controller: its nominal cell is the design's reduction.
    let m = common::json(&[
        "sweep",
        "--preset",
        "mr-patch-h2hinf",
        "--controller",
        &k,
        "--added-mass-pct",
        "0:12:2",
        "--air-speed",
        "10:10:1",
        "--json",
    ]);
    let cells = m["cells"].as_array().unwrap();
    assert_eq!(cells.len(), 2);
    let nominal = cells[0]["reduction_db"][0].as_f64().unwrap();
    assert!((nominal - theirs).abs() < 0.01, "{nominal} vs {theirs}");
    let bad = std::env::temp_dir().join(format!("bladesim-custom-{}.json", std::process::id()));
    std::fs::write(&bad, r#"{"num": [1e8], "den": [1]}"#).unwrap();
    let (ok, _, err) = common::run(&[
        "simulate",
        "--preset",
        "mr-patch-h2hinf",
        "--controller",
        bad.to_str().unwrap(),
    ]);
    let _ = std::fs::remove_file(&bad);
    assert!(!ok);
    assert!(
        err.contains("--controller") && err.contains("unstable"),
        "{err}"
    );
}

#[test]
fn matlab_and_python_control_text_give_the_json_transfer_functions_controller() {
    let json = CustomSystem::from_json_text(
        r#"{"num": [-180000, 0], "den": [1, 264, 35530], "dt": null}"#,
    )
    .unwrap();
    for text in [
        "tf([-1.8e5 0], [1 264 35530])",
        "tf([-1.8e5, 0], [1, 264, 35530])",
        r#""tf([-1.8e5, 0], [1, 264, 35530])""#,
    ] {
        let read = if text.starts_with('"') {
            CustomSystem::from_json_text(text).unwrap()
        } else {
            CustomSystem::from_text(text).unwrap()
        };
        assert_eq!(read, json, "{text}");
    }
    let e = CustomSystem::from_json_text(r#""not a call""#).unwrap_err();
    assert!(e.contains("tf([num], [den]"), "{e}");
}
