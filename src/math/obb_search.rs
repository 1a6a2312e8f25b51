//! Searching for the axes of an oriented box: a hull-based search (the
//! default) and a slow, thorough reference search for tests and the
//! benchmark. The frames it starts from and compares with (world axes, PCA
//! over the convex hull's surface, the hull's flat faces) and the exact
//! answers for flat point sets are in [`super::frames`].
//!
//! The search works on the hull, where a box with one axis fixed has an
//! exact answer: the minimum-area rectangle of the hull's outline along
//! that axis (rotating calipers). A minimal box always has two adjacent
//! faces flush with hull edges (O'Rourke 1985); in technical parts it is
//! usually flush with a hull facet, and otherwise close to such a box
//! (Chang et al. 2011). So:
//! 1. candidates: the in-plane solves about the largest facets' normals
//!    and about the PCA axes, plus the PCA and world frames as they are;
//!    a solve is skipped when a cheap lower bound (height × shadow area)
//!    shows it cannot beat the seeds found so far;
//! 2. the best two seeds are refined by coordinate descent on rotations:
//!    the exact in-plane solve about each of the box's own axes in turn,
//!    which moves the other two axes to their best place; the reference
//!    adds a pattern search over small rotations (SO(3)) in between.
//!
//! Every choice here is deterministic: candidate order, tie breaks and the
//! reference's random rotations (a fixed-seed generator) depend on nothing
//! but the input.

use glam::{DQuat, DVec2, DVec3};

use super::frames::{
    box_volume, degenerate_frame, facets, frame_from_direction, min_area_rect, pca_frame, Frame, WORLD,
};
use super::hull::{convex_hull_2d_into, Hull};

/// Hulls with at most this many vertices are projected whole for an
/// in-plane solve instead of through their outline.
const SMALL_HULL: usize = 48;

/// Below this, a relative improvement is rounding, not progress.
const IMPROVES: f64 = 1.0 - 1e-12;

/// Settings of the search; the default method and the reference differ
/// only in how much they try.
#[derive(Clone, Copy, Debug)]
pub struct Effort {
    /// Largest facets whose normals are tried.
    pub facets: usize,
    /// Random rotations sampled (the reference's dense sampling).
    pub samples: usize,
    /// Best distinct candidates refined by local search.
    pub refined: usize,
    /// The local search stops when its rotation step falls below this (radians).
    pub min_step: f64,
    /// At most this many box evaluations per refined candidate in the
    /// pattern search (0: none).
    pub evaluations: usize,
    /// The local search's first rotation step (radians).
    pub first_step: f64,
    /// Rounds of exact in-plane solves alternating with the pattern search.
    pub rounds: usize,
    /// Also solve in-plane about the world axes (a part aligned with one
    /// of them offers that axis as a facet normal anyway).
    pub world_solves: bool,
    /// Measure boxes on every hull point instead of walking the hull's
    /// vertex graph (exact on any mesh, and slow).
    pub brute_force: bool,
    /// At most this many in-plane solves polish the best box: each tilts
    /// one of its axes a little towards another and solves about it.
    pub polish: usize,
    /// The first tilt of the polish (radians), halved while none helps.
    pub polish_step: f64,
    /// No polish for a box flush with a hull facet that covers at least
    /// this share of the box face it lies on: the in-plane solve about the
    /// facet's normal was exact, and such boxes are where flat-faced parts
    /// end up (a value above 1 polishes every box).
    pub flush_share: f64,
    /// The polish's finest tilt (radians) for boxes that are not thin.
    pub polish_floor: f64,
}

