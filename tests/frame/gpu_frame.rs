//! The frame on lavapipe with the validation layer on: the G-buffer against
//! the f64 reference, the enhancement pass on and off, the transfer array,
//! the highlight, and the validation canary.

use projtex::app::{self, RenderJob, RenderReport};
use projtex::render::settings::Selection;
use projtex::scene::default_scene::default_scene;
use projtex::style::Style;
use serde_json::json;

use crate::common::{assert_validation_clean, compare_with_reference};

fn job(extent: [u32; 2]) -> RenderJob {
    RenderJob {
        validate: true,
        read_gbuffer: true,
        ..RenderJob::new(extent)
    }
}

/// A style that exercises every gradient and transfer path at once.
fn mixed_style() -> Style {
    let v = json!({
        "defaults": {"gradient": {"q": 0, "f": 0, "p": 1, "levels": [0.2, 1.0]}},
        "objects": [
            {"index": 0, "gradient": {"q": 4, "f": 1.0}},
            {"index": 1, "gradient": {"q": 5, "f": 0.6, "p": 1.4}},
            {"index": 2, "transfer": {"curve": [[0, 0.1], [0.4, 0.7], [1, 0.9]]}},
            {"index": 3, "transfer": {"gray": 0.5}},
            {"index": 4, "gradient": {"p": 2.0}, "projector": {"direction": [0, 0, 1], "scale": 2.0}},
            {"index": 5, "gradient": {"q": 7, "f": 0.3}, "transfer": {"curve": [[0, 1], [1, 0]], "interpolation": "linear"}},
            {"index": 6, "projector": {"direction": "aabb", "symmetric": true}},
            {"index": 7, "gradient": {"q": 3, "f": 1.0, "p": 0.5}}
        ]
    });
    Style::from_value(&v, "test style", std::path::Path::new(".")).unwrap()
}

#[test]
fn gbuffer_matches_the_f64_reference() {
    let r = app::render_scene(default_scene(), mixed_style(), &job([256, 192])).unwrap();
    assert_validation_clean(&r);
    let c = compare_with_reference(&r, 1e-5);
    eprintln!(
        "compared {} pixels, max error {:.3}/255; {} stiff pixels (band edges), worst {:.2e} outside the reference's range, {:.3} bands",
        c.compared,
        c.max_error * 255.0,
        c.stiff,
        c.max_stiff_excess,
        c.max_stiff_bands
    );
    assert!(c.compared > 10_000, "too few covered pixels: {}", c.compared);
    assert!(c.max_error <= 1.0 / 255.0, "max error {} exceeds 1/255", c.max_error);
    // Faces that sit exactly on a band edge (an object's end faces at p = 0
    // and p = 1, a face through the anchor at p = 0.5) put whole faces
    // there; they must stay a small share.
    assert!(c.stiff * 20 < c.compared, "{} stiff pixels", c.stiff);
    assert!(
        c.max_stiff_excess == 0.0,
        "a stiff pixel is off by {}",
        c.max_stiff_excess
    );
    assert!(c.max_stiff_bands <= 1.0 + 1e-3);
}

#[test]
fn enhancement_pass_is_skipped_when_off_and_changes_pixels_when_on() {
    let off = RenderJob {
        no_edges: true,
        no_unsharp: true,
        read_gbuffer: false,
        ..job([200, 150])
    };
    let on = RenderJob {
        read_gbuffer: false,
        ..job([200, 150])
    };
    let r_off = app::render(&off).unwrap();
    let r_on = app::render(&on).unwrap();
    assert_validation_clean(&r_off);
    assert_validation_clean(&r_on);
    let names = |r: &RenderReport| r.passes.iter().map(|p| p.name).collect::<Vec<_>>();
    assert_eq!(names(&r_off), ["gbuffer", "display"]);
    // The display composite is folded into the enhancement's last dispatch.
    assert_eq!(names(&r_on), ["gbuffer", "enhance"]);
    assert!(
        r_off.images.iter().all(|n| !n.starts_with("enhance")),
        "{:?}",
        r_off.images
    );
    assert!(
        r_off.images.iter().all(|n| !n.contains("normal")),
        "normals are only for edges: {:?}",
        r_off.images
    );
    assert!(
        r_on.images.iter().any(|n| n.contains("packed")),
        "edges read the packed target: {:?}",
        r_on.images
    );
    assert!(
        !r_off.vertex_normals,
        "no edges and no lighting: normals are not uploaded"
    );
    assert!(r_on.vertex_normals);
    let changed = r_off
        .image
        .pixels()
        .zip(r_on.image.pixels())
        .filter(|(a, b)| a != b)
        .count();
    assert!(changed > 500, "only {changed} pixels changed");
    // Edges alone: no blur images.
    let edges_only = app::render(&RenderJob {
        no_unsharp: true,
        read_gbuffer: false,
        ..job([200, 150])
    })
    .unwrap();
    assert_validation_clean(&edges_only);
    assert!(
        edges_only.images.iter().all(|n| !n.contains("blur")),
        "{:?}",
        edges_only.images
    );
}

