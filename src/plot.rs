//! Small PNG charts for benchmark reports: linear or log10 axes with "nice"
//! ticks, line and scatter series with optional per-point labels, a legend,
//! and a built-in bitmap font, so no plotting or font dependency is needed.
//!
//! Rendering never panics: values that cannot be placed (NaN, infinities,
//! non-positive values on a log axis) are skipped, degenerate ranges are
//! widened, and text that does not fit is shortened.

use image::{Rgb, RgbImage};
use std::path::Path;

/// How an axis maps data values to positions.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Scale {
    #[default]
    Linear,
    /// Decades are equally spaced; values <= 0 are skipped.
    Log10,
}

/// How a series is drawn.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum SeriesStyle {
    /// Markers only (scatter).
    Markers,
    /// Consecutive points joined by a line, with a marker on each point.
    #[default]
    LineMarkers,
}

/// One data series. `labels[i]`, where present and non-empty, is drawn next
/// to `points[i]`.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Series {
    pub name: String,
    pub points: Vec<(f64, f64)>,
    pub style: SeriesStyle,
    pub labels: Vec<String>,
}

impl Series {
    /// A line-and-markers series.
    pub fn line(name: impl Into<String>, points: Vec<(f64, f64)>) -> Self {
        Series {
            name: name.into(),
            points,
            style: SeriesStyle::LineMarkers,
            labels: Vec::new(),
        }
    }

    /// A markers-only series.
    pub fn scatter(name: impl Into<String>, points: Vec<(f64, f64)>) -> Self {
        Series {
            name: name.into(),
            points,
            style: SeriesStyle::Markers,
            labels: Vec::new(),
        }
    }

    /// Attaches per-point labels (extra labels are ignored, missing ones
    /// leave their points unlabelled).
    pub fn with_labels(mut self, labels: Vec<String>) -> Self {
        self.labels = labels;
        self
    }
}

/// A chart: axes, series and titles. Ranges are chosen from the data.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Plot {
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    pub x_scale: Scale,
    pub y_scale: Scale,
    pub series: Vec<Series>,
}

impl Plot {
    /// An empty plot with linear axes.
    pub fn new(title: impl Into<String>, x_label: impl Into<String>, y_label: impl Into<String>) -> Self {
        Plot {
            title: title.into(),
            x_label: x_label.into(),
            y_label: y_label.into(),
            ..Plot::default()
        }
    }

    /// Renders the chart to a `width` x `height` RGB image.
    pub fn render(&self, width: u32, height: u32) -> RgbImage {
        let mut img = RgbImage::from_pixel(width, height, BACKGROUND);
        render_into(self, &mut img);
        img
    }

    /// Renders and writes a PNG; the file is replaced atomically, so a failed
    /// write leaves any previous chart intact.
    pub fn save_png(&self, path: &Path, width: u32, height: u32) -> Result<(), String> {
        let img = self.render(width, height);
        let mut bytes = Vec::new();
        img.write_to(&mut std::io::Cursor::new(&mut bytes), image::ImageFormat::Png)
            .map_err(|e| format!("cannot encode PNG: {e}"))?;
        crate::output::write_atomic(path, &bytes).map_err(|e| format!("cannot write {}: {e}", path.display()))
    }
}

// ---------------------------------------------------------------------------
// Ticks
// ---------------------------------------------------------------------------

/// A labelled tick at a data value.
#[derive(Clone, Debug, PartialEq)]
pub struct Tick {
    pub value: f64,
    pub label: String,
}

/// Major (labelled) and minor (unlabelled) tick values, in data units,
/// ascending.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Ticks {
    pub major: Vec<Tick>,
    pub minor: Vec<f64>,
}

/// Ticks at multiples of a 1-2-5 step (1, 2, 5, 10, 20, ...) covering
/// `[lo, hi]`, at most about `max_ticks + 1` of them. Empty for non-finite
/// bounds; a single tick when `lo == hi`.
pub fn linear_ticks(lo: f64, hi: f64, max_ticks: usize) -> Ticks {
    if !lo.is_finite() || !hi.is_finite() {
        return Ticks::default();
    }
    let (lo, hi) = if lo <= hi { (lo, hi) } else { (hi, lo) };
    let n = max_ticks.max(1) as f64;
    // Halves keep the span finite even for bounds near +-f64::MAX.
    let half_span = hi / 2.0 - lo / 2.0;
    if half_span <= 0.0 {
        let step = if lo == 0.0 { 1.0 } else { nice_step(lo.abs() / 10.0) };
        let sci = use_scientific(lo.abs(), step);
        return Ticks {
            major: vec![Tick {
                value: lo,
                label: format_linear(lo, step, sci),
            }],
            minor: Vec::new(),
        };
    }
    let raw = (half_span / n * 2.0).min(f64::MAX);
    let step = nice_step(raw);
    // The slack keeps bounds that are multiples of the step up to rounding
    // (0.30000000000000004 for 0.3) from losing their tick.
    let i0 = (lo / step - 1e-9).ceil();
    let i1 = (hi / step + 1e-9).floor();
    let sci = use_scientific(lo.abs().max(hi.abs()), step);
    let mut major: Vec<Tick> = Vec::new();
    if i1 >= i0 {
        // Counting with an integer avoids an endless loop where i0 + 1 == i0.
        let count = ((i1 - i0) as u64).min(10_000);
        for k in 0..=count {
            let value = (i0 + k as f64) * step;
            if !value.is_finite() || major.last().is_some_and(|t| t.value >= value) {
                continue;
            }
            let value = if value == 0.0 { 0.0 } else { value };
            major.push(Tick {
                value,
                label: format_linear(value, step, sci),
            });
        }
    }
    Ticks {
        major,
        minor: Vec::new(),
    }
}

/// Ticks for a log10 axis over the positive values `[lo, hi]`: labelled
/// decades (every decade, or every 2nd, 5th, 10th ... when more than
/// `max_ticks` would be needed) and minor ticks at 2..9 times each decade
/// (or at the skipped decades). Axes spanning fewer than three decades are
/// labelled at 1, 2, 5 (or 1..9) times each decade instead. Empty when a
/// bound is not positive and finite.
pub fn log10_ticks(lo: f64, hi: f64, max_ticks: usize) -> Ticks {
    if !(lo > 0.0 && hi > 0.0 && lo.is_finite() && hi.is_finite()) {
        return Ticks::default();
    }
    log_ticks_exp(lo.log10(), hi.log10(), max_ticks)
}

/// `log10_ticks` for exponents, so axes near the ends of the f64 range never
/// round-trip through values that underflow.
fn log_ticks_exp(lo: f64, hi: f64, max_ticks: usize) -> Ticks {
    if !lo.is_finite() || !hi.is_finite() {
        return Ticks::default();
    }
    let (lo, hi) = if lo <= hi { (lo, hi) } else { (hi, lo) };
    let (lo, hi) = (lo.clamp(-400.0, 400.0), hi.clamp(-400.0, 400.0));
    let n = max_ticks.max(1) as f64;
    let step = nice_step(((hi - lo) / n).max(1.0)).round().max(1.0) as i64;
    let first = (lo - 1e-9).ceil() as i64;
    let last = (hi + 1e-9).floor() as i64;
    if last - first < 2 {
        return log_ticks_narrow(lo, hi, max_ticks);
    }
    let inside = |e: f64| e >= lo - 1e-9 && e <= hi + 1e-9;
    let mut major = Vec::new();
    let mut minor = Vec::new();
    for k in first..=last {
        if k.rem_euclid(step) == 0 {
            major.push(Tick {
                value: pow10(k),
                label: format_log(1, k),
            });
        } else if step <= 10 {
            minor.push(pow10(k));
        }
    }
    if step == 1 {
        for k in (first - 1)..=last {
            for m in 2..=9 {
                let m = f64::from(m);
                if inside(k as f64 + m.log10()) {
                    minor.push(m * pow10(k));
                }
            }
        }
    }
    minor.sort_by(f64::total_cmp);
    Ticks { major, minor }
}

/// Ticks for an axis spanning less than three decades, where decades alone
/// would leave it nearly unlabelled: mantissas 1, 2 and 5, else every
/// mantissa 1..9, else plain 1-2-5 steps for a very narrow axis.
fn log_ticks_narrow(lo: f64, hi: f64, max_ticks: usize) -> Ticks {
    let inside = |e: f64| e >= lo - 1e-9 && e <= hi + 1e-9;
    let pick = |set: &[i64]| -> Vec<(i64, i64)> {
        let mut out = Vec::new();
        for k in (lo.floor() as i64)..=(hi.floor() as i64) {
            for &m in set {
                if inside(k as f64 + (m as f64).log10()) {
                    out.push((m, k));
                }
            }
        }
        out
    };
    let coarse = pick(&[1, 2, 5]);
    let fine = pick(&[1, 2, 3, 4, 5, 6, 7, 8, 9]);
    let tick = |&(m, k): &(i64, i64)| Tick {
        value: m as f64 * pow10(k),
        label: format_log(m, k),
    };
    if coarse.len() >= 3 || (coarse.len() >= 2 && fine.len() > max_ticks) {
        Ticks {
            major: coarse.iter().map(tick).collect(),
            minor: fine
                .iter()
                .filter(|f| !coarse.contains(f))
                .map(|&(m, k)| m as f64 * pow10(k))
                .collect(),
        }
    } else if fine.len() >= 2 {
        Ticks {
            major: fine.iter().map(tick).collect(),
            minor: Vec::new(),
        }
    } else {
        linear_ticks(10f64.powf(lo), 10f64.powf(hi), max_ticks)
    }
}

