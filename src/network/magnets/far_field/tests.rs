//! Tests of the far-field panels (module [`super`]).

use super::*;
use crate::case::Case;
use crate::network::from_case::network_model;
use crate::network::magnets::{loop_flux_jets, loop_flux_profile, MagnetCircuits};
use crate::network::steady::NetworkModel;

/// Largest difference of two tables' entries, each relative to that entry's largest
/// magnitude over the reference table `exact` (an entry 0 there is 0 in `a`).
fn worst_relative(a: &[MutualJet], exact: &[MutualJet]) -> f64 {
    let mut scale = [0.0_f64; LIVE_MAX];
    for j in exact {
        for (e, s) in scale.iter_mut().enumerate() {
            *s = s.max(entry(j, e).abs());
        }
    }
    let mut worst = 0.0_f64;
    for (ja, jx) in a.iter().zip(exact) {
        for (e, s) in scale.iter().enumerate() {
            let d = (entry(ja, e) - entry(jx, e)).abs();
            if *s > 0.0 {
                worst = worst.max(d / s);
            } else {
                assert_eq!(d, 0.0, "entry {e} is zero in the reference only");
            }
        }
    }
    worst
}

/// The panels interpolate functions with the pair jets' branch points (module docs) to
/// 2e-15 of their largest magnitude: `ln(w² + d²)`, `(w² + d²)^{−1/2}` and
/// `(w² + d²)^{−3/2}`, `w` the distance to either end of the zone `±s`, summed over both
/// ends, evaluated without cancellation (so what is measured is the truncation and the
/// barycentric formula's round-off, not the jets'), on the shipped grids' steps, for the
/// nearest (`d = 0.15 m`, the sidewall gap) and a cross-track (`d = 2.85 m`) distance.
#[test]
fn panels_interpolate_functions_with_the_jets_branch_points() {
    let live = [0, 1, 2];
    for d in [0.15, 2.85] {
        let zone = |step: f64| Zone {
            centre: 0.3,
            reach: 0.71,
            distance: d,
            min_width: MIN_PANEL_POINTS as f64 * step,
        };
        let f = |x: f64| {
            let mut jet = crate::network::magnets::jets::ZERO_JET;
            for end in [0.3 - 0.71, 0.3 + 0.71] {
                let q = (x - end).powi(2) + d * d;
                jet.value += q.ln();
                jet.grad[0] += 1.0 / q.sqrt();
                jet.grad[1] += 1.0 / (q * q.sqrt());
            }
            jet
        };
        for step in [0.45 / 16.0, 0.45 / 64.0, 0.6 / 128.0] {
            let grid = OffsetGrid::centred(step, (15.0 / step) as usize);
            let zone = zone(step);
            let table = table_by_panels(Some(&zone), &grid, grid.count, (&live, false), f);
            let exact: Vec<MutualJet> = (0..grid.count).map(|i| f(grid.at(i))).collect();
            let worst = worst_relative(&table, &exact);
            assert!(worst < 2e-15, "d = {d}, step {step}: {worst:e}");
            let taken = (0..grid.count).filter(|&i| zone.panel_at(grid.at(i)).is_some());
            assert!(taken.count() > grid.count / 2, "most points from panels");
        }
    }
}

