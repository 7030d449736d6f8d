//! bladesim app.
//!
//! PIPELINE STAND-IN (branch `web`): the real eframe app is built on branch `app` (issue 7) and
//! replaces this file. This stand-in exists only so the web build, `window.bladesim` and the
//! browser tests can be developed before it lands: one damped mode driven by noise whose
//! strength grows with the air speed squared, and a velocity-feedback "controller". None of
//! its numbers come from the thesis.

pub mod web_api;

use std::collections::VecDeque;
use web_api::{Bridge, Command, Snapshot};

/// Fixed simulation step, s (assumed; stand-in only).
const DT_S: f64 = 1e-3;
/// Stand-in mode frequency, rad/s (assumed).
const OMEGA_RAD_S: f64 = 2.0 * std::f64::consts::PI * 8.0;
/// Stand-in structural damping ratio (assumed).
const ZETA_OPEN: f64 = 0.01;
/// Damping ratio added by the stand-in controller (assumed).
const ZETA_CONTROL: f64 = 0.15;

struct StandIn {
    bridge: Bridge,
    t_s: f64,
    x_m: f64,
    v_m_s: f64,
    air_speed_m_s: f64,
    controller: String,
    paused: bool,
    all_panels: bool,
    rng: u64,
    history: VecDeque<(f64, f64)>,
    carry_s: f64,
}

impl StandIn {
    fn new(bridge: Bridge) -> Self {
        Self {
            bridge,
            t_s: 0.0,
            x_m: 0.0,
            v_m_s: 0.0,
            air_speed_m_s: 10.0,
            controller: "off".into(),
            paused: false,
            all_panels: false,
            rng: 0x2545_F491_4F6C_DD1D,
            history: VecDeque::new(),
            carry_s: 0.0,
        }
    }

    /// Uniform noise in [-1, 1) (xorshift64; a stand-in needs no statistics crate).
    fn noise(&mut self) -> f64 {
        self.rng ^= self.rng << 13;
        self.rng ^= self.rng >> 7;
        self.rng ^= self.rng << 17;
        (self.rng >> 11) as f64 / (1u64 << 52) as f64 - 1.0
    }

    fn step(&mut self) {
        let zeta = if self.controller == "off" {
            ZETA_OPEN
        } else {
            ZETA_OPEN + ZETA_CONTROL
        };
        let force = 2e-3 * self.air_speed_m_s.powi(2) * self.noise();
        let a = force - 2.0 * zeta * OMEGA_RAD_S * self.v_m_s - OMEGA_RAD_S.powi(2) * self.x_m;
        self.v_m_s += a * DT_S;
        self.x_m += self.v_m_s * DT_S;
        self.t_s += DT_S;
        self.history.push_back((self.t_s, self.x_m));
        while self
            .history
            .front()
            .is_some_and(|&(t, _)| self.t_s - t > 1.0)
        {
            self.history.pop_front();
        }
    }

    fn rms_1s(&self) -> f64 {
        if self.history.is_empty() {
            return 0.0;
        }
        let sum: f64 = self.history.iter().map(|&(_, x)| x * x).sum();
        (sum / self.history.len() as f64).sqrt()
    }
}

impl eframe::App for StandIn {
    fn ui(&mut self, ui: &mut egui::Ui, frame: &mut eframe::Frame) {
        for cmd in self.bridge.drain_commands() {
            match cmd {
                Command::AirSpeed(v) => self.air_speed_m_s = v,
                Command::Controller(c) => self.controller = c,
                Command::Paused(p) => self.paused = p,
                Command::AllPanels(p) => self.all_panels = p,
                Command::Preset(_) => {
                    self.air_speed_m_s = 10.0;
                    self.controller = "off".into();
                }
                Command::Blade(_) => {}
            }
        }
        let dt_frame_s = ui.input(|i| f64::from(i.stable_dt)).min(0.1);
        if !self.paused {
            self.carry_s += dt_frame_s;
            while self.carry_s >= DT_S {
                self.carry_s -= DT_S;
                self.step();
            }
        }
        ui.heading("bladesim (pipeline stand-in)");
        ui.add(egui::Slider::new(&mut self.air_speed_m_s, 0.0..=20.0).text("air speed (m/s)"));
        ui.horizontal(|ui| {
            ui.selectable_value(&mut self.controller, "off".to_owned(), "off");
            ui.selectable_value(
                &mut self.controller,
                "stand_in_damping".to_owned(),
                "damping",
            );
            ui.checkbox(&mut self.paused, "paused");
        });
        ui.label(format!(
            "t = {:.2} s   tip rms (1 s) = {:.3} mm",
            self.t_s,
            self.rms_1s() * 1e3
        ));
        let rect = ui.available_rect_before_wrap();
        let painter = ui.painter_at(rect);
        painter.rect_filled(rect, 0.0, egui::Color32::from_rgb(20, 30, 45));
        let root = rect.left_center() + egui::vec2(40.0, 0.0);
        let length = rect.width() - 80.0;
        let tip_px = (self.x_m * 2e4) as f32;
        let points: Vec<egui::Pos2> = (0..=20)
            .map(|i| {
                let s = i as f32 / 20.0;
                root + egui::vec2(s * length, tip_px * s * s)
            })
            .collect();
        painter.add(egui::Shape::line(
            points,
            egui::Stroke::new(8.0, egui::Color32::from_rgb(230, 190, 90)),
        ));
        self.bridge.publish(Snapshot {
            sim_time_s: self.t_s,
            tip_displacement_m: self.x_m,
            tip_rms_1s_m: self.rms_1s(),
            blade: "stand_in".into(),
            actuator: "none".into(),
            controller: self.controller.clone(),
            preset: String::new(),
            air_speed_m_s: self.air_speed_m_s,
            paused: self.paused,
            all_panels: self.all_panels,
            frame_time_ms: f64::from(frame.info().cpu_usage.unwrap_or(0.0)) * 1e3,
            real_time_factor: None,
            error: None,
            blades: vec!["stand_in".into()],
            controllers: vec!["off".into(), "stand_in_damping".into()],
            presets: vec!["reference".into()],
        });
        ui.ctx().request_repaint();
    }
}

#[cfg(not(target_arch = "wasm32"))]
fn main() -> eframe::Result {
    eframe::run_native(
        "bladesim",
        eframe::NativeOptions::default(),
        Box::new(|_cc| Ok(Box::new(StandIn::new(Bridge::new())))),
    )
}

#[cfg(target_arch = "wasm32")]
fn main() {
    web_api::start_web(|_cc, bridge| Ok(Box::new(StandIn::new(bridge))));
}
