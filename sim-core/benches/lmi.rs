//! Speed of the mixed H2/Hinf LMI synthesis (Design-1) on the generalised plants of the three
//! actuated blades (`tests/fixtures/lmi/*.json`, exported by `bladesim design
//! --export-generalized`). Budget: 2 s per design natively. The independent cvxpy + Clarabel
//! solve of the same LMIs (`tests/fixtures/lmi/make_fixture.py`) takes about 0.9 s of solver
//! time for the MR-filled plant. Beside each, the same synthesis with the bounded-real LMI in
//! the first round's form (`GammaSquaredOnInput`) as the baseline of the ratio.

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use sim_core::scenario::Scenario;
use sim_core::scenario::design::design_plant;
use sim_core::synthesis::design_controller;
use sim_core::synthesis::lmi::{BoundedRealForm, LmiOptions, mixed_h2_hinf};
use sim_core::synthesis::{GeneralizedPlant, GeneralizedPlantJson};

fn plant(name: &str) -> GeneralizedPlant {
    let path = format!(
        "{}/tests/fixtures/lmi/{name}.json",
        env!("CARGO_MANIFEST_DIR")
    );
    let text = std::fs::read_to_string(path).expect("fixture plant");
    let j: GeneralizedPlantJson = serde_json::from_str(&text).expect("plant JSON");
    GeneralizedPlant::from_json(&j).expect("valid plant")
}

fn benches(cr: &mut Criterion) {
    let mut group = cr.benchmark_group("lmi_design1");
    group.sample_size(10);
    for name in ["mr-patch-h2hinf", "pzt-patch-h2hinf", "mr-filled-h2hinf"] {
        let g = plant(name);
        group.bench_function(name, |bch| {
            bch.iter(|| mixed_h2_hinf(black_box(&g), &LmiOptions::default()).expect("synthesis"))
        });
        let input_form = LmiOptions {
            form: BoundedRealForm::GammaSquaredOnInput,
            ..LmiOptions::default()
        };
        group.bench_function(format!("{name}/input-form"), |bch| {
            bch.iter(|| mixed_h2_hinf(black_box(&g), &input_form).expect("synthesis"))
        });
    }
    group.finish();
    // The whole Design-1 of each preset as a run makes it (calibrated weights, generalised
    // plant, LMI, reconstruction, discretisation and the closed-loop checks).
    let mut group = cr.benchmark_group("design1_preset");
    group.sample_size(10);
    for name in ["mr-patch-h2hinf", "pzt-patch-h2hinf", "mr-filled-h2hinf"] {
        let sc = Scenario::preset(name).expect("preset");
        let plant = design_plant(&sc).expect("plant");
        group.bench_function(name, |bch| {
            bch.iter(|| design_controller(black_box(&plant), &sc.controller).expect("design"))
        });
    }
    group.finish();
}

criterion_group!(lmi, benches);
criterion_main!(lmi);
