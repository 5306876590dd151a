//! Clipping of polylines to a chart's axis ranges (plotters draws outside the plotting area
//! otherwise, over the tick labels).
//!
//! Each segment is clipped by the Liang–Barsky method: with p(t) = a + t (b - a), t in [0, 1],
//! the part inside x0 <= x <= x1, y0 <= y <= y1 is the t interval left after intersecting the
//! four half-plane conditions. Non-finite points split the polyline.

/// Axis bounds ((x0, x1), (y0, y1)) with x0 <= x1 and y0 <= y1.
pub type Bounds = ((f64, f64), (f64, f64));

/// Whether `p` is finite and within `bounds` (edges included).
pub fn inside(p: (f64, f64), ((x0, x1), (y0, y1)): Bounds) -> bool {
    p.0 >= x0 && p.0 <= x1 && p.1 >= y0 && p.1 <= y1
}

/// The part of segment a-b within `bounds`, if any.
fn clip_segment(
    a: (f64, f64),
    b: (f64, f64),
    ((x0, x1), (y0, y1)): Bounds,
) -> Option<((f64, f64), (f64, f64))> {
    let (dx, dy) = (b.0 - a.0, b.1 - a.1);
    let (mut t0, mut t1) = (0.0_f64, 1.0_f64);
    for (p, q) in [
        (-dx, a.0 - x0),
        (dx, x1 - a.0),
        (-dy, a.1 - y0),
        (dy, y1 - a.1),
    ] {
        if p == 0.0 {
            if q < 0.0 {
                return None;
            }
        } else if p < 0.0 {
            t0 = t0.max(q / p);
        } else {
            t1 = t1.min(q / p);
        }
    }
    let at = |t: f64| (a.0 + t * dx, a.1 + t * dy);
    (t0 <= t1).then(|| {
        (
            if t0 > 0.0 { at(t0) } else { a },
            if t1 < 1.0 { at(t1) } else { b },
        )
    })
}

/// The visible pieces of a polyline: split at non-finite points and clipped to `bounds`.
/// Pieces have at least two points.
pub fn clip_polyline(points: &[(f64, f64)], bounds: Bounds) -> Vec<Vec<(f64, f64)>> {
    let finite = |p: &(f64, f64)| p.0.is_finite() && p.1.is_finite();
    let mut runs = Vec::new();
    let mut run: Vec<(f64, f64)> = Vec::new();
    for w in points.windows(2) {
        let clipped = if finite(&w[0]) && finite(&w[1]) {
            clip_segment(w[0], w[1], bounds)
        } else {
            None
        };
        match clipped {
            Some((a, b)) => {
                if run.last() != Some(&a) {
                    flush(&mut runs, &mut run);
                    run.push(a);
                }
                run.push(b);
                if b != w[1] {
                    flush(&mut runs, &mut run);
                }
            }
            None => flush(&mut runs, &mut run),
        }
    }
    flush(&mut runs, &mut run);
    runs
}

/// Moves a run of two or more points into `runs`; clears it either way.
fn flush(runs: &mut Vec<Vec<(f64, f64)>>, run: &mut Vec<(f64, f64)>) {
    if run.len() >= 2 {
        runs.push(std::mem::take(run));
    }
    run.clear();
}

#[cfg(test)]
mod tests {
    use super::*;

    const B: Bounds = ((0.0, 1.0), (0.0, 1.0));

    #[test]
    fn nan_breaks_the_line() {
        let pts = [
            (0.1, 0.1),
            (0.2, 0.2),
            (f64::NAN, 0.5),
            (0.5, 0.5),
            (0.6, 0.6),
            (0.7, f64::NAN),
        ];
        let runs = clip_polyline(&pts, B);
        assert_eq!(
            runs,
            vec![vec![(0.1, 0.1), (0.2, 0.2)], vec![(0.5, 0.5), (0.6, 0.6)]]
        );
    }

    #[test]
    fn leaving_and_reentering_splits_at_the_border() {
        let pts = [(0.5, 0.5), (0.5, 1.5), (0.5, 0.5)];
        let runs = clip_polyline(&pts, B);
        assert_eq!(
            runs,
            vec![vec![(0.5, 0.5), (0.5, 1.0)], vec![(0.5, 1.0), (0.5, 0.5)]]
        );
        assert!(clip_polyline(&[(2.0, 2.0), (3.0, 3.0)], B).is_empty());
        assert!(clip_polyline(&[(0.5, 0.5)], B).is_empty());
        assert!(clip_polyline(&[], B).is_empty());
    }
}
