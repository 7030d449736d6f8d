//! Aerodynamic load of the stalled air jet (thesis section 5.1).
//!
//! Steady part (5.1): `F_L = 1/2 C_L rho_air L_N b_a v^2`, `F_D = 1/2 C_D rho_air L_N b_a v^2`
//! from a lift/drag polar ([`polar`]). Above stall a fluctuating part is added
//! ([`fluctuation`]): broadband buffeting plus vortex shedding at `St v / d`, both growing with
//! `v^2` and with the angle of attack past stall, from a seeded, reproducible random process.
//!
//! The load acts over the last `L_N` of the blade (the nozzle's load length) along `+w`
//! (the same axis as the actuators, see [`crate::actuator`]); which coefficient bends the
//! blade is [`BendingComponent`] (the thesis: drag, section 5.1).

pub mod fluctuation;
pub mod polar;

pub use fluctuation::{AeroLoad, BandPassNoise, LowPassNoise};
pub use polar::{Polar, PolarError};

use serde::{Deserialize, Serialize};
use thiserror::Error;

use crate::validate::{RangeError, check_range};

/// Errors of the aerodynamic model.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum AeroError {
    /// A parameter outside its allowed range.
    #[error(transparent)]
    Range(#[from] RangeError),
    /// A malformed polar file.
    #[error(transparent)]
    Polar(#[from] PolarError),
}

/// Which aerodynamic force bends the blade along `w`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum BendingComponent {
    /// The drag force `F_D` (thesis section 5.1: "the wing is forced to bend by the effect of
    /// aerodynamic drag force F_D").
    #[default]
    Drag,
    /// The lift force `F_L`.
    Lift,
    /// The chord-normal force `F_L cos(alpha) + F_D sin(alpha)`.
    Normal,
}

/// Parameters of the air-jet load.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields, default)]
pub struct AeroParams {
    /// Relative air speed `v` (m/s): the thesis uses 10 and 15 m/s (section 5.1).
    pub air_speed_m_s: f64,
    /// Angle of attack (deg): 17.2 deg (section 5.1; 19 deg also shown in Figure 5.4).
    pub aoa_deg: f64,
    /// Load length `L_N` at the tip (m). Assumed 50 mm: the thesis does not give it
    /// (docs/model.md §3).
    pub load_length_m: f64,
    /// Blade width (chord) `b_a` (m): 35 mm, the blade width of Table 5.2.
    pub chord_m: f64,
    /// Air density `rho_air` (kg/m^3). Assumed 1.225 (ISA sea level; not given).
    pub air_density_kg_m3: f64,
    /// Stall angle (deg): 14 deg, where the blade starts to vibrate (section 5.1).
    pub stall_aoa_deg: f64,
    /// Which force bends the blade.
    pub bending: BendingComponent,
    /// RMS fluctuating-force coefficient per degree past stall (1/deg): the fluctuation RMS is
    /// `c_f q L_N b_a` with `c_f = min(slope (alpha - alpha_stall), c_f,max)`. Assumed 0.04/deg
    /// (Figure 5.4's amplitudes were not preserved): the blade point under the magnet must stay
    /// well inside the 1 mm gap, as it did in the thesis's experiments. Measured in the engine
    /// (1 % damping, bias 2 A, 60 s, seed 1): uncontrolled tip RMS / peak 0.22 / 0.72 mm for
    /// the MR patch at 10 m/s, 17.2 deg (0.34 / 1.08 mm at 19 deg), 0.18 / 0.64 mm for the
    /// MR-filled blade, 0.19 / 0.86 mm for the PZT patch. With 0.15/deg (the first value, aimed at 1 mm RMS) the
    /// MR-patch tip reached 2.3 mm RMS, the magnet point closed the gap and both blades were
    /// pulled onto the magnet at 19 deg. It is
    /// referenced to `q L_N b_a`, not to the drag: stalled-flow force fluctuations scale with
    /// the normal force (C_N about 1.4 at 17 deg), so the fluctuation exceeds the small steady
    /// drag (C_D about 0.09).
    pub fluctuation_coeff_per_deg: f64,
    /// Cap of the fluctuating-force coefficient `c_f,max`. Assumed 1.5 (about the flat-plate
    /// normal-force coefficient, so the fluctuation never exceeds the fully stalled load).
    pub max_fluctuation_coeff: f64,
    /// Fraction of the fluctuation variance in vortex shedding (the rest is broadband
    /// buffeting). Assumed 0.2.
    pub shedding_variance_fraction: f64,
    /// Strouhal number of the shedding `St` based on the projected height
    /// `d = b_a sin(alpha)`. Assumed 0.16 (stalled flat plates: 0.15 to 0.2).
    pub strouhal: f64,
    /// Quality factor of the shedding band-pass. Assumed 5.
    pub shedding_quality: f64,
    /// Corner of the broadband buffeting low-pass as a multiple of `v / b_a`. Assumed 0.1
    /// (28.6 Hz at 10 m/s: covers modes 1 and 2).
    pub buffeting_corner_per_chord: f64,
    /// Seed of the random process.
    pub seed: u64,
}

