//! The thesis's figures made by the model, on request: the data of `sim_core::figures` (the
//! same `bladesim reproduce --figures` draws as PNG), plotted here with egui_plot.

use egui_plot::{Bar, BarChart};
use sim_core::figures::{self, CATALOGUE, Figure, MORE, NOT_MADE};

use super::{Panel, PanelContext};

/// Labels of the panel's controls (tests click them).
pub mod labels {
    /// The button that makes the chosen figure.
    pub const MAKE: &str = "Make figure";
}

/// The figures panel: a figure chosen from the catalogue, made when asked.
#[derive(Debug)]
pub struct FiguresPanel {
    selected: &'static str,
    /// A figure asked for and whether its "making ..." line was drawn (it is made on the
    /// frame after, so the line shows while sim-core computes).
    pending: Option<(&'static str, bool)>,
    made: Option<Result<Figure, String>>,
}

impl Default for FiguresPanel {
    fn default() -> Self {
        Self {
            selected: "5.7",
            pending: None,
            made: None,
        }
    }
}

impl FiguresPanel {
    /// The figure shown (after [`labels::MAKE`]), or its error.
    pub fn made(&self) -> Option<&Result<Figure, String>> {
        self.made.as_ref()
    }
}

/// One panel of a figure as an egui_plot (a log abscissa as log10 with decimal labels).
fn plot_panel(ui: &mut egui::Ui, id: &str, k: usize, p: &figures::Panel) {
    ui.label(egui::RichText::new(&p.title).strong());
    let log = p.log_x;
    let mut plot = super::plot(format!("figure_{id}_{k}"))
        .height(220.0)
        .x_axis_label(if log {
            format!("{} (log)", p.x_label)
        } else {
            p.x_label.clone()
        })
        .y_axis_label(p.y_label.clone());
    if log {
        plot = plot
            .x_axis_formatter(|m, _| format!("{:.3}", 10f64.powf(m.value)))
            .x_grid_spacer(egui_plot::log_grid_spacer(10));
    }
    if !p.bars {
        let keys: Vec<(&str, egui::Color32, bool)> = p
            .series
            .iter()
            .enumerate()
            .map(|(i, s)| (s.name.as_str(), super::series_colour(i), false))
            .collect();
        super::legend_above(ui, &keys);
    }
    let response = plot.show(ui, |pu| {
        if p.bars {
            let bars = p
                .series
                .iter()
                .map(|s| {
                    Bar::new(
                        s.x.first().copied().unwrap_or(0.0),
                        s.y.first().copied().unwrap_or(0.0),
                    )
                    .name(&s.name)
                    .width(0.7)
                })
                .collect();
            pu.bar_chart(BarChart::new(&p.title, bars));
            // Each bar named over it (the legend would cover the bars).
            for s in &p.series {
                let (x, y) = (
                    s.x.first().copied().unwrap_or(0.0),
                    s.y.first().copied().unwrap_or(0.0),
                );
                pu.text(
                    egui_plot::Text::new("", egui_plot::PlotPoint::new(x, y), s.name.as_str())
                        .anchor(egui::Align2::CENTER_BOTTOM),
                );
            }
            return;
        }
        for (i, s) in p.series.iter().enumerate() {
            let pts =
                s.x.iter()
                    .zip(&s.y)
                    .filter(|(x, y)| x.is_finite() && y.is_finite() && (!log || **x > 0.0))
                    .map(|(x, y)| [if log { x.log10() } else { *x }, *y]);
            pu.line(super::column_line(pu, s.name.clone(), pts).color(super::series_colour(i)));
        }
    });
    super::report::record_plot(ui, &format!("figure_{id}_{k}"), &response, None);
}

impl Panel for FiguresPanel {
    fn name(&self) -> &'static str {
        "Thesis figures"
    }

    fn help(&self) -> &'static str {
        "The thesis's figures that the model can make (chapters 2 to 5): mode shapes, force \
         laws, weights against Delta_m, designs compared, spectra open vs closed loop, time \
         histories of continuous and repeated control, control inputs, power. Each is computed \
         by sim-core when asked (runs of 24 to 120 simulated seconds), the same data `bladesim \
         reproduce --figures DIR` writes as PNG and CSV. The thesis's plots are not preserved \
         as data: its caption and what its text says are shown beside ours."
    }

    fn ui(&mut self, ui: &mut egui::Ui, _cx: &mut PanelContext<'_>) {
        ui.horizontal(|ui| {
            egui::ComboBox::from_label("figure")
                .selected_text(self.selected)
                .width(90.0)
                .show_ui(ui, |ui| {
                    for f in CATALOGUE.iter().chain(MORE.iter()) {
                        ui.selectable_value(
                            &mut self.selected,
                            f.id,
                            format!("{} {}", f.id, figures::short_caption(f.caption, 70)),
                        );
                    }
                });
            if ui.button(labels::MAKE).clicked() {
                self.pending = Some((self.selected, false));
                ui.ctx().request_repaint();
            }
        });
        match self.pending {
            Some((id, true)) => {
                self.pending = None;
                self.made = Some(figures::figure(id).map_err(|e| e.to_string()));
            }
            Some((id, false)) => {
                self.pending = Some((id, true));
                ui.label(format!("making figure {id} ..."));
                ui.ctx().request_repaint();
                return;
            }
            None => {}
        }
        match &self.made {
            None => {
                ui.label("Choose a figure and make it.");
            }
            Some(Err(e)) => {
                super::report::error_label(ui, e.clone());
            }
            Some(Ok(f)) => {
                ui.label(egui::RichText::new(format!("Figure {}: {}", f.id, f.caption)).strong());
                ui.label(format!("The thesis shows: {}", f.thesis_shows));
                ui.label(format!("Ours: {}", f.ours));
                for (k, p) in f.panels.iter().enumerate() {
                    plot_panel(ui, f.id, k, p);
                }
            }
        }
        egui::CollapsingHeader::new("Figures the model cannot make")
            .id_salt("figures_not_made")
            .show(ui, |ui| {
                for (ids, why) in NOT_MADE {
                    ui.label(format!("{ids}: {why}"));
                }
            });
    }
}
