//! `bladesim check`: every shipped challenge passes with its preset's controller and fails with
//! a weak one; a student's stronger controller can pass; bad input is refused by name.

#![allow(clippy::unwrap_used)] // test helpers

mod common;

use common::{json, run};
use sim_core::scenario::challenge::CHALLENGE_IDS;

/// A band-passed velocity feedback u = K y, K = g s / (s^2 + 264 s + 35530) (the your-controller
/// lesson's form), written to a temporary file.
fn controller(gain: f64) -> std::path::PathBuf {
    let path = std::env::temp_dir().join(format!(
        "bladesim-check-k{gain}-{}.json",
        std::process::id()
    ));
    std::fs::write(
        &path,
        format!(r#"{{"num": [{gain}, 0], "den": [1, 264, 35530], "dt": null}}"#),
    )
    .unwrap();
    path
}

#[test]
fn every_challenge_file_is_shipped_and_there_are_at_least_six() {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/../assets/challenges");
    let mut files: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .filter_map(|e| {
            let name = e.unwrap().file_name().to_string_lossy().into_owned();
            name.strip_suffix(".json").map(str::to_owned)
        })
        .collect();
    files.sort();
    let mut ids: Vec<String> = CHALLENGE_IDS.iter().map(|s| (*s).to_owned()).collect();
    ids.sort();
    assert_eq!(files, ids);
    assert!(ids.len() >= 6);
}

#[test]
fn every_challenge_passes_with_its_presets_controller_and_fails_with_a_weak_one() {
    let weak = controller(-18000.0);
    let weak = weak.to_string_lossy();
    for id in CHALLENGE_IDS.iter().copied() {
        let own = json(&["--json", "check", "--challenge", id]);
        assert_eq!(own["id"], id);
        assert_eq!(own["passed"], true, "{id}: {own}");
        let criteria = own["criteria"].as_array().unwrap();
        assert!(criteria.len() >= 2, "{id}");
        for c in criteria {
            assert_eq!(c["passed"], true, "{id}: {c}");
            assert!(c["limit"].is_object() && !c["value"].is_null(), "{id}: {c}");
        }
        let theirs = json(&["--json", "check", "--challenge", id, "--controller", &weak]);
        assert_eq!(theirs["passed"], false, "{id}: {theirs}");
        assert!(
            theirs["criteria"]
                .as_array()
                .unwrap()
                .iter()
                .any(|c| c["passed"] == false),
            "{id}"
        );
    }
}

#[test]
fn a_students_stronger_feedback_meets_the_mode_1_challenge() {
    // Ten times the lesson's gain: 38 dB at mode 1, the bias's 2.8 W.
    let strong = controller(-1_800_000.0);
    let v = json(&[
        "--json",
        "check",
        "--challenge",
        "mode1-20db-under-3w",
        "--controller",
        &strong.to_string_lossy(),
    ]);
    assert_eq!(v["passed"], true, "{v}");
    let m1 = v["criteria"][0]["value"].as_f64().unwrap();
    assert!(m1 > 30.0, "{m1}");
}

#[test]
fn a_challenge_file_is_read_and_bad_ones_are_refused_by_name() {
    let dir = std::env::temp_dir().join(format!("bladesim-check-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("mine.json");
    std::fs::write(
        &file,
        r#"{"id": "mine", "title": "t", "text": "t", "preset": "mr-patch-h2hinf",
            "duration_s": 10, "criteria": [{"metric": "gain_reduction_db[1]", "min": 9}]}"#,
    )
    .unwrap();
    let v = json(&["--json", "check", "--challenge", &file.to_string_lossy()]);
    assert_eq!(v["passed"], true, "{v}");
    let (ok, _, err) = run(&["check", "--challenge", "no-such-challenge"]);
    assert!(
        !ok && err.contains("no-such-challenge") && err.contains("mode1-20db-under-3w"),
        "{err}"
    );
    std::fs::write(
        &file,
        r#"{"id": "mine", "title": "t", "text": "t", "preset": "mr-patch-h2hinf",
            "duration_s": 10, "criteria": [{"metric": "no_such_metric", "min": 9}]}"#,
    )
    .unwrap();
    let (ok, _, err) = run(&["check", "--challenge", &file.to_string_lossy()]);
    assert!(
        !ok && err.contains("no_such_metric") && err.contains("reduction_db"),
        "{err}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}
