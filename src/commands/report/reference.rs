//! The numbers and statements of the Argonne report that the page compares with this
//! program's, in one table ([`REFERENCES`]). The comparison rows and the report lines of the
//! pole-pitch figure read them from here; no report number is typed anywhere else.
//!
//! `source` says where in the report the value stands (its Section 4.2 and the figure it
//! belongs to); `ours` says how this program obtains the value it is compared with.

use maglev_damping::figures::report_page::ReportValue;

/// Which value of the report.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Key {
    CoilTimeConstant,
    CoilTimeConstant04,
    Lift,
    LiftToDrag,
    EquilibriumGap,
    HeaveFrequency,
    MaxVerticalSpeed,
    Zeta10,
    Zeta25,
    OneScmRun,
    Zeta10Coil04,
    CriticalSpeed,
    MostNegativeSpeed,
    HighSpeedZeta,
    OneScmCurve,
    RippleCoil04,
    LowestSpeed,
}

/// One value (or statement) of the report.
pub(super) struct Reference {
    pub(super) key: Key,
    /// What the report states.
    pub(super) quantity: &'static str,
    /// The report's number in `unit` (NaN: a statement without a number).
    pub(super) value: f64,
    /// Unit of `value` as printed (empty for a pure number).
    pub(super) unit: &'static str,
    /// The speed (m/s) the report gives the value at, where this program computes its own (NaN:
    /// none).
    pub(super) speed_m_s: f64,
    /// The report's words as the page prints them (holding `value`: a test checks it).
    pub(super) stated: &'static str,
    /// More of the report's words, printed where the row has room for them.
    pub(super) detail: &'static str,
    /// Where in the report.
    pub(super) source: &'static str,
    /// How this program obtains the value compared with it.
    pub(super) ours: &'static str,
}

const NONE: f64 = f64::NAN;

/// The report's values, in the order of the page's comparison table.
pub(super) const REFERENCES: &[Reference] = &[
    Reference {
        key: Key::CoilTimeConstant,
        quantity: "time constant L/R of a guideway coil (Table 1 coils)",
        value: 87.7,
        unit: "ms",
        speed_m_s: NONE,
        stated: "87.7 ms",
        detail: "(88 ms)",
        source: "Figure 11 caption (0.0877 s); Section 4.2 text: 88 ms",
        ours: "R and the GMD self inductance of one coil, as the coil command prints them",
    },
    Reference {
        key: Key::CoilTimeConstant04,
        quantity: "time constant L/R of a 0.4 m guideway coil",
        value: 82.0,
        unit: "ms",
        speed_m_s: NONE,
        stated: "82 ms",
        detail: "",
        source: "Section 4.2 (0.4 m coils, Figures 13-15)",
        ours: "as for the 0.5 m coil, on the 0.4 m coil case",
    },
    Reference {
        key: Key::Lift,
        quantity: "lift at the Figure 6 gap",
        value: 50.0,
        unit: "kN",
        speed_m_s: 20.0,
        stated: "> 50 kN",
        detail: "above 20 m/s",
        source: "Section 4.2, Figure 6",
        ours: "mean lift of the periodic steady state (spectral route) at the Figure 6 gap, at this speed and at the speed of the Figure 10 run",
    },
    Reference {
        key: Key::LiftToDrag,
        quantity: "lift/drag",
        value: 30.0,
        unit: "",
        speed_m_s: 80.0,
        stated: "about 30",
        detail: "",
        source: "Section 4.2 (maximum lift-to-drag ratio of about 30), Figure 6; the report names no speed: 80 m/s is the top of our Figure 6 range",
        ours: "the largest lift/drag of the Figure 6 force curve, and lift/drag at this speed",
    },
    Reference {
        key: Key::EquilibriumGap,
        quantity: "gap the 10 m/s run settles at",
        value: 0.15,
        unit: "m",
        speed_m_s: 10.0,
        stated: "approaches 0.15 m",
        detail: "",
        source: "Section 4.2, Figure 7",
        ours: "z_eq of the damped-sinusoid fit of the 10 m/s run; the equilibrium gap (mean lift = weight)",
    },
    Reference {
        key: Key::HeaveFrequency,
        quantity: "heave frequency at 10 m/s",
        value: 1.72,
        unit: "Hz",
        speed_m_s: 10.0,
        stated: "1.72 Hz",
        detail: "(10 periods in 5.8 s)",
        source: "Section 4.2, Figure 7",
        ours: "frequency of the fit of the 10 m/s run; the heave mode's Floquet frequency",
    },
    Reference {
        key: Key::MaxVerticalSpeed,
        quantity: "largest vertical speed of the 10 m/s run",
        value: 0.1,
        unit: "m/s",
        speed_m_s: 10.0,
        stated: "< 0.1 m/s",
        detail: "",
        source: "Section 4.2, Figure 7",
        ours: "largest magnitude of dz/dt over the 10 m/s run",
    },
    Reference {
        key: Key::Zeta10,
        quantity: "damping factor at 10 m/s, two SCMs",
        value: 0.043,
        unit: "",
        speed_m_s: 10.0,
        stated: "0.043",
        detail: "",
        source: "Section 4.2, Figures 7 and 11",
        ours: "fit of the 10 m/s run; Floquet (Figure 11 curve) and Hill (pole-pitch study) at the equilibrium gap",
    },
    Reference {
        key: Key::Zeta25,
        quantity: "damping factor at 25 m/s, two SCMs",
        value: -0.0015,
        unit: "",
        speed_m_s: 25.0,
        stated: "-0.0015",
        detail: "(slowly growing)",
        source: "Section 4.2, Figures 10 and 11",
        ours: "fit of the 25 m/s run from 0.20 m; Floquet and Hill at the equilibrium gap",
    },
    Reference {
        key: Key::OneScmRun,
        quantity: "one SCM at 25 m/s",
        value: NONE,
        unit: "",
        speed_m_s: 25.0,
        stated: "decays",
        detail: "",
        source: "Section 4.2, Figure 12",
        ours: "ζ of the fit of the one-SCM run",
    },
    Reference {
        key: Key::Zeta10Coil04,
        quantity: "damping factor at 10 m/s, 0.4 m coils",
        value: 0.036,
        unit: "",
        speed_m_s: 10.0,
        stated: "0.036",
        detail: "",
        source: "Section 4.2, Figures 13-15",
        ours: "fit of the 0.4 m coil run; Floquet at the equilibrium gap",
    },
    Reference {
        key: Key::CriticalSpeed,
        quantity: "critical speed (ζ = 0), two SCMs",
        value: 18.0,
        unit: "m/s",
        speed_m_s: NONE,
        stated: "about 18 m/s",
        detail: "",
        source: "Section 4.2, Figure 11",
        ours: "root of ζ (Brent on Floquet points); read from the stability map; root-found per pole pitch",
    },
    Reference {
        key: Key::MostNegativeSpeed,
        quantity: "speed of the most negative damping",
        value: 25.0,
        unit: "m/s",
        speed_m_s: NONE,
        stated: "about 25 m/s",
        detail: "",
        source: "Section 4.2, Figure 11",
        ours: "speed of the least ζ on the Floquet curve",
    },
    Reference {
        key: Key::HighSpeedZeta,
        quantity: "damping at high speed",
        value: NONE,
        unit: "",
        speed_m_s: NONE,
        stated: "approaches zero",
        detail: "",
        source: "Section 4.2, Figure 11",
        ours: "Floquet ζ at the top speed of the Figure 11 curve",
    },
    Reference {
        key: Key::OneScmCurve,
        quantity: "damping with one SCM",
        value: NONE,
        unit: "",
        speed_m_s: NONE,
        stated: "never negative",
        detail: "",
        source: "Section 4.2, Figure 11",
        ours: "least Floquet ζ of the one-SCM curve",
    },
    Reference {
        key: Key::RippleCoil04,
        quantity: "force ripple with 0.4 m coils",
        value: NONE,
        unit: "",
        speed_m_s: 10.0,
        stated: "reduced substantially",
        detail: "",
        source: "Section 4.2, Figures 8 and 13",
        ours: "peak-to-peak lift ripple of the steady state at the equilibrium gap; the optimisation's ripple",
    },
    Reference {
        key: Key::LowestSpeed,
        quantity: "lowest speed of the report's damping curves",
        value: 5.0,
        unit: "m/s",
        speed_m_s: NONE,
        stated: "starts at 5 m/s",
        detail: "",
        source: "Figure 11",
        ours: "the low-speed map goes below it",
    },
];

