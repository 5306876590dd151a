//! Rectangular filament loops in a horizontal plane or in a sidewall plane.
//!
//! A [`PlaneLoop`] is a rectangle with sides along x (`length_x`) and across the track
//! (`width`: along y in a horizontal plane, along z in a sidewall plane), centred at `center`.
//! Its **positive circulation** is counter-clockwise seen from the side its normal points to:
//! - [`Plane::Horizontal`]: normal `+z`, exactly [`RectLoop`] (same corners, same segments);
//! - [`Plane::Sidewall`] at `y = ±a`: the normal points to the track centre (`-y` on the
//!   [`Wall::Right`] wall `y > 0`, `+y` on the [`Wall::Left`] wall `y < 0`), so the positive
//!   circulation is counter-clockwise seen from the track centre. A sidewall loop is the
//!   horizontal loop rotated about x so that `+z` turns into its normal:
//!   `(x, y, z) ↦ (x, -z, y)` (right wall, `Rx(+90°)`) or `(x, z, -y)` (left wall, `Rx(-90°)`),
//!   then moved to its centre; the corner order is that image of [`RectLoop::corners`].
//!
//! The mutual inductance of two loops in any of these planes is [`mutual_loops`] of their
//! segments: its dispatch (module `inductance::filament`) sends perpendicular side pairs to 0,
//! parallel ones to Grover's closed form and every other pair to the semi-analytic quadrature,
//! so it holds for any orientation (the pose-derivative routes `inductance::fast` and
//! `inductance::attitude` assume horizontal loops and are not used here; the flux jets of
//! `network::magnets` use them for horizontal and, with y and z exchanged, sidewall pairs).
//!
//! Mirror image `y ↦ -y` ([`PlaneLoop::mirrored_y`]): reflection reverses circulation, so the
//! image of a loop with positive circulation is the loop at the mirrored place with negative
//! circulation (winding sign `-1`); mutual inductances are invariant under reflecting both loops.

use crate::geometry::{RectLoop, Segment};
use crate::inductance::mutual_loops;
use nalgebra::{Point3, Vector3};

/// The side of the track a sidewall loop stands on.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Wall {
    /// The wall at `y < 0`; the loop's normal is `+y`.
    Left,
    /// The wall at `y > 0`; the loop's normal is `-y`.
    Right,
}

impl Wall {
    /// The other wall.
    pub fn opposite(self) -> Wall {
        match self {
            Wall::Left => Wall::Right,
            Wall::Right => Wall::Left,
        }
    }

    /// `+1` for the right wall, `-1` for the left (the sign of its `y`).
    pub fn sign(self) -> f64 {
        match self {
            Wall::Left => -1.0,
            Wall::Right => 1.0,
        }
    }
}

/// The plane a loop lies in.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Plane {
    /// Parallel to `z = 0`, normal `+z` (today's guideway coils and magnets).
    Horizontal,
    /// Parallel to `y = 0` on one side of the track, normal towards the track centre.
    Sidewall(Wall),
}

/// A rectangular filament loop with sides along x and across the track, in a horizontal or a
/// sidewall plane (module docs for the circulation).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlaneLoop {
    /// Centre of the rectangle (m).
    pub center: Point3<f64>,
    /// Side along x (m).
    pub length_x: f64,
    /// Side across the track in the loop's plane: along y (horizontal) or z (sidewall) (m).
    pub width: f64,
    /// The plane.
    pub plane: Plane,
}

impl PlaneLoop {
    /// Horizontal loop (the same loop as [`RectLoop::new`]`(center, length_x, width)`).
    pub fn horizontal(center: Point3<f64>, length_x: f64, width: f64) -> PlaneLoop {
        PlaneLoop {
            center,
            length_x,
            width,
            plane: Plane::Horizontal,
        }
    }

    /// Sidewall loop on `wall`, centred at `center` (its `y` is the wall's plane), sides
    /// `length_x` along x and `height` along z.
    pub fn sidewall(wall: Wall, center: Point3<f64>, length_x: f64, height: f64) -> PlaneLoop {
        PlaneLoop {
            center,
            length_x,
            width: height,
            plane: Plane::Sidewall(wall),
        }
    }

