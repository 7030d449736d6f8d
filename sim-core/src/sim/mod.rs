//! Fixed-step, multi-rate simulation engine (thesis chapter 5).
//!
//! Built like rapier's pipeline: [`Simulation`] holds only constants precomputed at build time
//! (the exact zero-order-hold 2x2 block of every mode, mode-shape values, actuator and load
//! constants); [`SimState`] holds everything that changes (modal states of the controlled plant
//! and of its uncontrolled twin, coil current, controller, random streams, time). The caller
//! decides how many fixed steps to run (`Simulation::step` advances one plant step); the engine
//! never reads a clock.
//!
//! Per plant step (default 10 kHz): the load process is advanced once and applied to both
//! plants; the electromagnet force is evaluated from the actual gap of each plant (contact
//! included); every mode is advanced exactly over the step with its modal force held. Every
//! `plant_rate / control_rate` steps (default 5) the controller is sampled with the noisy
//! sensor displacement and its command is held until the next sample.
//!
//! Displacements are relative to the loaded static equilibrium (steady drag and bias force).
//! The nominal gap (section 5.4: "in practice the gap is set to 1 mm") is the gap at rest under
//! the steady load with the magnet off, as an experimenter sets it; the bias current then pulls
//! the blade closer, to the equilibrium gap that the engine finds by a static solve at the
//! magnet. If the bias is too large for any equilibrium, displacements refer to the rest and the
//! blade snaps onto the magnet (penalty contact).
//!
//! The uncontrolled twin is the same plant with the controller off (coil at the bias current,
//! no command), driven by the identical load sequence, so "controlled vs uncontrolled" compares
//! the same disturbance.

mod actuator_model;
mod modal;
mod recorder;

pub use actuator_model::{
    ActuatorParams, ContactParams, ElectromagnetParams, LoadParams, PztParams,
};
pub use modal::{ModalPoints, ModeStep};
pub use recorder::{Metrics, Recorder};

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::StandardNormal;
use serde::{Deserialize, Serialize};
use thiserror::Error;

use crate::control::Controller;

/// Errors of the engine's construction.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum SimError {
    /// The modal description is inconsistent.
    #[error("modal model: {0}")]
    Modal(String),
    /// A rate or parameter is out of range.
    #[error(transparent)]
    Range(#[from] crate::validate::RangeError),
    /// Other inconsistency (message says which).
    #[error("{0}")]
    Invalid(String),
}

/// When the controller is on.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum Schedule {
    /// Never (uncontrolled run).
    Off,
    /// On from `start_s` to the end (Figs 5.8a, 5.17, 5.26a, 5.33a).
    Continuous {
        /// Switch-on time, s.
        start_s: f64,
    },
    /// From `start_s`: `on_s` on, then `off_s` off, repeated (Figs 5.9, 5.18, 5.26b, 5.33b).
    Repeated {
        /// Time of the first switch-on, s.
        start_s: f64,
        /// Length of each on phase, s.
        on_s: f64,
        /// Length of each off phase, s.
        off_s: f64,
    },
}

impl Schedule {
    /// Whether control is scheduled on at time `t_s`.
    pub fn is_on(&self, t_s: f64) -> bool {
        match *self {
            Schedule::Off => false,
            Schedule::Continuous { start_s } => t_s >= start_s,
            Schedule::Repeated {
                start_s,
                on_s,
                off_s,
            } => {
                if t_s < start_s {
                    return false;
                }
                let period = on_s + off_s;
                if period <= 0.0 {
                    return true;
                }
                (t_s - start_s).rem_euclid(period) < on_s
            }
        }
    }
}

/// Everything the engine needs, already in engine units (a [`crate::scenario::Scenario`] builds
/// one).
#[derive(Debug, Clone, PartialEq)]
pub struct SimConfig {
    /// Modal description (every mode to simulate).
    pub modes: ModalPoints,
    /// Actuator law.
    pub actuator: ActuatorParams,
    /// Load process.
    pub load: LoadParams,
    /// Standard deviation of the sensor noise, m (white, per controller sample).
    pub sensor_noise_std_m: f64,
    /// Plant rate, Hz.
    pub plant_rate_hz: f64,
    /// Controller rate, Hz (the plant rate must be an integer multiple of it).
    pub control_rate_hz: f64,
    /// Control schedule.
    pub schedule: Schedule,
    /// Time after each switch-on that is left out of the "controlled" metrics, s.
    pub settle_s: f64,
    /// Seed of the load and sensor-noise streams.
    pub seed: u64,
}

