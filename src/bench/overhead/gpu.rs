//! The benchmark's GPU side at one resolution: targets, the render pass and
//! the pipelines of every way, built from the G-buffer pass's builders, and
//! the recording of one frame.

use std::sync::Arc;
use std::time::Instant;

use ash::vk;

use crate::render::frame_trace;

use super::workload::{INDEXED_INDIRECT_BYTES, INDIRECT_BYTES};
use super::{Config, Strategy, Workload, RECORD_BYTES, STAGES, STORAGE_BINDINGS, UNIFORM_BINDINGS};
use crate::gpu::barrier::Access;
use crate::gpu::commands::CommandContext;
use crate::gpu::handles::{DescriptorSetLayout, Framebuffer, Pipeline, PipelineLayout};
use crate::gpu::pipeline::{self, FixedState, GraphicsShaders};
use crate::gpu::render_pass::{Attachment, ClearedPass};
use crate::gpu::timestamps::PassTimer;
use crate::gpu::{Buffer, BufferDesc, Device, GpuError, Image, ImageDesc};
use crate::shaders;

const COLOR_FORMAT: vk::Format = vk::Format::R8G8B8A8_UNORM;
const DEPTH_FORMAT: vk::Format = vk::Format::D32_SFLOAT;

/// One frame's measurements.
#[derive(Clone, Debug)]
pub struct Sample {
    pub record_ms: f64,
    pub submit_ms: f64,
    pub gpu_ms: Option<f64>,
    /// RGBA8: intensity, then the object id's three low bytes.
    pub image: Option<Vec<u8>>,
}

/// What one pipeline layout serves: the way's pipeline and its floor's.
struct Variant {
    layout: PipelineLayout,
    pipeline: Pipeline,
    floor: Pipeline,
}

/// The render pass, targets and pipelines at one resolution.
pub struct OverheadBench {
    pub extent: [u32; 2],
    /// Bytes between records in the uniform buffer: 112 rounded up to
    /// minUniformBufferOffsetAlignment.
    pub uniform_stride: u64,
    /// For uploads.
    pub(super) ctx: CommandContext,
    /// One per configuration, so that the reset at the start of a frame
    /// frees that configuration's previous frame, not another one's.
    frame_contexts: Vec<(Config, CommandContext)>,
    timer: PassTimer,
    /// push, ubo, ssbo (indirect draws use the ssbo one), as
    /// [`Strategy::layout`] indexes them.
    variants: Vec<Variant>,
    /// Uniform, storage.
    pub(super) set_layouts: [DescriptorSetLayout; 2],
    framebuffer: Framebuffer,
    pass: ClearedPass,
    color: Image,
    depth: Image,
    readback: Buffer,
    max_indirect: u32,
    pub(super) device: Arc<Device>,
}

