//! Guided lessons (data in `assets/lessons/`, one file each, following the thesis's chapters):
//! each step sets the simulator up (a settings patch, as `bladesim.set` takes), opens the
//! panels to look at, says what to look at and asks one question. A step is addressed as
//! `lesson` (id) and `lesson_step` (1 to the number of steps) in the settings, so URLs
//! (`#lesson=modes&step=2`), `set()` and the lesson bar all reach it the same way.

use std::sync::OnceLock;

use serde::{Deserialize, Serialize};

/// One step of a lesson.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LessonStep {
    /// Heading.
    pub title: String,
    /// What the step shows.
    pub text: String,
    /// What to look at (with the model's numbers).
    pub look_at: String,
    /// The step's question.
    pub question: String,
    /// Its answer (shown on request).
    pub answer: String,
    /// The settings patch that sets the step up (fields of `bladesim.set`).
    #[serde(default)]
    pub set: serde_json::Map<String, serde_json::Value>,
    /// Panels to open (by title).
    #[serde(default)]
    pub panels: Vec<String>,
    /// A number the student types in, checked against the model.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub check: Option<LessonCheck>,
    /// What the step asks the student to do and what that changes (the set-up leaves it
    /// undone, so there is a before and an after).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub action: Option<LessonAction>,
}

/// A step's action: the student's change as a settings patch and what it should change.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LessonAction {
    /// The change the text asks for (fields of `bladesim.set`).
    #[serde(rename = "do")]
    pub patch: serde_json::Map<String, serde_json::Value>,
    /// What should follow, each on one of the model's numbers.
    pub expect: Vec<LessonExpectation>,
}

/// One expected effect of an action on a model number (a placeholder of
/// [`crate::lesson_numbers`], `{mode_hz:1}`): its direction, and bounds after the action.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LessonExpectation {
    /// The number.
    pub value: String,
    /// `up` or `down` from before to after.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub change: Option<Direction>,
    /// After the action it is above this.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub above: Option<f64>,
    /// After the action it is below this.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub below: Option<f64>,
}

/// Which way a number moves.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Direction {
    /// Larger after.
    Up,
    /// Smaller after.
    Down,
}

/// One number of an action, before and after it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ActionOutcome {
    /// The placeholder.
    pub value: String,
    /// For the step's set-up (asked only for a direction: before the action there may be no
    /// such number, a reduction without a controller).
    pub before: Option<f64>,
    /// With the action applied.
    pub after: f64,
    /// Whether the expectation holds.
    pub holds: bool,
}

/// `state().lesson_action`: the step's action tried on its set-up (each number before and
/// after, or why it cannot be tried) and whether the student has done it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ActionState {
    /// The running settings have the action's values.
    pub done: bool,
    /// The expected numbers before and after the action (on the step's set-up).
    pub outcomes: Vec<ActionOutcome>,
    /// Why the action could not be tried, if it could not.
    pub error: Option<String>,
}

/// A number a step asks for: the model's value of `value` (a placeholder of
/// [`crate::lesson_numbers`]) for the settings running when the student answers.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LessonCheck {
    /// What to type in ("the second mode's frequency").
    pub prompt: String,
    /// Its unit ("Hz").
    pub unit: String,
    /// The placeholder whose value is the answer (`{mode_hz:2}`).
    pub value: String,
    /// Allowed relative error, %.
    pub tolerance_pct: f64,
}

/// `state().lesson_check`: the model's value, the student's and whether they agree.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CheckResult {
    /// The model's value for the running settings.
    pub expected: f64,
    /// The student's answer.
    pub given: f64,
    /// Within the step's tolerance.
    pub correct: bool,
}

/// A lesson.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Lesson {
    /// Id (`modes`, `electromagnet`, ...): the URL's `lesson=`.
    pub id: String,
    /// Title.
    pub title: String,
    /// One paragraph: what the lesson is about.
    pub summary: String,
    /// The steps, in order.
    pub steps: Vec<LessonStep>,
}

const FILES: [(&str, &str); 8] = [
    ("1-modes", include_str!("../../assets/lessons/1-modes.json")),
    (
        "2-electromagnet",
        include_str!("../../assets/lessons/2-electromagnet.json"),
    ),
    ("3-load", include_str!("../../assets/lessons/3-load.json")),
    (
        "4-control",
        include_str!("../../assets/lessons/4-control.json"),
    ),
    (
        "5-robust",
        include_str!("../../assets/lessons/5-robust.json"),
    ),
    (
        "6-switching-lqg",
        include_str!("../../assets/lessons/6-switching-lqg.json"),
    ),
    ("7-power", include_str!("../../assets/lessons/7-power.json")),
    (
        "8-your-controller",
        include_str!("../../assets/lessons/8-your-controller.json"),
    ),
];

/// Every lesson, in order (a file that does not parse is left out; a test checks all parse).
pub fn all() -> &'static [Lesson] {
    static L: OnceLock<Vec<Lesson>> = OnceLock::new();
    L.get_or_init(|| {
        FILES
            .iter()
            .filter_map(|(_, text)| serde_json::from_str(text).ok())
            .collect()
    })
}

