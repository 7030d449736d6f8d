//! Electromagnet acting on MR fluid: on the MR layer patch (thesis eq 3.1, 3.2) or on the
//! MR-filled blade (eq 3.4, 3.5).
//!
//! Force law, total coil current `I = i0 + ic` (A), blade displacement `w` at the magnet (m,
//! positive towards the magnet), air gap `g` (m):
//!
//! ```text
//! f = k I^2 / g^2,   g = w0 - (w_p + w)   (patch, 3.1),   g = w0 - w   (filled blade, 3.4)
//! ```
//!
//! with `k = mu0 N^2 A / 4`. The patch expansion `w_p` is modelled as a quasi-static spring of
//! stiffness `k_p` loaded by the magnet force, `w_p = f / k_p`, solved together with the force
//! law (Newton on a concave function, monotone, no overshoot). The force that reaches the blade
//! (Table 3.1, "force at MR patch side") is `eta(I) f` with a fitted transmission `eta`.
//!
//! Contact: below the minimum gap `g_min` the magnetic force is held at its value at `g_min`
//! and a stiff penalty spring with damping pushes the blade away. There is no division by a
//! vanishing gap for any current or displacement.

use serde::{Deserialize, Serialize};

use super::ActuatorError;
use crate::validate::check_range;

/// Vacuum permeability mu0 (N/A^2), CODATA 2018.
pub const VACUUM_PERMEABILITY: f64 = 1.256_637_062_12e-6;

/// Number of coil turns N = 194 (thesis section 5.2).
pub const COIL_TURNS: f64 = 194.0;

/// Table 3.1 of the thesis: applied current (A), force at the MR patch side measured by the
/// load cell (N), electromagnet force computed from gaussmeter readings (N); gap 1 mm.
pub const TABLE_3_1: [(f64, f64, f64); 10] = [
    (5.0, 6.91, 10.71),
    (4.5, 5.73, 8.70),
    (4.0, 4.52, 6.89),
    (3.5, 3.43, 5.28),
    (3.0, 2.58, 3.88),
    (2.5, 1.87, 2.69),
    (2.0, 1.29, 1.71),
    (1.5, 0.78, 0.96),
    (1.0, 0.34, 0.43),
    (0.5, 0.10, 0.12),
];

/// Force constant `k = mu0 N^2 A / 4` (N m^2/A^2): least-squares fit to Table 3.1's
/// electromagnet-force column at the 1 mm gap (`fits/fit_table_3_1.py`; residuals within 0.7 %
/// for I >= 1 A). With N = 194 turns it is an effective pole area of 36.3 mm^2.
pub const FORCE_CONSTANT_N_M2_A2: f64 = 4.295_030_2e-7;

/// Saturation flux density of the pole iron (T). Assumed 1.5 T (soft iron); the thesis gives
/// none.
pub const SATURATION_FLUX_DENSITY_T: f64 = 1.5;

/// Iron saturation force `B_sat^2 A / mu0` (N) of a magnet whose force constant is
/// `force_constant_n_m2_a2`, with the pole area `A = 4 k / (mu0 N^2)` that constant implies
/// (65.0 N for the Table 3.1 fit).
pub fn saturation_force_n(force_constant_n_m2_a2: f64) -> f64 {
    let area_m2 = 4.0 * force_constant_n_m2_a2 / (VACUUM_PERMEABILITY * COIL_TURNS * COIL_TURNS);
    SATURATION_FLUX_DENSITY_T * SATURATION_FLUX_DENSITY_T * area_m2 / VACUUM_PERMEABILITY
}

/// One row of Table 3.1 next to the model (for `bladesim reproduce` and the app).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Table31Row {
    /// Applied current (A).
    pub current_a: f64,
    /// Table 3.1 electromagnet force (gaussmeter) (N).
    pub thesis_electromagnet_n: f64,
    /// Model electromagnet force at the 1 mm gap (N).
    pub model_electromagnet_n: f64,
    /// Table 3.1 force at the MR patch side (load cell) (N).
    pub thesis_transmitted_n: f64,
    /// Model transmitted force (N).
    pub model_transmitted_n: f64,
}

/// Table 3.1 reproduced by `magnet` (blade at rest at its nominal gap).
pub fn table_3_1_comparison(magnet: &Electromagnet) -> Vec<Table31Row> {
    TABLE_3_1
        .iter()
        .map(|&(i, ft, fe)| {
            let f = magnet.force(i, 0.0, 0.0);
            Table31Row {
                current_a: i,
                thesis_electromagnet_n: fe,
                model_electromagnet_n: f.electromagnet_n,
                thesis_transmitted_n: ft,
                model_transmitted_n: f.transmitted_n,
            }
        })
        .collect()
}

/// What the electromagnet acts on.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum MrTarget {
    /// The MR layer patch taped on the blade (section 3.1): gap `w0 - (w_p + w)`, eq 3.1.
    #[default]
    Patch,
    /// The MR-fluid-filled blade (section 3.2): gap `w0 - w`, eq 3.4 (no bag flexibility).
    FilledBlade,
}

