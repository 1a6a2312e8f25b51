//! The renderer: owns every GPU object of a scene's frame and records the
//! paper's Algorithm 1 in [`Renderer::render`].

use std::sync::Arc;
use std::time::Instant;

use ash::vk;

use crate::camera::Camera;
use crate::gpu::barrier::Access;
use crate::gpu::commands::CommandContext;
use crate::gpu::timestamps::PassTimer;
use crate::gpu::{Buffer, BufferDesc, Device, GpuError, Image};
use crate::scene::Scene;
use crate::style::{Resolved, Style};
use crate::transfer::TransferFn;

use super::display_pass::{DisplayPass, Selection};
use super::enhance_pass::{DepthFrame, EnhancePass};
use super::gbuffer_pass::GBufferPass;
use super::geometry::Geometry;
use super::gpu_types::{CameraUniform, ObjectPush, TRANSFER_GRAY, TRANSFER_NONE, TRANSFER_TEXTURE};
use super::half::f16_to_f32;
use super::targets::GBufferTargets;
use super::transfer_array::TransferArray;

#[derive(Clone, Debug)]
pub struct RenderSettings {
    pub extent: [u32; 2],
    pub selection: Selection,
    /// Wrap each object's draws in a debug label (for captures; it costs
    /// two calls per object, so benchmarks leave it off).
    pub label_objects: bool,
}

/// What to read back after a frame.
#[derive(Clone, Copy, Debug, Default)]
pub struct FrameRequest {
    pub output: bool,
    pub gbuffer: bool,
}

#[derive(Clone, Debug, PartialEq)]
pub struct PassTiming {
    pub name: &'static str,
    /// From GPU timestamps; `None` where the queue has none.
    pub gpu_ms: Option<f64>,
}

/// The G-buffer as read back: intensity, object id and depth per pixel,
/// row-major from the top-left.
#[derive(Clone, Debug)]
pub struct GBufferReadback {
    pub extent: [u32; 2],
    pub intensity: Vec<f32>,
    pub ids: Vec<u32>,
    pub depth: Vec<f32>,
}

#[derive(Clone, Debug)]
pub struct FrameOutput {
    pub passes: Vec<PassTiming>,
    pub image: Option<image::RgbaImage>,
    pub gbuffer: Option<GBufferReadback>,
    /// Wall-clock time to record the command buffer.
    pub record_ms: f64,
    /// Wall-clock time from submission to the fence.
    pub submit_wait_ms: f64,
}

struct Readbacks {
    output: Buffer,
    intensity: Buffer,
    ids: Buffer,
    depth: Buffer,
}

pub struct Renderer {
    ctx: CommandContext,
    timer: PassTimer,
    geometry: Geometry,
    camera: Buffer,
    transfer: Option<TransferArray>,
    /// Layer of each resolved transfer function, if it has one.
    transfer_layers: Vec<Option<u32>>,
    targets: GBufferTargets,
    gbuffer: GBufferPass,
    enhance: Option<EnhancePass>,
    display: DisplayPass,
    readbacks: Option<Readbacks>,
    pushes: Vec<ObjectPush>,
    visible: Vec<bool>,
    settings: RenderSettings,
    device: Arc<Device>,
}

/// The push constants of every object: F_id composed for the GPU.
pub fn object_pushes(scene: &Scene, resolved: &Resolved, layers: &[Option<u32>], texels: u32) -> Vec<ObjectPush> {
    scene
        .objects
        .iter()
        .zip(&resolved.features)
        .map(|(obj, f)| {
            let g = &f.gradient;
            let t = &resolved.transfers[f.transfer];
            let (mode, layer, gray) = match (t, layers[f.transfer]) {
                (TransferFn::Gray(v), _) => (TRANSFER_GRAY, 0, *v as f32),
                (_, Some(l)) => (TRANSFER_TEXTURE, l, 0.0),
                _ => (TRANSFER_NONE, 0, 0.0),
            };
            ObjectPush {
                projector: f.projector.matrix(scene.centre).as_mat4().to_cols_array_2d(),
                gradient: [g.q as f32, g.f as f32, g.p as f32, gray],
                levels: [f.levels[0] as f32, f.levels[1] as f32, 0.0, 0.0],
                info: [obj.id, mode, layer, texels],
            }
        })
        .collect()
}

