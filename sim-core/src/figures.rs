//! The thesis's figures that the model can produce (chapters 2 to 5), as data:
//! each figure is one or more panels of named series, with the thesis's number and caption
//! and the key numbers of ours. `bladesim reproduce --figures DIR` draws them (PNG, CSV and an
//! index) and the app's "Thesis figures" window plots the same data. [`NOT_MADE`] lists the
//! figures the model cannot make and why.
//!
//! Layer: above `scenario` (it runs scenarios and asks the design service).

use serde::Serialize;

use crate::lti::{ControlError, FrequencyEvaluator, natural_frequencies_rad_s};
use crate::scenario::design::{ControllerChoice, design, design_plant, open_loop_response};
use crate::scenario::measure::mode_reduction_db;
use crate::scenario::presets::power_run_scenario;
use crate::scenario::seeds::map_parallel;
use crate::scenario::{ActuatorSection, Recording, Scenario, ScenarioError};
use crate::sim::spectrum::transfer_h1;
use crate::sim::{Schedule, Simulation, StepOutput};
use crate::synthesis::{DesignMethod, SynthesisError, log_frequencies_hz};

/// Why a figure could not be made.
#[derive(Debug, thiserror::Error)]
pub enum FigureError {
    /// No figure of that id is made here.
    #[error("figure {0}: not one of the figures made here ({1})")]
    Unknown(String, String),
    /// A run or a design of the figure failed.
    #[error("figure {id}: {source}")]
    Scenario {
        /// The figure.
        id: String,
        /// What failed.
        source: Box<ScenarioError>,
    },
    /// A frequency response of the figure failed.
    #[error("figure {id}: {message}")]
    Numerical {
        /// The figure.
        id: String,
        /// What failed.
        message: String,
    },
}

/// One line (or bar set) of a panel.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Series {
    /// Legend.
    pub name: String,
    /// Abscissae.
    pub x: Vec<f64>,
    /// Ordinates.
    pub y: Vec<f64>,
}

/// One panel (the thesis's a), b)).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Panel {
    /// Title, with the panel letter where the thesis has one.
    pub title: String,
    /// Abscissa label with its unit.
    pub x_label: String,
    /// Ordinate label with its unit.
    pub y_label: String,
    /// A logarithmic abscissa (frequency responses).
    pub log_x: bool,
    /// Bars at x = 0, 1, ... labelled by the series' names instead of lines.
    pub bars: bool,
    /// The series.
    pub series: Vec<Series>,
}

/// A thesis figure made from the model.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Figure {
    /// The thesis's number, e.g. `5.8` (`5.26` and `5.26b` for its panels drawn apart).
    pub id: &'static str,
    /// The thesis's caption.
    pub caption: &'static str,
    /// What the thesis's figure shows, in words (its plots are not preserved as data).
    pub thesis_shows: &'static str,
    /// The key numbers of ours.
    pub ours: String,
    /// The panels.
    pub panels: Vec<Panel>,
}

/// Why a figure could not be made, before its number is attached ([`FigureError`]).
enum MakeError {
    Scenario(ScenarioError),
    Numerical(String),
}

impl From<ScenarioError> for MakeError {
    fn from(e: ScenarioError) -> Self {
        Self::Scenario(e)
    }
}

fn numerical(e: impl std::fmt::Display) -> MakeError {
    MakeError::Numerical(e.to_string())
}

/// How a figure is made: its key numbers and panels.
type Maker = fn() -> Result<Made, MakeError>;

/// A figure of the catalogue: number, caption, what the thesis shows, and how it is made (the
/// one place a figure is registered).
#[derive(Clone, Copy)]
pub struct FigureInfo {
    /// The thesis's number.
    pub id: &'static str,
    /// The thesis's caption.
    pub caption: &'static str,
    /// What the thesis's figure shows.
    pub thesis_shows: &'static str,
    make: Maker,
}

impl std::fmt::Debug for FigureInfo {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("FigureInfo")
            .field("id", &self.id)
            .field("caption", &self.caption)
            .finish_non_exhaustive()
    }
}

const fn info(
    id: &'static str,
    caption: &'static str,
    thesis_shows: &'static str,
    make: Maker,
) -> FigureInfo {
    FigureInfo {
        id,
        caption,
        thesis_shows,
        make,
    }
}

