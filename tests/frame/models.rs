//! Every shared model loads with the counts of ../shared/models/README.md
//! and renders on lavapipe without validation messages, with most of its
//! objects visible.

use std::collections::HashSet;
use std::path::Path;

use projtex::app::{self, RenderJob};
use projtex::style::Style;
use serde_json::json;

use crate::common::{assert_validation_clean, models_dir};

struct Expected {
    file: &'static str,
    objects: usize,
    draws: u64,
    vertices: u64,
    triangles: u64,
    /// Share of objects that must show up as distinct ids in the image.
    visible: f64,
    extent: [u32; 2],
    /// Peeling rounds (each hides every object seen so far).
    peels: usize,
}

/// Counts from ../shared/models/README.md. Visible shares: after peeling,
/// every object of the engine, the truck and the car shows up; the
/// hospital's fittings are often smaller than a pixel at 1024×768 (measured:
/// 82% in the first view, 86% after peeling).
const MODELS: &[Expected] = &[
    Expected {
        file: "2CylinderEngine/2CylinderEngine.gltf",
        objects: 67,
        draws: 115,
        vertices: 84_657,
        triangles: 121_496,
        visible: 1.0,
        extent: [480, 360],
        peels: 8,
    },
    Expected {
        file: "OpenMATERIAL_truck/truck_example.gltf",
        objects: 80,
        draws: 80,
        vertices: 51_410,
        triangles: 51_641,
        visible: 1.0,
        extent: [480, 360],
        peels: 8,
    },
    Expected {
        file: "ToyCar/ToyCar.gltf",
        objects: 3,
        draws: 3,
        vertices: 77_851,
        triangles: 108_936,
        visible: 1.0,
        extent: [480, 360],
        peels: 8,
    },
    Expected {
        file: "WestRiverSideHospital/electrical.gltf",
        objects: 2_798,
        draws: 3_021,
        vertices: 268_134,
        triangles: 153_990,
        visible: 0.8,
        extent: [1024, 768],
        peels: 2,
    },
    // Decoded through the reference Draco decoder.
    Expected {
        file: "GearboxAssy-draco/GearboxAssy.gltf",
        objects: 95,
        draws: 95,
        vertices: 360_958,
        triangles: 646_064,
        visible: 1.0,
        extent: [480, 360],
        peels: 8,
    },
];

#[test]
fn shared_models_load_render_and_show_their_objects() {
    let Some(dir) = models_dir() else { return };
    for m in MODELS {
        let path = dir.join(m.file);
        let job = RenderJob {
            scene: Some(path.clone()),
            validate: true,
            read_gbuffer: true,
            ..RenderJob::new(m.extent)
        };
        let r = app::render(&job).unwrap_or_else(|e| panic!("{}: {e:#}", path.display()));
        let s = &r.scene.stats;
        assert_eq!(
            (r.scene.objects.len(), s.draws, s.vertices, s.triangles),
            (m.objects, m.draws, m.vertices, m.triangles),
            "{}: counts differ from the README",
            m.file
        );
        assert_validation_clean(&r);
        let first = visible_ids(&r);
        // Assemblies enclose parts (pistons, lifters, springs inside the
        // engine block). Peel: hide what was seen and render again, so every
        // object must show up in some layer, not just the outer shell.
        let mut seen = first.clone();
        for _ in 0..m.peels {
            let hidden: Vec<_> = seen
                .iter()
                .map(|&id| json!({"index": id - 1, "visible": false}))
                .collect();
            let style = Style::from_value(&json!({ "objects": hidden }), "peel", Path::new(".")).unwrap();
            let rr = app::render_scene(r.scene.clone(), style, &job).unwrap();
            assert_validation_clean(&rr);
            let new = visible_ids(&rr);
            if new.is_empty() {
                break;
            }
            seen.extend(new);
        }
        let share = seen.len() as f64 / m.objects as f64;
        eprintln!(
            "{}: {} of {} objects in the first view, {} ({:.0}%) after peeling",
            m.file,
            first.len(),
            m.objects,
            seen.len(),
            share * 100.0
        );
        assert!(
            share >= m.visible,
            "{}: only {} of {} objects visible",
            m.file,
            seen.len(),
            m.objects
        );
    }
}

fn visible_ids(r: &app::RenderReport) -> HashSet<u32> {
    r.gbuffer
        .as_ref()
        .unwrap()
        .ids
        .iter()
        .copied()
        .filter(|&i| i != 0)
        .collect()
}

#[test]
fn draco_model_is_decoded_with_a_note() {
    let Some(dir) = models_dir() else { return };
    let s = app::load_scene(Some(&dir.join("GearboxAssy-draco/GearboxAssy.gltf"))).unwrap();
    assert!(
        s.notes.iter().any(|n| n.contains("KHR_draco_mesh_compression")),
        "{:?}",
        s.notes
    );
    assert_eq!((s.stats.dropped_vertices, s.stats.skipped_objects), (0, 0));
}

#[test]
fn required_texture_transform_is_accepted_with_a_note() {
    let Some(dir) = models_dir() else { return };
    let s = app::load_scene(Some(&dir.join("ToyCar/ToyCar.gltf"))).unwrap();
    assert!(
        s.notes.iter().any(|n| n.contains("KHR_texture_transform")),
        "{:?}",
        s.notes
    );
}
