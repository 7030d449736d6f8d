//! `bladesim design`: the controller of a preset or scenario, as the design service makes it
//! for a run (shipped design when it passes the checks, else synthesised; `--live` always
//! synthesises), evaluated on the full-order model.

use anyhow::Context;
use serde_json::json;
use sim_core::scenario::Choices;
use sim_core::scenario::design::{ControllerChoice, DesignSource, design, design_plant};
use sim_core::scenario::presets::thesis_reduction;
use sim_core::synthesis::{DesignMethod, generalized_for};

use crate::{Report, ScenarioArgs};

/// Arguments of `bladesim design`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The scenario (`--preset NAME` or `--scenario FILE`).
    #[command(flatten)]
    pub scenario: ScenarioArgs,
    /// Method (default: the scenario's).
    #[arg(long, value_parser = ["mixed", "hinf", "lqg", "velocity-feedback"])]
    pub method: Option<String>,
    /// Weighting structure of thesis 4.2 (default: the scenario's).
    #[arg(long, value_parser = clap::value_parser!(u8).range(1..=3))]
    pub design: Option<u8>,
    /// Synthesise now even when a shipped design would pass (`assets/controllers/generate.sh`).
    #[arg(long)]
    pub live: bool,
    /// Write the generalised plant (A, B1, B2, C1, D11, D12, C2, D21, D22, Cy, Dy1, alpha, beta)
    /// as JSON to this file.
    #[arg(long)]
    pub export_generalized: Option<std::path::PathBuf>,
}

/// Runs `bladesim design`.
pub fn run(args: &Args) -> anyhow::Result<Report> {
    let mut choices = Choices::default();
    if args.method.is_some() || args.design.is_some() {
        let own = args.scenario.load()?.controller;
        let method = match &args.method {
            Some(m) => DesignMethod::from_id(m).with_context(|| format!("--method {m}"))?,
            None => own.method,
        };
        choices.controller = Some(ControllerChoice::of(
            method,
            args.design.unwrap_or(own.design),
        ));
    }
    let mut sc = args.scenario.load_with(choices, &[])?;
    if args.live {
        sc.controller.shipped = None;
    }
    let spec = sc.controller.clone();
    if spec.method == DesignMethod::Off {
        anyhow::bail!(
            "scenario `{}` has no controller (method \"off\"); give --method",
            sc.name
        );
    }
    if let Some(path) = &args.export_generalized {
        let plant = design_plant(&sc)?;
        let (g, g0) = generalized_for(&plant, &spec)?;
        let mut v = serde_json::to_value(g.to_json())?;
        v["plant_gain_m_per_unit"] = json!(g0);
        std::fs::write(path, serde_json::to_string_pretty(&v)?)
            .with_context(|| format!("writing {}", path.display()))?;
    }
    let d = design(&sc)?.context("no controller")?;
    // The thesis's figures where the thesis ran this method on this blade.
    let thesis = thesis_reduction(&sc.name)
        .filter(|t| t.method == d.method)
        .map(|t| t.reduction_db.to_vec());
    let shipped = match &d.source {
        DesignSource::Shipped(n) => Some(n.clone()),
        DesignSource::Live => None,
    };
    let weights = d.weights_state_space().map(|[w1, w2, we]| {
        json!({"w1": w1.to_json(), "w2": w2.to_json(), "we": we.to_json(), "spec": d.weights})
    });
    let cover = d.delta_m_cover()?;
    let small_gain = d.small_gain_margin()?;
    // The switching LQG is nonlinear: its reduction is measured on the running loop.
    let measured = sim_core::scenario::measure::measured_reduction_of(&sc, &d)?;
    let json = json!({
        "preset": sc.name,
        "method": d.method.id(),
        "design": d.design,
        "source": d.source.id(),
        "shipped": shipped,
        "note": d.note,
        "controller": d.continuous.to_json(),
        "controller_discrete": d.discrete.to_json(),
        "sample_rate_hz": spec.sample_rate_hz,
        "gamma_bound": d.gamma_bound,
        "h2_bound": d.h2_bound,
        "achieved_hinf": d.achieved_hinf,
        "achieved_h2": d.achieved_h2,
        "objective": d.objective,
        "closed_loop_stable": true,
        "discrete_spectral_radius": d.discrete_spectral_radius,
        "mode_freqs_hz": d.mode_freqs_hz,
        "gain_reduction_db": d.gain_reduction_db,
        "thesis_reduction_db": thesis,
        "command_limits": [d.command_limits.0, d.command_limits.1],
        "solve_ms": d.solve_ms,
        "weights": weights,
        "measured_reduction_db": measured.as_ref().map(|m| &m.reduction_db),
        "measured_reduction": measured,
        "delta_m_cover": cover,
        "small_gain_margin": small_gain,
        "plant": d.plant.full.to_json(),
        "plant_source": "sim_core::plant::PlantModel of the scenario (the model the engine steps), linearised at its operating point",
    });
    let source = match &shipped {
        Some(n) => format!("shipped {n}"),
        None => "designed now".to_owned(),
    };
    let mut text = if d.method == DesignMethod::Custom {
        format!(
            "{} (your controller, {} states): checked on the full-order plant, discrete spectral radius {:.6}\n",
            sc.name,
            d.discrete.nstates(),
            d.discrete_spectral_radius
        )
    } else {
        format!(
            "{} ({}, design {}, {source}): gamma bound {:.4}, achieved Hinf {:.4}, H2 bound {:.4}, achieved H2 {:.4}, solve {:.1} ms\n",
            sc.name,
            d.method.id(),
            d.design,
            d.gamma_bound,
            d.achieved_hinf,
            d.h2_bound,
            d.achieved_h2,
            d.solve_ms
        )
    };
    if let Some(n) = &d.note {
        text.push_str(&format!("note: {n}\n"));
    }
    if let Some(m) = &measured {
        for (k, (r, [lo, hi])) in m.reduction_db.iter().zip(&m.range_db).enumerate() {
            text.push_str(&format!(
                "mode {} measured on the running loop: {r:.2} dB (seeds {:?}: {lo:.2} to {hi:.2} dB, {:.0} s each)\n",
                k + 1,
                m.seeds,
                m.seconds
            ));
        }
    }
    for c in cover.iter().flat_map(|c| [c.design_band, c.full_band]) {
        text.push_str(&format!(
            "(4.8) |Delta_m| <= |W| over {:.1}-{:.0} Hz: worst ratio {:.3} at {:.1} Hz ({})\n",
            c.band_hz[0],
            c.band_hz[1],
            c.worst_ratio,
            c.worst_at_hz,
            if c.holds { "holds" } else { "does not hold" }
        ));
    }
    for (i, (f, r)) in d.mode_freqs_hz.iter().zip(&d.gain_reduction_db).enumerate() {
        let thesis = thesis
            .as_ref()
            .and_then(|t| t.get(i))
            .map_or(String::new(), |t| format!(" (thesis {t:.2} dB)"));
        text.push_str(&format!(
            "mode {} at {f:.1} Hz: reduction {r:.2} dB{thesis}\n",
            i + 1
        ));
    }
    Ok(Report { json, text })
}
