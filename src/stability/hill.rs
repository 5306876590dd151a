//! Hill (harmonic-balance) route: Floquet exponents of the linearised motion as roots of a
//! nonlinear characteristic equation in the frequency domain.
//!
//! Speed `v` held; free dofs `a, b`. With Floquet exponent `s` the perturbation is
//! `δq_a(t) = e^{st} Σ_k p_{a,k} e^{ikΩt}`, `Ω = 2π/T`, `|k| <= K`. The shift symmetry makes coil
//! `j`'s perturbed current `δi_j(t) = μ^j h(t - jT)`, `μ = e^{sT}`, with `h(τ) = e^{sτ} η(τ)` and
//! `η` localised (coil 0's response while the vehicle passes). Along the steady motion let
//! `Ψ_a(τ) = ∂Ψ_0/∂q_a`, `Ψ_xb = ∂²Ψ_0/∂x∂q_b`, `Ψ_ab = ∂²Ψ_0/∂q_a∂q_b` at the vehicle offset
//! `vτ` and the equilibrium gap, and `g(τ)` the steady pulse. The time-domain equations of
//! [`super::linear`] (`Σ_k L_jk δi_k' + R δi_j + dδΨ_j/dt = 0`, `Q_a = Σ_j i_j ∂Ψ_j/∂q_a`) become
//!
//! ```text
//! Σ_m L_|m| (s + d/dτ) η(τ - mT) + R η(τ) = φ(τ),
//!     φ(τ) = -Σ_b Σ_k' p_{b,k'} e^{ik'Ωτ} [v Ψ_xb(τ) + (s + ik'Ω) Ψ_b(τ)]  (= -(s + d/dτ) δΨ_0),
//! η̂(ω) = φ̂(ω) / D(s, ω),   D(s, ω) = R + (s + iω) Λ(ω),   Λ(ω) = L0 + 2 Σ_m L_m cos(ωmT),
//! m_a (s + ikΩ)² p_{a,k} + c_a (s + ikΩ) p_{a,k} = F_{a,k} + Σ_b Σ_k' K_{ab,k-k'} p_{b,k'},
//!     F_{a,k} = (1/T) ∫ η Ψ_a e^{-ikΩτ} dτ,   K_{ab,k} = (1/T) ∫ g Ψ_ab e^{-ikΩτ} dτ,
//! ```
//!
//! (`c_a`: the added damping, on `z` only). `F = G(s) p` is linear in `p`, so the harmonic
//! balance is `T(s) p = 0` with `T(s) = diag(m (s+ikΩ)² + c (s+ikΩ)) - G(s) - K` of size
//! `n_f (2K+1)`; [`system`] gives its discretisation on the ring grid of the spectral steady
//! state. `D` depends on `s`, so `det T(s) = 0` is a nonlinear equation: it is solved by the
//! secant method on the Schur complement onto the central harmonic, `det T / det T_rr`, whose
//! zeros are those of `det T` near the start and whose size is that of `m s²`. `K = 0` is the
//! classic averaged (fundamental-wave) model. Exponents are defined modulo `iΩ`; the root
//! nearest the start is reported. Damping factor `ζ = -Re s / |s|` (the logarithmic decrement
//! `δ` gives `ζ = δ / sqrt(4π² + δ²)`).
//!
//! Accuracy (tests/hill.rs, 5-60 m/s, both bundled Argonne cases): the error of the averaged
//! model (`K = 0`) is up to 6e-4 in ζ at 5 m/s and 1e-5 .. 1e-8 from 10 m/s up; `K = 2` (two
//! SCMs) or `K = 4` (one SCM) brings it below 1e-6 at 5 m/s, `K = 1` above 10 m/s. With
//! `K >= 4` Hill and Floquet agree to 1e-13 .. 3e-10; the remainder is the window tolerance
//! (1e-9): at 60 m/s it moves Floquet's ζ by 4.5e-10 and Hill's by 1.5e-10, and at tolerance
//! 1e-11 the routes agree to 5e-13. The coupling tolerance truncates `L_m` alike in both.
//!
//! Starts: the heave mode starts from `start` (e.g. the Floquet exponent) or from the
//! quasi-static `i ω_ref`; other dofs from `sqrt(K^qs_aa / m_a)`, the quasi-static stiffness
//! `K^qs = K_{·,0} + G_00(0)` of the averaged model. Without `start`, `K = 0` is solved first
//! and the root continued in `K`.
//!
//! A car body (`[suspension]`) adds its free dofs as mechanical unknowns after the bogie's:
//! their rows and columns hold only `M s² - D s - K^mech` (the suspension's `-Jᵀ k J`,
//! `-Jᵀ c J` couple them to the bogie), no `G` or `K_{ab,k}`. The bogie's heave starts from
//! `i sqrt(ω_ref² - K^mech_zz / m)` (its secondary springs added); a root reached from two
//! starts fails the point ([`StabilityError::HillSameRoot`]).
//!
//! Coil networks ([`mesh`], [`network_hill_modes_adaptive`]): the unit's `n_mesh` mesh
//! currents replace the coil's one, `1/D` becomes the matrix `(R_mesh + (s + iω) Λ_mesh(ωT))⁻¹`
//! (diagonalised by one congruence per wavenumber: `n_mesh` modal rows with scalar kernels)
//! and `Ψ_a` the mesh flux jets of [`crate::network::steady::MeshProfile`], at the height
//! where lift = weight, `y = 0`. The dofs other than heave start from the coupled
//! quasi-static modes of `-M⁻¹ T(0)` there (the sidewall coils couple sway and roll so
//! strongly that the diagonal start reaches another dof's root), and two dofs with one root
//! fail the point. Floquet = Hill in ζ on the shipped network cases to 5.4e-11 (heave,
//! 10-139 m/s), 9.2e-11 (five dofs, 60 and 139 m/s) and 2.5e-12 with a car body
//! (`tests/network_hill.rs`); the flat coil as a one-loop unit gives the flat Hill route's ζ
//! to 3.5e-17.
//!
//! Mirror groups ([`mirror`]): for a vehicle symmetric about `y = 0` (checked on the assembled
//! matrix, with the full matrix as the fall-back) each dof's root, branch, partner and
//! truncation searches run on its own group's matrix, the dofs even under `y → -y` (`x`, `z`,
//! `pitch`) or the odd ones (`y`, `roll`, `yaw`): the same roots, the truncation ladder shared.

