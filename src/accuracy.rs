//! Per-pixel comparison of read-back G-buffer intensities with the f64
//! reference, computed from each pixel's object and its world position
//! reconstructed from depth.

use glam::DVec3;

use crate::camera::Camera;
use crate::look::Resolved;
use crate::render::renderer::GBufferReadback;
use crate::scene::Scene;
use crate::shading::ShadingModel;

/// What a comparison needs of a rendered frame.
#[derive(Clone, Copy)]
pub struct ReferenceFrame<'a> {
    pub scene: &'a Scene,
    pub resolved: &'a Resolved,
    pub camera: &'a Camera,
    /// The point GPU positions were relative to.
    pub origin: DVec3,
    pub gbuffer: &'a GBufferReadback,
}
use crate::math::gradient::{band_edge_distance_real, band_edge_input_distance_real};
use crate::math::stability::EDGE_ZONE;

#[derive(Clone, Debug, Default, PartialEq)]
pub struct Comparison {
    pub compared: usize,
    /// Pixels where the reference changes by more than 1/255 within the
    /// coordinate uncertainty, or that sit at an edge of (nearly) hard bands.
    pub stiff: usize,
    /// Largest |gpu − reference| over the compared pixels.
    pub max_error: f64,
    /// Root mean square error over the compared pixels.
    pub rms_error: f64,
    /// Largest distance of a stiff pixel's value beyond what it may be off:
    /// 1/255 outside the reference's range over the uncertainty interval, or
    /// one band plus 1/255 next to a band edge.
    pub max_stiff_excess: f64,
    /// Largest error of a stiff pixel next to a band edge, in bands (for
    /// bands wider than 1/255; narrower ones are covered by the 1/255 slack).
    pub max_stiff_bands: f64,
    /// Pixels whose reconstructed point lies outside their object's box
    /// (a wrong id, or a wrong reconstruction).
    pub misplaced_ids: usize,
    /// Pixels of objects with a normal-based shading model, not compared.
    pub other_models: usize,
}

/// Compares every covered pixel with the reference. A pixel is "stiff"
/// where the reference itself moves by more than 1/255 when the projected
/// coordinate moves by `delta` (the f32 coordinate's uncertainty): there the
/// GPU value must lie within the reference's range over [p − delta,
/// p + delta], give or take 1/255.
pub fn compare_gbuffer(r: &ReferenceFrame, delta: f64) -> Comparison {
    let g = r.gbuffer;
    let unproject = r.camera.unprojector(r.origin, g.extent);
    let [w, h] = g.extent;
    let mut c = Comparison::default();
    let mut sum_sq = 0.0;
    for y in 0..h {
        for x in 0..w {
            let k = (y * w + x) as usize;
            let id = g.ids[k];
            if id == 0 {
                continue;
            }
            let obj = &r.scene.objects[id as usize - 1];
            let world = unproject.world(x, y, g.depth[k] as f64);
            let pad = obj.aabb.size().max_element() * 1e-3 + r.scene.radius() * 1e-5;
            if !(world.cmpge(obj.aabb.min - DVec3::splat(pad)).all()
                && world.cmple(obj.aabb.max + DVec3::splat(pad)).all())
            {
                c.misplaced_ids += 1;
                continue;
            }
            let f = &r.resolved.features[id as usize - 1];
            if f.shading != ShadingModel::Gradient || f.contours.is_some() {
                // Normal-based models need the surface normal, which a
                // position reconstructed from depth does not give; contour
                // lines need screen-space derivatives (their own test,
                // tests/frame/contours.rs, measures them).
                c.other_models += 1;
                continue;
            }
            let p = f.projector.project(world).x;
            let at = |p: f64| f.intensity_of_coordinate(&r.resolved.transfers, p);
            let (v0, vm, vp) = (at(p), at(p - delta), at(p + delta));
            let (lo, hi) = (v0.min(vm).min(vp), v0.max(vm).max(vp));
            let gpu = g.intensity[k] as f64;
            let err = (gpu - v0).abs();
            let input = r.resolved.transfers[f.transfer].eval(p);
            let q = f.bands();
            let band = if q > 0.0 { (f.levels[1] - f.levels[0]) / q } else { 0.0 };
            // Next to an edge of (nearly) hard bands, within the f32
            // resolution of i^p · q, a pixel may take either band.
            let jumps = q > 0.0 && f.gradient.f >= 0.99;
            let at_edge = jumps
                && (band_edge_distance_real(input, q, f.gradient.p) < EDGE_ZONE
                    || band_edge_input_distance_real(input, q, f.gradient.p) < delta);
            if at_edge {
                c.stiff += 1;
                if band > 1.0 / 255.0 {
                    c.max_stiff_bands = c.max_stiff_bands.max(err / band);
                }
                c.max_stiff_excess = c.max_stiff_excess.max(err - band - 1.0 / 255.0).max(0.0);
                continue;
            }
            if hi - lo > 1.0 / 255.0 {
                c.stiff += 1;
                let outside = (lo - gpu).max(gpu - hi).max(0.0);
                c.max_stiff_excess = c.max_stiff_excess.max(outside - 1.0 / 255.0).max(0.0);
                continue;
            }
            c.compared += 1;
            c.max_error = c.max_error.max(err);
            sum_sq += err * err;
        }
    }
    c.rms_error = if c.compared > 0 {
        (sum_sq / c.compared as f64).sqrt()
    } else {
        0.0
    };
    c
}

