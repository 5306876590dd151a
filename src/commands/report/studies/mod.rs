//! The studies of the report beyond the report's own figures, each a step that computes its
//! study and returns its [`Section`](super::Section), and the [`Plan`] of the whole report:
//!
//! | file | owns |
//! |---|---|
//! | `plan.rs` | [`Plan`] (full or `--quick`), the report's time-domain runs, route names |
//! | `pole_pitch.rs` | the pole-pitch sensitivity, coupling on and off |
//! | `stability_map.rs` | the map over speed × pole pitch and its critical speeds; `run_map` |
//! | `low_speed.rs` | the low-speed map over speed × coil length (Ω/2 and Ω) |
//! | `optimisation.rs` | the design optimisation against a dense grid |

mod low_speed;
mod optimisation;
mod plan;
mod pole_pitch;
mod stability_map;

pub(super) use low_speed::low_speed_section;
pub(super) use optimisation::optimisation_section;
pub(super) use plan::{hill_ladder, method_name, Plan, RunSpec, FAST_RUN, SLOW_RUN, TD_OFFSET_M};
pub(super) use pole_pitch::pole_pitch_section;
pub(super) use stability_map::stability_map_section;
