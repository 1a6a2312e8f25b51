//! 2D images (and 2D arrays) with their memory and one view.

use std::sync::Arc;

use ash::vk;
use gpu_allocator::vulkan::Allocation;
use gpu_allocator::MemoryLocation;

use super::{Device, GpuError, VkResultExt};

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ImageDesc {
    pub format: vk::Format,
    pub extent: [u32; 2],
    pub layers: u32,
    pub usage: vk::ImageUsageFlags,
    pub samples: vk::SampleCountFlags,
    /// View the image as a 2D array (also with one layer).
    pub array_view: bool,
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
        match self.format {
            vk::Format::D32_SFLOAT | vk::Format::D16_UNORM | vk::Format::X8_D24_UNORM_PACK32 => {
                vk::ImageAspectFlags::DEPTH
            }
            _ => vk::ImageAspectFlags::COLOR,
        }
    }

    /// Bytes per texel of the formats this renderer uses.
    pub fn texel_size(&self) -> u64 {
        match self.format {
            vk::Format::R16_SFLOAT => 2,
            vk::Format::R16G16B16A16_SFLOAT => 8,
            vk::Format::R32G32B32A32_SFLOAT => 16,
            _ => 4,
        }
    }

    pub fn subresource_range(&self) -> vk::ImageSubresourceRange {
        vk::ImageSubresourceRange::default()
            .aspect_mask(self.aspect())
            .level_count(1)
            .layer_count(self.layers)
    }
}

pub struct Image {
    pub raw: vk::Image,
    pub view: vk::ImageView,
    pub desc: ImageDesc,
    pub name: String,
    allocation: Option<Allocation>,
    device: Arc<Device>,
}

impl Image {
    pub fn new(device: &Arc<Device>, desc: ImageDesc, name: &str) -> Result<Self, GpuError> {
        let info = vk::ImageCreateInfo::default()
            .image_type(vk::ImageType::TYPE_2D)
            .format(desc.format)
            .extent(vk::Extent3D {
                width: desc.extent[0],
                height: desc.extent[1],
                depth: 1,
            })
            .mip_levels(1)
            .array_layers(desc.layers)
            .samples(desc.samples)
            .tiling(vk::ImageTiling::OPTIMAL)
            .usage(desc.usage)
            .sharing_mode(vk::SharingMode::EXCLUSIVE)
            .initial_layout(vk::ImageLayout::UNDEFINED);
        // SAFETY: valid create info; the handle is owned right below.
        let raw = unsafe { device.raw.create_image(&info, None) }.call("vkCreateImage")?;
        let mut image = Self {
            raw,
            view: vk::ImageView::null(),
            desc,
            name: name.to_owned(),
            allocation: None,
            device: device.clone(),
        };
        device.set_name(raw, name);
        // SAFETY: `raw` is a live image of this device.
        let req = unsafe { device.raw.get_image_memory_requirements(raw) };
        let alloc = device.allocate(name, req, MemoryLocation::GpuOnly, false)?;
        // SAFETY: fresh allocation satisfying `req`; bound once.
        unsafe { device.raw.bind_image_memory(raw, alloc.memory(), alloc.offset()) }.call("vkBindImageMemory")?;
        image.allocation = Some(alloc);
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
        // SAFETY: the image is bound; the view is owned by `image` from here.
        image.view = unsafe { device.raw.create_image_view(&view_info, None) }.call("vkCreateImageView")?;
        device.set_name(image.view, &format!("{name} view"));
        Ok(image)
    }

    pub fn byte_size(&self) -> u64 {
        self.desc.extent[0] as u64 * self.desc.extent[1] as u64 * self.desc.layers as u64 * self.desc.texel_size()
    }
}

impl Drop for Image {
    fn drop(&mut self) {
        // SAFETY: the GPU is done with it (frames wait on their fence).
        unsafe {
            if self.view != vk::ImageView::null() {
                self.device.raw.destroy_image_view(self.view, None);
            }
            self.device.raw.destroy_image(self.raw, None);
        }
        if let Some(a) = self.allocation.take() {
            self.device.free(a);
        }
    }
}
