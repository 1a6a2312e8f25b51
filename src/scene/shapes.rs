//! Mesh generators for simple technical parts, in local coordinates.
//!
//! Conventions shared by every generator: round parts have their axis along
//! +Z, shapes are centred on the origin unless their doc says otherwise,
//! triangles wind counter-clockwise seen from outside and normals point
//! outward. Flat faces get vertices of their own (hard edges), so a crease
//! stays a crease under the renderer's shading; curved walls share vertices
//! and get smooth radial normals. Degenerate sizes never panic: lengths are
//! taken by magnitude and segment counts are clamped to a closed minimum.

use std::f64::consts::{FRAC_PI_2, TAU};

use glam::{DAffine3, DVec2, DVec3};

use super::builder::Primitive;

/// Fewer segments cannot close a round outline.
const MIN_SEGMENTS: u32 = 3;

/// An indexed triangle list with one normal per vertex.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Mesh {
    pub positions: Vec<DVec3>,
    pub normals: Vec<DVec3>,
    pub indices: Vec<u32>,
}

impl Mesh {
    pub fn vertex_count(&self) -> usize {
        self.positions.len()
    }

    pub fn triangle_count(&self) -> usize {
        self.indices.len() / 3
    }

    /// Appends another mesh, for parts built from several shapes.
    pub fn append(&mut self, other: &Mesh) {
        let base = self.positions.len() as u32;
        self.positions.extend_from_slice(&other.positions);
        self.normals.extend_from_slice(&other.normals);
        self.indices.extend(other.indices.iter().map(|&i| base + i));
    }

    pub fn merged(mut self, other: &Mesh) -> Mesh {
        self.append(other);
        self
    }

    /// The mesh under an affine map. Normals go through the inverse
    /// transpose so they stay perpendicular under non-uniform scale; a
    /// mirroring map gets its triangles re-wound so they still face out.
    pub fn transformed(&self, m: &DAffine3) -> Mesh {
        let det = m.matrix3.determinant();
        let inverse = m.matrix3.inverse();
        // A singular map has no inverse; its image is flat anyway, so any
        // unit normal will do and the map itself is the least surprising.
        let normal_matrix = if det != 0.0 && inverse.is_finite() {
            inverse.transpose()
        } else {
            m.matrix3
        };
        let mut indices = self.indices.clone();
        if det < 0.0 {
            indices.chunks_exact_mut(3).for_each(|t| t.swap(1, 2));
        }
        Mesh {
            positions: self.positions.iter().map(|&p| m.transform_point3(p)).collect(),
            normals: self
                .normals
                .iter()
                .map(|&n| (normal_matrix * n).normalize_or(n))
                .collect(),
            indices,
        }
    }

    pub fn into_primitive(self) -> Primitive {
        Primitive {
            source_vertices: self.positions.len() as u64,
            positions: self.positions,
            normals: Some(self.normals),
            indices: self.indices,
        }
    }

    /// Enclosed volume by the divergence theorem: positive for a closed mesh
    /// wound counter-clockwise from outside.
    pub fn signed_volume(&self) -> f64 {
        self.indices
            .chunks_exact(3)
            .map(|t| {
                let [a, b, c] = [t[0], t[1], t[2]].map(|i| self.positions[i as usize]);
                a.dot(b.cross(c)) / 6.0
            })
            .sum()
    }

    fn vertex(&mut self, p: DVec3, n: DVec3) -> u32 {
        self.positions.push(p);
        self.normals.push(n);
        (self.positions.len() - 1) as u32
    }

    /// `a b c d` counter-clockwise seen from outside.
    fn quad(&mut self, a: u32, b: u32, c: u32, d: u32) {
        self.indices.extend([a, b, c, a, c, d]);
    }

    /// A flat fan from `centre` over the closed `ring`, facing `normal`.
    /// `ring` must run counter-clockwise seen from the side `normal` points
    /// to, unless `reverse`.
    fn fan(&mut self, centre: DVec3, ring: &[DVec3], normal: DVec3, reverse: bool) {
        let c = self.vertex(centre, normal);
        let r: Vec<u32> = ring.iter().map(|&p| self.vertex(p, normal)).collect();
        for i in 0..r.len() {
            let (a, b) = (r[i], r[(i + 1) % r.len()]);
            self.indices.extend(if reverse { [c, b, a] } else { [c, a, b] });
        }
    }
}

