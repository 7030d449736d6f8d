//! Designs for the thesis's blades on the real plant assembly (the design service on the
//! scenario presets `assets/presets/*.json`): bounds vs achieved norms, stability
//! (continuous and discrete), per-mode reduction on the full-order model, no spillover,
//! robustness to 12 % added mass, switching LQG.

#![allow(clippy::unwrap_used)] // test helpers

use std::sync::Arc;

use sim_core::lti::{Controller, spectral_abscissa};
use sim_core::scenario::Scenario;
use sim_core::scenario::design::{
    ControllerChoice, ControllerDesign, DesignSource, design, design_plant,
};
use sim_core::scenario::presets::thesis_reduction;
use sim_core::scenario::shipped::{ShippedDesign, shipped_mixed_name};
use sim_core::synthesis::lqg::positive_current;
use sim_core::synthesis::{DesignMethod, check_loop, design_controller};

/// The preset `name` with `method` and weighting `design` (default weights) when given.
fn scenario(name: &str, method: Option<DesignMethod>, design: Option<u8>) -> Scenario {
    let sc = Scenario::preset(name).unwrap();
    if method.is_none() && design.is_none() {
        return sc;
    }
    sc.with_controller(&ControllerChoice::of(
        method.unwrap_or(sc.controller.method),
        design.unwrap_or(sc.controller.design),
    ))
}

/// The design service's design of `sc` made now (no shipped file).
fn live(mut sc: Scenario) -> Arc<ControllerDesign> {
    sc.controller.shipped = None;
    let d = design(&sc).unwrap().unwrap();
    assert_eq!(d.source, DesignSource::Live);
    d
}

/// A shipped design file and its continuous controller `u = K y`.
fn shipped(name: &str) -> (ShippedDesign, sim_core::lti::StateSpace) {
    let d = ShippedDesign::load(name).unwrap();
    let k = d.continuous().unwrap();
    (d, k)
}

fn check_preset(name: &str, method: Option<DesignMethod>, spillover_db: Option<f64>, robust: bool) {
    check_weighting(name, None, method, spillover_db, robust);
}

/// As [`check_preset`], with weighting design `design` (its default weights) when given.
fn check_weighting(
    name: &str,
    design: Option<u8>,
    method: Option<DesignMethod>,
    spillover_db: Option<f64>,
    robust: bool,
) {
    let sc = scenario(name, method, design);
    assert_eq!(sc.controller.reduced_modes, 2);
    let d = live(sc);
    // full order: more modes than the reduced model (below 1 kHz)
    assert!(d.plant.full.nstates() > d.plant.reduced.nstates());
    eprintln!(
        "{name} {:?} design {}: gamma {:.4} >= {:.4}, nu {:.4} >= {:.4}, {:.1} ms, reduction {:?} (thesis {:?})",
        d.method,
        d.design,
        d.gamma_bound,
        d.achieved_hinf,
        d.h2_bound,
        d.achieved_h2,
        d.solve_ms,
        d.gain_reduction_db,
        thesis_reduction(name).map(|t| t.reduction_db)
    );
    if d.gamma_bound.is_finite() {
        assert!(d.achieved_hinf <= d.gamma_bound * 1.001);
    }
    if d.h2_bound.is_finite() {
        assert!(d.achieved_h2 <= d.h2_bound * 1.001);
    }
    assert!(d.discrete_spectral_radius < 1.0);
    let r = &d.gain_reduction_db;
    assert!(
        r[0] > 10.0 && r[1] > 5.0,
        "modes 1, 2 not attenuated: {r:?}"
    );
    if let Some(tol) = spillover_db {
        for x in &r[2..] {
            assert!(x.abs() < tol, "spillover: {r:?}");
        }
    }
    if !robust {
        return;
    }
    // 12 % added mass (the scenario's `-added-mass` preset), design unchanged.
    let heavy = Scenario::preset(&format!("{name}-added-mass")).unwrap();
    assert!(heavy.blade.added_mass_fraction > 0.0);
    let hp = design_plant(&heavy).unwrap();
    let rh = check_loop(&hp, &d.continuous, &d.discrete)
        .unwrap_or_else(|e| panic!("with 12 % added mass: {e}"))
        .gain_reduction_db;
    eprintln!("  +12 % mass: {rh:?}");
    assert!(rh[0] > 6.0 && rh[1] > 3.0, "{rh:?}");
}

#[test]
fn mr_patch_mixed() {
    check_preset("mr-patch-h2hinf", None, Some(1.0), true);
}

