//! Stand-in design plants for the synthesis, used until the blade and plant-assembly modules
//! provide theirs: an Euler-Bernoulli cantilever in normalised exact modes (thesis 2.1, 2.21),
//! a linearised electromagnet (3.2, 3.5) or a PZT moment pair (5.2), a displacement sensor and a
//! disturbance force near the tip.
//!
//! Every number here is either from `MODEL-NOTES.md` (calibrated beam EI = 35.65 N m2,
//! mu_h = 0.3041 kg/m, mu_f = 0.2588 kg/m; k = 4.30e-7 N m2/A2, w0 = 1 mm; e31 from PIC255) or
//! **assumed** (positions, bias current, damping), as marked.

use nalgebra::DMatrix;

use super::SynthesisError;
use super::design::DesignPlant;
use crate::control::StateSpace;

/// Roots of `1 + cos x cosh x = 0` (cantilever, beta_n L).
const BETA_L: [f64; 8] = [
    1.875_104_07,
    4.694_091_13,
    7.854_757_44,
    10.995_540_73,
    14.137_168_39,
    17.278_759_53,
    20.420_352_25,
    23.561_944_90,
];

/// Which actuator drives the stand-in blade.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StandinKind {
    /// Electromagnet on an MR patch (hollow blade), input coil current (A).
    MrPatch,
    /// PZT patch near the root, input voltage (V).
    PztPatch,
    /// Electromagnet on the MR-filled blade, input coil current (A).
    MrFilled,
}

/// Parameters of the stand-in cantilever.
#[derive(Debug, Clone, Copy)]
pub struct StandinParams {
    /// Bending stiffness EI, N m2 (MODEL-NOTES 1, calibrated to Table 2.1).
    pub ei_n_m2: f64,
    /// Mass per length, kg/m.
    pub mu_kg_m: f64,
    /// Length, m (thesis: 0.8 m).
    pub length_m: f64,
    /// Modal damping ratio, every mode (assumed 1 %, MODEL-NOTES 1).
    pub zeta: f64,
    /// Point mass added at the tip, kg (robustness test: 12 % of the blade mass).
    pub tip_mass_kg: f64,
    /// Highest natural frequency in the full-order model, Hz.
    pub fmax_hz: f64,
}

fn shape(n: usize, x_over_l: f64) -> (f64, f64) {
    // phi and dphi/d(x/L) of the unnormalised cantilever mode (integral of phi^2 over [0,1] = 1).
    let bl = BETA_L[n];
    let s = (bl.cosh() + bl.cos()) / (bl.sinh() + bl.sin());
    let z = bl * x_over_l;
    let phi = z.cosh() - z.cos() - s * (z.sinh() - z.sin());
    let dphi = bl * (z.sinh() + z.sin() - s * (z.cosh() - z.cos()));
    (phi, dphi)
}

/// Builds the stand-in design plant (reduced: `nr` modes; full: every mode below `fmax_hz`).
pub fn standin_plant(
    kind: StandinKind,
    params: &StandinParams,
    nr: usize,
) -> Result<DesignPlant, SynthesisError> {
    let full = standin_ss(kind, params, None)?;
    let reduced = standin_ss(kind, params, Some(nr))?;
    let velocity_states = (0..nr).map(|i| 2 * i + 1).collect();
    Ok(DesignPlant {
        reduced,
        full,
        velocity_states,
    })
}

/// The default parameters of each stand-in blade (hollow or MR-filled calibrated beam).
pub fn standin_params(kind: StandinKind) -> StandinParams {
    let mu = match kind {
        StandinKind::MrFilled => 0.3041 + 0.2588,
        _ => 0.3041,
    };
    StandinParams {
        ei_n_m2: 35.65,
        mu_kg_m: mu,
        length_m: 0.8,
        zeta: 0.01,
        tip_mass_kg: 0.0,
        fmax_hz: 1000.0,
    }
}

