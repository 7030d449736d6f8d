//! Design challenges (`assets/challenges/*.json`): a preset, a text and criteria on what a run
//! and its design report, `{"metric": KEY, "min" | "max" | "equals": V}`. KEY is a key of
//! [`observed`] (the keys of `bladesim simulate --json`'s metrics and of `bladesim design
//! --json`), a list element written `gain_reduction_db[0]` (0-based: mode 1). `bladesim check`
//! and the page evaluate a challenge through [`evaluate`] on the same [`observed`] values.

use serde::{Deserialize, Serialize};
use serde_json::{Value, json};
use thiserror::Error;

use super::design::ControllerDesign;
use crate::sim::Metrics;

/// Why a challenge cannot be read or evaluated.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum ChallengeError {
    /// The file is not a challenge (syntax, unknown field, missing field).
    #[error("challenge JSON: {0}")]
    Json(String),
    /// No shipped challenge of that id.
    #[error("unknown challenge `{id}`; challenges: {known}")]
    Unknown {
        /// The id asked for.
        id: String,
        /// The shipped ids, comma-separated.
        known: String,
    },
    /// A criterion is malformed (no bound, or a bound of the wrong kind).
    #[error("criterion {index} ({metric}): {reason}")]
    Criterion {
        /// Its place in the list, from 0.
        index: usize,
        /// Its metric.
        metric: String,
        /// What is wrong.
        reason: String,
    },
    /// The metric is not among the observed values.
    #[error("metric `{metric}` is not observed; known: {known}")]
    Metric {
        /// The metric written.
        metric: String,
        /// The observed keys, comma-separated.
        known: String,
    },
}

/// A challenge file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Challenge {
    /// Id (the file name without `.json`).
    pub id: String,
    /// Title.
    pub title: String,
    /// What to achieve and what it teaches.
    pub text: String,
    /// The preset the student's controller runs on.
    pub preset: String,
    /// How long the run lasts, s (instead of the preset's duration; the page runs it to
    /// here, so the page and `bladesim check` judge the same run).
    pub duration_s: f64,
    /// What must hold.
    pub criteria: Vec<Criterion>,
}

/// One criterion: a bound on an observed value.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Criterion {
    /// The observed key (`reduction_db`, `gain_reduction_db[1]`, `stable`, ...).
    pub metric: String,
    /// The value must be at least this.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub min: Option<f64>,
    /// The value must be at most this.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max: Option<f64>,
    /// The value must equal this (a boolean or a string such as a verdict).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub equals: Option<Value>,
}

/// One criterion evaluated.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CriterionResult {
    /// The metric.
    pub metric: String,
    /// Its observed value.
    pub value: Value,
    /// The bound (`{"min": 20}`, `{"equals": true}`, ...).
    pub limit: Value,
    /// Whether it holds.
    pub passed: bool,
}

/// A challenge evaluated: `bladesim check --json` and the page's `state().challenge`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ChallengeResult {
    /// The challenge's id.
    pub id: String,
    /// Every criterion holds.
    pub passed: bool,
    /// Each criterion.
    pub criteria: Vec<CriterionResult>,
}

macro_rules! shipped {
    ($($name:literal),* $(,)?) => {
        /// The shipped challenges' ids, in order.
        pub const CHALLENGE_IDS: &[&str] = &[$($name),*];
        fn shipped_text(id: &str) -> Option<&'static str> {
            match id {
                $($name => Some(include_str!(concat!("../../../assets/challenges/", $name, ".json"))),)*
                _ => None,
            }
        }
    };
}

shipped!(
    "mode1-20db-under-3w",
    "mode2-without-spillover",
    "heavier-blade",
    "pzt-inside-the-driver",
    "lqg-without-bias-power",
    "robust-certificate",
);

