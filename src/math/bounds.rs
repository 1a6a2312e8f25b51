//! Axis-aligned and oriented bounding boxes, computed in f64.
//!
//! [`Obb::fit`] is the default every object gets: the hull-based search of
//! [`super::obb_search`], which finds boxes within a few percent of the
//! smallest. PCA boxes and world-axis boxes ([`super::frames`]) stay
//! available as baselines ([`ObbMethod`]) for the benchmark.
//!
//! Axis order and signs follow fixed rules so that an object's default
//! gradient direction is the same on every run and every machine:
//! - axes are sorted longest first, but extents within [`EXTENT_TIE`] of
//!   each other count as equal, and among equal ones the axis most aligned
//!   with world X wins, then world Y, then world Z ([`prefer_axis`]);
//! - each axis has its largest component positive ([`canonical_sign`]).

use glam::DVec3;

use super::frames::{self, Frame, WORLD};
use super::hull::Hull;
use super::obb_exact;
use super::obb_search::{self, Effort};

/// Extents closer than this fraction of the larger one count as equal when
/// axes are ordered: a cylinder's two radial extents differ by tessellation
/// alone, and which of them is "longest" must not hinge on that.
pub const EXTENT_TIE: f64 = 0.01;

/// The default box is the axis-aligned one when that is at most this much
/// larger: a part modelled on world axes keeps world-aligned gradients
/// instead of tilting them by degrees for a fraction of a percent (the
/// engine's finned cylinders would tilt by 2.2° for 0.1%).
pub const WORLD_SNAP: f64 = 0.01;

/// Components closer than this count as equal in the axis rules, so that
/// rounding in a fit cannot flip an exactly symmetric choice.
const COMPONENT_TIE: f64 = 1e-9;

/// How [`Obb::fit_with`] chooses the axes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ObbMethod {
    /// World axes: the axis-aligned box.
    World,
    /// Principal axes of the vertices (biased towards densely tessellated
    /// regions).
    PcaVertices,
    /// Principal axes of the convex hull's surface.
    PcaHull,
    /// The hull-based search (the default).
    Search,
    /// The search without its polish (the default until curved parts were
    /// measured), for the benchmark to compare and time against.
    Unpolished,
    /// The slow, thorough search that was the benchmark's reference before
    /// the exact method; kept to show that it never beats the exact one.
    Reference,
    /// The exact minimum-volume box (Jylänki 2015, [`super::obb_exact`]),
    /// which tests and the benchmark compare with.
    Exact,
}

impl ObbMethod {
    pub const ALL: [Self; 7] = [
        Self::World,
        Self::PcaVertices,
        Self::PcaHull,
        Self::Search,
        Self::Unpolished,
        Self::Reference,
        Self::Exact,
    ];

    pub fn name(self) -> &'static str {
        match self {
            Self::World => "aabb",
            Self::PcaVertices => "pca-vertices",
            Self::PcaHull => "pca-hull",
            Self::Search => "search",
            Self::Unpolished => "unpolished",
            Self::Reference => "search-ref",
            Self::Exact => "exact",
        }
    }
}

/// A sphere that holds something: what a camera frames.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BoundingSphere {
    pub centre: DVec3,
    pub radius: f64,
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Aabb {
    pub min: DVec3,
    pub max: DVec3,
}

impl Aabb {
    pub const EMPTY: Self = Self {
        min: DVec3::splat(f64::INFINITY),
        max: DVec3::splat(f64::NEG_INFINITY),
    };

    pub fn from_points(points: &[DVec3]) -> Self {
        points.iter().fold(Self::EMPTY, |b, &p| b.with_point(p))
    }

    pub fn with_point(self, p: DVec3) -> Self {
        Self {
            min: self.min.min(p),
            max: self.max.max(p),
        }
    }

    pub fn union(self, o: Self) -> Self {
        Self {
            min: self.min.min(o.min),
            max: self.max.max(o.max),
        }
    }

