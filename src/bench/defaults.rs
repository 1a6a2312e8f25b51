//! `projtex bench defaults`: how well the initial styles read, the paper's
//! heuristics against `"contrast": "auto"`, on the built-in assembly and
//! every shared model at the default camera.
//!
//! Both are rendered without edges and unsharp masking, so that what is
//! measured is the tone the styles give (edges darken borders whatever the
//! tones are). Per model and mode:
//! - the share of object pixels within 5/255 of the background;
//! - over all pairs of neighbouring pixels (right and below) that belong to
//!   two different objects, the share whose tones differ by less than 8/255;
//! - the time the defaults take: the oriented boxes of every object (their
//!   longest axes are the initial directions) and resolving the style,
//!   which for `auto` includes finding where parts meet and choosing levels.
//!
//! And once per model, the default box's worst volume ratio against the
//! exact minimum ([`crate::math::obb_exact`]).

use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{Context, Result};
use serde::Serialize;

use super::report::{BenchReport, Text};
use crate::app::{load_scene, render_scene, RenderJob};
use crate::math::bounds::{Obb, ObbMethod};
use crate::scene::Scene;
use crate::style::{Contrast, Style};

#[derive(clap::Args, Debug, Clone)]
pub struct Args {
    /// Print one JSON object instead of the table.
    #[arg(long)]
    pub json: bool,
    /// The shared models folder (default: `$PROJTEX_MODELS`, else
    /// `../shared/models` beside the source tree).
    #[arg(long)]
    pub models: Option<PathBuf>,
    #[arg(long, default_value_t = 1024, value_parser = clap::value_parser!(u32).range(16..))]
    pub width: u32,
    #[arg(long, default_value_t = 768, value_parser = clap::value_parser!(u32).range(16..))]
    pub height: u32,
    /// Use the device whose name contains this text.
    #[arg(long)]
    pub device: Option<String>,
}

/// Goals: near-background share at most this on every model ...
pub const NEAR_BACKGROUND_GOAL: f64 = 0.02;
/// ... and weak borders at most this share of the paper's.
pub const WEAK_BORDER_GOAL: f64 = 0.5;

/// ... and the default box at most this much larger than the exact one.
pub const OBB_GOAL: f64 = 1.01;

/// Within this many code values of the background, a pixel is lost in it.
pub const NEAR_BACKGROUND: u8 = 5;
/// Below this many code values, a border between two objects is weak.
pub const WEAK_BORDER: u8 = 8;

/// What one render shows.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Tones {
    pub object_pixels: u64,
    pub near_background: u64,
    pub border_pairs: u64,
    pub weak_borders: u64,
}

impl Tones {
    pub fn near_background_share(&self) -> f64 {
        self.near_background as f64 / self.object_pixels.max(1) as f64
    }

    pub fn weak_border_share(&self) -> f64 {
        self.weak_borders as f64 / self.border_pairs.max(1) as f64
    }
}

/// Counts the tones of an image (gray, channel 0) against the background
/// code value, with the object id of every pixel (0: background).
pub fn count_tones(gray: &[u8], ids: &[u32], width: usize, background: u8) -> Tones {
    let mut t = Tones::default();
    let height = ids.len().checked_div(width).unwrap_or(0);
    for y in 0..height {
        for x in 0..width {
            let i = y * width + x;
            if ids[i] == 0 {
                continue;
            }
            t.object_pixels += 1;
            t.near_background += u64::from(gray[i].abs_diff(background) <= NEAR_BACKGROUND);
            let right = (x + 1 < width).then_some(i + 1);
            let below = (y + 1 < height).then_some(i + width);
            for j in [right, below].into_iter().flatten() {
                if ids[j] != 0 && ids[j] != ids[i] {
                    t.border_pairs += 1;
                    t.weak_borders += u64::from(gray[i].abs_diff(gray[j]) < WEAK_BORDER);
                }
            }
        }
    }
    t
}

/// One model's figures.
#[derive(Clone, Debug)]
pub struct Row {
    pub model: String,
    pub objects: usize,
    /// Paper, then auto.
    pub modes: Vec<(Contrast, Tones, f64)>,
    pub obb_ms: f64,
    pub obb_worst: f64,
    pub obb_worst_object: String,
}

