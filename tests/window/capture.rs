//! F12 (or the panel's Capture button) in the window writes a RenderDoc capture of a full scene frame (the
//! G-buffer, the enhancement and the ui, not the idle ui-only re-present),
//! and `view --trace` records CPU and GPU spans until the window exits.

use super::*;
use crate::common::{read_capture, renderdoc_installed};

#[test]
fn f12_captures_a_full_scene_frame_and_the_trace_records_until_exit() {
    let Some(x) = Xvfb::start() else { return };
    if !renderdoc_installed() {
        return;
    }
    let d = temp_dir("capture");
    let args = [
        "--width",
        "640",
        "--height",
        "480",
        "--samples",
        "1",
        "--capture",
        "w.rdc",
        "--trace",
        "v.json",
    ];
    let mut v = View::start(&x, &d, &args);
    // Idle first: the next frame would only re-present the last image.
    v.settle(Duration::from_millis(400));
    let captured = |name: &'static str| {
        move |t: &Value| {
            t["message"]
                .as_str()
                .is_some_and(|m| m.starts_with("captured") && m.ends_with(name))
        }
    };
    v.act("F12", |v| v.key("F12"), captured("w.rdc"));
    // The panel's button does what F12 does.
    v.act("Capture", |v| v.click_widget("capture"), captured("w-2.rdc"));
    let (status, err) = v.quit();
    assert!(status.success(), "{err}");
    assert!(err.contains("wrote v.json"), "{err}");

    for file in ["w.rdc", "w-2.rdc"] {
        let c = read_capture(&d.join(file));
        let markers: Vec<&str> = c["markers"]
            .as_array()
            .unwrap()
            .iter()
            .map(|m| m.as_str().unwrap())
            .collect();
        for pass in ["gbuffer", "enhance", "ui"] {
            assert!(markers.contains(&pass), "{file}: no {pass} pass in {markers:?}");
        }
        let draws = c["draws"].as_array().unwrap();
        let scene: Vec<&Value> = draws.iter().filter(|d| d["path"][0] == "gbuffer").collect();
        // The built-in assembly: 72 objects, one draw and one push each,
        // each under its object's label.
        assert_eq!(scene.len(), 72, "{file}");
        assert!(scene
            .iter()
            .all(|d| d["path"].as_array().unwrap().len() == 2 && d["push_constants"] == 1));
        assert!(draws.iter().any(|d| d["path"][0] == "ui"), "{file}: no ui draws");
        assert_eq!(c["chunks"]["vkQueuePresentKHR"], 1, "{file}: one presented frame");
    }

    let trace: Value = serde_json::from_slice(&std::fs::read(d.join("v.json")).unwrap()).unwrap();
    let names: Vec<&str> = trace["traceEvents"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|e| e["ph"] == "X")
        .map(|e| e["name"].as_str().unwrap())
        .collect();
    for span in [
        "window frame",
        "acquire",
        "record ui",
        "present",
        "gbuffer",
        "ui",
        "capture start",
        "capture end",
    ] {
        assert!(names.contains(&span), "no {span} span in the window's trace");
    }
}
