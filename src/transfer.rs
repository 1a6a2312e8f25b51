//! Intensity transfer functions γ: the optional map from the projected
//! coordinate p to an intensity before the gradient function ω (paper §3).
//!
//! Curves and images are baked into one layer each of the transfer texture
//! array; `none` and `gray` need no texture and cost nothing in the shader.

use std::path::{Path, PathBuf};
use std::sync::Arc;

use crate::color_ramp::ColorRamp;
use crate::image_file::{decode_bounded, decode_opened, ImageFileError};

/// Texels per layer unless the style says otherwise (the paper's figure).
pub const DEFAULT_TEXELS: u32 = 128;

/// A transfer image's file size, width and height. A 1D transfer function
/// needs a few hundred columns; these leave room for any real one while a
/// hostile image (a 16 KB PNG of 1×2²⁴ pixels) is refused before decoding.
pub const MAX_IMAGE_BYTES: u64 = 64 << 20;
pub const MAX_IMAGE_WIDTH: u32 = 65_536;
pub const MAX_IMAGE_HEIGHT: u32 = 4_096;
const MAX_IMAGE_DIMS: [u32; 2] = [MAX_IMAGE_WIDTH, MAX_IMAGE_HEIGHT];
/// What the decoder may allocate for one transfer image.
pub const MAX_IMAGE_ALLOC: u64 = 512 << 20;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Interpolation {
    /// Straight segments between the control points.
    Linear,
    /// Monotone cubic Hermite (Fritsch–Carlson): smooth, never overshoots.
    Smooth,
}

#[derive(Clone, Debug, PartialEq)]
pub enum TransferFn {
    /// γ(p) = p.
    None,
    /// γ(p) = constant gray value.
    Gray(f64),
    /// A curve through control points (x strictly increasing in [0, 1]).
    Curve {
        points: Vec<[f64; 2]>,
        interpolation: Interpolation,
    },
    /// A 1D image: the average of each column's luminance, left to right.
    /// The samples are shared by every object (and edit) that uses them.
    Image { path: PathBuf, samples: Arc<[f64]> },
    /// A colour ramp: γ(p) = p, and the ramp maps levels(ω(p)) to a colour
    /// (src/color_ramp.rs); baked into an RGBA layer.
    Colors(ColorRamp),
}

impl TransferFn {
    /// Whether this function needs a layer of the texture array.
    pub fn needs_texture(&self) -> bool {
        matches!(self, Self::Curve { .. } | Self::Image { .. } | Self::Colors(_))
    }

    /// The colour ramp, where this function is one.
    pub fn ramp(&self) -> Option<&ColorRamp> {
        match self {
            Self::Colors(r) => Some(r),
            _ => None,
        }
    }

    /// The f64 reference γ(x); x is clamped to [0, 1].
    pub fn eval(&self, x: f64) -> f64 {
        let x = if x.is_nan() { 0.0 } else { x.clamp(0.0, 1.0) };
        match self {
            Self::None | Self::Colors(_) => x,
            Self::Gray(g) => *g,
            Self::Curve { points, interpolation } => eval_curve(points, *interpolation, x),
            Self::Image { samples, .. } => eval_samples(samples, x),
        }
    }

    /// Samples γ at `n` texel centres spaced so that texel 0 holds γ(0) and
    /// texel n−1 holds γ(1); the shader addresses them with
    /// `u = (x·(n−1) + 0.5) / n`.
    pub fn bake(&self, n: u32) -> Vec<f32> {
        let n = n.max(2);
        (0..n).map(|k| self.eval(k as f64 / (n - 1) as f64) as f32).collect()
    }

    /// The layer of an RGBA transfer array: a ramp's colours, or γ as gray
    /// (r = g = b, a = 1), at the same texel centres as [`Self::bake`].
    pub fn bake_rgba(&self, n: u32) -> Vec<f32> {
        match self {
            Self::Colors(r) => r.bake_rgba(n),
            _ => gray_to_rgba(&self.bake(n)),
        }
    }

    /// Loads a 1D transfer image (any width, any height; rows are averaged).
    /// Only a regular file is read; its size and dimensions are checked
    /// against the limits above before any pixel is decoded.
    pub fn from_image(path: &Path) -> Result<Self, ImageFileError> {
        let what = format!("transfer image {}", path.display());
        let img = decode_bounded(path, &what, MAX_IMAGE_BYTES, MAX_IMAGE_DIMS, MAX_IMAGE_ALLOC)?;
        Self::from_decoded(path, &what, &img)
    }

