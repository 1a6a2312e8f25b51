//! Which parts of an assembly meet, and where, found in 3D: the surfaces
//! of two parts meet where they come within a small distance (`reach`) of
//! each other. Nothing here depends on a view, so a choice made from it
//! holds from every camera (the paper's frame-to-frame coherence).
//!
//! 1. Broad phase: parts whose bounding boxes, grown by `reach`, overlap
//!    (sweep and prune along x).
//! 2. Each such part's surface is sampled in rows across every triangle,
//!    `spacing` apart (coarser when the sample budget demands), one sample
//!    per part and voxel of that size.
//! 3. Narrow phase: a hash grid of the samples finds, for every sample, the
//!    nearest sample of each other part within `reach + spacing` (two
//!    samples of touching faces can be up to a spacing apart).
//!
//! Every step runs in input order with ties broken by index, so the
//! contacts are the same on every run.

use std::collections::hash_map::Entry;
use std::collections::HashMap;

use glam::DVec3;

use super::bounds::Aabb;
use super::fast_hash::Fast;

/// One point where part `a` meets part `b`: a sample of `a`'s surface, the
/// nearest sample of `b`'s, and the area the sample of `a` stands for.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Contact {
    pub a: u32,
    pub b: u32,
    pub at_a: DVec3,
    pub at_b: DVec3,
    pub area: f64,
}

/// How finely contacts are looked for.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Reach {
    /// Surfaces closer than this meet.
    pub distance: f64,
    /// At most about this many surface samples in all.
    pub budget: usize,
}

/// Triangles of a part, in world coordinates.
pub type Triangles = Vec<[DVec3; 3]>;

/// The contacts between parts with the given bounding boxes; `triangles(k)`
/// gives part k's surface and is asked only for parts near another.
pub fn contacts(aabbs: &[Aabb], triangles: impl Fn(usize) -> Triangles, reach: Reach) -> Vec<Contact> {
    let r = reach.distance.max(0.0);
    let near = near_pairs(aabbs, r);
    let mut partners: Vec<Vec<u32>> = vec![Vec::new(); aabbs.len()];
    for &(i, j) in &near {
        partners[i as usize].push(j);
        partners[j as usize].push(i);
    }
    let parts: Vec<(usize, Triangles)> = (0..aabbs.len())
        .filter(|&k| !partners[k].is_empty())
        .map(|k| (k, triangles(k)))
        .collect();
    if parts.is_empty() {
        return Vec::new();
    }
    // The spacing: the reach, or coarser so that the lattice stays within
    // the budget.
    let area: f64 = parts.iter().flat_map(|(_, t)| t.iter()).map(triangle_area).sum();
    let budget = reach.budget.max(1) as f64;
    let spacing = r.max((2.0 * area / budget).sqrt()).max(f64::MIN_POSITIVE);
    let search = r + spacing;

    // Samples near a partner's box, each with its part and its area; one
    // per part and voxel of side `spacing`, carrying the area of all it
    // stands for (densely tessellated details would otherwise crowd the
    // grid with samples that say nothing new). The first sample of a voxel
    // stays.
    let voxel = |p: DVec3, size: f64| {
        let c = (p / size).floor();
        [c.x as i64, c.y as i64, c.z as i64]
    };
    let mut samples: Vec<(u32, DVec3, f64)> = Vec::new();
    let mut lattice_points = Vec::new();
    for (k, tris) in &parts {
        let boxes: Vec<Aabb> = partners[*k].iter().map(|&j| grown(aabbs[j as usize], search)).collect();
        let mut seen: HashMap<[i64; 3], u32, Fast> = HashMap::default();
        for t in tris {
            lattice(t, spacing, &mut lattice_points);
            let each = triangle_area(t) / lattice_points.len() as f64;
            for &p in &lattice_points {
                if !boxes.iter().any(|b| inside(b, p)) {
                    continue;
                }
                match seen.entry(voxel(p, spacing)) {
                    Entry::Occupied(e) => samples[*e.get() as usize].2 += each,
                    Entry::Vacant(e) => {
                        e.insert(samples.len() as u32);
                        samples.push((*k as u32, p, each));
                    }
                }
            }
        }
    }
    let mut grid: HashMap<[i64; 3], Vec<u32>, Fast> = HashMap::default();
    for (s, &(_, p, _)) in samples.iter().enumerate() {
        grid.entry(voxel(p, search)).or_default().push(s as u32);
    }
    let cell = |p: DVec3| voxel(p, search);
    let mut out = Vec::new();
    let mut best: Vec<(u32, u32, f64)> = Vec::new();
    for &(k, p, area) in &samples {
        best.clear();
        let [x, y, z] = cell(p);
        for dx in -1..=1 {
            for dy in -1..=1 {
                for dz in -1..=1 {
                    let Some(list) = grid.get(&[x + dx, y + dy, z + dz]) else {
                        continue;
                    };
                    for &t in list {
                        let (j, q, _) = samples[t as usize];
                        let d = p.distance_squared(q);
                        if j == k || d > search * search {
                            continue;
                        }
                        match best.iter_mut().find(|b| b.0 == j) {
                            Some(b) if d < b.2 || (d == b.2 && t < b.1) => *b = (j, t, d),
                            Some(_) => {}
                            None => best.push((j, t, d)),
                        }
                    }
                }
            }
        }
        best.sort_by_key(|b| b.0);
        for &(j, t, _) in &best {
            out.push(Contact {
                a: k,
                b: j,
                at_a: p,
                at_b: samples[t as usize].1,
                area,
            });
        }
    }
    out
}

