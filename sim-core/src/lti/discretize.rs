//! Discretisation (python-control `c2d` / `sample_system`).

use nalgebra::DMatrix;

use super::linalg::{balance, inverse};
use super::{ControlError, StateSpace};

/// Largest 1-norm of `[[A, B], [0, 0]] dt` (balanced) whose exponential [`c2d`] computes.
const EXP_NORM_MAX: f64 = 1e30;

/// Discretisation method of [`c2d`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Discretization {
    /// Zero-order hold on the inputs (exact for piecewise-constant inputs).
    Zoh,
    /// Bilinear (Tustin) transform `s = 2/dt (z - 1)/(z + 1)`, as scipy
    /// `cont2discrete(method="bilinear")` and python-control `c2d(sys, dt, "tustin")`.
    Tustin,
}

/// Discretises a continuous system with sample time `dt_s` (python-control `c2d`).
///
/// - [`Discretization::Zoh`]: `[[Ad, Bd], [0, I]] = exp([[A, B], [0, 0]] dt)`, by nalgebra's
///   scaling-and-squaring Pade `exp` (Higham 2005) applied to the diagonally balanced
///   augmented matrix (exact similarity by powers of two), which keeps the relative accuracy
///   near 1e-13 for lightly damped kHz modes in physical units; `Cd = C`, `Dd = D`.
/// - [`Discretization::Tustin`]: `Ad = (I - A dt/2)^-1 (I + A dt/2)`, `Bd = dt (I - A dt/2)^-1 B`,
///   `Cd = C (I - A dt/2)^-1`, `Dd = D + Cd B dt/2` (scipy's convention).
///
/// Errors: the system is already discrete, `dt_s` not positive and finite, `dt A` or `dt B`
/// beyond the range of `f64`, a discretised system that overflows, or (Tustin) a pole at
/// `s = 2/dt`.
pub fn c2d(
    sys: &StateSpace,
    dt_s: f64,
    method: Discretization,
) -> Result<StateSpace, ControlError> {
    if sys.dt.is_some() {
        return Err(ControlError::Domain(
            "c2d: the system is already discrete".into(),
        ));
    }
    if !(dt_s.is_finite() && dt_s > 0.0) {
        return Err(ControlError::Argument(format!(
            "c2d: sample time dt = {dt_s} s must be positive and finite"
        )));
    }
    let n = sys.nstates();
    let m = sys.ninputs();
    // A dt and B dt must be representable: dt = 1e307 with |A| ~ 10 is +inf (no result)
    for (name, mat) in [("A", &sys.a), ("B", &sys.b)] {
        let amax = mat.amax();
        if !(amax * dt_s).is_finite() {
            return Err(ControlError::Argument(format!(
                "c2d: dt·{name} overflows: dt = {dt_s:e} s times the largest |{name}| entry \
                 {amax:e} exceeds the range of f64 (about 1.8e308); use a smaller dt"
            )));
        }
    }
    let (ad, bd, cd, dd) = match method {
        Discretization::Zoh => {
            let mut aug = DMatrix::<f64>::zeros(n + m, n + m);
            aug.view_mut((0, 0), (n, n)).copy_from(&(&sys.a * dt_s));
            aug.view_mut((0, n), (n, m)).copy_from(&(&sys.b * dt_s));
            let d = balance(&aug);
            let bal = super::linalg::scale_similarity(&aug, &d);
            // nalgebra's scaling and squaring takes log2 ||M|| squarings and forms M^6..M^10
            // first: past ~1e30 those powers overflow and the squaring count becomes unbounded
            let norm1 = bal.column_iter().map(|c| c.lp_norm(1)).fold(0.0, f64::max);
            if norm1.is_nan() || norm1 > EXP_NORM_MAX {
                return Err(ControlError::Argument(format!(
                    "c2d: dt·A overflows the matrix exponential: the balanced [[A, B], [0, 0]] dt \
                     has 1-norm {norm1:e} (at most {EXP_NORM_MAX:e}); use a smaller dt \
                     (dt = {dt_s:e} s)"
                )));
            }
            let e = if n + m == 0 { bal } else { bal.exp() };
            let e = DMatrix::from_fn(n + m, n + m, |i, j| e[(i, j)] * d[i] / d[j]);
            if e.iter().any(|v| !v.is_finite()) {
                return Err(ControlError::NonFinite(
                    "exp([[A, B], [0, 0]] dt) (the discretised system overflows f64: dt too large for A)",
                ));
            }
            (
                e.view((0, 0), (n, n)).clone_owned(),
                e.view((0, n), (n, m)).clone_owned(),
                sys.c.clone(),
                sys.d.clone(),
            )
        }
        Discretization::Tustin => {
            let eye = DMatrix::<f64>::identity(n, n);
            let ima = &eye - &sys.a * (dt_s / 2.0);
            let inv = inverse(&ima, "c2d tustin: I - A dt/2 (a pole at s = 2/dt)")?;
            let ad = &inv * (&eye + &sys.a * (dt_s / 2.0));
            let bd = &inv * &sys.b * dt_s;
            let cd = &sys.c * &inv;
            let dd = &sys.d + &sys.c * &bd * 0.5;
            (ad, bd, cd, dd)
        }
    };
    let mut out = StateSpace::new(ad, bd, cd, dd, Some(dt_s))?;
    out.input_names.clone_from(&sys.input_names);
    out.output_names.clone_from(&sys.output_names);
    out.state_names.clone_from(&sys.state_names);
    Ok(out)
}

