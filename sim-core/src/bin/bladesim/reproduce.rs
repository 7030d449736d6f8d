//! `bladesim reproduce`: every table of the thesis next to our values and the difference.
//!
//! Rows whose value needs a module that is not built yet say so instead of showing a number.

use serde::Serialize;
use serde_json::json;
use sim_core::blade::{self, BladeConfig, BladeSpec, ParamSet};
use sim_core::scenario::Scenario;
use sim_core::sim::{ElectromagnetParams, Recorder, Schedule};

use crate::Report;

/// Arguments of `bladesim reproduce`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Length of the repeated-control run of Table 5.4, s (thesis: 30 s).
    #[arg(long, default_value_t = 30.0)]
    pub power_run_s: f64,
}

/// One compared quantity.
#[derive(Debug, Clone, Serialize)]
struct Row {
    table: &'static str,
    quantity: String,
    unit: &'static str,
    thesis: f64,
    ours: Option<f64>,
    difference: Option<f64>,
    difference_percent: Option<f64>,
    note: String,
}

fn row(
    table: &'static str,
    quantity: String,
    unit: &'static str,
    thesis: f64,
    ours: Option<f64>,
    note: &str,
) -> Row {
    let difference = ours.map(|o| o - thesis);
    let difference_percent = ours.map(|o| 100.0 * (o - thesis) / thesis);
    Row {
        table,
        quantity,
        unit,
        thesis,
        ours,
        difference,
        difference_percent,
        note: note.to_owned(),
    }
}

/// Table 2.1: measured natural frequencies, Hz (hollow, MR filled), modes 1 to 5.
const TABLE_2_1_HZ: [(f64, f64); 5] = [
    (9.5, 7.0),
    (59.5, 43.25),
    (167.0, 122.75),
    (326.0, 239.25),
    (531.5, 394.50),
];

fn frequencies_hz(config: BladeConfig) -> anyhow::Result<Vec<f64>> {
    let spec = BladeSpec::new(config, ParamSet::Calibrated);
    Ok(blade::beam_model(&spec, blade::FULL_ORDER_MAX_FREQ_HZ)?.freq_hz())
}

fn power_run(preset: &str, seconds: f64) -> anyhow::Result<(f64, String)> {
    let mut sc = Scenario::preset(preset)?;
    sc.duration_s = seconds;
    // The thesis does not give its on/off cycle: assumed 2 s on, 2 s off from 1 s.
    sc.schedule = Schedule::Repeated {
        start_s: 1.0,
        on_s: 2.0,
        off_s: 2.0,
    };
    let (sim, mut state) = sc.build()?;
    let steps = (seconds / sim.plant_dt_s()).round() as u64;
    let mut rec = Recorder::new(sim.plant_dt_s(), 10.0, 16);
    sim.run_steps(&mut state, steps, &mut rec);
    let m = rec.metrics();
    if !m.stable {
        anyhow::bail!("the {preset} power run diverged");
    }
    let controller = match &sc.controller {
        sim_core::scenario::ControllerSection::Synthesis(spec) => match &spec.shipped {
            Some(name) => format!(
                "{:?} design (shipped `{name}` if it stabilises the plant, else live)",
                spec.method
            ),
            None => format!("{:?} design on the plant", spec.method),
        },
        sim_core::scenario::ControllerSection::VelocityFeedback(_) => {
            "built-in velocity feedback".to_owned()
        }
    };
    Ok((m.mean_power_w, controller))
}

/// Runs `bladesim reproduce`.
pub fn run(args: &Args) -> anyhow::Result<Report> {
    let mut rows = Vec::new();

    // Table 2.1 (equivalent beam, calibrated parameter set of MODEL-NOTES 1).
    let hollow = frequencies_hz(BladeConfig::Hollow)?;
    let filled = frequencies_hz(BladeConfig::MrFilled)?;
    for (k, (h, f)) in TABLE_2_1_HZ.iter().enumerate() {
        let note = "equivalent beam (blade::beam_model), calibrated parameter set";
        rows.push(row(
            "2.1",
            format!("mode {} hollow, experiment", k + 1),
            "Hz",
            *h,
            hollow.get(k).copied(),
            note,
        ));
        rows.push(row(
            "2.1",
            format!("mode {} MR filled, experiment", k + 1),
            "Hz",
            *f,
            filled.get(k).copied(),
            note,
        ));
    }

    // Table 3.1 (quasi-static magnet force at the 1 mm gap).
    let magnet = ElectromagnetParams::default();
    for (i, load_cell, em) in sim_core::actuator::TABLE_3_1 {
        rows.push(row(
            "3.1",
            format!("electromagnet force at {i} A, 1 mm"),
            "N",
            em,
            Some(magnet.force_n(i, 1e-3) / magnet.transmission(i)),
            "k i^2 / g^2 with the engine's k (actuator::Electromagnet fit), saturation at 64 N",
        ));
        rows.push(row(
            "3.1",
            format!("force at MR patch side at {i} A, 1 mm"),
            "N",
            load_cell,
            Some(magnet.force_n(i, 1e-3)),
            "with the Table 3.1 transmission fit (actuator::Transmission)",
        ));
    }

    // Tables 5.1, 5.3, 5.5 and the switching-LQG reductions (closed-loop gain reduction).
    let not_yet = "not available yet: needs the thesis's controller from control::synthesis \
                   and the closed-loop frequency response (not wired into sim yet)";
    for (table, what, m1, m2) in [
        ("5.1/5.3", "MR patch, mixed H2/Hinf", 36.15, 9.67),
        ("5.3", "PZT patch, mixed H2/Hinf", 29.82, 14.19),
        ("5.5", "MR filled, mixed H2/Hinf", 15.83, 13.07),
        ("5.6", "MR filled, switching LQG", 18.53, 9.36),
    ] {
        rows.push(row(
            table,
            format!("{what}: gain reduction mode 1"),
            "dB",
            m1,
            None,
            not_yet,
        ));
        rows.push(row(
            table,
            format!("{what}: gain reduction mode 2"),
            "dB",
            m2,
            None,
            not_yet,
        ));
    }

    // Table 5.4: mean power over a repeated-control run.
    let (p_mr, c_mr) = power_run("mr-patch-h2hinf", args.power_run_s)?;
    let (p_pzt, c_pzt) = power_run("pzt-patch-h2hinf", args.power_run_s)?;
    let secs = args.power_run_s;
    rows.push(row(
        "5.4",
        "MR patch total power".into(),
        "W",
        6.31,
        Some(p_mr),
        &format!("mean I^2 R over a {secs} s repeated run (2 s on/2 s off, assumed); {c_mr}"),
    ));
    rows.push(row(
        "5.4",
        "PZT patch total power".into(),
        "W",
        2.26,
        Some(p_pzt),
        &format!("mean pi f C V^2 (5.10, f = mode 1) over a {secs} s repeated run; {c_pzt}"),
    ));

    let mut text = String::from(
        "| Table | Quantity | Thesis | Ours | Difference | Note |\n|---|---|---|---|---|---|\n",
    );
    for r in &rows {
        let ours = r
            .ours
            .map_or("not available".to_owned(), |v| format!("{v:.4} {}", r.unit));
        let diff = match (r.difference, r.difference_percent) {
            (Some(d), Some(p)) => format!("{d:+.4} ({p:+.1} %)"),
            _ => "-".to_owned(),
        };
        text.push_str(&format!(
            "| {} | {} | {} {} | {} | {} | {} |\n",
            r.table, r.quantity, r.thesis, r.unit, ours, diff, r.note
        ));
    }
    let v = json!({ "rows": rows });
    Ok(Report { json: v, text })
}