/// The figures made here, in the thesis's order.
pub const CATALOGUE: &[FigureInfo] = &[
    info(
        "2.2",
        "Frequency response of the blade state space models.",
        "the full-order models' frequency responses, hollow and MR filled",
        || Ok(blade_responses(None)?),
    ),
    info(
        "2.4",
        "Frequency response of the blade model.",
        "the lumped model's frequency responses (section 2.2)",
        || Ok(blade_responses(Some(7))?),
    ),
    info(
        "2.7",
        "Mode shape and natural frequency of the blade using FEM.",
        "the first mode shapes from ANSYS (Table 2.1's FEM column)",
        || Ok(mode_shapes()?),
    ),
    info(
        "3.6",
        "Variation the response force, a) with current, b) with displacement.",
        "measured force rising with the current (0.5 to 5 A) and falling with the gap (1 mm steps)",
        || Ok(force_curves()?),
    ),
    info(
        "3.8",
        "Experimental results at constant magnetic field, a) blade vibrations, b) electromagnet currents.",
        "the MR-filled blade's vibration at constant coil currents",
        || Ok(constant_current()?),
    ),
    info(
        "4.6",
        "Frequency responses of the multi-objective controllers",
        "Designs 1 to 3's controllers; Design-3's gain differs",
        || designs_compared(true).map_err(numerical),
    ),
    info(
        "4.7",
        "Frequency responses of the closed loop systems.",
        "Designs 1 to 3's closed loops against the open loop",
        || designs_compared(false).map_err(numerical),
    ),
    info(
        "4.8",
        "Frequency responses of the weighting filters and uncertainty.",
        "|Delta_m| under |W1| (4.8), MR-filled blade (section 4.4)",
        || weights_vs_delta_m("mr-filled-h2hinf").map_err(numerical),
    ),
    info(
        "4.9",
        "Frequency responses, a) the multi-objective controller, b) the closed-loop system.",
        "MR-filled Design-1: controller and closed loop (section 4.4)",
        || controller_and_loop("mr-filled-h2hinf").map_err(numerical),
    ),
    info(
        "4.10",
        "Frequency responses of the weighting filters and uncertainty.",
        "|Delta_m| under |W1| (4.8), MR patch (section 4.5)",
        || weights_vs_delta_m("mr-patch-h2hinf").map_err(numerical),
    ),
    info(
        "4.11",
        "Frequency responses, a) the multi-objective controller, b) the closed-loop system.",
        "MR patch Design-1: controller and closed loop (section 4.5)",
        || controller_and_loop("mr-patch-h2hinf").map_err(numerical),
    ),
    info(
        "5.4",
        "Steady state response in aerodynamic load, a) angle of attack 17.2 degree, b) angle of attack 19 degree.",
        "larger vibration at 19 deg than at 17.2 deg",
        || Ok(angle_of_attack()?),
    ),
    info(
        "5.7",
        "Experimental frequency responses of the closed loop system, a) full system, b) first two modes",
        "MR patch: modes 1 / 2 lowered by 36.15 / 9.67 dB (Table 5.1)",
        || Ok(spectra("mr-patch-h2hinf")?),
    ),
    info(
        "5.8",
        "Experimental results of the closed loop system with steady state aerodynamic load, a) continuous control, b) vibration of the blade element in small scale time range.",
        "MR patch: the tip vibration falls when control starts",
        || Ok(continuous_and_zoom("mr-patch-h2hinf")?),
    ),
    info(
        "5.9",
        "Experimental results of the closed loop system for repeated control with steady state aerodynamic load.",
        "MR patch: vibration falling and rising with the control switched on and off",
        || Ok(single_history("mr-patch-h2hinf", true, Output::Tip)?),
    ),
    info(
        "5.10",
        "Experimental control inputs, a) continuous control, b) repeated control.",
        "MR patch coil currents",
        || Ok(time_histories("mr-patch-h2hinf", Output::Input)?),
    ),
    info(
        "5.11",
        "Robustness test results for additional mass.",
        "MR patch with 12 % added mass: still attenuated",
        || Ok(added_mass("mr-patch-h2hinf-added-mass")?),
    ),
    info(
        "5.16",
        "Experimental frequency responses of the closed loop system, a) full system, b) first two modes",
        "PZT patch: modes 1 / 2 lowered by 29.82 / 14.19 dB (Table 5.3)",
        || Ok(spectra("pzt-patch-h2hinf")?),
    ),
    info(
        "5.17",
        "Experimental results of the closed loop system with steady state aerodynamic load.",
        "PZT patch: continuous control",
        || Ok(single_history("pzt-patch-h2hinf", false, Output::Tip)?),
    ),
    info(
        "5.18",
        "Experimental results of the repeated controlled and uncontrolled blade vibrations",
        "PZT patch: repeated control",
        || Ok(single_history("pzt-patch-h2hinf", true, Output::Tip)?),
    ),
    info(
        "5.19",
        "Experimental control inputs",
        "PZT voltages",
        || Ok(time_histories("pzt-patch-h2hinf", Output::Input)?),
    ),
    info(
        "5.21",
        "Instantaneous power consumption of the MR patch structure.",
        "MR patch power over the 30 s repeated run",
        || Ok(power_trace("mr-patch-h2hinf")?),
    ),
    info(
        "5.22",
        "Instantaneous power consumption of the PZT patch.",
        "PZT power over the 30 s repeated run",
        || Ok(power_trace("pzt-patch-h2hinf")?),
    ),
    info(
        "5.23",
        "Total power consumption for both patch actuator structures.",
        "6.31 W (MR patch) against 2.26 W (PZT), Table 5.4",
        || Ok(power_totals()?),
    ),
    info(
        "5.25",
        "Experimental frequency responses of the closed loop, a) all modes, b) first two modes.",
        "MR-filled blade: modes 1 / 2 lowered by 15.83 / 13.07 dB (Table 5.5)",
        || Ok(spectra("mr-filled-h2hinf")?),
    ),
    info(
        "5.26",
        "Experimental results of the closed loop system under steady state aerodynamic load, a) continuous control, b) repeated control",
        "MR-filled blade: continuous and repeated control",
        || Ok(time_histories("mr-filled-h2hinf", Output::Tip)?),
    ),
    info(
        "5.32",
        "Frequency responses of the control system, a) all vibration modes, b) first two modes.",
        "switching LQG: modes 1 / 2 lowered by 18.53 / 9.36 dB (section 5.6.6)",
        || Ok(spectra("mr-filled-switching-lqg")?),
    ),
    info(
        "5.33",
        "Experimental time history responses under the steady state aerodynamic disturbance for 10 m/s air speed, a) continuous controlled, b) repeated controlled.",
        "switching LQG at 10 m/s",
        || Ok(time_histories("mr-filled-switching-lqg", Output::Tip)?),
    ),
];