#[test]
fn every_pass_has_a_gpu_time() {
    let r = app::render(&RenderJob {
        frames: 3,
        read_gbuffer: false,
        ..job([128, 96])
    })
    .unwrap();
    assert_validation_clean(&r);
    for p in &r.passes {
        let ms = p.gpu_ms.unwrap_or_else(|| panic!("{} has no timestamp", p.name));
        assert!(ms > 0.0 && ms.is_finite(), "{}: {ms}", p.name);
    }
}

#[test]
fn highlight_tints_only_selected_objects() {
    let plain = app::render(&RenderJob {
        no_edges: true,
        no_unsharp: true,
        ..job([160, 120])
    })
    .unwrap();
    let g = plain.gbuffer.as_ref().unwrap();
    let target = g.ids[(60 * 160 + 80) as usize];
    assert_ne!(target, 0, "the centre pixel shows an object");
    let lit = app::render(&RenderJob {
        no_edges: true,
        no_unsharp: true,
        selection: Selection {
            ids: vec![target],
            reference: None,
        },
        ..job([160, 120])
    })
    .unwrap();
    assert_validation_clean(&lit);
    for (k, (a, b)) in plain.image.pixels().zip(lit.image.pixels()).enumerate() {
        if g.ids[k] == target {
            assert_ne!(a, b, "selected pixel {k} not tinted");
        } else {
            assert_eq!(a, b, "unselected pixel {k} changed");
        }
    }
}

#[test]
fn editing_a_curve_uploads_only_its_layer() {
    use projtex::gpu::{Device, Instance};
    use projtex::render::{RenderSettings, Renderer};
    use projtex::transfer::{Interpolation, TransferFn};
    let scene = default_scene();
    let style = mixed_style();
    let resolved = style.resolve(&scene).unwrap();
    let instance = Instance::new(true).unwrap();
    let log = instance.log.clone();
    let device = Device::new(instance, None).unwrap();
    let settings = RenderSettings {
        label_objects: true,
        ..RenderSettings::new([64, 48])
    };
    let mut r = Renderer::new(&device, &scene, &resolved, &style.look, settings).unwrap();
    let arr = r.transfer_array().expect("two curves need the array");
    assert_eq!(arr.layers, 2);
    assert_eq!(arr.texels, 128);
    let initial = arr.bytes_uploaded;
    assert_eq!(initial, 2 * 128 * 4);
    let index = resolved.transfers.iter().position(|t| t.needs_texture()).unwrap();
    let edited = TransferFn::Curve {
        points: vec![[0.0, 0.3], [1.0, 0.6]],
        interpolation: Interpolation::Linear,
    };
    r.update_transfer(index, &edited).unwrap();
    assert_eq!(r.transfer_array().unwrap().bytes_uploaded - initial, 128 * 4);
    assert!(
        r.update_transfer(0, &TransferFn::None).is_err(),
        "the identity has no layer"
    );
    drop(r);
    drop(device);
    assert_eq!((log.errors(), log.warnings()), (0, 0), "{:?}", log.messages());
}

/// The validation layer really runs and its errors are counted: a leaked
/// sampler is reported when the device is destroyed.
#[test]
fn validation_canary_counts_a_leak() {
    use ash::vk;
    use projtex::gpu::{Device, Instance};
    let instance = Instance::new(true).unwrap();
    let log = instance.log.clone();
    let device = Device::new(instance, None).unwrap();
    // SAFETY: a valid create info; the sampler is leaked on purpose.
    let _leaked = unsafe { device.raw.create_sampler(&vk::SamplerCreateInfo::default(), None) }.unwrap();
    drop(device);
    assert!(log.errors() > 0, "the leak was not reported: {:?}", log.messages());
}

