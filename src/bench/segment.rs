//! `projtex bench segment`: what `--segment` makes of the shared models and
//! how long it takes, and how many of 2CylinderEngine's parts come back
//! when the whole engine is merged into one mesh.
//!
//! Each model is segmented twice: as loaded (every object on its own) and
//! merged into one mesh (the case segmentation is for). Times are medians
//! of wall time on one thread: labelling triangles (welding, components or
//! regions), and everything including the new objects' arrays and boxes.

use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{Context, Result};
use glam::DVec3;
use serde::Serialize;

use crate::scene::segment::{object_triangles, segment_mesh, segment_scene, Mode};
use crate::scene::Scene;

use super::report::{BenchReport, Csv, Text};

#[derive(clap::Args, Debug, Clone)]
pub struct Args {
    /// Print one JSON object instead of the tables.
    #[arg(long)]
    pub json: bool,
    /// Also write the per-model table as CSV.
    #[arg(long, value_parser = crate::output::output_arg)]
    pub csv: Option<PathBuf>,
    /// The shared models folder (default: `$PROJTEX_MODELS`, else
    /// `../shared/models` beside the source tree).
    #[arg(long)]
    pub models: Option<PathBuf>,
    /// Timing repetitions (the median is reported).
    #[arg(long, default_value_t = 3)]
    pub repeat: u32,
}

pub const ENGINE: &str = "2CylinderEngine/2CylinderEngine.gltf";

/// Goals: labelling time per million triangles, and the share of the
/// engine's parts that `components` recovers from the merged mesh.
pub const GOAL_MS_PER_MILLION: f64 = 200.0;
pub const GOAL_RECOVERED: f64 = 0.9;

/// The angle the bench's region growing uses.
pub const BENCH_ANGLE: f64 = 30.0;

/// One model, as loaded or merged, under both modes.
#[derive(Clone, Debug, Serialize)]
pub struct Row {
    pub model: String,
    /// `objects` (as loaded) or `one mesh` (merged).
    pub input: &'static str,
    pub objects: usize,
    pub triangles: u64,
    pub components: usize,
    pub angle30: usize,
    /// Labelling, thread CPU time.
    pub components_ms: f64,
    pub angle30_ms: f64,
    pub components_ms_per_mtri: f64,
    pub angle30_ms_per_mtri: f64,
    /// Labelling, wall time (includes the machine's load).
    pub components_wall_ms: f64,
    pub angle30_wall_ms: f64,
    /// `segment_scene` with the new objects' arrays and boxes, components
    /// mode, thread CPU time.
    pub components_total_ms: f64,
    pub within_goal: bool,
}

/// How a merged model's original parts fare.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Recovery {
    pub model: String,
    pub mode: String,
    pub parts: usize,
    pub segments: u32,
    /// Parts that are exactly one segment (same triangle set).
    pub recovered: usize,
    /// Parts sharing a segment with another part.
    pub merged: usize,
    /// Parts spread over two or more segments (may also be merged).
    pub split: usize,
    pub recovered_share: f64,
}

#[derive(Serialize)]
struct Report {
    goal_ms_per_million_triangles: f64,
    goal_recovered_share: f64,
    weld_relative: f64,
    rows: Vec<Row>,
    recovery: Vec<Recovery>,
    notes: Vec<String>,
}

/// A scene's mesh as one list: world positions and triangles, with the
/// object each triangle came from (the merge the test and bench use).
pub struct MergedMesh {
    pub positions: Vec<DVec3>,
    pub triangles: Vec<[u32; 3]>,
    pub part_of: Vec<u32>,
    pub parts: usize,
}

pub fn merge_parts(scene: &Scene) -> MergedMesh {
    let positions = (0..scene.positions.len() as u32)
        .map(|v| scene.world_position(v))
        .collect();
    let mut triangles = Vec::with_capacity(scene.indices.len() / 3);
    let mut part_of = Vec::with_capacity(scene.indices.len() / 3);
    for (k, o) in scene.objects.iter().enumerate() {
        for d in &o.draws {
            let range = d.first_index as usize..(d.first_index + d.index_count) as usize;
            for t in scene.indices[range].chunks_exact(3) {
                triangles.push([t[0], t[1], t[2]]);
                part_of.push(k as u32);
            }
        }
    }
    MergedMesh {
        positions,
        triangles,
        part_of,
        parts: scene.objects.len(),
    }
}