fn shipped(name: &str) -> NetworkModel {
    let path = format!("{}/cases/{name}.toml", env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(path).expect("shipped case");
    network_model(&Case::from_toml_str(&text, name).expect("valid"))
        .expect("network")
        .expect("unit")
}

/// The loops' flux jets (every magnet, the pair tables by panels) equal the direct
/// evaluation offset by offset to 1e-12 of each entry's largest magnitude (the tolerance
/// of the shifted tables' test in `shifts`), to 15 m either side. What differs is the
/// jets' round-off, which grows with the offset (the closed forms' terms grow as
/// `ξ ln ξ` while the flux falls as `ξ⁻³`): measured 5.5e-13, where the shifted tables
/// without panels differ from the direct jets by 2.9e-13; the interpolation's own
/// truncation is below 2e-15 (the test above). On the shipped
/// sidewall cases and the flat report case as a one-loop unit, on and off the null line,
/// laterally offset (no mirror map), on the case's grid and four times coarser, in every
/// order.
#[test]
fn loop_fluxes_by_panels_equal_the_direct_jets() {
    let flat = NetworkModel::flat(&Case::default_case()).expect("flat unit");
    let models = [
        ("scmaglev-like", shipped("scmaglev-like"), [0.27, 0.25]),
        (
            "figure-eight-sidewall",
            shipped("figure-eight-sidewall"),
            [0.27, 0.2],
        ),
        ("flat", flat, [0.1, 0.2]),
    ];
    let dofs = [Dof::X, Dof::Y, Dof::Z];
    for (name, net, heights) in &models {
        let circuits = MagnetCircuits::new(&net.magnets);
        for samples in [16, 64] {
            let step = net.pitch() / samples as f64;
            let m_edge = (15.0 / step) as usize;
            for (y, z) in [(0.0, heights[0]), (0.004, heights[1])] {
                let pose = Pose {
                    q: [0.0, y, z, 0.0, 0.0, 0.0],
                };
                for order in [JetOrder::Value, JetOrder::Gradient, JetOrder::Hessian] {
                    let (u, m) = (&net.unit, &net.magnets);
                    let case_step = Some(net.pitch() / net.samples_per_period as f64);
                    let request = (&dofs[..], order);
                    let by_panels =
                        loop_flux_profile(u, m, &pose, (step, m_edge), request, case_step);
                    let n_loops = u.spec.loops.len();
                    let grid = OffsetGrid::centred(step, m_edge);
                    let direct = indexed(grid.count, true, |i| {
                        let mut at = pose;
                        at.q[0] = grid.at(i);
                        loop_flux_jets(u, &circuits, 0, &at, &dofs, order)
                    });
                    for k in 0..n_loops {
                        let a: Vec<MutualJet> = by_panels.iter().map(|j| j[k]).collect();
                        let b: Vec<MutualJet> = direct.iter().map(|j| j[k]).collect();
                        let d = worst_relative(&a, &b);
                        assert!(
                            d < 1e-12,
                            "{name}, S = {samples}, {y}, {z}, {order:?}, loop {k}: {d:e}"
                        );
                    }
                }
            }
        }
    }
}

/// The panels are fixed by the pair and the panel step alone: a point's jets on the
/// case's grid, on a grid four times coarser and on one twice finer are the same bits
/// (the held profile is served decimated to the Hill route's grid on that).
#[test]
fn a_points_jets_do_not_depend_on_the_grid() {
    let net = shipped("scmaglev-like");
    let pose = Pose {
        q: [0.0, 0.0, 0.27, 0.0, 0.0, 0.0],
    };
    let case_step = net.pitch() / net.samples_per_period as f64;
    let dofs = [Dof::X, Dof::Y, Dof::Z];
    let request = (&dofs[..], JetOrder::Hessian);
    let (u, m) = (&net.unit, &net.magnets);
    let on = |d: f64| {
        let step = case_step * d;
        let m_edge = (14.0 / step) as usize;
        loop_flux_profile(u, m, &pose, (step, m_edge), request, Some(case_step))
    };
    let (fine, case, coarse) = (on(0.5), on(1.0), on(4.0));
    let bits = |j: &MutualJet| {
        (0..LIVE_MAX)
            .map(|e| entry(j, e).to_bits())
            .collect::<Vec<_>>()
    };
    let centre = |t: &[Vec<MutualJet>]| t.len() / 2;
    for (i, jets) in coarse.iter().enumerate() {
        let m = i as i64 - centre(&coarse) as i64;
        let at_case = &case[(centre(&case) as i64 + 4 * m) as usize];
        let at_fine = &fine[(centre(&fine) as i64 + 8 * m) as usize];
        for k in 0..jets.len() {
            assert_eq!(bits(&jets[k]), bits(&at_case[k]), "offset {m}, loop {k}");
            assert_eq!(bits(&jets[k]), bits(&at_fine[k]), "offset {m}, loop {k}");
        }
    }
}
