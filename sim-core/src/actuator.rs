//! Actuators: electromagnet on an MR patch or the MR-filled blade, coil and current driver,
//! PZT patch, optical displacement sensor (thesis chapter 3, section 5.3).
