//! Actuator power (thesis section 5.4, Table 5.4).
//!
//! - MR coil (5.9): `P_MR = I^2 R`, `I = i0 + ic` the total coil current (clamped at 0: the
//!   driver cannot reverse it). This is dissipated power.
//! - PZT (5.10): `P_PZT = pi f C V^2` with `f` in cycles per second (as the thesis defines it).
//!   For a sinusoid of amplitude `V` at `f` this is the reactive power `V_rms^2 2 pi f C`: the
//!   energy that sloshes between driver and patch, not consumed. What is dissipated is that
//!   times the dielectric loss tangent, `pi f C V^2 tan(delta)`. A third figure, the driver's
//!   charge throughput `|C V dV/dt|`, is what a linear driver without energy recovery would
//!   burn; it is reported as `recirculated_w`.
//!
//! Table 5.4 (30 s repeated-control run): MR patch 6.31 W (an RMS current of 3.0 A in 0.7 ohm),
//! PZT 2.26 W.

use serde::Serialize;

/// MR coil power (W) at total current `current_a` and resistance `resistance_ohm`, eq 5.9.
pub fn mr_power_w(current_a: f64, resistance_ohm: f64) -> f64 {
    let i = current_a.max(0.0);
    i * i * resistance_ohm
}

/// PZT power as the thesis computes it, `pi f C V^2` (W), eq 5.10 (reactive).
pub fn pzt_thesis_power_w(freq_hz: f64, capacitance_f: f64, voltage_v: f64) -> f64 {
    std::f64::consts::PI * freq_hz * capacitance_f * voltage_v * voltage_v
}

/// PZT power dissipated in the ceramic, `pi f C V^2 tan(delta)` (W).
pub fn pzt_dissipated_power_w(
    freq_hz: f64,
    capacitance_f: f64,
    voltage_v: f64,
    loss_tangent: f64,
) -> f64 {
    pzt_thesis_power_w(freq_hz, capacitance_f, voltage_v) * loss_tangent
}

/// Instantaneous and run-averaged MR coil power.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct MrPowerMeter {
    /// Coil resistance (ohm).
    pub resistance_ohm: f64,
    energy_j: f64,
    time_s: f64,
    last_w: f64,
}

impl MrPowerMeter {
    /// A meter for a coil of `resistance_ohm` (0.7 ohm in the thesis, section 5.2).
    pub fn new(resistance_ohm: f64) -> Self {
        Self {
            resistance_ohm,
            energy_j: 0.0,
            time_s: 0.0,
            last_w: 0.0,
        }
    }

    /// Records total current `current_a` held for `dt_s`; returns the instantaneous power (W).
    pub fn record(&mut self, current_a: f64, dt_s: f64) -> f64 {
        let p = mr_power_w(current_a, self.resistance_ohm);
        let dt = if dt_s.is_finite() { dt_s.max(0.0) } else { 0.0 };
        if p.is_finite() {
            self.energy_j += p * dt;
            self.last_w = p;
        }
        self.time_s += dt;
        p
    }

    /// Last instantaneous power (W).
    pub fn instantaneous_w(&self) -> f64 {
        self.last_w
    }

    /// Energy so far (J).
    pub fn energy_j(&self) -> f64 {
        self.energy_j
    }

    /// Mean power over the run (W), 0 before any time has passed (Table 5.4's figure).
    pub fn average_w(&self) -> f64 {
        if self.time_s > 0.0 {
            self.energy_j / self.time_s
        } else {
            0.0
        }
    }
}

/// Instantaneous and run-averaged PZT power, three ways (see the module docs).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct PztPowerMeter {
    /// Capacitance (F): 90 nF (P-876.A12 manufacturer value).
    pub capacitance_f: f64,
    /// Frequency (Hz) used in eq 5.10; the thesis does not say which; use the dominant
    /// vibration frequency (e.g. mode 1).
    pub freq_hz: f64,
    /// Dielectric loss tangent (assumed 0.02, see [`crate::actuator::PztPatch`]).
    pub loss_tangent: f64,
    thesis_j: f64,
    recirculated_j: f64,
    time_s: f64,
    last_voltage_v: Option<f64>,
    last_thesis_w: f64,
    last_recirculated_w: f64,
}

impl PztPowerMeter {
    /// A meter with the given capacitance, eq-5.10 frequency and loss tangent.
    pub fn new(capacitance_f: f64, freq_hz: f64, loss_tangent: f64) -> Self {
        Self {
            capacitance_f,
            freq_hz,
            loss_tangent,
            thesis_j: 0.0,
            recirculated_j: 0.0,
            time_s: 0.0,
            last_voltage_v: None,
            last_thesis_w: 0.0,
            last_recirculated_w: 0.0,
        }
    }

