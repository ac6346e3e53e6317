//! The folded Euler step (one mass-matrix factorization per step on scenes
//! without constraints) follows exactly the trajectory of MuJoCo's mj_step;
//! the articulated-body solve (no mass matrix at all) follows it to rounding.

use complexity_curriculum::config::Config;
use complexity_curriculum::env::EnvModel;
use complexity_curriculum::mujoco::{Data, Model, StepOptions};
use complexity_curriculum::scene::scene_xml;
use complexity_curriculum::task::TaskKind;
use rand::{Rng, SeedableRng};
use std::sync::Arc;

#[test]
fn the_folded_step_is_mj_step_on_reaching() {
    let config = Config::default_for(TaskKind::PlanarReach);
    for n in [2usize, 5, 20] {
        let model = EnvModel::build(&config, n).unwrap();
        assert!(
            model.model.folded_euler() && !model.model.steps_exactly(),
            "reaching N={n} has no constraints: folded, solved without M"
        );
        let mut factorized = Model::from_xml(&scene_xml(&config, n).unwrap()).unwrap();
        factorized
            .set_step_options(StepOptions {
                factorized_mass: true,
                ..StepOptions::default()
            })
            .unwrap();
        assert!(factorized.folded_euler() && factorized.steps_exactly());
        let mut articulated = Data::new(model.model.clone()).unwrap();
        let mut factorized = Data::new(Arc::new(factorized)).unwrap();
        let mut reference = Data::new(model.model.clone()).unwrap();
        for d in [&mut articulated, &mut factorized, &mut reference] {
            model.settled.restore(d);
        }
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(n as u64);
        let max = model.max_torque_n_m[0];
        let mut exact_err = 0.0f64;
        let (mut qpos_err, mut qvel_err, mut qvel_scale) = (0.0f64, 0.0f64, 0.0f64);
        for _ in 0..100 {
            for &c in &model.ctrl_index {
                let u = rng.gen_range(-max..=max);
                for d in [&mut articulated, &mut factorized, &mut reference] {
                    d.ctrl_mut()[c] = u;
                }
            }
            articulated.step_n(model.substeps).unwrap();
            factorized.step_n(model.substeps).unwrap();
            reference.mj_step_n(model.substeps).unwrap();
            let state = |d: &Data| [d.qpos().to_vec(), d.qvel().to_vec()].concat();
            for (a, b) in state(&factorized).iter().zip(state(&reference)) {
                exact_err = exact_err.max((a - b).abs());
            }
            for (a, b) in articulated.qpos().iter().zip(reference.qpos()) {
                qpos_err = qpos_err.max((a - b).abs());
            }
            for (a, b) in articulated.qvel().iter().zip(reference.qvel()) {
                qvel_err = qvel_err.max((a - b).abs());
                qvel_scale = qvel_scale.max(b.abs());
            }
        }
        // One second of full-range random torques: the arm swings at rad/s.
        // Folded with M factorized, the paths are bit for bit the same (the
        // same floating-point operations in the same order, one
        // factorization fewer); solved without M, they agree to rounding.
        assert!(qvel_scale > 0.1, "N={n}: the arm moved ({qvel_scale})");
        assert_eq!(exact_err, 0.0, "N={n}: the factorized fold differs");
        assert!(qpos_err < 1e-12, "N={n}: qpos differs by {qpos_err} rad");
        assert!(
            qvel_err < 1e-11 * qvel_scale,
            "N={n}: qvel differs by {qvel_err} rad/s of {qvel_scale}"
        );
        assert_eq!(articulated.time_s(), reference.time_s());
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
