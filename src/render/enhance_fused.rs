//! The fused enhancement: the edge test, the unsharp mask and the display
//! composite computed by the display pass's own dispatch, with at most one
//! dispatch before it (the horizontal blur). The display pass owns these
//! parts; this module creates them and records their share of the pass.
//!
//! Two forms are kept, both giving the separate path's image:
//! - **runs** (the default): each invocation walks a run of pixels along the
//!   blur axis with a sliding window in registers (shaders/enhance_rows.comp,
//!   shaders/enhance_columns.comp), so a pixel is loaded about once per run
//!   instead of once per tap;
//! - **shared tile**: each workgroup loads its tile and apron into shared
//!   memory and blurs there (shaders/enhance_fused.comp). Slower on lavapipe,
//!   where shared memory and barriers are expensive, and kept for
//!   measurements on other devices.

use std::sync::Arc;

use ash::vk;

use crate::gpu::barrier::Access;
use crate::gpu::commands::CommandContext;
use crate::gpu::handles::Pipeline;
use crate::gpu::pipeline;
use crate::gpu::timestamps::PassTimer;
use crate::gpu::{Buffer, BufferDesc, Device, GpuError, Image, ImageDesc};
use crate::look::{EdgeSettings, UnsharpSettings};
use crate::shaders;

use super::bound_set::{BoundSet, Descriptor};
use super::enhance_pass::DepthFrame;
use super::gpu_types::{BlurPush, DisplayPush, EnhanceParams, FusedPush, FUSED_MAX_RADIUS};
use super::interface::{blur_rows as rows, display as dp, Slot};
use super::settings::Tile;
use super::targets::GBufferTargets;

const C: vk::ShaderStageFlags = vk::ShaderStageFlags::COMPUTE;
/// Pixels per invocation of the run form (`RUN` in its shaders).
const RUN: u32 = 64;
/// Invocations per workgroup of the run form, each way.
const RUN_GROUP: u32 = 8;

/// Which fused form.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FusedForm {
    Runs,
    SharedTile(Tile),
}

/// The fused enhancement's settings.
#[derive(Clone, Copy, Debug)]
pub struct FusedEnhancement {
    pub edges: EdgeSettings,
    pub unsharp: UnsharpSettings,
    pub form: FusedForm,
    /// Also write the factor to an image (for read-back).
    pub keep_factor: bool,
}

impl FusedEnhancement {
    /// Whether this form can do what the settings ask with `samples` per
    /// pixel: one, and a blur its window or apron holds.
    pub fn fits(&self, samples: u32) -> bool {
        let radius_fits = match self.form {
            FusedForm::Runs => !self.unsharp.enabled || blur_radius(self.unsharp.sigma) <= RUN_MAX_RADIUS,
            FusedForm::SharedTile(_) => !self.unsharp.enabled || blur_radius(self.unsharp.sigma) <= FUSED_MAX_RADIUS,
        };
        samples == 1 && radius_fits
    }
}

/// The blur visits ceil(3σ) pixels each way.
pub fn blur_radius(sigma: f64) -> i32 {
    (3.0 * sigma as f32).ceil() as i32
}

/// The run shaders' window: the define for the smallest that holds `radius`.
fn window_define(radius: i32) -> Option<&'static str> {
    match radius {
        ..=3 => Some("RADIUS_3"),
        4..=6 => Some("RADIUS_6"),
        7..=9 => Some("RADIUS_9"),
        10..=12 => Some("RADIUS_12"),
        _ => None,
    }
}

/// The largest blur radius the run form's window holds (`MAX_RADIUS` of
/// shaders/blur_window.glsl without a `RADIUS_*` define).
pub const RUN_MAX_RADIUS: i32 = 16;

/// The horizontal blur of the run form, into `buffer`: one f32 per pixel,
/// row-major. A storage buffer, because lavapipe loads and stores those for
/// less than an image's texels.
struct RowsBlur {
    pipeline: Pipeline,
    bound: BoundSet,
    buffer: Buffer,
}

pub struct FusedParts {
    pub settings: FusedEnhancement,
    rows: Option<RowsBlur>,
    /// The factor at the targets' size where the settings keep it, else a
    /// one-texel placeholder for the slot (SPEC_FACTOR off: never written).
    factor: Image,
}

impl FusedParts {
    pub fn new(device: &Arc<Device>, targets: &GBufferTargets, settings: FusedEnhancement) -> Result<Self, GpuError> {
        let (extent, name) = match settings.keep_factor {
            true => (targets.extent, "enhance factor"),
            false => ([1, 1], "unused enhance factor placeholder"),
        };
        let factor = Image::new(
            device,
            ImageDesc::new_2d(
                vk::Format::R32_SFLOAT,
                extent,
                vk::ImageUsageFlags::STORAGE | vk::ImageUsageFlags::TRANSFER_SRC,
            ),
            name,
        )?;
        let rows = match (settings.form, settings.unsharp.enabled) {
            (FusedForm::Runs, true) => Some(RowsBlur::new(device, targets, &settings.unsharp)?),
            _ => None,
        };
        Ok(Self { settings, rows, factor })
    }

    /// The slots the composite shader adds to the display pass's.
    pub fn resources(&self, targets: &GBufferTargets) -> Vec<(Slot, Descriptor)> {
        let mut r = Vec::new();
        if self.settings.edges.enabled {
            let normal = targets.normal.as_ref().expect("edges need the normal target");
            r.push((dp::NORMAL, Descriptor::sampled(normal)));
        }
        r.push((dp::DEPTH, Descriptor::sampled(&targets.depth)));
        if let Some(rows) = &self.rows {
            r.push((dp::ROWS, Descriptor::buffer(&rows.buffer)));
        }
        r
    }

