//! Unit tests of the inductance module, with an independent reference quadrature.
//!
//! Every tolerance is named where it is used, with the error budget it comes from.

mod attitude;
mod jets;
mod kernels;
mod loops;
mod reference;
mod self_ind;