fn pow10(k: i64) -> f64 {
    10f64.powi(k.clamp(-400, 400) as i32)
}

/// Smallest 1, 2 or 5 times a power of ten that is at least `raw`.
fn nice_step(raw: f64) -> f64 {
    if !(raw > 0.0 && raw.is_finite()) {
        return 1.0;
    }
    let mag = 10f64.powf(raw.log10().floor());
    for m in [1.0, 2.0, 5.0, 10.0] {
        let s = m * mag;
        if s >= raw * (1.0 - 1e-9) && s.is_finite() {
            return s;
        }
    }
    raw
}

/// Whether an axis whose largest magnitude is `max_abs` and whose step is
/// `step` would need too many digits written out.
fn use_scientific(max_abs: f64, step: f64) -> bool {
    max_abs >= 1e6 || step < 1e-4
}

/// A tick label with just enough digits to tell ticks `step` apart.
fn format_linear(v: f64, step: f64, sci: bool) -> String {
    // Sums of steps can miss zero by rounding; "-0.0" would look like a bug.
    let v = if v.abs() < step * 1e-6 { 0.0 } else { v };
    if sci && v == 0.0 {
        return "0".into();
    }
    let step_exp = (step.log10() + 1e-9).floor() as i64;
    if sci {
        let exp = (v.abs().log10() + 1e-9).floor() as i64;
        let digits = (exp - step_exp).clamp(0, 15) as usize;
        let s = format!("{v:.digits$e}");
        // Rust writes "2.50e6" for two digits; trailing zeros say nothing.
        match s.split_once('e') {
            Some((mantissa, e)) if mantissa.contains('.') => {
                format!("{}e{e}", mantissa.trim_end_matches('0').trim_end_matches('.'))
            }
            _ => s,
        }
    } else {
        let decimals = (-step_exp).clamp(0, 12) as usize;
        format!("{v:.decimals$}")
    }
}

/// Label for m * 10^k: plain numbers from 0.01 to 999, exponent form
/// further out ("1e-3", "2e5").
fn format_log(m: i64, k: i64) -> String {
    if (-2..=2).contains(&k) {
        let decimals = (-k).max(0) as usize;
        format!("{:.decimals$}", m as f64 * pow10(k))
    } else {
        format!("{m}e{k}")
    }
}

/// Axis coordinate of a value: the value itself or its log10. None where the
/// value cannot be placed on the axis.
fn transform(scale: Scale, v: f64) -> Option<f64> {
    if !v.is_finite() {
        return None;
    }
    match scale {
        Scale::Linear => Some(v),
        Scale::Log10 if v > 0.0 => Some(v.log10()),
        Scale::Log10 => None,
    }
}

/// The axis range (in axis coordinates) shown for data spanning `data`:
/// a small margin around it, widened when degenerate.
fn axis_range(scale: Scale, data: Option<(f64, f64)>) -> (f64, f64) {
    let Some((lo, hi)) = data else {
        return (0.0, 1.0);
    };
    match scale {
        Scale::Linear => {
            let half = hi / 2.0 - lo / 2.0;
            let pad = if half > 0.0 {
                half * 0.1
            } else if lo == 0.0 {
                1.0
            } else {
                lo.abs() * 0.1
            };
            let (a, b) = ((lo - pad).max(f64::MIN), (hi + pad).min(f64::MAX));
            // Subnormal data can leave a span too small to divide by.
            if b / 2.0 - a / 2.0 > f64::MIN_POSITIVE {
                (a, b)
            } else {
                (lo - 1.0, hi + 1.0)
            }
        }
        Scale::Log10 => {
            // At least a tenth of the value on either side of a single one.
            let pad = ((hi - lo) * 0.05).max(0.04);
            (lo - pad, hi + pad)
        }
    }
}

/// Maps axis coordinates onto a pixel span (p0 for `lo`, p1 for `hi`; p1 may
/// be smaller, as for a y axis growing upwards).
#[derive(Clone, Copy, Debug)]
struct AxisMap {
    scale: Scale,
    lo: f64,
    hi: f64,
    p0: f64,
    p1: f64,
}

impl AxisMap {
    /// Pixel position of a data value.
    fn px(&self, v: f64) -> Option<f64> {
        transform(self.scale, v).map(|t| self.px_t(t))
    }

    /// Pixel position of an axis coordinate.
    fn px_t(&self, t: f64) -> f64 {
        // Halves keep differences finite for ranges near +-f64::MAX.
        let f = (t / 2.0 - self.lo / 2.0) / (self.hi / 2.0 - self.lo / 2.0);
        self.p0 + f * (self.p1 - self.p0)
    }
}

// ---------------------------------------------------------------------------
// Rendering
// ---------------------------------------------------------------------------

const BACKGROUND: Rgb<u8> = Rgb([255, 255, 255]);
const TEXT: Rgb<u8> = Rgb([34, 34, 34]);
const FRAME: Rgb<u8> = Rgb([90, 90, 90]);
const GRID_MAJOR: Rgb<u8> = Rgb([218, 218, 218]);
const GRID_MINOR: Rgb<u8> = Rgb([238, 238, 238]);
const LEGEND_BORDER: Rgb<u8> = Rgb([170, 170, 170]);

/// Tableau 10: ten hues far enough apart to tell series apart.
const PALETTE: [[u8; 3]; 10] = [
    [31, 119, 180],
    [255, 127, 14],
    [44, 160, 44],
    [214, 39, 40],
    [148, 103, 189],
    [140, 86, 75],
    [227, 119, 194],
    [127, 127, 127],
    [188, 189, 34],
    [23, 190, 207],
];

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Marker {
    Circle,
    Square,
    Diamond,
    Triangle,
}

/// Shapes cycle alongside colours so series stay apart in grayscale prints.
const MARKERS: [Marker; 4] = [Marker::Circle, Marker::Square, Marker::Diamond, Marker::Triangle];

fn series_color(i: usize) -> Rgb<u8> {
    Rgb(PALETTE[i % PALETTE.len()])
}

fn series_marker(i: usize) -> Marker {
    MARKERS[i % MARKERS.len()]
}

/// A darker shade, so coloured text stays readable on white.
fn darken(c: Rgb<u8>, f: f64) -> Rgb<u8> {
    Rgb(c.0.map(|v| (f64::from(v) * f).round() as u8))
}

/// Half-open pixel rectangle `[x0, x1) x [y0, y1)`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
struct Rect {
    x0: i64,
    y0: i64,
    x1: i64,
    y1: i64,
}

impl Rect {
    fn new(x: i64, y: i64, w: i64, h: i64) -> Rect {
        Rect {
            x0: x,
            y0: y,
            x1: x + w,
            y1: y + h,
        }
    }

    fn contains(&self, x: i64, y: i64) -> bool {
        x >= self.x0 && x < self.x1 && y >= self.y0 && y < self.y1
    }

    fn contains_rect(&self, r: &Rect) -> bool {
        r.x0 >= self.x0 && r.x1 <= self.x1 && r.y0 >= self.y0 && r.y1 <= self.y1
    }

    fn intersects(&self, r: &Rect) -> bool {
        self.x0 < r.x1 && r.x0 < self.x1 && self.y0 < r.y1 && r.y0 < self.y1
    }

    fn width(&self) -> i64 {
        self.x1 - self.x0
    }

    fn height(&self) -> i64 {
        self.y1 - self.y0
    }
}

/// Drawing onto an image, every write clipped to `clip` and the image.
struct Canvas<'a> {
    img: &'a mut RgbImage,
    clip: Rect,
}