/// Further figures of the same kind made with the ones above: the control inputs and the
/// 15 m/s runs of the switching LQG, the robustness runs and the MR-filled inputs.
pub const MORE: &[FigureInfo] = &[
    info(
        "5.20",
        "Robustness test results for additional mass.",
        "PZT patch with 12 % added mass",
        || Ok(added_mass("pzt-patch-h2hinf-added-mass")?),
    ),
    info(
        "5.27",
        "Experimental control inputs, a) continuous control, b) repeated control.",
        "MR-filled coil currents",
        || Ok(time_histories("mr-filled-h2hinf", Output::Input)?),
    ),
    info(
        "5.28",
        "Robustness test results for an additional mass, a) steady state case, b) reference point case.",
        "MR-filled blade with 12 % added mass",
        || Ok(added_mass("mr-filled-h2hinf-added-mass")?),
    ),
    info(
        "5.34",
        "Experimental control inputs for 10 m/s, a) continuous controlled, b) repeated controlled.",
        "switching LQG coil currents (positive only)",
        || Ok(time_histories("mr-filled-switching-lqg", Output::Input)?),
    ),
    info(
        "5.36",
        "Experimental time history responses under the steady state aerodynamic disturbance for 15 m/s, a) continuous controlled, b) repeated controlled.",
        "switching LQG at 15 m/s",
        || Ok(time_histories("mr-filled-switching-lqg-15ms", Output::Tip)?),
    ),
];

/// The thesis's figures the model cannot make, and why. Common to all that are made: the
/// thesis's plots are not preserved as data (so "thesis" is what its text and tables say),
/// and its experiments start the control at a moment not given (ours at [`SWITCH_ON_S`]).
pub const NOT_MADE: &[(&str, &str)] = &[
    (
        "2.1, 2.3",
        "drawings of the profile and of the lumped model",
    ),
    (
        "2.5, 3.1 to 3.4, 3.7, 3.9, 3.10a",
        "photos and drawings of the set-up, the patch and the magnet",
    ),
    (
        "2.6",
        "measured frequency responses; the model's are Figure 2.2",
    ),
    (
        "3.5, 3.10b",
        "measured forces; Table 3.1's rows in `reproduce` compare the model with them",
    ),
    ("4.1 to 4.5", "block diagrams of the control structures"),
    (
        "5.1 to 5.3",
        "the nozzle's drawings and the measured SH3055 polar (ours is synthetic, docs/model.md §3)",
    ),
    (
        "5.5, 5.6, 5.12 to 5.15, 5.24, 5.29 to 5.31",
        "photos, layouts and block diagrams",
    ),
    ("5.35", "a zoom of Figure 5.33"),
    (
        "5.37",
        "the 15 m/s control inputs: the 15 m/s currents are in Figure 5.36's data (`coil_current_a` of the run)",
    ),
    ("5.38", "a worst-case tip mass not given in numbers"),
];

/// `caption` cut to `n` characters with "..." (menus and PNG titles).
pub fn short_caption(caption: &str, n: usize) -> String {
    if caption.chars().count() <= n {
        caption.to_owned()
    } else {
        format!("{}...", caption.chars().take(n).collect::<String>())
    }
}

/// Every figure id made here ([`CATALOGUE`] then [`MORE`]).
pub fn ids() -> Vec<&'static str> {
    CATALOGUE.iter().chain(MORE.iter()).map(|f| f.id).collect()
}

fn info_of(id: &str) -> Option<&'static FigureInfo> {
    CATALOGUE.iter().chain(MORE.iter()).find(|f| f.id == id)
}

/// Seconds of the time histories, control on at [`SWITCH_ON_S`].
pub const TIME_HISTORY_S: f64 = 24.0;
/// When the time histories switch the control on, s: after three open-loop mode-1 time
/// constants, so the uncontrolled vibration is stationary (docs/model.md §7).
pub const SWITCH_ON_S: f64 = 8.0;
/// Seconds of the spectra's runs (H1 over 16384-sample segments at 1 kHz: 7 segments).
pub const SPECTRUM_S: f64 = 120.0;
/// Seconds of the repeated runs (the thesis's 30 s, Table 5.4).
pub const REPEATED_S: f64 = 30.0;

