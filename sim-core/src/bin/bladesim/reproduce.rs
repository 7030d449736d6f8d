//! `bladesim reproduce`: every table of the thesis next to our values and the difference.
//!
//! - Tables 2.1, 3.1: the blade model and the magnet law.
//! - Tables 5.1, 5.3, 5.5 and the switching-LQG reductions (section 5.6.6): each thesis design
//!   is its preset's controller as a run gets it from the design service
//!   (`sim_core::scenario::design::design`: the shipped design when it passes the checks on
//!   the preset's plant, else synthesised; `--live` always synthesises; the four run in
//!   parallel threads), and its closed-loop gain reduction at modes 1 and 2 on the full-order
//!   plant is compared; the smallest reduction at modes 3 and up (the thesis: no spillover) is
//!   listed too. The switching LQG's rows are measured on the running nonlinear loop
//!   (`sim_core::scenario::measure`, seeds and spread in the note), its linear prediction in
//!   the note.
//! - How the Design-1 rows move with the sensor position (0.6 and 0.8 m besides the presets'
//!   0.7 m; the thesis gives none): designed now for each position.
//! - Table 5.4: mean power of repeated-control runs of the `-repeated` presets, and the
//!   thesis's numbers read every way its text allows (`sim_core::power`'s readings) with the
//!   current or voltage each needs against the driver.
//! - The load's consequences (docs/model.md §3): uncontrolled tip RMS and the smallest gap,
//!   5 seeds of 60 s at 17.2 and 19 deg.
//!
//! A row whose value cannot be computed (a design that fails) says "not available" and why.

use std::time::Instant;

use serde::Serialize;
use serde_json::json;
use sim_core::actuator::{Electromagnet, table_3_1_comparison};
use sim_core::blade::{self, BladeConfig, BladeSpec, ParamSet};
use sim_core::plant::ActuatorModel;
use sim_core::power::{self, PowerReading};
use sim_core::scenario::design::{DesignSource, design};
use sim_core::scenario::measure::{MeasuredReduction, measured_reduction_of};
use sim_core::scenario::presets::{THESIS_REDUCTIONS, ThesisReduction, power_run_scenario};
use sim_core::scenario::seeds::{DEFAULT_SEEDS, consecutive_seeds, map_parallel, run_seeds};
use sim_core::scenario::{ActuatorSection, Recording, Scenario, StructuralModel};
use sim_core::sim::Schedule;
use sim_core::synthesis::DesignMethod;

use crate::Report;

/// Arguments of `bladesim reproduce`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Length of the repeated-control run of Table 5.4, s (thesis: 30 s).
    #[arg(long, default_value_t = 30.0)]
    pub power_run_s: f64,
    /// Design every controller now (`design_controller`) instead of re-evaluating the presets'
    /// shipped designs on their plants.
    #[arg(long)]
    pub live: bool,
    /// Also write the thesis's figures that the model makes into DIR: a PNG and a CSV each
    /// and `index.md` (ours next to what the thesis shows; the figures not made and why).
    #[arg(long, value_name = "DIR")]
    pub figures: Option<std::path::PathBuf>,
}

/// The other sensor positions the Design-1 tables are shown at, m (presets: 0.7 m).
const SENSOR_POSITIONS_M: [f64; 2] = [0.6, 0.8];
/// The table label of those rows.
const SENSOR_TABLE: &str = "5.1-5.5 sensor";
/// The table label of the rows on the lumped model.
const LUMPED_TABLE: &str = "5.1-5.5 lumped";
/// Elements of the lumped model (the thesis's 7, Table 2.1).
const LUMPED_ELEMENTS: usize = 7;

/// Elements of the lumped rows for `preset`: the thesis's 7, or for the PZT patch (10 to
/// 60 mm, inside the first 114 mm element of 7) the fewest that carry its moment pair, 14.
fn lumped_elements(preset: &str) -> usize {
    if preset.starts_with("pzt") {
        14
    } else {
        LUMPED_ELEMENTS
    }
}

