//! Mixed H2/Hinf output-feedback synthesis by LMIs (Scherer, Gahinet and Chilali 1997,
//! "Multiobjective output-feedback control via LMI optimization"; MATLAB `hinfmix`), solved
//! with Clarabel's PSD cones. Native targets only (Clarabel's SDP path needs BLAS/LAPACK).
//!
//! Change of variables: X, Y (symmetric), A_hat, B_hat, C_hat, D_hat. Minimises
//! `alpha gamma^2 + beta trace(Q)` (4.2) subject to the Hinf LMI (bound gamma on `T_inf`), the
//! H2 LMIs (`||T_2||_2^2 < trace(Q)`, with `D21 + D22 D_hat Dy1 = 0` so the H2 channel has no
//! feedthrough) and `[Y I; I X] > 0` (4.3), and reconstructs the controller at the optimum
//! from `N M^T = I - XY` (SVD). Only when `I - XY` is too ill-conditioned there, a second
//! solve backs gamma^2 and trace(Q) off by `backoff` each and maximises the coupling margin.

use std::collections::BTreeMap;

use clarabel::algebra::CscMatrix;
use clarabel::solver::{DefaultSettings, DefaultSolver, IPSolver, SolverStatus, SupportedConeT};
use nalgebra::DMatrix;

use super::SynthesisError;
use super::genplant::GeneralizedPlant;
pub use super::lmi_job::{BoundedRealForm, LmiOptions, LmiSolution};
use crate::lti::StateSpace;

/// `(M + M^T) / 2`.
fn sym(m: &DMatrix<f64>) -> DMatrix<f64> {
    (m + m.transpose()) * 0.5
}

/// An affine matrix expression `C0 + sum_k x_k T_k`.
#[derive(Debug, Clone)]
struct Aff {
    c0: DMatrix<f64>,
    t: BTreeMap<usize, DMatrix<f64>>,
}

impl Aff {
    fn constant(m: DMatrix<f64>) -> Self {
        Self {
            c0: m,
            t: BTreeMap::new(),
        }
    }
    fn zeros(r: usize, c: usize) -> Self {
        Self::constant(DMatrix::zeros(r, c))
    }
    fn nrows(&self) -> usize {
        self.c0.nrows()
    }
    fn ncols(&self) -> usize {
        self.c0.ncols()
    }
    fn lmul(&self, m: &DMatrix<f64>) -> Self {
        Self {
            c0: m * &self.c0,
            t: self.t.iter().map(|(k, v)| (*k, m * v)).collect(),
        }
    }
    fn rmul(&self, m: &DMatrix<f64>) -> Self {
        Self {
            c0: &self.c0 * m,
            t: self.t.iter().map(|(k, v)| (*k, v * m)).collect(),
        }
    }
    fn tr(&self) -> Self {
        Self {
            c0: self.c0.transpose(),
            t: self.t.iter().map(|(k, v)| (*k, v.transpose())).collect(),
        }
    }
    fn add(&self, o: &Self) -> Self {
        let mut r = self.clone();
        r.c0 += &o.c0;
        for (k, v) in &o.t {
            r.t.entry(*k)
                .and_modify(|x| *x += v)
                .or_insert_with(|| v.clone());
        }
        r
    }
    fn neg(&self) -> Self {
        Self {
            c0: -&self.c0,
            t: self.t.iter().map(|(k, v)| (*k, -v)).collect(),
        }
    }
    fn plus_const(&self, m: &DMatrix<f64>) -> Self {
        let mut r = self.clone();
        r.c0 += m;
        r
    }
    /// Symmetric block matrix from the lower triangle (`lower[i][j]`, j <= i).
    fn sym_blocks(lower: &[Vec<Aff>]) -> Self {
        let sizes: Vec<usize> = lower.iter().map(|r| r[r.len() - 1].nrows()).collect();
        let n: usize = sizes.iter().sum();
        let mut out = Aff::zeros(n, n);
        let offs: Vec<usize> = sizes
            .iter()
            .scan(0, |s, &x| {
                let o = *s;
                *s += x;
                Some(o)
            })
            .collect();
        for (i, row) in lower.iter().enumerate() {
            for (j, b) in row.iter().enumerate() {
                out.place(b, offs[i], offs[j]);
                if i != j {
                    out.place(&b.tr(), offs[j], offs[i]);
                }
            }
        }
        out
    }
    fn place(&mut self, b: &Aff, r0: usize, c0: usize) {
        let (r, c) = (b.nrows(), b.ncols());
        let (nr, nc) = (self.nrows(), self.ncols());
        let mut v = self.c0.view_mut((r0, c0), (r, c)).into_owned();
        v += &b.c0;
        self.c0.view_mut((r0, c0), (r, c)).copy_from(&v);
        for (k, m) in &b.t {
            let e = self.t.entry(*k).or_insert_with(|| DMatrix::zeros(nr, nc));
            let mut v = e.view_mut((r0, c0), (r, c)).into_owned();
            v += m;
            e.view_mut((r0, c0), (r, c)).copy_from(&v);
        }
    }
}

