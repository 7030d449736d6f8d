//! Actuator power and energy, MR vs PZT, as bars and over time.

use egui_plot::{Bar, BarChart};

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
            let powers: Vec<f64> = runs
                .iter()
                .map(|r| r.recorder().recent(crate::model::RECENT_S).mean_power_w)
                .collect();
            let scale = BarScale::for_values(&powers);
            let bars: Vec<Bar> = runs
                .iter()
                .zip(&powers)
                .enumerate()
                .map(|(i, (r, p))| {
                    let (base, height) = scale.bar(*p);
                    Bar::new(i as f64, height)
                        .base_offset(base)
                        .name(&r.label)
                        .fill(super::config_colour(r.blade))
                })
                .collect();
            // The bars sit at x = 0, 1, 2: the axis names each by its configuration.
            let names: Vec<String> = runs.iter().map(|r| r.blade.label().to_owned()).collect();
            let tops: Vec<(f64, f64)> = powers.iter().map(|p| (*p, scale.top(*p))).collect();
            // Room above the tallest bar for its value label.
            let highest = tops.iter().map(|t| t.1).fold(f64::NEG_INFINITY, f64::max);
            let y_top = if scale.log {
                highest + 0.6
            } else {
                highest.max(1e-3) * 1.2
            };
            let y_label = if scale.log {
                "mean power [W], log scale"
            } else {
                "mean power [W]"
            };
            let bars_response = super::plot("power_bars")
                .height(h)
                .y_axis_label(y_label)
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
                .include_y(scale.floor())
                .include_y(y_top);
            let bars_response = if scale.log {
                bars_response
                    .y_grid_spacer(egui_plot::log_grid_spacer(10))
                    .y_axis_formatter(|m, _| format_watts(10f64.powf(m.value)))
            } else {
                bars_response
            }
            .show(&mut cols[0], |p| {
                p.bar_chart(BarChart::new("mean power", bars));
                // Each bar's value over it, readable however small the bar.
                for (i, (w, top)) in tops.iter().enumerate() {
                    p.text(
                        egui_plot::Text::new(
                            "",
                            egui_plot::PlotPoint::new(i as f64, *top),
                            format_watts(*w),
                        )
                        .anchor(egui::Align2::CENTER_BOTTOM),
                    );
                }
            });
            super::report::record_plot(&cols[0], "power_bars", &bars_response, None);
            let keys: Vec<(&str, egui::Color32, bool)> = runs
                .iter()
                .map(|r| (r.label.as_str(), super::config_colour(r.blade), false))
                .collect();
            super::legend_above(&mut cols[1], &keys);
            let time_response = super::plot("power_time")
                .height(h)
                .y_axis_label("power [W]")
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
            super::report::record_plot(&cols[1], "power_time", &time_response, None);
        });
    }
}

/// How the power bars are drawn: linear, or in log10 when the values span over two decades
/// (the PZT's milliwatts beside the coils' watts).
#[derive(Clone, Copy, Debug, PartialEq)]
struct BarScale {
    log: bool,
    /// The bars' base in log10 W (log scale).
    base: f64,
}

impl BarScale {
    fn for_values(values: &[f64]) -> Self {
        let positive = values.iter().copied().filter(|v| *v > 0.0 && v.is_finite());
        let (lo, hi) = positive.fold((f64::INFINITY, 0.0_f64), |(lo, hi), v| {
            (lo.min(v), hi.max(v))
        });
        let log = hi > 0.0 && hi / lo > 100.0;
        Self {
            log,
            base: if log { lo.log10().floor() - 0.5 } else { 0.0 },
        }
    }

    /// `(base offset, height)` of the bar of `w` watts.
    fn bar(self, w: f64) -> (f64, f64) {
        if self.log {
            (self.base, (w.max(1e-12).log10() - self.base).max(0.0))
        } else {
            (0.0, w)
        }
    }

    /// Where the bar of `w` ends on the y axis.
    fn top(self, w: f64) -> f64 {
        let (b, h) = self.bar(w);
        b + h
    }

    /// The lowest y drawn.
    fn floor(self) -> f64 {
        self.base
    }
}

/// Watts with 3 significant digits in W or mW.
fn format_watts(w: f64) -> String {
    if !w.is_finite() {
        return "-".to_owned();
    }
    if w != 0.0 && w.abs() < 0.1 {
        format!("{:.3} mW", w * 1e3)
    } else {
        format!("{w:.3} W")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bars_spanning_decades_go_on_a_log_axis_with_every_bar_visible() {
        let s = BarScale::for_values(&[2.8, 0.0007]);
        assert!(s.log);
        let (_, small) = s.bar(0.0007);
        let (_, big) = s.bar(2.8);
        assert!(small > 0.3 && big > small, "{small} {big}");
        assert!(!BarScale::for_values(&[6.3, 2.3]).log);
        assert_eq!(format_watts(0.0007), "0.700 mW");
        assert_eq!(format_watts(2.8), "2.800 W");
    }
}
