//! What `projtex bench overhead` prints and writes: the table, CSV and
//! JSON from one row type, and the log-log plot.

use std::path::Path;

use anyhow::{Context, Result};
use serde::{Deserialize, Serialize};

use super::{Args, Config, Row, Strategy};
use crate::bench::chart::{Chart, Scale, Series};
use crate::bench::report::{self, BenchReport, Csv, Plot, Text};

/// The row of the same cell for the floor of `row`'s strategy.
fn floor_of<'a>(rows: &'a [Row], row: &Row) -> Option<&'a Row> {
    rows.iter().find(|r| {
        r.extent == row.extent && r.objects == row.objects && r.config.floor && r.config.strategy == row.config.strategy
    })
}

/// One configuration of one cell: a line of the table, the CSV and the
/// JSON. NaN (no timestamps, or no floor to compare with) prints as `-`
/// and `null`.
#[derive(Clone, Debug, Serialize)]
pub struct Line {
    pub width: u32,
    pub height: u32,
    pub objects: u32,
    pub triangles: u64,
    pub strategy: &'static str,
    pub floor: bool,
    pub frames: u32,
    pub record_ms: f64,
    pub record_ns_per_object: f64,
    pub submit_wait_ms: f64,
    pub gpu_ms: f64,
    pub gpu_ns_per_object: f64,
    pub frame_ms: f64,
    pub frame_ns_per_object: f64,
    pub frame_over_floor: f64,
}

/// The report's lines, each row with its per-object costs and its ratio
/// to its floor.
pub fn lines(rows: &[Row]) -> Vec<Line> {
    rows.iter()
        .map(|r| Line {
            width: r.extent[0],
            height: r.extent[1],
            objects: r.objects,
            triangles: r.triangles,
            strategy: r.config.strategy.name(),
            floor: r.config.floor,
            frames: r.frames,
            record_ms: r.record_ms,
            record_ns_per_object: r.per_object_ns(r.record_ms),
            submit_wait_ms: r.submit_ms,
            gpu_ms: r.gpu_ms,
            gpu_ns_per_object: r.per_object_ns(r.gpu_ms),
            frame_ms: r.frame_ms,
            frame_ns_per_object: r.per_object_ns(r.frame_ms),
            frame_over_floor: match floor_of(rows, r) {
                Some(f) if !r.config.floor => r.frame_ms / f.frame_ms,
                _ => f64::NAN,
            },
        })
        .collect()
}

/// A saved report line, as far as the rows need it (the per-object and
/// floor columns follow from these).
#[derive(Deserialize)]
struct SavedLine {
    width: u32,
    height: u32,
    objects: u32,
    triangles: u64,
    strategy: String,
    floor: bool,
    frames: u32,
    record_ms: f64,
    submit_wait_ms: f64,
    gpu_ms: f64,
    frame_ms: f64,
}

/// The rows of a run saved with `--csv`; errors name the file and the line.
pub(super) fn read_csv(path: &Path) -> Result<Vec<Row>> {
    let lines: Vec<SavedLine> = report::read_csv(path)?;
    lines
        .into_iter()
        .enumerate()
        .map(|(k, l)| {
            let strategy = Strategy::from_name(&l.strategy)
                .with_context(|| format!("{}: line {}: unknown strategy {:?}", path.display(), k + 2, l.strategy))?;
            Ok(Row {
                extent: [l.width, l.height],
                objects: l.objects,
                triangles: l.triangles,
                config: Config {
                    strategy,
                    floor: l.floor,
                },
                frames: l.frames,
                record_ms: l.record_ms,
                submit_ms: l.submit_wait_ms,
                gpu_ms: l.gpu_ms,
                frame_ms: l.frame_ms,
            })
        })
        .collect()
}

/// What `--json` prints.
#[derive(Serialize)]
struct Report<'a> {
    device: &'a str,
    triangles: u32,
    multi_draw_indirect: bool,
    seconds: f64,
    rows: &'a [Line],
}

/// Prints the table or the JSON, and writes the CSV and the plot asked for.
pub(super) fn print(args: &Args, rows: &[Row], device: &str, mdi: bool, seconds: f64) -> Result<()> {
    let lines = lines(rows);
    let took = if seconds.is_finite() {
        format!(", {seconds:.0} s")
    } else {
        String::new()
    };
    let mut text = Text::default()
        .line(format!(
            "per-object overhead: {} triangles in all, objects tiling the viewport, {device}{took}",
            args.triangles
        ))
        .line(
            "medians over the frames shown, every configuration interleaved; \"floor\" = the same loop with zero-area draws from shaders that read nothing",
        );
    if !mdi {
        text = text.line("mdi left out: the device lacks multiDrawIndirect or drawIndirectFirstInstance");
    }
    let same_cell = |a: &Line, b: &Line| (a.width, a.height, a.objects) == (b.width, b.height, b.objects);
    BenchReport {
        text: text.grouped(&lines, same_cell)?,
        csv: Csv::of(args.common.csv.as_deref(), &lines)?,
        json: Report {
            device,
            triangles: args.triangles,
            multi_draw_indirect: mdi,
            seconds,
            rows: &lines,
        },
        plot: args.plot.as_deref().map(|path| Plot {
            path,
            charts: plots(rows),
            columns: 3,
            panel: (760, 540),
        }),
    }
    .emit(args.common.json)
}

/// A panel's title and the time it shows, in ms.
type Measure = (&'static str, fn(&Row) -> f64);

/// One panel per (resolution, measure): recording, GPU and frame time per
/// object, resolutions in rows; one line per configuration, each floor
/// dashed in its way's colour.
fn plots(rows: &[Row]) -> Vec<Chart> {
    let mut extents: Vec<[u32; 2]> = rows.iter().map(|r| r.extent).collect();
    extents.dedup();
    let mut configs: Vec<Config> = Vec::new();
    for r in rows {
        if !configs.contains(&r.config) {
            configs.push(r.config);
        }
    }
    let measures: [Measure; 3] = [
        ("CPU recording", |r| r.record_ms),
        ("GPU (timestamps)", |r| r.gpu_ms),
        ("frame (record + submit + wait)", |r| r.frame_ms),
    ];
    let mut charts = Vec::new();
    for extent in &extents {
        for (what, value) in &measures {
            let mut chart = Chart::new(
                format!("{what}, {}x{}", extent[0], extent[1]),
                "objects",
                "ns per object",
            );
            chart.x_scale = Scale::Log10;
            chart.y_scale = Scale::Log10;
            for c in &configs {
                let pts: Vec<(f64, f64)> = rows
                    .iter()
                    .filter(|r| r.extent == *extent && r.config == *c)
                    .map(|r| (r.objects as f64, r.per_object_ns(value(r))))
                    .collect();
                let way = Strategy::ALL.iter().position(|&s| s == c.strategy).unwrap_or(0);
                let series = Series::line(c.name(), pts).with_color(way);
                chart.series.push(if c.floor { series.dashed() } else { series });
            }
            charts.push(chart);
        }
    }
    charts
}