/// Every evaluation path of the frame matches the reference: analytic
/// curves to within float rounding, 8-bit intensity to within half a step
/// plus the f16 path's error, baked ω at 1024 texels in RMS.
#[test]
fn evaluation_paths_match_the_reference() {
    use projtex::render::settings::{CurveEval, IntensityFormat, OmegaEval};
    type Case = (&'static str, fn(&mut RenderJob), f64);
    let cases: [Case; 3] = [
        (
            "analytic curves",
            |j| j.settings.curves = CurveEval::Analytic,
            1.0 / 255.0,
        ),
        (
            "8-bit intensity",
            |j| j.settings.intensity = IntensityFormat::Unorm8,
            0.6 / 255.0,
        ),
        (
            "baked ω, 1024 texels",
            |j| j.settings.omega = OmegaEval::Baked { texels: 1024 },
            f64::INFINITY,
        ),
    ];
    for (name, change, max_error) in cases {
        let mut j = job([200, 150]);
        change(&mut j);
        let r = app::render_scene(default_scene(), mixed_style(), &j).unwrap();
        assert_validation_clean(&r);
        let c = compare_with_reference(&r, 1e-5);
        eprintln!(
            "{name}: {} pixels, max {:.3}/255, rms {:.3}/255",
            c.compared,
            c.max_error * 255.0,
            c.rms_error * 255.0
        );
        assert!(c.compared > 5_000, "{name}: {} pixels compared", c.compared);
        assert!(c.max_error <= max_error, "{name}: max error {}", c.max_error);
        assert!(c.rms_error <= 2.0 / 255.0, "{name}: rms error {}", c.rms_error);
    }
}

/// `"formula": "paper-listing"` renders Listing 1 as printed: it matches
/// its own f64 reference, and goes above the levels' top where the
/// canonical formula never does.
#[test]
fn paper_listing_option_renders_the_listing() {
    use projtex::math::gradient::Formula;
    let v = json!({"defaults": {"gradient": {"q": 7, "f": 0.5, "p": 1, "levels": [0, 1], "formula": "paper-listing"}}});
    let style = Style::from_value(&v, "listing", std::path::Path::new(".")).unwrap();
    let r = app::render_scene(default_scene(), style, &job([200, 150])).unwrap();
    assert_validation_clean(&r);
    assert!(r
        .resolved
        .features
        .iter()
        .all(|f| f.gradient.formula == Formula::PaperListing));
    let c = compare_with_reference(&r, 1e-5);
    eprintln!(
        "paper listing: {} pixels, max {:.3}/255, {} stiff",
        c.compared,
        c.max_error * 255.0,
        c.stiff
    );
    assert!(c.max_error <= 1.0 / 255.0);
    let above = r
        .gbuffer
        .as_ref()
        .unwrap()
        .intensity
        .iter()
        .filter(|&&i| i > 1.0)
        .count();
    assert!(above > 0, "the listing exceeds 1 near p = 1");
}

/// 4× MSAA with every pass on is validation clean, and smooths edges: the
/// output differs from the single-sampled one, mostly at silhouettes.
#[test]
fn msaa_frame_is_clean_and_resolves_edges() {
    let mut j = RenderJob {
        validate: true,
        ..RenderJob::new([160, 120])
    };
    let single = app::render(&j).unwrap();
    j.settings.samples = 4;
    let msaa = app::render(&j).unwrap();
    assert_validation_clean(&msaa);
    let changed = single
        .image
        .pixels()
        .zip(msaa.image.pixels())
        .filter(|(a, b)| a != b)
        .count();
    assert!(changed > 100, "MSAA changed only {changed} pixels");
    let mut standard = RenderJob {
        validate: true,
        ..RenderJob::new([160, 120])
    };
    standard.settings.depth = projtex::camera::DepthConvention::Standard;
    assert_validation_clean(&app::render(&standard).unwrap());
}

/// Phong, Cel and Gooch on a tilted quad, whose normal is known exactly,
/// against the f64 reference of each model; γ and ω apply on top.
#[test]
fn comparison_models_match_their_reference() {
    use glam::DVec3;
    use projtex::scene::builder::{Primitive, SceneBuilder};
    use projtex::shading::{key_light, ShadingModel};
    let normal = DVec3::new(0.3, 0.5, 1.0).normalize();
    let (u, v) = projtex::math::projector::orthonormal_frame(normal);
    let corners: Vec<DVec3> = [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)]
        .iter()
        .map(|&(a, b)| u * a + v * b)
        .collect();
    let mut b = SceneBuilder::new("quad");
    b.add_object(
        "quad",
        None,
        vec![Primitive {
            positions: corners,
            normals: Some(vec![normal; 4]),
            indices: vec![0, 1, 2, 0, 2, 3],
            source_vertices: 4,
        }],
    );
    let scene = b.build();
    for model in [ShadingModel::Phong, ShadingModel::Cel, ShadingModel::Gooch] {
        let v = json!({"defaults": {"shading": model.name(), "gradient": {"q": 0, "p": 1.5, "levels": [0.1, 0.9]}}});
        let style = Style::from_value(&v, "models", std::path::Path::new(".")).unwrap();
        let r = app::render_scene(
            scene.clone(),
            style,
            &RenderJob {
                no_edges: true,
                no_unsharp: true,
                ..job([96, 96])
            },
        )
        .unwrap();
        assert_validation_clean(&r);
        let g = r.gbuffer.as_ref().unwrap();
        let unproject = r.camera.unprojector(r.origin, g.extent);
        let f = &r.resolved.features[0];
        let to_eye_cam = (r.camera.eye - r.camera.target).normalize();
        let light = key_light(to_eye_cam, r.camera.up);
        let (mut n, mut worst) = (0, 0.0f64);
        for y in 0..96 {
            for x in 0..96 {
                let k = (y * 96 + x) as usize;
                if g.ids[k] == 0 {
                    continue;
                }
                let world = unproject.world(x, y, g.depth[k] as f64);
                let to_eye = (r.camera.eye - world).normalize();
                let facing = if normal.dot(to_eye) < 0.0 { -normal } else { normal };
                let base = model.base_intensity(f.projector.project(world).x, facing, to_eye, light);
                let mut expected = f.intensity_of_coordinate(&r.resolved.transfers, base);
                if model == ShadingModel::Gooch {
                    // The red channel of the cool-to-warm ramp.
                    expected = 0.15 + (0.85 - 0.15) * expected;
                }
                // Cel steps are hard: pixels at a step may take either side.
                let steps = facing.dot(to_eye).max(0.0) * 4.0;
                let step_zone = model == ShadingModel::Cel && (steps - steps.round()).abs() < 1e-3;
                if !step_zone {
                    worst = worst.max((g.intensity[k] as f64 - expected).abs());
                    n += 1;
                }
            }
        }
        eprintln!("{}: {n} pixels, max error {:.3}/255", model.name(), worst * 255.0);
        assert!(n > 2000, "{}: {n} pixels", model.name());
        assert!(worst <= 1.0 / 255.0, "{}: max error {}", model.name(), worst);
    }
}

