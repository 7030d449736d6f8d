//! A scenario's run: the engine of its plant model with the design service's controller
//! (the top of the crate: it uses the scenario, the design service and the engine).

use super::design::design;
use super::{Scenario, ScenarioError};
use crate::lti::Controller;
use crate::sim::{SimState, Simulation};

impl Scenario {
    /// The scenario's run-time controller (None if the section says off): the design
    /// service's checked design ([`design::design`]).
    pub fn controller(&self) -> Result<Option<Box<dyn Controller>>, ScenarioError> {
        Ok(match design(self)? {
            Some(d) => Some(d.controller()?),
            None => None,
        })
    }

    /// Validates and builds the engine and its initial state (with the controller).
    pub fn build(&self) -> Result<(Simulation, SimState), ScenarioError> {
        let sim = Simulation::new(self.sim_config()?)?;
        let controller = self.controller()?;
        let state = sim.initial_state(controller);
        Ok((sim, state))
    }
}
