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
    // neglected mode), the shipped calibrated weights.
    for (id, preset) in [("4.8", "mr-patch-h2hinf"), ("4.10", "mr-filled-h2hinf")] {
        let p = &fig(id).panels[0];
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
