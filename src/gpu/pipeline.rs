//! Shader modules, descriptor layouts and sets, pipeline layouts, compute
//! pipelines: the pieces every pass builds from.

use std::sync::Arc;

use ash::vk;

use super::error::fault;
use super::handles::{DescriptorPool, DescriptorSetLayout, Pipeline, PipelineLayout, ShaderModule};
use super::{Device, GpuError, VkResultExt};

pub fn shader_module(device: &Arc<Device>, spirv: &[u8], name: &str) -> Result<ShaderModule, GpuError> {
    // read_spv fixes alignment and checks the magic number.
    let words = ash::util::read_spv(&mut std::io::Cursor::new(spirv)).map_err(|e| GpuError::InvalidSpirv {
        shader: name.to_owned(),
        source: e,
    })?;
    let info = vk::ShaderModuleCreateInfo::default().code(&words);
    // SAFETY: the words are a SPIR-V module that build.rs validated.
    unsafe { ShaderModule::create(device, &info, name) }
}

/// A binding of a descriptor set layout.
#[derive(Clone, Copy, Debug)]
pub struct Binding {
    pub binding: u32,
    pub ty: vk::DescriptorType,
    pub stages: vk::ShaderStageFlags,
}

impl Binding {
    pub const fn new(binding: u32, ty: vk::DescriptorType, stages: vk::ShaderStageFlags) -> Self {
        Self { binding, ty, stages }
    }
}

pub fn set_layout(device: &Arc<Device>, bindings: &[Binding], name: &str) -> Result<DescriptorSetLayout, GpuError> {
    let raw_bindings: Vec<_> = bindings
        .iter()
        .map(|b| {
            vk::DescriptorSetLayoutBinding::default()
                .binding(b.binding)
                .descriptor_type(b.ty)
                .descriptor_count(1)
                .stage_flags(b.stages)
        })
        .collect();
    let info = vk::DescriptorSetLayoutCreateInfo::default().bindings(&raw_bindings);
    // SAFETY: valid create info whose bindings outlive the call.
    unsafe { DescriptorSetLayout::create(device, &info, name) }
}

pub fn pipeline_layout(
    device: &Arc<Device>,
    set_layouts: &[vk::DescriptorSetLayout],
    push_bytes: u32,
    push_stages: vk::ShaderStageFlags,
    name: &str,
) -> Result<PipelineLayout, GpuError> {
    let ranges = [vk::PushConstantRange::default()
        .stage_flags(push_stages)
        .offset(0)
        .size(push_bytes)];
    let info = vk::PipelineLayoutCreateInfo::default()
        .set_layouts(set_layouts)
        .push_constant_ranges(if push_bytes > 0 { &ranges[..] } else { &[] });
    // SAFETY: the set layouts are alive; the ranges outlive the call.
    unsafe { PipelineLayout::create(device, &info, name) }
}

/// The specialization word of a shader (constant id 0): the bits of its
/// interface's `spec` list (src/render/interface.rs). A module without the
/// constant ignores it.
pub struct Specialization {
    word: u32,
    entry: [vk::SpecializationMapEntry; 1],
}

impl Specialization {
    pub fn new(word: u32) -> Self {
        Self {
            word,
            entry: [vk::SpecializationMapEntry {
                constant_id: 0,
                offset: 0,
                size: 4,
            }],
        }
    }

    fn info(&self) -> vk::SpecializationInfo<'_> {
        vk::SpecializationInfo::default()
            .map_entries(&self.entry)
            .data(bytemuck::bytes_of(&self.word))
    }
}

pub fn compute_pipeline(
    device: &Arc<Device>,
    layout: &PipelineLayout,
    spirv: &[u8],
    spec: u32,
    name: &str,
) -> Result<Pipeline, GpuError> {
    let module = shader_module(device, spirv, &format!("{name} shader"))?;
    let spec = Specialization::new(spec);
    let spec_info = spec.info();
    let stage = vk::PipelineShaderStageCreateInfo::default()
        .stage(vk::ShaderStageFlags::COMPUTE)
        .module(module.raw)
        .name(c"main")
        .specialization_info(&spec_info);
    let info = [vk::ComputePipelineCreateInfo::default().stage(stage).layout(layout.raw)];
    // SAFETY: module and layout are alive for the call.
    let raw = unsafe {
        device
            .raw
            .create_compute_pipelines(vk::PipelineCache::null(), &info, None)
    }
    .map_err(|(_, r)| r)
    .call("vkCreateComputePipelines")?[0];
    Ok(Pipeline::from_raw(device, raw, name))
}

/// A pool sized exactly for the sets a pass allocates, with those sets.
pub struct DescriptorSets {
    pub sets: Vec<vk::DescriptorSet>,
    _pool: DescriptorPool,
}

