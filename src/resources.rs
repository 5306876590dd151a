//! Work-size estimate of a case, checked before any work starts (issue 21 item 7).
//!
//! Every route works on a window of coils around the vehicle and a flux table of coil 0 on
//! `samples_per_period` offsets per coil pitch across that window (`steady/profile.rs`), summed
//! over the magnets; the Floquet route integrates a state of one current per window coil. So
//! the work and the memory grow with
//!
//! - the **coils per window** `W = 2 x / p + 1` per coil row, with `p` the coil pitch and `x`
//!   the influence half-length: the magnet row's half extent, half a coil, and the reach of the
//!   flux tail. The tail of a loop's flux falls like a dipole's, `Ψ ∝ d⁻³`, so `Ψ² < tol ·
//!   peak²` (`numerics.window_tolerance`) is reached about `tol^(-1/6) / 2` times the
//!   magnet-to-coil distance `d = gap_max + lateral clearance + half the coil` beyond the
//!   magnets. (Calibrated on [`crate::model::Maglev::influence_half_length`]: default case
//!   at the 0.5 m gap 14.4 m measured, 14.8 m estimated; coil row 50 m aside 788 m measured,
//!   794 m estimated.)
//! - the **flux-table entries** `W · S` (`S` = samples per period), each a jet of 43 numbers;
//! - the **jet evaluations** `W · S · magnets · coil rows`.
//!
//! The report's cases have ~30-57 coils per window and ~3 000 table entries. The limits below
//! leave a factor of ~40 above them and stop what would exhaust memory or run for hours
//! (issue 21: coils of 5e-5 m asked for 6 GB, coils of 5e-10 m never ended, 64 magnets of
//! 1000 m took 86 s and 7.9 GB for one speed, coil rows far from the magnets 13-43 s).
//! Only arithmetic on the case's fields: no model is built.

use crate::case::Case;

/// Most coils in the window of one coil row (the Floquet state has one current per coil;
/// dense matrices of that size in complex f64 take 64 MB).
pub const MAX_WINDOW_COILS: f64 = 2_000.0;
/// Most flux-table entries `W · S` (43 f64 each: 1e6 entries are 344 MB).
pub const MAX_TABLE_ENTRIES: f64 = 1.0e6;
/// Most jet evaluations for one flux table (`W · S · magnets · rows`; at ~1 µs each, ~100 s).
pub const MAX_JET_EVALUATIONS: f64 = 1.0e8;

/// The work size of a case (see the module docs).
#[derive(Clone, Debug, PartialEq)]
pub struct WorkSize {
    /// Estimated influence half-length (m).
    pub half_length_m: f64,
    /// Coil pitch (m).
    pub pitch_m: f64,
    /// Estimated coils in the window of one coil row.
    pub window_coils: f64,
    /// Samples per coil period.
    pub samples_per_period: f64,
    /// Magnets in all magnet rows.
    pub magnets: f64,
    /// Coil rows.
    pub coil_rows: f64,
}

impl WorkSize {
    /// The estimate for `case` (a validated case).
    pub fn of(case: &Case) -> WorkSize {
        if let Some(net) = &case.network {
            return WorkSize::of_network(case, net);
        }
        let (g, m, n) = (&case.guideway, &case.magnets, &case.numerics);
        let pitch = g.coil_length_m + g.coil_spacing_m;
        let half_extent =
            0.5 * (m.count.saturating_sub(1)) as f64 * m.pole_pitch_m + 0.5 * m.length_m;
        let clearance = g
            .rows_y_m
            .iter()
            .map(|yc| {
                m.rows_y_m
                    .iter()
                    .map(|ym| ((yc - ym).abs() - 0.5 * (g.coil_width_m + m.width_m)).max(0.0))
                    .fold(f64::INFINITY, f64::min)
            })
            .fold(0.0, f64::max);
        let distance = case.operating.gap_max_m
            + if clearance.is_finite() {
                clearance
            } else {
                0.0
            }
            + 0.5 * g.coil_length_m.max(g.coil_width_m);
        let reach = 0.5 * n.window_tolerance.powf(-1.0 / 6.0) * distance;
        let half_length = half_extent + 0.5 * g.coil_length_m + reach;
        WorkSize {
            half_length_m: half_length,
            pitch_m: pitch,
            window_coils: 2.0 * half_length / pitch + 1.0,
            samples_per_period: n.samples_per_period as f64,
            magnets: (m.count * m.rows_y_m.len().max(1)) as f64,
            coil_rows: g.rows_y_m.len().max(1) as f64,
        }
    }

