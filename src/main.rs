//! Command-line entry point: parses arguments, calls the library, prints,
//! and maps errors to exit codes (2 bad input, 130 interrupted, 1 other).

use clap::{Parser, Subcommand};
use complexity_curriculum::arm::MAX_SEGMENTS;
use complexity_curriculum::commands::bench_env::bench_env;
use complexity_curriculum::commands::export::{export, random_actor, Actor};
use complexity_curriculum::commands::fidelity::{run_fidelity, FidelityMode};
use complexity_curriculum::commands::mjcf::{write_mjcf, COMMITTED_SEGMENTS};
use complexity_curriculum::commands::reachable::reachable;
use complexity_curriculum::commands::timestamp::utc_timestamp;
use complexity_curriculum::config::Config;
use complexity_curriculum::eval::{evaluate, load_policy};
use complexity_curriculum::mujoco::Integrator;
use complexity_curriculum::record::{read_recording, render_recording, RenderOptions};
use complexity_curriculum::run::RunDir;
use complexity_curriculum::task::TaskKind;
use complexity_curriculum::train::{redraw_plots, train, TrainOptions};
use complexity_curriculum::{Error, Result};
use std::io::Write;
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

/// `println!` that ends the program quietly when the reader has gone
/// (`eval ... | head -1`): `println!` panics on a broken pipe.
macro_rules! out {
    ($($arg:tt)*) => {
        $crate::print_line(format_args!($($arg)*))
    };
}

#[path = "cli/sweep.rs"]
mod sweep_cli;

fn print_line(args: std::fmt::Arguments) {
    let mut stdout = std::io::stdout().lock();
    if let Err(e) = stdout
        .write_fmt(args)
        .and_then(|()| stdout.write_all(b"\n"))
    {
        if e.kind() == std::io::ErrorKind::BrokenPipe {
            // 128 + SIGPIPE: what a shell reports for a tool killed by it.
            std::process::exit(141);
        }
        eprintln!("error: writing to stdout: {e}");
        std::process::exit(1);
    }
}

#[derive(Parser)]
#[command(
    name = "complexity-curriculum",
    version,
    about = "PPO for soft robotic arms with a curriculum over simulation fidelity"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

fn segments_arg() -> clap::builder::RangedU64ValueParser<usize> {
    clap::builder::RangedU64ValueParser::<usize>::new().range(1..=MAX_SEGMENTS as u64)
}

