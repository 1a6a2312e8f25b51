//! The swapchain of a window and the frames in flight that render into it.
//!
//! The format is chosen deliberately: an 8-bit UNORM format with the sRGB
//! non-linear colour space. The display pass already writes sRGB-encoded
//! codes (the ones the PNG stores), so a UNORM image passes them to the
//! display unchanged; an `_SRGB` format would encode them a second time.
//! A blit with NEAREST filtering at equal size copies those codes exactly,
//! also from RGBA to BGRA.
//!
//! Acquire, submit and present report `OUT_OF_DATE` and suboptimal as
//! states ([`Acquired::OutOfDate`], [`Presented`]), not errors: the caller
//! recreates the swapchain and carries on.

use std::sync::Arc;

use ash::vk;

use super::error::fault;
use super::handles::{CommandPool, Fence, ImageView, QueryPool, Semaphore};
use super::surface::Surface;
use super::{Device, GpuError, VkResultExt};

/// Frames the CPU may record ahead of the GPU.
pub const FRAMES_IN_FLIGHT: usize = 2;

/// The present modes `projtex view --present` offers.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum PresentMode {
    /// Waits for vertical blank; always supported.
    #[default]
    Fifo,
    /// Waits for vertical blank, replacing a queued image.
    Mailbox,
    /// Presents at once, may tear.
    Immediate,
}

impl PresentMode {
    pub fn parse(s: &str) -> Result<Self, String> {
        match s {
            "fifo" => Ok(Self::Fifo),
            "mailbox" => Ok(Self::Mailbox),
            "immediate" => Ok(Self::Immediate),
            _ => Err(format!(
                "unknown present mode {s:?}: expected fifo, mailbox or immediate"
            )),
        }
    }

    pub fn name(self) -> &'static str {
        match self {
            Self::Fifo => "fifo",
            Self::Mailbox => "mailbox",
            Self::Immediate => "immediate",
        }
    }

    pub fn vk(self) -> vk::PresentModeKHR {
        match self {
            Self::Fifo => vk::PresentModeKHR::FIFO,
            Self::Mailbox => vk::PresentModeKHR::MAILBOX,
            Self::Immediate => vk::PresentModeKHR::IMMEDIATE,
        }
    }
}

/// The UNORM formats a swapchain may use, in order of preference.
const FORMATS: [vk::Format; 2] = [vk::Format::B8G8R8A8_UNORM, vk::Format::R8G8B8A8_UNORM];

/// An 8-bit UNORM format with the sRGB non-linear colour space, if the
/// surface has one (see the module comment for why not `_SRGB`).
pub fn choose_format(offered: &[vk::SurfaceFormatKHR]) -> Option<vk::SurfaceFormatKHR> {
    FORMATS.iter().find_map(|&f| {
        offered
            .iter()
            .find(|o| o.format == f && o.color_space == vk::ColorSpaceKHR::SRGB_NONLINEAR)
            .copied()
    })
}

/// The swapchain size for a window of `window` pixels: the surface's own
/// size where it has one, else the window's, clamped to the limits. Zero
/// in either direction means minimised: nothing can be presented.
pub fn choose_extent(caps: &vk::SurfaceCapabilitiesKHR, window: [u32; 2]) -> vk::Extent2D {
    if caps.current_extent.width != u32::MAX {
        return caps.current_extent;
    }
    let clamp = |v: u32, lo: u32, hi: u32| if v == 0 { 0 } else { v.clamp(lo, hi.max(lo)) };
    vk::Extent2D {
        width: clamp(window[0], caps.min_image_extent.width, caps.max_image_extent.width),
        height: clamp(window[1], caps.min_image_extent.height, caps.max_image_extent.height),
    }
}

/// Images to ask for: one more than the minimum, so that the CPU does not
/// wait on the presentation engine, within the surface's maximum.
pub fn choose_image_count(caps: &vk::SurfaceCapabilitiesKHR) -> u32 {
    let want = caps.min_image_count + 1;
    if caps.max_image_count == 0 {
        want
    } else {
        want.min(caps.max_image_count)
    }
}

