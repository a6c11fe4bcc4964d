//! The JSON outputs against their documented schemas (`schemas/*.schema.json`): `icgen
//! sets --json`, `icgen law --json` and `icgen verify --json` of the shipped examples
//! (all but the four whose sets take seconds), by a validator of the JSON Schema keywords
//! the schemas use; mutated documents must fail, so the validator is shown to reject.

use std::path::{Path, PathBuf};
use std::process::Command;

use serde_json::Value;

/// The examples whose sets or laws take seconds (their JSON has the same shapes as the
/// ones tested: two-level, vertex and saturated outer controllers, MPC, ellipsoids).
const SLOW: &[&str] = &["truck", "truck_ellipsoids", "sect7_2", "sect7_2_mpc"];

fn schema(name: &str) -> Value {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("../schemas/{name}.schema.json"));
    serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap()
}

fn examples() -> Vec<PathBuf> {
    icgen::testing::examples()
        .into_iter()
        .filter(|p| !SLOW.contains(&p.file_stem().unwrap().to_str().unwrap()))
        .collect()
}

fn json_of(args: &[&str], toml: &Path) -> Value {
    let out = Command::new(env!("CARGO_BIN_EXE_icgen"))
        .args(args)
        .arg(toml)
        .args(["--json", "-"])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "icgen {args:?} {}: {}",
        toml.display(),
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap()
}

/// The schema that `#/$defs/<name>` names.
fn resolve<'a>(root: &'a Value, reference: &str) -> &'a Value {
    let name = reference
        .strip_prefix("#/$defs/")
        .unwrap_or_else(|| panic!("only local $defs references are used, found {reference}"));
    &root["$defs"][name]
}

fn type_matches(t: &str, v: &Value) -> bool {
    match t {
        "object" => v.is_object(),
        "array" => v.is_array(),
        "string" => v.is_string(),
        "boolean" => v.is_boolean(),
        "null" => v.is_null(),
        "number" => v.is_number(),
        "integer" => v.is_u64() || v.is_i64(),
        other => panic!("unknown type {other}"),
    }
}

/// The errors of `v` against `s` (`root` holds the `$defs`), each with its JSON path.
fn validate(root: &Value, s: &Value, v: &Value, at: &str, errors: &mut Vec<String>) {
    if let Some(r) = s.get("$ref").and_then(Value::as_str) {
        validate(root, resolve(root, r), v, at, errors);
    }
    if let Some(t) = s.get("type") {
        let ok = match t {
            Value::String(t) => type_matches(t, v),
            Value::Array(ts) => ts.iter().any(|t| type_matches(t.as_str().unwrap(), v)),
            _ => panic!("bad type keyword at {at}"),
        };
        if !ok {
            errors.push(format!("{at}: {v} is not of type {t}"));
            return;
        }
    }
    if let Some(c) = s.get("const") {
        if c != v {
            errors.push(format!("{at}: {v} is not {c}"));
        }
    }
    if let Some(e) = s.get("enum").and_then(Value::as_array) {
        if !e.contains(v) {
            errors.push(format!("{at}: {v} is not one of {e:?}"));
        }
    }
    if let (Some(m), Some(x)) = (s.get("minimum").and_then(Value::as_f64), v.as_f64()) {
        if x < m {
            errors.push(format!("{at}: {x} is below {m}"));
        }
    }
    for (key, all) in [("anyOf", false), ("oneOf", true)] {
        if let Some(options) = s.get(key).and_then(Value::as_array) {
            let passing = options
                .iter()
                .filter(|o| {
                    let mut e = Vec::new();
                    validate(root, o, v, at, &mut e);
                    e.is_empty()
                })
                .count();
            if passing == 0 || (all && passing > 1) {
                errors.push(format!("{at}: {passing} of the {key} alternatives match"));
            }
        }
    }
    if let Some(obj) = v.as_object() {
        let props = s.get("properties").and_then(Value::as_object);
        for r in s
            .get("required")
            .and_then(Value::as_array)
            .into_iter()
            .flatten()
        {
            let r = r.as_str().unwrap();
            if !obj.contains_key(r) {
                errors.push(format!("{at}: the required key {r} is missing"));
            }
        }
        for (k, x) in obj {
            match props.and_then(|p| p.get(k)) {
                Some(ps) => validate(root, ps, x, &format!("{at}.{k}"), errors),
                None => {
                    if s.get("additionalProperties") == Some(&Value::Bool(false)) {
                        errors.push(format!("{at}: the key {k} is not in the schema"));
                    }
                }
            }
        }
        let n = obj.len() as u64;
        if s.get("minProperties")
            .and_then(Value::as_u64)
            .is_some_and(|m| n < m)
            || s.get("maxProperties")
                .and_then(Value::as_u64)
                .is_some_and(|m| n > m)
        {
            errors.push(format!("{at}: {n} keys"));
        }
    }
    if let (Some(items), Some(list)) = (s.get("items"), v.as_array()) {
        for (i, x) in list.iter().enumerate() {
            validate(root, items, x, &format!("{at}[{i}]"), errors);
        }
    }
}

fn assert_valid(schema: &Value, doc: &Value, what: &str) {
    let mut errors = Vec::new();
    validate(schema, schema, doc, "$", &mut errors);
    assert!(errors.is_empty(), "{what}:\n{}", errors.join("\n"));
}

fn rejects(schema: &Value, doc: &Value) -> bool {
    let mut errors = Vec::new();
    validate(schema, schema, doc, "$", &mut errors);
    !errors.is_empty()
}

#[test]
fn sets_law_and_verify_json_follow_their_schemas() {
    let (sets, law, verify) = (schema("sets"), schema("law"), schema("verify"));
    let mut explicit = 0;
    for toml in examples() {
        let name = toml.display().to_string();
        assert_valid(
            &sets,
            &json_of(&["sets"], &toml),
            &format!("sets of {name}"),
        );
        let l = json_of(&["law"], &toml);
        assert_valid(&law, &l, &format!("law of {name}"));
        if l.get("regions").is_some() {
            explicit += 1;
            assert_valid(
                &verify,
                &json_of(&["verify"], &toml),
                &format!("verify of {name}"),
            );
        }
    }
    assert!(explicit >= 10, "only {explicit} explicit laws");
}

#[test]
fn the_validator_rejects_documents_that_break_the_schemas() {
    let (sets, law) = (schema("sets"), schema("law"));
    let toml = icgen::testing::example("ex4_1.toml");
    let good = json_of(&["sets"], &toml);
    assert!(!rejects(&sets, &good));
    let mut unknown = good.clone();
    unknown["sets"]["omega_max"]["extra"] = Value::Bool(true);
    let mut missing = good.clone();
    missing["sets"].as_object_mut().unwrap().remove("omega_max");
    let mut wrong_type = good.clone();
    wrong_type["state_dim"] = Value::String("2".into());
    let mut not_a_matrix = good;
    not_a_matrix["sets"]["c_n"]["A"] = serde_json::json!([1.0, 2.0]);
    for bad in [unknown, missing, wrong_type, not_a_matrix] {
        assert!(rejects(&sets, &bad), "accepted {bad}");
    }
    let good = json_of(&["law"], &toml);
    assert!(!rejects(&law, &good));
    let mut negative_law = good.clone();
    negative_law["regions"][0]["law"] = serde_json::json!(-1);
    let mut both = good;
    both["explicit"] = Value::Bool(false);
    both["name"] = Value::String("ex4_1".into());
    both["kind"] = Value::String("interpolating-lp".into());
    for bad in [negative_law, both] {
        assert!(rejects(&law, &bad), "accepted {bad}");
    }
}
