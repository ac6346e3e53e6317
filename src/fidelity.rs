//! How faithful a physics setting is: the arm's and the block's paths under
//! seeded action sequences against the same scene stepped at 0.1 ms, the
//! sweep that finds the largest faithful step per N and the divergence
//! check. What they measured is written down in `physics_table` (below the
//! config, which resolves `physics_dt_s: auto` from it).
//!
//! # The measure
//!
//! The reference is the candidate's scene stepped at [`REFERENCE_DT_S`] with
//! Euler, no spring-midpoint correction and MuJoCo's most accurate solver
//! settings (Newton, 100 iterations, tolerance 1e-8): a cheaper solver or a
//! larger step is judged against the same physics. It keeps the config's
//! `physics.fold_damping` (how Euler's implicit damping meets the contacts,
//! a scheme rather than a correction): under contact mj_step's order is not
//! converged at 0.1 ms at high N, the folded one is (the obstacle at N=20:
//! mj_step's order at 0.1 / 0.05 / 0.025 ms lies 0.66 / 0.38 / 0.19 mm from
//! the folded 0.1 ms, halving with the step, while folded 0.1 and 0.02 ms
//! agree within 0.012 mm): both tend to one limit, the folded one faster.
//!
//! **Arm** (every task): the 20 backbone points after every action step of
//! [`DEFAULT_SEEDS`] seeded episodes of rate-limited random actions (a new
//! uniform command every 0.1 s). The figure is the *worst* over the seeds,
//! and the tolerance is 0.2 mm RMS and 0.5 mm max. Worst, not median: the
//! free arm is damped and stable, so the error is a smooth function of the
//! episode (seeds differ by ~2x, not by orders of magnitude); the worst seed
//! is then a stable statistic and the tolerance a bound rather than a typical
//! value. In pushing, seeds whose reference episode moves the block are
//! skipped (the next seeds are used): once the arm hits the block the arm's
//! path is chaotic (seed 0 of the first version of this measure: 0.7 mm RMS
//! even at 1 ms, seed 1: 0.05 mm), so its error measures sensitivity to
//! initial conditions, not the step. Contact is judged by the block.
//!
//! **Obstacle** (reaching around it): the fixed obstacle touches the rest
//! arm, so no seed is skipped for touching it. Contact is judged by the arm
//! itself: the two scripted pushes below, toward +lateral where the
//! obstacle is (the whole arm sweeping into it, and the base actuator
//! alone), are judged with the random episodes under the same backbone
//! tolerances. An arm in contact can also take a discrete turn (which side
//! of the obstacle it passes, whether it presses into it at all: the
//! episode's [`outcome::Outcome`]), which a backbone RMS would mix with the
//! step's error. So every episode is classified, on
//! [`OUTCOME_SEEDS_PER_SEED`] times the judged seeds and the two sweeps;
//! the episodes whose outcome differs from the reference's are set apart,
//! and the bounds hold on the first judged-seeds random episodes whose
//! outcome agrees and the agreeing sweeps. A step is faithful when besides
//! the share of differing outcomes is no larger than the reference's own
//! under a 1e-3 action perturbation (the floor, as the contact report's
//! floor row). Measured: no judged step changes an outcome at any N, nor
//! does the perturbation: the obstacle's earlier failures (1.10 / 6.25 mm
//! at 10/3 ms, N=5) were contacts chattering under mj_step's order, not a
//! path gone round the other side (`physics.fold_damping`). Action noise is
//! off in every judged run (both runs would draw the same noise; off, the
//! scripted sweeps are exactly the script).
//!
//! **Hand** (in-hand manipulation): the fingers touch the cube in every
//! random episode, and after the first touch two steps' paths part
//! chaotically, so the arm is judged until the cube first moves, the
//! contact by the two scripted grasps (the cube's path and yaw). Over the
//! whole of each random episode the cube's fate is classified
//! ([`outcome::CubeFate`]: rests, moved, turned, reversed, off) on
//! [`OUTCOME_SEEDS_PER_SEED`] times the judged seeds and reported beside
//! the reference's own floor, as the obstacle's outcomes are; unlike
//! theirs it does not enter the verdict (`outcome_gates`), for the reason
//! `cube_fate` gives.
//!
//! **Block** (pushing): the block centre under two scripted pushes (the whole
//! arm sweeping into it, and the base actuator alone), over the steps until
//! the reference block has tipped by [`BLOCK_TIP_RAD`] (45 degrees, where a
//! cube falls over its edge). With floor friction 2 and the arm pushing at
//! the block's centre height the cube tips rather than slides (sliding
//! needs mu < half-width / push height ~ 1), and after tipping over it
//! tumbles and is squeezed under the arm, which no contact stiffness
//! resists in z: at 0.5 ms the final block position of such pushes is
//! already off by 6-13 mm at N=2 and N=20, so no step is faithful to that
//! part of one trajectory. Before the tip-over the block's error is smooth
//! and first order in dt at every N. Tolerance: 1 mm RMS and 2 mm max, a
//! tenth and a fifth of the 1 cm success radius (and below the +-3 mm start
//! noise the policy is trained with); worst over the two pushes.
//!
//! Contact softness: MuJoCo's soft contacts (solref time constant 0.02 s)
//! are what make the block error first order in dt. Elliptic cones,
//! `impratio`, `noslip_iterations` or another solref change the reference
//! too (the lead's push moves the block 30 mm with the defaults, 95 mm with
//! elliptic cones, 20 mm with solref 0.05 s): they are physics changes, not
//! step options, and are not used.

