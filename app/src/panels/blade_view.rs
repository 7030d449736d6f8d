//! The blade as a 3-D body, deflecting from the modal state.
//!
//! The mesh is built on the CPU every frame from the deflection w(x). It is drawn by the app's
//! own wgpu pipeline ([`super::blade_gpu`]: depth test, shading on the GPU) when the wgpu
//! renderer is active, else projected on the CPU and drawn with egui's painter (painter's
//! algorithm depth sort, Lambert shading).
//!
//! Geometry: span 0.8 m (Table 5.2). The cross-section is a NACA 4415 profile with an
//! assumed chord of 80 mm: the thesis's SH3055 coordinates are not available here, so the
//! shape is illustrative; the dynamics use the equivalent beam of sim-core, not this shape.

use egui::{Color32, Pos2, Rect, Sense, Shape, Stroke, Vec2, epaint::Mesh};

use super::{Panel, PanelContext};
use crate::settings::BladeConfig;

/// Blade free length [m] (thesis Table 5.2), used when no engine run gives it.
const LENGTH_M: f64 = 0.8;
/// Chord of the drawn profile [m] (assumed, illustrative).
const CHORD_M: f64 = 0.08;
/// Nominal magnet gap [m] (docs/model.md §2: w0 = 1 mm), used when no run gives it.
const GAP_M: f64 = 1e-3;
/// Magnet position along the blade [m] when no run gives it: the model's default (2 L / 7,
/// assumed; not in the thesis).
const MAGNET_X_M: f64 = 2.0 * sim_core::blade::BLADE_LENGTH_M / 7.0;
const N_SPAN: usize = 32;
const N_PROFILE: usize = 20;

/// Blade view panel.
#[derive(Debug)]
pub struct BladeView {
    yaw_rad: f32,
    pitch_rad: f32,
    xs: Vec<f64>,
    w: Vec<f64>,
    /// The uncontrolled twin's deflection at `xs` (the ghost).
    w_twin: Vec<f64>,
    /// The automatic exaggeration as eased so far (`None`: the slider's).
    auto_exaggeration: Option<f64>,
    use_gpu: bool,
}

/// The exaggeration at which the twin's tip (about 2.5 RMS at its peaks) sweeps a tenth of
/// the blade's length, at most the one that keeps the drawn gap under 15 % of it (the magnet
/// in view), within the slider's 1 to 500.
pub fn auto_exaggeration(twin_rms_m: f64, length_m: f64, gap_m: f64) -> f64 {
    let by_motion = if twin_rms_m > 0.0 {
        0.10 * length_m / (2.5 * twin_rms_m)
    } else {
        20.0
    };
    let by_gap = if gap_m > 0.0 {
        0.15 * length_m / gap_m
    } else {
        500.0
    };
    by_motion.min(by_gap).clamp(1.0, 500.0)
}

impl Default for BladeView {
    fn default() -> Self {
        Self {
            yaw_rad: -0.5,
            pitch_rad: 0.35,
            xs: Vec::new(),
            w: Vec::new(),
            w_twin: Vec::new(),
            auto_exaggeration: None,
            use_gpu: true,
        }
    }
}

/// NACA 4-digit profile (m camber, p position, t thickness) at `n` points around the
/// section, chord 1, leading edge at 0: returns (chordwise, normal) pairs.
pub fn naca4(m: f64, p: f64, t: f64, n: usize) -> Vec<(f64, f64)> {
    let thick = |x: f64| {
        5.0 * t
            * (0.2969 * x.sqrt() - 0.1260 * x - 0.3516 * x * x + 0.2843 * x.powi(3)
                - 0.1036 * x.powi(4))
    };
    let camber = |x: f64| {
        if x < p {
            m / (p * p) * (2.0 * p * x - x * x)
        } else {
            m / ((1.0 - p).powi(2)) * ((1.0 - 2.0 * p) + 2.0 * p * x - x * x)
        }
    };
    let half = n / 2;
    let mut pts = Vec::with_capacity(n);
    for i in 0..half {
        // upper surface from trailing edge to leading edge (cosine spacing)
        let x = 0.5 * (1.0 + (std::f64::consts::PI * i as f64 / half as f64).cos());
        pts.push((x, camber(x) + thick(x)));
    }
    for i in 0..half {
        let x = 0.5 * (1.0 - (std::f64::consts::PI * i as f64 / half as f64).cos());
        pts.push((x, camber(x) - thick(x)));
    }
    pts
}

struct Camera {
    yaw: f32,
    pitch: f32,
    center: [f32; 3],
    scale: f32,
    origin: Pos2,
    dist: f32,
}

