//! Hinf output feedback by Riccati equations (Glover and Doyle 1988; Doyle, Glover, Khargonekar
//! and Francis 1989, "DGKF"): central controller with gamma bisection, and the H2-optimal
//! (LQG) controller of a generalised plant. Milliseconds, for live redesign.
//!
//! Assumptions (checked): `D11 = 0` on the Hinf channel, `D12` full column rank, `Dy1` full row
//! rank; the plant's D22 (u -> y) is zero by construction of [`GeneralizedPlant`].
//! General (non-normalised) `D12^T C1` and `B1 Dy1^T` cross terms are handled.

use nalgebra::DMatrix;

use super::SynthesisError;
use super::genplant::GeneralizedPlant;
use crate::lti::{StateSpace, care_g, spectral_abscissa, spectral_radius};

/// Result of a Riccati Hinf synthesis.
#[derive(Debug, Clone)]
pub struct HinfSolution {
    /// Controller `u = K y`.
    pub controller: StateSpace,
    /// The gamma of the central controller (bisection upper end, backed off).
    pub gamma: f64,
    /// The smallest feasible gamma found by bisection (the Hinf optimum, to tolerance).
    pub gamma_opt: f64,
    /// Bisection steps.
    pub iterations: usize,
}

struct Parts {
    a: DMatrix<f64>,
    b1: DMatrix<f64>,
    b2: DMatrix<f64>,
    c1: DMatrix<f64>,
    d12: DMatrix<f64>,
    cy: DMatrix<f64>,
    dy1: DMatrix<f64>,
}

fn inv(m: &DMatrix<f64>, what: &str) -> Result<DMatrix<f64>, SynthesisError> {
    m.clone().try_inverse().ok_or_else(|| {
        SynthesisError::IllPosed(format!("{what} is singular (rank condition violated)"))
    })
}

/// Central Hinf controller at level `gamma` (errors if gamma is not achievable).
fn central(p: &Parts, gamma: f64) -> Result<StateSpace, SynthesisError> {
    let n = p.a.nrows();
    let g2 = 1.0 / (gamma * gamma);
    let r1 = p.d12.transpose() * &p.d12;
    let r2 = &p.dy1 * p.dy1.transpose();
    let r1i = inv(&r1, "D12^T D12")?;
    let r2i = inv(&r2, "Dy1 Dy1^T")?;
    let nz = p.c1.nrows();
    let nw = p.b1.ncols();
    // X: (A - B2 R1^-1 D12' C1)' X + X (...) - X (B2 R1^-1 B2' - g2 B1 B1') X
    //    + C1' (I - D12 R1^-1 D12') C1 = 0
    let ax = &p.a - &p.b2 * &r1i * p.d12.transpose() * &p.c1;
    let gx = &p.b2 * &r1i * p.b2.transpose() - &p.b1 * p.b1.transpose() * g2;
    let qx = p.c1.transpose()
        * (DMatrix::<f64>::identity(nz, nz) - &p.d12 * &r1i * p.d12.transpose())
        * &p.c1;
    let x = care_g(&ax, &gx, &qx)?.x;
    // Y: dual
    let ay = &p.a - &p.b1 * p.dy1.transpose() * &r2i * &p.cy;
    let gy = p.cy.transpose() * &r2i * &p.cy - p.c1.transpose() * &p.c1 * g2;
    let qy = &p.b1
        * (DMatrix::<f64>::identity(nw, nw) - p.dy1.transpose() * &r2i * &p.dy1)
        * p.b1.transpose();
    let y = care_g(&ay.transpose(), &gy, &qy)?.x;
    let tol = 1e-9 * (1.0 + x.norm() + y.norm());
    if x.clone().symmetric_eigen().eigenvalues.min() < -tol
        || y.clone().symmetric_eigen().eigenvalues.min() < -tol
    {
        return Err(SynthesisError::Infeasible(format!(
            "gamma = {gamma}: Riccati solutions not positive semidefinite"
        )));
    }
    let rho = spectral_radius(&(&x * &y));
    if rho >= gamma * gamma * (1.0 - 1e-9) {
        return Err(SynthesisError::Infeasible(format!(
            "gamma = {gamma}: spectral radius of XY = {rho:.3e} >= gamma^2"
        )));
    }
    let f = -&r1i * (p.d12.transpose() * &p.c1 + p.b2.transpose() * &x);
    let l = -(&p.b1 * p.dy1.transpose() + &y * p.cy.transpose()) * &r2i;
    let z = inv(
        &(DMatrix::<f64>::identity(n, n) - &y * &x * g2),
        "I - Y X / gamma^2",
    )?;
    let ak = &p.a
        + &p.b1 * p.b1.transpose() * &x * g2
        + &p.b2 * &f
        + &z * &l * (&p.cy + &p.dy1 * p.b1.transpose() * &x * g2);
    let bk = -(&z * &l);
    let k = StateSpace::new(ak, bk, f, DMatrix::zeros(p.b2.ncols(), p.cy.nrows()), None)?;
    Ok(k)
}

