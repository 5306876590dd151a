//! The Hill route on a coil network's mesh currents (issue 18: "Floquet = Hill to 1e-6 where
//! Hill applies"): against the Floquet route on the three shipped network cases, heave alone
//! and all five dofs; the mirror groups against the full matrix; the flat one-loop unit
//! through the network path against the flat Hill route; `stability --method hill` on a
//! network case.

use maglev_damping::case::Case;
use maglev_damping::model::Maglev;
use maglev_damping::network::equilibrium::height_equilibrium;
use maglev_damping::network::from_case::network_model;
use maglev_damping::network::steady::NetworkModel;
use maglev_damping::stability::curve::{
    network_stability_point_by, Method, Outcome, StabilityPoint, HILL_HARMONICS, ROUTE_AGREEMENT,
};
use maglev_damping::stability::hill::{
    hill_modes_adaptive, mirror_groups, network_hill_modes_adaptive, samples_for, GroupSplit,
    HillSystem,
};
use maglev_damping::stability::modes::Mode;
use maglev_damping::steady::equilibrium::equilibrium_with_profile;
use maglev_damping::steady::Equilibrium;
use std::path::Path;

const NETWORK_CASES: [&str; 3] = [
    "figure-eight-sidewall.toml",
    "figure-eight-cross-connected.toml",
    "scmaglev-like.toml",
];

fn case(name: &str) -> Case {
    Case::from_path(
        &Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("cases")
            .join(name),
    )
    .unwrap()
}

fn with_dofs(name: &str, dofs: &[&str]) -> Case {
    let mut c = case(name);
    c.vehicle.free_dofs = dofs.iter().map(|d| d.to_string()).collect();
    c
}

fn net_of(case: &Case) -> NetworkModel {
    network_model(case).unwrap().unwrap()
}

fn modes(p: &StabilityPoint) -> &[Mode] {
    match &p.outcome {
        Outcome::Modes { modes } => modes,
        other => panic!("{} m/s by {:?}: {other:?}", p.speed_m_s, p.method),
    }
}

/// The largest `|ζ_Floquet - ζ_Hill|` over the dofs of `c` at `speeds`, each route at its own
/// equilibrium search (the same height: the search is deterministic). A statically unstable
/// mode (`ζ = -1` by both routes: a real exponent) is compared by its exponent, relative.
fn route_difference(c: &Case, speeds: &[f64]) -> f64 {
    let (model, net) = (Maglev::from_case(c), net_of(c));
    let range = (c.operating.gap_min_m, c.operating.gap_max_m);
    let mut worst = 0.0_f64;
    for &v in speeds {
        let f = network_stability_point_by(&model, &net, v, range, Method::Floquet);
        let h = network_stability_point_by(&model, &net, v, range, Method::Hill);
        assert_eq!(
            f.gap_m, h.gap_m,
            "{} {v} m/s: one equilibrium height",
            c.name
        );
        for (mf, mh) in modes(&f).iter().zip(modes(&h)) {
            assert_eq!(mf.dof, mh.dof);
            let d = if mf.zeta == -1.0 && mh.zeta == -1.0 {
                (mf.exponent_re - mh.exponent_re).abs() / mf.exponent_re.abs()
            } else {
                (mf.zeta - mh.zeta).abs()
            };
            eprintln!(
                "{} {v} m/s {}: ζ Floquet {:.12e}, Hill {:.12e}, difference {d:.2e}",
                c.name, mf.dof, mf.zeta, mh.zeta
            );
            assert!(d <= ROUTE_AGREEMENT, "{} {v} m/s {}: {d:e}", c.name, mf.dof);
            worst = worst.max(d);
        }
    }
    worst
}

/// Heave alone on the three network cases at 10, 30, 60, 100 and 139 m/s: the routes agree to
/// the issue's [`ROUTE_AGREEMENT`] (1e-6 in ζ); measured 5.4e-11 at most (figure-eight
/// sidewall, 10 m/s), 5e-12 from 30 m/s up (the window tolerance, 1e-9, moves each route's ζ
/// by ~1e-10 at most, as on the coil rows, `tests/hill.rs`).
#[test]
fn hill_equals_floquet_on_network_heave() {
    let speeds = [10.0, 30.0, 60.0, 100.0, 139.0];
    let worst = NETWORK_CASES
        .iter()
        .map(|name| route_difference(&with_dofs(name, &["z"]), &speeds))
        .fold(0.0, f64::max);
    eprintln!("heave: largest difference {worst:.2e}");
}

