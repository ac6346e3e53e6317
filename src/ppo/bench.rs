//! `bench-update`: what one PPO update costs per env step, split into its
//! phases per minibatch (gathering the minibatch, forward, backward, the
//! gradient's copies and clip, Adam, parameter write-back), with the
//! achieved GFLOP/s, so each change to the learner is judged by a figure.
//!
//! FLOPs are counted from the layer shapes. A dense layer with `k` inputs
//! and `n` outputs on a minibatch of `m` rows costs `2·m·k·n` forward and
//! twice that backward (the weight gradient and the input gradient), for
//! every layer of the actor and the critic:
//!
//! ```text
//! flops per update = epochs · minibatches · 3 · Σ_layers 2·m·k·n
//! ```
//!
//! (nominal: the first layers' input gradients are counted though no
//! update needs them; the element-wise work, the loss and Adam are not
//! counted.) Reaching (88 obs, 4 actions, 64x64, minibatch 200, 5 epochs of
//! 16) does 1.90 GFLOP per update, 0.59 MFLOP per env step; pushing (96
//! obs, minibatch 512, 10 epochs of 4) 1.25 MFLOP per env step.

use super::buffer::RolloutBuffer;
use super::config::PpoConfig;
use super::error::PpoError;
use super::learner::Learner;
use super::ops::UpdatePhases;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::Serialize;

/// Nominal FLOPs of one update (see the module docs for the formula).
pub fn update_flops(config: &PpoConfig, obs_dim: usize, act_dim: usize) -> f64 {
    let m = config.minibatch_size() as f64;
    let per_row = |hidden: &[usize], out: usize| {
        let mut widths = vec![obs_dim];
        widths.extend_from_slice(hidden);
        widths.push(out);
        widths.windows(2).map(|w| (w[0] * w[1]) as f64).sum::<f64>()
    };
    let forward =
        2.0 * m * (per_row(&config.actor_hidden, act_dim) + per_row(&config.critic_hidden, 1));
    let steps = (config.update_epochs * config.num_minibatches) as f64;
    3.0 * forward * steps
}

/// How `bench-update` runs.
#[derive(Debug, Clone, PartialEq)]
pub struct UpdateBenchOptions {
    /// Rounds; the variants alternate within each, medians are reported.
    pub rounds: usize,
    /// Updates timed per round and variant.
    pub updates_per_round: usize,
    /// Learner threads of each variant, e.g. `[1, 2]`.
    pub threads: Vec<usize>,
}

/// One variant's figures.
#[derive(Debug, Clone, Serialize)]
pub struct UpdateBenchVariant {
    /// Threads the update used.
    pub threads: usize,
    /// Update wall time per env step, us (median round).
    pub us_per_env_step: f64,
    /// Every round's figure, in the order run.
    pub rounds_us_per_env_step: Vec<f64>,
    /// Nominal FLOPs / wall time of the median round.
    pub gflops: f64,
    /// Update wall time per minibatch, us (median round).
    pub us_per_minibatch: f64,
    /// Thread CPU time per minibatch (all threads of the update), us.
    pub cpu_us_per_minibatch: f64,
    /// The median round's phases per minibatch, us.
    pub phases_us_per_minibatch: Vec<(String, f64)>,
}

/// What `bench-update` measures.
#[derive(Debug, Clone, Serialize)]
pub struct UpdateBenchReport {
    /// Observation width.
    pub obs_dim: usize,
    /// Action width.
    pub act_dim: usize,
    /// Actor hidden widths.
    pub actor_hidden: Vec<usize>,
    /// Critic hidden widths.
    pub critic_hidden: Vec<usize>,
    /// Transitions per update.
    pub batch: usize,
    /// Rows per minibatch.
    pub minibatch: usize,
    /// Minibatch steps per update.
    pub minibatches_per_update: usize,
    /// Nominal FLOPs per update.
    pub flops_per_update: f64,
    /// One entry per variant.
    pub variants: Vec<UpdateBenchVariant>,
}

