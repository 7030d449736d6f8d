//! `bladesim force`: the quasi-static electromagnet force at a current and gap, blade at rest
//! (thesis eq 3.1 / 3.4, Table 3.1).

use anyhow::Context;
use serde_json::json;
use sim_core::actuator::{ActuatorKind, Coil, Electromagnet};
use sim_core::validate::check_range;

use crate::Report;

/// Arguments of `bladesim force`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Which MR application: `mr-patch` (eq 3.1) or `mr-filled` (eq 3.4).
    #[arg(long, default_value = "mr-patch", value_parser = ["mr-patch", "mr-filled"])]
    pub actuator: String,
    /// Total coil current in A (the driver's range is 0 to 17 A).
    #[arg(long)]
    pub current: f64,
    /// Air gap in m with the blade at rest (default: the nominal 1 mm of Table 3.1).
    #[arg(long)]
    pub gap_m: Option<f64>,
}

/// Runs `bladesim force`.
pub fn run(args: &Args) -> anyhow::Result<Report> {
    let kind = ActuatorKind::from_name(&args.actuator)
        .with_context(|| format!("unknown actuator `{}`", args.actuator))?;
    let mut magnet = Electromagnet::for_kind(kind)
        .with_context(|| format!("actuator `{}` has no electromagnet", args.actuator))?;
    let current = check_range(
        "--current",
        args.current,
        0.0,
        Coil::default().max_current_a,
        "A",
    )?;
    if let Some(g) = args.gap_m {
        magnet.nominal_gap_m = check_range("--gap-m", g, 1e-4, 0.05, "m")?;
        magnet.min_gap_m = magnet.min_gap_m.min(0.5 * magnet.nominal_gap_m);
    }
    magnet.validate()?;
    let f = magnet.force(current, 0.0, 0.0);
    let json = json!({
        "electromagnet_force_n": f.electromagnet_n,
        "transmitted_force_n": f.transmitted_n,
        "actuator": kind.name(),
        "current_a": current,
        "nominal_gap_m": magnet.nominal_gap_m,
        "gap_m": f.gap_m,
        "patch_expansion_m": f.patch_expansion_m,
        "transmission": magnet.transmission.factor(current),
        "force_constant_n_m2_a2": magnet.force_constant_n_m2_a2,
        "in_contact": f.in_contact,
    });
    let text = format!(
        "{} at {current} A, gap {:.4} mm: electromagnet force {:.4} N, transmitted to the blade {:.4} N ({:.1} % loss)",
        kind.name(),
        f.gap_m * 1e3,
        f.electromagnet_n,
        f.transmitted_n,
        100.0 * (1.0 - magnet.transmission.factor(current))
    );
    Ok(Report { json, text })
}
