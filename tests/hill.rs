//! Hill (harmonic-balance) route against the Floquet route, its convergence in the number of
//! harmonics `K`, and its quasi-static limit.
//!
//! Measured (release, `MONODROMY_TOL`-level Floquet): with `K = 4` the two routes agree to
//! < 2e-8 in ζ over 5-60 m/s (two SCMs) and < 1e-7 (one SCM); the differences level off at
//! 1e-13 .. 3e-10 for `K >= 4`, the size of the Floquet window truncation.

use maglev_damping::case::{Case, ONE_SCM_CASE_TOML};
use maglev_damping::model::Maglev;
use maglev_damping::stability::floquet::{floquet_modes, MONODROMY_TOL};
use maglev_damping::stability::hill::{
    hill_convergence, hill_modes, hill_modes_adaptive, samples_for, HillSystem, HILL_SAMPLES,
    HILL_TRUNCATION_TOL,
};
use maglev_damping::stability::linear::LinearModel;
use maglev_damping::stability::modes::Mode;
use maglev_damping::stability::StabilityError;
use maglev_damping::steady::{equilibrium_gap, Equilibrium};
use num_complex::Complex64 as c64;

/// The requirement: Hill and Floquet ζ agree to this (absolute).
const ZETA_AGREEMENT: f64 = 1e-6;
/// Heave frequencies agree to this (relative): same source as [`ZETA_AGREEMENT`].
const FREQUENCY_AGREEMENT: f64 = 1e-6;
/// Harmonics used for the comparison (enough at every speed, see `convergence_in_harmonics`).
const HARMONICS: usize = 4;

fn two_scm() -> Maglev {
    Maglev::from_case(&Case::default_case())
}

fn one_scm() -> Maglev {
    Maglev::from_case(
        &Case::from_toml_str(ONE_SCM_CASE_TOML, "one-scm").expect("bundled case parses"),
    )
}

/// Equilibrium gap and quasi-static heave frequency `sqrt(stiffness / mass)` (rad/s).
fn equilibrium(model: &Maglev, v: f64) -> (f64, f64) {
    let Equilibrium::Found { gap, stiffness } = equilibrium_gap(model, v, 0.05, 0.5) else {
        panic!("no equilibrium at {v} m/s");
    };
    (gap, (stiffness / model.vehicle.mass).sqrt())
}

fn floquet_heave(model: &Maglev, v: f64, gap: f64, w: f64) -> Mode {
    let lin = LinearModel::new(model, v, gap);
    floquet_modes(&lin, w, MONODROMY_TOL)
        .expect("Floquet route")
        .modes
        .remove(0)
}

/// Hill (from the quasi-static start, continued in K) against Floquet at each speed.
fn check_against_floquet(model: &Maglev, speeds: &[f64]) {
    for &v in speeds {
        let (gap, w) = equilibrium(model, v);
        let fl = floquet_heave(model, v, gap, w);
        let hill = hill_modes(model, v, gap, HARMONICS, None, w).expect("Hill route");
        assert_eq!(hill.len(), 1);
        let h = &hill[0];
        assert_eq!(h.dof, "z");
        assert!((h.participation - 1.0).abs() < 1e-12 && !h.ambiguous);
        assert!(
            (h.zeta - fl.zeta).abs() < ZETA_AGREEMENT,
            "v = {v}: Hill ζ {} vs Floquet {}",
            h.zeta,
            fl.zeta
        );
        let df = (h.frequency_hz - fl.frequency_hz).abs() / fl.frequency_hz;
        assert!(
            df < FREQUENCY_AGREEMENT,
            "v = {v}: Hill f {} vs Floquet {}",
            h.frequency_hz,
            fl.frequency_hz
        );
        // Started from the Floquet exponent, the root is the same one.
        let start = c64::new(fl.exponent_re, fl.exponent_im);
        let from_fl =
            hill_modes(model, v, gap, HARMONICS, Some(start), w).expect("Hill route")[0].clone();
        assert!(
            (from_fl.exponent_re - h.exponent_re).abs() < 1e-9 * w
                && (from_fl.exponent_im - h.exponent_im).abs() < 1e-9 * w
        );
    }
}

#[test]
fn hill_matches_floquet_two_scm() {
    check_against_floquet(&two_scm(), &[5.0, 10.0, 18.0, 25.0, 40.0, 60.0]);
}