/// Table 2.1, the lumped model of the MR-filled equivalent beam (thesis column), Hz.
const TABLE_2_1_LUMPED_HZ: [f64; 5] = [7.44, 44.37, 125.17, 239.90, 376.94];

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
    let difference_percent = ours
        .filter(|_| thesis != 0.0)
        .map(|o| 100.0 * (o - thesis) / thesis);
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

/// One thesis design made on its preset's plant.
#[derive(Debug, Clone, Serialize)]
struct DesignResult {
    preset: &'static str,
    method: String,
    design: u8,
    /// "live" or "shipped `<name>`".
    source: String,
    closed_loop_stable: bool,
    mode_freqs_hz: Vec<f64>,
    gain_reduction_db: Vec<f64>,
    /// Achieved closed-loop norms (live designs only).
    achieved_hinf: Option<f64>,
    achieved_h2: Option<f64>,
    /// Time to design (live) or to check and evaluate (shipped), ms.
    solve_ms: f64,
    /// The small-gain certificate max |Delta_m T| (below 1: robust against the neglected
    /// modes; `synthesis::small_gain_margin`).
    small_gain_margin: f64,
    /// The switching LQG's reduction at modes 1 and 2 measured on the running nonlinear loop
    /// (`scenario::measure`), with its seeds and spread; `None` for the linear designs.
    measured: Option<MeasuredReduction>,
}

/// What a design row changes of its preset.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Variant {
    /// The preset as it is.
    Nominal,
    /// The sensor moved to this position, m (designed for it).
    Sensor(f64),
    /// The lumped model with this many elements instead of the beam (designed on it).
    Lumped(usize),
}

/// The preset's controller as a run gets it (with `live`: synthesised now), with the
/// `variant`'s change (then designed for it).
fn design_of(preset: &'static str, live: bool, variant: Variant) -> Result<DesignResult, String> {
    let t0 = Instant::now();
    let mut sc = Scenario::preset(preset).map_err(|e| e.to_string())?;
    if live {
        sc.controller.shipped = None;
    }
    match variant {
        Variant::Nominal => {}
        Variant::Sensor(x) => sc = sc.with_sensor_position_m(x).map_err(|e| e.to_string())?,
        Variant::Lumped(n) => {
            sc.blade.model = StructuralModel::Lumped;
            sc.blade.elements = n;
            sc.controller.shipped = None;
        }
    }
    let d = design(&sc)
        .map_err(|e| e.to_string())?
        .ok_or_else(|| format!("preset `{preset}` has no controller"))?;
    let live_design = d.source == DesignSource::Live;
    let measured = measured_reduction_of(&sc, &d).map_err(|e| e.to_string())?;
    let small_gain_margin = d.small_gain_margin().map_err(|e| e.to_string())?;
    Ok(DesignResult {
        preset,
        method: d.method.id().to_owned(),
        design: d.design,
        source: match &d.source {
            DesignSource::Shipped(n) => format!("shipped `{n}`"),
            DesignSource::Live => "live".to_owned(),
        },
        closed_loop_stable: true,
        mode_freqs_hz: d.mode_freqs_hz.clone(),
        gain_reduction_db: d.gain_reduction_db.clone(),
        achieved_hinf: live_design
            .then_some(d.achieved_hinf)
            .filter(|v| v.is_finite()),
        achieved_h2: live_design
            .then_some(d.achieved_h2)
            .filter(|v| v.is_finite()),
        solve_ms: if live_design {
            d.solve_ms
        } else {
            t0.elapsed().as_secs_f64() * 1e3
        },
        small_gain_margin,
        measured,
    })
}

