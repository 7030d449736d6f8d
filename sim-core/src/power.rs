//! Actuator power: MR coil I^2 R and PZT (thesis section 5.4).
