//! The G-buffer's render targets. The normal target exists only when the
//! enhancement pass looks at normals. Packed (the run form of the
//! enhancement), it also holds the id, the depth's bits and, where the
//! intensity is one half float, the intensity: then it is the only colour
//! target, and the separate id and intensity targets do not exist.

use std::sync::Arc;

use ash::vk;

use crate::gpu::{Device, GpuError, Image, ImageDesc};

use super::settings::{sample_layout, IntensityFormat};

pub const NORMAL_FORMAT: vk::Format = vk::Format::R16G16B16A16_SFLOAT;
/// The packed target: x the id, y the normal's x and y as halves, z the
/// normal's z and the intensity as halves (low, high), w the depth's bits
/// (shaders/gbuffer.frag, `PACKED_NORMALS`).
pub const PACKED_NORMAL_FORMAT: vk::Format = vk::Format::R32G32B32A32_UINT;

/// What the normal target holds, where edges need one.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum NormalTarget {
    /// The normal alone (RGBA16F).
    Float16,
    /// Everything the edge test reads of a pixel in one texel, so that it
    /// fetches each neighbour once (the run form of the enhancement).
    Packed,
}
pub const ID_FORMAT: vk::Format = vk::Format::R32_UINT;
pub const DEPTH_FORMAT: vk::Format = vk::Format::D32_SFLOAT;

/// The intensity target's format: one channel, or RGBA when some object
/// is shaded in colour (Gooch).
pub fn intensity_format(f: IntensityFormat, color: bool) -> vk::Format {
    match (f, color) {
        (IntensityFormat::Float16, false) => vk::Format::R16_SFLOAT,
        (IntensityFormat::Float16, true) => vk::Format::R16G16B16A16_SFLOAT,
        (IntensityFormat::Unorm8, false) => vk::Format::R8_UNORM,
        (IntensityFormat::Unorm8, true) => vk::Format::R8G8B8A8_UNORM,
    }
}

/// The formats of the colour targets [`GBufferTargets::new`] makes (`None`:
/// not made); depth is always [`DEPTH_FORMAT`].
struct TargetFormats {
    intensity: Option<vk::Format>,
    normal: Option<vk::Format>,
    id: Option<vk::Format>,
}

impl TargetFormats {
    fn of(normals: Option<NormalTarget>, intensity: IntensityFormat, color: bool) -> Self {
        let packed = normals == Some(NormalTarget::Packed);
        // A colour or 8-bit intensity does not fit the packed target's half.
        let packed_intensity = packed && !color && intensity == IntensityFormat::Float16;
        Self {
            intensity: (!packed_intensity).then(|| intensity_format(intensity, color)),
            normal: normals.map(|n| match n {
                NormalTarget::Float16 => NORMAL_FORMAT,
                NormalTarget::Packed => PACKED_NORMAL_FORMAT,
            }),
            id: (!packed).then_some(ID_FORMAT),
        }
    }
}

pub struct GBufferTargets {
    /// Absent where the packed normal target holds the intensity.
    pub intensity: Option<Image>,
    pub normal: Option<Image>,
    /// Absent where the packed normal target holds the ids.
    pub id: Option<Image>,
    pub depth: Image,
    /// The targets' size: `output` times `stride`.
    pub extent: [u32; 2],
    /// The image the frame makes.
    pub output: [u32; 2],
    /// Texels per output pixel along each axis (supersampling; odd).
    pub stride: u32,
    pub samples: vk::SampleCountFlags,
}

impl GBufferTargets {
    /// Bytes per sample of the targets [`GBufferTargets::new`] makes with
    /// these arguments (for the estimate before they are made).
    pub fn bytes_per_sample(normals: Option<NormalTarget>, intensity: IntensityFormat, color: bool) -> u64 {
        let f = TargetFormats::of(normals, intensity, color);
        [f.intensity, f.normal, f.id, Some(DEPTH_FORMAT)]
            .into_iter()
            .flatten()
            // Every target format is one `texel_size` knows; the largest
            // texel stands in for one it would not.
            .map(|format| {
                ImageDesc::new_2d(format, [1, 1], vk::ImageUsageFlags::empty())
                    .texel_size()
                    .unwrap_or(16)
            })
            .sum()
    }

