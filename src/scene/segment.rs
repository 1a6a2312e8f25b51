//! Segmentation of single-mesh models: one mesh object becomes one object
//! per connected component (`components`), or per smooth region
//! (`angle=DEG`), so a scene exported as one mesh still gets one gradient
//! per part.
//!
//! Welding: the tolerance ε is [`WELD_RELATIVE`] of the object's box
//! diagonal. Vertices fall into cubic cells of side ε (a spatial hash of the
//! cell coordinates); vertices in one cell are welded, and vertices in
//! neighbouring cells when they are at most ε apart. So every pair closer
//! than ε is welded, and no pair farther than √3·ε unless a chain of such
//! pairs joins them. The test across cell borders keeps up to
//! [`CELL_REPRESENTATIVES`] distinct positions per cell: more only occur
//! when that many distinct vertices lie within √3·ε of each other, where a
//! weld across a border may then be missed (the mesh splits, nothing
//! merges), and the work per cell stays bounded.
//!
//! Components: triangles sharing a welded vertex are connected (union-find
//! over welded vertices, no recursion). Angle regions: triangles are joined
//! across a welded edge that exactly two triangles share, when the angle
//! between their face normals (the second flipped when the two windings
//! disagree) is at most DEG; non-manifold edges (three or more triangles)
//! and open borders join nothing. Degenerate triangles (no normal) join
//! across any manifold edge.
//!
//! Segments are numbered by their first triangle, so the result does not
//! depend on hashing order.

use std::collections::HashMap;
use std::time::Instant;

use glam::DVec3;
use serde::Serialize;

use super::{Draw, Object, Scene};
use crate::math::bounds::{Aabb, Obb};
use crate::math::fast_hash::Fast;

/// Welding tolerance relative to the object's box diagonal.
pub const WELD_RELATIVE: f64 = 1e-6;

/// Distinct positions per cell that the test across cell borders compares.
pub const CELL_REPRESENTATIVES: usize = 4;

/// The most objects segmentation may leave in a scene (the loader's limit
/// on mesh instances): an object whose segments would pass it stays whole.
pub const MAX_SEGMENTED_OBJECTS: usize = 1_000_000;

/// How meshes are split.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Mode {
    Components,
    /// Smooth regions: split also where the dihedral angle exceeds this
    /// many degrees.
    Angle(f64),
}

impl Mode {
    /// `components` or `angle=DEG` with DEG in [0, 180].
    pub fn parse(s: &str) -> Result<Mode, String> {
        if s == "components" {
            return Ok(Mode::Components);
        }
        if let Some(deg) = s.strip_prefix("angle=") {
            let d: f64 = deg
                .parse()
                .map_err(|_| format!("angle={deg}: not a number of degrees"))?;
            if !(0.0..=180.0).contains(&d) {
                return Err(format!("angle={deg}: the angle must lie in [0, 180] degrees"));
            }
            return Ok(Mode::Angle(d));
        }
        Err(format!("{s:?}: expected `components` or `angle=DEG`"))
    }

    pub fn describe(&self) -> String {
        match self {
            Mode::Components => "components".into(),
            Mode::Angle(d) => format!("angle={d}"),
        }
    }
}

/// The segment of every triangle, numbered 0.. in order of first triangle.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Labels {
    pub of_triangle: Vec<u32>,
    pub count: u32,
}

/// Segments a triangle mesh. Triangles whose corners are not indices into
/// `positions` form a segment of their own each (they cannot be joined).
pub fn segment_mesh(positions: &[DVec3], triangles: &[[u32; 3]], mode: Mode) -> Labels {
    let n = positions.len();
    let valid = |t: &[u32; 3]| t.iter().all(|&i| (i as usize) < n);
    let weld = weld(positions, triangles);
    let roots = match mode {
        Mode::Components => components(triangles, &weld, valid),
        Mode::Angle(deg) => {
            let edges = edge_table(positions.len(), triangles, &weld);
            angle_regions(positions, triangles, &edges, deg)
        }
    };
    number_by_first(&roots)
}