impl OverheadBench {
    pub fn new(device: &Arc<Device>, extent: [u32; 2]) -> Result<Self, GpuError> {
        let color = Image::new(
            device,
            ImageDesc::new_2d(
                COLOR_FORMAT,
                extent,
                vk::ImageUsageFlags::COLOR_ATTACHMENT | vk::ImageUsageFlags::TRANSFER_SRC,
            ),
            "overhead colour",
        )?;
        let depth = Image::new(
            device,
            ImageDesc::new_2d(DEPTH_FORMAT, extent, vk::ImageUsageFlags::DEPTH_STENCIL_ATTACHMENT),
            "overhead depth",
        )?;
        let pass = create_render_pass(device)?;
        let framebuffer = pass.framebuffer(device, &[&color, &depth], extent, "overhead framebuffer")?;
        let set_layouts = [
            pipeline::set_layout(device, &UNIFORM_BINDINGS, "overhead uniform set layout")?,
            pipeline::set_layout(device, &STORAGE_BINDINGS, "overhead storage set layout")?,
        ];
        let layouts = [
            pipeline::pipeline_layout(device, &[], RECORD_BYTES as u32, STAGES, "overhead push layout")?,
            pipeline::pipeline_layout(device, &[set_layouts[0].raw], 0, STAGES, "overhead uniform layout")?,
            pipeline::pipeline_layout(device, &[set_layouts[1].raw], 0, STAGES, "overhead storage layout")?,
        ];
        // The G-buffer pass's state, so that per-pixel cost is comparable.
        let fixed = FixedState {
            extent,
            color_attachments: 1,
            samples: vk::SampleCountFlags::TYPE_1,
            depth_compare: vk::CompareOp::LESS,
        };
        let create = |layout: &PipelineLayout, shaders: GraphicsShaders, name: String| {
            fixed.create_pipeline(device, &shaders, layout, pass.render_pass.raw, &name)
        };
        let defines: [&[&str]; 3] = [&[], &["UBO"], &["SSBO"]];
        let names = ["push", "ubo", "ssbo"];
        let mut variants = Vec::new();
        for ((layout, defines), name) in layouts.into_iter().zip(defines).zip(names) {
            let way = GraphicsShaders {
                vert: shaders::variant("overhead_vert", defines),
                frag: shaders::variant("overhead_frag", defines),
                vec3_streams: 1,
                spec: 0,
            };
            let floor = GraphicsShaders {
                vert: shaders::variant("overhead_floor_vert", &[]),
                frag: shaders::variant("overhead_floor_frag", &[]),
                vec3_streams: 0,
                spec: 0,
            };
            variants.push(Variant {
                pipeline: create(&layout, way, format!("overhead {name} pipeline"))?,
                floor: create(&layout, floor, format!("overhead {name} floor pipeline"))?,
                layout,
            });
        }
        let align = device.properties.limits.min_uniform_buffer_offset_alignment.max(1);
        let readback = Buffer::new(
            device,
            BufferDesc::new_readback(color.byte_size()),
            "overhead colour readback",
        )?;
        Ok(Self {
            extent,
            uniform_stride: RECORD_BYTES.div_ceil(align) * align,
            ctx: CommandContext::new(device, "overhead upload commands")?,
            frame_contexts: Vec::new(),
            timer: PassTimer::new(device, 1, false)?,
            variants,
            set_layouts,
            framebuffer,
            pass,
            color,
            depth,
            readback,
            max_indirect: device.properties.limits.max_draw_indirect_count.max(1),
            device: device.clone(),
        })
    }

    /// Records, submits and waits for one frame of `config`. With
    /// `readback` the colour target is copied to the host too; the copy is
    /// recorded inside the timed span, so use it for checks, not for
    /// measured frames.
    pub fn frame(&mut self, work: &Workload, config: Config, readback: bool) -> Result<Sample, GpuError> {
        let k = match self.frame_contexts.iter().position(|(c, _)| *c == config) {
            Some(k) => k,
            None => {
                let ctx = CommandContext::new(&self.device, &format!("overhead {} commands", config.name()))?;
                self.frame_contexts.push((config, ctx));
                self.frame_contexts.len() - 1
            }
        };
        let frame = frame_trace::next_frame();
        let _span = crate::trace::span_with(|| (config.name().into(), Some(serde_json::json!({ "frame": frame }))));
        let t0 = Instant::now();
        let record_span = frame_trace::span("record", frame);
        let ctx = &self.frame_contexts[k].1;
        let cmd = ctx.cmd;
        ctx.begin()?;
        self.timer.reset(cmd);
        let clears = [
            vk::ClearValue {
                color: vk::ClearColorValue { float32: [0.0; 4] },
            },
            vk::ClearValue {
                depth_stencil: vk::ClearDepthStencilValue { depth: 1.0, stencil: 0 },
            },
        ];
        self.pass
            .begin(&self.device, cmd, &self.framebuffer, self.extent, &clears);
        self.timer.begin(cmd, "draws");
        self.record_draws(cmd, work, config);
        self.timer.end(cmd);
        self.pass.end(&self.device, cmd, &[&self.color, &self.depth]);
        if readback {
            // The pass left the colour ready for the copy: no barrier.
            ctx.copy_to_buffer(&self.color, [0, 0], self.extent, &self.readback)?;
            ctx.memory_barrier(Access::TransferWrite, Access::HostRead);
        }
        let record_ms = t0.elapsed().as_secs_f64() * 1e3;
        drop(record_span);
        let t1 = Instant::now();
        let submitted_ns = frame_trace::submit_and_wait(ctx, frame)?;
        let submit_ms = t1.elapsed().as_secs_f64() * 1e3;
        if let Some(at) = submitted_ns {
            frame_trace::gpu_spans(&self.device, &self.timer, frame, at)?;
        }
        let gpu_ms = self.timer.read()?.first().and_then(|(_, ms)| *ms);
        Ok(Sample {
            record_ms,
            submit_ms,
            gpu_ms,
            image: readback.then(|| self.readback.mapped().to_vec()),
        })
    }

