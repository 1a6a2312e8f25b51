//! The sweep: every configuration timed at each resolution and object
//! count, frames of all of them interleaved, and the medians kept.

use std::sync::Arc;
use std::time::Instant;

use anyhow::{Context, Result};
use indicatif::ProgressBar;

use super::{configs, Config, OverheadBench, Sample, Workload};
use crate::bench::measure;
use crate::gpu::Device;
use crate::timing::median;

/// What to sweep.
#[derive(Clone, Debug)]
pub struct Sweep {
    pub extents: Vec<[u32; 2]>,
    pub counts: Vec<u32>,
    pub triangles: u32,
    /// Unmeasured frames per configuration before each cell; they also set
    /// the cell's frame count.
    pub warmup: u32,
    pub min_frames: u32,
    pub max_frames: u32,
    pub cell_seconds: f64,
    /// Show a progress bar on stderr.
    pub progress: bool,
}

/// One configuration at one resolution and object count: medians over the
/// measured frames.
#[derive(Clone, Debug)]
pub struct Row {
    pub extent: [u32; 2],
    pub objects: u32,
    pub triangles: u64,
    pub config: Config,
    pub frames: u32,
    pub record_ms: f64,
    pub submit_ms: f64,
    /// NaN where the queue has no timestamps.
    pub gpu_ms: f64,
    pub frame_ms: f64,
}

impl Row {
    pub fn per_object_ns(&self, ms: f64) -> f64 {
        ms * 1e6 / self.objects as f64
    }
}

/// The sweep's progress bar: one step per cell, split by the fraction of
/// the cell's frames done.
struct Progress {
    bar: ProgressBar,
    cells: usize,
}

/// Positions per cell, so that the bar moves within a cell.
const STEPS_PER_CELL: u64 = 1000;

impl Progress {
    fn new(on: bool, cells: usize) -> Self {
        let bar = if on {
            measure::progress(cells as u64 * STEPS_PER_CELL, "[{bar:30}] {msg} ({elapsed})", "")
        } else {
            ProgressBar::hidden()
        };
        Progress { bar, cells }
    }

    fn show(&self, cell: usize, fraction: f64, what: &str) {
        let done = (cell as f64 + fraction.clamp(0.0, 1.0)) * STEPS_PER_CELL as f64;
        self.bar.set_position(done as u64);
        self.bar.set_message(format!("{}/{} {what}", cell + 1, self.cells));
    }

    fn finish(&self) {
        self.bar.finish_and_clear();
    }
}

/// Runs the sweep: for each resolution and object count, every
/// configuration's frames interleaved, so that load drifting on a shared
/// machine hits them all alike.
pub fn sweep(device: &Arc<Device>, s: &Sweep) -> Result<Vec<Row>> {
    let configs = configs(device.multi_draw_indirect());
    let progress = Progress::new(s.progress, s.extents.len() * s.counts.len());
    let mut rows = Vec::new();
    let mut cell = 0;
    for &extent in &s.extents {
        let mut bench = OverheadBench::new(device, extent).with_context(|| format!("{}x{}", extent[0], extent[1]))?;
        for &n in &s.counts {
            let label = format!("{}x{} N={n}", extent[0], extent[1]);
            progress.show(cell, 0.0, &format!("{label}: building"));
            let work = Workload::new(&bench, n, s.triangles).with_context(|| format!("the workload at {label}"))?;
            // Every measured frame follows an unmeasured frame of the same
            // configuration: lavapipe finishes part of a frame's work during
            // the next one, and a cheap frame after an expensive one would
            // otherwise pay for it. A renderer runs one configuration frame
            // after frame, so this steady state is the one that matters.
            let pair = |bench: &mut OverheadBench, c: Config| -> Result<Sample> {
                bench.frame(&work, c, false)?;
                Ok(bench.frame(&work, c, false)?)
            };
            let warmup = s.warmup.max(1);
            let t = Instant::now();
            for _ in 0..warmup {
                for &c in &configs {
                    pair(&mut bench, c)?;
                }
            }
            let round_s = t.elapsed().as_secs_f64() / warmup as f64;
            let frames = ((s.cell_seconds / round_s.max(1e-9)) as u32).clamp(s.min_frames.max(1), s.max_frames.max(1));
            let mut samples: Vec<Vec<Sample>> = vec![Vec::new(); configs.len()];
            for f in 0..frames {
                for (k, &c) in configs.iter().enumerate() {
                    progress.show(
                        cell,
                        (f as usize * configs.len() + k) as f64 / (frames as usize * configs.len()) as f64,
                        &format!("{label} {} frame {}/{frames}", c.name(), f + 1),
                    );
                    samples[k].push(pair(&mut bench, c)?);
                }
            }
            for (k, &c) in configs.iter().enumerate() {
                let v = &samples[k];
                let m = |f: &dyn Fn(&Sample) -> f64| median(&v.iter().map(f).collect::<Vec<_>>());
                rows.push(Row {
                    extent,
                    objects: work.objects,
                    triangles: work.triangles,
                    config: c,
                    frames,
                    record_ms: m(&|x| x.record_ms),
                    submit_ms: m(&|x| x.submit_ms),
                    gpu_ms: m(&|x| x.gpu_ms.unwrap_or(f64::NAN)),
                    frame_ms: m(&|x| x.record_ms + x.submit_ms),
                });
            }
            cell += 1;
        }
    }
    progress.finish();
    Ok(rows)
}
