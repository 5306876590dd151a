//! Six degrees of freedom (issue 6): several coil and magnet rows, lateral and rotational modes,
//! symmetry decoupling, moments against the co-energy, time domain against Floquet, energy
//! balance with every dof free.
//!
//! The vehicle is `cases/two-row-vehicle.toml`: two rows (y = ±1 m) of the report's two magnets
//! over two rows of the report's coils, 12 000 kg, principal inertia (6760, 17000, 21760) kg m².

use maglev_damping::case::Case;
use maglev_damping::geometry::{Dof, Pose};
use maglev_damping::inductance::JetOrder;
use maglev_damping::model::Maglev;
use maglev_damping::stability::curve::{stability_point, Method, Outcome, StabilityPoint};
use maglev_damping::stability::modes::Mode;
use maglev_damping::steady::{equilibrium_gap, steady_spectral};
use maglev_damping::timedomain::{damping_estimate_of, reference_trim, simulate, SimSpec};

const TWO_ROW: &str = include_str!("../cases/two-row-vehicle.toml");
const GAPS: (f64, f64) = (0.05, 0.5);

fn two_row(free: &[&str]) -> Maglev {
    let mut case = Case::from_toml_str(TWO_ROW, "two-row-vehicle").unwrap();
    case.vehicle.free_dofs = free.iter().map(|s| s.to_string()).collect();
    case.validate().unwrap();
    Maglev::from_case(&case)
}

fn modes(p: &StabilityPoint) -> &[Mode] {
    match &p.outcome {
        Outcome::Modes { modes } => modes,
        other => panic!("no modes at {} m/s: {other:?}", p.speed_m_s),
    }
}

fn mode<'a>(p: &'a StabilityPoint, dof: &str) -> &'a Mode {
    modes(p).iter().find(|m| m.dof == dof).unwrap()
}

/// Rows far apart (±50 m; the cross flux of a magnet 100 m away is ~(0.15/100)³ ≈ 3e-9 of
/// its own) are two copies of the report vehicle: twice the lift at the same gap, the same
/// equilibrium gap and the same heave damping. Checks that forces and the linearisation sum
/// over rows.
#[test]
fn far_apart_rows_are_two_report_vehicles() {
    let single = Maglev::from_case(&Case::default_case());
    let mut case = Case::default_case();
    case.guideway.rows_y_m = vec![-50.0, 50.0];
    case.magnets.rows_y_m = vec![-50.0, 50.0];
    case.vehicle.mass_kg *= 2.0;
    case.validate().unwrap();
    let double = Maglev::from_case(&case);
    let (s1, s2) = (
        steady_spectral(&single, 10.0, 0.2),
        steady_spectral(&double, 10.0, 0.2),
    );
    // Tolerance 1e-7: the cross flux (3e-9) with margin.
    assert!((s2.mean_lift() / s1.mean_lift() - 2.0).abs() < 1e-7);
    assert!((s2.mean_drag() / s1.mean_drag() - 2.0).abs() < 1e-7);
    let (g1, g2) = (
        equilibrium_gap(&single, 10.0, GAPS.0, GAPS.1)
            .gap()
            .unwrap(),
        equilibrium_gap(&double, 10.0, GAPS.0, GAPS.1)
            .gap()
            .unwrap(),
    );
    assert!((g1 - g2).abs() < 1e-8, "gap {g1} vs {g2}");
    let (p1, p2) = (
        stability_point(&single, 10.0, GAPS, Method::Floquet),
        stability_point(&double, 10.0, GAPS, Method::Floquet),
    );
    let (z1, z2) = (mode(&p1, "z").zeta, mode(&p2, "z").zeta);
    assert!((z1 - z2).abs() < 1e-7, "heave zeta {z1} vs {z2}");
}

