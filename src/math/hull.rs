//! Convex hulls in f64: quickhull in 3D, monotone chain in 2D.
//!
//! The hull only guides the choice of box axes; boxes are always measured
//! on every input point afterwards. That is why a point may be dropped when
//! it lies within the tolerance of the hull, or when adding it would need a
//! horizon that rounding has made non-simple: the hull stays a closed,
//! consistently wound triangle mesh, and what it misses is within rounding of
//! it.

use std::collections::HashSet;
use std::hash::{BuildHasherDefault, Hasher};

use glam::{DVec2, DVec3};

/// Distances below this fraction of the point set's diagonal count as zero.
/// Meshes stored in f32 carry noise of about 1e-7 of their size; a smaller
/// tolerance would turn every noisy flat face into a crowd of slivers.
pub const REL_TOLERANCE: f64 = 1e-6;

/// What the points span.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Dim {
    Empty,
    Point,
    /// Collinear; the hull's two points are the ends.
    Segment,
    /// Coplanar; the hull's points are a counter-clockwise polygon seen from
    /// the side `normal` points to.
    Polygon {
        normal: DVec3,
    },
    Solid,
}

/// A convex hull: vertices taken from the input, and for `Solid` a closed
/// triangle mesh wound counter-clockwise seen from outside.
#[derive(Clone, Debug)]
pub struct Hull {
    pub dim: Dim,
    pub points: Vec<DVec3>,
    /// Triangles over `points`: the closed surface (`Solid`) or a fan over
    /// the polygon (`Polygon`); empty otherwise.
    pub triangles: Vec<[u32; 3]>,
    /// For `Solid`: across edge k of triangle t (from vertex k to k+1) lies
    /// triangle `neighbours[t][k]`.
    pub neighbours: Vec<[u32; 3]>,
    /// Unit outward normals of the triangles (`Solid`), or the polygon's
    /// normal repeated.
    pub normals: Vec<DVec3>,
    /// The distance tolerance the hull was built with.
    pub tolerance: f64,
}

impl Hull {
    /// The convex hull of `points`. Non-finite points are ignored.
    pub fn new(points: &[DVec3]) -> Self {
        build(&distinct_finite(points))
    }

    /// The area of triangle `t`.
    pub fn triangle_area(&self, t: usize) -> f64 {
        let [a, b, c] = self.triangles[t].map(|i| self.points[i as usize]);
        (b - a).cross(c - a).length() * 0.5
    }

    /// For each vertex, its neighbours along hull edges (compressed rows:
    /// `offsets[v]..offsets[v + 1]` index `targets`).
    pub fn vertex_graph(&self) -> (Vec<u32>, Vec<u32>) {
        let n = self.points.len();
        let mut count = vec![0u32; n + 1];
        for t in &self.triangles {
            for &v in t {
                count[v as usize + 1] += 1;
            }
        }
        for k in 0..n {
            count[k + 1] += count[k];
        }
        let mut fill = count.clone();
        let mut targets = vec![0u32; count[n] as usize];
        for t in &self.triangles {
            // Every directed edge appears once in a closed mesh, so each
            // neighbour is stored once per vertex.
            for k in 0..3 {
                let (a, b) = (t[k] as usize, t[(k + 1) % 3]);
                targets[fill[a] as usize] = b;
                fill[a] += 1;
            }
        }
        (count, targets)
    }
}

/// The finite points, each position once, in first-seen order. Meshes
/// repeat a position for every normal it has (three times at a box corner),
/// and every repeat would otherwise travel through the conflict lists.
pub fn distinct_finite(points: &[DVec3]) -> Vec<DVec3> {
    let mut seen: HashSet<[u64; 3], BuildHasherDefault<BitsHasher>> =
        HashSet::with_capacity_and_hasher(points.len(), Default::default());
    points
        .iter()
        .copied()
        // +0.0 and −0.0 are one position.
        .map(|p| p + DVec3::ZERO)
        .filter(|p| p.is_finite() && seen.insert(p.to_array().map(f64::to_bits)))
        .collect()
}

/// A multiply-rotate hash for bit patterns. The set only tests membership,
/// so its order never shows; the default hasher would cost more than the
/// hull itself, and crafted collisions could only slow it down.
#[derive(Default)]
struct BitsHasher(u64);

impl Hasher for BitsHasher {
    fn finish(&self) -> u64 {
        self.0
    }

