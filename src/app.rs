//! What the CLI does, as library functions the tests can call: load a scene
//! (file or built-in), resolve its style, render frames, report.

use std::path::{Path, PathBuf};
use std::sync::Arc;

use anyhow::{Context, Result};
use serde_json::{json, Value};

use crate::camera::{Camera, Orbit};
use crate::framing::{ProjectionKind, ViewSpec};
use crate::gpu::{Device, Instance, Profiling, ValidationLog};
use crate::look::Resolved;
use crate::render::frame_statistics::FrameStatistics;
use crate::render::renderer::GBufferReadback;
use crate::render::settings::Selection;
use crate::render::{FrameRequest, PassTiming, RenderSettings, Renderer};
use crate::scene::segment::{self, Mode};
use crate::scene::{default_scene::default_scene, gltf, Scene};
use crate::style::Style;
use crate::timing::FrameSeries;
use crate::trace;

mod capture;
pub use capture::FrameCapture;

/// Loads a glTF file, or the built-in assembly when `path` is `None`.
pub fn load_scene(path: Option<&Path>) -> Result<Scene> {
    let _span = trace::span("load scene");
    match path {
        None => Ok(default_scene()),
        Some(p) => Ok(gltf::load(p)?),
    }
}

/// `load_scene`, then `--segment` when asked: every object split into its
/// components or smooth regions before the renderer sees the scene.
pub fn load_scene_segmented(path: Option<&Path>, segment: Option<Mode>) -> Result<Scene> {
    let scene = load_scene(path)?;
    Ok(match segment {
        Some(mode) => {
            let _span = trace::span("segment");
            segment::segment_scene(&scene, mode)
        }
        None => scene,
    })
}

#[derive(Clone, Debug)]
pub struct RenderJob {
    pub scene: Option<PathBuf>,
    pub style: Option<PathBuf>,
    /// Size and precision settings; the selection and labels come from the
    /// fields below.
    pub settings: RenderSettings,
    /// `--camera` or `--view`: replaces the style's direction, zoom and
    /// target (see [`ViewSpec::overridden`]).
    pub orbit: Option<Orbit>,
    /// `--projection`: replaces the style's projection.
    pub projection: Option<ProjectionKind>,
    /// A camera to use instead of the view (its depth convention must
    /// match `settings.depth`).
    pub camera: Option<Camera>,
    pub no_edges: bool,
    pub no_unsharp: bool,
    /// Overrides the style's default shading model (per-object choices in
    /// the style still apply).
    pub shading: Option<crate::shading::ShadingModel>,
    pub validate: bool,
    pub device: Option<String>,
    pub frames: u32,
    /// Frames rendered first and left out of the timing medians (the first
    /// frame on lavapipe includes shader compilation).
    pub warmup: u32,
    pub selection: Selection,
    pub read_gbuffer: bool,
    pub read_enhance: bool,
    /// `--segment`: split objects after loading.
    pub segment: Option<Mode>,
    /// `--samples`: replaces the style's `display.samples`; without
    /// either, `settings.samples` holds.
    pub samples: Option<u32>,
    /// `--transparent`: the style's background made transparent.
    pub transparent: bool,
    /// `--capture`: a RenderDoc capture of the last frame, written here.
    pub capture: Option<PathBuf>,
}

impl Default for RenderJob {
    fn default() -> Self {
        Self {
            scene: None,
            style: None,
            settings: RenderSettings::new([1024, 768]),
            orbit: None,
            projection: None,
            camera: None,
            no_edges: false,
            no_unsharp: false,
            shading: None,
            validate: false,
            device: None,
            frames: 1,
            warmup: 0,
            selection: Selection::default(),
            read_gbuffer: false,
            read_enhance: false,
            segment: None,
            samples: None,
            transparent: false,
            capture: None,
        }
    }
}

impl RenderJob {
    pub fn new(extent: [u32; 2]) -> Self {
        Self {
            settings: RenderSettings::new(extent),
            ..Self::default()
        }
    }
}

