//! Sweeps on a real one-node SLURM (`scripts/slurm-up.sh`; `.ci/run` starts
//! it and sets CC_SLURM=1). Without CC_SLURM the tests say so and pass; with
//! it, a SLURM that does not work fails them.

mod sweep_common;

use std::io::Write;
use std::path::Path;
use std::process::Command;
use std::sync::Mutex;
use std::time::{Duration, Instant};
use sweep_common::*;

/// One test at a time on the 2-CPU node.
static NODE: Mutex<()> = Mutex::new(());

fn slurm_or_skip(test: &str) -> bool {
    if std::env::var_os("CC_SLURM").is_none() {
        // Straight to stderr, past the test harness's capture: a skip is seen.
        let _ = writeln!(
            std::io::stderr(),
            "{test}: SKIPPED: CC_SLURM is not set (scripts/slurm-up.sh STATE starts a one-node cluster; then `. STATE/env` and CC_SLURM=1, as .ci/run does)"
        );
        return false;
    }
    let out = Command::new("sinfo").args(["-h", "-o", "%T"]).output();
    match out {
        Ok(o) if o.status.success() && !o.stdout.is_empty() => true,
        Ok(o) => panic!(
            "CC_SLURM is set but sinfo fails: {}",
            String::from_utf8_lossy(&o.stderr)
        ),
        Err(e) => panic!("CC_SLURM is set but sinfo cannot run: {e}"),
    }
}

/// The job id printed by `sweep slurm --submit`.
fn submit(dir: &Path) -> String {
    let out = ok(&[
        "sweep",
        "slurm",
        dir.to_str().unwrap(),
        "--max-parallel",
        "2",
        "--time",
        "10",
        "--submit",
    ]);
    let line = out
        .lines()
        .find(|l| l.starts_with("submitted job "))
        .unwrap_or_else(|| panic!("{out}"));
    line["submitted job ".len()..]
        .split(':')
        .next()
        .unwrap()
        .to_string()
}

/// Lines of `squeue` for `job`'s tasks.
fn queued(job: &str) -> usize {
    let out = Command::new("squeue")
        .args(["-h", "-r", "-j", job, "-o", "%i %T"])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "squeue: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8_lossy(&out.stdout).lines().count()
}

/// Waits (bounded) until SLURM has no task of `job` left.
fn wait_gone(job: &str, limit: Duration) {
    let t0 = Instant::now();
    while queued(job) > 0 {
        assert!(
            t0.elapsed() < limit,
            "job {job} still queued after {limit:?}"
        );
        std::thread::sleep(Duration::from_millis(250));
    }
}

