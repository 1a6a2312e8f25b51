//! `projtex bench draws`: the renderer's two ways of feeding objects
//! (`ObjectFeed`), push constants per object and one indirect multi-draw
//! per shading model, against the same geometry merged into one object,
//! for generated scenes of 10 to 100,000 objects with the same triangle
//! count, and for scene files. It finds the object count from which
//! indirect drawing is faster on this device: the crossover `auto` uses.
//!
//! Every object has its own feature set (the shading bench's worst case),
//! and each scene's three renderers are timed interleaved, frame by frame.

use std::path::PathBuf;

use anyhow::{Context, Result};
use serde::Serialize;

use super::datasets::generate;
use super::measure::progress;
use super::report::{BenchReport, Csv, Text};
use super::shading::per_object_style;
use crate::app::load_scene;
use crate::framing::default_view;
use crate::gpu::{Device, Instance};
use crate::render::settings::ObjectFeed;
use crate::render::{FrameRequest, RenderSettings, Renderer};
use crate::scene::Scene;
use crate::shading::ShadingModel;
use crate::timing::median;

#[derive(clap::Args, Debug, Clone)]
pub struct Args {
    #[command(flatten)]
    pub common: super::Common,
    #[arg(long, default_value_t = 800, value_parser = clap::value_parser!(u32).range(1..))]
    pub width: u32,
    #[arg(long, default_value_t = 600, value_parser = clap::value_parser!(u32).range(1..))]
    pub height: u32,
    /// Measured frames per way (after two warm-up frames).
    #[arg(long, default_value_t = 10, value_parser = clap::value_parser!(u32).range(1..))]
    pub frames: u32,
    /// Object counts of the generated scenes, comma-separated.
    #[arg(
        long,
        value_delimiter = ',',
        default_value = "10,100,300,1000,3000,10000,30000,100000"
    )]
    pub objects: Vec<usize>,
    /// Triangles of every generated scene.
    #[arg(long, default_value_t = 200_000, value_parser = clap::value_parser!(u64).range(1..))]
    pub triangles: u64,
    /// Scene files to measure as well (.gltf or .glb).
    #[arg(long)]
    pub scene: Vec<PathBuf>,
    /// Turn the enhancement pass off (the G-buffer and display alone).
    #[arg(long)]
    pub no_enhance: bool,
}

/// The ways compared, in the order they are rendered each round.
const WAYS: [&str; 3] = ["push", "indirect", "merged"];

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Row {
    pub scene: String,
    pub objects: usize,
    pub draws: u64,
    pub way: &'static str,
    /// Wall-clock time to record the frame's command buffer.
    pub record_ms: f64,
    pub gbuffer_ms: f64,
    /// Summed GPU pass times.
    pub frame_gpu_ms: f64,
    /// Recording plus submission and wait.
    pub wall_ms: f64,
    /// `wall_ms` over the merged scene's, measured in the same rounds.
    pub wall_over_merged: f64,
}

#[derive(Serialize)]
struct Report<'a> {
    device: &'a str,
    width: u32,
    height: u32,
    frames: u32,
    enhance: bool,
    crossover_objects: Option<usize>,
    rows: &'a [Row],
}

/// One scene's three renderers, interleaved.
fn measure(device: &std::sync::Arc<Device>, scene: &Scene, args: &Args) -> Result<Vec<Row>> {
    let extent = [args.width, args.height];
    let bounds = scene.bounds();
    let camera = default_view(&bounds, extent);
    let merged = scene.merged();
    let enhance = !args.no_enhance;
    let mut subjects = Vec::new();
    for way in WAYS {
        let (s, feed) = match way {
            "push" => (scene, ObjectFeed::Push),
            "indirect" => (scene, ObjectFeed::Indirect),
            _ => (&merged, ObjectFeed::Push),
        };
        let style = per_object_style(s.objects.len(), ShadingModel::Gradient, enhance);
        let resolved = style.resolve(s)?;
        let settings = RenderSettings {
            objects: feed,
            ..RenderSettings::new(extent)
        };
        subjects.push((s, Renderer::new(device, s, &resolved, &style.look, settings)?));
    }
    let mut samples = vec![(Vec::new(), Vec::new(), Vec::new(), Vec::new()); WAYS.len()];
    let rounds = 2 + args.frames;
    let label = format!("{} objects", scene.objects.len());
    let bar = progress(rounds.into(), "[{bar:30}] {pos}/{len} {msg} ({elapsed})", label);
    for round in 0..rounds {
        bar.set_position(round.into());
        for (((s, r), t), way) in subjects.iter_mut().zip(&mut samples).zip(WAYS) {
            let _span = crate::trace::span_with(|| (format!("{way}, {} objects", s.objects.len()).into(), None));
            let out = r.render(s, &camera, FrameRequest::default())?;
            if round < 2 {
                continue;
            }
            let gpu = |name| out.passes.iter().find(|p| p.name == name).and_then(|p| p.gpu_ms);
            t.0.push(out.record_ms);
            t.1.push(gpu("gbuffer").unwrap_or(f64::NAN));
            t.2.push(out.passes.iter().filter_map(|p| p.gpu_ms).sum());
            t.3.push(out.record_ms + out.submit_wait_ms);
        }
    }
    bar.finish();
    let merged_wall = median(&samples[WAYS.len() - 1].3);
    Ok(WAYS
        .iter()
        .zip(&samples)
        .zip(&subjects)
        .map(|((&way, t), (s, _))| Row {
            scene: scene.name.clone(),
            objects: s.objects.len(),
            draws: s.stats.draws,
            way,
            record_ms: median(&t.0),
            gbuffer_ms: median(&t.1),
            frame_gpu_ms: median(&t.2),
            wall_ms: median(&t.3),
            wall_over_merged: median(&t.3) / merged_wall,
        })
        .collect())
}

