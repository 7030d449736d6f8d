//! `bladesim check`: runs a design challenge (`assets/challenges/`) with the preset's own
//! controller or the student's, and says which criteria hold.

use std::path::PathBuf;

use anyhow::Context as _;
use sim_core::scenario::Recording;
use sim_core::scenario::challenge::{CHALLENGE_IDS, Challenge, design_values, evaluate, observed};
use sim_core::scenario::design::design;

use crate::{Report, ScenarioArgs};

/// Arguments of `bladesim check`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The challenge: a shipped id (`mode1-20db-under-3w`, ...) or a challenge JSON file.
    #[arg(long)]
    pub challenge: String,
    /// Your controller u = K y (a SYS.json or {"num", "den", "dt"}, as `simulate --controller`);
    /// without it the preset's own controller runs.
    #[arg(long, value_name = "SYS.json")]
    pub controller: Option<PathBuf>,
    /// A scenario file to run instead of the challenge's preset.
    #[arg(long)]
    pub scenario: Option<PathBuf>,
}

/// The challenge of `arg`: a shipped id, else a file.
fn load(arg: &str) -> anyhow::Result<Challenge> {
    if CHALLENGE_IDS.contains(&arg) {
        return Ok(Challenge::shipped(arg)?);
    }
    let path = std::path::Path::new(arg);
    if !path.exists() {
        anyhow::bail!(
            "--challenge {arg}: neither a shipped challenge ({}) nor a file",
            CHALLENGE_IDS.join(", ")
        );
    }
    let text = std::fs::read_to_string(path).with_context(|| format!("reading {arg}"))?;
    Challenge::from_json_str(&text).with_context(|| format!("--challenge {arg}"))
}

/// Runs `bladesim check`.
pub fn run(args: &Args) -> anyhow::Result<Report> {
    let challenge = load(&args.challenge)?;
    let scenario = ScenarioArgs {
        preset: args.scenario.is_none().then(|| challenge.preset.clone()),
        scenario: args.scenario.clone(),
        sensor_position_m: None,
        controller: args.controller.clone(),
    };
    let mut sc = scenario.load()?;
    sc.duration_s = challenge.duration_s;
    let d = design(&sc)?;
    let run = sc.run(Recording::MetricsOnly)?;
    let values = d.as_deref().map(design_values);
    let obs = observed(&run.recorder.metrics(), values.as_ref());
    let result = evaluate(&challenge, &obs)?;
    let mut text = format!(
        "{} ({}): {}\n",
        challenge.title,
        challenge.id,
        if result.passed {
            "passed"
        } else {
            "not passed"
        }
    );
    for c in &result.criteria {
        text.push_str(&format!(
            "  {} {}: {} {}\n",
            if c.passed { "pass" } else { "FAIL" },
            c.metric,
            c.value,
            c.limit
        ));
    }
    Ok(Report {
        json: serde_json::to_value(&result)?,
        text,
    })
}
