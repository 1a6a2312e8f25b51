//! Orthographic views through the whole frame, with the validation layer
//! on: the G-buffer against the f64 reference, named views, and flat and
//! tilted planes at scene scales from 1e-3 to 1e5 on which the depth edges
//! and the unsharp mask (in linear depth) must find nothing.

use glam::{DQuat, DVec3};
use projtex::app::{self, RenderJob, RenderReport};
use projtex::camera::DepthConvention;
use projtex::framing::{NamedView, ProjectionKind};
use projtex::scene::builder::{Primitive, SceneBuilder};
use projtex::scene::default_scene::default_scene;
use projtex::scene::Scene;
use projtex::style::Style;

use crate::common::{assert_validation_clean, compare_with_reference};

/// 3σ of the default unsharp mask, in pixels.
const BORDER: i64 = 9;

#[test]
fn orthographic_gbuffer_matches_the_f64_reference() {
    for view in [NamedView::Iso, NamedView::Top, NamedView::Front, NamedView::Dimetric] {
        let job = RenderJob {
            validate: true,
            read_gbuffer: true,
            orbit: Some(view.orbit()),
            projection: Some(ProjectionKind::Orthographic),
            ..RenderJob::new([256, 192])
        };
        let r = app::render(&job).unwrap();
        assert_validation_clean(&r);
        assert!(r.camera.is_orthographic());
        let c = compare_with_reference(&r, 1e-5);
        eprintln!(
            "{view:?}: compared {} pixels, max error {:.3}/255, {} stiff",
            c.compared,
            c.max_error * 255.0,
            c.stiff
        );
        assert!(c.compared > 5_000, "{view:?}: {} pixels", c.compared);
        assert!(c.max_error <= 1.0 / 255.0, "{view:?}: max error {}", c.max_error);
        assert!(c.max_stiff_excess == 0.0, "{view:?}: {}", c.max_stiff_excess);
    }
}

/// Every named view frames the whole model: some object pixel touches a
/// margin band of the image, and none lies on the border row or column.
#[test]
fn named_views_frame_the_whole_model_in_both_projections() {
    let scene = default_scene();
    for projection in [ProjectionKind::Perspective, ProjectionKind::Orthographic] {
        for view in NamedView::ALL {
            let job = RenderJob {
                read_gbuffer: true,
                no_edges: true,
                no_unsharp: true,
                orbit: Some(view.orbit()),
                projection: Some(projection),
                ..RenderJob::new([160, 120])
            };
            let r = app::render_scene(scene.clone(), Style::default(), &job).unwrap();
            let g = r.gbuffer.as_ref().unwrap();
            let [w, h] = g.extent;
            let (mut x0, mut y0, mut x1, mut y1) = (w, h, 0, 0);
            for y in 0..h {
                for x in 0..w {
                    if g.ids[(y * w + x) as usize] != 0 {
                        (x0, y0, x1, y1) = (x0.min(x), y0.min(y), x1.max(x), y1.max(y));
                    }
                }
            }
            assert!(
                x0 > 0 && y0 > 0 && x1 < w - 1 && y1 < h - 1,
                "{view:?} {projection:?}: cut off"
            );
            let fills = (x1 - x0 + 1) as f64 / w as f64 >= 0.8 || (y1 - y0 + 1) as f64 / h as f64 >= 0.8;
            assert!(fills, "{view:?} {projection:?}: box {x0},{y0}..{x1},{y1}");
        }
    }
}

/// A square plane of side `size` around `centre`, turned by `tilt` about
/// the x axis, as a 16×16 grid of quads (triangle borders cross the view).
fn plane(size: f64, centre: DVec3, tilt_deg: f64) -> Scene {
    let n = 16;
    let turn = DQuat::from_rotation_x(tilt_deg.to_radians());
    let mut positions = Vec::new();
    for j in 0..=n {
        for i in 0..=n {
            let p = DVec3::new(i as f64 / n as f64 - 0.5, j as f64 / n as f64 - 0.5, 0.0) * size;
            positions.push(centre + turn * p);
        }
    }
    let mut indices = Vec::new();
    for j in 0..n {
        for i in 0..n {
            let a = (j * (n + 1) + i) as u32;
            let (b, c) = (a + 1, a + (n + 1) as u32);
            indices.extend([a, b, c, b, c + 1, c]);
        }
    }
    let count = positions.len();
    let mut sb = SceneBuilder::new("tilted plane");
    sb.add_object(
        "plane",
        None,
        vec![Primitive {
            positions,
            normals: Some(vec![turn * DVec3::Z; count]),
            indices,
            source_vertices: count as u64,
        }],
    );
    sb.build()
}

