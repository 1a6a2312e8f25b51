//! Views as a style file and the command line describe them: the standard
//! views of technical drawing, a saved view (projection, orbit, target),
//! and the one function that turns either into a camera for a scene and an
//! image size, which `render`, the window and its export all call, so that
//! the same description gives the same camera bit for bit.

use glam::DVec3;

use crate::camera::{
    default_camera_with_fov, scene_frame, Camera, DepthConvention, Orbit, Projection, DEFAULT_FOV_Y_DEG,
};
use crate::scene::Bounds;

/// The standard views of technical drawing, in the scene's frame (glTF:
/// +Y up, the front view looks along −Z).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum NamedView {
    Front,
    Back,
    Left,
    Right,
    Top,
    Bottom,
    Iso,
    Dimetric,
    Trimetric,
}

/// The isometric view's elevation, atan(1/√2) ≈ 35.264°: every axis is
/// foreshortened alike (ISO 5456-3, 4.2).
/// The default camera fitted to a scene's framing bounds (its sphere, up
/// axis and box corners), with the field of view `fov_y` (radians).
pub fn fitted_camera(bounds: &Bounds, aspect: f64, orbit: Orbit, fov_y: f64) -> Camera {
    default_camera_with_fov(bounds.sphere, bounds.up, &bounds.points, aspect, orbit, fov_y)
}

/// The three-quarter default view of a scene for an image of `extent`.
pub fn default_view(bounds: &Bounds, extent: [u32; 2]) -> Camera {
    let aspect = extent[0] as f64 / extent[1] as f64;
    fitted_camera(bounds, aspect, Orbit::default(), DEFAULT_FOV_Y_DEG.to_radians())
}

pub fn isometric_elevation_deg() -> f64 {
    (1.0 / 2f64.sqrt()).atan().to_degrees()
}

/// The dimetric view of ISO 5456-3 (4.3): two axes (the vertical and the
/// side) kept at full length, the depth axis at half. The view direction is
/// then (1, 1, √7)/3 in (side, up, front): elevation asin(1/3) ≈ 19.471°,
/// azimuth atan(1/√7) ≈ 20.705°. The projected side and depth axes make
/// 7.18° and 41.41° with the horizontal, the standard's 7° and 42°.
pub fn dimetric_angles_deg() -> (f64, f64) {
    (
        (1.0 / 7f64.sqrt()).atan().to_degrees(),
        (1.0f64 / 3.0).asin().to_degrees(),
    )
}

/// The trimetric view. ISO 5456-3 fixes no trimetric direction; this one
/// (azimuth 30°, elevation 20°) foreshortens the three axes to 0.88, 0.94
/// and 0.51, all distinct and none below a half, the usual choice for a
/// part with one long axis.
pub const TRIMETRIC_DEG: (f64, f64) = (30.0, 20.0);

impl NamedView {
    pub const ALL: [Self; 9] = [
        Self::Front,
        Self::Back,
        Self::Left,
        Self::Right,
        Self::Top,
        Self::Bottom,
        Self::Iso,
        Self::Dimetric,
        Self::Trimetric,
    ];

    pub fn name(self) -> &'static str {
        match self {
            Self::Front => "front",
            Self::Back => "back",
            Self::Left => "left",
            Self::Right => "right",
            Self::Top => "top",
            Self::Bottom => "bottom",
            Self::Iso => "iso",
            Self::Dimetric => "dimetric",
            Self::Trimetric => "trimetric",
        }
    }

    pub fn parse(s: &str) -> Result<Self, String> {
        Self::ALL.into_iter().find(|v| v.name() == s).ok_or_else(|| {
            let names: Vec<&str> = Self::ALL.iter().map(|v| v.name()).collect();
            format!("unknown view {s:?}: one of {}", names.join(", "))
        })
    }

    /// Azimuth and elevation in degrees: azimuth 0 looks from the front
    /// (+Z for Y up), 90 from the right (+X); elevation 90 from above.
    pub fn angles_deg(self) -> (f64, f64) {
        match self {
            Self::Front => (0.0, 0.0),
            Self::Back => (180.0, 0.0),
            Self::Left => (-90.0, 0.0),
            Self::Right => (90.0, 0.0),
            Self::Top => (0.0, 90.0),
            Self::Bottom => (0.0, -90.0),
            Self::Iso => (45.0, isometric_elevation_deg()),
            Self::Dimetric => dimetric_angles_deg(),
            Self::Trimetric => TRIMETRIC_DEG,
        }
    }

    /// The orbit that frames the whole scene from this view.
    pub fn orbit(self) -> Orbit {
        let (azimuth_deg, elevation_deg) = self.angles_deg();
        Orbit {
            azimuth_deg,
            elevation_deg,
            zoom: 1.0,
        }
    }
}

