//! The renderer: owns every GPU object of a scene's frame and records the
//! paper's Algorithm 1 in [`Renderer::render`]: checks and uniforms, then
//! the three passes, then the read-backs (`readback.rs`).

use std::sync::Arc;
use std::time::Instant;

use ash::vk;

use crate::camera::Camera;
use crate::gpu::barrier::Access;
use crate::gpu::commands::CommandContext;
use crate::gpu::statistics::{PassStatistics, PipelineStatistics};
use crate::gpu::timestamps::PassTimer;
use crate::gpu::{Buffer, BufferDesc, Device, GpuError, Image};
use crate::look::{DisplaySettings, FeatureSet, Look, Resolved};
use crate::scene::Scene;
use crate::trace;
use crate::transfer::TransferFn;

use super::contours::{contour_records, ContourBuffer};
use super::display_pass::{DisplayPass, Enhancement};
use super::enhance_fused::{FusedEnhancement, FusedForm};
use super::enhance_pass::{DepthFrame, EnhancePass};
use super::frame_memory::FrameMemory;
use super::frame_trace;
use super::gbuffer_pass::{draw_order, DrawList, GBufferFeatures, GBufferPass, Placeholders};
use super::geometry::Geometry;
use super::gpu_types::{
    omega_formula, CameraUniform, ObjectPush, BAKED_OMEGA, BAKED_RAMP, TRANSFER_ANALYTIC, TRANSFER_GRAY, TRANSFER_NONE,
    TRANSFER_RAMP, TRANSFER_TEXTURE,
};
use super::image_array::{ImageArray, ImagePlan};
use super::object_feed::ObjectFeedBuffers;
use super::readback::{FrameImages, HostFrame, Readbacks};
pub use super::readback::{FrameRequest, GBufferReadback};
use super::settings::{sample_layout, EnhanceMethod, Origin, RenderSettings, Selection};
use super::targets::{GBufferTargets, NormalTarget};
use super::transfer_array::TransferArray;
use super::transfer_plan::{ShadeMode, TransferPlan};
use crate::math::gradient::Formula;
use crate::shading::{key_light, ShadingModel};
use glam::DVec3;

mod interaction;
pub use interaction::UploadStats;

#[derive(Clone, Debug, PartialEq)]
pub struct PassTiming {
    pub name: &'static str,
    /// From GPU timestamps; `None` where the queue has none.
    pub gpu_ms: Option<f64>,
    /// The pass's dispatches, each timed on its own, where it has several
    /// (the enhancement pass); empty otherwise.
    pub dispatches: Vec<DispatchTiming>,
    /// Where the renderer counts them (`RenderSettings::statistics`).
    pub statistics: Option<PipelineStatistics>,
}

/// One dispatch inside a pass.
#[derive(Clone, Debug, PartialEq)]
pub struct DispatchTiming {
    pub name: &'static str,
    pub gpu_ms: Option<f64>,
}

#[derive(Clone, Debug)]
pub struct FrameOutput {
    pub passes: Vec<PassTiming>,
    pub image: Option<image::RgbaImage>,
    pub gbuffer: Option<GBufferReadback>,
    pub enhance: Option<Vec<f32>>,
    /// Wall-clock time to record the command buffer.
    pub record_ms: f64,
    /// Wall-clock time from submission to the fence.
    pub submit_wait_ms: f64,
}

