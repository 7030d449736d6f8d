//! System norms (python-control `norm(sys, 2)`, `norm(sys, inf)`, `linfnorm`).

use nalgebra::{Complex, DMatrix};

use super::freq::FrequencyEvaluator;
use super::linalg::{
    balance, eigenvalues, inverse, scale_columns, scale_rows, scale_similarity, times_pow2,
};
use super::lyapunov::{dlyap, lyap};
use super::{ControlError, StateSpace};

fn require_stable(sys: &StateSpace, what: &str) -> Result<(), ControlError> {
    let poles = sys.poles()?;
    let bad = match sys.dt {
        None => poles.iter().find(|p| p.re.is_nan() || p.re >= 0.0),
        Some(_) => poles.iter().find(|p| p.norm().is_nan() || p.norm() >= 1.0),
    };
    if let Some(p) = bad {
        return Err(ControlError::Unstable(format!(
            "{what} needs a stable system; pole {:.6e}{:+.6e}j is {}",
            p.re,
            p.im,
            if sys.dt.is_none() {
                "not in the open left half plane"
            } else {
                "not inside the unit circle"
            }
        )));
    }
    Ok(())
}

/// Diagonally balanced copy of the system (same transfer function).
fn balanced(sys: &StateSpace) -> (DMatrix<f64>, DMatrix<f64>, DMatrix<f64>) {
    let d = balance(&sys.a);
    (
        scale_similarity(&sys.a, &d),
        scale_rows(&sys.b, &d),
        scale_columns(&sys.c, &d),
    )
}

/// H2 norm from the controllability Gramian `P` (`A P + P A' + B B' = 0`, discrete:
/// `A P A' - P + B B' = 0`): `sqrt(trace(C P C'))` (discrete: `+ D D'`).
/// A continuous system with `D != 0` has an infinite H2 norm: returns `f64::INFINITY`.
/// Error [`ControlError::Unstable`] for an unstable system.
pub fn h2_norm(sys: &StateSpace) -> Result<f64, ControlError> {
    require_stable(sys, "the H2 norm")?;
    if sys.dt.is_none() && sys.d.iter().any(|v| *v != 0.0) {
        return Ok(f64::INFINITY);
    }
    if sys.nstates() == 0 {
        return Ok(sys.d.norm());
    }
    // Scaled first, so B B' and C P C' neither underflow nor overflow.
    let (scaled, k) = rescaled(sys)?;
    if k.time_exp != 0 || k.gain_exp != 0 {
        // sqrt(2^ea) = 2^(ea / 2), and an odd ea leaves a factor sqrt(2).
        let h = h2_norm(&scaled)?;
        let h = if k.time_exp % 2 == 0 {
            h
        } else {
            h * std::f64::consts::SQRT_2.powi(k.time_exp.signum())
        };
        return Ok(times_pow2(h, k.gain_exp + k.time_exp / 2));
    }
    let (a, b, c) = balanced(sys);
    let bb = &b * b.transpose();
    let p = match sys.dt {
        None => lyap(&a, &bb)?,
        Some(_) => dlyap(&a, &bb)?,
    };
    let mut t = (&c * p * c.transpose()).trace();
    if sys.dt.is_some() {
        t += (&sys.d * sys.d.transpose()).trace();
    }
    Ok(t.max(0.0).sqrt())
}

/// Hinf norm with relative tolerance `1e-10`: see [`hinf_norm_tol`].
pub fn hinf_norm(sys: &StateSpace) -> Result<(f64, f64), ControlError> {
    hinf_norm_tol(sys, 1e-10)
}

fn sigma_max(g: &DMatrix<Complex<f64>>) -> f64 {
    if g.len() == 1 {
        return g[(0, 0)].norm();
    }
    g.clone()
        .singular_values()
        .iter()
        .copied()
        .fold(0.0, f64::max)
}