pub mod branch;
mod dots;
mod lu;
mod memo;
pub mod mesh;
pub mod mirror;
mod spectra;
pub mod system;

pub use mirror::{mirror_groups, GroupSplit, MIRROR_TOL};
pub use system::HillSystem;

use super::modes::Mode;
use super::StabilityError;
use crate::geometry::Dof;
use crate::model::Maglev;
use crate::network::steady::NetworkModel;
use crate::steady::profile::FluxProfile;
use faer::c64;
use faer::linalg::solvers::Solve;
use lu::Lu;
use mirror::Groups;

/// Samples per coil period of the ring grid (at least; raised for `K >= 8`, [`samples_for`]).
/// ζ agrees with 64 and 256 samples to ~1e-12 (tests; measured 3e-13 at 5, 25, 60 m/s).
pub const HILL_SAMPLES: usize = 32;

/// Samples per period for truncations up to `k_max`: a power of two above `4 K` (the shifted
/// spectra of `T(s)` span `±2K` harmonics), at least [`HILL_SAMPLES`].
pub fn samples_for(k_max: usize) -> usize {
    HILL_SAMPLES.max((4 * k_max + 1).next_power_of_two())
}

/// Relative step `|Δs| / |s|` at which the secant iteration stops. The iterate returned is the
/// one after that step, whose error is far smaller (superlinear convergence: ~1e-16 relative).
pub const ROOT_TOL: f64 = 1e-10;
/// Largest number of secant iterations per root.
pub const MAX_ITERATIONS: usize = 60;
/// Relative residual `|f| / (m |s|²)` accepted when the step criterion is met.
const RESIDUAL_TOL: f64 = 1e-8;

