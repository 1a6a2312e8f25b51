//! One texture array holding every transfer function that needs a texture,
//! one layer each. Uploaded once; editing a curve re-uploads its layer only.

use std::sync::Arc;

use ash::vk;

use crate::gpu::barrier::Access;
use crate::gpu::commands::CommandContext;
use crate::gpu::handles::Sampler;
use crate::gpu::{Buffer, BufferDesc, Device, GpuError, Image, ImageDesc};

use super::targets::check_format;

pub const FORMAT: vk::Format = vk::Format::R32_SFLOAT;
/// The array's format where some object uses a colour ramp: gray layers
/// then hold their value in r, g and b.
pub const RGBA_FORMAT: vk::Format = vk::Format::R32G32B32A32_SFLOAT;

pub struct TransferArray {
    pub image: Image,
    pub sampler: Sampler,
    pub texels: u32,
    pub layers: u32,
    /// Values per texel: 1, or 4 for RGBA.
    pub channels: u32,
    /// Bytes copied to the image so far: lets tests check that an edit
    /// uploads one layer and nothing else.
    pub bytes_uploaded: u64,
    staging: Buffer,
    device: Arc<Device>,
}

impl TransferArray {
    /// Uploads baked layers, each `texels` long of `channels` (1 or 4)
    /// values a texel.
    pub fn new(
        device: &Arc<Device>,
        ctx: &CommandContext,
        baked: &[Vec<f32>],
        texels: u32,
        channels: u32,
    ) -> Result<Self, GpuError> {
        let format = if channels == 4 { RGBA_FORMAT } else { FORMAT };
        // Linear filtering of 32-bit floats is optional in Vulkan; lavapipe
        // and desktop GPUs have it, and the check makes the failure explicit.
        check_format(device, format, vk::FormatFeatureFlags::SAMPLED_IMAGE_FILTER_LINEAR)?;
        let layers = baked.len() as u32;
        let image = Image::new(
            device,
            ImageDesc::new_2d_array(
                format,
                [texels, 1],
                layers,
                vk::ImageUsageFlags::SAMPLED | vk::ImageUsageFlags::TRANSFER_DST,
            ),
            if channels == 4 {
                "transfer function array (rgba)"
            } else {
                "transfer function array"
            },
        )?;
        let info = vk::SamplerCreateInfo::default()
            .mag_filter(vk::Filter::LINEAR)
            .min_filter(vk::Filter::LINEAR)
            .mipmap_mode(vk::SamplerMipmapMode::NEAREST)
            .address_mode_u(vk::SamplerAddressMode::CLAMP_TO_EDGE)
            .address_mode_v(vk::SamplerAddressMode::CLAMP_TO_EDGE)
            .address_mode_w(vk::SamplerAddressMode::CLAMP_TO_EDGE)
            .max_lod(0.0);
        // SAFETY: valid create info of plain values.
        let sampler = unsafe { Sampler::create(device, &info, "transfer function sampler") }?;
        let staging = Buffer::new(
            device,
            BufferDesc::new_upload(
                texels as u64 * layers as u64 * channels as u64 * 4,
                vk::BufferUsageFlags::TRANSFER_SRC,
            ),
            "transfer function staging",
        )?;
        let mut array = Self {
            image,
            sampler,
            texels,
            layers,
            channels,
            bytes_uploaded: 0,
            staging,
            device: device.clone(),
        };
        for (k, data) in baked.iter().enumerate() {
            array.stage_layer(k as u32, data)?;
        }
        array.upload(ctx, 0..layers)?;
        Ok(array)
    }

    fn stage_layer(&mut self, layer: u32, data: &[f32]) -> Result<(), GpuError> {
        let values = (self.texels * self.channels) as usize;
        if layer >= self.layers {
            return Err(GpuError::OutOfRange {
                what: "transfer layer",
                index: layer.into(),
                count: self.layers.into(),
            });
        }
        if data.len() != values {
            return Err(GpuError::WrongLength {
                what: "a transfer layer",
                len: data.len() as u64,
                expected: values as u64,
            });
        }
        self.staging
            .write(layer as usize * values * 4, bytemuck::cast_slice(data))
    }

    /// Replaces one layer and uploads that layer alone.
    pub fn update_layer(&mut self, ctx: &CommandContext, layer: u32, data: &[f32]) -> Result<(), GpuError> {
        self.stage_layer(layer, data)?;
        self.upload(ctx, layer..layer + 1)
    }

    /// A failed submission needs nothing undone: after an update the image
    /// is still fragment-sampled, as recorded, and a failed first upload
    /// drops the array.
    fn upload(&mut self, ctx: &CommandContext, layers: std::ops::Range<u32>) -> Result<(), GpuError> {
        ctx.begin()?;
        ctx.transition(&self.image, Access::TransferWrite);
        let region = [vk::BufferImageCopy::default()
            .buffer_offset((layers.start * self.texels * self.channels * 4) as u64)
            .image_subresource(
                vk::ImageSubresourceLayers::default()
                    .aspect_mask(vk::ImageAspectFlags::COLOR)
                    .base_array_layer(layers.start)
                    .layer_count(layers.len() as u32),
            )
            .image_extent(vk::Extent3D {
                width: self.texels,
                height: 1,
                depth: 1,
            })];
        // SAFETY: the image is in TRANSFER_DST layout; the region lies inside
        // both the staging buffer and the image.
        unsafe {
            self.device.raw.cmd_copy_buffer_to_image(
                ctx.cmd,
                self.staging.raw,
                self.image.raw,
                vk::ImageLayout::TRANSFER_DST_OPTIMAL,
                &region,
            )
        };
        ctx.transition(&self.image, Access::FragmentSampled);
        ctx.submit_and_wait()?;
        self.bytes_uploaded += layers.len() as u64 * self.texels as u64 * self.channels as u64 * 4;
        Ok(())
    }
}
