//! Adapter between the app and the simulation engine of `sim-core`.
//!
//! Everything the app needs from the engine goes through [`EngineRun`], so the frame code
//! and the panels do not depend on the engine's exact API. [`build_run`] builds one run
//! (one blade configuration with its controller, and the engine's uncontrolled twin on the
//! same disturbance given by the seed) from a `sim_core::scenario` preset with the user's
//! settings applied ([`scenario`]).

use sim_core::scenario::{ActuatorSection, Scenario};
use sim_core::sim::{SimState, Simulation};

use crate::settings::{BladeConfig, ControllerChoice, Schedule, Settings};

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
    /// Switches the controller of the running simulation to the one of `settings` (the new
    /// controller starts from zero state; the twin is not affected). Returns a warning when
    /// the choice is not available and the run continues without control.
    fn set_controller(
        &mut self,
        settings: &Settings,
        blade: BladeConfig,
    ) -> Result<Option<String>, String>;
}

/// Builds one run of `blade` with the settings (the controller of the settings, the
/// disturbance given by the seed, so every run sees the same disturbance). Returns the run
/// and a warning when the chosen controller is not available (the run is then uncontrolled).
pub fn build_run(
    settings: &Settings,
    blade: BladeConfig,
) -> Result<(Box<dyn EngineRun>, Option<String>), String> {
    let (sc, warning) = scenario(settings, blade)?;
    Ok((Box::new(SimRun::new(&sc)?), warning))
}
/// Name of the sim-core preset each blade configuration starts from.
fn base_preset(blade: BladeConfig) -> &'static str {
    match blade {
        BladeConfig::Hollow | BladeConfig::MrPatch => "mr-patch-h2hinf",
        BladeConfig::MrFilled => "mr-filled-h2hinf",
        BladeConfig::PztPatch => "pzt-patch-h2hinf",
    }
}

/// The controller section for a choice, and a warning when the choice is not available.
fn controller_section(
    choice: ControllerChoice,
    blade: BladeConfig,
) -> (serde_json::Value, Option<String>) {
    use serde_json::json;
    match choice {
        _ if blade == BladeConfig::Hollow => (
            json!({"method": "off"}),
            (choice != ControllerChoice::Off)
                .then(|| "the hollow blade has no actuator: running without control".to_owned()),
        ),
        ControllerChoice::Off => (json!({"method": "off"}), None),
        ControllerChoice::VelocityFeedback => (
            json!({"method": "velocity_feedback", "added_damping_ratio": 0.1, "filter_hz": 150.0}),
            None,
        ),
        other => (
            json!({"method": "off"}),
            Some(format!(
                "{} is not available yet (controller synthesis is not wired into the engine): \
                 running WITHOUT control; choose \"{}\" for a working controller",
                other.label(),
                ControllerChoice::VelocityFeedback.label()
            )),
        ),
    }
}

/// The sim-core scenario for the settings and a blade configuration.
pub fn scenario(
    settings: &Settings,
    blade: BladeConfig,
) -> Result<(Scenario, Option<String>), String> {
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
    let (controller, warning) = controller_section(settings.controller, blade);
    v["controller"] = controller;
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
    let sc = Scenario::from_json_str(&v.to_string()).map_err(|e| e.to_string())?;
    Ok((sc, warning))
}

/// A run of the sim-core engine.
struct SimRun {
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
    fn new(sc: &Scenario) -> Result<Self, String> {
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

    fn set_controller(
        &mut self,
        settings: &Settings,
        blade: BladeConfig,
    ) -> Result<Option<String>, String> {
        let (sc, warning) = scenario(settings, blade)?;
        let controller = sc.controller(&self.sim).map_err(|e| e.to_string())?;
        self.state.set_controller(controller);
        Ok(warning)
    }
}

/// Open- and closed-loop frequency responses for the Bode panel.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct BodeData {
    /// Frequencies [Hz] (log spaced).
    pub freq_hz: Vec<f64>,
    /// Open-loop magnitude, disturbance force to tip [dB re 1 m/N].
    pub open_mag_db: Vec<f64>,
    /// Open-loop phase [deg].
    pub open_phase_deg: Vec<f64>,
    /// Closed-loop magnitude [dB] (empty without controller).
    pub closed_mag_db: Vec<f64>,
    /// Closed-loop phase [deg].
    pub closed_phase_deg: Vec<f64>,
    /// Natural frequencies of the modes [Hz].
    pub modes_hz: Vec<f64>,
    /// Multiplicative uncertainty |Delta_m| (4.7) [dB], same frequencies (may be empty).
    pub delta_m_db: Vec<f64>,
    /// |W1| [dB] of the design, same frequencies (may be empty).
    pub w1_db: Vec<f64>,
    /// Where the controller comes from (e.g. "Riccati Hinf, designed live in 3 ms").
    pub controller_source: String,
}

/// Computes the Bode data for the settings: the open loop from the engine's modal data
/// (disturbance load at the tip to tip displacement, sum over modes of
/// phi_tip phi_load / (w_n^2 - w^2 + 2 j zeta_n w_n w), the blade alone, i.e. without the
/// linearised magnet stiffness). The closed loop needs the linear plant and controller
/// (sim_core::plant, synthesis), not on main yet: left empty and said so.
pub fn bode(settings: &Settings) -> Result<BodeData, String> {
    let (sc, _) = scenario(settings, settings.blade)?;
    let modes = sc.sim_config().map_err(|e| e.to_string())?.modes;
    let n = 400;
    let (f0, f1) = (1.0f64, 1000.0f64);
    let freq_hz: Vec<f64> = (0..n)
        .map(|i| f0 * (f1 / f0).powf(i as f64 / (n - 1) as f64))
        .collect();
    let mut open_mag_db = Vec::with_capacity(n);
    let mut open_phase_deg = Vec::with_capacity(n);
    let mut prev_phase: Option<f64> = None;
    for f in &freq_hz {
        let w = f * std::f64::consts::TAU;
        let (mut re, mut im) = (0.0, 0.0);
        for k in 0..modes.omega_rad_s.len() {
            let wk = modes.omega_rad_s[k];
            let num = modes.phi_tip[k] * modes.phi_load[k];
            let (a, b) = (wk * wk - w * w, 2.0 * modes.zeta[k] * wk * w);
            let d = a * a + b * b;
            re += num * a / d;
            im -= num * b / d;
        }
        open_mag_db.push(20.0 * re.hypot(im).max(1e-300).log10());
        let mut ph = im.atan2(re).to_degrees();
        if let Some(p) = prev_phase {
            while ph - p > 180.0 {
                ph -= 360.0;
            }
            while ph - p < -180.0 {
                ph += 360.0;
            }
        }
        prev_phase = Some(ph);
        open_phase_deg.push(ph);
    }
    Ok(BodeData {
        freq_hz,
        open_mag_db,
        open_phase_deg,
        closed_mag_db: Vec::new(),
        closed_phase_deg: Vec::new(),
        modes_hz: modes
            .omega_rad_s
            .iter()
            .map(|w| w / std::f64::consts::TAU)
            .collect(),
        delta_m_db: Vec::new(),
        w1_db: Vec::new(),
        controller_source: "closed loop, Delta_m and W1 not available yet (linear plant and \
            synthesis not on main); open loop = blade alone from the engine's modes"
            .to_owned(),
    })
}
