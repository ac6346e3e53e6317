//! `--grid FIELD=v1,v2`: a config field and the values a sweep tries, each
//! checked against the config's fields so a typo is named at once.

use crate::config::Config;
use crate::task::TaskKind;
use serde_yaml::Value;

/// One grid axis: a dotted config field and its values.
#[derive(Debug, Clone, PartialEq)]
pub struct GridAxis {
    /// Dotted field path, e.g. `ppo.learning_rate`.
    pub field: String,
    /// The values, as YAML.
    pub values: Vec<Value>,
}

/// Splits at commas outside brackets, so `ppo.actor_hidden=[16,16],[32,32]`
/// has two values.
fn split_values(text: &str) -> Vec<&str> {
    let (mut out, mut depth, mut start) = (Vec::new(), 0i32, 0);
    for (i, c) in text.char_indices() {
        match c {
            '[' | '{' => depth += 1,
            ']' | '}' => depth -= 1,
            ',' if depth == 0 => {
                out.push(&text[start..i]);
                start = i + 1;
            }
            _ => {}
        }
    }
    out.push(&text[start..]);
    out
}

/// The value at a dotted path of a YAML mapping.
pub fn get_dotted<'a>(root: &'a Value, field: &str) -> Option<&'a Value> {
    field
        .split('.')
        .try_fold(root, |v, key| v.as_mapping()?.get(key))
}

/// Sets a dotted path in a YAML mapping, creating mappings on the way.
pub fn set_dotted(root: &mut Value, field: &str, value: Value) {
    let mut slot = root;
    for key in field.split('.') {
        if !slot.is_mapping() {
            *slot = Value::Mapping(Default::default());
        }
        let map = match slot.as_mapping_mut() {
            Some(m) => m,
            None => return,
        };
        slot = map.entry(Value::String(key.into())).or_insert(Value::Null);
    }
    *slot = value;
}

/// Checks that `field` names a config field of `task` (not a section, not
/// the task itself); the error lists the fields that do exist there.
pub fn check_field(task: TaskKind, field: &str) -> Result<(), String> {
    let defaults = serde_yaml::to_value(Config::default_for(task)).unwrap_or(Value::Null);
    if field == "task" {
        return Err("the task is fixed by --task".into());
    }
    let keys = |v: &Value| -> String {
        v.as_mapping()
            .map(|m| {
                m.keys()
                    .filter_map(|k| k.as_str())
                    .collect::<Vec<_>>()
                    .join(", ")
            })
            .unwrap_or_default()
    };
    let parent = field.rsplit_once('.').map_or("", |(p, _)| p);
    match get_dotted(&defaults, field) {
        Some(Value::Mapping(_)) => Err(format!(
            "{field} is a section; give one of its fields ({})",
            keys(get_dotted(&defaults, field).unwrap_or(&Value::Null))
        )),
        Some(_) => Ok(()),
        None => {
            let section = if parent.is_empty() {
                Some(&defaults)
            } else {
                get_dotted(&defaults, parent)
            };
            Err(match section {
                Some(s @ Value::Mapping(_)) => format!(
                    "no config field {field} (the fields{} are: {})",
                    if parent.is_empty() {
                        String::new()
                    } else {
                        format!(" of {parent}")
                    },
                    keys(s)
                ),
                _ => format!("no config field {field} (sections: {})", keys(&defaults)),
            })
        }
    }
}

impl GridAxis {
    /// Parses `FIELD=v1,v2,...` for `task`. The values are parsed as YAML;
    /// whether they are in range is checked when the plan's configs are built.
    pub fn parse(task: TaskKind, text: &str) -> Result<GridAxis, String> {
        let (field, values) = text.split_once('=').ok_or_else(|| {
            format!("--grid {text}: expected FIELD=v1,v2 (e.g. ppo.learning_rate=3e-4,1e-3)")
        })?;
        let field = field.trim();
        if matches!(field, "train.seed" | "train.total_steps") {
            return Err(format!(
                "--grid {text}: {field} is set by --seeds and --steps"
            ));
        }
        check_field(task, field).map_err(|e| format!("--grid {text}: {e}"))?;
        let mut parsed = Vec::new();
        for v in split_values(values) {
            let v = v.trim();
            if v.is_empty() {
                return Err(format!(
                    "--grid {text}: an empty value (expected FIELD=v1,v2)"
                ));
            }
            let value: Value = serde_yaml::from_str(v)
                .map_err(|e| format!("--grid {text}: value {v} is not YAML ({e})"))?;
            if parsed.contains(&value) {
                return Err(format!("--grid {text}: value {v} is given twice"));
            }
            parsed.push(value);
        }
        Ok(GridAxis {
            field: field.into(),
            values: parsed,
        })
    }
}

/// Every combination of the axes' values (the first axis varies slowest);
/// one empty combination without axes.
pub fn combinations(axes: &[GridAxis]) -> Vec<Vec<(String, Value)>> {
    let mut out: Vec<Vec<(String, Value)>> = vec![Vec::new()];
    for axis in axes {
        out = out
            .into_iter()
            .flat_map(|combo| {
                axis.values.iter().map(move |v| {
                    let mut c = combo.clone();
                    c.push((axis.field.clone(), v.clone()));
                    c
                })
            })
            .collect();
    }
    out
}

/// A value as a short label (`0.0003`, `[16,16]`, `true`).
pub fn value_label(v: &Value) -> String {
    serde_json::to_string(v).unwrap_or_else(|_| "?".into())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fields_are_checked_and_values_split_outside_brackets() {
        let t = TaskKind::PlanarReach;
        let a = GridAxis::parse(t, "ppo.learning_rate=3e-4,1e-3").unwrap();
        assert_eq!(a.values.len(), 2);
        assert_eq!(a.values[0].as_f64(), Some(3e-4));
        let h = GridAxis::parse(t, "ppo.actor_hidden=[16,16],[32,32]").unwrap();
        assert_eq!(h.values.len(), 2);
        let e = GridAxis::parse(t, "ppo.learning_rat=1").unwrap_err();
        assert!(
            e.contains("no config field ppo.learning_rat") && e.contains("learning_rate"),
            "{e}"
        );
        let e = GridAxis::parse(t, "ppo=1").unwrap_err();
        assert!(e.contains("section"), "{e}");
        assert!(GridAxis::parse(t, "ppo.learning_rate").is_err());
        assert!(GridAxis::parse(t, "ppo.learning_rate=1,,2").is_err());
        assert_eq!(combinations(&[a, h]).len(), 4);
    }
}
