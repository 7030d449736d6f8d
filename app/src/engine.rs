//! Adapter between the app and the simulation engine of `sim-core`.
//!
//! Everything the app needs from the engine goes through [`EngineRun`], so the frame code
//! and the panels do not depend on the engine's exact API. [`build_run`] builds one run
//! (one blade configuration with its controller, and the engine's uncontrolled twin on the
//! same disturbance given by the seed) from the settings' `sim_core::scenario` ([`scenario`]):
//! the preset itself when the settings are a preset's, so the page runs what `bladesim
//! simulate --preset` runs. The controller is designed by sim-core's design service
//! ([`crate::control`]) and installed with [`EngineRun::install`].

use sim_core::lti::Controller;
use sim_core::scenario::design::ControllerChoice;
use sim_core::scenario::{ActuatorSection, Choices, Scenario, base_preset};
use sim_core::sim::{SimState, Simulation, StepOutput};

use crate::settings::{BladeConfig, Schedule, Settings};

/// The text shown when no run exists and no error says why.
pub const ENGINE_MISSING: &str = "no simulation run (press Reset)";

/// One simulation run the app can step.
pub trait EngineRun {
    /// Fixed plant step [s].
    fn dt_s(&self) -> f64;
    /// Advances one fixed step and returns its output (the controlled run and its
    /// uncontrolled twin on the same disturbance).
    fn step(&mut self) -> Result<StepOutput, String>;
    /// Transverse deflection w(x) [m] at positions `x_m` along the blade (0 = clamp), from the
    /// modal state; fills `out`.
    fn deflection_m(&self, x_m: &[f64], out: &mut [f64]);
    /// The same for the uncontrolled twin (the blade view's ghost).
    fn twin_deflection_m(&self, x_m: &[f64], out: &mut [f64]);
    /// Free length of the blade [m].
    fn length_m(&self) -> f64;
    /// Magnet (or PZT patch centre) position along the blade [m], if any.
    fn actuator_position_m(&self) -> Option<f64>;
    /// Magnet gap at the static equilibrium [m] (electromagnet configurations only).
    fn gap_m(&self) -> Option<f64>;
    /// The bias current above which the blade is pulled onto the magnet [A] (electromagnet
    /// configurations only).
    fn critical_bias_current_a(&self) -> Option<f64>;
    /// The run's scenario (with the settings' controller section).
    fn scenario(&self) -> &Scenario;
    /// Installs `controller` in the running simulation (it starts from zero state; the
    /// uncontrolled twin is not affected); None switches control off.
    fn install(&mut self, controller: Option<Box<dyn Controller>>);
    /// Holds the installed controller back (`false`, the engine's override) or lets the
    /// schedule run it (`true`); the switch is bumpless (sim-core's `bumpless_switch`).
    fn set_control_on(&mut self, on: bool);
    /// Changes the air speed and angle of attack of the running simulation (no restart: the
    /// change of the steady force acts as a step on both plants); on error nothing changes.
    fn set_load(&mut self, air_speed_m_s: f64, aoa_deg: f64) -> Result<(), String>;
    /// Continues the running simulation on the plant of `sc` (a new bias, added mass or
    /// sensor position) without a restart: time goes on, the blade keeps its deflection and
    /// velocity and the running controller keeps running. On error nothing changes (the
    /// caller restarts the run).
    fn retarget(&mut self, sc: Scenario) -> Result<(), String>;
}

/// Builds one run of `blade` with the settings, without a controller (the model installs
/// the controller afterwards, see [`crate::model::Model::set_controller`]); the disturbance is
/// given by the seed, so every run sees the same disturbance.
pub fn build_run(settings: &Settings, blade: BladeConfig) -> Result<Box<dyn EngineRun>, String> {
    let sc = scenario(settings, blade)?;
    Ok(Box::new(SimRun::new(sc)?))
}

/// The sim-core scenario of the settings for a run of `blade`: the settings' preset when it
/// is of this blade, else the blade's nominal preset ([`base_preset`]), with the user's load,
/// added mass, bias, schedule, seed and controller on top. For a preset's own settings it is
/// that preset (so the page and the CLI compute the same run).
pub fn scenario(settings: &Settings, blade: BladeConfig) -> Result<Scenario, String> {
    let preset = settings
        .preset
        .scenario_id()
        .and_then(|id| Scenario::preset(&id).ok())
        .filter(|sc| sc.blade_config() == blade);
    let mut sc = match preset {
        Some(sc) => sc,
        None => Scenario::preset(base_preset(blade)).map_err(|e| e.to_string())?,
    };
    if blade == BladeConfig::Hollow {
        sc.actuator = ActuatorSection::None;
    }
    let sc = match (settings.schedule, sc.schedule) {
        (Schedule::Continuous, sim_core::sim::Schedule::Continuous { .. }) => sc,
        (Schedule::Continuous, sim_core::sim::Schedule::Repeated { start_s, .. }) => Scenario {
            schedule: sim_core::sim::Schedule::Continuous { start_s },
            ..sc
        },
        (Schedule::Continuous, sim_core::sim::Schedule::Off) => Scenario {
            schedule: sim_core::sim::Schedule::Continuous { start_s: 0.0 },
            ..sc
        },
        (Schedule::Repeated, _) => sc.with_repeated_control(
            settings.repeat_period_s / 2.0,
            settings.repeat_period_s / 2.0,
        ),
    };
    // The user's choices through sim-core's one rule (the CLI's flags take the same path).
    sc.with_choices(&choices(settings))
        .map_err(|e| e.to_string())
}

