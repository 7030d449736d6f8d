//! PZT patch actuator (thesis section 5.3: PI DuraAct P-876.A12, 61 x 35 x 0.5 mm package,
//! E-413.D2 driver, -100..+400 V; Table 5.2).
//!
//! Bending moment (5.2): `M_p = -e31 V b_p z_m`, `e31 = d31 E_p`, `z_m = (h_b + h_p) / 2`.
//! The moment acts as a pair at the patch ends `l1`, `l2`, so mode `n` receives the generalised
//! force `M_p (psi_n'(l2) - psi_n'(l1))` with mass-normalised modes (docs/model.md §2:
//! eq 5.3's denominator is not a modal mass and is not used). Virtual work
//! `dW = M_p (dtheta(l2) - dtheta(l1))`, `theta = dw/dx`: positive `M_p` increases the slope
//! at `l2` relative to `l1`.

use serde::{Deserialize, Serialize};

use super::ActuatorError;
use crate::validate::check_range;

/// Parameters of the PZT patch.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields, default)]
pub struct PztPatch {
    /// Active length `L_p` (m): 0.050 m (Table 5.2; the 61 mm of section 5.3.4 is the package).
    pub length_m: f64,
    /// Active width `b_p` (m): 0.030 m (Table 5.2; the 35 mm of section 5.3.4 is the package).
    pub width_m: f64,
    /// Thickness `h_p` (m): 0.5 mm (Table 5.2, section 5.3.4).
    pub thickness_m: f64,
    /// Start of the patch from the clamp `l1` (m). Assumed 0.01 m: the thesis gives no
    /// position; patches go near the root where the curvature of the low modes is largest.
    pub start_m: f64,
    /// Piezoelectric charge constant `d31` (C/N): -1.8e-10 (Table 5.2).
    pub d31_c_n: f64,
    /// Young's modulus `E_p` (Pa). Table 5.2 prints 6.2 GPa, which is an order of magnitude
    /// below any PZT ceramic; we use 62 GPa (PIC255-type PZT with d31 = -1.8e-10 C/N,
    /// docs/model.md §2). Set 6.2e9 to reproduce the printed value.
    pub youngs_modulus_pa: f64,
    /// Density `rho_p` (kg/m^3): 7800 (Table 5.2).
    pub density_kg_m3: f64,
    /// Thickness of the blade `h_b` (m): 7.4 mm (Table 5.2), for the lever arm `z_m`.
    pub blade_thickness_m: f64,
    /// Electrical capacitance (F): 90 nF, the manufacturer's value for the P-876.A12 (not in
    /// the thesis; docs/model.md §2).
    pub capacitance_f: f64,
    /// Dielectric loss tangent. Assumed 0.02, a typical value for soft PZT at low frequency
    /// (not in the thesis); used for the dissipated power.
    pub loss_tangent: f64,
    /// Smallest driver voltage (V): -100 V (section 5.3.4).
    pub min_voltage_v: f64,
    /// Largest driver voltage (V): +400 V (section 5.3.4).
    pub max_voltage_v: f64,
    /// Offset voltage the control command adds to (V). Assumed 150 V, the middle of the
    /// driver's range, so the command reaches -250..+250 V both ways (the thesis gives no
    /// offset; without one the command saturated at -100 V at switch-on).
    #[serde(default = "default_offset_voltage_v")]
    pub offset_voltage_v: f64,
}

fn default_offset_voltage_v() -> f64 {
    150.0
}

impl Default for PztPatch {
    fn default() -> Self {
        Self {
            length_m: 0.050,
            width_m: 0.030,
            thickness_m: 0.5e-3,
            start_m: 0.01,
            d31_c_n: -1.8e-10,
            youngs_modulus_pa: 62e9,
            density_kg_m3: 7800.0,
            blade_thickness_m: 7.4e-3,
            capacitance_f: 90e-9,
            loss_tangent: 0.02,
            min_voltage_v: -100.0,
            max_voltage_v: 400.0,
            offset_voltage_v: default_offset_voltage_v(),
        }
    }
}

impl PztPatch {
    /// Checks the parameters (the patch must fit on a blade of length `blade_length_m`).
    pub fn validate(&self, blade_length_m: f64) -> Result<(), ActuatorError> {
        check_range("pzt.length_m", self.length_m, 1e-4, 1.0, "m")?;
        check_range("pzt.width_m", self.width_m, 1e-4, 1.0, "m")?;
        check_range("pzt.thickness_m", self.thickness_m, 1e-6, 0.01, "m")?;
        check_range(
            "pzt.start_m",
            self.start_m,
            0.0,
            blade_length_m - self.length_m,
            "m",
        )?;
        check_range("pzt.d31_c_n", self.d31_c_n, -1e-8, 1e-8, "C/N")?;
        check_range(
            "pzt.youngs_modulus_pa",
            self.youngs_modulus_pa,
            1e8,
            1e12,
            "Pa",
        )?;
        check_range("pzt.capacitance_f", self.capacitance_f, 0.0, 1e-3, "F")?;
        check_range("pzt.loss_tangent", self.loss_tangent, 0.0, 1.0, "")?;
        check_range(
            "pzt.min_voltage_v",
            self.min_voltage_v,
            -1e4,
            self.max_voltage_v,
            "V",
        )?;
        check_range(
            "pzt.max_voltage_v",
            self.max_voltage_v,
            self.min_voltage_v,
            1e4,
            "V",
        )?;
        check_range(
            "pzt.offset_voltage_v",
            self.offset_voltage_v,
            self.min_voltage_v,
            self.max_voltage_v,
            "V",
        )?;
        Ok(())
    }

