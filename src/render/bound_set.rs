//! A pass's descriptor set and pipeline layout, built from the slots of
//! its interface (src/render/interface.rs) and the resources bound to
//! them: the binding numbers, descriptor types and stages come from the
//! table that the shaders' headers are generated from, so the layout, the
//! writes and the GLSL cannot disagree.

use std::sync::Arc;

use ash::vk;

use crate::gpu::handles::Sampler;
use crate::gpu::handles::{DescriptorSetLayout, PipelineLayout};
use crate::gpu::pipeline::{self, Binding, DescriptorSets, DescriptorWrites};
use crate::gpu::{Buffer, Device, GpuError, Image};

use super::interface::{Resource, Slot, Stages};

/// What one slot is bound to.
#[derive(Clone, Copy)]
pub enum Descriptor {
    Buffer(vk::Buffer),
    /// A view in the layout the pass leaves it in while the set is used.
    Image(vk::ImageView, vk::ImageLayout),
    Sampler(vk::Sampler),
}

impl Descriptor {
    pub fn buffer(b: &Buffer) -> Self {
        Self::Buffer(b.raw)
    }

    /// An image the pass samples.
    pub fn sampled(i: &Image) -> Self {
        Self::Image(i.view, sampled_layout(i))
    }

    /// An image the pass loads from or stores to.
    pub fn storage(i: &Image) -> Self {
        Self::Image(i.view, vk::ImageLayout::GENERAL)
    }

    pub fn sampler(s: &Sampler) -> Self {
        Self::Sampler(s.raw)
    }
}

/// Depth targets are sampled in their read-only depth layout.
fn sampled_layout(i: &Image) -> vk::ImageLayout {
    if i.desc.aspect().contains(vk::ImageAspectFlags::DEPTH) {
        vk::ImageLayout::DEPTH_STENCIL_READ_ONLY_OPTIMAL
    } else {
        vk::ImageLayout::SHADER_READ_ONLY_OPTIMAL
    }
}

pub fn descriptor_type(r: Resource) -> vk::DescriptorType {
    match r {
        Resource::UniformBuffer => vk::DescriptorType::UNIFORM_BUFFER,
        Resource::StorageBuffer => vk::DescriptorType::STORAGE_BUFFER,
        Resource::SampledImage => vk::DescriptorType::SAMPLED_IMAGE,
        Resource::Sampler => vk::DescriptorType::SAMPLER,
        Resource::StorageImage => vk::DescriptorType::STORAGE_IMAGE,
    }
}

pub fn stage_flags(s: Stages) -> vk::ShaderStageFlags {
    match s {
        Stages::Vertex => vk::ShaderStageFlags::VERTEX,
        Stages::Fragment => vk::ShaderStageFlags::FRAGMENT,
        Stages::Graphics => vk::ShaderStageFlags::VERTEX | vk::ShaderStageFlags::FRAGMENT,
        Stages::Compute => vk::ShaderStageFlags::COMPUTE,
    }
}

/// One descriptor set (set 0) with its layout and the pipeline layout over
/// it.
pub struct BoundSet {
    pub layout: PipelineLayout,
    pub sets: DescriptorSets,
    _set_layout: DescriptorSetLayout,
}

impl BoundSet {
    /// Binds each slot in `resources` (the slots a variant declares, each
    /// once) and writes the set; `push` is the push-constant block's size
    /// and stages (0 bytes for none).
    pub fn new(
        device: &Arc<Device>,
        resources: &[(Slot, Descriptor)],
        push: (u32, vk::ShaderStageFlags),
        name: &str,
    ) -> Result<Self, GpuError> {
        for (k, (a, _)) in resources.iter().enumerate() {
            if resources[..k].iter().any(|(b, _)| b.binding == a.binding) {
                return Err(GpuError::Misuse("a descriptor set was given one binding twice"));
            }
        }
        let bindings: Vec<Binding> = resources
            .iter()
            .map(|(s, _)| Binding::new(s.binding, descriptor_type(s.resource), stage_flags(s.stages)))
            .collect();
        let set_layout = pipeline::set_layout(device, &bindings, &format!("{name} set layout"))?;
        let layout = pipeline::pipeline_layout(
            device,
            &[set_layout.raw],
            push.0,
            push.1,
            &format!("{name} pipeline layout"),
        )?;
        let sets = DescriptorSets::new(device, &[(&set_layout, &bindings)], name)?;
        let set = sets.sets[0];
        let mut writes = DescriptorWrites::default();
        for (slot, d) in resources {
            let ty = descriptor_type(slot.resource);
            writes = match (*d, slot.resource) {
                (Descriptor::Buffer(b), Resource::UniformBuffer | Resource::StorageBuffer) => {
                    writes.buffer(set, slot.binding, ty, b)
                }
                (Descriptor::Image(view, layout), Resource::SampledImage | Resource::StorageImage) => {
                    writes.image(set, slot.binding, ty, view, layout)
                }
                (Descriptor::Sampler(s), Resource::Sampler) => writes.sampler(set, slot.binding, s),
                _ => return Err(GpuError::Misuse("a descriptor of another kind than its slot holds")),
            };
        }
        writes.submit(device);
        Ok(Self {
            layout,
            sets,
            _set_layout: set_layout,
        })
    }
}
