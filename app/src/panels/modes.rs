//! Mode shapes: each mode's shape and frequency, animated one at a time, for the blade being
//! run, with or without the magnet's negative stiffness (`PlantModel::linear_modes`: the
//! modes of the linearised plant the controllers are designed on).

use egui_plot::{Line, PlotPoints};

use super::{Panel, PanelContext, engine_state_ui};
use crate::settings::BladeLabels;

/// Modes offered.
const MODES: usize = 4;

/// Mode shapes panel.
#[derive(Debug, Default)]
pub struct ModeShapesPanel {
    mode: usize,
    without_magnet: bool,
    cache: Option<(
        (sim_core::plant::PlantSpec, bool),
        Result<sim_core::plant::LinearModes, String>,
    )>,
}

impl Panel for ModeShapesPanel {
    fn name(&self) -> &'static str {
        "Mode shapes"
    }

    fn help(&self) -> &'static str {
        "The blade's bending modes (thesis Figure 2.7, Table 2.1): the shape each vibrates in \
         and its frequency, animated one at a time. With an electromagnet the bias current's \
         pull is a negative spring at the magnet (3.5), which lowers the modes and bends their \
         shapes near it; untick it to see the blade alone."
    }

    fn ui(&mut self, ui: &mut egui::Ui, cx: &mut PanelContext<'_>) {
        if !engine_state_ui(ui, cx.model) {
            return;
        }
        let Some(run) = cx.model.runs.first() else {
            return;
        };
        let has_magnet = matches!(run.blade.actuator_label(), "electromagnet");
        ui.horizontal_wrapped(|ui| {
            for k in 0..MODES {
                ui.radio_value(&mut self.mode, k, format!("mode {}", k + 1));
            }
            if has_magnet {
                let mut with = !self.without_magnet;
                ui.checkbox(
                    &mut with,
                    "with the magnet's negative stiffness (bias current)",
                );
                self.without_magnet = !with;
            }
        });
        let with_magnet = has_magnet && !self.without_magnet;
        let key = (run.scenario.plant_spec(), with_magnet);
        if self.cache.as_ref().is_none_or(|(k, _)| *k != key) {
            let modes = run
                .scenario
                .plant_model()
                .map_err(|e| e.to_string())
                .and_then(|m| m.linear_modes(with_magnet, 81).map_err(|e| e.to_string()));
            self.cache = Some((key, modes));
        }
        let Some((_, modes)) = &self.cache else {
            return;
        };
        let modes = match modes {
            Ok(m) => m,
            Err(e) => {
                super::report::error_label(ui, format!("mode shapes: {e}"));
                return;
            }
        };
        let k = self.mode.min(modes.shapes.len().saturating_sub(1));
        let (Some(shape), Some(f)) = (modes.shapes.get(k), modes.freq_hz.get(k)) else {
            return;
        };
        ui.label(
            egui::RichText::new(format!(
                "{}: mode {} at {f:.2} Hz{}",
                run.blade.label(),
                k + 1,
                if with_magnet {
                    " (with the bias's negative stiffness)"
                } else {
                    ""
                }
            ))
            .strong(),
        );
        // One swing per second on screen, whatever the mode's frequency; still while paused
        // (no repaint then).
        let running = !cx.settings.paused;
        let t = ui.input(|i| i.time);
        let a = if running {
            (std::f64::consts::TAU * t).sin()
        } else {
            1.0
        };
        let pts = |s: f64| -> PlotPoints<'static> {
            modes
                .x_m
                .iter()
                .zip(shape)
                .map(|(x, w)| [*x, s * w])
                .collect()
        };
        let h = (ui.available_width() / 4.0).clamp(120.0, 220.0);
        let name = format!("mode {}", k + 1);
        super::legend_above(
            ui,
            &[
                (name.as_str(), super::mode_colour(k), false),
                ("envelope", egui::Color32::GRAY, false),
            ],
        );
        let response = super::plot("mode_shape")
            .height(h)
            .x_axis_label("x along the blade [m]")
            .y_axis_label("deflection (tip = 1)")
            .include_y(-1.2)
            .include_y(1.2)
            .allow_scroll(false)
            .show(ui, |p| {
                p.line(Line::new("envelope", pts(1.0)).color(egui::Color32::GRAY));
                p.line(Line::new("", pts(-1.0)).color(egui::Color32::GRAY));
                p.line(
                    Line::new(format!("mode {}", k + 1), pts(a))
                        .width(2.5)
                        .color(super::mode_colour(k)),
                );
            });
        super::report::record_plot(ui, "mode_shape", &response, None);
        if running {
            ui.ctx().request_repaint();
        }
    }
}
