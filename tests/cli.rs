//! The command line as a user meets it: outputs, messages and exit codes.

use std::process::Command;

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_complexity-curriculum"))
}

#[test]
fn mjcf_writes_the_named_scene_that_loads() {
    let dir = tempfile::tempdir().unwrap();
    let out = bin()
        .args(["mjcf", "--task", "planar_reach", "--segments", "5", "--out"])
        .arg(dir.path())
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let xml = std::fs::read_to_string(dir.path().join("planar_reach_n05.xml")).unwrap();
    assert!(xml.starts_with("<!--") && xml.contains("N = 5 segments per actuator"));
    let model = complexity_curriculum::mujoco::Model::from_xml(&xml).unwrap();
    assert_eq!(model.hinge_joints().len(), 20);
    // Only the one file, no temporary left behind.
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
}

fn assert_usage_error(args: &[&str], mentions: &[&str]) {
    let out = bin().args(args).output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "args {args:?}: {stderr}");
    for m in mentions {
        assert!(stderr.contains(m), "args {args:?}: '{m}' not in: {stderr}");
    }
    assert!(!stderr.contains("panicked"), "{stderr}");
}

#[test]
fn bad_arguments_exit_2_naming_the_argument_and_write_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("scenes");
    let out = out.to_str().unwrap();
    assert_usage_error(
        &[
            "mjcf",
            "--task",
            "planar_reach",
            "--segments",
            "0",
            "--out",
            out,
        ],
        &["--segments", "1..=23"],
    );
    assert_usage_error(
        &[
            "mjcf",
            "--task",
            "planar_reach",
            "--segments",
            "24",
            "--out",
            out,
        ],
        &["--segments", "1..=23"],
    );
    assert_usage_error(
        &[
            "mjcf",
            "--task",
            "juggling",
            "--segments",
            "5",
            "--out",
            out,
        ],
        &[
            "--task",
            "planar_reach",
            "block_push",
            "planar_reach_obstacle",
        ],
    );
    assert!(
        !dir.path().join("scenes").exists(),
        "a failed command left output"
    );
    assert_usage_error(
        &[
            "mjcf",
            "--task",
            "planar_reach",
            "--segments",
            "5",
            "--out",
            "/proc/no/such/dir",
        ],
        &["/proc/no/such/dir"],
    );
    // The floor's perturbations: a count in range, on a task with outcomes.
    let fidelity = |task: &'static str, k: &'static str| {
        [
            "fidelity",
            "--task",
            task,
            "--segments",
            "2",
            "--floor-perturbations",
            k,
        ]
    };
    assert_usage_error(
        &fidelity("in_hand_manipulation", "0"),
        &["--floor-perturbations", "1..=64"],
    );
    assert_usage_error(
        &fidelity("block_push", "4"),
        &[
            "--floor-perturbations",
            "planar_reach_obstacle",
            "in_hand_manipulation",
        ],
    );
}

#[test]
fn reachable_and_plot_refuse_bad_input_with_exit_2() {
    assert_usage_error(&["reachable", "--grid", "1"], &["--grid", "2..=21"]);
    assert_usage_error(&["reachable", "--segments", "0"], &["--segments"]);
    let obstacle = [
        "reachable",
        "--task",
        "planar_reach_obstacle",
        "--grid",
        "2",
    ];
    assert_usage_error(
        &[&obstacle[..], &["--two-phase", "50,100"]].concat(),
        &["--two-phase", "1..=99", "100"],
    );
    assert_usage_error(
        &[&obstacle[..], &["--candidates", "0"]].concat(),
        &["--candidates", "1..=64"],
    );
    assert_usage_error(
        &["reachable", "--task", "block_push", "--grid", "2"],
        &["planar_reach_obstacle", "block_push"],
    );
    assert_usage_error(
        &["plot", "--run", "/proc/no/such/run"],
        &["/proc/no/such/run"],
    );
}

#[test]
fn a_config_with_an_unknown_key_or_bad_value_is_rejected_by_field_name() {
    let dir = tempfile::tempdir().unwrap();
    let cfg = dir.path().join("c.yaml");
    std::fs::write(&cfg, "env:\n  action_time_sec: 0.01\n").unwrap();
    let run = |cfg: &std::path::Path| {
        bin()
            .args(["mjcf", "--task", "planar_reach", "--segments", "2", "--out"])
            .arg(dir.path().join("o"))
            .arg("--config")
            .arg(cfg)
            .output()
            .unwrap()
    };
    let out = run(&cfg);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("action_time_sec"));
    std::fs::write(&cfg, "physics:\n  physics_dt_s: 0.003\n").unwrap();
    let out = run(&cfg);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("physics.physics_dt_s") && err.contains("divisor"),
        "{err}"
    );
    std::fs::write(&cfg, "env:\n  action_noise_std: 1.5\n").unwrap();
    let out = run(&cfg);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("env.action_noise_std") && err.contains("0 <= x <= 1"),
        "{err}"
    );
    assert!(!dir.path().join("o").exists());
}

