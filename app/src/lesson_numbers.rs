//! The numbers a lesson quotes, computed by sim-core when the step is shown. A lesson text
//! writes `{QUANTITY}`, `{QUANTITY:N}` (mode N) or either with `|key=value,...` (a settings
//! patch, as `bladesim.set` takes, for another configuration than the step's), e.g.
//! `{mode_hz:1|blade=hollow}`; the thesis's own numbers stay literal inside a parenthesis
//! that names the thesis or a table.

use sim_core::scenario::design::{DesignSource, design_if_fast};

use crate::lessons;
use crate::settings::Settings;

/// The quantities a lesson may quote, with what each is (the lesson files' vocabulary).
pub const QUANTITIES: [(&str, &str); 10] = [
    (
        "mode_hz",
        "natural frequency of mode N, Hz, with the magnet's negative stiffness at the bias",
    ),
    (
        "mode_hz_no_magnet",
        "natural frequency of mode N, Hz, without the magnet's negative stiffness",
    ),
    ("mode_ratio", "frequency of mode N over mode 1's"),
    (
        "critical_bias_a",
        "bias current above which the blade is pulled onto the magnet, A",
    ),
    (
        "magnet_stiffness_n_m",
        "the magnet's negative stiffness -K_w at the bias, N/m",
    ),
    (
        "peak_reduction_db",
        "the running controller's peak reduction at mode N, dB (Tables 5.1, 5.3, 5.5)",
    ),
    ("bias_a", "the electromagnet's bias current, A"),
    (
        "map_mass_max_pct",
        "the robustness map's largest added mass, % of the blade",
    ),
    (
        "map_sensor_min_m",
        "the robustness map's first sensor position, m",
    ),
    (
        "map_sensor_max_m",
        "the robustness map's last sensor position, m",
    ),
];

/// What a placeholder is, in words: `{mode_hz:1}` is "natural frequency of mode 1, Hz, ...".
pub fn describe(placeholder: &str) -> String {
    let inside = placeholder
        .trim()
        .trim_start_matches('{')
        .trim_end_matches('}');
    let head = inside.split_once('|').map_or(inside, |(h, _)| h);
    let (name, mode) = head.split_once(':').unwrap_or((head, ""));
    let what = QUANTITIES
        .iter()
        .find(|(q, _)| *q == name.trim())
        .map_or(name.trim(), |(_, d)| *d);
    what.replace("mode N", &format!("mode {}", mode.trim()))
}

/// Why a placeholder could not be filled.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum LessonNumberError {
    /// A `{` without its `}`.
    #[error("a '{{' without its '}}' at byte {0}")]
    Unclosed(usize),
    /// Not a quantity of [`QUANTITIES`].
    #[error("'{0}' is not a lesson quantity")]
    Unknown(String),
    /// The mode number is missing or not a mode of the model.
    #[error("'{0}': no such mode")]
    Mode(String),
    /// The patch or the model refused.
    #[error("'{what}': {reason}")]
    Model {
        /// The placeholder.
        what: String,
        /// Why.
        reason: String,
    },
}

/// `text` with every placeholder replaced by its value for `settings` (the step's set-up).
pub fn fill(text: &str, settings: &Settings) -> Result<String, LessonNumberError> {
    let mut out = String::with_capacity(text.len());
    let mut rest = text;
    let mut at = 0;
    while let Some(open) = rest.find('{') {
        out.push_str(&rest[..open]);
        let Some(len) = rest[open..].find('}') else {
            return Err(LessonNumberError::Unclosed(at + open));
        };
        out.push_str(&value(&rest[open + 1..open + len], settings)?);
        at += open + len + 1;
        rest = &rest[open + len + 1..];
    }
    out.push_str(rest);
    Ok(out)
}

/// The placeholders of `text` (without braces), in order.
pub fn placeholders(text: &str) -> Vec<&str> {
    text.split('{')
        .skip(1)
        .filter_map(|p| p.split_once('}').map(|(inside, _)| inside))
        .collect()
}

