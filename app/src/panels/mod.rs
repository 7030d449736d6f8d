//! Panels: small types behind one trait (the `View`/`Demo` pattern of egui_demo_lib), so a
//! panel is added without touching the frame code.

use crate::model::Model;
use crate::settings::Settings;

pub mod blade_gpu;
pub mod blade_view;
pub mod bode;
pub mod compare;
pub mod controls;
pub mod design;
pub mod figures;
pub mod force;
pub mod modes;
pub mod power;
pub mod robustness;
pub mod share;
pub mod time_plots;

/// What a panel may read and change.
#[derive(Debug)]
pub struct PanelContext<'a> {
    /// The settings; a panel that changes a setting which needs new runs sets `rebuild`.
    pub settings: &'a mut Settings,
    /// The simulation runs and their histories.
    pub model: &'a mut Model,
    /// Set to true to rebuild the runs from the settings after this frame.
    pub rebuild: bool,
    /// Set to true to advance one step after this frame.
    pub step: bool,
    /// Text of a transient message (copied link, exported file, error).
    pub message: &'a mut Option<String>,
}

/// One panel of the app.
pub trait Panel {
    /// Title (unique; also the panel's id).
    fn name(&self) -> &'static str;
    /// Short "what am I looking at" help, with the thesis's numbers for comparison.
    fn help(&self) -> &'static str;
    /// Draws the panel.
    fn ui(&mut self, ui: &mut egui::Ui, cx: &mut PanelContext<'_>);
}

/// The panels shown in the central area, in order.
pub fn all_panels() -> Vec<Box<dyn Panel>> {
    vec![
        Box::new(blade_view::BladeView::default()),
        Box::new(time_plots::TimePlots::default()),
        Box::new(bode::BodePanel::default()),
        Box::new(power::PowerPanel),
        Box::new(force::ForcePanel),
        Box::new(modes::ModeShapesPanel::default()),
        Box::new(compare::ComparePanel),
        Box::new(design::DesignPanel::default()),
        Box::new(robustness::RobustnessPanel::default()),
        Box::new(figures::FiguresPanel::default()),
        Box::new(share::SharePanel),
    ]
}

/// Shows "engine not available" (or the engine error) when there are no runs; returns
/// whether runs exist.
pub fn engine_state_ui(ui: &mut egui::Ui, model: &Model) -> bool {
    if model.available() {
        if let Some(e) = &model.error {
            ui.colored_label(ui.visuals().error_fg_color, format!("Engine error: {e}"));
        }
        if let Some(w) = &model.warning {
            ui.colored_label(ui.visuals().warn_fg_color, w);
        }
        true
    } else {
        let text = model
            .error
            .as_deref()
            .unwrap_or(crate::engine::ENGINE_MISSING);
        ui.colored_label(ui.visuals().warn_fg_color, text);
        false
    }
}

/// A line of `points` (x increasing) decimated to the plot's pixel columns
/// ([`sim_core::envelope::envelope_points`]): the same pixels as every point, at most four
/// points per column, so a 20,000-sample history costs what its width costs to draw.
pub fn column_line(
    plot_ui: &egui_plot::PlotUi<'_>,
    name: impl Into<String>,
    points: impl IntoIterator<Item = [f64; 2]>,
) -> egui_plot::Line<'static> {
    let all: Vec<[f64; 2]> = points.into_iter().collect();
    let ppp = f64::from(plot_ui.ctx().pixels_per_point());
    // Columns anchored at x = 0, so they stay put while the history scrolls.
    let width = plot_ui.transform().dvalue_dpos()[0].abs() / ppp.max(1e-3);
    let kept = sim_core::envelope::envelope_points(&all, 0.0, width);
    egui_plot::Line::new(name.into(), egui_plot::PlotPoints::from(kept))
}
