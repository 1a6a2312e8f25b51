//! The step after a frame's passes: copies of its images to the host, and
//! their decoding into one value per pixel. Buffers are sized from each
//! image's format, and decoding goes by that format too, so a format with
//! no known layout is an error rather than a guess.

use std::sync::Arc;

use ash::vk;

use crate::gpu::barrier::Access;
use crate::gpu::commands::CommandContext;
use crate::gpu::{Buffer, BufferDesc, Device, GpuError, Image};

use super::half::f16_to_f32;
use super::targets::{GBufferTargets, ID_FORMAT, PACKED_NORMAL_FORMAT};

/// What to read back after a frame.
#[derive(Clone, Copy, Debug, Default)]
pub struct FrameRequest {
    pub output: bool,
    pub gbuffer: bool,
    /// The enhancement factor per pixel (1 = untouched).
    pub enhance: bool,
}

impl FrameRequest {
    pub fn any(&self) -> bool {
        self.output || self.gbuffer || self.enhance
    }
}

/// The G-buffer as read back: intensity, object id and depth per pixel,
/// row-major from the top-left.
#[derive(Clone, Debug)]
pub struct GBufferReadback {
    pub extent: [u32; 2],
    pub intensity: Vec<f32>,
    pub ids: Vec<u32>,
    pub depth: Vec<f32>,
}

/// The images of a frame that can be read back.
pub struct FrameImages<'a> {
    pub targets: &'a GBufferTargets,
    pub output: &'a Image,
    pub factor: Option<&'a Image>,
}

/// What the host got of one frame.
#[derive(Debug, Default)]
pub struct HostFrame {
    pub image: Option<image::RgbaImage>,
    pub gbuffer: Option<GBufferReadback>,
    pub enhance: Option<Vec<f32>>,
}

/// One host-visible buffer per image a frame can read back, each holding
/// exactly one copy of it.
pub struct Readbacks {
    output: Buffer,
    intensity: Buffer,
    ids: Buffer,
    depth: Buffer,
    factor: Option<Buffer>,
}

fn buffer_for(device: &Arc<Device>, image: &Image) -> Result<Buffer, GpuError> {
    Buffer::new(
        device,
        BufferDesc::new_readback(image.byte_size()),
        &format!("{} readback", image.name),
    )
}

impl Readbacks {
    pub fn new(device: &Arc<Device>, images: &FrameImages) -> Result<Self, GpuError> {
        let t = images.targets;
        Ok(Self {
            output: buffer_for(device, images.output)?,
            intensity: buffer_for(device, t.intensity_image())?,
            ids: buffer_for(device, t.id_image())?,
            depth: buffer_for(device, &t.depth)?,
            factor: images.factor.map(|f| buffer_for(device, f)).transpose()?,
        })
    }

    /// Records the copies `req` asks for after the frame's passes, and
    /// makes them visible to the host.
    pub fn record(&self, ctx: &CommandContext, images: &FrameImages, req: FrameRequest) -> Result<(), GpuError> {
        let t = images.targets;
        let whole = |image: &Image, buffer: &Buffer| ctx.copy_to_buffer(image, [0, 0], image.desc.extent, buffer);
        if req.output {
            whole(images.output, &self.output)?;
        }
        if req.gbuffer {
            whole(t.intensity_image(), &self.intensity)?;
            whole(t.id_image(), &self.ids)?;
            whole(&t.depth, &self.depth)?;
        }
        if req.enhance {
            match (images.factor, &self.factor) {
                (Some(f), Some(b)) => whole(f, b)?,
                _ => return Err(GpuError::Misuse("the frame has no enhancement factor")),
            }
        }
        if req.any() {
            ctx.memory_barrier(Access::TransferWrite, Access::HostRead);
        }
        Ok(())
    }

    /// Decodes what [`Readbacks::record`] copied, once the frame has been
    /// waited for.
    pub fn read(&self, images: &FrameImages, req: FrameRequest) -> Result<HostFrame, GpuError> {
        let t = images.targets;
        let [w, h] = t.extent;
        let pixels = w as usize * h as usize;
        let per_pixel = |values: usize, image: &Image| {
            if values == pixels {
                Ok(())
            } else {
                Err(GpuError::ReadbackSize {
                    image: image.name.clone(),
                    values: values as u64,
                    extent: [w, h],
                })
            }
        };
        let mut frame = HostFrame::default();
        // The output and the factor are the output's size; the targets
        // are `stride` times that with supersampling.
        let [ow, oh] = t.output;
        if req.output {
            let bytes = self.output.mapped().to_vec();
            let n = bytes.len();
            let img = image::RgbaImage::from_raw(ow, oh, bytes);
            // One value is one RGBA8 texel here.
            frame.image = Some(img.ok_or_else(|| GpuError::ReadbackSize {
                image: self.output.name().to_owned(),
                values: n as u64 / 4,
                extent: [ow, oh],
            })?);
        }
        if req.gbuffer {
            let g = GBufferReadback {
                extent: t.extent,
                intensity: decode_intensity(t.intensity_image().desc.format, self.intensity.mapped())?,
                ids: decode_ids(t.id_image().desc.format, self.ids.mapped())?,
                depth: words(self.depth.mapped()).map(f32::from_bits).collect(),
            };
            per_pixel(g.intensity.len(), t.intensity_image())?;
            per_pixel(g.ids.len(), t.id_image())?;
            per_pixel(g.depth.len(), &t.depth)?;
            frame.gbuffer = Some(g);
        }
        if let (true, Some(b), Some(f)) = (req.enhance, &self.factor, images.factor) {
            let factor: Vec<f32> = words(b.mapped()).map(f32::from_bits).collect();
            if factor.len() != ow as usize * oh as usize {
                return Err(GpuError::ReadbackSize {
                    image: f.name.clone(),
                    values: factor.len() as u64,
                    extent: [ow, oh],
                });
            }
            frame.enhance = Some(factor);
        }
        Ok(frame)
    }
}

