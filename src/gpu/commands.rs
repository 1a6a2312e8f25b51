//! Command recording and submission.

use std::sync::Arc;

use ash::vk;

use super::barrier::{Access, Barrier, Contents};
use super::error::fault;
use super::handles::{CommandPool, Fence, Pipeline, PipelineLayout};
use super::image::Image;
use super::{Buffer, BufferDesc, Device, GpuError, VkResultExt};

/// One command pool with one primary command buffer and its fence: enough
/// for a headless renderer that waits for each frame.
pub struct CommandContext {
    pub cmd: vk::CommandBuffer,
    fence: Fence,
    pool: CommandPool,
    device: Arc<Device>,
}

impl CommandContext {
    pub fn new(device: &Arc<Device>, name: &str) -> Result<Self, GpuError> {
        let info = vk::CommandPoolCreateInfo::default()
            .queue_family_index(device.queue_family)
            .flags(vk::CommandPoolCreateFlags::RESET_COMMAND_BUFFER);
        // SAFETY: valid create info of plain values.
        let pool = unsafe { CommandPool::create(device, &info, &format!("{name} pool")) }?;
        let alloc = vk::CommandBufferAllocateInfo::default()
            .command_pool(pool.raw)
            .level(vk::CommandBufferLevel::PRIMARY)
            .command_buffer_count(1);
        fault::check("vkAllocateCommandBuffers")?;
        // SAFETY: the pool is alive; the buffer is freed with the pool.
        let cmd = unsafe { device.raw.allocate_command_buffers(&alloc) }.call("vkAllocateCommandBuffers")?[0];
        device.set_name(cmd, name);
        // SAFETY: the default create info.
        let fence = unsafe { Fence::create(device, &vk::FenceCreateInfo::default(), &format!("{name} fence")) }?;
        Ok(Self {
            cmd,
            fence,
            pool,
            device: device.clone(),
        })
    }

    pub fn begin(&self) -> Result<(), GpuError> {
        let info = vk::CommandBufferBeginInfo::default().flags(vk::CommandBufferUsageFlags::ONE_TIME_SUBMIT);
        // SAFETY: the previous submission was waited for in `submit_and_wait`.
        unsafe {
            self.device
                .raw
                .reset_command_buffer(self.cmd, vk::CommandBufferResetFlags::empty())
                .call("vkResetCommandBuffer")?;
            self.device
                .raw
                .begin_command_buffer(self.cmd, &info)
                .call("vkBeginCommandBuffer")
        }
    }

    /// Ends recording, submits, and waits until the GPU is done.
    pub fn submit_and_wait(&self) -> Result<(), GpuError> {
        self.submit()?;
        self.wait()
    }

    /// Ends recording and submits, signalling the context's fence.
    pub fn submit(&self) -> Result<(), GpuError> {
        let cmds = [self.cmd];
        let submit = [vk::SubmitInfo::default().command_buffers(&cmds)];
        // SAFETY: `cmd` is recording and owned by `pool`; the fence is
        // unsignalled (reset after every wait).
        unsafe {
            self.device
                .raw
                .end_command_buffer(self.cmd)
                .call("vkEndCommandBuffer")?;
            fault::check("vkQueueSubmit")?;
            self.device
                .raw
                .queue_submit(self.device.queue, &submit, self.fence.raw)
                .call("vkQueueSubmit")
        }
    }

    /// Waits for what `submit` submitted, and resets the fence for the next.
    pub fn wait(&self) -> Result<(), GpuError> {
        // SAFETY: the fence belongs to this device and was signalled, or
        // will be, by the submission before.
        unsafe {
            self.device
                .raw
                .wait_for_fences(&[self.fence.raw], true, u64::MAX)
                .call("vkWaitForFences")?;
            self.device.raw.reset_fences(&[self.fence.raw]).call("vkResetFences")
        }
    }

