//! The scene's node instances, their geometry and the objects they become.
//!
//! Order: pick the scene, walk its tree (iteratively: a deep chain cannot
//! overflow the stack) collecting instances, check the object, vertex and
//! triangle budgets from accessor counts alone, then read each mesh once
//! and place it per instance. A vertex whose world position is not finite
//! is dropped with the triangles touching it, and counted.

use std::collections::HashMap;

use glam::{DMat3, DMat4, DQuat, DVec3};
use gltf_json::mesh::{Mode, Semantic};
use gltf_json::validation::Checked;

use super::accessors::{self, Use};
use super::checks::{self, get, NodeGraph, MAX_OBJECTS, MAX_TRIANGLES, MAX_VERTICES};
use super::{draco, instancing, Problem};
use crate::scene::builder::{Primitive, SceneBuilder};
use crate::scene::Scene;

/// World coordinates beyond this are treated like infinities: after
/// rebasing they would overflow f32 or make the camera's arithmetic lose
/// every digit. Real models stay below 1e7.
pub const MAX_COORDINATE: f64 = 1e30;

struct Instance {
    node: usize,
    mesh: usize,
    world: DMat4,
}

/// A primitive in the mesh's own coordinates, read once per mesh.
struct Local {
    positions: Vec<DVec3>,
    normals: Option<Vec<DVec3>>,
    /// Triangle list.
    indices: Vec<u32>,
    /// The vertex count the file declares (a Draco mesh may decode to a
    /// few more or fewer points).
    source_vertices: u64,
}

#[derive(Default)]
struct Counts {
    skipped_primitives: u64,
    dropped_vertices: u64,
    dropped_triangles: u64,
    skipped_objects: u64,
}

pub fn build(
    root: &gltf_json::Root,
    buffers: &[Vec<u8>],
    graph: &NodeGraph,
    name: String,
    notes: &mut Vec<String>,
) -> Result<Scene, Problem> {
    let roots = scene_roots(root, graph, notes)?;
    let instances = collect_instances(root, buffers, &roots)?;
    check_budget(root, &instances)?;
    let mut counts = Counts::default();
    let mut meshes: HashMap<usize, Vec<Option<Local>>> = HashMap::new();
    let mut builder = SceneBuilder::new(name);
    let (mut placed_vertices, mut placed_triangles) = (0u64, 0u64);
    for inst in &instances {
        // Each mesh is read once, however many nodes draw it.
        let locals = match meshes.entry(inst.mesh) {
            std::collections::hash_map::Entry::Occupied(e) => e.into_mut(),
            std::collections::hash_map::Entry::Vacant(e) => {
                let m = get(
                    &root.meshes,
                    inst.mesh,
                    || format!("nodes[{}].mesh", inst.node),
                    "meshes",
                )?;
                let prims = m
                    .primitives
                    .iter()
                    .enumerate()
                    .map(|(p, prim)| read_local(root, buffers, prim, &format!("meshes[{}].primitives[{p}]", inst.mesh)))
                    .collect::<Result<Vec<_>, _>>()?;
                e.insert(prims)
            }
        };
        let mut prims = Vec::new();
        for local in locals {
            match local {
                Some(l) => {
                    // The budget was checked from declared counts; a decoded
                    // Draco mesh may differ, so what is placed is held to
                    // the same limits before it is allocated.
                    placed_vertices += l.positions.len() as u64;
                    placed_triangles += l.indices.len() as u64 / 3;
                    checks::limit("the scene's placed vertices".into(), placed_vertices, MAX_VERTICES)?;
                    checks::limit("the scene's placed triangles".into(), placed_triangles, MAX_TRIANGLES)?;
                    prims.push(place(l, &inst.world, &mut counts));
                }
                None => counts.skipped_primitives += 1,
            }
        }
        let node = root.nodes.get(inst.node);
        let name = node
            .and_then(|n| n.name.clone())
            .or_else(|| root.meshes.get(inst.mesh).and_then(|m| m.name.clone()))
            .unwrap_or_else(|| format!("node_{}", inst.node));
        if !builder.add_object(name, Some(inst.node), prims) {
            counts.skipped_objects += 1;
        }
    }
    builder.skipped_primitives = counts.skipped_primitives;
    builder.notes = std::mem::take(notes);
    let mut scene = builder.build();
    scene.stats.dropped_vertices = counts.dropped_vertices;
    scene.stats.dropped_triangles = counts.dropped_triangles;
    scene.stats.skipped_objects = counts.skipped_objects;
    Ok(scene)
}