impl Default for AeroParams {
    fn default() -> Self {
        Self {
            air_speed_m_s: 10.0,
            aoa_deg: 17.2,
            load_length_m: 0.05,
            chord_m: 0.035,
            air_density_kg_m3: 1.225,
            stall_aoa_deg: 14.0,
            bending: BendingComponent::Drag,
            fluctuation_coeff_per_deg: 0.04,
            max_fluctuation_coeff: 1.5,
            shedding_variance_fraction: 0.2,
            strouhal: 0.16,
            shedding_quality: 5.0,
            buffeting_corner_per_chord: 0.1,
            seed: 7,
        }
    }
}

/// Steady aerodynamic forces (N) and the statistics of the fluctuating part.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct AeroForces {
    /// Lift coefficient at the angle of attack.
    pub lift_coefficient: f64,
    /// Drag coefficient at the angle of attack.
    pub drag_coefficient: f64,
    /// Steady lift `F_L` (N), eq 5.1.
    pub lift_n: f64,
    /// Steady drag `F_D` (N), eq 5.1.
    pub drag_n: f64,
    /// Steady force along `w` (N), per [`BendingComponent`].
    pub bending_n: f64,
    /// RMS of the fluctuating force along `w` (N); 0 below stall.
    pub fluctuation_rms_n: f64,
    /// Vortex-shedding frequency `St v / (b_a sin alpha)` (Hz).
    pub shedding_hz: f64,
    /// Broadband buffeting corner frequency (Hz).
    pub buffeting_corner_hz: f64,
}

impl AeroParams {
    /// Checks the parameters against the polar's angle range.
    pub fn validate(&self, polar: &Polar) -> Result<(), AeroError> {
        check_range("air_speed_m_s", self.air_speed_m_s, 0.0, 60.0, "m/s")?;
        let (lo, hi) = polar.alpha_range_deg();
        check_range("aoa_deg", self.aoa_deg, lo.max(0.0), hi.min(90.0), "deg")?;
        check_range("load_length_m", self.load_length_m, 1e-4, 1.0, "m")?;
        check_range("chord_m", self.chord_m, 1e-4, 1.0, "m")?;
        check_range(
            "air_density_kg_m3",
            self.air_density_kg_m3,
            0.1,
            2.0,
            "kg/m^3",
        )?;
        check_range("stall_aoa_deg", self.stall_aoa_deg, 0.0, 90.0, "deg")?;
        check_range(
            "fluctuation_coeff_per_deg",
            self.fluctuation_coeff_per_deg,
            0.0,
            10.0,
            "1/deg",
        )?;
        check_range(
            "max_fluctuation_coeff",
            self.max_fluctuation_coeff,
            0.0,
            10.0,
            "",
        )?;
        check_range(
            "shedding_variance_fraction",
            self.shedding_variance_fraction,
            0.0,
            1.0,
            "",
        )?;
        check_range("strouhal", self.strouhal, 0.01, 1.0, "")?;
        check_range("shedding_quality", self.shedding_quality, 0.6, 100.0, "")?;
        check_range(
            "buffeting_corner_per_chord",
            self.buffeting_corner_per_chord,
            1e-3,
            10.0,
            "",
        )?;
        Ok(())
    }

    /// Dynamic pressure times load area `1/2 rho v^2 L_N b_a` (N).
    pub fn reference_force_n(&self) -> f64 {
        0.5 * self.air_density_kg_m3
            * self.air_speed_m_s
            * self.air_speed_m_s
            * self.load_length_m
            * self.chord_m
    }

    /// Fluctuating-force coefficient `c_f` (0 at and below stall).
    pub fn fluctuation_coefficient(&self) -> f64 {
        let past = (self.aoa_deg - self.stall_aoa_deg).max(0.0);
        (self.fluctuation_coeff_per_deg * past).min(self.max_fluctuation_coeff)
    }

