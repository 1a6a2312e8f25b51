//! Frames (the axes of an oriented box) that need no search: world axes, a
//! frame from a direction or a covariance, the principal axes of a hull's
//! surface, the exact frames of point sets that span less than 3D (through
//! the minimum-area rectangle), and the hull's flat faces, whose normals a
//! search tries as axes; plus a box's volume on given axes.

use glam::{DVec2, DVec3};

use super::eigen::jacobi_eigen;
use super::hull::{Dim, Hull};

/// Three orthonormal axes.
pub type Frame = [DVec3; 3];

pub const WORLD: Frame = [DVec3::X, DVec3::Y, DVec3::Z];

/// Facets whose normals are this close (cosine) are one flat face; CAD
/// faces tessellate into many coplanar triangles that should count once.
const FACET_COS: f64 = 1.0 - 1e-8;

/// Axes for point sets that span less than 3D, where the answer is exact:
/// world axes for a point, the line's direction, or the polygon's normal
/// with its minimum-area rectangle.
pub fn degenerate_frame(hull: &Hull) -> Option<Frame> {
    match hull.dim {
        Dim::Empty | Dim::Point => Some(WORLD),
        Dim::Segment => Some(frame_from_direction(hull.points[1] - hull.points[0])),
        Dim::Polygon { normal } => {
            let (b1, b2) = normal.any_orthonormal_pair();
            let flat: Vec<DVec2> = hull.points.iter().map(|&p| DVec2::new(p.dot(b1), p.dot(b2))).collect();
            let (u2, _) = min_area_rect(&flat);
            let u = b1 * u2.x + b2 * u2.y;
            Some([normal, u, normal.cross(u)])
        }
        Dim::Solid => None,
    }
}

/// A frame whose first axis is `d`, completed deterministically; world axes
/// when `d` has no direction.
pub fn frame_from_direction(d: DVec3) -> Frame {
    // Scaled first, so that tiny and huge vectors do not under- or
    // overflow in the length.
    let d = (d / d.abs().max_element()).normalize_or_zero();
    if d == DVec3::ZERO || !d.is_finite() {
        return WORLD;
    }
    // The world axis least aligned with d gives a well-conditioned cross.
    let a = d.abs();
    let helper = if a.x <= a.y && a.x <= a.z {
        DVec3::X
    } else if a.y <= a.z {
        DVec3::Y
    } else {
        DVec3::Z
    };
    let u = d.cross(helper).normalize();
    [d, u, d.cross(u)]
}

/// Principal axes of the hull's surface (area-weighted, as Gottschalk et
/// al. 1996 do), which unlike the vertices' covariance does not depend on
/// how densely each part of the surface is tessellated.
pub fn pca_frame(hull: &Hull) -> Frame {
    if let Dim::Empty | Dim::Point | Dim::Segment = hull.dim {
        return degenerate_frame(hull).unwrap_or(WORLD);
    }
    // Moments about a point on the hull keep the sums well-conditioned far
    // from the origin.
    let o = hull.points[0];
    let mut area = 0.0;
    let mut first = DVec3::ZERO;
    let mut second = [[0.0f64; 3]; 3];
    for t in &hull.triangles {
        let [a, b, c] = t.map(|i| hull.points[i as usize] - o);
        let w = (b - a).cross(c - a).length() * 0.5;
        let m = (a + b + c) / 3.0;
        area += w;
        first += m * w;
        for i in 0..3 {
            for j in 0..3 {
                second[i][j] += w / 12.0 * (9.0 * m[i] * m[j] + a[i] * a[j] + b[i] * b[j] + c[i] * c[j]);
            }
        }
    }
    if area.is_nan() || area <= 0.0 {
        return WORLD;
    }
    let mean = first / area;
    let mut cov = [[0.0f64; 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            cov[i][j] = second[i][j] / area - mean[i] * mean[j];
        }
    }
    frame_from_covariance(cov)
}

/// Eigenvectors of a covariance matrix as an orthonormal frame.
pub fn frame_from_covariance(cov: [[f64; 3]; 3]) -> Frame {
    if !cov.iter().flatten().all(|x| x.is_finite()) {
        return WORLD;
    }
    let (vecs, _) = jacobi_eigen(cov);
    let x = vecs.x_axis.normalize_or(DVec3::X);
    let y = (vecs.y_axis - x * x.dot(vecs.y_axis)).normalize_or(frame_from_direction(x)[1]);
    [x, y, x.cross(y)]
}

