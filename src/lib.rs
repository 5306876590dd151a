//! # maglev-damping
//!
//! Magnetic damping, stability and force ripple of electrodynamic-suspension (EDS) maglev
//! vehicles on a discrete loop-coil guideway. See `ARCHITECTURE.md` for the module map and the
//! sign conventions; all quantities are SI.
#![warn(missing_docs)]

pub mod case;
pub mod effects;
pub mod figures;
pub mod geometry;
pub mod guideway;
pub mod inductance;
pub mod model;
pub mod network;
pub mod ode;
pub mod optimize;
pub mod periodic;
pub mod quadrature;
pub mod report;
pub mod resources;
pub mod stability;
pub mod steady;
pub mod sweep;
pub mod timedomain;
pub mod vehicle;