impl Effort {
    /// What `Obb::fit` uses. Chosen on the benchmark against the exact
    /// boxes: eight facets, the PCA axes and three rounds of in-plane solves
    /// on two seeds find flat-faced parts' boxes; the polish (at most 50
    /// solves, tilts from 0.1 down to 0.004 radians, finer for thin boxes,
    /// skipped for boxes flush with a large facet) finds curved parts'
    /// within 1%, for 10 to 25% more time. More facets, random
    /// rotations or the pattern search cost more and bought less.
    pub const DEFAULT: Self = Self {
        facets: 8,
        samples: 0,
        refined: 2,
        min_step: 1e-6,
        evaluations: 0,
        brute_force: false,
        first_step: 0.05,
        rounds: 3,
        world_solves: false,
        polish: 50,
        polish_step: 0.1,
        flush_share: 0.25,
        polish_floor: 4e-3,
    };

    /// The default without the polish: the default before curved parts
    /// were measured, kept for the benchmark to time against.
    pub const UNPOLISHED: Self = Self {
        polish: 0,
        ..Self::DEFAULT
    };

    /// Dense sampling of rotations, every facet up to 2000, and long local
    /// searches from many seeds, all measured on every hull point.
    pub const REFERENCE: Self = Self {
        facets: 2000,
        samples: 10_000,
        refined: 32,
        min_step: 1e-9,
        evaluations: 20_000,
        brute_force: true,
        first_step: 0.05,
        rounds: 20,
        world_solves: true,
        polish: 0,
        polish_step: 0.1,
        flush_share: 2.0,
        polish_floor: 1e-3,
    };
}

/// Axes of the box found by the hull-based search with the given effort.
pub fn search(hull: &Hull, effort: &Effort) -> Frame {
    if let Some(f) = degenerate_frame(hull) {
        return f;
    }
    let facets = facets(hull);
    let mut ctx = Context::new(hull, effort.brute_force, &facets);
    let pca = pca_frame(hull);
    let mut candidates: Vec<(f64, Frame)> = vec![(ctx.volume(&WORLD), WORLD), (ctx.volume(&pca), pca)];
    // Axes to solve in-plane about: the largest facets' normals first (a
    // minimal box is usually flush with one), then the PCA axes, which catch
    // curved, thin parts (a bent sheet's smallest principal axis is close to
    // its best normal) that have no large facet to offer.
    let mut axes: Vec<DVec3> = Vec::new();
    for &(n, _) in &facets {
        if axes.len() >= effort.facets {
            break;
        }
        if axes.iter().all(|c| c.dot(n).abs() <= 1.0 - 1e-9) {
            axes.push(n);
        }
    }
    axes.extend(pca);
    if effort.world_solves {
        axes.extend(WORLD);
    }
    // Only the seeds need exact volumes: a solve whose lower bound cannot
    // beat the seeds found so far is skipped.
    let seeds_wanted = effort.refined.max(1);
    let mut kept: Vec<f64> = candidates.iter().map(|c| c.0).collect();
    kept.sort_by(f64::total_cmp);
    for n in axes {
        let bound = kept.get(seeds_wanted - 1).copied().unwrap_or(f64::INFINITY);
        if let Some(c) = ctx.best_in_plane(n, bound) {
            let at = kept.partition_point(|&v| v <= c.0);
            kept.insert(at, c.0);
            candidates.push(c);
        }
    }
    let mut rng = SplitMix64(0x5EED_0BB5);
    for _ in 0..effort.samples {
        if let Some(q) = rng.rotation() {
            let f = [q * DVec3::X, q * DVec3::Y, q * DVec3::Z];
            candidates.push((ctx.volume(&f), f));
        }
    }
    // Stable: equal volumes keep candidate order, so ties break the same
    // way on every run.
    candidates.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut seeds: Vec<(f64, Frame)> = Vec::new();
    for c in candidates {
        if seeds.len() >= seeds_wanted {
            break;
        }
        if !c.0.is_finite() || seeds.iter().any(|s| same_frame(&s.1, &c.1)) {
            continue;
        }
        seeds.push(c);
    }
    // Seeds are compared on every hull point: a walk that stalled on a
    // slightly non-convex hull must not decide the winner. The world and PCA
    // frames take part too, so the result is never worse than either.
    let mut best = (box_volume(&hull.points, &WORLD), WORLD);
    let pca_volume = box_volume(&hull.points, &pca);
    if pca_volume < best.0 * IMPROVES {
        best = (pca_volume, pca);
    }
    for (v, f) in seeds {
        let (_, g) = ctx.refine(f, v, effort);
        let v = box_volume(&hull.points, &g);
        if v < best.0 * IMPROVES {
            best = (v, g);
        }
    }
    if effort.polish > 0 && !flush_with_facet(hull, &facets, &best.1, effort.flush_share) {
        let (_, g) = ctx.polish(best.1, best.0, effort);
        let v = box_volume(&hull.points, &g);
        if v < best.0 * IMPROVES {
            best = (v, g);
        }
    }
    best.1
}

