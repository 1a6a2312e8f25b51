//! The scale legend of `projtex render --legend`: in the image's lower left
//! corner, for each distinct band length of the visible metric objects (at
//! most [`MAX_ROWS`], the most common first), a bar of [`BAR_BANDS`] bands
//! and its label, e.g. `5 x 10 mm`. Drawn on the CPU into the read-back
//! RGBA image, after the frame; the rest of the image is left as it was.
//!
//! In perspective the bar is a key (24 pixels a band): the image has no one
//! scale. An orthographic view has one, so there the bar is drawn to it:
//! N bands (N from 5, 10, 25, 50, … so that the bar is at least
//! [`MIN_SCALE_BAR_PX`] long) span exactly their length in the image, to
//! the nearest pixel, in five alternating segments.
//!
//! The text uses the project's own 5×7 bitmap font of the few glyphs a
//! label needs (digits, `.`, `x`, the unit letters), drawn at twice size.

use crate::look::Resolved;

/// Bands per bar: a reader counts five steps at a glance.
pub const BAR_BANDS: u32 = 5;
/// Rows drawn at most; further band lengths are left out (and counted in
/// [`Legend::omitted`]).
pub const MAX_ROWS: usize = 4;
const BAND_PX: u32 = 24;
const BAR_H: u32 = 12;
const SCALE: u32 = 2;
const GLYPH_W: u32 = 5;
const GLYPH_H: u32 = 7;
const PAD: u32 = 8;
const ROW_GAP: u32 = 8;
/// The shortest true-scale bar, in pixels.
pub const MIN_SCALE_BAR_PX: f64 = 60.0;
/// Segments of a bar.
const SEGMENTS: u32 = 5;

/// What one scene unit is in metres: glTF says metres; the built-in
/// assembly is modelled in millimetres.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SceneUnit(pub f64);

impl SceneUnit {
    pub const METRE: Self = Self(1.0);
    pub const MILLIMETRE: Self = Self(1e-3);

    /// `m`, `cm`, `mm` or `um`: many glTF files are modelled in
    /// millimetres although the format says metres.
    pub fn parse(s: &str) -> Result<Self, String> {
        match s {
            "m" => Ok(Self::METRE),
            "cm" => Ok(Self(1e-2)),
            "mm" => Ok(Self::MILLIMETRE),
            "um" => Ok(Self(1e-6)),
            _ => Err(format!("unknown unit {s:?}: expected m, cm, mm or um")),
        }
    }
}

/// What a legend drew.
#[derive(Clone, Debug, PartialEq)]
pub struct Legend {
    /// Each row's label, in drawing order.
    pub labels: Vec<String>,
    /// Band lengths left out beyond [`MAX_ROWS`].
    pub omitted: usize,
    /// The box drawn: x, y, width, height in pixels.
    pub rect: [u32; 4],
}

/// A length in metres as a short label in a unit that keeps the number in
/// [1, 1000): `0.01` → `10 mm`.
pub fn length_label(metres: f64) -> String {
    let (v, unit) = if metres >= 1e3 {
        (metres / 1e3, "km")
    } else if metres >= 1.0 {
        (metres, "m")
    } else if metres >= 1e-3 {
        (metres * 1e3, "mm")
    } else {
        (metres * 1e6, "um")
    };
    // Four significant digits at most, without trailing zeros.
    let decimals = if v >= 100.0 {
        1
    } else if v >= 10.0 {
        2
    } else {
        3
    };
    let mut s = format!("{v:.decimals$}");
    if s.contains('.') {
        s = s.trim_end_matches('0').trim_end_matches('.').to_owned();
    }
    format!("{s} {unit}")
}

/// The distinct band lengths of the visible metric objects, the most
/// common first (ties: the shorter first).
pub fn band_lengths(resolved: &Resolved) -> Vec<f64> {
    let mut counts: Vec<(f64, usize)> = Vec::new();
    for b in resolved
        .features
        .iter()
        .filter(|f| f.visible)
        .filter_map(|f| f.band_length)
    {
        match counts.iter_mut().find(|(x, _)| *x == b) {
            Some((_, n)) => *n += 1,
            None => counts.push((b, 1)),
        }
    }
    counts.sort_by(|a, b| b.1.cmp(&a.1).then(a.0.total_cmp(&b.0)));
    counts.into_iter().map(|(b, _)| b).collect()
}