fn standin_ss(
    kind: StandinKind,
    p: &StandinParams,
    nmodes: Option<usize>,
) -> Result<StateSpace, SynthesisError> {
    let l = p.length_m;
    let freq = |n: usize| BETA_L[n].powi(2) / (l * l) * (p.ei_n_m2 / p.mu_kg_m).sqrt();
    let nm = match nmodes {
        Some(k) => k.min(BETA_L.len()),
        None => (0..BETA_L.len())
            .filter(|&n| freq(n) / (2.0 * std::f64::consts::PI) < p.fmax_hz)
            .count()
            .max(3),
    };
    // Normalised modes psi_n = phi_n / sqrt(mu L): modal mass 1 (MODEL-NOTES 1).
    let norm = 1.0 / (p.mu_kg_m * l).sqrt();
    // Assumed positions: actuator at 0.3 L-ish (0.3 m), sensor and disturbance near the tip.
    let x_act = 0.3 / 0.8;
    let x_sens = 0.75 / 0.8;
    let x_dist = 0.775 / 0.8;
    let psi = |n: usize, x: f64| shape(n, x).0 * norm;
    // Actuator input vector and negative stiffness.
    let k_em = 4.30e-7; // N m2/A2, Table 3.1 fit (MODEL-NOTES 2)
    let w0 = 1e-3; // m, nominal gap (MODEL-NOTES 2)
    let i0 = 1.0; // A, bias current (assumed)
    let ki = 2.0 * k_em * i0 / (w0 * w0); // N/A (3.2)
    let kw = 2.0 * k_em * i0 * i0 / (w0 * w0 * w0); // N/m (3.2)
    let mut bu = DMatrix::zeros(nm, 1);
    let mut kmat = DMatrix::from_diagonal(&nalgebra::DVector::from_fn(nm, |n, _| freq(n).powi(2)));
    match kind {
        StandinKind::MrPatch | StandinKind::MrFilled => {
            for n in 0..nm {
                bu[(n, 0)] = ki * psi(n, x_act);
                for m in 0..nm {
                    kmat[(n, m)] -= kw * psi(n, x_act) * psi(m, x_act);
                }
            }
        }
        StandinKind::PztPatch => {
            // M_p = -e31 V b_p z_m (5.2); e31 = d31 E_p = -1.8e-10 C/N * 62 GPa (PIC255;
            // Table 5.2's 6.2 GPa read as 62 GPa, MODEL-NOTES 2); b_p = 35 mm, z_m = (h + t_p)/2
            // with h = 7.4 mm, t_p = 0.5 mm; patch from the root to 61 mm (assumed position).
            let e31 = -1.8e-10 * 62e9;
            let gain = -e31 * 0.035 * (7.4e-3 + 0.5e-3) / 2.0;
            let (l1, l2) = (0.0, 0.061 / l);
            for n in 0..nm {
                let slope = (shape(n, l2).1 - shape(n, l1).1) * norm / l;
                bu[(n, 0)] = gain * slope;
            }
        }
    }
    // Tip mass: modal mass matrix M = I + m_tip psi(L) psi(L)^T.
    let mut mmat = DMatrix::<f64>::identity(nm, nm);
    for n in 0..nm {
        for m in 0..nm {
            mmat[(n, m)] += p.tip_mass_kg * psi(n, 1.0) * psi(m, 1.0);
        }
    }
    let minv = mmat
        .try_inverse()
        .ok_or_else(|| SynthesisError::IllPosed("singular modal mass".into()))?;
    let omega: Vec<f64> = (0..nm).map(freq).collect();
    // States (omega_n q_n, q_n') interleaved.
    let ns = 2 * nm;
    let mut a = DMatrix::zeros(ns, ns);
    let mut b = DMatrix::zeros(ns, 2);
    let mut c = DMatrix::zeros(1, ns);
    let mk = &minv * &kmat;
    let bum = &minv * &bu;
    for n in 0..nm {
        a[(2 * n, 2 * n + 1)] = omega[n];
        for m in 0..nm {
            a[(2 * n + 1, 2 * m)] = -mk[(n, m)] / omega[m];
            a[(2 * n + 1, 2 * m + 1)] = -minv[(n, m)] * 2.0 * p.zeta * omega[m];
        }
        b[(2 * n + 1, 0)] = bum[(n, 0)];
        let bd: f64 = (0..nm).map(|m| minv[(n, m)] * psi(m, x_dist)).sum();
        b[(2 * n + 1, 1)] = bd;
        c[(0, 2 * n)] = psi(n, x_sens) / omega[n];
    }
    let sys = StateSpace::new(a, b, c, DMatrix::zeros(1, 2), None)?;
    Ok(sys)
}