impl Canvas<'_> {
    fn put(&mut self, x: i64, y: i64, c: Rgb<u8>) {
        if self.clip.contains(x, y) {
            if let (Ok(x), Ok(y)) = (u32::try_from(x), u32::try_from(y)) {
                if x < self.img.width() && y < self.img.height() {
                    self.img.put_pixel(x, y, c);
                }
            }
        }
    }

    fn fill(&mut self, r: Rect, c: Rgb<u8>) {
        let r = Rect {
            x0: r.x0.max(self.clip.x0).max(0),
            y0: r.y0.max(self.clip.y0).max(0),
            x1: r.x1.min(self.clip.x1).min(i64::from(self.img.width())),
            y1: r.y1.min(self.clip.y1).min(i64::from(self.img.height())),
        };
        for y in r.y0..r.y1 {
            for x in r.x0..r.x1 {
                self.put(x, y, c);
            }
        }
    }

    fn hline(&mut self, x0: i64, x1: i64, y: i64, c: Rgb<u8>) {
        self.fill(Rect::new(x0, y, x1 - x0 + 1, 1), c);
    }

    fn vline(&mut self, x: i64, y0: i64, y1: i64, c: Rgb<u8>) {
        self.fill(Rect::new(x, y0, 1, y1 - y0 + 1), c);
    }

    fn outline(&mut self, r: Rect, c: Rgb<u8>) {
        self.hline(r.x0, r.x1 - 1, r.y0, c);
        self.hline(r.x0, r.x1 - 1, r.y1 - 1, c);
        self.vline(r.x0, r.y0, r.y1 - 1, c);
        self.vline(r.x1 - 1, r.y0, r.y1 - 1, c);
    }

    /// A 2-pixel-thick line; the segment is clipped first so far-away end
    /// points cost nothing.
    fn line(&mut self, a: (f64, f64), b: (f64, f64), c: Rgb<u8>) {
        let bounds = (
            (self.clip.x0 - 2) as f64,
            (self.clip.y0 - 2) as f64,
            (self.clip.x1 + 1) as f64,
            (self.clip.y1 + 1) as f64,
        );
        let Some((a, b)) = clip_segment(a, b, bounds) else {
            return;
        };
        let (mut x, mut y) = (a.0.round() as i64, a.1.round() as i64);
        let (x1, y1) = (b.0.round() as i64, b.1.round() as i64);
        let dx = (x1 - x).abs();
        let dy = -(y1 - y).abs();
        let sx = if x < x1 { 1 } else { -1 };
        let sy = if y < y1 { 1 } else { -1 };
        let mut err = dx + dy;
        loop {
            for (ox, oy) in [(0, 0), (1, 0), (0, 1), (1, 1)] {
                self.put(x + ox, y + oy, c);
            }
            if x == x1 && y == y1 {
                break;
            }
            let e2 = 2 * err;
            if e2 >= dy {
                err += dy;
                x += sx;
            }
            if e2 <= dx {
                err += dx;
                y += sy;
            }
        }
    }

    fn marker(&mut self, shape: Marker, cx: i64, cy: i64, r: i64, c: Rgb<u8>) {
        for dy in -r..=r {
            for dx in -r..=r {
                let inside = match shape {
                    Marker::Circle => dx * dx + dy * dy <= r * r + r / 2,
                    Marker::Square => dx.abs() < r && dy.abs() < r,
                    Marker::Diamond => dx.abs() + dy.abs() <= r,
                    // Apex up; the base sits on the bottom row.
                    Marker::Triangle => 2 * dx.abs() <= dy + r,
                };
                if inside {
                    self.put(cx + dx, cy + dy, c);
                }
            }
        }
    }

    /// Writes `text` with its top-left corner at (x, y).
    fn text(&mut self, x: i64, y: i64, text: &str, scale: i64, c: Rgb<u8>) {
        self.glyphs(text, scale, c, |gx, gy| (x + gx, y + gy));
    }

    /// Writes `text` reading upwards, its first character's lower-left
    /// corner at (x, y_bottom) (glyph tops face left).
    fn text_up(&mut self, x: i64, y_bottom: i64, text: &str, scale: i64, c: Rgb<u8>) {
        self.glyphs(text, scale, c, |gx, gy| (x + gy, y_bottom - 1 - gx));
    }

    fn glyphs(&mut self, text: &str, scale: i64, c: Rgb<u8>, place: impl Fn(i64, i64) -> (i64, i64)) {
        for (i, ch) in text.chars().enumerate() {
            let base = i as i64 * ADVANCE * scale;
            for (row, bits) in glyph(ch).iter().enumerate() {
                for col in 0..GLYPH_W {
                    if bits & (1 << (GLYPH_W - 1 - col)) == 0 {
                        continue;
                    }
                    for sy in 0..scale {
                        for sx in 0..scale {
                            let (px, py) = place(base + col * scale + sx, row as i64 * scale + sy);
                            self.put(px, py, c);
                        }
                    }
                }
            }
        }
    }
}

/// Liang-Barsky clipping of segment a-b to `(xmin, ymin, xmax, ymax)`.
fn clip_segment(a: (f64, f64), b: (f64, f64), r: (f64, f64, f64, f64)) -> Option<((f64, f64), (f64, f64))> {
    let (dx, dy) = (b.0 - a.0, b.1 - a.1);
    let (mut t0, mut t1) = (0.0f64, 1.0f64);
    for (p, q) in [(-dx, a.0 - r.0), (dx, r.2 - a.0), (-dy, a.1 - r.1), (dy, r.3 - a.1)] {
        if p == 0.0 {
            if q < 0.0 {
                return None;
            }
        } else {
            let t = q / p;
            if p < 0.0 {
                t0 = t0.max(t);
            } else {
                t1 = t1.min(t);
            }
        }
    }
    if !t0.is_finite() || !t1.is_finite() || t0 > t1 {
        return None;
    }
    // Rounding with far-away end points can land just outside; clamping
    // keeps the pixel walk bounded.
    let at = |t: f64| ((a.0 + t * dx).clamp(r.0, r.2), (a.1 + t * dy).clamp(r.1, r.3));
    Some((at(t0), at(t1)))
}

fn glyph(c: char) -> &'static [u8; 8] {
    let i = c as usize;
    if (32..=126).contains(&i) {
        &FONT[i - 32]
    } else {
        &FONT['?' as usize - 32]
    }
}

/// Width in pixels of `text` at `scale` (no trailing gap).
fn text_width(text: &str, scale: i64) -> i64 {
    let n = text.chars().count() as i64;
    if n == 0 {
        0
    } else {
        (n * ADVANCE - 1) * scale
    }
}

/// `text`, shortened with "..." when wider than `max_px`.
fn fit_text(text: &str, max_px: i64, scale: i64) -> String {
    if text_width(text, scale) <= max_px {
        return text.to_string();
    }
    let fits = |n: i64| (n * ADVANCE - 1) * scale <= max_px;
    let mut n = 0;
    while fits(n + 4) {
        n += 1;
    }
    if n > 0 {
        let mut s: String = text.chars().take(n as usize).collect();
        s.push_str("...");
        s
    } else {
        let mut n = 0;
        while fits(n + 1) {
            n += 1;
        }
        text.chars().take(n as usize).collect()
    }
}

/// A series' points in axis coordinates; None where a point cannot be shown.
fn placed_points(series: &Series, xs: Scale, ys: Scale) -> Vec<Option<(f64, f64)>> {
    series
        .points
        .iter()
        .map(|&(x, y)| Some((transform(xs, x)?, transform(ys, y)?)))
        .collect()
}

fn extent(vals: impl Iterator<Item = f64>) -> Option<(f64, f64)> {
    vals.fold(None, |acc, v| match acc {
        None => Some((v, v)),
        Some((lo, hi)) => Some((lo.min(v), hi.max(v))),
    })
}

fn ticks_for(scale: Scale, lo: f64, hi: f64, max_ticks: usize) -> Ticks {
    match scale {
        Scale::Linear => linear_ticks(lo, hi, max_ticks),
        Scale::Log10 => log_ticks_exp(lo, hi, max_ticks),
    }
}

/// Pixel positions of the ticks that fall inside the axis, with labels.
fn tick_pixels(ticks: &Ticks, map: &AxisMap) -> (Vec<(i64, String)>, Vec<i64>) {
    let (a, b) = (map.p0.min(map.p1) - 0.5, map.p0.max(map.p1) + 0.5);
    let keep = |p: f64| p >= a && p <= b;
    let major = ticks
        .major
        .iter()
        .filter_map(|t| {
            map.px(t.value)
                .filter(|&p| keep(p))
                .map(|p| (p.round() as i64, t.label.clone()))
        })
        .collect();
    let minor = ticks
        .minor
        .iter()
        .filter_map(|&v| map.px(v).filter(|&p| keep(p)).map(|p| p.round() as i64))
        .collect();
    (major, minor)
}

/// Longest tick label, in characters; longer ones are shortened.
const MAX_TICK_CHARS: i64 = 12;