    fn write(&mut self, bytes: &[u8]) {
        for chunk in bytes.chunks(8) {
            let mut word = [0u8; 8];
            word[..chunk.len()].copy_from_slice(chunk);
            self.write_u64(u64::from_le_bytes(word));
        }
    }

    fn write_u64(&mut self, x: u64) {
        self.0 = (self.0.rotate_left(5) ^ x).wrapping_mul(0x517C_C1B7_2722_0A95);
    }
}

fn build(pts: &[DVec3]) -> Hull {
    let empty = |dim, points: Vec<DVec3>, tolerance| Hull {
        dim,
        points,
        triangles: Vec::new(),
        neighbours: Vec::new(),
        normals: Vec::new(),
        tolerance,
    };
    if pts.is_empty() {
        return empty(Dim::Empty, Vec::new(), 0.0);
    }
    let (lo, hi) = pts.iter().fold((pts[0], pts[0]), |(lo, hi), &p| (lo.min(p), hi.max(p)));
    let magnitude = lo.abs().max(hi.abs()).max_element();
    let rounding = magnitude * 64.0 * f64::EPSILON;
    let tol = ((hi - lo).length() * REL_TOLERANCE).max(rounding);

    // Initial simplex from the widest of the axis-extreme pairs.
    let mut ext = [0usize; 6];
    for (i, p) in pts.iter().enumerate() {
        for k in 0..3 {
            if p[k] < pts[ext[2 * k]][k] {
                ext[2 * k] = i;
            }
            if p[k] > pts[ext[2 * k + 1]][k] {
                ext[2 * k + 1] = i;
            }
        }
    }
    let (mut i0, mut i1, mut best) = (ext[0], ext[1], -1.0);
    for k in 0..3 {
        let d = pts[ext[2 * k]].distance_squared(pts[ext[2 * k + 1]]);
        if d > best {
            (i0, i1, best) = (ext[2 * k], ext[2 * k + 1], d);
        }
    }
    if best.sqrt() <= tol {
        return empty(Dim::Point, vec![pts[0]], tol);
    }
    let dir = (pts[i1] - pts[i0]).normalize();
    let (mut i2, mut far) = (i0, -1.0);
    for (i, &p) in pts.iter().enumerate() {
        let d = (p - pts[i0]).reject_from_normalized(dir).length_squared();
        if d > far {
            (i2, far) = (i, d);
        }
    }
    if far.sqrt() <= tol {
        // The true ends: the extremes along the line, not the axis extremes.
        let (mut a, mut b) = (pts[i0], pts[i0]);
        let (mut ta, mut tb) = (f64::INFINITY, f64::NEG_INFINITY);
        for &p in pts {
            let t = (p - pts[i0]).dot(dir);
            if t < ta {
                (a, ta) = (p, t);
            }
            if t > tb {
                (b, tb) = (p, t);
            }
        }
        return empty(Dim::Segment, vec![a, b], tol);
    }
    let normal = (pts[i1] - pts[i0]).cross(pts[i2] - pts[i0]).normalize();
    let (mut i3, mut off) = (i0, 0.0f64);
    for (i, &p) in pts.iter().enumerate() {
        let d = (p - pts[i0]).dot(normal);
        if d.abs() > off.abs() {
            (i3, off) = (i, d);
        }
    }
    if off.abs() <= tol {
        return polygon(pts, pts[i0], normal, tol);
    }
    Quickhull::new(pts, [i0, i1, i2, i3], tol, rounding).run()
}

/// The planar case: a 2D hull in the plane through `origin` with `normal`.
fn polygon(pts: &[DVec3], origin: DVec3, normal: DVec3, tol: f64) -> Hull {
    let (u, v) = normal.any_orthonormal_pair();
    let flat: Vec<DVec2> = pts
        .iter()
        .map(|&p| DVec2::new((p - origin).dot(u), (p - origin).dot(v)))
        .collect();
    let order = convex_hull_2d(&flat);
    let points: Vec<DVec3> = order.iter().map(|&i| pts[i as usize]).collect();
    let triangles: Vec<[u32; 3]> = (1..points.len().saturating_sub(1) as u32)
        .map(|k| [0, k, k + 1])
        .collect();
    // u × v = normal, so counter-clockwise in (u, v) is counter-clockwise
    // seen from the normal's side.
    let normals = vec![normal; triangles.len()];
    Hull {
        dim: Dim::Polygon { normal },
        points,
        triangles,
        neighbours: Vec::new(),
        normals,
        tolerance: tol,
    }
}