/// Hinf norm of a stable system and the frequency (rad/s) of the peak, by the
/// Bruinsma-Steinbuch (1990) algorithm: a lower bound `lb` from `sigma_max` at `w = 0`, at
/// every pole's `|lambda|` and `|Im lambda|` and `w = inf`; then repeatedly the imaginary-axis
/// eigenvalues `j w_i` of the Hamiltonian `H(gamma)` with `gamma = (1 + 2 rel_tol) lb` (the
/// frequencies where a singular value equals `gamma`) and `lb = max sigma_max` at the midpoints of
/// consecutive `w_i` (quadratic convergence), until `H(gamma)` has none. Returned: the lower bound
/// (a value attained at the returned frequency); the true norm is within `(1 + 2 rel_tol)` of it.
/// An eigenvalue counts as imaginary when `|Re| <= 1e-6 |lambda|`; spurious ones only add test
/// frequencies (the loop stops when no midpoint exceeds `gamma`).
///
/// Discrete systems are mapped by the bilinear transform `z = (1 + s)/(1 - s)` (norm
/// preserved, `theta = 2 atan(w)`), the peak is returned in rad/s: `theta / dt`.
/// Error [`ControlError::Unstable`] for an unstable system.
pub fn hinf_norm_tol(sys: &StateSpace, rel_tol: f64) -> Result<(f64, f64), ControlError> {
    if !(rel_tol.is_finite() && rel_tol > 0.0 && rel_tol < 0.1) {
        return Err(ControlError::Argument(format!(
            "hinf_norm: relative tolerance {rel_tol} must be in (0, 0.1)"
        )));
    }
    require_stable(sys, "the Hinf norm")?;
    match sys.dt {
        None => hinf_continuous(sys, rel_tol),
        Some(dt) => {
            let n = sys.nstates();
            let eye = DMatrix::<f64>::identity(n, n);
            let inv = inverse(&(&sys.a + &eye), "hinf_norm: A + I (pole at z = -1)")?;
            let r2 = std::f64::consts::SQRT_2;
            let ac = &inv * (&sys.a - &eye);
            let bc = &inv * &sys.b * r2;
            let cc = &sys.c * &inv * r2;
            let dc = &sys.d - &sys.c * &inv * &sys.b;
            let csys = StateSpace::new(ac, bc, cc, dc, None)?;
            let (norm, w) = hinf_continuous(&csys, rel_tol)?;
            let theta = if w.is_infinite() {
                std::f64::consts::PI
            } else {
                2.0 * w.atan()
            };
            Ok((norm, theta / dt))
        }
    }
}

/// The exponent of the power of two nearest the largest |entry| of `m` (0 for an empty, zero
/// or non-finite matrix).
fn pow2_exponent(m: &DMatrix<f64>) -> i32 {
    let big = m.iter().fold(0.0f64, |a, v| a.max(v.abs()));
    if big > 0.0 && big.is_finite() {
        big.log2().round() as i32
    } else {
        0
    }
}

/// How [`rescaled`] scaled a system: time by `2^time_exp` (continuous only), and the gain
/// `B C` by `2^gain_exp` in all.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
struct Scaling {
    time_exp: i32,
    gain_exp: i32,
}

/// `sys` rescaled so that A, B and C have entries near 1, before any squaring, by exact powers
/// of two taken from each matrix itself (no intermediate product can overflow): time by
/// `alpha = 2^ea` (continuous only: `A / alpha`, frequencies times `alpha`), B by `2^eb`, C by
/// `2^ec`, D by `2^(eb + ec - ea)`. The Hinf norm of `sys` is `2^gain_exp` times the result's
/// (`gain_exp = eb + ec - ea`), the H2 norm also times `sqrt(alpha)`.
fn rescaled(sys: &StateSpace) -> Result<(StateSpace, Scaling), ControlError> {
    let ea = if sys.dt.is_none() {
        pow2_exponent(&sys.a)
    } else {
        0
    };
    let (eb, ec) = (pow2_exponent(&sys.b), pow2_exponent(&sys.c));
    let gain_exp = eb + ec - ea;
    let scale = |m: &DMatrix<f64>, e: i32| m.map(|v| times_pow2(v, -e));
    let scaled = StateSpace::new(
        scale(&sys.a, ea),
        scale(&sys.b, eb),
        scale(&sys.c, ec),
        scale(&sys.d, gain_exp),
        sys.dt,
    )?;
    Ok((
        scaled,
        Scaling {
            time_exp: ea,
            gain_exp,
        },
    ))
}

