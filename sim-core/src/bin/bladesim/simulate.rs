//! `bladesim simulate`: runs a preset or scenario file and prints the metrics.

use std::path::PathBuf;
use std::time::Instant;

use anyhow::Context as _;
use serde_json::json;
use sim_core::scenario::seeds::{MAX_SEEDS, SeedRuns, consecutive_seeds, run_seeds};
use sim_core::scenario::{Choices, Recording, Run, Scenario};
use sim_core::sim::Schedule;

use crate::{Report, ScenarioArgs};

/// Arguments of `bladesim simulate`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The scenario (`--preset NAME` or `--scenario FILE`).
    #[command(flatten)]
    pub scenario: ScenarioArgs,
    /// Override the air speed, m/s.
    #[arg(long)]
    pub air_speed: Option<f64>,
    /// Override the angle of attack, degrees.
    #[arg(long)]
    pub aoa_deg: Option<f64>,
    /// Override the simulated time, s.
    #[arg(long)]
    pub duration: Option<f64>,
    /// Override the schedule: off, continuous (from the scenario's start, default 1 s) or
    /// repeated (2 s on, 2 s off from the start; the thesis does not give its cycle).
    #[arg(long, value_parser = ["off", "continuous", "repeated"])]
    pub schedule: Option<String>,
    /// Override the seed.
    #[arg(long)]
    pub seed: Option<u64>,
    /// Run N seeds (the scenario's seed and the N - 1 after it) and report each metric's mean
    /// with its 95 % interval (`reduction_db_mean`, `reduction_db_ci95`); 1 to 1000.
    #[arg(long, value_name = "N")]
    pub seeds: Option<usize>,
    /// Override the time after each switch-on left out of the metrics, s.
    #[arg(long)]
    pub settle_s: Option<f64>,
    /// Write the recorded time series as CSV (header row) to this file.
    #[arg(long)]
    pub csv: Option<PathBuf>,
}