/// One plant step's outputs (all displacements relative to the static equilibrium).
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct StepOutput {
    /// Time at the end of the step, s.
    pub t_s: f64,
    /// Tip displacement of the controlled plant, m.
    pub tip_m: f64,
    /// Sensor displacement (without noise) of the controlled plant, m.
    pub sensor_m: f64,
    /// Tip displacement of the uncontrolled twin, m.
    pub tip_uncontrolled_m: f64,
    /// Sensor displacement of the uncontrolled twin, m.
    pub sensor_uncontrolled_m: f64,
    /// Controller command before limits (A for the magnet, V for the PZT).
    pub command: f64,
    /// Total coil current i0 + ic after driver limits and coil lag, A (0 for a PZT).
    pub coil_current_a: f64,
    /// Applied PZT voltage after driver limits, V (0 for a magnet).
    pub voltage_v: f64,
    /// Actuator force on the blade, N (magnet, contact excluded) or moment, N m (PZT).
    pub actuator_force_n: f64,
    /// Aerodynamic load, N (steady plus fluctuating).
    pub load_force_n: f64,
    /// Actuator power, W: I^2 R (5.9) or pi f C V^2 (5.10).
    pub power_w: f64,
    /// Gap between blade and magnet, m (nominal gap for a PZT).
    pub gap_m: f64,
    /// Whether the controller was on during the step.
    pub control_on: bool,
    /// Whether the step counts for the "controlled" metrics (on and settled, or the whole run if
    /// the schedule is off).
    pub in_metrics_window: bool,
    /// Whether the blade touched the magnet during the step.
    pub in_contact: bool,
}

/// Modal state of one plant (deviation from the static equilibrium).
#[derive(Debug, Clone, PartialEq)]
struct PlantState {
    q: Vec<f64>,
    v: Vec<f64>,
    coil_current_a: f64,
}

impl PlantState {
    fn new(n: usize, i0: f64) -> Self {
        Self {
            q: vec![0.0; n],
            v: vec![0.0; n],
            coil_current_a: i0,
        }
    }
}

/// Everything that changes during a run.
#[derive(Debug)]
pub struct SimState {
    controlled: PlantState,
    twin: PlantState,
    controller: Option<Box<dyn Controller>>,
    override_on: Option<bool>,
    command: f64,
    was_on: bool,
    on_since_s: f64,
    load_rng: ChaCha8Rng,
    noise_rng: ChaCha8Rng,
    buffeting_n: f64,
    shedding_phase_rad: f64,
    shedding_phase_drift_rad: f64,
    step_index: u64,
    stable: bool,
    last: StepOutput,
}

impl SimState {
    /// Replaces the controller (or removes it with `None`). The new controller starts from a
    /// zero state (reset): its first command is its feed-through times the measurement, and the
    /// coil current stays continuous (coil lag), so the blade feels no jump.
    pub fn set_controller(&mut self, controller: Option<Box<dyn Controller>>) {
        self.controller = controller;
        if let Some(c) = self.controller.as_mut() {
            c.reset();
        }
        self.command = 0.0;
    }

    /// Forces control on (`Some(true)`), off (`Some(false)`) or back to the schedule (`None`).
    pub fn set_override(&mut self, on: Option<bool>) {
        self.override_on = on;
    }

    /// Whether the run is still stable (no divergence, no NaN). Once false, `step` does nothing.
    pub fn stable(&self) -> bool {
        self.stable
    }

    /// Simulated time, s.
    pub fn time_s(&self) -> f64 {
        self.last.t_s
    }

    /// Number of plant steps taken.
    pub fn steps(&self) -> u64 {
        self.step_index
    }

    /// The output of the last step.
    pub fn last_output(&self) -> &StepOutput {
        &self.last
    }

    /// Modal displacements and velocities of the controlled plant (deviation from equilibrium).
    pub fn modal_state(&self) -> (&[f64], &[f64]) {
        (&self.controlled.q, &self.controlled.v)
    }

    /// Sets the modal displacements and velocities of both plants (initial conditions).
    pub fn set_modal_state(&mut self, q: &[f64], v: &[f64]) {
        for p in [&mut self.controlled, &mut self.twin] {
            for (dst, src) in p.q.iter_mut().zip(q) {
                *dst = *src;
            }
            for (dst, src) in p.v.iter_mut().zip(v) {
                *dst = *src;
            }
        }
    }
}

