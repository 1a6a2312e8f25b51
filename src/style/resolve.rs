//! Resolution: the defaults and the overrides (by node name or object
//! index, in file order) layered into each object's settings, and those
//! settings made into feature sets F_id = (P_id, G_id).

use glam::DVec3;

use super::contrast::{auto_levels, Contrast, PAPER_LEVELS};
use super::{Selector, Style, StyleError};
use crate::look::{DirectionSource, FeatureSet, ObjectStyle, Resolved};
use crate::math::gradient::{Formula, GradientParams};
use crate::math::metric::{metric_bands, MetricError};
use crate::math::projector::{extent_along, Projector};
use crate::projected_texture::ObjectTexture;
use crate::scene::{Object, Scene};
use crate::shading::ShadingModel;
use crate::transfer::TransferFn;

impl Style {
    /// Resolves every object's feature set. Overrides apply in file order;
    /// a name matches every instance with that node name.
    pub fn resolve(&self, scene: &Scene) -> Result<Resolved, StyleError> {
        let per_object = self.per_object(scene)?;
        let mut transfers: Vec<TransferFn> = Vec::new();
        let mut features = Vec::with_capacity(per_object.len());
        for (obj, st) in scene.objects.iter().zip(&per_object) {
            let t = st.transfer.clone().unwrap_or(TransferFn::None);
            let transfer = match transfers.iter().position(|x| *x == t) {
                Some(k) => k,
                None => {
                    transfers.push(t);
                    transfers.len() - 1
                }
            };
            features.push(self.feature_set(scene, obj, st, transfer)?);
        }
        Ok(Resolved { features, transfers })
    }

    /// Every object's settings after the defaults and the overrides, with
    /// the levels that neither sets chosen by [`Style::contrast`].
    pub fn per_object(&self, scene: &Scene) -> Result<Vec<ObjectStyle>, StyleError> {
        let mut per_object = self.layered(scene)?;
        if per_object.iter().any(|st| st.levels.is_none()) {
            let chosen = match self.contrast {
                Contrast::Paper => vec![PAPER_LEVELS; per_object.len()],
                Contrast::Auto => auto_levels(self, scene)?,
            };
            for (st, l) in per_object.iter_mut().zip(chosen) {
                st.levels.get_or_insert(l);
            }
        }
        Ok(per_object)
    }

    /// Every object's settings after the defaults and the overrides alone.
    fn layered(&self, scene: &Scene) -> Result<Vec<ObjectStyle>, StyleError> {
        let mut per_object = vec![self.defaults.clone(); scene.objects.len()];
        for (sel, patch, path) in &self.overrides {
            let err = |message: String| StyleError {
                file: self.file.clone(),
                path: path.clone(),
                message,
                io: None,
            };
            match sel {
                Selector::Index(i) => {
                    let slot = per_object.get_mut(*i).ok_or_else(|| {
                        err(format!(
                            "index {i} is out of range: the scene has {} objects",
                            scene.objects.len()
                        ))
                    })?;
                    slot.overlay(patch);
                }
                Selector::Name(n) => {
                    let mut hit = false;
                    for (k, o) in scene.objects.iter().enumerate() {
                        if &o.name == n {
                            per_object[k].overlay(patch);
                            hit = true;
                        }
                    }
                    if !hit {
                        return Err(err(format!("no object named {n:?} in scene {:?}", scene.name)));
                    }
                }
            }
        }
        Ok(per_object)
    }

