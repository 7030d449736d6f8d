//! The per-mode gain reduction measured on the running simulation, the nonlinear loop as it
//! runs (switching, saturation, contact): H1 estimates of tip displacement over the load
//! force, controlled and uncontrolled twin, under the scenario's own stalled-flow load.

use serde::Serialize;

use super::design::ControllerDesign;
use super::seeds::{interval_95, map_parallel};
use super::{Recording, Scenario, ScenarioError};
use crate::sim::Schedule;
use crate::sim::spectrum::{Psd, transfer_h1};
use crate::synthesis::{DesignMethod, MODE_WINDOW_FRACTION};

/// Simulated time per seed, s: 240 s gives 14 segments of 16.4 s (0.06 Hz bins) at 1 kHz.
pub const MEASURE_SECONDS: f64 = 240.0;
/// Seeds of a measurement (1 to 5: the statistics of docs/model.md §7 take at least five).
pub const MEASURE_SEEDS: [u64; 5] = [1, 2, 3, 4, 5];

/// A measured reduction with its spread over seeds.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MeasuredReduction {
    /// Mean over seeds of each mode's reduction, dB (peak of `|H_twin|` over peak of
    /// `|H_controlled|` within +-15 % of the mode).
    pub reduction_db: Vec<f64>,
    /// 95 % confidence interval of the mean over the seeds, per mode, dB.
    pub ci95_db: Vec<[f64; 2]>,
    /// Smallest and largest value over the seeds, per mode, dB.
    pub range_db: Vec<[f64; 2]>,
    /// The modes measured, Hz.
    pub modes_hz: Vec<f64>,
    /// The seeds.
    pub seeds: Vec<u64>,
    /// Simulated time per seed, s.
    pub seconds: f64,
}

/// The reduction at the mode `f_hz` between two H1 estimates (`density` is `|H|^2`): the peak
/// of the uncontrolled `hu` over the peak of the controlled `hc` within +-15 % of the mode, dB.
pub fn mode_reduction_db(hu: &Psd, hc: &Psd, f_hz: f64) -> f64 {
    let peak = |h: &Psd| {
        h.freq_hz
            .iter()
            .zip(&h.density)
            .filter(|(x, _)| {
                **x >= (1.0 - MODE_WINDOW_FRACTION) * f_hz
                    && **x <= (1.0 + MODE_WINDOW_FRACTION) * f_hz
            })
            .map(|(_, d)| *d)
            .fold(0.0_f64, f64::max)
    };
    10.0 * (peak(hu) / peak(hc).max(f64::MIN_POSITIVE)).log10()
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
    let one = |seed: u64| -> Result<Vec<f64>, ScenarioError> {
        let mut s = sc.clone();
        s.seed = seed;
        s.duration_s = MEASURE_SECONDS;
        s.schedule = Schedule::Continuous { start_s: 1.0 };
        let rate = s.rates.record_hz;
        let rec = s.run(Recording::Full)?.recorder;
        let kept = || rec.samples().filter(|o| o.t_s >= 5.0);
        let load: Vec<f64> = kept().map(|o| o.load_force_n).collect();
        let tip: Vec<f64> = kept().map(|o| o.tip_m).collect();
        let twin: Vec<f64> = kept().map(|o| o.tip_uncontrolled_m).collect();
        let (hc, hu) = (
            transfer_h1(&load, &tip, rate, 16_384),
            transfer_h1(&load, &twin, rate, 16_384),
        );
        Ok(modes_hz
            .iter()
            .map(|&f| mode_reduction_db(&hu, &hc, f))
            .collect())
    };
    let per_seed = map_parallel(&MEASURE_SEEDS, one)?;
    let mut stats = Vec::with_capacity(modes_hz.len());
    for k in 0..modes_hz.len() {
        let v: Vec<f64> = per_seed.iter().map(|r| r[k]).collect();
        stats.push(interval_95(&v).ok_or_else(|| {
            ScenarioError::Invalid(format!(
                "the measured reduction at mode {} is not finite",
                k + 1
            ))
        })?);
    }
    Ok(MeasuredReduction {
        reduction_db: stats.iter().map(|i| i.mean).collect(),
        ci95_db: stats
            .iter()
            .map(|i| i.ci95.unwrap_or([i.mean, i.mean]))
            .collect(),
        range_db: stats.iter().map(|i| [i.min, i.max]).collect(),
        modes_hz: modes_hz.to_vec(),
        seeds: MEASURE_SEEDS.to_vec(),
        seconds: MEASURE_SECONDS,
    })
}
