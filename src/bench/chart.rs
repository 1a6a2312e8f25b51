//! SVG charts for the bench reports, drawn with plotters: line and scatter
//! series on linear or log10 axes, with a legend and optional per-point
//! labels. SVG leaves the glyphs to the viewer, so no font ships or is
//! looked up.
//!
//! Values that cannot be placed (NaN, infinities, non-positive values on a
//! log axis) are left out rather than failing the chart.

use std::ops::Range;
use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use plotters::coord::ranged1d::{AsRangedCoord, ValueFormatter};
use plotters::coord::Shift;
use plotters::element::ComposedElement;
use plotters::prelude::*;

/// How an axis maps values to positions.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Scale {
    #[default]
    Linear,
    /// Decades equally spaced; values <= 0 are left out.
    Log10,
}

/// One data series.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Series {
    pub name: String,
    pub points: Vec<(f64, f64)>,
    /// Points joined in order by a line (else markers only).
    pub line: bool,
    /// A dashed line, for a series that is a baseline of another.
    pub dashed: bool,
    /// Index into the palette and the markers; series that belong
    /// together (a measure and its baseline) share one.
    pub color: usize,
    /// Drawn beside `points[i]` where present and non-empty.
    pub labels: Vec<String>,
}

impl Series {
    pub fn line(name: impl Into<String>, points: Vec<(f64, f64)>) -> Self {
        Series {
            name: name.into(),
            points,
            line: true,
            ..Series::default()
        }
    }

    pub fn scatter(name: impl Into<String>, points: Vec<(f64, f64)>) -> Self {
        Series {
            name: name.into(),
            points,
            ..Series::default()
        }
    }

    pub fn with_labels(mut self, labels: Vec<String>) -> Self {
        self.labels = labels;
        self
    }

    pub fn with_color(mut self, color: usize) -> Self {
        self.color = color;
        self
    }

    pub fn dashed(mut self) -> Self {
        self.dashed = true;
        self
    }
}

/// A chart: titles, axis scales and series; ranges follow the data.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Chart {
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    pub x_scale: Scale,
    pub y_scale: Scale,
    pub series: Vec<Series>,
}

impl Chart {
    pub fn new(title: impl Into<String>, x_label: impl Into<String>, y_label: impl Into<String>) -> Self {
        Chart {
            title: title.into(),
            x_label: x_label.into(),
            y_label: y_label.into(),
            ..Chart::default()
        }
    }
}

/// The `--plot` argument: only SVG is written, so another extension is
/// refused before any measuring starts.
pub fn svg_path(s: &str) -> Result<PathBuf, String> {
    let p = PathBuf::from(s);
    match p.extension().and_then(|e| e.to_str()) {
        Some(e) if e.eq_ignore_ascii_case("svg") => crate::output::output_arg(s),
        _ => Err(format!("{s:?}: plots are written as SVG only; name the file FILE.svg")),
    }
}

/// Writes `charts` as one SVG, a grid of `columns` panels of `panel`
/// pixels each, in reading order. The file is replaced atomically, so a
/// failed write leaves any previous chart intact.
pub fn save_svg(path: &Path, charts: &[Chart], columns: usize, panel: (u32, u32)) -> Result<()> {
    let columns = columns.clamp(1, charts.len().max(1));
    let rows = charts.len().div_ceil(columns).max(1);
    let mut svg = String::new();
    {
        let size = (panel.0 * columns as u32, panel.1 * rows as u32);
        let root = SVGBackend::with_string(&mut svg, size).into_drawing_area();
        root.fill(&WHITE)?;
        for (chart, area) in charts.iter().zip(root.split_evenly((rows, columns))) {
            draw(&area, chart).with_context(|| format!("drawing the chart {:?}", chart.title))?;
        }
        root.present()?;
    }
    crate::output::write_atomic(path, svg.as_bytes()).with_context(|| format!("writing {}", path.display()))
}

type Area<'a> = DrawingArea<SVGBackend<'a>, Shift>;