/// Fitted transmission `eta(I) = eta_inf + (eta_0 - eta_inf) / (1 + exp((I - i_h) / s))`: the
/// fraction of the electromagnet force that reaches the blade (Table 3.1: loss 17 % at low
/// current growing to 35 % at 5 A). Fitted by `actuator/fits/fit_table_3_1.py` on the rows
/// with I >= 1 A (the 0.5 A row, 0.10 N, is at the load cell's resolution).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields, default)]
pub struct Transmission {
    /// Transmission at zero current (fit to Table 3.1: 0.8037).
    pub eta_low: f64,
    /// Transmission at large current (fit to Table 3.1: 0.6531; held constant beyond the
    /// table's 5 A, assumed for lack of data).
    pub eta_high: f64,
    /// Current at the middle of the transition (fit to Table 3.1: 2.230 A).
    pub transition_current_a: f64,
    /// Width of the transition (fit to Table 3.1: 0.2944 A).
    pub transition_width_a: f64,
}

impl Default for Transmission {
    fn default() -> Self {
        Self {
            eta_low: 0.803_681_93,
            eta_high: 0.653_101_25,
            transition_current_a: 2.230_416_15,
            transition_width_a: 0.294_363_4,
        }
    }
}

impl Transmission {
    /// No loss at all (`eta = 1`), for the bare force law.
    pub fn lossless() -> Self {
        Self {
            eta_low: 1.0,
            eta_high: 1.0,
            transition_current_a: 1.0,
            transition_width_a: 1.0,
        }
    }

    /// The transmission factor at total current `current_a` (A).
    pub fn factor(&self, current_a: f64) -> f64 {
        let z =
            ((current_a - self.transition_current_a) / self.transition_width_a).clamp(-50.0, 50.0);
        self.eta_high + (self.eta_low - self.eta_high) / (1.0 + z.exp())
    }

    /// d eta / d I (1/A).
    pub fn derivative_per_a(&self, current_a: f64) -> f64 {
        let z =
            ((current_a - self.transition_current_a) / self.transition_width_a).clamp(-50.0, 50.0);
        let e = z.exp();
        -(self.eta_low - self.eta_high) * e / ((1.0 + e) * (1.0 + e) * self.transition_width_a)
    }
}

/// Parameters of the electromagnet and its contact with the blade.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields, default)]
pub struct Electromagnet {
    /// Patch (3.1) or filled blade (3.4).
    pub target: MrTarget,
    /// Force constant `k = mu0 N^2 A / 4` (N m^2/A^2). Default [`FORCE_CONSTANT_N_M2_A2`], the
    /// Table 3.1 fit.
    pub force_constant_n_m2_a2: f64,
    /// Nominal air gap `w0` (m): 1 mm (section 3.1.1, Table 3.1; section 5.4 "the gap is set
    /// to 1 mm").
    pub nominal_gap_m: f64,
    /// Position of the magnet along the blade from the clamp (m). Assumed 2 L / 7 = 0.2286 m,
    /// the centre of the MR patch in `sim_core::blade` (node 2 of the thesis's seven-element
    /// model, where eq 2.36 applies the patch force); the thesis gives no position. There the
    /// open loop stays stable up to a bias of 3.23 A (thesis linearisation 3.2) or 4.00 A (the
    /// exact law with the transmission loss), consistent with the RMS current of about 3 A
    /// behind Table 5.4's 6.31 W.
    pub position_m: f64,
    /// Stiffness of the MR patch bag, `w_p = f / k_p` (N/m); ignored for the filled blade.
    /// Assumed 1e7 N/m: Table 3.1's f / I^2 is constant within its scatter (0.7 %) up to 5 A,
    /// so the bag expansion at 10.7 N must stay around 1 um (the patch is taped down, 3.1).
    pub patch_stiffness_n_m: f64,
    /// Minimum gap (m) at which the blade (or the patch) touches the magnet face. Assumed
    /// 0.05 mm (tape and coil former in between); the force law is held at this gap below it.
    pub min_gap_m: f64,
    /// Penalty stiffness of the contact (N/m). Assumed 1e6 N/m: two to three orders above the
    /// blade's static stiffness at the magnet (1e3 to 1e4 N/m), so the saturated pull (65 N)
    /// presses at most 65 um past the minimum gap, and soft enough for the engine's explicit
    /// force hold at 10 kHz (contact frequency x step about 0.42 with the modes below 1 kHz,
    /// effective mass about 0.057 kg at the pole; the engine refuses a contact it cannot
    /// resolve).
    pub contact_stiffness_n_m: f64,
    /// Contact damping (N s/m), active only while in contact and compressing. Assumed 200 N s/m
    /// (a damping ratio of about 0.4 for the contact spring on the pole's effective mass).
    pub contact_damping_n_s_m: f64,
    /// Fraction of the force that reaches the blade (Table 3.1).
    pub transmission: Transmission,
    /// Iron saturation force `F_sat` (N), applied smoothly as
    /// `f = f_lin / (1 + (f_lin / F_sat)^4)^(1/4)`; `None` for the pure `1/g^2` law. Default
    /// [`saturation_force_n`] of the force constant (assumed B_sat = 1.5 T): 65.0 N, 0.02 %
    /// below the pure law at Table 3.1's largest force (10.7 N); it matters only beyond the
    /// table (17 A at 1 mm would give 124 N unsaturated). The bag expansion is driven by the
    /// unsaturated law (simplification; the bag is 1e7 N/m stiff).
    pub saturation_force_n: Option<f64>,
}