/// A full rollout of random observations acted on by `learner` (so the
/// stored log-probabilities are the policy's own), random rewards and
/// episode ends, with GAE computed: an update's input for benchmarks.
pub fn synthetic_rollout(learner: &mut Learner, seed: u64) -> Result<RolloutBuffer, PpoError> {
    let c = learner.config().clone();
    let (od, ad, n) = (learner.obs_dim(), learner.act_dim(), c.num_envs);
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut buf = RolloutBuffer::new(c.num_steps, n, od, ad);
    while !buf.is_full() {
        let obs: Vec<f32> = (0..n * od).map(|_| rng.gen_range(-2.0..2.0)).collect();
        learner.observe_obs(&obs);
        let out = learner.act(&obs, false)?;
        let r: Vec<f32> = (0..n).map(|_| rng.gen_range(-1.0..1.0)).collect();
        let d: Vec<bool> = (0..n).map(|_| rng.gen_bool(0.01)).collect();
        buf.push(
            &out.norm_obs,
            &out.actions,
            &out.log_probs,
            &r,
            &d,
            &out.values,
        )?;
    }
    buf.compute_gae(&vec![0.0; n], &vec![false; n], c.gamma, c.gae_lambda)?;
    Ok(buf)
}

/// One round of one variant: wall s per update, CPU s per update, phases.
struct Round {
    wall_s: f64,
    cpu_s: f64,
    phases: UpdatePhases,
}

fn one_round(
    learner: &mut Learner,
    buf: &RolloutBuffer,
    updates: usize,
) -> Result<Round, PpoError> {
    let before = learner.update_phases().clone();
    let (mut wall, mut cpu) = (0.0, 0.0);
    for _ in 0..updates {
        let s = learner.update(buf, 0.0)?;
        wall += s.learner_time_s;
        cpu += s.learner_cpu_s;
    }
    Ok(Round {
        wall_s: wall / updates as f64,
        cpu_s: cpu / updates as f64,
        phases: learner.update_phases().since(&before),
    })
}

/// Times the update of a learner of `config`'s shape on a synthetic rollout,
/// each variant `rounds` times, alternating.
pub fn bench_update(
    config: &PpoConfig,
    obs_dim: usize,
    act_dim: usize,
    options: &UpdateBenchOptions,
) -> Result<UpdateBenchReport, PpoError> {
    let out_of_range = |field: &str, value: String, allowed: &str| {
        PpoError::OutOfRange(crate::value_error::OutOfRange::new(field, value, allowed))
    };
    if options.threads.is_empty() || options.threads.iter().any(|&t| t == 0 || t > 2) {
        return Err(out_of_range(
            "--threads",
            format!("{:?}", options.threads),
            "a list of 1 or 2",
        ));
    }
    if options.rounds == 0 || options.updates_per_round == 0 {
        return Err(out_of_range(
            "--rounds, --updates",
            format!("{}, {}", options.rounds, options.updates_per_round),
            ">= 1 each",
        ));
    }
    let mut learners = Vec::new();
    for &t in &options.threads {
        let mut l = Learner::new(obs_dim, act_dim, config, 0)?;
        l.set_update_threads(t)?;
        learners.push(l);
    }
    let buf = synthetic_rollout(&mut learners[0], 1)?;
    // A warm-up update each (first-touch allocations, thread start).
    for l in &mut learners {
        l.update(&buf, 0.0)?;
    }
    let mut rounds: Vec<Vec<Round>> = (0..learners.len()).map(|_| Vec::new()).collect();
    for _ in 0..options.rounds {
        for (k, l) in learners.iter_mut().enumerate() {
            rounds[k].push(one_round(l, &buf, options.updates_per_round)?);
        }
    }
    let flops = update_flops(config, obs_dim, act_dim);
    let batch = config.batch_size();
    let steps_per_update = config.update_epochs * config.num_minibatches;
    let variants = options
        .threads
        .iter()
        .zip(rounds)
        .map(|(&threads, rs)| {
            let per_step: Vec<f64> = rs.iter().map(|r| 1e6 * r.wall_s / batch as f64).collect();
            let mut order: Vec<usize> = (0..rs.len()).collect();
            order.sort_by(|&a, &b| per_step[a].total_cmp(&per_step[b]));
            let mid = &rs[order[order.len() / 2]];
            let mbs = mid.phases.minibatches.max(1) as f64;
            UpdateBenchVariant {
                threads,
                us_per_env_step: 1e6 * mid.wall_s / batch as f64,
                rounds_us_per_env_step: per_step,
                gflops: flops / mid.wall_s / 1e9,
                us_per_minibatch: 1e6 * mid.wall_s / steps_per_update as f64,
                cpu_us_per_minibatch: 1e6 * mid.cpu_s / steps_per_update as f64,
                phases_us_per_minibatch: mid
                    .phases
                    .named()
                    .iter()
                    .map(|&(name, s)| (name.to_string(), 1e6 * s / mbs))
                    .collect(),
            }
        })
        .collect();
    Ok(UpdateBenchReport {
        obs_dim,
        act_dim,
        actor_hidden: config.actor_hidden.clone(),
        critic_hidden: config.critic_hidden.clone(),
        batch,
        minibatch: config.minibatch_size(),
        minibatches_per_update: steps_per_update,
        flops_per_update: flops,
        variants,
    })
}

