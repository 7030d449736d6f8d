//! Bode magnitude and phase, open vs closed loop, on a log-frequency axis.

use egui_plot::{GridMark, Line, PlotPoints, VLine};

use sim_core::scenario::design::open_loop_response;
use sim_core::synthesis::{DeltaMCheck, DeltaMCover, LoopResponse, log_frequencies_hz};

use super::{Panel, PanelContext};
use crate::model::{ControllerState, Model};
use crate::settings::Settings;

/// Points of the Bode grid (1 Hz to 1 kHz, log spaced).
pub const BODE_POINTS: usize = 400;

/// The Bode panel's data: sim-core's frequency responses of the main run's loop and what the
/// closed loop is made with.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct BodeData {
    /// Open and closed loop, Delta_m, |W1| (`sim_core::synthesis::loop_response`).
    pub response: LoopResponse,
    /// What the closed loop is made with.
    pub controller_source: String,
    /// Where the controller comes from (file, solve time): shown on hover only.
    pub source_details: String,
    /// (4.8) for the design's robust-stability weight (`None`: no weighted design).
    pub cover: Option<DeltaMCheck>,
    /// The small-gain certificate max |Delta_m T| of the running loop (`None`: no design).
    pub small_gain_margin: Option<f64>,
    /// Beside your own controller: the thesis's design of this blade (its label and closed-loop
    /// magnitude in dB on the same grid), when it is made without a long synthesis.
    pub reference: Option<(String, Vec<f64>)>,
}

/// The closed loop of the thesis's H2/Hinf Design 1 on the scenario `sc` (shipped, checked on
/// its plant); `None` when only a long synthesis would make it.
fn thesis_reference(
    sc: &sim_core::scenario::Scenario,
    freqs: &[f64],
) -> Option<(String, Vec<f64>)> {
    use sim_core::scenario::design::{ControllerChoice, design_if_fast};
    let sc = sc.with_controller(&ControllerChoice::of(
        sim_core::synthesis::DesignMethod::Mixed,
        1,
    ));
    let d = design_if_fast(&sc, false).ok()???;
    let r = d.loop_response(freqs).ok()?;
    Some((
        format!("thesis {}", crate::control::title(&d)),
        r.closed_mag_db,
    ))
}

/// Bode panel. Recomputes when the blade, the plant settings or the controller change.
#[derive(Debug, Default)]
pub struct BodePanel {
    cache: Option<(Settings, u64, Result<BodeData, String>)>,
    show_uncertainty: bool,
    png: crate::export::PngExport,
    last_rect: Option<egui::Rect>,
}

/// The Bode data of the main run: with its design (closed loop), else open loop.
pub fn bode_data(settings: &Settings, model: &Model) -> Result<BodeData, String> {
    let run = model
        .runs
        .first()
        .ok_or_else(|| model.error.clone().unwrap_or_else(|| "no run".to_owned()))?;
    let freqs = log_frequencies_hz(1.0, 1000.0, BODE_POINTS);
    let why = match &run.controller {
        ControllerState::Design(d) => {
            return Ok(BodeData {
                response: d.loop_response(&freqs).map_err(|e| e.to_string())?,
                controller_source: crate::control::title(d),
                source_details: crate::control::source(d),
                cover: d.delta_m_cover().ok().flatten(),
                small_gain_margin: d.small_gain_margin().ok(),
                reference: (d.method == sim_core::synthesis::DesignMethod::Custom)
                    .then(|| thesis_reference(&run.scenario, &freqs))
                    .flatten(),
            });
        }
        ControllerState::None => "no controller: open loop only",
        ControllerState::Pending { .. } => "the design is still running: open loop only",
        ControllerState::Failed(_) => "the design failed: open loop only",
        ControllerState::Sandbox(_) => {
            "sandbox: a controller the checks refuse runs; open loop only"
        }
    };
    Ok(BodeData {
        response: open_loop_response(&run.scenario, settings.design, &freqs)
            .map_err(|e| e.to_string())?,
        controller_source: why.to_owned(),
        source_details: String::new(),
        cover: None,
        small_gain_margin: None,
        reference: None,
    })
}