    /// One object's feature set from its settings; `transfer` is the index
    /// of `st.transfer` in the caller's list of transfer functions.
    pub fn feature_set(
        &self,
        scene: &Scene,
        obj: &Object,
        st: &ObjectStyle,
        transfer: usize,
    ) -> Result<FeatureSet, StyleError> {
        let err = |message: String| StyleError {
            file: self.file.clone(),
            path: format!("object {} ({:?})", obj.id - 1, obj.name),
            message,
            io: None,
        };
        let mut gradient = GradientParams::new(st.q.unwrap_or(0.0), st.f.unwrap_or(0.0), st.p.unwrap_or(1.0))
            .map_err(|e| err(e.to_string()))?;
        gradient.formula = st.formula.unwrap_or_default();
        let projector = default_projector(scene, obj, st).map_err(|e| err(e.to_string()))?;
        let shading = st.shading.unwrap_or_default();
        if let Some(b) = st.band_length {
            check_metric(scene, obj, st, &gradient, &projector, shading, b).map_err(|e| err(e.to_string()))?;
        }
        // Strength 0 draws nothing: such an object needs no contour variant.
        let contours = st.contours.filter(|c| c.strength > 0.0);
        if contours.is_some() && gradient.q == 0 && st.band_length.is_none() {
            return Err(err(
                "contours are drawn at band boundaries: they need q > 0 or band_length".into(),
            ));
        }
        Ok(FeatureSet {
            gradient,
            levels: st.levels.unwrap_or([0.0, 1.0]),
            transfer,
            visible: st.visible.unwrap_or(true),
            shading,
            texture: st
                .texture
                .clone()
                .flatten()
                .map(|t| ObjectTexture::new((*t).clone(), &projector, &obj.obb)),
            projector,
            band_length: st.band_length,
            contours,
        })
    }
}

/// Metric bands are equally long only where ω's input is the projected
/// coordinate itself, and only where f32 can place their edges.
fn check_metric(
    scene: &Scene,
    obj: &Object,
    st: &ObjectStyle,
    gradient: &GradientParams,
    projector: &Projector,
    shading: ShadingModel,
    band_length: f64,
) -> Result<f64, MetricError> {
    if gradient.p != 1.0 {
        return Err(MetricError::Needs(format!("p = 1 (got p = {})", gradient.p)));
    }
    if gradient.formula != Formula::Canonical {
        return Err(MetricError::Needs("the canonical formula".into()));
    }
    if !matches!(st.transfer, None | Some(TransferFn::None)) {
        return Err(MetricError::Needs("transfer \"none\"".into()));
    }
    if shading != ShadingModel::Gradient {
        return Err(MetricError::Needs(format!(
            "shading \"gradient\" (got \"{}\")",
            shading.name()
        )));
    }
    // The renderer's default origin is the scene centre (src/render/settings.rs).
    let c = scene.centre;
    let corner = (obj.aabb.min - c).abs().max((obj.aabb.max - c).abs()).length();
    let reach = corner.max((projector.anchor - c).length());
    metric_bands(band_length, projector.scale * projector.extent, reach)
}

