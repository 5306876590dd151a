//! One grid point: its computation and its row in the tables.
//!
//! A row holds the inputs (index, speed, field values), the equilibrium gap, the least-damped
//! mode (dof, ζ, frequency, Re λ, ambiguity) and the outcome, tagged as the `stability` command
//! tags a mode (`parametric_resonance`, `static_instability`, ...). `note` says why a mode is
//! ambiguous. A map computed by both routes (`--method both`) holds the Floquet mode, the Hill
//! route's ζ, their difference and `routes_differ` (difference above
//! [`ROUTE_AGREEMENT`](crate::stability::curve::ROUTE_AGREEMENT), or one route without modes,
//! as [`route_differences`] decides for `stability --method both`), the reason in `note`.
//! Points without a damping factor (no equilibrium, numerical failure) keep their row with
//! empty mode fields and a message.

use super::grid::GridSpec;
use super::run::PointModel;
use crate::case::Case;
use crate::report::csv::format_f64;
use crate::report::CsvValue;
use crate::stability::curve::{route_differences, Method, Outcome, StabilityPoint};
use crate::stability::modes::Mode;
use serde::Serialize;
use std::panic::{catch_unwind, AssertUnwindSafe};

/// What a point produced: for a point with modes, the tag of its least-damped mode
/// ([`crate::stability::modes::Mode::tag`], as in the `stability` table).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum OutcomeTag {
    /// Modes were computed; the row holds the least-damped one, an ordinary mode.
    Modes,
    /// The least-damped mode is a real growing exponent (ζ = -1).
    StaticInstability,
    /// The least-damped mode's pair has split at `jΩ/2` and decays (`|μ| < 1`).
    ParametricResonance,
    /// The same, growing (`|μ| > 1`).
    ParametricInstability,
    /// No equilibrium gap in the case's range.
    NoEquilibrium,
    /// A numerical failure.
    Failed,
}

impl OutcomeTag {
    const ALL: [OutcomeTag; 6] = [
        OutcomeTag::Modes,
        OutcomeTag::StaticInstability,
        OutcomeTag::ParametricResonance,
        OutcomeTag::ParametricInstability,
        OutcomeTag::NoEquilibrium,
        OutcomeTag::Failed,
    ];

    /// The name used in tables.
    pub fn name(self) -> &'static str {
        match self {
            OutcomeTag::Modes => "modes",
            OutcomeTag::StaticInstability => "static_instability",
            OutcomeTag::ParametricResonance => "parametric_resonance",
            OutcomeTag::ParametricInstability => "parametric_instability",
            OutcomeTag::NoEquilibrium => "no_equilibrium",
            OutcomeTag::Failed => "failed",
        }
    }

    fn parse(s: &str) -> Option<OutcomeTag> {
        Self::ALL.into_iter().find(|t| t.name() == s)
    }

    /// The point has a damping factor (modes of any kind).
    pub fn has_modes(self) -> bool {
        !matches!(self, OutcomeTag::NoEquilibrium | OutcomeTag::Failed)
    }

    /// A parametric resonance or instability.
    pub fn is_parametric(self) -> bool {
        matches!(
            self,
            OutcomeTag::ParametricResonance | OutcomeTag::ParametricInstability
        )
    }
}

/// The result of one grid point.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PointRow {
    /// Point index in the grid.
    pub index: usize,
    /// Speed (m/s).
    pub speed_m_s: f64,
    /// Values of the varied fields, in the order of the grid's axes.
    pub values: Vec<f64>,
    /// Equilibrium gap (m), when found.
    pub gap_m: Option<f64>,
    /// Quasi-static heave frequency (Hz), when an equilibrium was found.
    pub quasi_static_hz: Option<f64>,
    /// Dof of the least-damped mode.
    pub mode: Option<String>,
    /// Damping factor ζ of the least-damped mode.
    pub zeta: Option<f64>,
    /// Its frequency (Hz).
    pub frequency_hz: Option<f64>,
    /// Re λ of its exponent (1/s).
    pub exponent_re: Option<f64>,
    /// Its identification is ambiguous.
    pub ambiguous: Option<bool>,
    /// What the point produced.
    pub outcome: OutcomeTag,
    /// Maps by both routes: the Hill route's least-damped ζ.
    pub zeta_hill: Option<f64>,
    /// Maps by both routes: `|ζ - ζ_hill|` when both routes have modes.
    pub route_difference: Option<f64>,
    /// Maps by both routes: the routes differ (by more than `ROUTE_AGREEMENT`, or one has no
    /// modes).
    pub routes_differ: Option<bool>,
    /// Why the mode is ambiguous, and why the routes differ; empty otherwise; one line.
    pub note: String,
    /// Why there is no damping factor (empty for modes); one line.
    pub message: String,
}

