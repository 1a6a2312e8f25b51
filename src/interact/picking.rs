//! Picking: the object under a pixel comes from the G-buffer's object-id
//! target of the last frame (a 1×1 copy to the host), not from a CPU ray
//! cast, so it agrees with what is on screen to the pixel: hidden objects,
//! clipping and sub-pixel parts included.

use glam::DVec2;

use crate::gpu::GpuError;
use crate::render::Renderer;

/// The pixel that contains a position (pixel centres at whole values);
/// `None` outside the image.
pub fn pixel_at(size: [u32; 2], pos: DVec2) -> Option<[u32; 2]> {
    let x = (pos.x + 0.5).floor();
    let y = (pos.y + 0.5).floor();
    let inside = |v: f64, n: u32| v.is_finite() && v >= 0.0 && v < n as f64;
    (inside(x, size[0]) && inside(y, size[1])).then_some([x as u32, y as u32])
}

/// An id read from the object-id target: 0 is empty canvas.
pub fn object_of(id: u32) -> Option<u32> {
    (id != 0).then_some(id)
}

/// The object id under `pos` in the renderer's last frame; `None` for empty
/// canvas and for positions outside the image.
pub fn pick(renderer: &mut Renderer, pos: DVec2) -> Result<Option<u32>, GpuError> {
    let Some(px) = pixel_at(renderer.settings().extent, pos) else {
        return Ok(None);
    };
    let ids = renderer.read_object_ids(px, [1, 1])?;
    Ok(object_of(ids[0]))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn positions_map_to_the_pixel_whose_centre_is_nearest() {
        let s = [10, 5];
        assert_eq!(pixel_at(s, DVec2::new(0.0, 0.0)), Some([0, 0]));
        assert_eq!(pixel_at(s, DVec2::new(-0.5, 0.0)), Some([0, 0]));
        assert_eq!(pixel_at(s, DVec2::new(-0.51, 0.0)), None);
        assert_eq!(pixel_at(s, DVec2::new(3.49, 2.5)), Some([3, 3]));
        assert_eq!(pixel_at(s, DVec2::new(9.49, 4.49)), Some([9, 4]));
        assert_eq!(pixel_at(s, DVec2::new(9.5, 0.0)), None);
        assert_eq!(pixel_at(s, DVec2::new(f64::NAN, 0.0)), None);
        assert_eq!(object_of(0), None);
        assert_eq!(object_of(7), Some(7));
    }
}