pub struct Renderer {
    ctx: CommandContext,
    /// Counts pipeline statistics only with `RenderSettings::statistics`:
    /// without it no statistics pool exists.
    timer: PassTimer,
    geometry: Geometry,
    camera: Buffer,
    transfer: Option<TransferArray>,
    /// Bound in the G-buffer descriptor set; owned here so it lives as long.
    _curves: Option<Buffer>,
    /// Projected textures, where some object has one.
    images: Option<ImageArray>,
    /// Each object's texture as built (textures are fixed per renderer).
    textures: Vec<Option<crate::projected_texture::ObjectTexture>>,
    /// Per-object contour parameters, where some object draws contours.
    contours: Option<ContourBuffer>,
    plan: TransferPlan,
    /// What positions and matrices are relative to on the GPU.
    origin: DVec3,
    targets: GBufferTargets,
    gbuffer: GBufferPass,
    /// What the G-buffer binds where the scene lacks a resource.
    _placeholders: Placeholders,
    /// The separate enhancement pass; `None` when it is off or fused.
    enhance: Option<EnhancePass>,
    /// The fused enhancement's settings, which the display pass computes.
    fused: Option<FusedEnhancement>,
    display: DisplayPass,
    readbacks: Option<Readbacks>,
    pushes: Vec<ObjectPush>,
    visible: Vec<bool>,
    /// The records and indirect commands, where objects are fed indirectly.
    feed: Option<ObjectFeedBuffers>,
    /// Each object's shading model, and the objects grouped by model.
    models: Vec<ShadingModel>,
    order: Vec<u32>,
    settings: RenderSettings,
    /// Whether the G-buffer shader has the paper's listing compiled in.
    paper_listing: bool,
    device: Arc<Device>,
}

/// The push constants of every object: F_id composed for the GPU, with
/// positions relative to `origin`.
pub fn object_pushes(scene: &Scene, resolved: &Resolved, plan: &TransferPlan, origin: DVec3) -> Vec<ObjectPush> {
    scene
        .objects
        .iter()
        .zip(&resolved.features)
        .zip(&plan.per_feature)
        .map(|((obj, f), m)| object_push(obj.id, f, m, origin))
        .collect()
}

/// One object's push constants.
fn object_push(id: u32, f: &FeatureSet, m: &ShadeMode, origin: DVec3) -> ObjectPush {
    let g = &f.gradient;
    let push = ObjectPush {
        projector: f.projector.matrix(origin).as_mat4().to_cols_array_2d(),
        q: f.bands() as f32,
        f: g.f as f32,
        p: g.p as f32,
        level_lo: f.levels[0] as f32,
        level_hi: f.levels[1] as f32,
        formula: omega_formula(g.formula),
        id,
        ..ObjectPush::default()
    };
    match *m {
        ShadeMode::None => ObjectPush {
            transfer: TRANSFER_NONE,
            ..push
        },
        ShadeMode::Gray(gray) => ObjectPush {
            transfer: TRANSFER_GRAY,
            gray,
            ..push
        },
        ShadeMode::Texture { layer } => ObjectPush {
            transfer: TRANSFER_TEXTURE,
            layer,
            ..push
        },
        ShadeMode::Analytic { first, count } => ObjectPush {
            transfer: TRANSFER_ANALYTIC,
            curve_first: first,
            curve_count: count,
            ..push
        },
        ShadeMode::BakedOmega { layer } => ObjectPush {
            transfer: BAKED_OMEGA,
            layer,
            ..push
        },
        ShadeMode::Ramp { layer } => ObjectPush {
            transfer: TRANSFER_RAMP,
            layer,
            ..push
        },
        ShadeMode::BakedRamp { layer } => ObjectPush {
            transfer: BAKED_RAMP,
            layer,
            ..push
        },
    }
}

/// The camera uniforms of a frame, relative to `origin`.
fn camera_uniform(camera: &Camera, origin: DVec3, extent: [u32; 2]) -> CameraUniform {
    let aspect = extent[0] as f64 / extent[1] as f64;
    let vp = camera.view_projection(origin, aspect);
    // An orthographic view has its eye at infinity: the direction to it.
    let eye = match camera.is_orthographic() {
        true => (-camera.basis().2).extend(0.0),
        false => (camera.eye - origin).extend(1.0),
    }
    .as_vec4();
    let l = key_light((camera.eye - camera.target).normalize_or(DVec3::Z), camera.up).as_vec3();
    CameraUniform {
        view_proj: vp.as_mat4().to_cols_array_2d(),
        eye: eye.to_array(),
        light: [l.x, l.y, l.z, 0.0],
        params: [camera.near as f32, extent[0] as f32, extent[1] as f32, 0.0],
    }
}