/// Everything a render produced, with validation counted after shutdown
/// (leaks are reported when the device is destroyed).
pub struct RenderReport {
    pub scene: Scene,
    pub resolved: Resolved,
    pub camera: Camera,
    pub image: image::RgbaImage,
    pub gbuffer: Option<GBufferReadback>,
    pub enhance: Option<Vec<f32>>,
    /// The point GPU positions were relative to (for reconstructions).
    pub origin: glam::DVec3,
    /// Whether vertex normals were uploaded (only for normal edges or
    /// normal-based shading).
    pub vertex_normals: bool,
    /// Median over the measured frames of the summed pass GPU times.
    pub gpu_frame_ms: f64,
    /// Per pass, the median GPU time over the frames rendered (and with
    /// `--stats` the last measured frame's pipeline statistics).
    pub passes: Vec<PassTiming>,
    /// What `--stats` derives from the passes' statistics.
    pub statistics: Option<FrameStatistics>,
    pub record_ms: f64,
    pub frame_ms: f64,
    pub images: Vec<String>,
    /// Buffers only some styles need (see `Renderer::feature_buffer_names`).
    pub buffers: Vec<String>,
    pub device: String,
    pub driver: String,
    pub validation: Option<Arc<ValidationLog>>,
}

pub fn load_style(path: Option<&Path>) -> Result<Style> {
    let _span = trace::span("load style");
    match path {
        None => Ok(Style::default()),
        Some(p) => Ok(Style::load(p)?),
    }
}

/// The view a job renders: the style's, under what the command line says.
pub fn view_of(style: &Style, job: &RenderJob) -> ViewSpec {
    style.view.unwrap_or_default().overridden(job.orbit, job.projection)
}

/// The camera a job renders with: its own, or its view's for the scene at
/// the job's image size.
pub fn initial_camera(scene: &Scene, style: &Style, job: &RenderJob) -> Camera {
    let [w, h] = job.settings.extent;
    let aspect = w as f64 / h.max(1) as f64;
    job.camera
        .unwrap_or_else(|| view_of(style, job).camera(&scene.bounds(), aspect, job.settings.depth))
}

/// Renders a job with a fresh instance and device, torn down before return.
pub fn render(job: &RenderJob) -> Result<RenderReport> {
    let scene = load_scene_segmented(job.scene.as_deref(), job.segment)?;
    let style = load_style(job.style.as_deref())?;
    render_scene(scene, style, job)
}

