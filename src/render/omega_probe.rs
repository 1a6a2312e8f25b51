//! Evaluates ω on the GPU at chosen inputs (a compute dispatch over a
//! storage buffer), so the device's float arithmetic can be checked at band
//! edges and their neighbouring floats, which no rendered image hits
//! exactly.

use std::sync::Arc;

use ash::vk;

use crate::gpu::commands::CommandContext;
use crate::gpu::pipeline;
use crate::gpu::{Buffer, BufferDesc, Device, GpuError};
use crate::math::gradient::Formula;
use crate::shaders;

use super::bound_set::{BoundSet, Descriptor};
use super::gpu_types::{omega_formula, EvalPush};
use super::interface::omega_eval as oe;

const C: vk::ShaderStageFlags = vk::ShaderStageFlags::COMPUTE;

pub struct OmegaProbe {
    ctx: CommandContext,
    device: Arc<Device>,
}

impl OmegaProbe {
    pub fn new(device: &Arc<Device>) -> Result<Self, GpuError> {
        Ok(Self {
            ctx: CommandContext::new(device, "omega probe")?,
            device: device.clone(),
        })
    }

    /// ω at each (i, q, f, p), in the given formula.
    pub fn evaluate(&self, inputs: &[[f32; 4]], formula: Formula) -> Result<Vec<f32>, GpuError> {
        if inputs.is_empty() {
            return Ok(Vec::new());
        }
        let d = &self.device;
        let input = Buffer::with_data(
            d,
            bytemuck::cast_slice(inputs),
            vk::BufferUsageFlags::STORAGE_BUFFER,
            "omega inputs",
        )?;
        let output = Buffer::new(
            d,
            BufferDesc {
                usage: vk::BufferUsageFlags::STORAGE_BUFFER,
                ..BufferDesc::new_readback(inputs.len() as u64 * 4)
            },
            "omega outputs",
        )?;
        let bound = BoundSet::new(
            d,
            &[
                (oe::INPUTS, Descriptor::buffer(&input)),
                (oe::OUTPUTS, Descriptor::buffer(&output)),
            ],
            (std::mem::size_of::<EvalPush>() as u32, C),
            "omega probe",
        )?;
        // The listing's code exists in the pipeline only when asked for.
        let spec = match formula {
            Formula::PaperListing => oe::SPEC_PAPER_LISTING,
            Formula::Canonical => 0,
        };
        let pipeline = pipeline::compute_pipeline(
            d,
            &bound.layout,
            shaders::variant("omega_eval", &[]),
            spec,
            "omega probe pipeline",
        )?;
        let push = EvalPush {
            count: inputs.len() as u32,
            formula: omega_formula(formula),
        };
        self.ctx.begin()?;
        // Buffers, set and pipeline live until the wait below.
        self.ctx.dispatch(
            &pipeline,
            &bound.layout,
            &bound.sets.sets,
            bytemuck::bytes_of(&push),
            [(inputs.len() as u32).div_ceil(64), 1, 1],
        );
        self.ctx.memory_barrier(
            crate::gpu::barrier::Access::ComputeStorageWrite,
            crate::gpu::barrier::Access::HostRead,
        );
        self.ctx.submit_and_wait()?;
        Ok(bytemuck::cast_slice(output.mapped()).to_vec())
    }
}
