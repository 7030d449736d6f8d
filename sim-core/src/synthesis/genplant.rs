//! Generalised plants of Design-1, Design-2 and Design-3 (thesis Figures 4.2 to 4.4, eqs 4.4 to
//! 4.14) and the weighting filters W1, W2, We.
//!
//! Signals (Figure 4.2): `w = [n, d]`, `n` aerodynamic/sensor noise scaled by `epsilon` entering
//! at the measurement, `d` the disturbance entering at the plant input (so that d -> u is `-T`
//! and d -> y is `Tc = P S`, eq 4.5). `y_p = P (u + d)` is the plant output, `y = y_p + eps n`
//! the measurement. The controlled outputs follow the transfer functions listed in (4.4) to
//! (4.13):
//! - Design-1: `z_inf = [W1 u; We y]`, `z_2 = W2 u` (4.9, as described under 4.8).
//! - Design-2: `z_inf = [We u; W1 y_p]`, `z_2 = W2 y` (4.11: We eps KS, W1 eps T, We T, W1 Tc;
//!   W2 eps S, W2 Tc).
//! - Design-3: `z_inf = [W1 y_p; We y]`, `z_2 = W2 u` (4.13: W1 eps T, We eps S, W1 Tc, We Tc;
//!   W2 eps KS, W2 T).

use nalgebra::DMatrix;
use serde::{Deserialize, Serialize};

use super::SynthesisError;
use super::spec::WeightFilter;
use crate::lti::{StateSpace, block};

/// A generalised plant in the layout of (4.1):
/// `x' = A x + B1 w + B2 u`, `z_inf = C1 x + D11 w + D12 u`, `z_2 = C2 x + D21 w + D22 u`,
/// `y = Cy x + Dy1 w`, with the objective weights `alpha`, `beta` of (4.2).
#[derive(Debug, Clone, PartialEq)]
pub struct GeneralizedPlant {
    /// State matrix.
    pub a: DMatrix<f64>,
    /// Exogenous input matrix.
    pub b1: DMatrix<f64>,
    /// Control input matrix.
    pub b2: DMatrix<f64>,
    /// Hinf output matrix.
    pub c1: DMatrix<f64>,
    /// Hinf feedthrough from w.
    pub d11: DMatrix<f64>,
    /// Hinf feedthrough from u.
    pub d12: DMatrix<f64>,
    /// H2 output matrix.
    pub c2: DMatrix<f64>,
    /// H2 feedthrough from w (must be zero for a finite H2 norm).
    pub d21: DMatrix<f64>,
    /// H2 feedthrough from u.
    pub d22: DMatrix<f64>,
    /// Measurement matrix.
    pub cy: DMatrix<f64>,
    /// Measurement feedthrough from w.
    pub dy1: DMatrix<f64>,
    /// Weight of `||T_inf||^2` in (4.2).
    pub alpha: f64,
    /// Weight of `||T_2||^2` in (4.2).
    pub beta: f64,
}

/// JSON form of a [`GeneralizedPlant`] (`--export-generalized`): matrices as row lists.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[allow(non_snake_case)]
pub struct GeneralizedPlantJson {
    /// State matrix rows.
    pub A: Vec<Vec<f64>>,
    /// B1 rows.
    pub B1: Vec<Vec<f64>>,
    /// B2 rows.
    pub B2: Vec<Vec<f64>>,
    /// C1 rows.
    pub C1: Vec<Vec<f64>>,
    /// D11 rows.
    pub D11: Vec<Vec<f64>>,
    /// D12 rows.
    pub D12: Vec<Vec<f64>>,
    /// C2 rows.
    pub C2: Vec<Vec<f64>>,
    /// D21 rows.
    pub D21: Vec<Vec<f64>>,
    /// D22 rows.
    pub D22: Vec<Vec<f64>>,
    /// Cy rows.
    pub Cy: Vec<Vec<f64>>,
    /// Dy1 rows.
    pub Dy1: Vec<Vec<f64>>,
    /// Objective weight alpha (4.2).
    pub alpha: f64,
    /// Objective weight beta (4.2).
    pub beta: f64,
}

