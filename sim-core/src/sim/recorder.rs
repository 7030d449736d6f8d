//! Recorder: decimated time series and metrics accumulated over every plant step.
//!
//! The vibration metrics (`rms_*`, `reduction_db`) are RMS values about the mean over the
//! metrics window: the vibration an optical sensor shows, which Tables 5.x compare; a static
//! offset (the mean pull of a biased, pull-only magnet, a change of the steady jet load) is
//! reported separately as `mean_*`. Peaks are about zero (the equilibrium),
//! so they show how close the blade comes to the magnet.

use std::collections::VecDeque;
use std::fmt::Write as _;

use serde::{Deserialize, Serialize};

use super::StepOutput;

/// Summary of a run (every plant step counts, not only the recorded ones).
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct Metrics {
    /// RMS about the mean of the twin's tip displacement over the metrics window, m.
    pub rms_uncontrolled_m: f64,
    /// RMS about the mean of the controlled plant's tip displacement over the metrics window, m.
    pub rms_controlled_m: f64,
    /// Mean tip displacement of the twin over the metrics window (static offset), m.
    pub mean_uncontrolled_m: f64,
    /// Mean tip displacement of the controlled plant over the metrics window (static offset), m.
    pub mean_controlled_m: f64,
    /// `20 log10(rms_uncontrolled / rms_controlled)`, dB (0 if either is zero).
    pub reduction_db: f64,
    /// Peak |tip displacement| of the controlled plant over the metrics window, m.
    pub peak_m: f64,
    /// Peak |tip displacement| of the twin over the metrics window, m.
    pub peak_uncontrolled_m: f64,
    /// Mean actuator power over the whole run, W.
    pub mean_power_w: f64,
    /// Actuator energy over the whole run, J.
    pub energy_j: f64,
    /// Largest coil current, A.
    pub max_current_a: f64,
    /// Largest |PZT voltage|, V.
    pub max_voltage_v: f64,
    /// Smallest gap between blade and magnet over the run, m (the nominal gap for a PZT): how
    /// much of the gap the vibration used (docs/model.md §3, the load's target).
    #[serde(default)]
    pub min_gap_m: f64,
    /// The one verdict of the run over its metrics window ([`Verdict`]): diverged, ended on the
    /// magnet, touched it, or stable.
    #[serde(default)]
    pub verdict: Verdict,
    /// `verdict == Stable`: the run neither diverged nor touched the magnet in its metrics
    /// window nor ended on it. A run bouncing on the magnet is never reported stable.
    pub stable: bool,
    /// The run diverged (displacement beyond 0.5 m or not finite) and stopped there.
    pub diverged: bool,
    /// The blade was in contact with the magnet within the last [`ENDS_IN_CONTACT_S`] of the
    /// run (it rests or bounces on it at the end).
    pub ends_in_contact: bool,
    /// Fraction of the metrics window's plant steps in contact with the magnet (0 to 1; 0 for a
    /// PZT).
    pub contact_fraction: f64,
    /// Time in contact with the magnet within the metrics window, s.
    #[serde(default)]
    pub contact_s: f64,
    /// End time of the first plant step of the metrics window in contact with the magnet, s
    /// (`None`: never touched there).
    pub first_contact_s: Option<f64>,
    /// Fraction of the metrics window's plant steps at which the driver sits at a limit (its
    /// command clipped: coil current at 0 A or at the driver's maximum, 17 A; PZT voltage at
    /// -100 V or +400 V), 0 to 1.
    pub saturated_fraction: f64,
    /// Control made the vibration worse: the controlled RMS over the metrics window is more
    /// than [`WORSE_DB`] above the twin's (`reduction_db < -WORSE_DB`).
    #[serde(default)]
    pub control_made_worse: bool,
    /// Plant steps taken.
    pub steps: u64,
    /// Simulated time, s.
    pub duration_s: f64,
    /// Plant steps inside the metrics window.
    pub window_steps: u64,
}

