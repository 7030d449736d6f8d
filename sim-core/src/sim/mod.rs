//! Fixed-step, multi-rate simulation engine (thesis chapter 5).
//!
//! Built like rapier's pipeline: [`Simulation`] holds only constants precomputed at build time
//! (the exact zero-order-hold 2x2 block of every mode, mode-shape values, actuator and load
//! constants); [`SimState`] holds everything that changes (modal states of the controlled plant
//! and of its uncontrolled twin, coil current, controller, random streams, time). The caller
//! decides how many fixed steps to run (`Simulation::step` advances one plant step); the engine
//! never reads a clock.
//!
//! The engine steps the physical model of [`crate::plant::PlantModel`]: its modal points and
//! its actuator laws ([`ActuatorModel`]: `crate::actuator`'s force law, transmission,
//! saturation, bag compliance, contact, coil and PZT), the sensor of `crate::actuator::sensor`
//! and the power meter of `crate::power`; it keeps no copy of any law. The design plant is the
//! linearisation of the same model, so what is designed is what runs.
//!
//! Per plant step (default 10 kHz): the aerodynamic load ([`crate::aero::AeroLoad`]: polar,
//! eq 5.1, stalled-flow buffeting and shedding from the seed) is advanced once and applied to both
//! plants; the electromagnet force is evaluated from the actual gap of each plant (contact
//! included); every mode is advanced exactly over the step with its modal force held. Every
//! `plant_rate / control_rate` steps (default 5) the controller is sampled with the noisy
//! sensor displacement and its command is held until the next sample.
//!
//! Displacements are relative to the loaded static equilibrium (steady drag and bias force).
//! The nominal gap (section 5.4: "in practice the gap is set to 1 mm") is the gap at that
//! equilibrium: the experimenter positions the magnet with the bias current and the air on, and
//! the thesis linearises the magnet there (3.2, 3.5: K_w = 2 k i0^2 / w0^3). Above the critical
//! bias current ([`Simulation::critical_bias_current_a`]) that equilibrium is unstable and the
//! blade snaps onto the magnet (penalty contact) unless the controller holds it.
//!
//! The uncontrolled twin is the same plant with the controller off (coil at the bias current,
//! no command), driven by the identical load sequence, so "controlled vs uncontrolled" compares
//! the same disturbance.
//!
//! The load can be changed while running ([`Simulation::set_load`], e.g. a slider): the noise
//! states are kept (no jump in the random part) and the deviation coordinates keep referring to
//! the equilibrium of the load the run was built with, so a new steady force acts as a step
//! force and the blade settles at its new mean position (as the real blade does when the nozzle
//! speed changes).

mod carry;
mod modal;
mod recorder;
pub mod spectrum;

pub use modal::ModeStep;
pub use recorder::{ENDS_IN_CONTACT_S, Metrics, Recorder, Verdict, WORSE_DB, WindowStats};

use serde::{Deserialize, Serialize};
use thiserror::Error;

use crate::actuator::{OpticalSensor, SensorParams};
use crate::aero::{AeroError, AeroForces, AeroLoad, AeroParams, Polar};
use crate::blade::ModalModel;
use crate::lti::Controller;
use crate::plant::{ActuatorModel, Geometry, MagnetDrive, ModalPoints, PlantError, PlantModel};
use crate::power::{MrPowerMeter, PowerMeter, PztPowerMeter};

/// Errors of the engine's construction.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum SimError {
    /// The modal description is inconsistent.
    #[error(transparent)]
    Modal(#[from] PlantError),
    /// A rate or parameter is out of range.
    #[error(transparent)]
    Range(#[from] crate::validate::RangeError),
    /// The aerodynamic load refused its parameters (its message included, not a `#[source]`,
    /// so that `{:#}` prints it once).
    #[error("load: {0}")]
    Aero(AeroError),
    /// Other inconsistency (message says which).
    #[error("{0}")]
    Invalid(String),
}

impl From<AeroError> for SimError {
    fn from(e: AeroError) -> Self {
        Self::Aero(e)
    }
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
                // (t - start) mod period, without the libm fmod call of `rem_euclid`.
                let x = t_s - start_s;
                x - (x / period).floor() * period < on_s
            }
        }
    }
}

