//! The numbers a lesson quotes, computed by sim-core when the step is shown. A lesson text
//! writes `{QUANTITY}`, `{QUANTITY:N}` (mode N) or either with `|key=value,...` (a settings
//! patch, as `bladesim.set` takes, for another configuration than the step's), e.g.
//! `{mode_hz:1|blade=hollow}`; the thesis's own numbers stay literal inside a parenthesis
//! that names the thesis or a table.

use sim_core::scenario::design::{DesignSource, design_if_fast};

use crate::settings::Settings;

/// The quantities a lesson may quote, with what each is (the lesson files' vocabulary).
pub const QUANTITIES: [(&str, &str); 6] = [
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
        _ => return Err(LessonNumberError::Unknown(name.to_owned())),
    })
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
