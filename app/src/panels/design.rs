//! Controller design: where the design comes from, its norms, the weights (editable), a live
//! redesign, and your own controller (pasted or dropped as a file).

use std::sync::{Arc, Mutex};

use sim_core::synthesis::spec::{
    COVER_MARGIN_RANGE, EPSILON_RANGE, LQG_POSITIVE_RANGE, LQG_WEIGHT_RANGE, WEIGHT_DAMPING_RANGE,
    WEIGHT_GAIN_RANGE, WEIGHT_OMEGA_RANGE_RAD_S, WEIGHT_SIGMA_RANGE,
};
use sim_core::synthesis::{
    CustomSystem, DEFAULT_LQG, DesignMethod, LqgSpec, WeightFilter, WeightSpec, modal_weight,
    weights::DEFAULT_COVER_MARGIN,
};

use super::{Panel, PanelContext};
use crate::settings::Preset;

/// Labels of the panel's controls (the UI tests find them by these).
pub mod labels {
    /// Redesign button.
    pub const REDESIGN: &str = "Redesign with these weights";
    /// Back to the default weights.
    pub const DEFAULTS: &str = "Default weights";
    /// Stops a running design; the weights and the controller stay as before it.
    pub const CANCEL: &str = "Cancel the design";
    /// LQG input weight R.
    pub const LQG_R: &str = "LQG R (input weight)";
    /// Gain of W1.
    pub const W1_GAIN: &str = "W1 gain";
    /// The text box of your own controller.
    pub const CUSTOM_TEXT: &str = "Your controller (SYS.json or transfer function)";
    /// Runs the controller of the text box.
    pub const RUN_CUSTOM: &str = "Run this controller";
    /// Fills the text box with the running controller (discrete, as it runs).
    pub const FROM_RUNNING: &str = "Start from the running controller";
}

/// Design panel: keeps the weights being edited until "redesign".
#[derive(Debug, Default)]
pub struct DesignPanel {
    weights: Option<WeightSpec>,
    lqg: Option<LqgSpec>,
    /// Controller generation the edit buffers were loaded at.
    loaded_at: Option<u64>,
    /// The settings' weights before the last redesign (what a cancel restores).
    before_redesign: Option<(Option<WeightSpec>, Option<LqgSpec>)>,
    /// The text of your own controller being edited (`None`: not loaded yet).
    custom_text: Option<String>,
    /// Why the last "run this controller" was refused.
    custom_error: Option<String>,
    /// The text of a dropped file, once read.
    dropped: Arc<Mutex<Option<String>>>,
}

/// Reads a dropped file's text into `into`: at once natively, when the browser has read it on
/// the web (its file API is asynchronous).
fn read_dropped(f: egui::DroppedFileHandle, into: Arc<Mutex<Option<String>>>) {
    let name = f.path().display().to_string();
    let text = move |r: Result<Vec<u8>, String>| match r {
        Ok(bytes) => String::from_utf8_lossy(&bytes).into_owned(),
        Err(e) => format!("could not read {name}: {e}"),
    };
    #[cfg(not(target_arch = "wasm32"))]
    if let Ok(mut slot) = into.lock() {
        *slot = Some(text(f.bytes()));
    }
    #[cfg(target_arch = "wasm32")]
    wasm_bindgen_futures::spawn_local(async move {
        let t = text(f.bytes_async().await);
        if let Ok(mut slot) = into.lock() {
            *slot = Some(t);
        }
    });
}

