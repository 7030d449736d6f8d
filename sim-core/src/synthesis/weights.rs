//! Weighting filters of the designs placed at the plant's modes (thesis section 4.2): where
//! the defaults sit (first and last controlled mode, first neglected mode) and what they are.

use super::SynthesisError;
use super::genplant::weight_ss;
use super::spec::{ControllerSpec, WeightFilter, WeightSpec};
use crate::lti::{FrequencyEvaluator, StateSpace, eigenvalues, natural_frequencies_rad_s};
use crate::plant::DesignPlant;

/// Top of the design band relative to the first neglected mode: the reduced model and its
/// first error live below 1.5 times it ((4.8) is checked there and over the full band).
pub const DESIGN_BAND_OVER_NEXT: f64 = 1.5;

/// Margin of the (4.8) cover peaks ([`with_cover`]): each peak is 1.3 times `|Delta_m|` at its
/// mode (assumed: 2.3 dB, so the skirts between the modes hold too).
pub const DEFAULT_COVER_MARGIN: f64 = 1.3;

/// The modal frequencies the weights are placed at, rad/s (section 4.2: numerator at the last
/// controlled mode, denominator at the first neglected one).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WeightFrequencies {
    /// First controlled mode (mode 1 of the reduced model).
    pub first_rad_s: f64,
    /// Last controlled mode (the highest mode of the reduced model).
    pub last_rad_s: f64,
    /// First neglected mode: the first full-order mode above 1.2 times the last controlled
    /// one (3 times it when the full model has none).
    pub next_rad_s: f64,
}

/// The weight frequencies of `plant`: from the resonances of its reduced and full-order models.
pub fn weight_frequencies(plant: &DesignPlant) -> Result<WeightFrequencies, SynthesisError> {
    let wr = natural_frequencies_rad_s(&plant.reduced.a)?;
    let wf = natural_frequencies_rad_s(&plant.full.a)?;
    let (Some(&first_rad_s), Some(&last_rad_s)) = (wr.first(), wr.last()) else {
        return Err(SynthesisError::IllPosed(
            "the reduced plant has no lightly damped mode".into(),
        ));
    };
    let next_rad_s = wf
        .iter()
        .copied()
        .find(|w| *w > 1.2 * last_rad_s)
        .unwrap_or(3.0 * last_rad_s);
    Ok(WeightFrequencies {
        first_rad_s,
        last_rad_s,
        next_rad_s,
    })
}

/// The weights a design of `spec` on `plant` uses: the spec's own, else the defaults of its
/// weighting design placed at the plant's modes ([`default_weights`]); the thesis-form
/// defaults with their robust-stability weight raised to cover Delta_m ([`covering_delta_m`]).
pub fn resolved_weights(
    plant: &DesignPlant,
    spec: &ControllerSpec,
) -> Result<(WeightSpec, WeightFrequencies), SynthesisError> {
    let f = weight_frequencies(plant)?;
    let w = match spec.weights {
        Some(w) => w,
        None => {
            let set = spec
                .weight_set
                .unwrap_or(WeightSet::default_for(spec.method));
            let w = default_weights(set, spec.design, f.first_rad_s, f.last_rad_s, f.next_rad_s);
            if set == WeightSet::Thesis {
                covering_delta_m(plant, w, spec.design, &f)?
            } else {
                w
            }
        }
    };
    Ok((w, f))
}

/// Margin of the thesis-form defaults over `|Delta_m|` in the design band ([`covering_delta_m`]):
/// 1.1 (assumed: 0.8 dB, so (4.8) still holds on a plant a little off the design one).
pub const DEFAULT_DESIGN_BAND_MARGIN: f64 = 1.1;

