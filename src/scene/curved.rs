//! Mesh generators for curved parts, in local coordinates: surfaces of
//! revolution (knobs, shafts with fillets), rocket-style nozzles, tubes bent
//! along a path, profiles swept along an arc, and blended shells (rounded
//! boxes, doubly curved sheets such as a window or a body panel).
//!
//! These are the parts whose smallest box is flush with no large flat face,
//! so they are where box searches go wrong; the benchmark boxes them in
//! random orientations. Every mesh is closed and wound counter-clockwise
//! from outside; normals are the area-weighted averages of the faces
//! around each vertex (smooth walls).

use std::f64::consts::{PI, TAU};

use glam::{DQuat, DVec2, DVec3};

use super::shapes::Mesh;

/// Fewer segments cannot close a round outline.
const MIN_SEGMENTS: u32 = 3;

/// A mesh from positions and triangles, with smooth normals, turned inside
/// out when it encloses a negative volume (so generators need not track
/// the winding of every parameterisation).
fn finish(positions: Vec<DVec3>, indices: Vec<u32>) -> Mesh {
    let mut m = Mesh {
        positions,
        normals: Vec::new(),
        indices,
    };
    if m.signed_volume() < 0.0 {
        m.indices.chunks_exact_mut(3).for_each(|t| t.swap(1, 2));
    }
    let mut normals = vec![DVec3::ZERO; m.positions.len()];
    for t in m.indices.chunks_exact(3) {
        let [a, b, c] = [t[0], t[1], t[2]].map(|i| m.positions[i as usize]);
        let n = (b - a).cross(c - a);
        for &i in t {
            normals[i as usize] += n;
        }
    }
    m.normals = normals.into_iter().map(|n| n.normalize_or(DVec3::Z)).collect();
    m
}

/// Quads between consecutive rings of `ring` vertices each (closed around),
/// rings stored one after another from `first`.
fn ring_quads(indices: &mut Vec<u32>, first: u32, rings: u32, ring: u32) {
    for i in 0..rings.saturating_sub(1) {
        for j in 0..ring {
            let v = |i: u32, j: u32| first + i * ring + j % ring;
            indices.extend([v(i, j), v(i + 1, j), v(i + 1, j + 1)]);
            indices.extend([v(i, j), v(i + 1, j + 1), v(i, j + 1)]);
        }
    }
}

/// A fan closing the ring that starts at `first` with a centre vertex:
/// the first ring of [`ring_quads`] unless `last`, else its last ring.
fn cap(positions: &mut Vec<DVec3>, indices: &mut Vec<u32>, first: u32, ring: u32, last: bool) {
    let centre = (0..ring).fold(DVec3::ZERO, |s, j| s + positions[(first + j) as usize]) / ring as f64;
    let c = positions.len() as u32;
    positions.push(centre);
    for j in 0..ring {
        let (a, b) = (first + j, first + (j + 1) % ring);
        indices.extend(if last { [c, b, a] } else { [c, a, b] });
    }
}

/// A solid of revolution about Z: the profile runs as (radius, z) pairs,
/// and the ends are closed by fans onto the axis. With `closed` the
/// profile is a loop (a shell's cross-section) and needs no fans.
pub fn revolve(profile: &[DVec2], segments: u32, closed: bool) -> Mesh {
    let around = segments.max(MIN_SEGMENTS);
    let mut positions = Vec::new();
    for p in profile {
        for j in 0..around {
            let (s, c) = (TAU * j as f64 / around as f64).sin_cos();
            positions.push(DVec3::new(p.x.abs() * c, p.x.abs() * s, p.y));
        }
    }
    let rings = profile.len() as u32;
    let mut indices = Vec::new();
    ring_quads(&mut indices, 0, rings, around);
    if closed && rings > 2 {
        // The last ring joins the first.
        for j in 0..around {
            let (a, b) = ((rings - 1) * around, 0);
            indices.extend([a + j, b + j, b + (j + 1) % around]);
            indices.extend([a + j, b + (j + 1) % around, a + (j + 1) % around]);
        }
    } else if rings > 0 {
        cap(&mut positions, &mut indices, 0, around, false);
        cap(&mut positions, &mut indices, (rings - 1) * around, around, true);
    }
    finish(positions, indices)
}

