//! `bladesim plant`: the linear plant (blade + actuator + sensor + disturbance) as SYS.json.

use anyhow::Context;
use sim_core::actuator::ActuatorKind;
use sim_core::blade::{BladeConfig, ParamSet};
use sim_core::plant::{Linearization, Order, PlantSpec, build_plant};

use crate::Report;

/// Arguments of `bladesim plant`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Blade configuration: hollow, mr-filled, mr-patch, pzt-patch (default: the actuator's).
    #[arg(long)]
    pub blade: Option<String>,
    /// Actuator: mr-patch, mr-filled or pzt.
    #[arg(long, default_value = "mr-patch", value_parser = ["mr-patch", "mr-filled", "pzt"])]
    pub actuator: String,
    /// Model order: full (every mode below 1 kHz) or reduced (2 modes).
    #[arg(long, default_value = "full", value_parser = ["full", "reduced"])]
    pub order: String,
    /// Bias current i0 in A (MR actuators; default 2 A).
    #[arg(long)]
    pub bias_current: Option<f64>,
    /// Blade parameter set: calibrated or table-5-2.
    #[arg(long, default_value = "calibrated")]
    pub params: String,
    /// Magnet position along the blade in m (default 2 L / 7).
    #[arg(long)]
    pub magnet_position_m: Option<f64>,
    /// Sensor position along the blade in m (default 0.7).
    #[arg(long)]
    pub sensor_position_m: Option<f64>,
    /// Magnet linearisation: exact (the simulated force) or thesis (eq 3.2).
    #[arg(long, default_value = "exact", value_parser = ["exact", "thesis"])]
    pub linearization: String,
    /// Leave out the coil's L/R lag (one state fewer).
    #[arg(long)]
    pub no_coil_lag: bool,
}

/// Runs `bladesim plant`.
pub fn run(args: &Args) -> anyhow::Result<Report> {
    let actuator = ActuatorKind::from_name(&args.actuator)
        .with_context(|| format!("unknown actuator `{}`", args.actuator))?;
    let blade: BladeConfig = match &args.blade {
        Some(b) => b.parse().map_err(|e| anyhow::anyhow!("--blade: {e}"))?,
        None => PlantSpec::default_blade_for(actuator),
    };
    let params: ParamSet = args
        .params
        .parse()
        .map_err(|e| anyhow::anyhow!("--params: {e}"))?;
    let mut spec = PlantSpec::new(blade, actuator);
    spec.blade.params = params;
    if let Some(i) = args.bias_current {
        spec.bias_current_a = i;
    }
    if let Some(x) = args.magnet_position_m {
        spec.magnet.position_m = x;
    }
    if let Some(x) = args.sensor_position_m {
        spec.sensor.position_m = x;
    }
    spec.linearization = if args.linearization == "thesis" {
        Linearization::Thesis
    } else {
        Linearization::Exact
    };
    spec.coil_lag = !args.no_coil_lag;
    let order = if args.order == "reduced" {
        Order::Reduced
    } else {
        Order::Full
    };
    // Above the critical current the linearisation is about a spurious equilibrium: refused as
    // `simulate` and `design` refuse it (one computation, `PlantModel::critical_bias_current_a`).
    if args.bias_current.is_some() {
        let model = crate::flags::named(
            sim_core::plant::PlantModel::new(&spec),
            &[("bias_current_a", "--bias-current")],
        )?;
        if let Some(critical_a) = model.critical_bias_current_a()
            && spec.bias_current_a > critical_a
        {
            return Err(sim_core::scenario::ScenarioError::BiasAboveCritical {
                bias_a: spec.bias_current_a,
                critical_a,
                config: blade.to_string(),
            })
            .context("--bias-current");
        }
    }
    let plant = crate::flags::named(
        build_plant(&spec, order),
        &[
            ("bias_current_a", "--bias-current"),
            ("magnet.position_m", "--magnet-position-m"),
            ("sensor.position_m", "--sensor-position-m"),
        ],
    )?;
    let json = serde_json::to_value(plant.ss.to_json())?;
    let mut text = format!(
        "plant: blade {}, actuator {}, {} order, {} states, inputs {:?}, output {:?}\n",
        blade,
        actuator.name(),
        args.order,
        plant.ss.nstates(),
        plant.ss.input_names,
        plant.ss.output_names
    );
    let freqs: Vec<String> = plant
        .modes
        .freq_hz()
        .iter()
        .map(|f| format!("{f:.2}"))
        .collect();
    text.push_str(&format!(
        "blade modes (Hz, no magnet): {}\n",
        freqs.join(", ")
    ));
    if let Some(lin) = plant.magnet {
        text.push_str(&format!(
            "magnet at {:.4} m, bias {} A: F0 = {:.4} N, K_w = {:.1} N/m, K_i = {:.4} N/A\n",
            plant.actuator_position_m,
            lin.bias_current_a,
            lin.bias_force_n,
            lin.k_w_n_m,
            lin.k_i_n_a
        ));
        text.push_str(&format!(
            "critical stiffness {:.1} N/m; critical bias current {} (exact), {} (thesis eq 3.2); open loop {}\n",
            plant.critical_stiffness_n_m.unwrap_or(f64::NAN),
            plant
                .critical_bias_current_a
                .map_or_else(|| "none below the driver limit".to_owned(), |i| format!("{i:.3} A")),
            plant
                .critical_bias_current_thesis_a
                .map_or_else(|| "-".to_owned(), |i| format!("{i:.3} A")),
            if plant.open_loop_stable() { "stable" } else { "UNSTABLE" }
        ));
        text.push_str(&format!(
            "static deflection at the magnet from the bias force: {:.4} mm\n",
            plant.bias_static_deflection_m * 1e3
        ));
    }
    text.push_str(&serde_json::to_string_pretty(&json)?);
    Ok(Report { json, text })
}
