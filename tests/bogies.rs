//! A car body on a secondary suspension above the magnet-carrying bogie (issue 19):
//! - the mechanics of the two bodies with the magnetic forces replaced by a linear spring
//!   `k_g` and damper `c_g` to the ground against the closed-form two-mass system;
//! - the shipped case's body bounce (bogie held) at its documented 1 Hz and 25 % of critical;
//! - the static deflection `m_b g / Σ k_z` and the lift carrying the total weight;
//! - very stiff secondary springs against today's rigid vehicle by the Floquet route;
//! - cases without `[suspension]` keep one coordinate per free dof, named as before.

use faer::{c64, Mat};
use maglev_damping::case::Case;
use maglev_damping::effects::Mechanics;
use maglev_damping::geometry::Dof;
use maglev_damping::model::Maglev;
use maglev_damping::stability::curve::{stability_point, Method, Outcome, StabilityPoint};
use maglev_damping::stability::modes::Mode;
use maglev_damping::steady::equilibrium_gap;
use maglev_damping::timedomain::{
    mode_estimates, reference_operating_point, simulate, Coordinate, Run, SimSpec,
};
use maglev_damping::vehicle::Vehicle;

const GAPS: (f64, f64) = (0.05, 0.5);
/// Eigenvalues of a 4x4 real matrix (faer's QR) against the closed form: round-off of
/// `ε κ` with entries up to ~1e3 s⁻²; 1e-9 relative to |λ| leaves a margin of ~1e4.
const EIGEN_TOL: f64 = 1e-9;

fn bogie_case() -> Case {
    let text = std::fs::read_to_string(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("cases/argonne-two-scm-bogie.toml"),
    )
    .unwrap();
    Case::from_toml_str(&text, "argonne-two-scm-bogie").unwrap()
}

/// Eigenvalues of `[[0, I], [M⁻¹K, M⁻¹D]]` (the linearised `M q'' = K q + D q'`).
fn eigenvalues(mech: &Mechanics, k: &Mat<f64>, d: &Mat<f64>) -> Vec<c64> {
    let n = k.nrows();
    let mk = &mech.mass_inv * k;
    let md = &mech.mass_inv * d;
    let a = Mat::from_fn(2 * n, 2 * n, |i, j| match (i < n, j < n) {
        (true, true) => 0.0,
        (true, false) => f64::from(u8::from(j - n == i)),
        (false, true) => mk[(i - n, j)],
        (false, false) => md[(i - n, j - n)],
    });
    let evd = a.eigen().unwrap();
    let mut out: Vec<c64> = (0..2 * n).map(|i| evd.S().column_vector()[i]).collect();
    out.sort_by(|x, y| x.im.total_cmp(&y.im));
    out
}

/// With the magnetic forces replaced by a ground spring `k_g` (and, second, a ground damper
/// `c_g`) on the bogie, the two-body mechanics' modes are the two-mass system's: undamped,
/// `m_1 m_2 ω⁴ - (m_1 k + m_2 (k + k_g)) ω² + k k_g = 0` (`k = Σ k_z` of the elements);
/// damped, every eigenvalue is a root of `det [[m_1 s² + (c + c_g) s + k + k_g, -(c s + k)],
/// [-(c s + k), m_2 s² + c s + k]]` (relative residual below `EIGEN_TOL`).
#[test]
fn two_body_mechanics_are_the_closed_form_two_mass_system() {
    let case = bogie_case();
    let vehicle = Vehicle::from_case(&case);
    let body = vehicle.body.clone().unwrap();
    let (m1, m2) = (vehicle.mass, body.mass);
    let k: f64 = body.elements.iter().map(|e| e.spring[2]).sum();
    let c: f64 = body.elements.iter().map(|e| e.damper[2]).sum();
    let k_g = 6000.0 * (std::f64::consts::TAU * 1.65).powi(2);
    let c_g = 3.0e3;
    let mut mech = Mechanics::new(&vehicle, &[Dof::Z], [0.0; 6]);
    mech.damper.rate = 0.0;
    let (mut kk, dd) = mech.reference_jacobian(30.0, 0.2);
    kk[(0, 0)] -= k_g;
    // Undamped: the springs alone (the element dampers removed).
    let zero = Mat::zeros(2, 2);
    let lambda = eigenvalues(&mech, &kk, &zero);
    let b = m1 * k + m2 * (k + k_g);
    let root = (b * b - 4.0 * m1 * m2 * k * k_g).sqrt();
    let w2 = [(b - root) / (2.0 * m1 * m2), (b + root) / (2.0 * m1 * m2)];
    let pos: Vec<f64> = lambda.iter().filter(|l| l.im > 0.0).map(|l| l.im).collect();
    for (got, want) in pos.iter().zip(w2.iter().map(|w| w.sqrt())) {
        assert!(
            (got - want).abs() < EIGEN_TOL * want,
            "ω {got} against {want}"
        );
    }
    assert!(lambda.iter().all(|l| l.re.abs() < EIGEN_TOL * l.norm()));
    // Damped: the element dampers and a ground damper.
    let mut dg = dd.clone();
    dg[(0, 0)] -= c_g;
    for s in eigenvalues(&mech, &kk, &dg) {
        let p11 = s * s * m1 + s * (c + c_g) + (k + k_g);
        let p22 = s * s * m2 + s * c + k;
        let p12 = s * c + k;
        let det = p11 * p22 - p12 * p12;
        let scale = (m1 * m2 * s.norm().powi(4)).max(k * k_g);
        assert!(
            det.norm() < EIGEN_TOL * scale,
            "s = {s}: |det| = {}",
            det.norm()
        );
        assert!(s.re < 0.0, "s = {s} must decay");
    }
}

