//! (4.8) `|Delta_m(jw)| <= |W1(jw)|`: the check itself, the presets' calibrated weights over the
//! design band, and with the cover peaks over the full-order model's band.

#![allow(clippy::unwrap_used)] // test helpers

use nalgebra::DMatrix;
use sim_core::lti::StateSpace;
use sim_core::scenario::Scenario;
use sim_core::scenario::design::design_plant;
use sim_core::synthesis::delta_m_cover;

fn gain(k: f64) -> StateSpace {
    StateSpace::new(
        DMatrix::zeros(0, 0),
        DMatrix::zeros(0, 1),
        DMatrix::zeros(1, 0),
        DMatrix::from_element(1, 1, k),
        None,
    )
    .unwrap()
}

#[test]
fn the_check_finds_the_worst_ratio_of_a_constant_weight() {
    // With W = k constant the worst ratio is max |Delta_m| / k: scaling k scales it exactly.
    let sc = Scenario::preset("mr-patch-h2hinf").unwrap();
    let plant = design_plant(&sc).unwrap();
    let one = delta_m_cover(&plant, &gain(1.0)).unwrap();
    let ten = delta_m_cover(&plant, &gain(10.0)).unwrap();
    for (a, b) in [
        (one.design_band, ten.design_band),
        (one.full_band, ten.full_band),
    ] {
        assert!((a.worst_ratio / b.worst_ratio - 10.0).abs() < 1e-9);
        assert_eq!(a.worst_at_hz, b.worst_at_hz);
    }
    // Delta_m peaks at a neglected resonance, above the reduced model's modes.
    assert!(one.full_band.worst_at_hz > 100.0, "{:?}", one.full_band);
    let big = delta_m_cover(&plant, &gain(2.0 * one.full_band.worst_ratio)).unwrap();
    assert!(big.full_band.holds && big.design_band.holds);
    assert!(!one.full_band.holds);
}

#[test]
fn the_default_weights_cover_delta_m_over_the_design_band() {
    for name in ["mr-patch-h2hinf", "pzt-patch-h2hinf", "mr-filled-h2hinf"] {
        let sc = Scenario::preset(name).unwrap();
        let d = sim_core::scenario::design::design(&sc).unwrap().unwrap();
        let c = d.delta_m_cover().unwrap().unwrap();
        assert!(
            c.design_band.holds,
            "{name}: |Delta_m| / |W1| = {:.3} at {:.1} Hz",
            c.design_band.worst_ratio, c.design_band.worst_at_hz
        );
    }
}

#[test]
fn the_thesis_form_defaults_of_every_design_cover_delta_m_over_the_design_band() {
    // A scenario without weights gets the thesis-form defaults with the robust weight raised
    // to 1.1 |Delta_m| where its fixed gain falls short, and left alone where it covers.
    use sim_core::synthesis::weights::{DEFAULT_DESIGN_BAND_MARGIN, thesis_weights};
    use sim_core::synthesis::{WeightSpec, resolved_weights, weights_state_space};
    let mut raised = 0;
    for name in ["mr-patch-h2hinf", "pzt-patch-h2hinf", "mr-filled-h2hinf"] {
        let plant = design_plant(&Scenario::preset(name).unwrap()).unwrap();
        for design in 1..=3u8 {
            let mut spec = Scenario::preset(name).unwrap().controller;
            spec.weights = None;
            spec.design = design;
            let (w, f) = resolved_weights(&plant, &spec).unwrap();
            let i = WeightSpec::robust_index(design);
            let ratio = |w: &WeightSpec| {
                let ss = weights_state_space(&plant, w, &f).unwrap();
                delta_m_cover(&plant, &ss[i])
                    .unwrap()
                    .design_band
                    .worst_ratio
            };
            let fixed = thesis_weights(design, f.first_rad_s, f.last_rad_s, f.next_rad_s);
            let (before, after) = (ratio(&fixed), ratio(&w));
            if before * DEFAULT_DESIGN_BAND_MARGIN > 1.0 {
                raised += 1;
                assert!(
                    (after * DEFAULT_DESIGN_BAND_MARGIN - 1.0).abs() < 1e-9,
                    "{name} design {design}: {before} -> {after}"
                );
            } else {
                assert_eq!(
                    w, fixed,
                    "{name} design {design}: a covering weight changed"
                );
            }
        }
    }
    // The fixed gains miss (4.8) on some blades (the PZT patch's Design-2 by 2.1 times).
    assert!(raised >= 3, "only {raised} defaults raised");
}

#[test]
fn the_presets_weights_with_their_peaks_cover_delta_m_over_the_full_band() {
    use sim_core::synthesis::{
        WeightFilter, resolved_weights, weights::DEFAULT_COVER_MARGIN, weights_state_space,
        with_cover,
    };
    for name in ["mr-patch-h2hinf", "pzt-patch-h2hinf", "mr-filled-h2hinf"] {
        let sc = Scenario::preset(name).unwrap();
        let plant = design_plant(&sc).unwrap();
        let (mut w, f) = resolved_weights(&plant, &sc.controller).unwrap();
        w.w1 = with_cover(w.w1, DEFAULT_COVER_MARGIN);
        assert!(matches!(
            w.w1,
            WeightFilter::Modal {
                cover_margin: Some(_),
                ..
            }
        ));
        let [w1, ..] = weights_state_space(&plant, &w, &f).unwrap();
        let c = delta_m_cover(&plant, &w1).unwrap();
        assert!(
            c.full_band.holds && c.design_band.holds,
            "{name}: full band {:?}",
            c.full_band
        );
        // Without its peaks the same weight leaves the neglected modes uncovered.
        let bare =
            sim_core::synthesis::genplant::weight_ss(&w.w1, f.last_rad_s, f.next_rad_s).unwrap();
        let b = delta_m_cover(&plant, &bare).unwrap();
        assert!(
            !b.full_band.holds && b.full_band.worst_ratio > 50.0,
            "{name}: {b:?}"
        );
        // Two states per covered mode: the modes above 1.5 times the first neglected one.
        assert!(
            w1.nstates() >= bare.nstates() + 4,
            "{name}: {}",
            w1.nstates()
        );
    }
}