/// Which projection a view uses.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum ProjectionKind {
    #[default]
    Perspective,
    Orthographic,
}

impl ProjectionKind {
    pub fn name(self) -> &'static str {
        match self {
            Self::Perspective => "perspective",
            Self::Orthographic => "orthographic",
        }
    }

    pub fn parse(s: &str) -> Result<Self, String> {
        match s {
            "perspective" => Ok(Self::Perspective),
            "orthographic" => Ok(Self::Orthographic),
            _ => Err(format!("unknown projection {s:?}: perspective or orthographic")),
        }
    }
}

/// A view as a style keeps it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ViewSpec {
    pub projection: ProjectionKind,
    /// The perspective view's vertical field of view, in degrees (an
    /// orthographic view keeps it to switch back with the same framing).
    pub fov_y_deg: f64,
    /// The orthographic view's height in scene units; `None`: what fits
    /// the scene, divided by the orbit's zoom.
    pub height: Option<f64>,
    /// Direction, and distance as a multiple of the fitting distance.
    pub orbit: Orbit,
    /// The point looked at; `None`: the framing's centre.
    pub target: Option<DVec3>,
}

/// The vertical fields of view a view may have, in degrees.
pub const FOV_Y_DEG: std::ops::RangeInclusive<f64> = 1.0..=150.0;

impl Default for ViewSpec {
    /// Today's default framing: the three-quarter perspective view.
    fn default() -> Self {
        Self::of_orbit(Orbit::default())
    }
}

impl ViewSpec {
    /// A perspective view with the default field of view.
    pub fn of_orbit(orbit: Orbit) -> Self {
        Self {
            projection: ProjectionKind::Perspective,
            fov_y_deg: crate::camera::DEFAULT_FOV_Y_DEG,
            height: None,
            orbit,
            target: None,
        }
    }

    /// This view with what the command line says on top: an orbit (from
    /// `--camera` or `--view`) replaces the direction, the zoom and the
    /// target; a projection replaces the projection and drops a height
    /// that belongs to the other one.
    pub fn overridden(mut self, orbit: Option<Orbit>, projection: Option<ProjectionKind>) -> Self {
        if let Some(o) = orbit {
            self.orbit = o;
            self.target = None;
            self.height = None;
        }
        if let Some(p) = projection {
            if p != self.projection {
                self.height = None;
            }
            self.projection = p;
        }
        self
    }

    /// The camera this view gives for a scene and an image aspect.
    pub fn camera(&self, bounds: &Bounds, aspect: f64, depth: DepthConvention) -> Camera {
        let fov_y = self.fov_y_deg.to_radians();
        let fitted = || fitted_camera(bounds, aspect, self.orbit, fov_y);
        let mut c = match (self.projection, self.target) {
            (ProjectionKind::Perspective, None) => {
                // Exactly today's default framing, near plane included.
                return Camera { depth, ..fitted() };
            }
            (ProjectionKind::Perspective, Some(_)) => fitted(),
            (ProjectionKind::Orthographic, None) => {
                let unzoomed = Orbit {
                    zoom: 1.0,
                    ..self.orbit
                };
                let mut c = Camera {
                    projection: Projection::Orthographic { height: 1.0 },
                    ..fitted_camera(bounds, aspect, unzoomed, fov_y)
                }
                .fit_points(&bounds.points, aspect);
                if let Projection::Orthographic { height } = c.projection {
                    c.projection = Projection::Orthographic {
                        height: height / self.orbit.zoom,
                    };
                }
                c
            }
            (ProjectionKind::Orthographic, Some(_)) => fitted().with_projection(true),
        };
        if let Some(t) = self.target {
            c.eye = t + (c.eye - c.target);
            c.target = t;
        }
        if let (Some(h), true) = (self.height, c.is_orthographic()) {
            c.projection = Projection::Orthographic { height: h };
        }
        c.depth = depth;
        c.clip_to_sphere(bounds.sphere.centre, bounds.sphere.radius);
        c
    }

