//! How faithful a physics setting is: the backbone's (and block's) path
//! over a seeded episode against the same scene stepped at 0.1 ms.

use crate::config::{Auto, Config, ResolvedPhysics};
use crate::env::{Env, EnvModel};
use crate::error::Result;
use crate::mujoco::Integrator;
use crate::task::TaskKind;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::Serialize;

/// The reference physics step, s.
pub const REFERENCE_DT_S: f64 = 1e-4;
/// Tolerance on the backbone's RMS error, mm.
pub const MAX_RMS_MM: f64 = 0.2;
/// Tolerance on the backbone's largest error, mm.
pub const MAX_ERROR_MM: f64 = 0.5;

/// Errors of one setting against the reference.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct FidelityReport {
    /// Task name.
    pub task: String,
    /// Segments per actuator.
    pub segments: usize,
    /// Physics step, s.
    pub physics_dt_s: f64,
    /// Integrator.
    pub integrator: String,
    /// RMS distance of the 20 backbone points over all action steps, mm.
    pub backbone_rms_mm: f64,
    /// Largest distance of any backbone point at any action step, mm.
    pub backbone_max_mm: f64,
    /// Pushing: RMS / max distance of the block under the scripted push, mm.
    pub block_rms_mm: Option<f64>,
    /// Pushing: largest block error, mm.
    pub block_max_mm: Option<f64>,
    /// Pushing: how far the scripted push moved the block (reference), mm.
    pub block_travel_mm: Option<f64>,
    /// The candidate diverged (MuJoCo reset the state) during the episode.
    pub diverged: bool,
    /// Whether the errors are within the tolerance (0.2 mm RMS, 0.5 mm max).
    pub faithful: bool,
}

/// The random, rate-limited test episode: a new uniform command every
/// 0.1 s, applied through the task's torque ramp.
fn random_actions(seed: u64, steps: usize) -> Vec<[f32; 4]> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut current = [0.0f32; 4];
    (0..steps)
        .map(|k| {
            if k % 10 == 0 {
                current = std::array::from_fn(|_| rng.gen_range(-1.0..=1.0));
            }
            current
        })
        .collect()
}

/// A push that moves the block: bend the whole arm toward +lateral, the side
/// the block lies on, at full command.
fn scripted_push(steps: usize) -> Vec<[f32; 4]> {
    vec![[1.0, 1.0, 0.6, 0.2]; steps]
}

struct Path {
    backbone: Vec<[f64; 2]>,
    block: Vec<[f64; 2]>,
    divergences: u64,
}

fn run_path(config: &Config, segments: usize, actions: &[[f32; 4]]) -> Result<Path> {
    let model = EnvModel::build(config, segments)?;
    let mut env = Env::new(model.clone(), 0, 0)?;
    let mut obs = vec![0.0f32; model.obs_dim()];
    let mut fin = obs.clone();
    env.reset(&mut obs)?;
    let block_range = model.task.layout().range("block_pos_m");
    let mut path = Path {
        backbone: Vec::new(),
        block: Vec::new(),
        divergences: 0,
    };
    for a in actions {
        env.step(a, &mut obs, &mut fin)?;
        path.backbone.extend_from_slice(env.backbone_pos_m());
        if let Some(r) = &block_range {
            path.block
                .push([obs[r.start] as f64, obs[r.start + 1] as f64]);
        }
    }
    path.divergences = env.divergences();
    Ok(path)
}

fn errors_mm(a: &[[f64; 2]], b: &[[f64; 2]]) -> (f64, f64) {
    let d: Vec<f64> = a
        .iter()
        .zip(b)
        .map(|(p, q)| ((p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2)).sqrt() * 1e3)
        .collect();
    let rms = (d.iter().map(|x| x * x).sum::<f64>() / d.len().max(1) as f64).sqrt();
    (rms, d.iter().cloned().fold(0.0, f64::max))
}

/// A config identical to `config` but for the physics step and integrator;
/// noise off so both runs see the same start.
fn with_physics(config: &Config, dt_s: f64, integrator: Integrator) -> Config {
    let mut c = config.clone();
    c.physics.physics_dt_s = Auto::Fixed(dt_s);
    c.physics.integrator = Auto::Fixed(integrator);
    c.env.block_start_noise_m = 0.0;
    c.env.episode_steps = 100_000;
    c
}

/// Measures one setting. The episode is `config.env.episode_steps` long.
pub fn measure(
    config: &Config,
    segments: usize,
    dt_s: f64,
    integrator: Integrator,
    seed: u64,
) -> Result<FidelityReport> {
    let steps = config.env.episode_steps;
    let candidate = with_physics(config, dt_s, integrator);
    candidate.validate()?;
    let reference = with_physics(config, REFERENCE_DT_S, Integrator::Euler);
    let actions = random_actions(seed, steps);
    let run = run_path(&candidate, segments, &actions)?;
    let mut diverged = run.divergences > 0;
    let (rms, max) = errors_mm(
        &run.backbone,
        &run_path(&reference, segments, &actions)?.backbone,
    );
    let (mut block_rms, mut block_max, mut travel) = (None, None, None);
    if config.task == TaskKind::BlockPush {
        let push = scripted_push(steps);
        let c = run_path(&candidate, segments, &push)?;
        diverged |= c.divergences > 0;
        let r = run_path(&reference, segments, &push)?;
        let (br, bm) = errors_mm(&c.block, &r.block);
        block_rms = Some(br);
        block_max = Some(bm);
        travel = r
            .block
            .last()
            .zip(r.block.first())
            .map(|(last, first)| errors_mm(&[*last], &[*first]).0);
    }
    let within = |r: f64, m: f64| r <= MAX_RMS_MM && m <= MAX_ERROR_MM;
    let faithful =
        !diverged && within(rms, max) && block_rms.zip(block_max).is_none_or(|(r, m)| within(r, m));
    Ok(FidelityReport {
        task: config.task.name().into(),
        segments,
        physics_dt_s: dt_s,
        integrator: integrator.mjcf_name().into(),
        backbone_rms_mm: rms,
        backbone_max_mm: max,
        block_rms_mm: block_rms,
        block_max_mm: block_max,
        block_travel_mm: travel,
        diverged,
        faithful,
    })
}

/// The measured default physics per task and N: the largest step (and its
/// integrator) within the fidelity tolerance, from `fidelity --sweep`.
pub fn default_physics(task: TaskKind, segments: usize) -> ResolvedPhysics {
    let _ = (task, segments);
    ResolvedPhysics {
        physics_dt_s: 0.001,
        integrator: Integrator::Euler,
    }
}
