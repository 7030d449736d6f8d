//! Controls: blade, controller, load, schedule, simulation speed, presets.

use super::{Panel, PanelContext};
use crate::settings::{BladeConfig, BladeLabels, DesignMethod, MethodLabels, Preset, Schedule};

/// Labels of the controls (used by the UI tests to find them).
pub mod labels {
    /// Air-speed slider.
    pub const AIR_SPEED: &str = "Air speed [m/s]";
    /// Angle-of-attack slider.
    pub const AOA: &str = "Angle of attack [deg]";
    /// Added-mass slider.
    pub const ADDED_MASS: &str = "Added mass [% of blade]";
    /// Bias-current slider.
    pub const BIAS: &str = "Bias current i0 [A]";
    /// Sensor position slider.
    pub const SENSOR: &str = "Sensor position [m]";
    /// Equivalent-beam model radio.
    pub const BEAM_MODEL: &str = "Equivalent beam (2.1)";
    /// Lumped-model radio.
    pub const LUMPED_MODEL: &str = "Lumped model (2.2)";
    /// Lumped elements slider.
    pub const ELEMENTS: &str = "Elements";
    /// Simulation-speed slider.
    pub const SPEED: &str = "Simulation speed [x]";
    /// Exaggeration slider.
    pub const EXAGGERATION: &str = "Exaggeration [x]";
    /// Pause / run toggle.
    pub const PAUSE: &str = "Pause";
    /// Run (when paused).
    pub const RUN: &str = "Run";
    /// Single step.
    pub const STEP: &str = "Step";
    /// Reset.
    pub const RESET: &str = "Reset";
    /// Sound checkbox.
    pub const SOUND: &str = "Sound (tip motion)";
}

/// The controls panel (shown in the side panel, or on top on narrow screens).
#[derive(Debug, Default)]
pub struct ControlsPanel;

