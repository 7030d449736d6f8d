//! Comparison with reference fixtures made by python-control 0.10.2 / slycot 0.7.1 / scipy
//! (`sim-core/tests/fixtures/control/make_fixtures.py`). Tolerances are stated per case.

use nalgebra::{Complex, DMatrix};
use serde_json::Value;

use super::*;

fn load(name: &str) -> Value {
    let path = format!(
        "{}/tests/fixtures/control/{name}.json",
        env!("CARGO_MANIFEST_DIR")
    );
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path}: {e}"));
    serde_json::from_str(&text).expect("fixture json")
}

fn mat(v: &Value) -> DMatrix<f64> {
    let rows: Vec<Vec<f64>> = serde_json::from_value(v.clone()).expect("matrix");
    let nc = rows.first().map_or(0, Vec::len);
    DMatrix::from_fn(rows.len(), nc, |i, j| rows[i][j])
}

fn vecf(v: &Value) -> Vec<f64> {
    serde_json::from_value(v.clone()).expect("vector")
}

fn sys_of(v: &Value) -> StateSpace {
    let s: SysJson = serde_json::from_value(v.clone()).expect("sys");
    s.to_state_space().expect("valid sys")
}

/// Relative Frobenius distance.
fn rel(a: &DMatrix<f64>, b: &DMatrix<f64>) -> f64 {
    assert_eq!(a.shape(), b.shape());
    (a - b).norm() / b.norm().max(f64::MIN_POSITIVE)
}

fn check_poles(rust: &[Complex<f64>], re: &[f64], im: &[f64], tol: f64, what: &str) {
    assert_eq!(rust.len(), re.len(), "{what}: pole count");
    for (r, i) in re.iter().zip(im) {
        let p = Complex::new(*r, *i);
        let best = rust
            .iter()
            .map(|q| (q - p).norm())
            .fold(f64::INFINITY, f64::min);
        assert!(
            best <= tol * p.norm().max(1.0),
            "{what}: pole {p} off by {best:e}"
        );
    }
}

fn check_response(sys: &StateSpace, fx: &Value, tol: f64, what: &str) {
    let freqs = vecf(&fx["freqs_hz"]);
    let omegas: Vec<f64> = freqs
        .iter()
        .map(|f| 2.0 * std::f64::consts::PI * f)
        .collect();
    let g = frequency_response(sys, &omegas).unwrap();
    for (k, gk) in g.iter().enumerate() {
        let re = mat(&fx["g_re"][k]);
        let im = mat(&fx["g_im"][k]);
        let scale = re.norm().hypot(im.norm());
        let err = gk.map(|v| v.re) - &re;
        let erri = gk.map(|v| v.im) - &im;
        let e = err.norm().hypot(erri.norm()) / scale;
        assert!(e < tol, "{what}: G at {} Hz relative error {e:e}", freqs[k]);
    }
}

/// Systems, poles, frequency responses, Bode, norms: everything common to all fixtures.
fn check_common(name: &str, hinf_tol: f64) {
    let fx = load(name);
    let sys = sys_of(&fx["sys"]);
    // poles: 1e-9 relative to max(|p|, 1)
    check_poles(
        &sys.poles().unwrap(),
        &vecf(&fx["poles_re"]),
        &vecf(&fx["poles_im"]),
        1e-9,
        name,
    );
    // frequency response, all channels: 1e-9 relative (matrix norm)
    check_response(&sys, &fx, 1e-9, name);
    // Bode of channel (0,0): 1e-8 dB and 1e-7 degrees
    let bd = bode(&sys, &vecf(&fx["freqs_hz"]), 0, 0).unwrap();
    let mag = vecf(&fx["bode00"]["mag_db"]);
    let ph = vecf(&fx["bode00"]["phase_deg"]);
    for k in 0..mag.len() {
        assert!(
            (bd.mag_db[k] - mag[k]).abs() < 1e-8,
            "{name}: mag {} vs {}",
            bd.mag_db[k],
            mag[k]
        );
        assert!(
            (bd.phase_deg[k] - ph[k]).abs() < 1e-7,
            "{name}: phase {} vs {}",
            bd.phase_deg[k],
            ph[k]
        );
    }
    // norms: H2 1e-9 relative; Hinf to `hinf_tol` relative, peak frequency 1e-4 relative
    match fx["h2"].as_f64() {
        Some(h2) => {
            let r = h2_norm(&sys).unwrap();
            assert!((r - h2).abs() < 1e-9 * h2, "{name}: h2 {r} vs {h2}");
        }
        None => assert_eq!(h2_norm(&sys).unwrap(), f64::INFINITY),
    }
    let (hinf, wpk) = hinf_norm(&sys).unwrap();
    let href = fx["hinf"].as_f64().unwrap();
    let wref = fx["hinf_peak_rad_s"].as_f64().unwrap();
    assert!(
        (hinf - href).abs() < hinf_tol * href,
        "{name}: hinf {hinf} vs {href}"
    );
    assert!(
        (wpk - wref).abs() <= 1e-4 * wref.max(1e-3),
        "{name}: peak {wpk} vs {wref} rad/s"
    );
}

