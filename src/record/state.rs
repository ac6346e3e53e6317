//! The `/state` topic: one JSON message per step with the numbers of a
//! [`StateRecord`], and the JSON Schema describing it.
//!
//! Observation fields are an object keyed by name (so Foxglove plots can
//! address `/state.observation.tip_m[0]`) plus `observation_names` giving
//! their layout order, which a JSON object does not keep. The schema lists
//! the actual field names, so it is built when the first step arrives.

use super::foxglove::Timestamp;
use super::{HandState, RecordError, StateRecord};
use serde::{Deserialize, Serialize};
use serde_json::json;
use std::collections::{BTreeMap, BTreeSet};

/// Topic of the per-step numbers.
pub const STATE_TOPIC: &str = "/state";
/// Schema name of [`STATE_TOPIC`].
pub const STATE_SCHEMA_NAME: &str = "complexity_curriculum.State";

/// The JSON form of one step on `/state`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub(crate) struct StateMessage {
    pub timestamp: Timestamp,
    pub task: String,
    pub segments: usize,
    pub episode: usize,
    pub step: usize,
    pub time_s: f64,
    pub observation: BTreeMap<String, Vec<f64>>,
    pub observation_names: Vec<String>,
    pub action: Vec<f64>,
    /// Absent from recordings made before it was added (read as empty).
    #[serde(default)]
    pub applied_action: Vec<f64>,
    pub applied_torque_n_m: Vec<f64>,
    pub reward: f64,
    pub success: bool,
    /// in_hand_manipulation only; absent from other tasks' steps and from
    /// recordings made before it was added.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub hand: Option<HandMessage>,
}

/// The JSON form of a [`HandState`] (`/state.hand`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub(crate) struct HandMessage {
    pub cube_pos_m: [f64; 3],
    pub cube_quat_wxyz: [f64; 4],
    pub cube_yaw_unwrapped_rad: f64,
    pub finger_points_m: Vec<Vec<[f64; 3]>>,
}

impl From<&HandState> for HandMessage {
    fn from(h: &HandState) -> HandMessage {
        HandMessage {
            cube_pos_m: h.cube_pos_m,
            cube_quat_wxyz: h.cube_quat_wxyz,
            cube_yaw_unwrapped_rad: h.cube_yaw_unwrapped_rad,
            finger_points_m: h.finger_points_m.clone(),
        }
    }
}

impl From<HandMessage> for HandState {
    fn from(h: HandMessage) -> HandState {
        HandState {
            cube_pos_m: h.cube_pos_m,
            cube_quat_wxyz: h.cube_quat_wxyz,
            cube_yaw_unwrapped_rad: h.cube_yaw_unwrapped_rad,
            finger_points_m: h.finger_points_m,
        }
    }
}

/// Rejects states JSON cannot carry (NaN, duplicate observation names).
pub(crate) fn check_state(state: &StateRecord) -> Result<(), RecordError> {
    let bad = |what: String| Err(RecordError::InvalidStep(what));
    let mut seen = BTreeSet::new();
    for (name, values) in &state.observation {
        if name.is_empty() || !seen.insert(name.as_str()) {
            return bad(format!("observation name `{name}` is empty or repeated"));
        }
        if !values.iter().all(|v| v.is_finite()) {
            return bad(format!("observation `{name}` is not finite"));
        }
    }
    if !state.action.iter().all(|v| v.is_finite()) {
        return bad("action is not finite".into());
    }
    if !state
        .applied_action
        .iter()
        .all(|v| (-1.0..=1.0).contains(v))
    {
        return bad("applied action is not within [-1, 1]".into());
    }
    if !state.applied_torque_n_m.iter().all(|v| v.is_finite()) {
        return bad("applied torque is not finite".into());
    }
    if !state.reward.is_finite() {
        return bad(format!("reward {} is not finite", state.reward));
    }
    if let Some(h) = &state.hand {
        let finite = h
            .cube_pos_m
            .iter()
            .chain(&h.cube_quat_wxyz)
            .all(|v| v.is_finite())
            && h.cube_yaw_unwrapped_rad.is_finite()
            && h.finger_points_m
                .iter()
                .flatten()
                .flatten()
                .all(|v| v.is_finite());
        if !finite {
            return bad("hand state (cube pose, yaw or finger points) is not finite".into());
        }
    }
    Ok(())
}

impl StateMessage {
    /// The message of `state` at episode time `time_s`, stamped `stamp`.
    pub fn new(state: &StateRecord, time_s: f64, stamp: Timestamp) -> StateMessage {
        StateMessage {
            timestamp: stamp,
            task: state.task.clone(),
            segments: state.segments,
            episode: state.episode,
            step: state.step,
            time_s,
            observation: state.observation.iter().cloned().collect(),
            observation_names: state.observation.iter().map(|(n, _)| n.clone()).collect(),
            action: state.action.clone(),
            applied_action: state.applied_action.clone(),
            applied_torque_n_m: state.applied_torque_n_m.clone(),
            reward: state.reward,
            success: state.success,
            hand: state.hand.as_ref().map(HandMessage::from),
        }
    }