/// The blades the settings run: the main blade, then the compare blades not already in.
pub fn blades(settings: &Settings) -> Vec<BladeConfig> {
    let mut wanted = vec![settings.blade];
    for blade in &settings.compare {
        if !wanted.contains(blade) {
            wanted.push(*blade);
        }
    }
    wanted
}

/// Whether every run of the settings can start: its scenario and plant build (a bias above
/// the configuration's critical current is refused here, naming that current), so a patch the
/// engine cannot run is refused before it is stored.
pub fn check_runnable(settings: &Settings) -> Result<(), String> {
    for blade in blades(settings) {
        scenario(settings, blade)?
            .plant_model()
            .map_err(|e| e.to_string())?;
    }
    Ok(())
}

/// The settings' controller (method, weighting design, edited weights, your controller) as
/// sim-core's choice ([`choices`] applies it with the rest).
pub fn controller_choice(settings: &Settings) -> ControllerChoice {
    ControllerChoice {
        method: settings.controller,
        design: settings.design,
        weights: settings.weights,
        lqg: settings.lqg_weights,
        custom: settings.custom_controller.clone(),
    }
}

/// Checks the settings' custom controller on the main blade's plant (the design service's
/// checks); the error says why it cannot run.
fn check_custom(settings: &Settings) -> Result<(), String> {
    let sc = scenario(settings, settings.blade)?;
    sim_core::scenario::design::design(&sc)
        .map(|_| ())
        .map_err(|e| e.to_string())
}

/// Whether the settings can run, checked where a patch is applied (`set()`, a lesson step, a
/// stored or linked state), not in [`Settings::validate`]: every run's plant builds (a bias
/// above the critical current is refused, naming it) and your controller passes the design
/// service's checks on the main blade.
pub fn admit(settings: &Settings) -> Result<(), String> {
    check_runnable(settings)?;
    // In the sandbox your controller runs whatever the checks say (the page names why).
    if settings.controller == crate::settings::DesignMethod::Custom && !settings.sandbox {
        check_custom(settings)?;
    }
    Ok(())
}

/// Whether going from `before` to `after` may be applied: [`admit`], except that leaving the
/// sandbox is always allowed (the app then brings back the last controller that passed).
pub fn admit_change(before: &Settings, after: &Settings) -> Result<(), String> {
    if before.sandbox && !after.sandbox {
        check_runnable(after)
    } else {
        admit(after)
    }
}

/// Stored settings that cannot run made runnable: the first field (in the settings' order)
/// whose default makes them run falls back to it with a warning naming it; all defaults if
/// none does. The page never starts dead.
pub fn admit_stored(settings: Settings) -> (Settings, Vec<String>) {
    let Err(why) = admit(&settings) else {
        return (settings, Vec::new());
    };
    let default = Settings::default();
    let (Ok(serde_json::Value::Object(ours)), Ok(serde_json::Value::Object(base))) = (
        serde_json::to_value(&settings),
        serde_json::to_value(&default),
    ) else {
        return (
            default,
            vec![format!("stored settings cannot run ({why}); defaults used")],
        );
    };
    for (key, value) in &ours {
        let Some(d) = base.get(key).filter(|d| *d != value) else {
            continue;
        };
        let mut fixed = ours.clone();
        fixed.insert(key.clone(), d.clone());
        if let Ok(s) = serde_json::from_value::<Settings>(serde_json::Value::Object(fixed))
            && s.validate().is_ok()
            && admit(&s).is_ok()
        {
            let warning = crate::elide::elide_input(&format!(
                "stored setting '{key}' = {value} cannot run ({why}); its default {d} is used"
            ));
            return (s, vec![warning]);
        }
    }
    (
        default,
        vec![format!("stored settings cannot run ({why}); defaults used")],
    )
}

/// The settings as sim-core's [`Choices`]: load, plant, sensor, seed and controller.
pub fn choices(settings: &Settings) -> Choices {
    Choices {
        air_speed_m_s: Some(settings.air_speed_m_s),
        aoa_deg: Some(settings.aoa_deg),
        added_mass_pct: Some(settings.added_mass_pct),
        bias_current_a: Some(settings.bias_current_a),
        model: Some(settings.blade_model),
        lumped_elements: Some(settings.lumped_elements),
        sensor_position_m: Some(settings.sensor_position_m),
        seed: Some(settings.seed),
        controller: Some(controller_choice(settings)),
    }
}

