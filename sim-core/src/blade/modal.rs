//! The modal model of the blade (the result of either structural model): natural frequencies,
//! damping ratios, mass-normalised mode shapes and the modal state space (eqs 2.22 to 2.25,
//! 2.47 to 2.50).

use nalgebra::DMatrix;

use super::BladeError;
use super::cantilever::{CantileverMode, gauss_points};
use super::params::ParamSet;
use super::spec::{BladeConfig, Structure};
use crate::lti::StateSpace;
use crate::validate::check_range;

/// Which structural model produced a [`ModalModel`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum ModelKind {
    /// Equivalent beam (section 2.1): exact cantilever modes, or Rayleigh-Ritz on them.
    Beam,
    /// Lumped model (section 2.2) with `n_elements` rigid elements.
    Lumped {
        /// Number of elements.
        n_elements: usize,
    },
}

impl ModelKind {
    /// "beam" or "lumped".
    pub fn as_str(self) -> &'static str {
        match self {
            ModelKind::Beam => "beam",
            ModelKind::Lumped { .. } => "lumped",
        }
    }
}

/// How the mode shapes are represented.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum Shapes {
    /// psi_n(x) = sum_j coeffs[(j, n)] phi_j(x), phi_j = cantilever mode j / sqrt(mu0 L).
    Ritz {
        basis: Vec<CantileverMode>,
        scale: f64,
        coeffs: DMatrix<f64>,
    },
    /// Values at the nodes x_i = i dx, i = 0..=N (row 0: the clamp, zero), linear between.
    Nodal { dx_m: f64, values: DMatrix<f64> },
}

/// One input of the modal state space.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum BladeInput {
    /// A transverse point force (N) at `position_m`.
    Force {
        /// Position along the blade, m.
        position_m: f64,
    },
    /// A pair of opposite moments (N m) at the ends of a patch: generalized force
    /// psi_n'(end) - psi_n'(start) per N m (PZT patch, docs/model.md §2 on eq 5.3).
    MomentPair {
        /// Start of the patch, m.
        start_m: f64,
        /// End of the patch, m.
        end_m: f64,
    },
}

/// Mode shapes sampled at equally spaced points from the clamp to the tip, for drawing the
/// deflecting blade every frame without re-evaluating the shape functions.
#[derive(Debug, Clone, PartialEq)]
pub struct ShapeTable {
    /// Sample positions, m (0 .. L).
    pub x_m: Vec<f64>,
    /// psi_n(x_i): one row per point, one column per mode.
    pub psi: DMatrix<f64>,
}

impl ShapeTable {
    /// Deflection w(x_i) = sum_n psi_n(x_i) q_n at every sample point, m.
    pub fn deflection_m(&self, q: &[f64]) -> Vec<f64> {
        let k = q.len().min(self.psi.ncols());
        (0..self.psi.nrows())
            .map(|i| (0..k).map(|n| self.psi[(i, n)] * q[n]).sum())
            .collect()
    }
}

/// Natural frequencies, damping and mass-normalised mode shapes of the blade.
#[derive(Debug, Clone, PartialEq)]
pub struct ModalModel {
    /// Free length, m.
    pub length_m: f64,
    /// Natural angular frequencies, rad/s, ascending.
    pub omega_rad_s: Vec<f64>,
    /// Modal damping ratios, one per mode.
    pub zeta: Vec<f64>,
    /// Total moving mass (aluminium, fluid, patch and point mass), kg.
    pub blade_mass_kg: f64,
    /// Which model produced this.
    pub kind: ModelKind,
    /// Blade configuration.
    pub config: BladeConfig,
    /// Parameter set.
    pub params: ParamSet,
    pub(crate) shapes: Shapes,
    pub(crate) structure: Structure,
}

impl ModalModel {
    /// Number of modes.
    pub fn n_modes(&self) -> usize {
        self.omega_rad_s.len()
    }

    /// Natural frequencies, Hz.
    pub fn freq_hz(&self) -> Vec<f64> {
        self.omega_rad_s
            .iter()
            .map(|w| w / (2.0 * std::f64::consts::PI))
            .collect()
    }

    /// Mass-normalised mode shape psi_n at `x_m` (`mode` 0-based, 0.0 beyond the last mode;
    /// x clamped to [0, L]; tip
    /// value positive). Lumped model: linear between nodes (the rigid elements' kinematics).
    pub fn shape(&self, mode: usize, x_m: f64) -> f64 {
        self.eval(mode, x_m).0
    }

    /// Slope psi_n'(x) (1/m per unit modal coordinate). Lumped model: the rotation of the
    /// element containing x (at a node: the element towards the tip).
    pub fn slope(&self, mode: usize, x_m: f64) -> f64 {
        self.eval(mode, x_m).1
    }