fn hinf_continuous(sys: &StateSpace, rel_tol: f64) -> Result<(f64, f64), ControlError> {
    if sys.nstates() > 0 {
        // Entries like 1e-200 or 1e200 underflow or overflow once squared: solve the scaled
        // system (its peak at w / alpha) and scale back.
        let (scaled, k) = rescaled(sys)?;
        if k.time_exp != 0 || k.gain_exp != 0 {
            let (norm, w) = hinf_scaled(&scaled, rel_tol)?;
            return Ok((times_pow2(norm, k.gain_exp), times_pow2(w, k.time_exp)));
        }
    }
    hinf_scaled(sys, rel_tol)
}

fn hinf_scaled(sys: &StateSpace, rel_tol: f64) -> Result<(f64, f64), ControlError> {
    let n = sys.nstates();
    let (m, p) = (sys.ninputs(), sys.noutputs());
    let d = &sys.d;
    let sd = if d.is_empty() {
        0.0
    } else {
        d.clone()
            .singular_values()
            .iter()
            .copied()
            .fold(0.0, f64::max)
    };
    if n == 0 || m == 0 || p == 0 {
        return Ok((sd, 0.0));
    }
    let bal = StateSpace::new(
        balanced(sys).0,
        balanced(sys).1,
        balanced(sys).2,
        d.clone(),
        None,
    )?;
    let (a, b, c) = (&bal.a, &bal.b, &bal.c);
    let ev = FrequencyEvaluator::new(&bal)?;
    let mut lb = sd;
    let mut peak = f64::INFINITY;
    let test = |w: f64, lb: &mut f64, peak: &mut f64| {
        let s = sigma_max(&ev.response(w));
        if s.is_finite() && s > *lb {
            *lb = s;
            *peak = w;
        }
    };
    test(0.0, &mut lb, &mut peak);
    for pl in sys.poles()? {
        if pl.im >= 0.0 {
            test(pl.norm(), &mut lb, &mut peak);
            test(pl.im, &mut lb, &mut peak);
        }
    }
    if lb == 0.0 {
        return Ok((0.0, 0.0));
    }
    for _ in 0..60 {
        let gamma = (1.0 + 2.0 * rel_tol) * lb;
        let g2 = gamma * gamma;
        let r = d.transpose() * d - DMatrix::identity(m, m) * g2;
        let s = d * d.transpose() - DMatrix::identity(p, p) * g2;
        let ri = inverse(&r, "hinf_norm: D'D - gamma^2 I")?;
        let si = inverse(&s, "hinf_norm: DD' - gamma^2 I")?;
        let a11 = a - b * &ri * d.transpose() * c;
        let mut h = DMatrix::<f64>::zeros(2 * n, 2 * n);
        h.view_mut((0, 0), (n, n)).copy_from(&a11);
        h.view_mut((0, n), (n, n))
            .copy_from(&(-(b * &ri * b.transpose()) * gamma));
        h.view_mut((n, 0), (n, n))
            .copy_from(&(c.transpose() * &si * c * gamma));
        h.view_mut((n, n), (n, n)).copy_from(&(-a11.transpose()));
        let eig = eigenvalues(&h)?;
        let hn = h.norm();
        let mut ws: Vec<f64> = eig
            .iter()
            .filter(|l| l.re.abs() <= 1e-6 * l.norm() || l.norm() <= 1e-14 * hn)
            .map(|l| l.im.abs())
            .collect();
        if ws.is_empty() {
            break;
        }
        ws.sort_by(f64::total_cmp);
        ws.dedup_by(|x, y| (*x - *y).abs() <= 1e-14 * x.abs().max(1.0));
        let before = lb;
        for &w in &ws {
            test(w, &mut lb, &mut peak);
        }
        for pair in ws.windows(2) {
            test(0.5 * (pair[0] + pair[1]), &mut lb, &mut peak);
        }
        if ws.len() == 1 {
            test(0.5 * ws[0], &mut lb, &mut peak);
        }
        if lb < gamma || lb <= before {
            break;
        }
    }
    Ok((lb, peak))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn second_order(w: f64, z: f64) -> StateSpace {
        StateSpace::new(
            DMatrix::from_row_slice(2, 2, &[0.0, 1.0, -w * w, -2.0 * z * w]),
            DMatrix::from_row_slice(2, 1, &[0.0, w * w]),
            DMatrix::from_row_slice(1, 2, &[1.0, 0.0]),
            DMatrix::zeros(1, 1),
            None,
        )
        .unwrap()
    }

    #[test]
    fn first_order_norms_closed_form() {
        // k/(s + a): H2 = k / sqrt(2a), Hinf = k/a at w = 0
        let (k, a) = (3.0, 2.0);
        let sys = StateSpace::new(
            DMatrix::from_element(1, 1, -a),
            DMatrix::from_element(1, 1, 1.0),
            DMatrix::from_element(1, 1, k),
            DMatrix::zeros(1, 1),
            None,
        )
        .unwrap();
        assert!((h2_norm(&sys).unwrap() - k / (2.0 * a).sqrt()).abs() < 1e-14);
        let (n, w) = hinf_norm(&sys).unwrap();
        assert!((n - k / a).abs() < 1e-12);
        assert_eq!(w, 0.0);
    }

    #[test]
    fn scales_from_each_matrix_never_overflow_in_between() {
        // c b / (s + a) with a = 1e-300, b = 1e308, c = 1e-300: H2 = |c b| / sqrt(2 a) =
        // 7.07e157 and Hinf = |c b| / a = 1e308, finite, though b / a overflows (a fuzz case
        // gave NaN when B was scaled by A's scale first).
        let sys = StateSpace::new(
            DMatrix::from_element(1, 1, -1e-300),
            DMatrix::from_element(1, 1, 1e308),
            DMatrix::from_element(1, 1, 1e-300),
            DMatrix::zeros(1, 1),
            None,
        )
        .unwrap();
        let h2 = h2_norm(&sys).unwrap();
        let want = 1e8 / (2e-300f64).sqrt();
        assert!((h2 / want - 1.0).abs() < 1e-9, "H2 {h2} vs {want}");
        let (hinf, _) = hinf_norm(&sys).unwrap();
        assert!((hinf / 1e308 - 1.0).abs() < 1e-9, "Hinf {hinf}");
        // An uncontrollable state with huge B and C: 0, not 0 * inf.
        let zero = StateSpace::new(
            DMatrix::from_element(1, 1, -1.0),
            DMatrix::from_element(1, 1, 0.0),
            DMatrix::from_element(1, 1, 1e308),
            DMatrix::zeros(1, 1),
            None,
        )
        .unwrap();
        assert_eq!(h2_norm(&zero).unwrap(), 0.0);
    }

    #[test]
    fn norms_hold_for_entries_that_would_underflow_or_overflow_when_squared() {
        // p / (s + p): Hinf 1 at 0 Hz, H2 sqrt(p / 2), whether p sits in B or in C.
        for p in [1e-200, 1e-100, 1e-3, 1.0, 1e5, 1e160, 1e200] {
            for (b, c) in [(p, 1.0), (1.0, p)] {
                let sys = StateSpace::new(
                    DMatrix::from_element(1, 1, -p),
                    DMatrix::from_element(1, 1, b),
                    DMatrix::from_element(1, 1, c),
                    DMatrix::zeros(1, 1),
                    None,
                )
                .unwrap();
                let (hinf, w) = hinf_norm(&sys).unwrap();
                assert!((hinf - 1.0).abs() < 1e-9, "p = {p:e}: Hinf {hinf}");
                assert!(w.abs() <= 1e-6 * p, "p = {p:e}: peak at {w}");
                let h2 = h2_norm(&sys).unwrap();
                let want = (p / 2.0).sqrt();
                assert!(
                    (h2 / want - 1.0).abs() < 1e-9,
                    "p = {p:e}: H2 {h2} vs {want}"
                );
            }
        }
    }

    #[test]
    fn second_order_hinf_closed_form() {
        // peak 1/(2 z sqrt(1 - z^2)) at w sqrt(1 - 2 z^2); H2^2 = w / (4 z)
        for (w, z) in [
            (10.0, 0.1),
            (2.0 * std::f64::consts::PI * 1000.0, 0.005),
            (1.0, 0.4),
        ] {
            let sys = second_order(w, z);
            let (n, wp) = hinf_norm(&sys).unwrap();
            let exact = 1.0 / (2.0 * z * (1.0 - z * z).sqrt());
            assert!((n - exact).abs() <= 1e-9 * exact, "{n} vs {exact}");
            assert!(
                (wp - w * (1.0 - 2.0 * z * z).sqrt()).abs() < 1e-4 * w,
                "{wp}"
            );
            let h2 = h2_norm(&sys).unwrap();
            assert!((h2 - (w / (4.0 * z)).sqrt()).abs() < 1e-10 * h2, "{h2}");
        }
    }

    #[test]
    fn infinite_and_unstable_cases() {
        let mut sys = second_order(3.0, 0.2);
        sys.d[(0, 0)] = 0.5;
        assert_eq!(h2_norm(&sys).unwrap(), f64::INFINITY);
        let unstable = second_order(3.0, -0.2);
        assert!(matches!(h2_norm(&unstable), Err(ControlError::Unstable(_))));
        assert!(matches!(
            hinf_norm(&unstable),
            Err(ControlError::Unstable(_))
        ));
    }
}

