//! Camera control for direct manipulation (orbit, pan, zoom, fit) and the
//! maps between pixels and world space that every gesture uses.
//!
//! Pixel positions are f64 image coordinates from the top-left whose whole
//! values sit at pixel *centres*: position (3, 4) is the centre of pixel
//! (3, 4), as in [`Camera::unproject`]. A window that reports the cursor in
//! [0, width) subtracts 0.5 from each coordinate.

use glam::{DQuat, DVec2, DVec3, DVec4};

use crate::camera::{Camera, Projection};
use crate::scene::Scene;

/// A world-space ray; `dir` has unit length.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ray {
    pub origin: DVec3,
    pub dir: DVec3,
}

impl Ray {
    pub fn at(&self, t: f64) -> DVec3 {
        self.origin + self.dir * t
    }
}

fn aspect(size: [u32; 2]) -> f64 {
    size[0] as f64 / size[1].max(1) as f64
}

/// The ray from the eye through a pixel position.
pub fn pixel_ray(cam: &Camera, size: [u32; 2], pos: DVec2) -> Ray {
    // Relative to the eye, so that a scene far from the world origin keeps
    // its precision; the near plane is at depth 1 (reverse) or 0 (standard).
    let inv = cam.view_projection(cam.eye, aspect(size)).inverse();
    let ndc_x = (pos.x + 0.5) / size[0] as f64 * 2.0 - 1.0;
    let ndc_y = (pos.y + 0.5) / size[1] as f64 * 2.0 - 1.0;
    let near_depth = match cam.depth {
        crate::camera::DepthConvention::Reverse => 1.0,
        crate::camera::DepthConvention::Standard => 0.0,
    };
    let p = inv * DVec4::new(ndc_x, ndc_y, near_depth, 1.0);
    let on_near = p.truncate() / p.w;
    if cam.is_orthographic() {
        // Parallel rays, from the near plane (which may lie behind the eye).
        return Ray {
            origin: cam.eye + on_near,
            dir: cam.basis().2,
        };
    }
    Ray {
        origin: cam.eye,
        dir: on_near.normalize(),
    }
}

/// The pixel position of a world point; `None` at or behind the eye.
pub fn project(cam: &Camera, size: [u32; 2], world: DVec3) -> Option<DVec2> {
    let clip = cam.view_projection(cam.eye, aspect(size)) * (world - cam.eye).extend(1.0);
    if clip.w.is_nan() || clip.w <= 0.0 {
        return None;
    }
    let ndc = DVec2::new(clip.x, clip.y) / clip.w;
    Some(DVec2::new(
        (ndc.x + 1.0) * 0.5 * size[0] as f64 - 0.5,
        (ndc.y + 1.0) * 0.5 * size[1] as f64 - 0.5,
    ))
}

/// The camera's right and up vectors (unit, orthogonal to the view).
pub fn screen_axes(cam: &Camera) -> (DVec3, DVec3) {
    let (right, up, _) = cam.basis();
    (right, up)
}

/// Turns the eye about the target: `yaw` about the camera's up axis,
/// `pitch` about its right axis (radians; positive pitch raises the eye).
/// The view never passes over a pole: it stays 1° away from `up`.
pub fn orbit(cam: &Camera, yaw: f64, pitch: f64) -> Camera {
    let up = cam.up.normalize_or(DVec3::Y);
    let offset = cam.eye - cam.target;
    let dist = offset.length();
    let mut dir = DQuat::from_axis_angle(up, yaw) * (offset / dist);
    let polar = dir.dot(up).clamp(-1.0, 1.0).acos();
    let limit = 1f64.to_radians();
    let new_polar = (polar - pitch).clamp(limit, std::f64::consts::PI - limit);
    // Positive turns about dir × up lift dir towards up.
    let axis = dir.cross(up).normalize_or(DVec3::X);
    dir = DQuat::from_axis_angle(axis, polar - new_polar) * dir;
    Camera {
        eye: cam.target + dir.normalize() * dist,
        ..*cam
    }
}