/// How many bands a true-scale bar shows where a band is `band_px` pixels
/// long: the first of 5, 10, 25, 50, 100, 250, … whose bar reaches
/// [`MIN_SCALE_BAR_PX`].
pub fn scale_bar_bands(band_px: f64) -> u64 {
    let mut decade = 1u64;
    loop {
        for n in [5, 10, 25] {
            if (n * decade) as f64 * band_px >= MIN_SCALE_BAR_PX || decade >= 10u64.pow(12) {
                return n * decade;
            }
        }
        decade *= 10;
    }
}

/// Image pixels per scene unit where the image has one scale (an
/// orthographic view), for [`draw`].
pub fn pixels_per_unit(camera: &crate::camera::Camera, image_height: u32) -> Option<f64> {
    match camera.projection {
        crate::camera::Projection::Orthographic { height } => Some(image_height as f64 / height),
        crate::camera::Projection::Perspective => None,
    }
}

/// Draws the legend into `image`; an error where no visible object has
/// metric bands (there is nothing to label) or the image is too small.
/// With `pixels_per_unit` (an orthographic view) each bar is drawn to the
/// image's scale.
pub fn draw(
    image: &mut image::RgbaImage,
    resolved: &Resolved,
    unit: SceneUnit,
    pixels_per_unit: Option<f64>,
) -> Result<Legend, String> {
    let lengths = band_lengths(resolved);
    if lengths.is_empty() {
        return Err("--legend labels metric bands, but no visible object has \"band_length\"".into());
    }
    let omitted = lengths.len().saturating_sub(MAX_ROWS);
    // Each row: its band count and its bar's width in pixels.
    let bars: Vec<(u64, u32)> = lengths
        .iter()
        .take(MAX_ROWS)
        .map(|&b| match pixels_per_unit {
            Some(s) => {
                let n = scale_bar_bands(b * s);
                (n, (n as f64 * b * s).round().clamp(1.0, u32::MAX as f64) as u32)
            }
            None => (BAR_BANDS as u64, BAR_BANDS * BAND_PX),
        })
        .collect();
    let labels: Vec<String> = lengths
        .iter()
        .zip(&bars)
        .map(|(&b, &(n, _))| format!("{n} x {}", length_label(b * unit.0)))
        .collect();
    let text_w = |s: &str| s.chars().count() as u32 * (GLYPH_W + 1) * SCALE;
    let row_h = BAR_H.max(GLYPH_H * SCALE);
    let bar_w = bars.iter().map(|b| b.1).max().unwrap_or(0);
    let w = (PAD + bar_w + PAD + labels.iter().map(|l| text_w(l)).max().unwrap_or(0) + PAD).min(u32::MAX / 4);
    let h = PAD + labels.len() as u32 * row_h + (labels.len() as u32 - 1) * ROW_GAP + PAD;
    let margin = PAD;
    if image.width() < w + 2 * margin || image.height() < h + 2 * margin {
        return Err(format!(
            "the image ({}×{}) is too small for the legend ({w}×{h})",
            image.width(),
            image.height()
        ));
    }
    let (x0, y0) = (margin, image.height() - margin - h);
    fill(image, x0, y0, w, h, [255, 255, 255, 255]);
    frame(image, x0, y0, w, h, [40, 40, 40, 255]);
    for (k, (label, &(_, bar_w))) in labels.iter().zip(&bars).enumerate() {
        let y = y0 + PAD + k as u32 * (row_h + ROW_GAP);
        let bar_y = y + (row_h - BAR_H) / 2;
        let bx = x0 + PAD;
        // Alternating segments, as a map's scale bar, framed so that the
        // light ones show on white; their ends rounded to whole pixels.
        let end = |s: u32| (bar_w as u64 * s as u64 / SEGMENTS as u64) as u32;
        for s in 0..SEGMENTS {
            let shade = if s % 2 == 0 { 30 } else { 235 };
            fill(
                image,
                bx + end(s),
                bar_y,
                end(s + 1) - end(s),
                BAR_H,
                [shade, shade, shade, 255],
            );
        }
        frame(image, bx, bar_y, bar_w, BAR_H, [30, 30, 30, 255]);
        let text_y = y + (row_h - GLYPH_H * SCALE) / 2;
        text(image, bx + bar_w + PAD, text_y, label);
    }
    Ok(Legend {
        labels,
        omitted,
        rect: [x0, y0, w, h],
    })
}