/// Indices of the convex hull of 2D points, counter-clockwise, starting at
/// the leftmost point (the lowest of those), without collinear points. Fewer than three
/// distinct points give the distinct ones (one or two).
pub fn convex_hull_2d(p: &[DVec2]) -> Vec<u32> {
    let (mut scratch, mut hull) = (Vec::new(), Vec::new());
    convex_hull_2d_into(p, &mut scratch, &mut hull);
    hull
}

/// [`convex_hull_2d`] into `hull`, with `scratch` for the sort: no
/// allocation once the buffers have grown.
pub fn convex_hull_2d_into(p: &[DVec2], scratch: &mut Vec<u32>, hull: &mut Vec<u32>) {
    let idx = scratch;
    idx.clear();
    idx.extend(0..p.len() as u32);
    idx.sort_unstable_by(|&a, &b| {
        let (pa, pb) = (p[a as usize], p[b as usize]);
        pa.x.total_cmp(&pb.x).then(pa.y.total_cmp(&pb.y)).then(a.cmp(&b))
    });
    // Points closer than rounding of the extent are one point: the rims of
    // a cylinder seen along its axis land on each other up to rounding, and
    // an edge between two such points has a meaningless direction.
    let extent = p.iter().fold(0.0f64, |m, q| m.max(q.abs().max_element()));
    let merge = extent * 1e-12;
    idx.dedup_by(|a, b| {
        let d = p[*a as usize] - p[*b as usize];
        d.x.abs() <= merge && d.y.abs() <= merge
    });
    hull.clear();
    if idx.len() < 3 {
        hull.extend_from_slice(idx);
        return;
    }
    // A turn below about 1e-12 radians counts as straight, for the same
    // reason: its vertex adds only a rounding-sized edge.
    let turns_left = |o: u32, a: u32, b: u32| {
        let (o, a, b) = (p[o as usize], p[a as usize], p[b as usize]);
        let (u, v) = (a - o, b - o);
        u.perp_dot(v) > 1e-12 * (u.length() * v.length())
    };
    for pass in 0..2 {
        let start = hull.len();
        for k in 0..idx.len() {
            let i = if pass == 0 { idx[k] } else { idx[idx.len() - 1 - k] };
            while hull.len() >= start + 2 && !turns_left(hull[hull.len() - 2], hull[hull.len() - 1], i) {
                hull.pop();
            }
            hull.push(i);
        }
        // Each chain's last point starts the other chain.
        hull.pop();
    }
    if hull.len() < 3 {
        // All collinear: the two ends.
        hull.clear();
        hull.extend([idx[0], idx[idx.len() - 1]]);
    }
}

const NONE: u32 = u32::MAX;

struct Face {
    v: [u32; 3],
    n: DVec3,
    d: f64,
    adj: [u32; 3],
    /// First point of this face's conflict list (linked through
    /// `Quickhull::next`), or `NONE`.
    head: u32,
    /// The list's furthest point and its distance, kept as points arrive.
    far: u32,
    far_dist: f64,
    alive: bool,
    /// Visit stamp of the horizon search that last found this face visible.
    seen: u32,
}

struct HorizonEdge {
    a: u32,
    b: u32,
    /// The face beyond the horizon and its edge index towards the visible side.
    beyond: u32,
    beyond_edge: usize,
}

struct Quickhull<'a> {
    pts: &'a [DVec3],
    tol: f64,
    /// What rounding alone can make of a zero distance. The horizon uses
    /// this, not `tol`: a face the eye is above by less than `tol` but
    /// treated as hidden would leave a reflex edge, and reflex edges let
    /// later points slip past the hull by far more than `tol`.
    rounding: f64,
    faces: Vec<Face>,
    /// Conflict lists as linked lists through the points: no allocation per
    /// face, and moving a point between faces is relinking it.
    next: Vec<u32>,
    pending: Vec<u32>,
    stamp: u32,
    /// Per point, the stamp of the horizon that last listed it.
    vertex_seen: Vec<u32>,
    visible: Vec<u32>,
    horizon: Vec<HorizonEdge>,
    stack: Vec<(u32, usize, usize)>,
    targets: Vec<u32>,
}