#[derive(Subcommand)]
enum Command {
    /// Write the MJCF scene of a task at N segments per actuator.
    Mjcf {
        /// Task (both when omitted).
        #[arg(long, value_enum)]
        task: Option<TaskKind>,
        /// Segments per actuator (the committed set 1,2,4,5,8,10,15,20 when omitted).
        #[arg(long, value_parser = segments_arg())]
        segments: Option<usize>,
        /// Output folder.
        #[arg(long)]
        out: PathBuf,
        /// Config file whose arm and physics to use (task defaults otherwise).
        #[arg(long)]
        config: Option<PathBuf>,
    },
    /// Train PPO (task defaults need no other argument).
    Train {
        /// Task.
        #[arg(long, value_enum, required_unless_present = "resume")]
        task: Option<TaskKind>,
        /// Train at this constant N (segments per actuator) instead of the curriculum.
        #[arg(long, value_parser = segments_arg())]
        segments: Option<usize>,
        /// Environment steps to train for (overrides train.total_steps).
        #[arg(long, value_parser = clap::value_parser!(u64).range(1..))]
        steps: Option<u64>,
        /// Seed (overrides train.seed).
        #[arg(long)]
        seed: Option<u64>,
        /// Config file merged over the task's defaults.
        #[arg(long)]
        config: Option<PathBuf>,
        /// Run folder (default runs/<task>-<UTC timestamp>).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Env worker threads (overrides train.env_threads).
        #[arg(long, value_parser = clap::value_parser!(u64).range(1..=256))]
        threads: Option<u64>,
        /// Continue the run in this folder from its last checkpoint.
        #[arg(long, conflicts_with_all = ["task", "config", "out", "segments", "seed"])]
        resume: Option<PathBuf>,
    },
    /// Evaluate a run's deterministic policy on fresh episodes at any N.
    Eval {
        /// Run folder.
        #[arg(long)]
        run: PathBuf,
        /// Checkpoint file (the run's newest when omitted).
        #[arg(long)]
        checkpoint: Option<PathBuf>,
        /// Segments per actuator to evaluate at (the checkpoint's when omitted).
        #[arg(long, value_parser = segments_arg())]
        segments: Option<usize>,
        /// Episodes.
        #[arg(long, default_value_t = 100, value_parser = clap::value_parser!(u64).range(1..=100_000))]
        episodes: u64,
        /// Seed of the evaluation episodes.
        #[arg(long, default_value_t = 12345)]
        seed: u64,
        /// Env worker threads.
        #[arg(long, default_value_t = 2, value_parser = clap::value_parser!(u64).range(1..=256))]
        threads: u64,
        /// Sample actions as in training instead of taking the policy's mean.
        #[arg(long)]
        stochastic: bool,
    },
    /// Print a task's observation layout (field, indices, meaning) as markdown.
    Layout {
        /// Task.
        #[arg(long, value_enum)]
        task: TaskKind,
    },
    /// Arms side by side (curriculum vs constant top N, same seeds): a
    /// sweep planned and run on this machine, or --from a sweep folder.
    Compare(sweep_cli::CompareArgs),
    /// Sweeps as a folder with a plan, run one entry at a time, locally or
    /// as a SLURM job array.
    Sweep {
        #[command(subcommand)]
        command: sweep_cli::SweepCommand,
    },
    /// Record rollouts as MCAP (open in Foxglove: 3D panel, topic /scene).
    Export {
        /// Run folder whose policy to record.
        #[arg(long, required_unless_present = "random", conflicts_with = "random")]
        run: Option<PathBuf>,
        /// Checkpoint file (the run's newest when omitted).
        #[arg(long, requires = "run")]
        checkpoint: Option<PathBuf>,
        /// Record uniform random actions instead of a policy (needs --task).
        #[arg(long, requires = "task")]
        random: bool,
        /// Task (with --random).
        #[arg(long, value_enum)]
        task: Option<TaskKind>,
        /// Segments per actuator (the checkpoint's, or 5 with --random, when omitted).
        #[arg(long, value_parser = segments_arg())]
        segments: Option<usize>,
        /// Episodes to record.
        #[arg(long, default_value_t = 3, value_parser = clap::value_parser!(u64).range(1..=10_000))]
        episodes: u64,
        /// Seed of the episodes.
        #[arg(long, default_value_t = 0)]
        seed: u64,
        /// Output file (.mcap).
        #[arg(long)]
        out: PathBuf,
    },
    /// Draw PNG frames and a filmstrip of an episode from an MCAP recording or a run.
    Render {
        /// Recording to draw.
        #[arg(long = "in", required_unless_present = "run", conflicts_with = "run")]
        input: Option<PathBuf>,
        /// Or: a run folder; one episode of its policy is recorded first.
        #[arg(long)]
        run: Option<PathBuf>,
        /// Output folder for the PNGs.
        #[arg(long)]
        out: PathBuf,
        /// Which episode of the recording (0 = first).
        #[arg(long, default_value_t = 0)]
        episode: usize,
        /// Draw every k-th step.
        #[arg(long, default_value_t = 5, value_parser = clap::value_parser!(u64).range(1..=10_000))]
        every: u64,
    },
    /// Reaching: the share of targets some constant action reaches in an
    /// episode (a success rate any policy can attain under the torque ramp).
    Reachable {
        /// Segments per actuator.
        #[arg(long, default_value_t = 5, value_parser = segments_arg())]
        segments: usize,
        /// Constant actions per actuator on a grid over the reachable torques (2..=21).
        #[arg(long, default_value_t = 9)]
        grid: usize,
        /// Targets drawn from the task's distribution.
        #[arg(long, default_value_t = 2000, value_parser = clap::value_parser!(u64).range(1..=1_000_000))]
        targets: u64,
        /// Seed of the targets.
        #[arg(long, default_value_t = 12345)]
        seed: u64,
        /// Config file (planar_reach defaults otherwise).
        #[arg(long)]
        config: Option<PathBuf>,
        /// PNG of the targets, reachable or not, and the final tips.
        #[arg(long)]
        plot: Option<PathBuf>,
    },
    /// Redraw a run's plots/training.png from its metrics.csv.
    Plot {
        /// Run folder.
        #[arg(long)]
        run: PathBuf,
    },
    /// Measure env steps per second against a bare mj_step loop on the same model.
    BenchEnv {
        /// Task.
        #[arg(long, value_enum)]
        task: TaskKind,
        /// Segments per actuator.
        #[arg(long, value_parser = segments_arg())]
        segments: usize,
        /// Env steps per measurement round (over all envs).
        #[arg(long, default_value_t = 20_000, value_parser = clap::value_parser!(u64).range(1..))]
        steps: u64,
        /// Worker threads.
        #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u64).range(1..=256))]
        threads: u64,
        /// Environments (default: 4 per thread).
        #[arg(long, value_parser = clap::value_parser!(u64).range(1..=4096))]
        envs: Option<u64>,
        /// Measurement rounds; env and raw alternate, medians are reported.
        #[arg(long, default_value_t = 3, value_parser = clap::value_parser!(u64).range(1..=100))]
        rounds: u64,
        /// Config file (task defaults otherwise).
        #[arg(long)]
        config: Option<PathBuf>,
    },
    /// Error of a physics step against the same scene at 0.1 ms (JSON line).
    Fidelity {
        /// Task.
        #[arg(long, value_enum)]
        task: TaskKind,
        /// Segments per actuator.
        #[arg(long, value_parser = segments_arg())]
        segments: usize,
        /// Physics step to judge, s (must divide the action time; the
        /// config's step at this N when omitted).
        #[arg(long)]
        dt: Option<f64>,
        /// Integrator (the config's when omitted).
        #[arg(long, value_enum)]
        integrator: Option<Integrator>,
        /// Seed of the random action sequence.
        #[arg(long, default_value_t = 0)]
        seed: u64,
        /// Judge every step dividing the action time with every integrator
        /// and benchmark the faithful ones (minutes at N=20).
        #[arg(long, conflicts_with_all = ["dt", "integrator"])]
        sweep: bool,
        /// Run this many random episodes at the config's setting and count
        /// divergences.
        #[arg(long, value_name = "EPISODES", conflicts_with_all = ["dt", "integrator"])]
        divergence: Option<usize>,
        /// Config file (task defaults otherwise).
        #[arg(long)]
        config: Option<PathBuf>,
    },
}