fn render_into(plot: &Plot, img: &mut RgbImage) {
    let w = i64::from(img.width());
    let h = i64::from(img.height());
    let full = Rect::new(0, 0, w, h);
    // Text doubles on charts big enough for it to stay in proportion.
    let s: i64 = if w.min(h) >= 480 { 2 } else { 1 };
    let title_scale: i64 = if w >= 320 && h >= 200 { s + 1 } else { 1 };
    let pad = 6 * s;
    let tick_len = 4 * s;
    let line_h = LINE_H * s;

    let points: Vec<Vec<Option<(f64, f64)>>> = plot
        .series
        .iter()
        .map(|s| placed_points(s, plot.x_scale, plot.y_scale))
        .collect();
    let all = || points.iter().flatten().flatten();
    let has_data = all().next().is_some();
    let (xlo, xhi) = axis_range(plot.x_scale, extent(all().map(|p| p.0)));
    let (ylo, yhi) = axis_range(plot.y_scale, extent(all().map(|p| p.1)));

    let title = plot.title.trim();
    let x_label = plot.x_label.trim();
    let y_label = plot.y_label.trim();

    // Vertical layout first: the y ticks it allows decide the left margin.
    let title_h = if title.is_empty() {
        0
    } else {
        LINE_H * title_scale + pad
    };
    let top = (pad + title_h).max(pad + line_h / 2);
    let x_label_h = if x_label.is_empty() { 0 } else { line_h + pad };
    let bottom = tick_len + pad + line_h + x_label_h + pad;
    let (y0, y1) = (top, h - bottom);

    let mut canvas = Canvas { img, clip: full };
    if !title.is_empty() {
        let t = fit_text(title, w - 2 * pad, title_scale);
        canvas.text((w - text_width(&t, title_scale)) / 2, pad, &t, title_scale, TEXT);
    }
    if y1 - y0 < 3 * line_h {
        return;
    }
    let ymap = AxisMap {
        scale: plot.y_scale,
        lo: ylo,
        hi: yhi,
        p0: (y1 - 1) as f64,
        p1: y0 as f64,
    };
    // Decade labels are short and evenly spaced, so they can sit closer.
    let y_spacing = match plot.y_scale {
        Scale::Linear => line_h * 3,
        Scale::Log10 => line_h * 2,
    };
    let y_target = ((y1 - y0) / y_spacing).clamp(2, 12) as usize;
    let (y_major, y_minor) = tick_pixels(&ticks_for(plot.y_scale, ylo, yhi, y_target), &ymap);
    let y_major: Vec<(i64, String)> = y_major
        .into_iter()
        .map(|(p, l)| (p, fit_text(&l, (MAX_TICK_CHARS * ADVANCE - 1) * s, s)))
        .collect();
    let y_tick_w = y_major.iter().map(|(_, l)| text_width(l, s)).max().unwrap_or(0);
    let y_label_w = if y_label.is_empty() { 0 } else { line_h + pad };
    let left = pad + y_label_w + y_tick_w + pad + tick_len;
    // Room for half of the last x tick label, which is centred on the edge.
    let right = pad + 3 * ADVANCE * s;
    let (x0, x1) = (left, w - right);
    if x1 - x0 < 6 * ADVANCE * s {
        return;
    }
    let area = Rect { x0, y0, x1, y1 };
    let xmap = AxisMap {
        scale: plot.x_scale,
        lo: xlo,
        hi: xhi,
        p0: x0 as f64,
        p1: (x1 - 1) as f64,
    };
    let x_gap = 2 * ADVANCE * s;
    let mut x_target = ((x1 - x0) / (ADVANCE * s * 10)).clamp(2, 10) as usize;
    let (x_major, x_minor) = loop {
        let (major, minor) = tick_pixels(&ticks_for(plot.x_scale, xlo, xhi, x_target), &xmap);
        let major: Vec<(i64, String)> = major
            .into_iter()
            .map(|(p, l)| (p, fit_text(&l, (MAX_TICK_CHARS * ADVANCE - 1) * s, s)))
            .collect();
        let crowded = major
            .windows(2)
            .any(|p| p[1].0 - p[0].0 < (text_width(&p[0].1, s) + text_width(&p[1].1, s)) / 2 + x_gap);
        if !crowded || x_target <= 2 {
            break (major, minor);
        }
        x_target -= 1;
    };

    // Grid, minor lines under major ones.
    for &p in &x_minor {
        canvas.vline(p, y0, y1 - 1, GRID_MINOR);
    }
    for &p in &y_minor {
        canvas.hline(x0, x1 - 1, p, GRID_MINOR);
    }
    for (p, _) in &x_major {
        canvas.vline(*p, y0, y1 - 1, GRID_MAJOR);
    }
    for (p, _) in &y_major {
        canvas.hline(x0, x1 - 1, *p, GRID_MAJOR);
    }

    draw_series(&mut canvas, plot, &points, &xmap, &ymap, area, s);

    // Frame just outside the plot area, so it never hides data pixels.
    canvas.clip = full;
    canvas.outline(
        Rect {
            x0: x0 - 1,
            y0: y0 - 1,
            x1: x1 + 1,
            y1: y1 + 1,
        },
        FRAME,
    );
    for &p in &x_minor {
        canvas.vline(p, y1 + 1, y1 + tick_len / 2, FRAME);
    }
    for &p in &y_minor {
        canvas.hline(x0 - 1 - tick_len / 2, x0 - 2, p, FRAME);
    }
    // Labels that would touch the previous one are left out.
    let mut last_end = i64::MIN;
    for (p, label) in &x_major {
        canvas.vline(*p, y1 + 1, y1 + tick_len, FRAME);
        let lw = text_width(label, s);
        let lx = (p - lw / 2).clamp(0, (w - lw).max(0));
        if lx >= last_end {
            canvas.text(lx, y1 + tick_len + pad / 2 + 1, label, s, TEXT);
            last_end = lx + lw + ADVANCE * s;
        }
    }
    let mut last_top = i64::MAX;
    for (p, label) in &y_major {
        canvas.hline(x0 - 1 - tick_len, x0 - 2, *p, FRAME);
        let ty = p - (7 * s) / 2;
        if ty + line_h <= last_top {
            canvas.text(x0 - 1 - tick_len - pad / 2 - text_width(label, s), ty, label, s, TEXT);
            last_top = ty;
        }
    }

    if !x_label.is_empty() {
        let t = fit_text(x_label, x1 - x0, s);
        let tx = x0 + (x1 - x0 - text_width(&t, s)) / 2;
        canvas.text(tx, y1 + tick_len + pad + line_h + pad / 2, &t, s, TEXT);
    }
    if !y_label.is_empty() {
        let t = fit_text(y_label, y1 - y0, s);
        let ty = y1 - (y1 - y0 - text_width(&t, s)) / 2;
        canvas.text_up(pad, ty, &t, s, TEXT);
    }

    if !has_data {
        let msg = "no data";
        canvas.text(
            x0 + (x1 - x0 - text_width(msg, s)) / 2,
            y0 + (y1 - y0 - 7 * s) / 2,
            msg,
            s,
            FRAME,
        );
    }
}

/// Lines, markers, point labels and the legend, all inside `area`.
fn draw_series(
    canvas: &mut Canvas,
    plot: &Plot,
    points: &[Vec<Option<(f64, f64)>>],
    xmap: &AxisMap,
    ymap: &AxisMap,
    area: Rect,
    s: i64,
) {
    canvas.clip = area;
    let r = 2 + s;
    let px = |p: (f64, f64)| (xmap.px_t(p.0), ymap.px_t(p.1));
    // Pixels covered by data, for placing labels and the legend clear of it.
    let mut occupied: Vec<(i64, i64)> = Vec::new();
    for (i, (series, pts)) in plot.series.iter().zip(points).enumerate() {
        let color = series_color(i);
        if series.style == SeriesStyle::LineMarkers {
            // An unplaceable point breaks the line rather than bridging it.
            for pair in pts.windows(2) {
                if let [Some(a), Some(b)] = pair {
                    let (a, b) = (px(*a), px(*b));
                    canvas.line(a, b, color);
                    let steps = ((b.0 - a.0).abs().max((b.1 - a.1).abs()) / 4.0).min(2000.0) as i64;
                    for k in 0..=steps {
                        let f = k as f64 / steps.max(1) as f64;
                        occupied.push(((a.0 + f * (b.0 - a.0)) as i64, (a.1 + f * (b.1 - a.1)) as i64));
                    }
                }
            }
        }
        let shape = series_marker(i);
        for p in pts.iter().flatten() {
            let (x, y) = px(*p);
            let (x, y) = (x.round() as i64, y.round() as i64);
            // A white rim keeps overlapping markers and lines apart.
            canvas.marker(shape, x, y, r + 1, BACKGROUND);
            canvas.marker(shape, x, y, r, color);
            occupied.push((x, y));
        }
    }

    // Point labels, each at the first side of its point that is clear of
    // markers and earlier labels.
    let marker_boxes: Vec<Rect> = plot
        .series
        .iter()
        .zip(points)
        .flat_map(|(_, pts)| pts.iter().flatten())
        .map(|p| {
            let (x, y) = px(*p);
            Rect::new(x.round() as i64 - r - 1, y.round() as i64 - r - 1, 2 * r + 3, 2 * r + 3)
        })
        .collect();
    let mut placed: Vec<Rect> = Vec::new();
    let ls = 1;
    for (i, (series, pts)) in plot.series.iter().zip(points).enumerate() {
        let color = darken(series_color(i), 0.7);
        for (p, label) in pts.iter().zip(&series.labels) {
            let (Some(p), false) = (p, label.trim().is_empty()) else {
                continue;
            };
            let text = fit_text(label.trim(), area.width() / 2, ls);
            let (tw, th) = (text_width(&text, ls), 7 * ls);
            let (x, y) = px(*p);
            let (x, y) = (x.round() as i64, y.round() as i64);
            let gap = r + 3;
            let candidates = [
                Rect::new(x + gap, y - th / 2, tw, th),
                Rect::new(x - gap - tw, y - th / 2, tw, th),
                Rect::new(x - tw / 2, y - gap - th, tw, th),
                Rect::new(x - tw / 2, y + gap, tw, th),
                Rect::new(x + gap, y - gap - th + 2, tw, th),
                Rect::new(x + gap, y + gap - 2, tw, th),
            ];
            let cost = |c: &Rect| {
                let outside = if area.contains_rect(c) { 0 } else { 1000 };
                let grown = Rect {
                    x0: c.x0 - 1,
                    y0: c.y0 - 1,
                    x1: c.x1 + 1,
                    y1: c.y1 + 1,
                };
                let hits = placed.iter().filter(|o| o.intersects(&grown)).count() * 10
                    + marker_boxes.iter().filter(|o| o.intersects(&grown)).count();
                outside + hits
            };
            let mut best = candidates[0];
            let mut best_cost = cost(&best);
            for c in &candidates[1..] {
                let k = cost(c);
                if k < best_cost {
                    best = *c;
                    best_cost = k;
                }
            }
            canvas.text(best.x0, best.y0, &text, ls, color);
            placed.push(best);
        }
    }
    for b in &placed {
        occupied.push(((b.x0 + b.x1) / 2, (b.y0 + b.y1) / 2));
        occupied.push((b.x0, b.y0));
        occupied.push((b.x1, b.y1));
    }

    draw_legend(canvas, plot, area, s, &occupied);
}

