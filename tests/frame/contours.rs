//! Metric bands and contour lines on the GPU (lavapipe in CI): the rendered
//! intensity of metric bands against the f64 reference, the on-screen width
//! of contour lines measured in the read-back image, the contour variant
//! and buffer only where a style draws contours, and the legend.

use glam::DVec3;
use projtex::app::{self, RenderJob, RenderReport};
use projtex::camera::{Camera, DepthConvention};
use projtex::scene::builder::{Primitive, SceneBuilder};
use projtex::scene::Scene;
use projtex::style::Style;
use serde_json::{json, Value};

use crate::common::{assert_validation_clean, compare_with_reference};

/// A 2 × 1.2 plane through the origin, its long axis along x turned by
/// `tilt` degrees about y (away from a camera on +z).
fn plane(tilt: f64) -> Scene {
    let (s, c) = tilt.to_radians().sin_cos();
    let x = DVec3::new(c, 0.0, -s);
    let y = DVec3::Y;
    let positions = vec![-x - 0.6 * y, x - 0.6 * y, x + 0.6 * y, -x + 0.6 * y];
    let mut b = SceneBuilder::new("tilted plane");
    b.add_object(
        "plane",
        None,
        vec![Primitive {
            positions,
            normals: Some(vec![x.cross(y); 4]),
            indices: vec![0, 1, 2, 0, 2, 3],
            source_vertices: 4,
        }],
    );
    let mut scene = b.build();
    scene.up = DVec3::Y;
    scene
}

/// Looking down −z at the origin from 4 units, 30° vertical field of view.
fn camera() -> Camera {
    Camera {
        eye: DVec3::new(0.0, 0.0, 4.0),
        target: DVec3::ZERO,
        up: DVec3::Y,
        fov_y: 30f64.to_radians(),
        near: 1.0,
        far: 10.0,
        depth: DepthConvention::Reverse,
        projection: projtex::camera::Projection::Perspective,
    }
}

const EXTENT: [u32; 2] = [800, 400];

fn render(scene: Scene, style: Value) -> RenderReport {
    render_with(scene, style, camera())
}

fn render_with(scene: Scene, style: Value, camera: Camera) -> RenderReport {
    let style = Style::from_value(&style, "bands.json", std::path::Path::new(".")).unwrap();
    let job = RenderJob {
        validate: true,
        read_gbuffer: true,
        no_edges: true,
        no_unsharp: true,
        camera: Some(camera),
        ..RenderJob::new(EXTENT)
    };
    let r = app::render_scene(scene, style, &job).unwrap();
    assert_validation_clean(&r);
    r
}

/// 10.5 bands along the plane's 2 units (a partial last band), constant
/// white so that a pixel's darkness is the line's coverage.
fn contour_style(tilt: f64, width_px: f64, turn: f64) -> Value {
    let (s, c) = tilt.to_radians().sin_cos();
    let (st, ct) = turn.to_radians().sin_cos();
    // The band direction, turned by `turn` inside the plane.
    let d = DVec3::new(c, 0.0, -s) * ct + DVec3::Y * st;
    json!({"defaults": {
        "gradient": {"band_length": 2.0 / 10.5, "f": 0.0, "levels": [1.0, 1.0],
                     "contours": {"width_px": width_px, "strength": 1.0}},
        "projector": {"direction": [d.x, d.y, d.z]}
    }})
}

/// Per image row of the middle third (where every row crosses the whole
/// plane, also at its far end under perspective), per line the row
/// crosses: the summed coverage of the run of covered pixels. The first
/// and last run of a row are left out: a slanted line may be cut there by
/// the plane's border.
fn run_widths(r: &RenderReport) -> Vec<f64> {
    let g = r.gbuffer.as_ref().unwrap();
    let [w, h] = g.extent;
    let mut widths = Vec::new();
    for y in h / 3..2 * h / 3 {
        let mut runs = Vec::new();
        let mut run = 0.0;
        for x in 0..w {
            let k = (y * w + x) as usize;
            let cov = if g.ids[k] == 0 {
                0.0
            } else {
                (1.0 - g.intensity[k] as f64).max(0.0)
            };
            if cov > 0.0 {
                run += cov;
            } else if run > 0.0 {
                runs.push(run);
                run = 0.0;
            }
        }
        if runs.len() > 2 {
            widths.extend(&runs[1..runs.len() - 1]);
        }
    }
    widths
}

fn stats(v: &[f64]) -> (f64, f64, f64) {
    let mean = v.iter().sum::<f64>() / v.len() as f64;
    let lo = v.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = v.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    (mean, lo, hi)
}

