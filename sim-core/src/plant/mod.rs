//! Plant assembly: blade + actuator + sensor + disturbance input, as a linear state-space model
//! for control design (thesis eqs 5.4 to 5.8, with the magnet's linearisation 3.2 / 3.5), and
//! the per-step pieces the nonlinear simulation needs.
//!
//! Linear plant, per retained mode `n` (mass-normalised shapes `psi_n`, scaled states
//! `s_n = omega_n q_n`, `v_n = q_n'`; MODEL-NOTES section 5):
//!
//! ```text
//! s_n' = omega_n v_n
//! v_n' = -omega_n s_n - 2 zeta_n omega_n v_n + K_w psi_n(x_m) sum_j psi_j(x_m) s_j / omega_j
//!        + b_n u + d_n F_d
//! y    = sum_n psi_n(x_s) s_n / omega_n                         (m, at the optical sensor)
//! ```
//!
//! - Electromagnet: `b_n = K_i psi_n(x_m)` acting on the coil current `i` (A); with the coil
//!   lag an extra state `i' = (u - i) / tau` (`tau = L/R` = 1.6 ms), else `i = u`. `u` is the
//!   control current `i_c` about the bias `i0`. The negative stiffness `K_w` couples the modes
//!   (the modal stiffness is `Omega^2 - K_w psi(x_m) psi(x_m)^T`), in the reduced model too.
//! - PZT: `b_n = (-e31 b_p z_m) (psi_n'(l2) - psi_n'(l1))` per volt (5.2), no coil.
//! - Disturbance: a force `F_d` (N) spread uniformly over the last `L_N` of the blade (the
//!   nozzle load, Figure 5.14's a1..a2): `d_n` = mean of `psi_n` over the span.
//!
//! Inputs `[u, F_d]`, output `[y]`: what `control::synthesis::DesignPlant` expects.
//!
//! Linearisation point: `w = 0` at the nominal gap `w0`, as the thesis linearises about
//! `(i0, w0)`; read as "the 1 mm gap is set with the bias current and the steady load on", so
//! `w` is measured from that static equilibrium (the simulation's convention too).
//! [`Plant::bias_static_deflection_m`] reports how far the bias force would pull a blade whose
//! gap was set with the magnet off.

use nalgebra::{DMatrix, SymmetricEigen};
use serde::{Deserialize, Serialize};
use thiserror::Error;

use crate::actuator::{
    ActuatorError, ActuatorKind, Coil, Electromagnet, MagnetLinearization, PztPatch, SensorParams,
};
use crate::blade::{
    BladeConfig, BladeError, BladeParams, BladeSpec, FULL_ORDER_MAX_FREQ_HZ, ModalModel, ParamSet,
    beam_model,
};
use crate::control::{ControlError, StateSpace};
use crate::validate::{RangeError, check_range};

