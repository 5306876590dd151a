//! Figures of a time-domain run in the style of the report's Figures 7-10 and 12-15: gap and
//! vertical speed (Figures 7, 14), lift and drag (Figures 8, 13), power waveforms (Figures 9,
//! 15), and lift with gap and vertical speed (Figures 10, 12). Each title names the start of the
//! coil currents (steady or zero), since the first seconds depend on it.

use crate::report::{LineChart, Series, Stacked};
use crate::timedomain::{DampingEstimate, Run, Sample, Start};

/// What a figure title says about a run.
#[derive(Clone, Debug)]
pub struct RunLabel {
    /// Case name.
    pub case_name: String,
    /// Speed (m/s).
    pub speed: f64,
    /// Initial gap (m).
    pub initial_gap: f64,
    /// Initial currents.
    pub start: Start,
}

impl RunLabel {
    /// The label of `run` of case `case_name`.
    pub fn of(run: &Run, case_name: &str) -> RunLabel {
        RunLabel {
            case_name: case_name.to_string(),
            speed: run.spec.speed,
            initial_gap: run.spec.initial_gap,
            start: run.spec.start,
        }
    }

    fn title(&self, what: &str) -> String {
        let start = match self.start {
            Start::Steady => "steady start",
            Start::ZeroCurrents => "zero-current start",
        };
        format!(
            "{what}: {}, {} m/s, initial gap {} m, {start}",
            self.case_name, self.speed, self.initial_gap
        )
    }
}

const T_LABEL: &str = "time t (s)";

fn points(samples: &[Sample], f: impl Fn(&Sample) -> f64) -> Vec<(f64, f64)> {
    samples.iter().map(|s| (s.t, f(s))).collect()
}

fn gap_panel(run: &Run, fit: Option<&DampingEstimate>) -> LineChart {
    let mut gap = LineChart::new("", T_LABEL, "gap z (m)");
    gap.series
        .push(Series::line("gap", points(&run.samples, |s| s.q[2])));
    gap.series.push(
        Series::line(
            "period mean",
            run.means.iter().map(|m| (m.t_mid, m.q[2])).collect(),
        )
        .with_color(1),
    );
    if let Some(est) = fit {
        let f = est.gap_fit;
        let curve = run
            .means
            .iter()
            .filter(|m| m.t_mid >= f.t_ref)
            .map(|m| (m.t_mid, f.eval(m.t_mid)))
            .collect();
        let name = format!("fit: ζ = {:.4}, {:.3} Hz", est.zeta, est.frequency_hz);
        gap.series.push(Series::line(name, curve).with_color(3));
    }
    gap
}

fn speed_panel(run: &Run) -> LineChart {
    let mut vz = LineChart::new("", T_LABEL, "vertical speed (m/s)");
    vz.series
        .push(Series::line("vertical speed v_z", points(&run.samples, |s| s.qd[2])).with_color(2));
    vz.hlines.push(0.0);
    vz
}

fn lift_panel(run: &Run) -> LineChart {
    let mut lift = LineChart::new("", T_LABEL, "lift (kN)");
    lift.series.push(Series::line(
        "lift Q_z",
        points(&run.samples, |s| s.lift / 1e3),
    ));
    lift.hlines.push(run.weight / 1e3);
    lift
}

/// The car body's vertical coordinate (its centre of mass from the design position over
/// the bogie, [`crate::effects::suspension::CarBody`]) and its period means.
fn body_panel(run: &Run) -> LineChart {
    let mut z = LineChart::new("", T_LABEL, "car body z (m)");
    z.series
        .push(Series::line("car body z", points(&run.samples, |s| s.body_q[2])).with_color(4));
    z.series.push(
        Series::line(
            "period mean",
            run.means.iter().map(|m| (m.t_mid, m.body_q[2])).collect(),
        )
        .with_color(1),
    );
    z
}

/// Report Figures 7 and 14: gap (with period means and the fitted damped sinusoid) and vertical
/// speed against time; with a car body whose `z` is free, its `z` in a third panel.
pub fn motion_figure(run: &Run, fit: Option<&DampingEstimate>, label: &RunLabel) -> Stacked {
    let mut panels = vec![gap_panel(run, fit), speed_panel(run)];
    if run.body_free.contains(&crate::geometry::Dof::Z) {
        panels.push(body_panel(run));
    }
    Stacked {
        title: label.title("Gap, vertical speed"),
        panels,
    }
}

/// Report Figures 8 and 13: lift and drag against time.
pub fn forces_figure(run: &Run, label: &RunLabel) -> Stacked {
    let mut drag = LineChart::new("", T_LABEL, "drag (kN)");
    drag.series
        .push(Series::line("drag -Q_x", points(&run.samples, |s| s.drag / 1e3)).with_color(1));
    Stacked {
        title: label.title("Lift, drag"),
        panels: vec![lift_panel(run), drag],
    }
}

/// Report Figures 9 and 15: longitudinal power `p_x = Q_x v` (report sign: negative, taken from
/// the propulsion), resistive power, and the vertical power `f_z v_z` (a separate panel, it is
/// a few per cent of the others).
pub fn power_figure(run: &Run, label: &RunLabel) -> Stacked {
    let mut main = LineChart::new("", T_LABEL, "power (kW)");
    main.series.push(Series::line(
        "p_x = Q_x v = −F_p v (propulsion)",
        points(&run.samples, |s| -s.propulsion_power / 1e3),
    ));
    main.series.push(
        Series::line(
            "resistive power Σ R i²",
            points(&run.samples, |s| s.resistive_power / 1e3),
        )
        .with_color(1),
    );
    main.hlines.push(0.0);
    let mut vertical = LineChart::new("", T_LABEL, "vertical power (kW)");
    vertical.series.push(
        Series::line(
            "vertical power p_z = f_z v_z",
            points(&run.samples, |s| s.vertical_power / 1e3),
        )
        .with_color(2),
    );
    vertical.hlines.push(0.0);
    Stacked {
        title: label.title("Power"),
        panels: vec![main, vertical],
    }
}

/// Report Figures 10 and 12: lift, gap and vertical speed against time.
pub fn waveforms_figure(run: &Run, fit: Option<&DampingEstimate>, label: &RunLabel) -> Stacked {
    Stacked {
        title: label.title("Lift, gap, vertical speed"),
        panels: vec![lift_panel(run), gap_panel(run, fit), speed_panel(run)],
    }
}