/// Columns of the fixed part after the field values.
const RESULT_COLUMNS: [&str; 13] = [
    "gap_m",
    "quasi_static_hz",
    "mode",
    "zeta",
    "frequency_hz",
    "exponent_re",
    "ambiguous",
    "outcome",
    "zeta_hill",
    "route_difference",
    "routes_differ",
    "note",
    "message",
];

/// `yes`/`no` of a flag in the tables.
fn yes_no(flag: Option<bool>) -> CsvValue {
    flag.map(|a| if a { "yes" } else { "no" }).into()
}

/// A flag read back from `yes`/`no`/empty.
fn parse_yes_no(what: &str, s: &str) -> Result<Option<bool>, String> {
    match s {
        "" => Ok(None),
        "yes" => Ok(Some(true)),
        "no" => Ok(Some(false)),
        other => Err(format!("{what} `{other}` is not yes or no")),
    }
}

/// The text of a panic's payload.
fn panic_text(payload: &(dyn std::any::Any + Send)) -> String {
    payload
        .downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| payload.downcast_ref::<String>().cloned())
        .unwrap_or_default()
}

/// Computes point `index` of `spec` with `model` built from `case` (the point's case; on a
/// coil network, [`PointModel::stability_point`]): by the map's route, and for a map by both routes by the Hill route too ([`PointRow::compare`]). A
/// panic inside the numerics becomes a `failed` outcome rather than ending the run.
pub fn evaluate(spec: &GridSpec, index: usize, model: &PointModel, case: &Case) -> PointRow {
    let (speed, values) = spec.inputs(index);
    let range = (case.operating.gap_min_m, case.operating.gap_max_m);
    let point = |method: Method| {
        catch_unwind(AssertUnwindSafe(|| {
            model.stability_point(speed, range, method)
        }))
        .map_err(|payload| format!("panicked: {}", panic_text(payload.as_ref())))
    };
    match point(spec.method.primary()) {
        Ok(p) => {
            let mut row = PointRow::from_point(index, values, &p, &spec.modes);
            if let Some(check) = spec.method.check() {
                match point(check) {
                    Ok(h) => row.compare(&p, &h, &spec.modes),
                    Err(text) => {
                        row.routes_differ = Some(true);
                        row.push_note(&format!("routes differ: the Hill route {text}"));
                    }
                }
            }
            row.finite_or_failed()
        }
        Err(text) => PointRow::empty(index, speed, values, OutcomeTag::Failed, &text),
    }
}

/// The least-damped mode of `p` among the coordinates `modes` (all of them when empty).
fn least_damped<'a>(p: &'a StabilityPoint, modes: &[String]) -> Option<&'a Mode> {
    if modes.is_empty() {
        return p.least_damped();
    }
    match &p.outcome {
        Outcome::Modes { modes: all } => all
            .iter()
            .filter(|m| modes.contains(&m.dof))
            .min_by(|a, b| a.zeta.total_cmp(&b.zeta)),
        _ => None,
    }
}

impl PointRow {
    fn empty(
        index: usize,
        speed_m_s: f64,
        values: Vec<f64>,
        outcome: OutcomeTag,
        message: &str,
    ) -> PointRow {
        PointRow {
            index,
            speed_m_s,
            values,
            gap_m: None,
            quasi_static_hz: None,
            mode: None,
            zeta: None,
            frequency_hz: None,
            exponent_re: None,
            ambiguous: None,
            outcome,
            zeta_hill: None,
            route_difference: None,
            routes_differ: None,
            note: String::new(),
            message: message.replace(['\n', '\r'], " "),
        }
    }

    /// Appends `text` to the note (`; ` between parts), on one line.
    fn push_note(&mut self, text: &str) {
        if !self.note.is_empty() {
            self.note.push_str("; ");
        }
        self.note.push_str(&text.replace(['\n', '\r'], " "));
    }

    /// Adds the check of Floquet point `floquet` (this row's) against Hill point `hill` of the
    /// same speed: Hill's ζ, the difference, the flag and its reason ([`route_differences`],
    /// the rule of `stability --method both`), and the Hill mode's ambiguity.
    /// The least-damped mode is taken over `modes` (every mode when empty); the route flag
    /// covers every mode.
    pub fn compare(&mut self, floquet: &StabilityPoint, hill: &StabilityPoint, modes: &[String]) {
        let h = least_damped(hill, modes);
        self.zeta_hill = h.map(|m| m.zeta);
        self.route_difference = self.zeta.zip(self.zeta_hill).map(|(a, b)| (a - b).abs());
        let differences =
            route_differences(std::slice::from_ref(floquet), std::slice::from_ref(hill));
        self.routes_differ = Some(!differences.is_empty());
        if let Some(reason) = h.and_then(|m| m.ambiguity.as_deref()) {
            self.push_note(&format!("Hill: {reason}"));
        }
        for d in &differences {
            self.push_note(&format!("routes differ: {}", d.reason));
        }
    }