/// Pairs of boxes that overlap once grown by `r`, each once (i < j), in
/// order: sweep and prune along x.
fn near_pairs(aabbs: &[Aabb], r: f64) -> Vec<(u32, u32)> {
    let mut order: Vec<u32> = (0..aabbs.len() as u32)
        .filter(|&k| !aabbs[k as usize].is_empty())
        .collect();
    order.sort_by(|&a, &b| {
        aabbs[a as usize]
            .min
            .x
            .total_cmp(&aabbs[b as usize].min.x)
            .then(a.cmp(&b))
    });
    let mut out = Vec::new();
    for (n, &i) in order.iter().enumerate() {
        let a = grown(aabbs[i as usize], r);
        for &j in &order[n + 1..] {
            let b = grown(aabbs[j as usize], r);
            if b.min.x > a.max.x {
                break;
            }
            if a.min.cmple(b.max).all() && b.min.cmple(a.max).all() {
                out.push((i.min(j), i.max(j)));
            }
        }
    }
    out.sort_unstable();
    out
}

fn grown(b: Aabb, r: f64) -> Aabb {
    Aabb {
        min: b.min - DVec3::splat(r),
        max: b.max + DVec3::splat(r),
    }
}

fn inside(b: &Aabb, p: DVec3) -> bool {
    b.min.cmple(p).all() && p.cmple(b.max).all()
}

fn triangle_area(t: &[DVec3; 3]) -> f64 {
    (t[1] - t[0]).cross(t[2] - t[0]).length() * 0.5
}

/// Points on a triangle, none of its points further than about `spacing`
/// from one of them: rows parallel to its longest side, `spacing` apart,
/// each sampled `spacing` apart, so that slivers get few points; a triangle
/// smaller than the spacing is its centroid.
fn lattice(t: &[DVec3; 3], spacing: f64, out: &mut Vec<DVec3>) {
    out.clear();
    let sides = [(t[0], t[1], t[2]), (t[1], t[2], t[0]), (t[2], t[0], t[1])];
    let (a, b, apex) = sides
        .into_iter()
        .max_by(|x, y| x.0.distance_squared(x.1).total_cmp(&y.0.distance_squared(y.1)))
        .unwrap_or(sides[0]);
    let long = a.distance(b);
    if long <= spacing || !long.is_finite() {
        out.push((t[0] + t[1] + t[2]) / 3.0);
        return;
    }
    let height = (apex - a).reject_from((b - a) / long).length();
    let rows = (height / spacing).ceil() as usize;
    for i in 0..=rows {
        // Row i runs between the points at fraction s along a→apex and b→apex.
        let s = if rows == 0 { 0.0 } else { i as f64 / rows as f64 };
        let (p, q) = (a + (apex - a) * s, b + (apex - b) * s);
        let n = (p.distance(q) / spacing).ceil() as usize;
        if n == 0 {
            out.push(p);
            continue;
        }
        out.extend((0..=n).map(|j| p + (q - p) * (j as f64 / n as f64)));
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn quad(at: DVec3, u: DVec3, v: DVec3) -> Triangles {
        vec![[at, at + u, at + u + v], [at, at + u + v, at + v]]
    }

    fn aabb(t: &Triangles) -> Aabb {
        Aabb::from_points(&t.iter().flatten().copied().collect::<Vec<_>>())
    }

    #[test]
    fn touching_faces_meet_and_distant_ones_do_not() {
        // Two unit squares stacked 0.001 apart, a third far away, a fourth
        // whose box overlaps the first's but whose surface stays 0.3 away.
        let parts = [
            quad(DVec3::ZERO, DVec3::X, DVec3::Y),
            quad(DVec3::new(0.5, 0.0, 0.001), DVec3::X, DVec3::Y),
            quad(DVec3::new(5.0, 0.0, 0.0), DVec3::X, DVec3::Y),
            vec![[
                DVec3::new(0.0, 0.0, 0.3),
                DVec3::new(1.0, 0.0, 0.3),
                DVec3::new(0.0, 0.0, -0.3),
            ]],
        ];
        let boxes: Vec<Aabb> = parts.iter().map(aabb).collect();
        let c = contacts(
            &boxes,
            |k| parts[k].clone(),
            Reach {
                distance: 0.01,
                budget: 100_000,
            },
        );
        assert!(!c.is_empty());
        assert!(c
            .iter()
            .all(|c| (c.a, c.b) == (0, 1) || (c.a, c.b) == (1, 0) || c.a == 3 || c.b == 3));
        // The overlap of the first two is the strip x in [0.5, 1].
        let area: f64 = c.iter().filter(|c| c.a == 0 && c.b == 1).map(|c| c.area).sum();
        assert!((area - 0.5).abs() < 0.1, "{area}");
        assert!(c.iter().filter(|c| (c.a, c.b) == (0, 1)).all(|c| c.at_a.x >= 0.48));
        // The fourth part only meets the first along its edge on y = 0.
        assert!(c.iter().filter(|c| c.b == 3 || c.a == 3).all(|c| c.at_a.y < 0.03));
        assert_eq!(
            c,
            contacts(
                &boxes,
                |k| parts[k].clone(),
                Reach {
                    distance: 0.01,
                    budget: 100_000,
                },
            )
        );
    }

    #[test]
    fn pairs_come_from_grown_boxes() {
        let b = |x: f64| Aabb {
            min: DVec3::new(x, 0.0, 0.0),
            max: DVec3::new(x + 1.0, 1.0, 1.0),
        };
        assert_eq!(near_pairs(&[b(0.0), b(1.05), b(3.0)], 0.1), vec![(0, 1)]);
        assert_eq!(near_pairs(&[b(3.0), b(0.0), b(1.05)], 0.01), vec![]);
        assert_eq!(near_pairs(&[Aabb::EMPTY, b(0.0)], 1.0), vec![]);
    }
}
