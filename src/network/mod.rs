//! Guideway coil circuits: filament loops in horizontal or sidewall planes, grouped into
//! branches and meshes (DESIGN §9, "Coil circuits").
//!
//! Not wired into the routes yet: the routes still use [`crate::guideway::Guideway`].
pub mod close;
pub mod loops;
pub mod topology;
