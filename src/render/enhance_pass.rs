//! The enhancement pass (compute): edges from object-id, normal and depth
//! discontinuities, and unsharp masking of the depth buffer with a separable
//! Gaussian. It exists only when the style turns one of them on; each part
//! allocates its images only when it is on.

use std::sync::Arc;

use ash::vk;

use crate::gpu::barrier::Access;
use crate::gpu::commands::{dispatch_size, CommandContext};
use crate::gpu::handles::Pipeline;
use crate::gpu::pipeline;
use crate::gpu::timestamps::PassTimer;
use crate::gpu::{Device, GpuError, Image, ImageDesc};
use crate::look::{EdgeSettings, UnsharpSettings};
use crate::shaders;

use super::bound_set::{BoundSet, Descriptor};
pub use super::gpu_types::DepthFrame;
use super::gpu_types::{BlurPush, EnhanceParams, EnhancePush};
use super::interface::{blur as bl, enhance as en};
use super::targets::GBufferTargets;

const C: vk::ShaderStageFlags = vk::ShaderStageFlags::COMPUTE;

struct Blur {
    from_depth: Pipeline,
    from_image: Pipeline,
    sets: [BoundSet; 2],
    horizontal: Image,
    vertical: Image,
    settings: UnsharpSettings,
}

pub struct EnhancePass {
    blur: Option<Blur>,
    pipeline: Pipeline,
    bound: BoundSet,
    pub factor: Image,
    edges: EdgeSettings,
    lambda: f32,
}

fn storage_image(device: &Arc<Device>, extent: [u32; 2], name: &str) -> Result<Image, GpuError> {
    Image::new(
        device,
        ImageDesc::new_2d(vk::Format::R32_SFLOAT, extent, vk::ImageUsageFlags::STORAGE),
        name,
    )
}

/// The id target: the separate pass runs on unpacked targets only.
fn separate_ids(targets: &GBufferTargets) -> &Image {
    targets
        .id
        .as_ref()
        .expect("the separate enhancement reads an id target")
}

impl EnhancePass {
    /// `None` when neither edges nor unsharp masking is on: no pipeline, no
    /// image, no dispatch.
    pub fn new(
        device: &Arc<Device>,
        targets: &GBufferTargets,
        edges: EdgeSettings,
        unsharp: UnsharpSettings,
    ) -> Result<Option<Self>, GpuError> {
        if !edges.enabled && !unsharp.enabled {
            return Ok(None);
        }
        // At the output's size: with supersampling the shaders read the
        // middle texel of each pixel's block.
        let extent = targets.output;
        let msaa = targets.multisampled();
        let blur = if unsharp.enabled {
            Some(Blur::new(device, targets, unsharp)?)
        } else {
            None
        };
        let factor = Image::new(
            device,
            // Copied out when a test or benchmark counts edge pixels.
            ImageDesc::new_2d(
                vk::Format::R32_SFLOAT,
                extent,
                vk::ImageUsageFlags::STORAGE | vk::ImageUsageFlags::TRANSFER_SRC,
            ),
            "enhance factor",
        )?;
        let mut resources = vec![
            (en::ID, Descriptor::sampled(separate_ids(targets))),
            (en::DEPTH, Descriptor::sampled(&targets.depth)),
            (en::FACTOR, Descriptor::storage(&factor)),
        ];
        if edges.enabled {
            let normal = targets.normal.as_ref().expect("edges need the normal target");
            resources.push((en::NORMAL, Descriptor::sampled(normal)));
        }
        if let Some(b) = &blur {
            resources.push((en::BLURRED, Descriptor::storage(&b.vertical)));
        }
        let bound = BoundSet::new(
            device,
            &resources,
            (std::mem::size_of::<EnhancePush>() as u32, C),
            "enhance",
        )?;
        let spirv = shaders::variant(
            "enhance",
            &shaders::features(&[("EDGES", edges.enabled), ("UNSHARP", unsharp.enabled), ("MSAA", msaa)]),
        );
        let pipeline = pipeline::compute_pipeline(device, &bound.layout, spirv, 0, "enhance pipeline")?;
        Ok(Some(Self {
            blur,
            pipeline,
            bound,
            factor,
            edges,
            lambda: unsharp.lambda as f32,
        }))
    }

    pub fn images(&self) -> Vec<&Image> {
        let mut v = vec![&self.factor];
        if let Some(b) = &self.blur {
            v.push(&b.horizontal);
            v.push(&b.vertical);
        }
        v
    }