/// Displacement beyond which a run is declared diverged, m (the blade is 0.8 m long).
const DIVERGED_M: f64 = 0.5;

/// The engine: constants precomputed once, stepped with an explicit [`SimState`].
#[derive(Debug, Clone)]
pub struct Simulation {
    config: SimConfig,
    dt_s: f64,
    steps_per_control: u64,
    mode_steps: Vec<ModeStep>,
    coil_alpha: f64,
    contact: ContactParams,
    /// Magnet force at the equilibrium (bias current, equilibrium gap), N.
    magnet_eq_force_n: f64,
    /// Gap at the equilibrium the deviation coordinates refer to, m.
    equilibrium_gap_m: f64,
    /// Whether a static equilibrium with the bias current exists.
    has_equilibrium: bool,
    buffeting_a: f64,
    buffeting_b: f64,
}

impl Simulation {
    /// Precomputes the per-mode exact steps and the actuator constants.
    pub fn new(config: SimConfig) -> Result<Self, SimError> {
        config.modes.check().map_err(SimError::Modal)?;
        let plant_hz =
            crate::validate::check_range("rates.plant_hz", config.plant_rate_hz, 100.0, 1e6, "Hz")?;
        let control_hz = crate::validate::check_range(
            "rates.control_hz",
            config.control_rate_hz,
            1.0,
            plant_hz,
            "Hz",
        )?;
        let ratio = plant_hz / control_hz;
        let steps_per_control = ratio.round();
        if (ratio - steps_per_control).abs() > 1e-9 * ratio {
            return Err(SimError::Invalid(format!(
                "rates.plant_hz = {plant_hz} must be an integer multiple of rates.control_hz = {control_hz}"
            )));
        }
        let dt_s = 1.0 / plant_hz;
        let m = &config.modes;
        let mode_steps = m
            .omega_rad_s
            .iter()
            .zip(&m.zeta)
            .map(|(&w, &z)| ModeStep::new(w, z, dt_s))
            .collect();
        // Penalty contact at the gap point: contact frequency omega_c with omega_c dt = 0.5, about
        // critically damped, for the effective mass 1 / sum phi_gap^2 of the gap point.
        let flex: f64 = m.phi_gap.iter().map(|p| p * p).sum();
        let m_eff = if flex > 0.0 { 1.0 / flex } else { 1.0 };
        let omega_c = 0.5 / dt_s;
        let contact = ContactParams {
            stiffness_n_m: m_eff * omega_c * omega_c,
            damping_n_s_m: 2.0 * m_eff * omega_c,
        };
        let compliance_m_n: f64 = m
            .phi_gap
            .iter()
            .zip(&m.omega_rad_s)
            .map(|(p, w)| p * p / (w * w))
            .sum();
        let (coil_alpha, magnet_eq_force_n, equilibrium_gap_m, has_equilibrium) =
            match &config.actuator {
                ActuatorParams::Electromagnet(e) => {
                    let tau = e.inductance_h / e.resistance_ohm;
                    let i0 = e.bias_current_a.clamp(0.0, e.max_current_a);
                    let alpha = 1.0 - (-dt_s / tau).exp();
                    match static_equilibrium_gap(e, i0, compliance_m_n) {
                        Some(g) => (alpha, e.force_n(i0, g), g, true),
                        None => (alpha, 0.0, e.nominal_gap_m, false),
                    }
                }
                ActuatorParams::Pzt(_) => (1.0, 0.0, 0.0, true),
            };
        let buffeting_a =
            (-2.0 * std::f64::consts::PI * config.load.buffeting_corner_hz * dt_s).exp();
        let buffeting_b = config.load.buffeting_std_n * (1.0 - buffeting_a * buffeting_a).sqrt();
        Ok(Self {
            steps_per_control: steps_per_control as u64,
            dt_s,
            mode_steps,
            coil_alpha,
            contact,
            magnet_eq_force_n,
            equilibrium_gap_m,
            has_equilibrium,
            buffeting_a,
            buffeting_b,
            config,
        })
    }

    /// Plant step, s.
    pub fn plant_dt_s(&self) -> f64 {
        self.dt_s
    }

    /// Controller sample time, s.
    pub fn control_dt_s(&self) -> f64 {
        self.dt_s * self.steps_per_control as f64
    }

    /// The configuration the engine was built from.
    pub fn config(&self) -> &SimConfig {
        &self.config
    }