/// Renders an already loaded scene with a style; `job.scene` and
/// `job.style` are ignored.
pub fn render_scene(scene: Scene, mut style: Style, job: &RenderJob) -> Result<RenderReport> {
    if job.no_edges {
        style.look.edges.enabled = false;
    }
    if job.no_unsharp {
        style.look.unsharp.enabled = false;
    }
    if let Some(m) = job.shading {
        style.defaults.shading = Some(m);
    }
    if job.transparent {
        style.look.display.transparent = true;
    }
    let resolved = {
        let _span = trace::span("resolve style");
        style.resolve(&scene)?
    };
    for (k, &id) in job.selection.ids.iter().enumerate() {
        if id == 0 || id as usize > scene.objects.len() {
            anyhow::bail!(
                "--highlight: object id {id} (entry {k}) is out of range: the scene has ids 1..={}",
                scene.objects.len()
            );
        }
    }
    // RenderDoc hooks the instance, so it is loaded first.
    let mut capture = job.capture.as_deref().map(FrameCapture::new).transpose()?;
    let device_span = trace::span("instance and device");
    let instance = Instance::new(job.validate)?;
    let validation = job.validate.then(|| instance.log.clone());
    let device = Device::profiled(instance, job.device.as_deref(), profiling(job.settings.statistics))?;
    drop(device_span);
    log::info!("device: {} ({})", device.name, device.driver);
    let camera = initial_camera(&scene, &style, job);
    let settings = RenderSettings {
        selection: job.selection.clone(),
        label_objects: job.validate || capture.is_some(),
        keep_factor: job.read_enhance,
        samples: job
            .samples
            .or(style.look.display.samples)
            .unwrap_or(job.settings.samples),
        ..job.settings.clone()
    };
    let mut renderer =
        Renderer::new(&device, &scene, &resolved, &style.look, settings).context("setting up the renderer")?;
    let mut series = FrameSeries::default();
    let total_frames = job.frames.max(1) + job.warmup;
    for k in 0..total_frames {
        let final_frame = k + 1 == total_frames;
        let req = frame_request(job, renderer.multisampled(), final_frame);
        let _frame = trace::span_with(|| ("frame".into(), Some(json!({ "of_job": k }))));
        let capturing = capture.as_mut().filter(|_| final_frame);
        if let Some(c) = capturing {
            c.start();
        }
        let out = renderer.render(&scene, &camera, req).context("rendering a frame")?;
        if let Some(c) = capture.as_mut().filter(|_| final_frame) {
            c.finish(&format!("projtex render: {}, frame {k}", scene.name))?;
        }
        series.push(out, k >= job.warmup);
    }
    let (passes, gpu_frame_ms, record_ms, frame_ms, mut last) = series.finish();
    let ids = last.gbuffer.as_ref().map(|g| g.ids.as_slice());
    let statistics = FrameStatistics::derive(&passes, ids, renderer.settings().extent, renderer.settings().samples);
    if !job.read_gbuffer {
        // Read back only to count covered pixels.
        last.gbuffer = None;
    }
    let images = renderer.image_names();
    let buffers = renderer.feature_buffer_names();
    let origin = renderer.origin();
    let vertex_normals = renderer.vertex_normals();
    let (dev_name, driver) = (device.name.clone(), device.driver.clone());
    drop(renderer);
    drop(device);
    Ok(RenderReport {
        scene,
        resolved,
        camera,
        image: last.image.context("the last frame reads the output back")?,
        gbuffer: last.gbuffer,
        enhance: last.enhance,
        origin,
        vertex_normals,
        passes,
        statistics,
        gpu_frame_ms,
        record_ms,
        frame_ms,
        images,
        buffers,
        device: dev_name,
        driver,
        validation,
    })
}

/// The device features a command needs: pipeline statistics only where
/// `statistics` (`--stats`) and calibrated timestamps only while a trace
/// records, so that a run without them opens the device as before.
pub fn profiling(statistics: bool) -> Profiling {
    Profiling {
        statistics,
        calibrated_timestamps: trace::enabled(),
    }
}

/// What frame `final_frame` reads back: the output on the final frame, what
/// the job asks for, and with `--stats` the G-buffer (for its ids, to count
/// covered pixels) where it is not multisampled. Earlier frames read
/// nothing back.
pub fn frame_request(job: &RenderJob, multisampled: bool, final_frame: bool) -> FrameRequest {
    let counts_pixels = job.settings.statistics && !multisampled;
    FrameRequest {
        output: final_frame,
        gbuffer: (job.read_gbuffer || counts_pixels) && final_frame,
        enhance: job.read_enhance && final_frame,
    }
}

