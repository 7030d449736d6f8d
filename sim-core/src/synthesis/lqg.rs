//! Switching LQG (thesis section 5.6): LQR state feedback (5.15, 5.16) and a Kalman filter
//! (5.17 to 5.19) on the reduced model, with the positive-current algorithm Cases I to IV
//! (5.24 to 5.29): the one electromagnet can only pull, so the command is never negative.
//!
//! The four cases split `i_c = -k_a1 x_a1 - k_a2 x_a2` (5.23) into its displacement part
//! `p_d = k_a1 x_a1` and velocity part `p_v = k_a2 x_a2` and pass `i_c` only when it is positive
//! (Case I: both parts >= 0, off; II: p_d > 0 > p_v, on iff |p_v| > |p_d|; III: both <= 0, on;
//! IV: p_d < 0 < p_v, on iff |p_d| > |p_v|). Together they equal `max(i_c, 0)`; the cases are
//! kept explicit and counted for diagnostics. The Kalman filter is driven by the command actually
//! applied.

use nalgebra::{DMatrix, DVector};

use super::SynthesisError;
use super::analysis::static_gain;
use super::spec::{ControllerSpec, LqgSpec};
use crate::lti::{Controller, Discretization, StateSpace, c2d, care_g, spectral_abscissa};
use crate::plant::DesignPlant;

/// Default LQG weights (on the plant normalised to unit static gain; assumed, tuned for a strong
/// first-mode reduction without spillover).
pub const DEFAULT_LQG: LqgSpec = LqgSpec {
    q_output: 10.0,
    q_velocity: 0.0,
    r: 1.0,
    process_noise: 1.0,
    measurement_noise: 0.1,
};

/// The switching LQG controller (run-time object, discrete).
#[derive(Debug, Clone)]
pub struct SwitchingLqg {
    /// Reduced model state matrix (continuous, normalised output).
    a: DMatrix<f64>,
    /// Input vector (u).
    b: DMatrix<f64>,
    /// Output row (normalised: y / g0).
    c: DMatrix<f64>,
    /// State-feedback gain `K_a` (u = -K_a x_hat), 5.16.
    pub k_a: DMatrix<f64>,
    /// Kalman gain `K_e`, 5.18.
    pub k_e: DMatrix<f64>,
    /// `true` for velocity states (5.21).
    velocity: Vec<bool>,
    /// Static gain used to normalise the measurement, m per unit command.
    g0: f64,
    /// Apply the positive-current algorithm.
    pub positive_current: bool,
    dt: f64,
    ad: DMatrix<f64>,
    bd_u: DVector<f64>,
    bd_y: DVector<f64>,
    x: DVector<f64>,
    scratch: DVector<f64>,
    /// How often each case I..IV occurred since the last reset.
    pub case_counts: [u64; 4],
    /// Square-law output for a magnet without bias current: `Some(i_d)` maps the linear
    /// command `u` (A, designed with the magnet linearised at `i_d`) to the coil current
    /// `sqrt(2 i_d u)`, see [`SwitchingLqg::with_square_law`].
    pub square_law_design_current_a: Option<f64>,
    /// Upper limit of the command (A), see [`SwitchingLqg::with_max_command`]; default
    /// unlimited.
    pub max_command: f64,
    /// Gap estimate for the square law: `(row, w0)` with the estimated deflection at the magnet
    /// `row . x_hat` (m, towards the magnet) and the nominal gap `w0` (m), see
    /// [`SwitchingLqg::with_gap_estimate`].
    gap_estimate: Option<(DVector<f64>, f64)>,
}

/// Which case of (5.24) to (5.29) applies, and the resulting command.
pub fn positive_current(p_d: f64, p_v: f64) -> (usize, f64) {
    let ic = -p_d - p_v;
    if p_d >= 0.0 && p_v >= 0.0 {
        (0, 0.0) // Case I (5.24)
    } else if p_d > 0.0 && p_v < 0.0 {
        // Case II (5.25, 5.26)
        if p_v.abs() > p_d.abs() {
            (1, ic)
        } else {
            (1, 0.0)
        }
    } else if p_d <= 0.0 && p_v <= 0.0 {
        (2, ic) // Case III (5.27)
    } else {
        // Case IV (5.28, 5.29): p_d < 0 < p_v
        if p_d.abs() > p_v.abs() {
            (3, ic)
        } else {
            (3, 0.0)
        }
    }
}

