//! The engine's actuator laws (evaluated every plant step).
//!
//! The engine keeps its own flat, allocation-free copies of the actuator laws of thesis
//! chapter 3 for the hot loop (the load is `sim_core::aero::AeroLoad` itself); their constants come from `sim_core::actuator` (force
//! constant, Table 3.1 transmission fit, coil, PZT patch), so both agree.

use serde::{Deserialize, Serialize};

use crate::actuator::{Coil, Electromagnet, Transmission};

/// Electromagnet acting on the MR patch or the MR-filled blade (thesis 3.1, 3.4, section 5.2).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ElectromagnetParams {
    /// Force constant `k = mu0 N^2 A / 4` in `f = k i^2 / g^2`, N m^2/A^2. Default from
    /// `actuator::Electromagnet` (4.295e-7, fit to the "electromagnet force" column of Table 3.1).
    pub k_n_m2_a2: f64,
    /// Gap at the static equilibrium with the bias current and the steady load on, m (thesis
    /// 5.4: set to 1 mm; the linearisation point of 3.2).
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
    /// Fraction of the force that reaches the blade (`actuator::Transmission`, the Table 3.1 fit,
    /// loss 17 % to 35 %) for the MR patch; lossless for the MR-filled blade, whose fluid the
    /// magnet attracts directly (assumed: no loss measured).
    pub transmission: Transmission,
}

impl Default for ElectromagnetParams {
    fn default() -> Self {
        let magnet = Electromagnet::patch();
        let coil = Coil::default();
        Self {
            k_n_m2_a2: magnet.force_constant_n_m2_a2,
            nominal_gap_m: magnet.nominal_gap_m,
            min_force_gap_m: 1e-4,
            saturation_force_n: 1.5 * 1.5 * 36e-6 / (4e-7 * std::f64::consts::PI),
            bias_current_a: 2.0,
            max_current_a: coil.max_current_a,
            resistance_ohm: coil.resistance_ohm,
            inductance_h: coil.inductance_h,
            transmission: magnet.transmission,
        }
    }
}

impl ElectromagnetParams {
    /// Fraction of the electromagnet force that reaches the blade at coil current `i` (A).
    #[inline]
    pub fn transmission(&self, current_a: f64) -> f64 {
        let t = &self.transmission;
        if t.eta_low == t.eta_high {
            // constant (lossless for the filled blade): skip the exponential in the hot loop
            t.eta_low
        } else {
            t.factor(current_a)
        }
    }

    /// Force on the blade (N, towards the magnet) at coil current `i` (A) and gap `g` (m):
    /// `eta(i) F_sat(k i^2 / max(g, g_min)^2)` (3.1, 3.4, with the saturation of
    /// `saturation_force_n`); zero for a non-positive current.
    #[inline]
    pub fn force_n(&self, current_a: f64, gap_m: f64) -> f64 {
        self.force_with_inverse_saturation_n(current_a, gap_m, 1.0 / self.saturation_force_n)
    }

    /// [`Self::force_n`] with `1 / saturation_force_n` precomputed (the engine's hot loop: one
    /// division per evaluation instead of two).
    #[inline(always)]
    pub fn force_with_inverse_saturation_n(
        &self,
        current_a: f64,
        gap_m: f64,
        inverse_saturation_force_1_n: f64,
    ) -> f64 {
        if current_a <= 0.0 {
            return 0.0;
        }
        let g = gap_m.max(self.min_force_gap_m);
        let f_lin = self.k_n_m2_a2 * current_a * current_a / (g * g);
        let r = f_lin * inverse_saturation_force_1_n;
        let r4 = (r * r) * (r * r);
        // (1 + r^4)^(-1/4) = 1 - r^4 / 4 + O(r^8): below r^4 = 1e-4 the series is exact to
        // 1e-8 relative and saves two square roots in the hot loop.
        let sat = if r4 < 1e-4 {
            1.0 - 0.25 * r4
        } else {
            1.0 / (1.0 + r4).sqrt().sqrt()
        };
        self.transmission(current_a) * f_lin * sat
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
