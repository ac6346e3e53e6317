//! The folded Euler step (one mass-matrix factorization per step on scenes
//! without constraints) follows exactly the trajectory of MuJoCo's mj_step.

use complexity_curriculum::config::Config;
use complexity_curriculum::env::EnvModel;
use complexity_curriculum::mujoco::Data;
use complexity_curriculum::task::TaskKind;
use rand::{Rng, SeedableRng};

#[test]
fn the_folded_step_is_mj_step_on_reaching() {
    for n in [2usize, 5, 20] {
        let model = EnvModel::build(&Config::default_for(TaskKind::PlanarReach), n).unwrap();
        assert!(
            model.model.folded_euler(),
            "reaching N={n} has no constraints"
        );
        let mut folded = Data::new(model.model.clone()).unwrap();
        let mut reference = Data::new(model.model.clone()).unwrap();
        model.settled.restore(&mut folded);
        model.settled.restore(&mut reference);
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(n as u64);
        let max = model.max_torque_n_m[0];
        let (mut qpos_err, mut qvel_err, mut qvel_scale) = (0.0f64, 0.0f64, 0.0f64);
        for _ in 0..100 {
            for &c in &model.ctrl_index {
                let u = rng.gen_range(-max..=max);
                folded.ctrl_mut()[c] = u;
                reference.ctrl_mut()[c] = u;
            }
            folded.step_n(model.substeps).unwrap();
            reference.mj_step_n(model.substeps).unwrap();
            for (a, b) in folded.qpos().iter().zip(reference.qpos()) {
                qpos_err = qpos_err.max((a - b).abs());
            }
            for (a, b) in folded.qvel().iter().zip(reference.qvel()) {
                qvel_err = qvel_err.max((a - b).abs());
                qvel_scale = qvel_scale.max(b.abs());
            }
        }
        // One second of full-range random torques: the arm swings at rad/s,
        // and the two paths are bit for bit the same (the same floating-point
        // operations in the same order, one factorization fewer).
        assert!(qvel_scale > 0.1, "N={n}: the arm moved ({qvel_scale})");
        assert_eq!(qpos_err, 0.0, "N={n}: qpos differs");
        assert_eq!(qvel_err, 0.0, "N={n}: qvel differs");
        assert_eq!(folded.time_s(), reference.time_s());
    }
    let mut push = Config::default_for(TaskKind::BlockPush);
    push.physics.fold_damping = false;
    let push = EnvModel::build(&push, 5).unwrap();
    assert!(!push.model.folded_euler(), "contacts fold only when asked");
}

#[test]
fn the_contact_tasks_fold_their_damping_into_the_contact_solve() {
    // Under contact folding is a choice (`physics.fold_damping`): the
    // default of both contact tasks (their step tables were measured so);
    // off, the obstacle steps exactly as mj_step.
    let obstacle = Config::default_for(TaskKind::PlanarReachObstacle);
    let folded = EnvModel::build(&obstacle, 5).unwrap();
    assert!(folded.model.folded_euler() && !folded.model.steps_exactly());
    let mut plain = obstacle.clone();
    plain.physics.fold_damping = false;
    plain.physics.physics_dt_s = complexity_curriculum::config::Auto::Fixed(0.01 / 3.0);
    let plain = EnvModel::build(&plain, 5).unwrap();
    assert!(!plain.model.folded_euler() && plain.model.steps_exactly());
    let push = EnvModel::build(&Config::default_for(TaskKind::BlockPush), 5).unwrap();
    assert!(push.model.folded_euler() && !push.model.steps_exactly());
    // The same physics as the step shrinks: pressed into the obstacle by the
    // base actuator for 0.3 s, the two orders part by under 0.1 mm at
    // 0.1 ms (the folded order is a scheme, not another contact).
    let mut fine = obstacle.clone();
    fine.physics.physics_dt_s = complexity_curriculum::config::Auto::Fixed(1e-4);
    fine.physics.spring_midpoint = 0.0;
    let mut fine_plain = fine.clone();
    fine_plain.physics.fold_damping = false;
    let tip = |c: &Config| {
        let m = EnvModel::build(c, 5).unwrap();
        let mut d = Data::new(m.model.clone()).unwrap();
        m.settled.restore(&mut d);
        d.ctrl_mut()[m.ctrl_index[0]] = 0.3 * m.max_torque_n_m[0];
        d.step_n(3000).unwrap();
        d.forward().unwrap();
        d.site_xpos(m.tip_site)
    };
    let (a, b) = (tip(&fine), tip(&fine_plain));
    let gap_mm = (0..3).map(|i| (a[i] - b[i]).powi(2)).sum::<f64>().sqrt() * 1e3;
    assert!(gap_mm < 0.1, "{gap_mm} mm");
}
