//! Helpers of the sweep tests: a tiny config, the binary, file snapshots.
#![allow(dead_code)]

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::time::SystemTime;

/// A tiny reaching setup (4 envs x 32 steps per update, 16-16 networks,
/// stages 1-2-3, a checkpoint every update): 2,048 steps take about a second.
pub const TINY: &str = "\
ppo:
  num_envs: 4
  num_steps: 32
  num_minibatches: 2
  update_epochs: 2
  actor_hidden: [16, 16]
  critic_hidden: [16, 16]
train:
  env_threads: 1
  checkpoint_every_updates: 1
  keep_checkpoints: 3
curriculum:
  stages: [1, 2, 3]
  rule: fixed
  stage_fractions: [1, 1, 1]
";

/// Writes [`TINY`] into `dir` and returns its path.
pub fn tiny_config(dir: &Path) -> PathBuf {
    let p = dir.join("tiny.yaml");
    std::fs::write(&p, TINY).unwrap();
    p
}

/// The binary.
pub fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_complexity-curriculum"))
}

/// Runs the binary with `args` and returns its output.
pub fn run(args: &[&str]) -> Output {
    bin().args(args).output().unwrap()
}

/// Runs the binary and asserts success; returns stdout.
pub fn ok(args: &[&str]) -> String {
    let out = run(args);
    assert!(
        out.status.success(),
        "{args:?}: {}\n{}",
        out.status,
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8_lossy(&out.stdout).into_owned()
}

/// `sweep plan` of `arms` x `seeds` x `steps` with the tiny config into `dir`.
pub fn plan(dir: &Path, arms: &str, seeds: u64, steps: u64) {
    let config = tiny_config(dir.parent().unwrap());
    ok(&[
        "sweep",
        "plan",
        "--task",
        "planar_reach",
        "--arms",
        arms,
        "--seeds",
        &seeds.to_string(),
        "--steps",
        &steps.to_string(),
        "--episodes",
        "4",
        "--config",
        config.to_str().unwrap(),
        "--out",
        dir.to_str().unwrap(),
    ]);
}

/// Every file under `dir` with its size and modification time.
pub fn snapshot(dir: &Path) -> BTreeMap<PathBuf, (u64, SystemTime)> {
    let mut out = BTreeMap::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap() {
            let e = e.unwrap();
            let m = e.metadata().unwrap();
            if m.is_dir() {
                stack.push(e.path());
            } else {
                out.insert(e.path(), (m.len(), m.modified().unwrap()));
            }
        }
    }
    out
}

/// compare.csv without its wall-time columns (the only ones that depend on
/// the machine's speed, named `wall*`): arm, seed, steps to each level,
/// successes and returns.
pub fn table_without_wall(csv: &Path) -> Vec<String> {
    let text = std::fs::read_to_string(csv).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let keep: Vec<usize> = (0..header.len())
        .filter(|&i| !header[i].starts_with("wall"))
        .collect();
    let kept: Vec<&str> = keep.iter().map(|&i| header[i]).collect();
    std::iter::once(kept.join(","))
        .chain(lines.map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            keep.iter().map(|&i| f[i]).collect::<Vec<_>>().join(",")
        }))
        .collect()
}

/// The steps of a run's metrics.csv rows, and the rows themselves.
pub fn metrics(run: &Path) -> (Vec<u64>, Vec<String>) {
    let text = std::fs::read_to_string(run.join("metrics.csv")).unwrap_or_default();
    let rows: Vec<String> = text.lines().skip(1).map(String::from).collect();
    let steps = rows
        .iter()
        .map(|r| r.split(',').next().unwrap().parse().unwrap())
        .collect();
    (steps, rows)
}