fn fill(image: &mut image::RgbaImage, x: u32, y: u32, w: u32, h: u32, c: [u8; 4]) {
    for yy in y..y + h {
        for xx in x..x + w {
            image.put_pixel(xx, yy, image::Rgba(c));
        }
    }
}

fn frame(image: &mut image::RgbaImage, x: u32, y: u32, w: u32, h: u32, c: [u8; 4]) {
    fill(image, x, y, w, 1, c);
    fill(image, x, y + h - 1, w, 1, c);
    fill(image, x, y, 1, h, c);
    fill(image, x + w - 1, y, 1, h, c);
}

fn text(image: &mut image::RgbaImage, x: u32, y: u32, s: &str) {
    for (k, ch) in s.chars().enumerate() {
        let rows = glyph(ch);
        let gx = x + k as u32 * (GLYPH_W + 1) * SCALE;
        for (r, bits) in rows.iter().enumerate() {
            for c in 0..GLYPH_W {
                if bits & (1 << (GLYPH_W - 1 - c)) != 0 {
                    fill(
                        image,
                        gx + c * SCALE,
                        y + r as u32 * SCALE,
                        SCALE,
                        SCALE,
                        [0, 0, 0, 255],
                    );
                }
            }
        }
    }
}

/// Rows of a 5×7 glyph, the high bit leftmost; blank for a character the
/// font lacks (labels use only the ones below).
fn glyph(c: char) -> [u8; 7] {
    match c {
        '0' => [0x0E, 0x11, 0x13, 0x15, 0x19, 0x11, 0x0E],
        '1' => [0x04, 0x0C, 0x04, 0x04, 0x04, 0x04, 0x0E],
        '2' => [0x0E, 0x11, 0x01, 0x02, 0x04, 0x08, 0x1F],
        '3' => [0x1F, 0x02, 0x04, 0x02, 0x01, 0x11, 0x0E],
        '4' => [0x02, 0x06, 0x0A, 0x12, 0x1F, 0x02, 0x02],
        '5' => [0x1F, 0x10, 0x1E, 0x01, 0x01, 0x11, 0x0E],
        '6' => [0x06, 0x08, 0x10, 0x1E, 0x11, 0x11, 0x0E],
        '7' => [0x1F, 0x01, 0x02, 0x04, 0x08, 0x08, 0x08],
        '8' => [0x0E, 0x11, 0x11, 0x0E, 0x11, 0x11, 0x0E],
        '9' => [0x0E, 0x11, 0x11, 0x0F, 0x01, 0x02, 0x0C],
        '.' => [0x00, 0x00, 0x00, 0x00, 0x00, 0x0C, 0x0C],
        'x' => [0x00, 0x00, 0x11, 0x0A, 0x04, 0x0A, 0x11],
        'm' => [0x00, 0x00, 0x1A, 0x15, 0x15, 0x11, 0x11],
        'k' => [0x10, 0x10, 0x12, 0x14, 0x18, 0x14, 0x12],
        'u' => [0x00, 0x00, 0x11, 0x11, 0x11, 0x13, 0x0D],
        _ => [0; 7],
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn labels_pick_readable_units() {
        assert_eq!(length_label(0.01), "10 mm");
        assert_eq!(length_label(0.0025), "2.5 mm");
        assert_eq!(length_label(1.5), "1.5 m");
        assert_eq!(length_label(2500.0), "2.5 km");
        assert_eq!(length_label(5e-6), "5 um");
        assert_eq!(length_label(0.125), "125 mm");
        assert_eq!(length_label(1.0 / 3.0), "333.3 mm");
    }

    #[test]
    fn scale_bars_reach_the_minimum_in_round_counts() {
        assert_eq!(scale_bar_bands(24.0), 5);
        assert_eq!(scale_bar_bands(11.9), 10);
        assert_eq!(scale_bar_bands(3.0), 25);
        assert_eq!(scale_bar_bands(0.5), 250);
        assert_eq!(scale_bar_bands(1e-3), 100_000);
        assert_eq!(scale_bar_bands(0.0), 5 * 10u64.pow(12));
    }

    #[test]
    fn every_label_glyph_exists() {
        for c in "0123456789.xmku".chars() {
            assert_ne!(glyph(c), [0; 7], "{c}");
        }
    }
}
