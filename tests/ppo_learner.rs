//! End-to-end tests of the learner on a synthetic task: it learns, and a
//! checkpoint resumes it exactly (its speed: `benches/ppo_timing.rs`).

use complexity_curriculum::ppo::{
    read_info, CheckpointMeta, Learner, PpoConfig, PpoError, RolloutBuffer, UpdateStats,
};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::path::Path;

/// A contextual bandit: each env shows a random observation, the best
/// action is a fixed linear map of it, reward `-mean((a - target)^2)`, and
/// every step ends its episode.
struct Bandit {
    rng: ChaCha8Rng,
    num_envs: usize,
    obs_dim: usize,
    act_dim: usize,
    weights: Vec<f32>,
    obs: Vec<f32>,
}

impl Bandit {
    fn new(num_envs: usize, obs_dim: usize, act_dim: usize, seed: u64) -> Self {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let weights = (0..obs_dim * act_dim)
            .map(|_| rng.gen_range(-0.8f32..0.8))
            .collect();
        let mut b = Bandit {
            rng,
            num_envs,
            obs_dim,
            act_dim,
            weights,
            obs: Vec::new(),
        };
        b.resample();
        b
    }

    fn resample(&mut self) {
        let n = self.num_envs * self.obs_dim;
        // An offset and scale so the normalizer has something to undo.
        self.obs = (0..n)
            .map(|_| 5.0 + 3.0 * self.rng.gen_range(-1.0f32..1.0))
            .collect();
    }

    fn target(&self, env: usize, j: usize) -> f32 {
        (0..self.obs_dim)
            .map(|k| {
                let x = (self.obs[env * self.obs_dim + k] - 5.0) / 3.0;
                self.weights[j * self.obs_dim + k] * x
            })
            .sum()
    }

    /// Rewards of `actions` (clipped to ±2 as an env would), then new obs.
    fn step(&mut self, actions: &[f32]) -> Vec<f32> {
        let rewards = (0..self.num_envs)
            .map(|e| {
                let se: f32 = (0..self.act_dim)
                    .map(|j| {
                        let a = actions[e * self.act_dim + j].clamp(-2.0, 2.0);
                        (a - self.target(e, j)).powi(2)
                    })
                    .sum();
                -se / self.act_dim as f32
            })
            .collect();
        self.resample();
        rewards
    }
}

/// One rollout in the CleanRL order; returns the mean raw reward.
fn collect(
    learner: &mut Learner,
    task: &mut Bandit,
    buffer: &mut RolloutBuffer,
    prev_dones: &mut Vec<bool>,
) -> Result<f64, PpoError> {
    buffer.clear();
    let mut total = 0.0;
    while !buffer.is_full() {
        let out = learner.act(&task.obs, false)?;
        let rewards = task.step(&out.actions);
        total += rewards.iter().map(|&r| r as f64).sum::<f64>();
        let dones = vec![true; task.num_envs];
        let scaled = learner.scale_rewards(&rewards, &dones);
        buffer.push(
            &out.norm_obs,
            &out.actions,
            &out.log_probs,
            &scaled,
            prev_dones,
            &out.values,
        )?;
        learner.observe_obs(&task.obs);
        *prev_dones = dones;
    }
    let last_values = learner.values(&task.obs)?;
    let c = learner.config().clone();
    buffer.compute_gae(&last_values, prev_dones, c.gamma, c.gae_lambda)?;
    Ok(total / buffer.capacity() as f64)
}

fn small_config() -> PpoConfig {
    PpoConfig {
        num_envs: 8,
        num_steps: 32,
        num_minibatches: 4,
        update_epochs: 4,
        learning_rate: 3e-3,
        anneal_lr: false,
        actor_hidden: vec![32, 32],
        critic_hidden: vec![32, 32],
        ..PpoConfig::default()
    }
}

