//! Self inductance of a rectangular loop of thick conductor by the geometric-mean-distance
//! (GMD) method.
//!
//! The self inductance of a conductor with uniform current density is the mean of the
//! filament mutual inductance over pairs of points of its cross-section; since the filament
//! formula depends on the distance through $\ln d$ (to leading order), the mean is obtained by
//! replacing $d$ with the geometric mean distance $g$ of the cross-section from itself,
//! $\ln g = \frac{1}{A^2}\int_A\int_A \ln|\mathbf p - \mathbf q|\,dA\,dA$ (Maxwell).
//!
//! For a square of side $a$ (Maxwell, *Treatise on Electricity and Magnetism*, Vol. II,
//! Art. 691-692; Grover, *Inductance Calculations*, 1946, geometric-mean-distance tables):
//! $$ \ln\frac{g}{a} = \frac{\ln 2}{3} + \frac{\pi}{3} - \frac{25}{12},\qquad
//!    g = 0.447049\,a . $$
//!
//! A rectangle with sides $l$ (along x) and $w$ (along y) at the conductor centre line is four
//! straight conductors. With $P(l, d) = 2[l\,\mathrm{asinh}(l/d) - \sqrt{l^2 + d^2} + d]$ the
//! Neumann integral of two aligned parallel filaments (module `parallel`), the partial self
//! inductance of a side is $\frac{\mu_0}{4\pi}P(l, g)$, opposite sides are antiparallel at
//! distance $w$ (or $l$), and adjacent sides are perpendicular (no coupling):
//! $$ L = \frac{\mu_0}{4\pi}\bigl[2P(l, g) + 2P(w, g) - 2P(l, w) - 2P(w, l)\bigr]. $$
//! This keeps the $O(g/l)$ terms of $P$ that the usual closed formula for a rectangle of thin
//! wire drops (Grover's rectangle formula with the wire radius replaced by $g$); they raise
//! $L$ by $\frac{\mu_0}{4\pi}\,8g\,(1 + O(g/l))$.

use super::parallel::aligned_pair;
use super::MU0_OVER_4PI;

/// $g/a$ of a square cross-section: $\exp(\ln 2/3 + \pi/3 - 25/12) = 0.4470491559\ldots$
fn square_gmd_ratio() -> f64 {
    (std::f64::consts::LN_2 / 3.0 + std::f64::consts::FRAC_PI_3 - 25.0 / 12.0).exp()
}

/// Geometric mean distance (m) of a square conductor cross-section of side `side` (m) from
/// itself: $0.44705\,a$, exactly $a\exp(\ln 2/3 + \pi/3 - 25/12)$ (Maxwell, *Treatise on
/// Electricity and Magnetism*, Vol. II, Art. 691-692; Grover, *Inductance Calculations*, 1946).
pub fn gmd_square(side: f64) -> f64 {
    side * square_gmd_ratio()
}

/// Self inductance (H) of a rectangular loop of thick conductor with sides `length_x` and
/// `width_y` (m) measured at the conductor centre line, the conductor represented by its
/// geometric mean distance `gmd` (m, see [`gmd_square`]).
///
/// Sum of the partial self inductances of the four sides (straight-conductor formula with
/// distance `gmd`) minus the mutual inductances of the antiparallel opposite sides, each
/// counted twice (see the module docs for the formula). Returns `NaN` unless all three
/// lengths are positive and finite.
pub fn rect_self_inductance(length_x: f64, width_y: f64, gmd: f64) -> f64 {
    let valid = [length_x, width_y, gmd]
        .iter()
        .all(|v| v.is_finite() && *v > 0.0);
    if !valid {
        return f64::NAN;
    }
    let (l, w) = (length_x, width_y);
    let partial = aligned_pair(l, gmd) + aligned_pair(w, gmd);
    let opposite = aligned_pair(l, w) + aligned_pair(w, l);
    MU0_OVER_4PI * 2.0 * (partial - opposite)
}