/// An acquired image, or the news that the swapchain must be recreated.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Acquired {
    Image { index: u32, suboptimal: bool },
    OutOfDate,
}

/// What presenting found.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Presented {
    Optimal,
    /// Shown, but the swapchain no longer matches the surface exactly.
    Suboptimal,
    /// Not shown: the swapchain must be recreated.
    OutOfDate,
}

impl Presented {
    pub fn needs_recreate(self) -> bool {
        self != Presented::Optimal
    }
}

pub struct Swapchain {
    pub raw: vk::SwapchainKHR,
    pub images: Vec<vk::Image>,
    /// One view per image, for the UI pass's framebuffers.
    pub views: Vec<ImageView>,
    /// One per image: the frame that renders the image signals it, and the
    /// presentation of that image waits on it. Per image rather than per
    /// frame in flight, because a present's wait is only known to be over
    /// when that image is acquired again.
    pub rendered: Vec<Semaphore>,
    pub format: vk::SurfaceFormatKHR,
    pub extent: vk::Extent2D,
    pub present_mode: vk::PresentModeKHR,
    loader: ash::khr::swapchain::Device,
    surface: Arc<Surface>,
    device: Arc<Device>,
}

impl Swapchain {
    /// A swapchain of `window` pixels, whose images are blitted to from
    /// images of `blit_source` format. `old`, when given, is the swapchain
    /// this one replaces (it must be dropped after this returns, once the
    /// GPU is done with it). A mode the surface lacks falls back to FIFO
    /// with a warning. Zero size is an error: the caller skips minimised
    /// windows.
    pub fn new(
        device: &Arc<Device>,
        surface: &Arc<Surface>,
        window: [u32; 2],
        mode: PresentMode,
        blit_source: vk::Format,
        old: Option<&Swapchain>,
    ) -> Result<Self, GpuError> {
        let support = surface.support(device.physical)?;
        let caps = support.capabilities;
        let extent = choose_extent(&caps, window);
        if extent.width == 0 || extent.height == 0 {
            return Err(GpuError::Misuse("the window has no area to present to"));
        }
        let format = choose_format(&support.formats).ok_or_else(|| GpuError::MissingFeature {
            on: "the window".into(),
            feature: format!(
                "an 8-bit UNORM sRGB-nonlinear format (offered: {:?})",
                support.formats.iter().map(|f| f.format).collect::<Vec<_>>()
            ),
        })?;
        let usage = vk::ImageUsageFlags::TRANSFER_DST | vk::ImageUsageFlags::COLOR_ATTACHMENT;
        if !caps.supported_usage_flags.contains(usage) {
            return Err(GpuError::MissingFeature {
                on: "the window".into(),
                feature: format!(
                    "images that can be blitted to and drawn on (usage {:?})",
                    caps.supported_usage_flags
                ),
            });
        }
        check_blit(device, blit_source, format.format)?;
        let present_mode = if support.present_modes.contains(&mode.vk()) {
            mode.vk()
        } else {
            log::warn!(
                "present mode {} is not supported here (supported: {:?}); using fifo",
                mode.name(),
                support.present_modes
            );
            vk::PresentModeKHR::FIFO
        };
        let alpha = [
            vk::CompositeAlphaFlagsKHR::OPAQUE,
            vk::CompositeAlphaFlagsKHR::INHERIT,
            vk::CompositeAlphaFlagsKHR::PRE_MULTIPLIED,
            vk::CompositeAlphaFlagsKHR::POST_MULTIPLIED,
        ]
        .into_iter()
        .find(|a| caps.supported_composite_alpha.contains(*a))
        .unwrap_or(vk::CompositeAlphaFlagsKHR::OPAQUE);
        let info = vk::SwapchainCreateInfoKHR::default()
            .surface(surface.raw)
            .min_image_count(choose_image_count(&caps))
            .image_format(format.format)
            .image_color_space(format.color_space)
            .image_extent(extent)
            .image_array_layers(1)
            .image_usage(usage)
            .image_sharing_mode(vk::SharingMode::EXCLUSIVE)
            .pre_transform(caps.current_transform)
            .composite_alpha(alpha)
            .present_mode(present_mode)
            .clipped(true)
            .old_swapchain(old.map_or(vk::SwapchainKHR::null(), |o| o.raw));
        let loader = ash::khr::swapchain::Device::new(&device.instance.raw, &device.raw);
        // SAFETY: the surface and device are alive; the old swapchain (if
        // any) is retired by this call and destroyed by its owner later.
        let raw = unsafe { loader.create_swapchain(&info, None) }.call("vkCreateSwapchainKHR")?;
        device.lifetimes.created(1);
        let mut chain = Self {
            raw,
            images: Vec::new(),
            views: Vec::new(),
            rendered: Vec::new(),
            format,
            extent,
            present_mode,
            loader,
            surface: surface.clone(),
            device: device.clone(),
        };
        device.set_name(raw, "window swapchain");
        // SAFETY: `raw` is a live swapchain.
        chain.images = unsafe { chain.loader.get_swapchain_images(raw) }.call("vkGetSwapchainImagesKHR")?;
        for (k, &img) in chain.images.iter().enumerate() {
            device.set_name(img, &format!("swapchain image {k}"));
            let view_info = vk::ImageViewCreateInfo::default()
                .image(img)
                .view_type(vk::ImageViewType::TYPE_2D)
                .format(format.format)
                .subresource_range(color_range());
            // SAFETY: `img` belongs to the live swapchain.
            let view = unsafe { ImageView::create(device, &view_info, &format!("swapchain view {k}")) }?;
            chain.views.push(view);
            chain
                .rendered
                .push(semaphore(device, &format!("swapchain image {k} rendered"))?);
        }
        Ok(chain)
    }