/// A run's outcome over its metrics window, worst first: the one rule behind `stable`,
/// `all_stable`, the page's metrics and its notices.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Verdict {
    /// Displacement beyond 0.5 m or not finite: the run stopped.
    Diverged,
    /// In contact with the magnet within the run's last [`ENDS_IN_CONTACT_S`].
    EndsOnMagnet,
    /// In contact with the magnet somewhere in the metrics window, off it at the end.
    TouchedMagnet,
    /// None of the above.
    #[default]
    Stable,
}

/// The span at the end of a run in which a contact means the run ends on the magnet, s: one
/// period of the lowest mode of every blade (above 6 Hz, Table 2.1), so a blade bouncing on
/// the magnet is caught whichever phase the run stops at.
pub const ENDS_IN_CONTACT_S: f64 = 0.17;

/// How far the controlled RMS may exceed the twin's before control is said to make the
/// vibration worse, dB (assumed: above the spread of a zero-gain loop's estimate over seeds).
pub const WORSE_DB: f64 = 0.5;

impl Verdict {
    /// The verdict of a run from what its recorder saw.
    pub fn of(diverged: bool, ends_in_contact: bool, touched_in_window: bool) -> Self {
        if diverged {
            Self::Diverged
        } else if ends_in_contact {
            Self::EndsOnMagnet
        } else if touched_in_window {
            Self::TouchedMagnet
        } else {
            Self::Stable
        }
    }
}

impl Metrics {
    /// A one-line verdict for people: whether the run diverged, ended on the magnet or touched
    /// it, with the contact and saturation fractions of the metrics window and a word when
    /// control made the vibration worse.
    pub fn outcome(&self) -> String {
        let contact = match self.first_contact_s {
            Some(t) => format!(
                "in contact with the magnet {:.1} % of the metrics window ({:.3} s, first at {t:.4} s)",
                100.0 * self.contact_fraction,
                self.contact_s
            ),
            None => "never in contact with the magnet in the metrics window".to_owned(),
        };
        let head = match self.verdict {
            Verdict::Diverged => "DIVERGED (stopped)",
            Verdict::EndsOnMagnet => "NOT STABLE: the blade ends on the magnet",
            Verdict::TouchedMagnet => "NOT STABLE: the blade touched the magnet",
            Verdict::Stable => "stable",
        };
        let worse = if self.control_made_worse {
            format!("; CONTROL MADE IT WORSE ({:+.1} dB)", self.reduction_db)
        } else {
            String::new()
        };
        format!(
            "{head}; {contact}; driver at a limit {:.1} % of the window{worse}",
            100.0 * self.saturated_fraction
        )
    }
}

/// Statistics over a sliding window of recorded samples ([`Recorder::recent`]).
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct WindowStats {
    /// Length of the window asked for, s.
    pub span_s: f64,
    /// Recorded samples inside it.
    pub samples: usize,
    /// RMS about the mean of the controlled plant's tip displacement, m.
    pub rms_controlled_m: f64,
    /// RMS about the mean of the twin's tip displacement, m.
    pub rms_uncontrolled_m: f64,
    /// Mean actuator power, W.
    pub mean_power_w: f64,
}

/// `20 log10(uncontrolled / controlled)` of two RMS values, dB; 0 until both are positive
/// (before there is motion).
pub fn rms_reduction_db(rms_controlled: f64, rms_uncontrolled: f64) -> f64 {
    if rms_controlled > 0.0 && rms_uncontrolled > 0.0 {
        20.0 * (rms_uncontrolled / rms_controlled).log10()
    } else {
        0.0
    }
}

impl WindowStats {
    /// The window's reduction of the tip RMS by the controller, dB ([`rms_reduction_db`]).
    pub fn reduction_db(&self) -> f64 {
        rms_reduction_db(self.rms_controlled_m, self.rms_uncontrolled_m)
    }
}

