//! The G-buffer pass: one render pass with multiple render targets; per
//! object, push constants with M_id and the gradient, then its draws. Or,
//! fed indirectly (src/render/object_feed.rs), one indirect multi-draw per
//! shading model over every object's draws, the records in a storage buffer.

use std::sync::Arc;

use ash::vk;

use crate::gpu::barrier::Access;
use crate::gpu::commands::CommandContext;
use crate::gpu::handles::{Framebuffer, Pipeline, PipelineLayout};
use crate::gpu::pipeline::{FixedState, GraphicsShaders};
use crate::gpu::render_pass::{Attachment, ClearedPass};
use crate::gpu::{Buffer, Device, GpuError};
use crate::scene::Scene;
use crate::shaders;
use crate::shading::ShadingModel;

use super::bound_set::{BoundSet, Descriptor};
use super::geometry::Geometry;
use super::gpu_types::ObjectPush;
use super::image_array::ImageArray;
use super::interface::gbuffer as gb;
use super::interface::Slot;
use super::object_feed::ObjectFeedBuffers;
use super::targets::{GBufferTargets, ID_FORMAT, PACKED_NORMAL_FORMAT};
use super::transfer_array::TransferArray;
use crate::camera::DepthConvention;

pub struct GBufferPass {
    pass: ClearedPass,
    framebuffer: Framebuffer,
    /// One pipeline per shading model the scene uses, in model order.
    pipelines: Vec<(ShadingModel, Pipeline)>,
    bound: BoundSet,
    extent: [u32; 2],
    clear_depth: f32,
    device: Arc<Device>,
}

const PUSH_STAGES: vk::ShaderStageFlags =
    vk::ShaderStageFlags::from_raw(vk::ShaderStageFlags::VERTEX.as_raw() | vk::ShaderStageFlags::FRAGMENT.as_raw());

/// What the G-buffer pass's shaders must be able to do, and nothing more.
pub struct GBufferFeatures<'a> {
    pub transfer: Option<&'a TransferArray>,
    pub curves: Option<&'a Buffer>,
    pub paper_listing: bool,
    pub depth: DepthConvention,
    /// The shading models in use, sorted and deduplicated.
    pub models: Vec<ShadingModel>,
    /// Whether vertex normals are bound (normal edges or lighting).
    pub vertex_normals: bool,
    /// The object records' storage buffer, where objects are fed
    /// indirectly; push constants otherwise.
    pub records: Option<&'a Buffer>,
    /// Projected textures, where some object has one.
    pub images: Option<&'a ImageArray>,
    /// Contour parameters per object, where some object draws contours.
    pub contours: Option<&'a Buffer>,
    /// What the slots of absent resources are bound to.
    pub placeholders: &'a Placeholders,
}

/// The objects of a frame in drawing order: grouped by shading model, so
/// that each pipeline is bound once.
pub struct DrawList<'a> {
    pub scene: &'a Scene,
    pub pushes: &'a [ObjectPush],
    pub models: &'a [ShadingModel],
    pub order: &'a [u32],
    pub visible: &'a [bool],
    /// Where set, the draws are its indirect commands (and the lists above
    /// are not walked).
    pub feed: Option<&'a ObjectFeedBuffers>,
}

/// Objects sorted by shading model, keeping scene order within a model.
pub fn draw_order(models: &[ShadingModel]) -> Vec<u32> {
    let mut order: Vec<u32> = (0..models.len() as u32).collect();
    order.sort_by_key(|&k| models[k as usize]);
    order
}

/// What a binding of the G-buffer shaders that the scene does not use is
/// bound to: the code that would read it is specialized away, but the
/// layout still has the slot.
pub struct Placeholders {
    /// One texel, one layer: stands in for the transfer and image arrays.
    pub array: TransferArray,
    /// Stands in for the curve, texture-record and contour buffers.
    pub buffer: Buffer,
}

