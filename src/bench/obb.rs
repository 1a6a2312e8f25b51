//! `projtex bench obb`: oriented-box quality and speed per method.
//!
//! Every object of the shared models and a set of generated, randomly
//! rotated parts gets a box from each method and from the exact algorithm
//! (the reference). Quality is the ratio of a method's box volume to the
//! reference's (surface area for flat objects, whose volume is zero);
//! speed is the median over repetitions of the time one thread takes for
//! the whole group, per 100,000 input vertices.

use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::Result;
use glam::{DAffine3, DQuat, DVec3};
use serde::Serialize;

use crate::math::bounds::{diameter, longest_world_axis, Aabb, Obb, ObbMethod, EXTENT_TIE};
use crate::math::obb_search::SplitMix64;
use crate::scene::curved::{curved_part, CurvedKind};
use crate::scene::shapes;

use super::report::{self, BenchReport, Text};

/// Arguments of `projtex bench obb`.
#[derive(clap::Args, Debug, Clone)]
pub struct Args {
    /// Print one JSON object instead of the table.
    #[arg(long)]
    pub json: bool,
    /// The shared models folder (default: `$PROJTEX_MODELS`, else
    /// `../shared/models` beside the source tree).
    #[arg(long)]
    pub models: Option<PathBuf>,
    /// Timing repetitions per method and group (the median is reported).
    #[arg(long, default_value_t = 5)]
    pub repeat: u32,
    /// Generated parts of each kind.
    #[arg(long, default_value_t = 24)]
    pub shapes: u32,
    /// Only the groups whose name contains this text.
    #[arg(long)]
    pub only: Option<String>,
}

/// The methods compared with the reference, baselines first.
pub const METHODS: [ObbMethod; 6] = [
    ObbMethod::World,
    ObbMethod::PcaVertices,
    ObbMethod::PcaHull,
    ObbMethod::Unpolished,
    ObbMethod::Search,
    ObbMethod::Reference,
];

/// Goal of the default method: mean and worst ratio to the exact box, and
/// ms per 100k vertices.
pub const GOAL: (f64, f64, f64) = (1.02, 1.01, 20.0);

/// One object to box.
pub struct Item {
    pub name: String,
    pub points: Vec<DVec3>,
}

/// A named set of objects whose figures are reported together.
pub struct Group {
    pub name: String,
    pub items: Vec<Item>,
}

/// One method's figures on one group; the names are the JSON's.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Figures {
    pub method: &'static str,
    #[serde(rename = "mean_ratio")]
    pub mean: f64,
    #[serde(rename = "worst_ratio")]
    pub worst: f64,
    /// The smallest ratio: below 1 where the method beat the reference.
    #[serde(rename = "best_ratio")]
    pub best: f64,
    /// The object with the worst ratio.
    #[serde(rename = "worst_object")]
    pub worst_item: String,
    #[serde(rename = "ms_per_100k_vertices")]
    pub ms_per_100k: f64,
}

/// A method's box against the reference's: ≥ 1 unless the method found a
/// smaller box. Volumes are compared, or surface areas when the reference
/// box is flat ([`Obb::measure_against`]). Empty and single-point sets
/// compare as equal.
pub fn ratio(method: &Obb, reference: &Obb) -> f64 {
    let (m, r) = (method.measure_against(reference), reference.measure_against(reference));
    if r > 0.0 {
        m / r
    } else if m > 0.0 {
        f64::INFINITY
    } else {
        1.0
    }
}

/// Mean and worst (largest) of the ratios, with the worst one's index.
pub fn summarise(ratios: &[f64]) -> (f64, f64, usize) {
    if ratios.is_empty() {
        return (f64::NAN, f64::NAN, 0);
    }
    let mean = ratios.iter().sum::<f64>() / ratios.len() as f64;
    let (k, worst) = ratios
        .iter()
        .copied()
        .enumerate()
        .fold((0, f64::NEG_INFINITY), |b, (k, r)| if r > b.1 { (k, r) } else { b });
    (mean, worst, k)
}

/// The kinds of generated parts: flat-faced and round ones first, then
/// curved ones, whose smallest box is flush with no large face.
pub const KINDS: [&str; 11] = [
    "boxes",
    "cylinders",
    "tubes",
    "l-brackets",
    "gears",
    "thin plates",
    "revolved",
    "nozzles",
    "bent tubes",
    "swept profiles",
    "blended shells",
];