/// The default scene; else scene 0; else every parentless node, as the
/// spec leaves the choice to the application when `scene` is missing.
fn scene_roots(root: &gltf_json::Root, graph: &NodeGraph, notes: &mut Vec<String>) -> Result<Vec<usize>, Problem> {
    let scene = match root.scene {
        Some(s) => Some(get(&root.scenes, s.value(), || "scene".into(), "scenes")?),
        None => {
            let first = root.scenes.first();
            notes.push(if first.is_some() {
                "the file names no default scene: scene 0 is shown".into()
            } else {
                "the file has no scenes: every root node is shown".into()
            });
            first
        }
    };
    Ok(match scene {
        Some(s) => s.nodes.iter().map(|n| n.value()).collect(),
        None => graph.roots(),
    })
}

fn local_transform(node: &gltf_json::Node) -> DMat4 {
    if let Some(m) = node.matrix {
        return DMat4::from_cols_array(&m.map(f64::from));
    }
    let t = node.translation.unwrap_or([0.0; 3]).map(f64::from);
    let r = node.rotation.map_or([0.0, 0.0, 0.0, 1.0], |q| q.0).map(f64::from);
    let s = node.scale.unwrap_or([1.0; 3]).map(f64::from);
    DMat4::from_scale_rotation_translation(
        DVec3::from_array(s),
        DQuat::from_array(r).normalize(),
        DVec3::from_array(t),
    )
}

fn collect_instances(root: &gltf_json::Root, buffers: &[Vec<u8>], roots: &[usize]) -> Result<Vec<Instance>, Problem> {
    let mut out = Vec::new();
    // The graph check made this a forest: each node is met at most once.
    let mut stack: Vec<(usize, DMat4)> = roots.iter().rev().map(|&r| (r, DMat4::IDENTITY)).collect();
    while let Some((i, parent)) = stack.pop() {
        let node = get(
            &root.nodes,
            i,
            || format!("a child of a node walked to nodes[{i}]"),
            "nodes",
        )?;
        let world = parent * local_transform(node);
        if let Some(mesh) = node.mesh {
            let mesh = mesh.value();
            match instancing::of_node(root, i)? {
                None => {
                    checks::limit("the scene's object count".into(), out.len() as u64 + 1, MAX_OBJECTS)?;
                    out.push(Instance { node: i, mesh, world });
                }
                Some(inst) => {
                    checks::limit(
                        "the scene's object count (GPU instances included)".into(),
                        (out.len() as u64).saturating_add(inst.count),
                        MAX_OBJECTS,
                    )?;
                    for t in inst.transforms(root, buffers, i)? {
                        out.push(Instance {
                            node: i,
                            mesh,
                            world: world * t,
                        });
                    }
                }
            }
        }
        for c in node.children.iter().flatten().rev() {
            stack.push((c.value(), world));
        }
    }
    Ok(out)
}

fn mode_of(prim: &gltf_json::mesh::Primitive, what: &str) -> Result<Mode, Problem> {
    checks::valid(&prim.mode, || format!("{what}.mode"))
}

fn is_triangles(mode: Mode) -> bool {
    matches!(mode, Mode::Triangles | Mode::TriangleStrip | Mode::TriangleFan)
}

fn position_accessor(prim: &gltf_json::mesh::Primitive, what: &str) -> Result<usize, Problem> {
    prim.attributes
        .get(&Checked::Valid(Semantic::Positions))
        .map(|a| a.value())
        .ok_or_else(|| Problem::Malformed(format!("{what} has no POSITION attribute")))
}

