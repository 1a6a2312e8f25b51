//! The `projtex` command line.

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::{Context, Result};
use clap::{Parser, Subcommand};

use projtex::app::{self, RenderJob};
use projtex::camera::Orbit;
use projtex::render::settings::Selection;

#[derive(Parser)]
#[command(
    name = "projtex",
    version,
    about = "Projective gradient shading of technical 3D models on Vulkan"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Render a glTF scene (or the built-in assembly) to a PNG.
    Render(RenderArgs),
    /// Measure: accuracy against run time, bounding boxes, ...
    Bench {
        #[command(subcommand)]
        which: BenchCommand,
    },
    /// Open a window to select parts, shape their gradients and save the style.
    View(ViewArgs),
    /// Print a scene's counts and per-object bounds.
    Info(InfoArgs),
}

#[derive(Subcommand)]
enum BenchCommand {
    /// Error against the f64 reference against GPU time, per way of evaluating the gradient.
    Accuracy(projtex::bench::accuracy::Args),
    /// Push constants against indirect multi-draws, from 10 to 100,000 objects: where `auto` switches.
    Draws(Traced<projtex::bench::draws::Args>),
    /// Error against GPU time for ways of computing the enhancement pass.
    Enhance(projtex::bench::enhance::Args),
    /// Oriented-box volume against the exact minimum, and time per 100,000 vertices.
    Obb(projtex::bench::obb::Args),
    /// The paper's initial styles against contrast-aware ones: tones near the background, weak borders.
    Defaults(projtex::bench::defaults::Args),
    /// Frames per second of every shading model on the paper's datasets (its Table 2).
    Shading(projtex::bench::shading::Args),
    /// CPU and GPU cost per object, for four ways of getting per-object parameters to the shaders.
    Overhead(Traced<projtex::bench::overhead::Args>),
    /// Segments made by `--segment` on the shared models, time per million triangles, engine parts recovered.
    Segment(projtex::bench::segment::Args),
    /// Shader modules and SPIR-V bytes per program, against the build's limits, and the binary's size.
    Shaders(projtex::bench::shaders::Args),
}

// The scene that `render`, `view` and `info` load. Flattened last in each,
// so that `--segment` stays the last option of their help.
#[derive(clap::Args)]
struct SceneArgs {
    /// A .gltf or .glb file; the built-in assembly when left out.
    scene: Option<PathBuf>,
    /// Split every mesh object into parts after loading: `components`
    /// (connected after welding coincident vertices) or `angle=DEG` (also
    /// at edges sharper than DEG degrees). Parts are named NAME#K.
    #[arg(long, value_parser = projtex::scene::segment::Mode::parse)]
    segment: Option<projtex::scene::segment::Mode>,
}

/// The view flags of `render` and `view`.
#[derive(clap::Args)]
struct ViewFlags {
    /// A standard view of technical drawing, framing the whole model:
    /// front, back, left, right, top, bottom, iso, dimetric or trimetric
    /// (+Y up; the front view looks along −Z). Replaces the style's view
    /// direction; --camera wins over it.
    #[arg(long, value_parser = projtex::framing::NamedView::parse)]
    view: Option<projtex::framing::NamedView>,
    /// perspective or orthographic [default: the style's, else perspective].
    #[arg(long, value_parser = projtex::framing::ProjectionKind::parse)]
    projection: Option<projtex::framing::ProjectionKind>,
}

