//! Colour ramps and projected 2D textures (docs/beyond/ramps.md): each
//! against its f64 reference, pixel by pixel, and absent from scenes that
//! do not use it.

use std::path::Path;

use glam::{DQuat, DVec3};
use projtex::app::{self, RenderJob, RenderReport};
use projtex::render::settings::{EnhanceMethod, OmegaEval};
use projtex::scene::builder::{Primitive, SceneBuilder};
use projtex::scene::default_scene::default_scene;
use projtex::scene::Scene;
use projtex::style::Style;
use serde_json::{json, Value};

use crate::common::{self, assert_validation_clean, projtex, temp_dir};

fn job(extent: [u32; 2]) -> RenderJob {
    RenderJob {
        validate: true,
        read_gbuffer: true,
        no_edges: true,
        no_unsharp: true,
        ..RenderJob::new(extent)
    }
}

fn ramp_style(space: &str, q: f64) -> Value {
    json!({"defaults": {
        "transfer": {"colors": [[0.0, "#1d3557"], [0.5, "#a8dadc"], [1.0, "#f1faee"]], "space": space},
        "gradient": {"q": q, "f": 0.5, "levels": [0.05, 0.95]}
    }})
}

/// Largest channel error of the output image against the f64 reference
/// colour, over pixels whose reference range over p ± 1e-5 is taken into
/// account (as gpu_frame.rs does for gray), and the pixels compared.
fn ramp_error(r: &RenderReport) -> (f64, usize) {
    let g = r.gbuffer.as_ref().expect("read back");
    let un = r.camera.unprojector(r.origin, g.extent);
    let (mut worst, mut n) = (0.0f64, 0);
    for y in 0..g.extent[1] {
        for x in 0..g.extent[0] {
            let k = (y * g.extent[0] + x) as usize;
            if g.ids[k] == 0 {
                continue;
            }
            let f = &r.resolved.features[g.ids[k] as usize - 1];
            let p = f.projector.project(un.world(x, y, g.depth[k] as f64)).x;
            let refs: Vec<[f64; 3]> = [-1e-5, 0.0, 1e-5]
                .iter()
                .map(|d| f.color_of_coordinate(&r.resolved.transfers, p + d))
                .collect();
            let px = r.image.get_pixel(x, y).0;
            for c in 0..3 {
                let lo = refs.iter().map(|v| v[c]).fold(f64::INFINITY, f64::min);
                let hi = refs.iter().map(|v| v[c]).fold(f64::NEG_INFINITY, f64::max);
                let v = px[c] as f64 / 255.0;
                worst = worst.max(lo - v).max(v - hi);
            }
            n += 1;
        }
    }
    (worst, n)
}

#[test]
fn colour_ramps_match_the_f64_reference() {
    for (space, q, omega) in [
        ("oklab", 0.0, OmegaEval::Shader),
        ("srgb", 0.0, OmegaEval::Shader),
        ("oklab", 4.0, OmegaEval::Shader),
        ("oklab", 4.0, OmegaEval::Baked { texels: 4096 }),
    ] {
        let style = Style::from_value(&ramp_style(space, q), "ramp", Path::new(".")).unwrap();
        let mut j = job([256, 192]);
        j.settings.omega = omega;
        let r = app::render_scene(default_scene(), style, &j).unwrap();
        assert_validation_clean(&r);
        assert!(r.images.iter().any(|i| i == "gbuffer colour"), "{:?}", r.images);
        let (worst, n) = ramp_error(&r);
        eprintln!(
            "{space} q={q} {omega:?}: {n} pixels, worst {:.3}/255 beyond the reference",
            worst * 255.0
        );
        assert!(n > 10_000, "{n} pixels");
        assert!(worst <= 1.0 / 255.0, "{space} q={q}: off by {:.3}/255", worst * 255.0);
    }
}

/// Edges and unsharp masking multiply a colour by the same factor as a
/// gray, in the fused and in the separate enhancement.
#[test]
fn enhancement_darkens_colour_like_gray() {
    let style = || Style::from_value(&ramp_style("oklab", 0.0), "ramp", Path::new(".")).unwrap();
    let plain = app::render_scene(default_scene(), style(), &job([200, 150])).unwrap();
    for method in [EnhanceMethod::Runs, EnhanceMethod::Separate] {
        let mut j = RenderJob {
            validate: true,
            read_enhance: true,
            ..RenderJob::new([200, 150])
        };
        j.settings.enhance = method;
        j.settings.keep_factor = true;
        let r = app::render_scene(default_scene(), style(), &j).unwrap();
        assert_validation_clean(&r);
        let factor = r.enhance.as_ref().expect("factor read back");
        let (mut worst, mut darkened) = (0.0f64, 0);
        for (k, (p, q)) in plain.image.pixels().zip(r.image.pixels()).enumerate() {
            darkened += usize::from(factor[k] < 0.9);
            for c in 0..3 {
                let want = p.0[c] as f64 / 255.0 * factor[k] as f64;
                worst = worst.max((q.0[c] as f64 / 255.0 - want).abs());
            }
        }
        assert!(darkened > 500, "{method:?}: {darkened} darkened pixels");
        // Both roundings to 8 bits.
        assert!(worst <= 1.01 / 255.0, "{method:?}: off by {:.2}/255", worst * 255.0);
    }
}