/// A closed counter-clockwise polygon approximating a circle, first corner
/// on +X.
fn circle(r: f64, segments: u32) -> Vec<DVec2> {
    let n = segments.max(MIN_SEGMENTS);
    (0..n)
        .map(|i| DVec2::from_angle(TAU * i as f64 / n as f64) * r)
        .collect()
}

/// Right-hand perpendicular of the edge a→b: outside, for a ring that runs
/// counter-clockwise around material (or clockwise around a hole). Not unit:
/// summing two of them weights by edge length.
fn outside(a: DVec2, b: DVec2) -> DVec2 {
    let d = b - a;
    DVec2::new(d.y, -d.x)
}

fn at_z(p: DVec2, z: f64) -> DVec3 {
    DVec3::new(p.x, p.y, z)
}

/// Side walls of `ring` extruded from z0 up to z1; the ring runs
/// counter-clockwise around material, clockwise around a hole. `round`
/// walls share vertices and get radial normals; others get one flat quad
/// per edge.
fn walls(m: &mut Mesh, ring: &[DVec2], z0: f64, z1: f64, round: bool) {
    let n = ring.len();
    if round {
        let first = m.positions.len() as u32;
        for i in 0..n {
            let out = outside(ring[(i + n - 1) % n], ring[i]) + outside(ring[i], ring[(i + 1) % n]);
            let radial = ring[i].normalize_or(out);
            let normal = if radial.dot(out) < 0.0 { -radial } else { radial };
            let normal = normal.extend(0.0).normalize_or(DVec3::X);
            m.vertex(at_z(ring[i], z0), normal);
            m.vertex(at_z(ring[i], z1), normal);
        }
        for i in 0..n as u32 {
            let j = (i + 1) % n as u32;
            let (b0, t0, b1, t1) = (first + 2 * i, first + 2 * i + 1, first + 2 * j, first + 2 * j + 1);
            m.quad(b0, b1, t1, t0);
        }
    } else {
        for i in 0..n {
            let (a, b) = (ring[i], ring[(i + 1) % n]);
            let normal = outside(a, b).extend(0.0).normalize_or(DVec3::X);
            let v = [at_z(a, z0), at_z(b, z0), at_z(b, z1), at_z(a, z1)].map(|p| m.vertex(p, normal));
            m.quad(v[0], v[1], v[2], v[3]);
        }
    }
}

/// An annular cap at height `z` between two counter-clockwise rings with a
/// point each at the same angles (so each pair of spokes bounds a convex
/// quad), facing +Z when `up`.
fn annulus(m: &mut Mesh, outer: &[DVec2], inner: &[DVec2], z: f64, up: bool) {
    let normal = if up { DVec3::Z } else { DVec3::NEG_Z };
    let o: Vec<u32> = outer.iter().map(|&p| m.vertex(at_z(p, z), normal)).collect();
    let h: Vec<u32> = inner.iter().map(|&p| m.vertex(at_z(p, z), normal)).collect();
    for i in 0..o.len() {
        let j = (i + 1) % o.len();
        let tris = [[h[i], o[i], o[j]], [h[i], o[j], h[j]]];
        for [a, b, c] in tris {
            m.indices.extend(if up { [a, b, c] } else { [a, c, b] });
        }
    }
}

/// Extrudes a closed counter-clockwise outline along Z, centred on z = 0.
/// The outline must be star-shaped around `kernel`, where the caps' fans
/// start.
fn prism(outline: &[DVec2], kernel: DVec2, height: f64, round: bool) -> Mesh {
    let h = height.abs() * 0.5;
    let ring = |z| outline.iter().map(|&p| at_z(p, z)).collect::<Vec<_>>();
    let mut m = Mesh::default();
    walls(&mut m, outline, -h, h, round);
    m.fan(at_z(kernel, h), &ring(h), DVec3::Z, false);
    m.fan(at_z(kernel, -h), &ring(-h), DVec3::NEG_Z, true);
    m
}

/// Extrudes the region between two counter-clockwise outlines that have a
/// point each at the same angles around the origin, centred on z = 0.
fn holed_prism(outer: &[DVec2], inner: &[DVec2], height: f64, outer_round: bool, inner_round: bool) -> Mesh {
    let h = height.abs() * 0.5;
    let hole: Vec<DVec2> = inner.iter().rev().copied().collect();
    let mut m = Mesh::default();
    walls(&mut m, outer, -h, h, outer_round);
    walls(&mut m, &hole, -h, h, inner_round);
    annulus(&mut m, outer, inner, h, true);
    annulus(&mut m, outer, inner, -h, false);
    m
}

