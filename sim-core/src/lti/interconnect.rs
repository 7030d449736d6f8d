//! Analysis and interconnection of [`StateSpace`] systems (python-control `poles`,
//! `dcgain`, `series`, `parallel`, `feedback`, `lft`).

use nalgebra::{Complex, DMatrix};

use super::linalg::{eigenvalues, inverse};
use super::{ControlError, StateSpace};

/// Block-diagonal `[[a, 0], [0, b]]`.
fn blkdiag(a: &DMatrix<f64>, b: &DMatrix<f64>) -> DMatrix<f64> {
    let mut m = DMatrix::zeros(a.nrows() + b.nrows(), a.ncols() + b.ncols());
    m.view_mut((0, 0), a.shape()).copy_from(a);
    m.view_mut(a.shape(), b.shape()).copy_from(b);
    m
}

/// `[[a11, a12], [a21, a22]]`.
fn block2(
    a11: &DMatrix<f64>,
    a12: &DMatrix<f64>,
    a21: &DMatrix<f64>,
    a22: &DMatrix<f64>,
) -> DMatrix<f64> {
    let (r1, c1) = (a11.nrows(), a11.ncols());
    let mut m = DMatrix::zeros(r1 + a21.nrows(), c1 + a12.ncols());
    m.view_mut((0, 0), a11.shape()).copy_from(a11);
    m.view_mut((0, c1), a12.shape()).copy_from(a12);
    m.view_mut((r1, 0), a21.shape()).copy_from(a21);
    m.view_mut((r1, c1), a22.shape()).copy_from(a22);
    m
}

fn vstack(a: &DMatrix<f64>, b: &DMatrix<f64>) -> DMatrix<f64> {
    let mut m = DMatrix::zeros(a.nrows() + b.nrows(), a.ncols().max(b.ncols()));
    m.view_mut((0, 0), a.shape()).copy_from(a);
    m.view_mut((a.nrows(), 0), b.shape()).copy_from(b);
    m
}

fn hstack(a: &DMatrix<f64>, b: &DMatrix<f64>) -> DMatrix<f64> {
    let mut m = DMatrix::zeros(a.nrows().max(b.nrows()), a.ncols() + b.ncols());
    m.view_mut((0, 0), a.shape()).copy_from(a);
    m.view_mut((0, a.ncols()), b.shape()).copy_from(b);
    m
}

impl StateSpace {
    /// Poles (eigenvalues of A; balanced real Schur form), sorted by ascending |Im|, then
    /// ascending Re, then Im (so a conjugate pair appears as `-j` before `+j`).
    pub fn poles(&self) -> Result<Vec<Complex<f64>>, ControlError> {
        let mut p = eigenvalues(&self.a)?;
        sort_poles(&mut p);
        Ok(p)
    }

    /// `true` when asymptotically stable: continuous, all poles with `Re < 0`; discrete, all
    /// poles with `|z| < 1`. A system whose eigenvalues cannot be computed is reported unstable.
    pub fn is_stable(&self) -> bool {
        match self.poles() {
            Ok(p) => match self.dt {
                None => p.iter().all(|l| l.re < 0.0),
                Some(_) => p.iter().all(|l| l.norm() < 1.0),
            },
            Err(_) => false,
        }
    }

    /// Steady-state gain (python-control `dcgain`): `D - C A^-1 B` (continuous) or
    /// `D + C (I - A)^-1 B` (discrete). Error when the system has a pole at s = 0 (z = 1).
    pub fn dcgain(&self) -> Result<DMatrix<f64>, ControlError> {
        let n = self.nstates();
        if n == 0 {
            return Ok(self.d.clone());
        }
        let m = match self.dt {
            None => -&self.a,
            Some(_) => DMatrix::identity(n, n) - &self.a,
        };
        let x = m
            .lu()
            .solve(&self.b)
            .filter(|x| x.iter().all(|v| v.is_finite()))
            .ok_or_else(|| {
                ControlError::Singular("dcgain: the system has a pole at s = 0 (z = 1)".into())
            })?;
        Ok(&self.d + &self.c * x)
    }

    fn same_domain(&self, other: &Self, op: &str) -> Result<(), ControlError> {
        match (self.dt, other.dt) {
            (None, None) => Ok(()),
            (Some(a), Some(b)) if (a - b).abs() <= 1e-12 * a.abs().max(b.abs()) => Ok(()),
            _ => Err(ControlError::Domain(format!(
                "{op}: sample times differ ({:?} s vs {:?} s)",
                self.dt, other.dt
            ))),
        }
    }

