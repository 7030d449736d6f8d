//! The linear design plant: [`PlantModel`] linearised at its operating point (module docs of
//! `crate::plant`).

use nalgebra::{DMatrix, SymmetricEigen};

use super::model::{ActuatorModel, PlantModel};
use super::{Linearization, Order, Plant, PlantError};
use crate::actuator::MagnetLinearization;
use crate::lti::StateSpace;

impl PlantModel {
    /// The magnet's linearisation that the design plant uses (`None` for a PZT): the exact
    /// derivatives of the engine's force law at `(i0, w = 0)`, the square-law gain for a
    /// square-law command, or the thesis's (3.2) when `spec.linearization` says so.
    pub fn magnet_linearization(&self) -> Result<Option<MagnetLinearization>, PlantError> {
        let Some(drive) = self.actuator.magnet() else {
            return Ok(None);
        };
        let m = &drive.magnet;
        if let Some(i_d) = self.spec.square_law_current_a {
            // F = eta(i) k i^2 / g^2 with i^2 = (g / w0)^2 2 i_d u: 2 eta k i_d u / w0^2 at any
            // gap, so no negative stiffness; at u -> 0, eta -> eta(0) and no saturation.
            let w0 = m.nominal_gap_m;
            return Ok(Some(MagnetLinearization {
                bias_current_a: 0.0,
                bias_displacement_m: 0.0,
                bias_force_n: 0.0,
                k_w_n_m: 0.0,
                k_i_n_a: 2.0 * m.transmission.factor(0.0) * m.force_constant_n_m2_a2 * i_d
                    / (w0 * w0),
            }));
        }
        Ok(Some(match self.spec.linearization {
            Linearization::Exact => drive.linearize()?,
            Linearization::Thesis => m.linearize_thesis(drive.bias_current_a),
        }))
    }

    /// The linear plant at `order` (full: every mode of the model; reduced: the first
    /// `spec.reduced_modes`), linearised at the operating point.
    pub fn linearize(&self, order: Order) -> Result<Plant, PlantError> {
        let full = &self.modes;
        let model = match order {
            Order::Full => full.clone(),
            Order::Reduced => full.truncate(self.spec.reduced_modes.min(full.n_modes())),
        };
        let nm = model.n_modes();
        let pts = self.points.truncate(nm);
        let lin = self.magnet_linearization()?;
        let k_w = lin.map_or(0.0, |l| l.k_w_n_m);
        let is_mr = lin.is_some();
        let coil_state = is_mr && self.spec.coil_lag;
        let n = 2 * nm + usize::from(coil_state);
        let omega = &pts.omega_rad_s;
        let psi_m = &pts.phi_gap;
        let b_u: Vec<f64> = match &self.actuator {
            ActuatorModel::Magnet(_) => {
                let k_i = lin.map_or(0.0, |l| l.k_i_n_a);
                psi_m.iter().map(|p| k_i * p).collect()
            }
            ActuatorModel::Pzt(pzt) => pts
                .phi_actuator
                .iter()
                .map(|dp| pzt.moment_per_volt_n_m_v() * dp)
                .collect(),
            ActuatorModel::None => vec![0.0; nm],
        };

        let mut a = DMatrix::zeros(n, n);
        let mut b = DMatrix::zeros(n, 2);
        let mut c = DMatrix::zeros(1, n);
        for i in 0..nm {
            let (w, z) = (omega[i], pts.zeta[i]);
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
            b[(2 * i + 1, 1)] = pts.phi_load[i];
            c[(0, 2 * i)] = pts.phi_sensor[i] / w;
        }
        if coil_state {
            let tau = self.spec.coil.time_constant_s();
            a[(n - 1, n - 1)] = -1.0 / tau;
            b[(n - 1, 0)] = 1.0 / tau;
        }
        let mut state_names: Vec<String> = (1..=nm)
            .flat_map(|k| [format!("wq{k}"), format!("q{k}dot")])
            .collect();
        if coil_state {
            state_names.push("coil_current_a".to_owned());
        }
        let input_u = match (&self.actuator, self.spec.square_law_current_a) {
            (ActuatorModel::Pzt(_), _) => "pzt_voltage_v",
            (ActuatorModel::None, _) => "no_actuator",
            (ActuatorModel::Magnet(_), Some(_)) => "square_law_command_a",
            (ActuatorModel::Magnet(_), None) => "control_current_a",
        };
        let names: Vec<&str> = state_names.iter().map(String::as_str).collect();
        let ss = StateSpace::new(a, b, c, DMatrix::zeros(1, 2), None)?.with_names(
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

        let (k_crit, i_crit, i_crit_thesis, defl) = match self.actuator.magnet() {
            Some(drive) => {
                let kc = self.points.static_stiffness_at_gap_n_m();
                let compliance = 1.0 / kc;
                let f0 = lin.map_or(0.0, |l| l.bias_force_n);
                let denom = 1.0 - k_w * compliance;
                let defl = if denom > 0.0 {
                    f0 * compliance / denom
                } else {
                    f64::MAX
                };
                (
                    Some(kc),
                    drive.critical_bias_current_a(kc),
                    Some(drive.magnet.critical_bias_current_thesis_a(kc)),
                    if defl.is_finite() { defl } else { f64::MAX },
                )
            }
            None => (None, None, None, 0.0),
        };
        let (a1, a2) = self.geometry.actuator_span_m;
        Ok(Plant {
            ss,
            modes: model,
            velocity_states: (0..nm).map(|k| 2 * k + 1).collect(),
            magnet: lin,
            actuator_position_m: 0.5 * (a1 + a2),
            critical_stiffness_n_m: k_crit,
            critical_bias_current_a: i_crit,
            critical_bias_current_thesis_a: i_crit_thesis,
            min_stiffness_eigenvalue_rad2_s2: min_eig,
            bias_static_deflection_m: defl,
        })
    }
}