/// Makes the figure `id` (a number of [`CATALOGUE`] or [`MORE`]).
pub fn figure(id: &str) -> Result<Figure, FigureError> {
    let info = info_of(id).ok_or_else(|| FigureError::Unknown(id.to_owned(), ids().join(", ")))?;
    let (ours, panels) = (info.make)().map_err(|e| match e {
        MakeError::Scenario(source) => FigureError::Scenario {
            id: id.to_owned(),
            source: Box::new(source),
        },
        MakeError::Numerical(message) => FigureError::Numerical {
            id: id.to_owned(),
            message,
        },
    })?;
    Ok(Figure {
        id: info.id,
        caption: info.caption,
        thesis_shows: info.thesis_shows,
        ours,
        panels,
    })
}

/// Every figure made here, natively on parallel threads, in the order of [`ids`].
pub fn all_figures() -> Vec<Result<Figure, FigureError>> {
    let ids = ids();
    map_parallel(&ids, |id| Ok::<_, std::convert::Infallible>(figure(id)))
        .unwrap_or_else(|never| match never {})
}

type Made = (String, Vec<Panel>);

fn line(name: impl Into<String>, x: Vec<f64>, y: Vec<f64>) -> Series {
    Series {
        name: name.into(),
        x,
        y,
    }
}

fn panel(title: &str, x_label: &str, y_label: &str, log_x: bool, series: Vec<Series>) -> Panel {
    Panel {
        title: title.to_owned(),
        x_label: x_label.to_owned(),
        y_label: y_label.to_owned(),
        log_x,
        bars: false,
        series,
    }
}

fn db(x: f64) -> f64 {
    20.0 * x.max(1e-300).log10()
}

/// The engine of `sc` without its controller (for its modes and actuator).
fn engine_of(sc: &Scenario) -> Result<Simulation, ScenarioError> {
    Ok(Simulation::new(sc.sim_config()?)?)
}

fn bare(preset: &str) -> Result<Scenario, ScenarioError> {
    let mut sc = Scenario::preset(preset)?;
    sc.actuator = ActuatorSection::None;
    sc.controller = crate::synthesis::ControllerSpec::new(DesignMethod::Off);
    Ok(sc)
}

/// Open-loop responses of the hollow (MR patch) and MR-filled design plants, on the beam or
/// on the lumped model with `lumped` elements.
fn blade_responses(lumped: Option<usize>) -> Result<Made, ScenarioError> {
    let freqs = log_frequencies_hz(1.0, 1000.0, 800);
    let mut series = Vec::new();
    let mut ours = Vec::new();
    for (name, preset) in [
        ("MR patch (hollow blade)", "mr-patch-h2hinf"),
        ("MR filled", "mr-filled-h2hinf"),
    ] {
        let mut sc = Scenario::preset(preset)?;
        if let Some(n) = lumped {
            sc.blade.model = crate::scenario::StructuralModel::Lumped;
            sc.blade.elements = n;
        }
        let r = open_loop_response(&sc, 1, &freqs)?;
        ours.push(format!(
            "{name}: resonances {} Hz",
            r.modes_hz
                .iter()
                .take(4)
                .map(|f| format!("{f:.2}"))
                .collect::<Vec<_>>()
                .join(", ")
        ));
        series.push(line(name, r.freq_hz.clone(), r.open_mag_db.clone()));
    }
    Ok((
        ours.join("; "),
        vec![panel(
            match lumped {
                None => "load force to sensor displacement, full-order design plant (beam)",
                Some(_) => {
                    "load force to sensor displacement, full-order design plant (lumped, 7 elements)"
                }
            },
            "frequency [Hz]",
            "|G| [dB re 1 m / N]",
            true,
            series,
        )],
    ))
}

fn mode_shapes() -> Result<Made, ScenarioError> {
    let mut panels = Vec::new();
    let mut ours = Vec::new();
    for (title, preset) in [
        ("a) hollow blade", "mr-patch-h2hinf"),
        ("b) MR-filled blade", "mr-filled-h2hinf"),
    ] {
        let sim = engine_of(&bare(preset)?)?;
        let Some(m) = sim.blade_model() else {
            continue;
        };
        let xs: Vec<f64> = (0..=80).map(|i| m.length_m * i as f64 / 80.0).collect();
        let mut series = Vec::new();
        let mut f = Vec::new();
        for k in 0..m.n_modes().min(4) {
            let tip = m.shape(k, m.length_m);
            let scale = if tip.abs() > 0.0 { 1.0 / tip } else { 1.0 };
            let fk = m.omega_rad_s[k] / std::f64::consts::TAU;
            f.push(format!("{fk:.2}"));
            series.push(line(
                format!("mode {} ({fk:.2} Hz)", k + 1),
                xs.clone(),
                xs.iter().map(|&x| m.shape(k, x) * scale).collect(),
            ));
        }
        ours.push(format!("{title}: {} Hz", f.join(", ")));
        panels.push(panel(
            title,
            "x along the blade [m]",
            "shape (tip = 1)",
            false,
            series,
        ));
    }
    Ok((ours.join("; "), panels))
}

