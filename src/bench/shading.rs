//! `projtex bench shading`: the paper's Table 2 redone. Frames per second
//! of each shading model, with and without the enhancement pass, on the
//! five Table 1 datasets (generated with exactly their counts) and the
//! shared real models, at 1600×1200 with the whole model visible, no
//! culling and every object with its own feature set (the paper's worst
//! case); and the same scene merged into one object as the limit.

use anyhow::{Context, Result};
use serde::Serialize;
use serde_json::json;

use super::datasets::{generate, TABLE_1};
use super::measure::{interleaved, Subject};
use super::report::{BenchReport, Csv, Text};
use crate::app::load_scene;
use crate::framing::default_view;
use crate::gpu::{Device, Instance};
use crate::render::frame_statistics::FrameStatistics;
use crate::render::settings::ObjectFeed;
use crate::render::FrameRequest;
use crate::render::{RenderSettings, Renderer};
use crate::scene::Scene;
use crate::shading::ShadingModel;
use crate::style::Style;

#[derive(clap::Args, Debug, Clone)]
pub struct Args {
    #[command(flatten)]
    pub common: super::Common,
    #[arg(long, default_value_t = 1600, value_parser = clap::value_parser!(u32).range(1..))]
    pub width: u32,
    #[arg(long, default_value_t = 1200, value_parser = clap::value_parser!(u32).range(1..))]
    pub height: u32,
    /// Measured frames per configuration (after two warm-up frames).
    #[arg(long, default_value_t = 30, value_parser = clap::value_parser!(u32).range(1..))]
    pub frames: u32,
    /// Leave out the shared real models (for a quick run).
    #[arg(long)]
    pub generated_only: bool,
    /// Also count pipeline statistics: the G-buffer's fragment-shader
    /// invocations and overdraw per configuration, so that a frame's cost
    /// can be split into what each draw and each fragment costs. The
    /// queries run in the timed frames too.
    #[arg(long)]
    pub stats: bool,
}

/// One configuration of one dataset: a line of the table, the CSV and the
/// JSON.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Row {
    pub dataset: String,
    pub objects: usize,
    pub vertices: u64,
    pub triangles: u64,
    /// A shading model's name, or "merged" for the one-object limit.
    pub technique: String,
    pub enhance: bool,
    pub gpu_fps: f64,
    pub wall_fps: f64,
    pub gbuffer_gpu_ms: f64,
    pub enhance_gpu_ms: f64,
    /// With `--stats` only (the columns are left out otherwise): the
    /// G-buffer pass's fragment-shader invocations, and those ÷ covered
    /// pixels.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub gbuffer_fs_invocations: Option<u64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub overdraw: Option<f64>,
}

/// Gradient FPS over Phong FPS for one dataset and enhancement setting.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Ratio {
    pub dataset: String,
    pub enhance: bool,
    /// From GPU timestamps.
    pub gpu: f64,
    /// From the wall clock.
    pub wall: f64,
}

/// What `--json` prints.
#[derive(Serialize)]
struct Report<'a> {
    device: &'a str,
    width: u32,
    height: u32,
    frames: u32,
    rows: &'a [Row],
    gradient_over_phong: &'a [Ratio],
}

/// Every object gets its own feature set: the parameters vary with the
/// index, so no two neighbours share push constants.
pub fn per_object_style(objects: usize, model: ShadingModel, enhance: bool) -> Style {
    let list: Vec<_> = (0..objects)
        .map(|k| {
            json!({"index": k, "gradient": {"q": 3 + k % 5, "f": 0.2 + 0.1 * (k % 5) as f64, "p": 0.8 + 0.1 * (k % 7) as f64}})
        })
        .collect();
    let v = json!({"defaults": {"shading": model.name()}, "objects": list});
    let mut style = Style::from_value(&v, "shading bench style", std::path::Path::new(".")).expect("valid");
    style.look.edges.enabled = enhance;
    style.look.unsharp.enabled = enhance;
    style
}

fn datasets(args: &Args) -> Result<Vec<Scene>> {
    let mut v = Vec::new();
    for (name, o, vert, f) in TABLE_1 {
        v.push(generate(name, o, vert, f).map_err(anyhow::Error::msg)?);
    }
    if !args.generated_only {
        let dir = super::models_dir();
        for f in [
            "2CylinderEngine/2CylinderEngine.gltf",
            "OpenMATERIAL_truck/truck_example.gltf",
            "ToyCar/ToyCar.gltf",
            "WestRiverSideHospital/electrical.gltf",
        ] {
            let p = dir.join(f);
            v.push(load_scene(Some(&p)).with_context(|| format!("loading {} (set PROJTEX_MODELS)", p.display()))?);
        }
    }
    Ok(v)
}