/// A box of the given edge lengths, centred.
pub fn cuboid(size: DVec3) -> Mesh {
    let h = size.abs() * 0.5;
    let outline = [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)].map(|(x, y)| DVec2::new(x * h.x, y * h.y));
    prism(&outline, DVec2::ZERO, size.z, false)
}

/// A solid cylinder along Z, centred, with flat caps.
pub fn cylinder(radius: f64, height: f64, segments: u32) -> Mesh {
    prism(&circle(radius.abs(), segments), DVec2::ZERO, height, true)
}

/// A hollow cylinder (pipe, bush, washer) along Z, centred, with annular
/// end caps. An inner radius of zero gives a solid cylinder; one beyond the
/// outer radius is clamped to it.
pub fn tube(outer_r: f64, inner_r: f64, height: f64, segments: u32) -> Mesh {
    let outer_r = outer_r.abs();
    let inner_r = inner_r.abs().min(outer_r);
    if inner_r <= 0.0 {
        return cylinder(outer_r, height, segments);
    }
    holed_prism(
        &circle(outer_r, segments),
        &circle(inner_r, segments),
        height,
        true,
        true,
    )
}

/// A regular hexagonal prism (bolt head, nut) along Z, centred, with
/// corners on the ±X axis (so two flats are parallel to X).
pub fn hex_prism(across_flats: f64, height: f64) -> Mesh {
    let corner_r = across_flats.abs() / 3f64.sqrt();
    prism(&circle(corner_r, 6), DVec2::ZERO, height, false)
}

/// Outline points of one gear tooth, as (fraction of the tooth pitch from
/// the tooth's centre, on the tip circle?). Straight flanks make flat,
/// crisply shaded faces; the two extra root points keep the gap bottom
/// close to the root circle.
const TOOTH: [(f64, bool); 6] = [
    (-0.30, false),
    (-0.15, true),
    (0.15, true),
    (0.30, false),
    (0.30 + 0.4 / 3.0, false),
    (0.70 - 0.4 / 3.0, false),
];

/// A spur gear along Z, centred: a trapezoidal-tooth profile between the
/// root and tip circles, extruded `width`, with a round bore when
/// `bore_r > 0`. Tooth `k` is centred on the angle `k·2π/teeth` from +X.
pub fn gear(root_r: f64, tip_r: f64, teeth: u32, width: f64, bore_r: f64) -> Mesh {
    let root_r = root_r.abs();
    let tip_r = tip_r.abs().max(root_r);
    let teeth = teeth.max(MIN_SEGMENTS);
    let pitch = TAU / teeth as f64;
    let outline: Vec<DVec2> = (0..teeth)
        .flat_map(|k| {
            TOOTH.iter().map(move |&(f, on_tip)| {
                DVec2::from_angle((k as f64 + f) * pitch) * if on_tip { tip_r } else { root_r }
            })
        })
        .collect();
    // The bore must stay inside the root circle for the cap's spoke quads
    // to stay convex.
    let bore_r = bore_r.abs().min(root_r * 0.9);
    if bore_r <= 0.0 {
        return prism(&outline, DVec2::ZERO, width, false);
    }
    let bore: Vec<DVec2> = outline.iter().map(|p| p.normalize_or_zero() * bore_r).collect();
    holed_prism(&outline, &bore, width, false, true)
}

/// A pipe flange: a thick washer along Z, centred; its bolts are separate
/// parts.
pub fn flange(outer_r: f64, inner_r: f64, thickness: f64, segments: u32) -> Mesh {
    tube(outer_r, inner_r, thickness, segments)
}

