//! `render --capture`: RenderDoc captures of a headless frame, opened and
//! replayed with RenderDoc's Python module (`scripts/check-capture.py`):
//! every pass, dispatch and object draw labelled, one draw action per
//! `--json` draw, one vkCmdPushConstants per object on the push path, the
//! indirect draws on the other, and every image named.

use serde_json::Value;

use crate::common::{models_dir, projtex, read_capture, renderdoc_installed, stderr, temp_dir};

/// Renders with `--capture` (and validation), and returns the `--json`
/// report and the capture as the script reads it.
fn captured(name: &str, extra: &[&str]) -> (Value, Value) {
    let d = temp_dir(&format!("capture-{name}"));
    let mut args = vec![
        "render",
        "--width",
        "160",
        "--height",
        "120",
        "--samples",
        "1",
        "--validate",
        "--json",
        "--capture",
        "frame.rdc",
    ];
    args.extend_from_slice(extra);
    let o = projtex(&d, &args);
    assert!(o.status.success(), "{}", stderr(&o));
    let report: Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(report["validation"]["errors"], 0, "{}", stderr(&o));
    assert_eq!(report["validation"]["warnings"], 0, "{}", stderr(&o));
    // RenderDoc wrote beside it under a hidden name, renamed into place.
    let mut left: Vec<String> = std::fs::read_dir(&d)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    left.sort();
    assert_eq!(left, ["frame.rdc", "projtex.png"]);
    (report, read_capture(&d.join("frame.rdc")))
}

fn names(v: &Value) -> Vec<&str> {
    v.as_array().unwrap().iter().map(|s| s.as_str().unwrap()).collect()
}

/// What every capture of a frame holds, whichever way objects are fed.
fn check_passes_and_images(report: &Value, capture: &Value) {
    let markers = names(&capture["markers"]);
    for pass in ["gbuffer", "enhance"] {
        assert!(markers.contains(&pass), "no {pass} marker in {markers:?}");
    }
    // Each dispatch inside a labelled pass, under its own label.
    let dispatches = capture["dispatches"].as_array().unwrap();
    assert!(!dispatches.is_empty());
    for d in dispatches {
        assert_eq!(d["path"].as_array().unwrap().len(), 2, "dispatch not labelled: {d}");
    }
    let textures = names(&capture["textures"]);
    for image in names(&report["images"]) {
        assert!(
            textures.contains(&image),
            "image {image} is not named in the capture: {textures:?}"
        );
    }
    assert!(
        !textures.iter().any(|t| t.starts_with("2D Image")),
        "an unnamed image: {textures:?}"
    );
}

fn check_push(report: &Value, capture: &Value) {
    let draws = capture["draws"].as_array().unwrap();
    assert_eq!(
        draws.len() as u64,
        report["draws"].as_u64().unwrap(),
        "draw actions against --json draws"
    );
    for d in draws {
        let path = d["path"].as_array().unwrap();
        assert_eq!(path.len(), 2, "draw not under gbuffer/OBJECT: {d}");
        assert_eq!(path[0], "gbuffer");
        assert!(d["indexed"].as_bool().unwrap() && !d["indirect"].as_bool().unwrap());
    }
    let objects = report["objects"].as_u64().unwrap();
    let pushed: u64 = draws.iter().map(|d| d["push_constants"].as_u64().unwrap()).sum();
    assert_eq!(pushed, objects, "push constants before the G-buffer draws");
    // One label region per object, under the G-buffer pass.
    let regions = names(&capture["markers"])
        .iter()
        .filter(|m| m.starts_with("gbuffer/"))
        .count();
    assert_eq!(regions as u64, objects, "object labels");
    check_passes_and_images(report, capture);
}

#[test]
fn a_push_frame_replays_with_labels_one_push_per_object_and_named_images() {
    if !renderdoc_installed() {
        return;
    }
    let (report, capture) = captured("push", &["--objects-via", "push"]);
    check_push(&report, &capture);
    assert_eq!(report["objects"], 72);
}

#[test]
fn the_engine_frame_replays_with_one_draw_action_per_draw() {
    let Some(models) = models_dir() else { return };
    if !renderdoc_installed() {
        return;
    }
    let engine = models.join("2CylinderEngine/2CylinderEngine.gltf");
    let (report, capture) = captured("engine", &["--objects-via", "push", engine.to_str().unwrap()]);
    check_push(&report, &capture);
}

#[test]
fn an_indirect_frame_replays_with_its_indirect_draws() {
    if !renderdoc_installed() {
        return;
    }
    let (report, capture) = captured("indirect", &["--objects-via", "indirect"]);
    let draws = capture["draws"].as_array().unwrap();
    // RenderDoc lists each draw of a multi-draw as an action of its own.
    assert_eq!(draws.len() as u64, report["draws"].as_u64().unwrap());
    for d in draws {
        assert_eq!(d["indirect"], true, "{d}");
        // gbuffer / the shading model's label / the indirect call.
        assert_eq!(d["path"][0], "gbuffer", "{d}");
        assert_eq!(d["path"][1], "gradient", "{d}");
        // The records are in a buffer: no push constants per object.
        assert_eq!(d["push_constants"], 0, "{d}");
    }
    // One indirect call for the one shading model in use.
    assert_eq!(capture["chunks"]["vkCmdDrawIndexedIndirect"], 1);
    check_passes_and_images(&report, &capture);
}

#[test]
fn a_capture_never_replaces_what_is_not_a_regular_file() {
    let d = temp_dir("capture-fifo");
    let fifo = d.join("pipe.rdc");
    assert!(std::process::Command::new("mkfifo")
        .arg(&fifo)
        .status()
        .unwrap()
        .success());
    let o = projtex(
        &d,
        &["render", "--width", "32", "--height", "32", "--capture", "pipe.rdc"],
    );
    crate::common::assert_clean_failure(&o, &["--capture pipe.rdc", "not a regular file"]);
    assert!(!d.join("projtex.png").exists(), "refused before rendering");
}

/// With the library hidden (a mount namespace binds /dev/null over it),
/// `--capture` says how to install RenderDoc and how to run under
/// renderdoccmd. Needs the right to make a mount namespace (root); skips
/// with a message without it.
#[test]
fn without_renderdoc_the_message_says_how_to_get_it() {
    let library = ["/usr/lib/librenderdoc.so", "/usr/lib64/librenderdoc.so"]
        .into_iter()
        .find(|p| std::path::Path::new(p).exists());
    let d = temp_dir("capture-missing");
    let exe = env!("CARGO_BIN_EXE_projtex");
    let script = match library {
        Some(l) => format!("mount --bind /dev/null {l} && exec {exe} render --width 32 --height 32 --capture x.rdc"),
        None => format!("exec {exe} render --width 32 --height 32 --capture x.rdc"),
    };
    let o = std::process::Command::new("unshare")
        .args(["-m", "sh", "-c", &script])
        .current_dir(&d)
        .output()
        .unwrap();
    let err = stderr(&o);
    if library.is_some() && (err.contains("unshare:") || err.contains("mount:")) {
        eprintln!("skipping: cannot hide RenderDoc in a mount namespace here: {err}");
        return;
    }
    crate::common::assert_clean_failure(
        &o,
        &[
            "--capture x.rdc",
            "RenderDoc is not installed",
            "apt install renderdoccmd",
            "renderdoccmd capture",
        ],
    );
    assert!(!d.join("projtex.png").exists(), "refused before rendering");
}
