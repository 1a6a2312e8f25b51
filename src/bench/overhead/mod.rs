//! `projtex bench overhead`: what each object costs, by the way its
//! parameters reach the shaders.
//!
//! The workload is N objects that tile the viewport (so the covered area,
//! and with it the fill cost, is the same for every N) and share a fixed
//! total of triangles (so vertex work is the same too). Each object carries
//! the renderer's 112-byte record ([`ObjectPush`]), and its fragments
//! evaluate the gradient ω from it. The ways of getting the record to the
//! shaders:
//!
//! - **push**: `vkCmdPushConstants` before each object's draw, the
//!   renderer's path;
//! - **ubo**: one uniform buffer holding every record, bound at a dynamic
//!   offset per object;
//! - **ssbo**: every record in one storage buffer, indexed by the instance
//!   index; one draw per object with firstInstance = object id and no other
//!   per-draw state;
//! - **mdi**: the same buffer, and one `vkCmdDrawIndexedIndirect` for every
//!   object.
//!
//! Each has a **floor**: the same loop (the same pushes, binds and draw
//! calls, or the same indirect call) where every draw is one zero-area
//! triangle from shaders that read nothing, with no vertex or index buffer
//! bound. What is left is what the driver charges for the loop itself.
//!
//! Per frame, recording (CPU, from the command buffer's reset to its last
//! command), submission plus the wait for the fence (wall), the GPU time of
//! the draws (timestamps around them, inside the render pass) and the frame
//! (recording plus submission) are kept apart. The records are uploaded
//! once: the scene is static, as it is in the renderer between style edits.
//!
//! [`workload`] builds the objects and their records, [`gpu`] sets up the
//! targets and pipelines and records one frame, [`sweep`] times the
//! configurations against each other, and [`report`] prints and plots what
//! they cost.

mod gpu;
mod report;
mod sweep;
mod workload;

use std::path::PathBuf;
use std::time::Instant;

use anyhow::Result;
use ash::vk;

use super::chart;
use crate::gpu::pipeline::Binding;
use crate::gpu::{Device, Instance};
use crate::render::gpu_types::ObjectPush;

pub use gpu::{OverheadBench, Sample};
pub use report::{lines, Line};
pub use sweep::{sweep, Row, Sweep};
pub use workload::{tessellation, Workload};

/// Arguments of `projtex bench overhead`.
#[derive(clap::Args, Debug, Clone)]
pub struct Args {
    #[command(flatten)]
    pub common: super::Common,
    /// Also plot ns per object against the object count (log-log), one line per way (SVG).
    #[arg(long, value_name = "FILE.svg", value_parser = chart::svg_path)]
    pub plot: Option<PathBuf>,
    /// Object counts, comma-separated.
    #[arg(long, value_delimiter = ',', default_values_t = COUNTS,
          value_parser = clap::value_parser!(u32).range(1..=1_000_000))]
    pub objects: Vec<u32>,
    /// Triangles in all, split evenly over the objects.
    #[arg(long, default_value_t = 200_000)]
    pub triangles: u32,
    /// Resolutions, WIDTHxHEIGHT, comma-separated.
    #[arg(long, value_delimiter = ',', value_parser = parse_extent, default_values = ["256x256", "1600x1200"])]
    pub sizes: Vec<[u32; 2]>,
    /// Seconds of measured frames per (resolution, object count), shared by
    /// every configuration; the frame count follows from the warm-up frames.
    #[arg(long, default_value_t = 20.0)]
    pub cell_seconds: f64,
    /// Fewest measured frames per configuration.
    #[arg(long, default_value_t = 10)]
    pub min_frames: u32,
    /// Most measured frames per configuration.
    #[arg(long, default_value_t = 60)]
    pub max_frames: u32,
    /// Measure nothing: print the table and draw the plot of a run saved
    /// with `--csv` (a chart redrawn without re-measuring on a busy machine).
    #[arg(long, value_name = "FILE.csv", conflicts_with = "csv")]
    pub from_csv: Option<PathBuf>,
}

pub const COUNTS: [u32; 6] = [1, 10, 100, 1_000, 10_000, 100_000];

fn parse_extent(s: &str) -> Result<[u32; 2], String> {
    let (w, h) = s
        .split_once(['x', 'X'])
        .ok_or_else(|| format!("{s:?}: expected WIDTHxHEIGHT"))?;
    let parse = |v: &str| match v.trim().parse::<u32>() {
        Ok(n) if (1..=16384).contains(&n) => Ok(n),
        _ => Err(format!("{s:?}: {v:?} is not a size in 1..=16384")),
    };
    Ok([parse(w)?, parse(h)?])
}