/// One line of (4.8) over a band: the worst ratio `|Delta_m| / |W1|` and where.
fn cover_line(what: &str, c: &DeltaMCover) -> String {
    if !(c.worst_ratio.is_finite() && c.worst_at_hz.is_finite()) {
        return format!("{what}: not available");
    }
    format!(
        "{what} ({:.1} to {:.0} Hz): worst |Delta_m| / |W1| = {:.3} at {:.0} Hz, {}",
        c.band_hz[0],
        c.band_hz[1],
        c.worst_ratio,
        c.worst_at_hz,
        if c.holds {
            "(4.8) holds"
        } else {
            "(4.8) does not hold"
        }
    )
}

/// Labels of the panel's controls.
pub mod labels {
    /// The checkbox that shows Delta_m and W1.
    pub const SHOW_UNCERTAINTY: &str = "Show Delta_m and W1";
}

fn log_points(f: &[f64], y: &[f64]) -> PlotPoints<'static> {
    f.iter()
        .zip(y)
        .filter(|(f, _)| **f > 0.0)
        .map(|(f, y)| [f.log10(), *y])
        .collect()
}

fn log_axis(mark: GridMark, _range: &std::ops::RangeInclusive<f64>) -> String {
    let f = 10f64.powf(mark.value);
    if f >= 1.0 {
        format!("{f:.0}")
    } else {
        format!("{f:.2}")
    }
}

