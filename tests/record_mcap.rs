//! MCAP export: layout checked with the `mcap` crate's own reader, and a
//! round trip through `read_recording`.

mod record_common;

use complexity_curriculum::config::Config;
use complexity_curriculum::env::{Env, EnvModel};
use complexity_curriculum::record::{
    export,
    foxglove::{SCENE_UPDATE_SCHEMA, SCENE_UPDATE_SCHEMA_NAME},
    random_actor, read_recording, McapRecorder, RecordError, SceneFrame, StateRecord,
    EPISODE_GAP_S, METADATA_NAME, SCENE_TOPIC, STATE_SCHEMA_NAME, STATE_TOPIC,
};
use complexity_curriculum::task::TaskKind;
use record_common::{frame, state, write, DT_S};
use serde_json::Value;
use std::path::Path;

const N: usize = 3;
const STEPS: usize = 10;

struct Msg {
    topic: String,
    schema: (String, String),
    encoding: String,
    log_time: u64,
    publish_time: u64,
    json: Value,
}

fn messages(path: &Path) -> Vec<Msg> {
    let bytes = std::fs::read(path).unwrap();
    mcap::MessageStream::new(&bytes)
        .unwrap()
        .map(|m| {
            let m = m.unwrap();
            let schema = m.channel.schema.as_ref().unwrap();
            Msg {
                topic: m.channel.topic.clone(),
                schema: (schema.name.clone(), schema.encoding.clone()),
                encoding: m.channel.message_encoding.clone(),
                log_time: m.log_time,
                publish_time: m.publish_time,
                json: serde_json::from_slice(&m.data).unwrap(),
            }
        })
        .collect()
}

fn entity<'a>(scene: &'a Value, id: &str) -> Option<&'a Value> {
    scene["entities"]
        .as_array()
        .unwrap()
        .iter()
        .find(|e| e["id"] == id)
}

fn count(e: &Value, kind: &str) -> usize {
    e[kind].as_array().map_or(0, Vec::len)
}

