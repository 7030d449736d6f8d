//! The per-mode gain reduction measured on the running simulation, the nonlinear loop as it
//! runs (switching, saturation, contact): H1 estimates of tip displacement over the load
//! force, controlled and uncontrolled twin, under the scenario's own stalled-flow load.

use serde::Serialize;

use super::design::ControllerDesign;
use super::{Scenario, ScenarioError};
use crate::sim::spectrum::transfer_h1;
use crate::sim::{Recorder, Schedule};
use crate::synthesis::{DesignMethod, MODE_WINDOW_FRACTION};

/// Simulated time per seed, s: 240 s gives 14 segments of 16.4 s (0.06 Hz bins) at 1 kHz.
pub const MEASURE_SECONDS: f64 = 240.0;
/// Seeds of a measurement (1 to 3).
pub const MEASURE_SEEDS: [u64; 3] = [1, 2, 3];

/// A measured reduction with its spread over seeds.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MeasuredReduction {
    /// Mean over seeds of each mode's reduction, dB (peak of `|H_twin|` over peak of
    /// `|H_controlled|` within +-15 % of the mode).
    pub reduction_db: Vec<f64>,
    /// Smallest and largest value over the seeds, per mode, dB.
    pub range_db: Vec<[f64; 2]>,
    /// The modes measured, Hz.
    pub modes_hz: Vec<f64>,
    /// The seeds.
    pub seeds: Vec<u64>,
    /// Simulated time per seed, s.
    pub seconds: f64,
}

/// The measured reduction at modes 1 and 2 of a design whose loop is nonlinear (the switching
/// LQG: positive-current switching, square law), `None` for the linear designs, whose
/// reduction the linear loop gives. What `bladesim design` and `reproduce` report.
pub fn measured_reduction_of(
    sc: &Scenario,
    d: &ControllerDesign,
) -> Result<Option<MeasuredReduction>, ScenarioError> {
    if d.method != DesignMethod::Lqg {
        return Ok(None);
    }
    let modes: Vec<f64> = d.mode_freqs_hz.iter().copied().take(2).collect();
    measured_reduction(sc, &modes).map(Some)
}

/// Measures the reduction of `sc`'s controller at `modes_hz` (control on from 1 s; the first
/// 5 s are left out so the loop has settled).
pub fn measured_reduction(
    sc: &Scenario,
    modes_hz: &[f64],
) -> Result<MeasuredReduction, ScenarioError> {
    let mut per_seed: Vec<Vec<f64>> = Vec::new();
    for &seed in &MEASURE_SEEDS {
        let mut s = sc.clone();
        s.seed = seed;
        s.duration_s = MEASURE_SECONDS;
        s.schedule = Schedule::Continuous { start_s: 1.0 };
        let (sim, mut state) = s.build()?;
        let rate = s.rates.record_hz;
        let steps = (MEASURE_SECONDS / sim.plant_dt_s()).round() as u64;
        let mut rec = Recorder::new(
            sim.plant_dt_s(),
            rate,
            (MEASURE_SECONDS * rate) as usize + 2,
        );
        sim.run_steps(&mut state, steps, &mut rec);
        let kept = || rec.samples().filter(|o| o.t_s >= 5.0);
        let load: Vec<f64> = kept().map(|o| o.load_force_n).collect();
        let tip: Vec<f64> = kept().map(|o| o.tip_m).collect();
        let twin: Vec<f64> = kept().map(|o| o.tip_uncontrolled_m).collect();
        let (hc, hu) = (
            transfer_h1(&load, &tip, rate, 16_384),
            transfer_h1(&load, &twin, rate, 16_384),
        );
        per_seed.push(
            modes_hz
                .iter()
                .map(|&f| {
                    let peak = |h: &crate::sim::spectrum::Psd| {
                        h.freq_hz
                            .iter()
                            .zip(&h.density)
                            .filter(|(x, _)| {
                                **x >= (1.0 - MODE_WINDOW_FRACTION) * f
                                    && **x <= (1.0 + MODE_WINDOW_FRACTION) * f
                            })
                            .map(|(_, d)| *d)
                            .fold(0.0_f64, f64::max)
                    };
                    // density is |H|^2
                    10.0 * (peak(&hu) / peak(&hc).max(f64::MIN_POSITIVE)).log10()
                })
                .collect(),
        );
    }
    let n = per_seed.len() as f64;
    let reduction_db = (0..modes_hz.len())
        .map(|k| per_seed.iter().map(|r| r[k]).sum::<f64>() / n)
        .collect();
    let range_db = (0..modes_hz.len())
        .map(|k| {
            let v = per_seed.iter().map(|r| r[k]);
            [
                v.clone().fold(f64::INFINITY, f64::min),
                v.fold(f64::NEG_INFINITY, f64::max),
            ]
        })
        .collect();
    Ok(MeasuredReduction {
        reduction_db,
        range_db,
        modes_hz: modes_hz.to_vec(),
        seeds: MEASURE_SEEDS.to_vec(),
        seconds: MEASURE_SECONDS,
    })
}