/// A bell nozzle along Z as a shell of wall thickness `wall`: a converging
/// inlet of radius `inlet_r` narrowing to `throat_r`, then a bell opening
/// to `exit_r` over `length`, with `rings` profile steps.
pub fn nozzle(inlet_r: f64, throat_r: f64, exit_r: f64, length: f64, wall: f64, segments: u32, rings: u32) -> Mesh {
    let rings = rings.max(4);
    let (throat, len) = (throat_r.abs().max(1e-6), length.abs().max(1e-6));
    let inlet_len = 0.25 * len;
    let inner: Vec<DVec2> = (0..=rings)
        .map(|k| {
            let s = k as f64 / rings as f64;
            let z = s * len;
            let r = if z < inlet_len {
                // A cosine blend from the inlet into the throat.
                let u = z / inlet_len;
                throat + (inlet_r.abs() - throat) * 0.5 * (1.0 + (PI * u).cos())
            } else {
                // The bell: fast opening after the throat, flattening at
                // the exit.
                let u = (z - inlet_len) / (len - inlet_len);
                throat + (exit_r.abs() - throat) * (1.0 - (1.0 - u).powf(1.8))
            };
            DVec2::new(r, z - 0.5 * len)
        })
        .collect();
    let mut loop_: Vec<DVec2> = inner.iter().map(|p| DVec2::new(p.x + wall.abs(), p.y)).collect();
    loop_.extend(inner.iter().rev());
    revolve(&loop_, segments, true)
}

/// Frames along a path by parallel transport (no twist beyond what the
/// path's turning needs): the tangent and two normals at each point.
fn transport_frames(path: &[DVec3]) -> Vec<(DVec3, DVec3, DVec3)> {
    let n = path.len();
    let tangent = |k: usize| {
        let (a, b) = (path[k.saturating_sub(1)], path[(k + 1).min(n - 1)]);
        (b - a).normalize_or(DVec3::Z)
    };
    let mut out = Vec::with_capacity(n);
    let t0 = tangent(0);
    let (mut u, _) = t0.any_orthonormal_pair();
    for k in 0..n {
        let t = tangent(k);
        // Project the previous normal onto the new cross-section plane.
        u = (u - t * t.dot(u)).normalize_or(t.any_orthonormal_pair().0);
        out.push((t, u, t.cross(u)));
    }
    out
}

/// A closed 2D profile swept along a path, turned by `twist` radians from
/// start to end, with flat caps. The profile must be star-shaped around
/// its centroid, where the caps' fans start.
pub fn sweep(profile: &[DVec2], path: &[DVec3], twist: f64) -> Mesh {
    let m = profile.len() as u32;
    if m < 3 || path.len() < 2 {
        return Mesh::default();
    }
    let frames = transport_frames(path);
    let mut positions = Vec::new();
    let last = (path.len() - 1).max(1) as f64;
    for (k, (&c, &(_, u, w))) in path.iter().zip(&frames).enumerate() {
        let (s, co) = (twist * k as f64 / last).sin_cos();
        let (u, w) = (u * co + w * s, w * co - u * s);
        positions.extend(profile.iter().map(|p| c + u * p.x + w * p.y));
    }
    let mut indices = Vec::new();
    ring_quads(&mut indices, 0, path.len() as u32, m);
    cap(&mut positions, &mut indices, 0, m, false);
    cap(&mut positions, &mut indices, (path.len() as u32 - 1) * m, m, true);
    finish(positions, indices)
}

/// A circle of `segments` points, radius `r`.
pub fn circle(r: f64, segments: u32) -> Vec<DVec2> {
    let n = segments.max(MIN_SEGMENTS);
    (0..n)
        .map(|j| DVec2::from_angle(TAU * j as f64 / n as f64) * r)
        .collect()
}

