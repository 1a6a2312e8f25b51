//! Putting a frame on the window: the renderer's output image is blitted
//! into the image area of an acquired swapchain image, the panel is drawn
//! over the rest in one render pass, and the image is presented.
//!
//! The renderer has one set of targets and waits for its own frames, so
//! its output image is the one thing shared with the frames in flight. A
//! new frame of the renderer writes it after a barrier from the blit (same
//! queue), and an edit that replaces it leaves the old one to the device's
//! deletion queue, which the presenter drains as its fences signal
//! (src/gpu/lifetime.rs): edits never wait for the frames in flight.

use std::sync::Arc;

use anyhow::{Context, Result};
use ash::vk;

use crate::gpu::barrier::{image_barrier, Access, Contents};
use crate::gpu::handles::{Framebuffer, RenderPass};
use crate::gpu::surface::Surface;
use crate::gpu::swapchain::{color_range, Acquired, FrameSlot, PresentMode, Swapchain, FRAMES_IN_FLIGHT};
use crate::gpu::{Device, Image, VkResultExt};

use super::ui_pass::UiPass;

/// Colour of window pixels that neither the image nor the panel covers.
const CLEAR: [f32; 4] = [0.12, 0.12, 0.12, 1.0];

/// The scene image to show this frame and where.
pub struct SceneImage<'a> {
    /// The renderer's output; it remembers its last access (the display
    /// pass's write, or the previous frame's blit).
    pub image: &'a Image,
    /// Top-left of the image area in the window.
    pub at: [u32; 2],
}

pub struct UiFrame<'a> {
    pub primitives: &'a [egui::ClippedPrimitive],
    pub pixels_per_point: f32,
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Drawn {
    /// Presented; the GPU time of the last frame that used this slot (blit
    /// and panel), where timestamps exist.
    Presented { ui_ms: Option<f64> },
    /// The swapchain went out of date: it is made again on the next call.
    OutOfDate,
    /// Nothing to draw on (the window has no area); wait for a resize.
    Minimised,
}

pub struct Presenter {
    // Fields drop in order: the UI and framebuffers before the swapchain
    // and render pass they use, all before the surface.
    pub ui: UiPass,
    framebuffers: Vec<Framebuffer>,
    swapchain: Option<Swapchain>,
    render_pass: RenderPass,
    format: vk::Format,
    frames: Vec<FrameSlot>,
    /// The serial of the frame each slot submitted last (0: none).
    serials: Vec<u64>,
    /// Frames submitted so far.
    submitted: u64,
    next: usize,
    window: [u32; 2],
    recreate: bool,
    mode: PresentMode,
    surface: Arc<Surface>,
    device: Arc<Device>,
}

impl Presenter {
    pub fn new(device: &Arc<Device>, surface: &Arc<Surface>, window: [u32; 2], mode: PresentMode) -> Result<Self> {
        let frames = (0..FRAMES_IN_FLIGHT)
            .map(|k| FrameSlot::new(device, k))
            .collect::<Result<Vec<_>, _>>()?;
        let swapchain = make_swapchain(device, surface, window, mode, None)?;
        let format = swapchain
            .as_ref()
            .map_or(vk::Format::B8G8R8A8_UNORM, |s| s.format.format);
        let render_pass = ui_render_pass(device, format)?;
        let ui = UiPass::new(device, render_pass.raw)?;
        device.defer_destruction(true);
        let mut p = Self {
            ui,
            framebuffers: Vec::new(),
            swapchain,
            render_pass,
            format,
            serials: vec![0; frames.len()],
            submitted: 0,
            frames,
            next: 0,
            window,
            recreate: false,
            mode,
            surface: surface.clone(),
            device: device.clone(),
        };
        p.make_framebuffers()?;
        Ok(p)
    }

    /// The window's new size; the swapchain follows at the next frame.
    pub fn resize(&mut self, window: [u32; 2]) {
        if window != self.window {
            self.window = window;
            self.recreate = true;
        }
    }

    /// What the swapchain was made with: format, present mode, image count.
    pub fn describe(&self) -> String {
        match &self.swapchain {
            Some(s) => format!(
                "{:?} {:?}, {:?}, {} images",
                s.format.format,
                s.format.color_space,
                s.present_mode,
                s.images.len()
            ),
            None => "no swapchain (minimised)".into(),
        }
    }