impl Placeholders {
    pub fn new(device: &Arc<Device>, ctx: &CommandContext) -> Result<Self, GpuError> {
        Ok(Self {
            array: TransferArray::new(device, ctx, &[vec![0.0]], 1, 1)?,
            buffer: Buffer::with_data(
                device,
                &[0u8; 64],
                vk::BufferUsageFlags::STORAGE_BUFFER,
                "unused G-buffer storage placeholder",
            )?,
        })
    }
}

/// The specialization word of the pipeline that draws `model`'s objects.
fn spec_word(model: ShadingModel, features: &GBufferFeatures) -> u32 {
    let model_bits = match model {
        ShadingModel::Gradient => gb::MODEL_GRADIENT,
        ShadingModel::Phong => gb::MODEL_PHONG,
        ShadingModel::Cel => gb::MODEL_CEL,
        ShadingModel::Gooch => gb::MODEL_GOOCH,
    };
    [
        (features.transfer.is_some(), gb::SPEC_TRANSFER),
        (features.curves.is_some(), gb::SPEC_CURVES),
        (features.images.is_some(), gb::SPEC_TEXTURE),
        (features.contours.is_some(), gb::SPEC_CONTOURS),
        (features.paper_listing, gb::SPEC_PAPER_LISTING),
    ]
    .iter()
    .filter(|(on, _)| *on)
    .fold(model_bits, |word, (_, bit)| word | bit)
}

/// Every slot the G-buffer shaders declare, bound to the scene's resource
/// or its placeholder; the records only where objects are fed indirectly.
fn resources(camera: &Buffer, f: &GBufferFeatures) -> Vec<(Slot, Descriptor)> {
    let p = f.placeholders;
    let transfer = f.transfer.unwrap_or(&p.array);
    let (image, image_sampler, texture_records) = match f.images {
        Some(i) => (&i.image, &i.sampler, &i.records),
        None => (&p.array.image, &p.array.sampler, &p.buffer),
    };
    let mut r = vec![
        (gb::CAMERA, Descriptor::buffer(camera)),
        (gb::TRANSFER_ARRAY, Descriptor::sampled(&transfer.image)),
        (gb::TRANSFER_SAMPLER, Descriptor::sampler(&transfer.sampler)),
        (gb::CURVES, Descriptor::buffer(f.curves.unwrap_or(&p.buffer))),
        (gb::IMAGE_TEXTURE, Descriptor::sampled(image)),
        (gb::IMAGE_SAMPLER, Descriptor::sampler(image_sampler)),
        (gb::TEXTURE_RECORDS, Descriptor::buffer(texture_records)),
        (gb::CONTOURS, Descriptor::buffer(f.contours.unwrap_or(&p.buffer))),
    ];
    if let Some(records) = f.records {
        r.push((gb::RECORDS, Descriptor::buffer(records)));
    }
    r
}

impl GBufferPass {
    pub fn new(
        device: &Arc<Device>,
        targets: &GBufferTargets,
        camera: &Buffer,
        features: &GBufferFeatures,
    ) -> Result<Self, GpuError> {
        let pass = create_render_pass(device, targets)?;
        let framebuffer = pass.framebuffer(device, &targets.attachments(), targets.extent, "gbuffer framebuffer")?;
        let indirect = features.records.is_some();
        // Fed indirectly, the records come from their buffer, not pushes.
        let push_bytes = if indirect {
            0
        } else {
            std::mem::size_of::<ObjectPush>() as u32
        };
        let bound = BoundSet::new(
            device,
            &resources(camera, features),
            (push_bytes, PUSH_STAGES),
            "gbuffer",
        )?;
        let (vert, frag) = modules(targets, features);
        let mut pipelines = Vec::new();
        for &model in &features.models {
            let shaders = GraphicsShaders {
                vert,
                frag,
                // Positions, and normals where they are bound.
                vec3_streams: if features.vertex_normals { 2 } else { 1 },
                spec: spec_word(model, features),
            };
            let name = format!("gbuffer {} pipeline", model.name());
            let pipeline = create_pipeline(device, &pass, &bound.layout, &shaders, targets, features.depth, &name)?;
            pipelines.push((model, pipeline));
        }
        Ok(Self {
            pass,
            framebuffer,
            pipelines,
            bound,
            extent: targets.extent,
            clear_depth: match features.depth {
                DepthConvention::Reverse => 0.0,
                DepthConvention::Standard => 1.0,
            },
            device: device.clone(),
        })
    }

