//! The Hill route's roots made physical: the branch of `Im s` from the null vector's
//! harmonics, and the least-damped root of a dof where its pair has split.
//!
//! A root `s` of `det T(s)` is defined modulo `iΩ` only in the untruncated system; the
//! truncation `|k| <= K` is centred on the root it is solved at, so a root whose null vector
//! is dominated by harmonic `k* ≠ 0` is solved again from `s + ik*Ω` ([`physical_root`]),
//! which centres the truncation on the physical copy. The choice itself is the Floquet
//! route's rule ([`crate::periodic::branch_from_harmonics`]).
//!
//! Split pairs. Inside a parametric-resonance tongue a dof has two roots on the line
//! `Im s = jΩ/2` with different real parts (the Floquet multipliers are real). Near such a
//! line (within [`LINE_BAND`]` Ω`, [`AXIS_BAND`]` Ω` of the real axis) the deflated characteristic function `f(s) / (s - s₁)` is
//! solved from either side of `s₁` for further roots of the dof, within a bounded region
//! ([`PARTNER_REGION`]: the deflated function decays away from the roots met, and an
//! unbounded secant ran to Re s ~ -110 1/s, several Ω away; leaving the region ends that start as not
//! converged, `HillNotConverged`, and the next start is tried). On the real axis each start's
//! secant runs first on the averaged model (`K = 0`, deflated by the averaged copies of the
//! roots met) and then from its root at the truncation ([`partner_root`]): the wandering
//! iterates of the far starts then cost `K = 0` evaluations, and the roots found are the same
//! (stability JSON of the bundled cases over 1-60 m/s unchanged to 5e-16 in ζ). A static
//! instability (`s₁` on the positive real axis: sway and yaw of the two-row vehicle) starts
//! first from its mirror image `-s₁`, where an undamped instability's partner lies and a damped
//! one's within its damping, and its search ends at the split partner: the pair is complete,
//! and every root on the positive axis has ζ = -1 (the six starts besides cost ~55 averaged
//! evaluations per dof, 2 ms of the two-row point at 30 m/s, and met only the other dof's roots
//! there; stability JSON of the two-row vehicle 5-60 m/s and the sidewall figure-eight case
//! byte-identical). The least-damped root found (largest real part) is reported, marked as a
//! parametric resonance for `j >= 1` when it lies on the line. Two roots both on the line with
//! `|Re s₂ - Re s₁| > |Im s₂ - Im s₁|` are the members of a split pair; outside a tongue the
//! second root found is the conjugate copy `jΩ - ω` (the same real part). Any other root
//! beside the reported one, with a comparable decay rate ([`RIVAL_RATE`]), belongs to another
//! motion of the coupled system: the Hill route weighs only the mechanical energy and cannot
//! tell which is the dof's, so the mode is flagged ambiguous naming that root.

use super::{participation_of, secant, HillSystem, Lu};
use crate::periodic::{branch_from_harmonics, Branch, Multiplier};
use crate::stability::modes::{mode_from_branch, Mode};
use crate::stability::StabilityError;
use faer::c64;

/// Half-width (in units of `Ω`) of the band around the lines `Im s = jΩ/2`, `j >= 1`, where a
/// split partner is searched for. A tongue's width in `ω` is of the order of the stiffness
/// ripple over the mean, large at low speed (at 2.3 m/s on the report's guideway the heave root
/// sits 0.13 Ω from the line `Im s = Ω` where a real mode of the dof lies); 0.25 covers it.
pub const LINE_BAND: f64 = 0.25;
/// The same for the real axis (`j = 0`), where a split pair is an overdamped or statically
/// unstable pair; searched only for nearly real roots (`|Im s| < |Re s|`), so that the
/// ordinary heave root at high speed (`ω ≈ 0.04-0.2 Ω`) is not.
pub const AXIS_BAND: f64 = 0.05;

/// Starts of the partner search, as multiples of `max(|Re s₁|, 0.05 Ω)` along the real axis
/// from `s₁` (both sides, nearest first: split members lie within a few `|Re s₁|`).
const PARTNER_STARTS: [f64; 6] = [0.5, -0.5, 0.25, -0.25, 1.0, -1.0];

