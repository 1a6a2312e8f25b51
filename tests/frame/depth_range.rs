//! A scene whose depth spans 1e-3 to 1e5 units: a small part 1e-3 in front
//! of the eye (which forces the near plane down to 5e-4) and a flat ground
//! plane seen at a grazing angle from 1e3 to 1e5. The depth-based edges and
//! the unsharp mask must find nothing on the plane. Run with both depth
//! conventions: reverse-Z must give 0; standard Z is reported.
//!
//! Perspective packs the far decades of one plane into the rows next to its
//! horizon, so one plane alone cannot show 1e-3 and 1e5 in one image; the
//! near part supplies the near end.

use glam::{DAffine3, DVec3};
use projtex::app::{self, RenderJob, RenderReport};
use projtex::camera::{Camera, DepthConvention};
use projtex::render::settings::Origin;
use projtex::scene::builder::{Primitive, SceneBuilder};
use projtex::scene::shapes::cuboid;
use projtex::scene::Scene;
use projtex::style::Style;

use crate::common::assert_validation_clean;

const FAR: f64 = 1e5;
const NEAR_PLANE_START: f64 = 500.0;
/// Object id of the plane (the first object).
const PLANE: u32 = 1;
/// 3σ of the default unsharp mask, in pixels.
const BORDER: u32 = 9;

/// The ground plane y = 0 in front of the eye, as a strip that widens with
/// distance like the view does: rows spaced geometrically from 1e-4 to
/// 1e5, so no triangle reaches behind the eye (huge triangles clipped at
/// the near plane lose depth precision in the rasterizer, which is not what
/// this test is about) and triangle borders cross the view everywhere.
fn plane() -> Scene {
    let (rows, cols) = (64, 8);
    let mut positions = Vec::new();
    let mut indices = Vec::new();
    for j in 0..=rows {
        let z = -NEAR_PLANE_START * (FAR / NEAR_PLANE_START).powf(j as f64 / rows as f64);
        let half = -z * 0.8;
        for i in 0..=cols {
            positions.push(DVec3::new(-half + 2.0 * half * i as f64 / cols as f64, 0.0, z));
        }
    }
    for j in 0..rows {
        for i in 0..cols {
            let a = (j * (cols + 1) + i) as u32;
            let b = a + 1;
            let c = a + (cols + 1) as u32;
            indices.extend([a, c, b, b, c, c + 1]);
        }
    }
    let count = positions.len();
    let mut sb = SceneBuilder::new("ground plane");
    sb.add_object(
        "plane",
        None,
        vec![Primitive {
            positions,
            normals: Some(vec![DVec3::Y; count]),
            indices,
            source_vertices: count as u64,
        }],
    );
    // The near part: a 2e-4 cube 1.2e-3 ahead of the eye, low and left.
    let (eye, forward) = eye_and_forward();
    let right = forward.cross(DVec3::Y).normalize();
    let centre = eye + forward * 1.2e-3 - right * 3e-4 - DVec3::Y * 2e-4;
    sb.add_object(
        "near part",
        None,
        vec![cuboid(DVec3::splat(2e-4))
            .transformed(&DAffine3::from_translation(centre))
            .into_primitive()],
    );
    sb.build()
}

/// The eye sits 1e3·sin 25° above the plane looking 5° down: the bottom of
/// the view meets the plane 1e3 away, the rows below the horizon reach 1e5.
fn eye_and_forward() -> (DVec3, DVec3) {
    let eye = DVec3::new(0.0, 1e3 * 25f64.to_radians().sin(), 0.0);
    (eye, DVec3::new(0.0, -(5f64.to_radians().tan()), -1.0).normalize())
}

fn camera(depth: DepthConvention) -> Camera {
    let (eye, forward) = eye_and_forward();
    Camera {
        eye,
        target: eye + forward,
        up: DVec3::Y,
        fov_y: 40f64.to_radians(),
        near: 5e-4,
        far: FAR * 2.0,
        depth,
        projection: projtex::camera::Projection::Perspective,
    }
}

