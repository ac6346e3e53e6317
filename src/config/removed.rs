//! Keys a config file may still give though they are gone: read, ignored,
//! and named once on stderr, so an old run folder's `config.yaml` (or a
//! user's file) still loads.
//!
//! Gone since issue 29: the rollout collection modes. Rollout workers are
//! the only collection path (one env thread is one worker); the synchronous
//! path was never faster and overlap never paid in learning per second
//! (EXPERIMENTS.md, "Only the rollout mode that pays").

use super::ConfigError;
use std::collections::BTreeSet;
use std::sync::Mutex;

/// The keys that are gone, `(section, key)`.
const GONE: [(&str, &str); 5] = [
    ("rollout", "mode"),
    ("rollout", "overlap_decoupled"),
    ("ppo", "rollout_workers"),
    ("ppo", "overlap"),
    ("ppo", "overlap_decoupled"),
];

/// Why they are gone, in a word (and where it is measured).
const WHY: &str = "unpaid: rollout workers are the only collection path, EXPERIMENTS.md issue 29";

/// Notes already printed, `(origin, key)`: a file loaded twice in one
/// process says it once.
static NOTED: Mutex<BTreeSet<(String, String)>> = Mutex::new(BTreeSet::new());

/// Removes the gone keys from `over` (a config file's YAML) and returns
/// their dotted names, in the order of [`GONE`]. The `rollout:` section
/// goes with them once empty; any other key in it is refused by name.
pub(crate) fn strip(
    over: &mut serde_yaml::Value,
    origin: &str,
) -> Result<Vec<String>, ConfigError> {
    let mut found = Vec::new();
    let Some(map) = over.as_mapping_mut() else {
        return Ok(found);
    };
    for (section, key) in GONE {
        if let Some(fields) = map.get_mut(section).and_then(|s| s.as_mapping_mut()) {
            if fields.remove(key).is_some() {
                found.push(format!("{section}.{key}"));
            }
        }
    }
    match map.get("rollout") {
        None => {}
        Some(serde_yaml::Value::Null) => {
            map.remove("rollout");
        }
        Some(serde_yaml::Value::Mapping(rest)) => {
            if let Some((k, _)) = rest.iter().next() {
                return Err(ConfigError::Parse {
                    origin: origin.into(),
                    message: format!(
                        "rollout.{}: unknown key (the rollout section is gone; rollout workers \
                         are the only collection path)",
                        k.as_str().unwrap_or("?")
                    ),
                });
            }
            map.remove("rollout");
        }
        Some(other) => {
            return Err(ConfigError::Parse {
                origin: origin.into(),
                message: format!("rollout: expected a mapping, got {other:?}"),
            });
        }
    }
    Ok(found)
}

/// [`strip`], then one note on stderr per gone key (once per file and key
/// in this process).
pub(crate) fn strip_with_notes(
    over: &mut serde_yaml::Value,
    origin: &str,
) -> Result<(), ConfigError> {
    for key in strip(over, origin)? {
        let first = NOTED
            .lock()
            .map(|mut n| n.insert((origin.to_string(), key.clone())))
            .unwrap_or(true);
        if first {
            eprintln!("note: {origin}: {key} is gone ({WHY}); ignored");
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn yaml(text: &str) -> serde_yaml::Value {
        serde_yaml::from_str(text).unwrap_or_else(|e| panic!("{e}"))
    }

    #[test]
    fn gone_keys_are_removed_and_named() {
        let mut v = yaml(
            "ppo:\n  overlap: true\n  num_envs: 4\nrollout:\n  mode: sync\n  overlap_decoupled: false\n",
        );
        let found = strip(&mut v, "t").unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(
            found,
            ["rollout.mode", "rollout.overlap_decoupled", "ppo.overlap"]
        );
        assert_eq!(v, yaml("ppo:\n  num_envs: 4\n"));
    }

    #[test]
    fn another_key_in_the_rollout_section_is_refused_by_name() {
        let mut v = yaml("rollout:\n  mode: workers\n  turbo: true\n");
        let e = strip(&mut v, "t").unwrap_err();
        assert!(e.to_string().contains("rollout.turbo"), "{e}");
    }
}
