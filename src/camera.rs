//! The camera: a perspective view with reverse-Z and an infinite far plane,
//! or an orthographic one.
//!
//! Reverse-Z puts float depth's dense values far away, where perspective
//! makes depth coarse, so D32 keeps ~24 bits of relative precision over the
//! whole range (a CAD scene spans 1e-3 to 1e5 units). With an infinite far
//! plane the stored depth is `near / distance`, which is affine in screen
//! space on any plane: the depth edge detector (a second difference) is
//! exactly zero on flat surfaces. An orthographic view stores depth affine
//! in the distance itself, which is just as affine on planes; it needs a
//! far plane, which [`Camera::far`] holds.

use glam::{DMat4, DVec3, DVec4};

use crate::math::bounds::BoundingSphere;

/// How depth is stored. Both keep a value affine in 1 / distance.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum DepthConvention {
    /// 1 at the near plane, 0 at infinity (no far plane); cleared to 0,
    /// compared with GREATER.
    #[default]
    Reverse,
    /// 0 at the near plane, 1 at the far plane; cleared to 1, compared with
    /// LESS. Kept for comparison: float precision piles up near 0, where
    /// perspective needs it least.
    Standard,
}

/// How the view maps to the image.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub enum Projection {
    /// Rays from the eye, over [`Camera::fov_y`].
    #[default]
    Perspective,
    /// Parallel rays along the view direction; the image is `height` scene
    /// units tall. The eye only places the near and far planes.
    Orthographic { height: f64 },
}

/// The vertical field of view every default framing uses.
pub const DEFAULT_FOV_Y_DEG: f64 = 40.0;

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Camera {
    pub eye: DVec3,
    pub target: DVec3,
    /// The scene's up: the orbit axis, and the image's up wherever the view
    /// is not along it (see [`Camera::basis`]).
    pub up: DVec3,
    /// Vertical field of view in radians (perspective; an orthographic
    /// view keeps it to switch back with the same framing).
    pub fov_y: f64,
    pub near: f64,
    /// Far plane distance; used by [`DepthConvention::Standard`] and by
    /// orthographic views.
    pub far: f64,
    pub depth: DepthConvention,
    pub projection: Projection,
}

/// An orbit description used by the CLI: angles in degrees around the
/// scene centre (Y up), distance as a multiple of the fitting distance.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Orbit {
    pub azimuth_deg: f64,
    pub elevation_deg: f64,
    pub zoom: f64,
}

impl Default for Orbit {
    /// The three-quarter view.
    fn default() -> Self {
        Self {
            azimuth_deg: 35.0,
            elevation_deg: 25.0,
            zoom: 1.0,
        }
    }
}

impl Orbit {
    /// Parses `AZIMUTH,ELEVATION[,ZOOM]` (degrees, degrees, factor).
    pub fn parse(s: &str) -> Result<Self, String> {
        let parts: Vec<&str> = s.split(',').map(str::trim).collect();
        if !(2..=3).contains(&parts.len()) {
            return Err(format!("--camera {s:?}: expected AZIMUTH,ELEVATION[,ZOOM] in degrees"));
        }
        let num = |k: usize, what: &str| -> Result<f64, String> {
            parts[k]
                .parse::<f64>()
                .ok()
                .filter(|x| x.is_finite())
                .ok_or_else(|| format!("--camera {s:?}: {what} {:?} is not a finite number", parts[k]))
        };
        let zoom = if parts.len() == 3 { num(2, "zoom")? } else { 1.0 };
        Self::new(num(0, "azimuth")?, num(1, "elevation")?, zoom).map_err(|m| format!("--camera {s:?}: {m}"))
    }

    /// An orbit with its angles and zoom checked (finite numbers assumed).
    /// ±90° look straight down or up (the top and bottom views).
    pub fn new(azimuth_deg: f64, elevation_deg: f64, zoom: f64) -> Result<Self, String> {
        if elevation_deg.abs() > 90.0 {
            return Err(format!(
                "elevation {elevation_deg} is out of range: expected -90 to 90 degrees"
            ));
        }
        if zoom <= 0.0 {
            return Err(format!("zoom {zoom} is out of range: expected > 0"));
        }
        Ok(Self {
            azimuth_deg,
            elevation_deg,
            zoom,
        })
    }
}

