//! Plant assembly: blade + actuator + sensor + disturbance input, linear (for design) and
//! nonlinear (for simulation).
