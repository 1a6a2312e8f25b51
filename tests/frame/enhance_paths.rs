//! Every way of computing the enhancement renders the image of the separate
//! full-resolution reference (blur x, blur y, edges and combine, display),
//! on the sizes, looks and formats that take different shader variants:
//! odd widths, one-pixel images, every blur window, edges or unsharp mask
//! alone, a selection highlight, colour (Gooch) and 8-bit intensities.

use projtex::app::{self, RenderJob, RenderReport};
use projtex::render::settings::{EnhanceMethod, IntensityFormat, Selection, Tile};
use projtex::scene::default_scene::default_scene;
use projtex::shading::ShadingModel;
use projtex::style::Style;

use crate::common::assert_validation_clean;

/// The image and the enhancement factor of one render.
fn render(method: EnhanceMethod, look: &Look, extent: [u32; 2]) -> RenderReport {
    let mut style = Style::default();
    style.look.edges.enabled = look.edges;
    style.look.unsharp.enabled = look.unsharp;
    style.look.unsharp.sigma = look.sigma;
    let mut job = RenderJob {
        validate: true,
        read_enhance: true,
        shading: look.shading,
        selection: look.selection.clone(),
        ..RenderJob::new(extent)
    };
    job.settings.enhance = method;
    job.settings.intensity = look.intensity;
    let r = app::render_scene(default_scene(), style, &job).unwrap();
    assert_validation_clean(&r);
    r
}

#[derive(Clone, Debug)]
struct Look {
    edges: bool,
    unsharp: bool,
    sigma: f64,
    shading: Option<ShadingModel>,
    selection: Selection,
    intensity: IntensityFormat,
}

impl Default for Look {
    fn default() -> Self {
        Self {
            edges: true,
            unsharp: true,
            sigma: 3.0,
            shading: None,
            selection: Selection::default(),
            intensity: IntensityFormat::Float16,
        }
    }
}

/// The largest channel difference and the number of pixels that differ.
fn difference(a: &image::RgbaImage, b: &image::RgbaImage) -> (u8, usize) {
    let mut max = 0;
    let mut n = 0;
    for (p, q) in a.pixels().zip(b.pixels()) {
        let d = p.0.iter().zip(q.0).map(|(x, y)| x.abs_diff(y)).max().unwrap();
        max = max.max(d);
        n += usize::from(d > 0);
    }
    (max, n)
}

/// `method` against the separate reference: at most 1/255 anywhere, and
/// on at most one pixel in 2,000 (in practice a rounding of the last bit
/// of a sum that the two compilers order alike but fuse differently).
fn assert_matches_reference(method: EnhanceMethod, look: &Look, extent: [u32; 2]) {
    let reference = render(EnhanceMethod::Separate, look, extent);
    let other = render(method, look, extent);
    let (max, n) = difference(&reference.image, &other.image);
    let pixels = (extent[0] * extent[1]) as usize;
    assert!(
        max <= 1 && n * 2000 <= pixels.max(2000),
        "{method:?} {look:?} at {extent:?}: {n} pixels differ, by up to {max}/255"
    );
    let (f, g) = (reference.enhance.unwrap(), other.enhance.unwrap());
    let far = f.iter().zip(&g).filter(|(a, b)| (*a - *b).abs() > 1e-5).count();
    assert!(far * 2000 <= pixels.max(2000), "{method:?}: {far} factors differ");
}

#[test]
fn runs_match_the_reference() {
    let look = Look::default();
    for extent in [[160, 120], [97, 61], [1, 40], [33, 1]] {
        assert_matches_reference(EnhanceMethod::Runs, &look, extent);
    }
}

#[test]
fn runs_match_the_reference_for_every_blur_window() {
    // Radii 2, 6, 9, 12 and 16: each window of shaders/blur_window.glsl.
    for sigma in [0.5, 2.0, 3.0, 4.0, 5.3] {
        let look = Look {
            sigma,
            ..Look::default()
        };
        assert_matches_reference(EnhanceMethod::Runs, &look, [120, 90]);
    }
}

#[test]
fn runs_match_the_reference_with_one_part_off() {
    for (edges, unsharp) in [(true, false), (false, true)] {
        let look = Look {
            edges,
            unsharp,
            ..Look::default()
        };
        assert_matches_reference(EnhanceMethod::Runs, &look, [97, 61]);
    }
}

#[test]
fn runs_match_the_reference_with_colour_highlight_and_8_bit_intensity() {
    let looks = [
        Look {
            shading: Some(ShadingModel::Gooch),
            ..Look::default()
        },
        Look {
            selection: Selection {
                ids: vec![3, 5, 40],
                reference: Some(5),
            },
            ..Look::default()
        },
        Look {
            intensity: IntensityFormat::Unorm8,
            ..Look::default()
        },
    ];
    for look in &looks {
        assert_matches_reference(EnhanceMethod::Runs, look, [120, 90]);
    }
}

#[test]
fn shared_tiles_match_the_reference() {
    for tile in [Tile::T16x16, Tile::T32x8] {
        assert_matches_reference(EnhanceMethod::SharedTile(tile), &Look::default(), [97, 61]);
    }
}

#[test]
fn a_blur_too_wide_for_the_window_falls_back_to_the_separate_passes() {
    let look = Look {
        sigma: 8.0,
        ..Look::default()
    };
    let r = render(EnhanceMethod::Runs, &look, [64, 48]);
    let names: Vec<&str> = r.passes.iter().map(|p| p.name).collect();
    assert_eq!(names, ["gbuffer", "enhance", "display"]);
}
