//! Training runs as a user relies on them: stages, switches, resume, and
//! learning progress. Small budgets, release build.

use complexity_curriculum::config::{Auto, Config};
use complexity_curriculum::curriculum::SwitchRule;
use complexity_curriculum::eval::{evaluate, evaluate_with};
use complexity_curriculum::run::{read_metrics, RunDir, LOCK_FILE};
use complexity_curriculum::task::TaskKind;
use complexity_curriculum::train::{train, TrainOptions, Trainer};
use rand::{Rng, SeedableRng};
use std::sync::atomic::AtomicBool;
use std::sync::Arc;

/// A tiny reaching run: 4 envs x 32 steps per update, fixed 3-stage schedule.
fn tiny_config() -> Config {
    let mut c = Config::default_for(TaskKind::PlanarReach);
    c.ppo.num_envs = 4;
    c.ppo.num_steps = 32;
    c.ppo.num_minibatches = 2;
    c.ppo.update_epochs = 2;
    c.ppo.actor_hidden = vec![16, 16];
    c.ppo.critic_hidden = vec![16, 16];
    c.train.total_steps = 128 * 6;
    c.train.env_threads = 1;
    c.train.checkpoint_every_updates = 1;
    c.train.keep_checkpoints = 100;
    c.curriculum.stages = vec![1, 2, 3];
    c.curriculum.rule = SwitchRule::Fixed {
        stage_fractions: vec![1.0, 1.0, 1.0],
    };
    c.validate().unwrap();
    c
}

fn opts(resume: bool) -> TrainOptions {
    TrainOptions {
        resume,
        progress: false,
        announce: false,
        interrupt: Arc::new(AtomicBool::new(false)),
    }
}

#[test]
fn a_short_curriculum_visits_rising_stages_and_leaves_one_scene_per_stage() {
    let dir = tempfile::tempdir().unwrap();
    let run = RunDir::create(&dir.path().join("run")).unwrap();
    let summary = train(&tiny_config(), &run, &opts(false)).unwrap();
    assert_eq!(summary.steps, 768);
    let rows = read_metrics(&run.metrics_path()).unwrap();
    assert_eq!(rows.len(), 6);
    let segments: Vec<usize> = rows.iter().map(|r| r.segments).collect();
    assert_eq!(
        segments,
        vec![1, 1, 2, 2, 3, 3],
        "stages must rise in order"
    );
    let mut scenes: Vec<String> = std::fs::read_dir(run.mjcf_dir())
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    scenes.sort();
    assert_eq!(
        scenes,
        ["stage-0-n01.xml", "stage-1-n02.xml", "stage-2-n03.xml"]
    );
    let scene = std::fs::read_to_string(run.stage_mjcf_path(2, 3)).unwrap();
    assert!(scene.contains("N = 3 segments per actuator"));
    assert!(
        run.plots_dir()
            .join("training.png")
            .metadata()
            .unwrap()
            .len()
            > 10_000
    );
    assert!(run.config_path().is_file());
}

fn params(t: &Trainer) -> Vec<Vec<f32>> {
    let mut out: Vec<Vec<f32>> = t
        .learner()
        .policy()
        .params()
        .iter()
        .map(|p| p.values.to_vec())
        .collect();
    out.push(
        t.learner()
            .obs_rms()
            .mean
            .iter()
            .map(|&m| m as f32)
            .collect(),
    );
    out
}

#[test]
fn a_stage_switch_keeps_policy_optimizer_and_normalizer() {
    let dir = tempfile::tempdir().unwrap();
    let run = RunDir::create(&dir.path().join("run")).unwrap();
    let mut t = Trainer::new(&tiny_config(), &run, false).unwrap();
    t.run_update().unwrap();
    let before = params(&t);
    let adam_before = t.learner().adam().clone();
    let learner_before: *const _ = t.learner();
    assert_eq!(t.envs().env_model().segments, 1);
    t.advance_stage().unwrap();
    assert_eq!(
        t.envs().env_model().segments,
        2,
        "the envs run on the new scene"
    );
    assert!(
        std::ptr::eq(learner_before, t.learner()),
        "the learner is the same object"
    );
    // The switch itself changes no weight; only the normalizer saw the new
    // reset observations, and it still holds the old statistics plus those.
    let after = params(&t);
    assert_eq!(before[..before.len() - 1], after[..after.len() - 1]);
    assert_eq!(
        &adam_before,
        t.learner().adam(),
        "optimizer state carries over"
    );
    let row = t.run_update().unwrap();
    assert_eq!(row.segments, 2);
    assert_eq!(row.stage, 1);
}