impl Renderer {
    pub fn new(
        device: &Arc<Device>,
        scene: &Scene,
        resolved: &Resolved,
        style: &Style,
        settings: RenderSettings,
    ) -> Result<Self, GpuError> {
        let [w, h] = settings.extent;
        let max = device.properties.limits.max_image_dimension2_d;
        if w == 0 || h == 0 || w > max || h > max {
            return Err(GpuError::Unsupported(format!(
                "image size {w}×{h} is outside 1..={max} on {}",
                device.name
            )));
        }
        let ctx = CommandContext::new(device, "frame commands")?;
        let timer = PassTimer::new(device, 3)?;
        let geometry = Geometry::upload(device, &ctx, scene)?;
        let camera = Buffer::new(
            device,
            BufferDesc::new_upload(
                std::mem::size_of::<CameraUniform>() as u64,
                vk::BufferUsageFlags::UNIFORM_BUFFER,
            ),
            "camera uniforms",
        )?;
        let textured: Vec<&TransferFn> = resolved.transfers.iter().filter(|t| t.needs_texture()).collect();
        let mut next = 0;
        let transfer_layers: Vec<Option<u32>> = resolved
            .transfers
            .iter()
            .map(|t| {
                t.needs_texture().then(|| {
                    next += 1;
                    next - 1
                })
            })
            .collect();
        let transfer = if textured.is_empty() {
            None
        } else {
            Some(TransferArray::new(device, &ctx, &textured, style.transfer_texels)?)
        };
        let targets = GBufferTargets::new(device, settings.extent, style.edges.enabled)?;
        let gbuffer = GBufferPass::new(device, &targets, &camera, transfer.as_ref())?;
        let enhance = EnhancePass::new(device, &targets, style.edges, style.unsharp)?;
        let max_id = scene.objects.len() as u32;
        let display = DisplayPass::new(
            device,
            &targets,
            enhance.as_ref().map(|e| &e.factor),
            &style.display,
            &settings.selection,
            max_id,
        )?;
        let pushes = object_pushes(scene, resolved, &transfer_layers, style.transfer_texels);
        Ok(Self {
            ctx,
            timer,
            geometry,
            camera,
            transfer,
            transfer_layers,
            targets,
            gbuffer,
            enhance,
            display,
            readbacks: None,
            pushes,
            visible: resolved.features.iter().map(|f| f.visible).collect(),
            settings,
            device: device.clone(),
        })
    }

    pub fn device(&self) -> &Arc<Device> {
        &self.device
    }

    pub fn pushes(&self) -> &[ObjectPush] {
        &self.pushes
    }

    /// Names of every image this renderer allocated.
    pub fn image_names(&self) -> Vec<String> {
        let mut v: Vec<&Image> = self.targets.colors();
        v.push(&self.targets.depth);
        if let Some(e) = &self.enhance {
            v.extend(e.images());
        }
        v.push(&self.display.output);
        if let Some(t) = &self.transfer {
            v.push(&t.image);
        }
        v.iter().map(|i| i.name.clone()).collect()
    }

    pub fn enhance_enabled(&self) -> bool {
        self.enhance.is_some()
    }

    pub fn transfer_array(&self) -> Option<&TransferArray> {
        self.transfer.as_ref()
    }

    /// Replaces transfer function `index` (of the resolved list) and
    /// re-uploads its layer alone.
    pub fn update_transfer(&mut self, index: usize, f: &TransferFn) -> Result<(), GpuError> {
        let layer = self.transfer_layers.get(index).copied().flatten();
        match (layer, self.transfer.as_mut()) {
            (Some(l), Some(t)) if f.needs_texture() => t.update_layer(&self.ctx, l, f),
            _ => Err(GpuError::Unsupported(format!(
                "transfer function {index} has no texture layer to update"
            ))),
        }
    }

    fn readbacks(&mut self) -> Result<&Readbacks, GpuError> {
        if self.readbacks.is_none() {
            let px = self.settings.extent[0] as u64 * self.settings.extent[1] as u64;
            let d = &self.device;
            self.readbacks = Some(Readbacks {
                output: Buffer::new(d, BufferDesc::new_readback(px * 4), "output readback")?,
                intensity: Buffer::new(d, BufferDesc::new_readback(px * 2), "intensity readback")?,
                ids: Buffer::new(d, BufferDesc::new_readback(px * 4), "object id readback")?,
                depth: Buffer::new(d, BufferDesc::new_readback(px * 4), "depth readback")?,
            });
        }
        Ok(self.readbacks.as_ref().expect("created above"))
    }

