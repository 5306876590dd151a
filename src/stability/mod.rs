//! Stability of the steady motion: linearisation, Floquet and Hill eigenvalues, damping factor.

pub mod linear;
