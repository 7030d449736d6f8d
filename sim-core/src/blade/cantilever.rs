//! Exact modes of the uniform Euler-Bernoulli cantilever (clamped at x = 0, free at x = L), the
//! frequency equation with a tip mass, and Gauss-Legendre quadrature used by the models.
//!
//! Hand-written because no maintained crate evaluates cantilever modes; the evaluation below
//! is written so that it stays accurate for high modes (beta L of several hundred), where the
//! textbook form `cosh - cos - sigma (sinh - sin)` cancels catastrophically.

/// The `n`-th root (`n >= 1`) of the cantilever frequency equation `1 + cos x cosh x = 0`
/// (beta_n L), to machine precision: 1.8751, 4.6941, 7.8548, 10.9955, 14.1372, ...
///
/// Solved as `cos x + 1 / cosh x = 0` (the same roots, no overflow) by bisection on
/// `[(n - 1) pi, n pi]`, where the root is unique, then Newton polishing.
pub fn beta_l(n: usize) -> f64 {
    let n = n.max(1) as f64;
    let g = |x: f64| x.cos() + 1.0 / x.cosh();
    let dg = |x: f64| -x.sin() - x.tanh() / x.cosh();
    let (mut lo, mut hi) = ((n - 1.0) * std::f64::consts::PI, n * std::f64::consts::PI);
    let g_lo = g(lo);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if mid <= lo || mid >= hi {
            break;
        }
        if (g(mid) > 0.0) == (g_lo > 0.0) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let mut x = 0.5 * (lo + hi);
    for _ in 0..2 {
        let step = g(x) / dg(x);
        if step.is_finite() && step.abs() < 1e-6 {
            x -= step;
        }
    }
    x
}

/// The `n`-th root (`n >= 1`) of the frequency equation of a cantilever with a tip point mass
/// (no rotary inertia), `mass_ratio` = tip mass / beam mass:
/// `1 + cos x cosh x + r x (cos x sinh x - sin x cosh x) = 0` (e.g. Blevins, *Formulas for
/// natural frequency and mode shape*, table 8-1 case 3). Frequencies then follow from
/// [`euler_bernoulli_freq_hz`] with this beta L. Used as the test reference for point masses.
pub fn tip_mass_beta_l(n: usize, mass_ratio: f64) -> f64 {
    if mass_ratio <= 0.0 {
        return beta_l(n);
    }
    let n = n.max(1);
    // Divided by cosh x: bounded for every x.
    let h = |x: f64| 1.0 / x.cosh() + x.cos() + mass_ratio * x * (x.cos() * x.tanh() - x.sin());
    // Roots interlace with those of r = 0 (upper bounds): scan up to beta_n for sign changes.
    let upper = beta_l(n) + 1e-9;
    let step = 1e-3;
    let mut count = 0;
    let mut x0 = 1e-6;
    let mut h0 = h(x0);
    while x0 < upper {
        let x1 = (x0 + step).min(upper);
        let h1 = h(x1);
        if (h0 > 0.0) != (h1 > 0.0) {
            count += 1;
            if count == n {
                let (mut lo, mut hi) = (x0, x1);
                for _ in 0..200 {
                    let mid = 0.5 * (lo + hi);
                    if mid <= lo || mid >= hi {
                        break;
                    }
                    if (h(mid) > 0.0) == (h0 > 0.0) {
                        lo = mid;
                    } else {
                        hi = mid;
                    }
                }
                return 0.5 * (lo + hi);
            }
        }
        x0 = x1;
        h0 = h1;
    }
    upper
}

/// Natural frequency of a uniform Euler-Bernoulli cantilever with frequency parameter
/// `beta_l`, Hz: f = (beta L)^2 / (2 pi L^2) sqrt(EI / mu) (docs/model.md §1).
pub fn euler_bernoulli_freq_hz(
    beta_l: f64,
    length_m: f64,
    bending_stiffness_n_m2: f64,
    mass_per_length_kg_m: f64,
) -> f64 {
    beta_l * beta_l / (2.0 * std::f64::consts::PI * length_m * length_m)
        * (bending_stiffness_n_m2 / mass_per_length_kg_m).sqrt()
}

