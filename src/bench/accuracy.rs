//! `projtex bench accuracy`: error against run time for the ways a frame
//! can evaluate the gradient, at a fixed scene and resolution.
//!
//! Each configuration renders the built-in assembly with a fixed style and
//! reports (a) the max and RMS error in 1/255 units against the per-pixel
//! f64 reference and (b) the GPU time of the G-buffer pass and of the whole
//! frame (timestamps, median over the measured frames after warm-up).

use std::path::PathBuf;

use anyhow::{Context, Result};
use glam::DVec3;
use serde::Serialize;
use serde_json::json;

use super::chart::{self, Chart, Scale, Series};
use super::measure::{interleaved, Subject};
use super::report::{BenchReport, Csv, Plot, Text};
use crate::accuracy::{compare_gbuffer, image_error, supersampled_reference, ReferenceFrame, Supersampled};
use crate::app::load_scene;
use crate::framing::default_view;
use crate::framing::{NamedView, ProjectionKind, ViewSpec};
use crate::gpu::{Device, Instance};
use crate::render::settings::{CurveEval, IntensityFormat, OmegaEval, Origin, RenderSettings, SAMPLE_COUNTS};
use crate::render::{FrameRequest, Renderer};
use crate::scene::default_scene::default_scene;
use crate::scene::Scene;
use crate::style::Style;

/// Arguments of `projtex bench accuracy`.
#[derive(clap::Args, Debug, Clone)]
pub struct Args {
    #[command(flatten)]
    pub common: super::Common,
    /// Also plot error (log scale) against frame time, one label per point (SVG).
    #[arg(long, value_name = "FILE.svg", value_parser = chart::svg_path)]
    pub plot: Option<PathBuf>,
    #[arg(long, default_value_t = 640, value_parser = clap::value_parser!(u32).range(1..))]
    pub width: u32,
    #[arg(long, default_value_t = 480, value_parser = clap::value_parser!(u32).range(1..))]
    pub height: u32,
    /// Measured frames per configuration (after two warm-up frames).
    #[arg(long, default_value_t = 20, value_parser = clap::value_parser!(u32).range(1..))]
    pub frames: u32,
    /// The model of the anti-aliasing rows [default: 2CylinderEngine from
    /// the shared models].
    #[arg(long)]
    pub aa_scene: Option<PathBuf>,
    /// Leave the anti-aliasing rows out.
    #[arg(long)]
    pub no_aa: bool,
}

/// Texel counts compared for baked ω and baked γ.
pub const TEXELS: [u32; 6] = [16, 32, 64, 128, 256, 1024];

/// How far the offset scene is moved (CAD in millimetres placed in
/// georeferenced coordinates).
pub const OFFSET: DVec3 = DVec3::new(1e7, -3e6, 5e6);

/// One measured configuration: a line of the table, the CSV and the JSON.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Row {
    pub configuration: String,
    pub group: &'static str,
    /// In 1/255 units.
    pub max_error_255: f64,
    pub rms_error_255: f64,
    /// Pixels left out of the error as stiff (band edges within the
    /// coordinate's uncertainty).
    pub stiff_pixels: usize,
    pub compared_pixels: usize,
    pub gbuffer_gpu_ms: f64,
    pub frame_gpu_ms: f64,
    pub frame_wall_ms: f64,
    /// RMS over the silhouette pixels (rows compared with a supersampled
    /// reference).
    pub silhouette_rms_255: Option<f64>,
}

/// What `--json` prints.
#[derive(Serialize)]
struct Report<'a> {
    device: &'a str,
    width: u32,
    height: u32,
    frames: u32,
    rows: &'a [Row],
}

/// The fixed style: a smooth γ curve and a banded ω with a fade on every
/// object, hard bands on every fifth.
pub fn bench_style(texels: u32) -> Style {
    let mut objects = Vec::new();
    for k in (0..72).step_by(5) {
        objects.push(json!({"index": k, "gradient": {"q": 4, "f": 1.0, "p": 1.0}}));
    }
    let v = json!({
        "defaults": {
            "gradient": {"q": 6, "f": 0.7, "p": 1.3, "levels": [0.25, 1.0]},
            "transfer": {"curve": [[0, 0.05], [0.3, 0.55], [0.6, 0.7], [1, 1]]}
        },
        "objects": objects,
        "transfer_texels": texels
    });
    Style::from_value(&v, "accuracy bench style", std::path::Path::new(".")).expect("the bench style is valid")
}

