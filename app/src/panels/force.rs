//! Force characterisation: thesis Table 3.1 points against the electromagnet model.

use egui_plot::{Legend, Line, Plot, PlotPoints, Points};

use super::{Panel, PanelContext};

/// Thesis Table 3.1 at a 1 mm gap: (current [A], force at the MR patch side [N] (load cell),
/// electromagnet force [N] (from gaussmeter readings)); one copy, in `sim_core::actuator`.
pub use sim_core::actuator::TABLE_3_1;

/// Electromagnet constant k of f = k i^2 / g^2 [N m^2 / A^2]: the fit of Table 3.1's
/// electromagnet column at g = 1 mm within 1 % for i >= 1 A (docs/model.md §2). Used
/// here only until `sim_core::actuator` provides the model.
pub const K_FIT_N_M2_A2: f64 = 4.30e-7;

/// Force panel.
#[derive(Debug, Default)]
pub struct ForcePanel;

impl Panel for ForcePanel {
    fn name(&self) -> &'static str {
        "Force characterisation (Table 3.1)"
    }

    fn help(&self) -> &'static str {
        "Measured electromagnet force (gaussmeter) and the force reaching the MR patch (load \
         cell) at a 1 mm gap, thesis Table 3.1, against the model f = k i^2 / g^2. The loss \
         between the two grows from about 17 % at 0.5 A to 35 % at 5 A."
    }

    fn ui(&mut self, ui: &mut egui::Ui, _cx: &mut PanelContext<'_>) {
        ui.label(format!(
            "model: f = k i^2 / g^2 with k = {K_FIT_N_M2_A2:.2e} N m^2/A^2, g = 1 mm (fit of the \
             electromagnet column; the transmission model of sim-core is not wired in yet)"
        ));
        let h = (ui.available_width() / 3.0).clamp(120.0, 220.0);
        Plot::new("force_plot")
            .height(h)
            .legend(Legend::default())
            .x_axis_label("coil current [A]")
            .y_axis_label("force [N]")
            .show(ui, |p| {
                let em: PlotPoints<'_> = TABLE_3_1.iter().map(|r| [r.0, r.2]).collect();
                let patch: PlotPoints<'_> = TABLE_3_1.iter().map(|r| [r.0, r.1]).collect();
                p.points(Points::new("Table 3.1 electromagnet", em).radius(4.0));
                p.points(Points::new("Table 3.1 at MR patch", patch).radius(4.0));
                let gap_m: f64 = 1e-3;
                let model: PlotPoints<'_> = (0..=50)
                    .map(|i| {
                        let c = i as f64 * 0.1;
                        [c, K_FIT_N_M2_A2 * c * c / (gap_m * gap_m)]
                    })
                    .collect();
                p.line(Line::new("model k i^2/g^2", model));
            });
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fit_matches_table_within_1_percent_above_1_a() {
        for (i, _, em) in TABLE_3_1.iter().filter(|r| r.0 >= 1.0) {
            let f = K_FIT_N_M2_A2 * i * i / 1e-6;
            assert!(
                (f - em).abs() / em < 0.011,
                "i = {i}: model {f}, table {em}"
            );
        }
    }
}
