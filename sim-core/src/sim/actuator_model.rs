//! The engine's actuator and load laws (evaluated every plant step).
//!
//! These are the engine's own implementations of the laws of thesis chapter 3 and section 5.1,
//! written so that the engine could be built and tested before `sim_core::actuator` and
//! `sim_core::aero` existed; every constant carries its source.

use serde::{Deserialize, Serialize};

/// Electromagnet acting on the MR patch or the MR-filled blade (thesis 3.1, 3.4, section 5.2).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ElectromagnetParams {
    /// Force constant `k = mu0 N^2 A / 4` in `f = k i^2 / g^2`, N m^2/A^2. Default 4.30e-7: fits
    /// the "electromagnet force" column of Table 3.1 at 1 mm within 1 % (MODEL-NOTES 2).
    pub k_n_m2_a2: f64,
    /// Gap with the magnet off, at rest under the steady load, m (thesis 5.4: set to 1 mm).
    /// The bias current pulls the blade closer than this (see `Simulation::equilibrium_gap_m`).
    pub nominal_gap_m: f64,
    /// Smallest gap used in the force law, m. Assumed 0.1 mm (pole coating); below it the
    /// force stays constant, so nothing is singular when the gap closes.
    pub min_force_gap_m: f64,
    /// Saturation force, N: the iron saturates, so the force cannot exceed `B_sat^2 A / mu0`.
    /// Assumed B_sat = 1.5 T (soft iron) and the effective pole area A = 36 mm^2 that makes
    /// `k = mu0 N^2 A / 4` fit Table 3.1 (MODEL-NOTES 2): 64 N. Applied smoothly as
    /// `F = F_lin / (1 + (F_lin / F_sat)^4)^(1/4)` (0.02 % below the 1/g^2 law at Table 3.1's
    /// largest force, 10.7 N).
    pub saturation_force_n: f64,
    /// Bias current i0, A (3.2). The command of the controller is added to it.
    pub bias_current_a: f64,
    /// Driver limit, A: the MC1XAZ01 driver gives 0 to 17 A and the magnet only pulls (5.2).
    pub max_current_a: f64,
    /// Coil resistance, ohm (section 5.2: 0.7 ohm).
    pub resistance_ohm: f64,
    /// Coil inductance, H (section 5.2: 1.12 mH). The driver current follows its command with
    /// the coil time constant L/R = 1.6 ms (assumed: the driver bandwidth is not given).
    pub inductance_h: f64,
    /// Whether the force reaching the blade suffers the MR-patch transmission loss of Table 3.1
    /// (17 % at small currents, 35 % at large ones). True for the MR patch; false for the
    /// MR-filled blade, whose fluid the magnet attracts directly (assumed: no loss measured).
    pub patch_transmission_loss: bool,
}

impl Default for ElectromagnetParams {
    fn default() -> Self {
        Self {
            k_n_m2_a2: 4.30e-7,
            nominal_gap_m: 1e-3,
            min_force_gap_m: 1e-4,
            saturation_force_n: 1.5 * 1.5 * 36e-6 / (4e-7 * std::f64::consts::PI),
            bias_current_a: 2.0,
            max_current_a: 17.0,
            resistance_ohm: 0.7,
            inductance_h: 1.12e-3,
            patch_transmission_loss: true,
        }
    }
}

impl ElectromagnetParams {
    /// Fraction of the electromagnet force that reaches the blade at coil current `i` (A).
    /// Logistic fit to the "Loss %" column of Table 3.1: loss = 0.175 + 0.172 / (1 +
    /// exp(-(i - 2 A) / 0.35 A)); within 3 percentage points of every row (16.6 % at 0.5 A to
    /// 35.4 % at 5 A), 1 if `patch_transmission_loss` is false.
    #[inline]
    pub fn transmission(&self, current_a: f64) -> f64 {
        if self.patch_transmission_loss {
            1.0 - (0.175 + 0.172 / (1.0 + (-(current_a - 2.0) / 0.35).exp()))
        } else {
            1.0
        }
    }

