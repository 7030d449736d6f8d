//! Seeded, reproducible random processes of the stalled-flow load, discretised exactly.
//!
//! Written by hand because no crate offers exact discretisations of these two small
//! linear SDEs (a few lines each); the random numbers come from `rand_chacha`/`rand_distr`.
//!
//! - [`LowPassNoise`]: unit-variance Ornstein-Uhlenbeck process (first-order low-pass of
//!   white noise) with corner `f_c`: `x_{k+1} = e^{-w_c dt} x_k + sqrt(1 - e^{-2 w_c dt}) n_k`.
//! - [`BandPassNoise`]: unit-variance output `v` of the oscillator
//!   `x'' + 2 zeta w x' + w^2 x = sqrt(4 zeta w) xi` (band-pass at `w`, `Q = 1/(2 zeta)`), in
//!   scaled states `(w x, v)` whose stationary covariance is the identity; exact step
//!   `s_{k+1} = Phi s_k + L n_k` with `L L^T = I - Phi Phi^T`.
//!
//! Both start in their stationary distribution, so the load is statistically steady from
//! `t = 0`. The same seed gives the same sequence for the same sequence of `dt`.

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};

use super::{AeroError, AeroForces, AeroParams, Polar};

#[inline(always)]
fn normal(rng: &mut ChaCha8Rng) -> f64 {
    StandardNormal.sample(rng)
}

/// Unit-variance first-order low-pass noise (Ornstein-Uhlenbeck), exact steps.
#[derive(Debug, Clone)]
pub struct LowPassNoise {
    corner_hz: f64,
    state: f64,
    cached_dt_s: f64,
    decay: f64,
    gain: f64,
}

impl LowPassNoise {
    /// A process with corner frequency `corner_hz`, its state drawn from `N(0, 1)`.
    pub fn new(corner_hz: f64, rng: &mut ChaCha8Rng) -> Self {
        Self {
            corner_hz: corner_hz.max(0.0),
            state: normal(rng),
            cached_dt_s: f64::NAN,
            decay: 1.0,
            gain: 0.0,
        }
    }

    /// Current value (unit variance).
    pub fn value(&self) -> f64 {
        self.state
    }

    /// Changes the corner frequency, keeping the state.
    pub fn set_corner_hz(&mut self, corner_hz: f64) {
        if corner_hz != self.corner_hz {
            self.corner_hz = corner_hz.max(0.0);
            self.cached_dt_s = f64::NAN;
        }
    }

    /// Advances by `dt_s` and returns the new value.
    #[inline]
    pub fn step(&mut self, dt_s: f64, rng: &mut ChaCha8Rng) -> f64 {
        if dt_s != self.cached_dt_s {
            let wc = 2.0 * std::f64::consts::PI * self.corner_hz;
            self.decay = (-wc * dt_s.max(0.0)).exp();
            self.gain = (1.0 - self.decay * self.decay).max(0.0).sqrt();
            self.cached_dt_s = dt_s;
        }
        self.state = self.decay * self.state + self.gain * normal(rng);
        self.state
    }
}

/// Unit-variance second-order band-pass noise, exact steps.
#[derive(Debug, Clone)]
pub struct BandPassNoise {
    center_hz: f64,
    quality: f64,
    state: [f64; 2],
    cached_dt_s: f64,
    phi: [[f64; 2]; 2],
    chol: [[f64; 2]; 2],
}

impl BandPassNoise {
    /// A band-pass at `center_hz` with quality factor `quality` (> 0.5), state from `N(0, I)`.
    pub fn new(center_hz: f64, quality: f64, rng: &mut ChaCha8Rng) -> Self {
        Self {
            center_hz: center_hz.max(0.0),
            quality: quality.max(0.501),
            state: [normal(rng), normal(rng)],
            cached_dt_s: f64::NAN,
            phi: [[1.0, 0.0], [0.0, 1.0]],
            chol: [[0.0, 0.0], [0.0, 0.0]],
        }
    }

    /// Current value (unit variance).
    pub fn value(&self) -> f64 {
        self.state[1]
    }

    /// Changes the centre frequency, keeping the (scaled) state.
    pub fn set_center_hz(&mut self, center_hz: f64) {
        if center_hz != self.center_hz {
            self.center_hz = center_hz.max(0.0);
            self.cached_dt_s = f64::NAN;
        }
    }