fn force_curves() -> Result<Made, ScenarioError> {
    let model = Scenario::preset("mr-patch-h2hinf")?.plant_model()?;
    let Some(d) = model.actuator.magnet() else {
        return Err(ScenarioError::Invalid(
            "the MR patch preset has no magnet".into(),
        ));
    };
    let currents: Vec<f64> = (0..=45).map(|i| 0.5 + 0.1 * i as f64).collect();
    let a = line(
        "transmitted force at the 1 mm gap",
        currents.clone(),
        currents
            .iter()
            .map(|&i| d.pull(i, 0.0).transmitted_n)
            .collect(),
    );
    // "the blade surface is increased by 1 mm for each measurement" (section 3.2)
    let extra_mm: Vec<f64> = (0..=40).map(|i| 0.1 * i as f64).collect();
    let b: Vec<Series> = [1.0, 2.0, 3.0, 4.0, 5.0]
        .iter()
        .map(|&i| {
            line(
                format!("{i} A"),
                extra_mm.iter().map(|e| 1.0 + e).collect(),
                extra_mm
                    .iter()
                    .map(|e| d.pull(i, -e * 1e-3).transmitted_n)
                    .collect(),
            )
        })
        .collect();
    let ours = format!(
        "{:.3} N at 2 A and 1 mm, {:.3} N at 5 A; at 3 A {:.3} N at 1 mm, {:.3} N at 2 mm",
        d.pull(2.0, 0.0).transmitted_n,
        d.pull(5.0, 0.0).transmitted_n,
        d.pull(3.0, 0.0).transmitted_n,
        d.pull(3.0, -1e-3).transmitted_n
    );
    Ok((
        ours,
        vec![
            panel(
                "a) with current",
                "coil current [A]",
                "force [N]",
                false,
                vec![a],
            ),
            panel("b) with the gap", "gap [mm]", "force [N]", false, b),
        ],
    ))
}

/// Recorded samples of a run. The thesis's time histories switch control on from a zero
/// controller state, so the figures do too (not bumpless).
fn samples_of(sc: &Scenario) -> Result<(Vec<StepOutput>, Simulation), ScenarioError> {
    let mut sc = sc.clone();
    sc.bumpless_switch = false;
    let run = sc.run(Recording::Full)?;
    Ok((run.recorder.samples().copied().collect(), run.sim))
}

/// About `points` samples of `s`: the envelope of the tip displacements
/// ([`crate::envelope::envelope_indices`]), so a plot keeps the peaks it would otherwise lose.
fn decimated(s: &[StepOutput], points: usize) -> impl Iterator<Item = &StepOutput> {
    let bucket = (4 * s.len() / points.max(4)).max(1);
    crate::envelope::envelope_indices(
        s.len(),
        |i| (i / bucket) as i64,
        |i| s[i].tip_m + s[i].tip_uncontrolled_m,
    )
    .into_iter()
    .map(move |i| &s[i])
}

fn rms(v: impl Iterator<Item = f64>) -> f64 {
    let x: Vec<f64> = v.collect();
    if x.is_empty() {
        return 0.0;
    }
    let m = x.iter().sum::<f64>() / x.len() as f64;
    (x.iter().map(|v| (v - m).powi(2)).sum::<f64>() / x.len() as f64).sqrt()
}

fn constant_current() -> Result<Made, ScenarioError> {
    let mut tip = Vec::new();
    let mut cur = Vec::new();
    let mut ours = Vec::new();
    for bias_a in [0.0, 1.0, 2.0, 3.0] {
        let mut sc = Scenario::preset("mr-filled-h2hinf")?;
        if let ActuatorSection::Electromagnet { bias_current_a, .. } = &mut sc.actuator {
            *bias_current_a = bias_a;
        }
        sc.controller = crate::synthesis::ControllerSpec::new(DesignMethod::Off);
        sc.schedule = Schedule::Off;
        sc.duration_s = 40.0;
        let (s, _) = samples_of(&sc)?;
        let kept: Vec<&StepOutput> = s.iter().filter(|o| o.t_s >= 9.0).collect();
        ours.push(format!(
            "{bias_a} A: tip RMS {:.3} mm",
            rms(kept.iter().map(|o| o.tip_m)) * 1e3
        ));
        tip.push(line(
            format!("{bias_a} A"),
            decimated(&s, 2400).map(|o| o.t_s).collect(),
            decimated(&s, 2400).map(|o| o.tip_m * 1e3).collect(),
        ));
        cur.push(line(
            format!("{bias_a} A"),
            decimated(&s, 2400).map(|o| o.t_s).collect(),
            decimated(&s, 2400).map(|o| o.coil_current_a).collect(),
        ));
    }
    Ok((
        format!(
            "MR-filled blade, magnet at a constant current, no control, 10 m/s: {} (a bias adds negative stiffness and lowers mode 1)",
            ours.join(", ")
        ),
        vec![
            panel("a) blade vibrations", "time [s]", "tip [mm]", false, tip),
            panel(
                "b) electromagnet currents",
                "time [s]",
                "current [A]",
                false,
                cur,
            ),
        ],
    ))
}

fn responses(
    d: &crate::scenario::design::ControllerDesign,
    freqs: &[f64],
) -> Result<(Vec<f64>, crate::synthesis::LoopResponse), String> {
    let k = FrequencyEvaluator::new(&d.continuous).map_err(|e: ControlError| e.to_string())?;
    let mag = freqs
        .iter()
        .map(|f| db(k.response_siso(f * std::f64::consts::TAU, 0, 0).norm()))
        .collect();
    let r = d
        .loop_response(freqs)
        .map_err(|e: SynthesisError| e.to_string())?;
    Ok((mag, r))
}

