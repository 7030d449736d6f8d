//! Closed-loop analysis of a SISO controller `u = K y` on a design plant (inputs `[u, d]`,
//! output `y`): the closed loop itself, the per-mode gain reduction of Tables 5.1, 5.3, 5.5,
//! and the frequency responses of the Bode panel and `bladesim bode`, all evaluated with the
//! fixture-checked [`FrequencyEvaluator`].

use nalgebra::Complex;
use serde::Serialize;

use super::SynthesisError;
use crate::lti::{FrequencyEvaluator, StateSpace, block, natural_frequencies_rad_s, unwrap_deg};
use crate::plant::DesignPlant;

/// Closed loop of plant `g` (input `u` first, then disturbances; output `y` first) with a SISO
/// controller `u = K y`, both continuous or both discrete with the same `dt`: the loop from
/// the remaining inputs of `g` to all outputs of `g` (lower LFT).
pub fn close_loop(g: &StateSpace, k: &StateSpace) -> Result<StateSpace, SynthesisError> {
    if k.ninputs() != 1 || k.noutputs() != 1 {
        return Err(SynthesisError::IllPosed(format!(
            "the controller is {}x{}, a SISO controller u = K y is needed",
            k.noutputs(),
            k.ninputs()
        )));
    }
    // Reorder to the LFT layout: inputs [w, u], outputs [z, y], with z = all outputs.
    let nw = g.ninputs() - 1;
    let b = block(&[&[
        &g.b.columns(1, nw).into_owned(),
        &g.b.columns(0, 1).into_owned(),
    ]]);
    let c = block(&[&[&g.c], &[&g.c.rows(0, 1).into_owned()]]);
    let dw = g.d.columns(1, nw).into_owned();
    let du = g.d.columns(0, 1).into_owned();
    let d = block(&[
        &[&dw, &du],
        &[&dw.rows(0, 1).into_owned(), &du.rows(0, 1).into_owned()],
    ]);
    let p = StateSpace::new(g.a.clone(), b, c, d, g.dt)?;
    Ok(p.lft(k)?)
}

/// `d -> y` of the closed loop of `g` with `k`, pointwise: `G_d / (1 - G_u K)`.
fn closed_d_to_y(g: &FrequencyEvaluator, k: &FrequencyEvaluator, w: f64) -> Complex<f64> {
    let r = g.response(w);
    let (gu, gd) = (r[(0, 0)], r[(0, 1)]);
    gd / (Complex::new(1.0, 0.0) - gu * k.response_siso(w, 0, 0))
}

/// Half-width of the window about each natural frequency in which a mode's peak is taken, as
/// a fraction of the frequency: +-15 % (assumed: wide enough for the shift a controller gives a
/// mode, narrow enough to leave its neighbours out). Also the measured reductions'
/// (`scenario::measure`).
pub const MODE_WINDOW_FRACTION: f64 = 0.15;

/// Per-mode gain reduction (dB, positive = less) of the `d -> y` peak near each open-loop
/// resonance of the full-order plant `full` with the controller `k`: the peak over +-15 % of
/// the natural frequency (201 points), open over closed loop. Returns (frequencies in Hz,
/// reductions in dB).
pub fn gain_reduction(
    full: &StateSpace,
    k: &StateSpace,
) -> Result<(Vec<f64>, Vec<f64>), SynthesisError> {
    let g = FrequencyEvaluator::new(full)?;
    let kk = FrequencyEvaluator::new(k)?;
    let mut freqs = Vec::new();
    let mut red = Vec::new();
    for w in natural_frequencies_rad_s(&full.a)? {
        let (mut ol_peak, mut cl_peak) = (0.0_f64, 0.0_f64);
        for j in 0..=200 {
            let wj =
                w * (1.0 - MODE_WINDOW_FRACTION + 2.0 * MODE_WINDOW_FRACTION * j as f64 / 200.0);
            ol_peak = ol_peak.max(g.response_siso(wj, 1, 0).norm());
            cl_peak = cl_peak.max(closed_d_to_y(&g, &kk, wj).norm());
        }
        freqs.push(w / std::f64::consts::TAU);
        red.push(20.0 * (ol_peak / cl_peak).log10());
    }
    Ok((freqs, red))
}

/// Open- and closed-loop frequency responses of a design plant (the Bode panel, `bladesim
/// bode`), on the full-order plant, disturbance force to measured displacement.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct LoopResponse {
    /// Frequencies, Hz.
    pub freq_hz: Vec<f64>,
    /// Open loop `d -> y`, dB re 1 m/N.
    pub open_mag_db: Vec<f64>,
    /// Open-loop phase, deg (unwrapped).
    pub open_phase_deg: Vec<f64>,
    /// Closed loop `d -> y` with the controller, dB (empty without one).
    pub closed_mag_db: Vec<f64>,
    /// Closed-loop phase, deg (unwrapped; empty without a controller).
    pub closed_phase_deg: Vec<f64>,
    /// Natural frequencies of the full-order plant within the grid, Hz.
    pub modes_hz: Vec<f64>,
    /// |Delta_m| = |(G_full - G_red) / G_red| (4.7) of the command channel, dB (empty for an
    /// open loop whose command channel has none, a blade without an actuator).
    pub delta_m_db: Vec<f64>,
    /// |W1| of the design's weights, dB (empty when none is given).
    pub w1_db: Vec<f64>,
}