/// A bent solid pipe: part of a torus around Z with tube radius `pipe_r`
/// whose centre line (radius `bend_r`) starts at (bend_r, 0, 0) heading +Y
/// and turns counter-clockwise by `angle_rad`, towards −X. Flat caps close
/// both ends so it meets straight pipes face to face.
pub fn elbow(pipe_r: f64, bend_r: f64, angle_rad: f64, segments_around: u32, segments_along: u32) -> Mesh {
    let r = pipe_r.abs();
    // A centre line tighter than the tube would fold the surface through
    // itself.
    let bend = bend_r.abs().max(r);
    let angle = if angle_rad.is_finite() {
        angle_rad.abs().min(TAU)
    } else {
        FRAC_PI_2
    };
    let around = segments_around.max(MIN_SEGMENTS);
    let along = segments_along.max(1);

    let mut m = Mesh::default();
    let ring = |phi: f64| {
        let radial = DVec3::new(phi.cos(), phi.sin(), 0.0);
        let centre = radial * bend;
        let dirs: Vec<DVec3> = (0..around)
            .map(|j| {
                let (s, c) = (TAU * j as f64 / around as f64).sin_cos();
                radial * c + DVec3::Z * s
            })
            .collect();
        (centre, dirs)
    };
    for i in 0..=along {
        let (centre, dirs) = ring(angle * i as f64 / along as f64);
        for n in dirs {
            m.vertex(centre + n * r, n);
        }
    }
    // ∂p/∂φ × ∂p/∂θ points outward, so φ-then-θ order is counter-clockwise.
    let v = |i: u32, j: u32| i * around + j % around;
    for i in 0..along {
        for j in 0..around {
            m.quad(v(i, j), v(i + 1, j), v(i + 1, j + 1), v(i, j + 1));
        }
    }
    // Rings run counter-clockwise seen from −tangent: right for the start
    // cap, reversed for the end cap.
    for (phi, reverse) in [(0.0, false), (angle, true)] {
        let (centre, dirs) = ring(phi);
        let tangent = DVec3::new(-phi.sin(), phi.cos(), 0.0);
        let pts: Vec<DVec3> = dirs.iter().map(|&n| centre + n * r).collect();
        m.fan(centre, &pts, if reverse { tangent } else { -tangent }, reverse);
    }
    m
}

/// An L-shaped angle bracket: one leg `leg_x` long along +X lying on
/// z = 0..thickness, one leg `leg_z` tall along +Z standing on
/// x = 0..thickness (outer corner on the origin), extruded `width` along Y
/// and centred on y = 0.
pub fn l_bracket(leg_x: f64, leg_z: f64, thickness: f64, width: f64) -> Mesh {
    let (a, b) = (leg_x.abs(), leg_z.abs());
    let t = thickness.abs().min(a).min(b);
    let outline = [(0.0, 0.0), (a, 0.0), (a, t), (t, t), (t, b), (0.0, b)].map(DVec2::from);
    // The square where the legs overlap sees the whole outline, so the cap
    // fans can start there.
    let profile = prism(&outline, DVec2::splat(t * 0.5), width, false);
    // Profile plane XY onto XZ (extrusion Z onto −Y): a rotation, so the
    // winding survives.
    profile.transformed(&DAffine3::from_rotation_x(FRAC_PI_2))
}

/// A hex-head bolt along Z: head on z = 0..head_height, shank from z = 0
/// down to −shank_len.
pub fn bolt(across_flats: f64, head_height: f64, shank_r: f64, shank_len: f64, segments: u32) -> Mesh {
    let (head_h, len) = (head_height.abs(), shank_len.abs());
    let head = hex_prism(across_flats, head_h).transformed(&DAffine3::from_translation(DVec3::Z * head_h * 0.5));
    let shank = cylinder(shank_r, len, segments).transformed(&DAffine3::from_translation(DVec3::NEG_Z * len * 0.5));
    head.merged(&shank)
}

#[cfg(test)]
mod tests {
    use std::f64::consts::PI;

    use glam::{DMat3, DQuat};

    use super::*;

    /// Checks every generator must pass: sizes, index range, unit normals,
    /// and winding that agrees with the normals.
    fn check(m: &Mesh) {
        assert_eq!(m.positions.len(), m.normals.len());
        assert!(!m.indices.is_empty() && m.indices.len() % 3 == 0);
        assert!(m.indices.iter().all(|&i| (i as usize) < m.positions.len()));
        assert!(m.positions.iter().all(|p| p.is_finite()));
        for n in &m.normals {
            assert!((n.length() - 1.0).abs() < 1e-9, "normal {n} is not unit");
        }
        for t in m.indices.chunks_exact(3) {
            let [a, b, c] = [t[0], t[1], t[2]].map(|i| m.positions[i as usize]);
            let face = (b - a).cross(c - a);
            if face.length() < 1e-9 {
                continue;
            }
            let avg = t.iter().fold(DVec3::ZERO, |s, &i| s + m.normals[i as usize]);
            assert!(face.dot(avg) > 0.0, "triangle {t:?} winds against its normals");
        }
    }

