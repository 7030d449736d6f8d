//! `bladesim bode`: frequency response of disturbance to displacement on the full-order model,
//! open loop or closed with the scenario's controller (the one a run uses), with Delta_m and
//! |W1| (`sim_core::synthesis::loop_response`, as the app's Bode panel).

use anyhow::Context as _;
use serde_json::json;
use sim_core::scenario::design::{design, open_loop_response};
use sim_core::synthesis::log_frequencies_hz;

use crate::{Report, ScenarioArgs};

/// Arguments of `bladesim bode`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The scenario (`--preset NAME` or `--scenario FILE`).
    #[command(flatten)]
    pub scenario: ScenarioArgs,
    /// Open or closed loop.
    #[arg(long = "loop", value_parser = ["open", "closed"], default_value = "open")]
    pub loop_kind: String,
    /// Lowest frequency, Hz.
    #[arg(long, default_value_t = 1.0)]
    pub fmin_hz: f64,
    /// Highest frequency, Hz.
    #[arg(long, default_value_t = 1000.0)]
    pub fmax_hz: f64,
    /// Number of log-spaced points.
    #[arg(long, default_value_t = 500)]
    pub points: usize,
}

/// Runs `bladesim bode`.
pub fn run(args: &Args) -> anyhow::Result<Report> {
    sim_core::validate::check_range("--fmin-hz", args.fmin_hz, 1e-3, 1e5, "Hz")?;
    sim_core::validate::check_range("--fmax-hz", args.fmax_hz, args.fmin_hz, 1e5, "Hz")?;
    sim_core::validate::check_range("--points", args.points as f64, 2.0, 100_000.0, "")?;
    let sc = args.scenario.load()?;
    let freqs = log_frequencies_hz(args.fmin_hz, args.fmax_hz, args.points);
    let (r, source) = if args.loop_kind == "closed" {
        let d = design(&sc)?.with_context(|| {
            format!("scenario `{}` has no controller (method \"off\")", sc.name)
        })?;
        (d.loop_response(&freqs)?, d.source.id())
    } else {
        (
            open_loop_response(&sc, sc.controller.design, &freqs)?,
            "none",
        )
    };
    let (mag, ph) = if args.loop_kind == "closed" {
        (&r.closed_mag_db, &r.closed_phase_deg)
    } else {
        (&r.open_mag_db, &r.open_phase_deg)
    };
    let peak = mag.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let json = json!({
        "preset": sc.name,
        "loop": args.loop_kind,
        "freq_hz": r.freq_hz,
        "mag_db": mag,
        "phase_deg": ph,
        "open_mag_db": r.open_mag_db,
        "delta_m_db": r.delta_m_db,
        "w1_db": r.w1_db,
        "modes_hz": r.modes_hz,
        "controller_source": source,
    });
    let text = format!(
        "{} {} loop, d -> y: {} points {}..{} Hz, peak {peak:.2} dB",
        sc.name, args.loop_kind, args.points, args.fmin_hz, args.fmax_hz
    );
    Ok(Report { json, text })
}
