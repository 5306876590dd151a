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
//! The integrals restart from zero in every period, so their relative accuracy does not
//! degrade over a long run.
//!
//! Flux jets use [`JetOrder::Gradient`] over `[X, Y, Z]` plus the free rotations: for an
//! unrotated pose without free rotations this is the fast analytic route. Coils outside `|ξ| ≤ x_edge` get no voltage and no
//! force (as in the steady-state routes).
//!
//! On a coil network ([`Coupled::on_network`]) the circuits are the mesh currents of the window
//! units (module [`super::window`]) and the fluxes the exact mesh flux jets `φ = Cᵀ Wᵀ Ψ_loop`
//! of each unit at the current pose ([`loop_flux_jets`], [`mesh_flux_jets`]: value and
//! gradient), the unit with its vehicle offset `ξ = x − j p`; the same
//! [`magnetic::flux_rate`] and [`magnetic::generalised_force`] per mesh, a unit outside
//! `|ξ| ≤ x_edge` getting neither.

use super::window::Window;
use crate::effects::{magnetic, Mechanics, StateLayout};
use crate::geometry::{Dof, Pose, RectLoop};
use crate::inductance::JetOrder;
use crate::model::Maglev;
use crate::network::magnets::{loop_flux_jets, mesh_flux_jets, MagnetCircuits};
use crate::network::steady::NetworkModel;
use crate::ode::OdeSystem;

/// Length scale of translations (m) and angles (rad) in the scaled state.
const POSE_SCALE: f64 = 1e-2;
/// Rate scale of the pose velocities (1/s).
const RATE_SCALE: f64 = 10.0;
/// Number of power integrals: propulsion, resistive, vertical, damper, and with a car body
/// its suspension dampers' ([`Layout::powers`]).
pub(crate) const N_POWERS: usize = 5;

/// Offsets and scales of the state vector: the shared [`StateLayout`] (currents, free
/// coordinates, rates), then the period integrals of the coordinates and of the powers.
#[derive(Clone, Debug)]
pub(crate) struct Layout {
    pub state: StateLayout,
    pub i_scale: f64,
    pub e_scale: f64,
    pub period: f64,
}

impl Layout {
    /// Window coil currents of all rows.
    pub fn n(&self) -> usize {
        self.state.coils
    }
    pub fn free(&self) -> &[Dof] {
        &self.state.free
    }
    pub fn nf(&self) -> usize {
        self.state.nf()
    }
    pub fn dim(&self) -> usize {
        self.state.dim() + self.nf() + self.powers()
    }
    /// Power integrals in the state: [`N_POWERS`] with a car body, one fewer without (so
    /// that a rigid vehicle's runs are those of the state without the suspension's).
    pub fn powers(&self) -> usize {
        N_POWERS - usize::from(self.state.body.is_empty())
    }
    pub fn pos(&self, a: usize) -> usize {
        self.state.pos(a)
    }
    pub fn vel(&self, a: usize) -> usize {
        self.state.vel(a)
    }
    pub fn qint(&self, a: usize) -> usize {
        self.state.dim() + a
    }
    pub fn power(&self, p: usize) -> usize {
        self.state.dim() + self.nf() + p
    }
    pub fn pose_scale(&self) -> f64 {
        POSE_SCALE
    }
    pub fn rate_scale(&self) -> f64 {
        POSE_SCALE * RATE_SCALE
    }
    /// The controller states (SI: m) of the scaled state `y`.
    pub fn controllers(&self, y: &[f64]) -> Vec<f64> {
        y[self.state.controller_block()]
            .iter()
            .map(|s| s * POSE_SCALE)
            .collect()
    }
    /// Coordinate `a` (the bogie's free dofs, then the car body's) and its rate as the state
    /// holds them: their values, or for a free surge its departure `x - v τ`, `ẋ - v` from
    /// the steady motion.
    pub fn departure(&self, now: &Instant, a: usize, speed: f64, tau: f64) -> (f64, f64) {
        let Some(d) = self.state.bogie_dof(a) else {
            let d = self.state.body[a - self.free().len()].index();
            return (now.p[d], now.pd[d]);
        };
        let (q, qd) = (now.q[d.index()], now.qd[d.index()]);
        if d == Dof::X {
            (q - speed * tau, qd - speed)
        } else {
            (q, qd)
        }
    }
}

/// Everything the state gives at one instant (SI).
#[derive(Clone, Copy, Debug, Default)]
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

