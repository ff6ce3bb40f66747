//! Verification problems, exact reference solutions and metrics for feather.

pub mod compare;
pub mod csv;
pub mod exact;
pub mod galaxy;
pub mod linear_stability;
pub mod metric;
pub mod plot;
pub mod problem;
pub mod problems;
pub mod report;
pub mod sweep;
pub mod thesis;
pub mod verify;
