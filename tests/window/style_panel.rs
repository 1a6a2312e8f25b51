//! The panel's controls for what a style can say beyond the paper's widget
//! set: colour ramps, projected textures, metric bands, contour lines and
//! the contrast mode. Real X input types and drags the values; every
//! change is one undo step, undo and redo restore the images, and the
//! saved style renders under `projtex render --style` as the window shows.

use super::*;

/// A 64×64 checkerboard of 8-pixel squares.
fn write_checker(path: &std::path::Path) {
    let img = image::RgbImage::from_fn(64, 64, |x, y| {
        if (x / 8 + y / 8) % 2 == 0 {
            image::Rgb([30, 30, 30])
        } else {
            image::Rgb([240, 240, 240])
        }
    });
    img.save(path).unwrap();
}

/// Types into a panel field (scrolled into view) and commits with Return.
fn type_field(v: &mut View<'_>, name: &str, text: &str) {
    let at = v.reveal(name);
    type_into(v, at, text);
}

/// Drags a number field sideways by `dx` pixels, one move a frame.
fn drag_field(v: &mut View<'_>, name: &str, dx: i32) {
    let [x, y] = v.reveal(name);
    v.move_to(x, y);
    v.xdotool(&["mousedown", "1"]);
    for k in 1..=8 {
        std::thread::sleep(Duration::from_millis(60));
        v.move_to((x as i32 + dx * k / 8) as u32, y);
    }
    std::thread::sleep(Duration::from_millis(60));
    v.xdotool(&["mouseup", "1"]);
}

/// Picks `value` in a combo box: it opens, then its item is clicked.
fn pick(v: &mut View<'_>, name: &str, value: &str) {
    v.click_widget(name);
    v.settle(Duration::from_millis(300));
    let item = format!("{name}={value}");
    let [x, y] = v.widget(&item);
    v.move_to(x, y);
    v.xdotool(&["click", "1"]);
}

/// Closes a popup with a click on the status line, where a click does
/// nothing else.
fn close_popup(v: &mut View<'_>) {
    let [x, y] = v.widget("status");
    v.move_to(x, y);
    v.xdotool(&["click", "1"]);
    v.settle(Duration::from_millis(300));
}

fn shot(v: &mut View<'_>) -> image::RgbImage {
    v.settle(Duration::from_millis(300));
    image_area(&v.screenshot(), &v.last())
}

fn undo_is(n: u64) -> impl Fn(&Value) -> bool {
    move |t: &Value| t["undo"].as_u64() == Some(n)
}

