//! Projected 2D textures: an image sampled at the projector's (p, t) and
//! multiplied into the shaded value (paper §6, "2D and 3D textures through
//! the same projector").
//!
//! Coordinates. p is the gradient's coordinate. The projector's own frame
//! (b, h) completes d by a fixed formula of d alone (Duff et al.), which
//! turns by up to 180° under a small edit of d near d.z = 0; a texture must
//! not spin when the direction is nudged. Its second axis therefore comes
//! from the object: the first of the oriented box's middle, longest and
//! shortest axes that is at least [`MIN_AXIS_ANGLE_DEG`] away from d, with
//! its component along d removed. With the default direction (the longest
//! box axis) that is exactly the middle axis; editing d turns it
//! continuously until d comes within that angle of it. Then
//! `t = 0.5 + dot(V − a, axis) / (s·L)`: the same scale as p, so a square
//! image with equal repeats covers squares on the surface. The texture
//! coordinate is `(u, v) = (p · repeat_u, t · repeat_v)`, wrapped
//! (repeat addressing). On one object, (u, v) is an affine function of the
//! position: continuous and defined everywhere.
//!
//! Mixing: the shaded value c (gray or colour) becomes
//! `c · ((1 − mix) + mix · texel)`; mix = 0 leaves it, mix = 1 multiplies by
//! the texel fully. Texels are sRGB-encoded codes, as intensities are.

use std::path::{Path, PathBuf};
use std::sync::Arc;

use glam::DVec3;

use crate::confine::Opened;
use crate::image_file::{decode_bounded, decode_opened, ImageFileError};
use crate::math::bounds::Obb;
use crate::math::projector::Projector;

/// A texture image's file size and pixel dimensions: refused beyond these
/// before any pixel is decoded.
pub const MAX_IMAGE_BYTES: u64 = 64 << 20;
pub const MAX_IMAGE_SIZE: u32 = 8192;
const MAX_DIMS: [u32; 2] = [MAX_IMAGE_SIZE, MAX_IMAGE_SIZE];
/// What the decoder may allocate for one image.
pub const MAX_IMAGE_ALLOC: u64 = 512 << 20;
/// Repeats of the image across the projector's unit square.
pub const MAX_REPEAT: f64 = 1e4;
/// How far the texture's second axis must stay from d.
pub const MIN_AXIS_ANGLE_DEG: f64 = 30.0;

/// A decoded image, RGBA8, shared by every object that names its file.
// Eq lets `Arc<TextureImage>` compare by pointer first.
#[derive(Debug, PartialEq, Eq)]
pub struct TextureImage {
    pub path: PathBuf,
    pub width: u32,
    pub height: u32,
    pub rgba: Vec<u8>,
    /// r = g = b everywhere: a gray scene can keep its gray target.
    pub gray: bool,
}

impl TextureImage {
    /// Loads an image (any format the `image` crate reads). Only a regular
    /// file is read; its size and dimensions are checked against the
    /// limits above before any pixel is decoded.
    pub fn load(path: &Path) -> Result<Self, ImageFileError> {
        let what = format!("texture image {}", path.display());
        let img = decode_bounded(path, &what, MAX_IMAGE_BYTES, MAX_DIMS, MAX_IMAGE_ALLOC)?;
        Ok(Self::from_rgba(path, img.to_rgba8()))
    }

    /// [`Self::load`] for a file opened beneath a style's folder.
    pub fn load_opened(opened: Opened) -> Result<Self, ImageFileError> {
        let path = opened.path.clone();
        let what = format!("texture image {}", path.display());
        let img = decode_opened(opened, &what, MAX_IMAGE_BYTES, MAX_DIMS, MAX_IMAGE_ALLOC)?;
        Ok(Self::from_rgba(&path, img.to_rgba8()))
    }

    pub fn from_rgba(path: &Path, img: image::RgbaImage) -> Self {
        let (width, height) = img.dimensions();
        let gray = img.pixels().all(|p| p.0[0] == p.0[1] && p.0[1] == p.0[2]);
        Self {
            path: path.to_owned(),
            width,
            height,
            rgba: img.into_raw(),
            gray,
        }
    }
}

