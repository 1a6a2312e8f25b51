//! Benchmarks: commands that measure and print tables (and write CSV and
//! plots). Speed goals are checked here, never by timed unit tests.

pub mod accuracy;
pub mod datasets;
pub mod measure;
pub mod obb;
pub mod overhead;
pub mod shading;