/// A legend box in whichever corner of `area` covers the fewest data pixels.
fn draw_legend(canvas: &mut Canvas, plot: &Plot, area: Rect, s: i64, occupied: &[(i64, i64)]) {
    let entries: Vec<(usize, &Series)> = plot
        .series
        .iter()
        .enumerate()
        .filter(|(_, se)| !se.name.trim().is_empty())
        .collect();
    if entries.is_empty() {
        return;
    }
    let inner = 5 * s;
    let sample_w = 22 * s;
    let row_h = LINE_H * s + 3 * s;
    let max_rows = ((area.height() - 2 * inner - 8 * s) / row_h).max(0) as usize;
    if max_rows == 0 {
        return;
    }
    let shown = if entries.len() <= max_rows {
        entries.len()
    } else {
        max_rows.saturating_sub(1)
    };
    let hidden = entries.len() - shown;
    let name_max = (area.width() / 2 - sample_w - 3 * inner).max(ADVANCE * s);
    let mut names: Vec<String> = entries[..shown]
        .iter()
        .map(|(_, se)| fit_text(se.name.trim(), name_max, s))
        .collect();
    if hidden > 0 {
        names.push(format!("(+{hidden} more)"));
    }
    let text_w = names.iter().map(|n| text_width(n, s)).max().unwrap_or(0);
    let bw = inner + sample_w + inner + text_w + inner;
    let bh = inner * 2 + names.len() as i64 * row_h - 3 * s;
    let m = 6 * s;
    if bw + 2 * m > area.width() || bh + 2 * m > area.height() {
        return;
    }
    let corners = [
        (area.x1 - m - bw, area.y0 + m),
        (area.x0 + m, area.y0 + m),
        (area.x1 - m - bw, area.y1 - m - bh),
        (area.x0 + m, area.y1 - m - bh),
    ];
    let (bx, by) = corners
        .iter()
        .copied()
        .min_by_key(|&(x, y)| {
            let r = Rect::new(x - 4, y - 4, bw + 8, bh + 8);
            occupied.iter().filter(|&&(px, py)| r.contains(px, py)).count()
        })
        .unwrap_or(corners[0]);
    let rect = Rect::new(bx, by, bw, bh);
    canvas.fill(rect, BACKGROUND);
    canvas.outline(rect, LEGEND_BORDER);
    let r = 2 + s;
    for (row, name) in names.iter().enumerate() {
        let ty = by + inner + row as i64 * row_h;
        let cy = ty + (7 * s) / 2;
        let sx = bx + inner;
        if let Some(&(i, se)) = entries.get(row).filter(|_| row < shown) {
            let color = series_color(i);
            if se.style == SeriesStyle::LineMarkers {
                canvas.line((sx as f64, cy as f64), ((sx + sample_w) as f64, cy as f64), color);
            }
            canvas.marker(series_marker(i), sx + sample_w / 2, cy, r, color);
        }
        canvas.text(sx + sample_w + inner, ty, name, s, TEXT);
    }
}

// ---------------------------------------------------------------------------
// Bitmap font
// ---------------------------------------------------------------------------

/// Glyph cell: 5 columns of ink, rows 0..=6 above the baseline and row 7 for
/// descenders. Bit 4 of each row is the leftmost column.
const GLYPH_W: i64 = 5;
const GLYPH_H: i64 = 8;
/// Advance per character: one blank column between glyphs.
const ADVANCE: i64 = GLYPH_W + 1;
/// Line height including a blank row, so stacked lines never touch.
const LINE_H: i64 = GLYPH_H + 1;