#[derive(clap::Args)]
struct RenderArgs {
    #[arg(long, default_value = "projtex.png")]
    out: PathBuf,
    /// Image width [default: 1024, or the script's viewport].
    #[arg(long)]
    width: Option<u32>,
    /// Image height [default: 768, or the script's viewport].
    #[arg(long)]
    height: Option<u32>,
    /// A style file (JSON): gradients, transfer functions, enhancement.
    #[arg(long)]
    style: Option<PathBuf>,
    /// Orbit camera: AZIMUTH,ELEVATION[,ZOOM] in degrees [default: the
    /// style's view, else 35,25,1].
    #[arg(long, value_parser = Orbit::parse)]
    camera: Option<Orbit>,
    #[command(flatten)]
    view: ViewFlags,
    /// Samples per pixel: 1 (no anti-aliasing), 4 (MSAA), 9 (3×3
    /// supersampling) or 36 (both) [default: the style's display.samples,
    /// else 9].
    #[arg(long, value_parser = parse_samples)]
    samples: Option<u32>,
    /// A transparent background: RGBA with straight alpha, coverage at
    /// silhouettes.
    #[arg(long)]
    transparent: bool,
    /// Turn edge enhancement off.
    #[arg(long)]
    no_edges: bool,
    /// Turn unsharp masking of the depth buffer off.
    #[arg(long)]
    no_unsharp: bool,
    /// Print GPU time per pass.
    #[arg(long)]
    timings: bool,
    /// Count pipeline statistics per pass (vertices, primitives, shader
    /// invocations) and derive overdraw and enhancement invocations per
    /// pixel; shown by --timings and --json. Without it no query exists.
    #[arg(long)]
    stats: bool,
    /// Print one JSON object with counts, passes and validation on stdout.
    #[arg(long)]
    json: bool,
    /// Draw a scale legend in the lower left corner: a bar of 5 bands per
    /// band length of the metric objects, labelled (glTF files in metres,
    /// the built-in assembly in millimetres).
    #[arg(long)]
    legend: bool,
    /// What one scene unit is for the legend's labels: m, cm, mm or um
    /// [default: m for glTF files, mm for the built-in assembly].
    #[arg(long, value_parser = projtex::legend::SceneUnit::parse)]
    legend_unit: Option<projtex::legend::SceneUnit>,
    /// Run with the Vulkan validation layer (and synchronization validation)
    /// and count its errors and warnings.
    #[arg(long)]
    validate: bool,
    /// Use the device whose name contains this text.
    #[arg(long)]
    device: Option<String>,
    /// Frames to render; timings are medians over them.
    #[arg(long, default_value_t = 1)]
    frames: u32,
    /// Shading model for every object: gradient (default), phong, gooch or cel.
    /// A style file's per-object choices still apply on top.
    #[arg(long, value_parser = projtex::shading::ShadingModel::parse)]
    shading: Option<projtex::shading::ShadingModel>,
    /// How the enhancement pass is computed: runs (default), separate (the
    /// four-dispatch reference), tile-16x16 or tile-32x8 (shared memory).
    #[arg(long, value_parser = projtex::render::settings::EnhanceMethod::parse)]
    enhance: Option<projtex::render::settings::EnhanceMethod>,
    /// How objects reach the G-buffer shaders: push (constants per object),
    /// indirect (a storage buffer and one indirect multi-draw per shading
    /// model) or auto (indirect from a measured object count up; default).
    #[arg(long, value_parser = projtex::render::settings::ObjectFeed::parse)]
    objects_via: Option<projtex::render::settings::ObjectFeed>,
    /// Evaluate curve transfer functions in the shader instead of baking them.
    #[arg(long)]
    analytic_curves: bool,
    /// Object ids to highlight, comma-separated; the first is the reference.
    #[arg(long, value_delimiter = ',')]
    highlight: Vec<u32>,
    /// Replay an interaction script (JSON events and steps) before the
    /// final frame; its screenshots and styles go beside --out.
    #[arg(long)]
    script: Option<PathBuf>,
    /// Write a RenderDoc capture of the frame (the last one with
    /// --frames) to this file. Needs RenderDoc's library (librenderdoc.so).
    #[arg(long, value_name = "FILE.rdc", conflicts_with = "script")]
    capture: Option<PathBuf>,
    #[command(flatten)]
    trace: TraceArg,
    #[command(flatten)]
    scene: SceneArgs,
}

/// `--trace`, shared by the commands that can write a timeline.
#[derive(clap::Args, Clone)]
struct TraceArg {
    /// Write a timeline of CPU spans and GPU passes to this file, in the
    /// Chrome trace-event format (Perfetto UI and chrome://tracing open it).
    #[arg(long, value_name = "FILE.json")]
    trace: Option<PathBuf>,
}