impl Default for Electromagnet {
    fn default() -> Self {
        Self::patch()
    }
}

/// Result of the force law at one current and blade state.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct MagnetForce {
    /// Electromagnet force `k I^2 / g^2` (N), g held at the minimum gap in contact.
    pub electromagnet_n: f64,
    /// The part of it that reaches the blade, `eta(I) f` (N), pulling (+w).
    pub transmitted_n: f64,
    /// Contact force (N, >= 0) pushing the blade away from the magnet (-w).
    pub contact_n: f64,
    /// Net force on the blade along +w: `transmitted_n - contact_n` (N).
    pub on_blade_n: f64,
    /// Air gap (m), `w0 - w_p - w`; below `min_gap_m` in contact (may be negative).
    pub gap_m: f64,
    /// Patch expansion `w_p` (m), 0 for the filled blade.
    pub patch_expansion_m: f64,
    /// `true` while the gap is at or below the minimum gap.
    pub in_contact: bool,
}

/// Linearisation `f ~ f0 + K_w w + K_i ic` about a bias current `i0` and blade position.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct MagnetLinearization {
    /// Bias current `i0` (A).
    pub bias_current_a: f64,
    /// Blade displacement at the bias point (m).
    pub bias_displacement_m: f64,
    /// Force at the bias point (N).
    pub bias_force_n: f64,
    /// `K_w = df/dw` (N/m), positive: enters the blade as the negative stiffness `-K_w`.
    pub k_w_n_m: f64,
    /// `K_i = df/dI` (N/A).
    pub k_i_n_a: f64,
}

impl Electromagnet {
    /// The electromagnet over the MR patch with the default (fitted or assumed) parameters.
    pub fn patch() -> Self {
        Self {
            target: MrTarget::Patch,
            force_constant_n_m2_a2: FORCE_CONSTANT_N_M2_A2,
            nominal_gap_m: 1.0e-3,
            position_m: 2.0 * 0.8 / 7.0,
            patch_stiffness_n_m: 1.0e7,
            min_gap_m: 5.0e-5,
            contact_stiffness_n_m: 1.0e6,
            contact_damping_n_s_m: 200.0,
            transmission: Transmission::default(),
            saturation_force_n: Some(saturation_force_n(FORCE_CONSTANT_N_M2_A2)),
        }
    }

    /// Saturated force `S(f)` and its derivative `dS/df`.
    fn saturate(&self, f_lin: f64) -> (f64, f64) {
        match self.saturation_force_n {
            Some(fs) if fs > 0.0 => {
                let r = f_lin / fs;
                let r4 = r * r * r * r;
                let base = 1.0 + r4;
                (
                    f_lin / base.sqrt().sqrt(),
                    1.0 / (base * base.sqrt().sqrt()),
                )
            }
            _ => (f_lin, 1.0),
        }
    }

    /// The same electromagnet and coil over the MR-filled blade (3.4): no bag flexibility.
    /// The transmission of Table 3.1 is reused: section 3.2 reports the same loss growing with
    /// the current for the filled blade (Figure 3.10(b)) but gives no numbers (assumed shape).
    pub fn filled_blade() -> Self {
        Self {
            target: MrTarget::FilledBlade,
            ..Self::patch()
        }
    }

    /// The magnet for an actuator kind (`None` for the PZT patch).
    pub fn for_kind(kind: super::ActuatorKind) -> Option<Self> {
        match kind {
            super::ActuatorKind::MrPatch => Some(Self::patch()),
            super::ActuatorKind::MrFilled => Some(Self::filled_blade()),
            super::ActuatorKind::Pzt | super::ActuatorKind::None => None,
        }
    }

    /// `k = mu0 N^2 A / 4` (N m^2/A^2) for `turns` and pole area `area_m2` (eq 3.1).
    pub fn force_constant_from_geometry(turns: f64, area_m2: f64) -> f64 {
        VACUUM_PERMEABILITY * turns * turns * area_m2 / 4.0
    }

    /// Effective pole area `A = 4 k / (mu0 N^2)` (m^2) with N = 194 turns.
    pub fn effective_pole_area_m2(&self) -> f64 {
        4.0 * self.force_constant_n_m2_a2 / (VACUUM_PERMEABILITY * COIL_TURNS * COIL_TURNS)
    }

