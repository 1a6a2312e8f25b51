//! Render passes of one subpass whose attachments are all cleared at the
//! start: the G-buffer's and the overhead benchmark's. Each attachment
//! names the access that follows the pass, and the final layouts and both
//! external dependencies are derived from those accesses the way
//! [`super::barrier`] derives barriers, so no layout or stage is written by
//! hand. Ending the pass moves each attachment image's remembered access on
//! to its final one.

use std::sync::Arc;

use ash::vk;

use super::barrier::Access;
use super::handles::{Framebuffer, RenderPass};
use super::image::format_aspect;
use super::{Device, GpuError, Image};

/// One attachment: cleared when the pass begins.
#[derive(Clone, Copy, Debug)]
pub struct Attachment {
    pub format: vk::Format,
    pub samples: vk::SampleCountFlags,
    /// The use of the contents after the pass, which gives the final
    /// layout and the exit dependency; `None`: the contents are not kept.
    pub after: Option<Access>,
}

impl Attachment {
    fn depth(&self) -> bool {
        format_aspect(self.format).contains(vk::ImageAspectFlags::DEPTH)
    }

    /// How the subpass writes it.
    fn access(&self) -> Access {
        if self.depth() {
            Access::DepthAttachmentWrite
        } else {
            Access::ColorAttachmentWrite
        }
    }

    /// Where the pass leaves it.
    fn final_access(&self) -> Access {
        self.after.unwrap_or(self.access())
    }
}

/// The parts of `vkCreateRenderPass` that follow from the attachments.
#[derive(Debug)]
pub struct PassDescription {
    pub attachments: Vec<vk::AttachmentDescription>,
    pub dependencies: Vec<vk::SubpassDependency>,
    /// Each attachment's access once the pass has ended.
    pub finals: Vec<Access>,
    /// The accesses an attachment may be in when the pass begins.
    pub entry: Vec<Access>,
}

/// Derives attachment descriptions and dependencies. `before` lists the
/// accesses other than the pass's own final ones that may precede the pass
/// on an attachment (e.g. read-back copies of the previous frame): the
/// entry dependency waits for them and for the final ones.
pub fn describe(attachments: &[Attachment], before: &[Access]) -> PassDescription {
    let descriptions = attachments
        .iter()
        .map(|a| {
            let store = if a.after.is_some() {
                vk::AttachmentStoreOp::STORE
            } else {
                vk::AttachmentStoreOp::DONT_CARE
            };
            vk::AttachmentDescription::default()
                .format(a.format)
                .samples(a.samples)
                .load_op(vk::AttachmentLoadOp::CLEAR)
                .store_op(store)
                .stencil_load_op(vk::AttachmentLoadOp::DONT_CARE)
                .stencil_store_op(vk::AttachmentStoreOp::DONT_CARE)
                // Cleared: the previous contents are not kept.
                .initial_layout(vk::ImageLayout::UNDEFINED)
                .final_layout(a.final_access().layout(a.depth()))
        })
        .collect();
    let finals: Vec<Access> = attachments.iter().map(Attachment::final_access).collect();
    let mut entry: Vec<Access> = Vec::new();
    for &a in before.iter().chain(&finals) {
        if !entry.contains(&a) {
            entry.push(a);
        }
    }
    let own_stages = stages(attachments.iter().map(Attachment::access));
    let own_access = attachments
        .iter()
        .fold(vk::AccessFlags::empty(), |m, a| m | a.access().access());
    let mut dependencies = vec![vk::SubpassDependency::default()
        .src_subpass(vk::SUBPASS_EXTERNAL)
        .dst_subpass(0)
        .src_stage_mask(stages(entry.iter().copied()))
        .src_access_mask(written(entry.iter().copied()))
        .dst_stage_mask(own_stages)
        .dst_access_mask(own_access)];
    // An attachment left in its own layout needs no exit dependency: its
    // next use is the next frame's clear, ordered by the entry dependency.
    let next: Vec<Access> = attachments
        .iter()
        .filter_map(|a| a.after.filter(|&n| n != a.access()))
        .collect();
    if !next.is_empty() {
        dependencies.push(
            vk::SubpassDependency::default()
                .src_subpass(0)
                .dst_subpass(vk::SUBPASS_EXTERNAL)
                .src_stage_mask(own_stages)
                .src_access_mask(written(attachments.iter().map(Attachment::access)))
                .dst_stage_mask(stages(next.iter().copied()))
                .dst_access_mask(next.iter().fold(vk::AccessFlags::empty(), |m, a| m | a.access())),
        );
    }
    PassDescription {
        attachments: descriptions,
        dependencies,
        finals,
        entry,
    }
}

/// Whether a pass whose entry dependency waits for `entry` may begin on an
/// attachment last used for `last`.
fn covers(entry: &[Access], last: Access) -> bool {
    last == Access::Nothing || entry.contains(&last)
}

