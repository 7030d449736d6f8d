//! Robustness map panel: a heat map of the running design's reduction at one mode and of its
//! stability over added mass x sensor position (`crate::robustness`); a click loads the case.

use super::{Panel, PanelContext, engine_state_ui};

/// Robustness map panel.
#[derive(Debug, Default)]
pub struct RobustnessPanel {
    mode: usize,
}

/// Colour of a reduction in dB: blue (none) to yellow (40 dB), colour-blind safe (viridis-like).
fn colour(db: f64) -> egui::Color32 {
    let t = (db / 40.0).clamp(0.0, 1.0) as f32;
    let stops = [
        (68, 1, 84),
        (59, 82, 139),
        (33, 145, 140),
        (94, 201, 98),
        (253, 231, 37),
    ];
    let x = t * (stops.len() - 1) as f32;
    let i = (x.floor() as usize).min(stops.len() - 2);
    let f = x - i as f32;
    let mix = |a: u8, b: u8| (f32::from(a) + (f32::from(b) - f32::from(a)) * f).round() as u8;
    let (a, b) = (stops[i], stops[i + 1]);
    egui::Color32::from_rgb(mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
}

impl Panel for RobustnessPanel {
    fn name(&self) -> &'static str {
        "Robustness map"
    }

    fn help(&self) -> &'static str {
        "The running controller, designed once, checked on a heavier blade (added mass, x) and \
         with the sensor moved (y): each cell is the closed loop's reduction at the chosen mode \
         on the full-order plant, black where the loop is unstable. Click a cell to run that \
         case. The CLI prints the same cells: bladesim sweep."
    }

    fn ui(&mut self, ui: &mut egui::Ui, cx: &mut PanelContext<'_>) {
        if !engine_state_ui(ui, cx.model) {
            return;
        }
        let (Some(run), Some(design)) = (cx.model.runs.first(), cx.model.main_design().cloned())
        else {
            ui.label("Choose a controller: the map shows where it keeps working.");
            return;
        };
        // The base case: the run's scenario without the added mass and at the design sensor.
        let mut base = run.scenario.clone();
        base.blade.added_mass_fraction = 0.0;
        let axes = crate::robustness::default_axes(base.load.air_speed_m_s);
        cx.model.robustness.ensure(&base, &design, axes);
        let more = cx.model.robustness.advance(0.004);
        let (done, total) = cx.model.robustness.progress();
        ui.horizontal_wrapped(|ui| {
            for k in 0..3 {
                ui.radio_value(&mut self.mode, k, format!("mode {}", k + 1));
            }
            if more {
                ui.add(
                    egui::ProgressBar::new(done as f32 / total.max(1) as f32)
                        .text(format!("{done} of {total} cells"))
                        .desired_width(160.0),
                );
            } else {
                ui.small(format!(
                    "{total} cells in {:.0} ms",
                    cx.model.robustness.compute_ms
                ));
            }
        });
        if let Some(e) = &cx.model.robustness.error {
            super::report::error_label(ui, e.clone());
        }
        let Some(axes) = cx.model.robustness.axes.clone() else {
            return;
        };
        let (nx, ny) = (axes.added_mass_pct.len(), axes.sensor_position_m.len());
        let cell_w = ((ui.available_width() - 80.0) / nx as f32).clamp(24.0, 90.0);
        let cell_h = 22.0;
        let (rect, resp) = ui.allocate_exact_size(
            egui::vec2(60.0 + cell_w * nx as f32, cell_h * (ny as f32 + 1.5)),
            egui::Sense::click(),
        );
        let painter = ui.painter_at(rect);
        let text = ui.visuals().text_color();
        let font = egui::FontId::proportional(11.0);
        let at = |i: usize, j: usize| {
            egui::Rect::from_min_size(
                rect.min + egui::vec2(60.0 + cell_w * i as f32, cell_h * (ny - 1 - j) as f32),
                egui::vec2(cell_w - 1.0, cell_h - 1.0),
            )
        };
        let mut hovered = None;
        for (n, c) in cx.model.robustness.cells.iter().enumerate() {
            // Cells come added mass slowest, sensor fastest (one air speed).
            let (i, j) = (n / ny, n % ny);
            let r = at(i, j);
            let value = c.reduction_db.get(self.mode).copied().flatten();
            let (fill, label) = match (c.stable, value) {
                (true, Some(db)) => (colour(db), format!("{db:.1}")),
                _ => (egui::Color32::BLACK, "unstable".to_owned()),
            };
            painter.rect_filled(r, 0.0, fill);
            let ink = if c.stable && value.is_some_and(|v| v > 25.0) {
                egui::Color32::BLACK
            } else {
                egui::Color32::WHITE
            };
            painter.text(
                r.center(),
                egui::Align2::CENTER_CENTER,
                label,
                font.clone(),
                ink,
            );
            if resp.hovered() && resp.hover_pos().is_some_and(|p| r.contains(p)) {
                hovered = Some(c.clone());
            }
        }
        for (j, x) in axes.sensor_position_m.iter().enumerate() {
            let r = at(0, j);
            painter.text(
                egui::pos2(rect.min.x + 56.0, r.center().y),
                egui::Align2::RIGHT_CENTER,
                format!("{x:.2} m"),
                font.clone(),
                text,
            );
        }
        for (i, m) in axes.added_mass_pct.iter().enumerate() {
            let r = at(i, 0);
            painter.text(
                egui::pos2(r.center().x, r.max.y + 4.0),
                egui::Align2::CENTER_TOP,
                format!("{m:.0} %"),
                font.clone(),
                text,
            );
        }
        ui.small("x: added mass (% of the blade); y: sensor position; cell: reduction in dB");
        if let Some(c) = hovered {
            if resp.clicked() {
                cx.settings.added_mass_pct = c.added_mass_pct;
                cx.settings.sensor_position_m = c.sensor_position_m;
                cx.settings.preset = crate::settings::Preset::Custom;
                cx.rebuild = true;
            }
            resp.on_hover_text(format!(
                "{:.0} % added mass, sensor at {:.2} m: {}",
                c.added_mass_pct,
                c.sensor_position_m,
                if c.stable {
                    "stable; click to run it".to_owned()
                } else {
                    format!("unstable ({})", c.why.unwrap_or_default())
                }
            ));
        }
        if more {
            ui.ctx().request_repaint();
        }
    }
}
