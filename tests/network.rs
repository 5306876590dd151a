//! Guideway coil networks (`maglev_damping::network`): today's flat coil as a one-loop unit,
//! cycle bases, the null-flux figure-eight, the cross-connected pair, close conductors, the
//! sidewall geometry.

use faer::linalg::solvers::Solve;
use faer::{c64, Col, Mat, Side};
use maglev_damping::case::Case;
use maglev_damping::geometry::{Dof, Pose, RectLoop, Segment};
use maglev_damping::guideway::Guideway;
use maglev_damping::inductance::{circuit_jet, mutual_jet, JetOrder};
use maglev_damping::network::close::{CloseConductors, SectionModel};
use maglev_damping::network::figure_eight::{self, FigureEight, Pairing};
use maglev_damping::network::loops::{PlaneLoop, Wall};
use maglev_damping::network::topology::{rank, TopologyError};
use maglev_damping::network::unit::{
    Branch, Conductor, Unit, UnitError, UnitLoop, UnitOptions, UnitSpec,
};
use nalgebra::Point3;
use std::path::Path;

const CASES: [&str; 4] = [
    "argonne-one-scm.toml",
    "argonne-two-scm.toml",
    "argonne-two-scm-coil-0.4m.toml",
    "two-row-vehicle.toml",
];