    /// Acquires the next image; `signal` is signalled when it may be
    /// written.
    pub fn acquire(&self, signal: vk::Semaphore) -> Result<Acquired, GpuError> {
        // SAFETY: the swapchain is alive and `signal` is unsignalled (its
        // previous wait was submitted before this frame slot came round).
        let r = unsafe {
            self.loader
                .acquire_next_image(self.raw, u64::MAX, signal, vk::Fence::null())
        };
        match r {
            Ok((index, suboptimal)) => Ok(Acquired::Image { index, suboptimal }),
            Err(vk::Result::ERROR_OUT_OF_DATE_KHR) => Ok(Acquired::OutOfDate),
            Err(result) => Err(GpuError::Vk {
                call: "vkAcquireNextImageKHR",
                result,
            }),
        }
    }

    /// Presents image `index` once its `rendered` semaphore is signalled.
    pub fn present(&self, index: u32) -> Result<Presented, GpuError> {
        let waits = [self.rendered[index as usize].raw];
        let chains = [self.raw];
        let indices = [index];
        let info = vk::PresentInfoKHR::default()
            .wait_semaphores(&waits)
            .swapchains(&chains)
            .image_indices(&indices);
        // SAFETY: the image was acquired and a submission signalling its
        // semaphore was made.
        match unsafe { self.loader.queue_present(self.device.queue, &info) } {
            Ok(false) => Ok(Presented::Optimal),
            Ok(true) => Ok(Presented::Suboptimal),
            Err(vk::Result::ERROR_OUT_OF_DATE_KHR) => Ok(Presented::OutOfDate),
            Err(result) => Err(GpuError::Vk {
                call: "vkQueuePresentKHR",
                result,
            }),
        }
    }

    pub fn surface(&self) -> &Arc<Surface> {
        &self.surface
    }
}

