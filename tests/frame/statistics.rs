//! `--stats`: one pipeline-statistics query per pass. Compute invocations
//! match each method's dispatch shapes; the G-buffer's counts agree with
//! the draws (built-in scene and the engine, both object feeds); without
//! the flag there is no pool, no feature and no extra read-back.

use std::collections::HashSet;
use std::path::PathBuf;

use projtex::app::{self, RenderJob, RenderReport};
use projtex::gpu::statistics::PipelineStatistics;
use projtex::gpu::{Device, Instance, Profiling};
use projtex::render::frame_statistics::covered_pixels;
use projtex::render::settings::{EnhanceMethod, ObjectFeed, Tile};
use projtex::render::{RenderSettings, Renderer};
use projtex::scene::default_scene::default_scene;
use projtex::scene::Scene;
use projtex::style::Style;

use crate::common::{assert_log_clean, assert_validation_clean, models_dir};

/// Odd sizes, so that every dispatch rounds its last workgroups up.
const EXTENT: [u32; 2] = [161, 97];

fn job(scene: Option<PathBuf>, feed: ObjectFeed, method: EnhanceMethod) -> RenderJob {
    let mut job = RenderJob::new(EXTENT);
    job.scene = scene;
    job.validate = true;
    job.read_gbuffer = true;
    job.settings.statistics = true;
    job.settings.objects = feed;
    job.settings.enhance = method;
    job
}

fn counted(r: &RenderReport, pass: &str) -> PipelineStatistics {
    let p = r.passes.iter().find(|p| p.name == pass);
    p.and_then(|p| p.statistics)
        .unwrap_or_else(|| panic!("no statistics for pass {pass}"))
}

/// Workgroups × local size.
fn invocations(groups: [u32; 2], local: [u32; 2]) -> u64 {
    groups.iter().zip(local).map(|(&g, l)| (g * l) as u64).product()
}

/// Compute invocations per pass of `method` with the default look (edges
/// and unsharp masking, σ = 3) at one sample per pixel, from the shaders'
/// `local_size` and the dispatches in src/render.
fn expected_compute(method: EnhanceMethod, [w, h]: [u32; 2]) -> Vec<(&'static str, u64)> {
    // display.comp, enhance.comp and enhance_blur.comp: 16×16, one per pixel.
    let per_pixel = invocations([w.div_ceil(16), h.div_ceil(16)], [16, 16]);
    // enhance_rows/columns.comp: 8×8 invocations, each a run of 64 pixels
    // (rows), or of 64 rows of a pair of columns (the composite).
    let (run, group) = (64, 8);
    match method {
        EnhanceMethod::Separate => vec![("enhance", 3 * per_pixel), ("display", per_pixel)],
        EnhanceMethod::Runs => {
            let rows = invocations([w.div_ceil(run * group), h.div_ceil(group)], [group, group]);
            let columns = invocations([w.div_ceil(2 * group), h.div_ceil(run * group)], [group, group]);
            vec![("enhance", rows + columns)]
        }
        EnhanceMethod::SharedTile(t) => {
            let [tx, ty] = t.size();
            vec![("enhance", invocations([w.div_ceil(tx), h.div_ceil(ty)], [tx, ty]))]
        }
    }
}

#[test]
fn compute_invocations_are_the_dispatch_sizes() {
    for method in [
        EnhanceMethod::Separate,
        EnhanceMethod::Runs,
        EnhanceMethod::SharedTile(Tile::T16x16),
        EnhanceMethod::SharedTile(Tile::T32x8),
    ] {
        let r = app::render(&job(None, ObjectFeed::Push, method)).unwrap();
        assert_validation_clean(&r);
        let expected = expected_compute(method, EXTENT);
        let names: Vec<&str> = r.passes.iter().map(|p| p.name).collect();
        let mut want: Vec<&str> = vec!["gbuffer"];
        want.extend(expected.iter().map(|e| e.0));
        assert_eq!(names, want, "{method:?}");
        assert_eq!(counted(&r, "gbuffer").compute_invocations, 0);
        for (pass, n) in expected {
            let c = counted(&r, pass);
            assert_eq!(c.compute_invocations, n, "{method:?}, pass {pass}");
            assert_eq!((c.vertex_invocations, c.fragment_invocations), (0, 0), "{pass}");
        }
        let s = r.statistics.as_ref().unwrap();
        let pixels = (EXTENT[0] * EXTENT[1]) as f64;
        let enhance = counted(&r, "enhance").compute_invocations as f64;
        assert_eq!(s.enhance_invocations_per_pixel, Some(enhance / pixels));
    }
}

/// Draws of every visible object: (indices, distinct vertices per draw
/// summed, triangles). Every object of these scenes is visible.
fn drawn(scene: &Scene) -> (u64, u64, u64) {
    let (mut indices, mut distinct) = (0, 0);
    for d in scene.objects.iter().flat_map(|o| &o.draws) {
        let range = &scene.indices[d.first_index as usize..][..d.index_count as usize];
        indices += d.index_count as u64;
        distinct += range.iter().collect::<HashSet<_>>().len() as u64;
    }
    (indices, distinct, indices / 3)
}

