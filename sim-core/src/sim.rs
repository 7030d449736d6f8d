//! Fixed-step, multi-rate simulation engine (thesis chapter 5).