/// The shipped case's body bounce with the bogie held: `ω = sqrt(Σ k_z / m_b)` = 1 Hz and
/// `ζ = Σ c_z / (2 sqrt(Σ k_z m_b))` = 0.25, as its comments say (to the 5 significant digits
/// of the rates written in the case: 1e-4).
#[test]
fn shipped_bogie_case_body_bounces_at_1_hz_with_a_quarter_of_critical_damping() {
    let vehicle = Vehicle::from_case(&bogie_case());
    let mech = Mechanics::new(&vehicle, &[], [0.0; 6]);
    let (k, d) = mech.reference_jacobian(30.0, 0.2);
    let m = mech.mass[(0, 0)];
    let f = (-k[(0, 0)] / m).sqrt() / std::f64::consts::TAU;
    let zeta = -d[(0, 0)] / (2.0 * (-k[(0, 0)] * m).sqrt());
    assert!((f - 1.0).abs() < 1e-4, "body bounce {f} Hz");
    assert!((zeta - 0.25).abs() < 1e-4, "body zeta {zeta}");
    // `check` prints `CarBody::bounce`: the same numbers.
    let (fb, zb) = vehicle.body.as_ref().unwrap().bounce().unwrap();
    assert!((fb - f).abs() < 1e-12 && (zb - zeta).abs() < 1e-12);
}

/// The body's static pose over the bogie is `z - m_b g / Σ k_z` (one linear solve: to
/// round-off, 1e-12 m); the lift the equilibrium search matches is the total weight.
#[test]
fn static_deflection_and_total_weight() {
    let vehicle = Vehicle::from_case(&bogie_case());
    let body = vehicle.body.clone().unwrap();
    let q = [0.0, 0.0, 0.19, 0.0, 0.0, 0.0];
    let p = body.static_pose(&q);
    let k: f64 = body.elements.iter().map(|e| e.spring[2]).sum();
    let want = 0.19 - body.weight() / k;
    assert!((p[2] - want).abs() < 1e-12, "{} against {want}", p[2]);
    let still = [0.0; 6];
    let f = body.forces(&q, &still, &p, &still);
    assert!(
        f[1][2].abs() < 1e-9 * body.weight(),
        "body force {}",
        f[1][2]
    );
    assert!((f[0][2] + body.weight()).abs() < 1e-9 * body.weight());
    let total = vehicle.total_weight();
    assert_eq!(total, vehicle.weight() + body.weight());
    let rigid = Vehicle::from_case(&Case::default_case());
    assert!(
        (total - rigid.weight()).abs() < 1e-9 * total,
        "6000 kg in all"
    );
}

fn modes(p: &StabilityPoint) -> &[Mode] {
    match &p.outcome {
        Outcome::Modes { modes } => modes,
        other => panic!("no modes at {} m/s: {other:?}", p.speed_m_s),
    }
}

/// The bogie case with secondary springs `k` (N/m per element, vertical) and no dampers.
fn stiff_case(k: f64) -> Case {
    let mut case = bogie_case();
    let s = case.suspension.as_mut().unwrap();
    s.spring_n_m[2] = k;
    s.damper_n_s_m = [0.0; 3];
    case.validate().unwrap();
    case
}

