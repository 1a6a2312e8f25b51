//! The geometry of the four projector manipulations (paper §4, Fig. 7),
//! as pure functions; `session.rs` applies them to the selection.
//!
//! **Reference plane.** Anchor drags and projector lines work on a plane
//! through the reference object's anchor whose normal is the axis of the
//! object's oriented bounding box (OOBB) that points most nearly along the
//! view ray to the anchor: the OOBB face plane the viewer sees most
//! squarely. The paper asks for a plane "defined by the bounding volume
//! approximation"; of its three face planes this one is the best
//! conditioned, because the view ray meets it at no less than
//! arcsin(1/√3) ≈ 35° (the most-facing of three orthonormal axes has
//! |cos| ≥ 1/√3), so a pixel of cursor motion never turns into an unbounded
//! world offset. A camera-facing plane would be as stable but would ignore
//! the object. The plane is chosen when the button goes down and kept for
//! the whole drag, so it cannot flip mid-gesture.

use glam::{DQuat, DVec2, DVec3};

use super::camera_control::Ray;
use crate::math::bounds::Obb;

/// What a drag that starts on a selected object does.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Mode {
    /// Move the anchor parallel to the reference plane.
    #[default]
    Anchor,
    /// Change the scale s.
    Scale,
    /// Turn the direction d about the axis l.
    Direction,
    /// Draw the gradient as a line: start p = 0, end p = 1.
    Projector,
}

impl Mode {
    pub fn name(self) -> &'static str {
        match self {
            Mode::Anchor => "anchor",
            Mode::Scale => "scale",
            Mode::Direction => "direction",
            Mode::Projector => "projector",
        }
    }

    pub fn parse(s: &str) -> Option<Self> {
        [Mode::Anchor, Mode::Scale, Mode::Direction, Mode::Projector]
            .into_iter()
            .find(|m| m.name() == s)
    }
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Plane {
    pub point: DVec3,
    /// Unit normal.
    pub normal: DVec3,
}

/// The reference plane through `anchor` (see the module docs).
pub fn reference_plane(obb: &Obb, anchor: DVec3, view: DVec3) -> Plane {
    let normal = obb
        .axes
        .iter()
        .copied()
        .max_by(|a, b| a.dot(view).abs().total_cmp(&b.dot(view).abs()))
        .unwrap_or(DVec3::Z)
        .normalize_or(view);
    Plane { point: anchor, normal }
}

/// Where a ray meets a plane; `None` when it runs parallel to the plane
/// or meets it behind its origin.
pub fn intersect(ray: &Ray, plane: &Plane) -> Option<DVec3> {
    let denom = ray.dir.dot(plane.normal);
    if denom.abs() < 1e-12 {
        return None;
    }
    let t = (plane.point - ray.origin).dot(plane.normal) / denom;
    (t > 0.0 && t.is_finite()).then(|| ray.at(t))
}

/// The axis l of a direction edit: perpendicular to d and to the view
/// direction `view`. When d points along the view, any axis perpendicular
/// to d serves; `fallback` (the camera's right vector) is used.
pub fn direction_axis(d: DVec3, view: DVec3, fallback: DVec3) -> DVec3 {
    let l = d.cross(view);
    if l.length() > 1e-9 * d.length() * view.length() {
        return l.normalize();
    }
    let f = fallback - d * fallback.dot(d);
    f.normalize_or(crate::math::projector::orthonormal_frame(d).0)
}

/// `v` turned by `angle` (radians, right-handed) about the unit `axis`.
pub fn rotate(v: DVec3, axis: DVec3, angle: f64) -> DVec3 {
    DQuat::from_axis_angle(axis, angle) * v
}

/// The angle of a direction drag: half a turn per image height of cursor
/// motion along `along` (the gradient's on-screen direction, unit).
/// Positive angles turn d towards the view direction, away from the viewer.
pub fn drag_angle(start: DVec2, now: DVec2, along: DVec2, height: u32) -> f64 {
    std::f64::consts::PI * (now - start).dot(along) / height.max(1) as f64
}

/// Below this many pixels from the anchor, scale drags measure from this
/// radius instead: a press right on the anchor would otherwise make the
/// ratio blow up.
pub const MIN_SCALE_RADIUS_PX: f64 = 8.0;

/// Scale drags multiply s by the ratio of the cursor's on-screen distances
/// from the anchor, now against at the press: pulling away widens the
/// gradient, pushing towards the anchor shortens it.
pub fn scale_factor(anchor_px: DVec2, start: DVec2, now: DVec2) -> f64 {
    let r0 = (start - anchor_px).length().max(MIN_SCALE_RADIUS_PX);
    let r1 = (now - anchor_px).length().max(MIN_SCALE_RADIUS_PX);
    r1 / r0
}

/// Limits on s that drags can reach.
pub const SCALE_RANGE: (f64, f64) = (1e-3, 1e3);