/// Distance from a line `Im s = jΩ/2` (in units of `Ω`) within which a root is on it, i.e.
/// a real multiplier: the truncation moves such roots off the line by ~1e-6 Ω (measured at
/// 3.5 m/s, K = 4); a complex root this close to a line sits on a tongue's edge, where either
/// reading gives the same ζ to ~1e-8.
pub const ON_LINE: f64 = 1e-4;

/// Re-centring steps of [`physical_root`] (one suffices unless the mode sits on a branch
/// boundary, where the result is flagged ambiguous anyway).
const MAX_RECENTRE: usize = 3;

/// Null vector of `T(root)` by one step of inverse iteration from a fixed generic vector; the
/// branch, the participation and the truncation share all read it.
pub fn null_vector(sys: &HillSystem, root: c64, harmonics: usize) -> Vec<c64> {
    if let Some(p) = sys.nulls.get(root, harmonics) {
        return p;
    }
    let dim = sys.n_free() * (2 * harmonics + 1);
    let lu = Lu::new(sys.matrix(root, harmonics), dim);
    let b: Vec<c64> = (0..dim).map(|i| c64::new(1.0, 0.1 * i as f64)).collect();
    let mut p = lu.solve(&b);
    // A free surge's unknowns are rate amplitudes (s + ikΩ) p_{x,k}: back to displacements.
    if let Some(x) = sys.surge_index() {
        let nf = sys.n_free();
        for k in -(harmonics as i64)..=harmonics as i64 {
            let sk = root + c64::new(0.0, k as f64 * sys.omega);
            p[(k + harmonics as i64) as usize * nf + x] /= sk;
        }
    }
    sys.nulls.put(root, harmonics, &p);
    p
}

/// Harmonics `p_{a,k}`, `k = -K..K`, of dof `a` in the null vector `p`.
fn dof_harmonics(sys: &HillSystem, p: &[c64], a: usize) -> Vec<c64> {
    let nf = sys.n_free();
    p.iter().skip(a).step_by(nf).copied().collect()
}

/// The branch of a root for dof `a` (complex kind: each harmonic its own candidate).
fn branch_of(sys: &HillSystem, root: c64, harmonics: usize, a: usize, omega_ref: f64) -> Branch {
    let p = null_vector(sys, root, harmonics);
    let c = dof_harmonics(sys, &p, a);
    branch_from_harmonics(root, sys.omega, &c, omega_ref, Multiplier::Complex)
}

/// The root of dof `a` centred on its dominant harmonic: re-solved from `s + ik*Ω` until the
/// null vector's harmonic `k = 0` dominates. Returns the root and its branch.
pub fn physical_root(
    sys: &HillSystem,
    root: c64,
    harmonics: usize,
    a: usize,
    omega_ref: f64,
) -> Result<(c64, Branch), StabilityError> {
    let mut s = root;
    let mut branch = branch_of(sys, s, harmonics, a, omega_ref);
    for _ in 0..MAX_RECENTRE {
        if branch.harmonic == 0 || harmonics == 0 {
            break;
        }
        s = secant(|x| sys.characteristic(x, harmonics), branch.lambda)?;
        branch = branch_of(sys, s, harmonics, a, omega_ref);
    }
    Ok((s, branch))
}