impl SwitchingLqg {
    /// The linear LQG controller `u = K y` (no switching), continuous, for analysis.
    pub fn continuous_equivalent(&self) -> Result<StateSpace, SynthesisError> {
        let ak = &self.a - &self.b * &self.k_a - &self.k_e * &self.c;
        Ok(StateSpace::new(
            ak,
            &self.k_e / self.g0,
            -&self.k_a,
            DMatrix::zeros(1, 1),
            None,
        )?)
    }

    /// For a magnet driven without bias current (section 5.6): the force `k i^2 / g^2` has no
    /// linear authority at `i = 0`, so the design linearises the magnet at `design_current_a`
    /// (force gain `2 k i_d / g^2`), and the run-time command sent to the coil becomes
    /// `i = sqrt(2 i_d u)` (for `u >= 0`), whose force `k i^2 / g^2 = (2 k i_d / g^2) u` is the
    /// force the linear design asked for (at the nominal gap). Assumed: the thesis's model is
    /// linear in the current and does not say how the square law was handled. The Kalman
    /// filter is still driven by the linear command `u` (the force it produced).
    pub fn with_square_law(mut self, design_current_a: f64) -> Self {
        self.square_law_design_current_a =
            (design_current_a.is_finite() && design_current_a > 0.0).then_some(design_current_a);
        self
    }

    /// With the square law: scales the coil current by the estimated gap, `i = (g / w0)
    /// sqrt(2 i_d u)`, so that the force `k i^2 / g^2` is the linear design's force at any gap
    /// (no negative stiffness, so the controller cannot pull the blade in). The gap
    /// `g = w0 - row . x_hat` comes from the Kalman filter's estimate of the reduced model's
    /// state (`row`: the mode shapes at the magnet over the modal states, m per state), kept in
    /// `[0.1 w0, w0]` (never more current than at the nominal gap: the 2-mode estimate misses
    /// the higher modes' motion at the magnet); the current limit ([`SwitchingLqg::with_max_command`]) is scaled by
    /// `(g / w0)^(3/2)` like the critical current at that gap. Assumed (the thesis does not say
    /// how the square law was handled).
    pub fn with_gap_estimate(mut self, row: &[f64], nominal_gap_m: f64) -> Self {
        if row.len() == self.x.len() && nominal_gap_m > 0.0 && row.iter().all(|v| v.is_finite()) {
            self.gap_estimate = Some((DVector::from_column_slice(row), nominal_gap_m));
        }
        self
    }

    /// Limits the command to `max_command` (A for the magnet: with the square law this is the
    /// coil current). The Kalman filter is driven by the limited command.
    pub fn with_max_command(mut self, max_command: f64) -> Self {
        if !max_command.is_nan() {
            self.max_command = max_command.max(0.0);
        }
        self
    }

    /// Discretises the estimator at sample time `dt` (ZOH) and clears the state.
    pub fn set_dt(&mut self, dt: f64) {
        let n = self.a.nrows();
        let ae = &self.a - &self.k_e * &self.c;
        let mut be = DMatrix::zeros(n, 2);
        be.view_mut((0, 0), (n, 1)).copy_from(&self.b);
        be.view_mut((0, 1), (n, 1)).copy_from(&self.k_e);
        if let Ok(sys) = StateSpace::new(ae, be, DMatrix::zeros(1, n), DMatrix::zeros(1, 2), None)
            && let Ok(d) = c2d(&sys, dt, Discretization::Zoh)
        {
            self.ad = d.a;
            self.bd_u = d.b.column(0).into_owned();
            self.bd_y = d.b.column(1).into_owned();
            self.dt = dt;
        }
        self.reset();
    }
}

impl Controller for SwitchingLqg {
    fn dt_s(&self) -> f64 {
        self.dt
    }