/// Segments the merged mesh and compares segments with the parts.
pub fn recovery(model: &str, mesh: &MergedMesh, mode: Mode) -> Recovery {
    let labels = segment_mesh(&mesh.positions, &mesh.triangles, mode);
    let mut size = vec![0usize; labels.count as usize];
    for &l in &labels.of_triangle {
        size[l as usize] += 1;
    }
    // Per segment, the one part it holds, or MIXED.
    const MIXED: u32 = u32::MAX - 1;
    let mut owner = vec![u32::MAX; labels.count as usize];
    let mut part_size = vec![0usize; mesh.parts];
    let mut part_label = vec![u32::MAX; mesh.parts];
    let mut split = vec![false; mesh.parts];
    for (&l, &p) in labels.of_triangle.iter().zip(&mesh.part_of) {
        let o = &mut owner[l as usize];
        *o = if *o == u32::MAX || *o == p { p } else { MIXED };
        part_size[p as usize] += 1;
        match part_label[p as usize] {
            u32::MAX => part_label[p as usize] = l,
            x if x != l => split[p as usize] = true,
            _ => {}
        }
    }
    let mut merged = vec![false; mesh.parts];
    for (&l, &p) in labels.of_triangle.iter().zip(&mesh.part_of) {
        if owner[l as usize] == MIXED {
            merged[p as usize] = true;
        }
    }
    let recovered = (0..mesh.parts)
        .filter(|&p| !split[p] && !merged[p] && part_size[p] > 0 && size[part_label[p] as usize] == part_size[p])
        .count();
    Recovery {
        model: model.to_owned(),
        mode: mode.describe(),
        parts: mesh.parts,
        segments: labels.count,
        recovered,
        merged: merged.iter().filter(|&&m| m).count(),
        split: split.iter().filter(|&&s| s).count(),
        recovered_share: recovered as f64 / mesh.parts.max(1) as f64,
    }
}

/// CPU time of the calling thread in ms. The machine is shared: under
/// load, wall time measures the load as much as the work.
#[cfg(unix)]
fn thread_cpu_ms() -> Option<f64> {
    let mut ts = libc::timespec { tv_sec: 0, tv_nsec: 0 };
    // SAFETY: `ts` is a valid, writable timespec for the call's duration,
    // and the clock id is a constant of the C library.
    let rc = unsafe { libc::clock_gettime(libc::CLOCK_THREAD_CPUTIME_ID, &mut ts) };
    (rc == 0).then_some(ts.tv_sec as f64 * 1e3 + ts.tv_nsec as f64 * 1e-6)
}

#[cfg(not(unix))]
fn thread_cpu_ms() -> Option<f64> {
    None
}

/// Medians of wall and thread CPU time (wall where CPU time is not known).
fn median_ms(repeat: u32, mut f: impl FnMut()) -> (f64, f64) {
    let mut wall = Vec::new();
    let mut cpu = Vec::new();
    for _ in 0..repeat.max(1) {
        let (start, c0) = (Instant::now(), thread_cpu_ms());
        f();
        let w = start.elapsed().as_secs_f64() * 1e3;
        wall.push(w);
        cpu.push(match (c0, thread_cpu_ms()) {
            (Some(a), Some(b)) => b - a,
            _ => w,
        });
    }
    let median = |mut t: Vec<f64>| {
        t.sort_by(f64::total_cmp);
        t[t.len() / 2]
    };
    (median(wall), median(cpu))
}

/// Both modes on a scene's objects: segment counts and labelling times.
fn measure(model: &str, input: &'static str, scene: &Scene, repeat: u32) -> Row {
    let triangles = scene.stats.triangles.max(scene.indices.len() as u64 / 3);
    let per_m = |ms: f64| ms * 1e6 / triangles.max(1) as f64;
    let objects: Vec<(Vec<DVec3>, Vec<[u32; 3]>)> = scene
        .objects
        .iter()
        .filter_map(|o| object_triangles(scene, o))
        .collect();
    let mut counts = [0usize; 2];
    let mut ms = [(0f64, 0f64); 2];
    for (k, mode) in [Mode::Components, Mode::Angle(BENCH_ANGLE)].into_iter().enumerate() {
        ms[k] = median_ms(repeat, || {
            counts[k] = objects
                .iter()
                .map(|(p, t)| segment_mesh(p, t, mode).count as usize)
                .sum();
        });
    }
    let (_, total) = median_ms(repeat.min(2), || {
        std::hint::black_box(segment_scene(scene, Mode::Components));
    });
    Row {
        model: model.to_owned(),
        input,
        objects: scene.objects.len(),
        triangles,
        components: counts[0],
        angle30: counts[1],
        components_ms: ms[0].1,
        angle30_ms: ms[1].1,
        components_ms_per_mtri: per_m(ms[0].1),
        angle30_ms_per_mtri: per_m(ms[1].1),
        components_wall_ms: ms[0].0,
        angle30_wall_ms: ms[1].0,
        components_total_ms: total,
        within_goal: per_m(ms[0].1) <= GOAL_MS_PER_MILLION && per_m(ms[1].1) <= GOAL_MS_PER_MILLION,
    }
}

