//! # maglev-damping
//!
//! Magnetic damping, stability and force ripple of electrodynamic-suspension (EDS) maglev
//! vehicles on a discrete loop-coil guideway. See `ARCHITECTURE.md` for the module map and the
//! sign conventions; all quantities are SI.
#![warn(missing_docs)]

pub mod geometry;
pub mod inductance;
pub mod ode;
pub mod periodic;
pub mod report;
pub mod case;
pub mod guideway;
pub mod model;
pub mod quadrature;
pub mod steady;
pub mod vehicle;
pub mod figures;
pub mod stability;
pub mod timedomain;
pub mod optimize;
pub mod sweep;