/// `ws` with the gain of design `design`'s robust-stability weight raised, where it falls short,
/// so that `|W| >= 1.1 |Delta_m|` over the design band: (4.8) is how the thesis chooses W1
/// (section 4.2), and fixed default gains miss it on some blades (PZT patch Design-2 by 2.1
/// times, which lifted mode 4 by 2.3 dB; docs/model.md §6).
pub fn covering_delta_m(
    plant: &DesignPlant,
    mut ws: WeightSpec,
    design: u8,
    f: &WeightFrequencies,
) -> Result<WeightSpec, SynthesisError> {
    let w = weights_state_space(plant, &ws, f)?;
    let ratio = super::analysis::delta_m_cover(plant, &w[WeightSpec::robust_index(design)])?
        .design_band
        .worst_ratio;
    let k = DEFAULT_DESIGN_BAND_MARGIN * ratio;
    if k > 1.0 && k.is_finite() {
        match ws.robust_weight_mut(design) {
            WeightFilter::Modal { gain, .. } | WeightFilter::LowPass { gain, .. } => *gain *= k,
        }
    }
    Ok(ws)
}

/// The weights of `ws` as state space (SISO, `[w1, w2, we]`) on `plant`, placed at `f`: each
/// filter's [`weight_ss`], times the (4.8) cover peaks ([`cover_peaks`]) where a modal
/// filter has a `cover_margin`. The synthesis, `design --json`, the (4.8) check and the Bode
/// panel all take a design's weights from here.
pub fn weights_state_space(
    plant: &DesignPlant,
    ws: &WeightSpec,
    f: &WeightFrequencies,
) -> Result<[StateSpace; 3], SynthesisError> {
    let one = |w: &WeightFilter| -> Result<StateSpace, SynthesisError> {
        let base = weight_ss(w, f.last_rad_s, f.next_rad_s)?;
        match *w {
            WeightFilter::Modal {
                cover_margin: Some(m),
                ..
            } => cover_peaks(plant, &base, m, f),
            _ => Ok(base),
        }
    };
    Ok([one(&ws.w1)?, one(&ws.w2)?, one(&ws.we)?])
}

/// `base` times a peak at every full-order mode `w_k` (damping `zeta`) above the design band,
/// lowest first: `(a s^2 + 2 zeta_n w_k s + w_k^2) / (s^2 + 2 zeta w_k s + w_k^2)`, as high as
/// `H = margin |Delta_m(j w_k)| / |W(j w_k)|` at `w_k` (`W` the weight so far; none where
/// `H <= 1`). Its denominator is the mode's, so the weight follows `|Delta_m|` (4.7) over the
/// mode's skirts, which a modal weight placed at the first neglected mode does not reach
/// ((4.8), docs/model.md §6).
///
/// The height comes from the high-frequency gain `a` where it can (`zeta_n = sqrt(a) / 2`,
/// zeros damped 0.5, `a^2 - a + 1 = (2 zeta H)^2`), not from a large `zeta_n`, whose shoulder
/// would lift the weight over the controlled modes: a peak 50 dB high lifts mode 2 by
/// about 0.05 dB instead of 1 to 2 dB. Below `2 zeta H = 1` it is the plain `a = 1`,
/// `zeta_n = zeta H`.
pub fn cover_peaks(
    plant: &DesignPlant,
    base: &StateSpace,
    margin: f64,
    f: &WeightFrequencies,
) -> Result<StateSpace, SynthesisError> {
    let band_top_rad_s = DESIGN_BAND_OVER_NEXT * f.next_rad_s;
    let mut modes: Vec<(f64, f64)> = eigenvalues(&plant.full.a)?
        .iter()
        .filter(|l| l.im > 0.0 && l.norm() > band_top_rad_s)
        .map(|l| (l.norm(), -l.re / l.norm()))
        .collect();
    modes.sort_by(|a, b| a.0.total_cmp(&b.0));
    let freqs_hz: Vec<f64> = modes
        .iter()
        .map(|(w, _)| w / std::f64::consts::TAU)
        .collect();
    let u_full = plant.full.subsystem(&[0], &[0])?;
    let u_reduced = plant.reduced.subsystem(&[0], &[0])?;
    let dm = crate::blade::multiplicative_uncertainty(&u_full, &u_reduced, &freqs_hz)
        .map_err(|e| SynthesisError::Numerical(format!("Delta_m: {e}")))?;
    let mut w = base.clone();
    for (&(wk, zeta), d) in modes.iter().zip(dm) {
        let h = margin * d / FrequencyEvaluator::new(&w)?.response_siso(wk, 0, 0).norm();
        if !(h > 1.0 && h.is_finite() && zeta > 0.0) {
            continue;
        }
        let q = (2.0 * zeta * h).powi(2);
        let (a, zeta_n) = if q > 1.0 {
            let a = 0.5 * (1.0 + (4.0 * q - 3.0).sqrt());
            (a, 0.5 * a.sqrt())
        } else {
            (1.0, zeta * h)
        };
        // a (s^2 + 2 (zeta_n / sqrt a) (w_k / sqrt a) s + w_k^2 / a) over the mode's own poles.
        let peak = WeightFilter::Modal {
            gain: a,
            zeta_num: zeta_n / a.sqrt(),
            zeta_den: zeta,
            omega_num_rad_s: Some(wk / a.sqrt()),
            omega_den_rad_s: Some(wk),
            rolloff_rad_s: None,
            cover_margin: None,
        };
        w = w.series(&weight_ss(&peak, wk, wk)?)?;
    }
    Ok(w)
}