#[test]
fn a_config_with_the_gone_rollout_keys_loads_with_one_note_per_key() {
    let dir = tempfile::tempdir().unwrap();
    let cfg = dir.path().join("old.yaml");
    std::fs::write(
        &cfg,
        "ppo:\n  overlap: true\nrollout:\n  mode: overlap\n  overlap_decoupled: false\n",
    )
    .unwrap();
    let out = bin()
        .args(["mjcf", "--task", "planar_reach", "--segments", "2", "--out"])
        .arg(dir.path().join("o"))
        .arg("--config")
        .arg(&cfg)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{err}");
    for key in ["rollout.mode", "rollout.overlap_decoupled", "ppo.overlap"] {
        let notes = err
            .lines()
            .filter(|l| l.contains(&format!(": {key} is gone")))
            .count();
        assert_eq!(notes, 1, "{key}: {err}");
    }
    assert!(err.contains("ignored"), "{err}");
    assert!(dir.path().join("o").join("planar_reach_n02.xml").is_file());
}

/// `export --random` of `episodes` episodes of `task` at N=2 into `mcap`;
/// returns its stdout.
fn export_random(task: &str, episodes: &str, mcap: &std::path::Path) -> String {
    let out = bin()
        .args([
            "export",
            "--random",
            "--task",
            task,
            "--segments",
            "2",
            "--episodes",
            episodes,
            "--out",
        ])
        .arg(mcap)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8_lossy(&out.stdout).into_owned()
}

/// `render --in mcap --out frames` succeeds and draws a filmstrip.
fn render_filmstrip(mcap: &std::path::Path, frames: &std::path::Path) {
    let out = bin()
        .args(["render", "--in"])
        .arg(mcap)
        .arg("--out")
        .arg(frames)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(frames.join("ep000_filmstrip.png").metadata().unwrap().len() > 10_000);
}

#[test]
fn the_obstacle_task_exports_its_obstacle_and_renders() {
    let dir = tempfile::tempdir().unwrap();
    let mcap = dir.path().join("obstacle.mcap");
    export_random("planar_reach_obstacle", "1", &mcap);
    let rec = complexity_curriculum::record::read_recording(&mcap).unwrap();
    assert_eq!(rec.task, "planar_reach_obstacle");
    assert_eq!(rec.episodes[0].frames.len(), 100);
    let state = &rec.episodes[0].states[0];
    let names: Vec<&str> = state.observation.iter().map(|(n, _)| n.as_str()).collect();
    assert_eq!(names.last(), Some(&"tip_orientation_error_rad"));
    // The obstacle: a 1 cm radius, 3 cm long cylinder across the reaching
    // plane (world x), centred 1.5 cm lateral (world y) and 6 cm along
    // (world -z) in every frame.
    for f in &rec.episodes[0].frames {
        let o = f.obstacle.expect("an obstacle in every frame");
        assert!((o.radius_m - 0.01).abs() < 1e-12);
        let centre: Vec<f64> = (0..3).map(|i| (o.from_m[i] + o.to_m[i]) / 2.0).collect();
        for (c, want) in centre.iter().zip([0.0, 0.015, -0.06]) {
            assert!((c - want).abs() < 1e-9, "centre {centre:?}");
        }
        assert!(((o.to_m[0] - o.from_m[0]).abs() - 0.03).abs() < 1e-9);
        assert!((o.to_m[1] - o.from_m[1]).abs() < 1e-9 && (o.to_m[2] - o.from_m[2]).abs() < 1e-9);
    }
    let frames = dir.path().join("frames");
    render_filmstrip(&mcap, &frames);
}

#[test]
fn export_random_then_render_and_a_truncated_recording_is_an_error() {
    let dir = tempfile::tempdir().unwrap();
    let mcap = dir.path().join("push.mcap");
    assert!(export_random("block_push", "2", &mcap).contains("400 messages"));
    let rec = complexity_curriculum::record::read_recording(&mcap).unwrap();
    assert_eq!(rec.episodes.len(), 2);
    assert_eq!(rec.episodes[0].frames.len(), 100);
    // 4N + 2 arm points: base, 8 hinges, tip.
    assert_eq!(rec.episodes[0].frames[0].arm_points_m.len(), 10);

    let frames = dir.path().join("frames");
    render_filmstrip(&mcap, &frames);
    assert_usage_error(
        &[
            "render",
            "--in",
            mcap.to_str().unwrap(),
            "--out",
            frames.to_str().unwrap(),
            "--episode",
            "9",
        ],
        &["episode", "2 episodes"],
    );

    let bytes = std::fs::read(&mcap).unwrap();
    let cut = dir.path().join("cut.mcap");
    std::fs::write(&cut, &bytes[..bytes.len() / 2]).unwrap();
    let out = bin()
        .args(["render", "--in"])
        .arg(&cut)
        .arg("--out")
        .arg(dir.path().join("x"))
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "a damaged input file: {err}");
    assert!(!err.contains("panicked"), "{err}");
    assert!(err.contains("cut.mcap"), "{err}");
}