impl Drop for Swapchain {
    fn drop(&mut self) {
        // The views and semaphores go with their fields; the images belong
        // to the swapchain.
        self.views.clear();
        // SAFETY: the owner waited for the GPU before dropping (frames wait
        // on their fences, recreation waits for idle).
        unsafe { self.loader.destroy_swapchain(self.raw, None) }
        self.device.lifetimes.destroyed(1);
    }
}

pub fn color_range() -> vk::ImageSubresourceRange {
    vk::ImageSubresourceRange::default()
        .aspect_mask(vk::ImageAspectFlags::COLOR)
        .level_count(1)
        .layer_count(1)
}

fn check_blit(device: &Device, source: vk::Format, target: vk::Format) -> Result<(), GpuError> {
    for (f, need) in [
        (target, vk::FormatFeatureFlags::BLIT_DST),
        (source, vk::FormatFeatureFlags::BLIT_SRC),
    ] {
        // SAFETY: a plain query on a live physical device.
        let props = unsafe {
            device
                .instance
                .raw
                .get_physical_device_format_properties(device.physical, f)
        };
        if !props.optimal_tiling_features.contains(need) {
            return Err(GpuError::MissingFeature {
                on: device.name.clone(),
                feature: format!("{need:?} for {f:?}, which the window needs"),
            });
        }
    }
    Ok(())
}

pub fn semaphore(device: &Arc<Device>, name: &str) -> Result<Semaphore, GpuError> {
    // SAFETY: the default create info.
    unsafe { Semaphore::create(device, &vk::SemaphoreCreateInfo::default(), name) }
}

/// One frame in flight: its own command buffer, the fence that says the GPU
/// is done with it, the semaphore its acquired image is signalled on, and
/// a timestamp pair around its commands.
pub struct FrameSlot {
    pub cmd: vk::CommandBuffer,
    pub done: Fence,
    pub acquired: Semaphore,
    pub timestamps: Option<QueryPool>,
    /// Whether the timestamps were written by a submitted frame.
    pub timed: bool,
    _pool: CommandPool,
}

impl FrameSlot {
    pub fn new(device: &Arc<Device>, k: usize) -> Result<Self, GpuError> {
        let info = vk::CommandPoolCreateInfo::default()
            .queue_family_index(device.queue_family)
            .flags(vk::CommandPoolCreateFlags::RESET_COMMAND_BUFFER);
        // SAFETY: valid create info of plain values.
        let pool = unsafe { CommandPool::create(device, &info, &format!("window frame {k} pool")) }?;
        let alloc = vk::CommandBufferAllocateInfo::default()
            .command_pool(pool.raw)
            .level(vk::CommandBufferLevel::PRIMARY)
            .command_buffer_count(1);
        fault::check("vkAllocateCommandBuffers")?;
        // SAFETY: the pool is alive; the buffer is freed with it.
        let cmd = unsafe { device.raw.allocate_command_buffers(&alloc) }.call("vkAllocateCommandBuffers")?[0];
        device.set_name(cmd, &format!("window frame {k} commands"));
        // Signalled, so that the first wait on a fresh slot returns at once.
        let fence_info = vk::FenceCreateInfo::default().flags(vk::FenceCreateFlags::SIGNALED);
        // SAFETY: valid create info of plain values.
        let done = unsafe { Fence::create(device, &fence_info, &format!("window frame {k} done")) }?;
        let timestamps = match device.timestamp_period_ns {
            Some(_) => {
                let q = vk::QueryPoolCreateInfo::default()
                    .query_type(vk::QueryType::TIMESTAMP)
                    .query_count(2);
                // SAFETY: valid create info of plain values.
                Some(unsafe { QueryPool::create(device, &q, &format!("window frame {k} timestamps")) }?)
            }
            None => None,
        };
        Ok(Self {
            cmd,
            done,
            acquired: semaphore(device, &format!("window frame {k} image acquired"))?,
            timestamps,
            timed: false,
            _pool: pool,
        })
    }

    /// Waits until the GPU has finished this slot's last frame.
    pub fn wait(&self, device: &Device) -> Result<(), GpuError> {
        // SAFETY: the fence belongs to this device.
        unsafe { device.raw.wait_for_fences(&[self.done.raw], true, u64::MAX) }.call("vkWaitForFences")
    }

