//! The thesis's figures made by the model: each figure's data is what the model computes.
#![allow(clippy::unwrap_used)] // test helpers: a failed unwrap is a failed test

use sim_core::figures::{self, Figure, Panel, Series};
use sim_core::lti::natural_frequencies_rad_s;
use sim_core::scenario::Scenario;
use sim_core::scenario::design::design_plant;

fn fig(id: &str) -> Figure {
    figures::figure(id).unwrap_or_else(|e| panic!("{e}"))
}

fn series<'a>(p: &'a Panel, name: &str) -> &'a Series {
    p.series
        .iter()
        .find(|s| s.name == name)
        .unwrap_or_else(|| panic!("{}: no series {name}", p.title))
}

fn modes_hz(preset: &str) -> Vec<f64> {
    let sc = Scenario::preset(preset).unwrap();
    natural_frequencies_rad_s(&design_plant(&sc).unwrap().full.a)
        .unwrap()
        .iter()
        .map(|w| w / std::f64::consts::TAU)
        .collect()
}

/// The abscissa of the largest ordinate of `s` within `band`.
fn argmax_in(s: &Series, band: [f64; 2]) -> f64 {
    s.x.iter()
        .zip(&s.y)
        .filter(|(x, _)| **x >= band[0] && **x <= band[1])
        .max_by(|a, b| a.1.total_cmp(b.1))
        .map(|(x, _)| *x)
        .unwrap()
}

fn rms(v: &[f64]) -> f64 {
    let m = v.iter().sum::<f64>() / v.len() as f64;
    (v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / v.len() as f64).sqrt()
}

#[test]
fn every_listed_figure_is_made_with_data() {
    let all = figures::all_figures();
    assert_eq!(all.len(), figures::ids().len());
    for f in &all {
        let f = f.as_ref().unwrap_or_else(|e| panic!("{e}"));
        assert!(!f.panels.is_empty() && !f.ours.is_empty(), "{}", f.id);
        for p in &f.panels {
            assert!(!p.series.is_empty(), "{} {}", f.id, p.title);
            for s in &p.series {
                assert_eq!(s.x.len(), s.y.len(), "{} {}", f.id, s.name);
                assert!(!s.x.is_empty(), "{} {} {}", f.id, p.title, s.name);
                assert!(s.y.iter().all(|v| v.is_finite()), "{} {}", f.id, s.name);
            }
        }
    }
    assert!(figures::figure("9.9").is_err());
}

#[test]
fn the_spectra_peak_at_the_plants_modes_and_control_lowers_mode_1() {
    for (id, preset) in [
        ("5.7", "mr-patch-h2hinf"),
        ("5.16", "pzt-patch-h2hinf"),
        ("5.25", "mr-filled-h2hinf"),
        ("5.32", "mr-filled-switching-lqg"),
    ] {
        let f = fig(id);
        let m = modes_hz(preset);
        let b = &f.panels[1];
        let (u, c) = (series(b, "uncontrolled"), series(b, "controlled"));
        for &fk in &m[..2] {
            let peak = argmax_in(u, [0.85 * fk, 1.15 * fk]);
            assert!(
                (peak / fk - 1.0).abs() < 0.03,
                "{id}: peak {peak} Hz, mode {fk} Hz"
            );
        }
        let top = |s: &Series| {
            s.x.iter()
                .zip(&s.y)
                .filter(|(x, _)| (**x / m[0] - 1.0).abs() < 0.15)
                .map(|(_, y)| *y)
                .fold(f64::NEG_INFINITY, f64::max)
        };
        assert!(
            top(u) - top(c) > 5.0,
            "{id}: mode 1 {} vs {} dB",
            top(u),
            top(c)
        );
    }
}