impl DesignPanel {
    /// Your own controller: a pasted SYS.json or transfer function, checked on this blade's
    /// plant before it replaces the running controller (a refused one changes nothing).
    fn custom_ui(&mut self, ui: &mut egui::Ui, cx: &mut PanelContext<'_>) {
        ui.strong("Your own controller");
        ui.small(
            "u = K y: input the sensor displacement [m], output the command (coil current \
             about the bias [A], or PZT voltage [V]), positive feedback. A SYS.json {\"a\", \
             \"b\", \"c\", \"d\", \"dt\"} (continuous with dt null, or discrete at the \
             control rate), a transfer function {\"num\": [..], \"den\": [..], \"dt\": \
             null}, or the same as MATLAB or python-control write it, tf([-1.8e5 0], [1 264 \
             35530]) or tf([-1.8e5, 0], [1, 264, 35530]), as `bladesim simulate --controller` \
             reads; `bladesim design --json` gives \
             the plant (`plant`) and the thesis's designs in this form.",
        );
        let mut sandbox = cx.settings.sandbox;
        if ui
            .checkbox(
                &mut sandbox,
                "Sandbox: run my controller even if the checks refuse it",
            )
            .on_hover_text(
                "See what the checks prevent: the vibration growing, the blade reaching the \
                 magnet, the driver at its limit. Leaving the sandbox brings back the last \
                 controller that passed.",
            )
            .changed()
        {
            *cx.patch = Some(serde_json::json!({ "sandbox": sandbox }));
        }
        // A dropped .json file (the window natively, the page's canvas on the web) fills the box.
        if let Some(dropped) = ui.ctx().input(|i| i.raw.dropped_files.first().cloned()) {
            read_dropped(dropped, self.dropped.clone());
        }
        if let Some(t) = self.dropped.lock().ok().and_then(|mut d| d.take()) {
            self.custom_text = Some(t);
        }
        let text = self.custom_text.get_or_insert_with(|| {
            cx.settings
                .custom_controller
                .as_ref()
                .and_then(|c| serde_json::to_string_pretty(c).ok())
                .unwrap_or_default()
        });
        ui.small("Paste it below, or drop a .json file on the window.");
        let l = ui.label(labels::CUSTOM_TEXT);
        ui.add(
            egui::TextEdit::multiline(text)
                .font(egui::TextStyle::Monospace)
                // Tab leaves the box (keyboard reach), it does not insert a tab.
                .lock_focus(false)
                .desired_rows(4)
                .desired_width(f32::INFINITY)
                .hint_text(
                    "tf([-1.8e5 0], [1 264 35530])  (MATLAB, python-control with commas, or \
                     the JSON {\"num\", \"den\", \"dt\"} / SYS.json)",
                ),
        )
        .labelled_by(l.id);
        ui.horizontal_wrapped(|ui| {
            if ui.button(labels::RUN_CUSTOM).clicked() {
                let next = CustomSystem::from_text(text).and_then(|sys| {
                    let mut next = cx.settings.clone();
                    next.controller = DesignMethod::Custom;
                    next.custom_controller = Some(sys);
                    next.preset = Preset::Custom;
                    next.validate()?;
                    crate::engine::admit(&next)?;
                    Ok(next)
                });
                match next {
                    Ok(next) => {
                        *cx.settings = next;
                        cx.switch_controller();
                        self.custom_error = None;
                    }
                    Err(e) => self.custom_error = Some(e),
                }
            }
            if let Some(d) = cx.model.main_design()
                && ui.button(labels::FROM_RUNNING).clicked()
            {
                *text = serde_json::to_string_pretty(&d.discrete.to_json()).unwrap_or_default();
            }
        });
        if let Some(e) = &self.custom_error {
            ui.colored_label(
                ui.visuals().warn_fg_color,
                format!("Not run (the blade keeps its controller): {e}"),
            );
        } else if cx.settings.controller == DesignMethod::Custom
            && let Some(d) = cx.model.main_design()
        {
            ui.label(format!(
                "Running your controller on the blade: {}",
                crate::control::reductions(d)
            ));
        }
    }
}

fn number(ui: &mut egui::Ui, label: &str, v: &mut f64, (min, max): (f64, f64)) -> bool {
    let l = ui.label(label);
    let speed = (v.abs() * 0.01).max(1e-6);
    let r = ui
        .add(
            egui::DragValue::new(v)
                .speed(speed)
                .range(min..=max)
                .max_decimals(6),
        )
        .labelled_by(l.id);
    ui.end_row();
    r.changed()
}

