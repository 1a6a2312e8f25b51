//! Extreme geometry for the projector, on the GPU: directions along and
//! 1e-7 off each axis, scales near 0 and very large, objects of size 1e-6
//! and 1e6, scenes offset by up to 1e7, flat objects and a single
//! triangle. The projected coordinate read back (q = 0, p = 1, levels
//! [0, 1]: the intensity is the coordinate) must match the f64 reference
//! within 1/255 of the gradient's span.

use glam::{DAffine3, DVec3};
use projtex::app::{self, RenderJob, RenderReport};
use projtex::math::projector::{extent_along, Projector};
use projtex::render::settings::Origin;
use projtex::scene::builder::{Primitive, SceneBuilder};
use projtex::scene::shapes::cuboid;
use projtex::scene::Scene;
use projtex::style::Style;
use serde_json::json;

use crate::common::assert_validation_clean;

fn box_scene(size: DVec3, offset: DVec3) -> Scene {
    let mut b = SceneBuilder::new("box");
    b.add_object(
        "box",
        None,
        vec![cuboid(size)
            .transformed(&DAffine3::from_translation(offset))
            .into_primitive()],
    );
    let mut s = b.build();
    s.up = DVec3::Z;
    s
}

fn flat_scene(offset: DVec3) -> Scene {
    let mut b = SceneBuilder::new("flat");
    let quad = [
        DVec3::ZERO,
        DVec3::new(2.0, 0.0, 0.0),
        DVec3::new(2.0, 1.0, 0.0),
        DVec3::new(0.0, 1.0, 0.0),
    ];
    b.add_object(
        "quad",
        None,
        vec![Primitive {
            positions: quad.iter().map(|p| *p + offset).collect(),
            normals: Some(vec![DVec3::Z; 4]),
            indices: vec![0, 1, 2, 0, 2, 3],
            source_vertices: 4,
        }],
    );
    let tri = [
        DVec3::new(0.0, 2.0, 0.5),
        DVec3::new(1.5, 2.2, 0.7),
        DVec3::new(0.4, 3.0, 0.2),
    ];
    b.add_object(
        "triangle",
        None,
        vec![Primitive {
            positions: tri.iter().map(|p| *p + offset).collect(),
            normals: None,
            indices: vec![0, 1, 2],
            source_vertices: 3,
        }],
    );
    let mut s = b.build();
    s.up = DVec3::Z;
    s
}

fn style(direction: DVec3, scale: f64) -> Style {
    let v = json!({"defaults": {
        "gradient": {"q": 0, "f": 0, "p": 1, "levels": [0, 1]},
        "projector": {"direction": [direction.x, direction.y, direction.z], "scale": scale}
    }});
    Style::from_value(&v, "extremes", std::path::Path::new(".")).unwrap()
}

/// Largest |p_gpu − p_ref| over pixels whose reference lies in
/// [0.02, 0.98] (away from the clamp), and how many there were.
fn coordinate_error(r: &RenderReport) -> (f64, usize) {
    let g = r.gbuffer.as_ref().unwrap();
    let unproject = r.camera.unprojector(r.origin, g.extent);
    let [w, h] = g.extent;
    let mut worst: f64 = 0.0;
    let mut n = 0;
    for y in 0..h {
        for x in 0..w {
            let k = (y * w + x) as usize;
            if g.ids[k] == 0 {
                continue;
            }
            let world = unproject.world(x, y, g.depth[k] as f64);
            let p = r.resolved.features[g.ids[k] as usize - 1].projector.project(world).x;
            if (0.02..=0.98).contains(&p) {
                worst = worst.max((g.intensity[k] as f64 - p).abs());
                n += 1;
            }
        }
    }
    (worst, n)
}

fn render(scene: Scene, style: Style, origin: Origin) -> RenderReport {
    let mut job = RenderJob {
        validate: true,
        read_gbuffer: true,
        no_edges: true,
        no_unsharp: true,
        ..RenderJob::new([160, 120])
    };
    job.settings.origin = origin;
    let r = app::render_scene(scene, style, &job).unwrap();
    assert_validation_clean(&r);
    r
}

