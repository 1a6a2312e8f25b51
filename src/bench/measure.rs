//! Frame timing: the medians of one render's frames ([`FrameSeries`]), and
//! interleaved timing shared by the benchmarks: every subject lives at
//! once and each round renders one frame of each, so load drifting on a
//! noisy machine hits all of them alike and ratios stay meaningful.

use std::borrow::Cow;

use anyhow::Result;
use indicatif::{ProgressBar, ProgressStyle};

use crate::camera::Camera;
use crate::render::{DispatchTiming, FrameOutput, FrameRequest, PassTiming, Renderer};
use crate::scene::Scene;

/// One thing to time: a renderer with its scene and camera.
pub struct Subject {
    pub scene: Scene,
    pub camera: Camera,
    pub renderer: Renderer,
}

/// Per-frame times of one subject, in milliseconds.
#[derive(Clone, Debug, Default)]
pub struct Timings {
    pub gbuffer: Vec<f64>,
    pub enhance: Vec<f64>,
    /// Sum of every pass's GPU time.
    pub frame_gpu: Vec<f64>,
    /// Recording plus submission and wait, on the wall clock.
    pub wall: Vec<f64>,
}

impl Timings {
    pub fn median_gbuffer(&self) -> f64 {
        median(&self.gbuffer)
    }
    pub fn median_enhance(&self) -> f64 {
        if self.enhance.is_empty() {
            0.0
        } else {
            median(&self.enhance)
        }
    }
    pub fn median_frame_gpu(&self) -> f64 {
        median(&self.frame_gpu)
    }
    pub fn median_wall(&self) -> f64 {
        median(&self.wall)
    }
}

/// A progress bar on stderr of `len` steps, drawn with `template`
/// (indicatif's syntax). It stays hidden where stderr is not a terminal,
/// so CI logs and redirected runs get no control characters.
pub fn progress(len: u64, template: &str, message: impl Into<Cow<'static, str>>) -> ProgressBar {
    let bar = ProgressBar::new(len);
    // A template is a constant of the caller's; if it were malformed the
    // default bar still shows progress.
    bar.set_style(ProgressStyle::with_template(template).unwrap_or_else(|_| ProgressStyle::default_bar()));
    bar.set_message(message);
    bar
}

/// Renders `warmup` untimed rounds, then `frames` timed rounds.
pub fn interleaved(subjects: &mut [Subject], warmup: u32, frames: u32, label: &str) -> Result<Vec<Timings>> {
    let mut timings = vec![Timings::default(); subjects.len()];
    let rounds = warmup + frames;
    let bar = progress(
        rounds.into(),
        "[{bar:30}] {pos}/{len} {msg} ({elapsed})",
        label.to_owned(),
    );
    for round in 0..rounds {
        bar.set_position(round.into());
        for (s, t) in subjects.iter_mut().zip(&mut timings) {
            let out = s.renderer.render(&s.scene, &s.camera, FrameRequest::default())?;
            if round < warmup {
                continue;
            }
            let gpu = |name| out.passes.iter().find(|p| p.name == name).and_then(|p| p.gpu_ms);
            t.gbuffer.push(gpu("gbuffer").unwrap_or(f64::NAN));
            if let Some(e) = gpu("enhance") {
                t.enhance.push(e);
            }
            t.frame_gpu.push(out.passes.iter().filter_map(|p| p.gpu_ms).sum());
            t.wall.push(out.record_ms + out.submit_wait_ms);
        }
    }
    bar.finish();
    Ok(timings)
}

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
        }
        self.last = Some(out);
    }

    /// (per-pass medians, GPU frame, record and wall medians in ms, the last frame).
    pub fn finish(self) -> (Vec<PassTiming>, f64, f64, f64, FrameOutput) {
        let passes = self
            .names
            .iter()
            .zip(&self.per_pass)
            .zip(&self.per_dispatch)
            .map(|((&name, v), dispatches)| PassTiming {
                name,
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