fn render(depth: DepthConvention, edges: bool, unsharp: bool) -> RenderReport {
    let mut job = RenderJob {
        validate: true,
        read_gbuffer: true,
        read_enhance: true,
        no_edges: !edges,
        no_unsharp: !unsharp,
        camera: Some(camera(depth)),
        ..RenderJob::new([320, 240])
    };
    job.settings.depth = depth;
    // The eye sits at the world origin: with positions stored relative to
    // it, vertices 1e-4 from the eye keep their precision. Rebased on the
    // scene centre (5e4 away) f32 would quantise them to 4e-3 — coarser
    // than the eye's height above the plane.
    job.settings.origin = Origin::World;
    let r = app::render_scene(plane(), Style::default(), &job).unwrap();
    assert_validation_clean(&r);
    r
}

/// Pixels on the plane (not next to another object or the background,
/// where the plane's border is a real edge) that the enhancement darkened;
/// and the depth range of all covered pixels.
fn false_edges(r: &RenderReport) -> (usize, f64, f64) {
    let g = r.gbuffer.as_ref().unwrap();
    let unproject = r.camera.unprojector(r.origin, g.extent);
    let factor = r.enhance.as_ref().unwrap();
    let [w, h] = g.extent;
    let (mut n, mut near, mut far) = (0, f64::INFINITY, 0.0f64);
    for y in 0..h {
        for x in 0..w {
            let k = (y * w + x) as usize;
            if g.ids[k] == 0 {
                continue;
            }
            let p = unproject.world(x, y, g.depth[k] as f64);
            let dist = (p - r.camera.eye).length();
            near = near.min(dist);
            far = far.max(dist);
            // The unsharp mask rightly darkens near the plane's real borders
            // (its far edge against the background, the near part): skip
            // pixels within the Gaussian's reach (3σ) of another id.
            let reach = BORDER as i64;
            let near_border = (-reach..=reach).any(|dy| {
                (-reach..=reach).any(|dx| {
                    let (qx, qy) = (x as i64 + dx, y as i64 + dy);
                    qx < 0
                        || qy < 0
                        || qx >= w as i64
                        || qy >= h as i64
                        || g.ids[(qy as u32 * w + qx as u32) as usize] != PLANE
                })
            });
            if near_border {
                continue;
            }
            if factor[k] < 0.999 {
                n += 1;
            }
        }
    }
    (n, near, far)
}

#[test]
fn tilted_plane_has_no_false_edges_with_reverse_z() {
    let mut table = Vec::new();
    for depth in [DepthConvention::Reverse, DepthConvention::Standard] {
        for (edges, unsharp, what) in [
            (true, false, "edges"),
            (false, true, "unsharp mask"),
            (true, true, "both"),
        ] {
            let r = render(depth, edges, unsharp);
            let (n, near, far) = false_edges(&r);
            if std::env::var_os("PROJTEX_DEBUG_IMAGES").is_some() {
                r.image
                    .save(format!("/tmp/depth-{depth:?}-{}.png", what.replace(' ', "_")))
                    .unwrap();
            }
            eprintln!("{depth:?} {what}: {n} false edge pixels; visible depth {near:.2e} .. {far:.2e}");
            table.push((depth, what, n, near, far));
        }
    }
    for (depth, what, n, near, far) in &table {
        if *depth == DepthConvention::Reverse {
            assert!(*near < 2e-3 && *far > 5e4, "the image spans the range: {near} .. {far}");
            assert_eq!(*n, 0, "reverse-Z {what}: {n} false edge pixels");
        }
    }
    // Standard Z fails here, which is why it is not the default: depth
    // rounds to 1 (the clear value) beyond ~9e3, so the plane ends there,
    // and its steps make edges. The numbers are in docs/accuracy.md.
    let standard: usize = table
        .iter()
        .filter(|t| t.0 == DepthConvention::Standard)
        .map(|t| t.2)
        .sum();
    assert!(standard > 0, "standard Z was expected to show its precision loss");
}
