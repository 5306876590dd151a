//! Criterion benches of a stability point on a coil network (issue 18: a heave point on the
//! figure-eight guideway no more than 4x a flat-coil heave point): `scmaglev-like` at its
//! operating speed with heave alone and with its five dofs, equilibrium height included, by
//! the Floquet and the Hill route, and the flat two-SCM heave point at 25 m/s by both routes
//! for the ratio; the same points of a sweep, on the model with its height table
//! (`NetworkModel::for_sweep`, built once before), and the table's build. Run:
//! `cargo bench --bench network`; figures recorded in benches/README.md.

use criterion::{criterion_group, criterion_main, Criterion};
use maglev_damping::case::Case;
use maglev_damping::geometry::{Dof, Pose};
use maglev_damping::inductance::{JetOrder, MutualJet};
use maglev_damping::model::Maglev;
use maglev_damping::network::from_case::network_model;
use maglev_damping::network::steady::heights::TABLE_MIN_SPEEDS;
use maglev_damping::network::steady::{mesh_responses, MeshProfile, MeshRing};
use maglev_damping::stability::curve::{
    network_stability_point, network_stability_point_by, stability_point, Method,
};
use std::hint::black_box;

/// The operating speed of `scmaglev-like` (m/s).
const SPEED: f64 = 139.0;

fn network(c: &mut Criterion) {
    faer::set_global_parallelism(faer::Par::Seq);
    let text = std::fs::read_to_string("cases/scmaglev-like.toml").expect("case file");
    let mut group = c.benchmark_group("network");
    group.sample_size(10);
    for (name, dofs) in [
        ("heave", vec!["z"]),
        ("five dofs", vec!["y", "z", "roll", "pitch", "yaw"]),
    ] {
        let mut case = Case::from_toml_str(&text, "scmaglev-like").expect("case");
        case.vehicle.free_dofs = dofs.into_iter().map(String::from).collect();
        let model = Maglev::from_case(&case);
        let net = network_model(&case).expect("a network").expect("unit");
        let range = (case.operating.gap_min_m, case.operating.gap_max_m);
        group.bench_function(format!("scmaglev-like, {name}, one point, 139 m/s"), |b| {
            b.iter(|| network_stability_point(&model, &net, black_box(SPEED), range))
        });
        group.bench_function(
            format!("scmaglev-like, {name}, one Hill point, 139 m/s"),
            |b| {
                b.iter(|| {
                    network_stability_point_by(&model, &net, black_box(SPEED), range, Method::Hill)
                })
            },
        );
        let swept = net.clone().for_sweep(range, TABLE_MIN_SPEEDS);
        assert!(swept.height_table.is_some());
        for (route, method) in [("Floquet", Method::Floquet), ("Hill", Method::Hill)] {
            group.bench_function(
                format!("scmaglev-like, {name}, one {route} point of a sweep, 139 m/s"),
                |b| {
                    b.iter(|| {
                        network_stability_point_by(&model, &swept, black_box(SPEED), range, method)
                    })
                },
            );
        }
        if name == "heave" {
            group.bench_function("scmaglev-like, height table build", |b| {
                b.iter(|| black_box(net.clone()).with_height_table(range))
            });
        }
    }
    // The ring solve of one steady state with its slope (`network_steady_with_slope`): the
    // EMFs of ∂_x φ and ∂_x∂_z φ packed in one signal, FFTs and every bin's 3 x 3 system, at
    // the equilibrium height; per bin: the time over the ring's `ns` (28,800 at 64 samples a
    // period, 7,200 at 16).
    let case = Case::from_toml_str(&text, "scmaglev-like").expect("case");
    let net = network_model(&case).expect("a network").expect("unit");
    let pose = Pose {
        q: [0.0, 0.0, 0.2736, 0.0, 0.0, 0.0],
    };
    let drives: [fn(&MutualJet) -> f64; 2] = [|j| j.grad[0], |j| j.hess[0][2]];
    for s_per in [16, 64] {
        let x_edge = net.influence_half_length(&pose);
        let step = net.pitch() / s_per as f64;
        let dofs = [Dof::X, Dof::Y, Dof::Z];
        let profile = MeshProfile::new(&net, &pose, step, x_edge, &dofs, JetOrder::Hessian);
        let ring = MeshRing::new(&net, SPEED, x_edge, s_per);
        group.bench_function(
            format!(
                "scmaglev-like ring solve, two drives, {s_per} a period ({} bins), 139 m/s",
                ring.ns
            ),
            |b| b.iter(|| mesh_responses(&net, black_box(SPEED), &profile, &ring, &drives)),
        );
    }
    let flat = Maglev::from_case(&Case::default_case());
    group.bench_function("flat two-SCM heave point, Floquet, 25 m/s", |b| {
        b.iter(|| stability_point(&flat, black_box(25.0), (0.05, 0.5), Method::Floquet))
    });
    group.bench_function("flat two-SCM heave point, Hill, 25 m/s", |b| {
        b.iter(|| stability_point(&flat, black_box(25.0), (0.05, 0.5), Method::Hill))
    });
    // At the network's speed: the ring's length grows with the speed (the free decay's tail).
    for (route, method) in [("Floquet", Method::Floquet), ("Hill", Method::Hill)] {
        group.bench_function(format!("flat two-SCM heave point, {route}, 139 m/s"), |b| {
            b.iter(|| stability_point(&flat, black_box(SPEED), (0.05, 0.5), method))
        });
    }
    // The same car on flat coils: scmaglev-like's magnets (two rows of four at |y| = 1.35 m),
    // conductor, coil size and pitch, and mass, over one flat loop per pitch under each row
    // (the report's guideway), heave alone at the same speed. Only the guideway differs from
    // the network heave point above, so the ratio of the two is the network's cost.
    let flat_car = Maglev::from_case(&same_car_on_flat_coils(&text));
    for (route, method) in [("Floquet", Method::Floquet), ("Hill", Method::Hill)] {
        group.bench_function(
            format!("scmaglev-like car on flat coils, heave, {route}, 139 m/s"),
            |b| b.iter(|| stability_point(&flat_car, black_box(SPEED), (0.05, 0.5), method)),
        );
    }
    group.finish();
}

/// `scmaglev-like` with its network replaced by flat loop coils under each magnet row.
fn same_car_on_flat_coils(text: &str) -> Case {
    let mut case = Case::from_toml_str(text, "scmaglev-like").expect("case");
    let y = case
        .network
        .take()
        .expect("a network")
        .magnets_y_m
        .expect("magnets_y_m");
    case.guideway.rows_y_m = vec![-y, y];
    case.magnets.rows_y_m = vec![-y, y];
    case.vehicle.free_dofs = vec!["z".into()];
    case
}

criterion_group!(benches, network);
criterion_main!(benches);