    /// The exact transition matrix over `dt_s` in scaled states (public for tests).
    pub fn transition(&self, dt_s: f64) -> [[f64; 2]; 2] {
        let w = 2.0 * std::f64::consts::PI * self.center_hz;
        let zeta = 0.5 / self.quality;
        let sigma = zeta * w;
        let wd = w * (1.0 - zeta * zeta).sqrt();
        let t = dt_s.max(0.0);
        let e = (-sigma * t).exp();
        let (s, c) = (wd * t).sin_cos();
        // sin(wd t)/wd -> t as wd -> 0.
        let s_over_wd = if wd > 0.0 { s / wd } else { t };
        [
            [e * (c + sigma * s_over_wd), e * w * s_over_wd],
            [-e * w * s_over_wd, e * (c - sigma * s_over_wd)],
        ]
    }

    /// Advances by `dt_s` and returns the new value.
    #[inline]
    pub fn step(&mut self, dt_s: f64, rng: &mut ChaCha8Rng) -> f64 {
        if dt_s != self.cached_dt_s {
            let p = self.transition(dt_s);
            // Q = I - Phi Phi^T, then its Cholesky factor.
            let q11 = 1.0 - (p[0][0] * p[0][0] + p[0][1] * p[0][1]);
            let q12 = -(p[0][0] * p[1][0] + p[0][1] * p[1][1]);
            let q22 = 1.0 - (p[1][0] * p[1][0] + p[1][1] * p[1][1]);
            let l11 = q11.max(0.0).sqrt();
            let l21 = if l11 > 0.0 { q12 / l11 } else { 0.0 };
            let l22 = (q22 - l21 * l21).max(0.0).sqrt();
            self.phi = p;
            self.chol = [[l11, 0.0], [l21, l22]];
            self.cached_dt_s = dt_s;
        }
        let (n1, n2) = (normal(rng), normal(rng));
        let [x, v] = self.state;
        let p = &self.phi;
        let l = &self.chol;
        self.state = [
            p[0][0] * x + p[0][1] * v + l[0][0] * n1,
            p[1][0] * x + p[1][1] * v + l[1][0] * n1 + l[1][1] * n2,
        ];
        self.state[1]
    }
}

/// The air-jet load along `w` (N) as a function of time: steady part plus broadband buffeting
/// and vortex shedding above stall. Reproducible from `params.seed`.
#[derive(Debug, Clone)]
pub struct AeroLoad {
    params: AeroParams,
    forces: AeroForces,
    rng: ChaCha8Rng,
    buffeting: LowPassNoise,
    shedding: BandPassNoise,
    /// RMS of the buffeting and shedding parts (N), cached from `forces` and `params`.
    rms_n: (f64, f64),
    force_n: f64,
}

impl AeroLoad {
    /// A load for `params` with `polar`; its first value is at `t = 0`.
    pub fn new(params: AeroParams, polar: &Polar) -> Result<Self, AeroError> {
        let forces = params.forces(polar)?;
        let mut rng = ChaCha8Rng::seed_from_u64(params.seed);
        let buffeting = LowPassNoise::new(forces.buffeting_corner_hz, &mut rng);
        let shedding = BandPassNoise::new(forces.shedding_hz, params.shedding_quality, &mut rng);
        let mut load = Self {
            params,
            forces,
            rng,
            buffeting,
            shedding,
            rms_n: (0.0, 0.0),
            force_n: 0.0,
        };
        load.rms_n = load.rms_parts();
        load.force_n = load.combine();
        Ok(load)
    }

    fn rms_parts(&self) -> (f64, f64) {
        let s = self.forces.fluctuation_rms_n;
        let frac = self.params.shedding_variance_fraction;
        (s * (1.0 - frac).sqrt(), s * frac.sqrt())
    }

    #[inline]
    fn combine(&self) -> f64 {
        let (bb, sh) = self.rms_n;
        self.forces.bending_n + bb * self.buffeting.value() + sh * self.shedding.value()
    }

    /// The parameters.
    pub fn params(&self) -> &AeroParams {
        &self.params
    }

    /// Steady forces and fluctuation statistics.
    pub fn forces(&self) -> &AeroForces {
        &self.forces
    }

    /// Changes speed, angle, etc. while running (e.g. a slider); the noise states are kept, so
    /// the force stays continuous in distribution. The seed is not changed.
    pub fn set_params(&mut self, params: AeroParams, polar: &Polar) -> Result<(), AeroError> {
        let forces = params.forces(polar)?;
        self.buffeting.set_corner_hz(forces.buffeting_corner_hz);
        self.shedding.set_center_hz(forces.shedding_hz);
        self.params = AeroParams {
            seed: self.params.seed,
            ..params
        };
        self.forces = forces;
        self.rms_n = self.rms_parts();
        self.force_n = self.combine();
        Ok(())
    }

    /// The current force along `w` (N).
    pub fn force_n(&self) -> f64 {
        self.force_n
    }