    /// The horizontal loop of a [`RectLoop`].
    pub fn from_rect(r: &RectLoop) -> PlaneLoop {
        PlaneLoop::horizontal(r.center, r.length_x, r.width_y)
    }

    /// Unit normal of the positive circulation.
    pub fn normal(&self) -> Vector3<f64> {
        match self.plane {
            Plane::Horizontal => Vector3::z(),
            Plane::Sidewall(Wall::Right) => -Vector3::y(),
            Plane::Sidewall(Wall::Left) => Vector3::y(),
        }
    }

    /// The four corners in circulation order (module docs).
    pub fn corners(&self) -> [Point3<f64>; 4] {
        let flat = RectLoop::new(Point3::origin(), self.length_x, self.width).corners();
        let c = self.center;
        flat.map(|p| match self.plane {
            Plane::Horizontal => Point3::new(c.x + p.x, c.y + p.y, c.z),
            Plane::Sidewall(Wall::Right) => Point3::new(c.x + p.x, c.y, c.z + p.y),
            Plane::Sidewall(Wall::Left) => Point3::new(c.x + p.x, c.y, c.z - p.y),
        })
    }

    /// The four sides as segments in circulation order. For a horizontal loop these are
    /// exactly [`RectLoop::segments`].
    pub fn segments(&self) -> [Segment; 4] {
        match self.plane {
            Plane::Horizontal => RectLoop::new(self.center, self.length_x, self.width).segments(),
            _ => {
                let k = self.corners();
                [
                    Segment::new(k[0], k[1]),
                    Segment::new(k[1], k[2]),
                    Segment::new(k[2], k[3]),
                    Segment::new(k[3], k[0]),
                ]
            }
        }
    }

    /// The same loop shifted by `dx` along x.
    pub fn shifted_x(&self, dx: f64) -> PlaneLoop {
        let mut moved = *self;
        moved.center.x += dx;
        moved
    }

    /// The same loop moved by `d`.
    pub fn translated(&self, d: Vector3<f64>) -> PlaneLoop {
        let mut moved = *self;
        moved.center += d;
        moved
    }

    /// Mirror image in `y ↦ -y`, as a loop of positive circulation: the image circulates the
    /// other way, so it enters a circuit with winding sign `-1` (module docs).
    pub fn mirrored_y(&self) -> PlaneLoop {
        let mut image = *self;
        image.center.y = -image.center.y;
        if let Plane::Sidewall(w) = self.plane {
            image.plane = Plane::Sidewall(w.opposite());
        }
        image
    }

    /// Enclosed area (m²).
    pub fn area(&self) -> f64 {
        self.length_x * self.width
    }

    /// Perimeter (m).
    pub fn perimeter(&self) -> f64 {
        2.0 * (self.length_x + self.width)
    }