/// One placeholder's value, formatted as the lessons print it.
fn value(inside: &str, settings: &Settings) -> Result<String, LessonNumberError> {
    let model_err = |reason: String| LessonNumberError::Model {
        what: inside.to_owned(),
        reason,
    };
    let (head, patch) = inside.split_once('|').unwrap_or((inside, ""));
    let (name, mode) = match head.split_once(':') {
        Some((n, k)) => (
            n.trim(),
            Some(
                k.trim()
                    .parse::<usize>()
                    .ok()
                    .filter(|k| *k >= 1)
                    .ok_or_else(|| LessonNumberError::Mode(inside.to_owned()))?,
            ),
        ),
        None => (head.trim(), None),
    };
    if !QUANTITIES.iter().any(|(q, _)| *q == name) {
        return Err(LessonNumberError::Unknown(name.to_owned()));
    }
    let s = if patch.is_empty() {
        settings.clone()
    } else {
        settings.patched(&patch_json(patch)).map_err(model_err)?
    };
    let sc = crate::engine::scenario(&s, s.blade).map_err(model_err)?;
    let model = sc.plant_model().map_err(|e| model_err(e.to_string()))?;
    let nth = |v: &[f64]| -> Result<f64, LessonNumberError> {
        let k = mode.ok_or_else(|| LessonNumberError::Mode(inside.to_owned()))?;
        v.get(k - 1)
            .copied()
            .ok_or_else(|| LessonNumberError::Mode(inside.to_owned()))
    };
    let freqs = |with_magnet: bool| {
        model
            .linear_modes(with_magnet, 2)
            .map(|m| m.freq_hz)
            .map_err(|e| model_err(e.to_string()))
    };
    Ok(match name {
        "mode_hz" => format!("{:.2}", nth(&freqs(true)?)?),
        "mode_hz_no_magnet" => format!("{:.2}", nth(&freqs(false)?)?),
        "mode_ratio" => {
            let f = freqs(true)?;
            format!("{:.2}", nth(&f)? / f.first().copied().unwrap_or(f64::NAN))
        }
        "critical_bias_a" => {
            let i = model
                .critical_bias_current_a()
                .ok_or_else(|| model_err("no electromagnet, or no critical current".into()))?;
            format!("{i:.2}")
        }
        "magnet_stiffness_n_m" => {
            let l = model
                .magnet_linearization()
                .map_err(|e| model_err(e.to_string()))?
                .ok_or_else(|| model_err("no electromagnet".into()))?;
            format!("{:.0}", -l.k_w_n_m)
        }
        "peak_reduction_db" => {
            let d = design_if_fast(&sc, false)
                .map_err(|e| model_err(e.to_string()))?
                .ok_or_else(|| model_err("the design is still being solved".into()))?
                .ok_or_else(|| model_err("no controller runs".into()))?;
            debug_assert!(matches!(
                d.source,
                DesignSource::Shipped(_) | DesignSource::Live
            ));
            format!("{:.2}", nth(&d.gain_reduction_db)?)
        }
        "bias_a" => match &sc.actuator {
            sim_core::scenario::ActuatorSection::Electromagnet { bias_current_a, .. } => {
                short(*bias_current_a)
            }
            _ => return Err(model_err("no electromagnet".into())),
        },
        "map_mass_max_pct" | "map_sensor_min_m" | "map_sensor_max_m" => {
            let axes = crate::robustness::default_axes(s.air_speed_m_s);
            let pick = |v: &[f64], last: bool| {
                (if last { v.last() } else { v.first() })
                    .copied()
                    .unwrap_or(f64::NAN)
            };
            short(match name {
                "map_mass_max_pct" => pick(&axes.added_mass_pct, true),
                "map_sensor_min_m" => pick(&axes.sensor_position_m, false),
                _ => pick(&axes.sensor_position_m, true),
            })
        }
        _ => return Err(LessonNumberError::Unknown(name.to_owned())),
    })
}

