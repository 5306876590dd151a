//! The case-file reference and schema are generated from the one field table
//! (`maglev_damping::case::fields`) and cannot go stale:
//! - `cases/REFERENCE.md` and `cases/schema.json` equal what the table generates
//!   (`MAGLEV_REGENERATE=1 cargo test --release --test case_reference` rewrites them);
//! - the table, the schema and the reader accept the same fields, and the table's defaults are
//!   the reader's;
//! - every shipped case names the schema on its first line and passes it, as does every good
//!   test case; every bad test case whose error is a type or range error fails it (the schema
//!   leaves only the rules between fields to the program).

use maglev_damping::case::fields::{
    is_safe_name, json_schema, json_schema_text, reference_markdown, Default, FIELDS, SECTIONS,
};
use maglev_damping::case::{Case, CaseError};
use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

fn repo(rel: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(rel)
}

/// Compare a committed generated file with its generator's text; rewrite it instead when
/// `MAGLEV_REGENERATE` is set.
fn assert_current(rel: &str, generated: &str) {
    let path = repo(rel);
    if std::env::var_os("MAGLEV_REGENERATE").is_some() {
        std::fs::write(&path, generated).unwrap();
        return;
    }
    let committed = std::fs::read_to_string(&path).unwrap_or_default();
    assert!(
        committed == generated,
        "{rel} differs from what src/case/fields.rs generates; regenerate with \
         MAGLEV_REGENERATE=1 cargo test --release --test case_reference"
    );
}

#[test]
fn reference_md_is_generated_from_the_field_table() {
    assert_current("cases/REFERENCE.md", &reference_markdown());
}

#[test]
fn schema_json_is_generated_from_the_field_table() {
    assert_current("cases/schema.json", &json_schema_text());
}

/// Leaf paths of a TOML document: `guideway.coil_length_m`; arrays are leaves.
fn toml_paths(v: &toml::Value, prefix: &str, out: &mut BTreeSet<String>) {
    match v {
        toml::Value::Table(t) => {
            for (k, v) in t {
                let p = if prefix.is_empty() {
                    k.clone()
                } else {
                    format!("{prefix}.{k}")
                };
                toml_paths(v, &p, out);
            }
        }
        _ => {
            out.insert(prefix.to_string());
        }
    }
}

/// Leaf paths of the schema: properties of objects, recursively.
fn schema_paths(s: &serde_json::Value, prefix: &str, out: &mut BTreeSet<String>) {
    match s.get("properties").and_then(|p| p.as_object()) {
        Some(props) if s["type"] == "object" => {
            for (k, v) in props {
                let p = if prefix.is_empty() {
                    k.clone()
                } else {
                    format!("{prefix}.{k}")
                };
                schema_paths(v, &p, out);
            }
        }
        _ => {
            out.insert(prefix.to_string());
        }
    }
}

fn all_fields_text() -> String {
    std::fs::read_to_string(repo("tests/cases/good/all-fields.toml")).unwrap()
}

/// The reader's accepted paths are those of a case with every field written (the structs deny
/// unknown keys, so they accept exactly what they serialize); the table lists each once, and
/// the schema has the same leaves. Each path is also really read: a misspelt copy is refused.
#[test]
fn table_schema_and_reader_accept_the_same_fields() {
    let all = Case::from_toml_str(&all_fields_text(), "all-fields").unwrap();
    let mut reader = BTreeSet::new();
    toml_paths(&toml::Value::try_from(&all).unwrap(), "", &mut reader);
    // The speed loop's gains exclude its bandwidth: their paths from a second case.
    let mut by_gains = all.clone();
    by_gains.propulsion.bandwidth_hz = None;
    by_gains.propulsion.damping_ratio = None;
    by_gains.propulsion.proportional_gain_n_s_m = Some(1.0e4);
    by_gains.propulsion.integral_gain_n_m = Some(5.0e4);
    by_gains.validate().unwrap();
    toml_paths(&toml::Value::try_from(&by_gains).unwrap(), "", &mut reader);
    let table: BTreeSet<String> = FIELDS.iter().map(|f| f.path.to_string()).collect();
    assert_eq!(table.len(), FIELDS.len(), "a path listed twice");
    let mut schema = BTreeSet::new();
    schema_paths(&json_schema(), "", &mut schema);
    assert_eq!(
        reader, table,
        "reader (left) and field table (right) differ"
    );
    assert_eq!(
        schema, table,
        "schema (left) and field table (right) differ"
    );
    // Every table of the reader is a section, and back.
    let sections: BTreeSet<&str> = SECTIONS
        .iter()
        .map(|s| s.name)
        .filter(|n| !n.is_empty())
        .collect();
    let reader_sections: BTreeSet<&str> = reader
        .iter()
        .filter_map(|p| p.split_once('.').map(|(s, _)| s))
        .collect();
    assert_eq!(sections, reader_sections);
    // The reference names every field in its section's table.
    let md = reference_markdown();
    for f in FIELDS {
        let key = f.path.rsplit('.').next().unwrap();
        assert!(
            md.contains(&format!("| `{key}` |")),
            "{} not in REFERENCE.md",
            f.path
        );
    }
    // A misspelt copy of each key (appended to its table) is an unknown field for the reader.
    let text = all_fields_text();
    for f in FIELDS {
        let (section, key) = f.path.rsplit_once('.').unwrap_or(("", f.path));
        let bad = if section.is_empty() {
            text.replacen("version = 1", &format!("version = 1\n{key}x = 1"), 1)
        } else {
            text.replacen(
                &format!("[{section}]"),
                &format!("[{section}]\n{key}x = 1"),
                1,
            )
        };
        let err = Case::from_toml_str(&bad, "typo").unwrap_err().to_string();
        assert!(err.contains(&format!("unknown field `{key}x`")), "{err}");
    }
}

