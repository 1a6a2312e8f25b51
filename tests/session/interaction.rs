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

#[test]
fn selection_by_double_click_click_box_circle_and_lasso() {
    let mut s = open(default_scene(), Style::default(), EXTENT);
    let g = ids(&mut s);
    let big = largest(&g, 2);
    let (a, b) = (big[0], big[1]);
    let (pa, pb) = (interior(&g, EXTENT, a, 3), interior(&g, EXTENT, b, 3));
    let plain = screenshot(&mut s);

    double_click(&mut s, pa);
    assert_eq!((selected(&s), s.selection().reference()), (vec![a], Some(a)));
    let one = screenshot(&mut s);
    assert!(changed_only_on(&plain, &one, &g, &[a]) > 50, "the highlight shows");

    double_click(&mut s, pb);
    assert_eq!((selected(&s), s.selection().reference()), (sorted(vec![a, b]), Some(b)));
    click(&mut s, pa);
    assert_eq!(s.selection().reference(), Some(a), "a single click picks the reference");
    let two = screenshot(&mut s);
    changed_only_on(&plain, &two, &g, &[a, b]);
    // The reference object is tinted more lightly than the others.
    let tint = |img: &image::RgbaImage, p: DVec2| {
        let (x, y) = (p.x as u32, p.y as u32);
        let (q, r) = (img.get_pixel(x, y).0, plain.get_pixel(x, y).0);
        (0..3).map(|c| (q[c] as i32 - r[c] as i32).abs()).sum::<i32>()
    };
    assert!(
        tint(&two, pa) < tint(&two, pb),
        "{} vs {}",
        tint(&two, pa),
        tint(&two, pb)
    );
    // A click on an unselected object or empty canvas changes nothing.
    let empty = empty_pixel(&g, EXTENT);
    click(&mut s, empty);
    assert_eq!(selected(&s), sorted(vec![a, b]));

    double_click(&mut s, pb);
    assert_eq!(
        (selected(&s), s.selection().reference()),
        (vec![a], Some(a)),
        "toggled off"
    );
    double_click(&mut s, empty);
    assert!(s.selection().is_empty(), "a double click on empty canvas clears");
    assert_eq!(screenshot(&mut s), plain);

    // Box from empty canvas: the objects whose projected centre is inside.
    let c = centres(&s);
    let (lo, hi) = (DVec2::new(40.0, 30.0), DVec2::new(200.0, 150.0));
    let in_box = |p: DVec2| p.cmpge(lo).all() && p.cmple(hi).all();
    let expect: Vec<u32> = c.iter().filter(|(_, p)| in_box(*p)).map(|(id, _)| *id).collect();
    assert!(expect.len() >= 3 && expect.len() < c.len(), "{expect:?}");
    drag(&mut s, lo, hi);
    assert_eq!(selected(&s), sorted(expect.clone()), "box");

    // Circle, added with Shift.
    key(&mut s, 'c');
    let (centre, radius) = (DVec2::new(250.0, 170.0), 40.0);
    let in_circle: Vec<u32> = c
        .iter()
        .filter(|(_, p)| (*p - centre).length() <= radius)
        .map(|(id, _)| *id)
        .collect();
    assert!(!in_circle.is_empty());
    let from = centre;
    // Start the stroke off every selected object, so it is not a drag.
    assert!(!s
        .selection()
        .contains(g[(from.y as u32 * EXTENT[0] + from.x as u32) as usize]));
    drag_path(
        &mut s,
        &[
            from,
            from + DVec2::new(radius * 0.5, 0.0),
            from + DVec2::new(radius, 0.0),
        ],
        &["shift"],
    );
    let both: std::collections::BTreeSet<u32> = expect.iter().chain(&in_circle).copied().collect();
    assert_eq!(selected(&s), both.into_iter().collect::<Vec<_>>(), "box and circle");

    // A self-crossing lasso (a pentagram): even-odd leaves its centre out.
    key(&mut s, 'l');
    let mid = DVec2::new(EXTENT[0] as f64 / 2.0, EXTENT[1] as f64 / 2.0);
    let star: Vec<DVec2> = (0..=5)
        .map(|k| {
            let t = -std::f64::consts::FRAC_PI_2 + k as f64 * 4.0 * std::f64::consts::PI / 5.0;
            mid + DVec2::new(t.cos(), t.sin()) * 110.0
        })
        .collect();
    let inside: Vec<u32> = c
        .iter()
        .filter(|(_, p)| inside_even_odd(&star, *p))
        .map(|(id, _)| *id)
        .collect();
    let hull_but_out = c
        .iter()
        .filter(|(_, p)| (*p - mid).length() < 30.0 && !inside_even_odd(&star, *p))
        .count();
    eprintln!(
        "lasso: {} objects inside, {} in the twice-enclosed centre left out",
        inside.len(),
        hull_but_out
    );
    assert!(!inside.is_empty() && hull_but_out > 0);
    // The star starts at its top tip; start the stroke on empty canvas or
    // an unselected object by clearing first.
    double_click(&mut s, empty);
    drag_path(&mut s, &star, &[]);
    assert_eq!(selected(&s), sorted(inside), "lasso");
    close(s);
}

