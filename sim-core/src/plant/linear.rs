//! The linear design plant: [`PlantModel`] linearised at its operating point (module docs of
//! `crate::plant`).

use nalgebra::{DMatrix, SymmetricEigen};

use super::model::{ActuatorModel, PlantModel};
use super::{Linearization, Order, Plant, PlantError};
use crate::actuator::MagnetLinearization;
use crate::lti::StateSpace;

/// The linearised modal stiffness of the first `n` modes: `diag(omega^2) - K_w phi_gap
/// phi_gap^T` (mass-normalised modes; the magnet's pull enters as the negative stiffness
/// `-K_w` at the gap, (3.5)).
fn modal_stiffness(p: &super::ModalPoints, n: usize, k_w: f64) -> DMatrix<f64> {
    DMatrix::from_fn(n, n, |i, j| {
        let d = if i == j {
            p.omega_rad_s[i].powi(2)
        } else {
            0.0
        };
        d - k_w * p.phi_gap[i] * p.phi_gap[j]
    })
}

/// The modes of the linearised blade: frequencies and shapes sampled along it.
#[derive(Debug, Clone, PartialEq)]
pub struct LinearModes {
    /// Natural frequencies, Hz, ascending.
    pub freq_hz: Vec<f64>,
    /// Sample positions along the blade, m (0 = clamp).
    pub x_m: Vec<f64>,
    /// `shapes[k][i]`: mode k at `x_m[i]`, scaled to a tip deflection of 1.
    pub shapes: Vec<Vec<f64>>,
}

impl PlantModel {
    /// The blade's modes at the operating point, with the magnet's negative stiffness
    /// (`with_magnet`) or without it: the eigenvectors of [`modal_stiffness`] combine the blade
    /// modes (what the linear plant's resonances are), sampled at `n_points` along the blade.
    pub fn linear_modes(
        &self,
        with_magnet: bool,
        n_points: usize,
    ) -> Result<LinearModes, PlantError> {
        let k_w = if with_magnet {
            self.magnet_linearization()?.map_or(0.0, |l| l.k_w_n_m)
        } else {
            0.0
        };
        let n = self.points.n_modes();
        let eig = SymmetricEigen::new(modal_stiffness(&self.points, n, k_w));
        let mut order: Vec<usize> = (0..n).collect();
        order.sort_by(|&a, &b| eig.eigenvalues[a].total_cmp(&eig.eigenvalues[b]));
        let table = self.modes.shape_table(n_points);
        let mut freq_hz = Vec::new();
        let mut shapes = Vec::new();
        for &k in &order {
            let lambda = eig.eigenvalues[k];
            freq_hz.push(lambda.max(0.0).sqrt() / std::f64::consts::TAU);
            let v = eig.eigenvectors.column(k);
            let mut shape: Vec<f64> = (0..table.x_m.len())
                .map(|i| (0..n).map(|j| table.psi[(i, j)] * v[j]).sum())
                .collect();
            let tip = shape.last().copied().unwrap_or(1.0);
            let scale = if tip.abs() > 1e-12 { 1.0 / tip } else { 1.0 };
            shape.iter_mut().for_each(|w| *w *= scale);
            shapes.push(shape);
        }
        Ok(LinearModes {
            freq_hz,
            x_m: table.x_m,
            shapes,
        })
    }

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