#[test]
fn learns_a_contextual_bandit() -> Result<(), PpoError> {
    let config = small_config();
    let (od, ad) = (3, 2);
    let mut learner = Learner::new(od, ad, &config, 1)?;
    let mut task = Bandit::new(config.num_envs, od, ad, 2);
    learner.observe_obs(&task.obs);
    let mut buffer = RolloutBuffer::new(config.num_steps, config.num_envs, od, ad);
    let mut prev_dones = vec![false; config.num_envs];
    let updates = 100;
    let mut curve = Vec::new();
    for u in 0..updates {
        curve.push(collect(
            &mut learner,
            &mut task,
            &mut buffer,
            &mut prev_dones,
        )?);
        let stats = learner.update(&buffer, u as f64 / updates as f64)?;
        assert!(stats.policy_loss.is_finite() && stats.value_loss.is_finite());
    }
    let first = curve[0];
    let last: f64 = curve[updates - 10..].iter().sum::<f64>() / 10.0;
    // Random N(0, 1) actions score about -(1 + E[target^2]) ~ -1.2; a
    // policy that tracks the target with a small std scores near 0 (about
    // -0.01 after 100 updates).
    assert!(first < -0.8, "first {first}");
    assert!(last > 0.1 * first, "first {first} last {last}");
    // The deterministic (mean) action is close to the target.
    let out = learner.act(&task.obs, true)?;
    let err: f32 = (0..config.num_envs)
        .flat_map(|e| (0..ad).map(move |j| (e, j)))
        .map(|(e, j)| (out.actions[e * ad + j] - task.target(e, j)).powi(2))
        .sum::<f32>()
        / (config.num_envs * ad) as f32;
    assert!(err < 0.05, "mean squared error of the mean action {err}");
    Ok(())
}

fn weights(l: &Learner) -> Result<Vec<Vec<u32>>, PpoError> {
    Ok(l.policy()
        .params()
        .iter()
        .map(|p| p.values.iter().map(|x| x.to_bits()).collect())
        .collect())
}

fn without_time(mut s: UpdateStats) -> UpdateStats {
    s.learner_time_s = 0.0;
    s.learner_cpu_s = 0.0;
    s
}

#[test]
fn checkpoint_resumes_bit_exactly() -> Result<(), Box<dyn std::error::Error>> {
    let config = PpoConfig {
        num_steps: 8,
        update_epochs: 2,
        target_kl: Some(1.0),
        actor_hidden: vec![16],
        critic_hidden: vec![12, 8],
        ..PpoConfig::default()
    };
    let (od, ad) = (4, 2);
    let mut a = Learner::new(od, ad, &config, 5)?;
    let mut task = Bandit::new(config.num_envs, od, ad, 6);
    let mut buf = RolloutBuffer::new(config.num_steps, config.num_envs, od, ad);
    let mut prev = vec![false; config.num_envs];
    for _ in 0..2 {
        collect(&mut a, &mut task, &mut buf, &mut prev)?;
        a.update(&buf, 0.1)?;
    }
    let dir = tempfile::tempdir()?;
    let path = dir.path().join("sub").join("ckpt.safetensors");
    let mut meta = CheckpointMeta {
        step: 123,
        update: 2,
        stage: 1,
        segments: 4,
        ..CheckpointMeta::default()
    };
    meta.extra.insert("task".into(), "bandit".into());
    a.save(&path, &meta)?;
    // Saving again over it works and leaves no temp files behind.
    a.save(&path, &meta)?;
    let names: Vec<_> = std::fs::read_dir(path.parent().unwrap_or(Path::new(".")))?
        .filter_map(|e| e.ok().map(|e| e.file_name()))
        .collect();
    assert_eq!(names, vec![std::ffi::OsString::from("ckpt.safetensors")]);

    let (mut b, meta_b) = Learner::load(&path, &config, od, ad)?;
    assert_eq!(meta_b, meta);
    assert_eq!(weights(&a)?, weights(&b)?);
    assert_eq!(a.obs_rms(), b.obs_rms());
    assert_eq!(a.reward_scaler(), b.reward_scaler());
    assert_eq!(a.adam(), b.adam());
    assert!(a.adam().step > 0);

    let info = read_info(&path)?;
    assert_eq!((info.obs_dim, info.act_dim), (od, ad));
    assert_eq!(info.critic_hidden, vec![12, 8]);
    assert_eq!(info.meta, meta);

    // Same actions (mean and sampled), same next rollout, same next update.
    assert_eq!(a.act(&task.obs, true)?, b.act(&task.obs, true)?);
    let mut task_b = Bandit::new(config.num_envs, od, ad, 7);
    let mut task_a = Bandit::new(config.num_envs, od, ad, 7);
    let (mut buf_b, mut prev_b) = (buf.clone(), prev.clone());
    let ra = collect(&mut a, &mut task_a, &mut buf, &mut prev)?;
    let rb = collect(&mut b, &mut task_b, &mut buf_b, &mut prev_b)?;
    assert_eq!(ra, rb);
    assert_eq!(buf.advantages(), buf_b.advantages());
    let sa = without_time(a.update(&buf, 0.2)?);
    let sb = without_time(b.update(&buf_b, 0.2)?);
    assert_eq!(format!("{sa:?}"), format!("{sb:?}"));
    assert_eq!(weights(&a)?, weights(&b)?);
    assert_eq!(a.adam(), b.adam());
    Ok(())
}

