//! Rollouts collected by workers that each own a chunk of the envs and a
//! frozen copy of the policy, stepping act -> env for the whole rollout with
//! no barrier between them (the synchronous path joins the env threads at
//! every step and runs inference on the main thread in between).
//!
//! What each worker touches per step: its envs, its own snapshot and its
//! own output arrays; per update: one copy of the weights and observation
//! statistics into its snapshot. The main thread then replays the rollout in
//! step order through the learner's normalizers (observation statistics,
//! reward scaling), so those follow the same sequence of updates as in the
//! synchronous path, and a run is deterministic for a seed and thread count.

use super::episodes::EpisodeTally;
use crate::env::{ChunkWorker, EnvChunk, EnvTiming, EpisodeStats};
use crate::error::{Error, Result};
use crate::ppo::{ActorSnapshot, Learner, RolloutBuffer};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use std::time::Instant;

/// Where one worker's time went, s, summed over rollouts.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct WorkerTiming {
    /// Physics and observation of the worker's envs.
    pub env: EnvTiming,
    /// Policy inference (acting and bootstrap values) on the snapshot.
    pub inference_s: f64,
    /// Everything else the worker did (copying rows, bookkeeping).
    pub other_s: f64,
    /// CPU time of the worker's thread while collecting: its core work,
    /// which the wall-clock parts overstate when threads share a core.
    pub cpu_s: f64,
    /// Wall time of the collections it took part in; the part not spent
    /// busy is waiting (for the slowest worker or for the learner).
    pub wall_s: f64,
}

impl WorkerTiming {
    /// Time the worker was busy, s.
    pub fn busy_s(&self) -> f64 {
        self.env.physics_s + self.env.observe_s + self.inference_s + self.other_s
    }
}

/// One worker: a snapshot of the policy and the rows it collects, laid out
/// step-major over its own envs (`[step][env in chunk][...]`).
pub(crate) struct RolloutWorker {
    snapshot: ActorSnapshot,
    rng: ChaCha8Rng,
    num_steps: usize,
    envs: usize,
    obs_dim: usize,
    act_dim: usize,
    norm_obs: Vec<f32>,
    next_obs: Vec<f32>,
    actions: Vec<f32>,
    log_probs: Vec<f32>,
    values: Vec<f32>,
    rewards: Vec<f32>,
    dones: Vec<bool>,
    prev_dones: Vec<bool>,
    cut_values: Vec<f32>,
    last_values: Vec<f32>,
    /// Whether the previous step ended each env's episode (carried over
    /// rollouts, as the trainer's `prev_dones`).
    episode_starts: Vec<bool>,
    episodes: Vec<EpisodeStats>,
    timing: WorkerTiming,
    /// Run at the lowest priority (overlap: the learner runs meanwhile).
    low_priority: bool,
}

thread_local! {
    /// Whether this thread already runs at the lowest priority.
    static YIELDS_TO_LEARNER: std::cell::Cell<bool> = const { std::cell::Cell::new(false) };
}

/// Puts the calling thread at the lowest CPU priority (once): with
/// `ppo.overlap` the learner and the workers run at the same time, and the
/// learner, one thread, is the critical path at low N, so it gets a core
/// whenever it wants one while the workers take every cycle left. A
/// refusal (no such right on this system) only costs speed, so it is
/// ignored.
fn yield_to_learner() {
    YIELDS_TO_LEARNER.with(|done| {
        if !done.get() {
            let _ =
                thread_priority::set_current_thread_priority(thread_priority::ThreadPriority::Min);
            done.set(true);
        }
    });
}

/// The seed of worker `worker`'s action sampling in rollout `rollout`: a
/// resumed run draws what an uninterrupted one would have.
fn worker_rng(seed: u64, rollout: u64, worker: usize) -> ChaCha8Rng {
    let mut rng = ChaCha8Rng::seed_from_u64(seed ^ 0x5EED_A11C_E000_0000);
    rng.set_stream((rollout << 16) | worker as u64);
    rng
}

