//! A minimal 3-vector over any `num-dual` scalar, so that the segment kernels can be written
//! once and evaluated in `f64`, dual or hyper-dual arithmetic.

use nalgebra::Point3;
use num_dual::DualNum;
use std::ops::{Add, Mul, Sub};

/// Scalar type of the generic kernels: `f64` or a dual number over `f64`.
pub(crate) trait Scalar: DualNum<Primitive = f64> + Copy {}
impl<T: DualNum<Primitive = f64> + Copy> Scalar for T {}

/// Cartesian vector `(x, y, z)` with components of type `T`.
#[derive(Clone, Copy, Debug)]
pub(crate) struct V3<T> {
    pub x: T,
    pub y: T,
    pub z: T,
}

impl<T: Scalar> V3<T> {
    /// Vector from components.
    pub fn new(x: T, y: T, z: T) -> Self {
        V3 { x, y, z }
    }

    /// Constant vector (no derivative part) from an `f64` point.
    pub fn from_point(p: &Point3<f64>) -> Self {
        V3::new(T::from(p.x), T::from(p.y), T::from(p.z))
    }

    /// Scalar product.
    pub fn dot(&self, o: &V3<T>) -> T {
        self.x * o.x + self.y * o.y + self.z * o.z
    }

    /// Scalar product with a constant vector.
    pub fn dot_f(&self, o: &V3<f64>) -> T {
        self.x * o.x + self.y * o.y + self.z * o.z
    }

    /// Euclidean norm.
    pub fn norm(&self) -> T {
        self.dot(self).sqrt()
    }

    /// Scaled by a scalar.
    pub fn scale(&self, s: T) -> V3<T> {
        V3::new(self.x * s, self.y * s, self.z * s)
    }

    /// Real (`f64`) part of every component.
    pub fn re(&self) -> V3<f64> {
        V3::new(self.x.re(), self.y.re(), self.z.re())
    }
}

impl<T: Scalar> Add for V3<T> {
    type Output = V3<T>;
    fn add(self, o: V3<T>) -> V3<T> {
        V3::new(self.x + o.x, self.y + o.y, self.z + o.z)
    }
}

impl<T: Scalar> Sub for V3<T> {
    type Output = V3<T>;
    fn sub(self, o: V3<T>) -> V3<T> {
        V3::new(self.x - o.x, self.y - o.y, self.z - o.z)
    }
}

impl<T: Scalar> Mul<f64> for V3<T> {
    type Output = V3<T>;
    fn mul(self, s: f64) -> V3<T> {
        V3::new(self.x * s, self.y * s, self.z * s)
    }
}

/// Euclidean distance from `p` to the segment `[a, b]` (all `f64`).
pub(crate) fn point_segment_distance(p: &V3<f64>, a: &V3<f64>, b: &V3<f64>) -> f64 {
    let ab = *b - *a;
    let ap = *p - *a;
    let len2 = ab.dot(&ab);
    let t = if len2 > 0.0 {
        (ap.dot(&ab) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (ap - ab * t).norm()
}

/// Minimum distance between the segments `[p0, p1]` and `[q0, q1]` (all `f64`).
///
/// Closest points of the two lines, clamped to the segments (Ericson, *Real-Time Collision
/// Detection*, 5.1.9), with the end-point distances as a safeguard for (near-)parallel pairs.
pub(crate) fn segment_segment_distance(p: [V3<f64>; 2], q: [V3<f64>; 2]) -> f64 {
    let d1 = p[1] - p[0];
    let d2 = q[1] - q[0];
    let r = p[0] - q[0];
    let (a, e, f) = (d1.dot(&d1), d2.dot(&d2), d2.dot(&r));
    let (b, c) = (d1.dot(&d2), d1.dot(&r));
    let denom = a * e - b * b;
    let mut best = point_segment_distance(&p[0], &q[0], &q[1])
        .min(point_segment_distance(&p[1], &q[0], &q[1]))
        .min(point_segment_distance(&q[0], &p[0], &p[1]))
        .min(point_segment_distance(&q[1], &p[0], &p[1]));
    if denom > 1e-12 * a * e && a > 0.0 && e > 0.0 {
        let s = ((b * f - c * e) / denom).clamp(0.0, 1.0);
        let t = ((b * s + f) / e).clamp(0.0, 1.0);
        let s = ((b * t - c) / a).clamp(0.0, 1.0);
        best = best.min(((p[0] + d1 * s) - (q[0] + d2 * t)).norm());
    }
    best
}