/// The initial projector (paper §3): anchor at the box centre, direction from
/// the chosen source, optionally flipped to face away from the scene centre,
/// extent so that s = 1 spans the object.
pub fn default_projector(
    scene: &Scene,
    obj: &Object,
    st: &ObjectStyle,
) -> Result<Projector, crate::math::projector::ProjectorError> {
    let anchor = st.anchor.unwrap_or(obj.obb.centre);
    let mut d = match st.direction.unwrap_or(DirectionSource::Oobb) {
        DirectionSource::Oobb => obj.obb.longest_axis(),
        // Within 1%, X before Y before Z, as for oriented boxes.
        DirectionSource::Aabb => crate::math::bounds::longest_world_axis(obj.aabb.size()),
        DirectionSource::Diameter => {
            let points: Vec<DVec3> = scene.object_points(obj).collect();
            // The pair's order is arbitrary; the sign follows the same rule
            // as box axes. A single point has no diameter: its box's axis.
            crate::math::bounds::diameter(&points)
                .and_then(|(a, b)| (b - a).try_normalize())
                .map(crate::math::bounds::canonical_sign)
                .unwrap_or(obj.obb.longest_axis())
        }
        DirectionSource::Fixed(d) => crate::math::projector::unit_direction(d)?,
    };
    if st.symmetric.unwrap_or(false) && d.dot(obj.obb.centre - scene.aabb.centre()) < 0.0 {
        d = -d;
    }
    let extent = extent_along(scene.object_points(obj), anchor, d);
    Projector::new(anchor, d, st.scale.unwrap_or(1.0), extent)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::default_scene::default_scene;
    use serde_json::{json, Value};
    use std::path::Path;

    fn style(v: Value) -> Result<Style, StyleError> {
        Style::from_value(&v, "bands.json", Path::new("."))
    }

    #[test]
    fn band_length_counts_real_bands_and_follows_the_scale() {
        let scene = default_scene();
        let s = style(json!({"defaults": {"gradient": {"q": 4}},
            "objects": [{"index": 0, "gradient": {"band_length": 10}},
                        {"index": 1, "gradient": {"band_length": 10}, "projector": {"scale": 2.5}}]}))
        .unwrap();
        let r = s.resolve(&scene).unwrap();
        let (a, b) = (&r.features[0], &r.features[1]);
        // The later layer's band_length replaces the defaults' q.
        assert_eq!(a.gradient.q, 0);
        assert_eq!(a.bands(), a.projector.extent / 10.0);
        assert_eq!(b.bands(), 2.5 * b.projector.extent / 10.0);
        assert_eq!(r.features[2].bands(), 4.0);
        // An edit of the scale keeps each band 10 units long.
        let mut edited = b.clone();
        edited.projector.scale = 4.0;
        assert_eq!(edited.bands(), 4.0 * b.projector.extent / 10.0);
        // And a later q replaces a band_length.
        let s = style(json!({"defaults": {"gradient": {"band_length": 10}},
            "objects": [{"index": 0, "gradient": {"q": 3}}]}))
        .unwrap();
        let r = s.resolve(&scene).unwrap();
        assert_eq!((r.features[0].bands(), r.features[0].band_length), (3.0, None));
        assert_eq!(r.features[1].band_length, Some(10.0));
    }

    #[test]
    fn band_length_errors_name_the_key_and_a_way_out() {
        let scene = default_scene();
        let e = style(json!({"defaults": {"gradient": {"q": 4, "band_length": 10}}})).unwrap_err();
        assert_eq!(e.path, "defaults.gradient.band_length");
        assert!(e.message.contains("not both"), "{e}");
        let e = style(json!({"defaults": {"gradient": {"band_length": -1}}})).unwrap_err();
        assert_eq!(e.path, "defaults.gradient.band_length");
        let e = style(json!({"defaults": {"gradient": {"band_length": 10, "p": 2}}}))
            .unwrap()
            .resolve(&scene)
            .unwrap_err();
        assert!(e.message.contains("p = 1"), "{e}");
        let e = style(json!({"defaults": {"gradient": {"band_length": 10}, "shading": "phong"}}))
            .unwrap()
            .resolve(&scene)
            .unwrap_err();
        assert!(e.message.contains("shading"), "{e}");
        // 390 mm of base plate in 1 µm bands: far too many to draw.
        let e = style(json!({"defaults": {"gradient": {"band_length": 0.001}}}))
            .unwrap()
            .resolve(&scene)
            .unwrap_err();
        assert!(e.message.contains("use a band length of at least"), "{e}");
        assert!(e.path.starts_with("object 0"), "{e}");
        let e = style(json!({"defaults": {"gradient": {"contours": {"width_px": 1}}}}))
            .unwrap()
            .resolve(&scene)
            .unwrap_err();
        assert!(e.message.contains("need q > 0 or band_length"), "{e}");
        let e = style(json!({"defaults": {"gradient": {"q": 3, "contours": {"width_px": 40}}}})).unwrap_err();
        assert_eq!(e.path, "defaults.gradient.contours.width_px");
    }

    #[test]
    fn bands_and_contours_write_back() {
        let s = style(json!({"defaults": {"gradient": {"band_length": 0.5,
            "contours": {"width_px": 1.5, "strength": 0.6}}}}))
        .unwrap();
        let text = s.to_json_text();
        let back = Style::from_value(&serde_json::from_str(&text).unwrap(), "bands.json", Path::new(".")).unwrap();
        assert_eq!(back.defaults, s.defaults, "{text}");
    }
}