    /// Targets for an `output`-sized image with `samples` per pixel (see
    /// [`sample_layout`]).
    pub fn new(
        device: &Arc<Device>,
        output: [u32; 2],
        normals: Option<NormalTarget>,
        intensity: IntensityFormat,
        color: bool,
        samples: u32,
    ) -> Result<Self, GpuError> {
        let (stride, samples) = sample_layout(samples);
        let extent = output.map(|v| v * stride);
        check_format(
            device,
            DEPTH_FORMAT,
            vk::FormatFeatureFlags::DEPTH_STENCIL_ATTACHMENT | vk::FormatFeatureFlags::SAMPLED_IMAGE,
        )?;
        let samples = sample_count(device, samples)?;
        let single = samples == vk::SampleCountFlags::TYPE_1;
        let attachment = vk::ImageUsageFlags::COLOR_ATTACHMENT | vk::ImageUsageFlags::SAMPLED;
        // Multisampled images cannot be copied to buffers.
        let copy = if single {
            vk::ImageUsageFlags::TRANSFER_SRC
        } else {
            vk::ImageUsageFlags::empty()
        };
        let desc = |format, usage| ImageDesc {
            samples,
            ..ImageDesc::new_2d(format, extent, usage)
        };
        let depth_usage = vk::ImageUsageFlags::DEPTH_STENCIL_ATTACHMENT | vk::ImageUsageFlags::SAMPLED | copy;
        let f = TargetFormats::of(normals, intensity, color);
        let image = |format, usage, name| Image::new(device, desc(format, usage), name);
        Ok(Self {
            intensity: f
                .intensity
                .map(|format| {
                    image(
                        format,
                        attachment | copy,
                        // Named apart so that `--json` shows which one a scene got.
                        if color { "gbuffer colour" } else { "gbuffer intensity" },
                    )
                })
                .transpose()?,
            normal: match normals {
                Some(NormalTarget::Float16) => Some(image(NORMAL_FORMAT, attachment, "gbuffer normal")?),
                Some(NormalTarget::Packed) => Some(image(PACKED_NORMAL_FORMAT, attachment | copy, "gbuffer packed")?),
                None => None,
            },
            id: f
                .id
                .map(|format| image(format, attachment | copy, "gbuffer object id"))
                .transpose()?,
            depth: image(DEPTH_FORMAT, depth_usage, "gbuffer depth")?,
            extent,
            output,
            stride,
            samples,
        })
    }

    /// The image that holds the intensity: its own target, or the packed one.
    pub fn intensity_image(&self) -> &Image {
        self.intensity
            .as_ref()
            .or(self.normal.as_ref())
            .expect("a target holds the intensity")
    }

    /// The image that holds the object ids: their own target, or the packed one.
    pub fn id_image(&self) -> &Image {
        self.id
            .as_ref()
            .or(self.normal.as_ref())
            .expect("a target holds the ids")
    }

    /// Whether the intensity target holds colours.
    pub fn color(&self) -> bool {
        self.intensity.as_ref().is_some_and(|i| {
            matches!(
                i.desc.format,
                vk::Format::R16G16B16A16_SFLOAT | vk::Format::R8G8B8A8_UNORM
            )
        })
    }

    /// Whether the normal target is the packed edge target.
    pub fn packed_normals(&self) -> bool {
        self.normal
            .as_ref()
            .is_some_and(|n| n.desc.format == PACKED_NORMAL_FORMAT)
    }

    pub fn multisampled(&self) -> bool {
        self.samples != vk::SampleCountFlags::TYPE_1
    }

    /// Colour targets in attachment order: those of intensity, normal
    /// and id that exist (the shader's output locations, in
    /// shaders/gbuffer.frag, follow the same order).
    pub fn colors(&self) -> Vec<&Image> {
        [&self.intensity, &self.normal, &self.id]
            .into_iter()
            .flatten()
            .collect()
    }

    /// Every target in attachment order: the colours, then depth.
    pub fn attachments(&self) -> Vec<&Image> {
        let mut v = self.colors();
        v.push(&self.depth);
        v
    }
}

/// Checks that every G-buffer format can be rendered and sampled with
/// `samples` samples per pixel.
fn sample_count(device: &Device, samples: u32) -> Result<vk::SampleCountFlags, GpuError> {
    let flag = match samples {
        1 => return Ok(vk::SampleCountFlags::TYPE_1),
        4 => vk::SampleCountFlags::TYPE_4,
        n => {
            return Err(GpuError::Invalid {
                what: "MSAA samples per pixel",
                value: n.into(),
                expected: "1 or 4",
            })
        }
    };
    let l = &device.properties.limits;
    let all = l.framebuffer_color_sample_counts
        & l.framebuffer_depth_sample_counts
        & l.sampled_image_color_sample_counts
        & l.sampled_image_integer_sample_counts
        & l.sampled_image_depth_sample_counts;
    if all.contains(flag) {
        Ok(flag)
    } else {
        Err(GpuError::MissingFeature {
            on: device.name.clone(),
            feature: format!("rendering and sampling {samples}× multisampled G-buffers"),
        })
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
        Err(GpuError::MissingFeature {
            on: device.name.clone(),
            feature: format!("{format:?} with {needed:?}"),
        })
    }
}
