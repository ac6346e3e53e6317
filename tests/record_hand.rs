//! The hand of in_hand_manipulation recorded and drawn: a real
//! random-action episode exported, read back with the `mcap` crate (the
//! scene's entities per finger, the poses MuJoCo holds) and rendered (both
//! views drawn, the cube's outline turning with its recorded yaw).
//!
//! Set `RECORD_RENDER_OUT=/some/dir` to keep the images for a look.

use complexity_curriculum::config::Config;
use complexity_curriculum::env::{Env, EnvModel};
use complexity_curriculum::record::{
    base_entity, export, finger_entity, fingertip_entity, random_actor, read_recording,
    render_frame_rgb, render_recording, Recording, RenderOptions, CUBE_ENTITY, FILMSTRIP_SIZE_PX,
    FRAME_SIZE_PX, FRAME_TITLE_PX, HAND_VIEW_SPLIT_PX, PALM_ENTITY, SCENE_TOPIC, STATE_TOPIC,
};
use complexity_curriculum::task::TaskKind;
use serde_json::Value;
use std::path::{Path, PathBuf};

const SEED: u64 = 7;
const STEPS: usize = 20;
/// The renderer's cube fill and finger colour (src/record/hand_render.rs).
const CUBE_RGB: [u8; 3] = [38, 89, 230];
const FINGER_RGB: [u8; 3] = [255, 140, 26];

fn config(steps: usize) -> Config {
    let mut config = Config::default_for(TaskKind::InHandManipulation);
    config.env.episode_steps = steps;
    config
}

/// (topic, JSON) of every message, in file order.
fn messages(path: &Path) -> Vec<(String, Value)> {
    let bytes = std::fs::read(path).unwrap();
    mcap::MessageStream::new(&bytes)
        .unwrap()
        .map(|m| {
            let m = m.unwrap();
            (
                m.channel.topic.clone(),
                serde_json::from_slice(&m.data).unwrap(),
            )
        })
        .collect()
}

fn entity<'a>(scene: &'a Value, id: &str) -> &'a Value {
    scene["entities"]
        .as_array()
        .unwrap()
        .iter()
        .find(|e| e["id"] == id)
        .unwrap_or_else(|| panic!("no entity `{id}`"))
}

fn count(e: &Value, kind: &str) -> usize {
    e[kind].as_array().map_or(0, Vec::len)
}

fn numbers(v: &Value) -> Vec<f64> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect()
}

fn position(prim: &Value) -> Vec<f64> {
    let p = &prim["pose"]["position"];
    ["x", "y", "z"].map(|k| p[k].as_f64().unwrap()).to_vec()
}

/// MuJoCo's (w, x, y, z) of a Foxglove pose.
fn quat_wxyz(prim: &Value) -> Vec<f64> {
    let q = &prim["pose"]["orientation"];
    ["w", "x", "y", "z"]
        .map(|k| q[k].as_f64().unwrap())
        .to_vec()
}

fn assert_close(got: &[f64], want: &[f64], tol: f64, what: &str) {
    assert_eq!(got.len(), want.len(), "{what}");
    for (g, w) in got.iter().zip(want) {
        assert!((g - w).abs() <= tol, "{what}: {got:?} vs {want:?}");
    }
}

