//! The `projtex` binary as a user runs it: defaults, JSON, and clear errors
//! (non-zero exit, the file or setting named, nothing already saved lost).

use std::process::Command;

use crate::common::{assert_clean_failure, models_dir, projtex, stderr, temp_dir};

#[test]
fn render_with_no_arguments_writes_the_default_scene() {
    let d = temp_dir("cli-default");
    let o = projtex(&d, &["render"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let img = image::open(d.join("projtex.png")).unwrap();
    assert_eq!((img.width(), img.height()), (1024, 768));
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn engine_json_reports_counts_passes_and_clean_validation() {
    let Some(models) = models_dir() else { return };
    let d = temp_dir("cli-engine");
    let engine = models.join("2CylinderEngine/2CylinderEngine.gltf");
    let o = projtex(
        &d,
        &[
            "render",
            engine.to_str().unwrap(),
            "--out",
            "engine.png",
            "--json",
            "--validate",
            "--width",
            "400",
            "--height",
            "300",
            // The fused enhancement's dispatches are what this looks at.
            "--samples",
            "1",
        ],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).expect("stdout is one JSON object");
    assert!(v["objects"].as_u64().unwrap() >= 60);
    for key in ["draws", "vertices", "triangles"] {
        assert!(v[key].as_u64().unwrap() > 0, "{key}");
    }
    assert_eq!(v["validation"]["errors"], 0);
    assert_eq!(v["validation"]["warnings"], 0);
    let passes: Vec<&str> = v["passes"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| p["name"].as_str().unwrap())
        .collect();
    // The display composite is folded into the enhancement's last dispatch.
    assert_eq!(passes, ["gbuffer", "enhance"]);
    for p in v["passes"].as_array().unwrap() {
        assert!(p["gpu_ms"].as_f64().unwrap() > 0.0);
    }
    let dispatches: Vec<(&str, f64)> = v["passes"][1]["dispatches"]
        .as_array()
        .expect("the enhancement times its dispatches")
        .iter()
        .map(|d| (d["name"].as_str().unwrap(), d["gpu_ms"].as_f64().unwrap()))
        .collect();
    assert_eq!(
        dispatches.iter().map(|d| d.0).collect::<Vec<_>>(),
        ["blur rows", "enhance+display"]
    );
    assert!(dispatches.iter().all(|d| d.1 > 0.0), "{dispatches:?}");
    assert!(d.join("engine.png").is_file());
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn style_errors_name_the_key_path_and_keep_the_old_output() {
    let d = temp_dir("cli-style");
    std::fs::write(d.join("projtex.png"), b"previous result").unwrap();
    let cases: &[(&str, &[&str])] = &[
        (
            r#"{"defaults": {"gradient": {"q": -2}}}"#,
            &["bad.json", "defaults.gradient.q"],
        ),
        (r#"{"defaults": {"gradient": {"f": 1.2}}}"#, &["defaults.gradient.f"]),
        (r#"{"defaults": {"gradient": {"p": 0}}}"#, &["defaults.gradient.p"]),
        (
            r#"{"objects": [{"name": "no_such_part"}]}"#,
            &["objects[0].name", "no_such_part"],
        ),
        (
            r#"{"enhance": {"edges": {"treshold": 1}}}"#,
            &["enhance.edges.treshold", "unknown field `treshold`"],
        ),
        (
            r#"{"objects": [{"index": 100000}]}"#,
            &["objects[0].index", "out of range"],
        ),
        ("{ not json", &["bad.json", "not valid JSON"]),
    ];
    for (text, needles) in cases {
        std::fs::write(d.join("bad.json"), text).unwrap();
        let o = projtex(&d, &["render", "--style", "bad.json"]);
        assert_clean_failure(&o, needles);
        assert_eq!(std::fs::read(d.join("projtex.png")).unwrap(), b"previous result");
    }
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn bad_scenes_and_settings_fail_clearly() {
    let d = temp_dir("cli-bad");
    std::fs::write(
        d.join("broken.gltf"),
        br#"{"asset": {"version": "2.0"}, "meshes": [{"primitives": [{"attributes": {"POSITION": 7}}]}]}"#,
    )
    .unwrap();
    assert_clean_failure(&projtex(&d, &["render", "broken.gltf"]), &["broken.gltf"]);
    assert_clean_failure(&projtex(&d, &["render", "missing.gltf"]), &["missing.gltf"]);
    assert_clean_failure(&projtex(&d, &["info", "broken.gltf"]), &["broken.gltf"]);
    assert_clean_failure(&projtex(&d, &["render", "--camera", "10,100"]), &["--camera"]);
    assert_clean_failure(&projtex(&d, &["render", "--width", "0"]), &["0"]);
    assert_clean_failure(
        &projtex(&d, &["render", "--device", "no-such-gpu"]),
        &["no-such-gpu", "available"],
    );
    assert_clean_failure(
        &projtex(&d, &["render", "--highlight", "9999"]),
        &["--highlight", "9999"],
    );
    assert!(!d.join("projtex.png").exists(), "nothing is written on failure");
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn missing_driver_gets_a_clear_message() {
    let d = temp_dir("cli-nodriver");
    let o = Command::new(env!("CARGO_BIN_EXE_projtex"))
        .arg("render")
        .current_dir(&d)
        .env("VK_ICD_FILENAMES", "/nonexistent/icd.json")
        .env("VK_DRIVER_FILES", "/nonexistent/icd.json")
        .output()
        .unwrap();
    assert_clean_failure(&o, &["no Vulkan driver found", "mesa-vulkan-drivers"]);
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn info_json_has_counts_and_bounds() {
    let d = temp_dir("cli-info");
    let o = projtex(&d, &["info", "--json"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let n = v["objects"].as_u64().unwrap();
    assert!(n >= 40);
    assert_eq!(v["per_object"].as_array().unwrap().len() as u64, n);
    assert!(v["per_object"][0]["obb"]["half_extents"].is_array());
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn accuracy_bench_reports_every_configuration() {
    let d = temp_dir("cli-bench-accuracy");
    let o = projtex(
        &d,
        &[
            "bench", "accuracy", "--json", "--width", "96", "--height", "72", "--frames", "1", "--csv", "acc.csv",
            "--plot", "acc.svg",
        ],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let rows = v["rows"].as_array().unwrap();
    // Every sample count on 2CylinderEngine, without and with the enhancement.
    let aa: Vec<&serde_json::Value> = rows.iter().filter(|r| r["group"] == "antialiasing").collect();
    assert_eq!(aa.len(), 2 * projtex::render::settings::SAMPLE_COUNTS.len());
    for r in &aa {
        assert!(r["silhouette_rms_255"].as_f64().unwrap() > 0.0, "{r}");
        assert!(
            r["configuration"].as_str().unwrap().starts_with("2CylinderEngine"),
            "{r}"
        );
    }
    assert_eq!(rows.iter().filter(|r| r["group"] == "projection").count(), 2);
    assert_eq!(rows.len(), 21 + aa.len());
    let default = &rows[0];
    assert!(default["max_error_255"].as_f64().unwrap() < 1.0, "{default}");
    assert!(default["frame_gpu_ms"].as_f64().unwrap() > 0.0);
    assert!(std::fs::read_to_string(d.join("acc.csv")).unwrap().lines().count() == rows.len() + 1);
    // The progress bar stays off a stderr that is not a terminal.
    assert!(!stderr(&o).contains('\r'), "{}", stderr(&o));
    let svg = std::fs::read_to_string(d.join("acc.svg")).unwrap();
    assert!(svg.starts_with("<svg") && svg.contains("max error (1/255)"), "{svg}");
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn bench_plots_are_svg_only() {
    let d = temp_dir("cli-bench-plot-png");
    for bench in ["accuracy", "overhead"] {
        let o = projtex(&d, &["bench", bench, "--plot", "plot.png"]);
        assert_clean_failure(&o, &["plot.png", "SVG"]);
    }
    assert!(!d.join("plot.png").exists());
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn bench_obb_reports_json_and_fails_clearly_when_empty() {
    let d = temp_dir("cli-bench-obb");
    let o = projtex(&d, &["bench", "obb", "--only", "no such group"]);
    assert_clean_failure(&o, &["nothing to measure", "no such group"]);
    // Generated parts only (no models folder), one of each kind: quick.
    let o = projtex(
        &d,
        &[
            "bench", "obb", "--json", "--models", "missing", "--shapes", "1", "--repeat", "1",
        ],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let groups = v["groups"].as_array().unwrap();
    assert_eq!(groups.last().unwrap()["group"], "all");
    assert_eq!(groups.last().unwrap()["objects"], 11);
    for g in groups {
        for m in g["methods"].as_array().unwrap() {
            let worst = m["worst_ratio"].as_f64().unwrap();
            assert!(worst >= 1.0 - 1e-9 && worst.is_finite(), "{m}");
        }
    }
    assert_eq!(v["goal"]["method"], "search");
    assert_eq!(v["notes"].as_array().unwrap().len(), 5, "one note per missing model");
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn overhead_report_redraws_from_a_saved_csv() {
    let d = temp_dir("overhead-from-csv");
    let saved = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/overhead.csv");
    let saved = saved.to_str().unwrap();
    let o = projtex(&d, &["bench", "overhead", "--from-csv", saved, "--plot", "o.svg"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let table = String::from_utf8_lossy(&o.stdout);
    assert!(table.contains("the run saved in") && table.contains("mdi"), "{table}");
    let svg = std::fs::read_to_string(d.join("o.svg")).unwrap();
    assert!(svg.starts_with("<svg") && svg.contains("ns per object"), "{svg}");
    std::fs::write(d.join("bad.csv"), "width,height\n1,2\n").unwrap();
    let o = projtex(&d, &["bench", "overhead", "--from-csv", "bad.csv"]);
    assert_clean_failure(&o, &["bad.csv", "line 2"]);
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn enhance_report_redraws_from_a_saved_csv() {
    let d = temp_dir("enhance-from-csv");
    let saved = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/enhance.csv");
    let o = projtex(
        &d,
        &[
            "bench",
            "enhance",
            "--from-csv",
            saved.to_str().unwrap(),
            "--plot",
            "e.svg",
        ],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let table = String::from_utf8_lossy(&o.stdout);
    assert!(table.contains("the run saved in") && table.contains("runs"), "{table}");
    let svg = std::fs::read_to_string(d.join("e.svg")).unwrap();
    assert!(svg.starts_with("<svg") && svg.contains("2CylinderEngine"), "{svg}");
    std::fs::write(d.join("bad.csv"), "scene,width\nx,1\n").unwrap();
    let o = projtex(&d, &["bench", "enhance", "--from-csv", "bad.csv"]);
    assert_clean_failure(&o, &["bad.csv", "line 2"]);
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn a_closed_pipe_ends_the_output_quietly() {
    use std::process::Stdio;
    let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_projtex"))
        .args(["info", "--json"])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // Read nothing: the reader is gone before the JSON is written.
    drop(child.stdout.take());
    let o = child.wait_with_output().unwrap();
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(!e.contains("panicked"), "{e}");
}

#[test]
fn bench_defaults_fails_clearly_without_models() {
    let d = temp_dir("cli-bench-defaults");
    let o = projtex(&d, &["bench", "defaults", "--models", "missing"]);
    assert_clean_failure(&o, &["no model could be loaded", "missing"]);
    std::fs::remove_dir_all(&d).ok();
}