/// A box-filtered reference image (see [`supersampled_reference`]).
#[derive(Clone, Debug, PartialEq)]
pub struct Supersampled {
    /// Per output pixel, the mean of its samples' f64 reference values.
    pub values: Vec<f64>,
    /// Per output pixel, whether its samples see more than one object id
    /// (the background counting as one): silhouettes and part borders,
    /// where anti-aliasing matters.
    pub silhouette: Vec<bool>,
}

/// The reference value of every pixel of `r` (background where no object
/// is), box-filtered by `factor` in each direction: the supersampled
/// reference of an image `factor` times smaller.
pub fn supersampled_reference(r: &ReferenceFrame, background: f64, factor: u32) -> Supersampled {
    let g = r.gbuffer;
    let unproject = r.camera.unprojector(r.origin, g.extent);
    let [w, h] = g.extent;
    let (ow, oh) = (w / factor, h / factor);
    let mut values = vec![0.0; (ow * oh) as usize];
    let mut first_id = vec![None; (ow * oh) as usize];
    let mut silhouette = vec![false; (ow * oh) as usize];
    for y in 0..oh * factor {
        for x in 0..ow * factor {
            let k = (y * w + x) as usize;
            let v = match g.ids[k] {
                0 => background,
                id => {
                    let world = unproject.world(x, y, g.depth[k] as f64);
                    r.resolved.features[id as usize - 1].intensity(&r.resolved.transfers, world)
                }
            };
            let o = ((y / factor) * ow + x / factor) as usize;
            values[o] += v / (factor * factor) as f64;
            match first_id[o] {
                None => first_id[o] = Some(g.ids[k]),
                Some(i) => silhouette[o] |= i != g.ids[k],
            }
        }
    }
    Supersampled { values, silhouette }
}

/// An image's error against a supersampled reference: the largest, the
/// RMS over all pixels and the RMS over silhouette pixels (1 = full scale).
/// `factor`, where given, multiplies each reference pixel first (the
/// enhancement's darkening, which the reference does not compute).
pub fn image_error(img: &image::RgbaImage, reference: &Supersampled, factor: Option<&[f32]>) -> ImageError {
    let (mut max, mut sq, mut sil_sq, mut sil) = (0.0f64, 0.0, 0.0, 0usize);
    for (k, (px, r)) in img.pixels().zip(&reference.values).enumerate() {
        let r = r * factor.map_or(1.0, |f| f[k] as f64);
        let e = (px.0[0] as f64 / 255.0 - r).abs();
        max = max.max(e);
        sq += e * e;
        if reference.silhouette[k] {
            sil_sq += e * e;
            sil += 1;
        }
    }
    let n = reference.values.len().max(1) as f64;
    ImageError {
        max,
        rms: (sq / n).sqrt(),
        silhouette_rms: (sil_sq / sil.max(1) as f64).sqrt(),
        silhouette_pixels: sil,
    }
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ImageError {
    pub max: f64,
    pub rms: f64,
    pub silhouette_rms: f64,
    pub silhouette_pixels: usize,
}