#[test]
fn pzt_patch_mixed() {
    check_preset("pzt-patch-h2hinf", None, Some(1.0), true);
}

#[test]
fn mr_filled_mixed() {
    check_preset("mr-filled-h2hinf", None, Some(1.0), true);
}

#[test]
fn riccati_hinf_designs() {
    // Known gap: the (more aggressive, near-optimal) Riccati design of the PZT blade lifts
    // mode 5 by 2.1 dB; the mixed designs the presets use stay within 1 dB.
    for (name, tol) in [
        ("mr-patch-h2hinf", 1.0),
        ("pzt-patch-h2hinf", 3.0),
        ("mr-filled-h2hinf", 1.0),
    ] {
        check_preset(name, Some(DesignMethod::Hinf), Some(tol), true);
    }
}

const BLADES: [&str; 3] = ["mr-patch-h2hinf", "pzt-patch-h2hinf", "mr-filled-h2hinf"];

#[test]
fn design2_and_design3_riccati_on_every_blade() {
    // Default weights of Design-2 (4.11) and Design-3 (4.13): stable on the full-order plant
    // (continuous and discrete), modes 1 and 2 attenuated, modes 3+ within 1 dB, robust to
    // the 12 % added mass.
    for name in BLADES {
        for design in [2, 3] {
            check_weighting(
                name,
                Some(design),
                Some(DesignMethod::Hinf),
                Some(1.0),
                true,
            );
        }
    }
}

#[test]
fn design2_mixed_mr_filled() {
    // One LMI solve. (Known gap: on the PZT blade the mixed Design-2 lifts modes 4 and 5 by
    // about 4 dB; the Riccati Design-2 stays within 1 dB there.)
    check_weighting("mr-filled-h2hinf", Some(2), None, Some(1.0), false);
}

#[test]
fn design3_mixed_mr_filled() {
    check_weighting("mr-filled-h2hinf", Some(3), None, Some(1.0), false);
}

#[test]
fn a_design_that_destabilises_the_full_order_plant_is_an_error() {
    // Design-3 with the thesis's low-pass W1 (4.14) instead of the modal Delta_m weight: on
    // the PZT blade the Riccati controller's discrete closed loop is unstable; the design must
    // be refused with an `Unstable` error, not returned.
    use sim_core::synthesis::{SynthesisError, WeightFilter, WeightSet, default_weights};
    let sc = scenario("pzt-patch-h2hinf", Some(DesignMethod::Hinf), Some(3));
    let plant = design_plant(&sc).unwrap();
    let d = design_controller(&plant, &sc.controller).unwrap();
    let mut spec = sc.controller.clone();
    let w = |i: usize| 2.0 * std::f64::consts::PI * d.mode_freqs_hz[i];
    let mut ws = default_weights(WeightSet::Thesis, 3, w(0), w(1), w(2));
    ws.w1 = WeightFilter::LowPass {
        gain: 1.0,
        sigma: 1.3 * w(1),
        omega_rad_s: 1.3 * w(1),
    };
    spec.weights = Some(ws);
    match design_controller(&plant, &spec) {
        Err(SynthesisError::Unstable(msg)) => assert!(msg.contains("unstable"), "{msg}"),
        Err(e) => panic!("expected an Unstable error, got {e}"),
        Ok(d) => panic!("unstable design returned: {:?}", d.gain_reduction_db),
    }
}

#[test]
fn every_mixed_preset_runs_a_checked_shipped_design() {
    // Every preset using `mixed` names a shipped design (the page starts without waiting for
    // its design worker) that passes the full-order stability check on its own plant.
    let mut n = 0;
    for name in Scenario::preset_names() {
        let sc = Scenario::preset(name).unwrap();
        let spec = &sc.controller;
        if spec.method != DesignMethod::Mixed {
            continue;
        }
        let shipped = spec
            .shipped
            .as_deref()
            .unwrap_or_else(|| panic!("{name}: no shipped"));
        assert!(
            ShippedDesign::load(shipped).is_ok(),
            "{name}: {shipped} not embedded"
        );
        let d = design(&sc).unwrap().unwrap();
        assert_eq!(
            d.source,
            DesignSource::Shipped(shipped.to_owned()),
            "{name}"
        );
        n += 1;
    }
    assert!(n >= 10, "only {n} mixed presets");
}

