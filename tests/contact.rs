//! The arm-block contact: the same at every N with the contact skin (a push
//! of known geometry starts at the same step with the same force and the
//! same number of contact points), and the contact report reads episodes the
//! way it says.

use complexity_curriculum::config::Config;
use complexity_curriculum::env::EnvModel;
use complexity_curriculum::fidelity::contact::{trace_episode, Actor, EpisodeTrace};
use complexity_curriculum::fidelity::{contact_report, ContactStats};
use complexity_curriculum::task::TaskKind;

/// The base actuator alone at full torque: the arm swings as a nearly
/// straight rod into the block's side (the block starts 3 cm to the side,
/// 6.5 cm along).
fn straight_push() -> Vec<Vec<f32>> {
    (0..60).map(|_| vec![1.0, 0.0, 0.0, 0.0]).collect()
}

fn pushing(skin_spheres: usize) -> Config {
    let mut c = Config::default_for(TaskKind::BlockPush);
    c.env.block_start_noise_m = 0.0;
    c.contact.skin_spheres = skin_spheres;
    // The block's contact island is written from the skin's explicit pairs.
    c.physics.resting_island = skin_spheres > 0;
    c
}

fn trace(config: &Config, n: usize) -> EpisodeTrace {
    let model = EnvModel::build(config, n).unwrap();
    trace_episode(&model, 0, 0, Actor::Replay(&straight_push())).unwrap()
}

/// Normal force over the first five contact steps, N.
fn onset_force_n(t: &EpisodeTrace) -> f64 {
    let k = t.onset_step().expect("the push touches the block");
    t.steps[k..k + 5].iter().map(|s| s.normal_n).sum()
}

#[test]
fn with_the_skin_a_straight_push_starts_alike_at_n_5_and_20() {
    let config = pushing(80);
    let (coarse, fine) = (trace(&config, 5), trace(&config, 20));
    assert_eq!(coarse.onset_step(), fine.onset_step());
    let (f5, f20) = (onset_force_n(&coarse), onset_force_n(&fine));
    // Measured 1.1 % apart (0.134 vs 0.136 N); the capsules: 18 % (below).
    assert!((f5 / f20 - 1.0).abs() < 0.05, "onset force {f5} vs {f20} N");
    let k = fine.onset_step().unwrap();
    for s in k..k + 5 {
        let (a, b) = (&coarse.steps[s], &fine.steps[s]);
        assert!(
            a.contacts.abs_diff(b.contacts) <= 1,
            "step {s}: {} vs {} contact points",
            a.contacts,
            b.contacts
        );
        let [p, q] = [a.point_block_m.unwrap(), b.point_block_m.unwrap()];
        let d = ((p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2) + (p[2] - q[2]).powi(2)).sqrt();
        assert!(d < 2e-4, "step {s}: contact points {p:?} vs {q:?}");
    }
}

#[test]
fn with_the_capsules_the_same_push_is_stiffer_at_higher_n() {
    // Why the skin: overlapping capsules give more contact points at higher
    // N, so the same push presses harder.
    let config = pushing(0);
    let (coarse, fine) = (trace(&config, 5), trace(&config, 20));
    assert_eq!(coarse.onset_step(), fine.onset_step());
    let (f5, f20) = (onset_force_n(&coarse), onset_force_n(&fine));
    // Measured 0.128 vs 0.156 N.
    assert!(f5 < 0.9 * f20, "onset force {f5} vs {f20} N");
    let k = fine.onset_step().unwrap() + 2;
    assert!(fine.steps[k].contacts > 2 * coarse.steps[k].contacts);
}

#[test]
fn a_policy_that_ignores_its_observation_plays_the_same_open_and_closed_loop() {
    let config = pushing(80);
    let mut constant =
        |_: &[f32]| Ok::<_, complexity_curriculum::Error>(vec![1.0f32, 0.6, 0.2, -0.4]);
    let r = contact_report(&config, 10, &[5], 2, 3, &mut constant, || {}).unwrap();
    let row = &r.rows[0];
    assert_eq!(row.open_loop, row.closed_loop);
    assert!(r.top.contact_share > 0.0, "the motion touches the block");
    // At the top N itself the replay is the reference.
    let model = EnvModel::build(&config, 10).unwrap();
    let a = trace_episode(&model, 3, 0, Actor::Policy(&mut constant)).unwrap();
    let b = trace_episode(&model, 3, 0, Actor::Replay(&a.actions)).unwrap();
    assert_eq!(ContactStats::of(&[a]), ContactStats::of(&[b]));
}