/// The fused enhancement, where the look has an enhancement, the settings
/// ask for the fused form and it can do what the look asks.
fn fused_enhancement(look: &Look, settings: &RenderSettings) -> Option<FusedEnhancement> {
    let form = match settings.enhance {
        EnhanceMethod::Runs => FusedForm::Runs,
        EnhanceMethod::SharedTile(t) => FusedForm::SharedTile(t),
        EnhanceMethod::Separate => return None,
    };
    let fused = FusedEnhancement {
        edges: look.edges,
        unsharp: look.unsharp,
        form,
        keep_factor: settings.keep_factor,
    };
    let on = look.edges.enabled || look.unsharp.enabled;
    (on && fused.fits(settings.samples)).then_some(fused)
}

/// What the display pass multiplies in.
fn enhancement(fused: Option<FusedEnhancement>, separate: Option<&EnhancePass>) -> Enhancement<'_> {
    match (fused, separate) {
        (Some(f), _) => Enhancement::Fused(f),
        (None, Some(e)) => Enhancement::Factor(&e.factor),
        (None, None) => Enhancement::None,
    }
}

/// Depth in the terms of this camera and scene, for the enhancement pass.
fn depth_frame(scene: &Scene, camera: &Camera) -> DepthFrame {
    let (w_scale, w_bias) = camera.inverse_distance_params();
    DepthFrame {
        w_scale: w_scale as f32,
        w_bias: w_bias as f32,
        far: ((camera.eye - scene.centre).length() + scene.radius()) as f32,
        inv_scale: (1.0 / scene.radius()) as f32,
        ortho_distance: camera.orthographic_distance() as f32,
    }
}

/// The image size, checked against the device: returns the supersampling
/// stride.
fn check_extent(device: &Device, settings: &RenderSettings) -> Result<u32, GpuError> {
    let [w, h] = settings.extent;
    let max = device.properties.limits.max_image_dimension2_d;
    if w == 0 || h == 0 {
        return Err(GpuError::NoPixels {
            what: "image size",
            extent: [w, h],
        });
    }
    if w > max || h > max {
        return Err(GpuError::DeviceLimit {
            what: "image width or height in pixels",
            limit: max.into(),
            asked: w.max(h).into(),
        });
    }
    let (stride, _) = sample_layout(settings.samples);
    if w.max(h) as u64 * stride as u64 > max as u64 {
        return Err(GpuError::DeviceLimit {
            what: "supersampled G-buffer width or height in pixels",
            limit: max.into(),
            asked: w.max(h) as u64 * stride as u64,
        });
    }
    Ok(stride)
}

/// What the style asks the G-buffer shaders to read, each only where some
/// object uses it.
struct StyleResources {
    plan: TransferPlan,
    transfer: Option<TransferArray>,
    curves: Option<Buffer>,
    images: Option<ImageArray>,
    /// Some projected texture has colour.
    colored_images: bool,
    contours: Option<ContourBuffer>,
    paper_listing: bool,
}