/// The hull's flat faces (coplanar triangles merged), largest first: unit
/// normal and area.
pub fn facets(hull: &Hull) -> Vec<(DVec3, f64)> {
    if hull.dim != Dim::Solid {
        return Vec::new();
    }
    let mut out = Vec::new();
    for (seed, members) in hull.coplanar_regions(FACET_COS) {
        let (mut sum, mut area) = (DVec3::ZERO, 0.0);
        for f in members {
            let a = hull.triangle_area(f);
            sum += hull.normals[f] * a;
            area += a;
        }
        let normal = sum.normalize_or(hull.normals[seed]);
        if normal != DVec3::ZERO {
            out.push((normal, area));
        }
    }
    out.sort_by(|a, b| b.1.total_cmp(&a.1));
    out
}

/// The minimum-area rectangle around a convex, counter-clockwise polygon:
/// the unit direction of one side and the area. One side of a minimal
/// rectangle is flush with a polygon edge (Freeman and Shapira 1975), so
/// rotating calipers over the edges find it in linear time.
pub fn min_area_rect(poly: &[DVec2]) -> (DVec2, f64) {
    let m = poly.len();
    if m < 3 {
        let d = if m == 2 { poly[1] - poly[0] } else { DVec2::X };
        return (d.normalize_or(DVec2::X), 0.0);
    }
    let next = |k: usize| (k + 1) % m;
    let (mut r, mut t, mut l) = (0usize, 0usize, 0usize);
    let mut best = (DVec2::X, f64::INFINITY);
    for i in 0..m {
        let e = poly[next(i)] - poly[i];
        let Some(u) = e.try_normalize() else { continue };
        let v = u.perp();
        if best.1.is_infinite() {
            // First usable edge: place the calipers by a full scan.
            let by = |w: DVec2| {
                (0..m)
                    .max_by(|&a, &b| poly[a].dot(w).total_cmp(&poly[b].dot(w)))
                    .unwrap_or(0)
            };
            (r, t, l) = (by(u), by(v), by(-u));
        } else {
            // Each caliper only ever moves forward as the edges turn.
            for _ in 0..m {
                if (poly[next(r)] - poly[r]).dot(u) > 0.0 {
                    r = next(r);
                } else {
                    break;
                }
            }
            for _ in 0..m {
                if (poly[next(t)] - poly[t]).dot(v) > 0.0 {
                    t = next(t);
                } else {
                    break;
                }
            }
            for _ in 0..m {
                if (poly[next(l)] - poly[l]).dot(u) < 0.0 {
                    l = next(l);
                } else {
                    break;
                }
            }
        }
        let area = (poly[r] - poly[l]).dot(u) * (poly[t] - poly[i]).dot(v);
        if area < best.1 {
            best = (u, area);
        }
    }
    if best.1.is_infinite() {
        return (DVec2::X, 0.0);
    }
    // Measured again over every vertex, so that a caliper stopped early by
    // rounding cannot report a rectangle smaller than the polygon.
    let u = best.0;
    let v = u.perp();
    let (mut lo, mut hi) = (DVec2::splat(f64::INFINITY), DVec2::splat(f64::NEG_INFINITY));
    for p in poly {
        let c = DVec2::new(p.dot(u), p.dot(v));
        lo = lo.min(c);
        hi = hi.max(c);
    }
    let s = hi - lo;
    (u, s.x * s.y)
}

/// Volume of the box with the given axes around the points.
pub fn box_volume(points: &[DVec3], f: &Frame) -> f64 {
    if points.is_empty() {
        return 0.0;
    }
    let (mut lo, mut hi) = (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY));
    for p in points {
        let c = DVec3::new(p.dot(f[0]), p.dot(f[1]), p.dot(f[2]));
        lo = lo.min(c);
        hi = hi.max(c);
    }
    let s = hi - lo;
    s.x * s.y * s.z
}

#[cfg(test)]
mod tests {
    use super::*;

    fn square(n: usize) -> Vec<DVec2> {
        (0..n)
            .map(|k| DVec2::from_angle(std::f64::consts::TAU * k as f64 / n as f64 + 0.3))
            .collect()
    }