    pub fn has_model(&self, model: ShadingModel) -> bool {
        self.pipelines.iter().any(|(m, _)| *m == model)
    }

    /// Records the pass (Algorithm 1, lines 1–11) into `targets`, which it
    /// leaves ready for the compute passes to sample. With `label_objects`,
    /// each object's draws get a debug label with its name.
    pub fn record(
        &self,
        cmd: vk::CommandBuffer,
        targets: &GBufferTargets,
        geometry: &Geometry,
        list: &DrawList,
        label_objects: bool,
    ) -> Result<(), GpuError> {
        let d = &self.device;
        let attachments = targets.attachments();
        if let Some(i) = attachments.iter().find(|i| !self.pass.may_begin(i)) {
            return Err(GpuError::LeftIn {
                what: "G-buffer target",
                image: i.name.clone(),
                access: i.last_access(),
            });
        }
        let extent = self.extent;
        let mut clears: Vec<vk::ClearValue> = targets
            .colors()
            .iter()
            .map(|image| match image.desc.format {
                // The packed target keeps the depth's bits in w, so a
                // background texel holds the cleared depth there.
                PACKED_NORMAL_FORMAT => vk::ClearValue {
                    color: vk::ClearColorValue {
                        uint32: [0, 0, 0, self.clear_depth.to_bits()],
                    },
                },
                ID_FORMAT => vk::ClearValue {
                    color: vk::ClearColorValue { uint32: [0; 4] },
                },
                _ => vk::ClearValue {
                    color: vk::ClearColorValue { float32: [0.0; 4] },
                },
            })
            .collect();
        clears.push(vk::ClearValue {
            depth_stencil: vk::ClearDepthStencilValue {
                depth: self.clear_depth,
                stencil: 0,
            },
        });
        self.pass.begin(d, cmd, &self.framebuffer, extent, &clears);
        // SAFETY: inside the render pass begun above; every bound object
        // outlives the submission (the renderer owns them all).
        unsafe {
            d.raw.cmd_bind_descriptor_sets(
                cmd,
                vk::PipelineBindPoint::GRAPHICS,
                self.bound.layout.raw,
                0,
                &self.bound.sets.sets,
                &[],
            );
            match &geometry.normals {
                Some(n) => d
                    .raw
                    .cmd_bind_vertex_buffers(cmd, 0, &[geometry.positions.raw, n.raw], &[0, 0]),
                None => d.raw.cmd_bind_vertex_buffers(cmd, 0, &[geometry.positions.raw], &[0]),
            }
            d.raw
                .cmd_bind_index_buffer(cmd, geometry.indices.raw, 0, vk::IndexType::UINT32);
        }
        if let Some(feed) = list.feed {
            self.record_indirect(cmd, feed, label_objects);
        } else {
            self.record_pushed(cmd, list, label_objects);
        }
        self.pass.end(d, cmd, &attachments);
        Ok(())
    }

    fn pipeline(&self, model: ShadingModel) -> vk::Pipeline {
        let (_, p) = self
            .pipelines
            .iter()
            .find(|(m, _)| *m == model)
            .expect("a pipeline per model in use");
        p.raw
    }

    /// One indirect multi-draw per shading model; labelled per model.
    fn record_indirect(&self, cmd: vk::CommandBuffer, feed: &ObjectFeedBuffers, label: bool) {
        let d = &self.device;
        for r in &feed.ranges {
            if label {
                d.begin_label(cmd, r.model.name());
            }
            // SAFETY: inside the render pass; the commands buffer holds
            // `r.first + r.count` commands of the stride given (its
            // constructor wrote them), and the device has multiDrawIndirect
            // (ObjectFeed::indirect checked it).
            unsafe {
                d.raw
                    .cmd_bind_pipeline(cmd, vk::PipelineBindPoint::GRAPHICS, self.pipeline(r.model));
                d.raw.cmd_draw_indexed_indirect(
                    cmd,
                    feed.commands.raw,
                    r.first as u64 * ObjectFeedBuffers::command_stride() as u64,
                    r.count,
                    ObjectFeedBuffers::command_stride(),
                );
            }
            if label {
                d.end_label(cmd);
            }
        }
    }