        // Second-order form in modal coordinates: stiffness, damping, input, load and sensor
        // vectors, with the states scaled as (omega_k q_k, q_k').
        let (nr_full, pf) = (full.n_modes(), &self.points);
        let stiffness = |p: &super::ModalPoints, n: usize| modal_stiffness(p, n, k_w);
        let modal = Modal {
            omega: omega.clone(),
            stiffness: stiffness(&pts, nm),
            damping: DMatrix::from_fn(nm, nm, |i, j| {
                if i == j {
                    2.0 * pts.zeta[i] * omega[i]
                } else {
                    0.0
                }
            }),
            b_u: b_u.clone(),
            b_load: pts.phi_load.clone(),
            c_sensor: pts.phi_sensor.clone(),
        };
        // Reduced with a bias: the first modes of the full linearisation (the modes the
        // negative stiffness couples), not the retained blade modes coupled among themselves,
        // so the reduced model's resonances are the full model's (thesis: the first two modes
        // of (2.48); docs/model.md section 5).
        let modal = if order == Order::Reduced && k_w != 0.0 && nm < nr_full {
            let b_full: Vec<f64> = match &self.actuator {
                ActuatorModel::Magnet(_) => {
                    let k_i = lin.map_or(0.0, |l| l.k_i_n_a);
                    pf.phi_gap.iter().map(|p| k_i * p).collect()
                }
                _ => b_u.clone(),
            };
            let d_full = DMatrix::from_fn(nr_full, nr_full, |i, j| {
                if i == j {
                    2.0 * pf.zeta[i] * pf.omega_rad_s[i]
                } else {
                    0.0
                }
            });
            modal.coupled_reduction(&stiffness(pf, nr_full), &d_full, &b_full, pf, nm)
        } else {
            modal
        };
        let om = &modal.omega;
        let mut a = DMatrix::zeros(n, n);
        let mut b = DMatrix::zeros(n, 2);
        let mut c = DMatrix::zeros(1, n);
        for i in 0..nm {
            a[(2 * i, 2 * i + 1)] = om[i];
            for j in 0..nm {
                a[(2 * i + 1, 2 * j)] = -modal.stiffness[(i, j)] / om[j];
                a[(2 * i + 1, 2 * j + 1)] = -modal.damping[(i, j)];
            }
            if coil_state {
                a[(2 * i + 1, n - 1)] = modal.b_u[i];
            } else {
                b[(2 * i + 1, 0)] = modal.b_u[i];
            }
            b[(2 * i + 1, 1)] = modal.b_load[i];
            c[(0, 2 * i)] = modal.c_sensor[i] / om[i];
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

/// A linear modal model `q'' + D q' + K q = b_u u + b_load f`, `y = c_sensor q`, states scaled
/// by `omega`.
struct Modal {
    omega: Vec<f64>,
    stiffness: DMatrix<f64>,
    damping: DMatrix<f64>,
    b_u: Vec<f64>,
    b_load: Vec<f64>,
    c_sensor: Vec<f64>,
}

impl Modal {
    /// The first `n` modes of the full model with stiffness `k_full` and damping `d_full`
    /// (mass-normalised coordinates, input `b_full`, points `pf`): `self` unchanged when a
    /// kept eigenvalue is not positive (statically unstable: no real frequency to scale by).
    fn coupled_reduction(
        self,
        k_full: &DMatrix<f64>,
        d_full: &DMatrix<f64>,
        b_full: &[f64],
        pf: &super::ModalPoints,
        n: usize,
    ) -> Self {
        let eig = SymmetricEigen::new(k_full.clone());
        let mut order: Vec<usize> = (0..eig.eigenvalues.len()).collect();
        order.sort_by(|&i, &j| eig.eigenvalues[i].total_cmp(&eig.eigenvalues[j]));
        let kept = &order[..n];
        if kept.iter().any(|&k| eig.eigenvalues[k] <= 0.0) {
            return self;
        }
        // Columns of the kept eigenvectors, each signed like the blade mode it comes from.
        let v = DMatrix::from_fn(k_full.nrows(), n, |r, c| {
            let col = eig.eigenvectors.column(kept[c]);
            let s = if col[c] < 0.0 { -1.0 } else { 1.0 };
            s * col[r]
        });
        let project = |x: &[f64]| -> Vec<f64> {
            (0..n)
                .map(|k| (0..x.len()).map(|r| v[(r, k)] * x[r]).sum())
                .collect()
        };
        Self {
            omega: kept.iter().map(|&k| eig.eigenvalues[k].sqrt()).collect(),
            stiffness: DMatrix::from_fn(n, n, |i, j| {
                if i == j {
                    eig.eigenvalues[kept[i]]
                } else {
                    0.0
                }
            }),
            damping: v.transpose() * d_full * &v,
            b_u: project(b_full),
            b_load: project(&pf.phi_load),
            c_sensor: project(&pf.phi_sensor),
        }
    }
}