#[derive(clap::Args)]
struct ViewArgs {
    /// A style file to start from and save to (it need not exist yet).
    #[arg(long)]
    style: Option<PathBuf>,
    /// Window width in pixels.
    #[arg(long, default_value_t = 1024)]
    width: u32,
    /// Window height in pixels.
    #[arg(long, default_value_t = 768)]
    height: u32,
    /// Use the device whose name contains this text.
    #[arg(long)]
    device: Option<String>,
    /// Present mode: fifo (vsync), mailbox or immediate.
    #[arg(long, default_value = "fifo", value_parser = projtex::gpu::swapchain::PresentMode::parse)]
    present: projtex::gpu::swapchain::PresentMode,
    /// Run with the Vulkan validation layer and count its messages; the exit
    /// code is 3 if it reported an error.
    #[arg(long)]
    validate: bool,
    /// The start-up view: AZIMUTH,ELEVATION[,ZOOM] in degrees.
    #[arg(long, value_parser = Orbit::parse)]
    camera: Option<Orbit>,
    /// Samples per pixel of the frame drawn once the window is idle (drags
    /// draw 1) [default: the style's display.samples, else render's].
    #[arg(long, value_parser = parse_samples)]
    samples: Option<u32>,
    #[command(flatten)]
    view: ViewFlags,
    /// F12 (or the panel's Capture button) writes a RenderDoc capture of
    /// the next frame, a full scene frame, to this file (then FILE-2.rdc,
    /// …). Under `renderdoccmd capture`, F12 works without it.
    #[arg(long, value_name = "FILE.rdc")]
    capture: Option<PathBuf>,
    #[command(flatten)]
    trace: TraceArg,
    #[command(flatten)]
    scene: SceneArgs,
}

#[derive(clap::Args)]
struct InfoArgs {
    #[arg(long)]
    json: bool,
    #[command(flatten)]
    scene: SceneArgs,
}

fn run() -> Result<ExitCode> {
    match Cli::parse().command {
        Command::Render(a) => traced(&a.trace, "projtex render", || render(&a)),
        Command::Bench { which } => bench(which),
        Command::View(a) => traced(&a.trace.clone(), "projtex view", || view(a)),
        Command::Info(a) => info(&a),
    }
}

/// A bench's own arguments and `--trace`.
#[derive(clap::Args)]
struct Traced<A: clap::Args> {
    #[command(flatten)]
    bench: A,
    #[command(flatten)]
    trace: TraceArg,
}

/// Runs `f` recording a timeline when `--trace` asks for one, and writes
/// it (also when `f` fails: what led up to a failure is worth seeing).
fn traced(arg: &TraceArg, process: &str, f: impl FnOnce() -> Result<ExitCode>) -> Result<ExitCode> {
    let Some(path) = &arg.trace else {
        return f();
    };
    // Refused before the work, not after it.
    projtex::output::write_target(path).with_context(|| format!("--trace {}", path.display()))?;
    projtex::trace::start(process);
    let result = f();
    if let Some(r) = projtex::trace::finish() {
        projtex::output::write_atomic(path, &r.to_json()).with_context(|| format!("writing {}", path.display()))?;
        eprintln!("wrote {} ({} spans)", path.display(), r.events.len());
    }
    result
}

fn bench(which: BenchCommand) -> Result<ExitCode> {
    match which {
        BenchCommand::Accuracy(a) => projtex::bench::accuracy::run(&a)?,
        BenchCommand::Draws(a) => traced(&a.trace.clone(), "projtex bench draws", || {
            projtex::bench::draws::run(&a.bench).map(|()| ExitCode::SUCCESS)
        })
        .map(drop)?,
        BenchCommand::Enhance(a) => projtex::bench::enhance::run(&a)?,
        BenchCommand::Obb(a) => projtex::bench::obb::run(&a)?,
        BenchCommand::Defaults(a) => projtex::bench::defaults::run(&a)?,
        BenchCommand::Shading(a) => projtex::bench::shading::run(&a)?,
        BenchCommand::Overhead(a) => traced(&a.trace.clone(), "projtex bench overhead", || {
            projtex::bench::overhead::run(&a.bench).map(|()| ExitCode::SUCCESS)
        })
        .map(drop)?,
        BenchCommand::Shaders(a) => projtex::bench::shaders::run(&a)?,
        BenchCommand::Segment(a) => projtex::bench::segment::run(&a)?,
    }
    Ok(ExitCode::SUCCESS)
}