fn mode_name(c: Contrast) -> &'static str {
    match c {
        Contrast::Auto => "auto",
        Contrast::Paper => "paper",
    }
}

/// Renders the scene in one mode and counts its tones; also the time the
/// style takes to resolve.
fn measure_mode(scene: &Scene, contrast: Contrast, args: &Args) -> Result<(Tones, f64)> {
    let style = Style {
        contrast,
        ..Style::default()
    };
    let start = Instant::now();
    style.resolve(scene)?;
    let resolve_ms = start.elapsed().as_secs_f64() * 1e3;
    let job = RenderJob {
        no_edges: true,
        no_unsharp: true,
        read_gbuffer: true,
        device: args.device.clone(),
        ..RenderJob::new([args.width, args.height])
    };
    let background = (style.look.display.background[0] * 255.0).round() as u8;
    let report = render_scene(scene.clone(), style, &job)?;
    let g = report.gbuffer.as_ref().context("the render reads the G-buffer back")?;
    let gray: Vec<u8> = report.image.pixels().map(|p| p.0[0]).collect();
    Ok((count_tones(&gray, &g.ids, g.extent[0] as usize, background), resolve_ms))
}

/// The default boxes' time and their worst ratio against the exact ones.
fn measure_boxes(scene: &Scene) -> (f64, f64, String) {
    let points: Vec<Vec<_>> = scene.objects.iter().map(|o| scene.object_points(o).collect()).collect();
    let start = Instant::now();
    let fits: Vec<Obb> = points.iter().map(|p| Obb::fit(p)).collect();
    let ms = start.elapsed().as_secs_f64() * 1e3;
    let mut worst = (1.0f64, String::new());
    for ((o, p), fit) in scene.objects.iter().zip(&points).zip(&fits) {
        let exact = Obb::fit_with(p, ObbMethod::Exact);
        let r = crate::bench::obb::ratio(fit, &exact);
        if r > worst.0 {
            worst = (r, format!("{} (id {})", o.name, o.id));
        }
    }
    (ms, worst.0, worst.1)
}

pub fn run(args: &Args) -> Result<()> {
    let dir = args.models.clone().unwrap_or_else(super::models_dir);
    let mut notes = Vec::new();
    let mut rows = Vec::new();
    // The built-in assembly first, then the shared models.
    let sources = std::iter::once(None).chain(super::SHARED_MODELS.iter().map(|rel| Some(*rel)));
    for rel in sources {
        let loaded = match rel {
            None => load_scene(None),
            Some(rel) => load_scene(Some(&dir.join(rel))),
        };
        let scene = match loaded {
            Ok(s) => s,
            Err(e) => {
                notes.push(format!("skipped: {e:#}"));
                continue;
            }
        };
        let name = match rel {
            None => "built-in assembly".to_owned(),
            Some(rel) => Path::new(rel)
                .parent()
                .and_then(|p| p.to_str())
                .unwrap_or(rel)
                .to_owned(),
        };
        let mut modes = Vec::new();
        for c in [Contrast::Paper, Contrast::Auto] {
            let (tones, ms) = measure_mode(&scene, c, args).with_context(|| format!("{name} ({})", mode_name(c)))?;
            modes.push((c, tones, ms));
        }
        let (obb_ms, obb_worst, obb_worst_object) = measure_boxes(&scene);
        rows.push(Row {
            model: name,
            objects: scene.objects.len(),
            modes,
            obb_ms,
            obb_worst,
            obb_worst_object,
        });
    }
    if rows.len() < 2 {
        anyhow::bail!("bench defaults: no model could be loaded from {}", dir.display());
    }
    BenchReport {
        json: Report {
            notes: &notes,
            near_background_code_values: NEAR_BACKGROUND,
            weak_border_code_values: WEAK_BORDER,
            rows: &flat(&rows),
            goals: &goal_rows(&rows),
        },
        text: Text::default().block(&table(&rows, &notes)?),
        csv: None,
        plot: None,
    }
    .emit(args.json)
}

