//! The mixed H2/Hinf LMI synthesis against an independent solve of the same LMIs (cvxpy +
//! Clarabel, `fixtures/lmi/make_fixture.py`) on the generalised plants of the shipped presets.

#![cfg(not(target_arch = "wasm32"))]

use sim_core::synthesis::lmi::{BoundedRealForm, LmiOptions, mixed_h2_hinf};
use sim_core::synthesis::{GeneralizedPlant, GeneralizedPlantJson};

const DIR: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/fixtures/lmi");

fn plant(name: &str) -> GeneralizedPlant {
    let text = std::fs::read_to_string(format!("{DIR}/{name}.json")).expect("plant file");
    let j: GeneralizedPlantJson = serde_json::from_str(&text).expect("plant JSON");
    GeneralizedPlant::from_json(&j).expect("valid plant")
}

fn fixtures() -> serde_json::Value {
    let text = std::fs::read_to_string(format!("{DIR}/fixtures.json")).expect("fixtures.json");
    serde_json::from_str(&text).expect("fixtures JSON")
}

/// Achieved `alpha ||T_inf||^2 + beta ||T_2||^2` of our synthesis in the given form.
fn achieved(g: &GeneralizedPlant, form: BoundedRealForm) -> (f64, f64, f64) {
    let sol = mixed_h2_hinf(
        g,
        &LmiOptions {
            form,
            ..Default::default()
        },
    )
    .expect("synthesis");
    let (hinf, h2) = g.achieved_norms(&sol.controller).expect("stabilising");
    eprintln!(
        "{form:?}: LMI objective {:.5}, bounds {:.4} / {:.4}, achieved {hinf:.4} / {h2:.4}, cond(I - XY) {:.2e}, {} iterations",
        sol.objective, sol.gamma_bound, sol.h2_bound, sol.cond_i_minus_xy, sol.iterations
    );
    // The bounds hold; in the default form the Hinf bound is also reached (the input form
    // may end on the backed-off, centred point, below its bound). The H2 bound of the shared
    // Lyapunov matrices is conservative, so only <= is asserted for it.
    assert!(
        hinf <= sol.gamma_bound * 1.001,
        "{hinf} vs {}",
        sol.gamma_bound
    );
    if form == BoundedRealForm::GammaSquaredOnOutput {
        assert!(
            hinf >= sol.gamma_bound * 0.95,
            "{hinf} vs {}",
            sol.gamma_bound
        );
    }
    assert!(h2 <= sol.h2_bound * 1.001);
    (g.alpha * hinf * hinf + g.beta * h2 * h2, hinf, h2)
}

#[test]
fn achieved_objective_within_two_percent_of_the_independent_optimum() {
    let fx = fixtures();
    let cases = fx.as_object().expect("object of plants");
    assert!(cases.len() >= 3, "a fixture per actuated blade");
    for (name, rec) in cases {
        let g = plant(name);
        let (ours, hinf, h2) = achieved(&g, BoundedRealForm::GammaSquaredOnOutput);
        let best = ["gamma2-input", "gamma2-output"]
            .iter()
            .filter_map(|f| rec[f]["achieved_objective"].as_f64())
            .fold(f64::INFINITY, f64::min);
        eprintln!("{name}: ours {ours:.5} ({hinf:.4}, {h2:.4}), independent best {best:.5}");
        assert!(
            best.is_finite(),
            "{name}: fixture has an achieved objective"
        );
        assert!(
            ours <= best * 1.02,
            "{name}: achieved objective {ours:.5} is more than 2 % above the independent {best:.5}"
        );
    }
}

#[test]
fn the_output_form_is_the_better_relaxation() {
    // Both forms solved by us; the fixture says which is better independently.
    let fx = fixtures();
    let (name, rec) = fx
        .as_object()
        .expect("object")
        .iter()
        .next()
        .expect("a plant");
    let g = plant(name);
    let (ours_in, ..) = achieved(&g, BoundedRealForm::GammaSquaredOnInput);
    let (ours_out, ..) = achieved(&g, BoundedRealForm::GammaSquaredOnOutput);
    let ref_in = rec["gamma2-input"]["achieved_objective"]
        .as_f64()
        .expect("input");
    let ref_out = rec["gamma2-output"]["achieved_objective"]
        .as_f64()
        .expect("output");
    assert!(
        ref_out < ref_in,
        "{name}: fixture output {ref_out} input {ref_in}"
    );
    assert!(
        ours_out < ours_in,
        "{name}: ours output {ours_out} input {ours_in}"
    );
    assert!(
        ours_in <= ref_in * 1.05,
        "{name}: input form {ours_in} vs {ref_in}"
    );
}