fn rows(m: &DMatrix<f64>) -> Vec<Vec<f64>> {
    (0..m.nrows())
        .map(|i| m.row(i).iter().copied().collect())
        .collect()
}

impl GeneralizedPlant {
    /// Number of states.
    pub fn n(&self) -> usize {
        self.a.nrows()
    }
    /// Number of exogenous inputs.
    pub fn nw(&self) -> usize {
        self.b1.ncols()
    }

    /// Checks dimensions and finiteness.
    pub fn validate(&self) -> Result<(), SynthesisError> {
        let n = self.n();
        let nw = self.nw();
        let nu = self.b2.ncols();
        let ny = self.cy.nrows();
        let checks = [
            ("A", &self.a, n, n),
            ("B1", &self.b1, n, nw),
            ("B2", &self.b2, n, nu),
            ("C1", &self.c1, self.c1.nrows(), n),
            ("D11", &self.d11, self.c1.nrows(), nw),
            ("D12", &self.d12, self.c1.nrows(), nu),
            ("C2", &self.c2, self.c2.nrows(), n),
            ("D21", &self.d21, self.c2.nrows(), nw),
            ("D22", &self.d22, self.c2.nrows(), nu),
            ("Cy", &self.cy, ny, n),
            ("Dy1", &self.dy1, ny, nw),
        ];
        for (name, m, r, c) in checks {
            if m.nrows() != r || m.ncols() != c {
                return Err(SynthesisError::IllPosed(format!(
                    "generalised plant: {name} is {}x{}, expected {r}x{c}",
                    m.nrows(),
                    m.ncols()
                )));
            }
            if m.iter().any(|v| !v.is_finite()) {
                return Err(SynthesisError::IllPosed(format!(
                    "generalised plant: {name} has a non-finite entry"
                )));
            }
        }
        if !(self.alpha >= 0.0 && self.beta >= 0.0 && self.alpha + self.beta > 0.0) {
            return Err(SynthesisError::IllPosed(format!(
                "objective weights alpha = {}, beta = {} must be >= 0 and not both 0",
                self.alpha, self.beta
            )));
        }
        Ok(())
    }

    /// The JSON export form.
    pub fn to_json(&self) -> GeneralizedPlantJson {
        GeneralizedPlantJson {
            A: rows(&self.a),
            B1: rows(&self.b1),
            B2: rows(&self.b2),
            C1: rows(&self.c1),
            D11: rows(&self.d11),
            D12: rows(&self.d12),
            C2: rows(&self.c2),
            D21: rows(&self.d21),
            D22: rows(&self.d22),
            Cy: rows(&self.cy),
            Dy1: rows(&self.dy1),
            alpha: self.alpha,
            beta: self.beta,
        }
    }

    /// The generalised plant of its JSON export form (checked by [`Self::validate`]).
    pub fn from_json(j: &GeneralizedPlantJson) -> Result<Self, SynthesisError> {
        let m = |name: &str, rows: &[Vec<f64>]| -> Result<DMatrix<f64>, SynthesisError> {
            let c = rows.first().map_or(0, Vec::len);
            if rows.iter().any(|r| r.len() != c) {
                return Err(SynthesisError::IllPosed(format!(
                    "generalised plant: the rows of {name} differ in length"
                )));
            }
            Ok(DMatrix::from_fn(rows.len(), c, |i, k| rows[i][k]))
        };
        let g = Self {
            a: m("A", &j.A)?,
            b1: m("B1", &j.B1)?,
            b2: m("B2", &j.B2)?,
            c1: m("C1", &j.C1)?,
            d11: m("D11", &j.D11)?,
            d12: m("D12", &j.D12)?,
            c2: m("C2", &j.C2)?,
            d21: m("D21", &j.D21)?,
            d22: m("D22", &j.D22)?,
            cy: m("Cy", &j.Cy)?,
            dy1: m("Dy1", &j.Dy1)?,
            alpha: j.alpha,
            beta: j.beta,
        };
        g.validate()?;
        Ok(g)
    }