/// Everything the engine needs (a [`crate::scenario::Scenario`] builds one from its
/// [`PlantModel`], [`SimConfig::new`]).
#[derive(Debug, Clone, PartialEq)]
pub struct SimConfig {
    /// Modal description (every mode to simulate).
    pub modes: ModalPoints,
    /// The blade model the modes came from (for deflection shapes), if any.
    pub blade: Option<ModalModel>,
    /// Positions along the blade.
    pub geometry: Geometry,
    /// The actuator and its laws.
    pub actuator: ActuatorModel,
    /// The displacement sensor: its noise (white, per controller sample) and seed; the seed is
    /// replaced by [`SimConfig::seed`].
    pub sensor: SensorParams,
    /// Aerodynamic load (section 5.1): air speed, angle of attack, load length, fluctuation
    /// law. Its `seed` is replaced by [`SimConfig::seed`].
    pub load: AeroParams,
    /// Lift/drag polar of the load ([`Polar::default_polar`] unless the user loads one).
    pub polar: Polar,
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
    /// Bumpless switch-on: while control is off the controller follows the noise-free sensor
    /// signal (its command unused), so at switch-on its state is the running loop's and the
    /// blade gets no kick; `false` starts it from zero state, as the thesis's time histories.
    pub bumpless: bool,
}

/// Time over which a bumpless switch-on fades the command in, s (assumed: about two periods
/// of mode 1 of the blades, 6 to 10 Hz, long enough that the first swings under control do
/// not pull the blade past the magnet's pull-in point, docs/model.md §7).
pub const BUMPLESS_RAMP_S: f64 = 0.25;

/// Rates and timing of a run (the scenario's `rates`, `schedule`, `settle_s`, `seed`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RunTiming {
    /// Plant rate, Hz.
    pub plant_rate_hz: f64,
    /// Controller rate, Hz.
    pub control_rate_hz: f64,
    /// Control schedule.
    pub schedule: Schedule,
    /// Time after each switch-on left out of the controlled metrics, s.
    pub settle_s: f64,
    /// Seed of the load and sensor-noise streams.
    pub seed: u64,
    /// Bumpless switch-on ([`SimConfig::bumpless`]).
    pub bumpless: bool,
}

impl SimConfig {
    /// The engine configuration of `model` under `load` (its polar `polar`) with `timing`.
    pub fn new(model: &PlantModel, load: AeroParams, polar: Polar, timing: RunTiming) -> Self {
        Self {
            modes: model.points.clone(),
            blade: Some(model.modes.clone()),
            geometry: model.geometry,
            actuator: model.actuator,
            sensor: model.sensor,
            load,
            polar,
            plant_rate_hz: timing.plant_rate_hz,
            control_rate_hz: timing.control_rate_hz,
            schedule: timing.schedule,
            settle_s: timing.settle_s,
            seed: timing.seed,
            bumpless: timing.bumpless,
        }
    }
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
    /// Actuator power, W: I^2 R (5.9) or pi f C V^2 (5.10) (`crate::power`).
    pub power_w: f64,
    /// Actuator energy since the start of the run, J (the power meter's).
    pub energy_j: f64,
    /// Gap between blade and magnet, m (nominal gap for a PZT).
    pub gap_m: f64,
    /// Whether the controller was on during the step.
    pub control_on: bool,
    /// Whether the step counts for the "controlled" metrics (on and settled, or the whole run if
    /// the schedule is off).
    pub in_metrics_window: bool,
    /// Whether the blade touched the magnet during the step.
    pub in_contact: bool,
    /// Whether the driver sat at a limit during the step: the coil's command (bias plus
    /// control) clipped to 0 A or the driver's maximum, or the PZT voltage clipped to its range.
    pub saturated: bool,
}

/// Modal state of one plant (deviation from the static equilibrium).
#[derive(Debug, Clone, PartialEq)]
struct PlantState {
    q: Vec<f64>,
    v: Vec<f64>,
    coil_current_a: f64,
    /// Point values of the current modal state, accumulated in the same loop that advances
    /// the modes (one pass over the modes per step instead of one per point).
    points: Points,
    /// The modal state was set from outside: `points` must be recomputed.
    dirty: bool,
}