    /// A transfer image a style names: `rel` opened beneath the style's
    /// folder `base` (see `confine::Folder`), then read as
    /// [`Self::from_image`] does. Errors are whole messages.
    pub fn from_image_inside(base: &Path, rel: &Path) -> Result<Self, String> {
        let opened = crate::confine::open_inside(base, rel)
            .map_err(|e| format!("transfer image {:?} {e}", rel.display().to_string()))?;
        let path = opened.path.clone();
        let what = format!("transfer image {}", path.display());
        decode_opened(opened, &what, MAX_IMAGE_BYTES, MAX_IMAGE_DIMS, MAX_IMAGE_ALLOC)
            .and_then(|img| Self::from_decoded(&path, &what, &img))
            .map_err(|e| e.full_message())
    }

    fn from_decoded(path: &Path, what: &str, img: &image::DynamicImage) -> Result<Self, ImageFileError> {
        let luma = img.to_luma32f();
        let (w, h) = luma.dimensions();
        if w < 2 {
            return Err(ImageFileError::Narrow {
                what: what.to_owned(),
                width: w,
            });
        }
        let samples = (0..w)
            .map(|x| (0..h).map(|y| luma.get_pixel(x, y).0[0] as f64).sum::<f64>() / h as f64)
            .collect();
        Ok(Self::Image {
            path: path.to_owned(),
            samples,
        })
    }
}

impl TransferFn {
    /// The same function with an image path written relative to `dir`
    /// when the image lies inside it (a saved style names its images the
    /// way a style file must: relative, inside its folder).
    pub fn relative_to(&self, dir: &Path) -> Self {
        match self {
            Self::Image { path, samples } => Self::Image {
                path: crate::confine::relative_inside(dir, path).unwrap_or_else(|| path.clone()),
                samples: samples.clone(),
            },
            other => other.clone(),
        }
    }
}

/// Gray texels as RGBA ones.
pub fn gray_to_rgba(gray: &[f32]) -> Vec<f32> {
    gray.iter().flat_map(|&v| [v, v, v, 1.0]).collect()
}

/// Validates curve control points: at least two, x strictly increasing in
/// [0, 1], y in [0, 1].
pub fn check_curve(points: &[[f64; 2]]) -> Result<(), String> {
    if points.len() < 2 {
        return Err(format!("a curve needs at least 2 points, got {}", points.len()));
    }
    for (k, p) in points.iter().enumerate() {
        if !(0.0..=1.0).contains(&p[0]) || !(0.0..=1.0).contains(&p[1]) {
            return Err(format!("point {k} = {p:?} is outside [0, 1]²"));
        }
        if k > 0 && p[0] <= points[k - 1][0] {
            return Err(format!("point {k}: x = {} does not increase", p[0]));
        }
    }
    Ok(())
}

fn eval_samples(s: &[f64], x: f64) -> f64 {
    let t = x * (s.len() - 1) as f64;
    let k = (t.floor() as usize).min(s.len() - 2);
    let u = t - k as f64;
    s[k] * (1.0 - u) + s[k + 1] * u
}

fn eval_curve(pts: &[[f64; 2]], interp: Interpolation, x: f64) -> f64 {
    let first = pts[0];
    let last = pts[pts.len() - 1];
    if x <= first[0] {
        return first[1];
    }
    if x >= last[0] {
        return last[1];
    }
    let k = pts.windows(2).position(|w| x < w[1][0]).unwrap_or(pts.len() - 2);
    let (p0, p1) = (pts[k], pts[k + 1]);
    let h = p1[0] - p0[0];
    let t = (x - p0[0]) / h;
    match interp {
        Interpolation::Linear => p0[1] + (p1[1] - p0[1]) * t,
        Interpolation::Smooth => {
            let m = monotone_tangents(pts);
            let (t2, t3) = (t * t, t * t * t);
            let h00 = 2.0 * t3 - 3.0 * t2 + 1.0;
            let h10 = t3 - 2.0 * t2 + t;
            let h01 = -2.0 * t3 + 3.0 * t2;
            let h11 = t3 - t2;
            (h00 * p0[1] + h10 * h * m[k] + h01 * p1[1] + h11 * h * m[k + 1]).clamp(0.0, 1.0)
        }
    }
}