impl Panel for ControlsPanel {
    fn name(&self) -> &'static str {
        "Controls"
    }

    fn help(&self) -> &'static str {
        "Choose the blade and actuator, the controller and the air jet. The thesis ran the \
         air jet at 10 and 15 m/s with the blade at 17.2 deg (above stall at about 14 deg) \
         and tested robustness with 12 % added mass (6 % for switching LQG). Shortcuts: \
         space pause, S single step, R reset."
    }

    fn ui(&mut self, ui: &mut egui::Ui, cx: &mut PanelContext<'_>) {
        let s = &mut *cx.settings;
        let before = s.clone();

        ui.horizontal_wrapped(|ui| {
            let label = if s.paused { labels::RUN } else { labels::PAUSE };
            if ui.button(label).on_hover_text("space").clicked() {
                s.paused = !s.paused;
            }
            if ui
                .button(labels::STEP)
                .on_hover_text("S (pauses)")
                .clicked()
            {
                s.paused = true;
                cx.step = true;
            }
            if ui.button(labels::RESET).on_hover_text("R").clicked() {
                cx.rebuild = true;
            }
        });

        let preset_label = ui.label("Preset (thesis experiment)");
        egui::ComboBox::from_id_salt("preset")
            .selected_text(s.preset.label())
            .show_ui(ui, |ui| {
                for p in Preset::ALL {
                    if ui.selectable_label(s.preset == p, p.label()).clicked()
                        && p != Preset::Custom
                    {
                        s.apply_preset(p);
                    }
                }
            })
            .response
            .labelled_by(preset_label.id);

        ui.separator();
        ui.strong("Blade");
        ui.horizontal_wrapped(|ui| {
            for b in BladeConfig::ALL {
                ui.radio_value(&mut s.blade, b, b.label());
            }
        });
        ui.horizontal_wrapped(|ui| {
            use sim_core::scenario::StructuralModel;
            ui.radio_value(
                &mut s.blade_model,
                StructuralModel::Beam,
                labels::BEAM_MODEL,
            )
            .on_hover_text("The modal beam of section 2.1 (every mode below 1 kHz).");
            ui.radio_value(
                &mut s.blade_model,
                StructuralModel::Lumped,
                labels::LUMPED_MODEL,
            )
            .on_hover_text(
                "N rigid elements with bending springs (section 2.2): the engine and the \
                     design plant use its modes; a controller made on the beam is checked on it \
                     and redesigned when it does not pass.",
            );
        });
        if s.blade_model == sim_core::scenario::StructuralModel::Lumped {
            ui.add(egui::Slider::new(&mut s.lumped_elements, 2..=50).text(labels::ELEMENTS));
        }
        ui.strong("Controller");
        ui.horizontal_wrapped(|ui| {
            for (c, design) in crate::settings::CONTROLLER_UI {
                let selected = s.controller == c && design.is_none_or(|d| d == s.design);
                let label = c.label_with_design(design.unwrap_or(s.design));
                let r = ui.radio(selected, label);
                if r.clicked() && c == DesignMethod::Custom && s.custom_controller.is_none() {
                    // Nothing to run yet: the controller stays; the design panel takes one.
                    *cx.message = Some(
                        "Paste your controller in the Controller design panel first".to_owned(),
                    );
                } else if r.clicked() && c == DesignMethod::Custom {
                    let mut next = s.clone();
                    next.controller = c;
                    match crate::engine::admit(&next) {
                        Ok(()) => s.controller = c,
                        Err(e) => *cx.message = Some(format!("Your controller does not run: {e}")),
                    }
                } else if r.clicked() {
                    s.controller = c;
                    if let Some(d) = design {
                        s.design = d;
                    }
                }
            }
        });
        if s.controller == DesignMethod::Hinf {
            ui.horizontal(|ui| {
                ui.label("Weights of");
                for d in 1..=3u8 {
                    ui.radio_value(&mut s.design, d, format!("Design {d}"));
                }
            });
        }
        if s.blade == BladeConfig::Hollow && s.controller != DesignMethod::Off {
            ui.small("The hollow blade has no actuator: the controller has nothing to drive.");
        }
        design_status_ui(ui, cx.model);

        ui.separator();
        ui.strong("Load");
        ui.add(egui::Slider::new(&mut s.air_speed_m_s, 0.0..=20.0).text(labels::AIR_SPEED));
        ui.add(egui::Slider::new(&mut s.aoa_deg, 0.0..=30.0).text(labels::AOA));
        ui.add(egui::Slider::new(&mut s.added_mass_pct, 0.0..=30.0).text(labels::ADDED_MASS));
        if matches!(s.blade, BladeConfig::MrFilled | BladeConfig::MrPatch) {
            // The slider stops below the critical current: above it no run can start.
            let critical = cx
                .model
                .runs
                .first()
                .filter(|r| r.blade == s.blade)
                .and_then(|r| r.engine.critical_bias_current_a());
            let top = critical.map_or(17.0, |c| ((c * 100.0).floor() / 100.0).min(17.0));
            let r = ui.add(egui::Slider::new(&mut s.bias_current_a, 0.0..=top).text(labels::BIAS));
            if let Some(c) = critical {
                r.on_hover_text(format!(
                    "above the critical bias current {c:.2} A the magnet pulls the blade onto it"
                ));
            }
        }
        ui.add(
            egui::Slider::new(&mut s.sensor_position_m, 0.1..=0.8)
                .step_by(0.01)
                .text(labels::SENSOR),
        )
        .on_hover_text(
            "Where the displacement sensor sits (the thesis gives none; 0.7 m is near the \
                 node of mode 3). The controller is designed again for the new position.",
        );

        ui.separator();
        ui.strong("Schedule");
        ui.horizontal(|ui| {
            ui.radio_value(&mut s.schedule, Schedule::Continuous, "Continuous");
            ui.radio_value(&mut s.schedule, Schedule::Repeated, "Repeated");
        });
        if s.schedule == Schedule::Repeated {
            ui.add(egui::Slider::new(&mut s.repeat_period_s, 0.5..=30.0).text("Period [s]"));
        }

        ui.separator();
        ui.strong("Simulation");
        ui.add(
            egui::Slider::new(&mut s.sim_speed, 0.01..=10.0)
                .logarithmic(true)
                .text(labels::SPEED),
        );
        ui.horizontal(|ui| {
            // While "auto" is on the slider shows the factor the view draws; moving it
            // overrides the automatic factor.
            let mut shown = match (s.auto_exaggeration, cx.model.drawn_exaggeration) {
                (true, Some(e)) => e.round().clamp(1.0, 500.0),
                _ => s.exaggeration,
            };
            let moved = ui
                .add(
                    egui::Slider::new(&mut shown, 1.0..=500.0)
                        .logarithmic(true)
                        .text(labels::EXAGGERATION),
                )
                .changed();
            if moved {
                s.exaggeration = shown;
                s.auto_exaggeration = false;
            }
            ui.checkbox(&mut s.auto_exaggeration, "auto");
        });
        ui.horizontal(|ui| {
            let l = ui.label("Seed");
            ui.add(egui::DragValue::new(&mut s.seed)).labelled_by(l.id);
        });
        ui.checkbox(&mut s.debug_overlay, "Debug overlay (frame time)");
        ui.checkbox(&mut s.sound, labels::SOUND).on_hover_text(
            "a tone: loudness follows the tip motion relative to the uncontrolled run, pitch \
             follows the displacement",
        );
        if s.sound && !crate::sound::AVAILABLE {
            ui.small("Sound plays in the web app only (the native app has no audio output).");
        }

        // Changes that only affect the view or the stepping do not rebuild the runs; a new
        // controller is switched in the running simulation.
        *s = std::mem::take(s).weights_for_design(&before);
        if before.changes_the_run(s) && s.preset == before.preset {
            s.preset = Preset::Custom;
        }
        cx.model.apply(&before, cx.settings);
    }
}