/// A setting as a lesson prints it: no trailing zeros (2 A, 0.75 m), at most 2 decimals.
fn short(x: f64) -> String {
    format!("{}", (x * 100.0).round() / 100.0)
}

/// `key=value,key=value` as a JSON object: a value that parses as JSON stays so, else it is a
/// string (`blade=hollow`).
fn patch_json(patch: &str) -> String {
    let obj: serde_json::Map<String, serde_json::Value> = patch
        .split(',')
        .filter_map(|kv| kv.split_once('='))
        .map(|(k, v)| {
            let v = v.trim();
            (
                k.trim().to_owned(),
                serde_json::from_str(v).unwrap_or_else(|_| serde_json::Value::String(v.into())),
            )
        })
        .collect();
    serde_json::Value::Object(obj).to_string()
}

// What a step's action does and whether the student's answer holds: the lesson files' data
// evaluated on the model.

/// The action of `step` tried on `setup` (the step's settings): each expected number before
/// and after, or why the action cannot be tried (refused, or already done in the set-up).
pub fn try_action(
    step: &lessons::LessonStep,
    setup: &Settings,
) -> Option<Result<Vec<lessons::ActionOutcome>, String>> {
    let action = step.action.as_ref()?;
    let number = |s: &Settings, v: &str| -> Result<f64, String> {
        let text = fill(v, s).map_err(|e| e.to_string())?;
        text.trim()
            .parse::<f64>()
            .map_err(|e| format!("'{v}' gives '{text}': {e}"))
    };
    let run = || -> Result<Vec<lessons::ActionOutcome>, String> {
        let after_settings =
            setup.patched(&serde_json::Value::Object(action.patch.clone()).to_string())?;
        if after_settings == *setup {
            return Err("the set-up has done the action already: no before and after".into());
        }
        action
            .expect
            .iter()
            .map(|e| {
                let before = e.change.map(|_| number(setup, &e.value)).transpose()?;
                let after = number(&after_settings, &e.value)?;
                let holds = match (e.change, before) {
                    (Some(lessons::Direction::Up), Some(b)) => after > b,
                    (Some(lessons::Direction::Down), Some(b)) => after < b,
                    _ => true,
                } && e.above.is_none_or(|a| after > a)
                    && e.below.is_none_or(|b| after < b);
                Ok(lessons::ActionOutcome {
                    value: e.value.clone(),
                    before,
                    after,
                    holds,
                })
            })
            .collect()
    };
    Some(run())
}

/// Whether `settings` have done the action of `step`: every field of its patch has the
/// patch's value (numbers compared as numbers).
pub fn action_done(step: &lessons::LessonStep, settings: &Settings) -> bool {
    let Some(action) = &step.action else {
        return false;
    };
    let Ok(serde_json::Value::Object(now)) = serde_json::to_value(settings) else {
        return false;
    };
    action
        .patch
        .iter()
        .all(|(k, want)| match (now.get(k), want.as_f64()) {
            (Some(have), Some(w)) => have.as_f64() == Some(w),
            (Some(have), None) => have == want,
            (None, _) => false,
        })
}

/// The check of the student's answer in `settings` against step's check, for those settings.
pub fn check_answer(
    step: &lessons::LessonStep,
    settings: &Settings,
) -> Option<Result<lessons::CheckResult, String>> {
    let check = step.check.as_ref()?;
    let given = settings.lesson_answer?;
    Some(
        fill(&check.value, settings)
            .map_err(|e| e.to_string())
            .and_then(|v| {
                v.trim()
                    .parse::<f64>()
                    .map_err(|e| format!("'{}' gives '{v}': {e}", check.value))
            })
            .map(|expected| lessons::CheckResult {
                expected,
                given,
                correct: (given - expected).abs()
                    <= check.tolerance_pct / 100.0 * expected.abs().max(1e-12),
            }),
    )
}

