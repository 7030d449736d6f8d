//! Adapter between the app and the simulation engine of `sim-core`.
//!
//! Everything the app needs from the engine goes through [`EngineRun`], so the frame code
//! and the panels do not depend on the engine's exact API. [`build_run`] builds one run
//! (one blade configuration with its controller, and the engine's uncontrolled twin on the
//! same disturbance given by the seed) from a `sim_core::scenario` preset with the user's
//! settings applied ([`scenario`]). The controller is designed by [`crate::control`] and
//! installed with [`EngineRun::install`].

use sim_core::control::Controller;
use sim_core::scenario::{
    ActuatorSection, ControllerSection, Scenario, VelocityFeedbackMethod, VelocityFeedbackSection,
};
use sim_core::sim::{SimState, Simulation};

use crate::settings::{BladeConfig, Schedule, Settings};

/// The text shown when no run exists and no error says why.
pub const ENGINE_MISSING: &str = "no simulation run (press Reset)";

/// One sample of a run after a step.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Sample {
    /// Simulated time [s].
    pub t_s: f64,
    /// Tip displacement [m] (positive towards the magnet).
    pub tip_m: f64,
    /// Control input (A for the electromagnet, V for the PZT; 0 without control).
    pub u: f64,
    /// Force applied by the actuator on the blade [N] (0 for the PZT, which applies a moment).
    pub actuator_force_n: f64,
    /// Aerodynamic force at the tip [N].
    pub aero_force_n: f64,
    /// Instantaneous actuator power [W] (I^2 R for the coil, pi f C V^2 for the PZT, 5.4/5.10).
    pub power_w: f64,
}

/// One simulation run the app can step.
pub trait EngineRun {
    /// Fixed plant step [s].
    fn dt_s(&self) -> f64;
    /// Advances one fixed step and returns the new samples of the controlled run and of its
    /// uncontrolled twin (same disturbance, control off).
    fn step(&mut self) -> Result<[Sample; 2], String>;
    /// Transverse deflection w(x) [m] at positions `x_m` along the blade (0 = clamp), from the
    /// modal state; fills `out`.
    fn deflection_m(&self, x_m: &[f64], out: &mut [f64]);
    /// Free length of the blade [m].
    fn length_m(&self) -> f64;
    /// Magnet (or PZT patch centre) position along the blade [m], if any.
    fn actuator_position_m(&self) -> Option<f64>;
    /// Magnet gap at the static equilibrium [m] (electromagnet configurations only).
    fn gap_m(&self) -> Option<f64>;
    /// The run's scenario (controller section "off"; see [`scenario`]).
    fn scenario(&self) -> &Scenario;
    /// Controller sample time [s].
    fn control_dt_s(&self) -> f64;
    /// Installs `controller` in the running simulation (it starts from zero state; the
    /// uncontrolled twin is not affected); None switches control off.
    fn install(&mut self, controller: Option<Box<dyn Controller>>);
    /// sim-core's built-in velocity feedback for this run.
    fn velocity_feedback(&self) -> Result<Box<dyn Controller>, String>;
}

/// Damping ratio the built-in velocity feedback adds to mode 1 (assumed: 10 %, a clearly
/// visible effect; not a thesis controller).
pub const VF_ADDED_DAMPING: f64 = 0.1;
/// Corner of the velocity feedback's filter [Hz] (assumed: between modes 2 and 3).
pub const VF_FILTER_HZ: f64 = 150.0;

/// Builds one run of `blade` with the settings, without a controller (the model installs
/// the controller afterwards, see [`crate::model::Model::set_controller`]); the disturbance is
/// given by the seed, so every run sees the same disturbance.
pub fn build_run(settings: &Settings, blade: BladeConfig) -> Result<Box<dyn EngineRun>, String> {
    let sc = scenario(settings, blade)?;
    Ok(Box::new(SimRun::new(sc)?))
}

/// Name of the sim-core preset each blade configuration starts from.
pub fn base_preset(blade: BladeConfig) -> &'static str {
    match blade {
        BladeConfig::Hollow | BladeConfig::MrPatch => "mr-patch-h2hinf",
        BladeConfig::MrFilled => "mr-filled-h2hinf",
        BladeConfig::PztPatch => "pzt-patch-h2hinf",
    }
}

