//! What the window holds, counted exactly: a long drag, a resize and
//! repeated edits leave the counts as the warm-up left them.

use super::*;

/// What the window holds, counted by its owners (see `status::Resources`).
fn resources(t: &Value) -> [u64; 4] {
    ["vk_objects", "gpu_allocations", "gpu_bytes", "egui_textures"]
        .map(|k| t[k].as_u64().unwrap_or_else(|| panic!("the trace counts {k}: {t}")))
}

/// egui's mesh buffers grow to the largest mesh drawn and stay: a longer
/// status line after the warm-up adds a few vertices (20 bytes each), a
/// leak adds without bound. Allowed: 16 KiB over the warm-up's.
fn ui_bytes_bounded(t: &Value, warm: &Value) {
    let (now, then) = (t["ui_bytes"].as_u64().unwrap(), warm["ui_bytes"].as_u64().unwrap());
    assert!(
        now <= then + (16 << 10),
        "UI bytes {now}, {then} after the warm-up: {t}"
    );
}

/// A long drag, a resize and repeated edits leave the Vulkan objects, GPU
/// allocations, the renderer's bytes and egui textures exactly as they were
/// after the warm-up, and egui's mesh bytes within a bound; RSS is printed, never compared (the driver's own allocations
/// move it by megabytes).
#[test]
fn a_long_drag_a_resize_and_edits_leave_every_resource_count_as_it_was() {
    let Some(x) = Xvfb::start() else { return };
    let d = temp_dir("drag");
    // Small, so that 2,000 frames with validation take a minute or less.
    // One sample per pixel: no anti-aliased frame of its own comes and goes
    // with idleness, so every count is the live renderer's and the window's.
    let args = ["--width", "800", "--height", "600", "--samples", "1", "--validate"];
    let mut v = View::start(&x, &d, &args);
    let settled = |v: &mut View<'_>| {
        v.settle(Duration::from_millis(300));
        v.wait_for("the deletion queue drained", |t| t["retired_pending"] == 0)
    };
    // Repeated edits: f typed for the motor ten times, each one edit; the
    // first may fill what later ones reuse.
    v.settle(Duration::from_millis(300));
    select_motor(&mut v);
    let f = widget_at(&v, "f");
    v.act("f typed", |v| type_into(v, f, "1"), |t| t["undo"] == 1);
    let first_trace = settled(&mut v);
    let first = resources(&first_trace);
    for n in 2..=10u64 {
        let text = if n % 2 == 1 { "1" } else { "0.5" };
        v.act("f typed", |v| type_into(v, f, text), |t| t["undo"].as_u64() == Some(n));
    }
    let t = settled(&mut v);
    assert_eq!(resources(&t), first, "ten edits: {t}");
    ui_bytes_bounded(&t, &first_trace);
    v.act(
        "nothing selected",
        |v| double_click(v, [2, 2]),
        |t| t["selection"] == json!([]),
    );
    let w = v.window.clone();
    v.act("the panel hidden", |v| v.key("Tab"), |t| t["panel"] == false);
    v.act(
        "a small window",
        |v| v.xdotool(&["windowsize", &w, "400", "240"]),
        |t| t["window"] == json!([400, 240]),
    );
    let frames = |v: &View<'_>| v.last()["scene_frames"].as_u64().unwrap();
    let start = frames(&v);
    let (cx, cy) = (200.0f64, 120.0f64);
    v.move_to(cx as u32, cy as u32);
    v.xdotool(&["mousedown", "3"]);
    let mut at_300 = None;
    let mut k = 0u32;
    // Right drag (orbit) around a circle: every move is a camera move.
    while frames(&v) < start + 2000 {
        let mut args: Vec<String> = Vec::new();
        for _ in 0..25 {
            k += 1;
            let a = k as f64 * 0.05;
            let (px, py) = (cx + 50.0 * a.cos(), cy + 50.0 * a.sin());
            args.extend(["mousemove", "--window", "WIN"].map(String::from));
            args.push((px as u32).to_string());
            args.push((py as u32).to_string());
            args.extend(["sleep", "0.004"].map(String::from));
        }
        v.xdotool(&args.iter().map(String::as_str).collect::<Vec<_>>());
        if at_300.is_none() && frames(&v) >= start + 300 {
            let t = v.last();
            at_300 = Some((resources(&t), t["rss_kb"].as_u64().unwrap()));
        }
        assert!(k < 400_000, "2,000 frames never came");
    }
    let t = v.last();
    let (warm, rss_warm) = at_300.expect("frame 300 came before frame 2,000");
    assert_eq!(resources(&t), warm, "frame 2,000 against frame 300: {t}");
    v.xdotool(&["mouseup", "3"]);
    eprintln!(
        "RSS: {rss_warm} kB at frame 300, {} kB at frame 2,000 (reported, not compared)",
        t["rss_kb"]
    );

    // A resize there and back: the targets are made again, the old ones go.
    for (ww, hh) in [("520", "300"), ("400", "240")] {
        v.act(
            "a resize",
            |v| v.xdotool(&["windowsize", &w, ww, hh]),
            |t| t["window"] == json!([ww.parse::<u32>().unwrap(), hh.parse::<u32>().unwrap()]),
        );
    }
    let t = settled(&mut v);
    assert_eq!(resources(&t), warm, "after the resize: {t}");
    ui_bytes_bounded(&t, &first_trace);
    // The prompt needs more room than 400×240 gives it.
    v.act(
        "a larger window",
        |v| v.xdotool(&["windowsize", &w, "800", "600"]),
        |t| t["window"] == json!([800, 600]),
    );
    let (status, err) = v.quit_discarding();
    assert!(status.success(), "{err}");
    assert!(err.contains("validation: 0 error(s), 0 warning(s)"), "{err}");
    std::fs::remove_dir_all(&d).ok();
}