impl UpdateBenchReport {
    /// The report as text: one line per variant and a table of the phases
    /// per minibatch.
    pub fn summary(&self) -> String {
        let mut out = format!(
            "update of {} obs -> actor {:?} / critic {:?} -> {} actions: batch {}, minibatch {}, \
             {} minibatch steps, {:.2} GFLOP (nominal, {:.2} MFLOP per env step)\n",
            self.obs_dim,
            self.actor_hidden,
            self.critic_hidden,
            self.act_dim,
            self.batch,
            self.minibatch,
            self.minibatches_per_update,
            self.flops_per_update / 1e9,
            self.flops_per_update / 1e6 / self.batch as f64,
        );
        for v in &self.variants {
            let rounds: Vec<String> = v
                .rounds_us_per_env_step
                .iter()
                .map(|x| format!("{x:.2}"))
                .collect();
            out.push_str(&format!(
                "{} thread(s): {:.2} us per env step (rounds {}), {:.1} GFLOP/s, {:.0} us per \
                 minibatch (CPU {:.0})\n",
                v.threads,
                v.us_per_env_step,
                rounds.join(", "),
                v.gflops,
                v.us_per_minibatch,
                v.cpu_us_per_minibatch,
            ));
        }
        out.push_str("| us per minibatch |");
        for v in &self.variants {
            out.push_str(&format!(" {} thread(s) |", v.threads));
        }
        out.push_str("\n|---|");
        out.push_str(&"---|".repeat(self.variants.len()));
        out.push('\n');
        if let Some(first) = self.variants.first() {
            for (i, (name, _)) in first.phases_us_per_minibatch.iter().enumerate() {
                out.push_str(&format!("| {name} |"));
                for v in &self.variants {
                    out.push_str(&format!(" {:.1} |", v.phases_us_per_minibatch[i].1));
                }
                out.push('\n');
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn flops_follow_the_layer_shapes() {
        let config = PpoConfig {
            num_envs: 32,
            num_steps: 100,
            num_minibatches: 16,
            update_epochs: 5,
            actor_hidden: vec![64, 64],
            critic_hidden: vec![64, 64],
            ..PpoConfig::default()
        };
        // Per row: actor 88*64 + 64*64 + 64*4, critic 88*64 + 64*64 + 64.
        let per_row = (88 * 64 + 64 * 64 + 64 * 4 + 88 * 64 + 64 * 64 + 64) as f64;
        let want = 3.0 * 2.0 * 200.0 * per_row * 80.0;
        assert_eq!(update_flops(&config, 88, 4), want);
        // ~0.59 MFLOP per env step, as the issue counts.
        assert!((want / 3200.0 / 1e6 - 0.59).abs() < 0.01);
    }

    #[test]
    fn phases_are_booked_for_every_minibatch() -> Result<(), PpoError> {
        let config = PpoConfig {
            num_envs: 4,
            num_steps: 8,
            num_minibatches: 2,
            update_epochs: 3,
            actor_hidden: vec![8],
            critic_hidden: vec![8],
            ..PpoConfig::default()
        };
        let options = UpdateBenchOptions {
            rounds: 2,
            updates_per_round: 1,
            threads: vec![1],
        };
        let r = bench_update(&config, 5, 2, &options)?;
        let v = &r.variants[0];
        assert_eq!(v.rounds_us_per_env_step.len(), 2);
        assert!(v.us_per_env_step > 0.0 && v.gflops > 0.0);
        let forward = v
            .phases_us_per_minibatch
            .iter()
            .find(|(n, _)| n == "forward");
        assert!(forward.is_some_and(|(_, us)| *us > 0.0));
        assert!(bench_update(
            &config,
            5,
            2,
            &UpdateBenchOptions {
                threads: vec![3],
                ..options
            }
        )
        .is_err());
        Ok(())
    }
}
