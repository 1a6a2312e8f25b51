//! Unit tests of welding, components, angle regions and the scene rebuild.

use glam::{DAffine3, DQuat};

use super::*;
use crate::scene::builder::SceneBuilder;
use crate::scene::shapes::{cuboid, cylinder, Mesh};

fn triangles(m: &Mesh) -> Vec<[u32; 3]> {
    m.indices.chunks_exact(3).map(|t| [t[0], t[1], t[2]]).collect()
}

fn labels(m: &Mesh, mode: Mode) -> Labels {
    segment_mesh(&m.positions, &triangles(m), mode)
}

fn moved(m: &Mesh, by: DVec3) -> Mesh {
    m.transformed(&DAffine3::from_translation(by))
}

#[test]
fn parses_modes() {
    assert_eq!(Mode::parse("components"), Ok(Mode::Components));
    assert_eq!(Mode::parse("angle=30"), Ok(Mode::Angle(30.0)));
    assert!(Mode::parse("angle=200").is_err());
    assert!(Mode::parse("angle=x").unwrap_err().contains("angle=x"));
    assert!(Mode::parse("parts").is_err());
    assert_eq!(Mode::Angle(12.5).describe(), "angle=12.5");
}

#[test]
fn neighbour_offsets_are_half_of_the_cube() {
    let mut all: Vec<[i64; 3]> = FORWARD.to_vec();
    all.extend(FORWARD.iter().map(|d| d.map(|x| -x)));
    all.sort();
    all.dedup();
    assert_eq!(all.len(), 26);
    assert!(!all.contains(&[0, 0, 0]));
}

#[test]
fn separate_boxes_are_components_numbered_by_first_triangle() {
    // A box's faces do not share vertices (hard edges): welding joins them.
    let a = cuboid(DVec3::ONE);
    let m = moved(&a, DVec3::new(3.0, 0.0, 0.0))
        .merged(&a)
        .merged(&moved(&a, DVec3::new(0.0, 5.0, 0.0)));
    let l = labels(&m, Mode::Components);
    assert_eq!(l.count, 3);
    assert_eq!(l.of_triangle[0], 0);
    let per = a.triangle_count();
    assert!(l.of_triangle[..per].iter().all(|&x| x == 0));
    assert!(l.of_triangle[per..2 * per].iter().all(|&x| x == 1));
    assert!(l.of_triangle[2 * per..].iter().all(|&x| x == 2));
}

/// Two triangles sharing an edge whose copies differ by `gap`, in a
/// mesh of diagonal about √2.
fn square_with_gap(gap: DVec3) -> (Vec<DVec3>, Vec<[u32; 3]>) {
    let p = vec![
        DVec3::ZERO,
        DVec3::X,
        DVec3::new(1.0, 1.0, 0.0),
        DVec3::ZERO + gap,
        DVec3::new(1.0, 1.0, 0.0) + gap,
        DVec3::Y,
    ];
    (p, vec![[0, 1, 2], [3, 4, 5]])
}

#[test]
fn welds_within_the_relative_tolerance_only() {
    let eps = WELD_RELATIVE * 2f64.sqrt();
    for (gap, joined) in [
        (DVec3::ZERO, true),
        (DVec3::new(0.3 * eps, 0.0, 0.0), true),
        (DVec3::new(0.4 * eps, -0.4 * eps, 0.3 * eps), true),
        (DVec3::new(10.0 * eps, 0.0, 0.0), false),
        (DVec3::new(0.0, 0.0, 3.0 * eps), false),
    ] {
        let (p, t) = square_with_gap(gap);
        let l = segment_mesh(&p, &t, Mode::Components);
        assert_eq!(l.count == 1, joined, "gap {gap:?}");
        let a = segment_mesh(&p, &t, Mode::Angle(1.0));
        assert_eq!(a.count == 1, joined, "angle, gap {gap:?}");
    }
}

