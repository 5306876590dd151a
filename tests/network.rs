//! Guideway coil networks (`maglev_damping::network`): today's flat coil as a one-loop unit,
//! cycle bases, the null-flux figure-eight, the cross-connected pair, close conductors, the
//! sidewall geometry.

use maglev_damping::case::Case;
use maglev_damping::geometry::{Dof, Pose, RectLoop, Segment};
use maglev_damping::guideway::Guideway;
use maglev_damping::inductance::{circuit_jet, mutual_jet, JetOrder};
use maglev_damping::network::close::{CloseConductors, SectionModel};
use maglev_damping::network::figure_eight::{self, FigureEight, Pairing};
use maglev_damping::network::loops::{PlaneLoop, Wall};
use maglev_damping::network::topology::TopologyError;
use maglev_damping::network::unit::{
    Branch, Conductor, Unit, UnitError, UnitLoop, UnitOptions, UnitSpec,
};
use nalgebra::{DMatrix, DVector, Point3};
use num_complex::Complex64;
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

fn assert_spd(l: &DMatrix<f64>, what: &str) {
    let asym = (l - l.transpose()).amax() / l.amax();
    assert!(asym <= 1e-15, "{what}: asymmetry {asym:e}");
    assert!(
        l.clone().cholesky().is_some(),
        "{what}: not positive definite"
    );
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
        let diff = (unit.mesh_window_matrix(n) - g.window_matrix(n)).amax();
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
        assert_eq!(
            c.clone().svd(false, false).rank(1e-9),
            c.ncols(),
            "full column rank"
        );
        assert_eq!((t.incidence() * c).amax(), 0.0, "current law in every mesh");
        assert_spd(&unit.mesh_inductance[0], "L_mesh");
        assert_spd(&unit.mesh_window_matrix(12), "window L_mesh");
        assert_spd(&unit.mesh_resistance, "R_mesh");
        for theta in [0.0, 1.0, 3.0] {
            let s = unit.mesh_symbol(theta);
            let herm = (&s - s.adjoint()).camax();
            assert!(herm <= 1e-15 * s.camax(), "symbol Hermitian");
            let eig = s.symmetric_eigenvalues();
            assert!(eig.iter().all(|e| *e > 0.0), "symbol positive: {eig}");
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
        let t = DMatrix::from_row_slice(3, 3, &[1.0, 0.0, 1.0, 0.0, 1.0, 0.0, 0.0, 1.0, 1.0]);
        let recombined = built(UnitSpec {
            meshes: Some(&given.basis * t),
            ..given.spec.clone()
        });
        assert_eq!(fundamental.basis == given.basis, cable.is_some());
        let nb = given.topology.n_branches();
        let e = DVector::from_fn(nb, |b, _| Complex64::new(1.0 + b as f64, 0.5 - b as f64));
        let omega = 300.0;
        let response = |u: &Unit| {
            let c = u.basis.map(|v| Complex64::new(v, 0.0));
            let z = u.branch_resistance.map(|v| Complex64::new(v, 0.0))
                + u.branch_inductance[0].map(|v| Complex64::new(0.0, omega * v));
            let zm = c.transpose() * z * &c;
            &c * zm.lu().solve(&(c.transpose() * &e)).unwrap()
        };
        let a = response(&given);
        for other in [&fundamental, &recombined] {
            let b = response(other);
            assert!((&a - &b).camax() <= 1e-12 * a.camax(), "{cable:?}");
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
        unit.loop_fluxes(0, &[(&m, 1.0)]).amax()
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
fn cross_fluxes(unit: &Unit, pairing: Pairing, x: f64, dy: f64, dz: f64) -> DVector<f64> {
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
                unit.loop_fluxes(0, &[(&m, 1.0)]).amax()
            };
            for k in -12..=12 {
                let x = 0.1 * k as f64;
                let s = scale(0.0);
                // Centred: every mesh flux vanishes.
                let c = cross_fluxes(&unit, pairing, x, 0.0, 0.0);
                assert!(c.amax() <= 1e-13 * s, "centred {c}");
                // Vertical offset alone: equal levitation fluxes and EMFs, no guidance.
                let dz = 0.02;
                let f = cross_fluxes(&unit, pairing, x, 0.0, dz);
                assert!(
                    (f[0] - f[1]).abs() <= 1e-12 * s && f[2].abs() <= 1e-13 * s,
                    "{f}"
                );
                let emf = -v
                    * (cross_fluxes(&unit, pairing, x + h, 0.0, dz)
                        - cross_fluxes(&unit, pairing, x - h, 0.0, dz))
                    / (2.0 * h);
                // Round-off of a central difference: ~1e-16 s v / h.
                let tol = 1e-12 * s * v / h;
                assert!(
                    (emf[0] - emf[1]).abs() <= tol && emf[2].abs() <= tol,
                    "{emf}"
                );
                // Lateral offset alone (towards the right wall): no levitation flux, the
                // guidance flux odd in the offset, Ψ_g = Ψ_UL − Ψ_UR of the sign of −Ψ_UL(0).
                let dy = 0.01;
                let g = cross_fluxes(&unit, pairing, x, dy, 0.0);
                let g_back = cross_fluxes(&unit, pairing, x, -dy, 0.0);
                assert!(g[0].abs() <= 1e-13 * s && g[1].abs() <= 1e-13 * s, "{g}");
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
                    let mut i = DVector::zeros(3);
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
        unit.loop_fluxes(0, &[(&m, 1.0)]).amax()
    };
    let fluxes = |dy: f64, dz: f64| cross_fluxes(&unit, Pairing::Mirror, 0.0, dy, dz);
    assert!(
        fluxes(0.01, 0.0).amax() <= 1e-13 * s,
        "lateral offset alone: no EMF"
    );
    let sag = -0.03;
    let centred = fluxes(0.0, sag);
    assert!((centred[0] - centred[1]).abs() <= 1e-12 * s);
    let (a, b) = (fluxes(0.005, sag), fluxes(0.01, sag));
    // Right side (index 1) nearer: larger; the share grows linearly with the offset.
    let share = |f: &DVector<f64>| (f[1] - f[0]) / (f[1] + f[0]);
    // Odd in the offset: the ratio at 1 cm and 5 mm is 2 up to (dy / lateral gap)^2 (measured
    // 1.9964).
    assert!(share(&a) > 0.0 && (share(&b) / share(&a) - 2.0).abs() < 5e-3);
    eprintln!(
        "sag 3 cm: levitation flux {:e} Wb/A per side; at dy 1 cm the right/left difference is {:.4} of the sum",
        centred[0],
        share(&b)
    );
}