impl StyleResources {
    fn new(
        device: &Arc<Device>,
        ctx: &CommandContext,
        resolved: &Resolved,
        look: &Look,
        settings: &RenderSettings,
        stride: u32,
    ) -> Result<Self, GpuError> {
        let plan = TransferPlan::new(resolved, look.transfer_texels, settings.omega, settings.curves);
        let transfer = match plan.needs_texture() {
            true => Some(TransferArray::new(
                device,
                ctx,
                &plan.layers,
                plan.texels,
                plan.channels,
            )?),
            false => None,
        };
        let curves = match plan.needs_curves() {
            true => Some(Buffer::with_data(
                device,
                bytemuck::cast_slice(&plan.curve_points),
                vk::BufferUsageFlags::STORAGE_BUFFER,
                "analytic curve points",
            )?),
            false => None,
        };
        let image_plan = ImagePlan::new(resolved)?;
        let images = match &image_plan {
            Some(p) => Some(ImageArray::new(device, ctx, p)?),
            None => None,
        };
        let contours = contour_records(resolved, stride as f32)
            .map(|r| ContourBuffer::new(device, &r, stride as f32))
            .transpose()?;
        Ok(Self {
            colored_images: image_plan.as_ref().is_some_and(|p| !p.gray),
            paper_listing: resolved
                .features
                .iter()
                .any(|f| f.gradient.formula == Formula::PaperListing),
            plan,
            transfer,
            curves,
            images,
            contours,
        })
    }
}

/// The G-buffer's targets: normals only for edges (packed for the run
/// form), a colour intensity where `color`.
fn create_targets(
    device: &Arc<Device>,
    look: &Look,
    settings: &RenderSettings,
    fused: Option<FusedEnhancement>,
    color: bool,
) -> Result<GBufferTargets, GpuError> {
    GBufferTargets::new(
        device,
        settings.extent,
        normal_target(look, fused),
        settings.intensity,
        color,
        settings.samples,
    )
}

/// The normal target, where edges need one: the run form of the fused
/// enhancement reads the edge test's inputs packed in one texel.
fn normal_target(look: &Look, fused: Option<FusedEnhancement>) -> Option<NormalTarget> {
    look.edges.enabled.then_some(match fused {
        Some(FusedEnhancement {
            form: FusedForm::Runs, ..
        }) => NormalTarget::Packed,
        _ => NormalTarget::Float16,
    })
}

/// The records and indirect commands, where the settings (or `auto` at
/// this object count) feed objects indirectly.
fn object_feed(
    device: &Arc<Device>,
    scene: &Scene,
    settings: &RenderSettings,
    pushes: &[ObjectPush],
    models: &[ShadingModel],
    order: &[u32],
    visible: &[bool],
) -> Result<Option<ObjectFeedBuffers>, GpuError> {
    let indirect = settings
        .objects
        .indirect(scene.objects.len(), device.indirect_draws())
        .map_err(|feature| GpuError::MissingFeature {
            on: device.name.clone(),
            feature: feature.into(),
        })?;
    match indirect {
        true => Ok(Some(ObjectFeedBuffers::new(
            device, scene, pushes, models, order, visible,
        )?)),
        false => Ok(None),
    }
}