/// The continuous system whose Tustin discretisation ([`c2d`] with
/// [`Discretization::Tustin`]) is the discrete `sys`: `A = 2/dt (I - 2E)`, `B = 2/dt E Bd`,
/// `C = 2 Cd E`, `D = Dd - Cd E Bd` with `E = (Ad + I)^-1` (the inverse of scipy's bilinear
/// convention), so `c2d(d2c_tustin(kd), dt) = kd` up to rounding.
///
/// Errors: the system is continuous, or it has a pole at `z = -1` (no continuous equivalent).
pub fn d2c_tustin(sys: &StateSpace) -> Result<StateSpace, ControlError> {
    let Some(dt_s) = sys.dt else {
        return Err(ControlError::Domain(
            "d2c: the system is already continuous".into(),
        ));
    };
    let n = sys.nstates();
    let eye = DMatrix::<f64>::identity(n, n);
    let e = inverse(
        &(&sys.a + &eye),
        "d2c tustin: Ad + I (a pole at z = -1, the Nyquist frequency)",
    )?;
    let a = (&eye - &e * 2.0) * (2.0 / dt_s);
    let b = &e * &sys.b * (2.0 / dt_s);
    let c = &sys.c * &e * 2.0;
    let d = &sys.d - &sys.c * &e * &sys.b;
    let mut out = StateSpace::new(a, b, c, d, None)?;
    out.input_names.clone_from(&sys.input_names);
    out.output_names.clone_from(&sys.output_names);
    out.state_names.clone_from(&sys.state_names);
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn d2c_tustin_inverts_c2d() {
        // A lightly damped mode with a feedthrough: c2d then d2c gives the system back, and
        // the first-order closed form a = 2/dt (ad - 1)/(ad + 1) holds.
        let sys = StateSpace::new(
            DMatrix::from_row_slice(2, 2, &[0.0, 1.0, -4e4, -4.0]),
            DMatrix::from_row_slice(2, 1, &[0.0, 3.0]),
            DMatrix::from_row_slice(1, 2, &[2.0, 0.5]),
            DMatrix::from_element(1, 1, 0.25),
            None,
        )
        .unwrap();
        let dt = 5e-4;
        let back = d2c_tustin(&c2d(&sys, dt, Discretization::Tustin).unwrap()).unwrap();
        for (x, y) in [
            (&back.a, &sys.a),
            (&back.b, &sys.b),
            (&back.c, &sys.c),
            (&back.d, &sys.d),
        ] {
            assert!((x - y).amax() <= 1e-9 * y.amax().max(1.0), "{x} vs {y}");
        }
        assert_eq!(back.dt, None);
        let ad = 0.9;
        let one = StateSpace::new(
            DMatrix::from_element(1, 1, ad),
            DMatrix::from_element(1, 1, 1.0),
            DMatrix::from_element(1, 1, 1.0),
            DMatrix::zeros(1, 1),
            Some(dt),
        )
        .unwrap();
        let a = d2c_tustin(&one).unwrap().a[(0, 0)];
        assert!((a - 2.0 / dt * (ad - 1.0) / (ad + 1.0)).abs() < 1e-9 * a.abs());
        let nyquist = StateSpace {
            a: DMatrix::from_element(1, 1, -1.0),
            ..one
        };
        assert!(d2c_tustin(&nyquist).is_err());
        assert!(d2c_tustin(&sys).is_err());
    }

    #[test]
    fn first_order_zoh_closed_form() {
        // x' = -a x + b u: Ad = e^{-a dt}, Bd = b (1 - e^{-a dt}) / a
        let (a, b, dt) = (3.0, 2.0, 0.01);
        let sys = StateSpace::new(
            DMatrix::from_element(1, 1, -a),
            DMatrix::from_element(1, 1, b),
            DMatrix::from_element(1, 1, 1.0),
            DMatrix::zeros(1, 1),
            None,
        )
        .unwrap();
        let d = c2d(&sys, dt, Discretization::Zoh).unwrap();
        assert!((d.a[(0, 0)] - (-a * dt).exp()).abs() < 1e-15);
        assert!((d.b[(0, 0)] - b * (1.0 - (-a * dt).exp()) / a).abs() < 1e-15);
        assert_eq!(d.dt, Some(dt));
        // Tustin: Ad = (1 - a dt/2)/(1 + a dt/2)
        let t = c2d(&sys, dt, Discretization::Tustin).unwrap();
        assert!((t.a[(0, 0)] - (1.0 - a * dt / 2.0) / (1.0 + a * dt / 2.0)).abs() < 1e-15);
    }

    #[test]
    fn lightly_damped_kilohertz_mode_zoh_closed_form() {
        // q'' + 2 z w q' + w^2 q = f/m, physical units, w = 2 pi 1 kHz, zeta = 0.005
        let w = 2.0 * std::f64::consts::PI * 1000.0;
        let z = 0.005;
        let mass = 0.24;
        let sys = StateSpace::new(
            DMatrix::from_row_slice(2, 2, &[0.0, 1.0, -w * w, -2.0 * z * w]),
            DMatrix::from_row_slice(2, 1, &[0.0, 1.0 / mass]),
            DMatrix::from_row_slice(1, 2, &[1.0, 0.0]),
            DMatrix::zeros(1, 1),
            None,
        )
        .unwrap();
        for dt in [1e-4, 2e-4, 5e-4] {
            let d = c2d(&sys, dt, Discretization::Zoh).unwrap();
            // closed form of exp(A dt)
            let wd = w * (1.0 - z * z).sqrt();
            let s = -z * w;
            let e = (s * dt).exp();
            let (c, sn) = ((wd * dt).cos(), (wd * dt).sin());
            let phi = DMatrix::from_row_slice(
                2,
                2,
                &[
                    e * (c - s / wd * sn),
                    e * sn / wd,
                    -e * w * w / wd * sn,
                    e * (c + s / wd * sn),
                ],
            );
            for i in 0..2 {
                for j in 0..2 {
                    let scale = phi.row(i).amax().max(phi.column(j).amax());
                    assert!(
                        (d.a[(i, j)] - phi[(i, j)]).abs() < 1e-12 * scale,
                        "dt {dt} ({i},{j}): {} vs {}",
                        d.a[(i, j)],
                        phi[(i, j)]
                    );
                }
            }
            // Bd = A^-1 (Ad - I) B
            let bd =
                sys.a.clone().try_inverse().unwrap() * (&phi - DMatrix::identity(2, 2)) * &sys.b;
            for i in 0..2 {
                assert!(
                    (d.b[(i, 0)] - bd[(i, 0)]).abs() < 1e-11 * bd[(i, 0)].abs(),
                    "Bd {i}: {} vs {}",
                    d.b[(i, 0)],
                    bd[(i, 0)]
                );
            }
        }
    }

    #[test]
    fn huge_sample_times_are_errors_not_hangs() {
        // the hang: dt = 1e307 (and 1e308) times |A| ~ 10 overflows; 1e300 entries
        // with dt = 1e10 likewise. Each returns at once with "dt·A overflows".
        let sys = StateSpace::new(
            DMatrix::from_row_slice(2, 2, &[0.0, 1.0, -10.0, -0.1]),
            DMatrix::from_row_slice(2, 1, &[0.0, 1.0]),
            DMatrix::from_row_slice(1, 2, &[1.0, 0.0]),
            DMatrix::zeros(1, 1),
            None,
        )
        .unwrap();
        let huge = StateSpace::new(
            DMatrix::from_element(2, 2, -1e300),
            DMatrix::from_element(2, 1, 1e300),
            DMatrix::from_element(1, 2, 1.0),
            DMatrix::zeros(1, 1),
            None,
        )
        .unwrap();
        for (s, dt) in [(&sys, 1e307), (&sys, 1e308), (&huge, 1e10), (&sys, 1e35)] {
            for method in [Discretization::Zoh, Discretization::Tustin] {
                let start = std::time::Instant::now();
                let r = c2d(s, dt, method);
                assert!(start.elapsed().as_secs_f64() < 5.0);
                if method == Discretization::Zoh {
                    let err = r.unwrap_err().to_string();
                    assert!(err.contains("dt·A overflows"), "{dt}: {err}");
                } else if let Ok(d) = r {
                    assert!(d.a.iter().chain(d.b.iter()).all(|v| v.is_finite()));
                }
            }
        }
        // a large but meaningful dt still works: every mode has decayed, Ad ~ 0
        let d = c2d(&sys, 1e6, Discretization::Zoh).unwrap();
        assert!(d.a.amax() < 1e-12, "{}", d.a);
        assert!(
            (d.b[(0, 0)] - 0.1).abs() < 1e-9,
            "static gain 1/10: {}",
            d.b
        );
    }

    #[test]
    fn rejects_bad_input() {
        let sys = StateSpace::new(
            DMatrix::from_element(1, 1, -1.0),
            DMatrix::from_element(1, 1, 1.0),
            DMatrix::from_element(1, 1, 1.0),
            DMatrix::zeros(1, 1),
            None,
        )
        .unwrap();
        assert!(matches!(
            c2d(&sys, 0.0, Discretization::Zoh),
            Err(ControlError::Argument(_))
        ));
        assert!(matches!(
            c2d(&sys, f64::NAN, Discretization::Tustin),
            Err(ControlError::Argument(_))
        ));
        let d = c2d(&sys, 0.1, Discretization::Zoh).unwrap();
        assert!(matches!(
            c2d(&d, 0.1, Discretization::Zoh),
            Err(ControlError::Domain(_))
        ));
    }
}