/// The default view of what `sphere` holds: the orbit's direction (its
/// elevation measured from the plane normal to `up`), distance fitted to
/// `points` (every object box's corners), then the orbit's zoom applied.
pub fn default_camera(sphere: BoundingSphere, up: DVec3, points: &[DVec3], aspect: f64, orbit: Orbit) -> Camera {
    default_camera_with_fov(sphere, up, points, aspect, orbit, DEFAULT_FOV_Y_DEG.to_radians())
}

/// [`default_camera`] with another vertical field of view (radians).
pub fn default_camera_with_fov(
    sphere: BoundingSphere,
    up: DVec3,
    points: &[DVec3],
    aspect: f64,
    orbit: Orbit,
    fov_y: f64,
) -> Camera {
    let unzoomed = Orbit { zoom: 1.0, ..orbit };
    let mut cam =
        Camera::framing_with_fov(sphere.centre, sphere.radius, up, aspect, unzoomed, fov_y).fit_points(points, aspect);
    if orbit.zoom != 1.0 {
        let dist = (cam.eye - cam.target).length();
        let new_dist = dist / orbit.zoom;
        cam.eye = cam.target + (cam.eye - cam.target) * (new_dist / dist);
        cam.near = (cam.near - (dist - new_dist)).max(new_dist * 1e-4);
    }
    cam
}

impl Camera {
    /// Frames a bounding sphere from the orbit's angles (elevation measured
    /// from the plane normal to `up`) so that the whole sphere fits the
    /// narrower field of view.
    pub fn framing(centre: DVec3, radius: f64, up: DVec3, aspect: f64, orbit: Orbit) -> Self {
        Self::framing_with_fov(centre, radius, up, aspect, orbit, DEFAULT_FOV_Y_DEG.to_radians())
    }

    /// [`Camera::framing`] with another vertical field of view (radians).
    pub fn framing_with_fov(centre: DVec3, radius: f64, up: DVec3, aspect: f64, orbit: Orbit, fov_y: f64) -> Self {
        let fov_narrow = if aspect < 1.0 {
            2.0 * ((fov_y * 0.5).tan() * aspect).atan()
        } else {
            fov_y
        };
        let radius = radius.max(1e-30);
        let dist = radius / (fov_narrow * 0.5).sin() * 1.02 / orbit.zoom;
        let (az, el) = (orbit.azimuth_deg.to_radians(), orbit.elevation_deg.to_radians());
        let up = up.normalize_or(DVec3::Y);
        let (side, front) = scene_frame(up);
        let dir = (side * az.sin() + front * az.cos()) * el.cos() + up * el.sin();
        Self {
            eye: centre + dir * dist,
            target: centre,
            up,
            fov_y,
            near: (dist - radius).max(dist * 1e-4),
            far: (dist + radius) * 2.0,
            depth: DepthConvention::Reverse,
            projection: Projection::Perspective,
        }
    }

    /// The image's right and up vectors and the view direction (unit,
    /// orthonormal). Looking along the scene's up (a top or bottom view)
    /// the image's up is the frame's back (top) or front (bottom), as
    /// technical drawing places those views.
    pub fn basis(&self) -> (DVec3, DVec3, DVec3) {
        let forward = (self.target - self.eye).normalize_or(DVec3::NEG_Z);
        let up = self.up;
        let mut right = forward.cross(up);
        if self.along_up() {
            let (_, front) = scene_frame(up);
            // Top view (forward = −up): the back at the image's top.
            let image_up = if forward.dot(up) < 0.0 { -front } else { front };
            right = forward.cross(image_up);
        }
        let right = right.normalize();
        (right, right.cross(forward), forward)
    }

    /// Whether the view looks along the scene's up, where it alone gives
    /// no image up.
    fn along_up(&self) -> bool {
        let forward = (self.target - self.eye).normalize_or(DVec3::NEG_Z);
        forward.cross(self.up).length_squared() < 1e-20
    }

    /// The view's height in scene units at the target's distance: what an
    /// orthographic view of the same framing shows.
    pub fn frame_height(&self) -> f64 {
        match self.projection {
            Projection::Orthographic { height } => height,
            Projection::Perspective => 2.0 * (self.eye - self.target).length() * (self.fov_y * 0.5).tan(),
        }
    }

    /// The same view with the other projection, framed alike: the
    /// orthographic height is the perspective view's height at the target.
    pub fn with_projection(&self, orthographic: bool) -> Camera {
        let projection = match orthographic {
            true => Projection::Orthographic {
                height: self.frame_height(),
            },
            false => Projection::Perspective,
        };
        let mut c = Camera { projection, ..*self };
        if !orthographic {
            if let Projection::Orthographic { height } = self.projection {
                // The distance at which the field of view spans `height`.
                let dist = height * 0.5 / (self.fov_y * 0.5).tan();
                let (_, _, forward) = self.basis();
                c.eye = self.target - forward * dist;
            }
        }
        c
    }