    /// The penalty contact law in use.
    pub fn contact(&self) -> ContactParams {
        self.contact
    }

    /// Static stiffness of the blade at the magnet, `1 / sum(phi_gap^2 / omega^2)`, N/m.
    pub fn static_stiffness_at_gap_n_m(&self) -> f64 {
        let m = &self.config.modes;
        let c: f64 = m
            .phi_gap
            .iter()
            .zip(&m.omega_rad_s)
            .map(|(p, w)| p * p / (w * w))
            .sum();
        if c > 0.0 { 1.0 / c } else { f64::INFINITY }
    }

    /// Bias current above which the magnet's negative stiffness (3.2) exceeds the blade's
    /// static stiffness at the magnet (open loop unstable), A; `None` for a PZT.
    pub fn critical_bias_current_a(&self) -> Option<f64> {
        match &self.config.actuator {
            ActuatorParams::Electromagnet(e) => {
                let k = self.static_stiffness_at_gap_n_m();
                // 2 eta k i^2 / w0^3 = K  (eta at i taken as the fit value, solved by iteration)
                let mut i = (k * e.nominal_gap_m.powi(3) / (2.0 * e.k_n_m2_a2)).sqrt();
                for _ in 0..20 {
                    i = (k * e.nominal_gap_m.powi(3) / (2.0 * e.transmission(i) * e.k_n_m2_a2))
                        .sqrt();
                }
                Some(i)
            }
            ActuatorParams::Pzt(_) => None,
        }
    }

    /// A fresh state at the static equilibrium, with the given controller (reset) and the
    /// configuration's seed.
    pub fn initial_state(&self, controller: Option<Box<dyn Controller>>) -> SimState {
        let n = self.config.modes.n_modes();
        let i0 = match &self.config.actuator {
            ActuatorParams::Electromagnet(e) => e.bias_current_a.clamp(0.0, e.max_current_a),
            ActuatorParams::Pzt(_) => 0.0,
        };
        let seed = self.config.seed;
        let mut load_rng = ChaCha8Rng::seed_from_u64(seed);
        load_rng.set_stream(1);
        let mut noise_rng = ChaCha8Rng::seed_from_u64(seed);
        noise_rng.set_stream(2);
        // Start the buffeting process in its stationary distribution.
        let b0: f64 = load_rng.sample::<f64, _>(StandardNormal) * self.config.load.buffeting_std_n;
        let phase0 = load_rng.random::<f64>() * std::f64::consts::TAU;
        let mut state = SimState {
            controlled: PlantState::new(n, i0),
            twin: PlantState::new(n, i0),
            controller: None,
            override_on: None,
            command: 0.0,
            was_on: false,
            on_since_s: 0.0,
            load_rng,
            noise_rng,
            buffeting_n: b0,
            shedding_phase_rad: phase0,
            shedding_phase_drift_rad: 0.0,
            step_index: 0,
            stable: true,
            last: StepOutput {
                gap_m: self.nominal_gap_m(),
                coil_current_a: i0,
                ..StepOutput::default()
            },
        };
        state.set_controller(controller);
        state
    }

    fn nominal_gap_m(&self) -> f64 {
        self.equilibrium_gap_m
    }

    /// Gap at the static equilibrium with the bias current on, m (the nominal gap is set with
    /// the magnet off; the bias then pulls the blade closer). For a PZT: 0.
    pub fn equilibrium_gap_m(&self) -> f64 {
        self.equilibrium_gap_m
    }

    /// Whether the bias current leaves a static equilibrium. If not (bias above the
    /// nonlinear critical current), displacements refer to the rest position with the magnet
    /// off, and the blade snaps onto the magnet.
    pub fn has_equilibrium(&self) -> bool {
        self.has_equilibrium
    }

    /// Total mechanical energy of the controlled plant's modes, `sum (omega^2 q^2 + v^2) / 2`
    /// (J, modal coordinates are mass-normalised).
    pub fn modal_energy_j(&self, state: &SimState) -> f64 {
        self.config
            .modes
            .omega_rad_s
            .iter()
            .zip(state.controlled.q.iter().zip(&state.controlled.v))
            .map(|(w, (q, v))| 0.5 * (w * w * q * q + v * v))
            .sum()
    }

