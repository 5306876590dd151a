use super::*;

#[test]
fn embedded_cases_are_valid() {
    for (text, name) in [
        (DEFAULT_CASE_TOML, "argonne-two-scm"),
        (ONE_SCM_CASE_TOML, "argonne-one-scm"),
        (COIL_04_CASE_TOML, "argonne-two-scm-coil-0.4m"),
    ] {
        let case = Case::from_toml_str(text, name).unwrap();
        assert_eq!(case.name, name);
    }
    let two = Case::default_case();
    assert_eq!(two.magnets.count, 2);
    assert_eq!(two.vehicle.mass_kg, 6000.0);
    assert!((two.coil_pitch_m() - 0.6).abs() < 1e-15);
    let coil04 = Case::from_toml_str(COIL_04_CASE_TOML, "c").unwrap();
    assert!((coil04.coil_pitch_m() - 0.5).abs() < 1e-15);
}

#[test]
fn with_field_sets_a_dotted_path_and_revalidates() {
    let case = Case::default_case();
    let moved = case.with_field("magnets.pole_pitch_m", 2.1).unwrap();
    assert_eq!(moved.magnets.pole_pitch_m, 2.1);
    let counted = case.with_field("magnets.count", 3.0).unwrap();
    assert_eq!(counted.magnets.count, 3);
    assert!(matches!(
        case.with_field("magnets.pole_pitch_m", 1.0),
        Err(CaseError::Invalid { .. })
    ));
    assert!(matches!(
        case.with_field("magnets.count", 2.5),
        Err(CaseError::Invalid { .. })
    ));
    assert!(matches!(
        case.with_field("magnets.nothing", 1.0),
        Err(CaseError::UnknownField { .. })
    ));
}

#[test]
fn messages_name_field_value_and_range() {
    let text = DEFAULT_CASE_TOML.replace("mass_kg = 6000.0", "mass_kg = -5.0");
    let msg = Case::from_toml_str(&text, "x.toml")
        .unwrap_err()
        .to_string();
    assert!(msg.contains("x.toml"), "{msg}");
    assert!(msg.contains("`vehicle.mass_kg` = -5"), "{msg}");
    assert!(msg.contains("(0, 1000000000]"), "{msg}");
}

/// Every float field written in the embedded case, set to NaN, is reported at its own line.
#[test]
fn invalid_values_point_at_their_line() {
    let mut table = String::new();
    let mut checked = 0;
    for (k, line) in DEFAULT_CASE_TOML.lines().enumerate() {
        if let Some(h) = line.strip_prefix('[') {
            table = h.trim_end_matches(']').to_string();
            continue;
        }
        let Some((key, value)) = line.split_once(" = ") else {
            continue;
        };
        let value = value.split('#').next().unwrap().trim();
        if table.is_empty()
            || value.parse::<f64>().is_err()
            || !value.contains('.') && !value.contains('e')
        {
            continue; // floats only: an integer field given NaN is a parse error
        }
        let mut lines: Vec<&str> = DEFAULT_CASE_TOML.lines().collect();
        let bad = format!("{key} = nan");
        lines[k] = &bad;
        let field = format!("{table}.{}", key.trim());
        match Case::from_toml_str(&lines.join("\n"), "c.toml") {
            Err(CaseError::Invalid {
                origin, field: f, ..
            }) if f == field => {
                assert_eq!(origin, format!("c.toml, line {}", k + 1), "{field}");
                checked += 1;
            }
            other => panic!("{field} = nan: expected an error naming it, got {other:?}"),
        }
    }
    // Table 1 writes 9 float fields (guideway 4, magnets 4, vehicle 1).
    assert!(checked >= 9, "{checked} fields checked");
}

/// A field left at its default but invalid (here through another field) points at its table's
/// header; one whose table is absent has no line.
#[test]
fn defaulted_fields_point_at_their_table_or_nowhere() {
    let text = DEFAULT_CASE_TOML.replace("conductor_area_m2 = 80e-4", "conductor_area_m2 = 0.04");
    // The 0.2 m conductor needs the magnets 0.1 m above the coils: the default gap_min_m = 0.05
    // fails; the case has no [operating] table.
    let text = text.replace("coil_spacing_m = 0.1 ", "coil_spacing_m = 0.25");
    match Case::from_toml_str(&text, "c.toml") {
        Err(CaseError::Invalid { origin, field, .. }) => {
            assert_eq!(field, "operating.gap_min_m");
            assert_eq!(origin, "c.toml");
        }
        other => panic!("{other:?}"),
    }
    let with_table = format!("{text}\n[operating]\ngap_max_m = 0.4\n");
    let header = with_table.lines().position(|l| l == "[operating]").unwrap() + 1;
    match Case::from_toml_str(&with_table, "c.toml") {
        Err(CaseError::Invalid { origin, field, .. }) => {
            assert_eq!(field, "operating.gap_min_m");
            assert_eq!(origin, format!("c.toml, line {header}"));
        }
        other => panic!("{other:?}"),
    }
}

/// Array entries are fields too: `vehicle.center_of_mass_m[2]` moves the centre of mass up,
/// `magnets.rows_y_m[0]` a magnet row; indices past the end, malformed brackets and indices on a
/// scalar are unknown fields (the message names the path); `field_value` reads the same paths.
#[test]
fn array_entries_are_fields_by_index() {
    use crate::sweep::field_value;
    let case = Case::default_case();
    let up = case.with_field("vehicle.center_of_mass_m[2]", 0.4).unwrap();
    assert_eq!(up.vehicle.center_of_mass_m, [0.0, 0.0, 0.4]);
    assert_eq!(field_value(&up, "vehicle.center_of_mass_m[2]"), Some(0.4));
    assert_eq!(field_value(&up, "vehicle.center_of_mass_m[0]"), Some(0.0));
    let moved = case.with_field("magnets.rows_y_m[0]", 0.25).unwrap();
    assert_eq!(moved.magnets.rows_y_m, vec![0.25]);
    for bad in [
        "vehicle.center_of_mass_m[3]",
        "vehicle.center_of_mass_m[x]",
        "vehicle.center_of_mass_m[1",
        "vehicle.center_of_mass_m[1]x",
        "vehicle.mass_kg[0]",
        "vehicle.[0]",
    ] {
        match case.with_field(bad, 1.0) {
            Err(CaseError::UnknownField { field }) => assert_eq!(field, bad),
            other => panic!("{bad}: {other:?}"),
        }
        assert_eq!(field_value(&case, bad), None, "{bad}");
    }
}