#[test]
fn hill_matches_floquet_one_scm() {
    let model = one_scm();
    check_against_floquet(&model, &[5.0, 20.0, 60.0]);
    // The report: never negative with one SCM.
    for v in [10.0, 40.0] {
        let (gap, w) = equilibrium(&model, v);
        assert!(hill_modes(&model, v, gap, HARMONICS, None, w).expect("Hill route")[0].zeta > 0.0);
    }
}

/// ζ against K at the slowest speed (where the ripple is largest, so convergence slowest).
/// Needed for 1e-6: K = 2 (two SCMs) and K = 4 (one SCM) at 5 m/s; K = 1 from 10 m/s up.
#[test]
fn convergence_in_harmonics() {
    for (model, k_needed) in [(two_scm(), 2), (one_scm(), 4)] {
        let (gap, w) = equilibrium(&model, 5.0);
        let zeta: Vec<f64> = hill_convergence(&model, 5.0, gap, 6, None, w)
            .expect("Hill route")
            .iter()
            .map(|m| m[0].zeta)
            .collect();
        let last = zeta[6];
        // The averaged (K = 0) model misses the ripple coupling by more than the requirement...
        assert!((zeta[0] - last).abs() > 10.0 * ZETA_AGREEMENT);
        // ...which K = k_needed resolves, and the error falls further with K.
        assert!(
            (zeta[k_needed] - last).abs() < ZETA_AGREEMENT,
            "K = {k_needed}: {zeta:?}"
        );
        assert!((zeta[4] - last).abs() < 0.1 * (zeta[0] - last).abs());
        let fl = floquet_heave(&model, 5.0, gap, w);
        assert!(
            (last - fl.zeta).abs() < 1e-8,
            "K = 6: {last} vs Floquet {}",
            fl.zeta
        );
    }
}

/// The adaptive truncation of the curves (K = 2 where its outermost harmonics hold < 1e-5 of
/// the energy, else K = 4) meets the 1e-6 against Floquet over 5-60 m/s for both
/// report cases, and uses both truncations (K = 4 at 5 m/s, K = 2 at 25 m/s and above).
#[test]
fn adaptive_truncation_matches_floquet() {
    for model in [two_scm(), one_scm()] {
        let mut used = Vec::new();
        for v in [5.0, 7.0, 10.0, 15.0, 25.0, 40.0, 60.0] {
            let (gap, w) = equilibrium(&model, v);
            let (modes, k) = hill_modes_adaptive(&model, v, gap, 4, w).expect("Hill route");
            let fl = floquet_heave(&model, v, gap, w);
            assert!(
                (modes[0].zeta - fl.zeta).abs() < ZETA_AGREEMENT,
                "{v} m/s, K = {k}: Hill {} vs Floquet {}",
                modes[0].zeta,
                fl.zeta
            );
            used.push((v, k));
        }
        assert!(
            used.contains(&(5.0, 4)) && used.contains(&(25.0, 2)),
            "{used:?}"
        );
    }
}

/// A truncation too short for the ripple is reported, not returned: at 5 m/s with K = 1 the
/// outermost harmonics hold 1.4e-3 (two SCMs) of the heave energy, above
/// `HILL_TRUNCATION_TOL` = 1e-3; the error names K, the share and the remedy. K = 4 passes.
#[test]
fn truncation_not_converged_is_reported() {
    let model = two_scm();
    let (gap, w) = equilibrium(&model, 5.0);
    let err = hill_modes(&model, 5.0, gap, 1, None, w).expect_err("K = 1 at 5 m/s");
    let msg = err.to_string();
    assert!(
        matches!(err, StabilityError::HillTruncation { harmonics: 1, share, .. } if share > HILL_TRUNCATION_TOL),
        "{msg}"
    );
    assert!(msg.contains("K = 1") && msg.contains("raise K"), "{msg}");
    assert!(hill_modes(&model, 5.0, gap, 4, None, w).is_ok());
    // The adaptive route checks its truncation too when it cannot raise it (k_max = 1).
    assert!(matches!(
        hill_modes_adaptive(&model, 5.0, gap, 1, w),
        Err(StabilityError::HillTruncation { harmonics: 1, .. })
    ));
}

/// At s = 0 and K = 0 the Hill matrix is the static stiffness `-d(mean lift)/dz`, which the
/// equilibrium search computes independently by a central difference (h = 1e-5 m: truncation
/// (h / gap)² ~ 1e-8 relative).
#[test]
fn quasi_static_limit_is_the_lift_stiffness() {
    let model = two_scm();
    for v in [10.0, 40.0] {
        let (gap, w) = equilibrium(&model, v);
        let sys = HillSystem::new(&model, v, gap, 0, HILL_SAMPLES);
        let t0 = sys.matrix(c64::new(0.0, 0.0), 0)[0];
        let k_eq = model.vehicle.mass * w * w;
        assert!(
            (t0.re - k_eq).abs() < 1e-7 * k_eq && t0.im.abs() < 1e-9 * k_eq,
            "v = {v}: T(0) = {t0}, stiffness {k_eq}"
        );
    }
}