impl Camera {
    /// The view of the world box `lo..hi` [m] (clamp, blade and its swing, magnet, nozzle)
    /// filling `rect` in width and in height, so nothing of it is cut whatever the panel's
    /// shape, from yaw and pitch [rad].
    fn fit(yaw: f32, pitch: f32, lo: [f32; 3], hi: [f32; 3], rect: Rect) -> Self {
        let span = (hi[0] - lo[0]).max(0.1);
        let mut cam = Self {
            yaw,
            pitch,
            center: [
                0.5 * (lo[0] + hi[0]),
                0.5 * (lo[1] + hi[1]),
                0.5 * (lo[2] + hi[2]),
            ],
            scale: 1.0,
            origin: rect.center(),
            dist: 2.0 * span,
        };
        let (mut ex, mut ey) = (1e-6f32, 1e-6f32);
        for corner in 0..8 {
            let pick = |k: usize| if corner >> k & 1 == 0 { lo[k] } else { hi[k] };
            let c = cam.to_cam([pick(0), pick(1), pick(2)]);
            let f = cam.dist / (cam.dist + c[2]).max(0.05);
            ex = ex.max((c[0] * f).abs());
            ey = ey.max((c[1] * f).abs());
        }
        cam.scale = (0.47 * rect.width() / ex).min(0.45 * rect.height() / ey);
        cam
    }

    /// World (x span, y up, z chord) to camera space (x right, y up, z depth away).
    fn to_cam(&self, p: [f32; 3]) -> [f32; 3] {
        let (x, y, z) = (
            p[0] - self.center[0],
            p[1] - self.center[1],
            p[2] - self.center[2],
        );
        let (sy, cy) = self.yaw.sin_cos();
        let (x1, z1) = (cy * x + sy * z, -sy * x + cy * z);
        let (sp, cp) = self.pitch.sin_cos();
        let (y2, z2) = (cp * y - sp * z1, sp * y + cp * z1);
        [x1, y2, z2]
    }

    fn project(&self, c: [f32; 3]) -> Pos2 {
        let f = self.dist / (self.dist + c[2]).max(0.05);
        self.origin + Vec2::new(c[0], -c[1]) * self.scale * f
    }
}

/// A coloured quad in world coordinates (x span, y up, z chord) [m].
#[derive(Clone, Copy, Debug)]
struct Quad {
    p: [[f32; 3]; 4],
    color: Color32,
}

fn sub(a: [f32; 3], b: [f32; 3]) -> [f32; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

fn cross(u: [f32; 3], v: [f32; 3]) -> [f32; 3] {
    [
        u[1] * v[2] - u[2] * v[1],
        u[2] * v[0] - u[0] * v[2],
        u[0] * v[1] - u[1] * v[0],
    ]
}

fn normal(q: &Quad) -> [f32; 3] {
    let n = cross(sub(q.p[1], q.p[0]), sub(q.p[3], q.p[0]));
    let len = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt().max(1e-12);
    [n[0] / len, n[1] / len, n[2] / len]
}

/// Light direction (world), from the upper front.
const LIGHT: [f32; 3] = [-0.4, 0.7, -0.6];

fn add_box(quads: &mut Vec<Quad>, lo: [f32; 3], hi: [f32; 3], color: Color32) {
    let p = |i: usize| {
        [
            if i & 1 == 0 { lo[0] } else { hi[0] },
            if i & 2 == 0 { lo[1] } else { hi[1] },
            if i & 4 == 0 { lo[2] } else { hi[2] },
        ]
    };
    for quad in [
        [0, 1, 3, 2],
        [4, 5, 7, 6],
        [0, 1, 5, 4],
        [2, 3, 7, 6],
        [0, 2, 6, 4],
        [1, 3, 7, 5],
    ] {
        quads.push(Quad {
            p: quad.map(p),
            color,
        });
    }
}

/// What the blade view draws: configuration, deflection w(x) and the actuator.
struct Scene<'a> {
    blade: BladeConfig,
    /// Span stations [m], clamp at 0, tip last.
    xs: &'a [f64],
    /// Deflection at the stations [m], positive towards the magnet.
    w: &'a [f64],
    /// Drawn deflection per true deflection.
    exaggeration: f32,
    actuator_x_m: f32,
    gap_m: f32,
}

/// Lower surface of the section at the magnet, in chords (roughly, NACA 4415).
const BOTTOM_Y_CHORDS: f32 = -0.06;
/// Chordwise position of the air nozzle's exit [m] (ahead of the leading edge).
const NOZZLE_Z_M: f32 = -0.12;