impl RolloutWorker {
    /// A worker for `envs` envs, acting with a copy of `learner`.
    pub(crate) fn new(
        learner: &Learner,
        envs: usize,
        num_steps: usize,
        low_priority: bool,
    ) -> Result<Self> {
        let (od, ad) = (learner.obs_dim(), learner.act_dim());
        let rows = num_steps * envs;
        Ok(RolloutWorker {
            snapshot: ActorSnapshot::of(learner, 0)?,
            rng: worker_rng(0, 0, 0),
            num_steps,
            envs,
            obs_dim: od,
            act_dim: ad,
            norm_obs: vec![0.0; rows * od],
            next_obs: vec![0.0; rows * od],
            actions: vec![0.0; rows * ad],
            log_probs: vec![0.0; rows],
            values: vec![0.0; rows],
            rewards: vec![0.0; rows],
            dones: vec![false; rows],
            prev_dones: vec![false; rows],
            cut_values: vec![0.0; rows],
            last_values: vec![0.0; envs],
            episode_starts: vec![true; envs],
            episodes: Vec::new(),
            timing: WorkerTiming::default(),
            low_priority,
        })
    }

    /// Prepares rollout `rollout`: the learner's current weights and
    /// statistics, and the sampling seed of this rollout and worker.
    pub(crate) fn begin(
        &mut self,
        learner: &Learner,
        seed: u64,
        rollout: u64,
        worker: usize,
    ) -> Result<()> {
        self.snapshot.refresh(learner, rollout)?;
        self.rng = worker_rng(seed, rollout, worker);
        Ok(())
    }

    /// Marks every env as starting an episode (new envs after a switch).
    pub(crate) fn restart_episodes(&mut self) {
        self.episode_starts.iter_mut().for_each(|s| *s = true);
    }

    /// Time spent so far.
    pub(crate) fn timing(&self) -> WorkerTiming {
        self.timing
    }

    fn collect(&mut self, chunk: EnvChunk<'_>) -> Result<()> {
        if self.low_priority {
            yield_to_learner();
        }
        let start = Instant::now();
        let cpu = cpu_time::ThreadTime::now();
        let (n, od, ad) = (self.envs, self.obs_dim, self.act_dim);
        if chunk.envs.len() != n {
            return Err(Error::Internal(format!(
                "worker built for {n} envs got a chunk of {}",
                chunk.envs.len()
            )));
        }
        self.episodes.clear();
        let mut inference_s = 0.0;
        let mut cut_rows: Vec<f32> = Vec::new();
        let mut cut_envs: Vec<usize> = Vec::new();
        for t in 0..self.num_steps {
            let rows = t * n..(t + 1) * n;
            let ti = Instant::now();
            let out = self.snapshot.act(chunk.obs, Some(&mut self.rng))?;
            inference_s += ti.elapsed().as_secs_f64();
            self.norm_obs[rows.start * od..rows.end * od].copy_from_slice(&out.norm_obs);
            self.actions[rows.start * ad..rows.end * ad].copy_from_slice(&out.actions);
            self.log_probs[rows.clone()].copy_from_slice(&out.log_probs);
            self.values[rows.clone()].copy_from_slice(&out.values);
            self.prev_dones[rows.clone()].copy_from_slice(&self.episode_starts);
            cut_rows.clear();
            cut_envs.clear();
            for (i, env) in chunk.envs.iter_mut().enumerate() {
                let obs = &mut chunk.obs[i * od..(i + 1) * od];
                let final_obs = &mut chunk.final_obs[i * od..(i + 1) * od];
                let info = env.step(&out.actions[i * ad..(i + 1) * ad], obs, final_obs)?;
                let r = rows.start + i;
                self.rewards[r] = info.reward as f32;
                self.dones[r] = info.done();
                self.cut_values[r] = 0.0;
                self.episode_starts[i] = info.done();
                if info.truncated && !info.diverged {
                    // A time-limit cut is not terminal: bootstrap below.
                    cut_rows.extend_from_slice(final_obs);
                    cut_envs.push(i);
                }
                if let Some(e) = info.episode {
                    self.episodes.push(e);
                }
            }
            if !cut_envs.is_empty() {
                let ti = Instant::now();
                let v = self.snapshot.values(&cut_rows)?;
                inference_s += ti.elapsed().as_secs_f64();
                for (&i, v) in cut_envs.iter().zip(v) {
                    self.cut_values[rows.start + i] = v;
                }
            }
            self.next_obs[rows.start * od..rows.end * od].copy_from_slice(chunk.obs);
        }
        let ti = Instant::now();
        self.last_values = self.snapshot.values(chunk.obs)?;
        inference_s += ti.elapsed().as_secs_f64();
        let mut env = EnvTiming::default();
        for e in chunk.envs.iter_mut() {
            env.add(e.take_timing());
        }
        let busy = start.elapsed().as_secs_f64();
        self.timing.cpu_s += cpu.elapsed().as_secs_f64();
        self.timing.env.add(env);
        self.timing.inference_s += inference_s;
        self.timing.other_s += (busy - inference_s - env.physics_s - env.observe_s).max(0.0);
        Ok(())
    }

