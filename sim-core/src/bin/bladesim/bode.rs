//! `bladesim bode`: frequency response of disturbance to displacement on the full-order model,
//! open loop or closed with the preset's controller.

use serde_json::json;
use sim_core::control::StateSpace;
use sim_core::control::synthesis::design_controller;
use sim_core::control::synthesis::linalg::{freqresp, lft_lower};

use crate::Report;

/// Arguments of `bladesim bode`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Preset name.
    #[arg(long)]
    pub preset: String,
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
    sim_core::validate::check_range("fmin_hz", args.fmin_hz, 1e-3, 1e5, "Hz")?;
    sim_core::validate::check_range("fmax_hz", args.fmax_hz, args.fmin_hz, 1e5, "Hz")?;
    sim_core::validate::check_range("points", args.points as f64, 2.0, 100_000.0, "")?;
    let preset = crate::design::preset(&args.preset)?;
    let plant = preset.design_plant()?;
    let full = &plant.full;
    // d -> y, with u as the control channel: inputs [d, u], outputs [y, y].
    let nb = full.b.ncols();
    let b = nalgebra::DMatrix::from_fn(full.nstates(), 2, |i, j| {
        full.b[(i, if j == 0 { 1 } else { 0 })]
    });
    let c = nalgebra::DMatrix::from_fn(2, full.nstates(), |_, j| full.c[(0, j)]);
    let _ = nb;
    let p = StateSpace::new(full.a.clone(), b, c, nalgebra::DMatrix::zeros(2, 2), None)?;
    let sys = if args.loop_kind == "closed" {
        let d = design_controller(&plant, &preset.spec)?;
        lft_lower(&p, &d.continuous, 1, 1)?
    } else {
        StateSpace::new(
            full.a.clone(),
            full.b.columns(1, 1).into_owned(),
            full.c.clone(),
            nalgebra::DMatrix::zeros(1, 1),
            None,
        )?
    };
    let n = args.points;
    let mut f = Vec::with_capacity(n);
    let mut mag = Vec::with_capacity(n);
    let mut ph = Vec::with_capacity(n);
    for k in 0..n {
        let fk = args.fmin_hz * (args.fmax_hz / args.fmin_hz).powf(k as f64 / (n - 1) as f64);
        let h = freqresp(&sys, 2.0 * std::f64::consts::PI * fk)[(0, 0)];
        f.push(fk);
        mag.push(20.0 * h.norm().log10());
        ph.push(h.im.atan2(h.re).to_degrees());
    }
    let json = json!({"preset": preset.name, "loop": args.loop_kind, "freq_hz": f, "mag_db": mag, "phase_deg": ph});
    let text = format!(
        "{} {} loop, d -> y: {} points {}..{} Hz, peak {:.2} dB",
        preset.name,
        args.loop_kind,
        n,
        args.fmin_hz,
        args.fmax_hz,
        mag.iter().copied().fold(f64::NEG_INFINITY, f64::max)
    );
    Ok(Report { json, text })
}
