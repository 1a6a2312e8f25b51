//! The widget panel's GPU side: egui's meshes drawn by egui-ash-renderer
//! into the swapchain image, inside the presenter's render pass.

use std::sync::{Arc, Mutex};

use anyhow::{Context, Result};
use ash::vk;
use egui_ash_renderer::allocator::GpuAllocator;
use egui_ash_renderer::{Options, RenderMode, Renderer};
use gpu_allocator::vulkan::{Allocator, AllocatorCreateDesc};

use crate::gpu::handles::CommandPool;
use crate::gpu::swapchain::FRAMES_IN_FLIGHT;
use crate::gpu::Device;

pub struct UiPass {
    // Dropped first: it frees its buffers and textures through the
    // allocator and the device below.
    renderer: Renderer<GpuAllocator>,
    /// Texture uploads record here (egui-ash-renderer waits for each).
    upload_pool: CommandPool,
    allocator: Arc<Mutex<Allocator>>,
    /// The egui textures it holds.
    textures: std::collections::HashSet<egui::TextureId>,
    device: Arc<Device>,
}

impl UiPass {
    pub fn new(device: &Arc<Device>, render_pass: vk::RenderPass) -> Result<Self> {
        // A separate allocator: egui-ash-renderer wants one it can share,
        // and keeping the UI's small blocks apart costs nothing.
        let allocator = Allocator::new(&AllocatorCreateDesc {
            instance: device.instance.raw.clone(),
            device: device.raw.clone(),
            physical_device: device.physical,
            debug_settings: Default::default(),
            buffer_device_address: false,
            allocation_sizes: Default::default(),
        })
        .context("creating the UI's memory allocator")?;
        let allocator = Arc::new(Mutex::new(allocator));
        let renderer = Renderer::with_gpu_allocator(
            allocator.clone(),
            device.raw.clone(),
            RenderMode::RenderPass(render_pass),
            Options {
                in_flight_frames: FRAMES_IN_FLIGHT,
                // The swapchain is UNORM holding sRGB codes, as egui's
                // colours are: they are written unchanged.
                srgb_framebuffer: false,
                ..Options::default()
            },
        )
        .context("creating the UI renderer")?;
        let info = vk::CommandPoolCreateInfo::default()
            .queue_family_index(device.queue_family)
            .flags(vk::CommandPoolCreateFlags::TRANSIENT);
        // SAFETY: valid create info of plain values.
        let upload_pool = unsafe { CommandPool::create(device, &info, "ui texture uploads") }?;
        Ok(Self {
            renderer,
            upload_pool,
            allocator,
            textures: Default::default(),
            device: device.clone(),
        })
    }

    /// The render pass changed (a swapchain of another format).
    pub fn set_render_pass(&mut self, render_pass: vk::RenderPass) -> Result<()> {
        self.renderer
            .set_render_mode(RenderMode::RenderPass(render_pass))
            .context("rebuilding the UI pipeline")
    }

    /// Uploads new and changed egui textures. Waits for the GPU first: a
    /// changed texture may be in use by a frame in flight.
    pub fn upload(&mut self, delta: &egui::TexturesDelta) -> Result<()> {
        if delta.set.is_empty() {
            return Ok(());
        }
        self.device.wait_idle()?;
        for (id, changes) in &delta.set {
            self.textures.insert(*id);
            for change in changes {
                self.renderer
                    .set_texture(self.device.queue, self.upload_pool.raw, *id, change)
                    .context("uploading a UI texture")?;
            }
        }
        Ok(())
    }

    /// Frees egui textures it no longer needs (waits for the GPU first).
    pub fn free(&mut self, delta: &egui::TexturesDelta) -> Result<()> {
        if delta.free.is_empty() {
            return Ok(());
        }
        self.device.wait_idle()?;
        for id in &delta.free {
            self.renderer.free_texture(*id).context("freeing a UI texture")?;
            self.textures.remove(id);
        }
        Ok(())
    }

    /// egui textures alive on the GPU.
    pub fn textures(&self) -> usize {
        self.textures.len()
    }

    /// The UI allocator's allocations and their bytes.
    pub fn allocation_report(&self) -> (usize, u64) {
        self.allocator.lock().map_or((0, 0), |a| {
            let r = a.generate_report();
            (r.allocations.len(), r.total_allocated_bytes)
        })
    }

    /// Records the meshes; `cmd` is inside the render pass.
    pub fn record(
        &mut self,
        cmd: vk::CommandBuffer,
        extent: vk::Extent2D,
        pixels_per_point: f32,
        primitives: &[egui::ClippedPrimitive],
    ) -> Result<()> {
        self.renderer
            .cmd_draw(cmd, extent, pixels_per_point, primitives)
            .context("recording the UI")
    }
}

impl Drop for UiPass {
    fn drop(&mut self) {
        // Its buffers may still be read by a frame in flight.
        let _ = self.device.wait_idle();
    }
}