fn filter_ui(ui: &mut egui::Ui, name: &str, f: &mut WeightFilter, w_last: f64, w_next: f64) {
    ui.strong(name);
    let modal = matches!(f, WeightFilter::Modal { .. });
    egui::ComboBox::from_id_salt(("weight_kind", name))
        .selected_text(if modal {
            "modal (2nd order)"
        } else {
            "low-pass"
        })
        .show_ui(ui, |ui| {
            if ui.selectable_label(modal, "modal (2nd order)").clicked() && !modal {
                *f = modal_weight(0.5, w_last, w_next);
            }
            if ui.selectable_label(!modal, "low-pass").clicked() && modal {
                *f = WeightFilter::LowPass {
                    gain: 2.0,
                    sigma: 1.3 * w_last,
                    omega_rad_s: 1.3 * w_last,
                };
            }
        });
    ui.end_row();
    match f {
        WeightFilter::Modal {
            gain,
            zeta_num,
            zeta_den,
            omega_num_rad_s,
            omega_den_rad_s,
            rolloff_rad_s,
            cover_margin,
        } => {
            number(ui, &format!("{name} gain"), gain, WEIGHT_GAIN_RANGE);
            number(
                ui,
                &format!("{name} zeta num"),
                zeta_num,
                WEIGHT_DAMPING_RANGE,
            );
            number(
                ui,
                &format!("{name} zeta den"),
                zeta_den,
                WEIGHT_DAMPING_RANGE,
            );
            let wn = omega_num_rad_s.get_or_insert(w_last);
            number(
                ui,
                &format!("{name} omega num [rad/s]"),
                wn,
                WEIGHT_OMEGA_RANGE_RAD_S,
            );
            let wd = omega_den_rad_s.get_or_insert(w_next);
            number(
                ui,
                &format!("{name} omega den [rad/s]"),
                wd,
                WEIGHT_OMEGA_RANGE_RAD_S,
            );
            let mut on = rolloff_rad_s.is_some();
            ui.checkbox(&mut on, format!("{name} roll-off"));
            ui.end_row();
            match (on, rolloff_rad_s.as_mut()) {
                (true, Some(r)) => {
                    number(
                        ui,
                        &format!("{name} roll-off [rad/s]"),
                        r,
                        WEIGHT_OMEGA_RANGE_RAD_S,
                    );
                }
                (true, None) => *rolloff_rad_s = Some(w_next),
                (false, _) => *rolloff_rad_s = None,
            }
            // The (4.8) peaks at the neglected modes (synthesis::weights::cover_peaks).
            let mut cover = cover_margin.is_some();
            ui.checkbox(&mut cover, format!("{name} covers Delta_m (4.8)"))
                .on_hover_text(
                    "A peak at every neglected mode above the design band, as high as the \
                     margin times |Delta_m| there",
                );
            ui.end_row();
            match (cover, cover_margin.as_mut()) {
                (true, Some(m)) => {
                    number(ui, &format!("{name} cover margin"), m, COVER_MARGIN_RANGE);
                }
                (true, None) => *cover_margin = Some(DEFAULT_COVER_MARGIN),
                (false, _) => *cover_margin = None,
            }
        }
        WeightFilter::LowPass {
            gain,
            sigma,
            omega_rad_s,
        } => {
            number(ui, &format!("{name} gain"), gain, WEIGHT_GAIN_RANGE);
            number(ui, &format!("{name} sigma"), sigma, WEIGHT_SIGMA_RANGE);
            number(
                ui,
                &format!("{name} omega [rad/s]"),
                omega_rad_s,
                WEIGHT_OMEGA_RANGE_RAD_S,
            );
        }
    }
}

