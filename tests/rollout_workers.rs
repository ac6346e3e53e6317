//! The rollout workers as a user relies on them: one env thread is exactly
//! the PPO loop written out with the public pieces, a run is deterministic
//! for a seed and the same for any thread count, and a run stopped by
//! Ctrl-C resumes cleanly.

use complexity_curriculum::config::Config;
use complexity_curriculum::env::{EnvModel, VecEnv};
use complexity_curriculum::ppo::{ActionNoise, ActorSnapshot, Learner, RolloutBuffer};
use complexity_curriculum::run::{read_metrics, MetricsRow, RunDir};
use complexity_curriculum::task::TaskKind;
use complexity_curriculum::train::{env_seed, train, TrainOptions, Trainer};
use std::sync::atomic::AtomicBool;
use std::sync::Arc;

/// Env steps per update of [`config`].
const BATCH: u64 = 12 * 24;

/// Reaching at N=2, 12 envs x 24 steps per update, small nets (whose
/// products on 12 rows a blocked matmul would take).
fn config(threads: usize) -> Config {
    let mut c = Config::default_for(TaskKind::PlanarReach);
    c.ppo.num_envs = 12;
    c.ppo.num_steps = 24;
    c.ppo.num_minibatches = 2;
    c.ppo.update_epochs = 2;
    c.ppo.actor_hidden = vec![16, 16];
    c.ppo.critic_hidden = vec![16, 16];
    c.curriculum.enabled = false;
    c.train.segments = 2;
    c.train.seed = 3;
    c.train.env_threads = threads;
    c.train.total_steps = BATCH * 5;
    c.train.checkpoint_every_updates = 1;
    c.validate().unwrap();
    c
}

fn params(learner: &Learner) -> Vec<Vec<f32>> {
    let mut out: Vec<Vec<f32>> = learner
        .policy()
        .params()
        .iter()
        .map(|p| p.values.to_vec())
        .collect();
    out.push(learner.obs_rms().mean.iter().map(|&m| m as f32).collect());
    out
}

/// The columns that do not depend on the clock, as bits (NaN == NaN).
fn learning_columns(r: &MetricsRow) -> Vec<u64> {
    [
        r.step as f64,
        r.episodes as f64,
        r.mean_return,
        r.success_rate,
        r.mean_final_distance_cm,
        r.policy_loss,
        r.value_loss,
        r.entropy,
        r.approx_kl,
        r.clip_frac,
        r.explained_variance,
    ]
    .iter()
    .map(|x| x.to_bits())
    .collect()
}

/// `(params, rows)` after training `updates` updates in a fresh folder.
fn run_trainer(c: &Config, updates: usize) -> (Vec<Vec<f32>>, Vec<Vec<u64>>) {
    let dir = tempfile::tempdir().unwrap();
    let run = RunDir::create(&dir.path().join("run")).unwrap();
    let mut t = Trainer::new(c, &run, false).unwrap();
    let rows: Vec<Vec<u64>> = (0..updates)
        .map(|_| learning_columns(&t.run_update().unwrap()))
        .collect();
    (params(t.learner()), rows)
}

/// The PPO loop of `ppo`'s module docs, written out with the public pieces:
/// each rollout acts with a snapshot of the learner taken at its start and
/// samples env i's actions from its own stream.
fn reference_loop(c: &Config, updates: usize) -> Vec<Vec<f32>> {
    let ppo = &c.ppo;
    let (n, od, ad) = (ppo.num_envs, 88, 4);
    let mut learner = Learner::new(od, ad, ppo, c.train.seed).unwrap();
    let model = EnvModel::build(c, c.train.segments).unwrap();
    let mut vec = VecEnv::new(model, n, 1, env_seed(c.train.seed, 0, 0)).unwrap();
    vec.reset().unwrap();
    learner.observe_obs(vec.obs());
    let mut buffer = RolloutBuffer::new(ppo.num_steps, n, od, ad);
    let mut prev_dones = vec![true; n];
    let total_updates = c.train.total_steps.div_ceil(ppo.batch_size() as u64);
    for update in 0..updates {
        let actor = ActorSnapshot::of(&learner, update as u64).unwrap();
        let mut noise = ActionNoise::for_rollout(c.train.seed, update as u64, 0..n)
            .with_hold(ppo.noise_hold_steps);
        buffer.clear();
        for _ in 0..ppo.num_steps {
            let act = actor.act(vec.obs(), Some(&mut noise)).unwrap();
            let infos = vec.step(&act.actions).unwrap().to_vec();
            let rewards: Vec<f32> = infos.iter().map(|i| i.reward as f32).collect();
            let dones: Vec<bool> = infos.iter().map(|i| i.done()).collect();
            for i in (0..n).filter(|&i| dones[i]) {
                noise.episode_ended(i);
            }
            let mut scaled = learner.scale_rewards(&rewards, &dones);
            // Episodes the time limit cut bootstrap from their last value.
            let cut: Vec<usize> = (0..n)
                .filter(|&i| infos[i].truncated && !infos[i].diverged)
                .collect();
            if !cut.is_empty() {
                let rows: Vec<f32> = cut
                    .iter()
                    .flat_map(|&i| vec.final_obs()[i * od..(i + 1) * od].to_vec())
                    .collect();
                for (&i, v) in cut.iter().zip(actor.values(&rows).unwrap()) {
                    scaled[i] += ppo.gamma as f32 * v;
                }
            }
            buffer
                .push(
                    &act.norm_obs,
                    &act.actions,
                    &act.log_probs,
                    &scaled,
                    &prev_dones,
                    &act.values,
                )
                .unwrap();
            prev_dones = dones;
            learner.observe_obs(vec.obs());
        }
        let last = actor.values(vec.obs()).unwrap();
        buffer
            .compute_gae(&last, &prev_dones, ppo.gamma, ppo.gae_lambda)
            .unwrap();
        learner
            .update(&buffer, update as f64 / total_updates as f64)
            .unwrap();
    }
    params(&learner)
}

