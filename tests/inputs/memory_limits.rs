//! Memory checked before allocation: `projtex` under `ulimit -v` at
//! several levels (rendering the built-in scene, a large frame, a model,
//! and loading the Draco gearbox) either succeeds or exits 1 with a message,
//! never with a signal or a panic; and a frame beyond what is free is
//! refused with its size and the memory it needs.

use std::os::unix::process::ExitStatusExt;
use std::process::Command;

use crate::common::{self, assert_clean_failure, temp_dir};

/// Address-space limits in MiB for rendering, from too little to plenty.
const RENDER_MIB: &[u64] = &[128, 384, 640, 896, 1152, 2048, 4096];
/// For loading a model without a device. Below about 22 MiB the dynamic
/// loader cannot map projtex's libraries: it exits 127 before projtex runs.
const LOAD_MIB: &[u64] = &[32, 48, 72, 96, 128, 256];

/// Runs `projtex ARGS` under `ulimit -v`; returns whether it succeeded.
fn run_limited(dir: &std::path::Path, mib: u64, args: &[&str]) -> bool {
    let o = Command::new("bash")
        .arg("-c")
        .arg(format!("ulimit -v {} && exec \"$0\" \"$@\"", mib << 10))
        .arg(env!("CARGO_BIN_EXE_projtex"))
        .args(args)
        .current_dir(dir)
        .env("RUST_BACKTRACE", "0")
        .output()
        .expect("bash runs");
    let e = common::stderr(&o);
    let what = format!("ulimit -v {mib} MiB, projtex {}", args.join(" "));
    assert!(
        o.status.signal().is_none(),
        "{what}: killed by signal {:?}: {e}",
        o.status.signal()
    );
    assert!(!e.contains("panicked"), "{what}: panicked: {e}");
    match o.status.code() {
        Some(0) => true,
        Some(1) => {
            assert!(e.contains("error:"), "{what}: exit 1 without a message: {e}");
            false
        }
        c => panic!("{what}: exit {c:?}: {e}"),
    }
}

#[test]
fn no_address_space_limit_gives_a_signal_or_a_panic() {
    let d = temp_dir("ulimit");
    let mut runs: Vec<(&str, &[u64], Vec<String>)> = vec![
        (
            "the built-in scene",
            RENDER_MIB,
            vec!["render".into(), "--out".into(), "a.png".into()],
        ),
        (
            "a 2048×2048 frame",
            RENDER_MIB,
            ["render", "--width", "2048", "--height", "2048", "--out", "b.png"]
                .map(String::from)
                .to_vec(),
        ),
    ];
    if let Some(m) = common::models_dir() {
        let engine = m.join("2CylinderEngine/2CylinderEngine.gltf").display().to_string();
        let gearbox = m.join("GearboxAssy-draco/GearboxAssy.gltf").display().to_string();
        let hospital = m.join("WestRiverSideHospital/electrical.gltf").display().to_string();
        runs.push((
            "2CylinderEngine",
            RENDER_MIB,
            vec!["render".into(), engine.clone(), "--out".into(), "c.png".into()],
        ));
        runs.push(("loading 2CylinderEngine", LOAD_MIB, vec!["info".into(), engine]));
        runs.push(("loading the Draco gearbox", LOAD_MIB, vec!["info".into(), gearbox]));
        runs.push(("loading the hospital", LOAD_MIB, vec!["info".into(), hospital]));
    }
    for (what, levels, args) in &runs {
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        let ok: Vec<bool> = levels.iter().map(|&mib| run_limited(&d, mib, &args)).collect();
        eprintln!("{what}: {:?}", levels.iter().zip(&ok).collect::<Vec<_>>());
        // The levels span both outcomes: too little refuses, plenty works.
        assert!(!ok[0], "{what} ran in {} MiB", levels[0]);
        assert!(ok[ok.len() - 1], "{what} failed in {} MiB", levels[levels.len() - 1]);
    }
    std::fs::remove_dir_all(&d).ok();
}

/// `projtex render` at `width`×`height` with 64 MB of GPU memory free.
fn render_in_64_mb(dir: &std::path::Path, width: &str, height: &str) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_projtex"))
        .args(["render", "--width", width, "--height", height, "--out", "x.png"])
        .current_dir(dir)
        .env("PROJTEX_MEMORY_LIMIT", "64M")
        .output()
        .unwrap()
}

#[test]
fn a_frame_beyond_free_memory_is_refused_with_its_size() {
    let d = temp_dir("over-budget");
    assert_clean_failure(
        &render_in_64_mb(&d, "4000", "3000"),
        &[
            "a 4000×3000 frame with 9 samples per pixel",
            "needs",
            "of GPU memory, but",
            "free (PROJTEX_MEMORY_LIMIT)",
        ],
    );
    assert!(!d.join("x.png").exists());
    // Under the same limit a small frame fits.
    let o = render_in_64_mb(&d, "64", "48");
    assert!(o.status.success(), "{}", common::stderr(&o));
    std::fs::remove_dir_all(&d).ok();
}
