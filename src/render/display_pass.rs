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
use crate::gpu::handles::{DescriptorSetLayout, Pipeline, PipelineLayout};
use crate::gpu::pipeline::{self, Binding, DescriptorSets, DescriptorWrites};
use crate::gpu::timestamps::PassTimer;
use crate::gpu::{Buffer, Device, GpuError, Image, ImageDesc};
use crate::look::DisplaySettings;
use crate::shaders;

use super::enhance_fused::{FusedEnhancement, FusedParts};
use super::enhance_pass::DepthFrame;
use super::gpu_types::{DisplayPush, FusedPush};
use super::settings::Selection;
use super::targets::GBufferTargets;

const C: vk::ShaderStageFlags = vk::ShaderStageFlags::COMPUTE;
const SAMPLED: vk::DescriptorType = vk::DescriptorType::SAMPLED_IMAGE;
const STORAGE: vk::DescriptorType = vk::DescriptorType::STORAGE_IMAGE;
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
    layout: PipelineLayout,
    sets: DescriptorSets,
    _set_layout: DescriptorSetLayout,
    pub output: Image,
    /// The selection bits and their word count; bound at binding 4.
    _selection: Option<(Buffer, u32)>,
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
            _ => fused.as_ref().and_then(|f| f.factor.as_ref()),
        };
        // Intensity and ids, where they have targets of their own (not
        // packed), and the output.
        let mut bindings = Vec::new();
        if targets.intensity.is_some() {
            bindings.push(Binding::new(0, SAMPLED, C));
        }
        if targets.id.is_some() {
            bindings.push(Binding::new(1, SAMPLED, C));
        }
        bindings.push(Binding::new(2, STORAGE, C));
        if factor.is_some() {
            bindings.push(Binding::new(3, STORAGE, C));
        }
        let selection = if sel_in.is_empty() {
            None
        } else {
            bindings.push(Binding::new(4, vk::DescriptorType::STORAGE_BUFFER, C));
            let bits = sel_in.bits(max_id);
            let buf = Buffer::with_data(
                device,
                bytemuck::cast_slice(&bits),
                vk::BufferUsageFlags::STORAGE_BUFFER,
                "selection bits",
            )?;
            Some((buf, bits.len() as u32))
        };
        if let Some(f) = &fused {
            f.bindings(&mut bindings);
        }
        let set_layout = pipeline::set_layout(device, &bindings, "display set layout")?;
        let push_size = match fused {
            Some(_) => std::mem::size_of::<FusedPush>(),
            None => std::mem::size_of::<DisplayPush>(),
        };
        let layout = pipeline::pipeline_layout(
            device,
            &[set_layout.raw],
            push_size as u32,
            C,
            "display pipeline layout",
        )?;
        let sets = DescriptorSets::new(device, &[(&set_layout, &bindings)], "display")?;
        let s = sets.sets[0];
        let read = vk::ImageLayout::SHADER_READ_ONLY_OPTIMAL;
        let general = vk::ImageLayout::GENERAL;
        let mut w = DescriptorWrites::default().image(s, 2, STORAGE, output.view, general);
        if let Some(i) = &targets.intensity {
            w = w.image(s, 0, SAMPLED, i.view, read);
        }
        if let Some(i) = &targets.id {
            w = w.image(s, 1, SAMPLED, i.view, read);
        }
        if let Some(f) = factor {
            w = w.image(s, 3, STORAGE, f.view, general);
        }
        if let Some((b, _)) = &selection {
            w = w.buffer(s, 4, vk::DescriptorType::STORAGE_BUFFER, b.raw);
        }
        if let Some(f) = &fused {
            w = f.writes(w, s, targets);
        }
        w.submit(device);
        let spirv = match &fused {
            Some(f) => f.shader(selection.is_some(), targets.color(), targets.intensity.is_none()),
            None => shaders::variant(
                "display",
                &shaders::features(&[
                    ("ENHANCE", factor.is_some()),
                    ("HIGHLIGHT", selection.is_some()),
                    ("MSAA", targets.multisampled()),
                    ("COLOR", targets.color()),
                ]),
            ),
        };
        let pipeline = pipeline::compute_pipeline(device, &layout, spirv, "display pipeline")?;
        let reference = sel_in.reference.unwrap_or(0);
        let bg = settings.background.map(|c| c as f32);
        let hl = settings.highlight.map(|c| c as f32);
        let push = DisplayPush {
            background: [bg[0], bg[1], bg[2], if settings.transparent { 0.0 } else { 1.0 }],
            highlight: [hl[0], hl[1], hl[2], 0.5],
            size: targets.output,
            reference,
            selection_words: selection.as_ref().map_or(0, |s| s.1),
        };
        Ok(Self {
            pipeline,
            layout,
            sets,
            _set_layout: set_layout,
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
        self.fused.as_ref().and_then(|f| f.factor.as_ref())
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
                        &self.layout,
                        &self.sets.sets,
                        bytemuck::bytes_of(&self.push),
                        [gx, gy, 1],
                    );
                }
                Some(f) => {
                    f.prepare(ctx, targets);
                    ctx.dispatch(
                        &self.pipeline,
                        &self.layout,
                        &self.sets.sets,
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