/// A style's texture setting for one object.
#[derive(Clone, Debug, PartialEq)]
pub struct ProjectedTexture {
    /// The image's path as a style names it.
    pub path: PathBuf,
    pub image: Arc<TextureImage>,
    pub repeat: [f64; 2],
    pub mix: f64,
}

impl ProjectedTexture {
    /// The setting a style (or the panel) names: `image` relative to
    /// `base` and confined to it, as a style file's images are.
    pub fn load_confined(base: &Path, image: &str, repeat: [f64; 2], mix: f64) -> Result<Self, String> {
        if !repeat.iter().all(|r| r.is_finite() && *r > 0.0 && *r <= MAX_REPEAT) {
            return Err(format!(
                "repeat {repeat:?} is out of range: expected 0 < repeat <= {MAX_REPEAT}"
            ));
        }
        if !(0.0..=1.0).contains(&mix) {
            return Err(format!("mix {mix} is out of range: expected 0 <= mix <= 1"));
        }
        let rel = PathBuf::from(image);
        let opened = crate::confine::open_inside(base, &rel).map_err(|e| format!("texture image {image:?} {e}"))?;
        let loaded = TextureImage::load_opened(opened).map_err(|e| e.full_message())?;
        Ok(Self {
            path: rel,
            image: Arc::new(loaded),
            repeat,
            mix,
        })
    }

    /// The same setting with the image path written relative to `dir`
    /// where it lies inside it (a saved style names its images the way a
    /// style file must).
    pub fn relative_to(&self, dir: &Path) -> Self {
        Self {
            path: crate::confine::relative_inside(dir, &self.image.path).unwrap_or_else(|| self.path.clone()),
            ..self.clone()
        }
    }
}

/// A resolved texture: the setting and the second axis of its frame.
#[derive(Clone, Debug, PartialEq)]
pub struct ObjectTexture {
    pub texture: ProjectedTexture,
    /// Unit, perpendicular to the projector's direction.
    pub axis: DVec3,
}

impl ObjectTexture {
    pub fn new(texture: ProjectedTexture, projector: &Projector, obb: &Obb) -> Self {
        Self {
            texture,
            axis: texture_axis(projector.direction, obb),
        }
    }

    /// The f64 reference (u, v) of a world point, before wrapping.
    pub fn uv(&self, projector: &Projector, v: DVec3) -> [f64; 2] {
        let w = projector.scale * projector.extent;
        let p = projector.project(v).x;
        let t = 0.5 + (v - projector.anchor).dot(self.axis) / w;
        [p * self.texture.repeat[0], t * self.texture.repeat[1]]
    }

    /// (cos, sin) of the axis in the projector matrix's frame (b, h): the
    /// shader's t is `0.5 + cos (t_M − 0.5) + sin (r_M − 0.5)`.
    pub fn rotation(&self, projector: &Projector) -> [f64; 2] {
        let (b, h) = crate::math::projector::orthonormal_frame(projector.direction);
        [self.axis.dot(b), self.axis.dot(h)]
    }
}

/// The texture frame's second axis (see the module comment).
pub fn texture_axis(d: DVec3, obb: &Obb) -> DVec3 {
    let d = d.normalize_or(DVec3::X);
    let cos_min = MIN_AXIS_ANGLE_DEG.to_radians().cos();
    let [longest, middle, shortest] = obb.axes;
    for a in [middle, longest, shortest] {
        if a.dot(d).abs() <= cos_min {
            if let Some(axis) = (a - d * a.dot(d)).try_normalize() {
                return axis;
            }
        }
    }
    // Unreachable for an orthonormal box (some axis is at least 54.7°
    // from any direction); a degenerate box falls back to the projector's.
    crate::math::projector::orthonormal_frame(d).0
}

#[cfg(test)]
mod tests {
    use super::*;

    fn obb(axes: [DVec3; 3]) -> Obb {
        Obb {
            centre: DVec3::ZERO,
            axes,
            half_extents: DVec3::new(3.0, 2.0, 1.0),
        }
    }