/// Left-right symmetry: heave and pitch decouple from sway, roll and yaw. The modes of the
/// vertical plane computed with every dof free equal those computed with only z and pitch free,
/// and roll equals roll with only the lateral dofs free, to round-off (1e-8 in ζ and Hz: the
/// monodromy tolerance is 1e-10). Sway and yaw are statically unstable: a flat coil as wide as
/// the magnet links the most flux when aligned, so the repulsive energy falls with a lateral
/// offset (negative lateral stiffness); the report's single row cannot show this.
#[test]
fn left_right_symmetry_decouples_vertical_and_lateral_modes() {
    let v = 10.0;
    let all = stability_point(
        &two_row(&["y", "z", "roll", "pitch", "yaw"]),
        v,
        GAPS,
        Method::Floquet,
    );
    let vertical = stability_point(&two_row(&["z", "pitch"]), v, GAPS, Method::Floquet);
    let lateral = stability_point(&two_row(&["y", "roll", "yaw"]), v, GAPS, Method::Floquet);
    for (dof, part) in [("z", &vertical), ("pitch", &vertical), ("roll", &lateral)] {
        let (a, b) = (mode(&all, dof), mode(part, dof));
        assert!(
            (a.zeta - b.zeta).abs() < 1e-8 && (a.frequency_hz - b.frequency_hz).abs() < 1e-8,
            "{dof}: all dofs {a:?} vs subset {b:?}"
        );
        // The vertical modes hold no lateral energy and vice versa (round-off).
        let foreign: f64 = a
            .shares
            .iter()
            .filter(|s| ["z", "pitch"].contains(&s.dof.as_str()) != ["z", "pitch"].contains(&dof))
            .map(|s| s.share)
            .sum();
        assert!(foreign < 1e-10, "{dof}: foreign share {foreign}");
        assert!(
            a.zeta > 0.0 && !a.static_instability,
            "{dof} at 10 m/s: {a:?}"
        );
    }
    for dof in ["y", "yaw"] {
        let m = mode(&all, dof);
        assert!(m.static_instability && m.zeta == -1.0, "{dof}: {m:?}");
        assert!(
            !m.ambiguous,
            "{dof}: a saddle is not an ambiguous identification"
        );
    }
    // The Liouville check of the 5-dof monodromy (LIOUVILLE_TOL 1e-3; measured ~1e-9).
    let res = all.liouville_residual.unwrap();
    assert!(res.abs() < 1e-7, "Liouville residual {res:e}");
}

/// Fore-aft: the vehicle is symmetric front to back, but the motion is not (the rear magnets
/// run in the currents the front ones leave), so heave and pitch do couple, as expected:
/// the steady pitch moment is non-zero (held by the trim) and the heave mode carries pitch
/// energy. The lateral force, roll and yaw moments vanish by left-right symmetry.
#[test]
fn fore_aft_motion_couples_heave_and_pitch() {
    let model = two_row(&["z", "pitch"]);
    let gap = equilibrium_gap(&model, 10.0, GAPS.0, GAPS.1).gap().unwrap();
    let lin = maglev_damping::stability::linear::LinearModel::new(&model, 10.0, gap);
    let q = lin.mean_forces;
    let lift = q[Dof::Z.index()];
    assert!((lift - model.vehicle.weight()).abs() < 1e-6 * lift);
    // Round-off: 1e-12 of the lift.
    assert!(q[Dof::Y.index()].abs() < 1e-12 * lift, "lateral {}", q[1]);
    // The pitch moment: lift difference front/rear times the 0.9 m arm, a few kN m.
    let pitch = q[Dof::Pitch.index()];
    assert!(pitch.abs() > 1e-3 * lift * 0.9, "pitch moment {pitch}");
    let p = stability_point(&model, 10.0, GAPS, Method::Floquet);
    let heave = mode(&p, "z");
    let pitch_share = heave
        .shares
        .iter()
        .find(|s| s.dof == "pitch")
        .unwrap()
        .share;
    assert!(pitch_share > 1e-6, "pitch share in heave {pitch_share}");
    let alone = stability_point(&two_row(&["z"]), 10.0, GAPS, Method::Floquet);
    let dz = (mode(&alone, "z").zeta - heave.zeta).abs();
    assert!(
        dz > 1e-6,
        "heave ζ does not move when pitch is freed: {dz:e}"
    );
}

