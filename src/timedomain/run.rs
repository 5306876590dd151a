//! [`simulate`]: integrate the coupled equations period by period on the moving window.
//!
//! Each coil period is one call of the crate's DOP853 ([`crate::ode::integrate`], error control
//! on the scaled state of module `rhs`, the step size carried over between periods). Between
//! periods the window shifts by one coil; the energy of the leaving coil is booked, and the
//! period integrals (`∫ q dτ`, power integrals) are collected and restarted from zero.
//! Output: [`Sample`](super::Sample)s at `samples_per_period` equally spaced times of every period (plus the
//! final time), and one [`PeriodMean`] per period, collected as [`super::record`] describes.

use super::energy::EnergyBudget;
use super::layout::{Layout, N_POWERS};
use super::record::{currents, period_mean, Collector, PeriodMean, Run, RunStats};
use super::rhs::Coupled;
use super::window::Window;
use super::{SimError, SimSpec, Start};
use crate::effects::StateLayout;
use crate::geometry::{Dof, Pose};
use crate::inductance::JetOrder;
use crate::model::Maglev;
use crate::network::steady::{mesh_currents, MeshProfile, MeshRing, NetworkModel};
use crate::ode::{integrate, Options};
use crate::stability::linear::PULSE_SAMPLES;
use crate::steady::steady_spectral_grid;

/// Step attempts allowed per coil period.
const MAX_STEPS_PER_PERIOD: usize = 200_000;

/// Largest departure of a free surge from the steady motion, in coil pitches: the window of
/// coils moves with the steady motion and reaches one pitch beyond the influence edge, so the
/// departure must stay well inside that pitch.
pub const SURGE_DRIFT_PITCHES: f64 = 0.5;

/// Integrate `spec` on `model`; `progress(done, total)` is called after every coil period.
pub fn simulate(
    model: &Maglev,
    spec: &SimSpec,
    progress: &mut dyn FnMut(usize, usize),
) -> Result<Run, SimError> {
    check(spec)?;
    let sideways = |d: &Dof| !matches!(d, Dof::Z | Dof::Pitch);
    if model.vehicle.n_bogies() > 1 && model.vehicle.free_dofs.iter().any(sideways) {
        return Err(SimError::Input(format!(
            "the time domain on {} bogies takes the bogies' free dofs among z and pitch (their mean forces then agree, so they share the trim); vehicle.free_dofs = {:?}",
            model.vehicle.n_bogies(),
            model.vehicle.free_dof_names()
        )));
    }
    let window = Window::new(model, spec.initial_gap);
    let pulses: Vec<_> = model
        .rows()
        .iter()
        .map(|row| steady_spectral_grid(row, spec.speed, spec.initial_gap, PULSE_SAMPLES).1)
        .collect();
    let layout = layout_of(model, spec, &window, &pulses);
    let base = initial_pose(spec);
    let mut sys = Coupled::new(model, &window, layout, spec.speed, base, spec.trim);
    if model.vehicle.free_dofs.contains(&Dof::X) {
        let base_thrust = steady_thrust(model, spec, &sys);
        sys.mechanics.set_operating_point(spec.speed, base_thrust);
    }
    let tau_slow = model.guideway.slowest_time_constant();
    integrate_run(sys, spec, &pulses, tau_slow, progress)
}

/// Integrate `spec` on the mesh currents of the coil network `net` ([`Window::mesh`], module
/// `rhs`), `model` giving the vehicle (mass, free dofs, mechanics); the steady start is the
/// network's spectral mesh currents at the initial height ([`mesh_pulses`]). A free surge and
/// a car body are not handled on a network ([`SimError::Input`]).
pub fn simulate_network(
    model: &Maglev,
    net: &NetworkModel,
    spec: &SimSpec,
    progress: &mut dyn FnMut(usize, usize),
) -> Result<Run, SimError> {
    check(spec)?;
    if model.vehicle.free_dofs.contains(&Dof::X) {
        return Err(SimError::Input(
            "a free surge is not simulated on a coil network".into(),
        ));
    }
    if model.vehicle.body.is_some() {
        return Err(SimError::Input(
            "a car body is not simulated on a coil network".into(),
        ));
    }
    let window = Window::mesh(net, &Pose::at(0.0, spec.initial_gap));
    let pulses = mesh_pulses(net, spec.speed, spec.initial_gap, window.x_edge);
    let layout = layout_of(model, spec, &window, &pulses);
    let base = initial_pose(spec);
    let sys = Coupled::new(model, &window, layout, spec.speed, base, spec.trim).on_network(net);
    integrate_run(sys, spec, &pulses, net.slowest_time_constant(), progress)
}