/// The G-buffer's counts against the scene's draws, and the JSON.
fn check_gbuffer(scene: Option<PathBuf>, feed: ObjectFeed) {
    let r = app::render(&job(scene, feed, EnhanceMethod::Runs)).unwrap();
    assert_validation_clean(&r);
    let (indices, distinct, triangles) = drawn(&r.scene);
    let g = counted(&r, "gbuffer");
    let what = format!("{} via {feed:?}: {g:?}", r.scene.name);
    assert_eq!(g.input_primitives, triangles, "{what}");
    assert_eq!(g.input_vertices, indices, "{what}");
    assert!(
        distinct <= g.vertex_invocations && g.vertex_invocations <= indices,
        "{what}: {distinct} distinct vertices, {indices} indices"
    );
    assert!(g.clipping_invocations <= triangles, "{what}");
    let covered = covered_pixels(&r.gbuffer.as_ref().unwrap().ids);
    assert!(covered > 0, "{what}: nothing drawn");
    assert!(g.fragment_invocations >= covered, "{what}: {covered} covered pixels");
    let s = r.statistics.as_ref().unwrap();
    assert_eq!(s.covered_pixels, Some(covered));
    assert!(s.overdraw.unwrap() >= 1.0, "{what}");

    let json = r.to_json(std::path::Path::new("x.png"));
    assert_eq!(
        json["passes"][0]["statistics"]["fragment_invocations"],
        g.fragment_invocations
    );
    assert_eq!(json["statistics"]["covered_pixels"], covered);
    assert!(json["statistics"]["overdraw"].as_f64().unwrap() >= 1.0);
}

#[test]
fn gbuffer_counts_follow_the_draws_of_the_built_in_scene() {
    for feed in [ObjectFeed::Push, ObjectFeed::Indirect] {
        check_gbuffer(None, feed);
    }
}

#[test]
fn gbuffer_counts_follow_the_draws_of_the_engine() {
    let Some(dir) = models_dir() else { return };
    for feed in [ObjectFeed::Push, ObjectFeed::Indirect] {
        check_gbuffer(Some(dir.join("2CylinderEngine/2CylinderEngine.gltf")), feed);
    }
}

/// Multisampled G-buffers have statistics but no overdraw, and say why.
#[test]
fn multisampled_frames_say_why_overdraw_is_missing() {
    let mut j = job(None, ObjectFeed::Push, EnhanceMethod::Runs);
    j.read_gbuffer = false;
    j.samples = Some(4);
    let r = app::render(&j).unwrap();
    assert_validation_clean(&r);
    let s = r.statistics.as_ref().unwrap();
    assert_eq!((s.covered_pixels, s.overdraw), (None, None));
    assert!(s.overdraw_note.unwrap().contains("multisampled"));
    assert!(counted(&r, "gbuffer").fragment_invocations > 0);
    assert!(r.gbuffer.is_none());
}

fn settings(statistics: bool) -> RenderSettings {
    RenderSettings {
        statistics,
        ..RenderSettings::new(EXTENT)
    }
}

/// Without `--stats`: no statistics in the report or its JSON, no
/// G-buffer read back, no pool, and a device without the feature refuses
/// a renderer that asks for one. With it, the pool is the one object more.
#[test]
fn without_stats_nothing_is_counted_or_created() {
    let mut j = job(None, ObjectFeed::Push, EnhanceMethod::Runs);
    j.settings.statistics = false;
    j.read_gbuffer = false;
    let r = app::render(&j).unwrap();
    assert_validation_clean(&r);
    assert!(r.statistics.is_none() && r.gbuffer.is_none());
    assert!(r.passes.iter().all(|p| p.statistics.is_none()));
    let json = r.to_json(std::path::Path::new("x.png"));
    assert!(json.get("statistics").is_none());
    assert!(json["passes"]
        .as_array()
        .unwrap()
        .iter()
        .all(|p| p.get("statistics").is_none()));

    let scene = default_scene();
    let style = Style::default();
    let resolved = style.resolve(&scene).unwrap();
    let plain = Device::new(Instance::new(true).unwrap(), None).unwrap();
    assert_eq!(plain.profiling, Profiling::default());
    let r = Renderer::new(&plain, &scene, &resolved, &style.look, settings(false)).unwrap();
    assert!(!r.has_statistics_pool());
    drop(r);
    assert!(Renderer::new(&plain, &scene, &resolved, &style.look, settings(true)).is_err());
    let log = plain.instance.log.clone();
    drop(plain);
    assert_log_clean(&log);

    let profiling = Profiling {
        statistics: true,
        ..Profiling::default()
    };
    let profiled = Device::profiled(Instance::new(true).unwrap(), None, profiling).unwrap();
    let live = |statistics| {
        let before = profiled.live_objects();
        let r = Renderer::new(&profiled, &scene, &resolved, &style.look, settings(statistics)).unwrap();
        assert_eq!(r.has_statistics_pool(), statistics);
        profiled.live_objects() - before
    };
    assert_eq!(live(true), live(false) + 1);
    let log = profiled.instance.log.clone();
    drop(profiled);
    assert_log_clean(&log);
}
