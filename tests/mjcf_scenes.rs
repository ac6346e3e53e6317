//! The committed scenes are what the generator writes, and every one loads,
//! has the named objects and stays finite under random actions.

use complexity_curriculum::config::Config;
use complexity_curriculum::mujoco::{Data, Model};
use complexity_curriculum::scene::{scene_file_name, scene_xml, COMMITTED_SEGMENTS};
use complexity_curriculum::task::TaskKind;
use rand::{Rng, SeedableRng};
use std::path::Path;
use std::sync::Arc;

fn committed(task: TaskKind, n: usize) -> String {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("mjcf")
        .join(scene_file_name(task, n));
    std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

#[test]
fn committed_scenes_match_the_generator() {
    for task in TaskKind::ALL {
        let config = Config::default_for(task);
        for n in COMMITTED_SEGMENTS {
            let fresh = scene_xml(&config, n).unwrap();
            assert!(
                fresh == committed(task, n),
                "mjcf/{} is stale: regenerate with `cargo run --release -- mjcf --out mjcf`",
                scene_file_name(task, n)
            );
        }
    }
}

#[test]
fn every_committed_scene_loads_with_its_named_objects() {
    for task in TaskKind::PLANAR {
        for n in COMMITTED_SEGMENTS {
            let model = Model::from_xml(&committed(task, n)).unwrap();
            assert_eq!(model.hinge_joints().len(), 4 * n, "{task} N={n}");
            for a in 0..4 {
                model.actuator(&format!("act{a}")).unwrap();
                model.tendon(&format!("act{a}")).unwrap();
            }
            model.site("tip").unwrap();
            model.site("target").unwrap();
            if task == TaskKind::BlockPush {
                model.body("block").unwrap();
            } else {
                assert!(model.body("block").is_err());
            }
        }
    }
}

#[test]
fn three_seconds_of_random_actions_stay_finite_at_every_n() {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
    for task in TaskKind::PLANAR {
        for n in COMMITTED_SEGMENTS {
            let model = Arc::new(Model::from_xml(&committed(task, n)).unwrap());
            let max = model
                .actuator_ctrlrange(model.actuator("act0").unwrap())
                .unwrap()
                .1;
            let mut data = Data::new(model.clone()).unwrap();
            let steps_per_action = (0.01 / model.timestep_s()).round() as usize;
            let actions = (3.0 / 0.01) as usize;
            for _ in 0..actions {
                for c in data.ctrl_mut() {
                    *c = rng.gen_range(-max..=max);
                }
                data.step_n(steps_per_action).unwrap();
            }
            assert!(
                !data.warnings().diverged(),
                "{task} N={n}: {:?}",
                data.warnings()
            );
            assert!(data.qpos().iter().chain(data.qvel()).all(|x| x.is_finite()));
            assert!((data.time_s() - 3.0).abs() < 1e-6);
        }
    }
}

#[test]
fn scenes_with_a_skin_collide_only_through_their_pairs_in_any_mujoco() {
    // MuJoCo 3.0 removed `collision="predefined"` (today's MuJoCo refuses
    // the file): a scene that collides through pairs says so by giving
    // every geom zero bit masks, and the model skips 2.2's broadphase.
    for task in [
        TaskKind::BlockPush,
        TaskKind::PlanarReachObstacle,
        TaskKind::InHandManipulation,
    ] {
        for n in COMMITTED_SEGMENTS {
            let xml = committed(task, n);
            assert!(!xml.contains("collision="), "{task} N={n}");
            assert!(xml.contains("<pair"), "{task} N={n}");
            for line in xml.lines().filter(|l| l.contains("<geom")) {
                let masks_zero = !line.contains("contype=") || line.contains("contype=\"0\"");
                let affinity_zero =
                    !line.contains("conaffinity=") || line.contains("conaffinity=\"0\"");
                assert!(masks_zero && affinity_zero, "{task} N={n}: {line}");
            }
            let model = Model::from_xml(&xml).unwrap();
            assert_eq!(model.collision_mode(), 1, "{task} N={n}: pairs only");
        }
    }
    // A scene whose geoms collide dynamically keeps MuJoCo's default mode.
    let dynamic = Model::from_xml(
        r#"<mujoco><worldbody><geom type="plane" size="1 1 1"/>
           <body pos="0 0 1"><freejoint/><geom type="sphere" size="0.1"/></body>
           </worldbody></mujoco>"#,
    )
    .unwrap();
    assert_eq!(dynamic.collision_mode(), 0);
}

#[test]
fn every_committed_hand_scene_loads_with_its_named_objects() {
    for n in COMMITTED_SEGMENTS {
        let model = Model::from_xml(&committed(TaskKind::InHandManipulation, n)).unwrap();
        // Four fingers, each with a bend and a side hinge per segment.
        assert_eq!(model.hinge_joints().len(), 4 * 2 * n, "N={n}");
        assert_eq!(model.nu(), 8, "N={n}");
        for i in 0..4 {
            for motor in [format!("f{i}_act0"), format!("f{i}_act0_side")] {
                model.actuator(&motor).unwrap();
                model.tendon(&motor).unwrap();
            }
            model.site(&format!("f{i}_tip")).unwrap();
            model.body(&format!("f{i}_base")).unwrap();
            model.geom(&format!("f{i}_fingertip")).unwrap();
            model.geom(&format!("f{i}_skin31")).unwrap();
            assert!(model.geom(&format!("f{i}_skin32")).is_err());
        }
        model.joint("cube").unwrap();
        model.geom("palm").unwrap();
        assert!(model.site("target").is_err());
    }
}
