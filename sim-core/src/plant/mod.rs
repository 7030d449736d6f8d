//! Plant assembly: blade + actuator + sensor + disturbance input. [`PlantModel`] is the one
//! physical model the engine steps; [`build_plant`] linearises it into the state-space model
//! for control design (thesis eqs 5.4 to 5.8, with the magnet's linearisation 3.2 / 3.5).
//!
//! Linear plant, per retained mode `n` (mass-normalised shapes `psi_n`, scaled states
//! `s_n = omega_n q_n`, `v_n = q_n'`; docs/model.md §5):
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
//!   control current `i_c` about the bias `i0`. `K_w` and `K_i` are the exact derivatives of the
//!   force the engine applies ([`crate::actuator::Electromagnet::pull`]). The negative stiffness
//!   couples the modes (the modal stiffness is `Omega^2 - K_w psi(x_m) psi(x_m)^T`).
//! - Square-law command (a magnet without bias, the switching LQG of section 5.6): the
//!   controller's `u` drives the coil with `i = (g / w0) sqrt(2 i_d u)`, whose force
//!   `2 eta k i_d u / w0^2` is linear in `u` at any gap: `K_w = 0`, `K_i = 2 eta(0) k i_d / w0^2`.
//! - PZT: `b_n = (-e31 b_p z_m) (psi_n'(l2) - psi_n'(l1))` per volt (5.2), no coil.
//! - Disturbance: a force `F_d` (N) spread uniformly over the last `L_N` of the blade (the
//!   nozzle load, Figure 5.14's a1..a2): `d_n` = mean of `psi_n` over the span.
//!
//! Inputs `[u, F_d]`, output `[y]`: the [`DesignPlant`] the synthesis expects.
//!
//! Linearisation point: `w = 0` at the nominal gap `w0`, as the thesis linearises about
//! `(i0, w0)`; read as "the 1 mm gap is set with the bias current and the steady load on", so
//! `w` is measured from that static equilibrium (the engine's convention too).
//! [`Plant::bias_static_deflection_m`] reports how far the bias force would pull a blade whose
//! gap was set with the magnet off.

mod linear;
pub use linear::LinearModes;
mod model;

pub use model::{
    ActuatorModel, Geometry, MagnetDrive, ModalPoints, PlantModel, distributed_force_input,
};

use serde::{Deserialize, Serialize};
use thiserror::Error;

use crate::actuator::{
    ActuatorError, ActuatorKind, Coil, Electromagnet, MagnetLinearization, PztPatch, SensorParams,
};
use crate::blade::{
    BladeConfig, BladeError, BladeParams, BladeSpec, FULL_ORDER_MAX_FREQ_HZ, ModalModel, ParamSet,
};
use crate::lti::{ControlError, StateSpace};
use crate::validate::{RangeError, check_range};