#[cfg(test)]
mod modal_tests {
    use super::*;
    use crate::lti::FrequencyEvaluator;

    /// 40 states, 7 Hz..1 kHz, zeta = 0.005, physical or scaled (omega q, q_dot) states.
    fn modal(scaled: bool) -> StateSpace {
        let modes = 20;
        let n = 2 * modes;
        let (mut a, mut b, mut c) = (
            DMatrix::zeros(n, n),
            DMatrix::zeros(n, 1),
            DMatrix::zeros(1, n),
        );
        for i in 0..modes {
            let w = 2.0
                * std::f64::consts::PI
                * 7.0
                * (1000.0f64 / 7.0).powf(i as f64 / (modes - 1) as f64);
            let phi = (1.3 * i as f64 + 0.4).sin() * 2.0;
            if scaled {
                a[(2 * i, 2 * i + 1)] = w;
                a[(2 * i + 1, 2 * i)] = -w;
                c[(0, 2 * i)] = phi / w;
            } else {
                a[(2 * i, 2 * i + 1)] = 1.0;
                a[(2 * i + 1, 2 * i)] = -w * w;
                c[(0, 2 * i)] = phi;
            }
            a[(2 * i + 1, 2 * i + 1)] = -0.01 * w;
            b[(2 * i + 1, 0)] = phi / 0.24;
        }
        StateSpace::new(a, b, c, DMatrix::zeros(1, 1), None).unwrap()
    }

