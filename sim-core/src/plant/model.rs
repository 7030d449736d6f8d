//! The one physical model of a run: the blade's modes, the values of the mode shapes at the
//! points where forces act and displacements are read, the actuator's laws and the sensor.
//!
//! The engine (`crate::sim`) steps exactly this model, and the linear design plant
//! ([`PlantModel::linearize`]) is its linearisation at the run's operating point: the bias
//! current `i0` at the nominal gap `w0` of the loaded static equilibrium (docs/model.md §4).
//! Every law is the one of `crate::actuator` (force, transmission, saturation, bag compliance,
//! contact, coil, PZT moment), never a copy.

use serde::{Deserialize, Serialize};

use super::{PlantError, PlantSpec};
use crate::actuator::{
    ActuatorError, ActuatorKind, Coil, Electromagnet, MagnetForce, MagnetLinearization, PztPatch,
    SensorParams,
};
use crate::blade::{ModalModel, beam_model, lumped_model};

/// 5-point Gauss-Legendre nodes and weights on [-1, 1].
const GAUSS5: [(f64, f64); 5] = [
    (0.0, 0.568_888_888_888_888_9),
    (-0.538_469_310_105_683_1, 0.478_628_670_499_366_5),
    (0.538_469_310_105_683_1, 0.478_628_670_499_366_5),
    (-0.906_179_845_938_664, 0.236_926_885_056_189_08),
    (0.906_179_845_938_664, 0.236_926_885_056_189_08),
];

/// Mean of `psi_n` over `[a1, a2]` for every mode (modal force per N spread uniformly): the
/// nozzle load over the last `L_N` of the blade (Figure 5.14's a1..a2).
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

/// Modal description of a plant as the engine needs it: per mode the natural frequency, the
/// damping ratio and the values of the mass-normalised mode shape at the points where forces
/// act or displacements are read.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ModalPoints {
    /// Natural frequencies in rad/s, one per mode (all > 0).
    pub omega_rad_s: Vec<f64>,
    /// Modal damping ratios, one per mode (>= 0).
    pub zeta: Vec<f64>,
    /// Modal force per unit actuator input: the mode shape at the magnet (1/sqrt(kg), per N)
    /// or, for a PZT patch, the slope difference psi'(l2) - psi'(l1) (1/(m sqrt(kg)), per N m
    /// of patch moment).
    pub phi_actuator: Vec<f64>,
    /// Mode shape at the displacement sensor, 1/sqrt(kg).
    pub phi_sensor: Vec<f64>,
    /// Mode shape at the blade tip, 1/sqrt(kg).
    pub phi_tip: Vec<f64>,
    /// Mode shape averaged over the air-load length at the tip, 1/sqrt(kg)
    /// ([`distributed_force_input`]).
    pub phi_load: Vec<f64>,
    /// Mode shape at the electromagnet pole (the point whose displacement closes the gap),
    /// 1/sqrt(kg): equal to `phi_actuator` for an electromagnet, zero for a PZT patch.
    pub phi_gap: Vec<f64>,
}

impl ModalPoints {
    /// Number of modes.
    pub fn n_modes(&self) -> usize {
        self.omega_rad_s.len()
    }

    /// The first `n` modes.
    pub fn truncate(&self, n: usize) -> Self {
        let t = |v: &Vec<f64>| v[..n.min(v.len())].to_vec();
        Self {
            omega_rad_s: t(&self.omega_rad_s),
            zeta: t(&self.zeta),
            phi_actuator: t(&self.phi_actuator),
            phi_sensor: t(&self.phi_sensor),
            phi_tip: t(&self.phi_tip),
            phi_load: t(&self.phi_load),
            phi_gap: t(&self.phi_gap),
        }
    }

    /// Static stiffness of the blade at the magnet pole, `1 / sum(phi_gap^2 / omega^2)` (N/m):
    /// the negative stiffness at which the open loop becomes statically unstable.
    pub fn static_stiffness_at_gap_n_m(&self) -> f64 {
        let c: f64 = self
            .phi_gap
            .iter()
            .zip(&self.omega_rad_s)
            .map(|(p, w)| p * p / (w * w))
            .sum();
        if c > 0.0 { 1.0 / c } else { f64::INFINITY }
    }