/// `w` with the (4.8) cover peaks of margin `margin` when it is a modal filter (unchanged
/// otherwise).
pub fn with_cover(mut w: WeightFilter, margin: f64) -> WeightFilter {
    if let WeightFilter::Modal { cover_margin, .. } = &mut w {
        *cover_margin = Some(margin);
    }
    w
}

/// The modal (second-order) weight of section 4.2 with gain `gain`: numerator at the last
/// controlled mode `w_last` (damping 0.5), denominator at the first neglected one `w_next`
/// (damping 0.015), rad/s; dampings assumed (the thesis gives none).
pub fn modal_weight(gain: f64, w_last: f64, w_next: f64) -> WeightFilter {
    WeightFilter::Modal {
        gain,
        zeta_num: 0.5,
        zeta_den: 0.015,
        omega_num_rad_s: Some(w_last),
        omega_den_rad_s: Some(w_next),
        rolloff_rad_s: None,
        cover_margin: None,
    }
}

/// Which family of default weights a design uses when its weights are not given.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum WeightSet {
    /// The form of (4.6): Design-1 with the first-order `W_e = k sigma / (s + omega_e)`;
    /// Designs 2 and 3 as in the second-order set ([`thesis_weights`] says why).
    #[default]
    Thesis,
    /// The weights of the project's first round, kept for comparison: Design-1 with a
    /// second-order band `W_e` between the controlled modes ([`second_order_we_weights`]).
    SecondOrderWe,
}

impl WeightSet {
    /// Every set, in the order the app lists them.
    pub const ALL: [Self; 2] = [Self::Thesis, Self::SecondOrderWe];

    /// The id of files and the command line (`thesis`, `second-order-we`).
    pub fn id(self) -> &'static str {
        match self {
            Self::Thesis => "thesis",
            Self::SecondOrderWe => "second-order-we",
        }
    }

    /// The set a method uses when its spec names none: the thesis's forms for the mixed
    /// H2/Hinf design; the second-order set for the Riccati Hinf design, which is not a thesis
    /// controller and with the first-order `W_e` put its loop gain into mode 1 (MR patch
    /// modes 1 / 2 40.2 / 2.4 dB) and gave an unstable discrete loop on the PZT patch.
    pub fn default_for(method: super::DesignMethod) -> Self {
        match method {
            super::DesignMethod::Hinf => Self::SecondOrderWe,
            _ => Self::Thesis,
        }
    }

    /// Parses an id of [`Self::id`].
    pub fn from_id(id: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|s| s.id() == id)
    }
}