/// The `[suspension]` block of `cases/argonne-two-scm-bogie.toml` (a car body on the bogie).
const SUSPENSION: &str = "\n[suspension]\nbody_mass_kg = 4000.0\nbody_free_dofs = [\"z\"]\nbetween = [\"bogie\", \"body\"]\nelements_x_m = [-1.8, 1.8]\nbogie_point_z_m = 0.3\nbody_point_z_m = -1.0\nspring_n_m = [1.0e5, 1.0e5, 78957.0]\ndamper_n_s_m = [1.0e4, 1.0e4, 6283.0]\n";

/// A car body on the network bogie (scmaglev-like, heave, the suspension of
/// `argonne-two-scm-bogie.toml`) at 30 and 139 m/s: `bogie.z` and `body.z` agree to
/// [`ROUTE_AGREEMENT`]; measured 2.5e-12 at most.
#[test]
fn hill_equals_floquet_on_a_network_with_a_car_body() {
    let text = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("cases/scmaglev-like.toml"),
    )
    .unwrap()
    .replace(
        "free_dofs = [\"y\", \"z\", \"roll\", \"pitch\", \"yaw\"]",
        "free_dofs = [\"z\"]",
    ) + SUSPENSION;
    let c = Case::from_toml_str(&text, "scmaglev-like with a car body").unwrap();
    let worst = route_difference(&c, &[30.0, 139.0]);
    eprintln!("car body: largest difference {worst:.2e}");
}

/// The five dofs of the shipped network cases at 60 and 139 m/s (sway, roll and yaw coupled
/// through the sidewall coils; without the cross-connection the sway is statically unstable,
/// `ζ = -1` by both routes): agreement to [`ROUTE_AGREEMENT`]; measured 9e-11 at most
/// (yaw, cross-connected, 139 m/s).
#[test]
fn hill_equals_floquet_on_network_five_dofs() {
    let worst = NETWORK_CASES
        .iter()
        .map(|name| route_difference(&case(name), &[60.0, 139.0]))
        .fold(0.0, f64::max);
    eprintln!("five dofs: largest difference {worst:.2e}");
}

/// Mirror groups of the Hill matrix: a network case symmetric about `y = 0` splits into the
/// even (`z`, `pitch`) and odd (`y`, `roll`, `yaw`) groups, and the roots on the groups'
/// matrices are those of the full matrix to [`MIRROR_ROOTS`].
#[test]
fn network_mirror_groups_give_the_full_matrix_modes() {
    let c = case("figure-eight-cross-connected.toml");
    let (model, net) = (Maglev::from_case(&c), net_of(&c));
    let w = model.vehicle.total_weight();
    let range = (c.operating.gap_min_m, c.operating.gap_max_m);
    let (z, k) = height_equilibrium(&net, 139.0, 0.0, w, range)
        .height_and_stiffness(w)
        .unwrap();
    let omega = (k / model.vehicle.mass).sqrt();
    let sys = HillSystem::network(&model, &net, 139.0, z, (4, samples_for(4)));
    let groups = mirror_groups(&sys).expect("a case symmetric about y = 0 splits");
    assert_eq!(groups, [vec![1, 3], vec![0, 2, 4]]);
    let by = |split| {
        network_hill_modes_adaptive(&model, &net, (139.0, z), (HILL_HARMONICS, split), omega)
            .unwrap()
    };
    let (split, full) = (by(GroupSplit::MirrorGroups), by(GroupSplit::FullMatrix));
    assert_eq!(split.1, full.1, "one truncation");
    for (a, b) in split.0.iter().zip(&full.0) {
        let d = (a.zeta - b.zeta).abs();
        eprintln!(
            "{}: ζ groups {:.12e}, full {:.12e}, {d:.1e}",
            a.dof, a.zeta, b.zeta
        );
        assert!(d < MIRROR_ROOTS, "{}: {d:e}", a.dof);
    }
}

