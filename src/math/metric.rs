//! Metric bands: bands of a fixed length in scene units along the
//! projector (`"band_length"`, docs/beyond/bands.md). The band count is the
//! length the projector maps to [0, 1], s·L, over the band length: a real
//! number. This module says which counts the f32 path of the GPU can draw.
//!
//! The GPU computes the band coordinate x = p·q from f32 positions relative
//! to the scene origin and an f32 matrix (src/math/projector.rs). Each
//! rounding is relative to the magnitude it acts on: the position's
//! distance R from the origin, the anchor's, and the width w = s·L. In
//! band units the error is therefore about
//!
//! ```text
//! e ≈ C · 2⁻²⁴ · (R + w) / band_length
//! ```
//!
//! for a small constant C (measured by the metric stability grid:
//! `tests/inputs/stability_cpu.rs`, `metric_grid_*`). Contour lines move by e of a
//! band; beyond [`MAX_BAND_ERROR`] they visibly wobble and the bands turn
//! to noise, so such a band length is refused rather than rendered.

use super::gradient::MAX_BANDS;

/// The constant C of the error bound above, with margin over the measured
/// worst case (docs/beyond/bands.md).
pub const ERROR_CONSTANT: f64 = 4.0;

/// The largest accepted band coordinate error, in bands: a 64th of a band
/// is a sixth of a pixel where a band is ten pixels wide on screen.
pub const MAX_BAND_ERROR: f64 = 1.0 / 64.0;

/// Bound of the GPU's band coordinate error, in bands, for an object whose
/// points (and anchor) lie within `reach` of the GPU's origin, projector
/// width `width` = s·L and band length `band_length`.
pub fn band_error(reach: f64, width: f64, band_length: f64) -> f64 {
    ERROR_CONSTANT * f64::from(f32::EPSILON) * 0.5 * (reach + width) / band_length
}

#[derive(Debug, thiserror::Error, PartialEq)]
pub enum MetricError {
    #[error("band_length = {0} is out of range: expected a finite length > 0 in scene units")]
    Length(f64),
    #[error(
        "band_length = {length} gives {bands:.6e} bands along s·L = {width:.6e}: more than the {MAX_BANDS} \
         the gradient resolves; use a band length of at least {min:.3e}"
    )]
    TooMany {
        length: f64,
        bands: f64,
        width: f64,
        min: f64,
    },
    #[error(
        "band_length = {length} is too fine for 32-bit floats at this object's size and distance from the \
         scene centre ({reach:.3e}): band edges would be off by {error:.3} bands (limit {MAX_BAND_ERROR}); \
         use a band length of at least {min:.3e}"
    )]
    Precision {
        length: f64,
        reach: f64,
        error: f64,
        min: f64,
    },
    #[error("band_length needs {0}: bands are equally long only on the plain projected gradient")]
    Needs(String),
}

/// A band length alone (a style file's is checked where it is read).
pub fn check_band_length(b: f64) -> Result<f64, MetricError> {
    if !(b.is_finite() && b > 0.0) {
        return Err(MetricError::Length(b));
    }
    Ok(b)
}

/// The band count of `band_length` on an object whose projector width is
/// `width` and whose points lie within `reach` of the GPU's origin; refused
/// where the GPU cannot draw it (see the module comment).
pub fn metric_bands(band_length: f64, width: f64, reach: f64) -> Result<f64, MetricError> {
    let length = check_band_length(band_length)?;
    let bands = width / length;
    // The shortest length both limits accept (the error bound goes as 1/length).
    let min = (width / MAX_BANDS as f64).max(band_error(reach, width, 1.0) / MAX_BAND_ERROR);
    if !(bands.is_finite() && bands <= MAX_BANDS as f64) {
        return Err(MetricError::TooMany {
            length,
            bands,
            width,
            min,
        });
    }
    let error = band_error(reach, width, length);
    if error > MAX_BAND_ERROR {
        return Err(MetricError::Precision {
            length,
            reach,
            error,
            min,
        });
    }
    Ok(bands)
}