/// Moves eye and target in the view plane so that points at the target's
/// depth follow the cursor by `delta` pixels.
pub fn pan(cam: &Camera, size: [u32; 2], delta: DVec2) -> Camera {
    let per_pixel = cam.frame_height() / size[1].max(1) as f64;
    let (right, up) = screen_axes(cam);
    let shift = (up * delta.y - right * delta.x) * per_pixel;
    Camera {
        eye: cam.eye + shift,
        target: cam.target + shift,
        ..*cam
    }
}

/// Moves the eye towards the target: `factor` 2 halves the distance (an
/// orthographic view halves its height and keeps the eye).
pub fn zoom(cam: &Camera, factor: f64) -> Camera {
    let factor = if factor.is_finite() && factor > 0.0 {
        factor
    } else {
        1.0
    };
    if let Projection::Orthographic { height } = cam.projection {
        return Camera {
            projection: Projection::Orthographic {
                height: height / factor,
            },
            ..*cam
        };
    }
    Camera {
        eye: cam.target + (cam.eye - cam.target) / factor,
        ..*cam
    }
}

/// Keeps the view direction and fits the distance and centre to the
/// corners of every shown object's oriented box (the default view's rule).
pub fn fit(scene: &Scene, shown: &[bool], cam: &Camera, size: [u32; 2]) -> Camera {
    let corners: Vec<DVec3> = scene
        .objects
        .iter()
        .zip(shown.iter().chain(std::iter::repeat(&true)))
        .filter(|(_, &s)| s)
        .flat_map(|(o, _)| o.obb.corners())
        .collect();
    let mut c = cam.fit_points(&corners, aspect(size));
    c.depth = cam.depth;
    c
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::camera::{DepthConvention, Orbit};

    fn cam() -> Camera {
        Camera::framing(DVec3::new(1e4, 2.0, -3.0), 2.0, DVec3::Z, 4.0 / 3.0, Orbit::default())
    }

    #[test]
    fn project_and_pixel_ray_are_inverse() {
        for depth in [DepthConvention::Reverse, DepthConvention::Standard] {
            let c = Camera { depth, ..cam() };
            let size = [640, 480];
            for pos in [DVec2::new(0.0, 0.0), DVec2::new(320.3, 100.7), DVec2::new(639.0, 479.0)] {
                let ray = pixel_ray(&c, size, pos);
                for t in [c.near * 1.5, 3.0, 10.0] {
                    let back = project(&c, size, ray.at(t)).unwrap();
                    assert!((back - pos).length() < 1e-6, "{depth:?} {pos:?} at {t}: {back:?}");
                }
            }
            // Behind the eye there is no pixel.
            let behind = c.eye + (c.eye - c.target);
            assert!(project(&c, size, behind).is_none());
        }
    }

    #[test]
    fn the_target_is_at_the_image_centre() {
        let c = cam();
        let p = project(&c, [640, 480], c.target).unwrap();
        assert!((p - DVec2::new(319.5, 239.5)).length() < 1e-6, "{p:?}");
    }

    #[test]
    fn orbit_keeps_distance_and_stops_short_of_the_pole() {
        let c = cam();
        let d0 = (c.eye - c.target).length();
        let o = orbit(&c, 0.7, 0.3);
        assert!(((o.eye - o.target).length() - d0).abs() < 1e-9);
        assert_eq!(o.target, c.target);
        let top = orbit(&c, 0.0, 10.0);
        let polar = (top.eye - top.target).normalize().dot(c.up).acos().to_degrees();
        assert!((polar - 1.0).abs() < 1e-6, "{polar}");
        // Positive pitch raises the eye.
        assert!((o.eye - o.target).dot(c.up) > (c.eye - c.target).dot(c.up));
    }

    #[test]
    fn pan_makes_target_depth_points_follow_the_cursor() {
        let c = cam();
        let size = [640, 480];
        let before = project(&c, size, c.target).unwrap();
        let p = pan(&c, size, DVec2::new(25.0, -10.0));
        let after = project(&p, size, c.target).unwrap();
        assert!((after - before - DVec2::new(25.0, -10.0)).length() < 1e-6, "{after:?}");
    }

    #[test]
    fn zoom_scales_the_distance() {
        let c = cam();
        let z = zoom(&c, 2.0);
        let ratio = (c.eye - c.target).length() / (z.eye - z.target).length();
        assert!((ratio - 2.0).abs() < 1e-12);
        assert_eq!(zoom(&c, f64::NAN), c);
    }
}