impl<'a> Quickhull<'a> {
    fn new(pts: &'a [DVec3], s: [usize; 4], tol: f64, rounding: f64) -> Self {
        let mut q = Self {
            pts,
            tol,
            rounding,
            // Hulls of meshes make a few faces per input point; growing the
            // list from empty would copy it a dozen times.
            faces: Vec::with_capacity(16 + 4 * pts.len().min(1 << 16)),
            next: vec![NONE; pts.len()],
            pending: Vec::new(),
            stamp: 0,
            vertex_seen: vec![0; pts.len()],
            visible: Vec::new(),
            horizon: Vec::new(),
            stack: Vec::new(),
            targets: Vec::new(),
        };
        let [a, b, c, d] = s.map(|i| i as u32);
        // Wind the base so that the apex is behind it.
        let base_n = (pts[s[1]] - pts[s[0]]).cross(pts[s[2]] - pts[s[0]]);
        let (b, c) = if base_n.dot(pts[s[3]] - pts[s[0]]) > 0.0 {
            (c, b)
        } else {
            (b, c)
        };
        // Base a-b-c; sides share its edges reversed.
        let tris = [[a, b, c], [b, a, d], [c, b, d], [a, c, d]];
        for t in tris {
            q.push_face(t);
        }
        // Neighbours by matching reversed edges among the four faces.
        for f in 0..4 {
            for k in 0..3 {
                let (x, y) = (tris[f][k], tris[f][(k + 1) % 3]);
                let g = (0..4)
                    .find(|&g| g != f && (0..3).any(|j| tris[g][j] == y && tris[g][(j + 1) % 3] == x))
                    .unwrap_or(f);
                q.faces[f].adj[k] = g as u32;
            }
        }
        let simplex = [a, b, c, d];
        for i in 0..pts.len() as u32 {
            if !simplex.contains(&i) {
                q.assign(i, &[0, 1, 2, 3]);
            }
        }
        q.pending = (0..4).filter(|&f| q.faces[f as usize].head != NONE).collect();
        q
    }

    fn push_face(&mut self, v: [u32; 3]) -> u32 {
        let [p0, p1, p2] = v.map(|i| self.pts[i as usize]);
        // The cross product of the two shorter edges loses least to rounding.
        let (a, b, c) = (p1 - p0, p2 - p1, p0 - p2);
        let (la, lb, lc) = (a.length_squared(), b.length_squared(), c.length_squared());
        let n = if la >= lb && la >= lc {
            b.cross(c)
        } else if lb >= lc {
            c.cross(a)
        } else {
            a.cross(b)
        };
        let len = n.length();
        let n = if len > 0.0 && len.is_finite() {
            n * (1.0 / len)
        } else {
            DVec3::ZERO
        };
        let d = n.dot((p0 + p1 + p2) / 3.0);
        self.faces.push(Face {
            v,
            n,
            d,
            adj: [NONE; 3],
            head: NONE,
            far: NONE,
            far_dist: f64::NEG_INFINITY,
            alive: true,
            seen: 0,
        });
        self.faces.len() as u32 - 1
    }

    fn dist(&self, f: u32, p: u32) -> f64 {
        let f = &self.faces[f as usize];
        f.n.dot(self.pts[p as usize]) - f.d
    }

    /// Puts a point on the conflict list of the first face it is outside of;
    /// a point outside none is inside the hull (within the tolerance).
    fn assign(&mut self, p: u32, faces: &[u32]) {
        for &f in faces {
            let d = self.dist(f, p);
            if d > self.tol {
                let face = &mut self.faces[f as usize];
                self.next[p as usize] = face.head;
                face.head = p;
                if d > face.far_dist {
                    (face.far, face.far_dist) = (p, d);
                }
                return;
            }
        }
    }

    fn run(mut self) -> Hull {
        while let Some(f) = self.pending.pop() {
            let face = &self.faces[f as usize];
            if !face.alive || face.head == NONE {
                continue;
            }
            let eye = face.far;
            if self.horizon(f, eye) {
                self.add(eye);
            } else {
                // The visible region is not a disk: rounding. The point is
                // within rounding of the hull; dropping it keeps the mesh sound.
                self.unlink(f, eye);
                self.refresh_far(f);
                if self.faces[f as usize].head != NONE {
                    self.pending.push(f);
                }
            }
        }
        self.finish()
    }

