//! `--segment` end to end: the engine merged into one mesh comes apart
//! into its parts again, and segments are objects the CLI, the JSON and
//! styles see.

use projtex::bench::segment::{engine_recovery, GOAL_RECOVERED};

use crate::common::{assert_clean_failure, models_dir, projtex, stderr, temp_dir};

/// The engine's 67 parts merged into one mesh and segmented by
/// `components`. The goal is 90 % recovered exactly; measured: 58 of 67
/// (86.6 %). What keeps the rest: four pairs of parts touching at exactly
/// coincident vertices (body_2/body_4 share 42 welded vertices,
/// body_16/body_17 56 in each of two instances, body_3/body_8 6), which no
/// welding tolerance separates, and body_6, one node made of four separate
/// pieces. The assertion holds the measured figure so a regression fails.
#[test]
fn engine_parts_come_back_from_one_mesh() {
    let Some(dir) = models_dir() else { return };
    let r = engine_recovery(&dir).expect("the engine loads");
    let c = &r[0];
    assert_eq!((c.mode.as_str(), c.parts), ("components", 67));
    assert!(c.recovered >= 58, "{c:?}");
    assert!(c.recovered_share >= 0.86 && GOAL_RECOVERED == 0.9, "{c:?}");
    assert!(c.merged <= 8 && c.split <= 1, "{c:?}");
    // Smooth regions split every part: each has a sharp edge somewhere.
    assert!(r[1].segments > 10_000, "{:?}", r[1]);
}

#[test]
fn segments_are_objects_for_the_cli_json_and_styles() {
    let Some(models) = models_dir() else { return };
    let car = models.join("ToyCar/ToyCar.gltf");
    let car = car.to_str().unwrap();
    let dir = temp_dir("segment-cli");
    let style = dir.join("pick.json");
    std::fs::write(&style, r#"{"objects": [{"name": "ToyCar#3"}]}"#).unwrap();
    let style = style.to_str().unwrap();
    let size = ["--width", "160", "--height", "120"];
    let mut args = vec![
        "render",
        car,
        "--segment",
        "components",
        "--json",
        "--validate",
        "--style",
        style,
    ];
    args.extend(size);
    let o = projtex(&dir, &args);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).expect("one JSON object");
    assert_eq!(v["objects"], 50);
    let s = &v["segmentation"];
    assert_eq!(s["mode"], "components");
    assert_eq!(
        (s["objects_before"].as_u64(), s["split_objects"].as_u64()),
        (Some(3), Some(2))
    );
    assert_eq!(s["segments_made"], 49);
    assert!(s["total_ms"].as_f64().unwrap() > 0.0);
    assert_eq!(v["validation"]["errors"], 0);
    // Costs nothing in the frame: the same images and passes as without.
    let mut unsegmented = vec!["render", car, "--json"];
    unsegmented.extend(size);
    let o = projtex(&dir, &unsegmented);
    assert!(o.status.success(), "{}", stderr(&o));
    let u: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(u["images"], v["images"]);
    let names = |j: &serde_json::Value| -> Vec<serde_json::Value> {
        j["passes"]
            .as_array()
            .unwrap()
            .iter()
            .map(|p| p["name"].clone())
            .collect()
    };
    assert_eq!(names(&u), names(&v));
    assert!(u["segmentation"].is_null());
    // Without segmentation the segment's name is unknown.
    let mut plain = vec!["render", car, "--style", style];
    plain.extend(size);
    assert_clean_failure(&projtex(&dir, &plain), &["ToyCar#3", "no object named"]);
    // `info` shows the same objects; the fabric stays whole with its name.
    let o = projtex(&dir, &["info", car, "--segment", "components", "--json"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let names: Vec<&str> = v["per_object"]
        .as_array()
        .unwrap()
        .iter()
        .map(|o| o["name"].as_str().unwrap())
        .collect();
    assert_eq!(names.len(), 50);
    assert_eq!(names[0], "ToyCar#0");
    assert!(names.contains(&"Fabric") && names.contains(&"Glass#1"), "{names:?}");
    // Unsegmented JSON says so.
    let o = projtex(&dir, &["info", car, "--json"]);
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert!(v["segmentation"].is_null());
}

#[test]
fn segment_flag_works_on_the_built_in_assembly_and_rejects_bad_values() {
    let dir = temp_dir("segment-flag");
    let o = projtex(&dir, &["info", "--segment", "angle=30", "--json"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let s = &v["segmentation"];
    assert!(s["objects_after"].as_u64() > s["objects_before"].as_u64(), "{s}");
    assert_eq!(v["objects"], s["objects_after"]);
    assert_clean_failure(
        &projtex(&dir, &["info", "--segment", "angle=400"]),
        &["angle=400", "[0, 180]"],
    );
    assert_clean_failure(
        &projtex(&dir, &["render", "--segment", "parts"]),
        &["components", "angle=DEG"],
    );
}