fn stages(accesses: impl Iterator<Item = Access>) -> vk::PipelineStageFlags {
    accesses.fold(vk::PipelineStageFlags::empty(), |m, a| m | a.stage())
}

/// The access masks to make available: those of writes only, as in
/// [`super::barrier::image_barrier`].
fn written(accesses: impl Iterator<Item = Access>) -> vk::AccessFlags {
    accesses
        .filter(|a| a.writes())
        .fold(vk::AccessFlags::empty(), |m, a| m | a.access())
}

/// A render pass built from [`Attachment`]s, with what it needs to keep the
/// attachment images' remembered accesses right.
pub struct ClearedPass {
    pub render_pass: RenderPass,
    finals: Vec<Access>,
    entry: Vec<Access>,
}

impl ClearedPass {
    /// Colour attachments come first, in order, and a depth attachment, if
    /// any, last.
    pub fn new(
        device: &Arc<Device>,
        attachments: &[Attachment],
        before: &[Access],
        name: &str,
    ) -> Result<Self, GpuError> {
        let l = describe(attachments, before);
        let color_refs: Vec<vk::AttachmentReference> = (0..attachments.len())
            .filter(|&k| !attachments[k].depth())
            .map(|k| vk::AttachmentReference {
                attachment: k as u32,
                layout: Access::ColorAttachmentWrite.layout(false),
            })
            .collect();
        let depth_ref = attachments
            .iter()
            .position(Attachment::depth)
            .map(|k| vk::AttachmentReference {
                attachment: k as u32,
                layout: Access::DepthAttachmentWrite.layout(true),
            });
        let mut subpass = vk::SubpassDescription::default()
            .pipeline_bind_point(vk::PipelineBindPoint::GRAPHICS)
            .color_attachments(&color_refs);
        if let Some(d) = &depth_ref {
            subpass = subpass.depth_stencil_attachment(d);
        }
        let subpasses = [subpass];
        let info = vk::RenderPassCreateInfo::default()
            .attachments(&l.attachments)
            .subpasses(&subpasses)
            .dependencies(&l.dependencies);
        // SAFETY: valid create info whose arrays outlive the call.
        let render_pass = unsafe { RenderPass::create(device, &info, name) }?;
        Ok(Self {
            render_pass,
            finals: l.finals,
            entry: l.entry,
        })
    }

    /// A framebuffer of `images`, in attachment order.
    pub fn framebuffer(
        &self,
        device: &Arc<Device>,
        images: &[&Image],
        extent: [u32; 2],
        name: &str,
    ) -> Result<Framebuffer, GpuError> {
        let views: Vec<vk::ImageView> = images.iter().map(|i| i.view).collect();
        let info = vk::FramebufferCreateInfo::default()
            .render_pass(self.render_pass.raw)
            .attachments(&views)
            .width(extent[0])
            .height(extent[1])
            .layers(1);
        // SAFETY: the views and the render pass are alive and compatible.
        unsafe { Framebuffer::create(device, &info, name) }
    }

    /// Begins the pass on `framebuffer` over all of `extent`, with one
    /// clear value per attachment, in attachment order. `cmd` must be
    /// recording, outside a render pass.
    pub fn begin(
        &self,
        device: &Device,
        cmd: vk::CommandBuffer,
        framebuffer: &Framebuffer,
        extent: [u32; 2],
        clears: &[vk::ClearValue],
    ) {
        debug_assert_eq!(clears.len(), self.finals.len(), "one clear value per attachment");
        let begin = vk::RenderPassBeginInfo::default()
            .render_pass(self.render_pass.raw)
            .framebuffer(framebuffer.raw)
            .render_area(vk::Rect2D {
                offset: vk::Offset2D::default(),
                extent: vk::Extent2D {
                    width: extent[0],
                    height: extent[1],
                },
            })
            .clear_values(clears);
        // SAFETY: `cmd` is recording outside a render pass (the caller's
        // promise); the framebuffer was made for this pass.
        unsafe {
            device
                .raw
                .cmd_begin_render_pass(cmd, &begin, vk::SubpassContents::INLINE)
        };
    }

    /// Ends the pass begun by [`ClearedPass::begin`] and records that it
    /// left `images` (in attachment order) in their final accesses.
    pub fn end(&self, device: &Device, cmd: vk::CommandBuffer, images: &[&Image]) {
        // SAFETY: `cmd` is inside this pass, begun by `begin`.
        unsafe { device.raw.cmd_end_render_pass(cmd) };
        self.ended(images);
    }

    /// Whether the entry dependency covers `image`'s last access: only then
    /// may the pass begin on it.
    pub fn may_begin(&self, image: &Image) -> bool {
        covers(&self.entry, image.last_access())
    }