/// Vertices and triangles the scene will have, from accessor counts alone.
fn check_budget(root: &gltf_json::Root, instances: &[Instance]) -> Result<(), Problem> {
    let mut per_mesh: HashMap<usize, u64> = HashMap::new();
    for inst in instances {
        *per_mesh.entry(inst.mesh).or_default() += 1;
    }
    let (mut vertices, mut triangles) = (0u64, 0u64);
    for (&m, &n) in &per_mesh {
        let mesh = get(&root.meshes, m, || "a node's mesh".into(), "meshes")?;
        for (p, prim) in mesh.primitives.iter().enumerate() {
            let what = format!("meshes[{m}].primitives[{p}]");
            let mode = mode_of(prim, &what)?;
            if !is_triangles(mode) {
                continue;
            }
            let v = accessors::accessor(
                root,
                position_accessor(prim, &what)?,
                &format!("{what}.attributes.POSITION"),
            )?
            .count
            .0;
            let idx = match prim.indices {
                Some(i) => {
                    accessors::accessor(root, i.value(), &format!("{what}.indices"))?
                        .count
                        .0
                }
                None => v,
            };
            let t = match mode {
                Mode::Triangles => idx / 3,
                _ => idx.saturating_sub(2),
            };
            vertices = vertices.saturating_add(v.saturating_mul(n));
            triangles = triangles.saturating_add(t.saturating_mul(n));
        }
    }
    checks::limit(
        format!("the scene has {vertices} vertices (summed over instances)"),
        vertices,
        MAX_VERTICES,
    )?;
    checks::limit(
        format!("the scene has {triangles} triangles (summed over instances)"),
        triangles,
        MAX_TRIANGLES,
    )?;
    // Under `ulimit -v` an allocation past the limit aborts: the peak is
    // known from the counts, so it is checked before anything is read.
    crate::host_memory::check(
        &format!("loading {triangles} triangles"),
        triangles.saturating_mul(LOADER_BYTES_PER_TRIANGLE),
    )
    .map_err(Problem::Memory)
}

/// The loader's peak per triangle placed: f64 world positions of unwelded
/// vertices, then the f32 copies and indices (GearboxAssy-draco: 71 MB of
/// resident memory for 646,064 triangles, 10 MB of it the process itself).
pub const LOADER_BYTES_PER_TRIANGLE: u64 = 100;

/// Reads one primitive in mesh coordinates; `None` for points and lines.
fn read_local(
    root: &gltf_json::Root,
    buffers: &[Vec<u8>],
    prim: &gltf_json::mesh::Primitive,
    what: &str,
) -> Result<Option<Local>, Problem> {
    let mode = mode_of(prim, what)?;
    if !is_triangles(mode) {
        return Ok(None);
    }
    let pos_acc = position_accessor(prim, what)?;
    let (positions, normals, raw, declared) = match draco::of_primitive(prim, what)? {
        Some(compressed) => {
            let declared = draco::declared_vertices(root, pos_acc, what)?;
            let d = compressed.decode(root, buffers, what)?;
            (d.positions, d.normals, Some(d.indices), Some(declared))
        }
        None => {
            let positions = accessors::read_vec::<3>(
                root,
                buffers,
                pos_acc,
                &format!("{what}.attributes.POSITION"),
                Use::Position,
            )?;
            let normals = prim
                .attributes
                .get(&Checked::Valid(Semantic::Normals))
                .map(|a| {
                    accessors::read_vec::<3>(
                        root,
                        buffers,
                        a.value(),
                        &format!("{what}.attributes.NORMAL"),
                        Use::Normal,
                    )
                })
                .transpose()?;
            let raw = prim
                .indices
                .map(|i| accessors::read_indices(root, buffers, i.value(), &format!("{what}.indices")))
                .transpose()?;
            (positions, normals, raw, None)
        }
    };
    let n = positions.len();
    let raw = raw.unwrap_or_else(|| (0..n as u32).collect());
    if let Some(bad) = raw.iter().find(|&&i| i as usize >= n) {
        return Err(Problem::Malformed(format!(
            "{what}: index {bad} out of range (vertex count {n})"
        )));
    }
    let normals = normals.filter(|v| v.len() == n);
    Ok(Some(Local {
        positions: positions.into_iter().map(DVec3::from_array).collect(),
        normals: normals.map(|v| v.into_iter().map(DVec3::from_array).collect()),
        indices: triangle_list(mode, &raw),
        source_vertices: declared.unwrap_or(n as u64),
    }))
}

fn usable(p: DVec3) -> bool {
    p.is_finite() && p.abs().max_element() <= MAX_COORDINATE
}