impl Renderer {
    pub fn new(
        device: &Arc<Device>,
        scene: &Scene,
        resolved: &Resolved,
        look: &Look,
        settings: RenderSettings,
    ) -> Result<Self, GpuError> {
        let _span = trace::span("renderer setup");
        let stride = check_extent(device, &settings)?;
        let ctx = CommandContext::new(device, "frame commands")?;
        // The three passes and up to four dispatches inside the enhancement.
        let mut timer = PassTimer::new(device, 7, settings.label_objects)?;
        if settings.statistics {
            timer = timer.with_statistics(PassStatistics::new(device, 3)?);
        }
        let origin = match settings.origin {
            Origin::SceneCentre => scene.centre,
            Origin::World => DVec3::ZERO,
        };
        let models: Vec<ShadingModel> = resolved.features.iter().map(|f| f.shading).collect();
        let mut models_in_use = models.clone();
        models_in_use.sort();
        models_in_use.dedup();
        let order = draw_order(&models);
        let vertex_normals = look.edges.enabled || models_in_use.iter().any(|m| *m != ShadingModel::Gradient);
        // The style's resources first: what they hold decides the targets,
        // and the frame's memory is checked before the large parts.
        let style = StyleResources::new(device, &ctx, resolved, look, &settings, stride)?;
        let fused = fused_enhancement(look, &settings);
        let color = models_in_use.contains(&ShadingModel::Gooch) || style.plan.uses_ramps() || style.colored_images;
        let per_sample = GBufferTargets::bytes_per_sample(normal_target(look, fused), settings.intensity, color);
        FrameMemory::estimate(scene, resolved, look.transfer_texels, &settings, per_sample).check(device, &settings)?;
        let geometry = {
            let _span = trace::span("geometry upload");
            Geometry::upload(device, &ctx, scene, origin, vertex_normals)?
        };
        let camera = Buffer::new(
            device,
            BufferDesc::new_upload(
                std::mem::size_of::<CameraUniform>() as u64,
                vk::BufferUsageFlags::UNIFORM_BUFFER,
            ),
            "camera uniforms",
        )?;
        let targets = create_targets(device, look, &settings, fused, color)?;
        let pushes = object_pushes(scene, resolved, &style.plan, origin);
        let visible: Vec<bool> = resolved.features.iter().map(|f| f.visible).collect();
        let feed = object_feed(device, scene, &settings, &pushes, &models, &order, &visible)?;
        let placeholders = Placeholders::new(device, &ctx)?;
        let pipelines = trace::span("pipelines");
        let gbuffer = GBufferPass::new(
            device,
            &targets,
            &camera,
            &GBufferFeatures {
                transfer: style.transfer.as_ref(),
                curves: style.curves.as_ref(),
                paper_listing: style.paper_listing,
                depth: settings.depth,
                models: models_in_use.clone(),
                vertex_normals,
                records: feed.as_ref().map(|f| &f.records),
                images: style.images.as_ref(),
                contours: style.contours.as_ref().map(|c| &c.buffer),
                placeholders: &placeholders,
            },
        )?;
        let enhance = match fused {
            Some(_) => None,
            None => EnhancePass::new(device, &targets, look.edges, look.unsharp)?,
        };
        let max_id = scene.objects.len() as u32;
        let display = DisplayPass::new(
            device,
            &targets,
            enhancement(fused, enhance.as_ref()),
            &look.display,
            &settings.selection,
            max_id,
        )?;
        drop(pipelines);
        let StyleResources {
            plan,
            transfer,
            curves,
            images,
            contours,
            paper_listing,
            ..
        } = style;
        Ok(Self {
            ctx,
            timer,
            geometry,
            camera,
            transfer,
            _curves: curves,
            images,
            textures: resolved.features.iter().map(|f| f.texture.clone()).collect(),
            contours,
            plan,
            origin,
            targets,
            gbuffer,
            _placeholders: placeholders,
            enhance,
            fused,
            display,
            readbacks: None,
            pushes,
            visible,
            feed,
            models,
            order,
            settings,
            paper_listing,
            device: device.clone(),
        })
    }

    pub fn device(&self) -> &Arc<Device> {
        &self.device
    }

    /// Whether this renderer made a statistics query pool.
    pub fn has_statistics_pool(&self) -> bool {
        self.timer.counts_statistics()
    }

    /// Whether the G-buffer is multisampled (then it cannot be read back).
    pub fn multisampled(&self) -> bool {
        self.targets.multisampled()
    }

    pub fn pushes(&self) -> &[ObjectPush] {
        &self.pushes
    }

    /// The point GPU positions are relative to.
    pub fn origin(&self) -> DVec3 {
        self.origin
    }

    pub fn settings(&self) -> &RenderSettings {
        &self.settings
    }

    /// The display pass's output (RGBA8 UNORM, sRGB-encoded codes): after a
    /// frame without read-backs it is in GENERAL layout, last written by
    /// the display compute shader. A window blits it to its swapchain.
    pub fn output(&self) -> &Image {
        &self.display.output
    }

