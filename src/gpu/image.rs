//! 2D images (and 2D arrays) with their memory, one view, and the access
//! of their last recorded use.

use std::sync::Arc;

use ash::vk;
use gpu_allocator::vulkan::Allocation;
use gpu_allocator::MemoryLocation;

use super::barrier::{Access, AccessState, Barrier, Contents};
use super::error::fault;
use super::{Device, GpuError, VkResultExt};

/// The aspect a view of `format` shows: depth for the depth formats,
/// colour for the rest.
pub fn format_aspect(format: vk::Format) -> vk::ImageAspectFlags {
    match format {
        vk::Format::D32_SFLOAT | vk::Format::D16_UNORM | vk::Format::X8_D24_UNORM_PACK32 => vk::ImageAspectFlags::DEPTH,
        _ => vk::ImageAspectFlags::COLOR,
    }
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ImageDesc {
    pub format: vk::Format,
    pub extent: [u32; 2],
    pub layers: u32,
    pub usage: vk::ImageUsageFlags,
    pub samples: vk::SampleCountFlags,
    /// View the image as a 2D array (also with one layer).
    pub array_view: bool,
    /// Mip levels, all in the view (1 for every render target).
    pub mip_levels: u32,
}

impl ImageDesc {
    pub fn new_2d(format: vk::Format, extent: [u32; 2], usage: vk::ImageUsageFlags) -> Self {
        Self {
            format,
            extent,
            layers: 1,
            usage,
            samples: vk::SampleCountFlags::TYPE_1,
            array_view: false,
            mip_levels: 1,
        }
    }

    pub fn new_2d_array(format: vk::Format, extent: [u32; 2], layers: u32, usage: vk::ImageUsageFlags) -> Self {
        Self {
            layers,
            array_view: true,
            ..Self::new_2d(format, extent, usage)
        }
    }

    pub fn aspect(&self) -> vk::ImageAspectFlags {
        format_aspect(self.format)
    }

    /// Bytes per texel. Every format projtex creates images in is listed;
    /// any other is an error rather than a guess, since read-backs and
    /// uploads are sized from this.
    pub fn texel_size(&self) -> Result<u64, GpuError> {
        use vk::Format as F;
        Ok(match self.format {
            F::R8_UNORM => 1,
            F::R16_SFLOAT | F::D16_UNORM => 2,
            F::R8G8B8A8_UNORM | F::R32_UINT | F::R32_SFLOAT | F::D32_SFLOAT | F::X8_D24_UNORM_PACK32 => 4,
            F::R16G16B16A16_SFLOAT => 8,
            F::R32G32B32A32_SFLOAT | F::R32G32B32A32_UINT => 16,
            format => {
                return Err(GpuError::UnknownFormat {
                    what: "texel size",
                    format,
                })
            }
        })
    }

    /// Bytes of every texel of every layer, tightly packed: what a copy of
    /// the whole image to a buffer holds.
    pub fn byte_size(&self) -> Result<u64, GpuError> {
        Ok(self.extent[0] as u64 * self.extent[1] as u64 * self.layers as u64 * self.texel_size()?)
    }

    pub fn subresource_range(&self) -> vk::ImageSubresourceRange {
        vk::ImageSubresourceRange::default()
            .aspect_mask(self.aspect())
            .level_count(self.mip_levels)
            .layer_count(self.layers)
    }
}

pub struct Image {
    pub raw: vk::Image,
    pub view: vk::ImageView,
    pub desc: ImageDesc,
    pub name: String,
    texel_bytes: u64,
    state: AccessState,
    allocation: Option<Allocation>,
    device: Arc<Device>,
}

impl Image {
    pub fn new(device: &Arc<Device>, desc: ImageDesc, name: &str) -> Result<Self, GpuError> {
        let texel_bytes = desc.texel_size().map_err(|e| e.for_named("image", name))?;
        let info = vk::ImageCreateInfo::default()
            .image_type(vk::ImageType::TYPE_2D)
            .format(desc.format)
            .extent(vk::Extent3D {
                width: desc.extent[0],
                height: desc.extent[1],
                depth: 1,
            })
            .mip_levels(desc.mip_levels)
            .array_layers(desc.layers)
            .samples(desc.samples)
            .tiling(vk::ImageTiling::OPTIMAL)
            .usage(desc.usage)
            .sharing_mode(vk::SharingMode::EXCLUSIVE)
            .initial_layout(vk::ImageLayout::UNDEFINED);
        fault::check("vkCreateImage")?;
        // SAFETY: valid create info; `image` owns the handle right below.
        let raw = unsafe { device.raw.create_image(&info, None) }.call("vkCreateImage")?;
        device.lifetimes.created(1);
        // From here every early return drops `image`, which destroys what
        // it holds so far: the image, its memory, its view.
        let mut image = Self {
            raw,
            view: vk::ImageView::null(),
            desc,
            name: name.to_owned(),
            texel_bytes,
            state: AccessState::default(),
            allocation: None,
            device: device.clone(),
        };
        device.set_name(raw, name);
        // SAFETY: `raw` is a live image of this device.
        let req = unsafe { device.raw.get_image_memory_requirements(raw) };
        let alloc = image
            .allocation
            .insert(device.allocate(name, req, MemoryLocation::GpuOnly, false)?);
        // SAFETY: only bound below, with its offset; the drop destroys the
        // image before it frees the allocation.
        let (memory, offset) = (unsafe { alloc.memory() }, alloc.offset());
        fault::check("vkBindImageMemory")?;
        // SAFETY: fresh allocation satisfying `req`; bound once.
        unsafe { device.raw.bind_image_memory(raw, memory, offset) }.call("vkBindImageMemory")?;
        let view_type = if desc.array_view {
            vk::ImageViewType::TYPE_2D_ARRAY
        } else {
            vk::ImageViewType::TYPE_2D
        };
        let view_info = vk::ImageViewCreateInfo::default()
            .image(raw)
            .view_type(view_type)
            .format(desc.format)
            .subresource_range(desc.subresource_range());
        fault::check("vkCreateImageView")?;
        // SAFETY: the image is bound; the view is owned by `image` from here.
        image.view = unsafe { device.raw.create_image_view(&view_info, None) }.call("vkCreateImageView")?;
        device.lifetimes.created(1);
        device.set_name(image.view, &format!("{name} view"));
        Ok(image)
    }

    pub fn texel_size(&self) -> u64 {
        self.texel_bytes
    }

    /// Bytes of the whole image, tightly packed (its format was checked at
    /// creation).
    pub fn byte_size(&self) -> u64 {
        self.desc.extent[0] as u64 * self.desc.extent[1] as u64 * self.desc.layers as u64 * self.texel_bytes
    }

    /// The access of the last recorded use; `Nothing` before the first, or
    /// after [`Image::forget_access`].
    pub fn last_access(&self) -> Access {
        self.state.get()
    }

    /// Records that the image is now in `access` without a barrier: for
    /// uses whose layout change is not a transition (a render pass's final
    /// layouts).
    pub(crate) fn set_last_access(&self, access: Access) {
        self.state.set(access);
    }

    /// Forgets the contents: after a submission that failed, the recorded
    /// uses may never have run, so the next use must start from nothing.
    pub(crate) fn forget_access(&self) {
        self.state.set(Access::Nothing);
    }

    /// The barrier from the last recorded access to `to`, if one is needed;
    /// `to` becomes the last access. [`CommandContext::transition`] records it.
    ///
    /// [`CommandContext::transition`]: super::commands::CommandContext::transition
    pub(crate) fn transition_barrier(&self, to: Access, contents: Contents) -> Option<Barrier> {
        self.state
            .transition(self.raw, self.desc.subresource_range(), to, contents)
    }
}

impl Drop for Image {
    fn drop(&mut self) {
        let (raw, view, allocation) = (self.raw, self.view, self.allocation.take());
        // A frame in flight may still blit from it: the device destroys it
        // once that frame is done (src/gpu/lifetime.rs).
        self.device.retire(Box::new(move |d: &Device| {
            // SAFETY: no submitted work uses the image any more: either
            // nothing defers and its users waited on their fences, or the
            // deletion queue waited for the next frame's fence.
            unsafe {
                if view != vk::ImageView::null() {
                    d.raw.destroy_image_view(view, None);
                    d.lifetimes.destroyed(1);
                }
                d.raw.destroy_image(raw, None);
            }
            d.lifetimes.destroyed(1);
            if let Some(a) = allocation {
                d.free(a);
            }
        }));
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_format_in_use_has_its_texel_size() {
        let size = |f| {
            ImageDesc::new_2d(f, [3, 2], vk::ImageUsageFlags::SAMPLED)
                .byte_size()
                .unwrap()
        };
        assert_eq!(size(vk::Format::R8_UNORM), 6);
        assert_eq!(size(vk::Format::R8G8B8A8_UNORM), 24);
        assert_eq!(size(vk::Format::R16_SFLOAT), 12);
        assert_eq!(size(vk::Format::R16G16B16A16_SFLOAT), 48);
        assert_eq!(size(vk::Format::R32_UINT), 24);
        assert_eq!(size(vk::Format::R32_SFLOAT), 24);
        assert_eq!(size(vk::Format::D32_SFLOAT), 24);
        let array = ImageDesc::new_2d_array(vk::Format::R32_SFLOAT, [128, 1], 5, vk::ImageUsageFlags::SAMPLED);
        assert_eq!(array.byte_size().unwrap(), 128 * 5 * 4);
    }

    #[test]
    fn an_unknown_format_is_an_error() {
        for f in [
            vk::Format::BC1_RGB_UNORM_BLOCK,
            vk::Format::R64_SFLOAT,
            vk::Format::UNDEFINED,
        ] {
            let e = ImageDesc::new_2d(f, [4, 4], vk::ImageUsageFlags::SAMPLED)
                .byte_size()
                .unwrap_err();
            assert!(e.to_string().contains(&format!("{f:?}")), "{e}");
        }
    }
}