impl Panel for BodePanel {
    fn name(&self) -> &'static str {
        "Bode (frequency response)"
    }

    fn help(&self) -> &'static str {
        "Disturbance force at the tip to tip displacement, without control (open loop) and \
         with the controller (closed loop), on a log-frequency axis; vertical lines mark the \
         modes. Thesis Table 2.1: hollow 9.5 / 59.5 / 167 Hz, MR-filled 7 / 43.25 / 122.75 Hz \
         (measured). Only modes 1 and 2 are in the design model; the controller should leave \
         modes 3 and up alone (no spillover)."
    }

    fn ui(&mut self, ui: &mut egui::Ui, cx: &mut PanelContext<'_>) {
        let generation = cx.model.controller_generation;
        let stale = self.cache.as_ref().is_none_or(|(s, g, _)| {
            *g != generation
                || s.blade != cx.settings.blade
                || s.design != cx.settings.design
                || s.added_mass_pct != cx.settings.added_mass_pct
                || s.bias_current_a != cx.settings.bias_current_a
                || s.sensor_position_m != cx.settings.sensor_position_m
        });
        if stale {
            let data = bode_data(cx.settings, cx.model);
            self.cache = Some((cx.settings.clone(), generation, data));
        }
        let Some((_, _, result)) = &self.cache else {
            return;
        };
        let (data, controller_source, details, cover, reference) = match result {
            Ok(d) => (
                &d.response,
                &d.controller_source,
                &d.source_details,
                &d.cover,
                &d.reference,
            ),
            Err(e) => {
                super::report::error_label(ui, format!("Not available: {e}"));
                return;
            }
        };
        if let Some(m) = self.png.poll() {
            *cx.message = Some(m);
        }
        ui.horizontal_wrapped(|ui| {
            ui.checkbox(&mut self.show_uncertainty, labels::SHOW_UNCERTAINTY);
            if let Some(r) = self.last_rect {
                self.png.button(ui, r, "bladesim-bode.png");
            }
            let label = ui.label(format!("closed loop: {controller_source}"));
            if !details.is_empty() {
                label.on_hover_text(details);
            }
        });
        ui.small(
            "Disturbance force at the tip to the measured displacement (sensor), full-order \
             plant.",
        );
        if self.show_uncertainty
            && let Some(c) = cover
        {
            ui.small(cover_line("design band", &c.design_band));
            ui.small(cover_line("full band", &c.full_band));
        }
        if self.show_uncertainty
            && let Ok(d) = result
            && let Some(m) = d.small_gain_margin
        {
            ui.small(format!(
                "small-gain certificate: max |Delta_m T| = {m:.3} from 0.1 Hz to the highest \
                 mode ({})",
                if m < 1.0 {
                    "below 1: the loop stays stable with the neglected modes"
                } else {
                    "not below 1: no guarantee against the neglected modes"
                }
            ));
        }
        // 180 at most: the legend row above and both plots leave room for a second panel at
        // 1280x720 (the modes lesson shows the Bode and the mode shapes together).
        let h = (ui.available_width() / 4.0).clamp(100.0, 180.0);
        let link = egui::Id::unique("bode_link");
        let modes = data.modes_hz.clone();
        let mark_modes = |p: &mut egui_plot::PlotUi<'_>| {
            for (i, f) in modes.iter().enumerate() {
                p.vline(
                    VLine::new(format!("mode {}", i + 1), f.log10()).color(super::mode_colour(i)),
                );
            }
        };
        let mut keys = vec![("open loop", super::series_colour(0), false)];
        if !data.closed_mag_db.is_empty() {
            keys.push(("closed loop", super::series_colour(1), false));
        }
        if let Some((label, _)) = reference {
            keys.push((label.as_str(), super::series_colour(2), true));
        }
        let mode_names: Vec<String> = (1..=modes.len()).map(|k| format!("mode {k}")).collect();
        for (i, n) in mode_names.iter().enumerate() {
            keys.push((n.as_str(), super::mode_colour(i), false));
        }
        super::legend_above(ui, &keys);
        let mag = super::plot("bode_mag")
            .height(h)
            .x_axis_formatter(log_axis)
            .x_grid_spacer(egui_plot::log_grid_spacer(10))
            .y_axis_label("magnitude [dB]")
            .link_axis(link, [true, false])
            .show(ui, |p| {
                p.line(
                    Line::new("open loop", log_points(&data.freq_hz, &data.open_mag_db))
                        .color(super::series_colour(0)),
                );
                if !data.closed_mag_db.is_empty() {
                    p.line(
                        Line::new(
                            "closed loop",
                            log_points(&data.freq_hz, &data.closed_mag_db),
                        )
                        .color(super::series_colour(1)),
                    );
                }
                if let Some((label, mag)) = reference {
                    p.line(
                        Line::new(label.as_str(), log_points(&data.freq_hz, mag))
                            .color(super::series_colour(2))
                            .style(egui_plot::LineStyle::dashed_loose()),
                    );
                }
                mark_modes(p);
            });
        let x_data = super::report::range_of(data.freq_hz.iter().map(|f| f.log10()));
        // Delta_m and W1 are ratios: their own axis, not the plant's m/N.
        if self.show_uncertainty && !data.delta_m_db.is_empty() {
            super::legend_above(
                ui,
                &[
                    ("|Delta_m| (4.7)", super::series_colour(0), false),
                    ("|W1|", super::series_colour(1), false),
                ],
            );
            let unc = super::plot("bode_uncertainty")
                .height(h)
                .x_axis_formatter(log_axis)
                .x_grid_spacer(egui_plot::log_grid_spacer(10))
                .y_axis_label("ratio [dB]")
                .link_axis(link, [true, false])
                .show(ui, |p| {
                    p.line(
                        Line::new(
                            "|Delta_m| (4.7)",
                            log_points(&data.freq_hz, &data.delta_m_db),
                        )
                        .color(super::series_colour(0)),
                    );
                    if !data.w1_db.is_empty() {
                        p.line(
                            Line::new("|W1|", log_points(&data.freq_hz, &data.w1_db))
                                .color(super::series_colour(1)),
                        );
                    }
                    mark_modes(p);
                });
            let unc_data =
                super::report::range_of(data.delta_m_db.iter().chain(&data.w1_db).copied());
            super::report::record_plot(ui, "bode_uncertainty", &unc, x_data.zip(unc_data));
        }
        let mag_data =
            super::report::range_of(data.open_mag_db.iter().chain(&data.closed_mag_db).copied());
        super::report::record_plot(ui, "bode_mag", &mag, x_data.zip(mag_data));
        let phase = super::plot("bode_phase")
            .height(h)
            .x_axis_formatter(log_axis)
            .x_grid_spacer(egui_plot::log_grid_spacer(10))
            .x_axis_label("frequency [Hz]")
            .y_axis_label("phase [deg]")
            .link_axis(link, [true, false])
            .show(ui, |p| {
                p.line(
                    Line::new("open loop", log_points(&data.freq_hz, &data.open_phase_deg))
                        .color(super::series_colour(0)),
                );
                if !data.closed_phase_deg.is_empty() {
                    p.line(
                        Line::new(
                            "closed loop",
                            log_points(&data.freq_hz, &data.closed_phase_deg),
                        )
                        .color(super::series_colour(1)),
                    );
                }
                mark_modes(p);
            });
        let phase_data = super::report::range_of(
            data.open_phase_deg
                .iter()
                .chain(&data.closed_phase_deg)
                .copied(),
        );
        super::report::record_plot(ui, "bode_phase", &phase, x_data.zip(phase_data));
        self.last_rect = Some(mag.response.rect.union(phase.response.rect));
    }
}