use crate::config::{Auto, Config};
use crate::env::EnvModel;
use crate::error::Result;
use crate::mujoco::Integrator;
use crate::mujoco::{Jacobian, Solver};
use crate::task::TaskKind;
use floor::Floor;
use outcome::{Outcome, OutcomeReport};
use paths::{errors_mm, random_actions, run_path, scripted};
use std::sync::Arc;

/// The reference physics step, s.
pub const REFERENCE_DT_S: f64 = 1e-4;
/// Tolerance on the backbone's RMS error, mm.
pub const MAX_RMS_MM: f64 = 0.2;
/// Tolerance on the backbone's largest error, mm.
pub const MAX_ERROR_MM: f64 = 0.5;
/// Tolerance on the block's RMS error, mm (a tenth of the success radius).
pub const BLOCK_MAX_RMS_MM: f64 = 1.0;
/// Tolerance on the block's largest error, mm (a fifth of the success radius).
pub const BLOCK_MAX_ERROR_MM: f64 = 2.0;
/// Tolerance on the hand's cube yaw, RMS, degrees: at the cube's corner
/// (35 mm out) 1 degree is 0.6 mm, the scale of the block's bounds.
pub const YAW_MAX_RMS_DEG: f64 = 1.0;
/// Tolerance on the hand's cube yaw, largest error, degrees.
pub const YAW_MAX_ERROR_DEG: f64 = 2.0;
/// The block is compared until the reference block has tipped this far, rad.
pub const BLOCK_TIP_RAD: f64 = std::f64::consts::FRAC_PI_4;
/// Random-action episodes the arm is judged on.
pub const DEFAULT_SEEDS: usize = 3;
/// The steps the sweep tries: divisors of the 10 ms action time (1 to 20
/// physics steps per action).
pub const SWEEP_STEPS_S: [f64; 7] = [0.01, 0.005, 0.01 / 3.0, 0.0025, 0.002, 0.001, 0.0005];
/// A block displaced by more than this in a reference episode was touched, m.
const TOUCH_M: f64 = 1e-5;
/// Pushing: at most this many seeds are tried per seed wanted.
const SEED_TRIES: usize = 6;
/// Around the obstacle: random episodes classified by their outcome per
/// judged seed (12 for the usual 3), besides the two sweeps.
pub const OUTCOME_SEEDS_PER_SEED: usize = 4;

/// A config identical to `config` but for the physics step and integrator;
/// no start noise (both runs see the same start) and no episode end.
fn with_physics(config: &Config, dt_s: f64, integrator: Integrator) -> Config {
    let mut c = config.clone();
    c.physics.physics_dt_s = Auto::Fixed(dt_s);
    c.physics.integrator = Auto::Fixed(integrator);
    c.env.block_start_noise_m = 0.0;
    c.env.action_noise_std = 0.0;
    c.env.episode_steps = 100_000;
    c
}