    /// Hinf norm of `T_inf` and H2 norm of `T_2` with the controller `u = K y` (on this plant's
    /// scaling); an error when `K` does not stabilise the plant.
    pub fn achieved_norms(&self, k: &StateSpace) -> Result<(f64, f64), SynthesisError> {
        let cl_inf = self.hinf_plant()?.lft(k)?;
        let cl_2 = self.h2_plant()?.lft(k)?;
        if crate::lti::spectral_abscissa(&cl_inf.a) >= 0.0 {
            return Err(SynthesisError::Unstable(
                "controller does not stabilise the generalised plant".into(),
            ));
        }
        Ok((crate::lti::hinf_norm(&cl_inf)?.0, achieved_h2_norm(&cl_2)?))
    }

    /// The plant for the Hinf channel only, inputs `[w, u]`, outputs `[z_inf, y]`.
    pub fn hinf_plant(&self) -> Result<StateSpace, SynthesisError> {
        self.channel_plant(&self.c1, &self.d11, &self.d12)
    }

    /// The plant for the H2 channel only, inputs `[w, u]`, outputs `[z_2, y]`.
    pub fn h2_plant(&self) -> Result<StateSpace, SynthesisError> {
        self.channel_plant(&self.c2, &self.d21, &self.d22)
    }

    fn channel_plant(
        &self,
        c: &DMatrix<f64>,
        dw: &DMatrix<f64>,
        du: &DMatrix<f64>,
    ) -> Result<StateSpace, SynthesisError> {
        let nu = self.b2.ncols();
        let ny = self.cy.nrows();
        let b = block(&[&[&self.b1, &self.b2]]);
        let cc = block(&[&[c], &[&self.cy]]);
        let d = block(&[&[dw, du], &[&self.dy1, &DMatrix::zeros(ny, nu)]]);
        StateSpace::new(self.a.clone(), b, cc, d, None).map_err(SynthesisError::from)
    }
}

/// State-space realisation of a weighting filter (SISO), with states scaled to order one; a
/// modal filter's `cover_margin` needs the plant and is applied by
/// [`super::weights::weights_state_space`].
pub fn weight_ss(
    w: &WeightFilter,
    omega_num_default: f64,
    omega_den_default: f64,
) -> Result<StateSpace, SynthesisError> {
    match *w {
        WeightFilter::Modal {
            gain,
            zeta_num,
            zeta_den,
            omega_num_rad_s,
            omega_den_rad_s,
            rolloff_rad_s,
            ..
        } => {
            let wn = omega_num_rad_s.unwrap_or(omega_num_default);
            let wd = omega_den_rad_s.unwrap_or(omega_den_default);
            if !(wn > 0.0 && wd > 0.0 && zeta_den > 0.0 && zeta_num >= 0.0 && gain.is_finite()) {
                return Err(SynthesisError::IllPosed(format!(
                    "modal weight needs omega_num = {wn}, omega_den = {wd} > 0, zeta_den = {zeta_den} > 0, zeta_num = {zeta_num} >= 0"
                )));
            }
            // xi'' + 2 zd wd xi' + wd^2 xi = wd u; x1 = wd xi, x2 = xi'.
            let a = DMatrix::from_row_slice(2, 2, &[0.0, wd, -wd, -2.0 * zeta_den * wd]);
            let b = DMatrix::from_row_slice(2, 1, &[0.0, wd]);
            let c = DMatrix::from_row_slice(
                1,
                2,
                &[
                    gain * (wn * wn - wd * wd) / (wd * wd),
                    gain * (2.0 * zeta_num * wn - 2.0 * zeta_den * wd) / wd,
                ],
            );
            let d = DMatrix::from_element(1, 1, gain);
            let Some(wr) = rolloff_rad_s else {
                return Ok(StateSpace::new(a, b, c, d, None)?);
            };
            if !(wr > 0.0 && wr.is_finite()) {
                return Err(SynthesisError::IllPosed(format!(
                    "modal weight roll-off rolloff_rad_s = {wr} must be > 0"
                )));
            }
            // In series: x3' = wr (c x + d u - x3), output x3.
            let mut a3 = DMatrix::zeros(3, 3);
            a3.view_mut((0, 0), (2, 2)).copy_from(&a);
            a3[(2, 0)] = wr * c[(0, 0)];
            a3[(2, 1)] = wr * c[(0, 1)];
            a3[(2, 2)] = -wr;
            let b3 = DMatrix::from_row_slice(3, 1, &[0.0, wd, wr * gain]);
            let c3 = DMatrix::from_row_slice(1, 3, &[0.0, 0.0, 1.0]);
            Ok(StateSpace::new(a3, b3, c3, DMatrix::zeros(1, 1), None)?)
        }
        WeightFilter::LowPass {
            gain,
            sigma,
            omega_rad_s,
        } => {
            if !(omega_rad_s > 0.0 && gain.is_finite() && sigma.is_finite()) {
                return Err(SynthesisError::IllPosed(format!(
                    "low-pass weight needs omega = {omega_rad_s} > 0 and finite gain, sigma"
                )));
            }
            Ok(StateSpace::new(
                DMatrix::from_element(1, 1, -omega_rad_s),
                DMatrix::from_element(1, 1, omega_rad_s),
                DMatrix::from_element(1, 1, gain * sigma / omega_rad_s),
                DMatrix::zeros(1, 1),
                None,
            )?)
        }
    }
}