/// One exact cantilever mode shape, normalised so that the integral of psi^2 over the length
/// is L (the textbook normalisation) and the tip value is positive (+2).
///
/// psi(x) = s [cosh z - cos z - sigma (sinh z - sin z)], z = beta x,
/// sigma = (sinh bL - sin bL) / (cosh bL + cos bL), s = (-1)^(n+1).
/// This is the thesis's eq (2.21) up to a constant factor.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CantileverMode {
    /// Wavenumber beta_n, 1/m.
    pub beta_per_m: f64,
    /// Free length, m.
    pub length_m: f64,
    sigma: f64,
    /// (1 - sigma) e^{bL} / 2, finite for every mode.
    growth: f64,
    beta_l: f64,
    sign: f64,
}

impl CantileverMode {
    /// Mode `n >= 1` of a cantilever of length `length_m`.
    pub fn new(n: usize, length_m: f64) -> Self {
        let bl = beta_l(n);
        let (c, s) = (bl.cos(), bl.sin());
        let e = (-bl).exp();
        // cosh bL + cos bL, divided by e^bL / 2 to stay finite: 1 + e^-2bL + 2 c e^-bL.
        let den_scaled = 1.0 + e * e + 2.0 * c * e;
        // 1 - sigma = (cosh - sinh + cos + sin) / (cosh + cos) = (e^-bL + c + s) / (cosh + cos)
        let growth = (e + c + s) / den_scaled;
        Self {
            beta_per_m: bl / length_m,
            length_m,
            sigma: 1.0 - 2.0 * e * growth,
            growth,
            beta_l: bl,
            sign: if n.max(1) % 2 == 1 { 1.0 } else { -1.0 },
        }
    }

    /// `[(1 - sigma) e^z + (1 + sigma) e^-z] / 2 = cosh z - sigma sinh z` and
    /// `[(1 - sigma) e^z - (1 + sigma) e^-z] / 2 = sinh z - sigma cosh z`, stable for large z.
    fn hyperbolic(&self, z: f64) -> (f64, f64) {
        let a = self.growth * (z - self.beta_l).exp();
        let b = 0.5 * (1.0 + self.sigma) * (-z).exp();
        (a + b, a - b)
    }

    /// psi(x) and its first three derivatives with respect to x, at `x_m` in [0, L].
    pub fn eval(&self, x_m: f64) -> [f64; 4] {
        let b = self.beta_per_m;
        let z = b * x_m;
        let (ch, sh) = self.hyperbolic(z);
        let (c, s) = (z.cos(), z.sin());
        let sg = self.sigma;
        [
            self.sign * (ch - c + sg * s),
            self.sign * b * (sh + s + sg * c),
            self.sign * b * b * (ch + c - sg * s),
            self.sign * b * b * b * (sh - s - sg * c),
        ]
    }

    /// psi(x).
    pub fn value(&self, x_m: f64) -> f64 {
        self.eval(x_m)[0]
    }
}

/// Nodes and weights of 8-point Gauss-Legendre quadrature on [-1, 1] (exact for polynomials of
/// degree 15; Abramowitz and Stegun table 25.4).
pub(crate) const GAUSS8: [(f64, f64); 8] = [
    (-0.960_289_856_497_536_3, 0.101_228_536_290_376_3),
    (-0.796_666_477_413_626_7, 0.222_381_034_453_374_5),
    (-0.525_532_409_916_329, 0.313_706_645_877_887_3),
    (-0.183_434_642_495_649_8, 0.362_683_783_378_362),
    (0.183_434_642_495_649_8, 0.362_683_783_378_362),
    (0.525_532_409_916_329, 0.313_706_645_877_887_3),
    (0.796_666_477_413_626_7, 0.222_381_034_453_374_5),
    (0.960_289_856_497_536_3, 0.101_228_536_290_376_3),
];