/// Decimated time series (the newest `capacity` samples) plus metrics.
#[derive(Debug, Clone)]
pub struct Recorder {
    every: u64,
    /// `count % every`, kept incrementally (no integer division per step).
    phase: u64,
    capacity: usize,
    samples: VecDeque<StepOutput>,
    count: u64,
    dt_s: f64,
    sum_c: f64,
    sum_u: f64,
    sum_sq_c: f64,
    sum_sq_u: f64,
    peak_c: f64,
    peak_u: f64,
    window: u64,
    /// Actuator energy before the first recorded step and at the last one, J (the engine's
    /// power meter is cumulative).
    energy_base_j: Option<f64>,
    energy_last_j: f64,
    max_current_a: f64,
    max_voltage_v: f64,
    min_gap_m: f64,
    stable: bool,
    /// Contact and driver-at-a-limit steps inside the metrics window.
    contact_steps: u64,
    saturated_steps: u64,
    first_contact_s: Option<f64>,
    /// End time of the last step in contact anywhere in the run, s.
    last_contact_s: Option<f64>,
    last_t_s: f64,
}

impl Recorder {
    /// A recorder keeping one sample every `plant_rate / record_rate_hz` plant steps (at least
    /// every step), at most `capacity` samples (the oldest are dropped).
    pub fn new(plant_dt_s: f64, record_rate_hz: f64, capacity: usize) -> Self {
        let every = if record_rate_hz > 0.0 && plant_dt_s > 0.0 {
            ((1.0 / plant_dt_s) / record_rate_hz).round().max(1.0) as u64
        } else {
            1
        };
        Self {
            every,
            phase: 0,
            capacity: capacity.max(1),
            samples: VecDeque::with_capacity(capacity.clamp(1, 1 << 20)),
            count: 0,
            dt_s: plant_dt_s,
            sum_c: 0.0,
            sum_u: 0.0,
            sum_sq_c: 0.0,
            sum_sq_u: 0.0,
            peak_c: 0.0,
            peak_u: 0.0,
            window: 0,
            energy_base_j: None,
            energy_last_j: 0.0,
            max_current_a: 0.0,
            max_voltage_v: 0.0,
            min_gap_m: f64::INFINITY,
            stable: true,
            contact_steps: 0,
            saturated_steps: 0,
            first_contact_s: None,
            last_contact_s: None,
            last_t_s: 0.0,
        }
    }

    /// Records one plant step.
    #[inline]
    pub fn push(&mut self, out: &StepOutput) {
        if self.phase == 0 {
            if self.samples.len() == self.capacity {
                self.samples.pop_front();
            }
            self.samples.push_back(*out);
        }
        self.phase += 1;
        if self.phase == self.every {
            self.phase = 0;
        }
        self.count += 1;
        if out.in_metrics_window {
            self.window += 1;
            self.sum_c += out.tip_m;
            self.sum_u += out.tip_uncontrolled_m;
            self.sum_sq_c += out.tip_m * out.tip_m;
            self.sum_sq_u += out.tip_uncontrolled_m * out.tip_uncontrolled_m;
            self.peak_c = self.peak_c.max(out.tip_m.abs());
            self.peak_u = self.peak_u.max(out.tip_uncontrolled_m.abs());
        }
        if self.energy_base_j.is_none() {
            self.energy_base_j = Some(out.energy_j - out.power_w * self.dt_s);
        }
        self.energy_last_j = out.energy_j;
        self.max_current_a = self.max_current_a.max(out.coil_current_a);
        self.max_voltage_v = self.max_voltage_v.max(out.voltage_v.abs());
        self.min_gap_m = self.min_gap_m.min(out.gap_m);
        if out.in_contact {
            self.last_contact_s = Some(out.t_s);
        }
        if out.in_metrics_window {
            if out.in_contact {
                self.contact_steps += 1;
                self.first_contact_s.get_or_insert(out.t_s);
            }
            self.saturated_steps += u64::from(out.saturated);
        }
        self.last_t_s = out.t_s;
    }