/// An anchor drag from `from` to `to` on the reference object `k`: every
/// selected anchor moves by the offset between the two hits on its
/// reference plane, directions stay, world lengths s·L stay, and the
/// gradient value under the release is the one that was under the press.
fn check_anchor_drag(s: &mut Session, k: usize, all: &[usize], from: DVec2, to: DVec2) {
    let (hit0, hit1) = (plane_hit(s, k, from), plane_hit(s, k, to));
    let before: Vec<_> = all.iter().map(|&j| s.resolved().features[j].clone()).collect();
    drag(s, from, to);
    let offset = hit1 - hit0;
    assert!(offset.length() > 0.0);
    for (&j, f) in all.iter().zip(&before) {
        let n = &s.resolved().features[j].projector;
        assert!(close_to(n.anchor, f.projector.anchor + offset, 1e-9), "object {j}");
        assert_eq!(n.direction, f.projector.direction);
        let (l0, l1) = (f.projector.scale * f.projector.extent, world_length(s, j));
        assert!((l1 - l0).abs() < 1e-9 * l0, "object {j}: length {l0} became {l1}");
    }
    let f = &before[all.iter().position(|&j| j == k).unwrap()];
    let (p0, p1) = (
        f.projector.project(hit0).x,
        s.resolved().features[k].projector.project(hit1).x,
    );
    assert!((p0 - p1).abs() < 1e-9, "{p0} vs {p1}");
}

/// A scale drag: s changes by the ratio of on-screen distances from the
/// reference anchor; every selected object gets the same s; anchors and
/// directions stay.
fn check_scale_drag(s: &mut Session, k: usize, all: &[usize], from: DVec2, ratio: f64) {
    key(s, 's');
    let anchor_px = s.project(s.resolved().features[k].projector.anchor).unwrap();
    let to = anchor_px + (from - anchor_px) * ratio + DVec2::new(0.0, 1.0);
    let before: Vec<_> = all.iter().map(|&j| s.resolved().features[j].clone()).collect();
    let s0 = s.resolved().features[k].projector.scale;
    drag(s, from, to);
    let want = s0 * scale_factor(anchor_px, from, to);
    assert!((want / s0 - 1.0).abs() > 0.1, "the drag changes s");
    for (&j, f) in all.iter().zip(&before) {
        let n = &s.resolved().features[j].projector;
        assert!(
            (n.scale - want).abs() < 1e-12 * want,
            "object {j}: s = {} instead of {want}",
            n.scale
        );
        assert_eq!((n.anchor, n.direction), (f.projector.anchor, f.projector.direction));
    }
    key(s, 'a');
}

