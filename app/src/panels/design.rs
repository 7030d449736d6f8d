//! Controller design: weights, live redesign.

use super::{Panel, PanelContext};

/// Design panel.
#[derive(Debug, Default)]
pub struct DesignPanel;

impl Panel for DesignPanel {
    fn name(&self) -> &'static str {
        "Controller design"
    }

    fn help(&self) -> &'static str {
        "Weights of the mixed H2/Hinf designs (thesis 4.4-4.14), chosen from the multiplicative \
         uncertainty Delta_m between the full and the 2-mode model (4.7). Riccati Hinf and LQG \
         redesign live in milliseconds; the LMI-based mixed design takes seconds natively and \
         is shipped precomputed on the web."
    }

    fn ui(&mut self, ui: &mut egui::Ui, _cx: &mut PanelContext<'_>) {
        ui.colored_label(
            ui.visuals().warn_fg_color,
            "Not available yet: controller synthesis (sim_core::control::synthesis) is not \
             wired into the app in this version.",
        );
    }
}
