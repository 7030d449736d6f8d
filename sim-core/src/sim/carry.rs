//! Carrying a running state over to a rebuilt engine (a slider moved the bias, the added mass or
//! the sensor): time goes on and the blade keeps its physical deflection and velocity.

use nalgebra::{DMatrix, DVector};

use super::{PlantState, SimError, SimState, Simulation};
use crate::blade::ModalModel;
use crate::plant::ActuatorModel;

/// Stations along the blade at which the deflection is matched when the modes change.
const STATIONS: usize = 65;

impl Simulation {
    /// Makes `state`, a state of `from`, a state of this engine that continues it. Time, the load and noise
    /// streams, the controller (it keeps running: a design made for the old plant until its
    /// caller installs another) and the power meter go on. Each plant's deflection and velocity
    /// carry over: copied where the mode shapes are unchanged, otherwise projected onto this
    /// engine's modes by least squares over the blade. The deviation coordinates then refer to
    /// this engine's equilibrium: the static deflection of the change of steady load between
    /// the two builds is taken out (through the modes' stiffness), and a new bias re-sets the
    /// magnet to the nominal gap at that bias, as the experimenter does (docs/model.md §7).
    ///
    /// Refused when the two engines differ in plant step, controller rate or actuator kind, or
    /// either has no blade model (then the run must restart); on error `state` is unchanged.
    pub fn carry_over(&self, from: &Simulation, state: &mut SimState) -> Result<(), SimError> {
        let same_kind = matches!(
            (&self.config.actuator, &from.config.actuator),
            (ActuatorModel::Magnet(_), ActuatorModel::Magnet(_))
                | (ActuatorModel::Pzt(_), ActuatorModel::Pzt(_))
                | (ActuatorModel::None, ActuatorModel::None)
        );
        if self.dt_s != from.dt_s || self.steps_per_control != from.steps_per_control || !same_kind
        {
            return Err(SimError::Invalid(
                "carry_over: the engines differ in rates or actuator kind; restart the run"
                    .to_owned(),
            ));
        }
        let (Some(new_blade), Some(old_blade)) = (&self.config.blade, &from.config.blade) else {
            return Err(SimError::Invalid(
                "carry_over: an engine without a blade model cannot carry a state over".to_owned(),
            ));
        };
        let n_new = self.config.modes.n_modes();
        let n_old = from.config.modes.n_modes();
        let map = ModeMap::new(old_blade, n_old, new_blade, n_new);
        // Static deflection of the change of steady load, in this engine's modal coordinates.
        let d_steady_n = self.steady_ref_n - from.steady_ref_n;
        let modes = &self.config.modes;
        let static_q: Vec<f64> = (0..n_new)
            .map(|k| modes.phi_load[k] * d_steady_n / (modes.omega_rad_s[k] * modes.omega_rad_s[k]))
            .collect();
        let carry = |p: &PlantState| {
            let mut q = map.apply(&p.q);
            for (q, s) in q.iter_mut().zip(&static_q) {
                *q -= s;
            }
            PlantState {
                q,
                v: map.apply(&p.v),
                coil_current_a: p.coil_current_a,
                points: p.points,
                dirty: true,
            }
        };
        state.controlled = carry(&state.controlled);
        state.twin = carry(&state.twin);
        if self.config.sensor.noise_rms_m != from.config.sensor.noise_rms_m {
            state.sensor = self.initial_state(None).sensor;
        }
        Ok(())
    }
}

/// The linear map from one model's modal coordinates to another's that keeps the deflection
/// along the blade (least squares over [`STATIONS`] stations); the identity for equal shapes.
enum ModeMap {
    Same(usize),
    Project(DMatrix<f64>),
}

