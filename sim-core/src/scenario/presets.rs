//! The presets shipped in `assets/presets/` (thesis chapter 5) and what the thesis reports for
//! them (Tables 5.1, 5.3, 5.5 and section 5.6.6).

use crate::blade::BladeConfig;
use crate::synthesis::DesignMethod;

macro_rules! presets {
    ($($name:literal),* $(,)?) => {
        /// Names of the presets shipped in `assets/presets/`.
        const PRESET_NAMES: &[&str] = &[$($name),*];

        /// The JSON text of a shipped preset.
        pub(crate) fn preset_text(name: &str) -> Option<&'static str> {
            match name {
                $($name => Some(include_str!(concat!("../../../assets/presets/", $name, ".json"))),)*
                _ => None,
            }
        }
    };
}

presets!(
    "reference",
    "mr-patch-h2hinf",
    "mr-patch-h2hinf-aoa19",
    "mr-patch-h2hinf-added-mass",
    "pzt-patch-h2hinf",
    "pzt-patch-h2hinf-aoa19",
    "pzt-patch-h2hinf-added-mass",
    "mr-filled-h2hinf",
    "mr-filled-h2hinf-aoa19",
    "mr-filled-h2hinf-added-mass",
    "mr-filled-switching-lqg",
    "mr-filled-switching-lqg-15ms",
    "mr-filled-switching-lqg-aoa19",
    "mr-filled-switching-lqg-added-mass",
    "mr-patch-h2hinf-repeated",
    "pzt-patch-h2hinf-repeated",
    "mr-filled-h2hinf-repeated",
    "mr-filled-switching-lqg-repeated",
);

/// Names of the shipped presets.
pub fn preset_names() -> &'static [&'static str] {
    PRESET_NAMES
}

/// The nominal thesis design of each actuated blade: the preset every other preset and the
/// app's runs of that blade start from (`-aoa19`, `-added-mass`, `-15ms`, `-repeated` are its
/// variants).
pub fn base_preset(blade: BladeConfig) -> &'static str {
    match blade {
        BladeConfig::Hollow | BladeConfig::MrPatch => "mr-patch-h2hinf",
        BladeConfig::MrFilled => "mr-filled-h2hinf",
        BladeConfig::PztPatch => "pzt-patch-h2hinf",
    }
}

/// The repeated-control run of Table 5.4 for `preset` (its `-repeated` preset, 2 s on / 2 s
/// off, assumed) lasting `seconds`, the cycle from 0 s: the thesis's run is 30 s of repeated
/// control, not the preset's 8 s of uncontrolled start. `reproduce` and the figures run it.
pub fn power_run_scenario(
    preset: &str,
    seconds: f64,
) -> Result<super::Scenario, super::ScenarioError> {
    let mut sc = super::Scenario::preset(&format!("{preset}-repeated"))?;
    sc.duration_s = seconds;
    if let crate::sim::Schedule::Repeated { start_s, .. } = &mut sc.schedule {
        *start_s = 0.0;
    }
    Ok(sc)
}

/// A closed-loop result the thesis reports: the gain reduction at modes 1 and 2.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ThesisReduction {
    /// Where the thesis gives it.
    pub table: &'static str,
    /// What was controlled, and how.
    pub what: &'static str,
    /// The nominal preset of that experiment.
    pub preset: &'static str,
    /// The thesis's controller there.
    pub method: DesignMethod,
    /// Gain reduction at modes 1 and 2, dB.
    pub reduction_db: [f64; 2],
}

/// The thesis's closed-loop gain reductions: Table 5.1 (MR patch), Table 5.3 (PZT patch; it
/// repeats the MR patch's figures for comparison), Table 5.5 (MR-filled blade), section 5.6.6
/// (switching LQG, MR-filled blade).
pub const THESIS_REDUCTIONS: [ThesisReduction; 4] = [
    ThesisReduction {
        table: "5.1/5.3",
        what: "MR patch, mixed H2/Hinf",
        preset: "mr-patch-h2hinf",
        method: DesignMethod::Mixed,
        reduction_db: [36.15, 9.67],
    },
    ThesisReduction {
        table: "5.3",
        what: "PZT patch, mixed H2/Hinf",
        preset: "pzt-patch-h2hinf",
        method: DesignMethod::Mixed,
        reduction_db: [29.82, 14.19],
    },
    ThesisReduction {
        table: "5.5",
        what: "MR filled, mixed H2/Hinf",
        preset: "mr-filled-h2hinf",
        method: DesignMethod::Mixed,
        reduction_db: [15.83, 13.07],
    },
    ThesisReduction {
        table: "5.6.6",
        what: "MR filled, switching LQG",
        preset: "mr-filled-switching-lqg",
        method: DesignMethod::Lqg,
        reduction_db: [18.53, 9.36],
    },
];

/// The thesis's reductions for a preset or one of its variants (the nominal design's figures
/// for `-aoa19`, `-added-mass`, `-15ms`); `None` for presets the thesis gives none for.
pub fn thesis_reduction(preset: &str) -> Option<&'static ThesisReduction> {
    THESIS_REDUCTIONS
        .iter()
        .filter(|t| preset.starts_with(t.preset))
        .max_by_key(|t| t.preset.len())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_preset_parses_and_variants_find_their_thesis_figures() {
        for name in preset_names() {
            let sc = super::super::Scenario::preset(name)
                .unwrap_or_else(|e| panic!("preset {name}: {e}"));
            assert_eq!(sc.name, *name);
        }
        assert_eq!(
            thesis_reduction("mr-filled-switching-lqg-15ms").map(|t| t.reduction_db),
            Some([18.53, 9.36])
        );
        assert_eq!(
            thesis_reduction("mr-filled-h2hinf-added-mass").map(|t| t.table),
            Some("5.5")
        );
        assert!(thesis_reduction("reference").is_none());
        assert_eq!(base_preset(BladeConfig::PztPatch), "pzt-patch-h2hinf");
    }
}