fn view(a: ViewArgs) -> Result<ExitCode> {
    projtex::view::run(projtex::view::ViewArgs {
        scene: a.scene.scene,
        style: a.style,
        size: [a.width, a.height],
        device: a.device,
        present: a.present,
        validate: a.validate,
        segment: a.scene.segment,
        orbit: a.camera.or(a.view.view.map(|v| v.orbit())),
        projection: a.view.projection,
        samples: a.samples,
        capture: a.capture,
    })
}

fn info(a: &InfoArgs) -> Result<ExitCode> {
    let s = app::load_scene_segmented(a.scene.scene.as_deref(), a.scene.segment)?;
    if a.json {
        println!("{}", serde_json::to_string_pretty(&app::info_json(&s))?);
        return Ok(ExitCode::SUCCESS);
    }
    let st = &s.stats;
    println!(
        "{}: {} objects, {} draws, {} vertices, {} triangles",
        s.name,
        s.objects.len(),
        st.draws,
        st.vertices,
        st.triangles
    );
    for n in &s.notes {
        println!("note: {n}");
    }
    if let Some(g) = &s.segmentation {
        println!(
            "segmented ({}): {} objects split into {}, {} objects now, {:.1} ms",
            g.mode, g.split_objects, g.segments_made, g.objects_after, g.total_ms
        );
    }
    println!(
        "{:>5}  {:<32} {:>6}  {:>34}  {:>34}",
        "id", "name", "draws", "aabb size", "obb extents"
    );
    for o in &s.objects {
        let a = o.aabb.size();
        let e = o.obb.half_extents * 2.0;
        println!(
            "{:>5}  {:<32} {:>6}  {:>10.4} {:>10.4} {:>10.4}  {:>10.4} {:>10.4} {:>10.4}",
            o.id,
            o.name,
            o.draws.len(),
            a.x,
            a.y,
            a.z,
            e.x,
            e.y,
            e.z
        );
    }
    Ok(ExitCode::SUCCESS)
}

fn render(a: &RenderArgs) -> Result<ExitCode> {
    let script = match &a.script {
        Some(p) => Some(projtex::script::Script::load(p)?),
        None => None,
    };
    if a.stats && script.is_some() {
        anyhow::bail!("--stats counts plain renders; it cannot be combined with --script");
    }
    let [width, height] = extent(a, script.as_ref())?;
    let job = render_job(a, script.as_ref(), [width, height]);
    let mut report = match &script {
        Some(s) => {
            let (report, written) = projtex::script::render(&job, s, &a.out)?;
            for p in written.screenshots.iter().chain(&written.styles) {
                eprintln!("wrote {}", p.display());
            }
            report
        }
        None => app::render(&job)?,
    };
    if a.legend {
        let unit = a.legend_unit.unwrap_or(match a.scene.scene {
            Some(_) => projtex::legend::SceneUnit::METRE,
            None => projtex::legend::SceneUnit::MILLIMETRE,
        });
        let scale = projtex::legend::pixels_per_unit(&report.camera, report.image.height());
        projtex::legend::draw(&mut report.image, &report.resolved, unit, scale).map_err(anyhow::Error::msg)?;
    }
    {
        let _png = projtex::trace::span("png encode and write");
        projtex::output::write_png(&a.out, &report.image)?;
    }
    if a.json {
        println!("{}", serde_json::to_string_pretty(&report.to_json(&a.out))?);
    } else {
        eprintln!(
            "wrote {} ({}×{}, {} objects, {} triangles) on {}",
            a.out.display(),
            width,
            height,
            report.scene.objects.len(),
            report.scene.stats.triangles,
            report.device
        );
    }
    if a.timings {
        print_timings(&report);
    }
    let (errors, warnings) = report.validation_counts();
    if a.validate {
        if !a.json {
            eprintln!("validation: {errors} error(s), {warnings} warning(s)");
        }
        if errors > 0 {
            return Ok(ExitCode::from(3));
        }
    }
    Ok(ExitCode::SUCCESS)
}