/// `n` log-spaced frequencies from `f0_hz` to `f1_hz` (both included).
pub fn log_frequencies_hz(f0_hz: f64, f1_hz: f64, n: usize) -> Vec<f64> {
    let n = n.max(2);
    (0..n)
        .map(|i| f0_hz * (f1_hz / f0_hz).powf(i as f64 / (n - 1) as f64))
        .collect()
}

fn db(x: f64) -> f64 {
    20.0 * x.max(1e-300).log10()
}

fn phases_deg(v: &[Complex<f64>]) -> Vec<f64> {
    let mut p: Vec<f64> = v.iter().map(|z| z.arg().to_degrees()).collect();
    unwrap_deg(&mut p);
    p
}

/// The frequency responses of `plant` at `freqs_hz`: open loop, closed loop with the
/// continuous controller `controller` (`u = K y`) when given, Delta_m between the full and
/// reduced models, and `|W1|` when `w1` is given.
pub fn loop_response(
    plant: &DesignPlant,
    controller: Option<&StateSpace>,
    w1: Option<&StateSpace>,
    freqs_hz: &[f64],
) -> Result<LoopResponse, SynthesisError> {
    let g = FrequencyEvaluator::new(&plant.full)?;
    let k = controller.map(FrequencyEvaluator::new).transpose()?;
    let w1 = w1.map(FrequencyEvaluator::new).transpose()?;
    let omega: Vec<f64> = freqs_hz.iter().map(|f| f * std::f64::consts::TAU).collect();
    let open: Vec<Complex<f64>> = omega.iter().map(|&w| g.response_siso(w, 1, 0)).collect();
    let closed: Vec<Complex<f64>> = match &k {
        Some(k) => omega.iter().map(|&w| closed_d_to_y(&g, k, w)).collect(),
        None => Vec::new(),
    };
    let f_max = freqs_hz.iter().copied().fold(0.0, f64::max);
    let u_full = plant.full.subsystem(&[0], &[0])?;
    let u_reduced = plant.reduced.subsystem(&[0], &[0])?;
    // The open loop alone of a plant without a usable command channel (a blade without an
    // actuator) has no Delta_m: it is left empty instead of failing the response.
    let delta_m = match crate::blade::multiplicative_uncertainty(&u_full, &u_reduced, freqs_hz) {
        Ok(d) => d,
        Err(_) if k.is_none() && w1.is_none() => Vec::new(),
        Err(e) => return Err(SynthesisError::Numerical(format!("Delta_m: {e}"))),
    };
    Ok(LoopResponse {
        freq_hz: freqs_hz.to_vec(),
        open_mag_db: open.iter().map(|z| db(z.norm())).collect(),
        open_phase_deg: phases_deg(&open),
        closed_mag_db: closed.iter().map(|z| db(z.norm())).collect(),
        closed_phase_deg: phases_deg(&closed),
        modes_hz: natural_frequencies_rad_s(&plant.full.a)?
            .iter()
            .map(|w| w / std::f64::consts::TAU)
            .filter(|f| *f <= f_max)
            .collect(),
        delta_m_db: delta_m.iter().map(|v| db(*v)).collect(),
        w1_db: match &w1 {
            Some(w1) => omega
                .iter()
                .map(|&w| db(w1.response_siso(w, 0, 0).norm()))
                .collect(),
            None => Vec::new(),
        },
    })
}

/// How far a robust-stability weight covers the multiplicative uncertainty, (4.8)
/// `|Delta_m(jw)| <= |W(jw)|`, over the band of the full-order model.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct DeltaMCover {
    /// Largest `|Delta_m| / |W|` in the band (<= 1: (4.8) holds).
    pub worst_ratio: f64,
    /// Where it is, Hz.
    pub worst_at_hz: f64,
    /// The band checked, Hz.
    pub band_hz: [f64; 2],
    /// Whether (4.8) holds everywhere in the band.
    pub holds: bool,
}

/// (4.8) over two bands: the design band (a tenth of mode 1 to 1.5 times the first neglected
/// mode, where the reduced model and its first error live) and the full-order model's band (to
/// 1.2 times its highest mode).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct DeltaMCheck {
    /// Up to 1.5 times the first neglected mode.
    pub design_band: DeltaMCover,
    /// Up to 1.2 times the highest mode of the full-order model.
    pub full_band: DeltaMCover,
}