/// Renumbers arbitrary root ids 0.. in order of first appearance.
fn number_by_first(roots: &[u32]) -> Labels {
    let mut map: HashMap<u32, u32, Fast> = HashMap::default();
    let of_triangle = roots
        .iter()
        .map(|&r| {
            let next = map.len() as u32;
            *map.entry(r).or_insert(next)
        })
        .collect();
    Labels {
        of_triangle,
        count: map.len() as u32,
    }
}

/// Welded vertex ids: `of_vertex[v]` in 0..`count`.
pub struct Weld {
    pub of_vertex: Vec<u32>,
    pub count: u32,
    pub tolerance: f64,
}

/// Welds the vertices that triangles use (unused ones get ids too, so
/// indices stay valid).
pub fn weld(positions: &[DVec3], triangles: &[[u32; 3]]) -> Weld {
    let n = positions.len();
    let mut used = vec![false; n];
    for t in triangles {
        for &i in t {
            if let Some(u) = used.get_mut(i as usize) {
                *u = true;
            }
        }
    }
    let mut bounds = Aabb::EMPTY;
    for (p, _) in positions.iter().zip(&used).filter(|(p, u)| **u && p.is_finite()) {
        bounds = bounds.with_point(*p);
    }
    let diagonal = if bounds.min.x <= bounds.max.x {
        bounds.size().length()
    } else {
        0.0
    };
    let tolerance = WELD_RELATIVE * diagonal;
    // Cell coordinates relative to the box minimum lie in [0, 1e6], so 21
    // bits per axis hold them; the side is never zero, and a box of zero
    // size is one cell.
    let side = if tolerance > 0.0 && tolerance.is_finite() {
        tolerance
    } else {
        1.0
    };
    const AXIS: u64 = (1 << 21) - 1;
    let cell_of = |p: DVec3| -> [u64; 3] {
        let q = ((p - bounds.min) / side).floor();
        [q.x, q.y, q.z].map(|c| {
            if c.is_finite() && c > 0.0 {
                (c as u64).min(AXIS)
            } else {
                0
            }
        })
    };
    let key = |c: [u64; 3]| c[0] | c[1] << 21 | c[2] << 42;

    // Dense cell ids, and up to CELL_REPRESENTATIVES distinct positions each.
    let mut cells: HashMap<u64, u32, Fast> = HashMap::with_capacity_and_hasher(n / 2 + 1, Fast::default());
    let mut cell_keys: Vec<[u64; 3]> = Vec::new();
    let mut reps: Vec<[DVec3; CELL_REPRESENTATIVES]> = Vec::new();
    let mut rep_count: Vec<u8> = Vec::new();
    let mut of_vertex = vec![0u32; n];
    for (v, p) in positions.iter().enumerate() {
        let c = cell_of(*p);
        let next = cell_keys.len() as u32;
        let id = *cells.entry(key(c)).or_insert(next);
        if id == next {
            cell_keys.push(c);
            reps.push([DVec3::ZERO; CELL_REPRESENTATIVES]);
            rep_count.push(0);
        }
        let k = id as usize;
        let have = rep_count[k] as usize;
        if have < CELL_REPRESENTATIVES && used[v] && !reps[k][..have].contains(p) {
            reps[k][have] = *p;
            rep_count[k] += 1;
        }
        of_vertex[v] = id;
    }

    // Most neighbour cells are empty (ε is tiny): a bit per hashed cell key
    // answers those misses without probing the map.
    let bits_len = (cell_keys.len() * 16).next_power_of_two().max(64);
    let bit_of = |k: u64| {
        let h = (k ^ (k >> 31)).wrapping_mul(0x9E37_79B9_7F4A_7C15);
        (h >> 20) as usize & (bits_len - 1)
    };
    let mut occupied = vec![0u64; bits_len / 64];
    for c in &cell_keys {
        let b = bit_of(key(*c));
        occupied[b / 64] |= 1 << (b % 64);
    }
    let mut uf = UnionFind::new(cell_keys.len() as u32);
    let limit2 = tolerance * tolerance;
    for (k, c) in cell_keys.iter().enumerate() {
        let mine = &reps[k][..rep_count[k] as usize];
        if mine.is_empty() {
            continue;
        }
        // Half of the 26 neighbours: each pair of cells is tested once.
        for d in FORWARD {
            let nb = [0, 1, 2].map(|a| c[a] as i64 + d[a]);
            if nb.iter().any(|&x| x < 0 || x > AXIS as i64) {
                continue;
            }
            let k_nb = key(nb.map(|x| x as u64));
            let b = bit_of(k_nb);
            if occupied[b / 64] & (1 << (b % 64)) == 0 {
                continue;
            }
            let Some(&other) = cells.get(&k_nb) else {
                continue;
            };
            if uf.find(k as u32) == uf.find(other) {
                continue;
            }
            let theirs = &reps[other as usize][..rep_count[other as usize] as usize];
            if mine
                .iter()
                .any(|a| theirs.iter().any(|b| a.distance_squared(*b) <= limit2))
            {
                uf.union(k as u32, other);
            }
        }
    }
    // Compact the roots to 0..count.
    let mut dense = vec![u32::MAX; cell_keys.len()];
    let mut count = 0u32;
    for w in of_vertex.iter_mut() {
        let r = uf.find(*w) as usize;
        if dense[r] == u32::MAX {
            dense[r] = count;
            count += 1;
        }
        *w = dense[r];
    }
    Weld {
        of_vertex,
        count,
        tolerance,
    }
}