    pub fn minimised(&self) -> bool {
        self.window[0] == 0 || self.window[1] == 0
    }

    /// Destroys what frames that have finished kept alive, without
    /// waiting for any; returns whether anything waits still.
    pub fn collect(&self) -> Result<bool> {
        for (slot, &serial) in self.frames.iter().zip(&self.serials) {
            if slot.finished(&self.device)? {
                self.device.destroy_retired(serial);
            }
        }
        Ok(self.device.retired_pending() > 0)
    }

    fn make_framebuffers(&mut self) -> Result<()> {
        self.framebuffers.clear();
        let Some(s) = &self.swapchain else { return Ok(()) };
        for (k, v) in s.views.iter().enumerate() {
            let views = [v.raw];
            let info = vk::FramebufferCreateInfo::default()
                .render_pass(self.render_pass.raw)
                .attachments(&views)
                .width(s.extent.width)
                .height(s.extent.height)
                .layers(1);
            // SAFETY: the view and render pass are alive and compatible
            // (same format, one attachment).
            let fb = unsafe { Framebuffer::create(&self.device, &info, &format!("window framebuffer {k}")) }?;
            self.framebuffers.push(fb);
        }
        Ok(())
    }

    fn recreate_swapchain(&mut self) -> Result<()> {
        self.recreate = false;
        // Nothing may still use the old images, views or framebuffers.
        self.device.wait_idle()?;
        self.framebuffers.clear();
        let old = self.swapchain.take();
        self.swapchain = make_swapchain(&self.device, &self.surface, self.window, self.mode, old.as_ref())?;
        drop(old);
        if let Some(s) = &self.swapchain {
            if s.format.format != self.format {
                self.format = s.format.format;
                self.render_pass = ui_render_pass(&self.device, self.format)?;
                self.ui.set_render_pass(self.render_pass.raw)?;
            }
        }
        self.make_framebuffers()
    }

    /// Draws and presents one frame.
    pub fn draw(&mut self, scene: Option<SceneImage<'_>>, ui: UiFrame<'_>) -> Result<Drawn> {
        if self.minimised() {
            return Ok(Drawn::Minimised);
        }
        if self.recreate || self.swapchain.is_none() {
            self.recreate_swapchain()?;
        }
        let acquired = {
            let _span = crate::trace::span("acquire");
            self.acquire()?
        };
        let (index, ui_ms) = match acquired {
            Ok(acquired) => acquired,
            Err(skipped) => return Ok(skipped),
        };
        let ui_result = {
            let _span = crate::trace::span("record ui");
            self.record(index, scene.as_ref(), &ui)?
        };
        // Submitted even when the UI failed to record, so that the acquire
        // semaphore is consumed; that failure is reported after.
        {
            let _span = crate::trace::span("submit ui");
            self.submit(index)?;
        }
        {
            let _span = crate::trace::span("present");
            self.present(index)?;
        }
        ui_result?;
        Ok(Drawn::Presented { ui_ms })
    }

    /// Waits for the next frame slot, destroys what its last frame kept
    /// alive, and acquires a swapchain image for it: the image's index and
    /// the GPU time of the slot's last frame, or why nothing is drawn.
    fn acquire(&mut self) -> Result<Result<(u32, Option<f64>), Drawn>> {
        let d = &self.device;
        let slot = &self.frames[self.next];
        slot.wait(d)?;
        // Everything submitted up to this slot's frame is done with what
        // was retired before it.
        d.destroy_retired(self.serials[self.next]);
        let ticks = slot.ticks(d);
        let ui_ms = ticks
            .zip(d.timestamp_period_ns)
            .map(|(t, period)| t[1].saturating_sub(t[0]) as f64 * period * 1e-6);
        if let Some(ticks) = ticks.filter(|_| crate::trace::enabled()) {
            crate::render::frame_trace::calibrated_gpu_span(d, "ui", ticks)?;
        }
        let Some(chain) = &self.swapchain else {
            // The surface itself has no area (some systems minimise so).
            return Ok(Err(Drawn::Minimised));
        };
        match chain.acquire(slot.acquired.raw)? {
            Acquired::OutOfDate => {
                self.recreate = true;
                Ok(Err(Drawn::OutOfDate))
            }
            Acquired::Image { index, suboptimal } => {
                // Shown as it is; made again after this frame.
                self.recreate |= suboptimal;
                Ok(Ok((index, ui_ms)))
            }
        }
    }

