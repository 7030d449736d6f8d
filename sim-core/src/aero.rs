//! Aerodynamic load of the stalled air jet: lift/drag polar, steady and fluctuating parts
//! (thesis section 5.1).
