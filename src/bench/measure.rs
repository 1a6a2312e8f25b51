//! Interleaved timing shared by the benchmarks: every subject lives at
//! once and each round renders one frame of each, so load drifting on a
//! noisy machine hits all of them alike and ratios stay meaningful.

use std::borrow::Cow;

use anyhow::Result;
use indicatif::{ProgressBar, ProgressStyle};

use crate::camera::Camera;
use crate::render::{FrameRequest, Renderer};
use crate::scene::Scene;
use crate::timing::median;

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