/// Hill modes at `speed` (m/s) and `gap` (m) with harmonics `|k| <= harmonics`: one [`Mode`]
/// per free dof. `start` is the initial exponent of the heave mode (else `i omega_ref` with
/// continuation from `K = 0`); `omega_ref` (rad/s) is the quasi-static heave frequency, also
/// the frequency weight of the participation (mechanical energy of the dof over that of all
/// dofs; coil energy is not included).
pub fn hill_modes(
    model: &Maglev,
    speed: f64,
    gap: f64,
    harmonics: usize,
    start: Option<c64>,
    omega_ref: f64,
) -> Result<Vec<Mode>, StabilityError> {
    let sys = HillSystem::new(model, speed, gap, harmonics, samples_for(harmonics));
    hill_modes_of(&sys, start, omega_ref)
}

/// As [`hill_modes`] on a prepared system, at its truncation `sys.k_max`. Without `start` the
/// averaged model (`K = 0`, cheap: one harmonic) is solved first and its roots continued
/// directly to `K = k_max` (they differ by < 1e-3 in ζ, well inside the secant's reach).
pub fn hill_modes_of(
    sys: &HillSystem,
    start: Option<c64>,
    omega_ref: f64,
) -> Result<Vec<Mode>, StabilityError> {
    let ks: Vec<usize> = if start.is_some() || sys.k_max == 0 {
        vec![sys.k_max]
    } else {
        vec![0, sys.k_max]
    };
    let groups = Groups::of(sys, GroupSplit::MirrorGroups);
    let mut all = continuation(&groups, &ks, start, omega_ref)?;
    Ok(all.pop().unwrap_or_default())
}

/// Truncation tried first by [`hill_modes_adaptive`].
pub const ADAPTIVE_FIRST_HARMONICS: usize = 2;
/// Second truncation of [`hill_modes_adaptive`] (enough from about 5 m/s up in the report's
/// cases); above it a system with more samples per period is built.
pub const ADAPTIVE_MIDDLE_HARMONICS: usize = 4;

/// [`hill_modes_adaptive`] keeps [`ADAPTIVE_FIRST_HARMONICS`] when every mode's
/// [`truncation_share`] is below this. The ζ error of a truncation is of second order in the
/// cut amplitude: at shares of 2e-4 it is still < 1e-6 for two SCMs (K = 2, 5 m/s), but not for
/// one SCM (K = 2, 5 m/s, share 2.2e-4); 1e-5, twenty times lower, keeps K = 2 from about
/// 10 m/s up in the report's cases (tests/hill.rs checks the result against Floquet to 1e-6).
pub const ADAPTIVE_SHARE: f64 = 1e-5;
/// The same for the step from [`ADAPTIVE_MIDDLE_HARMONICS`] to `k_max`: tighter, because where
/// K = 4 does not suffice the heave frequency is near `Ω/2` and the ζ error grows faster than
/// the cut share (1.2 m coils at 4.7-5.7 m/s: ζ errors of 1-6e-6 at K = 4 with 1e-5).
pub const ADAPTIVE_SHARE_HIGH: f64 = 1e-7;

/// As [`hill_modes`] with the truncation chosen per point: the roots at `K = 0`, then at
/// [`ADAPTIVE_FIRST_HARMONICS`]; kept when the outermost harmonics hold less than
/// [`ADAPTIVE_SHARE`] of every mode's energy, else continued to
/// [`ADAPTIVE_MIDDLE_HARMONICS`] and then to `k_max` by the same rule (the last checked against
/// [`HILL_TRUNCATION_TOL`]). Every root is then made physical ([`branch::hill_mode`]: branch
/// of `Im s`, least-damped member of a split pair). Returns the modes and the truncation used.
/// Costs about a third of `K = 4` where `K = 2` suffices (`T(s)` has `(2K + 1)²` blocks).
pub fn hill_modes_adaptive(
    model: &Maglev,
    speed: f64,
    gap: f64,
    k_max: usize,
    omega_ref: f64,
) -> Result<(Vec<Mode>, usize), StabilityError> {
    hill_modes_adaptive_from(model, speed, gap, None, k_max, omega_ref)
}