    /// Per object its push constants, then its draws.
    fn record_pushed(&self, cmd: vk::CommandBuffer, list: &DrawList, label_objects: bool) {
        let d = &self.device;
        let mut bound = None;
        for &k in list.order {
            let k = k as usize;
            if !list.visible[k] {
                continue;
            }
            let (obj, push, model) = (&list.scene.objects[k], &list.pushes[k], list.models[k]);
            if bound != Some(model) {
                // SAFETY: inside the render pass begun by `record`.
                unsafe {
                    d.raw
                        .cmd_bind_pipeline(cmd, vk::PipelineBindPoint::GRAPHICS, self.pipeline(model))
                };
                bound = Some(model);
            }
            if label_objects {
                d.begin_label(cmd, &obj.name);
            }
            // SAFETY: as above; the push range matches the pipeline layout.
            unsafe {
                d.raw
                    .cmd_push_constants(cmd, self.bound.layout.raw, PUSH_STAGES, 0, bytemuck::bytes_of(push));
                for draw in &obj.draws {
                    d.raw.cmd_draw_indexed(cmd, draw.index_count, 1, draw.first_index, 0, 0);
                }
            }
            if label_objects {
                d.end_label(cmd);
            }
        }
    }
}

/// The vertex and fragment variants for the targets (their count and
/// formats) and the way objects are fed.
fn modules(targets: &GBufferTargets, features: &GBufferFeatures) -> (&'static [u8], &'static [u8]) {
    let indirect = features.records.is_some();
    let frag = shaders::variant(
        "gbuffer_frag",
        &shaders::features(&[
            ("NORMALS", targets.normal.is_some() && !targets.packed_normals()),
            (
                "PACKED_NORMALS",
                targets.packed_normals() && targets.intensity.is_some(),
            ),
            ("PACKED_INTENSITY", targets.intensity.is_none()),
            // Gooch shading or a colour ramp (src/render/renderer.rs chose
            // the target's format).
            ("COLOR", targets.color()),
            ("INDIRECT", indirect),
        ]),
    );
    let vert = shaders::variant(
        "gbuffer_vert",
        &shaders::features(&[("VERTEX_NORMALS", features.vertex_normals), ("INDIRECT", indirect)]),
    );
    (vert, frag)
}

/// Every target is cleared, then sampled by the enhancement and display
/// passes; read-back and picking copies may follow before the next frame.
fn create_render_pass(device: &Arc<Device>, targets: &GBufferTargets) -> Result<ClearedPass, GpuError> {
    let attachments: Vec<Attachment> = targets
        .attachments()
        .iter()
        .map(|image| Attachment {
            format: image.desc.format,
            samples: targets.samples,
            after: Some(Access::ComputeSampled),
        })
        .collect();
    ClearedPass::new(device, &attachments, &[Access::TransferRead], "gbuffer render pass")
}

fn create_pipeline(
    device: &Arc<Device>,
    pass: &ClearedPass,
    layout: &PipelineLayout,
    shaders: &GraphicsShaders,
    targets: &GBufferTargets,
    depth_convention: DepthConvention,
    name: &str,
) -> Result<Pipeline, GpuError> {
    FixedState {
        extent: targets.extent,
        color_attachments: targets.colors().len(),
        samples: targets.samples,
        depth_compare: match depth_convention {
            DepthConvention::Reverse => vk::CompareOp::GREATER,
            DepthConvention::Standard => vk::CompareOp::LESS,
        },
    }
    .create_pipeline(device, shaders, layout, pass.render_pass.raw, name)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn draw_order_groups_models_and_keeps_scene_order() {
        use ShadingModel::*;
        let models = [Phong, Gradient, Phong, Cel, Gradient];
        assert_eq!(draw_order(&models), vec![1, 4, 0, 2, 3]);
    }
}