    fn assert_volume(m: &Mesh, expected: f64, rel: f64) {
        let v = m.signed_volume();
        assert!(v > 0.0, "volume {v} is not positive");
        assert!(
            ((v - expected) / expected).abs() < rel,
            "volume {v}, expected {expected}"
        );
    }

    /// Flat faces have axis-aligned normals on boxes and vertical or
    /// horizontal ones on extrusions: no smoothing across creases.
    fn all_normals(m: &Mesh, ok: impl Fn(DVec3) -> bool) -> bool {
        m.normals.iter().all(|&n| ok(n))
    }

    #[test]
    fn cuboid_is_exact_with_hard_edges() {
        let m = cuboid(DVec3::new(2.0, 3.0, 4.0));
        check(&m);
        assert_eq!(m.vertex_count(), 4 * 4 + 2 * 5);
        assert_eq!(m.triangle_count(), 8 + 8);
        assert_volume(&m, 24.0, 1e-12);
        assert!(all_normals(&m, |n| n.abs().max_element() == 1.0));
        let hi = m.positions.iter().fold(DVec3::MIN, |a, &p| a.max(p));
        assert_eq!(hi, DVec3::new(1.0, 1.5, 2.0));
    }

    #[test]
    fn cylinder_volume_and_radial_normals() {
        let m = cylinder(2.0, 5.0, 48);
        check(&m);
        assert_volume(&m, PI * 4.0 * 5.0, 0.01);
        for (p, n) in m.positions.iter().zip(&m.normals) {
            if n.z == 0.0 {
                assert!((n.truncate() - p.truncate() / 2.0).length() < 1e-9);
            }
        }
        // Too few segments are clamped to a triangle.
        let tri = cylinder(1.0, 1.0, 0);
        check(&tri);
        assert_eq!(tri.vertex_count(), 3 * 2 + 2 * 4);
    }

    #[test]
    fn tube_and_flange_volume() {
        let m = tube(3.0, 2.0, 4.0, 64);
        check(&m);
        assert_volume(&m, PI * (9.0 - 4.0) * 4.0, 0.01);
        let f = flange(10.0, 4.0, 2.0, 64);
        check(&f);
        assert_volume(&f, PI * (100.0 - 16.0) * 2.0, 0.01);
        // No bore gives a solid cylinder.
        assert_eq!(tube(1.0, 0.0, 1.0, 8), cylinder(1.0, 1.0, 8));
    }

    #[test]
    fn hex_prism_volume_and_flats() {
        let m = hex_prism(10.0, 3.0);
        check(&m);
        assert_volume(&m, 3f64.sqrt() / 2.0 * 100.0 * 3.0, 1e-9);
        assert!(all_normals(&m, |n| n.z == 0.0 || n.z.abs() == 1.0));
        let top = m.positions.iter().map(|p| p.y).fold(f64::MIN, f64::max);
        assert!((top - 5.0).abs() < 1e-9, "across flats must be 10, got {}", 2.0 * top);
    }

    #[test]
    fn gear_volume_bore_and_flat_faces() {
        let solid = gear(10.0, 12.0, 20, 5.0, 0.0);
        let bored = gear(10.0, 12.0, 20, 5.0, 3.0);
        check(&solid);
        check(&bored);
        let v = solid.signed_volume();
        assert!(v > PI * 100.0 * 5.0 && v < PI * 144.0 * 5.0, "gear volume {v}");
        assert_volume(&bored, v - PI * 9.0 * 5.0, 0.01);
        assert!(all_normals(&solid, |n| n.z == 0.0 || n.z.abs() == 1.0));
        assert_eq!(solid.triangle_count(), 20 * 6 * 2 + 2 * 20 * 6);
        // Tooth 0 points along +X.
        let reach = solid
            .positions
            .iter()
            .filter(|p| p.y.abs() < 2.0)
            .map(|p| p.x)
            .fold(f64::MIN, f64::max);
        assert!((reach - 12.0 * (0.15 * TAU / 20.0).cos()).abs() < 1e-9);
    }