    /// Checks that every vector has the same length, every value is finite, every frequency
    /// positive and every damping ratio non-negative; the error says which vector is wrong.
    pub fn check(&self) -> Result<(), PlantError> {
        let bad = |m: String| Err(PlantError::Modal(m));
        let n = self.omega_rad_s.len();
        if n == 0 {
            return bad("the modal model has no modes".into());
        }
        let vecs = [
            ("zeta", &self.zeta),
            ("phi_actuator", &self.phi_actuator),
            ("phi_sensor", &self.phi_sensor),
            ("phi_tip", &self.phi_tip),
            ("phi_load", &self.phi_load),
            ("phi_gap", &self.phi_gap),
        ];
        for (name, v) in vecs {
            if v.len() != n {
                return bad(format!(
                    "{name} has {} entries, omega_rad_s has {n}",
                    v.len()
                ));
            }
            if v.iter().any(|x| !x.is_finite()) {
                return bad(format!("{name} has a non-finite entry"));
            }
        }
        if self
            .omega_rad_s
            .iter()
            .any(|w| !(w.is_finite() && *w > 0.0))
        {
            return bad("every omega_rad_s must be finite and positive".into());
        }
        if self.zeta.iter().any(|z| z.is_nan() || *z < 0.0) {
            return bad("every zeta must be non-negative".into());
        }
        Ok(())
    }
}

/// Where things are along the blade (for display and deflection shapes).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Geometry {
    /// Free length of the blade, m.
    pub length_m: f64,
    /// Magnet position (x, x) or PZT patch ends (l1, l2), m.
    pub actuator_span_m: (f64, f64),
    /// Sensor position, m.
    pub sensor_position_m: f64,
}

/// The electromagnet behind its coil and current driver, at a bias current.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct MagnetDrive {
    /// The force law (its `target` follows the blade: MR patch or MR-filled blade).
    pub magnet: Electromagnet,
    /// Coil and current driver (R-L lag, 0 to 17 A).
    pub coil: Coil,
    /// Bias current `i0` (A), within the driver's range.
    pub bias_current_a: f64,
}

impl MagnetDrive {
    /// The pull of the magnet (contact excluded) at total coil current `current_a` and blade
    /// displacement `w_m` at the pole (from the equilibrium, + towards the magnet).
    #[inline]
    pub fn pull(&self, current_a: f64, w_m: f64) -> MagnetForce {
        self.magnet.pull(current_a, w_m)
    }

    /// Force on the blade at the pole (N, + towards the magnet) at coil current `current_a`,
    /// displacement `w_m` and velocity `v_m_s`: pull minus contact ([`Electromagnet::force`]).
    pub fn force_on_blade_n(&self, current_a: f64, w_m: f64, v_m_s: f64) -> f64 {
        self.magnet.force(current_a, w_m, v_m_s).on_blade_n
    }

    /// Force at the static equilibrium (bias current, `w = 0`), N: the part of the magnet force
    /// that the loaded equilibrium already balances.
    pub fn equilibrium_force_n(&self) -> f64 {
        self.pull(self.bias_current_a, 0.0).transmitted_n
    }

    /// The magnet linearised at the bias current and the equilibrium (exact derivatives of
    /// [`Self::pull`]).
    pub fn linearize(&self) -> Result<MagnetLinearization, ActuatorError> {
        self.magnet.linearize(self.bias_current_a, 0.0)
    }

    /// The bias current (A) above which the magnet's negative stiffness exceeds
    /// `static_stiffness_n_m`, the blade's static stiffness at the pole (open loop unstable);
    /// `None` when no current of the driver reaches it.
    pub fn critical_bias_current_a(&self, static_stiffness_n_m: f64) -> Option<f64> {
        self.magnet
            .critical_bias_current_a(static_stiffness_n_m, self.coil.max_current_a)
    }
}

/// The actuator of a plant and its laws.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum ActuatorModel {
    /// Electromagnet on the MR patch or the MR-filled blade (current-driven, pull only).
    Magnet(MagnetDrive),
    /// PZT patch (voltage-driven bending moment), geometry from the blade.
    Pzt(PztPatch),
    /// No actuator (the bare blade).
    None,
}

impl ActuatorModel {
    /// The magnet drive, if the actuator is an electromagnet.
    pub fn magnet(&self) -> Option<&MagnetDrive> {
        match self {
            Self::Magnet(m) => Some(m),
            Self::Pzt(_) | Self::None => None,
        }
    }
}