/// The projector a line from `a` (p = 0) to `b` (p = 1) describes: anchor
/// at the middle (p = 0.5), unit direction, and world length s·L = |b − a|.
/// `None` for a line too short to have a direction.
pub fn projector_from_line(a: DVec3, b: DVec3) -> Option<(DVec3, DVec3, f64)> {
    let len = (b - a).length();
    let scale = a.length().max(b.length()).max(1.0);
    (len.is_finite() && len > scale * 1e-12).then(|| ((a + b) * 0.5, (b - a) / len, len))
}

/// The on-screen unit direction of a world direction `d` at `at`, from two
/// projected points; `None` where d points along the view.
pub fn screen_direction(project: impl Fn(DVec3) -> Option<DVec2>, at: DVec3, d: DVec3, step: f64) -> Option<DVec2> {
    let a = project(at)?;
    let b = project(at + d * step)?;
    let s = b - a;
    (s.length() > 1e-6).then(|| s.normalize())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn obb() -> Obb {
        let s = 0.5f64.sqrt();
        Obb {
            centre: DVec3::ZERO,
            axes: [DVec3::new(s, s, 0.0), DVec3::new(-s, s, 0.0), DVec3::Z],
            half_extents: DVec3::new(3.0, 2.0, 1.0),
        }
    }

    #[test]
    fn the_reference_plane_faces_the_viewer_most() {
        let o = obb();
        let p = reference_plane(&o, DVec3::new(1.0, 0.0, 0.0), DVec3::NEG_Z);
        assert_eq!(p.normal, DVec3::Z);
        assert_eq!(p.point, DVec3::new(1.0, 0.0, 0.0));
        let p = reference_plane(&o, DVec3::ZERO, -DVec3::new(10.0, 9.0, 1.0).normalize());
        assert!((p.normal - o.axes[0]).length() < 1e-12);
        // However the viewer stands, the view meets the plane at >= 35°.
        for k in 0..200 {
            let a = k as f64 * 0.37;
            let eye = DVec3::new(a.cos() * (a * 0.3).cos(), a.sin() * (a * 0.3).cos(), (a * 0.3).sin()) * 5.0;
            let p = reference_plane(&o, DVec3::ZERO, -eye.normalize());
            let cos = p.normal.dot(eye.normalize()).abs();
            assert!(cos >= 1.0 / 3f64.sqrt() - 1e-12, "{cos}");
        }
    }

    #[test]
    fn ray_plane_intersection() {
        let plane = Plane {
            point: DVec3::new(0.0, 0.0, 2.0),
            normal: DVec3::Z,
        };
        let ray = Ray {
            origin: DVec3::new(1.0, 1.0, 10.0),
            dir: DVec3::new(0.0, 0.6, -0.8),
        };
        let hit = intersect(&ray, &plane).unwrap();
        assert!((hit - DVec3::new(1.0, 7.0, 2.0)).length() < 1e-12, "{hit:?}");
        let away = Ray {
            dir: DVec3::new(0.0, 0.6, 0.8),
            ..ray
        };
        assert_eq!(intersect(&away, &plane), None);
        let parallel = Ray { dir: DVec3::X, ..ray };
        assert_eq!(intersect(&parallel, &plane), None);
    }

    #[test]
    fn the_direction_axis_is_perpendicular_to_d_and_the_view() {
        let d = DVec3::new(1.0, 2.0, 0.5).normalize();
        let view = DVec3::new(0.0, 0.0, -1.0);
        let l = direction_axis(d, view, DVec3::X);
        assert!(l.dot(d).abs() < 1e-12 && l.dot(view).abs() < 1e-12 && (l.length() - 1.0).abs() < 1e-12);
        // Positive angles turn d towards the view direction.
        let turned = rotate(d, l, 0.3);
        assert!((turned.dot(d) - 0.3f64.cos()).abs() < 1e-12);
        assert!(turned.dot(view) > d.dot(view));
        // d along the view: the fallback, made perpendicular to d.
        let l = direction_axis(view, view, DVec3::new(1.0, 0.0, 0.3));
        assert!(l.dot(view).abs() < 1e-12 && (l - DVec3::X).length() < 1e-12);
    }

    #[test]
    fn lines_give_anchor_direction_and_length() {
        let (a, d, len) = projector_from_line(DVec3::new(1.0, 0.0, 0.0), DVec3::new(1.0, 4.0, 0.0)).unwrap();
        assert_eq!((a, d, len), (DVec3::new(1.0, 2.0, 0.0), DVec3::Y, 4.0));
        assert!(projector_from_line(DVec3::ONE, DVec3::ONE).is_none());
    }

    #[test]
    fn scale_factor_is_a_distance_ratio_with_a_floor() {
        let c = DVec2::new(100.0, 100.0);
        assert_eq!(scale_factor(c, DVec2::new(120.0, 100.0), DVec2::new(140.0, 100.0)), 2.0);
        assert_eq!(scale_factor(c, DVec2::new(100.0, 101.0), DVec2::new(100.0, 116.0)), 2.0);
        assert_eq!(
            drag_angle(DVec2::ZERO, DVec2::new(0.0, 50.0), DVec2::Y, 100),
            std::f64::consts::FRAC_PI_2
        );
        assert_eq!(Mode::parse("scale"), Some(Mode::Scale));
        assert_eq!(Mode::parse("rotate"), None);
    }
}
