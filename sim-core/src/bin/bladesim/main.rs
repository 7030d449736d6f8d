//! `bladesim`: the headless command line of bladesim. What the app computes, this computes and
//! prints, as text or (with `--json`) as exactly one JSON object on stdout. Errors go to stderr
//! with a non-zero exit status.

mod aero;
mod bode;
mod check;
mod design;
mod figures;
mod flags;
mod force;
mod lti;
mod modes;
mod plant;
mod reproduce;
mod simulate;
mod sweep;

use std::io::Write;
use std::process::ExitCode;

use clap::{Parser, Subcommand};

/// Where a command's scenario comes from: `--preset NAME` or `--scenario FILE` (exactly one),
/// shared by `simulate`, `design` and `bode`.
#[derive(Debug, Clone, clap::Args)]
pub struct ScenarioArgs {
    /// Name of a shipped preset (`assets/presets/`, e.g. `mr-filled-h2hinf`, `reference`).
    #[arg(long, conflicts_with = "scenario")]
    pub preset: Option<String>,
    /// Path of a scenario JSON file.
    #[arg(long)]
    pub scenario: Option<std::path::PathBuf>,
    /// Override the sensor position along the blade, m (the thesis gives none; presets 0.7 m).
    #[arg(long)]
    pub sensor_position_m: Option<f64>,
    /// Run your own controller u = K y instead of the scenario's: a SYS.json of `bladesim lti`
    /// (input the sensor displacement in m, output the command in A about the bias or V;
    /// continuous, or discrete at the run's control rate) or a transfer function {"num": [..],
    /// "den": [..], "dt": null}. `bladesim design --json` exports the thesis's designs in this
    /// form (`controller`, `controller_discrete`).
    #[arg(long, value_name = "SYS.json")]
    pub controller: Option<std::path::PathBuf>,
}

impl ScenarioArgs {
    /// The scenario: the preset, or the file parsed and validated, with `--sensor-position-m`.
    pub fn load(&self) -> anyhow::Result<sim_core::scenario::Scenario> {
        self.load_with(sim_core::scenario::Choices::default(), &[])
    }

    /// The scenario with a command's own choices and this struct's flags applied through the
    /// one rule ([`sim_core::scenario::Scenario::with_choices`]), then `--controller`. A range
    /// error names the flag the user wrote: `flags` pairs fields with the command's flags.
    pub fn load_with(
        &self,
        mut choices: sim_core::scenario::Choices,
        flags: &[(&str, &str)],
    ) -> anyhow::Result<sim_core::scenario::Scenario> {
        use anyhow::Context as _;
        use sim_core::scenario::Scenario;
        let sc = match (&self.preset, &self.scenario) {
            (Some(p), None) => Scenario::preset(p)?,
            (None, Some(path)) => {
                let text = std::fs::read_to_string(path)
                    .with_context(|| format!("reading scenario file {}", path.display()))?;
                Scenario::from_json_str(&text)
                    .with_context(|| format!("scenario file {}", path.display()))?
            }
            _ => anyhow::bail!("give exactly one of --preset NAME or --scenario FILE"),
        };
        if self.sensor_position_m.is_some() {
            choices.sensor_position_m = self.sensor_position_m;
        }
        let mut flags = flags.to_vec();
        flags.push(("sensor.position_m", "--sensor-position-m"));
        let mut sc = flags::named(sc.with_choices(&choices), &flags)?;
        if let Some(path) = &self.controller {
            let text = std::fs::read_to_string(path)
                .with_context(|| format!("reading controller file {}", path.display()))?;
            let system = sim_core::synthesis::CustomSystem::from_text(&text)
                .map_err(|e| anyhow::anyhow!("--controller {}: {e}", path.display()))?;
            sc = sc
                .with_custom_controller(system)
                .with_context(|| format!("--controller {}", path.display()))?
                .0;
        }
        Ok(sc)
    }
}

/// What a command produces: one JSON object (printed with `--json`) and a human-readable text.
#[derive(Debug)]
pub struct Report {
    /// The machine-readable result.
    pub json: serde_json::Value,
    /// The human-readable result.
    pub text: String,
}

impl Report {
    /// A report whose text is the pretty-printed JSON.
    pub fn from_json(json: serde_json::Value) -> Self {
        let text = serde_json::to_string_pretty(&json).unwrap_or_default();
        Self { json, text }
    }
}

#[derive(Debug, Parser)]
#[command(
    name = "bladesim",
    version,
    about = "Active vibration control of an MR-fluid blade element, headless"
)]
struct Cli {
    /// Print exactly one JSON object on stdout instead of text.
    #[arg(long, global = true)]
    json: bool,
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Linear-systems operations on a SYS.json model (poles, bode, norms, c2d, lqr, care).
    Lti(lti::Args),
    /// Natural frequencies of the blade models (thesis Table 2.1).
    Modes(modes::Args),
    /// Quasi-static electromagnet force (thesis Table 3.1).
    Force(force::Args),
    /// Aerodynamic load of the stalled air jet (thesis section 5.1).
    Aero(aero::Args),
    /// Linear plant (blade + actuator + sensor + disturbance) as SYS.json.
    Plant(plant::Args),
    /// Controller synthesis for a preset (mixed H2/Hinf, Riccati Hinf, LQG).
    Design(design::Args),
    /// Frequency response of disturbance to displacement, open or closed loop.
    Bode(bode::Args),
    /// Time-domain simulation of a preset or scenario file.
    Simulate(simulate::Args),
    /// Every table of the thesis next to our values.
    Reproduce(reproduce::Args),
    /// Robustness map: the nominal controller over added mass x air speed.
    Sweep(sweep::Args),
    /// A design challenge: which of its criteria the preset's or your controller meets.
    Check(check::Args),
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match &cli.command {
        Command::Lti(a) => lti::run(a),
        Command::Modes(a) => modes::run(a),
        Command::Force(a) => force::run(a),
        Command::Aero(a) => aero::run(a),
        Command::Plant(a) => plant::run(a),
        Command::Design(a) => design::run(a),
        Command::Bode(a) => bode::run(a),
        Command::Simulate(a) => simulate::run(a),
        Command::Reproduce(a) => reproduce::run(a),
        Command::Sweep(a) => sweep::run(a),
        Command::Check(a) => check::run(a),
    };
    match result {
        Ok(report) => {
            let out = if cli.json {
                report.json.to_string()
            } else {
                report.text
            };
            // `writeln!` instead of `println!`: a closed pipe (`bladesim ... | head`) is not a
            // panic; it ends the program quietly with a failure status.
            let mut stdout = std::io::stdout().lock();
            match writeln!(stdout, "{out}").and_then(|()| stdout.flush()) {
                Ok(()) => ExitCode::SUCCESS,
                Err(err) if err.kind() == std::io::ErrorKind::BrokenPipe => ExitCode::FAILURE,
                Err(err) => {
                    eprintln!("error: writing the result: {err}");
                    ExitCode::FAILURE
                }
            }
        }
        Err(err) => {
            eprintln!("error: {err:#}");
            ExitCode::FAILURE
        }
    }
}