/// A direction drag `pixels` along the reference gradient's on-screen
/// direction: each d turns by the same angle about its own l, which is
/// perpendicular to d and to the view direction; anchors and world lengths
/// stay.
fn check_direction_drag(s: &mut Session, k: usize, all: &[usize], from: DVec2, pixels: f64) {
    key(s, 'd');
    let before: Vec<_> = all.iter().map(|&j| s.resolved().features[j].clone()).collect();
    let pr = s.resolved().features[k].projector;
    let along = (s
        .project(pr.anchor + pr.direction * pr.extent * pr.scale * 0.25)
        .unwrap()
        - s.project(pr.anchor).unwrap())
    .normalize();
    let to = from + along * pixels;
    drag(s, from, to);
    let angle = drag_angle(from, to, along, s.extent()[1]);
    assert!(angle.abs() > 0.2, "{angle}");
    let (right, _) = projtex::interact::camera_control::screen_axes(s.camera());
    for (&j, f) in all.iter().zip(&before) {
        let (d0, d1) = (f.projector.direction, s.resolved().features[j].projector.direction);
        let view = s.camera().view_dir_at(f.projector.anchor);
        let l = direction_axis(d0, view, right);
        assert!(l.dot(d0).abs() < 1e-12 && l.dot(view).abs() < 1e-12);
        let turned = d0.dot(d1).clamp(-1.0, 1.0).acos();
        assert!(
            (turned - angle.abs()).abs() < 1e-9,
            "object {j} turned {turned} instead of {angle}"
        );
        assert!((d1 - rotate(d0, l, angle)).length() < 1e-9);
        let l0 = f.projector.scale * f.projector.extent;
        assert!((world_length(s, j) - l0).abs() < 1e-9 * l0);
        assert_eq!(s.resolved().features[j].projector.anchor, f.projector.anchor);
    }
    key(s, 'a');
}

/// A projector line from `from` to `to`: for every selected object p = 0
/// projects back to `from` and p = 1 to `to`. Returns the largest error in
/// pixels.
fn check_projector_line(s: &mut Session, all: &[usize], from: DVec2, to: DVec2) -> f64 {
    key(s, 'p');
    drag(s, from, to);
    let mut worst: f64 = 0.0;
    for &j in all {
        let pr = s.resolved().features[j].projector;
        let half = pr.direction * (pr.scale * pr.extent * 0.5);
        let (q0, q1) = (pr.anchor - half, pr.anchor + half);
        assert!(pr.project(q0).x.abs() < 1e-12 && (pr.project(q1).x - 1.0).abs() < 1e-12);
        let (e0, e1) = (
            (s.project(q0).unwrap() - from).length(),
            (s.project(q1).unwrap() - to).length(),
        );
        worst = worst.max(e0).max(e1);
    }
    assert!(worst < 1.0, "{worst} pixels");
    key(s, 'a');
    worst
}

#[test]
fn drags_move_scale_turn_and_draw_projectors_for_every_selected_object() {
    drags_in(open(default_scene(), Style::default(), EXTENT), false);
}

/// The same gestures in an orthographic view (`o`), where rays are
/// parallel: picking, plane hits and the direction axis use the view
/// direction, not the eye.
#[test]
fn drags_and_picking_work_in_an_orthographic_view() {
    let mut s = open(default_scene(), Style::default(), EXTENT);
    let before = s.camera().frame_height();
    key(&mut s, 'o');
    assert!(s.camera().is_orthographic());
    assert!(
        (s.camera().frame_height() / before - 1.0).abs() < 1e-12,
        "the switch keeps the framing"
    );
    assert_matches_reference(&mut s);
    drags_in(s, true);
}

