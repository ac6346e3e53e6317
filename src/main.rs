//! Command-line entry point: the top parser over the commands' flags
//! (`commands::*_cmd`), dispatch, printing, and exit codes (2 bad input,
//! 130 interrupted, 1 other).

use clap::{Parser, Subcommand};
use complexity_curriculum::commands::{
    arc_cmd, bench_env_cmd, bench_train_cmd, bench_update_cmd, compare_cmd, diagnose_cmd, eval_cmd,
    export_cmd, fidelity_cmd, layout_cmd, mjcf_cmd, plot_cmd, reachable_cmd, render_cmd, sweep_cmd,
    train_cmd,
};
use std::io::Write;

/// The allocator: glibc's returned the update's ~100 KB buffers to the OS
/// after every minibatch and faulted them back in (15-20 % of an update,
/// issue 22). mimalloc keeps freed memory for reuse.
#[global_allocator]
static ALLOCATOR: mimalloc::MiMalloc = mimalloc::MiMalloc;

/// The command line (`--help` shows these doc comments).
#[derive(Parser)]
#[command(
    name = "complexity-curriculum",
    version,
    about = "PPO for soft robotic arms with a curriculum over simulation fidelity"
)]
struct Cli {
    #[command(subcommand)]
    /// The command to run.
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Write the MJCF scene of a task at N segments per actuator.
    Mjcf(mjcf_cmd::MjcfArgs),
    /// Train PPO (task defaults need no other argument).
    Train(train_cmd::TrainArgs),
    /// Evaluate a run's deterministic policy on fresh episodes at any N.
    Eval(eval_cmd::EvalArgs),
    /// Print a task's observation layout (field, indices, meaning) as markdown.
    Layout(layout_cmd::LayoutArgs),
    /// Arms side by side (curriculum vs constant top N, same seeds): a
    /// sweep planned and run on this machine, or --from a sweep folder.
    Compare(compare_cmd::CompareArgs),
    /// Sweeps as a folder with a plan, run one entry at a time, locally or
    /// as a SLURM job array.
    Sweep(sweep_cmd::SweepArgs),
    /// Record rollouts as MCAP (open in Foxglove: 3D panel, topic /scene).
    Export(export_cmd::ExportArgs),
    /// Draw PNG frames and a filmstrip of an episode from an MCAP recording or a run.
    Render(render_cmd::RenderArgs),
    /// Reaching (with or without the obstacle): the share of targets some
    /// constant or two-phase action reaches in an episode, under the task's
    /// action noise (a success rate any policy can attain under the torque ramp).
    Reachable(reachable_cmd::ReachableArgs),
    /// Redraw a run's plots/training.png from its metrics.csv.
    Plot(plot_cmd::PlotArgs),
    /// Measure env steps per second against a bare mj_step loop on the same model.
    BenchEnv(bench_env_cmd::BenchEnvArgs),
    /// The PPO update alone on a synthetic rollout: us per env step, GFLOP/s
    /// and the time per minibatch by phase, per learner thread count.
    BenchUpdate(bench_update_cmd::BenchUpdateArgs),
    /// Training steps/s of the rollout workers, with the time per step split
    /// by thread (physics, observation, inference, update, waiting).
    BenchTrain(bench_train_cmd::BenchTrainArgs),
    /// A free arm's tip under a pure moment against the closed-form arc, at
    /// several N (either axis of a finger).
    Arc(arc_cmd::ArcArgs),
    /// Error of a physics step against the same scene at 0.1 ms (JSON line).
    Fidelity(fidelity_cmd::FidelityArgs),
    /// Why a run stalls: its learning signals over training and where its
    /// policy fails (figures and a table), for one run or several side by side.
    Diagnose(diagnose_cmd::DiagnoseArgs),
}

/// Prints one line to stdout, ending the program quietly when the reader
/// has gone (`eval ... | head -1`): `println!` panics on a broken pipe.
fn print_line(line: &str) {
    let mut stdout = std::io::stdout().lock();
    if let Err(e) = stdout
        .write_all(line.as_bytes())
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

fn run(command: &Command) -> complexity_curriculum::Result<()> {
    let out = &mut |line: &str| print_line(line);
    match command {
        Command::Mjcf(a) => mjcf_cmd::run(a, out),
        Command::Train(a) => train_cmd::run(a, out),
        Command::Eval(a) => eval_cmd::run(a, out),
        Command::Layout(a) => layout_cmd::run(a, out),
        Command::Compare(a) => compare_cmd::run(a, out),
        Command::Sweep(a) => sweep_cmd::run(a, out),
        Command::Export(a) => export_cmd::run(a, out),
        Command::Render(a) => render_cmd::run(a, out),
        Command::Reachable(a) => reachable_cmd::run(a, out),
        Command::Plot(a) => plot_cmd::run(a, out),
        Command::BenchEnv(a) => bench_env_cmd::run(a, out),
        Command::BenchUpdate(a) => bench_update_cmd::run(a, out),
        Command::BenchTrain(a) => bench_train_cmd::run(a, out),
        Command::Arc(a) => arc_cmd::run(a, out),
        Command::Fidelity(a) => fidelity_cmd::run(a, out),
        Command::Diagnose(a) => diagnose_cmd::run(a, out),
    }
}

fn main() {
    // Before any thread starts: keep candle's learner on one thread.
    complexity_curriculum::ppo::init_threads();
    let cli = Cli::parse();
    if let Err(e) = run(&cli.command) {
        eprintln!("error: {e}");
        std::process::exit(e.exit_code());
    }
}