    /// `self` with the signal names of an interconnection: the input names of `inputs`, the
    /// output names of `outputs`, the states of `first` then `second`.
    fn named_after(mut self, inputs: &Self, outputs: &Self, first: &Self, second: &Self) -> Self {
        self.input_names.clone_from(&inputs.input_names);
        self.output_names.clone_from(&outputs.output_names);
        self.state_names = first
            .state_names
            .iter()
            .chain(&second.state_names)
            .cloned()
            .collect();
        self
    }

    /// Series connection, python-control `series(self, other)` = `other * self`: the outputs
    /// of `self` drive the inputs of `other`. States `[x_self; x_other]`; inputs of `self`,
    /// outputs of `other`.
    pub fn series(&self, other: &Self) -> Result<Self, ControlError> {
        self.same_domain(other, "series")?;
        if self.noutputs() != other.ninputs() {
            return Err(ControlError::Dimension(format!(
                "series: first system has {} outputs, second has {} inputs",
                self.noutputs(),
                other.ninputs()
            )));
        }
        let a = block2(
            &self.a,
            &DMatrix::zeros(self.nstates(), other.nstates()),
            &(&other.b * &self.c),
            &other.a,
        );
        let b = vstack(&self.b, &(&other.b * &self.d));
        let c = hstack(&(&other.d * &self.c), &other.c);
        let d = &other.d * &self.d;
        let s = Self::new(a, b, c, d, self.dt)?;
        Ok(s.named_after(self, other, self, other))
    }

    /// Parallel connection, python-control `parallel(self, other)` = `self + other`: same
    /// inputs, outputs added. States `[x_self; x_other]`.
    pub fn parallel(&self, other: &Self) -> Result<Self, ControlError> {
        self.same_domain(other, "parallel")?;
        if self.ninputs() != other.ninputs() || self.noutputs() != other.noutputs() {
            return Err(ControlError::Dimension(format!(
                "parallel: {}x{} and {}x{} systems (outputs x inputs) differ",
                self.noutputs(),
                self.ninputs(),
                other.noutputs(),
                other.ninputs()
            )));
        }
        let a = blkdiag(&self.a, &other.a);
        let b = vstack(&self.b, &other.b);
        let c = hstack(&self.c, &other.c);
        let d = &self.d + &other.d;
        let s = Self::new(a, b, c, d, self.dt)?;
        Ok(s.named_after(self, self, self, other))
    }

    /// Feedback connection, python-control `feedback(self, other, sign)`: `self` in the
    /// forward path, `other` in the return path, `u_self = r + sign * y_other`,
    /// `u_other = y_self`; the result maps `r` to `y_self`. `sign = -1.0` is negative
    /// feedback (python-control's default). States `[x_self; x_other]`. Error `Singular` when
    /// the algebraic loop `I - sign D_other D_self` is singular.
    pub fn feedback(&self, other: &Self, sign: f64) -> Result<Self, ControlError> {
        self.same_domain(other, "feedback")?;
        if !sign.is_finite() {
            return Err(ControlError::Argument(format!(
                "feedback sign {sign} must be finite (use -1 or +1)"
            )));
        }
        if other.ninputs() != self.noutputs() || other.noutputs() != self.ninputs() {
            return Err(ControlError::Dimension(format!(
                "feedback: forward system is {}x{}, return system must be {}x{} (outputs x inputs), got {}x{}",
                self.noutputs(),
                self.ninputs(),
                self.ninputs(),
                self.noutputs(),
                other.noutputs(),
                other.ninputs()
            )));
        }
        let (a1, b1, c1, d1) = (&self.a, &self.b, &self.c, &self.d);
        let (a2, b2, c2, d2) = (&other.a, &other.b, &other.c, &other.d);
        let m1 = self.ninputs();
        let f = DMatrix::identity(m1, m1) - d2 * d1 * sign;
        let e = inverse(&f, "feedback: algebraic loop I - sign D2 D1")?;
        // u1 = E (r + sign D2 C1 x1 + sign C2 x2), y1 = C1 x1 + D1 u1
        let u_x1 = &e * d2 * c1 * sign;
        let u_x2 = &e * c2 * sign;
        let y_x1 = c1 + d1 * &u_x1;
        let y_x2 = d1 * &u_x2;
        let a = block2(
            &(a1 + b1 * &u_x1),
            &(b1 * &u_x2),
            &(b2 * &y_x1),
            &(a2 + b2 * &y_x2),
        );
        let b = vstack(&(b1 * &e), &(b2 * d1 * &e));
        let c = hstack(&y_x1, &y_x2);
        let d = d1 * &e;
        let s = Self::new(a, b, c, d, self.dt)?;
        Ok(s.named_after(self, self, self, other))
    }