    #[test]
    fn default_direction_gives_the_middle_axis() {
        let b = obb([DVec3::X, DVec3::Y, DVec3::Z]);
        assert_eq!(texture_axis(DVec3::X, &b), DVec3::Y);
        let r = glam::DQuat::from_euler(glam::EulerRot::XYZ, 0.3, -0.7, 1.1);
        let tilted = obb([r * DVec3::X, r * DVec3::Y, r * DVec3::Z]);
        let a = texture_axis(r * DVec3::X, &tilted);
        assert!((a - r * DVec3::Y).length() < 1e-12);
    }

    #[test]
    fn axis_is_perpendicular_and_turns_continuously_with_the_direction() {
        let b = obb([DVec3::X, DVec3::Y, DVec3::Z]);
        // Sweep d from x through the d.z = 0 plane, where the projector's own
        // frame flips: the texture axis moves by no more than d does.
        let mut prev: Option<(DVec3, DVec3)> = None;
        for k in 0..=200 {
            let a = (k as f64 / 200.0 - 0.5) * 1.2;
            let d = DVec3::new(a.cos(), 0.2 * a.sin(), a.sin()).normalize();
            let axis = texture_axis(d, &b);
            assert!(axis.dot(d).abs() < 1e-12 && (axis.length() - 1.0).abs() < 1e-12);
            if let Some((pd, pa)) = prev {
                assert!((axis - pa).length() <= 2.0 * (d - pd).length() + 1e-12, "jump at {k}");
            }
            prev = Some((d, axis));
        }
        // Near the middle axis the next one takes over.
        let near = DVec3::new(0.1, 1.0, 0.0).normalize();
        assert!(texture_axis(near, &b).dot(DVec3::X) > 0.9);
    }

    #[test]
    fn rotation_reproduces_the_axis_in_the_matrix_frame() {
        let b = obb([DVec3::X, DVec3::Y, DVec3::Z]);
        let d = DVec3::new(1.0, 0.3, -0.2).normalize();
        let pr = Projector::new(DVec3::new(1.0, 2.0, 3.0), d, 1.5, 4.0).unwrap();
        let tex = ObjectTexture::new(
            ProjectedTexture {
                path: "x".into(),
                image: Arc::new(TextureImage::from_rgba(Path::new("x"), image::RgbaImage::new(1, 1))),
                repeat: [2.0, 3.0],
                mix: 1.0,
            },
            &pr,
            &b,
        );
        let [c, s] = tex.rotation(&pr);
        for v in [DVec3::ZERO, DVec3::new(3.0, -1.0, 2.0), DVec3::new(-0.5, 4.0, 1.0)] {
            let m = pr.project(v);
            let t = 0.5 + c * (m.y - 0.5) + s * (m.z - 0.5);
            let uv = tex.uv(&pr, v);
            assert!((uv[0] - m.x * 2.0).abs() < 1e-12);
            assert!((uv[1] - t * 3.0).abs() < 1e-12, "{uv:?} vs {t}");
        }
    }

    #[test]
    fn images_are_bounded_before_decoding() {
        let dir = std::env::temp_dir().join(format!("projtex-texture-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let big = dir.join("big.png");
        image::GrayImage::new(1 << 15, 2).save(&big).unwrap();
        let e = TextureImage::load(&big).unwrap_err().to_string();
        assert!(e.contains("32768×2 pixels"), "{e}");
        let ok = dir.join("ok.png");
        image::GrayImage::from_fn(4, 4, |x, _| image::Luma([x as u8 * 60]))
            .save(&ok)
            .unwrap();
        let t = TextureImage::load(&ok).unwrap();
        assert!(t.gray && t.width == 4 && t.rgba.len() == 64);
        let junk = dir.join("junk.png");
        std::fs::write(&junk, b"not an image").unwrap();
        let e = TextureImage::load(&junk).unwrap_err();
        assert!(e.to_string().contains("cannot read"), "{e}");
        assert!(std::error::Error::source(&e).is_some(), "the decoder's error is kept");
        std::fs::remove_dir_all(&dir).ok();
    }
}