/// Default weights of weighting design `design` in the set `set` (see [`thesis_weights`] and
/// [`second_order_we_weights`]).
pub fn default_weights(
    set: WeightSet,
    design: u8,
    w_first: f64,
    w_last: f64,
    w_next: f64,
) -> WeightSpec {
    match set {
        WeightSet::Thesis => thesis_weights(design, w_first, w_last, w_next),
        WeightSet::SecondOrderWe => second_order_we_weights(design, w_first, w_last, w_next),
    }
}

/// DC gain of the first-order performance weight `W_e = k_e sigma / (s + omega_e)` (4.6) of
/// Design-1 (`sigma = omega_e`): 0.27, the MR patch's calibration to Table 5.1 rounded
/// (docs/model.md §6; the thesis gives no number). The presets carry their own calibration.
pub const DEFAULT_WE_GAIN: f64 = 0.27;
/// Corner of the first-order `W_e` relative to the first controlled mode: 1.8, the MR patch's
/// calibration rounded.
pub const DEFAULT_WE_CORNER_OVER_W1: f64 = 1.8;

/// The first-order weight `gain sigma / (s + omega)` of (4.6), (4.12), (4.14) with
/// `sigma = omega` (so `gain` is its DC gain).
pub fn low_pass_weight(gain: f64, omega_rad_s: f64) -> WeightFilter {
    WeightFilter::LowPass {
        gain,
        sigma: omega_rad_s,
        omega_rad_s,
    }
}

/// The thesis's weight forms, placed at `w_first` (first controlled mode), `w_last` (last
/// controlled mode) and `w_next` (first neglected mode), rad/s; gains and dampings assumed
/// (the thesis gives no numbers).
///
/// - Design-1 (4.6): W1, W2 the modal shape from Delta_m, We first order with its corner at
///   [`DEFAULT_WE_CORNER_OVER_W1`] `w_first` and DC gain [`DEFAULT_WE_GAIN`]. W1 has no (4.8)
///   peaks ([`with_cover`] adds them): with them mode 2 is lost on the PZT and MR-filled
///   plants (docs/model.md §6).
/// - Design-2 (4.12): We on u second order (the modal Delta_m shape, gain 1); W1 on y_p and W2
///   on y: the thesis's low-pass form gave unstable controllers, so they keep the
///   second-order performance shape of [`second_order_we_weights`] (a departure, docs/model.md
///   section 6).
/// - Design-3 (4.14): the weights of [`second_order_we_weights`], a departure on two counts
///   (docs/model.md section 6): We stays second order because with the first-order We of
///   (4.14) the mixed controller was not stable on its own (a pole at +2.7 rad/s on the
///   MR-filled blade, -0.4 rad/s on the MR patch; the command clamp has no anti-windup), and
///   W1 on y_p is the modal Delta_m shape rolled off at 3 `w_next` (the thesis's low-pass W1
///   let the PZT design lift modes 4 to 6).
pub fn thesis_weights(design: u8, w_first: f64, w_last: f64, w_next: f64) -> WeightSpec {
    let we = low_pass_weight(DEFAULT_WE_GAIN, DEFAULT_WE_CORNER_OVER_W1 * w_first);
    match design {
        2 | 3 => second_order_we_weights(design, w_first, w_last, w_next),
        _ => WeightSpec {
            we,
            ..second_order_we_weights(1, w_first, w_last, w_next)
        },
    }
}

