//! User configuration of the blade ([`BladeSpec`]) and the distribution of mass and stiffness
//! along the blade that both models are built from ([`Structure`]).

use std::fmt;
use std::str::FromStr;

use serde::{Deserialize, Serialize};

use super::BladeError;
use super::params::{BladeParams, ParamSet, ParseNameError};
use crate::validate::check_range;

/// The four blade configurations of the thesis.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum BladeConfig {
    /// The hollow aluminium blade (Table 2.1, "Hollow").
    #[default]
    Hollow,
    /// Filled with 87 mL of MRF-122EG (section 3.2): the fluid adds mass only (section 1.2),
    /// optionally the G* term ([`BladeSpec::include_g_star`]).
    #[serde(alias = "mr_filled")]
    MrFilled,
    /// Hollow blade with the 7 mL MRF-132DG patch (section 3.1): its mass over its length.
    #[serde(alias = "mr_patch")]
    MrPatch,
    /// Hollow blade with the P-876.A12 PZT patch (section 5.3): its mass and bending
    /// stiffness over its active length.
    #[serde(alias = "pzt_patch")]
    PztPatch,
}

impl BladeConfig {
    /// Every configuration.
    pub const ALL: [BladeConfig; 4] = [
        BladeConfig::Hollow,
        BladeConfig::MrFilled,
        BladeConfig::MrPatch,
        BladeConfig::PztPatch,
    ];

    /// The name used in configuration files and on the command line.
    pub fn as_str(self) -> &'static str {
        match self {
            BladeConfig::Hollow => "hollow",
            BladeConfig::MrFilled => "mr-filled",
            BladeConfig::MrPatch => "mr-patch",
            BladeConfig::PztPatch => "pzt-patch",
        }
    }
}

impl fmt::Display for BladeConfig {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

impl FromStr for BladeConfig {
    type Err = ParseNameError;
    /// The ids of [`BladeConfig::as_str`]; the old snake_case ids (`mr_filled`) still read.
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let kebab = s.replace('_', "-");
        BladeConfig::ALL
            .into_iter()
            .find(|p| p.as_str() == kebab)
            .ok_or_else(|| ParseNameError {
                what: "blade",
                given: s.to_owned(),
                allowed: BladeConfig::ALL.map(BladeConfig::as_str).join(", "),
            })
    }
}

/// Rayleigh damping C = chi M + gamma K (thesis eq 2.46). In modal coordinates it is exactly
/// diagonal: zeta_n = chi / (2 omega_n) + gamma omega_n / 2.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case", deny_unknown_fields)]
pub struct RayleighDamping {
    /// Mass-proportional coefficient chi, 1/s.
    pub chi_1_s: f64,
    /// Stiffness-proportional coefficient gamma, s.
    pub gamma_s: f64,
}

impl RayleighDamping {
    /// Damping ratio of a mode of angular frequency `omega_rad_s`.
    pub fn zeta(&self, omega_rad_s: f64) -> f64 {
        0.5 * self.chi_1_s / omega_rad_s + 0.5 * self.gamma_s * omega_rad_s
    }
}

/// A translational spring to ground at one point of the blade. Negative stiffness models the
/// linearised electromagnet (-K_w, eq 3.2; docs/model.md §1 on eq 2.42).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case", deny_unknown_fields)]
pub struct PointSpring {
    /// Position along the blade, m.
    pub position_m: f64,
    /// Stiffness, N/m (negative: a force pulling away from the rest position).
    pub stiffness_n_m: f64,
}

/// Everything the user chooses about the blade.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, rename_all = "kebab-case", deny_unknown_fields)]
pub struct BladeSpec {
    /// Blade configuration.
    pub config: BladeConfig,
    /// Parameter set (default: calibrated).
    pub params: ParamSet,
    /// Added point mass as a ratio of the aluminium blade's own mass mu_h L (the thesis's
    /// robustness tests use 0.12 and 0.06). Default 0. Its rotary inertia is neglected.
    pub point_mass_ratio: f64,
    /// Position of the point mass, m; `None` is the tip.
    pub point_mass_position_m: Option<f64>,
    /// Modal damping ratio of every mode (default 0.01; assumed, docs/model.md §1: not given in
    /// the thesis, 0.3 to 1 % hollow and 1 to 2 % filled are plausible).
    pub damping_ratio: f64,
    /// Per-mode damping ratios (mode 1 first), overriding `damping_ratio` for those modes.
    pub damping_ratios: Option<Vec<f64>>,
    /// Rayleigh damping (eq 2.46); when given it replaces the modal damping ratios.
    pub rayleigh: Option<RayleighDamping>,
    /// Include the MR fluid's complex shear modulus G* (eqs 2.2 to 2.18; docs/model.md §1). The
    /// thesis's rotation-free equation (2.4) then reads mu w_tt + EI w'''' - G* b h w'' = f:
    /// the fluid layer acts like an axial tension G* b h (N) stiffening the blade; its
    /// imaginary part adds damping. Off by default: the measured frequencies (Table 2.1) show
    /// mass loading only.
    pub include_g_star: bool,
    /// Override of the patch position, m: the centre of the MR patch or the start of the PZT
    /// active area (defaults in [`BladeParams`]).
    pub patch_position_m: Option<f64>,
    /// Extra point springs (e.g. the linearised magnet, negative).
    pub point_springs: Vec<PointSpring>,
}