    /// Back to a record (observation in layout order) and the episode time.
    pub fn into_record(mut self) -> Result<(StateRecord, f64), String> {
        let mut observation = Vec::with_capacity(self.observation_names.len());
        for name in &self.observation_names {
            let values = self
                .observation
                .remove(name)
                .ok_or_else(|| format!("observation `{name}` is listed but missing"))?;
            observation.push((name.clone(), values));
        }
        if let Some(extra) = self.observation.keys().next() {
            return Err(format!("observation `{extra}` is not in observation_names"));
        }
        let record = StateRecord {
            task: self.task,
            segments: self.segments,
            episode: self.episode,
            step: self.step,
            observation,
            action: self.action,
            applied_action: self.applied_action,
            applied_torque_n_m: self.applied_torque_n_m,
            reward: self.reward,
            success: self.success,
            hand: self.hand.map(HandState::from),
        };
        Ok((record, self.time_s))
    }
}

/// JSON Schema text of `/state` for a layout with these observation names;
/// with `hand` (in_hand_manipulation's steps) it lists the `hand` object.
pub fn state_schema(observation_names: &[String], hand: bool) -> String {
    let numbers = json!({"type": "array", "items": {"type": "number"}});
    let fields: serde_json::Map<String, serde_json::Value> = observation_names
        .iter()
        .map(|n| (n.clone(), numbers.clone()))
        .collect();
    let count = json!({"type": "integer", "minimum": 0});
    let schema = json!({
        "title": STATE_SCHEMA_NAME,
        "description": "One control step of a soft-arm episode: observation, action, torques, reward",
        "type": "object",
        "properties": {
            "timestamp": {
                "type": "object",
                "title": "time",
                "properties": {
                    "sec": {"type": "integer", "minimum": 0},
                    "nsec": {"type": "integer", "minimum": 0, "maximum": 999_999_999}
                },
                "description": "File time of the step (episodes are laid end to end)"
            },
            "task": {"type": "string", "description": "planar_reach, block_push, planar_reach_obstacle or in_hand_manipulation"},
            "segments": described(&count, "Segments per actuator (N)"),
            "episode": described(&count, "Episode index"),
            "step": described(&count, "Step index within the episode"),
            "time_s": {"type": "number", "description": "Simulation time within the episode, s"},
            "observation": {
                "type": "object",
                "description": "Observation fields by name",
                "properties": fields
            },
            "observation_names": {
                "type": "array",
                "items": {"type": "string"},
                "description": "Observation field names in layout order"
            },
            "action": described(&numbers, "Policy action, clipped to [-1, 1]"),
            "applied_action": {
                "type": "array",
                "items": {"type": "number", "minimum": -1, "maximum": 1},
                "description": "Command each actuator held, fraction of full torque (unit-free, in [-1, 1]): the action plus the task's action noise, clipped; equals action without noise"
            },
            "applied_torque_n_m": described(&numbers, "Applied actuator torques, N m"),
            "reward": {"type": "number", "description": "Reward of the step"},
            "success": {"type": "boolean", "description": "Task solved at this step"}
        }
    });
    let hand_schema = json!({
                "type": "object",
                "description": "in_hand_manipulation only (absent on the other tasks): the cube's pose as MuJoCo holds it and the fingers' observed points",
                "properties": {
                    "cube_pos_m": described(&numbers, "Cube centre (x, y, z), world, m"),
                    "cube_quat_wxyz": described(&numbers, "Cube orientation as a unit quaternion (w, x, y, z), MuJoCo's order"),
                    "cube_yaw_unwrapped_rad": {"type": "number", "description": "The cube's turn about world z since the episode's start, unwrapped, rad (what reward and success read)"},
                    "finger_points_m": {
                        "type": "array",
                        "items": {"type": "array", "items": numbers},
                        "description": "Per finger (0..3), its 10 observed centre-line points at arc fractions 1/10..1, each (x, y, z), world, m"
                    }
                }
    });
    let mut schema = schema;
    if hand {
        if let Some(props) = schema["properties"].as_object_mut() {
            props.insert("hand".into(), hand_schema);
        }
    }
    schema.to_string()
}

/// `base` with a `description` added.
fn described(base: &serde_json::Value, description: &str) -> serde_json::Value {
    let mut v = base.clone();
    if let Some(map) = v.as_object_mut() {
        map.insert("description".into(), description.into());
    }
    v
}