#[test]
fn second_order_fixture() {
    check_common("second_order", 1e-9);
}

#[test]
fn mimo_with_feedthrough_fixture() {
    check_common("mimo_d", 1e-9);
}

#[test]
fn modal_physical_fixture() {
    check_common("modal_physical", 1e-9);
}

#[test]
fn modal_scaled_fixture() {
    check_common("modal_scaled", 1e-9);
}

#[test]
fn modal_discrete_fixture() {
    // hinf of the discrete system via the bilinear map: 1e-8 relative
    check_common("modal_scaled_discrete", 1e-8);
}

/// `T = diag(1/w_i, 1)` with `x_physical = T x_scaled`, read off the physical A.
fn physical_from_scaled(phys: &StateSpace) -> DMatrix<f64> {
    let n = phys.nstates();
    DMatrix::from_fn(n, n, |i, j| {
        if i != j {
            0.0
        } else if i % 2 == 0 {
            1.0 / (-phys.a[(i + 1, i)]).sqrt()
        } else {
            1.0
        }
    })
}

#[test]
fn riccati_lqr_lqe_lyap_fixtures() {
    for name in ["second_order", "mimo_d", "modal_scaled", "modal_physical"] {
        let fx = load(name);
        let sys = sys_of(&fx["sys"]);
        let (q, r) = (mat(&fx["q"]), mat(&fx["r"]));
        let sol = care(&sys.a, &sys.b, &q, &r, None).unwrap();
        assert!(
            sol.residual < 1e-12,
            "{name}: care residual {:e}",
            sol.residual
        );
        // python-control's own physical-units solution has a residual of 7e-9: compare at 1e-6
        // there (and at 1e-9 against the transformed scaled solution below)
        let tol = if name == "modal_physical" { 1e-6 } else { 1e-9 };
        let e = rel(&sol.x, &mat(&fx["care"]["x"]));
        assert!(e < tol, "{name}: care X relative error {e:e}");
        let e = rel(&sol.gain, &mat(&fx["care"]["gain"]));
        assert!(e < tol, "{name}: care gain relative error {e:e}");
        let l = lqr(&sys.a, &sys.b, &q, &r, None).unwrap();
        assert!(rel(&l.gain, &mat(&fx["lqr"]["k"])) < tol, "{name}: lqr K");
        assert!(rel(&l.x, &mat(&fx["lqr"]["s"])) < tol, "{name}: lqr S");
        assert!(l.poles.iter().all(|p| p.re < 0.0));
        let k = lqe(
            &sys.a,
            &mat(&fx["lqe"]["g"]),
            &sys.c,
            &mat(&fx["lqe"]["qn"]),
            &mat(&fx["lqe"]["rn"]),
            None,
        )
        .unwrap();
        // python-control's physical-units Kalman solution differs from the transformed
        // well-conditioned scaled one by 3.8e-5 (ours agrees with the latter to 1e-9, see
        // `physical_and_scaled_riccati_agree`): compare at 1e-4 there
        let tol_k = if name == "modal_physical" { 1e-4 } else { 1e-9 };
        let e = rel(&k.l, &mat(&fx["lqe"]["l"]));
        assert!(e < tol_k, "{name}: lqe L relative error {e:e}");
        let e = rel(&k.p, &mat(&fx["lqe"]["p"]));
        assert!(e < tol_k, "{name}: lqe P relative error {e:e}");
        // lyap: 1e-9 relative
        let x = lyap(&sys.a, &mat(&fx["lyap"]["q"])).unwrap();
        let e = rel(&x, &mat(&fx["lyap"]["x"]));
        assert!(e < 1e-9, "{name}: lyap relative error {e:e}");
        // c2d: 1e-10 relative per matrix (ZOH and Tustin, dt = 1e-4 and 5e-4)
        for c in fx["c2d"].as_array().unwrap() {
            let dt = c["dt"].as_f64().unwrap();
            let method = if c["method"] == "zoh" {
                Discretization::Zoh
            } else {
                Discretization::Tustin
            };
            let d = c2d(&sys, dt, method).unwrap();
            for key in ["a", "b", "c", "d"] {
                let ours = match key {
                    "a" => &d.a,
                    "b" => &d.b,
                    "c" => &d.c,
                    _ => &d.d,
                };
                let refm = mat(&c[key]);
                let e = if refm.norm() == 0.0 {
                    ours.norm()
                } else {
                    rel(ours, &refm)
                };
                assert!(e < 1e-10, "{name}: c2d {:?} dt {dt} {key}: {e:e}", method);
            }
        }
    }
}

