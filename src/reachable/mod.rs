//! `reachable`: how many reaching targets an open-loop policy brings the
//! tip to within the success radius by the episode's end.
//!
//! Under SoMoGym's slow torque ramp an episode cannot reach every torque, so
//! not every target can be reached in time. Holding one action for the whole
//! episode is a policy every learner can represent; the fraction of targets
//! the best such action succeeds on (grid search per target) is therefore a
//! success rate that is certainly achievable, a yardstick for a trained
//! policy, and the frame for any success target under a given ramp.
//!
//! Around the obstacle a constant action may be too weak a class (the arm
//! must clear the obstacle before it bends toward the target), so two-phase
//! actions can be searched as well (one command for the first k steps,
//! another after). Where the task adds action noise the search runs noise
//! free and then scores each target's nearest candidates under the noise:
//! the candidate is chosen on one set of noise draws and its success is the
//! mean over another set, so the figure is what that open-loop policy
//! attains, not the luck of the draws that chose it.

mod plot;
mod search;

pub use search::{final_tip, grid_action, OpenLoop};

use crate::config::Config;
use crate::env::EnvModel;
use crate::error::{Error, Result};
use crate::task::reward::is_success;
use crate::task::{planar_reach, planar_reach_obstacle, TaskKind};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use serde::Serialize;
use std::collections::BTreeSet;
use std::path::Path;

/// Two-phase actions to search: for each switch step k, a first command on
/// a grid over what the ramp reaches by step k, then a second command on a
/// grid over what it reaches in an episode.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TwoPhaseSpec {
    /// Action steps the first command is held for (each 1..episode_steps).
    pub switch_steps: Vec<usize>,
    /// Grid points per actuator of the first command (2..=9).
    pub first_grid: usize,
    /// Grid points per actuator of the second command (2..=15).
    pub then_grid: usize,
}

/// What `reachable` searches and how it scores.
#[derive(Debug, Clone, PartialEq)]
pub struct ReachableSpec {
    /// Segments per actuator.
    pub segments: usize,
    /// Grid points per actuator of the constant actions (2..=21).
    pub grid: usize,
    /// Targets drawn from the task's distribution.
    pub targets: usize,
    /// Seed of the targets and of the noise draws.
    pub seed: u64,
    /// Two-phase actions to search besides the constant ones.
    pub two_phase: Option<TwoPhaseSpec>,
    /// Noise draws per candidate in each of the two sets (choosing,
    /// scoring); 0 = noise free only. Unused when the task has no noise.
    pub draws: usize,
    /// Nearest noise-free candidates per target scored under the noise (1..=64).
    pub candidates: usize,
}

impl ReachableSpec {
    /// Constant actions only, 4 draws of 3 candidates where there is noise.
    pub fn constant(segments: usize, grid: usize, targets: usize, seed: u64) -> ReachableSpec {
        ReachableSpec {
            segments,
            grid,
            targets,
            seed,
            two_phase: None,
            draws: 4,
            candidates: 3,
        }
    }
}

/// One policy class's result.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct ClassReport {
    /// Open-loop policies searched (the two-phase class: its own and the
    /// constant ones).
    pub policies: usize,
    /// Fraction of targets some policy's noise-free final tip is within
    /// the success radius of, 0..1.
    pub noise_free_fraction: f64,
    /// Mean distance from a target to the nearest noise-free final tip, cm.
    pub mean_nearest_cm: f64,
    /// Under the task's action noise: the mean over targets of the chosen
    /// policy's success share over the scoring draws, 0..1 (None without
    /// noise).
    pub noisy_success: Option<f64>,
}

/// What `reachable` reports.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct ReachableReport {
    /// The task.
    pub task: TaskKind,
    /// Segments per actuator.
    pub segments: usize,
    /// The config's torque ramp, fraction of max torque per second.
    pub torque_rate_per_s: f64,
    /// Largest torque fraction the ramp reaches within an episode.
    pub reachable_torque_frac: f64,
    /// Action steps per episode.
    pub episode_steps: usize,
    /// The task's action noise, fraction of max torque (std per step).
    pub action_noise_std: f64,
    /// Grid points per actuator of the constant actions tried.
    pub grid: usize,
    /// Constant actions tried (grid^actuators).
    pub actions_tried: usize,
    /// Targets drawn from the task's distribution.
    pub targets: usize,
    /// Fraction of targets some constant action reaches noise free, 0..1.
    pub reachable_fraction: f64,
    /// Mean distance from a target to the nearest constant action's
    /// noise-free final tip, cm.
    pub mean_nearest_cm: f64,
    /// Noise draws per candidate in each set (0: noise free only).
    pub draws: usize,
    /// Nearest candidates per target scored under the noise.
    pub candidates: usize,
    /// Constant actions.
    pub constant: ClassReport,
    /// What was searched of two-phase actions, if any.
    pub two_phase_spec: Option<TwoPhaseSpec>,
    /// Constant and two-phase actions together.
    pub two_phase: Option<ClassReport>,
    /// The success share the widest class attains (under the noise where
    /// the task has it), 0..1: the ceiling's figure.
    pub ceiling: f64,
}