/// Roots on the mirror groups against the full matrix: both converge to the secant's
/// `ROOT_TOL` (1e-10 relative), so ζ agrees to that order.
const MIRROR_ROOTS: f64 = 1e-9;

/// The flat one-loop unit through the network path against the flat Hill route. The same
/// equations; the jets by the general dual-number kernel instead of the closed forms (1e-13
/// relative, tests/network.rs), the steady currents by the mesh ring, the coupling sums on
/// the steady state's ring instead of the window ring (equal to round-off and to the bins
/// dropped by the spectrum cutoff, module docs of `stability::hill::spectra`).
const FLAT_AGREEMENT: f64 = 1e-12;

/// Today's flat coil as a one-loop unit: ζ of heave by the network Hill route equals the flat
/// Hill route's at 10, 18 and 25 m/s to [`FLAT_AGREEMENT`] (measured 3.5e-17 at most).
#[test]
fn flat_one_loop_unit_gives_the_flat_hill_zeta() {
    let c = case("argonne-two-scm.toml");
    let model = Maglev::from_case(&c);
    let net = NetworkModel::flat(&c).unwrap();
    for v in [10.0, 18.0, 25.0] {
        let (eq, _) = equilibrium_with_profile(&model, v, 0.05, 0.4);
        let Equilibrium::Found { gap, stiffness } = eq else {
            panic!("no equilibrium at {v}")
        };
        let omega = (stiffness / model.vehicle.mass).sqrt();
        let (flat, kf) = hill_modes_adaptive(&model, v, gap, HILL_HARMONICS, omega).unwrap();
        let ladder = (HILL_HARMONICS, GroupSplit::MirrorGroups);
        let (mesh, km) =
            network_hill_modes_adaptive(&model, &net, (v, gap), ladder, omega).unwrap();
        let (zf, zm) = (flat[0].zeta, mesh[0].zeta);
        eprintln!(
            "{v} m/s: ζ flat {zf:.14e} (K = {kf}), network {zm:.14e} (K = {km}), difference {:.2e}",
            (zf - zm).abs()
        );
        assert_eq!(kf, km, "{v} m/s: one truncation");
        assert!((zf - zm).abs() < FLAT_AGREEMENT, "{v} m/s: {zf} vs {zm}");
    }
}

/// `stability --method hill` on a network case (five dofs, 139 m/s) exits 0 and writes Hill
/// points with every dof's mode.
#[test]
fn stability_by_hill_on_a_network_runs() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("st");
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_maglev-damping"))
        .arg("stability")
        .arg(Path::new(env!("CARGO_MANIFEST_DIR")).join("cases/figure-eight-cross-connected.toml"))
        .args(["--speeds", "139", "--method", "hill", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let json: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("stability.json")).unwrap()).unwrap();
    let points = json["points"].as_array().unwrap();
    assert_eq!(points.len(), 1);
    assert_eq!(points[0]["method"], "hill");
    assert_eq!(
        points[0]["modes"].as_array().map(Vec::len),
        Some(5),
        "{json}"
    );
}

/// What the routes still do not compute on a network is refused by name (exit 2, nothing
/// written): a free surge (`propulsion.model = "constant_thrust"`) by `stability --method hill`
/// and by `map --method hill`.
#[test]
fn a_free_surge_on_a_network_is_refused_by_name() {
    let dir = tempfile::tempdir().unwrap();
    let text = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("cases/scmaglev-like.toml"),
    )
    .unwrap()
        + "\n[propulsion]\nmodel = \"constant_thrust\"\n";
    let path = dir.path().join("surge.toml");
    std::fs::write(&path, text).unwrap();
    for command in [
        vec!["stability", "--speeds", "139", "--method", "hill"],
        vec![
            "map",
            "--speeds",
            "139",
            "--vary",
            "magnets.mmf_a=650e3,700e3",
            "--method",
            "hill",
        ],
    ] {
        let out = dir.path().join(command[0]);
        let o = std::process::Command::new(env!("CARGO_BIN_EXE_maglev-damping"))
            .arg(command[0])
            .arg(&path)
            .args(&command[1..])
            .arg("--out")
            .arg(&out)
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{command:?}: {err}");
        assert!(
            err.contains("propulsion.model = \"constant_thrust\"") && err.contains("[network]"),
            "{err}"
        );
        assert!(!out.exists());
    }
}

