//! Projected 2D textures on the GPU (src/projected_texture.rs): ONE 2D
//! texture array, one layer per distinct image, mip-mapped, and a small
//! storage buffer of per-object records indexed by object id. Built only
//! when some object has a texture; the G-buffer's TEXTURE variant binds them.
//!
//! Layer size: every layer is as large as the largest width by the largest
//! height among the scene's images, at most [`MAX_LAYER_SIZE`] each way;
//! an image of another size is resampled to it (a triangle filter). The
//! texture coordinate is normalised, so resampling keeps every image's
//! mapping; only a smaller image is magnified in memory.
//!
//! Mips are made on the CPU, each level a triangle-filtered half of the
//! one above: the same levels on every device (lavapipe and a discrete
//! GPU sample identical data, which the tests rely on), no format needs
//! blit support, and one upload carries everything. A 2048² layer takes
//! tens of milliseconds once, when the renderer is built.

use std::sync::Arc;

use ash::vk;
use image::imageops::FilterType;

use crate::gpu::barrier::Access;
use crate::gpu::commands::CommandContext;
use crate::gpu::handles::Sampler;
use crate::gpu::{Buffer, Device, GpuError, Image, ImageDesc};
use crate::look::Resolved;
use crate::projected_texture::TextureImage;

use super::gpu_types::TextureRecord;
use super::targets::check_format;

pub const FORMAT: vk::Format = vk::Format::R8G8B8A8_UNORM;
/// Largest layer side.
pub const MAX_LAYER_SIZE: u32 = 2048;
/// Distinct images a scene may use (and the device's layer limit).
pub const MAX_LAYERS: u32 = 256;

/// What a scene's textures need: pure, so that tests need no GPU.
#[derive(Clone, Debug, PartialEq)]
pub struct ImagePlan {
    pub size: [u32; 2],
    pub levels: u32,
    /// One per layer, in first-use order.
    pub images: Vec<Arc<TextureImage>>,
    /// Indexed by object id; id 0 (the background) and objects without a
    /// texture have amount 0.
    pub records: Vec<TextureRecord>,
    /// Every image is gray: the intensity target may stay gray.
    pub gray: bool,
}

impl ImagePlan {
    /// `None` when no object has a texture.
    pub fn new(resolved: &Resolved) -> Result<Option<Self>, GpuError> {
        if resolved.features.iter().all(|f| f.texture.is_none()) {
            return Ok(None);
        }
        let mut images: Vec<Arc<TextureImage>> = Vec::new();
        let mut records = vec![TextureRecord::default(); resolved.features.len() + 1];
        for (k, f) in resolved.features.iter().enumerate() {
            let Some(t) = &f.texture else { continue };
            let img = &t.texture.image;
            let layer = match images.iter().position(|i| Arc::ptr_eq(i, img) || i.path == img.path) {
                Some(l) => l,
                None => {
                    images.push(img.clone());
                    images.len() - 1
                }
            };
            let [c, s] = t.rotation(&f.projector);
            records[k + 1] = TextureRecord {
                repeat: t.texture.repeat.map(|r| r as f32),
                amount: t.texture.mix as f32,
                layer: layer as u32,
                rotation: [c as f32, s as f32],
                unused: [0.0; 2],
            };
        }
        if images.len() > MAX_LAYERS as usize {
            return Err(GpuError::Limit {
                what: "distinct texture images",
                limit: MAX_LAYERS.into(),
                asked: images.len() as u64,
            });
        }
        let side = |f: fn(&TextureImage) -> u32| images.iter().map(|i| f(i)).max().unwrap_or(1).min(MAX_LAYER_SIZE);
        let size = [side(|i| i.width), side(|i| i.height)];
        let levels = 32 - size[0].max(size[1]).leading_zeros();
        let gray = images.iter().all(|i| i.gray);
        Ok(Some(Self {
            size,
            levels,
            images,
            records,
            gray,
        }))
    }

    /// Every level of one layer, level 0 first, RGBA8 rows.
    pub fn mip_chain(&self, image: &TextureImage) -> Vec<Vec<u8>> {
        let [w, h] = self.size;
        let src = image::RgbaImage::from_raw(image.width, image.height, image.rgba.clone())
            .expect("a decoded image holds width × height RGBA texels");
        let mut level = if [image.width, image.height] == [w, h] {
            src
        } else {
            image::imageops::resize(&src, w, h, FilterType::Triangle)
        };
        let mut out = Vec::with_capacity(self.levels as usize);
        for _ in 1..self.levels {
            let next = image::imageops::resize(
                &level,
                (level.width() / 2).max(1),
                (level.height() / 2).max(1),
                FilterType::Triangle,
            );
            out.push(std::mem::replace(&mut level, next).into_raw());
        }
        out.push(level.into_raw());
        out
    }

    /// Side lengths of mip level `k`.
    pub fn level_size(&self, k: u32) -> [u32; 2] {
        self.size.map(|s| (s >> k).max(1))
    }
}