/// Each `(preset, live, variant)` design of [`design_of`], on as many threads as the machine
/// has cores (`scenario::seeds::map_parallel`): one thread per design oversubscribed the two
/// cores here with the solvers' own threads (the six sensor designs took 53 s instead of 6 s).
fn designs_in_parallel(
    jobs: &[(&'static str, bool, Variant)],
) -> Vec<Result<DesignResult, String>> {
    let one = |(preset, live, variant): (&'static str, bool, Variant)| {
        Ok::<_, std::convert::Infallible>(design_of(preset, live, variant))
    };
    map_parallel(jobs, one).unwrap_or_else(|never| match never {})
}

/// Spillover: the most negative reduction (a gain increase) at modes 3 and up, dB (infinite
/// without such modes).
fn smallest_above_mode_2(reduction_db: &[f64]) -> f64 {
    reduction_db
        .iter()
        .skip(2)
        .fold(f64::INFINITY, |a, &b| a.min(b))
}

/// A repeated-control run of Table 5.4.
struct PowerRun {
    /// Mean power as the engine's meter records it (docs/model.md §8), W.
    mean_w: f64,
    /// Every reading of the thesis's number (`power::mr_power_readings`,
    /// `power::pzt_power_readings`).
    readings: Vec<PowerReading>,
    /// Which controller ran.
    controller: String,
}

/// The repeated-control preset of `preset` (`-repeated`: 2 s on, 2 s off, assumed) run for
/// `seconds` from its first switch-on with its own controller section, and Table 5.4's
/// readings of it.
fn power_run(
    preset: &str,
    seconds: f64,
    thesis_w: f64,
    bias_a: Option<f64>,
) -> anyhow::Result<PowerRun> {
    let mut sc = power_run_scenario(preset, seconds)?;
    if let (Some(b), ActuatorSection::Electromagnet { bias_current_a, .. }) =
        (bias_a, &mut sc.actuator)
    {
        *bias_current_a = b;
    }
    let run = sc.run(Recording::Full)?;
    let m = run.recorder.metrics();
    if !m.stable {
        anyhow::bail!("the {preset} power run is not stable: {}", m.outcome());
    }
    let samples = || run.recorder.samples();
    let readings = match &run.sim.config().actuator {
        ActuatorModel::Magnet(d) => {
            let i: Vec<f64> = samples().map(|o| o.coil_current_a).collect();
            power::mr_power_readings(
                &i,
                d.bias_current_a,
                d.coil.resistance_ohm,
                seconds,
                d.coil.max_current_a,
                thesis_w,
            )
        }
        ActuatorModel::Pzt(z) => {
            let v: Vec<f64> = samples().map(|o| o.voltage_v).collect();
            power::pzt_power_readings(
                &v,
                z.offset_voltage_v,
                z.capacitance_f,
                run.sim.pzt_power_freq_hz(),
                seconds,
                [z.min_voltage_v, z.max_voltage_v],
                thesis_w,
            )
        }
        ActuatorModel::None => Vec::new(),
    };
    let spec = &sc.controller;
    let controller = match &spec.shipped {
        Some(name) => format!(
            "{} design {} (shipped `{name}` if it passes the checks on the plant, else live)",
            spec.method.id(),
            spec.design
        ),
        None => format!("{} design {} on the plant", spec.method.id(), spec.design),
    };
    Ok(PowerRun {
        mean_w: m.mean_power_w,
        readings,
        controller,
    })
}

/// Table 5.4 under every reading the thesis allows: ours, what the thesis's number needs, and
/// whether the driver can give it.
fn readings_text(readings: &[(&str, Vec<PowerReading>)], secs: f64) -> String {
    let mut t = format!(
        "\nTable 5.4 read every way the thesis allows ({secs} s repeated runs): ours, and the RMS \
         the thesis's number needs against the driver's limit\n\n\
         | Actuator | Reading | Thesis | Ours | Needs RMS | Ours RMS | Driver max RMS | Verdict |\n\
         |---|---|---|---|---|---|---|---|\n"
    );
    for (label, rs) in readings {
        let unit = if label.starts_with("MR") { "A" } else { "V" };
        for r in rs {
            let verdict = match (r.reproduces, r.reachable()) {
                (true, _) => "reproduces (within 10 %)",
                (false, true) => "does not reproduce; reachable",
                (false, false) => "cannot: beyond the driver",
            };
            t.push_str(&format!(
                "| {label} | {} | {} {u} | {:.4} {u} | {:.3} {unit} | {:.3} {unit} | {:.1} {unit} | {verdict} |\n",
                r.reading,
                r.thesis,
                r.ours,
                r.needs_rms,
                r.ours_rms,
                r.driver_max_rms,
                u = r.unit,
            ));
        }
    }
    t
}

/// The load's consequences (docs/model.md §3): each actuated blade uncontrolled (the magnet
/// at its bias) at the thesis's two angles, over [`DEFAULT_SEEDS`] seeds of its preset's
/// 60 s run: tip RMS with its 95 % interval and the smallest gap to the magnet.
fn load_consequences() -> anyhow::Result<(String, serde_json::Value)> {
    let mut t = format!(
        "\nThe stalled-flow load (docs/model.md §3): uncontrolled blades, 10 m/s, {DEFAULT_SEEDS} \
         seeds of 60 s (metrics after 9 s)\n\n\
         | Blade | AoA | Tip RMS (mm, 95 % interval) | Smallest gap (mm, of 1 mm) | Gap used |\n\
         |---|---|---|---|---|\n"
    );
    let mut rows = Vec::new();
    for preset in ["mr-patch-h2hinf", "pzt-patch-h2hinf", "mr-filled-h2hinf"] {
        for aoa_deg in [17.2, 19.0] {
            let mut sc = Scenario::preset(preset)?;
            sc.load.aoa_deg = aoa_deg;
            sc.schedule = Schedule::Off;
            let r = run_seeds(&sc, &consecutive_seeds(sc.seed, DEFAULT_SEEDS))?;
            let min_gap_m = r
                .runs
                .iter()
                .map(|m| m.min_gap_m)
                .fold(f64::INFINITY, f64::min);
            let ci = r.rms_uncontrolled_m.ci95.unwrap_or([f64::NAN; 2]);
            let nominal_gap_m = sc.build()?.0.nominal_gap_m();
            let magnet = nominal_gap_m.is_some();
            let w0 = nominal_gap_m.unwrap_or(1.0);
            t.push_str(&format!(
                "| {preset} | {aoa_deg} deg | {:.3} ({:.3} to {:.3}) | {} | {} |\n",
                r.rms_uncontrolled_m.mean * 1e3,
                ci[0] * 1e3,
                ci[1] * 1e3,
                if magnet {
                    format!("{:.3}", min_gap_m * 1e3)
                } else {
                    "no magnet".into()
                },
                if magnet {
                    format!("{:.0} %", 100.0 * (1.0 - min_gap_m / w0))
                } else {
                    "-".into()
                },
            ));
            rows.push(json!({
                "preset": preset,
                "aoa_deg": aoa_deg,
                "seeds": r.seeds,
                "rms_uncontrolled_m": r.rms_uncontrolled_m,
                "min_gap_m": magnet.then_some(min_gap_m),
            }));
        }
    }
    Ok((t, json!(rows)))
}

/// The mode-1 and mode-2 rows of `t`'s design `d` under a variant of its preset: `label`
/// names the variant in the quantity, `note` says how the design was made.
fn variant_rows(
    rows: &mut Vec<Row>,
    table: &'static str,
    t: &ThesisReduction,
    label: &str,
    d: &Result<DesignResult, String>,
    note: impl Fn(&DesignResult) -> String,
) {
    for (k, thesis) in t.reduction_db.into_iter().enumerate() {
        let (ours, note) = match d {
            Ok(d) => (d.gain_reduction_db.get(k).copied(), note(d)),
            Err(e) => (None, format!("not available: the design failed: {e}")),
        };
        rows.push(row(
            table,
            format!(
                "{} ({}), {label}: gain reduction mode {}",
                t.what,
                t.table,
                k + 1
            ),
            "dB",
            thesis,
            ours,
            &note,
        ));
    }
}

/// Runs `bladesim reproduce`.
pub fn run(args: &Args) -> anyhow::Result<Report> {
    // The arguments and the output folder first: a bad one is refused before minutes of work.
    sim_core::validate::check_range("--power-run-s", args.power_run_s, 0.01, 3600.0, "s")?;
    if let Some(dir) = &args.figures {
        crate::figures::check_writable(dir)?;
    }
    let mut rows = Vec::new();

    // Table 2.1 (equivalent beam, calibrated parameter set of docs/model.md §1).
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

    // Table 2.1's lumped column: our lumped model of the MR-filled equivalent beam, 7 elements.
    let spec = BladeSpec::new(BladeConfig::MrFilled, ParamSet::Calibrated);
    let lumped =
        blade::lumped_model(&spec, LUMPED_ELEMENTS, blade::FULL_ORDER_MAX_FREQ_HZ)?.freq_hz();
    for (k, thesis) in TABLE_2_1_LUMPED_HZ.iter().enumerate() {
        rows.push(row(
            "2.1",
            format!("mode {} MR filled, lumped model", k + 1),
            "Hz",
            *thesis,
            lumped.get(k).copied(),
            "lumped model (blade::lumped_model), 7 elements, correct clamp spring 2 EI/dL, \
             calibrated parameter set; the thesis's column is not reproducible from its printed \
             matrices (docs/model.md §10)",
        ));
    }

    // Table 3.1 (quasi-static magnet force at the 1 mm gap), the force law the engine steps.
    for r in table_3_1_comparison(&Electromagnet::patch()) {
        let i = r.current_a;
        rows.push(row(
            "3.1",
            format!("electromagnet force at {i} A, 1 mm"),
            "N",
            r.thesis_electromagnet_n,
            Some(r.model_electromagnet_n),
            "k i^2 / g^2 (actuator::Electromagnet, k fitted to this column), bag expansion and saturation included",
        ));
        rows.push(row(
            "3.1",
            format!("force at MR patch side at {i} A, 1 mm"),
            "N",
            r.thesis_transmitted_n,
            Some(r.model_transmitted_n),
            "with the Table 3.1 transmission fit (actuator::Transmission)",
        ));
    }

    // Tables 5.1, 5.3, 5.5 and the switching-LQG reductions (closed-loop gain reduction), each
    // design made once, the four in parallel.
    let t_designs = Instant::now();
    let jobs: Vec<_> = THESIS_REDUCTIONS
        .iter()
        .map(|t| (t.preset, args.live, Variant::Nominal))
        .collect();
    let designs = designs_in_parallel(&jobs);
    let designs_s = t_designs.elapsed().as_secs_f64();
    for (t, d) in THESIS_REDUCTIONS.iter().zip(&designs) {
        let (table, what, preset) = (t.table, t.what, t.preset);
        let [m1, m2] = t.reduction_db;
        match d {
            Ok(d) => {
                let note = format!(
                    "{} design {} ({}) on the {preset} preset's plant, peak |sensor / load| (the \
                     plant's output, the displacement at the sensor) open vs closed loop on the full-order plant ({} modes){}",
                    d.method,
                    d.design,
                    if d.source == "live" {
                        "designed now"
                    } else {
                        d.source.as_str()
                    },
                    d.mode_freqs_hz.len(),
                    if d.closed_loop_stable {
                        ""
                    } else {
                        "; UNSTABLE on the full-order plant"
                    }
                );
                for (k, thesis) in [m1, m2].into_iter().enumerate() {
                    let linear = d.gain_reduction_db.get(k).copied();
                    // The switching LQG is nonlinear: its row is the measurement of the
                    // running loop, the linear prediction in the note.
                    let (ours, note) = match &d.measured {
                        Some(m) => (
                            m.reduction_db.get(k).copied(),
                            format!(
                                "measured on the running switching loop: H1 of tip over load, \
                                 controlled vs uncontrolled twin, {} s per seed, seeds {:?}, \
                                 95 % interval {:.2} to {:.2} dB, range {:.2} to {:.2} dB; the \
                                 linear LQG predicts {:.2} dB; {note}",
                                m.seconds,
                                m.seeds,
                                m.ci95_db.get(k).map_or(f64::NAN, |r| r[0]),
                                m.ci95_db.get(k).map_or(f64::NAN, |r| r[1]),
                                m.range_db.get(k).map_or(f64::NAN, |r| r[0]),
                                m.range_db.get(k).map_or(f64::NAN, |r| r[1]),
                                linear.unwrap_or(f64::NAN),
                            ),
                        ),
                        None => (linear, note.clone()),
                    };
                    rows.push(row(
                        table,
                        format!("{what}: gain reduction mode {}", k + 1),
                        "dB",
                        thesis,
                        ours,
                        &note,
                    ));
                }
                let spill = smallest_above_mode_2(&d.gain_reduction_db);
                rows.push(row(
                    table,
                    format!("{what}: smallest gain reduction at modes 3 and up"),
                    "dB",
                    0.0,
                    spill.is_finite().then_some(spill),
                    "thesis: modes 3 and up are not changed (no spillover); negative = amplified",
                ));
            }
            Err(e) => {
                for k in 1..=2 {
                    rows.push(row(
                        table,
                        format!("{what}: gain reduction mode {k}"),
                        "dB",
                        if k == 1 { m1 } else { m2 },
                        None,
                        &format!("not available: the {preset} design failed: {e}"),
                    ));
                }
            }
        }
    }

    // How Tables 5.1, 5.3, 5.5 move with the sensor (the thesis gives no position; presets
    // 0.7 m): Design-1 made now for each other position, in parallel.
    let mixed: Vec<_> = THESIS_REDUCTIONS
        .iter()
        .filter(|t| t.method == DesignMethod::Mixed)
        .collect();
    let jobs: Vec<_> = mixed
        .iter()
        .flat_map(|t| SENSOR_POSITIONS_M.map(|x| (t.preset, true, Variant::Sensor(x))))
        .collect();
    let moved = designs_in_parallel(&jobs);
    for (t, per_position) in mixed.iter().zip(moved.chunks(SENSOR_POSITIONS_M.len())) {
        for (&x, d) in SENSOR_POSITIONS_M.iter().zip(per_position) {
            variant_rows(
                &mut rows,
                SENSOR_TABLE,
                t,
                &format!("sensor at {x} m"),
                d,
                |d| {
                    format!(
                        "Design-1 with the preset's weights designed now for a sensor at {x} m (the \
                     thesis gives no position; the preset's 0.7 m is in the rows above); \
                     smallest reduction at modes 3 and up {:.2} dB",
                        smallest_above_mode_2(&d.gain_reduction_db)
                    )
                },
            );
        }
    }

    // Tables 5.1, 5.3, 5.5 on the lumped model (section 2.2; the thesis designed the MR patch
    // on it, section 4.5): Design-1 with the preset's weights designed on it, in parallel.
    let jobs: Vec<_> = mixed
        .iter()
        .map(|t| (t.preset, true, Variant::Lumped(lumped_elements(t.preset))))
        .collect();
    let lumped = designs_in_parallel(&jobs);
    for (t, d) in mixed.iter().zip(&lumped) {
        let n = lumped_elements(t.preset);
        variant_rows(&mut rows, LUMPED_TABLE, t, "lumped model", d, |d| {
            format!(
                "Design-1 with the preset's weights designed now on the lumped model with {n} \
                 elements (blade.model = lumped){}; its modes {} Hz; smallest reduction at \
                 modes 3 and up {:.2} dB",
                if n == LUMPED_ELEMENTS {
                    ""
                } else {
                    ", the fewest that put a node under the 50 mm PZT patch"
                },
                d.mode_freqs_hz
                    .iter()
                    .take(3)
                    .map(|f| format!("{f:.2}"))
                    .collect::<Vec<_>>()
                    .join(", "),
                smallest_above_mode_2(&d.gain_reduction_db)
            )
        });
    }

    // Table 5.4: mean power over a repeated-control run, and every reading of it.
    let secs = args.power_run_s;
    let mut readings = Vec::new();
    for (preset, label, thesis, law) in [
        (
            "mr-patch-h2hinf",
            "MR patch",
            6.31,
            "mean I^2 R (5.9), I = i0 + ic (the thesis's 6.31 W is the I^2 R of 3.0 A RMS, well \
             inside the 0 to 17 A driver: it contradicts only the assumed 2 A bias)",
        ),
        (
            "pzt-patch-h2hinf",
            "PZT patch",
            2.26,
            "mean pi f C V^2 (5.10, f = mode 1, V about the 150 V offset; C = 90 nF and f = \
             mode 1 are assumed, the thesis gives neither, and the verdict depends on both)",
        ),
    ] {
        let run = power_run(preset, secs, thesis, None)?;
        rows.push(row(
            "5.4",
            format!("{label} total power"),
            "W",
            thesis,
            Some(run.mean_w),
            &format!(
                "{law} over a {secs} s repeated run ({preset}-repeated: 2 s on/2 s off, assumed, \
                 from 0 s); {}",
                run.controller
            ),
        ));
        readings.push((label, run.readings));
    }
    // The reading that reproduces the MR patch (docs/model.md §8): 6.31 W is I^2 R of a
    // 3.0 A RMS current, the bias's power at i0 = sqrt(6.31 / 0.7) = 3.0 A.
    let bias_a = (6.31_f64 / 0.7).sqrt();
    let run = power_run("mr-patch-h2hinf", secs, 6.31, Some(bias_a))?;
    rows.push(row(
        "5.4",
        format!("MR patch total power at a {bias_a:.2} A bias"),
        "W",
        6.31,
        Some(run.mean_w),
        &format!(
            "the reading that reproduces Table 5.4: mean I^2 R (5.9) of I = i0 + ic with the \
             bias at sqrt(6.31 W / 0.7 ohm) (the thesis gives no bias; the presets' 2 A is in \
             the row above), {secs} s repeated run; {}",
            run.controller
        ),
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
            (Some(d), None) => format!("{d:+.4}"),
            _ => "-".to_owned(),
        };
        text.push_str(&format!(
            "| {} | {} | {} {} | {} | {} | {} |\n",
            r.table, r.quantity, r.thesis, r.unit, ours, diff, r.note
        ));
    }
    text.push_str(&readings_text(&readings, secs));
    let (load_text, load_json) = load_consequences()?;
    text.push_str(&load_text);
    let designs_json: Vec<serde_json::Value> = designs
        .iter()
        .zip(THESIS_REDUCTIONS)
        .map(|(d, t)| match d {
            Ok(d) => json!(d),
            Err(e) => json!({ "preset": t.preset, "error": e }),
        })
        .collect();
    text.push_str(&format!(
        "\nDesigns {} in {designs_s:.1} s; power runs {secs} s each.\n",
        if args.live {
            "made now (four in parallel)"
        } else {
            "evaluated (shipped where they stabilise the plant, else made now)"
        }
    ));
    let figures_json = match &args.figures {
        Some(dir) => {
            let t0 = Instant::now();
            let figs = sim_core::figures::all_figures();
            let written = crate::figures::write_all(dir, &figs)?;
            text.push_str(&format!(
                "\nFigures: {} of {} written to {} in {:.1} s (index.md lists them)\n",
                written.len(),
                figs.len(),
                dir.display(),
                t0.elapsed().as_secs_f64()
            ));
            json!(written)
        }
        None => serde_json::Value::Null,
    };
    let readings_json: serde_json::Map<String, serde_json::Value> = readings
        .iter()
        .map(|(label, r)| ((*label).to_owned(), json!(r)))
        .collect();
    let v = json!({
        "rows": rows,
        "designs": designs_json,
        "designs_wall_s": designs_s,
        "table_5_4_readings": readings_json,
        "load": load_json,
        "figures": figures_json,
    });
    Ok(Report { json: v, text })
}
