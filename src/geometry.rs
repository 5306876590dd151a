//! Straight filament segments, rectangular filament loops and the rigid-body pose of the vehicle.
//!
//! Frame: `x` along the guideway (direction of travel), `y` lateral, `z` up. The guideway coils
//! lie in the plane `z = 0` (conductor centre lines). The vehicle body frame has its origin in the
//! plane of the magnet filaments; the pose coordinate `z` is therefore the **gap**: the vertical
//! distance between the magnet filament plane and the coil filament plane.
//!
//! Pose `q = (x, y, z, θx, θy, θz)`: a body point `p_b` sits in the world at
//! `p_w = (x, y, z) + R(θ) p_b` with `R = Rz(θz) · Ry(θy) · Rx(θx)` (roll about x, then pitch about
//! y, then yaw about z; intrinsic z-y'-x'' Tait-Bryan angles). All lengths in metres.

use nalgebra::{Point3, Rotation3, Vector3};

/// Index of a pose coordinate in `q = (x, y, z, θx, θy, θz)`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Dof {
    /// Longitudinal position (m).
    X = 0,
    /// Lateral position (m).
    Y = 1,
    /// Gap: height of the magnet plane above the coil plane (m).
    Z = 2,
    /// Roll angle about x (rad).
    Roll = 3,
    /// Pitch angle about y (rad).
    Pitch = 4,
    /// Yaw angle about z (rad).
    Yaw = 5,
}

impl Dof {
    /// All six pose coordinates in state order.
    pub const ALL: [Dof; 6] = [Dof::X, Dof::Y, Dof::Z, Dof::Roll, Dof::Pitch, Dof::Yaw];

    /// Position of this coordinate in the pose vector.
    pub fn index(self) -> usize {
        self as usize
    }

    /// Short name used in case files and outputs.
    pub fn name(self) -> &'static str {
        match self {
            Dof::X => "x",
            Dof::Y => "y",
            Dof::Z => "z",
            Dof::Roll => "roll",
            Dof::Pitch => "pitch",
            Dof::Yaw => "yaw",
        }
    }

    /// Parse the short name used in case files.
    pub fn from_name(name: &str) -> Option<Dof> {
        Dof::ALL.into_iter().find(|d| d.name() == name)
    }

    /// True for the three rotations.
    pub fn is_rotation(self) -> bool {
        self.index() >= 3
    }
}

/// Rigid-body pose of the vehicle, `q = (x, y, z, θx, θy, θz)` (m, m, m, rad, rad, rad).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pose {
    /// The six coordinates in [`Dof`] order.
    pub q: [f64; 6],
}

impl Pose {
    /// Pose at longitudinal position `x` and gap `z`, no lateral offset, no rotation.
    pub fn at(x: f64, z: f64) -> Pose {
        Pose {
            q: [x, 0.0, z, 0.0, 0.0, 0.0],
        }
    }

    /// True when all three angles are exactly zero.
    pub fn is_unrotated(&self) -> bool {
        self.q[3] == 0.0 && self.q[4] == 0.0 && self.q[5] == 0.0
    }

    /// Rotation matrix `Rz(θz) Ry(θy) Rx(θx)`.
    pub fn rotation(&self) -> Rotation3<f64> {
        Rotation3::from_euler_angles(self.q[3], self.q[4], self.q[5])
    }

    /// Translation part `(x, y, z)`.
    pub fn translation(&self) -> Vector3<f64> {
        Vector3::new(self.q[0], self.q[1], self.q[2])
    }

    /// Map a body-frame point into the world frame.
    pub fn to_world(&self, p_body: &Point3<f64>) -> Point3<f64> {
        Point3::from(self.rotation() * p_body.coords + self.translation())
    }
}

/// A straight filament from `a` to `b` (current flows from `a` to `b`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Segment {
    /// Start point (m).
    pub a: Point3<f64>,
    /// End point (m).
    pub b: Point3<f64>,
}

impl Segment {
    /// Segment from `a` to `b`.
    pub fn new(a: Point3<f64>, b: Point3<f64>) -> Segment {
        Segment { a, b }
    }

