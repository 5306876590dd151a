//! Tests of the height table against the direct profiles and points.

use super::*;
use crate::case::Case;
use crate::network::from_case::network_model;

fn shipped(name: &str) -> (NetworkModel, (f64, f64)) {
    let path = format!("{}/cases/{name}.toml", env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(path).expect("shipped case");
    let case = Case::from_toml_str(&text, name).expect("valid case");
    let range = (case.operating.gap_min_m, case.operating.gap_max_m);
    (network_model(&case).expect("network").expect("unit"), range)
}

fn pose(y: f64, z: f64) -> Pose {
    Pose {
        q: [0.0, y, z, 0.0, 0.0, 0.0],
    }
}

/// The largest difference of the profiles' kept entries (value, gradient, Hessian), each
/// relative to that entry's largest magnitude over every direct profile of the test.
fn worst(pairs: &[(MeshProfile, MeshProfile)]) -> f64 {
    let mut scale = [0.0_f64; ENTRIES];
    for jet in pairs.iter().flat_map(|(d, _)| d.jets.iter().flatten()) {
        for (s, e) in scale.iter_mut().zip(entries(jet)) {
            *s = s.max(e.abs());
        }
    }
    let mut worst = 0.0_f64;
    for (d, t) in pairs {
        assert_eq!(d.m_edge, t.m_edge);
        for (a, b) in d.jets.iter().flatten().zip(t.jets.iter().flatten()) {
            for ((x, y), s) in entries(a).iter().zip(entries(b)).zip(scale) {
                if s > 0.0 {
                    worst = worst.max((x - y).abs() / s);
                }
            }
        }
    }
    worst
}

/// On the shipped sidewall cases over their height range (one panel each), the tabulated
/// profiles equal the direct ones to 1e-12 of each entry's scale (the values' round-off,
/// ~4e-14 of the loop fluxes, is the floor; measured 2.0e-13 on both cases) at the range's ends and between the nodes, on the
/// case's grid and the coarser ones of the equilibrium (4x) and the Hill route (2x), with
/// Hessians and with gradients only; the walk gives the direct influence edge.
#[test]
fn tabulated_profiles_equal_the_direct_ones() {
    for name in ["scmaglev-like", "figure-eight-cross-connected"] {
        let (net, range) = shipped(name);
        let tab = net.clone().with_height_table(range);
        let table = tab.height_table.as_ref().expect("a table");
        assert_eq!(table.panels.len(), 1, "{name}");
        let step = net.pitch() / net.samples_per_period as f64;
        let mut pairs = Vec::new();
        let heights = [range.0, 0.1937, 0.2371, 0.2736, range.1];
        for z in heights {
            let p = pose(0.0, z);
            let x_edge = net.influence_half_length(&p);
            assert_eq!(tab.influence_half_length(&p), x_edge, "{name} at {z}");
            for (d, dofs, order) in [
                (1.0, &[Dof::X, Dof::Y, Dof::Z][..], JetOrder::Hessian),
                (2.0, &[Dof::X, Dof::Z][..], JetOrder::Hessian),
                (4.0, &[Dof::X, Dof::Y, Dof::Z][..], JetOrder::Gradient),
            ] {
                let direct = MeshProfile::new(&net, &p, d * step, x_edge, dofs, order);
                let tabled = table
                    .profile(&p, d * step, x_edge, dofs, order)
                    .expect("served");
                pairs.push((direct, tabled));
            }
        }
        let w = worst(&pairs);
        assert!(w < 1e-12, "{name}: {w:e}");
    }
}

/// The table refuses what it does not hold (a rotated pose, another y, a height out of
/// range, a rotational dof, a grid that is not a multiple of its own, an edge beyond its
/// half-width) and a model with another unit or magnets does not use it.
#[test]
fn table_refuses_what_it_does_not_hold() {
    let (net, range) = shipped("scmaglev-like");
    let tab = net.clone().with_height_table(range);
    let table = tab.height_table.as_ref().expect("a table");
    let step = net.pitch() / net.samples_per_period as f64;
    let xyz = [Dof::X, Dof::Y, Dof::Z];
    let order = JetOrder::Gradient;
    let served = |p: &Pose, step: f64, x_edge: f64, dofs: &[Dof]| {
        table.profile(p, step, x_edge, dofs, order).is_some()
    };
    let p = pose(0.0, 0.25);
    assert!(served(&p, step, 5.0, &xyz));
    let mut rolled = p;
    rolled.q[3] = 1e-3;
    assert!(!served(&rolled, step, 5.0, &xyz));
    assert!(!served(&pose(0.004, 0.25), step, 5.0, &xyz));
    assert!(!served(&pose(0.0, range.1 + 1e-3), step, 5.0, &xyz));
    assert!(!served(&p, step, 5.0, &[Dof::X, Dof::Pitch]));
    assert!(!served(&p, 1.5 * step, 5.0, &xyz));
    assert!(!served(&p, step, (table.m_table + 1) as f64 * step, &xyz));
    assert!(table.fits(&tab));
    let mut moved = tab.clone();
    moved.magnets[0].mmf *= 1.0 + 1e-12;
    assert!(!table.fits(&moved));
}

/// A stability point on the tabulated model equals the direct one: the equilibrium height
/// to 1e-12 m and ζ to 1e-12 absolute (the interpolation's 1e-12 of the jets moves the
/// lift by that relative; measured 5.6e-17 m and 4.8e-18), heave on `scmaglev-like` at its
/// operating speed by the Hill route.
#[test]
fn tabulated_point_equals_the_direct_one() {
    use crate::model::Maglev;
    use crate::stability::curve::{network_stability_point_by, Method, Outcome};
    let path = format!("{}/cases/scmaglev-like.toml", env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(path).expect("shipped case");
    let mut case = Case::from_toml_str(&text, "scmaglev-like").expect("valid case");
    case.vehicle.free_dofs = vec!["z".into()];
    let model = Maglev::from_case(&case);
    let (net, range) = shipped("scmaglev-like");
    let tab = net.clone().for_sweep(range, TABLE_MIN_SPEEDS);
    assert!(tab.height_table.is_some());
    assert!(net
        .clone()
        .for_sweep(range, TABLE_MIN_SPEEDS - 1)
        .height_table
        .is_none());
    let zeta = |p: &crate::stability::curve::StabilityPoint| match &p.outcome {
        Outcome::Modes { modes } => modes[0].zeta,
        other => panic!("{other:?}"),
    };
    let a = network_stability_point_by(&model, &net, 139.0, range, Method::Hill);
    let b = network_stability_point_by(&model, &tab, 139.0, range, Method::Hill);
    let (za, zb) = (a.gap_m.expect("found"), b.gap_m.expect("found"));
    assert!((za - zb).abs() < 1e-12, "{za} {zb}");
    assert!(
        (zeta(&a) - zeta(&b)).abs() < 1e-12,
        "{} {}",
        zeta(&a),
        zeta(&b)
    );
}
