//! Speed of the engine on the reference scenario (goal: at least 1000 x real time natively).

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use sim_core::scenario::Scenario;
use sim_core::sim::Recorder;

fn reference_one_second(c: &mut Criterion) {
    let sc = Scenario::preset("reference").expect("preset");
    let (sim, _) = sc.build().expect("builds");
    let steps = (1.0 / sim.plant_dt_s()).round() as u64;
    let mut group = c.benchmark_group("sim");
    group.throughput(Throughput::Elements(steps));
    group.sample_size(30);
    group.bench_function("reference_1s_simulated", |b| {
        b.iter_batched(
            || {
                let (_, state) = sc.build().expect("builds");
                (state, Recorder::new(sim.plant_dt_s(), 1000.0, 2000))
            },
            |(mut state, mut rec)| {
                sim.run_steps(&mut state, steps, &mut rec);
                rec.metrics()
            },
            criterion::BatchSize::LargeInput,
        );
    });
    group.finish();
}

criterion_group!(benches, reference_one_second);
criterion_main!(benches);