struct Config {
    name: String,
    group: &'static str,
    scene: Scene,
    style: Style,
    settings: RenderSettings,
    compare: Compare,
    view: ViewSpec,
}

/// What a configuration's frame is measured against.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Compare {
    /// The G-buffer, pixel by pixel, against the f64 reference.
    Gbuffer,
    /// The output image against [`References`]' image `k` (16 samples per
    /// pixel). With the enhancement on, each reference pixel is darkened by
    /// the frame's own enhancement factor.
    Supersampled { k: usize, enhanced: bool },
}

/// The supersampled references: the built-in assembly with the bench
/// style, then the anti-aliasing model with its default style.
struct References(Vec<crate::accuracy::Supersampled>);

fn configs(extent: [u32; 2], aa: Option<&Scene>) -> Vec<Config> {
    let base = RenderSettings::new(extent);
    let scene = default_scene();
    let mut v = Vec::new();
    let mut add = |name: String, group, scene: &Scene, style: Style, settings: RenderSettings, supersampled: bool| {
        v.push(Config {
            name,
            group,
            scene: scene.clone(),
            style,
            settings,
            compare: match supersampled {
                true => Compare::Supersampled { k: 0, enhanced: false },
                false => Compare::Gbuffer,
            },
            view: ViewSpec::default(),
        });
    };
    add(
        "default: omega shader, gamma baked 128, f16".into(),
        "default",
        &scene,
        bench_style(128),
        base.clone(),
        false,
    );
    for n in TEXELS {
        let s = RenderSettings {
            omega: OmegaEval::Baked { texels: n },
            ..base.clone()
        };
        add(
            format!("omega baked {n}"),
            "omega baked",
            &scene,
            bench_style(128),
            s,
            false,
        );
    }
    for n in TEXELS {
        add(
            format!("gamma baked {n}"),
            "gamma baked",
            &scene,
            bench_style(n),
            base.clone(),
            false,
        );
    }
    add(
        "gamma analytic".into(),
        "gamma analytic",
        &scene,
        bench_style(128),
        RenderSettings {
            curves: CurveEval::Analytic,
            ..base.clone()
        },
        false,
    );
    add(
        "intensity 8-bit".into(),
        "intensity",
        &scene,
        bench_style(128),
        RenderSettings {
            intensity: IntensityFormat::Unorm8,
            ..base.clone()
        },
        false,
    );
    add(
        "no MSAA (vs supersampled)".into(),
        "msaa",
        &scene,
        bench_style(128),
        base.clone(),
        true,
    );
    add(
        "4x MSAA (vs supersampled)".into(),
        "msaa",
        &scene,
        bench_style(128),
        RenderSettings {
            samples: 4,
            ..base.clone()
        },
        true,
    );
    let far = scene.clone().translated(OFFSET);
    add(
        "offset 1e7, rebased".into(),
        "origin",
        &far,
        bench_style(128),
        base.clone(),
        false,
    );
    add(
        "offset 1e7, world coordinates".into(),
        "origin",
        &far,
        bench_style(128),
        RenderSettings {
            origin: Origin::World,
            ..base.clone()
        },
        false,
    );
    // Orthographic: the isometric view, at the origin and 1e7 away.
    for (name, s) in [
        ("orthographic iso", &scene),
        ("orthographic iso, offset 1e7, rebased", &far),
    ] {
        v.push(Config {
            name: name.into(),
            group: "projection",
            scene: s.clone(),
            style: bench_style(128),
            settings: base.clone(),
            compare: Compare::Gbuffer,
            view: ViewSpec {
                projection: ProjectionKind::Orthographic,
                ..ViewSpec::of_orbit(NamedView::Iso.orbit())
            },
        });
    }
    if let Some(model) = aa {
        for enhanced in [false, true] {
            for samples in SAMPLE_COUNTS {
                let mut style = Style::default();
                style.look.edges.enabled = enhanced;
                style.look.unsharp.enabled = enhanced;
                v.push(Config {
                    name: format!(
                        "{}: samples {samples}{}",
                        model.name,
                        if enhanced { ", edges + unsharp" } else { "" }
                    ),
                    group: "antialiasing",
                    scene: model.clone(),
                    style,
                    settings: RenderSettings {
                        samples,
                        keep_factor: enhanced,
                        ..base.clone()
                    },
                    compare: Compare::Supersampled { k: 1, enhanced },
                    view: ViewSpec::default(),
                });
            }
        }
    }
    v
}