/// What `render`'s flags ask for, at `extent`.
fn render_job(a: &RenderArgs, script: Option<&projtex::script::Script>, extent: [u32; 2]) -> RenderJob {
    let mut settings = projtex::render::RenderSettings::new(extent);
    // A script's session picks, which needs one sample per pixel.
    if script.is_none() {
        settings.samples = projtex::render::settings::DEFAULT_SAMPLES;
    }
    if let Some(m) = a.enhance {
        settings.enhance = m;
    }
    if let Some(f) = a.objects_via {
        settings.objects = f;
    }
    settings.statistics = a.stats;
    if a.analytic_curves {
        settings.curves = projtex::render::settings::CurveEval::Analytic;
    }
    RenderJob {
        scene: a.scene.scene.clone(),
        style: a.style.clone(),
        settings,
        orbit: a
            .camera
            .or(a.view.view.map(|v| v.orbit()))
            .or_else(|| script.and_then(|s| s.camera)),
        projection: a.view.projection,
        no_edges: a.no_edges,
        no_unsharp: a.no_unsharp,
        shading: a.shading,
        validate: a.validate,
        device: a.device.clone(),
        frames: a.frames,
        selection: Selection {
            reference: a.highlight.first().copied(),
            ids: a.highlight.clone(),
        },
        segment: a.scene.segment,
        samples: a.samples,
        transparent: a.transparent,
        capture: a.capture.clone(),
        ..RenderJob::default()
    }
}

/// `render --timings`: GPU time per pass and dispatch, then the CPU's.
fn print_timings(report: &app::RenderReport) {
    eprintln!("{:<10} {:>10}", "pass", "gpu ms");
    let ms = |t: Option<f64>| t.map_or("n/a".into(), |m| format!("{m:.3}"));
    for p in &report.passes {
        eprintln!("{:<10} {:>10}", p.name, ms(p.gpu_ms));
        for d in &p.dispatches {
            eprintln!("  {:<12} {:>8}", d.name, ms(d.gpu_ms));
        }
    }
    eprintln!("{:<10} {:>10.3}", "record", report.record_ms);
    eprintln!("{:<10} {:>10.3}", "frame", report.frame_ms);
    if let Some(s) = &report.statistics {
        eprint!("{}", s.table(&report.passes));
    }
}

fn parse_samples(s: &str) -> Result<u32, String> {
    let n: u64 = s.parse().map_err(|_| format!("{s:?} is not a whole number"))?;
    projtex::render::settings::check_samples(n)
}

/// The image size: the flags, else the script's viewport, else 1024×768. A
/// script's positions refer to its viewport, so flags that disagree with it
/// are an error.
fn extent(a: &RenderArgs, script: Option<&projtex::script::Script>) -> Result<[u32; 2]> {
    let viewport = script.and_then(|s| s.viewport);
    let size = [
        a.width.or(viewport.map(|v| v[0])).unwrap_or(1024),
        a.height.or(viewport.map(|v| v[1])).unwrap_or(768),
    ];
    if let (Some(v), Some(s)) = (viewport, script) {
        if v != size {
            anyhow::bail!(
                "{}: viewport: the script's positions are for {}×{}, but --width/--height ask for {}×{}",
                s.file,
                v[0],
                v[1],
                size[0],
                size[1]
            );
        }
    }
    Ok(size)
}

fn main() -> ExitCode {
    // Rust ignores SIGPIPE, so `projtex info --json | head` would panic in
    // println!; a command-line tool should end quietly like any other.
    #[cfg(unix)]
    // SAFETY: called first, before any thread exists; SIG_DFL is a valid
    // disposition for SIGPIPE.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
    env_logger::Builder::from_env(env_logger::Env::default().default_filter_or("warn")).init();
    match run() {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::FAILURE
        }
    }
}