/// Checks (4.8) for the weight `w` (SISO) on `plant` over both bands of [`DeltaMCheck`]:
/// `|Delta_m| / |W|` on 4000 log-spaced frequencies per band and at every resonance of the
/// full-order model in it (where Delta_m peaks).
pub fn delta_m_cover(plant: &DesignPlant, w: &StateSpace) -> Result<DeltaMCheck, SynthesisError> {
    let modes_hz: Vec<f64> = natural_frequencies_rad_s(&plant.full.a)?
        .iter()
        .map(|w| w / std::f64::consts::TAU)
        .collect();
    let n_reduced = natural_frequencies_rad_s(&plant.reduced.a)?.len();
    let (Some(&f1), Some(&fmax)) = (modes_hz.first(), modes_hz.last()) else {
        return Err(SynthesisError::IllPosed(
            "the full-order plant has no lightly damped mode".into(),
        ));
    };
    let f_next = modes_hz.get(n_reduced).copied().unwrap_or(fmax);
    Ok(DeltaMCheck {
        design_band: cover_on(
            plant,
            w,
            [0.1 * f1, super::weights::DESIGN_BAND_OVER_NEXT * f_next],
            &modes_hz,
        )?,
        full_band: cover_on(plant, w, [0.1 * f1, 1.2 * fmax], &modes_hz)?,
    })
}

fn cover_on(
    plant: &DesignPlant,
    w: &StateSpace,
    band_hz: [f64; 2],
    modes_hz: &[f64],
) -> Result<DeltaMCover, SynthesisError> {
    let mut freqs = log_frequencies_hz(band_hz[0], band_hz[1], 4000);
    freqs.extend(modes_hz.iter().copied().filter(|f| *f <= band_hz[1]));
    let u_full = plant.full.subsystem(&[0], &[0])?;
    let u_reduced = plant.reduced.subsystem(&[0], &[0])?;
    let dm = crate::blade::multiplicative_uncertainty(&u_full, &u_reduced, &freqs)
        .map_err(|e| SynthesisError::Numerical(format!("Delta_m: {e}")))?;
    let we = FrequencyEvaluator::new(w)?;
    let (mut worst_ratio, mut worst_at_hz) = (0.0_f64, f64::NAN);
    for (f, d) in freqs.iter().zip(&dm) {
        let mag = we.response_siso(f * std::f64::consts::TAU, 0, 0).norm();
        let r = if mag > 0.0 { d / mag } else { f64::INFINITY };
        if r > worst_ratio || worst_at_hz.is_nan() {
            worst_ratio = r;
            worst_at_hz = *f;
        }
    }
    Ok(DeltaMCover {
        worst_ratio,
        worst_at_hz,
        band_hz,
        holds: worst_ratio <= 1.0,
    })
}

/// The small-gain certificate of robust stability against the neglected modes: the largest
/// `|Delta_m(jw) T(jw)|` from 0.1 Hz to the highest mode of the full-order model, where `T =
/// L / (1 - L)`, `L = G_red K`, is the loop's complementary sensitivity on the reduced model
/// (for `u = K y`). Below 1, the full-order loop is stable for every Delta_m of that size
/// (the exact condition that (4.8) bounds from above); 4000 log-spaced points and every
/// resonance of the full model.
pub fn small_gain_margin(plant: &DesignPlant, k: &StateSpace) -> Result<f64, SynthesisError> {
    let modes_hz: Vec<f64> = natural_frequencies_rad_s(&plant.full.a)?
        .iter()
        .map(|w| w / std::f64::consts::TAU)
        .collect();
    let Some(&fmax) = modes_hz.last() else {
        return Err(SynthesisError::IllPosed(
            "the full-order plant has no lightly damped mode".into(),
        ));
    };
    let mut freqs = log_frequencies_hz(0.1, fmax, 4000);
    freqs.extend(modes_hz.iter().copied());
    let u_full = plant.full.subsystem(&[0], &[0])?;
    let u_reduced = plant.reduced.subsystem(&[0], &[0])?;
    let dm = crate::blade::multiplicative_uncertainty(&u_full, &u_reduced, &freqs)
        .map_err(|e| SynthesisError::Numerical(format!("Delta_m: {e}")))?;
    let g = FrequencyEvaluator::new(&u_reduced)?;
    let kk = FrequencyEvaluator::new(k)?;
    let one = Complex::new(1.0, 0.0);
    let mut worst = 0.0_f64;
    for (f, d) in freqs.iter().zip(&dm) {
        let w = f * std::f64::consts::TAU;
        let l = g.response_siso(w, 0, 0) * kk.response_siso(w, 0, 0);
        let t = l / (one - l);
        let v = d * t.norm();
        if !v.is_finite() {
            return Err(SynthesisError::Numerical(format!(
                "small-gain margin: |Delta_m T| is not finite at {f:.3} Hz"
            )));
        }
        worst = worst.max(v);
    }
    Ok(worst)
}

/// `|G_uy(0)|`, the static gain of the command channel of a design plant (m per unit
/// command) that the designs normalise by; an error unless finite and non-zero.
pub fn static_gain(plant: &StateSpace) -> Result<f64, SynthesisError> {
    let g0 = plant.dcgain().ok().map_or(f64::NAN, |g| g[(0, 0)].abs());
    if g0.is_finite() && g0 > 0.0 {
        Ok(g0)
    } else {
        Err(SynthesisError::IllPosed(
            "the design plant has no finite non-zero static gain u -> y".into(),
        ))
    }
}
