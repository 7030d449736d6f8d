//! The scenario's built-in controller: band-limited velocity feedback.
//!
//! Direct velocity feedback is the classical damping controller of a flexible structure. It
//! is shipped so that every preset runs (and can be tested) without the LMI synthesis; the
//! thesis's controllers (mixed H2/Hinf, Hinf, switching LQG) come from
//! `sim_core::control::synthesis`.

use crate::control::Controller;
use crate::sim::ModeStep;

/// `u = -gain * v_hat`, with `v_hat` the velocity of a second-order state-variable filter
/// (`x'' + 2 zeta_f w_f x' + w_f^2 x = w_f^2 y`, zeta_f = 0.7) that tracks the measurement. The
/// filter is discretised exactly (zero-order hold) at the controller's sample time.
#[derive(Debug, Clone)]
pub struct VelocityFeedback {
    gain: f64,
    dt_s: f64,
    filter: ModeStep,
    filter_omega2: f64,
    x: f64,
    v: f64,
}

impl VelocityFeedback {
    /// A controller with command `-gain * v_hat` (gain in command units per m/s), filter corner
    /// `filter_hz`, sample time `dt_s`.
    pub fn new(gain: f64, filter_hz: f64, dt_s: f64) -> Self {
        let w = filter_hz * std::f64::consts::TAU;
        Self {
            gain,
            dt_s,
            filter: ModeStep::new(w, 0.7, dt_s),
            filter_omega2: w * w,
            x: 0.0,
            v: 0.0,
        }
    }

    /// The feedback gain (command units per m/s).
    pub fn gain(&self) -> f64 {
        self.gain
    }
}

impl Controller for VelocityFeedback {
    fn dt_s(&self) -> f64 {
        self.dt_s
    }

    fn step(&mut self, y: f64) -> f64 {
        let u = -self.gain * self.v;
        self.filter
            .advance(&mut self.x, &mut self.v, self.filter_omega2 * y);
        u
    }

    fn reset(&mut self) {
        self.x = 0.0;
        self.v = 0.0;
    }
}