/// A resize to a size whose frame does not fit in the GPU memory free is
/// refused: the window says so, keeps rendering at its previous size and
/// runs on; a size that fits is taken again after it.
#[test]
fn a_resize_beyond_free_memory_keeps_the_previous_size() {
    let Some(x) = Xvfb::start() else { return };
    let d = temp_dir("over-budget");
    let args = ["--width", "640", "--height", "480", "--validate"];
    // What the window holds at rest, without a limit.
    let mut v = View::start(&x, &d, &args);
    let rest = v.wait_for("the anti-aliased frame", |t| t["antialiased"] == true)["gpu_bytes"]
        .as_u64()
        .unwrap();
    let _ = v.quit();
    // Room for a frame of 480×500 at one sample (about 9 MB), not for
    // one of 1280×1200 (about 58 MB).
    let limit = (rest + (16 << 20)).to_string();
    let mut v = View::start_with_env(&x, &d, &args, &[("PROJTEX_MEMORY_LIMIT", &limit)]);
    v.wait_for("the anti-aliased frame", |t| t["antialiased"] == true);
    let t = v.act(
        "a resize too large",
        |v| v.xdotool(&["windowsize", "WIN", "1600", "1200"]),
        |t| t["window"] == json!([1600, 1200]),
    );
    assert_eq!(t["extent"], json!([320, 480]), "the previous size stays: {t}");
    // The message shows from the next frame on (the panel was drawn
    // before the resize was tried); a pointer move draws one.
    let t = v.act(
        "a frame after the refusal",
        |v| v.move_to(100, 100),
        |t| !t["message"].is_null(),
    );
    assert_eq!(t["extent"], json!([320, 480]), "the previous size stays: {t}");
    let message = t["message"].as_str().unwrap_or_default().to_owned();
    for needle in [
        "kept 320×480",
        "a 1280×1200 frame",
        "needs",
        "free (PROJTEX_MEMORY_LIMIT)",
    ] {
        assert!(
            message.contains(needle),
            "the message lacks {needle:?}: {}",
            t["message"]
        );
    }
    let t = v.act(
        "a resize that fits",
        |v| v.xdotool(&["windowsize", "WIN", "800", "500"]),
        |t| t["window"] == json!([800, 500]),
    );
    assert_eq!(t["extent"], json!([480, 500]), "{t}");
    assert_eq!(t["validation"], json!({"errors": 0, "warnings": 0}));
    let (status, err) = v.quit();
    assert!(status.success(), "{err}");
    std::fs::remove_dir_all(&d).ok();
}