/// The mode of dof `a` from a converged root at truncation `harmonics`: the physical branch,
/// then, near a line `Im s = jΩ/2`, the least-damped of the dof's roots there (module docs).
pub fn hill_mode(
    sys: &HillSystem,
    root: c64,
    harmonics: usize,
    a: usize,
    omega_ref: f64,
) -> Result<(c64, Mode), StabilityError> {
    let (s1, branch) = physical_root(sys, root, harmonics, a, omega_ref)?;
    let omega = sys.omega;
    let name = sys.name(a);
    let name = name.as_str();
    let part = participation_of(sys, s1, harmonics, omega_ref);
    let plain = |s: c64, b: &Branch, share: f64| {
        (
            s,
            mode_from_branch(name, b, Multiplier::Complex, omega, share, 0.0),
        )
    };
    let lines = search_lines(sys, s1, harmonics, omega_ref);
    // A free surge's root far below every line (the slow drag-slope mode, a speed loop of a
    // few Hz at speed): no split pair to search for.
    let slow_surge = Some(a) == sys.surge_index() && s1.norm() < SLOW_SURGE * omega;
    if lines.is_empty() || slow_surge {
        return Ok(plain(s1, &branch, part[a]));
    }
    let search = Search {
        sys,
        harmonics,
        a,
        omega_ref,
        share1: part[a],
    };
    let roots = search.roots_near_lines(s1, &lines);
    // The least-damped root of the dof near the lines (issue 15: not the one the start led
    // to); copies of s1 (the same real part) and ties keep s1.
    let best = roots
        .iter()
        .copied()
        .filter(|&s| !copy_of(s, s1))
        .fold(s1, |b, s| if s.re > b.re { s } else { b });
    let j = (2.0 * best.im / omega).round();
    let line = j * omega / 2.0;
    let on_line = |s: c64| (s.im - line).abs() < ON_LINE * omega;
    // Roots beside it that are neither its split partner (both on the line, module docs) nor
    // copies of it, with a decay rate within RIVAL_RATE of its own, belong to another motion
    // of the coupled system: the Hill route weighs only mechanical energy, so it cannot tell
    // which is the dof's mode, and the mode is flagged. (At 2.5-2.6 m/s on the one-SCM case a
    // real multiplier holding only 2-26 % of the heave energy of its Floquet eigenvector sits
    // on the line Im s = Ω beside the complex heave root; the Floquet route reports the
    // complex one.)
    let rival = std::iter::once(s1).chain(roots.iter().copied()).find(|&s| {
        let partner = on_line(s) && on_line(best) && is_split_partner(best, s);
        !partner && !copy_of(s, best) && (s.re - best.re).abs() < RIVAL_RATE * best.re.abs()
    });
    let flag = |mode: Mode| flag_rival(mode, rival, name, j);
    if !on_line(best) {
        // A complex root: s1, or a less damped one of another motion (then flagged: s1 is
        // its rival unless more than RIVAL_RATE apart), on its own physical branch.
        let (s, b, share) = if best == s1 {
            (s1, branch, part[a])
        } else {
            let (s, b) = physical_root(sys, best, harmonics, a, omega_ref)?;
            (s, b, participation_of(sys, s, harmonics, omega_ref)[a])
        };
        let (s, mode) = plain(s, &b, share);
        return Ok((s, flag(mode)));
    }
    let mode = search.real_multiplier_mode(name, best, j);
    Ok((best, flag(mode)))
}

/// `s` is a copy of `r` ([`COPY_TOL`]: the same real part).
fn copy_of(s: c64, r: c64) -> bool {
    (s.re - r.re).abs() <= COPY_TOL * r.norm()
}

/// The lines `Im s = jΩ/2` near which dof's partner roots of `s1` are searched: the line
/// nearest `s1` (within [`LINE_BAND`]` Ω`, or [`AXIS_BAND`]` Ω` of the real axis for a nearly
/// real root), and the line nearest the quasi-static frequency at low speed.
fn search_lines(sys: &HillSystem, s1: c64, harmonics: usize, omega_ref: f64) -> Vec<f64> {
    let omega = sys.omega;
    let j1 = (2.0 * s1.im / omega).round();
    // The real axis only for a nearly real root (ζ > 1/√2): an ordinary oscillation at high
    // speed also lies within AXIS_BAND Ω of it and must not pay for the search.
    let band = if j1 == 0.0 {
        if s1.im.abs() < s1.re.abs() {
            AXIS_BAND
        } else {
            0.0
        }
    } else {
        LINE_BAND
    };
    let mut lines = Vec::new();
    if harmonics > 0 && (s1.im - j1 * omega / 2.0).abs() < band * omega {
        lines.push(j1);
    }
    // The line nearest the quasi-static frequency too, at low speed (ω_ref within LINE_BAND Ω
    // of a line jΩ/2, j >= 1): the start may have led to a strongly damped root of another
    // motion (1.06 Hz, ζ 0.80 at 4 m/s on 0.7 m coils) while the dof's least-damped root is
    // a parametric resonance on that line (2.5 Hz = Ω/2, ζ 0.151, as the Floquet route finds).
    let j_ref = (2.0 * omega_ref / omega).round();
    if harmonics > 0
        && j_ref >= 1.0
        && j_ref != j1
        && (omega_ref - j_ref * omega / 2.0).abs() < LINE_BAND * omega
    {
        lines.push(j_ref);
    }
    lines
}