fn drags_in(mut s: Session, ortho: bool) {
    assert_eq!(s.camera().is_orthographic(), ortho);
    let g = ids(&mut s);
    let big = largest(&g, 2);
    let (a, b) = (big[0], big[1]);
    let (ka, kb) = (a as usize - 1, b as usize - 1);
    let pa = interior(&g, EXTENT, a, 3);
    double_click(&mut s, interior(&g, EXTENT, b, 3));
    double_click(&mut s, pa);
    assert_eq!(s.selection().reference(), Some(a));
    let start = s.feature_sets();
    let uploads = s.stats();
    let before = screenshot(&mut s);

    check_anchor_drag(&mut s, ka, &[ka, kb], pa, pa + DVec2::new(30.0, -12.0));
    let after = screenshot(&mut s);
    assert!(changed_only_on(&before, &after, &g, &[a, b]) > 20);
    assert_matches_reference(&mut s);
    check_scale_drag(&mut s, ka, &[ka, kb], pa, 1.8);
    check_direction_drag(&mut s, ka, &[ka, kb], pa, 40.0);
    let worst = check_projector_line(&mut s, &[ka, kb], pa, pa + DVec2::new(-70.0, 35.0));
    eprintln!("projector line: p = 0 and p = 1 project within {worst:.2e} pixels of the line's ends");
    assert_matches_reference(&mut s);

    // A click on the reference object in anchor mode centres its anchor
    // under the cursor; the other anchor follows by the same offset.
    let at = pa + DVec2::new(-3.0, 2.0);
    let (fa, fb) = (s.resolved().features[ka].clone(), s.resolved().features[kb].clone());
    let target = plane_hit(&s, ka, at);
    click(&mut s, at);
    let na = s.resolved().features[ka].projector.anchor;
    assert!(close_to(na, target, 1e-9), "{na:?} vs {target:?}");
    let nb = s.resolved().features[kb].projector.anchor;
    assert!(close_to(nb, fb.projector.anchor + (target - fa.projector.anchor), 1e-9));

    // Nothing but push constants changed on the GPU.
    assert_eq!(s.stats().geometry_bytes, uploads.geometry_bytes);
    assert_eq!(s.stats().transfer_bytes, uploads.transfer_bytes);
    assert_eq!(s.stats().renderers_built, 1);

    // Five undo steps back to the start, five redo steps to the end.
    let end = s.feature_sets();
    assert_eq!(
        s.history().labels(),
        ["anchor", "scale", "direction", "projector", "centre anchor"]
    );
    for _ in 0..5 {
        s.handle(&Event::Key {
            key: Key::Char('z'),
            modifiers: Modifiers { ctrl: true, ..NONE },
        })
        .unwrap();
    }
    assert_eq!(s.feature_sets(), start);
    assert_eq!(screenshot(&mut s), before);
    for _ in 0..5 {
        step(&mut s, Step::Redo);
    }
    assert_eq!(s.feature_sets(), end);
    close(s);
}

