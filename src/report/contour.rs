//! Contour lines of gridded data by marching squares.
//!
//! For samples z\[iy\]\[ix\] at grid nodes (x\[ix\], y\[iy\]) and a level c, every cell whose
//! four corners are finite is classified by which corners have z >= c. On each cell edge whose
//! end values straddle c, the crossing point is placed by linear interpolation,
//! x = x_a + (c - z_a) / (z_b - z_a) (x_b - x_a), and the crossings are joined inside the cell.
//! A saddle cell (diagonal corners alike, four crossings) is resolved by the mean of its corners,
//! which stands for the value at the cell centre. Cells with a NaN corner are skipped, so lines
//! end at missing data. Segments sharing an edge crossing are chained into polylines; a closed
//! contour comes back as a polyline whose last point equals its first.

use std::collections::HashMap;

/// A grid edge: `(vertical, ix, iy)`; a horizontal edge runs from node (ix, iy) to (ix+1, iy),
/// a vertical one from (ix, iy) to (ix, iy+1).
type Edge = (bool, usize, usize);

/// Polylines of z = `level` over the grid `x` × `y`, with `z[iy][ix]` the value at
/// (`x[ix]`, `y[iy]`). Each polyline has at least two points.
///
/// # Panics
/// If `z` does not have `y.len()` rows of `x.len()` values (a caller's bug).
#[track_caller]
pub fn marching_squares(x: &[f64], y: &[f64], z: &[Vec<f64>], level: f64) -> Vec<Vec<(f64, f64)>> {
    assert_eq!(z.len(), y.len(), "z must have one row per y value");
    assert!(
        z.iter().all(|r| r.len() == x.len()),
        "each z row must have one value per x value"
    );
    let mut points: HashMap<Edge, (f64, f64)> = HashMap::new();
    let mut segments: Vec<(Edge, Edge)> = Vec::new();
    let mut crossing = |e: Edge| -> Edge {
        points
            .entry(e)
            .or_insert_with(|| edge_point(x, y, z, level, e));
        e
    };
    for iy in 0..y.len().saturating_sub(1) {
        for ix in 0..x.len().saturating_sub(1) {
            let c = [z[iy][ix], z[iy][ix + 1], z[iy + 1][ix + 1], z[iy + 1][ix]];
            if c.iter().any(|v| !v.is_finite()) {
                continue;
            }
            for (a, b) in cell_segments(c, level, ix, iy) {
                segments.push((crossing(a), crossing(b)));
            }
        }
    }
    chain(&segments)
        .into_iter()
        .map(|edges| edges.iter().map(|e| points[e]).collect())
        .collect()
}

/// The crossing point of `level` on edge `e` (whose end values straddle it).
fn edge_point(x: &[f64], y: &[f64], z: &[Vec<f64>], level: f64, e: Edge) -> (f64, f64) {
    let (vertical, ix, iy) = e;
    let (jx, jy) = if vertical { (ix, iy + 1) } else { (ix + 1, iy) };
    let (za, zb) = (z[iy][ix], z[jy][jx]);
    let t = if zb != za {
        ((level - za) / (zb - za)).clamp(0.0, 1.0)
    } else {
        0.5
    };
    (x[ix] + t * (x[jx] - x[ix]), y[iy] + t * (y[jy] - y[iy]))
}

/// The segments (pairs of crossed edges) inside cell (ix, iy) with corner values `c` in the
/// order (ix, iy), (ix+1, iy), (ix+1, iy+1), (ix, iy+1).
fn cell_segments(c: [f64; 4], level: f64, ix: usize, iy: usize) -> Vec<(Edge, Edge)> {
    let above = c.map(|v| v >= level);
    // Edges in order bottom, right, top, left; edge k joins corners k and k+1 (mod 4).
    let edges: [Edge; 4] = [
        (false, ix, iy),
        (true, ix + 1, iy),
        (false, ix, iy + 1),
        (true, ix, iy),
    ];
    let crossed: Vec<usize> = (0..4).filter(|&k| above[k] != above[(k + 1) % 4]).collect();
    match crossed.len() {
        2 => vec![(edges[crossed[0]], edges[crossed[1]])],
        4 => {
            // Corner k touches edges k-1 and k. Cut off the two corners unlike the centre.
            let centre_above = c.iter().sum::<f64>() / 4.0 >= level;
            let lone = if centre_above == above[0] {
                [1, 3]
            } else {
                [0, 2]
            };
            lone.iter()
                .map(|&k| (edges[(k + 3) % 4], edges[k]))
                .collect()
        }
        _ => Vec::new(),
    }
}

