//! What the frame drew, for `state()`: each plot's ranges and each panel's place and errors,
//! so a test checks what a student sees rather than the model behind it.
//!
//! Plots and error lines are recorded in egui's per-context temporary data while the panels
//! draw; the frame takes them once per frame ([`take_plots`], [`take_errors`]).

use serde::{Deserialize, Serialize};

/// One plot as drawn this frame (`state().plots`).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct PlotReport {
    /// The plot's id (`bode_mag`, `tip_controlled`, ...).
    pub id: String,
    /// Its rectangle on the page `[left, top, right, bottom]` in points.
    pub rect: [f32; 4],
    /// The x range drawn, `[min, max]` in the plot's units.
    pub x_range: [f64; 2],
    /// The y range drawn.
    pub y_range: [f64; 2],
    /// The x range of the plotted data (`null` where the panel does not report it).
    pub data_x_range: Option<[f64; 2]>,
    /// The y range of the plotted data.
    pub data_y_range: Option<[f64; 2]>,
}

/// One panel of the page this frame (`state().panels`).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct PanelReport {
    /// The panel's title (its id, as lessons name it).
    pub id: String,
    /// Whether its body is open.
    pub open: bool,
    /// Its rectangle on the page `[left, top, right, bottom]` in points (`null`: not laid out,
    /// scrolled far away).
    pub rect: Option<[f32; 4]>,
    /// Whether its title bar and the first part of its body lie inside the visible page.
    pub on_screen: bool,
    /// Error lines the panel drew this frame (empty: none).
    pub errors: Vec<String>,
}

fn plots_id() -> egui::Id {
    egui::Id::unique("bladesim-report-plots")
}

fn errors_id() -> egui::Id {
    egui::Id::unique("bladesim-report-errors")
}

/// The `[min, max]` of finite values (`None` when there are none).
pub fn range_of(values: impl IntoIterator<Item = f64>) -> Option<[f64; 2]> {
    values
        .into_iter()
        .filter(|v| v.is_finite())
        .fold(None, |r, v| match r {
            None => Some([v, v]),
            Some([lo, hi]) => Some([lo.min(v), hi.max(v)]),
        })
}

/// Records a plot drawn this frame with the bounds it drew (and its data's ranges if known).
pub fn record_plot<R>(
    ui: &egui::Ui,
    id: &str,
    response: &egui_plot::PlotResponse<R>,
    data: Option<([f64; 2], [f64; 2])>,
) {
    let b = response.transform.bounds();
    let r = response.response.rect;
    let report = PlotReport {
        id: id.to_owned(),
        rect: [r.left(), r.top(), r.right(), r.bottom()],
        x_range: [b.min()[0], b.max()[0]],
        y_range: [b.min()[1], b.max()[1]],
        data_x_range: data.map(|d| d.0),
        data_y_range: data.map(|d| d.1),
    };
    ui.ctx().data_mut(|d| {
        d.get_temp_mut_or_default::<Vec<PlotReport>>(plots_id())
            .push(report);
    });
}

/// Draws an error line in the error colour and records it for the panel being drawn.
pub fn error_label(ui: &mut egui::Ui, text: impl Into<String>) -> egui::Response {
    let text = text.into();
    ui.ctx().data_mut(|d| {
        d.get_temp_mut_or_default::<Vec<String>>(errors_id())
            .push(text.clone());
    });
    ui.colored_label(ui.visuals().error_fg_color, text)
}

/// How much of a panel's body must be in view for it to count as on screen, points (less when
/// the body is smaller).
const BODY_IN_VIEW_PT: f32 = 40.0;

/// The report of one panel: on screen when its title bar lies inside `visible` and, if open,
/// the first [`BODY_IN_VIEW_PT`] of its body too.
pub fn panel_report(
    id: &str,
    open: bool,
    header: egui::Rect,
    body: Option<egui::Rect>,
    visible: egui::Rect,
    errors: Vec<String>,
) -> PanelReport {
    let rect = body.map_or(header, |b| header.union(b));
    let header_in = visible.contains_rect(header);
    let body_in = match body.filter(|_| open) {
        None => true,
        Some(b) => {
            let need = b.height().min(BODY_IN_VIEW_PT);
            let shown = (visible.bottom().min(b.bottom()) - visible.top().max(b.top())).max(0.0);
            shown + 0.5 >= need
        }
    };
    PanelReport {
        id: id.to_owned(),
        open,
        rect: Some([rect.left(), rect.top(), rect.right(), rect.bottom()]),
        on_screen: header_in && body_in,
        errors,
    }
}

/// The plots recorded since the last call (the frame's).
pub fn take_plots(ctx: &egui::Context) -> Vec<PlotReport> {
    ctx.data_mut(|d| std::mem::take(d.get_temp_mut_or_default::<Vec<PlotReport>>(plots_id())))
}

/// The error lines recorded since the last call.
pub fn take_errors(ctx: &egui::Context) -> Vec<String> {
    ctx.data_mut(|d| std::mem::take(d.get_temp_mut_or_default::<Vec<String>>(errors_id())))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn range_skips_non_finite_values() {
        assert_eq!(range_of([2.0, f64::NAN, -1.0, 5.0]), Some([-1.0, 5.0]));
        assert_eq!(range_of([f64::INFINITY]), None);
    }

    #[test]
    fn a_panel_below_the_fold_is_not_on_screen() {
        let visible = egui::Rect::from_min_max(egui::pos2(0.0, 0.0), egui::pos2(800.0, 600.0));
        let header =
            |y: f32| egui::Rect::from_min_max(egui::pos2(0.0, y), egui::pos2(800.0, y + 20.0));
        let body = |y: f32| {
            egui::Rect::from_min_max(egui::pos2(0.0, y + 20.0), egui::pos2(800.0, y + 420.0))
        };
        let at = |y: f32, open: bool| {
            panel_report(
                "p",
                open,
                header(y),
                open.then(|| body(y)),
                visible,
                Vec::new(),
            )
            .on_screen
        };
        assert!(at(100.0, true));
        assert!(at(540.0, true), "header and 40 pt of body in view");
        assert!(!at(570.0, true), "only 10 pt of body in view");
        assert!(at(540.0, false), "a closed panel needs only its title bar");
        assert!(!at(700.0, false));
        assert!(!at(-10.0, true));
    }

    #[test]
    fn errors_are_taken_once() {
        let ctx = egui::Context::default();
        let mut out = ctx.run_ui(egui::RawInput::default(), |ui| {
            error_label(ui, "the design failed");
        });
        out.textures_delta.clear();
        assert_eq!(take_errors(&ctx), vec!["the design failed".to_owned()]);
        assert!(take_errors(&ctx).is_empty());
    }
}