/// `mode` flagged ambiguous when a `rival` root lies beside it near the line `Im s = jΩ/2`.
fn flag_rival(mut mode: Mode, rival: Option<c64>, name: &str, j: f64) -> Mode {
    if let Some(r) = rival {
        mode.ambiguous = true;
        let reason = format!(
            "root: another root of the characteristic equation, s = {:.4}{:+.4}i (ζ {:.4}), not a split partner, lies beside the least-damped one near Im s = {}Ω/2; the Hill route weighs no coil energy and cannot tell which is the {name} mode's (the Floquet route's energy shares can)",
            r.re,
            r.im,
            crate::periodic::damping_factor(r),
            j
        );
        mode.ambiguity = Some(match mode.ambiguity.take() {
            Some(first) => format!("{first}; {reason}"),
            None => reason,
        });
    }
    mode
}

/// The partner search of dof `a` at one truncation: the dof's share in `s1` (`share1`).
struct Search<'a> {
    sys: &'a HillSystem,
    harmonics: usize,
    a: usize,
    omega_ref: f64,
    share1: f64,
}

impl Search<'_> {
    /// The dof's further roots near each of `lines` (indices `j` of `Im s = jΩ/2`).
    fn roots_near_lines(&self, s1: c64, lines: &[f64]) -> Vec<c64> {
        let omega = self.sys.omega;
        let mut roots: Vec<c64> = Vec::new();
        for &j in lines {
            let line = j * omega / 2.0;
            let found = self.near_line(s1, line);
            // A root on the line found from an s1 off it is one member of a split pair; its
            // partner lies within a few of its own decay rates, so the search is repeated
            // from it (at 4 m/s on 0.7 m coils the search from the ζ 0.80 root finds the
            // member at Re s = -5.157 only, the least-damped one at -2.406 from there).
            let members: Vec<c64> = found
                .iter()
                .copied()
                .filter(|&r| {
                    (s1.im - line).abs() >= ON_LINE * omega && (r.im - line).abs() < ON_LINE * omega
                })
                .collect();
            roots.extend(found);
            for r in members {
                roots.extend(self.near_line(r, line));
            }
        }
        roots
    }

    fn near_line(&self, s1: c64, line: f64) -> Vec<c64> {
        let (sys, k, a) = (self.sys, self.harmonics, self.a);
        roots_near_line(sys, s1, line, k, a, self.omega_ref, self.share1)
    }

    /// The mode of a real multiplier `best` on the line `Im s = jΩ/2`: its branch from the
    /// null vector's harmonics relative to the line's principal exponent `λ₀` (`Im 0` or
    /// `Ω/2`).
    fn real_multiplier_mode(&self, name: &str, best: c64, j: f64) -> Mode {
        let (sys, harmonics, omega) = (self.sys, self.harmonics, self.sys.omega);
        let odd = (j as i64).rem_euclid(2) == 1;
        let kind = if odd {
            Multiplier::RealNegative
        } else {
            Multiplier::RealPositive
        };
        let im0 = if odd { omega / 2.0 } else { 0.0 };
        let lambda0 = c64::new(best.re, im0);
        // Harmonics relative to λ₀: best = λ₀ + i m Ω (up to the truncation's small offset).
        let m = ((best.im - im0) / omega).round() as i64;
        let p = null_vector(sys, best, harmonics);
        let c = dof_harmonics(sys, &p, self.a);
        let kk = harmonics as i64;
        let shifted: Vec<c64> = (-kk - m.abs()..=kk + m.abs())
            .map(|k| {
                let src = k - m;
                if src.abs() <= kk {
                    c[(src + kk) as usize]
                } else {
                    c64::new(0.0, 0.0)
                }
            })
            .collect();
        let b = branch_from_harmonics(lambda0, omega, &shifted, self.omega_ref, kind);
        let part = participation_of(sys, best, harmonics, self.omega_ref);
        mode_from_branch(name, &b, kind, omega, part[self.a], 0.0)
    }
}