/// Coordinate uncertainty used to set stiff pixels apart (as the tests do).
const DELTA: f64 = 1e-5;

/// Supersampling factor per axis of the MSAA pair's reference.
const SUPERSAMPLE: u32 = 4;

fn style_for(c: &Config) -> Style {
    let mut style = c.style.clone();
    if c.compare == (Compare::Supersampled { k: 0, enhanced: false }) {
        // Compared through the output image: the enhancement would change it.
        style.look.edges.enabled = false;
        style.look.unsharp.enabled = false;
    }
    style
}

pub fn run(args: &Args) -> Result<()> {
    let extent = [args.width, args.height];
    let aspect = extent[0] as f64 / extent[1] as f64;
    let instance = Instance::new(false)?;
    let device = Device::new(instance, args.common.device.as_deref())?;
    let device_name = format!("{} ({})", device.name, device.driver);

    let aa_scene = match (args.no_aa, &args.aa_scene) {
        (true, _) => None,
        (false, Some(p)) => Some(load_scene(Some(p))?),
        (false, None) => {
            let p = super::models_dir().join(super::SHARED_MODELS[0]);
            Some(load_scene(Some(&p)).with_context(|| format!("loading {} (set PROJTEX_MODELS)", p.display()))?)
        }
    };
    // Supersampled references (16 samples per pixel) for the MSAA pair and
    // the anti-aliasing rows.
    let mut references = References(vec![reference(&device, &default_scene(), bench_style(128), extent)?]);
    if let Some(s) = &aa_scene {
        references.0.push(reference(&device, s, Style::default(), extent)?);
    }

    // Every configuration lives at once and frames are interleaved, so that
    // load drifting on a noisy machine hits all of them alike.
    let configs = configs(extent, aa_scene.as_ref());
    let mut subjects = Vec::with_capacity(configs.len());
    let mut resolved_sets = Vec::with_capacity(configs.len());
    for c in &configs {
        let style = style_for(c);
        let resolved = style.resolve(&c.scene)?;
        let camera = c.view.camera(&c.scene.bounds(), aspect, c.settings.depth);
        let renderer = Renderer::new(&device, &c.scene, &resolved, &style.look, c.settings.clone())
            .with_context(|| format!("configuration {:?}", c.name))?;
        subjects.push(Subject {
            scene: c.scene.clone(),
            camera,
            renderer,
        });
        resolved_sets.push(resolved);
    }
    let label = format!("{} configurations", configs.len());
    let timings = interleaved(&mut subjects, 2, args.frames, &label)?;
    let mut rows = Vec::new();
    for ((c, s), (resolved, t)) in configs
        .iter()
        .zip(&mut subjects)
        .zip(resolved_sets.iter().zip(&timings))
    {
        let req = match c.compare {
            Compare::Gbuffer => FrameRequest {
                gbuffer: true,
                ..Default::default()
            },
            Compare::Supersampled { enhanced, .. } => FrameRequest {
                output: true,
                enhance: enhanced,
                ..Default::default()
            },
        };
        let out = s.renderer.render(&c.scene, &s.camera, req)?;
        let mut silhouette = None;
        let (max_error, rms_error, stiff, compared) = if let Compare::Supersampled { k, .. } = c.compare {
            let img = out.image.context("read back")?;
            let reference = &references.0[k];
            let e = image_error(&img, reference, out.enhance.as_deref());
            silhouette = Some(e.silhouette_rms * 255.0);
            (e.max, e.rms, 0, reference.values.len())
        } else {
            let g = out.gbuffer.context("read back")?;
            let frame = ReferenceFrame {
                scene: &c.scene,
                resolved,
                camera: &s.camera,
                origin: s.renderer.origin(),
                gbuffer: &g,
            };
            let cmp = compare_gbuffer(&frame, DELTA);
            (cmp.max_error, cmp.rms_error, cmp.stiff, cmp.compared)
        };
        rows.push(Row {
            configuration: c.name.clone(),
            group: c.group,
            max_error_255: max_error * 255.0,
            rms_error_255: rms_error * 255.0,
            stiff_pixels: stiff,
            compared_pixels: compared,
            gbuffer_gpu_ms: t.median_gbuffer(),
            frame_gpu_ms: t.median_frame_gpu(),
            frame_wall_ms: t.median_wall(),
            silhouette_rms_255: silhouette,
        });
    }
    drop(subjects);
    drop(device);
    report(args, &rows, &device_name, extent)
}

