//! Share and export: copy a link with the full settings, CSV of the visible time series.

use super::{Panel, PanelContext};
use crate::model::Model;

/// Share panel.
#[derive(Debug, Default)]
pub struct SharePanel;

/// CSV of the recorded time series of every run (the window shown in the plots).
pub fn csv(model: &Model) -> String {
    let mut out =
        String::from("run,t_s,tip_m,u,actuator_force_n,aero_force_n,power_w,tip_uncontrolled_m\n");
    for r in &model.runs {
        for (s, t) in r.history.samples.iter().zip(&r.twin.samples) {
            out.push_str(&format!(
                "\"{}\",{},{},{},{},{},{},{}\n",
                r.label.replace('"', "'"),
                s.t_s,
                s.tip_m,
                s.u,
                s.actuator_force_n,
                s.aero_force_n,
                s.power_w,
                t.tip_m
            ));
        }
    }
    out
}

impl Panel for SharePanel {
    fn name(&self) -> &'static str {
        "Share and export"
    }

    fn help(&self) -> &'static str {
        "Copy a link that restores every setting (the URL fragment after '#'), or export the \
         time series shown in the plots as CSV. Settings also persist across restarts."
    }

    fn ui(&mut self, ui: &mut egui::Ui, cx: &mut PanelContext<'_>) {
        let fragment = cx.settings.to_fragment();
        ui.horizontal_wrapped(|ui| {
            if ui.button("Copy link").clicked() {
                let url = crate::platform::share_url(&fragment);
                ui.ctx().copy_text(url.clone());
                *cx.message = Some(format!("Copied {url}"));
            }
            if ui.button("Export CSV").clicked() {
                let text = csv(cx.model);
                *cx.message = Some(match crate::platform::save_text("bladesim.csv", &text) {
                    Ok(where_) => format!("Exported {} rows to {where_}", text.lines().count() - 1),
                    Err(e) => format!("Export failed: {e}"),
                });
            }
        });
        ui.add(
            egui::Label::new(
                egui::RichText::new(format!("#{fragment}"))
                    .small()
                    .monospace(),
            )
            .wrap(),
        );
    }
}
