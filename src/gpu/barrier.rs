//! Barriers derived from accesses: each use of an image or buffer is named
//! once, and stage, access mask and layout follow from it.

use ash::vk;

/// One way a pass touches a resource.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Access {
    /// Contents do not matter (first use, or about to be overwritten whole).
    Nothing,
    ColorAttachmentWrite,
    DepthAttachmentWrite,
    /// Sampled or fetched by a compute shader.
    ComputeSampled,
    /// Read or written as a storage image by a compute shader.
    ComputeStorageRead,
    ComputeStorageWrite,
    FragmentSampled,
    TransferRead,
    TransferWrite,
    HostRead,
}

impl Access {
    pub fn stage(self) -> vk::PipelineStageFlags {
        match self {
            Access::Nothing => vk::PipelineStageFlags::TOP_OF_PIPE,
            Access::ColorAttachmentWrite => vk::PipelineStageFlags::COLOR_ATTACHMENT_OUTPUT,
            Access::DepthAttachmentWrite => {
                vk::PipelineStageFlags::EARLY_FRAGMENT_TESTS | vk::PipelineStageFlags::LATE_FRAGMENT_TESTS
            }
            Access::ComputeSampled | Access::ComputeStorageRead | Access::ComputeStorageWrite => {
                vk::PipelineStageFlags::COMPUTE_SHADER
            }
            Access::FragmentSampled => vk::PipelineStageFlags::FRAGMENT_SHADER,
            Access::TransferRead | Access::TransferWrite => vk::PipelineStageFlags::TRANSFER,
            Access::HostRead => vk::PipelineStageFlags::HOST,
        }
    }

    pub fn access(self) -> vk::AccessFlags {
        match self {
            Access::Nothing => vk::AccessFlags::empty(),
            Access::ColorAttachmentWrite => {
                vk::AccessFlags::COLOR_ATTACHMENT_WRITE | vk::AccessFlags::COLOR_ATTACHMENT_READ
            }
            Access::DepthAttachmentWrite => {
                vk::AccessFlags::DEPTH_STENCIL_ATTACHMENT_WRITE | vk::AccessFlags::DEPTH_STENCIL_ATTACHMENT_READ
            }
            Access::ComputeSampled | Access::FragmentSampled | Access::ComputeStorageRead => {
                vk::AccessFlags::SHADER_READ
            }
            Access::ComputeStorageWrite => vk::AccessFlags::SHADER_WRITE | vk::AccessFlags::SHADER_READ,
            Access::TransferRead => vk::AccessFlags::TRANSFER_READ,
            Access::TransferWrite => vk::AccessFlags::TRANSFER_WRITE,
            Access::HostRead => vk::AccessFlags::HOST_READ,
        }
    }

    /// Whether the access writes (a write needs its prior reads ordered too).
    pub fn writes(self) -> bool {
        matches!(
            self,
            Access::ColorAttachmentWrite
                | Access::DepthAttachmentWrite
                | Access::ComputeStorageWrite
                | Access::TransferWrite
        )
    }

    /// The image layout this access needs; `depth` selects the depth variant
    /// of read-only layouts.
    pub fn layout(self, depth: bool) -> vk::ImageLayout {
        match self {
            Access::Nothing => vk::ImageLayout::UNDEFINED,
            Access::ColorAttachmentWrite => vk::ImageLayout::COLOR_ATTACHMENT_OPTIMAL,
            Access::DepthAttachmentWrite => vk::ImageLayout::DEPTH_STENCIL_ATTACHMENT_OPTIMAL,
            Access::ComputeSampled | Access::FragmentSampled if depth => {
                vk::ImageLayout::DEPTH_STENCIL_READ_ONLY_OPTIMAL
            }
            Access::ComputeSampled | Access::FragmentSampled => vk::ImageLayout::SHADER_READ_ONLY_OPTIMAL,
            Access::ComputeStorageRead | Access::ComputeStorageWrite => vk::ImageLayout::GENERAL,
            Access::TransferRead => vk::ImageLayout::TRANSFER_SRC_OPTIMAL,
            Access::TransferWrite => vk::ImageLayout::TRANSFER_DST_OPTIMAL,
            Access::HostRead => vk::ImageLayout::GENERAL,
        }
    }
}

/// An image barrier from one access to the next; returns it together with
/// the stages to pass to `vkCmdPipelineBarrier`.
pub fn image_barrier(
    image: vk::Image,
    range: vk::ImageSubresourceRange,
    from: Access,
    to: Access,
) -> (
    vk::PipelineStageFlags,
    vk::PipelineStageFlags,
    vk::ImageMemoryBarrier<'static>,
) {
    let depth = range.aspect_mask.contains(vk::ImageAspectFlags::DEPTH);
    let barrier = vk::ImageMemoryBarrier::default()
        .image(image)
        .subresource_range(range)
        .old_layout(from.layout(depth))
        .new_layout(to.layout(depth))
        // Only writes need to be made available; a read-to-write hazard is
        // covered by the execution dependency alone.
        .src_access_mask(if from.writes() {
            from.access()
        } else {
            vk::AccessFlags::empty()
        })
        .dst_access_mask(to.access())
        .src_queue_family_index(vk::QUEUE_FAMILY_IGNORED)
        .dst_queue_family_index(vk::QUEUE_FAMILY_IGNORED);
    (from.stage(), to.stage(), barrier)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gbuffer_exit_names_the_compute_stage() {
        let range = vk::ImageSubresourceRange::default()
            .aspect_mask(vk::ImageAspectFlags::DEPTH)
            .level_count(1)
            .layer_count(1);
        let (src, dst, b) = image_barrier(
            vk::Image::null(),
            range,
            Access::DepthAttachmentWrite,
            Access::ComputeSampled,
        );
        assert!(src.contains(vk::PipelineStageFlags::LATE_FRAGMENT_TESTS));
        assert_eq!(dst, vk::PipelineStageFlags::COMPUTE_SHADER);
        assert_eq!(b.new_layout, vk::ImageLayout::DEPTH_STENCIL_READ_ONLY_OPTIMAL);
        assert!(b
            .src_access_mask
            .contains(vk::AccessFlags::DEPTH_STENCIL_ATTACHMENT_WRITE));
    }

    #[test]
    fn reads_make_nothing_available() {
        let range = vk::ImageSubresourceRange::default()
            .aspect_mask(vk::ImageAspectFlags::COLOR)
            .level_count(1)
            .layer_count(1);
        let (_, _, b) = image_barrier(vk::Image::null(), range, Access::ComputeSampled, Access::TransferRead);
        assert!(b.src_access_mask.is_empty());
        assert_eq!(b.old_layout, vk::ImageLayout::SHADER_READ_ONLY_OPTIMAL);
    }
}
