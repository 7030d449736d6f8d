//! Run-time controller interface: what the simulator calls once per controller sample.

use nalgebra::DVector;

use super::{ControlError, StateSpace};

/// A discrete-time single-input single-output controller: the simulator calls [`step`] once per
/// controller sample with the measured displacement and applies the returned command.
///
/// Convention (lower LFT, as MATLAB's `hinfmix` and python-control's `lft`): `u = K y`.
///
/// [`step`]: Controller::step
pub trait Controller: std::fmt::Debug + Send {
    /// Sample time in seconds.
    fn dt_s(&self) -> f64;
    /// Advances one sample: takes the measurement `y` (m) and returns the command `u`
    /// (A or V, before actuator limits).
    fn step(&mut self, y: f64) -> f64;
    /// Clears the internal state (used when the controller is switched on or replaced).
    fn reset(&mut self);
}

/// A discrete LTI controller `x[k+1] = A x[k] + B y[k]`, `u[k] = C x[k] + D y[k]`, stepped
/// without allocation.
#[derive(Debug, Clone)]
pub struct LtiController {
    sys: StateSpace,
    x: DVector<f64>,
    scratch: DVector<f64>,
}

impl LtiController {
    /// Wraps a discrete single-input single-output system.
    pub fn new(sys: StateSpace) -> Result<Self, ControlError> {
        if sys.dt.is_none() {
            return Err(ControlError::Domain(
                "a run-time controller must be discrete: discretise it first (c2d)".into(),
            ));
        }
        if sys.ninputs() != 1 || sys.noutputs() != 1 {
            return Err(ControlError::Dimension(format!(
                "a run-time controller is SISO; got {} inputs, {} outputs",
                sys.ninputs(),
                sys.noutputs()
            )));
        }
        let n = sys.nstates();
        Ok(Self {
            sys,
            x: DVector::zeros(n),
            scratch: DVector::zeros(n),
        })
    }

    /// The wrapped discrete system.
    pub fn system(&self) -> &StateSpace {
        &self.sys
    }
}

impl Controller for LtiController {
    fn dt_s(&self) -> f64 {
        self.sys.dt.unwrap_or(f64::NAN)
    }

    fn step(&mut self, y: f64) -> f64 {
        let u = (self.sys.c.row(0) * &self.x)[0] + self.sys.d[(0, 0)] * y;
        self.sys.a.mul_to(&self.x, &mut self.scratch);
        self.scratch.axpy(y, &self.sys.b.column(0), 1.0);
        std::mem::swap(&mut self.x, &mut self.scratch);
        u
    }

    fn reset(&mut self) {
        self.x.fill(0.0);
    }
}

/// A run-time controller whose command is clamped to `[min, max]` (A or V): the command
/// limits a design applies on top of its controller (see `scenario::design`).
#[derive(Debug)]
pub struct LimitedController {
    inner: Box<dyn Controller>,
    min: f64,
    max: f64,
}

impl LimitedController {
    /// Wraps `inner`; `min <= max` (NaN bounds mean unlimited).
    pub fn new(inner: Box<dyn Controller>, min: f64, max: f64) -> Self {
        let min = if min.is_nan() { f64::NEG_INFINITY } else { min };
        let max = if max.is_nan() {
            f64::INFINITY
        } else {
            max.max(min)
        };
        Self { inner, min, max }
    }
}

impl Controller for LimitedController {
    fn dt_s(&self) -> f64 {
        self.inner.dt_s()
    }
    fn step(&mut self, y: f64) -> f64 {
        self.inner.step(y).clamp(self.min, self.max)
    }
    fn reset(&mut self) {
        self.inner.reset();
    }
}

#[cfg(test)]
mod tests {
    use nalgebra::DMatrix;

    use super::*;

    #[test]
    fn first_order_lag_steps_like_its_difference_equation() {
        // x[k+1] = 0.5 x[k] + y[k], u = x[k] + 2 y[k]
        let sys = StateSpace::new(
            DMatrix::from_element(1, 1, 0.5),
            DMatrix::from_element(1, 1, 1.0),
            DMatrix::from_element(1, 1, 1.0),
            DMatrix::from_element(1, 1, 2.0),
            Some(1e-3),
        )
        .unwrap();
        let mut k = LtiController::new(sys).unwrap();
        assert_eq!(k.step(1.0), 2.0); // x = 0
        assert_eq!(k.step(0.0), 1.0); // x = 1
        assert_eq!(k.step(0.0), 0.5); // x = 0.5
        k.reset();
        assert_eq!(k.step(0.0), 0.0);
    }

    #[test]
    fn continuous_system_is_refused() {
        let sys = StateSpace::new(
            DMatrix::from_element(1, 1, -1.0),
            DMatrix::from_element(1, 1, 1.0),
            DMatrix::from_element(1, 1, 1.0),
            DMatrix::from_element(1, 1, 0.0),
            None,
        )
        .unwrap();
        assert!(matches!(
            LtiController::new(sys),
            Err(ControlError::Domain(_))
        ));
    }
}