fn draw(area: &Area, chart: &Chart) -> Result<()> {
    let xs = values(chart, |p| p.0, chart.x_scale);
    let ys = values(chart, |p| p.1, chart.y_scale);
    // Point labels run to the right of their points.
    let labelled = chart.series.iter().any(|s| s.labels.iter().any(|l| !l.is_empty()));
    let right = if labelled { 0.15 } else { 0.0 };
    let (x, y) = (range(&xs, chart.x_scale, right), range(&ys, chart.y_scale, 0.0));
    // Each scale is its own coordinate type, hence one call per pair.
    match (chart.x_scale, chart.y_scale) {
        (Scale::Linear, Scale::Linear) => draw_in(area, chart, x, y),
        (Scale::Linear, Scale::Log10) => draw_in(area, chart, x, y.log_scale()),
        (Scale::Log10, Scale::Linear) => draw_in(area, chart, x.log_scale(), y),
        (Scale::Log10, Scale::Log10) => draw_in(area, chart, x.log_scale(), y.log_scale()),
    }
}

/// The placeable values of one coordinate over every series.
fn values(chart: &Chart, pick: fn(&(f64, f64)) -> f64, scale: Scale) -> Vec<f64> {
    chart
        .series
        .iter()
        .flat_map(|s| s.points.iter().map(pick))
        .filter(|&v| placeable(v, scale))
        .collect()
}

fn placeable(v: f64, scale: Scale) -> bool {
    v.is_finite() && (scale == Scale::Linear || v > 0.0)
}

/// The axis range: the data with a margin (`right` more on the high end,
/// for point labels), widened where it is empty or a single value. A log
/// axis snaps to a decade within a third of one, and always spans at least
/// one labelled decade.
pub fn range(values: &[f64], scale: Scale, right: f64) -> Range<f64> {
    let lo = values.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = values.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    match scale {
        Scale::Linear => {
            if !(lo.is_finite() && hi.is_finite()) {
                return 0.0..1.0;
            }
            let span = if hi > lo { hi - lo } else { lo.abs().max(1.0) * 10.0 };
            (lo - span * 0.05)..(hi + span * (0.05 + right))
        }
        Scale::Log10 => {
            if !(lo.is_finite() && hi.is_finite()) {
                return 1.0..10.0;
            }
            let (lo, hi) = (lo.log10(), hi.log10());
            // Snapping never leaves a point on the frame.
            let snaps = |gap: f64| (0.05..0.3).contains(&gap);
            // The slack keeps the decade itself inside, through rounding.
            let mut a = if snaps(lo - lo.floor()) {
                lo.floor() - 1e-6
            } else {
                lo - 0.1
            };
            let span = (hi - a).max(1.0);
            let mut b = if snaps(hi.ceil() - hi) {
                hi.ceil() + 1e-6
            } else {
                hi + 0.1
            };
            b += span * right;
            if a.ceil() > b.floor() {
                a = a.floor();
                b = b.max(a + 1.0);
            }
            10f64.powf(a)..10f64.powf(b)
        }
    }
}

/// Tick text: plain numbers, powers of ten as `1e4` beyond four digits, and
/// no float noise from the tick arithmetic.
pub fn tick_label(v: f64) -> String {
    if v == 0.0 || !v.is_finite() {
        return format!("{v}");
    }
    let v: f64 = format!("{v:.9e}").parse().unwrap_or(v);
    let exp = v.abs().log10();
    if !(-3.0..4.0).contains(&exp) && (exp - exp.round()).abs() < 1e-9 {
        format!("{}e{}", if v < 0.0 { "-1" } else { "1" }, exp.round())
    } else if v.abs() >= 1e5 || v.abs() < 1e-3 {
        format!("{v:e}")
    } else {
        format!("{v}")
    }
}

/// Tableau's ten colours: distinct, and readable on white.
const PALETTE: [RGBColor; 10] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
    RGBColor(188, 189, 34),
    RGBColor(23, 190, 207),
];

fn color(k: usize) -> RGBColor {
    PALETTE[k % PALETTE.len()]
}

/// A marker after up to two line segments, all in pixel offsets from a
/// point. One concrete type for every marker shape, as the legend needs.
type Glyph<C, DB> = ComposedElement<C, DB, PathElement<Px>, ComposedElement<Px, DB, PathElement<Px>, Polygon<Px>>>;
/// A pixel position.
type Px = (i32, i32);