/// A guideway not symmetric about `y = 0` (the right wall's figure-eight raised by 2 cm on the
/// cross-connected case): the mirror groups do not apply (checked on the assembled matrix), the
/// roots are searched on the full matrix, and the routes still agree to [`ROUTE_AGREEMENT`] at
/// 139 m/s (measured 6.8e-11, yaw).
#[test]
fn an_asymmetric_network_falls_back_to_the_full_matrix() {
    let text = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("cases/figure-eight-cross-connected.toml"),
    )
    .unwrap()
    .replace(
        "center_m = [0.0, 1.5, 0.505]",
        "center_m = [0.0, 1.5, 0.525]",
    )
    .replace(
        "center_m = [0.0, 1.5, 0.095]",
        "center_m = [0.0, 1.5, 0.115]",
    );
    let c = Case::from_toml_str(&text, "asymmetric cross-connected").unwrap();
    let (model, net) = (Maglev::from_case(&c), net_of(&c));
    let w = model.vehicle.total_weight();
    let range = (c.operating.gap_min_m, c.operating.gap_max_m);
    let (z, _) = height_equilibrium(&net, 139.0, 0.0, w, range)
        .height_and_stiffness(w)
        .unwrap();
    let sys = HillSystem::network(&model, &net, 139.0, z, (4, samples_for(4)));
    assert!(
        mirror_groups(&sys).is_none(),
        "an asymmetric unit couples the groups"
    );
    let worst = route_difference(&c, &[139.0]);
    eprintln!("asymmetric: largest difference {worst:.2e}");
}

/// A stability point serves the Hill and Floquet routes the equilibrium's last flux profile
/// again (`NetworkSteady::held`, decimated to the Hill route's grid, cut at the Floquet
/// window's margin): the modes are bitwise those of the routes computing their own profiles
/// at that height, heave and sway + heave on `scmaglev-like` at 139 m/s.
#[test]
fn the_held_profile_changes_no_number() {
    use maglev_damping::stability::floquet::floquet_modes;
    use maglev_damping::stability::linear::LinearModel;
    for dofs in [&["z"][..], &["y", "z"][..]] {
        let c = with_dofs("scmaglev-like.toml", dofs);
        let (model, net) = (Maglev::from_case(&c), net_of(&c));
        let range = (c.operating.gap_min_m, c.operating.gap_max_m);
        let speed = 139.0;
        let weight = model.vehicle.total_weight();
        let eq = height_equilibrium(&net, speed, 0.0, weight, range);
        let (z, k) = eq.height_and_stiffness(weight).unwrap();
        let omega_ref = (k / model.vehicle.mass).sqrt();
        let bits = |m: &[Mode]| -> Vec<(u64, u64)> {
            m.iter()
                .map(|m| (m.exponent_re.to_bits(), m.exponent_im.to_bits()))
                .collect()
        };
        let ladder = (HILL_HARMONICS, GroupSplit::MirrorGroups);
        let (own, _) = network_hill_modes_adaptive(&model, &net, (speed, z), ladder, omega_ref)
            .expect("Hill modes");
        let point = network_stability_point_by(&model, &net, speed, range, Method::Hill);
        assert_eq!(point.gap_m, Some(z));
        assert_eq!(bits(modes(&point)), bits(&own), "Hill, {dofs:?}");
        let lin = LinearModel::network(&model, &net, speed, z);
        let own = floquet_modes(
            &lin,
            omega_ref,
            maglev_damping::stability::floquet::MONODROMY_TOL,
        )
        .expect("Floquet modes")
        .modes;
        let point = network_stability_point_by(&model, &net, speed, range, Method::Floquet);
        assert_eq!(bits(modes(&point)), bits(&own), "Floquet, {dofs:?}");
    }
}