fn mixed(
    preset: &str,
    design_n: u8,
) -> Result<std::sync::Arc<crate::scenario::design::ControllerDesign>, String> {
    let sc = Scenario::preset(preset)
        .map_err(|e| e.to_string())?
        .with_controller(&ControllerChoice::of(DesignMethod::Mixed, design_n));
    design(&sc)
        .map_err(|e| e.to_string())?
        .ok_or_else(|| "no controller".to_owned())
}

fn designs_compared(controllers: bool) -> Result<Made, String> {
    let freqs = log_frequencies_hz(1.0, 1000.0, 600);
    let mut series = Vec::new();
    let mut ours = Vec::new();
    for n in 1..=3 {
        // Design-1 with the preset's calibrated weights, 2 and 3 with their defaults.
        let d = mixed("mr-patch-h2hinf", n)?;
        let (k, r) = responses(&d, &freqs)?;
        if n == 1 && !controllers {
            series.push(line("open loop", freqs.clone(), r.open_mag_db.clone()));
        }
        ours.push(format!(
            "Design-{n} modes 1 / 2 {:.2} / {:.2} dB",
            d.gain_reduction_db.first().copied().unwrap_or(f64::NAN),
            d.gain_reduction_db.get(1).copied().unwrap_or(f64::NAN)
        ));
        series.push(line(
            format!("Design-{n}"),
            freqs.clone(),
            if controllers { k } else { r.closed_mag_db },
        ));
    }
    let p = if controllers {
        panel(
            "controllers K(s), MR patch",
            "frequency [Hz]",
            "|K| [dB re 1 A/m]",
            true,
            series,
        )
    } else {
        panel(
            "closed loops, MR patch",
            "frequency [Hz]",
            "|T| [dB re 1 m / N]",
            true,
            series,
        )
    };
    Ok((ours.join("; "), vec![p]))
}

fn weights_vs_delta_m(preset: &str) -> Result<Made, String> {
    let d = mixed(preset, 1)?;
    let freqs = log_frequencies_hz(0.5, 1000.0, 1500);
    let r = d.loop_response(&freqs).map_err(|e| e.to_string())?;
    let cover = d.delta_m_cover().map_err(|e| e.to_string())?;
    let ours = match cover {
        Some(c) => format!(
            "worst |Delta_m| / |W1|: design band {:.3} at {:.0} Hz ({}), full band {:.0} at {:.0} Hz ({})",
            c.design_band.worst_ratio,
            c.design_band.worst_at_hz,
            if c.design_band.holds {
                "(4.8) holds"
            } else {
                "(4.8) fails"
            },
            c.full_band.worst_ratio,
            c.full_band.worst_at_hz,
            if c.full_band.holds { "holds" } else { "fails" }
        ),
        None => "no robust-stability weight".to_owned(),
    };
    Ok((
        ours,
        vec![panel(
            "multiplicative uncertainty (4.7) and the robust-stability weight",
            "frequency [Hz]",
            "magnitude [dB]",
            true,
            vec![
                line("|Delta_m|", freqs.clone(), r.delta_m_db),
                line("|W1|", freqs, r.w1_db),
            ],
        )],
    ))
}

fn controller_and_loop(preset: &str) -> Result<Made, String> {
    let d = mixed(preset, 1)?;
    let freqs = log_frequencies_hz(1.0, 1000.0, 800);
    let (k, r) = responses(&d, &freqs)?;
    Ok((
        format!(
            "Design-1 modes 1 / 2 {:.2} / {:.2} dB on the full-order plant",
            d.gain_reduction_db.first().copied().unwrap_or(f64::NAN),
            d.gain_reduction_db.get(1).copied().unwrap_or(f64::NAN)
        ),
        vec![
            panel(
                "a) the controller",
                "frequency [Hz]",
                "|K| [dB re 1 unit/m]",
                true,
                vec![line("K(s)", freqs.clone(), k)],
            ),
            panel(
                "b) the closed loop",
                "frequency [Hz]",
                "|y/d| [dB re 1 m / N]",
                true,
                vec![
                    line("open loop", freqs.clone(), r.open_mag_db),
                    line("closed loop", freqs, r.closed_mag_db),
                ],
            ),
        ],
    ))
}

fn angle_of_attack() -> Result<Made, ScenarioError> {
    let mut panels = Vec::new();
    let mut ours = Vec::new();
    for (title, aoa) in [("a) 17.2 deg", 17.2), ("b) 19 deg", 19.0)] {
        let mut sc = Scenario::preset("mr-patch-h2hinf")?;
        sc.load.aoa_deg = aoa;
        sc.schedule = Schedule::Off;
        sc.duration_s = 20.0;
        let (s, _) = samples_of(&sc)?;
        let kept: Vec<&StepOutput> = s.iter().filter(|o| o.t_s >= 9.0).collect();
        ours.push(format!(
            "{aoa} deg: tip RMS {:.3} mm",
            rms(kept.iter().map(|o| o.tip_uncontrolled_m)) * 1e3
        ));
        panels.push(panel(
            title,
            "time [s]",
            "tip [mm]",
            false,
            vec![line(
                "uncontrolled tip",
                decimated(&s, 4000).map(|o| o.t_s).collect(),
                decimated(&s, 4000)
                    .map(|o| o.tip_uncontrolled_m * 1e3)
                    .collect(),
            )],
        ));
    }
    Ok((
        format!("MR patch, 10 m/s, no control: {}", ours.join(", ")),
        panels,
    ))
}

