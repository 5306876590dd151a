//! State layout, scaling and the right-hand side of the coupled equations in the local time
//! `τ ∈ [0, T]` of one coil period (module docs of [`crate::timedomain`]).
//!
//! State (scaled so that every component is of order one, and one absolute tolerance fits all):
//!
//! | slice | holds | scale |
//! |---|---|---|
//! | `0..n` | window coil currents `i_k`, row after row (`n = rows · window.n`); on a network the mesh currents, unit after unit | `I_ref` = peak steady current |
//! | `n..n+f` | free pose coordinates `q_a` (the bogie's, then a car body's) | `ℓ` = 1 cm (1e-2 rad) |
//! | `n+f..n+2f` | their rates `q̇_a` | `ℓ ω_ref`, `ω_ref = 10 s⁻¹` |
//! | `n+2f..n+2f+c` | controller states (the speed loop's integral of the speed error) | `ℓ` |
//! | `..+f` | `∫ q_a dτ` over the period | `ℓ T` |
//! | `..+5` | `∫ (F_p v, Σ R i², Q_z ż, c ż² + k_ad ẋ³, Σ c_s Δ̇²) dτ` over the period (the last only with a car body) | `R I_ref² T` |
//!
//! A free surge `x` is held as its departure `x - v τ` from the steady motion (and `ẋ - v`),
//! so that the window of coils moves with the steady motion as with the speed held.
//!
//! With a car body ([`crate::effects::suspension::CarBody`]) its free coordinates follow the
//! bogie's; its locked ones stay at its static pose over the initial gap, its `x` moves with
//! the steady motion `v τ` (held by the propulsion, whose power includes `-Q_body,x v`). The
//! elements' forces and the body's weight are [`Mechanics::suspension_forces`], the dampers'
//! power [`Mechanics::suspension_power`] (the fifth power integral).
//!
//! With one bogie per magnet row (`suspension.bogies = "per_row"`) the coordinates are every
//! bogie's free dofs in turn, then the body's; the first bogie's motion is `Instant::q`, the
//! others' `Instant::others`, and each coil's flux is the sum of its bogie parts
//! ([`Maglev::part`]) at their bogies' poses; forces and powers are summed over the bogies.
//!
//! The integrals restart from zero in every period, so their relative accuracy does not
//! degrade over a long run.
//!
//! Flux jets use [`JetOrder::Gradient`] over `[X, Y, Z]` plus the free rotations: for an
//! unrotated pose without free rotations this is the fast analytic route. Coils outside `|ξ| ≤ x_edge` get no voltage and no
//! force (as in the steady-state routes).
//!
//! On a coil network ([`Coupled::on_network`]) the circuits are the mesh currents of the window
//! units (module [`super::window`]) and the fluxes the exact mesh flux jets `φ = Cᵀ Wᵀ Ψ_loop`
//! of each unit at the current pose ([`loop_flux_grid`] over the units inside the edge,
//! [`mesh_flux_jets`]: value and gradient), the unit with its vehicle offset `ξ = x − j p`; the same
//! [`magnetic::flux_rate`] and [`magnetic::generalised_force`] per mesh, a unit outside
//! `|ξ| ≤ x_edge` getting neither.

use super::layout::Layout;
use super::window::Window;
use crate::effects::{magnetic, Mechanics};
use crate::geometry::{Dof, Pose, RectLoop};
use crate::inductance::JetOrder;
use crate::model::Maglev;
use crate::network::magnets::{loop_flux_grid, mesh_flux_jets, GridEval, OffsetGrid};
use crate::network::steady::NetworkModel;
use crate::ode::OdeSystem;

/// A bogie after the first (one bogie per magnet row): its pose, rates, magnetic and
/// suspension forces at one instant (SI).
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct BogieMotion {
    pub q: [f64; 6],
    pub qd: [f64; 6],
    pub gen: [f64; 6],
    pub suspension: [f64; 6],
}