/// Errors of the plant assembly.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum PlantError {
    /// A parameter out of range.
    #[error(transparent)]
    Range(#[from] RangeError),
    /// From the blade model.
    #[error(transparent)]
    Blade(#[from] BladeError),
    /// From the actuator model.
    #[error(transparent)]
    Actuator(#[from] ActuatorError),
    /// From the state-space constructor.
    #[error(transparent)]
    Control(#[from] ControlError),
}

/// Model order of the plant (section 2.1.1).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum Order {
    /// Every mode below 1 kHz.
    #[default]
    Full,
    /// The first `reduced_modes` modes (2, as the thesis designs).
    Reduced,
}

/// Which linearisation of the magnet the plant uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum Linearization {
    /// Derivatives of the force that the nonlinear simulation applies to the blade
    /// (transmission loss of Table 3.1 and bag expansion included), so design and simulation
    /// agree.
    #[default]
    Exact,
    /// The thesis's (3.2)/(3.5): `K_w = 2 k i0^2 / w0^3`, `K_i = 2 k i0 / w0^2`.
    Thesis,
}

/// Everything that defines a plant (serde: snake_case, unknown fields rejected).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields, default)]
pub struct PlantSpec {
    /// The blade (configuration, parameter set, damping, ...).
    pub blade: BladeSpec,
    /// Which actuator drives the blade.
    pub actuator: ActuatorKind,
    /// Electromagnet (used by `mr-patch` and `mr-filled`; its `target` follows `actuator`).
    pub magnet: Electromagnet,
    /// Coil and current driver.
    pub coil: Coil,
    /// PZT electrical data (d31, capacitance, limits); its geometry and `E_p` are taken from
    /// the blade's `PztPatchParams` so that the moment and the added mass/stiffness agree.
    pub pzt: PztPatch,
    /// Optical displacement sensor (position; its noise is not part of the linear plant).
    pub sensor: SensorParams,
    /// Bias current `i0` (A). Assumed 2 A: the thesis gives none; middle of Table 3.1's
    /// range, below the critical bias at the default magnet position (about 3.9 A).
    pub bias_current_a: f64,
    /// Load length `L_N` at the tip over which the disturbance acts (m). Assumed 50 mm
    /// (MODEL-NOTES section 3).
    pub load_length_m: f64,
    /// Include the coil's first-order lag (one extra state).
    pub coil_lag: bool,
    /// Magnet linearisation.
    pub linearization: Linearization,
    /// Modes of the reduced model (2, section 2.1.1).
    pub reduced_modes: usize,
    /// Upper frequency of the full model (Hz): 1 kHz (MODEL-NOTES section 1).
    pub max_freq_hz: f64,
}

impl Default for PlantSpec {
    fn default() -> Self {
        Self::new(BladeConfig::MrPatch, ActuatorKind::MrPatch)
    }
}

/// A linear plant and what was computed to build it.
#[derive(Debug, Clone)]
pub struct Plant {
    /// `x' = A x + B [u, F_d]`, `y = C x` (continuous).
    pub ss: StateSpace,
    /// The modal model used (already truncated for the reduced order).
    pub modes: ModalModel,
    /// Indices of the velocity states `q_n'` (for the switching LQG split, 5.21).
    pub velocity_states: Vec<usize>,
    /// The magnet's linearisation at the bias (MR actuators only).
    pub magnet: Option<MagnetLinearization>,
    /// Position of the actuator (m): magnet position, or the PZT patch centre.
    pub actuator_position_m: f64,
    /// Static stiffness of the blade at the magnet `1 / sum psi_n^2 / omega_n^2` (N/m) from the
    /// full model: the negative stiffness at which the open loop becomes unstable.
    pub critical_stiffness_n_m: Option<f64>,
    /// Bias current above which the linearised open loop is unstable, exact linearisation (A);
    /// `None` if stable for every current of the driver.
    pub critical_bias_current_a: Option<f64>,
    /// The same with the thesis's linearisation (3.2), closed form (A).
    pub critical_bias_current_thesis_a: Option<f64>,
    /// Smallest eigenvalue of the modal stiffness `Omega^2 - K_w psi psi^T` (rad^2/s^2); the
    /// open loop is statically unstable if negative.
    pub min_stiffness_eigenvalue_rad2_s2: f64,
    /// Static deflection at the magnet caused by the bias force (m), with the negative
    /// stiffness: `F0 c / (1 - K_w c)`, `c` the compliance there (the thesis linearises at 0).
    pub bias_static_deflection_m: f64,
}

impl Plant {
    /// `true` if the linearised open loop is statically stable.
    pub fn open_loop_stable(&self) -> bool {
        self.min_stiffness_eigenvalue_rad2_s2 > 0.0
    }
}

/// 5-point Gauss-Legendre nodes and weights on [-1, 1].
const GAUSS5: [(f64, f64); 5] = [
    (0.0, 0.568_888_888_888_888_9),
    (-0.538_469_310_105_683_1, 0.478_628_670_499_366_5),
    (0.538_469_310_105_683_1, 0.478_628_670_499_366_5),
    (-0.906_179_845_938_664, 0.236_926_885_056_189_08),
    (0.906_179_845_938_664, 0.236_926_885_056_189_08),
];

/// Mean of `psi_n` over `[a1, a2]` for every mode (modal force per N spread uniformly).
pub fn distributed_force_input(model: &ModalModel, a1_m: f64, a2_m: f64) -> Vec<f64> {
    let (mid, half) = (0.5 * (a1_m + a2_m), 0.5 * (a2_m - a1_m));
    (0..model.n_modes())
        .map(|n| {
            if half <= 0.0 {
                return model.shape(n, a2_m);
            }
            // Two panels of 5-point Gauss: exact enough for the smooth low modes.
            let mut s = 0.0;
            for (c, h) in [
                (mid - 0.5 * half, 0.5 * half),
                (mid + 0.5 * half, 0.5 * half),
            ] {
                for (xi, wi) in GAUSS5 {
                    s += wi * h * model.shape(n, c + h * xi);
                }
            }
            s / (2.0 * half)
        })
        .collect()
}

/// Static stiffness of the blade at `x_m` (N/m): `1 / sum psi_n(x)^2 / omega_n^2`, the
/// critical negative stiffness of a magnet there.
pub fn critical_stiffness_n_m(model: &ModalModel, x_m: f64) -> f64 {
    let c = model.static_compliance_m_n(x_m, x_m);
    if c > 0.0 { 1.0 / c } else { f64::INFINITY }
}

impl PlantSpec {
    /// Defaults for a blade configuration and an actuator.
    pub fn new(blade: BladeConfig, actuator: ActuatorKind) -> Self {
        let magnet = Electromagnet::for_kind(actuator).unwrap_or_default();
        Self {
            blade: BladeSpec::new(blade, ParamSet::Calibrated),
            actuator,
            magnet,
            coil: Coil::default(),
            pzt: PztPatch::default(),
            sensor: SensorParams::default(),
            bias_current_a: 2.0,
            load_length_m: 0.05,
            coil_lag: true,
            linearization: Linearization::Exact,
            reduced_modes: 2,
            max_freq_hz: FULL_ORDER_MAX_FREQ_HZ,
        }
    }

    /// The blade configuration that goes with an actuator by default.
    pub fn default_blade_for(actuator: ActuatorKind) -> BladeConfig {
        match actuator {
            ActuatorKind::MrPatch => BladeConfig::MrPatch,
            ActuatorKind::MrFilled => BladeConfig::MrFilled,
            ActuatorKind::Pzt => BladeConfig::PztPatch,
        }
    }

    /// The magnet as used: its `target` follows the actuator kind.
    pub fn effective_magnet(&self) -> Electromagnet {
        let mut m = self.magnet;
        m.target = match self.actuator {
            ActuatorKind::MrFilled => crate::actuator::MrTarget::FilledBlade,
            _ => crate::actuator::MrTarget::Patch,
        };
        m
    }

    /// The PZT patch as used: electrical data of `self.pzt`, geometry and `E_p` of the blade.
    pub fn effective_pzt(&self) -> PztPatch {
        pzt_from_blade(&self.pzt, &self.blade.parameters())
    }

    /// Checks every field.
    pub fn validate(&self) -> Result<(), PlantError> {
        self.blade.validate()?;
        let l = self.blade.parameters().length_m;
        let m = self.effective_magnet();
        m.validate()?;
        check_range("magnet.position_m", m.position_m, 0.0, l, "m")?;
        self.coil.validate()?;
        self.effective_pzt().validate(l)?;
        self.sensor.validate()?;
        check_range("sensor.position_m", self.sensor.position_m, 0.0, l, "m")?;
        check_range(
            "bias_current_a",
            self.bias_current_a,
            0.0,
            m.max_current_a,
            "A",
        )?;
        check_range("load_length_m", self.load_length_m, 0.0, l, "m")?;
        check_range("reduced_modes", self.reduced_modes as f64, 1.0, 20.0, "")?;
        check_range("max_freq_hz", self.max_freq_hz, 1.0, 1e5, "Hz")?;
        Ok(())
    }
}

/// A PZT patch with the electrical data of `electrical` and the geometry/`E_p` of the blade.
pub fn pzt_from_blade(electrical: &PztPatch, blade: &BladeParams) -> PztPatch {
    let g = &blade.pzt_patch;
    PztPatch {
        length_m: g.length_m,
        width_m: g.width_m,
        thickness_m: g.thickness_m,
        start_m: g.start_m,
        youngs_modulus_pa: g.youngs_modulus_pa,
        density_kg_m3: g.density_kg_m3,
        blade_thickness_m: 2.0 * blade.half_thickness_m,
        ..*electrical
    }
}

/// Builds the linear plant of `spec` at `order`.
pub fn build_plant(spec: &PlantSpec, order: Order) -> Result<Plant, PlantError> {
    spec.validate()?;
    let full = beam_model(&spec.blade, spec.max_freq_hz)?;
    let model = match order {
        Order::Full => full.clone(),
        Order::Reduced => full.truncate(spec.reduced_modes.min(full.n_modes())),
    };
    let nm = model.n_modes();
    let l = model.length_m;
    let is_mr = spec.actuator != ActuatorKind::Pzt;
    let magnet = spec.effective_magnet();
    let x_m = magnet.position_m;

    let lin = if is_mr {
        Some(match spec.linearization {
            Linearization::Exact => magnet.linearize(spec.bias_current_a, 0.0)?,
            Linearization::Thesis => magnet.linearize_thesis(spec.bias_current_a),
        })
    } else {
        None
    };
    let k_w = lin.map_or(0.0, |l| l.k_w_n_m);
    let coil_state = is_mr && spec.coil_lag;
    let n = 2 * nm + usize::from(coil_state);

    let omega = &model.omega_rad_s;
    let psi_m: Vec<f64> = model.force_input(x_m);
    let psi_s: Vec<f64> = model.force_input(spec.sensor.position_m);
    let (a1, a2) = ((l - spec.load_length_m).max(0.0), l);
    let d_in = distributed_force_input(&model, a1, a2);
    let pzt = spec.effective_pzt();
    let b_u: Vec<f64> = if is_mr {
        let k_i = lin.map_or(0.0, |l| l.k_i_n_a);
        psi_m.iter().map(|p| k_i * p).collect()
    } else {
        let (l1, l2) = pzt.ends_m();
        model
            .moment_pair_input(l1, l2)
            .iter()
            .map(|dp| pzt.moment_per_volt_n_m_v() * dp)
            .collect()
    };

    let mut a = DMatrix::zeros(n, n);
    let mut b = DMatrix::zeros(n, 2);
    let mut c = DMatrix::zeros(1, n);
    for i in 0..nm {
        let (w, z) = (omega[i], model.zeta[i]);
        a[(2 * i, 2 * i + 1)] = w;
        a[(2 * i + 1, 2 * i)] = -w;
        a[(2 * i + 1, 2 * i + 1)] = -2.0 * z * w;
        for j in 0..nm {
            a[(2 * i + 1, 2 * j)] += k_w * psi_m[i] * psi_m[j] / omega[j];
        }
        if coil_state {
            a[(2 * i + 1, n - 1)] = b_u[i];
        } else {
            b[(2 * i + 1, 0)] = b_u[i];
        }
        b[(2 * i + 1, 1)] = d_in[i];
        c[(0, 2 * i)] = psi_s[i] / w;
    }
    if coil_state {
        let tau = spec.coil.time_constant_s();
        a[(n - 1, n - 1)] = -1.0 / tau;
        b[(n - 1, 0)] = 1.0 / tau;
    }
    let d = DMatrix::zeros(1, 2);
    let mut state_names: Vec<String> = (1..=nm)
        .flat_map(|k| [format!("wq{k}"), format!("q{k}dot")])
        .collect();
    if coil_state {
        state_names.push("coil_current_a".to_owned());
    }
    let input_u = if is_mr {
        "control_current_a"
    } else {
        "pzt_voltage_v"
    };
    let names: Vec<&str> = state_names.iter().map(String::as_str).collect();
    let ss = StateSpace::new(a, b, c, d, None)?.with_names(
        &[input_u, "disturbance_force_n"],
        &["sensor_displacement_m"],
        &names,
    )?;

    // Static stability: smallest eigenvalue of Omega^2 - K_w psi psi^T (retained modes).
    let k_mat = DMatrix::from_fn(nm, nm, |i, j| {
        let diag = if i == j { omega[i] * omega[i] } else { 0.0 };
        diag - k_w * psi_m[i] * psi_m[j]
    });
    let min_eig = SymmetricEigen::new(k_mat)
        .eigenvalues
        .iter()
        .copied()
        .fold(f64::INFINITY, f64::min);

    let (k_crit, i_crit, i_crit_thesis, defl) = if is_mr {
        let kc = critical_stiffness_n_m(&full, x_m);
        let compliance = 1.0 / kc;
        let f0 = lin.map_or(0.0, |l| l.bias_force_n);
        let denom = 1.0 - k_w * compliance;
        let defl = if denom > 0.0 {
            f0 * compliance / denom
        } else {
            f64::INFINITY
        };
        (
            Some(kc),
            magnet.critical_bias_current_a(kc),
            Some(magnet.critical_bias_current_thesis_a(kc)),
            if defl.is_finite() { defl } else { f64::MAX },
        )
    } else {
        (None, None, None, 0.0)
    };

    Ok(Plant {
        ss,
        modes: model,
        velocity_states: (0..nm).map(|k| 2 * k + 1).collect(),
        magnet: lin,
        actuator_position_m: if is_mr {
            x_m
        } else {
            let (l1, l2) = pzt.ends_m();
            0.5 * (l1 + l2)
        },
        critical_stiffness_n_m: k_crit,
        critical_bias_current_a: i_crit,
        critical_bias_current_thesis_a: i_crit_thesis,
        min_stiffness_eigenvalue_rad2_s2: min_eig,
        bias_static_deflection_m: defl,
    })
}

/// The reduced (design) and full (validation) plants of `spec`.
pub fn design_plants(spec: &PlantSpec) -> Result<(Plant, Plant), PlantError> {
    Ok((
        build_plant(spec, Order::Reduced)?,
        build_plant(spec, Order::Full)?,
    ))
}

#[cfg(test)]
mod tests;
