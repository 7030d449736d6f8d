//! Compare mode: two or three configurations on the same disturbance.

use egui_plot::{Legend, Plot};

use super::{Panel, PanelContext, engine_state_ui};
use crate::model::RECENT_S;
use crate::settings::{BladeConfig, BladeLabels};

/// Compare panel.
#[derive(Debug, Default)]
pub struct ComparePanel;

impl Panel for ComparePanel {
    fn name(&self) -> &'static str {
        "Compare configurations"
    }

    fn help(&self) -> &'static str {
        "Run up to three blade configurations at once with the same controller choice and the \
         same disturbance (same seed), as in thesis sections 5.3 and 5.4 (MR patch vs PZT \
         patch vs MR-filled). The first is the main configuration from Controls."
    }

    fn ui(&mut self, ui: &mut egui::Ui, cx: &mut PanelContext<'_>) {
        let s = &mut *cx.settings;
        ui.horizontal_wrapped(|ui| {
            ui.label("Also run:");
            for b in BladeConfig::ALL {
                if b == s.blade {
                    continue;
                }
                let mut on = s.compare.contains(&b);
                if ui.checkbox(&mut on, b.label()).changed() {
                    if on && s.compare.len() < 3 {
                        s.compare.push(b);
                    } else {
                        s.compare.retain(|x| *x != b);
                    }
                    cx.rebuild = true;
                }
            }
            if ui.button("MR patch vs PZT patch vs MR-filled").clicked() {
                s.blade = BladeConfig::MrPatch;
                s.compare = vec![BladeConfig::PztPatch, BladeConfig::MrFilled];
                cx.rebuild = true;
            }
        });
        if !engine_state_ui(ui, cx.model) {
            return;
        }
        let runs = &cx.model.runs;
        for r in runs {
            let w = r.recorder().recent(RECENT_S);
            ui.label(format!(
                "{}: tip RMS about the mean (1 s) {:.3} mm, mean power {:.3} W",
                r.label,
                w.rms_controlled_m * 1e3,
                w.mean_power_w
            ));
        }
        let h = (ui.available_width() / 4.0).clamp(100.0, 180.0);
        let link = egui::Id::unique("compare_link");
        for (id, y, f) in [
            (
                "cmp_tip",
                "tip [mm]",
                (|_: &crate::model::Run, s: &sim_core::sim::StepOutput| s.tip_m * 1e3)
                    as fn(&_, &_) -> f64,
            ),
            ("cmp_u", "u [A or V]", |r, s| r.input(s)),
            ("cmp_p", "power [W]", |_, s| s.power_w),
        ] {
            Plot::new(id)
                .height(h)
                .legend(Legend::default())
                .y_axis_label(y)
                .link_axis(link, [true, false])
                .show(ui, |p| {
                    for r in runs {
                        let pts = r
                            .recorder()
                            .samples()
                            .map(|s| [s.t_s, f(r, s)])
                            .collect::<Vec<_>>();
                        p.line(super::column_line(p, r.label.clone(), pts));
                    }
                });
        }
    }
}