    /// Lower linear fractional transformation `F_l(self, k)` (python-control `lft(P, K)` with
    /// default `nu`, `ny`): the last `k.noutputs()` inputs of `self` are the control inputs
    /// `u`, the last `k.ninputs()` outputs of `self` are the measurements `y`, and `u = K y`.
    /// The result maps the remaining inputs `w` to the remaining outputs `z`; states
    /// `[x_P; x_K]`. Error `Singular` when `I - D_K D22` is singular (ill-posed loop).
    pub fn lft(&self, k: &Self) -> Result<Self, ControlError> {
        self.same_domain(k, "lft")?;
        let (nu, ny) = (k.noutputs(), k.ninputs());
        if nu > self.ninputs() || ny > self.noutputs() {
            return Err(ControlError::Dimension(format!(
                "lft: K has {ny} inputs and {nu} outputs, P only {} outputs and {} inputs",
                self.noutputs(),
                self.ninputs()
            )));
        }
        let nw = self.ninputs() - nu;
        let nz = self.noutputs() - ny;
        let n = self.nstates();
        let b1 = self.b.columns(0, nw).clone_owned();
        let b2 = self.b.columns(nw, nu).clone_owned();
        let c1 = self.c.rows(0, nz).clone_owned();
        let c2 = self.c.rows(nz, ny).clone_owned();
        let d11 = self.d.view((0, 0), (nz, nw)).clone_owned();
        let d12 = self.d.view((0, nw), (nz, nu)).clone_owned();
        let d21 = self.d.view((nz, 0), (ny, nw)).clone_owned();
        let d22 = self.d.view((nz, nw), (ny, nu)).clone_owned();
        let f = DMatrix::identity(nu, nu) - &k.d * &d22;
        let fi = inverse(&f, "lft: ill-posed loop, I - D_K D22")?;
        // u = F (D_K C2 x + C_K x_K + D_K D21 w)
        let u_x = &fi * &k.d * &c2;
        let u_xk = &fi * &k.c;
        let u_w = &fi * &k.d * &d21;
        // y = C2 x + D21 w + D22 u
        let y_x = &c2 + &d22 * &u_x;
        let y_xk = &d22 * &u_xk;
        let y_w = &d21 + &d22 * &u_w;
        let a = block2(
            &(&self.a + &b2 * &u_x),
            &(&b2 * &u_xk),
            &(&k.b * &y_x),
            &(&k.a + &k.b * &y_xk),
        );
        let b = vstack(&(&b1 + &b2 * &u_w), &(&k.b * &y_w));
        let c = hstack(&(&c1 + &d12 * &u_x), &(&d12 * &u_xk));
        let d = &d11 + &d12 * &u_w;
        let _ = n;
        let mut s = Self::new(a, b, c, d, self.dt)?;
        s.input_names = self.input_names[..nw].to_vec();
        s.output_names = self.output_names[..nz].to_vec();
        s.state_names = self
            .state_names
            .iter()
            .chain(&k.state_names)
            .cloned()
            .collect();
        Ok(s)
    }

    /// The subsystem from the listed inputs to the listed outputs (indices, in that order).
    pub fn subsystem(&self, inputs: &[usize], outputs: &[usize]) -> Result<Self, ControlError> {
        if let Some(&i) = inputs.iter().find(|&&i| i >= self.ninputs()) {
            return Err(ControlError::Argument(format!(
                "input index {i} out of range 0..{}",
                self.ninputs()
            )));
        }
        if let Some(&o) = outputs.iter().find(|&&o| o >= self.noutputs()) {
            return Err(ControlError::Argument(format!(
                "output index {o} out of range 0..{}",
                self.noutputs()
            )));
        }
        let b = self.b.select_columns(inputs);
        let c = self.c.select_rows(outputs);
        let d = self.d.select_rows(outputs).select_columns(inputs);
        let mut s = Self::new(self.a.clone(), b, c, d, self.dt)?;
        s.input_names = inputs
            .iter()
            .map(|&i| self.input_names[i].clone())
            .collect();
        s.output_names = outputs
            .iter()
            .map(|&o| self.output_names[o].clone())
            .collect();
        s.state_names.clone_from(&self.state_names);
        Ok(s)
    }
}

/// Sorts eigenvalues by ascending |Im|, then Re, then Im.
pub(crate) fn sort_poles(p: &mut [Complex<f64>]) {
    p.sort_by(|x, y| {
        x.im.abs()
            .total_cmp(&y.im.abs())
            .then(x.re.total_cmp(&y.re))
            .then(x.im.total_cmp(&y.im))
    });
}

