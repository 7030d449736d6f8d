#![allow(clippy::unwrap_used, missing_docs)]
use sim_core::control::synthesis::lmi::{LmiOptions, mixed_h2_hinf};
use sim_core::control::synthesis::standin::{StandinKind, standin_params, standin_plant};
use sim_core::control::synthesis::{ControllerSpec, Method, generalized_for};

#[test]
fn probe() {
    let plant = standin_plant(StandinKind::MrFilled, &standin_params(StandinKind::MrFilled), 2).unwrap();
    for (a, b) in [(1.0, 0.0), (0.0, 1.0), (1.0, 1.0)] {
        let mut spec = ControllerSpec::new(Method::Mixed);
        spec.alpha = a;
        spec.beta = b;
        let (g, _) = generalized_for(&plant, &spec).unwrap();
        for m in [1e-7, 1e-5, 0.0] {
            let r = mixed_h2_hinf(&g, &LmiOptions { backoff: 0.05, margin: m, ..Default::default() });
            match r {
                Ok(s) => eprintln!("a{a} b{b} m{m}: gamma {} nu {} obj {} cond {} it {}", s.gamma_bound, s.h2_bound, s.objective, s.cond_i_minus_xy, s.iterations),
                Err(e) => eprintln!("a{a} b{b} m{m}: {e}"),
            }
        }
    }
}