#[test]
fn one_env_thread_is_exactly_the_ppo_loop() {
    // Episodes of 100 steps end inside the third rollout, so the time-limit
    // bootstrap is part of what is compared.
    let c = config(1);
    let (trained, _) = run_trainer(&c, 5);
    assert!(trained == reference_loop(&c, 5), "bit for bit");
}

#[test]
fn held_exploration_noise_is_the_loop_with_held_draws_for_any_thread_count() {
    // A hold of 7 steps over 24-step rollouts and 100-step episodes: holds
    // cut by a rollout's start and by an episode's end are both compared.
    let mut c = config(1);
    c.ppo.noise_hold_steps = 7;
    let (held, _) = run_trainer(&c, 5);
    assert!(held == reference_loop(&c, 5), "bit for bit");
    assert!(
        held != run_trainer(&config(1), 5).0,
        "the hold changes the run"
    );
    c.train.env_threads = 3;
    assert!(
        held == run_trainer(&c, 5).0,
        "3 env threads train what 1 does"
    );
}

#[test]
fn a_run_is_deterministic_for_a_seed_and_the_same_for_any_thread_count() {
    let two = run_trainer(&config(2), 5);
    // Compared without printing: a mismatch would dump every weight.
    assert!(two == run_trainer(&config(2), 5), "same seed, same run");
    assert!(
        two.1.iter().any(|r| f64::from_bits(r[1]) > 0.0),
        "episodes ended"
    );
    // One worker with all 12 envs, three of 4, four of 3, and two of 6.
    for threads in [1, 3, 4] {
        assert!(
            two == run_trainer(&config(threads), 5),
            "{threads} env threads train what 2 do"
        );
    }
    let mut other_seed = config(2);
    other_seed.train.seed = 4;
    assert!(two.0 != run_trainer(&other_seed, 5).0, "the seed matters");
}

#[test]
fn a_run_stops_on_ctrl_c_and_resumes_with_no_gap_and_no_repeat() {
    let c = config(2);
    let dir = tempfile::tempdir().unwrap();
    let run = RunDir::create(&dir.path().join("run")).unwrap();
    // Ctrl-C before the first update ends: it finishes that update,
    // checkpoints and stops.
    let interrupted = TrainOptions {
        resume: false,
        progress: false,
        announce: false,
        interrupt: Arc::new(AtomicBool::new(true)),
    };
    let summary = train(&c, &run, &interrupted).unwrap();
    assert!(summary.interrupted);
    assert_eq!(summary.steps, BATCH);

    let resumed = Trainer::new(&c, &run, true).unwrap();
    assert_eq!(resumed.step(), BATCH);
    drop(resumed);

    let opts = TrainOptions {
        resume: true,
        progress: false,
        announce: false,
        interrupt: Arc::new(AtomicBool::new(false)),
    };
    let summary = train(&c, &run, &opts).unwrap();
    assert!(!summary.interrupted);
    let steps: Vec<u64> = read_metrics(&run.metrics_path())
        .unwrap()
        .iter()
        .map(|r| r.step)
        .collect();
    let want: Vec<u64> = (1..=5).map(|u| u * BATCH).collect();
    assert_eq!(steps, want, "no gap, no repeat");
}