/// The ring resolution does not matter: S = 64 and S = 256 give the same roots.
#[test]
fn samples_per_period_do_not_matter() {
    let model = two_scm();
    let (gap, w) = equilibrium(&model, 20.0);
    let root = |s| {
        let sys = HillSystem::new(&model, 20.0, gap, 2, s);
        maglev_damping::stability::hill::find_root(&sys, c64::new(0.0, w), 2).expect("root")
    };
    let (a, b) = (root(HILL_SAMPLES), root(256));
    assert!((a - b).norm() < 1e-10 * w, "{a} vs {b}");
}

/// The agreement table of the module docs: ζ_Hill(K) - ζ_Floquet for K = 0..6.
/// Run with `cargo test --release --test hill -- --ignored --nocapture`.
#[test]
#[ignore = "prints a table"]
fn agreement_table() {
    for (name, model) in [("two SCMs", two_scm()), ("one SCM", one_scm())] {
        println!("{name}");
        for v in [5.0, 10.0, 15.0, 20.0, 25.0, 30.0, 40.0, 60.0] {
            let (gap, w) = equilibrium(&model, v);
            let fl = floquet_heave(&model, v, gap, w);
            let conv = hill_convergence(&model, v, gap, 6, None, w).expect("Hill route");
            let d: Vec<String> = conv
                .iter()
                .map(|m| format!("{:+.1e}", m[0].zeta - fl.zeta))
                .collect();
            println!(
                "v = {v:4}: Floquet ζ = {:+.9}, f = {:.6} Hz; Hill - Floquet, K = 0..6: {}",
                fl.zeta,
                fl.frequency_hz,
                d.join(" ")
            );
        }
    }
}

/// The Hill route from the equilibrium search's last flux profile (64 samples per period,
/// subsampled to 32; what `stability_point` uses) equals the route that computes its own
/// profile at the gap: ζ and frequency to 1e-11 (the two profiles differ by the far-field
/// interpolation error, ~1e-13 of the jets), on and off the profile grid, 5-65 m/s.
#[test]
fn hill_from_the_equilibrium_profile_matches_its_own_profile() {
    use maglev_damping::stability::hill::hill_modes_adaptive_from;
    use maglev_damping::steady::equilibrium::equilibrium_with_profile;
    let mut used = 0;
    for pitch in [1.8, 1.75] {
        let mut case = Case::default_case();
        case.magnets.pole_pitch_m = pitch;
        let model = Maglev::from_case(&case);
        let (lo, hi) = (case.operating.gap_min_m, case.operating.gap_max_m);
        for speed in [5.0, 12.0, 25.0, 65.0] {
            let (eq, profile) = equilibrium_with_profile(&model, speed, lo, hi);
            let Equilibrium::Found { gap, stiffness } = eq else {
                panic!("{eq:?}")
            };
            let Some(profile) = profile else { continue };
            used += 1;
            let omega_ref = (stiffness / model.vehicle.mass).sqrt();
            let (from, k1) =
                hill_modes_adaptive_from(&model, speed, gap, Some(&profile), 4, omega_ref)
                    .expect("Hill from the profile");
            let (own, k2) = hill_modes_adaptive_from(&model, speed, gap, None, 4, omega_ref)
                .expect("Hill, own profile");
            assert_eq!(k1, k2);
            for (a, b) in from.iter().zip(&own) {
                assert!(
                    (a.zeta - b.zeta).abs() < 1e-11,
                    "{pitch} {speed}: {} vs {}",
                    a.zeta,
                    b.zeta
                );
                assert!((a.frequency_hz - b.frequency_hz).abs() < 1e-11 * b.frequency_hz);
            }
        }
    }
    assert!(used >= 4, "the profile served {used} of 8 points");
}

