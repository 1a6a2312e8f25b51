//! The minimum-volume oriented box by Jylänki's exact algorithm (2015, "An
//! Exact Algorithm for Finding Minimum Oriented Bounding Boxes"): the
//! reference that tests and `projtex bench obb` measure every other method
//! against.
//!
//! O'Rourke (1985) showed that a minimal box has two adjacent faces flush
//! with hull edges. Jylänki enumerates every orientation that edges of the
//! hull fix uniquely:
//! 1. a box face flush with a hull face (two edges on one box face);
//! 2. two edges flush with opposite box faces (their common normal);
//! 3. three edges flush with three mutually adjacent box faces (a quadratic
//!    equation per edge triple).
//!
//! In 1 and 2 one box axis is fixed; the rest of the box is then the exact
//! minimum-area rectangle of the hull's outline along it (rotating calipers,
//! whose flush side is the third edge), so those cases are in-plane solves.
//! Case 3 solves for all three axes at once.
//!
//! What remains unproven is Jylänki's conjecture that no minimum is flush
//! with exactly two edges (O'Rourke's 1985 algorithm also minimises over
//! that one-parameter family); neither author found such a box, and the
//! benchmark finds none either: the old search reference never beats this
//! one by more than the hull's tolerance (1e-6 of the diagonal), for which
//! this box is exact.
//!
//! Cost, with E hull edges, V hull vertices and C the edges compatible with
//! one edge: O(E²) to pair the edges, O(E·V) for the in-plane solves and
//! O(E·C²) for the triples, so O(n³) at worst; about half a second for
//! ToyCar's hull of 1,594 vertices. Only tests and the benchmark call it.

use glam::DVec3;

use super::frames::{box_volume, degenerate_frame, facets, pca_frame, Frame, WORLD};
use super::hull::Hull;
use super::obb_search::{Context, Effort};

/// Triangles whose normals agree to this (cosine) lie in one plane: the edge
/// between them is inside a flat face, and that face is solved as a face.
/// Tighter than rounding of unit normals, so only truly coplanar
/// triangles merge; f32 noise leaves tiny but genuine dihedral angles, and
/// those edges stay.
const COPLANAR_COS: f64 = 1.0 - 1e-14;

/// Slack in the parameter tests, so that rounding never drops a
/// configuration: an extra candidate only costs time, a missing one
/// exactness.
const SLACK: f64 = 1e-9;

/// Candidates kept for measuring on every hull point at the end: a walk on
/// the vertex graph that stalled on a slightly non-convex hull can only
/// overestimate a box, so the best few by walk contain the best one.
const FINALISTS: usize = 8;

/// A hull edge with its Gauss arc: the outward normals of the planes that
/// support the hull along the edge, `b + t·(a − b)` normalised for t in
/// [0, 1], where `a` and `b` are the normals of the two faces at the edge.
struct Edge {
    dir: DVec3,
    a: DVec3,
    b: DVec3,
}

impl Edge {
    fn d(&self) -> DVec3 {
        self.a - self.b
    }

    /// Whether the unit direction `n`, perpendicular to the edge, lies on
    /// the arc (within `SLACK`).
    fn holds(&self, n: DVec3) -> bool {
        // n = α·a + β·b with α, β >= 0; the unit normals a and b span the
        // plane across the edge.
        let ab = self.a.dot(self.b);
        let (na, nb) = (n.dot(self.a), n.dot(self.b));
        let det = 1.0 - ab * ab;
        if det <= 1e-300 {
            return na >= 1.0 - SLACK;
        }
        let alpha = (na - nb * ab) / det;
        let beta = (nb - na * ab) / det;
        alpha >= -SLACK && beta >= -SLACK
    }
}