fn case(name: &str) -> Case {
    Case::from_path(
        &Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("cases")
            .join(name),
    )
    .unwrap()
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

/// Representative figure-eight (0.35 m x 0.34 m loops, 4 cm² aluminium) on the right wall at
/// 1.5 m, null line at 0.3 m, 0.45 m pitch.
fn coil(wall: Wall) -> FigureEight {
    FigureEight {
        wall,
        wall_distance: 1.5,
        null_z: 0.3,
        length_x: 0.35,
        loop_height: 0.34,
        separation: 0.04,
        conductor: Conductor {
            area: 4e-4,
            conductivity: 3.5e7,
        },
    }
}

const PITCH: f64 = 0.45;
/// Magnet plane 0.1 m in front of the wall.
const MAGNET_Y: f64 = 1.4;

/// A 1.07 m x 0.5 m magnet loop facing `wall` at lateral position `y` (signed), centred at `x`,
/// `z`.
fn magnet(wall: Wall, x: f64, y: f64, z: f64) -> Vec<Segment> {
    PlaneLoop::sidewall(wall, Point3::new(x, y, z), 1.07, 0.5)
        .segments()
        .to_vec()
}

fn built(spec: UnitSpec) -> Unit {
    Unit::new(spec, &UnitOptions::default()).unwrap()
}

fn assert_spd(l: &Mat<f64>, what: &str) {
    let asym = (l - l.transpose()).norm_max() / l.norm_max();
    assert!(asym <= 1e-15, "{what}: asymmetry {asym:e}");
    assert!(l.llt(Side::Lower).is_ok(), "{what}: not positive definite");
}

#[test]
fn flat_coil_unit_is_todays_guideway() {
    for name in CASES {
        let case = case(name);
        let g = Guideway::from_spec(&case.guideway, case.numerics.coupling_tolerance);
        let opts = UnitOptions {
            coupling: case.guideway.coupling,
            tolerance: case.numerics.coupling_tolerance,
            close: None,
        };
        let unit = Unit::new(UnitSpec::flat_coil(&case.guideway), &opts).unwrap();
        assert_eq!(unit.n_meshes(), 1);
        assert_eq!(unit.spec.loops[0].shape.segments(), g.coil.segments());
        assert!(rel(unit.mesh_resistance[(0, 0)], g.resistance) <= 1e-12);
        assert!(rel(unit.mesh_inductance[0][(0, 0)], g.self_inductance) <= 1e-12);
        assert_eq!(unit.neighbours(), g.neighbour_mutuals.len(), "{name}");
        for (m, lm) in g.neighbour_mutuals.iter().enumerate() {
            assert!(
                rel(unit.mesh_inductance[m + 1][(0, 0)], *lm) <= 1e-12,
                "{name} L_{}",
                m + 1
            );
        }
        let n = 20;
        let diff = (unit.mesh_window_matrix(n) - g.window_matrix(n)).norm_max();
        assert!(diff <= 1e-12 * g.self_inductance, "{name}: window {diff:e}");
        for theta in [0.0, 0.7, 2.0, std::f64::consts::PI] {
            let s = unit.mesh_symbol(theta)[(0, 0)];
            assert!(rel(s.re, g.symbol(theta, 1.0)) <= 1e-12 && s.im.abs() <= 1e-20);
        }
        assert!(rel(unit.time_constants()[0], g.time_constant()) <= 1e-12);
        eprintln!(
            "{name}: R = {:e} Ω, L0 = {:e} H, L_1 = {:e} H, {} neighbours",
            g.resistance,
            g.self_inductance,
            g.neighbour_mutuals.first().copied().unwrap_or(0.0),
            g.neighbour_mutuals.len()
        );
    }
}

#[test]
fn flat_coil_turned_into_a_sidewall_keeps_every_matrix_and_flux() {
    let case = case("argonne-two-scm.toml");
    let flat = built(UnitSpec::flat_coil(&case.guideway));
    let a = 1.2;
    let mut spec = UnitSpec::flat_coil(&case.guideway);
    let l = spec.loops[0].shape;
    spec.loops[0].shape =
        PlaneLoop::sidewall(Wall::Right, Point3::new(0.0, a, 0.0), l.length_x, l.width);
    let wall = built(spec);
    assert_eq!(wall.neighbours(), flat.neighbours());
    for (m, (f, w)) in flat
        .mesh_inductance
        .iter()
        .zip(&wall.mesh_inductance)
        .enumerate()
    {
        assert!(rel(w[(0, 0)], f[(0, 0)]) <= 1e-10, "L^({m})");
    }
    // The magnet rotated with the coil: (x, y, z) -> (x, a - z, y).
    let gap = 0.15;
    for (x, y) in [(0.0, 0.0), (0.31, 0.0), (-0.9, 0.04), (1.7, -0.02)] {
        let fm = PlaneLoop::horizontal(Point3::new(x, y, gap), 1.5, 0.5).segments();
        let wm = PlaneLoop::sidewall(Wall::Right, Point3::new(x, a - gap, y), 1.5, 0.5).segments();
        for j in [-1, 0, 2] {
            let pf = flat.mesh_fluxes(&flat.loop_fluxes(j, &[(&fm, 1.0)]))[0];
            let pw = wall.mesh_fluxes(&wall.loop_fluxes(j, &[(&wm, 1.0)]))[0];
            assert!(
                rel(pw, pf) <= 1e-10,
                "x {x} y {y} unit {j}: {pw:e} vs {pf:e}"
            );
        }
    }
}

#[test]
fn mesh_counts_bases_and_kirchhoff() {
    let specs = [
        UnitSpec::flat_coil(&case("argonne-two-scm.toml").guideway),
        figure_eight::single(&coil(Wall::Right), PITCH),
        figure_eight::facing(&coil(Wall::Left), Pairing::Mirror, PITCH),
        figure_eight::cross_connected(&coil(Wall::Left), Pairing::Mirror, PITCH, None),
        figure_eight::cross_connected(
            &coil(Wall::Left),
            Pairing::Mirror,
            PITCH,
            Some((1e-4, 1e-7)),
        ),
        UnitSpec {
            meshes: None,
            ..figure_eight::cross_connected(
                &coil(Wall::Left),
                Pairing::Opposed,
                PITCH,
                Some((1e-4, 1e-7)),
            )
        },
    ];
    let expected = [1, 1, 2, 3, 3, 3];
    for (spec, want) in specs.into_iter().zip(expected) {
        let unit = built(spec);
        let t = &unit.topology;
        let c = &unit.basis;
        assert_eq!(c.ncols(), want);
        assert_eq!(c.ncols() + t.nodes, t.n_branches() + t.components());
        assert_eq!(rank(c), c.ncols(), "full column rank");
        assert_eq!(
            (&t.incidence() * c).norm_max(),
            0.0,
            "current law in every mesh"
        );
        assert_spd(&unit.mesh_inductance[0], "L_mesh");
        assert_spd(&unit.mesh_window_matrix(12), "window L_mesh");
        assert_spd(&unit.mesh_resistance, "R_mesh");
        for theta in [0.0, 1.0, 3.0] {
            let s = unit.mesh_symbol(theta);
            let herm = (&s - s.adjoint()).norm_max();
            assert!(herm <= 1e-15 * s.norm_max(), "symbol Hermitian");
            let eig = s.self_adjoint_eigenvalues(Side::Lower).unwrap();
            assert!(eig.iter().all(|e| *e > 0.0), "symbol positive: {eig:?}");
        }
        let tau = unit.time_constants();
        eprintln!(
            "{} loops, {} branches, {} nodes, {} meshes, {} neighbours, tau = {tau:?} s",
            unit.spec.loops.len(),
            t.n_branches(),
            t.nodes,
            c.ncols(),
            unit.neighbours()
        );
    }
}

/// The mesh formulation does not depend on the basis: the branch currents driven by branch
/// EMFs `E_b` at frequency ω, `i_b = C (Cᵀ Z_b C)⁻¹ Cᵀ E_b`, agree for two bases.
#[test]
fn branch_response_is_independent_of_the_cycle_basis() {
    for cable in [None, Some((2e-4, 3e-7))] {
        let given = built(figure_eight::cross_connected(
            &coil(Wall::Left),
            Pairing::Mirror,
            PITCH,
            cable,
        ));
        // The spanning-forest basis (different from the given one without cables; with them
        // the branch order makes it the given one) and a unimodular recombination C T.
        let fundamental = built(UnitSpec {
            meshes: None,
            ..given.spec.clone()
        });
        let rows = [[1.0, 0.0, 1.0], [0.0, 1.0, 0.0], [0.0, 1.0, 1.0]];
        let t = Mat::from_fn(3, 3, |i, j| rows[i][j]);
        let recombined = built(UnitSpec {
            meshes: Some(&given.basis * t),
            ..given.spec.clone()
        });
        assert_eq!(fundamental.basis == given.basis, cable.is_some());
        let nb = given.topology.n_branches();
        let e = Col::from_fn(nb, |b| c64::new(1.0 + b as f64, 0.5 - b as f64));
        let omega = 300.0;
        let response = |u: &Unit| {
            let c = Mat::from_fn(nb, u.n_meshes(), |b, m| c64::new(u.basis[(b, m)], 0.0));
            let z = Mat::from_fn(nb, nb, |a, b| {
                c64::new(
                    u.branch_resistance[(a, b)],
                    omega * u.branch_inductance[0][(a, b)],
                )
            });
            let zm = c.transpose() * z * &c;
            &c * zm.partial_piv_lu().solve(c.transpose() * &e)
        };
        let a = response(&given);
        for other in [&fundamental, &recombined] {
            let b = response(other);
            assert!((&a - &b).norm_max() <= 1e-12 * a.norm_max(), "{cable:?}");
        }
    }
}

#[test]
fn figure_eight_is_null_on_its_null_line_and_linear_off_it() {
    let fig = coil(Wall::Right);
    let unit = built(figure_eight::single(&fig, PITCH));
    let z0 = fig.null_z;
    let mut worst: f64 = 0.0;
    let peak = {
        let m = magnet(Wall::Right, 0.0, MAGNET_Y, z0);
        unit.loop_fluxes(0, &[(&m, 1.0)]).norm_max()
    };
    for k in -40..=40 {
        let x = 0.0375 * k as f64;
        let m = magnet(Wall::Right, x, MAGNET_Y, z0);
        let psi = unit.loop_fluxes(0, &[(&m, 1.0)]);
        let branch = unit.mesh_fluxes(&psi)[0];
        worst = worst.max(branch.abs() / peak);
        assert!(
            branch.abs() <= 1e-13 * peak,
            "x {x}: {branch:e} vs loop {:e}",
            psi[0]
        );
        // Small vertical offsets: odd and linear.
        let at = |dz: f64| {
            let m = magnet(Wall::Right, x, MAGNET_Y, z0 + dz);
            unit.mesh_fluxes(&unit.loop_fluxes(0, &[(&m, 1.0)]))[0]
        };
        let d = 1e-3;
        let (p1, p2, m1) = (at(d), at(2.0 * d), at(-d));
        assert!((p1 + m1).abs() <= 1e-9 * p1.abs(), "odd in the offset");
        assert!(
            (p2 / (2.0 * p1) - 1.0).abs() <= 1e-4,
            "x {x}: linear {}",
            p2 / (2.0 * p1)
        );
        if k == 0 {
            eprintln!(
                "centred: loop flux {:e} Wb/A, branch {branch:e}; slope {:e} Wb/(A m), cubic share at 2 mm {:e}",
                psi[0],
                p1 / d,
                p2 / (2.0 * p1) - 1.0
            );
        }
    }
    eprintln!("worst |branch flux| / peak loop flux on the null line: {worst:e}");
}

/// Mesh fluxes `[lev L, lev R, guidance]` of the cross-connected pair for magnets at `x`,
/// vertical offset `dz` from the null lines and lateral offset `dy` (both magnets).
fn cross_fluxes(unit: &Unit, pairing: Pairing, x: f64, dy: f64, dz: f64) -> Col<f64> {
    let z = coil(Wall::Left).null_z + dz;
    let left = magnet(Wall::Left, x, -MAGNET_Y + dy, z);
    let right = magnet(Wall::Right, x, MAGNET_Y + dy, z);
    // Mirror: the right magnet is the image of the left (reversed circulation seen from the
    // centre, the same moment along y); opposed: the same circulation seen from the centre.
    let right_current = match pairing {
        Pairing::Mirror => -1.0,
        Pairing::Opposed => 1.0,
    };
    unit.mesh_fluxes(&unit.loop_fluxes(0, &[(&left, 1.0), (&right, right_current)]))
}

#[test]
fn cross_connected_levitation_and_guidance_meshes() {
    let v = 100.0;
    let h = 1e-4;
    for pairing in [Pairing::Mirror, Pairing::Opposed] {
        for cable in [None, Some((1e-4, 1e-7))] {
            let unit = built(figure_eight::cross_connected(
                &coil(Wall::Left),
                pairing,
                PITCH,
                cable,
            ));
            // The peak flux of a single loop: the scale of round-off.
            let scale = |x: f64| {
                let m = magnet(Wall::Left, x, -MAGNET_Y, coil(Wall::Left).null_z);
                unit.loop_fluxes(0, &[(&m, 1.0)]).norm_max()
            };
            for k in -12..=12 {
                let x = 0.1 * k as f64;
                let s = scale(0.0);
                // Centred: every mesh flux vanishes.
                let c = cross_fluxes(&unit, pairing, x, 0.0, 0.0);
                assert!(c.norm_max() <= 1e-13 * s, "centred {c:?}");
                // Vertical offset alone: equal levitation fluxes and EMFs, no guidance.
                let dz = 0.02;
                let f = cross_fluxes(&unit, pairing, x, 0.0, dz);
                assert!(
                    (f[0] - f[1]).abs() <= 1e-12 * s && f[2].abs() <= 1e-13 * s,
                    "{f:?}"
                );
                let (ahead, behind) = (
                    cross_fluxes(&unit, pairing, x + h, 0.0, dz),
                    cross_fluxes(&unit, pairing, x - h, 0.0, dz),
                );
                let emf = Col::from_fn(3, |q| -v * (ahead[q] - behind[q]) / (2.0 * h));
                // Round-off of a central difference: ~1e-16 s v / h.
                let tol = 1e-12 * s * v / h;
                assert!(
                    (emf[0] - emf[1]).abs() <= tol && emf[2].abs() <= tol,
                    "{emf:?}"
                );
                // Lateral offset alone (towards the right wall): no levitation flux, the
                // guidance flux odd in the offset, Ψ_g = Ψ_UL − Ψ_UR of the sign of −Ψ_UL(0).
                let dy = 0.01;
                let g = cross_fluxes(&unit, pairing, x, dy, 0.0);
                let g_back = cross_fluxes(&unit, pairing, x, -dy, 0.0);
                assert!(g[0].abs() <= 1e-13 * s && g[1].abs() <= 1e-13 * s, "{g:?}");
                assert!(
                    (g[2] + g_back[2]).abs() <= 2e-3 * g[2].abs(),
                    "odd: {} {}",
                    g[2],
                    g_back[2]
                );
                let left = magnet(Wall::Left, x, -MAGNET_Y, coil(Wall::Left).null_z);
                let ul = unit.branch_fluxes(&unit.loop_fluxes(0, &[(&left, 1.0)]))[0];
                // Sign, with the loops inside the magnet's outline (|x| + 0.175 < 0.535 m): the
                // left magnet recedes, the right one approaches, |Ψ_UR| grows past |Ψ_UL|.
                if x.abs() <= 0.3 {
                    assert!(g[2] * ul < 0.0, "guidance sign at x {x}");
                }
                if k == 0 && cable.is_none() {
                    eprintln!(
                        "{pairing:?} x 0: levitation flux at dz 2 cm {:e} Wb/A; guidance at dy 1 cm {:e} Wb/A (UL branch flux {ul:e})",
                        f[0], g[2]
                    );
                }
            }
            // The cables carry exactly the guidance current.
            if cable.is_some() {
                for (mesh, want) in [(0, 0.0), (1, 0.0), (2, 1.0)] {
                    let mut i = Col::zeros(3);
                    i[mesh] = 1.0;
                    let ib = unit.branch_currents(&i);
                    assert_eq!((ib[4], ib[5]), (-want, want), "mesh {mesh}");
                }
            }
        }
    }
}

#[test]
fn close_conductors_move_the_nearest_flat_neighbour() {
    let spec = UnitSpec::flat_coil(&case("argonne-two-scm.toml").guideway);
    let filament = built(spec.clone());
    for (model, want) in [
        (SectionModel::Bars, -61.763e-9),
        (SectionModel::Frame, -61.932e-9),
    ] {
        let opts = UnitOptions {
            close: Some(CloseConductors {
                model,
                ..CloseConductors::default()
            }),
            ..UnitOptions::default()
        };
        let close = Unit::new(spec.clone(), &opts).unwrap();
        let (f1, c1) = (
            filament.mesh_inductance[1][(0, 0)],
            close.mesh_inductance[1][(0, 0)],
        );
        eprintln!(
            "{model:?}: L_1 {f1:e} -> {c1:e} H; L_2 {:e} -> {:e}",
            filament.mesh_inductance[2][(0, 0)],
            close.mesh_inductance[2][(0, 0)]
        );
        assert!((c1 - want).abs() < 0.001e-9, "{c1:e}");
        assert_eq!(
            close.mesh_inductance[0], filament.mesh_inductance[0],
            "L0 is the GMD self inductance"
        );
        assert_spd(
            &close.mesh_window_matrix(12),
            "window with close conductors",
        );
    }
}

#[test]
fn bad_units_name_the_fault() {
    let lp = |z: f64| UnitLoop {
        shape: PlaneLoop::horizontal(Point3::new(0.0, 0.0, z), 0.5, 0.5),
        conductor: Conductor {
            area: 80e-4,
            conductivity: 3e7,
        },
    };
    let spec = |loops: Vec<UnitLoop>, branches: Vec<Branch>, nodes: usize| UnitSpec {
        loops,
        branches,
        nodes,
        pitch: 0.6,
        meshes: None,
    };
    let opts = UnitOptions::default();
    let err = |s: UnitSpec| Unit::new(s, &opts).unwrap_err();
    assert_eq!(
        err(spec(
            vec![lp(0.0)],
            vec![Branch::new(0, 0, vec![(1, 1.0)])],
            1
        )),
        UnitError::MissingLoop {
            branch: 0,
            loop_index: 1,
            loops: 1
        }
    );
    assert_eq!(
        err(spec(
            vec![lp(0.0)],
            vec![
                Branch::new(0, 0, vec![(0, 1.0)]),
                Branch::new(0, 0, vec![(0, -1.0)])
            ],
            1
        )),
        UnitError::LoopReused {
            loop_index: 0,
            first: 0,
            second: 1
        }
    );
    assert_eq!(
        err(spec(
            vec![lp(0.0)],
            vec![Branch::new(0, 0, vec![(0, 0.5)])],
            1
        )),
        UnitError::BadSign {
            branch: 0,
            loop_index: 0,
            sign: 0.5
        }
    );
    assert_eq!(
        err(spec(
            vec![lp(0.0)],
            vec![Branch::new(0, 1, vec![(0, 1.0)])],
            1
        )),
        UnitError::Topology(TopologyError::MissingNode {
            branch: 0,
            node: 1,
            nodes: 1
        })
    );
    assert_eq!(
        err(spec(
            vec![lp(0.0)],
            vec![Branch::new(0, 1, vec![(0, 1.0)])],
            2
        )),
        UnitError::Topology(TopologyError::NoMesh)
    );
    // Two loops on the same centre line.
    assert_eq!(
        err(spec(
            vec![lp(0.0), lp(0.0)],
            vec![Branch::new(0, 0, vec![(0, 1.0), (1, 1.0)])],
            1
        )),
        UnitError::LoopsTouch {
            a: 0,
            b: 1,
            neighbour: 0
        }
    );
}

/// `circuit_jet` (any orientation) equals `mutual_jet` for horizontal loops.
#[test]
fn circuit_jet_is_mutual_jet_for_horizontal_loops() {
    let body = RectLoop::new(Point3::new(0.9, 0.0, 0.0), 1.5, 0.5);
    let coil = RectLoop::new(Point3::new(0.0, 0.0, 0.0), 0.5, 0.5);
    let poses = [
        Pose::at(0.31, 0.15),
        Pose {
            q: [-0.2, 0.03, 0.17, 0.0, 0.0, 0.0],
        },
        Pose {
            q: [0.4, -0.02, 0.16, 0.01, -0.015, 0.02],
        },
    ];
    for pose in poses {
        for dofs in [&[Dof::Z][..], &[Dof::X, Dof::Y, Dof::Z], &Dof::ALL] {
            let a = mutual_jet(&body, &coil, &pose, dofs, JetOrder::Hessian);
            let b = circuit_jet(
                &body.segments(),
                &coil.segments(),
                &pose,
                dofs,
                JetOrder::Hessian,
            );
            assert!(rel(b.value, a.value) <= 1e-12);
            let g = a.grad.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
            let h = a.hess.iter().flatten().fold(0.0_f64, |m, v| m.max(v.abs()));
            for i in 0..6 {
                assert!(
                    (a.grad[i] - b.grad[i]).abs() <= 1e-10 * g,
                    "{pose:?} grad {i}"
                );
                for j in 0..6 {
                    assert!(
                        (a.hess[i][j] - b.hess[i][j]).abs() <= 1e-10 * h,
                        "{pose:?} hess {i}{j}"
                    );
                }
            }
        }
    }
}

/// Today's magnet over a flat coil, turned about x into the right sidewall: the value, the
/// translation gradient and Hessian, and the rotational gradient are the flat ones rotated,
/// to 1e-10 (flat `(x, y, z)` is the wall's `(x, Z, a − Y)`; flat pitch is the wall's yaw, flat
/// yaw the wall's negative pitch).
#[test]
fn flat_system_turned_into_a_sidewall_has_the_rotated_forces() {
    let a = 1.5;
    let flat_body = RectLoop::new(Point3::new(0.0, 0.0, 0.0), 1.5, 0.5).segments();
    let flat_coil = RectLoop::new(Point3::origin(), 0.5, 0.5).segments();
    let wall_body = PlaneLoop::sidewall(Wall::Right, Point3::origin(), 1.5, 0.5).segments();
    let wall_coil = PlaneLoop::sidewall(Wall::Right, Point3::new(0.0, a, 0.0), 0.5, 0.5).segments();
    // Flat dof k is `sign * (wall dof map[k])`.
    let map = [(0, 1.0), (2, 1.0), (1, -1.0), (3, 1.0), (5, 1.0), (4, -1.0)];
    for (x, y, gap) in [(0.0, 0.0, 0.15), (0.37, 0.02, 0.14), (-1.1, -0.03, 0.2)] {
        let flat_pose = Pose {
            q: [x, y, gap, 0.0, 0.0, 0.0],
        };
        let wall_pose = Pose {
            q: [x, a - gap, y, 0.0, 0.0, 0.0],
        };
        let f = circuit_jet(
            &flat_body,
            &flat_coil,
            &flat_pose,
            &Dof::ALL,
            JetOrder::Gradient,
        );
        let w = circuit_jet(
            &wall_body,
            &wall_coil,
            &wall_pose,
            &Dof::ALL,
            JetOrder::Gradient,
        );
        assert!(rel(w.value, f.value) <= 1e-10);
        let g = f.grad.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
        for (k, (wk, s)) in map.iter().enumerate() {
            assert!(
                (f.grad[k] - s * w.grad[*wk]).abs() <= 1e-10 * g,
                "dof {k}: {} vs {}",
                f.grad[k],
                s * w.grad[*wk]
            );
        }
        let t = [Dof::X, Dof::Y, Dof::Z];
        let f = circuit_jet(&flat_body, &flat_coil, &flat_pose, &t, JetOrder::Hessian);
        let w = circuit_jet(&wall_body, &wall_coil, &wall_pose, &t, JetOrder::Hessian);
        let h = f.hess.iter().flatten().fold(0.0_f64, |m, v| m.max(v.abs()));
        for i in 0..3 {
            for j in 0..3 {
                let (wi, si) = map[i];
                let (wj, sj) = map[j];
                assert!(
                    (f.hess[i][j] - si * sj * w.hess[wi][wj]).abs() <= 1e-10 * h,
                    "hess {i}{j}"
                );
            }
        }
        // And the flat route itself.
        let m = mutual_jet(
            &RectLoop::new(Point3::origin(), 1.5, 0.5),
            &RectLoop::new(Point3::origin(), 0.5, 0.5),
            &flat_pose,
            &t,
            JetOrder::Hessian,
        );
        assert!(
            rel(f.value, m.value) <= 1e-12
                && (f.grad[2] - m.grad[2]).abs() <= 1e-12 * m.grad[2].abs()
        );
    }
}

/// Without the cross-connection (two separate figure-eights) a lateral offset at the null line
/// drives nothing; only with a vertical sag does the nearer side's levitation flux grow (by a
/// share linear in the lateral offset): the guidance then comes from the levitation currents.
#[test]
fn facing_figure_eights_without_cross_connection() {
    let unit = built(figure_eight::facing(
        &coil(Wall::Left),
        Pairing::Mirror,
        PITCH,
    ));
    let s = {
        let m = magnet(Wall::Left, 0.0, -MAGNET_Y, coil(Wall::Left).null_z);
        unit.loop_fluxes(0, &[(&m, 1.0)]).norm_max()
    };
    let fluxes = |dy: f64, dz: f64| cross_fluxes(&unit, Pairing::Mirror, 0.0, dy, dz);
    assert!(
        fluxes(0.01, 0.0).norm_max() <= 1e-13 * s,
        "lateral offset alone: no EMF"
    );
    let sag = -0.03;
    let centred = fluxes(0.0, sag);
    assert!((centred[0] - centred[1]).abs() <= 1e-12 * s);
    let (a, b) = (fluxes(0.005, sag), fluxes(0.01, sag));
    // Right side (index 1) nearer: larger; the share grows linearly with the offset.
    let share = |f: &Col<f64>| (f[1] - f[0]) / (f[1] + f[0]);
    // Odd in the offset: the ratio at 1 cm and 5 mm is 2 up to (dy / lateral gap)^2 (measured
    // 1.9964).
    assert!(share(&a) > 0.0 && (share(&b) / share(&a) - 2.0).abs() < 5e-3);
    eprintln!(
        "sag 3 cm: levitation flux {:e} Wb/A per side; at dy 1 cm the right/left difference is {:.4} of the sum",
        centred[0],
        share(&b)
    );
}

// ---------------------------------------------------------------------------------------------
// Steady state on a network unit (`network::steady`).

use maglev_damping::model::Maglev;
use maglev_damping::network::magnets::{self as net_magnets, MagnetRow, NetMagnet};
use maglev_damping::network::steady::{network_steady, NetworkModel, NetworkSteady};
use maglev_damping::steady::steady_spectral;

/// Agreement of the network route with the flat-coil spectral route: both evaluate the same
/// exact pulse equation on the same ring and profile grid; they differ only in the flux
/// kernel (`circuit_jet` against `mutual_jet`'s fast routes and shared tables, ~1e-12 apart,
/// `circuit_jet_is_mutual_jet_for_horizontal_loops`), so 1e-10 leaves a margin of ~100.
const FLAT_AGREEMENT: f64 = 1e-10;
/// Energy balance `(F_d v − P_R) / P_R` of the steady state (the bound; the identity is
/// exact on the ring, module docs of `network::steady`, so only round-off remains).
const ENERGY_BALANCE: f64 = 1e-8;

fn max_abs(v: &[f64]) -> f64 {
    v.iter().fold(0.0_f64, |m, x| m.max(x.abs()))
}

fn pose(y: f64, z: f64) -> Pose {
    Pose {
        q: [0.0, y, z, 0.0, 0.0, 0.0],
    }
}

/// Today's flat cases as one-loop units give today's steady forces (spectral route).
#[test]
fn flat_coil_unit_gives_todays_steady_forces() {
    for name in &CASES[..3] {
        let case = case(name);
        let maglev = Maglev::from_case(&case);
        let net = NetworkModel::flat(&case).unwrap();
        for (speed, gap) in [(10.0, 0.2), (60.0, 0.15), (120.0, 0.25)] {
            let t = std::time::Instant::now();
            let a = steady_spectral(&maglev, speed, gap);
            let ta = t.elapsed();
            let b = network_steady(&net, speed, &Pose::at(0.0, gap)).state;
            let tb = t.elapsed() - ta;
            let scale = max_abs(&a.lift);
            for (what, x, y) in [
                ("lift", &a.lift, &b.lift),
                ("drag", &a.drag, &b.drag),
                ("lateral", &a.lateral, &b.lateral),
            ] {
                let d = x
                    .iter()
                    .zip(y.iter())
                    .fold(0.0_f64, |m, (p, q)| m.max((p - q).abs()));
                assert!(
                    d <= FLAT_AGREEMENT * scale,
                    "{name} {speed} m/s {what}: {:e}",
                    d / scale
                );
            }
            assert!(rel(b.mean_lift(), a.mean_lift()) <= FLAT_AGREEMENT);
            assert!(rel(b.mean_drag(), a.mean_drag()) <= FLAT_AGREEMENT);
            assert!(rel(b.resistive_power, a.resistive_power) <= FLAT_AGREEMENT);
            assert!(b.energy_residual().abs() <= ENERGY_BALANCE);
            eprintln!(
                "{name} {speed} m/s gap {gap}: lift {:.6e} vs {:.6e} (rel {:.1e}), drag rel {:.1e}, energy {:.1e}; {:?} vs {:?}",
                b.mean_lift(),
                a.mean_lift(),
                rel(b.mean_lift(), a.mean_lift()),
                rel(b.mean_drag(), a.mean_drag()),
                b.energy_residual(),
                tb,
                ta
            );
        }
    }
}

/// The representative SC magnet row facing `wall` (1.07 m x 0.5 m, 700 kA, pole pitch 1.35 m,
/// four magnets), its plane at `MAGNET_Y` from the centre, centred on the body origin's
/// height.
fn magnet_row(wall: Wall) -> MagnetRow {
    MagnetRow {
        plane: maglev_damping::network::loops::Plane::Sidewall(wall),
        center: Point3::new(0.0, wall.sign() * MAGNET_Y, 0.0),
        count: 4,
        length_x: 1.07,
        width: 0.5,
        pole_pitch: 1.35,
        mmf: 7e5,
        alternating: true,
    }
}

fn sidewall_model(spec: UnitSpec, magnets: Vec<NetMagnet>, s_per: usize) -> NetworkModel {
    NetworkModel {
        unit: built(spec),
        magnets,
        tolerance: 1e-9,
        samples_per_period: s_per,
        height_table: None,
        held_profile: None,
    }
}

/// Null flux: the magnets centred on the figure-eight's null line induce no current (to
/// round-off), hence no lift and no drag; for small vertical offsets lift grows linearly and
/// drag quadratically (log-log slopes within 1 %).
#[test]
fn null_flux_figure_eight_steady_forces() {
    let fig = coil(Wall::Right);
    let model = sidewall_model(
        figure_eight::single(&fig, PITCH),
        magnet_row(Wall::Right).magnets(),
        32,
    );
    let speed = 139.0;
    let at = |dz: f64| network_steady(&model, speed, &pose(0.0, fig.null_z + dz));
    let t = std::time::Instant::now();
    let centred = at(0.0);
    eprintln!("one steady state: {:?}", t.elapsed());
    let offsets = [-0.001, -0.002, -0.004, -0.008];
    let states: Vec<NetworkSteady> = offsets.iter().map(|&d| at(d)).collect();
    let reference = &states[3];
    let i_ratio = centred.peak_mesh_current[0] / reference.peak_mesh_current[0];
    let lift_ratio = centred.lift().abs() / reference.lift().abs();
    let drag_ratio = centred.drag().abs() / reference.drag().abs();
    eprintln!(
        "centred: peak current {:e} A ({i_ratio:e} of 8 mm), lift {:e} N ({lift_ratio:e}), drag {:e} N ({drag_ratio:e})",
        centred.peak_mesh_current[0],
        centred.lift(),
        centred.drag()
    );
    // Round-off: the two loops' fluxes cancel to ~1e-16 of a loop flux, against an 8 mm
    // offset's ~1e-2 share of it (measured ratios in the output).
    assert!(i_ratio <= 1e-11, "current {i_ratio:e}");
    assert!(
        lift_ratio <= 1e-11 && drag_ratio <= 1e-20,
        "{lift_ratio:e} {drag_ratio:e}"
    );
    for s in &states {
        assert!(s.lift() > 0.0, "a sag below the null line lifts");
        assert!(s.drag() > 0.0);
        assert!(s.state.energy_residual().abs() <= ENERGY_BALANCE);
    }
    let slope = |f: &dyn Fn(&NetworkSteady) -> f64, a: usize, b: usize| {
        (f(&states[b]) / f(&states[a])).ln() / (offsets[b] / offsets[a]).ln()
    };
    for (a, b) in [(0, 1), (1, 2), (2, 3)] {
        let (lift, drag) = (slope(&|s| s.lift(), a, b), slope(&|s| s.drag(), a, b));
        eprintln!(
            "sag {} -> {} mm: lift exponent {lift:.6}, drag exponent {drag:.6}",
            -1e3 * offsets[a],
            -1e3 * offsets[b]
        );
        assert!((lift - 1.0).abs() <= 0.01 && (drag - 2.0).abs() <= 0.02);
    }
}

/// Today's flat system turned about x into the right sidewall, `(x, y, z) ↦ (x, a − z, y)`:
/// the steady forces are the flat ones rotated (flat lift `Q_z` = wall `−Q_y`, flat lateral
/// `Q_y` = wall `Q_z`, drag unchanged), to 1e-10 of the lift.
#[test]
fn flat_steady_state_turned_into_a_sidewall() {
    let case = case("argonne-two-scm.toml");
    let flat = NetworkModel::flat(&case).unwrap();
    let a = 1.2;
    let mut spec = UnitSpec::flat_coil(&case.guideway);
    let l = spec.loops[0].shape;
    spec.loops[0].shape =
        PlaneLoop::sidewall(Wall::Right, Point3::new(0.0, a, 0.0), l.length_x, l.width);
    let magnets = flat
        .magnets
        .iter()
        .map(|m| NetMagnet {
            shape: PlaneLoop::sidewall(
                Wall::Right,
                Point3::new(m.shape.center.x, 0.0, m.shape.center.y),
                m.shape.length_x,
                m.shape.width,
            ),
            mmf: m.mmf,
        })
        .collect();
    let wall = NetworkModel {
        unit: built(spec),
        magnets,
        ..flat.clone()
    };
    for (speed, y, gap) in [(30.0, 0.0, 0.2), (90.0, 0.03, 0.15)] {
        let f = network_steady(&flat, speed, &pose(y, gap)).state;
        let w = network_steady(&wall, speed, &pose(a - gap, y)).state;
        let scale = max_abs(&f.lift);
        let worst = [
            (&f.lift, w.lateral.iter().map(|v| -v).collect::<Vec<_>>()),
            (&f.lateral, w.lift.clone()),
            (&f.drag, w.drag.clone()),
        ]
        .iter()
        .map(|(x, y)| {
            x.iter()
                .zip(y)
                .fold(0.0_f64, |m, (p, q)| m.max((p - q).abs()))
        })
        .fold(0.0, f64::max);
        eprintln!(
            "{speed} m/s, y {y}, gap {gap}: lift {:.6e} N, lateral {:.3e} N, worst difference {:.1e} of the lift",
            f.mean_lift(),
            f.mean_lateral(),
            worst / scale
        );
        assert!(worst <= FLAT_AGREEMENT * scale);
        assert!(rel(w.resistive_power, f.resistive_power) <= FLAT_AGREEMENT);
    }
}

/// Lateral stiffness `dF_y/dy` by a central difference of the mean lateral force at
/// `y = ±h` (a test-side difference: its truncation error `O(h²)` is stated from the two
/// steps `h`, `2h`), with the energy balance of each state.
fn lateral_stiffness(model: &NetworkModel, speed: f64, z: f64, h: f64) -> f64 {
    let f = |y: f64| {
        let s = network_steady(model, speed, &pose(y, z));
        assert!(s.state.energy_residual().abs() <= ENERGY_BALANCE);
        s.lateral()
    };
    (f(h) - f(-h)) / (2.0 * h)
}

/// Guidance: with the cross-connected figure-eights on both walls the lateral stiffness is
/// restoring (negative) at the operating speed; without the cross-connection it is measured
/// and printed (see the assertion for what it does).
#[test]
fn cross_connection_guides() {
    let speed = 139.0;
    let z = coil(Wall::Left).null_z - 0.03;
    let magnets = net_magnets::sidewall_rows(&magnet_row(Wall::Left), Pairing::Mirror);
    let cross = sidewall_model(
        figure_eight::cross_connected(&coil(Wall::Left), Pairing::Mirror, PITCH, None),
        magnets.clone(),
        32,
    );
    let facing = sidewall_model(
        figure_eight::facing(&coil(Wall::Left), Pairing::Mirror, PITCH),
        magnets,
        32,
    );
    let centred = network_steady(&cross, speed, &pose(0.0, z));
    assert!(
        centred.lateral().abs() <= 1e-9 * centred.lift(),
        "symmetric"
    );
    assert!(centred.state.energy_residual().abs() <= ENERGY_BALANCE);
    let k_cross = lateral_stiffness(&cross, speed, z, 0.002);
    let k_cross_2h = lateral_stiffness(&cross, speed, z, 0.004);
    let k_facing = lateral_stiffness(&facing, speed, z, 0.002);
    let k_facing_2h = lateral_stiffness(&facing, speed, z, 0.004);
    let lev = network_steady(&facing, speed, &pose(0.0, z));
    eprintln!(
        "139 m/s, sag 3 cm: lift {:.4e} N (cross) {:.4e} N (facing), drag {:.4e} / {:.4e} N; peak mesh currents {:?} A",
        centred.lift(),
        lev.lift(),
        centred.drag(),
        lev.drag(),
        centred.peak_mesh_current
    );
    eprintln!(
        "lateral stiffness: cross-connected {k_cross:.5e} N/m (h 2 mm; 4 mm: {k_cross_2h:.5e}), facing {k_facing:.5e} N/m (4 mm: {k_facing_2h:.5e})"
    );
    assert!(k_cross < 0.0, "cross-connection restores");
    // Central difference: the 2h value differs by ~3x the truncation error of h.
    assert!(rel(k_cross, k_cross_2h) < 1e-2);
    assert!(k_cross < k_facing, "the cross-connection adds guidance");
}

/// The shipped sidewall cases: the unit read from `[network]` (3 meshes cross-connected, 2
/// without), the scmaglev-like car floating 26.44 mm below the null line at 139 m/s (the
/// number README.md and the case quote), and the guidance stiffness there with and without
/// the cross-connection.
#[test]
fn shipped_sidewall_cases_float_and_guide() {
    use maglev_damping::network::equilibrium::{height_equilibrium, HeightEquilibrium};
    use maglev_damping::network::from_case::network_model;
    let sc = case("scmaglev-like.toml");
    let model = network_model(&sc).unwrap().unwrap();
    assert_eq!(model.unit.n_meshes(), 3);
    assert_eq!(model.magnets.len(), 8);
    let facing = network_model(&case("figure-eight-sidewall.toml"))
        .unwrap()
        .unwrap();
    assert_eq!(facing.unit.n_meshes(), 2);
    let weight = sc.vehicle.mass_kg * sc.vehicle.gravity_m_s2;
    let speed = 139.0;
    let range = (sc.operating.gap_min_m, sc.operating.gap_max_m);
    let eq = height_equilibrium(&model, speed, 0.0, weight, range);
    // The shared conversions give the found height and stiffness unchanged.
    let found = eq.height_and_stiffness(weight).unwrap();
    let gap = eq.as_equilibrium(weight).gap();
    let HeightEquilibrium::Found {
        z_m,
        stiffness_n_m,
        steady,
    } = eq
    else {
        panic!("no equilibrium");
    };
    assert_eq!((found, gap), ((z_m, stiffness_n_m), Some(z_m)));
    let sag = 0.3 - z_m;
    eprintln!(
        "scmaglev-like at 139 m/s: sag {:.4} mm, k_z {stiffness_n_m:.5e} N/m, drag {:.2} N, L/D {:.3}",
        1e3 * sag,
        steady.drag(),
        steady.lift() / steady.drag()
    );
    assert!(rel(steady.lift(), weight) < 1e-6);
    assert!((1e3 * sag - 26.44).abs() < 0.01, "{sag}");
    assert!((steady.lift() / steady.drag() - 275.49).abs() < 0.01);
    assert!((stiffness_n_m / 8.9794e6 - 1.0).abs() < 1e-4);
    // The exact slope against central differences of the lift over ±h (module docs of
    // network::equilibrium: truncation k''' h²/6, below 1e-6 relative at h = 1e-4 m) and the
    // differences' error falling as h² (4x per halving, here 3.5-4.5x: round-off is ~1e-11).
    let lift = |z: f64| network_steady(&model, speed, &pose(0.0, z)).lift();
    let difference = |h: f64| -(lift(z_m + h) - lift(z_m - h)) / (2.0 * h);
    let errors: Vec<f64> = [4e-4, 2e-4, 1e-4]
        .iter()
        .map(|&h| rel(difference(h), stiffness_n_m))
        .collect();
    eprintln!("exact lift slope against central differences (h 4e-4, 2e-4, 1e-4 m): {errors:?}");
    assert!(errors[2] < 1e-6, "{errors:?}");
    for w in errors.windows(2) {
        assert!((3.5..4.5).contains(&(w[0] / w[1])), "{errors:?}");
    }
    let k_cross = lateral_stiffness(&model, speed, z_m, 0.002);
    let k_facing = lateral_stiffness(&facing, speed, z_m, 0.002);
    eprintln!("guidance stiffness: cross-connected {k_cross:.5e} N/m, facing {k_facing:.5e} N/m");
    assert!((k_cross / -5.1938e6 - 1.0).abs() < 1e-3, "{k_cross}");
    assert!((k_facing / -5.406e5 - 1.0).abs() < 1e-3, "{k_facing}");
}

/// README.md's comparison: the scmaglev-like car on 4 cm² instead of 40 cm² sags about twice
/// as far (52.35 mm) at a tenth of the lift/drag.
#[test]
fn scmaglev_like_on_a_thin_conductor_sags_twice_as_far() {
    use maglev_damping::network::equilibrium::{height_equilibrium, HeightEquilibrium};
    use maglev_damping::network::from_case::network_model;
    let sc = case("scmaglev-like.toml")
        .with_field("guideway.conductor_area_m2", 4e-4)
        .unwrap();
    let model = network_model(&sc).unwrap().unwrap();
    let weight = sc.vehicle.mass_kg * sc.vehicle.gravity_m_s2;
    let range = (sc.operating.gap_min_m, sc.operating.gap_max_m);
    let HeightEquilibrium::Found { z_m, steady, .. } =
        height_equilibrium(&model, 139.0, 0.0, weight, range)
    else {
        panic!("no equilibrium");
    };
    let ld = steady.lift() / steady.drag();
    eprintln!("4 cm²: sag {:.4} mm, L/D {ld:.3}", 1e3 * (0.3 - z_m));
    assert!((1e3 * (0.3 - z_m) - 52.35).abs() < 0.01);
    assert!((ld - 21.49).abs() < 0.01);
}

fn cli(args: &[&str]) -> std::process::Output {
    std::process::Command::new(env!("CARGO_BIN_EXE_maglev-damping"))
        .args(args)
        .output()
        .unwrap()
}

fn case_path(name: &str) -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("cases")
        .join(name)
        .display()
        .to_string()
}