    /// The view of a camera, such that [`ViewSpec::camera`] gives it back
    /// (to rounding, far below what f32 positions resolve).
    pub fn of_camera(cam: &Camera, bounds: &Bounds, aspect: f64) -> Self {
        let up = cam.up;
        let (side, front) = scene_frame(up);
        let offset = cam.eye - cam.target;
        let dist = offset.length();
        let dir = offset / dist;
        let elevation_deg = dir.dot(up).clamp(-1.0, 1.0).asin().to_degrees();
        let azimuth_deg = match dir.dot(side).abs() + dir.dot(front).abs() < 1e-12 {
            // Straight down or up: the azimuth is the image's turn.
            true => 0.0,
            false => dir.dot(side).atan2(dir.dot(front)).to_degrees(),
        };
        let fitted = fitted_camera(
            bounds,
            aspect,
            Orbit {
                azimuth_deg,
                elevation_deg,
                zoom: 1.0,
            },
            cam.fov_y,
        );
        let zoom = (fitted.eye - fitted.target).length() / dist;
        let (projection, height) = match cam.projection {
            Projection::Perspective => (ProjectionKind::Perspective, None),
            Projection::Orthographic { height } => (ProjectionKind::Orthographic, Some(height)),
        };
        Self {
            projection,
            fov_y_deg: cam.fov_y.to_degrees(),
            height,
            orbit: Orbit {
                azimuth_deg,
                elevation_deg,
                zoom: if zoom.is_finite() && zoom > 0.0 { zoom } else { 1.0 },
            },
            target: Some(cam.target),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::bounds::BoundingSphere;

    fn bounds() -> Bounds {
        let points: Vec<DVec3> = (0..8)
            .map(|k| {
                let s = |b: i32| if k & b == 0 { -1.0 } else { 1.0 };
                DVec3::new(3.0 * s(1), 1.0 * s(2), 2.0 * s(4)) + DVec3::new(1e3, -5.0, 2.0)
            })
            .collect();
        Bounds {
            sphere: BoundingSphere {
                centre: DVec3::new(1e3, -5.0, 2.0),
                radius: DVec3::new(3.0, 1.0, 2.0).length(),
            },
            up: DVec3::Y,
            points,
        }
    }

    fn close(a: DVec3, b: DVec3, tol: f64) -> bool {
        (a - b).length() <= tol
    }

    #[test]
    fn named_views_look_where_technical_drawing_says() {
        let b = bounds();
        let dir = |v: NamedView| {
            let c = ViewSpec::of_orbit(v.orbit()).camera(&b, 1.0, DepthConvention::Reverse);
            c.basis().2
        };
        assert!(close(dir(NamedView::Front), DVec3::NEG_Z, 1e-12));
        assert!(close(dir(NamedView::Back), DVec3::Z, 1e-12));
        assert!(close(dir(NamedView::Right), DVec3::NEG_X, 1e-12));
        assert!(close(dir(NamedView::Left), DVec3::X, 1e-12));
        assert!(close(dir(NamedView::Top), DVec3::NEG_Y, 1e-12));
        assert!(close(dir(NamedView::Bottom), DVec3::Y, 1e-12));
        // Isometric: the three axes foreshortened alike.
        let d = dir(NamedView::Iso);
        assert!(
            (d.x.abs() - d.y.abs()).abs() < 1e-12 && (d.y.abs() - d.z.abs()).abs() < 1e-12,
            "{d}"
        );
        assert!((isometric_elevation_deg() - 35.26439).abs() < 1e-4);
        // Dimetric: side and up at full length... relative to each other,
        // the depth axis at half of them.
        let d = dir(NamedView::Dimetric);
        let fs = |x: f64| (1.0 - x * x).sqrt();
        assert!((fs(d.x) - fs(d.y)).abs() < 1e-12, "{d}");
        assert!((fs(d.z) / fs(d.x) - 0.5).abs() < 1e-12, "{d}");
        // Trimetric: three different foreshortenings.
        let d = dir(NamedView::Trimetric);
        let (a, b2, c) = (fs(d.x), fs(d.y), fs(d.z));
        assert!((a - b2).abs() > 0.03 && (b2 - c).abs() > 0.03 && (a - c).abs() > 0.03);
    }

    #[test]
    fn top_view_has_the_back_at_the_image_top() {
        let c = ViewSpec::of_orbit(NamedView::Top.orbit()).camera(&bounds(), 1.0, DepthConvention::Reverse);
        let (right, up, _) = c.basis();
        assert!(close(up, DVec3::NEG_Z, 1e-12), "{up}");
        assert!(close(right, DVec3::X, 1e-12), "{right}");
        let v = c.view_projection(c.target, 1.0);
        assert!(v.is_finite());
    }

    #[test]
    fn every_named_view_frames_every_point() {
        let b = bounds();
        for projection in [ProjectionKind::Perspective, ProjectionKind::Orthographic] {
            for v in NamedView::ALL {
                for aspect in [0.5, 1.0, 2.0] {
                    let spec = ViewSpec {
                        projection,
                        ..ViewSpec::of_orbit(v.orbit())
                    };
                    let c = spec.camera(&b, aspect, DepthConvention::Reverse);
                    let vp = c.view_projection(DVec3::ZERO, aspect);
                    let mut widest: f64 = 0.0;
                    for p in &b.points {
                        let clip = vp * p.extend(1.0);
                        let ndc = clip.truncate() / clip.w;
                        assert!(
                            ndc.x.abs() <= 1.0 && ndc.y.abs() <= 1.0,
                            "{v:?} {projection:?} {aspect}: {ndc}"
                        );
                        assert!((0.0..=1.0).contains(&ndc.z), "{v:?} {projection:?}: depth {}", ndc.z);
                        widest = widest.max(ndc.x.abs()).max(ndc.y.abs());
                    }
                    // Framed, not lost in the middle.
                    assert!(widest > 0.8, "{v:?} {projection:?} {aspect}: {widest}");
                }
            }
        }
    }

    #[test]
    fn a_camera_survives_its_view() {
        let b = bounds();
        let aspect = 4.0 / 3.0;
        for projection in [ProjectionKind::Perspective, ProjectionKind::Orthographic] {
            let spec = ViewSpec {
                projection,
                orbit: Orbit {
                    azimuth_deg: -130.0,
                    elevation_deg: 62.0,
                    zoom: 1.7,
                },
                target: Some(DVec3::new(1e3 + 0.4, -5.2, 2.5)),
                ..ViewSpec::default()
            };
            let c = spec.camera(&b, aspect, DepthConvention::Reverse);
            let again = ViewSpec::of_camera(&c, &b, aspect).camera(&b, aspect, DepthConvention::Reverse);
            let scale = b.sphere.radius;
            assert!(close(c.eye, again.eye, 1e-12 * 1e3), "{c:?} {again:?}");
            assert!(close(c.target, again.target, 0.0));
            assert!((c.near - again.near).abs() < 1e-12 * scale && (c.far - again.far).abs() < 1e-12 * scale);
            assert!((c.frame_height() - again.frame_height()).abs() < 1e-12 * scale);
            // The f32 matrices the GPU gets are the same.
            let m = |c: &Camera| c.view_projection(b.sphere.centre, aspect).as_mat4();
            assert_eq!(m(&c), m(&again));
        }
    }

    #[test]
    fn overrides_replace_what_they_name() {
        let saved = ViewSpec {
            projection: ProjectionKind::Orthographic,
            height: Some(3.0),
            target: Some(DVec3::ONE),
            ..ViewSpec::default()
        };
        let o = saved.overridden(Some(NamedView::Top.orbit()), None);
        assert_eq!(
            (o.target, o.height, o.projection),
            (None, None, ProjectionKind::Orthographic)
        );
        let p = saved.overridden(None, Some(ProjectionKind::Perspective));
        assert_eq!((p.target, p.height), (Some(DVec3::ONE), None));
        assert_eq!(saved.overridden(None, Some(ProjectionKind::Orthographic)), saved);
        assert!(NamedView::parse("isometric").is_err());
        assert_eq!(NamedView::parse("dimetric"), Ok(NamedView::Dimetric));
    }
}
