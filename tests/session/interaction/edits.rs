//! Gradient and shading-model edits on the selection, and camera gestures.

use super::*;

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