/// `|s| / Ω` below which the root of a free surge is taken as it is, without the search for
/// a split partner near `Im s = 0` (the constant-thrust surge, `|s| ≈ 0.01-0.5 s⁻¹`, and a speed
/// loop of a few Hz lie far below `Ω/2 ≥ 26 s⁻¹` from 5 m/s up; the search cost 50 ms a point).
pub const SLOW_SURGE: f64 = 0.1;

/// Relative difference of real parts `|Re s2 - Re s1| / |s1|` below which a root found by the
/// partner search is a copy of s1 (its conjugate copy `jΩ - ω` has the same real part; the
/// truncation moves copies by ~1e-8 relative, measured at 3.5 m/s with K = 4). Secant roots
/// converge to ~1e-10 relative ([`super::ROOT_TOL`]).
pub const COPY_TOL: f64 = 1e-6;

/// A root of another motion near the line is a rival of the reported root `s` (the mode is
/// flagged ambiguous) when its real part is within `RIVAL_RATE |Re s|` of it, i.e. its decay
/// rate within a factor 2: such roots can hold much of the dof's energy (26-50 % in the
/// Floquet eigenvectors at 2.4-2.6 m/s) or little (2 %), which the Hill route cannot tell.
/// Roots of the mostly electrical motions decay at about `1/τ` (11 /s, twice the heave's
/// 4-6 /s at 2.4-2.6 m/s) and fall outside. A choice, not a measured bound.
pub const RIVAL_RATE: f64 = 1.0;

/// `s2` and `s1` are the two members of a split pair (both on the line, checked by the
/// caller): further apart along the real axis than across it
/// (`|Re s2 - Re s1| > |Im s2 - Im s1|`; on the line `ΔIm` is the truncation's ~1e-6 Ω).
fn is_split_partner(s1: c64, s2: c64) -> bool {
    (s2.re - s1.re).abs() > (s2.im - s1.im).abs()
}

/// Half-extent of the region the partner search may explore, in units of its `reach`
/// (`max(|Re s₁|, 0.05 Ω)`) along the real axis: split members lie within a few `|Re s₁|` of
/// each other (the starts go out to one reach). Across it the search stays within `Ω/2` of the
/// line (farther is another line's copy). An iterate outside is abandoned: the deflated
/// function decays like `|s|^-2n` away from the roots met, and its secant can run to infinity.
pub const PARTNER_REGION: f64 = 8.0;

/// Further roots of dof `a` near the line `Im s = line`: the characteristic function deflated
/// by `s1`, every root met so far and their conjugates, solved from [`PARTNER_STARTS`] on the
/// line ([`partner_root`]). Only roots in which the dof holds at least half of its share in
/// `s1` are kept.
fn roots_near_line(
    sys: &HillSystem,
    s1: c64,
    line: f64,
    harmonics: usize,
    a: usize,
    omega_ref: f64,
    share1: f64,
) -> Vec<c64> {
    // Deflated: s1, every root met so far, and their conjugates (the truncated system is
    // exactly conjugate-symmetric: harmonics k and -k swap).
    let mut met = Met {
        roots: vec![s1, s1.conj()],
        averaged: Vec::new(),
    };
    if line == 0.0 && harmonics > 0 {
        // The averaged model's copy of s1, which deflates its stage of the search.
        let Ok(s1_avg) = secant(|x| sys.characteristic(x, 0), s1) else {
            return Vec::new();
        };
        met.averaged = vec![s1_avg, s1_avg.conj()];
    }
    let mut found: Vec<c64> = Vec::new();
    let reach = s1.re.abs().max(0.05 * sys.omega);
    let region = Region {
        centre: s1.re,
        half_width: PARTNER_REGION * reach,
        line,
        half_height: 0.5 * sys.omega,
    };
    // A static instability (s1 on the positive real axis) first tries its mirror image -s1,
    // where an undamped one's partner lies (a damped one's within its damping), and ends the
    // search at its split partner.
    let unstable = line == 0.0 && s1.re > 0.0 && s1.im.abs() < ON_LINE * sys.omega;
    let mirror = unstable.then(|| c64::new(-s1.re, line));
    let starts = PARTNER_STARTS.map(|side| c64::new(s1.re + side * reach, line));
    for start in mirror.into_iter().chain(starts) {
        let Some(s2) = partner_root(sys, start, harmonics, &mut met, &region) else {
            continue;
        };
        if (s2.im - line).abs() < LINE_BAND * sys.omega
            && participation_of(sys, s2, harmonics, omega_ref)[a] >= 0.5 * share1
        {
            found.push(s2);
            let on_line = (s2.im - line).abs() < ON_LINE * sys.omega;
            if unstable && on_line && is_split_partner(s1, s2) {
                break;
            }
        }
        if found.len() >= 2 {
            break;
        }
    }
    found
}

