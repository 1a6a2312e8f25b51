//! `projtex bench enhance`: error against run time for ways of computing
//! the enhancement pass. The separate full-resolution pass (blur x, blur y,
//! edge test and combine, display) is the reference; each candidate renders
//! the same frame, and its final 8-bit image is compared with the
//! reference's, pixel by pixel. GPU times come from interleaved frames, so
//! every candidate of a scene sees the same load.

use std::path::PathBuf;

use anyhow::{Context, Result};
use serde::{Deserialize, Serialize};

use super::chart::{self, Chart, Scale, Series};
use super::measure::{interleaved, Subject};
use super::report::{self, BenchReport, Csv, Plot, Text};
use crate::app::load_scene;
use crate::framing::default_view;
use crate::gpu::{Device, Instance};
use crate::render::settings::{EnhanceMethod, Tile};
use crate::render::{FrameRequest, RenderSettings, Renderer};
use crate::scene::Scene;
use crate::style::Style;

#[derive(clap::Args, Debug, Clone)]
pub struct Args {
    #[command(flatten)]
    pub common: super::Common,
    /// Measured frames per candidate (after two warm-up frames).
    #[arg(long, default_value_t = 10, value_parser = clap::value_parser!(u32).range(1..))]
    pub frames: u32,
    /// Only the built-in assembly at 1024×768 (no shared models needed).
    #[arg(long)]
    pub builtin_only: bool,
    /// Turn edges off in every candidate and the reference.
    #[arg(long)]
    pub no_edges: bool,
    /// Turn unsharp masking off in every candidate and the reference.
    #[arg(long)]
    pub no_unsharp: bool,
    /// Also draw error against time as SVG, one panel per scene.
    #[arg(long, value_name = "FILE.svg", value_parser = chart::svg_path)]
    pub plot: Option<PathBuf>,
    /// Print (and plot) the rows of a CSV this bench wrote, without measuring.
    #[arg(long, value_name = "FILE")]
    pub from_csv: Option<PathBuf>,
}

/// One way of computing the enhancement.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Candidate {
    pub name: &'static str,
    /// `None`: the enhancement off, for the cost of the display pass alone.
    pub method: Option<EnhanceMethod>,
}

pub const CANDIDATES: &[Candidate] = &[
    Candidate {
        name: "separate (reference)",
        method: Some(EnhanceMethod::Separate),
    },
    Candidate {
        name: "runs",
        method: Some(EnhanceMethod::Runs),
    },
    Candidate {
        name: "shared tile 16x16",
        method: Some(EnhanceMethod::SharedTile(Tile::T16x16)),
    },
    Candidate {
        name: "shared tile 32x8",
        method: Some(EnhanceMethod::SharedTile(Tile::T32x8)),
    },
    Candidate {
        name: "enhancement off",
        method: None,
    },
];

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Row {
    pub scene: String,
    pub width: u32,
    pub height: u32,
    pub candidate: String,
    /// Largest channel difference from the reference, in 1/255.
    #[serde(rename = "max_error_255")]
    pub max_error: u8,
    /// Share of pixels with a channel more than 1/255 off.
    #[serde(rename = "share_over_1_255")]
    pub over_one: f64,
    /// Share of pixels that differ at all.
    #[serde(rename = "share_differing")]
    pub differ: f64,
    #[serde(rename = "gbuffer_gpu_ms")]
    pub gbuffer_ms: f64,
    /// Everything after the G-buffer: enhancement and display.
    #[serde(rename = "after_gbuffer_gpu_ms")]
    pub after_gbuffer_ms: f64,
    #[serde(rename = "frame_gpu_ms")]
    pub frame_ms: f64,
    /// `after_gbuffer_ms / gbuffer_ms`, the goal's measure (recomputed
    /// for a CSV written before it was a column).
    #[serde(default)]
    pub after_over_gbuffer: f64,
}

#[derive(Serialize)]
struct Report<'a> {
    device: &'a str,
    frames: u32,
    rows: &'a [Row],
}

/// (max channel difference, share > 1, share ≠) of `b` against `a`.
pub fn compare(a: &image::RgbaImage, b: &image::RgbaImage) -> (u8, f64, f64) {
    let (mut max, mut over, mut differ) = (0u8, 0usize, 0usize);
    for (p, q) in a.pixels().zip(b.pixels()) {
        let d = p.0.iter().zip(q.0).map(|(x, y)| x.abs_diff(y)).max().unwrap_or(0);
        max = max.max(d);
        over += usize::from(d > 1);
        differ += usize::from(d > 0);
    }
    let n = (a.width() * a.height()).max(1) as f64;
    (max, over as f64 / n, differ as f64 / n)
}

fn scenes(args: &Args) -> Result<Vec<(Scene, [u32; 2])>> {
    let mut v = vec![(load_scene(None)?, [1024, 768])];
    if !args.builtin_only {
        let dir = super::models_dir();
        let p = dir.join("2CylinderEngine/2CylinderEngine.gltf");
        let s = load_scene(Some(&p)).with_context(|| format!("loading {} (set PROJTEX_MODELS)", p.display()))?;
        v.push((s, [1600, 1200]));
    }
    Ok(v)
}