/// Marker `k` (a circle, square, triangle or cross, so series stay apart
/// in grey print too) centred `dx` pixels right of `at`, after the line
/// segments `path` (pixel offsets from `at`; empty for none).
fn glyph<DB: DrawingBackend, C>(at: C, dx: i32, k: usize, color: RGBColor, path: [Vec<Px>; 2]) -> Glyph<C, DB> {
    let stroke = color.stroke_width(2);
    let [a, b] = path;
    EmptyElement::at(at)
        + PathElement::new(a, stroke)
        + PathElement::new(b, stroke)
        + Polygon::new(marker_shape(k, dx), color.filled())
}

/// The outline of marker `k`, centred at (`dx`, 0).
fn marker_shape(k: usize, dx: i32) -> Vec<Px> {
    let at = |x: f64, y: f64| (dx + x.round() as i32, y.round() as i32);
    match k % 4 {
        0 => (0..12)
            .map(|i| {
                let a = i as f64 * std::f64::consts::TAU / 12.0;
                at(4.5 * a.cos(), 4.5 * a.sin())
            })
            .collect(),
        1 => vec![at(-4.0, -4.0), at(4.0, -4.0), at(4.0, 4.0), at(-4.0, 4.0)],
        2 => vec![at(0.0, -5.5), at(5.0, 3.5), at(-5.0, 3.5)],
        // A plus sign, one polygon of twelve corners.
        _ => [
            (-1.5, -5.0),
            (1.5, -5.0),
            (1.5, -1.5),
            (5.0, -1.5),
            (5.0, 1.5),
            (1.5, 1.5),
            (1.5, 5.0),
            (-1.5, 5.0),
            (-1.5, 1.5),
            (-5.0, 1.5),
            (-5.0, -1.5),
            (-1.5, -1.5),
        ]
        .into_iter()
        .map(|(x, y)| at(x, y))
        .collect(),
    }
}

/// Point label height in pixels.
const LABEL_PX: i32 = 12;

/// Where a point's label goes, as an offset of its top-left corner from
/// the point: right of the point at the first height that stays inside
/// `frame` and overlaps no marker or earlier label, else left of it, else
/// where it overlaps. The width is estimated, as an SVG's text is laid
/// out by its viewer.
fn label_offset(at: Px, label: &str, frame: &(Range<i32>, Range<i32>), placed: &mut Vec<[i32; 4]>) -> Px {
    let w = (label.chars().count() as f64 * LABEL_PX as f64 * 0.55).ceil() as i32;
    let h = LABEL_PX;
    let rows = [-h / 2, -h - 6, 6, -2 * h - 8, h + 8];
    let candidates = rows
        .iter()
        .map(|&dy| (7, dy))
        .chain(rows.iter().map(|&dy| (-7 - w, dy)));
    let boxed = |(dx, dy): Px| [at.0 + dx, at.1 + dy, at.0 + dx + w, at.1 + dy + h];
    let inside =
        |b: &[i32; 4]| frame.0.start <= b[0] && b[2] <= frame.0.end && frame.1.start <= b[1] && b[3] <= frame.1.end;
    let free = |b: &[i32; 4]| {
        inside(b)
            && !placed
                .iter()
                .any(|o| b[0] < o[2] && o[0] < b[2] && b[1] < o[3] && o[1] < b[3])
    };
    let best = candidates.clone().find(|&c| free(&boxed(c))).unwrap_or((7, -h / 2));
    placed.push(boxed(best));
    best
}

/// The legend's sample line: solid, dashed, or none for a scatter.
fn legend_path(s: &Series) -> [Vec<Px>; 2] {
    match (s.line, s.dashed) {
        (false, _) => [Vec::new(), Vec::new()],
        (true, false) => [vec![(0, 0), (28, 0)], Vec::new()],
        (true, true) => [vec![(0, 0), (6, 0)], vec![(22, 0), (28, 0)]],
    }
}

