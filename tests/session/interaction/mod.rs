//! Scripted interaction sessions on lavapipe with the validation layer on:
//! selection by double click, click, box, circle and lasso; anchor, scale,
//! direction and projector drags checked against the geometry they should
//! produce; gradient edits that upload at most one transfer layer; undo,
//! redo and the saved style's round trip; and the images.

use glam::{DVec2, DVec3};
use projtex::app::RenderJob;
use projtex::interact::camera_control::pixel_ray;
use projtex::interact::events::{Button, Event, Key, Modifiers, Step};
use projtex::interact::manipulation::{direction_axis, drag_angle, rotate, scale_factor};
use projtex::interact::selection::inside_even_odd;
use projtex::interact::{Mode, Session};
use projtex::look::ObjectStyle;
use projtex::render::FrameRequest;
use projtex::scene::default_scene::default_scene;
use projtex::scene::Scene;
use projtex::script::Script;
use projtex::style::format::Patch;
use projtex::style::Style;
use projtex::transfer::{Interpolation, TransferFn};
use serde_json::{json, Value};
use std::path::Path;

use crate::common;

const EXTENT: [u32; 2] = [320, 240];

fn open(scene: Scene, style: Style, extent: [u32; 2]) -> Session {
    let job = RenderJob {
        validate: true,
        ..RenderJob::new(extent)
    };
    Session::new(scene, style, &job).unwrap()
}

/// Ends a session and fails on any validation message (leaks included).
fn close(s: Session) {
    let log = s.validation().unwrap().clone();
    drop(s);
    common::assert_log_clean(&log);
}

fn ids(s: &mut Session) -> Vec<u32> {
    let out = s
        .render(FrameRequest {
            gbuffer: true,
            ..FrameRequest::default()
        })
        .unwrap();
    out.gbuffer.unwrap().ids
}

/// Objects by on-screen size, largest first.
fn largest(ids: &[u32], n: usize) -> Vec<u32> {
    let mut count = std::collections::HashMap::new();
    for &i in ids.iter().filter(|&&i| i != 0) {
        *count.entry(i).or_insert(0usize) += 1;
    }
    let mut v: Vec<(u32, usize)> = count.into_iter().collect();
    v.sort_by_key(|&(id, c)| (std::cmp::Reverse(c), id));
    v.into_iter().take(n).map(|(id, _)| id).collect()
}

/// A pixel of `id` whose whole (2r+1)² neighbourhood is `id`, nearest the
/// centroid of such pixels.
fn interior(ids: &[u32], size: [u32; 2], id: u32, r: i64) -> DVec2 {
    let (w, h) = (size[0] as i64, size[1] as i64);
    let at = |x: i64, y: i64| x >= 0 && y >= 0 && x < w && y < h && ids[(y * w + x) as usize] == id;
    let pts: Vec<DVec2> = (0..h)
        .flat_map(|y| (0..w).map(move |x| (x, y)))
        .filter(|&(x, y)| (-r..=r).all(|dy| (-r..=r).all(|dx| at(x + dx, y + dy))))
        .map(|(x, y)| DVec2::new(x as f64, y as f64))
        .collect();
    assert!(!pts.is_empty(), "object {id} has no interior pixel");
    let c = pts.iter().copied().sum::<DVec2>() / pts.len() as f64;
    pts.into_iter()
        .min_by(|a, b| (*a - c).length().total_cmp(&(*b - c).length()))
        .unwrap()
}

fn empty_pixel(ids: &[u32], size: [u32; 2]) -> DVec2 {
    let k = ids.iter().position(|&i| i == 0).expect("some empty canvas");
    DVec2::new((k as u32 % size[0]) as f64, (k as u32 / size[0]) as f64)
}

const NONE: Modifiers = Modifiers {
    shift: false,
    ctrl: false,
    alt: false,
};

/// Replays events written as a script, through the script parser and
/// runner that `projtex render --script` uses.
fn replay(s: &mut Session, events: Vec<Value>) {
    replay_in(s, events, Path::new("."));
}

/// Like [`replay`], for a script in `base` (transfer images are read
/// relative to it, and only inside it).
fn replay_in(s: &mut Session, events: Vec<Value>, base: &Path) {
    let script = Script::from_value(&json!({ "events": events }), "test script", base).unwrap();
    projtex::script::run(s, &script, Path::new("unused.png")).unwrap();
}

fn xy(p: DVec2) -> Value {
    json!([p.x, p.y])
}

fn double_click(s: &mut Session, p: DVec2) {
    replay(s, vec![json!({"type": "double_click", "x": p.x, "y": p.y})]);
}

fn click(s: &mut Session, p: DVec2) {
    replay(s, vec![json!({"type": "click", "x": p.x, "y": p.y})]);
}

/// Press at the first point, move through the rest, release at the last.
fn drag_path(s: &mut Session, path: &[DVec2], modifiers: &[&str]) {
    let path: Vec<Value> = path.iter().map(|&p| xy(p)).collect();
    replay(s, vec![json!({"type": "drag", "path": path, "modifiers": modifiers})]);
}