/// Where the per-object record comes from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Strategy {
    Push,
    Uniform,
    Storage,
    Indirect,
}

impl Strategy {
    pub const ALL: [Strategy; 4] = [Strategy::Push, Strategy::Uniform, Strategy::Storage, Strategy::Indirect];

    /// The strategy a report names `name`.
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|s| s.name() == name)
    }

    pub fn name(self) -> &'static str {
        match self {
            Strategy::Push => "push",
            Strategy::Uniform => "ubo",
            Strategy::Storage => "ssbo",
            Strategy::Indirect => "mdi",
        }
    }

    /// Index of the pipeline layout (and shader variant) it uses: indirect
    /// draws read the storage buffer like `Storage`.
    fn layout(self) -> usize {
        match self {
            Strategy::Push => 0,
            Strategy::Uniform => 1,
            Strategy::Storage | Strategy::Indirect => 2,
        }
    }
}

/// One measured way: a strategy, or its floor.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Config {
    pub strategy: Strategy,
    pub floor: bool,
}

impl Config {
    pub fn name(&self) -> String {
        if self.floor {
            format!("{} floor", self.strategy.name())
        } else {
            self.strategy.name().to_owned()
        }
    }
}

/// Every configuration, strategies first; indirect ones only where the
/// device can issue many draws from one indirect call.
pub fn configs(multi_draw_indirect: bool) -> Vec<Config> {
    let strategies: Vec<Strategy> = Strategy::ALL
        .into_iter()
        .filter(|&s| s != Strategy::Indirect || multi_draw_indirect)
        .collect();
    let mut v: Vec<Config> = strategies
        .iter()
        .map(|&strategy| Config { strategy, floor: false })
        .collect();
    v.extend(strategies.iter().map(|&strategy| Config { strategy, floor: true }));
    v
}

/// Shader stages that read the record, and with them every binding's.
const STAGES: vk::ShaderStageFlags =
    vk::ShaderStageFlags::from_raw(vk::ShaderStageFlags::VERTEX.as_raw() | vk::ShaderStageFlags::FRAGMENT.as_raw());
const UNIFORM_BINDINGS: [Binding; 1] = [Binding::new(0, vk::DescriptorType::UNIFORM_BUFFER_DYNAMIC, STAGES)];
const STORAGE_BINDINGS: [Binding; 1] = [Binding::new(0, vk::DescriptorType::STORAGE_BUFFER, STAGES)];
const RECORD_BYTES: u64 = std::mem::size_of::<ObjectPush>() as u64;

const _: () = assert!(RECORD_BYTES == 112);

pub fn run(args: &Args) -> Result<()> {
    if let Some(path) = &args.from_csv {
        let rows = report::read_csv(path)?;
        let mdi = rows.iter().any(|r| r.config.strategy == Strategy::Indirect);
        return report::print(
            args,
            &rows,
            &format!("the run saved in {}", path.display()),
            mdi,
            f64::NAN,
        );
    }
    let instance = Instance::new(false)?;
    let device = Device::profiled(instance, args.common.device.as_deref(), crate::app::profiling(false))?;
    let device_name = format!("{} ({})", device.name, device.driver);
    let sweep_args = Sweep {
        extents: args.sizes.clone(),
        counts: args.objects.clone(),
        triangles: args.triangles,
        warmup: 2,
        min_frames: args.min_frames,
        max_frames: args.max_frames,
        cell_seconds: args.cell_seconds,
        progress: true,
    };
    let t = Instant::now();
    let rows = sweep(&device, &sweep_args)?;
    let seconds = t.elapsed().as_secs_f64();
    let mdi = device.multi_draw_indirect();
    drop(device);
    report::print(args, &rows, &device_name, mdi, seconds)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn extents_parse() {
        assert_eq!(parse_extent("256x256"), Ok([256, 256]));
        assert_eq!(parse_extent("1600X1200"), Ok([1600, 1200]));
        assert!(parse_extent("0x5").is_err());
        assert!(parse_extent("256").is_err());
    }

    #[test]
    fn every_strategy_has_a_floor() {
        let with = configs(true);
        assert_eq!(with.len(), 8);
        for c in with.iter().filter(|c| !c.floor) {
            assert!(with.contains(&Config {
                strategy: c.strategy,
                floor: true
            }));
        }
        assert!(configs(false).iter().all(|c| c.strategy != Strategy::Indirect));
    }
}