/// The sim-core scenario for the settings and a blade configuration, with the controller
/// section "off" (the controller is designed and installed separately).
pub fn scenario(settings: &Settings, blade: BladeConfig) -> Result<Scenario, String> {
    let base = Scenario::preset(base_preset(blade)).map_err(|e| e.to_string())?;
    let mut v: serde_json::Value =
        serde_json::from_str(&base.to_json_string()).map_err(|e| e.to_string())?;
    v["name"] = format!("app-{}", base_preset(blade)).into();
    v["load"]["air_speed_m_s"] = settings.air_speed_m_s.into();
    v["load"]["aoa_deg"] = settings.aoa_deg.into();
    v["blade"]["added_mass_fraction"] = (settings.added_mass_pct / 100.0).into();
    if blade == BladeConfig::Hollow {
        v["blade"]["configuration"] = "hollow".into();
    }
    if v["actuator"]["kind"] == "electromagnet" {
        v["actuator"]["bias_current_a"] = settings.bias_current_a.into();
    }
    v["controller"] = serde_json::json!({"method": "off"});
    v["schedule"] = match settings.schedule {
        Schedule::Continuous => serde_json::json!({"kind": "continuous", "start_s": 0.0}),
        Schedule::Repeated => serde_json::json!({
            "kind": "repeated",
            "start_s": 0.0,
            "on_s": settings.repeat_period_s / 2.0,
            "off_s": settings.repeat_period_s / 2.0
        }),
    };
    v["seed"] = settings.seed.into();
    Scenario::from_json_str(&v.to_string()).map_err(|e| e.to_string())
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
    electromagnet: bool,
}

/// Stations along the blade at which mode shapes are tabulated for the view.
pub const VIEW_STATIONS: usize = 33;

impl SimRun {
    fn new(sc: Scenario) -> Result<Self, String> {
        let (sim, state) = sc.build().map_err(|e| e.to_string())?;
        // The same blade model the engine's modal data come from (sim_core::blade).
        let modes = sc.blade_model().map_err(|e| e.to_string())?;
        let length_m = modes.length_m;
        let n = state.modal_state().0.len().min(modes.n_modes());
        let stations_m: Vec<f64> = (0..VIEW_STATIONS)
            .map(|i| length_m * i as f64 / (VIEW_STATIONS - 1) as f64)
            .collect();
        let shapes = stations_m
            .iter()
            .map(|x| (0..n).map(|k| modes.shape(k, *x)).collect())
            .collect();
        let (actuator_position_m, electromagnet) = match &sc.actuator {
            ActuatorSection::Electromagnet { position_m, .. } => (Some(*position_m), true),
            ActuatorSection::Pzt { start_m, end_m } => (Some(0.5 * (start_m + end_m)), false),
        };
        Ok(Self {
            sc,
            sim,
            state,
            shapes,
            stations_m,
            length_m,
            actuator_position_m,
            electromagnet,
        })
    }
}

impl EngineRun for SimRun {
    fn dt_s(&self) -> f64 {
        self.sim.plant_dt_s()
    }

    fn step(&mut self) -> Result<[Sample; 2], String> {
        let o = self.sim.step(&mut self.state);
        if !self.state.stable() {
            return Err(format!(
                "the simulation diverged at t = {:.3} s (unstable closed loop or bias above the \
                 critical current); change the settings or press Reset",
                o.t_s
            ));
        }
        let controlled = Sample {
            t_s: o.t_s,
            tip_m: o.tip_m,
            u: if self.electromagnet {
                o.coil_current_a
            } else {
                o.voltage_v
            },
            actuator_force_n: o.actuator_force_n,
            aero_force_n: o.load_force_n,
            power_w: o.power_w,
        };
        let twin = Sample {
            t_s: o.t_s,
            tip_m: o.tip_uncontrolled_m,
            aero_force_n: o.load_force_n,
            ..Sample::default()
        };
        Ok([controlled, twin])
    }

    fn deflection_m(&self, x_m: &[f64], out: &mut [f64]) {
        let q = self.state.modal_state().0;
        let last = self.stations_m.len() - 1;
        for (x, o) in x_m.iter().zip(out.iter_mut()) {
            // Linear interpolation between tabulated stations.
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

    fn length_m(&self) -> f64 {
        self.length_m
    }

    fn actuator_position_m(&self) -> Option<f64> {
        self.actuator_position_m
    }

    fn gap_m(&self) -> Option<f64> {
        self.electromagnet.then(|| self.sim.equilibrium_gap_m())
    }

    fn scenario(&self) -> &Scenario {
        &self.sc
    }

    fn control_dt_s(&self) -> f64 {
        self.sim.control_dt_s()
    }

    fn install(&mut self, controller: Option<Box<dyn Controller>>) {
        self.state.set_controller(controller);
    }

    fn velocity_feedback(&self) -> Result<Box<dyn Controller>, String> {
        let mut sc = self.sc.clone();
        sc.controller = ControllerSection::VelocityFeedback(VelocityFeedbackSection {
            method: VelocityFeedbackMethod::VelocityFeedback,
            added_damping_ratio: VF_ADDED_DAMPING,
            filter_hz: VF_FILTER_HZ,
        });
        sc.controller(&self.sim)
            .map_err(|e| e.to_string())?
            .ok_or_else(|| "velocity feedback: no controller built".to_owned())
    }
}
