//! The page's robustness map: the running design checked on a grid of added mass x sensor
//! position (`sim_core::scenario::sweep`, the cells `bladesim sweep` prints), computed a few
//! cells per frame within a time budget, so the page keeps drawing while it fills in. (The
//! linear plant does not change with the air speed, docs/model.md section 4, so the map's
//! second axis is the sensor position.)

use std::sync::Arc;

use sim_core::scenario::Scenario;
use sim_core::scenario::design::ControllerDesign;
use sim_core::scenario::sweep::{SweepAxes, SweepCell, cells, sweep_cell};
use web_time::Instant;

/// The map's default axes: added mass 0 to 20 % (6 values) x sensor 0.5 to 0.8 m (7 values).
pub fn default_axes(air_speed_m_s: f64) -> SweepAxes {
    SweepAxes {
        added_mass_pct: (0..6).map(|i| 4.0 * i as f64).collect(),
        air_speed_m_s: vec![air_speed_m_s],
        sensor_position_m: (0..7).map(|i| 0.5 + 0.05 * i as f64).collect(),
    }
}

/// A map being computed or done.
#[derive(Debug, Default)]
pub struct RobustnessMap {
    /// What it is a map of (the plant, the design and the axes it was started for).
    key: Option<(sim_core::plant::PlantSpec, usize, SweepAxes)>,
    scenario: Option<Scenario>,
    nominal: Option<Arc<ControllerDesign>>,
    todo: Vec<(f64, f64, f64)>,
    /// The axes.
    pub axes: Option<SweepAxes>,
    /// The cells computed so far, in the order of [`cells`].
    pub cells: Vec<SweepCell>,
    /// The first error, if a cell could not be computed.
    pub error: Option<String>,
    /// Wall time spent computing, ms.
    pub compute_ms: f64,
}

impl RobustnessMap {
    /// Starts (or keeps) the map of `design` on `sc`.
    pub fn ensure(&mut self, sc: &Scenario, design: &Arc<ControllerDesign>, axes: SweepAxes) {
        let key = Some((sc.plant_spec(), Arc::as_ptr(design) as usize, axes.clone()));
        if key == self.key {
            return;
        }
        *self = Self {
            key,
            scenario: Some(sc.clone()),
            nominal: Some(design.clone()),
            todo: cells(&axes).into_iter().rev().collect(),
            axes: Some(axes),
            ..Self::default()
        };
    }

    /// Computes cells for up to `budget_s` of wall time; returns whether cells remain.
    pub fn advance(&mut self, budget_s: f64) -> bool {
        let (Some(sc), Some(nominal)) = (&self.scenario, &self.nominal) else {
            return false;
        };
        let t0 = Instant::now();
        while let Some(c) = self.todo.pop() {
            match sweep_cell(sc, nominal, c) {
                Ok(cell) => self.cells.push(cell),
                Err(e) => {
                    self.error.get_or_insert(e.to_string());
                }
            }
            if t0.elapsed().as_secs_f64() > budget_s {
                break;
            }
        }
        self.compute_ms += t0.elapsed().as_secs_f64() * 1e3;
        !self.todo.is_empty()
    }

    /// Cells done and in total.
    pub fn progress(&self) -> (usize, usize) {
        (self.cells.len(), self.cells.len() + self.todo.len())
    }
}