/// A transparent figure over white is the white-background render within
/// 2/255, with and without MSAA and with the enhancement on; alpha is 255
/// inside parts, 0 on empty background away from them, and fractional only
/// where samples or the unsharp mask's darkening say so.
#[test]
fn transparent_background_composited_over_white_is_the_white_render() {
    for samples in [1, 4] {
        let mut job = RenderJob {
            validate: true,
            ..RenderJob::new([200, 150])
        };
        job.settings.samples = samples;
        let white = app::render(&job).unwrap();
        job.transparent = true;
        let clear = app::render(&job).unwrap();
        assert_validation_clean(&clear);
        let (mut worst, mut opaque, mut empty, mut partial) = (0.0f64, 0, 0, 0);
        for (w, c) in white.image.pixels().zip(clear.image.pixels()) {
            let a = c.0[3] as f64 / 255.0;
            for ch in 0..3 {
                let over = c.0[ch] as f64 / 255.0 * a + (1.0 - a);
                worst = worst.max((over - w.0[ch] as f64 / 255.0).abs());
            }
            match c.0[3] {
                255 => opaque += 1,
                0 => empty += 1,
                _ => partial += 1,
            }
        }
        eprintln!(
            "samples {samples}: worst {:.2}/255; alpha 255: {opaque}, 0: {empty}, between: {partial}",
            worst * 255.0
        );
        assert!(worst <= 2.0 / 255.0, "samples {samples}: {:.2}/255", worst * 255.0);
        assert!(
            opaque > 5_000 && empty > 3_000,
            "samples {samples}: {opaque} opaque, {empty} empty"
        );
        assert!(partial > 0 && partial < opaque, "samples {samples}: {partial} partial");
        assert_eq!(
            white.image.pixels().filter(|p| p.0[3] != 255).count(),
            0,
            "the white render is opaque"
        );
    }
}