/// The blade's quads (deflected profile surface, clamp, magnet, nozzle) in world
/// coordinates, shared by the GPU and CPU paths.
fn build_quads(sc: &Scene<'_>) -> Vec<Quad> {
    let l = sc.xs.last().copied().unwrap_or(LENGTH_M) as f32;
    let exaggeration = sc.exaggeration;
    let actuator_x = sc.actuator_x_m;
    let n_span = sc.xs.len().saturating_sub(1);
    let deflect = |i: usize| -(sc.w.get(i).copied().unwrap_or(0.0) as f32) * exaggeration;
    let profile = naca4(0.04, 0.4, 0.15, N_PROFILE);
    let c = CHORD_M as f32;
    let blade_color = match sc.blade {
        BladeConfig::MrFilled => Color32::from_rgb(150, 120, 90),
        _ => Color32::from_rgb(190, 195, 205),
    };
    let mut quads = Vec::with_capacity(n_span * N_PROFILE + 64);
    for i in 0..n_span {
        let (x0, x1) = (sc.xs[i] as f32, sc.xs[i + 1] as f32);
        let (d0, d1) = (deflect(i), deflect(i + 1));
        for j in 0..profile.len() {
            let a = profile[j];
            let b = profile[(j + 1) % profile.len()];
            let (za, ya) = (a.0 as f32 * c, a.1 as f32 * c);
            let (zb, yb) = (b.0 as f32 * c, b.1 as f32 * c);
            let mid = 0.5 * (x0 + x1);
            let lower = ya < 0.0 && yb < 0.0;
            let color = match sc.blade {
                BladeConfig::MrPatch if lower && (mid - actuator_x).abs() < 0.03 => {
                    Color32::from_rgb(120, 70, 30)
                }
                BladeConfig::PztPatch if !lower && (0.01..0.06).contains(&mid) => {
                    Color32::from_rgb(60, 80, 170)
                }
                _ => blade_color,
            };
            quads.push(Quad {
                p: [
                    [x0, ya + d0, za],
                    [x1, ya + d1, za],
                    [x1, yb + d1, zb],
                    [x0, yb + d0, zb],
                ],
                color,
            });
        }
    }
    // Clamp.
    add_box(
        &mut quads,
        [-0.05, -0.03, -0.02],
        [0.0, 0.03, c + 0.02],
        Color32::from_rgb(90, 90, 95),
    );
    // Electromagnet below the blade, gap drawn with the same exaggeration.
    let magnet = matches!(sc.blade, BladeConfig::MrPatch | BladeConfig::MrFilled);
    let ax = actuator_x;
    let bottom_y = BOTTOM_Y_CHORDS * c;
    let magnet_top = bottom_y - sc.gap_m * exaggeration;
    if magnet {
        add_box(
            &mut quads,
            [ax - 0.015, magnet_top - 0.05, c * 0.3],
            [ax + 0.015, magnet_top, c * 0.7],
            Color32::from_rgb(170, 90, 40),
        );
    }
    // Air nozzle ahead of the leading edge at the tip.
    let nozzle_z = NOZZLE_Z_M;
    add_box(
        &mut quads,
        [l - 0.05, -0.02, nozzle_z - 0.04],
        [l, 0.02, nozzle_z],
        Color32::from_rgb(80, 110, 80),
    );

    quads
}

/// CPU path: project, sort back to front, shade, one egui mesh.
fn cpu_mesh(quads: &[Quad], cam: &Camera) -> Mesh {
    let light_len = (LIGHT[0] * LIGHT[0] + LIGHT[1] * LIGHT[1] + LIGHT[2] * LIGHT[2]).sqrt();
    let mut faces: Vec<(f32, [Pos2; 4], Color32)> = quads
        .iter()
        .map(|q| {
            let n = normal(q);
            let lambert = ((n[0] * LIGHT[0] + n[1] * LIGHT[1] + n[2] * LIGHT[2]) / light_len).abs();
            let color = shade(q.color, 0.35 + 0.65 * lambert);
            let c = q.p.map(|p| cam.to_cam(p));
            let depth = c.iter().map(|p| p[2]).sum::<f32>() / 4.0;
            (depth, c.map(|p| cam.project(p)), color)
        })
        .collect();
    faces.sort_by(|a, b| b.0.total_cmp(&a.0));
    let mut mesh = Mesh::default();
    for (_, pts, color) in &faces {
        let base = mesh.vertices.len() as u32;
        for p in pts {
            mesh.colored_vertex(*p, *color);
        }
        mesh.add_triangle(base, base + 1, base + 2);
        mesh.add_triangle(base, base + 2, base + 3);
    }
    mesh
}

fn shade(c: Color32, k: f32) -> Color32 {
    Color32::from_rgba_unmultiplied(
        (c.r() as f32 * k) as u8,
        (c.g() as f32 * k) as u8,
        (c.b() as f32 * k) as u8,
        c.a(),
    )
}

/// GPU path: triangle-list vertices and the view-projection matrix matching [`Camera`].
fn gpu_callback(quads: &[Quad], cam: &Camera, rect: Rect) -> super::blade_gpu::BladeCallback {
    let mut vertices = Vec::with_capacity(quads.len() * 6 * super::blade_gpu::FLOATS_PER_VERTEX);
    for q in quads {
        let n = normal(q);
        // Gamma-space colour, as egui's painter writes it: eframe renders into a non-sRGB
        // target, so a linear `egui::Rgba` here would draw the GPU blade darker than the CPU
        // one (caught by the offscreen render test below).
        let col = q.color.to_array().map(|c| f32::from(c) / 255.0);
        for i in [0, 1, 2, 0, 2, 3] {
            vertices.extend_from_slice(&q.p[i]);
            vertices.extend_from_slice(&n);
            vertices.extend_from_slice(&col);
        }
    }
    super::blade_gpu::BladeCallback {
        view_proj: cam.view_proj(rect),
        light_dir: [LIGHT[0], LIGHT[1], LIGHT[2], 0.0],
        vertices,
    }
}