    /// Length (m).
    pub fn length(&self) -> f64 {
        (self.b - self.a).norm()
    }

    /// Unit direction from `a` to `b`.
    pub fn direction(&self) -> Vector3<f64> {
        (self.b - self.a).normalize()
    }

    /// The segment moved rigidly by `pose` (both ends mapped body -> world).
    pub fn transformed(&self, pose: &Pose) -> Segment {
        Segment::new(pose.to_world(&self.a), pose.to_world(&self.b))
    }
}

/// A rectangular filament loop in a plane parallel to `z = 0`, sides along x and y,
/// current circulating counter-clockwise seen from +z (positive normal +z).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RectLoop {
    /// Centre of the rectangle (m).
    pub center: Point3<f64>,
    /// Side along x (m).
    pub length_x: f64,
    /// Side along y (m).
    pub width_y: f64,
}

impl RectLoop {
    /// Loop centred at `center` with sides `length_x` (along x) and `width_y` (along y).
    pub fn new(center: Point3<f64>, length_x: f64, width_y: f64) -> RectLoop {
        RectLoop {
            center,
            length_x,
            width_y,
        }
    }

    /// The four corners, counter-clockwise seen from +z, starting at (-x, -y).
    pub fn corners(&self) -> [Point3<f64>; 4] {
        let (hx, hy) = (0.5 * self.length_x, 0.5 * self.width_y);
        let c = self.center;
        [
            Point3::new(c.x - hx, c.y - hy, c.z),
            Point3::new(c.x + hx, c.y - hy, c.z),
            Point3::new(c.x + hx, c.y + hy, c.z),
            Point3::new(c.x - hx, c.y + hy, c.z),
        ]
    }

    /// The four sides as segments in circulation order: +x side bottom, +y right, -x top, -y left.
    pub fn segments(&self) -> [Segment; 4] {
        let k = self.corners();
        [
            Segment::new(k[0], k[1]),
            Segment::new(k[1], k[2]),
            Segment::new(k[2], k[3]),
            Segment::new(k[3], k[0]),
        ]
    }

    /// The same loop shifted by `dx` along x.
    pub fn shifted_x(&self, dx: f64) -> RectLoop {
        let mut moved = *self;
        moved.center.x += dx;
        moved
    }

    /// Enclosed area (m^2).
    pub fn area(&self) -> f64 {
        self.length_x * self.width_y
    }

    /// Perimeter (m).
    pub fn perimeter(&self) -> f64 {
        2.0 * (self.length_x + self.width_y)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pose_maps_points_with_documented_rotation_order() {
        // Yaw of 90 degrees turns body +x into world +y; the translation then adds.
        let pose = Pose {
            q: [1.0, 2.0, 0.3, 0.0, 0.0, std::f64::consts::FRAC_PI_2],
        };
        let p = pose.to_world(&Point3::new(1.0, 0.0, 0.0));
        assert!((p - Point3::new(1.0, 3.0, 0.3)).norm() < 1e-15);
        // Pitch of +90 degrees turns body +x into world -z (right-handed about +y).
        let pose = Pose {
            q: [0.0, 0.0, 0.0, 0.0, std::f64::consts::FRAC_PI_2, 0.0],
        };
        let p = pose.to_world(&Point3::new(1.0, 0.0, 0.0));
        assert!((p - Point3::new(0.0, 0.0, -1.0)).norm() < 1e-15);
    }

    #[test]
    fn loop_segments_close_and_circulate_counter_clockwise() {
        let l = RectLoop::new(Point3::new(0.2, -0.1, 0.0), 0.5, 0.4);
        let s = l.segments();
        for k in 0..4 {
            assert_eq!(s[k].b, s[(k + 1) % 4].a);
        }
        // Signed area from the shoelace formula is positive for counter-clockwise circulation.
        let area: f64 = s
            .iter()
            .map(|g| 0.5 * (g.a.x * g.b.y - g.b.x * g.a.y))
            .sum();
        assert!((area - l.area()).abs() < 1e-15);
        assert!((s.iter().map(Segment::length).sum::<f64>() - l.perimeter()).abs() < 1e-15);
    }
}