#[test]
fn physical_and_scaled_riccati_agree() {
    // X_phys = T^-T X_scaled T^-1 exactly; the scaled reference is well conditioned.
    let phys = sys_of(&load("modal_physical")["sys"]);
    let fs = load("modal_scaled");
    let t = physical_from_scaled(&phys);
    let ti = t.clone().try_inverse().unwrap();
    let fp = load("modal_physical");
    let sol = care(&phys.a, &phys.b, &mat(&fp["q"]), &mat(&fp["r"]), None).unwrap();
    let x_ref = ti.transpose() * mat(&fs["care"]["x"]) * &ti;
    let e = rel(&sol.x, &x_ref);
    assert!(
        e < 1e-9,
        "physical CARE vs transformed scaled reference: {e:e}"
    );
    // Kalman: x = T x_s, so P_phys = T P_s T'
    let kp = lqe(
        &phys.a,
        &mat(&fp["lqe"]["g"]),
        &phys.c,
        &mat(&fp["lqe"]["qn"]),
        &mat(&fp["lqe"]["rn"]),
        None,
    )
    .unwrap();
    let p_ref = &t * mat(&fs["lqe"]["p"]) * t.transpose();
    let e = rel(&kp.p, &p_ref);
    assert!(
        e < 1e-9,
        "physical lqe P vs transformed scaled reference: {e:e}"
    );
    assert!(
        kp.residual < 1e-12,
        "physical lqe residual {:e}",
        kp.residual
    );
    // indefinite R (Hinf type), B = [B1 B2], R = diag(-gamma^2, 1)
    let ci = &fs["care_indefinite"];
    let sol_s = care(
        &sys_of(&fs["sys"]).a,
        &mat(&ci["b"]),
        &mat(&ci["q"]),
        &mat(&ci["r"]),
        None,
    )
    .unwrap();
    assert!(
        sol_s.residual < 1e-12,
        "indefinite scaled residual {:e}",
        sol_s.residual
    );
    // scipy's indefinite solution has a relative residual 3.6e-9: compare at 1e-7
    let e = rel(&sol_s.x, &mat(&ci["x"]));
    assert!(e < 1e-7, "indefinite CARE vs scipy: {e:e}");
    let cp = &fp["care_indefinite"];
    let sol_p = care(
        &phys.a,
        &mat(&cp["b"]),
        &mat(&cp["q"]),
        &mat(&cp["r"]),
        None,
    )
    .unwrap();
    assert!(
        sol_p.residual < 1e-12,
        "indefinite physical residual {:e}",
        sol_p.residual
    );
    let e = rel(&sol_p.x, &(ti.transpose() * &sol_s.x * &ti));
    assert!(e < 1e-9, "indefinite physical vs scaled: {e:e}");
}