/// Generated parts of each kind, randomly rotated and placed (fixed seed).
pub fn generated(per_kind: u32) -> Vec<Group> {
    let mut rng = SplitMix64(0x0BB_BE7C);
    let mut groups = Vec::new();
    for (kind, name) in KINDS.iter().enumerate() {
        let mut items = Vec::new();
        for k in 0..per_kind {
            let mut u = |lo: f64, hi: f64| lo + (hi - lo) * rng.unit();
            let mesh = match kind {
                0 => shapes::cuboid(DVec3::new(u(0.2, 5.0), u(0.2, 5.0), u(0.2, 5.0))),
                1 => shapes::cylinder(u(0.2, 3.0), u(0.1, 8.0), u(8.0, 97.0) as u32),
                2 => {
                    let r = u(0.2, 3.0);
                    shapes::tube(r, r * u(0.5, 0.95), u(0.05, 6.0), u(8.0, 97.0) as u32)
                }
                3 => {
                    let t = u(0.05, 0.4);
                    shapes::l_bracket(u(1.0, 6.0), u(1.0, 6.0), t, u(0.5, 5.0))
                }
                4 => {
                    let root = u(0.5, 3.0);
                    shapes::gear(root, root * u(1.05, 1.3), u(8.0, 60.0) as u32, u(0.1, 2.0), root * 0.4)
                }
                5 => {
                    let (a, b) = (u(1.0, 8.0), u(1.0, 8.0));
                    shapes::cuboid(DVec3::new(a, b, a.min(b) * u(0.002, 0.05)))
                }
                6 => curved_part(CurvedKind::Revolved, &mut u),
                7 => curved_part(CurvedKind::Nozzle, &mut u),
                8 => curved_part(CurvedKind::BentTube, &mut u),
                9 => curved_part(CurvedKind::Swept, &mut u),
                _ => curved_part(
                    if k % 2 == 0 {
                        CurvedKind::RoundedBox
                    } else {
                        CurvedKind::Sheet
                    },
                    &mut u,
                ),
            };
            let rot = rng.rotation().unwrap_or(DQuat::IDENTITY);
            let at = DVec3::new(rng.unit(), rng.unit(), rng.unit()) * 2000.0 - 1000.0;
            let m = DAffine3::from_rotation_translation(rot, at);
            items.push(Item {
                name: format!("{name} #{k}"),
                points: mesh.transformed(&m).positions,
            });
        }
        groups.push(Group {
            name: (*name).to_owned(),
            items,
        });
    }
    groups
}

/// The shared models' objects, one group per model; missing files are
/// reported in `notes` and skipped.
pub fn models(dir: &Path, notes: &mut Vec<String>) -> Vec<Group> {
    let mut groups = Vec::new();
    for rel in super::SHARED_MODELS {
        let path = dir.join(rel);
        match crate::app::load_scene(Some(&path)) {
            Ok(scene) => {
                let items = scene
                    .objects
                    .iter()
                    .map(|o| Item {
                        name: format!("{} (id {})", o.name, o.id),
                        points: scene.object_points(o).collect(),
                    })
                    .collect();
                let name = Path::new(rel)
                    .parent()
                    .and_then(|p| p.to_str())
                    .unwrap_or(rel)
                    .to_owned();
                groups.push(Group { name, items });
            }
            Err(e) => notes.push(format!("skipped: {e}")),
        }
    }
    groups
}

/// Median wall time of `repeat` runs of `f`, in milliseconds. A run of
/// over a second is timed once: noise is small against it, and the slow
/// searches would otherwise dominate the bench's own run time.
fn median_ms(repeat: u32, mut f: impl FnMut()) -> f64 {
    let mut t: Vec<f64> = Vec::new();
    for _ in 0..repeat.max(1) {
        let start = Instant::now();
        f();
        t.push(start.elapsed().as_secs_f64() * 1e3);
        if t[0] > 1e3 {
            break;
        }
    }
    t.sort_by(f64::total_cmp);
    t[t.len() / 2]
}

