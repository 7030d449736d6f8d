//! Lumped model (thesis section 2.2), derived here from the Lagrangian (the printed equations
//! 2.27 to 2.42 have errors, docs/model.md §1).
//!
//! The blade is cut into N equal rigid elements of length dL joined at nodes x_i = i dL. The
//! degrees of freedom are the node displacements w_1 .. w_N (w_0 = 0 at the clamp). Element e
//! (between nodes e-1 and e) has centre displacement W_e = (w_{e-1} + w_e) / 2 and rotation
//! delta_e = (w_e - w_{e-1}) / dL (eq 2.28).
//!
//! Kinetic energy: T = 1/2 sum_e (dm_e W_e'^2 + J_e delta_e'^2), which for any mass
//! distribution on the element equals 1/2 int mu(x) w'(x)^2 dx of the piecewise-linear
//! displacement; for a uniform element J = dm dL^2 / 12 (rigid bar about its centre; the
//! section's own rotary inertia is neglected as in the Euler-Bernoulli beam) and
//! M_ii = 2 dm / 3 = dm/2 + 2 J/dL^2 (the thesis's psi), M_i,i+1 = dm / 6 = dm/4 - J/dL^2
//! (beta), only the tip entry halved (psi / 2).
//!
//! Potential energy: bending springs K_j between the rotations of neighbouring elements at
//! node j (j = 0 .. N-1, delta_0 = 0 at the clamp): U = 1/2 sum_j K_j (delta_{j+1} - delta_j)^2.
//! Each spring stands for the bending flexibility of the blade within half an element on
//! either side of its node, 1 / K_j = int dx / EI(x) over [x_j - dL/2, x_j + dL/2] clipped to
//! the blade: K_j = EI / dL inside (K_delta, eq 2.29) and 2 EI / dL at the clamp (only the
//! half element next to the wall). This clamp spring makes the model converge as 1/N^2 (with
//! K_delta it converges as 1/N only, docs/model.md §1); the static tip compliance is exactly
//! L^3 / (3 EI) (1 + 1 / (2 N^2)).
//!
//! Point masses and point springs enter through the linear interpolation of w between nodes;
//! the G* "tension" through 1/2 int T w'^2 dx.

use nalgebra::DMatrix;

use super::eigen::{eigen_from_flexibility, generalized_eigen};
use super::modal::{ModalModel, ModelKind, Shapes};
use super::spec::{BladeSpec, Structure};
use super::{BladeError, MAX_FREQ_HZ};
use crate::validate::check_range;

/// Largest accepted number of elements.
pub const MAX_ELEMENTS: usize = 1000;

/// The matrices of the lumped model, M w'' + C w' + K w = F u (eqs 2.45, 2.46).
#[derive(Debug, Clone, PartialEq)]
pub struct LumpedMatrices {
    /// Mass matrix (N x N), kg.
    pub mass: DMatrix<f64>,
    /// Stiffness matrix (N x N), N/m.
    pub stiffness: DMatrix<f64>,
    /// Imaginary part of the stiffness from G* (N x N, N/m), if the G* term is on.
    pub loss_stiffness: Option<DMatrix<f64>>,
    /// The flexibility K^-1 (m/N) in closed form, when the blade has only bending springs
    /// (no point springs, no G* term): F_ab = sum over hinges j below nodes a and b of
    /// (x_a - x_j)(x_b - x_j) / K_j (Maxwell-Mohr for the rigid-element chain).
    pub flexibility: Option<DMatrix<f64>>,
    /// Node positions x_1 .. x_N of the degrees of freedom, m.
    pub node_x_m: Vec<f64>,
    /// Element length dL, m.
    pub element_length_m: f64,
}

impl LumpedMatrices {
    /// Rayleigh damping matrix C = chi M + gamma K (eq 2.46).
    pub fn rayleigh_damping(&self, chi_1_s: f64, gamma_s: f64) -> DMatrix<f64> {
        &self.mass * chi_1_s + &self.stiffness * gamma_s
    }

    /// Load vector of a point force at `x_m` (linear interpolation between nodes).
    pub fn force_vector(&self, x_m: f64) -> nalgebra::DVector<f64> {
        let n = self.node_x_m.len();
        let mut f = nalgebra::DVector::zeros(n);
        for (i, w) in interpolation(x_m, self.element_length_m, n) {
            f[i] += w;
        }
        f
    }
}

