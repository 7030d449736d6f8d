//! Fixed-seed fuzzing of user input (issue 17): mutated scenario files and SYS.json systems
//! with extreme entries. Every case must return (Ok or a readable error) quickly, never
//! panic, hang or produce non-finite results silently. Runs in seconds; `fuzz/` has the
//! cargo-fuzz targets for long runs by hand.
#![allow(clippy::unwrap_used)] // test helpers: a failed unwrap is a failed test

use std::time::{Duration, Instant};

use nalgebra::DMatrix;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde_json::{Value, json};
use sim_core::lti::{Discretization, StateSpace, c2d, care, eigenvalues, h2_norm, hinf_norm};
use sim_core::scenario::Scenario;

/// Values a careless or hostile user might put anywhere.
fn junk(rng: &mut ChaCha8Rng) -> Value {
    match rng.random_range(0..14) {
        0 => Value::Null,
        1 => json!(true),
        2 => json!(-1.0),
        3 => json!(0),
        4 => json!(1e308),
        5 => json!(-1e308),
        6 => json!(1e-320),
        7 => json!(rng.random_range(-1e6..1e6)),
        8 => json!("x"),
        9 => json!([1, 2, 3]),
        10 => json!({}),
        11 => json!({"a": 1}),
        12 => json!(u64::MAX),
        _ => json!("mr-filled"),
    }
}

/// Replaces, removes or adds one value somewhere in `v`.
fn mutate(v: &mut Value, rng: &mut ChaCha8Rng, depth: usize) {
    match v {
        Value::Object(map) if !map.is_empty() => {
            let keys: Vec<String> = map.keys().cloned().collect();
            let key = &keys[rng.random_range(0..keys.len())];
            match rng.random_range(0..10) {
                0 => {
                    map.remove(key);
                }
                1 => {
                    map.insert("unexpected_field".into(), junk(rng));
                }
                2..=4 => {
                    map.insert(key.clone(), junk(rng));
                }
                _ if depth < 6 => mutate(map.get_mut(key).unwrap(), rng, depth + 1),
                _ => {
                    map.insert(key.clone(), junk(rng));
                }
            }
        }
        Value::Array(items) if !items.is_empty() => {
            let i = rng.random_range(0..items.len());
            if rng.random_bool(0.5) {
                items[i] = junk(rng);
            } else {
                mutate(&mut items[i], rng, depth + 1);
            }
        }
        Value::Number(n) => {
            let x = n.as_f64().unwrap_or(0.0);
            let scaled = match rng.random_range(0..5) {
                0 => -x,
                1 => x * 1e3,
                2 => x * 1e-3,
                3 => x + 1.0,
                _ => 0.0,
            };
            *v = json!(scaled);
        }
        other => *other = junk(rng),
    }
}

#[test]
fn mutated_scenario_files_are_read_or_refused_with_a_reason() {
    let mut rng = ChaCha8Rng::seed_from_u64(17);
    let names = Scenario::preset_names();
    let start = Instant::now();
    let (mut accepted, mut refused) = (0, 0);
    for case in 0..1500 {
        let preset = names[case % names.len()];
        let mut v: Value =
            serde_json::from_str(&Scenario::preset(preset).unwrap().to_json_string()).unwrap();
        for _ in 0..rng.random_range(1..4) {
            mutate(&mut v, &mut rng, 0);
        }
        let mut text = v.to_string();
        match rng.random_range(0..8) {
            0 => text.insert(0, '\u{feff}'),
            1 => {
                // cut at a character boundary (the descriptions hold non-ASCII text)
                let mut k = rng.random_range(0..text.len());
                while !text.is_char_boundary(k) {
                    k -= 1;
                }
                text.truncate(k);
            }
            _ => {}
        }
        match Scenario::from_json_str(&text) {
            Ok(sc) => {
                accepted += 1;
                // a valid scenario builds its engine configuration or says why not
                if let Err(e) = sc.sim_config() {
                    assert!(!e.to_string().is_empty());
                }
            }
            Err(e) => {
                refused += 1;
                let msg = e.to_string();
                assert!(msg.len() > 10, "case {case}: {msg:?}");
                // a message is said once (the duplicated JSON errors)
                for needle in ["invalid type", "unknown field", "missing field"] {
                    assert!(msg.matches(needle).count() <= 1, "case {case}: {msg}");
                }
            }
        }
    }
    eprintln!("scenario cases: {accepted} accepted, {refused} refused");
    assert!(
        accepted > 50 && refused > 500,
        "{accepted} accepted, {refused} refused"
    );
    assert!(
        start.elapsed() < Duration::from_secs(120),
        "{:?}",
        start.elapsed()
    );
}

/// Entries that broke the numerics of issue 17 (overflow, repeated eigenvalues, subnormals).
fn entry(rng: &mut ChaCha8Rng) -> f64 {
    match rng.random_range(0..9) {
        0 => 0.0,
        1 => 1e308,
        2 => -1e308,
        3 => 1e300,
        4 => 1e-320,
        5 => -1.0,
        6 => 0.01,
        _ => rng.random_range(-10.0..10.0),
    }
}

fn random_system(rng: &mut ChaCha8Rng) -> StateSpace {
    let n = rng.random_range(1..9);
    let clustered = rng.random_bool(0.3);
    let a = DMatrix::from_fn(n, n, |i, j| {
        if clustered {
            if i == j { -1.0 } else { 0.01 }
        } else {
            entry(rng)
        }
    });
    let b = DMatrix::from_fn(n, 1, |_, _| entry(rng));
    let c = DMatrix::from_fn(1, n, |_, _| entry(rng));
    StateSpace::new(a, b, c, DMatrix::zeros(1, 1), None).unwrap()
}

/// Runs `f` and fails if it takes longer than `limit` (a hang shows as a slow case).
fn bounded<T>(what: &str, case: usize, f: impl FnOnce() -> T) -> T {
    let start = Instant::now();
    let out = f();
    assert!(
        start.elapsed() < Duration::from_secs(5),
        "case {case}: {what} took {:?}",
        start.elapsed()
    );
    out
}

#[test]
fn lti_routines_on_extreme_systems_return_finite_results_or_errors() {
    let mut rng = ChaCha8Rng::seed_from_u64(1717);
    for case in 0..300 {
        let sys = random_system(&mut rng);
        let n = sys.nstates();
        if let Ok(ev) = bounded("eigenvalues", case, || eigenvalues(&sys.a)) {
            assert_eq!(ev.len(), n);
            assert!(
                ev.iter().all(|z| z.re.is_finite() && z.im.is_finite()),
                "case {case}"
            );
        }
        let dt = [1e-3, 1.0, 1e10, 1e307][rng.random_range(0..4)];
        for method in [Discretization::Zoh, Discretization::Tustin] {
            if let Ok(d) = bounded("c2d", case, || c2d(&sys, dt, method)) {
                assert!(
                    d.a.iter().chain(d.b.iter()).all(|v| v.is_finite()),
                    "case {case}: c2d dt {dt}"
                );
            }
        }
        if let Ok(h2) = bounded("h2_norm", case, || h2_norm(&sys)) {
            assert!(!h2.is_nan(), "case {case}");
        }
        if let Ok((hinf, _)) = bounded("hinf_norm", case, || hinf_norm(&sys)) {
            assert!(!hinf.is_nan(), "case {case}");
        }
        let q = DMatrix::identity(n, n);
        let r = DMatrix::identity(1, 1);
        if let Ok(sol) = bounded("care", case, || care(&sys.a, &sys.b, &q, &r, None)) {
            assert!(sol.x.iter().all(|v| v.is_finite()), "case {case}");
        }
    }
}