    /// Adds the wall time of a collection this worker took part in.
    pub(crate) fn add_wall(&mut self, wall_s: f64) {
        self.timing.wall_s += wall_s;
    }
}

impl ChunkWorker for RolloutWorker {
    fn run(&mut self, chunk: EnvChunk<'_>) -> Result<()> {
        self.collect(chunk)
    }
}

/// Replays the workers' rollout in step order through the learner's
/// normalizers into `buffer` and computes GAE; returns the tally of the
/// episodes that ended (in worker order, so deterministic).
pub(crate) fn assemble(
    workers: &[RolloutWorker],
    learner: &mut Learner,
    buffer: &mut RolloutBuffer,
    gamma: f64,
    gae_lambda: f64,
) -> Result<EpisodeTally> {
    let num_steps = workers.first().map_or(0, |w| w.num_steps);
    let total: usize = workers.iter().map(|w| w.envs).sum();
    let (od, ad) = (learner.obs_dim(), learner.act_dim());
    buffer.clear();
    let mut norm_obs = Vec::with_capacity(total * od);
    let mut next_obs = Vec::with_capacity(total * od);
    let mut actions = Vec::with_capacity(total * ad);
    let (mut log_probs, mut values, mut rewards, mut cut) = (
        Vec::with_capacity(total),
        Vec::with_capacity(total),
        Vec::with_capacity(total),
        Vec::with_capacity(total),
    );
    let (mut dones, mut prev_dones) = (Vec::with_capacity(total), Vec::with_capacity(total));
    for t in 0..num_steps {
        for v in [&mut norm_obs, &mut next_obs, &mut actions] {
            v.clear();
        }
        for v in [&mut log_probs, &mut values, &mut rewards, &mut cut] {
            v.clear();
        }
        dones.clear();
        prev_dones.clear();
        for w in workers {
            let rows = t * w.envs..(t + 1) * w.envs;
            norm_obs.extend_from_slice(&w.norm_obs[rows.start * od..rows.end * od]);
            next_obs.extend_from_slice(&w.next_obs[rows.start * od..rows.end * od]);
            actions.extend_from_slice(&w.actions[rows.start * ad..rows.end * ad]);
            log_probs.extend_from_slice(&w.log_probs[rows.clone()]);
            values.extend_from_slice(&w.values[rows.clone()]);
            rewards.extend_from_slice(&w.rewards[rows.clone()]);
            cut.extend_from_slice(&w.cut_values[rows.clone()]);
            dones.extend_from_slice(&w.dones[rows.clone()]);
            prev_dones.extend_from_slice(&w.prev_dones[rows]);
        }
        let mut scaled = learner.scale_rewards(&rewards, &dones);
        for (s, &v) in scaled.iter_mut().zip(&cut) {
            // Zero unless the env's episode was cut by the time limit.
            *s += gamma as f32 * v;
        }
        buffer.push(
            &norm_obs,
            &actions,
            &log_probs,
            &scaled,
            &prev_dones,
            &values,
        )?;
        learner.observe_obs(&next_obs);
    }
    let last_values: Vec<f32> = workers
        .iter()
        .flat_map(|w| w.last_values.iter().copied())
        .collect();
    let last_dones: Vec<bool> = workers
        .iter()
        .flat_map(|w| w.episode_starts.iter().copied())
        .collect();
    buffer.compute_gae(&last_values, &last_dones, gamma, gae_lambda)?;
    let mut tally = EpisodeTally::default();
    for e in workers.iter().flat_map(|w| &w.episodes) {
        tally.add(e);
    }
    Ok(tally)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::Config;
    use crate::run::RunDir;
    use crate::task::TaskKind;
    use crate::train::Trainer;

    fn max_abs_diff(a: &[f32], b: &[f32]) -> f32 {
        a.iter()
            .zip(b)
            .map(|(x, y)| (x - y).abs())
            .fold(0.0, f32::max)
    }

    #[test]
    fn an_overlapped_rollout_carries_the_log_probs_of_the_policy_that_acted() -> Result<()> {
        let mut c = Config::default_for(TaskKind::PlanarReach);
        c.ppo.num_envs = 4;
        c.ppo.num_steps = 32;
        c.ppo.num_minibatches = 1;
        c.ppo.update_epochs = 1;
        c.ppo.learning_rate = 3e-3;
        c.ppo.actor_hidden = vec![16];
        c.ppo.critic_hidden = vec![16];
        c.ppo.overlap = true;
        c.curriculum.enabled = false;
        c.train.segments = 2;
        c.train.env_threads = 2;
        c.train.total_steps = 128 * 4;
        let dir = tempfile::tempdir().map_err(|e| Error::io("create", "tempdir", e))?;
        let run = RunDir::create(&dir.path().join("run"))?;
        let mut t = Trainer::new(&c, &run, false)?;
        let acting = ActorSnapshot::of(&t.learner, 0)?;
        // Update 0 learns on rollout 0 while rollout 1 is collected with
        // the policy from before it.
        t.run_update()?;
        assert!(t.in_flight);
        let current = ActorSnapshot::of(&t.learner, 1)?;
        let mut buffer = RolloutBuffer::new(32, 4, t.learner.obs_dim(), t.learner.act_dim());
        assemble(&t.workers, &mut t.learner, &mut buffer, 0.99, 0.95)?;
        let by_acting = acting.log_probs_normalized(&buffer.obs, &buffer.actions)?;
        let by_current = current.log_probs_normalized(&buffer.obs, &buffer.actions)?;
        assert!(max_abs_diff(&buffer.log_probs, &by_acting) < 1e-4);
        assert!(
            max_abs_diff(&buffer.log_probs, &by_current) > 1e-3,
            "the policies must differ for the test to mean anything"
        );
        // One epoch of one minibatch; its figures are measured before its
        // step. Plain overlap: the ratio is taken against the acting
        // policy, so the KL it reports is not 0 (it would be 0 were the
        // old log-probs the current policy's).
        t.learner.config.overlap_decoupled = false;
        let stats = t.learner.update(&buffer, 0.25)?;
        assert!(stats.approx_kl > 1e-6, "approx KL {}", stats.approx_kl);
        // Decoupled: the ratio starts at 1 (KL 0 against the policy before
        // the update), and the acting policy's log-probs enter as weights:
        // with advantages normalized to mean 0, the first loss -mean(w A)
        // would be 0 were w all 1 (acting = current).
        t.learner.config.overlap_decoupled = true;
        let stats = t.learner.update(&buffer, 0.25)?;
        assert!(
            stats.approx_kl.abs() < 1e-9,
            "approx KL {}",
            stats.approx_kl
        );
        assert!(
            stats.policy_loss.abs() > 1e-5,
            "policy loss {}",
            stats.policy_loss
        );
        Ok(())
    }
}