/// `coil --json` on a network case reports the library's unit (meshes, matrices, time
/// constants); `forces --json` the library's steady forces at the pose; the commands that do
/// not compute on a network refuse it with exit 2, naming the section, and write nothing.
#[test]
fn network_commands_report_the_library_and_refuse_the_rest() {
    use maglev_damping::network::from_case::network_model;
    let path = case_path("scmaglev-like.toml");
    let model = network_model(&case("scmaglev-like.toml")).unwrap().unwrap();
    let out = cli(&["coil", &path, "--json"]);
    assert!(out.status.success());
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["meshes"].as_array().unwrap().len(), 3);
    assert_eq!(v["loops"].as_array().unwrap().len(), 4);
    let tau: Vec<f64> = v["time_constants_s"]
        .as_array()
        .unwrap()
        .iter()
        .map(|t| t.as_f64().unwrap())
        .collect();
    assert_eq!(tau, model.unit.time_constants());
    assert_eq!(
        v["slowest_time_constant_s"].as_f64(),
        Some(model.slowest_time_constant())
    );
    assert_eq!(
        v["mesh_inductance_h"][2][2].as_f64(),
        Some(model.unit.mesh_inductance[0][(2, 2)])
    );
    let dir = tempfile::tempdir().unwrap();
    let target = dir.path().join("f");
    let out = cli(&[
        "forces",
        &path,
        "--speeds",
        "139",
        "--z",
        "0.27",
        "--y",
        "0.002",
        "--json",
        "--out",
        target.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let rows: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let s = network_steady(&model, 139.0, &pose(0.002, 0.27));
    assert_eq!(rows[0]["lift_n"].as_f64(), Some(s.lift()));
    assert_eq!(rows[0]["drag_n"].as_f64(), Some(s.drag()));
    assert_eq!(rows[0]["lateral_n"].as_f64(), Some(s.lateral()));
    assert!(target.join("forces.csv").exists());
    // A lateral offset that puts the magnets into a wall is refused (0.15 m from the walls,
    // less the 6.3 cm conductor side).
    let bad = dir.path().join("bad");
    let out = cli(&[
        "forces",
        &path,
        "--speeds",
        "139",
        "--y",
        "0.09",
        "--out",
        bad.to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("--y = 0.09"));
    assert!(!bad.exists());
    // The time domain with a rotation free (five dofs of scmaglev-like) is refused by
    // `simulate` and by `stability`'s time-domain check, naming the field (the check runs on a
    // network with translations free: heave alone in
    // `stability_checks_the_time_domain_on_a_network`).
    for (args, expected) in [
        (
            vec![
                "stability",
                &path,
                "--speeds",
                "100",
                "--check-time-domain",
                "100",
            ],
            "vehicle.free_dofs with roll, pitch, yaw",
        ),
        (
            vec![
                "simulate",
                &path,
                "--speed",
                "100",
                "--initial-gap",
                "0.2",
                "--duration",
                "1",
            ],
            "vehicle.free_dofs with roll, pitch, yaw",
        ),
    ] {
        let out_dir = dir.path().join(args[0]);
        let mut args = args.clone();
        args.extend(["--out", out_dir.to_str().unwrap()]);
        let out = cli(&args);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(expected) && err.contains("[network]"), "{err}");
        assert!(!err.contains("panicked") && out.stdout.is_empty());
        assert!(!out_dir.exists());
    }
}

/// The case switch `network.close_conductors` on scmaglev-like (7 cm between the centre lines
/// of a figure-eight's two loops, 6.3 cm conductor): the levitation mesh inductance moves by
/// +0.197 % and the equilibrium sag by -3.5e-5 of itself (measured numbers printed).
#[test]
fn close_conductors_on_the_figure_eight_case() {
    use maglev_damping::network::equilibrium::{height_equilibrium, HeightEquilibrium};
    use maglev_damping::network::from_case::network_model;
    let filament = case("scmaglev-like.toml");
    let mut close = filament.clone();
    close.network.as_mut().unwrap().close_conductors = true;
    close.validate().unwrap();
    let sag = |c: &Case| {
        let model = network_model(c).unwrap().unwrap();
        let weight = c.vehicle.mass_kg * c.vehicle.gravity_m_s2;
        let range = (c.operating.gap_min_m, c.operating.gap_max_m);
        match height_equilibrium(&model, 139.0, 0.0, weight, range) {
            HeightEquilibrium::Found { z_m, .. } => {
                (0.3 - z_m, model.unit.mesh_inductance[0][(0, 0)])
            }
            other => panic!("{other:?}"),
        }
    };
    let (s_f, l_f) = sag(&filament);
    let (s_c, l_c) = sag(&close);
    eprintln!(
        "levitation mesh L {l_f:.6e} -> {l_c:.6e} H ({:+.3} %); sag {:.4} -> {:.4} mm ({:+.2e} relative)",
        100.0 * (l_c / l_f - 1.0),
        1e3 * s_f,
        1e3 * s_c,
        s_c / s_f - 1.0
    );
    assert!((l_c / l_f - 1.0 - 0.00197).abs() < 1e-4);
    assert!((s_c / s_f - 1.0).abs() < 1e-3);
}

/// Yaw of the two-sided vehicle on the sidewall guideway (a reduced-resolution model: 16
/// samples per period, influence tolerance 1e-6; the sign is the point): the mean yaw moment
/// `Q_yaw` at `θz = ±δ` by exact rotational jets, its stiffness `−dQ_yaw/dθz` by a central
/// difference, with and without the cross-connection (measured, printed).
#[test]
fn yaw_stiffness_of_the_two_sided_vehicle() {
    use maglev_damping::network::steady::network_steady_dofs;
    let speed = 139.0;
    let z = coil(Wall::Left).null_z - 0.03;
    let magnets = net_magnets::sidewall_rows(&magnet_row(Wall::Left), Pairing::Mirror);
    let reduced = |spec: UnitSpec| NetworkModel {
        tolerance: 1e-6,
        ..sidewall_model(spec, magnets.clone(), 16)
    };
    let cross = reduced(figure_eight::cross_connected(
        &coil(Wall::Left),
        Pairing::Mirror,
        PITCH,
        None,
    ));
    let facing = reduced(figure_eight::facing(
        &coil(Wall::Left),
        Pairing::Mirror,
        PITCH,
    ));
    let d = 1e-3;
    let yaw = |m: &NetworkModel, t: f64| {
        let pose = Pose {
            q: [0.0, 0.0, z, 0.0, 0.0, t],
        };
        let t0 = std::time::Instant::now();
        let s = network_steady_dofs(m, speed, &pose, &[Dof::Yaw]);
        eprintln!(
            "  yaw {t}: Q_yaw {:.6e} N m ({:?})",
            s.moments[2],
            t0.elapsed()
        );
        assert!(s.state.energy_residual().abs() <= ENERGY_BALANCE);
        s.moments[2]
    };
    let k_cross = -(yaw(&cross, d) - yaw(&cross, -d)) / (2.0 * d);
    let k_facing = -(yaw(&facing, d) - yaw(&facing, -d)) / (2.0 * d);
    eprintln!("yaw stiffness -dQ_yaw/dθz: cross-connected {k_cross:.5e} N m/rad, facing {k_facing:.5e} N m/rad");
    assert!(k_cross > 0.0, "cross-connection: yaw restoring");
    assert!(k_cross > k_facing);
}

/// The spectral and moving-window steady states of a network (independent routes: ring and
/// Fourier transform against the exact modal integration of a window of units and the fixed
/// point of its shifted period map, `network::steady::window`) agree to 1e-8: mean lift,
/// drag, lateral force and resistive power relative to the lift (the routes truncate at the
/// same influence edge, 1e-9 of the peak squared flux, and the window's tail and the ring
/// both keep free currents to 1e-9), every lift and drag sample relative to the mean lift;
/// the window's own energy balance closes to 1e-8. On the three shipped network cases (two
/// and three meshes a unit, mirror map) on and off the centre line, and today's flat coil as a
/// one-loop unit. Measured: 4.3e-12 (sidewall cases; window energy 1.2e-12), 2.1e-9 (the
/// flat coil, the window tolerance as for the coil rows' routes, `tests/steady_state.rs`).
#[test]
fn spectral_and_window_steady_states_agree() {
    use maglev_damping::network::from_case::network_model;
    use maglev_damping::network::steady::{network_steady, network_steady_window, NetworkModel};
    let mut models: Vec<(String, NetworkModel, f64)> = [
        "figure-eight-sidewall.toml",
        "figure-eight-cross-connected.toml",
        "scmaglev-like.toml",
    ]
    .iter()
    .map(|n| {
        (
            n.to_string(),
            network_model(&case(n)).unwrap().unwrap(),
            0.27,
        )
    })
    .collect();
    models.push((
        "flat one-loop unit".into(),
        NetworkModel::flat(&Case::default_case()).unwrap(),
        0.15,
    ));
    for (name, model, z) in &models {
        for (speed, y) in [(40.0, 0.0), (139.0, 0.003)] {
            let p = pose(y, *z);
            let spectral = network_steady(model, speed, &p).state;
            let window = network_steady_window(model, speed, &p).state;
            let scale = spectral.mean_lift().abs();
            let means = [
                (spectral.mean_lift(), window.mean_lift()),
                (spectral.mean_drag(), window.mean_drag()),
                (spectral.mean_lateral(), window.mean_lateral()),
                (
                    spectral.resistive_power / speed,
                    window.resistive_power / speed,
                ),
            ];
            let worst_mean = means
                .iter()
                .map(|(a, b)| (a - b).abs() / scale)
                .fold(0.0, f64::max);
            let worst_sample = spectral
                .lift
                .iter()
                .zip(&window.lift)
                .chain(spectral.drag.iter().zip(&window.drag))
                .map(|(a, b)| (a - b).abs() / scale)
                .fold(0.0, f64::max);
            eprintln!(
                "{name} at {speed} m/s, y {y}: means {worst_mean:.2e}, samples {worst_sample:.2e}, window energy {:.2e}",
                window.energy_residual()
            );
            assert!(
                worst_mean < 1e-8 && worst_sample < 1e-8,
                "{name} {speed}: {worst_mean:e} {worst_sample:e}"
            );
            assert!(window.energy_residual().abs() < 1e-8, "{name}");
        }
    }
}

/// `stability --check-time-domain` on a coil network (scmaglev-like, heave alone, 60 m/s): the
/// run on the mesh currents from 2.5 mm above the equilibrium fits a ζ within the fit's
/// half spread plus 1e-4 (the amplitude effect, `tests/network_timedomain.rs`) of the Floquet
/// ζ of the same output, with its energy balance below 1e-8. Measured: −0.010381 (spread
/// 1.2e-4) against −0.010400.
#[test]
fn stability_checks_the_time_domain_on_a_network() {
    let dir = tempfile::tempdir().unwrap();
    let text = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("cases/scmaglev-like.toml"),
    )
    .unwrap()
    .lines()
    .map(|l| {
        if l.starts_with("free_dofs") {
            "free_dofs = [\"z\"]"
        } else {
            l
        }
    })
    .collect::<Vec<_>>()
    .join("\n");
    let path = dir.path().join("heave.toml");
    std::fs::write(&path, text).unwrap();
    let out_dir = dir.path().join("out");
    let out = cli(&[
        "stability",
        path.to_str().unwrap(),
        "--speeds",
        "60",
        "--check-time-domain",
        "60",
        "--out",
        out_dir.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let json: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out_dir.join("stability.json")).unwrap()).unwrap();
    let td = &json["time_domain"][0];
    let (zeta, spread) = (
        td["zeta"].as_f64().unwrap(),
        td["half_spread"].as_f64().unwrap(),
    );
    let floquet = json["points"][0]["modes"][0]["zeta"].as_f64().unwrap();
    eprintln!("time domain ζ {zeta:.6} (spread {spread:.1e}) against Floquet {floquet:.6}");
    assert!(
        (zeta - floquet).abs() <= spread + 1e-4,
        "{zeta} vs {floquet}"
    );
    assert!(td["energy_residual"].as_f64().unwrap().abs() < 1e-8);
}