/// The reference scene of `config`: 0.1 ms Euler, no spring-midpoint
/// correction, Newton with MuJoCo's default iterations and tolerance.
fn reference_config(config: &Config) -> Config {
    let mut c = with_physics(config, REFERENCE_DT_S, Integrator::Euler);
    c.physics.spring_midpoint = 0.0;
    c.physics.solver = Solver::Newton;
    c.physics.solver_iterations = 100;
    c.physics.solver_tolerance = 1e-8;
    c.physics.jacobian = Jacobian::Auto;
    c
}

/// A reference push: its actions, the block path and how many steps of it
/// are compared (until the block tips).
struct PushRef {
    actions: Vec<Vec<f32>>,
    block: Vec<[f64; 3]>,
    /// The hand: the cube's unwrapped yaw, rad.
    yaw_rad: Vec<f64>,
    window: usize,
}

/// A reference episode (random actions, or a scripted sweep into the
/// obstacle): its actions, backbone path and (around the obstacle) outcome.
struct Episode {
    /// `seed 4` or `sweep 0`.
    label: String,
    /// The random-action seed; None for a scripted sweep.
    seed: Option<u64>,
    actions: Vec<Vec<f32>>,
    backbone: Vec<[f64; 3]>,
    outcome: Option<Outcome>,
}

/// The reference paths of one task and N, computed once and reused for
/// every candidate setting.
pub struct Reference {
    config: Config,
    segments: usize,
    /// Random-action seeds judged per candidate.
    judged: usize,
    seeds: Vec<u64>,
    skipped: Vec<u64>,
    episodes: Vec<Episode>,
    pushes: Vec<PushRef>,
    floor: Option<Floor>,
    /// The hand: the action steps of each random episode before the cube
    /// first moves (what the arm is judged on).
    free_steps: Vec<usize>,
}

impl Reference {
    /// Steps the reference scene of `config` at `segments` through `seeds`
    /// random episodes starting at seed `first_seed` (pushing: skipping
    /// seeds that touch the block) and, for pushing, the scripted pushes.
    pub fn new(config: &Config, segments: usize, first_seed: u64, seeds: usize) -> Result<Self> {
        Self::with_floor(config, segments, first_seed, seeds, 1)
    }

    /// As [`Reference::new`], with `floor_perturbations` perturbed runs of
    /// every classified episode for the floor (each its own draw): an
    /// episode is chaotic when any of them turns it another way, and the
    /// report names the candidate's differing episodes no perturbation
    /// explains (`OutcomeReport::unexplained`).
    pub fn with_floor(
        config: &Config,
        segments: usize,
        first_seed: u64,
        seeds: usize,
        floor_perturbations: usize,
    ) -> Result<Self> {
        let base = with_physics(config, REFERENCE_DT_S, Integrator::Euler);
        base.validate()?;
        let model = EnvModel::build(&reference_config(config), segments)?;
        Self::stepped(
            config,
            &model,
            first_seed,
            seeds,
            Some(floor_perturbations.max(1)),
        )
    }

