//! Euler-Bernoulli cantilever modes in closed form (thesis eq 2.21), mass-normalised, with an
//! optional point mass by Rayleigh-Ritz on the cantilever modes.
//!
//! The scenario uses this to turn a blade description into the engine's [`ModalPoints`]. It is
//! written here (not taken from `sim_core::blade`) so that the engine could be tested before the
//! blade module existed; `tests` compare it against the known roots of 1 + cos x cosh x = 0.

use nalgebra::{DMatrix, SymmetricEigen};

/// A uniform cantilever, clamped at x = 0, free at x = `length_m`.
#[derive(Debug, Clone, PartialEq)]
pub struct Cantilever {
    /// Free length, m.
    pub length_m: f64,
    /// Bending stiffness EI, N m^2.
    pub ei_n_m2: f64,
    /// Mass per length (structure plus fluid), kg/m.
    pub mass_per_length_kg_m: f64,
}

/// The n-th root (n = 1, 2, ...) of 1 + cos x cosh x = 0 (Newton from the asymptote).
pub fn beta_l(n: usize) -> f64 {
    let mut x = (n as f64 - 0.5) * std::f64::consts::PI;
    if n == 1 {
        x = 1.875;
    }
    for _ in 0..50 {
        // f = cos x + 1/cosh x (the equation divided by cosh x, well scaled)
        let f = x.cos() + 1.0 / x.cosh();
        let df = -x.sin() - x.sinh() / (x.cosh() * x.cosh());
        let dx = f / df;
        x -= dx;
        if dx.abs() < 1e-15 * x {
            break;
        }
    }
    x
}

/// Shape of the n-th cantilever mode at `xi = x / L` (unnormalised, the integral of its square
/// over [0, 1] is 1) and its derivative with respect to xi. Written in the cancellation-free form
/// cosh - sigma sinh = ((1 - sigma) e^{bx} + (1 + sigma) e^{-bx}) / 2.
pub fn shape(n: usize, xi: f64) -> (f64, f64) {
    let b = beta_l(n);
    let (sb, cb, eb) = (b.sin(), b.cos(), (-b).exp());
    let big_s = b.sinh();
    // sigma = (cosh b + cos b) / (sinh b + sin b); 1 - sigma = (sin b - cos b - e^{-b}) / (sinh b + sin b)
    let denom = big_s + sb;
    let one_minus_sigma = (sb - cb - eb) / denom;
    let sigma = 1.0 - one_minus_sigma;
    let x = b * xi;
    let ep = x.exp();
    let em = (-x).exp();
    let ch_m_s_sh = 0.5 * (one_minus_sigma * ep + (1.0 + sigma) * em); // cosh - sigma sinh
    let sh_m_s_ch = 0.5 * (one_minus_sigma * ep - (1.0 + sigma) * em); // sinh - sigma cosh
    let phi = ch_m_s_sh - x.cos() + sigma * x.sin();
    let dphi = b * (sh_m_s_ch + x.sin() + sigma * x.cos());
    (phi, dphi)
}

/// Modes of the cantilever (with an optional point mass), mass-normalised, as natural
/// frequencies and a function giving shape and slope at any x.
#[derive(Debug, Clone)]
pub struct CantileverModes {
    /// Natural frequencies, rad/s, ascending.
    pub omega_rad_s: Vec<f64>,
    /// Ritz coefficients: mode k = sum_j coef[(j, k)] psi_j (base modes mass-normalised).
    coef: DMatrix<f64>,
    length_m: f64,
    norm: f64,
}

impl Cantilever {
    /// Natural frequency of base mode n (1-based), rad/s: (beta_n L)^2 sqrt(EI / (mu L^4)).
    pub fn omega_rad_s(&self, n: usize) -> f64 {
        let b = beta_l(n);
        b * b * (self.ei_n_m2 / (self.mass_per_length_kg_m * self.length_m.powi(4))).sqrt()
    }