/// A step's text, look-at, question and answer with the model's numbers filled in for
/// `settings` (the step's set-up); a placeholder that cannot be filled says why in its place.
pub fn filled(step: &lessons::LessonStep, settings: &Settings) -> [String; 4] {
    [&step.text, &step.look_at, &step.question, &step.answer].map(|t| {
        fill(t, settings).unwrap_or_else(|e| format!("{t} (a number could not be computed: {e})"))
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn hollow() -> Settings {
        Settings::default()
            .patched(r#"{"preset": "custom", "blade": "hollow", "controller": "off"}"#)
            .expect("hollow")
    }

    #[test]
    fn placeholders_are_the_models_numbers_and_follow_its_parameters() {
        let s = hollow();
        let model = crate::engine::scenario(&s, s.blade)
            .and_then(|sc| sc.plant_model().map_err(|e| e.to_string()))
            .expect("model");
        let f = model.linear_modes(true, 2).expect("modes").freq_hz;
        assert_eq!(
            fill("mode 1 at {mode_hz:1} Hz, ratio {mode_ratio:2}", &s).expect("fills"),
            format!("mode 1 at {:.2} Hz, ratio {:.2}", f[0], f[1] / f[0])
        );
        // Another configuration by a patch: the lumped model is softer than the beam.
        let beam: f64 = fill("{mode_hz:1}", &s)
            .expect("beam")
            .parse()
            .expect("number");
        let lumped: f64 = fill("{mode_hz:1|blade_model=lumped,lumped_elements=4}", &s)
            .expect("lumped")
            .parse()
            .expect("number");
        assert!(lumped < beam, "{lumped} < {beam}");
        // A heavier blade moves the number: it is computed, not typed in.
        let heavy = s.patched(r#"{"added_mass_pct": 10.0}"#).expect("mass");
        assert_ne!(fill("{mode_hz:1}", &heavy), fill("{mode_hz:1}", &s));
    }

    #[test]
    fn settings_and_the_maps_grid_are_quoted_from_where_they_are_set() {
        let s = Settings::default();
        assert_eq!(
            fill("{bias_a} A", &s).unwrap(),
            format!("{} A", s.bias_current_a)
        );
        let moved = s.patched(r#"{"bias_current_a": 2.5}"#).unwrap();
        assert_eq!(fill("{bias_a}", &moved).unwrap(), "2.5");
        let axes = crate::robustness::default_axes(s.air_speed_m_s);
        let text = fill(
            "{map_mass_max_pct} % {map_sensor_min_m} {map_sensor_max_m}",
            &s,
        )
        .unwrap();
        let want = format!(
            "{} % {} {}",
            axes.added_mass_pct.last().unwrap(),
            axes.sensor_position_m[0],
            (axes.sensor_position_m.last().unwrap() * 100.0).round() / 100.0
        );
        assert_eq!(text, want);
        let hollow = s.patched(r#"{"blade": "hollow"}"#).unwrap();
        assert!(
            fill("{bias_a}", &hollow).is_err(),
            "no magnet, no bias to quote"
        );
    }

    #[test]
    fn a_bad_placeholder_is_an_error_naming_it() {
        let s = hollow();
        assert_eq!(
            fill("{nope:1}", &s),
            Err(LessonNumberError::Unknown("nope".into()))
        );
        assert!(matches!(
            fill("{mode_hz:99}", &s),
            Err(LessonNumberError::Mode(_))
        ));
        assert!(matches!(
            fill("{mode_hz:1", &s),
            Err(LessonNumberError::Unclosed(0))
        ));
        // The hollow blade has no magnet.
        assert!(matches!(
            fill("{critical_bias_a}", &s),
            Err(LessonNumberError::Model { .. })
        ));
    }
}
