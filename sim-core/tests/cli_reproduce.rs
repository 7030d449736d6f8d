//! `bladesim reproduce` end to end.
#![allow(clippy::unwrap_used)] // test code: a failed unwrap is a failed test

mod common;

use serde_json::Value;

fn rows_of<'a>(rows: &'a [Value], table: &str) -> Vec<&'a Value> {
    rows.iter().filter(|r| r["table"] == table).collect()
}

fn num(r: &Value, key: &str) -> f64 {
    r[key]
        .as_f64()
        .unwrap_or_else(|| panic!("{key} missing in {r}"))
}

#[test]
fn every_thesis_table_is_listed_with_our_value_and_the_difference() {
    let v = common::json(&["reproduce", "--power-run-s", "4", "--json"]);
    let rows = v["rows"].as_array().unwrap();
    for table in ["2.1", "3.1", "5.1/5.3", "5.3", "5.4", "5.5", "5.6.6"] {
        assert!(!rows_of(rows, table).is_empty(), "table {table} missing");
    }
    // Every row has a finite value of ours and the right difference.
    for r in rows {
        let (thesis, ours) = (num(r, "thesis"), num(r, "ours"));
        assert!(ours.is_finite() && thesis.is_finite(), "{r}");
        assert!((ours - thesis - num(r, "difference")).abs() < 1e-9, "{r}");
        if thesis != 0.0 {
            let p = 100.0 * (ours - thesis) / thesis;
            assert!((p - num(r, "difference_percent")).abs() < 1e-6, "{r}");
        }
    }
    // Table 2.1's experimental columns are reproduced within 1.5 % by the calibrated beam
    // (docs/model.md §1); its lumped column by our 7-element lumped model within 10 % (ours lie
    // below: the thesis's column is above its own FEM, docs/model.md §10).
    let t21 = rows_of(rows, "2.1");
    assert_eq!(t21.len(), 15);
    for r in t21 {
        let lumped = r["quantity"].as_str().unwrap().contains("lumped");
        let p = num(r, "difference_percent");
        assert!(
            if lumped {
                p < 0.0 && p > -10.0
            } else {
                p.abs() < 1.5
            },
            "{r}"
        );
    }
    // Tables 5.1, 5.3, 5.5 designed on the lumped model: modes 1 and 2 for each blade, each a
    // reduction, and Design-1 without spillover (the rows say the smallest at modes 3 and up).
    let l = rows_of(rows, "5.1-5.5 lumped");
    assert_eq!(l.len(), 6);
    for r in l {
        assert!(num(r, "ours") > 3.0, "{r}");
        assert!(
            r["note"].as_str().unwrap().contains("lumped model with"),
            "{r}"
        );
    }
    // The thesis columns of the gain reductions (Tables 5.1, 5.3, 5.5, section 5.6.6), modes 1
    // and 2, in that order, then the spillover row (thesis: 0 dB).
    for (table, what, m1, m2) in [
        ("5.1/5.3", "MR patch", 36.15, 9.67),
        ("5.3", "PZT patch", 29.82, 14.19),
        ("5.5", "MR filled, mixed", 15.83, 13.07),
        ("5.6.6", "switching LQG", 18.53, 9.36),
    ] {
        let t = rows_of(rows, table);
        assert_eq!(t.len(), 3, "{table}: {t:?}");
        assert!(
            t.iter()
                .all(|r| r["quantity"].as_str().unwrap().contains(what))
        );
        assert_eq!(num(t[0], "thesis"), m1);
        assert_eq!(num(t[1], "thesis"), m2);
        assert_eq!(num(t[2], "thesis"), 0.0);
        assert!(t[0]["quantity"].as_str().unwrap().ends_with("mode 1"));
        assert!(t[1]["quantity"].as_str().unwrap().ends_with("mode 2"));
        // A design that does something: it reduces modes 1 and 2, and is not reported unstable.
        assert!(num(t[0], "ours") > 3.0 && num(t[1], "ours") > 0.0, "{t:?}");
        // The designs' own numbers, to the 0.01 dB README quotes them (the LQG's row is a
        // measurement on a random load, quoted with its spread).
        let quoted = match what {
            "MR patch" => Some((36.15, 9.67)),
            "PZT patch" => Some((29.74, 14.14)),
            "MR filled, mixed" => Some((19.78, 8.44)),
            _ => None,
        };
        if let Some((q1, q2)) = quoted {
            assert!((num(t[0], "ours") - q1).abs() < 0.006, "{what}: {}", t[0]);
            assert!((num(t[1], "ours") - q2).abs() < 0.006, "{what}: {}", t[1]);
        }
        assert!(!t[0]["note"].as_str().unwrap().contains("UNSTABLE"));
    }
    // The switching LQG's rows are the measurement of the nonlinear loop, with their spread,
    // and not the linear prediction (which the note gives).
    let lqg = rows_of(rows, "5.6.6");
    for r in &lqg[..2] {
        let note = r["note"].as_str().unwrap();
        assert!(
            note.starts_with("measured on the running switching loop"),
            "{r}"
        );
        assert!(note.contains("seeds [1, 2, 3, 4, 5]"), "{r}");
    }
    let d = v["designs"].as_array().unwrap();
    let lqg_design = d.iter().find(|x| x["method"] == "lqg").unwrap();
    let m = &lqg_design["measured"];
    for k in 0..2 {
        let (lo, hi) = (
            m["range_db"][k][0].as_f64().unwrap(),
            m["range_db"][k][1].as_f64().unwrap(),
        );
        assert!(
            lo <= num(lqg[k], "ours") && num(lqg[k], "ours") <= hi,
            "{m}"
        );
        let (c_lo, c_hi) = (
            m["ci95_db"][k][0].as_f64().unwrap(),
            m["ci95_db"][k][1].as_f64().unwrap(),
        );
        assert!(
            c_lo < num(lqg[k], "ours") && num(lqg[k], "ours") < c_hi,
            "{m}"
        );
        // The measurement is not the linear LQG's number.
        let linear = lqg_design["gain_reduction_db"][k].as_f64().unwrap();
        assert!((linear - num(lqg[k], "ours")).abs() > 0.1, "{m}");
    }
    // The Design-1 rows at the two other sensor positions, for each blade.
    let s = rows_of(rows, "5.1-5.5 sensor");
    assert_eq!(s.len(), 3 * 2 * 2, "{s:?}");
    for x in ["0.6", "0.8"] {
        assert_eq!(
            s.iter()
                .filter(|r| r["quantity"]
                    .as_str()
                    .unwrap()
                    .contains(&format!("sensor at {x} m")))
                .count(),
            6
        );
    }
    // Table 5.4: the thesis's 6.31 W / 2.26 W; ours from the simulator, MR above PZT.
    let p = rows_of(rows, "5.4");
    assert_eq!(p.len(), 3);
    // The documented reading (docs/model.md §8) reproduces the MR patch within 10 %: the
    // bias's I^2 R at 3.0 A.
    assert!(num(p[2], "difference_percent").abs() < 10.0, "{}", p[2]);
    assert!(
        p[2]["quantity"].as_str().unwrap().contains("3.00 A bias"),
        "{}",
        p[2]
    );
    assert_eq!(num(p[0], "thesis"), 6.31);
    assert_eq!(num(p[1], "thesis"), 2.26);
    assert!(num(p[0], "ours") > num(p[1], "ours") && num(p[1], "ours") > 0.0);
    // Every reading of Table 5.4: 4 for the MR patch (W or J, bias in or out), 8 for the PZT
    // (W or J, f or 2 pi f, about the offset or absolute); the needed RMS inverts the law.
    let readings = &v["table_5_4_readings"];
    let mr = readings["MR patch"].as_array().unwrap();
    let pzt = readings["PZT patch"].as_array().unwrap();
    assert_eq!((mr.len(), pzt.len()), (4, 8));
    // 6.31 W in 0.7 ohm is 3.0 A RMS; ours is the 2 A bias (power run 4 s).
    assert!((num(&mr[0], "needs_rms") - (6.31_f64 / 0.7).sqrt()).abs() < 1e-9);
    assert!((num(&mr[0], "ours_rms") - 2.0).abs() < 0.05, "{}", mr[0]);
    // 2.26 W at f = mode 1 (9.8 Hz) and 90 nF needs about 900 V RMS: beyond the driver.
    let need = num(&pzt[0], "needs_rms");
    assert!(
        need > 800.0 && need > num(&pzt[0], "driver_max_rms"),
        "{}",
        pzt[0]
    );
    // The load's consequences: both angles of the three blades, the gap used below 30 %.
    let load = v["load"].as_array().unwrap();
    assert_eq!(load.len(), 6);
    for l in load {
        assert_eq!(l["seeds"].as_array().unwrap().len(), 5);
        if let Some(g) = l["min_gap_m"].as_f64() {
            assert!(g > 0.7e-3 && g < 0.99e-3, "{l}");
        }
    }
    // The four designs are listed, stable, with one reduction per full-order mode.
    assert_eq!(d.len(), 4);
    for x in d {
        assert_eq!(x["closed_loop_stable"], true, "{x}");
        let source = x["source"].as_str().unwrap();
        assert!(source == "live" || source.starts_with("shipped `"), "{x}");
        let n = x["mode_freqs_hz"].as_array().unwrap().len();
        assert!(n >= 5 && x["gain_reduction_db"].as_array().unwrap().len() == n);
    }
}