    /// Advances the load by `dt_s` and returns the force along `w` (N) at the new time.
    #[inline]
    pub fn next_force_n(&mut self, dt_s: f64) -> f64 {
        let dt = if dt_s.is_finite() { dt_s.max(0.0) } else { 0.0 };
        self.buffeting.step(dt, &mut self.rng);
        self.shedding.step(dt, &mut self.rng);
        self.force_n = self.combine();
        self.force_n
    }

    /// Restarts the random sequence from the seed.
    pub fn reset(&mut self) {
        let mut rng = ChaCha8Rng::seed_from_u64(self.params.seed);
        self.buffeting = LowPassNoise::new(self.forces.buffeting_corner_hz, &mut rng);
        self.shedding = BandPassNoise::new(
            self.forces.shedding_hz,
            self.params.shedding_quality,
            &mut rng,
        );
        self.rng = rng;
        self.force_n = self.combine();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn stats(xs: &[f64]) -> (f64, f64) {
        let n = xs.len() as f64;
        let m = xs.iter().sum::<f64>() / n;
        let v = xs.iter().map(|x| (x - m).powi(2)).sum::<f64>() / n;
        (m, v)
    }

    #[test]
    fn low_pass_has_unit_variance_and_the_right_correlation() {
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let mut p = LowPassNoise::new(10.0, &mut rng);
        let dt = 1e-3;
        let xs: Vec<f64> = (0..400_000).map(|_| p.step(dt, &mut rng)).collect();
        let (m, v) = stats(&xs);
        assert!(m.abs() < 0.05 && (v - 1.0).abs() < 0.05, "mean {m} var {v}");
        // Lag-one correlation exp(-w_c dt).
        let c1 = xs.windows(2).map(|w| w[0] * w[1]).sum::<f64>() / (xs.len() - 1) as f64 / v;
        assert!((c1 - (-2.0 * std::f64::consts::PI * 10.0 * dt).exp()).abs() < 0.005);
    }

    #[test]
    fn band_pass_transition_is_the_matrix_exponential_and_variance_is_one() {
        let mut rng = ChaCha8Rng::seed_from_u64(4);
        let mut p = BandPassNoise::new(50.0, 5.0, &mut rng);
        // Phi(dt) Phi(dt) = Phi(2 dt).
        let a = p.transition(1e-3);
        let b = p.transition(2e-3);
        for i in 0..2 {
            for j in 0..2 {
                let ab = a[i][0] * a[0][j] + a[i][1] * a[1][j];
                assert!((ab - b[i][j]).abs() < 1e-12);
            }
        }
        let xs: Vec<f64> = (0..400_000).map(|_| p.step(1e-3, &mut rng)).collect();
        let (m, v) = stats(&xs);
        assert!(m.abs() < 0.05 && (v - 1.0).abs() < 0.06, "mean {m} var {v}");
        // Autocorrelation of the stationary scaled state is Phi(tau): check v at a few lags.
        for lag in [2usize, 5, 10] {
            let r =
                xs.windows(lag + 1).map(|w| w[0] * w[lag]).sum::<f64>() / (xs.len() - lag) as f64;
            let expect = p.transition(lag as f64 * 1e-3)[1][1];
            assert!((r - expect).abs() < 0.03, "lag {lag}: {r} vs {expect}");
        }
    }

    #[test]
    fn aero_load_is_reproducible_and_has_the_stated_rms() {
        let polar = Polar::default_polar();
        let params = AeroParams::default();
        let mut a = AeroLoad::new(params, &polar).expect("valid");
        let mut b = AeroLoad::new(params, &polar).expect("valid");
        let dt = 1e-4;
        let xs: Vec<f64> = (0..300_000)
            .map(|_| {
                let f = a.next_force_n(dt);
                assert_eq!(f, b.next_force_n(dt));
                f
            })
            .collect();
        let (m, v) = stats(&xs);
        let f = a.forces();
        assert!((m - f.bending_n).abs() < 0.1 * f.fluctuation_rms_n);
        assert!(
            (v.sqrt() / f.fluctuation_rms_n - 1.0).abs() < 0.1,
            "rms {}",
            v.sqrt()
        );
        a.reset();
        let mut c = AeroLoad::new(params, &polar).expect("valid");
        assert_eq!(a.next_force_n(dt), c.next_force_n(dt));
        // Below stall: steady.
        let mut s = AeroLoad::new(
            AeroParams {
                aoa_deg: 8.0,
                ..params
            },
            &polar,
        )
        .expect("valid");
        let f0 = s.forces().bending_n;
        assert!((0..100).all(|_| s.next_force_n(dt) == f0));
        assert!(s.next_force_n(f64::NAN).is_finite());
    }
}