fn spectra(preset: &str) -> Result<Made, ScenarioError> {
    let mut sc = Scenario::preset(preset)?;
    sc.duration_s = SPECTRUM_S;
    sc.schedule = Schedule::Continuous { start_s: 1.0 };
    let (s, _) = samples_of(&sc)?;
    let rate = sc.rates.record_hz;
    let kept: Vec<&StepOutput> = s.iter().filter(|o| o.t_s >= 5.0).collect();
    let load: Vec<f64> = kept.iter().map(|o| o.load_force_n).collect();
    let hc = transfer_h1(
        &load,
        &kept.iter().map(|o| o.tip_m).collect::<Vec<_>>(),
        rate,
        16_384,
    );
    let hu = transfer_h1(
        &load,
        &kept
            .iter()
            .map(|o| o.tip_uncontrolled_m)
            .collect::<Vec<_>>(),
        rate,
        16_384,
    );
    // the modes of the plant the engine runs (with the bias's negative stiffness)
    let modes_hz: Vec<f64> = natural_frequencies_rad_s(&design_plant(&sc)?.full.a)
        .map_err(|e| ScenarioError::Invalid(format!("modes: {e}")))?
        .iter()
        .map(|w| w / std::f64::consts::TAU)
        .collect();
    let red: Vec<String> = modes_hz
        .iter()
        .take(2)
        .enumerate()
        .map(|(k, &f)| {
            let r = mode_reduction_db(&hu, &hc, f);
            format!("mode {} ({f:.2} Hz) {r:.2} dB", k + 1)
        })
        .collect();
    let keep = |h: &crate::sim::spectrum::Psd, f_max: f64| -> (Vec<f64>, Vec<f64>) {
        h.freq_hz
            .iter()
            .zip(&h.density)
            .filter(|(f, _)| **f > 0.0 && **f <= f_max)
            .map(|(f, d)| (*f, 10.0 * d.max(1e-300).log10()))
            .unzip()
    };
    let pan = |title: &str, f_max: f64| {
        let (fu, du) = keep(&hu, f_max);
        let (fc, dc) = keep(&hc, f_max);
        panel(
            title,
            "frequency [Hz]",
            "|tip / load| [dB re 1 m / N]",
            title.starts_with("a)"),
            vec![line("uncontrolled", fu, du), line("controlled", fc, dc)],
        )
    };
    let f2 = modes_hz.get(1).copied().unwrap_or(50.0);
    Ok((
        format!(
            "{preset}: H1 of tip over load from the running simulation ({} s, seed {}): {}",
            SPECTRUM_S,
            sc.seed,
            red.join(", ")
        ),
        vec![
            pan("a) full system", 400.0),
            pan("b) first two modes", 1.3 * f2),
        ],
    ))
}

#[derive(Clone, Copy, PartialEq)]
enum Output {
    Tip,
    Input,
}

/// The run of `preset` with control on from [`SWITCH_ON_S`] (continuous) or its repeated
/// preset's cycle.
fn history_run(preset: &str, repeated: bool) -> Result<(Vec<StepOutput>, Scenario), ScenarioError> {
    let base = Scenario::preset(preset)?;
    let mut sc = if repeated {
        base.with_repeated_control(2.0, 2.0)
    } else {
        base
    };
    sc.schedule = match sc.schedule {
        Schedule::Repeated { on_s, off_s, .. } => Schedule::Repeated {
            start_s: SWITCH_ON_S,
            on_s,
            off_s,
        },
        _ => Schedule::Continuous {
            start_s: SWITCH_ON_S,
        },
    };
    sc.duration_s = if repeated {
        SWITCH_ON_S + REPEATED_S
    } else {
        TIME_HISTORY_S
    };
    let (s, _) = samples_of(&sc)?;
    Ok((s, sc))
}

fn input_of(sc: &Scenario) -> (&'static str, fn(&StepOutput) -> f64) {
    match sc.actuator {
        ActuatorSection::Pzt { .. } => ("PZT voltage [V]", |o| o.voltage_v),
        _ => ("coil current [A]", |o| o.coil_current_a),
    }
}

fn history_panel(title: &str, s: &[StepOutput], sc: &Scenario, out: Output) -> Panel {
    let t: Vec<f64> = decimated(s, 6000).map(|o| o.t_s).collect();
    match out {
        Output::Tip => panel(
            title,
            "time [s]",
            "tip [mm]",
            false,
            vec![
                line(
                    "uncontrolled twin",
                    t.clone(),
                    decimated(s, 6000)
                        .map(|o| o.tip_uncontrolled_m * 1e3)
                        .collect(),
                ),
                line(
                    "controlled",
                    t,
                    decimated(s, 6000).map(|o| o.tip_m * 1e3).collect(),
                ),
            ],
        ),
        Output::Input => {
            let (label, f) = input_of(sc);
            panel(
                title,
                "time [s]",
                label,
                false,
                vec![line(
                    "control input",
                    t,
                    decimated(s, 6000).map(f).collect(),
                )],
            )
        }
    }
}

