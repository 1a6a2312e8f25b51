//! Selection by double click, click, box, circle and lasso.

use super::*;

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