#[test]
fn checkpoint_is_plain_safetensors_and_checks_shapes() -> Result<(), Box<dyn std::error::Error>> {
    let config = PpoConfig {
        actor_hidden: vec![8],
        critic_hidden: vec![8],
        ..PpoConfig::default()
    };
    let l = Learner::new(5, 3, &config, 0)?;
    let dir = tempfile::tempdir()?;
    let path = dir.path().join("c.safetensors");
    l.save(&path, &CheckpointMeta::default())?;

    let bytes = std::fs::read(&path)?;
    let st = safetensors::SafeTensors::deserialize(&bytes)?;
    // Every tensor name of the format, unchanged since v1.
    let mut names = st.names();
    names.sort();
    let params = [
        "actor.0.bias",
        "actor.0.weight",
        "actor.2.bias",
        "actor.2.weight",
        "critic.0.bias",
        "critic.0.weight",
        "critic.2.bias",
        "critic.2.weight",
        "log_std",
    ];
    let mut want: Vec<String> = params.iter().map(|p| p.to_string()).collect();
    for p in params {
        want.push(format!("adam.m.{p}"));
        want.push(format!("adam.v.{p}"));
    }
    want.extend(
        ["adam.step", "obs_rms.count", "obs_rms.mean", "obs_rms.var"]
            .into_iter()
            .chain(["ret_rms.count", "ret_rms.mean", "ret_rms.var"])
            .map(String::from),
    );
    want.sort();
    assert_eq!(names, want.iter().collect::<Vec<_>>());
    let view = |n: &str| st.tensor(n);
    assert_eq!(view("actor.0.weight")?.shape(), &[8, 5]);
    assert_eq!(view("actor.2.weight")?.shape(), &[3, 8]);
    assert_eq!(view("critic.2.bias")?.shape(), &[1]);
    assert_eq!(view("log_std")?.dtype(), safetensors::Dtype::F32);
    assert_eq!(view("obs_rms.mean")?.dtype(), safetensors::Dtype::F64);
    assert_eq!(view("adam.step")?.dtype(), safetensors::Dtype::I64);
    assert_eq!(view("adam.v.critic.0.weight")?.shape(), &[8, 5]);

    let other = PpoConfig {
        actor_hidden: vec![16],
        ..config.clone()
    };
    let e = Learner::load(&path, &other, 5, 3).map(|_| ()).unwrap_err();
    assert!(
        matches!(
            e,
            PpoError::CheckpointMismatch {
                what: "ppo.actor_hidden",
                ..
            }
        ),
        "{e}"
    );
    let e = Learner::load(&path, &config, 6, 3).map(|_| ()).unwrap_err();
    assert!(
        matches!(
            e,
            PpoError::CheckpointMismatch {
                what: "obs_dim",
                ..
            }
        ),
        "{e}"
    );
    std::fs::write(&path, b"garbage")?;
    let e = Learner::load(&path, &config, 5, 3).map(|_| ()).unwrap_err();
    assert!(matches!(e, PpoError::Checkpoint { .. }), "{e}");
    Ok(())
}