    /// Near and far planes around a bounding sphere after a move: nothing
    /// in it is clipped. Perspective keeps the near plane in front of the
    /// eye; an orthographic view's planes may lie behind it.
    pub fn clip_to_sphere(&mut self, centre: DVec3, r: f64) {
        let dist = (self.eye - self.target).length();
        let to_centre = (self.eye - centre).length();
        if self.is_orthographic() {
            let along = (centre - self.eye).dot(self.basis().2);
            self.near = along - r * 1.05;
            self.far = along + r * 1.05;
            return;
        }
        let nearest = to_centre - r;
        self.near = if nearest > 0.0 {
            (nearest * 0.9).max(dist * 1e-4)
        } else {
            (dist * 1e-3).max(r * 1e-6)
        };
        self.far = (to_centre + r) * 2.0;
    }

    /// The unit direction in which the camera sees a world point: from
    /// the eye in perspective, the view direction in an orthographic view.
    pub fn view_dir_at(&self, point: DVec3) -> DVec3 {
        match self.projection {
            Projection::Perspective => (point - self.eye).normalize_or(DVec3::Z),
            Projection::Orthographic { .. } => self.basis().2,
        }
    }

    pub fn is_orthographic(&self) -> bool {
        matches!(self.projection, Projection::Orthographic { .. })
    }