/// Mirror symmetry of the two-row vehicle (left-right symmetric rows and magnets): the Hill
/// matrix couples the symmetric dofs (`z`, `pitch`) with the antisymmetric ones (`y`, `roll`,
/// `yaw`) only at round-off, at every harmonic pair and at real and complex `s`, so `det T`
/// factors into the two groups' determinants (the basis of the mirror split,
/// `stability::hill::mirror`). Measured: cross-group entries ≤ 1.3e-10 against entries up to 9.7e9
/// (ratio 1.4e-20 at K = 2, 30 m/s); the tolerance 1e-14 is round-off of the sums over the
/// rows and bins (~1e-16 per term, ~2600 bins) with margin.
#[test]
fn mirror_symmetric_dofs_do_not_couple_in_the_hill_matrix() {
    const CROSS_COUPLING_TOL: f64 = 1e-14;
    let text = std::fs::read_to_string("cases/two-row-vehicle.toml").expect("case file");
    let case = Case::from_toml_str(&text, "two-row").expect("case");
    let model = Maglev::from_case(&case);
    let (gap, _) = equilibrium(&model, 30.0);
    let k = 2;
    let sys = HillSystem::new(&model, 30.0, gap, k, samples_for(k));
    let nf = sys.n_free();
    let symmetric = |a: usize| matches!(sys.name(a).as_str(), "z" | "pitch");
    assert_eq!(
        (0..nf).filter(|&a| symmetric(a)).count(),
        2,
        "z and pitch free"
    );
    for s in [
        c64::new(-1.0, 10.0),
        c64::new(7.0, 0.0),
        c64::new(-3.0, 40.0),
    ] {
        let t = sys.matrix(s, k);
        let dim = nf * (2 * k + 1);
        let (mut cross, mut within) = (0.0_f64, 0.0_f64);
        for i in 0..dim {
            for j in 0..dim {
                let x = t[i * dim + j].norm();
                if symmetric(i % nf) == symmetric(j % nf) {
                    within = within.max(x);
                } else {
                    cross = cross.max(x);
                }
            }
        }
        assert!(
            cross <= CROSS_COUPLING_TOL * within,
            "s = {s}: cross-group {cross:e} against {within:e}"
        );
    }
}

/// The two-row vehicle's case, `edit`ed.
fn two_row(edit: impl FnOnce(&mut Case)) -> Maglev {
    let text = std::fs::read_to_string("cases/two-row-vehicle.toml").expect("case file");
    let mut case = Case::from_toml_str(&text, "two-row").expect("case");
    edit(&mut case);
    Maglev::from_case(&case)
}

/// Both routes' outcomes at `v`: the mirror groups' and the full matrix's (modes, or the
/// error's message), and whether the groups were split.
fn both_routes(model: &Maglev, v: f64) -> [Result<(Vec<Mode>, usize), String>; 2] {
    use maglev_damping::stability::hill::{hill_modes_adaptive_with, GroupSplit};
    let (gap, w) = equilibrium(model, v);
    [GroupSplit::MirrorGroups, GroupSplit::FullMatrix].map(|split| {
        hill_modes_adaptive_with(model, v, gap, None, (4, split), w).map_err(|e| e.to_string())
    })
}

/// Whether the Hill system of `model` at `v` (K = 4) splits into mirror groups.
fn splits(model: &Maglev, v: f64) -> bool {
    use maglev_damping::stability::hill::mirror_groups;
    let (gap, _) = equilibrium(model, v);
    mirror_groups(&HillSystem::new(model, v, gap, 4, samples_for(4))).is_some()
}