/// Axes of the minimum-volume box around the hull.
pub fn exact(hull: &Hull) -> Frame {
    if let Some(f) = degenerate_frame(hull) {
        return f;
    }
    let merged = facets(hull);
    let mut ctx = Context::new(hull, false, &merged);
    let mut found = Finalists::default();
    let pca = pca_frame(hull);
    for f in [WORLD, pca] {
        let v = ctx.volume(&f);
        found.offer(v, f);
    }

    // Case 1: a box face flush with each hull face (one normal per plane).
    for n in face_normals(hull) {
        if let Some((v, f)) = ctx.solve_axis(n, found.bound()) {
            found.offer(v, f);
        }
    }
    let edges = edges(hull);
    // Case 2: two edges on opposite faces; their common normal n has n on
    // one arc and −n on the other.
    let mut axes = Vec::new();
    for (i, e) in edges.iter().enumerate() {
        for g in &edges[i + 1..] {
            let Some(n) = e.dir.cross(g.dir).try_normalize() else {
                continue;
            };
            for n in [n, -n] {
                if e.holds(n) && g.holds(-n) {
                    axes.push(n);
                }
            }
        }
    }
    for n in axes {
        if let Some((v, f)) = ctx.solve_axis(n, found.bound()) {
            found.offer(v, f);
        }
    }
    // Case 3: three edges on mutually adjacent faces. Each pair of them must
    // be able to carry perpendicular normals.
    let compatible = compatible_pairs(&edges);
    let mut mark = vec![usize::MAX; edges.len()];
    for (i, ci) in compatible.iter().enumerate() {
        for &j in ci {
            mark[j] = i;
        }
        for &j in ci.iter().filter(|&&j| j > i) {
            for &k in compatible[j].iter().filter(|&&k| k > j) {
                if mark[k] != i {
                    continue;
                }
                for f in three_edge_frames(&edges[i], &edges[j], &edges[k]) {
                    let v = ctx.volume(&f);
                    found.offer(v, f);
                }
            }
        }
    }

    // The finalists measured on every hull point, then polished by exact
    // in-plane solves about their own axes (which can only shrink a box).
    let mut best = (f64::INFINITY, WORLD);
    for (_, f) in found.list {
        let v = box_volume(&hull.points, &f);
        if v < best.0 {
            best = (v, f);
        }
    }
    let (_, polished) = ctx.refine(best.1, best.0, &Effort::DEFAULT);
    if box_volume(&hull.points, &polished) < best.0 {
        polished
    } else {
        best.1
    }
}

/// The best few candidates by volume, in a fixed order on ties.
#[derive(Default)]
struct Finalists {
    list: Vec<(f64, Frame)>,
}

impl Finalists {
    fn offer(&mut self, v: f64, f: Frame) {
        if !v.is_finite() || (self.list.len() >= FINALISTS && v >= self.bound()) {
            return;
        }
        let at = self.list.partition_point(|c| c.0 <= v);
        self.list.insert(at, (v, f));
        self.list.truncate(FINALISTS);
    }

    /// What a candidate must beat to matter: the worst finalist once the
    /// list is full. In-plane solves use it to skip axes whose lower bound
    /// is above it.
    fn bound(&self) -> f64 {
        if self.list.len() < FINALISTS {
            f64::INFINITY
        } else {
            self.list[FINALISTS - 1].0
        }
    }
}

/// One normal per plane of the hull's surface (coplanar triangles merged).
fn face_normals(hull: &Hull) -> Vec<DVec3> {
    hull.coplanar_regions(COPLANAR_COS)
        .into_iter()
        .map(|(seed, _)| hull.normals[seed])
        .collect()
}

/// Every hull edge between two faces that are not coplanar, once.
fn edges(hull: &Hull) -> Vec<Edge> {
    let mut out = Vec::new();
    for (t, tri) in hull.triangles.iter().enumerate() {
        for k in 0..3 {
            let g = hull.neighbours[t][k] as usize;
            if g <= t {
                continue;
            }
            let (a, b) = (hull.normals[t], hull.normals[g]);
            if a.dot(b) >= COPLANAR_COS {
                continue;
            }
            let p = hull.points[tri[k] as usize];
            let q = hull.points[tri[(k + 1) % 3] as usize];
            if let Some(dir) = (q - p).try_normalize() {
                out.push(Edge { dir, a, b });
            }
        }
    }
    out
}

/// For each edge, the edges whose arcs hold a normal perpendicular to one
/// on its own arc. (b1 + t·d1)·(b2 + u·d2) is bilinear in (t, u), so it
/// has a zero on the unit square exactly when its corner values do not all
/// share a sign.
fn compatible_pairs(edges: &[Edge]) -> Vec<Vec<usize>> {
    let mut out = vec![Vec::new(); edges.len()];
    for (i, e) in edges.iter().enumerate() {
        for (j, g) in edges.iter().enumerate().skip(i + 1) {
            let c = [e.b.dot(g.b), e.a.dot(g.b), e.b.dot(g.a), e.a.dot(g.a)];
            let lo = c.iter().copied().fold(f64::INFINITY, f64::min);
            let hi = c.iter().copied().fold(f64::NEG_INFINITY, f64::max);
            if lo <= SLACK && hi >= -SLACK {
                out[i].push(j);
                out[j].push(i);
            }
        }
    }
    out
}