/// The first round's default weights (normalised plant), kept for comparison, placed at
/// `w_first`, `w_last` and `w_next`, rad/s. Gains and dampings are assumed.
/// - W1, W2 (control effort, Design-1): the modal shape of section 4.2 chosen from Delta_m,
///   numerator at the last controlled mode, denominator at the first neglected one, so the
///   controller rolls off before the neglected modes (no spillover).
/// - We (Design-1 performance on the measurement, assumed): a second-order weight rising
///   between the controlled modes, numerator at `2 w_first` (zeta 1), denominator at `w_last`
///   (zeta 0.5), gain 0.5: about (w_last / 2 w_first)^2 more weight at mode 2 than at mode 1, so
///   both modes are attenuated by similar amounts as in Tables 5.1, 5.3, 5.5 instead of mode 1
///   taking all the loop gain. Measured on the real plants (sensor at 0.7 m): the low-pass
///   performance weight of the first version gave 40 / 11 dB on the MR-filled blade with an unstable
///   controller that drove the magnet into saturation and contact in the simulation, and made
///   Clarabel stop with a NumericalError on the MR-patch and PZT problems; this weight gives
///   stable controllers with gain margin above 3 and solves all three. It rolls off at the
///   first neglected mode (strictly proper, so the Riccati Hinf design applies too).
/// - Design-2 and Design-3: the same two shapes, placed on the signals of (4.11) and (4.13),
///   see the comments in the body.
pub fn second_order_we_weights(design: u8, w_first: f64, w_last: f64, w_next: f64) -> WeightSpec {
    let modal = |gain: f64| modal_weight(gain, w_last, w_next);
    // Second-order performance weight of Design-1 (see above), `gain` assumed per design;
    // with the roll-off at the first neglected mode where the weighted signal has a
    // feedthrough from the noise.
    let performance = |gain: f64, rolloff: bool| WeightFilter::Modal {
        gain,
        zeta_num: 1.0,
        zeta_den: 0.5,
        omega_num_rad_s: Some(2.0 * w_first),
        omega_den_rad_s: Some(w_last),
        rolloff_rad_s: rolloff.then_some(w_next),
        cover_margin: None,
    };
    match design {
        // Design-2 (4.11, Figure 4.3): We on u is the robust-stability / effort weight from
        // Delta_m (the modal shape, gain 1, assumed); W1 on y_p and W2 on y are the
        // performance weights. The thesis's low-pass W1, W2 (4.12) gave unstable controllers
        // (first version); in the spirit of the Design-1 fix they are the second-order
        // performance weight, W1 gain 0.25 and W2 gain 0.5 (assumed: measured on the three
        // blades, Riccati Hinf lifts no mode 3+ by more than 0.1 dB, modes 1/2 about 25/16 dB).
        // W2 filters y = y_p + eps n and so rolls off (finite H2 norm, D21 = 0).
        2 => WeightSpec {
            epsilon: 0.05,
            w1: performance(0.25, false),
            w2: performance(0.5, true),
            we: modal(1.0),
        },
        // Design-3 (4.13, Figure 4.4): the control signal is penalised only in the H2 channel,
        // W2 on u, the modal Delta_m weight of (4.14) (gain 0.5 as in Design-1, assumed). With
        // no control penalty in the Hinf channel, the robust-stability weight must sit there:
        // W1 on y_p (W1 eps T, W1 Tc) is the same modal Delta_m shape (gain 1, assumed;
        // (4.8) |Delta_m| <= |W1|) instead of the low-pass of (4.14), which let the PZT design
        // lift modes 4 to 6 by up to 3 dB or go unstable in discrete time; a roll-off at
        // 3 times the first neglected mode (assumed) keeps it strictly proper. We on y is the
        // second-order performance weight, gain 0.5 (assumed), rolled off (D11 = 0).
        3 => WeightSpec {
            epsilon: 0.05,
            w1: WeightFilter::Modal {
                gain: 1.0,
                zeta_num: 0.5,
                zeta_den: 0.015,
                omega_num_rad_s: Some(w_last),
                omega_den_rad_s: Some(w_next),
                rolloff_rad_s: Some(3.0 * w_next),
                cover_margin: None,
            },
            w2: modal(0.5),
            we: performance(0.5, true),
        },
        _ => WeightSpec {
            epsilon: 0.05,
            w1: modal(0.5),
            w2: modal(0.5),
            we: performance(0.5, true),
        },
    }
}
