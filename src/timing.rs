//! The medians of one render's frames: what `render`, a session's still
//! and the benchmarks report as a frame's time.

use crate::gpu::statistics::PipelineStatistics;
use crate::render::{DispatchTiming, FrameOutput, PassTiming};

/// Frames of one render: the last one's read-backs, and per-pass GPU times
/// and wall-clock times of the measured ones.
#[derive(Default)]
pub struct FrameSeries {
    names: Vec<&'static str>,
    per_pass: Vec<Vec<f64>>,
    /// Per pass, its dispatches' names and times.
    per_dispatch: Vec<Vec<(&'static str, Vec<f64>)>>,
    gpu: Vec<f64>,
    record: Vec<f64>,
    wall: Vec<f64>,
    /// Per pass, of the last measured frame: the counts are the same in
    /// every frame of one render, so no median is needed.
    statistics: Vec<Option<PipelineStatistics>>,
    last: Option<FrameOutput>,
}

impl FrameSeries {
    /// Adds a frame; warm-up frames (`measured` false) only count as last.
    pub fn push(&mut self, out: FrameOutput, measured: bool) {
        if measured {
            self.names = out.passes.iter().map(|p| p.name).collect();
            self.per_pass.resize(self.names.len(), Vec::new());
            self.per_dispatch.resize(self.names.len(), Vec::new());
            for ((slot, dispatches), p) in self.per_pass.iter_mut().zip(&mut self.per_dispatch).zip(&out.passes) {
                slot.extend(p.gpu_ms);
                dispatches.resize(p.dispatches.len(), ("", Vec::new()));
                for (d, t) in dispatches.iter_mut().zip(&p.dispatches) {
                    d.0 = t.name;
                    d.1.extend(t.gpu_ms);
                }
            }
            self.gpu.push(out.passes.iter().filter_map(|p| p.gpu_ms).sum());
            self.record.push(out.record_ms);
            self.wall.push(out.record_ms + out.submit_wait_ms);
            self.statistics = out.passes.iter().map(|p| p.statistics).collect();
        }
        self.last = Some(out);
    }

    /// (per-pass medians, with the last measured frame's statistics, GPU frame, record and wall medians in ms, the last frame).
    pub fn finish(self) -> (Vec<PassTiming>, f64, f64, f64, FrameOutput) {
        let passes = self
            .names
            .iter()
            .zip(&self.per_pass)
            .zip(&self.per_dispatch)
            .zip(&self.statistics)
            .map(|(((&name, v), dispatches), &statistics)| PassTiming {
                name,
                statistics,
                gpu_ms: (!v.is_empty()).then(|| median(v)),
                dispatches: dispatches
                    .iter()
                    .map(|(name, v)| DispatchTiming {
                        name,
                        gpu_ms: (!v.is_empty()).then(|| median(v)),
                    })
                    .collect(),
            })
            .collect();
        let last = self.last.expect("at least one frame was rendered");
        (
            passes,
            median(&self.gpu),
            median(&self.record),
            median(&self.wall),
            last,
        )
    }
}

/// The median; NaN for no values.
pub fn median(v: &[f64]) -> f64 {
    if v.is_empty() {
        return f64::NAN;
    }
    let mut s = v.to_vec();
    s.sort_by(f64::total_cmp);
    let n = s.len();
    if n % 2 == 1 {
        s[n / 2]
    } else {
        0.5 * (s[n / 2 - 1] + s[n / 2])
    }
}