/// The line profile's samples sum to the width exactly (a box of the width
/// convolved with a pixel, sampled once per pixel), so what is left is the
/// one-pixel difference the screen derivative is taken over under
/// perspective (under 1% here) and the half-float intensity (1e-3 per
/// pixel): 3% + 0.03 px bounds both with margin. Every line crossing of
/// every row is compared, so a staircase (rows alternating wide and
/// narrow) fails too.
#[test]
fn contour_lines_have_the_requested_width_at_two_tilts() {
    contour_widths(camera());
}

/// The same in an orthographic view of the same framing.
#[test]
fn contour_lines_have_the_requested_width_in_an_orthographic_view() {
    contour_widths(camera().with_projection(true));
}

fn contour_widths(camera: Camera) {
    for (tilt, width, turn) in [
        (20.0, 1.0, 0.0),
        (20.0, 2.5, 0.0),
        (65.0, 1.0, 0.0),
        (65.0, 2.5, 0.0),
        // Slanted lines (30° from vertical on screen): a row crosses a line
        // over width / cos 30°.
        (0.0, 1.5, 30.0),
    ] {
        let r = render_with(plane(tilt), contour_style(tilt, width, turn), camera);
        let expect = width / turn.to_radians().cos();
        let widths = run_widths(&r);
        assert!(widths.len() > 500, "{tilt}°: {} line crossings", widths.len());
        let (mean, lo, hi) = stats(&widths);
        eprintln!(
            "tilt {tilt}°, turn {turn}°, width {width} px: measured {mean:.4} px per line (crossings {lo:.4}..{hi:.4}), expected {expect:.4}"
        );
        // Across a slanted line a row samples the profile every cos θ
        // pixels rather than every pixel, so one row's sum depends on where
        // the line falls between pixel centres (measured ±6% at 30°); the
        // mean over rows is still exact.
        let tol = if turn == 0.0 {
            0.03 * expect + 0.03
        } else {
            0.1 * expect
        };
        assert!(
            (lo - expect).abs() <= tol && (hi - expect).abs() <= tol,
            "tilt {tilt}°, width {width}: crossings measure {lo}..{hi}, expected {expect} ± {tol}"
        );
        assert!((mean - expect).abs() <= 0.01 * expect, "mean {mean}, expected {expect}");
    }
}

/// Metric bands without contours: every pixel against the f64 reference,
/// including the partial last band.
#[test]
fn metric_bands_match_the_reference() {
    let style = json!({"defaults": {
        "gradient": {"band_length": 2.0 / 6.3, "f": 0.5, "levels": [0.1, 0.9]},
        "projector": {"direction": [20f64.to_radians().cos(), 0.0, -20f64.to_radians().sin()]}
    }});
    let r = render(plane(20.0), style);
    let bands = r.resolved.features[0].bands();
    assert!((bands - 6.3).abs() < 1e-6, "{bands}");
    let c = compare_with_reference(&r, 1e-5);
    eprintln!("metric bands: {c:?}");
    assert!(c.compared > 50_000, "{c:?}");
    assert!(c.max_error <= 1.0 / 255.0 + 1e-6, "{c:?}");
    assert_eq!(c.max_stiff_excess, 0.0, "{c:?}");
}

/// No contours, no variant, no buffer; with contours, the buffer is
/// listed and the images are the same.
#[test]
fn contours_cost_nothing_when_unused() {
    let plain = render(plane(20.0), json!({"defaults": {"gradient": {"band_length": 0.2}}}));
    let lines = render(plane(20.0), contour_style(20.0, 1.0, 0.0));
    assert!(plain.buffers.is_empty(), "{:?}", plain.buffers);
    assert_eq!(lines.buffers, ["contour parameters"]);
    assert_eq!(plain.images, lines.images);
    // Strength 0 draws nothing and so needs nothing.
    let off = render(
        plane(20.0),
        json!({"defaults": {"gradient": {"band_length": 0.2, "contours": {"strength": 0}}}}),
    );
    assert!(off.buffers.is_empty());
}

