//! Structural models of the blade element: equivalent beam and lumped N-element model
//! (thesis chapter 2).