/// Quadrature points and weights on `[a, b]`, split into `pieces` equal sub-intervals.
pub(crate) fn gauss_points(a: f64, b: f64, pieces: usize) -> Vec<(f64, f64)> {
    let pieces = pieces.max(1);
    let h = (b - a) / pieces as f64;
    let mut out = Vec::with_capacity(8 * pieces);
    for k in 0..pieces {
        let lo = a + h * k as f64;
        for (t, w) in GAUSS8 {
            out.push((lo + 0.5 * h * (t + 1.0), 0.5 * h * w));
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// beta_n L from the literature (Blevins; also Rao, *Vibration of continuous systems*).
    const REFERENCE: [f64; 5] = [
        1.875_104_068_711_961,
        4.694_091_132_974_175,
        7.854_757_438_237_613,
        10.995_540_734_875_47,
        14.137_168_391_046_47,
    ];

    #[test]
    fn roots_match_literature_to_machine_precision() {
        for (n, r) in REFERENCE.iter().enumerate() {
            let x = beta_l(n + 1);
            assert!(
                (x - r).abs() < 4.0 * f64::EPSILON * r,
                "n={} {x} vs {r}",
                n + 1
            );
            assert!((1.0 + x.cos() * x.cosh()).abs() < 1e-13 * x.cosh());
        }
        // High modes tend to (2n - 1) pi / 2.
        let x = beta_l(40);
        assert!((x - 39.5 * std::f64::consts::PI).abs() < 1e-12);
    }

    #[test]
    fn gauss8_is_exact_to_degree_15() {
        let s: f64 = GAUSS8.iter().map(|(t, w)| w * t.powi(14)).sum();
        assert!((s - 2.0 / 15.0).abs() < 1e-15);
        let s: f64 = GAUSS8.iter().map(|(_, w)| w).sum();
        assert!((s - 2.0).abs() < 1e-15);
        let s: f64 = GAUSS8.iter().map(|(t, w)| w * t.powi(15)).sum();
        assert!(s.abs() < 1e-15);
    }

    #[test]
    fn modes_satisfy_boundary_conditions_and_normalisation() {
        let l = 0.8;
        for n in [1, 2, 3, 7, 20, 60] {
            let m = CantileverMode::new(n, l);
            let [w0, d0, _, _] = m.eval(0.0);
            let [wl, _, d2l, d3l] = m.eval(l);
            let b = m.beta_per_m;
            assert!(w0.abs() < 1e-12 && d0.abs() < 1e-12 * b, "n={n}");
            assert!(d2l.abs() < 1e-9 * b * b, "n={n} M(L)={d2l}");
            assert!(d3l.abs() < 1e-9 * b * b * b, "n={n} V(L)={d3l}");
            assert!((wl - 2.0).abs() < 1e-9, "n={n} tip {wl}");
            let int: f64 = gauss_points(0.0, l, 4 * n)
                .iter()
                .map(|(x, w)| w * m.value(*x).powi(2))
                .sum();
            assert!((int - l).abs() < 1e-10, "n={n} {int}");
        }
    }

    #[test]
    fn modes_satisfy_the_beam_equation() {
        // psi'''' = beta^4 psi, checked by a central difference of psi''.
        let m = CantileverMode::new(3, 0.8);
        let h = 1e-4;
        let x = 0.37;
        let d4 = (m.eval(x + h)[2] - 2.0 * m.eval(x)[2] + m.eval(x - h)[2]) / (h * h);
        let b4 = m.beta_per_m.powi(4);
        assert!((d4 - b4 * m.value(x)).abs() < 1e-5 * b4, "{d4}");
    }

    #[test]
    fn tip_mass_equation_limits() {
        assert_eq!(tip_mass_beta_l(2, 0.0), beta_l(2));
        // Tiny mass: continuous in r.
        assert!((tip_mass_beta_l(1, 1e-9) - beta_l(1)).abs() < 1e-6);
        // Heavy mass: mode 1 tends to the massless-spring limit omega^2 = 3 EI / (m L^3),
        // i.e. (beta L)^4 = 3 / r (1 + O(1/r)).
        let r = 1000.0;
        let x = tip_mass_beta_l(1, r);
        assert!((x.powi(4) * r / 3.0 - 1.0).abs() < 1e-3, "{x}");
        // A tip mass lowers every frequency and keeps the order of roots.
        for n in 1..=5 {
            let x = tip_mass_beta_l(n, 0.12);
            assert!(x < beta_l(n) && (n == 1 || x > beta_l(n - 1)), "n={n} {x}");
        }
    }
}