/// The roots met by a partner search (with their conjugates): at the truncation searched, and
/// their copies in the averaged model (`K = 0`) for a search on the real axis.
struct Met {
    roots: Vec<c64>,
    averaged: Vec<c64>,
}

/// The region a partner search may explore ([`PARTNER_REGION`]).
struct Region {
    centre: f64,
    half_width: f64,
    line: f64,
    half_height: f64,
}

impl Region {
    fn contains(&self, x: c64) -> bool {
        (x.re - self.centre).abs() <= self.half_width
            && (x.im - self.line).abs() <= self.half_height
    }
}

/// The characteristic function at truncation `harmonics` deflated by `met` (`NaN` outside
/// `region` or where not finite, which ends the secant with `HillNotConverged` before the
/// system is evaluated there).
fn deflated(
    sys: &HillSystem,
    x: c64,
    harmonics: usize,
    met: &[c64],
    region: &Region,
) -> (c64, f64) {
    if !region.contains(x) {
        return (c64::new(f64::NAN, f64::NAN), f64::NAN);
    }
    let (mut f, mut scale) = sys.characteristic(x, harmonics);
    for r in met {
        let d = x - r;
        f /= d;
        scale /= d.norm().max(f64::MIN_POSITIVE);
    }
    (f, scale)
}

/// One root of the deflated characteristic function from `start`, added to `met`. On the real
/// axis (a static instability or an overdamped pair: the averaged model has the same roots
/// there to the truncation's ~1e-5) the secant first runs on the averaged model (`K = 0`,
/// deflated by the averaged copies of the roots met; `(2K+1)²` times cheaper), then from its
/// root at `harmonics`: the far starts' wandering iterates cost `K = 0` evaluations (the
/// two-row vehicle at 30 m/s: ~150 of its ~190 `K = 2` evaluations were such searches). Off
/// the axis (parametric resonances, which the averaged model lacks) the secant runs at
/// `harmonics` from `start`.
fn partner_root(
    sys: &HillSystem,
    start: c64,
    harmonics: usize,
    met: &mut Met,
    region: &Region,
) -> Option<c64> {
    let averaged = !met.averaged.is_empty();
    let from = if averaged {
        let r0 = secant(|x| deflated(sys, x, 0, &met.averaged, region), start).ok()?;
        met.averaged.extend([r0, r0.conj()]);
        r0
    } else {
        start
    };
    let s2 = match averaged.then(|| known_root(sys, from, harmonics, met, region)) {
        Some(Some(s2)) => s2,
        _ => {
            let s2 = secant(|x| deflated(sys, x, harmonics, &met.roots, region), from).ok()?;
            if averaged {
                sys.continued.put(harmonics, from, s2);
            }
            s2
        }
    };
    met.roots.extend([s2, s2.conj()]);
    Some(s2)
}

/// The root at `harmonics` continued before from the averaged root `r0` (by the ladder or an
/// earlier search, [`super::memo::Continued`]), when the secant from `r0` would reach it: `r0`
/// and the root inside `region` (the deflated function is evaluated there) and the root not
/// deflated already (the secant would not converge to it).
fn known_root(
    sys: &HillSystem,
    r0: c64,
    harmonics: usize,
    met: &Met,
    region: &Region,
) -> Option<c64> {
    let s2 = sys.continued.get(harmonics, r0)?;
    let deflated = met
        .roots
        .iter()
        .any(|m| (m - s2).norm() <= super::memo::KNOWN_ROOT * s2.norm());
    (region.contains(r0) && region.contains(s2) && !deflated).then_some(s2)
}
