//! `projtex view` on a virtual display, driven by real X input (xdotool)
//! and checked against screenshots of the window and against the library
//! (`projtex render` and a replayed session) at the same size and camera.
//! Each test starts its own Xvfb; outside CI they skip without it.

#[path = "../common/mod.rs"]
mod common;

mod capture;
mod harness;
mod quitting;
mod resources;
mod style_panel;

use std::time::Duration;

use glam::DVec2;
use harness::{cpu_seconds, differing, image_area, rgb, View, Xvfb};
use projtex::app::{self, RenderJob};
use projtex::interact::{Button, Event, Modifiers, Session};
use projtex::render::settings::DEFAULT_SAMPLES;
use serde_json::{json, Value};

/// At most this share of pixels may differ by more than 1/255.
const SAME: f64 = 0.002;

fn temp_dir(name: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("projtex-window-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn image_size(t: &Value) -> [u32; 2] {
    [
        t["image"][2].as_u64().unwrap() as u32,
        t["image"][3].as_u64().unwrap() as u32,
    ]
}

fn assert_same(what: &str, a: &image::RgbImage, b: &image::RgbImage) {
    let n = differing(a, b, 1);
    let share = n as f64 / (a.width() * a.height()) as f64;
    assert!(
        share <= SAME,
        "{what}: {n} pixels ({:.3}%) differ by more than 1/255",
        share * 100.0
    );
}

/// An interior pixel of the object named `name` (its 7×7 neighbourhood is
/// all that object) nearest to the mean of its pixels, and the id buffer.
fn known_part(size: [u32; 2], name: &str) -> (u32, [u32; 2], Vec<u32>) {
    let report = app::render(&RenderJob {
        read_gbuffer: true,
        ..RenderJob::new(size)
    })
    .unwrap();
    let id = report
        .scene
        .objects
        .iter()
        .find(|o| o.name == name)
        .expect("the built-in assembly has the part")
        .id;
    let ids = report.gbuffer.expect("read back").ids;
    let [w, h] = size;
    let at = |x: u32, y: u32| ids[(y * w + x) as usize];
    let mine: Vec<[u32; 2]> = (3..h - 3)
        .flat_map(|y| (3..w - 3).map(move |x| [x, y]))
        .filter(|&[x, y]| (0..7).all(|j| (0..7).all(|i| at(x + i - 3, y + j - 3) == id)))
        .collect();
    assert!(!mine.is_empty(), "{name} shows no interior pixel");
    let n = mine.len() as f64;
    let mean = mine
        .iter()
        .fold([0.0, 0.0], |m, p| [m[0] + p[0] as f64 / n, m[1] + p[1] as f64 / n]);
    let best = *mine
        .iter()
        .min_by(|a, b| {
            let d = |p: &[u32; 2]| (p[0] as f64 - mean[0]).powi(2) + (p[1] as f64 - mean[1]).powi(2);
            d(a).total_cmp(&d(b))
        })
        .unwrap();
    (id, best, ids)
}

/// Pixels of `id` that changed, and pixels of everything else that did.
fn changes(before: &image::RgbImage, after: &image::RgbImage, ids: &[u32], id: u32) -> (f64, f64) {
    let (mut on, mut on_n, mut off, mut off_n) = (0usize, 0usize, 0usize, 0usize);
    for ((p, q), &i) in before.pixels().zip(after.pixels()).zip(ids) {
        let changed = p.0.iter().zip(q.0).any(|(&a, b)| a.abs_diff(b) > 1);
        if i == id {
            on_n += 1;
            on += changed as usize;
        } else {
            off_n += 1;
            off += changed as usize;
        }
    }
    (on as f64 / on_n.max(1) as f64, off as f64 / off_n.max(1) as f64)
}

/// Double-clicks the motor and waits until the panel shows its section
/// (egui lays a new section out in one frame and shows it in the next).
fn select_motor(v: &mut View<'_>) {
    let (motor, at, _) = known_part(image_size(&v.last()), "motor_body");
    v.act(
        "the motor selected",
        |v| double_click(v, at),
        |t| t["selection"] == json!([motor]),
    );
    v.settle(Duration::from_millis(300));
}

fn double_click(v: &View<'_>, at: [u32; 2]) {
    v.move_to(at[0], at[1]);
    v.xdotool(&["click", "--repeat", "2", "--delay", "60", "1"]);
}

#[test]
fn first_frame_matches_render_at_the_same_size_and_camera() {
    let Some(x) = Xvfb::start() else { return };
    let d = temp_dir("first");
    let mut v = View::start(&x, &d, &["--width", "800", "--height", "600"]);
    // Idle, the window draws the anti-aliased frame `render` makes.
    v.wait_for("the anti-aliased frame", |t| t["antialiased"] == true);
    v.settle(Duration::from_millis(500));
    let t = v.last();
    assert_eq!(t["window"], json!([800, 600]));
    assert_eq!(t["antialiased"], true);
    let shot = image_area(&v.screenshot(), &t);
    let want = rgb(&app::render(&RenderJob {
        samples: Some(DEFAULT_SAMPLES),
        ..RenderJob::new(image_size(&t))
    })
    .unwrap()
    .image);
    assert_same("window against projtex render", &shot, &want);
    let (status, err) = v.quit();
    assert!(status.success(), "{err}");
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn double_click_highlights_the_part_and_a_box_drag_selects_as_the_session_does() {
    let Some(x) = Xvfb::start() else { return };
    let d = temp_dir("select");
    // One sample: the test compares pixels of parts.
    let mut v = View::start(&x, &d, &["--width", "800", "--height", "600", "--samples", "1"]);
    v.settle(Duration::from_millis(300));
    let size = image_size(&v.last());
    let (motor, at, ids) = known_part(size, "motor_body");
    let before = image_area(&v.screenshot(), &v.last());
    v.act(
        "a double click on the motor",
        |v| double_click(v, at),
        |t| t["selection"] == json!([motor]),
    );
    v.settle(Duration::from_millis(300));
    let after = image_area(&v.screenshot(), &v.last());
    let (on, off) = changes(&before, &after, &ids, motor);
    assert!(
        on > 0.9,
        "only {:.1}% of the motor's pixels are highlighted",
        on * 100.0
    );
    assert!(off <= SAME, "{:.3}% of other pixels changed", off * 100.0);

    // A box from empty canvas over the left half, as xdotool moves the
    // pointer, against the same events replayed on a library session.
    let (from, to) = ([4u32, 4u32], [size[0] / 2, size[1] * 2 / 3]);
    let path: Vec<[u32; 2]> = (0..=8)
        .map(|k| [from[0] + (to[0] - from[0]) * k / 8, from[1] + (to[1] - from[1]) * k / 8])
        .collect();
    let t = v.act(
        "a box drag",
        |v| {
            v.move_to(from[0], from[1]);
            v.xdotool(&["mousedown", "1"]);
            for p in &path[1..] {
                v.move_to(p[0], p[1]);
            }
            v.xdotool(&["mouseup", "1"]);
        },
        |t| t["selection"] != json!([motor]),
    );
    let scene = app::load_scene(None).unwrap();
    let mut s = Session::new(scene, Default::default(), &RenderJob::new(size)).unwrap();
    let pos = |p: [u32; 2]| DVec2::new(p[0] as f64 - 0.5, p[1] as f64 - 0.5);
    let m = Modifiers::default();
    s.handle(&Event::MouseDown {
        pos: pos(from),
        button: Button::Left,
        modifiers: m,
    })
    .unwrap();
    for p in &path[1..] {
        s.handle(&Event::MouseMove {
            pos: pos(*p),
            modifiers: m,
        })
        .unwrap();
    }
    s.handle(&Event::MouseUp {
        pos: pos(to),
        button: Button::Left,
        modifiers: m,
    })
    .unwrap();
    let want: Vec<u32> = s.selection().ids().to_vec();
    assert!(want.len() >= 3, "the box holds parts: {want:?}");
    assert_eq!(t["selection"], json!(want));
    let (status, err) = v.quit();
    assert!(status.success(), "{err}");
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn keys_panel_edit_undo_and_save_that_render_reproduces() {
    let Some(x) = Xvfb::start() else { return };
    let d = temp_dir("edit");
    let style = d.join("edited.json");
    let mut v = View::start(
        &x,
        &d,
        &[
            "--width",
            "800",
            "--height",
            "600",
            "--samples",
            "1",
            "--style",
            style.to_str().unwrap(),
        ],
    );
    v.settle(Duration::from_millis(300));
    let size = image_size(&v.last());
    let (motor, at, ids) = known_part(size, "motor_body");
    v.act(
        "a double click on the motor",
        |v| double_click(v, at),
        |t| t["selection"] == json!([motor]),
    );
    v.act("key d", |v| v.key("d"), |t| t["mode"] == "direction");
    v.act("key c", |v| v.key("c"), |t| t["tool"] == "circle");
    v.settle(Duration::from_millis(300));
    let before = image_area(&v.screenshot(), &v.last());

    // Numbers in the panel: a click edits one as text. f = 1 first (hard
    // bands; with f = 0 every q gives the same ramp), then q = 3.
    let f = widget_at(&v, "f");
    v.act("f = 1 typed in the panel", |v| type_into(v, f, "1"), |t| t["undo"] == 1);
    v.settle(Duration::from_millis(300));
    let hard = image_area(&v.screenshot(), &v.last());
    let q = widget_at(&v, "q");
    v.act("q = 3 typed in the panel", |v| type_into(v, q, "3"), |t| t["undo"] == 2);
    v.settle(Duration::from_millis(300));
    let edited = image_area(&v.screenshot(), &v.last());
    let (on, off) = changes(&hard, &edited, &ids, motor);
    assert!(on > 0.2, "q = 3 changed only {:.1}% of the motor", on * 100.0);
    assert!(off <= SAME, "q = 3 changed {:.3}% of other pixels", off * 100.0);

    // Ctrl+Z with the pointer over the image.
    v.move_to(size[0] / 2, 2);
    v.act("ctrl+z", |v| v.key("ctrl+z"), |t| t["undo"] == 1 && t["redo"] == 1);
    v.settle(Duration::from_millis(300));
    assert_same("q undone against f = 1", &image_area(&v.screenshot(), &v.last()), &hard);
    v.act("ctrl+z", |v| v.key("ctrl+z"), |t| t["undo"] == 0 && t["redo"] == 2);
    v.settle(Duration::from_millis(300));
    assert_same(
        "both undone against before",
        &image_area(&v.screenshot(), &v.last()),
        &before,
    );
    v.act("ctrl+y twice", |v| v.key("ctrl+y ctrl+shift+z"), |t| t["undo"] == 2);

    // Clear the selection (a double click on empty canvas), then save
    // with the panel's button.
    v.act(
        "a double click on empty canvas",
        |v| double_click(v, [2, 2]),
        |t| t["selection"] == json!([]),
    );
    let save = widget_at(&v, "save");
    v.move_to(save[0], save[1]);
    v.xdotool(&["click", "1"]);
    let t0 = std::time::Instant::now();
    while !style.exists() {
        assert!(t0.elapsed() < harness::PATIENCE, "the style was not saved");
        std::thread::sleep(Duration::from_millis(50));
    }
    v.move_to(size[0] / 2, 2);
    v.settle(Duration::from_millis(500));
    let shown = image_area(&v.screenshot(), &v.last());
    let rendered = app::render(&RenderJob {
        style: Some(style.clone()),
        ..RenderJob::new(size)
    })
    .unwrap();
    assert_same("window against render --style", &shown, &rgb(&rendered.image));
    let (status, err) = v.quit();
    assert!(status.success(), "{err}");
    assert!(!err.contains("unsaved"), "saved edits are not unsaved: {err}");
    std::fs::remove_dir_all(&d).ok();
}

/// Drags with a button from one point to another in small steps.
fn button_drag(v: &View<'_>, button: &str, from: [u32; 2], to: [u32; 2]) {
    v.move_to(from[0], from[1]);
    v.xdotool(&["mousedown", button]);
    for k in 1..=8 {
        let x = from[0] as f64 + (to[0] as f64 - from[0] as f64) * k as f64 / 8.0;
        let y = from[1] as f64 + (to[1] as f64 - from[1] as f64) * k as f64 / 8.0;
        v.move_to(x as u32, y as u32);
        std::thread::sleep(Duration::from_millis(30));
    }
    v.xdotool(&["mouseup", button]);
}

/// An orbit (right drag) and a pan (middle drag), then Ctrl+S: the saved
/// style keeps the view, and `render --style` at the image's size draws
/// the image the idle window shows. Then `o` switches to orthographic with
/// the framing kept, a named-view key snaps to the top view, and that view
/// saves and renders alike too.
#[test]
fn orbit_pan_projection_and_named_views_save_a_view_that_render_reproduces() {
    let Some(x) = Xvfb::start() else { return };
    let d = temp_dir("view");
    let style = d.join("view.json");
    let mut v = View::start(
        &x,
        &d,
        &["--width", "800", "--height", "600", "--style", style.to_str().unwrap()],
    );
    v.settle(Duration::from_millis(300));
    let t0 = v.last();
    let size = image_size(&t0);
    let c = [size[0] / 2, size[1] / 2];
    v.act(
        "an orbit",
        |v| button_drag(v, "3", c, [c[0] + 60, c[1] + 25]),
        |t| t["view"]["azimuth"] != t0["view"]["azimuth"],
    );
    let t1 = v.last();
    v.act(
        "a pan",
        |v| button_drag(v, "2", c, [c[0] - 40, c[1] + 30]),
        |t| t["view"]["target"] != t1["view"]["target"],
    );
    // A named view frames the model: its saved view has no target.
    let save_and_compare = |v: &mut View<'_>, what: &str, panned: bool| {
        let _ = std::fs::remove_file(&style);
        v.move_to(c[0], 2);
        v.key("ctrl+s");
        let t = std::time::Instant::now();
        while !style.exists() {
            assert!(t.elapsed() < harness::PATIENCE, "{what}: the style was not saved");
            std::thread::sleep(Duration::from_millis(50));
        }
        v.wait_for("the anti-aliased frame", |t| t["antialiased"] == true);
        v.settle(Duration::from_millis(500));
        let shown = image_area(&v.screenshot(), &v.last());
        let saved: Value = serde_json::from_str(&std::fs::read_to_string(&style).unwrap()).unwrap();
        assert_eq!(
            saved["view"]["target"].is_array(),
            panned,
            "{what}: the view is saved: {saved}"
        );
        let rendered = app::render(&RenderJob {
            style: Some(style.clone()),
            samples: Some(DEFAULT_SAMPLES),
            ..RenderJob::new(size)
        })
        .unwrap();
        assert_same(what, &shown, &rgb(&rendered.image));
        saved
    };
    let saved = save_and_compare(&mut v, "orbit + pan against render --style", true);
    assert_eq!(saved["view"]["projection"], "perspective");

    let h = v.last()["view"]["height"].as_f64().unwrap();
    v.act("key o", |v| v.key("o"), |t| t["view"]["projection"] == "orthographic");
    let h_ortho = v.last()["view"]["height"].as_f64().unwrap();
    assert!(
        (h_ortho / h - 1.0).abs() < 1e-9,
        "the switch keeps the framing: {h} → {h_ortho}"
    );
    let saved = save_and_compare(&mut v, "orthographic against render --style", true);
    assert_eq!(saved["view"]["projection"], "orthographic");

    v.act("key 5 (top)", |v| v.key("5"), |t| t["view"]["elevation"] == 90.0);
    assert_eq!(v.last()["view"]["projection"], "orthographic");
    let saved = save_and_compare(&mut v, "the top view against render --style", false);
    assert_eq!(saved["view"]["elevation"], 90);
    let (status, err) = v.quit();
    assert!(status.success(), "{err}");
    std::fs::remove_dir_all(&d).ok();
}

/// A pointer resting over the panel that jumps onto a part and double-clicks
/// in one xdotool command selects the part: presses are routed by where the
/// pointer is when pressed, not by the panel's hover of the frame before.
/// The same for a box drag that starts right after such a jump, and for a
/// wheel turn over the image with a text field focused: it zooms.
#[test]
fn a_double_click_right_after_leaving_the_panel_selects_the_part() {
    let Some(x) = Xvfb::start() else { return };
    let d = temp_dir("route");
    let mut v = View::start(&x, &d, &["--width", "800", "--height", "600", "--samples", "1"]);
    v.settle(Duration::from_millis(300));
    let size = image_size(&v.last());
    let (motor, at, _) = known_part(size, "motor_body");
    let over = widget_at(&v, "save");
    v.move_to(over[0], over[1]);
    v.settle(Duration::from_millis(300));
    let (mx, my) = (at[0].to_string(), at[1].to_string());
    v.act(
        "a jump onto the motor and a double click",
        |v| {
            v.xdotool(&[
                "mousemove",
                "--window",
                "WIN",
                &mx,
                &my,
                "click",
                "--repeat",
                "2",
                "--delay",
                "80",
                "1",
            ])
        },
        |t| t["selection"] == json!([motor]),
    );
    // A box drag that starts the moment the pointer lands from the panel:
    // a selection stroke, not a panel drag.
    let [w, h] = size;
    let (x0, y0, x1, y1) = (
        "2".to_string(),
        "2".to_string(),
        (w - 2).to_string(),
        (h - 2).to_string(),
    );
    let over = widget_at(&v, "q");
    v.move_to(over[0], over[1]);
    v.settle(Duration::from_millis(300));
    v.act(
        "a jump onto the canvas and a box drag",
        |v| {
            v.xdotool(&[
                "mousemove",
                "--window",
                "WIN",
                &x0,
                &y0,
                "mousedown",
                "1",
                "mousemove",
                "--window",
                "WIN",
                &x1,
                &y1,
                "mouseup",
                "1",
            ])
        },
        |t| t["selection"].as_array().is_some_and(|s| s.len() > 10),
    );
    // A text field focused, then the wheel over the image: a zoom.
    let field = widget_at(&v, "export_path");
    v.move_to(field[0], field[1]);
    v.xdotool(&["click", "1"]);
    v.settle(Duration::from_millis(300));
    let zoom = v.last()["view"]["zoom"].as_f64().unwrap();
    v.act(
        "a wheel turn over the image",
        |v| v.xdotool(&["mousemove", "--window", "WIN", &mx, &my, "click", "4"]),
        |t| t["view"]["zoom"].as_f64().unwrap() > zoom,
    );
    let (status, err) = v.quit();
    assert!(status.success(), "{err}");
    std::fs::remove_dir_all(&d).ok();
}

/// Clicks a panel field, replaces its text and commits it with Return.
fn type_into(v: &mut View<'_>, at: [u32; 2], text: &str) {
    v.focus();
    // The field takes the keyboard in the frame that sees the click: keys
    // sent before that frame would go nowhere.
    v.act(
        "a click on the field",
        |v| {
            v.move_to(at[0], at[1]);
            v.xdotool(&["click", "1"]);
        },
        |_| true,
    );
    // A DragValue turns into its text field in the frame after that.
    v.settle(Duration::from_millis(150));
    v.key("ctrl+a");
    v.xdotool(&["type", text]);
    v.xdotool(&["key", "Return"]);
}

/// The centre of a named panel widget, in window pixels.
fn widget_at(v: &View<'_>, name: &str) -> [u32; 2] {
    v.widget(name)
}

/// Export PNG from the panel (its path by default the style's with .png)
/// writes the bytes `projtex render --style` writes for the saved style at
/// the same size, and a size above the device's limit is refused with the
/// limit named, the window still running.
#[test]
fn export_from_the_panel_writes_what_render_writes() {
    let Some(x) = Xvfb::start() else { return };
    let d = temp_dir("export");
    let style = d.join("figure.json");
    let figure = d.join("figure.png");
    let mut v = View::start(
        &x,
        &d,
        &["--width", "800", "--height", "600", "--style", style.to_str().unwrap()],
    );
    v.settle(Duration::from_millis(300));
    let size = image_size(&v.last());
    let c = [size[0] / 2, size[1] / 2];
    v.act(
        "an orbit",
        |v| button_drag(v, "3", c, [c[0] - 50, c[1] + 20]),
        |t| t["view"]["target"].is_array(),
    );
    v.move_to(c[0], 2);
    // The saved message moves the panel's widgets down: read them after it.
    v.act(
        "ctrl+s",
        |v| v.key("ctrl+s"),
        |t| t["message"].as_str().is_some_and(|m| m.starts_with("saved")),
    );
    v.settle(Duration::from_millis(300));
    // The form's path is the style's with .png.
    let at = widget_at(&v, "export");
    v.move_to(at[0], at[1]);
    v.xdotool(&["click", "1"]);
    v.wait_for("the export", |t| {
        t["message"].as_str().is_some_and(|m| m.starts_with("exported"))
    });
    let out = d.join("rendered.png");
    let w = size[0].to_string();
    let h = size[1].to_string();
    let o = x
        .command(env!("CARGO_BIN_EXE_projtex"))
        .args([
            "render",
            "--style",
            style.to_str().unwrap(),
            "--width",
            &w,
            "--height",
            &h,
            "--out",
        ])
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(
        std::fs::read(&figure).unwrap() == std::fs::read(&out).unwrap(),
        "the exported file differs from render --style"
    );

    // 20000 pixels wide is above lavapipe's 16384: refused, the file left
    // as it was.
    let before = std::fs::metadata(&figure).unwrap().modified().unwrap();
    let at = widget_at(&v, "export_width");
    type_into(&mut v, at, "20000");
    let at = widget_at(&v, "export");
    v.move_to(at[0], at[1]);
    v.xdotool(&["click", "1"]);
    let t = v.wait_for("the refusal", |t| {
        t["message"].as_str().is_some_and(|m| m.contains("allows"))
    });
    assert!(t["message"].as_str().unwrap().contains("16384"), "{t}");
    assert_eq!(std::fs::metadata(&figure).unwrap().modified().unwrap(), before);
    let (status, err) = v.quit();
    assert!(status.success(), "{err}");
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn resize_minimise_and_restore_stay_alive_and_validation_clean() {
    let Some(x) = Xvfb::start() else { return };
    let d = temp_dir("resize");
    let mut v = View::start(&x, &d, &["--width", "640", "--height", "480", "--validate"]);
    for (w, h) in [(800u32, 500u32), (500, 700)] {
        v.act(
            "a resize",
            |v| v.xdotool(&["windowsize", "WIN", &w.to_string(), &h.to_string()]),
            |t| t["window"] == json!([w, h]) && t["image"] == json!([0, 0, w - 320, h]),
        );
    }
    // No window manager runs under Xvfb to iconify a window; unmapping
    // and mapping it is what minimising and restoring do to it.
    v.xdotool(&["windowunmap", "--sync", "WIN"]);
    std::thread::sleep(Duration::from_millis(500));
    v.act(
        "a frame after restoring",
        |v| v.xdotool(&["windowmap", "--sync", "WIN"]),
        |_| true,
    );
    v.settle(Duration::from_millis(300));
    let shot = v.screenshot();
    assert_eq!(shot.dimensions(), (500, 700));
    let t = v.last();
    assert_eq!(t["validation"], json!({"errors": 0, "warnings": 0}));
    let (status, err) = v.quit();
    assert!(status.success(), "{err}");
    assert!(err.contains("validation: 0 error(s), 0 warning(s)"), "{err}");
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn idle_window_uses_no_measurable_cpu() {
    let Some(x) = Xvfb::start() else { return };
    let d = temp_dir("idle");
    let mut v = View::start(&x, &d, &[]);
    // Idle means after the anti-aliased frame.
    v.wait_for("the anti-aliased frame", |t| t["antialiased"] == true);
    v.settle(Duration::from_secs(1));
    let (frames, c0) = (v.frames(), cpu_seconds(v.pid()));
    std::thread::sleep(Duration::from_secs(5));
    let used = cpu_seconds(v.pid()) - c0;
    assert_eq!(v.frames(), frames, "frames were drawn without input");
    assert!(used < 0.25, "{used:.2} s of CPU in 5 s idle (5% of a core is 0.25 s)");
    eprintln!("idle: {used:.3} s of CPU in 5 s");
    let (status, err) = v.quit();
    assert!(status.success(), "{err}");
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn a_scene_that_fails_to_load_keeps_the_built_in_one_and_quitting_reminds_of_discarded_edits() {
    let Some(x) = Xvfb::start() else { return };
    let d = temp_dir("unsaved");
    std::fs::write(d.join("broken.gltf"), "{ not json").unwrap();
    let mut v = View::start(&x, &d, &["broken.gltf", "--width", "800", "--height", "600"]);
    let t = v.last();
    assert_eq!(t["scene"], "default assembly");
    let message = t["message"].as_str().unwrap_or_default().to_owned();
    assert!(message.contains("broken.gltf"), "the error names the file: {message}");
    v.settle(Duration::from_millis(300));
    let size = image_size(&v.last());
    let (motor, at, _) = known_part(size, "motor_body");
    v.act(
        "a double click on the motor",
        |v| double_click(v, at),
        |t| t["selection"] == json!([motor]),
    );
    // A drag from the selected motor: an anchor edit.
    v.act(
        "an anchor drag",
        |v| {
            v.move_to(at[0], at[1]);
            v.xdotool(&["mousedown", "1"]);
            for k in 1..=6 {
                v.move_to(at[0] + 5 * k, at[1]);
            }
            v.xdotool(&["mouseup", "1"]);
        },
        |t| t["undo"] == 1,
    );
    let (status, err) = v.quit_discarding();
    assert!(status.success(), "{err}");
    let notes: Vec<&str> = err.lines().filter(|l| l.contains("unsaved")).collect();
    assert_eq!(notes.len(), 1, "one line about unsaved edits: {err}");
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn without_a_display_view_says_so_and_exits_1() {
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_projtex"))
        .arg("view")
        .env_remove("DISPLAY")
        .env_remove("WAYLAND_DISPLAY")
        .env_remove("WAYLAND_SOCKET")
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert_eq!(
        err.trim(),
        "no display: `projtex view` needs a window system; use `projtex render` for images"
    );
}

/// Frame rate and per-pass GPU times while orbiting (a right drag renders
/// every frame), with the panel hidden (image 1024×768) and shown. Not run
/// by default; the README's numbers come from:
/// `cargo test --release --test window -- --ignored frame_rate --nocapture`
#[test]
#[ignore]
fn frame_rate_while_orbiting() {
    let Some(x) = Xvfb::start() else { return };
    let d = temp_dir("fps");
    let mut scenes = vec![("built-in assembly".to_owned(), None)];
    if let Ok(m) = std::env::var("PROJTEX_MODELS") {
        let p = std::path::Path::new(&m).join("2CylinderEngine/2CylinderEngine.gltf");
        scenes.push(("2CylinderEngine".into(), Some(p.display().to_string())));
    }
    eprintln!("| scene | panel | image | FPS | gbuffer ms | enhance ms | display ms | ui ms |");
    eprintln!("|---|---|---|---|---|---|---|---|");
    for (name, path) in scenes {
        for panel in [false, true] {
            let mut args = vec!["--width", "1024", "--height", "768", "--samples", "1"];
            if let Some(p) = &path {
                args.insert(0, p);
            }
            let mut v = View::start(&x, &d, &args);
            if !panel {
                v.act("the panel hidden", |v| v.key("Tab"), |t| t["panel"] == false);
            }
            v.settle(Duration::from_millis(500));
            let size = image_size(&v.last());
            let (cx, cy) = (size[0] as f64 / 2.0, size[1] as f64 / 2.0);
            v.move_to(cx as u32, cy as u32);
            v.xdotool(&["mousedown", "3"]);
            let skip = v.frames();
            let t0 = std::time::Instant::now();
            let mut k = 0u32;
            while t0.elapsed() < Duration::from_secs(10) {
                let mut a: Vec<String> = Vec::new();
                for _ in 0..20 {
                    k += 1;
                    let t = k as f64 * 0.02;
                    a.extend(["mousemove", "--window", "WIN"].map(String::from));
                    a.push(((cx + 80.0 * t.cos()) as u32).to_string());
                    a.push(((cy + 80.0 * t.sin()) as u32).to_string());
                    a.extend(["sleep", "0.002"].map(String::from));
                }
                v.xdotool(&a.iter().map(String::as_str).collect::<Vec<_>>());
            }
            v.xdotool(&["mouseup", "3"]);
            let traces: Vec<Value> = {
                let n = v.frames();
                (skip..n).map(|i| v.trace(i)).collect()
            };
            let secs = t0.elapsed().as_secs_f64();
            let median = |f: &dyn Fn(&Value) -> Option<f64>| {
                let mut xs: Vec<f64> = traces.iter().filter_map(f).collect();
                xs.sort_by(f64::total_cmp);
                xs.get(xs.len() / 2).copied().unwrap_or(f64::NAN)
            };
            let pass = |n: &'static str| {
                move |t: &Value| t["passes"].as_array()?.iter().find(|p| p["name"] == n)?["gpu_ms"].as_f64()
            };
            eprintln!(
                "| {name} | {} | {}×{} | {:.1} | {:.1} | {:.1} | {:.1} | {:.1} |",
                if panel { "shown" } else { "hidden" },
                size[0],
                size[1],
                traces.len() as f64 / secs,
                median(&pass("gbuffer")),
                median(&pass("enhance")),
                median(&pass("display")),
                median(&|t: &Value| t["ui_ms"].as_f64()),
            );
            let (status, err) = v.quit();
            assert!(status.success(), "{err}");
        }
        // The same frame headless, as a baseline under the same load.
        let r = app::render(&RenderJob {
            scene: path.as_ref().map(Into::into),
            frames: 10,
            warmup: 2,
            ..RenderJob::new([1024, 768])
        })
        .unwrap();
        let ms = |n: &str| {
            r.passes
                .iter()
                .find(|p| p.name == n)
                .and_then(|p| p.gpu_ms)
                .unwrap_or(f64::NAN)
        };
        eprintln!(
            "| {name}, `projtex render` | – | 1024×768 | {:.1} | {:.1} | {:.1} | {:.1} | – |",
            1e3 / r.frame_ms,
            ms("gbuffer"),
            ms("enhance"),
            ms("display")
        );
    }
    std::fs::remove_dir_all(&d).ok();
}
