//! Scenarios (serde JSON) and the presets shipped in `assets/` (thesis chapter 5).
