//! `projtex render --script` as a user runs it: a replay writes its
//! screenshots, styles and final frame validation-clean; a malformed script
//! fails naming the event; and the scripts in docs/scripts reproduce the
//! images docs/interaction.md shows.

use std::path::PathBuf;

use crate::common::{assert_clean_failure, projtex, stderr, temp_dir};

#[test]
fn a_script_replays_writes_its_outputs_and_is_validation_clean() {
    let d = temp_dir("script-ok");
    std::fs::write(
        d.join("s.json"),
        r#"{
          "viewport": [160, 120],
          "events": [
            {"type": "drag", "from": [0, 0], "to": [159, 119]},
            {"type": "screenshot"},
            {"type": "set", "gradient": {"q": 3, "f": 1}},
            {"type": "key", "key": "p"},
            {"type": "screenshot", "path": "shots/after.png", "overlay": true},
            {"type": "save_style", "path": "edited.json"}
          ]
        }"#,
    )
    .unwrap();
    std::fs::create_dir_all(d.join("shots")).unwrap();
    let o = projtex(
        &d,
        &[
            "render",
            "--script",
            "s.json",
            "--out",
            "final.png",
            "--validate",
            "--json",
        ],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!((v["width"].as_u64(), v["height"].as_u64()), (Some(160), Some(120)));
    assert_eq!(v["validation"]["errors"], 0);
    assert_eq!(v["validation"]["warnings"], 0);
    for f in ["final.png", "final-1.png", "shots/after.png"] {
        let img = image::open(d.join(f)).unwrap_or_else(|e| panic!("{f}: {e}"));
        assert_eq!((img.width(), img.height()), (160, 120), "{f}");
    }
    // The saved style has the edit of every object the box selected.
    let style = projtex::style::Style::load(&d.join("edited.json")).unwrap();
    let scene = projtex::scene::default_scene::default_scene();
    let r = style.resolve(&scene).unwrap();
    let edited = r
        .features
        .iter()
        .filter(|f| f.gradient.q == 3 && f.gradient.f == 1.0)
        .count();
    assert!(edited > 30, "{edited} objects edited");
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn malformed_scripts_name_the_event_and_keep_the_old_output() {
    let d = temp_dir("script-bad");
    std::fs::write(d.join("projtex.png"), b"previous result").unwrap();
    let cases: &[(&str, &[&str])] = &[
        (
            r#"{"events": [{"type": "click", "x": 1, "y": 1}, {"type": "mouse_move", "x": 3}]}"#,
            &["bad.json: events[1] (mouse_move): missing field `y`"],
        ),
        (
            r#"{"events": [{"type": "set", "gradient": {"q": 1.5}}]}"#,
            &["bad.json: events[0] (set): gradient.q"],
        ),
        (
            r#"{"events": [{"type": "select", "ids": [100000]}]}"#,
            &["bad.json: events[0] (select)", "100000", "out of range"],
        ),
        (
            r#"{"events": [{"type": "set", "gradient": {"q": 4}}]}"#,
            &["bad.json: events[0] (set): nothing is selected"],
        ),
        (
            r#"{"events": [{"type": "jump"}]}"#,
            &["events[0] (jump): unknown event type"],
        ),
        ("[1, 2", &["bad.json: (file): not valid JSON"]),
    ];
    for (text, needles) in cases {
        std::fs::write(d.join("bad.json"), text).unwrap();
        let o = projtex(
            &d,
            &["render", "--script", "bad.json", "--width", "64", "--height", "48"],
        );
        assert_clean_failure(&o, needles);
        assert_eq!(std::fs::read(d.join("projtex.png")).unwrap(), b"previous result");
    }
    std::fs::write(d.join("sized.json"), r#"{"viewport": [400, 300], "events": []}"#).unwrap();
    assert_clean_failure(
        &projtex(&d, &["render", "--script", "sized.json", "--width", "640"]),
        &["sized.json: viewport", "400×300", "640×300"],
    );
    assert_clean_failure(
        &projtex(&d, &["render", "--script", "missing.json"]),
        &["missing.json", "cannot read"],
    );
    std::fs::remove_dir_all(&d).ok();
}

fn docs() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("docs")
}

/// The share of pixels where some channel differs by more than 16 steps.
/// Rounding differences between CPUs (FMA contraction in lavapipe's
/// shaders, say) can flip pixels right at a band edge, so a few may
/// differ; a gesture that hits another object changes whole regions.
fn share_differing(a: &image::RgbaImage, b: &image::RgbaImage) -> f64 {
    assert_eq!(a.dimensions(), b.dimensions());
    let n = a
        .pixels()
        .zip(b.pixels())
        .filter(|(p, q)| (0..3).any(|c| (p.0[c] as i32 - q.0[c] as i32).abs() > 16))
        .count();
    n as f64 / (a.width() * a.height()) as f64
}

/// Every script in docs/scripts replays cleanly and reproduces the images
/// docs/interaction.md shows (up to pixels that rounding on another CPU
/// may flip).
#[test]
fn docs_scripts_reproduce_the_docs_images() {
    let d = temp_dir("script-docs");
    let mut scripts: Vec<PathBuf> = std::fs::read_dir(docs().join("scripts"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "json"))
        .collect();
    scripts.sort();
    assert!(scripts.len() >= 3, "{scripts:?}");
    for script in &scripts {
        let stem = script.file_stem().unwrap().to_str().unwrap();
        let out = format!("{stem}.png");
        let o = projtex(
            &d,
            &[
                "render",
                "--script",
                script.to_str().unwrap(),
                "--out",
                &out,
                "--validate",
            ],
        );
        assert!(o.status.success(), "{}: {}", script.display(), stderr(&o));
        assert!(
            stderr(&o).contains("validation: 0 error(s), 0 warning(s)"),
            "{}",
            stderr(&o)
        );
    }
    let mut compared = 0;
    for e in std::fs::read_dir(&d).unwrap() {
        let p = e.unwrap().path();
        if p.extension().is_some_and(|x| x == "png") {
            let name = p.file_name().unwrap();
            let committed = docs().join("interaction").join(name);
            let a = image::open(&p).unwrap().to_rgba8();
            let b = image::open(&committed)
                .unwrap_or_else(|e| panic!("{} is not in docs/interaction: {e}", committed.display()))
                .to_rgba8();
            let share = share_differing(&a, &b);
            assert!(
                share < 0.002,
                "{}: {:.2}% of the pixels differ from the committed image",
                name.to_string_lossy(),
                share * 100.0
            );
            compared += 1;
        }
    }
    assert!(compared >= 10, "{compared} images");
    std::fs::remove_dir_all(&d).ok();
}
