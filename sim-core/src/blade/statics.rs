//! Static flexibility of the blade (Maxwell-Mohr), used for the critical negative stiffness of
//! a magnet and as an exact reference for the models.

use super::BladeError;
use super::cantilever::gauss_points;
use super::spec::BladeSpec;
use crate::validate::check_range;

/// Static compliance (m/N): displacement at `x_out_m` per unit force at `x_force_m`, from the
/// bending moment M(x) = F (a - x) for x < a: w(b) = int_0^min(a,b) (a - x)(b - x) / EI(x) dx
/// (exact for piecewise-constant EI; point springs of the spec are not included).
/// Uniform blade: a^2 (3 b - a) / (6 EI) for a <= b, L^3 / (3 EI) at the tip.
pub fn static_compliance_m_n(
    spec: &BladeSpec,
    x_force_m: f64,
    x_out_m: f64,
) -> Result<f64, BladeError> {
    spec.validate()?;
    let s = spec.structure();
    let a = check_range("x_force_m", x_force_m, 0.0, s.length_m, "m")?;
    let b = check_range("x_out_m", x_out_m, 0.0, s.length_m, "m")?;
    let top = a.min(b);
    let mut pts = s.breakpoints();
    pts.push(top);
    pts.retain(|x| *x <= top);
    pts.sort_by(f64::total_cmp);
    let mut sum = 0.0;
    for w in pts.windows(2) {
        if w[1] > w[0] {
            let ei = s.bending_stiffness_at(0.5 * (w[0] + w[1]));
            for (x, wt) in gauss_points(w[0], w[1], 1) {
                sum += wt * (a - x) * (b - x) / ei;
            }
        }
    }
    Ok(sum)
}

/// The negative stiffness (N/m, returned positive) of a point spring at `x_m` at which the
/// blade becomes statically unstable: 1 / compliance(x, x). A linearised magnet with
/// K_w = 2 k i0^2 / w0^3 (eq 3.2) at x is stable while K_w is below this value.
pub fn critical_negative_stiffness_n_m(spec: &BladeSpec, x_m: f64) -> Result<f64, BladeError> {
    let c = static_compliance_m_n(spec, x_m, x_m)?;
    if c <= 0.0 {
        return Err(BladeError::Numerical(format!(
            "no flexibility at x = {x_m} m (the clamp)"
        )));
    }
    Ok(1.0 / c)
}
