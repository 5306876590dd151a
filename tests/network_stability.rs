//! Stability on coil networks (issue 18): the linearisation on mesh currents
//! (`LinearModel::network`) and the Floquet route on it, against today's flat route, central
//! differences of the mesh fluxes, a change of cycle basis, and the guidance of the
//! cross-connection.

use maglev_damping::case::Case;
use maglev_damping::geometry::{Dof, Pose};
use maglev_damping::model::Maglev;
use maglev_damping::network::from_case::network_model;
use maglev_damping::network::magnets::{loop_flux_jets, mesh_flux_jets, MagnetCircuits};
use maglev_damping::network::steady::{network_steady_dofs, NetworkModel};
use maglev_damping::network::unit::{Unit, UnitOptions};
use maglev_damping::stability::curve::{
    network_stability_point, network_stability_point_by, Method, Outcome, StabilityPoint,
};
use maglev_damping::stability::floquet::{floquet_modes, MONODROMY_TOL};
use maglev_damping::stability::linear::{CoilTerms, LinearModel};
use maglev_damping::steady::equilibrium::equilibrium_with_profile;
use maglev_damping::steady::Equilibrium;
use std::path::Path;

fn case(name: &str) -> Case {
    Case::from_path(
        &Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("cases")
            .join(name),
    )
    .unwrap()
}

fn net_of(case: &Case) -> NetworkModel {
    network_model(case).unwrap().unwrap()
}

/// Agreement of the flat one-loop unit through the network route with today's route: the same
/// equations, jets by the general dual-number kernel instead of the fast closed forms (1e-13
/// relative, tests/network.rs) and the steady currents by the mesh ring; 1e-8 is the issue's
/// demand.
const FLAT_AGREEMENT: f64 = 1e-8;

#[test]
fn flat_one_loop_unit_gives_todays_heave_zeta() {
    let c = case("argonne-two-scm.toml");
    let model = Maglev::from_case(&c);
    let mut net = NetworkModel::flat(&c).unwrap();
    // The rows' table and pulse grid (linear::PULSE_SAMPLES).
    net.samples_per_period = maglev_damping::stability::linear::PULSE_SAMPLES;
    for v in [10.0, 18.0, 25.0] {
        let (eq, _) = equilibrium_with_profile(&model, v, 0.05, 0.4);
        let Equilibrium::Found { gap, stiffness } = eq else {
            panic!("no equilibrium at {v}")
        };
        let omega = (stiffness / model.vehicle.mass).sqrt();
        let flat = floquet_modes(&LinearModel::new(&model, v, gap), omega, MONODROMY_TOL).unwrap();
        let lin = LinearModel::network(&model, &net, v, gap);
        let mesh = floquet_modes(&lin, omega, MONODROMY_TOL).unwrap();
        let (zf, zm) = (flat.modes[0].zeta, mesh.modes[0].zeta);
        eprintln!(
            "{v} m/s: ζ flat {zf:.12}, network {zm:.12}, difference {:.2e}; Liouville {:.1e}",
            (zf - zm).abs(),
            mesh.liouville_residual
        );
        assert!((zf - zm).abs() < FLAT_AGREEMENT, "{v} m/s: {zf} vs {zm}");
        assert!(mesh.liouville_residual.abs() < LIOUVILLE_CHECK);
    }
}

/// The Liouville residual demanded of the network route: the flat route's measured ~1e-9 and
/// below (tests/sixdof.rs asserts < 1e-7).
const LIOUVILLE_CHECK: f64 = 1e-7;

/// Relative step of the central differences of the mesh fluxes (m or rad): truncation
/// `h² φ'''/6` ~1e-8 relative of the figure-eight's 0.34 m loops, round-off ~1e-16/h².
const FD_STEP: f64 = 1e-5;
/// Agreement of the coefficients `B` and `K` with the central differences (truncation and
/// round-off of [`FD_STEP`], relative to the largest entry).
const FD_AGREEMENT: f64 = 1e-6;