/// Shows where the main run's controller comes from (shipped / live, norms), a running
/// design, or a failed design (in the error colour: that run is without control).
pub fn design_status_ui(ui: &mut egui::Ui, model: &crate::model::Model) {
    use crate::model::ControllerState as S;
    for run in &model.runs {
        let who = run.blade.label();
        match &run.controller {
            S::None => {}
            S::Design(m) => {
                ui.label(format!("{who}: {}", crate::control::title(m)));
                let reductions = crate::control::reductions(m);
                if !reductions.is_empty() {
                    ui.label(reductions);
                }
                // Solver data and file paths are for the curious, not the class.
                egui::CollapsingHeader::new("details")
                    .id_salt(("design details", who))
                    .show(ui, |ui| {
                        ui.small(crate::control::source(m));
                        ui.small(crate::control::norms(m));
                        if let Some(n) = &m.note {
                            ui.small(n);
                        }
                    });
            }
            S::Pending { what, since, .. } => {
                // Wrapped: a long line would widen the side panel for good.
                ui.horizontal_wrapped(|ui| {
                    ui.spinner();
                    ui.colored_label(
                        ui.visuals().warn_fg_color,
                        format!(
                            "designing {what} (mixed H2/Hinf LMI, takes seconds) ... {:.0} s{}; \
                             the previous controller runs meanwhile",
                            since.elapsed().as_secs_f64(),
                            crate::control::progress_iterations()
                                .map(|n| format!(", {n} solver iterations"))
                                .unwrap_or_default()
                        ),
                    );
                });
            }
            S::Failed(e) => {
                ui.colored_label(
                    ui.visuals().error_fg_color,
                    format!("{who}: {e}. This run is WITHOUT control."),
                );
            }
            S::Sandbox(why) => {
                ui.colored_label(
                    ui.visuals().error_fg_color,
                    format!(
                        "{who}: SANDBOX. Your controller runs although the checks refuse it: \
                         {why}. Watch the verdict above the plots; leave the sandbox to get the \
                         last controller that passed back."
                    ),
                );
            }
        }
    }
}