impl ReachableReport {
    /// One readable line.
    pub fn summary(&self) -> String {
        let mut s = format!(
            "{} N={}, ramp {}/s (at most {:.2} of full torque in an episode): {} constant actions \
             reach {:.1}% of {} targets; mean distance to the nearest final tip {:.2} cm",
            self.task,
            self.segments,
            self.torque_rate_per_s,
            self.reachable_torque_frac,
            self.actions_tried,
            100.0 * self.reachable_fraction,
            self.targets,
            self.mean_nearest_cm
        );
        if let Some(n) = self.constant.noisy_success {
            s += &format!(
                "; under action noise {} ({} draws, best of {} candidates): {:.1}%",
                self.action_noise_std,
                self.draws,
                self.candidates,
                100.0 * n
            );
        }
        if let Some(t) = &self.two_phase {
            s += &format!(
                "; with two-phase actions ({} policies): {:.1}% noise free",
                t.policies,
                100.0 * t.noise_free_fraction
            );
            if let Some(n) = t.noisy_success {
                s += &format!(", {:.1}% under the noise", 100.0 * n);
            }
        }
        s + &format!("; ceiling {:.1}%", 100.0 * self.ceiling)
    }
}

/// One target's outcome.
#[derive(Debug, Clone, Copy, Serialize, PartialEq)]
pub struct TargetOutcome {
    /// The target, plane coordinates (lateral, along), m.
    pub target_m: [f64; 2],
    /// The constant class's success share (0 or 1 noise free).
    pub constant: f64,
    /// The widest class's success share.
    pub best: f64,
}

/// Which task the search serves, and its target distribution.
fn targets_of(task: TaskKind, count: usize, seed: u64) -> Result<Vec<[f64; 2]>> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    match task {
        TaskKind::PlanarReach => Ok((0..count)
            .map(|_| planar_reach::sample_target(&mut rng))
            .collect()),
        TaskKind::PlanarReachObstacle => Ok((0..count)
            .map(|_| planar_reach_obstacle::sample_target(&mut rng).0)
            .collect()),
        other => Err(Error::Usage(format!(
            "reachable needs a reaching task (planar_reach, planar_reach_obstacle), \
             the config is {other}"
        ))),
    }
}

fn check(spec: &ReachableSpec, episode_steps: usize) -> Result<()> {
    let range = |name: &str, v: usize, lo: usize, hi: usize| {
        if (lo..=hi).contains(&v) {
            Ok(())
        } else {
            Err(Error::Usage(format!("{name} must be {lo}..={hi}, got {v}")))
        }
    };
    range("--grid (points per actuator)", spec.grid, 2, 21)?;
    range("--targets", spec.targets, 1, 1_000_000)?;
    range("--draws", spec.draws, 0, 1000)?;
    range("--candidates", spec.candidates, 1, 64)?;
    if let Some(t) = &spec.two_phase {
        if t.switch_steps.is_empty() {
            return Err(Error::Usage(
                "--two-phase needs at least one switch step".into(),
            ));
        }
        for &k in &t.switch_steps {
            range("--two-phase (switch step)", k, 1, episode_steps - 1)?;
        }
        range("--first-grid", t.first_grid, 2, 9)?;
        range("--then-grid", t.then_grid, 2, 15)?;
    }
    Ok(())
}

/// Candidate policies of one target: (index, noise-free distance cm).
type Candidates = Vec<(usize, f64)>;

/// A target's candidates in each class.
struct Near {
    /// The nearest constant actions.
    constant: Candidates,
    /// Those and the nearest of all policies.
    all: Candidates,
}

/// The `m` nearest tips to `goal`: (index, distance cm), nearest first.
fn nearest(tips: &[[f64; 2]], goal: [f64; 2], m: usize) -> Vec<(usize, f64)> {
    let mut best: Vec<(usize, f64)> = Vec::with_capacity(m + 1);
    for (i, t) in tips.iter().enumerate() {
        let d = 100.0 * ((t[0] - goal[0]).powi(2) + (t[1] - goal[1]).powi(2)).sqrt();
        if best.len() < m || d < best[best.len() - 1].1 {
            let at = best.partition_point(|&(_, e)| e <= d);
            best.insert(at, (i, d));
            best.truncate(m);
        }
    }
    best
}

