//! The sweep behind `fidelity --sweep` (every step dividing the action time
//! with every integrator, judged against one reference and benchmarked) and
//! the divergence check the chosen settings must pass.

use super::{FidelityReport, Reference, SWEEP_STEPS_S};
use crate::config::{Auto, Config};
use crate::env::{bench_env, Env, EnvBenchOptions, EnvModel};
use crate::error::Result;
use crate::mujoco::Integrator;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::Serialize;

/// One candidate setting of a sweep.
#[derive(Debug, Clone, Serialize)]
pub struct SweepRow {
    /// Physics step, s.
    pub physics_dt_s: f64,
    /// Integrator.
    pub integrator: Integrator,
    /// Physics steps per action.
    pub substeps: usize,
    /// Env steps per second, one thread, 4 envs (`bench-env` defaults),
    /// measured for faithful rows and for 1 ms Euler (the baseline); None
    /// otherwise.
    pub env_steps_per_s: Option<f64>,
    /// The fidelity errors (infinite when the scene diverged while settling).
    pub fidelity: FidelityReport,
    /// Within every tolerance and never diverged.
    pub faithful: bool,
}

fn diverged_report(reference: &Reference, dt_s: f64, integrator: Integrator) -> FidelityReport {
    FidelityReport {
        task: reference.config.task.name().into(),
        segments: reference.segments,
        physics_dt_s: dt_s,
        integrator: integrator.mjcf_name().into(),
        seeds: reference.seeds.clone(),
        skipped_seeds: reference.skipped.clone(),
        backbone_rms_mm: f64::INFINITY,
        backbone_max_mm: f64::INFINITY,
        block_rms_mm: None,
        block_max_mm: None,
        block_travel_mm: None,
        yaw_rms_deg: None,
        yaw_max_deg: None,
        yaw_travel_deg: None,
        free_steps: Vec::new(),
        outcome: None,
        outcome_gates: super::outcome_gates(reference.config.task),
        diverged: true,
        faithful: false,
    }
}

/// `config` with a fixed step and integrator (everything else as given).
fn fixed(config: &Config, dt_s: f64, integrator: Integrator) -> Config {
    let mut c = config.clone();
    c.physics.physics_dt_s = Auto::Fixed(dt_s);
    c.physics.integrator = Auto::Fixed(integrator);
    c
}

/// Env steps per second of `config` at `segments` (one thread, 4 envs,
/// median of 3 rounds of about a quarter second each).
fn env_rate(config: &Config, segments: usize) -> Result<f64> {
    let substeps = config.substeps(segments).max(1);
    let steps = (40_000 / (substeps * segments.max(1))).clamp(300, 5_000);
    let opts = EnvBenchOptions {
        segments,
        steps,
        threads: 1,
        envs: 4,
        rounds: 3,
        profile: false,
    };
    Ok(bench_env(config, &opts, None)?.env_steps_per_s)
}

/// Judges every step of [`SWEEP_STEPS_S`] that divides the action time with
/// every integrator against one reference (`seeds` random episodes), and
/// benchmarks the faithful ones. The scene options (solver, correction)
/// are `config`'s. Rows come in integrator-major order, largest step first.
pub fn sweep(config: &Config, segments: usize, seeds: usize) -> Result<Vec<SweepRow>> {
    let reference = Reference::new(config, segments, 0, seeds.max(1))?;
    let mut rows = Vec::new();
    for integrator in TUNING_ORDER {
        for dt in SWEEP_STEPS_S {
            let candidate = fixed(config, dt, integrator);
            if candidate.validate().is_err() {
                continue; // does not divide this config's action time
            }
            let report = match reference.judge_config(config, dt, integrator) {
                Ok(r) => r,
                // A scene whose rest state diverges while settling.
                Err(crate::Error::Mujoco(_)) => diverged_report(&reference, dt, integrator),
                Err(e) => return Err(e),
            };
            let baseline = integrator == Integrator::Euler && (dt - 0.001).abs() < 1e-12;
            let env_steps_per_s = if report.faithful || baseline {
                Some(env_rate(&candidate, segments)?)
            } else {
                None
            };
            rows.push(SweepRow {
                physics_dt_s: dt,
                integrator,
                substeps: candidate.substeps(segments),
                env_steps_per_s,
                faithful: report.faithful,
                fidelity: report,
            });
        }
    }
    Ok(rows)
}

/// The integrators in the order the sweep tries them.
pub const TUNING_ORDER: [Integrator; 3] =
    [Integrator::Euler, Integrator::Implicit, Integrator::Rk4];

/// The faithful row with the most env steps per second.
pub fn fastest_faithful(rows: &[SweepRow]) -> Option<&SweepRow> {
    rows.iter()
        .filter(|r| r.faithful)
        .filter_map(|r| r.env_steps_per_s.map(|s| (r, s)))
        .max_by(|a, b| a.1.total_cmp(&b.1))
        .map(|(r, _)| r)
}

/// What [`check_divergence`] saw.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct DivergenceReport {
    /// Task name.
    pub task: String,
    /// Segments per actuator.
    pub segments: usize,
    /// Physics step, s.
    pub physics_dt_s: f64,
    /// Integrator.
    pub integrator: String,
    /// Episodes run.
    pub episodes: usize,
    /// Env steps taken.
    pub env_steps: usize,
    /// Episodes cut short by a divergence (must be 0).
    pub divergences: usize,
}

/// Runs `episodes` episodes of `config` (its own start noise and episode
/// length) with a new uniform random action every step, the harshest input
/// the env accepts (full torque reversals at the ramp's rate), and counts
/// the divergences. At N=20 1000 episodes take minutes: a command, not a
/// test. `progress` advances by one per episode.
pub fn check_divergence(
    config: &Config,
    segments: usize,
    episodes: usize,
    seed: u64,
    progress: &indicatif::ProgressBar,
) -> Result<DivergenceReport> {
    let model = EnvModel::build(config, segments)?;
    let mut env = Env::new(model.clone(), seed, 0)?;
    let mut rng = ChaCha8Rng::seed_from_u64(seed ^ 0x5eed);
    let mut obs = vec![0.0f32; model.obs_dim()];
    let mut fin = obs.clone();
    env.reset(&mut obs)?;
    let (mut env_steps, mut divergences) = (0, 0);
    for _ in 0..episodes {
        loop {
            let action: Vec<f32> = (0..model.act_dim())
                .map(|_| rng.gen_range(-1.0..=1.0))
                .collect();
            let info = env.step(&action, &mut obs, &mut fin)?;
            env_steps += 1;
            if info.diverged {
                divergences += 1;
            }
            if info.done() {
                break;
            }
        }
        progress.inc(1);
    }
    let physics = config.physics_for(segments);
    Ok(DivergenceReport {
        task: config.task.name().into(),
        segments,
        physics_dt_s: physics.physics_dt_s,
        integrator: physics.integrator.mjcf_name().into(),
        episodes,
        env_steps,
        divergences,
    })
}
