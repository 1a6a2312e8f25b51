//! The display pass (compute): composites intensity, enhancement factor and
//! selection highlight into the 8-bit output image. The paper draws a
//! screen-aligned quad; a compute pass writing the image directly does the
//! same work without a second render pass. With the fused enhancement
//! (`enhance_fused.rs`) the same dispatch computes the enhancement too, so
//! the frame has one full-screen dispatch after the G-buffer, and at most
//! one blur dispatch before it.

use std::sync::Arc;

use ash::vk;

use crate::gpu::barrier::Access;
use crate::gpu::commands::{dispatch_size, CommandContext};
use crate::gpu::handles::Pipeline;
use crate::gpu::pipeline;
use crate::gpu::timestamps::PassTimer;
use crate::gpu::{Buffer, Device, GpuError, Image, ImageDesc};
use crate::look::DisplaySettings;
use crate::shaders;

use super::bound_set::{BoundSet, Descriptor};
use super::enhance_fused::{FusedEnhancement, FusedParts};
use super::enhance_pass::DepthFrame;
use super::gpu_types::{DisplayPush, FusedPush};
use super::interface::display as dp;
use super::interface::Slot;
use super::settings::Selection;
use super::targets::GBufferTargets;

const C: vk::ShaderStageFlags = vk::ShaderStageFlags::COMPUTE;
pub const OUTPUT_FORMAT: vk::Format = vk::Format::R8G8B8A8_UNORM;

/// What the display pass multiplies in.
pub enum Enhancement<'a> {
    None,
    /// The factor image of the separate enhancement pass.
    Factor(&'a Image),
    /// Computed in the display dispatch itself.
    Fused(FusedEnhancement),
}

pub struct DisplayPass {
    pipeline: Pipeline,
    bound: BoundSet,
    pub output: Image,
    /// The selection bits (one zero word without a selection).
    _selection: Buffer,
    push: DisplayPush,
    fused: Option<FusedParts>,
}

impl DisplayPass {
    pub fn new(
        device: &Arc<Device>,
        targets: &GBufferTargets,
        enhancement: Enhancement,
        settings: &DisplaySettings,
        sel_in: &Selection,
        max_id: u32,
    ) -> Result<Self, GpuError> {
        let output = Image::new(
            device,
            ImageDesc::new_2d(
                OUTPUT_FORMAT,
                targets.output,
                vk::ImageUsageFlags::STORAGE | vk::ImageUsageFlags::TRANSFER_SRC,
            ),
            "display output",
        )?;
        let fused = match enhancement {
            Enhancement::Fused(f) => Some(FusedParts::new(device, targets, f)?),
            _ => None,
        };
        let factor = match enhancement {
            Enhancement::Factor(f) => Some(f),
            _ => fused.as_ref().map(|f| f.factor_slot()),
        };
        // Without a selection the shader's highlight is specialized away and
        // one zero word stands in for the bits.
        let highlight = !sel_in.is_empty();
        let bits = match highlight {
            true => sel_in.bits(max_id),
            false => vec![0],
        };
        let selection = Buffer::with_data(
            device,
            bytemuck::cast_slice(&bits),
            vk::BufferUsageFlags::STORAGE_BUFFER,
            "selection bits",
        )?;
        let selection_words = if highlight { bits.len() as u32 } else { 0 };
        // Intensity and ids where they have targets of their own (not
        // packed), the output, the factor where there is one.
        let mut resources: Vec<(Slot, Descriptor)> = [
            (dp::INTENSITY, targets.intensity.as_ref()),
            (dp::ID, targets.id.as_ref()),
        ]
        .into_iter()
        .filter_map(|(slot, image)| Some((slot, Descriptor::sampled(image?))))
        .collect();
        resources.push((dp::OUTPUT, Descriptor::storage(&output)));
        resources.push((dp::SELECTION, Descriptor::buffer(&selection)));
        if let Some(f) = factor {
            resources.push((dp::FACTOR, Descriptor::storage(f)));
        }
        if let Some(f) = &fused {
            resources.extend(f.resources(targets));
        }
        let push_size = match fused {
            Some(_) => std::mem::size_of::<FusedPush>(),
            None => std::mem::size_of::<DisplayPush>(),
        };
        let bound = BoundSet::new(device, &resources, (push_size as u32, C), "display")?;
        let spirv = match &fused {
            Some(f) => f.shader(targets.intensity.is_none()),
            None => shaders::variant(
                "display",
                &shaders::features(&[("ENHANCE", factor.is_some()), ("MSAA", targets.multisampled())]),
            ),
        };
        let keeps_factor = fused.as_ref().is_some_and(|f| f.kept_factor().is_some());
        let spec = [
            (highlight, dp::SPEC_HIGHLIGHT),
            (targets.color(), dp::SPEC_COLOR),
            (keeps_factor, dp::SPEC_FACTOR),
        ]
        .iter()
        .filter(|(on, _)| *on)
        .fold(0, |word, (_, bit)| word | bit);
        let pipeline = pipeline::compute_pipeline(device, &bound.layout, spirv, spec, "display pipeline")?;
        let reference = sel_in.reference.unwrap_or(0);
        let bg = settings.background.map(|c| c as f32);
        let hl = settings.highlight.map(|c| c as f32);
        let push = DisplayPush {
            background: [bg[0], bg[1], bg[2], if settings.transparent { 0.0 } else { 1.0 }],
            highlight: [hl[0], hl[1], hl[2], 0.5],
            size: targets.output,
            reference,
            selection_words,
        };
        Ok(Self {
            pipeline,
            bound,
            output,
            _selection: selection,
            push,
            fused,
        })
    }