impl Default for BladeSpec {
    fn default() -> Self {
        Self::new(BladeConfig::Hollow, ParamSet::Calibrated)
    }
}

/// Largest accepted point-mass ratio.
pub const MAX_POINT_MASS_RATIO: f64 = 5.0;

impl BladeSpec {
    /// A blade with defaults: no point mass, 1 % damping, no G*, thesis patch positions.
    pub fn new(config: BladeConfig, params: ParamSet) -> Self {
        Self {
            config,
            params,
            point_mass_ratio: 0.0,
            point_mass_position_m: None,
            damping_ratio: 0.01,
            damping_ratios: None,
            rayleigh: None,
            include_g_star: false,
            patch_position_m: None,
            point_springs: Vec::new(),
        }
    }

    /// The same blade with a point mass of `ratio` x blade mass at the tip.
    pub fn with_tip_mass_ratio(mut self, ratio: f64) -> Self {
        self.point_mass_ratio = ratio;
        self.point_mass_position_m = None;
        self
    }

    /// The parameters of the active set, with the patch position override applied.
    pub fn parameters(&self) -> BladeParams {
        let mut p = BladeParams::for_set(self.params);
        if let Some(x) = self.patch_position_m {
            match self.config {
                BladeConfig::MrPatch => p.mr_patch.center_m = x,
                BladeConfig::PztPatch => p.pzt_patch.start_m = x,
                BladeConfig::Hollow | BladeConfig::MrFilled => {}
            }
        }
        p
    }

    /// The point mass, kg.
    pub fn point_mass_kg(&self) -> f64 {
        self.point_mass_ratio * self.parameters().blade_mass_kg()
    }

    /// Position of the point mass, m.
    pub fn point_mass_at_m(&self) -> f64 {
        self.point_mass_position_m
            .unwrap_or(self.parameters().length_m)
    }

    /// Damping ratio of mode `mode` (0-based) with angular frequency `omega_rad_s`.
    pub fn zeta(&self, mode: usize, omega_rad_s: f64) -> f64 {
        if let Some(r) = self.rayleigh {
            return r.zeta(omega_rad_s);
        }
        self.damping_ratios
            .as_ref()
            .and_then(|z| z.get(mode).copied())
            .unwrap_or(self.damping_ratio)
    }

    /// Checks every field; the error names the field, its value and the allowed range.
    pub fn validate(&self) -> Result<(), BladeError> {
        let p = BladeParams::for_set(self.params);
        let l = p.length_m;
        check_range(
            "point_mass_ratio",
            self.point_mass_ratio,
            0.0,
            MAX_POINT_MASS_RATIO,
            "",
        )?;
        if let Some(x) = self.point_mass_position_m {
            check_range("point_mass_position_m", x, 0.0, l, "m")?;
        }
        check_range("damping_ratio", self.damping_ratio, 0.0, 0.99, "")?;
        if let Some(z) = &self.damping_ratios {
            for (i, v) in z.iter().enumerate() {
                check_range(&format!("damping_ratios[{i}]"), *v, 0.0, 0.99, "")?;
            }
        }
        if let Some(r) = self.rayleigh {
            check_range("rayleigh.chi_1_s", r.chi_1_s, 0.0, 1.0e3, "1/s")?;
            check_range("rayleigh.gamma_s", r.gamma_s, 0.0, 1.0e-2, "s")?;
        }
        if let Some(x) = self.patch_position_m {
            match self.config {
                BladeConfig::MrPatch => {
                    let half = 0.5 * p.mr_patch.length_m();
                    check_range("patch_position_m", x, half, l - half, "m")?;
                }
                BladeConfig::PztPatch => {
                    check_range("patch_position_m", x, 0.0, l - p.pzt_patch.length_m, "m")?;
                }
                BladeConfig::Hollow | BladeConfig::MrFilled => {}
            }
        }
        for (i, s) in self.point_springs.iter().enumerate() {
            check_range(
                &format!("point_springs[{i}].position_m"),
                s.position_m,
                0.0,
                l,
                "m",
            )?;
            check_range(
                &format!("point_springs[{i}].stiffness_n_m"),
                s.stiffness_n_m,
                -1.0e7,
                1.0e7,
                "N/m",
            )?;
        }
        Ok(())
    }

