//! The robustness map: a scenario's nominal controller (designed once, on the scenario's own
//! plant) checked on the plant of every cell of a grid of added mass x air speed, with the
//! checks every controller passes (closed-loop stability on the full-order plant, continuous
//! and discrete) and the per-mode reduction there. `bladesim sweep` prints it; the page's
//! robustness map draws the same cells.

use std::sync::Arc;

use serde::{Deserialize, Serialize};

use super::design::{ControllerDesign, design};
use super::{DesignError, Scenario, ScenarioError};
use crate::validate::check_range;

/// Modes whose reduction a cell reports.
pub const SWEEP_MODES: usize = 3;

/// One cell of the map.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SweepCell {
    /// Added mass, % of the blade's mass.
    pub added_mass_pct: f64,
    /// Air speed, m/s.
    pub air_speed_m_s: f64,
    /// Sensor position along the blade, m.
    pub sensor_position_m: f64,
    /// Reduction of the disturbance-to-displacement peak at modes 1 to [`SWEEP_MODES`], dB
    /// (`null` where the loop is unstable).
    pub reduction_db: Vec<Option<f64>>,
    /// Whether the nominal controller stabilises this cell's plant.
    pub stable: bool,
    /// Why not, when it does not.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub why: Option<String>,
}

/// `N` equally spaced values from `a` to `b` (`a:b:n` of the CLI), checked: `field` names them.
pub fn grid(
    field: &str,
    a: f64,
    b: f64,
    n: usize,
    min: f64,
    max: f64,
    unit: &'static str,
) -> Result<Vec<f64>, ScenarioError> {
    check_range(field, a, min, max, unit)?;
    check_range(field, b, min, max, unit)?;
    if !(1..=50).contains(&n) {
        return Err(ScenarioError::Invalid(format!(
            "{field}: {n} points, allowed 1 to 50"
        )));
    }
    Ok((0..n)
        .map(|i| {
            if n == 1 {
                a
            } else {
                a + (b - a) * i as f64 / (n - 1) as f64
            }
        })
        .collect())
}

/// The axes of a map: every combination is a cell.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepAxes {
    /// Added mass, % of the blade.
    pub added_mass_pct: Vec<f64>,
    /// Air speed, m/s.
    pub air_speed_m_s: Vec<f64>,
    /// Sensor position, m.
    pub sensor_position_m: Vec<f64>,
}

/// The scenario of a cell: `sc` with the added mass, the air speed and the sensor moved.
pub fn cell_scenario(
    sc: &Scenario,
    added_mass_pct: f64,
    air_speed_m_s: f64,
    sensor_position_m: f64,
) -> Result<Scenario, ScenarioError> {
    let mut c = sc.clone().with_sensor_position_m(sensor_position_m)?;
    c.blade.added_mass_fraction = added_mass_pct / 100.0;
    c.load.air_speed_m_s = air_speed_m_s;
    Ok(c)
}

/// The nominal controller of `sc` (`None`: the scenario has none).
pub fn nominal(sc: &Scenario) -> Result<Option<Arc<ControllerDesign>>, ScenarioError> {
    design(sc)
}

/// One cell: the nominal design checked on the cell's plant.
pub fn sweep_cell(
    sc: &Scenario,
    nominal: &ControllerDesign,
    (added_mass_pct, air_speed_m_s, sensor_position_m): (f64, f64, f64),
) -> Result<SweepCell, ScenarioError> {
    let cell = cell_scenario(sc, added_mass_pct, air_speed_m_s, sensor_position_m)?;
    cell.validate()?;
    let model = cell.plant_model()?;
    let (reduction_db, stable, why) = match nominal.clone().evaluated_on(&model) {
        Ok(d) => (
            (0..SWEEP_MODES)
                .map(|k| d.gain_reduction_db.get(k).copied())
                .collect(),
            true,
            None,
        ),
        Err(e @ DesignError::Synthesis { .. }) => {
            (vec![None; SWEEP_MODES], false, Some(e.to_string()))
        }
        Err(e) => return Err(e.into()),
    };
    Ok(SweepCell {
        added_mass_pct,
        air_speed_m_s,
        sensor_position_m,
        reduction_db,
        stable,
        why,
    })
}

/// The cells of `axes` in order (added mass slowest, sensor position fastest).
pub fn cells(axes: &SweepAxes) -> Vec<(f64, f64, f64)> {
    let mut out = Vec::new();
    for &m in &axes.added_mass_pct {
        for &v in &axes.air_speed_m_s {
            for &x in &axes.sensor_position_m {
                out.push((m, v, x));
            }
        }
    }
    out
}

/// Most cells a map may have (assumed: about 10 s of checks at 4 ms a cell on a 2-core
/// machine; `bladesim sweep` reports progress on the way).
pub const MAX_SWEEP_CELLS: usize = 2500;

/// Every cell of `axes`, on as many threads as cores natively.
pub fn sweep(sc: &Scenario, axes: &SweepAxes) -> Result<Vec<SweepCell>, ScenarioError> {
    sweep_with_progress(sc, axes, |_, _| {})
}

