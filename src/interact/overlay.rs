//! Draws the last gesture over a screenshot (for the docs and for looking
//! at a replay): clicks as rings, strokes as their outline, drags as their
//! path from a ring at the press to a dot at the release.

use glam::DVec2;
use image::{Rgba, RgbaImage};

use super::selection::Stroke;
use super::session::Trace;

const COLOR: Rgba<u8> = Rgba([20, 90, 230, 255]);

fn plot(img: &mut RgbaImage, p: DVec2, r: i64) {
    let (cx, cy) = (p.x.round() as i64, p.y.round() as i64);
    for y in cy - r..=cy + r {
        for x in cx - r..=cx + r {
            if x >= 0 && y >= 0 && (x as u32) < img.width() && (y as u32) < img.height() {
                img.put_pixel(x as u32, y as u32, COLOR);
            }
        }
    }
}

/// A line two pixels wide (positions with pixel centres at whole values).
pub fn line(img: &mut RgbaImage, a: DVec2, b: DVec2) {
    let n = (b - a).abs().max_element().ceil().max(1.0) as usize;
    for k in 0..=n {
        plot(img, a + (b - a) * (k as f64 / n as f64), 1);
    }
}

fn polyline(img: &mut RgbaImage, pts: &[DVec2], closed: bool) {
    for w in pts.windows(2) {
        line(img, w[0], w[1]);
    }
    if let (true, Some(&first), Some(&last)) = (closed, pts.first(), pts.last()) {
        line(img, last, first);
    }
}

fn ring(img: &mut RgbaImage, c: DVec2, r: f64) {
    let pts: Vec<DVec2> = (0..48)
        .map(|k| {
            let a = k as f64 / 48.0 * std::f64::consts::TAU;
            c + DVec2::new(a.cos(), a.sin()) * r
        })
        .collect();
    polyline(img, &pts, true);
}

pub fn draw_trace(img: &mut RgbaImage, t: &Trace) {
    match t {
        Trace::Click(p) => ring(img, *p, 6.0),
        Trace::Stroke(Stroke::Box { min, max }) => polyline(
            img,
            &[*min, DVec2::new(max.x, min.y), *max, DVec2::new(min.x, max.y)],
            true,
        ),
        Trace::Stroke(Stroke::Circle { centre, radius }) => ring(img, *centre, *radius),
        Trace::Stroke(Stroke::Lasso(pts)) => polyline(img, pts, true),
        Trace::Drag { path, .. } => {
            polyline(img, path, false);
            if let (Some(&first), Some(&last)) = (path.first(), path.last()) {
                ring(img, first, 5.0);
                plot(img, last, 3);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lines_cover_their_pixels_and_clip_at_the_border() {
        let mut img = RgbaImage::new(20, 10);
        line(&mut img, DVec2::new(2.0, 5.0), DVec2::new(30.0, 5.0));
        for x in 2..20 {
            assert_eq!(*img.get_pixel(x, 5), COLOR, "{x}");
        }
        assert_eq!(img.get_pixel(0, 5).0[3], 0);
        assert_eq!(img.get_pixel(5, 8).0[3], 0);
        draw_trace(&mut img, &Trace::Click(DVec2::new(-50.0, -50.0)));
    }
}