    pub fn is_empty(&self) -> bool {
        self.min.x > self.max.x
    }

    pub fn centre(&self) -> DVec3 {
        if self.is_empty() {
            DVec3::ZERO
        } else {
            (self.min + self.max) * 0.5
        }
    }

    pub fn size(&self) -> DVec3 {
        if self.is_empty() {
            DVec3::ZERO
        } else {
            self.max - self.min
        }
    }
}

/// An oriented box: `axes` are unit, orthonormal, sorted by extent
/// (longest first, extents within 1% ordered by [`prefer_axis`]), each with
/// a deterministic sign ([`canonical_sign`]). `half_extents` follow `axes`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Obb {
    pub centre: DVec3,
    pub axes: [DVec3; 3],
    pub half_extents: DVec3,
}

impl Obb {
    /// The eight corners; bit 0, 1, 2 of the index picks the sign along
    /// axes 0, 1, 2.
    pub fn corners(&self) -> [DVec3; 8] {
        std::array::from_fn(|k| {
            let s = |bit: usize| if k & bit == 0 { -1.0 } else { 1.0 };
            let h = self.half_extents;
            self.centre + self.axes[0] * (h.x * s(1)) + self.axes[1] * (h.y * s(2)) + self.axes[2] * (h.z * s(4))
        })
    }

    /// The default box: the hull-based search.
    pub fn fit(points: &[DVec3]) -> Self {
        Self::fit_with(points, ObbMethod::Search)
    }

    /// A box by the given method. Non-finite points are ignored; the box
    /// contains every other point.
    pub fn fit_with(points: &[DVec3], method: ObbMethod) -> Self {
        // The hull and `around` skip non-finite points themselves.
        let axes = match method {
            ObbMethod::World => WORLD,
            ObbMethod::PcaVertices => {
                let finite: Vec<DVec3> = points.iter().copied().filter(|p| p.is_finite()).collect();
                pca_axes(&finite)
            }
            ObbMethod::PcaHull => frames::pca_frame(&Hull::new(points)),
            ObbMethod::Search => return Self::searched(points, &Effort::DEFAULT),
            ObbMethod::Unpolished => return Self::searched(points, &Effort::UNPOLISHED),
            ObbMethod::Reference => obb_search::search(&Hull::new(points), &Effort::REFERENCE),
            ObbMethod::Exact => obb_exact::exact(&Hull::new(points)),
        };
        Self::around(points, axes)
    }

    /// The search's box, or the axis-aligned one when that is at most
    /// [`WORLD_SNAP`] larger.
    fn searched(points: &[DVec3], effort: &Effort) -> Self {
        let found = Self::around(points, obb_search::search(&Hull::new(points), effort));
        let world = Self::around(points, WORLD);
        if world.measure_against(&found) <= found.measure_against(&found) * (1.0 + WORLD_SNAP) {
            world
        } else {
            found
        }
    }

    /// The tightest box with the given orthonormal axes, its axes ordered
    /// and signed by the rules in the module documentation.
    pub fn around(points: &[DVec3], axes: Frame) -> Self {
        let mut lo = DVec3::splat(f64::INFINITY);
        let mut hi = DVec3::splat(f64::NEG_INFINITY);
        for &p in points {
            if !p.is_finite() {
                continue;
            }
            let c = DVec3::new(p.dot(axes[0]), p.dot(axes[1]), p.dot(axes[2]));
            lo = lo.min(c);
            hi = hi.max(c);
        }
        if lo.x > hi.x {
            lo = DVec3::ZERO;
            hi = DVec3::ZERO;
        }
        let mid = (lo + hi) * 0.5;
        let half = (hi - lo) * 0.5;
        let axes_signed = axes.map(canonical_sign);
        let order = axis_order(half, &axes_signed);
        let mut half_sorted = DVec3::ZERO;
        for (slot, &k) in order.iter().enumerate() {
            half_sorted[slot] = half[k];
        }
        let centre = axes[0] * mid.x + axes[1] * mid.y + axes[2] * mid.z;
        Self {
            centre,
            axes: order.map(|k| axes_signed[k]),
            half_extents: half_sorted,
        }
    }

