//! One bogie per magnet row under one car body (`suspension.bogies = "per_row"`, issue 19):
//! - the mechanics of the three bodies with the magnetic forces replaced by a ground spring
//!   and damper on each bogie against the closed-form in-phase and anti-phase systems;
//! - very stiff secondary springs against the rigid two-row vehicle by the Floquet route;
//! - the mirror-image bogies share every mode equally; the interpolated linearisation equals
//!   the directly evaluated one;
//! - the time domain on several bogies: the energy balance with the dampers, and its in-phase
//!   and anti-phase modes against Floquet within the fit's spread;
//! - the routes not yet on several bogies (Hill, the one-mode overlay, simulate with sideways
//!   bogie dofs) refused with exit 2.

use faer::{c64, Mat};
use maglev_damping::case::Case;
use maglev_damping::effects::Mechanics;
use maglev_damping::geometry::Dof;
use maglev_damping::model::Maglev;
use maglev_damping::stability::curve::{stability_point, Method, Outcome, StabilityPoint};
use maglev_damping::stability::linear::LinearModel;
use maglev_damping::stability::modes::Mode;
use maglev_damping::steady::equilibrium_gap;
use maglev_damping::timedomain::{
    mode_estimates, reference_operating_point, simulate, Coordinate, Run, SimSpec,
};
use maglev_damping::vehicle::Vehicle;

const GAPS: (f64, f64) = (0.05, 0.5);
/// Eigenvalues of an 8x8 real matrix (faer's QR) against the closed forms: round-off of
/// `ε κ` with entries up to ~1e3 s⁻²; 1e-9 relative leaves a margin of ~1e4 (as tests/bogies.rs).
const EIGEN_TOL: f64 = 1e-9;

fn repo(rel: &str) -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(rel)
}

fn two_bogie_case() -> Case {
    let text = std::fs::read_to_string(repo("cases/two-row-vehicle-bogies.toml")).unwrap();
    Case::from_toml_str(&text, "two-row-vehicle-bogies").unwrap()
}

fn modes(p: &StabilityPoint) -> &[Mode] {
    match &p.outcome {
        Outcome::Modes { modes } => modes,
        other => panic!("no modes at {} m/s: {other:?}", p.speed_m_s),
    }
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
    (0..2 * n).map(|i| evd.S().column_vector()[i]).collect()
}

/// `det(M s² + C s + K)` of a 2x2 system and the scale its round-off is measured against.
fn det2(m: [f64; 2], c: [[f64; 2]; 2], k: [[f64; 2]; 2], s: c64) -> (c64, f64) {
    let p = |i: usize, j: usize| {
        let mass = if i == j { m[i] } else { 0.0 };
        s * s * mass + s * c[i][j] + k[i][j]
    };
    let det = p(0, 0) * p(1, 1) - p(0, 1) * p(1, 0);
    let scale = (m[0] * m[1] * s.norm().powi(4)).max(k[0][0] * k[1][1]);
    (det, scale)
}