    /// Like [`Camera::framing`], then moves the eye along the same line to
    /// the distance where every point in `points` (world space) is inside
    /// the view with a small margin, and sets the near plane just in front
    /// of the nearest one.
    pub fn fit_points(mut self, points: &[DVec3], aspect: f64) -> Self {
        if points.is_empty() {
            return self;
        }
        let (right, up, forward) = self.basis();
        let dir = -forward;
        if let Projection::Orthographic { .. } = self.projection {
            return self.fit_points_orthographic(points, aspect);
        }
        let tan_y = (self.fov_y * 0.5).tan() / 1.05;
        let tan_x = tan_y * aspect;
        // Distance fit and re-centring alternate: centring the projected
        // bounds changes the distance needed, which changes the bounds a
        // little. A few rounds settle it.
        for _ in 0..6 {
            let mut dist: f64 = 0.0;
            for p in points {
                let o = *p - self.target;
                let along = o.dot(dir);
                dist = dist
                    .max(o.dot(right).abs() / tan_x + along)
                    .max(o.dot(up).abs() / tan_y + along);
            }
            if !(dist.is_finite() && dist > 0.0) {
                return self;
            }
            self.eye = self.target + dir * dist;
            let (mut lo, mut hi) = (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY));
            for p in points {
                let o = *p - self.eye;
                let depth = -o.dot(dir);
                let t = DVec3::new(o.dot(right) / depth, o.dot(up) / depth, depth);
                lo = lo.min(t);
                hi = hi.max(t);
            }
            let mid = (lo + hi) * 0.5;
            let shift = (right * mid.x + up * mid.y) * dist;
            self.target += shift;
            self.eye += shift;
            self.near = (lo.z * 0.9).max(dist * 1e-4);
            self.far = hi.z * 2.0;
        }
        self
    }

    /// The orthographic fit: the height and centre that hold every point
    /// with the perspective fit's margin, the eye in front of them all.
    fn fit_points_orthographic(mut self, points: &[DVec3], aspect: f64) -> Self {
        let (right, up, forward) = self.basis();
        let (mut lo, mut hi) = (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY));
        for p in points {
            let o = *p - self.target;
            let t = DVec3::new(o.dot(right), o.dot(up), o.dot(forward));
            lo = lo.min(t);
            hi = hi.max(t);
        }
        let half = (hi - lo) * 0.5;
        let height = (half.y.max(half.x / aspect) * 2.0 * 1.05).max(1e-30);
        if !height.is_finite() {
            return self;
        }
        let mid = (lo + hi) * 0.5;
        let shift = right * mid.x + up * mid.y;
        let dist = (self.eye - self.target).length();
        self.target += shift;
        self.eye = self.target - forward * dist;
        self.projection = Projection::Orthographic { height };
        self
    }

    /// View matrix for positions relative to `origin`.
    pub fn view(&self, origin: DVec3) -> DMat4 {
        let up = if self.along_up() { self.basis().1 } else { self.up };
        DMat4::look_at_rh(self.eye - origin, self.target - origin, up)
    }

    /// The projection for Vulkan clip space (y down, depth in [0, 1]).
    /// Perspective: with reverse-Z, 1 at the near plane and 0 at infinity;
    /// with standard Z, 0 at the near plane and 1 at the far plane.
    /// Orthographic: depth linear in the distance between the near plane
    /// (1 with reverse-Z, 0 with standard) and the far plane.
    pub fn projection(&self, aspect: f64) -> DMat4 {
        if let Projection::Orthographic { height } = self.projection {
            let (n, fa) = (self.near, self.far);
            let (a, b) = match self.depth {
                DepthConvention::Reverse => (1.0 / (fa - n), fa / (fa - n)),
                DepthConvention::Standard => (-1.0 / (fa - n), -n / (fa - n)),
            };
            let sy = 2.0 / height;
            return DMat4::from_cols(
                DVec4::new(sy / aspect, 0.0, 0.0, 0.0),
                DVec4::new(0.0, -sy, 0.0, 0.0),
                DVec4::new(0.0, 0.0, a, 0.0),
                DVec4::new(0.0, 0.0, b, 1.0),
            );
        }
        let f = 1.0 / (self.fov_y * 0.5).tan();
        let (a, b) = match self.depth {
            DepthConvention::Reverse => (0.0, self.near),
            DepthConvention::Standard => {
                let (n, fa) = (self.near, self.far);
                (-fa / (fa - n), -fa * n / (fa - n))
            }
        };
        DMat4::from_cols(
            DVec4::new(f / aspect, 0.0, 0.0, 0.0),
            DVec4::new(0.0, -f, 0.0, 0.0),
            DVec4::new(0.0, 0.0, a, -1.0),
            DVec4::new(0.0, 0.0, b, 0.0),
        )
    }

    /// (w_scale, w_bias) with w = depth · w_scale + w_bias, where w is
    /// 1 / distance in perspective. In an orthographic view w is the same
    /// function's tangent at [`Camera::orthographic_distance`] D,
    /// w = 2/D − distance/D²: affine in screen space on planes, larger
    /// nearer, and equal to 1 / distance in value and slope at D, so the
    /// edge test's thresholds mean what they mean in the perspective view
    /// of the same framing.
    pub fn inverse_distance_params(&self) -> (f64, f64) {
        if self.is_orthographic() {
            let d = self.orthographic_distance();
            let (n, f) = (self.near, self.far);
            // distance = f − depth (f − n) (reverse), n + depth (f − n) (standard).
            return match self.depth {
                DepthConvention::Reverse => ((f - n) / (d * d), 2.0 / d - f / (d * d)),
                DepthConvention::Standard => (-(f - n) / (d * d), 2.0 / d - n / (d * d)),
            };
        }
        match self.depth {
            DepthConvention::Reverse => (1.0 / self.near, 0.0),
            DepthConvention::Standard => {
                let (n, f) = (self.near, self.far);
                (-(f - n) / (f * n), 1.0 / n)
            }
        }
    }

    /// The distance at which the perspective view of the same framing has
    /// this orthographic view's pixel size; 0 for a perspective view.
    pub fn orthographic_distance(&self) -> f64 {
        match self.projection {
            Projection::Orthographic { height } => height * 0.5 / (self.fov_y * 0.5).tan(),
            Projection::Perspective => 0.0,
        }
    }

    /// The depth value of empty pixels.
    pub fn clear_depth(&self) -> f32 {
        match self.depth {
            DepthConvention::Reverse => 0.0,
            DepthConvention::Standard => 1.0,
        }
    }

    pub fn view_projection(&self, origin: DVec3, aspect: f64) -> DMat4 {
        self.projection(aspect) * self.view(origin)
    }

    /// Reconstructs the world position (relative to `origin`) seen at the
    /// centre of pixel (x, y) with stored depth `depth`: the f64 inverse of
    /// what the rasterizer did.
    pub fn unproject(&self, origin: DVec3, size: [u32; 2], x: u32, y: u32, depth: f64) -> DVec3 {
        self.unprojector(origin, size).relative(x, y, depth)
    }

    /// The inverse view-projection computed once, for reconstructing every
    /// pixel of an image.
    pub fn unprojector(&self, origin: DVec3, size: [u32; 2]) -> Unprojector {
        let aspect = size[0] as f64 / size[1] as f64;
        Unprojector {
            inverse: self.view_projection(origin, aspect).inverse(),
            origin,
            size,
        }
    }
}