/// The engine's parts merged into one mesh, under both modes.
pub fn engine_recovery(dir: &Path) -> Result<Vec<Recovery>> {
    let path = dir.join(ENGINE);
    let scene = crate::app::load_scene(Some(&path)).with_context(|| format!("loading {}", path.display()))?;
    let mesh = merge_parts(&scene);
    Ok([Mode::Components, Mode::Angle(BENCH_ANGLE)]
        .into_iter()
        .map(|m| recovery("2CylinderEngine", &mesh, m))
        .collect())
}

pub fn run(args: &Args) -> Result<()> {
    let dir = args.models.clone().unwrap_or_else(super::models_dir);
    let mut notes = Vec::new();
    let mut rows = Vec::new();
    for rel in super::SHARED_MODELS {
        let path = dir.join(rel);
        let name = Path::new(rel)
            .parent()
            .and_then(|p| p.to_str())
            .unwrap_or(rel)
            .to_owned();
        match crate::app::load_scene(Some(&path)) {
            Ok(scene) => {
                rows.push(measure(&name, "objects", &scene, args.repeat));
                rows.push(measure(&name, "one mesh", &scene.merged(), args.repeat));
            }
            Err(e) => notes.push(format!("skipped: {e:#}")),
        }
    }
    if rows.is_empty() {
        anyhow::bail!("bench segment: no model loaded from {}", dir.display());
    }
    let recovery = match engine_recovery(&dir) {
        Ok(r) => r,
        Err(e) => {
            notes.push(format!("engine recovery skipped: {e:#}"));
            Vec::new()
        }
    };
    let text = Text::default()
        .grouped(&rows, |a, b| a.model == b.model)?
        .line(format!(
            "goal: at most {GOAL_MS_PER_MILLION} ms per million triangles (labelling, thread CPU time)\n"
        ))
        .table(&recovery)?
        .line(format!(
            "goal: components recovers at least {:.0}% of the parts",
            GOAL_RECOVERED * 100.0
        ));
    let text = notes.iter().fold(text, |t, n| t.line(format!("note: {n}")));
    BenchReport {
        csv: Csv::of(args.csv.as_deref(), &rows)?,
        json: Report {
            goal_ms_per_million_triangles: GOAL_MS_PER_MILLION,
            goal_recovered_share: GOAL_RECOVERED,
            weld_relative: crate::scene::segment::WELD_RELATIVE,
            rows,
            recovery,
            notes,
        },
        text,
        plot: None,
    }
    .emit(args.json)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::builder::SceneBuilder;
    use crate::scene::shapes::cuboid;
    use glam::DAffine3;

    #[test]
    fn recovery_counts_recovered_merged_and_split_parts() {
        let cube = cuboid(DVec3::ONE);
        let at = |x: f64| cube.transformed(&DAffine3::from_translation(DVec3::new(x, 0.0, 0.0)));
        let mut b = SceneBuilder::new("t");
        // Two parts alone, two touching (their faces coincide at x = 5.5).
        for (k, x) in [0.0, 3.0, 5.0, 6.0].into_iter().enumerate() {
            b.add_object(format!("p{k}"), None, vec![at(x).into_primitive()]);
        }
        // One part of two separate boxes.
        b.add_object("two", None, vec![at(9.0).merged(&at(12.0)).into_primitive()]);
        let mesh = merge_parts(&b.build());
        let r = recovery("t", &mesh, Mode::Components);
        assert_eq!((r.parts, r.recovered, r.merged, r.split), (5, 2, 2, 1));
        assert_eq!(r.segments, 5);
        assert_eq!(r.recovered_share, 0.4);
    }
}
