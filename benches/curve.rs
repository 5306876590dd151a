//! Criterion benches of the damping curve (issue 4): 100 speeds from 5 to 60 m/s for the
//! default two-SCM case, equilibrium gap search included, by the Floquet and the Hill routes
//! (points in parallel on the rayon pool), one speed point of each, and one time-domain ζ for
//! comparison, the same point with the surge free, and one point of the two-row vehicle with
//! five dofs free by each route (issue 20). Run: `cargo bench --bench curve`; figures recorded
//! in benches/README.md.

use criterion::{criterion_group, criterion_main, Criterion};
use maglev_damping::case::Case;
use maglev_damping::model::Maglev;
use maglev_damping::stability::curve::{stability_curve, stability_point, Method, HILL_HARMONICS};
use maglev_damping::stability::hill::hill_modes_adaptive;
use maglev_damping::steady::equilibrium::{equilibrium_gap, Equilibrium};
use maglev_damping::timedomain::time_domain_zeta;
use std::hint::black_box;

const RANGE: (f64, f64) = (0.05, 0.5);

fn speeds() -> Vec<f64> {
    (0..100).map(|i| 5.0 + 55.0 * i as f64 / 99.0).collect()
}

fn curve(c: &mut Criterion) {
    faer::set_global_parallelism(faer::Par::Seq);
    let model = Maglev::from_case(&Case::default_case());
    let speeds = speeds();
    let mut group = c.benchmark_group("curve");
    group.sample_size(10);
    for (name, method) in [("Floquet", Method::Floquet), ("Hill", Method::Hill)] {
        group.bench_function(format!("100-speed curve 5-60 m/s, {name}"), |b| {
            b.iter(|| stability_curve(&model, black_box(&speeds), RANGE, method))
        });
        group.bench_function(format!("one speed point, {name}, 25 m/s"), |b| {
            b.iter(|| stability_point(&model, black_box(25.0), RANGE, method))
        });
    }
    group.finish();
}

/// A heave point with the surge free (issue 16: no slower than 1.5x a held-speed point):
/// constant thrust and a 0.5 Hz speed loop, both routes, 25 m/s.
fn surge(c: &mut Criterion) {
    faer::set_global_parallelism(faer::Par::Seq);
    let mut group = c.benchmark_group("surge");
    group.sample_size(10);
    for (name, model, bw) in [
        ("constant thrust", "constant_thrust", None),
        ("0.5 Hz loop", "speed_control", Some(0.5)),
    ] {
        let mut case = Case::default_case();
        case.propulsion.model = model.into();
        case.propulsion.bandwidth_hz = bw;
        let m = Maglev::from_case(&case);
        for (route, method) in [("Floquet", Method::Floquet), ("Hill", Method::Hill)] {
            group.bench_function(format!("surge free, {name}, {route}, 25 m/s"), |b| {
                b.iter(|| stability_point(&m, black_box(25.0), RANGE, method))
            });
        }
    }
    group.finish();
}

/// The two-row vehicle, five dofs free (y, z, roll, pitch, yaw), one point at 30 m/s by each
/// route (issue 20: Floquet <= 60 ms, Hill <= 15 ms), equilibrium included, and the Hill modes
/// alone at the equilibrium gap (the spectra, roots, branches and partner searches).
fn two_row(c: &mut Criterion) {
    faer::set_global_parallelism(faer::Par::Seq);
    let text = std::fs::read_to_string("cases/two-row-vehicle.toml").expect("case file");
    let case = Case::from_toml_str(&text, "two-row-vehicle").expect("case");
    let range = (case.operating.gap_min_m, case.operating.gap_max_m);
    let model = Maglev::from_case(&case);
    let mut group = c.benchmark_group("two-row");
    group.sample_size(10);
    for (name, method) in [("Hill", Method::Hill), ("Floquet", Method::Floquet)] {
        group.bench_function(
            format!("two-row vehicle, 5 dofs, one {name} point, 30 m/s"),
            |b| b.iter(|| stability_point(&model, black_box(30.0), range, method)),
        );
    }
    let Equilibrium::Found { gap, stiffness } = equilibrium_gap(&model, 30.0, range.0, range.1)
    else {
        panic!("no equilibrium at 30 m/s")
    };
    let omega_ref = (stiffness / model.vehicle.mass).sqrt();
    group.bench_function("two-row vehicle, 5 dofs, Hill modes, 30 m/s", |b| {
        b.iter(|| hill_modes_adaptive(&model, black_box(30.0), gap, HILL_HARMONICS, omega_ref))
    });
    group.finish();
}

fn time_domain(c: &mut Criterion) {
    let model = Maglev::from_case(&Case::default_case());
    let mut group = c.benchmark_group("time domain");
    group.sample_size(10);
    // 1.25 mm above the equilibrium, 8 s: within 5e-5 of the linear ζ (tests/stability.rs).
    group.bench_function("time-domain zeta, 10 m/s, +1.25 mm, 8 s", |b| {
        b.iter(|| time_domain_zeta(&model, black_box(10.0), 0.00125, 8.0))
    });
    group.finish();
}

criterion_group!(benches, curve, surge, two_row, time_domain);
criterion_main!(benches);