fn hits(tips: &[[f64; 2]], goal: [f64; 2]) -> usize {
    tips.iter()
        .filter(|t| {
            is_success(100.0 * ((t[0] - goal[0]).powi(2) + (t[1] - goal[1]).powi(2)).sqrt())
        })
        .count()
}

/// Noisy scoring: for each target, the candidate with the most successes
/// on the choosing draws (nearer noise free on a tie), scored on the
/// others. `draws[c]` holds candidate c's 2 x draws tips, choosing first.
fn noisy_share(
    cands: &[(usize, f64)],
    goal: [f64; 2],
    tips: &dyn Fn(usize) -> Vec<[f64; 2]>,
    draws: usize,
) -> f64 {
    let chosen = cands
        .iter()
        .map(|&(c, d)| (c, hits(&tips(c)[..draws], goal), d))
        .max_by(|a, b| a.1.cmp(&b.1).then(b.2.total_cmp(&a.2)))
        .map(|(c, _, _)| c);
    chosen.map_or(0.0, |c| hits(&tips(c)[draws..], goal) as f64 / draws as f64)
}

/// Searches `spec`'s open-loop policies at its N and scores its targets;
/// draws them into `plot` when given. Returns the report and each target's
/// outcome.
pub fn reachable_with(
    config: &Config,
    spec: &ReachableSpec,
    plot_path: Option<&Path>,
) -> Result<(ReachableReport, Vec<TargetOutcome>)> {
    let goals = targets_of(config.task, spec.targets.max(1), spec.seed)?;
    let steps = config.env.episode_steps;
    check(spec, steps)?;
    let noise = config.env.action_noise_std;
    let noisy = noise > 0.0 && spec.draws > 0;
    let mut quiet = config.clone();
    quiet.env.action_noise_std = 0.0;
    let model = EnvModel::build(&quiet, spec.segments)?;
    let episode_s = steps as f64 * config.env.action_time_s;
    // A command beyond what the ramp reaches in an episode acts like the
    // largest one it does reach: the grids span only that range.
    let limit = (config.env.torque_rate_per_s * episode_s).min(1.0);
    let act = model.act_dim() as u32;
    let mut count = spec.grid.pow(act);
    if let Some(t) = &spec.two_phase {
        count += t.switch_steps.len() * t.first_grid.pow(act) * t.then_grid.pow(act);
    }
    let bar = crate::progress::bar(count as u64, "open-loop episodes");
    let (mut policies, mut tips) = search::constant_tips(&model, spec.grid, limit, &bar)?;
    let constants = policies.len();
    if let Some(t) = &spec.two_phase {
        let (p, x) = search::two_phase_tips(
            &model,
            &t.switch_steps,
            t.first_grid,
            t.then_grid,
            limit,
            &bar,
        )?;
        policies.extend(p);
        tips.extend(x);
    }
    bar.finish_and_clear();

    let m = if noisy { spec.candidates } else { 1 };
    // Per target: the nearest constant candidates, and those with the
    // nearest of all.
    let near: Vec<Near> = goals
        .par_iter()
        .map(|&g| {
            let c = nearest(&tips[..constants], g, m);
            // The wider class chooses among its own nearest and the
            // constant class's (a noise-robust constant stays a candidate).
            let mut all = c.clone();
            if spec.two_phase.is_some() {
                for n in nearest(&tips, g, m) {
                    if !all.iter().any(|&(i, _)| i == n.0) {
                        all.push(n);
                    }
                }
                all.sort_by(|a, b| a.1.total_cmp(&b.1));
            }
            Near { constant: c, all }
        })
        .collect();

    let mut noisy_tips: Vec<Vec<[f64; 2]>> = Vec::new();
    let mut slot = vec![usize::MAX; policies.len()];
    if noisy {
        let union: BTreeSet<usize> = near
            .iter()
            .flat_map(|n| n.constant.iter().chain(&n.all).map(|&(i, _)| i))
            .collect();
        let chosen: Vec<&OpenLoop> = union.iter().map(|&i| &policies[i]).collect();
        for (s, &i) in union.iter().enumerate() {
            slot[i] = s;
        }
        let noisy_model = EnvModel::build(config, spec.segments)?;
        let bar = crate::progress::bar((chosen.len() * 2 * spec.draws) as u64, "noisy episodes");
        noisy_tips = search::noisy_tips(&noisy_model, &chosen, 2 * spec.draws, spec.seed, &bar)?;
        bar.finish_and_clear();
    }
    let tips_of = |i: usize| noisy_tips[slot[i]].clone();
    let class = |pick: &dyn Fn(&Near) -> &Candidates| {
        let shares: Vec<f64> = near
            .iter()
            .zip(&goals)
            .map(|(n, &g)| {
                let cands = pick(n);
                if noisy {
                    noisy_share(cands, g, &tips_of, spec.draws)
                } else {
                    f64::from(u8::from(is_success(cands[0].1)))
                }
            })
            .collect();
        let nearest_cm: Vec<f64> = near.iter().map(|n| pick(n)[0].1).collect();
        let t = goals.len() as f64;
        let report = ClassReport {
            policies: 0,
            noise_free_fraction: nearest_cm.iter().filter(|&&d| is_success(d)).count() as f64 / t,
            mean_nearest_cm: nearest_cm.iter().sum::<f64>() / t,
            noisy_success: noisy.then(|| shares.iter().sum::<f64>() / t),
        };
        (report, shares)
    };
    let (mut constant, constant_shares) = class(&|n| &n.constant);
    constant.policies = constants;
    let two = spec.two_phase.as_ref().map(|_| {
        let (mut r, s) = class(&|n| &n.all);
        r.policies = policies.len();
        (r, s)
    });
    let headline = |c: &ClassReport| c.noisy_success.unwrap_or(c.noise_free_fraction);
    let ceiling = two
        .as_ref()
        .map_or(headline(&constant), |(r, _)| headline(r));
    let outcomes: Vec<TargetOutcome> = goals
        .iter()
        .enumerate()
        .map(|(j, &g)| TargetOutcome {
            target_m: g,
            constant: constant_shares[j],
            best: two.as_ref().map_or(constant_shares[j], |(_, s)| s[j]),
        })
        .collect();
    let report = ReachableReport {
        task: config.task,
        segments: spec.segments,
        torque_rate_per_s: config.env.torque_rate_per_s,
        reachable_torque_frac: limit,
        episode_steps: steps,
        action_noise_std: noise,
        grid: spec.grid,
        actions_tried: constants,
        targets: goals.len(),
        reachable_fraction: constant.noise_free_fraction,
        mean_nearest_cm: constant.mean_nearest_cm,
        draws: if noisy { spec.draws } else { 0 },
        candidates: m,
        constant,
        two_phase_spec: spec.two_phase.clone(),
        two_phase: two.map(|(r, _)| r),
        ceiling,
    };
    if let Some(path) = plot_path {
        plot::draw(
            path,
            &report,
            &tips[..constants],
            &tips[constants..],
            &outcomes,
        )?;
    }
    Ok((report, outcomes))
}