fn load_config(task: TaskKind, path: Option<&PathBuf>) -> Result<Config> {
    Ok(match path {
        Some(p) => Config::load(p, Some(task))?,
        None => Config::default_for(task),
    })
}

fn run(cli: Cli) -> Result<()> {
    match cli.command {
        Command::Mjcf {
            task,
            segments,
            out,
            config,
        } => {
            let tasks = task.map_or(TaskKind::ALL.to_vec(), |t| vec![t]);
            let counts = segments.map_or(COMMITTED_SEGMENTS.to_vec(), |n| vec![n]);
            for task in tasks {
                let config = load_config(task, config.as_ref())?;
                for &n in &counts {
                    let path = write_mjcf(&config, n, &out)?;
                    out!("wrote {}", path.display());
                }
            }
            Ok(())
        }
        Command::Train {
            task,
            segments,
            steps,
            seed,
            config,
            out,
            threads,
            resume,
        } => {
            let (mut cfg, run) = match &resume {
                Some(dir) => {
                    let run = RunDir::open(dir)?;
                    (Config::load(&run.config_path(), None)?, run)
                }
                None => {
                    let task = task.ok_or_else(|| Error::Usage("--task is required".into()))?;
                    let mut cfg = load_config(task, config.as_ref())?;
                    if let Some(n) = segments {
                        // A constant N replaces the curriculum.
                        cfg.train.segments = n;
                        cfg.curriculum.enabled = false;
                    }
                    if let Some(s) = seed {
                        cfg.train.seed = s;
                    }
                    let out = out.unwrap_or_else(|| {
                        PathBuf::from("runs").join(format!("{}-{}", task.name(), utc_timestamp()))
                    });
                    cfg.validate()?;
                    (cfg, RunDir::create(&out)?)
                }
            };
            if let Some(s) = steps {
                cfg.train.total_steps = s;
            }
            if let Some(t) = threads {
                cfg.train.env_threads = t as usize;
            }
            let interrupt = Arc::new(AtomicBool::new(false));
            let flag = interrupt.clone();
            let _ = ctrlc::set_handler(move || {
                if flag.swap(true, Ordering::SeqCst) {
                    eprintln!("\nsecond Ctrl-C: stopping now (the last checkpoint is intact)");
                    std::process::exit(130);
                }
                eprintln!("\nCtrl-C: finishing this update and writing a checkpoint (Ctrl-C again to stop now)");
            });
            eprintln!(
                "training {} for {} steps into {}",
                cfg.task,
                cfg.train.total_steps,
                run.root().display()
            );
            let opts = TrainOptions {
                resume: resume.is_some(),
                progress: true,
                interrupt,
            };
            let summary = train(&cfg, &run, &opts)?;
            if let Some(last) = &summary.last {
                out!(
                    "{} steps in {:.0} s ({} updates): last return {:.1}, success {:.0}%, final distance {:.2} cm; learner share of wall time {:.0}%",
                    summary.steps,
                    summary.wall_s,
                    summary.updates,
                    last.mean_return,
                    100.0 * last.success_rate,
                    last.mean_final_distance_cm,
                    100.0 * summary.learner_share
                );
            }
            out!("run folder: {}", run.root().display());
            if summary.interrupted {
                return Err(Error::Interrupted(format!(
                    "checkpoint written; continue with: complexity-curriculum train --resume {}",
                    run.root().display()
                )));
            }
            Ok(())
        }
        Command::Eval {
            run,
            checkpoint,
            segments,
            episodes,
            seed,
            threads,
            stochastic,
        } => {
            let mut policy = load_policy(&run, checkpoint.as_deref())?;
            let segments = segments.unwrap_or(policy.meta.segments.max(1));
            let r = evaluate(
                &policy.config,
                &mut policy.learner,
                segments,
                episodes as usize,
                seed,
                threads as usize,
                !stochastic,
            )?;
            out!(
                "{} at N={}: success {:.1}% over {} episodes ({} actions), mean return {:.1}, mean final distance {:.2} cm (checkpoint {}, step {})",
                r.task,
                r.segments,
                100.0 * r.success_rate,
                r.episodes,
                if r.deterministic { "mean" } else { "sampled" },
                r.mean_return,
                r.mean_final_distance_cm,
                policy.checkpoint.display(),
                policy.meta.step
            );
            out!(
                "{}",
                serde_json::to_string(&r).map_err(|e| Error::Usage(e.to_string()))?
            );
            Ok(())
        }
        Command::Layout { task } => {
            out!("{}", task.layout().markdown_table().trim_end());
            Ok(())
        }
        Command::Compare(args) => sweep_cli::run_compare(args),
        Command::Sweep { command } => sweep_cli::run_sweep(command),
        Command::Export {
            run,
            checkpoint,
            random,
            task,
            segments,
            episodes,
            seed,
            out,
        } => {
            let summary = if random {
                let task = task.ok_or_else(|| Error::Usage("--random needs --task".into()))?;
                let cfg = Config::default_for(task);
                let mut actor = random_actor(seed);
                export(
                    &cfg,
                    &mut actor,
                    segments.unwrap_or(5),
                    episodes as usize,
                    seed,
                    &out,
                )?
            } else {
                let run =
                    run.ok_or_else(|| Error::Usage("--run or --random is required".into()))?;
                let mut policy = load_policy(&run, checkpoint.as_deref())?;
                let n = segments.unwrap_or(policy.meta.segments.max(1));
                let mut actor = Actor::Policy(&mut policy.learner);
                export(&policy.config, &mut actor, n, episodes as usize, seed, &out)?
            };
            out!(
                "wrote {}: {} messages, {} episodes, {:.2} s of simulation, {} bytes",
                out.display(),
                summary.messages,
                summary.episodes,
                summary.duration_s,
                summary.bytes
            );
            Ok(())
        }
        Command::Render {
            input,
            run,
            out,
            episode,
            every,
        } => {
            let input = match (input, run) {
                (Some(i), _) => i,
                (None, Some(run)) => {
                    let mut policy = load_policy(&run, None)?;
                    let n = policy.meta.segments.max(1);
                    complexity_curriculum::fsutil::create_dir_all(&out)?;
                    let path = out.join("rollout.mcap");
                    let mut actor = Actor::Policy(&mut policy.learner);
                    export(&policy.config, &mut actor, n, episode + 1, 0, &path)?;
                    path
                }
                (None, None) => return Err(Error::Usage("--in or --run is required".into())),
            };
            let rec = read_recording(&input)?;
            let r = render_recording(
                &rec,
                &out,
                &RenderOptions {
                    episode,
                    every: every as usize,
                },
            )?;
            out!(
                "drew {} frames and {} from episode {} of {}",
                r.frames.len(),
                r.filmstrip.display(),
                r.episode,
                input.display()
            );
            Ok(())
        }
        Command::Fidelity {
            task,
            segments,
            dt,
            integrator,
            seed,
            sweep,
            divergence,
            config,
        } => {
            let config = load_config(task, config.as_ref())?;
            let mode = match (sweep, divergence) {
                (true, Some(_)) => {
                    return Err(Error::Usage(
                        "--sweep and --divergence are separate runs: give one".into(),
                    ))
                }
                (true, None) => FidelityMode::Sweep,
                (false, Some(episodes)) => FidelityMode::Divergence { episodes, seed },
                (false, None) => FidelityMode::One {
                    dt_s: dt,
                    integrator,
                    seed,
                },
            };
            out!("{}", run_fidelity(&config, segments, mode)?);
            Ok(())
        }
        Command::Reachable {
            segments,
            grid,
            targets,
            seed,
            config,
            plot,
        } => {
            let config = load_config(TaskKind::PlanarReach, config.as_ref())?;
            let r = reachable(
                &config,
                segments,
                grid,
                targets as usize,
                seed,
                plot.as_deref(),
            )?;
            out!("{}", r.summary());
            if let Some(p) = &plot {
                out!("wrote {}", p.display());
            }
            out!(
                "{}",
                serde_json::to_string(&r).map_err(|e| Error::Usage(e.to_string()))?
            );
            Ok(())
        }
        Command::Plot { run } => {
            out!("wrote {}", redraw_plots(&run)?.display());
            Ok(())
        }
        Command::BenchEnv {
            task,
            segments,
            steps,
            threads,
            envs,
            rounds,
            config,
        } => {
            let config = load_config(task, config.as_ref())?;
            let envs = envs.unwrap_or(4 * threads) as usize;
            let r = bench_env(
                &config,
                segments,
                steps as usize,
                threads as usize,
                envs,
                rounds as usize,
            )?;
            out!(
                "{} N={} ({} hinges), dt {} s {}, {} physics steps/action, {} envs on {} thread(s)",
                r.task,
                r.segments,
                4 * r.segments,
                r.physics_dt_s,
                r.integrator,
                r.substeps,
                r.envs,
                r.threads
            );
            out!(
                "  env steps/s {:>10.0}   raw mj_step/s {:>10.0}   overhead {:+.1}%   (median of {} rounds)",
                r.env_steps_per_s, r.raw_mj_steps_per_s, r.overhead_pct, r.rounds
            );
            out!(
                "{}",
                serde_json::to_string(&r)
                    .map_err(|e| complexity_curriculum::Error::Usage(e.to_string()))?
            );
            Ok(())
        }
    }
}

fn main() {
    // Before any thread starts: keep candle's learner on one thread.
    complexity_curriculum::ppo::init_threads();
    let cli = Cli::parse();
    if let Err(e) = run(cli) {
        eprintln!("error: {e}");
        std::process::exit(e.exit_code());
    }
}