#[test]
fn a_controller_switched_to_a_shipped_design_reports_the_weights_it_was_made_with() {
    // From another method to mixed Design d a blade runs its shipped design: its weights are
    // then the ones in the file (the preset's calibrated ones for Design-1, the defaults for 2
    // and 3), not defaults beside a calibrated controller.
    for preset in BLADES {
        let other = scenario(preset, Some(DesignMethod::Hinf), None);
        for d in 1..=3u8 {
            let sc = other.with_controller(&ControllerChoice::of(DesignMethod::Mixed, d));
            let name = shipped_mixed_name(preset, d);
            assert_eq!(sc.controller.shipped.as_deref(), Some(name.as_str()));
            let design = design(&sc).unwrap().unwrap();
            assert_eq!(design.source, DesignSource::Shipped(name.clone()));
            let (file, _) = shipped(&name);
            let stored: sim_core::synthesis::WeightSpec =
                serde_json::from_value(file.rest["weights"]["spec"].clone()).unwrap();
            assert_eq!(design.weights, Some(stored), "{name}");
        }
    }
}

#[test]
fn shipped_designs_2_and_3_stabilise_and_attenuate_on_the_full_order_plant() {
    // The web app runs mixed Designs 2 and 3 from these files without waiting for its design
    // worker.
    // Recomputed here on the full-order plant, independently of the numbers in the file.
    for preset in BLADES {
        let plant = design_plant(&Scenario::preset(preset).unwrap()).unwrap();
        for design in [2u8, 3] {
            let name = shipped_mixed_name(preset, design);
            let (v, k) = shipped(&name);
            assert_eq!(v.design, design, "{name}");
            assert_eq!(v.method, DesignMethod::Mixed, "{name}");
            let red = check_loop(&plant, &k, &v.discrete().unwrap())
                .unwrap_or_else(|e| panic!("{name}: {e}"))
                .gain_reduction_db;
            let stored: Vec<f64> = v.rest["gain_reduction_db"]
                .as_array()
                .unwrap()
                .iter()
                .map(|x| x.as_f64().unwrap())
                .collect();
            assert_eq!(red.len(), stored.len(), "{name}");
            for (a, b) in red.iter().zip(&stored) {
                assert!((a - b).abs() < 0.01, "{name}: {red:?} vs file {stored:?}");
            }
            assert!(red[0] > 20.0 && red[1] > 10.0, "{name}: modes 1/2 {red:?}");
            // No spillover: with W1 sized to (4.8) the PZT patch's Design-2 no longer lifts
            // mode 4 (2.3 dB with the fixed default gain).
            assert!(
                red[2..].iter().all(|r| *r > -1.0),
                "{name}: spillover {red:?}"
            );
            // Achieved norms at their bounds, to the solver's tolerance (the PZT Design-3
            // reconstruction lands 3e-6 above it).
            let num = |x: Option<f64>| x.unwrap();
            assert!(
                num(v.achieved_hinf) <= num(v.gamma_bound) * (1.0 + 1e-5),
                "{name}"
            );
            assert!(
                num(v.achieved_h2) <= num(v.h2_bound) * (1.0 + 1e-5),
                "{name}"
            );
        }
    }
}

#[test]
fn shipped_controllers_are_stable_so_the_clamp_cannot_wind_up() {
    // The command clamp (the driver range, scenario::design::make) has no
    // anti-windup; that is safe only for controllers that are stable on their own.
    let mut names: Vec<String> = BLADES
        .iter()
        .flat_map(|p| (1..=3).map(move |d| shipped_mixed_name(p, d)))
        .collect();
    names.push("mr-filled-switching-lqg.lqg".into());
    for name in names {
        let (_, k) = shipped(&name);
        // The slowest shipped poles are those of the calibrated Design-1 controllers (PZT
        // -1.5 rad/s, MR-filled -1.6 rad/s): a wound-up state decays within seconds.
        let abscissa = spectral_abscissa(&k.a);
        assert!(
            abscissa < -1.0,
            "{name}: controller pole at Re = {abscissa} rad/s"
        );
    }
}

#[test]
fn a_shipped_design_is_refused_on_a_plant_it_does_not_stabilise() {
    // The PZT design (volts per metre, gains about 1e3 times the MR patch's amps per metre)
    // named as the shipped design of the MR-patch scenario: the check must refuse it and the
    // controller is designed live instead (Riccati Hinf here, to keep the test fast).
    let mut sc = Scenario::preset("mr-patch-h2hinf").unwrap();
    sc.controller.shipped = Some("pzt-patch-h2hinf.mixed".into());
    sc.controller.method = DesignMethod::Hinf;
    let plant = design_plant(&sc).unwrap();
    let (v, k) = shipped("pzt-patch-h2hinf.mixed");
    assert!(
        check_loop(&plant, &k, &v.discrete().unwrap()).is_err(),
        "the PZT design stabilises the MR patch"
    );
    let d = design(&sc).unwrap().unwrap();
    assert_eq!(d.source, DesignSource::Live);
    assert!(
        d.note
            .as_deref()
            .is_some_and(|n| n.contains("pzt-patch-h2hinf.mixed")),
        "{:?}",
        d.note
    );
}