impl Camera {
    /// Column-major world-to-clip matrix reproducing [`Camera::project`] inside `rect`, with
    /// depth mapped to 0..1 between w = 0.05 and w = 10 dist.
    fn view_proj(&self, rect: Rect) -> [f32; 16] {
        let (sy, cy) = self.yaw.sin_cos();
        let (sp, cp) = self.pitch.sin_cos();
        // Rows of the rotation: x1 = cy x + sy z; y2 = cp y - sp (-sy x + cy z); z2 = sp y + cp (-sy x + cy z).
        let r = [
            [cy, 0.0, sy],
            [sp * sy, cp, -sp * cy],
            [-cp * sy, sp, cp * cy],
        ];
        let c = self.center;
        let t: Vec<f32> = r
            .iter()
            .map(|row| -(row[0] * c[0] + row[1] * c[1] + row[2] * c[2]))
            .collect();
        let sx = self.scale * self.dist / (rect.width() * 0.5);
        let syy = self.scale * self.dist / (rect.height() * 0.5);
        let (wn, wf) = (0.05f32, 10.0 * self.dist);
        let b = wn * wf / (wn - wf);
        let a = wf / (wf - wn);
        // Clip rows as functions of camera coords (cx, cy, cz, 1); the offset of rect.center
        // from origin is zero (origin = rect.center()).
        let p = [
            [sx, 0.0, 0.0, 0.0],
            [0.0, syy, 0.0, 0.0],
            [0.0, 0.0, a, a * self.dist + b],
            [0.0, 0.0, 1.0, self.dist],
        ];
        // M = P * [R t; 0 1]
        let mut m = [[0f32; 4]; 4];
        for (i, prow) in p.iter().enumerate() {
            for j in 0..3 {
                m[i][j] = (0..3).map(|k| prow[k] * r[k][j]).sum();
            }
            m[i][3] = (0..3).map(|k| prow[k] * t[k]).sum::<f32>() + prow[3];
        }
        let mut out = [0f32; 16];
        for col in 0..4 {
            for row in 0..4 {
                out[col * 4 + row] = m[row][col];
            }
        }
        out
    }
}