/// Two bogies (heave free, at y = ∓1 m, two elements each) under a car body (heave, roll),
/// each bogie on a ground spring `k_g` and damper `c_g` in place of its magnets. By the mirror
/// symmetry the modes split into
/// - in phase (both bogies `u`, body `w`): `2 m_1 ü = -2 k_g u - 2 c_g u̇ + 4 k (w - u) + 4 c (ẇ - u̇)`,
///   `m_2 ẅ = -4 k (w - u) - 4 c (ẇ - u̇)`: the two-mass system of tests/bogies.rs with twice the
///   bogie and four elements;
/// - anti-phase (bogie `g` at `y_g u`, body roll `θ`; a body point at `(x, y, z_b)` rises by
///   `θ y` and moves sideways by `-θ z_b`): `M = diag(2 m_1, J_x)`,
///   `K = [[2 k_g + 4 k, -4 k], [-4 k, 4 k + 4 k_y z_b²]]`, `C` the same with the dampers.
///
/// Every eigenvalue of the three-body mechanics is a root of one of the two determinants.
#[test]
fn two_bogie_mechanics_are_the_closed_form_in_phase_and_anti_phase_systems() {
    let mut case = two_bogie_case();
    case.vehicle.free_dofs = vec!["z".into()];
    case.suspension.as_mut().unwrap().body_free_dofs = vec!["z".into(), "roll".into()];
    case.validate().unwrap();
    let vehicle = Vehicle::from_case(&case);
    let body = vehicle.body.clone().unwrap();
    assert_eq!((vehicle.n_bogies(), body.elements.len()), (2, 4));
    let (m1, m2, jx) = (vehicle.mass, body.mass, body.inertia[0]);
    let s = case.suspension.as_ref().unwrap();
    let (k, c, ky, cy, zb) = (
        s.spring_n_m[2],
        s.damper_n_s_m[2],
        s.spring_n_m[1],
        s.damper_n_s_m[1],
        s.body_point_z_m,
    );
    let k_g = 6000.0 * (std::f64::consts::TAU * 1.65).powi(2);
    let c_g = 3.0e3;
    let mut mech = Mechanics::new(&vehicle, &[Dof::Z], [0.0; 6]);
    mech.damper.rate = 0.0;
    let (mut kk, mut dd) = mech.reference_jacobian(30.0, 0.2);
    assert_eq!(kk.nrows(), 4, "bogie1.z, bogie2.z, body.z, body.roll");
    for b in 0..2 {
        kk[(b, b)] -= k_g;
        dd[(b, b)] -= c_g;
    }
    let in_phase = |s: c64| {
        let m = [2.0 * m1, m2];
        let cc = [[2.0 * c_g + 4.0 * c, -4.0 * c], [-4.0 * c, 4.0 * c]];
        let kq = [[2.0 * k_g + 4.0 * k, -4.0 * k], [-4.0 * k, 4.0 * k]];
        det2(m, cc, kq, s)
    };
    let anti_phase = |s: c64| {
        let m = [2.0 * m1, jx];
        let roll_c = 4.0 * c + 4.0 * cy * zb * zb;
        let roll_k = 4.0 * k + 4.0 * ky * zb * zb;
        let cc = [[2.0 * c_g + 4.0 * c, -4.0 * c], [-4.0 * c, roll_c]];
        let kq = [[2.0 * k_g + 4.0 * k, -4.0 * k], [-4.0 * k, roll_k]];
        det2(m, cc, kq, s)
    };
    let (mut n_in, mut n_anti) = (0, 0);
    for lambda in eigenvalues(&mech, &kk, &dd) {
        let ((d_in, s_in), (d_anti, s_anti)) = (in_phase(lambda), anti_phase(lambda));
        let (r_in, r_anti) = (d_in.norm() / s_in, d_anti.norm() / s_anti);
        assert!(
            r_in.min(r_anti) < EIGEN_TOL,
            "s = {lambda}: residuals {r_in:e} (in phase), {r_anti:e} (anti-phase)"
        );
        if r_in < r_anti {
            n_in += 1;
        } else {
            n_anti += 1;
        }
        assert!(lambda.re < 0.0, "s = {lambda} must decay");
    }
    assert_eq!((n_in, n_anti), (4, 4), "two pairs of each family");
}

/// The two-bogie case with every dof but heave locked and secondary springs `k` (N/m per
/// element, vertical), no dampers.
fn stiff_heave_case(k: f64) -> Case {
    let mut case = two_bogie_case();
    case.vehicle.free_dofs = vec!["z".into()];
    let s = case.suspension.as_mut().unwrap();
    s.body_free_dofs = vec!["z".into()];
    s.spring_n_m[2] = k;
    s.damper_n_s_m = [0.0; 3];
    case.validate().unwrap();
    case
}