#[test]
fn projected_coordinate_survives_extreme_geometry() {
    let tilt = 1e-7;
    let mut cases: Vec<(String, Scene, DVec3, f64, Origin, bool)> = Vec::new();
    let size = DVec3::new(2.0, 1.5, 1.0);
    for (name, d) in [
        ("x", DVec3::X),
        ("y", DVec3::Y),
        ("z", DVec3::Z),
        ("-x", -DVec3::X),
        ("-y", -DVec3::Y),
        ("-z", -DVec3::Z),
    ] {
        cases.push((
            format!("direction {name}"),
            box_scene(size, DVec3::splat(3.0)),
            d,
            1.0,
            Origin::SceneCentre,
            true,
        ));
        let off = (d + d.any_orthonormal_vector() * tilt).normalize();
        cases.push((
            format!("direction {name} + 1e-7"),
            box_scene(size, DVec3::splat(3.0)),
            off,
            1.0,
            Origin::SceneCentre,
            true,
        ));
    }
    for s in [1e-3, 1e3] {
        cases.push((
            format!("scale {s:e}"),
            box_scene(size, DVec3::ZERO),
            DVec3::X,
            s,
            Origin::SceneCentre,
            true,
        ));
    }
    for k in [1e-6, 1e6] {
        cases.push((
            format!("object size {k:e}"),
            box_scene(size * k, DVec3::splat(k)),
            DVec3::X,
            1.0,
            Origin::SceneCentre,
            true,
        ));
    }
    for off in [1e3, 1e6, 1e7] {
        let o = DVec3::new(off, -0.7 * off, 0.3 * off);
        cases.push((
            format!("offset {off:e}, rebased"),
            box_scene(size, o),
            DVec3::X,
            1.0,
            Origin::SceneCentre,
            true,
        ));
        // Without rebasing f32 world coordinates lose the object at 1e6 and
        // beyond: reported, not asserted.
        cases.push((
            format!("offset {off:e}, world coordinates"),
            box_scene(size, o),
            DVec3::X,
            1.0,
            Origin::World,
            false,
        ));
    }
    cases.push((
        "flat quad and triangle".into(),
        flat_scene(DVec3::ZERO),
        DVec3::new(1.0, 0.3, 0.0),
        1.0,
        Origin::SceneCentre,
        true,
    ));
    cases.push((
        "flat, offset 1e7".into(),
        flat_scene(DVec3::splat(1e7)),
        DVec3::new(1.0, 0.3, 0.0),
        1.0,
        Origin::SceneCentre,
        true,
    ));

    let mut failures = Vec::new();
    eprintln!("{:<36} {:>8} {:>14}", "case", "pixels", "max |Δp|·255");
    for (name, scene, d, s, origin, must) in cases {
        let r = render(scene, style(d, s), origin);
        let (err, n) = coordinate_error(&r);
        eprintln!("{name:<36} {n:>8} {:>14.4}", err * 255.0);
        if must && (n == 0 || err > 1.0 / 255.0) {
            failures.push(format!("{name}: {n} pixels, max error {:.3}/255", err * 255.0));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// A line and a single point rasterize to nothing; their projectors must
/// still be finite, with the documented extent fallbacks.
#[test]
fn degenerate_objects_get_finite_projectors() {
    let line = [DVec3::ZERO, DVec3::new(1e-6, 2e-6, 0.0)];
    let e = extent_along(line.iter().copied(), DVec3::new(5e-7, 1e-6, 0.0), DVec3::Z);
    assert!(
        e > 0.0 && e.is_finite(),
        "a line seen end-on falls back to its length: {e}"
    );
    let point = [DVec3::splat(1e7)];
    assert_eq!(extent_along(point.iter().copied(), DVec3::splat(1e7), DVec3::X), 1.0);
    let p = Projector::new(DVec3::splat(1e7), DVec3::X, 1.0, 1.0).unwrap();
    let m = p.matrix(DVec3::splat(1e7));
    assert!(m.is_finite());
    assert!(
        Projector::new(DVec3::ZERO, DVec3::ZERO, 1.0, 1.0).is_err(),
        "zero direction is an error"
    );
    assert!(
        Projector::new(DVec3::ZERO, DVec3::X, 0.0, 1.0).is_err(),
        "zero scale is an error"
    );
    assert!(
        Projector::new(DVec3::ZERO, DVec3::X, 1e-300, 1.0).is_ok(),
        "tiny scales are allowed"
    );
}