    /// Checks every parameter (errors name the field, value and allowed range).
    pub fn validate(&self) -> Result<(), ActuatorError> {
        check_range(
            "force_constant_n_m2_a2",
            self.force_constant_n_m2_a2,
            1e-12,
            1e-3,
            "N m^2/A^2",
        )?;
        check_range("nominal_gap_m", self.nominal_gap_m, 1e-5, 0.05, "m")?;
        check_range("position_m", self.position_m, 0.0, 10.0, "m")?;
        check_range(
            "patch_stiffness_n_m",
            self.patch_stiffness_n_m,
            1e3,
            1e12,
            "N/m",
        )?;
        check_range(
            "min_gap_m",
            self.min_gap_m,
            1e-7,
            self.nominal_gap_m * 0.999,
            "m",
        )?;
        check_range(
            "contact_stiffness_n_m",
            self.contact_stiffness_n_m,
            0.0,
            1e12,
            "N/m",
        )?;
        check_range(
            "contact_damping_n_s_m",
            self.contact_damping_n_s_m,
            0.0,
            1e6,
            "N s/m",
        )?;
        let t = &self.transmission;
        check_range("transmission.eta_low", t.eta_low, 0.0, 1.0, "")?;
        check_range("transmission.eta_high", t.eta_high, 0.0, 1.0, "")?;
        check_range(
            "transmission.transition_current_a",
            t.transition_current_a,
            0.0,
            100.0,
            "A",
        )?;
        check_range(
            "transmission.transition_width_a",
            t.transition_width_a,
            1e-3,
            100.0,
            "A",
        )?;
        Ok(())
    }

    /// The current in the force law: the magnet only pulls, so a negative total current gives
    /// no force (sections 4.3, 5.6); NaN gives 0. The driver's 0..17 A range is the coil's
    /// ([`super::Coil::clamp_command_a`]).
    pub fn clamp_current_a(&self, current_a: f64) -> f64 {
        if current_a.is_nan() {
            0.0
        } else {
            current_a.max(0.0)
        }
    }

    /// Bare magnet force `k I^2 / g^2` (no saturation, no loss) at total current `current_a`
    /// and gap `gap_m`, with the gap held at the minimum gap (no singularity).
    pub fn force_at_gap_n(&self, current_a: f64, gap_m: f64) -> f64 {
        let i = self.clamp_current_a(current_a);
        let g = if gap_m.is_nan() {
            self.min_gap_m
        } else {
            gap_m.max(self.min_gap_m)
        };
        self.force_constant_n_m2_a2 * i * i / (g * g)
    }

    /// Patch expansion `w_p` (m) and the resulting magnet force (N) at total current
    /// `current_a` and blade displacement `displacement_m`: the smallest root of
    /// `h(w_p) = k_p w_p - k I^2 / (w0 - w - w_p)^2`. If the bag snaps through (no root before
    /// contact) or the blade is already in contact, the expansion closes the gap to `g_min`.
    fn expansion_and_force(&self, current_a: f64, displacement_m: f64) -> (f64, f64) {
        let i = self.clamp_current_a(current_a);
        let w = if displacement_m.is_finite() {
            displacement_m
        } else {
            0.0
        };
        let g0 = self.nominal_gap_m - w; // gap without expansion
        if self.target == MrTarget::FilledBlade || i == 0.0 {
            return (0.0, self.force_at_gap_n(i, g0));
        }
        let c = self.force_constant_n_m2_a2 * i * i;
        let kp = self.patch_stiffness_n_m;
        let max_wp = g0 - self.min_gap_m;
        if max_wp <= 0.0 {
            return (0.0, self.force_at_gap_n(i, g0));
        }
        // Newton from 0 on the concave h: iterates increase monotonically to the first root.
        let mut wp = 0.0_f64;
        for _ in 0..60 {
            let g = g0 - wp;
            let h = kp * wp - c / (g * g);
            let dh = kp - 2.0 * c / (g * g * g);
            if dh <= 0.0 {
                // Past the maximum of h with h < 0: no equilibrium, the bag snaps to the magnet.
                wp = max_wp;
                break;
            }
            let step = -h / dh;
            wp += step;
            if wp >= max_wp {
                wp = max_wp;
                break;
            }
            if step.abs() <= 1e-15 + 1e-12 * wp.abs() {
                break;
            }
        }
        (wp, self.force_at_gap_n(i, g0 - wp))
    }

