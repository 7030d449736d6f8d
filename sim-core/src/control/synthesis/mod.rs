//! Controller synthesis: mixed H2/Hinf output feedback via LMIs (thesis chapter 4), Hinf by
//! Riccati equations (Glover-Doyle), switching LQG (section 5.6), weighting designs.
