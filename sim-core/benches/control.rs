//! Speed of the control toolkit on a 40-state lightly damped modal plant (20 modes, 7 Hz to
//! 1 kHz, zeta = 0.005, physical units: force in N, displacement in m, modal mass 0.24 kg).
//! python-control on this machine: `frequency_response` at 1000 points, 31 ms (docs/model.md §5).

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use nalgebra::DMatrix;
use sim_core::lti::{Discretization, FrequencyEvaluator, StateSpace, bode, c2d, care, hinf_norm};

fn modal_plant(modes: usize) -> StateSpace {
    let n = 2 * modes;
    let mut a = DMatrix::zeros(n, n);
    let mut b = DMatrix::zeros(n, 1);
    let mut c = DMatrix::zeros(1, n);
    for i in 0..modes {
        // log-spaced 7 Hz .. 1 kHz
        let f_hz = 7.0 * (1000.0f64 / 7.0).powf(i as f64 / (modes - 1) as f64);
        let w = 2.0 * std::f64::consts::PI * f_hz;
        let phi = if i % 2 == 0 { 2.0 } else { -2.0 };
        a[(2 * i, 2 * i + 1)] = 1.0;
        a[(2 * i + 1, 2 * i)] = -w * w;
        a[(2 * i + 1, 2 * i + 1)] = -2.0 * 0.005 * w;
        b[(2 * i + 1, 0)] = phi / 0.24;
        c[(0, 2 * i)] = phi;
    }
    StateSpace::new(a, b, c, DMatrix::zeros(1, 1), None).expect("valid plant")
}

fn benches(cr: &mut Criterion) {
    let sys = modal_plant(20);
    let freqs: Vec<f64> = (0..1000)
        .map(|k| 1.0 * 2000f64.powf(k as f64 / 999.0))
        .collect();
    cr.bench_function("c2d_zoh_40_states", |bch| {
        bch.iter(|| c2d(black_box(&sys), 1e-4, Discretization::Zoh).expect("c2d"))
    });
    cr.bench_function("c2d_tustin_40_states", |bch| {
        bch.iter(|| c2d(black_box(&sys), 1e-4, Discretization::Tustin).expect("c2d"))
    });
    cr.bench_function("bode_40_states_1000_freqs", |bch| {
        bch.iter(|| bode(black_box(&sys), black_box(&freqs), 0, 0).expect("bode"))
    });
    let ev = FrequencyEvaluator::new(&sys).expect("evaluator");
    cr.bench_function("freqresp_prepared_40_states_1000_freqs", |bch| {
        bch.iter(|| {
            freqs
                .iter()
                .map(|f| {
                    ev.response_siso(2.0 * std::f64::consts::PI * f, 0, 0)
                        .norm()
                })
                .sum::<f64>()
        })
    });
    let q = sys.c.transpose() * &sys.c * 1e6;
    let r = DMatrix::from_element(1, 1, 1e-2);
    cr.bench_function("care_40_states", |bch| {
        bch.iter(|| care(black_box(&sys.a), &sys.b, &q, &r, None).expect("care"))
    });
    cr.bench_function("hinf_norm_40_states", |bch| {
        bch.iter(|| hinf_norm(black_box(&sys)).expect("hinf"))
    });
}

criterion_group! {
    name = control;
    config = Criterion::default().sample_size(20);
    targets = benches
}
criterion_main!(control);