#[test]
fn lqg_design_and_switching() {
    check_preset("mr-filled-switching-lqg", None, Some(1.0), true);
    let d = design(&Scenario::preset("mr-filled-switching-lqg").unwrap())
        .unwrap()
        .unwrap();
    assert!(
        d.positive_current,
        "zero bias: the positive-current algorithm"
    );
    let mut k = d.controller().unwrap();
    assert!((k.dt_s() - 1.0 / 2000.0).abs() < 1e-12);
    let mut any_pos = false;
    for i in 0..4000 {
        let y = 1e-3 * (2.0 * std::f64::consts::PI * 6.3 * i as f64 / 2000.0).sin();
        let u = k.step(y);
        assert!(u >= 0.0 && u.is_finite(), "negative current {u}");
        any_pos |= u > 0.0;
    }
    assert!(any_pos, "the switching controller never pulled");
}

#[test]
fn positive_current_cases_equal_clipped_command() {
    for &(pd, pv) in &[
        (1.0, 2.0),
        (2.0, -1.0),
        (1.0, -2.0),
        (-1.0, -2.0),
        (-2.0, 1.0),
        (-1.0, 2.0),
        (0.0, 0.0),
    ] {
        let (case, u) = positive_current(pd, pv);
        assert_eq!(u, (-pd - pv).max(0.0), "case {case} for {pd}, {pv}");
    }
    assert_eq!(positive_current(1.0, 2.0).0, 0);
    assert_eq!(positive_current(2.0, -1.0).0, 1);
    assert_eq!(positive_current(-1.0, -2.0).0, 2);
    assert_eq!(positive_current(-2.0, 1.0).0, 3);
}

#[test]
fn every_preset_runs_a_thesis_controller_that_attenuates() {
    // The thesis presets run the thesis's controllers (mixed H2/Hinf or switching LQG), not
    // the built-in velocity feedback, and they reduce the sensor RMS in the nonlinear
    // simulation (magnet square law, pull only, coil lag, saturation, contact) by a clear
    // margin.
    use sim_core::sim::Recorder;
    for name in Scenario::preset_names() {
        let sc = Scenario::preset(name).unwrap();
        let spec = &sc.controller;
        let want = if name.contains("lqg") {
            DesignMethod::Lqg
        } else {
            DesignMethod::Mixed
        };
        assert_eq!(spec.method, want, "{name}");
        assert!((sc.sensor.position_m - 0.7).abs() < 1e-12, "{name}");
        let (sim, mut state) = sc.build().unwrap();
        let n = (sc.duration_s / sim.plant_dt_s()).round() as u64;
        let mut rec = Recorder::new(sim.plant_dt_s(), 100.0, 1000);
        sim.run_steps(&mut state, n, &mut rec);
        let m = rec.metrics();
        eprintln!("{name}: {:.2} dB", m.reduction_db);
        assert!(m.stable, "{name}: {m:?}");
        assert!(m.reduction_db > 5.0, "{name}: {m:?}");
    }
}

#[test]
fn square_law_lqg_realises_the_linear_force_and_respects_its_limit() {
    let sc = Scenario::preset("mr-filled-switching-lqg").unwrap();
    let plant = design_plant(&sc).unwrap();
    let d = design_controller(&plant, &sc.controller).unwrap();
    let lin = d.lqg.clone().unwrap();
    let mut a = lin.clone();
    let mut b = lin.clone().with_square_law(2.0);
    let mut c = lin.with_square_law(2.0).with_max_command(0.5);
    let mut pulled = 0;
    for i in 0..4000 {
        let y = 1e-3 * (2.0 * std::f64::consts::PI * 6.3 * i as f64 / 2000.0).sin();
        let u = a.step(y);
        let cur = b.step(y);
        // force k i^2 / g^2 = (2 k i_d / g^2) u: i^2 = 2 i_d u (same estimator trajectory)
        assert!(
            (cur * cur - 4.0 * u).abs() <= 1e-9 * (1.0 + u.abs()),
            "{cur} vs {u}"
        );
        let lim = c.step(y);
        assert!((0.0..=0.5).contains(&lim), "{lim}");
        pulled += usize::from(cur > 0.5);
    }
    assert!(pulled > 0, "the limit was never reached");
}

