//! Tip displacement and control input against time, controlled and uncontrolled twin side
//! by side.

use egui_plot::{Legend, Line, Plot, PlotPoints};

use super::{Panel, PanelContext, engine_state_ui};
use crate::model::History;

/// Time plots panel.
#[derive(Debug, Default)]
pub struct TimePlots {
    png: crate::export::PngExport,
    last_rect: Option<egui::Rect>,
}

fn series(h: &History, f: impl Fn(&crate::engine::Sample) -> f64) -> PlotPoints<'static> {
    h.samples.iter().map(|s| [s.t_s, f(s)]).collect()
}

impl Panel for TimePlots {
    fn name(&self) -> &'static str {
        "Tip motion and control input"
    }

    fn help(&self) -> &'static str {
        "Left: the blade with the chosen controller; right: the same blade on the same \
         disturbance (same seed) without control. Tip displacement in mm, control input in A \
         (electromagnet coil current) or V (PZT). The thesis reports closed-loop gain \
         reductions at mode 1 / 2 of 36.15 / 9.67 dB (MR patch, Table 5.1), 29.82 / 14.19 dB \
         (PZT, Table 5.3), 15.83 / 13.07 dB (MR-filled, Table 5.5)."
    }

    fn ui(&mut self, ui: &mut egui::Ui, cx: &mut PanelContext<'_>) {
        if !engine_state_ui(ui, cx.model) {
            return;
        }
        let Some(run) = cx.model.runs.first() else {
            return;
        };
        let rms = run.history.tip_rms_m(1.0);
        let rms_twin = run.twin.tip_rms_m(1.0);
        let db = if rms > 0.0 && rms_twin > 0.0 {
            20.0 * (rms_twin / rms).log10()
        } else {
            0.0
        };
        if let Some(m) = self.png.poll() {
            *cx.message = Some(m);
        }
        if let Some(r) = self.last_rect {
            self.png.button(ui, r, "bladesim-time.png");
        }
        ui.label(format!(
            "t = {:.2} s   tip RMS (last 1 s): controlled {:.3} mm, uncontrolled {:.3} mm, reduction {:.1} dB",
            run.last().t_s,
            rms * 1e3,
            rms_twin * 1e3,
            db
        ));
        let link = egui::Id::unique("time_link");
        let h = (ui.available_width() / 4.0).clamp(100.0, 180.0);
        let plot = |id: &str, y: &str| {
            Plot::new(id.to_owned())
                .height(h)
                .link_axis(link, [true, false])
                .link_cursor(link, [true, false])
                .legend(Legend::default())
                .y_axis_label(y.to_owned())
                .allow_scroll(false)
        };
        let unit = run.blade.actuator_label();
        let u_label = if unit == "PZT" { "u [V]" } else { "u [A]" };
        let top = ui.cursor().min;
        ui.columns(2, |cols| {
            for (col, (hist, title)) in cols.iter_mut().zip([
                (&run.history, "controlled"),
                (&run.twin, "uncontrolled twin"),
            ]) {
                col.label(title);
                plot(&format!("tip_{title}"), "tip [mm]").show(col, |p| {
                    p.line(Line::new(
                        format!("tip, {title}"),
                        series(hist, |s| s.tip_m * 1e3),
                    ));
                });
                plot(&format!("u_{title}"), u_label).show(col, |p| {
                    p.line(Line::new(format!("u, {title}"), series(hist, |s| s.u)));
                });
            }
        });
        self.last_rect = Some(egui::Rect::from_min_max(top, ui.min_rect().max));
    }
}