#[test]
fn exported_hand_scene_holds_every_part_at_mujocos_poses() {
    let n = 3;
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("hand.mcap");
    let config = config(STEPS);
    let summary = export(&config, &mut random_actor(SEED), n, 1, SEED, &path).unwrap();
    assert_eq!(summary.messages, 2 * STEPS);
    let msgs = messages(&path);
    let scenes: Vec<&Value> = msgs
        .iter()
        .filter(|m| m.0 == SCENE_TOPIC)
        .map(|m| &m.1)
        .collect();
    let states: Vec<&Value> = msgs
        .iter()
        .filter(|m| m.0 == STATE_TOPIC)
        .map(|m| &m.1)
        .collect();
    assert_eq!((scenes.len(), states.len()), (STEPS, STEPS));

    // Replay the recorded actions from the same seed: the scene holds the
    // env's own poses.
    let model = EnvModel::build(&config, n).unwrap();
    let mut env = Env::new(model.clone(), SEED, 0).unwrap();
    let mut obs = vec![0.0f32; model.obs_dim()];
    env.reset(&mut obs).unwrap();
    let cube = model.model.body("cube").unwrap();
    for (scene, state) in scenes.iter().zip(&states) {
        let ids: Vec<&str> = scene["entities"]
            .as_array()
            .unwrap()
            .iter()
            .map(|e| e["id"].as_str().unwrap())
            .collect();
        let mut want: Vec<String> = (0..4)
            .flat_map(|i| [finger_entity(i), fingertip_entity(i)])
            .collect();
        want.extend((0..4).map(base_entity));
        want.extend([PALM_ENTITY.to_string(), CUBE_ENTITY.to_string()]);
        assert_eq!(ids, want);
        for i in 0..4 {
            // N + 1 rigid pieces per finger, each a box and two rounded edges.
            let f = entity(scene, &finger_entity(i));
            assert_eq!(
                (count(f, "cubes"), count(f, "cylinders")),
                (n + 1, 2 * (n + 1))
            );
            let core = &f["cubes"][0];
            let width = core["size"]["x"].as_f64().unwrap() + core["size"]["y"].as_f64().unwrap();
            assert!((width - 0.023).abs() < 1e-12, "section width {width}");
            assert!((core["size"]["y"].as_f64().unwrap() - 0.017).abs() < 1e-12);
            let tip = entity(scene, &fingertip_entity(i));
            assert_eq!(count(tip, "spheres"), 1);
            assert!((tip["spheres"][0]["size"]["x"].as_f64().unwrap() - 0.03).abs() < 1e-12);
            assert_eq!(count(entity(scene, &base_entity(i)), "cubes"), 1);
        }
        let palm = &entity(scene, PALM_ENTITY)["cylinders"][0];
        assert!((palm["size"]["x"].as_f64().unwrap() - 0.04).abs() < 1e-12);
        let cube_box = &entity(scene, CUBE_ENTITY)["cubes"][0];
        assert!((cube_box["size"]["x"].as_f64().unwrap() - 0.05).abs() < 1e-12);

        let action: Vec<f32> = numbers(&state["action"])
            .iter()
            .map(|&a| a as f32)
            .collect();
        assert_eq!(action.len(), 8);
        env.step_held(&action, &mut obs);
        env.sync_derived().unwrap();
        let data = env.data();
        let (pos, quat) = (data.body_xpos(cube), data.body_xquat(cube));
        assert_close(&position(cube_box), &pos, 0.0, "scene cube position");
        assert_close(&quat_wxyz(cube_box), &quat, 0.0, "scene cube orientation");
        let hand = &state["hand"];
        assert_close(
            &numbers(&hand["cube_pos_m"]),
            &pos,
            0.0,
            "state cube position",
        );
        assert_close(
            &numbers(&hand["cube_quat_wxyz"]),
            &quat,
            0.0,
            "state cube quat",
        );
        let yaw = hand["cube_yaw_unwrapped_rad"].as_f64().unwrap();
        assert_eq!(yaw, env.goal().turn.yaw_unwrapped_rad);
        let points = hand["finger_points_m"].as_array().unwrap();
        assert_eq!(points.len(), 4);
        let flat: Vec<f64> = points
            .iter()
            .flat_map(|f| f.as_array().unwrap().iter().flat_map(numbers))
            .collect();
        let want: Vec<f64> = env.points_m().iter().flatten().copied().collect();
        assert_close(&flat, &want, 0.0, "finger points");
        for i in 0..4 {
            // Each finger's first piece starts at its base body, and the
            // section's z axis runs along the piece.
            let base = model.model.body(&format!("f{i}_base")).unwrap();
            let core = &entity(scene, &finger_entity(i))["cubes"][0];
            let q = quat_wxyz(core);
            let (w, x, y, z) = (q[0], q[1], q[2], q[3]);
            let axis = [
                2.0 * (x * z + w * y),
                2.0 * (y * z - w * x),
                1.0 - 2.0 * (x * x + y * y),
            ];
            let len = core["size"]["z"].as_f64().unwrap();
            let centre = position(core);
            let start: Vec<f64> = (0..3).map(|k| centre[k] - axis[k] * len / 2.0).collect();
            assert_close(&start, &data.body_xpos(base), 1e-12, "finger root");
            // The last piece ends at MuJoCo's tip site.
            let cores = entity(scene, &finger_entity(i))["cubes"]
                .as_array()
                .unwrap();
            let last = cores.last().unwrap();
            let q = quat_wxyz(last);
            let (w, x, y, z) = (q[0], q[1], q[2], q[3]);
            let axis = [
                2.0 * (x * z + w * y),
                2.0 * (y * z - w * x),
                1.0 - 2.0 * (x * x + y * y),
            ];
            let len = last["size"]["z"].as_f64().unwrap();
            let centre = position(last);
            let end: Vec<f64> = (0..3).map(|k| centre[k] + axis[k] * len / 2.0).collect();
            let site = model.model.site(&format!("f{i}_tip")).unwrap();
            // To the MJCF's 9 significant digits.
            assert_close(&end, &data.site_xpos(site), 1e-9, "finger end");
        }
    }

    // read_recording gives the same hand back.
    let rec = read_recording(&path).unwrap();
    let ep = &rec.episodes[0];
    let last = ep.frames.last().unwrap().hand.as_ref().unwrap();
    assert_eq!(
        last.cube.pos_m.to_vec(),
        env.data().body_xpos(cube).to_vec()
    );
    assert_eq!(last.fingers.len(), 4);
    assert!(last.fingers.iter().all(|f| f.pieces.len() == n + 1));
    assert!(ep.states.iter().all(|s| s.hand.is_some()));
}