/// The steady mesh currents of `net` at `speed` and height `z` (`y = 0`, no rotation), one
/// pulse per mesh on [`PULSE_SAMPLES`] samples per period: the spectral ring of
/// [`crate::network::steady::mesh_currents`] driven by the mesh jets to `x_edge`.
pub fn mesh_pulses(
    net: &NetworkModel,
    speed: f64,
    z: f64,
    x_edge: f64,
) -> Vec<crate::steady::PulseGrid> {
    let s_per = PULSE_SAMPLES;
    let pose = Pose::at(0.0, z);
    let step = net.pitch() / s_per as f64;
    let profile = MeshProfile::new(net, &pose, step, x_edge, &[Dof::X], JetOrder::Gradient);
    let ring = MeshRing::new(net, speed, x_edge, s_per);
    mesh_currents(net, speed, &profile, &ring)
        .into_iter()
        .map(|g| crate::steady::PulseGrid {
            dt: ring.dt,
            k0: ring.k0,
            g,
        })
        .collect()
}

/// The pose at `t = 0`: the initial gap (height) and the offsets of `y` and the rotations.
fn initial_pose(spec: &SimSpec) -> Pose {
    let mut base = Pose::at(0.0, spec.initial_gap);
    for a in [Dof::Y, Dof::Roll, Dof::Pitch, Dof::Yaw] {
        base.q[a.index()] = spec.initial_offset[a.index()];
    }
    base
}

/// The run of `sys` from the steady currents `pulses` (one per row, or per mesh): initial
/// state, the periods, the energy budget; `tau_slow` the circuits' slowest time constant.
fn integrate_run(
    mut sys: Coupled<'_>,
    spec: &SimSpec,
    pulses: &[crate::steady::PulseGrid],
    tau_slow: f64,
    progress: &mut dyn FnMut(usize, usize),
) -> Result<Run, SimError> {
    let (window, layout) = (sys.window, sys.layout.clone());
    let period = layout.period;
    let n_all = layout.n();
    let mut y = initial_state(spec, &layout, window, pulses, &sys.base);
    let nb = layout.state.n_bogie_coordinates();
    for (a, d) in layout.state.body.iter().enumerate() {
        let start = sys.body_base[d.index()] + spec.body_offset[d.index()];
        y[layout.pos(nb + a)] = start / layout.pose_scale();
    }

    let s_per = spec.samples_per_period.max(1);
    let times: Vec<f64> = (0..s_per)
        .map(|s| s as f64 * period / s_per as f64)
        .collect();
    let out = Collector::new(spec.periods * s_per + 1);
    let first = sys.evaluate(0.0, &y, &mut vec![0.0; n_all]);
    let energy = EnergyBudget {
        stored_start: window.stored_energy_rows(&currents(&y, &layout)),
        mechanical_start: sys.mechanical_energy(&first),
        ..EnergyBudget::default()
    };
    let mut opts = Options {
        rtol: spec.rtol,
        atol: spec.rtol,
        max_steps: MAX_STEPS_PER_PERIOD,
        ..Options::default()
    };
    let mut acc = Accumulated {
        out,
        means: Vec::with_capacity(spec.periods),
        energy,
        stats: RunStats::default(),
    };
    for m in 0..spec.periods {
        sys.held = m < spec.hold_periods;
        run_period(&mut sys, &mut y, (&mut opts, &times), (spec, m), &mut acc)?;
        progress(m + 1, spec.periods);
    }
    let Accumulated {
        out,
        means,
        mut energy,
        stats,
    } = acc;
    let last = sys.evaluate(0.0, &y, &mut vec![0.0; n_all]);
    energy.stored_end = window.stored_energy_rows(&currents(&y, &layout));
    energy.mechanical_end = sys.mechanical_energy(&last);
    let final_currents = currents(&y, &layout);
    Ok(Run {
        spec: spec.clone(),
        period,
        window: window.clone(),
        samples: out.samples,
        means,
        energy,
        stats,
        final_currents,
        weight: sys.model.vehicle.total_weight(),
        body_free: layout.state.body.clone(),
        slowest_time_constant: tau_slow,
    })
}

/// The state layout of a run: its scales from the peak steady current of `pulses`, the
/// period from the window's pitch.
fn layout_of(
    model: &Maglev,
    spec: &SimSpec,
    window: &Window,
    pulses: &[crate::steady::PulseGrid],
) -> Layout {
    let period = window.pitch / spec.speed;
    let i_ref = pulses
        .iter()
        .flat_map(|p| p.g.iter())
        .fold(0.0_f64, |m, g| m.max(g.abs()))
        .max(f64::MIN_POSITIVE);
    let n_all = window.n * pulses.len() / window.per_unit;
    let controllers = model.vehicle.thrust_law.controller_states();
    Layout {
        state: StateLayout::new(n_all, &model.vehicle.free_dofs, controllers)
            .with_body(model.vehicle.body.as_ref().map_or(&[][..], |b| &b.free[..]))
            .with_bogies(model.vehicle.n_bogies()),
        i_scale: i_ref,
        e_scale: window.resistance_scale() * i_ref * i_ref * period,
        period,
    }
}

/// What the periods of a run accumulate: samples, period means, the energy budget, work counts.
struct Accumulated {
    out: Collector,
    means: Vec<PeriodMean>,
    energy: EnergyBudget,
    stats: RunStats,
}