    fn eval(&self, mode: usize, x_m: f64) -> (f64, f64) {
        if mode >= self.n_modes() {
            return (0.0, 0.0);
        }
        let x = x_m.clamp(0.0, self.length_m);
        match &self.shapes {
            Shapes::Ritz {
                basis,
                scale,
                coeffs,
            } => {
                let (mut w, mut s) = (0.0, 0.0);
                for (j, b) in basis.iter().enumerate() {
                    let c = coeffs[(j, mode)];
                    if c != 0.0 {
                        let e = b.eval(x);
                        w += c * e[0];
                        s += c * e[1];
                    }
                }
                (w * scale, s * scale)
            }
            Shapes::Nodal { dx_m, values } => {
                let n = values.nrows() - 1;
                let e = ((x / dx_m).floor() as usize).min(n - 1);
                let t = x / dx_m - e as f64;
                let (a, b) = (values[(e, mode)], values[(e + 1, mode)]);
                ((1.0 - t) * a + t * b, (b - a) / dx_m)
            }
        }
    }

    /// Second derivative psi_n''(x) (curvature per unit modal coordinate); zero for the lumped
    /// model between nodes.
    pub fn curvature(&self, mode: usize, x_m: f64) -> f64 {
        match &self.shapes {
            Shapes::Ritz {
                basis,
                scale,
                coeffs,
            } if mode < self.n_modes() => {
                let x = x_m.clamp(0.0, self.length_m);
                scale
                    * basis
                        .iter()
                        .enumerate()
                        .map(|(j, b)| coeffs[(j, mode)] * b.eval(x)[2])
                        .sum::<f64>()
            }
            _ => 0.0,
        }
    }

    /// Every mode sampled at `n_points` (at least 2) equally spaced points on [0, L].
    pub fn shape_table(&self, n_points: usize) -> ShapeTable {
        let np = n_points.max(2);
        let x_m: Vec<f64> = (0..np)
            .map(|i| self.length_m * i as f64 / (np - 1) as f64)
            .collect();
        let psi = DMatrix::from_fn(np, self.n_modes(), |i, n| self.shape(n, x_m[i]));
        ShapeTable { x_m, psi }
    }

    /// Deflection w(x) = sum_n psi_n(x) q_n (eq 2.20), m, for modal coordinates `q`.
    pub fn deflection_m(&self, x_m: f64, q: &[f64]) -> f64 {
        q.iter()
            .enumerate()
            .take(self.n_modes())
            .map(|(n, qn)| self.shape(n, x_m) * qn)
            .sum()
    }

    /// Modal coordinates q from a state vector of [`state_space`](Self::state_space)
    /// (`[q, q']` or scaled `[omega q, q']` per mode).
    pub fn modal_coordinates(&self, state: &[f64], scaled: bool) -> Vec<f64> {
        (0..self.n_modes())
            .map(|n| {
                let v = state.get(2 * n).copied().unwrap_or(0.0);
                if scaled { v / self.omega_rad_s[n] } else { v }
            })
            .collect()
    }

    /// Modal mass matrix, integral of mu psi_m psi_n over the blade plus point masses,
    /// computed by quadrature from the mass distribution: the identity for normalised modes.
    pub fn modal_mass_matrix(&self) -> DMatrix<f64> {
        let n = self.n_modes();
        let mut m = DMatrix::zeros(n, n);
        let s = &self.structure;
        let mut breaks = s.breakpoints();
        if let Shapes::Nodal { dx_m, values } = &self.shapes {
            breaks.extend((1..values.nrows() - 1).map(|i| i as f64 * dx_m));
            breaks.sort_by(f64::total_cmp);
        }
        for w in breaks.windows(2) {
            let (a, b) = (w[0], w[1]);
            if b - a < 1e-15 {
                continue;
            }
            let pieces = 1 + (64.0 * (b - a) / self.length_m) as usize;
            for (x, wt) in gauss_points(a, b, pieces) {
                let mu = s.mass_per_length_at(x);
                let psi: Vec<f64> = (0..n).map(|k| self.shape(k, x)).collect();
                for i in 0..n {
                    for j in 0..n {
                        m[(i, j)] += wt * mu * psi[i] * psi[j];
                    }
                }
            }
        }
        for &(x, mass) in &s.point_masses {
            let psi: Vec<f64> = (0..n).map(|k| self.shape(k, x)).collect();
            for i in 0..n {
                for j in 0..n {
                    m[(i, j)] += mass * psi[i] * psi[j];
                }
            }
        }
        m
    }

    /// The first `n_modes` modes (reduced order, eq 2.26 / 2.50: `truncate(2)`).
    pub fn truncate(&self, n_modes: usize) -> ModalModel {
        let k = n_modes.min(self.n_modes());
        let mut out = self.clone();
        out.omega_rad_s.truncate(k);
        out.zeta.truncate(k);
        out.shapes = match &self.shapes {
            Shapes::Ritz {
                basis,
                scale,
                coeffs,
            } => Shapes::Ritz {
                basis: basis.clone(),
                scale: *scale,
                coeffs: coeffs.columns(0, k).into_owned(),
            },
            Shapes::Nodal { dx_m, values } => Shapes::Nodal {
                dx_m: *dx_m,
                values: values.columns(0, k).into_owned(),
            },
        };
        out
    }

