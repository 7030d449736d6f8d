//! Compare mode: two or three configurations on the same disturbance.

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
        // One unit per axis: coil currents (A) and PZT voltages (V) get a plot each, so 2 A
        // currents are not flattened under +-30 V.
        let tip = |_: &crate::model::Run, s: &sim_core::sim::StepOutput| s.tip_m * 1e3;
        let input = |r: &crate::model::Run, s: &sim_core::sim::StepOutput| r.input(s);
        let power = |_: &crate::model::Run, s: &sim_core::sim::StepOutput| s.power_w;
        type Series = fn(&crate::model::Run, &sim_core::sim::StepOutput) -> f64;
        type Pick = fn(&crate::model::Run) -> bool;
        let plots: [(&str, &str, Series, Pick); 4] = [
            ("cmp_tip", "tip [mm]", tip, |_| true),
            ("cmp_u_a", "coil current about the bias [A]", input, |r| {
                r.blade.actuator_label() == "electromagnet"
            }),
            ("cmp_u_v", "PZT voltage [V]", input, |r| {
                r.blade.actuator_label() == "PZT"
            }),
            ("cmp_p", "power [W]", power, |_| true),
        ];
        for (id, y, f, pick) in plots {
            if !runs.iter().any(pick) {
                continue;
            }
            let keys: Vec<(&str, egui::Color32, bool)> = runs
                .iter()
                .filter(|r| pick(r))
                .map(|r| (r.label.as_str(), super::config_colour(r.blade), false))
                .collect();
            super::legend_above(ui, &keys);
            let response = super::plot(id)
                .height(h)
                .y_axis_label(y)
                .link_axis(link, [true, false])
                .show(ui, |p| {
                    for r in runs.iter().filter(|r| pick(r)) {
                        let pts = r
                            .recorder()
                            .samples()
                            .map(|s| [s.t_s, f(r, s)])
                            .collect::<Vec<_>>();
                        p.line(
                            super::column_line(p, r.label.clone(), pts)
                                .color(super::config_colour(r.blade)),
                        );
                    }
                });
            super::report::record_plot(ui, id, &response, None);
        }
    }
}