/// As [`hill_modes_adaptive`], the spectra from `profile` when it serves: a flux profile at
/// `gap` with Hessian jets in x and every free dof (such as the equilibrium search's last one,
/// [`crate::steady::equilibrium::equilibrium_with_profile`]) on a grid that subsamples to
/// [`samples_for`]`(k_max)` points per period. Otherwise the profile is computed here. The two
/// agree to the far-field interpolation error of the profiles (~1e-13 of the jets, module
/// [`crate::steady::profile`]; ζ to ~1e-12, `tests/hill.rs`).
pub fn hill_modes_adaptive_from(
    model: &Maglev,
    speed: f64,
    gap: f64,
    profile: Option<&FluxProfile>,
    k_max: usize,
    omega_ref: f64,
) -> Result<(Vec<Mode>, usize), StabilityError> {
    let split = GroupSplit::MirrorGroups;
    hill_modes_adaptive_with(model, speed, gap, profile, (k_max, split), omega_ref)
}

/// As [`hill_modes_adaptive_from`], the roots searched on the matrices `split` asks for
/// ([`mirror`]: each dof's mirror group, or the full matrix), up to `k_max`.
pub fn hill_modes_adaptive_with(
    model: &Maglev,
    speed: f64,
    gap: f64,
    profile: Option<&FluxProfile>,
    (k_max, split): (usize, GroupSplit),
    omega_ref: f64,
) -> Result<(Vec<Mode>, usize), StabilityError> {
    let k_mid = ADAPTIVE_MIDDLE_HARMONICS.min(k_max);
    let build = |k: usize| {
        if k == k_mid {
            ladder_system(model, speed, gap, profile, k_mid)
        } else {
            HillSystem::new(model, speed, gap, k, samples_for(k))
        }
    };
    adaptive_ladder(build, (k_max, split), omega_ref)
}

/// As [`hill_modes_adaptive_with`] on the mesh currents of the coil network `net` about
/// height `z` (m), `y = 0` ([`HillSystem::network`]). Refuses several bogies and a free surge
/// ([`StabilityError::HillUnsupported`]).
pub fn network_hill_modes_adaptive(
    model: &Maglev,
    net: &NetworkModel,
    (speed, z): (f64, f64),
    (k_max, split): (usize, GroupSplit),
    omega_ref: f64,
) -> Result<(Vec<Mode>, usize), StabilityError> {
    let bogies = model.vehicle.n_bogies();
    if bogies > 1 {
        return Err(StabilityError::HillUnsupported(format!(
            "a vehicle of {bogies} bogies (suspension.bogies = \"per_row\")"
        )));
    }
    if model.vehicle.free_dofs.contains(&Dof::X) {
        return Err(StabilityError::HillUnsupported(
            "a free surge on a coil network".into(),
        ));
    }
    let build = |k: usize| HillSystem::network(model, net, speed, z, (k, samples_for(k)));
    adaptive_ladder(build, (k_max, split), omega_ref)
}

/// The adaptive ladder of [`hill_modes_adaptive_with`] on the systems `build(K)` (truncation
/// `K`, [`samples_for`]`(K)` samples per period): built for [`ADAPTIVE_MIDDLE_HARMONICS`]
/// (at most `k_max`) and, when the ladder reaches it, for `k_max`.
fn adaptive_ladder(
    build: impl Fn(usize) -> HillSystem,
    (k_max, split): (usize, GroupSplit),
    omega_ref: f64,
) -> Result<(Vec<Mode>, usize), StabilityError> {
    // The ladder K = 2, 4, k_max (each at most k_max): the next truncation while any mode's
    // outermost harmonics hold more than ADAPTIVE_SHARE of its energy. Truncations above
    // ADAPTIVE_MIDDLE_HARMONICS get a system of their own (more samples per period); they are
    // needed at low speed only, where the heave frequency exceeds the coil-passing one.
    let k_mid = ADAPTIVE_MIDDLE_HARMONICS.min(k_max);
    let full = build(k_mid);
    let sys = Groups::of(&full, split);
    let k_lo = ADAPTIVE_FIRST_HARMONICS.min(k_max);
    let mut roots = sys.initial_guesses(None, omega_ref);
    find_roots(&sys, &mut roots, 0)?;
    let averaged = roots.clone();
    find_roots(&sys, &mut roots, k_lo)?;
    if k_lo > 0 {
        // Each root continued from the averaged model, for the partner searches (`memo`).
        for (a, (r0, r)) in averaged.iter().zip(&roots).enumerate() {
            sys.of_unknown(a).0.continued.put(k_lo, *r0, *r);
        }
    }
    let mut k = k_lo;
    if k_lo < k_mid && !ladder_converged(&sys, &roots, k_lo, k_mid, omega_ref) {
        k = k_mid;
        find_roots(&sys, &mut roots, k)?;
    }
    if k == k_mid && k_mid < k_max && !ladder_converged(&sys, &roots, k, k_mid, omega_ref) {
        k = k_max;
    }
    if k < k_max {
        let (modes, physical) = modes_at(&sys, &roots, k, omega_ref)?;
        // A split pair near a tongue's edge is sensitive to the truncation (its members
        // separate like the square root of the distance into the tongue): K = k_max there.
        if !modes.iter().any(|m| m.parametric_resonance) {
            return Ok((modes, k));
        }
        roots = physical;
        k = k_max;
    }
    let high;
    let high_groups;
    let sys = if k <= k_mid {
        &sys
    } else {
        high = build(k);
        high_groups = Groups::of(&high, split);
        &high_groups
    };
    find_roots(sys, &mut roots, k)?;
    let (modes, _) = modes_at(sys, &roots, k, omega_ref)?;
    Ok((modes, k))
}

