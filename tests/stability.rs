//! The stability engine on the report's cases: the Jacobian against finite differences of the
//! nonlinear equations, the Floquet damping factor (pinned, with its convergence), and the
//! shape of the report's Figure 11.

use maglev_damping::case::{Case, ONE_SCM_CASE_TOML};
use maglev_damping::geometry::Dof;
use maglev_damping::inductance::JetOrder;
use maglev_damping::model::Maglev;
use maglev_damping::stability::curve::{critical_speeds, stability_curve, stability_point, Method};
use maglev_damping::stability::floquet::floquet_modes;
use maglev_damping::stability::linear::LinearModel;
use maglev_damping::steady::{equilibrium_gap, Equilibrium};

const RANGE: (f64, f64) = (0.05, 0.5);

fn two_scm() -> Maglev {
    Maglev::from_case(&Case::default_case())
}

fn zeta(model: &Maglev, v: f64) -> f64 {
    stability_point(model, v, RANGE, Method::Floquet)
        .least_damped()
        .unwrap()
        .zeta
}

#[test]
fn jacobian_matches_finite_differences_of_the_nonlinear_equations() {
    // Coil rows: L_w A[i, q] = -v ∂(∂Ψ/∂x)/∂z and L_w A[i, q'] = -∂Ψ/∂z; mechanical row:
    // m A[q', q] = Σ i0 ∂(∂Ψ/∂z)/∂z, each against central differences (h = 1e-6 m) of the
    // flux gradients of the nonlinear model. FD truncation ~h² |Ψ'''| / 6 ~ 1e-10 relative; 1e-6.
    let model = two_scm();
    let (v, gap, h) = (20.0, 0.18, 1e-6);
    let lin = LinearModel::new(&model, v, gap);
    let (n, dim) = (lin.n_coils(), lin.dim());
    let lw = model.guideway.window_matrix(n);
    for t in [0.0, 0.3 * lin.period, 0.77 * lin.period] {
        let mut a = vec![0.0; dim * dim];
        lin.fill_matrix(t, &mut a);
        let grad = |k: usize, z: f64| {
            let xi = v * t - (lin.j_rear + k as i64) as f64 * model.guideway.pitch;
            model
                .flux_at_offset(xi, z, &[Dof::X, Dof::Z], JetOrder::Gradient)
                .grad
        };
        let mut stiffness = 0.0;
        let x_edge = model.influence_half_length(gap);
        // Coils beyond the influence edge are dropped by the linearisation (their flux is below
        // the window tolerance); compare the others, relative to the largest entry.
        let inside: Vec<usize> = (0..n)
            .filter(|&k| {
                (v * t - (lin.j_rear + k as i64) as f64 * model.guideway.pitch).abs() <= x_edge
            })
            .collect();
        let scale = inside
            .iter()
            .map(|&k| v * (grad(k, gap + h)[0] - grad(k, gap - h)[0]).abs() / (2.0 * h))
            .fold(0.0, f64::max);
        let b_scale = inside
            .iter()
            .map(|&k| grad(k, gap)[2].abs())
            .fold(0.0, f64::max);
        for &k in &inside {
            let (gp, gm, g0) = (grad(k, gap + h), grad(k, gap - h), grad(k, gap));
            let c_fd = v * (gp[0] - gm[0]) / (2.0 * h);
            let c_lin: f64 = -(0..n).map(|j| lw[(k, j)] * a[j * dim + n]).sum::<f64>();
            let b_lin: f64 = -(0..n).map(|j| lw[(k, j)] * a[j * dim + n + 1]).sum::<f64>();
            assert!(
                (c_lin - c_fd).abs() <= 1e-6 * scale,
                "C[{k}] {c_lin} {c_fd}"
            );
            // L_w (L_w^{-1} B) recovers B to round-off of the largest entry.
            assert!((b_lin - g0[2]).abs() <= 1e-12 * b_scale, "B[{k}]");
            // Mechanical row: coil column = ∂Ψ_k/∂z / m.
            assert!((a[(n + 1) * dim + k] * model.vehicle.mass - g0[2]).abs() <= 1e-12 * b_scale);
            stiffness += lin.steady_current(k, t) * (gp[2] - gm[2]) / (2.0 * h);
        }
        let k_lin = a[(n + 1) * dim + n] * model.vehicle.mass;
        assert!(
            (k_lin - stiffness).abs() < 1e-6 * stiffness.abs(),
            "K {k_lin} {stiffness}"
        );
    }
}

#[test]
fn steady_currents_of_the_linearisation_reproduce_the_steady_lift() {
    // i0 interpolated from the 256-sample pulse, summed with ∂Ψ/∂z over the window, must give
    // the spectral steady lift at the sample times (interpolation + window truncation < 1e-9).
    let model = two_scm();
    let lin = LinearModel::new(&model, 25.0, 0.19);
    for (s, &t) in lin.steady.times.iter().enumerate().step_by(37) {
        let lift: f64 = (0..lin.n_coils())
            .map(|k| {
                let xi = 25.0 * t - (lin.j_rear + k as i64) as f64 * model.guideway.pitch;
                lin.steady_current(k, t)
                    * model
                        .flux_at_offset(xi, 0.19, &[Dof::Z], JetOrder::Gradient)
                        .grad[2]
            })
            .sum();
        assert!(
            (lift - lin.steady.lift[s]).abs() < 1e-9 * lin.steady.mean_lift(),
            "{s}: {lift} {}",
            lin.steady.lift[s]
        );
    }
}