/// Window circuit `k`'s mesh flux and its gradient at the reference pose moved by `dq`, the
/// vehicle at `t` (direct jets).
fn mesh_jet(
    net: &NetworkModel,
    lin: &LinearModel,
    k: usize,
    t: f64,
    dq: [f64; 6],
) -> (f64, [f64; 6]) {
    let q = net.unit.n_meshes();
    let j = lin.j_rear + (k / q) as i64;
    let mut pose = Pose {
        q: [
            lin.speed * t - j as f64 * net.pitch(),
            0.0,
            lin.gap,
            0.0,
            0.0,
            0.0,
        ],
    };
    for (qa, d) in pose.q.iter_mut().zip(dq) {
        *qa += d;
    }
    let dofs = [Dof::X, Dof::Y, Dof::Z, Dof::Roll, Dof::Pitch, Dof::Yaw];
    let circuits = MagnetCircuits::new(&net.magnets);
    let loops = loop_flux_jets(
        &net.unit,
        &circuits,
        0,
        &pose,
        &dofs,
        maglev_damping::inductance::JetOrder::Gradient,
    );
    let jet = mesh_flux_jets(&net.unit, &loops)[k % q];
    (jet.value, jet.grad)
}

/// `B_ka = ∂φ_k/∂q_a` and `K_ab = Σ_k i0_k ∂²φ_k/∂q_a∂q_b` of the interpolated table against
/// central differences of the mesh fluxes and their gradients (at constant currents), on the
/// cross-connected SCMaglev-like unit with every rotation free.
#[test]
fn mesh_coefficients_match_central_differences() {
    let c = case("scmaglev-like.toml");
    let model = Maglev::from_case(&c);
    let net = net_of(&c);
    let lin = LinearModel::network(&model, &net, 139.0, 0.2736);
    let free = lin.free().to_vec();
    let mut terms = CoilTerms::zeros(lin.n_coils(), free.len());
    let t = 0.37 * lin.period;
    lin.coil_terms(t, &mut terms);
    let mut k_fd = vec![vec![0.0; free.len()]; free.len()];
    let (mut b_err, mut b_max) = (0.0_f64, 0.0_f64);
    // Circuits beyond the influence edge are cut (zero coupling), as on the flat route.
    let x_edge = net.influence_half_length(&Pose {
        q: [0.0, 0.0, lin.gap, 0.0, 0.0, 0.0],
    });
    let q = net.unit.n_meshes();
    for k in 0..lin.n_coils() {
        let j = lin.j_rear + (k / q) as i64;
        if (lin.speed * t - j as f64 * net.pitch()).abs() > x_edge {
            continue;
        }
        let i0 = lin.steady_current(k, t);
        for (b, db) in free.iter().enumerate() {
            let mut dq = [0.0; 6];
            dq[db.index()] = FD_STEP;
            let (vp, gp) = mesh_jet(&net, &lin, k, t, dq);
            dq[db.index()] = -FD_STEP;
            let (vm, gm) = mesh_jet(&net, &lin, k, t, dq);
            let fd = (vp - vm) / (2.0 * FD_STEP);
            b_err = b_err.max((fd - terms.b[(k, b)]).abs());
            b_max = b_max.max(fd.abs());
            for (a, da) in free.iter().enumerate() {
                k_fd[a][b] += i0 * (gp[da.index()] - gm[da.index()]) / (2.0 * FD_STEP);
            }
        }
    }
    let k_max = k_fd.iter().flatten().fold(0.0_f64, |m, v| m.max(v.abs()));
    let k_err = (0..free.len())
        .flat_map(|a| (0..free.len()).map(move |b| (a, b)))
        .map(|(a, b)| (k_fd[a][b] - (terms.k[(a, b)] - lin.mechanical_stiffness[(a, b)])).abs())
        .fold(0.0_f64, f64::max);
    eprintln!(
        "B: {:.2e} of {b_max:.3e}; K: {:.2e} of {k_max:.3e}",
        b_err / b_max,
        k_err / k_max
    );
    assert!(b_err < FD_AGREEMENT * b_max, "B {b_err} of {b_max}");
    assert!(k_err < FD_AGREEMENT * k_max, "K {k_err} of {k_max}");
}

/// The mean generalised forces of the linearisation are the steady state's (lift, and the
/// moments by `network_steady_dofs`): the same currents and jets.
#[test]
fn mean_forces_are_the_steady_forces() {
    let c = case("scmaglev-like.toml");
    let model = Maglev::from_case(&c);
    let net = net_of(&c);
    let z = 0.2736;
    let lin = LinearModel::network(&model, &net, 139.0, z);
    let dofs = [Dof::X, Dof::Y, Dof::Z, Dof::Roll, Dof::Pitch, Dof::Yaw];
    let s = network_steady_dofs(
        &net,
        139.0,
        &Pose {
            q: [0.0, 0.0, z, 0.0, 0.0, 0.0],
        },
        &dofs,
    );
    let lift = lin.mean_forces[2];
    eprintln!(
        "lift {lift} vs {}; pitch {} vs {}",
        s.lift(),
        lin.mean_forces[4],
        s.moments[1]
    );
    assert!((lift - s.lift()).abs() < 1e-9 * s.lift());
    // Pitch: the linearisation adds the gravity moment of an offset centre of mass (none here).
    assert!((lin.mean_forces[4] - s.moments[1]).abs() < 1e-9 * s.lift());
}