impl DescriptorSets {
    /// Allocates one set per layout; `bindings[k]` describes `layouts[k]`.
    pub fn new(
        device: &Arc<Device>,
        layouts: &[(&DescriptorSetLayout, &[Binding])],
        name: &str,
    ) -> Result<Self, GpuError> {
        let mut sizes: Vec<vk::DescriptorPoolSize> = Vec::new();
        for (_, bindings) in layouts {
            for b in *bindings {
                match sizes.iter_mut().find(|s| s.ty == b.ty) {
                    Some(s) => s.descriptor_count += 1,
                    None => sizes.push(vk::DescriptorPoolSize {
                        ty: b.ty,
                        descriptor_count: 1,
                    }),
                }
            }
        }
        let info = vk::DescriptorPoolCreateInfo::default()
            .max_sets(layouts.len() as u32)
            .pool_sizes(&sizes);
        // SAFETY: valid create info whose sizes outlive the call.
        let pool = unsafe { DescriptorPool::create(device, &info, &format!("{name} descriptor pool")) }?;
        let raw_layouts: Vec<_> = layouts.iter().map(|(l, _)| l.raw).collect();
        let alloc = vk::DescriptorSetAllocateInfo::default()
            .descriptor_pool(pool.raw)
            .set_layouts(&raw_layouts);
        fault::check("vkAllocateDescriptorSets")?;
        // SAFETY: the pool was sized for exactly these sets.
        let sets = unsafe { device.raw.allocate_descriptor_sets(&alloc) }.call("vkAllocateDescriptorSets")?;
        for (k, s) in sets.iter().enumerate() {
            device.set_name(*s, &format!("{name} set {k}"));
        }
        Ok(Self { sets, _pool: pool })
    }
}

/// Collects descriptor writes and submits them in one call.
#[derive(Default)]
pub struct DescriptorWrites {
    images: Vec<(vk::DescriptorSet, u32, vk::DescriptorType, vk::DescriptorImageInfo)>,
    buffers: Vec<(vk::DescriptorSet, u32, vk::DescriptorType, vk::DescriptorBufferInfo)>,
}

impl DescriptorWrites {
    pub fn image(
        mut self,
        set: vk::DescriptorSet,
        binding: u32,
        ty: vk::DescriptorType,
        view: vk::ImageView,
        layout: vk::ImageLayout,
    ) -> Self {
        let info = vk::DescriptorImageInfo::default().image_view(view).image_layout(layout);
        self.images.push((set, binding, ty, info));
        self
    }

    pub fn sampler(mut self, set: vk::DescriptorSet, binding: u32, sampler: vk::Sampler) -> Self {
        let info = vk::DescriptorImageInfo::default().sampler(sampler);
        self.images.push((set, binding, vk::DescriptorType::SAMPLER, info));
        self
    }

    pub fn buffer(mut self, set: vk::DescriptorSet, binding: u32, ty: vk::DescriptorType, buffer: vk::Buffer) -> Self {
        let info = vk::DescriptorBufferInfo::default().buffer(buffer).range(vk::WHOLE_SIZE);
        self.buffers.push((set, binding, ty, info));
        self
    }

    /// `range` bytes from the start of `buffer`: what a dynamic uniform
    /// buffer needs, whose dynamic offset is added to that window.
    pub fn buffer_range(
        mut self,
        set: vk::DescriptorSet,
        binding: u32,
        ty: vk::DescriptorType,
        buffer: vk::Buffer,
        range: u64,
    ) -> Self {
        let info = vk::DescriptorBufferInfo::default().buffer(buffer).range(range);
        self.buffers.push((set, binding, ty, info));
        self
    }

    pub fn submit(self, device: &Device) {
        let mut writes = Vec::with_capacity(self.images.len() + self.buffers.len());
        for (set, binding, ty, info) in &self.images {
            writes.push(
                vk::WriteDescriptorSet::default()
                    .dst_set(*set)
                    .dst_binding(*binding)
                    .descriptor_type(*ty)
                    .image_info(std::slice::from_ref(info)),
            );
        }
        for (set, binding, ty, info) in &self.buffers {
            writes.push(
                vk::WriteDescriptorSet::default()
                    .dst_set(*set)
                    .dst_binding(*binding)
                    .descriptor_type(*ty)
                    .buffer_info(std::slice::from_ref(info)),
            );
        }
        // SAFETY: every set, view, sampler and buffer referenced is alive and
        // not in use by a pending command buffer.
        unsafe { device.raw.update_descriptor_sets(&writes, &[]) };
    }
}

/// The shaders of a graphics pipeline and the vertex streams they read.
pub struct GraphicsShaders<'a> {
    pub vert: &'a [u8],
    pub frag: &'a [u8],
    /// Vertex streams: stream k is one tightly packed vec3 per vertex, bound
    /// at binding k and read at location k. 0 for shaders that read none.
    pub vec3_streams: u32,
    /// The specialization word of both stages.
    pub spec: u32,
}

