//! The style file's `"view"` section: the projection, the orbit and the
//! target a window saved, or a named view.
//!
//! ```json
//! "view": { "projection": "orthographic", "height": 210.5,
//!           "azimuth": 35, "elevation": 25, "zoom": 1.25,
//!           "target": [12.5, 40, -3] }
//! "view": { "named": "iso", "projection": "orthographic" }
//! ```

use serde::{Deserialize, Serialize};
use serde_with::skip_serializing_none;

use super::values::{Array, Checked, Finite, FormatError, Name, Named, Rule};
use crate::camera::Orbit;
use crate::framing::{NamedView, ProjectionKind, ViewSpec, FOV_Y_DEG};

impl Named for NamedView {
    const WHAT: &'static str = "view";
    const ALL: &'static [Self] = &NamedView::ALL;
    fn name(self) -> &'static str {
        NamedView::name(self)
    }
}

impl Named for ProjectionKind {
    const WHAT: &'static str = "projection";
    const ALL: &'static [Self] = &[ProjectionKind::Perspective, ProjectionKind::Orthographic];
    fn name(self) -> &'static str {
        ProjectionKind::name(self)
    }
}

pub enum FovY {}
impl Rule for FovY {
    fn check(x: f64) -> Result<f64, String> {
        crate::look::check_range(x, &FOV_Y_DEG)
    }
}

/// A length or factor that must be positive and finite.
pub enum Positive {}
impl Rule for Positive {
    fn check(x: f64) -> Result<f64, String> {
        if x > 0.0 && x < 1e30 {
            Ok(x)
        } else {
            Err(format!("{x} is out of range: expected a positive number below 1e30"))
        }
    }
}

pub enum Elevation {}
impl Rule for Elevation {
    fn check(x: f64) -> Result<f64, String> {
        Orbit::new(0.0, x, 1.0).map(|o| o.elevation_deg)
    }
}

#[skip_serializing_none]
#[derive(Debug, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct ViewEntry {
    /// A standard view; then azimuth and elevation are not given.
    pub named: Option<Name<NamedView>>,
    pub projection: Option<Name<ProjectionKind>>,
    /// Vertical field of view in degrees (perspective).
    pub fov_y: Option<Checked<FovY>>,
    /// The image's height in scene units (orthographic).
    pub height: Option<Checked<Positive>>,
    pub azimuth: Option<Finite>,
    pub elevation: Option<Checked<Elevation>>,
    /// Distance as a fraction of the fitting distance: 2 is twice as close.
    pub zoom: Option<Checked<Positive>>,
    pub target: Option<Array<Finite, 3>>,
}

impl ViewEntry {
    pub fn into_spec(self) -> Result<ViewSpec, FormatError> {
        let mut spec = ViewSpec::default();
        if let Some(Name(n)) = self.named {
            if self.azimuth.is_some() || self.elevation.is_some() {
                return Err(FormatError::new(
                    "named",
                    "a named view sets the direction: leave out azimuth and elevation",
                ));
            }
            spec.orbit = n.orbit();
        }
        if let Some(Name(p)) = self.projection {
            spec.projection = p;
        }
        if self.height.is_some() && spec.projection != ProjectionKind::Orthographic {
            return Err(FormatError::new(
                "height",
                "height is the orthographic view's: add \"projection\": \"orthographic\" or leave it out",
            ));
        }
        if let Some(f) = self.fov_y {
            spec.fov_y_deg = f.0;
        }
        spec.height = self.height.map(|h| h.0);
        if let Some(a) = self.azimuth {
            spec.orbit.azimuth_deg = a.0;
        }
        if let Some(e) = self.elevation {
            spec.orbit.elevation_deg = e.0;
        }
        if let Some(z) = self.zoom {
            spec.orbit.zoom = z.0;
        }
        spec.target = self.target.map(|t| glam::DVec3::from_array(t.values()));
        Ok(spec)
    }

    /// Every value of the view, so that it reads back the same.
    pub fn of_spec(v: &ViewSpec) -> Self {
        Self {
            named: None,
            projection: Some(Name(v.projection)),
            fov_y: Some(Checked::of(v.fov_y_deg)),
            height: v.height.map(Checked::of),
            azimuth: Some(Finite(v.orbit.azimuth_deg)),
            elevation: Some(Checked::of(v.orbit.elevation_deg)),
            zoom: Some(Checked::of(v.orbit.zoom)),
            target: v.target.map(|t| Array::of(t.to_array(), Finite)),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::style::values::parse;
    use serde_json::json;

    #[test]
    fn a_view_reads_back_exactly() {
        let spec = ViewSpec {
            projection: ProjectionKind::Orthographic,
            fov_y_deg: 40.0,
            height: Some(0.1 + 0.2),
            orbit: Orbit {
                azimuth_deg: -123.456789012345,
                elevation_deg: 89.999,
                zoom: 1.0 / 3.0,
            },
            target: Some(glam::DVec3::new(1e5 + 0.1, -2.0, 1e-9)),
        };
        let v = serde_json::to_value(ViewEntry::of_spec(&spec)).unwrap();
        let back = parse::<ViewEntry>(&v).unwrap().into_spec().unwrap();
        assert_eq!(back, spec);
    }

    #[test]
    fn named_views_and_refusals() {
        let s = parse::<ViewEntry>(&json!({"named": "top", "projection": "orthographic"}))
            .unwrap()
            .into_spec()
            .unwrap();
        assert_eq!(s.orbit, NamedView::Top.orbit());
        let e = parse::<ViewEntry>(&json!({"named": "side"})).unwrap_err();
        assert!(e.message.contains("unknown view \"side\""), "{e:?}");
        let e = parse::<ViewEntry>(&json!({"named": "top", "azimuth": 3}))
            .unwrap()
            .into_spec()
            .unwrap_err();
        assert_eq!(e.path, "named");
        let e = parse::<ViewEntry>(&json!({"height": 3}))
            .unwrap()
            .into_spec()
            .unwrap_err();
        assert_eq!(e.path, "height");
        assert_eq!(
            parse::<ViewEntry>(&json!({"elevation": 91})).unwrap_err().path,
            "elevation"
        );
        assert_eq!(parse::<ViewEntry>(&json!({"zoom": 0})).unwrap_err().path, "zoom");
        assert_eq!(parse::<ViewEntry>(&json!({"fov_y": 0})).unwrap_err().path, "fov_y");
        assert_eq!(
            parse::<ViewEntry>(&json!({"target": [1, 2]})).unwrap_err().path,
            "target"
        );
        assert!(parse::<ViewEntry>(&json!({"roll": 2})).is_err());
    }
}