pub struct ImageArray {
    pub image: Image,
    pub sampler: Sampler,
    /// [`TextureRecord`]s by object id.
    pub records: Buffer,
}

impl ImageArray {
    /// Creates the array and uploads every level of every layer at once.
    pub fn new(device: &Arc<Device>, ctx: &CommandContext, plan: &ImagePlan) -> Result<Self, GpuError> {
        check_format(device, FORMAT, vk::FormatFeatureFlags::SAMPLED_IMAGE_FILTER_LINEAR)?;
        let layers = plan.images.len() as u32;
        let max = device.properties.limits.max_image_array_layers;
        if layers > max {
            return Err(GpuError::DeviceLimit {
                what: "texture array layers",
                limit: max.into(),
                asked: layers.into(),
            });
        }
        let image = Image::new(
            device,
            ImageDesc {
                mip_levels: plan.levels,
                ..ImageDesc::new_2d_array(
                    FORMAT,
                    plan.size,
                    layers,
                    vk::ImageUsageFlags::SAMPLED | vk::ImageUsageFlags::TRANSFER_DST,
                )
            },
            "projected texture array",
        )?;
        let info = vk::SamplerCreateInfo::default()
            .mag_filter(vk::Filter::LINEAR)
            .min_filter(vk::Filter::LINEAR)
            .mipmap_mode(vk::SamplerMipmapMode::LINEAR)
            .address_mode_u(vk::SamplerAddressMode::REPEAT)
            .address_mode_v(vk::SamplerAddressMode::REPEAT)
            .address_mode_w(vk::SamplerAddressMode::CLAMP_TO_EDGE)
            .max_lod(plan.levels as f32);
        // SAFETY: valid create info of plain values.
        let sampler = unsafe { Sampler::create(device, &info, "projected texture sampler") }?;
        // Level by level, each level's layers one after another: one copy
        // region per level covers every layer.
        let chains: Vec<Vec<Vec<u8>>> = plan.images.iter().map(|i| plan.mip_chain(i)).collect();
        let mut bytes = Vec::new();
        let mut regions = Vec::new();
        for k in 0..plan.levels {
            let [w, h] = plan.level_size(k);
            regions.push(
                vk::BufferImageCopy::default()
                    .buffer_offset(bytes.len() as u64)
                    .image_subresource(
                        vk::ImageSubresourceLayers::default()
                            .aspect_mask(vk::ImageAspectFlags::COLOR)
                            .mip_level(k)
                            .base_array_layer(0)
                            .layer_count(layers),
                    )
                    .image_extent(vk::Extent3D {
                        width: w,
                        height: h,
                        depth: 1,
                    }),
            );
            for chain in &chains {
                bytes.extend_from_slice(&chain[k as usize]);
            }
        }
        let staging = Buffer::with_data(
            device,
            &bytes,
            vk::BufferUsageFlags::TRANSFER_SRC,
            "projected texture staging",
        )?;
        ctx.begin()?;
        ctx.transition(&image, Access::TransferWrite);
        // SAFETY: the image is in TRANSFER_DST layout; every region lies
        // inside the staging buffer (built above from the same sizes) and
        // inside its mip level.
        unsafe {
            device.raw.cmd_copy_buffer_to_image(
                ctx.cmd,
                staging.raw,
                image.raw,
                vk::ImageLayout::TRANSFER_DST_OPTIMAL,
                &regions,
            )
        };
        ctx.transition(&image, Access::FragmentSampled);
        ctx.submit_and_wait()?;
        let records = Buffer::with_data(
            device,
            bytemuck::cast_slice(&plan.records),
            vk::BufferUsageFlags::STORAGE_BUFFER,
            "projected texture records",
        )?;
        Ok(Self {
            image,
            sampler,
            records,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::Path;

    fn img(name: &str, w: u32, h: u32, rgb: [u8; 3]) -> Arc<TextureImage> {
        let i = image::RgbaImage::from_pixel(w, h, image::Rgba([rgb[0], rgb[1], rgb[2], 255]));
        Arc::new(TextureImage::from_rgba(Path::new(name), i))
    }

    #[test]
    fn layers_share_the_largest_size_and_carry_full_mip_chains() {
        let (a, b) = (img("a.png", 64, 16, [9, 9, 9]), img("b.png", 8, 100, [9, 9, 9]));
        let plan = ImagePlan {
            size: [64, 100],
            levels: 7,
            images: vec![a.clone(), b.clone()],
            records: vec![],
            gray: true,
        };
        let chain = plan.mip_chain(&b);
        assert_eq!(chain.len(), 7);
        for (k, level) in chain.iter().enumerate() {
            let [w, h] = plan.level_size(k as u32);
            assert_eq!(level.len(), (w * h * 4) as usize, "level {k}");
            // A flat image stays flat through resampling.
            assert!(level.chunks(4).all(|p| p == [9, 9, 9, 255]));
        }
        assert_eq!(plan.level_size(6), [1, 1]);
    }
}
