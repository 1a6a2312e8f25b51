//! `--trace`: a Chrome trace-event timeline whose GPU spans (passes and
//! dispatches, from timestamps mapped through calibrated timestamps) lie
//! within their frame's CPU submit–wait span, on every frame.

use std::path::Path;

use serde_json::Value;

use crate::common::{models_dir, projtex, stderr, temp_dir};

/// One `X` event.
#[derive(Debug, Clone)]
struct Span {
    name: String,
    tid: u64,
    start: f64,
    end: f64,
    args: Value,
}

fn spans(trace: &Value) -> Vec<Span> {
    trace["traceEvents"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|e| e["ph"] == "X")
        .map(|e| Span {
            name: e["name"].as_str().unwrap().into(),
            tid: e["tid"].as_u64().unwrap(),
            start: e["ts"].as_f64().unwrap(),
            end: e["ts"].as_f64().unwrap() + e["dur"].as_f64().unwrap(),
            args: e["args"].clone(),
        })
        .collect()
}

fn read(path: &Path) -> Value {
    serde_json::from_slice(&std::fs::read(path).unwrap()).unwrap()
}

/// The GPU track's id: the thread named so.
fn gpu_tid(trace: &Value) -> u64 {
    trace["traceEvents"]
        .as_array()
        .unwrap()
        .iter()
        .find(|e| e["ph"] == "M" && e["args"]["name"] == "GPU queue")
        .expect("a GPU track")["tid"]
        .as_u64()
        .unwrap()
}

/// Every GPU span inside its frame's submit–wait span, every pass of
/// `--json` on the GPU track of every frame, and every dispatch inside its
/// pass. Returns the number of frames seen.
fn check_frames(trace: &Value, passes: &[&str]) -> usize {
    let all = spans(trace);
    let gpu = gpu_tid(trace);
    let cpu: Vec<&Span> = all.iter().filter(|s| s.tid != gpu).collect();
    let frames: std::collections::BTreeSet<u64> = all
        .iter()
        .filter(|s| s.tid == gpu)
        .map(|s| s.args["frame"].as_u64().unwrap())
        .collect();
    for &f in &frames {
        let find = |name: &str| {
            cpu.iter()
                .find(|s| s.name == name && s.args["frame"] == f)
                .unwrap_or_else(|| panic!("no CPU {name} span for frame {f}"))
        };
        let (submit, wait) = (find("submit"), find("wait"));
        assert!(submit.end <= wait.start + 1e-3, "submit before wait");
        let on_gpu: Vec<&Span> = all.iter().filter(|s| s.tid == gpu && s.args["frame"] == f).collect();
        for s in &on_gpu {
            assert!(
                s.start >= submit.start && s.end <= wait.end,
                "frame {f}: GPU {} [{}, {}] outside submit–wait [{}, {}]",
                s.name,
                s.start,
                s.end,
                submit.start,
                wait.end
            );
            if s.args["kind"] == "dispatch" {
                assert!(
                    on_gpu
                        .iter()
                        .any(|p| p.args["kind"] == "pass" && p.start <= s.start && s.end <= p.end),
                    "frame {f}: dispatch {} outside its pass",
                    s.name
                );
            }
        }
        let names: Vec<&str> = on_gpu
            .iter()
            .filter(|s| s.args["kind"] == "pass")
            .map(|s| s.name.as_str())
            .collect();
        assert_eq!(names, passes, "frame {f}: the passes on the GPU track");
        // record, submit and wait inside the frame's own span.
        let frame = cpu
            .iter()
            .find(|s| s.name == "frame" && s.start <= submit.start && wait.end <= s.end);
        assert!(
            frame.is_some(),
            "frame {f} has no span of its own around submit and wait"
        );
    }
    frames.len()
}

fn traced_render(name: &str, args: &[&str]) -> (Value, Value) {
    let d = temp_dir(&format!("trace-{name}"));
    let mut all = vec![
        "render", "--width", "160", "--height", "120", "--json", "--trace", "t.json",
    ];
    all.extend_from_slice(args);
    let o = projtex(&d, &all);
    assert!(o.status.success(), "{}", stderr(&o));
    let report: Value = serde_json::from_slice(&o.stdout).unwrap();
    (report, read(&d.join("t.json")))
}

fn pass_names(report: &Value) -> Vec<&str> {
    report["passes"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| p["name"].as_str().unwrap())
        .collect()
}