    /// The estimate for a `[network]` case: the unit pitch, the loops' reach along x, and the
    /// distance `d` from the nearest magnet row's centre line to a loop's centre (sidewall
    /// magnets at `y = ±network.magnets_y_m`, height `operating.gap_max_m`; magnets under the
    /// vehicle at `y = magnets.rows_y_m`), plus half the loop and half the magnet's width
    /// (a sidewall magnet's height lies in the plane of that offset); every loop counts as a
    /// "coil row" of the jet evaluations (the mesh tables hold one jet per loop). Calibrated
    /// on [`crate::network::steady::NetworkModel::influence_half_length`] at the ends of the
    /// operating range: `scmaglev-like` 13.54 m (height 0.3 m, the longer) and 11.85 m
    /// (0.15 m: the nearer loop's larger peak ends the relative tail sooner) measured, 13.47 m
    /// estimated.
    fn of_network(case: &Case, net: &crate::case::network::NetworkSpec) -> WorkSize {
        let (m, n) = (&case.magnets, &case.numerics);
        let half_extent =
            0.5 * (m.count.saturating_sub(1)) as f64 * m.pole_pitch_m + 0.5 * m.length_m;
        let sidewalls = net.magnets_plane == "sidewalls";
        let rows: Vec<f64> = match net.magnets_y_m.filter(|_| sidewalls) {
            Some(y) => vec![-y, y],
            None => m.rows_y_m.clone(),
        };
        let loop_distance = |l: &crate::case::network::LoopSpec| {
            let [_, y, z] = l.center_m;
            let dz = if sidewalls {
                (z - case.operating.gap_max_m).abs()
            } else {
                case.operating.gap_max_m
            };
            rows.iter()
                .map(|ym| (y - ym).abs().hypot(dz))
                .fold(f64::INFINITY, f64::min)
                + 0.5 * l.length_m.max(l.width_m)
                + 0.5 * m.width_m
        };
        let distance = net.loops.iter().map(loop_distance).fold(0.0, f64::max);
        let reach_x = net
            .loops
            .iter()
            .map(|l| l.center_m[0].abs() + 0.5 * l.length_m)
            .fold(0.0, f64::max);
        let reach = 0.5 * n.window_tolerance.powf(-1.0 / 6.0) * distance;
        let half_length = half_extent + reach_x + reach;
        WorkSize {
            half_length_m: half_length,
            pitch_m: net.pitch_m,
            window_coils: 2.0 * half_length / net.pitch_m + 1.0,
            samples_per_period: n.samples_per_period as f64,
            magnets: (m.count * rows.len().max(1)) as f64,
            coil_rows: net.loops.len().max(1) as f64,
        }
    }

    /// Flux-table entries `W · S`.
    pub fn table_entries(&self) -> f64 {
        self.window_coils * self.samples_per_period
    }

    /// Jet evaluations `W · S · magnets · rows`.
    pub fn jet_evaluations(&self) -> f64 {
        self.table_entries() * self.magnets * self.coil_rows
    }

    /// `Ok` within every limit, else the message: the estimate, the limit, and the fields to
    /// change.
    pub fn check(&self) -> Result<(), String> {
        // NaN (from a degenerate case) counts as over the limit.
        let within = |v: f64, limit: f64| v.is_finite() && v <= limit;
        let geometry = "guideway.coil_length_m, guideway.coil_spacing_m (longer coils or a larger pitch), magnets.count, magnets.pole_pitch_m, magnets.length_m (a shorter magnet row), operating.gap_max_m, guideway.rows_y_m / magnets.rows_y_m (coil rows under the magnets) or numerics.window_tolerance";
        if !within(self.window_coils, MAX_WINDOW_COILS) {
            return Err(format!(
                "the coil window would hold about {:.3e} coils per row (a {:.4} m half-length over a {:.3e} m coil pitch), more than the limit of {MAX_WINDOW_COILS}; change {geometry}",
                self.window_coils, self.half_length_m, self.pitch_m
            ));
        }
        if !within(self.table_entries(), MAX_TABLE_ENTRIES) {
            return Err(format!(
                "the flux table would have about {:.3e} entries ({:.0} coils per window x {} samples per period), more than the limit of {MAX_TABLE_ENTRIES:e}; change numerics.samples_per_period or {geometry}",
                self.table_entries(), self.window_coils, self.samples_per_period
            ));
        }
        if !within(self.jet_evaluations(), MAX_JET_EVALUATIONS) {
            return Err(format!(
                "one flux table would take about {:.3e} jet evaluations ({:.0} coils per window x {} samples per period x {} magnets x {} coil rows), more than the limit of {MAX_JET_EVALUATIONS:e}; change magnets.count, magnets.rows_y_m, guideway.rows_y_m, numerics.samples_per_period or {geometry}",
                self.jet_evaluations(), self.window_coils, self.samples_per_period, self.magnets, self.coil_rows
            ));
        }
        Ok(())
    }
}

