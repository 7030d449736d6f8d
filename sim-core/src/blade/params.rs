//! Named parameter sets of the blade element. Every number carries its source (thesis equation
//! or table, `docs/model.md`) or says "assumed" and why.

use std::fmt;
use std::str::FromStr;

use serde::{Deserialize, Serialize};

/// Young's modulus of the aluminium blade, Pa (thesis Table 5.2, E_b = 70 GPa).
pub const ALUMINIUM_YOUNGS_MODULUS_PA: f64 = 70.0e9;
/// Density of the aluminium blade, kg/m3 (thesis Table 5.2, rho_b = 2780 kg/m3).
pub const ALUMINIUM_DENSITY_KG_M3: f64 = 2780.0;
/// Free length of the blade, m (thesis Table 5.2, L_b = 0.8 m; docs/model.md §1).
pub const BLADE_LENGTH_M: f64 = 0.8;
/// Width of the equivalent solid rectangle, m (thesis Table 5.2, b_b = 35 mm).
pub const TABLE52_WIDTH_M: f64 = 0.035;
/// Thickness of the equivalent solid rectangle, m (thesis Table 5.2, h_b = 7.4 mm).
pub const TABLE52_THICKNESS_M: f64 = 0.0074;
/// Volume of MRF-122EG filled into the blade, m3 (thesis section 3.2: 87 mL).
pub const FILL_VOLUME_M3: f64 = 87.0e-6;
/// Density of MRF-122EG, kg/m3 (docs/model.md §1: 2.28 to 2.48 g/cm3; the calibrated set uses
/// 2380 kg/m3, the middle of that range).
pub const MRF122EG_DENSITY_KG_M3: f64 = 2380.0;

/// Which parameter set describes the blade.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
pub enum ParamSet {
    /// Calibrated to both columns of thesis Table 2.1 (docs/model.md §1); the default.
    #[default]
    #[serde(rename = "calibrated")]
    Calibrated,
    /// The equivalent solid rectangle of thesis Table 5.2 (b = 35 mm, h = 7.4 mm, rho = 2780,
    /// E = 70 GPa). Reproduces the hollow column of Table 2.1, not the MR-filled one.
    #[serde(rename = "table-5-2", alias = "table-5.2", alias = "table_5_2")]
    Table52,
}

impl ParamSet {
    /// Every parameter set.
    pub const ALL: [ParamSet; 2] = [ParamSet::Calibrated, ParamSet::Table52];

    /// The name used in configuration files and on the command line.
    pub fn as_str(self) -> &'static str {
        match self {
            ParamSet::Calibrated => "calibrated",
            ParamSet::Table52 => "table-5-2",
        }
    }

    /// A one-line description for the user ("which parameter set is active").
    pub fn description(self) -> &'static str {
        match self {
            ParamSet::Calibrated => {
                "calibrated to thesis Table 2.1 (EI = 35.65 N m2, mu = 0.3041 kg/m, docs/model.md §1)"
            }
            ParamSet::Table52 => {
                "thesis Table 5.2 solid rectangle (35 x 7.4 mm, 2780 kg/m3, 70 GPa)"
            }
        }
    }
}

impl fmt::Display for ParamSet {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

/// Error of parsing a [`ParamSet`] or a [`BladeConfig`](super::BladeConfig) name.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("unknown {what} '{given}': expected one of {allowed}")]
pub struct ParseNameError {
    /// What was being parsed ("parameter set", "blade").
    pub what: &'static str,
    /// The given text.
    pub given: String,
    /// The allowed names, comma separated.
    pub allowed: String,
}

impl FromStr for ParamSet {
    type Err = ParseNameError;
    /// The ids of [`ParamSet::as_str`]; the old `table-5.2` and `table_5_2` still read.
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let s = if s == "table-5.2" || s == "table_5_2" {
            "table-5-2"
        } else {
            s
        };
        ParamSet::ALL
            .into_iter()
            .find(|p| p.as_str() == s)
            .ok_or_else(|| ParseNameError {
                what: "parameter set",
                given: s.to_owned(),
                allowed: ParamSet::ALL.map(ParamSet::as_str).join(", "),
            })
    }
}