    /// Records the slot's commands for image `index`: the clear and the
    /// scene image's blit, then the panel's render pass, between the slot's
    /// timestamps. The panel's recording error is the inner result, so that
    /// the caller still submits.
    fn record(&mut self, index: u32, scene: Option<&SceneImage<'_>>, ui: &UiFrame<'_>) -> Result<Result<()>> {
        let d = self.device.clone();
        let chain = self.swapchain.as_ref().context("the swapchain exists while drawing")?;
        let (target, extent) = (chain.images[index as usize], chain.extent);
        let slot = &self.frames[self.next];
        let (cmd, timestamps) = (slot.cmd, slot.timestamps.as_ref().map(|q| q.raw));
        // SAFETY: the slot's previous submission finished (its fence was
        // waited for); the fence is reset only now that a submission will
        // follow.
        unsafe {
            d.raw.reset_fences(&[slot.done.raw]).call("vkResetFences")?;
            d.raw
                .reset_command_buffer(cmd, vk::CommandBufferResetFlags::empty())
                .call("vkResetCommandBuffer")?;
            d.raw
                .begin_command_buffer(
                    cmd,
                    &vk::CommandBufferBeginInfo::default().flags(vk::CommandBufferUsageFlags::ONE_TIME_SUBMIT),
                )
                .call("vkBeginCommandBuffer")?;
        }
        if let Some(q) = timestamps {
            // SAFETY: recording, outside a render pass; the pool has 2 queries.
            unsafe {
                d.raw.cmd_reset_query_pool(cmd, q, 0, 2);
                d.raw
                    .cmd_write_timestamp(cmd, vk::PipelineStageFlags::TOP_OF_PIPE, q, 0);
            }
        }
        d.begin_label(cmd, "ui");
        record_image_area(&d, cmd, target, extent, scene);
        let begin = vk::RenderPassBeginInfo::default()
            .render_pass(self.render_pass.raw)
            .framebuffer(self.framebuffers[index as usize].raw)
            .render_area(vk::Rect2D {
                offset: vk::Offset2D::default(),
                extent,
            });
        // SAFETY: recording; the framebuffer is the acquired image's.
        unsafe { d.raw.cmd_begin_render_pass(cmd, &begin, vk::SubpassContents::INLINE) };
        let ui_result = self.ui.record(cmd, extent, ui.pixels_per_point, ui.primitives);
        // SAFETY: the render pass begun above.
        unsafe { d.raw.cmd_end_render_pass(cmd) };
        d.end_label(cmd);
        if let Some(q) = timestamps {
            // SAFETY: recording, outside a render pass; query 1 was reset.
            unsafe {
                d.raw
                    .cmd_write_timestamp(cmd, vk::PipelineStageFlags::BOTTOM_OF_PIPE, q, 1)
            };
        }
        Ok(ui_result)
    }

    /// Ends the slot's recording and submits it: it waits for the image's
    /// acquisition, signals the image's `rendered` semaphore and the slot's
    /// fence. The next frame uses the next slot.
    fn submit(&mut self, index: u32) -> Result<()> {
        let d = &self.device;
        let chain = self.swapchain.as_ref().context("the swapchain exists while drawing")?;
        let slot = &mut self.frames[self.next];
        let cmd = slot.cmd;
        let waits = [slot.acquired.raw];
        let stages = [vk::PipelineStageFlags::TRANSFER];
        let cmds = [cmd];
        let signals = [chain.rendered[index as usize].raw];
        let submit = [vk::SubmitInfo::default()
            .wait_semaphores(&waits)
            .wait_dst_stage_mask(&stages)
            .command_buffers(&cmds)
            .signal_semaphores(&signals)];
        // SAFETY: recording ends here; the acquire semaphore was signalled
        // by this slot's acquire and is waited for exactly once; the fence
        // was reset when recording began.
        unsafe {
            d.raw.end_command_buffer(cmd).call("vkEndCommandBuffer")?;
            d.raw
                .queue_submit(d.queue, &submit, slot.done.raw)
                .call("vkQueueSubmit")?;
        }
        slot.timed = slot.timestamps.is_some();
        self.submitted += 1;
        self.serials[self.next] = self.submitted;
        d.frame_recorded(self.submitted);
        self.next = (self.next + 1) % FRAMES_IN_FLIGHT;
        Ok(())
    }