pub fn run(args: &Args) -> Result<()> {
    let extent = [args.width, args.height];
    let instance = Instance::new(false)?;
    let device = Device::profiled(
        instance,
        args.common.device.as_deref(),
        crate::app::profiling(args.stats),
    )?;
    let device_name = format!("{} ({})", device.name, device.driver);
    let mut rows = Vec::new();
    let sets = datasets(args)?;
    let count = sets.len();
    for (d, scene) in sets.into_iter().enumerate() {
        let bounds = scene.bounds();
        let camera = default_view(&bounds, extent);
        // (technique, enhance, scene, style, object feed) per configuration
        // of this dataset; "indirect" is the gradient drawn indirectly
        // whatever the object count (auto does so from its crossover).
        let mut configs: Vec<(String, bool, Scene, Style, ObjectFeed)> = Vec::new();
        for model in ShadingModel::ALL {
            for enhance in [false, true] {
                configs.push((
                    model.name().into(),
                    enhance,
                    scene.clone(),
                    per_object_style(scene.objects.len(), model, enhance),
                    ObjectFeed::Auto,
                ));
            }
        }
        for enhance in [false, true].into_iter().filter(|_| device.indirect_draws()) {
            configs.push((
                "indirect".into(),
                enhance,
                scene.clone(),
                per_object_style(scene.objects.len(), ShadingModel::Gradient, enhance),
                ObjectFeed::Indirect,
            ));
        }
        let merged = scene.merged();
        for enhance in [false, true] {
            configs.push((
                "merged".into(),
                enhance,
                merged.clone(),
                per_object_style(1, ShadingModel::Gradient, enhance),
                ObjectFeed::Push,
            ));
        }
        let mut subjects = Vec::new();
        for (_, _, s, style, objects) in &configs {
            let resolved = style.resolve(s)?;
            let settings = RenderSettings {
                objects: *objects,
                statistics: args.stats,
                ..RenderSettings::new(extent)
            };
            let renderer = Renderer::new(&device, s, &resolved, &style.look, settings)?;
            subjects.push(Subject {
                scene: s.clone(),
                camera,
                renderer,
            });
        }
        let label = format!("dataset {}/{count} {}", d + 1, scene.name);
        let timings = interleaved(&mut subjects, 2, args.frames, &label)?;
        let counted: Vec<Option<(u64, f64)>> = match args.stats {
            true => subjects.iter_mut().map(overdraw).collect::<Result<_>>()?,
            false => vec![None; subjects.len()],
        };
        drop(subjects);
        for (((technique, enhance, s, _, _), t), counted) in configs.into_iter().zip(timings).zip(counted) {
            rows.push(Row {
                dataset: scene.name.clone(),
                objects: s.objects.len(),
                vertices: scene.stats.vertices,
                triangles: scene.stats.triangles,
                technique,
                enhance,
                gpu_fps: 1000.0 / t.median_frame_gpu(),
                wall_fps: 1000.0 / t.median_wall(),
                gbuffer_gpu_ms: t.median_gbuffer(),
                enhance_gpu_ms: t.median_enhance(),
                gbuffer_fs_invocations: counted.map(|c| c.0),
                overdraw: counted.map(|c| c.1),
            });
        }
    }
    drop(device);
    report(args, &rows, &device_name, extent)
}

/// One more frame of `s`, untimed, with its G-buffer read back to count
/// covered pixels: the G-buffer's fragment-shader invocations and overdraw.
fn overdraw(s: &mut Subject) -> Result<Option<(u64, f64)>> {
    let req = FrameRequest {
        gbuffer: true,
        ..FrameRequest::default()
    };
    let out = s.renderer.render(&s.scene, &s.camera, req)?;
    let settings = s.renderer.settings();
    let ids = out.gbuffer.as_ref().map(|g| g.ids.as_slice());
    let figures = FrameStatistics::derive(&out.passes, ids, settings.extent, settings.samples);
    let fragments = out
        .passes
        .iter()
        .find(|p| p.name == "gbuffer")
        .and_then(|p| p.statistics);
    Ok(fragments
        .zip(figures.and_then(|f| f.overdraw))
        .map(|(c, o)| (c.fragment_invocations, o)))
}

/// Gradient FPS over Phong FPS per dataset and enhancement setting.
pub fn ratios(rows: &[Row]) -> Vec<Ratio> {
    let mut out = Vec::new();
    for r in rows.iter().filter(|r| r.technique == "gradient") {
        if let Some(p) = rows
            .iter()
            .find(|p| p.dataset == r.dataset && p.enhance == r.enhance && p.technique == "phong")
        {
            out.push(Ratio {
                dataset: r.dataset.clone(),
                enhance: r.enhance,
                gpu: r.gpu_fps / p.gpu_fps,
                wall: r.wall_fps / p.wall_fps,
            });
        }
    }
    out
}

fn report(args: &Args, rows: &[Row], device: &str, extent: [u32; 2]) -> Result<()> {
    let ratios = ratios(rows);
    let text = Text::default()
        .line(format!(
            "shading models: {}×{}, median of {} interleaved frames after 2 warm-up frames, {device}",
            extent[0], extent[1], args.frames
        ))
        .grouped(rows, |a, b| a.dataset == b.dataset)?
        .line("\nGradient / Phong (goal: at least 0.98):")
        .table(&ratios)?;
    BenchReport {
        json: Report {
            device,
            width: extent[0],
            height: extent[1],
            frames: args.frames,
            rows,
            gradient_over_phong: &ratios,
        },
        text,
        csv: Csv::of(args.common.csv.as_deref(), rows)?,
        plot: None,
    }
    .emit(args.common.json)
}