fn parts_inf(g: &GeneralizedPlant) -> Result<Parts, SynthesisError> {
    g.validate()?;
    if g.d11.norm() > 0.0 {
        return Err(SynthesisError::IllPosed(
            "Riccati Hinf needs D11 = 0 on the Hinf channel".into(),
        ));
    }
    Ok(Parts {
        a: g.a.clone(),
        b1: g.b1.clone(),
        b2: g.b2.clone(),
        c1: g.c1.clone(),
        d12: g.d12.clone(),
        cy: g.cy.clone(),
        dy1: g.dy1.clone(),
    })
}

fn closed_loop_ok(plant: &StateSpace, k: &StateSpace) -> bool {
    plant
        .lft(k)
        .map(|cl| spectral_abscissa(&cl.a) < 0.0)
        .unwrap_or(false)
}

/// Hinf synthesis by gamma bisection (relative tolerance `rel_tol`), then the central controller
/// at `gamma_opt (1 + backoff)`.
pub fn hinf_riccati(
    g: &GeneralizedPlant,
    rel_tol: f64,
    backoff: f64,
) -> Result<HinfSolution, SynthesisError> {
    let p = parts_inf(g)?;
    let plant = g.hinf_plant()?;
    let ok = |gamma: f64| -> bool {
        central(&p, gamma)
            .map(|k| closed_loop_ok(&plant, &k))
            .unwrap_or(false)
    };
    // Bracket.
    let mut hi = 1.0;
    let mut it = 0;
    while !ok(hi) {
        hi *= 4.0;
        it += 1;
        if hi > 1e12 {
            return Err(SynthesisError::Infeasible(
                "no gamma below 1e12 admits an Hinf controller (plant not stabilisable/detectable through u, y?)".into(),
            ));
        }
    }
    let mut lo = hi / 4.0;
    while ok(lo) && lo > 1e-12 {
        hi = lo;
        lo /= 4.0;
        it += 1;
    }
    while (hi - lo) > rel_tol * hi {
        let mid = (0.5 * (lo * lo + hi * hi))
            .sqrt()
            .min(0.5 * (lo + hi))
            .max(lo);
        let mid = if mid <= lo || mid >= hi {
            0.5 * (lo + hi)
        } else {
            mid
        };
        if ok(mid) {
            hi = mid;
        } else {
            lo = mid;
        }
        it += 1;
        if it > 200 {
            break;
        }
    }
    let gamma = hi * (1.0 + backoff);
    let k = central(&p, gamma)?;
    if !closed_loop_ok(&plant, &k) {
        return Err(SynthesisError::Unstable(
            "central Hinf controller does not stabilise the plant".into(),
        ));
    }
    Ok(HinfSolution {
        controller: k,
        gamma,
        gamma_opt: hi,
        iterations: it,
    })
}

/// H2-optimal (LQG) controller of the H2 channel (`z_2`) of `g`; needs `D21 = 0`.
pub fn h2_riccati(g: &GeneralizedPlant) -> Result<StateSpace, SynthesisError> {
    g.validate()?;
    if g.d21.norm() > 0.0 {
        return Err(SynthesisError::IllPosed(
            "H2 channel with D21 != 0 has infinite H2 norm".into(),
        ));
    }
    let r1 = g.d22.transpose() * &g.d22;
    let r2 = &g.dy1 * g.dy1.transpose();
    let r1i = inv(&r1, "D22^T D22 (H2 channel)")?;
    let r2i = inv(&r2, "Dy1 Dy1^T")?;
    let nz = g.c2.nrows();
    let nw = g.nw();
    let ax = &g.a - &g.b2 * &r1i * g.d22.transpose() * &g.c2;
    let gx = &g.b2 * &r1i * g.b2.transpose();
    let qx = g.c2.transpose()
        * (DMatrix::<f64>::identity(nz, nz) - &g.d22 * &r1i * g.d22.transpose())
        * &g.c2;
    let x = care_g(&ax, &gx, &qx)?.x;
    let ay = &g.a - &g.b1 * g.dy1.transpose() * &r2i * &g.cy;
    let gy = g.cy.transpose() * &r2i * &g.cy;
    let qy = &g.b1
        * (DMatrix::<f64>::identity(nw, nw) - g.dy1.transpose() * &r2i * &g.dy1)
        * g.b1.transpose();
    let y = care_g(&ay.transpose(), &gy, &qy)?.x;
    let f = -&r1i * (g.d22.transpose() * &g.c2 + g.b2.transpose() * &x);
    let l = -(&g.b1 * g.dy1.transpose() + &y * g.cy.transpose()) * &r2i;
    let ak = &g.a + &g.b2 * &f + &l * &g.cy;
    let k = StateSpace::new(ak, -l, f, DMatrix::zeros(g.b2.ncols(), g.cy.nrows()), None)?;
    if !closed_loop_ok(&g.h2_plant()?, &k) {
        return Err(SynthesisError::Unstable(
            "H2 controller does not stabilise the plant".into(),
        ));
    }
    Ok(k)
}