#[test]
fn the_panel_edits_ramps_textures_bands_contours_and_contrast() {
    let Some(x) = Xvfb::start() else { return };
    let d = temp_dir("controls");
    write_checker(&d.join("checker.png"));
    // An image outside the style's folder: named, refused.
    let outside = d.with_extension("outside.png");
    write_checker(&outside);
    let style = d.join("s.json");
    let ramp = json!({"objects": [{"name": "motor_body",
        "transfer": {"colors": [[0, "#203060"], [1, "#f0e0c0"]]}}]});
    std::fs::write(&style, ramp.to_string()).unwrap();
    let args = ["--width", "900", "--height", "1150", "--samples", "1", "--style"];
    let mut v = View::start(&x, &d, &[&args[..], &[style.to_str().unwrap()]].concat());
    v.settle(Duration::from_millis(300));
    let size = image_size(&v.last());
    let base = shot(&mut v);
    let (motor, at, ids) = known_part(size, "motor_body");
    let (pump, pump_at, _) = known_part(size, "pump_body");
    v.act(
        "the motor selected",
        |v| double_click(v, at),
        |t| t["selection"] == json!([motor]),
    );
    let selected = shot(&mut v);

    // The ramp: a typed position, an added stop, a picked colour, a space.
    v.act("ramp stop 1 typed", |v| type_field(v, "ramp_stop_1", "0.6"), undo_is(1));
    v.act(
        "a stop added",
        |v| v.click_widget("ramp_add"),
        |t| {
            t["undo"] == 2
                && t["widgets"]
                    .as_array()
                    .unwrap()
                    .iter()
                    .any(|w| w["name"] == "ramp_stop_2")
        },
    );
    v.act(
        "a colour picked",
        |v| {
            let [x, y] = v.reveal("ramp_color_1");
            v.move_to(x, y);
            v.xdotool(&["click", "1"]);
            v.settle(Duration::from_millis(200));
            // Inside the picker's saturation and value square, below it.
            v.move_to(x - 50, y + 150);
            v.xdotool(&["click", "1"]);
        },
        undo_is(3),
    );
    close_popup(&mut v);
    v.act("srgb picked", |v| pick(v, "ramp_space", "srgb"), undo_is(4));
    let ramped = shot(&mut v);
    let (on, off) = changes(&selected, &ramped, &ids, motor);
    assert!(on > 0.2, "the ramp edits changed only {:.1}% of the motor", on * 100.0);
    assert!(
        off <= SAME,
        "the ramp edits changed {:.3}% of other pixels",
        off * 100.0
    );

    // The texture: an image typed, a repeat typed, the mix dragged; an
    // image outside the style's folder refused beside the field.
    v.act(
        "a texture typed",
        |v| type_field(v, "texture_image", "checker.png"),
        |t| {
            t["undo"] == 5
                && t["widgets"]
                    .as_array()
                    .unwrap()
                    .iter()
                    .any(|w| w["name"] == "texture_repeat_u")
        },
    );
    v.act("repeat u typed", |v| type_field(v, "texture_repeat_u", "4"), undo_is(6));
    v.act("repeat v typed", |v| type_field(v, "texture_repeat_v", "2"), undo_is(7));
    v.act("mix dragged", |v| drag_field(v, "texture_mix", -60), undo_is(8));
    let name = format!("../{}", outside.file_name().unwrap().to_str().unwrap());
    let t = v.act(
        "an image outside the folder",
        |v| type_field(v, "texture_image", &name),
        |t| t["field_error"]["name"] == "texture_image",
    );
    let m = t["field_error"]["message"].as_str().unwrap();
    assert!(m.contains(&name), "the refusal names the image: {m}");
    assert_eq!(t["undo"], 8, "a refused image is no edit");
    let textured = shot(&mut v);
    let (on, _) = changes(&ramped, &textured, &ids, motor);
    assert!(on > 0.2, "the texture changed only {:.1}% of the motor", on * 100.0);

    // Metric bands and contour lines on the pump: a length too fine for
    // the GPU is refused beside the field with the shortest usable one.
    v.act(
        "nothing selected",
        |v| double_click(v, [2, 2]),
        |t| t["selection"] == json!([]),
    );
    v.act(
        "the pump selected",
        |v| double_click(v, pump_at),
        |t| t["selection"] == json!([pump]),
    );
    v.settle(Duration::from_millis(300));
    let t = v.act(
        "a band length too fine",
        |v| type_field(v, "band_length", "1e-9"),
        |t| t["field_error"]["name"] == "band_length",
    );
    let m = t["field_error"]["message"].as_str().unwrap();
    assert!(m.contains("use a band length of at least"), "{m}");
    assert_eq!(t["undo"], 8);
    v.act(
        "band length typed",
        |v| type_field(v, "band_length", "8"),
        |t| t["undo"] == 9 && t["field_error"].is_null(),
    );
    v.act(
        "contour width typed",
        |v| type_field(v, "contours_width", "2"),
        undo_is(10),
    );
    v.act(
        "contour strength dragged",
        |v| drag_field(v, "contours_strength", 80),
        undo_is(11),
    );
    // The contrast mode: paper levels for every object with initial ones.
    v.act("contrast paper", |v| pick(v, "contrast", "paper"), undo_is(12));
    v.act(
        "nothing selected",
        |v| double_click(v, [2, 2]),
        |t| t["selection"] == json!([]),
    );
    let edited = shot(&mut v);
    assert!(
        differing(&base, &edited, 1) > (size[0] * size[1] / 20) as usize,
        "paper levels change most parts"
    );

    // Undo all twelve, then redo them: the images come back.
    v.move_to(size[0] / 2, 2);
    for n in (0..12).rev() {
        v.act("ctrl+z", |v| v.key("ctrl+z"), undo_is(n));
    }
    assert_same("everything undone against the start", &shot(&mut v), &base);
    for n in 1..=12 {
        v.act("ctrl+y", |v| v.key("ctrl+y"), undo_is(n));
    }
    assert_same("everything redone against the edits", &shot(&mut v), &edited);

    // Saved, the style renders what the window shows.
    v.act(
        "ctrl+s",
        |v| v.key("ctrl+s"),
        |t| t["message"].as_str().is_some_and(|m| m.starts_with("saved")),
    );
    let rendered = app::render(&RenderJob {
        style: Some(style.clone()),
        ..RenderJob::new(size)
    })
    .unwrap();
    assert_same("window against render --style", &shot(&mut v), &rgb(&rendered.image));
    let saved = std::fs::read_to_string(&style).unwrap();
    for key in [
        "\"contrast\":\"paper\"",
        "checker.png",
        "band_length",
        "width_px",
        "srgb",
    ] {
        assert!(saved.contains(key), "the saved style has {key}: {saved}");
    }
    let (status, err) = v.quit();
    assert!(status.success(), "{err}");
    std::fs::remove_dir_all(&d).ok();
    std::fs::remove_file(&outside).ok();
}