/// One primitive placed in world space, with unusable vertices and the
/// triangles touching them removed.
fn place(local: &Local, world: &DMat4, counts: &mut Counts) -> Primitive {
    let source_vertices = local.source_vertices;
    let positions: Vec<DVec3> = local.positions.iter().map(|&p| world.transform_point3(p)).collect();
    let normal_matrix = DMat3::from_mat4(*world).inverse().transpose();
    let normals = local.normals.as_ref().filter(|_| normal_matrix.is_finite()).map(|n| {
        n.iter()
            .map(|&v| (normal_matrix * v).normalize_or_zero())
            .collect::<Vec<_>>()
    });
    if positions.iter().all(|&p| usable(p)) {
        return Primitive {
            positions,
            normals,
            indices: local.indices.clone(),
            source_vertices,
        };
    }
    // Compact: old index → new index, None for a dropped vertex.
    let mut remap = Vec::with_capacity(positions.len());
    let mut kept = Vec::new();
    let mut kept_normals = normals.as_ref().map(|_| Vec::new());
    for (i, &p) in positions.iter().enumerate() {
        if usable(p) {
            remap.push(Some(kept.len() as u32));
            kept.push(p);
            if let (Some(out), Some(n)) = (kept_normals.as_mut(), normals.as_ref().and_then(|n| n.get(i))) {
                out.push(*n);
            }
        } else {
            remap.push(None);
            counts.dropped_vertices += 1;
        }
    }
    let mut indices = Vec::with_capacity(local.indices.len());
    for t in local.indices.chunks_exact(3) {
        let mapped: Option<Vec<u32>> = t.iter().map(|&i| remap.get(i as usize).copied().flatten()).collect();
        match mapped {
            Some(m) => indices.extend(m),
            None => counts.dropped_triangles += 1,
        }
    }
    Primitive {
        positions: kept,
        normals: kept_normals,
        indices,
        source_vertices,
    }
}

/// Converts strips and fans to lists; drops degenerate leftovers.
pub fn triangle_list(mode: Mode, idx: &[u32]) -> Vec<u32> {
    let at = |k: usize| idx.get(k).copied().unwrap_or(0);
    match mode {
        Mode::TriangleStrip => (2..idx.len())
            .flat_map(|k| {
                // Every other triangle is flipped to keep the winding.
                if k % 2 == 0 {
                    [at(k - 2), at(k - 1), at(k)]
                } else {
                    [at(k - 1), at(k - 2), at(k)]
                }
            })
            .collect(),
        Mode::TriangleFan => (2..idx.len()).flat_map(|k| [at(0), at(k - 1), at(k)]).collect(),
        _ => idx.get(..idx.len() / 3 * 3).unwrap_or_default().to_vec(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn strips_and_fans_become_lists() {
        assert_eq!(
            triangle_list(Mode::TriangleStrip, &[0, 1, 2, 3]),
            vec![0, 1, 2, 2, 1, 3]
        );
        assert_eq!(triangle_list(Mode::TriangleFan, &[0, 1, 2, 3]), vec![0, 1, 2, 0, 2, 3]);
        assert_eq!(triangle_list(Mode::Triangles, &[0, 1, 2, 3]), vec![0, 1, 2]);
        assert!(triangle_list(Mode::TriangleStrip, &[0, 1]).is_empty());
    }

    #[test]
    fn non_finite_vertices_are_dropped_with_their_triangles() {
        let local = Local {
            positions: vec![DVec3::ZERO, DVec3::X, DVec3::Y, DVec3::splat(f64::NAN), DVec3::Z],
            normals: None,
            indices: vec![0, 1, 2, 1, 2, 3, 0, 2, 4],
            source_vertices: 5,
        };
        let mut c = Counts::default();
        let p = place(&local, &DMat4::IDENTITY, &mut c);
        assert_eq!((c.dropped_vertices, c.dropped_triangles), (1, 1));
        assert_eq!(p.positions.len(), 4);
        assert_eq!(p.indices, vec![0, 1, 2, 0, 2, 3]);
        assert_eq!(p.source_vertices, 5);
        let mut c = Counts::default();
        let p = place(&local, &DMat4::from_scale(DVec3::splat(1e31)), &mut c);
        assert!(p.indices.is_empty() && c.dropped_triangles == 3, "{:?}", p.indices);
    }
}
