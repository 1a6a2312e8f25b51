//! Accumulates objects in f64 world coordinates and rebases them on the
//! scene centre once every object is known.

use glam::DVec3;

use super::{Draw, Object, Scene, SceneStats};
use crate::math::bounds::{Aabb, Obb};

/// A triangle-list primitive in world coordinates: positions, optional
/// normals (computed flat when missing, as glTF asks) and indices.
pub struct Primitive {
    pub positions: Vec<DVec3>,
    pub normals: Option<Vec<DVec3>>,
    pub indices: Vec<u32>,
    /// Vertex count of the source primitive, for the reported statistics
    /// (flat normals duplicate vertices; the statistics must not change).
    pub source_vertices: u64,
}

struct PendingObject {
    name: String,
    node: Option<usize>,
    primitives: Vec<Primitive>,
}

#[derive(Default)]
pub struct SceneBuilder {
    name: String,
    objects: Vec<PendingObject>,
    pub skipped_primitives: u64,
    pub notes: Vec<String>,
}

impl SceneBuilder {
    pub fn new(name: impl Into<String>) -> Self {
        Self {
            name: name.into(),
            ..Default::default()
        }
    }

    /// Adds an object; objects without triangles are dropped (they cannot be
    /// seen and have no bounds), and `false` says so.
    pub fn add_object(&mut self, name: impl Into<String>, node: Option<usize>, primitives: Vec<Primitive>) -> bool {
        let primitives: Vec<Primitive> = primitives.into_iter().filter(|p| p.indices.len() >= 3).collect();
        if primitives.is_empty() {
            return false;
        }
        self.objects.push(PendingObject {
            name: name.into(),
            node,
            primitives,
        });
        true
    }

    pub fn object_count(&self) -> usize {
        self.objects.len()
    }

    pub fn build(self) -> Scene {
        let mut aabb = Aabb::EMPTY;
        for o in &self.objects {
            for p in &o.primitives {
                for &v in &p.positions {
                    aabb = aabb.with_point(v);
                }
            }
        }
        let centre = aabb.centre();
        let mut scene = Scene {
            name: self.name,
            centre,
            aabb,
            up: DVec3::Y,
            positions: Vec::new(),
            normals: Vec::new(),
            indices: Vec::new(),
            objects: Vec::with_capacity(self.objects.len()),
            stats: SceneStats {
                skipped_primitives: self.skipped_primitives,
                ..Default::default()
            },
            notes: self.notes,
            segmentation: None,
        };
        for (k, o) in self.objects.into_iter().enumerate() {
            let first_vertex = scene.positions.len() as u32;
            let mut draws = Vec::with_capacity(o.primitives.len());
            let mut world = Vec::new();
            for prim in o.primitives {
                let (positions, normals, indices) = match prim.normals {
                    Some(n) if n.len() == prim.positions.len() => (prim.positions, n, prim.indices),
                    _ => flat_normals(&prim.positions, &prim.indices),
                };
                let base = scene.positions.len() as u32;
                let first_index = scene.indices.len() as u32;
                scene
                    .positions
                    .extend(positions.iter().map(|&p| (p - centre).as_vec3().to_array()));
                scene
                    .normals
                    .extend(normals.iter().map(|n| n.normalize_or_zero().as_vec3().to_array()));
                scene.indices.extend(indices.iter().map(|&i| base + i));
                scene.stats.vertices += prim.source_vertices;
                scene.stats.triangles += (indices.len() / 3) as u64;
                scene.stats.draws += 1;
                draws.push(Draw {
                    first_index,
                    index_count: indices.len() as u32,
                });
                world.extend(positions);
            }
            let vertex_count = scene.positions.len() as u32 - first_vertex;
            scene.objects.push(Object {
                id: k as u32 + 1,
                name: o.name,
                node: o.node,
                draws,
                first_vertex,
                vertex_count,
                aabb: Aabb::from_points(&world),
                obb: {
                    let _span = crate::trace::span("obb");
                    Obb::fit(&world)
                },
            });
        }
        scene
    }
}

/// Unwelds a triangle list and gives each triangle its face normal.
fn flat_normals(positions: &[DVec3], indices: &[u32]) -> (Vec<DVec3>, Vec<DVec3>, Vec<u32>) {
    let mut p = Vec::with_capacity(indices.len());
    let mut n = Vec::with_capacity(indices.len());
    for t in indices.chunks_exact(3) {
        let [a, b, c] = [t[0], t[1], t[2]].map(|i| positions[i as usize]);
        let normal = (b - a).cross(c - a).normalize_or_zero();
        p.extend([a, b, c]);
        n.extend([normal; 3]);
    }
    let idx = (0..p.len() as u32).collect();
    (p, n, idx)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rebases_on_centre_and_computes_missing_normals() {
        let off = DVec3::splat(1e7);
        let mut b = SceneBuilder::new("t");
        b.add_object(
            "tri",
            None,
            vec![Primitive {
                positions: vec![off, off + DVec3::X, off + DVec3::Y],
                normals: None,
                indices: vec![0, 1, 2],
                source_vertices: 3,
            }],
        );
        let s = b.build();
        assert_eq!(s.centre, off + DVec3::new(0.5, 0.5, 0.0));
        assert_eq!(s.positions[1], [0.5, -0.5, 0.0]);
        assert_eq!(s.normals[0], [0.0, 0.0, 1.0]);
        assert_eq!(s.stats.triangles, 1);
        assert_eq!(s.objects[0].id, 1);
        assert_eq!(s.world_position(1), off + DVec3::X);
    }
}