impl ModeMap {
    fn new(old: &ModalModel, n_old: usize, new: &ModalModel, n_new: usize) -> Self {
        let old_t = old.shape_table(STATIONS);
        let new_t = new.shape_table(STATIONS);
        let p_old = old_t
            .psi
            .columns(0, n_old.min(old_t.psi.ncols()))
            .into_owned();
        let p_new = new_t
            .psi
            .columns(0, n_new.min(new_t.psi.ncols()))
            .into_owned();
        if p_old == p_new {
            return Self::Same(n_new);
        }
        // q_new = pinv(P_new) P_old q_old; P_new has full column rank (independent modes).
        let pinv = p_new
            .clone()
            .pseudo_inverse(1e-12 * p_new.norm())
            .unwrap_or_else(|_| DMatrix::zeros(p_new.ncols(), p_new.nrows()));
        Self::Project(pinv * p_old)
    }

    fn apply(&self, x: &[f64]) -> Vec<f64> {
        match self {
            Self::Same(n) => (0..*n).map(|k| x.get(k).copied().unwrap_or(0.0)).collect(),
            Self::Project(m) => {
                let xs = DVector::from_fn(m.ncols(), |k, _| x.get(k).copied().unwrap_or(0.0));
                (m * xs).iter().copied().collect()
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use crate::scenario::Scenario;

    fn sim(sc: &Scenario) -> super::Simulation {
        super::Simulation::new(sc.sim_config().expect("config")).expect("engine")
    }

    /// Tip deflection of a state, m.
    fn tip(s: &super::Simulation, st: &super::SimState) -> f64 {
        s.deflection_m(st, s.length_m()).expect("blade")
    }

    #[test]
    fn a_new_sensor_position_keeps_the_state_exactly() {
        let sc = Scenario::preset("mr-patch-h2hinf").expect("preset");
        let a = sim(&sc);
        let mut st = a.initial_state(None);
        for _ in 0..3000 {
            a.step(&mut st);
        }
        let mut sc2 = sc.clone();
        sc2.sensor.position_m = 0.6;
        let b = sim(&sc2);
        let (q, v) = (st.modal_state().0.to_vec(), st.modal_state().1.to_vec());
        let t = st.time_s();
        let mut moved = st;
        b.carry_over(&a, &mut moved).expect("carry");
        assert_eq!(moved.time_s(), t);
        assert_eq!(moved.modal_state().0, q.as_slice());
        assert_eq!(moved.modal_state().1, v.as_slice());
    }

    #[test]
    fn added_mass_keeps_the_deflection_and_time_goes_on() {
        let sc = Scenario::preset("mr-patch-h2hinf").expect("preset");
        let a = sim(&sc);
        let mut st = a.initial_state(None);
        for _ in 0..4321 {
            a.step(&mut st);
        }
        let before_m = tip(&a, &st);
        let t = st.time_s();
        let mut sc2 = sc.clone();
        sc2.blade.added_mass_fraction = 0.12;
        let b = sim(&sc2);
        let mut moved = st;
        b.carry_over(&a, &mut moved).expect("carry");
        // The modes changed (the heavier blade is slower), the deflection did not.
        assert!(b.config().modes.omega_rad_s[0] < a.config().modes.omega_rad_s[0]);
        let after_m = tip(&b, &moved);
        assert!(
            (after_m - before_m).abs() <= 0.02 * before_m.abs() + 1e-9,
            "tip {before_m} -> {after_m}"
        );
        let o = b.step(&mut moved);
        assert!((o.t_s - (t + b.plant_dt_s())).abs() < 1e-12);
    }

    #[test]
    fn other_rates_are_refused() {
        let sc = Scenario::preset("mr-patch-h2hinf").expect("preset");
        let a = sim(&sc);
        let mut sc2 = sc.clone();
        sc2.rates.plant_hz *= 2.0;
        let b = sim(&sc2);
        let mut st = a.initial_state(None);
        for _ in 0..100 {
            a.step(&mut st);
        }
        let q = st.modal_state().0.to_vec();
        assert!(b.carry_over(&a, &mut st).is_err());
        assert_eq!(
            st.modal_state().0,
            q.as_slice(),
            "a refusal changes nothing"
        );
    }
}