    /// Runs `n` plant steps, pushing every output into `recorder`; stops early if the run
    /// becomes unstable. Returns the number of steps taken.
    pub fn run_steps(&self, state: &mut SimState, n: u64, recorder: &mut Recorder) -> u64 {
        for k in 0..n {
            if !state.stable {
                return k;
            }
            let out = self.step(state);
            if !state.stable {
                recorder.mark_unstable();
                return k;
            }
            recorder.push(&out);
        }
        n
    }

    /// Advances one plant step and returns its outputs. Does nothing (returns the last output)
    /// once the run is unstable.
    pub fn step(&self, state: &mut SimState) -> StepOutput {
        if !state.stable {
            return state.last;
        }
        let cfg = &self.config;
        let modes = &cfg.modes;
        let t0 = state.step_index as f64 * self.dt_s;

        // Schedule and controller switching.
        let scheduled = state.override_on.unwrap_or_else(|| cfg.schedule.is_on(t0));
        let on = scheduled && state.controller.is_some();
        if on && !state.was_on {
            if let Some(c) = state.controller.as_mut() {
                c.reset();
            }
            state.on_since_s = t0;
        }
        if !on {
            state.command = 0.0;
        }
        state.was_on = on;

        // Controller sample (multi-rate): noisy sensor displacement, command held.
        if on && state.step_index.is_multiple_of(self.steps_per_control) {
            let y: f64 = dot(&modes.phi_sensor, &state.controlled.q);
            let noise: f64 = if cfg.sensor_noise_std_m > 0.0 {
                state.noise_rng.sample::<f64, _>(StandardNormal) * cfg.sensor_noise_std_m
            } else {
                0.0
            };
            if let Some(c) = state.controller.as_mut() {
                let u = c.step(y + noise);
                state.command = if u.is_finite() { u } else { 0.0 };
            }
        }

        // Load process (one sequence, applied to both plants).
        let load = &cfg.load;
        let xi: f64 = state.load_rng.sample(StandardNormal);
        state.buffeting_n = self.buffeting_a * state.buffeting_n + self.buffeting_b * xi;
        let xi2: f64 = state.load_rng.sample(StandardNormal);
        // Slow random phase drift (about 5 % frequency jitter) keeps the shedding line broad.
        state.shedding_phase_drift_rad = 0.999 * state.shedding_phase_drift_rad
            + 0.05 * std::f64::consts::TAU * load.shedding_freq_hz * self.dt_s * xi2;
        state.shedding_phase_rad = (state.shedding_phase_rad
            + std::f64::consts::TAU * load.shedding_freq_hz * self.dt_s
            + state.shedding_phase_drift_rad)
            .rem_euclid(std::f64::consts::TAU);
        let fluct_n =
            state.buffeting_n + load.shedding_amplitude_n * state.shedding_phase_rad.sin();
        let load_force_n = load.steady_force_n + fluct_n;

        // Actuator and plant advance, controlled then twin.
        let mut out = StepOutput {
            t_s: t0 + self.dt_s,
            command: state.command,
            load_force_n,
            control_on: on,
            in_metrics_window: if matches!(cfg.schedule, Schedule::Off)
                && state.override_on.is_none()
            {
                true
            } else {
                on && t0 - state.on_since_s >= cfg.settle_s
            },
            ..StepOutput::default()
        };
        let command = if on { state.command } else { 0.0 };
        let a = self.advance_plant(&mut state.controlled, command, fluct_n);
        out.coil_current_a = a.current_a;
        out.voltage_v = a.voltage_v;
        out.actuator_force_n = a.force_n;
        out.power_w = a.power_w;
        out.gap_m = a.gap_m;
        out.in_contact = a.contact;
        self.advance_plant(&mut state.twin, 0.0, fluct_n);

        out.tip_m = dot(&modes.phi_tip, &state.controlled.q);
        out.sensor_m = dot(&modes.phi_sensor, &state.controlled.q);
        out.tip_uncontrolled_m = dot(&modes.phi_tip, &state.twin.q);
        out.sensor_uncontrolled_m = dot(&modes.phi_sensor, &state.twin.q);

        state.step_index += 1;
        let ok = [
            out.tip_m,
            out.tip_uncontrolled_m,
            out.sensor_m,
            out.sensor_uncontrolled_m,
        ]
        .iter()
        .all(|x| x.is_finite() && x.abs() < DIVERGED_M)
            && out.power_w.is_finite()
            && out.actuator_force_n.is_finite();
        if !ok {
            state.stable = false;
            // Keep the last finite output for display; never show NaN.
            let mut last = state.last;
            last.t_s = out.t_s;
            state.last = last;
            return last;
        }
        state.last = out;
        out
    }