/// Scalar variables of the SDP.
#[derive(Debug, Default)]
struct Vars {
    n: usize,
}

impl Vars {
    fn scalar(&mut self) -> (usize, Aff) {
        let k = self.n;
        self.n += 1;
        let mut a = Aff::zeros(1, 1);
        a.t.insert(k, DMatrix::from_element(1, 1, 1.0));
        (k, a)
    }
    fn full(&mut self, r: usize, c: usize) -> (Vec<usize>, Aff) {
        let mut a = Aff::zeros(r, c);
        let mut idx = Vec::new();
        for j in 0..c {
            for i in 0..r {
                let k = self.n;
                self.n += 1;
                let mut e = DMatrix::zeros(r, c);
                e[(i, j)] = 1.0;
                a.t.insert(k, e);
                idx.push(k);
            }
        }
        (idx, a)
    }
    fn sym(&mut self, n: usize) -> (Vec<(usize, usize, usize)>, Aff) {
        let mut a = Aff::zeros(n, n);
        let mut idx = Vec::new();
        for j in 0..n {
            for i in 0..=j {
                let k = self.n;
                self.n += 1;
                let mut e = DMatrix::zeros(n, n);
                e[(i, j)] = 1.0;
                e[(j, i)] = 1.0;
                a.t.insert(k, e);
                idx.push((i, j, k));
            }
        }
        (idx, a)
    }
}

/// Collects cone constraints in Clarabel's form `A x + s = b`, `s` in the cone.
#[derive(Debug, Default)]
struct Problem {
    rows: Vec<(usize, usize, f64)>,
    b: Vec<f64>,
    cones: Vec<SupportedConeT<f64>>,
}

impl Problem {
    /// `M(x) >= 0` (symmetric expression).
    fn psd(&mut self, m: &Aff) {
        let n = m.nrows();
        let s2 = std::f64::consts::SQRT_2;
        let base = self.b.len();
        let mut r = base;
        for j in 0..n {
            for i in 0..=j {
                let f = if i == j { 1.0 } else { s2 };
                self.b.push(f * m.c0[(i, j)]);
                for (k, t) in &m.t {
                    let v = t[(i, j)];
                    if v != 0.0 {
                        self.rows.push((r, *k, -f * v));
                    }
                }
                r += 1;
            }
        }
        self.cones.push(SupportedConeT::PSDTriangleConeT(n));
    }
    /// Every entry of `M(x)` equal to zero.
    fn zero(&mut self, m: &Aff) {
        let base = self.b.len();
        let mut count = 0;
        for j in 0..m.ncols() {
            for i in 0..m.nrows() {
                let r = base + count;
                self.b.push(-m.c0[(i, j)]);
                for (k, t) in &m.t {
                    let v = t[(i, j)];
                    if v != 0.0 {
                        self.rows.push((r, *k, v));
                    }
                }
                count += 1;
            }
        }
        if count > 0 {
            self.cones.push(SupportedConeT::ZeroConeT(count));
        }
    }
    /// Scalar `a(x) >= 0`.
    fn nonneg(&mut self, m: &Aff) {
        let r = self.b.len();
        self.b.push(m.c0[(0, 0)]);
        for (k, t) in &m.t {
            self.rows.push((r, *k, -t[(0, 0)]));
        }
        self.cones.push(SupportedConeT::NonnegativeConeT(1));
    }