    /// Shedding frequency `St v / d`, `d = b_a sin(alpha)` (Hz); 0 at zero speed or angle,
    /// and 0 when `d` is so small (a subnormal angle such as 1e-320 deg) that `St v / d` is not
    /// finite: no wake to shed from (an infinite frequency made the load NaN and the run stop).
    pub fn shedding_hz(&self) -> f64 {
        let d = self.chord_m * self.aoa_deg.to_radians().sin();
        let f = self.strouhal * self.air_speed_m_s / d;
        if d > 0.0 && f.is_finite() { f } else { 0.0 }
    }

    /// Broadband buffeting corner `c v / b_a` (Hz).
    pub fn buffeting_corner_hz(&self) -> f64 {
        self.buffeting_corner_per_chord * self.air_speed_m_s / self.chord_m
    }

    /// Steady forces and fluctuation statistics with `polar`.
    pub fn forces(&self, polar: &Polar) -> Result<AeroForces, AeroError> {
        self.validate(polar)?;
        let (cl, cd) = polar.coefficients(self.aoa_deg)?;
        let q = self.reference_force_n();
        let (lift_n, drag_n) = (cl * q, cd * q);
        let a = self.aoa_deg.to_radians();
        let bending_n = match self.bending {
            BendingComponent::Drag => drag_n,
            BendingComponent::Lift => lift_n,
            BendingComponent::Normal => lift_n * a.cos() + drag_n * a.sin(),
        };
        Ok(AeroForces {
            lift_coefficient: cl,
            drag_coefficient: cd,
            lift_n,
            drag_n,
            bending_n,
            fluctuation_rms_n: self.fluctuation_coefficient() * q,
            shedding_hz: self.shedding_hz(),
            buffeting_corner_hz: self.buffeting_corner_hz(),
        })
    }

    /// The loaded span `(a1, a2)` (m) at the tip of a blade of length `blade_length_m`.
    pub fn load_span_m(&self, blade_length_m: f64) -> (f64, f64) {
        (
            (blade_length_m - self.load_length_m).max(0.0),
            blade_length_m,
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn steady_forces_follow_eq_5_1() {
        let polar = Polar::default_polar();
        let p = AeroParams::default();
        let f = p.forces(&polar).expect("valid");
        let q = 0.5 * 1.225 * 100.0 * 0.05 * 0.035;
        assert!((f.lift_n - f.lift_coefficient * q).abs() < 1e-15);
        assert!((f.drag_n - f.drag_coefficient * q).abs() < 1e-15);
        assert_eq!(f.bending_n, f.drag_n);
        // v^2 scaling.
        let f15 = AeroParams {
            air_speed_m_s: 15.0,
            ..p
        }
        .forces(&polar)
        .expect("valid");
        assert!((f15.drag_n / f.drag_n - 2.25).abs() < 1e-12);
        assert!((f15.fluctuation_rms_n / f.fluctuation_rms_n - 2.25).abs() < 1e-12);
        // Shedding St v / (b sin alpha).
        assert!((f.shedding_hz - 0.16 * 10.0 / (0.035 * 17.2f64.to_radians().sin())).abs() < 1e-9);
    }

    #[test]
    fn no_fluctuation_below_stall_and_growth_with_angle() {
        let polar = Polar::default_polar();
        let below = AeroParams {
            aoa_deg: 10.0,
            ..AeroParams::default()
        };
        assert_eq!(below.forces(&polar).expect("valid").fluctuation_rms_n, 0.0);
        let r17 = AeroParams::default()
            .forces(&polar)
            .expect("valid")
            .fluctuation_rms_n;
        let r19 = AeroParams {
            aoa_deg: 19.0,
            ..AeroParams::default()
        }
        .forces(&polar)
        .expect("valid")
        .fluctuation_rms_n;
        assert!(r19 > r17 && r17 > 0.0);
    }

    #[test]
    fn out_of_range_parameters_are_named() {
        let polar = Polar::default_polar();
        let e = AeroParams {
            aoa_deg: 95.0,
            ..AeroParams::default()
        }
        .forces(&polar)
        .unwrap_err();
        assert!(e.to_string().contains("aoa_deg = 95"));
        let e = AeroParams {
            air_speed_m_s: -1.0,
            ..AeroParams::default()
        }
        .forces(&polar)
        .unwrap_err();
        assert!(e.to_string().contains("air_speed_m_s"));
    }
}