    pub fn set_reference(&mut self, reference: Option<u32>) {
        self.push.reference = reference.unwrap_or(0);
    }

    /// The fused enhancement's factor image, where it keeps one.
    pub fn factor(&self) -> Option<&Image> {
        self.fused.as_ref().and_then(|f| f.kept_factor())
    }

    /// Every image the pass writes.
    pub fn images(&self) -> Vec<&Image> {
        let mut v = vec![&self.output];
        if let Some(f) = &self.fused {
            v.extend(f.images());
        }
        v
    }

    /// Records the pass (Algorithm 1, line 13; fused, lines 12 and 13) over
    /// `targets` and the separate enhancement's `factor` the pass was built
    /// with; the output image is left as written.
    pub fn record(
        &self,
        ctx: &CommandContext,
        timer: &PassTimer,
        targets: &GBufferTargets,
        factor: Option<&Image>,
        depth: DepthFrame,
    ) {
        if let Some(f) = &self.fused {
            f.record_before(ctx, timer, targets, depth);
        }
        let record = || {
            for image in [&targets.intensity, &targets.id].into_iter().flatten() {
                ctx.transition(image, Access::ComputeSampled);
            }
            if let Some(f) = factor {
                ctx.transition(f, Access::ComputeStorageRead);
            }
            ctx.overwrite(&self.output, Access::ComputeStorageWrite);
            match &self.fused {
                None => {
                    let [gx, gy] = dispatch_size(self.push.size);
                    ctx.dispatch(
                        &self.pipeline,
                        &self.bound.layout,
                        &self.bound.sets.sets,
                        bytemuck::bytes_of(&self.push),
                        [gx, gy, 1],
                    );
                }
                Some(f) => {
                    f.prepare(ctx, targets);
                    ctx.dispatch(
                        &self.pipeline,
                        &self.bound.layout,
                        &self.bound.sets.sets,
                        bytemuck::bytes_of(&f.push(self.push, depth)),
                        f.groups(targets.extent),
                    );
                }
            }
        };
        // The fused composite is timed on its own, under a name that says
        // the display composite is in it.
        match &self.fused {
            Some(_) => timer.dispatch(ctx.cmd, "enhance+display", record),
            None => record(),
        }
    }
}