    fn solve(
        &self,
        nvars: usize,
        q: &[f64],
    ) -> Result<(Vec<f64>, SolverStatus, u32), SynthesisError> {
        let m = self.b.len();
        let (i, (j, v)): (Vec<usize>, (Vec<usize>, Vec<f64>)) =
            self.rows.iter().map(|&(r, c, v)| (r, (c, v))).unzip();
        let a = CscMatrix::new_from_triplets(m, nvars, i, j, v);
        let p = CscMatrix::zeros((nvars, nvars));
        let settings = DefaultSettings {
            verbose: false,
            max_iter: 400,
            // faer's sparse LDL: about 6x faster than the default QDLDL on the blade problems;
            // faer does not build for wasm32 (the page's design worker), which uses QDLDL.
            direct_solve_method: if cfg!(target_arch = "wasm32") {
                "qdldl"
            } else {
                "faer"
            }
            .into(),
            ..DefaultSettings::default()
        };
        let mut solver = DefaultSolver::new(&p, q, &a, &self.b, &self.cones, settings)
            .map_err(|e| SynthesisError::Solver(format!("Clarabel setup: {e:?}")))?;
        solver.set_termination_callback(|info| {
            super::lmi_job::report_iteration(info.iterations);
            false
        });
        solver.solve();
        let sol = &solver.solution;
        Ok((sol.x.clone(), sol.status, sol.iterations))
    }
}

fn value(a: &Aff, x: &[f64]) -> DMatrix<f64> {
    let mut m = a.c0.clone();
    for (k, t) in &a.t {
        m += t * x[*k];
    }
    m
}

/// Mixed H2/Hinf synthesis on the generalised plant `g` (alpha, beta taken from `g`; alpha = 0
/// drops the Hinf constraint, beta = 0 the H2 constraints). When Clarabel stops with a numerical
/// error or the reconstruction is ill-conditioned, retries with other strictness margins and
/// variable bounds, and last in a rescaled time (the lightly damped blade problems are badly
/// conditioned); infeasibility is reported at once.
pub fn mixed_h2_hinf(
    g: &GeneralizedPlant,
    opts: &LmiOptions,
) -> Result<LmiSolution, SynthesisError> {
    let tries = [
        *opts,
        LmiOptions {
            margin: opts.margin * 10.0,
            ..*opts
        },
        LmiOptions {
            margin: opts.margin * 0.1,
            bound: opts.bound * 10.0,
            ..*opts
        },
        LmiOptions {
            margin: opts.margin * 10.0,
            bound: opts.bound * 0.1,
            backoff: opts.backoff * 2.0,
            ..*opts
        },
    ];
    let mut last = None;
    for t in &tries {
        match mixed_once(g, t) {
            Ok(s) => return Ok(s),
            Err(e @ (SynthesisError::Solver(_) | SynthesisError::Numerical(_))) => last = Some(e),
            Err(e) => return Err(e),
        }
    }
    // Last, time rescaled: on a plant spanning two decades of lightly damped poles (a W1 with
    // the (4.8) peaks) Clarabel can fail unscaled (docs/model.md §6); on the blade problems as
    // built scaling is worse, so it comes last.
    for w0 in frequency_scales(&g.a) {
        match mixed_once(&time_scaled(g, w0), opts) {
            Ok(s) => return Ok(unscaled(s, w0)),
            Err(e @ (SynthesisError::Solver(_) | SynthesisError::Numerical(_))) => last = Some(e),
            Err(e) => return Err(e),
        }
    }
    Err(last.unwrap_or_else(|| SynthesisError::Solver("no attempt made".into())))
}