#[test]
fn repeated_control_switches_the_coil_between_its_bias_and_the_command() {
    // Figure 5.10 b): the MR patch's coil at the 2 A bias while control is off (2 s on,
    // 2 s off from 8 s), varying while on; 5.34 b): the switching LQG's current is never
    // negative and 0 A while off.
    for (id, bias_a) in [("5.10", 2.0), ("5.34", 0.0)] {
        let s = &fig(id).panels[1].series[0];
        let (mut off, mut on) = (Vec::new(), Vec::new());
        for (t, i) in s.x.iter().zip(&s.y) {
            let phase = (t - figures::SWITCH_ON_S).rem_euclid(4.0);
            if *t < figures::SWITCH_ON_S - 0.01 || (phase > 2.05 && phase < 3.95) {
                off.push(*i);
            } else if phase > 0.05 && phase < 1.95 && *t > figures::SWITCH_ON_S {
                on.push(*i);
            }
        }
        assert!(
            off.iter().all(|i| (i - bias_a).abs() < 1e-6),
            "{id}: {off:?}"
        );
        assert!(on.iter().any(|i| (i - bias_a).abs() > 1e-3), "{id}");
        assert!(s.y.iter().all(|i| *i >= 0.0), "{id}");
    }
}

#[test]
fn time_histories_show_the_control_lowering_the_tip_vibration() {
    for id in ["5.8", "5.17", "5.26", "5.33", "5.36", "5.11"] {
        let a = &fig(id).panels[0];
        let after = |name: &str| {
            let s = series(a, name);
            let v: Vec<f64> =
                s.x.iter()
                    .zip(&s.y)
                    .filter(|(t, _)| **t > figures::SWITCH_ON_S + 1.0)
                    .map(|(_, y)| *y)
                    .collect();
            rms(&v)
        };
        let (c, u) = (after("controlled"), after("uncontrolled twin"));
        assert!(c < 0.8 * u, "{id}: controlled {c} mm, twin {u} mm");
    }
    // Figure 5.4: more vibration at 19 deg than at 17.2 deg
    let f = fig("5.4");
    let r = |p: &Panel| rms(&p.series[0].y);
    assert!(r(&f.panels[1]) > 1.2 * r(&f.panels[0]));
}

#[test]
fn static_figures_are_the_models_laws() {
    // Figure 2.7: shapes clamped at the root, normalised at the tip, at the model's frequencies.
    let f = fig("2.7");
    for p in &f.panels {
        for s in &p.series {
            assert!(s.y[0].abs() < 1e-9 && (s.y.last().unwrap() - 1.0).abs() < 1e-9);
        }
    }
    assert!(f.panels[0].series[0].name.contains("Hz"));
    // Figure 3.6: the force rises with the current and falls with the gap; the MR patch's
    // magnet gives Table 3.1's 2 A force at 1 mm (0.61 N load-cell column, within 5 %).
    let f = fig("3.6");
    let a = &f.panels[0].series[0];
    assert!(a.y.windows(2).all(|w| w[1] > w[0]));
    let at_2a =
        a.x.iter()
            .zip(&a.y)
            .find(|(i, _)| (**i - 2.0).abs() < 1e-9)
            .unwrap()
            .1;
    assert!(*at_2a > 0.3 && *at_2a < 1.5, "{at_2a} N");
    for s in &f.panels[1].series {
        assert!(s.y.windows(2).all(|w| w[1] < w[0]), "{}", s.name);
    }
    // Figures 4.8, 4.10: (4.8) |Delta_m| <= |W1| over the design band (to 1.5 times the first
    // neglected mode), the shipped calibrated weights; 4.8 is the MR-filled blade (section
    // 4.4), 4.10 the MR patch (section 4.5).
    for (id, preset) in [("4.8", "mr-filled-h2hinf"), ("4.10", "mr-patch-h2hinf")] {
        let made = fig(id);
        let blade = if id == "4.8" { "MR-filled" } else { "MR patch" };
        assert!(
            made.thesis_shows.contains(blade),
            "{id}: {}",
            made.thesis_shows
        );
        let p = &made.panels[0];
        let (dm, w1) = (series(p, "|Delta_m|"), series(p, "|W1|"));
        let f_next = modes_hz(preset)[2];
        for ((f, d), w) in dm.x.iter().zip(&dm.y).zip(&w1.y) {
            if *f <= 1.5 * f_next {
                assert!(d <= &(w + 0.05), "{id}: {d} dB above {w} dB at {f} Hz");
            }
        }
    }
    // Figure 5.23: ours against the thesis's 6.31 W and 2.26 W, the MR patch above the PZT.
    let p = &fig("5.23").panels[0];
    assert!(p.bars);
    assert_eq!(series(p, "MR patch, thesis").y, vec![6.31]);
    assert_eq!(series(p, "PZT patch, thesis").y, vec![2.26]);
    assert!(series(p, "MR patch, ours").y[0] > series(p, "PZT patch, ours").y[0]);
}