#[test]
fn resume_in_the_middle_of_a_stage_continues_at_the_same_n_step_and_metrics() {
    let dir = tempfile::tempdir().unwrap();
    let run = RunDir::create(&dir.path().join("run")).unwrap();
    let config = tiny_config();
    {
        // Stop in the middle of stage 1 (after update 3 of 6), as Ctrl-C would.
        let interrupted = TrainOptions {
            interrupt: Arc::new(AtomicBool::new(false)),
            ..opts(false)
        };
        let mut t = Trainer::new(&config, &run, interrupted.resume).unwrap();
        for _ in 0..2 {
            t.run_update().unwrap();
        }
        t.advance_stage().unwrap();
        t.run_update().unwrap();
        t.checkpoint().unwrap();
        // One more update after the checkpoint is lost work, as after a kill.
        t.run_update().unwrap();
    }
    let t = Trainer::new(&config, &run, true).unwrap();
    assert_eq!(t.step(), 3 * 128);
    assert_eq!(t.schedule().stage(), 1);
    assert_eq!(t.envs().env_model().segments, 2);
    assert_eq!(t.history().len(), 3, "rows past the checkpoint are dropped");
    drop(t);
    let summary = train(&config, &run, &opts(true)).unwrap();
    assert_eq!(summary.steps, 768);
    let rows = read_metrics(&run.metrics_path()).unwrap();
    let steps: Vec<u64> = rows.iter().map(|r| r.step).collect();
    assert_eq!(
        steps,
        vec![128, 256, 384, 512, 640, 768],
        "no gap, no repeat"
    );
    assert!(
        rows.windows(2).all(|w| w[1].wall_s >= w[0].wall_s),
        "wall time continues"
    );
    assert_eq!(rows.last().unwrap().segments, 3);
}

#[test]
fn a_short_reaching_run_beats_random_actions() {
    // The quick variant: the ramp relaxed so torques follow actions at once.
    let mut c = Config::default_for(TaskKind::PlanarReach);
    c.env.torque_rate_per_s = 20.0;
    // The auto step table covers the SoMoGym ramp only; this is a learning
    // test, so 1 ms (0.21 mm backbone RMS at this ramp) is fine.
    c.physics.physics_dt_s = Auto::Fixed(0.001);
    c.curriculum.enabled = false;
    c.train.segments = 2;
    c.train.total_steps = 64_000;
    c.train.env_threads = 2;
    c.train.checkpoint_every_updates = 100;
    c.validate().unwrap();
    let dir = tempfile::tempdir().unwrap();
    let run = RunDir::create(&dir.path().join("run")).unwrap();
    let mut t = Trainer::new(&c, &run, false).unwrap();
    while !t.finished() {
        t.run_update().unwrap();
    }
    t.checkpoint().unwrap();
    drop(t);
    let mut policy = complexity_curriculum::eval::load_policy(run.root(), None).unwrap();
    let trained = evaluate(&c, &mut policy.learner, 2, 32, 99, 2, true).unwrap();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
    let random = evaluate_with(&c, 2, 32, 99, 2, |obs| {
        Ok((0..obs.len() / 88 * 4)
            .map(|_| rng.gen_range(-1.0..=1.0))
            .collect())
    })
    .unwrap();
    println!(
        "trained: return {:.0}, distance {:.2} cm, success {:.2}; random: return {:.0}, distance {:.2} cm",
        trained.mean_return, trained.mean_final_distance_cm, trained.success_rate, random.mean_return, random.mean_final_distance_cm
    );
    // Measured (seed 0, 64k steps = 20 updates of 32 whole episodes):
    // trained 2038 / 2.34 cm (sampled actions -593 / 2.59 cm) against random
    // -6467 / 6.6 cm; the margins below leave room for platform drift.
    assert!(
        trained.mean_return > random.mean_return + 3000.0,
        "trained {} vs random {}",
        trained.mean_return,
        random.mean_return
    );
    assert!(trained.mean_final_distance_cm < 0.5 * random.mean_final_distance_cm);

    // Sampled actions (as in training) are seeded by the evaluation seed and
    // do better than random ones too.
    let sampled = evaluate(&c, &mut policy.learner, 2, 32, 99, 2, false).unwrap();
    let again = evaluate(&c, &mut policy.learner, 2, 32, 99, 2, false).unwrap();
    println!(
        "sampled: return {:.0}, distance {:.2} cm",
        sampled.mean_return, sampled.mean_final_distance_cm
    );
    assert_eq!(
        sampled, again,
        "the same seed gives the same sampled episodes"
    );
    assert!(trained.deterministic && !sampled.deterministic);
    assert_ne!(sampled.mean_return, trained.mean_return);
    assert!(sampled.mean_return > random.mean_return + 1000.0);
}

#[test]
fn a_run_folder_is_locked_while_training_and_released_after() {
    let dir = tempfile::tempdir().unwrap();
    let run = RunDir::create(&dir.path().join("run")).unwrap();
    let mut config = tiny_config();
    config.train.total_steps = 128;
    let lock = run.root().join(LOCK_FILE);
    let t = Trainer::new(&config, &run, false).unwrap();
    let text = std::fs::read_to_string(&lock).unwrap();
    assert!(
        text.contains(&format!("pid: {}", std::process::id())),
        "{text}"
    );
    // A second trainer on the same folder (as `train --resume` would) is refused.
    let err = Trainer::new(&config, &run, true).err().unwrap();
    assert_eq!(err.exit_code(), 2);
    assert!(err.to_string().contains("in use by process"), "{err}");
    drop(t);
    assert!(!lock.exists(), "dropping the trainer releases the lock");
    let summary = train(&config, &run, &opts(false)).unwrap();
    assert_eq!(summary.steps, 128);
    assert!(!lock.exists(), "a finished run leaves no lock");
}

