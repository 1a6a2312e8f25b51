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
pub mod shaders;
pub mod shading;

use std::path::PathBuf;

/// The shared models the benches read, relative to [`models_dir`].
pub const SHARED_MODELS: [&str; 5] = [
    "2CylinderEngine/2CylinderEngine.gltf",
    "OpenMATERIAL_truck/truck_example.gltf",
    "ToyCar/ToyCar.gltf",
    "WestRiverSideHospital/electrical.gltf",
    "GearboxAssy-draco/GearboxAssy.gltf",
];

/// The shared models folder: `$PROJTEX_MODELS`, else `../shared/models`
/// beside the source tree.
pub fn models_dir() -> PathBuf {
    std::env::var_os("PROJTEX_MODELS")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../shared/models"))
}

/// The output and device arguments every timed benchmark takes.
#[derive(clap::Args, Debug, Clone, Default)]
pub struct Common {
    /// Print one JSON object instead of the table.
    #[arg(long)]
    pub json: bool,
    /// Also write the table as CSV.
    #[arg(long, value_parser = crate::output::output_arg)]
    pub csv: Option<PathBuf>,
    /// Use the device whose name contains this text.
    #[arg(long)]
    pub device: Option<String>,
}