    /// Records voltage `voltage_v` at the end of a step of `dt_s`; returns the instantaneous
    /// eq-5.10 power (W).
    pub fn record(&mut self, voltage_v: f64, dt_s: f64) -> f64 {
        let v = if voltage_v.is_finite() {
            voltage_v
        } else {
            0.0
        };
        let dt = if dt_s.is_finite() { dt_s.max(0.0) } else { 0.0 };
        let p = pzt_thesis_power_w(self.freq_hz, self.capacitance_f, v);
        let recirc = match self.last_voltage_v {
            // |C V dV/dt| with the step's mean voltage: |C (v1^2 - v0^2) / 2| / dt.
            Some(v0) if dt > 0.0 => (self.capacitance_f * (v * v - v0 * v0) * 0.5).abs() / dt,
            _ => 0.0,
        };
        self.thesis_j += p * dt;
        self.recirculated_j += recirc * dt;
        self.time_s += dt;
        self.last_voltage_v = Some(v);
        self.last_thesis_w = p;
        self.last_recirculated_w = recirc;
        p
    }

    /// Last instantaneous eq-5.10 power (W).
    pub fn instantaneous_thesis_w(&self) -> f64 {
        self.last_thesis_w
    }

    /// Last instantaneous charge-throughput power `|C V dV/dt|` (W).
    pub fn instantaneous_recirculated_w(&self) -> f64 {
        self.last_recirculated_w
    }

    /// Mean eq-5.10 power over the run (W): what Table 5.4 reports.
    pub fn average_thesis_w(&self) -> f64 {
        if self.time_s > 0.0 {
            self.thesis_j / self.time_s
        } else {
            0.0
        }
    }

    /// Mean power dissipated in the ceramic (W): eq 5.10 times the loss tangent.
    pub fn average_dissipated_w(&self) -> f64 {
        self.average_thesis_w() * self.loss_tangent
    }

    /// Mean charge throughput `|C V dV/dt|` (W).
    pub fn average_recirculated_w(&self) -> f64 {
        if self.time_s > 0.0 {
            self.recirculated_j / self.time_s
        } else {
            0.0
        }
    }
}

/// The power meter of a run's actuator: the one place the engine's power and energy come
/// from (the coil's `I^2 R` or the PZT's eq-5.10 figure).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub enum PowerMeter {
    /// MR coil.
    Mr(MrPowerMeter),
    /// PZT patch.
    Pzt(PztPowerMeter),
}

impl PowerMeter {
    /// Records the actuator's input held over a step of `dt_s` (total coil current, A, or
    /// voltage, V); returns the instantaneous power the thesis reports (W).
    #[inline]
    pub fn record(&mut self, input: f64, dt_s: f64) -> f64 {
        match self {
            Self::Mr(m) => m.record(input, dt_s),
            Self::Pzt(p) => p.record(input, dt_s),
        }
    }

    /// Energy so far (J) of the thesis's figure (I^2 R, or pi f C V^2 for the PZT).
    pub fn energy_j(&self) -> f64 {
        match self {
            Self::Mr(m) => m.energy_j(),
            Self::Pzt(p) => p.thesis_j,
        }
    }

    /// Mean power so far (W) of the thesis's figure.
    pub fn average_w(&self) -> f64 {
        match self {
            Self::Mr(m) => m.average_w(),
            Self::Pzt(p) => p.average_thesis_w(),
        }
    }
}

/// One reading of a Table 5.4 entry: what the thesis's number would mean under that reading,
/// our value under it, and the RMS current or voltage the thesis's number needs.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PowerReading {
    /// What is averaged or summed, in words.
    pub reading: String,
    /// Ours under the reading, in `unit`.
    pub ours: f64,
    /// `W` (mean power) or `J` (energy over the run).
    pub unit: &'static str,
    /// The thesis's number (Table 5.4).
    pub thesis: f64,
    /// The RMS of the signal the reading squares (current in A, voltage in V) that the
    /// thesis's number needs.
    pub needs_rms: f64,
    /// The same RMS in our run.
    pub ours_rms: f64,
    /// The largest RMS the driver can hold for that signal (A or V).
    pub driver_max_rms: f64,
    /// Whether `ours` is within 10 % of the thesis.
    pub reproduces: bool,
}