/// Which signal a weight filters.
#[derive(Clone, Copy, PartialEq)]
enum Sig {
    U,
    Yp,
    Y,
}

/// Builds the generalised plant of Design-1, -2 or -3 for the SISO reduced plant `p` (u -> y,
/// no feedthrough), weights `w1, w2, we` (state space, from [`weight_ss`]) and noise scaling
/// `epsilon`.
#[allow(clippy::too_many_arguments)]
pub fn build_generalized(
    design: u8,
    p: &StateSpace,
    w1: &StateSpace,
    w2: &StateSpace,
    we: &StateSpace,
    epsilon: f64,
    alpha: f64,
    beta: f64,
) -> Result<GeneralizedPlant, SynthesisError> {
    if p.ninputs() != 1 || p.noutputs() != 1 {
        return Err(SynthesisError::IllPosed(format!(
            "design plant must be SISO (u -> y); got {} inputs, {} outputs",
            p.ninputs(),
            p.noutputs()
        )));
    }
    if p.d[(0, 0)] != 0.0 {
        return Err(SynthesisError::IllPosed(
            "design plant must be strictly proper (D = 0)".into(),
        ));
    }
    if !(epsilon > 0.0 && epsilon.is_finite()) {
        return Err(SynthesisError::IllPosed(format!(
            "noise scaling epsilon = {epsilon} must be > 0"
        )));
    }
    // (inf channels, h2 channel) per design, with the weight that filters each.
    let (inf, h2): (Vec<(&StateSpace, Sig)>, (&StateSpace, Sig)) = match design {
        1 => (vec![(w1, Sig::U), (we, Sig::Y)], (w2, Sig::U)),
        2 => (vec![(we, Sig::U), (w1, Sig::Yp)], (w2, Sig::Y)),
        3 => (vec![(w1, Sig::Yp), (we, Sig::Y)], (w2, Sig::U)),
        other => {
            return Err(SynthesisError::IllPosed(format!(
                "design = {other} is not one of 1, 2, 3"
            )));
        }
    };
    let np = p.nstates();
    let mut weights: Vec<(&StateSpace, Sig)> = inf.clone();
    weights.push(h2);
    let n: usize = np + weights.iter().map(|(w, _)| w.nstates()).sum::<usize>();
    let mut a = DMatrix::zeros(n, n);
    let mut b1 = DMatrix::zeros(n, 2);
    let mut b2 = DMatrix::zeros(n, 1);
    a.view_mut((0, 0), (np, np)).copy_from(&p.a);
    b1.view_mut((0, 1), (np, 1)).copy_from(&p.b);
    b2.view_mut((0, 0), (np, 1)).copy_from(&p.b);
    // Signal s as (row over x, over w, over u).
    let sig = |s: Sig| -> (DMatrix<f64>, DMatrix<f64>, DMatrix<f64>) {
        let mut cx = DMatrix::zeros(1, n);
        let mut dw = DMatrix::zeros(1, 2);
        let mut du = DMatrix::zeros(1, 1);
        match s {
            Sig::U => du[(0, 0)] = 1.0,
            Sig::Yp => cx.view_mut((0, 0), (1, np)).copy_from(&p.c),
            Sig::Y => {
                cx.view_mut((0, 0), (1, np)).copy_from(&p.c);
                dw[(0, 0)] = epsilon;
            }
        }
        (cx, dw, du)
    };
    let mut outs: Vec<(DMatrix<f64>, DMatrix<f64>, DMatrix<f64>)> = Vec::new();
    let mut off = np;
    for (w, s) in &weights {
        let (sx, sw, su) = sig(*s);
        let k = w.nstates();
        // weight states: xw' = Aw xw + Bw s
        a.view_mut((off, off), (k, k)).copy_from(&w.a);
        let bx = &w.b * &sx;
        let mut blk = a.view_mut((off, 0), (k, n)).into_owned();
        blk += bx;
        a.view_mut((off, 0), (k, n)).copy_from(&blk);
        b1.view_mut((off, 0), (k, 2)).copy_from(&(&w.b * &sw));
        b2.view_mut((off, 0), (k, 1)).copy_from(&(&w.b * &su));
        // output: Cw xw + Dw s
        let mut cz = &sx * w.d[(0, 0)];
        let mut czw = DMatrix::zeros(1, k);
        czw.copy_from(&w.c);
        {
            let mut v = cz.view_mut((0, off), (1, k)).into_owned();
            v += czw;
            cz.view_mut((0, off), (1, k)).copy_from(&v);
        }
        outs.push((cz, &sw * w.d[(0, 0)], &su * w.d[(0, 0)]));
        off += k;
    }
    let ninf = inf.len();
    let stack = |v: &[(DMatrix<f64>, DMatrix<f64>, DMatrix<f64>)]| {
        let cx: Vec<&DMatrix<f64>> = v.iter().map(|t| &t.0).collect();
        let cw: Vec<&DMatrix<f64>> = v.iter().map(|t| &t.1).collect();
        let cu: Vec<&DMatrix<f64>> = v.iter().map(|t| &t.2).collect();
        let st = |m: Vec<&DMatrix<f64>>| {
            let r: Vec<&[&DMatrix<f64>]> = m.iter().map(std::slice::from_ref).collect();
            block(&r)
        };
        (st(cx), st(cw), st(cu))
    };
    let (c1, d11, d12) = stack(&outs[..ninf]);
    let (c2, d21, d22) = stack(&outs[ninf..]);
    let (cy, dy1, _) = sig(Sig::Y);
    let g = GeneralizedPlant {
        a,
        b1,
        b2,
        c1,
        d11,
        d12,
        c2,
        d21,
        d22,
        cy,
        dy1,
        alpha,
        beta,
    };
    g.validate()?;
    Ok(g)
}

/// H2 norm of a synthesised H2 loop: a feedthrough at round-off level (the LMI's `D_hat` from
/// its equality constraint) counts as zero; a real one makes the norm infinite.
pub fn achieved_h2_norm(sys: &StateSpace) -> Result<f64, SynthesisError> {
    let tol = 1e-10 * (1.0 + sys.c.norm() + sys.b.norm());
    if sys.d.iter().all(|v| v.abs() <= tol) && sys.d.iter().any(|v| *v != 0.0) {
        let mut clean = sys.clone();
        clean.d.fill(0.0);
        return Ok(crate::lti::h2_norm(&clean)?);
    }
    Ok(crate::lti::h2_norm(sys)?)
}