    /// Marks the run as unstable (call when the engine's state says so).
    pub fn mark_unstable(&mut self) {
        self.stable = false;
    }

    /// The recorded (decimated) samples, oldest first.
    pub fn samples(&self) -> impl Iterator<Item = &StepOutput> {
        self.samples.iter()
    }

    /// Number of recorded samples.
    pub fn len(&self) -> usize {
        self.samples.len()
    }

    /// Whether nothing is recorded yet.
    pub fn is_empty(&self) -> bool {
        self.samples.is_empty()
    }

    /// Plant steps between two recorded samples.
    pub fn decimation(&self) -> u64 {
        self.every
    }

    /// A one-line verdict of the run for people ([`Metrics::outcome`]).
    pub fn outcome(&self) -> String {
        self.metrics().outcome()
    }

    /// Metrics over everything pushed so far.
    pub fn metrics(&self) -> Metrics {
        let n = self.window as f64;
        let mean = |s: f64| if self.window > 0 { s / n } else { 0.0 };
        // sqrt(E[x^2] - E[x]^2): the offsets are at most comparable to the vibration here, so
        // the cancellation costs a few digits of 16 at most.
        let rms = |s: f64, sq: f64| {
            if self.window > 0 {
                (sq / n - mean(s) * mean(s)).max(0.0).sqrt()
            } else {
                0.0
            }
        };
        let rc = rms(self.sum_c, self.sum_sq_c);
        let ru = rms(self.sum_u, self.sum_sq_u);
        let reduction_db = rms_reduction_db(rc, ru);
        let duration_s = self.count as f64 * self.dt_s;
        let energy_j = self.energy_last_j - self.energy_base_j.unwrap_or(self.energy_last_j);
        let fraction = |k: u64| {
            if self.window > 0 {
                k as f64 / self.window as f64
            } else {
                0.0
            }
        };
        let diverged = !self.stable;
        let ends_in_contact = self
            .last_contact_s
            .is_some_and(|t| self.last_t_s - t < ENDS_IN_CONTACT_S);
        let verdict = Verdict::of(diverged, ends_in_contact, self.contact_steps > 0);
        Metrics {
            rms_uncontrolled_m: ru,
            rms_controlled_m: rc,
            mean_uncontrolled_m: mean(self.sum_u),
            mean_controlled_m: mean(self.sum_c),
            reduction_db,
            peak_m: self.peak_c,
            peak_uncontrolled_m: self.peak_u,
            mean_power_w: if duration_s > 0.0 {
                energy_j / duration_s
            } else {
                0.0
            },
            energy_j,
            max_current_a: self.max_current_a,
            max_voltage_v: self.max_voltage_v,
            min_gap_m: if self.min_gap_m.is_finite() {
                self.min_gap_m
            } else {
                0.0
            },
            verdict,
            stable: verdict == Verdict::Stable,
            diverged,
            ends_in_contact,
            contact_fraction: fraction(self.contact_steps),
            contact_s: self.contact_steps as f64 * self.dt_s,
            first_contact_s: self.first_contact_s,
            saturated_fraction: fraction(self.saturated_steps),
            control_made_worse: self.window > 0 && reduction_db < -WORSE_DB,
            steps: self.count,
            duration_s,
            window_steps: self.window,
        }
    }

