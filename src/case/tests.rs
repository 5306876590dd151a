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