/// Whether the goals hold on a row: returns (near background, weak borders).
pub fn goals(r: &Row) -> (bool, bool) {
    let get = |c: Contrast| r.modes.iter().find(|m| m.0 == c).map(|m| m.1);
    match (get(Contrast::Paper), get(Contrast::Auto)) {
        (Some(p), Some(a)) => (
            a.near_background_share() <= NEAR_BACKGROUND_GOAL,
            a.weak_border_share() <= p.weak_border_share() * WEAK_BORDER_GOAL,
        ),
        _ => (false, false),
    }
}

/// One printed row: a model in one mode; the boxes only on its first.
#[derive(Serialize)]
pub struct ModeRow {
    pub model: String,
    pub objects: usize,
    pub contrast: &'static str,
    pub object_pixels: u64,
    pub near_background_share: f64,
    pub border_pairs: u64,
    pub weak_border_share: f64,
    pub resolve_ms: f64,
    pub obb_ms: Option<f64>,
    /// How much larger than the exact box the worst default box is, in %
    /// (a ratio would print as 1.010 for 1.0099).
    pub obb_worst_excess_pct: Option<f64>,
}

/// Whether `auto` meets each goal on a model.
#[derive(Serialize)]
pub struct GoalRow {
    pub model: String,
    pub near_background: bool,
    pub weak_borders: bool,
    pub obb: bool,
    pub obb_worst_object: String,
}

#[derive(Serialize)]
struct Report<'a> {
    notes: &'a [String],
    near_background_code_values: u8,
    weak_border_code_values: u8,
    rows: &'a [ModeRow],
    goals: &'a [GoalRow],
}

pub fn flat(rows: &[Row]) -> Vec<ModeRow> {
    rows.iter()
        .flat_map(|r| {
            r.modes.iter().enumerate().map(move |(k, (c, t, ms))| ModeRow {
                model: r.model.clone(),
                objects: r.objects,
                contrast: mode_name(*c),
                object_pixels: t.object_pixels,
                near_background_share: t.near_background_share(),
                border_pairs: t.border_pairs,
                weak_border_share: t.weak_border_share(),
                resolve_ms: *ms,
                obb_ms: (k == 0).then_some(r.obb_ms),
                obb_worst_excess_pct: (k == 0).then_some(100.0 * (r.obb_worst - 1.0)),
            })
        })
        .collect()
}

pub fn goal_rows(rows: &[Row]) -> Vec<GoalRow> {
    rows.iter()
        .map(|r| {
            let (near_background, weak_borders) = goals(r);
            GoalRow {
                model: r.model.clone(),
                near_background,
                weak_borders,
                obb: r.obb_worst <= OBB_GOAL,
                obb_worst_object: r.obb_worst_object.clone(),
            }
        })
        .collect()
}

pub fn table(rows: &[Row], notes: &[String]) -> Result<String> {
    let text = notes
        .iter()
        .fold(Text::default(), |t, n| t.line(format!("note: {n}")))
        .line(format!(
            "object pixels within {NEAR_BACKGROUND}/255 of the background, and borders between objects whose tones differ\nby less than {WEAK_BORDER}/255 (neighbouring pixel pairs), without edges and unsharp masking\n"
        ))
        .grouped(&flat(rows), |a, b| a.model == b.model)?
        .line(format!(
            "\ngoals for auto: near background <= {:.0}% on every model, weak borders at most half the paper's, obb worst <= {OBB_GOAL}\n",
            100.0 * NEAR_BACKGROUND_GOAL
        ))
        .table(&goal_rows(rows))?;
    Ok(text.as_str().to_owned())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tones_count_background_and_borders() {
        // 3×2: background, object 1 at 253 and 100, object 2 at 104 and 40.
        let ids = [0, 1, 1, 0, 2, 2];
        let gray = [255, 253, 100, 255, 104, 40];
        let t = count_tones(&gray, &ids, 3, 255);
        assert_eq!(t.object_pixels, 4);
        assert_eq!(t.near_background, 1);
        // Borders: (1,253)-(2,104) below, (1,100)-(2,40) below.
        assert_eq!((t.border_pairs, t.weak_borders), (2, 0));
        let t = count_tones(&[255, 100, 104, 255, 104, 40], &ids, 3, 255);
        assert_eq!((t.border_pairs, t.weak_borders), (2, 1));
    }
}