#[test]
fn a_closed_stdout_ends_the_command_quietly_not_with_a_panic() {
    // `complexity-curriculum layout ... | head -1`: the reader is gone
    // before the command writes (closed before it starts, so no race).
    let (reader, writer) = std::io::pipe().unwrap();
    drop(reader);
    let out = bin()
        .args(["layout", "--task", "planar_reach"])
        .stdout(writer)
        .stderr(std::process::Stdio::piped())
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!stderr.contains("panicked"), "{stderr}");
    assert_eq!(out.status.code(), Some(141), "{stderr}");
}

#[test]
fn train_resume_on_a_folder_another_live_process_holds_exits_2_naming_it() {
    use complexity_curriculum::config::Config;
    use complexity_curriculum::run::{LockOwner, LOCK_FILE};
    use complexity_curriculum::task::TaskKind;
    let dir = tempfile::tempdir().unwrap();
    let config = Config::default_for(TaskKind::PlanarReach);
    std::fs::write(dir.path().join("config.yaml"), config.to_yaml()).unwrap();
    let mut other = Command::new("sleep").arg("30").spawn().unwrap();
    let owner = LockOwner {
        pid: other.id(),
        slurm_job_id: Some("4242".into()),
        ..LockOwner::current()
    };
    std::fs::write(dir.path().join(LOCK_FILE), owner.to_yaml()).unwrap();
    let out = bin()
        .args(["train", "--resume"])
        .arg(dir.path())
        .output()
        .unwrap();
    other.kill().unwrap();
    other.wait().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(
        stderr.contains(&format!("process {}", other.id())) && stderr.contains("SLURM job 4242"),
        "{stderr}"
    );
    assert!(
        dir.path().join(LOCK_FILE).exists(),
        "the owner's lock stays"
    );
    assert!(!dir.path().join("metrics.csv").exists(), "nothing written");
}

/// A config for runs of a few seconds: 4 envs x 32 steps per update.
const TINY_CONFIG: &str = "ppo:\n  num_envs: 4\n  num_steps: 32\n  num_minibatches: 2\n  update_epochs: 1\n  actor_hidden: [8]\n  critic_hidden: [8]\ntrain:\n  env_threads: 1\n  checkpoint_every_updates: 1\n  keep_checkpoints: 5\n";

#[test]
fn train_resume_skips_a_damaged_newest_checkpoint_saying_which_and_why() {
    let dir = tempfile::tempdir().unwrap();
    let cfg = dir.path().join("tiny.yaml");
    std::fs::write(&cfg, TINY_CONFIG).unwrap();
    let run = dir.path().join("run");
    let out = bin()
        .args(["train", "--task", "planar_reach", "--segments", "1"])
        .args(["--steps", "256", "--config"])
        .arg(&cfg)
        .arg("--out")
        .arg(&run)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let newest = run.join("checkpoints/update-000002.safetensors");
    let bytes = std::fs::read(&newest).unwrap();
    std::fs::write(&newest, &bytes[..100]).unwrap();
    let out = bin()
        .args(["train", "--steps", "384", "--resume"])
        .arg(&run)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{stderr}");
    assert!(
        stderr.contains("skipping an unreadable checkpoint")
            && stderr.contains("update-000002.safetensors")
            && stderr.contains("resuming from")
            && stderr.contains("update-000001.safetensors")
            && stderr.contains("step 128"),
        "{stderr}"
    );
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(stdout.contains("384 steps"), "{stdout}");
    assert!(!run.join("lock").exists());
}