    /// Filament mutual inductance with `other` (H), both with positive circulation.
    pub fn mutual(&self, other: &PlaneLoop) -> f64 {
        mutual_loops(&self.segments(), &other.segments())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Rotation3;
    use std::f64::consts::FRAC_PI_2;

    fn rotate(segs: &[Segment], r: &Rotation3<f64>, t: Vector3<f64>) -> Vec<Segment> {
        segs.iter()
            .map(|s| Segment::new(r * s.a + t, r * s.b + t))
            .collect()
    }

    fn rel(a: f64, b: f64) -> f64 {
        (a - b).abs() / b.abs()
    }

    #[test]
    fn horizontal_loop_is_the_rect_loop() {
        let r = RectLoop::new(Point3::new(0.3, -0.2, 0.1), 0.5, 0.4);
        assert_eq!(PlaneLoop::from_rect(&r).segments(), r.segments());
        assert_eq!(PlaneLoop::from_rect(&r).corners(), r.corners());
    }

    #[test]
    fn sidewall_loops_circulate_about_the_normal_towards_the_centre() {
        for wall in [Wall::Left, Wall::Right] {
            let l = PlaneLoop::sidewall(wall, Point3::new(0.1, wall.sign() * 1.5, 0.2), 0.5, 0.3);
            let s = l.segments();
            for k in 0..4 {
                assert_eq!(s[k].b, s[(k + 1) % 4].a);
                assert_eq!(s[k].a.y, l.center.y);
            }
            // Vector area ½ Σ a × b along the normal equals the area.
            let va: Vector3<f64> = s
                .iter()
                .map(|g| 0.5 * (g.a - l.center).cross(&(g.b - l.center)))
                .sum();
            assert!((va - l.area() * l.normal()).norm() < 1e-15);
            assert!(l.normal().y * wall.sign() < 0.0, "normal faces the centre");
        }
    }

    /// The flat magnet-over-coil pair rotated about x into either sidewall (the coil on the wall,
    /// the magnet a gap in front of it) has the same mutual inductance, built directly as
    /// sidewall loops and as rotated segments; also with a yawed magnet (general kernel pairs).
    #[test]
    fn flat_pair_rotated_into_a_sidewall_keeps_its_mutual() {
        let (gap, a) = (0.12, 1.4);
        for (dx, dy) in [(0.0, 0.0), (0.37, 0.0), (-0.8, 0.05), (1.3, -0.11)] {
            let coil = RectLoop::new(Point3::origin(), 0.5, 0.5);
            let magnet = RectLoop::new(Point3::new(dx, dy, gap), 1.5, 0.5);
            let flat = mutual_loops(&magnet.segments(), &coil.segments());
            for wall in [Wall::Right, Wall::Left] {
                let s = wall.sign();
                // Right: (x, y, z) -> (x, a - z, y); left: (x, y, z) -> (x, -a + z, -y).
                let c = PlaneLoop::sidewall(wall, Point3::new(0.0, s * a, 0.0), 0.5, 0.5);
                let m = PlaneLoop::sidewall(wall, Point3::new(dx, s * (a - gap), s * dy), 1.5, 0.5);
                assert!(rel(m.mutual(&c), flat) < 1e-12, "{wall:?} {dx} {dy}");
                let r = Rotation3::from_axis_angle(&Vector3::x_axis(), s * FRAC_PI_2);
                let t = Vector3::new(0.0, s * a, 0.0);
                let rotated = mutual_loops(
                    &rotate(&magnet.segments(), &r, t),
                    &rotate(&coil.segments(), &r, t),
                );
                assert!(rel(rotated, flat) < 1e-10, "{wall:?} rotated");
            }
        }
        // A yawed magnet (sides at 0.3 rad to the coil's: every parallel-plane pair goes to
        // the quadrature), the whole system rotated by a generic rotation.
        let coil = RectLoop::new(Point3::origin(), 0.5, 0.5).segments();
        let yaw = Rotation3::from_axis_angle(&Vector3::z_axis(), 0.3);
        let magnet = rotate(
            &RectLoop::new(Point3::origin(), 1.5, 0.5).segments(),
            &yaw,
            Vector3::new(0.21, 0.04, 0.1),
        );
        let flat = mutual_loops(&magnet, &coil);
        let r = Rotation3::from_axis_angle(
            &nalgebra::Unit::new_normalize(Vector3::new(0.3, -1.0, 0.7)),
            1.1,
        );
        let t = Vector3::new(0.5, 1.2, -0.3);
        let turned = mutual_loops(&rotate(&magnet, &r, t), &rotate(&coil, &r, t));
        assert!(rel(turned, flat) < 1e-10, "{turned} vs {flat}");
    }

    #[test]
    fn mirror_image_with_reversed_sign_keeps_mutuals() {
        let c = PlaneLoop::sidewall(Wall::Right, Point3::new(0.0, 1.4, 0.3), 0.4, 0.35);
        let m = PlaneLoop::sidewall(Wall::Right, Point3::new(0.2, 1.27, 0.25), 1.07, 0.5);
        let direct = m.mutual(&c);
        // Both mirrored: each reverses its circulation, so the product of signs is +1.
        assert!(rel(m.mirrored_y().mutual(&c.mirrored_y()), direct) < 1e-12);
        let h = PlaneLoop::horizontal(Point3::new(0.1, 0.3, 0.0), 0.5, 0.4);
        let hm = PlaneLoop::horizontal(Point3::new(-0.2, 0.25, 0.15), 1.5, 0.5);
        assert!(rel(hm.mirrored_y().mutual(&h.mirrored_y()), hm.mutual(&h)) < 1e-12);
    }
}