/// The MR fluid patch of thesis section 3.1 (a plastic bag of MRF-132DG taped on the blade).
/// Only its mass enters the structural model (no field acts on the fluid in modal analysis).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case", deny_unknown_fields)]
pub struct MrPatchParams {
    /// Fluid volume, m3 (thesis section 3.1: 7 mL).
    pub volume_m3: f64,
    /// Density of MRF-132DG, kg/m3 (Lord datasheet about 3.09 g/cm3; the thesis gives none).
    pub density_kg_m3: f64,
    /// Average filled thickness, m (thesis section 3.1: 4.6 mm).
    pub thickness_m: f64,
    /// Width, m. Assumed equal to the blade width of Table 5.2 (35 mm): the thesis says the
    /// width "is decided according to the width of the blade" (section 3.1).
    pub width_m: f64,
    /// Centre of the patch along the blade, m. Assumed: node 2 of the thesis's seven-element
    /// model, x = 2 L / 7 = 0.229 m, where eq (2.36) applies the patch force f_MR_patch (the
    /// figures that would show the real position were not preserved).
    pub center_m: f64,
}

impl MrPatchParams {
    /// The thesis's MR patch (see field docs for sources).
    pub fn thesis() -> Self {
        Self {
            volume_m3: 7.0e-6,
            density_kg_m3: 3090.0,
            thickness_m: 0.0046,
            width_m: TABLE52_WIDTH_M,
            center_m: 2.0 * BLADE_LENGTH_M / 7.0,
        }
    }

    /// Fluid mass, kg (volume x density; the plastic bag's mass is neglected, assumed small).
    pub fn mass_kg(&self) -> f64 {
        self.volume_m3 * self.density_kg_m3
    }

    /// Length along the blade, m: volume / (thickness x width) = 43.5 mm for the thesis patch.
    pub fn length_m(&self) -> f64 {
        self.volume_m3 / (self.thickness_m * self.width_m)
    }

    /// Start of the patch, m.
    pub fn start_m(&self) -> f64 {
        self.center_m - 0.5 * self.length_m()
    }

    /// End of the patch, m.
    pub fn end_m(&self) -> f64 {
        self.center_m + 0.5 * self.length_m()
    }
}

/// The PZT patch (PI DuraAct P-876.A12, module 61 x 35 x 0.5 mm, thesis section 5.3.4) with
/// the active-layer data of thesis Table 5.2. Its mass and bending stiffness are spread
/// uniformly over the active length.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case", deny_unknown_fields)]
pub struct PztPatchParams {
    /// Active length, m (thesis Table 5.2, L_p = 0.050 m).
    pub length_m: f64,
    /// Active width, m (thesis Table 5.2, b_p = 0.030 m).
    pub width_m: f64,
    /// Thickness, m (thesis Table 5.2, h_p = 0.0005 m).
    pub thickness_m: f64,
    /// Density, kg/m3 (thesis Table 5.2, rho_p = 7800 kg/m3).
    pub density_kg_m3: f64,
    /// Young's modulus, Pa. Table 5.2 prints 6.2 GPa, which is probably 62 GPa (PIC255 with
    /// d31 = -1.8e-10 C/N, docs/model.md §2); 62 GPa is used.
    pub youngs_modulus_pa: f64,
    /// Start of the active area along the blade, m. Assumed 10 mm from the clamp: the thesis
    /// places the patch near the root (the figures were not preserved), where the bending
    /// strain of modes 1 and 2 is largest.
    pub start_m: f64,
}

impl PztPatchParams {
    /// The thesis's PZT patch (see field docs for sources).
    pub fn thesis() -> Self {
        Self {
            length_m: 0.050,
            width_m: 0.030,
            thickness_m: 0.0005,
            density_kg_m3: 7800.0,
            youngs_modulus_pa: 62.0e9,
            start_m: 0.010,
        }
    }