pub fn run(args: &Args) -> Result<()> {
    if let Some(path) = &args.from_csv {
        let mut rows: Vec<Row> = report::read_csv(path)?;
        for r in &mut rows {
            r.after_over_gbuffer = r.after_gbuffer_ms / r.gbuffer_ms;
        }
        return report(args, &rows, &format!("the run saved in {}", path.display()));
    }
    let instance = Instance::new(false)?;
    let device = Device::new(instance, args.common.device.as_deref())?;
    let device_name = format!("{} ({})", device.name, device.driver);
    let mut rows = Vec::new();
    for (scene, extent) in scenes(args)? {
        let bounds = scene.bounds();
        let camera = default_view(&bounds, extent);
        let mut subjects = Vec::new();
        let mut images = Vec::new();
        for c in CANDIDATES {
            let mut style = Style::default();
            style.look.edges.enabled &= !args.no_edges;
            style.look.unsharp.enabled &= !args.no_unsharp;
            if c.method.is_none() {
                style.look.edges.enabled = false;
                style.look.unsharp.enabled = false;
            }
            let resolved = style.resolve(&scene)?;
            let settings = RenderSettings {
                enhance: c.method.unwrap_or_default(),
                ..RenderSettings::new(extent)
            };
            let mut renderer = Renderer::new(&device, &scene, &resolved, &style.look, settings)?;
            let req = FrameRequest {
                output: true,
                ..FrameRequest::default()
            };
            let out = renderer.render(&scene, &camera, req)?;
            images.push(out.image.context("the output was read back")?);
            subjects.push(Subject {
                scene: scene.clone(),
                camera,
                renderer,
            });
        }
        let label = format!("{} {}×{}", scene.name, extent[0], extent[1]);
        let timings = interleaved(&mut subjects, 2, args.frames, &label)?;
        drop(subjects);
        for ((c, image), t) in CANDIDATES.iter().zip(&images).zip(timings) {
            let (max_error, over_one, differ) = compare(&images[0], image);
            let (gbuffer, frame) = (t.median_gbuffer(), t.median_frame_gpu());
            rows.push(Row {
                scene: scene.name.clone(),
                width: extent[0],
                height: extent[1],
                candidate: c.name.into(),
                max_error,
                over_one,
                differ,
                gbuffer_ms: gbuffer,
                after_gbuffer_ms: frame - gbuffer,
                frame_ms: frame,
                after_over_gbuffer: (frame - gbuffer) / gbuffer,
            });
        }
    }
    drop(device);
    report(args, &rows, &device_name)
}

fn report(args: &Args, rows: &[Row], device: &str) -> Result<()> {
    let text = Text::default()
        .line(format!(
            "enhancement error against time: median of {} interleaved frames after 2 warm-up frames, {device}",
            args.frames
        ))
        .grouped(rows, |a, b| (&a.scene, a.width) == (&b.scene, b.width))?
        .line("after_over_gbuffer: (enhancement + display) / G-buffer; the goal on 2CylinderEngine at 1600×1200 is at most 0.5");
    BenchReport {
        json: Report {
            device,
            frames: args.frames,
            rows,
        },
        text,
        csv: Csv::of(args.common.csv.as_deref(), rows)?,
        plot: args.plot.as_deref().map(|path| Plot {
            path,
            charts: plots(rows),
            columns: 2,
            panel: (800, 560),
        }),
    }
    .emit(args.common.json)
}

/// Per scene: the share of pixels that differ from the reference (log;
/// the reference itself sits at the floor) against GPU time after the
/// G-buffer, with 0.5 × the G-buffer (the goal on the engine) dashed.
fn plots(rows: &[Row]) -> Vec<Chart> {
    const FLOOR: f64 = 1e-7;
    let mut scenes: Vec<(&str, u32, u32)> = rows.iter().map(|r| (r.scene.as_str(), r.width, r.height)).collect();
    scenes.dedup();
    scenes
        .into_iter()
        .map(|(scene, w, h)| {
            let mine: Vec<&Row> = rows
                .iter()
                .filter(|r| (r.scene.as_str(), r.width, r.height) == (scene, w, h))
                .collect();
            let mut c = Chart::new(
                format!("{scene}, {w}x{h}"),
                "GPU ms after the G-buffer (enhancement + display)",
                "share of pixels differing from the reference",
            );
            c.y_scale = Scale::Log10;
            c.series.push(
                Series::scatter(
                    "candidates",
                    mine.iter().map(|r| (r.after_gbuffer_ms, r.differ.max(FLOOR))).collect(),
                )
                .with_labels(mine.iter().map(|r| r.candidate.clone()).collect()),
            );
            if let Some(reference) = mine.first() {
                let x = 0.5 * reference.gbuffer_ms;
                c.series.push(
                    Series::line("0.5 x the reference's G-buffer", vec![(x, FLOOR), (x, 1.0)])
                        .with_color(1)
                        .dashed(),
                );
            }
            c
        })
        .collect()
}