#[test]
fn dragging_a_transfer_curve_point_in_the_panel_edits_the_selected_part() {
    let Some(x) = Xvfb::start() else { return };
    let d = temp_dir("curve");
    let style = d.join("mixed.json");
    std::fs::copy(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/shading-mixed.json"),
        &style,
    )
    .unwrap();
    let mut v = View::start(
        &x,
        &d,
        &[
            "--width",
            "800",
            "--height",
            "700",
            "--samples",
            "1",
            "--style",
            style.to_str().unwrap(),
        ],
    );
    v.settle(Duration::from_millis(300));
    let size = image_size(&v.last());
    let (pump, at, ids) = known_part(size, "pump_body");
    v.act(
        "a double click on the pump",
        |v| double_click(v, at),
        |t| t["selection"] == json!([pump]),
    );
    v.settle(Duration::from_millis(300));
    let before = image_area(&v.screenshot(), &v.last());
    let r: Vec<f64> = v.last()["widgets"]
        .as_array()
        .unwrap()
        .iter()
        .find(|w| w["name"] == "curve")
        .expect("the panel shows the pump's curve")["rect"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    // The middle control point, (0.5, 0.75), dragged down to (0.5, 0.2).
    let px = (r[0] + 0.5 * r[2]) as u32;
    let y = |g: f64| (r[1] + (1.0 - g) * r[3]) as u32;
    v.act(
        "a curve point dragged",
        |v| {
            v.move_to(px, y(0.75));
            v.xdotool(&["mousedown", "1"]);
            // The panel sees a drag only across frames: one move a frame.
            for k in 1..=8 {
                std::thread::sleep(Duration::from_millis(60));
                v.move_to(px, y(0.75 - 0.55 * k as f64 / 8.0));
            }
            std::thread::sleep(Duration::from_millis(60));
            v.xdotool(&["mouseup", "1"]);
        },
        |t| t["undo"] == 1,
    );
    v.move_to(size[0] / 2, 2);
    v.settle(Duration::from_millis(300));
    let after = image_area(&v.screenshot(), &v.last());
    let (on, off) = changes(&before, &after, &ids, pump);
    assert!(on > 0.2, "the curve edit changed only {:.1}% of the pump", on * 100.0);
    assert!(
        off <= SAME,
        "the curve edit changed {:.3}% of other pixels",
        off * 100.0
    );
    let (status, err) = v.quit_discarding();
    assert!(status.success(), "{err}");
    std::fs::remove_dir_all(&d).ok();
}