/// The time scales tried after the plant as built fails, rad/s: 15 % and 30 % of the way from
/// the slowest to the fastest pole on a log scale (on the lumped MR patch with the peaks,
/// 100 rad/s solves where 300 and 1000 do not).
fn frequency_scales(a: &DMatrix<f64>) -> Vec<f64> {
    let mags: Vec<f64> = crate::lti::eigenvalues(a)
        .map(|e| e.iter().map(|l| l.norm()).filter(|m| *m > 0.0).collect())
        .unwrap_or_default();
    let (lo, hi) = mags.iter().fold((f64::INFINITY, 0.0_f64), |(lo, hi), m| {
        (lo.min(*m), hi.max(*m))
    });
    if !(lo.is_finite() && hi > lo * 10.0) {
        return Vec::new();
    }
    [0.15, 0.3]
        .iter()
        .map(|k| lo * (hi / lo).powf(*k))
        .collect()
}

/// `g` in the time scale `s' = s / w0`: `A, B1, B2` divided by `w0`, and `beta` times `w0` so
/// the objective (4.2) is the same (`||T_2||^2` scales by `1 / w0`, `||T_inf||` not at all).
fn time_scaled(g: &GeneralizedPlant, w0: f64) -> GeneralizedPlant {
    GeneralizedPlant {
        a: &g.a / w0,
        b1: &g.b1 / w0,
        b2: &g.b2 / w0,
        beta: g.beta * w0,
        ..g.clone()
    }
}

/// The solution of [`time_scaled`]`(g, w0)` back in the original time: the controller's `A, B`
/// times `w0`, the H2 bound times `sqrt(w0)`.
fn unscaled(mut s: LmiSolution, w0: f64) -> LmiSolution {
    s.controller.a *= w0;
    s.controller.b *= w0;
    s.h2_bound *= w0.sqrt();
    s
}