impl PowerReading {
    /// The reading whose law gives `per_ms` (W or J) per unit mean square of the signal, for a
    /// signal of mean square `ms` and a driver holding at most `driver_max_rms`.
    fn new(
        what: String,
        unit: &'static str,
        ms: f64,
        per_ms: f64,
        thesis: f64,
        driver_max_rms: f64,
    ) -> Self {
        let how = if unit == "W" {
            "mean W"
        } else {
            "J over the run"
        };
        Self {
            reading: format!("{how} of {what}"),
            ours: ms * per_ms,
            unit,
            thesis,
            needs_rms: (thesis / per_ms).sqrt(),
            ours_rms: ms.sqrt(),
            driver_max_rms,
            reproduces: (ms * per_ms - thesis).abs() <= 0.1 * thesis,
        }
    }

    /// Whether the driver can hold the RMS the thesis's number needs.
    pub fn reachable(&self) -> bool {
        self.needs_rms <= self.driver_max_rms
    }
}

fn mean_square(v: impl Iterator<Item = f64>) -> f64 {
    let (s, n) = v.fold((0.0, 0usize), |(s, n), x| (s + x * x, n + 1));
    if n > 0 { s / n as f64 } else { 0.0 }
}

/// The readings of the MR patch's Table 5.4 entry (5.9) from the coil current sampled evenly
/// over a run of `run_s`: mean W or J over the run, of the total current `i0 + ic` or of
/// the control part `ic` alone; the driver holds at most `max_current_a` (17 A, section 5.2).
pub fn mr_power_readings(
    current_a: &[f64],
    bias_a: f64,
    resistance_ohm: f64,
    run_s: f64,
    max_current_a: f64,
    thesis_w: f64,
) -> Vec<PowerReading> {
    let total = mean_square(current_a.iter().map(|i| i.max(0.0)));
    let control = mean_square(current_a.iter().map(|i| i.max(0.0) - bias_a));
    let mut out = Vec::new();
    for (what, ms, max_rms) in [
        ("I = i0 + ic (the bias included)", total, max_current_a),
        (
            "ic alone (the bias left out)",
            control,
            max_current_a - bias_a,
        ),
    ] {
        for (unit, scale) in [("W", 1.0), ("J", run_s)] {
            out.push(PowerReading::new(
                format!("I^2 R (5.9), {what}"),
                unit,
                ms,
                resistance_ohm * scale,
                thesis_w,
                max_rms,
            ));
        }
    }
    out
}