/// A centre line of straight runs joined by circular bends: starting at
/// the origin heading +Z, each step `(straight, bend angle, bend radius,
/// plane turn)` runs `straight`, turns the bending plane about the heading
/// by `plane turn`, then bends by `bend angle`. `step` is the longest
/// segment of a bend.
pub fn bent_path(steps: &[(f64, f64, f64, f64)], step: f64) -> Vec<DVec3> {
    let mut p = DVec3::ZERO;
    let mut heading = DVec3::Z;
    let mut side = DVec3::X;
    let mut out = vec![p];
    for &(straight, angle, radius, turn) in steps {
        if straight > 0.0 {
            p += heading * straight;
            out.push(p);
        }
        side = DQuat::from_axis_angle(heading, turn) * side;
        if angle == 0.0 {
            continue;
        }
        let n = ((angle.abs() * radius.abs() / step.max(1e-9)).ceil() as usize).clamp(1, 256);
        // Bend about the axis heading × side through the centre p + side·r.
        let axis = heading.cross(side).normalize_or(DVec3::Y);
        let centre = p + side * radius;
        for k in 1..=n {
            let q = DQuat::from_axis_angle(axis, angle * k as f64 / n as f64);
            out.push(centre + q * (p - centre));
        }
        let q = DQuat::from_axis_angle(axis, angle);
        p = *out.last().unwrap_or(&p);
        heading = q * heading;
        side = q * side;
    }
    out
}

/// A tube of radius `r` along a path (a bent pipe or hose), closed by caps.
pub fn bent_tube(r: f64, path: &[DVec3], segments: u32) -> Mesh {
    sweep(&circle(r.abs(), segments), path, 0.0)
}

/// A superellipsoid (|x/a|^e + |y/b|^e + |z/c|^e = 1): a box blended into
/// an ellipsoid, rounder as `e` falls towards 2 and boxier above it.
pub fn rounded_box(half: DVec3, e: f64, rings: u32, segments: u32) -> Mesh {
    let (rings, around) = (rings.max(3), segments.max(MIN_SEGMENTS));
    let f = |w: f64, m: f64| w.signum() * w.abs().powf(m);
    let m = 2.0 / e.max(0.1);
    let mut positions = vec![DVec3::new(0.0, 0.0, half.z)];
    for i in 1..rings {
        let th = PI * i as f64 / rings as f64;
        for j in 0..around {
            let ph = TAU * j as f64 / around as f64;
            positions.push(DVec3::new(
                half.x * f(th.sin(), m) * f(ph.cos(), m),
                half.y * f(th.sin(), m) * f(ph.sin(), m),
                half.z * f(th.cos(), m),
            ));
        }
    }
    positions.push(DVec3::new(0.0, 0.0, -half.z));
    let mut indices = Vec::new();
    let bottom = positions.len() as u32 - 1;
    for j in 0..around {
        indices.extend([0, 1 + j, 1 + (j + 1) % around]);
        let base = 1 + (rings - 2) * around;
        indices.extend([bottom, base + (j + 1) % around, base + j]);
    }
    ring_quads(&mut indices, 1, rings - 1, around);
    finish(positions, indices)
}