/// Each root at truncation `k`, from its current value, on its own group's system.
fn find_roots(sys: &Groups, roots: &mut [c64], k: usize) -> Result<(), StabilityError> {
    for (a, r) in roots.iter_mut().enumerate() {
        *r = find_root(sys.of_unknown(a).0, *r, k)?;
    }
    Ok(())
}

/// The system of the ladder's first steps (`K <= k_mid`), from `profile` when it serves (at
/// `gap`, one row without rotations, on a grid that subsamples to [`samples_for`]`(k_mid)`).
fn ladder_system(
    model: &Maglev,
    speed: f64,
    gap: f64,
    profile: Option<&FluxProfile>,
    k_mid: usize,
) -> HillSystem {
    let s_per = samples_for(k_mid);
    // The equilibrium's profile is one row's, without rotations.
    let covers = model.n_rows() == 1 && model.vehicle.free_dofs.iter().all(|d| !d.is_rotation());
    let usable = profile
        .filter(|p| p.gap == gap && covers && system::grid_stride(model, p, s_per).is_some());
    match usable {
        Some(p) => HillSystem::from_profile(model, speed, p, k_mid, s_per),
        None => HillSystem::new(model, speed, gap, k_mid, s_per),
    }
}

/// Every root's physical copy at truncation `k` has a [`truncation_share`] within the
/// ladder's tolerance ([`ADAPTIVE_SHARE`] below `k_mid`, [`ADAPTIVE_SHARE_HIGH`] from it).
fn ladder_converged(sys: &Groups, roots: &[c64], k: usize, k_mid: usize, omega_ref: f64) -> bool {
    let tol = if k < k_mid {
        ADAPTIVE_SHARE
    } else {
        ADAPTIVE_SHARE_HIGH
    };
    roots.iter().enumerate().all(|(a, r)| {
        let (sys, a) = sys.of_unknown(a);
        match branch::physical_root(sys, *r, k, a, omega_ref) {
            Ok((s, _)) => truncation_share(sys, s, k, omega_ref) <= tol,
            Err(_) => false,
        }
    })
}

/// The modes of `roots` at truncation `k` ([`branch::hill_mode`], checked against
/// [`HILL_TRUNCATION_TOL`] for `k >= 1`) and their physical roots.
fn modes_at(
    groups: &Groups,
    roots: &[c64],
    k: usize,
    omega_ref: f64,
) -> Result<(Vec<Mode>, Vec<c64>), StabilityError> {
    let mut modes = Vec::with_capacity(roots.len());
    let mut physical = Vec::with_capacity(roots.len());
    for (a, root) in roots.iter().enumerate() {
        let (sys, a) = groups.of_unknown(a);
        let (s, m) = branch::hill_mode(sys, *root, k, a, omega_ref)?;
        if k >= 1 {
            check_truncation(sys, s, k, omega_ref)?;
        }
        modes.push(m);
        physical.push(s);
    }
    same_root_refused(groups.full, &modes)?;
    Ok((modes, physical))
}

