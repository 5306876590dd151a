//! Hostile case files: random mutations of the embedded case text and random values of every
//! numeric field never panic; they parse and validate, or give a `CaseError` with a message.
//! proptest records failing seeds in `tests/case_fuzz.proptest-regressions`.

use maglev_damping::case::{Case, DEFAULT_CASE_TOML};
use proptest::prelude::*;

const NUMERIC_FIELDS: [&str; 14] = [
    "guideway.coil_length_m",
    "guideway.coil_width_m",
    "guideway.coil_spacing_m",
    "guideway.conductor_area_m2",
    "guideway.conductivity_s_m",
    "magnets.count",
    "magnets.length_m",
    "magnets.width_m",
    "magnets.mmf_a",
    "magnets.pole_pitch_m",
    "vehicle.mass_kg",
    "vehicle.added_damping_n_s_m",
    "operating.gap_min_m",
    "numerics.window_tolerance",
];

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
    fn any_value_of_any_numeric_field_is_accepted_or_named(field in 0usize..NUMERIC_FIELDS.len(), value in prop_oneof![
        any::<f64>(), -10.0f64..10.0, Just(f64::NAN), Just(f64::INFINITY), Just(0.0), Just(1e300)
    ]) {
        let case = Case::default_case();
        match case.with_field(NUMERIC_FIELDS[field], value) {
            Ok(c) => prop_assert!(c.validate().is_ok()),
            Err(e) => {
                let msg = e.to_string();
                // The message names the offending field: this one, or one whose allowed range
                // depends on it (e.g. the coil spacing must exceed the conductor side).
                prop_assert!(msg.contains("field `") && msg.contains("must be"), "{msg}");
            }
        }
    }
}
