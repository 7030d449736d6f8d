//! Force characterisation: thesis Table 3.1 against sim-core's electromagnet law (the one the
//! engine steps and the design plant linearises).

use egui_plot::{Line, PlotPoints, Points};
use sim_core::actuator::{Electromagnet, TABLE_3_1};

use super::{Panel, PanelContext};

/// The model's curves at a 1 mm gap, blade at rest: (current [A], electromagnet force [N],
/// force reaching the blade [N]), 0 to 5 A.
pub fn model_curves() -> Vec<(f64, f64, f64)> {
    let magnet = Electromagnet::patch();
    (0..=50)
        .map(|i| {
            let c = i as f64 * 0.1;
            let f = magnet.force(c, 0.0, 0.0);
            (c, f.electromagnet_n, f.transmitted_n)
        })
        .collect()
}

/// Force panel.
#[derive(Debug, Default)]
pub struct ForcePanel;

impl Panel for ForcePanel {
    fn name(&self) -> &'static str {
        "Force characterisation (Table 3.1)"
    }

    fn help(&self) -> &'static str {
        "Measured electromagnet force (gaussmeter) and the force reaching the MR patch (load \
         cell) at a 1 mm gap, thesis Table 3.1, against the model's law f = k i^2 / g^2 \
         (k fitted to the electromagnet column) and its transmission (fitted to the load-cell \
         column): the loss grows from about 17 % at 0.5 A to 35 % at 5 A (docs/model.md §2)."
    }

    fn ui(&mut self, ui: &mut egui::Ui, _cx: &mut PanelContext<'_>) {
        let m = Electromagnet::patch();
        ui.label(format!(
            "model (sim-core): f = k i^2 / g^2 with k = {:.4e} N m^2/A^2, g = 1 mm, and the \
             fitted transmission eta(i) to the blade",
            m.force_constant_n_m2_a2
        ));
        let h = (ui.available_width() / 3.0).clamp(120.0, 220.0);
        let curves = model_curves();
        super::legend_above(
            ui,
            &[
                ("Table 3.1 electromagnet", super::series_colour(0), false),
                ("Table 3.1 at MR patch", super::series_colour(1), false),
                ("model k i^2/g^2", super::series_colour(0), true),
                ("model at the blade", super::series_colour(1), true),
            ],
        );
        let response = super::plot("force_plot")
            .height(h)
            .x_axis_label("coil current [A]")
            .y_axis_label("force [N]")
            .show(ui, |p| {
                let em: PlotPoints<'_> = TABLE_3_1.iter().map(|r| [r.0, r.2]).collect();
                let patch: PlotPoints<'_> = TABLE_3_1.iter().map(|r| [r.0, r.1]).collect();
                p.points(
                    Points::new("Table 3.1 electromagnet", em)
                        .radius(4.0)
                        .color(super::series_colour(0)),
                );
                p.points(
                    Points::new("Table 3.1 at MR patch", patch)
                        .radius(4.0)
                        .color(super::series_colour(1)),
                );
                let em: PlotPoints<'_> = curves.iter().map(|c| [c.0, c.1]).collect();
                let tr: PlotPoints<'_> = curves.iter().map(|c| [c.0, c.2]).collect();
                p.line(
                    Line::new("model k i^2/g^2", em)
                        .color(super::series_colour(0))
                        .style(egui_plot::LineStyle::dashed_loose()),
                );
                p.line(
                    Line::new("model at the blade", tr)
                        .color(super::series_colour(1))
                        .style(egui_plot::LineStyle::dashed_loose()),
                );
            });
        super::report::record_plot(ui, "force_plot", &response, None);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_panel_draws_sim_cores_law_which_matches_table_3_1() {
        let curves = model_curves();
        for (i, patch, em) in TABLE_3_1.iter().filter(|r| r.0 >= 1.0) {
            let c = curves
                .iter()
                .find(|c| (c.0 - i).abs() < 1e-9)
                .expect("a point at the table's current");
            assert!(
                (c.1 - em).abs() / em < 0.011,
                "i = {i}: model {}, table {em}",
                c.1
            );
            assert!(
                (c.2 - patch).abs() / patch < 0.05,
                "i = {i}: model {}, table {patch}",
                c.2
            );
        }
    }
}