impl Panel for BladeView {
    fn name(&self) -> &'static str {
        "Blade view"
    }

    fn help(&self) -> &'static str {
        "The 0.8 m aluminium blade element clamped at the left, the air jet at the tip, and \
         the actuator: the electromagnet below the MR patch or the MR-filled blade (1 mm \
         nominal gap), or the PZT patch near the clamp. Deflection is exaggerated (the factor \
         is shown; 1x is true scale), the gap is drawn with the same factor. The red arrow is \
         the actuator force. Drag to rotate. The profile is NACA 4415 with an assumed 80 mm \
         chord: the thesis's SH3055 section coordinates are not available."
    }

    fn ui(&mut self, ui: &mut egui::Ui, cx: &mut PanelContext<'_>) {
        let settings = &*cx.settings;
        let run = cx.model.runs.first();
        let length_m = run.map_or(LENGTH_M, |r| r.engine.length_m());
        let gap_m = run.and_then(|r| r.engine.gap_m()).unwrap_or(GAP_M);
        let twin_rms_m = run.map_or(0.0, |r| {
            r.recorder()
                .recent(crate::model::RECENT_S)
                .rms_uncontrolled_m
        });
        let exaggeration = if settings.auto_exaggeration {
            let target = auto_exaggeration(twin_rms_m, length_m, gap_m);
            // Eased towards the target, so the view does not breathe with every gust.
            let e = self
                .auto_exaggeration
                .map_or(target, |e| e + 0.05 * (target - e));
            self.auto_exaggeration = Some(e);
            e as f32
        } else {
            self.auto_exaggeration = None;
            settings.exaggeration as f32
        };
        cx.model.drawn_exaggeration = Some(f64::from(exaggeration));
        let run = cx.model.runs.first();
        let actuator_x = run
            .and_then(|r| r.engine.actuator_position_m())
            .unwrap_or(MAGNET_X_M);
        self.xs = (0..=N_SPAN)
            .map(|i| length_m * i as f64 / N_SPAN as f64)
            .collect();
        self.w.resize(self.xs.len(), 0.0);
        self.w_twin.resize(self.xs.len(), 0.0);
        match run {
            Some(r) => {
                r.engine.deflection_m(&self.xs, &mut self.w);
                r.engine.twin_deflection_m(&self.xs, &mut self.w_twin);
            }
            None => {
                self.w.iter_mut().for_each(|w| *w = 0.0);
                self.w_twin.iter_mut().for_each(|w| *w = 0.0);
            }
        }
        let sample = run.map(|r| r.last()).unwrap_or_default();

        let tip_m = self.w.last().copied().unwrap_or(0.0);
        ui.horizontal_wrapped(|ui| {
            ui.label(format!(
                "tip {:+.3} mm (true scale), drawn x{:.0}{}; gap {:.2} mm; grey ghost: the \
                 uncontrolled twin",
                tip_m * 1e3,
                exaggeration,
                if settings.auto_exaggeration {
                    " (auto)"
                } else {
                    ""
                },
                gap_m * 1e3
            ));
            if ui
                .small_button("reset view")
                .on_hover_text("Back to the first camera angle (drag rotates the view)")
                .clicked()
            {
                let d = Self::default();
                (self.yaw_rad, self.pitch_rad) = (d.yaw_rad, d.pitch_rad);
            }
            if run.is_none() {
                ui.colored_label(
                    ui.visuals().warn_fg_color,
                    "engine not available: blade at rest",
                );
            }
            // contact is an outcome the user must see, not only a CSV column
            if sample.in_contact {
                ui.colored_label(ui.visuals().error_fg_color, "ON THE MAGNET (in contact)");
            }
        });
        let width = ui.available_width().max(200.0);
        // At most a third of the window, so the tip plots fit under it (presentation mode at
        // 1920x1080 keeps the key numbers, the blade and the tip plot on one screen).
        let max_h = (ui.ctx().content_rect().height() * 0.32).max(160.0);
        let height = (width * 0.45).clamp(160.0, 360.0).min(max_h);
        let (rect, response) = ui.allocate_exact_size(Vec2::new(width, height), Sense::drag());
        if response.dragged() {
            let d = response.drag_delta();
            self.yaw_rad += d.x * 0.01;
            self.pitch_rad = (self.pitch_rad + d.y * 0.01).clamp(-1.4, 1.4);
        }
        let painter = ui.painter_at(rect);
        painter.rect_filled(rect, 4.0, ui.visuals().extreme_bg_color);
        let l = length_m as f32;
        let deflect = |i: usize| -(self.w[i] as f32) * exaggeration; // positive w: towards the magnet (down)
        let c = CHORD_M as f32;
        let magnet = matches!(settings.blade, BladeConfig::MrPatch | BladeConfig::MrFilled);
        let ax = actuator_x as f32;
        // The camera frames the clamp, the blade with a swing of a tenth of its length, the
        // magnet at the drawn gap and the nozzle.
        let swing = 0.12 * l;
        let magnet_low = BOTTOM_Y_CHORDS * c - gap_m as f32 * exaggeration - 0.05;
        let low = if magnet {
            magnet_low.min(-swing)
        } else {
            -swing
        };
        let lo = [-0.05, low, NOZZLE_Z_M - 0.04];
        let hi = [l, swing, c + 0.02];
        let cam = Camera::fit(self.yaw_rad, self.pitch_rad, lo, hi, rect);
        let quads = build_quads(&Scene {
            blade: settings.blade,
            xs: &self.xs,
            w: &self.w,
            exaggeration,
            actuator_x_m: ax,
            gap_m: gap_m as f32,
        });
        let bottom_y = BOTTOM_Y_CHORDS * c;
        let nozzle_z = NOZZLE_Z_M;
        if self.use_gpu && super::blade_gpu::available(ui.ctx()) {
            painter.add(super::blade_gpu::paint_callback(
                rect,
                gpu_callback(&quads, &cam, rect),
            ));
        } else {
            painter.add(Shape::mesh(cpu_mesh(&quads, &cam)));
        }

        // The uncontrolled twin as a translucent ghost plate at the same exaggeration.
        if run.is_some() {
            let mut ghost = Mesh::default();
            let tint = Color32::from_rgba_unmultiplied(150, 150, 160, 90);
            for (i, (x, w)) in self.xs.iter().zip(&self.w_twin).enumerate() {
                let y = -(*w as f32) * exaggeration;
                for z in [0.0, c] {
                    ghost.colored_vertex(cam.project(cam.to_cam([*x as f32, y, z])), tint);
                }
                if i > 0 {
                    let k = 2 * i as u32;
                    ghost.add_triangle(k - 2, k - 1, k);
                    ghost.add_triangle(k - 1, k + 1, k);
                }
            }
            painter.add(Shape::mesh(ghost));
        }

        // Air jet: streaks from the nozzle to the leading edge, longer with air speed.
        let jet = (settings.air_speed_m_s / 20.0) as f32;
        let tip_d = deflect(N_SPAN);
        for k in 0..4 {
            let x = l - 0.045 + 0.012 * k as f32;
            let from = cam.project(cam.to_cam([x, 0.0, nozzle_z]));
            let to = cam.project(cam.to_cam([x, tip_d, nozzle_z + (0.12 - 0.005) * jet.max(0.05)]));
            painter.arrow(
                from,
                to - from,
                Stroke::new(1.5, Color32::from_rgb(80, 170, 230)),
            );
        }
        // Actuator force arrow, length and colour by magnitude (10 N full scale).
        let f_n = sample.actuator_force_n as f32;
        if magnet && f_n.abs() > 1e-6 {
            let strength = (f_n.abs() / 10.0).clamp(0.0, 1.0);
            let i = (ax / l * N_SPAN as f32).round() as usize;
            let from = cam.project(cam.to_cam([ax, bottom_y + deflect(i.min(N_SPAN)), c * 0.5]));
            let to = cam.project(cam.to_cam([
                ax,
                bottom_y + deflect(i.min(N_SPAN)) - 0.02 - 0.08 * strength,
                c * 0.5,
            ]));
            let color = Color32::from_rgb(
                200 + (55.0 * strength) as u8,
                (160.0 * (1.0 - strength)) as u8,
                40,
            );
            painter.arrow(from, to - from, Stroke::new(3.0, color));
            painter.text(
                to,
                egui::Align2::LEFT_TOP,
                format!("{f_n:.2} N"),
                egui::FontId::proportional(12.0),
                color,
            );
        }
        // Scale bar: 10 mm of true deflection at the drawn exaggeration.
        let bar = Rect::from_min_size(
            rect.left_bottom() + Vec2::new(10.0, -24.0),
            Vec2::new(4.0, 0.0),
        );
        let bar_from = cam.project(cam.to_cam([0.0, 0.0, 0.0]));
        let bar_to = cam.project(cam.to_cam([0.0, -0.01 * exaggeration, 0.0]));
        let len_px = (bar_to - bar_from).length().min(rect.height() - 30.0);
        let p0 = bar.min;
        painter.line_segment(
            [p0, p0 - Vec2::new(0.0, len_px)],
            Stroke::new(2.0, ui.visuals().text_color()),
        );
        painter.text(
            p0 + Vec2::new(6.0, 0.0),
            egui::Align2::LEFT_BOTTOM,
            format!("10 mm true x{exaggeration:.0}"),
            egui::FontId::proportional(11.0),
            ui.visuals().text_color(),
        );
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_automatic_exaggeration_shows_the_twins_swing_and_keeps_the_magnet_in_view() {
        let (l, gap) = (0.8, 1e-3);
        // A large swing: a tenth of the blade at the twin's peaks.
        let e = auto_exaggeration(2e-3, l, gap);
        assert!((2.5 * 2e-3 * e - 0.1 * l).abs() < 1e-9, "{e}");
        // A small one: limited by the gap, which stays within 15 % of the blade.
        let e = auto_exaggeration(1e-5, l, gap);
        assert!((gap * e - 0.15 * l).abs() < 1e-9, "{e}");
        // At rest, a moderate factor; always within the slider's range.
        assert_eq!(auto_exaggeration(0.0, l, 0.0), 20.0);
        assert_eq!(auto_exaggeration(1.0, l, gap), 1.0);
    }

    /// Size of the test image [px].
    const W: u32 = 320;
    const H: u32 = 160;

    fn test_rect() -> Rect {
        Rect::from_min_size(Pos2::ZERO, Vec2::new(W as f32, H as f32))
    }

    /// The world box the view frames in the tests [m].
    const LO: [f32; 3] = [-0.05, -0.12, -0.16];
    const HI: [f32; 3] = [LENGTH_M as f32, 0.1, 0.12];

    fn test_camera() -> Camera {
        Camera::fit(-0.5, 0.35, LO, HI, test_rect())
    }

    #[test]
    fn the_camera_frames_the_whole_box_in_wide_and_tall_panels() {
        for size in [
            Vec2::new(1200.0, 230.0),
            Vec2::new(320.0, 300.0),
            Vec2::new(900.0, 160.0),
        ] {
            let rect = Rect::from_min_size(Pos2::new(10.0, 20.0), size);
            for (yaw, pitch) in [(-0.5, 0.35), (0.0, 0.0), (0.8, -0.6)] {
                let cam = Camera::fit(yaw, pitch, LO, HI, rect);
                let mut touches = false;
                for corner in 0..8 {
                    let pick = |k: usize| if corner >> k & 1 == 0 { LO[k] } else { HI[k] };
                    let p = cam.project(cam.to_cam([pick(0), pick(1), pick(2)]));
                    assert!(
                        rect.contains(p),
                        "{size:?} yaw {yaw}: corner {p:?} outside {rect:?}"
                    );
                    touches |= p.x < rect.left() + 0.1 * size.x
                        || p.x > rect.right() - 0.1 * size.x
                        || p.y < rect.top() + 0.1 * size.y
                        || p.y > rect.bottom() - 0.1 * size.y;
                }
                // It fills the panel, not a corner of it.
                assert!(
                    touches,
                    "{size:?} yaw {yaw}: the box does not fill the view"
                );
            }
        }
    }

    /// The MR-patch blade in the cantilever's static deflection shape, tip `tip_m`, drawn 20x.
    fn scene_quads(tip_m: f64) -> Vec<Quad> {
        let xs: Vec<f64> = (0..=N_SPAN)
            .map(|i| LENGTH_M * i as f64 / N_SPAN as f64)
            .collect();
        let w: Vec<f64> = xs
            .iter()
            .map(|x| {
                let r = x / LENGTH_M;
                tip_m * r * r * (3.0 - r) / 2.0
            })
            .collect();
        build_quads(&Scene {
            blade: BladeConfig::MrPatch,
            xs: &xs,
            w: &w,
            exaggeration: 20.0,
            actuator_x_m: MAGNET_X_M as f32,
            gap_m: GAP_M as f32,
        })
    }

    #[test]
    fn view_proj_reproduces_the_cpu_projection() {
        let rect = test_rect();
        let cam = test_camera();
        let m = cam.view_proj(rect);
        for q in scene_quads(2e-3) {
            for p in q.p {
                let clip: Vec<f32> = (0..4)
                    .map(|row| (0..3).map(|k| m[k * 4 + row] * p[k]).sum::<f32>() + m[12 + row])
                    .collect();
                let (x, y, z) = (clip[0] / clip[3], clip[1] / clip[3], clip[2] / clip[3]);
                let px = Pos2::new(
                    rect.center().x + x * rect.width() * 0.5,
                    rect.center().y - y * rect.height() * 0.5,
                );
                let want = cam.project(cam.to_cam(p));
                assert!((px - want).length() < 1e-2, "{p:?}: {px:?} vs {want:?}");
                assert!((0.0..=1.0).contains(&z), "depth {z} of {p:?}");
            }
        }
    }

    /// Coverage mask of the CPU projection: pixel centres inside a projected triangle.
    fn cpu_mask(quads: &[Quad], cam: &Camera) -> Vec<bool> {
        let mut mask = vec![false; (W * H) as usize];
        let edge =
            |a: Pos2, b: Pos2, p: Pos2| (b.x - a.x) * (p.y - a.y) - (b.y - a.y) * (p.x - a.x);
        for q in quads {
            let s = q.p.map(|p| cam.project(cam.to_cam(p)));
            for t in [[s[0], s[1], s[2]], [s[0], s[2], s[3]]] {
                let b = Rect::from_points(&t);
                let x0 = b.min.x.floor().max(0.0) as u32;
                let x1 = b.max.x.ceil().min(W as f32) as u32;
                let y0 = b.min.y.floor().max(0.0) as u32;
                let y1 = b.max.y.ceil().min(H as f32) as u32;
                for y in y0..y1 {
                    for x in x0..x1 {
                        let p = Pos2::new(x as f32 + 0.5, y as f32 + 0.5);
                        let e = [
                            edge(t[0], t[1], p),
                            edge(t[1], t[2], p),
                            edge(t[2], t[0], p),
                        ];
                        if e.iter().all(|v| *v >= 0.0) || e.iter().all(|v| *v <= 0.0) {
                            mask[(y * W + x) as usize] = true;
                        }
                    }
                }
            }
        }
        mask
    }

    /// Pixels set in exactly one of the masks, relative to the pixels set in either.
    fn mismatch(a: &[bool], b: &[bool]) -> f64 {
        let either = a.iter().zip(b).filter(|(x, y)| **x || **y).count();
        let one = a.iter().zip(b).filter(|(x, y)| *x != *y).count();
        one as f64 / either.max(1) as f64
    }

    /// Renders `quads` with the app's own wgpu pipeline into an offscreen Rgba8Unorm target
    /// with the app's depth format; `None` when the machine has no wgpu adapter.
    #[cfg(not(target_arch = "wasm32"))]
    fn render_gpu(quads: &[Quad], cam: &Camera) -> Option<Vec<[u8; 4]>> {
        use eframe::egui_wgpu::{self, wgpu};
        let instance =
            wgpu::Instance::new(wgpu::InstanceDescriptor::new_without_display_handle_from_env());
        let adapter =
            pollster::block_on(instance.request_adapter(&wgpu::RequestAdapterOptions::default()))
                .ok()?;
        eprintln!("wgpu adapter: {:?}", adapter.get_info());
        let (device, queue) =
            pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor::default())).ok()?;
        let color_format = wgpu::TextureFormat::Rgba8Unorm;
        let depth_format =
            egui_wgpu::depth_format_from_bits(super::super::blade_gpu::DEPTH_BITS, 0);
        let mut gpu = super::super::blade_gpu::BladeGpu::new(&device, color_format, depth_format);
        gpu.upload(&device, &queue, &gpu_callback(quads, cam, test_rect()));
        let size = wgpu::Extent3d {
            width: W,
            height: H,
            depth_or_array_layers: 1,
        };
        let texture = |format, usage| {
            device.create_texture(&wgpu::TextureDescriptor {
                label: None,
                size,
                mip_level_count: 1,
                sample_count: 1,
                dimension: wgpu::TextureDimension::D2,
                format,
                usage,
                view_formats: &[],
            })
        };
        let color = texture(
            color_format,
            wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
        );
        let depth = depth_format.map(|f| texture(f, wgpu::TextureUsages::RENDER_ATTACHMENT));
        let color_view = color.create_view(&wgpu::TextureViewDescriptor::default());
        let depth_view = depth
            .as_ref()
            .map(|d| d.create_view(&wgpu::TextureViewDescriptor::default()));
        let row_bytes = (W * 4).next_multiple_of(wgpu::COPY_BYTES_PER_ROW_ALIGNMENT);
        let readback = device.create_buffer(&wgpu::BufferDescriptor {
            label: None,
            size: u64::from(row_bytes * H),
            usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
            mapped_at_creation: false,
        });
        let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor::default());
        {
            let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: None,
                color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                    view: &color_view,
                    depth_slice: None,
                    resolve_target: None,
                    ops: wgpu::Operations {
                        load: wgpu::LoadOp::Clear(wgpu::Color::TRANSPARENT),
                        store: wgpu::StoreOp::Store,
                    },
                })],
                depth_stencil_attachment: depth_view.as_ref().map(|view| {
                    wgpu::RenderPassDepthStencilAttachment {
                        view,
                        depth_ops: Some(wgpu::Operations {
                            load: wgpu::LoadOp::Clear(1.0),
                            store: wgpu::StoreOp::Discard,
                        }),
                        stencil_ops: None,
                    }
                }),
                ..Default::default()
            });
            gpu.draw(&mut pass);
        }
        encoder.copy_texture_to_buffer(
            color.as_image_copy(),
            wgpu::TexelCopyBufferInfo {
                buffer: &readback,
                layout: wgpu::TexelCopyBufferLayout {
                    offset: 0,
                    bytes_per_row: Some(row_bytes),
                    rows_per_image: Some(H),
                },
            },
            size,
        );
        queue.submit([encoder.finish()]);
        let slice = readback.slice(..);
        slice.map_async(wgpu::MapMode::Read, |r| r.expect("map the readback buffer"));
        device
            .poll(wgpu::PollType::wait_indefinitely())
            .expect("GPU finished");
        let data = slice.get_mapped_range().expect("mapped readback");
        let mut out = Vec::with_capacity((W * H) as usize);
        for row in data.chunks(row_bytes as usize) {
            for p in row[..(W * 4) as usize].chunks(4) {
                out.push([p[0], p[1], p[2], p[3]]);
            }
        }
        Some(out)
    }

    /// The native wgpu path (the pipeline the app uses when eframe runs on wgpu) drawn
    /// offscreen on whatever adapter the machine has (CI: Mesa's lavapipe), compared with the
    /// CPU projection that the egui-painter fallback uses.
    #[cfg(not(target_arch = "wasm32"))]
    #[test]
    fn wgpu_pipeline_draws_the_blade_where_the_cpu_path_does() {
        let cam = test_camera();
        let rest = scene_quads(0.0);
        let Some(img) = render_gpu(&rest, &cam) else {
            assert!(
                std::env::var_os("BLADESIM_REQUIRE_GPU").is_none(),
                "no wgpu adapter (CI installs Mesa's lavapipe: mesa-vulkan-drivers)"
            );
            eprintln!("skipped: no wgpu adapter on this machine");
            return;
        };
        let bent = scene_quads(3e-3);
        let img_bent = render_gpu(&bent, &cam).expect("adapter found before");
        let mut masks = Vec::new();
        for (quads, img) in [(&rest, &img), (&bent, &img_bent)] {
            let gpu: Vec<bool> = img.iter().map(|p| p[3] > 0).collect();
            let cpu = cpu_mask(quads, &cam);
            let covered = gpu.iter().filter(|c| **c).count() as f64 / gpu.len() as f64;
            assert!((0.05..0.9).contains(&covered), "covered {covered}");
            // Edge pixels may go either way (rasterisation rules); nothing else may.
            let m = mismatch(&gpu, &cpu);
            assert!(
                m < 0.03,
                "GPU and CPU coverage differ in {:.1} % of the pixels",
                m * 100.0
            );
            masks.push(gpu);
        }
        // Bending the blade 3 mm (60 mm drawn) towards the magnet moves it on the screen.
        let moved = mismatch(&masks[0], &masks[1]);
        assert!(moved > 0.05, "bent blade covers the same pixels ({moved})");
        // Colour: every pixel is one of the faces Lambert-shaded exactly as the CPU path
        // shades it (gamma-space colour, k 0.35 to 1); a linear-space colour would be darker.
        let light_len = (LIGHT[0] * LIGHT[0] + LIGHT[1] * LIGHT[1] + LIGHT[2] * LIGHT[2]).sqrt();
        let mut shades: Vec<[u8; 4]> = rest
            .iter()
            .map(|q| {
                let n = normal(q);
                let lambert =
                    ((n[0] * LIGHT[0] + n[1] * LIGHT[1] + n[2] * LIGHT[2]) / light_len).abs();
                shade(q.color, 0.35 + 0.65 * lambert).to_array()
            })
            .collect();
        shades.sort_unstable();
        shades.dedup();
        let close = |a: &[u8; 4], b: &[u8; 4]| {
            a.iter()
                .zip(b)
                .all(|(x, y)| (i32::from(*x) - i32::from(*y)).abs() <= 2)
        };
        let covered: Vec<&[u8; 4]> = img.iter().filter(|p| p[3] > 0).collect();
        let matching = covered
            .iter()
            .filter(|p| shades.iter().any(|s| close(p, s)))
            .count();
        assert!(
            matching as f64 > 0.99 * covered.len() as f64,
            "{matching} of {} GPU pixels have a CPU face colour",
            covered.len()
        );
    }

    #[test]
    fn naca_thickness_is_15_percent() {
        let pts = naca4(0.0, 0.4, 0.15, 200);
        let max = pts.iter().map(|p| p.1).fold(f64::MIN, f64::max);
        let min = pts.iter().map(|p| p.1).fold(f64::MAX, f64::min);
        assert!(((max - min) - 0.15).abs() < 0.002, "{}", max - min);
    }
}