impl Panel for DesignPanel {
    fn name(&self) -> &'static str {
        "Controller design"
    }

    fn help(&self) -> &'static str {
        "Weights of the mixed H2/Hinf designs (thesis 4.4-4.14; W1 bounds the multiplicative \
         uncertainty Delta_m between the full and the 2-mode model, 4.7, shown in the Bode \
         panel) and of the switching LQG (5.15, 5.19). The thesis gives no weight values: the \
         defaults are assumed and place the modal weights at the last controlled and first \
         neglected modes. Riccati Hinf and LQG redesign live in milliseconds; the LMI-based \
         mixed design takes seconds (natively on a worker thread, in the page in its design \
         worker, with a cancel button); the default weights use the shipped precomputed design. Thesis Table 5.1 (MR patch, Design 1): about 40 dB less \
         at mode 1."
    }

    fn ui(&mut self, ui: &mut egui::Ui, cx: &mut PanelContext<'_>) {
        let method = cx.settings.controller;
        match method {
            DesignMethod::Mixed | DesignMethod::Hinf | DesignMethod::Lqg => {}
            DesignMethod::Custom => {
                super::controls::design_status_ui(ui, cx.model);
                ui.separator();
                self.custom_ui(ui, cx);
                return;
            }
            DesignMethod::Off | DesignMethod::VelocityFeedback => {
                ui.label(
                    "Choose a thesis controller (H2/Hinf Design 1-3, Hinf, switching LQG) to \
                     see and edit its design.",
                );
                ui.separator();
                self.custom_ui(ui, cx);
                return;
            }
        }
        super::controls::design_status_ui(ui, cx.model);
        if cx.model.design_pending() && ui.button(labels::CANCEL).clicked() {
            if let Some((w, l)) = self.before_redesign.take() {
                cx.settings.weights = w;
                cx.settings.lqg_weights = l;
            }
            cx.model.cancel_designs();
        }

        // Load the edit buffers from the running design (or the defaults) when it changes.
        let generation = cx.model.controller_generation;
        let info = cx.model.main_design().cloned();
        if self.loaded_at != Some(generation) {
            self.loaded_at = Some(generation);
            self.weights = info
                .as_ref()
                .and_then(|i| i.weights)
                .or(cx.settings.weights);
            self.lqg = info
                .as_ref()
                .and_then(|i| i.lqg)
                .or(cx.settings.lqg_weights)
                .or(Some(DEFAULT_LQG));
        }
        let (w_last, w_next) = info
            .as_ref()
            .and_then(|i| i.weight_frequencies)
            .map_or((f64::NAN, f64::NAN), |f| (f.last_rad_s, f.next_rad_s));

        egui::Grid::new("design_weights")
            .num_columns(2)
            .striped(true)
            .show(ui, |ui| {
                if method == DesignMethod::Lqg {
                    let l = self.lqg.get_or_insert(DEFAULT_LQG);
                    number(ui, "LQG Q output", &mut l.q_output, LQG_WEIGHT_RANGE);
                    number(ui, "LQG Q velocity", &mut l.q_velocity, LQG_WEIGHT_RANGE);
                    number(ui, labels::LQG_R, &mut l.r, LQG_POSITIVE_RANGE);
                    number(
                        ui,
                        "LQG process noise W",
                        &mut l.process_noise,
                        LQG_WEIGHT_RANGE,
                    );
                    number(
                        ui,
                        "LQG measurement noise V",
                        &mut l.measurement_noise,
                        LQG_POSITIVE_RANGE,
                    );
                } else if let Some(w) = self.weights.as_mut() {
                    number(
                        ui,
                        "epsilon (noise scaling, 4.4)",
                        &mut w.epsilon,
                        EPSILON_RANGE,
                    );
                    filter_ui(ui, "W1", &mut w.w1, w_last, w_next);
                    filter_ui(ui, "W2", &mut w.w2, w_last, w_next);
                    filter_ui(ui, "We", &mut w.we, w_last, w_next);
                } else {
                    ui.label("weights appear once the design is done");
                    ui.end_row();
                }
            });
        if w_last.is_finite() && method != DesignMethod::Lqg {
            ui.small(format!(
                "Modal weights default to the last controlled mode ({:.1} Hz) and the first \
                 neglected mode ({:.1} Hz).",
                w_last / std::f64::consts::TAU,
                w_next / std::f64::consts::TAU
            ));
        }
        ui.horizontal_wrapped(|ui| {
            if ui
                .add_enabled(
                    !cx.model.design_pending(),
                    egui::Button::new(labels::REDESIGN),
                )
                .clicked()
            {
                self.before_redesign = Some((cx.settings.weights, cx.settings.lqg_weights));
                if method == DesignMethod::Lqg {
                    cx.settings.lqg_weights = self.lqg;
                } else {
                    cx.settings.weights = self.weights;
                }
                cx.settings.preset = Preset::Custom;
                cx.switch_controller();
            }
            let edited = cx.settings.weights.is_some() || cx.settings.lqg_weights.is_some();
            if ui
                .add_enabled(edited, egui::Button::new(labels::DEFAULTS))
                .clicked()
            {
                cx.settings.weights = None;
                cx.settings.lqg_weights = None;
                cx.switch_controller();
            }
        });
        if cx.settings.weights.is_some() || cx.settings.lqg_weights.is_some() {
            ui.small(
                "Edited weights are in use for every run (they are part of the share link and \
                 are kept across reloads; changing the weighting design drops them).",
            );
        }
        ui.separator();
        self.custom_ui(ui, cx);
    }
}
