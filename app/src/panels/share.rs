//! Share and export: copy a link with the full settings, CSV of the visible time series.

use super::{Panel, PanelContext};
use crate::model::Model;

/// Share panel.
#[derive(Debug, Default)]
pub struct SharePanel;

/// CSV of the main run's recorded time series (the window shown in the plots): sim-core's
/// recorder, the same columns and sample times as `bladesim simulate --csv` of the run's
/// scenario. Empty without a run.
pub fn csv(model: &Model) -> String {
    model
        .runs
        .first()
        .map_or_else(String::new, |r| r.recorder().to_csv())
}

/// The file name of a run's CSV export: `bladesim-<blade>.csv`.
fn csv_name(run: &crate::model::Run) -> String {
    format!("bladesim-{}.csv", run.blade.as_str())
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
                // One file per run (compare mode), each in `bladesim simulate --csv`'s format.
                let mut notes = Vec::new();
                for run in &cx.model.runs {
                    let text = run.recorder().to_csv();
                    notes.push(match crate::platform::save_text(&csv_name(run), &text) {
                        Ok(where_) => {
                            format!("exported {} rows to {where_}", text.lines().count() - 1)
                        }
                        Err(e) => format!("export failed: {e}"),
                    });
                }
                *cx.message = Some(notes.join("; "));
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
