//! A frame on a trace's timeline: its CPU steps, and its passes and
//! dispatches on the GPU track, on the CPU's clock.

use std::borrow::Cow;
use std::sync::atomic::{AtomicU64, Ordering};

use serde_json::json;

use crate::gpu::commands::CommandContext;
use crate::gpu::timestamps::{host_ns, PassTimer};
use crate::gpu::{Device, GpuError};
use crate::trace;

static FRAMES: AtomicU64 = AtomicU64::new(0);

/// The next frame's number: counted over the process, so that frames of
/// renderers that replace each other (a window's rebuilds) stay apart.
pub fn next_frame() -> u64 {
    FRAMES.fetch_add(1, Ordering::Relaxed)
}

/// A CPU span of frame `frame`.
pub fn span(name: &'static str, frame: u64) -> trace::Span {
    trace::span_with(|| (Cow::Borrowed(name), Some(json!({ "frame": frame }))))
}

/// Submits `ctx`'s commands and waits for them as frame `frame`, each step
/// in a span of its own; returns when it was submitted while a trace
/// records (for [`gpu_spans`]).
pub fn submit_and_wait(ctx: &CommandContext, frame: u64) -> Result<Option<u64>, GpuError> {
    let submitted_ns = trace::enabled().then(trace::now_ns);
    {
        let _span = span("submit", frame);
        ctx.submit()?;
    }
    let _span = span("wait", frame);
    ctx.wait()?;
    Ok(submitted_ns)
}

/// Puts one span timed on the GPU, by its two timestamps, on the trace:
/// mapped through calibrated timestamps, and left out without them (with
/// no submission time to align it to).
pub fn calibrated_gpu_span(device: &Device, name: &str, ticks: [u64; 2]) -> Result<(), GpuError> {
    let (Some(period), Some(c)) = (device.timestamp_period_ns, device.calibrate()?) else {
        return Ok(());
    };
    let at = |t| host_ns(t, &c, period, device.timestamp_bits);
    trace::gpu_span(name, at(ticks[0]), at(ticks[1]), None);
    Ok(())
}

/// Puts a frame's GPU spans, as `timer` took them, on the trace. With
/// calibrated timestamps the device's ticks are mapped through a reading
/// of both clocks taken now; without, the frame's first timestamp is put
/// at its submission (`submitted_ns`), which only orders the spans
/// roughly. Call it after the frame's fence was waited for.
pub fn gpu_spans(device: &Device, timer: &PassTimer, frame: u64, submitted_ns: u64) -> Result<(), GpuError> {
    let (Some(period), spans) = (device.timestamp_period_ns, timer.read_ticks()?) else {
        return Ok(());
    };
    let Some(first) = spans.first().map(|s| s.begin) else {
        return Ok(());
    };
    let calibration = device.calibrate()?;
    let bits = device.timestamp_bits;
    let to_host = |ticks: u64| match &calibration {
        Some(c) => host_ns(ticks, c, period, bits),
        None => submitted_ns + (ticks.saturating_sub(first) as f64 * period) as u64,
    };
    if frame == 0 {
        trace::metadata("gpu_clock", || match &calibration {
            Some(c) => json!(format!(
                "VK_EXT_calibrated_timestamps: device ticks mapped to CLOCK_MONOTONIC through readings of \
                 both clocks taken after each frame (max deviation {} ns)",
                c.max_deviation_ns
            )),
            None => json!(
                "aligned at submission: the device has no calibrated timestamps, so each frame's first \
                 GPU timestamp is placed at its vkQueueSubmit"
            ),
        });
        trace::metadata("device", || json!(format!("{} ({})", device.name, device.driver)));
    }
    for s in spans {
        let args = json!({ "frame": frame, "kind": if s.dispatch { "dispatch" } else { "pass" } });
        trace::gpu_span(s.name, to_host(s.begin), to_host(s.end), Some(args));
    }
    Ok(())
}