/// The modes for `K = 0, 1, ..., k_max` (index `K`), each root continued from the previous one.
pub fn hill_convergence(
    model: &Maglev,
    speed: f64,
    gap: f64,
    k_max: usize,
    start: Option<c64>,
    omega_ref: f64,
) -> Result<Vec<Vec<Mode>>, StabilityError> {
    let sys = HillSystem::new(model, speed, gap, k_max, samples_for(k_max));
    let ks: Vec<usize> = (0..=k_max).collect();
    continuation(
        &Groups::of(&sys, GroupSplit::MirrorGroups),
        &ks,
        start,
        omega_ref,
    )
}

/// Solve at the truncations `ks` in turn, each from the previous roots.
fn continuation(
    groups: &Groups,
    ks: &[usize],
    start: Option<c64>,
    omega_ref: f64,
) -> Result<Vec<Vec<Mode>>, StabilityError> {
    let mut starts = groups.initial_guesses(start, omega_ref);
    let mut out = Vec::new();
    for &k in ks {
        let mut modes = Vec::with_capacity(groups.n_free());
        for (a, s0) in starts.iter_mut().enumerate() {
            let (sys, a) = groups.of_unknown(a);
            let root = find_root(sys, *s0, k)?;
            let (root, m) = branch::hill_mode(sys, root, k, a, omega_ref)?;
            *s0 = root;
            if k >= 1 && k == sys.k_max {
                check_truncation(sys, root, k, omega_ref)?;
            }
            modes.push(m);
        }
        same_root_refused(groups.full, &modes)?;
        out.push(modes);
    }
    Ok(out)
}

/// Relative distance below which two unknowns' roots are one root ([`same_root_refused`]):
/// converged roots agree to the secant's tolerance, ~1e-10, and distinct modes of the report's
/// cases lie > 1e-2 apart.
const SAME_ROOT: f64 = 1e-6;

/// With a car body, the secant from a bogie's start (or the search for the least-damped root
/// near a line `Im s = jΩ/2`) can reach the body's root (the Hill route weighs no energy to
/// tell them apart); two unknowns with one mode exponent (or conjugates) fail the point
/// ([`StabilityError::HillSameRoot`]) rather than report one mode twice. The same with a free
/// surge: at 3-3.5 m/s on the report's two-SCM case with constant thrust the heave's secant
/// reaches the statically unstable surge root (`z` then held 0.02 % of its energy).
fn same_root_refused(sys: &HillSystem, modes: &[Mode]) -> Result<(), StabilityError> {
    if sys.body.is_empty() && sys.surge_index().is_none() && !sys.network {
        return Ok(());
    }
    let roots: Vec<c64> = modes
        .iter()
        .map(|m| c64::new(m.exponent_re, m.exponent_im))
        .collect();
    for (a, ra) in roots.iter().enumerate() {
        // A root and its conjugate are one mode.
        let same = |b: usize| {
            let d = (roots[b] - ra).norm().min((roots[b] - ra.conj()).norm());
            d < SAME_ROOT * ra.norm()
        };
        if let Some(b) = (0..a).find(|&b| same(b)) {
            return Err(StabilityError::HillSameRoot {
                dof: sys.name(a),
                other: sys.name(b),
            });
        }
    }
    Ok(())
}