    /// Force on the blade (N, towards the magnet) at coil current `i` (A) and gap `g` (m):
    /// `eta(i) F_sat(k i^2 / max(g, g_min)^2)` (3.1, 3.4, with the saturation of
    /// `saturation_force_n`); zero for a non-positive current.
    #[inline]
    pub fn force_n(&self, current_a: f64, gap_m: f64) -> f64 {
        if current_a <= 0.0 {
            return 0.0;
        }
        let g = gap_m.max(self.min_force_gap_m);
        let f_lin = self.k_n_m2_a2 * current_a * current_a / (g * g);
        let r = f_lin / self.saturation_force_n;
        let r2 = r * r;
        self.transmission(current_a) * f_lin / (1.0 + r2 * r2).sqrt().sqrt()
    }

    /// Linearised magnet stiffness K_w = 2 eta k i0^2 / w0^3 (3.2), N/m (a negative stiffness).
    pub fn negative_stiffness_n_m(&self) -> f64 {
        let i0 = self.bias_current_a;
        2.0 * self.transmission(i0) * self.k_n_m2_a2 * i0 * i0 / self.nominal_gap_m.powi(3)
    }

    /// Linearised current gain K_i = 2 eta k i0 / w0^2 (3.2), N/A.
    pub fn current_gain_n_a(&self) -> f64 {
        let i0 = self.bias_current_a;
        2.0 * self.transmission(i0) * self.k_n_m2_a2 * i0 / self.nominal_gap_m.powi(2)
    }
}

/// PZT patch (section 5.3, Table 5.2, P-876.A12 with the E-413.D2 driver).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PztParams {
    /// Bending moment per volt `-e31 b_p z_m` (5.2), N m/V.
    pub moment_per_volt_n_m_v: f64,
    /// Lowest driver voltage, V (section 5.3.4: -100 V).
    pub min_voltage_v: f64,
    /// Highest driver voltage, V (section 5.3.4: +400 V).
    pub max_voltage_v: f64,
    /// Patch capacitance, F (about 90 nF, manufacturer value for the P-876.A12; MODEL-NOTES 2).
    pub capacitance_f: f64,
    /// Frequency used in the thesis's power formula P = pi f C V^2 (5.10), Hz. Assumed: the
    /// first natural frequency, which dominates the control voltage.
    pub power_freq_hz: f64,
}

/// Actuator of a scenario.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum ActuatorParams {
    /// Electromagnet (current-driven, pull only).
    Electromagnet(ElectromagnetParams),
    /// PZT patch (voltage-driven, bending moment).
    Pzt(PztParams),
}

/// Penalty contact between the blade and the magnet pole face (the gap can close).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ContactParams {
    /// Contact stiffness, N/m (penalty; assumed, chosen by the engine so the contact frequency
    /// stays well resolved by the plant step).
    pub stiffness_n_m: f64,
    /// Contact damping, N s/m (assumed, about critical for the contact oscillator).
    pub damping_n_s_m: f64,
}

/// Aerodynamic load of the stalled air jet at the tip (section 5.1), as a force process.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LoadParams {
    /// Steady drag force F_D (5.1), N.
    pub steady_force_n: f64,
    /// Standard deviation of the broadband buffeting force, N.
    pub buffeting_std_n: f64,
    /// Corner frequency of the buffeting spectrum (first-order Gauss-Markov), Hz.
    pub buffeting_corner_hz: f64,
    /// Amplitude of the vortex-shedding force, N.
    pub shedding_amplitude_n: f64,
    /// Vortex-shedding frequency St v / d, Hz.
    pub shedding_freq_hz: f64,
}

impl LoadParams {
    /// No load at all.
    pub fn none() -> Self {
        Self {
            steady_force_n: 0.0,
            buffeting_std_n: 0.0,
            buffeting_corner_hz: 1.0,
            shedding_amplitude_n: 0.0,
            shedding_freq_hz: 1.0,
        }
    }
}