/// Figures of every method (and the reference's time) on one group.
fn measure_group(g: &Group, repeat: u32) -> (Vec<Figures>, f64) {
    let vertices: usize = g.items.iter().map(|i| i.points.len()).sum();
    let per_100k = |ms: f64| if vertices > 0 { ms * 1e5 / vertices as f64 } else { 0.0 };
    let start = Instant::now();
    let refs: Vec<Obb> = g
        .items
        .iter()
        .map(|i| Obb::fit_with(&i.points, ObbMethod::Exact))
        .collect();
    let ref_ms = start.elapsed().as_secs_f64() * 1e3;
    let figures = METHODS
        .iter()
        .map(|&m| {
            let ratios: Vec<f64> = g
                .items
                .iter()
                .zip(&refs)
                .map(|(i, r)| ratio(&Obb::fit_with(&i.points, m), r))
                .collect();
            let (mean, worst, k) = summarise(&ratios);
            let best = ratios.iter().copied().fold(f64::INFINITY, f64::min);
            let ms = median_ms(repeat, || {
                for i in &g.items {
                    std::hint::black_box(Obb::fit_with(std::hint::black_box(&i.points), m));
                }
            });
            Figures {
                method: m.name(),
                mean,
                worst,
                best,
                worst_item: g.items.get(k).map(|i| i.name.clone()).unwrap_or_default(),
                ms_per_100k: per_100k(ms),
            }
        })
        .collect();
    (figures, per_100k(ref_ms))
}

pub fn run(args: &Args) -> Result<()> {
    let dir = args.models.clone().unwrap_or_else(super::models_dir);
    let mut notes = Vec::new();
    let mut groups = models(&dir, &mut notes);
    groups.extend(generated(args.shapes));
    if let Some(only) = &args.only {
        groups.retain(|g| g.name.contains(only.as_str()));
    }
    groups.retain(|g| !g.items.is_empty());
    if groups.is_empty() {
        anyhow::bail!(
            "bench obb: nothing to measure (models folder {}, --only {}, --shapes {})",
            dir.display(),
            args.only.as_deref().unwrap_or("(all)"),
            args.shapes
        );
    }
    let mut rows = Vec::new();
    for g in &groups {
        let (figures, ref_ms) = measure_group(g, args.repeat);
        rows.push((g, figures, ref_ms));
    }
    // "all" pools every object: its mean weighs each object once, and its
    // time is total time over total vertices.
    let pooled = pool(&rows);
    let report = Report {
        notes,
        rows: rows
            .iter()
            .map(|(g, f, r)| Row {
                group: g.name.clone(),
                objects: g.items.len(),
                vertices: g.items.iter().map(|i| i.points.len()).sum(),
                figures: f.clone(),
                reference_ms_per_100k: *r,
            })
            .chain(std::iter::once(Row {
                group: "all".into(),
                ..pooled
            }))
            .collect(),
        directions: groups.iter().map(direction_counts).collect(),
    };
    BenchReport {
        json: report.json(),
        text: Text::default().block(&report.table()?),
        csv: None,
        plot: None,
    }
    .emit(args.json)
}

/// How the direction sources compare on a group: objects whose longest
/// box extent ties with the next within 1% (the tie rule picks the axis),
/// and objects whose longest-AABB-axis and diameter directions differ from
/// the longest OOBB axis by more than 1° (as lines, sign aside). A line
/// of the table and the JSON.
#[derive(Clone, Debug, Default, PartialEq, Eq, Serialize)]
pub struct DirectionCounts {
    pub group: String,
    pub objects: usize,
    pub ties: usize,
    pub aabb_differs: usize,
    pub diameter_differs: usize,
}

pub fn direction_counts(g: &Group) -> DirectionCounts {
    let apart = |a: DVec3, b: DVec3| a.dot(b).abs() < 1f64.to_radians().cos();
    let mut c = DirectionCounts {
        group: g.name.clone(),
        objects: g.items.len(),
        ..Default::default()
    };
    for i in &g.items {
        let obb = Obb::fit(&i.points);
        let d = obb.longest_axis();
        let aabb = longest_world_axis(Aabb::from_points(&i.points).size());
        let diameter = diameter(&i.points)
            .and_then(|(a, b)| (b - a).try_normalize())
            .unwrap_or(d);
        c.ties += usize::from(obb.half_extents.y >= obb.half_extents.x * (1.0 - EXTENT_TIE));
        c.aabb_differs += usize::from(apart(d, aabb));
        c.diameter_differs += usize::from(apart(d, diameter));
    }
    c
}