/// Chains segments that share an edge crossing into sequences of edges.
fn chain(segments: &[(Edge, Edge)]) -> Vec<Vec<Edge>> {
    let mut at: HashMap<Edge, Vec<usize>> = HashMap::new();
    for (i, &(a, b)) in segments.iter().enumerate() {
        at.entry(a).or_default().push(i);
        at.entry(b).or_default().push(i);
    }
    let mut used = vec![false; segments.len()];
    let mut lines = Vec::new();
    for start in 0..segments.len() {
        if used[start] {
            continue;
        }
        used[start] = true;
        let (a, b) = segments[start];
        let mut forward = vec![a, b];
        extend(&mut forward, segments, &at, &mut used);
        let mut backward = vec![a];
        extend(&mut backward, segments, &at, &mut used);
        backward.reverse();
        backward.pop();
        backward.extend(forward);
        lines.push(backward);
    }
    lines
}

/// Appends to `line` the unused segments that continue from its last edge.
fn extend(
    line: &mut Vec<Edge>,
    segments: &[(Edge, Edge)],
    at: &HashMap<Edge, Vec<usize>>,
    used: &mut [bool],
) {
    while let Some(&end) = line.last() {
        let Some(&next) = at[&end].iter().find(|&&i| !used[i]) else {
            break;
        };
        used[next] = true;
        let (a, b) = segments[next];
        line.push(if a == end { b } else { a });
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn grid(n: usize, lo: f64, hi: f64) -> Vec<f64> {
        (0..n)
            .map(|i| lo + (hi - lo) * i as f64 / (n - 1) as f64)
            .collect()
    }

    fn sample(x: &[f64], y: &[f64], f: impl Fn(f64, f64) -> f64) -> Vec<Vec<f64>> {
        y.iter()
            .map(|&yy| x.iter().map(|&xx| f(xx, yy)).collect())
            .collect()
    }

    #[test]
    fn unit_circle_to_grid_accuracy() {
        let (x, y) = (grid(81, -2.0, 2.0), grid(61, -1.5, 1.5));
        let h = 0.05;
        let z = sample(&x, &y, |a, b| a * a + b * b - 1.0);
        let lines = marching_squares(&x, &y, &z, 0.0);
        assert_eq!(lines.len(), 1, "one closed curve");
        let line = &lines[0];
        assert_eq!(line.first(), line.last(), "closed");
        // Linear interpolation of a quadratic along an edge of length h errs by at most h^2/4.
        let tol = h * h / 4.0;
        for &(a, b) in line {
            assert!((a.hypot(b) - 1.0).abs() < tol, "({a}, {b})");
        }
        let length: f64 = line
            .windows(2)
            .map(|w| (w[1].0 - w[0].0).hypot(w[1].1 - w[0].1))
            .sum();
        // The inscribed polygon falls short of 2*pi by O(h^2).
        assert!(
            (length - 2.0 * std::f64::consts::PI).abs() < 0.01,
            "length {length}"
        );
    }

    #[test]
    fn nan_cells_are_skipped_and_break_the_line() {
        let (x, y) = (grid(41, -2.0, 2.0), grid(41, -2.0, 2.0));
        let mut z = sample(&x, &y, |a, _| a); // contour at x = 0.25: a vertical line
        z[20][22] = f64::NAN; // the node at (0.2, 0), beside the line
        let lines = marching_squares(&x, &y, &z, 0.25);
        assert_eq!(lines.len(), 2, "line broken at the missing node");
        for &(a, b) in lines.iter().flatten() {
            assert!((a - 0.25).abs() < 1e-12);
            assert!(
                (b - y[20]).abs() >= 0.1 - 1e-12,
                "point inside a NaN cell: {b}"
            );
        }
    }

    #[test]
    fn saddle_and_degenerate_grids() {
        // Saddle: high at (0, 0) and (1, 1), centre mean 0.5 counts as high, so the lines cut
        // off the low corners (1, 0) and (0, 1).
        let lines = marching_squares(
            &[0.0, 1.0],
            &[0.0, 1.0],
            &[vec![1.0, 0.0], vec![0.0, 1.0]],
            0.5,
        );
        assert_eq!(lines.len(), 2);
        let mut lines: Vec<_> = lines
            .into_iter()
            .map(|mut l| {
                l.sort_by(|a, b| a.partial_cmp(b).unwrap());
                l
            })
            .collect();
        lines.sort_by(|a, b| a.partial_cmp(b).unwrap());
        assert_eq!(
            lines,
            vec![vec![(0.0, 0.5), (0.5, 1.0)], vec![(0.5, 0.0), (1.0, 0.5)]]
        );
        let (x, y) = (grid(3, -1.0, 1.0), grid(3, -1.0, 1.0));
        assert!(marching_squares(&[], &[], &[], 0.0).is_empty());
        assert!(marching_squares(&[1.0], &[1.0], &[vec![0.0]], 0.0).is_empty());
        let flat = sample(&x, &y, |_, _| 1.0);
        assert!(marching_squares(&x, &y, &flat, 0.0).is_empty());
    }
}
