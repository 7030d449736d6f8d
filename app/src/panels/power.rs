//! Actuator power and energy, MR vs PZT, as bars and over time.

use egui_plot::{Bar, BarChart, Legend};

use super::{Panel, PanelContext, engine_state_ui};
use crate::settings::BladeLabels;

/// Power panel.
#[derive(Debug, Default)]
pub struct PowerPanel;

impl Panel for PowerPanel {
    fn name(&self) -> &'static str {
        "Power and energy"
    }

    fn help(&self) -> &'static str {
        "Actuator power: coil I^2 R (R = 0.7 ohm, I = i0 + ic) for the electromagnet, \
         pi f C V^2 (eq 5.10, reactive) for the PZT. Thesis Table 5.4 (30 s repeated control): \
         MR patch 6.31 W, PZT patch 2.26 W. Use compare mode (MR patch vs PZT patch) to see \
         both. Bars: mean power over the last second."
    }

    fn ui(&mut self, ui: &mut egui::Ui, cx: &mut PanelContext<'_>) {
        if !engine_state_ui(ui, cx.model) {
            return;
        }
        let runs = &cx.model.runs;
        for r in runs {
            let (recent, metrics) = {
                let rec = r.recorder();
                (rec.recent(crate::model::RECENT_S), rec.metrics())
            };
            ui.label(format!(
                "{}: mean power (1 s) {:.3} W, energy {:.2} J",
                r.label, recent.mean_power_w, metrics.energy_j
            ));
        }
        let h = (ui.available_width() / 4.0).clamp(100.0, 180.0);
        ui.columns(2, |cols| {
            let bars: Vec<Bar> = runs
                .iter()
                .enumerate()
                .map(|(i, r)| {
                    Bar::new(
                        i as f64,
                        r.recorder().recent(crate::model::RECENT_S).mean_power_w,
                    )
                    .name(&r.label)
                    .fill(super::config_colour(r.blade))
                })
                .collect();
            // The bars sit at x = 0, 1, 2: the axis names each by its configuration.
            let names: Vec<String> = runs.iter().map(|r| r.blade.label().to_owned()).collect();
            super::plot("power_bars")
                .height(h)
                .y_axis_label("mean power [W]")
                .show_x(false)
                .x_grid_spacer(egui_plot::uniform_grid_spacer(|_| [1.0, 1.0, 1.0]))
                .x_axis_formatter(move |m, _| {
                    let i = m.value.round();
                    if (m.value - i).abs() < 1e-6 && i >= 0.0 {
                        names.get(i as usize).cloned().unwrap_or_default()
                    } else {
                        String::new()
                    }
                })
                .legend(Legend::default())
                .show(&mut cols[0], |p| {
                    p.bar_chart(BarChart::new("mean power", bars))
                });
            super::plot("power_time")
                .height(h)
                .y_axis_label("power [W]")
                .legend(Legend::default())
                .show(&mut cols[1], |p| {
                    for r in runs {
                        let pts = r
                            .recorder()
                            .samples()
                            .map(|s| [s.t_s, s.power_w])
                            .collect::<Vec<_>>();
                        p.line(
                            super::column_line(p, r.label.clone(), pts)
                                .color(super::config_colour(r.blade)),
                        );
                    }
                });
        });
    }
}