    /// End of the active area, m.
    pub fn end_m(&self) -> f64 {
        self.start_m + self.length_m
    }

    /// Patch mass, kg: rho_p L_p b_p h_p = 5.85 g (Table 5.2 data; the module's polymer
    /// casing is not counted).
    pub fn mass_kg(&self) -> f64 {
        self.density_kg_m3 * self.length_m * self.width_m * self.thickness_m
    }

    /// Distance of the patch mid-plane from the blade's neutral axis, m: the blade's half
    /// thickness plus half the patch (bond layer neglected).
    pub fn offset_m(&self, blade: &BladeParams) -> f64 {
        blade.half_thickness_m + 0.5 * self.thickness_m
    }

    /// Bending stiffness the bonded patch adds over its length, N m2: composite beam of the
    /// blade (EA_b, EI_b) and the patch (EA_p = E_p b_p h_p at offset d), with the neutral-axis
    /// shift: dEI = E_p b_p h_p^3 / 12 + d^2 EA_b EA_p / (EA_b + EA_p).
    pub fn bending_stiffness_added_n_m2(&self, blade: &BladeParams) -> f64 {
        let ea_p = self.youngs_modulus_pa * self.width_m * self.thickness_m;
        let ea_b = blade.axial_stiffness_n;
        let d = self.offset_m(blade);
        self.youngs_modulus_pa * self.width_m * self.thickness_m.powi(3) / 12.0
            + d * d * ea_b * ea_p / (ea_b + ea_p)
    }
}

/// The structural parameters of one parameter set.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case", deny_unknown_fields)]
pub struct BladeParams {
    /// Which set these are.
    pub set: ParamSet,
    /// Free length, m (Table 5.2: 0.8 m).
    pub length_m: f64,
    /// Bending stiffness EI of the hollow blade, N m2. Calibrated: 35.65 (docs/model.md §1);
    /// Table 5.2: E b h^3 / 12 = 82.73.
    pub bending_stiffness_n_m2: f64,
    /// Mass per length of the aluminium blade, kg/m. Calibrated: 0.3041 (docs/model.md §1,
    /// 0.243 kg); Table 5.2: rho b h = 0.7200 (0.576 kg).
    pub mass_per_length_kg_m: f64,
    /// Mass per length added by the 87 mL MRF-122EG fill, kg/m: 87 mL x 2380 kg/m3 / 0.8 m =
    /// 0.2588 (docs/model.md §1; the same fluid in both sets).
    pub fluid_mass_per_length_kg_m: f64,
    /// Axial stiffness EA of the blade, N (only for the PZT patch's neutral-axis shift).
    /// Table 5.2: E b h. Calibrated: assumed aluminium (70 GPa, 2780 kg/m3) with the area that
    /// gives mu_h, A = mu_h / rho = 1.094e-4 m2.
    pub axial_stiffness_n: f64,
    /// Distance from the neutral axis to the surface the patches sit on, m. Table 5.2: h / 2 =
    /// 3.7 mm. Calibrated: assumed the same (the hollow profile's thickness is not given).
    pub half_thickness_m: f64,
    /// Width of the fluid layer for the optional G* term, m (assumed: Table 5.2 width 35 mm).
    pub fluid_layer_width_m: f64,
    /// Thickness of the fluid layer for the optional G* term, m (assumed: 87 mL spread over
    /// 0.8 m x 35 mm, 3.1 mm).
    pub fluid_layer_thickness_m: f64,
    /// Complex shear modulus of the MR fluid at zero field, (real, imaginary) Pa (thesis,
    /// text after eq 2.18: G* = 6.125e5 + 63773.5 i Pa).
    pub g_star_pa: (f64, f64),
    /// The MR patch.
    pub mr_patch: MrPatchParams,
    /// The PZT patch.
    pub pzt_patch: PztPatchParams,
}