    /// The same paths stepped on `model` (the reference's physics, another
    /// N's own for `across_n`, or an edited scene). With `outcomes` (the
    /// floor's perturbations per episode), around the obstacle and on the
    /// hand, classifies [`OUTCOME_SEEDS_PER_SEED`] times `seeds` random
    /// episodes and the reference's floor; without, only `seeds`.
    fn stepped(
        config: &Config,
        model: &Arc<EnvModel>,
        first_seed: u64,
        seeds: usize,
        outcomes: Option<usize>,
    ) -> Result<Self> {
        let steps = config.env.episode_steps;
        // Tasks whose object the arm moves: random seeds that touch it are
        // skipped, the scripted episodes judge the contact by the object.
        let pushing = config.task == TaskKind::BlockPush;
        let scripted_object = pushing || config.task == TaskKind::InHandManipulation;
        let classify = outcomes.is_some()
            && matches!(
                config.task,
                TaskKind::PlanarReachObstacle | TaskKind::InHandManipulation
            );
        let mut r = Reference {
            config: config.clone(),
            segments: model.segments,
            judged: seeds,
            seeds: Vec::new(),
            skipped: Vec::new(),
            episodes: Vec::new(),
            pushes: Vec::new(),
            floor: None,
            free_steps: Vec::new(),
        };
        let (tries, wanted) = if pushing {
            (seeds * SEED_TRIES, seeds)
        } else if classify {
            (
                seeds * OUTCOME_SEEDS_PER_SEED,
                seeds * OUTCOME_SEEDS_PER_SEED,
            )
        } else {
            (seeds, seeds)
        };
        for seed in (first_seed..).take(tries) {
            if r.seeds.len() == wanted {
                break;
            }
            let actions = random_actions(seed, steps, model.act_dim());
            let path = run_path(model, &actions, pushing)?;
            if pushing && path.block_moved() {
                r.skipped.push(seed);
                continue;
            }
            r.seeds.push(seed);
            let touch = path.first_touch_step();
            let mut backbone = path.backbone;
            if config.task == TaskKind::InHandManipulation {
                // The fingers touch the cube in every random episode; the
                // arm is judged until the cube first moves (after that the
                // paths part chaotically), the contact by the grasps.
                let per_step = backbone.len() / steps.max(1);
                let free = touch.unwrap_or(steps);
                backbone.truncate(free * per_step);
                r.free_steps.push(free);
            }
            r.episodes.push(Episode {
                label: format!("seed {seed}"),
                seed: Some(seed),
                actions,
                backbone,
                outcome: path.outcome,
            });
        }
        if r.seeds.is_empty() {
            return Err(crate::Error::Usage(format!(
                "fidelity: every one of seeds {first_seed}..{} touches the block",
                first_seed + tries as u64
            )));
        }
        if config.task == TaskKind::PlanarReachObstacle {
            for (k, push) in scripted(config.task).into_iter().enumerate() {
                let actions = vec![push; steps];
                let path = run_path(model, &actions, false)?;
                r.episodes.push(Episode {
                    label: format!("sweep {k}"),
                    seed: None,
                    actions,
                    backbone: path.backbone,
                    outcome: path.outcome,
                });
            }
        }
        if let (true, Some(perturbations)) = (classify, outcomes) {
            r.floor = Some(r.floor(model, first_seed, perturbations)?);
        }
        if scripted_object {
            for push in scripted(config.task) {
                let actions = vec![push; steps];
                let path = run_path(model, &actions, false)?;
                let window = path
                    .tilt_rad
                    .iter()
                    .position(|&t| t > BLOCK_TIP_RAD)
                    .unwrap_or(path.block.len());
                r.pushes.push(PushRef {
                    actions,
                    block: path.block,
                    yaw_rad: path.yaw_rad,
                    window,
                });
            }
        }
        Ok(r)
    }

    /// The reference's own outcomes with every action perturbed
    /// (`floor::Floor::measure`).
    fn floor(&self, model: &Arc<EnvModel>, first_seed: u64, perturbations: usize) -> Result<Floor> {
        let (labels, reference) = self.labelled_outcomes();
        Floor::measure(
            model,
            &self.episodes,
            &labels,
            &reference,
            first_seed,
            perturbations,
        )
    }

    fn labelled_outcomes(&self) -> (Vec<String>, Vec<Outcome>) {
        self.episodes
            .iter()
            .map(|e| (e.label.clone(), e.outcome.clone().unwrap_or_default()))
            .unzip()
    }

    /// The seeds the arm is judged on (around the obstacle: every seed
    /// whose outcome is classified).
    pub fn seeds(&self) -> &[u64] {
        &self.seeds
    }

    /// A reference stepped on a given scene at the config's own physics
    /// (an edited scene's paths, to judge another scene against:
    /// [`Reference::judge_model`]), with the random episodes of `seeds`
    /// seeds from 0 and, around the obstacle, their outcomes and floor.
    pub fn of_model(config: &Config, model: &Arc<EnvModel>, seeds: usize) -> Result<Self> {
        Self::stepped(config, model, 0, seeds, Some(1))
    }