    /// Records the pass (Algorithm 1, line 12) over the G-buffer in
    /// `targets`; `factor` is left as written, for its reader to move on.
    pub fn record(&self, ctx: &CommandContext, timer: &PassTimer, targets: &GBufferTargets, depth: DepthFrame) {
        let extent = targets.output;
        let [gx, gy] = dispatch_size(extent);
        if let Some(b) = &self.blur {
            b.record(ctx, timer, targets, depth);
        }
        let push = EnhancePush {
            size: [extent[0] as i32, extent[1] as i32],
            params: EnhanceParams::new(&self.edges, self.lambda, depth),
        };
        timer.dispatch(ctx.cmd, "combine", || {
            if let Some(b) = &self.blur {
                ctx.transition(&b.vertical, Access::ComputeStorageRead);
            }
            ctx.transition(separate_ids(targets), Access::ComputeSampled);
            if let (true, Some(n)) = (self.edges.enabled, &targets.normal) {
                ctx.transition(n, Access::ComputeSampled);
            }
            ctx.transition(&targets.depth, Access::ComputeSampled);
            ctx.overwrite(&self.factor, Access::ComputeStorageWrite);
            ctx.dispatch(
                &self.pipeline,
                &self.bound.layout,
                &self.bound.sets.sets,
                bytemuck::bytes_of(&push),
                [gx, gy, 1],
            )
        });
    }
}

impl Blur {
    fn new(device: &Arc<Device>, targets: &GBufferTargets, settings: UnsharpSettings) -> Result<Self, GpuError> {
        let horizontal = storage_image(device, targets.output, "enhance blur horizontal")?;
        let vertical = storage_image(device, targets.output, "enhance blur vertical")?;
        let push = (std::mem::size_of::<BlurPush>() as u32, C);
        // Depth to horizontal, then horizontal to vertical.
        let sets = [
            BoundSet::new(
                device,
                &[
                    (bl::SRC_DEPTH, Descriptor::sampled(&targets.depth)),
                    (bl::DST, Descriptor::storage(&horizontal)),
                ],
                push,
                "blur from depth",
            )?,
            BoundSet::new(
                device,
                &[
                    (bl::SRC, Descriptor::storage(&horizontal)),
                    (bl::DST, Descriptor::storage(&vertical)),
                ],
                push,
                "blur image",
            )?,
        ];
        let msaa = targets.multisampled();
        Ok(Self {
            from_depth: pipeline::compute_pipeline(
                device,
                &sets[0].layout,
                shaders::variant("blur", &shaders::features(&[("FROM_DEPTH", true), ("MSAA", msaa)])),
                0,
                "blur from depth pipeline",
            )?,
            from_image: pipeline::compute_pipeline(
                device,
                &sets[1].layout,
                shaders::variant("blur", &[]),
                0,
                "blur image pipeline",
            )?,
            sets,
            horizontal,
            vertical,
            settings,
        })
    }

    fn record(&self, ctx: &CommandContext, timer: &PassTimer, targets: &GBufferTargets, depth: DepthFrame) {
        let extent = targets.output;
        let [gx, gy] = dispatch_size(extent);
        let sigma = self.settings.sigma as f32;
        let mut push = BlurPush {
            size: [extent[0] as i32, extent[1] as i32],
            axis: [1, 0],
            sigma,
            radius: (3.0 * sigma).ceil() as i32,
            depth,
        };
        // Depth to horizontal, then horizontal to vertical.
        let passes = [
            (
                &self.from_depth,
                &self.sets[0],
                (&targets.depth, Access::ComputeSampled),
                &self.horizontal,
                [1, 0],
                "blur x",
            ),
            (
                &self.from_image,
                &self.sets[1],
                (&self.horizontal, Access::ComputeStorageRead),
                &self.vertical,
                [0, 1],
                "blur y",
            ),
        ];
        for (pipe, bound, (src, read), dst, axis, name) in passes {
            push.axis = axis;
            timer.dispatch(ctx.cmd, name, || {
                ctx.transition(src, read);
                ctx.overwrite(dst, Access::ComputeStorageWrite);
                ctx.dispatch(
                    pipe,
                    &bound.layout,
                    &bound.sets.sets,
                    bytemuck::bytes_of(&push),
                    [gx, gy, 1],
                )
            });
        }
    }
}

impl EnhanceParams {
    pub fn new(edges: &EdgeSettings, lambda: f32, depth: DepthFrame) -> Self {
        Self {
            normal_threshold: edges.normal_threshold as f32,
            depth_threshold: edges.depth_threshold as f32,
            strength: edges.strength as f32,
            lambda,
            depth,
            id_edges: edges.object_id as u32,
        }
    }
}
