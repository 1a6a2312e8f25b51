//! A constructor that fails part way destroys what it made before the
//! failing call: the device's live count and the allocator's report come
//! back to where they were, and the validation layer finds nothing left
//! behind when the device goes. Each failure is injected right before the
//! named Vulkan call (see `error::fault`), so the call itself never runs.

use std::sync::Arc;

use ash::vk;

use super::commands::CommandContext;
use super::error::fault;
use super::pipeline::{set_layout, Binding, DescriptorSets};
use super::swapchain::FrameSlot;
use super::{Buffer, BufferDesc, Device, GpuError, Image, ImageDesc, Instance, ValidationLog};

fn device() -> (Arc<Device>, Arc<ValidationLog>) {
    let instance = Instance::new(true).expect("Vulkan with the validation layer");
    let log = instance.log.clone();
    (Device::new(instance, None).expect("a device"), log)
}

/// Makes `call` fail inside `make` and checks that nothing it made is left.
fn fails_cleanly<T>(device: &Device, call: &'static str, make: impl FnOnce() -> Result<T, GpuError>) {
    let before = (device.live_objects(), device.allocation_report().0);
    fault::fail_next(call);
    let result = make();
    // A call that was never reached leaves the fault armed: disarm it.
    let _ = fault::check(call);
    match result {
        Err(GpuError::Vk { call: failed, .. }) => assert_eq!(failed, call),
        Err(e) => panic!("{call}: failed otherwise: {e}"),
        Ok(_) => panic!("{call} is never made"),
    }
    let after = (device.live_objects(), device.allocation_report().0);
    assert_eq!(after, before, "objects and allocations after {call} failed");
}

fn assert_clean(log: &ValidationLog) {
    let (e, w) = (log.errors(), log.warnings());
    assert!(
        e == 0 && w == 0,
        "{e} error(s), {w} warning(s):\n{}",
        log.messages().join("\n")
    );
}

#[test]
fn images_and_buffers_failing_after_creation_leave_nothing() {
    let (device, log) = device();
    let usage = vk::ImageUsageFlags::SAMPLED | vk::ImageUsageFlags::TRANSFER_DST;
    let desc = ImageDesc::new_2d(vk::Format::R8G8B8A8_UNORM, [16, 8], usage);
    for call in ["vkCreateImage", "vkBindImageMemory", "vkCreateImageView"] {
        fails_cleanly(&device, call, || Image::new(&device, desc, "doomed image"));
    }
    let desc = BufferDesc::new_upload(256, vk::BufferUsageFlags::TRANSFER_SRC);
    for call in ["vkCreateBuffer", "vkBindBufferMemory"] {
        fails_cleanly(&device, call, || Buffer::new(&device, desc, "doomed buffer"));
    }
    // The same constructors, not failing, still make what they made.
    let made = (device.live_objects(), device.allocation_report().0);
    let image = Image::new(&device, ImageDesc::new_2d(vk::Format::R8_UNORM, [4, 4], usage), "kept").unwrap();
    assert_eq!(device.live_objects(), made.0 + 2, "an image and its view");
    drop(image);
    assert_eq!((device.live_objects(), device.allocation_report().0), made);
    drop(device);
    assert_clean(&log);
}

#[test]
fn command_contexts_and_frame_slots_failing_part_way_leave_nothing() {
    let (device, log) = device();
    for call in ["vkCreateCommandPool", "vkAllocateCommandBuffers", "vkCreateFence"] {
        fails_cleanly(&device, call, || CommandContext::new(&device, "doomed context"));
    }
    let mut calls = vec!["vkAllocateCommandBuffers", "vkCreateFence", "vkCreateSemaphore"];
    if device.timestamp_period_ns.is_some() {
        calls.push("vkCreateQueryPool");
    }
    for call in calls {
        fails_cleanly(&device, call, || FrameSlot::new(&device, 0));
    }
    let binding = [Binding::new(
        0,
        vk::DescriptorType::STORAGE_BUFFER,
        vk::ShaderStageFlags::COMPUTE,
    )];
    let layout = set_layout(&device, &binding, "doomed sets' layout").unwrap();
    for call in ["vkCreateDescriptorPool", "vkAllocateDescriptorSets"] {
        fails_cleanly(&device, call, || {
            DescriptorSets::new(&device, &[(&layout, &binding[..])], "doomed sets")
        });
    }
    drop(layout);
    drop(device);
    assert_clean(&log);
}

/// A lost device or exhausted memory at submission is an error naming the
/// call, and the context stays usable for the next submission.
#[test]
fn a_failed_submission_is_an_error_naming_the_call() {
    let (device, log) = device();
    let ctx = CommandContext::new(&device, "submitting context").unwrap();
    for result in [
        vk::Result::ERROR_DEVICE_LOST,
        vk::Result::ERROR_OUT_OF_DEVICE_MEMORY,
        vk::Result::ERROR_OUT_OF_HOST_MEMORY,
    ] {
        ctx.begin().unwrap();
        fault::fail_next_with("vkQueueSubmit", result);
        let e = ctx.submit_and_wait().unwrap_err();
        assert_eq!(e.to_string(), format!("vkQueueSubmit failed: {result}"));
        ctx.begin().unwrap();
        ctx.submit_and_wait().unwrap();
    }
    drop(ctx);
    drop(device);
    assert_clean(&log);
}
