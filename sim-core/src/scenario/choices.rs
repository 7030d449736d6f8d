//! The one rule from a user's choices to a scenario: the CLI's flags, the app's settings (and so
//! share links and lessons) fill a [`Choices`] and apply it with [`Scenario::with_choices`].
//! Each choice sets its own fields and nothing else, and whether a shipped design runs is
//! decided by the design service from the finished scenario, so the order in which a user
//! gave the choices never matters.

use super::design::ControllerChoice;
use super::{ActuatorSection, Scenario, ScenarioError, StructuralModel};

/// What a user may choose on top of a preset or scenario file (`None`: keep the scenario's).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Choices {
    /// Air speed of the jet, m/s.
    pub air_speed_m_s: Option<f64>,
    /// Angle of attack, degrees.
    pub aoa_deg: Option<f64>,
    /// Added mass, % of the blade's mass.
    pub added_mass_pct: Option<f64>,
    /// Bias current of the electromagnet, A (ignored without an electromagnet).
    pub bias_current_a: Option<f64>,
    /// Structural model: the equivalent beam or the lumped model.
    pub model: Option<StructuralModel>,
    /// Elements of the lumped model.
    pub lumped_elements: Option<usize>,
    /// Sensor position along the blade, m.
    pub sensor_position_m: Option<f64>,
    /// Seed of the load and the sensor noise.
    pub seed: Option<u64>,
    /// The controller: method, weighting design, edited weights, custom controller.
    pub controller: Option<ControllerChoice>,
}

impl Scenario {
    /// This scenario with `choices` applied and validated: an error names the field, the value
    /// and the allowed range, and leaves `self` as it was. The plant's choices and the
    /// controller's touch different fields, so applying them one at a time in any order gives
    /// the same scenario (a test checks every pair).
    pub fn with_choices(&self, choices: &Choices) -> Result<Scenario, ScenarioError> {
        let mut sc = self.clone();
        if let Some(v) = choices.air_speed_m_s {
            sc.load.air_speed_m_s = v;
        }
        if let Some(a) = choices.aoa_deg {
            sc.load.aoa_deg = a;
        }
        if let Some(m) = choices.added_mass_pct {
            sc.blade.added_mass_fraction = m / 100.0;
        }
        if let (Some(b), ActuatorSection::Electromagnet { bias_current_a, .. }) =
            (choices.bias_current_a, &mut sc.actuator)
        {
            *bias_current_a = b;
        }
        if let Some(m) = choices.model {
            sc.blade.model = m;
        }
        if let Some(n) = choices.lumped_elements {
            sc.blade.elements = n;
        }
        // A micrometre is the same place (a slider's 0.70 may be 0.7000000000000001), so the
        // design made for it still applies.
        if let Some(x) = choices.sensor_position_m
            && (x - sc.sensor.position_m).abs() > 1e-6
        {
            sc.sensor.position_m = x;
        }
        if let Some(s) = choices.seed {
            sc.seed = s;
        }
        if let Some(c) = &choices.controller {
            sc = sc.with_controller(c);
        }
        sc.validate()?;
        Ok(sc)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenario::design::{DesignSource, design_if_fast};
    use crate::synthesis::DesignMethod;

    fn one(f: impl FnOnce(&mut Choices)) -> Choices {
        let mut c = Choices::default();
        f(&mut c);
        c
    }

    #[test]
    fn every_pair_of_choices_gives_the_same_scenario_in_both_orders() {
        let mut hinf = ControllerChoice::of(DesignMethod::Hinf, 2);
        hinf.design = 2;
        let all = [
            one(|c| c.sensor_position_m = Some(0.6)),
            one(|c| c.controller = Some(ControllerChoice::of(DesignMethod::Mixed, 1))),
            one(|c| c.controller = Some(ControllerChoice::of(DesignMethod::Mixed, 2))),
            one(|c| c.controller = Some(hinf.clone())),
            one(|c| c.controller = Some(ControllerChoice::of(DesignMethod::Lqg, 1))),
            one(|c| c.bias_current_a = Some(1.5)),
            one(|c| c.added_mass_pct = Some(12.0)),
            one(|c| c.model = Some(StructuralModel::Lumped)),
            one(|c| c.lumped_elements = Some(9)),
            one(|c| c.air_speed_m_s = Some(12.0)),
            one(|c| c.seed = Some(7)),
        ];
        for preset in ["mr-patch-h2hinf", "pzt-patch-h2hinf", "mr-filled-h2hinf"] {
            let base = Scenario::preset(preset).expect("preset");
            for (i, a) in all.iter().enumerate() {
                for b in &all[i + 1..] {
                    let ab = base.with_choices(a).and_then(|s| s.with_choices(b));
                    let ba = base.with_choices(b).and_then(|s| s.with_choices(a));
                    let (Ok(ab), Ok(ba)) = (ab, ba) else {
                        panic!("{preset}: {a:?} then {b:?} is a valid scenario");
                    };
                    // Two controller choices: the later one wins in either order.
                    if a.controller.is_some() && b.controller.is_some() {
                        continue;
                    }
                    assert_eq!(ab, ba, "{preset}: {a:?} and {b:?} commute");
                }
            }
        }
    }

    #[test]
    fn a_shipped_design_runs_only_on_the_plant_and_weights_it_was_made_for() {
        let base = Scenario::preset("mr-patch-h2hinf").expect("preset");
        // "shipped", or "synthesis" when only an LMI would make it.
        let fast = |sc: &Scenario| match design_if_fast(sc, false).expect("designs") {
            Some(Some(d)) if matches!(d.source, DesignSource::Shipped(_)) => "shipped",
            None => "synthesis",
            other => panic!("{other:?}"),
        };
        // The preset: its shipped design, at once.
        assert_eq!(fast(&base), "shipped");
        let moved = one(|c| c.sensor_position_m = Some(0.6));
        let d1 = one(|c| c.controller = Some(ControllerChoice::of(DesignMethod::Mixed, 1)));
        for sc in [
            base.with_choices(&moved).and_then(|s| s.with_choices(&d1)),
            base.with_choices(&d1).and_then(|s| s.with_choices(&moved)),
        ] {
            let sc = sc.expect("valid");
            assert_eq!(fast(&sc), "synthesis", "sensor at 0.6 m: live");
        }
        // The shipped Design-2 for its own plant, live once the bias changes.
        let d2 = base
            .with_choices(&one(|c| {
                c.controller = Some(ControllerChoice::of(DesignMethod::Mixed, 2));
            }))
            .expect("valid");
        assert_eq!(fast(&d2), "shipped");
        let biased = d2
            .with_choices(&one(|c| c.bias_current_a = Some(1.5)))
            .expect("valid");
        assert_eq!(fast(&biased), "synthesis");
    }
}