/// Very stiff secondary springs: the two bodies heave as today's rigid 6000 kg vehicle. The
/// mode nearest the rigid heave frequency tends to its frequency and ζ as the internal mode
/// `ω_s = sqrt(Σ k (1/m_1 + 1/m_2))` moves away, the differences falling as
/// `r = (ω_h / ω_s)²`. Measured at 30 m/s (rigid ζ = -0.00927, 1.6457 Hz): `k` = 1e8 N/m per
/// element (ω_s/2π = 62 Hz, r = 7.1e-4) moves ζ by 1.8e-5 and the frequency by 7e-4
/// relative; 1e9 N/m (195 Hz, r = 7.1e-5) by 1.8e-6 and 7e-5. Allowed: frequency `2 r`
/// relative, ζ `0.1 r` (measured 0.025 r), and a factor 5 less at ten times the stiffness.
#[test]
fn very_stiff_secondary_springs_give_the_rigid_vehicle() {
    let v = 30.0;
    let rigid = stability_point(
        &Maglev::from_case(&Case::default_case()),
        v,
        GAPS,
        Method::Floquet,
    );
    let z = &modes(&rigid)[0];
    let mut diffs = Vec::new();
    for k in [1.0e8, 1.0e9] {
        let case = stiff_case(k);
        let p = stability_point(&Maglev::from_case(&case), v, GAPS, Method::Floquet);
        assert_eq!(p.gap_m, rigid.gap_m, "the lift carries the same 6000 kg");
        let heave = modes(&p)
            .iter()
            .min_by(|a, b| {
                let d = |m: &Mode| (m.exponent_im - z.exponent_im).abs();
                d(a).total_cmp(&d(b))
            })
            .unwrap();
        let m1 = case.vehicle.mass_kg;
        let m2 = case.suspension.as_ref().unwrap().body_mass_kg;
        let omega_s2 = 2.0 * k * (1.0 / m1 + 1.0 / m2);
        let r = (std::f64::consts::TAU * z.frequency_hz).powi(2) / omega_s2;
        let diff = (heave.zeta - z.zeta).abs();
        let df = (heave.frequency_hz / z.frequency_hz - 1.0).abs();
        eprintln!(
            "k = {k:e} N/m per element, r = {r:.2e}: heave ({}) zeta {} against rigid {}: \
             {diff:.2e}; frequency {df:.2e} relative",
            heave.dof, heave.zeta, z.zeta
        );
        assert!(df < 2.0 * r, "frequency {df:e} against r = {r:e}");
        assert!(diff < 0.1 * r, "zeta {diff:e} against r = {r:e}");
        diffs.push(diff);
    }
    assert!(diffs[1] < 0.2 * diffs[0], "converges as 1/k: {diffs:?}");
}

/// Without `[suspension]` the layout and names are those of one rigid vehicle.
#[test]
fn no_suspension_keeps_one_body() {
    let model = Maglev::from_case(&Case::default_case());
    assert!(model.vehicle.body.is_none());
    let p = stability_point(&model, 30.0, GAPS, Method::Floquet);
    let names: Vec<&str> = modes(&p).iter().map(|m| m.dof.as_str()).collect();
    assert_eq!(names, ["z"]);
    let b = stability_point(
        &Maglev::from_case(&bogie_case()),
        30.0,
        GAPS,
        Method::Floquet,
    );
    let mut names: Vec<&str> = modes(&b).iter().map(|m| m.dof.as_str()).collect();
    names.sort();
    assert_eq!(names, ["body.z", "bogie.z"]);
    for m in modes(&b) {
        let total: f64 = m.shares.iter().map(|s| s.share).sum();
        assert!(total <= 1.0 + 1e-12 && m.participation > 0.5, "{m:?}");
    }
}

/// Floquet = Hill on the bogie case (bogie and body modes) to the routes' agreement
/// `ROUTE_AGREEMENT` = 1e-6 in ζ (measured 5.9e-9 at most over 9-60 m/s).
#[test]
fn floquet_and_hill_agree_on_bogie_and_body_modes() {
    let model = Maglev::from_case(&bogie_case());
    for v in [10.0, 30.0, 60.0] {
        let f = stability_point(&model, v, GAPS, Method::Floquet);
        let h = stability_point(&model, v, GAPS, Method::Hill);
        for name in ["bogie.z", "body.z"] {
            let pick = |p: &StabilityPoint| modes(p).iter().find(|m| m.dof == name).unwrap().zeta;
            let (zf, zh) = (pick(&f), pick(&h));
            assert!(
                (zf - zh).abs() < maglev_damping::stability::curve::ROUTE_AGREEMENT,
                "{v} m/s {name}: Floquet {zf} Hill {zh}"
            );
        }
    }
}