#[test]
fn discrete_riccati_fixtures() {
    let fx = load("modal_scaled_discrete");
    let sys = sys_of(&fx["sys"]);
    let (q, r) = (mat(&fx["q"]), mat(&fx["r"]));
    let sol = dare(&sys.a, &sys.b, &q, &r, None).unwrap();
    assert!(sol.residual < 1e-11, "dare residual {:e}", sol.residual);
    // python-control's (slycot sb02od) solution has a relative residual of 1.0e-9 here while
    // ours is below 1e-11: agreement to 1e-7
    let e = rel(&sol.x, &mat(&fx["dare"]["x"]));
    assert!(e < 1e-7, "dare X relative error {e:e}");
    let e = rel(&sol.gain, &mat(&fx["dare"]["gain"]));
    assert!(e < 1e-7, "dare gain relative error {e:e}");
    let k = dlqr(&sys.a, &sys.b, &q, &r, None).unwrap();
    assert!(rel(&k.gain, &mat(&fx["dlqr"]["k"])) < 1e-7);
    assert!(k.poles.iter().all(|p| p.norm() < 1.0));
    // dlqe (python-control convention L = A P C' (C P C' + R)^-1): 1e-7 as the DARE above
    let kd = dlqe(
        &sys.a,
        &mat(&fx["dlqe"]["g"]),
        &sys.c,
        &mat(&fx["dlqe"]["qn"]),
        &mat(&fx["dlqe"]["rn"]),
        None,
    )
    .unwrap();
    let e = rel(&kd.l, &mat(&fx["dlqe"]["l"]));
    assert!(e < 1e-7, "dlqe L relative error {e:e}");
    let e = rel(&kd.p, &mat(&fx["dlqe"]["p"]));
    assert!(e < 1e-7, "dlqe P relative error {e:e}");
    assert!(kd.poles.iter().all(|p| p.norm() < 1.0));
    let x = dlyap(&sys.a, &mat(&fx["dlyap"]["q"])).unwrap();
    let e = rel(&x, &mat(&fx["dlyap"]["x"]));
    assert!(e < 1e-9, "dlyap relative error {e:e}");
}

#[test]
fn interconnection_fixtures() {
    let fx = load("interconnect");
    let plant = sys_of(&load("modal_physical")["sys"]);
    let k = sys_of(&fx["k"]);
    let gain3 = StateSpace::new(
        DMatrix::zeros(0, 0),
        DMatrix::zeros(0, 1),
        DMatrix::zeros(1, 0),
        DMatrix::from_element(1, 1, 3.0),
        None,
    )
    .unwrap();
    let p00 = plant.subsystem(&[0], &[0]).unwrap();
    let p11 = plant.subsystem(&[1], &[1]).unwrap();
    let cases = [
        ("lft", plant.lft(&k).unwrap()),
        ("feedback", p00.feedback(&gain3, -1.0).unwrap()),
        ("series", p11.series(&k).unwrap()),
        ("parallel", p00.parallel(&p11).unwrap()),
    ];
    for (name, ours) in cases {
        let f = &fx[name];
        let theirs = sys_of(&f["sys"]);
        // same state ordering as python-control: the matrices agree (1e-12 relative)
        for (x, y, key) in [
            (&ours.a, &theirs.a, "A"),
            (&ours.b, &theirs.b, "B"),
            (&ours.c, &theirs.c, "C"),
            (&ours.d, &theirs.d, "D"),
        ] {
            let e = if y.norm() == 0.0 { x.norm() } else { rel(x, y) };
            assert!(e < 1e-12, "{name}: {key} differs by {e:e}");
        }
        check_poles(
            &ours.poles().unwrap(),
            &vecf(&f["poles_re"]),
            &vecf(&f["poles_im"]),
            1e-9,
            name,
        );
        check_response(&ours, f, 1e-9, name);
    }
}