/// Generalised forces `Q_a = Σ_k i_k ∂Ψ_k/∂q_a` are the pose derivatives of the co-energy
/// `W(q) = Σ_k i_k Ψ_k(q)` at fixed currents: compared with central differences (h = 1e-6 m or
/// rad; truncation ~h² |W'''| and round-off ~1e-16 |W| / h, together < 1e-8 of the largest
/// force) at a displaced, rotated pose, over coils of both rows.
#[test]
fn moments_are_derivatives_of_the_co_energy() {
    let model = two_row(&["y", "z", "roll", "pitch", "yaw"]);
    let pose = Pose {
        q: [0.13, 0.012, 0.16, 0.011, -0.017, 0.009],
    };
    let coils: Vec<_> = model
        .rows()
        .iter()
        .flat_map(|r| (-8..=8).map(move |j| r.guideway.coil_at(j)))
        .collect();
    let currents: Vec<f64> = (0..coils.len())
        .map(|k| 1e4 * ((k as f64 * 0.7).sin() + 0.3))
        .collect();
    let co_energy = |q: &Pose| -> f64 {
        coils
            .iter()
            .zip(&currents)
            .map(|(c, i)| i * model.flux_jet(c, q, &[], JetOrder::Value).value)
            .sum()
    };
    let mut analytic = [0.0; 6];
    for (c, i) in coils.iter().zip(&currents) {
        let jet = model.flux_jet(c, &pose, &Dof::ALL, JetOrder::Gradient);
        for (acc, g) in analytic.iter_mut().zip(jet.grad) {
            *acc += i * g;
        }
    }
    let scale = analytic.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
    let h = 1e-6;
    for (a, want) in analytic.iter().enumerate() {
        let (mut plus, mut minus) = (pose, pose);
        plus.q[a] += h;
        minus.q[a] -= h;
        let fd = (co_energy(&plus) - co_energy(&minus)) / (2.0 * h);
        assert!(
            (fd - want).abs() < 1e-8 * scale,
            "{:?}: analytic {want} vs difference {fd}",
            Dof::ALL[a]
        );
    }
}

/// Time domain against Floquet for the pitch mode and the roll mode (a lateral-plane mode) at
/// `speed`: z, roll and pitch free (sway and yaw are statically unstable and would swamp a
/// run; the symmetry test shows roll does not depend on them), trim from the reference
/// attitude, 2 mrad initial roll and pitch, 3 s, integrator rtol 1e-8 (the rotations take the
/// dual-number flux jets: ~1 s per coil period at 1e-10). Measured: roll agrees to 1e-5 in ζ;
/// pitch to 1e-3 (10 m/s) and 3e-4 (15 m/s): heave and pitch are coupled (fore-aft test), so
/// the pitch angle holds two damped modes (1.4 and 1.7 Hz) and a one-mode fit of 3 s is off by
/// about 1e-3 (its first/second-half spread is 6e-3-1.5e-2). Tolerances: 2e-3 in ζ, 1 % in
/// frequency. The energy balance closes to 1e-6 of the dissipated energy at rtol 1e-8.
fn time_domain_matches_floquet(speed: f64) {
    let model = two_row(&["z", "roll", "pitch"]);
    let p = stability_point(&model, speed, GAPS, Method::Floquet);
    let gap = p.gap_m.unwrap();
    let mut spec = SimSpec::new(&model, speed, gap, 3.0);
    spec.trim = reference_trim(&model, speed, gap);
    spec.initial_offset[Dof::Roll.index()] = 2e-3;
    spec.initial_offset[Dof::Pitch.index()] = 2e-3;
    spec.rtol = 1e-8;
    let run = simulate(&model, &spec, &mut |_, _| {}).unwrap();
    let res = run.energy.relative_residual();
    assert!(res.abs() < 1e-6, "energy residual {res:e}");
    for dof in [Dof::Pitch, Dof::Roll] {
        let fl = mode(&p, dof.name());
        let td = damping_estimate_of(&model, &run, dof).unwrap();
        eprintln!(
            "{speed} m/s {}: Floquet ζ {:.5} {:.4} Hz, time domain ζ {:.5} {:.4} Hz (spread {:.1e})",
            dof.name(),
            fl.zeta,
            fl.frequency_hz,
            td.zeta,
            td.frequency_hz,
            td.half_spread
        );
        assert!((fl.zeta - td.zeta).abs() < 2e-3, "{dof:?} at {speed}");
        assert!((fl.frequency_hz / td.frequency_hz - 1.0).abs() < 1e-2);
    }
}

