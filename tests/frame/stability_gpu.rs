//! The stability grid on the GPU (lavapipe in CI): ω evaluated by the
//! shader code itself at every grid input, and one rendered sweep image
//! whose objects cover every (q, f, p) of the grid.

use projtex::gpu::{Device, Instance};
use projtex::math::gradient::Formula;
use projtex::math::stability::{check, grid_inputs, grid_params, GridReport};
use projtex::render::omega_probe::OmegaProbe;

#[test]
fn shader_omega_passes_the_grid() {
    let instance = Instance::new(true).unwrap();
    let log = instance.log.clone();
    let device = Device::new(instance, None).unwrap();
    let probe = OmegaProbe::new(&device).unwrap();
    let mut total = GridReport::default();
    let mut failures = Vec::new();
    for g in grid_params() {
        // Every edge up to q = 255; every 64th (and the last) of q = 65535.
        // Vulkan lets devices flush denormal floats to zero, and lavapipe
        // does: an input below f32::MIN_POSITIVE reaches ω as 0, where the
        // reference, with p = 0.01, gives ~0.4. Such inputs cannot come
        // from a projected coordinate in practice; docs/accuracy.md has the
        // measured figure with them left in.
        let inputs: Vec<f32> = grid_inputs(&g, 4_000, if g.q > 255 { 64 } else { 1 })
            .into_iter()
            .filter(|x| !x.is_subnormal())
            .collect();
        let packed: Vec<[f32; 4]> = inputs
            .iter()
            .map(|&i| [i, g.q as f32, g.f as f32, g.p as f32])
            .collect();
        let out = probe.evaluate(&packed, Formula::Canonical).unwrap();
        let r = check(&g, &inputs, &out);
        if !r.passes() {
            failures.push(format!("{g:?}: {r:?}"));
        }
        total.add(&r);
    }
    eprintln!("GPU grid on {}: {total:?}", device.name);
    drop(probe);
    drop(device);
    assert_eq!((log.errors(), log.warnings()), (0, 0), "{:?}", log.messages());
    assert!(
        failures.is_empty(),
        "{} parameter sets fail on the GPU:\n{}",
        failures.len(),
        failures.join("\n")
    );
}