#[test]
fn welds_across_cell_borders() {
    // The same scene scaled and shifted so the seam falls on either
    // side of many cell borders.
    let eps = WELD_RELATIVE * 2f64.sqrt();
    for k in 0..50 {
        let shift = DVec3::splat(k as f64 * 0.37 * eps);
        let (p, t) = square_with_gap(DVec3::new(0.5 * eps, 0.0, 0.0));
        let p: Vec<DVec3> = p.iter().map(|&v| v + shift).collect();
        assert_eq!(segment_mesh(&p, &t, Mode::Components).count, 1, "shift {k}");
    }
}

#[test]
fn angle_regions_split_at_sharp_edges() {
    let b = cuboid(DVec3::new(1.0, 2.0, 3.0));
    assert_eq!(labels(&b, Mode::Components).count, 1);
    assert_eq!(labels(&b, Mode::Angle(30.0)).count, 6);
    assert_eq!(labels(&b, Mode::Angle(90.0)).count, 1);
    // 24 facets: 15° between neighbours; the caps meet the wall at 90°.
    let c = cylinder(1.0, 2.0, 24);
    assert_eq!(labels(&c, Mode::Angle(30.0)).count, 3);
    assert_eq!(labels(&c, Mode::Angle(10.0)).count, 26);
}

#[test]
fn angle_regions_ignore_inconsistent_winding() {
    let p = vec![DVec3::ZERO, DVec3::X, DVec3::new(1.0, 1.0, 0.0), DVec3::Y];
    // The second triangle runs 0→2 like the first: opposite winding.
    let t = vec![[0, 1, 2], [0, 2, 3]];
    let flipped = vec![[0, 1, 2], [0, 3, 2]];
    assert_eq!(segment_mesh(&p, &t, Mode::Angle(5.0)).count, 1);
    assert_eq!(segment_mesh(&p, &flipped, Mode::Angle(5.0)).count, 1);
    // Folded by 60°.
    let q = vec![
        DVec3::ZERO,
        DVec3::X,
        DVec3::new(1.0, 0.5, 0.866),
        DVec3::new(0.0, 0.5, 0.866),
        DVec3::Y,
        DVec3::new(1.0, 1.0, 0.0),
    ];
    let fold = vec![[0, 1, 2], [0, 2, 3], [0, 1, 4], [1, 5, 4]];
    assert_eq!(segment_mesh(&q, &fold, Mode::Angle(30.0)).of_triangle, vec![0, 0, 1, 1]);
    assert_eq!(segment_mesh(&q, &fold, Mode::Components).count, 1);
}

#[test]
fn non_manifold_edges_split_regions_but_not_components() {
    // Three coplanar-ish fins on one edge.
    let p = vec![
        DVec3::ZERO,
        DVec3::X,
        DVec3::new(0.5, 1.0, 0.0),
        DVec3::new(0.5, -1.0, 0.0),
        DVec3::new(0.5, 0.0, 1.0),
    ];
    let t = vec![[0, 1, 2], [1, 0, 3], [1, 0, 4]];
    assert_eq!(segment_mesh(&p, &t, Mode::Components).count, 1);
    assert_eq!(segment_mesh(&p, &t, Mode::Angle(179.0)).count, 3);
}

#[test]
fn degenerate_and_invalid_triangles_do_not_panic() {
    let p = vec![DVec3::ZERO, DVec3::X, DVec3::Y, DVec3::X * 2.0];
    // A zero-area sliver on the edge 0-1 and a triangle out of range.
    let t = vec![[0, 1, 2], [1, 0, 3], [0, 1, 9]];
    let c = segment_mesh(&p, &t, Mode::Components);
    assert_eq!(c.of_triangle, vec![0, 0, 1]);
    let a = segment_mesh(&p, &t, Mode::Angle(10.0));
    assert_eq!(a.of_triangle, vec![0, 0, 1]);
    assert_eq!(segment_mesh(&[], &[], Mode::Components).count, 0);
    let nan = vec![DVec3::NAN, DVec3::X, DVec3::Y];
    assert_eq!(segment_mesh(&nan, &[[0, 1, 2]], Mode::Angle(10.0)).count, 1);
    let one_point = vec![DVec3::splat(1e30); 3];
    assert_eq!(segment_mesh(&one_point, &[[0, 1, 2]], Mode::Components).count, 1);
}

