//! Design challenges in the page: the settings' `challenge` runs its preset to the challenge's
//! duration and is judged there by sim-core's [`evaluate`] on the same [`observed`] values as
//! `bladesim check`, so the page and the CLI give the same verdict for the same controller.

use std::sync::Arc;

use serde::{Deserialize, Serialize};
use sim_core::scenario::challenge::{
    Challenge, ChallengeResult, design_values, evaluate, observed,
};

use crate::model::Model;

/// `state().challenge`: the challenge's result so far, and whether the run has reached the
/// challenge's duration (then it is the run `bladesim check` makes, and the result is final).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ChallengeState {
    /// `{id, passed, criteria: [{metric, value, limit, passed}]}`, as `bladesim check --json`.
    #[serde(flatten)]
    pub result: ChallengeResult,
    /// The run has reached `duration_s`: the result is final.
    pub done: bool,
    /// The simulated time judged, s.
    pub t_s: f64,
    /// The challenge's duration, s.
    pub duration_s: f64,
}

/// The challenge's state for the model as it is; the design's values are cached by design (the
/// small-gain margin takes a frequency sweep). The cache holds the design itself, so its
/// address cannot be reused by another design while it is the key.
#[derive(Debug, Default)]
pub struct ChallengeTracker {
    values: Option<(
        Arc<sim_core::scenario::design::ControllerDesign>,
        serde_json::Map<String, serde_json::Value>,
    )>,
}

impl ChallengeTracker {
    /// The state of `challenge` on `model`'s main run (an error says what is missing, such as a
    /// design still being solved).
    pub fn state(
        &mut self,
        challenge: &Challenge,
        model: &Model,
    ) -> Result<ChallengeState, String> {
        let run = model
            .runs
            .first()
            .ok_or_else(|| model.error.clone().unwrap_or_else(|| "no run".to_owned()))?;
        let design = model.main_design();
        let cached = match (&self.values, design) {
            (Some((held, _)), Some(d)) => Arc::ptr_eq(held, d),
            (None, None) => true,
            _ => false,
        };
        if !cached {
            self.values = design.map(|d| (d.clone(), design_values(d)));
        }
        let obs = observed(
            &run.recorder().metrics(),
            self.values.as_ref().map(|v| &v.1),
        );
        let result = evaluate(challenge, &obs).map_err(|e| e.to_string())?;
        let t_s = model.time_s();
        let dt = model.dt_s().unwrap_or(0.0);
        Ok(ChallengeState {
            result,
            done: t_s >= challenge.duration_s - 0.5 * dt,
            t_s,
            duration_s: challenge.duration_s,
        })
    }
}

/// One criterion as a student reads it: `pass  gain_reduction_db[0] = 36.15 (at least 20)`.
pub fn criterion_line(c: &sim_core::scenario::challenge::CriterionResult) -> String {
    let value = match c.value.as_f64() {
        Some(v) => format!("{v:.3}"),
        None => c.value.to_string(),
    };
    let mut bounds = Vec::new();
    if let Some(m) = c.limit.get("min").and_then(serde_json::Value::as_f64) {
        bounds.push(format!("at least {m}"));
    }
    if let Some(m) = c.limit.get("max").and_then(serde_json::Value::as_f64) {
        bounds.push(format!("at most {m}"));
    }
    if let Some(e) = c.limit.get("equals") {
        bounds.push(format!("must be {e}"));
    }
    format!(
        "{}  {} = {value} ({})",
        if c.passed { "pass" } else { "FAIL" },
        c.metric,
        bounds.join(", ")
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;
    use sim_core::scenario::challenge::CriterionResult;

    #[test]
    fn a_criterion_reads_as_a_sentence() {
        let c = CriterionResult {
            metric: "gain_reduction_db[0]".into(),
            value: json!(36.154),
            limit: json!({"min": 20.0}),
            passed: true,
        };
        assert_eq!(
            criterion_line(&c),
            "pass  gain_reduction_db[0] = 36.154 (at least 20)"
        );
        let c = CriterionResult {
            metric: "stable".into(),
            value: json!(false),
            limit: json!({"equals": true}),
            passed: false,
        };
        assert_eq!(criterion_line(&c), "FAIL  stable = false (must be true)");
    }
}