fn report(args: &Args, rows: &[Row], device: &str, extent: [u32; 2]) -> Result<()> {
    let text = Text::default()
        .line(format!(
            "accuracy against run time: {}×{}, median of {} interleaved frames per configuration after 2 warm-up frames, {device}",
            extent[0], extent[1], args.frames
        ))
        .line(
            "(the MSAA and anti-aliasing rows are compared through the 8-bit output image with 16 samples per pixel, box-filtered; with edges + unsharp the reference is darkened by the frame's own factor)",
        )
        .table(rows)?;
    BenchReport {
        json: Report {
            device,
            width: extent[0],
            height: extent[1],
            frames: args.frames,
            rows,
        },
        text,
        csv: Csv::of(args.common.csv.as_deref(), rows)?,
        plot: args.plot.as_deref().map(|path| Plot {
            path,
            charts: vec![plot(rows, extent)],
            columns: 1,
            panel: (1400, 900),
        }),
    }
    .emit(args.common.json)
}

/// The 16-sample reference of a scene at the default view: its G-buffer at
/// 4× the size in each direction, each sample's f64 value, box-filtered.
fn reference(
    device: &std::sync::Arc<Device>,
    scene: &Scene,
    mut style: Style,
    extent: [u32; 2],
) -> Result<Supersampled> {
    style.look.edges.enabled = false;
    style.look.unsharp.enabled = false;
    let resolved = style.resolve(scene)?;
    let bounds = scene.bounds();
    let camera = default_view(&bounds, extent);
    let big = RenderSettings::new([extent[0] * SUPERSAMPLE, extent[1] * SUPERSAMPLE]);
    let mut r = Renderer::new(device, scene, &resolved, &style.look, big).context("the supersampled reference")?;
    let req = FrameRequest {
        gbuffer: true,
        ..Default::default()
    };
    let g = r.render(scene, &camera, req)?.gbuffer.context("read back")?;
    let frame = ReferenceFrame {
        scene,
        resolved: &resolved,
        camera: &camera,
        origin: r.origin(),
        gbuffer: &g,
    };
    Ok(supersampled_reference(
        &frame,
        style.look.display.background[0],
        SUPERSAMPLE,
    ))
}

/// Max error (log) against GPU frame time, one series per group and a
/// label on every point.
fn plot(rows: &[Row], extent: [u32; 2]) -> Chart {
    let mut c = Chart::new(
        format!("error against GPU frame time, {}x{}", extent[0], extent[1]),
        "GPU frame time (ms)",
        "max error (1/255)",
    );
    c.y_scale = Scale::Log10;
    let mut groups: Vec<&str> = rows.iter().map(|r| r.group).collect();
    groups.dedup();
    for (k, g) in groups.into_iter().enumerate() {
        let pts: Vec<&Row> = rows.iter().filter(|r| r.group == g).collect();
        // An exact result would fall off the log axis.
        c.series.push(
            Series::scatter(
                g,
                pts.iter()
                    .map(|r| (r.frame_gpu_ms, r.max_error_255.max(1e-3)))
                    .collect(),
            )
            .with_labels(pts.iter().map(|r| r.configuration.clone()).collect())
            .with_color(k),
        );
    }
    c
}