    /// The distribution of mass and stiffness along the blade (after [`validate`]).
    ///
    /// [`validate`]: BladeSpec::validate
    pub(crate) fn structure(&self) -> Structure {
        let p = self.parameters();
        let mut s = Structure {
            length_m: p.length_m,
            base_mass_per_length_kg_m: p.mass_per_length_kg_m,
            base_bending_stiffness_n_m2: p.bending_stiffness_n_m2,
            mass_segments: Vec::new(),
            stiffness_segments: Vec::new(),
            tension_segments: Vec::new(),
            point_masses: Vec::new(),
            springs: self
                .point_springs
                .iter()
                .map(|s| (s.position_m, s.stiffness_n_m))
                .collect(),
        };
        let (g_re, g_im) = p.g_star_pa;
        match self.config {
            BladeConfig::Hollow => {}
            BladeConfig::MrFilled => {
                // Uniform over the whole length: folded into the base (keeps the exact modes).
                s.base_mass_per_length_kg_m += p.fluid_mass_per_length_kg_m;
                if self.include_g_star {
                    let bh = p.fluid_layer_width_m * p.fluid_layer_thickness_m;
                    s.tension_segments
                        .push(Segment::new(0.0, p.length_m, (g_re * bh, g_im * bh)));
                }
            }
            BladeConfig::MrPatch => {
                let mr = p.mr_patch;
                let (a, b) = (mr.start_m(), mr.end_m());
                s.mass_segments
                    .push(Segment::new(a, b, (mr.mass_kg() / (b - a), 0.0)));
                if self.include_g_star {
                    let bh = mr.width_m * mr.thickness_m;
                    s.tension_segments
                        .push(Segment::new(a, b, (g_re * bh, g_im * bh)));
                }
            }
            BladeConfig::PztPatch => {
                let pz = p.pzt_patch;
                let (a, b) = (pz.start_m, pz.end_m());
                s.mass_segments
                    .push(Segment::new(a, b, (pz.mass_kg() / (b - a), 0.0)));
                s.stiffness_segments.push(Segment::new(
                    a,
                    b,
                    (pz.bending_stiffness_added_n_m2(&p), 0.0),
                ));
            }
        }
        let m = self.point_mass_kg();
        if m > 0.0 {
            s.point_masses.push((self.point_mass_at_m(), m));
        }
        s
    }
}

/// A quantity (real, imaginary) that is constant on `[start_m, end_m]`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Segment {
    pub start_m: f64,
    pub end_m: f64,
    pub value: (f64, f64),
}

impl Segment {
    fn new(start_m: f64, end_m: f64, value: (f64, f64)) -> Self {
        Self {
            start_m,
            end_m,
            value,
        }
    }

    /// Overlap with `[a, b]`, if any.
    pub fn overlap(&self, a: f64, b: f64) -> Option<(f64, f64)> {
        let (lo, hi) = (self.start_m.max(a), self.end_m.min(b));
        (hi > lo).then_some((lo, hi))
    }
}

/// Mass and stiffness along the blade: a uniform base plus piecewise-constant additions,
/// point masses and point springs.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Structure {
    pub length_m: f64,
    /// Uniform mass per length over the whole blade (aluminium, plus fluid when filled).
    pub base_mass_per_length_kg_m: f64,
    /// Uniform bending stiffness.
    pub base_bending_stiffness_n_m2: f64,
    /// Extra mass per length (kg/m) on segments.
    pub mass_segments: Vec<Segment>,
    /// Extra bending stiffness (N m2) on segments.
    pub stiffness_segments: Vec<Segment>,
    /// Complex "tension" G* b h (N) of the optional G* term on segments.
    pub tension_segments: Vec<Segment>,
    /// (position m, mass kg).
    pub point_masses: Vec<(f64, f64)>,
    /// (position m, stiffness N/m).
    pub springs: Vec<(f64, f64)>,
}

impl Structure {
    /// `true` if the blade is a uniform cantilever (exact modes apply).
    pub fn is_uniform(&self) -> bool {
        self.mass_segments.is_empty()
            && self.stiffness_segments.is_empty()
            && self.tension_segments.is_empty()
            && self.point_masses.is_empty()
            && self.springs.is_empty()
    }

