//! A scenario over several seeds of its random load: each metric's mean over the seeds with a
//! 95 % confidence interval (Student's t), so a result of the stalled-flow load comes with its
//! spread (docs/model.md §7, "Statistics over seeds").

use serde::Serialize;
use statrs::distribution::{ContinuousCDF, StudentsT};

use super::{Recording, Scenario, ScenarioError};
use crate::sim::Metrics;

/// Seeds of a default multi-seed run (`simulate --seeds`, `reproduce`): 5, the fewest the
/// statistics of docs/model.md §7 allow.
pub const DEFAULT_SEEDS: usize = 5;
/// Most seeds one call runs.
pub const MAX_SEEDS: usize = 1000;

/// The mean of values over seeds with its 95 % confidence interval.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Interval {
    /// Mean over the seeds.
    pub mean: f64,
    /// `mean -+ t(0.975, n - 1) s / sqrt(n)` (`s` the sample standard deviation); `None` for one
    /// seed.
    pub ci95: Option<[f64; 2]>,
    /// Smallest value over the seeds.
    pub min: f64,
    /// Largest value over the seeds.
    pub max: f64,
}

/// The mean and 95 % interval of `values` (one per seed); `None` if empty or not all finite.
pub fn interval_95(values: &[f64]) -> Option<Interval> {
    if values.is_empty() || values.iter().any(|v| !v.is_finite()) {
        return None;
    }
    let n = values.len() as f64;
    let mean = values.iter().sum::<f64>() / n;
    let ci95 = if values.len() > 1 {
        let var = values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1.0);
        // n - 1 >= 1 degrees of freedom, location 0, scale 1: always a valid distribution.
        let t = StudentsT::new(0.0, 1.0, n - 1.0)
            .map(|d| d.inverse_cdf(0.975))
            .ok()?;
        let half = t * (var / n).sqrt();
        Some([mean - half, mean + half])
    } else {
        None
    };
    Some(Interval {
        mean,
        ci95,
        min: values.iter().copied().fold(f64::INFINITY, f64::min),
        max: values.iter().copied().fold(f64::NEG_INFINITY, f64::max),
    })
}

/// A scenario run once per seed.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SeedRuns {
    /// The seeds, in order.
    pub seeds: Vec<u64>,
    /// Each seed's metrics, in the order of `seeds`.
    pub runs: Vec<Metrics>,
    /// Tip RMS reduction, controlled vs uncontrolled twin, dB.
    pub reduction_db: Interval,
    /// Uncontrolled tip RMS about the mean, m.
    pub rms_uncontrolled_m: Interval,
    /// Controlled tip RMS about the mean, m.
    pub rms_controlled_m: Interval,
    /// Mean actuator power over the run, W.
    pub mean_power_w: Interval,
    /// Whether every seed's run was stable.
    pub all_stable: bool,
}

/// The `n` consecutive seeds from `first`: `first, first + 1, ...`.
pub fn consecutive_seeds(first: u64, n: usize) -> Vec<u64> {
    (0..n as u64).map(|k| first.wrapping_add(k)).collect()
}

/// Runs `sc` once for each of `seeds` (everything else unchanged; natively on parallel
/// threads) and gathers the statistics.
pub fn run_seeds(sc: &Scenario, seeds: &[u64]) -> Result<SeedRuns, ScenarioError> {
    if seeds.is_empty() || seeds.len() > MAX_SEEDS {
        return Err(ScenarioError::Invalid(format!(
            "seeds: {} given, 1 to {MAX_SEEDS} allowed",
            seeds.len()
        )));
    }
    let one = |seed: u64| -> Result<Metrics, ScenarioError> {
        let mut s = sc.clone();
        s.seed = seed;
        Ok(s.run(Recording::MetricsOnly)?.recorder.metrics())
    };
    let runs = map_parallel(seeds, one)?;
    let of = |f: fn(&Metrics) -> f64| {
        let v: Vec<f64> = runs.iter().map(f).collect();
        interval_95(&v).ok_or_else(|| {
            ScenarioError::Invalid("a seed's run gave a non-finite metric".to_owned())
        })
    };
    Ok(SeedRuns {
        seeds: seeds.to_vec(),
        reduction_db: of(|m| m.reduction_db)?,
        rms_uncontrolled_m: of(|m| m.rms_uncontrolled_m)?,
        rms_controlled_m: of(|m| m.rms_controlled_m)?,
        mean_power_w: of(|m| m.mean_power_w)?,
        all_stable: runs.iter().all(|m| m.stable),
        runs,
    })
}

/// `f` over `items` in order, on up to as many threads as the machine has cores (one thread
/// on wasm32, which has none); the first error wins.
pub fn map_parallel<T: Sync + Copy, R: Send, E: Send>(
    items: &[T],
    f: impl Fn(T) -> Result<R, E> + Sync,
) -> Result<Vec<R>, E> {
    #[cfg(not(target_arch = "wasm32"))]
    {
        let threads = std::thread::available_parallelism()
            .map_or(1, |n| n.get())
            .min(items.len())
            .max(1);
        if threads > 1 {
            let chunk = items.len().div_ceil(threads);
            let f = &f;
            let parts: Vec<Result<Vec<R>, E>> = std::thread::scope(|s| {
                let handles: Vec<_> = items
                    .chunks(chunk)
                    .map(|c| s.spawn(move || c.iter().map(|&x| f(x)).collect()))
                    .collect();
                handles
                    .into_iter()
                    .map(|h| h.join().unwrap_or_else(|p| std::panic::resume_unwind(p)))
                    .collect()
            });
            let mut out = Vec::with_capacity(items.len());
            for p in parts {
                out.extend(p?);
            }
            return Ok(out);
        }
    }
    items.iter().map(|&x| f(x)).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn interval_matches_the_t_table() {
        // n = 5: t(0.975, 4) = 2.776 (any t table); values 1..5: mean 3, s = sqrt(2.5).
        let i = interval_95(&[1.0, 2.0, 3.0, 4.0, 5.0]).expect("finite");
        let half = 2.776_445 * (2.5_f64 / 5.0).sqrt();
        assert!((i.mean - 3.0).abs() < 1e-12);
        let [lo, hi] = i.ci95.expect("five seeds");
        assert!((lo - (3.0 - half)).abs() < 1e-5, "{lo}");
        assert!((hi - (3.0 + half)).abs() < 1e-5, "{hi}");
        assert_eq!((i.min, i.max), (1.0, 5.0));
        assert_eq!(interval_95(&[2.0]).and_then(|i| i.ci95), None);
        assert!(interval_95(&[]).is_none());
        assert!(interval_95(&[1.0, f64::NAN]).is_none());
    }

    #[test]
    fn parallel_map_keeps_the_order_and_the_first_error() {
        let v: Vec<u64> = (0..37).collect();
        let out: Result<Vec<u64>, ()> = map_parallel(&v, |x| Ok(x * x));
        assert_eq!(out, Ok(v.iter().map(|x| x * x).collect()));
        let err: Result<Vec<u64>, u64> = map_parallel(&v, |x| if x >= 20 { Err(x) } else { Ok(x) });
        assert_eq!(err, Err(20));
    }
}
