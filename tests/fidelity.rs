//! The measured default physics is faithful, and the scene options it relies
//! on do not change the physics.
//!
//! The measurements behind the table in `fidelity::default_physics` are
//! commands and benches, not tests (minutes at N=20):
//!
//! ```sh
//! complexity-curriculum fidelity --task block_push --segments 20 --sweep
//! complexity-curriculum fidelity --task block_push --segments 20 --divergence 1000
//! cargo bench --bench physics     # default vs 1 ms Euler, side by side
//! cargo test --release --test fidelity -- --ignored --nocapture options_report
//! ```

use complexity_curriculum::config::{Auto, Config};
use complexity_curriculum::env::EnvModel;
use complexity_curriculum::fidelity::{
    self, default_physics, measure_default, Reference, DEFAULT_SEEDS,
};
use complexity_curriculum::mujoco::{Data, Integrator};
use complexity_curriculum::mujoco::{Jacobian, Solver};
use complexity_curriculum::task::TaskKind;

#[test]
fn every_default_setting_is_faithful_at_n_2_10_20() {
    // The obstacle's judge sets apart episodes whose outcome (which side
    // of the obstacle) differs from the reference's (`fidelity::outcome`);
    // the hand's cube fates are reported.
    for task in TaskKind::ALL {
        let config = Config::default_for(task);
        for n in [2, 10, 20] {
            let r = measure_default(&config, n, DEFAULT_SEEDS).unwrap();
            eprintln!("{}", serde_json::to_string(&r).unwrap());
            assert!(r.faithful, "{task} N={n}: {r:?}");
            assert!(r.seeds.len() == DEFAULT_SEEDS, "{task} N={n}: {r:?}");
            if task == TaskKind::InHandManipulation {
                // Every random episode's cube fate, reported beside the
                // floor (not gating: `fidelity::cube_fate`).
                let o = r.outcome.as_ref().expect("the hand's cube fates");
                assert_eq!(o.episodes, DEFAULT_SEEDS * 4, "{o:?}");
                assert_eq!(o.reference.values().sum::<usize>(), o.episodes, "{o:?}");
                assert!(!r.outcome_gates);
            }
        }
    }
}

#[test]
fn the_table_divides_the_action_time_and_uses_the_next_larger_entry() {
    for task in TaskKind::ALL {
        let config = Config::default_for(task);
        for n in 1..=complexity_curriculum::arm::MAX_SEGMENTS {
            let p = default_physics(task, n);
            let ratio = config.env.action_time_s / p.physics_dt_s;
            assert!((ratio - ratio.round()).abs() < 1e-9, "{task} N={n}: {p:?}");
            assert_eq!(config.physics_for(n).physics_dt_s, p.physics_dt_s);
            // Between entries: the next larger entry's step (the tables
            // hold N = 1, 2, 5, 10, 15, 20), which was judged on a finer arm.
            let entry = [1, 2, 5, 10, 15, 20]
                .into_iter()
                .find(|&e| e >= n)
                .unwrap_or(20);
            assert_eq!(p, default_physics(task, entry), "{task} N={n}");
        }
        assert_eq!(default_physics(task, 3), default_physics(task, 5));
        assert_eq!(default_physics(task, 23), default_physics(task, 20));
    }
}

#[test]
fn the_obstacle_judge_sets_apart_episodes_gone_another_way() {
    // mj_step's order at 10/3 ms lets the contacts chatter (the folded
    // default does not): the arm flips between lying against the obstacle
    // and reaching round it, which the judge reports as a changed outcome,
    // judging the bounds on the agreeing episodes only.
    let mut chatter = Config::default_for(TaskKind::PlanarReachObstacle);
    chatter.physics.fold_damping = false;
    chatter.physics.physics_dt_s = Auto::Fixed(0.01 / 3.0);
    let r = fidelity::measure(&chatter, 5, 0.01 / 3.0, Integrator::Euler, 0).unwrap();
    eprintln!("{}", serde_json::to_string(&r).unwrap());
    let o = r.outcome.as_ref().expect("the obstacle's outcomes");
    assert_eq!(o.episodes, 14, "{o:?}");
    assert!(o.differs_share > o.floor_share, "{o:?}");
    assert!(!r.faithful);
    // The set-apart seeds are replaced by the next agreeing ones.
    let apart: Vec<u64> = o
        .differing
        .iter()
        .filter_map(|d| d.strip_prefix("seed ")?.split(':').next()?.parse().ok())
        .collect();
    assert!(!apart.is_empty(), "{o:?}");
    assert_eq!(r.seeds.len(), DEFAULT_SEEDS);
    assert!(r.seeds.iter().all(|s| !apart.contains(s)), "{r:?}");
    // Folded, nothing goes another way, and the floor agrees.
    let ok = measure_default(&Config::default_for(TaskKind::PlanarReachObstacle), 5, 3).unwrap();
    let o = ok.outcome.as_ref().unwrap();
    assert!(
        o.differing.is_empty() && o.floor_differing.is_empty(),
        "{o:?}"
    );
    assert!(o.reference.len() > 1, "free, near and round arms: {o:?}");
    assert!(ok.faithful, "{ok:?}");
}

