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
pub mod report;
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
    /// A settings patch to apply after this frame as `set()` does (the one path for changes
    /// that need more than a field: entering or leaving the sandbox).
    pub patch: &'a mut Option<serde_json::Value>,
}

impl PanelContext<'_> {
    /// The settings' controller changed: it is switched in the running simulation, or, while a
    /// challenge runs (judged on one run from t = 0), the runs start again with it.
    pub fn switch_controller(&mut self) {
        if self.settings.challenge.is_empty() {
            self.model.set_controller(self.settings);
        } else {
            self.rebuild = true;
        }
    }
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
            report::error_label(ui, format!("Engine error: {e}"));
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
        report::error_label(ui, text);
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

/// Every plot of the app in the house style: the mouse wheel and a drag scroll the page
/// instead of panning or zooming the plot (a stray scroll once left a Bode at -2800 dB in
/// every later lesson step), so what is drawn is always the data's own range.
/// Ticks are 1, 2 or 5 times a power of ten, as many as fit with labels readable (at least 4
/// where the axis is long enough for 4 labels).
pub fn plot(id: impl egui::AsIdSalt) -> egui_plot::Plot<'static> {
    egui_plot::Plot::new(id)
        .allow_scroll(false)
        .allow_drag(false)
        .allow_zoom(false)
        .allow_boxed_zoom(false)
        .x_grid_spacer(nice_grid_spacer(X_LABEL_PT))
        .y_grid_spacer(nice_grid_spacer(Y_LABEL_PT))
        .x_axis_formatter(|m, _| tick_label(m.value, m.step_size))
        .y_axis_formatter(|m, _| tick_label(m.value, m.step_size))
}

/// A tick's label with the decimals its step needs (egui_plot's default rounds the decimals
/// of a step of 0.5 to none, so 0.5 read "0").
pub fn tick_label(value: f64, step: f64) -> String {
    let decimals = if step > 0.0 && step.is_finite() {
        (-(step.log10() + 1e-9).floor()).max(0.0) as usize
    } else {
        0
    };
    let v = if value.abs() < step * 1e-6 {
        0.0
    } else {
        value
    };
    format!("{v:.decimals$}")
}

/// Room a tick label needs along the axis, points: egui_plot hides labels closer than 60 (x)
/// and 20 (y) and fades them in to 80 and 30.
const X_LABEL_PT: f64 = 80.0;
const Y_LABEL_PT: f64 = 30.0;

/// egui_plot's `grid_spacing.min` (points per `GridInput::base_step_size`).
const GRID_SPACING_MIN_PT: f64 = 8.0;

/// The tick step of an axis spanning `span` at `pt_per_unit`: the largest 1-2-5 step giving
/// at least 4 ticks, unless labels `min_label_pt` apart need a larger one.
pub fn nice_step(span: f64, pt_per_unit: f64, min_label_pt: f64) -> f64 {
    let nice = |x: f64| {
        let mag = 10f64.powf(x.log10().floor());
        [1.0, 2.0, 5.0, 10.0]
            .into_iter()
            .map(|m| m * mag)
            .find(|s| *s >= x * (1.0 - 1e-9))
            .unwrap_or(10.0 * mag)
    };
    // Largest nice step <= span / 4: the next nice step above span / 8 ... span / 4.
    let four = {
        let s = nice(span / 4.0);
        if s > span / 4.0 * (1.0 + 1e-9) {
            let mag = 10f64.powf(s.log10().floor());
            let m = s / mag;
            if m > 4.0 {
                2.0 * mag
            } else if m > 1.5 {
                mag
            } else {
                0.5 * mag
            }
        } else {
            s
        }
    };
    let readable = nice(min_label_pt / pt_per_unit);
    four.max(readable)
}

/// A grid spacer with [`nice_step`] ticks (one line width: every tick labelled).
pub fn nice_grid_spacer(
    min_label_pt: f64,
) -> impl Fn(egui_plot::GridInput) -> Vec<egui_plot::GridMark> + 'static {
    move |input: egui_plot::GridInput| {
        let (lo, hi) = input.bounds;
        let span = hi - lo;
        let pt_per_unit = GRID_SPACING_MIN_PT / input.base_step_size;
        if !(span.is_finite() && span > 0.0 && pt_per_unit.is_finite() && pt_per_unit > 0.0) {
            return Vec::new();
        }
        let step = nice_step(span, pt_per_unit, min_label_pt);
        let (first, last) = ((lo / step).ceil(), (hi / step).floor());
        if last - first >= 1000.0 {
            return Vec::new();
        }
        (first as i64..=last as i64)
            .map(|i| egui_plot::GridMark {
                value: i as f64 * step,
                step_size: step,
            })
            .collect()
    }
}

/// The colour of mode `k` (0-based) in every view (Bode marks, mode shapes): a fixed cycle,
/// so mode 2 is the same colour wherever it is drawn.
pub fn mode_colour(k: usize) -> egui::Color32 {
    const C: [egui::Color32; 6] = [
        egui::Color32::from_rgb(213, 94, 0),    // vermillion
        egui::Color32::from_rgb(86, 180, 233),  // sky blue
        egui::Color32::from_rgb(240, 228, 66),  // yellow
        egui::Color32::from_rgb(0, 158, 115),   // bluish green
        egui::Color32::from_rgb(204, 121, 167), // reddish purple
        egui::Color32::from_rgb(150, 150, 150), // grey
    ];
    C[k % C.len()]
}

