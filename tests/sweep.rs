//! Sweeps without SLURM: bad input, `compare` as a plan run locally that
//! grows with more seeds, `sweep run` idempotence and a killed run resuming.

mod sweep_common;

use std::time::{Duration, Instant};
use sweep_common::*;

fn assert_bad(args: &[&str], mentions: &[&str]) {
    let out = run(args);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{args:?}: {stderr}");
    for m in mentions {
        assert!(stderr.contains(m), "{args:?}: '{m}' not in: {stderr}");
    }
    assert!(!stderr.contains("panicked"), "{stderr}");
    let lines = stderr
        .lines()
        .filter(|l| !l.trim().is_empty() && !l.starts_with("For more information"))
        .count();
    assert_eq!(lines, 1, "one line: {stderr}");
}

#[test]
fn bad_plans_exit_2_naming_the_entry_and_write_nothing() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("sweep");
    let d = dir.to_str().unwrap();
    let base = [
        "sweep",
        "plan",
        "--task",
        "planar_reach",
        "--steps",
        "1000",
        "--out",
        d,
    ];
    let with = |extra: &[&'static str]| -> Vec<&str> {
        base.iter().copied().chain(extra.iter().copied()).collect()
    };
    assert_bad(
        &with(&["--arms", "curriculum,warp"]),
        &[
            "--arms",
            "warp",
            "curriculum, constant, fixed, adaptive, gap",
        ],
    );
    assert_bad(
        &with(&["--grid", "ppo.learning_rat=1e-3"]),
        &[
            "--grid",
            "no config field ppo.learning_rat",
            "learning_rate",
        ],
    );
    assert_bad(
        &with(&["--grid", "ppo.learning_rate=1e-3,-1"]),
        &[
            "entry 2 (curriculum ppo.learning_rate=-1, seed 0)",
            "0 < x <= 1",
        ],
    );
    assert_bad(&with(&["--seeds", "0"]), &["--seeds"]);
    assert!(!dir.exists(), "nothing written");

    // A plan edited by hand into something invalid: named, and nothing is
    // run, written or submitted.
    plan(&dir, "curriculum,constant", 1, 1000);
    let path = dir.join("plan.yaml");
    let good = std::fs::read_to_string(&path).unwrap();
    let edits = [
        (
            "arm: constant",
            "arm: gapp",
            vec![
                "entry 1 (gapp, seed 0)",
                "unknown arm gapp",
                "curriculum, constant",
            ],
        ),
        (
            "train.segments: 3",
            "train.segments: 99",
            vec!["entry 1 (constant, seed 0)", "train.segments"],
        ),
        (
            "run: constant-seed0",
            "run: ../outside",
            vec!["entry 1", "relative path"],
        ),
        (
            "run: constant-seed0",
            "run: curriculum-seed0",
            vec!["entry 1", "earlier entry"],
        ),
        ("steps: 1000", "steps: 0", vec!["steps = 0"]),
    ];
    for (from, to, mentions) in edits {
        assert!(good.contains(from), "{from}");
        std::fs::write(&path, good.replace(from, to)).unwrap();
        for args in [
            vec!["sweep", "run", d, "--index", "0"],
            vec!["sweep", "local", d],
            vec!["sweep", "slurm", d, "--submit"],
            vec!["compare", "--from", d],
        ] {
            assert_bad(
                &args,
                &mentions
                    .iter()
                    .copied()
                    .chain(["plan.yaml"])
                    .collect::<Vec<_>>(),
            );
        }
    }
    let entries = good.find("entries:").unwrap();
    std::fs::write(&path, format!("{}entries: []\n", &good[..entries])).unwrap();
    assert_bad(&["sweep", "run", d, "--index", "0"], &["no entries"]);
    std::fs::write(&path, &good).unwrap();
    assert_bad(
        &["sweep", "slurm", d, "--time", "1h"],
        &["--time", "HH:MM:SS"],
    );
    assert_bad(
        &["sweep", "run", d, "--index", "2"],
        &["--index 2", "0..=1"],
    );
    let mut left: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    left.sort();
    assert_eq!(left, ["plan.yaml"], "nothing but the plan was written");
}

