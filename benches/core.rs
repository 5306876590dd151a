//! Criterion benches of the kernels and of one point of each user job.
//! Run: `cargo bench --bench core`; figures recorded in benches/README.md.

use criterion::{criterion_group, criterion_main, Criterion};
use maglev_damping::case::Case;
use maglev_damping::geometry::{Dof, Pose, RectLoop};
use maglev_damping::inductance::{mutual_jet, JetOrder};
use maglev_damping::model::Maglev;
use maglev_damping::stability::curve::{stability_point, Method};
use maglev_damping::stability::floquet::floquet_modes;
use maglev_damping::stability::linear::LinearModel;
use maglev_damping::steady::{equilibrium_gap, steady_spectral, steady_window};
use nalgebra::Point3;
use std::hint::black_box;

fn inductance(c: &mut Criterion) {
    let magnet = RectLoop::new(Point3::origin(), 1.5, 0.5);
    let coil = RectLoop::new(Point3::new(0.3, 0.0, 0.0), 0.5, 0.5);
    let pose = Pose::at(0.1, 0.15);
    c.bench_function("mutual_jet fast path, Hessian in (x, z)", |b| {
        b.iter(|| {
            mutual_jet(
                black_box(&magnet),
                &coil,
                &pose,
                &[Dof::X, Dof::Z],
                JetOrder::Hessian,
            )
        })
    });
    // The reference attitude (unrotated), all six dofs: closed-form rotational jets, and the
    // same loop pair 2 m aside (another row: most side pairs by the far-pair rule).
    c.bench_function("mutual_jet attitude path, Hessian in all 6", |b| {
        b.iter(|| {
            mutual_jet(
                black_box(&magnet),
                &coil,
                &pose,
                &Dof::ALL,
                JetOrder::Hessian,
            )
        })
    });
    let aside = RectLoop::new(Point3::new(0.3, -2.0, 0.0), 0.5, 0.5);
    c.bench_function(
        "mutual_jet attitude path, other row, Hessian in all 6",
        |b| {
            b.iter(|| {
                mutual_jet(
                    black_box(&magnet),
                    &aside,
                    &pose,
                    &Dof::ALL,
                    JetOrder::Hessian,
                )
            })
        },
    );
    let rotated = Pose {
        q: [0.1, 0.02, 0.15, 0.01, -0.02, 0.03],
    };
    c.bench_function("mutual_jet general path, Hessian in all 6", |b| {
        b.iter(|| {
            mutual_jet(
                black_box(&magnet),
                &coil,
                &rotated,
                &Dof::ALL,
                JetOrder::Hessian,
            )
        })
    });
}

fn steady(c: &mut Criterion) {
    let model = Maglev::from_case(&Case::default_case());
    c.bench_function("steady state, spectral route, 25 m/s", |b| {
        b.iter(|| steady_spectral(&model, black_box(25.0), 0.2))
    });
    c.bench_function("steady state, window route, 25 m/s", |b| {
        b.iter(|| steady_window(&model, black_box(25.0), 0.2))
    });
    c.bench_function("equilibrium gap, 25 m/s", |b| {
        b.iter(|| equilibrium_gap(&model, black_box(25.0), 0.05, 0.5))
    });
}

fn stability(c: &mut Criterion) {
    faer::set_global_parallelism(faer::Par::Seq);
    let model = Maglev::from_case(&Case::default_case());
    let mut group = c.benchmark_group("stability");
    group.sample_size(10);
    let gap = equilibrium_gap(&model, 25.0, 0.05, 0.5).gap().unwrap();
    let lin = LinearModel::new(&model, 25.0, gap);
    group.bench_function("Floquet monodromy + modes, 25 m/s", |b| {
        b.iter(|| floquet_modes(&lin, 10.4, 1e-11))
    });
    group.bench_function("one speed point (equilibrium + Floquet), 25 m/s", |b| {
        b.iter(|| stability_point(&model, black_box(25.0), (0.05, 0.5), Method::Floquet))
    });
    // The two-row vehicle, five free dofs (y, z, roll, pitch, yaw), one Floquet point at
    // 30 m/s: equilibrium, linearisation (two rows of six-dof Hessian jet tables), monodromy
    // and modes; and the linearisation alone.
    let text = std::fs::read_to_string("cases/two-row-vehicle.toml").expect("case file");
    let case = Case::from_toml_str(&text, "two-row-vehicle").expect("case");
    let range = (case.operating.gap_min_m, case.operating.gap_max_m);
    let two_row = Maglev::from_case(&case);
    group.bench_function("two-row vehicle, 5 dofs, one Floquet point, 30 m/s", |b| {
        b.iter(|| stability_point(&two_row, black_box(30.0), range, Method::Floquet))
    });
    let gap = equilibrium_gap(&two_row, 30.0, range.0, range.1)
        .gap()
        .unwrap();
    group.bench_function("two-row vehicle, 5 dofs, linearisation, 30 m/s", |b| {
        b.iter(|| LinearModel::new(&two_row, black_box(30.0), gap))
    });
    let lin = LinearModel::new(&two_row, 30.0, gap);
    group.bench_function(
        "two-row vehicle, 5 dofs, Floquet monodromy + modes, 30 m/s",
        |b| b.iter(|| floquet_modes(&lin, 10.4, 1e-11)),
    );
    group.finish();
}

fn timedomain(c: &mut Criterion) {
    use maglev_damping::timedomain::{simulate, SimSpec};
    let model = Maglev::from_case(&Case::default_case());
    let mut group = c.benchmark_group("timedomain");
    group.sample_size(10);
    // The report's runs: 58 m at 10 m/s from 0.16 m (5.8 s simulated), 120 m at 25 m/s from
    // 0.20 m (4.8 s simulated). Simulated seconds per wall second = simulated / measured.
    for (v, z0, distance) in [(10.0, 0.16, 58.0), (25.0, 0.20, 120.0)] {
        let spec = SimSpec::new(&model, v, z0, distance / v);
        group.bench_function(format!("simulate {distance} m at {v} m/s"), |b| {
            b.iter(|| simulate(&model, black_box(&spec), &mut |_, _| {}))
        });
    }
    group.finish();
}

criterion_group!(benches, inductance, steady, stability, timedomain);
criterion_main!(benches);