    /// Modal force vector of a unit point force at `x_m`: psi_n(x).
    pub fn force_input(&self, x_m: f64) -> Vec<f64> {
        (0..self.n_modes()).map(|n| self.shape(n, x_m)).collect()
    }

    /// Modal force vector of a unit moment pair on `[x1_m, x2_m]`: psi_n'(x2) - psi_n'(x1).
    pub fn moment_pair_input(&self, x1_m: f64, x2_m: f64) -> Vec<f64> {
        (0..self.n_modes())
            .map(|n| self.slope(n, x2_m) - self.slope(n, x1_m))
            .collect()
    }

    /// Static compliance (m/N) from a force at `x_force_m` to the displacement at `x_out_m`
    /// in the retained modes: sum psi_n(xf) psi_n(xo) / omega_n^2. With every mode it is the
    /// exact flexibility; `1 / compliance(x, x)` is the critical negative stiffness at x.
    pub fn static_compliance_m_n(&self, x_force_m: f64, x_out_m: f64) -> f64 {
        (0..self.n_modes())
            .map(|n| {
                self.shape(n, x_force_m) * self.shape(n, x_out_m) / self.omega_rad_s[n].powi(2)
            })
            .sum()
    }

    /// Modal state space of eqs 2.22 to 2.25 with point forces (N) at `force_positions_m` as
    /// inputs and the displacement (m) at `output_position_m` as output. States per mode:
    /// `[q_n, q_n']` or, with `scaled`, `[omega_n q_n, q_n']` (better conditioned).
    pub fn state_space(
        &self,
        force_positions_m: &[f64],
        output_position_m: f64,
        scaled: bool,
    ) -> Result<StateSpace, BladeError> {
        let inputs: Vec<BladeInput> = force_positions_m
            .iter()
            .map(|&position_m| BladeInput::Force { position_m })
            .collect();
        self.state_space_io(&inputs, &[output_position_m], scaled)
    }

    /// Modal state space with general inputs (forces and moment pairs) and displacement
    /// outputs at `outputs_m`.
    pub fn state_space_io(
        &self,
        inputs: &[BladeInput],
        outputs_m: &[f64],
        scaled: bool,
    ) -> Result<StateSpace, BladeError> {
        let l = self.length_m;
        let nm = self.n_modes();
        let mut b = DMatrix::zeros(2 * nm, inputs.len());
        for (k, inp) in inputs.iter().enumerate() {
            let col = match *inp {
                BladeInput::Force { position_m } => {
                    check_range(&format!("input[{k}].position_m"), position_m, 0.0, l, "m")?;
                    self.force_input(position_m)
                }
                BladeInput::MomentPair { start_m, end_m } => {
                    check_range(&format!("input[{k}].start_m"), start_m, 0.0, l, "m")?;
                    check_range(&format!("input[{k}].end_m"), end_m, start_m, l, "m")?;
                    self.moment_pair_input(start_m, end_m)
                }
            };
            for n in 0..nm {
                b[(2 * n + 1, k)] = col[n];
            }
        }
        let mut c = DMatrix::zeros(outputs_m.len(), 2 * nm);
        for (k, &x) in outputs_m.iter().enumerate() {
            check_range(&format!("output[{k}].position_m"), x, 0.0, l, "m")?;
            for n in 0..nm {
                let psi = self.shape(n, x);
                c[(k, 2 * n)] = if scaled {
                    psi / self.omega_rad_s[n]
                } else {
                    psi
                };
            }
        }
        let mut a = DMatrix::zeros(2 * nm, 2 * nm);
        for n in 0..nm {
            let (w, z) = (self.omega_rad_s[n], self.zeta[n]);
            let i = 2 * n;
            if scaled {
                a[(i, i + 1)] = w;
                a[(i + 1, i)] = -w;
            } else {
                a[(i, i + 1)] = 1.0;
                a[(i + 1, i)] = -w * w;
            }
            a[(i + 1, i + 1)] = -2.0 * z * w;
        }
        let d = DMatrix::zeros(outputs_m.len(), inputs.len());
        let sys = StateSpace::new(a, b, c, d, None)?;
        let mut states = Vec::with_capacity(2 * nm);
        for n in 1..=nm {
            states.push(if scaled {
                format!("wq{n}")
            } else {
                format!("q{n}")
            });
            states.push(format!("q{n}dot"));
        }
        let in_names: Vec<String> = inputs
            .iter()
            .map(|i| match i {
                BladeInput::Force { position_m } => format!("force_n@{position_m}m"),
                BladeInput::MomentPair { start_m, end_m } => {
                    format!("moment_nm@{start_m}-{end_m}m")
                }
            })
            .collect();
        let out_names: Vec<String> = outputs_m
            .iter()
            .map(|x| format!("displacement_m@{x}m"))
            .collect();
        Ok(sys.with_names(&as_refs(&in_names), &as_refs(&out_names), &as_refs(&states))?)
    }
}

fn as_refs(v: &[String]) -> Vec<&str> {
    v.iter().map(String::as_str).collect()
}