#[test]
fn the_hand_exports_at_the_extreme_segment_counts() {
    for n in [1, 23] {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("hand.mcap");
        export(&config(2), &mut random_actor(1), n, 1, 1, &path).unwrap();
        let rec = read_recording(&path).unwrap();
        let hand = rec.episodes[0].frames[0].hand.as_ref().unwrap();
        assert!(
            hand.fingers.iter().all(|f| f.pieces.len() == n + 1),
            "N={n}"
        );
        // The pieces keep their rest lengths (10 cm in all) and meet to
        // within what the neutral axis' 6 mm offset opens at a bent hinge
        // (0.7 mm at N=1 after two random steps: one hinge takes the bend).
        for f in &hand.fingers {
            let dist = |a: [f64; 3], b: [f64; 3]| {
                (0..3).map(|k| (b[k] - a[k]).powi(2)).sum::<f64>().sqrt()
            };
            let length: f64 = f.pieces.iter().map(|p| dist(p.from_m, p.to_m)).sum();
            assert!(
                (length - 0.1).abs() < 1e-12,
                "N={n}: finger length {length}"
            );
            let gap = f
                .pieces
                .windows(2)
                .map(|w| dist(w[0].to_m, w[1].from_m))
                .fold(0.0, f64::max);
            assert!(gap < 2e-3, "N={n}: pieces part by {gap} m");
        }
    }
}

/// Pixels of colour `rgb` in columns `cols` below the title: (count,
/// bounding box width, height).
fn colour_box(rgb: &[u8], cols: std::ops::Range<u32>, colour: [u8; 3]) -> (usize, u32, u32) {
    let (w, h) = FRAME_SIZE_PX;
    let (mut n, mut lo, mut hi) = (0, (u32::MAX, u32::MAX), (0, 0));
    for y in FRAME_TITLE_PX..h {
        for x in cols.clone() {
            let i = 3 * (y * w + x) as usize;
            if rgb[i..i + 3] == colour {
                n += 1;
                lo = (lo.0.min(x), lo.1.min(y));
                hi = (hi.0.max(x), hi.1.max(y));
            }
        }
    }
    if n == 0 {
        return (0, 0, 0);
    }
    (n, hi.0 - lo.0 + 1, hi.1 - lo.1 + 1)
}