fn mixed_once(g: &GeneralizedPlant, opts: &LmiOptions) -> Result<LmiSolution, SynthesisError> {
    g.validate()?;
    let n = g.n();
    let nw = g.nw();
    let nu = g.b2.ncols();
    let ny = g.cy.nrows();
    let nz1 = g.c1.nrows();
    let nz2 = g.c2.nrows();
    let use_inf = g.alpha > 0.0;
    let use_h2 = g.beta > 0.0;
    // No frequency normalisation: on the blade problems it left Clarabel short of the optimum
    // (status AlmostSolved, objective 25 % high) where the plant as built solves to optimality.
    let (a, b1, b2) = (&g.a, &g.b1, &g.b2);
    let (c1, d11, d12) = (&g.c1, &g.d11, &g.d12);
    let (c2, d21, d22) = (&g.c2, &g.d21, &g.d22);
    let (cy, dy1) = (&g.cy, &g.dy1);

    if use_h2 {
        // The H2 channel needs D21 + D22 D_hat Dy1 = 0 for some D_hat: check solvability
        // later via the solver; refuse obviously impossible D21 when D22 or Dy1 vanish.
        if d21.norm() > 0.0 && (d22.norm() == 0.0 || dy1.norm() == 0.0) {
            return Err(SynthesisError::IllPosed(
                "H2 channel has a direct feedthrough D21 that no controller can cancel: its H2 norm is infinite".into(),
            ));
        }
    }

    let build =
        |stage2: Option<(f64, f64, f64, f64)>| -> Result<(Problem, Vars, Vec<Aff>), SynthesisError> {
            let mut v = Vars::default();
            let (_, x) = v.sym(n);
            let (_, y) = v.sym(n);
            let (_, ah) = v.full(n, n);
            let (_, bh) = v.full(n, ny);
            let (_, ch) = v.full(nu, n);
            let (_, dh) = v.full(nu, ny);
            let (_, gg) = v.scalar();
            let (_, q) = v.sym(nz2.max(1));
            let (_, tt) = v.scalar();
            let mut p = Problem::default();
            let eye = |k: usize| DMatrix::<f64>::identity(k, k);
            let mrg = opts.margin;

            let m11 = y
                .lmul(a)
                .add(&y.rmul(&a.transpose()))
                .add(&ch.lmul(b2))
                .add(&ch.lmul(b2).tr());
            let acl = dh.lmul(b2).rmul(cy).plus_const(a); // A + B2 Dh Cy
            let m21 = ah.add(&acl.tr());
            let m22 = x
                .rmul(a)
                .add(&x.lmul(&a.transpose()))
                .add(&bh.rmul(cy))
                .add(&bh.rmul(cy).tr());
            let b1cl = dh.lmul(b2).rmul(dy1).plus_const(b1); // B1 + B2 Dh Dy1
            let xb1 = x.rmul(b1).add(&bh.rmul(dy1)); // X B1 + Bh Dy1
            // coupling [Y I; I X] > 0
            // In stage 2, [Y I; I X - t I] >= 0 with t maximised keeps X - Y^-1 (and so I - XY)
            // away from singular.
            let tn = {
                let mut m = Aff::zeros(n, n);
                for (k, e) in &tt.t {
                    m.t.insert(*k, e[(0, 0)] * eye(n));
                }
                m
            };
            let x_shift = if stage2.is_some() {
                x.add(&tn.neg())
            } else {
                x.clone()
            };
            let cpl = Aff::sym_blocks(&[vec![y.clone()], vec![Aff::constant(eye(n)), x_shift]]);
            p.psd(&cpl.plus_const(&(-eye(2 * n) * mrg)));

            if use_inf {
                let m41 = y.lmul(c1).add(&ch.lmul(d12));
                let m42 = dh.lmul(d12).rmul(cy).plus_const(c1);
                let m43 = dh.lmul(d12).rmul(dy1).plus_const(d11);
                // -gamma^2 I (gamma^2 = g) on one side, -I on the other.
                let minus_g = |k: usize| {
                    let mut t = Aff::zeros(k, k);
                    for (j, m) in &gg.t {
                        t.t.insert(*j, m[(0, 0)] * eye(k));
                    }
                    t.neg()
                };
                let (win, wout) = match opts.form {
                    BoundedRealForm::GammaSquaredOnInput => {
                        (minus_g(nw), Aff::constant(-eye(nz1)))
                    }
                    BoundedRealForm::GammaSquaredOnOutput => {
                        (Aff::constant(-eye(nw)), minus_g(nz1))
                    }
                };
                let lmi = Aff::sym_blocks(&[
                    vec![m11.clone()],
                    vec![m21.clone(), m22.clone()],
                    vec![b1cl.tr(), xb1.tr(), win],
                    vec![m41, m42, m43, wout],
                ]);
                p.psd(&lmi.neg().plus_const(&(-eye(lmi.nrows()) * mrg)));
            }
            if use_h2 {
                let lmi = Aff::sym_blocks(&[
                    vec![m11.clone()],
                    vec![m21.clone(), m22.clone()],
                    vec![b1cl.tr(), xb1.tr(), Aff::constant(-eye(nw))],
                ]);
                p.psd(&lmi.neg().plus_const(&(-eye(lmi.nrows()) * mrg)));
                let r1 = y.lmul(c2).add(&ch.lmul(d22));
                let r2 = dh.lmul(d22).rmul(cy).plus_const(c2);
                let lmi2 = Aff::sym_blocks(&[
                    vec![q.clone()],
                    vec![r1.tr(), y.clone()],
                    vec![r2.tr(), Aff::constant(eye(n)), x.clone()],
                ]);
                p.psd(&lmi2.plus_const(&(-eye(lmi2.nrows()) * mrg)));
                p.zero(&dh.lmul(d22).rmul(dy1).plus_const(d21));
            }
            // objective expression alpha g + beta trace(Q)
            let mut obj = Aff::zeros(1, 1);
            if use_inf {
                obj = obj.add(&Aff {
                    c0: DMatrix::zeros(1, 1),
                    t: gg.t.iter().map(|(k, m)| (*k, m * g.alpha)).collect(),
                });
            } else {
                // g unused: pin it to zero.
                p.zero(&gg);
            }
            let mut tr = Aff::zeros(1, 1);
            for i in 0..nz2 {
                let mut e = DMatrix::zeros(nz2, 1);
                e[(i, 0)] = 1.0;
                tr = tr.add(&q.lmul(&e.transpose()).rmul(&e));
            }
            if use_h2 {
                obj = obj.add(&Aff {
                    c0: DMatrix::zeros(1, 1),
                    t: tr.t.iter().map(|(k, m)| (*k, m * g.beta)).collect(),
                });
            } else {
                p.zero(&q);
            }
            let (rx, ry) = match stage2 {
                Some((g_bound, q_bound, rx, ry)) => {
                    // gamma^2 <= g_bound, trace(Q) <= q_bound: each bound backed off from its
                    // optimal value separately (a backed-off objective alone would let the
                    // lightly weighted trace(Q) grow by backoff * objective / beta, so the H2
                    // bound would be loose).
                    if use_inf {
                        p.nonneg(&gg.neg().plus_const(&DMatrix::from_element(1, 1, g_bound)));
                    }
                    if use_h2 {
                        p.nonneg(&tr.neg().plus_const(&DMatrix::from_element(1, 1, q_bound)));
                    }
                    // t >= 0, so [Y I; I X - t I] >= 0 implies the coupling condition (4.3).
                    p.nonneg(&tt);
                    (rx, ry)
                }
                None => {
                    p.zero(&tt);
                    (opts.bound, opts.bound)
                }
            };
            // X <= rx I, Y <= ry I: keeps the SDP bounded (states the channels do not see leave
            // X or Y free otherwise).
            p.psd(&x.neg().plus_const(&(eye(n) * rx)));
            p.psd(&y.neg().plus_const(&(eye(n) * ry)));
            Ok((p, v, vec![x, y, ah, bh, ch, dh, gg, q, obj, tt, tr]))
        };

    // Stage 1: optimise.
    let (p1, v1, e1) = build(None)?;
    let mut qv = vec![0.0; v1.n];
    for (k, m) in &e1[8].t {
        qv[*k] += m[(0, 0)] * OBJECTIVE_SCALE;
    }
    let (x1, st1, it1) = p1.solve(v1.n, &qv)?;
    match st1 {
        SolverStatus::Solved | SolverStatus::AlmostSolved => {}
        SolverStatus::PrimalInfeasible | SolverStatus::AlmostPrimalInfeasible => {
            return Err(SynthesisError::Infeasible(
                "the LMIs of (4.3) have no solution for this generalised plant (no stabilising controller meets the constraints)".into(),
            ));
        }
        other => {
            return Err(SynthesisError::Solver(format!(
                "Clarabel stopped with status {other:?} in the optimisation stage"
            )));
        }
    }
    let obj1 = value(&e1[8], &x1)[(0, 0)];
    if !obj1.is_finite() {
        return Err(SynthesisError::Solver(
            "non-finite optimal objective".into(),
        ));
    }
    // The optimum itself, when I - XY is well conditioned there (the usual case): the achieved
    // norms then reach the optimal bounds.
    let direct = Reconstruction::at(&e1, &x1, a, b2, cy);
    let (rec, iterations) = match direct {
        Ok(r) if r.cond < COND_DIRECT => (r, it1),
        _ => {
            // Stage 2: gamma^2 and trace(Q) backed off by `backoff` each, the coupling margin t
            // of [Y I; I X - tI] >= 0 maximised, so X - Y^-1 (and I - XY) leaves singularity.
            let xs = value(&e1[0], &x1);
            let ys = value(&e1[1], &x1);
            let lmax = |m: &DMatrix<f64>| m.clone().symmetric_eigen().eigenvalues.max();
            let rx = (10.0 * lmax(&xs)).clamp(1e-6, opts.bound);
            let ry = (10.0 * lmax(&ys)).clamp(1e-6, opts.bound);
            let f = 1.0 + opts.backoff.max(1e-4);
            let g1 = value(&e1[6], &x1)[(0, 0)].max(0.0);
            let q1 = value(&e1[10], &x1)[(0, 0)].max(0.0);
            let (p2, v2, e2) = build(Some((g1 * f + 1e-12, q1 * f + 1e-12, rx, ry)))?;
            let mut q2 = vec![0.0; v2.n];
            for (k, m) in &e2[9].t {
                // maximise t, weighted to the scale of X and Y (a unit weight against X of
                // order 1e4 made Clarabel stop with a NumericalError on the blade problems)
                q2[*k] -= m[(0, 0)] / rx.max(ry);
            }
            let (x2, st2, it2) = p2.solve(v2.n, &q2)?;
            let r = if matches!(st2, SolverStatus::Solved | SolverStatus::AlmostSolved) {
                Reconstruction::at(&e2, &x2, a, b2, cy)?
            } else {
                Reconstruction::at(&e1, &x1, a, b2, cy)?
            };
            (r, it1 + it2)
        }
    };
    if rec.cond.is_nan() || rec.cond >= 1e12 {
        return Err(SynthesisError::Numerical(format!(
            "cond(I - XY) = {:.2e}: controller reconstruction is ill-conditioned",
            rec.cond
        )));
    }
    let Reconstruction {
        ak,
        bk,
        ck,
        dk,
        gval,
        qval,
        cond,
    } = rec;
    let k = StateSpace::new(ak, bk, ck, dk, None)?;
    Ok(LmiSolution {
        controller: k,
        gamma_bound: if use_inf {
            gval.max(0.0).sqrt()
        } else {
            f64::NAN
        },
        h2_bound: if use_h2 {
            qval.trace().max(0.0).sqrt()
        } else {
            f64::NAN
        },
        objective: obj1,
        cond_i_minus_xy: cond,
        iterations,
        solve_ms: f64::NAN,
    })
}