/// Which corner the legend goes in: the one with the fewest points near it.
fn legend_corner(chart: &Chart, x: &Range<f64>, y: &Range<f64>) -> SeriesLabelPosition {
    let frac = |v: f64, r: &Range<f64>, scale: Scale| match scale {
        Scale::Linear => (v - r.start) / (r.end - r.start),
        Scale::Log10 => (v.log10() - r.start.log10()) / (r.end.log10() - r.start.log10()),
    };
    let points: Vec<(f64, f64)> = chart
        .series
        .iter()
        .flat_map(|s| &s.points)
        .filter(|p| placeable(p.0, chart.x_scale) && placeable(p.1, chart.y_scale))
        .map(|p| (frac(p.0, x, chart.x_scale), frac(p.1, y, chart.y_scale)))
        .collect();
    let corners = [
        (SeriesLabelPosition::UpperRight, true, true),
        (SeriesLabelPosition::UpperLeft, false, true),
        (SeriesLabelPosition::LowerLeft, false, false),
        (SeriesLabelPosition::LowerRight, true, false),
    ];
    let crowd = |right: bool, upper: bool| {
        points
            .iter()
            .filter(|(px, py)| {
                (if right { *px > 0.65 } else { *px < 0.35 }) && (if upper { *py > 0.55 } else { *py < 0.45 })
            })
            .count()
    };
    corners
        .iter()
        .min_by_key(|(_, right, upper)| crowd(*right, *upper))
        .map_or(SeriesLabelPosition::UpperRight, |c| c.0.clone())
}

