//! Speed of the blade models: building them (app: on every parameter change) and drawing the
//! deflection (app: every frame).

use criterion::{Criterion, criterion_group, criterion_main};
use sim_core::blade::{
    BladeConfig, BladeSpec, FULL_ORDER_MAX_FREQ_HZ, ParamSet, beam_model, lumped_model,
};
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let hollow = BladeSpec::new(BladeConfig::Hollow, ParamSet::Calibrated);
    let pzt = BladeSpec::new(BladeConfig::PztPatch, ParamSet::Calibrated).with_tip_mass_ratio(0.12);
    c.bench_function("beam_model hollow full order (exact modes)", |b| {
        b.iter(|| beam_model(black_box(&hollow), FULL_ORDER_MAX_FREQ_HZ))
    });
    c.bench_function(
        "beam_model pzt-patch + tip mass full order (Rayleigh-Ritz, 60 basis)",
        |b| b.iter(|| beam_model(black_box(&pzt), FULL_ORDER_MAX_FREQ_HZ)),
    );
    c.bench_function("lumped_model N=7", |b| {
        b.iter(|| lumped_model(black_box(&pzt), 7, 1e5))
    });
    c.bench_function("lumped_model N=100", |b| {
        b.iter(|| lumped_model(black_box(&pzt), 100, FULL_ORDER_MAX_FREQ_HZ))
    });
    let m = beam_model(&pzt, FULL_ORDER_MAX_FREQ_HZ).expect("model");
    let q = vec![1e-3; m.n_modes()];
    c.bench_function("deflection 64 points direct (Ritz shapes)", |b| {
        b.iter(|| {
            (0..64)
                .map(|i| m.deflection_m(0.8 * i as f64 / 63.0, black_box(&q)))
                .sum::<f64>()
        })
    });
    let table = m.shape_table(64);
    c.bench_function("deflection 64 points from shape_table", |b| {
        b.iter(|| table.deflection_m(black_box(&q)))
    });
    c.bench_function("state_space full order scaled", |b| {
        b.iter(|| m.state_space(black_box(&[0.2286, 0.8]), 0.8, true))
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
