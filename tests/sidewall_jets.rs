//! The closed-form flux routes of `network::magnets` (sidewall loops through the y-z exchange,
//! horizontal loops through `mutual_jet`) against the dual-number kernel `circuit_jet`, for
//! the shipped sidewall cases and a flat case: value, gradient and Hessian in every `JetOrder`
//! and several dof subsets, each compared relative to its largest entry.

use maglev_damping::case::Case;
use maglev_damping::geometry::{Dof, Pose};
use maglev_damping::inductance::{circuit_jet, JetOrder, MutualJet};
use maglev_damping::network::from_case::network_model;
use maglev_damping::network::loops::PlaneLoop;
use maglev_damping::network::magnets::{fast_pair_jet, loop_flux_jets, pair_jet, MagnetCircuits};
use maglev_damping::network::steady::NetworkModel;
use std::path::Path;

fn case(name: &str) -> Case {
    Case::from_path(
        &Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("cases")
            .join(name),
    )
    .unwrap()
}

fn show(e: &[f64; 3]) -> String {
    format!("{:.2e} / {:.2e} / {:.2e}", e[0], e[1], e[2])
}

const ORDERS: [JetOrder; 3] = [JetOrder::Value, JetOrder::Gradient, JetOrder::Hessian];

/// Dof subsets: all, translations, heave, the commutator pair with and without roll, repeats.
fn subsets() -> Vec<Vec<Dof>> {
    use Dof::*;
    vec![
        Dof::ALL.to_vec(),
        vec![],
        vec![Z],
        vec![X, Y, Z],
        vec![X, Z, Pitch],
        vec![Pitch, Yaw],
        vec![Yaw, Z, Pitch, Yaw],
        vec![Y, Roll, Yaw],
        vec![Roll, Pitch],
        vec![X, Y, Z, Roll, Pitch, Yaw, Roll],
    ]
}

/// Largest magnitudes of value, gradient and Hessian entries; a gradient or Hessian that
/// vanishes by symmetry (a centred flat pair in y, roll, yaw) is measured against
/// `|M| / (1 m)` or `|M| / (1 m)²` instead (the loops are 0.3-1.5 m).
fn scales(jet: &MutualJet) -> [f64; 3] {
    let max = |v: &mut dyn Iterator<Item = f64>| v.fold(0.0_f64, |m, x| m.max(x.abs()));
    let m = jet.value.abs();
    [
        m,
        max(&mut jet.grad.iter().copied()).max(m),
        max(&mut jet.hess.iter().flatten().copied()).max(m),
    ]
}

/// Largest differences of value, gradient and Hessian entries.
fn differences(a: &MutualJet, b: &MutualJet) -> [f64; 3] {
    let max = |v: &mut dyn Iterator<Item = f64>| v.fold(0.0_f64, f64::max);
    [
        (a.value - b.value).abs(),
        max(&mut a.grad.iter().zip(&b.grad).map(|(x, y)| (x - y).abs())),
        max(&mut a
            .hess
            .iter()
            .flatten()
            .zip(b.hess.iter().flatten())
            .map(|(x, y)| (x - y).abs())),
    ]
}

/// Differences relative to `scale` (absolute where the scale is 0).
fn relative(d: [f64; 3], scale: [f64; 3]) -> [f64; 3] {
    [0, 1, 2].map(|i| {
        if scale[i] > 0.0 {
            d[i] / scale[i]
        } else {
            d[i]
        }
    })
}

/// Errors of value, gradient and Hessian, each relative to the largest entry of the
/// reference.
fn errors(fast: &MutualJet, slow: &MutualJet) -> [f64; 3] {
    relative(differences(fast, slow), scales(slow))
}

/// Entries outside the request (unlisted dofs, orders above `order`) are exactly 0.
fn assert_unrequested_zero(jet: &MutualJet, dofs: &[Dof], order: JetOrder) {
    let listed = |i: usize| dofs.iter().any(|d| d.index() == i);
    for i in 0..6 {
        if !listed(i) || order == JetOrder::Value {
            assert_eq!(jet.grad[i], 0.0, "grad {i} of {dofs:?} {order:?}");
        }
        for j in 0..6 {
            if !listed(i) || !listed(j) || order != JetOrder::Hessian {
                assert_eq!(jet.hess[i][j], 0.0, "hess {i} {j} of {dofs:?} {order:?}");
            }
        }
    }
}