/// A case with only the required fields reads every other field as the table's default.
#[test]
fn defaults_of_the_table_are_the_readers() {
    let mut doc: toml::Table = toml::from_str(&all_fields_text()).unwrap();
    for s in SECTIONS.iter().filter(|s| !s.required) {
        doc.remove(s.name);
    }
    for f in FIELDS.iter().filter(|f| f.default != Default::Required) {
        match f.path.split_once('.') {
            Some((s, k)) => {
                if let Some(t) = doc.get_mut(s).and_then(|t| t.as_table_mut()) {
                    t.remove(k);
                }
            }
            None => {
                doc.remove(f.path);
            }
        }
    }
    let minimal = Case::from_toml_str(&toml::to_string(&doc).unwrap(), "minimal").unwrap();
    let read = toml::Value::try_from(&minimal).unwrap();
    // A section that is absent as a whole when not written (`[suspension]`) is read again with
    // only its required fields, which then give every other field its default.
    let full: toml::Table = toml::from_str(&all_fields_text()).unwrap();
    let mut with_required = doc.clone();
    for s in SECTIONS
        .iter()
        .filter(|s| !s.name.is_empty() && read.get(s.name).is_none())
    {
        let mut t = toml::Table::new();
        for f in FIELDS.iter().filter(|f| f.default == Default::Required) {
            if let Some((sec, k)) = f.path.split_once('.').filter(|(sec, _)| *sec == s.name) {
                t.insert(k.to_string(), full[sec][k].clone());
            }
        }
        with_required.insert(s.name.to_string(), toml::Value::Table(t));
    }
    let text = toml::to_string(&with_required).unwrap();
    let read_required =
        toml::Value::try_from(Case::from_toml_str(&text, "minimal with sections").unwrap())
            .unwrap();
    for f in FIELDS {
        let section = f.path.split_once('.').map(|(s, _)| s).unwrap_or("");
        let read = match read.get(section) {
            None if !section.is_empty() => &read_required,
            _ => &read,
        };
        let value = maglev_damping::case::field_slot(read, f.path);
        match f.default {
            Default::Required => assert!(value.is_some(), "{}", f.path),
            Default::Absent(_) => assert!(value.is_none(), "{}: {value:?}", f.path),
            Default::Value(text) => {
                let want: toml::Table = toml::from_str(&format!("v = {text}")).unwrap();
                assert_eq!(value, Some(&want["v"]), "default of {}", f.path);
            }
        }
    }
}

fn shipped_cases() -> Vec<PathBuf> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(repo("cases"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    files.sort();
    assert!(files.len() >= 4, "{files:?}");
    files
}

fn corpus(rel: &str) -> Vec<PathBuf> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(repo(rel))
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    files.sort();
    files
}

#[test]
fn every_shipped_case_names_the_schema_on_its_first_line() {
    for file in shipped_cases() {
        let text = std::fs::read_to_string(&file).unwrap();
        assert_eq!(
            text.lines().next(),
            Some("#:schema ./schema.json"),
            "{}",
            file.display()
        );
    }
}

/// The case text as the JSON instance an editor checks (TOML → JSON; NaN and infinities,
/// which JSON cannot hold, become `null`, which every number field refuses).
fn instance(text: &str) -> Option<serde_json::Value> {
    let doc: toml::Table = toml::from_str(text).ok()?;
    Some(serde_json::to_value(doc).unwrap())
}

fn validator() -> jsonschema::Validator {
    jsonschema::draft7::new(&json_schema()).expect("the schema is a valid draft-07 schema")
}

#[test]
fn shipped_and_good_cases_pass_the_schema() {
    let v = validator();
    let mut files = shipped_cases();
    files.extend(corpus("tests/cases/good"));
    for file in files {
        let text = std::fs::read_to_string(&file).unwrap();
        let errors: Vec<String> = v
            .iter_errors(&instance(&text).unwrap())
            .map(|e| e.to_string())
            .collect();
        assert!(errors.is_empty(), "{}: {errors:?}", file.display());
    }
}