#[test]
fn mr_patch_design1_with_w1_covering_delta_m_over_the_full_band() {
    // The calibrated weights with W1's (4.8) peaks at the neglected modes (docs/model.md §6):
    // (4.8) then holds over the full-order band, and Table 5.1 is still met within 3 dB.
    use sim_core::synthesis::{weights::DEFAULT_COVER_MARGIN, with_cover};
    let name = "mr-patch-h2hinf";
    let mut sc = Scenario::preset(name).unwrap();
    let w = sc.controller.weights.as_mut().unwrap();
    w.w1 = with_cover(w.w1, DEFAULT_COVER_MARGIN);
    let d = live(sc);
    let c = d.delta_m_cover().unwrap().unwrap();
    assert!(c.full_band.holds && c.design_band.holds, "{c:?}");
    // W1 grew by two states per covered mode (modes 4 to 6 of the MR patch).
    let w1 = &d.weights_state_space().unwrap()[0];
    assert_eq!(w1.nstates(), 8);
    let r = &d.gain_reduction_db;
    let t = thesis_reduction(name).unwrap().reduction_db;
    eprintln!("{name} with the (4.8) peaks: {r:?}, {:.0} ms", d.solve_ms);
    assert!(
        (r[0] - t[0]).abs() < 3.0 && (r[1] - t[1]).abs() < 3.0,
        "{r:?}"
    );
    assert!(r[2..].iter().all(|x| x.abs() < 1.0), "spillover: {r:?}");
    assert!(d.discrete_spectral_radius < 1.0);
    let heavy = design_plant(&Scenario::preset(&format!("{name}-added-mass")).unwrap()).unwrap();
    let rh = check_loop(&heavy, &d.continuous, &d.discrete)
        .unwrap()
        .gain_reduction_db;
    assert!(rh[0] > 6.0 && rh[1] > 3.0, "{rh:?}");
}

#[test]
fn the_lumped_mr_patch_with_the_peaks_designs_in_a_rescaled_time() {
    // With W1's (4.8) peaks the lumped plant's LMI fails as built (Clarabel NumericalError)
    // and solves in a rescaled time (synthesis::lmi, docs/model.md §6).
    use sim_core::scenario::StructuralModel;
    use sim_core::synthesis::{weights::DEFAULT_COVER_MARGIN, with_cover};
    let mut sc = Scenario::preset("mr-patch-h2hinf").unwrap();
    sc.blade.model = StructuralModel::Lumped;
    sc.blade.elements = 7;
    let w = sc.controller.weights.as_mut().unwrap();
    w.w1 = with_cover(w.w1, DEFAULT_COVER_MARGIN);
    let d = live(sc);
    assert!(d.delta_m_cover().unwrap().unwrap().full_band.holds);
    assert!(d.achieved_hinf <= d.gamma_bound * 1.001);
    assert!(d.achieved_h2 <= d.h2_bound * 1.001);
    let r = &d.gain_reduction_db;
    eprintln!(
        "lumped MR patch with the peaks: {r:?}, {:.0} ms",
        d.solve_ms
    );
    assert!(r[0] > 30.0 && r[1] > 5.0, "{r:?}");
    assert!(r[2..].iter().all(|x| x.abs() < 1.0), "spillover: {r:?}");
    assert!(d.discrete_spectral_radius < 1.0);
}

#[test]
fn every_shipped_design_has_a_small_gain_certificate_below_one() {
    // Issue 29: max |Delta_m T| from 0.1 Hz to the highest modelled mode, the exact robust
    // stability condition against the neglected modes that (4.8) over-bounds.
    let mut seen = Vec::new();
    for preset in BLADES {
        for d in 1..=3u8 {
            let sc = scenario(preset, Some(DesignMethod::Mixed), Some(d));
            let design = design(&sc).unwrap().unwrap();
            assert!(
                matches!(design.source, DesignSource::Shipped(_)),
                "{preset} {d}"
            );
            let m = design.small_gain_margin().unwrap();
            assert!(
                m > 0.0 && m < 1.0,
                "{preset} Design-{d}: max |Delta_m T| = {m}"
            );
            seen.push(m);
        }
    }
    // The certificate is not a constant: the designs differ.
    assert!(
        seen.iter().copied().fold(0.0, f64::max) > 1.5 * seen.iter().copied().fold(1.0, f64::min),
        "{seen:?}"
    );
}