fn drag(s: &mut Session, from: DVec2, to: DVec2) {
    replay(
        s,
        vec![json!({"type": "drag", "from": xy(from), "to": xy(to), "steps": 8})],
    );
}

fn key(s: &mut Session, c: char) {
    replay(s, vec![json!({"type": "key", "key": c.to_string()})]);
}

fn step(s: &mut Session, st: Step) {
    s.handle(&Event::Step(st)).unwrap();
}

fn select(s: &mut Session, ids: &[u32]) {
    replay(s, vec![json!({"type": "select", "ids": ids})]);
}

/// A `set` step with the patch written as JSON.
fn set(s: &mut Session, patch: ObjectStyle) {
    let mut v = serde_json::to_value(Patch::from(&patch)).unwrap();
    v.as_object_mut().unwrap().insert("type".into(), "set".into());
    // A script names its transfer images relative to its own folder.
    match &patch.transfer {
        Some(TransferFn::Image { path, .. }) => {
            v["transfer"]["image"] = json!(path.file_name().unwrap().to_str().unwrap());
            replay_in(s, vec![v], path.parent().unwrap());
        }
        _ => replay(s, vec![v]),
    }
}

fn screenshot(s: &mut Session) -> image::RgbaImage {
    s.screenshot().unwrap()
}

/// Pixels that differ between two images must all show one of `ids`;
/// returns how many differ.
fn changed_only_on(a: &image::RgbaImage, b: &image::RgbaImage, ids: &[u32], on: &[u32]) -> usize {
    let mut changed = 0;
    for (k, (pa, pb)) in a.pixels().zip(b.pixels()).enumerate() {
        if pa != pb {
            assert!(on.contains(&ids[k]), "pixel {k} of object {} changed", ids[k]);
            changed += 1;
        }
    }
    changed
}

/// Projected OOBB centres, computed here from the view-projection matrix.
fn centres(s: &Session) -> Vec<(u32, DVec2)> {
    let [w, h] = s.extent();
    let vp = s.camera().view_projection(DVec3::ZERO, w as f64 / h as f64);
    s.scene()
        .objects
        .iter()
        .zip(&s.resolved().features)
        .filter(|(_, f)| f.visible)
        .filter_map(|(o, _)| {
            let c = vp * o.obb.centre.extend(1.0);
            (c.w > 0.0).then(|| {
                (
                    o.id,
                    DVec2::new(
                        (c.x / c.w + 1.0) * 0.5 * w as f64 - 0.5,
                        (c.y / c.w + 1.0) * 0.5 * h as f64 - 0.5,
                    ),
                )
            })
        })
        .collect()
}

fn sorted(mut v: Vec<u32>) -> Vec<u32> {
    v.sort_unstable();
    v
}

fn selected(s: &Session) -> Vec<u32> {
    sorted(s.selection().ids().to_vec())
}

/// Where the ray through a pixel meets the reference plane of object `k`
/// (the OOBB axis most along the view, through the anchor).
fn plane_hit(s: &Session, k: usize, pos: DVec2) -> DVec3 {
    let obb = &s.scene().objects[k].obb;
    let a = s.resolved().features[k].projector.anchor;
    let view = s.camera().view_dir_at(a);
    let n = *obb
        .axes
        .iter()
        .max_by(|x, y| x.dot(view).abs().total_cmp(&y.dot(view).abs()))
        .unwrap();
    let ray = pixel_ray(s.camera(), s.extent(), pos);
    let t = (a - ray.origin).dot(n) / ray.dir.dot(n);
    ray.at(t)
}

fn close_to(a: DVec3, b: DVec3, tol: f64) -> bool {
    (a - b).length() <= tol * a.length().max(b.length()).max(1.0)
}

fn world_length(s: &Session, k: usize) -> f64 {
    let p = &s.resolved().features[k].projector;
    p.scale * p.extent
}

/// The G-buffer of the current state against the f64 reference.
fn assert_matches_reference(s: &mut Session) {
    let out = s
        .render(FrameRequest {
            gbuffer: true,
            ..FrameRequest::default()
        })
        .unwrap();
    let frame = projtex::accuracy::ReferenceFrame {
        scene: s.scene(),
        resolved: s.resolved(),
        camera: s.camera(),
        origin: s.renderer().origin(),
        gbuffer: out.gbuffer.as_ref().unwrap(),
    };
    let c = projtex::accuracy::compare_gbuffer(&frame, 1e-5);
    assert_eq!(c.misplaced_ids, 0);
    assert!(c.compared > 1000, "{} pixels compared", c.compared);
    assert!(c.max_error <= 1.0 / 255.0, "max error {}/255", c.max_error * 255.0);
    assert!(c.max_stiff_excess == 0.0, "stiff excess {}", c.max_stiff_excess);
}

mod drags;
mod edits;
mod selection;