    /// Presents image `index`; a swapchain that no longer matches the
    /// surface is made again before the next frame.
    fn present(&mut self, index: u32) -> Result<()> {
        let chain = self.swapchain.as_ref().context("the swapchain exists while drawing")?;
        let presented = chain.present(index)?;
        self.recreate |= presented.needs_recreate();
        Ok(())
    }
}

impl Drop for Presenter {
    fn drop(&mut self) {
        // Frames in flight still use the swapchain and the slots; what
        // they retired goes now, and from here on objects go at once.
        let _ = self.device.wait_idle();
        self.device.defer_destruction(false);
    }
}

fn make_swapchain(
    device: &Arc<Device>,
    surface: &Arc<Surface>,
    window: [u32; 2],
    mode: PresentMode,
    old: Option<&Swapchain>,
) -> Result<Option<Swapchain>> {
    if window[0] == 0 || window[1] == 0 {
        return Ok(None);
    }
    let caps = surface.support(device.physical)?.capabilities;
    let extent = crate::gpu::swapchain::choose_extent(&caps, window);
    if extent.width == 0 || extent.height == 0 {
        return Ok(None);
    }
    // The renderer's output is what every frame blits from.
    let source = crate::render::display_pass::OUTPUT_FORMAT;
    Ok(Some(Swapchain::new(device, surface, window, mode, source, old)?))
}

/// Records the clear of the acquired image `target` to the background
/// and, with a scene image, its blit into the image area, leaving the
/// image in TRANSFER_DST for the panel's render pass.
fn record_image_area(
    d: &Device,
    cmd: vk::CommandBuffer,
    target: vk::Image,
    extent: vk::Extent2D,
    scene: Option<&SceneImage<'_>>,
) {
    let barrier = |image: vk::Image, range, from: Access, to: Access| {
        let (src, dst, b) = image_barrier(image, range, from, to, Contents::Keep);
        // SAFETY: `cmd` is recording; the image is alive for the frame.
        unsafe {
            d.raw
                .cmd_pipeline_barrier(cmd, src, dst, vk::DependencyFlags::empty(), &[], &[], &[b])
        };
    };
    // The acquire semaphore is waited for at the transfer stage, which
    // this barrier's first scope names, so the layout change follows it.
    let acquired = vk::ImageMemoryBarrier::default()
        .image(target)
        .subresource_range(color_range())
        .old_layout(vk::ImageLayout::UNDEFINED)
        .new_layout(vk::ImageLayout::TRANSFER_DST_OPTIMAL)
        .dst_access_mask(vk::AccessFlags::TRANSFER_WRITE)
        .src_queue_family_index(vk::QUEUE_FAMILY_IGNORED)
        .dst_queue_family_index(vk::QUEUE_FAMILY_IGNORED);
    // SAFETY: recording; the image was acquired for this frame.
    unsafe {
        d.raw.cmd_pipeline_barrier(
            cmd,
            vk::PipelineStageFlags::TRANSFER,
            vk::PipelineStageFlags::TRANSFER,
            vk::DependencyFlags::empty(),
            &[],
            &[],
            &[acquired],
        )
    };
    let clear = vk::ClearColorValue { float32: CLEAR };
    // SAFETY: the image is in TRANSFER_DST layout (barrier above).
    unsafe {
        d.raw.cmd_clear_color_image(
            cmd,
            target,
            vk::ImageLayout::TRANSFER_DST_OPTIMAL,
            &clear,
            &[color_range()],
        )
    };
    let Some(s) = scene else { return };
    barrier(target, color_range(), Access::TransferWrite, Access::TransferWrite);
    // The output remembers its last recorded use (the display pass's
    // write, or the previous blit), so the renderer's next frame starts
    // from this blit's layout too.
    if let Some((src, dst, b)) = s.image.transition_barrier(Access::TransferRead, Contents::Keep) {
        // SAFETY: `cmd` is recording outside a render pass; the output
        // image lives as long as the session's renderer.
        unsafe {
            d.raw
                .cmd_pipeline_barrier(cmd, src, dst, vk::DependencyFlags::empty(), &[], &[], &[b])
        };
    }
    blit(d, cmd, s, target, extent);
}