/// A doubly curved sheet of thickness `thick` over a `size.x` × `size.y`
/// rectangle, sagging by `sag` in x and `camber` in y with a `skew` twist
/// term: a window pane, a body panel, a fairing.
pub fn curved_sheet(size: DVec2, sag: f64, camber: f64, skew: f64, thick: f64, cells: u32) -> Mesh {
    let n = cells.max(2);
    let surface = |u: f64, v: f64| {
        let (x, y) = (u * size.x * 0.5, v * size.y * 0.5);
        DVec3::new(x, y, sag * u * u + camber * v * v + skew * u * v)
    };
    let normal = |u: f64, v: f64| {
        let h = 1e-4;
        let du = surface(u + h, v) - surface(u - h, v);
        let dv = surface(u, v + h) - surface(u, v - h);
        du.cross(dv).normalize_or(DVec3::Z)
    };
    let mut positions = Vec::new();
    for side in [0.5, -0.5] {
        for i in 0..=n {
            for j in 0..=n {
                let (u, v) = (2.0 * i as f64 / n as f64 - 1.0, 2.0 * j as f64 / n as f64 - 1.0);
                positions.push(surface(u, v) + normal(u, v) * thick.abs() * side);
            }
        }
    }
    let row = n + 1;
    let layer = row * row;
    let at = |l: u32, i: u32, j: u32| l * layer + i * row + j;
    let mut indices = Vec::new();
    for i in 0..n {
        for j in 0..n {
            indices.extend([at(0, i, j), at(0, i + 1, j), at(0, i + 1, j + 1)]);
            indices.extend([at(0, i, j), at(0, i + 1, j + 1), at(0, i, j + 1)]);
            indices.extend([at(1, i, j), at(1, i + 1, j + 1), at(1, i + 1, j)]);
            indices.extend([at(1, i, j), at(1, i, j + 1), at(1, i + 1, j + 1)]);
        }
    }
    // The rim: the boundary loop of the top layer joined to the bottom one.
    let mut rim = Vec::new();
    rim.extend((0..n).map(|j| (0, j)));
    rim.extend((0..n).map(|i| (i, n)));
    rim.extend((0..n).map(|j| (n, n - j)));
    rim.extend((0..n).map(|i| (n - i, 0)));
    for k in 0..rim.len() {
        let (a, b) = (rim[k], rim[(k + 1) % rim.len()]);
        let (ta, tb) = (at(0, a.0, a.1), at(0, b.0, b.1));
        let (ba, bb) = (at(1, a.0, a.1), at(1, b.0, b.1));
        indices.extend([ta, tb, bb, ta, bb, ba]);
    }
    finish(positions, indices)
}

/// The kinds of [`curved_part`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CurvedKind {
    Revolved,
    Nozzle,
    BentTube,
    Swept,
    RoundedBox,
    Sheet,
}