/// Values of `s` during the off-phases of a 2 s on / 2 s off cycle from `start_s` (margins of
/// 50 ms at the switches), and during the on-phases.
fn by_phase(s: &Series, start_s: f64) -> (Vec<f64>, Vec<f64>) {
    let (mut off, mut on) = (Vec::new(), Vec::new());
    for (t, y) in s.x.iter().zip(&s.y) {
        let phase = (t - start_s).rem_euclid(4.0);
        if *t < start_s - 0.05 || (phase > 2.05 && phase < 3.95) {
            off.push(*y);
        } else if *t > start_s && phase > 0.05 && phase < 1.95 {
            on.push(*y);
        }
    }
    (off, on)
}

#[test]
fn the_responses_and_runs_of_the_other_figures_are_the_models() {
    // 2.2: the open-loop responses peak at the design plants' first modes.
    let f = fig("2.2");
    for (name, preset) in [
        ("MR patch (hollow blade)", "mr-patch-h2hinf"),
        ("MR filled", "mr-filled-h2hinf"),
    ] {
        let m = modes_hz(preset);
        let peak = argmax_in(series(&f.panels[0], name), [0.8 * m[0], 1.2 * m[0]]);
        assert!(
            (peak / m[0] - 1.0).abs() < 0.01,
            "{name}: {peak} vs {}",
            m[0]
        );
    }
    // 2.4: the same on the 7-element lumped model, at its own (lower) first modes.
    let f = fig("2.4");
    for (name, preset) in [
        ("MR patch (hollow blade)", "mr-patch-h2hinf"),
        ("MR filled", "mr-filled-h2hinf"),
    ] {
        let mut sc = Scenario::preset(preset).unwrap();
        sc.blade.model = sim_core::scenario::StructuralModel::Lumped;
        let f1 = natural_frequencies_rad_s(&design_plant(&sc).unwrap().full.a).unwrap()[0]
            / std::f64::consts::TAU;
        assert!(f1 < modes_hz(preset)[0], "{name}: lumped {f1} Hz");
        let peak = argmax_in(series(&f.panels[0], name), [0.8 * f1, 1.2 * f1]);
        assert!((peak / f1 - 1.0).abs() < 0.01, "{name}: {peak} vs {f1}");
    }
    // 3.8: the coil held at each constant current.
    for s in &fig("3.8").panels[1].series {
        let i: f64 = s.name.trim_end_matches(" A").parse().unwrap();
        assert!(s.y.iter().all(|y| (y - i).abs() < 1e-9), "{}", s.name);
    }
    // 4.6, 4.7: Designs 1 to 3; each closed loop lowers the MR patch's mode 1 by > 10 dB.
    assert_eq!(fig("4.6").panels[0].series.len(), 3);
    let p = &fig("4.7").panels[0];
    let m1 = modes_hz("mr-patch-h2hinf")[0];
    let top = |s: &Series| {
        s.x.iter()
            .zip(&s.y)
            .filter(|(x, _)| (**x / m1 - 1.0).abs() < 0.15)
            .map(|(_, y)| *y)
            .fold(f64::NEG_INFINITY, f64::max)
    };
    for n in 1..=3 {
        let c = series(p, &format!("Design-{n}"));
        assert!(top(series(p, "open loop")) - top(c) > 10.0, "Design-{n}");
    }
    // 4.9, 4.11: the closed loop's mode-1 peak is lower by the design's gain reduction (the
    // figure's numbers; 1.5 dB for the frequency grid).
    for id in ["4.9", "4.11"] {
        let f = fig(id);
        let said: f64 = f.ours.split_whitespace().nth(5).unwrap().parse().unwrap();
        let b = &f.panels[1];
        // 4.9 is the MR-filled blade's loop (section 4.4), 4.11 the MR patch's (section 4.5).
        let m = if id == "4.11" {
            m1
        } else {
            modes_hz("mr-filled-h2hinf")[0]
        };
        let peak = |s: &Series| {
            s.x.iter()
                .zip(&s.y)
                .filter(|(x, _)| (**x / m - 1.0).abs() < 0.15)
                .map(|(_, y)| *y)
                .fold(f64::NEG_INFINITY, f64::max)
        };
        let drop = peak(series(b, "open loop")) - peak(series(b, "closed loop"));
        assert!((drop - said).abs() < 1.5, "{id}: {drop} dB vs {said} dB");
    }
    // 5.9, 5.18: repeated control lowers the tip in the on-phases.
    for id in ["5.9", "5.18"] {
        let p = &fig(id).panels[0];
        let (_, c_on) = by_phase(series(p, "controlled"), figures::SWITCH_ON_S);
        let (_, u_on) = by_phase(series(p, "uncontrolled twin"), figures::SWITCH_ON_S);
        assert!(rms(&c_on) < 0.8 * rms(&u_on), "{id}");
    }
    // 5.19: the PZT at its 150 V offset while off, within the driver's -100 to +400 V.
    let v = &fig("5.19").panels[1].series[0];
    let (off, on) = by_phase(v, figures::SWITCH_ON_S);
    assert!(
        off.iter().all(|x| (x - 150.0).abs() < 1e-9) && on.iter().any(|x| (x - 150.0).abs() > 1.0)
    );
    assert!(v.y.iter().all(|x| (-100.0..=400.0).contains(x)));
    // 5.27: the MR-filled coil at its 2 A bias while off.
    let (off, _) = by_phase(&fig("5.27").panels[1].series[0], figures::SWITCH_ON_S);
    assert!(off.iter().all(|i| (i - 2.0).abs() < 1e-6));
    // 5.21, 5.22: power of the 30 s run (cycle from 0 s): the MR coil's I^2 R is the bias's
    // 0.7 x 2^2 = 2.8 W while off; the PZT's pi f C V^2 of the AC part is zero while off.
    let (off, _) = by_phase(&fig("5.21").panels[0].series[0], 0.0);
    assert!(
        !off.is_empty() && off.iter().all(|p| (p - 2.8).abs() < 1e-6),
        "{off:?}"
    );
    let (off, on) = by_phase(&fig("5.22").panels[0].series[0], 0.0);
    assert!(off.iter().all(|p| p.abs() < 1e-12) && on.iter().any(|p| *p > 0.0));
    // 5.20, 5.28: the nominal controllers still lower the heavier blades' vibration.
    for id in ["5.20", "5.28"] {
        let a = &fig(id).panels[0];
        let after = |name: &str| {
            let s = series(a, name);
            let v: Vec<f64> =
                s.x.iter()
                    .zip(&s.y)
                    .filter(|(t, _)| **t > figures::SWITCH_ON_S + 1.0)
                    .map(|(_, y)| *y)
                    .collect();
            rms(&v)
        };
        assert!(
            after("controlled") < 0.8 * after("uncontrolled twin"),
            "{id}"
        );
    }
}