/// 32-bit little-endian words.
pub fn words(bytes: &[u8]) -> impl Iterator<Item = u32> + '_ {
    bytes
        .chunks_exact(4)
        .map(|c| u32::from_le_bytes([c[0], c[1], c[2], c[3]]))
}

/// The object id per pixel, from the id target or the packed one (its x).
pub fn decode_ids(format: vk::Format, bytes: &[u8]) -> Result<Vec<u32>, GpuError> {
    match format {
        ID_FORMAT => Ok(words(bytes).collect()),
        PACKED_NORMAL_FORMAT => Ok(words(bytes).step_by(4).collect()),
        format => Err(GpuError::UnknownFormat {
            what: "id decoding",
            format,
        }),
    }
}

/// The intensity target's value per pixel. Colour targets give their red
/// channel: gray objects have r = g = b, and only those are compared with
/// the reference. The packed target holds it as the high half of z.
pub fn decode_intensity(format: vk::Format, bytes: &[u8]) -> Result<Vec<f32>, GpuError> {
    let unorm8 = |c: &[u8]| c[0] as f32 / 255.0;
    let half = |c: &[u8]| f16_to_f32(u16::from_le_bytes([c[0], c[1]]));
    Ok(match format {
        vk::Format::R8_UNORM => bytes.chunks_exact(1).map(unorm8).collect(),
        vk::Format::R8G8B8A8_UNORM => bytes.chunks_exact(4).map(unorm8).collect(),
        vk::Format::R16_SFLOAT => bytes.chunks_exact(2).map(half).collect(),
        vk::Format::R16G16B16A16_SFLOAT => bytes.chunks_exact(8).map(half).collect(),
        PACKED_NORMAL_FORMAT => bytes.chunks_exact(16).map(|c| half(&c[10..12])).collect(),
        format => {
            return Err(GpuError::UnknownFormat {
                what: "intensity decoding",
                format,
            })
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::gpu::ImageDesc;
    use crate::render::settings::IntensityFormat;
    use crate::render::targets::intensity_format;

    /// The read-back of every intensity target holds w·h texels of the
    /// format's size, and decodes to exactly one value per pixel.
    #[test]
    fn intensity_readbacks_hold_one_texel_per_pixel() {
        let extent = [7, 5];
        let pixels = 35;
        for (f, color, bytes_per_texel) in [
            (IntensityFormat::Float16, false, 2),
            (IntensityFormat::Float16, true, 8),
            (IntensityFormat::Unorm8, false, 1),
            (IntensityFormat::Unorm8, true, 4),
        ] {
            let format = intensity_format(f, color);
            let desc = ImageDesc::new_2d(format, extent, vk::ImageUsageFlags::TRANSFER_SRC);
            let size = desc.byte_size().unwrap();
            assert_eq!(size, pixels * bytes_per_texel, "{f:?}, colour {color}");
            let decoded = decode_intensity(format, &vec![0u8; size as usize]).unwrap();
            assert_eq!(decoded.len(), pixels as usize, "{f:?}, colour {color}");
        }
    }

    #[test]
    fn colour_intensity_decodes_the_red_channel() {
        let rgba8 = [255, 0, 0, 255, 51, 255, 255, 255];
        assert_eq!(
            decode_intensity(vk::Format::R8G8B8A8_UNORM, &rgba8).unwrap(),
            [1.0, 0.2]
        );
        // 1.0 and 0.5 in red, 2.0 elsewhere.
        let h = |v: u16| v.to_le_bytes();
        let rgba16: Vec<u8> = [0x3c00, 0x4000, 0x4000, 0x4000, 0x3800, 0x4000, 0x4000, 0x4000]
            .iter()
            .flat_map(|&v| h(v))
            .collect();
        assert_eq!(
            decode_intensity(vk::Format::R16G16B16A16_SFLOAT, &rgba16).unwrap(),
            [1.0, 0.5]
        );
    }

    #[test]
    fn packed_texels_decode_id_and_intensity() {
        // id 7, normal halves, z = (n.z, intensity 0.5), depth bits.
        let texel: Vec<u8> = [7u32, 0x3c00_3c00, 0x3800_0000, 0.25f32.to_bits()]
            .iter()
            .flat_map(|w| w.to_le_bytes())
            .collect();
        assert_eq!(decode_ids(PACKED_NORMAL_FORMAT, &texel).unwrap(), [7]);
        assert_eq!(decode_intensity(PACKED_NORMAL_FORMAT, &texel).unwrap(), [0.5]);
    }

    #[test]
    fn an_unknown_intensity_format_is_an_error() {
        assert!(decode_intensity(vk::Format::R32_UINT, &[0; 16]).is_err());
    }
}