    pub fn volume(&self) -> f64 {
        8.0 * self.half_extents.x * self.half_extents.y * self.half_extents.z
    }

    /// What compares this box with `other`'s kind: volume, or surface area
    /// when `other` is flat (thinnest extent below 1e-6 of its longest),
    /// where every volume is zero up to rounding.
    pub fn measure_against(&self, other: &Obb) -> f64 {
        if other.half_extents.z <= other.half_extents.x * 1e-6 {
            self.area()
        } else {
            self.volume()
        }
    }

    /// Surface area: what compares flat boxes, whose volume is zero.
    pub fn area(&self) -> f64 {
        let e = self.half_extents * 2.0;
        2.0 * (e.x * e.y + e.y * e.z + e.z * e.x)
    }

    pub fn longest_axis(&self) -> DVec3 {
        self.axes[0]
    }
}

/// Flips `v` so that its largest-magnitude component is positive (the first
/// such component on ties, within rounding), making axis signs independent
/// of the fit.
pub fn canonical_sign(v: DVec3) -> DVec3 {
    let a = v.abs();
    let top = a.max_element();
    let k = (0..3).find(|&k| a[k] >= top - COMPONENT_TIE).unwrap_or(0);
    if v[k] < 0.0 {
        -v
    } else {
        v
    }
}

/// Whether axis `a` goes before axis `b` when their extents tie: the one
/// more aligned with world X, then with world Y, then with world Z; `false`
/// when they tie on all three, so that the incoming order decides.
pub fn prefer_axis(a: DVec3, b: DVec3) -> bool {
    for k in 0..3 {
        let (x, y) = (a[k].abs(), b[k].abs());
        if x > y + COMPONENT_TIE {
            return true;
        }
        if y > x + COMPONENT_TIE {
            return false;
        }
    }
    false
}

/// The order of three axes, longest first, with extents within
/// [`EXTENT_TIE`] of the longest remaining one decided by [`prefer_axis`].
pub fn axis_order(half: DVec3, axes: &[DVec3; 3]) -> [usize; 3] {
    let mut left = vec![0usize, 1, 2];
    let mut order = [0usize; 3];
    for slot in order.iter_mut() {
        let top = left.iter().map(|&k| half[k]).fold(f64::NEG_INFINITY, f64::max);
        let tied = left.iter().copied().filter(|&k| half[k] >= top * (1.0 - EXTENT_TIE));
        let pick = tied
            .reduce(|a, b| if prefer_axis(axes[b], axes[a]) { b } else { a })
            .unwrap_or(left[0]);
        *slot = pick;
        left.retain(|&k| k != pick);
    }
    order
}

/// The longest axis of an axis-aligned box of the given size, by the same
/// tie rule as oriented boxes (so X before Y before Z within 1%).
pub fn longest_world_axis(size: DVec3) -> DVec3 {
    let axes = [DVec3::X, DVec3::Y, DVec3::Z];
    axes[axis_order(size.abs(), &axes)[0]]
}

/// The two most distant points (the set's diameter), or `None` for an
/// empty set. Exact when the hull has at most [`DIAMETER_EXACT`] vertices;
/// beyond that, the best pair among the extremes along 400 directions,
/// at least 0.99 of the diameter: the diameter lies within 8° of one of
/// them, and that direction's extremes are at least cos 8° apart.
pub fn diameter(points: &[DVec3]) -> Option<(DVec3, DVec3)> {
    let hull = Hull::new(points);
    let p = &hull.points;
    if p.is_empty() {
        return None;
    }
    let candidates: Vec<DVec3> = if p.len() <= DIAMETER_EXACT {
        p.clone()
    } else {
        let mut idx: Vec<usize> = fibonacci_directions(400)
            .flat_map(|d| {
                let key = |&i: &usize| p[i].dot(d);
                let lo = (0..p.len()).min_by(|a, b| key(a).total_cmp(&key(b)));
                let hi = (0..p.len()).max_by(|a, b| key(a).total_cmp(&key(b)));
                [lo, hi]
            })
            .flatten()
            .collect();
        idx.sort_unstable();
        idx.dedup();
        idx.into_iter().map(|i| p[i]).collect()
    };
    let mut best = (candidates[0], candidates[0], -1.0);
    for (i, &a) in candidates.iter().enumerate() {
        for &b in &candidates[i + 1..] {
            let d = a.distance_squared(b);
            if d > best.2 {
                best = (a, b, d);
            }
        }
    }
    Some((best.0, best.1))
}

