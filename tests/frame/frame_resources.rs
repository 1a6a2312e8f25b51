//! The resources a frame is built from, on lavapipe with the validation
//! layer on: buffer writes that do not fit, images whose state travels with
//! them through transitions and copies, and read-backs of every intensity
//! format holding exactly one value per pixel.

use ash::vk;
use projtex::app::{self, RenderJob};
use projtex::gpu::barrier::Access;
use projtex::gpu::commands::CommandContext;
use projtex::gpu::{Buffer, BufferDesc, Device, Image, ImageDesc, Instance};
use projtex::render::settings::IntensityFormat;
use projtex::scene::default_scene::default_scene;
use projtex::shading::ShadingModel;
use projtex::style::Style;

use crate::common::{assert_log_clean, assert_validation_clean};

#[test]
fn oversized_buffer_writes_are_errors() {
    let instance = Instance::new(true).expect("Vulkan with the validation layer");
    let log = instance.log.clone();
    let device = Device::new(instance, None).expect("a device");
    {
        let upload = BufferDesc::new_upload(16, vk::BufferUsageFlags::UNIFORM_BUFFER);
        let mut b = Buffer::new(&device, upload, "sixteen bytes").unwrap();
        b.write(0, &[7; 16]).unwrap();
        b.write(12, &[9; 4]).unwrap();
        for (offset, len) in [(0, 17), (12, 8), (17, 0), (usize::MAX, 2)] {
            let e = b.write(offset, &vec![1; len]).unwrap_err().to_string();
            assert!(e.contains("\"sixteen bytes\""), "{e}");
        }
        assert_eq!(&b.mapped()[..12], &[7; 12], "a failed write changes nothing");
        assert_eq!(&b.mapped()[12..], &[9; 4]);
    }
    drop(device);
    assert_log_clean(&log);
}

#[test]
fn image_state_travels_through_transitions_and_copies() {
    let instance = Instance::new(true).expect("Vulkan with the validation layer");
    let log = instance.log.clone();
    let device = Device::new(instance, None).expect("a device");
    {
        let e = Image::new(
            &device,
            ImageDesc::new_2d(vk::Format::BC1_RGB_UNORM_BLOCK, [4, 4], vk::ImageUsageFlags::SAMPLED),
            "compressed",
        )
        .err()
        .expect("a format without a known texel size is refused");
        assert!(e.to_string().contains("\"compressed\""), "{e}");

        // Sampled only so that it can have a view, as every image does.
        let usage =
            vk::ImageUsageFlags::SAMPLED | vk::ImageUsageFlags::TRANSFER_DST | vk::ImageUsageFlags::TRANSFER_SRC;
        let image = Image::new(&device, ImageDesc::new_2d(vk::Format::R32_UINT, [8, 4], usage), "words").unwrap();
        assert_eq!(image.last_access(), Access::Nothing);
        let whole = Buffer::new(&device, BufferDesc::new_readback(image.byte_size()), "whole").unwrap();
        let corner = Buffer::new(&device, BufferDesc::new_readback(2 * 2 * 4), "corner").unwrap();
        let ctx = CommandContext::new(&device, "state test").unwrap();
        for _ in 0..2 {
            ctx.begin().unwrap();
            ctx.overwrite(&image, Access::TransferWrite);
            let value = vk::ClearColorValue { uint32: [0x1234; 4] };
            let range = [image.desc.subresource_range()];
            // SAFETY: `ctx.cmd` is recording; the image was just moved to
            // TRANSFER_DST layout and lives until the wait below.
            unsafe {
                device.raw.cmd_clear_color_image(
                    ctx.cmd,
                    image.raw,
                    vk::ImageLayout::TRANSFER_DST_OPTIMAL,
                    &value,
                    &range,
                )
            };
            ctx.copy_to_buffer(&image, [0, 0], [8, 4], &whole).unwrap();
            assert_eq!(image.last_access(), Access::TransferRead);
            // A second copy from the same state needs no barrier.
            ctx.copy_to_buffer(&image, [6, 2], [2, 2], &corner).unwrap();
            assert!(
                ctx.copy_to_buffer(&image, [7, 0], [2, 1], &corner).is_err(),
                "outside the image"
            );
            assert!(
                ctx.copy_to_buffer(&image, [0, 0], [4, 4], &corner).is_err(),
                "too big for the buffer"
            );
            ctx.memory_barrier(Access::TransferWrite, Access::HostRead);
            ctx.submit_and_wait().unwrap();
            // The second round starts from TransferRead, not from nothing.
        }
        let words = |b: &Buffer| projtex::render::readback::words(b.mapped()).collect::<Vec<_>>();
        assert_eq!(words(&whole), vec![0x1234; 32]);
        assert_eq!(words(&corner), vec![0x1234; 4]);
    }
    drop(device);
    assert_log_clean(&log);
}

/// Each intensity format, gray and colour (a Gooch-shaded object makes the
/// target RGBA), reads back one value per pixel: not one per byte.
#[test]
fn every_intensity_format_reads_back_one_value_per_pixel() {
    let extent = [48, 32];
    for intensity in [IntensityFormat::Float16, IntensityFormat::Unorm8] {
        for shading in [None, Some(ShadingModel::Gooch)] {
            let mut job = RenderJob {
                validate: true,
                read_gbuffer: true,
                shading,
                ..RenderJob::new(extent)
            };
            job.settings.intensity = intensity;
            let r = app::render_scene(default_scene(), Style::default(), &job).unwrap();
            assert_validation_clean(&r);
            let g = r.gbuffer.as_ref().unwrap();
            let what = format!("{intensity:?}, {shading:?}");
            assert_eq!(g.intensity.len(), 48 * 32, "{what}");
            assert_eq!(g.ids.len(), 48 * 32, "{what}");
            assert_eq!(g.depth.len(), 48 * 32, "{what}");
            assert!(g.intensity.iter().all(|i| (0.0..=1.0).contains(i)), "{what}");
            let covered = g.ids.iter().filter(|&&id| id != 0).count();
            assert!(covered > 100, "{what}: {covered} pixels covered");
        }
    }
}