    /// The measured loop. Everything bound lives as long as `self` or
    /// `work`, and `frame` waits for the submission before either can go.
    fn record_draws(&self, cmd: vk::CommandBuffer, work: &Workload, config: Config) {
        let d = &self.device.raw;
        let variant = &self.variants[config.strategy.layout()];
        let layout = variant.layout.raw;
        let pipeline = if config.floor {
            &variant.floor
        } else {
            &variant.pipeline
        };
        let graphics = vk::PipelineBindPoint::GRAPHICS;
        // SAFETY: `cmd` is recording inside a render pass compatible with the pipeline.
        unsafe { d.cmd_bind_pipeline(cmd, graphics, pipeline.raw) };
        if !config.floor {
            // SAFETY: as above; the pipeline reads binding 0 with a 12-byte stride.
            unsafe { d.cmd_bind_vertex_buffers(cmd, 0, &[work.positions.raw], &[0]) };
            // SAFETY: as above; the indices are u32.
            unsafe { d.cmd_bind_index_buffer(cmd, work.indices.raw, 0, vk::IndexType::UINT32) };
        }
        let draw = |draw: &[u32; 2], first_instance: u32| {
            if config.floor {
                // SAFETY: the floor pipeline has no vertex input.
                unsafe { d.cmd_draw(cmd, 3, 1, 0, first_instance) };
            } else {
                // SAFETY: the range lies inside the bound index buffer.
                unsafe { d.cmd_draw_indexed(cmd, draw[1], 1, draw[0], 0, first_instance) };
            }
        };
        match config.strategy {
            Strategy::Push => {
                for (dr, rec) in work.draws.iter().zip(&work.records) {
                    // SAFETY: the range matches the layout's push constant range.
                    unsafe { d.cmd_push_constants(cmd, layout, STAGES, 0, bytemuck::bytes_of(rec)) };
                    draw(dr, 0);
                }
            }
            Strategy::Uniform => {
                let set = [work.sets.sets[0]];
                for (i, dr) in work.draws.iter().enumerate() {
                    let offset = [(i as u64 * self.uniform_stride) as u32];
                    // SAFETY: the offset is a multiple of
                    // minUniformBufferOffsetAlignment, and offset + 112
                    // lies inside the buffer.
                    unsafe { d.cmd_bind_descriptor_sets(cmd, graphics, layout, 0, &set, &offset) };
                    draw(dr, 0);
                }
            }
            Strategy::Storage => {
                // SAFETY: the set matches the layout and has no dynamic offsets.
                unsafe { d.cmd_bind_descriptor_sets(cmd, graphics, layout, 0, &[work.sets.sets[1]], &[]) };
                for (i, dr) in work.draws.iter().enumerate() {
                    draw(dr, i as u32);
                }
            }
            Strategy::Indirect => {
                // SAFETY: as for Storage.
                unsafe { d.cmd_bind_descriptor_sets(cmd, graphics, layout, 0, &[work.sets.sets[1]], &[]) };
                let (buffer, stride) = if config.floor {
                    (work.floor_indirect.raw, INDIRECT_BYTES)
                } else {
                    (work.indirect.raw, INDEXED_INDIRECT_BYTES)
                };
                let mut first = 0u32;
                while first < work.objects {
                    let count = (work.objects - first).min(self.max_indirect);
                    let offset = first as u64 * stride as u64;
                    if config.floor {
                        // SAFETY: multiDrawIndirect and drawIndirectFirstInstance
                        // are enabled (configs() leaves indirect out otherwise);
                        // `count` commands lie inside the buffer.
                        unsafe { d.cmd_draw_indirect(cmd, buffer, offset, count, stride) };
                    } else {
                        // SAFETY: as above.
                        unsafe { d.cmd_draw_indexed_indirect(cmd, buffer, offset, count, stride) };
                    }
                    first += count;
                }
            }
        }
    }
}

impl Drop for OverheadBench {
    fn drop(&mut self) {
        // A frame that failed half-way may not have been waited for.
        let _ = self.device.wait_idle();
    }
}

/// The colour is kept for the read-back copy; depth is only tested.
fn create_render_pass(device: &Arc<Device>) -> Result<ClearedPass, GpuError> {
    let one = vk::SampleCountFlags::TYPE_1;
    let attachments = [
        Attachment {
            format: COLOR_FORMAT,
            samples: one,
            after: Some(Access::TransferRead),
        },
        Attachment {
            format: DEPTH_FORMAT,
            samples: one,
            after: None,
        },
    ];
    ClearedPass::new(device, &attachments, &[], "overhead render pass")
}