    /// The composite shader for this form; `packed_intensity` where the
    /// packed normal target holds the intensity (and no target of its own).
    pub fn shader(&self, packed_intensity: bool) -> &'static [u8] {
        let s = &self.settings;
        let mut defines = shaders::features(&[("EDGES", s.edges.enabled), ("UNSHARP", s.unsharp.enabled)]);
        match s.form {
            FusedForm::Runs => {
                if s.unsharp.enabled {
                    defines.extend(window_define(blur_radius(s.unsharp.sigma)));
                }
                // The packed target holds the intensity only with edges.
                if packed_intensity && s.edges.enabled {
                    defines.push("PACKED_INTENSITY");
                }
                shaders::variant("enhance_columns", &defines)
            }
            FusedForm::SharedTile(t) => {
                defines.extend(t.define());
                shaders::variant("enhance_fused", &defines)
            }
        }
    }

    /// The factor image where the settings keep it.
    pub fn kept_factor(&self) -> Option<&Image> {
        self.settings.keep_factor.then_some(&self.factor)
    }

    /// What the factor slot is bound to.
    pub fn factor_slot(&self) -> &Image {
        &self.factor
    }

    pub fn images(&self) -> Vec<&Image> {
        self.kept_factor().into_iter().collect()
    }

    /// Records the dispatch before the composite, where the form has one.
    pub fn record_before(&self, ctx: &CommandContext, timer: &PassTimer, targets: &GBufferTargets, depth: DepthFrame) {
        if let Some(r) = &self.rows {
            timer.dispatch(ctx.cmd, "blur rows", || {
                r.record(ctx, targets, &self.settings.unsharp, depth)
            });
        }
    }

    /// Moves what the composite dispatch reads and writes, besides the
    /// display pass's own images, to their uses.
    pub fn prepare(&self, ctx: &CommandContext, targets: &GBufferTargets) {
        if let (true, Some(n)) = (self.settings.edges.enabled, &targets.normal) {
            ctx.transition(n, Access::ComputeSampled);
        }
        ctx.transition(&targets.depth, Access::ComputeSampled);
        if self.rows.is_some() {
            ctx.memory_barrier(Access::ComputeStorageWrite, Access::ComputeStorageRead);
        }
        // The placeholder too: its descriptor names the general layout.
        ctx.overwrite(&self.factor, Access::ComputeStorageWrite);
    }

    pub fn push(&self, display: DisplayPush, depth: DepthFrame) -> FusedPush {
        let (e, u) = (&self.settings.edges, &self.settings.unsharp);
        FusedPush {
            display,
            params: EnhanceParams::new(e, u.lambda as f32, depth),
            sigma: u.sigma as f32,
            radius: blur_radius(u.sigma),
        }
    }

    /// Workgroups of the composite dispatch.
    pub fn groups(&self, [w, h]: [u32; 2]) -> [u32; 3] {
        match self.settings.form {
            // One invocation per pair of columns, RUN rows each.
            FusedForm::Runs => [w.div_ceil(2 * RUN_GROUP), h.div_ceil(RUN * RUN_GROUP), 1],
            FusedForm::SharedTile(t) => {
                let [tx, ty] = t.size();
                [w.div_ceil(tx), h.div_ceil(ty), 1]
            }
        }
    }
}

impl RowsBlur {
    fn new(device: &Arc<Device>, targets: &GBufferTargets, unsharp: &UnsharpSettings) -> Result<Self, GpuError> {
        let [w, h] = targets.extent;
        let buffer = Buffer::new(
            device,
            BufferDesc::new_gpu_only(w as u64 * h as u64 * 4, vk::BufferUsageFlags::STORAGE_BUFFER),
            "enhance blur rows",
        )?;
        let bound = BoundSet::new(
            device,
            &[
                (rows::DEPTH, Descriptor::sampled(&targets.depth)),
                (rows::ROWS, Descriptor::buffer(&buffer)),
            ],
            (std::mem::size_of::<BlurPush>() as u32, C),
            "blur rows",
        )?;
        let defines: Vec<&str> = window_define(blur_radius(unsharp.sigma)).into_iter().collect();
        let spirv = shaders::variant("blur_rows", &defines);
        let pipeline = pipeline::compute_pipeline(device, &bound.layout, spirv, 0, "blur rows pipeline")?;
        Ok(Self {
            pipeline,
            bound,
            buffer,
        })
    }

    fn record(&self, ctx: &CommandContext, targets: &GBufferTargets, unsharp: &UnsharpSettings, depth: DepthFrame) {
        let [w, h] = targets.extent;
        let push = BlurPush {
            size: [w as i32, h as i32],
            axis: [1, 0],
            sigma: unsharp.sigma as f32,
            radius: blur_radius(unsharp.sigma),
            depth,
        };
        ctx.transition(&targets.depth, Access::ComputeSampled);
        // The previous frame's composite read the buffer.
        ctx.memory_barrier(Access::ComputeStorageRead, Access::ComputeStorageWrite);
        // One invocation per run of RUN pixels of a row.
        let groups = [w.div_ceil(RUN * RUN_GROUP), h.div_ceil(RUN_GROUP), 1];
        ctx.dispatch(
            &self.pipeline,
            &self.bound.layout,
            &self.bound.sets.sets,
            bytemuck::bytes_of(&push),
            groups,
        );
    }
}