/// Nonzero interpolation weights (DOF index, weight) of the displacement at `x_m`.
fn interpolation(x_m: f64, dx: f64, n: usize) -> Vec<(usize, f64)> {
    let x = x_m.clamp(0.0, dx * n as f64);
    let e = ((x / dx).floor() as usize).min(n - 1); // element e+1, nodes e and e+1
    let t = x / dx - e as f64;
    let mut v = Vec::with_capacity(2);
    if e >= 1 {
        v.push((e - 1, 1.0 - t));
    }
    v.push((e, t));
    v
}

/// Integral of 1 / EI(x) over [a, b] (EI piecewise constant).
fn flexibility(s: &Structure, a: f64, b: f64) -> f64 {
    let mut pts: Vec<f64> = s.breakpoints();
    pts.push(a);
    pts.push(b);
    pts.retain(|x| *x >= a && *x <= b);
    pts.sort_by(f64::total_cmp);
    pts.windows(2)
        .map(|w| (w[1] - w[0]) / s.bending_stiffness_at(0.5 * (w[0] + w[1])))
        .sum()
}

/// Builds M and K of the lumped model with `n_elements` elements.
pub fn lumped_matrices(spec: &BladeSpec, n_elements: usize) -> Result<LumpedMatrices, BladeError> {
    check_range("elements", n_elements as f64, 2.0, MAX_ELEMENTS as f64, "")?;
    spec.validate()?;
    let s = spec.structure();
    let n = n_elements;
    let dx = s.length_m / n as f64;
    let mut m = DMatrix::zeros(n, n);
    let mut k = DMatrix::zeros(n, n);
    let mut k_im: Option<DMatrix<f64>> = None;
    // Adds a 2x2 element matrix on nodes (e-1, e), dropping the clamp node 0.
    let add2 = |target: &mut DMatrix<f64>, e: usize, mat: [[f64; 2]; 2]| {
        let idx = [e.checked_sub(2), Some(e - 1)]; // DOF index of node e-1 and node e
        for (r, ir) in idx.iter().enumerate() {
            for (c, ic) in idx.iter().enumerate() {
                if let (Some(i), Some(j)) = (ir, ic) {
                    target[(*i, *j)] += mat[r][c];
                }
            }
        }
    };
    for e in 1..=n {
        let a = (e - 1) as f64 * dx;
        let b = e as f64 * dx;
        // int mu [(1-s)^2, s(1-s), s^2] dx, base plus segments (exact for piecewise constant).
        let mu0 = s.base_mass_per_length_kg_m;
        let mut mm = [
            [mu0 * dx / 3.0, mu0 * dx / 6.0],
            [mu0 * dx / 6.0, mu0 * dx / 3.0],
        ];
        for seg in &s.mass_segments {
            if let Some((c, d)) = seg.overlap(a, b) {
                let (s0, s1) = ((c - a) / dx, (d - a) / dx);
                let mu = seg.value.0;
                let i00 = dx * ((1.0 - s0).powi(3) - (1.0 - s1).powi(3)) / 3.0;
                let i11 = dx * (s1.powi(3) - s0.powi(3)) / 3.0;
                let i01 = dx * ((s1 * s1 - s0 * s0) / 2.0 - (s1.powi(3) - s0.powi(3)) / 3.0);
                mm[0][0] += mu * i00;
                mm[0][1] += mu * i01;
                mm[1][0] += mu * i01;
                mm[1][1] += mu * i11;
            }
        }
        add2(&mut m, e, mm);
        for seg in &s.tension_segments {
            if let Some((c, d)) = seg.overlap(a, b) {
                let (re, im) = (seg.value.0 * (d - c), seg.value.1 * (d - c));
                let unit = |t: f64| {
                    [
                        [t / (dx * dx), -t / (dx * dx)],
                        [-t / (dx * dx), t / (dx * dx)],
                    ]
                };
                add2(&mut k, e, unit(re));
                add2(
                    k_im.get_or_insert_with(|| DMatrix::zeros(n, n)),
                    e,
                    unit(im),
                );
            }
        }
    }
    // Bending springs at nodes j = 0 .. n-1 between element j (delta_0 = 0) and element j+1.
    let hinge: Vec<f64> = (0..n)
        .map(|j| {
            let xj = j as f64 * dx;
            1.0 / flexibility(&s, (xj - 0.5 * dx).max(0.0), xj + 0.5 * dx)
        })
        .collect();
    for (j, &kj) in hinge.iter().enumerate() {
        // delta_{j+1} - delta_j as coefficients on nodes j-1, j, j+1 (node 0 is fixed).
        let mut v: Vec<(usize, f64)> = Vec::with_capacity(3);
        if j == 0 {
            v.push((0, 1.0 / dx));
        } else {
            if j >= 2 {
                v.push((j - 2, 1.0 / dx));
            }
            v.push((j - 1, -2.0 / dx));
            v.push((j, 1.0 / dx));
        }
        for &(i, a) in &v {
            for &(l, b) in &v {
                k[(i, l)] += kj * a * b;
            }
        }
    }
    for &(x, mass) in &s.point_masses {
        let w = interpolation(x, dx, n);
        for &(i, a) in &w {
            for &(j, b) in &w {
                m[(i, j)] += mass * a * b;
            }
        }
    }
    for &(x, stiff) in &s.springs {
        let w = interpolation(x, dx, n);
        for &(i, a) in &w {
            for &(j, b) in &w {
                k[(i, j)] += stiff * a * b;
            }
        }
    }
    let flex = (s.springs.is_empty() && s.tension_segments.is_empty()).then(|| {
        // DOF a is node a+1; hinges j = 0..=a lie below it. For b >= a:
        // F_ab = x_b P_a - Q_a, P_a = sum (x_a - x_j) / K_j, Q_a = sum (x_a - x_j) x_j / K_j
        // (every term non-negative, mild cancellation only), O(N^2) in all.
        let mut f = DMatrix::zeros(n, n);
        for a in 0..n {
            let xa = (a + 1) as f64 * dx;
            let (mut p, mut q) = (0.0, 0.0);
            for (j, kj) in hinge.iter().enumerate().take(a + 1) {
                let xj = j as f64 * dx;
                p += (xa - xj) / kj;
                q += (xa - xj) * xj / kj;
            }
            for b in a..n {
                let v = (b + 1) as f64 * dx * p - q;
                f[(a, b)] = v;
                f[(b, a)] = v;
            }
        }
        f
    });
    Ok(LumpedMatrices {
        mass: m,
        stiffness: k,
        loss_stiffness: k_im,
        flexibility: flex,
        node_x_m: (1..=n).map(|i| i as f64 * dx).collect(),
        element_length_m: dx,
    })
}