/// Everything the state gives at one instant (SI); with several bogies `q`, `qd`, `gen` and
/// `suspension[0]` are the first bogie's and `others` hold the rest.
#[derive(Clone, Debug, Default)]
pub(crate) struct Instant {
    /// Pose, vehicle `x` relative to the window origin at `τ = 0`.
    pub q: [f64; 6],
    /// Pose rates (`x`: the speed).
    pub qd: [f64; 6],
    /// Generalised magnetic forces `Q_a`.
    pub gen: [f64; 6],
    /// `Σ R i²` (W).
    pub resistive: f64,
    /// Car body pose (its centre of mass; `x` relative to the window origin at `τ = 0`) and
    /// rates; zero without a car body.
    pub p: [f64; 6],
    /// Car body pose rates.
    pub pd: [f64; 6],
    /// Forces of the suspension elements and the car body's weight `[on the bogie, on the
    /// body]` ([`Mechanics::suspension_forces`]).
    pub suspension: [[f64; 6]; 2],
    /// The bogies after the first; empty with one bogie.
    pub others: Vec<BogieMotion>,
}

/// The coupled system of one period.
pub(crate) struct Coupled<'a> {
    pub model: &'a Maglev,
    pub window: &'a Window,
    pub layout: Layout,
    pub speed: f64,
    /// Values of the locked pose coordinates (x is replaced by `v τ`, plus the departure of
    /// a free surge).
    pub base: Pose,
    /// Values of the car body's locked coordinates (its static pose over the initial pose;
    /// `x` is replaced by `v τ`).
    pub body_base: [f64; 6],
    /// True while the pose is held at its initial value.
    pub held: bool,
    /// Inertia and mechanical effects of the free dofs: gravity, added damping and the
    /// constant trim forces ([`super::SimSpec::trim`]).
    pub mechanics: Mechanics,
    /// Where the circuits' flux jets come from.
    fluxes: Fluxes<'a>,
    dofs: Vec<Dof>,
    dpsi: Vec<f64>,
    /// The window currents (A), a buffer of the right-hand side.
    amps: Vec<f64>,
}

/// The flux jets of the window circuits: per coil row, per bogie its part model and the
/// row's coil 0 in the bogie's frame ([`Maglev::part`]; with one bogie the row model), moved
/// by the coil's offset; or the meshes of unit 0 of a coil network.
enum Fluxes<'a> {
    Parts(Vec<Vec<(Maglev, RectLoop)>>),
    Mesh(&'a NetworkModel),
}