/// The lesson `id`.
pub fn find(id: &str) -> Option<&'static Lesson> {
    all().iter().find(|l| l.id == id)
}

/// Step `k` (1-based) of lesson `id`, or an error naming the field, the value and what is
/// allowed.
pub fn step(id: &str, k: usize) -> Result<&'static LessonStep, String> {
    let Some(l) = find(id) else {
        return Err(format!(
            "lesson: '{id}' is not a lesson; allowed: {}",
            all()
                .iter()
                .map(|l| l.id.as_str())
                .collect::<Vec<_>>()
                .join(", ")
        ));
    };
    l.steps.get(k.wrapping_sub(1)).ok_or_else(|| {
        format!(
            "lesson_step: {k} is not a step of lesson '{id}', allowed 1 to {}",
            l.steps.len()
        )
    })
}

/// The lesson list of `state().lessons`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct LessonInfo {
    /// Id.
    pub id: String,
    /// Title.
    pub title: String,
    /// Number of steps.
    pub steps: usize,
}

/// `state().lessons`.
pub fn infos() -> Vec<LessonInfo> {
    all()
        .iter()
        .map(|l| LessonInfo {
            id: l.id.clone(),
            title: l.title.clone(),
            steps: l.steps.len(),
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lesson_numbers::{action_done, filled, try_action};

    #[test]
    fn every_lesson_file_parses_with_ids_unique_and_steps_complete() {
        for (name, text) in FILES {
            let l: Lesson = serde_json::from_str(text).unwrap_or_else(|e| panic!("{name}: {e}"));
            assert!(!l.steps.is_empty(), "{name} has no steps");
            for (k, s) in l.steps.iter().enumerate() {
                for (what, t) in [
                    ("text", &s.text),
                    ("look_at", &s.look_at),
                    ("question", &s.question),
                    ("answer", &s.answer),
                ] {
                    assert!(!t.trim().is_empty(), "{name} step {}: empty {what}", k + 1);
                }
            }
        }
        assert_eq!(all().len(), FILES.len());
        let mut ids: Vec<&str> = all().iter().map(|l| l.id.as_str()).collect();
        ids.sort_unstable();
        ids.dedup();
        assert_eq!(ids.len(), FILES.len(), "lesson ids are unique");
    }

    #[test]
    fn every_action_a_step_asks_for_is_undone_by_its_set_up_and_does_what_it_says() {
        // Issue 26 item 2: a before and an after, checked on the model.
        let mut tried = 0;
        for l in all() {
            for (k, st) in l.steps.iter().enumerate() {
                let setup = crate::settings::Settings::default()
                    .patched(&format!(
                        r#"{{"lesson": "{}", "lesson_step": {}}}"#,
                        l.id,
                        k + 1
                    ))
                    .unwrap_or_else(|e| panic!("{} step {}: {e}", l.id, k + 1));
                let Some(outcome) = try_action(st, &setup) else {
                    continue;
                };
                let outcome = outcome.unwrap_or_else(|e| panic!("{} step {}: {e}", l.id, k + 1));
                assert!(
                    !outcome.is_empty(),
                    "{} step {}: nothing expected",
                    l.id,
                    k + 1
                );
                for o in &outcome {
                    assert!(o.holds, "{} step {}: {o:?}", l.id, k + 1);
                }
                // The page says "you did it" once the student's settings have the action's
                // values, and not before.
                let patch = serde_json::Value::Object(st.action.as_ref().unwrap().patch.clone());
                let done = setup.patched(&patch.to_string()).unwrap();
                assert!(
                    !action_done(st, &setup),
                    "{} step {}: done at set-up",
                    l.id,
                    k + 1
                );
                assert!(
                    action_done(st, &done),
                    "{} step {}: not seen as done",
                    l.id,
                    k + 1
                );
                tried += 1;
            }
        }
        assert!(tried >= 6, "{tried} steps declare an action");
    }

    #[test]
    fn an_action_the_set_up_has_done_already_is_refused() {
        let mut st = step("electromagnet", 2).unwrap().clone();
        let setup = crate::settings::Settings::default()
            .patched(r#"{"lesson": "electromagnet", "lesson_step": 2}"#)
            .unwrap();
        let mut patch = serde_json::Map::new();
        patch.insert("bias_current_a".into(), setup.bias_current_a.into());
        st.action = Some(LessonAction {
            patch,
            expect: Vec::new(),
        });
        let e = try_action(&st, &setup).unwrap().unwrap_err();
        assert!(e.contains("already"), "{e}");
        // an expectation that does not hold is reported as such
        let mut patch = serde_json::Map::new();
        patch.insert("bias_current_a".into(), 3.0.into());
        st.action = Some(LessonAction {
            patch,
            expect: vec![LessonExpectation {
                value: "{mode_hz:1}".into(),
                change: Some(Direction::Up),
                above: None,
                below: None,
            }],
        });
        let o = try_action(&st, &setup).unwrap().unwrap();
        assert!(
            !o[0].holds && o[0].before.is_some_and(|b| o[0].after < b),
            "{o:?}"
        );
    }

    #[test]
    fn steps_are_addressed_from_one_and_bad_addresses_are_named() {
        assert!(step("modes", 1).is_ok());
        let e = step("modes", 0).unwrap_err();
        assert!(
            e.contains("lesson_step") && e.contains("allowed 1 to 3"),
            "{e}"
        );
        let e = step("nope", 1).unwrap_err();
        assert!(e.contains("'nope'") && e.contains("modes"), "{e}");
    }

    #[test]
    fn every_step_panel_is_a_panel_of_the_app() {
        let names: Vec<&str> = crate::panels::all_panels()
            .iter()
            .map(|p| p.name())
            .collect();
        for l in all() {
            for (k, s) in l.steps.iter().enumerate() {
                for p in &s.panels {
                    assert!(
                        names.contains(&p.as_str()),
                        "{} step {}: no panel '{p}'",
                        l.id,
                        k + 1
                    );
                }
            }
        }
    }

    /// Every step of every lesson as the app reaches it: the settings at that step.
    fn walk() -> Vec<(&'static Lesson, usize, crate::settings::Settings)> {
        let mut out = Vec::new();
        for l in all() {
            let mut s = crate::settings::Settings::default();
            for k in 1..=l.steps.len() {
                let patch = serde_json::json!({ "lesson": l.id, "lesson_step": k }).to_string();
                s = s
                    .patched(&patch)
                    .unwrap_or_else(|e| panic!("{} step {k}: {e}", l.id));
                out.push((l, k, s.clone()));
            }
        }
        out
    }

    #[test]
    fn every_number_a_step_quotes_is_computed_for_its_configuration() {
        let mut filled = 0;
        for (l, k, s) in walk() {
            let step = &l.steps[k - 1];
            for t in [&step.text, &step.look_at, &step.question, &step.answer] {
                filled += crate::lesson_numbers::placeholders(t).len();
                let out = crate::lesson_numbers::fill(t, &s)
                    .unwrap_or_else(|e| panic!("{} step {k}: {e}", l.id));
                assert!(!out.contains('{') && !out.contains("NaN"), "{out}");
            }
        }
        assert!(filled >= 30, "{filled} numbers filled");
        // The modes lesson's first step: the hollow blade's own frequencies, not another's.
        let (_, _, s) = &walk()[0];
        let sc = crate::engine::scenario(s, s.blade).expect("scenario");
        assert!(
            sc.plant_model()
                .expect("model")
                .magnet_linearization()
                .expect("ok")
                .is_none()
        );
        let f = sc
            .plant_model()
            .expect("model")
            .linear_modes(false, 2)
            .expect("modes")
            .freq_hz;
        let look = filled_step("modes", 1).1;
        assert!(look.contains(&format!("{:.2}", f[0])), "{look}");
        assert!(look.contains(&format!("{:.2}", f[2])), "{look}");
    }

    fn filled_step(id: &str, k: usize) -> (String, String) {
        let (l, _, s) = walk()
            .into_iter()
            .find(|(l, j, _)| l.id == id && *j == k)
            .expect("step");
        let [text, look, ..] = filled(&l.steps[k - 1], &s);
        (text, look)
    }

    #[test]
    fn no_lesson_writes_a_computed_number_by_hand() {
        // Numbers with the units the model computes (Hz, dB, W, N, N/m, mm with decimals)
        // are placeholders; the thesis's own stay literal inside a parenthesis that names the
        // thesis or a table.
        let unit = |w: &str| {
            ["Hz", "dB", "W", "mW", "N", "N/m"].contains(&w)
                || w.starts_with("Hz")
                || w.starts_with("dB")
        };
        for l in all() {
            for (k, step) in l.steps.iter().enumerate() {
                for t in [&step.text, &step.look_at, &step.question, &step.answer] {
                    let mut bare = String::new();
                    let mut depth_thesis: Vec<bool> = Vec::new();
                    let mut group = String::new();
                    for c in t.chars() {
                        match c {
                            '(' => {
                                depth_thesis.push(false);
                                group.clear();
                            }
                            ')' => {
                                depth_thesis.pop();
                            }
                            _ => {}
                        }
                        if depth_thesis.is_empty() {
                            bare.push(c);
                        } else {
                            group.push(c);
                            if group.contains("thesis") || group.contains("Table") {
                                depth_thesis.iter_mut().for_each(|d| *d = true);
                            }
                            if !depth_thesis.iter().any(|d| *d) {
                                bare.push(c);
                            }
                        }
                    }
                    let words: Vec<&str> = bare.split_whitespace().collect();
                    for w in words.windows(2) {
                        let number = w[0]
                            .trim_matches(|c: char| c == '/' || c == ',')
                            .parse::<f64>()
                            .is_ok();
                        let decimal_mm = w[1].starts_with("mm") && w[0].contains('.');
                        assert!(
                            !(number && (unit(w[1]) || decimal_mm)),
                            "{} step {}: '{} {}' is typed in: use a placeholder or mark it the \
                             thesis's\n{t}",
                            l.id,
                            k + 1,
                            w[0],
                            w[1]
                        );
                    }
                }
            }
        }
    }
}
