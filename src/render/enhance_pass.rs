//! The enhancement pass (compute): edges from object-id, normal and depth
//! discontinuities, and unsharp masking of the depth buffer with a separable
//! Gaussian. It exists only when the style turns one of them on; each part
//! allocates its images only when it is on.

use std::sync::Arc;

use ash::vk;

use crate::gpu::barrier::Access;
use crate::gpu::commands::{dispatch_size, CommandContext};
use crate::gpu::handles::{DescriptorSetLayout, Pipeline, PipelineLayout};
use crate::gpu::pipeline::{self, Binding, DescriptorSets, DescriptorWrites};
use crate::gpu::timestamps::PassTimer;
use crate::gpu::{Device, GpuError, Image, ImageDesc};
use crate::look::{EdgeSettings, UnsharpSettings};
use crate::shaders;

pub use super::gpu_types::DepthFrame;
use super::gpu_types::{BlurPush, EnhanceParams, EnhancePush};
use super::targets::GBufferTargets;

const C: vk::ShaderStageFlags = vk::ShaderStageFlags::COMPUTE;
const SAMPLED: vk::DescriptorType = vk::DescriptorType::SAMPLED_IMAGE;
const STORAGE: vk::DescriptorType = vk::DescriptorType::STORAGE_IMAGE;
const DEPTH_READ: vk::ImageLayout = vk::ImageLayout::DEPTH_STENCIL_READ_ONLY_OPTIMAL;
const COLOR_READ: vk::ImageLayout = vk::ImageLayout::SHADER_READ_ONLY_OPTIMAL;

struct Blur {
    from_depth: Pipeline,
    from_image: Pipeline,
    layouts: [PipelineLayout; 2],
    sets: DescriptorSets,
    _set_layouts: [DescriptorSetLayout; 2],
    horizontal: Image,
    vertical: Image,
    settings: UnsharpSettings,
}

pub struct EnhancePass {
    blur: Option<Blur>,
    pipeline: Pipeline,
    layout: PipelineLayout,
    sets: DescriptorSets,
    _set_layout: DescriptorSetLayout,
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
        let mut bindings = vec![Binding::new(0, SAMPLED, C)];
        if edges.enabled {
            bindings.push(Binding::new(1, SAMPLED, C));
        }
        bindings.push(Binding::new(2, SAMPLED, C));
        bindings.push(Binding::new(3, STORAGE, C));
        if blur.is_some() {
            bindings.push(Binding::new(4, STORAGE, C));
        }
        let set_layout = pipeline::set_layout(device, &bindings, "enhance set layout")?;
        let layout = pipeline::pipeline_layout(
            device,
            &[set_layout.raw],
            std::mem::size_of::<EnhancePush>() as u32,
            C,
            "enhance pipeline layout",
        )?;
        let sets = DescriptorSets::new(device, &[(&set_layout, &bindings)], "enhance")?;
        let s = sets.sets[0];
        let mut w = DescriptorWrites::default()
            .image(s, 0, SAMPLED, separate_ids(targets).view, COLOR_READ)
            .image(s, 2, SAMPLED, targets.depth.view, DEPTH_READ)
            .image(s, 3, STORAGE, factor.view, vk::ImageLayout::GENERAL);
        if edges.enabled {
            let normal = targets.normal.as_ref().expect("edges need the normal target");
            w = w.image(s, 1, SAMPLED, normal.view, COLOR_READ);
        }
        if let Some(b) = &blur {
            w = w.image(s, 4, STORAGE, b.vertical.view, vk::ImageLayout::GENERAL);
        }
        w.submit(device);
        let spirv = shaders::variant(
            "enhance",
            &shaders::features(&[("EDGES", edges.enabled), ("UNSHARP", unsharp.enabled), ("MSAA", msaa)]),
        );
        let pipeline = pipeline::compute_pipeline(device, &layout, spirv, "enhance pipeline")?;
        Ok(Some(Self {
            blur,
            pipeline,
            layout,
            sets,
            _set_layout: set_layout,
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
                &self.layout,
                &self.sets.sets,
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
        let b_depth = [Binding::new(0, SAMPLED, C), Binding::new(1, STORAGE, C)];
        let b_image = [Binding::new(0, STORAGE, C), Binding::new(1, STORAGE, C)];
        let l_depth = pipeline::set_layout(device, &b_depth, "blur from depth set layout")?;
        let l_image = pipeline::set_layout(device, &b_image, "blur image set layout")?;
        let push = std::mem::size_of::<BlurPush>() as u32;
        let layouts = [
            pipeline::pipeline_layout(device, &[l_depth.raw], push, C, "blur from depth pipeline layout")?,
            pipeline::pipeline_layout(device, &[l_image.raw], push, C, "blur image pipeline layout")?,
        ];
        let sets = DescriptorSets::new(device, &[(&l_depth, &b_depth), (&l_image, &b_image)], "blur")?;
        let g = vk::ImageLayout::GENERAL;
        DescriptorWrites::default()
            .image(sets.sets[0], 0, SAMPLED, targets.depth.view, DEPTH_READ)
            .image(sets.sets[0], 1, STORAGE, horizontal.view, g)
            .image(sets.sets[1], 0, STORAGE, horizontal.view, g)
            .image(sets.sets[1], 1, STORAGE, vertical.view, g)
            .submit(device);
        Ok(Self {
            from_depth: pipeline::compute_pipeline(
                device,
                &layouts[0],
                shaders::variant(
                    "blur",
                    &shaders::features(&[("FROM_DEPTH", true), ("MSAA", targets.multisampled())]),
                ),
                "blur from depth pipeline",
            )?,
            from_image: pipeline::compute_pipeline(
                device,
                &layouts[1],
                shaders::variant("blur", &[]),
                "blur image pipeline",
            )?,
            layouts,
            sets,
            _set_layouts: [l_depth, l_image],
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
                &self.layouts[0],
                0usize,
                (&targets.depth, Access::ComputeSampled),
                &self.horizontal,
                [1, 0],
                "blur x",
            ),
            (
                &self.from_image,
                &self.layouts[1],
                1usize,
                (&self.horizontal, Access::ComputeStorageRead),
                &self.vertical,
                [0, 1],
                "blur y",
            ),
        ];
        for (pipe, layout, set, (src, read), dst, axis, name) in passes {
            push.axis = axis;
            timer.dispatch(ctx.cmd, name, || {
                ctx.transition(src, read);
                ctx.overwrite(dst, Access::ComputeStorageWrite);
                ctx.dispatch(
                    pipe,
                    layout,
                    &self.sets.sets[set..=set],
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