#[test]
fn gradient_edits_touch_only_the_selection_and_upload_at_most_one_layer() {
    let mut s = open(default_scene(), Style::default(), EXTENT);
    let g = ids(&mut s);
    let big = largest(&g, 4);
    select(&mut s, &big[..3]);
    let edited: Vec<usize> = big[..3].iter().map(|&i| i as usize - 1).collect();
    let layer = 128 * 4;
    let base = s.stats();
    let pushes = s.renderer().pushes().to_vec();
    let before = screenshot(&mut s);

    set(
        &mut s,
        ObjectStyle {
            q: Some(5.0),
            f: Some(0.4),
            p: Some(1.3),
            levels: Some([0.1, 0.9]),
            ..ObjectStyle::default()
        },
    );
    for (k, (p0, p1)) in pushes.iter().zip(s.renderer().pushes()).enumerate() {
        assert_eq!(p0 != p1, edited.contains(&k), "object {k}'s push constants");
    }
    for &k in &edited {
        let f = &s.resolved().features[k];
        assert_eq!(
            (f.gradient.q, f.gradient.f, f.gradient.p, f.levels),
            (5, 0.4, 1.3, [0.1, 0.9])
        );
    }
    assert_eq!(
        s.stats().transfer_bytes,
        base.transfer_bytes,
        "q, f, p and levels upload nothing"
    );
    let after = screenshot(&mut s);
    assert!(changed_only_on(&before, &after, &g, &big[..3]) > 100);

    let curve = |y: f64| TransferFn::Curve {
        points: vec![[0.0, y], [0.5, 0.9], [1.0, 0.4]],
        interpolation: Interpolation::Smooth,
    };
    let transfer = |t: TransferFn| ObjectStyle {
        transfer: Some(t),
        ..ObjectStyle::default()
    };
    set(&mut s, transfer(curve(0.1)));
    assert_eq!(
        s.stats().transfer_bytes - base.transfer_bytes,
        layer,
        "a curve uploads one layer"
    );
    set(&mut s, transfer(curve(0.2)));
    assert_eq!(s.stats().transfer_bytes - base.transfer_bytes, 2 * layer);
    set(&mut s, transfer(TransferFn::Gray(0.35)));
    set(&mut s, transfer(TransferFn::None));
    assert_eq!(
        s.stats().transfer_bytes - base.transfer_bytes,
        2 * layer,
        "gray and none need no layer"
    );
    let dir = common::temp_dir("interaction-image");
    let png = dir.join("ramp.png");
    image::GrayImage::from_fn(16, 1, |x, _| image::Luma([255 - x as u8 * 16]))
        .save(&png)
        .unwrap();
    set(
        &mut s,
        transfer(TransferFn::from_image(&std::path::absolute(&png).unwrap()).unwrap()),
    );
    assert_eq!(
        s.stats().transfer_bytes - base.transfer_bytes,
        3 * layer,
        "an image uploads one layer"
    );
    assert_matches_reference(&mut s);
    // Undoing to a curve still resident in a layer costs nothing.
    step(&mut s, Step::Undo);
    step(&mut s, Step::Undo);
    step(&mut s, Step::Undo);
    assert_eq!(
        s.resolved().transfers[s.resolved().features[edited[0]].transfer],
        curve(0.2)
    );
    assert_eq!(s.stats().transfer_bytes - base.transfer_bytes, 3 * layer);
    assert_matches_reference(&mut s);

    // Hiding an object: the next pick sees what is behind it.
    let hide = big[3];
    let p = interior(&g, EXTENT, hide, 2);
    select(&mut s, &[hide]);
    assert_eq!(s.pick(p).unwrap(), Some(hide));
    set(
        &mut s,
        ObjectStyle {
            visible: Some(false),
            ..ObjectStyle::default()
        },
    );
    assert_ne!(s.pick(p).unwrap(), Some(hide));
    // The image is still resident: no upload.
    let ramp = TransferFn::from_image(&std::path::absolute(&png).unwrap()).unwrap();
    set(&mut s, transfer(ramp.clone()));
    assert_eq!(s.stats().transfer_bytes - base.transfer_bytes, 3 * layer);
    assert_eq!(s.stats().geometry_bytes, base.geometry_bytes);
    assert_eq!(s.stats().renderers_built, 1);

    // Saved and loaded back: the same feature sets, written atomically.
    let path = dir.join("edited.json");
    s.save_style(&path).unwrap();
    let back = Style::load(&path).unwrap().resolve(s.scene()).unwrap();
    assert_eq!(back, s.feature_sets());
    assert!(back.transfers.contains(&ramp) && back.transfers.contains(&curve(0.2)));
    assert!(back.features.iter().any(|f| !f.visible));
    let names: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert_eq!(
        sorted_names(names),
        ["edited.json", "ramp.png"],
        "no temporary file left"
    );

    // More distinct curves than free layers: the renderer is rebuilt once,
    // and the frame still matches the reference.
    for (n, &id) in big.iter().enumerate() {
        select(&mut s, &[id]);
        set(&mut s, transfer(curve(0.05 * n as f64)));
        set(
            &mut s,
            ObjectStyle {
                visible: Some(true),
                ..ObjectStyle::default()
            },
        );
    }
    // Four curves fill the free layers; the fifth finds none.
    let extra: Vec<u32> = largest(&g, 9)[4..].to_vec();
    for (n, &id) in extra.iter().enumerate() {
        select(&mut s, &[id]);
        set(&mut s, transfer(curve(0.5 + 0.05 * n as f64)));
    }
    assert_eq!(s.stats().renderers_built, 2, "{:?}", s.stats());
    assert_eq!(s.stats().geometry_bytes, 2 * base.geometry_bytes);
    assert_matches_reference(&mut s);
    close(s);
    std::fs::remove_dir_all(&dir).ok();
}