    /// Makes `image` ready for `to`, keeping its contents: the barrier
    /// starts from the image's last recorded access, and is left out where
    /// that is the same read.
    pub fn transition(&self, image: &Image, to: Access) {
        self.record_barrier(image.transition_barrier(to, Contents::Keep));
    }

    /// Like [`CommandContext::transition`], for a use that writes every
    /// texel: the old contents are not kept.
    pub fn overwrite(&self, image: &Image, to: Access) {
        self.record_barrier(image.transition_barrier(to, Contents::Discard));
    }

    fn record_barrier(&self, barrier: Option<Barrier>) {
        let Some((src, dst, b)) = barrier else {
            return;
        };
        // SAFETY: `cmd` is recording outside a render pass; the barrier's
        // image is alive (the caller holds it).
        unsafe {
            self.device
                .raw
                .cmd_pipeline_barrier(self.cmd, src, dst, vk::DependencyFlags::empty(), &[], &[], &[b])
        };
    }

    /// Copies the `size` texels at `at` of `image`'s first layer to the
    /// start of `buffer`, rows tightly packed, after moving the image to
    /// `TransferRead`. A multisampled image, a region outside the image, or
    /// a buffer too small for it, is an error.
    pub fn copy_to_buffer(&self, image: &Image, at: [u32; 2], size: [u32; 2], buffer: &Buffer) -> Result<(), GpuError> {
        if image.desc.samples != vk::SampleCountFlags::TYPE_1 {
            return Err(
                GpuError::Misuse("a multisampled image cannot be copied to a buffer").for_named("image", &image.name)
            );
        }
        let [w, h] = image.desc.extent;
        if at[0].checked_add(size[0]).is_none_or(|x| x > w) || at[1].checked_add(size[1]).is_none_or(|y| y > h) {
            return Err(GpuError::OutsideImage {
                what: "a copy",
                at,
                size,
                image: image.name.clone(),
                extent: [w, h],
            });
        }
        let bytes = size[0] as u64 * size[1] as u64 * image.texel_size();
        if bytes > buffer.desc.size {
            return Err(GpuError::Overflow {
                what: "a copy",
                bytes,
                offset: 0,
                buffer: buffer.name().to_owned(),
                size: buffer.desc.size,
            }
            .for_named("image", &image.name));
        }
        self.transition(image, Access::TransferRead);
        let region = [vk::BufferImageCopy::default()
            .image_subresource(
                vk::ImageSubresourceLayers::default()
                    .aspect_mask(image.desc.aspect())
                    .layer_count(1),
            )
            .image_offset(vk::Offset3D {
                x: at[0] as i32,
                y: at[1] as i32,
                z: 0,
            })
            .image_extent(vk::Extent3D {
                width: size[0],
                height: size[1],
                depth: 1,
            })];
        // SAFETY: `cmd` is recording outside a render pass; the image was
        // just moved to TRANSFER_SRC layout; the region lies inside the
        // image and its bytes inside the buffer (both checked above).
        unsafe {
            self.device.raw.cmd_copy_image_to_buffer(
                self.cmd,
                image.raw,
                vk::ImageLayout::TRANSFER_SRC_OPTIMAL,
                buffer.raw,
                &region,
            )
        };
        Ok(())
    }

    /// A global memory barrier (buffer copies to host, uploads to shaders).
    pub fn memory_barrier(&self, from: Access, to: Access) {
        let b = [vk::MemoryBarrier::default()
            .src_access_mask(from.access())
            .dst_access_mask(to.access())];
        // SAFETY: `cmd` is recording.
        unsafe {
            self.device.raw.cmd_pipeline_barrier(
                self.cmd,
                from.stage(),
                to.stage(),
                vk::DependencyFlags::empty(),
                &b,
                &[],
                &[],
            )
        };
    }