/// Below ~9 m/s the Hill secant from the bogie's start reaches the body's root: the point
/// fails (two unknowns, one root) instead of reporting the body mode twice.
#[test]
fn hill_never_reports_one_root_for_two_bodies() {
    let model = Maglev::from_case(&bogie_case());
    for v in [5.0, 8.0] {
        let h = stability_point(&model, v, GAPS, Method::Hill);
        if let Outcome::Modes { modes } = &h.outcome {
            let (a, b) = (&modes[0], &modes[1]);
            assert!(
                (a.exponent_re - b.exponent_re).abs() > 1e-6 * a.exponent_re.abs(),
                "{v} m/s: one root twice: {a:?} {b:?}"
            );
        }
    }
}

/// The bogie case with every element's vertical damper `c_z` (N s/m).
fn damped_case(c_z: f64) -> Case {
    let mut case = bogie_case();
    case.suspension.as_mut().unwrap().damper_n_s_m[2] = c_z;
    case.validate().unwrap();
    case
}

/// A run of the bogie case from `offset` above the equilibrium gap (the car body at its
/// static pose over it), `duration` s, with the stability routes' trim and thrust.
fn body_run(case: &Case, v: f64, offset: f64, duration: f64) -> (Maglev, Run) {
    let model = Maglev::from_case(case);
    let gap = equilibrium_gap(&model, v, GAPS.0, GAPS.1).gap().unwrap();
    let mut spec = SimSpec::new(&model, v, gap + offset, duration);
    (spec.trim, spec.thrust) = reference_operating_point(&model, v, gap);
    let run = simulate(&model, &spec, &mut |_, _| {}).unwrap();
    (model, run)
}

/// Time domain with the car body: the energy balance closes with the secondary dampers'
/// dissipation `∫ Σ c Δ̇² dt` and the body's kinetic, spring and weight energy, to
/// `ENERGY_TOL` = 1e-8 of the dissipated energy (the tolerance of the rigid vehicle's
/// balance with every dof free, tests/sixdof.rs; measured ~1e-11 at the default rtol). The
/// dampers' loss is far above the residual (without it the balance would not close), and the
/// body moved: its static deflection `m_b g / Σ k_z` below the bogie at the start.
#[test]
fn energy_balance_closes_with_the_car_body_and_its_dampers() {
    const ENERGY_TOL: f64 = 1e-8;
    for (name, case) in [
        ("speed held", bogie_case()),
        ("speed loop", {
            let mut c = bogie_case();
            c.propulsion.model = "speed_control".into();
            c.propulsion.bandwidth_hz = Some(0.5);
            c.validate().unwrap();
            c
        }),
    ] {
        let (model, run) = body_run(&case, 18.0, 5e-3, 1.0);
        let e = run.energy;
        let r = e.relative_residual();
        eprintln!(
            "{name}: residual {r:.2e}, suspension loss {:.3} J of {:.3e} J dissipated",
            e.suspension_loss,
            e.dissipated()
        );
        assert!(r.abs() < ENERGY_TOL, "{name}: residual {r:e} {e:?}");
        assert!(e.suspension_loss > 1e3 * e.residual().abs(), "{e:?}");
        let body = model.vehicle.body.as_ref().unwrap();
        let k: f64 = body.elements.iter().map(|e| e.spring[2]).sum();
        let s0 = &run.samples[0];
        let deflection = s0.q[2] - s0.body_q[2];
        assert!(
            (deflection - body.weight() / k).abs() < 1e-12,
            "{deflection}"
        );
        let moved = run
            .samples
            .iter()
            .map(|s| (s.body_q[2] - s0.body_q[2]).abs())
            .fold(0.0, f64::max);
        assert!(moved > 1e-3, "the body moved {moved} m");
    }
}

/// ζ of a nonlinear oscillation moves in proportion to its amplitude: with a 2.5 mm release
/// it stays within 1e-4 of the linear value (the rigid vehicle's bound, tests/surge.rs).
const AMPLITUDE_EFFECT: f64 = 1e-4;