/// One curved part of the kind with random proportions (`u(lo, hi)` draws
/// uniformly), as the benchmark and the tests box them.
pub fn curved_part(kind: CurvedKind, u: &mut impl FnMut(f64, f64) -> f64) -> Mesh {
    match kind {
        CurvedKind::Revolved => {
            // A knob, spindle or vase: a wavy radius along the height.
            let (r0, h) = (u(0.3, 2.0), u(0.5, 6.0));
            let (wave, freq, phase) = (u(0.1, 0.6), u(0.5, 2.5), u(0.0, 6.3));
            let n = u(6.0, 21.0) as u32;
            let profile: Vec<DVec2> = (0..n)
                .map(|k| {
                    let s = k as f64 / (n - 1) as f64;
                    let r = r0 * (1.0 + wave * (std::f64::consts::TAU * freq * s + phase).sin());
                    DVec2::new(r.max(0.05 * r0), (s - 0.5) * h)
                })
                .collect();
            revolve(&profile, u(12.0, 65.0) as u32, false)
        }
        CurvedKind::Nozzle => {
            let inlet = u(0.5, 1.5);
            nozzle(
                inlet,
                inlet * u(0.2, 0.5),
                inlet * u(1.2, 3.0),
                u(2.0, 6.0),
                u(0.01, 0.08),
                u(16.0, 65.0) as u32,
                u(12.0, 41.0) as u32,
            )
        }
        CurvedKind::BentTube => {
            let r = u(0.05, 0.5);
            let steps: Vec<(f64, f64, f64, f64)> = (0..u(1.0, 3.99) as usize)
                .map(|_| (u(0.0, 3.0), u(0.3, 2.5), u(0.5, 3.0).max(r * 1.5), u(0.0, 6.3)))
                .collect();
            bent_tube(r, &bent_path(&steps, 0.15), u(8.0, 33.0) as u32)
        }
        CurvedKind::Swept => {
            // A curved beam: a rectangle or an ellipse along an arc, twisted.
            let (w, t) = (u(0.1, 1.0), u(0.02, 0.5));
            let profile: Vec<DVec2> = if u(0.0, 1.0) < 0.5 {
                [(-w, -t), (w, -t), (w, t), (-w, t)]
                    .map(|(x, y)| DVec2::new(x, y))
                    .to_vec()
            } else {
                circle(1.0, 24).iter().map(|p| DVec2::new(p.x * w, p.y * t)).collect()
            };
            let path = bent_path(&[(0.0, u(0.5, 3.0), u(1.0, 5.0), 0.0)], 0.1);
            sweep(&profile, &path, u(0.0, 1.5))
        }
        CurvedKind::RoundedBox => rounded_box(
            DVec3::new(u(0.3, 3.0), u(0.3, 3.0), u(0.3, 3.0)),
            u(2.2, 8.0),
            u(8.0, 25.0) as u32,
            u(12.0, 49.0) as u32,
        ),
        CurvedKind::Sheet => {
            // A window, a panel or a fairing: thin and doubly curved.
            let size = DVec2::new(u(1.0, 6.0), u(1.0, 6.0));
            let m = size.min_element();
            curved_sheet(
                size,
                u(0.0, 0.4) * m,
                u(-0.2, 0.2) * m,
                u(-0.1, 0.1) * m,
                u(0.005, 0.05) * m,
                u(6.0, 25.0) as u32,
            )
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Closed (every edge shared by exactly two triangles, opposite ways),
    /// outward, finite.
    fn check_closed(m: &Mesh) {
        assert!(!m.indices.is_empty());
        assert!(m.positions.iter().all(|p| p.is_finite()));
        let mut edges = std::collections::HashMap::new();
        for t in m.indices.chunks_exact(3) {
            for k in 0..3 {
                *edges.entry((t[k], t[(k + 1) % 3])).or_insert(0) += 1;
            }
        }
        for (&(a, b), &c) in &edges {
            assert_eq!(c, 1, "edge {a}-{b} used {c} times the same way");
            assert_eq!(edges.get(&(b, a)), Some(&1), "edge {a}-{b} is open");
        }
        assert!(m.signed_volume() > 0.0);
    }

    #[test]
    fn curved_parts_are_closed_and_outward() {
        let knob = [(0.5, -1.0), (1.0, -0.5), (0.7, 0.3), (0.9, 1.0)].map(|(r, z)| DVec2::new(r, z));
        check_closed(&revolve(&knob, 24, false));
        check_closed(&nozzle(1.0, 0.4, 1.6, 4.0, 0.05, 32, 24));
        let path = bent_path(&[(1.0, 1.2, 2.0, 0.0), (0.5, 0.8, 1.5, 1.0)], 0.2);
        check_closed(&bent_tube(0.3, &path, 16));
        let rect = [(-0.5, -0.2), (0.5, -0.2), (0.5, 0.2), (-0.5, 0.2)].map(|(x, y)| DVec2::new(x, y));
        check_closed(&sweep(&rect, &bent_path(&[(0.0, 2.0, 3.0, 0.0)], 0.1), 0.5));
        check_closed(&rounded_box(DVec3::new(2.0, 1.0, 0.5), 4.0, 12, 24));
        check_closed(&curved_sheet(DVec2::new(3.0, 2.0), 0.4, 0.2, 0.1, 0.02, 12));
    }

    #[test]
    fn sizes_follow_the_arguments() {
        let tube = bent_tube(0.5, &bent_path(&[(3.0, 0.0, 1.0, 0.0)], 0.1), 32);
        let (lo, hi) = tube
            .positions
            .iter()
            .fold((DVec3::INFINITY, DVec3::NEG_INFINITY), |(l, h), &p| {
                (l.min(p), h.max(p))
            });
        assert!((hi.z - lo.z - 3.0).abs() < 1e-12 && (hi.x - lo.x - 1.0).abs() < 1e-12);
        // A quarter bend of radius 2 from the origin heading +Z ends at
        // (2, 0, 2) heading +X.
        let p = bent_path(&[(0.0, PI / 2.0, 2.0, 0.0)], 0.05);
        assert!(
            (*p.last().unwrap() - DVec3::new(2.0, 0.0, 2.0)).length() < 1e-9,
            "{:?}",
            p.last()
        );
        let b = rounded_box(DVec3::new(2.0, 1.0, 0.5), 6.0, 16, 32);
        let x = b.positions.iter().map(|p| p.x.abs()).fold(0.0, f64::max);
        assert!((x - 2.0).abs() < 1e-9);
    }
}
