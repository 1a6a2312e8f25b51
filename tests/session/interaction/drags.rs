//! Anchor, scale, direction and projector drags against the geometry
//! they should produce, in perspective and orthographic views, with undo
//! and redo; a session on the engine.

use super::*;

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