#[test]
fn the_report_refuses_what_it_cannot_compare() {
    let config = pushing(80);
    let mut zero = |_: &[f32]| Ok::<_, complexity_curriculum::Error>(vec![0.0f32; 4]);
    let e = contact_report(&config, 10, &[10], 1, 0, &mut zero, || {}).unwrap_err();
    assert!(e.to_string().contains("reference N"), "{e}");
    let e = contact_report(&config, 10, &[5], 0, 0, &mut zero, || {}).unwrap_err();
    assert!(e.to_string().contains("--episodes"), "{e}");
    let reach = Config::default_for(TaskKind::PlanarReach);
    let e = contact_report(&reach, 10, &[5], 1, 0, &mut zero, || {}).unwrap_err();
    assert!(e.to_string().contains("no block"), "{e}");
}

#[test]
fn every_scene_has_the_skin_and_keeps_its_names() {
    let config = pushing(80);
    for n in [1, 2, 5, 10, 20, 23] {
        let model = EnvModel::build(&config, n).unwrap();
        let m = &model.model;
        for k in 0..80 {
            m.geom(&format!("skin{k}")).unwrap();
        }
        assert!(m.geom("skin80").is_err());
        assert_eq!(m.hinge_joints().len(), 4 * n);
        m.geom("block").unwrap();
        m.site("tip").unwrap();
    }
}

/// The scene of `config` at `n` as MuJoCo's dynamic collision would write
/// it (what the scenes were before the explicit pairs): the skin spheres
/// with the contact parameters and bit masks, no `<contact>` section.
fn dynamic_collision_xml(config: &Config, n: usize) -> String {
    let xml = complexity_curriculum::scene::scene_xml(config, n).unwrap();
    let start = xml
        .rfind("<contact>")
        .expect("a skin scene lists its pairs");
    let end = xml.rfind("</contact>").unwrap() + "</contact>".len();
    let mut xml = format!("{}{}", &xml[..start], &xml[end..]);
    // The pair scene writes every bit mask as 0; the dynamic one let the
    // block meet the floor (1 & 3) and the skin (2 & 3).
    xml = xml
        .replace(
            "type=\"plane\" size=\"0.3 0.3 0.01\" contype=\"0\" conaffinity=\"0\"",
            "type=\"plane\" size=\"0.3 0.3 0.01\" contype=\"1\" conaffinity=\"0\"",
        )
        .replace(
            "type=\"box\" size=\"0.005 0.005 0.005\" contype=\"0\" conaffinity=\"0\"",
            "type=\"box\" size=\"0.005 0.005 0.005\" contype=\"1\" conaffinity=\"3\"",
        );
    let [dmin, dmax] = config.contact.impedance;
    xml.replace(
        "group=\"3\"",
        &format!(
            "contype=\"2\" priority=\"1\" friction=\"2 0.005 0.0001\" solref=\"0.02 1\" \
             solimp=\"{dmin} {dmax} 0.001 0.5 2\" group=\"3\""
        ),
    )
}

#[test]
fn the_explicit_pairs_collide_as_the_dynamic_collision_did() {
    // The pairs skip MuJoCo 2.2's broadphase (which tried ~1000 geom pairs
    // a step); they must find the same contacts with the same parameters.
    let mut config = pushing(80);
    config.physics.resting_solver = None;
    // The edited scene's geoms collide otherwise than the island's.
    config.physics.resting_island = false;
    let pairs = EnvModel::build(&config, 10).unwrap();
    let dynamic = EnvModel::from_xml(&config, 10, dynamic_collision_xml(&config, 10)).unwrap();
    let (a, b) = (
        trace_episode(&pairs, 0, 0, Actor::Replay(&straight_push())).unwrap(),
        trace_episode(&dynamic, 0, 0, Actor::Replay(&straight_push())).unwrap(),
    );
    assert!(a.onset_step().is_some(), "the push touches the block");
    for (k, (p, q)) in a.steps.iter().zip(&b.steps).enumerate() {
        assert_eq!(p.contacts, q.contacts, "step {k}");
        let d = (p.block_m[0] - q.block_m[0]).hypot(p.block_m[1] - q.block_m[1]);
        // Bit for bit in this episode; round-off apart in some others.
        assert!(
            d < 1e-9,
            "step {k}: block {:?} vs {:?}",
            p.block_m,
            q.block_m
        );
    }
}