/// Very stiff secondary springs: the two bogies and the body heave as the rigid two-row
/// vehicle of 12 000 kg (cases/two-row-vehicle.toml with heave alone). The mode nearest the
/// rigid heave tends to it as the internal mode `ω_s² = Σ k (1/(2 m_1) + 1/m_2)` moves away,
/// with `r = (ω_h / ω_s)²` (the bound of tests/bogies.rs for one bogie: frequency `2 r`
/// relative, ζ `0.1 r`, and a factor 5 less at ten times the stiffness). This checks that
/// each bogie gets its own row's magnetic coupling and the other row's cross-coupling.
#[test]
fn very_stiff_secondary_springs_give_the_rigid_two_row_heave() {
    let v = 30.0;
    let mut rigid_case = Case::from_toml_str(
        &std::fs::read_to_string(repo("cases/two-row-vehicle.toml")).unwrap(),
        "two-row-vehicle",
    )
    .unwrap();
    rigid_case.vehicle.free_dofs = vec!["z".into()];
    let rigid = stability_point(&Maglev::from_case(&rigid_case), v, GAPS, Method::Floquet);
    let z = &modes(&rigid)[0];
    let mut diffs = Vec::new();
    for k in [1.0e8, 1.0e9] {
        let case = stiff_heave_case(k);
        let p = stability_point(&Maglev::from_case(&case), v, GAPS, Method::Floquet);
        let (g, gr) = (p.gap_m.unwrap(), rigid.gap_m.unwrap());
        assert!(
            (g - gr).abs() < 1e-12,
            "the lift carries 12 000 kg: {g} vs {gr}"
        );
        let heave = modes(&p)
            .iter()
            .min_by(|a, b| {
                let d = |m: &Mode| (m.exponent_im - z.exponent_im).abs();
                d(a).total_cmp(&d(b))
            })
            .unwrap();
        let m1 = 2.0 * case.vehicle.mass_kg;
        let m2 = case.suspension.as_ref().unwrap().body_mass_kg;
        let omega_s2 = 4.0 * k * (1.0 / m1 + 1.0 / m2);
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

/// The bogies are mirror images about y = 0, so every mode moves them alike or against each
/// other: the routes identify modes in the mirror pairs' combinations (`bogie1+2.z`: alike,
/// `bogie1-2.z`: against each other) and every mode of the shipped case holds one of the two
/// for each dof, the other's share below 1e-9 (the Floquet eigenvectors' round-off at
/// MONODROMY_TOL 1e-11, amplified by near pairs). The in-phase modes are those the body's heave
/// and pitch join, the anti-phase ones its roll's; no identification is ambiguous.
#[test]
fn mirror_image_bogies_move_alike_or_against_each_other() {
    let model = Maglev::from_case(&two_bogie_case());
    let p = stability_point(&model, 30.0, GAPS, Method::Floquet);
    let mut names: Vec<&str> = modes(&p).iter().map(|m| m.dof.as_str()).collect();
    names.sort();
    assert_eq!(
        names,
        [
            "body.pitch",
            "body.roll",
            "body.z",
            "bogie1+2.pitch",
            "bogie1+2.z",
            "bogie1-2.pitch",
            "bogie1-2.z"
        ]
    );
    for m in modes(&p) {
        let share = |name: &str| {
            m.shares
                .iter()
                .find(|s| s.dof == name)
                .map_or(0.0, |s| s.share)
        };
        let alike =
            share("bogie1+2.z") + share("bogie1+2.pitch") + share("body.z") + share("body.pitch");
        let against = share("bogie1-2.z") + share("bogie1-2.pitch") + share("body.roll");
        assert!(
            alike.min(against) < 1e-9,
            "{}: alike {alike}, against {against}",
            m.dof
        );
        assert!(!m.ambiguous, "{m:?}");
        assert!(m.zeta.is_finite() && m.frequency_hz > 0.0, "{m:?}");
    }
}

/// The linearisation from the per-bogie coupling tables (interpolated) equals the one from
/// flux jets evaluated directly per bogie, entry by entry, to 1e-9 of the largest entry of its
/// row (the 256-sample table's interpolation error, ~1e-13 of the peak, with margin for the
/// ratio of a row's largest entry to its coupling entries).
#[test]
fn interpolated_and_direct_linearisations_agree_on_two_bogies() {
    let model = Maglev::from_case(&two_bogie_case());
    let gap = 0.15;
    let lin = LinearModel::new(&model, 30.0, gap);
    let n = lin.dim();
    assert_eq!(lin.layout.nf(), 7);
    let (mut a, mut b) = (vec![0.0; n * n], vec![0.0; n * n]);
    for t in [0.0, 0.37 * lin.period, 0.81 * lin.period] {
        lin.fill_matrix(t, &mut a);
        lin.fill_matrix_interpolated(t, &mut b);
        for row in 0..n {
            let r = &a[row * n..(row + 1) * n];
            let scale = r.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
            for col in 0..n {
                let d = (r[col] - b[row * n + col]).abs();
                assert!(
                    d <= 1e-9 * scale,
                    "t = {t}: A[{row}][{col}] {} vs {}",
                    r[col],
                    b[row * n + col]
                );
            }
        }
        // Bogie 1's magnetic columns are not bogie 2's (each row couples to its own bogie).
        let coupling = |col: usize| {
            (0..lin.n_coils())
                .map(|k| a[k * n + col].abs())
                .sum::<f64>()
        };
        let (p1, p2) = (lin.layout.pos(0), lin.layout.pos(2));
        assert!(coupling(p1) > 0.0 && coupling(p2) > 0.0);
    }
}

fn cli(args: &[&str]) -> std::process::Output {
    std::process::Command::new(env!("CARGO_BIN_EXE_maglev-damping"))
        .args(args)
        .output()
        .unwrap()
}

/// The Hill route and the one-mode time-domain overlay are refused on several bogies, exit 2 naming the field
/// and writing nothing; the Floquet route runs.
#[test]
fn routes_not_on_several_bogies_are_refused() {
    let case = repo("cases/two-row-vehicle-bogies.toml");
    let case = case.to_str().unwrap();
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let out = out.to_str().unwrap();
    for args in [
        vec![
            "stability",
            case,
            "--speeds",
            "30",
            "--method",
            "hill",
            "--out",
            out,
        ],
        vec![
            "stability",
            case,
            "--speeds",
            "30",
            "--check-time-domain",
            "30",
            "--out",
            out,
        ],
        vec![
            "map",
            case,
            "--speeds",
            "30",
            "--vary",
            "magnets.pole_pitch_m=1.8:1.9:0.1",
            "--method",
            "both",
            "--out",
            out,
        ],
    ] {
        let o = cli(&args);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains("suspension.bogies"), "{args:?}: {err}");
        assert!(!std::path::Path::new(out).exists(), "{args:?} wrote output");
    }
    let o = cli(&[
        "stability",
        case,
        "--speeds",
        "30",
        "--method",
        "floquet",
        "--out",
        out,
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}

/// The two-bogie case with the bogies' free dofs `bogie`, the body's `body` and every element's
/// vertical and lateral dampers `c_z` (N s/m; the lateral ones act on the body's roll through
/// the attachment height).
fn td_case(bogie: &[&str], body: &[&str], c_z: f64) -> Case {
    let mut case = two_bogie_case();
    case.vehicle.free_dofs = bogie.iter().map(|d| d.to_string()).collect();
    let s = case.suspension.as_mut().unwrap();
    s.body_free_dofs = body.iter().map(|d| d.to_string()).collect();
    s.damper_n_s_m[1] = c_z;
    s.damper_n_s_m[2] = c_z;
    case.validate().unwrap();
    case
}

/// A run at `v` from `offset` above the equilibrium gap, the body displaced by `body_offset`
/// from its static pose, `duration` s, with the stability routes' trim.
fn td_run(case: &Case, v: f64, offset: f64, body_offset: [f64; 6], duration: f64) -> (Maglev, Run) {
    let model = Maglev::from_case(case);
    let gap = equilibrium_gap(&model, v, GAPS.0, GAPS.1).gap().unwrap();
    let mut spec = SimSpec::new(&model, v, gap + offset, duration);
    (spec.trim, spec.thrust) = reference_operating_point(&model, v, gap);
    spec.body_offset = body_offset;
    let run = simulate(&model, &spec, &mut |_, _| {}).unwrap();
    (model, run)
}

/// The time domain on two bogies: the energy balance closes with the dampers' dissipation
/// over the four elements and both bogies' and the body's energy, to 1e-8 of the dissipated
/// energy (the tolerance of tests/bogies.rs), with the bogies in heave (the fast flux route)
/// and in heave and pitch (rotated poses); the body rolls, so the bogies move apart.
#[test]
fn energy_balance_closes_on_two_bogies() {
    const ENERGY_TOL: f64 = 1e-8;
    let roll = [0.0, 0.0, 2e-3, 3e-3, 1e-3, 0.0];
    for (bogie, duration) in [(&["z"][..], 0.5), (&["z", "pitch"][..], 0.05)] {
        let case = td_case(bogie, &["z", "roll", "pitch"], 6283.0);
        let (_, run) = td_run(&case, 18.0, 2e-3, roll, duration);
        let e = run.energy;
        let r = e.relative_residual();
        eprintln!(
            "bogies {bogie:?}: residual {r:.2e}, suspension loss {:.3} J of {:.3e} J dissipated",
            e.suspension_loss,
            e.dissipated()
        );
        assert!(r.abs() < ENERGY_TOL, "{bogie:?}: residual {r:e} {e:?}");
        assert!(e.suspension_loss > 1e3 * e.residual().abs(), "{e:?}");
        let rolled = run
            .samples
            .iter()
            .map(|s| s.body_q[3].abs())
            .fold(0.0, f64::max);
        assert!(rolled > 1e-3, "the body rolled {rolled} rad");
    }
}

/// ζ of a nonlinear oscillation moves in proportion to its amplitude: with a 2.5 mm release it
/// stays within 1e-4 of the linear value (the bound of tests/bogies.rs).
const AMPLITUDE_EFFECT: f64 = 1e-4;

/// Time domain = Floquet on two bogies (dampers 1000 N s/m per element, 30 m/s, 8 s):
/// - in phase: the body (z free) at its static pose, the bogies released 2.5 mm above the
///   equilibrium; the first bogie's gap carries the body bounce and the bogies' in-phase heave;
/// - anti-phase: the body (roll free) released at 2.5 mrad roll; its roll record carries the
///   body roll and the bogies' anti-phase heave.
///
/// Each record's period means are fitted by two damped sinusoids; each fitted mode must match
/// the Floquet mode nearest in frequency within the fit's spread between the record's halves
/// plus `AMPLITUDE_EFFECT`, its frequency to 1e-3.
#[test]
fn time_domain_matches_floquet_on_two_bogies() {
    let v = 30.0;
    let in_phase = (td_case(&["z"], &["z"], 1000.0), 2.5e-3, [0.0; 6]);
    let anti = (
        td_case(&["z"], &["roll"], 1000.0),
        0.0,
        [0.0, 0.0, 0.0, 2.5e-3, 0.0, 0.0],
    );
    for (name, (case, offset, body), c) in [
        ("in phase", in_phase, Coordinate::Bogie(Dof::Z)),
        ("anti-phase", anti, Coordinate::Body(Dof::Roll)),
    ] {
        let (model, run) = td_run(&case, v, offset, body, 8.0);
        let floquet = stability_point(&model, v, GAPS, Method::Floquet);
        for got in mode_estimates(&model, &run, c, 2).expect("two modes to fit") {
            let want = modes(&floquet)
                .iter()
                .min_by(|a, b| {
                    let d = |m: &Mode| (m.frequency_hz - got.frequency_hz).abs();
                    d(a).total_cmp(&d(b))
                })
                .unwrap();
            eprintln!(
                "{name}: time domain zeta {:.6} ({:.4} Hz, spread {:.1e}) Floquet {} {:.6} ({:.4} Hz): {:.1e}",
                got.zeta,
                got.frequency_hz,
                got.half_spread,
                want.dof,
                want.zeta,
                want.frequency_hz,
                (got.zeta - want.zeta).abs()
            );
            assert!(got.half_spread < 5e-3, "{name}: spread {}", got.half_spread);
            assert!(
                (got.zeta - want.zeta).abs() <= got.half_spread + AMPLITUDE_EFFECT,
                "{name}: time domain {got:?} against Floquet {want:?}"
            );
            assert!((got.frequency_hz / want.frequency_hz - 1.0).abs() < 1e-3);
        }
    }
}

/// `simulate` refuses the bogies' sideways dofs on several bogies (exit 2, no output): their
/// mean lateral forces and roll moments are mirror images, so one trim does not hold both.
#[test]
fn simulate_refuses_sideways_bogie_dofs() {
    let dir = tempfile::tempdir().unwrap();
    let text = std::fs::read_to_string(repo("cases/two-row-vehicle-bogies.toml"))
        .unwrap()
        .replace(
            "free_dofs = [\"z\", \"pitch\"]",
            "free_dofs = [\"z\", \"roll\"]",
        );
    let file = dir.path().join("sideways.toml");
    std::fs::write(&file, text).unwrap();
    let out = dir.path().join("out");
    let o = cli(&[
        "simulate",
        file.to_str().unwrap(),
        "--speed",
        "30",
        "--initial-gap",
        "0.15",
        "--duration",
        "0.1",
        "--out",
        out.to_str().unwrap(),
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(
        err.contains("suspension.bogies") && err.contains("\"roll\""),
        "{err}"
    );
    assert!(!out.exists());
}

/// The secondary damper design on the two-bogie case (target ζ 0.05 over 5-60 m/s every 5 m/s,
/// vertical rate of all four elements, `rel_tol` 1e-3): found, and verified by stability
/// curves (Floquet) at the rate (least ζ ≥ the target) and at 95 % of it (below). Without a
/// damper the bogies' in-phase heave is unstable (critical speed 11.9 m/s; ζ -0.0089 at
/// 40 m/s); the binding mode is the in-phase heave.
#[test]
fn secondary_damper_design_on_two_bogies() {
    use maglev_damping::optimize::suspension::{check_rate, margin, smallest_secondary_damper};
    use maglev_damping::optimize::DampingStatus;
    let model = Maglev::from_case(&two_bogie_case());
    let speeds: Vec<f64> = (1..=12).map(|k| 5.0 * k as f64).collect();
    let target = 0.05;
    let d = smallest_secondary_damper(&model, &speeds, GAPS, Dof::Z, target, 1e-3).unwrap();
    eprintln!(
        "rate {:.1} N s/m per element, binding {:?} at {:?} m/s, {} checks",
        d.damper_n_s_m, d.binding_mode, d.binding_speed_m_s, d.checks
    );
    assert_eq!(d.status, DampingStatus::Found);
    assert_eq!(d.elements, 4);
    assert_eq!(d.binding_mode.as_deref(), Some("bogie1+2.z"));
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
}