/// Products of polynomials of degree one in v: (x0 + x1·v)(y0 + y1·v).
fn mul(x: [f64; 2], y: [f64; 2]) -> [f64; 3] {
    [x[0] * y[0], x[0] * y[1] + x[1] * y[0], x[1] * y[1]]
}

/// The frames with normals n1, n2, n3 on the arcs of `e1`, `e2`, `e3`,
/// mutually perpendicular. With n_k = b_k + s_k·d_k, the conditions
/// n2·n3 = 0 and n1·n3 = 0 give u and t as ratios of linear functions of v,
/// and n1·n2 = 0, cleared of denominators, is a quadratic in v.
fn three_edge_frames(e1: &Edge, e2: &Edge, e3: &Edge) -> Vec<Frame> {
    let (b1, d1, b2, d2, b3, d3) = (e1.b, e1.d(), e2.b, e2.d(), e3.b, e3.d());
    // u = −(p + q·v)/(r + s·v), t = −(p' + q'·v)/(r' + s'·v).
    let (un, ud) = ([b2.dot(b3), b2.dot(d3)], [d2.dot(b3), d2.dot(d3)]);
    let (tn, td) = ([b1.dot(b3), b1.dot(d3)], [d1.dot(b3), d1.dot(d3)]);
    // b1·b2 + u·b1·d2 + t·d1·b2 + t·u·d1·d2 = 0, times ud·td.
    let terms = [
        (b1.dot(b2), mul(ud, td)),
        (-b1.dot(d2), mul(un, td)),
        (-d1.dot(b2), mul(tn, ud)),
        (d1.dot(d2), mul(un, tn)),
    ];
    let mut c = [0.0f64; 3];
    for (w, p) in terms {
        for k in 0..3 {
            c[k] += w * p[k];
        }
    }
    let mut out = Vec::new();
    for v in quadratic_roots(c[2], c[1], c[0]) {
        if !(-SLACK..=1.0 + SLACK).contains(&v) {
            continue;
        }
        let lin = |x: [f64; 2]| x[0] + x[1] * v;
        let (u, t) = (-lin(un) / lin(ud), -lin(tn) / lin(td));
        if !(-SLACK..=1.0 + SLACK).contains(&u) || !(-SLACK..=1.0 + SLACK).contains(&t) {
            continue;
        }
        let n1 = (b1 + d1 * t.clamp(0.0, 1.0)).try_normalize();
        let n2 = (b2 + d2 * u.clamp(0.0, 1.0)).try_normalize();
        let n3 = (b3 + d3 * v.clamp(0.0, 1.0)).try_normalize();
        let (Some(n1), Some(n2), Some(n3)) = (n1, n2, n3) else {
            continue;
        };
        // A root of the cleared equation where a denominator vanishes is
        // not a solution; real ones are perpendicular to rounding.
        if n1.dot(n2).abs() > 1e-6 || n1.dot(n3).abs() > 1e-6 || n2.dot(n3).abs() > 1e-6 {
            continue;
        }
        // Any orthonormal frame gives a box that holds the hull, so
        // straightening the rounding out is safe.
        let y = (n2 - n1 * n1.dot(n2)).normalize();
        out.push([n1, y, n1.cross(y)]);
    }
    out
}