impl Challenge {
    /// Parses and checks a challenge (every criterion has a bound of the right kind).
    pub fn from_json_str(text: &str) -> Result<Self, ChallengeError> {
        let c: Self =
            serde_json::from_str(text).map_err(|e| ChallengeError::Json(e.to_string()))?;
        for (index, k) in c.criteria.iter().enumerate() {
            let bad = |reason: &str| ChallengeError::Criterion {
                index,
                metric: k.metric.clone(),
                reason: reason.to_owned(),
            };
            match (k.min.is_some() || k.max.is_some(), k.equals.is_some()) {
                (false, false) => return Err(bad("give min, max or equals")),
                (true, true) => return Err(bad("equals goes alone, without min or max")),
                _ => {}
            }
            if [k.min, k.max].iter().flatten().any(|v| !v.is_finite()) {
                return Err(bad("a bound is not a finite number"));
            }
        }
        if c.criteria.is_empty() {
            return Err(ChallengeError::Json("a challenge needs criteria".into()));
        }
        if !(c.duration_s.is_finite() && (2.0..=600.0).contains(&c.duration_s)) {
            return Err(ChallengeError::Json(format!(
                "duration_s = {} is out of range (2 to 600 s)",
                c.duration_s
            )));
        }
        Ok(c)
    }

    /// A shipped challenge by id.
    pub fn shipped(id: &str) -> Result<Self, ChallengeError> {
        let text = shipped_text(id).ok_or_else(|| ChallengeError::Unknown {
            id: id.to_owned(),
            known: CHALLENGE_IDS.join(", "),
        })?;
        Self::from_json_str(text)
    }
}

/// What a design reports of `bladesim design --json` (`gain_reduction_db`, `mode_freqs_hz`,
/// `small_gain_margin`, norms, `discrete_spectral_radius`, `command_limits`): computed once per
/// design (the small-gain margin takes a frequency sweep), then joined to a run's metrics by
/// [`observed`].
pub fn design_values(d: &ControllerDesign) -> serde_json::Map<String, Value> {
    let mut obj = serde_json::Map::new();
    {
        let finite = |x: f64| if x.is_finite() { json!(x) } else { Value::Null };
        obj.insert("gain_reduction_db".into(), json!(d.gain_reduction_db));
        obj.insert("mode_freqs_hz".into(), json!(d.mode_freqs_hz));
        obj.insert(
            "small_gain_margin".into(),
            d.small_gain_margin().map_or(Value::Null, finite),
        );
        obj.insert("gamma_bound".into(), finite(d.gamma_bound));
        obj.insert("achieved_hinf".into(), finite(d.achieved_hinf));
        obj.insert("achieved_h2".into(), finite(d.achieved_h2));
        obj.insert(
            "discrete_spectral_radius".into(),
            finite(d.discrete_spectral_radius),
        );
        obj.insert(
            "command_limits".into(),
            json!([d.command_limits.0, d.command_limits.1]),
        );
    }
    obj
}

/// What a run and its design report, one flat object: the run's metrics (the keys of
/// `bladesim simulate --json`) and the design's [`design_values`], when there is a design.
pub fn observed(metrics: &Metrics, design: Option<&serde_json::Map<String, Value>>) -> Value {
    let mut v = serde_json::to_value(metrics).unwrap_or_else(|_| json!({}));
    if let (Some(d), Some(obj)) = (design, v.as_object_mut()) {
        obj.extend(d.iter().map(|(k, x)| (k.clone(), x.clone())));
    }
    v
}

/// The value of `metric` (`key` or `key[i]`) in `observed`.
pub fn lookup(observed: &Value, metric: &str) -> Result<Value, ChallengeError> {
    let missing = || ChallengeError::Metric {
        metric: metric.to_owned(),
        known: observed
            .as_object()
            .map(|o| o.keys().cloned().collect::<Vec<_>>().join(", "))
            .unwrap_or_default(),
    };
    let (key, index) = match metric.split_once('[') {
        Some((k, rest)) => {
            let i = rest
                .strip_suffix(']')
                .and_then(|i| i.trim().parse::<usize>().ok())
                .ok_or_else(missing)?;
            (k.trim(), Some(i))
        }
        None => (metric.trim(), None),
    };
    let v = observed.get(key).ok_or_else(missing)?;
    match index {
        None => Ok(v.clone()),
        Some(i) => v.get(i).cloned().ok_or_else(missing),
    }
}