#[test]
fn the_blocks_island_moves_the_push_as_the_whole_scenes_solve_does() {
    // While the arm touches nothing the block's resting contacts are solved
    // over its 6 dofs alone and the arm's acceleration comes without its
    // mass matrix (the default); the whole scene's Newton solve is the
    // same problem. A straight push: resting, touching, resting again.
    let mut whole = pushing(80);
    whole.physics.resting_solver = None;
    whole.physics.resting_island = false;
    let island = pushing(80);
    assert!(island.physics.resting_island, "the default");
    for n in [2, 10] {
        let (a, b) = (trace(&whole, n), trace(&island, n));
        let onset = a.onset_step().expect("the push touches the block");
        assert_eq!(Some(onset), b.onset_step());
        assert!(onset > 1, "N={n}: resting steps before the touch");
        let (mut block_err, mut travel) = (0.0f64, 0.0f64);
        for (p, q) in a.steps.iter().zip(&b.steps) {
            block_err =
                block_err.max((p.block_m[0] - q.block_m[0]).hypot(p.block_m[1] - q.block_m[1]));
            travel = travel.max(
                (p.block_m[0] - a.steps[0].block_m[0]).hypot(p.block_m[1] - a.steps[0].block_m[1]),
            );
        }
        assert!(travel > 1e-3, "N={n}: the block moved ({travel} m)");
        assert!(
            block_err < 1e-9,
            "N={n}: the block differs by {block_err} m"
        );
    }
}

#[test]
fn the_resting_solver_leaves_the_push_where_newton_puts_it() {
    // PGS solves the steps where only the block rests on the floor; Newton
    // the rest. Both converge, so the push is the same to well below the
    // step judge's 1 mm.
    let mut newton = pushing(80);
    newton.physics.resting_solver = None;
    newton.physics.resting_island = false;
    let mut mixed = newton.clone();
    mixed.physics.resting_solver = Some(complexity_curriculum::mujoco::Solver::Pgs);
    let (a, b) = (trace(&newton, 10), trace(&mixed, 10));
    assert_eq!(a.onset_step(), b.onset_step());
    for (k, (p, q)) in a.steps.iter().zip(&b.steps).enumerate() {
        let d = (p.block_m[0] - q.block_m[0]).hypot(p.block_m[1] - q.block_m[1]);
        assert!(
            d < 1e-5,
            "step {k}: block {:?} vs {:?}",
            p.block_m,
            q.block_m
        );
    }
}

#[test]
fn the_floor_row_perturbs_the_top_n_itself_and_stays_near_it() {
    // The floor replays the top N's own actions with 1e-3 noise: this push
    // then parts far less than N=2's replay of the same actions does.
    let config = pushing(80);
    let mut constant =
        |_: &[f32]| Ok::<_, complexity_curriculum::Error>(vec![1.0f32, 0.6, 0.2, -0.4]);
    let r = contact_report(&config, 10, &[2], 2, 3, &mut constant, || {}).unwrap();
    assert_eq!(r.floor.segments, 10);
    assert_eq!(
        r.floor.closed_loop, r.top,
        "its closed loop is the top N's own"
    );
    // Measured 0.24 mm against 13.5 mm.
    assert!(
        r.floor.block_rms_mm < 1.0,
        "floor {} mm",
        r.floor.block_rms_mm
    );
    assert!(
        10.0 * r.floor.block_rms_mm < r.rows[0].block_rms_mm,
        "floor {} mm against N=2's {} mm",
        r.floor.block_rms_mm,
        r.rows[0].block_rms_mm
    );
    assert!(r.markdown().contains("(floor)"));
}

#[test]
fn the_hands_report_reads_the_fingers_on_the_cube_not_the_palm_under_it() {
    // Every finger closing on the cube, every side axis the same way round.
    let config = Config::default_for(TaskKind::InHandManipulation);
    let mut grasp = |_: &[f32]| {
        Ok::<_, complexity_curriculum::Error>(vec![-0.6f32, 0.8, -0.6, 0.8, -0.6, 0.8, -0.6, 0.8])
    };
    let model = EnvModel::build(&config, 5).unwrap();
    let t = trace_episode(&model, 0, 0, Actor::Policy(&mut grasp)).unwrap();
    // The cube rests on the palm's ring from the start: no contact of the
    // arm's until a finger reaches it, then the fingers press on it.
    let onset = t.onset_step().expect("the fingers reach the cube");
    assert!(onset > 0, "the palm's contacts are not the arm's");
    assert!(t.steps[..onset].iter().all(|s| s.normal_n == 0.0));
    let touching: Vec<_> = t.steps.iter().filter(|s| s.touching()).collect();
    assert!(
        touching.len() > t.steps.len() / 2,
        "{} of {}",
        touching.len(),
        t.steps.len()
    );
    assert!(
        touching.iter().all(|s| s.normal_n > 0.0),
        "forces read over the whole hand"
    );
    assert!(
        touching.iter().any(|s| s.segments_touching >= 4),
        "several fingers' skins"
    );
    assert_eq!(t.points_per_step, 40, "10 backbone points per finger");
    // Open and closed loop agree for a policy blind to its observation.
    let r = contact_report(&config, 5, &[2], 1, 0, &mut grasp, || {}).unwrap();
    assert_eq!(r.rows[0].open_loop, r.rows[0].closed_loop);
    assert!(r.top.contact_share > 0.5, "{:?}", r.top);
}