/// The legend changes the lower left corner and nothing else.
#[test]
fn legend_draws_in_the_corner_only() {
    let r = render(plane(20.0), json!({"defaults": {"gradient": {"band_length": 0.01}}}));
    let mut with = r.image.clone();
    let legend = projtex::legend::draw(&mut with, &r.resolved, projtex::legend::SceneUnit::METRE, None).unwrap();
    assert_eq!(legend.labels, ["5 x 10 mm"]);
    let [x0, y0, w, h] = legend.rect;
    assert!(x0 < 50 && y0 + h > EXTENT[1] - 50, "lower left: {:?}", legend.rect);
    let mut changed_inside = 0;
    for (x, y, p) in with.enumerate_pixels() {
        let inside = (x0..x0 + w).contains(&x) && (y0..y0 + h).contains(&y);
        if inside {
            changed_inside += (p != r.image.get_pixel(x, y)) as usize;
        } else {
            assert_eq!(p, r.image.get_pixel(x, y), "({x}, {y}) outside the legend changed");
        }
    }
    assert!(changed_inside > (w * h / 4) as usize, "{changed_inside}");
    // Nothing to label without metric bands.
    let q = render(plane(20.0), json!({"defaults": {"gradient": {"q": 4}}}));
    let mut img = q.image.clone();
    let e = projtex::legend::draw(&mut img, &q.resolved, projtex::legend::SceneUnit::METRE, None).unwrap_err();
    assert!(e.contains("band_length"), "{e}");
}

/// In an orthographic view the legend's bar is drawn to the image's scale:
/// its dark and light segments span N band lengths to the nearest pixel.
#[test]
fn orthographic_legend_bars_are_true_to_scale() {
    let r = render(plane(20.0), json!({"defaults": {"gradient": {"band_length": 0.01}}}));
    let mut img = r.image.clone();
    let (height, per_unit) = (0.37, EXTENT[1] as f64 / 0.37);
    let camera = projtex::camera::Camera {
        projection: projtex::camera::Projection::Orthographic { height },
        ..r.camera
    };
    assert_eq!(projtex::legend::pixels_per_unit(&camera, EXTENT[1]), Some(per_unit));
    let legend =
        projtex::legend::draw(&mut img, &r.resolved, projtex::legend::SceneUnit::METRE, Some(per_unit)).unwrap();
    let n = projtex::legend::scale_bar_bands(0.01 * per_unit);
    assert_eq!(legend.labels, [format!("{n} x 10 mm")]);
    // The bar's frame: the first row of the bar whose pixels are the frame's.
    let [x0, y0, _, h] = legend.rect;
    let dark = |x: u32, y: u32| img.get_pixel(x, y).0[0] == 30;
    let y = (y0..y0 + h).find(|&y| dark(x0 + 8, y)).expect("the bar");
    let width = (x0 + 8..img.width()).take_while(|&x| dark(x, y)).count() as f64;
    let want = n as f64 * 0.01 * per_unit;
    assert!((width - want).abs() <= 0.5, "bar {width} px, {n} bands are {want} px");
}

/// In a session (the window's model): a scale edit keeps the bands metric,
/// an edit that adds contours gets them (a new renderer with the variant),
/// and a band length the f32 path cannot draw is refused, changing nothing.
#[test]
fn session_edits_keep_bands_metric() {
    use projtex::interact::Session;
    use projtex::look::{Contours, ObjectStyle};
    let style = Style::from_value(
        &json!({"defaults": {"gradient": {"band_length": 0.2, "levels": [1.0, 1.0]}}}),
        "bands.json",
        std::path::Path::new("."),
    )
    .unwrap();
    let job = RenderJob {
        validate: true,
        camera: Some(camera()),
        ..RenderJob::new([200, 100])
    };
    let mut s = Session::new(plane(20.0), style, &job).unwrap();
    let before = s.resolved().features[0].bands();
    assert!(!s.renderer().has_contours());
    s.set_objects(
        &[1],
        &ObjectStyle {
            scale: Some(3.0),
            ..ObjectStyle::default()
        },
    )
    .unwrap();
    let f = &s.resolved().features[0];
    assert!((f.bands() - 3.0 * before).abs() < 1e-9, "{} vs {before}", f.bands());
    assert!((f.projector.scale * f.projector.extent / f.bands() - 0.2).abs() < 1e-12);
    let plain = s.screenshot().unwrap();
    let lines = Contours {
        width_px: 2.0,
        strength: 1.0,
    };
    s.set_objects(
        &[1],
        &ObjectStyle {
            contours: Some(lines),
            ..ObjectStyle::default()
        },
    )
    .unwrap();
    assert!(s.renderer().has_contours());
    assert_ne!(s.screenshot().unwrap(), plain, "the lines are drawn");
    let e = s
        .set_objects(
            &[1],
            &ObjectStyle {
                band_length: Some(1e-9),
                ..ObjectStyle::default()
            },
        )
        .unwrap_err();
    assert!(format!("{e:#}").contains("use a band length of at least"), "{e:#}");
    assert_eq!(s.resolved().features[0].band_length, Some(0.2));
    let report = s.finish(1, 0, false).unwrap();
    assert_validation_clean(&report);
    assert_eq!(report.buffers, ["contour parameters"]);
}