fn sorted_names(mut v: Vec<String>) -> Vec<String> {
    v.sort();
    v
}

#[test]
fn camera_gestures_orbit_pan_zoom_and_fit() {
    let mut s = open(default_scene(), Style::default(), EXTENT);
    let c0 = *s.camera();
    let dist = |c: &projtex::camera::Camera| (c.eye - c.target).length();
    s.handle(&Event::MouseDown {
        pos: DVec2::new(100.0, 100.0),
        button: Button::Right,
        modifiers: NONE,
    })
    .unwrap();
    s.handle(&Event::MouseMove {
        pos: DVec2::new(150.0, 90.0),
        modifiers: NONE,
    })
    .unwrap();
    s.handle(&Event::MouseUp {
        pos: DVec2::new(150.0, 90.0),
        button: Button::Right,
        modifiers: NONE,
    })
    .unwrap();
    let c1 = *s.camera();
    assert!((dist(&c1) - dist(&c0)).abs() < 1e-9 * dist(&c0) && c1.eye != c0.eye && c1.target == c0.target);
    // The selection stays as it was: a right drag is not a stroke.
    assert!(s.selection().is_empty());
    s.handle(&Event::Wheel {
        pos: DVec2::ZERO,
        delta: 2.0,
        modifiers: NONE,
    })
    .unwrap();
    assert!((dist(&c1) / dist(s.camera()) - 1.44).abs() < 1e-9);
    let target = s.camera().target;
    let before = s.project(target).unwrap();
    s.handle(&Event::MouseDown {
        pos: DVec2::new(10.0, 10.0),
        button: Button::Middle,
        modifiers: NONE,
    })
    .unwrap();
    s.handle(&Event::MouseUp {
        pos: DVec2::new(30.0, 25.0),
        button: Button::Middle,
        modifiers: NONE,
    })
    .unwrap();
    assert!((s.project(target).unwrap() - before - DVec2::new(20.0, 15.0)).length() < 1e-6);
    key(&mut s, 'f');
    // After fitting, every object's box lies inside the image.
    let [w, h] = EXTENT;
    for o in &s.scene().objects {
        for p in o.obb.corners() {
            let q = s.project(p).unwrap();
            assert!(q.x > -1.0 && q.y > -1.0 && q.x < w as f64 && q.y < h as f64, "{q:?}");
        }
    }
    // Picking follows the camera: the frame is re-rendered after a move.
    let g = ids(&mut s);
    let id = largest(&g, 1)[0];
    assert_eq!(s.pick(interior(&g, EXTENT, id, 2)).unwrap(), Some(id));
    step(&mut s, Step::Mode(Mode::Scale));
    assert_eq!(s.mode(), Mode::Scale);
    close(s);
}