fn check_layout(task: &str) {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("run.mcap");
    let summary = write(&path, task, N, 2, STEPS);
    let push = task == "block_push";

    // Summary: two messages per step, file size, episodes, span with gap.
    assert_eq!(summary.messages, 2 * 2 * STEPS);
    assert_eq!(summary.episodes, 2);
    assert_eq!(summary.bytes, std::fs::metadata(&path).unwrap().len());
    let expected_s = 2.0 * (STEPS - 1) as f64 * DT_S + EPISODE_GAP_S;
    assert!((summary.duration_s - expected_s).abs() < 1e-6);
    // Nothing left under a temporary name.
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);

    let msgs = messages(&path);
    let scenes: Vec<&Msg> = msgs.iter().filter(|m| m.topic == SCENE_TOPIC).collect();
    let states: Vec<&Msg> = msgs.iter().filter(|m| m.topic == STATE_TOPIC).collect();
    assert_eq!(scenes.len(), 2 * STEPS, "one /scene message per step");
    assert_eq!(states.len(), 2 * STEPS, "one /state message per step");
    assert_eq!(msgs.len(), scenes.len() + states.len());
    for m in &scenes {
        let schema = (
            SCENE_UPDATE_SCHEMA_NAME.to_string(),
            "jsonschema".to_string(),
        );
        assert_eq!(m.schema, schema);
        assert_eq!(m.encoding, "json");
    }
    for m in &states {
        let schema = (STATE_SCHEMA_NAME.to_string(), "jsonschema".to_string());
        assert_eq!(m.schema, schema);
        assert_eq!(m.encoding, "json");
    }

    // Times: ns from sim time, monotone, a gap of EPISODE_GAP_S between episodes.
    let times: Vec<u64> = scenes.iter().map(|m| m.log_time).collect();
    assert_eq!(times[0], 0);
    assert!(times.windows(2).all(|w| w[0] <= w[1]));
    for (i, w) in times.windows(2).enumerate() {
        let dt = (w[1] - w[0]) as f64 * 1e-9;
        let expected = if i + 1 == STEPS { EPISODE_GAP_S } else { DT_S };
        assert!((dt - expected).abs() < 1e-6, "step {i}: dt {dt}");
    }
    for (s, st) in scenes.iter().zip(&states) {
        assert_eq!(s.publish_time, s.log_time);
        assert_eq!(st.log_time, s.log_time);
    }

    for (i, m) in scenes.iter().enumerate() {
        let scene = &m.json;
        let ids: Vec<&str> = scene["entities"]
            .as_array()
            .unwrap()
            .iter()
            .map(|e| e["id"].as_str().unwrap())
            .collect();
        let expected: &[&str] = match task {
            "block_push" => &["arm", "tip", "target", "block", "floor"],
            "planar_reach_obstacle" => &["arm", "tip", "target", "obstacle"],
            _ => &["arm", "tip", "target"],
        };
        assert_eq!(ids, expected);
        let sec = m.log_time / 1_000_000_000;
        let nsec = m.log_time % 1_000_000_000;
        for e in scene["entities"].as_array().unwrap() {
            assert_eq!(e["frame_id"], "world");
            assert_eq!(e["frame_locked"], false);
            assert_eq!(e["lifetime"], serde_json::json!({"sec": 0, "nsec": 0}));
            assert_eq!(
                e["timestamp"],
                serde_json::json!({"sec": sec, "nsec": nsec})
            );
        }
        let arm = entity(scene, "arm").unwrap();
        assert_eq!(
            count(arm, "cylinders"),
            4 * N + 1,
            "one cylinder per segment"
        );
        assert_eq!(count(arm, "spheres"), 4 * N + 2, "one sphere per point");
        let tip = entity(scene, "tip").unwrap();
        assert_eq!(count(tip, "spheres"), 1);
        let target = entity(scene, "target").unwrap();
        assert_eq!(count(target, "spheres"), 1);
        if push {
            let block = entity(scene, "block").unwrap();
            assert_eq!(count(block, "cubes"), 1);
            assert_eq!(block["cubes"][0]["size"]["x"], 0.01);
            let floor = entity(scene, "floor").unwrap();
            assert_eq!(count(floor, "cubes"), 1);
            let top = floor["cubes"][0]["pose"]["position"]["z"].as_f64().unwrap()
                + floor["cubes"][0]["size"]["z"].as_f64().unwrap() / 2.0;
            assert!(top.abs() < 1e-12, "floor top at z = 0");
        }
        if let Some(o) = entity(scene, "obstacle") {
            // One cylinder of the obstacle's diameter and length.
            assert_eq!(count(o, "cylinders"), 1);
            assert!((o["cylinders"][0]["size"]["x"].as_f64().unwrap() - 0.02).abs() < 1e-12);
            assert!((o["cylinders"][0]["size"]["z"].as_f64().unwrap() - 0.03).abs() < 1e-12);
        }
        // Cylinder i spans arm points i and i+1 (midpoint = cylinder centre).
        let f = frame(task, N, i / STEPS, i % STEPS);
        for (k, c) in arm["cylinders"].as_array().unwrap().iter().enumerate() {
            let p = &c["pose"]["position"];
            let (a, b) = (f.arm_points_m[k], f.arm_points_m[k + 1]);
            for (axis, key) in ["x", "y", "z"].iter().enumerate() {
                let mid = (a[axis] + b[axis]) / 2.0;
                assert!((p[key].as_f64().unwrap() - mid).abs() < 1e-12);
            }
        }
        // Colours: arm orange, tip red, target green (Foxglove 0..1 components).
        assert!(arm["spheres"][0]["color"]["r"].as_f64().unwrap() > 0.9);
        assert!(tip["spheres"][0]["color"]["g"].as_f64().unwrap() < 0.2);
        assert!(target["spheres"][0]["color"]["g"].as_f64().unwrap() > 0.6);
    }

    // /state: named fields, episode and step numbering.
    let st = &states[STEPS + 3].json;
    assert_eq!(
        (st["episode"].as_u64(), st["step"].as_u64()),
        (Some(1), Some(3))
    );
    assert_eq!(st["task"], task);
    assert_eq!(st["segments"], N);
    assert_eq!(st["observation_names"][0], "tip_m");
    assert_eq!(
        st["observation"]["actuator_angle_rad"]
            .as_array()
            .unwrap()
            .len(),
        4
    );
    assert_eq!(st["action"].as_array().unwrap().len(), 4);
    assert_eq!(st["applied_action"].as_array().unwrap().len(), 4);
    assert_eq!(st["applied_torque_n_m"].as_array().unwrap().len(), 4);
    assert!(st["reward"].is_f64() && st["success"].is_boolean());

    // The embedded schema is Foxglove's text, and our metadata is there.
    let bytes = std::fs::read(&path).unwrap();
    let summary = mcap::Summary::read(&bytes).unwrap().unwrap();
    let scene_schema = summary
        .schemas
        .values()
        .find(|s| s.name == SCENE_UPDATE_SCHEMA_NAME)
        .unwrap();
    assert_eq!(&scene_schema.data[..], SCENE_UPDATE_SCHEMA.as_bytes());
    let meta = summary
        .metadata_indexes
        .iter()
        .find(|m| m.name == METADATA_NAME)
        .unwrap();
    let meta = mcap::read::metadata(&bytes, meta).unwrap();
    assert_eq!(meta.metadata["task"], task);
    assert_eq!(meta.metadata["segments"], N.to_string());
}