    /// Renders one frame (Algorithm 1) and waits for it.
    pub fn render(&mut self, scene: &Scene, camera: &Camera, req: FrameRequest) -> Result<FrameOutput, GpuError> {
        let extent = self.settings.extent;
        let aspect = extent[0] as f64 / extent[1] as f64;
        let vp = camera.view_projection(scene.centre, aspect);
        let eye = (camera.eye - scene.centre).as_vec3();
        let uniform = CameraUniform {
            view_proj: vp.as_mat4().to_cols_array_2d(),
            eye: [eye.x, eye.y, eye.z, 1.0],
            params: [camera.near as f32, extent[0] as f32, extent[1] as f32, 0.0],
        };
        self.camera.write(0, bytemuck::bytes_of(&uniform));
        let depth = DepthFrame {
            near: camera.near as f32,
            far: ((camera.eye - scene.centre).length() + scene.radius()) as f32,
            inv_scale: (1.0 / scene.radius()) as f32,
        };
        if req.output || req.gbuffer {
            self.readbacks()?;
        }

        let t0 = Instant::now();
        let ctx = &self.ctx;
        let cmd = ctx.cmd;
        let d = &self.device;
        ctx.begin()?;
        self.timer.reset(cmd);

        d.begin_label(cmd, "gbuffer");
        self.timer.begin(cmd, "gbuffer");
        self.gbuffer.record(
            cmd,
            scene,
            &self.geometry,
            &self.pushes,
            &self.visible,
            self.settings.label_objects,
        );
        self.timer.end(cmd);
        d.end_label(cmd);

        if let Some(e) = &self.enhance {
            d.begin_label(cmd, "enhance");
            self.timer.begin(cmd, "enhance");
            e.record(ctx, extent, depth);
            self.timer.end(cmd);
            d.end_label(cmd);
        }

        d.begin_label(cmd, "display");
        self.timer.begin(cmd, "display");
        self.display.record(ctx);
        self.timer.end(cmd);
        d.end_label(cmd);

        if let Some(rb) = &self.readbacks {
            if req.output {
                ctx.image_barrier(&self.display.output, Access::ComputeStorageWrite, Access::TransferRead);
                copy_to_buffer(d, cmd, &self.display.output, &rb.output);
            }
            if req.gbuffer {
                for (img, buf) in [
                    (&self.targets.intensity, &rb.intensity),
                    (&self.targets.id, &rb.ids),
                    (&self.targets.depth, &rb.depth),
                ] {
                    ctx.image_barrier(img, Access::ComputeSampled, Access::TransferRead);
                    copy_to_buffer(d, cmd, img, buf);
                }
            }
            if req.output || req.gbuffer {
                ctx.memory_barrier(Access::TransferWrite, Access::HostRead);
            }
        }
        let record_ms = t0.elapsed().as_secs_f64() * 1e3;
        let t1 = Instant::now();
        ctx.submit_and_wait()?;
        let submit_wait_ms = t1.elapsed().as_secs_f64() * 1e3;
        let passes = self
            .timer
            .read()?
            .into_iter()
            .map(|(name, gpu_ms)| PassTiming { name, gpu_ms })
            .collect();

        let [w, h] = extent;
        let rb = self.readbacks.as_ref();
        let image = match rb.filter(|_| req.output) {
            Some(rb) => image::RgbaImage::from_raw(w, h, rb.output.mapped().to_vec()),
            None => None,
        };
        let gbuffer = rb.filter(|_| req.gbuffer).map(|rb| GBufferReadback {
            extent,
            intensity: bytemuck::cast_slice::<u8, u16>(rb.intensity.mapped())
                .iter()
                .map(|&x| f16_to_f32(x))
                .collect(),
            ids: bytemuck::cast_slice(rb.ids.mapped()).to_vec(),
            depth: bytemuck::cast_slice(rb.depth.mapped()).to_vec(),
        });
        Ok(FrameOutput {
            passes,
            image,
            gbuffer,
            record_ms,
            submit_wait_ms,
        })
    }
}

fn copy_to_buffer(d: &Device, cmd: vk::CommandBuffer, img: &Image, buf: &Buffer) {
    let region = [vk::BufferImageCopy::default()
        .image_subresource(
            vk::ImageSubresourceLayers::default()
                .aspect_mask(img.desc.aspect())
                .layer_count(1),
        )
        .image_extent(vk::Extent3D {
            width: img.desc.extent[0],
            height: img.desc.extent[1],
            depth: 1,
        })];
    // SAFETY: the image is in TRANSFER_SRC layout (barrier just before) and
    // the buffer holds exactly one copy of it.
    unsafe {
        d.raw
            .cmd_copy_image_to_buffer(cmd, img.raw, vk::ImageLayout::TRANSFER_SRC_OPTIMAL, buf.raw, &region)
    };
}

impl Drop for Renderer {
    fn drop(&mut self) {
        // Every frame waits for its fence, but an error mid-frame may not
        // have: make sure nothing is in flight before the fields go.
        let _ = self.device.wait_idle();
    }
}