#[rustfmt::skip]
const FONT: [[u8; 8]; 95] = [
    [0b00000, 0b00000, 0b00000, 0b00000, 0b00000, 0b00000, 0b00000, 0b00000], // ' '
    [0b00100, 0b00100, 0b00100, 0b00100, 0b00100, 0b00000, 0b00100, 0b00000], // '!'
    [0b01010, 0b01010, 0b01010, 0b00000, 0b00000, 0b00000, 0b00000, 0b00000], // '"'
    [0b01010, 0b01010, 0b11111, 0b01010, 0b11111, 0b01010, 0b01010, 0b00000], // '#'
    [0b00100, 0b01111, 0b10100, 0b01110, 0b00101, 0b11110, 0b00100, 0b00000], // '$'
    [0b11000, 0b11001, 0b00010, 0b00100, 0b01000, 0b10011, 0b00011, 0b00000], // '%'
    [0b01100, 0b10010, 0b10100, 0b01000, 0b10101, 0b10010, 0b01101, 0b00000], // '&'
    [0b00100, 0b00100, 0b01000, 0b00000, 0b00000, 0b00000, 0b00000, 0b00000], // '\''
    [0b00010, 0b00100, 0b01000, 0b01000, 0b01000, 0b00100, 0b00010, 0b00000], // '('
    [0b01000, 0b00100, 0b00010, 0b00010, 0b00010, 0b00100, 0b01000, 0b00000], // ')'
    [0b00000, 0b00100, 0b10101, 0b01110, 0b10101, 0b00100, 0b00000, 0b00000], // '*'
    [0b00000, 0b00100, 0b00100, 0b11111, 0b00100, 0b00100, 0b00000, 0b00000], // '+'
    [0b00000, 0b00000, 0b00000, 0b00000, 0b00000, 0b01100, 0b00100, 0b01000], // ','
    [0b00000, 0b00000, 0b00000, 0b11111, 0b00000, 0b00000, 0b00000, 0b00000], // '-'
    [0b00000, 0b00000, 0b00000, 0b00000, 0b00000, 0b01100, 0b01100, 0b00000], // '.'
    [0b00000, 0b00001, 0b00010, 0b00100, 0b01000, 0b10000, 0b00000, 0b00000], // '/'
    [0b01110, 0b10001, 0b10011, 0b10101, 0b11001, 0b10001, 0b01110, 0b00000], // '0'
    [0b00100, 0b01100, 0b00100, 0b00100, 0b00100, 0b00100, 0b01110, 0b00000], // '1'
    [0b01110, 0b10001, 0b00001, 0b00010, 0b00100, 0b01000, 0b11111, 0b00000], // '2'
    [0b11111, 0b00010, 0b00100, 0b00010, 0b00001, 0b10001, 0b01110, 0b00000], // '3'
    [0b00010, 0b00110, 0b01010, 0b10010, 0b11111, 0b00010, 0b00010, 0b00000], // '4'
    [0b11111, 0b10000, 0b11110, 0b00001, 0b00001, 0b10001, 0b01110, 0b00000], // '5'
    [0b00110, 0b01000, 0b10000, 0b11110, 0b10001, 0b10001, 0b01110, 0b00000], // '6'
    [0b11111, 0b00001, 0b00010, 0b00100, 0b01000, 0b01000, 0b01000, 0b00000], // '7'
    [0b01110, 0b10001, 0b10001, 0b01110, 0b10001, 0b10001, 0b01110, 0b00000], // '8'
    [0b01110, 0b10001, 0b10001, 0b01111, 0b00001, 0b00010, 0b01100, 0b00000], // '9'
    [0b00000, 0b01100, 0b01100, 0b00000, 0b01100, 0b01100, 0b00000, 0b00000], // ':'
    [0b00000, 0b01100, 0b01100, 0b00000, 0b00000, 0b01100, 0b00100, 0b01000], // ';'
    [0b00010, 0b00100, 0b01000, 0b10000, 0b01000, 0b00100, 0b00010, 0b00000], // '<'
    [0b00000, 0b00000, 0b11111, 0b00000, 0b11111, 0b00000, 0b00000, 0b00000], // '='
    [0b01000, 0b00100, 0b00010, 0b00001, 0b00010, 0b00100, 0b01000, 0b00000], // '>'
    [0b01110, 0b10001, 0b00001, 0b00010, 0b00100, 0b00000, 0b00100, 0b00000], // '?'
    [0b01110, 0b10001, 0b00001, 0b01101, 0b10101, 0b10101, 0b01110, 0b00000], // '@'
    [0b01110, 0b10001, 0b10001, 0b10001, 0b11111, 0b10001, 0b10001, 0b00000], // 'A'
    [0b11110, 0b10001, 0b10001, 0b11110, 0b10001, 0b10001, 0b11110, 0b00000], // 'B'
    [0b01110, 0b10001, 0b10000, 0b10000, 0b10000, 0b10001, 0b01110, 0b00000], // 'C'
    [0b11100, 0b10010, 0b10001, 0b10001, 0b10001, 0b10010, 0b11100, 0b00000], // 'D'
    [0b11111, 0b10000, 0b10000, 0b11110, 0b10000, 0b10000, 0b11111, 0b00000], // 'E'
    [0b11111, 0b10000, 0b10000, 0b11110, 0b10000, 0b10000, 0b10000, 0b00000], // 'F'
    [0b01110, 0b10001, 0b10000, 0b10111, 0b10001, 0b10001, 0b01111, 0b00000], // 'G'
    [0b10001, 0b10001, 0b10001, 0b11111, 0b10001, 0b10001, 0b10001, 0b00000], // 'H'
    [0b01110, 0b00100, 0b00100, 0b00100, 0b00100, 0b00100, 0b01110, 0b00000], // 'I'
    [0b00111, 0b00010, 0b00010, 0b00010, 0b00010, 0b10010, 0b01100, 0b00000], // 'J'
    [0b10001, 0b10010, 0b10100, 0b11000, 0b10100, 0b10010, 0b10001, 0b00000], // 'K'
    [0b10000, 0b10000, 0b10000, 0b10000, 0b10000, 0b10000, 0b11111, 0b00000], // 'L'
    [0b10001, 0b11011, 0b10101, 0b10101, 0b10001, 0b10001, 0b10001, 0b00000], // 'M'
    [0b10001, 0b10001, 0b11001, 0b10101, 0b10011, 0b10001, 0b10001, 0b00000], // 'N'
    [0b01110, 0b10001, 0b10001, 0b10001, 0b10001, 0b10001, 0b01110, 0b00000], // 'O'
    [0b11110, 0b10001, 0b10001, 0b11110, 0b10000, 0b10000, 0b10000, 0b00000], // 'P'
    [0b01110, 0b10001, 0b10001, 0b10001, 0b10101, 0b10010, 0b01101, 0b00000], // 'Q'
    [0b11110, 0b10001, 0b10001, 0b11110, 0b10100, 0b10010, 0b10001, 0b00000], // 'R'
    [0b01111, 0b10000, 0b10000, 0b01110, 0b00001, 0b00001, 0b11110, 0b00000], // 'S'
    [0b11111, 0b00100, 0b00100, 0b00100, 0b00100, 0b00100, 0b00100, 0b00000], // 'T'
    [0b10001, 0b10001, 0b10001, 0b10001, 0b10001, 0b10001, 0b01110, 0b00000], // 'U'
    [0b10001, 0b10001, 0b10001, 0b10001, 0b10001, 0b01010, 0b00100, 0b00000], // 'V'
    [0b10001, 0b10001, 0b10001, 0b10101, 0b10101, 0b10101, 0b01010, 0b00000], // 'W'
    [0b10001, 0b10001, 0b01010, 0b00100, 0b01010, 0b10001, 0b10001, 0b00000], // 'X'
    [0b10001, 0b10001, 0b10001, 0b01010, 0b00100, 0b00100, 0b00100, 0b00000], // 'Y'
    [0b11111, 0b00001, 0b00010, 0b00100, 0b01000, 0b10000, 0b11111, 0b00000], // 'Z'
    [0b01110, 0b01000, 0b01000, 0b01000, 0b01000, 0b01000, 0b01110, 0b00000], // '['
    [0b00000, 0b10000, 0b01000, 0b00100, 0b00010, 0b00001, 0b00000, 0b00000], // '\\'
    [0b01110, 0b00010, 0b00010, 0b00010, 0b00010, 0b00010, 0b01110, 0b00000], // ']'
    [0b00100, 0b01010, 0b10001, 0b00000, 0b00000, 0b00000, 0b00000, 0b00000], // '^'
    [0b00000, 0b00000, 0b00000, 0b00000, 0b00000, 0b00000, 0b00000, 0b11111], // '_'
    [0b01000, 0b00100, 0b00010, 0b00000, 0b00000, 0b00000, 0b00000, 0b00000], // '`'
    [0b00000, 0b00000, 0b01110, 0b00001, 0b01111, 0b10001, 0b01111, 0b00000], // 'a'
    [0b10000, 0b10000, 0b10110, 0b11001, 0b10001, 0b10001, 0b11110, 0b00000], // 'b'
    [0b00000, 0b00000, 0b01110, 0b10000, 0b10000, 0b10001, 0b01110, 0b00000], // 'c'
    [0b00001, 0b00001, 0b01101, 0b10011, 0b10001, 0b10001, 0b01111, 0b00000], // 'd'
    [0b00000, 0b00000, 0b01110, 0b10001, 0b11111, 0b10000, 0b01110, 0b00000], // 'e'
    [0b00110, 0b01001, 0b01000, 0b11100, 0b01000, 0b01000, 0b01000, 0b00000], // 'f'
    [0b00000, 0b00000, 0b01111, 0b10001, 0b10001, 0b01111, 0b00001, 0b01110], // 'g'
    [0b10000, 0b10000, 0b10110, 0b11001, 0b10001, 0b10001, 0b10001, 0b00000], // 'h'
    [0b00100, 0b00000, 0b01100, 0b00100, 0b00100, 0b00100, 0b01110, 0b00000], // 'i'
    [0b00010, 0b00000, 0b00110, 0b00010, 0b00010, 0b00010, 0b10010, 0b01100], // 'j'
    [0b10000, 0b10000, 0b10010, 0b10100, 0b11000, 0b10100, 0b10010, 0b00000], // 'k'
    [0b01100, 0b00100, 0b00100, 0b00100, 0b00100, 0b00100, 0b01110, 0b00000], // 'l'
    [0b00000, 0b00000, 0b11010, 0b10101, 0b10101, 0b10001, 0b10001, 0b00000], // 'm'
    [0b00000, 0b00000, 0b10110, 0b11001, 0b10001, 0b10001, 0b10001, 0b00000], // 'n'
    [0b00000, 0b00000, 0b01110, 0b10001, 0b10001, 0b10001, 0b01110, 0b00000], // 'o'
    [0b00000, 0b00000, 0b11110, 0b10001, 0b10001, 0b11110, 0b10000, 0b10000], // 'p'
    [0b00000, 0b00000, 0b01111, 0b10001, 0b10001, 0b01111, 0b00001, 0b00001], // 'q'
    [0b00000, 0b00000, 0b10110, 0b11001, 0b10000, 0b10000, 0b10000, 0b00000], // 'r'
    [0b00000, 0b00000, 0b01111, 0b10000, 0b01110, 0b00001, 0b11110, 0b00000], // 's'
    [0b01000, 0b01000, 0b11100, 0b01000, 0b01000, 0b01001, 0b00110, 0b00000], // 't'
    [0b00000, 0b00000, 0b10001, 0b10001, 0b10001, 0b10011, 0b01101, 0b00000], // 'u'
    [0b00000, 0b00000, 0b10001, 0b10001, 0b10001, 0b01010, 0b00100, 0b00000], // 'v'
    [0b00000, 0b00000, 0b10001, 0b10001, 0b10101, 0b10101, 0b01010, 0b00000], // 'w'
    [0b00000, 0b00000, 0b10001, 0b01010, 0b00100, 0b01010, 0b10001, 0b00000], // 'x'
    [0b00000, 0b00000, 0b10001, 0b10001, 0b10001, 0b01111, 0b00001, 0b01110], // 'y'
    [0b00000, 0b00000, 0b11111, 0b00010, 0b00100, 0b01000, 0b11111, 0b00000], // 'z'
    [0b00010, 0b00100, 0b00100, 0b01000, 0b00100, 0b00100, 0b00010, 0b00000], // '{'
    [0b00100, 0b00100, 0b00100, 0b00100, 0b00100, 0b00100, 0b00100, 0b00000], // '|'
    [0b01000, 0b00100, 0b00100, 0b00010, 0b00100, 0b00100, 0b01000, 0b00000], // '}'
    [0b00000, 0b00000, 0b01000, 0b10101, 0b00010, 0b00000, 0b00000, 0b00000], // '~'
];

#[cfg(test)]
mod tests {
    use super::*;

    fn values(t: &Ticks) -> Vec<f64> {
        t.major.iter().map(|t| t.value).collect()
    }

    fn labels(t: &Ticks) -> Vec<&str> {
        t.major.iter().map(|t| t.label.as_str()).collect()
    }

    /// True when `step` is 1, 2 or 5 times a power of ten.
    fn is_125(step: f64) -> bool {
        let m = step / 10f64.powf(step.log10().floor());
        [1.0, 2.0, 5.0, 10.0].iter().any(|&k| (m - k).abs() < 1e-6)
    }