    /// The magnet's pull at total current `current_a` (A) and blade displacement
    /// `displacement_m` (m, +w towards the magnet), without the contact force: electromagnet
    /// force (bag expansion solved, saturated), the part that reaches the blade, the gap and
    /// whether the blade touches the pole face. Finite for every finite input; currents are
    /// taken as `max(0)` ([`Self::clamp_current_a`]). The engine evaluates this every plant
    /// step.
    pub fn pull(&self, current_a: f64, displacement_m: f64) -> MagnetForce {
        let i = self.clamp_current_a(current_a);
        let w = if displacement_m.is_finite() {
            displacement_m
        } else {
            0.0
        };
        let (wp, f_lin) = self.expansion_and_force(i, w);
        let f = self.saturate(f_lin).0;
        let gap = self.nominal_gap_m - wp - w;
        let transmitted_n = self.transmission.factor(i) * f;
        MagnetForce {
            electromagnet_n: f,
            transmitted_n,
            contact_n: 0.0,
            on_blade_n: transmitted_n,
            gap_m: gap,
            patch_expansion_m: wp,
            in_contact: gap <= self.min_gap_m,
        }
    }

    /// Contact force (N, >= 0, pushing the blade away from the magnet) at gap `gap_m` and
    /// blade velocity `velocity_m_s` (+ closes the gap): a penalty spring on the penetration
    /// past the minimum gap, with damping only while compressing; 0 while the gap is open.
    pub fn contact_force_n(&self, gap_m: f64, velocity_m_s: f64) -> f64 {
        // NaN gaps count as open (no contact force).
        if gap_m.is_nan() || gap_m > self.min_gap_m {
            return 0.0;
        }
        let v = if velocity_m_s.is_finite() {
            velocity_m_s
        } else {
            0.0
        };
        let pen = self.min_gap_m - gap_m;
        (self.contact_stiffness_n_m * pen + self.contact_damping_n_s_m * v.max(0.0)).max(0.0)
    }

    /// Full force law at total current `current_a` (A), blade displacement `displacement_m`
    /// (m, +w towards the magnet) and velocity `velocity_m_s` (m/s, for contact damping):
    /// [`Self::pull`] plus [`Self::contact_force_n`].
    pub fn force(&self, current_a: f64, displacement_m: f64, velocity_m_s: f64) -> MagnetForce {
        let mut f = self.pull(current_a, displacement_m);
        if f.in_contact {
            f.contact_n = self.contact_force_n(f.gap_m, velocity_m_s);
            f.on_blade_n = f.transmitted_n - f.contact_n;
        }
        f
    }

    /// Net force on the blade along +w (N): transmitted magnet pull minus contact push.
    pub fn force_on_blade_n(&self, current_a: f64, displacement_m: f64, velocity_m_s: f64) -> f64 {
        self.force(current_a, displacement_m, velocity_m_s)
            .on_blade_n
    }

    /// The thesis's linearisation (3.2)/(3.5) of the bare law about `(i0, w0)`:
    /// `K_w = 2 k i0^2 / w0^3`, `K_i = 2 k i0 / w0^2` (no bag expansion, no transmission loss).
    pub fn linearize_thesis(&self, bias_current_a: f64) -> MagnetLinearization {
        let i0 = self.clamp_current_a(bias_current_a);
        let k = self.force_constant_n_m2_a2;
        let w0 = self.nominal_gap_m;
        MagnetLinearization {
            bias_current_a: i0,
            bias_displacement_m: 0.0,
            bias_force_n: k * i0 * i0 / (w0 * w0),
            k_w_n_m: 2.0 * k * i0 * i0 / (w0 * w0 * w0),
            k_i_n_a: 2.0 * k * i0 / (w0 * w0),
        }
    }

    /// Exact linearisation of the force on the blade `eta(I) f(I, w)` (with the bag expansion
    /// solved implicitly) about bias current `i0` and blade displacement `w_bias` (m):
    /// `df/dw = 2 f / (g - 2 f / k_p)`, `df/dI = 2 k I / (g (g - 2 f / k_p))` (implicit
    /// differentiation of `f g^2 = k I^2`, `g = w0 - f/k_p - w`), then the product rule with
    /// `eta`. Reduces to (3.2) for `k_p -> inf`, `eta = 1`.
    pub fn linearize(
        &self,
        bias_current_a: f64,
        bias_displacement_m: f64,
    ) -> Result<MagnetLinearization, ActuatorError> {
        let i0 = check_range("bias_current_a", bias_current_a, 0.0, 1e3, "A")?;
        let w = check_range("bias_displacement_m", bias_displacement_m, -1.0, 1.0, "m")?;
        let mf = self.force(i0, w, 0.0);
        if mf.in_contact {
            return Err(ActuatorError::GapClosed {
                gap_m: mf.gap_m,
                min_gap_m: self.min_gap_m,
            });
        }
        let g = mf.gap_m;
        // Unsaturated force of the law (for the patch it also loads the bag: g includes w_p).
        let f = self.force_constant_n_m2_a2 * i0 * i0 / (g * g);
        let (f_sat, ds) = self.saturate(f);
        let soft = match self.target {
            MrTarget::Patch => 2.0 * f / self.patch_stiffness_n_m,
            MrTarget::FilledBlade => 0.0,
        };
        let denom = g - soft;
        if denom <= 0.0 {
            // The bag is at its snap-through point: the stiffness is unbounded.
            return Err(ActuatorError::GapClosed {
                gap_m: g,
                min_gap_m: self.min_gap_m,
            });
        }
        let df_dw = ds * 2.0 * f / denom;
        let df_di = ds * 2.0 * self.force_constant_n_m2_a2 * i0 / (g * denom);
        let eta = self.transmission.factor(i0);
        let deta = self.transmission.derivative_per_a(i0);
        Ok(MagnetLinearization {
            bias_current_a: i0,
            bias_displacement_m: w,
            bias_force_n: eta * f_sat,
            k_w_n_m: eta * df_dw,
            k_i_n_a: deta * f_sat + eta * df_di,
        })
    }

