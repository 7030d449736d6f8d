//! `bladesim design`: controller synthesis for a preset (mixed H2/Hinf by LMIs, Riccati Hinf,
//! switching LQG), evaluated on the full-order model.

use anyhow::Context;
use serde_json::json;
use sim_core::control::synthesis::presets::{DesignPreset, PRESET_NAMES, design_preset};
use sim_core::control::synthesis::{DesignPlant, Method, design_controller, generalized_for};

use crate::Report;

/// Arguments of `bladesim design`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Preset name (mr-patch-h2hinf, pzt-patch-h2hinf, mr-filled-h2hinf, mr-filled-switching-lqg).
    #[arg(long)]
    pub preset: String,
    /// Synthesis method (default: the preset's).
    #[arg(long, value_parser = ["mixed", "hinf", "lqg"])]
    pub method: Option<String>,
    /// Weighting structure of thesis 4.2 (default: the preset's).
    #[arg(long, value_parser = clap::value_parser!(u8).range(1..=3))]
    pub design: Option<u8>,
    /// Write the generalised plant (A, B1, B2, C1, D11, D12, C2, D21, D22, Cy, Dy1, alpha, beta)
    /// as JSON to this file.
    #[arg(long)]
    pub export_generalized: Option<std::path::PathBuf>,
}

/// The design preset `name`, or an error listing the known ones (`design` and `bode`).
pub fn preset(name: &str) -> anyhow::Result<DesignPreset> {
    design_preset(name).with_context(|| {
        format!(
            "unknown preset {name:?}; known: {} (and their -aoa19, -added-mass, -15ms variants)",
            PRESET_NAMES.join(", ")
        )
    })
}

/// Runs `bladesim design`.
pub fn run(args: &Args) -> anyhow::Result<Report> {
    let preset = preset(&args.preset)?;
    let mut spec = preset.spec.clone();
    if let Some(m) = &args.method {
        spec.method = match m.as_str() {
            "mixed" => Method::Mixed,
            "hinf" => Method::Hinf,
            _ => Method::Lqg,
        };
    }
    if let Some(d) = args.design {
        spec.design = d;
    }
    let mut pspec = preset.plant.clone();
    pspec.reduced_modes = spec.reduced_modes;
    let plant = DesignPlant::from_plant_spec(&pspec)?;
    if let Some(path) = &args.export_generalized {
        let (g, g0) = generalized_for(&plant, &spec)?;
        let mut v = serde_json::to_value(g.to_json())?;
        v["plant_gain_m_per_unit"] = json!(g0);
        std::fs::write(path, serde_json::to_string_pretty(&v)?)
            .with_context(|| format!("writing {}", path.display()))?;
    }
    let d = design_controller(&plant, &spec)?;
    let method = match d.method {
        Method::Mixed => "mixed",
        Method::Hinf => "hinf",
        Method::Lqg => "lqg",
        Method::Off => "off",
    };
    let json = json!({
        "preset": preset.name,
        "method": method,
        "design": spec.design,
        "controller": d.continuous.to_json(),
        "controller_discrete": d.discrete.to_json(),
        "sample_rate_hz": spec.sample_rate_hz,
        "gamma_bound": d.gamma_bound,
        "h2_bound": d.h2_bound,
        "achieved_hinf": d.achieved_hinf,
        "achieved_h2": d.achieved_h2,
        "objective": d.objective,
        "closed_loop_stable": d.closed_loop_stable,
        "discrete_spectral_radius": d.discrete_spectral_radius,
        "mode_freqs_hz": d.mode_freqs_hz,
        "gain_reduction_db": d.gain_reduction_db,
        "thesis_reduction_db": preset.thesis_reduction_db,
        "solve_ms": d.solve_ms,
        "plant": plant.full.to_json(),
        "plant_source": "sim_core::plant (blade + actuator) of the scenario preset assets/presets/<preset>.json",
    });
    let mut text = format!(
        "{} ({method}, design {}): gamma bound {:.4}, achieved Hinf {:.4}, H2 bound {:.4}, achieved H2 {:.4}, solve {:.1} ms\n",
        preset.name,
        spec.design,
        d.gamma_bound,
        d.achieved_hinf,
        d.h2_bound,
        d.achieved_h2,
        d.solve_ms
    );
    for (i, (f, r)) in d.mode_freqs_hz.iter().zip(&d.gain_reduction_db).enumerate() {
        let thesis = preset
            .thesis_reduction_db
            .get(i)
            .map_or(String::new(), |t| format!(" (thesis {t:.2} dB)"));
        text.push_str(&format!(
            "mode {} at {f:.1} Hz: reduction {r:.2} dB{thesis}\n",
            i + 1
        ));
    }
    Ok(Report { json, text })
}