    #[test]
    fn linear_ticks_use_125_steps() {
        let t = linear_ticks(0.0, 10.0, 5);
        assert_eq!(values(&t), vec![0.0, 2.0, 4.0, 6.0, 8.0, 10.0]);
        assert_eq!(labels(&t), vec!["0", "2", "4", "6", "8", "10"]);

        let t = linear_ticks(0.0, 1.0, 10);
        assert_eq!(t.major.len(), 11);
        assert_eq!(t.major[0].label, "0.0");
        assert_eq!(t.major[3].label, "0.3");
        assert_eq!(t.major[10].label, "1.0");

        let t = linear_ticks(-3.7, 12.2, 8);
        assert_eq!(values(&t), vec![-2.0, 0.0, 2.0, 4.0, 6.0, 8.0, 10.0, 12.0]);
        assert_eq!(
            labels(&linear_ticks(-0.35, 0.25, 6)),
            vec!["-0.3", "-0.2", "-0.1", "0.0", "0.1", "0.2"]
        );

        let t = linear_ticks(0.0, 3e6, 4);
        assert_eq!(labels(&t), vec!["0", "1e6", "2e6", "3e6"]);
        let t = linear_ticks(1e-5, 4e-5, 3);
        assert_eq!(labels(&t), vec!["1e-5", "2e-5", "3e-5", "4e-5"]);

        for (lo, hi, n) in [
            (0.0, 7.3, 6),
            (-0.013, 0.021, 5),
            (123.0, 9876.0, 7),
            (1e-9, 3e-9, 4),
            (-50.0, -49.0, 3),
        ] {
            let v = values(&linear_ticks(lo, hi, n));
            assert!(v.len() >= 2 && v.len() <= n + 1, "{lo}..{hi}: {v:?}");
            let step = v[1] - v[0];
            assert!(is_125(step), "{lo}..{hi}: step {step}");
            for pair in v.windows(2) {
                assert!(((pair[1] - pair[0]) / step - 1.0).abs() < 1e-6);
            }
            assert!(v[0] >= lo - step * 1e-6 && *v.last().unwrap() <= hi + step * 1e-6);
        }
    }

    #[test]
    fn linear_ticks_degenerate_inputs() {
        assert_eq!(values(&linear_ticks(10.0, 0.0, 5)), values(&linear_ticks(0.0, 10.0, 5)));
        assert_eq!(values(&linear_ticks(3.0, 3.0, 5)), vec![3.0]);
        assert!(linear_ticks(f64::NAN, 1.0, 5).major.is_empty());
        assert!(linear_ticks(0.0, f64::INFINITY, 5).major.is_empty());
        let t = linear_ticks(f64::MIN, f64::MAX, 4);
        assert!(!t.major.is_empty() && t.major.len() <= 5);
        // Adjacent ticks at 1e16 cannot be told apart from the step; no hang.
        let t = linear_ticks(1e16, 1e16 + 4.0, 100);
        assert!(t.major.len() <= 101);
        assert!(linear_ticks(0.0, 1.0, 0).major.len() <= 2);
    }

    #[test]
    fn log_ticks_are_decades_with_minor_2_to_9() {
        let t = log10_ticks(1e-3, 1e3, 10);
        assert_eq!(labels(&t), vec!["1e-3", "0.01", "0.1", "1", "10", "100", "1e3"]);
        for (tick, k) in t.major.iter().zip(-3..) {
            assert!((tick.value.log10() - f64::from(k)).abs() < 1e-12);
        }
        assert_eq!(t.minor.len(), 6 * 8);
        assert!((t.minor[0] - 2e-3).abs() < 1e-15 && (t.minor[7] - 9e-3).abs() < 1e-15);

        // Partial decades at the ends still get their minor ticks.
        let t = log10_ticks(3.0, 2000.0, 10);
        assert_eq!(labels(&t), vec!["10", "100", "1e3"]);
        assert_eq!(t.minor.first().copied(), Some(3.0));
        assert!((t.minor.last().unwrap() - 2000.0).abs() < 1e-9);

        // Too many decades: every 5th is labelled and the rest become minor.
        let t = log10_ticks(1.0, 1e12, 4);
        assert_eq!(labels(&t), vec!["1", "1e5", "1e10"]);
        assert_eq!(t.minor.len(), 13 - 3);

        assert!(log10_ticks(0.0, 10.0, 5).major.is_empty());
        assert!(log10_ticks(-1.0, 10.0, 5).major.is_empty());
        assert!(log10_ticks(1.0, f64::NAN, 5).major.is_empty());
        assert_eq!(labels(&log10_ticks(1e3, 1.0, 5)), vec!["1", "10", "100", "1e3"]);
        let t = log10_ticks(1e-300, 1e300, 6);
        assert!(t.major.len() >= 2 && t.major.len() <= 7);
    }

    #[test]
    fn narrow_log_axes_still_get_labels() {
        assert_eq!(labels(&log10_ticks(0.9, 11.0, 10)), vec!["1", "2", "5", "10"]);
        assert_eq!(labels(&log10_ticks(0.28, 0.53, 10)), vec!["0.3", "0.4", "0.5"]);
        assert_eq!(
            labels(&log10_ticks(1.5e4, 6e4, 10)),
            vec!["2e4", "3e4", "4e4", "5e4", "6e4"]
        );
        let t = log10_ticks(0.3, 3.0, 10);
        assert_eq!(labels(&t), vec!["0.5", "1", "2"]);
        assert_eq!(t.minor.len(), 9 - 3 + 1);
        for (lo, hi) in [
            (5.0, 5.0),
            (2.0, 8.0),
            (1.0, 5.0),
            (0.02, 0.03),
            (3.001, 3.002),
            (1e-310, 1e-310),
        ] {
            let (a, b) = axis_range(Scale::Log10, Some((f64::log10(lo), f64::log10(hi))));
            let t = log_ticks_exp(a, b, 10);
            assert!(t.major.len() >= 2, "{lo}..{hi}: {:?}", labels(&t));
            assert!(a < lo.log10() && b > hi.log10());
        }
        let (a, b) = axis_range(Scale::Log10, Some((0.0, 5.0)));
        assert!(a < 0.0 && a > -0.5 && b > 5.0 && b < 5.5);
        assert_eq!(
            labels(&log_ticks_exp(a, b, 10)),
            vec!["1", "10", "100", "1e3", "1e4", "1e5"]
        );
    }

    #[test]
    fn linear_axis_range_has_margin_and_never_collapses() {
        let (a, b) = axis_range(Scale::Linear, Some((0.0, 10.0)));
        assert!(a < 0.0 && a > -1.0 && b > 10.0 && b < 11.0);
        for v in [0.0, 7.0, -3e-310, 1e300, f64::MAX] {
            let (a, b) = axis_range(Scale::Linear, Some((v, v)));
            assert!(
                a.is_finite() && b.is_finite() && b / 2.0 - a / 2.0 > 0.0,
                "{v}: {a}..{b}"
            );
        }
        let (a, b) = axis_range(Scale::Linear, Some((f64::MIN, f64::MAX)));
        assert!(a.is_finite() && b.is_finite());
    }

    #[test]
    fn mapping_is_monotone() {
        let x = AxisMap {
            scale: Scale::Linear,
            lo: -5.0,
            hi: 20.0,
            p0: 50.0,
            p1: 750.0,
        };
        let y = AxisMap {
            scale: Scale::Log10,
            lo: -3.0,
            hi: 4.0,
            p0: 500.0,
            p1: 20.0,
        };
        assert_eq!(x.px(-5.0), Some(50.0));
        assert_eq!(x.px(20.0), Some(750.0));
        assert!((y.px(1e-3).unwrap() - 500.0).abs() < 1e-9);
        assert!((y.px(1e4).unwrap() - 20.0).abs() < 1e-9);
        let mut prev_x = f64::NEG_INFINITY;
        let mut prev_y = f64::INFINITY;
        for i in 0..=200 {
            let vx = -5.0 + 25.0 * f64::from(i) / 200.0;
            let px = x.px(vx).unwrap();
            assert!(px > prev_x);
            prev_x = px;
            let vy = 10f64.powf(-3.0 + 7.0 * f64::from(i) / 200.0);
            let py = y.px(vy).unwrap();
            assert!(py < prev_y, "y grows upwards");
            prev_y = py;
        }
        assert_eq!(y.px(0.0), None);
        assert_eq!(y.px(-1.0), None);
        assert_eq!(x.px(f64::NAN), None);
        assert_eq!(x.px(f64::INFINITY), None);
        let huge = AxisMap {
            scale: Scale::Linear,
            lo: f64::MIN,
            hi: f64::MAX,
            p0: 0.0,
            p1: 100.0,
        };
        assert!((huge.px(0.0).unwrap() - 50.0).abs() < 1e-9);
    }