/// Whether the box on `f` lies flush with one of the largest facets, which
/// covers at least `share` of the box face it lies on.
fn flush_with_facet(hull: &Hull, facets: &[(DVec3, f64)], f: &Frame, share: f64) -> bool {
    let mut lo = DVec3::splat(f64::INFINITY);
    let mut hi = DVec3::splat(f64::NEG_INFINITY);
    for p in &hull.points {
        let c = DVec3::new(p.dot(f[0]), p.dot(f[1]), p.dot(f[2]));
        lo = lo.min(c);
        hi = hi.max(c);
    }
    let e = hi - lo;
    let faces = [e.y * e.z, e.z * e.x, e.x * e.y];
    facets
        .iter()
        .take(8)
        .any(|&(n, area)| (0..3).any(|k| n.dot(f[k]).abs() > 1.0 - 1e-9 && area >= share * faces[k]))
}

/// Whether two frames describe the same box orientation (up to the order
/// and signs of their axes), within about a tenth of a degree.
fn same_frame(a: &Frame, b: &Frame) -> bool {
    a.iter().all(|x| b.iter().any(|y| x.dot(*y).abs() > 1.0 - 1e-6))
}

/// A seeded generator (splitmix64): fixed sequences on every platform.
pub struct SplitMix64(pub u64);

impl SplitMix64 {
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in [0, 1).
    pub fn unit(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }

    /// A uniformly distributed rotation (Shoemake 1992).
    pub fn rotation(&mut self) -> Option<DQuat> {
        let (u1, u2, u3) = (self.unit(), self.unit(), self.unit());
        let (a, b) = ((1.0 - u1).sqrt(), u1.sqrt());
        let (t2, t3) = (std::f64::consts::TAU * u2, std::f64::consts::TAU * u3);
        let q = DQuat::from_xyzw(a * t2.sin(), a * t2.cos(), b * t3.sin(), b * t3.cos());
        q.is_finite().then(|| q.normalize())
    }
}

/// What one search needs on a solid hull: scratch space for in-plane
/// solves, and the vertex graph for fast box measurement. The exact
/// search ([`super::obb_exact`]) shares it.
pub(super) struct Context<'h> {
    hull: &'h Hull,
    /// Each facet's normal times its area.
    facet_areas: Vec<DVec3>,
    brute_force: bool,
    offsets: Vec<u32>,
    targets: Vec<u32>,
    /// The extreme vertex last found along +axis and −axis of each slot.
    cache: [u32; 6],
    side: Vec<f64>,
    mark: Vec<u32>,
    stamp: u32,
    flat: Vec<DVec2>,
    walk_mark: Vec<u32>,
    walk_stamp: u32,
    queue: Vec<u32>,
    order: Vec<u32>,
    poly_idx: Vec<u32>,
    poly: Vec<DVec2>,
    solved: Vec<DVec3>,
    /// In-plane solves that got past the lower bound, for budgets.
    solves: usize,
}