/// One group's line of the report; the names are the JSON's.
#[derive(Clone, Debug, Serialize)]
pub struct Row {
    pub group: String,
    pub objects: usize,
    pub vertices: usize,
    #[serde(rename = "methods")]
    pub figures: Vec<Figures>,
    pub reference_ms_per_100k: f64,
}

pub struct Report {
    pub notes: Vec<String>,
    pub rows: Vec<Row>,
    pub directions: Vec<DirectionCounts>,
}

/// What `--json` prints.
#[derive(Serialize)]
pub struct Json<'a> {
    pub notes: &'a [String],
    pub groups: &'a [Row],
    /// The default method's figures over all groups against [`GOAL`].
    pub goal: Option<Goal>,
    pub directions: &'a [DirectionCounts],
}

/// Each figure next to its goal.
#[derive(Serialize)]
pub struct Goal {
    pub method: &'static str,
    pub mean_ratio: [f64; 2],
    pub worst_ratio: [f64; 2],
    pub ms_per_100k_vertices: [f64; 2],
    pub met: bool,
}

/// Pools groups: means weighted by object count, worst over all, times
/// weighted by vertex count.
fn pool(rows: &[(&Group, Vec<Figures>, f64)]) -> Row {
    let objects: usize = rows.iter().map(|r| r.0.items.len()).sum();
    let vertices: usize = rows
        .iter()
        .map(|r| r.0.items.iter().map(|i| i.points.len()).sum::<usize>())
        .sum();
    let weight = |g: &Group| g.items.iter().map(|i| i.points.len()).sum::<usize>() as f64 / vertices.max(1) as f64;
    let figures = (0..METHODS.len())
        .map(|m| {
            let mut f = Figures {
                method: METHODS[m].name(),
                mean: 0.0,
                worst: f64::NEG_INFINITY,
                best: f64::INFINITY,
                worst_item: String::new(),
                ms_per_100k: 0.0,
            };
            for (g, fs, _) in rows {
                f.mean += fs[m].mean * g.items.len() as f64 / objects.max(1) as f64;
                f.ms_per_100k += fs[m].ms_per_100k * weight(g);
                f.best = f.best.min(fs[m].best);
                if fs[m].worst > f.worst {
                    f.worst = fs[m].worst;
                    f.worst_item = format!("{}: {}", g.name, fs[m].worst_item);
                }
            }
            f
        })
        .collect();
    Row {
        group: String::new(),
        objects,
        vertices,
        figures,
        reference_ms_per_100k: rows.iter().map(|(g, _, r)| r * weight(g)).sum(),
    }
}

impl Report {
    pub fn table(&self) -> Result<String> {
        let mut s = String::new();
        for n in &self.notes {
            s += &format!("note: {n}\n");
        }
        s += "box volume / exact minimum volume (area for flat objects), and ms per 100,000 vertices on one thread\n\n";
        s += &format!(
            "{:<22} {:>7} {:>9}  {:<13} {:>7} {:>7} {:>7} {:>9}\n",
            "group", "objects", "vertices", "method", "mean", "worst", "best", "ms/100k"
        );
        for r in &self.rows {
            for (k, f) in r.figures.iter().enumerate() {
                let (g, o, v) = if k == 0 {
                    (r.group.clone(), r.objects.to_string(), r.vertices.to_string())
                } else {
                    Default::default()
                };
                s += &format!(
                    "{:<22} {:>7} {:>9}  {:<13} {:>7.4} {:>7.4} {:>7.4} {:>9.2}\n",
                    g, o, v, f.method, f.mean, f.worst, f.best, f.ms_per_100k
                );
            }
            s += &format!(
                "{:<22} {:>7} {:>9}  {:<13} {:>7} {:>7} {:>7} {:>9.0}\n",
                "", "", "", "exact", "1", "1", "1", r.reference_ms_per_100k
            );
        }
        if let Some(all) = self.rows.last() {
            s += "\nworst objects (all groups):\n";
            for f in &all.figures {
                s += &format!("  {:<13} {:.4}  {}\n", f.method, f.worst, f.worst_item);
            }
            let best = all.figures.iter().map(|f| f.best).fold(f64::INFINITY, f64::min);
            s += &format!("  smallest ratio of any method: {best:.9} (below 1: a box smaller than the exact one)\n");
            let time = |m: ObbMethod| all.figures.iter().find(|f| f.method == m.name());
            if let Some(f) = time(ObbMethod::Search) {
                s += &format!("\n{}\n", goal_line(f));
                if let Some(u) = time(ObbMethod::Unpolished).filter(|u| u.ms_per_100k > 0.0) {
                    s += &format!(
                        "time of search / unpolished in this run: {:.2}\n",
                        f.ms_per_100k / u.ms_per_100k
                    );
                }
            }
        }
        s += "\ndirection sources: objects whose longest box extent ties within 1%, and whose\n";
        s += "aabb / diameter direction is more than 1 degree off the oobb one\n\n";
        s += &report::table(&self.directions)?;
        Ok(s)
    }