#[test]
fn engine_session_selects_drags_and_draws_a_projector() {
    let Some(dir) = common::models_dir() else { return };
    let scene = projtex::app::load_scene(Some(&dir.join("2CylinderEngine/2CylinderEngine.gltf"))).unwrap();
    let extent = [400, 300];
    let mut s = open(scene, Style::default(), extent);
    let g = ids(&mut s);
    let big = largest(&g, 3);
    let (a, b) = (big[0], big[1]);
    let (ka, kb) = (a as usize - 1, b as usize - 1);
    let pa = interior(&g, extent, a, 3);
    double_click(&mut s, interior(&g, extent, b, 3));
    double_click(&mut s, pa);
    assert_eq!((selected(&s), s.selection().reference()), (sorted(vec![a, b]), Some(a)));

    // Quantised gradients make every move visible.
    set(
        &mut s,
        ObjectStyle {
            q: Some(4.0),
            ..ObjectStyle::default()
        },
    );
    let before = screenshot(&mut s);
    check_anchor_drag(&mut s, ka, &[ka, kb], pa, pa + DVec2::new(25.0, 10.0));
    let moved = screenshot(&mut s);
    assert!(changed_only_on(&before, &moved, &g, &[a, b]) > 20);
    check_scale_drag(&mut s, ka, &[ka, kb], pa, 0.5);
    check_direction_drag(&mut s, ka, &[ka, kb], pa, -50.0);
    let worst = check_projector_line(&mut s, &[ka, kb], pa, pa + DVec2::new(60.0, -40.0));
    eprintln!("engine projector line: p = 0 and p = 1 project within {worst:.2e} pixels of the line's ends");
    assert_matches_reference(&mut s);
    assert_eq!(s.history().undo_len(), 5);

    // Box and lasso on the engine.
    double_click(&mut s, empty_pixel(&g, extent));
    let c = centres(&s);
    let (lo, hi) = (DVec2::new(0.0, 0.0), DVec2::new(200.0, 150.0));
    let expect: Vec<u32> = c
        .iter()
        .filter(|(_, p)| p.cmpge(lo).all() && p.cmple(hi).all())
        .map(|(id, _)| *id)
        .collect();
    assert!(!expect.is_empty());
    drag(&mut s, lo, hi);
    assert_eq!(selected(&s), sorted(expect));
    double_click(&mut s, empty_pixel(&g, extent));
    key(&mut s, 'l');
    let lasso = [
        DVec2::new(0.0, 299.0),
        DVec2::new(200.0, 60.0),
        DVec2::new(399.0, 299.0),
        DVec2::new(200.0, 200.0),
    ];
    let expect: Vec<u32> = c
        .iter()
        .filter(|(_, p)| inside_even_odd(&lasso, *p))
        .map(|(id, _)| *id)
        .collect();
    assert!(!expect.is_empty());
    drag_path(&mut s, &lasso, &[]);
    assert_eq!(selected(&s), sorted(expect));
    assert_eq!(s.stats().renderers_built, 1);
    close(s);
}

/// The shading model is a gradient edit like any other: switching the
/// selection to Phong needs a Phong pipeline (one renderer rebuild, which
/// also uploads normals); switching back needs nothing new; undo restores it.
#[test]
fn shading_model_edits_apply_to_the_selection() {
    use projtex::shading::ShadingModel;
    let mut s = open(default_scene(), Style::default(), [160, 120]);
    let g = ids(&mut s);
    let chosen = largest(&g, 2);
    select(&mut s, &chosen);
    let before = screenshot(&mut s);
    set(
        &mut s,
        ObjectStyle {
            shading: Some(ShadingModel::Phong),
            ..Default::default()
        },
    );
    for &id in &chosen {
        assert_eq!(s.resolved().features[id as usize - 1].shading, ShadingModel::Phong);
    }
    let others = s
        .resolved()
        .features
        .iter()
        .filter(|f| f.shading == ShadingModel::Gradient)
        .count();
    assert_eq!(others, s.resolved().features.len() - chosen.len());
    let after = screenshot(&mut s);
    assert!(changed_only_on(&before, &after, &g, &chosen) > 20);
    let built = s.stats().renderers_built;
    assert_eq!(built, 2, "a Phong pipeline needs a new renderer");
    set(
        &mut s,
        ObjectStyle {
            shading: Some(ShadingModel::Gradient),
            ..Default::default()
        },
    );
    assert_eq!(s.stats().renderers_built, built, "both pipelines exist now");
    step(&mut s, Step::Undo);
    assert_eq!(
        s.resolved().features[chosen[0] as usize - 1].shading,
        ShadingModel::Phong
    );
    close(s);
}
