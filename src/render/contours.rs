//! Contour lines' per-object parameters (`"contours"`, docs/beyond/bands.md):
//! a small storage buffer indexed by object id − 1, created and bound only
//! where some object draws contours, so that `ObjectPush` keeps its size
//! and other scenes get neither the buffer nor the shader variant.

use std::sync::Arc;

use ash::vk;

use crate::gpu::{Buffer, Device, GpuError};
use crate::look::{Contours, Resolved};

/// The buffer's name, as `projtex render --json` lists it.
pub const CONTOUR_BUFFER: &str = "contour parameters";

/// `contour_params[k]` in shaders/gbuffer.frag: width in G-buffer pixels
/// (`texels_per_pixel` of them per output pixel, with supersampling),
/// strength; strength 0 draws nothing.
pub fn contour_record(c: Option<Contours>, texels_per_pixel: f32) -> [f32; 2] {
    match c {
        Some(c) => [c.width_px as f32 * texels_per_pixel, c.strength as f32],
        None => [1.0, 0.0],
    }
}

/// Every object's record, or `None` where no object draws contours.
pub fn contour_records(resolved: &Resolved, texels_per_pixel: f32) -> Option<Vec<[f32; 2]>> {
    resolved.features.iter().any(|f| f.contours.is_some()).then(|| {
        resolved
            .features
            .iter()
            .map(|f| contour_record(f.contours, texels_per_pixel))
            .collect()
    })
}

pub struct ContourBuffer {
    pub buffer: Buffer,
    texels_per_pixel: f32,
}

impl ContourBuffer {
    pub fn new(device: &Arc<Device>, records: &[[f32; 2]], texels_per_pixel: f32) -> Result<Self, GpuError> {
        let buffer = Buffer::with_data(
            device,
            bytemuck::cast_slice(records),
            vk::BufferUsageFlags::STORAGE_BUFFER,
            CONTOUR_BUFFER,
        )?;
        Ok(Self {
            buffer,
            texels_per_pixel,
        })
    }

    /// Rewrites object `k`'s record. Every frame waits for its fence, so no
    /// frame in flight reads it.
    pub fn set(&mut self, k: usize, c: Option<Contours>) -> Result<(), GpuError> {
        let record = contour_record(c, self.texels_per_pixel);
        self.buffer
            .write(k * size_of::<[f32; 2]>(), bytemuck::cast_slice(&record))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn records_only_where_some_object_draws_contours() {
        assert_eq!(contour_record(None, 1.0), [1.0, 0.0]);
        let c = Contours {
            width_px: 2.0,
            strength: 0.5,
        };
        assert_eq!(contour_record(Some(c), 1.0), [2.0, 0.5]);
        assert_eq!(contour_record(Some(c), 3.0), [6.0, 0.5]);
        let empty = Resolved {
            features: Vec::new(),
            transfers: Vec::new(),
        };
        assert_eq!(contour_records(&empty, 1.0), None);
    }
}