/// The physical model of one blade with its actuator and sensor (see the module docs).
#[derive(Debug, Clone)]
pub struct PlantModel {
    /// What it was built from (validated).
    pub spec: PlantSpec,
    /// The blade's modes: every mode below `spec.max_freq_hz`.
    pub modes: ModalModel,
    /// Mode-shape values at the actuator, gap, sensor, tip and load.
    pub points: ModalPoints,
    /// The actuator and its laws.
    pub actuator: ActuatorModel,
    /// Positions along the blade.
    pub geometry: Geometry,
    /// The sensor (position and noise).
    pub sensor: SensorParams,
}

impl PlantModel {
    /// Builds the model of `spec` (validated first).
    pub fn new(spec: &PlantSpec) -> Result<Self, PlantError> {
        spec.validate()?;
        // The one modal interface of either structural model (docs/model.md §1).
        let modes = match spec.lumped_elements {
            None => beam_model(&spec.blade, spec.max_freq_hz)?,
            Some(n) => lumped_model(&spec.blade, n, spec.max_freq_hz)?,
        };
        let l = modes.length_m;
        let x_s = spec.sensor.position_m;
        let (actuator, span, phi_actuator, phi_gap) = match spec.actuator {
            ActuatorKind::Pzt => {
                let pzt = spec.effective_pzt();
                let (l1, l2) = pzt.ends_m();
                if let Some(n) = spec.lumped_elements {
                    let dx = l / n as f64;
                    if (l1 / dx).floor() == (l2 / dx).floor() {
                        // the smallest N with a node k L / N in (l1, l2]
                        let needed = (1..=crate::blade::MAX_ELEMENTS)
                            .find(|&m| (l1 * m as f64 / l).floor() < (l2 * m as f64 / l).floor())
                            .unwrap_or(crate::blade::MAX_ELEMENTS);
                        return Err(PlantError::PatchWithinElement {
                            start_m: l1,
                            end_m: l2,
                            element_m: dx,
                            elements: n,
                            needed,
                        });
                    }
                }
                let phi = modes.moment_pair_input(l1, l2);
                let zero = vec![0.0; modes.n_modes()];
                (ActuatorModel::Pzt(pzt), (l1, l2), phi, zero)
            }
            ActuatorKind::None => {
                let zero = vec![0.0; modes.n_modes()];
                (ActuatorModel::None, (0.0, 0.0), zero.clone(), zero)
            }
            ActuatorKind::MrPatch | ActuatorKind::MrFilled => {
                let magnet = spec.effective_magnet();
                let drive = MagnetDrive {
                    magnet,
                    coil: spec.coil,
                    bias_current_a: spec.bias_current_a,
                };
                let x_m = magnet.position_m;
                let phi = modes.force_input(x_m);
                (ActuatorModel::Magnet(drive), (x_m, x_m), phi.clone(), phi)
            }
        };
        let points = ModalPoints {
            omega_rad_s: modes.omega_rad_s.clone(),
            zeta: modes.zeta.clone(),
            phi_actuator,
            phi_sensor: modes.force_input(x_s),
            phi_tip: modes.force_input(l),
            phi_load: distributed_force_input(&modes, (l - spec.load_length_m).max(0.0), l),
            phi_gap,
        };
        points.check()?;
        Ok(Self {
            spec: spec.clone(),
            geometry: Geometry {
                length_m: l,
                actuator_span_m: span,
                sensor_position_m: x_s,
            },
            sensor: spec.sensor,
            modes,
            points,
            actuator,
        })
    }

    /// Static stiffness of the blade at the magnet (N/m; every mode of the model), `None` for
    /// a PZT.
    pub fn static_stiffness_at_magnet_n_m(&self) -> Option<f64> {
        self.actuator
            .magnet()
            .map(|_| self.points.static_stiffness_at_gap_n_m())
    }

    /// The bias current above which the open loop is statically unstable (A): `None` for a
    /// PZT or when no current of the driver reaches it. The one critical current of a run.
    pub fn critical_bias_current_a(&self) -> Option<f64> {
        let drive = self.actuator.magnet()?;
        drive.critical_bias_current_a(self.points.static_stiffness_at_gap_n_m())
    }
}