/// Time domain = Floquet for the car body's bounce and the bogie's heave: the nonlinear
/// equations with the body, released 2.5 mm above the equilibrium with the body at its
/// static pose (both modes excited), 8 s; each coordinate's period means fitted by two damped
/// sinusoids (`timedomain::mode_estimates`). The body mode is read from `body.z`, the bogie
/// mode from `bogie.z` (where each dominates); each must match Floquet within the fit's own
/// spread between the two halves of the record plus `AMPLITUDE_EFFECT`. Dampers of 1000 N s/m
/// per element, so that both modes ring through the record (ζ 0.02-0.03).
#[test]
fn time_domain_matches_floquet_for_body_and_bogie_modes() {
    let case = damped_case(1000.0);
    for v in [20.0, 30.0] {
        let (model, run) = body_run(&case, v, 2.5e-3, 8.0);
        let floquet = stability_point(&model, v, GAPS, Method::Floquet);
        for (name, c, k) in [
            ("body.z", Coordinate::Body(Dof::Z), 0),
            ("bogie.z", Coordinate::Bogie(Dof::Z), 1),
        ] {
            let want = modes(&floquet).iter().find(|m| m.dof == name).unwrap();
            let got = mode_estimates(&model, &run, c, 2).expect("two modes to fit")[k];
            eprintln!(
                "{v} m/s {name}: time domain zeta {:.6} ({:.4} Hz, spread {:.1e}) Floquet {:.6} ({:.4} Hz): {:.1e}",
                got.zeta,
                got.frequency_hz,
                got.half_spread,
                want.zeta,
                want.frequency_hz,
                (got.zeta - want.zeta).abs()
            );
            assert!(got.half_spread < 5e-3, "{name}: spread {}", got.half_spread);
            assert!(
                (got.zeta - want.zeta).abs() <= got.half_spread + AMPLITUDE_EFFECT,
                "{v} m/s {name}: time domain {got:?} against Floquet {}",
                want.zeta
            );
            assert!((got.frequency_hz / want.frequency_hz - 1.0).abs() < 1e-3);
        }
    }
}

/// `simulate` on the shipped bogie case: the CSV adds the car body's `z` and vertical speed
/// (starting at its static deflection below the bogie), the summary lists the body's bounce
/// and the bogie's heave with the least-damped as `zeta`, each near Floquet's (the shipped
/// dampers, 25 % of critical: ζ ≈ 0.17 for both; within the fit's spread plus
/// `AMPLITUDE_EFFECT`), and the energy balance closes (1e-8).
#[test]
fn simulate_command_on_the_bogie_case() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("sim");
    let case =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("cases/argonne-two-scm-bogie.toml");
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_maglev-damping"))
        .args([
            "simulate",
            "--speed",
            "30",
            "--initial-gap",
            "0.193",
            "--duration",
            "4",
            "--json",
            "--out",
        ])
        .arg(&out)
        .arg(&case)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let csv = std::fs::read_to_string(out.join("timeseries.csv")).unwrap();
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    assert_eq!(
        header[header.len() - 2..],
        ["body_z_m", "body_vertical_speed_m_s"]
    );
    let first: Vec<f64> = csv
        .lines()
        .nth(1)
        .unwrap()
        .split(',')
        .map(|v| v.parse().unwrap())
        .collect();
    let body = Vehicle::from_case(&bogie_case()).body.unwrap();
    let k: f64 = body.elements.iter().map(|e| e.spring[2]).sum();
    assert!((first[2] - first[header.len() - 2] - body.weight() / k).abs() < 1e-12);
    let s: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert!(s["energy_residual"].as_f64().unwrap().abs() < 1e-8);
    let model = Maglev::from_case(&bogie_case());
    let floquet = stability_point(&model, 30.0, GAPS, Method::Floquet);
    let mut least = f64::INFINITY;
    for m in s["modes"].as_array().unwrap() {
        let name = m["mode"].as_str().unwrap();
        let want = modes(&floquet).iter().find(|f| f.dof == name).unwrap().zeta;
        let (z, spread) = (
            m["zeta"].as_f64().unwrap(),
            m["half_spread"].as_f64().unwrap(),
        );
        eprintln!("{name}: time domain {z:.5} (spread {spread:.1e}), Floquet {want:.5}");
        assert!(
            (z - want).abs() <= spread + AMPLITUDE_EFFECT,
            "{name}: {z} against {want}"
        );
        least = least.min(z);
    }
    assert_eq!(s["zeta"].as_f64().unwrap(), least);
    assert!(s["fit"].is_null());
}