/// Least-damped ζ of every mode of a point, by dof.
fn zetas(p: &StabilityPoint) -> Vec<(String, f64, bool)> {
    match &p.outcome {
        Outcome::Modes { modes } => modes
            .iter()
            .map(|m| (m.dof.clone(), m.zeta, m.static_instability))
            .collect(),
        other => panic!("{} m/s: {other:?}", p.speed_m_s),
    }
}

/// Another cycle basis of the same network (`C' = C T`, `T` unimodular) gives the same modes:
/// the mesh currents are a change of coordinates (checks `L_w`, `R_w`, the congruent modes and
/// the shift of `n_mesh` circuits per unit).
#[test]
fn cycle_basis_does_not_change_the_modes() {
    let c = case("scmaglev-like.toml");
    let model = Maglev::from_case(&c);
    let net = net_of(&c);
    let c0 = net.unit.basis.clone();
    let rows = [[1.0, 1.0, 0.0], [0.0, 1.0, 0.0], [-1.0, 0.0, 1.0]];
    let t = faer::Mat::from_fn(3, 3, |i, j| rows[i][j]);
    let mut spec = net.unit.spec.clone();
    spec.meshes = Some(&c0 * t);
    let opts = UnitOptions {
        coupling: c.guideway.coupling,
        tolerance: c.numerics.coupling_tolerance,
        close: None,
    };
    let other = NetworkModel {
        unit: Unit::new(spec, &opts).unwrap(),
        ..net.clone()
    };
    let (v, z, omega) = (139.0, 0.2736, 2.0 * std::f64::consts::PI * 3.0);
    let a = floquet_modes(
        &LinearModel::network(&model, &net, v, z),
        omega,
        MONODROMY_TOL,
    )
    .unwrap();
    let b = floquet_modes(
        &LinearModel::network(&model, &other, v, z),
        omega,
        MONODROMY_TOL,
    )
    .unwrap();
    for (ma, mb) in a.modes.iter().zip(&b.modes) {
        eprintln!("{}: ζ {:.10} vs {:.10}", ma.dof, ma.zeta, mb.zeta);
        assert!((ma.zeta - mb.zeta).abs() < BASIS_AGREEMENT, "{}", ma.dof);
    }
}

/// ζ of two cycle bases: the same linear system in other coordinates, integrated to
/// [`MONODROMY_TOL`] (1e-10) in each.
const BASIS_AGREEMENT: f64 = 1e-8;

/// With the cross-connection, sway and yaw of the SCMaglev-like car are statically stable at
/// operating speed (no real growing exponent; the CLI `stability` gives the library's points
/// bit for bit); without it (`figure-eight-sidewall.toml`) sway is statically unstable. The
/// Liouville residual is small.
#[test]
fn cross_connection_makes_sway_and_yaw_statically_stable() {
    let c = case("scmaglev-like.toml");
    let model = Maglev::from_case(&c);
    let net = net_of(&c);
    let range = (c.operating.gap_min_m, c.operating.gap_max_m);
    let dir = tempfile::tempdir().unwrap();
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("cases/scmaglev-like.toml");
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_maglev-damping"))
        .args([
            "stability",
            path.to_str().unwrap(),
            "--speeds",
            "100,139",
            "--json",
            "--out",
        ])
        .arg(dir.path())
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let json: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let points: Vec<StabilityPoint> = vec![network_stability_point(&model, &net, 139.0, range)];
    let cli_139 = &json["points"][1];
    for (m, cm) in zetas(&points[0])
        .iter()
        .zip(cli_139["modes"].as_array().unwrap())
    {
        assert_eq!(Some(m.1), cm["zeta"].as_f64(), "{}", m.0);
    }
    for p in json["points"].as_array().unwrap() {
        let modes = p["modes"].as_array().unwrap();
        eprintln!(
            "{} m/s, z {}, Liouville {}",
            p["speed_m_s"], p["gap_m"], p["liouville_residual"]
        );
        for m in modes {
            eprintln!(
                "  {} ζ {} at {} Hz, static {}",
                m["dof"], m["zeta"], m["frequency_hz"], m["static_instability"]
            );
            assert_eq!(m["static_instability"].as_bool(), Some(false));
        }
        assert!(p["liouville_residual"].as_f64().unwrap().abs() < LIOUVILLE_CHECK);
    }
    let f = case("figure-eight-sidewall.toml");
    let facing = network_stability_point(&Maglev::from_case(&f), &net_of(&f), 139.0, range);
    let z = zetas(&facing);
    eprintln!("not cross-connected, 139 m/s: {z:?}");
    assert!(z.iter().any(|(dof, _, unstable)| dof == "y" && *unstable));
}

