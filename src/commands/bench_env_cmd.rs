//! `bench-env`: env steps per second against a bare `mj_step` loop on the
//! same model (the measuring is `env::bench_env`; this adds the command's
//! defaults, the policy whose actions it may replay, and its summary).

use super::{json_line, load_config, segments_arg, task_arg, Out};
use crate::config::Config;
use crate::env::{record_actions, EnvBenchOptions, EnvBenchReport, EnvModel, RecordedActions};
use crate::error::{Error, Result};
use crate::task::TaskKind;
use std::path::PathBuf;

/// `bench-env`'s flags.
#[derive(clap::Args, Debug, Clone)]
pub struct BenchEnvArgs {
    /// Task (with --run: the run's, which must agree).
    #[arg(long, value_parser = task_arg())]
    pub task: TaskKind,
    /// Segments per actuator.
    #[arg(long, value_parser = segments_arg())]
    pub segments: usize,
    /// Env steps per measurement round (over all envs).
    #[arg(long, default_value_t = 20_000, value_parser = clap::value_parser!(u64).range(1..))]
    pub steps: u64,
    /// Worker threads.
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u64).range(1..=256))]
    pub threads: u64,
    /// Environments (default: 4 per thread).
    #[arg(long, value_parser = clap::value_parser!(u64).range(1..=4096))]
    pub envs: Option<u64>,
    /// Measurement rounds; env and raw alternate, medians are reported.
    #[arg(long, default_value_t = 3, value_parser = clap::value_parser!(u64).range(1..=100))]
    pub rounds: u64,
    /// Config file (task defaults otherwise; with --run, merged over the
    /// run's config).
    #[arg(long)]
    pub config: Option<PathBuf>,
    /// Replay a trained policy's actions (sampled as in training, from the
    /// run's newest checkpoint) instead of random ones: the contact a
    /// training run pays for. The physics is the run's config's.
    #[arg(long)]
    pub run: Option<PathBuf>,
    /// Also print where a physics step's time goes (MuJoCo's timers, an
    /// extra untimed pass): collision, constraint solve, inertia, ...
    #[arg(long)]
    pub profile: bool,
}

/// Environments per worker thread when `--envs` is not given.
pub const ENVS_PER_THREAD: usize = 4;

/// The VecEnv seed of a policy's recorded episodes.
const RECORD_SEED: u64 = 4242;

/// The config the bench runs under and the policy's actions, if any.
fn setup(args: &BenchEnvArgs, envs: usize) -> Result<(Config, Option<RecordedActions>)> {
    let Some(run) = &args.run else {
        return Ok((load_config(args.task, args.config.as_deref())?, None));
    };
    let mut loaded = crate::eval::load_policy(run, None)?;
    if loaded.config.task != args.task {
        return Err(Error::Usage(format!(
            "--task {} but the run {} trained {}",
            args.task,
            run.display(),
            loaded.config.task
        )));
    }
    let config = match &args.config {
        Some(p) => Config::load_over(&loaded.config, p)?,
        None => loaded.config.clone(),
    };
    let model = EnvModel::build(&config, args.segments)?;
    let per_env = (args.steps as usize).div_ceil(envs).max(1);
    loaded.learner.reseed(RECORD_SEED);
    let learner = &mut loaded.learner;
    let recorded = record_actions(&model, envs, RECORD_SEED, per_env, |obs| {
        Ok(learner.act(obs, false)?.actions)
    })?;
    Ok((config, Some(recorded)))
}

/// Measures `args.rounds` rounds (see [`BenchEnvArgs`]).
pub fn bench_env(args: &BenchEnvArgs) -> Result<EnvBenchReport> {
    let threads = args.threads as usize;
    let envs = args.envs.map_or(ENVS_PER_THREAD * threads, |e| e as usize);
    let (config, recorded) = setup(args, envs)?;
    let opts = EnvBenchOptions {
        segments: args.segments,
        steps: args.steps as usize,
        threads,
        envs,
        rounds: args.rounds as usize,
        profile: args.profile,
    };
    crate::env::bench_env(&config, &opts, recorded.as_ref())
}

/// The lines `bench-env` prints above its JSON line.
pub fn summary(r: &EnvBenchReport) -> String {
    let mut s = format!(
        "{} N={} ({} hinges), dt {} s {}, {} physics steps/action, {} envs on {} thread(s), {} actions\n  env steps/s {:>10.0}   raw mj_step/s {:>10.0}   overhead {:+.1}%   (median of {} rounds)",
        r.task,
        r.segments,
        4 * r.segments,
        r.physics_dt_s,
        r.integrator,
        r.substeps,
        r.envs,
        r.threads,
        r.actions,
        r.env_steps_per_s,
        r.raw_mj_steps_per_s,
        r.overhead_pct,
        r.rounds
    );
    if let Some(p) = &r.profile {
        s.push_str(&format!(
            "\n  per physics step ({} profiled): {:.2} contacts, {:.1} constraint rows, {:.2} solver iterations, {:.0}% of steps touching",
            p.physics_steps,
            p.contacts,
            p.constraint_rows,
            p.solver_iterations,
            100.0 * p.steps_with_contact
        ));
        for (name, us) in &p.sections_us {
            s.push_str(&format!("\n    {name:<20} {us:>8.2} us"));
        }
    }
    s
}

/// Measures and prints the summary and the JSON report.
pub fn run(args: &BenchEnvArgs, out: Out) -> Result<()> {
    let r = bench_env(args)?;
    out(&summary(&r));
    out(&json_line(&r)?);
    Ok(())
}