/// The secondary damper design on the shipped bogie case (target ζ 0.05 over 5-60 m/s every
/// 5 m/s, vertical rate, `rel_tol` 1e-3): found, and verified by stability curves (Floquet)
/// at the rate (least ζ ≥ the target) and at 95 % of it (least ζ < the target, so the rate
/// is the smallest to within the 5 %). Without a damper the bogie's heave is unstable from
/// ~20 m/s (ζ -0.0093 at 30 m/s); the binding point is reported. Far above the rate the
/// dampers lock the body to the bogie and the least ζ falls again, towards the rigid
/// vehicle's negative value (the landscape is not monotone: 30 times the rate gives 0.107,
/// 100 times 0.024, below the target).
#[test]
fn secondary_damper_design_is_the_smallest_rate_for_the_target() {
    use maglev_damping::optimize::suspension::{
        check_rate, least_zeta_against_rate, margin, smallest_secondary_damper,
    };
    use maglev_damping::optimize::DampingStatus;
    let model = Maglev::from_case(&bogie_case());
    let speeds: Vec<f64> = (1..=12).map(|k| 5.0 * k as f64).collect();
    let target = 0.05;
    let d = smallest_secondary_damper(&model, &speeds, GAPS, Dof::Z, target, 1e-3).unwrap();
    eprintln!(
        "rate {:.1} N s/m per element, binding {:?} at {:?} m/s, {} checks",
        d.damper_n_s_m, d.binding_mode, d.binding_speed_m_s, d.checks
    );
    assert_eq!(d.status, DampingStatus::Found);
    assert_eq!(d.elements, 2);
    // The numbers README.md prints: 2018 N s/m (to the search's rel_tol), bogie.z at 30 m/s.
    assert!(
        (d.damper_n_s_m / 2018.4 - 1.0).abs() < 2e-3,
        "{}",
        d.damper_n_s_m
    );
    assert_eq!(d.binding_mode.as_deref(), Some("bogie.z"));
    assert_eq!(d.binding_speed_m_s, Some(30.0));
    let without = d.points.iter().filter_map(|p| p.without.as_ref());
    assert!(without.map(|l| l.zeta).fold(f64::INFINITY, f64::min) < 0.0);
    let at = margin(
        &check_rate(&model, &speeds, GAPS, Dof::Z, d.damper_n_s_m),
        target,
    );
    let below = margin(
        &check_rate(&model, &speeds, GAPS, Dof::Z, 0.95 * d.damper_n_s_m),
        target,
    );
    eprintln!("least zeta - target: {at:.2e} at the rate, {below:.2e} at 95 %");
    assert!(at >= 0.0 && below < 0.0, "{at} {below}");
    let with_min = d
        .points
        .iter()
        .filter_map(|p| p.with.as_ref())
        .map(|l| l.zeta);
    assert_eq!(with_min.fold(f64::INFINITY, f64::min), at + target);
    assert!(d.binding_speed_m_s.is_some() && d.binding_mode.is_some());
    // (from 10 m/s: at 5 m/s the stiff 2e5 N s/m dampers fail the Floquet route's Liouville
    // check, a failed point)
    let far = least_zeta_against_rate(
        &model,
        &speeds[1..],
        GAPS,
        Dof::Z,
        &[100.0 * d.damper_n_s_m],
    );
    let far = far.unwrap()[0].least_zeta.unwrap();
    eprintln!("least zeta at 100 x the rate: {far:.4}");
    assert!(far < target);
}

