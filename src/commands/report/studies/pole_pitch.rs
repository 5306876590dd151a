//! The pole-pitch sensitivity: ζ at the report's two speeds and the critical speed against the
//! unstated pole pitch, coupling on and off; its figure and comparison rows.

use super::plan::{hill_ladder, Plan};
use crate::commands::report::reference::{reference, Key};
use crate::commands::report::{ReportCases, Section};
use crate::commands::AppError;
use maglev_damping::case::Case;
use maglev_damping::model::Maglev;
use maglev_damping::report::Stacked;
use maglev_damping::stability::curve::Method;

/// ζ(10 m/s), ζ(25 m/s) and the critical speed against the pole pitch, coupling on and off.
pub(crate) struct PolePitchStudy {
    /// (pole pitch, ζ(10), ζ(25), critical speed), coupling on.
    pub(crate) rows: Vec<(f64, f64, f64, f64)>,
    /// The same with the coupling off.
    pub(crate) uncoupled: Vec<(f64, f64, f64, f64)>,
}

pub(crate) const POLE_PITCHES: [f64; 7] = [1.5, 1.65, 1.8, 1.95, 2.1, 2.25, 2.4];

/// The pole pitches whose numbers join the comparison table.
const POLE_PITCH_ROWS: [f64; 3] = [1.8, 2.1, 2.4];

/// Bracket (m/s) of the critical speed at every pole pitch.
const CRITICAL_BRACKET: (f64, f64) = (6.0, 30.0);

/// ζ at the report's two speeds (`speeds`) and the critical speed against the pole pitch.
fn pole_pitch_study(
    base: &Case,
    range: (f64, f64),
    pitches: &[f64],
    speeds: (f64, f64),
) -> Result<PolePitchStudy, AppError> {
    use maglev_damping::quadrature::brent_root;
    use maglev_damping::stability::curve::stability_point;
    use rayon::prelude::*;
    let configs: Vec<(f64, bool)> = pitches
        .iter()
        .flat_map(|&t| [(t, true), (t, false)])
        .collect();
    let cases = configs
        .iter()
        .map(|&(tau, coupling)| {
            let mut c = base.with_field("magnets.pole_pitch_m", tau)?;
            c.guideway.coupling = coupling;
            Ok(c)
        })
        .collect::<Result<Vec<Case>, AppError>>()?;
    let results: Vec<(f64, f64, f64, f64)> = cases
        .par_iter()
        .zip(&configs)
        .map(|(c, &(tau, _))| {
            let m = Maglev::from_case(c);
            let z = |v: f64| {
                stability_point(&m, v, range, Method::Hill)
                    .least_damped()
                    .map_or(f64::NAN, |x| x.zeta)
            };
            let (lo, hi) = CRITICAL_BRACKET;
            let vc = brent_root(z, lo, hi, 1e-3).unwrap_or(f64::NAN);
            (tau, z(speeds.0), z(speeds.1), vc)
        })
        .collect();
    let (on, off): (Vec<_>, Vec<_>) = results.iter().zip(&configs).partition(|(_, c)| c.1);
    Ok(PolePitchStudy {
        rows: on.into_iter().map(|x| *x.0).collect(),
        uncoupled: off.into_iter().map(|x| *x.0).collect(),
    })
}

impl PolePitchStudy {
    fn figure(&self) -> Stacked {
        use maglev_damping::report::{LineChart, Series, SeriesKind};
        type Row = (f64, f64, f64, f64);
        let lo = self.rows.first().map_or(f64::NAN, |r| r.0);
        let hi = self.rows.last().map_or(f64::NAN, |r| r.0);
        // One panel per quantity: coupling on, coupling off and the report's value (its pole
        // pitch is unknown: a horizontal line).
        let panel = |y_label: &str, f: fn(&Row) -> f64, report: (&str, f64)| {
            let pts = |rows: &[Row]| rows.iter().map(|r| (r.0, f(r))).collect::<Vec<_>>();
            let mut c = LineChart::new("", "pole pitch τ_p (m)", y_label);
            c.series.push(
                Series::new("coupling on", pts(&self.rows), SeriesKind::LineMarkers).with_color(0),
            );
            c.series.push(
                Series::new(
                    "coupling off",
                    pts(&self.uncoupled),
                    SeriesKind::LineMarkers,
                )
                .with_color(1),
            );
            c.series
                .push(Series::line(report.0, vec![(lo, report.1), (hi, report.1)]).with_color(6));
            c
        };
        let (a, b, vc) = (
            reference(Key::Zeta10),
            reference(Key::Zeta25),
            reference(Key::CriticalSpeed),
        );
        let at = |r: &crate::commands::report::reference::Reference| {
            (
                format!("ζ at {} m/s (-)", r.speed_m_s),
                format!("report, {} m/s ({})", r.speed_m_s, r.stated),
            )
        };
        let ((a_axis, a_line), (b_axis, b_line)) = (at(a), at(b));
        let mut z25 = panel(&b_axis, |r| r.2, (&b_line, b.value));
        z25.hlines = vec![0.0];
        let vc_line = format!("report ({})", vc.stated);
        Stacked {
            title: "Sensitivity to the unstated pole pitch, two SCMs".into(),
            panels: vec![
                panel(&a_axis, |r| r.1, (&a_line, a.value)),
                z25,
                panel(
                    &format!("critical speed ({})", vc.unit),
                    |r| r.3,
                    (&vc_line, vc.value),
                ),
            ],
        }
    }
}

/// The pole-pitch sensitivity: its figure and a row per pole pitch of [`POLE_PITCH_ROWS`].
pub(crate) fn pole_pitch_section(c: &ReportCases, plan: &Plan) -> Result<Section, AppError> {
    let (z10, z25, vc) = (
        reference(Key::Zeta10),
        reference(Key::Zeta25),
        reference(Key::CriticalSpeed),
    );
    let speeds = (z10.speed_m_s, z25.speed_m_s);
    let study = pole_pitch_study(&c.two, c.range(), &plan.pole_pitches, speeds)?;
    let mut s = Section::default();
    s.figure(
        "pole_pitch",
        study.figure(),
        &format!(
            "Pole-pitch sensitivity: how the report's damping numbers move with the unstated pole pitch and with the coil-to-coil coupling: ζ at {} and {} m/s (Hill, adaptive {}, at the equilibrium gap) and the critical speed (root of ζ = 0), two SCMs.",
            speeds.0,
            speeds.1,
            hill_ladder(),
        ),
        &format!(
            "maglev-damping stability {} --method hill (with magnets.pole_pitch_m and guideway.coupling varied)",
            c.two.name,
        ),
    );
    let stated = format!("{}, {}, ~{} {}", z10.value, z25.value, vc.value, vc.unit);
    for (tau, a, b, v) in study.rows.iter().filter(|r| POLE_PITCH_ROWS.contains(&r.0)) {
        s.row(
            &format!(
                "pole pitch {tau} m (coupling on): ζ({}), ζ({}), critical speed",
                speeds.0, speeds.1
            ),
            &stated,
            format!("{a:.4}, {b:.4}, {v:.2} {}", vc.unit),
            String::from("sensitivity"),
        );
    }
    Ok(s)
}