#[test]
fn floquet_damping_is_converged_in_tolerance_window_and_coupling() {
    // Pinned values (pole pitch 1.8 m, coupling on), and how far they move when each numerical
    // parameter is tightened: < 2e-7 in ζ (the stated accuracy of the route is 1e-6).
    let model = two_scm();
    let base = zeta(&model, 10.0);
    assert!((base - 0.029347).abs() < 2e-6, "ζ(10) = {base}");
    let Equilibrium::Found { gap, stiffness } = equilibrium_gap(&model, 10.0, RANGE.0, RANGE.1)
    else {
        panic!()
    };
    let w = (stiffness / model.vehicle.mass).sqrt();
    let lin = LinearModel::new(&model, 10.0, gap);
    let tight = floquet_modes(&lin, w, 1e-13).unwrap().modes[0].zeta;
    let loose = floquet_modes(&lin, w, 1e-9).unwrap().modes[0].zeta;
    assert!(
        (tight - base).abs() < 2e-7 && (loose - base).abs() < 2e-7,
        "tol: {loose} {base} {tight}"
    );
    for (field, value) in [
        ("numerics.window_tolerance", 1e-11),
        ("numerics.coupling_tolerance", 1e-6),
    ] {
        let finer = Maglev::from_case(&Case::default_case().with_field(field, value).unwrap());
        let z = zeta(&finer, 10.0);
        assert!((z - base).abs() < 2e-7, "{field}: {z} vs {base}");
    }
}

#[test]
fn report_figure11_shape_two_scms() {
    // Report: positive at low speed, negative above a critical speed (report ~18 m/s), most
    // negative near 25 m/s, tending to zero at high speed. Ours: crossing at 13.96 m/s.
    let model = two_scm();
    let speeds: Vec<f64> = vec![5.0, 8.0, 10.0, 12.0, 16.0, 20.0, 25.0, 30.0, 40.0, 60.0];
    let points = stability_curve(&model, &speeds, RANGE, Method::Floquet);
    let z: Vec<f64> = points
        .iter()
        .map(|p| p.least_damped().unwrap().zeta)
        .collect();
    assert!(z[0] > 0.1 && z[2] > 0.0);
    assert!(z[5..].iter().all(|&x| x < 0.0));
    let (imin, zmin) = z
        .iter()
        .enumerate()
        .fold((0, f64::MAX), |b, (i, &x)| if x < b.1 { (i, x) } else { b });
    assert!(
        (20.0..=30.0).contains(&speeds[imin]),
        "most negative at {}",
        speeds[imin]
    );
    assert!(
        z[9] > zmin && z[9] < 0.0 && z[9].abs() < 0.5 * zmin.abs(),
        "tends to zero"
    );
    let critical = critical_speeds(&model, &points, RANGE, Method::Floquet);
    assert_eq!(critical.len(), 1);
    assert!(
        (critical[0] - 13.962).abs() < 0.01,
        "critical speed {}",
        critical[0]
    );
    // Heave frequency at 10 m/s: report 1.72 Hz.
    let f = points[2].least_damped().unwrap().frequency_hz;
    assert!((f - 1.7263).abs() < 1e-3, "{f}");
}

#[test]
fn one_scm_never_has_negative_damping() {
    // Report: a single magnet shows no negative damping.
    let one = Maglev::from_case(&Case::from_toml_str(ONE_SCM_CASE_TOML, "one").unwrap());
    let speeds = [5.0, 15.0, 25.0, 40.0, 60.0];
    for p in stability_curve(&one, &speeds, RANGE, Method::Floquet) {
        let z = p.least_damped().unwrap().zeta;
        assert!(z > 0.0, "{}: {z}", p.speed_m_s);
    }
}

#[test]
fn no_equilibrium_is_an_outcome() {
    let p = stability_point(&two_scm(), 0.5, RANGE, Method::Floquet);
    assert!(p.least_damped().is_none());
    assert!(matches!(
        p.outcome,
        maglev_damping::stability::curve::Outcome::NoEquilibrium { .. }
    ));
}

#[test]
fn floquet_agrees_with_the_time_domain_fit() {
    // The time-domain fit sees a (mildly) nonlinear oscillation: its ζ differs from the linear
    // one in proportion to the amplitude (measured: halving the 2.5 mm offset halves the
    // difference, examples/td_amplitude.rs). Richardson extrapolation of the offsets 2.5 mm and
    // 1.25 mm to zero amplitude removes that first-order term; what remains is the fit's own
    // uncertainty, measured at < 2e-6. Tolerance 1e-5, and the raw 1.25 mm fit within 5e-5.
    let model = two_scm();
    for v in [10.0, 18.0, 25.0, 40.0] {
        let floquet = zeta(&model, v);
        let td = |offset: f64| {
            maglev_damping::timedomain::time_domain_zeta(&model, v, offset, 8.0)
                .unwrap()
                .unwrap()
                .zeta
        };
        let (z1, z2) = (td(0.0025), td(0.00125));
        let extrapolated = 2.0 * z2 - z1;
        assert!(
            (extrapolated - floquet).abs() < 1e-5,
            "{v}: extrapolated {extrapolated} vs Floquet {floquet}"
        );
        assert!(
            (z2 - floquet).abs() < 5e-5,
            "{v}: fit {z2} vs Floquet {floquet}"
        );
    }
}