    #[test]
    fn calipers_find_the_rotated_rectangle() {
        let rot = DVec2::from_angle(0.6);
        let rect = [(-2.0, -1.0), (2.0, -1.0), (2.0, 1.0), (-2.0, 1.0)].map(|(x, y)| rot.rotate(DVec2::new(x, y)));
        let (u, area) = min_area_rect(&rect);
        assert!((area - 8.0).abs() < 1e-12, "{area}");
        assert!(u.dot(rot).abs() > 1.0 - 1e-12 || u.dot(rot.perp()).abs() > 1.0 - 1e-12);
        // A regular polygon: the square around a 4-gon is itself.
        let (_, a) = min_area_rect(&square(4));
        assert!((a - 2.0).abs() < 1e-12, "{a}");
        // A regular 64-gon's rectangle is between the inscribed and the
        // circumscribed circle's squares.
        let (_, a) = min_area_rect(&square(64));
        let c = (std::f64::consts::PI / 64.0).cos();
        assert!(a >= 4.0 * c * c - 1e-12 && a <= 4.0 + 1e-12, "{a}");
        assert_eq!(min_area_rect(&[]).1, 0.0);
        assert_eq!(min_area_rect(&[DVec2::ONE, DVec2::new(1.0, 3.0)]), (DVec2::Y, 0.0));
    }

    #[test]
    fn surface_pca_ignores_vertex_density() {
        // A 4×2×1 box whose +X face carries a dense grid of extra vertices:
        // vertex PCA tilts towards them, surface PCA does not care.
        let mut pts = Vec::new();
        for i in 0..8 {
            pts.push(DVec3::new(
                if i & 1 == 0 { -2.0 } else { 2.0 },
                if i & 2 == 0 { -1.0 } else { 1.0 },
                if i & 4 == 0 { -0.5 } else { 0.5 },
            ));
        }
        for i in 0..=20 {
            for j in 0..=20 {
                pts.push(DVec3::new(2.0, -1.0 + i as f64 * 0.1, -0.5 + j as f64 * 0.05));
            }
        }
        let f = pca_frame(&Hull::new(&pts));
        assert!(f.iter().all(|a| a.abs().max_element() > 1.0 - 1e-9), "{f:?}");
    }

    #[test]
    fn frames_are_orthonormal_for_any_direction() {
        for d in [
            DVec3::X,
            DVec3::NEG_Z,
            DVec3::new(1.0, 1.0, 1.0),
            DVec3::new(0.0, 3e-200, 0.0),
        ] {
            let f = frame_from_direction(d);
            assert!((f[0].cross(f[1]).dot(f[2]) - 1.0).abs() < 1e-12, "{d} {f:?}");
            assert!(
                f[0].dot((d / d.abs().max_element()).normalize()) > 1.0 - 1e-12,
                "{d} {f:?}"
            );
        }
        assert_eq!(frame_from_direction(DVec3::ZERO), WORLD);
        assert_eq!(frame_from_direction(DVec3::NAN), WORLD);
    }

    #[test]
    fn facets_merge_coplanar_triangles() {
        let mut pts = Vec::new();
        for i in 0..=4 {
            for j in 0..=4 {
                let (a, b) = (i as f64 / 4.0, j as f64 / 4.0);
                pts.extend([DVec3::new(a, b, 0.0), DVec3::new(a, b, 1.0)]);
            }
        }
        pts.extend([DVec3::new(0.5, 0.5, 2.0)]);
        let f = facets(&Hull::new(&pts));
        // Bottom, four sides, four roof triangles.
        assert_eq!(f.len(), 9, "{f:?}");
        let bottom = f.iter().find(|(n, _)| n.dot(DVec3::NEG_Z) > 1.0 - 1e-12).unwrap();
        assert!((bottom.1 - 1.0).abs() < 1e-12, "{bottom:?}");
        let roof = 4.0 * 0.5 * 1.25f64.sqrt();
        assert!((f.iter().map(|x| x.1).sum::<f64>() - 5.0 - roof).abs() < 1e-12);
        assert!(f[..5].iter().all(|x| (x.1 - 1.0).abs() < 1e-12));
    }
}