    pub fn json(&self) -> Json<'_> {
        let goal = self
            .rows
            .last()
            .and_then(|all| all.figures.iter().find(|f| f.method == ObbMethod::Search.name()))
            .map(|f| Goal {
                method: f.method,
                mean_ratio: [f.mean, GOAL.0],
                worst_ratio: [f.worst, GOAL.1],
                ms_per_100k_vertices: [f.ms_per_100k, GOAL.2],
                met: meets_goal(f),
            });
        Json {
            notes: &self.notes,
            groups: &self.rows,
            goal,
            directions: &self.directions,
        }
    }
}

pub fn meets_goal(f: &Figures) -> bool {
    f.mean <= GOAL.0 && f.worst <= GOAL.1 && f.ms_per_100k <= GOAL.2
}

fn goal_line(f: &Figures) -> String {
    format!(
        "goal for {}: mean {:.4} (<= {}), worst {:.4} (<= {}), {:.2} ms per 100k vertices (<= {}): {}",
        f.method,
        f.mean,
        GOAL.0,
        f.worst,
        GOAL.1,
        f.ms_per_100k,
        GOAL.2,
        if meets_goal(f) { "met" } else { "missed" }
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ratios_compare_volume_or_area_for_flat() {
        let b = |h: DVec3| Obb {
            centre: DVec3::ZERO,
            axes: [DVec3::X, DVec3::Y, DVec3::Z],
            half_extents: h,
        };
        assert_eq!(ratio(&b(DVec3::new(2.0, 1.0, 1.0)), &b(DVec3::ONE)), 2.0);
        let flat = b(DVec3::new(1.0, 1.0, 0.0));
        assert_eq!(ratio(&b(DVec3::new(1.0, 1.0, 0.0)), &flat), 1.0);
        assert!(ratio(&b(DVec3::new(2.0, 1.0, 0.0)), &flat) > 1.4);
        assert_eq!(ratio(&b(DVec3::ZERO), &b(DVec3::ZERO)), 1.0);
    }

    #[test]
    fn summaries_name_the_worst() {
        assert_eq!(summarise(&[1.0, 1.5, 1.2]), (3.7 / 3.0, 1.5, 1));
        assert!(summarise(&[]).0.is_nan());
    }

    #[test]
    fn direction_counts_see_ties_and_differences() {
        // A square plate lying diagonally in the XY plane: its two long
        // extents tie, the world axes are 45° off, and so is the diagonal.
        let rot = DQuat::from_rotation_z(std::f64::consts::FRAC_PI_4);
        let plate = shapes::cuboid(DVec3::new(2.0, 2.0, 0.1));
        let g = Group {
            name: "t".into(),
            items: vec![Item {
                name: "plate".into(),
                points: plate.positions.iter().map(|&p| rot * p).collect(),
            }],
        };
        let c = direction_counts(&g);
        assert_eq!((c.objects, c.ties, c.aabb_differs), (1, 1, 1));
    }

    #[test]
    fn generated_parts_are_fixed() {
        let (a, b) = (generated(2), generated(2));
        assert_eq!(a.len(), KINDS.len());
        for (x, y) in a.iter().zip(&b) {
            assert_eq!(x.items.len(), 2);
            for (i, j) in x.items.iter().zip(&y.items) {
                assert_eq!(i.points, j.points);
                assert!(!i.points.is_empty());
            }
        }
    }
}