/// Hulls up to this many vertices get an exact (quadratic) diameter.
pub const DIAMETER_EXACT: usize = 3000;

/// `n` directions spread evenly over the upper half sphere (a Fibonacci
/// spiral): enough for extremes both ways.
fn fibonacci_directions(n: usize) -> impl Iterator<Item = DVec3> {
    let golden = std::f64::consts::PI * (3.0 - 5f64.sqrt());
    (0..n).map(move |k| {
        let z = (k as f64 + 0.5) / n as f64;
        let r = (1.0 - z * z).sqrt();
        let a = golden * k as f64;
        DVec3::new(r * a.cos(), r * a.sin(), z)
    })
}

/// Principal axes of the point covariance (f64, Jacobi eigenvectors).
fn pca_axes(points: &[DVec3]) -> [DVec3; 3] {
    if points.is_empty() {
        return WORLD;
    }
    let n = points.len() as f64;
    let mean = points.iter().fold(DVec3::ZERO, |s, &p| s + p) / n;
    let mut c = [[0.0f64; 3]; 3];
    for &p in points {
        let d = p - mean;
        for (i, row) in c.iter_mut().enumerate() {
            for (j, v) in row.iter_mut().enumerate() {
                *v += d[i] * d[j];
            }
        }
    }
    frames::frame_from_covariance(c)
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::DQuat;

    fn box_points(size: DVec3, rot: DQuat, offset: DVec3) -> Vec<DVec3> {
        let mut pts = Vec::new();
        for i in 0..8 {
            let c = DVec3::new(
                if i & 1 == 0 { -0.5 } else { 0.5 },
                if i & 2 == 0 { -0.5 } else { 0.5 },
                if i & 4 == 0 { -0.5 } else { 0.5 },
            );
            pts.push(offset + rot * (c * size));
        }
        pts
    }

    #[test]
    fn rotated_box_is_recovered() {
        let rot = DQuat::from_euler(glam::EulerRot::XYZ, 0.3, 0.7, -0.4);
        let pts = box_points(DVec3::new(4.0, 2.0, 1.0), rot, DVec3::new(10.0, -3.0, 1e3));
        let obb = Obb::fit(&pts);
        assert!((obb.volume() - 8.0).abs() < 1e-6, "volume {}", obb.volume());
        assert!((obb.half_extents - DVec3::new(2.0, 1.0, 0.5)).abs().max_element() < 1e-9);
        let long = rot * DVec3::X;
        assert!(obb.longest_axis().dot(long).abs() > 1.0 - 1e-9);
        assert!((obb.centre - DVec3::new(10.0, -3.0, 1e3)).length() < 1e-9);
    }

    #[test]
    fn degenerate_sets_never_nan() {
        let sets: Vec<Vec<DVec3>> = vec![
            vec![],
            vec![DVec3::splat(2.0)],
            vec![DVec3::ZERO; 5],
            vec![DVec3::ZERO, DVec3::new(1.0, 1.0, 0.0), DVec3::new(3.0, 3.0, 0.0)],
            vec![DVec3::ZERO, DVec3::X, DVec3::Y, DVec3::new(1.0, 1.0, 0.0)],
        ];
        for pts in sets {
            let o = Obb::fit(&pts);
            assert!(o.centre.is_finite() && o.half_extents.is_finite(), "{pts:?}");
            for a in o.axes {
                assert!((a.length() - 1.0).abs() < 1e-9, "{pts:?} {o:?}");
            }
            assert!(o.axes[0].cross(o.axes[1]).dot(o.axes[2]).abs() > 1.0 - 1e-9);
        }
    }

    #[test]
    fn line_gets_its_direction() {
        let d = DVec3::new(1.0, 2.0, 2.0) / 3.0;
        let pts: Vec<DVec3> = (0..10).map(|k| d * k as f64).collect();
        let o = Obb::fit(&pts);
        assert!(o.longest_axis().dot(d) > 1.0 - 1e-9);
    }

    fn contains_all(o: &Obb, pts: &[DVec3]) -> bool {
        let slack = 1e-9 * (1.0 + o.half_extents.x + o.centre.abs().max_element());
        pts.iter().filter(|p| p.is_finite()).all(|&p| {
            let d = p - o.centre;
            (0..3).all(|k| d.dot(o.axes[k]).abs() <= o.half_extents[k] + slack)
        })
    }

    fn sane(o: &Obb) -> bool {
        o.centre.is_finite()
            && o.half_extents.is_finite()
            && o.half_extents.min_element() >= 0.0
            && o.axes.iter().all(|a| (a.length() - 1.0).abs() < 1e-9)
            && o.axes[0].cross(o.axes[1]).dot(o.axes[2]).abs() > 1.0 - 1e-9
    }

    fn lcg(seed: u64) -> impl FnMut() -> f64 {
        let mut r = obb_search::SplitMix64(seed);
        move || r.unit()
    }

    fn sphere(radius: f64, rings: u32, sectors: u32) -> Vec<DVec3> {
        let mut pts = vec![DVec3::Z * radius, DVec3::NEG_Z * radius];
        for i in 1..rings {
            let t = std::f64::consts::PI * i as f64 / rings as f64;
            for j in 0..sectors {
                let a = std::f64::consts::TAU * j as f64 / sectors as f64;
                pts.push(DVec3::new(t.sin() * a.cos(), t.sin() * a.sin(), t.cos()) * radius);
            }
        }
        pts
    }

    #[test]
    fn every_method_contains_every_point_and_stays_finite() {
        let rot = DQuat::from_euler(glam::EulerRot::XYZ, 1.1, -0.2, 0.9);
        let mut r = lcg(5);
        let cloud: Vec<DVec3> = (0..500)
            .map(|_| rot * DVec3::new(r() * 3.0, r(), r() * r() * 0.2) + DVec3::splat(-4e4))
            .collect();
        let sets = [
            cloud,
            sphere(2.0, 12, 24),
            crate::scene::shapes::gear(1.0, 1.2, 17, 0.3, 0.4).positions,
            vec![DVec3::ONE, DVec3::NAN, DVec3::new(2.0, 1.0, 1.0), DVec3::INFINITY],
        ];
        for pts in &sets {
            for m in ObbMethod::ALL {
                let o = Obb::fit_with(pts, m);
                assert!(sane(&o), "{m:?} {o:?}");
                assert!(contains_all(&o, pts), "{m:?} {o:?}");
            }
        }
    }

    #[test]
    fn search_is_within_a_percent_of_the_exact_box_on_curved_parts() {
        let mut r = obb_search::SplitMix64(17);
        let mut u = |lo: f64, hi: f64| lo + (hi - lo) * r.unit();
        use crate::scene::curved::{curved_part, CurvedKind};
        for kind in [
            CurvedKind::BentTube,
            CurvedKind::Swept,
            CurvedKind::Sheet,
            CurvedKind::Nozzle,
        ] {
            let part = curved_part(kind, &mut u);
            let q = DQuat::from_euler(glam::EulerRot::XYZ, u(0.0, 6.0), u(0.0, 6.0), u(0.0, 6.0));
            let pts: Vec<DVec3> = part.positions.iter().map(|&p| q * p).collect();
            let (s, e) = (Obb::fit(&pts), Obb::fit_with(&pts, ObbMethod::Exact));
            assert!(
                s.volume() <= e.volume() * 1.01,
                "{kind:?}: {} vs exact {}",
                s.volume(),
                e.volume()
            );
            assert!(
                e.volume() <= s.volume() * (1.0 + 1e-9),
                "{kind:?}: the exact box is the smallest"
            );
        }
    }

    #[test]
    fn search_is_close_to_the_reference() {
        let mut r = lcg(9);
        let parts = [
            crate::scene::shapes::l_bracket(3.0, 2.0, 0.2, 1.5),
            crate::scene::shapes::cylinder(1.0, 5.0, 40),
            crate::scene::shapes::gear(1.0, 1.25, 23, 0.5, 0.3),
            crate::scene::shapes::tube(1.0, 0.8, 0.3, 48),
        ];
        for part in parts {
            let q = DQuat::from_euler(glam::EulerRot::XYZ, r() * 6.0, r() * 6.0, r() * 6.0);
            let pts: Vec<DVec3> = part.positions.iter().map(|&p| q * p).collect();
            let (s, refr) = (Obb::fit(&pts), Obb::fit_with(&pts, ObbMethod::Exact));
            assert!(
                s.volume() <= refr.volume() * 1.01,
                "{} vs {}: {s:?} {refr:?}",
                s.volume(),
                refr.volume()
            );
            assert!(
                refr.volume() <= s.volume() * (1.0 + 1e-9),
                "the exact box is never larger"
            );
        }
    }

    #[test]
    fn coplanar_points_give_a_flat_minimal_rectangle() {
        let rot = DQuat::from_euler(glam::EulerRot::XYZ, 0.5, -1.2, 0.3);
        let mut r = lcg(2);
        let mut pts: Vec<DVec3> = (0..300)
            .map(|_| DVec3::new(r() * 5.0 - 2.5, r() * 2.0 - 1.0, 0.0))
            .collect();
        pts.extend([(-2.5, -1.0), (2.5, -1.0), (2.5, 1.0), (-2.5, 1.0)].map(|(x, y)| DVec3::new(x, y, 0.0)));
        let pts: Vec<DVec3> = pts.iter().map(|&p| rot * p + DVec3::new(7.0, 8.0, 9.0)).collect();
        let o = Obb::fit(&pts);
        assert!(sane(&o) && contains_all(&o, &pts));
        assert!(
            (o.half_extents - DVec3::new(2.5, 1.0, 0.0)).abs().max_element() < 1e-9,
            "{o:?}"
        );
        assert!(o.axes[2].dot(rot * DVec3::Z).abs() > 1.0 - 1e-9);
    }

    #[test]
    fn a_point_and_its_duplicates_give_an_empty_box_on_world_axes() {
        let p = DVec3::new(3.0, -1e6, 2.5);
        for pts in [vec![p], vec![p; 1000]] {
            for m in ObbMethod::ALL {
                let o = Obb::fit_with(&pts, m);
                assert_eq!(o.centre, p);
                assert_eq!(o.half_extents, DVec3::ZERO);
                assert_eq!(o.axes, [DVec3::X, DVec3::Y, DVec3::Z]);
            }
        }
        let empty = Obb::fit(&[]);
        assert!(sane(&empty) && empty.volume() == 0.0);
    }

    #[test]
    fn duplicated_vertices_do_not_change_the_box() {
        let rot = DQuat::from_euler(glam::EulerRot::XYZ, 0.2, 0.4, 0.6);
        let part = crate::scene::shapes::gear(1.0, 1.2, 11, 0.4, 0.3);
        let pts: Vec<DVec3> = part.positions.iter().map(|&p| rot * p).collect();
        let mut tripled = pts.clone();
        tripled.extend_from_slice(&pts);
        tripled.extend(pts.iter().rev());
        assert_eq!(Obb::fit(&pts), Obb::fit(&tripled));
    }

    #[test]
    fn many_vertices_are_fine() {
        // A quarter of a million points: a rotated box's corners and its
        // inside, plus a dense sphere on top.
        let rot = DQuat::from_euler(glam::EulerRot::XYZ, -0.7, 0.25, 1.9);
        let mut r = lcg(4);
        let size = DVec3::new(6.0, 3.0, 2.0);
        let mut pts = box_points(size, rot, DVec3::ZERO);
        pts.extend((0..200_000).map(|_| rot * ((DVec3::new(r(), r(), r()) - 0.5) * size)));
        pts.extend(sphere(0.9, 200, 250).iter().map(|&p| rot * p));
        let o = Obb::fit(&pts);
        assert!(sane(&o) && contains_all(&o, &pts));
        assert!((o.volume() - 36.0).abs() < 1e-6, "{o:?}");
    }

    #[test]
    fn symmetric_shapes_get_fixed_axes() {
        // An axis-aligned cube: every extent ties, so world X, Y, Z in order.
        let cube = box_points(DVec3::splat(2.0), DQuat::IDENTITY, DVec3::new(5.0, 5.0, 5.0));
        let o = Obb::fit(&cube);
        assert_eq!(o.axes, [DVec3::X, DVec3::Y, DVec3::Z]);
        assert!((o.volume() - 8.0).abs() < 1e-12);

        // A rotated cube: its own axes, ordered by their alignment with X.
        let rot = DQuat::from_euler(glam::EulerRot::XYZ, 0.3, -0.5, 0.8);
        let o = Obb::fit(&box_points(DVec3::splat(2.0), rot, DVec3::ZERO));
        let own = [rot * DVec3::X, rot * DVec3::Y, rot * DVec3::Z];
        assert!(o.axes.iter().all(|a| own.iter().any(|b| a.dot(*b).abs() > 1.0 - 1e-9)));
        assert!(o.axes[0].x.abs() >= o.axes[1].x.abs() && o.axes[0].x.abs() >= o.axes[2].x.abs());
        assert!(o.axes.iter().all(|a| *a == canonical_sign(*a)));

        // A sphere: a near-cube box, the same bits on every fit.
        let ball = sphere(1.0, 16, 32);
        let (a, b) = (Obb::fit(&ball), Obb::fit(&ball));
        assert_eq!(a, b);
        assert!(sane(&a) && a.volume() <= 8.0 && a.volume() > 7.5, "{a:?}");

        // A cylinder as long as it is wide (within 1%): the tie goes to the
        // axis most aligned with world X, here a radial one.
        let cyl = crate::scene::shapes::cylinder(1.0, 1.995, 64).positions;
        let o = Obb::fit(&cyl);
        assert!(o.axes[0].z.abs() < 1e-9, "{o:?}");
        assert_eq!(o, Obb::fit(&cyl));
        // Longer than wide by more than 1%: its axis.
        let cyl = crate::scene::shapes::cylinder(1.0, 2.1, 64).positions;
        assert!(Obb::fit(&cyl).axes[0].z > 1.0 - 1e-12);
    }

    #[test]
    fn nearly_as_tight_world_boxes_win() {
        // A 64-gon prism along Z with vertices on ±X and ±Y: the box flush
        // with two edges is 0.24% smaller than the world box, which wins.
        let prism = crate::scene::shapes::cylinder(1.0, 3.0, 64).positions;
        let search = obb_search::search(&Hull::new(&prism), &Effort::DEFAULT);
        let tilted = Obb::around(&prism, search);
        assert!(tilted.volume() < 12.0 * 0.999, "{tilted:?}");
        let o = Obb::fit(&prism);
        assert_eq!(o.axes, [DVec3::Z, DVec3::X, DVec3::Y]);
        assert!((o.volume() - 12.0).abs() < 1e-9);
        // About Z any turn keeps a near-circle's world box within 1%, so
        // that still snaps; tilted off Z, the world box is far larger.
        let q = DQuat::from_rotation_z(0.5);
        let turned: Vec<DVec3> = prism.iter().map(|&p| q * p).collect();
        assert_eq!(Obb::fit(&turned).axes[0], DVec3::Z);
        let q = DQuat::from_rotation_x(0.5);
        let tilted: Vec<DVec3> = prism.iter().map(|&p| q * p).collect();
        assert!(Obb::fit(&tilted).volume() < 12.0 * 0.999);
    }

    #[test]
    fn extent_ties_and_signs_follow_the_rules() {
        let axes = [DVec3::Z, DVec3::Y, DVec3::X];
        // Within 1%: X before Y before Z whatever the extents' order.
        assert_eq!(axis_order(DVec3::new(1.0, 0.995, 0.999), &axes), [2, 1, 0]);
        // Beyond 1%: the longer one.
        assert_eq!(axis_order(DVec3::new(1.0, 0.98, 0.5), &axes), [0, 1, 2]);
        assert_eq!(longest_world_axis(DVec3::new(1.0, 1.005, 0.2)), DVec3::X);
        assert_eq!(longest_world_axis(DVec3::new(1.0, 1.02, 0.2)), DVec3::Y);
        assert_eq!(longest_world_axis(DVec3::ZERO), DVec3::X);
        let d = DVec3::new(1.0, -1.0, 0.0).normalize();
        assert_eq!(canonical_sign(d), d);
        assert_eq!(canonical_sign(-d), d);
        // The second component larger by rounding alone does not take over.
        let h = std::f64::consts::FRAC_1_SQRT_2;
        let nudged = DVec3::new(-h, h + 1e-15, 0.0);
        assert_eq!(canonical_sign(nudged), -nudged);
        assert!(prefer_axis(DVec3::new(0.8, 0.6, 0.0), DVec3::new(0.6, 0.8, 0.0)));
        assert!(!prefer_axis(DVec3::Y, DVec3::Y));
    }

    #[test]
    fn diameter_finds_the_farthest_pair() {
        let mut pts = sphere(1.0, 8, 16);
        pts.push(DVec3::new(3.0, 0.0, 0.0));
        let (a, b) = diameter(&pts).unwrap();
        assert!(a.distance(b) > 3.99 && (a == DVec3::new(3.0, 0.0, 0.0) || b == DVec3::new(3.0, 0.0, 0.0)));
        assert!(diameter(&[]).is_none());
        let p = DVec3::ONE;
        assert_eq!(diameter(&[p, p]), Some((p, p)));
        // Past the exact limit the result is within 1%.
        let big = sphere(1.0, 80, 80);
        assert!(Hull::new(&big).points.len() > DIAMETER_EXACT);
        let (a, b) = diameter(&big).unwrap();
        assert!(a.distance(b) > 1.98, "{}", a.distance(b));
    }

    #[test]
    fn fibonacci_directions_cover_the_sphere_within_eight_degrees() {
        let dirs: Vec<DVec3> = fibonacci_directions(400).collect();
        let mut r = lcg(8);
        let worst = (0..20_000)
            .map(|_| {
                let z = 2.0 * r() - 1.0;
                let a = std::f64::consts::TAU * r();
                let w = DVec3::new((1.0 - z * z).sqrt() * a.cos(), (1.0 - z * z).sqrt() * a.sin(), z);
                dirs.iter().map(|d| d.dot(w).abs()).fold(0.0, f64::max)
            })
            .fold(1.0, f64::min);
        assert!(worst > 8f64.to_radians().cos(), "{}", worst.acos().to_degrees());
    }

    #[test]
    fn signs_are_canonical() {
        assert_eq!(canonical_sign(DVec3::new(-0.2, -0.9, 0.1)), DVec3::new(0.2, 0.9, -0.1));
        assert_eq!(canonical_sign(DVec3::new(-0.5, 0.5, 0.0)), DVec3::new(0.5, -0.5, 0.0));
    }
}