    /// Names of the buffers a feature of the style needs, which other
    /// scenes do not allocate: curve points, object records, contours.
    pub fn feature_buffer_names(&self) -> Vec<String> {
        let mut v: Vec<&Buffer> = Vec::new();
        v.extend(&self._curves);
        v.extend(self.feed.as_ref().map(|f| &f.records));
        v.extend(self.contours.as_ref().map(|c| &c.buffer));
        v.iter().map(|b| b.name().to_owned()).collect()
    }

    /// Whether the G-buffer shader draws contour lines (objects can get
    /// them by an edit only then).
    pub fn has_contours(&self) -> bool {
        self.contours.is_some()
    }

    /// Names of every image this renderer allocated.
    pub fn image_names(&self) -> Vec<String> {
        let mut v = self.frame_written_images();
        if let Some(t) = &self.transfer {
            v.push(&t.image);
        }
        if let Some(i) = &self.images {
            v.push(&i.image);
        }
        v.iter().map(|i| i.name.clone()).collect()
    }

    /// The images a frame writes: the G-buffer targets, the enhancement
    /// pass's images and the output.
    fn frame_written_images(&self) -> Vec<&Image> {
        let mut v = self.targets.attachments();
        if let Some(e) = &self.enhance {
            v.extend(e.images());
        }
        v.extend(self.display.images());
        v
    }

    /// The enhancement factor image, where the frame keeps one.
    fn factor(&self) -> Option<&Image> {
        match &self.enhance {
            Some(e) => Some(&e.factor),
            None => self.display.factor(),
        }
    }

    /// Bytes of scene geometry uploaded (once, at creation).
    pub fn geometry_bytes_uploaded(&self) -> u64 {
        self.geometry.bytes_uploaded
    }

    /// Whether vertex normals were uploaded and bound.
    pub fn vertex_normals(&self) -> bool {
        self.geometry.normals.is_some()
    }

    pub fn enhance_enabled(&self) -> bool {
        self.enhance.is_some() || self.fused.is_some()
    }

    pub fn transfer_array(&self) -> Option<&TransferArray> {
        self.transfer.as_ref()
    }

    /// Replaces transfer function `index` (of the resolved list) and
    /// re-uploads its layer alone.
    pub fn update_transfer(&mut self, index: usize, f: &TransferFn) -> Result<(), GpuError> {
        let layer = self.plan.transfer_layers.get(index).copied().flatten();
        match (layer, self.transfer.as_mut()) {
            (Some(l), Some(t)) if f.needs_texture() && (t.channels == 4 || f.ramp().is_none()) => {
                let data = match t.channels {
                    4 => f.bake_rgba(t.texels),
                    _ => f.bake(t.texels),
                };
                t.update_layer(&self.ctx, l, &data)
            }
            _ => Err(GpuError::NoTextureLayer(index)),
        }
    }