/// Every criterion of `challenge` on `observed`.
pub fn evaluate(
    challenge: &Challenge,
    observed: &Value,
) -> Result<ChallengeResult, ChallengeError> {
    let criteria = challenge
        .criteria
        .iter()
        .map(|k| {
            let value = lookup(observed, &k.metric)?;
            let (limit, passed) = match &k.equals {
                Some(e) => (json!({ "equals": e }), value == *e),
                None => {
                    let x = value.as_f64();
                    let ok_min = k.min.is_none_or(|m| x.is_some_and(|x| x >= m));
                    let ok_max = k.max.is_none_or(|m| x.is_some_and(|x| x <= m));
                    let mut limit = serde_json::Map::new();
                    if let Some(m) = k.min {
                        limit.insert("min".into(), json!(m));
                    }
                    if let Some(m) = k.max {
                        limit.insert("max".into(), json!(m));
                    }
                    (Value::Object(limit), ok_min && ok_max)
                }
            };
            Ok(CriterionResult {
                metric: k.metric.clone(),
                value,
                limit,
                passed,
            })
        })
        .collect::<Result<Vec<_>, ChallengeError>>()?;
    Ok(ChallengeResult {
        id: challenge.id.clone(),
        passed: criteria.iter().all(|c| c.passed),
        criteria,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_shipped_challenge_parses_and_names_a_preset() {
        for id in CHALLENGE_IDS {
            let c = Challenge::shipped(id).unwrap_or_else(|e| panic!("{id}: {e}"));
            assert_eq!(c.id, *id);
            assert!(
                crate::scenario::Scenario::preset(&c.preset).is_ok(),
                "{id}: preset {}",
                c.preset
            );
        }
        assert!(matches!(
            Challenge::shipped("nope"),
            Err(ChallengeError::Unknown { .. })
        ));
    }

    #[test]
    fn criteria_read_list_elements_and_bounds_and_refuse_what_is_not_there() {
        let obs =
            json!({"gain_reduction_db": [30.0, 9.5, -0.2], "stable": true, "mean_power_w": 2.9});
        assert_eq!(lookup(&obs, "gain_reduction_db[1]").unwrap(), json!(9.5));
        assert!(lookup(&obs, "gain_reduction_db[7]").is_err());
        let e = lookup(&obs, "reduction").unwrap_err().to_string();
        assert!(e.contains("reduction") && e.contains("mean_power_w"), "{e}");
        let c = Challenge::from_json_str(
            r#"{"id": "t", "title": "t", "text": "t", "preset": "mr-patch-h2hinf", "duration_s": 10, "criteria": [
                {"metric": "gain_reduction_db[0]", "min": 20},
                {"metric": "mean_power_w", "max": 3},
                {"metric": "gain_reduction_db[1]", "min": 10},
                {"metric": "stable", "equals": true}]}"#,
        )
        .unwrap();
        let r = evaluate(&c, &obs).unwrap();
        assert_eq!(
            r.criteria.iter().map(|k| k.passed).collect::<Vec<_>>(),
            [true, true, false, true]
        );
        assert!(!r.passed);
        assert_eq!(r.criteria[1].limit, json!({"max": 3.0}));
        // malformed criteria are refused with their place
        for bad in [
            r#"{"metric": "stable"}"#,
            r#"{"metric": "stable", "equals": true, "min": 1}"#,
        ] {
            let text = format!(
                r#"{{"id": "t", "title": "t", "text": "t", "preset": "p", "duration_s": 10, "criteria": [{bad}]}}"#
            );
            let e = Challenge::from_json_str(&text).unwrap_err();
            assert!(
                matches!(e, ChallengeError::Criterion { index: 0, .. }),
                "{e}"
            );
        }
    }
}