/// Constant actions on a `grid` at `segments`, `targets` targets (seeded),
/// scored noise free or, where the task has action noise, under it (4
/// draws of the 3 nearest candidates); drawn into `plot` when given.
pub fn reachable(
    config: &Config,
    segments: usize,
    grid: usize,
    targets: usize,
    seed: u64,
    plot: Option<&Path>,
) -> Result<ReachableReport> {
    let spec = ReachableSpec::constant(segments, grid, targets, seed);
    Ok(reachable_with(config, &spec, plot)?.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nearest_keeps_the_m_closest_in_order() {
        let tips = [[0.0, 0.0], [0.03, 0.0], [0.01, 0.0], [0.02, 0.0]];
        let n = nearest(&tips, [0.0, 0.0], 3);
        let idx: Vec<usize> = n.iter().map(|&(i, _)| i).collect();
        assert_eq!(idx, vec![0, 2, 3]);
        assert!((n[1].1 - 1.0).abs() < 1e-9);
    }

    #[test]
    fn the_choice_is_made_on_one_set_of_draws_and_scored_on_the_other() {
        // Candidate 0 hits on its choosing draws and misses on the scoring
        // ones; candidate 1 the reverse: 0 is chosen, and scores 0.
        let far = [0.05, 0.0];
        let on = [0.0, 0.0];
        let tips = |c: usize| {
            if c == 0 {
                vec![on, on, far, far]
            } else {
                vec![far, far, on, on]
            }
        };
        let share = noisy_share(&[(0, 0.5), (1, 0.2)], [0.0, 0.0], &tips, 2);
        assert_eq!(share, 0.0);
        // A tie on the choosing draws goes to the nearer noise-free tip.
        let tie = |c: usize| {
            if c == 0 {
                vec![on, far, far, far]
            } else {
                vec![on, far, on, on]
            }
        };
        let share = noisy_share(&[(0, 0.5), (1, 0.2)], [0.0, 0.0], &tie, 2);
        assert_eq!(share, 1.0);
    }
}