/// The 13 neighbour offsets that come after (0, 0, 0) in lexicographic order.
const FORWARD: [[i64; 3]; 13] = {
    let mut out = [[0i64; 3]; 13];
    let mut n = 0;
    let mut x = -1;
    while x <= 1 {
        let mut y = -1;
        while y <= 1 {
            let mut z = -1;
            while z <= 1 {
                if x > 0 || (x == 0 && (y > 0 || (y == 0 && z > 0))) {
                    out[n] = [x, y, z];
                    n += 1;
                }
                z += 1;
            }
            y += 1;
        }
        x += 1;
    }
    out
};

/// A welded edge (low, high): the first two triangles on it, the
/// direction each runs it in, and how many triangles share it.
struct Edge {
    first: u32,
    second: u32,
    forward_first: bool,
    forward_second: bool,
    uses: u32,
}

impl Edge {
    /// Shared by exactly two distinct triangles.
    fn manifold(&self) -> bool {
        self.uses == 2 && self.first != self.second
    }
}

/// The welded edges, found without hashing: half-edges are bucketed by
/// their lower welded vertex (a counting sort), and each bucket is grouped
/// by the higher one (sorted when it is large, so a vertex shared by a
/// huge fan costs k·log k, not k²).
fn edge_table(n: usize, triangles: &[[u32; 3]], weld: &Weld) -> Vec<Edge> {
    let half_edges = || {
        triangles.iter().enumerate().flat_map(move |(t, tri)| {
            let ok = tri.iter().all(|&i| (i as usize) < n);
            let w = if ok {
                tri.map(|i| weld.of_vertex[i as usize])
            } else {
                [0; 3]
            };
            (0..3).filter_map(move |e| {
                let (a, b) = (w[e], w[(e + 1) % 3]);
                (ok && a != b).then_some((a.min(b), a.max(b), t as u32, a < b))
            })
        })
    };
    let mut start = vec![0u32; weld.count as usize + 1];
    for (lo, ..) in half_edges() {
        start[lo as usize + 1] += 1;
    }
    for k in 0..weld.count as usize {
        start[k + 1] += start[k];
    }
    let mut fill = start.clone();
    let mut bucket = vec![(0u32, 0u32, false); start[weld.count as usize] as usize];
    for (lo, hi, t, forward) in half_edges() {
        bucket[fill[lo as usize] as usize] = (hi, t, forward);
        fill[lo as usize] += 1;
    }
    drop(fill);
    let mut edges: Vec<Edge> = Vec::with_capacity(bucket.len() / 2 + 1);
    for k in 0..weld.count as usize {
        let b = &mut bucket[start[k] as usize..start[k + 1] as usize];
        if b.len() > 16 {
            b.sort_unstable_by_key(|e| e.0);
        } else {
            // Insertion sort: buckets are a vertex's few edges.
            for i in 1..b.len() {
                let mut j = i;
                while j > 0 && b[j - 1].0 > b[j].0 {
                    b.swap(j - 1, j);
                    j -= 1;
                }
            }
        }
        let mut i = 0;
        while i < b.len() {
            let mut j = i + 1;
            while j < b.len() && b[j].0 == b[i].0 {
                j += 1;
            }
            let second = b.get(i + 1).filter(|_| j > i + 1);
            edges.push(Edge {
                first: b[i].1,
                second: second.map_or(0, |e| e.1),
                forward_first: b[i].2,
                forward_second: second.is_some_and(|e| e.2),
                uses: (j - i) as u32,
            });
            i = j;
        }
    }
    edges
}

