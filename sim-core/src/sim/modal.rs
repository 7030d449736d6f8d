//! The engine's exact per-mode discretisation.
//!
//! Each mode is the damped oscillator `q'' + 2 zeta omega q' + omega^2 q = f` (thesis eq 5.4,
//! with mass-normalised mode shapes so that `f = sum_j phi(x_j) F_j`). It is advanced over one
//! step `dt` exactly for a force held constant over the step (zero-order hold):
//! `[q, v](k+1) = Phi [q, v](k) + Gamma f(k)` with `Phi = e^{A dt}` and
//! `Gamma = A^{-1} (Phi - I) [0, 1]^T`, computed once per mode in closed form.

/// Exact zero-order-hold step of one damped oscillator.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ModeStep {
    /// `e^{A dt}`, row-major `[[p00, p01], [p10, p11]]`.
    pub phi: [[f64; 2]; 2],
    /// `Gamma`: response to a unit modal force held over the step.
    pub gamma: [f64; 2],
}

impl ModeStep {
    /// Discretises `q'' + 2 zeta omega q' + omega^2 q = f` over `dt_s` (closed form for
    /// under-, critically and over-damped modes).
    pub fn new(omega_rad_s: f64, zeta: f64, dt_s: f64) -> Self {
        let w = omega_rad_s;
        let sigma = zeta * w;
        let e = (-sigma * dt_s).exp();
        // (c, s) such that Phi = e^{-sigma dt} [[c + sigma s, s], [-w^2 s, c - sigma s]],
        // where for zeta < 1: c = cos(wd dt), s = sin(wd dt) / wd; zeta = 1: c = 1, s = dt;
        // zeta > 1: c = cosh(wd dt), s = sinh(wd dt) / wd with wd = w sqrt(zeta^2 - 1).
        let (c, s) = if zeta < 1.0 {
            let wd = w * (1.0 - zeta * zeta).sqrt();
            ((wd * dt_s).cos(), (wd * dt_s).sin() / wd)
        } else if zeta == 1.0 {
            (1.0, dt_s)
        } else {
            let wd = w * (zeta * zeta - 1.0).sqrt();
            ((wd * dt_s).cosh(), (wd * dt_s).sinh() / wd)
        };
        let phi = [
            [e * (c + sigma * s), e * s],
            [-e * w * w * s, e * (c - sigma * s)],
        ];
        // Gamma = A^{-1} (Phi - I) [0, 1]^T with A^{-1} = [[-2 zeta w, -1], [w^2, 0]] / w^2.
        let gamma = [
            (1.0 - phi[1][1] - 2.0 * zeta * w * phi[0][1]) / (w * w),
            phi[0][1],
        ];
        Self { phi, gamma }
    }

    /// Advances `(q, v)` by one step under the held modal force `f`.
    #[inline(always)]
    pub fn advance(&self, q: &mut f64, v: &mut f64, f: f64) {
        let q0 = *q;
        let v0 = *v;
        *q = self.phi[0][0] * q0 + self.phi[0][1] * v0 + self.gamma[0] * f;
        *v = self.phi[1][0] * q0 + self.phi[1][1] * v0 + self.gamma[1] * f;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Reference: the 3x3 augmented matrix exponential (nalgebra) of [[A, B], [0, 0]] dt.
    fn reference(w: f64, z: f64, dt: f64) -> ModeStep {
        let m =
            nalgebra::Matrix3::new(0.0, 1.0, 0.0, -w * w, -2.0 * z * w, 1.0, 0.0, 0.0, 0.0) * dt;
        let e = m.exp();
        ModeStep {
            phi: [[e[(0, 0)], e[(0, 1)]], [e[(1, 0)], e[(1, 1)]]],
            gamma: [e[(0, 2)], e[(1, 2)]],
        }
    }

    #[test]
    fn closed_form_matches_matrix_exponential() {
        for &(w, z) in &[
            (60.0, 0.01),
            (5000.0, 0.02),
            (300.0, 0.0),
            (40.0, 1.0),
            (40.0, 2.5),
        ] {
            let dt = 1e-4;
            let a = ModeStep::new(w, z, dt);
            let b = reference(w, z, dt);
            for i in 0..2 {
                for j in 0..2 {
                    let scale = b.phi[i][j].abs().max(1e-3);
                    assert!((a.phi[i][j] - b.phi[i][j]).abs() / scale < 1e-10, "{w} {z}");
                }
                let scale = b.gamma[i].abs().max(1e-16);
                assert!(
                    (a.gamma[i] - b.gamma[i]).abs() / scale < 1e-8,
                    "{w} {z} gamma"
                );
            }
        }
    }
}