    /// Finds the furthest point of a face's list again after removing one.
    fn refresh_far(&mut self, f: u32) {
        let (mut far, mut far_dist) = (NONE, f64::NEG_INFINITY);
        let mut p = self.faces[f as usize].head;
        while p != NONE {
            let d = self.dist(f, p);
            if d > far_dist {
                (far, far_dist) = (p, d);
            }
            p = self.next[p as usize];
        }
        let face = &mut self.faces[f as usize];
        (face.far, face.far_dist) = (far, far_dist);
    }

    fn unlink(&mut self, f: u32, p: u32) {
        let head = self.faces[f as usize].head;
        if head == p {
            self.faces[f as usize].head = self.next[p as usize];
            return;
        }
        let mut q = head;
        while q != NONE {
            let n = self.next[q as usize];
            if n == p {
                self.next[q as usize] = self.next[p as usize];
                return;
            }
            q = n;
        }
    }

    /// Finds the faces `eye` sees (a connected set grown from `start`, into
    /// `self.visible`) and the boundary of that set in counter-clockwise
    /// order (into `self.horizon`); false when the boundary is not one
    /// simple loop.
    fn horizon(&mut self, start: u32, eye: u32) -> bool {
        self.stamp += 1;
        let stamp = self.stamp;
        self.visible.clear();
        self.horizon.clear();
        self.stack.clear();
        self.visible.push(start);
        self.faces[start as usize].seen = stamp;
        // Depth-first, each face's edges in order starting at the one it was
        // entered by: this emits the horizon as a loop.
        self.stack.push((start, 0, 0));
        while let Some(top) = self.stack.last_mut() {
            let (f, k0, i) = *top;
            if i == 3 {
                self.stack.pop();
                continue;
            }
            top.2 += 1;
            let k = (k0 + i) % 3;
            let g = self.faces[f as usize].adj[k];
            if self.faces[g as usize].seen == stamp {
                continue;
            }
            let Some(back) = self.faces[g as usize].adj.iter().position(|&x| x == f) else {
                return false;
            };
            if self.dist(g, eye) > self.rounding {
                self.faces[g as usize].seen = stamp;
                self.visible.push(g);
                self.stack.push((g, back, 0));
            } else {
                let fv = self.faces[f as usize].v;
                self.horizon.push(HorizonEdge {
                    a: fv[k],
                    b: fv[(k + 1) % 3],
                    beyond: g,
                    beyond_edge: back,
                });
            }
        }
        let n = self.horizon.len();
        if n < 3 {
            return false;
        }
        for k in 0..n {
            let a = self.horizon[k].a;
            if self.horizon[k].b != self.horizon[(k + 1) % n].a || self.vertex_seen[a as usize] == stamp {
                return false;
            }
            self.vertex_seen[a as usize] = stamp;
        }
        true
    }

    fn add(&mut self, eye: u32) {
        let first = self.faces.len() as u32;
        let n = self.horizon.len() as u32;
        let horizon = std::mem::take(&mut self.horizon);
        for (k, e) in horizon.iter().enumerate() {
            let f = self.push_face([e.a, e.b, eye]);
            let k = k as u32;
            self.faces[f as usize].adj = [e.beyond, first + (k + 1) % n, first + (k + n - 1) % n];
            self.faces[e.beyond as usize].adj[e.beyond_edge] = f;
        }
        // A face beyond the horizon may meet its new neighbour at a slightly
        // reflex angle, so a point can be outside it without being outside
        // any new face.
        let mut targets = std::mem::take(&mut self.targets);
        targets.clear();
        targets.extend(first..first + n);
        targets.extend(horizon.iter().map(|e| e.beyond));
        for k in 0..self.visible.len() {
            let f = self.visible[k];
            let face = &mut self.faces[f as usize];
            face.alive = false;
            let mut p = std::mem::replace(&mut face.head, NONE);
            while p != NONE {
                let after = self.next[p as usize];
                if p != eye {
                    self.assign(p, &targets);
                }
                p = after;
            }
        }
        for &f in &targets {
            if self.faces[f as usize].head != NONE {
                self.pending.push(f);
            }
        }
        self.targets = targets;
        self.horizon = horizon;
    }