    #[test]
    fn text_is_shortened_to_fit() {
        assert_eq!(text_width("", 1), 0);
        assert_eq!(text_width("ab", 2), 22);
        assert_eq!(fit_text("short", 100, 1), "short");
        let t = fit_text(&"x".repeat(1000), 120, 1);
        assert!(t.ends_with("...") && text_width(&t, 1) <= 120);
        assert_eq!(fit_text("abcdef", 11, 1), "ab");
        assert_eq!(fit_text("abcdef", 0, 1), "");
        assert!(FONT.iter().flatten().all(|&row| row < 32));
        assert_eq!(glyph('A'), &FONT[33]);
        assert_eq!(glyph('\u{e9}'), glyph('?'));
    }

    #[test]
    fn segment_clipping() {
        let r = (0.0, 0.0, 10.0, 10.0);
        assert_eq!(
            clip_segment((-5.0, 5.0), (15.0, 5.0), r),
            Some(((0.0, 5.0), (10.0, 5.0)))
        );
        assert_eq!(clip_segment((-5.0, -5.0), (-1.0, 20.0), r), None);
        assert_eq!(clip_segment((2.0, 2.0), (3.0, 3.0), r), Some(((2.0, 2.0), (3.0, 3.0))));
        let (p, q) = clip_segment((-1e300, 5.0), (1e300, 5.0), r).unwrap();
        for (x, y) in [p, q] {
            assert!((0.0..=10.0).contains(&x) && y == 5.0);
        }
    }

    fn sample_plot() -> Plot {
        let mut plot = Plot::new("Sample", "x", "y");
        plot.series.push(Series::line(
            "a",
            (0..10).map(|i| (f64::from(i), f64::from(i * i))).collect(),
        ));
        plot.series.push(Series::scatter("b", vec![(2.0, 50.0), (7.0, 10.0)]));
        plot
    }

    /// Pixels in the central region that differ from the background and
    /// that match the first series' colour.
    fn ink(img: &RgbImage) -> (usize, usize) {
        let (w, h) = img.dimensions();
        let mut any = 0;
        let mut first = 0;
        for y in h / 5..h * 4 / 5 {
            for x in w / 5..w * 4 / 5 {
                let p = *img.get_pixel(x, y);
                any += usize::from(p != BACKGROUND);
                first += usize::from(p == series_color(0));
            }
        }
        (any, first)
    }

    #[test]
    fn render_has_size_and_data_pixels() {
        for (w, h) in [(640, 480), (300, 200), (1200, 800)] {
            let img = sample_plot().render(w, h);
            assert_eq!(img.dimensions(), (w, h));
            let (any, first) = ink(&img);
            assert!(any > 100 && first > 50, "{w}x{h}: {any} {first}");
        }
        // Series colours differ.
        let c: std::collections::HashSet<_> = (0..PALETTE.len()).map(series_color).collect();
        assert_eq!(c.len(), PALETTE.len());
    }

    #[test]
    fn degenerate_inputs_do_not_panic() {
        let mut plots = vec![Plot::default(), Plot::new("empty", "", "")];
        let mut single = sample_plot();
        single.series = vec![Series::line("one", vec![(3.0, 4.0)])];
        plots.push(single);
        let mut equal = sample_plot();
        equal.series = vec![Series::line("flat", vec![(1.0, 2.0); 5])];
        plots.push(equal);
        let mut bad = sample_plot();
        bad.series.push(Series::line(
            "bad",
            vec![
                (f64::NAN, 1.0),
                (1.0, f64::INFINITY),
                (f64::NEG_INFINITY, 2.0),
                (0.0, 0.0),
                (-1.0, -5.0),
                (2.0, 3.0),
            ],
        ));
        let mut log = bad.clone();
        log.x_scale = Scale::Log10;
        log.y_scale = Scale::Log10;
        plots.push(bad);
        plots.push(log.clone());
        let mut only_bad = log.clone();
        only_bad.series = vec![Series::line("nonpositive", vec![(0.0, 1.0), (-3.0, -3.0)])];
        plots.push(only_bad);
        let mut extreme = sample_plot();
        extreme.series = vec![Series::line(
            "x",
            vec![(f64::MIN, f64::MAX), (f64::MAX, f64::MIN), (0.0, 0.0)],
        )];
        plots.push(extreme.clone());
        extreme.x_scale = Scale::Log10;
        extreme.y_scale = Scale::Log10;
        extreme
            .series
            .push(Series::line("tiny", vec![(1e-320, 1e-320), (5e-324, 1e308)]));
        plots.push(extreme);
        let long = "a very long label that goes on ".repeat(40);
        let mut huge = sample_plot();
        huge.title = long.clone();
        huge.x_label = long.clone();
        huge.y_label = format!("{long}\n\tunicode \u{1f600}");
        huge.series[0].name = long.clone();
        huge.series[0].labels = vec![long.clone(); 20];
        for i in 0..25 {
            huge.series
                .push(Series::scatter(format!("s{i}"), vec![(f64::from(i), 1.0)]));
        }
        plots.push(huge);
        let mut unnamed = sample_plot();
        for s in &mut unnamed.series {
            s.name.clear();
            s.labels = vec![String::new(), "p1".into()];
        }
        plots.push(unnamed);

        for plot in &plots {
            for (w, h) in [(0, 0), (1, 1), (7, 300), (300, 7), (40, 30), (120, 90), (640, 480)] {
                let img = plot.render(w, h);
                assert_eq!(img.dimensions(), (w, h));
            }
        }
    }

    #[test]
    fn log_plot_skips_nonpositive_points() {
        let mut plot = Plot::new("log", "x", "y");
        plot.x_scale = Scale::Log10;
        plot.y_scale = Scale::Log10;
        plot.series.push(Series::line(
            "s",
            vec![(-1.0, 5.0), (1.0, 1.0), (10.0, 100.0), (100.0, 0.0)],
        ));
        let pts = placed_points(&plot.series[0], plot.x_scale, plot.y_scale);
        assert_eq!(pts, vec![None, Some((0.0, 0.0)), Some((1.0, 2.0)), None]);
        let (any, first) = ink(&plot.render(400, 300));
        assert!(any > 0 && first > 0);
    }

    #[test]
    fn save_png_writes_a_decodable_file() {
        let dir = std::env::temp_dir().join(format!("projtex-plot-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("p.png");
        sample_plot().save_png(&path, 320, 240).unwrap();
        let back = image::open(&path).unwrap();
        assert_eq!((back.width(), back.height()), (320, 240));
        assert!(sample_plot().save_png(&dir.join("missing/p.png"), 10, 10).is_err());
        std::fs::remove_dir_all(&dir).ok();
    }

    /// Writes `plot-example.png` to the temporary folder for looking at:
    /// `cargo test --release --lib plot::tests::example -- --ignored`.
    #[test]
    #[ignore]
    fn example() {
        let sizes = [1.0, 10.0, 100.0, 1e3, 1e4, 1e5];
        let mut lines = Plot::new("Build time vs. triangles", "triangles", "time (ms)");
        lines.x_scale = Scale::Log10;
        lines.y_scale = Scale::Log10;
        for (name, c, p) in [
            ("median split", 0.002, 1.0),
            ("SAH sweep", 0.01, 1.1),
            ("SAH binned (32)", 0.004, 1.05),
            ("brute force", 0.0005, 2.0),
        ] {
            let pts = sizes.iter().map(|&n: &f64| (n, c * n.powf(p) + 0.003)).collect();
            lines.series.push(Series::line(name, pts));
        }

        let mut scatter = Plot::new("Error vs. time per configuration", "time (ms)", "max error (px)");
        scatter.y_scale = Scale::Log10;
        let configs = [
            ("r=64 s=1", 2.1, 0.8),
            ("r=64 s=4", 5.3, 0.21),
            ("r=128 s=1", 4.0, 0.33),
            ("r=128 s=4", 11.8, 0.052),
            ("r=256 s=1", 9.6, 0.09),
            ("r=256 s=4", 30.2, 0.011),
            ("r=512 s=1", 24.9, 0.03),
            ("r=512 s=4", 78.0, 0.0024),
        ];
        scatter.series.push(
            Series::scatter("exact", configs.iter().map(|c| (c.1, c.2)).collect())
                .with_labels(configs.iter().map(|c| c.0.to_string()).collect()),
        );
        scatter.series.push(
            Series::scatter("approx", configs.iter().map(|c| (c.1 * 0.6, c.2 * 1.9)).collect())
                .with_labels(configs.iter().map(|c| format!("{}*", c.0)).collect()),
        );

        let (w, h) = (1000, 650);
        let a = lines.render(w, h);
        let b = scatter.render(w, h);
        let mut both = RgbImage::from_pixel(w, 2 * h, BACKGROUND);
        image::imageops::replace(&mut both, &a, 0, 0);
        image::imageops::replace(&mut both, &b, 0, i64::from(h));
        let mut bytes = Vec::new();
        both.write_to(&mut std::io::Cursor::new(&mut bytes), image::ImageFormat::Png)
            .unwrap();
        let path = std::env::temp_dir().join("plot-example.png");
        crate::output::write_atomic(&path, &bytes).unwrap();
        lines
            .save_png(&std::env::temp_dir().join("plot-example-small.png"), 480, 320)
            .unwrap();
    }
}