fn cli_images(dir: &Path, style: &Value) -> Vec<String> {
    std::fs::write(dir.join("style.json"), style.to_string()).unwrap();
    let o = projtex(
        dir,
        &[
            "render",
            "--style",
            "style.json",
            "--width",
            "64",
            "--height",
            "48",
            "--out",
            "out.png",
            "--json",
        ],
    );
    assert!(o.status.success(), "{}", common::stderr(&o));
    let v: Value = serde_json::from_slice(&o.stdout).unwrap();
    v["images"]
        .as_array()
        .unwrap()
        .iter()
        .map(|s| s.as_str().unwrap().to_owned())
        .collect()
}

/// Gray ramps (and gray textures) keep the one-channel target and array;
/// only a scene with a texture gets the texture array.
#[test]
fn unused_features_allocate_nothing() {
    let dir = temp_dir("ramps-json");
    checker(&dir.join("checker.png"));
    let gray = cli_images(
        &dir,
        &json!({"defaults": {"transfer": {"curve": [[0, 0.2], [1, 0.9]]}, "gradient": {"q": 3}}}),
    );
    assert!(gray.iter().any(|i| i == "transfer function array"), "{gray:?}");
    assert!(!gray
        .iter()
        .any(|i| i.contains("colour") || i.contains("rgba") || i.contains("projected")));
    let color = cli_images(&dir, &ramp_style("srgb", 2.0));
    assert!(color.iter().any(|i| i == "gbuffer colour"), "{color:?}");
    assert!(color.iter().any(|i| i == "transfer function array (rgba)"), "{color:?}");
    let textured = cli_images(
        &dir,
        &json!({"objects": [{"index": 0, "texture": {"image": "checker.png", "repeat": [2, 2]}}]}),
    );
    assert!(textured.iter().any(|i| i == "projected texture array"), "{textured:?}");
    assert!(
        !textured.iter().any(|i| i.contains("colour")),
        "a gray texture keeps the gray target"
    );
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn new_keys_are_checked_and_round_trip() {
    let dir = temp_dir("ramps-style");
    checker(&dir.join("checker.png"));
    let bad = |v: Value| Style::from_value(&v, "s.json", &dir).unwrap_err().to_string();
    let colors = |c: Value| json!({"defaults": {"transfer": {"colors": c}}});
    let e = bad(colors(json!([[0.0, "#1d3557"], [0.0, "#ffffff"]])));
    assert!(
        e.contains("defaults.transfer.colors") && e.contains("does not increase"),
        "{e}"
    );
    let e = bad(colors(json!([[0.0, "#1d3557"], [1.0, "white"]])));
    assert!(
        e.contains("defaults.transfer.colors[1][1]") && e.contains("not a colour"),
        "{e}"
    );
    let e = bad(colors(json!([[0.0, "#1d3557"], [1.5, "#ffffff"]])));
    assert!(e.contains("outside [0, 1]"), "{e}");
    let e = bad(json!({"defaults": {"transfer": {"gray": 0.5, "space": "srgb"}}}));
    assert!(e.contains("\"space\" belongs to \"colors\""), "{e}");
    let e = bad(json!({"defaults": {"transfer": {"colors": [[0, "#000"], [1, "#fff"]], "space": "lab"}}}));
    assert!(
        e.contains("defaults.transfer.space") && e.contains("oklab or srgb"),
        "{e}"
    );
    let e = bad(json!({"objects": [{"index": 0, "texture": {"image": "../x.png"}}]}));
    assert!(e.contains("objects[0].texture.image"), "{e}");
    let e = bad(json!({"objects": [{"index": 0, "texture": {"image": "checker.png", "mix": 2}}]}));
    assert!(e.contains("objects[0].texture.mix"), "{e}");
    let e = bad(json!({"objects": [{"index": 0, "texture": {"image": "checker.png", "repeat": [0, 1]}}]}));
    assert!(e.contains("objects[0].texture.repeat[0]"), "{e}");
    let e = bad(json!({"objects": [{"index": 0, "texture": {"image": "missing.png"}}]}));
    assert!(e.contains("objects[0].texture.image"), "{e}");

    let v = json!({
        "defaults": {"transfer": {"colors": [[0.0, "#1d3557"], [0.25, "#a8dadc"], [1.0, "#f1faee"]], "space": "srgb"}},
        "objects": [
            {"index": 0, "texture": {"image": "checker.png", "repeat": [3, 0.5], "mix": 0.75}},
            {"index": 1, "texture": "none"}
        ]
    });
    let a = Style::from_value(&v, "s.json", &dir).unwrap();
    let text = a.to_json_text();
    assert!(
        text.contains("\"#a8dadc\"") && text.contains("\"checker.png\""),
        "{text}"
    );
    let b = Style::parse(&text, "s.json", &dir).unwrap();
    assert_eq!(a.defaults, b.defaults);
    assert_eq!(a.overrides.len(), b.overrides.len());
    for (x, y) in a.overrides.iter().zip(&b.overrides) {
        assert_eq!(x.1, y.1);
    }
    std::fs::remove_dir_all(&dir).ok();
}

/// 8 × 8 cells of 32 texels, codes 50 and 200.
const CELLS: f64 = 8.0;
const DARK: f64 = 50.0 / 255.0;
const LIGHT: f64 = 200.0 / 255.0;

fn checker(path: &Path) {
    image::GrayImage::from_fn(256, 256, |x, y| {
        image::Luma([if (x / 32 + y / 32) % 2 == 0 { 50 } else { 200 }])
    })
    .save(path)
    .unwrap();
}

fn plate(rotation: DQuat) -> Scene {
    let corners: Vec<DVec3> = [(-1.0, -0.6), (1.0, -0.6), (1.0, 0.6), (-1.0, 0.6)]
        .iter()
        .map(|&(a, b)| rotation * DVec3::new(a, b, 0.0))
        .collect();
    let mut b = SceneBuilder::new("plate");
    b.add_object(
        "plate",
        None,
        vec![Primitive {
            positions: corners,
            normals: Some(vec![rotation * DVec3::Z; 4]),
            indices: vec![0, 1, 2, 0, 2, 3],
            source_vertices: 4,
        }],
    );
    b.build()
}

/// The read-back intensity of a checker-textured plate against the f64
/// checker at each pixel's (u, v), away from cell edges by more than the
/// filter's reach (three pixel footprints plus two texels).
fn check_texture(rotation: DQuat, repeat: [f64; 2]) {
    let dir = temp_dir("ramps-checker");
    checker(&dir.join("checker.png"));
    let v = json!({"defaults": {
        "transfer": {"gray": 1.0},
        "gradient": {"levels": [0, 1]},
        "texture": {"image": "checker.png", "repeat": repeat, "mix": 1}
    }});
    let style = Style::from_value(&v, "checker", &dir).unwrap();
    let r = app::render_scene(plate(rotation), style, &job([320, 320])).unwrap();
    assert_validation_clean(&r);
    let g = r.gbuffer.as_ref().unwrap();
    let f = &r.resolved.features[0];
    let tex = f.texture.as_ref().expect("the plate has a texture");
    let un = r.camera.unprojector(r.origin, g.extent);
    let [w, h] = g.extent;
    let uv = |x: u32, y: u32| {
        let k = (y * w + x) as usize;
        tex.uv(&f.projector, un.world(x, y, g.depth[k] as f64))
    };
    let (mut covered, mut compared, mut wrong) = (0, 0, 0);
    for y in 1..h - 1 {
        for x in 1..w - 1 {
            let k = (y * w + x) as usize;
            // Inside the silhouette, where the footprint below is measured.
            let row = w as usize;
            if [
                k - row - 1,
                k - row,
                k - row + 1,
                k - 1,
                k,
                k + 1,
                k + row - 1,
                k + row,
                k + row + 1,
            ]
            .iter()
            .any(|&i| g.ids[i] == 0)
            {
                continue;
            }
            covered += 1;
            let c = uv(x, y);
            let (dx, dy) = (uv(x + 1, y), uv(x, y + 1));
            let footprint = (0..2)
                .map(|a| (dx[a] - c[a]).abs().max((dy[a] - c[a]).abs()))
                .fold(0.0, f64::max);
            let cell = c.map(|t| t.rem_euclid(1.0) * CELLS);
            let edge = cell
                .iter()
                .map(|t| (t - t.round()).abs() / CELLS)
                .fold(f64::INFINITY, f64::min);
            if edge < 3.0 * footprint + 2.0 / 256.0 {
                continue;
            }
            compared += 1;
            let want = if (cell[0].floor() + cell[1].floor()) as i64 % 2 == 0 {
                DARK
            } else {
                LIGHT
            };
            wrong += usize::from((g.intensity[k] as f64 - want).abs() > 2.0 / 255.0);
        }
    }
    eprintln!("{rotation:?} repeat {repeat:?}: {covered} covered, {compared} compared, {wrong} wrong");
    assert!(compared * 4 > covered && covered > 10_000, "{compared} of {covered}");
    assert!(
        wrong * 1000 <= compared,
        "{wrong} of {compared} pixels differ from the checker"
    );
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn checker_texture_follows_the_projector_on_axis_aligned_and_tilted_objects() {
    check_texture(DQuat::IDENTITY, [1.0, 1.0]);
    check_texture(DQuat::from_euler(glam::EulerRot::XYZ, 0.35, -0.3, 0.8), [1.0, 2.0]);
}