#[test]
fn time_domain_matches_floquet_at_10_m_s() {
    time_domain_matches_floquet(10.0);
}

#[test]
fn time_domain_matches_floquet_at_15_m_s() {
    time_domain_matches_floquet(15.0);
}

/// Every dof but x free, all displaced: the energy balance of the run still closes (1e-8 of
/// the dissipated energy at rtol 1e-10), sway and yaw included.
#[test]
fn energy_balance_closes_with_every_dof_free() {
    let model = two_row(&["y", "z", "roll", "pitch", "yaw"]);
    let gap = equilibrium_gap(&model, 10.0, GAPS.0, GAPS.1).gap().unwrap();
    let mut spec = SimSpec::new(&model, 10.0, gap + 0.003, 0.3);
    spec.trim = reference_trim(&model, 10.0, gap);
    spec.initial_offset = [0.0, 2e-3, 0.0, 1e-3, -1e-3, 1e-3];
    let run = simulate(&model, &spec, &mut |_, _| {}).unwrap();
    let res = run.energy.relative_residual();
    assert!(res.abs() < 1e-8, "energy residual {res:e}");
    // Something moved in every dof (the balance is not trivially closed).
    let last = run.samples.last().unwrap();
    for d in [Dof::Y, Dof::Roll, Dof::Pitch, Dof::Yaw] {
        assert!(last.qd[d.index()].abs() > 0.0, "{d:?} did not move");
    }
}

/// The Hill route on several coil rows (the rows' `G(s)` and `K` summed) and with a
/// centre-of-mass offset (the full mass matrix and the gravity stiffness of
/// [`maglev_damping::effects::Mechanics`] on the central block): every mode agrees with the
/// Floquet route to the routes' agreement (`ROUTE_AGREEMENT` = 1e-6; measured ≤ 5e-9 at
/// 10 m/s, where the adaptive Hill truncation is K = 2 with a cut share ≤ 1e-5), including
/// the statically unstable sway of the unguided vehicle (real exponent, ζ = -1). The
/// command line accepts `--method both` on such cases (exit 0).
#[test]
fn hill_route_handles_several_rows_and_an_offset_centre_of_mass() {
    use maglev_damping::stability::curve::ROUTE_AGREEMENT;
    let agree = |model: &Maglev, what: &str| {
        let f = stability_point(model, 10.0, GAPS, Method::Floquet);
        let h = stability_point(model, 10.0, GAPS, Method::Hill);
        for m in modes(&f) {
            let mh = mode(&h, &m.dof);
            assert!(
                (m.zeta - mh.zeta).abs() < ROUTE_AGREEMENT,
                "{what}, {}: Floquet ζ = {}, Hill ζ = {}",
                m.dof,
                m.zeta,
                mh.zeta
            );
            assert!((m.frequency_hz - mh.frequency_hz).abs() < 1e-6 * m.frequency_hz.max(1.0));
        }
        f
    };
    let f = agree(&two_row(&["y", "z"]), "two rows, sway and heave");
    assert_eq!(
        mode(&f, "y").zeta,
        -1.0,
        "the unguided vehicle is unstable in sway"
    );
    let mut case = Case::from_toml_str(TWO_ROW, "two-row-vehicle").unwrap();
    case.vehicle.center_of_mass_m = [0.1, 0.0, 0.4];
    case.vehicle.free_dofs = vec!["z".into(), "pitch".into()];
    case.validate().unwrap();
    agree(&Maglev::from_case(&case), "centre of mass offset");

    let dir = tempfile::tempdir().unwrap();
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_maglev-damping"))
        .args([
            "stability",
            "cases/two-row-vehicle.toml",
            "--method",
            "both",
        ])
        .args(["--speeds", "30", "--json", "--out"])
        .arg(dir.path().join("o"))
        .output()
        .unwrap();
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let json: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(
        json["route_differences"].as_array().map(|a| a.len()),
        Some(0),
        "{json}"
    );
}