impl<'a> Coupled<'a> {
    pub fn new(
        model: &'a Maglev,
        window: &'a Window,
        layout: Layout,
        speed: f64,
        base: Pose,
        trim: [f64; 6],
    ) -> Coupled<'a> {
        // Several bogies: `trim` is their total, each takes an equal share (the rows are
        // mirror images and the bogies' free dofs z and pitch, see `simulate`).
        let bogies = model.vehicle.n_bogies();
        let trim = trim.map(|t| t / bogies as f64);
        let mechanics = Mechanics::new(&model.vehicle, layout.free(), trim);
        let body_base = mechanics
            .body
            .as_ref()
            .map_or([0.0; 6], |b| b.static_pose(&base.q));
        // Lift, drag and lateral force are outputs even when locked; rotations only when free.
        let mut dofs = vec![Dof::X, Dof::Y, Dof::Z];
        dofs.extend(layout.free().iter().copied().filter(|d| d.is_rotation()));
        let n = layout.n();
        Coupled {
            model,
            window,
            layout,
            speed,
            base,
            body_base,
            held: false,
            mechanics,
            fluxes: Fluxes::Parts(
                (0..model.n_rows())
                    .map(|r| {
                        (0..bogies)
                            .map(|g| {
                                let part = model.part(r, g);
                                let coil = part.guideway.coil;
                                (part, coil)
                            })
                            .collect()
                    })
                    .collect(),
            ),
            dofs,
            dpsi: vec![0.0; n],
            amps: vec![0.0; n],
        }
    }

    /// The system with the mesh currents of the network `net` as its circuits (`window` from
    /// [`Window::mesh`]) instead of the coil rows of `model` (which gives the vehicle).
    pub fn on_network(mut self, net: &'a NetworkModel) -> Coupled<'a> {
        self.fluxes = Fluxes::Mesh(net);
        self
    }

    /// Forces and powers at local time `tau`; writes `dΨ_k/dt` into `dpsi`.
    pub fn evaluate(&self, tau: f64, y: &[f64], dpsi: &mut [f64]) -> Instant {
        let lay = &self.layout;
        let (q, qd) = self.bogie_motion(tau, y, 0);
        let mut out = Instant {
            q,
            qd,
            ..Instant::default()
        };
        for g in 1..self.mechanics.bogies {
            let (q, qd) = self.bogie_motion(tau, y, g);
            out.others.push(BogieMotion {
                q,
                qd,
                ..BogieMotion::default()
            });
        }
        if self.mechanics.body.is_some() {
            self.body_motion(tau, y, &mut out);
        }
        let currents: Vec<f64> = y[..lay.n()].iter().map(|y| y * lay.i_scale).collect();
        out.resistive = self.window.resistive_power(&currents);
        let pose = Pose { q: out.q };
        match &self.fluxes {
            Fluxes::Parts(parts) => self.part_fluxes(parts, &currents, dpsi, &mut out),
            Fluxes::Mesh(net) => self.mesh_fluxes(net, pose, &currents, dpsi, &mut out),
        }
        out
    }

    /// The offset `ξ = x - j p` of window coil `k` (row after row) from the vehicle at `x`,
    /// `None` beyond the influence edge (no voltage, no force).
    fn coil_offset(&self, k: usize, x: f64) -> Option<f64> {
        let j = self.window.j_rear + (k % self.window.n) as i64;
        let xi = x - j as f64 * self.window.pitch;
        (xi.abs() <= self.window.x_edge).then_some(xi)
    }

    /// Pose and rates of bogie `g` at local time `tau` from the state `y`: its free
    /// coordinates (a free surge held as its departure from the steady motion `x = v τ`), the
    /// locked ones from `base`.
    fn bogie_motion(&self, tau: f64, y: &[f64], g: usize) -> ([f64; 6], [f64; 6]) {
        let lay = &self.layout;
        let (mut q, mut qd) = (self.base.q, [0.0; 6]);
        q[0] = self.speed * tau;
        qd[0] = self.speed;
        let o = g * lay.free().len();
        for (a, d) in lay.free().iter().enumerate() {
            let (p, pd) = (
                y[lay.pos(o + a)] * lay.pose_scale(),
                y[lay.vel(o + a)] * lay.rate_scale(),
            );
            if *d == Dof::X {
                q[0] += p;
                qd[0] += pd;
            } else {
                q[d.index()] = p;
                qd[d.index()] = pd;
            }
        }
        (q, qd)
    }

    /// `dΨ_k/dt` of every window coil into `dpsi` and their forces added to the bogies'
    /// `gen`: each coil's flux is the sum over the bogies of their parts, each at its own
    /// bogie's pose (one part, the whole vehicle, with one bogie).
    fn part_fluxes(
        &self,
        parts: &[Vec<(Maglev, RectLoop)>],
        currents: &[f64],
        dpsi: &mut [f64],
        out: &mut Instant,
    ) {
        let wn = self.window.n;
        for (k, &i) in currents.iter().enumerate() {
            let Some(xi) = self.coil_offset(k, out.q[0]) else {
                dpsi[k] = 0.0;
                continue;
            };
            // -0.0 + x is x exactly: one bogie gives the part's rate bit for bit.
            let mut rate = -0.0;
            for (g, (part, coil)) in parts[k / wn].iter().enumerate() {
                let (q, qd) = match g {
                    0 => (out.q, out.qd),
                    _ => (out.others[g - 1].q, out.others[g - 1].qd),
                };
                let mut pose = Pose { q };
                pose.q[0] = xi;
                let jet = part.flux_jet(coil, &pose, &self.dofs, JetOrder::Gradient);
                rate += magnetic::flux_rate(&jet, &qd);
                let f = magnetic::generalised_force(i, &jet);
                let gen = match g {
                    0 => &mut out.gen,
                    _ => &mut out.others[g - 1].gen,
                };
                gen.iter_mut().zip(f).for_each(|(g, f)| *g += f);
            }
            dpsi[k] = rate;
        }
    }

    /// `dφ_k/dt` of every window mesh into `dpsi` and their forces added to `out.gen`: the
    /// mesh jets of each unit at its offset `ξ = x − j p` (module docs), the units inside the
    /// influence edge as one grid of offsets at the unit pitch
    /// ([`crate::network::magnets::loop_flux_grid`]: from the rows' base magnets when the pole
    /// pitch is whole pitches and the pose unrotated).
    fn mesh_fluxes(
        &self,
        net: &NetworkModel,
        mut pose: Pose,
        currents: &[f64],
        dpsi: &mut [f64],
        out: &mut Instant,
    ) {
        let (q, w) = (self.window.per_unit, &self.window);
        dpsi.iter_mut().for_each(|d| *d = 0.0);
        let xi = |u: usize| out.q[0] - (w.j_rear + u as i64) as f64 * w.pitch;
        let n_units = dpsi.len() / q;
        let inside = |u: &usize| xi(*u).abs() <= w.x_edge;
        let (Some(u_lo), Some(u_hi)) = ((0..n_units).find(inside), (0..n_units).rev().find(inside))
        else {
            return;
        };
        pose.q[0] = 0.0;
        let grid = OffsetGrid {
            origin: out.q[0],
            first: -(w.j_rear + u_hi as i64),
            step: w.pitch,
            count: u_hi - u_lo + 1,
        };
        let loops = loop_flux_grid(
            &net.unit,
            &net.magnets,
            &pose,
            &grid,
            &self.dofs,
            JetOrder::Gradient,
            GridEval::SERIAL_DIRECT,
        );
        for (i, loop_jets) in loops.iter().enumerate() {
            let u = u_hi - i;
            for (m, jet) in mesh_flux_jets(&net.unit, loop_jets).iter().enumerate() {
                dpsi[u * q + m] = magnetic::flux_rate(jet, &out.qd);
                let f = magnetic::generalised_force(currents[u * q + m], jet);
                out.gen.iter_mut().zip(f).for_each(|(g, f)| *g += f);
            }
        }
    }

    /// The car body's pose and rates in `out` (its free coordinates from the state, the
    /// locked ones from `body_base`, `x` with the steady motion) and the suspension forces.
    fn body_motion(&self, tau: f64, y: &[f64], out: &mut Instant) {
        let lay = &self.layout;
        out.p = self.body_base;
        out.p[0] = self.speed * tau;
        out.pd = [self.speed, 0.0, 0.0, 0.0, 0.0, 0.0];
        let nb = lay.state.n_bogie_coordinates();
        for (a, d) in lay.state.body.iter().enumerate() {
            out.p[d.index()] = y[lay.pos(nb + a)] * lay.pose_scale();
            out.pd[d.index()] = y[lay.vel(nb + a)] * lay.rate_scale();
        }
        if out.others.is_empty() {
            out.suspension = self
                .mechanics
                .suspension_forces(&out.q, &out.qd, &out.p, &out.pd);
            return;
        }
        let body = self
            .mechanics
            .body
            .as_ref()
            .expect("several bogies have a car body");
        let (q, qd) = (poses(out, |m| m.q, out.p), poses(out, |m| m.qd, out.pd));
        let all = body.forces_all(&q, &qd);
        out.suspension = [all[0], all[all.len() - 1]];
        for (o, f) in out.others.iter_mut().zip(&all[1..]) {
            o.suspension = *f;
        }
    }

    /// Mechanical energy of the bogies and the car body (J).
    pub fn mechanical_energy(&self, now: &Instant) -> f64 {
        let bogies: f64 = std::iter::once((now.q, now.qd))
            .chain(now.others.iter().map(|o| (o.q, o.qd)))
            .map(|(q, qd)| self.mechanics.energy(&q, &qd))
            .sum();
        bogies
            + self
                .mechanics
                .body_energy_all(&poses(now, |m| m.q, now.p), &now.pd)
    }

    /// Power of the suspension dampers over every bogie and the car body (W, negative).
    fn suspension_power(&self, now: &Instant) -> f64 {
        match &self.mechanics.body {
            Some(b) if !now.others.is_empty() => b.damper_power_all(&poses(now, |m| m.qd, now.pd)),
            _ => self.mechanics.suspension_power(&now.qd, &now.pd),
        }
    }
}