    /// The row of a computed stability point: its least-damped mode over `modes` (every mode
    /// when empty, [`crate::sweep::GridSpec::modes`]).
    pub fn from_point(
        index: usize,
        values: Vec<f64>,
        p: &StabilityPoint,
        modes: &[String],
    ) -> PointRow {
        let tag_of = |tag: &str| {
            OutcomeTag::parse(tag)
                .filter(|t| t.has_modes())
                .unwrap_or(OutcomeTag::Modes)
        };
        let (tag, message) = match &p.outcome {
            Outcome::Modes { .. } => (
                least_damped(p, modes).map_or(OutcomeTag::Modes, |m| tag_of(m.tag())),
                "",
            ),
            Outcome::NoEquilibrium { reason } => (OutcomeTag::NoEquilibrium, reason.as_str()),
            Outcome::Failed { message } => (OutcomeTag::Failed, message.as_str()),
        };
        let mut row = PointRow::empty(index, p.speed_m_s, values, tag, message);
        row.gap_m = p.gap_m;
        row.quasi_static_hz = p.quasi_static_hz;
        if let Some(m) = least_damped(p, modes) {
            row.mode = Some(m.dof.clone());
            row.zeta = Some(m.zeta);
            row.frequency_hz = Some(m.frequency_hz);
            row.exponent_re = Some(m.exponent_re);
            row.ambiguous = Some(m.ambiguous);
            if let Some(reason) = &m.ambiguity {
                row.push_note(reason);
            }
        }
        row
    }

    /// ζ, or NaN for a point without a damping factor.
    pub fn zeta_or_nan(&self) -> f64 {
        self.zeta.unwrap_or(f64::NAN)
    }

    /// The table header for a grid varying `fields`.
    pub fn header(fields: &[String]) -> Vec<String> {
        let mut h = vec!["index".to_string(), "speed_m_s".to_string()];
        h.extend(fields.iter().cloned());
        h.extend(RESULT_COLUMNS.iter().map(|s| s.to_string()));
        h
    }

    /// The row's fields, in [`PointRow::header`] order.
    pub fn csv_values(&self) -> Vec<CsvValue> {
        let mut v: Vec<CsvValue> = vec![self.index.into(), self.speed_m_s.into()];
        v.extend(self.values.iter().map(|&x| CsvValue::from(x)));
        v.extend([
            self.gap_m.into(),
            self.quasi_static_hz.into(),
            self.mode.clone().into(),
            self.zeta.into(),
            self.frequency_hz.into(),
            self.exponent_re.into(),
            yes_no(self.ambiguous),
            self.outcome.name().into(),
            self.zeta_hill.into(),
            self.route_difference.into(),
            yes_no(self.routes_differ),
            self.note.as_str().into(),
            self.message.as_str().into(),
        ]);
        v
    }

    /// The row's fields as plain text (unquoted), in [`PointRow::header`] order: what the
    /// journal writes (through the `csv` crate) and its checksum covers.
    pub fn text_fields(&self) -> Vec<String> {
        self.csv_values()
            .iter()
            .map(|v| match v {
                CsvValue::Num(x) => format_f64(*x),
                CsvValue::Int(i) => i.to_string(),
                CsvValue::Text(t) => t.clone(),
                CsvValue::Empty => String::new(),
            })
            .collect()
    }