    fn step(&mut self, y: f64) -> f64 {
        let yn = y / self.g0;
        let mut p_d = 0.0;
        let mut p_v = 0.0;
        for (i, v) in self.velocity.iter().enumerate() {
            let t = self.k_a[(0, i)] * self.x[i];
            if *v {
                p_v += t;
            } else {
                p_d += t;
            }
        }
        let u = if self.positive_current {
            let (case, u) = positive_current(p_d, p_v);
            self.case_counts[case] += 1;
            u
        } else {
            -p_d - p_v
        };
        let u = if u.is_finite() { u } else { 0.0 };
        // Command to the driver, limited; `u_applied` is the linear command it realises (what
        // drives the Kalman filter).
        let (cmd, u_applied) = match self.square_law_design_current_a {
            Some(i_d) => {
                // gap ratio g / w0 (1 without a gap estimate)
                let r = self.gap_estimate.as_ref().map_or(1.0, |(row, w0)| {
                    ((w0 - row.dot(&self.x)) / w0).clamp(0.1, 1.0)
                });
                // the limit scales like the critical current at the estimated gap, g^(3/2)
                let i = (r * (2.0 * i_d * u.max(0.0)).sqrt()).min(self.max_command * r.powf(1.5));
                let f = i / r;
                (i, f * f / (2.0 * i_d))
            }
            None => {
                let c = u.min(self.max_command);
                (c, c)
            }
        };
        self.ad.mul_to(&self.x, &mut self.scratch);
        self.scratch.axpy(u_applied, &self.bd_u, 1.0);
        self.scratch.axpy(yn, &self.bd_y, 1.0);
        std::mem::swap(&mut self.x, &mut self.scratch);
        cmd
    }

    fn reset(&mut self) {
        self.x.fill(0.0);
        self.case_counts = [0; 4];
    }
}

/// Designs the LQG on the reduced model of `plant` (5.14 to 5.20).
pub fn lqg_design(
    plant: &DesignPlant,
    spec: &ControllerSpec,
) -> Result<SwitchingLqg, SynthesisError> {
    let w = spec.lqg.unwrap_or(DEFAULT_LQG);
    w.validate("lqg")?;
    let p = &plant.reduced;
    let n = p.nstates();
    let g0 = static_gain(p)?;
    if !(g0.is_finite() && g0 > 0.0) {
        return Err(SynthesisError::IllPosed(
            "reduced plant has no finite non-zero static gain".into(),
        ));
    }
    let a = p.a.clone();
    let b = p.b.columns(0, 1).into_owned();
    let c = &p.c / g0;
    let mut velocity = vec![false; n];
    for &i in &plant.velocity_states {
        if i < n {
            velocity[i] = true;
        }
    }
    let mut q = c.transpose() * &c * w.q_output;
    for (i, v) in velocity.iter().enumerate() {
        if *v {
            q[(i, i)] += w.q_velocity;
        }
    }
    let pm = care_g(&a, &(&b * b.transpose() / w.r), &q)?.x;
    let k_a = b.transpose() * &pm / w.r;
    // Kalman filter (5.17) to (5.19): process noise through Gamma = B_u (docs/model.md §6).
    let s = care_g(
        &a.transpose(),
        &(c.transpose() * &c / w.measurement_noise),
        &(&b * b.transpose() * w.process_noise),
    )?
    .x;
    let k_e = &s * c.transpose() / w.measurement_noise;
    if spectral_abscissa(&(&a - &b * &k_a)) >= 0.0 || spectral_abscissa(&(&a - &k_e * &c)) >= 0.0 {
        return Err(SynthesisError::Unstable(
            "LQR or Kalman loop unstable".into(),
        ));
    }
    let mut l = SwitchingLqg {
        a,
        b,
        c,
        k_a,
        k_e,
        velocity,
        g0,
        positive_current: spec.positive_current,
        dt: 1.0 / spec.sample_rate_hz,
        ad: DMatrix::identity(n, n),
        bd_u: DVector::zeros(n),
        bd_y: DVector::zeros(n),
        x: DVector::zeros(n),
        scratch: DVector::zeros(n),
        case_counts: [0; 4],
        square_law_design_current_a: None,
        max_command: f64::INFINITY,
        gap_estimate: None,
    };
    l.set_dt(1.0 / spec.sample_rate_hz);
    Ok(l)
}
