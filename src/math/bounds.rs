//! Axis-aligned and oriented bounding boxes, computed in f64.
//!
//! The oriented box here is the better of a PCA box and the axis-aligned box
//! (smaller volume, then smaller area for flat parts): decent and cheap. A
//! later, tighter method slots in behind [`Obb::fit`].

use glam::{DMat3, DVec3};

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
/// (longest first), each with a deterministic sign.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Obb {
    pub centre: DVec3,
    pub axes: [DVec3; 3],
    pub half_extents: DVec3,
}

impl Obb {
    /// Fits a box to the points: the better of PCA axes and world axes.
    pub fn fit(points: &[DVec3]) -> Self {
        if points.is_empty() {
            return Self::around(points, [DVec3::X, DVec3::Y, DVec3::Z]);
        }
        let pca = Self::around(points, pca_axes(points));
        let aabb = Self::around(points, [DVec3::X, DVec3::Y, DVec3::Z]);
        if aabb.score() <= pca.score() {
            aabb
        } else {
            pca
        }
    }

    /// The tightest box with the given orthonormal axes.
    pub fn around(points: &[DVec3], axes: [DVec3; 3]) -> Self {
        let mut lo = DVec3::splat(f64::INFINITY);
        let mut hi = DVec3::splat(f64::NEG_INFINITY);
        for &p in points {
            let c = DVec3::new(p.dot(axes[0]), p.dot(axes[1]), p.dot(axes[2]));
            lo = lo.min(c);
            hi = hi.max(c);
        }
        if points.is_empty() {
            lo = DVec3::ZERO;
            hi = DVec3::ZERO;
        }
        let mid = (lo + hi) * 0.5;
        let half = (hi - lo) * 0.5;
        let mut order = [0usize, 1, 2];
        // Stable sort: equal extents keep the incoming axis order, so the
        // choice is deterministic.
        order.sort_by(|&a, &b| half[b].total_cmp(&half[a]));
        let axes_sorted = order.map(|k| canonical_sign(axes[k]));
        let mut half_sorted = DVec3::ZERO;
        for (slot, &k) in order.iter().enumerate() {
            half_sorted[slot] = half[k];
        }
        let centre = axes[0] * mid.x + axes[1] * mid.y + axes[2] * mid.z;
        Self {
            centre,
            axes: axes_sorted,
            half_extents: half_sorted,
        }
    }

    pub fn volume(&self) -> f64 {
        8.0 * self.half_extents.x * self.half_extents.y * self.half_extents.z
    }

    fn area(&self) -> f64 {
        let e = self.half_extents * 2.0;
        2.0 * (e.x * e.y + e.y * e.z + e.z * e.x)
    }

    /// Volume first; flat parts (volume ~0) compare by area.
    fn score(&self) -> (f64, f64) {
        let v = self.volume();
        let scale = (self.half_extents.x * 2.0).powi(3);
        if v <= scale * 1e-12 {
            (0.0, self.area())
        } else {
            (v, self.area())
        }
    }

    pub fn longest_axis(&self) -> DVec3 {
        self.axes[0]
    }
}

/// Flips `v` so that its largest-magnitude component is positive (the first
/// such component on ties), making axis signs independent of the fit.
pub fn canonical_sign(v: DVec3) -> DVec3 {
    let a = v.abs();
    let k = if a.x >= a.y && a.x >= a.z {
        0
    } else if a.y >= a.z {
        1
    } else {
        2
    };
    if v[k] < 0.0 {
        -v
    } else {
        v
    }
}

/// Principal axes of the point covariance (f64, Jacobi eigenvectors).
fn pca_axes(points: &[DVec3]) -> [DVec3; 3] {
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
    let (vecs, _) = jacobi_eigen(c);
    let x = vecs.x_axis.normalize_or(DVec3::X);
    let y = (vecs.y_axis - x * x.dot(vecs.y_axis)).normalize_or(any_perpendicular(x));
    [x, y, x.cross(y)]
}

fn any_perpendicular(v: DVec3) -> DVec3 {
    let c = if v.x.abs() < 0.9 { DVec3::X } else { DVec3::Y };
    v.cross(c).normalize()
}

/// Eigen-decomposition of a symmetric 3×3 matrix by cyclic Jacobi sweeps.
/// Returns eigenvectors as columns and the eigenvalues.
pub fn jacobi_eigen(mut a: [[f64; 3]; 3]) -> (DMat3, [f64; 3]) {
    let mut v = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
    for _sweep in 0..50 {
        let off = a[0][1].abs() + a[0][2].abs() + a[1][2].abs();
        let diag = a[0][0].abs() + a[1][1].abs() + a[2][2].abs();
        if off <= diag * 1e-15 || off == 0.0 {
            break;
        }
        for (p, q) in [(0usize, 1usize), (0, 2), (1, 2)] {
            if a[p][q].abs() < f64::MIN_POSITIVE {
                continue;
            }
            let theta = (a[q][q] - a[p][p]) / (2.0 * a[p][q]);
            let t = theta.signum() / (theta.abs() + (theta * theta + 1.0).sqrt());
            let t = if theta == 0.0 { 1.0 } else { t };
            let c = 1.0 / (t * t + 1.0).sqrt();
            let s = t * c;
            for row in a.iter_mut() {
                let (akp, akq) = (row[p], row[q]);
                row[p] = c * akp - s * akq;
                row[q] = s * akp + c * akq;
            }
            let (rp, rq) = (a[p], a[q]);
            for k in 0..3 {
                a[p][k] = c * rp[k] - s * rq[k];
                a[q][k] = s * rp[k] + c * rq[k];
            }
            for row in v.iter_mut() {
                let vp = row[p];
                let vq = row[q];
                row[p] = c * vp - s * vq;
                row[q] = s * vp + c * vq;
            }
        }
    }
    let cols = DMat3::from_cols(
        DVec3::new(v[0][0], v[1][0], v[2][0]),
        DVec3::new(v[0][1], v[1][1], v[2][1]),
        DVec3::new(v[0][2], v[1][2], v[2][2]),
    );
    (cols, [a[0][0], a[1][1], a[2][2]])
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

    #[test]
    fn signs_are_canonical() {
        assert_eq!(canonical_sign(DVec3::new(-0.2, -0.9, 0.1)), DVec3::new(0.2, 0.9, -0.1));
        assert_eq!(canonical_sign(DVec3::new(-0.5, 0.5, 0.0)), DVec3::new(0.5, -0.5, 0.0));
    }
}
