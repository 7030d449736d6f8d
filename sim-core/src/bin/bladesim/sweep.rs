//! `bladesim sweep`: the robustness map of a scenario's nominal controller over added mass x
//! air speed (`sim_core::scenario::sweep`; the page's robustness map draws the same cells).

use std::fmt::Write as _;

use anyhow::Context as _;
use serde_json::json;
use sim_core::scenario::sweep::{SWEEP_MODES, SweepAxes, grid, sweep_with_progress};

use crate::{Report, ScenarioArgs};

/// Arguments of `bladesim sweep`.
#[derive(Debug, clap::Args)]
pub struct Args {
    #[command(flatten)]
    pub scenario: ScenarioArgs,
    /// Added mass, % of the blade: `A:B:N` (N values from A to B).
    #[arg(long, default_value = "0:12:5")]
    pub added_mass_pct: String,
    /// Air speed, m/s: `V1:V2:N`. The linear plant is the same at every air speed (the gap is
    /// set at the loaded equilibrium, docs/model.md section 4), so this axis changes nothing.
    #[arg(long, default_value = "10:10:1")]
    pub air_speed: String,
    /// Sensor position, m: `X1:X2:N` (default: the scenario's).
    #[arg(long)]
    pub sensor_position: Option<String>,
}

/// `A:B:N` of flag `flag` to its values.
fn range(
    flag: &str,
    text: &str,
    min: f64,
    max: f64,
    unit: &'static str,
) -> anyhow::Result<Vec<f64>> {
    let parts: Vec<&str> = text.split(':').collect();
    let [a, b, n] = parts.as_slice() else {
        anyhow::bail!("{flag} {text}: expected A:B:N, e.g. 0:12:5");
    };
    let num = |s: &str| {
        s.trim()
            .parse::<f64>()
            .with_context(|| format!("{flag} {text}: '{s}' is not a number"))
    };
    let n: usize = n
        .trim()
        .parse()
        .with_context(|| format!("{flag} {text}: '{n}' is not a count"))?;
    Ok(grid(flag, num(a)?, num(b)?, n, min, max, unit)?)
}

/// Runs `bladesim sweep`.
pub fn run(args: &Args) -> anyhow::Result<Report> {
    let sc = args.scenario.load()?;
    let masses = range("--added-mass-pct", &args.added_mass_pct, 0.0, 100.0, "%")?;
    let speeds = range("--air-speed", &args.air_speed, 0.0, 30.0, "m/s")?;
    let sensors = match &args.sensor_position {
        Some(t) => range(
            "--sensor-position",
            t,
            0.0,
            sim_core::blade::BLADE_LENGTH_M,
            "m",
        )?,
        None => vec![sc.sensor.position_m],
    };
    let axes = SweepAxes {
        added_mass_pct: masses,
        air_speed_m_s: speeds,
        sensor_position_m: sensors,
    };
    let t0 = std::time::Instant::now();
    let mut last_report = 0.0;
    let cells = sweep_with_progress(&sc, &axes, |done, total| {
        // Progress on stderr once the map takes more than two seconds.
        let s = t0.elapsed().as_secs_f64();
        if s > 2.0 && s - last_report > 1.0 {
            last_report = s;
            eprintln!("sweep: {done} of {total} checks in {s:.1} s");
        }
    })?;
    let ms = t0.elapsed().as_secs_f64() * 1e3;
    let mut text = format!(
        "robustness map of {} (nominal controller on each plant; reduction at modes 1 to {SWEEP_MODES}, dB)\n",
        sc.name
    );
    let _ = writeln!(
        text,
        "{:>9} {:>9} {:>9}  {:>8} {:>8} {:>8}  stable",
        "mass %", "air m/s", "sensor m", "mode 1", "mode 2", "mode 3"
    );
    for c in &cells {
        let r = |k: usize| {
            c.reduction_db
                .get(k)
                .copied()
                .flatten()
                .map_or("-".to_owned(), |v| format!("{v:.2}"))
        };
        let _ = writeln!(
            text,
            "{:>9.2} {:>9.2} {:>9.3}  {:>8} {:>8} {:>8}  {}",
            c.added_mass_pct,
            c.air_speed_m_s,
            c.sensor_position_m,
            r(0),
            r(1),
            r(2),
            if c.stable { "yes" } else { "NO" }
        );
    }
    let _ = writeln!(text, "{} cells in {ms:.0} ms", cells.len());
    Ok(Report {
        json: json!({
            "scenario": sc.name,
            "cells": cells,
            "elapsed_ms": ms,
            "note": "the linear check is the same at every air speed (the plant is linearised at \
                     the loaded equilibrium): cells repeat along the air-speed axis",
        }),
        text,
    })
}