/// The smallest measured object count of the generated scenes from which
/// indirect drawing's wall-clock frame is no slower than push constants',
/// at that count and every larger one.
pub fn crossover(rows: &[Row], generated: &[String]) -> Option<usize> {
    let mut counts: Vec<(usize, bool)> = Vec::new();
    for name in generated {
        let wall = |way| {
            rows.iter()
                .find(|r| &r.scene == name && r.way == way)
                .map(|r| r.wall_ms)
        };
        if let (Some(p), Some(i), Some(r)) = (wall("push"), wall("indirect"), rows.iter().find(|r| &r.scene == name)) {
            counts.push((r.objects, i <= p));
        }
    }
    counts.sort();
    let mut best = None;
    for &(n, indirect_wins) in counts.iter().rev() {
        if !indirect_wins {
            break;
        }
        best = Some(n);
    }
    best
}

pub fn run(args: &Args) -> Result<()> {
    let instance = Instance::new(false)?;
    let device = Device::profiled(instance, args.common.device.as_deref(), crate::app::profiling(false))?;
    if !device.indirect_draws() {
        anyhow::bail!(
            "{}: no indirect draws (ObjectFeed::Indirect): nothing to compare",
            device.name
        );
    }
    let device_name = format!("{} ({})", device.name, device.driver);
    let mut rows = Vec::new();
    let mut generated = Vec::new();
    for &n in &args.objects {
        let faces = args.triangles as usize;
        // Two vertices per face is more than any share needs (a two-face
        // tube has four), so every count is reachable.
        let scene = generate(&format!("generated {n}"), n, 2 * faces, faces).map_err(anyhow::Error::msg)?;
        generated.push(scene.name.clone());
        rows.extend(measure(&device, &scene, args)?);
    }
    for p in &args.scene {
        let scene = load_scene(Some(p)).with_context(|| format!("loading {}", p.display()))?;
        rows.extend(measure(&device, &scene, args)?);
    }
    drop(device);
    report(args, &rows, &device_name, crossover(&rows, &generated))
}

fn report(args: &Args, rows: &[Row], device: &str, crossover: Option<usize>) -> Result<()> {
    let text = Text::default()
        .line(format!(
            "object feeds: {}×{}, enhancement {}, median of {} interleaved frames after 2 warm-up frames, {device}",
            args.width,
            args.height,
            if args.no_enhance { "off" } else { "on" },
            args.frames
        ))
        .grouped(rows, |a, b| a.scene == b.scene)?
        .line(match crossover {
            Some(n) => format!(
                "indirect is no slower than push from {n} objects up (auto switches at {})",
                ObjectFeed::AUTO_CROSSOVER
            ),
            None => "indirect was slower than push at the largest count measured".into(),
        });
    BenchReport {
        json: Report {
            device,
            width: args.width,
            height: args.height,
            frames: args.frames,
            enhance: !args.no_enhance,
            crossover_objects: crossover,
            rows,
        },
        text,
        csv: Csv::of(args.common.csv.as_deref(), rows)?,
        plot: None,
    }
    .emit(args.common.json)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(scene: &str, objects: usize, way: &'static str, wall_ms: f64) -> Row {
        Row {
            scene: scene.into(),
            objects,
            draws: objects as u64,
            way,
            record_ms: 0.0,
            gbuffer_ms: 0.0,
            frame_gpu_ms: 0.0,
            wall_ms,
            wall_over_merged: f64::NAN,
        }
    }

    #[test]
    fn the_crossover_is_where_indirect_stays_ahead() {
        let rows = [
            row("a", 10, "push", 1.0),
            row("a", 10, "indirect", 2.0),
            row("b", 100, "push", 2.0),
            row("b", 100, "indirect", 1.5),
            row("c", 1000, "push", 3.0),
            row("c", 1000, "indirect", 3.5),
            row("d", 10000, "push", 9.0),
            row("d", 10000, "indirect", 4.0),
        ];
        let names: Vec<String> = ["a", "b", "c", "d"].map(String::from).to_vec();
        // b wins, but c loses again: the crossover is d's count.
        assert_eq!(crossover(&rows, &names), Some(10000));
        assert_eq!(crossover(&rows[..6], &names[..3]), None);
    }
}
