//! Interleaved frame timing shared by the benchmarks: every subject lives at
//! once and each round renders one frame of each, so load drifting on a
//! noisy machine hits all of them alike and ratios stay meaningful.

use std::io::Write;

use anyhow::Result;

use crate::app::median;
use crate::camera::Camera;
use crate::render::{FrameRequest, Renderer};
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

/// A one-line progress bar on stderr.
pub fn progress(label: &str, done: usize, total: usize) {
    let width = 30;
    let filled = (done * width).checked_div(total).unwrap_or(width);
    eprint!(
        "\r[{}{}] {done}/{total} {label:<40}",
        "#".repeat(filled),
        ".".repeat(width - filled)
    );
    if done == total {
        eprintln!();
    }
    let _ = std::io::stderr().flush();
}

/// Renders `warmup` untimed rounds, then `frames` timed rounds.
pub fn interleaved(subjects: &mut [Subject], warmup: u32, frames: u32, label: &str) -> Result<Vec<Timings>> {
    let mut timings = vec![Timings::default(); subjects.len()];
    let rounds = warmup + frames;
    for round in 0..rounds {
        progress(label, round as usize, rounds as usize);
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
    progress(label, rounds as usize, rounds as usize);
    Ok(timings)
}