#[test]
fn markdown_table_has_a_header_and_the_power_rows() {
    let dir = std::env::temp_dir().join(format!("bladesim-figures-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let (ok, text, err) = common::run(&[
        "reproduce",
        "--power-run-s",
        "2",
        "--figures",
        dir.to_str().unwrap(),
    ]);
    assert!(ok, "{err}");
    // --figures: a PNG and a CSV per figure and the index, which lists every figure made and
    // the ones that cannot be made.
    let index = std::fs::read_to_string(dir.join("index.md")).unwrap();
    for id in sim_core::figures::ids() {
        assert!(index.contains(&format!("| {id} | ")), "index lacks {id}");
        let stem = format!("fig-{}", id.replace('.', "-"));
        let png = std::fs::read(dir.join(format!("{stem}.png"))).unwrap();
        assert!(
            png.starts_with(b"\x89PNG") && png.len() > 10_000,
            "{stem}.png"
        );
        let csv = std::fs::read_to_string(dir.join(format!("{stem}.csv"))).unwrap();
        assert!(
            csv.starts_with("panel,series,x,y\n") && csv.lines().count() >= 5,
            "{stem}.csv"
        );
    }
    assert!(index.contains("## Figures the model cannot make"));
    assert!(text.contains(&format!(
        "Figures: {n} of {n} written",
        n = sim_core::figures::ids().len()
    )));
    let _ = std::fs::remove_dir_all(&dir);
    assert!(text.starts_with("| Table | Quantity | Thesis | Ours | Difference | Note |"));
    assert!(text.contains("| 5.4 | MR patch total power | 6.31 W |"));
    assert!(text.contains("Table 5.4 read every way the thesis allows"));
    assert!(text.contains(
        "| PZT patch | mean W of pi w C V^2 (5.10), w = f, V about the offset | 2.26 W |"
    ));
    assert!(text.contains("| mr-filled-h2hinf | 19 deg |"));
    assert!(text.contains("| 5.5 | MR filled, mixed H2/Hinf: gain reduction mode 1 | 15.83 dB |"));
    assert!(!text.contains("not available"));
}

#[test]
fn bad_arguments_and_an_unwritable_folder_are_refused_before_any_work() {
    // Refused at once (issue 28): a run of the tables takes tens of seconds.
    let t0 = std::time::Instant::now();
    let (ok, _, err) = common::run(&["reproduce", "--power-run-s=-1"]);
    assert!(
        !ok && err.contains("--power-run-s") && err.contains("-1"),
        "{err}"
    );
    let file = std::env::temp_dir().join(format!("bladesim-not-a-dir-{}", std::process::id()));
    std::fs::write(&file, "x").unwrap();
    let (ok, _, err) = common::run(&["reproduce", "--figures", file.to_str().unwrap()]);
    assert!(
        !ok && err.contains("--figures") && err.contains("not a folder"),
        "{err}"
    );
    std::fs::remove_file(&file).ok();
    assert!(
        t0.elapsed().as_secs_f64() < 10.0,
        "refused after {:?}",
        t0.elapsed()
    );
}