/// Components: triangles sharing a welded vertex are connected. Returns a
/// root per triangle; invalid triangles get roots of their own past the
/// vertices.
fn components(triangles: &[[u32; 3]], weld: &Weld, valid: impl Fn(&[u32; 3]) -> bool) -> Vec<u32> {
    let mut uf = UnionFind::new(weld.count);
    for t in triangles.iter().filter(|t| valid(t)) {
        let [a, b, c] = t.map(|i| weld.of_vertex[i as usize]);
        uf.union(a, b);
        uf.union(a, c);
    }
    let mut extra = weld.count;
    triangles
        .iter()
        .map(|t| {
            if valid(t) {
                uf.find(weld.of_vertex[t[0] as usize])
            } else {
                extra += 1;
                extra
            }
        })
        .collect()
}

/// Region growing across smooth manifold edges; returns a root per
/// triangle.
fn angle_regions(positions: &[DVec3], triangles: &[[u32; 3]], edges: &[Edge], deg: f64) -> Vec<u32> {
    let n = positions.len();
    let cos_limit = deg.to_radians().cos();
    let mut uf = UnionFind::new(triangles.len() as u32);
    let normal = |t: &[u32; 3]| -> DVec3 {
        if t.iter().any(|&i| i as usize >= n) {
            return DVec3::ZERO;
        }
        let [a, b, c] = t.map(|i| positions[i as usize]);
        (b - a).cross(c - a).normalize_or_zero()
    };
    let mut normals: Vec<Option<DVec3>> = vec![None; triangles.len()];
    let mut normal_of = |t: u32| *normals[t as usize].get_or_insert_with(|| normal(&triangles[t as usize]));
    for e in edges.iter().filter(|e| e.manifold()) {
        let (n1, mut n2) = (normal_of(e.first), normal_of(e.second));
        // Consistent windings traverse a shared edge in opposite directions.
        if e.forward_first == e.forward_second {
            n2 = -n2;
        }
        let degenerate = n1 == DVec3::ZERO || n2 == DVec3::ZERO;
        // The slack keeps exact right angles on the joining side of 90°.
        if degenerate || n1.dot(n2) >= cos_limit - 1e-12 {
            uf.union(e.first, e.second);
        }
    }
    (0..triangles.len() as u32).map(|t| uf.find(t)).collect()
}

/// Union-find with path halving and union by size; iterative throughout.
pub struct UnionFind {
    parent: Vec<u32>,
    size: Vec<u32>,
}

impl UnionFind {
    pub fn new(n: u32) -> Self {
        Self {
            parent: (0..n).collect(),
            size: vec![1; n as usize],
        }
    }

    pub fn find(&mut self, mut x: u32) -> u32 {
        while self.parent[x as usize] != x {
            let grand = self.parent[self.parent[x as usize] as usize];
            self.parent[x as usize] = grand;
            x = grand;
        }
        x
    }

    pub fn union(&mut self, a: u32, b: u32) {
        let (mut a, mut b) = (self.find(a), self.find(b));
        if a == b {
            return;
        }
        if self.size[a as usize] < self.size[b as usize] {
            std::mem::swap(&mut a, &mut b);
        }
        self.parent[b as usize] = a;
        self.size[a as usize] += self.size[b as usize];
    }
}