impl<'h> Context<'h> {
    pub(super) fn new(hull: &'h Hull, brute_force: bool, facets: &[(DVec3, f64)]) -> Self {
        // Small hulls are measured point by point, which beats walking them.
        let brute_force = brute_force || hull.points.len() <= SMALL_HULL;
        let (offsets, targets) = if brute_force {
            (Vec::new(), Vec::new())
        } else {
            hull.vertex_graph()
        };
        // Scratch for outlines and walks, which small hulls never use.
        let big = hull.points.len() > SMALL_HULL;
        let sized = |n: usize| if big { n } else { 0 };
        Self {
            hull,
            facet_areas: facets.iter().map(|&(n, a)| n * a).collect(),
            brute_force,
            offsets,
            targets,
            cache: [0; 6],
            side: vec![0.0; sized(hull.triangles.len())],
            mark: vec![0; sized(hull.points.len())],
            stamp: 0,
            flat: Vec::new(),
            walk_mark: vec![0; sized(hull.points.len())],
            walk_stamp: 0,
            queue: Vec::new(),
            order: Vec::new(),
            poly_idx: Vec::new(),
            poly: Vec::new(),
            solved: Vec::new(),
            solves: 0,
        }
    }

    /// The vertex furthest along `w`, by steepest ascent on the hull's
    /// vertex graph from `start`. On a convex polytope a vertex with no
    /// better neighbour is the maximum, except on a plateau: a hull vertex
    /// inside a flat face has only equal neighbours along the face's normal.
    /// So where the ascent stalls, the plateau (values within the hull's
    /// tolerance) is searched for a way up.
    fn extreme(&mut self, w: DVec3, start: u32) -> (u32, f64) {
        let pts = &self.hull.points;
        let tol = self.hull.tolerance;
        let (mut v, mut best) = (start, w.dot(pts[start as usize]));
        loop {
            let mut step = v;
            for &u in &self.targets[self.offsets[v as usize] as usize..self.offsets[v as usize + 1] as usize] {
                let d = w.dot(pts[u as usize]);
                if d > best {
                    (step, best) = (u, d);
                }
            }
            if step != v {
                v = step;
                continue;
            }
            self.walk_stamp += 1;
            let stamp = self.walk_stamp;
            self.walk_mark[v as usize] = stamp;
            self.queue.clear();
            self.queue.push(v);
            let mut exit = None;
            'plateau: while let Some(x) = self.queue.pop() {
                for &u in &self.targets[self.offsets[x as usize] as usize..self.offsets[x as usize + 1] as usize] {
                    if self.walk_mark[u as usize] == stamp {
                        continue;
                    }
                    self.walk_mark[u as usize] = stamp;
                    let d = w.dot(pts[u as usize]);
                    if d > best {
                        exit = Some((u, d));
                        break 'plateau;
                    }
                    if d >= best - tol {
                        self.queue.push(u);
                    }
                }
            }
            match exit {
                Some((u, d)) => (v, best) = (u, d),
                None => return (v, best),
            }
        }
    }

    pub(super) fn volume(&mut self, f: &Frame) -> f64 {
        if self.brute_force {
            return box_volume(&self.hull.points, f);
        }
        let mut v = 1.0;
        for (k, &a) in f.iter().enumerate() {
            let (i, hi) = self.extreme(a, self.cache[2 * k]);
            let (j, lo) = self.extreme(-a, self.cache[2 * k + 1]);
            self.cache[2 * k] = i;
            self.cache[2 * k + 1] = j;
            v *= hi + lo;
        }
        v
    }

    /// The smallest box with one axis along `n`: the exact minimum-area
    /// rectangle of the hull's outline seen along `n`.
    /// The extent of the hull along `n`.
    fn height(&mut self, n: DVec3) -> f64 {
        if self.brute_force {
            let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
            for p in &self.hull.points {
                let d = p.dot(n);
                lo = lo.min(d);
                hi = hi.max(d);
            }
            return hi - lo;
        }
        let (i, hi) = self.extreme(n, self.cache[0]);
        let (j, lo) = self.extreme(-n, self.cache[1]);
        (self.cache[0], self.cache[1]) = (i, j);
        hi + lo
    }

    /// The smallest box with one axis along `n`, or `None` when `n` was
    /// solved before or when no such box can be smaller than `bound`: the
    /// box's volume is at least the hull's height along `n` times the area
    /// of its shadow along `n` (half the sum of |facet area · n|), which
    /// costs one pass over the facets instead of an outline and a sort.
    fn best_in_plane(&mut self, n: DVec3, bound: f64) -> Option<(f64, Frame)> {
        let n = n.try_normalize()?;
        // An axis solved before gives the same box again (to within 1.4e-5
        // radians, which moves a box by that fraction of its size), and one
        // ruled out stays ruled out: bounds only fall as the search goes on.
        if self.solved.iter().any(|s| s.dot(n).abs() > 1.0 - 1e-10) {
            return None;
        }
        self.solved.push(n);
        self.solve_axis(n, bound)
    }

    /// [`Self::best_in_plane`] about a unit axis, without the check for
    /// axes solved before (the exact search dedups its own, far more many).
    pub(super) fn solve_axis(&mut self, n: DVec3, bound: f64) -> Option<(f64, Frame)> {
        let height = self.height(n);
        if bound.is_finite() {
            let shadow = 0.5 * self.facet_areas.iter().map(|a| a.dot(n).abs()).sum::<f64>();
            if height * shadow >= bound * IMPROVES {
                return None;
            }
        }
        self.solves += 1;
        let h = self.hull;
        let (b1, b2) = n.any_orthonormal_pair();
        self.flat.clear();
        if h.points.len() <= SMALL_HULL {
            // Few points: projecting them all is cheaper than finding the outline.
            self.flat
                .extend(h.points.iter().map(|p| DVec2::new(p.dot(b1), p.dot(b2))));
            return self.finish_in_plane(n, b1, b2, height);
        }
        self.stamp += 1;
        let stamp = self.stamp;
        for (s, normal) in self.side.iter_mut().zip(&h.normals) {
            *s = normal.dot(n);
        }
        // The outline's vertices lie on edges between faces turned towards
        // and away from n, or on faces edge-on to n.
        for (t, tri) in h.triangles.iter().enumerate() {
            let st = self.side[t];
            if st.abs() <= 1e-12 {
                for &v in tri {
                    self.mark[v as usize] = stamp;
                }
                continue;
            }
            for k in 0..3 {
                let g = h.neighbours[t][k] as usize;
                if g > t && (st > 0.0) != (self.side[g] > 0.0) {
                    self.mark[tri[k] as usize] = stamp;
                    self.mark[tri[(k + 1) % 3] as usize] = stamp;
                }
            }
        }
        for (p, &m) in h.points.iter().zip(&self.mark) {
            if m == stamp {
                self.flat.push(DVec2::new(p.dot(b1), p.dot(b2)));
            }
        }
        self.finish_in_plane(n, b1, b2, height)
    }

    /// The minimum-area rectangle of the points in `self.flat` (coordinates
    /// on `b1`, `b2`) as a box with height `height` along `n`.
    fn finish_in_plane(&mut self, n: DVec3, b1: DVec3, b2: DVec3, height: f64) -> Option<(f64, Frame)> {
        convex_hull_2d_into(&self.flat, &mut self.order, &mut self.poly_idx);
        self.poly.clear();
        self.poly.extend(self.poly_idx.iter().map(|&i| self.flat[i as usize]));
        let (u2, area) = min_area_rect(&self.poly);
        let u = b1 * u2.x + b2 * u2.y;
        let f = [n, u, n.cross(u)];
        let v = area * height;
        v.is_finite().then_some((v, f))
    }

    /// Where coordinate descent stalls, every in-plane solve about the
    /// box's own axes gives the box back, yet tilting an axis can still
    /// help: the best box about a tilted axis is solved exactly. Tilts
    /// start at `polish_step` and halve when none helps.
    pub(super) fn polish(&mut self, mut f: Frame, mut vol: f64, effort: &Effort) -> (f64, Frame) {
        // A thin box's volume hangs on its thin axis to within the ratio of
        // its extents, so the tilts go that much finer. Coarse tilts of a
        // thin box fail on the lower bound, which costs little, so only
        // solves past it count against the budget.
        let ext = [self.height(f[0]), self.height(f[1]), self.height(f[2])];
        let lo = ext.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = ext.iter().copied().fold(0.0, f64::max);
        let floor = if hi > 0.0 {
            (0.01 * lo / hi).clamp(1e-7, 1e-3)
        } else {
            1e-3
        };
        let mut step = effort.polish_step;
        let first = self.solves;
        while step >= floor && self.solves - first < effort.polish {
            let mut moved = false;
            'trial: for j in 0..3 {
                for sign in [1.0, -1.0] {
                    let n = DQuat::from_axis_angle(f[j], sign * step) * f[(j + 1) % 3];
                    if let Some((v, g)) = self.solve_axis(n, vol) {
                        if v < vol * IMPROVES {
                            (f, vol) = (g, v);
                            moved = true;
                            break 'trial;
                        }
                    }
                }
            }
            if !moved {
                step *= 0.5;
            }
        }
        (vol, f)
    }

    /// Local search on rotations from `f`: pattern search over small
    /// rotations about the box axes and their diagonals, step halving, then
    /// the exact in-plane solve about each axis; repeated while either helps.
    pub(super) fn refine(&mut self, mut f: Frame, mut vol: f64, effort: &Effort) -> (f64, Frame) {
        let mut evaluations = 0usize;
        let mut step = effort.first_step;
        for _ in 0..effort.rounds {
            let before = vol;
            // Exact coordinate descent: the best rotation about each axis.
            for k in 0..3 {
                if let Some((v, g)) = self.best_in_plane(f[k], vol) {
                    if v < vol * IMPROVES {
                        (f, vol) = (g, v);
                    }
                }
            }
            // Then small rotations about the axes and their diagonals, which
            // can move all three axes at once.
            while step >= effort.min_step && evaluations < effort.evaluations {
                let s = std::f64::consts::FRAC_1_SQRT_2;
                let dirs = [
                    f[0],
                    f[1],
                    f[2],
                    (f[0] + f[1]) * s,
                    (f[0] - f[1]) * s,
                    (f[0] + f[2]) * s,
                    (f[0] - f[2]) * s,
                    (f[1] + f[2]) * s,
                    (f[1] - f[2]) * s,
                ];
                let mut moved = false;
                'trial: for d in dirs {
                    for sign in [1.0, -1.0] {
                        let q = DQuat::from_axis_angle(d, sign * step);
                        let g = orthonormalise(f.map(|a| q * a));
                        let v = self.volume(&g);
                        evaluations += 1;
                        if v < vol * IMPROVES {
                            (f, vol) = (g, v);
                            moved = true;
                            break 'trial;
                        }
                    }
                }
                if !moved {
                    step *= 0.5;
                }
            }
            if vol >= before * IMPROVES {
                break;
            }
            // Resume finer: the solves have moved near an optimum.
            step = (step * 8.0).min(effort.first_step * 0.25);
        }
        (vol, f)
    }
}

/// Gram–Schmidt, so that rounding in repeated rotations cannot accumulate.
fn orthonormalise(f: Frame) -> Frame {
    let x = f[0].normalize_or(DVec3::X);
    let y = (f[1] - x * x.dot(f[1])).normalize_or(frame_from_direction(x)[1]);
    [x, y, x.cross(y)]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rotations_are_uniform_enough_and_fixed() {
        let mut a = SplitMix64(1);
        let mut b = SplitMix64(1);
        let mut mean = DVec3::ZERO;
        for _ in 0..2000 {
            let q = a.rotation().unwrap();
            assert_eq!(q, b.rotation().unwrap());
            assert!((q.length() - 1.0).abs() < 1e-12);
            mean += q * DVec3::X;
        }
        assert!((mean / 2000.0).length() < 0.06, "{mean}");
    }
}