/// Runs `bladesim simulate`.
pub fn run(args: &Args) -> anyhow::Result<Report> {
    let mut sc = args.scenario.load_with(
        Choices {
            air_speed_m_s: args.air_speed,
            aoa_deg: args.aoa_deg,
            seed: args.seed,
            ..Choices::default()
        },
        &[
            ("load.air_speed_m_s", "--air-speed"),
            ("load.aoa_deg", "--aoa-deg"),
        ],
    )?;
    if let Some(d) = args.duration {
        sc.duration_s = d;
    }
    if let Some(v) = args.settle_s {
        sc.settle_s = v;
    }
    if let Some(kind) = &args.schedule {
        sc = match kind.as_str() {
            "off" => Scenario {
                schedule: Schedule::Off,
                ..sc
            },
            "continuous" => {
                let start_s = match sc.schedule {
                    Schedule::Continuous { start_s } | Schedule::Repeated { start_s, .. } => {
                        start_s
                    }
                    Schedule::Off => 1.0,
                };
                Scenario {
                    schedule: Schedule::Continuous { start_s },
                    ..sc
                }
            }
            _ => sc.with_repeated_control(2.0, 2.0),
        };
    }
    // a range error of an overridden value names the flag the user wrote
    let flags: Vec<(&str, &str)> = [
        (
            args.air_speed.is_some(),
            "load.air_speed_m_s",
            "--air-speed",
        ),
        (args.aoa_deg.is_some(), "load.aoa_deg", "--aoa-deg"),
        (args.duration.is_some(), "duration_s", "--duration"),
        (args.settle_s.is_some(), "settle_s", "--settle-s"),
    ]
    .into_iter()
    .filter(|(given, _, _)| *given)
    .map(|(_, field, flag)| (field, flag))
    .collect();
    let t0 = Instant::now();
    let Run { sim, recorder: rec } = crate::flags::named(sc.run(Recording::Full), &flags)?;
    let wall_s = t0.elapsed().as_secs_f64();
    let m = rec.metrics();
    if let Some(path) = &args.csv {
        std::fs::write(path, rec.to_csv())
            .with_context(|| format!("writing {}", path.display()))?;
    }
    let real_time_factor = if wall_s > 0.0 {
        m.duration_s / wall_s
    } else {
        f64::INFINITY
    };
    let seed_runs = match args.seeds {
        None => None,
        Some(n) if (1..=MAX_SEEDS).contains(&n) => {
            Some(run_seeds(&sc, &consecutive_seeds(sc.seed, n))?)
        }
        Some(n) => anyhow::bail!("--seeds = {n} is out of range (1 to {MAX_SEEDS})"),
    };
    let mut v = json!({
        "scenario": sc.name,
        "rms_uncontrolled_m": m.rms_uncontrolled_m,
        "rms_controlled_m": m.rms_controlled_m,
        "mean_uncontrolled_m": m.mean_uncontrolled_m,
        "mean_controlled_m": m.mean_controlled_m,
        "reduction_db": m.reduction_db,
        "peak_m": m.peak_m,
        "peak_uncontrolled_m": m.peak_uncontrolled_m,
        "mean_power_w": m.mean_power_w,
        "energy_j": m.energy_j,
        "max_current_a": m.max_current_a,
        "max_voltage_v": m.max_voltage_v,
        "verdict": m.verdict,
        "stable": m.stable,
        "diverged": m.diverged,
        "control_made_worse": m.control_made_worse,
        "contact_s": m.contact_s,
        "ends_in_contact": m.ends_in_contact,
        "contact_fraction": m.contact_fraction,
        "first_contact_s": m.first_contact_s,
        "saturated_fraction": m.saturated_fraction,
        "outcome": m.outcome(),
        "steps": m.steps,
        "duration_s": m.duration_s,
        "modes": sim.config().modes.n_modes(),
        "critical_bias_current_a": sim.critical_bias_current_a(),
        "wall_s": wall_s,
        "real_time_factor": if real_time_factor.is_finite() { real_time_factor } else { 0.0 },
    });
    let warning = sc.metrics_window_warning();
    v["warning"] = json!(warning);
    if let Some(r) = &seed_runs {
        v["seeds"] = json!(r.seeds);
        v["reduction_db_mean"] = json!(r.reduction_db.mean);
        v["reduction_db_ci95"] = json!(r.reduction_db.ci95);
        v["reduction_db_per_seed"] =
            json!(r.runs.iter().map(|m| m.reduction_db).collect::<Vec<_>>());
        v["seed_statistics"] = json!({
            "reduction_db": r.reduction_db,
            "rms_uncontrolled_m": r.rms_uncontrolled_m,
            "rms_controlled_m": r.rms_controlled_m,
            "mean_power_w": r.mean_power_w,
            "all_stable": r.all_stable,
        });
    }
    let mut text = format!(
        "scenario {}: {} modes, {} steps ({:.3} s simulated{})\n\
         tip RMS about the mean: uncontrolled {:.4e} m, controlled {:.4e} m, reduction {:.2} dB\n\
         tip mean: uncontrolled {:.4e} m, controlled {:.4e} m\n\
         peak {:.4e} m, mean power {:.4} W, energy {:.4} J, max current {:.3} A, max voltage {:.1} V\n\
         {}\n\
         wall {:.3} s, {:.0} x real time",
        sc.name,
        sim.config().modes.n_modes(),
        m.steps,
        m.duration_s,
        if m.diverged {
            ", UNSTABLE: stopped"
        } else {
            ""
        },
        m.rms_uncontrolled_m,
        m.rms_controlled_m,
        m.reduction_db,
        m.mean_uncontrolled_m,
        m.mean_controlled_m,
        m.peak_m,
        m.mean_power_w,
        m.energy_j,
        m.max_current_a,
        m.max_voltage_v,
        m.outcome(),
        wall_s,
        real_time_factor
    );
    if let Some(w) = &warning {
        text.push_str(&format!("\nwarning: {w}"));
    }
    if let Some(r) = &seed_runs {
        text.push('\n');
        text.push_str(&seeds_text(r));
    }
    Ok(Report { json: v, text })
}

/// The multi-seed lines of the text report.
fn seeds_text(r: &SeedRuns) -> String {
    let ci = |i: &sim_core::scenario::seeds::Interval, scale: f64| match i.ci95 {
        Some([lo, hi]) => format!(
            "{:.4} (95 % interval {:.4} to {:.4})",
            i.mean * scale,
            lo * scale,
            hi * scale
        ),
        None => format!("{:.4} (one seed: no interval)", i.mean * scale),
    };
    format!(
        "over {} seeds ({} to {}): reduction {} dB\n\
         tip RMS uncontrolled {} mm, controlled {} mm; mean power {} W; {}",
        r.seeds.len(),
        r.seeds.first().copied().unwrap_or_default(),
        r.seeds.last().copied().unwrap_or_default(),
        ci(&r.reduction_db, 1.0),
        ci(&r.rms_uncontrolled_m, 1e3),
        ci(&r.rms_controlled_m, 1e3),
        ci(&r.mean_power_w, 1.0),
        if r.all_stable {
            "every seed stable"
        } else {
            "NOT every seed stable"
        }
    )
}