/// [`WorkSize::check`] of `case`, the message naming the case.
pub fn check_case(case: &Case) -> Result<(), String> {
    WorkSize::of(case)
        .check()
        .map_err(|m| format!("case {}: {m}", case.name))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::Maglev;

    /// The estimate follows the model's own window (within 25 %) for the default case at two
    /// gaps and for a coil row moved 5 and 50 m aside.
    #[test]
    fn the_estimate_follows_the_models_window() {
        let base = Case::default_case();
        let mut cases = vec![];
        for gap in [0.15, 0.5] {
            cases.push((
                base.clone().with_field("operating.gap_max_m", gap).unwrap(),
                gap,
            ));
        }
        for y in [5.0, 50.0] {
            cases.push((
                base.clone().with_field("guideway.rows_y_m[0]", y).unwrap(),
                0.5,
            ));
        }
        for (case, gap) in cases {
            let est = WorkSize::of(&case);
            let real = Maglev::from_case(&case).influence_half_length(gap);
            let ratio = est.half_length_m / real;
            assert!((0.75..1.25).contains(&ratio), "{real} m vs {est:?}");
            // Within the limits unless the window itself is over them (the row 50 m aside).
            let over = 2.0 * real / est.pitch_m + 1.0 > MAX_WINDOW_COILS;
            assert_eq!(est.check().is_err(), over, "{:?}", est.check());
        }
    }

    /// The estimate for the shipped network cases follows the network model's window (the
    /// longer of the two ends of the operating range) within 25 % (the flat rule's bound),
    /// inside the limits.
    #[test]
    fn the_network_estimate_follows_the_network_window() {
        for name in [
            "scmaglev-like",
            "figure-eight-sidewall",
            "figure-eight-cross-connected",
        ] {
            let path = concat!(env!("CARGO_MANIFEST_DIR"), "/cases/").to_string() + name + ".toml";
            let case = Case::from_path(std::path::Path::new(&path)).unwrap();
            let est = WorkSize::of(&case);
            let model = crate::network::from_case::network_model(&case)
                .unwrap()
                .unwrap();
            let op = &case.operating;
            let real = [op.gap_min_m, op.gap_max_m]
                .map(|z| model.influence_half_length(&crate::geometry::Pose::at(0.0, z)));
            let real = real[0].max(real[1]);
            let ratio = est.half_length_m / real;
            assert!((0.75..1.25).contains(&ratio), "{name}: {real} m vs {est:?}");
            assert!(est.check().is_ok());
        }
    }

    /// Issue 21 item 7's runaway inputs are refused by arithmetic alone (no model built),
    /// naming the estimate, the limit and the fields to change.
    #[test]
    fn runaway_cases_are_refused_naming_the_fields() {
        let base = Case::default_case();
        let set = |pairs: &[(&str, f64)]| {
            pairs
                .iter()
                .try_fold(base.clone(), |c, (f, v)| c.with_field(f, *v))
        };
        let tiny = |side: f64| {
            set(&[
                ("guideway.conductor_area_m2", (0.2 * side).powi(2)),
                ("guideway.coil_length_m", side),
                ("guideway.coil_width_m", side),
                ("guideway.coil_spacing_m", side),
            ])
        };
        let cases = [
            tiny(5e-5),
            tiny(5e-10),
            set(&[
                ("magnets.pole_pitch_m", 100.0),
                ("magnets.length_m", 100.0),
                ("magnets.count", 64.0),
            ]),
            // The same train inside the validation's ranges: 64 magnets of 20 m at 50 m.
            set(&[
                ("magnets.pole_pitch_m", 50.0),
                ("magnets.length_m", 20.0),
                ("magnets.count", 64.0),
            ]),
            set(&[("guideway.rows_y_m[0]", 100.0)]),
            set(&[
                ("numerics.samples_per_period", 4096.0),
                ("magnets.pole_pitch_m", 40.0),
                ("magnets.length_m", 20.0),
                ("magnets.count", 4.0),
            ]),
        ];
        let mut checked = 0;
        for case in cases {
            // The validation's plausibility ranges refuse some of these first (coils of
            // 5e-5 m): that is a clean input error too; the rest must be refused here.
            let case = match case {
                Ok(c) => c,
                Err(e) => {
                    assert!(
                        e.to_string().contains("allowed") || e.to_string().contains("must"),
                        "{e}"
                    );
                    continue;
                }
            };
            checked += 1;
            let start = std::time::Instant::now();
            let msg = check_case(&case).expect_err("runaway case accepted");
            assert!(start.elapsed().as_millis() < 10);
            assert!(msg.contains("limit") && msg.contains("change"), "{msg}");
        }
        assert!(
            checked >= 3,
            "only {checked} runaway cases reached the estimate"
        );
    }
}