/// The flux jets of the window circuits: of coil 0 of each row (moved by the coil's offset),
/// or of the meshes of unit 0 of a coil network.
enum Fluxes<'a> {
    Rows(Vec<RectLoop>),
    Mesh {
        net: &'a NetworkModel,
        magnets: MagnetCircuits,
    },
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
            fluxes: Fluxes::Rows(model.rows().iter().map(|r| r.guideway.coil).collect()),
            dofs,
            dpsi: vec![0.0; n],
            amps: vec![0.0; n],
        }
    }

    /// The system with the mesh currents of the network `net` as its circuits (`window` from
    /// [`Window::mesh`]) instead of the coil rows of `model` (which gives the vehicle).
    pub fn on_network(mut self, net: &'a NetworkModel) -> Coupled<'a> {
        self.fluxes = Fluxes::Mesh {
            net,
            magnets: MagnetCircuits::new(&net.magnets),
        };
        self
    }

    /// Forces and powers at local time `tau`; writes `dΨ_k/dt` into `dpsi`.
    pub fn evaluate(&self, tau: f64, y: &[f64], dpsi: &mut [f64]) -> Instant {
        let lay = &self.layout;
        let mut out = Instant {
            q: self.base.q,
            ..Instant::default()
        };
        out.q[0] = self.speed * tau;
        out.qd[0] = self.speed;
        for (a, d) in lay.free().iter().enumerate() {
            // A free surge is held as its departure from the steady motion `x = v τ`.
            let (q, qd) = (
                y[lay.pos(a)] * lay.pose_scale(),
                y[lay.vel(a)] * lay.rate_scale(),
            );
            if *d == Dof::X {
                out.q[0] += q;
                out.qd[0] += qd;
            } else {
                out.q[d.index()] = q;
                out.qd[d.index()] = qd;
            }
        }
        if self.mechanics.body.is_some() {
            self.body_motion(tau, y, &mut out);
        }
        let currents: Vec<f64> = y[..lay.n()].iter().map(|y| y * lay.i_scale).collect();
        out.resistive = self.window.resistive_power(&currents);
        let pose = Pose { q: out.q };
        match &self.fluxes {
            Fluxes::Rows(coils) => self.row_fluxes(coils, pose, &currents, dpsi, &mut out),
            Fluxes::Mesh { net, magnets } => {
                self.mesh_fluxes(net, magnets, pose, &currents, dpsi, &mut out)
            }
        }
        out
    }

    /// `dΨ_k/dt` of every window coil into `dpsi` and their forces added to `out.gen`.
    fn row_fluxes(
        &self,
        coils: &[RectLoop],
        mut pose: Pose,
        currents: &[f64],
        dpsi: &mut [f64],
        out: &mut Instant,
    ) {
        let wn = self.window.n;
        for (k, &i) in currents.iter().enumerate() {
            let xi = out.q[0] - (self.window.j_rear + (k % wn) as i64) as f64 * self.window.pitch;
            if xi.abs() > self.window.x_edge {
                dpsi[k] = 0.0;
                continue;
            }
            pose.q[0] = xi;
            let jet = self
                .model
                .flux_jet(&coils[k / wn], &pose, &self.dofs, JetOrder::Gradient);
            dpsi[k] = magnetic::flux_rate(&jet, &out.qd);
            let q = magnetic::generalised_force(i, &jet);
            out.gen.iter_mut().zip(q).for_each(|(g, q)| *g += q);
        }
    }

    /// `dφ_k/dt` of every window mesh into `dpsi` and their forces added to `out.gen`: the
    /// mesh jets of each unit at its offset `ξ = x − j p` (module docs).
    fn mesh_fluxes(
        &self,
        net: &NetworkModel,
        magnets: &MagnetCircuits,
        mut pose: Pose,
        currents: &[f64],
        dpsi: &mut [f64],
        out: &mut Instant,
    ) {
        let q = self.window.per_unit;
        for (u, block) in dpsi.chunks_exact_mut(q).enumerate() {
            let xi = out.q[0] - (self.window.j_rear + u as i64) as f64 * self.window.pitch;
            if xi.abs() > self.window.x_edge {
                block.iter_mut().for_each(|d| *d = 0.0);
                continue;
            }
            pose.q[0] = xi;
            let loops =
                loop_flux_jets(&net.unit, magnets, 0, &pose, &self.dofs, JetOrder::Gradient);
            for (m, jet) in mesh_flux_jets(&net.unit, &loops).iter().enumerate() {
                block[m] = magnetic::flux_rate(jet, &out.qd);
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
        let nb = lay.free().len();
        for (a, d) in lay.state.body.iter().enumerate() {
            out.p[d.index()] = y[lay.pos(nb + a)] * lay.pose_scale();
            out.pd[d.index()] = y[lay.vel(nb + a)] * lay.rate_scale();
        }
        out.suspension = self
            .mechanics
            .suspension_forces(&out.q, &out.qd, &out.p, &out.pd);
    }

    /// Mechanical energy of the bogie and the car body (J).
    pub fn mechanical_energy(&self, now: &Instant) -> f64 {
        self.mechanics.energy(&now.q, &now.qd) + self.mechanics.body_energy(&now.q, &now.p, &now.pd)
    }
}

impl Coupled<'_> {
    /// The propulsion power: `F_p ẋ` of a free surge, else the force that holds the speed
    /// times the held speed (`-(Q_x + Q_s,x) v`, magnetic and suspension forces); plus the
    /// power that holds a car body's `x` at the steady motion, `-Q_body,x v` (with the bogie
    /// held too, the elements' two `x` forces cancel: the drag power `-Q_x v`).
    pub fn propulsion_power(&self, now: &Instant, ctrl: &[f64]) -> f64 {
        let x = Dof::X.index();
        let body = -now.suspension[1][x] * self.speed;
        if self.layout.free().contains(&Dof::X) {
            self.mechanics.propulsion_power(&now.qd, ctrl) + body
        } else {
            -(now.gen[x] + now.suspension[0][x]) * self.speed + body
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
        let mut force = mech.force(&now.q, &now.qd, &ctrl);
        let [on_bogie, on_body] = now.suspension;
        for (f, (g, s)) in force.iter_mut().zip(now.gen.iter().zip(on_bogie)) {
            *f += g + s;
        }
        let losses = -mech.nonconservative_power(&now.q, &now.qd);
        let acc = mech.accelerations(&force, &on_body);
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
        let vertical = now.gen[Dof::Z.index()] * now.qd[Dof::Z.index()];
        let powers = [
            self.propulsion_power(&now, &ctrl),
            now.resistive,
            vertical,
            losses,
            -mech.suspension_power(&now.qd, &now.pd),
        ];
        for (p, value) in powers.iter().enumerate().take(lay.powers()) {
            dydt[lay.power(p)] = value / lay.e_scale;
        }
    }
}