/// Colour of the `i`-th series of a plot that is not a mode or a blade configuration
/// (open / closed loop, measured / model), so a legend above the plot can name it.
pub fn series_colour(i: usize) -> egui::Color32 {
    const C: [egui::Color32; 4] = [
        egui::Color32::from_rgb(0, 114, 178),   // blue
        egui::Color32::from_rgb(230, 159, 0),   // orange
        egui::Color32::from_rgb(120, 120, 120), // grey
        egui::Color32::from_rgb(204, 121, 167), // reddish purple
    ];
    C[i % C.len()]
}

/// A plot's legend as one wrapped row above it, outside the data (egui_plot draws its legend
/// over the plot area): a short stroke in each series' colour, dashed where the series is,
/// then its name.
pub fn legend_above(ui: &mut egui::Ui, keys: &[(&str, egui::Color32, bool)]) {
    ui.horizontal_wrapped(|ui| {
        ui.spacing_mut().item_spacing.x = 4.0;
        for (name, colour, dashed) in keys {
            let (rect, _) = ui.allocate_exact_size(egui::vec2(18.0, 10.0), egui::Sense::hover());
            let y = rect.center().y;
            let stroke = egui::Stroke::new(2.0, *colour);
            if *dashed {
                for k in 0..3 {
                    let x0 = rect.left() + 7.0 * k as f32;
                    ui.painter().line_segment(
                        [
                            egui::pos2(x0, y),
                            egui::pos2((x0 + 4.0).min(rect.right()), y),
                        ],
                        stroke,
                    );
                }
            } else {
                ui.painter().line_segment(
                    [egui::pos2(rect.left(), y), egui::pos2(rect.right(), y)],
                    stroke,
                );
            }
            ui.small(*name);
            ui.add_space(6.0);
        }
    });
}

/// Okabe-Ito colours (distinct under the common colour-blindnesses), one per blade
/// configuration, so a configuration has the same colour in every plot.
pub fn config_colour(blade: crate::settings::BladeConfig) -> egui::Color32 {
    use crate::settings::BladeConfig as B;
    match blade {
        B::MrPatch => egui::Color32::from_rgb(0, 114, 178), // blue
        B::PztPatch => egui::Color32::from_rgb(230, 159, 0), // orange
        B::MrFilled => egui::Color32::from_rgb(0, 158, 115), // bluish green
        B::Hollow => egui::Color32::from_rgb(204, 121, 167), // reddish purple
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::settings::BladeConfig;

    #[test]
    fn tick_labels_keep_the_decimals_of_their_step() {
        assert_eq!(tick_label(0.5, 0.5), "0.5");
        assert_eq!(tick_label(0.4, 0.2), "0.4");
        assert_eq!(tick_label(0.05, 0.05), "0.05");
        assert_eq!(tick_label(20.0, 5.0), "20");
        assert_eq!(tick_label(-1e-17, 0.1), "0.0");
    }

    #[test]
    fn ticks_are_1_2_5_at_least_four_where_they_fit() {
        for (span, pt) in [
            (0.6, 1000.0),
            (3.7, 50.0),
            (0.029, 5000.0),
            (250.0, 2.0),
            (1e-5, 1e7),
        ] {
            let step = nice_step(span, pt, 30.0);
            let m = step / 10f64.powf(step.log10().floor());
            assert!(
                [1.0, 2.0, 5.0].iter().any(|n| (m - n).abs() < 1e-9),
                "{span}: step {step}"
            );
            let intervals = span / step;
            // An axis with room for 4 labels (and the 2.5x of a 1-2-5 step) gets 4 intervals.
            if span * pt >= 4.0 * 30.0 * 2.5 {
                assert!(intervals >= 4.0 - 1e-9, "{span}: {intervals} intervals");
                assert!(intervals <= 10.0 + 1e-9, "{span}: {intervals} intervals");
            }
            assert!(
                step * pt >= 30.0 * 0.999,
                "{span}: labels {} pt apart",
                step * pt
            );
        }
        // a short axis gets fewer ticks, still readable: 60 pt for 1 unit, 30 pt labels
        assert_eq!(nice_step(1.0, 60.0, 30.0), 0.5);
    }

    /// The colour as seen with protanopia or deuteranopia (Machado et al. 2009, severity 1,
    /// applied to sRGB values: a screening approximation).
    fn seen(c: egui::Color32, m: [[f32; 3]; 3]) -> [f32; 3] {
        let v = [f32::from(c.r()), f32::from(c.g()), f32::from(c.b())];
        m.map(|row| row[0] * v[0] + row[1] * v[1] + row[2] * v[2])
    }

    #[test]
    fn configuration_colours_stay_distinct_under_red_green_colour_blindness() {
        const PROTAN: [[f32; 3]; 3] = [
            [0.152, 1.053, -0.205],
            [0.115, 0.786, 0.099],
            [-0.004, -0.048, 1.052],
        ];
        const DEUTAN: [[f32; 3]; 3] = [
            [0.367, 0.861, -0.228],
            [0.280, 0.673, 0.047],
            [-0.012, 0.043, 0.969],
        ];
        let all = BladeConfig::ALL.map(config_colour);
        for m in [PROTAN, DEUTAN] {
            for (i, a) in all.iter().enumerate() {
                for b in &all[i + 1..] {
                    let (x, y) = (seen(*a, m), seen(*b, m));
                    let d = x
                        .iter()
                        .zip(&y)
                        .map(|(p, q)| (p - q).powi(2))
                        .sum::<f32>()
                        .sqrt();
                    assert!(d > 40.0, "{a:?} and {b:?} are {d:.0} apart as seen");
                }
            }
        }
    }
}