/// One case of the projection grid: an object of `span` units whose
/// centre lies `offset` from the GPU's origin, cut into `bands` bands.
#[derive(Clone, Debug, PartialEq)]
pub struct ProjectionCase {
    pub span: f64,
    pub offset: f64,
    pub bands: f64,
    /// [`band_error`] for the case.
    pub bound: f64,
    /// Largest |x_f32 − x_f64| over the samples, in bands.
    pub measured: f64,
    /// Whether [`metric_bands`] accepts the case.
    pub accepted: bool,
}

pub const PROJECTION_SPANS: [f64; 5] = [1e-3, 1.0, 1e2, 1e4, 1e5];
pub const PROJECTION_OFFSETS: [f64; 3] = [0.0, 10.0, 1e3];
pub const PROJECTION_BANDS: [f64; 4] = [1.5, 100.5, 10_000.5, 65_000.5];

/// The band coordinate x = p·q of points on objects of every span in
/// [`PROJECTION_SPANS`], at every offset (in spans) in
/// [`PROJECTION_OFFSETS`] from the origin, cut into every count of
/// [`PROJECTION_BANDS`]: in f64 (the reference) and as the GPU computes
/// it, the matrix and the position relative to the origin rounded to f32
/// and multiplied in f32.
pub fn projection_grid(samples: usize) -> Vec<ProjectionCase> {
    use super::projector::Projector;
    use glam::{DVec3, Vec4Swizzles};
    let d = DVec3::new(1.0, 0.3, -0.2).normalize();
    let side = DVec3::new(0.3, -1.0, 0.1).cross(d).normalize();
    let mut cases = Vec::new();
    for &span in &PROJECTION_SPANS {
        for &ratio in &PROJECTION_OFFSETS {
            let offset = ratio * span;
            let centre = DVec3::new(1.0, 0.5, 0.25).normalize() * offset;
            let pr = Projector::new(centre, d, 1.0, span).expect("a valid projector");
            let m = pr.matrix(DVec3::ZERO).as_mat4();
            for &bands in &PROJECTION_BANDS {
                let band_length = span / bands;
                let mut measured: f64 = 0.0;
                let mut reach: f64 = 0.0;
                for k in 0..samples {
                    let t = k as f64 / (samples - 1) as f64;
                    let wobble = ((k as f64) * 0.618).fract() - 0.5;
                    let v = centre + d * (t - 0.5) * span + side * wobble * 0.3 * span;
                    let x64 = pr.project(v).x * bands;
                    let x32 = (m * v.as_vec3().extend(1.0)).xyz().x * bands as f32;
                    measured = measured.max((x32 as f64 - x64).abs());
                    reach = reach.max(v.length());
                }
                // src/style/resolve.rs takes the farthest box corner, at
                // least as far as the farthest point taken here.
                cases.push(ProjectionCase {
                    span,
                    offset,
                    bands,
                    bound: band_error(reach, span, band_length),
                    measured,
                    accepted: metric_bands(band_length, span, reach).is_ok(),
                });
            }
        }
    }
    cases
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn counts_are_real_and_limits_name_a_usable_length() {
        assert_eq!(metric_bands(0.01, 0.105, 0.1), Ok(0.105 / 0.01));
        assert!(metric_bands(0.0, 1.0, 1.0).is_err());
        assert!(metric_bands(f64::NAN, 1.0, 1.0).is_err());
        let Err(MetricError::TooMany { min, .. }) = metric_bands(1e-6, 1.0, 1.0) else {
            panic!("a million bands are refused");
        };
        assert!(metric_bands(min * 1.0001, 1.0, 1.0).is_ok());
        // A small part far from the scene centre: fine bands break first.
        let Err(MetricError::Precision { min, .. }) = metric_bands(1e-3, 0.01, 1e4) else {
            panic!("1 mm bands 10 km from the origin are refused");
        };
        assert!(metric_bands(min * 1.0001, 0.01, 1e4).is_ok());
    }
}
