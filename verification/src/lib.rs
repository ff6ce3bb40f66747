//! Verification problems, exact reference solutions and metrics for feather.

pub mod compare;
pub mod configuration;
pub mod crosscheck;
pub mod csv;
pub mod exact;
pub mod galaxy;
#[cfg(feature = "hdf5")]
pub mod hdf5_file;
#[cfg(feature = "hdf5")]
pub mod hdf5_snapshot;
pub mod kept_case;
pub mod linear_stability;
pub mod metric;
pub mod plot;
pub mod problem;
pub mod problems;
pub mod report;
pub mod resolution_trend;
pub mod snapshot_formats;
pub mod study_points;
pub mod summary;
pub mod sweep;
pub mod thesis;
pub mod verify;
