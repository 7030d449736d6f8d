//! `bladesim modes`: natural frequencies of the blade models (thesis Table 2.1).

use std::fmt::Write as _;
use std::str::FromStr;

use anyhow::Context as _;
use serde_json::json;
use sim_core::blade::{
    BladeConfig, BladeSpec, MAX_ELEMENTS, ParamSet, beam_model_modes, lumped_model,
};
use sim_core::validate::check_range;

use crate::Report;

/// Which structural model to evaluate.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Model {
    /// Equivalent beam (section 2.1).
    Beam,
    /// Lumped N-element model (section 2.2).
    Lumped,
}

impl FromStr for Model {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "beam" => Ok(Model::Beam),
            "lumped" => Ok(Model::Lumped),
            _ => Err(format!("unknown model '{s}': expected one of beam, lumped")),
        }
    }
}

/// Arguments of `bladesim modes`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Blade configuration: hollow, mr-filled, mr-patch, pzt-patch.
    #[arg(long, default_value = "hollow")]
    pub blade: BladeConfig,
    /// Parameter set: calibrated (to Table 2.1) or table-5-2 (the solid rectangle).
    #[arg(long, default_value = "calibrated")]
    pub params: ParamSet,
    /// Structural model: beam or lumped.
    #[arg(long, default_value = "beam")]
    pub model: Model,
    /// Number of elements of the lumped model (the thesis uses 7).
    #[arg(long, default_value_t = 7)]
    pub elements: usize,
    /// Point mass at the tip as a ratio of the aluminium blade's mass (thesis: 0.12, 0.06).
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    pub tip_mass_ratio: f64,
    /// Number of modes to report.
    #[arg(long, default_value_t = 5)]
    pub modes: usize,
}

/// Runs `bladesim modes`.
pub fn run(args: &Args) -> anyhow::Result<Report> {
    check_range("--modes", args.modes as f64, 1.0, 100.0, "")?;
    check_range(
        "--elements",
        args.elements as f64,
        2.0,
        MAX_ELEMENTS as f64,
        "",
    )?;
    let spec = BladeSpec::new(args.blade, args.params).with_tip_mass_ratio(args.tip_mass_ratio);
    crate::flags::named(spec.validate(), &[("point_mass_ratio", "--tip-mass-ratio")])?;
    let model = match args.model {
        Model::Beam => beam_model_modes(&spec, args.modes),
        Model::Lumped => lumped_model(&spec, args.elements, sim_core::blade::MAX_FREQ_HZ)
            .map(|m| m.truncate(args.modes)),
    }
    .context("building the blade model")?;
    let freqs = model.freq_hz();
    let model_name = model.kind.as_str();
    let elements = match args.model {
        Model::Beam => None,
        Model::Lumped => Some(args.elements),
    };
    let json = json!({
        "frequencies_hz": freqs,
        "model": model_name,
        "params": args.params.as_str(),
        "params_description": args.params.description(),
        "blade": args.blade.as_str(),
        "blade_mass_kg": model.blade_mass_kg,
        "elements": elements,
        "tip_mass_ratio": args.tip_mass_ratio,
        "damping_ratio": model.zeta,
    });
    let mut text = String::new();
    let _ = writeln!(
        text,
        "blade {} ({}), {} model{}, tip mass ratio {}",
        args.blade,
        args.params.description(),
        model_name,
        elements.map_or(String::new(), |n| format!(" with {n} elements")),
        args.tip_mass_ratio
    );
    let _ = writeln!(text, "moving mass {:.4} kg", model.blade_mass_kg);
    for (n, f) in freqs.iter().enumerate() {
        let _ = writeln!(text, "mode {:>2}: {:>10.3} Hz", n + 1, f);
    }
    if freqs.len() < args.modes {
        let _ = writeln!(
            text,
            "({} modes requested; the {}-element model has only {})",
            args.modes,
            args.elements,
            freqs.len()
        );
    }
    Ok(Report {
        json,
        text: text.trim_end().to_owned(),
    })
}