/// A centre of mass 0.4 m above the magnet plane (and off-centre by 0.1 m, 0.05 m): the
/// kinetic energy couples translations and rotations and gravity becomes an inverted pendulum
/// in roll and pitch (`K^g = m g c_z`). The time domain (exact gravity potential, constant
/// mass matrix) and Floquet (linearised) agree for roll at 10 m/s (z and roll free; measured
/// 5e-5; tolerance 1e-3 as for the other time-domain comparisons), the roll frequency falls
/// as the quasi-static estimate says (inertia grows by m c_z², stiffness falls by m g c_z:
/// ω² ratio 0.755 measured, 0.753 estimated), and the
/// energy balance still closes with every dof free (1e-8 at rtol 1e-10).
#[test]
fn centre_of_mass_offset_couples_and_destabilises_as_expected() {
    let with_com = |free: &[&str], c: [f64; 3]| {
        let mut case = Case::from_toml_str(TWO_ROW, "two-row-vehicle").unwrap();
        case.vehicle.free_dofs = free.iter().map(|s| s.to_string()).collect();
        case.vehicle.center_of_mass_m = c;
        case.validate().unwrap();
        Maglev::from_case(&case)
    };
    let high = [0.0, 0.0, 0.4];
    let model = with_com(&["z", "roll"], high);
    let v = 10.0;
    let p = stability_point(&model, v, GAPS, Method::Floquet);
    let roll = mode(&p, "roll").clone();
    let centred = stability_point(&two_row(&["z", "roll"]), v, GAPS, Method::Floquet);
    let roll0 = mode(&centred, "roll");
    // Quasi-static roll: ω² = (k - m g c_z) / (J + m c_z²) with k = J ω0² from the centred
    // case; the magnetic stiffness depends a little on the frequency (2.3 → 2.0 Hz), so 1 %.
    let (m, j, cz) = (model.vehicle.mass, model.vehicle.inertia[0], high[2]);
    let k = j * (2.0 * std::f64::consts::PI * roll0.frequency_hz).powi(2);
    let predicted = (k - m * model.vehicle.gravity * cz) / (j + m * cz * cz) / (k / j);
    let measured = (roll.frequency_hz / roll0.frequency_hz).powi(2);
    assert!(
        (measured / predicted - 1.0).abs() < 1e-2,
        "ω² ratio {measured} vs quasi-static {predicted}"
    );
    let gap = p.gap_m.unwrap();
    let mut spec = SimSpec::new(&model, v, gap, 2.5);
    spec.trim = reference_trim(&model, v, gap);
    spec.initial_offset[Dof::Roll.index()] = 2e-3;
    spec.rtol = 1e-8;
    let run = simulate(&model, &spec, &mut |_, _| {}).unwrap();
    let td = damping_estimate_of(&model, &run, Dof::Roll).unwrap();
    eprintln!(
        "roll with c_z = 0.4 m: Floquet ζ {:.6} {:.4} Hz, time domain ζ {:.6} {:.4} Hz; centred {:.6} {:.4} Hz",
        roll.zeta, roll.frequency_hz, td.zeta, td.frequency_hz, roll0.zeta, roll0.frequency_hz
    );
    assert!((roll.zeta - td.zeta).abs() < 1e-3);
    assert!((roll.frequency_hz / td.frequency_hz - 1.0).abs() < 1e-2);

    let all = with_com(&["y", "z", "roll", "pitch", "yaw"], [0.1, 0.05, 0.4]);
    let mut spec = SimSpec::new(&all, v, gap + 0.003, 0.3);
    spec.trim = reference_trim(&all, v, gap);
    spec.initial_offset = [0.0, 2e-3, 0.0, 1e-3, -1e-3, 1e-3];
    let run = simulate(&all, &spec, &mut |_, _| {}).unwrap();
    let res = run.energy.relative_residual();
    assert!(res.abs() < 1e-8, "energy residual {res:e}");
}
