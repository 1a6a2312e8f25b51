//! The check-then-open race, run as an attacker would: while models load,
//! another thread swaps the sub-folder holding the buffer for a symlink to
//! a folder outside the model's (`renameat2(RENAME_EXCHANGE)`, so the name
//! always exists). Every load must read the file inside or be refused;
//! none may read the one outside.

use std::path::Path;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};

use serde_json::json;

use crate::common::temp_dir;

const LOADS: usize = 1_000;

/// A triangle scaled by `s`, as a buffer file.
fn triangle(s: f32) -> Vec<u8> {
    [[0.0f32, 0.0, 0.0], [s, 0.0, 0.0], [0.0, s, 0.0]]
        .iter()
        .flatten()
        .flat_map(|f| f.to_le_bytes())
        .collect()
}

#[test]
fn swapping_a_folder_for_a_symlink_never_redirects_a_read() {
    let d = temp_dir("confine-race");
    let model = d.join("model");
    std::fs::create_dir_all(model.join("sub")).unwrap();
    std::fs::create_dir_all(d.join("outside")).unwrap();
    std::fs::write(model.join("sub/tri.bin"), triangle(1.0)).unwrap();
    // The outside triangle is 1000 times larger: its bounds give it away.
    std::fs::write(d.join("outside/tri.bin"), triangle(1000.0)).unwrap();
    std::os::unix::fs::symlink("../outside", model.join("swap")).unwrap();
    let gltf = model.join("model.gltf");
    let v = json!({
        "asset": {"version": "2.0"},
        "scene": 0,
        "scenes": [{"nodes": [0]}],
        "nodes": [{"mesh": 0}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0}}]}],
        "buffers": [{"uri": "sub/tri.bin", "byteLength": 36}],
        "bufferViews": [{"buffer": 0, "byteLength": 36}],
        "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3",
                       "min": [0, 0, 0], "max": [1000, 1000, 0]}],
    });
    std::fs::write(&gltf, serde_json::to_vec(&v).unwrap()).unwrap();

    let stop = AtomicBool::new(false);
    let swaps = AtomicU64::new(0);
    let (mut inside, mut outside, mut refused) = (0, 0, 0);
    let mut loads = 0;
    std::thread::scope(|s| {
        s.spawn(|| swap_until(&model.join("sub"), &model.join("swap"), &stop, &swaps));
        // At least LOADS loads, and on until both states were seen (on a
        // busy machine the swapper may not run for a while).
        let t = std::time::Instant::now();
        while loads < LOADS || (inside == 0 || refused == 0) && t.elapsed().as_secs() < 20 {
            loads += 1;
            match projtex::app::load_scene(Some(&gltf)) {
                Ok(scene) if scene.aabb.max.x > 10.0 => outside += 1,
                Ok(_) => inside += 1,
                Err(e) => {
                    let e = format!("{e:#}");
                    assert!(
                        e.contains("leads outside") || e.contains("No such file"),
                        "an unexpected error: {e}"
                    );
                    refused += 1;
                }
            }
        }
        stop.store(true, Ordering::Relaxed);
    });
    let swaps = swaps.load(Ordering::Relaxed);
    eprintln!("{loads} loads under {swaps} swaps: {inside} inside, {refused} refused, {outside} outside");
    assert_eq!(
        outside, 0,
        "{outside} of {loads} loads read the file outside the model's folder"
    );
    // The race was run: both states were seen.
    assert!(
        inside > 0 && refused > 0,
        "{inside} inside, {refused} refused, {swaps} swaps"
    );
    std::fs::remove_dir_all(&d).ok();
}

fn swap_until(a: &Path, b: &Path, stop: &AtomicBool, swaps: &AtomicU64) {
    while !stop.load(Ordering::Relaxed) {
        rustix::fs::renameat_with(
            rustix::fs::CWD,
            a,
            rustix::fs::CWD,
            b,
            rustix::fs::RenameFlags::EXCHANGE,
        )
        .unwrap();
        swaps.fetch_add(1, Ordering::Relaxed);
    }
}
