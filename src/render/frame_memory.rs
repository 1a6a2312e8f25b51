//! What a renderer will allocate, estimated before anything is, so that a
//! frame that does not fit is refused with its size and the memory it
//! needs (see `gpu::memory`) instead of failing part way through setup.

use super::settings::{sample_layout, RenderSettings};
use crate::gpu::memory::shown;
use crate::gpu::{Device, GpuError};
use crate::look::Resolved;
use crate::scene::Scene;

/// Bytes a frame of `size` with `samples` per pixel allocates at most:
/// the G-buffer's colour targets (up to 16 + 8 + 4 bytes a sample) and
/// depth (4), per output pixel the output, the read-back, the factor and
/// two blur images (4 each).
pub fn frame_bytes(size: [u32; 2], samples: u32) -> u64 {
    target_bytes(size, samples, 32)
}

/// Bytes of the targets of a frame of `size` with `samples` per pixel whose
/// G-buffer holds `bytes_per_sample`, and per output pixel the output, its
/// read-back, and the enhancement's factor and two blur images.
fn target_bytes(size: [u32; 2], samples: u32, bytes_per_sample: u64) -> u64 {
    let (stride, msaa) = sample_layout(samples);
    let pixels = size[0] as u64 * size[1] as u64;
    pixels * (stride as u64 * stride as u64) * msaa as u64 * bytes_per_sample + pixels * 20
}

/// The parts of a renderer's memory, in bytes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct FrameMemory {
    pub targets: u64,
    /// Vertex and index buffers, and their staging copies.
    pub geometry: u64,
    /// The transfer array (RGBA f32 texels, the most it holds), staged.
    pub transfer: u64,
}

impl FrameMemory {
    /// A renderer for `settings` whose G-buffer targets hold
    /// `bytes_per_sample` (see `GBufferTargets::bytes_per_sample`).
    pub fn estimate(
        scene: &Scene,
        resolved: &Resolved,
        transfer_texels: u32,
        settings: &RenderSettings,
        bytes_per_sample: u64,
    ) -> Self {
        let vertices = scene.positions.len() as u64 * (12 + 12);
        let indices = scene.indices.len() as u64 * 4;
        let layers = resolved.transfers.len() as u64;
        Self {
            targets: target_bytes(settings.extent, settings.samples, bytes_per_sample),
            geometry: 2 * (vertices + indices),
            transfer: 2 * layers * transfer_texels as u64 * 16,
        }
    }

    pub fn total(&self) -> u64 {
        self.targets + self.geometry + self.transfer
    }

    /// Refuses the frame when it does not fit in what the device has free.
    pub fn check(&self, device: &Device, settings: &RenderSettings) -> Result<(), GpuError> {
        let [w, h] = settings.extent;
        let samples = settings.samples;
        device.check_fits(
            &format!(
                "a {w}×{h} frame with {samples} sample{} per pixel (targets {}, geometry {}, transfer functions {})",
                if samples == 1 { "" } else { "s" },
                shown(self.targets),
                shown(self.geometry),
                shown(self.transfer)
            ),
            self.total(),
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn frame_bytes_grow_with_pixels_and_samples() {
        assert_eq!(frame_bytes([10, 10], 1), 100 * 32 + 100 * 20);
        assert_eq!(frame_bytes([10, 10], 9), 100 * 9 * 32 + 100 * 20);
        assert_eq!(frame_bytes([10, 10], 36), 100 * 36 * 32 + 100 * 20);
    }
}