#[test]
fn a_deeper_floor_names_the_fates_no_perturbation_explains() {
    // The hand at N=2, its default step, the floor from three perturbed
    // runs of every episode: the floor's changes say how many of the three
    // turned the episode, and every fate the floor does not explain is one
    // of the differing ones, with the same change.
    let config = Config::default_for(TaskKind::InHandManipulation);
    let dt = config.physics_for(2).physics_dt_s;
    let r = fidelity::measure_with_floor(&config, 2, dt, Integrator::Euler, 0, 3).unwrap();
    eprintln!("{}", serde_json::to_string(&r).unwrap());
    let o = r.outcome.as_ref().expect("the hand's cube fates");
    assert_eq!(o.floor_perturbations, 3);
    assert_eq!(o.episodes, DEFAULT_SEEDS * 4);
    for change in &o.floor_differing {
        let count = change.rsplit('(').next().unwrap_or_default();
        assert!(
            ["1 of 3)", "2 of 3)", "3 of 3)"].contains(&count),
            "{change}"
        );
    }
    assert!(
        (o.floor_share - o.floor_differing.len() as f64 / o.episodes as f64).abs() < 1e-12,
        "{o:?}"
    );
    for u in &o.unexplained {
        assert!(o.differing.contains(u), "{u} not among {:?}", o.differing);
    }
    // The one-perturbation floor's draw is the first of the three: an
    // episode it turned is turned here too.
    let single = fidelity::measure(&config, 2, dt, Integrator::Euler, 0).unwrap();
    let single = single.outcome.unwrap();
    assert_eq!(single.floor_perturbations, 1);
    for change in &single.floor_differing {
        let label = change.split(':').next().unwrap();
        assert!(
            o.floor_differing
                .iter()
                .any(|c| c.split(':').next() == Some(label)),
            "{change} vs {:?}",
            o.floor_differing
        );
    }
}

#[test]
fn the_reference_judged_against_itself_has_no_error() {
    let config = Config::default_for(TaskKind::PlanarReach);
    let reference = Reference::new(&config, 2, 0, 1).unwrap();
    // The candidate keeps the config's options (spring midpoint 0.3 x
    // 0.1 ms): at the reference step they move the backbone by under 2% of
    // the 0.5 mm tolerance (measured 0.007 mm).
    let r = reference
        .judge(fidelity::REFERENCE_DT_S, Integrator::Euler)
        .unwrap();
    assert!(r.backbone_max_mm < 0.01, "{r:?}");
}

#[test]
fn pgs_pushes_the_block_along_the_same_path_as_newton() {
    // The solver is a cost option, not physics: PGS at the reference step
    // against the Newton reference, on a skin soft enough for PGS's 100
    // sweeps. On the default [0.95, 0.99] they leave PGS 0.79 mm RMS off
    // (measured), which is why PGS solves only the block's resting contacts
    // (`physics.resting_solver`, tests/contact.rs), whose floor is soft.
    let mut config = Config::default_for(TaskKind::BlockPush);
    config.contact.impedance = [0.9, 0.95];
    config.physics.solver = Solver::Pgs;
    config.physics.spring_midpoint = 0.0;
    let reference = Reference::new(&config, 2, 0, 1).unwrap();
    let r = reference
        .judge(fidelity::REFERENCE_DT_S, Integrator::Euler)
        .unwrap();
    assert!(r.block_max_mm.unwrap() < 0.01, "{r:?}");
    assert!(r.backbone_max_mm < 0.01, "{r:?}");
}

#[test]
fn only_the_block_and_the_floor_touch_at_rest() {
    for task in TaskKind::ALL {
        let model = EnvModel::build(&Config::default_for(task), 5).unwrap();
        let mut data = Data::new(model.model.clone()).unwrap();
        model.settled.restore(&mut data);
        data.forward().unwrap();
        // Reaching has collisions off; pushing only the block's four floor
        // corners (the arm lies on the floor's height but is masked out);
        // the obstacle, tangent to the rest arm, at most touches it.
        match task {
            TaskKind::PlanarReachObstacle => {
                let obstacle = model.model.geom("obstacle").unwrap();
                for c in data.contacts() {
                    assert!(c.geoms.contains(&obstacle), "{task}: {c:?}");
                    assert!(c.dist_m.abs() < 1e-6, "{task}: {c:?}");
                }
            }
            TaskKind::BlockPush => assert_eq!(data.ncon(), 4, "{task}"),
            TaskKind::PlanarReach => assert_eq!(data.ncon(), 0, "{task}"),
            // The cube rests on the palm's ring alone; no finger touches it.
            TaskKind::InHandManipulation => {
                let cube = model.model.geom("cube").unwrap();
                assert_eq!(data.ncon(), 8, "{task}: {:?}", data.contacts());
                for c in data.contacts() {
                    assert!(c.geoms.contains(&cube), "{task}: {c:?}");
                }
            }
        }
    }
}