/// What `--segment` did, for `info` and `render --json`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Summary {
    pub mode: String,
    pub weld_relative: f64,
    pub objects_before: usize,
    pub objects_after: usize,
    /// Objects that were split.
    pub split_objects: usize,
    /// Objects made from split ones.
    pub segments_made: usize,
    /// Objects left whole because their segments would pass
    /// [`MAX_SEGMENTED_OBJECTS`].
    pub kept_whole: usize,
    /// Labelling triangles (welding, components or regions).
    pub segment_ms: f64,
    /// Everything, with the new objects' vertex arrays and boxes.
    pub total_ms: f64,
}

/// The scene with every object split into its segments. An object of one
/// segment keeps its name; segments are named `<name>#<k>`. Ids are
/// renumbered 1.. in order; vertices shared by two segments are copied.
pub fn segment_scene(scene: &Scene, mode: Mode) -> Scene {
    let start = Instant::now();
    let mut segment_ms = 0.0;
    let mut out = Scene {
        name: scene.name.clone(),
        centre: scene.centre,
        aabb: scene.aabb,
        up: scene.up,
        positions: Vec::with_capacity(scene.positions.len()),
        normals: Vec::with_capacity(scene.normals.len()),
        indices: Vec::with_capacity(scene.indices.len()),
        objects: Vec::with_capacity(scene.objects.len()),
        stats: scene.stats.clone(),
        notes: scene.notes.clone(),
        segmentation: None,
    };
    let mut summary = Summary {
        mode: mode.describe(),
        weld_relative: WELD_RELATIVE,
        objects_before: scene.objects.len(),
        objects_after: 0,
        split_objects: 0,
        segments_made: 0,
        kept_whole: 0,
        segment_ms: 0.0,
        total_ms: 0.0,
    };
    // Per source vertex: its index in the object being written, stamped
    // with the segment it was written for.
    let mut remap: Vec<(u32, u32)> = vec![(u32::MAX, 0); scene.positions.len()];
    let mut stamp = 0u32;
    for (done, obj) in scene.objects.iter().enumerate() {
        let tris = object_triangles(scene, obj);
        let t0 = Instant::now();
        let labels = match &tris {
            Some((points, local)) => segment_mesh(points, local, mode),
            None => Labels {
                of_triangle: Vec::new(),
                count: 1,
            },
        };
        segment_ms += t0.elapsed().as_secs_f64() * 1e3;
        // Every object still to come needs at least one place.
        let later = scene.objects.len() - done - 1;
        let fits = out.objects.len() + labels.count as usize + later <= MAX_SEGMENTED_OBJECTS;
        let Some((_, local)) = tris.as_ref().filter(|_| labels.count > 1 && fits) else {
            summary.kept_whole += usize::from(labels.count > 1);
            copy_whole(scene, obj, &mut out, &mut remap, &mut stamp);
            continue;
        };
        summary.split_objects += 1;
        summary.segments_made += labels.count as usize;
        // Triangles by segment (a counting sort keeps their order).
        let mut start_of = vec![0u32; labels.count as usize + 1];
        for &l in &labels.of_triangle {
            start_of[l as usize + 1] += 1;
        }
        for k in 0..labels.count as usize {
            start_of[k + 1] += start_of[k];
        }
        let mut order = vec![0u32; labels.of_triangle.len()];
        let mut fill = start_of.clone();
        for (t, &l) in labels.of_triangle.iter().enumerate() {
            order[fill[l as usize] as usize] = t as u32;
            fill[l as usize] += 1;
        }
        for k in 0..labels.count as usize {
            let range = start_of[k] as usize..start_of[k + 1] as usize;
            let corners = order[range]
                .iter()
                .flat_map(|&t| local[t as usize].map(|i| obj.first_vertex + i));
            let name = format!("{}#{k}", obj.name);
            push_object(scene, name, obj.node, corners, None, &mut out, &mut remap, &mut stamp);
        }
    }
    out.stats.draws = out.objects.iter().map(|o| o.draws.len() as u64).sum();
    summary.objects_after = out.objects.len();
    summary.segment_ms = segment_ms;
    summary.total_ms = start.elapsed().as_secs_f64() * 1e3;
    if summary.kept_whole > 0 {
        out.notes.push(format!(
            "segmentation: {} object(s) left whole: their segments would pass {MAX_SEGMENTED_OBJECTS} objects",
            summary.kept_whole
        ));
    }
    out.segmentation = Some(summary);
    out
}