#[test]
fn reach_file_layout() {
    check_layout("planar_reach");
}

#[test]
fn push_file_layout() {
    check_layout("block_push");
}

#[test]
fn obstacle_file_layout() {
    check_layout("planar_reach_obstacle");
}

#[test]
fn read_recording_round_trips() {
    for task in ["planar_reach", "block_push", "planar_reach_obstacle"] {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("run.mcap");
        write(&path, task, N, 2, STEPS);
        let rec = read_recording(&path).unwrap();
        assert_eq!((rec.task.as_str(), rec.segments), (task, N));
        assert_eq!(rec.episodes.len(), 2);
        for (k, ep) in rec.episodes.iter().enumerate() {
            assert_eq!(ep.episode, k);
            assert_eq!((ep.frames.len(), ep.states.len()), (STEPS, STEPS));
            for step in 0..STEPS {
                let what = format!("{task} episode {k} step {step}");
                assert_frames_close(&ep.frames[step], &frame(task, N, k, step), &what);
                assert_states_close(&ep.states[step], &state(task, N, k, step), &what);
            }
        }
        let gap_end = (STEPS - 1) as f64 * DT_S + EPISODE_GAP_S;
        assert!((rec.episodes[1].start_s - gap_end).abs() < 1e-9);
    }
}

/// serde_json parses floats to within an ulp or so (its `float_roundtrip`
/// feature is off), so numbers come back close, not bit-identical.
fn close(a: &[f64], b: &[f64]) -> bool {
    a.len() == b.len()
        && a.iter()
            .zip(b)
            .all(|(x, y)| (x - y).abs() <= 1e-12 * (1.0 + y.abs()))
}

fn assert_frames_close(got: &SceneFrame, want: &SceneFrame, what: &str) {
    assert!(close(&[got.time_s], &[want.time_s]), "{what}: time");
    assert_eq!(got.arm_points_m.len(), want.arm_points_m.len(), "{what}");
    for (g, w) in got.arm_points_m.iter().zip(&want.arm_points_m) {
        assert!(close(g, w), "{what}: arm point {g:?} vs {w:?}");
    }
    assert!(
        close(&[got.arm_radius_m], &[want.arm_radius_m]),
        "{what}: radius"
    );
    assert!(close(&got.tip_m, &want.tip_m), "{what}: tip");
    assert!(close(&got.target_m, &want.target_m), "{what}: target");
    assert_eq!(got.floor, want.floor, "{what}: floor");
    match (&got.block, &want.block) {
        (None, None) => {}
        (Some(g), Some(w)) => {
            assert!(close(&g.pos_m, &w.pos_m), "{what}: block position");
            assert!(
                close(&g.quat_wxyz, &w.quat_wxyz),
                "{what}: block orientation"
            );
            assert!(close(&[g.edge_m], &[w.edge_m]), "{what}: block edge");
        }
        _ => panic!("{what}: block {:?} vs {:?}", got.block, want.block),
    }
    match (&got.obstacle, &want.obstacle) {
        (None, None) => {}
        (Some(g), Some(w)) => {
            assert!(close(&g.from_m, &w.from_m), "{what}: obstacle end");
            assert!(close(&g.to_m, &w.to_m), "{what}: obstacle end");
            assert!(close(&[g.radius_m], &[w.radius_m]), "{what}: radius");
        }
        _ => panic!("{what}: obstacle {:?} vs {:?}", got.obstacle, want.obstacle),
    }
}