fn segment_list() -> Vec<usize> {
    std::env::var("FIDELITY_N")
        .unwrap_or_else(|_| "2,5,10,15,20".into())
        .split(',')
        .filter_map(|s| s.trim().parse().ok())
        .collect()
}

fn task_list() -> Vec<TaskKind> {
    match std::env::var("FIDELITY_TASK").as_deref() {
        Ok("planar_reach") => vec![TaskKind::PlanarReach],
        Ok("block_push") => vec![TaskKind::BlockPush],
        Ok("planar_reach_obstacle") => vec![TaskKind::PlanarReachObstacle],
        Ok("in_hand_manipulation") => vec![TaskKind::InHandManipulation],
        _ => TaskKind::ALL.to_vec(),
    }
}

#[test]
fn a_fixed_step_is_used_as_given() {
    let mut config = Config::default_for(TaskKind::PlanarReach);
    config.physics.physics_dt_s = Auto::Fixed(0.001);
    assert_eq!(config.physics_for(20).physics_dt_s, 0.001);
    assert_eq!(config.substeps(20), 10);
}

#[test]
#[ignore = "minutes: the fidelity of each scene option (their speed: cargo bench --bench physics)"]
fn options_report() {
    for task in task_list() {
        for n in segment_list() {
            let base = Config::default_for(task);
            let mut variants: Vec<(&str, Config)> = vec![("default", base.clone())];
            let mut add = |name, f: &dyn Fn(&mut Config)| {
                let mut c = base.clone();
                f(&mut c);
                variants.push((name, c));
            };
            add("newton", &|c| c.physics.solver = Solver::Newton);
            add("cg", &|c| c.physics.solver = Solver::Cg);
            add("jacobian_dense", &|c| c.physics.jacobian = Jacobian::Dense);
            add("jacobian_sparse", &|c| {
                c.physics.jacobian = Jacobian::Sparse
            });
            add("iterations_20", &|c| c.physics.solver_iterations = 20);
            add("tolerance_1e-6", &|c| c.physics.solver_tolerance = 1e-6);
            for (name, c) in &variants {
                let f = measure_default(c, n, DEFAULT_SEEDS).unwrap();
                println!(
                    "{}",
                    serde_json::json!({
                        "task": task.name(), "segments": n, "option": name,
                        "backbone_rms_mm": f.backbone_rms_mm, "backbone_max_mm": f.backbone_max_mm,
                        "block_rms_mm": f.block_rms_mm, "block_max_mm": f.block_max_mm,
                        "faithful": f.faithful,
                    })
                );
            }
        }
    }
}

/// The `low` arm's N: the arm converges in N, so the distance from the top N
/// shrinks as N grows, and the cheapest N within a tenth (RMS) and a fifth
/// (largest) of the success radius is picked (order of the candidates aside).
/// For pushing, with the contact skin the scripted pushes move the block
/// alike at every N (N=2 within 0.3 mm of N=10 at worst; the segment
/// capsules put it 2.6 mm off), and N=1's backbone is what rules it out.
#[test]
fn the_low_arm_is_the_cheapest_n_within_a_tenth_of_the_success_radius() {
    let reach = Config::default_for(TaskKind::PlanarReach);
    let rows = fidelity::across_n(&reach, 10, &[1, 2, 5], DEFAULT_SEEDS).unwrap();
    assert_eq!(rows.len(), 3);
    for pair in rows.windows(2) {
        assert!(
            pair[1].backbone_rms_mm < pair[0].backbone_rms_mm,
            "the arm converges in N: {rows:?}"
        );
    }
    assert!(rows.iter().all(|r| r.block_rms_mm.is_none()));
    // Even N=1 (one hinge per actuator) stays within 1 / 2 mm on reaching.
    assert!(rows.iter().all(|r| r.within), "{rows:?}");
    assert_eq!(fidelity::cheapest_within(&reach, 10, &[5, 2]).unwrap(), 2);

    let push = Config::default_for(TaskKind::BlockPush);
    let rows = fidelity::across_n(&push, 10, &[1, 2, 5], DEFAULT_SEEDS).unwrap();
    assert!(!rows[0].within, "N=1: {rows:?}");
    assert!(
        rows[0].backbone_max_mm > fidelity::ACROSS_N_MAX_ERROR_MM,
        "{rows:?}"
    );
    assert!(rows[1].within && rows[2].within, "{rows:?}");
    assert!(
        rows.iter().all(|r| r.block_max_mm.unwrap() < 1.0),
        "{rows:?}"
    );
    assert_eq!(fidelity::cheapest_within(&push, 10, &[2, 5]).unwrap(), 2);
    // No coarser N at all: the top N itself.
    assert_eq!(fidelity::cheapest_within(&push, 10, &[10]).unwrap(), 10);
    assert!(fidelity::across_n(&push, 10, &[12], DEFAULT_SEEDS).is_err());
}