fn render_plane(scene: Scene, depth: DepthConvention) -> RenderReport {
    let mut job = RenderJob {
        validate: true,
        read_gbuffer: true,
        read_enhance: true,
        orbit: Some(NamedView::Front.orbit()),
        projection: Some(ProjectionKind::Orthographic),
        ..RenderJob::new([200, 150])
    };
    job.settings.depth = depth;
    let r = app::render_scene(scene, Style::default(), &job).unwrap();
    assert_validation_clean(&r);
    r
}

/// Plane pixels further than the unsharp mask's reach from the background
/// that the enhancement darkened, and the plane pixels looked at.
fn false_edges(r: &RenderReport) -> (usize, usize) {
    let g = r.gbuffer.as_ref().unwrap();
    let factor = r.enhance.as_ref().unwrap();
    let [w, h] = [g.extent[0] as i64, g.extent[1] as i64];
    let id = |x: i64, y: i64| {
        if x < 0 || y < 0 || x >= w || y >= h {
            0
        } else {
            g.ids[(y * w + x) as usize]
        }
    };
    let (mut dark, mut looked) = (0, 0);
    for y in 0..h {
        for x in 0..w {
            let inside = (-BORDER..=BORDER).all(|dy| (-BORDER..=BORDER).all(|dx| id(x + dx, y + dy) == 1));
            if !inside {
                continue;
            }
            looked += 1;
            if factor[(y * w + x) as usize] < 0.999 {
                dark += 1;
            }
        }
    }
    (dark, looked)
}

#[test]
fn flat_and_tilted_planes_have_no_false_edges_in_orthographic_views() {
    let mut failures = Vec::new();
    for scale in [1e-3, 1.0, 1e3, 1e5] {
        for tilt in [0.0, 45.0, 75.0] {
            // Away from the world origin by 1e3 sizes: positions are
            // rebased on the scene centre, so this must not matter.
            let centre = DVec3::new(1e3, -2e3, 5e2) * scale;
            for depth in [DepthConvention::Reverse, DepthConvention::Standard] {
                let r = render_plane(plane(scale, centre, tilt), depth);
                let (dark, looked) = false_edges(&r);
                eprintln!("scale {scale:e}, tilt {tilt}°, {depth:?}: {dark} of {looked} plane pixels darkened");
                assert!(looked > 1_000, "{scale} {tilt}: {looked} pixels");
                if dark > 0 {
                    failures.push(format!("scale {scale:e} tilt {tilt} {depth:?}: {dark}"));
                }
            }
        }
    }
    assert!(failures.is_empty(), "false edges: {failures:?}");
}

/// A step between two parallel planes is an edge, and the unsharp mask
/// darkens the far plane next to it: the orthographic depth still sees
/// depth differences (the test above cannot fail by seeing nothing).
#[test]
fn a_depth_step_is_found_in_an_orthographic_view() {
    // One object, two quads: the left one in front, the right one 0.3
    // behind it. Same id, so only depth can find the step.
    let mut positions = Vec::new();
    for (x0, x1, z) in [(-0.5, 0.0, 0.0), (0.0, 0.5, -0.3)] {
        positions.extend([
            DVec3::new(x0, -0.5, z),
            DVec3::new(x1, -0.5, z),
            DVec3::new(x0, 0.5, z),
            DVec3::new(x1, 0.5, z),
        ]);
    }
    let mut sb = SceneBuilder::new("step");
    sb.add_object(
        "step",
        None,
        vec![Primitive {
            positions,
            normals: Some(vec![DVec3::Z; 8]),
            indices: vec![0, 1, 2, 1, 3, 2, 4, 5, 6, 5, 7, 6],
            source_vertices: 8,
        }],
    );
    let r = render_plane(sb.build(), DepthConvention::Reverse);
    let factor = r.enhance.as_ref().unwrap();
    let darkened = factor.iter().filter(|&&f| f < 0.9).count();
    assert!(darkened > 50, "{darkened} darkened pixels");
}