/// Real roots of a·x² + b·x + c (a linear or constant equation when `a`
/// vanishes; none when every coefficient does, where any x solves it and
/// the configuration is not isolated).
fn quadratic_roots(a: f64, b: f64, c: f64) -> Vec<f64> {
    let scale = a.abs().max(b.abs()).max(c.abs());
    if scale == 0.0 || !scale.is_finite() {
        return Vec::new();
    }
    let (a, b, c) = (a / scale, b / scale, c / scale);
    if a.abs() < 1e-12 {
        return if b.abs() < 1e-12 { Vec::new() } else { vec![-c / b] };
    }
    let disc = b * b - 4.0 * a * c;
    if disc < -1e-12 {
        return Vec::new();
    }
    // The stable form: no cancellation between −b and the root.
    let q = -0.5 * (b + b.signum() * disc.max(0.0).sqrt());
    if q == 0.0 {
        return vec![0.0];
    }
    vec![q / a, c / q]
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::DQuat;

    fn volume(points: &[DVec3]) -> f64 {
        box_volume(points, &exact(&Hull::new(points)))
    }

    #[test]
    fn boxes_and_prisms_are_exact() {
        let rot = DQuat::from_euler(glam::EulerRot::XYZ, 0.4, -1.1, 0.7);
        let cube: Vec<DVec3> = crate::scene::shapes::cuboid(DVec3::new(3.0, 2.0, 0.5))
            .positions
            .iter()
            .map(|&p| rot * p)
            .collect();
        assert!((volume(&cube) - 3.0).abs() < 1e-9, "{}", volume(&cube));
        // A regular octagonal prism: the square around the octagon's flats.
        let prism = crate::scene::shapes::cylinder(1.0, 4.0, 8).positions;
        let flats = 2.0 * (std::f64::consts::PI / 8.0).cos();
        assert!(
            (volume(&prism) - flats * flats * 4.0).abs() < 1e-9,
            "{}",
            volume(&prism)
        );
    }

    #[test]
    fn a_tetrahedron_box_is_flush_with_three_edges() {
        // The regular tetrahedron's minimal box is the cube it is inscribed
        // in, whose faces hold its edges only (no face of the tetrahedron
        // lies on the box): case 3 or 2.
        let rot = DQuat::from_euler(glam::EulerRot::XYZ, 0.3, 0.2, -0.9);
        let tet: Vec<DVec3> = [
            DVec3::new(1.0, 1.0, 1.0),
            DVec3::new(1.0, -1.0, -1.0),
            DVec3::new(-1.0, 1.0, -1.0),
            DVec3::new(-1.0, -1.0, 1.0),
        ]
        .iter()
        .map(|&p| rot * p)
        .collect();
        assert!((volume(&tet) - 8.0).abs() < 1e-9, "{}", volume(&tet));
        // Case 3 alone finds it too: three edges on three adjacent faces.
        let hull = Hull::new(&tet);
        let all = edges(&hull);
        let compatible = compatible_pairs(&all);
        let mut best = f64::INFINITY;
        for (i, ci) in compatible.iter().enumerate() {
            for &j in ci.iter().filter(|&&j| j > i) {
                for &k in compatible[j].iter().filter(|&&k| k > j && ci.contains(&k)) {
                    for f in three_edge_frames(&all[i], &all[j], &all[k]) {
                        best = best.min(box_volume(&tet, &f));
                    }
                }
            }
        }
        assert!((best - 8.0).abs() < 1e-9, "{best}");
    }

    #[test]
    fn never_worse_than_the_search_reference() {
        let mut r = super::super::obb_search::SplitMix64(21);
        for k in 0..12 {
            let pts: Vec<DVec3> = (0..40 + 20 * k)
                .map(|_| DVec3::new(r.unit() * 3.0, r.unit() * 2.0, r.unit()) + DVec3::splat(r.unit() * 0.2))
                .collect();
            let q = r.rotation().unwrap();
            let pts: Vec<DVec3> = pts.iter().map(|&p| q * p).collect();
            let hull = Hull::new(&pts);
            let e = box_volume(&pts, &exact(&hull));
            let s = box_volume(&pts, &super::super::obb_search::search(&hull, &Effort::REFERENCE));
            assert!(e <= s * (1.0 + 1e-9), "set {k}: exact {e}, search {s}");
        }
    }

    #[test]
    fn quadratics_are_solved_stably() {
        let mut r = quadratic_roots(1.0, -3.0, 2.0);
        r.sort_by(f64::total_cmp);
        assert!((r[0] - 1.0).abs() < 1e-15 && (r[1] - 2.0).abs() < 1e-15, "{r:?}");
        assert_eq!(quadratic_roots(0.0, 2.0, -1.0), vec![0.5]);
        assert!(quadratic_roots(1.0, 0.0, 1.0).is_empty());
        assert!(quadratic_roots(0.0, 0.0, 0.0).is_empty());
        let r = quadratic_roots(1.0, -1e8, 1.0);
        assert!(r.iter().any(|&x| (x - 1e-8).abs() < 1e-20), "{r:?}");
    }
}
