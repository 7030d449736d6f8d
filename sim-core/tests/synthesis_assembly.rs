//! Designs on the plant assembly (`sim_core::plant`), not the stand-in: what works today.

#![allow(clippy::unwrap_used)] // test helpers

use sim_core::actuator::ActuatorKind;
use sim_core::plant::{DesignPlant, PlantSpec};
use sim_core::synthesis::{ControllerSpec, DesignMethod, design_controller};

#[test]
fn riccati_hinf_and_lqg_on_the_assembled_plants() {
    for kind in [ActuatorKind::MrPatch, ActuatorKind::MrFilled] {
        let spec = PlantSpec::new(PlantSpec::default_blade_for(kind), kind);
        let plant = DesignPlant::new(&spec).unwrap();
        for m in [DesignMethod::Hinf, DesignMethod::Lqg] {
            let r = design_controller(&plant, &ControllerSpec::new(m));
            match &r {
                Ok(d) => eprintln!(
                    "{kind:?} {m:?}: {:?} gamma {} hinf {}",
                    d.gain_reduction_db, d.gamma_bound, d.achieved_hinf
                ),
                Err(e) => eprintln!("{kind:?} {m:?}: {e}"),
            }
            let d = r.unwrap();
            assert!(d.closed_loop_stable && d.discrete_spectral_radius < 1.0);
            assert!(d.gain_reduction_db[0] > 10.0 && d.gain_reduction_db[1] > 3.0);
        }
    }
}
