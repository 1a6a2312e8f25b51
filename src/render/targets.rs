//! The G-buffer's render targets. The normal target exists only when the
//! enhancement pass looks at normals.

use std::sync::Arc;

use ash::vk;

use crate::gpu::{Device, GpuError, Image, ImageDesc};

pub const INTENSITY_FORMAT: vk::Format = vk::Format::R16_SFLOAT;
pub const NORMAL_FORMAT: vk::Format = vk::Format::R16G16B16A16_SFLOAT;
pub const ID_FORMAT: vk::Format = vk::Format::R32_UINT;
pub const DEPTH_FORMAT: vk::Format = vk::Format::D32_SFLOAT;

pub struct GBufferTargets {
    pub intensity: Image,
    pub normal: Option<Image>,
    pub id: Image,
    pub depth: Image,
    pub extent: [u32; 2],
}

impl GBufferTargets {
    pub fn new(device: &Arc<Device>, extent: [u32; 2], normals: bool) -> Result<Self, GpuError> {
        check_format(
            device,
            DEPTH_FORMAT,
            vk::FormatFeatureFlags::DEPTH_STENCIL_ATTACHMENT | vk::FormatFeatureFlags::SAMPLED_IMAGE,
        )?;
        let color = vk::ImageUsageFlags::COLOR_ATTACHMENT | vk::ImageUsageFlags::SAMPLED;
        let readable = color | vk::ImageUsageFlags::TRANSFER_SRC;
        Ok(Self {
            intensity: Image::new(
                device,
                ImageDesc::new_2d(INTENSITY_FORMAT, extent, readable),
                "gbuffer intensity",
            )?,
            normal: if normals {
                Some(Image::new(
                    device,
                    ImageDesc::new_2d(NORMAL_FORMAT, extent, color),
                    "gbuffer normal",
                )?)
            } else {
                None
            },
            id: Image::new(
                device,
                ImageDesc::new_2d(ID_FORMAT, extent, readable),
                "gbuffer object id",
            )?,
            depth: Image::new(
                device,
                ImageDesc::new_2d(
                    DEPTH_FORMAT,
                    extent,
                    vk::ImageUsageFlags::DEPTH_STENCIL_ATTACHMENT
                        | vk::ImageUsageFlags::SAMPLED
                        | vk::ImageUsageFlags::TRANSFER_SRC,
                ),
                "gbuffer depth",
            )?,
            extent,
        })
    }

    /// Colour targets in attachment order: intensity, [normal], id.
    pub fn colors(&self) -> Vec<&Image> {
        let mut v = vec![&self.intensity];
        if let Some(n) = &self.normal {
            v.push(n);
        }
        v.push(&self.id);
        v
    }
}

pub fn check_format(device: &Device, format: vk::Format, needed: vk::FormatFeatureFlags) -> Result<(), GpuError> {
    // SAFETY: a plain query on a live physical device.
    let props = unsafe {
        device
            .instance
            .raw
            .get_physical_device_format_properties(device.physical, format)
    };
    if props.optimal_tiling_features.contains(needed) {
        Ok(())
    } else {
        Err(GpuError::Unsupported(format!(
            "{} does not support {format:?} with {needed:?}",
            device.name
        )))
    }
}