#[test]
fn long_chains_and_crowded_cells_stay_iterative_and_bounded() {
    // A strip of 200,000 triangles: one component, no deep recursion.
    let n = 100_000u32;
    let mut p = Vec::new();
    for k in 0..=n {
        p.push(DVec3::new(k as f64, 0.0, 0.0));
        p.push(DVec3::new(k as f64, 1.0, 0.0));
    }
    let t: Vec<[u32; 3]> = (0..n)
        .flat_map(|k| [[2 * k, 2 * k + 2, 2 * k + 3], [2 * k, 2 * k + 3, 2 * k + 1]])
        .collect();
    assert_eq!(segment_mesh(&p, &t, Mode::Components).count, 1);
    assert_eq!(segment_mesh(&p, &t, Mode::Angle(1.0)).count, 1);
    // 60,000 distinct points crowded into a few cells beside a big one.
    let mut q = vec![DVec3::ZERO, DVec3::splat(1.0), DVec3::X];
    q.extend((0..60_000).map(|k| DVec3::new(0.5 + k as f64 * 1e-13, 0.5, 0.5)));
    let tris: Vec<[u32; 3]> = (0..20_000u32).map(|k| [3 + 3 * k, 4 + 3 * k, 5 + 3 * k]).collect();
    let mut all = vec![[0, 1, 2]];
    all.extend(tris);
    assert_eq!(segment_mesh(&q, &all, Mode::Components).count, 2);
}

fn scene_of(objects: Vec<(&str, Mesh)>) -> Scene {
    let mut b = SceneBuilder::new("t");
    for (name, m) in objects {
        b.add_object(name, Some(7), vec![m.into_primitive()]);
    }
    b.build()
}

#[test]
fn scene_objects_become_named_segments_with_their_own_boxes() {
    let rot = DAffine3::from_rotation_translation(DQuat::from_rotation_z(0.4), DVec3::new(10.0, 0.0, 0.0));
    let two = cuboid(DVec3::ONE).merged(&cylinder(0.5, 4.0, 16).transformed(&rot));
    let s = scene_of(vec![("single", cuboid(DVec3::splat(2.0))), ("pair", two)]);
    let out = segment_scene(&s, Mode::Components);
    let names: Vec<&str> = out.objects.iter().map(|o| o.name.as_str()).collect();
    assert_eq!(names, ["single", "pair#0", "pair#1"]);
    assert_eq!(out.objects.iter().map(|o| o.id).collect::<Vec<_>>(), [1, 2, 3]);
    assert_eq!(out.objects[0].obb, s.objects[0].obb);
    assert!(out.objects.iter().all(|o| o.node == Some(7)));
    // The cylinder's box follows its own rotation.
    let cyl = &out.objects[2];
    assert!((cyl.obb.centre - DVec3::new(10.0, 0.0, 0.0)).length() < 1e-6);
    assert!((3.7..4.01).contains(&cyl.obb.volume()), "{:?}", cyl.obb);
    assert_eq!(out.stats.triangles, s.stats.triangles);
    assert_eq!(out.indices.len(), s.indices.len());
    assert_eq!(out.stats.draws, 3);
    for o in &out.objects {
        let range = o.first_vertex..o.first_vertex + o.vertex_count;
        for d in &o.draws {
            let idx = &out.indices[d.first_index as usize..(d.first_index + d.index_count) as usize];
            assert!(idx.iter().all(|i| range.contains(i)), "{}", o.name);
        }
    }
    let sum = out.segmentation.as_ref().expect("summary");
    assert_eq!((sum.objects_before, sum.objects_after), (2, 3));
    assert_eq!((sum.split_objects, sum.segments_made, sum.kept_whole), (1, 2, 0));
    // World positions survive the copy.
    let p0: Vec<DVec3> = s.object_points(&s.objects[0]).collect();
    let q0: Vec<DVec3> = out.object_points(&out.objects[0]).collect();
    assert_eq!(p0.len(), q0.len());
    assert!(q0.iter().all(|q| p0.contains(q)));
    // Angle regions copy the vertices the regions share.
    let faces = segment_scene(&s, Mode::Angle(30.0));
    assert_eq!(faces.objects.len(), 6 + 6 + 3);
    assert_eq!(faces.objects[0].name, "single#0");
}
