//! A scenario's run: the engine of its plant model with the design service's controller
//! (the top of the crate: it uses the scenario, the design service and the engine).

use super::design::design;
use super::{Scenario, ScenarioError};
use crate::lti::Controller;
use crate::sim::{Recorder, SimState, Simulation};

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

/// What a run keeps of its time series.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Recording {
    /// Every sample at the scenario's record rate over the whole run (plots, CSV, spectra).
    Full,
    /// Only the metrics (every plant step counts; a few samples kept).
    MetricsOnly,
}

/// A finished run: the engine it ran on and what it recorded.
#[derive(Debug)]
pub struct Run {
    /// The engine (its configuration: modes, critical current, rates).
    pub sim: Simulation,
    /// The recorder, with the metrics of every plant step.
    pub recorder: Recorder,
}

impl Scenario {
    /// Builds the scenario and runs it for `duration_s` (the one way every caller runs a
    /// scenario to its end: `simulate`, the seed statistics, the measurements, `reproduce`).
    pub fn run(&self, recording: Recording) -> Result<Run, ScenarioError> {
        let (sim, mut state) = self.build()?;
        let steps = (self.duration_s / sim.plant_dt_s()).round() as u64;
        let (rate_hz, capacity) = match recording {
            Recording::Full => (
                self.rates.record_hz,
                ((self.duration_s * self.rates.record_hz).ceil() as usize).saturating_add(2),
            ),
            Recording::MetricsOnly => (10.0, 16),
        };
        let mut recorder = Recorder::new(sim.plant_dt_s(), rate_hz, capacity);
        sim.run_steps(&mut state, steps, &mut recorder);
        Ok(Run { sim, recorder })
    }
}