/// Initial exponent per free dof (see the module docs).
pub fn initial_guesses(sys: &HillSystem, start: Option<c64>, omega_ref: f64) -> Vec<c64> {
    let nf = sys.n_free();
    let needs_qs = sys.free.iter().any(|d| *d != Dof::Z) || !sys.body.is_empty();
    let t0 = if needs_qs {
        sys.matrix(c64::new(0.0, 0.0), 0)
    } else {
        Vec::new()
    };
    let coupled = if sys.network && needs_qs {
        coupled_starts(sys, &t0)
    } else {
        None
    };
    (0..nf)
        .map(|a| {
            if Some(a) == sys.surge_index() {
                sys.surge_start().unwrap_or(c64::new(-1e-3, 0.0))
            } else if sys.free.get(a) == Some(&Dof::Z) && !sys.under_body {
                start.unwrap_or(c64::new(0.0, omega_ref))
            } else if sys.free.get(a) == Some(&Dof::Z) {
                // Under a car body the bogie also bounces on the secondary springs:
                // s² = -(ω_ref² + K^susp_zz / m) (ω_ref: the magnetic spring on the bogie).
                let extra = -sys.mechanical_stiffness(a, a) / sys.mass(a);
                start.unwrap_or(c64::new(0.0, (omega_ref * omega_ref + extra).sqrt()))
            } else if let Some(s) = coupled.as_ref().map(|c| c[a]) {
                s
            } else {
                // T_aa(0) = -K^qs_aa; s² = K^qs_aa / m_a.
                let s2 = c64::new(-t0[a * nf + a].re / sys.mass(a), 0.0);
                let s = s2.sqrt();
                if s.norm() > 0.0 {
                    s
                } else {
                    c64::new(0.0, 1e-3 * omega_ref.max(1.0))
                }
            }
        })
        .collect()
}

/// On a coil network the quasi-static stiffness couples the dofs strongly (sway with roll on
/// the figure-eight sidewalls: `K^qs_yy` restoring on its own while the coupled pair has a
/// statically unstable mode), so that the diagonal start `sqrt(K^qs_aa / m_a)` leads the
/// secant to another dof's root. The starts are then the coupled quasi-static modes:
/// `s² = λ_i` for the eigenvalues of `-M⁻¹ T(0)` (`K = 0`), each dof taking the mode whose
/// eigenvector holds the largest share of mechanical energy `m_a |v_a|²` on it (greedily,
/// largest share first, one mode per dof). `None` when the eigen-decomposition fails.
fn coupled_starts(sys: &HillSystem, t0: &[c64]) -> Option<Vec<c64>> {
    let nf = sys.n_free();
    let m = faer::Mat::from_fn(nf, nf, |a, b| sys.mass_entry(a, b));
    let t = faer::Mat::from_fn(nf, nf, |a, b| -t0[a * nf + b].re);
    let a_mat = m.partial_piv_lu().solve(&t);
    let eig = a_mat.eigen().ok()?;
    let (u, lambda) = (eig.U(), eig.S().column_vector());
    let share = |a: usize, i: usize| sys.mass(a) * u[(a, i)].norm_sqr();
    let mut pairs: Vec<(usize, usize, f64)> = (0..nf)
        .flat_map(|a| (0..nf).map(move |i| (a, i)))
        .map(|(a, i)| {
            let total: f64 = (0..nf).map(|b| share(b, i)).sum();
            (a, i, share(a, i) / total)
        })
        .collect();
    pairs.sort_by(|p, q| q.2.total_cmp(&p.2));
    let mut starts = vec![None; nf];
    let mut taken = vec![false; nf];
    for (a, i, _) in pairs {
        if starts[a].is_none() && !taken[i] {
            taken[i] = true;
            let s = lambda[i].sqrt();
            // The root with Im s >= 0, or a real root's unstable member.
            starts[a] = Some(if s.im < 0.0 { -s } else { s });
        }
    }
    starts.into_iter().collect()
}

/// Fails the point when the outermost harmonics of `root`'s null vector hold more than
/// [`HILL_TRUNCATION_TOL`] of its energy.
fn check_truncation(
    sys: &HillSystem,
    root: c64,
    harmonics: usize,
    omega_ref: f64,
) -> Result<(), StabilityError> {
    let share = truncation_share(sys, root, harmonics, omega_ref);
    if share.is_nan() || share > HILL_TRUNCATION_TOL {
        return Err(StabilityError::HillTruncation {
            harmonics,
            share,
            tolerance: HILL_TRUNCATION_TOL,
        });
    }
    Ok(())
}

/// Secant iteration on the characteristic function from `s0`, truncation `harmonics`.
pub fn find_root(sys: &HillSystem, s0: c64, harmonics: usize) -> Result<c64, StabilityError> {
    secant(|s: c64| sys.characteristic(s, harmonics), s0)
}