#[test]
fn compare_is_a_plan_run_locally_and_more_seeds_train_only_the_new_ones() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("cmp");
    let d = dir.to_str().unwrap();
    let config = tiny_config(tmp.path());
    let compare = |seeds: &str| {
        ok(&[
            "compare",
            "--task",
            "planar_reach",
            "--seeds",
            seeds,
            "--steps",
            "1024",
            "--episodes",
            "4",
            "--config",
            config.to_str().unwrap(),
            "--jobs",
            "2",
            "--out",
            d,
        ])
    };
    let md = compare("1");
    assert!(
        md.contains("| curriculum | 0 |") && md.contains("| constant | 0 |"),
        "{md}"
    );
    let first = snapshot(&dir.join("curriculum-seed0"));
    let md = compare("2");
    assert!(
        md.contains("| curriculum | 1 |") && md.contains("| constant | 1 |"),
        "{md}"
    );
    assert_eq!(table_without_wall(&dir.join("compare.csv")).len(), 5);
    assert_eq!(
        first,
        snapshot(&dir.join("curriculum-seed0")),
        "seed 0 was not retrained"
    );
    // A list names fresh seeds beside the tuning ones: only seed 7 is new.
    let md = compare("0,1,7");
    assert!(
        md.contains("| curriculum | 7 |") && md.contains("| constant | 7 |"),
        "{md}"
    );
    assert_eq!(table_without_wall(&dir.join("compare.csv")).len(), 7);
    assert_eq!(first, snapshot(&dir.join("curriculum-seed0")));
    let report = std::fs::read_to_string(dir.join("compare.md")).unwrap();
    let aggregates = report
        .split("## Aggregates over seeds")
        .nth(1)
        .expect("the IQM and bootstrap table");
    for arm in ["curriculum", "constant"] {
        assert!(
            aggregates.contains(&format!("| {arm} | 3 |")),
            "{arm} over its three seeds: {aggregates}"
        );
    }
    for figure in ["top_success_vs_wall.png", "top_success_mean_vs_wall.png"] {
        let bytes = std::fs::read(dir.join(figure)).unwrap();
        assert!(bytes.starts_with(b"\x89PNG"), "{figure}");
    }
    assert_bad(
        &["compare", "--task", "planar_reach", "--seeds", "4-2"],
        &["--seeds", "above its last"],
    );
    assert_bad(
        &["compare", "--task", "planar_reach", "--seeds", "1,1"],
        &["--seeds", "twice"],
    );

    // `sweep run` on a finished entry trains nothing and writes nothing.
    let before = snapshot(&dir);
    let out = ok(&["sweep", "run", d, "--index", "0"]);
    assert!(out.contains("nothing to do"), "{out}");
    assert_eq!(before, snapshot(&dir));
    let status = ok(&["sweep", "status", d]);
    assert!(status.contains("6 entries: 6 finished"), "{status}");
}

#[test]
fn a_killed_run_resumes_from_its_checkpoint_and_takes_over_the_stale_lock() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("kill");
    let d = dir.to_str().unwrap();
    plan(&dir, "constant", 1, 128 * 400);
    let run_dir = dir.join("constant-seed0");
    let mut child = bin()
        .args(["sweep", "run", d, "--index", "0"])
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let t0 = Instant::now();
    while metrics(&run_dir).0.len() < 10 {
        assert!(t0.elapsed() < Duration::from_secs(60), "no progress");
        std::thread::sleep(Duration::from_millis(50));
    }
    // A second process on the same entry is refused while the first lives.
    let out = run(&["sweep", "run", d, "--index", "0"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("in use by process"));
    // SIGKILL, as when a node is lost: no clean stop, the lock stays behind.
    child.kill().unwrap();
    child.wait().unwrap();
    assert!(
        run_dir.join("lock").exists(),
        "a killed run leaves its lock"
    );
    let status = ok(&["sweep", "status", d]);
    assert!(status.contains("interrupted"), "{status}");
    let (steps_before, rows_before) = metrics(&run_dir);
    let out = run(&["sweep", "run", d, "--index", "0"]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{stderr}");
    assert!(
        stderr.contains("resuming") && stderr.contains("took over the stale lock"),
        "{stderr}"
    );
    let (steps, rows) = metrics(&run_dir);
    assert_eq!(
        steps,
        (1..=400).map(|u| 128 * u).collect::<Vec<u64>>(),
        "no gap, no repeat"
    );
    // The rows up to the checkpoint it resumed from are the old ones, not
    // recomputed ones (wall times would differ).
    let kept = steps_before.len() - 1;
    assert_eq!(rows[..kept], rows_before[..kept]);
    assert!(dir.join("constant-seed0/done.json").is_file());
}