/// The report's value `key`.
pub(super) fn reference(key: Key) -> &'static Reference {
    REFERENCES
        .iter()
        .find(|r| r.key == key)
        .expect("every key has its row in REFERENCES")
}

impl Reference {
    /// The report's words and their detail (`stated detail`).
    pub(super) fn stated_in_full(&self) -> String {
        if self.detail.is_empty() {
            self.stated.to_string()
        } else {
            format!("{} {}", self.stated, self.detail)
        }
    }
}

/// The table as the page lists it.
pub(super) fn page_values() -> Vec<ReportValue> {
    REFERENCES
        .iter()
        .map(|r| ReportValue {
            quantity: r.quantity.into(),
            report: r.stated_in_full(),
            source: r.source.into(),
            ours: r.ours.into(),
        })
        .collect()
}

/// `ours` against `theirs` in per cent (`+0.2 %`).
pub(super) fn rel(ours: f64, theirs: f64) -> String {
    format!("{:+.1} %", 100.0 * (ours / theirs - 1.0))
}

/// `ours - theirs` to 4 decimals (`-0.0137`).
pub(super) fn diff(ours: f64, theirs: f64) -> String {
    format!("{:+.4}", ours - theirs)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_key_has_one_row_and_the_words_hold_the_value() {
        for r in REFERENCES {
            assert_eq!(
                REFERENCES.iter().filter(|o| o.key == r.key).count(),
                1,
                "{:?}",
                r.key
            );
            if r.value.is_finite() {
                assert!(
                    r.stated.contains(&format!("{}", r.value)),
                    "{:?}: `{}` does not state {}",
                    r.key,
                    r.stated,
                    r.value
                );
            }
            assert!(!r.source.is_empty() && !r.ours.is_empty() && !r.quantity.is_empty());
            // The page prints them in Markdown tables.
            for text in [r.quantity, r.stated, r.detail, r.source, r.ours] {
                assert!(!text.contains('|'), "{:?}: `{text}`", r.key);
            }
        }
        assert!(reference(Key::Lift)
            .detail
            .contains(&format!("{}", reference(Key::Lift).speed_m_s)));
    }
}
