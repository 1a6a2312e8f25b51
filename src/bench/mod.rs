//! Benchmarks: commands that measure and print tables (and write CSV and
//! plots). Speed goals are checked here, never by timed unit tests.

pub mod accuracy;
pub mod chart;
pub mod datasets;
pub mod defaults;
pub mod draws;
pub mod enhance;
pub mod measure;
pub mod obb;
pub mod overhead;
pub mod report;
pub mod segment;
pub mod shading;

use std::path::PathBuf;

/// The output and device arguments every timed benchmark takes.
#[derive(clap::Args, Debug, Clone, Default)]
pub struct Common {
    /// Print one JSON object instead of the table.
    #[arg(long)]
    pub json: bool,
    /// Also write the table as CSV.
    #[arg(long)]
    pub csv: Option<PathBuf>,
    /// Use the device whose name contains this text.
    #[arg(long)]
    pub device: Option<String>,
}