/// The poses (or rates, by `pick`) of every bogie of `now`, the first's from
/// `(q, qd)` as `pick` reads a [`BogieMotion`], then `last` (the car body's).
fn poses(now: &Instant, pick: impl Fn(&BogieMotion) -> [f64; 6], last: [f64; 6]) -> Vec<[f64; 6]> {
    let first = BogieMotion {
        q: now.q,
        qd: now.qd,
        ..BogieMotion::default()
    };
    std::iter::once(pick(&first))
        .chain(now.others.iter().map(&pick))
        .chain(std::iter::once(last))
        .collect()
}

impl Coupled<'_> {
    /// The propulsion power: `F_p ẋ` of a free surge, else the force that holds the speed
    /// times the held speed (`-(Q_x + Q_s,x) v`, magnetic and suspension forces); plus the
    /// power that holds a car body's `x` at the steady motion, `-Q_body,x v` (with the bogie
    /// held too, the elements' two `x` forces cancel: the drag power `-Q_x v`).
    pub fn propulsion_power(&self, now: &Instant, ctrl: &[f64]) -> f64 {
        let x = Dof::X.index();
        let body = -now.suspension[1][x] * self.speed;
        // The other bogies' x is held too (the surge is not free with several bogies).
        let others: f64 = now
            .others
            .iter()
            .map(|o| -(o.gen[x] + o.suspension[x]) * self.speed)
            .sum();
        if self.layout.free().contains(&Dof::X) {
            self.mechanics.propulsion_power(&now.qd, ctrl) + body
        } else {
            -(now.gen[x] + now.suspension[0][x]) * self.speed + body + others
        }
    }
}