/// Relative agreement of `m |λ|²` of the sway-only mode with the steady guidance stiffness
/// `−dF_y/dy`: the mode sees the stiffness at its frequency (ωτ ≈ 0.2-0.7 for τ ≈ 50 ms), the
/// steady difference the static one, and the mode's damping term; measured 4e-4 (cross) and
/// 1e-4 (facing) at 139 m/s.
const SWAY_STIFFNESS_AGREEMENT: f64 = 1e-2;
/// Half step of the guidance stiffness difference (m), as the report's.
const GUIDANCE_STEP: f64 = 0.002;

/// The linearised sway (y the only free dof) against central differences of the steady mesh
/// forces `network::steady` at `y = ±h`: `m |λ|² ≈ −dF_y/dy`, cross-connected and not.
#[test]
fn sway_mode_has_the_steady_guidance_stiffness() {
    use maglev_damping::network::steady::network_steady;
    for name in ["scmaglev-like.toml", "figure-eight-sidewall.toml"] {
        let mut c = case(name);
        c.vehicle.free_dofs = vec!["y".into()];
        let model = Maglev::from_case(&c);
        let net = net_of(&c);
        let (v, z) = (139.0, 0.2736);
        let lateral = |y: f64| {
            network_steady(
                &net,
                v,
                &Pose {
                    q: [0.0, y, z, 0.0, 0.0, 0.0],
                },
            )
            .lateral()
        };
        let k = -(lateral(GUIDANCE_STEP) - lateral(-GUIDANCE_STEP)) / (2.0 * GUIDANCE_STEP);
        let omega = (k.abs() / model.vehicle.mass).sqrt();
        let modes = floquet_modes(
            &LinearModel::network(&model, &net, v, z),
            omega,
            MONODROMY_TOL,
        )
        .unwrap();
        let m = &modes.modes[0];
        let lambda2 = m.exponent_re.powi(2) + m.exponent_im.powi(2);
        let k_mode = model.vehicle.mass * lambda2;
        eprintln!(
            "{name}: -dF_y/dy {k:.5e} N/m, m|λ|² {k_mode:.5e} N/m ({:.4} Hz), rel {:.1e}",
            m.frequency_hz,
            (k_mode - k).abs() / k
        );
        assert!(k > 0.0 && !m.static_instability);
        assert!((k_mode - k).abs() < SWAY_STIFFNESS_AGREEMENT * k, "{name}");
    }
}