#[cfg(test)]
mod tests {
    use super::*;

    fn first_order(k: f64, tau: f64) -> StateSpace {
        // k / (tau s + 1)
        StateSpace::new(
            DMatrix::from_element(1, 1, -1.0 / tau),
            DMatrix::from_element(1, 1, 1.0),
            DMatrix::from_element(1, 1, k / tau),
            DMatrix::zeros(1, 1),
            None,
        )
        .unwrap()
    }

    #[test]
    fn series_parallel_feedback_dc_gains() {
        let g1 = first_order(2.0, 0.5);
        let g2 = first_order(3.0, 0.1);
        assert!((g1.series(&g2).unwrap().dcgain().unwrap()[(0, 0)] - 6.0).abs() < 1e-12);
        assert!((g1.parallel(&g2).unwrap().dcgain().unwrap()[(0, 0)] - 5.0).abs() < 1e-12);
        // negative feedback: G / (1 + G H) at dc: 2 / (1 + 6) ; positive: 2 / (1 - 6)
        let neg = g1.feedback(&g2, -1.0).unwrap();
        assert!((neg.dcgain().unwrap()[(0, 0)] - 2.0 / 7.0).abs() < 1e-12);
        assert!(neg.is_stable());
        let pos = g1.feedback(&g2, 1.0).unwrap();
        assert!((pos.dcgain().unwrap()[(0, 0)] + 2.0 / 5.0).abs() < 1e-12);
        assert!(!pos.is_stable());
    }

    #[test]
    fn feedback_closed_form_poles() {
        // 1/(s(s+1)) with unity negative feedback: s^2 + s + 1 -> -0.5 +- j sqrt(3)/2
        let g = StateSpace::new(
            DMatrix::from_row_slice(2, 2, &[0.0, 1.0, 0.0, -1.0]),
            DMatrix::from_row_slice(2, 1, &[0.0, 1.0]),
            DMatrix::from_row_slice(1, 2, &[1.0, 0.0]),
            DMatrix::zeros(1, 1),
            None,
        )
        .unwrap();
        let one = StateSpace::new(
            DMatrix::zeros(0, 0),
            DMatrix::zeros(0, 1),
            DMatrix::zeros(1, 0),
            DMatrix::from_element(1, 1, 1.0),
            None,
        )
        .unwrap();
        let p = g.feedback(&one, -1.0).unwrap().poles().unwrap();
        assert!(
            (p[0] - Complex::new(-0.5, -(3f64.sqrt()) / 2.0)).norm() < 1e-12,
            "{p:?}"
        );
        assert!((p[1] - Complex::new(-0.5, 3f64.sqrt() / 2.0)).norm() < 1e-12);
    }

    #[test]
    fn lft_with_static_gain_matches_feedback() {
        // P = [[0, G], [1, -G]]-like: z = y_plant, y = -y_plant... use P: inputs [w, u], z = G(w+u), y = G(w+u)
        let g = first_order(2.0, 0.5);
        let p = StateSpace::new(
            g.a.clone(),
            DMatrix::from_row_slice(1, 2, &[1.0, 1.0]),
            DMatrix::from_row_slice(2, 1, &[g.c[(0, 0)], g.c[(0, 0)]]),
            DMatrix::zeros(2, 2),
            None,
        )
        .unwrap();
        let k = StateSpace::new(
            DMatrix::zeros(0, 0),
            DMatrix::zeros(0, 1),
            DMatrix::zeros(1, 0),
            DMatrix::from_element(1, 1, -0.5),
            None,
        )
        .unwrap();
        let cl = p.lft(&k).unwrap();
        // z = G w / (1 + 0.5 G): dc 2 / 2 = 1
        assert!((cl.dcgain().unwrap()[(0, 0)] - 1.0).abs() < 1e-12);
        assert_eq!(cl.ninputs(), 1);
        assert_eq!(cl.noutputs(), 1);
        let fb = g.feedback(&k.subsystem(&[0], &[0]).unwrap(), 1.0).unwrap();
        assert!((fb.poles().unwrap()[0] - cl.poles().unwrap()[0]).norm() < 1e-12);
    }

    #[test]
    fn mismatched_systems_are_refused() {
        let g = first_order(1.0, 1.0);
        let mut gd = g.clone();
        gd.dt = Some(0.1);
        assert!(matches!(g.series(&gd), Err(ControlError::Domain(_))));
        assert!(matches!(
            g.subsystem(&[1], &[0]),
            Err(ControlError::Argument(_))
        ));
    }
}