#[test]
fn a_submitted_plan_finishes_and_gives_the_local_table() {
    if !slurm_or_skip("a_submitted_plan_finishes_and_gives_the_local_table") {
        return;
    }
    let _node = NODE.lock().unwrap_or_else(|e| e.into_inner());
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("cluster");
    let d = dir.to_str().unwrap();
    plan(&dir, "curriculum,constant", 2, 2048);
    let t0 = Instant::now();
    let job = submit(&dir);
    wait_gone(&job, Duration::from_secs(240));
    println!(
        "2 arms x 2 seeds x 2048 steps on SLURM: {:.1} s",
        t0.elapsed().as_secs_f64()
    );
    let status = ok(&["sweep", "status", d]);
    assert!(status.contains("4 entries: 4 finished"), "{status}");
    let md = ok(&["compare", "--from", d]);
    for row in [
        "| curriculum | 0 |",
        "| constant | 0 |",
        "| curriculum | 1 |",
        "| constant | 1 |",
    ] {
        assert!(md.contains(row), "{row} not in {md}");
    }
    for f in [
        "compare.csv",
        "return_vs_steps.png",
        "logs/0.log",
        "logs/3.log",
    ] {
        assert!(dir.join(f).is_file(), "{f}");
    }

    // `sweep run` on a finished entry trains nothing; resubmitting submits nothing.
    let before = snapshot(&dir);
    let out = ok(&["sweep", "run", d, "--index", "0"]);
    assert!(out.contains("nothing to do"), "{out}");
    let out = ok(&["sweep", "slurm", d, "--submit"]);
    assert!(out.contains("nothing submitted"), "{out}");
    let after = snapshot(&dir);
    let changed: Vec<_> = after
        .iter()
        .filter(|(p, m)| before.get(*p) != Some(m))
        .map(|(p, _)| p)
        .collect();
    assert_eq!(
        changed,
        [&dir.join("sweep.sbatch")],
        "only the script is rewritten"
    );

    // The same plan on this machine without SLURM: the same table.
    let local = tmp.path().join("local");
    std::fs::create_dir(&local).unwrap();
    std::fs::copy(dir.join("plan.yaml"), local.join("plan.yaml")).unwrap();
    ok(&["sweep", "local", local.to_str().unwrap(), "--jobs", "2"]);
    ok(&["compare", "--from", local.to_str().unwrap()]);
    let (a, b) = (
        table_without_wall(&dir.join("compare.csv")),
        table_without_wall(&local.join("compare.csv")),
    );
    assert_eq!(a.len(), 5);
    assert_eq!(a, b, "sweep local gives the SLURM run's table");
}

#[test]
fn a_cancelled_task_resubmitted_resumes_rather_than_restarts() {
    if !slurm_or_skip("a_cancelled_task_resubmitted_resumes_rather_than_restarts") {
        return;
    }
    let _node = NODE.lock().unwrap_or_else(|e| e.into_inner());
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("cancel");
    let d = dir.to_str().unwrap();
    let updates = 400u64;
    plan(&dir, "constant", 1, 128 * updates);
    let run_dir = dir.join("constant-seed0");
    let job = submit(&dir);
    let t0 = Instant::now();
    while metrics(&run_dir).0.len() < 10 {
        assert!(
            t0.elapsed() < Duration::from_secs(120),
            "the task made no progress"
        );
        std::thread::sleep(Duration::from_millis(50));
    }
    // The live task's folder is refused to anyone else, naming its job.
    let out = run(&["sweep", "run", d, "--index", "0"]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains(&format!("SLURM job {job}")), "{stderr}");
    let status = ok(&["sweep", "status", d]);
    assert!(
        status.contains("running") && status.contains("SLURM RUNNING"),
        "{status}"
    );

    let cancel = Command::new("scancel").arg(&job).status().unwrap();
    assert!(cancel.success());
    wait_gone(&job, Duration::from_secs(60));
    let (steps_before, rows_before) = metrics(&run_dir);
    assert!(!run_dir.join("done.json").exists(), "cancelled mid-run");
    assert!((steps_before.len() as u64) < updates, "cancelled mid-run");
    let status = ok(&["sweep", "status", d]);
    assert!(status.contains("interrupted"), "{status}");

    let again = submit(&dir);
    assert_ne!(again, job);
    wait_gone(&again, Duration::from_secs(120));
    let log = std::fs::read_to_string(dir.join("logs/0.log")).unwrap();
    assert!(
        log.contains(&format!("resuming {} from step", run_dir.display())),
        "{log}"
    );
    let (steps, rows) = metrics(&run_dir);
    assert_eq!(
        steps,
        (1..=updates).map(|u| 128 * u).collect::<Vec<u64>>(),
        "no gap, no repeat"
    );
    // The first rows are the cancelled task's, not recomputed.
    let kept = steps_before.len() - 1;
    assert_eq!(rows[..kept], rows_before[..kept]);
    assert!(run_dir.join("done.json").is_file());
    let jobs = std::fs::read_to_string(dir.join("slurm-jobs")).unwrap();
    assert_eq!(
        jobs.lines().collect::<Vec<_>>(),
        [job.as_str(), again.as_str()]
    );
}