/// Design current `i_d` of the square-law command of a magnet without bias (the switching
/// LQG of section 5.6): `i = (g / w0) sqrt(2 i_d u)`. Any positive value gives the same loop
/// (it scales `u`); assumed 2 A, the middle of Table 3.1's range.
pub const SQUARE_LAW_DESIGN_CURRENT_A: f64 = 2.0;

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
    /// The modal description is inconsistent (the message says which vector).
    #[error("modal model: {0}")]
    Modal(String),
    /// The PZT patch lies within one rigid element of the lumped model, whose slope is the
    /// same at both ends: no moment pair reaches the blade.
    #[error(
        "the PZT patch ({start_m:.3} to {end_m:.3} m) lies within one element ({element_m:.4} m long) \
         of the lumped model with {elements} elements: its moment pair does not act on rigid \
         elements; use at least {needed} elements (blade.elements)"
    )]
    PatchWithinElement {
        /// Patch start, m.
        start_m: f64,
        /// Patch end, m.
        end_m: f64,
        /// Element length, m.
        element_m: f64,
        /// Elements of the model.
        elements: usize,
        /// The fewest elements that put an element boundary inside the patch.
        needed: usize,
    },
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
    /// range, below the critical bias at the default magnet position (4.00 A).
    pub bias_current_a: f64,
    /// Square-law command at this design current `i_d` (A): the controller's `u` drives the
    /// coil with `i = (g / w0) sqrt(2 i_d u)` (a magnet without bias, section 5.6; see the
    /// module docs). `None`: `u` is the control current about the bias.
    pub square_law_current_a: Option<f64>,
    /// Load length `L_N` at the tip over which the disturbance acts (m). Assumed 50 mm
    /// (docs/model.md §3).
    pub load_length_m: f64,
    /// Include the coil's first-order lag (one extra state).
    pub coil_lag: bool,
    /// Magnet linearisation.
    pub linearization: Linearization,
    /// Modes of the reduced model (2, section 2.1.1).
    pub reduced_modes: usize,
    /// Upper frequency of the full model (Hz): 1 kHz (docs/model.md §1).
    pub max_freq_hz: f64,
    /// The structural model: `None` the equivalent beam (section 2.1), `Some(N)` the lumped
    /// model with N rigid elements (section 2.2; the thesis uses 7), 2 to
    /// [`crate::blade::MAX_ELEMENTS`].
    pub lumped_elements: Option<usize>,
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
            square_law_current_a: None,
            load_length_m: 0.05,
            coil_lag: true,
            linearization: Linearization::Exact,
            reduced_modes: 2,
            max_freq_hz: FULL_ORDER_MAX_FREQ_HZ,
            lumped_elements: None,
        }
    }

    /// The actuator that drives a blade configuration (`None` for the bare hollow blade).
    pub fn actuator_for(blade: BladeConfig) -> Option<ActuatorKind> {
        match blade {
            BladeConfig::Hollow => None,
            BladeConfig::MrFilled => Some(ActuatorKind::MrFilled),
            BladeConfig::MrPatch => Some(ActuatorKind::MrPatch),
            BladeConfig::PztPatch => Some(ActuatorKind::Pzt),
        }
    }

    /// The plant of a blade configuration with its own actuator (none for the hollow blade).
    pub fn for_blade(blade: BladeConfig) -> Self {
        Self::new(
            blade,
            Self::actuator_for(blade).unwrap_or(ActuatorKind::None),
        )
    }

    /// The blade configuration that goes with an actuator by default.
    pub fn default_blade_for(actuator: ActuatorKind) -> BladeConfig {
        match actuator {
            ActuatorKind::MrPatch => BladeConfig::MrPatch,
            ActuatorKind::MrFilled => BladeConfig::MrFilled,
            ActuatorKind::Pzt => BladeConfig::PztPatch,
            ActuatorKind::None => BladeConfig::Hollow,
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
            self.coil.max_current_a,
            "A",
        )?;
        if let Some(i_d) = self.square_law_current_a {
            check_range(
                "square_law_current_a",
                i_d,
                1e-3,
                self.coil.max_current_a,
                "A",
            )?;
        }
        check_range("load_length_m", self.load_length_m, 0.0, l, "m")?;
        check_range("reduced_modes", self.reduced_modes as f64, 1.0, 20.0, "")?;
        check_range("max_freq_hz", self.max_freq_hz, 1.0, 1e5, "Hz")?;
        if let Some(n) = self.lumped_elements {
            check_range(
                "lumped_elements",
                n as f64,
                2.0,
                crate::blade::MAX_ELEMENTS as f64,
                "",
            )?;
        }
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

/// Builds the linear plant of `spec` at `order`: [`PlantModel::linearize`] of its model.
pub fn build_plant(spec: &PlantSpec, order: Order) -> Result<Plant, PlantError> {
    PlantModel::new(spec)?.linearize(order)
}

/// The reduced (design) and full (validation) plants of `spec`.
pub fn design_plants(spec: &PlantSpec) -> Result<(Plant, Plant), PlantError> {
    let model = PlantModel::new(spec)?;
    Ok((
        model.linearize(Order::Reduced)?,
        model.linearize(Order::Full)?,
    ))
}

/// The plant a controller is designed on and evaluated on. Both systems: inputs
/// `[u (actuator command), d (disturbance force, N)]`, one output `y` (measured displacement, m).
#[derive(Debug, Clone)]
pub struct DesignPlant {
    /// Reduced (design) model, usually 2 modes.
    pub reduced: StateSpace,
    /// Full-order (evaluation) model.
    pub full: StateSpace,
    /// Indices of reduced-model states that are velocities (switching LQG split, 5.21).
    pub velocity_states: Vec<usize>,
}

impl DesignPlant {
    /// The reduced and full-order plants of `spec`.
    pub fn new(spec: &PlantSpec) -> Result<Self, PlantError> {
        Self::of_model(&PlantModel::new(spec)?)
    }

    /// The reduced and full-order linearisations of `model`.
    pub fn of_model(model: &PlantModel) -> Result<Self, PlantError> {
        let r = model.linearize(Order::Reduced)?;
        let f = model.linearize(Order::Full)?;
        Ok(Self {
            reduced: r.ss,
            full: f.ss,
            velocity_states: r.velocity_states,
        })
    }
}

#[cfg(test)]
mod tests;
