//! Helpers shared by the GPU and CLI tests.
#![allow(dead_code)]

use std::path::PathBuf;

use glam::DVec3;
use projtex::app::RenderReport;
use projtex::math::gradient::{band_edge_distance, band_edge_input_distance};
use projtex::math::stability::EDGE_ZONE;

/// The shared models folder: `$PROJTEX_MODELS`, else `../shared/models`
/// beside the checkout. Missing in CI is a failure; elsewhere the caller
/// skips with a message naming the folder.
pub fn models_dir() -> Option<PathBuf> {
    let dir = std::env::var_os("PROJTEX_MODELS")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../shared/models"));
    if dir.is_dir() {
        return Some(dir);
    }
    if std::env::var_os("CI").is_some() {
        panic!(
            "model folder {} is missing (set PROJTEX_MODELS); CI needs it",
            dir.display()
        );
    }
    eprintln!(
        "skipping: model folder {} not found (set PROJTEX_MODELS)",
        dir.display()
    );
    None
}

/// Fails on any validation error or warning, printing the messages.
pub fn assert_validation_clean(r: &RenderReport) {
    let log = r.validation.as_ref().expect("tests render with validation on");
    let (e, w) = (log.errors(), log.warnings());
    assert!(
        e == 0 && w == 0,
        "{e} validation error(s), {w} warning(s):\n{}",
        log.messages().join("\n")
    );
}

pub fn temp_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("projtex-test-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

pub struct Comparison {
    pub compared: usize,
    /// Pixels where the reference changes by more than 1/255 within the
    /// coordinate uncertainty: band edges of hard bands, the steep start of
    /// small exponents near p = 0.
    pub stiff: usize,
    pub max_error: f64,
    /// Largest distance of a stiff pixel's value beyond what it may be off:
    /// 1/255 outside the reference's range over the uncertainty interval, or
    /// one band plus 1/255 next to a band edge.
    pub max_stiff_excess: f64,
    /// Largest error of a stiff pixel next to a band edge, in bands (for
    /// bands wider than 1/255; narrower ones are covered by the 1/255 slack).
    pub max_stiff_bands: f64,
}

/// Compares every covered pixel's intensity with the f64 reference computed
/// from the pixel's object and its world position reconstructed from depth.
/// A pixel is "stiff" where the reference itself moves by more than 1/255
/// when the projected coordinate moves by `delta` (the f32 coordinate's
/// uncertainty): there the GPU value must lie within the reference's range
/// over [p − delta, p + delta], give or take 1/255.
pub fn compare_with_reference(r: &RenderReport, delta: f64) -> Comparison {
    let g = r.gbuffer.as_ref().unwrap();
    let [w, h] = g.extent;
    let mut c = Comparison {
        compared: 0,
        stiff: 0,
        max_error: 0.0,
        max_stiff_excess: 0.0,
        max_stiff_bands: 0.0,
    };
    for y in 0..h {
        for x in 0..w {
            let k = (y * w + x) as usize;
            let id = g.ids[k];
            if id == 0 {
                continue;
            }
            let obj = &r.scene.objects[id as usize - 1];
            let rel = r.camera.unproject(r.origin, g.extent, x, y, g.depth[k] as f64);
            let world = r.origin + rel;
            // The id is right: the point lies on (inside the box of) its object.
            let pad = obj.aabb.size().max_element() * 1e-3 + r.scene.radius() * 1e-5;
            assert!(
                world.cmpge(obj.aabb.min - DVec3::splat(pad)).all()
                    && world.cmple(obj.aabb.max + DVec3::splat(pad)).all(),
                "pixel ({x},{y}) id {id} at {world:?} is outside {:?}",
                obj.aabb
            );
            let f = &r.resolved.features[id as usize - 1];
            let p = f.projector.project(world).x;
            let at = |p: f64| f.intensity_of_coordinate(&r.resolved.transfers, p);
            let (v0, vm, vp) = (at(p), at(p - delta), at(p + delta));
            let (lo, hi) = (v0.min(vm).min(vp), v0.max(vm).max(vp));
            let gpu = g.intensity[k] as f64;
            let err = (gpu - v0).abs();
            let input = r.resolved.transfers[f.transfer].eval(p);
            let band = if f.gradient.q > 0 {
                (f.levels[1] - f.levels[0]) / f.gradient.q as f64
            } else {
                0.0
            };
            // Next to an edge of (nearly) hard bands, within the f32 resolution
            // of i^p · q, a pixel may take either band.
            let jumps = f.gradient.q > 0 && f.gradient.f >= 0.99;
            let at_edge = jumps
                && (band_edge_distance(input, &f.gradient) < EDGE_ZONE
                    || band_edge_input_distance(input, &f.gradient) < delta);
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
        }
    }
    c
}