/// `design-damper`: the found rate on stdout as JSON, and bad input exits 2 naming the flag
/// or the missing section, writing nothing: no `[suspension]`, an axis that is not one, an
/// axis whose dampers act on no free coordinate (`y` with only the `z`s free), a target
/// outside (-1, 1).
#[test]
fn design_damper_command() {
    let dir = tempfile::tempdir().unwrap();
    let case =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("cases/argonne-two-scm-bogie.toml");
    let run = |args: &[&str], out: &std::path::Path| {
        std::process::Command::new(env!("CARGO_BIN_EXE_maglev-damping"))
            .arg("design-damper")
            .args(args)
            .arg("--out")
            .arg(out)
            .output()
            .unwrap()
    };
    let out = dir.path().join("ok");
    let c = case.to_str().unwrap();
    let o = run(
        &[c, "--target-zeta", "0.05", "--speeds", "10,30", "--json"],
        &out,
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let j: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(j["status"], "found");
    assert!(j["damper_n_s_m"].as_f64().unwrap() > 0.0);
    assert!(out.join("design.csv").is_file() && out.join("design.json").is_file());
    // One rate per element: two groups, every mode at every speed in groups.csv.
    let per = dir.path().join("per");
    let o = run(
        &[
            c,
            "--target-zeta",
            "0.05",
            "--speeds",
            "10,30",
            "--per-element",
            "--json",
        ],
        &per,
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let j: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(j["groups"].as_array().unwrap().len(), 2);
    assert!(j["margin"].as_f64().unwrap() >= 0.0);
    let rows = std::fs::read_to_string(per.join("groups.csv")).unwrap();
    // A header, then 2 speeds x 2 modes.
    assert_eq!(rows.lines().count(), 1 + 2 * 2, "{rows}");
    // Out of reach (the least ζ peaks near 0.55 at ~20 kN s/m and falls): an outcome, exit 0,
    // found within a few doublings past the peak.
    let far = run(
        &[c, "--target-zeta", "0.9", "--speeds", "10,30", "--json"],
        &dir.path().join("far"),
    );
    assert!(
        far.status.success(),
        "{}",
        String::from_utf8_lossy(&far.stderr)
    );
    let j: serde_json::Value = serde_json::from_slice(&far.stdout).unwrap();
    assert_eq!(j["status"], "not_reached");
    assert!(j["checks"].as_u64().unwrap() < 12, "{}", j["checks"]);
    for (args, name) in [
        (vec!["--target-zeta", "0.05"], "[suspension]"),
        (vec![c, "--target-zeta", "0.05", "--axis", "q"], "--axis"),
        (vec![c, "--target-zeta", "0.05", "--axis", "y"], "--axis"),
        (vec![c, "--target-zeta", "1.5"], "--target-zeta"),
        (
            vec![c, "--target-zeta", "0.05", "--rel-tol", "0"],
            "--rel-tol",
        ),
    ] {
        let out = dir.path().join("bad");
        let o = run(&args, &out);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(name), "{args:?}: {err}");
        assert!(!out.exists(), "{args:?} wrote output");
    }
}

/// The one-mode time-domain estimate (the stability command's overlay) refuses a car body
/// instead of fitting one damped sinusoid to a gap that carries two modes.
#[test]
fn one_mode_overlay_refuses_a_car_body() {
    let model = Maglev::from_case(&bogie_case());
    let e = maglev_damping::timedomain::time_domain_zeta(&model, 30.0, 0.005, 1.0);
    assert!(
        matches!(e, Err(maglev_damping::timedomain::SimError::Input(ref m)) if m.contains("car body")),
        "{e:?}"
    );
}

/// `cases/argonne-two-scm-bogie-pitch.toml`: the bogie case with the pitch of the bogie and of
/// the car body free, so the dampers at ±1.8 m act on the pitch modes too and front and rear
/// rates are two design variables.
fn pitching_bogie_case() -> Case {
    Case::from_path(
        &std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("cases/argonne-two-scm-bogie-pitch.toml"),
    )
    .unwrap()
}

/// One rate per element (sequential LP from the one-rate design): the rates meet the target
/// (checked again by a fresh Floquet curve at the reported rates), their total is not above the
/// one-rate design's, and 95 % of them miss the target (the design is tight). With only the
/// vertical motion free the dampers act through their sum alone, so the total stays the
/// one-rate total to the search's `rel_tol`.
#[test]
fn per_element_damper_design_meets_the_target_with_no_more_total_rate() {
    use maglev_damping::optimize::damper_groups::{
        per_element_groups, smallest_group_dampers, with_group_rates,
    };
    use maglev_damping::optimize::suspension::{check_model, margin};
    use maglev_damping::optimize::DampingStatus;
    let speeds: Vec<f64> = (1..=12).map(|k| 5.0 * k as f64).collect();
    let (target, rel_tol) = (0.05, 1e-3);
    let model = Maglev::from_case(&pitching_bogie_case());
    let groups = per_element_groups(&model, Dof::Z).unwrap();
    assert_eq!(groups.len(), 2);
    let d = smallest_group_dampers(&model, &speeds, GAPS, &groups, target, rel_tol).unwrap();
    let rates: Vec<f64> = d.groups.iter().map(|g| g.damper_n_s_m).collect();
    eprintln!(
        "rates {rates:?}, total {:.1} against {:.1}, margin {:.2e}, binding {:?} at {:?}, {} steps, {} curves",
        d.total_n_s_m, d.uniform_total_n_s_m, d.margin, d.binding_mode, d.binding_speed_m_s,
        d.iterations, d.checks
    );
    assert_eq!(d.status, DampingStatus::Found);
    assert!(d.total_n_s_m <= d.uniform_total_n_s_m, "{d:?}");
    let check = |scale: f64| {
        let r: Vec<f64> = rates.iter().map(|c| scale * c).collect();
        margin(
            &check_model(&with_group_rates(&model, &groups, &r), &speeds, GAPS),
            target,
        )
    };
    let (at, below) = (check(1.0), check(0.95));
    eprintln!("least zeta - target: {at:.2e} at the rates, {below:.2e} at 95 %");
    assert!(at >= 0.0 && below < 0.0, "{at} {below}");
    assert_eq!(at, d.margin);

    let flat = Maglev::from_case(&bogie_case());
    let groups = per_element_groups(&flat, Dof::Z).unwrap();
    let d = smallest_group_dampers(&flat, &speeds, GAPS, &groups, target, rel_tol).unwrap();
    eprintln!(
        "vertical only: total {:.1} against {:.1}",
        d.total_n_s_m, d.uniform_total_n_s_m
    );
    assert!(
        d.total_n_s_m >= (1.0 - rel_tol) * d.uniform_total_n_s_m,
        "{d:?}"
    );
}

/// `SimSpec::body_offset`: the bogie released at its equilibrium gap with the car body 5 mm
/// above its static pose. The body starts at the offset (to 1e-12 m), the energy balance
/// closes (1e-8, as above), and the body's bounce, now the larger of the two modes on
/// `body.z`, matches Floquet within the fit's spread plus `AMPLITUDE_EFFECT` (30 m/s, the
/// dampers of `time_domain_matches_floquet_for_body_and_bogie_modes`).
#[test]
fn a_body_offset_starts_the_body_bounce() {
    const OFFSET: f64 = 5e-3;
    let case = damped_case(1000.0);
    let model = Maglev::from_case(&case);
    let v = 30.0;
    let gap = equilibrium_gap(&model, v, GAPS.0, GAPS.1).gap().unwrap();
    let mut spec = SimSpec::new(&model, v, gap, 8.0);
    (spec.trim, spec.thrust) = reference_operating_point(&model, v, gap);
    spec.body_offset[Dof::Z.index()] = OFFSET;
    let run = simulate(&model, &spec, &mut |_, _| {}).unwrap();
    let body = model.vehicle.body.as_ref().unwrap();
    let k: f64 = body.elements.iter().map(|e| e.spring[2]).sum();
    let s0 = &run.samples[0];
    let from_static = s0.body_q[2] - (s0.q[2] - body.weight() / k);
    assert!((from_static - OFFSET).abs() < 1e-12, "{from_static}");
    let r = run.energy.relative_residual();
    assert!(r.abs() < 1e-8, "residual {r:e}");
    let floquet = stability_point(&model, v, GAPS, Method::Floquet);
    let want = modes(&floquet).iter().find(|m| m.dof == "body.z").unwrap();
    let got = mode_estimates(&model, &run, Coordinate::Body(Dof::Z), 2).expect("two modes")[0];
    eprintln!(
        "body offset: residual {r:.1e}, body.z zeta {:.6} (spread {:.1e}) against Floquet {:.6}",
        got.zeta, got.half_spread, want.zeta
    );
    assert!(
        (got.zeta - want.zeta).abs() <= got.half_spread + AMPLITUDE_EFFECT,
        "{got:?} against {}",
        want.zeta
    );
}

/// `simulate --body-offset`: a case without a car body, a coordinate the body does not have
/// free, and a value that is not a number are refused (exit 2, the argument named, nothing
/// written).
#[test]
fn simulate_refuses_a_bad_body_offset() {
    let dir = tempfile::tempdir().unwrap();
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let bogie = root.join("cases/argonne-two-scm-bogie.toml");
    let rigid = root.join("cases/argonne-two-scm.toml");
    for (case, offset, says) in [
        (&rigid, "z=0.01", "no car body"),
        (&bogie, "pitch=0.01", "not a free coordinate"),
        (&bogie, "z=abc", "must be a number"),
        (&bogie, "z", "DOF=VALUE"),
        (&bogie, "z=2", "must be a number"),
    ] {
        let out = dir.path().join("sim");
        let o = std::process::Command::new(env!("CARGO_BIN_EXE_maglev-damping"))
            .arg("simulate")
            .arg(case)
            .args(["--speed", "30", "--initial-gap", "0.2", "--duration", "0.1"])
            .args(["--body-offset", offset, "--out"])
            .arg(&out)
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{offset}: {err}");
        assert!(err.contains("--body-offset") && err.contains(says), "{err}");
        assert!(!out.exists());
    }
}