    /// Reads a row from its fields `f` ([`PointRow::text_fields`]) of a table varying
    /// `n_fields` fields.
    pub fn from_fields<S: AsRef<str>>(f: &[S], n_fields: usize) -> Result<PointRow, String> {
        let want = 2 + n_fields + RESULT_COLUMNS.len();
        if f.len() != want {
            return Err(format!("{} fields, expected {want}", f.len()));
        }
        let f: Vec<&str> = f.iter().map(AsRef::as_ref).collect();
        let num = |s: &str| {
            s.parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| format!("`{s}` is not a finite number"))
        };
        let opt = |s: &str| {
            if s.is_empty() {
                Ok(None)
            } else {
                num(s).map(Some)
            }
        };
        let r = &f[2 + n_fields..];
        let ambiguous = parse_yes_no("ambiguous", r[6])?;
        Ok(PointRow {
            index: f[0]
                .parse()
                .map_err(|_| format!("index `{}` is not a point index", f[0]))?,
            speed_m_s: num(f[1])?,
            values: f[2..2 + n_fields]
                .iter()
                .map(|s| num(s))
                .collect::<Result<_, _>>()?,
            gap_m: opt(r[0])?,
            quasi_static_hz: opt(r[1])?,
            mode: (!r[2].is_empty()).then(|| r[2].to_string()),
            zeta: opt(r[3])?,
            frequency_hz: opt(r[4])?,
            exponent_re: opt(r[5])?,
            ambiguous,
            outcome: OutcomeTag::parse(r[7])
                .ok_or_else(|| format!("unknown outcome `{}`", r[7]))?,
            zeta_hill: opt(r[8])?,
            route_difference: opt(r[9])?,
            routes_differ: parse_yes_no("routes_differ", r[10])?,
            note: r[11].to_string(),
            message: r[12].to_string(),
        })
    }

    /// A row whose numbers are all finite, or else the same point as a `failed` outcome naming
    /// the first quantity that is not (issue 21: a non-finite result is an outcome with a
    /// message, never a number in a table).
    pub fn finite_or_failed(self) -> PointRow {
        let named = [
            ("gap_m", self.gap_m),
            ("quasi_static_hz", self.quasi_static_hz),
            ("zeta", self.zeta),
            ("frequency_hz", self.frequency_hz),
            ("exponent_re", self.exponent_re),
            ("zeta_hill", self.zeta_hill),
            ("route_difference", self.route_difference),
        ];
        match named
            .iter()
            .find(|(_, v)| v.is_some_and(|x| !x.is_finite()))
        {
            None => self,
            Some((name, v)) => PointRow::empty(
                self.index,
                self.speed_m_s,
                self.values.clone(),
                OutcomeTag::Failed,
                &format!(
                    "{name} = {} is not a finite number",
                    format_f64(v.unwrap_or(f64::NAN))
                ),
            ),
        }
    }

    /// The row's inputs equal point `index` of `spec`, bit for bit.
    pub fn matches_grid(&self, spec: &GridSpec) -> bool {
        if self.index >= spec.n_points() {
            return false;
        }
        let (speed, values) = spec.inputs(self.index);
        let same = |a: f64, b: f64| a.to_bits() == b.to_bits();
        same(speed, self.speed_m_s)
            && values.len() == self.values.len()
            && values.iter().zip(&self.values).all(|(&a, &b)| same(a, b))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rows_round_trip_through_text_fields() {
        let mut row = PointRow::empty(
            7,
            1.0 / 3.0,
            vec![0.1 + 0.2, 2.0],
            OutcomeTag::Failed,
            "a, \"quoted\"\nmessage",
        );
        let back = PointRow::from_fields(&row.text_fields(), 2).unwrap();
        assert_eq!(back, row);
        assert_eq!(back.message, "a, \"quoted\" message");
        row.outcome = OutcomeTag::Modes;
        row.message.clear();
        (row.gap_m, row.zeta, row.mode, row.ambiguous) = (
            Some(0.1524 + 1.0 / 3.0e17),
            Some(-1.5e-7),
            Some("z".into()),
            Some(false),
        );
        let back = PointRow::from_fields(&row.text_fields(), 2).unwrap();
        assert_eq!(back, row);
        assert_eq!(back.zeta.unwrap().to_bits(), (-1.5e-7f64).to_bits());
        // The columns of a map by both routes, and every outcome tag.
        row.outcome = OutcomeTag::ParametricResonance;
        (row.zeta_hill, row.route_difference, row.routes_differ) =
            (Some(-1.5e-7 + 3e-6), Some(3e-6), Some(true));
        row.note = "runner-up harmonic 0.6 of the winner, \"k = -1\"; routes differ: x".into();
        let back = PointRow::from_fields(&row.text_fields(), 2).unwrap();
        assert_eq!(back, row);
        for tag in OutcomeTag::ALL {
            assert_eq!(OutcomeTag::parse(tag.name()), Some(tag));
        }
        let mut f = row.text_fields();
        f[14] = "perhaps".into();
        assert!(
            PointRow::from_fields(&f, 2).is_err(),
            "routes_differ is yes or no"
        );
        assert!(PointRow::from_fields(&["1", "2"], 2).is_err());
        let mut f = row.text_fields();
        f[11] = "maybe".into();
        assert!(PointRow::from_fields(&f, 2).is_err());
        f = row.text_fields();
        f[7] = "NaN".into();
        assert!(
            PointRow::from_fields(&f, 2).is_err(),
            "a NaN ζ is not read back"
        );
    }

    /// A NaN or infinite result becomes a `failed` point naming the quantity.
    #[test]
    fn non_finite_results_become_failed_outcomes() {
        let mut row = PointRow::empty(3, 10.0, vec![1.8], OutcomeTag::Modes, "");
        (row.gap_m, row.zeta, row.mode) = (Some(0.15), Some(f64::NAN), Some("z".into()));
        let failed = row.clone().finite_or_failed();
        assert_eq!(failed.outcome, OutcomeTag::Failed);
        assert_eq!((failed.zeta, failed.gap_m), (None, None));
        assert_eq!(failed.message, "zeta = NaN is not a finite number");
        row.zeta = Some(0.01);
        assert_eq!(row.clone().finite_or_failed(), row);
    }
}