/// Every bad case that is TOML is refused by the schema, unless the program's error is one of
/// the rules between fields (which the schema does not express): then the message quotes that
/// field's rule from the table.
#[test]
fn bad_cases_with_type_or_range_errors_fail_the_schema() {
    let v = validator();
    let (mut rejected, mut rules) = (0, 0);
    for file in corpus("tests/cases/bad") {
        let text = std::fs::read_to_string(&file).unwrap();
        let err = Case::from_toml_str(&text, "bad").expect_err("a bad case");
        let Some(json) = instance(&text) else {
            continue; // not TOML: no instance for an editor to check
        };
        if !v.is_valid(&json) {
            rejected += 1;
            continue;
        }
        match &err {
            CaseError::Invalid { field, allowed, .. } => {
                let f = maglev_damping::case::fields::field(field).unwrap();
                let rule = f.rule.unwrap_or_else(|| {
                    panic!("{}: schema accepts a range error: {err}", file.display())
                });
                assert!(allowed.contains(rule), "{}: {err}", file.display());
                rules += 1;
            }
            _ => panic!("{}: schema accepts a type error: {err}", file.display()),
        }
    }
    assert!(
        rejected >= 25 && rules >= 5,
        "{rejected} rejected, {rules} rules"
    );
}

/// The schema's name pattern is the program's alphabet.
#[test]
fn schema_name_pattern_is_the_programs_alphabet() {
    let v = validator();
    let text = all_fields_text();
    for name in [
        "argonne-two-scm-coil-0.4m",
        "x",
        "Z_9",
        "../../../../x",
        "/abs/path",
        ".",
        "-a",
        "a b",
        "é",
        "",
        &"a".repeat(64),
        &"a".repeat(65),
    ] {
        let t = text.replacen(
            "name = \"all-fields\"",
            &format!("name = {}", toml::Value::String(name.into())),
            1,
        );
        assert_eq!(
            v.is_valid(&instance(&t).unwrap()),
            is_safe_name(name),
            "{name:?}"
        );
    }
}

fn check(args: &[&str]) -> std::process::Output {
    std::process::Command::new(env!("CARGO_BIN_EXE_maglev-damping"))
        .arg("check")
        .args(args)
        .output()
        .unwrap()
}

/// `check` validates and prints the derived quantities: on the report case the coil time
/// constant (87.9 ms), two opposite 200 kA-turn magnets 1.8 m apart, the weight 6000 kg g; a
/// bad case exits 2 with nothing on stdout.
#[test]
fn check_prints_the_derived_quantities_and_refuses_bad_cases() {
    let out = check(&["argonne-two-scm", "--json"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert!((v["coil_pitch_m"].as_f64().unwrap() - 0.6).abs() < 1e-12);
    assert!((v["time_constant_s"].as_f64().unwrap() - 0.0879).abs() < 1e-4);
    let r = v["resistance_ohm"].as_f64().unwrap();
    assert!((r - 2.0 / (3.0e7 * 80e-4)).abs() < 1e-18, "{r}");
    assert_eq!(v["total_mmf_a"].as_f64(), Some(4e5));
    assert_eq!(v["weight_n"].as_f64(), Some(6000.0 * 9.81));
    let xs: Vec<f64> = v["magnets"]
        .as_array()
        .unwrap()
        .iter()
        .map(|m| m["x_m"].as_f64().unwrap() * m["mmf_a"].as_f64().unwrap().signum())
        .collect();
    assert_eq!(xs, vec![-0.9, -0.9]);
    assert_eq!(v["gap_min_m"].as_f64(), Some(0.05));
    for bad in ["name-parent-dirs", "conductivity-subnormal"] {
        let out = check(&[repo(&format!("tests/cases/bad/{bad}.toml"))
            .to_str()
            .unwrap()]);
        assert_eq!(out.status.code(), Some(2), "{bad}");
        assert!(out.stdout.is_empty(), "{bad}");
    }
}

/// The README shows `check` on every shipped case with its current output.
#[test]
fn readme_shows_check_on_every_shipped_case() {
    let readme = std::fs::read_to_string(repo("README.md")).unwrap();
    assert!(
        readme.contains("(cases/REFERENCE.md)"),
        "README links the reference"
    );
    for file in shipped_cases() {
        let rel = format!("cases/{}", file.file_name().unwrap().to_str().unwrap());
        let out = check(&[file.to_str().unwrap()]);
        assert!(out.status.success(), "{rel}");
        let block = format!(
            "$ maglev-damping check {rel}\n{}",
            String::from_utf8(out.stdout).unwrap()
        );
        assert!(
            readme.contains(&block),
            "README.md lacks the current output of `check {rel}`:\n{block}"
        );
    }
}