    /// Statistics of the recorded samples of the last `window_s` seconds (a sliding window,
    /// e.g. the app's "last second"): tip RMS about the mean of both plants and the mean
    /// power. Zero when nothing is recorded.
    pub fn recent(&self, window_s: f64) -> WindowStats {
        let Some(last) = self.samples.back() else {
            return WindowStats::default();
        };
        let (mut n, mut sc, mut su, mut qc, mut qu, mut p) = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0);
        for o in self.samples.iter().rev() {
            if last.t_s - o.t_s > window_s {
                break;
            }
            n += 1.0;
            sc += o.tip_m;
            su += o.tip_uncontrolled_m;
            qc += o.tip_m * o.tip_m;
            qu += o.tip_uncontrolled_m * o.tip_uncontrolled_m;
            p += o.power_w;
        }
        let rms = |s: f64, q: f64| (q / n - (s / n) * (s / n)).max(0.0).sqrt();
        WindowStats {
            span_s: window_s,
            samples: n as usize,
            rms_controlled_m: rms(sc, qc),
            rms_uncontrolled_m: rms(su, qu),
            mean_power_w: p / n,
        }
    }

    /// The newest recorded sample.
    pub fn last(&self) -> Option<&StepOutput> {
        self.samples.back()
    }

    /// The recorded samples as CSV with a header row.
    pub fn to_csv(&self) -> String {
        let mut s = String::from(
            "t_s,tip_m,sensor_m,tip_uncontrolled_m,sensor_uncontrolled_m,command,coil_current_a,voltage_v,actuator_force_n,load_force_n,power_w,gap_m,control_on,in_contact\n",
        );
        for o in &self.samples {
            let _ = writeln!(
                s,
                "{},{},{},{},{},{},{},{},{},{},{},{},{},{}",
                o.t_s,
                o.tip_m,
                o.sensor_m,
                o.tip_uncontrolled_m,
                o.sensor_uncontrolled_m,
                o.command,
                o.coil_current_a,
                o.voltage_v,
                o.actuator_force_n,
                o.load_force_n,
                o.power_w,
                o.gap_m,
                u8::from(o.control_on),
                u8::from(o.in_contact)
            );
        }
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rms_is_about_the_mean_and_the_mean_is_reported() {
        // tip = 1 mm offset + 0.2 mm sine, twin = 0.5 mm sine about zero; 100 full periods.
        let dt = 1e-4;
        let mut r = Recorder::new(dt, 1000.0, 100);
        for k in 0..100_000 {
            let s = (std::f64::consts::TAU * 10.0 * k as f64 * dt).sin();
            r.push(&StepOutput {
                tip_m: 1e-3 + 2e-4 * s,
                tip_uncontrolled_m: 5e-4 * s,
                in_metrics_window: true,
                ..StepOutput::default()
            });
        }
        let m = r.metrics();
        assert!((m.mean_controlled_m - 1e-3).abs() < 1e-12, "{m:?}");
        assert!(m.mean_uncontrolled_m.abs() < 1e-12);
        assert!((m.rms_controlled_m / (2e-4 / 2f64.sqrt()) - 1.0).abs() < 1e-6);
        assert!((m.rms_uncontrolled_m / (5e-4 / 2f64.sqrt()) - 1.0).abs() < 1e-6);
        assert!((m.reduction_db - 20.0 * 2.5f64.log10()).abs() < 1e-4);
        // Peaks are about zero (how close the blade comes to the magnet).
        assert!((m.peak_m - 1.2e-3).abs() < 1e-9);
        assert_eq!(r.len(), 100);
        assert_eq!(r.decimation(), 10);
    }

    #[test]
    fn recent_window_is_rms_about_the_mean_of_the_last_samples() {
        // Recorded at 1 kHz: the last second holds 1 mm offset + 0.2 mm sine (controlled) and a
        // 0.5 mm sine (twin); before it, 10 times larger motion that must not count.
        let dt = 1e-4;
        let mut r = Recorder::new(dt, 1000.0, 5000);
        for k in 0..40_000u64 {
            let t = k as f64 * dt;
            let s = (std::f64::consts::TAU * 10.0 * t).sin();
            let big = if t < 3.0 { 10.0 } else { 1.0 };
            r.push(&StepOutput {
                t_s: t,
                tip_m: big * (1e-3 + 2e-4 * s),
                tip_uncontrolled_m: big * 5e-4 * s,
                power_w: 2.0,
                ..StepOutput::default()
            });
        }
        let w = r.recent(0.999);
        assert!((999..=1001).contains(&w.samples), "{w:?}");
        assert!(
            (w.rms_controlled_m / (2e-4 / 2f64.sqrt()) - 1.0).abs() < 1e-3,
            "{w:?}"
        );
        assert!(
            (w.rms_uncontrolled_m / (5e-4 / 2f64.sqrt()) - 1.0).abs() < 1e-3,
            "{w:?}"
        );
        assert!((w.mean_power_w - 2.0).abs() < 1e-12);
        assert_eq!(
            Recorder::new(dt, 1000.0, 10).recent(1.0),
            WindowStats::default()
        );
    }

    /// Pushes `n` steps of 0.1 ms from `t0`, in the metrics window from `window_from_s`, in
    /// contact where `contact(t)` says.
    fn run(n: u64, window_from_s: f64, contact: impl Fn(f64) -> bool) -> Metrics {
        let dt = 1e-4;
        let mut r = Recorder::new(dt, 1000.0, 10);
        for k in 1..=n {
            let t = k as f64 * dt;
            let s = (std::f64::consts::TAU * 10.0 * t).sin();
            r.push(&StepOutput {
                t_s: t,
                tip_m: 1e-4 * s,
                tip_uncontrolled_m: 2e-4 * s,
                in_metrics_window: t > window_from_s,
                in_contact: contact(t),
                ..StepOutput::default()
            });
        }
        r.metrics()
    }

    #[test]
    fn the_verdict_is_over_the_metrics_window_and_any_contact_there_is_not_stable() {
        // Never touched: stable, and the controller halved the RMS (not worse).
        let m = run(20_000, 0.5, |_| false);
        assert_eq!(m.verdict, Verdict::Stable);
        assert!(
            m.stable && !m.control_made_worse && m.reduction_db > 5.0,
            "{m:?}"
        );
        // A bounce in the middle of the window, off the magnet at the end: not stable.
        let m = run(20_000, 0.5, |t| (1.0..1.01).contains(&t));
        assert_eq!(m.verdict, Verdict::TouchedMagnet);
        assert!(!m.stable && !m.ends_in_contact, "{m:?}");
        assert!((m.contact_s - 0.01).abs() < 2e-4, "{m:?}");
        assert!((m.contact_fraction - 0.01 / 1.5).abs() < 1e-3, "{m:?}");
        assert!(m.first_contact_s.is_some_and(|t| (t - 1.0).abs() < 2e-4));
        // Bouncing at the end, off the magnet at the very last step: ends on the magnet.
        let m = run(20_000, 0.5, |t| (1.9..1.95).contains(&t));
        assert_eq!(m.verdict, Verdict::EndsOnMagnet);
        assert!(!m.stable && m.ends_in_contact, "{m:?}");
        // A contact before the window (a switch-on transient left out) is not the window's.
        let m = run(20_000, 0.5, |t| t < 0.2);
        assert_eq!(m.verdict, Verdict::Stable);
        assert_eq!(m.first_contact_s, None);
        assert!(m.outcome().starts_with("stable;"), "{}", m.outcome());
    }

    #[test]
    fn control_that_raises_the_rms_is_said_to_make_it_worse() {
        let dt = 1e-4;
        let mut r = Recorder::new(dt, 1000.0, 10);
        for k in 1..=10_000u64 {
            let s = (std::f64::consts::TAU * 10.0 * k as f64 * dt).sin();
            r.push(&StepOutput {
                t_s: k as f64 * dt,
                tip_m: 3e-4 * s,
                tip_uncontrolled_m: 2e-4 * s,
                in_metrics_window: true,
                ..StepOutput::default()
            });
        }
        let m = r.metrics();
        assert!(m.control_made_worse && m.reduction_db < -3.0, "{m:?}");
        assert!(
            m.outcome().contains("CONTROL MADE IT WORSE"),
            "{}",
            m.outcome()
        );
    }
}
