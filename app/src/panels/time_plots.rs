//! Tip displacement and control input against time, controlled and uncontrolled twin side
//! by side.

use sim_core::sim::StepOutput;

use super::report::{range_of, record_plot};
use super::{Panel, PanelContext, column_line, engine_state_ui};
use crate::model::Run;
use crate::settings::BladeLabels;

/// Time plots panel.
#[derive(Debug, Default)]
pub struct TimePlots {
    png: crate::export::PngExport,
    last_rect: Option<egui::Rect>,
}

fn series(run: &Run, f: impl Fn(&StepOutput) -> f64) -> Vec<[f64; 2]> {
    run.recorder().samples().map(|s| [s.t_s, f(s)]).collect()
}

impl Panel for TimePlots {
    fn name(&self) -> &'static str {
        "Tip motion and control input"
    }

    fn help(&self) -> &'static str {
        "Left: the blade with the chosen controller; right: the same blade on the same \
         disturbance (same seed) without control. Tip displacement in mm, control input in A \
         (electromagnet coil current) or V (PZT). The reduction here is broadband: the tip RMS of \
         the twin over the controlled one, since control came on (the run's) and over the last \
         second. The thesis's tables give peak reductions instead, one per mode (the Bode \
         panel's \"peak reduction\"): the thesis's own values at mode 1 / 2 are 36.15 / 9.67 dB \
         (MR patch, Table 5.1), 29.82 / 14.19 dB (PZT, Table 5.3), 15.83 / 13.07 dB \
         (MR-filled, Table 5.5). A peak reduction is larger than the broadband one, which \
         counts every mode by how much it moves."
    }

    fn ui(&mut self, ui: &mut egui::Ui, cx: &mut PanelContext<'_>) {
        if !engine_state_ui(ui, cx.model) {
            return;
        }
        let Some(run) = cx.model.runs.first() else {
            return;
        };
        let k = cx.model.key_numbers().unwrap_or_default();
        if let Some(m) = self.png.poll() {
            *cx.message = Some(m);
        }
        if let Some(r) = self.last_rect {
            self.png.button(ui, r, "bladesim-time.png");
        }
        ui.label(format!(
            "t = {:.2} s   tip RMS about the mean (last 1 s): controlled {:.3} mm, uncontrolled {:.3} mm, reduction {:.1} dB; since control came on {}",
            run.last().t_s,
            k.tip_rms_mm,
            k.tip_rms_uncontrolled_mm,
            k.reduction_db,
            k.run_reduction_db
                .map_or_else(|| cx.model.settling_text(), |r| format!("{r:.1} dB"))
        ));
        let link = egui::Id::unique("time_link");
        let h = (ui.available_width() / 4.0).clamp(100.0, 180.0);
        let plot = |id: &str, y: &str| {
            super::plot(id.to_owned())
                .height(h)
                .link_axis(link, [true, false])
                .link_cursor(link, [true, false])
                .x_axis_label("t [s]")
                .y_axis_label(y.to_owned())
                .allow_scroll(false)
        };
        // Controlled and twin tip traces on one y range, so the effect of control shows as
        // the smaller trace it is.
        let tip_c = series(run, |s| s.tip_m * 1e3);
        let tip_u = series(run, |s| s.tip_uncontrolled_m * 1e3);
        let tip_max = tip_c
            .iter()
            .chain(&tip_u)
            .map(|p| p[1].abs())
            .filter(|v| v.is_finite())
            .fold(1e-6, f64::max);
        let tip_plot = |id: &str| {
            plot(id, "tip [mm]")
                .include_y(-1.05 * tip_max)
                .include_y(1.05 * tip_max)
        };
        let unit = run.blade.actuator_label();
        let u_label = if unit == "PZT" { "u [V]" } else { "u [A]" };
        let top = ui.cursor().min;
        ui.columns(2, |cols| {
            let (left, right) = cols.split_at_mut(1);
            let (c0, c1) = (&mut left[0], &mut right[0]);
            c0.label("controlled");
            let data = |pts: &[[f64; 2]]| {
                range_of(pts.iter().map(|p| p[0])).zip(range_of(pts.iter().map(|p| p[1])))
            };
            let tip_c_data = data(&tip_c);
            let r = tip_plot("tip_controlled").show(c0, |p| {
                p.line(column_line(p, "tip, controlled", tip_c));
            });
            record_plot(c0, "tip_controlled", &r, tip_c_data);
            let u = series(run, |s| run.input(s));
            let u_data = data(&u);
            let r = plot("u_controlled", u_label).show(c0, |p| {
                p.line(column_line(p, "u, controlled", u));
            });
            record_plot(c0, "u_controlled", &r, u_data);
            c1.label("uncontrolled twin");
            let tip_u_data = data(&tip_u);
            let r = tip_plot("tip_uncontrolled twin").show(c1, |p| {
                p.line(column_line(p, "tip, uncontrolled twin", tip_u));
            });
            record_plot(c1, "tip_uncontrolled", &r, tip_u_data);
            c1.small("no control: the coil stays at the bias current (the PZT at 0 V)");
        });
        self.last_rect = Some(egui::Rect::from_min_max(top, ui.min_rect().max));
    }
}