/// The fixed-function state every graphics pipeline here shares: triangle
/// lists, one viewport and scissor covering the target, no culling (CAD
/// exports have inconsistent winding), depth test and write with one
/// compare op, opaque writes to every colour attachment, and one fragment
/// shader invocation per pixel (no sample shading).
pub struct FixedState {
    pub extent: [u32; 2],
    pub color_attachments: usize,
    pub samples: vk::SampleCountFlags,
    pub depth_compare: vk::CompareOp,
}

impl FixedState {
    /// A pipeline of subpass 0 of `render_pass`; the shader modules live
    /// only for the call.
    pub fn create_pipeline(
        &self,
        device: &Arc<Device>,
        shaders: &GraphicsShaders,
        layout: &PipelineLayout,
        render_pass: vk::RenderPass,
        name: &str,
    ) -> Result<Pipeline, GpuError> {
        let vert = shader_module(device, shaders.vert, &format!("{name} vertex shader"))?;
        let frag = shader_module(device, shaders.frag, &format!("{name} fragment shader"))?;
        let spec = Specialization::new(shaders.spec);
        let spec_info = spec.info();
        let stages = [
            vk::PipelineShaderStageCreateInfo::default()
                .stage(vk::ShaderStageFlags::VERTEX)
                .module(vert.raw)
                .name(c"main")
                .specialization_info(&spec_info),
            vk::PipelineShaderStageCreateInfo::default()
                .stage(vk::ShaderStageFlags::FRAGMENT)
                .module(frag.raw)
                .name(c"main")
                .specialization_info(&spec_info),
        ];
        let bindings: Vec<_> = (0..shaders.vec3_streams)
            .map(|k| vk::VertexInputBindingDescription {
                binding: k,
                stride: 12,
                input_rate: vk::VertexInputRate::VERTEX,
            })
            .collect();
        let attributes: Vec<_> = (0..shaders.vec3_streams)
            .map(|k| vk::VertexInputAttributeDescription {
                location: k,
                binding: k,
                format: vk::Format::R32G32B32_SFLOAT,
                offset: 0,
            })
            .collect();
        let vertex_input = vk::PipelineVertexInputStateCreateInfo::default()
            .vertex_binding_descriptions(&bindings)
            .vertex_attribute_descriptions(&attributes);
        let [w, h] = self.extent;
        let viewports = [vk::Viewport {
            x: 0.0,
            y: 0.0,
            width: w as f32,
            height: h as f32,
            min_depth: 0.0,
            max_depth: 1.0,
        }];
        let scissors = [vk::Rect2D {
            offset: vk::Offset2D::default(),
            extent: vk::Extent2D { width: w, height: h },
        }];
        let viewport = vk::PipelineViewportStateCreateInfo::default()
            .viewports(&viewports)
            .scissors(&scissors);
        let assembly =
            vk::PipelineInputAssemblyStateCreateInfo::default().topology(vk::PrimitiveTopology::TRIANGLE_LIST);
        let raster = vk::PipelineRasterizationStateCreateInfo::default()
            .polygon_mode(vk::PolygonMode::FILL)
            .cull_mode(vk::CullModeFlags::NONE)
            .front_face(vk::FrontFace::COUNTER_CLOCKWISE)
            .line_width(1.0);
        let multisample = vk::PipelineMultisampleStateCreateInfo::default().rasterization_samples(self.samples);
        let depth = vk::PipelineDepthStencilStateCreateInfo::default()
            .depth_test_enable(true)
            .depth_write_enable(true)
            .depth_compare_op(self.depth_compare);
        let blend_attachments = vec![
            vk::PipelineColorBlendAttachmentState::default()
                .blend_enable(false)
                .color_write_mask(vk::ColorComponentFlags::RGBA);
            self.color_attachments
        ];
        let blend = vk::PipelineColorBlendStateCreateInfo::default().attachments(&blend_attachments);
        let info = [vk::GraphicsPipelineCreateInfo::default()
            .stages(&stages)
            .vertex_input_state(&vertex_input)
            .input_assembly_state(&assembly)
            .viewport_state(&viewport)
            .rasterization_state(&raster)
            .multisample_state(&multisample)
            .depth_stencil_state(&depth)
            .color_blend_state(&blend)
            .layout(layout.raw)
            .render_pass(render_pass)
            .subpass(0)];
        // SAFETY: every referenced state lives until the call returns.
        let raw = unsafe {
            device
                .raw
                .create_graphics_pipelines(vk::PipelineCache::null(), &info, None)
        }
        .map_err(|(_, r)| r)
        .call("vkCreateGraphicsPipelines")?[0];
        Ok(Pipeline::from_raw(device, raw, name))
    }
}