fn draw_in<X, Y>(area: &Area, chart: &Chart, x: X, y: Y) -> Result<()>
where
    X: AsRangedCoord<Value = f64>,
    Y: AsRangedCoord<Value = f64>,
    X::CoordDescType: ValueFormatter<f64> + 'static,
    Y::CoordDescType: ValueFormatter<f64> + 'static,
{
    let mut ctx = ChartBuilder::on(area)
        .caption(&chart.title, ("sans-serif", 22))
        .margin(14)
        .x_label_area_size(44)
        .y_label_area_size(64)
        .build_cartesian_2d(x, y)?;
    let (xr, yr) = (ctx.x_range(), ctx.y_range());
    let corner = legend_corner(chart, &xr, &yr);
    ctx.configure_mesh()
        .x_desc(&chart.x_label)
        .y_desc(&chart.y_label)
        .x_labels(12)
        .y_labels(12)
        .x_label_formatter(&|v| tick_label(*v))
        .y_label_formatter(&|v| tick_label(*v))
        .label_style(("sans-serif", 14))
        .axis_desc_style(("sans-serif", 16))
        .light_line_style(RGBColor(236, 236, 236))
        .bold_line_style(RGBColor(205, 205, 205))
        .draw()?;
    let (xs, ys) = (chart.x_scale, chart.y_scale);
    for s in &chart.series {
        let (k, c) = (s.color, color(s.color));
        let pts: Vec<(f64, f64)> = s
            .points
            .iter()
            .copied()
            .filter(|p| placeable(p.0, xs) && placeable(p.1, ys))
            .collect();
        if s.line && s.dashed {
            ctx.draw_series(DashedLineSeries::new(pts.clone(), 8, 5, c.stroke_width(2)))?;
        } else if s.line {
            ctx.draw_series(LineSeries::new(pts.clone(), c.stroke_width(2)))?;
        }
        let anno = ctx.draw_series(pts.iter().map(|&p| glyph(p, 0, k, c, Default::default())))?;
        let path = legend_path(s);
        anno.label(s.name.as_str())
            .legend(move |p| glyph(p, 14, k, c, path.clone()));
    }
    // Labels go on top of every series, placed once all markers are known.
    let mut placed: Vec<[i32; 4]> = chart
        .series
        .iter()
        .flat_map(|s| &s.points)
        .filter(|p| placeable(p.0, xs) && placeable(p.1, ys))
        .map(|p| {
            let (x, y) = ctx.backend_coord(p);
            [x - 5, y - 5, x + 5, y + 5]
        })
        .collect();
    let frame = ctx.plotting_area().get_pixel_range();
    for s in &chart.series {
        let font = ("sans-serif", LABEL_PX).into_font().color(&color(s.color));
        for (&p, l) in s.points.iter().zip(&s.labels) {
            if l.is_empty() || !placeable(p.0, xs) || !placeable(p.1, ys) {
                continue;
            }
            let offset = label_offset(ctx.backend_coord(&p), l, &frame, &mut placed);
            ctx.draw_series(std::iter::once(
                EmptyElement::at(p) + Text::new(l.clone(), offset, font.clone()),
            ))?;
        }
    }
    ctx.configure_series_labels()
        .position(corner)
        .margin(12)
        .label_font(("sans-serif", 15))
        .background_style(WHITE.mix(0.85))
        .border_style(RGBColor(160, 160, 160))
        .draw()?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn only_svg_paths_are_taken() {
        assert!(svg_path("docs/accuracy.svg").is_ok());
        assert!(svg_path("A.SVG").is_ok());
        let e = svg_path("plot.png").unwrap_err();
        assert!(e.contains("plot.png") && e.contains("SVG"), "{e}");
        assert!(svg_path("plot").is_err());
    }

    #[test]
    fn ranges_widen_and_log_ranges_span_a_decade() {
        assert_eq!(range(&[], Scale::Linear, 0.0), 0.0..1.0);
        assert_eq!(range(&[], Scale::Log10, 0.0), 1.0..10.0);
        let r = range(&[5.0], Scale::Linear, 0.0);
        assert!(r.start < 5.0 && r.end > 5.0);
        let r = range(&[10.0, 20.0], Scale::Linear, 0.5);
        assert!(r.start < 10.0 && r.end > 25.0, "{r:?}");
        let r = range(&[12.0, 35.0], Scale::Log10, 0.0);
        assert!(r.start <= 10.0 && r.end >= 35.0, "{r:?}");
        let near = |a: f64, b: f64| (a / b - 1.0).abs() < 1e-4;
        let r = range(&[1.5, 0.8e5], Scale::Log10, 0.0);
        assert!(near(r.start, 1.0) && near(r.end, 1e5), "{r:?}");
        let r = range(&[0.13, 161.0], Scale::Log10, 0.0);
        assert!(near(r.start, 0.1) && r.end > 161.0 && r.end < 300.0, "{r:?}");
        // Points on a decade keep a margin.
        let r = range(&[1.0, 1e5], Scale::Log10, 0.0);
        assert!(r.start < 1.0 && r.end > 1e5 && r.end < 2e5, "{r:?}");
    }

    #[test]
    fn tick_labels_are_short() {
        assert_eq!(tick_label(10.0), "10");
        assert_eq!(tick_label(0.1), "0.1");
        assert_eq!(tick_label(1000.0000000000001), "1000");
        assert_eq!(tick_label(1e4), "1e4");
        assert_eq!(tick_label(1e-5), "1e-5");
        assert_eq!(tick_label(2.5), "2.5");
    }

    #[test]
    fn bad_values_are_left_out_and_the_file_is_written() {
        let d = std::env::temp_dir().join(format!("projtex-chart-{}", std::process::id()));
        std::fs::create_dir_all(&d).unwrap();
        let mut c = Chart::new("t <&>", "x", "y");
        c.x_scale = Scale::Log10;
        c.y_scale = Scale::Log10;
        c.series.push(Series::line(
            "a",
            vec![(1.0, 1.0), (10.0, f64::NAN), (-1.0, 3.0), (100.0, 0.5)],
        ));
        c.series
            .push(Series::scatter("b", vec![(f64::INFINITY, 1.0)]).with_labels(vec!["p".into()]));
        c.series.push(Series::line("empty", Vec::new()).dashed());
        let p = d.join("c.svg");
        save_svg(&p, &[c.clone(), Chart::default()], 2, (400, 300)).unwrap();
        let svg = std::fs::read_to_string(&p).unwrap();
        assert!(
            svg.starts_with("<svg") && svg.contains("t &lt;&amp;&gt;"),
            "{}",
            &svg[..200.min(svg.len())]
        );
        std::fs::remove_dir_all(&d).ok();
    }
}
