//! Maglev figures: the data of each figure computed from results (pure functions), drawn by the
//! generic [`crate::report`] charts.

pub mod forces;
pub mod map;
pub mod modes;
pub mod optimize;
pub mod report_page;
pub mod stability;
pub mod timedomain;