    /// Records that the pass, just ended, left `images` (in attachment
    /// order) in their final accesses.
    pub fn ended(&self, images: &[&Image]) {
        debug_assert_eq!(images.len(), self.finals.len(), "one image per attachment");
        for (image, &a) in images.iter().zip(&self.finals) {
            image.set_last_access(a);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const ONE: vk::SampleCountFlags = vk::SampleCountFlags::TYPE_1;

    fn gbuffer_like() -> PassDescription {
        let read = Some(Access::ComputeSampled);
        let a = |format| Attachment {
            format,
            samples: ONE,
            after: read,
        };
        describe(
            &[
                a(vk::Format::R16_SFLOAT),
                a(vk::Format::R32_UINT),
                a(vk::Format::D32_SFLOAT),
            ],
            &[Access::TransferRead],
        )
    }

    #[test]
    fn final_layouts_follow_the_next_access() {
        let l = gbuffer_like();
        let finals: Vec<_> = l.attachments.iter().map(|a| a.final_layout).collect();
        assert_eq!(
            finals,
            [
                vk::ImageLayout::SHADER_READ_ONLY_OPTIMAL,
                vk::ImageLayout::SHADER_READ_ONLY_OPTIMAL,
                vk::ImageLayout::DEPTH_STENCIL_READ_ONLY_OPTIMAL
            ]
        );
        assert!(l
            .attachments
            .iter()
            .all(|a| a.store_op == vk::AttachmentStoreOp::STORE && a.initial_layout == vk::ImageLayout::UNDEFINED));
        assert_eq!(l.finals, [Access::ComputeSampled; 3]);
        // After the previous frame, a read-back copy, or nothing at all.
        for last in [Access::ComputeSampled, Access::TransferRead, Access::Nothing] {
            assert!(covers(&l.entry, last), "{last:?}");
        }
        assert!(!covers(&l.entry, Access::ComputeStorageWrite));
    }

    #[test]
    fn dependencies_wait_for_readers_and_feed_the_next_pass() {
        let l = gbuffer_like();
        let [entry, exit] = [l.dependencies[0], l.dependencies[1]];
        assert_eq!(entry.src_subpass, vk::SUBPASS_EXTERNAL);
        assert_eq!(
            entry.src_stage_mask,
            vk::PipelineStageFlags::COMPUTE_SHADER | vk::PipelineStageFlags::TRANSFER
        );
        assert!(entry.src_access_mask.is_empty(), "reads make nothing available");
        assert!(entry
            .dst_stage_mask
            .contains(vk::PipelineStageFlags::COLOR_ATTACHMENT_OUTPUT | vk::PipelineStageFlags::EARLY_FRAGMENT_TESTS));
        assert_eq!(exit.dst_subpass, vk::SUBPASS_EXTERNAL);
        assert!(exit
            .src_access_mask
            .contains(vk::AccessFlags::COLOR_ATTACHMENT_WRITE | vk::AccessFlags::DEPTH_STENCIL_ATTACHMENT_WRITE));
        assert_eq!(exit.dst_stage_mask, vk::PipelineStageFlags::COMPUTE_SHADER);
        assert_eq!(exit.dst_access_mask, vk::AccessFlags::SHADER_READ);
    }

    #[test]
    fn a_discarded_depth_stays_in_its_layout() {
        let l = describe(
            &[
                Attachment {
                    format: vk::Format::R8G8B8A8_UNORM,
                    samples: ONE,
                    after: Some(Access::TransferRead),
                },
                Attachment {
                    format: vk::Format::D32_SFLOAT,
                    samples: ONE,
                    after: None,
                },
            ],
            &[],
        );
        let depth = l.attachments[1];
        assert_eq!(depth.store_op, vk::AttachmentStoreOp::DONT_CARE);
        assert_eq!(depth.final_layout, vk::ImageLayout::DEPTH_STENCIL_ATTACHMENT_OPTIMAL);
        assert_eq!(l.finals, [Access::TransferRead, Access::DepthAttachmentWrite]);
        // The next clear waits for the copy and for the depth writes.
        let entry = l.dependencies[0];
        assert!(entry
            .src_stage_mask
            .contains(vk::PipelineStageFlags::TRANSFER | vk::PipelineStageFlags::LATE_FRAGMENT_TESTS));
        assert!(entry
            .src_access_mask
            .contains(vk::AccessFlags::DEPTH_STENCIL_ATTACHMENT_WRITE));
        // Only the colour has a next use outside the pass.
        let exit = l.dependencies[1];
        assert_eq!(exit.dst_stage_mask, vk::PipelineStageFlags::TRANSFER);
        assert_eq!(exit.dst_access_mask, vk::AccessFlags::TRANSFER_READ);
    }
}