/// Metric bands: the shader's ω at real band counts (partial last bands,
/// fewer than one band, up to the largest accepted), every fade.
#[test]
fn shader_omega_passes_the_metric_grid() {
    use projtex::math::stability::{check_metric, metric_grid_inputs, GRID_F, METRIC_GRID_Q};
    let instance = Instance::new(true).unwrap();
    let log = instance.log.clone();
    let device = Device::new(instance, None).unwrap();
    let probe = OmegaProbe::new(&device).unwrap();
    let mut total = GridReport::default();
    let mut failures = Vec::new();
    for &q in &METRIC_GRID_Q {
        for &f in &GRID_F {
            let (q32, f32_) = (q as f32, f as f32);
            let inputs: Vec<f32> = metric_grid_inputs(q32 as f64, 4_000, if q > 255.0 { 64 } else { 1 })
                .into_iter()
                .filter(|x| !x.is_subnormal())
                .collect();
            let packed: Vec<[f32; 4]> = inputs.iter().map(|&i| [i, q32, f32_, 1.0]).collect();
            let out = probe.evaluate(&packed, Formula::Canonical).unwrap();
            let r = check_metric(q32 as f64, f32_ as f64, &inputs, &out);
            if !r.passes() {
                failures.push(format!("q = {q}, f = {f}: {r:?}"));
            }
            total.add(&r);
        }
    }
    eprintln!("metric GPU grid on {}: {total:?}", device.name);
    drop(probe);
    drop(device);
    assert_eq!((log.errors(), log.warnings()), (0, 0), "{:?}", log.messages());
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn shader_listing_shows_its_documented_faults() {
    let instance = Instance::new(true).unwrap();
    let device = Device::new(instance, None).unwrap();
    let probe = OmegaProbe::new(&device).unwrap();
    let out = probe
        .evaluate(
            &[[0.3, 4.0, 1.0, 1.0], [1.0, 7.0, 0.5, 1.0], [1.0, 255.0, 0.5, 1.0]],
            Formula::PaperListing,
        )
        .unwrap();
    eprintln!("listing on the GPU: {out:?}");
    assert!(!out[0].is_finite() || out[0] != out[0], "f = 1: {}", out[0]);
    assert!((out[1] - 1.125).abs() < 1e-5, "{}", out[1]);
    assert!(out[2] > 1.0);
}

mod sweep {
    use glam::DVec3;
    use projtex::app::{self, RenderJob};
    use projtex::camera::{Camera, DepthConvention};
    use projtex::math::stability::{GRID_F, GRID_P, GRID_Q};
    use projtex::scene::builder::{Primitive, SceneBuilder};
    use projtex::scene::Scene;
    use projtex::style::Style;
    use serde_json::json;

    use crate::common::{assert_validation_clean, compare_with_reference};

    const COLS: usize = GRID_F.len() * GRID_P.len();

    /// One unit quad per (q, f, p): rows are q, columns (f, p).
    fn sweep_scene() -> Scene {
        let mut b = SceneBuilder::new("parameter sweep");
        for (row, _) in GRID_Q.iter().enumerate() {
            for col in 0..COLS {
                let o = DVec3::new(col as f64 * 1.1, -(row as f64) * 1.1, 0.0);
                let positions = vec![
                    o,
                    o + DVec3::new(1.0, 0.0, 0.0),
                    o + DVec3::new(1.0, 1.0, 0.0),
                    o + DVec3::new(0.0, 1.0, 0.0),
                ];
                b.add_object(
                    format!("q{row}_c{col}"),
                    None,
                    vec![Primitive {
                        positions,
                        normals: Some(vec![DVec3::Z; 4]),
                        indices: vec![0, 1, 2, 0, 2, 3],
                        source_vertices: 4,
                    }],
                );
            }
        }
        let mut s = b.build();
        s.up = DVec3::Y;
        s
    }

    /// Every quad's gradient runs along x over p ∈ [−0.1, 1.1].
    fn sweep_style() -> Style {
        let mut objects = Vec::new();
        for (row, q) in GRID_Q.iter().enumerate() {
            for (fi, f) in GRID_F.iter().enumerate() {
                for (pi, p) in GRID_P.iter().enumerate() {
                    let index = row * COLS + fi * GRID_P.len() + pi;
                    objects.push(json!({
                        "index": index,
                        "gradient": {"q": q, "f": f, "p": p, "levels": [0.0, 1.0]},
                        "projector": {"direction": [1, 0, 0], "scale": 1.0 / 1.2}
                    }));
                }
            }
        }
        Style::from_value(&json!({ "objects": objects }), "sweep", std::path::Path::new(".")).unwrap()
    }

    /// The sweep in perspective and, with the same framing at the plane, in
    /// an orthographic view.
    #[test]
    fn sweep_image_matches_the_reference() {
        for ortho in [false, true] {
            sweep_in(ortho);
        }
    }

    fn sweep_in(ortho: bool) {
        let scene = sweep_scene();
        let extent = [64 * COLS as u32, 64 * GRID_Q.len() as u32];
        let centre = scene.aabb.centre();
        let size = scene.aabb.size();
        // Straight down onto the plane, so every quad gets the same pixels.
        let fov_y = 20f64.to_radians();
        let dist = (size.y * 0.5 / (fov_y * 0.5).tan())
            .max(size.x * 0.5 / (fov_y * 0.5).tan() / (extent[0] as f64 / extent[1] as f64))
            * 1.05;
        let camera = Camera {
            eye: centre + DVec3::Z * dist,
            target: centre,
            up: DVec3::Y,
            fov_y,
            near: dist * 0.5,
            far: dist * 2.0,
            depth: DepthConvention::Reverse,
            projection: projtex::camera::Projection::Perspective,
        }
        .with_projection(ortho);
        let job = RenderJob {
            validate: true,
            read_gbuffer: true,
            no_edges: true,
            no_unsharp: true,
            camera: Some(camera),
            ..RenderJob::new(extent)
        };
        let r = app::render_scene(scene, sweep_style(), &job).unwrap();
        assert_validation_clean(&r);
        let ids: std::collections::HashSet<u32> = r.gbuffer.as_ref().unwrap().ids.iter().copied().collect();
        assert_eq!(
            ids.len(),
            GRID_Q.len() * COLS + 1,
            "every quad (and the background) is visible"
        );
        let c = compare_with_reference(&r, 1e-5);
        eprintln!(
            "sweep (orthographic: {ortho}): {} pixels within 1/255 (max {:.3}/255); {} stiff pixels, worst {:.2e} outside the reference's range, {:.4} bands at edges",
            c.compared,
            c.max_error * 255.0,
            c.stiff,
            c.max_stiff_excess,
            c.max_stiff_bands
        );
        assert!(c.max_error <= 1.0 / 255.0 + 1e-6, "max error {}", c.max_error);
        assert!(
            c.max_stiff_excess == 0.0,
            "a stiff pixel is off by {}",
            c.max_stiff_excess
        );
        assert!(c.max_stiff_bands <= 1.0 + 1e-2);
    }
}