fn summary(s: &[StepOutput], sc: &Scenario, repeated: bool) -> String {
    let on: Vec<&StepOutput> = s.iter().filter(|o| o.in_metrics_window).collect();
    let before = rms(s
        .iter()
        .filter(|o| o.t_s < SWITCH_ON_S && o.t_s > 1.0)
        .map(|o| o.tip_m));
    let (label, f) = input_of(sc);
    format!(
        "{}: tip RMS {:.3} mm before control, {:.3} mm with control (twin {:.3} mm, {:.2} dB); input RMS {:.3} {}",
        if repeated { "repeated" } else { "continuous" },
        before * 1e3,
        rms(on.iter().map(|o| o.tip_m)) * 1e3,
        rms(on.iter().map(|o| o.tip_uncontrolled_m)) * 1e3,
        20.0 * (rms(on.iter().map(|o| o.tip_uncontrolled_m))
            / rms(on.iter().map(|o| o.tip_m)).max(f64::MIN_POSITIVE))
        .log10(),
        rms(on.iter().map(|o| f(o))),
        label.split('[').nth(1).unwrap_or("]").trim_end_matches(']')
    )
}

fn time_histories(preset: &str, out: Output) -> Result<Made, ScenarioError> {
    let (c, sc) = history_run(preset, false)?;
    let (r, sr) = history_run(preset, true)?;
    Ok((
        format!(
            "{preset}: {}; {}",
            summary(&c, &sc, false),
            summary(&r, &sr, true)
        ),
        vec![
            history_panel("a) continuous control", &c, &sc, out),
            history_panel("b) repeated control", &r, &sr, out),
        ],
    ))
}

fn single_history(preset: &str, repeated: bool, out: Output) -> Result<Made, ScenarioError> {
    let (s, sc) = history_run(preset, repeated)?;
    let title = if repeated {
        "repeated control"
    } else {
        "continuous control"
    };
    Ok((
        format!("{preset}: {}", summary(&s, &sc, repeated)),
        vec![history_panel(title, &s, &sc, out)],
    ))
}

fn continuous_and_zoom(preset: &str) -> Result<Made, ScenarioError> {
    let (s, sc) = history_run(preset, false)?;
    let zoom: Vec<StepOutput> = s
        .iter()
        .filter(|o| o.t_s >= SWITCH_ON_S + 4.0 && o.t_s <= SWITCH_ON_S + 6.0)
        .copied()
        .collect();
    Ok((
        format!("{preset}: {}", summary(&s, &sc, false)),
        vec![
            history_panel("a) continuous control", &s, &sc, Output::Tip),
            history_panel("b) small time range (2 s)", &zoom, &sc, Output::Tip),
        ],
    ))
}

fn added_mass(preset: &str) -> Result<Made, ScenarioError> {
    let (s, sc) = history_run(preset, false)?;
    Ok((
        format!(
            "{preset} (the nominal controller on the heavier blade): {}",
            summary(&s, &sc, false)
        ),
        vec![history_panel("continuous control", &s, &sc, Output::Tip)],
    ))
}

/// The 30 s repeated run of Table 5.4 ([`power_run_scenario`], as `reproduce`).
fn power_run(preset: &str) -> Result<(Vec<StepOutput>, f64), ScenarioError> {
    let run = power_run_scenario(preset, REPEATED_S)?.run(Recording::Full)?;
    let mean = run.recorder.metrics().mean_power_w;
    Ok((run.recorder.samples().copied().collect(), mean))
}

fn power_trace(preset: &str) -> Result<Made, ScenarioError> {
    let (s, mean) = power_run(preset)?;
    let sc = Scenario::preset(preset)?;
    let law = match sc.actuator {
        ActuatorSection::Pzt { .. } => "pi f C V^2 (5.10) of the voltage about the 150 V offset",
        _ => "I^2 R (5.9) of the total current",
    };
    Ok((
        format!("{preset}: {law}, mean {mean:.4} W over {REPEATED_S} s of repeated control"),
        vec![panel(
            "instantaneous power",
            "time [s]",
            "power [W]",
            false,
            vec![line(
                "power",
                decimated(&s, 6000).map(|o| o.t_s).collect(),
                decimated(&s, 6000).map(|o| o.power_w).collect(),
            )],
        )],
    ))
}

fn power_totals() -> Result<Made, ScenarioError> {
    let (_, mr) = power_run("mr-patch-h2hinf")?;
    let (_, pzt) = power_run("pzt-patch-h2hinf")?;
    let mut p = panel(
        "total power, 30 s repeated control",
        "actuator",
        "mean power [W]",
        false,
        vec![
            line("MR patch, ours", vec![0.0], vec![mr]),
            line("MR patch, thesis", vec![1.0], vec![6.31]),
            line("PZT patch, ours", vec![2.0], vec![pzt]),
            line("PZT patch, thesis", vec![3.0], vec![2.26]),
        ],
    );
    p.bars = true;
    Ok((
        format!(
            "MR patch {mr:.3} W (thesis 6.31 W), PZT patch {pzt:.5} W (thesis 2.26 W); docs/model.md §8 reads both"
        ),
        vec![p],
    ))
}
