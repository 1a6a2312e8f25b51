//! Generated stand-ins for the paper's Table 1 datasets (the models
//! themselves are not public): exactly the same object, vertex and face
//! counts, as open tubes of varied size and orientation laid out in a block.

use std::f64::consts::PI;

use glam::{DQuat, DVec3};

use crate::scene::builder::{Primitive, SceneBuilder};
use crate::scene::Scene;

/// (name, objects, vertices, faces) from the paper's Table 1.
pub const TABLE_1: [(&str, usize, usize, usize); 5] = [
    ("Ship", 73, 12_780, 20_505),
    ("Car", 86, 178_922, 80_316),
    ("Brake", 21, 32_081, 21_246),
    ("Aircraft", 231, 62_727, 33_258),
    ("Pump", 351, 6_249, 5_807),
];

/// A deterministic hash in [0, 1) (splitmix64), for placement.
fn unit(seed: u64) -> f64 {
    let mut z = seed.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
}

/// One object with exactly `vertices` vertices and `faces` triangles: a
/// grid rolled into a tube, truncated to `faces` triangles, then corners
/// unwelded one by one until the vertex count is reached (technical
/// exports often carry more vertices than faces for the same reason: hard
/// edges split vertices).
/// Positions, normals and triangle indices of one part.
pub type Part = (Vec<DVec3>, Vec<DVec3>, Vec<u32>);

pub fn tube_part(vertices: usize, faces: usize) -> Result<Part, String> {
    let faces = faces.max(1);
    let cells = faces.div_ceil(2);
    let cols = ((cells as f64).sqrt().ceil() as usize).max(1);
    let rows = cells.div_ceil(cols);
    let grid = |r: usize, c: usize| (r * (cols + 1) + c) as u32;
    let mut indices = Vec::with_capacity(faces * 3);
    'cells: for r in 0..rows {
        for c in 0..cols {
            for tri in [
                [grid(r, c), grid(r, c + 1), grid(r + 1, c + 1)],
                [grid(r, c), grid(r + 1, c + 1), grid(r + 1, c)],
            ] {
                if indices.len() / 3 == faces {
                    break 'cells;
                }
                indices.extend(tri);
            }
        }
    }
    // Keep only the grid vertices the triangles use, in first-use order.
    let mut remap = vec![u32::MAX; (rows + 1) * (cols + 1)];
    let mut grid_of = Vec::new();
    for i in indices.iter_mut() {
        if remap[*i as usize] == u32::MAX {
            remap[*i as usize] = grid_of.len() as u32;
            grid_of.push(*i as usize);
        }
        *i = remap[*i as usize];
    }
    if grid_of.len() > vertices {
        return Err(format!(
            "{faces} faces need at least {} vertices, asked for {vertices}",
            grid_of.len()
        ));
    }
    if vertices > faces * 3 {
        return Err(format!(
            "{faces} faces can use at most {} vertices, asked for {vertices}",
            faces * 3
        ));
    }
    let mut uses = vec![0u32; grid_of.len()];
    for &i in &indices {
        uses[i as usize] += 1;
    }
    // Unweld: give a shared corner its own copy until the count is right.
    let mut corner = 0;
    while grid_of.len() < vertices {
        let i = indices[corner] as usize;
        if uses[i] > 1 {
            uses[i] -= 1;
            indices[corner] = grid_of.len() as u32;
            grid_of.push(grid_of[i]);
            uses.push(1);
        }
        corner += 1;
    }
    // Roll the grid into a 300° arc of a tube of radius 1 and length 2.
    let (mut positions, mut normals) = (Vec::with_capacity(vertices), Vec::with_capacity(vertices));
    for &g in &grid_of {
        let (r, c) = (g / (cols + 1), g % (cols + 1));
        let a = c as f64 / cols as f64 * PI * 5.0 / 3.0;
        let n = DVec3::new(a.cos(), a.sin(), 0.0);
        positions.push(n + DVec3::Z * (2.0 * r as f64 / rows.max(1) as f64 - 1.0));
        normals.push(n);
    }
    Ok((positions, normals, indices))
}

/// A scene with exactly the given counts: objects of varied size and
/// orientation in a block, so the whole model fits one view.
pub fn generate(name: &str, objects: usize, vertices: usize, faces: usize) -> Result<Scene, String> {
    let side = (objects as f64).cbrt().ceil() as usize;
    let mut b = SceneBuilder::new(name);
    for k in 0..objects {
        let share = |total: usize| total / objects + usize::from(k < total % objects);
        let (p, n, indices) =
            tube_part(share(vertices), share(faces)).map_err(|e| format!("{name} object {k}: {e}"))?;
        let seed = k as u64 * 7919;
        let rot = DQuat::from_euler(
            glam::EulerRot::XYZ,
            unit(seed) * PI,
            unit(seed + 1) * PI,
            unit(seed + 2) * PI,
        );
        let scale = DVec3::new(
            0.6 + 0.8 * unit(seed + 3),
            0.6 + 0.8 * unit(seed + 3),
            0.5 + 1.5 * unit(seed + 4),
        );
        let cell = DVec3::new(
            (k % side) as f64,
            ((k / side) % side) as f64,
            (k / (side * side)) as f64,
        ) * 4.0;
        let positions = p.iter().map(|v| cell + rot * (*v * scale)).collect();
        let normals = n.iter().map(|v| (rot * (*v / scale)).normalize()).collect();
        let source_vertices = share(vertices) as u64;
        b.add_object(
            format!("{name}_{k}"),
            None,
            vec![Primitive {
                positions,
                normals: Some(normals),
                indices,
                source_vertices,
            }],
        );
    }
    let mut s = b.build();
    s.up = DVec3::Z;
    Ok(s)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parts_have_exact_counts() {
        for (v, f) in [(15, 16), (18, 17), (2080, 934), (175, 281), (3, 1), (9, 3)] {
            let (p, n, i) = tube_part(v, f).unwrap();
            assert_eq!((p.len(), n.len(), i.len() / 3), (v, v, f), "({v}, {f})");
            assert!(i.iter().all(|&k| (k as usize) < v));
            let mut used = vec![false; v];
            i.iter().for_each(|&k| used[k as usize] = true);
            assert!(used.iter().all(|&u| u), "every vertex is used");
        }
        assert!(tube_part(4, 100).is_err());
        assert!(tube_part(10, 2).is_err());
    }

    #[test]
    fn table_1_datasets_have_the_papers_counts() {
        for (name, objects, vertices, faces) in TABLE_1 {
            let s = generate(name, objects, vertices, faces).unwrap();
            assert_eq!(
                (s.objects.len(), s.stats.vertices as usize, s.stats.triangles as usize),
                (objects, vertices, faces),
                "{name}"
            );
            assert_eq!(s.positions.len(), vertices, "{name}: no vertex is added by the builder");
        }
    }
}
