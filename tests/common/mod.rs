//! Helpers shared by the GPU and CLI tests.
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use projtex::app::RenderReport;
use projtex::gpu::ValidationLog;

/// The shared models folder: `$PROJTEX_MODELS`, else `../shared/models`
/// beside the checkout. Missing in CI is a failure; elsewhere the caller
/// skips with a message naming the folder.
pub fn models_dir() -> Option<PathBuf> {
    let dir = std::env::var_os("PROJTEX_MODELS")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../shared/models"));
    if dir.is_dir() {
        return Some(dir);
    }
    if std::env::var_os("CI").is_some() {
        panic!(
            "model folder {} is missing (set PROJTEX_MODELS); CI needs it",
            dir.display()
        );
    }
    eprintln!(
        "skipping: model folder {} not found (set PROJTEX_MODELS)",
        dir.display()
    );
    None
}

/// Fails on any validation error or warning, printing the messages.
pub fn assert_validation_clean(r: &RenderReport) {
    assert_log_clean(r.validation.as_ref().expect("tests render with validation on"));
}

/// The same for a log of a device the test made itself (read after the
/// device is dropped, so that leaks count).
pub fn assert_log_clean(log: &ValidationLog) {
    let (e, w) = (log.errors(), log.warnings());
    assert!(
        e == 0 && w == 0,
        "{e} validation error(s), {w} warning(s):\n{}",
        log.messages().join("\n")
    );
}

pub fn temp_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("projtex-test-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// The per-pixel comparison with the f64 reference; an object id whose
/// reconstructed point lies outside its object is a failure.
pub fn compare_with_reference(r: &RenderReport, delta: f64) -> projtex::accuracy::Comparison {
    let c = projtex::accuracy::compare_gbuffer(&r.reference_frame().expect("the G-buffer was read back"), delta);
    assert_eq!(c.misplaced_ids, 0, "pixels whose point lies outside their object's box");
    c
}

/// Runs the `projtex` binary in `dir`.
pub fn projtex(dir: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_projtex"))
        .args(args)
        .current_dir(dir)
        .output()
        .expect("the binary runs")
}

pub fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// A failure as a user should see it: non-zero exit, no panic, and each
/// needle in the message.
pub fn assert_clean_failure(o: &Output, needles: &[&str]) {
    let e = stderr(o);
    assert!(!o.status.success(), "expected failure; stderr: {e}");
    assert!(!e.contains("panicked"), "panicked: {e}");
    for n in needles {
        assert!(e.contains(n), "stderr lacks {n:?}: {e}");
    }
}

/// The arguments that make this test binary run the one test `name`, a
/// function of the module `module` (`module_path!()` there), alone: for a
/// test that needs a process of its own. Checks that the binary lists that
/// test, since a filter that matches nothing would run nothing and pass.
pub fn self_test_args(module: &str, name: &str) -> Vec<String> {
    // libtest names a test by its path without the crate (the binary).
    let path = match module.split_once("::") {
        Some((_, m)) => format!("{m}::{name}"),
        None => name.to_owned(),
    };
    let exe = std::env::current_exe().expect("the test binary's path");
    let list = Command::new(&exe)
        .args([path.as_str(), "--exact", "--list"])
        .output()
        .expect("the test binary lists its tests");
    let listed = String::from_utf8_lossy(&list.stdout);
    assert!(
        listed.lines().any(|l| l == format!("{path}: test")),
        "{} has no test {path}:\n{listed}",
        exe.display()
    );
    [path.as_str(), "--exact", "--nocapture", "--test-threads", "1"]
        .map(String::from)
        .to_vec()
}

/// Whether RenderDoc (its library and its Python module for the system
/// Python) is installed. CI installs it, so there a missing RenderDoc is a
/// failure; elsewhere the caller skips with the message printed here.
pub fn renderdoc_installed() -> bool {
    let module = Command::new("/usr/bin/python3")
        .args(["-c", "import renderdoc"])
        .output()
        .is_ok_and(|o| o.status.success());
    let library = Path::new("/usr/lib/librenderdoc.so").exists() || Path::new("/usr/lib64/librenderdoc.so").exists();
    if module && library {
        return true;
    }
    let what = "RenderDoc (Debian: renderdoccmd python3-renderdoc) is not installed";
    if std::env::var_os("CI").is_some() {
        panic!("{what}; CI needs it");
    }
    eprintln!("skipping: {what}");
    false
}

/// A capture as `scripts/check-capture.py` reads it after replaying it:
/// markers, draws, dispatches, API calls and named resources.
pub fn read_capture(path: &Path) -> serde_json::Value {
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("scripts/check-capture.py");
    let o = Command::new("/usr/bin/python3")
        .arg(script)
        .arg(path)
        .output()
        .expect("python3 runs");
    assert!(
        o.status.success(),
        "{}: the capture does not replay: {}",
        path.display(),
        String::from_utf8_lossy(&o.stderr)
    );
    serde_json::from_slice(&o.stdout).expect("the script prints JSON")
}