    #[test]
    fn elbow_volume_by_pappus() {
        let m = elbow(2.0, 10.0, PI / 2.0, 32, 24);
        check(&m);
        assert_volume(&m, PI * 4.0 * 10.0 * PI / 2.0, 0.02);
        let start = DVec3::new(10.0, 0.0, 0.0);
        assert!(
            m.positions.iter().any(|p| (*p - start).length() < 1e-12),
            "start cap centre"
        );
        let end = DVec3::new(0.0, 10.0, 0.0);
        assert!(m.positions.iter().any(|p| (*p - end).length() < 1e-9), "end cap centre");
    }

    #[test]
    fn l_bracket_volume_and_placement() {
        let m = l_bracket(40.0, 30.0, 5.0, 20.0);
        check(&m);
        assert_volume(&m, (40.0 * 5.0 + 25.0 * 5.0) * 20.0, 1e-9);
        let lo = m.positions.iter().fold(DVec3::MAX, |a, &p| a.min(p));
        let hi = m.positions.iter().fold(DVec3::MIN, |a, &p| a.max(p));
        assert!((lo - DVec3::new(0.0, -10.0, 0.0)).length() < 1e-9);
        assert!((hi - DVec3::new(40.0, 10.0, 30.0)).length() < 1e-9);
    }

    #[test]
    fn bolt_is_head_plus_shank() {
        let m = bolt(10.0, 4.0, 3.0, 16.0, 32);
        check(&m);
        let expected = hex_prism(10.0, 4.0).signed_volume() + cylinder(3.0, 16.0, 32).signed_volume();
        assert_volume(&m, expected, 1e-9);
        let z = m.positions.iter().map(|p| p.z);
        assert_eq!(z.clone().fold(f64::MIN, f64::max), 4.0);
        assert_eq!(z.fold(f64::MAX, f64::min), -16.0);
    }

    #[test]
    fn transformed_keeps_normals_unit_and_faces_out() {
        let m = cylinder(1.0, 2.0, 16);
        let v = m.signed_volume();
        let rot = DQuat::from_rotation_arc(DVec3::Z, DVec3::new(1.0, 2.0, 3.0).normalize());
        let squash = DAffine3::from_mat3_translation(
            DMat3::from_quat(rot) * DMat3::from_diagonal(DVec3::new(3.0, 1.0, 0.5)),
            DVec3::new(100.0, -5.0, 7.0),
        );
        let t = m.transformed(&squash);
        check(&t);
        assert!((t.signed_volume() - v * 1.5).abs() < 1e-9);
        let mirror = m.transformed(&DAffine3::from_scale(DVec3::new(-1.0, 1.0, 1.0)));
        check(&mirror);
        assert!((mirror.signed_volume() - v).abs() < 1e-9);
        // A singular map must not produce NaN normals.
        let flat = m.transformed(&DAffine3::from_scale(DVec3::new(1.0, 1.0, 0.0)));
        assert!(flat.normals.iter().all(|n| (n.length() - 1.0).abs() < 1e-9));
    }

    #[test]
    fn into_primitive_keeps_everything() {
        let m = hex_prism(1.0, 1.0);
        let (n, i) = (m.vertex_count(), m.indices.clone());
        let p = m.into_primitive();
        assert_eq!(p.source_vertices, n as u64);
        assert_eq!(p.positions.len(), n);
        assert_eq!(p.normals.map(|v| v.len()), Some(n));
        assert_eq!(p.indices, i);
    }

    #[test]
    fn degenerate_inputs_do_not_panic() {
        let meshes = [
            cuboid(DVec3::ZERO),
            cuboid(DVec3::new(-1.0, 2.0, -3.0)),
            cylinder(0.0, 0.0, 0),
            tube(1.0, 5.0, 1.0, 1),
            tube(-2.0, -1.0, -1.0, 2),
            hex_prism(-2.0, -1.0),
            gear(0.0, 0.0, 0, 0.0, 0.0),
            gear(5.0, 2.0, 1, 1.0, 50.0),
            elbow(1.0, 0.0, 0.0, 0, 0),
            elbow(1.0, 3.0, f64::NAN, 2, 0),
            l_bracket(0.0, 0.0, 0.0, 0.0),
            l_bracket(10.0, 10.0, 50.0, 1.0),
            bolt(0.0, 0.0, 0.0, 0.0, 0),
        ];
        for m in &meshes {
            check(m);
        }
        assert!(cuboid(DVec3::new(-1.0, 2.0, -3.0)).signed_volume() > 0.0);
    }
}