/// Secant iteration on `f` (value and residual scale) from `s0`.
fn secant(f: impl Fn(c64) -> (c64, f64), s0: c64) -> Result<c64, StabilityError> {
    let h = 1e-4 * s0.norm().max(1e-3);
    let (mut x0, mut x1) = (s0, s0 + c64::new(h, h));
    let mut f0 = f(x0).0;
    let (mut f1, mut scale1) = f(x1);
    for _ in 0..MAX_ITERATIONS {
        let denom = f1 - f0;
        if denom.norm() == 0.0 {
            break;
        }
        let x2 = x1 - f1 * (x1 - x0) / denom;
        // Converged: the step is below the tolerance and the residual at x1 is small; x2 is
        // the better iterate (superlinear convergence) and needs no further evaluation.
        if (x2 - x1).norm() <= ROOT_TOL * x2.norm() && f1.norm() <= RESIDUAL_TOL * scale1 {
            return Ok(x2);
        }
        (x0, f0) = (x1, f1);
        x1 = x2;
        let (fx, scale) = f(x1);
        (f1, scale1) = (fx, scale);
        if !x1.re.is_finite() || !x1.im.is_finite() {
            break;
        }
    }
    let (fx, scale) = f(x1);
    Err(StabilityError::HillNotConverged {
        iterations: MAX_ITERATIONS,
        residual: fx.norm() / scale,
    })
}

/// Largest accepted energy share of the outermost harmonics `|k| = K` in a Hill null vector
/// ([`truncation_share`]); above it the truncation has not converged and the point fails.
/// Measured on the report's cases (two SCMs / one SCM): K = 4 gives 9e-7 / 2.4e-6 at 5 m/s and
/// below 3e-7 from 7 m/s up, where ζ agrees with Floquet to < 1e-7; K = 2 gives 2e-4 at 5 m/s
/// with a ζ error still below 1e-6 (the ζ error is of second order in the cut amplitude); K = 1
/// gives 1.4e-3 / 3e-3 at 5 m/s. The threshold 1e-3 (0.1 % of the mode energy beyond the
/// truncation) passes the converged truncations and flags K = 1 at 5 m/s (tests/hill.rs).
pub const HILL_TRUNCATION_TOL: f64 = 1e-3;

/// Mechanical-energy share of the outermost harmonics `|k| = K` (`K >= 1`) in the null vector
/// `p` of `T(root)` (weights as in [`participation`]): the size of what the truncation cuts.
pub fn truncation_share(sys: &HillSystem, root: c64, harmonics: usize, omega_ref: f64) -> f64 {
    let nf = sys.n_free();
    let p = branch::null_vector(sys, root, harmonics);
    let (mut outer, mut total) = (0.0, 0.0);
    for (i, pi) in p.iter().enumerate() {
        let (k, a) = ((i / nf) as f64 - harmonics as f64, i % nf);
        let sk = root + c64::new(0.0, k * sys.omega);
        let e = 0.5 * sys.mass(a) * (sk.norm_sqr() + omega_ref * omega_ref) * pi.norm_sqr();
        total += e;
        if k.abs() == harmonics as f64 {
            outer += e;
        }
    }
    if total > 0.0 && total.is_finite() {
        outer / total
    } else {
        f64::NAN
    }
}

/// Mechanical-energy participation of each dof in the null vector `p` of `T(root)`:
/// `E_a = ½ m_a Σ_k (|s + ikΩ|² + ω_ref²) |p_{a,k}|²`, normalised to sum 1.
fn participation_of(sys: &HillSystem, root: c64, harmonics: usize, omega_ref: f64) -> Vec<f64> {
    let nf = sys.n_free();
    if nf == 1 {
        // One dof: all the mechanical energy is in it (no need to solve for the null vector).
        return vec![1.0];
    }
    let p = branch::null_vector(sys, root, harmonics);
    let mut e = vec![0.0; nf];
    for (i, pi) in p.iter().enumerate() {
        let (k, a) = ((i / nf) as f64 - harmonics as f64, i % nf);
        let sk = root + c64::new(0.0, k * sys.omega);
        e[a] += 0.5 * sys.mass(a) * (sk.norm_sqr() + omega_ref * omega_ref) * pi.norm_sqr();
    }
    let total: f64 = e.iter().sum();
    if total > 0.0 && total.is_finite() {
        e.iter().map(|x| x / total).collect()
    } else {
        vec![1.0 / nf as f64; nf]
    }
}