fn assert_states_close(got: &StateRecord, want: &StateRecord, what: &str) {
    assert_eq!(
        (&got.task, got.segments, got.episode, got.step, got.success),
        (
            &want.task,
            want.segments,
            want.episode,
            want.step,
            want.success
        ),
        "{what}"
    );
    let names = |s: &StateRecord| {
        s.observation
            .iter()
            .map(|(n, _)| n.clone())
            .collect::<Vec<_>>()
    };
    assert_eq!(names(got), names(want), "{what}: observation layout");
    for ((_, g), (_, w)) in got.observation.iter().zip(&want.observation) {
        assert!(close(g, w), "{what}: observation");
    }
    assert!(close(&got.action, &want.action), "{what}: action");
    assert!(
        close(&got.applied_action, &want.applied_action),
        "{what}: applied action"
    );
    assert!(
        close(&got.applied_torque_n_m, &want.applied_torque_n_m),
        "{what}: torque"
    );
    assert!(close(&[got.reward], &[want.reward]), "{what}: reward");
}

#[test]
fn episode_change_without_end_episode_still_leaves_a_gap() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("run.mcap");
    let task = "planar_reach";
    let mut rec = McapRecorder::create(&path, task, N).unwrap();
    for ep in 0..2 {
        for step in 0..3 {
            rec.write_step(&frame(task, N, ep, step), &state(task, N, ep, step))
                .unwrap();
        }
    }
    rec.end_episode();
    rec.end_episode(); // harmless when nothing was written since
    let s = rec.finish().unwrap();
    assert_eq!(s.episodes, 2);
    let rec = read_recording(&path).unwrap();
    assert_eq!(rec.episodes.len(), 2);
    assert!((rec.episodes[1].start_s - (2.0 * DT_S + EPISODE_GAP_S)).abs() < 1e-9);
}

#[test]
fn dropped_recorder_leaves_no_file() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("run.mcap");
    let task = "block_push";
    let mut rec = McapRecorder::create(&path, task, N).unwrap();
    rec.write_step(&frame(task, N, 0, 0), &state(task, N, 0, 0))
        .unwrap();
    drop(rec);
    assert!(!path.exists());
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0);
}

#[test]
fn unrecordable_steps_are_errors() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("run.mcap");
    let task = "planar_reach";
    let mut rec = McapRecorder::create(&path, task, N).unwrap();
    let invalid = |r: Result<(), RecordError>| matches!(r, Err(RecordError::InvalidStep(_)));

    let mut s = state(task, N, 0, 0);
    s.reward = f64::NAN;
    assert!(invalid(rec.write_step(&frame(task, N, 0, 0), &s)));
    let mut f = frame(task, N, 0, 0);
    f.arm_points_m[2][1] = f64::INFINITY;
    assert!(invalid(rec.write_step(&f, &state(task, N, 0, 0))));
    let mut s = state(task, N, 0, 0);
    s.applied_action[1] = 1.5;
    assert!(invalid(rec.write_step(&frame(task, N, 0, 0), &s)));
    let mut s = state(task, N, 0, 0);
    s.segments = N + 1;
    assert!(invalid(rec.write_step(&frame(task, N, 0, 0), &s)));

    rec.write_step(&frame(task, N, 0, 5), &state(task, N, 0, 5))
        .unwrap();
    // Time running backwards within an episode.
    assert!(invalid(
        rec.write_step(&frame(task, N, 0, 2), &state(task, N, 0, 2))
    ));
    // Observation layout changing mid-file.
    let mut s = state(task, N, 0, 6);
    s.observation.pop();
    assert!(invalid(rec.write_step(&frame(task, N, 0, 6), &s)));
    let mut s = state(task, N, 0, 6);
    s.observation[1].0 = "tip_m".into();
    assert!(invalid(rec.write_step(&frame(task, N, 0, 6), &s)));

    // The recorder is still usable after refusing steps.
    rec.write_step(&frame(task, N, 0, 6), &state(task, N, 0, 6))
        .unwrap();
    assert_eq!(rec.finish().unwrap().messages, 4);
}