/// The side and front of the frame orbits are measured in, with
/// side × up = front: for Y up the glTF front (+Z), for Z up the CAD front
/// view (from −Y). `up` has unit length.
pub fn scene_frame(up: DVec3) -> (DVec3, DVec3) {
    let x = if up.x.abs() < 0.9 { DVec3::X } else { DVec3::Y };
    let side = (x - up * up.dot(x)).normalize();
    (side, side.cross(up))
}

/// Reconstructs positions from pixels and stored depth for one camera and
/// image size (see [`Camera::unprojector`]).
#[derive(Clone, Copy, Debug)]
pub struct Unprojector {
    inverse: DMat4,
    origin: DVec3,
    size: [u32; 2],
}

impl Unprojector {
    /// Position relative to the origin seen at the centre of pixel (x, y).
    pub fn relative(&self, x: u32, y: u32, depth: f64) -> DVec3 {
        let ndc = DVec4::new(
            (x as f64 + 0.5) / self.size[0] as f64 * 2.0 - 1.0,
            (y as f64 + 0.5) / self.size[1] as f64 * 2.0 - 1.0,
            depth,
            1.0,
        );
        let w = self.inverse * ndc;
        w.truncate() / w.w
    }

    /// World position seen at the centre of pixel (x, y).
    pub fn world(&self, x: u32, y: u32, depth: f64) -> DVec3 {
        self.origin + self.relative(x, y, depth)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reverse_z_maps_near_to_one_and_far_to_zero() {
        let c = Camera::framing(DVec3::ZERO, 1.0, DVec3::Y, 1.0, Orbit::default());
        let vp = c.view_projection(DVec3::ZERO, 1.0);
        let near_pt = c.eye + (c.target - c.eye).normalize() * c.near;
        let p = vp * near_pt.extend(1.0);
        assert!((p.z / p.w - 1.0).abs() < 1e-12);
        let far_pt = c.eye + (c.target - c.eye).normalize() * 1e12;
        let p = vp * far_pt.extend(1.0);
        assert!(p.z / p.w < 1e-9);
    }

    #[test]
    fn unproject_inverts_projection() {
        let c = Camera::framing(DVec3::new(5.0, 1.0, 2.0), 3.0, DVec3::Z, 1.5, Orbit::default());
        let origin = DVec3::new(5.0, 1.0, 2.0);
        let size = [300, 200];
        let vp = c.view_projection(origin, 1.5);
        let world = DVec3::new(0.3, -0.2, 0.9);
        let clip = vp * world.extend(1.0);
        let ndc = clip.truncate() / clip.w;
        let px = ((ndc.x + 1.0) * 0.5 * 300.0 - 0.5).round();
        let py = ((ndc.y + 1.0) * 0.5 * 200.0 - 0.5).round();
        let back = c.unproject(origin, size, px as u32, py as u32, ndc.z);
        // Same depth, pixel-centre snapped: within a pixel's footprint.
        assert!((back - world).length() < 0.05, "{back:?}");
    }

    #[test]
    fn both_conventions_store_an_affine_function_of_inverse_distance() {
        for depth in [DepthConvention::Reverse, DepthConvention::Standard] {
            let c = Camera {
                depth,
                ..Camera::framing(DVec3::ZERO, 1.0, DVec3::Y, 1.0, Orbit::default())
            };
            let vp = c.view_projection(DVec3::ZERO, 1.0);
            let (ws, wb) = c.inverse_distance_params();
            let fwd = (c.target - c.eye).normalize();
            for dist in [c.near, c.near * 1.5, (c.near + c.far) * 0.5, c.far * 0.99] {
                let p = vp * (c.eye + fwd * dist).extend(1.0);
                let d = p.z / p.w;
                assert!((0.0..=1.0).contains(&d), "{depth:?} {d}");
                assert!(((d * ws + wb) * dist - 1.0).abs() < 1e-9, "{depth:?} at {dist}");
            }
        }
    }

    #[test]
    fn orbit_parsing() {
        assert_eq!(Orbit::parse("10,20").unwrap().zoom, 1.0);
        assert_eq!(Orbit::parse("10, 20, 2").unwrap().zoom, 2.0);
        assert!(Orbit::parse("10").is_err());
        assert!(Orbit::parse("10,95").is_err());
        assert!(Orbit::parse("a,b").is_err());
    }
}
