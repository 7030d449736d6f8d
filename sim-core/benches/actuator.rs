//! Per-plant-step cost of the actuator and load models (called every step at 10 kHz by the
//! simulation): magnet force with bag expansion and contact, coil step, air-jet load sample.

use criterion::{Criterion, criterion_group, criterion_main};
use sim_core::actuator::{Coil, Electromagnet};
use sim_core::aero::{AeroLoad, AeroParams, Polar};
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let patch = Electromagnet::patch();
    let filled = Electromagnet::filled_blade();
    let coil = Coil::default();
    c.bench_function("magnet_force_patch", |b| {
        let mut w = 0.0;
        b.iter(|| {
            w = (w + 1e-6) % 5e-4;
            black_box(patch.force_on_blade_n(black_box(3.0), w, 0.01))
        })
    });
    c.bench_function("magnet_force_filled", |b| {
        b.iter(|| black_box(filled.force_on_blade_n(black_box(3.0), black_box(2e-4), 0.01)))
    });
    c.bench_function("coil_step", |b| {
        let mut i = 0.0;
        b.iter(|| {
            i = coil.step_current_a(i, black_box(4.0), 1e-4);
            black_box(i)
        })
    });
    let polar = Polar::default_polar();
    let mut load = AeroLoad::new(AeroParams::default(), &polar).expect("valid defaults");
    c.bench_function("aero_load_next_force", |b| {
        b.iter(|| black_box(load.next_force_n(1e-4)))
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