    /// Binds a compute pipeline with its sets and push constants and
    /// dispatches `groups` workgroups: every compute pass does exactly this.
    pub fn dispatch(
        &self,
        pipeline: &Pipeline,
        layout: &PipelineLayout,
        sets: &[vk::DescriptorSet],
        push: &[u8],
        groups: [u32; 3],
    ) {
        let d = &self.device.raw;
        // SAFETY: `cmd` is recording outside a render pass; the caller's
        // pipeline, layout and sets outlive the submission.
        unsafe {
            d.cmd_bind_pipeline(self.cmd, vk::PipelineBindPoint::COMPUTE, pipeline.raw);
            d.cmd_bind_descriptor_sets(self.cmd, vk::PipelineBindPoint::COMPUTE, layout.raw, 0, sets, &[]);
            if !push.is_empty() {
                d.cmd_push_constants(self.cmd, layout.raw, vk::ShaderStageFlags::COMPUTE, 0, push);
            }
            d.cmd_dispatch(self.cmd, groups[0], groups[1], groups[2]);
        }
    }

    pub fn pool(&self) -> vk::CommandPool {
        self.pool.raw
    }

    pub fn device(&self) -> &Arc<Device> {
        &self.device
    }
}

/// Workgroups covering `extent` with 16×16 groups, rounded up: the size of
/// every image-wide compute pass (the shaders' `local_size` is 16×16).
pub fn dispatch_size(extent: [u32; 2]) -> [u32; 2] {
    [extent[0].div_ceil(16), extent[1].div_ceil(16)]
}

/// Device-local copies of `parts` (bytes, usage, name), through staging
/// buffers, made visible to every read a draw can do: vertex and index
/// fetch, indirect commands, uniform and storage reads.
pub fn upload_device_local(
    device: &Arc<Device>,
    ctx: &CommandContext,
    parts: &[(&[u8], vk::BufferUsageFlags, &str)],
) -> Result<Vec<Buffer>, GpuError> {
    let mut staging = Vec::new();
    let mut gpu = Vec::new();
    ctx.begin()?;
    for &(bytes, usage, name) in parts {
        let s = Buffer::with_data(
            device,
            bytes,
            vk::BufferUsageFlags::TRANSFER_SRC,
            &format!("{name} staging"),
        )?;
        let g = Buffer::new(
            device,
            BufferDesc::new_gpu_only(bytes.len() as u64, usage | vk::BufferUsageFlags::TRANSFER_DST),
            name,
        )?;
        let region = [vk::BufferCopy::default().size(bytes.len().max(4) as u64)];
        // SAFETY: both buffers are alive until the wait below; sizes match.
        unsafe { device.raw.cmd_copy_buffer(ctx.cmd, s.raw, g.raw, &region) };
        staging.push(s);
        gpu.push(g);
    }
    let b = [vk::MemoryBarrier::default()
        .src_access_mask(Access::TransferWrite.access())
        .dst_access_mask(
            vk::AccessFlags::VERTEX_ATTRIBUTE_READ
                | vk::AccessFlags::INDEX_READ
                | vk::AccessFlags::INDIRECT_COMMAND_READ
                | vk::AccessFlags::UNIFORM_READ
                | vk::AccessFlags::SHADER_READ,
        )];
    // SAFETY: `ctx.cmd` is recording.
    unsafe {
        device.raw.cmd_pipeline_barrier(
            ctx.cmd,
            vk::PipelineStageFlags::TRANSFER,
            vk::PipelineStageFlags::DRAW_INDIRECT
                | vk::PipelineStageFlags::VERTEX_INPUT
                | vk::PipelineStageFlags::VERTEX_SHADER
                | vk::PipelineStageFlags::FRAGMENT_SHADER,
            vk::DependencyFlags::empty(),
            &b,
            &[],
            &[],
        )
    };
    ctx.submit_and_wait()?;
    drop(staging);
    Ok(gpu)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dispatch_rounds_up() {
        assert_eq!(dispatch_size([16, 16]), [1, 1]);
        assert_eq!(dispatch_size([17, 1]), [2, 1]);
        assert_eq!(dispatch_size([1600, 1200]), [100, 75]);
    }
}