/// The readings of the PZT patch's Table 5.4 entry (5.10) `pi w C V^2` from the voltage
/// sampled evenly over a run of `run_s`: `w` as `f` (Hz, the thesis's words) or `2 pi f`;
/// mean W or J over the run; `V` about the driver's offset or absolute. The driver spans
/// `[min_v, max_v]`: an AC RMS of at most `min(max_v - offset, offset - min_v)` (a square
/// wave), an absolute RMS of at most `max(|min_v|, |max_v|)`.
#[allow(clippy::too_many_arguments)]
pub fn pzt_power_readings(
    voltage_v: &[f64],
    offset_v: f64,
    capacitance_f: f64,
    freq_hz: f64,
    run_s: f64,
    [min_v, max_v]: [f64; 2],
    thesis_w: f64,
) -> Vec<PowerReading> {
    let ac = mean_square(voltage_v.iter().map(|v| v - offset_v));
    let abs = mean_square(voltage_v.iter().copied());
    let mut out = Vec::new();
    for (what, ms, max_rms) in [
        (
            "V about the offset",
            ac,
            (max_v - offset_v).min(offset_v - min_v),
        ),
        ("V absolute", abs, max_v.abs().max(min_v.abs())),
    ] {
        for (omega_label, omega) in [
            ("w = f", freq_hz),
            ("w = 2 pi f", std::f64::consts::TAU * freq_hz),
        ] {
            for (unit, scale) in [("W", 1.0), ("J", run_s)] {
                out.push(PowerReading::new(
                    format!("pi w C V^2 (5.10), {omega_label}, {what}"),
                    unit,
                    ms,
                    pzt_thesis_power_w(omega, capacitance_f, 1.0) * scale,
                    thesis_w,
                    max_rms,
                ));
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mr_power_matches_table_5_4_at_3_a_rms() {
        // 6.31 W / 0.7 ohm -> I_rms = 3.0024 A.
        let i_rms = (6.31f64 / 0.7).sqrt();
        assert!((i_rms - 3.0024).abs() < 1e-4);
        let mut m = MrPowerMeter::new(0.7);
        // A current 3 + sqrt(2)*0.3*sin with RMS^2 = 9 + 0.09 over whole periods.
        let dt = 1e-3;
        for k in 0..30_000 {
            let t = k as f64 * dt;
            let i = 3.0 + 2f64.sqrt() * 0.3 * (2.0 * std::f64::consts::PI * 10.0 * t).sin();
            m.record(i, dt);
        }
        assert!(
            (m.average_w() - 0.7 * 9.09).abs() < 1e-6,
            "{}",
            m.average_w()
        );
        assert!((m.energy_j() - 30.0 * 0.7 * 9.09).abs() < 1e-4);
        assert_eq!(mr_power_w(-2.0, 0.7), 0.0);
        assert!((mr_power_w(3.0, 0.7) - 6.3).abs() < 1e-12);
    }

    #[test]
    fn pzt_power_matches_hand_calculation() {
        // pi * 10 Hz * 90 nF * (200 V)^2 = 0.113097 W.
        let p = pzt_thesis_power_w(10.0, 90e-9, 200.0);
        assert!((p - std::f64::consts::PI * 10.0 * 90e-9 * 4e4).abs() < 1e-15);
        assert!((p - 0.113_097_3).abs() < 1e-7);
        assert!((pzt_dissipated_power_w(10.0, 90e-9, 200.0, 0.02) - 0.02 * p).abs() < 1e-15);
        // For a sinusoid V sin(2 pi f t) eq 5.10 with V = amplitude is the reactive power
        // V_rms^2 * 2 pi f C, and the meter's time average of pi f C v(t)^2 is half of it.
        let (f, c, v) = (10.0, 90e-9, 200.0);
        let mut m = PztPowerMeter::new(c, f, 0.02);
        let dt = 1e-4;
        for k in 1..=100_000 {
            let t = k as f64 * dt;
            m.record(v * (2.0 * std::f64::consts::PI * f * t).sin(), dt);
        }
        let v_rms2 = v * v / 2.0;
        assert!((v_rms2 * 2.0 * std::f64::consts::PI * f * c - p).abs() < 1e-12);
        assert!((m.average_thesis_w() - p / 2.0).abs() < 1e-4 * p);
        assert!((m.average_dissipated_w() - 0.01 * p).abs() < 1e-4 * p);
        // Mean |C v dv/dt| of a sinusoid: C V^2 omega mean|sin cos| = C V^2 omega / pi = 2 f C V^2.
        let expect = 2.0 * f * c * v * v;
        assert!(
            (m.average_recirculated_w() - expect).abs() < 1e-3 * expect,
            "{}",
            m.average_recirculated_w()
        );
    }

    #[test]
    fn readings_invert_the_laws() {
        // A constant 3 A in 0.7 ohm: 6.3 W, 189 J over 30 s; the control part 1 A about a 2 A
        // bias: 0.7 W.
        let r = mr_power_readings(&[3.0; 100], 2.0, 0.7, 30.0, 17.0, 6.31);
        assert_eq!(r.len(), 4);
        assert!((r[0].ours - 6.3).abs() < 1e-12 && r[0].reproduces);
        assert!((r[0].needs_rms - (6.31_f64 / 0.7).sqrt()).abs() < 1e-12);
        assert!((r[1].ours - 189.0).abs() < 1e-9 && !r[1].reproduces);
        assert!((r[2].ours - 0.7).abs() < 1e-12 && (r[2].ours_rms - 1.0).abs() < 1e-12);
        assert!(r.iter().all(PowerReading::reachable));
        // 150 V offset, +-100 V square wave about it, f = 10 Hz, 90 nF: AC mean square 1e4.
        let v: Vec<f64> = (0..100)
            .map(|k| if k % 2 == 0 { 250.0 } else { 50.0 })
            .collect();
        let p = pzt_power_readings(&v, 150.0, 90e-9, 10.0, 30.0, [-100.0, 400.0], 2.26);
        assert_eq!(p.len(), 8);
        let w = std::f64::consts::PI * 10.0 * 90e-9 * 1e4;
        assert!((p[0].ours - w).abs() < 1e-15);
        assert!((p[2].ours - w * std::f64::consts::TAU).abs() < 1e-12);
        assert_eq!(p[0].driver_max_rms, 250.0);
        assert_eq!(p[4].driver_max_rms, 400.0);
        // 2.26 W at f = 10 Hz needs sqrt(2.26 / (pi 10 90e-9)) = 894 V: beyond the driver.
        assert!((p[0].needs_rms - 894.1).abs() < 0.1 && !p[0].reachable());
    }
}