/// A run of the sim-core engine.
struct SimRun {
    sc: Scenario,
    sim: Simulation,
    state: SimState,
    /// Mode shapes at [`VIEW_STATIONS`] stations: `shapes[station][mode]`.
    shapes: Vec<Vec<f64>>,
    stations_m: Vec<f64>,
    length_m: f64,
    actuator_position_m: Option<f64>,
}

/// Stations along the blade at which mode shapes are tabulated for the view.
pub const VIEW_STATIONS: usize = 33;

impl SimRun {
    /// Deflection at `x_m` of modal displacements `q`, interpolated between the tabulated
    /// stations.
    fn deflection_of(&self, q: &[f64], x_m: &[f64], out: &mut [f64]) {
        let last = self.stations_m.len() - 1;
        for (x, o) in x_m.iter().zip(out.iter_mut()) {
            let f = (x / self.length_m).clamp(0.0, 1.0) * last as f64;
            let i = (f.floor() as usize).min(last.saturating_sub(1));
            let t = f - i as f64;
            let w = |s: usize| {
                self.shapes[s]
                    .iter()
                    .zip(q)
                    .map(|(p, q)| p * q)
                    .sum::<f64>()
            };
            *o = (1.0 - t) * w(i) + t * w((i + 1).min(last));
        }
    }

    fn new(sc: Scenario) -> Result<Self, String> {
        let sim = Simulation::new(sc.sim_config().map_err(|e| e.to_string())?)
            .map_err(|e| e.to_string())?;
        let state = sim.initial_state(None);
        Self::with_state(sc, sim, state)
    }

    fn with_state(sc: Scenario, sim: Simulation, state: SimState) -> Result<Self, String> {
        // The blade model the engine's modal data come from (sim_core::plant::PlantModel).
        let modes = sim
            .blade_model()
            .ok_or_else(|| "the engine has no blade model".to_owned())?;
        let length_m = modes.length_m;
        let n = state.modal_state().0.len().min(modes.n_modes());
        let stations_m: Vec<f64> = (0..VIEW_STATIONS)
            .map(|i| length_m * i as f64 / (VIEW_STATIONS - 1) as f64)
            .collect();
        let shapes = stations_m
            .iter()
            .map(|x| (0..n).map(|k| modes.shape(k, *x)).collect())
            .collect();
        let actuator_position_m = match &sc.actuator {
            ActuatorSection::None => None,
            _ => Some(sim.actuator_position_m()),
        };
        Ok(Self {
            sc,
            sim,
            state,
            shapes,
            stations_m,
            length_m,
            actuator_position_m,
        })
    }
}

impl EngineRun for SimRun {
    fn dt_s(&self) -> f64 {
        self.sim.plant_dt_s()
    }

    fn step(&mut self) -> Result<StepOutput, String> {
        let o = self.sim.step(&mut self.state);
        if !self.state.stable() {
            return Err(format!(
                "the simulation diverged at t = {:.3} s (unstable closed loop or bias above the \
                 critical current); change the settings or press Reset",
                o.t_s
            ));
        }
        Ok(o)
    }

    fn deflection_m(&self, x_m: &[f64], out: &mut [f64]) {
        self.deflection_of(self.state.modal_state().0, x_m, out);
    }

    fn twin_deflection_m(&self, x_m: &[f64], out: &mut [f64]) {
        self.deflection_of(self.state.twin_modal_state().0, x_m, out);
    }

    fn length_m(&self) -> f64 {
        self.length_m
    }

    fn actuator_position_m(&self) -> Option<f64> {
        self.actuator_position_m
    }

    fn gap_m(&self) -> Option<f64> {
        self.sim
            .nominal_gap_m()
            .map(|_| self.sim.equilibrium_gap_m())
    }

    fn critical_bias_current_a(&self) -> Option<f64> {
        self.sim.critical_bias_current_a()
    }

    fn scenario(&self) -> &Scenario {
        &self.sc
    }

    fn install(&mut self, controller: Option<Box<dyn Controller>>) {
        self.state.set_controller(controller);
    }

    fn set_control_on(&mut self, on: bool) {
        self.state.set_override((!on).then_some(false));
    }

    fn set_load(&mut self, air_speed_m_s: f64, aoa_deg: f64) -> Result<(), String> {
        self.sim
            .set_load(&mut self.state, air_speed_m_s, aoa_deg)
            .map_err(|e| e.to_string())?;
        self.sc.load.air_speed_m_s = air_speed_m_s;
        self.sc.load.aoa_deg = aoa_deg;
        Ok(())
    }

    fn retarget(&mut self, sc: Scenario) -> Result<(), String> {
        let sim = Simulation::new(sc.sim_config().map_err(|e| e.to_string())?)
            .map_err(|e| e.to_string())?;
        sim.carry_over(&self.sim, &mut self.state)
            .map_err(|e| e.to_string())?;
        let placeholder = sim.initial_state(None);
        let state = std::mem::replace(&mut self.state, placeholder);
        *self = Self::with_state(sc, sim, state)?;
        Ok(())
    }
}
