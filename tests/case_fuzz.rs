//! Hostile case files: random mutations of the embedded case text and random values of every
//! numeric field never panic; they parse and validate, or give a `CaseError` with a message.
//! proptest records failing seeds in `tests/case_fuzz.proptest-regressions`.

use maglev_damping::case::fields::{Kind, FIELDS};
use maglev_damping::case::{Case, DEFAULT_CASE_TOML};
use proptest::prelude::*;

/// Every numeric field of the field table (array fields by their first entry), read from the
/// table so that a new field is fuzzed too.
fn numeric_fields() -> Vec<String> {
    FIELDS
        .iter()
        .filter(|f| f.path != "version")
        .filter_map(|f| match f.kind {
            Kind::Float | Kind::Integer => Some(f.path.to_string()),
            Kind::Floats { .. } => Some(format!("{}[0]", f.path)),
            _ => None,
        })
        .collect()
}

/// The good case with every field written (so every array entry exists).
const ALL_FIELDS_TOML: &str = include_str!("cases/good/all-fields.toml");

proptest! {
    #![proptest_config(ProptestConfig { cases: 2000, ..ProptestConfig::default() })]

    #[test]
    fn mutated_case_text_never_panics(pos in 0usize..2000, len in 0usize..8, junk in "[ -~\n]{0,8}") {
        let text = DEFAULT_CASE_TOML;
        let start = pos.min(text.len());
        let end = (start + len).min(text.len());
        if text.is_char_boundary(start) && text.is_char_boundary(end) {
            let mutated = format!("{}{}{}", &text[..start], junk, &text[end..]);
            if let Err(e) = Case::from_toml_str(&mutated, "fuzz") {
                prop_assert!(!e.to_string().is_empty());
            }
        }
    }

    #[test]
    fn any_value_of_any_numeric_field_is_accepted_or_named(field in 0usize..64, value in prop_oneof![
        any::<f64>(), -10.0f64..10.0, Just(f64::NAN), Just(f64::INFINITY), Just(0.0), Just(1e300),
        Just(5e-324), Just(-1e-310), Just(1e-320)
    ]) {
        let fields = numeric_fields();
        let mut case = Case::from_toml_str(ALL_FIELDS_TOML, "all-fields").unwrap();
        let path = &fields[field % fields.len()];
        if path.contains("_gain_") {
            // The speed loop given by its gains: they exclude its bandwidth.
            case.propulsion.bandwidth_hz = None;
            case.propulsion.damping_ratio = None;
            case.propulsion.proportional_gain_n_s_m = Some(1.0e4);
            case.propulsion.integral_gain_n_m = Some(5.0e4);
        }
        match case.with_field(path, value) {
            Ok(c) => {
                prop_assert!(c.validate().is_ok());
                // Plausibility limits: an accepted number is finite and not subnormal.
                prop_assert!(value.is_finite() && !value.is_subnormal(), "{value:e} accepted");
            }
            Err(e) => {
                let msg = e.to_string();
                // The message names the offending field: this one, or one whose allowed range
                // depends on it (e.g. the coil spacing must exceed the conductor side).
                prop_assert!(msg.contains("field `") && msg.contains("must be"), "{msg}");
            }
        }
    }
}