    /// Judges `config`'s scene (its solver options and correction) at step
    /// `dt_s` with `integrator` against this reference.
    pub fn judge(&self, dt_s: f64, integrator: Integrator) -> Result<FidelityReport> {
        self.judge_config(&self.config, dt_s, integrator)
    }

    /// Like [`Reference::judge`] but with the scene options of `config`
    /// (same task, arm and env as the reference).
    pub fn judge_config(
        &self,
        config: &Config,
        dt_s: f64,
        integrator: Integrator,
    ) -> Result<FidelityReport> {
        let candidate = with_physics(config, dt_s, integrator);
        candidate.validate()?;
        let model = EnvModel::build(&candidate, self.segments)?;
        self.judge_model(&model)
    }

    /// Judges the episodes stepped on `model` (same task, arm and N as
    /// the reference; its scene and physics are what is judged) against
    /// this reference.
    pub fn judge_model(&self, model: &Arc<EnvModel>) -> Result<FidelityReport> {
        let mut diverged = false;
        let mut runs = Vec::with_capacity(self.episodes.len());
        for ep in &self.episodes {
            let run = run_path(model, &ep.actions, false)?;
            diverged |= run.diverged;
            runs.push(run);
        }
        let outcome = self.floor.as_ref().map(|floor| {
            let (labels, reference) = self.labelled_outcomes();
            let candidate: Vec<Outcome> = runs
                .iter()
                .map(|r| r.outcome.clone().unwrap_or_default())
                .collect();
            let differing = outcome::differences(&labels, &reference, &candidate);
            OutcomeReport {
                episodes: labels.len(),
                reference: outcome::counts(&reference),
                differs_share: differing.len() as f64 / labels.len().max(1) as f64,
                floor_share: floor.share,
                floor_perturbations: floor.perturbations,
                unexplained: floor.unexplained(&labels, &reference, &candidate),
                differing,
                floor_differing: floor.differing.clone(),
            }
        });
        // The episodes the bounds hold on: every one, or around the
        // obstacle the first judged-seeds random ones whose outcome agrees
        // and the agreeing sweeps.
        let mut seeds = Vec::new();
        let (mut rms, mut max) = (0.0f64, 0.0f64);
        for (ep, run) in self.episodes.iter().zip(&runs) {
            if self.floor.is_some() {
                let agrees = ep.outcome == run.outcome;
                let wanted = ep.seed.is_none() || seeds.len() < self.judged;
                if !(agrees && wanted) {
                    continue;
                }
            }
            seeds.extend(ep.seed);
            let (r, m) = errors_mm(&run.backbone, &ep.backbone);
            rms = rms.max(r);
            max = max.max(m);
        }
        let (mut block_rms, mut block_max, mut travel) = (None, None, None);
        let (mut yaw_rms, mut yaw_max, mut yaw_travel) = (None, None, None);
        let worst = |acc: &mut Option<f64>, x: f64| *acc = Some(acc.map_or(x, |a: f64| a.max(x)));
        for push in &self.pushes {
            let run = run_path(model, &push.actions, false)?;
            diverged |= run.diverged;
            let w = push.window.min(run.block.len());
            let (r, m) = errors_mm(&run.block[..w], &push.block[..w]);
            block_rms = Some(block_rms.map_or(r, |x: f64| x.max(r)));
            block_max = Some(block_max.map_or(m, |x: f64| x.max(m)));
            let moved = match (push.block.first(), push.block[..w].last()) {
                (Some(a), Some(b)) => errors_mm(&[*a], &[*b]).0,
                _ => 0.0,
            };
            travel = Some(travel.map_or(moved, |x: f64| x.min(moved)));
            if !push.yaw_rad.is_empty() {
                let w = w.min(push.yaw_rad.len()).min(run.yaw_rad.len());
                let deg: Vec<[f64; 1]> =
                    push.yaw_rad[..w].iter().map(|y| [y.to_degrees()]).collect();
                let run_deg: Vec<[f64; 1]> =
                    run.yaw_rad[..w].iter().map(|y| [y.to_degrees()]).collect();
                // errors_mm scales by 1000: undo it for degrees.
                let (r, m) = errors_mm(&run_deg, &deg);
                worst(&mut yaw_rms, r / 1e3);
                worst(&mut yaw_max, m / 1e3);
                let turned = push.yaw_rad[..w].iter().fold(0.0f64, |a, y| a.max(y.abs()));
                let turned = turned.to_degrees();
                yaw_travel = Some(yaw_travel.map_or(turned, |x: f64| x.min(turned)));
            }
        }
        let arm_ok = rms <= MAX_RMS_MM && max <= MAX_ERROR_MM;
        let block_ok = block_rms.is_none_or(|r| r <= BLOCK_MAX_RMS_MM)
            && block_max.is_none_or(|m| m <= BLOCK_MAX_ERROR_MM);
        let outcome_gates = outcome_gates(self.config.task);
        let outcome_ok = !outcome_gates || outcome.as_ref().is_none_or(OutcomeReport::within_floor);
        let yaw_ok = yaw_rms.is_none_or(|r| r <= YAW_MAX_RMS_DEG)
            && yaw_max.is_none_or(|m| m <= YAW_MAX_ERROR_DEG);
        let physics = model.config.physics_for(model.segments);
        Ok(FidelityReport {
            task: self.config.task.name().into(),
            segments: self.segments,
            physics_dt_s: physics.physics_dt_s,
            integrator: physics.integrator.mjcf_name().into(),
            seeds,
            skipped_seeds: self.skipped.clone(),
            backbone_rms_mm: rms,
            backbone_max_mm: max,
            block_rms_mm: block_rms,
            block_max_mm: block_max,
            block_travel_mm: travel,
            yaw_rms_deg: yaw_rms,
            yaw_max_deg: yaw_max,
            yaw_travel_deg: yaw_travel,
            free_steps: self.free_steps.clone(),
            outcome,
            outcome_gates,
            diverged,
            faithful: !diverged && arm_ok && block_ok && outcome_ok && yaw_ok,
        })
    }
}