/// `map` on a coil network (the SCMaglev-like car, heave only, at 139 m/s, two MMFs): every
/// row is the library's `network_stability_point` at that case bit for bit (the same
/// computation), the lower MMF sags further below the null line; by the Hill route the rows
/// are the library's Hill points.
#[test]
fn map_on_a_network_gives_the_stability_points() {
    let dir = tempfile::tempdir().unwrap();
    let text = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("cases/scmaglev-like.toml"),
    )
    .unwrap()
    .replace(
        "free_dofs = [\"y\", \"z\", \"roll\", \"pitch\", \"yaw\"]",
        "free_dofs = [\"z\"]",
    );
    assert!(text.contains("free_dofs = [\"z\"]"));
    let path = dir.path().join("heave.toml");
    std::fs::write(&path, &text).unwrap();
    let base = Case::from_path(&path).unwrap();
    let map = |extra: &[&str], out: &Path| {
        std::process::Command::new(env!("CARGO_BIN_EXE_maglev-damping"))
            .arg("map")
            .arg(&path)
            .args(["--speeds", "139", "--vary", "magnets.mmf_a=650e3,700e3"])
            .args(extra)
            .arg("--out")
            .arg(out)
            .output()
            .unwrap()
    };
    let out = dir.path().join("map");
    let o = map(&[], &out);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let json: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("map.json")).unwrap()).unwrap();
    let rows = json["points"].as_array().unwrap();
    assert_eq!(rows.len(), 2);
    let mut gaps = Vec::new();
    for (row, mmf) in rows.iter().zip([650e3, 700e3]) {
        let c = base.with_field("magnets.mmf_a", mmf).unwrap();
        let range = (c.operating.gap_min_m, c.operating.gap_max_m);
        let p = network_stability_point(&Maglev::from_case(&c), &net_of(&c), 139.0, range);
        let least = p.least_damped().expect("modes at 139 m/s");
        eprintln!("mmf {mmf}: z {:?}, zeta {}", p.gap_m, least.zeta);
        assert_eq!(row["zeta"].as_f64(), Some(least.zeta), "{row}");
        assert_eq!(row["gap_m"].as_f64(), p.gap_m, "{row}");
        gaps.push(p.gap_m.unwrap());
    }
    assert!(gaps[0] < gaps[1], "less MMF, lower equilibrium: {gaps:?}");
    // The Hill route on the mesh currents: each row is the library's Hill point bit for bit.
    let hill = dir.path().join("hill");
    let o = map(&["--method", "hill"], &hill);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let json: serde_json::Value =
        serde_json::from_slice(&std::fs::read(hill.join("map.json")).unwrap()).unwrap();
    let rows = json["points"].as_array().unwrap();
    for (row, mmf) in rows.iter().zip([650e3, 700e3]) {
        let c = base.with_field("magnets.mmf_a", mmf).unwrap();
        let range = (c.operating.gap_min_m, c.operating.gap_max_m);
        let (m, net) = (Maglev::from_case(&c), net_of(&c));
        let p = network_stability_point_by(&m, &net, 139.0, range, Method::Hill);
        assert_eq!(
            row["zeta"].as_f64(),
            Some(p.least_damped().unwrap().zeta),
            "{row}"
        );
    }
}

/// `--target-zeta` on a coil network (`smallest_added_damping_network`): scmaglev-like with
/// heave alone at 100 and 139 m/s (ζ −0.0034 at 139 m/s without a damper). The rate found
/// meets ζ ≥ 0.02 at both speeds on fresh Floquet points at the equilibrium heights, and 95 %
/// of it misses at the binding speed. With all five dofs free the sway and roll modes
/// (decoupled from a vertical damper by the vehicle's symmetry) bind: `not_reached` after the
/// first doubling stalls, not thirty doublings.
#[test]
fn added_damping_on_a_network_meets_the_target() {
    use maglev_damping::optimize::damping::smallest_added_damping_network;
    use maglev_damping::optimize::DampingStatus;
    let mut c = case("scmaglev-like.toml");
    let range = (c.operating.gap_min_m, c.operating.gap_max_m);
    let (speeds, target) = ([100.0, 139.0], 0.02);
    let five = smallest_added_damping_network(
        &Maglev::from_case(&c),
        &net_of(&c),
        &speeds[1..],
        range,
        target,
        1e-3,
    );
    assert_eq!(five.status, DampingStatus::NotReached, "{five:?}");
    assert!(five.checks <= 3, "{five:?}");

    c.vehicle.free_dofs = vec!["z".into()];
    let net = net_of(&c);
    let d =
        smallest_added_damping_network(&Maglev::from_case(&c), &net, &speeds, range, target, 1e-3);
    assert_eq!(d.status, DampingStatus::Found, "{d:?}");
    let binding = d.binding_speed_m_s.unwrap();
    let at = |rate: f64, v: f64| {
        let mut m = Maglev::from_case(&c);
        m.vehicle.added_damping = rate;
        let p = network_stability_point(&m, &net, v, range);
        p.least_damped().unwrap().zeta
    };
    for v in speeds {
        let z = at(d.damping_n_s_m, v);
        assert!(z >= target, "{v} m/s: ζ {z} at {} N s/m", d.damping_n_s_m);
    }
    let under = at(0.95 * d.damping_n_s_m, binding);
    assert!(under < target, "95 %: ζ {under}");
    eprintln!(
        "network added damping: {:.1} N s/m, binding {binding} m/s, {} checks; 95 %: ζ {under:.5}",
        d.damping_n_s_m, d.checks
    );
}
