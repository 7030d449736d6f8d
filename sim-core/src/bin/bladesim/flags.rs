//! Errors name the flag the user wrote (`--tip-mass-ratio`), not the library's field name
//! (`point_mass_ratio`) that the value was checked under.

use sim_core::actuator::ActuatorError;
use sim_core::aero::AeroError;
use sim_core::blade::BladeError;
use sim_core::plant::PlantError;
use sim_core::scenario::ScenarioError;
use sim_core::sim::SimError;
use sim_core::validate::RangeError;

fn blade(b: &BladeError) -> Option<&RangeError> {
    match b {
        BladeError::Range(r) => Some(r),
        _ => None,
    }
}

fn actuator(a: &ActuatorError) -> Option<&RangeError> {
    match a {
        ActuatorError::Range(r) => Some(r),
        _ => None,
    }
}

fn aero(a: &AeroError) -> Option<&RangeError> {
    match a {
        AeroError::Range(r) => Some(r),
        _ => None,
    }
}

fn plant(p: &PlantError) -> Option<&RangeError> {
    match p {
        PlantError::Range(r) => Some(r),
        PlantError::Blade(b) => blade(b),
        PlantError::Actuator(a) => actuator(a),
        _ => None,
    }
}

fn sim(s: &SimError) -> Option<&RangeError> {
    match s {
        SimError::Range(r) => Some(r),
        SimError::Aero(a) => aero(a),
        _ => None,
    }
}

/// The range error inside `e`, if `e` is one of the library's errors that wraps one.
fn range_error(e: &anyhow::Error) -> Option<&RangeError> {
    if let Some(r) = e.downcast_ref::<RangeError>() {
        return Some(r);
    }
    if let Some(b) = e.downcast_ref::<BladeError>() {
        return blade(b);
    }
    if let Some(a) = e.downcast_ref::<AeroError>() {
        return aero(a);
    }
    if let Some(a) = e.downcast_ref::<ActuatorError>() {
        return actuator(a);
    }
    if let Some(p) = e.downcast_ref::<PlantError>() {
        return plant(p);
    }
    if let Some(s) = e.downcast_ref::<SimError>() {
        return sim(s);
    }
    match e.downcast_ref::<ScenarioError>()? {
        ScenarioError::Range(r) => Some(r),
        ScenarioError::Sim(s) => sim(s),
        ScenarioError::Blade(b) => blade(b),
        ScenarioError::Plant(p) => plant(p),
        _ => None,
    }
}

/// Renames the field of a range error in `r` to its flag: `flags` pairs the library's field
/// name with the flag (`("point_mass_ratio", "--tip-mass-ratio")`). Other errors pass through.
pub fn named<T, E: Into<anyhow::Error>>(
    r: Result<T, E>,
    flags: &[(&str, &str)],
) -> anyhow::Result<T> {
    r.map_err(|e| {
        let e: anyhow::Error = e.into();
        let renamed = range_error(&e).and_then(|range| {
            let (_, flag) = flags.iter().find(|(field, _)| *field == range.field)?;
            Some(RangeError {
                field: (*flag).to_owned(),
                ..range.clone()
            })
        });
        match renamed {
            Some(r) => r.into(),
            None => e,
        }
    })
}