/// Every sample count against the f64 reference of 16 samples per pixel
/// (the G-buffer at 4× the size, each sample's f64 value, box-filtered):
/// the silhouette error falls with each step, 9 and 36 samples stay within
/// the anti-aliasing goal's 12/255 there, and every count is within
/// 1.5/255 RMS away from silhouettes. With supersampling the enhancement reads
/// the middle texel of each pixel, which sits where the one-sample frame
/// samples: its factor is that frame's, so edges keep their widths.
#[test]
fn every_sample_count_against_the_supersampled_f64_reference() {
    let extent = [160, 120];
    let plain = |samples: u32, edges: bool| {
        let mut job = RenderJob {
            validate: true,
            no_edges: !edges,
            no_unsharp: !edges,
            read_enhance: edges,
            ..RenderJob::new(extent)
        };
        job.settings.samples = samples;
        let r = app::render(&job).unwrap();
        assert_validation_clean(&r);
        r
    };
    let big = app::render(&RenderJob {
        read_gbuffer: true,
        no_edges: true,
        no_unsharp: true,
        ..RenderJob::new([extent[0] * 4, extent[1] * 4])
    })
    .unwrap();
    let reference = projtex::accuracy::supersampled_reference(&big.reference_frame().unwrap(), 1.0, 4);
    let mut last = f64::INFINITY;
    for samples in projtex::render::settings::SAMPLE_COUNTS {
        let e = projtex::accuracy::image_error(&plain(samples, false).image, &reference, None);
        eprintln!(
            "samples {samples}: rms {:.2}/255, silhouettes {:.2}/255 ({} pixels), max {:.1}/255",
            e.rms * 255.0,
            e.silhouette_rms * 255.0,
            e.silhouette_pixels,
            e.max * 255.0
        );
        assert!(
            e.silhouette_rms < last,
            "samples {samples}: {} after {last}",
            e.silhouette_rms
        );
        last = e.silhouette_rms;
        // Away from silhouettes every count shades like the reference.
        let n = reference.values.len() as f64;
        let s = e.silhouette_pixels as f64;
        let interior = ((e.rms.powi(2) * n - e.silhouette_rms.powi(2) * s) / (n - s))
            .max(0.0)
            .sqrt();
        eprintln!("  away from silhouettes: rms {:.2}/255", interior * 255.0);
        // Sub-pixel parts (bolt heads, thin edges) that 16 samples miss and
        // 9 or 36 catch count here too.
        assert!(
            interior <= 1.5 / 255.0,
            "samples {samples}: interior rms {}/255",
            interior * 255.0
        );
        if samples >= 9 {
            assert!(e.silhouette_rms <= 12.0 / 255.0, "samples {samples}: {e:?}");
        }
    }
    let one = plain(1, true);
    let nine = plain(9, true);
    let (f1, f9) = (one.enhance.unwrap(), nine.enhance.unwrap());
    let edges = |f: &[f32]| f.iter().filter(|&&x| x < 0.5).count();
    let same = f1.iter().zip(&f9).filter(|(a, b)| (*a - *b).abs() <= 1e-3).count();
    eprintln!(
        "edge pixels: {} with 1 sample, {} with 9; {same} of {} factors equal",
        edges(&f1),
        edges(&f9),
        f1.len()
    );
    assert!(edges(&f1) > 500);
    assert!(same * 1000 >= f1.len() * 999, "{same} of {} factors equal", f1.len());
}
