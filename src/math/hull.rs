//! Convex hulls in f64: quickhull in 3D (in `quickhull.rs`), monotone chain
//! in 2D, and the classification of point sets that span less than 3D.
//!
//! The hull only guides the choice of box axes; boxes are always measured
//! on every input point afterwards. That is why a point may be dropped when
//! it lies within the tolerance of the hull, or when adding it would need a
//! horizon that rounding has made non-simple: the hull stays a closed,
//! consistently wound triangle mesh, and what it misses is within rounding of
//! it.

use std::collections::HashSet;

use glam::{DVec2, DVec3};

use super::fast_hash::Fast;
use super::quickhull::Quickhull;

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
    /// The triangles grouped by plane: from each triangle not yet grouped
    /// (the seed, in index order), every triangle reached across edges
    /// whose normal is within `cos` of the seed's. Each group is (seed,
    /// members), the seed first among them.
    pub fn coplanar_regions(&self, cos: f64) -> Vec<(usize, Vec<usize>)> {
        let mut done = vec![false; self.triangles.len()];
        let mut out = Vec::new();
        let mut stack = Vec::new();
        for t in 0..self.triangles.len() {
            if done[t] {
                continue;
            }
            done[t] = true;
            // Members in the order a depth-first walk reaches them, which
            // fixes the order sums over a region are taken in.
            let mut members = Vec::new();
            stack.push(t);
            while let Some(f) = stack.pop() {
                members.push(f);
                for &g in &self.neighbours[f] {
                    let g = g as usize;
                    if !done[g] && self.normals[g].dot(self.normals[t]) >= cos {
                        done[g] = true;
                        stack.push(g);
                    }
                }
            }
            out.push((t, members));
        }
        out
    }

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
    let mut seen: HashSet<[u64; 3], Fast> = HashSet::with_capacity_and_hasher(points.len(), Default::default());
    points
        .iter()
        .copied()
        // +0.0 and −0.0 are one position.
        .map(|p| p + DVec3::ZERO)
        .filter(|p| p.is_finite() && seen.insert(p.to_array().map(f64::to_bits)))
        .collect()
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
    let mesh = Quickhull::new(pts, [i0, i1, i2, i3], tol, rounding).run();
    Hull {
        dim: Dim::Solid,
        points: mesh.points,
        triangles: mesh.triangles,
        neighbours: mesh.neighbours,
        normals: mesh.normals,
        tolerance: tol,
    }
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