impl BladeParams {
    /// The parameters of a named set.
    pub fn for_set(set: ParamSet) -> Self {
        let fluid_mass_per_length_kg_m = FILL_VOLUME_M3 * MRF122EG_DENSITY_KG_M3 / BLADE_LENGTH_M;
        let (ei, mu, ea) = match set {
            ParamSet::Calibrated => {
                let mu = 0.3041;
                (
                    35.65,
                    mu,
                    ALUMINIUM_YOUNGS_MODULUS_PA * mu / ALUMINIUM_DENSITY_KG_M3,
                )
            }
            ParamSet::Table52 => {
                let (b, h) = (TABLE52_WIDTH_M, TABLE52_THICKNESS_M);
                (
                    ALUMINIUM_YOUNGS_MODULUS_PA * b * h.powi(3) / 12.0,
                    ALUMINIUM_DENSITY_KG_M3 * b * h,
                    ALUMINIUM_YOUNGS_MODULUS_PA * b * h,
                )
            }
        };
        Self {
            set,
            length_m: BLADE_LENGTH_M,
            bending_stiffness_n_m2: ei,
            mass_per_length_kg_m: mu,
            fluid_mass_per_length_kg_m,
            axial_stiffness_n: ea,
            half_thickness_m: 0.5 * TABLE52_THICKNESS_M,
            fluid_layer_width_m: TABLE52_WIDTH_M,
            fluid_layer_thickness_m: FILL_VOLUME_M3 / (BLADE_LENGTH_M * TABLE52_WIDTH_M),
            g_star_pa: (6.125e5, 63773.5),
            mr_patch: MrPatchParams::thesis(),
            pzt_patch: PztPatchParams::thesis(),
        }
    }

    /// Mass of the aluminium blade alone, kg (mu_h L): the reference of the point-mass ratio.
    pub fn blade_mass_kg(&self) -> f64 {
        self.mass_per_length_kg_m * self.length_m
    }

    /// Mass of the 87 mL fluid fill, kg.
    pub fn fluid_mass_kg(&self) -> f64 {
        self.fluid_mass_per_length_kg_m * self.length_m
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn table52_numbers() {
        let p = BladeParams::for_set(ParamSet::Table52);
        assert!((p.bending_stiffness_n_m2 - 82.7329).abs() < 1e-3);
        assert!((p.mass_per_length_kg_m - 0.72002).abs() < 1e-5);
        assert!((p.fluid_mass_per_length_kg_m - 0.258825).abs() < 1e-6);
    }

    #[test]
    fn patch_numbers() {
        let mr = MrPatchParams::thesis();
        assert!((mr.mass_kg() - 0.02163).abs() < 1e-5);
        assert!((mr.length_m() - 0.043478).abs() < 1e-5);
        let pzt = PztPatchParams::thesis();
        assert!((pzt.mass_kg() - 0.00585).abs() < 1e-9);
        let p = BladeParams::for_set(ParamSet::Table52);
        // Thin-patch limit: EA_p d^2 (1 - EA_p / EA_b) roughly.
        let d = 0.0037 + 0.00025;
        let ea_p = 62e9 * 0.03 * 0.0005;
        let dei = pzt.bending_stiffness_added_n_m2(&p);
        assert!(dei < ea_p * d * d && dei > 0.9 * ea_p * d * d, "{dei}");
    }

    #[test]
    fn names_round_trip() {
        for s in ParamSet::ALL {
            assert_eq!(s.as_str().parse::<ParamSet>(), Ok(s));
            let json = serde_json::to_string(&s).expect("json");
            assert_eq!(json, format!("\"{}\"", s.as_str()));
        }
        let err = "table52".parse::<ParamSet>().unwrap_err();
        assert!(err.to_string().contains("calibrated, table-5-2"), "{err}");
        assert_eq!("table-5.2".parse::<ParamSet>(), Ok(ParamSet::Table52));
        assert_eq!("table_5_2".parse::<ParamSet>(), Ok(ParamSet::Table52));
    }
}
