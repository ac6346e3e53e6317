//! Every message we write matches the schema stored beside it in the file:
//! Foxglove's `foxglove.SceneUpdate` for `/scene`, ours for `/state`.
//!
//! A small structural validator (types, property names, enum consts,
//! integer ranges) walks message and schema together. For `/scene` it also
//! demands every property the schema lists, so no field Foxglove expects
//! is missing.

mod record_common;

use complexity_curriculum::record::foxglove::SCENE_UPDATE_SCHEMA;
use complexity_curriculum::record::{state_schema, SCENE_TOPIC, STATE_TOPIC};
use record_common::write;
use serde_json::Value;

/// Problems of `value` against `schema`, with JSON paths.
fn validate(value: &Value, schema: &Value, path: &str, all_keys: bool, errors: &mut Vec<String>) {
    if let Some(options) = schema.get("oneOf").and_then(Value::as_array) {
        let ok = options.iter().any(|o| o.get("const") == Some(value));
        if !ok {
            errors.push(format!("{path}: {value} is none of the schema's consts"));
        }
        return;
    }
    let Some(kind) = schema.get("type").and_then(Value::as_str) else {
        errors.push(format!("{path}: schema has no type"));
        return;
    };
    let type_ok = match kind {
        "object" => value.is_object(),
        "array" => value.is_array(),
        "number" => value.is_number(),
        "integer" => value.is_i64() || value.is_u64(),
        "string" => value.is_string(),
        "boolean" => value.is_boolean(),
        other => {
            errors.push(format!("{path}: unknown schema type {other}"));
            return;
        }
    };
    if !type_ok {
        errors.push(format!("{path}: {value} is not {kind}"));
        return;
    }
    if let Some(n) = value.as_f64() {
        if let Some(min) = schema.get("minimum").and_then(Value::as_f64) {
            if n < min {
                errors.push(format!("{path}: {n} < minimum {min}"));
            }
        }
        if let Some(max) = schema.get("maximum").and_then(Value::as_f64) {
            if n > max {
                errors.push(format!("{path}: {n} > maximum {max}"));
            }
        }
    }
    match kind {
        "object" => {
            let props = schema
                .get("properties")
                .and_then(Value::as_object)
                .cloned()
                .unwrap_or_default();
            let obj = value.as_object().unwrap();
            for (k, v) in obj {
                match props.get(k) {
                    Some(s) => validate(v, s, &format!("{path}.{k}"), all_keys, errors),
                    None => errors.push(format!("{path}: `{k}` is not in the schema")),
                }
            }
            if all_keys {
                for k in props.keys().filter(|k| !obj.contains_key(*k)) {
                    errors.push(format!("{path}: schema field `{k}` is missing"));
                }
            }
        }
        "array" => {
            let items = schema.get("items").cloned().unwrap_or(Value::Null);
            for (i, v) in value.as_array().unwrap().iter().enumerate() {
                validate(v, &items, &format!("{path}[{i}]"), all_keys, errors);
            }
        }
        _ => {}
    }
}

fn check_file(task: &str) {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("run.mcap");
    write(&path, task, 2, 2, 4);
    let bytes = std::fs::read(&path).unwrap();
    let mut seen = [0usize; 2];
    for m in mcap::MessageStream::new(&bytes).unwrap() {
        let m = m.unwrap();
        let schema_rec = m.channel.schema.as_ref().unwrap();
        let schema: Value = serde_json::from_slice(&schema_rec.data).unwrap();
        let msg: Value = serde_json::from_slice(&m.data).unwrap();
        let mut errors = Vec::new();
        let topic = m.channel.topic.as_str();
        let all_keys = topic == SCENE_TOPIC;
        validate(&msg, &schema, topic, all_keys, &mut errors);
        assert!(errors.is_empty(), "{task}: {errors:#?}");
        seen[usize::from(topic == STATE_TOPIC)] += 1;
        if topic == SCENE_TOPIC {
            assert_eq!(&schema_rec.data[..], SCENE_UPDATE_SCHEMA.as_bytes());
        } else {
            // Every observation field is spelled out in the schema, and
            // every field of the message is present.
            let mut errors = Vec::new();
            validate(&msg, &schema, topic, true, &mut errors);
            assert!(errors.is_empty(), "{task}: {errors:#?}");
        }
    }
    assert_eq!(seen, [8, 8]);
}

#[test]
fn reach_messages_match_their_schemas() {
    check_file("planar_reach");
}

#[test]
fn push_messages_match_their_schemas() {
    check_file("block_push");
}

#[test]
fn obstacle_messages_match_their_schemas() {
    check_file("planar_reach_obstacle");
}

#[test]
fn validator_catches_mistakes() {
    let schema: Value = serde_json::from_str(SCENE_UPDATE_SCHEMA).unwrap();
    let bad = serde_json::json!({
        "deletions": [],
        "entities": [{
            "timestamp": {"sec": 1, "nanosec": 0},
            "frame_id": "world", "id": "x",
            "lifetime": {"sec": 0, "nsec": 0},
            "frame_locked": "no",
            "spheres": [{"pose": {"position": {"x": 0, "y": 0, "z": 0},
                                  "orientation": {"x": 0, "y": 0, "z": 0, "w": 1}},
                         "size": {"x": 1, "y": 1, "z": 1},
                         "color": {"r": 1, "g": 0, "b": 0, "a": 1}}],
            "lines": [{"type": 7}]
        }]
    });
    let mut errors = Vec::new();
    validate(&bad, &schema, "", false, &mut errors);
    let text = errors.join("\n");
    assert!(text.contains("`nanosec` is not in the schema"), "{text}");
    assert!(text.contains("frame_locked"), "{text}");
    assert!(text.contains("none of the schema's consts"), "{text}");
    let mut errors = Vec::new();
    validate(&bad, &schema, "", true, &mut errors);
    assert!(errors.iter().any(|e| e.contains("`cylinders` is missing")));
}

#[test]
fn state_schema_lists_observation_fields() {
    let names = vec!["tip_m".to_string(), "target_m".to_string()];
    let schema: Value = serde_json::from_str(&state_schema(&names, false)).unwrap();
    let obs = &schema["properties"]["observation"]["properties"];
    assert_eq!(obs["tip_m"]["type"], "array");
    assert_eq!(obs["target_m"]["items"]["type"], "number");
    assert_eq!(schema["title"], "complexity_curriculum.State");
}