/// Factor on the objective handed to Clarabel. The blade optima of (4.2) are 0.01-0.05, where
/// Clarabel's gap tolerance stopped 3-5 % above the optimum (and the answer moved with the
/// variable bound); at order one it reaches the optimum in about 30 iterations.
const OBJECTIVE_SCALE: f64 = 100.0;

/// Largest `cond(I - XY)` at which the controller is rebuilt from the optimum itself; above it
/// the backed-off, re-centred second stage runs (cvxpy's optimum on the blade problems has
/// about 1e6, and rebuilds to within 1e-3 of its bounds).
const COND_DIRECT: f64 = 1e9;

/// A controller rebuilt from the LMI variables, with its bounds.
struct Reconstruction {
    ak: DMatrix<f64>,
    bk: DMatrix<f64>,
    ck: DMatrix<f64>,
    dk: DMatrix<f64>,
    gval: f64,
    qval: DMatrix<f64>,
    cond: f64,
}

impl Reconstruction {
    /// Rebuilds the controller from `N M^T = I - XY` (SVD) at the solution `xsol` of the
    /// problem whose expressions are `es` (X, Y, A_hat, B_hat, C_hat, D_hat, gamma^2, Q, ...).
    fn at(
        es: &[Aff],
        xsol: &[f64],
        a: &DMatrix<f64>,
        b2: &DMatrix<f64>,
        cy: &DMatrix<f64>,
    ) -> Result<Self, SynthesisError> {
        let xm = sym(&value(&es[0], xsol));
        let ym = sym(&value(&es[1], xsol));
        let ah = value(&es[2], xsol);
        let bh = value(&es[3], xsol);
        let ch = value(&es[4], xsol);
        let dh = value(&es[5], xsol);
        let gval = value(&es[6], xsol)[(0, 0)];
        let qval = value(&es[7], xsol);
        let n = xm.nrows();
        let eye = DMatrix::<f64>::identity(n, n);
        let ixy = &eye - &xm * &ym;
        let svd = ixy.svd(true, true);
        let sv = &svd.singular_values;
        let smin = sv.min();
        let cond = if smin > 0.0 {
            sv.max() / smin
        } else {
            f64::INFINITY
        };
        let (Some(u), Some(vt)) = (svd.u.clone(), svd.v_t.clone()) else {
            return Err(SynthesisError::Numerical("SVD of I - XY failed".into()));
        };
        let sq = DMatrix::from_diagonal(&sv.map(f64::sqrt));
        // With the closed-loop Lyapunov matrix [X N; N^T *] and its inverse [Y M; M^T *]:
        // N M^T = I - X Y (so M N^T = I - Y X).
        let nn = &u * &sq; // N
        let mm = vt.transpose() * &sq; // M, so N M^T = U S V^T
        let mt_inv = mm
            .transpose()
            .try_inverse()
            .ok_or_else(|| SynthesisError::Numerical("M is singular".into()))?;
        let n_inv = nn
            .clone()
            .try_inverse()
            .ok_or_else(|| SynthesisError::Numerical("N is singular".into()))?;
        let dk = dh;
        let ck = (&ch - &dk * cy * &ym) * &mt_inv;
        let bk = &n_inv * (&bh - &xm * b2 * &dk);
        let ak = &n_inv
            * (&ah
                - &nn * &bk * cy * &ym
                - &xm * b2 * &ck * mm.transpose()
                - &xm * (a + b2 * &dk * cy) * &ym)
            * &mt_inv;
        Ok(Self {
            ak,
            bk,
            ck,
            dk,
            gval,
            qval,
            cond,
        })
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)] // test helpers

    use super::*;
    use crate::lti::FrequencyEvaluator;
    use crate::synthesis::genplant::{build_generalized, weight_ss};
    use crate::synthesis::spec::WeightFilter;

    /// Design-1 on a one-mode plant (1 rad/s, damping 0.02) with a modal W1 and a low-pass We.
    fn one_mode() -> GeneralizedPlant {
        let p = StateSpace::new(
            DMatrix::from_row_slice(2, 2, &[0.0, 1.0, -1.0, -0.04]),
            DMatrix::from_row_slice(2, 1, &[0.0, 1.0]),
            DMatrix::from_row_slice(1, 2, &[1.0, 0.0]),
            DMatrix::zeros(1, 1),
            None,
        )
        .unwrap();
        let modal = crate::synthesis::weights::modal_weight(0.3, 1.5, 4.0);
        let low = WeightFilter::LowPass {
            gain: 2.0,
            sigma: 2.0,
            omega_rad_s: 2.0,
        };
        let w1 = weight_ss(&modal, 1.5, 4.0).unwrap();
        let we = weight_ss(&low, 1.5, 4.0).unwrap();
        build_generalized(1, &p, &w1, &w1, &we, 0.1, 1.0, 0.01).unwrap()
    }

    #[test]
    fn a_time_scaled_solve_gives_the_same_design_back() {
        // The LMIs of g and of g in the time s / 7 are the same problem (4.2): the unscaled
        // solution has the objective, the bounds and the controller of the direct one.
        let g = one_mode();
        let opts = LmiOptions::default();
        let direct = mixed_once(&g, &opts).unwrap();
        let back = unscaled(mixed_once(&time_scaled(&g, 7.0), &opts).unwrap(), 7.0);
        let rel = |a: f64, b: f64| (a - b).abs() / b.abs();
        assert!(
            rel(back.objective, direct.objective) < 1e-3,
            "{} {}",
            back.objective,
            direct.objective
        );
        assert!(rel(back.gamma_bound, direct.gamma_bound) < 1e-3);
        assert!(rel(back.h2_bound, direct.h2_bound) < 1e-2);
        let (kd, kb) = (
            FrequencyEvaluator::new(&direct.controller).unwrap(),
            FrequencyEvaluator::new(&back.controller).unwrap(),
        );
        for w in [0.3, 1.0, 3.0] {
            let (a, b) = (kd.response_siso(w, 0, 0), kb.response_siso(w, 0, 0));
            assert!((a - b).norm() < 1e-2 * a.norm(), "at {w} rad/s: {a} vs {b}");
        }
        // No rescaled retry for poles within a decade (1 to 4 rad/s here); for poles at 1 and
        // 1000 rad/s, 15 % and 30 % of the way on a log scale.
        assert!(frequency_scales(&g.a).is_empty());
        let s = frequency_scales(&DMatrix::from_diagonal(&nalgebra::DVector::from_vec(vec![
            -1.0, -1000.0,
        ])));
        assert_eq!(s.len(), 2);
        assert!(
            (s[0] - 1000f64.powf(0.15)).abs() < 1e-9 && (s[1] - 1000f64.powf(0.3)).abs() < 1e-9
        );
    }
}
