//! The grid spec of a run directory, `grid.toml`: read back and checked, written atomically.

use super::{GridSpec, GRID_VERSION};
use crate::sweep::SweepError;
use std::path::Path;

/// File name of the grid spec in a run directory.
pub(in crate::sweep) const SPEC_FILE: &str = "grid.toml";

/// Reads the grid spec of run directory `dir`.
pub fn read_spec(dir: &Path) -> Result<GridSpec, SweepError> {
    let path = dir.join(SPEC_FILE);
    let spec: GridSpec = crate::sweep::read_toml(&path)?;
    if spec.version != GRID_VERSION {
        let message = format!("grid spec version {} is not {GRID_VERSION}", spec.version);
        return Err(SweepError::Malformed {
            path,
            line: 0,
            message,
        });
    }
    Ok(spec)
}

/// Writes the grid spec into run directory `dir`, atomically.
pub(in crate::sweep) fn write_spec(dir: &Path, spec: &GridSpec) -> Result<(), SweepError> {
    Ok(crate::report::write_atomic(
        &dir.join(SPEC_FILE),
        spec.to_toml().as_bytes(),
    )?)
}