#[test]
fn resume_with_a_damaged_newest_checkpoint_continues_from_the_one_before() {
    let dir = tempfile::tempdir().unwrap();
    let run = RunDir::create(&dir.path().join("run")).unwrap();
    let mut config = tiny_config();
    config.train.total_steps = 128 * 3;
    train(&config, &run, &opts(false)).unwrap();
    let newest = run.checkpoint_path(3);
    let bytes = std::fs::read(&newest).unwrap();
    std::fs::write(&newest, &bytes[..bytes.len() / 2]).unwrap();
    let t = Trainer::new(&config, &run, true).unwrap();
    assert_eq!(t.resumed_from(), Some(run.checkpoint_path(2).as_path()));
    assert_eq!(t.step(), 2 * 128);
    assert_eq!(t.updates(), 2);
    assert_eq!(t.history().len(), 2, "metrics past update 2 are dropped");
    drop(t);
    let summary = train(&config, &run, &opts(true)).unwrap();
    assert_eq!(summary.steps, 3 * 128);
    let steps: Vec<u64> = read_metrics(&run.metrics_path())
        .unwrap()
        .iter()
        .map(|r| r.step)
        .collect();
    assert_eq!(steps, vec![128, 256, 384], "update 3 redone once");
    // The damaged file was replaced by the redone update's checkpoint.
    let t = Trainer::new(&config, &run, true).unwrap();
    assert_eq!(t.resumed_from(), Some(newest.as_path()));
}

#[test]
fn resume_with_a_missing_or_damaged_field_in_the_newest_checkpoint_continues_from_the_one_before() {
    use complexity_curriculum::ppo::Learner;
    let config = {
        let mut c = tiny_config();
        c.train.total_steps = 128 * 3;
        c
    };
    let obs_dim = config.task.layout().dim();
    // The newest checkpoint loads as a learner, but its bookkeeping is
    // missing a field or holds one that is not a number: the state it
    // would resume to is unknown, as with a damaged file.
    for (field, value) in [
        ("stage_start_step", None),
        ("wall_s", Some("1.5e")),
        ("divergences", Some("-3")),
        ("eval_wall_s", Some("NaN")),
    ] {
        let dir = tempfile::tempdir().unwrap();
        let run = RunDir::create(&dir.path().join("run")).unwrap();
        train(&config, &run, &opts(false)).unwrap();
        let newest = run.checkpoint_path(3);
        let (learner, mut meta) =
            Learner::load(&newest, &config.ppo, obs_dim, config.act_dim()).unwrap();
        match value {
            None => {
                assert!(meta.extra.remove(field).is_some(), "{field} is written");
            }
            Some(v) => {
                meta.extra.insert(field.into(), v.into());
            }
        }
        learner.save(&newest, &meta).unwrap();
        let t = Trainer::new(&config, &run, true).unwrap();
        assert_eq!(
            t.resumed_from(),
            Some(run.checkpoint_path(2).as_path()),
            "{field} = {value:?}"
        );
        assert_eq!(t.step(), 2 * 128, "{field} = {value:?}");
    }
}

#[test]
fn a_run_folder_with_the_gone_rollout_keys_resumes() {
    // The rollout modes are gone (issue 29); a run folder written with
    // them, in the `rollout:` section or in its older place under `ppo:`,
    // resumes, ignoring them.
    for form in ["section", "under ppo"] {
        let dir = tempfile::tempdir().unwrap();
        let run = RunDir::create(&dir.path().join("run")).unwrap();
        let mut config = tiny_config();
        config.train.total_steps = 128 * 2;
        train(&config, &run, &opts(false)).unwrap();
        let new_form = std::fs::read_to_string(run.config_path()).unwrap();
        let mut yaml: serde_yaml::Value = serde_yaml::from_str(&new_form).unwrap();
        let map = yaml.as_mapping_mut().unwrap();
        if form == "section" {
            let mut rollout = serde_yaml::Mapping::new();
            rollout.insert("mode".into(), "overlap".into());
            rollout.insert("overlap_decoupled".into(), true.into());
            map.insert("rollout".into(), rollout.into());
        } else {
            let ppo = map.get_mut("ppo").unwrap().as_mapping_mut().unwrap();
            ppo.insert("rollout_workers".into(), false.into());
            ppo.insert("overlap".into(), true.into());
            ppo.insert("overlap_decoupled".into(), true.into());
        }
        std::fs::write(run.config_path(), serde_yaml::to_string(&yaml).unwrap()).unwrap();
        let old = Config::load_run(&run.config_path()).unwrap();
        assert_eq!(old, config, "{form}: reads as the same config");
        let mut longer = old.clone();
        longer.train.total_steps = 128 * 3;
        let summary = train(&longer, &run, &opts(true)).unwrap();
        assert_eq!(summary.steps, 3 * 128, "{form}");
    }
}
