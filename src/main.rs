//! Command-line entry point: parses arguments, calls the library, prints,
//! and maps errors to exit codes (2 bad input, 130 interrupted, 1 other).

use clap::{Parser, Subcommand};
use complexity_curriculum::arm::MAX_SEGMENTS;
use complexity_curriculum::commands::bench_env::bench_env;
use complexity_curriculum::commands::mjcf::{write_mjcf, COMMITTED_SEGMENTS};
use complexity_curriculum::config::Config;
use complexity_curriculum::mujoco::Integrator;
use complexity_curriculum::task::TaskKind;
use complexity_curriculum::Result;
use std::path::PathBuf;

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
        /// Physics step to judge, s (must divide the action time).
        #[arg(long)]
        dt: f64,
        /// Integrator (the config's when omitted).
        #[arg(long, value_enum)]
        integrator: Option<Integrator>,
        /// Seed of the random action sequence.
        #[arg(long, default_value_t = 0)]
        seed: u64,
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
                    println!("wrote {}", path.display());
                }
            }
            Ok(())
        }
        Command::Fidelity {
            task,
            segments,
            dt,
            integrator,
            seed,
            config,
        } => {
            let config = load_config(task, config.as_ref())?;
            let integrator = integrator.unwrap_or(config.physics_for(segments).integrator);
            let r = complexity_curriculum::fidelity::measure(&config, segments, dt, integrator, seed)?;
            println!(
                "{} N={} dt {} s {}: backbone RMS {:.4} mm, max {:.4} mm{} -> {}",
                r.task,
                r.segments,
                r.physics_dt_s,
                r.integrator,
                r.backbone_rms_mm,
                r.backbone_max_mm,
                r.block_rms_mm
                    .map(|b| format!("; block RMS {b:.4} mm, max {:.4} mm, travel {:.1} mm", r.block_max_mm.unwrap_or(0.0), r.block_travel_mm.unwrap_or(0.0)))
                    .unwrap_or_default(),
                if r.faithful { "faithful" } else { "NOT faithful" }
            );
            println!("{}", serde_json::to_string(&r).map_err(|e| complexity_curriculum::Error::Usage(e.to_string()))?);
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
            println!(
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
            println!(
                "  env steps/s {:>10.0}   raw mj_step/s {:>10.0}   overhead {:+.1}%   (median of {} rounds)",
                r.env_steps_per_s, r.raw_mj_steps_per_s, r.overhead_pct, r.rounds
            );
            println!(
                "{}",
                serde_json::to_string(&r)
                    .map_err(|e| complexity_curriculum::Error::Usage(e.to_string()))?
            );
            Ok(())
        }
    }
}

fn main() {
    let cli = Cli::parse();
    if let Err(e) = run(cli) {
        eprintln!("error: {e}");
        std::process::exit(e.exit_code());
    }
}