/// An object's world positions and its triangles in local vertex indices;
/// `None` when an index leaves the object's vertex range (not made by the
/// builder; such an object is kept whole).
#[allow(clippy::type_complexity)]
pub fn object_triangles(scene: &Scene, obj: &Object) -> Option<(Vec<DVec3>, Vec<[u32; 3]>)> {
    let points: Vec<DVec3> = scene.object_points(obj).collect();
    let mut tris = Vec::new();
    for d in &obj.draws {
        let range = d.first_index as usize..(d.first_index as usize).checked_add(d.index_count as usize)?;
        for t in scene.indices.get(range)?.chunks_exact(3) {
            let local = |i: u32| i.checked_sub(obj.first_vertex).filter(|&l| l < obj.vertex_count);
            tris.push([local(t[0])?, local(t[1])?, local(t[2])?]);
        }
    }
    Some((points, tris))
}

fn copy_whole(scene: &Scene, obj: &Object, out: &mut Scene, remap: &mut [(u32, u32)], stamp: &mut u32) {
    let corners = obj.draws.iter().flat_map(|d| {
        let r = d.first_index as usize..d.first_index as usize + d.index_count as usize;
        scene.indices.get(r).unwrap_or(&[]).iter().copied()
    });
    let bounds = Some((obj.aabb, obj.obb));
    push_object(scene, obj.name.clone(), obj.node, corners, bounds, out, remap, stamp);
    // Keep the object's draws (one per source primitive) as they were.
    if let Some(o) = out.objects.last_mut() {
        let mut first = o.draws[0].first_index;
        o.draws = obj
            .draws
            .iter()
            .map(|d| {
                let nd = Draw {
                    first_index: first,
                    index_count: d.index_count,
                };
                first += d.index_count;
                nd
            })
            .collect();
    }
}

/// Appends one object made of the triangles whose corners (source vertex
/// indices) `corners` lists; its vertices are copied in first-use order.
/// Its boxes are fitted unless given.
#[allow(clippy::too_many_arguments)]
fn push_object(
    scene: &Scene,
    name: String,
    node: Option<usize>,
    corners: impl Iterator<Item = u32>,
    bounds: Option<(Aabb, Obb)>,
    out: &mut Scene,
    remap: &mut [(u32, u32)],
    stamp: &mut u32,
) {
    *stamp = stamp.wrapping_add(1);
    let first_vertex = out.positions.len() as u32;
    let first_index = out.indices.len() as u32;
    let mut world = Vec::new();
    for v in corners {
        let slot = &mut remap[v as usize];
        if slot.1 != *stamp {
            *slot = (out.positions.len() as u32, *stamp);
            out.positions.push(scene.positions[v as usize]);
            out.normals
                .push(scene.normals.get(v as usize).copied().unwrap_or([0.0; 3]));
            if bounds.is_none() {
                world.push(scene.world_position(v));
            }
        }
        out.indices.push(slot.0);
    }
    let index_count = out.indices.len() as u32 - first_index;
    let (aabb, obb) = bounds.unwrap_or_else(|| (Aabb::from_points(&world), Obb::fit(&world)));
    out.objects.push(Object {
        id: out.objects.len() as u32 + 1,
        name,
        node,
        draws: vec![Draw {
            first_index,
            index_count,
        }],
        first_vertex,
        vertex_count: out.positions.len() as u32 - first_vertex,
        aabb,
        obb,
    });
}

#[cfg(test)]
mod tests;