impl OdeSystem for Coupled<'_> {
    fn dim(&self) -> usize {
        self.layout.dim()
    }

    fn rhs(&mut self, tau: f64, y: &[f64], dydt: &mut [f64]) {
        let mut dpsi = std::mem::take(&mut self.dpsi);
        let now = self.evaluate(tau, y, &mut dpsi);
        let lay = &self.layout;
        let mut amps = std::mem::take(&mut self.amps);
        amps.iter_mut()
            .zip(&y[..lay.n()])
            .for_each(|(a, y)| *a = y * lay.i_scale);
        self.window
            .driving_voltages(&amps, &dpsi, &mut dydt[..lay.n()]);
        self.amps = amps;
        for block in dydt[..lay.n()].chunks_exact_mut(self.window.n) {
            self.window.solve_in_place(block);
        }
        dydt[..lay.n()].iter_mut().for_each(|d| *d /= lay.i_scale);
        self.dpsi = dpsi;

        // Generalised forces: magnetic + the mechanical effects (trim, exact gravity, damper);
        // accelerations M^{-1} F of the free dofs (M constant).
        let mech = &self.mechanics;
        let ctrl = lay.controllers(y);
        let total = |q: &[f64; 6], qd: &[f64; 6], gen: &[f64; 6], on: &[f64; 6]| {
            let mut force = mech.force(q, qd, &ctrl);
            for (f, (g, s)) in force.iter_mut().zip(gen.iter().zip(on)) {
                *f += g + s;
            }
            force
        };
        let [on_bogie, on_body] = now.suspension;
        let force = total(&now.q, &now.qd, &now.gen, &on_bogie);
        let mut losses = -mech.nonconservative_power(&now.q, &now.qd);
        let acc = if now.others.is_empty() {
            mech.accelerations(&force, &on_body)
        } else {
            let mut forces = vec![force];
            for o in &now.others {
                forces.push(total(&o.q, &o.qd, &o.gen, &o.suspension));
                losses -= mech.nonconservative_power(&o.q, &o.qd);
            }
            mech.accelerations_all(&forces, &on_body)
        };
        for (a, acc) in acc.iter().enumerate() {
            let acc = if self.held { 0.0 } else { *acc };
            let (q, qd) = lay.departure(&now, a, self.speed, tau);
            dydt[lay.pos(a)] = qd / lay.pose_scale();
            dydt[lay.vel(a)] = acc / lay.rate_scale();
            dydt[lay.qint(a)] = q / (lay.pose_scale() * lay.period);
        }
        for (c, rate) in mech.controller_rate(&now.qd, &ctrl).iter().enumerate() {
            dydt[lay.state.ctrl(c)] = rate / lay.pose_scale();
        }
        let z = Dof::Z.index();
        let vertical =
            now.gen[z] * now.qd[z] + now.others.iter().map(|o| o.gen[z] * o.qd[z]).sum::<f64>();
        let powers = [
            self.propulsion_power(&now, &ctrl),
            now.resistive,
            vertical,
            losses,
            -self.suspension_power(&now),
        ];
        for (p, value) in powers.iter().enumerate().take(lay.powers()) {
            dydt[lay.power(p)] = value / lay.e_scale;
        }
    }
}