/// [`sweep`], calling `progress(done, total)` as the checks go (`total` counts the checks,
/// one per added mass and sensor position). The linear plant is the same at every air speed
/// (its gap is set at the loaded equilibrium), so each check is made once and its cell
/// repeated along the air-speed axis.
pub fn sweep_with_progress(
    sc: &Scenario,
    axes: &SweepAxes,
    mut progress: impl FnMut(usize, usize),
) -> Result<Vec<SweepCell>, ScenarioError> {
    let total = axes.added_mass_pct.len() * axes.air_speed_m_s.len() * axes.sensor_position_m.len();
    if total > MAX_SWEEP_CELLS {
        return Err(ScenarioError::Invalid(format!(
            "sweep: {total} cells ({} added masses x {} air speeds x {} sensor positions), at most \
             {MAX_SWEEP_CELLS} allowed",
            axes.added_mass_pct.len(),
            axes.air_speed_m_s.len(),
            axes.sensor_position_m.len()
        )));
    }
    let Some(nominal) = nominal(sc)? else {
        return Err(ScenarioError::Invalid(
            "sweep: the scenario has no controller (controller.method \"off\")".into(),
        ));
    };
    let Some(&speed0) = axes.air_speed_m_s.first() else {
        return Ok(Vec::new());
    };
    let checks: Vec<(f64, f64, f64)> = axes
        .added_mass_pct
        .iter()
        .flat_map(|&m| axes.sensor_position_m.iter().map(move |&x| (m, speed0, x)))
        .collect();
    let mut checked = Vec::with_capacity(checks.len());
    for chunk in checks.chunks(32) {
        checked.extend(super::seeds::map_parallel(chunk, |c| {
            sweep_cell(sc, &nominal, c)
        })?);
        progress(checked.len(), checks.len());
    }
    // Back to the order of `cells` (added mass slowest, sensor position fastest).
    let per_mass = axes.sensor_position_m.len();
    let mut out = Vec::with_capacity(total);
    for (i, _) in axes.added_mass_pct.iter().enumerate() {
        for &v in &axes.air_speed_m_s {
            for cell in &checked[i * per_mass..(i + 1) * per_mass] {
                out.push(SweepCell {
                    air_speed_m_s: v,
                    ..cell.clone()
                });
            }
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_nominal_cell_is_the_nominal_design_and_mass_detunes_it() {
        let sc = Scenario::preset("mr-patch-h2hinf").expect("preset");
        let d = nominal(&sc).expect("design").expect("a controller");
        let axes = SweepAxes {
            added_mass_pct: vec![0.0, 12.0],
            air_speed_m_s: vec![sc.load.air_speed_m_s],
            sensor_position_m: vec![sc.sensor.position_m],
        };
        let cells = sweep(&sc, &axes).expect("sweep");
        assert_eq!(cells.len(), 2);
        assert!(cells.iter().all(|c| c.stable), "{cells:?}");
        let r0 = cells[0].reduction_db[0].expect("mode 1");
        assert!(
            (r0 - d.gain_reduction_db[0]).abs() < 1e-6,
            "{r0} vs {}",
            d.gain_reduction_db[0]
        );
        let r12 = cells[1].reduction_db[0].expect("mode 1 at 12 %");
        assert!(
            (r12 - r0).abs() > 0.01,
            "12 % added mass changes mode 1's reduction: {r12} vs {r0}"
        );
    }

    #[test]
    fn a_map_too_large_is_refused_naming_the_cap_and_air_speed_repeats_the_cells() {
        let sc = Scenario::preset("mr-patch-h2hinf").expect("preset");
        let big = SweepAxes {
            added_mass_pct: vec![0.0; 50],
            air_speed_m_s: vec![10.0; 50],
            sensor_position_m: vec![0.7; 50],
        };
        let e = sweep(&sc, &big).unwrap_err().to_string();
        assert!(e.contains("125000 cells") && e.contains("2500"), "{e}");
        let axes = SweepAxes {
            added_mass_pct: vec![0.0, 6.0],
            air_speed_m_s: vec![5.0, 10.0, 15.0],
            sensor_position_m: vec![0.6, 0.7],
        };
        let mut seen = Vec::new();
        let cells = sweep_with_progress(&sc, &axes, |d, t| seen.push((d, t))).expect("sweep");
        assert_eq!(cells.len(), 12);
        assert_eq!(seen.last(), Some(&(4, 4)), "one check per mass and sensor");
        let order: Vec<(f64, f64, f64)> = cells
            .iter()
            .map(|c| (c.added_mass_pct, c.air_speed_m_s, c.sensor_position_m))
            .collect();
        assert_eq!(order, super::cells(&axes));
        assert_eq!(
            cells[0].reduction_db, cells[2].reduction_db,
            "air speed changes nothing"
        );
    }

    #[test]
    fn bad_grids_are_refused_with_the_field_named() {
        let e = grid("added_mass_pct", 0.0, 200.0, 3, 0.0, 100.0, "%")
            .unwrap_err()
            .to_string();
        assert!(e.contains("added_mass_pct"), "{e}");
        let e = grid("air_speed_m_s", 5.0, 10.0, 0, 0.0, 20.0, "m/s")
            .unwrap_err()
            .to_string();
        assert!(e.contains("air_speed_m_s") && e.contains("1 to 50"), "{e}");
        assert_eq!(
            grid("x", 0.0, 10.0, 3, 0.0, 10.0, "").unwrap(),
            vec![0.0, 5.0, 10.0]
        );
    }
}
