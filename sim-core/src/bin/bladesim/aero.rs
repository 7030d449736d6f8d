//! `bladesim aero`: lift, drag and the stalled-flow fluctuation of the air jet (thesis 5.1).

use anyhow::Context;
use serde_json::json;
use sim_core::aero::{AeroParams, Polar};

use crate::Report;

/// Arguments of `bladesim aero`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Relative air speed in m/s (the thesis uses 10 and 15 m/s).
    #[arg(long)]
    pub air_speed: f64,
    /// Angle of attack in degrees (the thesis uses 17.2 and 19).
    #[arg(long)]
    pub aoa_deg: f64,
    /// Load length L_N at the tip in m (default 0.05, assumed).
    #[arg(long)]
    pub load_length_m: Option<f64>,
    /// Blade width (chord) b_a in m (default 0.035, Table 5.2).
    #[arg(long)]
    pub chord_m: Option<f64>,
    /// Air density in kg/m^3 (default 1.225).
    #[arg(long)]
    pub air_density: Option<f64>,
    /// A polar file (columns alpha_deg C_L C_D, XFOIL headers allowed) instead of the shipped one.
    #[arg(long)]
    pub polar: Option<std::path::PathBuf>,
}

/// Runs `bladesim aero`.
pub fn run(args: &Args) -> anyhow::Result<Report> {
    let polar = match &args.polar {
        Some(path) => {
            let text = std::fs::read_to_string(path)
                .with_context(|| format!("reading polar file {}", path.display()))?;
            Polar::parse(&text).with_context(|| format!("in polar file {}", path.display()))?
        }
        None => Polar::default_polar(),
    };
    let d = AeroParams::default();
    let params = AeroParams {
        air_speed_m_s: args.air_speed,
        aoa_deg: args.aoa_deg,
        load_length_m: args.load_length_m.unwrap_or(d.load_length_m),
        chord_m: args.chord_m.unwrap_or(d.chord_m),
        air_density_kg_m3: args.air_density.unwrap_or(d.air_density_kg_m3),
        ..d
    };
    let f = crate::flags::named(
        params.forces(&polar),
        &[
            ("air_speed_m_s", "--air-speed"),
            ("aoa_deg", "--aoa-deg"),
            ("load_length_m", "--load-length-m"),
            ("chord_m", "--chord-m"),
            ("air_density_kg_m3", "--air-density"),
        ],
    )?;
    let json = json!({
        "lift_n": f.lift_n,
        "drag_n": f.drag_n,
        "fluctuation_rms_n": f.fluctuation_rms_n,
        "shedding_hz": f.shedding_hz,
        "lift_coefficient": f.lift_coefficient,
        "drag_coefficient": f.drag_coefficient,
        "bending_force_n": f.bending_n,
        "buffeting_corner_hz": f.buffeting_corner_hz,
        "stalled": params.aoa_deg > params.stall_aoa_deg,
        "polar": args.polar.as_ref().map_or_else(|| "default (synthetic, not SH3055)".to_owned(), |p| p.display().to_string()),
    });
    let text = format!(
        "v = {} m/s, alpha = {} deg: C_L = {:.4}, C_D = {:.4}; lift {:.5} N, drag {:.5} N; \
         fluctuation RMS {:.5} N, shedding at {:.1} Hz, buffeting corner {:.1} Hz",
        params.air_speed_m_s,
        params.aoa_deg,
        f.lift_coefficient,
        f.drag_coefficient,
        f.lift_n,
        f.drag_n,
        f.fluctuation_rms_n,
        f.shedding_hz,
        f.buffeting_corner_hz
    );
    Ok(Report { json, text })
}
