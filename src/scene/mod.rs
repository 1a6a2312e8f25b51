//! Scenes: objects (mesh-carrying node instances) with geometry rebased on
//! the scene centre, their bounds and their default projectors.

pub mod builder;
pub mod curved;
pub mod default_scene;
pub mod gltf;
pub mod segment;
pub mod shapes;

use glam::DVec3;

use crate::math::bounds::{Aabb, BoundingSphere, Obb};

pub use builder::SceneBuilder;

/// What a default framing needs of a scene: its bounding sphere, its up
/// axis, and the points that must be in view (every object box's corners).
#[derive(Clone, Debug, PartialEq)]
pub struct Bounds {
    pub sphere: BoundingSphere,
    pub up: DVec3,
    pub points: Vec<DVec3>,
}

/// One draw call: a range of the scene's index buffer (indices are absolute).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Draw {
    pub first_index: u32,
    pub index_count: u32,
}

/// One drawable part with its own feature set.
#[derive(Clone, Debug)]
pub struct Object {
    /// 1-based: 0 is the background in the object-id attachment.
    pub id: u32,
    pub name: String,
    /// Index of the glTF node this instance comes from, if any.
    pub node: Option<usize>,
    pub draws: Vec<Draw>,
    /// Range of the scene's vertex arrays that belongs to this object.
    pub first_vertex: u32,
    pub vertex_count: u32,
    /// Bounds in world coordinates (f64, not rebased).
    pub aabb: Aabb,
    pub obb: Obb,
}

/// Counts reported by `info` and `render --json`, in the terms of the
/// models' README: source vertices and triangles summed over instances.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct SceneStats {
    pub vertices: u64,
    pub triangles: u64,
    pub draws: u64,
    /// Primitives skipped because their mode is not triangles (points, lines).
    pub skipped_primitives: u64,
    /// Vertex instances dropped because their world position is not finite
    /// (or beyond the loader's coordinate limit).
    pub dropped_vertices: u64,
    /// Triangles dropped because they touch a dropped vertex.
    pub dropped_triangles: u64,
    /// Mesh-carrying node instances left with no triangle to draw.
    pub skipped_objects: u64,
}

#[derive(Clone, Debug)]
pub struct Scene {
    pub name: String,
    /// Centre of the scene's bounds in world coordinates, computed in f64.
    /// Positions below are stored relative to it.
    pub centre: DVec3,
    pub aabb: Aabb,
    /// The scene's up axis (glTF: +Y; the built-in assembly: +Z).
    pub up: DVec3,
    pub positions: Vec<[f32; 3]>,
    pub normals: Vec<[f32; 3]>,
    pub indices: Vec<u32>,
    pub objects: Vec<Object>,
    pub stats: SceneStats,
    /// Notes for the user: accepted extensions, skipped primitives.
    pub notes: Vec<String>,
    /// What `--segment` did, when it ran.
    pub segmentation: Option<segment::Summary>,
}

impl Scene {
    /// World-space (f64) position of a vertex.
    pub fn world_position(&self, vertex: u32) -> DVec3 {
        let p = self.positions[vertex as usize];
        self.centre + DVec3::new(p[0] as f64, p[1] as f64, p[2] as f64)
    }

    /// World-space positions of an object's vertices.
    pub fn object_points(&self, obj: &Object) -> impl Iterator<Item = DVec3> + Clone + '_ {
        (obj.first_vertex..obj.first_vertex + obj.vertex_count).map(|v| self.world_position(v))
    }

    pub fn object_by_name(&self, name: &str) -> Option<&Object> {
        self.objects.iter().find(|o| o.name == name)
    }

    /// The same scene moved by `offset` in world space. GPU positions are
    /// relative to the centre, so only the f64 placement changes.
    pub fn translated(mut self, offset: DVec3) -> Self {
        let shift = |b: &mut Aabb| {
            b.min += offset;
            b.max += offset;
        };
        self.centre += offset;
        shift(&mut self.aabb);
        for o in &mut self.objects {
            shift(&mut o.aabb);
            o.obb.centre += offset;
        }
        self
    }

    /// The whole scene as one object drawn with one call: the limit that
    /// per-object drawing is measured against.
    pub fn merged(&self) -> Scene {
        let points: Vec<DVec3> = (0..self.positions.len() as u32)
            .map(|v| self.world_position(v))
            .collect();
        let mut s = self.clone();
        s.objects = vec![Object {
            id: 1,
            name: format!("{} (merged)", self.name),
            node: None,
            draws: vec![Draw {
                first_index: 0,
                index_count: self.indices.len() as u32,
            }],
            first_vertex: 0,
            vertex_count: self.positions.len() as u32,
            aabb: self.aabb,
            obb: Obb::fit(&points),
        }];
        s.stats.draws = 1;
        s
    }

    /// Radius of the bounding sphere of the scene's AABB.
    pub fn radius(&self) -> f64 {
        (self.aabb.size().length() * 0.5).max(1e-30)
    }

    /// What a default framing needs: the bounding sphere, the up axis and
    /// the corners of every object's oriented box.
    pub fn bounds(&self) -> Bounds {
        Bounds {
            sphere: BoundingSphere {
                centre: self.aabb.centre(),
                radius: self.radius(),
            },
            up: self.up,
            points: self.objects.iter().flat_map(|o| o.obb.corners()).collect(),
        }
    }
}