    /// Mass per length at `x_m`, kg/m.
    pub fn mass_per_length_at(&self, x_m: f64) -> f64 {
        self.base_mass_per_length_kg_m
            + self
                .mass_segments
                .iter()
                .filter(|s| x_m >= s.start_m && x_m <= s.end_m)
                .map(|s| s.value.0)
                .sum::<f64>()
    }

    /// Bending stiffness at `x_m`, N m2.
    pub fn bending_stiffness_at(&self, x_m: f64) -> f64 {
        self.base_bending_stiffness_n_m2
            + self
                .stiffness_segments
                .iter()
                .filter(|s| x_m >= s.start_m && x_m <= s.end_m)
                .map(|s| s.value.0)
                .sum::<f64>()
    }

    /// Total moving mass, kg.
    pub fn total_mass_kg(&self) -> f64 {
        self.base_mass_per_length_kg_m * self.length_m
            + self
                .mass_segments
                .iter()
                .map(|s| s.value.0 * (s.end_m - s.start_m))
                .sum::<f64>()
            + self.point_masses.iter().map(|p| p.1).sum::<f64>()
    }

    /// Ends of every segment and point positions inside (0, L), sorted: quadrature breaks.
    pub fn breakpoints(&self) -> Vec<f64> {
        let mut v = vec![0.0, self.length_m];
        for s in self
            .mass_segments
            .iter()
            .chain(&self.stiffness_segments)
            .chain(&self.tension_segments)
        {
            v.push(s.start_m);
            v.push(s.end_m);
        }
        v.retain(|x| *x >= 0.0 && *x <= self.length_m);
        v.sort_by(f64::total_cmp);
        v.dedup_by(|a, b| (*a - *b).abs() < 1e-12);
        v
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn validate_names_field_value_and_range() {
        let mut s = BladeSpec::default().with_tip_mass_ratio(-0.1);
        let e = s.validate().unwrap_err().to_string();
        assert!(
            e.contains("point_mass_ratio = -0.1") && e.contains("allowed 0 to 5"),
            "{e}"
        );
        s.point_mass_ratio = 0.12;
        assert!(s.validate().is_ok());
        s.point_mass_position_m = Some(0.9);
        let e = s.validate().unwrap_err().to_string();
        assert!(e.contains("point_mass_position_m = 0.9"), "{e}");
        s.point_mass_position_m = None;
        s.damping_ratios = Some(vec![0.01, f64::NAN]);
        let e = s.validate().unwrap_err().to_string();
        assert!(e.contains("damping_ratios[1] = NaN"), "{e}");
        let mut p = BladeSpec::new(BladeConfig::PztPatch, ParamSet::Calibrated);
        p.patch_position_m = Some(0.79);
        assert!(p.validate().is_err());
        p.patch_position_m = Some(0.2);
        assert!(p.validate().is_ok());
        assert!((p.parameters().pzt_patch.start_m - 0.2).abs() < 1e-15);
    }

    #[test]
    fn serde_uses_kebab_case_and_rejects_unknown_fields() {
        let s: BladeSpec = serde_json::from_str(
            r#"{"config": "mr-filled", "params": "table-5.2", "point-mass-ratio": 0.06}"#,
        )
        .expect("valid spec");
        assert_eq!(s.config, BladeConfig::MrFilled);
        assert_eq!(s.params, ParamSet::Table52);
        assert_eq!(s.damping_ratio, 0.01);
        assert!(serde_json::from_str::<BladeSpec>(r#"{"config": "hollow", "tip": 1}"#).is_err());
        assert!(serde_json::from_str::<BladeSpec>(r#"{"config": "filled"}"#).is_err());
        let back: BladeSpec =
            serde_json::from_str(&serde_json::to_string(&s).expect("json")).expect("json");
        assert_eq!(back, s);
    }

    #[test]
    fn structure_masses() {
        let p = BladeParams::for_set(ParamSet::Calibrated);
        let filled = BladeSpec::new(BladeConfig::MrFilled, ParamSet::Calibrated).structure();
        assert!((filled.total_mass_kg() - (0.3041 + 0.258_825) * 0.8).abs() < 1e-9);
        let patch = BladeSpec::new(BladeConfig::MrPatch, ParamSet::Calibrated)
            .with_tip_mass_ratio(0.12)
            .structure();
        let expect = p.blade_mass_kg() * 1.12 + p.mr_patch.mass_kg();
        assert!((patch.total_mass_kg() - expect).abs() < 1e-12);
        assert!(!patch.is_uniform());
        let x = p.mr_patch.center_m;
        assert!(patch.mass_per_length_at(x) > patch.mass_per_length_at(0.7));
    }
}
