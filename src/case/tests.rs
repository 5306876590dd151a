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
    assert!(msg.contains("must be a finite number in [1, 1e9]"), "{msg}");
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

/// `name` is a file-name component from a safe alphabet: the issue-21 reproducers are refused
/// with the field named, ordinary names pass.
#[test]
fn names_are_safe_file_names() {
    use super::fields::{is_safe_name, NAME_MAX_LEN};
    for good in [
        "argonne-two-scm",
        "argonne-two-scm-coil-0.4m",
        "a",
        "Case_2",
        "9.x",
    ] {
        assert!(is_safe_name(good), "{good}");
    }
    let long = "a".repeat(NAME_MAX_LEN + 1);
    for bad in [
        "../../../../x",
        "/abs/path",
        ".",
        "..",
        ".hidden",
        "-flag",
        "a/b",
        "a\\b",
        "",
        "  ",
        "a b",
        "é",
        long.as_str(),
    ] {
        assert!(!is_safe_name(bad), "{bad}");
        let text = DEFAULT_CASE_TOML.replace(
            "name = \"argonne-two-scm\"",
            &format!("name = {}", toml::Value::String(bad.into())),
        );
        match Case::from_toml_str(&text, "c.toml") {
            Err(CaseError::Invalid { field, allowed, .. }) => {
                assert_eq!(field, "name", "{bad}");
                assert!(allowed.contains("A-Z a-z 0-9 - _ ."), "{allowed}");
            }
            other => panic!("{bad:?}: {other:?}"),
        }
    }
}

/// Every number field's own range is what validation enforces: just outside either bound
/// (and NaN, infinity, the smallest subnormal) is refused naming the field and the range from
/// the table; the bounds themselves pass the field's own check.
#[test]
fn every_numeric_range_of_the_table_is_enforced() {
    use super::fields::{Kind, Val, FIELDS};
    let all = Case::from_toml_str(
        include_str!("../../tests/cases/good/all-fields.toml"),
        "all-fields",
    )
    .unwrap();
    // The speed loop given by its gains instead of its bandwidth (the two ways exclude each
    // other, so one case cannot hold every field).
    let mut by_gains = all.clone();
    by_gains.propulsion.bandwidth_hz = None;
    by_gains.propulsion.damping_ratio = None;
    by_gains.propulsion.proportional_gain_n_s_m = Some(1.0e4);
    by_gains.propulsion.integral_gain_n_m = Some(5.0e4);
    by_gains.validate().unwrap();
    let mut checked = 0;
    for f in FIELDS {
        let Some(r) = f.range else { continue };
        let all = if f.path.contains("_gain_") {
            &by_gains
        } else {
            &all
        };
        let (path, step) = match f.kind {
            Kind::Floats { .. } => (format!("{}[0]", f.path), 1e-9),
            Kind::Integer => (f.path.to_string(), 1.0),
            _ => (f.path.to_string(), 1e-9),
        };
        if f.path == "version" {
            continue; // not a numeric field of `with_field` (and fixed at 1)
        }
        let outside = [
            r.lo - step * r.lo.abs().max(1.0),
            r.hi + step * r.hi.abs().max(1.0),
            f64::NAN,
            f64::INFINITY,
            5e-324,
        ];
        for x in outside {
            if matches!(f.kind, Kind::Integer) && !(x.is_finite() && x >= 0.0 && x.fract() == 0.0) {
                continue; // not an integer: refused before the range (with_field's own message)
            }
            if r.contains(x) && !x.is_subnormal() {
                continue; // 5e-324 in a range that starts below it
            }
            match all.with_field(&path, x) {
                Err(CaseError::Invalid { field, allowed, .. }) => {
                    assert_eq!(field, path, "{path} = {x}");
                    assert!(allowed.contains(&r.text()), "{path} = {x}: {allowed}");
                }
                other => panic!("{path} = {x}: expected refused, got {other:?}"),
            }
            checked += 1;
        }
        for x in [r.lo, r.hi] {
            let v = match f.kind {
                Kind::Integer => Val::Int(x as u64),
                Kind::Floats { .. } => Val::Float(x), // one entry, checked as a number
                _ => Val::Float(x),
            };
            let single = super::fields::Field {
                kind: if matches!(f.kind, Kind::Integer) {
                    Kind::Integer
                } else {
                    Kind::Float
                },
                ..*f
            };
            assert!(single.check_value(v).is_ok(), "{} = {x}", f.path);
        }
    }
    assert!(checked >= 80, "{checked} values checked");
}