    /// Advances one plant by one step with the controller command `command` (A or V).
    #[inline]
    fn advance_plant(&self, p: &mut PlantState, command: f64, fluct_load_n: f64) -> ActuatorStep {
        let modes = &self.config.modes;
        let mut a = ActuatorStep::default();
        // Modal force from the actuator at the start of the step (held over the step), as a
        // force at the gap point (magnet) or a moment through the slope difference (PZT).
        let (force_gap_n, moment_n_m) = match &self.config.actuator {
            ActuatorParams::Electromagnet(e) => {
                let cmd = (e.bias_current_a + command).clamp(0.0, e.max_current_a);
                let i = p.coil_current_a;
                let w_gap = dot(&modes.phi_gap, &p.q);
                let wdot_gap = dot(&modes.phi_gap, &p.v);
                let gap_m = self.equilibrium_gap_m - w_gap;
                let f_mag = e.force_n(i, gap_m);
                let f_contact = if gap_m < 0.0 {
                    (self.contact.stiffness_n_m * gap_m - self.contact.damping_n_s_m * wdot_gap)
                        .min(0.0)
                } else {
                    0.0
                };
                a.current_a = i;
                a.force_n = f_mag;
                a.power_w = i * i * e.resistance_ohm;
                a.gap_m = gap_m;
                a.contact = gap_m < 0.0;
                // Coil: the current follows its command with the L/R lag (exact per step).
                p.coil_current_a = i + (cmd - i) * self.coil_alpha;
                (f_mag - self.magnet_eq_force_n + f_contact, 0.0)
            }
            ActuatorParams::Pzt(z) => {
                let v = command.clamp(z.min_voltage_v, z.max_voltage_v);
                a.voltage_v = v;
                a.force_n = z.moment_per_volt_n_m_v * v;
                a.power_w = std::f64::consts::PI * z.power_freq_hz * z.capacitance_f * v * v;
                (0.0, a.force_n)
            }
        };
        for n in 0..self.mode_steps.len() {
            let f = modes.phi_load[n] * fluct_load_n
                + modes.phi_gap[n] * force_gap_n
                + modes.phi_actuator[n] * moment_n_m;
            self.mode_steps[n].advance(&mut p.q[n], &mut p.v[n], f);
        }
        a
    }
}

/// Gap of the static equilibrium with the bias current `i0`: the smallest root `w` in
/// `[0, w0 - g_min)` of `w = C F(i0, w0 - w)` (C = static compliance at the magnet), returned as
/// the gap `w0 - w`; `None` if the magnet force wins everywhere (no equilibrium).
fn static_equilibrium_gap(e: &ElectromagnetParams, i0: f64, compliance_m_n: f64) -> Option<f64> {
    let w0 = e.nominal_gap_m;
    let h = |w: f64| compliance_m_n * e.force_n(i0, w0 - w) - w;
    if h(0.0) <= 0.0 {
        return Some(w0);
    }
    let w_max = (w0 - e.min_force_gap_m).max(0.0);
    let n = 400;
    let mut lo = 0.0;
    for k in 1..=n {
        let hi = w_max * k as f64 / n as f64;
        if h(hi) <= 0.0 {
            let (mut a, mut b) = (lo, hi);
            for _ in 0..100 {
                let mid = 0.5 * (a + b);
                if h(mid) > 0.0 {
                    a = mid;
                } else {
                    b = mid;
                }
            }
            return Some(w0 - 0.5 * (a + b));
        }
        lo = hi;
    }
    None
}

#[derive(Debug, Default, Clone, Copy)]
struct ActuatorStep {
    current_a: f64,
    voltage_v: f64,
    force_n: f64,
    power_w: f64,
    gap_m: f64,
    contact: bool,
}

#[inline(always)]
fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn repeated_schedule_alternates() {
        let s = Schedule::Repeated {
            start_s: 1.0,
            on_s: 2.0,
            off_s: 1.0,
        };
        assert!(!s.is_on(0.5));
        assert!(s.is_on(1.0));
        assert!(s.is_on(2.9));
        assert!(!s.is_on(3.5));
        assert!(s.is_on(4.1));
        assert!(!Schedule::Off.is_on(100.0));
        assert!(Schedule::Continuous { start_s: 2.0 }.is_on(2.0));
    }
}