impl RenderReport {
    /// The frame as the accuracy comparison needs it; `None` without a
    /// G-buffer read-back.
    pub fn reference_frame(&self) -> Option<crate::accuracy::ReferenceFrame<'_>> {
        Some(crate::accuracy::ReferenceFrame {
            scene: &self.scene,
            resolved: &self.resolved,
            camera: &self.camera,
            origin: self.origin,
            gbuffer: self.gbuffer.as_ref()?,
        })
    }

    pub fn validation_counts(&self) -> (u32, u32) {
        self.validation.as_ref().map_or((0, 0), |l| (l.errors(), l.warnings()))
    }

    pub fn to_json(&self, out: &Path) -> Value {
        let s = &self.scene.stats;
        let (errors, warnings) = self.validation_counts();
        let mut v = json!({
            "scene": self.scene.name,
            "output": out.display().to_string(),
            "width": self.image.width(),
            "height": self.image.height(),
            "objects": self.scene.objects.len(),
            "draws": s.draws,
            "vertices": s.vertices,
            "triangles": s.triangles,
            "skipped_primitives": s.skipped_primitives,
            "dropped_vertices": s.dropped_vertices,
            "dropped_triangles": s.dropped_triangles,
            "skipped_objects": s.skipped_objects,
            "transfer_functions": self.resolved.transfers.len(),
            "passes": self.passes.iter().map(pass_json).collect::<Vec<_>>(),
            "record_ms": self.record_ms,
            "frame_ms": self.frame_ms,
            "images": self.images,
            "buffers": self.buffers,
            "vertex_normals": self.vertex_normals,
            "device": self.device,
            "driver": self.driver,
            "notes": self.scene.notes,
            "segmentation": self.scene.segmentation,
            "validation": {
                "enabled": self.validation.is_some(),
                "errors": errors,
                "warnings": warnings,
            },
        });
        if let Some(s) = &self.statistics {
            v["statistics"] = s.to_json();
        }
        v
    }
}

/// A pass's GPU time, with its dispatches where it times them apart.
fn pass_json(p: &PassTiming) -> Value {
    let mut v = json!({"name": p.name, "gpu_ms": p.gpu_ms});
    if let Some(s) = &p.statistics {
        v["statistics"] = serde_json::to_value(s).expect("plain numbers");
    }
    if !p.dispatches.is_empty() {
        v["dispatches"] = p
            .dispatches
            .iter()
            .map(|d| json!({"name": d.name, "gpu_ms": d.gpu_ms}))
            .collect();
    }
    v
}

/// `projtex info`: counts and per-object bounds.
pub fn info_json(scene: &Scene) -> Value {
    let s = &scene.stats;
    json!({
        "scene": scene.name,
        "objects": scene.objects.len(),
        "draws": s.draws,
        "vertices": s.vertices,
        "triangles": s.triangles,
        "skipped_primitives": s.skipped_primitives,
        "dropped_vertices": s.dropped_vertices,
        "dropped_triangles": s.dropped_triangles,
        "skipped_objects": s.skipped_objects,
        "centre": scene.centre.to_array(),
        "aabb": {"min": scene.aabb.min.to_array(), "max": scene.aabb.max.to_array()},
        "notes": scene.notes,
        "segmentation": scene.segmentation,
        "per_object": scene.objects.iter().map(|o| json!({
            "id": o.id,
            "name": o.name,
            "node": o.node,
            "draws": o.draws.len(),
            "triangles": o.draws.iter().map(|d| d.index_count as u64 / 3).sum::<u64>(),
            "aabb": {"min": o.aabb.min.to_array(), "max": o.aabb.max.to_array()},
            "obb": {
                "centre": o.obb.centre.to_array(),
                "axes": o.obb.axes.map(|a| a.to_array()),
                "half_extents": o.obb.half_extents.to_array(),
            },
        })).collect::<Vec<_>>(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Without `--stats` the device has no statistics feature and no frame
    /// reads more back than the job asks for.
    #[test]
    fn statistics_cost_nothing_unless_asked_for() {
        let mut job = RenderJob::new([8, 8]);
        assert_eq!(profiling(job.settings.statistics), Profiling::default());
        for multisampled in [false, true] {
            for final_frame in [false, true] {
                let req = frame_request(&job, multisampled, final_frame);
                assert!(!req.gbuffer && !req.enhance, "{req:?}");
                assert_eq!(req.output, final_frame);
            }
        }
        job.settings.statistics = true;
        assert!(profiling(job.settings.statistics).statistics);
        assert!(frame_request(&job, false, true).gbuffer);
        assert!(!frame_request(&job, false, false).gbuffer);
        assert!(
            !frame_request(&job, true, true).gbuffer,
            "a multisampled G-buffer cannot be read back"
        );
    }
}
