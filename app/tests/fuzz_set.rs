//! Fixed-seed fuzzing of the page's inputs (issue 17): `set()` patches and stored settings.
//! A patch is applied (valid settings) or refused (nothing changes, a short error naming what
//! is wrong); stored settings always load, bad fields falling back to their defaults.
#![allow(clippy::unwrap_used)] // test helpers: a failed unwrap is a failed test

use app::elide::MAX_ERROR_CHARS;
use app::settings::Settings;
use app::shared::Shared;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde_json::{Value, json};

fn junk(rng: &mut ChaCha8Rng) -> Value {
    match rng.random_range(0..13) {
        0 => Value::Null,
        1 => json!(true),
        2 => json!(-1),
        3 => json!(99),
        4 => json!(1e308),
        5 => json!(1e-320),
        6 => json!(rng.random_range(-100.0..100.0)),
        7 => json!("mr-filled"),
        8 => json!("x".repeat(rng.random_range(0..5000))),
        9 => json!([1, "a"]),
        10 => json!({"nested": 1}),
        11 => json!(u64::MAX),
        _ => json!("mixed"),
    }
}

fn random_patch(rng: &mut ChaCha8Rng, keys: &[String]) -> String {
    let mut obj = serde_json::Map::new();
    for _ in 0..rng.random_range(0..4) {
        let key = if rng.random_bool(0.9) {
            keys[rng.random_range(0..keys.len())].clone()
        } else {
            "no_such_field".to_owned()
        };
        obj.insert(key, junk(rng));
    }
    match rng.random_range(0..10) {
        0 => junk(rng).to_string(),
        1 => {
            let mut t = Value::Object(obj).to_string();
            let mut k = rng.random_range(0..t.len().max(1));
            while !t.is_char_boundary(k) {
                k -= 1;
            }
            t.truncate(k);
            t
        }
        _ => Value::Object(obj).to_string(),
    }
}

#[test]
fn random_set_patches_apply_or_change_nothing() {
    let mut rng = ChaCha8Rng::seed_from_u64(17);
    let keys: Vec<String> = match serde_json::to_value(Settings::default()).unwrap() {
        Value::Object(m) => m.keys().cloned().collect(),
        _ => unreachable!(),
    };
    let shared = Shared::default();
    let (mut ok, mut refused) = (0, 0);
    for case in 0..2000 {
        let patch = random_patch(&mut rng, &keys);
        let before = shared.settings();
        match shared.set_json(&patch) {
            Ok(()) => {
                ok += 1;
                assert!(shared.settings().validate().is_ok(), "case {case}: {patch}");
            }
            Err(e) => {
                refused += 1;
                assert_eq!(
                    shared.settings(),
                    before,
                    "case {case}: a refused patch changed things"
                );
                assert!(
                    !e.is_empty() && e.chars().count() <= MAX_ERROR_CHARS + 60,
                    "case {case}: {} chars",
                    e.len()
                );
                assert!(
                    !e.contains(&"x".repeat(101)),
                    "case {case}: the error echoes the input"
                );
            }
        }
        // the same text as stored settings loads, bad fields replaced by their defaults
        let (s, warnings) = Settings::from_json_fieldwise(&patch);
        assert!(s.validate().is_ok(), "case {case}: {patch}");
        assert!(
            warnings
                .iter()
                .all(|w| w.chars().count() <= MAX_ERROR_CHARS + 60)
        );
    }
    assert!(ok > 100 && refused > 100, "{ok} applied, {refused} refused");
}