    fn finish(self) -> Hull {
        let mut remap = vec![NONE; self.pts.len()];
        let mut face_id = vec![NONE; self.faces.len()];
        let mut points = Vec::new();
        let mut triangles = Vec::new();
        let mut normals = Vec::new();
        for (k, f) in self.faces.iter().enumerate() {
            if !f.alive {
                continue;
            }
            face_id[k] = triangles.len() as u32;
            let t = f.v.map(|v| {
                if remap[v as usize] == NONE {
                    remap[v as usize] = points.len() as u32;
                    points.push(self.pts[v as usize]);
                }
                remap[v as usize]
            });
            triangles.push(t);
            normals.push(f.n);
        }
        let neighbours = self
            .faces
            .iter()
            .filter(|f| f.alive)
            .map(|f| f.adj.map(|g| face_id[g as usize]))
            .collect();
        Hull {
            dim: Dim::Solid,
            points,
            triangles,
            neighbours,
            normals,
            tolerance: self.tol,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A small deterministic generator for test inputs.
    fn rng(seed: u64) -> impl FnMut() -> f64 {
        let mut s = seed;
        move || {
            s = s.wrapping_add(0x9E37_79B9_7F4A_7C15);
            let mut z = s;
            z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
            ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
        }
    }

    fn check_closed_convex(h: &Hull, input: &[DVec3]) {
        assert_eq!(h.dim, Dim::Solid);
        let nt = h.triangles.len();
        assert_eq!(nt, 2 * h.points.len() - 4, "Euler: a closed triangulated sphere");
        for t in 0..nt {
            for k in 0..3 {
                let g = h.neighbours[t][k] as usize;
                let (a, b) = (h.triangles[t][k], h.triangles[t][(k + 1) % 3]);
                assert!(
                    (0..3).any(|j| h.triangles[g][j] == b && h.triangles[g][(j + 1) % 3] == a),
                    "edge {a}-{b} of {t} not matched in {g}"
                );
            }
        }
        // Every input point is inside every face plane, within tolerance.
        for (t, tri) in h.triangles.iter().enumerate() {
            let n = h.normals[t];
            let d = n.dot(h.points[tri[0] as usize]);
            for &p in input {
                let e = n.dot(p) - d;
                assert!(
                    e <= 2.0 * h.tolerance,
                    "{p} is {e} outside face {t} (tolerance {})",
                    h.tolerance
                );
            }
        }
    }

    #[test]
    fn cube_with_interior_and_face_points() {
        let mut pts = Vec::new();
        for i in 0..8 {
            pts.push(DVec3::new((i & 1) as f64, ((i >> 1) & 1) as f64, ((i >> 2) & 1) as f64));
        }
        // Points on faces, on edges, inside, and duplicates.
        let mut r = rng(1);
        for _ in 0..200 {
            pts.push(DVec3::new(r(), r(), 0.0));
            pts.push(DVec3::new(1.0, r(), r()));
            pts.push(DVec3::new(r(), 0.0, 1.0));
            pts.push(DVec3::new(r(), r(), r()));
        }
        pts.extend_from_slice(&pts.clone()[..8]);
        let h = Hull::new(&pts);
        check_closed_convex(&h, &pts);
        // Every corner, and otherwise at most a few points that lie on an
        // edge (a hull keeps them when they came before the corners).
        for c in &pts[..8] {
            assert!(h.points.contains(c), "corner {c} missing");
        }
        assert!(h.points.len() <= 16, "{:?}", h.points);
        let on_edge = |p: &DVec3| p.to_array().iter().filter(|&&x| x == 0.0 || x == 1.0).count() >= 2;
        assert!(h.points.iter().all(on_edge), "{:?}", h.points);
    }

    #[test]
    fn random_sphere_points_are_all_on_the_hull() {
        let mut r = rng(7);
        let pts: Vec<DVec3> = (0..2000)
            .map(|_| {
                let z = 2.0 * r() - 1.0;
                let a = std::f64::consts::TAU * r();
                let s = (1.0 - z * z).sqrt();
                DVec3::new(s * a.cos(), s * a.sin(), z) * 3.0 + DVec3::new(1e3, -2e3, 5e2)
            })
            .collect();
        let h = Hull::new(&pts);
        check_closed_convex(&h, &pts);
        assert!(h.points.len() > 1900, "{} hull points", h.points.len());
    }

    /// The six faces of the unit cube sampled on an (n+1)² grid each.
    fn cube_surface_grid(n: u32) -> Vec<DVec3> {
        let mut pts = Vec::new();
        for i in 0..=n {
            for j in 0..=n {
                let (a, b) = (i as f64 / n as f64, j as f64 / n as f64);
                pts.extend([
                    DVec3::new(a, b, 0.0),
                    DVec3::new(a, b, 1.0),
                    DVec3::new(a, 0.0, b),
                    DVec3::new(a, 1.0, b),
                    DVec3::new(0.0, a, b),
                    DVec3::new(1.0, a, b),
                ]);
            }
        }
        pts
    }

    #[test]
    fn grid_of_coplanar_faces_stays_sound() {
        // Box faces sampled on a regular grid: many exactly coplanar and
        // cocircular points, the classic trap for horizon computation.
        let pts = cube_surface_grid(10);
        let h = Hull::new(&pts);
        check_closed_convex(&h, &pts);
    }

    /// Flat faces sampled densely with noise above the tolerance: the case
    /// where treating faces the eye is barely above as hidden broke the
    /// hull by thousands of tolerances.
    #[test]
    fn noisy_coplanar_faces_stay_convex() {
        let mut r = rng(11);
        let mut pts = cube_surface_grid(30);
        for p in pts.iter_mut() {
            *p += DVec3::new(r() - 0.5, r() - 0.5, r() - 0.5) * 1e-5;
        }
        let h = Hull::new(&pts);
        check_closed_convex(&h, &pts);
    }

    #[test]
    fn degenerate_inputs_are_classified() {
        assert_eq!(Hull::new(&[]).dim, Dim::Empty);
        assert_eq!(Hull::new(&[DVec3::ONE; 4]).dim, Dim::Point);
        let line: Vec<DVec3> = (0..9)
            .map(|k| DVec3::new(1.0, 2.0, 3.0) * ((k * 7 % 9) as f64))
            .collect();
        let h = Hull::new(&line);
        assert_eq!(h.dim, Dim::Segment);
        let ends = [h.points[0], h.points[1]];
        assert!(ends.contains(&DVec3::ZERO) && ends.contains(&(DVec3::new(1.0, 2.0, 3.0) * 8.0)));

        let mut r = rng(3);
        let square: Vec<DVec3> = (0..500)
            .map(|_| DVec3::new(r(), r(), 0.0))
            .chain([DVec3::ZERO, DVec3::X, DVec3::Y, DVec3::new(1.0, 1.0, 0.0)])
            .collect();
        let h = Hull::new(&square);
        assert!(matches!(h.dim, Dim::Polygon { .. }));
        assert_eq!(h.points.len(), 4);
        assert_eq!(h.triangles.len(), 2);

        let with_nan = [DVec3::ZERO, DVec3::NAN, DVec3::X, DVec3::new(f64::INFINITY, 0.0, 0.0)];
        assert_eq!(Hull::new(&with_nan).dim, Dim::Segment);
    }

    #[test]
    fn hull_2d_orders_and_drops_collinear() {
        let p = [
            DVec2::new(0.0, 0.0),
            DVec2::new(1.0, 0.0),
            DVec2::new(2.0, 0.0),
            DVec2::new(2.0, 2.0),
            DVec2::new(0.0, 2.0),
            DVec2::new(1.0, 1.0),
            DVec2::new(0.0, 2.0),
        ];
        assert_eq!(convex_hull_2d(&p), vec![0, 2, 3, 4]);
        assert_eq!(convex_hull_2d(&p[..3]), vec![0, 2]);
        assert_eq!(convex_hull_2d(&[DVec2::ONE, DVec2::ONE]), vec![0]);
        assert!(convex_hull_2d(&[]).is_empty());
    }

    #[test]
    fn vertex_graph_lists_each_neighbour_once() {
        let pts: Vec<DVec3> = (0..8)
            .map(|i| DVec3::new((i & 1) as f64, ((i >> 1) & 1) as f64, ((i >> 2) & 1) as f64))
            .collect();
        let h = Hull::new(&pts);
        let (off, tgt) = h.vertex_graph();
        for v in 0..h.points.len() {
            let mut n: Vec<u32> = tgt[off[v] as usize..off[v + 1] as usize].to_vec();
            let len = n.len();
            n.sort_unstable();
            n.dedup();
            assert_eq!(n.len(), len);
            assert!((3..=6).contains(&len));
        }
    }
}