/// Lumped model with `n_elements` elements (the thesis uses 7), keeping every mode below
/// `max_freq_hz` (at most N modes). Modal transformation of eq 2.47: Phi^T M Phi = I,
/// Phi^T K Phi = Omega^2; damping from the spec (modal ratios, or Rayleigh C = chi M + gamma K,
/// which is diagonal in modal coordinates).
pub fn lumped_model(
    spec: &BladeSpec,
    n_elements: usize,
    max_freq_hz: f64,
) -> Result<ModalModel, BladeError> {
    check_range("max_freq_hz", max_freq_hz, 0.1, MAX_FREQ_HZ, "Hz")?;
    let mats = lumped_matrices(spec, n_elements)?;
    let (lambda, phi) = match &mats.flexibility {
        Some(f) => eigen_from_flexibility(f, &mats.mass)?,
        None => generalized_eigen(&mats.stiffness, &mats.mass)?,
    };
    if lambda[0] <= 0.0 {
        return Err(BladeError::Unstable {
            eigenvalue_rad2_s2: lambda[0],
        });
    }
    let two_pi = 2.0 * std::f64::consts::PI;
    let omega: Vec<f64> = lambda.iter().map(|v| v.sqrt()).collect();
    let n_keep = omega
        .iter()
        .take_while(|w| **w < two_pi * max_freq_hz)
        .count();
    if n_keep == 0 {
        return Err(BladeError::NoModes {
            max_freq_hz,
            first_hz: omega[0] / two_pi,
        });
    }
    let n = n_elements;
    let mut values = DMatrix::zeros(n + 1, n_keep);
    for c in 0..n_keep {
        let sign = if phi[(n - 1, c)] < 0.0 { -1.0 } else { 1.0 };
        for r in 0..n {
            values[(r + 1, c)] = sign * phi[(r, c)];
        }
    }
    let mut zeta = Vec::with_capacity(n_keep);
    for (i, &w) in omega.iter().enumerate().take(n_keep) {
        let mut z = spec.zeta(i, w);
        if let Some(ki) = &mats.loss_stiffness {
            let a = values.column(i).rows(1, n).into_owned();
            z += 0.5 * (a.transpose() * ki * &a)[(0, 0)] / (w * w);
        }
        zeta.push(z);
    }
    let s = spec.structure();
    Ok(ModalModel {
        length_m: s.length_m,
        omega_rad_s: omega[..n_keep].to_vec(),
        zeta,
        blade_mass_kg: s.total_mass_kg(),
        kind: ModelKind::Lumped { n_elements },
        config: spec.config,
        params: spec.params,
        shapes: Shapes::Nodal {
            dx_m: mats.element_length_m,
            values,
        },
        structure: s,
    })
}