    /// The driver voltage for control command `command_v` about the offset: `offset +
    /// command`, clamped to the driver's range.
    pub fn voltage_for_command_v(&self, command_v: f64) -> f64 {
        self.clamp_voltage_v(self.offset_voltage_v + command_v)
    }

    /// The moment (N m) at driver voltage `voltage_v` relative to the offset's static moment:
    /// what moves the blade from its equilibrium.
    pub fn moment_about_offset_n_m(&self, voltage_v: f64) -> f64 {
        self.moment_n_m(voltage_v) - self.moment_n_m(self.offset_voltage_v)
    }

    /// `e31 = d31 E_p` (C/m^2): -11.16 C/m^2 with the defaults.
    pub fn e31_c_m2(&self) -> f64 {
        self.d31_c_n * self.youngs_modulus_pa
    }

    /// Lever arm `z_m = (h_b + h_p) / 2` (m), eq 5.3.
    pub fn lever_arm_m(&self) -> f64 {
        0.5 * (self.blade_thickness_m + self.thickness_m)
    }

    /// Patch ends `(l1, l2)` along the blade (m).
    pub fn ends_m(&self) -> (f64, f64) {
        (self.start_m, self.start_m + self.length_m)
    }

    /// Moment per volt `-e31 b_p z_m` (N m/V), eq 5.2.
    pub fn moment_per_volt_n_m_v(&self) -> f64 {
        -self.e31_c_m2() * self.width_m * self.lever_arm_m()
    }

    /// The voltage the driver delivers: clamped to `min_voltage_v..=max_voltage_v`; NaN gives 0.
    pub fn clamp_voltage_v(&self, voltage_v: f64) -> f64 {
        if voltage_v.is_nan() {
            0.0
        } else {
            voltage_v.clamp(self.min_voltage_v, self.max_voltage_v)
        }
    }

    /// Bending moment `M_p` (N m) at voltage `voltage_v` (clamped to the driver range), eq 5.2.
    pub fn moment_n_m(&self, voltage_v: f64) -> f64 {
        self.moment_per_volt_n_m_v() * self.clamp_voltage_v(voltage_v)
    }

    /// Generalised force per volt on a mode with mass-normalised slopes `dpsi_l1`, `dpsi_l2`
    /// (1/(m sqrt(kg))) at the patch ends: `(-e31 b_p z_m) (psi'(l2) - psi'(l1))`.
    pub fn modal_force_per_volt(&self, dpsi_l1: f64, dpsi_l2: f64) -> f64 {
        self.moment_per_volt_n_m_v() * (dpsi_l2 - dpsi_l1)
    }

    /// Mass of the patch (kg), `rho_p L_p b_p h_p`.
    pub fn mass_kg(&self) -> f64 {
        self.density_kg_m3 * self.length_m * self.width_m * self.thickness_m
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn moment_matches_hand_calculation() {
        let p = PztPatch::default();
        // e31 = -1.8e-10 * 62e9 = -11.16 C/m^2; z_m = (7.4 + 0.5)/2 mm = 3.95 mm.
        assert!((p.e31_c_m2() + 11.16).abs() < 1e-12);
        assert!((p.lever_arm_m() - 3.95e-3).abs() < 1e-15);
        // M/V = 11.16 * 0.03 * 3.95e-3 = 1.32246e-3 N m/V; 400 V -> 0.528984 N m.
        assert!((p.moment_per_volt_n_m_v() - 1.322_46e-3).abs() < 1e-12);
        assert!((p.moment_n_m(400.0) - 0.528_984).abs() < 1e-9);
        assert!((p.moment_n_m(1000.0) - p.moment_n_m(400.0)).abs() < 1e-15);
        assert!((p.moment_n_m(-500.0) + 0.132_246).abs() < 1e-9);
        // Table 5.2's printed 6.2 GPa gives a ten times smaller moment.
        let printed = PztPatch {
            youngs_modulus_pa: 6.2e9,
            ..p
        };
        assert!((printed.moment_n_m(400.0) * 10.0 - p.moment_n_m(400.0)).abs() < 1e-12);
        // Modal force: slope difference times moment per volt.
        assert!((p.modal_force_per_volt(0.5, 2.5) - 2.0 * 1.322_46e-3).abs() < 1e-12);
        assert!((p.mass_kg() - 7800.0 * 0.05 * 0.03 * 0.5e-3).abs() < 1e-15);
    }

    #[test]
    fn patch_must_fit_on_the_blade() {
        let p = PztPatch {
            start_m: 0.78,
            ..PztPatch::default()
        };
        assert!(
            p.validate(0.8)
                .unwrap_err()
                .to_string()
                .contains("pzt.start_m")
        );
        assert!(PztPatch::default().validate(0.8).is_ok());
    }
}