#[test]
fn an_input_file_of_the_wrong_kind_is_bad_input_exit_2_naming_it() {
    use complexity_curriculum::config::Config;
    use complexity_curriculum::task::TaskKind;
    let dir = tempfile::tempdir().unwrap();
    let yaml = dir.path().join("settings.yaml");
    std::fs::write(&yaml, Config::default_for(TaskKind::PlanarReach).to_yaml()).unwrap();
    let frames = dir.path().join("frames");
    let frames = frames.to_str().unwrap();
    let yaml_s = yaml.to_str().unwrap();
    // A YAML file given as a recording.
    assert_usage_error(
        &["render", "--in", yaml_s, "--out", frames],
        &["settings.yaml"],
    );
    assert!(!std::path::Path::new(frames).exists(), "nothing written");
    // A YAML file given as a checkpoint of a run folder.
    let run = dir.path().join("run");
    std::fs::create_dir(&run).unwrap();
    std::fs::copy(&yaml, run.join("config.yaml")).unwrap();
    assert_usage_error(
        &[
            "eval",
            "--run",
            run.to_str().unwrap(),
            "--checkpoint",
            yaml_s,
        ],
        &["settings.yaml"],
    );
    // A checkpoint file that does not exist.
    assert_usage_error(
        &[
            "eval",
            "--run",
            run.to_str().unwrap(),
            "--checkpoint",
            "/proc/no/such.safetensors",
        ],
        &["/proc/no/such.safetensors"],
    );
}

/// A tiny pushing run (two updates, evaluated at its end) in `dir/run`.
fn tiny_push_run(dir: &std::path::Path) -> std::path::PathBuf {
    let cfg = dir.join("tiny.yaml");
    std::fs::write(
        &cfg,
        format!("{TINY_CONFIG}  eval_every_steps: 128\n  eval_episodes: 4\n"),
    )
    .unwrap();
    let run = dir.join("run");
    let out = bin()
        .args(["train", "--task", "block_push", "--segments", "2"])
        .args(["--steps", "256", "--config"])
        .arg(&cfg)
        .arg("--out")
        .arg(&run)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    run
}

#[test]
fn diagnose_draws_the_signals_and_the_failure_map_of_runs_side_by_side() {
    let dir = tempfile::tempdir().unwrap();
    let run = tiny_push_run(dir.path());
    let prefix = dir.path().join("figs/both");
    let out = bin()
        .args(["diagnose", "--episodes", "6", "--segments", "2", "--run"])
        .arg(&run)
        .arg("--run")
        .arg(&run)
        .arg("--out")
        .arg(&prefix)
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(
        stdout.contains("| run | steps |") && stdout.contains("at N=2 (6)"),
        "{stdout}"
    );
    for f in ["both-signals.png", "both-failures.png"] {
        let png = std::fs::read(dir.path().join("figs").join(f)).unwrap();
        assert!(png.starts_with(b"\x89PNG"), "{f}");
    }
    // Every evaluated episode of both runs, one CSV row each.
    let csv = std::fs::read_to_string(dir.path().join("figs/both-episodes.csv")).unwrap();
    let rows: Vec<&str> = csv.lines().collect();
    assert!(
        rows[0].starts_with("run,start_lateral_cm,start_along_cm,success"),
        "{csv}"
    );
    assert_eq!(rows.len(), 1 + 2 * 6, "{csv}");
    assert!(
        rows[1..]
            .iter()
            .all(|r| r.ends_with(|c: char| c.is_ascii_digit())),
        "{csv}"
    );
    // One JSON line per run, with the episodes' success.
    let json: Vec<&str> = stdout.lines().filter(|l| l.starts_with('{')).collect();
    assert_eq!(json.len(), 2);
    assert!(json[0].contains("\"segments\":2"));
    // A folder that is no run: one line, exit 2.
    assert_usage_error(
        &[
            "diagnose",
            "--run",
            dir.path().join("figs").to_str().unwrap(),
        ],
        &["config.yaml"],
    );
}

#[test]
fn bench_env_profiles_the_physics_and_replays_a_policy() {
    let dir = tempfile::tempdir().unwrap();
    let run = tiny_push_run(dir.path());
    let out = bin()
        .args(["bench-env", "--task", "block_push", "--segments", "2"])
        .args(["--steps", "200", "--rounds", "1", "--profile", "--run"])
        .arg(&run)
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(stdout.contains("recorded actions"), "{stdout}");
    // (No "inertia": while the arm touches nothing the step builds no mass
    // matrix of the scene, its island solves the block.)
    for section in ["kinematics", "collision", "constraint solve", "integrate"] {
        assert!(stdout.contains(section), "{section}: {stdout}");
    }
    // The block rests on the floor: at least its four corner contacts.
    let json = stdout.lines().find(|l| l.starts_with('{')).unwrap();
    let v: serde_json::Value = serde_json::from_str(json).unwrap();
    assert!(v["profile"]["contacts"].as_f64().unwrap() >= 4.0, "{json}");
    // The run's task must be the one asked for.
    assert_usage_error(
        &[
            "bench-env",
            "--task",
            "planar_reach",
            "--segments",
            "2",
            "--run",
            run.to_str().unwrap(),
        ],
        &["--task planar_reach", "block_push"],
    );
}