/// Worst errors of [`fast_pair_jet`] against `circuit_jet` over the model's magnets, the loops
/// of units `units`, `poses`, every order and dof subset: `(pair, loop)`, relative to the
/// largest entry of the pair's own jet and to the largest over the magnets with that loop
/// (the scale at which the pair enters the loop's flux).
fn worst_over(model: &NetworkModel, units: &[i64], poses: &[Pose]) -> ([f64; 3], [f64; 3]) {
    let (mut pair, mut in_loop) = ([0.0_f64; 3], [0.0_f64; 3]);
    for pose in poses {
        for j in units {
            for k in 0..model.unit.spec.loops.len() {
                let target = model.unit.loop_at(*j, k);
                for order in ORDERS {
                    for dofs in subsets() {
                        let mut scale = [0.0_f64; 3];
                        let mut diff = [0.0_f64; 3];
                        for m in &model.magnets {
                            let fast = fast_pair_jet(&m.shape, &target, pose, &dofs, order)
                                .expect("a closed-form route applies");
                            assert_unrequested_zero(&fast, &dofs, order);
                            let slow = reference(&m.shape, &target, pose, &dofs, order);
                            let (d, s) = (differences(&fast, &slow), scales(&slow));
                            let e = relative(d, s);
                            for i in 0..3 {
                                pair[i] = pair[i].max(e[i]);
                                scale[i] = scale[i].max(s[i]);
                                diff[i] = diff[i].max(d[i]);
                            }
                        }
                        let e = relative(diff, scale);
                        for i in 0..3 {
                            in_loop[i] = in_loop[i].max(e[i]);
                        }
                    }
                }
            }
        }
    }
    (pair, in_loop)
}

fn reference(m: &PlaneLoop, t: &PlaneLoop, pose: &Pose, dofs: &[Dof], o: JetOrder) -> MutualJet {
    circuit_jet(&m.segments(), &t.segments(), pose, dofs, o)
}

fn unrotated(x: f64, y: f64, z: f64) -> Pose {
    Pose {
        q: [x, y, z, 0.0, 0.0, 0.0],
    }
}

/// Sidewall magnets and loops: the exchanged closed forms equal the dual-number kernel at
/// offsets in x, y and z (around the equilibrium height 0.2736 m and at the null line).
#[test]
fn sidewall_pairs_match_the_dual_number_kernel() {
    let poses = [
        unrotated(0.0, 0.0, 0.273564),
        unrotated(0.31, 0.012, 0.25),
        unrotated(-0.77, -0.021, 0.3),
        unrotated(1.9, 0.004, 0.19),
    ];
    for name in ["scmaglev-like.toml", "figure-eight-sidewall.toml"] {
        let model = network_model(&case(name)).unwrap().unwrap();
        let (pair, in_loop) = worst_over(&model, &[0, 3], &poses);
        eprintln!(
            "{name}: value/grad/hess worst relative to the pair's own largest entry {}, to \
             the loop's largest pair {}",
            show(&pair),
            show(&in_loop)
        );
        for (e, what) in in_loop.iter().zip(["value", "gradient", "Hessian"]) {
            assert!(*e < 1e-12, "{name} {what}: {e:.3e}");
        }
        for (e, what) in pair.iter().zip(["value", "gradient", "Hessian"]) {
            assert!(*e < 2e-9, "{name} {what}: {e:.3e}");
        }
    }
}

/// At a rotated reference attitude the sidewall route declines and the flux jets are the
/// dual-number kernel's, exactly.
#[test]
fn rotated_sidewall_pairs_fall_back() {
    let model = network_model(&case("scmaglev-like.toml")).unwrap().unwrap();
    let pose = Pose {
        q: [0.2, 0.01, 0.27, 0.003, -0.002, 0.004],
    };
    let target = model.unit.loop_at(0, 0);
    let m = &model.magnets[0].shape;
    assert!(fast_pair_jet(m, &target, &pose, &Dof::ALL, JetOrder::Hessian).is_none());
    let jet = pair_jet(m, &target, &pose, &Dof::ALL, JetOrder::Hessian);
    assert_eq!(
        jet,
        reference(m, &target, &pose, &Dof::ALL, JetOrder::Hessian)
    );
}