/// The mirror split (each dof's root on its own group's matrix) gives the full matrix's modes:
/// every mode of the two-row vehicle, 5-60 m/s, ζ and the exponent to [`MIRROR_AGREEMENT`],
/// the same truncation. Measured (CLI, 5, 10, 20, 30, 60 m/s): ζ differences ≤ 2.8e-14 and
/// exponents ≤ 4.1e-13 1/s (the secants' round-off: the group's characteristic function is a
/// factor of the full one, so the iterates differ).
///
/// One exception, by construction: at 5 m/s the full route's secant from the roll start
/// reaches the even group's root `-3.02 + 13.99i` (Floquet's heave), in which roll holds no
/// energy (participation 0, flagged ambiguous); on the odd group it cannot, and reaches a real
/// root `-5.23` (roll share 0.5 %). Neither is Floquet's roll (`-3.79 + 20.55i`). A full-route
/// mode whose dof holds less than [`OTHER_GROUP_SHARE`] is skipped (one of the 25).
#[test]
fn mirror_groups_give_the_full_matrix_modes() {
    /// The requirement (the roots themselves converge to ~1e-16 relative).
    const MIRROR_AGREEMENT: f64 = 1e-9;
    /// The full route's root is the other group's: the dof's share is round-off (~1e-20).
    const OTHER_GROUP_SHARE: f64 = 1e-9;
    let model = two_row(|_| ());
    let (mut compared, mut other_group) = (0, 0);
    for v in [5.0, 10.0, 20.0, 30.0, 60.0] {
        assert!(splits(&model, v), "v = {v}: the symmetric vehicle is split");
        let [split, full] = both_routes(&model, v);
        let (Ok((split, k1)), Ok((full, k2))) = (&split, &full) else {
            assert_eq!(split.err(), full.err(), "v = {v}: the same failure");
            continue;
        };
        assert_eq!(k1, k2, "v = {v}: truncation");
        assert_eq!(split.len(), 5);
        for (a, b) in split.iter().zip(full) {
            assert_eq!(a.dof, b.dof);
            if b.participation < OTHER_GROUP_SHARE {
                other_group += 1;
                continue;
            }
            let ds = c64::new(a.exponent_re - b.exponent_re, a.exponent_im - b.exponent_im);
            let s = c64::new(b.exponent_re, b.exponent_im);
            assert!(
                (a.zeta - b.zeta).abs() < MIRROR_AGREEMENT
                    && ds.norm() < MIRROR_AGREEMENT * s.norm().max(1.0),
                "v = {v}, {}: ζ {} vs {}, s differs by {ds}",
                a.dof,
                a.zeta,
                b.zeta
            );
            assert_eq!(
                (a.static_instability, a.parametric_resonance),
                (b.static_instability, b.parametric_resonance)
            );
            compared += 1;
        }
    }
    assert!(
        compared >= 24 && other_group <= 1,
        "{compared} modes compared, {other_group} other-group roots skipped"
    );
}

/// An asymmetric two-row vehicle is not split (the fall-back: the full matrix), and its modes
/// are the full route's: a centre of mass 0.1 m off `y = 0` (the mass matrix couples `z` and
/// `roll`), and the right rows of magnets and coils at `y = 1.2 m` (the rows' flux
/// derivatives no longer cancel).
#[test]
fn an_asymmetric_vehicle_falls_back_to_the_full_matrix() {
    let off_centre = two_row(|c| c.vehicle.center_of_mass_m = [0.0, 0.1, 0.0]);
    let one_side_wider = two_row(|c| {
        c.magnets.rows_y_m = vec![-1.0, 1.2];
        c.guideway.rows_y_m = vec![-1.0, 1.2];
    });
    for (name, model) in [("off-centre", off_centre), ("wider", one_side_wider)] {
        let v = 30.0;
        assert!(!splits(&model, v), "{name}: not split");
        let [split, full] = both_routes(&model, v);
        assert_eq!(split, full, "{name}: the full route's result");
    }
}

/// The mirror groups' systems of the two-row vehicle: each sums one coil row counted twice (the
/// mirror rows merged), and its matrix is the full matrix's principal submatrix on the group
/// to [`GROUP_MATRIX_TOL`] of its largest entry, at real and complex `s`.
#[test]
fn mirror_groups_sum_one_row_and_keep_the_full_entries() {
    use maglev_damping::stability::hill::mirror_groups;
    /// `ROW_MIRROR_TOL` (1e-12) of the merged terms, against the largest entry, with margin.
    const GROUP_MATRIX_TOL: f64 = 1e-11;
    let model = two_row(|_| ());
    let (gap, _) = equilibrium(&model, 30.0);
    let k = 2;
    let sys = HillSystem::new(&model, 30.0, gap, k, samples_for(k));
    let (nf, dim) = (sys.n_free(), sys.n_free() * (2 * k + 1));
    assert_eq!(sys.coil_rows(), 2);
    let groups = mirror_groups(&sys).expect("the symmetric vehicle splits");
    for group in &groups {
        let part = sys.restricted(group);
        assert_eq!(part.coil_rows(), 1, "the mirror rows are merged");
        let ng = group.len();
        for s in [c64::new(-1.0, 10.0), c64::new(7.0, 0.0)] {
            let (t, tg) = (sys.matrix(s, k), part.matrix(s, k));
            let full_index = |i: usize| (i / ng) * nf + group[i % ng];
            let largest = tg.iter().fold(0.0_f64, |m, x| m.max(x.norm()));
            let dg = ng * (2 * k + 1);
            for i in 0..dg {
                for j in 0..dg {
                    let d = (tg[i * dg + j] - t[full_index(i) * dim + full_index(j)]).norm();
                    assert!(
                        d <= GROUP_MATRIX_TOL * largest,
                        "{group:?} s = {s}: entry ({i}, {j}) differs by {d:e} of {largest:e}"
                    );
                }
            }
        }
    }
}