    #[test]
    fn forty_state_hinf_physical_equals_scaled_and_bounds_a_fine_grid() {
        let (np, wp) = hinf_norm(&modal(false)).unwrap();
        let (ns, ws) = hinf_norm(&modal(true)).unwrap();
        assert!((np - ns).abs() < 1e-9 * ns, "{np} vs {ns}");
        assert!((wp - ws).abs() < 1e-6 * ws);
        // a fine grid around every resonance never exceeds the norm and comes close to it
        let sys = modal(false);
        let ev = FrequencyEvaluator::new(&sys).unwrap();
        let mut grid_max: f64 = 0.0;
        for p in sys.poles().unwrap().iter().filter(|p| p.im > 0.0) {
            for k in -200..=200 {
                let w = p.im * (1.0 + 1e-6 * k as f64);
                grid_max = grid_max.max(ev.response_siso(w, 0, 0).norm());
            }
        }
        assert!(
            grid_max <= np * (1.0 + 1e-12),
            "grid {grid_max} above norm {np}"
        );
        assert!(
            grid_max >= np * (1.0 - 1e-6),
            "grid {grid_max} far below norm {np}"
        );
        let h2p = h2_norm(&sys).unwrap();
        let h2s = h2_norm(&modal(true)).unwrap();
        assert!((h2p - h2s).abs() < 1e-10 * h2s);
    }
}