    /// Every mode below `max_freq_hz` (at least one), with a point mass `added_mass_kg` at
    /// `added_mass_position_m` (Rayleigh-Ritz on the first modes below 3 x max_freq_hz plus 4).
    pub fn modes(
        &self,
        max_freq_hz: f64,
        added_mass_kg: f64,
        added_mass_position_m: f64,
    ) -> CantileverModes {
        let max_w = max_freq_hz * std::f64::consts::TAU;
        let mut n_base = 1;
        while self.omega_rad_s(n_base + 1) < 3.0 * max_w && n_base < 40 {
            n_base += 1;
        }
        n_base += 4;
        let norm = 1.0 / (self.mass_per_length_kg_m * self.length_m).sqrt();
        let xi_a = (added_mass_position_m / self.length_m).clamp(0.0, 1.0);
        let psi_a: Vec<f64> = (1..=n_base).map(|n| shape(n, xi_a).0 * norm).collect();
        let mut m = DMatrix::<f64>::identity(n_base, n_base);
        for i in 0..n_base {
            for j in 0..n_base {
                m[(i, j)] += added_mass_kg * psi_a[i] * psi_a[j];
            }
        }
        let k = DMatrix::from_diagonal(&nalgebra::DVector::from_iterator(
            n_base,
            (1..=n_base).map(|n| self.omega_rad_s(n).powi(2)),
        ));
        // M = L L^T (Cholesky, M is SPD); eigen of L^{-1} K L^{-T}.
        let chol = nalgebra::Cholesky::new(m.clone()).map(|c| c.l());
        let (omega, coef) = match chol {
            Some(l) => {
                let l_inv = l
                    .clone()
                    .try_inverse()
                    .unwrap_or_else(|| DMatrix::identity(n_base, n_base));
                let a = &l_inv * &k * l_inv.transpose();
                let a = (&a + a.transpose()) * 0.5;
                let eig = SymmetricEigen::new(a);
                let mut order: Vec<usize> = (0..n_base).collect();
                order.sort_by(|&i, &j| eig.eigenvalues[i].total_cmp(&eig.eigenvalues[j]));
                let lt_inv = l_inv.transpose();
                let mut coef = DMatrix::zeros(n_base, n_base);
                let mut omega = Vec::with_capacity(n_base);
                for (col, &i) in order.iter().enumerate() {
                    omega.push(eig.eigenvalues[i].max(0.0).sqrt());
                    let c = &lt_inv * eig.eigenvectors.column(i);
                    // sign convention: positive tip displacement
                    let tip: f64 = (0..n_base).map(|j| c[j] * shape(j + 1, 1.0).0).sum();
                    let s = if tip < 0.0 { -1.0 } else { 1.0 };
                    coef.set_column(col, &(c * s));
                }
                (omega, coef)
            }
            None => (
                (1..=n_base).map(|n| self.omega_rad_s(n)).collect(),
                DMatrix::identity(n_base, n_base),
            ),
        };
        let mut keep = omega.iter().take_while(|w| **w < max_w).count().max(1);
        keep = keep.min(n_base - 4);
        CantileverModes {
            omega_rad_s: omega[..keep].to_vec(),
            coef: coef.columns(0, keep).into_owned(),
            length_m: self.length_m,
            norm,
        }
    }
}

impl CantileverModes {
    /// Number of modes kept.
    pub fn n_modes(&self) -> usize {
        self.omega_rad_s.len()
    }

    /// Mass-normalised shape (1/sqrt(kg)) and slope (1/(m sqrt(kg))) of mode k (0-based) at x.
    pub fn shape_slope(&self, k: usize, x_m: f64) -> (f64, f64) {
        let xi = (x_m / self.length_m).clamp(0.0, 1.0);
        let mut p = 0.0;
        let mut d = 0.0;
        for j in 0..self.coef.nrows() {
            let (s, ds) = shape(j + 1, xi);
            p += self.coef[(j, k)] * s;
            d += self.coef[(j, k)] * ds;
        }
        (p * self.norm, d * self.norm / self.length_m)
    }

    /// Mean of the shape of mode k over [a, b] (Simpson, 33 points).
    pub fn mean_shape(&self, k: usize, a_m: f64, b_m: f64) -> f64 {
        if (b_m - a_m).abs() < 1e-12 {
            return self.shape_slope(k, a_m).0;
        }
        let n = 32;
        let h = (b_m - a_m) / n as f64;
        let mut s = 0.0;
        for i in 0..=n {
            let w = if i == 0 || i == n {
                1.0
            } else if i % 2 == 1 {
                4.0
            } else {
                2.0
            };
            s += w * self.shape_slope(k, a_m + i as f64 * h).0;
        }
        s * h / 3.0 / (b_m - a_m)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn roots_match_the_textbook_values() {
        // Blevins, Formulas for natural frequency and mode shape, Table 8-1.
        let known = [
            1.875_104_07,
            4.694_091_13,
            7.854_757_44,
            10.995_540_73,
            14.137_168_39,
        ];
        for (n, k) in known.iter().enumerate() {
            assert!((beta_l(n + 1) - k).abs() < 1e-7, "{n}");
        }
    }

    #[test]
    fn shapes_are_normalised_and_clamped() {
        for n in 1..=8 {
            let (p0, d0) = shape(n, 0.0);
            assert!(p0.abs() < 1e-9 && d0.abs() < 1e-9);
            assert!(
                (shape(n, 1.0).0.abs() - 2.0).abs() < 1e-6,
                "tip value 2, mode {n}"
            );
            let m = 2000;
            let s: f64 = (0..m)
                .map(|i| shape(n, (i as f64 + 0.5) / m as f64).0.powi(2))
                .sum::<f64>()
                / m as f64;
            assert!((s - 1.0).abs() < 1e-5, "mode {n}: {s}");
        }
    }

    #[test]
    fn tip_mass_lowers_mode_one_like_rayleigh() {
        let c = Cantilever {
            length_m: 0.8,
            ei_n_m2: 35.65,
            mass_per_length_kg_m: 0.3041,
        };
        let m0 = c.modes(1000.0, 0.0, 0.8);
        let m1 = c.modes(1000.0, 0.1 * 0.3041 * 0.8, 0.8);
        // with a tip mass of 10 % of the beam mass: omega ratio ~ sqrt(0.2427 / (0.2427 + 0.1)) (Rayleigh, effective mass 0.2427 m)
        let ratio = m1.omega_rad_s[0] / m0.omega_rad_s[0];
        let rayleigh = (0.2427_f64 / (0.2427 + 0.1)).sqrt();
        assert!((ratio - rayleigh).abs() < 0.01, "{ratio} vs {rayleigh}");
        assert!((m0.omega_rad_s[0] / std::f64::consts::TAU - 9.47).abs() < 0.05);
    }
}