/// Copies the scene image to the image area at equal size: NEAREST keeps
/// every code, also across RGBA → BGRA. Clipped to the window.
fn blit(d: &Device, cmd: vk::CommandBuffer, s: &SceneImage<'_>, target: vk::Image, extent: vk::Extent2D) {
    let [w, h] = s.image.desc.extent;
    let x0 = s.at[0].min(extent.width);
    let y0 = s.at[1].min(extent.height);
    let w = w.min(extent.width - x0);
    let h = h.min(extent.height - y0);
    if w == 0 || h == 0 {
        return;
    }
    let layers = vk::ImageSubresourceLayers::default()
        .aspect_mask(vk::ImageAspectFlags::COLOR)
        .layer_count(1);
    let corner = |x: u32, y: u32| vk::Offset3D {
        x: x as i32,
        y: y as i32,
        z: 0,
    };
    let region = [vk::ImageBlit::default()
        .src_subresource(layers)
        .src_offsets([corner(0, 0), vk::Offset3D { z: 1, ..corner(w, h) }])
        .dst_subresource(layers)
        .dst_offsets([
            corner(x0, y0),
            vk::Offset3D {
                z: 1,
                ..corner(x0 + w, y0 + h)
            },
        ])];
    // SAFETY: source in TRANSFER_SRC, target in TRANSFER_DST (barriers
    // before); both regions lie inside their images.
    unsafe {
        d.raw.cmd_blit_image(
            cmd,
            s.image.raw,
            vk::ImageLayout::TRANSFER_SRC_OPTIMAL,
            target,
            vk::ImageLayout::TRANSFER_DST_OPTIMAL,
            &region,
            vk::Filter::NEAREST,
        )
    };
}

/// One colour attachment, loaded (it holds the blitted image) and left
/// ready to present.
fn ui_render_pass(device: &Arc<Device>, format: vk::Format) -> Result<RenderPass> {
    let attachment = [vk::AttachmentDescription::default()
        .format(format)
        .samples(vk::SampleCountFlags::TYPE_1)
        .load_op(vk::AttachmentLoadOp::LOAD)
        .store_op(vk::AttachmentStoreOp::STORE)
        .stencil_load_op(vk::AttachmentLoadOp::DONT_CARE)
        .stencil_store_op(vk::AttachmentStoreOp::DONT_CARE)
        .initial_layout(vk::ImageLayout::TRANSFER_DST_OPTIMAL)
        .final_layout(vk::ImageLayout::PRESENT_SRC_KHR)];
    let color = [vk::AttachmentReference::default()
        .attachment(0)
        .layout(vk::ImageLayout::COLOR_ATTACHMENT_OPTIMAL)];
    let subpass = [vk::SubpassDescription::default()
        .pipeline_bind_point(vk::PipelineBindPoint::GRAPHICS)
        .color_attachments(&color)];
    // The clear and blit write the image before the pass reads it.
    let deps = [vk::SubpassDependency::default()
        .src_subpass(vk::SUBPASS_EXTERNAL)
        .dst_subpass(0)
        .src_stage_mask(vk::PipelineStageFlags::TRANSFER)
        .src_access_mask(vk::AccessFlags::TRANSFER_WRITE)
        .dst_stage_mask(vk::PipelineStageFlags::COLOR_ATTACHMENT_OUTPUT)
        .dst_access_mask(vk::AccessFlags::COLOR_ATTACHMENT_READ | vk::AccessFlags::COLOR_ATTACHMENT_WRITE)];
    let info = vk::RenderPassCreateInfo::default()
        .attachments(&attachment)
        .subpasses(&subpass)
        .dependencies(&deps);
    // SAFETY: valid create info whose arrays outlive the call.
    Ok(unsafe { RenderPass::create(device, &info, "window ui render pass") }?)
}