    /// Whether the GPU has finished this slot's last frame (no wait).
    pub fn finished(&self, device: &Device) -> Result<bool, GpuError> {
        // SAFETY: the fence belongs to this device.
        unsafe { device.raw.get_fence_status(self.done.raw) }.call("vkGetFenceStatus")
    }

    /// This slot's two timestamps from its last frame, in ticks (call
    /// after [`FrameSlot::wait`]).
    pub fn ticks(&self, device: &Device) -> Option<[u64; 2]> {
        let pool = self.timestamps.as_ref()?;
        if !self.timed {
            return None;
        }
        let mut t = [0u64; 2];
        // SAFETY: the frame that wrote both queries has finished (fence).
        unsafe {
            device
                .raw
                .get_query_pool_results(pool.raw, 0, &mut t, vk::QueryResultFlags::TYPE_64)
        }
        .ok()?;
        Some(t)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn fmt(format: vk::Format, color_space: vk::ColorSpaceKHR) -> vk::SurfaceFormatKHR {
        vk::SurfaceFormatKHR { format, color_space }
    }

    #[test]
    fn unorm_is_chosen_over_srgb() {
        let nl = vk::ColorSpaceKHR::SRGB_NONLINEAR;
        let offered = [
            fmt(vk::Format::B8G8R8A8_SRGB, nl),
            fmt(vk::Format::R8G8B8A8_UNORM, nl),
            fmt(vk::Format::B8G8R8A8_UNORM, nl),
        ];
        assert_eq!(choose_format(&offered).unwrap().format, vk::Format::B8G8R8A8_UNORM);
        assert_eq!(choose_format(&offered[..2]).unwrap().format, vk::Format::R8G8B8A8_UNORM);
        assert_eq!(choose_format(&offered[..1]), None);
        // Another colour space is not the sRGB-encoded display the PNG assumes.
        let hdr = [fmt(
            vk::Format::B8G8R8A8_UNORM,
            vk::ColorSpaceKHR::EXTENDED_SRGB_LINEAR_EXT,
        )];
        assert_eq!(choose_format(&hdr), None);
    }

    #[test]
    fn extent_follows_the_surface_or_the_window() {
        let mut caps = vk::SurfaceCapabilitiesKHR {
            current_extent: vk::Extent2D {
                width: 640,
                height: 480,
            },
            min_image_extent: vk::Extent2D { width: 1, height: 1 },
            max_image_extent: vk::Extent2D {
                width: 4096,
                height: 4096,
            },
            ..Default::default()
        };
        assert_eq!(choose_extent(&caps, [100, 100]).width, 640);
        caps.current_extent = vk::Extent2D {
            width: u32::MAX,
            height: u32::MAX,
        };
        let e = choose_extent(&caps, [5000, 300]);
        assert_eq!((e.width, e.height), (4096, 300));
        // Minimised stays zero rather than being clamped up to the minimum.
        let z = choose_extent(&caps, [0, 300]);
        assert_eq!(z.width, 0);
    }

    #[test]
    fn image_count_is_one_above_the_minimum_within_the_maximum() {
        let mut caps = vk::SurfaceCapabilitiesKHR {
            min_image_count: 2,
            max_image_count: 0,
            ..Default::default()
        };
        assert_eq!(choose_image_count(&caps), 3);
        caps.max_image_count = 2;
        assert_eq!(choose_image_count(&caps), 2);
    }

    #[test]
    fn present_modes_parse() {
        assert_eq!(PresentMode::parse("mailbox"), Ok(PresentMode::Mailbox));
        assert_eq!(PresentMode::parse("fifo").unwrap().vk(), vk::PresentModeKHR::FIFO);
        assert!(PresentMode::parse("vsync")
            .unwrap_err()
            .contains("fifo, mailbox or immediate"));
    }
}