#[test]
fn missing_folder_is_an_io_error() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("no/such/dir/run.mcap");
    let r = McapRecorder::create(&path, "planar_reach", N);
    assert!(matches!(r, Err(RecordError::Io { .. })));
}

/// One recorded step's (action, applied_action).
type Commands = (Vec<f64>, Vec<f64>);

/// A random export of `task` (2 episodes of 30 steps at N = 2, seed 11),
/// read back with the `mcap` crate: per episode, each step's (action,
/// applied_action) from `/state`; and the config it ran.
fn exported_commands(task: TaskKind) -> (Config, Vec<Vec<Commands>>) {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("run.mcap");
    let mut config = Config::default_for(task);
    config.env.episode_steps = 30;
    export(&config, &mut random_actor(11), 2, 2, 11, &path).unwrap();
    let numbers = |v: &Value| -> Vec<f64> {
        v.as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_f64().unwrap())
            .collect()
    };
    let mut episodes: Vec<Vec<Commands>> = vec![Vec::new(); 2];
    for m in messages(&path)
        .into_iter()
        .filter(|m| m.topic == STATE_TOPIC)
    {
        let ep = m.json["episode"].as_u64().unwrap() as usize;
        episodes[ep].push((
            numbers(&m.json["action"]),
            numbers(&m.json["applied_action"]),
        ));
    }
    (config, episodes)
}

#[test]
fn obstacle_recordings_hold_the_noisy_command_beside_the_action() {
    let (config, episodes) = exported_commands(TaskKind::PlanarReachObstacle);
    assert!(config.env.action_noise_std > 0.0);
    let mut diffs = Vec::new();
    for (action, applied) in episodes.iter().flatten() {
        assert_eq!((action.len(), applied.len()), (4, 4));
        assert!(
            applied.iter().all(|a| (-1.0..=1.0).contains(a)),
            "{applied:?}"
        );
        // Unclipped commands differ from the action by the noise alone.
        for (a, h) in action.iter().zip(applied) {
            if h.abs() < 1.0 {
                diffs.push(h - a);
            }
        }
    }
    assert!(diffs.len() > 200, "{} unclipped commands", diffs.len());
    assert!(diffs.iter().all(|d| *d != 0.0));
    let std = (diffs.iter().map(|d| d * d).sum::<f64>() / diffs.len() as f64).sqrt();
    assert!(
        (std - config.env.action_noise_std).abs() < 0.03,
        "noise std {std}"
    );
    // The recorded commands are the env's own draws: replaying the actions
    // from the same seed holds exactly them.
    let model = EnvModel::build(&config, 2).unwrap();
    let mut env = Env::new(model.clone(), 11, 0).unwrap();
    let mut obs = vec![0.0f32; model.obs_dim()];
    for steps in &episodes {
        env.reset(&mut obs).unwrap();
        assert_eq!(steps.len(), 30);
        for (action, applied) in steps {
            let a: Vec<f32> = action.iter().map(|&x| x as f32).collect();
            env.step_held(&a, &mut obs);
            let held: Vec<f64> = env.held_action().iter().map(|&h| f64::from(h)).collect();
            assert!(close(&held, applied), "{held:?} vs {applied:?}");
        }
    }
}

#[test]
fn without_noise_the_applied_command_is_the_action() {
    for task in [TaskKind::PlanarReach, TaskKind::BlockPush] {
        let (_, episodes) = exported_commands(task);
        for (action, applied) in episodes.iter().flatten() {
            assert_eq!(action, applied, "{task:?}");
        }
    }
}