/// Coil period `m` of `spec`: integrate it (error control `opts`, dense output at `times`),
/// collect its samples, mean and power integrals, restart the period integrals, book the
/// energy of the leaving coil and shift the window.
fn run_period(
    sys: &mut Coupled<'_>,
    y: &mut [f64],
    (opts, times): (&mut Options, &[f64]),
    (spec, m): (&SimSpec, usize),
    acc: &mut Accumulated,
) -> Result<(), SimError> {
    let layout = sys.layout.clone();
    let (period, n_all) = (layout.period, layout.n());
    let y_start = y.to_vec();
    let mut raw: Vec<(f64, Vec<f64>)> = Vec::with_capacity(times.len());
    let st = integrate(sys, 0.0, y, period, opts, times, |tau, state| {
        raw.push((tau, state.to_vec()))
    })
    .map_err(|source| SimError::Ode { period: m, source })?;
    opts.h_init = st.h_last.abs();
    acc.stats.steps += st.accepted;
    acc.stats.rejected += st.rejected;
    acc.stats.rhs_evals += st.rhs_evals;
    let t0 = m as f64 * period;
    for (tau, state) in &raw {
        acc.out.push(sys, t0, *tau, state);
    }
    if m + 1 == spec.periods {
        acc.out.push(sys, t0, period, y);
    }
    acc.means
        .push(period_mean(&layout, &y_start, y, t0, spec, &sys.body_base));
    let mut powers = [0.0; N_POWERS];
    for (p, w) in powers.iter_mut().enumerate().take(layout.powers()) {
        *w = y[layout.power(p)] * layout.e_scale;
        y[layout.power(p)] = 0.0;
    }
    acc.energy.add_period(powers);
    (0..layout.nf()).for_each(|a| y[layout.qint(a)] = 0.0);
    check_drift(sys.window.pitch, &layout, y, m)?;
    let i = currents(y, &layout);
    acc.energy.carried_out += sys.window.exit_energy_rows(&i);
    sys.window.shift_rows(&mut y[..n_all]);
    Ok(())
}

/// The thrust of the steady motion of a free surge: the given one, or the mean magnetic drag
/// at the initial gap plus the aerodynamic drag.
fn steady_thrust(model: &Maglev, spec: &SimSpec, sys: &Coupled<'_>) -> f64 {
    spec.thrust.unwrap_or_else(|| {
        let drag: f64 = model
            .rows()
            .iter()
            .map(|row| steady_spectral_grid(row, spec.speed, spec.initial_gap, 64).0)
            .map(|s| s.drag_ripple.mean)
            .sum();
        drag + sys.mechanics.aero.drag(spec.speed)
    })
}

/// The scaled state at `t = 0`: the steady currents (or none, [`Start`]) and the pose `base`;
/// a free surge starts on the steady motion (departure 0).
fn initial_state(
    spec: &SimSpec,
    layout: &Layout,
    window: &Window,
    pulses: &[crate::steady::PulseGrid],
    base: &Pose,
) -> Vec<f64> {
    let n_all = layout.n();
    let mut y = vec![0.0; layout.dim()];
    if spec.start == Start::Steady {
        // Circuit `k`: row `k / n`, unit `(k % n) / per_unit`, mesh `k % per_unit`.
        let q = window.per_unit;
        for (k, yk) in y[..n_all].iter_mut().enumerate() {
            let j = window.j_rear + ((k % window.n) / q) as i64;
            let pulse = &pulses[(k / window.n) * q + k % q];
            *yk = pulse.at(-(j as f64) * layout.period) / layout.i_scale;
        }
    }
    // Every bogie starts at the pose `base`.
    let nb = layout.free().len();
    for a in 0..layout.state.n_bogie_coordinates() {
        let d = layout.free()[a % nb];
        if d != Dof::X {
            y[layout.pos(a)] = base.q[d.index()] / layout.pose_scale();
        }
    }
    y
}

/// A free surge must stay within [`SURGE_DRIFT_PITCHES`] of the steady motion (the window
/// moves with it), checked at the end of period `m`.
fn check_drift(pitch: f64, layout: &Layout, y: &[f64], m: usize) -> Result<(), SimError> {
    let Some(a) = layout.state.position_of(Dof::X) else {
        return Ok(());
    };
    let drift = y[layout.pos(a)] * layout.pose_scale();
    let limit = SURGE_DRIFT_PITCHES * pitch;
    if drift.abs() > limit {
        return Err(SimError::SurgeDrift {
            period: m,
            drift,
            limit,
        });
    }
    Ok(())
}

fn check(spec: &SimSpec) -> Result<(), SimError> {
    let bad = |what: &str| Err(SimError::Input(what.to_string()));
    if !(spec.speed.is_finite() && spec.speed > 0.0) {
        return bad("speed must be positive and finite");
    }
    if !(spec.initial_gap.is_finite() && spec.initial_gap > 0.0) {
        return bad("initial gap must be positive and finite");
    }
    if spec.periods == 0 {
        return bad("at least one coil period");
    }
    if !(spec.rtol.is_finite() && spec.rtol > 1e-14 && spec.rtol < 1.0) {
        return bad("rtol must be in (1e-14, 1)");
    }
    if spec
        .initial_offset
        .iter()
        .chain(&spec.body_offset)
        .any(|v| !v.is_finite())
    {
        return bad("initial offsets must be finite");
    }
    Ok(())
}
