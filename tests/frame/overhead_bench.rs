//! The core of `projtex bench overhead` at tiny sizes, with the validation
//! layer on: every way of getting the per-object record to the shaders
//! renders the same image, the floors render nothing, and the sweep reports
//! finite costs. No timing is asserted.

use std::collections::HashSet;

use projtex::bench::overhead::{configs, sweep, Config, OverheadBench, Strategy, Sweep, Workload};
use projtex::gpu::{Device, Instance};

use crate::common;

const EXTENT: [u32; 2] = [64, 64];
const TRIANGLES: u32 = 2_000;

fn object_id(px: &[u8]) -> u32 {
    px[1] as u32 | (px[2] as u32) << 8 | (px[3] as u32) << 16
}

#[test]
fn every_strategy_renders_the_same_image() {
    let instance = Instance::new(true).expect("Vulkan with the validation layer");
    let log = instance.log.clone();
    let device = Device::new(instance, None).expect("a device");
    let all = configs(device.multi_draw_indirect());
    if !device.multi_draw_indirect() {
        eprintln!("note: {} has no multiDrawIndirect; mdi is not compared", device.name);
    }
    {
        let mut bench = OverheadBench::new(&device, EXTENT).unwrap();
        for n in [1, 10, 100] {
            let work = Workload::new(&bench, n, TRIANGLES).unwrap();
            let push = Config {
                strategy: Strategy::Push,
                floor: false,
            };
            let reference = bench.frame(&work, push, true).unwrap().image.unwrap();
            assert_eq!(reference.len(), (EXTENT[0] * EXTENT[1] * 4) as usize);
            // The tiles cover every pixel centre, each object shows up, and
            // no pixel carries an id that is not an object's.
            let ids: HashSet<u32> = reference.chunks(4).map(object_id).collect();
            assert_eq!(ids.len(), n as usize, "N={n}: objects seen");
            assert!(ids.iter().all(|&id| id < n), "N={n}: ids {ids:?}");
            assert!(reference.chunks(4).all(|px| px[0] > 0), "N={n}: an uncovered pixel");
            for &c in &all {
                let image = bench.frame(&work, c, true).unwrap().image.unwrap();
                if c.floor {
                    assert!(image.iter().all(|&v| v == 0), "N={n}: {} drew pixels", c.name());
                    continue;
                }
                let worst = image
                    .iter()
                    .zip(&reference)
                    .map(|(a, b)| a.abs_diff(*b))
                    .max()
                    .unwrap_or(0);
                assert!(worst <= 1, "N={n}: {} differs from push by {worst}/255", c.name());
            }
        }
    }
    drop(device);
    common::assert_log_clean(&log);
}

#[test]
fn sweep_reports_finite_costs() {
    let instance = Instance::new(true).expect("Vulkan with the validation layer");
    let log = instance.log.clone();
    let device = Device::new(instance, None).expect("a device");
    let s = Sweep {
        extents: vec![EXTENT],
        counts: vec![1, 10, 100],
        triangles: TRIANGLES,
        warmup: 1,
        min_frames: 2,
        max_frames: 2,
        cell_seconds: 0.0,
        progress: false,
    };
    let rows = sweep(&device, &s).unwrap();
    let n_configs = configs(device.multi_draw_indirect()).len();
    assert_eq!(rows.len(), 3 * n_configs);
    for r in &rows {
        assert_eq!(r.frames, 2);
        let what = format!("N={} {}", r.objects, r.config.name());
        // Every N gets the same triangles in all, within a few per cent.
        let off = (r.triangles as f64 - TRIANGLES as f64).abs() / TRIANGLES as f64;
        assert!(off <= 0.05, "{what}: {} triangles", r.triangles);
        for (name, ms) in [("record", r.record_ms), ("submit", r.submit_ms), ("frame", r.frame_ms)] {
            let ns = r.per_object_ns(ms);
            assert!(ns.is_finite() && ns > 0.0, "{what}: {name} {ns} ns/object");
        }
        if device.timestamp_period_ns.is_some() {
            assert!(r.per_object_ns(r.gpu_ms).is_finite(), "{what}: gpu {}", r.gpu_ms);
        }
    }
    drop(device);
    common::assert_log_clean(&log);
}