/// Measures one setting on [`DEFAULT_SEEDS`] seeds starting at `seed`.
pub fn measure(
    config: &Config,
    segments: usize,
    dt_s: f64,
    integrator: Integrator,
    seed: u64,
) -> Result<FidelityReport> {
    measure_with_floor(config, segments, dt_s, integrator, seed, 1)
}

/// As [`measure`], the floor from `floor_perturbations` perturbations of
/// every classified episode ([`Reference::with_floor`]).
pub fn measure_with_floor(
    config: &Config,
    segments: usize,
    dt_s: f64,
    integrator: Integrator,
    seed: u64,
    floor_perturbations: usize,
) -> Result<FidelityReport> {
    with_physics(config, dt_s, integrator).validate()?;
    Reference::with_floor(config, segments, seed, DEFAULT_SEEDS, floor_perturbations)?
        .judge(dt_s, integrator)
}

/// The physics the config resolves to at `segments`, judged.
pub fn measure_default(config: &Config, segments: usize, seeds: usize) -> Result<FidelityReport> {
    let p = config.physics_for(segments);
    Reference::new(config, segments, 0, seeds)?.judge(p.physics_dt_s, p.integrator)
}

mod across_n;
/// Whether the verdict holds a task's discrete outcomes to the floor:
/// around the obstacle it does; the hand's cube fate is reported, not
/// judged (see `cube_fate`'s docs for the measurement that says why).
fn outcome_gates(task: TaskKind) -> bool {
    task != TaskKind::InHandManipulation
}

pub mod arc;
pub mod contact;
mod contact_plot;
mod contact_report;
mod cube_fate;
mod floor;
pub mod outcome;
mod paths;
mod report;
mod steps;
pub use across_n::{
    across_n, cheapest_within, AcrossNRow, ACROSS_N_MAX_ERROR_MM, ACROSS_N_MAX_RMS_MM,
};
pub use contact_plot::{draw_contact_report, CONTACT_PLOT_PX};
pub use contact_report::{contact_report, ContactReport, ContactRow, ContactStats, PARTED_M};
pub use report::FidelityReport;
pub use steps::{check_divergence, fastest_faithful, sweep, DivergenceReport, SweepRow};

/// The measured table behind `physics_dt_s: auto` lives below the config
/// (which resolves it); the measuring tool above re-exports it.
pub use crate::physics_table::default_physics;