    fn frame_images(&self) -> FrameImages<'_> {
        FrameImages {
            targets: &self.targets,
            output: &self.display.output,
            factor: self.factor(),
        }
    }

    /// Renders one frame (Algorithm 1), reads back what `req` asks for, and
    /// waits for it.
    pub fn render(&mut self, scene: &Scene, camera: &Camera, req: FrameRequest) -> Result<FrameOutput, GpuError> {
        self.check_request(camera, req)?;
        let uniform = camera_uniform(camera, self.origin, self.settings.extent);
        self.camera.write(0, bytemuck::bytes_of(&uniform))?;
        if req.any() && self.readbacks.is_none() {
            self.readbacks = Some(Readbacks::new(&self.device, &self.frame_images())?);
        }
        let frame = frame_trace::next_frame();
        let t0 = Instant::now();
        let recorded = {
            let _span = frame_trace::span("record", frame);
            self.record(scene, camera, req)
        };
        let record_ms = t0.elapsed().as_secs_f64() * 1e3;
        let t1 = Instant::now();
        let done = recorded.and_then(|()| frame_trace::submit_and_wait(&self.ctx, frame));
        let submitted_ns = match done {
            Ok(at) => at,
            Err(e) => {
                // The images' remembered accesses describe commands that never
                // ran: the next frame must not start from them.
                for image in self.frame_written_images() {
                    image.forget_access();
                }
                return Err(e);
            }
        };
        let submit_wait_ms = t1.elapsed().as_secs_f64() * 1e3;
        if let Some(at) = submitted_ns {
            frame_trace::gpu_spans(&self.device, &self.timer, frame, at)?;
        }
        let passes = self
            .timer
            .read_passes()?
            .into_iter()
            .map(|p| PassTiming {
                statistics: p.statistics,
                name: p.name,
                gpu_ms: p.ms,
                dispatches: p
                    .dispatches
                    .into_iter()
                    .map(|(name, gpu_ms)| DispatchTiming { name, gpu_ms })
                    .collect(),
            })
            .collect();
        let host = match &self.readbacks {
            Some(rb) if req.any() => {
                let _span = frame_trace::span("read-back", frame);
                rb.read(&self.frame_images(), req)?
            }
            _ => HostFrame::default(),
        };
        Ok(FrameOutput {
            passes,
            image: host.image,
            gbuffer: host.gbuffer,
            enhance: host.enhance,
            record_ms,
            submit_wait_ms,
        })
    }

    fn check_request(&self, camera: &Camera, req: FrameRequest) -> Result<(), GpuError> {
        if camera.depth != self.settings.depth {
            return Err(GpuError::BuiltFor {
                what: "the camera's depth convention",
                asked: format!("{:?}", camera.depth),
                built: format!("{:?}", self.settings.depth),
            });
        }
        if req.gbuffer && self.targets.multisampled() {
            return Err(GpuError::Misuse("multisampled G-buffers cannot be read back"));
        }
        if req.enhance && self.factor().is_none() {
            return Err(GpuError::Misuse(
                "no enhancement factor to read back: the enhancement pass is off, or fused without keep_factor",
            ));
        }
        Ok(())
    }

    /// The frame's command buffer: the passes, then the read-backs.
    fn record(&mut self, scene: &Scene, camera: &Camera, req: FrameRequest) -> Result<(), GpuError> {
        self.ctx.begin()?;
        self.record_frame(scene, depth_frame(scene, camera))?;
        match &self.readbacks {
            Some(rb) if req.any() => rb.record(&self.ctx, &self.frame_images(), req),
            _ => Ok(()),
        }
    }

    /// Algorithm 1: the G-buffer pass, the enhancement pass where the style
    /// has one, and the display pass, each labelled and timed.
    fn record_frame(&mut self, scene: &Scene, depth: DepthFrame) -> Result<(), GpuError> {
        let (ctx, targets, cmd) = (&self.ctx, &self.targets, self.ctx.cmd);
        let list = DrawList {
            scene,
            pushes: &self.pushes,
            models: &self.models,
            order: &self.order,
            visible: &self.visible,
            feed: self.feed.as_ref(),
        };
        let (gbuffer, geometry, labels) = (&self.gbuffer, &self.geometry, self.settings.label_objects);
        let timer = &self.timer;
        timer.reset(cmd);
        timer.pass(cmd, "gbuffer", || gbuffer.record(cmd, targets, geometry, &list, labels))?;
        if let Some(e) = &self.enhance {
            timer.pass(cmd, "enhance", || e.record(ctx, timer, targets, depth));
        }
        let factor = self.enhance.as_ref().map(|e| &e.factor);
        // Fused, the display dispatch is the enhancement pass.
        let name = if self.fused.is_some() { "enhance" } else { "display" };
        timer.pass(cmd, name, || self.display.record(ctx, timer, targets, factor, depth));
        Ok(())
    }
}

impl Drop for Renderer {
    fn drop(&mut self) {
        // Every frame waits for its fence, but an error mid-frame may not
        // have: make sure nothing is in flight before the fields go.
        let _ = self.device.wait_idle();
    }
}