fn out_dir(tmp: &Path) -> PathBuf {
    match std::env::var_os("RECORD_RENDER_OUT") {
        Some(dir) => PathBuf::from(dir).join("in_hand_manipulation"),
        None => tmp.join("png"),
    }
}

/// `rec` with step `index`'s cube turned flat to `yaw` about world z.
fn with_cube_yaw(rec: &Recording, index: usize, yaw_rad: f64) -> Recording {
    let mut rec = rec.clone();
    let hand = rec.episodes[0].frames[index].hand.as_mut().unwrap();
    hand.cube.quat_wxyz = [(yaw_rad / 2.0).cos(), 0.0, 0.0, (yaw_rad / 2.0).sin()];
    rec
}

#[test]
fn the_hand_renders_from_above_and_from_the_side() {
    let tmp = tempfile::tempdir().unwrap();
    let path = tmp.path().join("hand.mcap");
    export(&config(STEPS), &mut random_actor(SEED), 3, 1, SEED, &path).unwrap();
    let rec = read_recording(&path).unwrap();
    let out = out_dir(tmp.path());
    let summary = render_recording(&rec, &out, &RenderOptions::default()).unwrap();
    assert_eq!(summary.frames.len(), 5, "steps 0, 5, 10, 15, 19");
    for f in summary.frames.iter().chain([&summary.filmstrip]) {
        let decoder = png::Decoder::new(std::fs::File::open(f).unwrap());
        let mut reader = decoder.read_info().unwrap();
        let mut buf = vec![0; reader.output_buffer_size()];
        let info = reader.next_frame(&mut buf).unwrap();
        let want = if *f == summary.filmstrip {
            FILMSTRIP_SIZE_PX
        } else {
            FRAME_SIZE_PX
        };
        assert_eq!((info.width, info.height), want, "{}", f.display());
        assert!(buf.chunks(3).any(|p| p == CUBE_RGB), "{}", f.display());
    }

    let top = 0..HAND_VIEW_SPLIT_PX;
    let side = HAND_VIEW_SPLIT_PX..2 * HAND_VIEW_SPLIT_PX;
    let frame = render_frame_rgb(&rec, 0, 0, &[]).unwrap();
    for (cols, view) in [(top.clone(), "top"), (side.clone(), "side")] {
        for (colour, what) in [(CUBE_RGB, "cube"), (FINGER_RGB, "fingers")] {
            let (n, _, _) = colour_box(&frame, cols.clone(), colour);
            assert!(n > 100, "{view} view: {n} pixels of the {what}");
        }
    }

    // Flat, square to the axes: the top view's cube fills its bounding box;
    // turned 45 degrees: a diamond, sqrt 2 wider, filling half of it.
    let square = render_frame_rgb(&with_cube_yaw(&rec, 0, 0.0), 0, 0, &[]).unwrap();
    let diamond = render_frame_rgb(
        &with_cube_yaw(&rec, 0, std::f64::consts::FRAC_PI_4),
        0,
        0,
        &[],
    )
    .unwrap();
    let (n0, w0, h0) = colour_box(&square, top.clone(), CUBE_RGB);
    let (n45, w45, h45) = colour_box(&diamond, top.clone(), CUBE_RGB);
    let fill0 = n0 as f64 / f64::from(w0 * h0);
    let fill45 = n45 as f64 / f64::from(w45 * h45);
    assert!(fill0 > 0.9, "square fills {fill0} of its box ({w0}x{h0})");
    assert!(
        (fill45 - 0.5).abs() < 0.1,
        "diamond fills {fill45} ({w45}x{h45})"
    );
    let widen = f64::from(w45) / f64::from(w0);
    assert!((widen - 2f64.sqrt()).abs() < 0.12, "width {w0} -> {w45}");
    assert!(
        (n45 as f64 / n0 as f64 - 1.0).abs() < 0.15,
        "area {n0} -> {n45}"
    );
    // The side view sees the yaw too (wider), so both views follow the pose.
    let (_, side0, _) = colour_box(&square, side.clone(), CUBE_RGB);
    let (_, side45, _) = colour_box(&diamond, side, CUBE_RGB);
    assert!(side45 > side0, "side view width {side0} -> {side45}");
}