    /// The bias current (A) at which the magnet's negative stiffness `K_w(i0)` (exact law,
    /// [`Self::linearize`] at w = 0) equals `critical_stiffness_n_m`, the blade's static
    /// stiffness at the magnet: the first crossing on a 400-point grid up to `max_current_a`
    /// (the driver's limit), refined by bisection; `None` if `K_w` stays below it for every
    /// current of the driver (stable for every bias). The one critical-current computation of
    /// the crate (`plant::MagnetDrive::critical_bias_current_a` calls it).
    pub fn critical_bias_current_a(
        &self,
        critical_stiffness_n_m: f64,
        max_current_a: f64,
    ) -> Option<f64> {
        if !(critical_stiffness_n_m.is_finite()
            && critical_stiffness_n_m > 0.0
            && max_current_a.is_finite()
            && max_current_a > 0.0)
        {
            return None;
        }
        let kw = |i: f64| self.linearize(i, 0.0).map_or(f64::INFINITY, |l| l.k_w_n_m);
        // K_w(i0) is not monotone once the iron saturates: find the first crossing on a grid,
        // then bisect inside that bracket.
        let steps = 400;
        let di = max_current_a / steps as f64;
        let mut bracket = None;
        for k in 1..=steps {
            if kw(k as f64 * di) >= critical_stiffness_n_m {
                bracket = Some(((k - 1) as f64 * di, k as f64 * di));
                break;
            }
        }
        let (mut lo, mut hi) = bracket?;
        for _ in 0..60 {
            let mid = 0.5 * (lo + hi);
            if kw(mid) < critical_stiffness_n_m {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        Some(0.5 * (lo + hi))
    }

    /// Closed form of the critical bias with the thesis's linearisation (3.2):
    /// `i0 = sqrt(K_crit w0^3 / (2 k))` (A).
    pub fn critical_bias_current_thesis_a(&self, critical_stiffness_n_m: f64) -> f64 {
        let w0 = self.nominal_gap_m;
        (critical_stiffness_n_m.max(0.0) * w0 * w0 * w0 / (2.0 * self.force_constant_n_m2_a2))
            .sqrt()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Least-squares k of f = k i^2 / w0^2 over Table 3.1's electromagnet column, closed form.
    fn fitted_k() -> f64 {
        let w0 = 1e-3;
        let (mut xy, mut xx) = (0.0, 0.0);
        for (i, _, fe) in TABLE_3_1 {
            let x = i * i / (w0 * w0);
            xy += x * fe;
            xx += x * x;
        }
        xy / xx
    }

    #[test]
    fn table_3_1_k_least_squares() {
        let k = fitted_k();
        assert!((k - 4.30e-7).abs() < 0.01e-7, "k = {k}");
        assert!((k - Electromagnet::patch().force_constant_n_m2_a2).abs() < 1e-13);
        for (i, _, fe) in TABLE_3_1 {
            let resid = (k * i * i / 1e-6 - fe) / fe;
            if i >= 1.0 {
                assert!(resid.abs() < 0.01, "i = {i}: residual {resid}");
            }
        }
        // Effective pole area from k = mu0 N^2 A / 4: about 36 mm^2 (docs/model.md §2).
        let a = Electromagnet::patch().effective_pole_area_m2();
        assert!((a - 36.3e-6).abs() < 0.2e-6, "A = {a}");
        let k_back = Electromagnet::force_constant_from_geometry(COIL_TURNS, a);
        assert!((k_back - k).abs() < 1e-12);
    }

    #[test]
    fn table_3_1_comparison_rows() {
        let rows = table_3_1_comparison(&Electromagnet::patch());
        assert_eq!(rows.len(), 10);
        for r in rows.iter().filter(|r| r.current_a >= 1.0) {
            assert!((r.model_electromagnet_n / r.thesis_electromagnet_n - 1.0).abs() < 0.01);
            assert!((r.model_transmitted_n / r.thesis_transmitted_n - 1.0).abs() < 0.05);
        }
    }

    #[test]
    fn table_3_1_reproduced_by_full_model() {
        for m in [Electromagnet::patch(), Electromagnet::filled_blade()] {
            for (i, ft, fe) in TABLE_3_1 {
                let f = m.force(i, 0.0, 0.0);
                if i >= 1.0 {
                    let e1 = (f.electromagnet_n - fe) / fe;
                    let e2 = (f.transmitted_n - ft) / ft;
                    assert!(e1.abs() < 0.01, "{:?} i={i}: electromagnet {e1}", m.target);
                    assert!(e2.abs() < 0.05, "{:?} i={i}: transmitted {e2}", m.target);
                }
            }
        }
    }

    #[test]
    fn transmission_loss_grows_from_17_to_35_percent() {
        let t = Transmission::default();
        assert!(((1.0 - t.factor(0.5)) - 0.196).abs() < 0.03);
        assert!(((1.0 - t.factor(5.0)) - 0.347).abs() < 0.01);
        let mut prev = t.factor(0.0);
        for k in 1..=170 {
            let e = t.factor(k as f64 * 0.1);
            assert!(e <= prev + 1e-15);
            prev = e;
        }
        let h = 1e-6;
        for i in [0.5, 2.0, 2.23, 3.0] {
            let fd = (t.factor(i + h) - t.factor(i - h)) / (2.0 * h);
            assert!((fd - t.derivative_per_a(i)).abs() < 1e-7);
        }
    }

    #[test]
    fn force_scales_as_inverse_gap_squared() {
        let m = Electromagnet::filled_blade();
        let f1 = m.force_at_gap_n(3.0, 1e-3);
        let m = Electromagnet {
            saturation_force_n: None,
            ..m
        };
        for g in [0.5e-3, 2e-3, 4e-3] {
            let f = m.force_at_gap_n(3.0, g);
            assert!((f / f1 - (1e-3 / g).powi(2)).abs() < 1e-12);
        }
        // Through the blade displacement: gap w0 - w.
        let f = m.force(3.0, 0.5e-3, 0.0).electromagnet_n;
        assert!((f / f1 - 4.0).abs() < 1e-12);
        // Patch: the expansion makes the force slightly larger than the rigid law.
        let p = Electromagnet::patch().force(3.0, 0.0, 0.0);
        assert!(p.patch_expansion_m > 0.0 && p.patch_expansion_m < 1e-6);
        assert!(p.electromagnet_n > f1);
        let g = p.gap_m;
        assert!((p.electromagnet_n - m.force_constant_n_m2_a2 * 9.0 / (g * g)).abs() < 1e-4);
        assert!((p.patch_expansion_m * 1e7 - p.electromagnet_n).abs() < 1e-4);
    }

    #[test]
    fn magnet_only_pulls() {
        let m = Electromagnet::patch();
        assert_eq!(m.force(-3.0, 0.0, 0.0).electromagnet_n, 0.0);
        assert_eq!(m.force(f64::NAN, 0.0, 0.0).electromagnet_n, 0.0);
        for i in [0.0, 1.0, 17.0, 50.0] {
            assert!(m.force(i, 0.0, 0.0).on_blade_n >= 0.0);
        }
    }

    #[test]
    fn no_nan_for_any_current_and_displacement() {
        for m in [Electromagnet::patch(), Electromagnet::filled_blade()] {
            for ki in 0..=68 {
                let i = ki as f64 * 0.25;
                for kw in -40..=60 {
                    let w = kw as f64 * 2.5e-5; // -1 mm .. +1.5 mm (through the magnet face)
                    for v in [-1.0, 0.0, 1.0] {
                        let f = m.force(i, w, v);
                        assert!(f.on_blade_n.is_finite() && f.electromagnet_n.is_finite());
                        assert!(f.electromagnet_n <= m.force_at_gap_n(17.0, m.min_gap_m) + 1e-9);
                    }
                }
            }
            assert!(
                m.force(17.0, f64::INFINITY, f64::NAN)
                    .on_blade_n
                    .is_finite()
            );
        }
    }

    #[test]
    fn saturation_caps_the_force_smoothly() {
        let m = Electromagnet::filled_blade();
        let fs = m.saturation_force_n.expect("default saturates");
        assert!((fs - 65.0).abs() < 0.1, "{fs}");
        let f17 = m.force(17.0, 0.0, 0.0).electromagnet_n;
        let lin = m.force_at_gap_n(17.0, 1e-3);
        assert!(f17 < fs && f17 < lin && f17 > 0.8 * fs, "{f17}");
        // Negligible inside Table 3.1.
        let f5 = m.force(5.0, 0.0, 0.0).electromagnet_n;
        assert!((f5 / m.force_at_gap_n(5.0, 1e-3) - 1.0).abs() < 3e-4);
        // Linearisation at high current still matches finite differences.
        let lin = m.linearize(10.0, 0.1e-3).expect("open gap");
        let h = 1e-8;
        let fd = (m.force_on_blade_n(10.0, 0.1e-3 + h, 0.0)
            - m.force_on_blade_n(10.0, 0.1e-3 - h, 0.0))
            / (2.0 * h);
        assert!(
            (fd / lin.k_w_n_m - 1.0).abs() < 1e-5,
            "{fd} vs {}",
            lin.k_w_n_m
        );
    }

    #[test]
    fn contact_pushes_back() {
        let m = Electromagnet::filled_blade();
        let touching = m.force(2.0, 0.99e-3, 0.0);
        assert!(touching.in_contact);
        assert!((touching.contact_n - 1e6 * (0.99e-3 - 0.95e-3)).abs() < 1e-9);
        // At 0 A, pushing into the magnet gives a net push away.
        assert!(m.force(0.0, 1.2e-3, 0.0).on_blade_n < 0.0);
        // Damping only while closing.
        assert!(m.force(0.0, 1.0e-3, 0.1).contact_n > m.force(0.0, 1.0e-3, -0.1).contact_n);
        assert!(m.force(0.0, 1.0e-3, -10.0).contact_n >= 0.0);
    }

    #[test]
    fn linearisation_matches_finite_differences() {
        for m in [Electromagnet::patch(), Electromagnet::filled_blade()] {
            for (i0, w) in [(1.0, 0.0), (2.0, 0.0), (3.0, 0.1e-3), (4.5, -0.2e-3)] {
                let lin = m.linearize(i0, w).expect("open gap");
                let hw = 1e-8;
                let hi = 1e-5;
                let f = |i: f64, w: f64| m.force(i, w, 0.0).on_blade_n;
                let kw = (f(i0, w + hw) - f(i0, w - hw)) / (2.0 * hw);
                let ki = (f(i0 + hi, w) - f(i0 - hi, w)) / (2.0 * hi);
                assert!(
                    (kw - lin.k_w_n_m).abs() < 1e-5 * lin.k_w_n_m,
                    "{kw} vs {}",
                    lin.k_w_n_m
                );
                assert!(
                    (ki - lin.k_i_n_a).abs() < 1e-5 * lin.k_i_n_a.abs(),
                    "{ki} vs {}",
                    lin.k_i_n_a
                );
            }
        }
        // The thesis's closed form (3.2) is the derivative of the bare law k I^2/(w0-w)^2.
        let bare = Electromagnet {
            transmission: Transmission::lossless(),
            saturation_force_n: None,
            ..Electromagnet::filled_blade()
        };
        let th = bare.linearize_thesis(3.0);
        let ex = bare.linearize(3.0, 0.0).expect("open gap");
        assert!((th.k_w_n_m - ex.k_w_n_m).abs() < 1e-9 * th.k_w_n_m);
        assert!((th.k_i_n_a - ex.k_i_n_a).abs() < 1e-9 * th.k_i_n_a);
        let k = bare.force_constant_n_m2_a2;
        assert!((th.k_w_n_m - 2.0 * k * 9.0 / 1e-9).abs() < 1e-6);
        let h = 1e-9;
        let fd =
            (bare.force_at_gap_n(3.0, 1e-3 - h) - bare.force_at_gap_n(3.0, 1e-3 + h)) / (2.0 * h);
        assert!((fd - th.k_w_n_m).abs() < 1e-4 * th.k_w_n_m);
    }

    #[test]
    fn linearise_in_contact_is_an_error() {
        let m = Electromagnet::patch();
        assert!(matches!(
            m.linearize(2.0, 0.98e-3),
            Err(ActuatorError::GapClosed { .. })
        ));
        assert!(m.linearize(-1.0, 0.0).is_err());
    }

    #[test]
    fn critical_bias_closed_form_and_bisection() {
        let bare = Electromagnet {
            transmission: Transmission::lossless(),
            saturation_force_n: None,
            ..Electromagnet::filled_blade()
        };
        let kc = 13_369.0;
        let closed = bare.critical_bias_current_thesis_a(kc);
        let bis = bare.critical_bias_current_a(kc, 17.0).expect("reachable");
        assert!((closed - bis).abs() < 1e-9, "{closed} vs {bis}");
        // With transmission losses more current is needed.
        let lossy = Electromagnet::filled_blade()
            .critical_bias_current_a(kc, 17.0)
            .expect("reachable");
        assert!(lossy > closed);
        assert!(bare.critical_bias_current_a(1e12, 17.0).is_none());
    }

    #[test]
    fn serde_rejects_unknown_fields_and_fills_defaults() {
        let m: Electromagnet = serde_json::from_str(r#"{"position_m": 0.3}"#).expect("valid");
        assert_eq!(m.position_m, 0.3);
        assert_eq!(m.nominal_gap_m, 1e-3);
        assert!(serde_json::from_str::<Electromagnet>(r#"{"gap": 1}"#).is_err());
        let bad = Electromagnet {
            min_gap_m: 2e-3,
            ..Electromagnet::patch()
        };
        assert!(
            bad.validate()
                .unwrap_err()
                .to_string()
                .contains("min_gap_m")
        );
        assert!(Electromagnet::patch().validate().is_ok());
    }
}