/// Horizontal magnets over a horizontal coil (the flat case as a one-loop unit): `mutual_jet`
/// equals the dual-number kernel, also at a rotated attitude.
#[test]
fn horizontal_pairs_match_the_dual_number_kernel() {
    let model = NetworkModel::flat(&case("argonne-two-scm.toml")).unwrap();
    let poses = [
        unrotated(0.0, 0.0, 0.12),
        unrotated(0.23, 0.015, 0.1),
        Pose {
            q: [-0.4, 0.01, 0.11, 0.004, -0.003, 0.002],
        },
    ];
    let (pair, in_loop) = worst_over(&model, &[0, 1], &poses);
    eprintln!(
        "argonne-two-scm: worst relative to the pair {}, to the loop {}",
        show(&pair),
        show(&in_loop)
    );
    for (e, what) in in_loop.iter().zip(["value", "gradient", "Hessian"]) {
        assert!(*e < 1e-12, "{what}: {e:.3e}");
    }
}

/// `loop_flux_jets` sums the MMF-weighted pair jets: against the same sum of `circuit_jet`,
/// at a mirror-symmetric pose (the right loops by the mirror map), a pitched one (mirror map
/// over the `circuit_jet` fallback) and off-centre ones (no mirror), for both shipped cases.
#[test]
fn loop_flux_jets_equal_the_dual_number_sum() {
    let z = 0.273564;
    let poses = [
        unrotated(0.13, 0.0, z),
        Pose {
            q: [0.13, 0.0, z, 0.0, 0.003, 0.0],
        },
        unrotated(0.13, 0.017, z),
        Pose {
            q: [-0.2, 0.0, z, 0.002, 0.0, 0.0],
        },
    ];
    let dofs = [Dof::X, Dof::Y, Dof::Z, Dof::Roll, Dof::Pitch, Dof::Yaw];
    for name in ["scmaglev-like.toml", "figure-eight-sidewall.toml"] {
        let model = network_model(&case(name)).unwrap().unwrap();
        let circuits = MagnetCircuits::new(&model.magnets);
        for pose in &poses {
            let jets = loop_flux_jets(&model.unit, &circuits, 1, pose, &dofs, JetOrder::Hessian);
            for (k, jet) in jets.iter().enumerate() {
                let target = model.unit.loop_at(1, k);
                let mut sum = MutualJet {
                    value: 0.0,
                    grad: [0.0; 6],
                    hess: [[0.0; 6]; 6],
                };
                for m in &model.magnets {
                    let r = reference(&m.shape, &target, pose, &dofs, JetOrder::Hessian);
                    sum.value += m.mmf * r.value;
                    for a in 0..6 {
                        sum.grad[a] += m.mmf * r.grad[a];
                        for b in 0..6 {
                            sum.hess[a][b] += m.mmf * r.hess[a][b];
                        }
                    }
                }
                let e = errors(jet, &sum);
                eprintln!("{name} {:?} loop {k}: {}", pose.q, show(&e));
                assert!(e.iter().all(|v| *v < 1e-11), "loop {k}: {}", show(&e));
            }
        }
    }
}

/// Far pairs (the opposite wall, 3-4 m away along x): relative to their own size, the
/// per-pair values differ by up to ~1e-9 because `circuit_jet` sums Grover's closed form for
/// translation-only requests (cancellation of O(r) terms to an O(r⁻³) result); its quadrature
/// (forced by a rotation dof) agrees with the fast route to 1e-11 there.
#[test]
fn far_pair_values_follow_the_quadrature() {
    let model = network_model(&case("scmaglev-like.toml")).unwrap().unwrap();
    let pose = unrotated(-0.77, -0.021, 0.3);
    let target = model.unit.loop_at(3, 2);
    for m in &model.magnets {
        let fast = fast_pair_jet(&m.shape, &target, &pose, &[], JetOrder::Value).unwrap();
        let quadrature = reference(&m.shape, &target, &pose, &[Dof::Roll], JetOrder::Gradient);
        let e = (fast.value - quadrature.value).abs() / quadrature.value.abs();
        assert!(e < 1e-10, "{:?}: {e:.2e}", m.shape.center);
    }
}