/// Fritsch–Carlson tangents: zero at local extrema, limited elsewhere so
/// each segment stays monotone.
pub fn monotone_tangents(pts: &[[f64; 2]]) -> Vec<f64> {
    let n = pts.len();
    let delta: Vec<f64> = pts
        .windows(2)
        .map(|w| (w[1][1] - w[0][1]) / (w[1][0] - w[0][0]))
        .collect();
    let mut m = vec![0.0; n];
    m[0] = delta[0];
    m[n - 1] = delta[n - 2];
    for k in 1..n - 1 {
        m[k] = if delta[k - 1] * delta[k] <= 0.0 {
            0.0
        } else {
            (delta[k - 1] + delta[k]) * 0.5
        };
    }
    for k in 0..n - 1 {
        if delta[k] == 0.0 {
            m[k] = 0.0;
            m[k + 1] = 0.0;
            continue;
        }
        let a = m[k] / delta[k];
        let b = m[k + 1] / delta[k];
        let r = a * a + b * b;
        if r > 9.0 {
            let tau = 3.0 / r.sqrt();
            m[k] = tau * a * delta[k];
            m[k + 1] = tau * b * delta[k];
        }
    }
    m
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn transfer_images_are_bounded_before_decoding() {
        let dir = std::env::temp_dir().join(format!("projtex-transfer-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        // 2^24 columns of one row: a small file, 128 MB of samples.
        let wide = dir.join("wide.png");
        image::GrayImage::new(1 << 24, 1).save(&wide).unwrap();
        assert!(std::fs::metadata(&wide).unwrap().len() < 1 << 20);
        let t = std::time::Instant::now();
        let e = TransferFn::from_image(&wide).unwrap_err().to_string();
        assert!(
            e.contains("16777216×1 pixels") && e.contains("at most 65536×4096"),
            "{e}"
        );
        assert!(t.elapsed() < std::time::Duration::from_secs(1));
        #[cfg(unix)]
        {
            let fifo = dir.join("fifo.png");
            assert!(std::process::Command::new("mkfifo")
                .arg(&fifo)
                .status()
                .unwrap()
                .success());
            let e = TransferFn::from_image(&fifo).unwrap_err().to_string();
            assert!(e.contains("is a FIFO, not a regular file"), "{e}");
        }
        // Clones share the samples.
        let ok = dir.join("ok.png");
        image::GrayImage::from_fn(300, 2, |x, _| image::Luma([x as u8]))
            .save(&ok)
            .unwrap();
        let a = TransferFn::from_image(&ok).unwrap();
        let b = a.clone();
        match (&a, &b) {
            (TransferFn::Image { samples: x, .. }, TransferFn::Image { samples: y, .. }) => {
                assert!(Arc::ptr_eq(x, y))
            }
            _ => unreachable!(),
        }
        std::fs::remove_dir_all(&dir).ok();
    }

    #[test]
    fn bake_hits_both_ends_exactly() {
        let c = TransferFn::Curve {
            points: vec![[0.0, 0.2], [1.0, 0.9]],
            interpolation: Interpolation::Linear,
        };
        let b = c.bake(128);
        assert_eq!(b.len(), 128);
        assert_eq!(b[0], 0.2);
        assert_eq!(b[127], 0.9);
    }

    #[test]
    fn smooth_curve_is_monotone_and_interpolates() {
        let pts = vec![[0.0, 0.0], [0.3, 0.6], [0.5, 0.65], [1.0, 1.0]];
        check_curve(&pts).unwrap();
        let c = TransferFn::Curve {
            points: pts.clone(),
            interpolation: Interpolation::Smooth,
        };
        for p in &pts {
            assert!((c.eval(p[0]) - p[1]).abs() < 1e-12);
        }
        let mut prev = -1.0;
        for k in 0..=1000 {
            let v = c.eval(k as f64 / 1000.0);
            assert!(v >= prev - 1e-12);
            prev = v;
        }
    }

    #[test]
    fn bad_curves_are_rejected() {
        assert!(check_curve(&[[0.0, 0.0]]).is_err());
        assert!(check_curve(&[[0.0, 0.0], [0.0, 1.0]]).is_err());
        assert!(check_curve(&[[0.0, 0.0], [1.0, 1.5]]).is_err());
    }

    #[test]
    fn image_samples_interpolate() {
        let t = TransferFn::Image {
            path: "x".into(),
            samples: vec![0.0, 1.0, 0.5].into(),
        };
        assert_eq!(t.eval(0.25), 0.5);
        assert_eq!(t.eval(1.0), 0.5);
    }
}