/// Displacements of one plant's current modal state (the gap-point velocity is only needed in
/// contact and computed there).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
struct Points {
    gap_m: f64,
    tip_m: f64,
    sensor_m: f64,
}

impl PlantState {
    fn new(n: usize, i0: f64) -> Self {
        Self {
            q: vec![0.0; n],
            v: vec![0.0; n],
            coil_current_a: i0,
            points: Points::default(),
            dirty: false,
        }
    }

    fn refresh_points(&mut self, m: &ModalPoints) {
        self.points = Points {
            gap_m: dot(&m.phi_gap, &self.q),
            tip_m: dot(&m.phi_tip, &self.q),
            sensor_m: dot(&m.phi_sensor, &self.q),
        };
        self.dirty = false;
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
    /// The load process (its own seeded stream), one sequence for both plants.
    aero: AeroLoad,
    /// The displacement sensor with its seeded noise.
    sensor: OpticalSensor,
    /// The controlled plant's actuator power meter.
    power: PowerMeter,
    step_index: u64,
    /// `step_index % steps_per_control`, kept incrementally (no integer division per step).
    control_phase: u64,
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

    /// Parameters of the load now (after any [`Simulation::set_load`]).
    pub fn load_params(&self) -> &AeroParams {
        self.aero.params()
    }

    /// Steady forces and fluctuation statistics of the load now.
    pub fn load_forces(&self) -> &AeroForces {
        self.aero.forces()
    }

    /// Modal displacements and velocities of the controlled plant (deviation from equilibrium).
    pub fn modal_state(&self) -> (&[f64], &[f64]) {
        (&self.controlled.q, &self.controlled.v)
    }

    /// Modal displacements and velocities of the uncontrolled twin (deviation from
    /// equilibrium).
    pub fn twin_modal_state(&self) -> (&[f64], &[f64]) {
        (&self.twin.q, &self.twin.v)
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
            p.dirty = true;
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
    /// Per-mode constants of the hot loop, packed (step matrices and shape values).
    packed: Vec<PackedMode>,
    /// The coil's per-step closing fraction `1 - exp(-dt / tau)` (1 for a PZT).
    coil_fraction: f64,
    /// Magnet pull at the equilibrium (bias current, `w = 0`), N (0 for a PZT).
    magnet_eq_force_n: f64,
    /// Gap at the equilibrium the deviation coordinates refer to, m (0 for a PZT).
    equilibrium_gap_m: f64,
    /// Steady load along `w` the equilibrium refers to (the build-time load), N.
    steady_ref_n: f64,
    /// Frequency of the PZT's eq-5.10 power, Hz: mode 1 (assumed, the dominant vibration).
    pzt_power_freq_hz: f64,
}

/// One mode's constants for the hot loop, contiguous: `Phi`, `Gamma` and the mode shape at the
/// load, gap, actuator, tip and sensor.
#[derive(Debug, Clone, Copy, PartialEq)]
struct PackedMode {
    p00: f64,
    p01: f64,
    p10: f64,
    p11: f64,
    g0: f64,
    g1: f64,
    load: f64,
    gap: f64,
    /// Modal force per unit actuator input: `phi_gap` (magnet force at the gap point, N) or
    /// `phi_actuator` (PZT moment through the slope difference, N m).
    input: f64,
    tip: f64,
    sensor: f64,
}

impl PackedMode {
    /// One exact (ZOH) step of this mode's `(q, v)` under the modal force `f`, adding the new
    /// displacement's contribution to the gap, tip and sensor points.
    #[inline(always)]
    fn advance(&self, q: &mut f64, v: &mut f64, f: f64, points: &mut Points) {
        let (q0, v0) = (*q, *v);
        let q1 = self.p00 * q0 + self.p01 * v0 + self.g0 * f;
        let v1 = self.p10 * q0 + self.p11 * v0 + self.g1 * f;
        *q = q1;
        *v = v1;
        points.gap_m += self.gap * q1;
        points.tip_m += self.tip * q1;
        points.sensor_m += self.sensor * q1;
    }
}

/// Largest `omega_c dt` of the contact penalty (`omega_c = sqrt(k_c / m_eff)` at the pole) the
/// explicit force hold resolves: the engine refuses a contact stiffer than that.
const MAX_CONTACT_OMEGA_DT: f64 = 1.0;

impl Simulation {
    /// Precomputes the per-mode exact steps and the actuator constants.
    pub fn new(config: SimConfig) -> Result<Self, SimError> {
        config.modes.check()?;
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
        let packed = m
            .omega_rad_s
            .iter()
            .zip(&m.zeta)
            .enumerate()
            .map(|(k, (&w, &z))| {
                let st = ModeStep::new(w, z, dt_s);
                PackedMode {
                    p00: st.phi[0][0],
                    p01: st.phi[0][1],
                    p10: st.phi[1][0],
                    p11: st.phi[1][1],
                    g0: st.gamma[0],
                    g1: st.gamma[1],
                    load: m.phi_load[k],
                    gap: m.phi_gap[k],
                    input: match &config.actuator {
                        ActuatorModel::Magnet(_) => m.phi_gap[k],
                        ActuatorModel::Pzt(_) => m.phi_actuator[k],
                        ActuatorModel::None => 0.0,
                    },
                    tip: m.phi_tip[k],
                    sensor: m.phi_sensor[k],
                }
            })
            .collect();
        let (coil_fraction, magnet_eq_force_n, equilibrium_gap_m) = match &config.actuator {
            ActuatorModel::Magnet(d) => {
                // The contact spring at the pole, of the effective mass 1 / sum phi_gap^2 there,
                // must be resolved by the step (explicit force hold).
                let flex: f64 = m.phi_gap.iter().map(|p| p * p).sum();
                let omega_dt = (d.magnet.contact_stiffness_n_m * flex).sqrt() * dt_s;
                if omega_dt.is_nan() || omega_dt > MAX_CONTACT_OMEGA_DT {
                    return Err(SimError::Invalid(format!(
                        "magnet.contact_stiffness_n_m = {} N/m is too stiff for the plant step of \
                         {dt_s} s (omega_c dt = {omega_dt:.3}, allowed up to {MAX_CONTACT_OMEGA_DT}): \
                         raise rates.plant_hz or lower the contact stiffness",
                        d.magnet.contact_stiffness_n_m
                    )));
                }
                let eq = d.pull(d.bias_current_a, 0.0);
                (d.coil.step_fraction(dt_s), eq.transmitted_n, eq.gap_m)
            }
            ActuatorModel::Pzt(_) | ActuatorModel::None => (1.0, 0.0, 0.0),
        };
        let steady_ref_n = config.load.forces(&config.polar)?.bending_n;
        Ok(Self {
            steps_per_control: steps_per_control as u64,
            dt_s,
            packed,
            coil_fraction,
            magnet_eq_force_n,
            equilibrium_gap_m,
            steady_ref_n,
            pzt_power_freq_hz: m.omega_rad_s[0] / std::f64::consts::TAU,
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

    /// The blade model (mode shapes), if the configuration has one.
    pub fn blade_model(&self) -> Option<&ModalModel> {
        self.config.blade.as_ref()
    }

    /// Free length of the blade, m.
    pub fn length_m(&self) -> f64 {
        self.config.geometry.length_m
    }

    /// Magnet position or PZT patch centre, m.
    pub fn actuator_position_m(&self) -> f64 {
        let (a, b) = self.config.geometry.actuator_span_m;
        0.5 * (a + b)
    }

    /// Nominal gap `w0`: the gap at the loaded static equilibrium with the bias on (section
    /// 5.4, docs/model.md §4), m; `None` without a magnet.
    pub fn nominal_gap_m(&self) -> Option<f64> {
        self.config
            .actuator
            .magnet()
            .map(|d| d.magnet.nominal_gap_m)
    }

    /// Frequency of the PZT's eq-5.10 power (mode 1, assumed), Hz.
    pub fn pzt_power_freq_hz(&self) -> f64 {
        self.pzt_power_freq_hz
    }

    /// Deflection of the controlled blade at `x_m` relative to the static equilibrium, m
    /// (`None` without a blade model). Allocation-free; cost O(modes).
    pub fn deflection_m(&self, state: &SimState, x_m: f64) -> Option<f64> {
        self.config
            .blade
            .as_ref()
            .map(|b| b.deflection_m(x_m, &state.controlled.q))
    }

    /// Deflection of the uncontrolled twin at `x_m`, m (`None` without a blade model).
    pub fn deflection_uncontrolled_m(&self, state: &SimState, x_m: f64) -> Option<f64> {
        self.config
            .blade
            .as_ref()
            .map(|b| b.deflection_m(x_m, &state.twin.q))
    }

    /// Static stiffness of the blade at the magnet, `1 / sum(phi_gap^2 / omega^2)`, N/m.
    pub fn static_stiffness_at_gap_n_m(&self) -> f64 {
        self.config.modes.static_stiffness_at_gap_n_m()
    }

    /// Bias current above which the magnet's negative stiffness exceeds the blade's static
    /// stiffness at the magnet (open loop unstable), A; `None` for a PZT or when the driver
    /// cannot reach it. The plant's computation ([`MagnetDrive::critical_bias_current_a`]).
    pub fn critical_bias_current_a(&self) -> Option<f64> {
        self.config
            .actuator
            .magnet()?
            .critical_bias_current_a(self.static_stiffness_at_gap_n_m())
    }

    /// A fresh state at the static equilibrium, with the given controller (reset) and the
    /// configuration's seed.
    pub fn initial_state(&self, controller: Option<Box<dyn Controller>>) -> SimState {
        let n = self.config.modes.n_modes();
        let (i0, power) = match &self.config.actuator {
            ActuatorModel::Magnet(d) => (
                d.coil.clamp_command_a(d.bias_current_a),
                PowerMeter::Mr(MrPowerMeter::new(d.coil.resistance_ohm)),
            ),
            ActuatorModel::Pzt(z) => (
                0.0,
                PowerMeter::Pzt(PztPowerMeter::new(
                    z.capacitance_f,
                    self.pzt_power_freq_hz,
                    z.loss_tangent,
                )),
            ),
            ActuatorModel::None => (0.0, PowerMeter::Mr(MrPowerMeter::new(0.0))),
        };
        let seed = self.config.seed;
        // Validated in `new`, so these cannot fail; a failure falls back to no load and a
        // noiseless sensor rather than a panic.
        let sensor_params = SensorParams {
            seed,
            ..self.config.sensor
        };
        let sensor = OpticalSensor::new(sensor_params).unwrap_or_else(|_| {
            OpticalSensor::new(SensorParams {
                noise_rms_m: 0.0,
                ..sensor_params
            })
            .unwrap_or_else(|_| unreachable!())
        });
        let params = AeroParams {
            seed,
            ..self.config.load
        };
        let aero = AeroLoad::new(params, &self.config.polar).unwrap_or_else(|_| {
            let none = AeroParams {
                air_speed_m_s: 0.0,
                ..AeroParams::default()
            };
            AeroLoad::new(none, &Polar::default_polar()).unwrap_or_else(|_| unreachable!())
        });
        let mut state = SimState {
            controlled: PlantState::new(n, i0),
            twin: PlantState::new(n, i0),
            controller: None,
            override_on: None,
            command: 0.0,
            was_on: false,
            on_since_s: 0.0,
            aero,
            sensor,
            power,
            step_index: 0,
            control_phase: 0,
            stable: true,
            last: StepOutput {
                gap_m: self.equilibrium_gap_m,
                coil_current_a: i0,
                ..StepOutput::default()
            },
        };
        state.set_controller(controller);
        state
    }

    /// Changes the air speed (m/s, 0 to 30) and the angle of attack (deg, 0 to 30) of a running
    /// state without rebuilding it (the app's sliders). The load's random states and seed are
    /// kept (the controlled plant and its twin keep sharing one sequence); the deviation
    /// coordinates keep referring to the build-time equilibrium, so the change of the steady
    /// force acts as a step force on both plants. On error nothing changes.
    pub fn set_load(
        &self,
        state: &mut SimState,
        air_speed_m_s: f64,
        aoa_deg: f64,
    ) -> Result<(), SimError> {
        use crate::validate::check_range;
        check_range("load.air_speed_m_s", air_speed_m_s, 0.0, 30.0, "m/s")?;
        check_range("load.aoa_deg", aoa_deg, 0.0, 30.0, "deg")?;
        let params = AeroParams {
            air_speed_m_s,
            aoa_deg,
            ..*state.aero.params()
        };
        state.aero.set_params(params, &self.config.polar)?;
        Ok(())
    }

    /// Steady load along `w` that the equilibrium (and the nominal gap) refers to, N: the
    /// build-time load's steady force.
    pub fn steady_reference_force_n(&self) -> f64 {
        self.steady_ref_n
    }

    /// Gap at the static equilibrium (the nominal gap less the MR bag's expansion under the
    /// bias force), m; 0 for a PZT.
    pub fn equilibrium_gap_m(&self) -> f64 {
        self.equilibrium_gap_m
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
            if !cfg.bumpless
                && let Some(c) = state.controller.as_mut()
            {
                c.reset();
            }
            state.on_since_s = t0;
        }
        if !on {
            state.command = 0.0;
        }
        state.was_on = on;

        // Controller sample (multi-rate): noisy sensor displacement, command held.
        for p in [&mut state.controlled, &mut state.twin] {
            if p.dirty {
                p.refresh_points(modes);
            }
        }
        if on && state.control_phase == 0 {
            let y = state.sensor.measure_m(state.controlled.points.sensor_m);
            if let Some(c) = state.controller.as_mut() {
                let u = c.step(y);
                state.command = if u.is_finite() { u } else { 0.0 };
            }
        } else if !on && cfg.bumpless && state.control_phase == 0 {
            // Tracking while off: the noise-free signal, so the noise stream is the same as
            // a run without tracking.
            if let Some(c) = state.controller.as_mut() {
                c.step(state.controlled.points.sensor_m);
            }
        }

        // Load process (one sequence, applied to both plants): the plants feel its deviation
        // from the steady force of their equilibrium.
        let load_force_n = state.aero.next_force_n(self.dt_s);
        let fluct_n = load_force_n - self.steady_ref_n;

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
        let command = match (on, cfg.bumpless) {
            (false, _) => 0.0,
            // The command fades in over BUMPLESS_RAMP_S after a switch-on.
            (true, true) => state.command * ((t0 - state.on_since_s) / BUMPLESS_RAMP_S).min(1.0),
            (true, false) => state.command,
        };
        let a = self.advance_plants(&mut state.controlled, &mut state.twin, command, fluct_n);
        out.coil_current_a = a.current_a;
        out.voltage_v = a.voltage_v;
        out.actuator_force_n = a.force_n;
        out.power_w = state.power.record(
            match cfg.actuator {
                // The power of the AC part: the offset is a static charge.
                ActuatorModel::Pzt(z) => a.voltage_v - z.offset_voltage_v,
                ActuatorModel::Magnet(_) | ActuatorModel::None => a.current_a,
            },
            self.dt_s,
        );
        out.energy_j = state.power.energy_j();
        out.gap_m = a.gap_m;
        out.in_contact = a.contact;
        out.saturated = a.saturated;

        out.tip_m = state.controlled.points.tip_m;
        out.sensor_m = state.controlled.points.sensor_m;
        out.tip_uncontrolled_m = state.twin.points.tip_m;
        out.sensor_uncontrolled_m = state.twin.points.sensor_m;

        state.step_index += 1;
        state.control_phase += 1;
        if state.control_phase == self.steps_per_control {
            state.control_phase = 0;
        }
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

    /// The actuator's input to the modes, per unit of the modal input vector: for the magnet
    /// the force at the pole (N, + towards the magnet) at coil current `input` (A), pole
    /// displacement `w_m` and velocity `v_m_s` (both from the equilibrium), i.e. the pull minus
    /// its equilibrium value minus the contact force; for the PZT the moment (N m) at driver
    /// voltage `input` (V) minus the offset voltage's static moment. What [`Self::step`]
    /// applies; public so that tests can linearise the engine by finite differences.
    pub fn actuator_input(&self, input: f64, w_m: f64, v_m_s: f64) -> f64 {
        match &self.config.actuator {
            ActuatorModel::Magnet(d) => self.magnet_step(d, input, w_m, || v_m_s).1,
            ActuatorModel::Pzt(z) => z.moment_about_offset_n_m(input),
            ActuatorModel::None => 0.0,
        }
    }

    /// The magnet's pull at `(current_a, w_m)` and its modal input (see
    /// [`Self::actuator_input`]); the pole velocity is computed only in contact.
    #[inline(always)]
    fn magnet_step(
        &self,
        d: &MagnetDrive,
        current_a: f64,
        w_m: f64,
        velocity: impl FnOnce() -> f64,
    ) -> (crate::actuator::MagnetForce, f64) {
        let pull = d.pull(current_a, w_m);
        let contact_n = if pull.in_contact {
            d.magnet.contact_force_n(pull.gap_m, velocity())
        } else {
            0.0
        };
        (
            pull,
            pull.transmitted_n - self.magnet_eq_force_n - contact_n,
        )
    }

    /// The actuator input on plant `p` for the command `command` (A or V), held over the step:
    /// the force at the gap point (magnet, contact included, minus the equilibrium force, N) or
    /// the moment (PZT, N m); advances the coil current. Evaluated once per plant per step.
    #[inline(always)]
    fn actuator(&self, p: &mut PlantState, command: f64) -> (ActuatorStep, f64) {
        let mut a = ActuatorStep::default();
        match &self.config.actuator {
            ActuatorModel::Magnet(d) => {
                let i = p.coil_current_a;
                let phi_gap = &self.config.modes.phi_gap;
                let v = &p.v;
                let (pull, input) = self.magnet_step(d, i, p.points.gap_m, || dot(phi_gap, v));
                a.current_a = i;
                a.force_n = pull.transmitted_n;
                a.gap_m = pull.gap_m;
                a.contact = pull.in_contact;
                // Coil: the current follows its command with the L/R lag (exact per step),
                // within the driver's range.
                let target = d.bias_current_a + command;
                let held = d.coil.clamp_command_a(target);
                a.saturated = held <= d.coil.min_current_a || held >= d.coil.max_current_a;
                p.coil_current_a = d.coil.advance_a(i, target, self.coil_fraction);
                (a, input)
            }
            ActuatorModel::Pzt(z) => {
                let v = z.voltage_for_command_v(command);
                a.voltage_v = v;
                a.saturated = v <= z.min_voltage_v || v >= z.max_voltage_v;
                a.force_n = z.moment_about_offset_n_m(v);
                (a, a.force_n)
            }
            ActuatorModel::None => (a, 0.0),
        }
    }

    /// Advances the controlled plant `c` (command `command`, A or V) and its uncontrolled twin
    /// `t` (command 0) by one step under the load deviation `fluct_load_n`, in one pass over
    /// the modes (each mode's constants are loaded once for both). Returns the controlled
    /// plant's actuator outputs.
    #[inline]
    fn advance_plants(
        &self,
        c: &mut PlantState,
        t: &mut PlantState,
        command: f64,
        fluct_load_n: f64,
    ) -> ActuatorStep {
        let (a, u_c) = self.actuator(c, command);
        let (_, u_t) = self.actuator(t, 0.0);
        let mut pc = Points::default();
        let mut pt = Points::default();
        let modes = self
            .packed
            .iter()
            .zip(c.q.iter_mut().zip(c.v.iter_mut()))
            .zip(t.q.iter_mut().zip(t.v.iter_mut()));
        for ((m, (qc, vc)), (qt, vt)) in modes {
            let fl = m.load * fluct_load_n;
            let fc = fl + m.input * u_c;
            let ft = fl + m.input * u_t;
            m.advance(qc, vc, fc, &mut pc);
            m.advance(qt, vt, ft, &mut pt);
        }
        c.points = pc;
        t.points = pt;
        a
    }
}

#[derive(Debug, Default, Clone, Copy)]
struct ActuatorStep {
    current_a: f64,
    voltage_v: f64,
    force_n: f64,
    gap_m: f64,
    contact: bool,
    saturated: bool,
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