#[test]
fn gpu_spans_lie_within_their_frames_submit_and_wait_on_every_frame() {
    let (report, trace) = traced_render("builtin", &["--frames", "5", "--samples", "1"]);
    assert_eq!(check_frames(&trace, &pass_names(&report)), 5);
    let gpu_clock = trace["otherData"]["gpu_clock"].as_str().unwrap();
    assert!(gpu_clock.starts_with("VK_EXT_calibrated_timestamps"), "{gpu_clock}");
    assert_eq!(trace["otherData"]["clock"], "CLOCK_MONOTONIC");
    assert_eq!(trace["otherData"]["dropped_events"], 0);
    let names: Vec<String> = spans(&trace).into_iter().map(|s| s.name).collect();
    for cpu in [
        "load scene",
        "load style",
        "resolve style",
        "instance and device",
        "renderer setup",
        "geometry upload",
        "pipelines",
        "record",
        "submit",
        "wait",
        "read-back",
        "png encode and write",
    ] {
        assert!(names.iter().any(|n| n == cpu), "no {cpu} span in {names:?}");
    }
}

#[test]
fn a_model_with_indirect_draws_has_its_load_steps_and_gpu_spans() {
    let Some(models) = models_dir() else { return };
    let engine = models.join("2CylinderEngine/2CylinderEngine.gltf");
    let (report, trace) = traced_render(
        "engine",
        &[
            "--frames",
            "3",
            "--objects-via",
            "indirect",
            "--segment",
            "components",
            engine.to_str().unwrap(),
        ],
    );
    assert_eq!(check_frames(&trace, &pass_names(&report)), 3);
    let all = spans(&trace);
    let count = |name: &str| all.iter().filter(|s| s.name == name).count();
    assert_eq!(count("segment"), 1);
    // One box fitted per loaded object (segments get theirs from the split).
    assert!(count("obb") >= 1);
}

#[test]
fn benches_write_traces_with_a_span_per_configuration() {
    let d = temp_dir("trace-bench");
    let o = projtex(
        &d,
        &[
            "bench",
            "draws",
            "--objects",
            "10",
            "--triangles",
            "2000",
            "--frames",
            "1",
            "--width",
            "64",
            "--height",
            "48",
            "--trace",
            "draws.json",
        ],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let trace = read(&d.join("draws.json"));
    let names: Vec<String> = spans(&trace).into_iter().map(|s| s.name).collect();
    for way in ["push, 10 objects", "indirect, 10 objects"] {
        assert!(names.iter().any(|n| n == way), "no {way} span");
    }
    assert!(names.iter().any(|n| n == "gbuffer"), "no GPU pass");
    let o = projtex(
        &d,
        &[
            "bench",
            "overhead",
            "--objects",
            "10",
            "--triangles",
            "2000",
            "--sizes",
            "64x48",
            "--cell-seconds",
            "0.05",
            "--min-frames",
            "2",
            "--max-frames",
            "2",
            "--trace",
            "overhead.json",
        ],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let trace = read(&d.join("overhead.json"));
    let gpu = gpu_tid(&trace);
    let all = spans(&trace);
    assert!(
        all.iter().any(|s| s.tid == gpu && s.name == "draws"),
        "no GPU draws span"
    );
    // Every GPU span inside its frame's submit–wait, as for renders.
    for s in all.iter().filter(|s| s.tid == gpu) {
        let f = &s.args["frame"];
        let submit = all
            .iter()
            .find(|c| c.name == "submit" && &c.args["frame"] == f)
            .unwrap();
        let wait = all.iter().find(|c| c.name == "wait" && &c.args["frame"] == f).unwrap();
        assert!(s.start >= submit.start && s.end <= wait.end, "{s:?}");
    }
}

#[test]
fn without_trace_nothing_is_written_and_a_bad_target_is_refused_first() {
    let d = temp_dir("trace-off");
    let o = projtex(&d, &["render", "--width", "32", "--height", "32"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let files: Vec<_> = std::fs::read_dir(&d).unwrap().map(|e| e.unwrap().file_name()).collect();
    assert_eq!(files, ["projtex.png"]);
    std::fs::create_dir(d.join("dir.json")).unwrap();
    let o = projtex(
        &d,
        &[
            "render", "--width", "32", "--height", "32", "--out", "b.png", "--trace", "dir.json",
        ],
    );
    crate::common::assert_clean_failure(&o, &["--trace dir.json", "not a regular file"]);
    assert!(!d.join("b.png").exists());
}
