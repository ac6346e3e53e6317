//! Episodes of a policy (or of random actions) recorded as MCAP for
//! Foxglove: what `export` writes and `render --run` draws. Never on the
//! training hot path.

use super::hand_capture::{hand_frame, hand_state};
use super::{BlockPose, McapRecorder, ObstaclePose, RecordSummary, SceneFrame, StateRecord};
use crate::config::Config;
use crate::env::{Env, EnvModel};
use crate::error::Result;
use crate::ppo::Learner;
use crate::task::TaskKind;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::path::Path;

/// Who chooses the actions.
pub enum Actor<'a> {
    /// The deterministic policy.
    Policy(&'a mut Learner),
    /// Uniform random actions in [-1, 1].
    Random(Box<ChaCha8Rng>),
}

/// The scene as Foxglove draws it: arm polyline, tip, target, block or
/// obstacle; on in_hand_manipulation the hand (fingers, bases, palm, cube)
/// instead. Runs `mj_forward` first so body positions match the
/// observation.
pub fn scene_frame(env: &mut Env) -> Result<SceneFrame> {
    env.sync_derived()?;
    let m = env.env_model().clone();
    if m.task_kind() == TaskKind::InHandManipulation {
        return Ok(SceneFrame {
            time_s: env.data().time_s(),
            arm_points_m: Vec::new(),
            arm_radius_m: m.config.arm.radius_m,
            tip_m: [0.0; 3],
            target_m: [0.0; 3],
            block: None,
            obstacle: None,
            floor: false,
            hand: Some(hand_frame(env)?),
        });
    }
    let data = env.data();
    let mut arm_points_m = Vec::with_capacity(m.arm_bodies.len() + 2);
    arm_points_m.push(data.body_xpos(m.base_body));
    arm_points_m.extend(m.arm_bodies.iter().map(|&b| data.body_xpos(b)));
    let tip = data.site_xpos(m.tip_site);
    arm_points_m.push(tip);
    let block = m.model.body("block").ok().map(|b| BlockPose {
        pos_m: data.body_xpos(b),
        quat_wxyz: data.body_xquat(b),
        edge_m: crate::task::push_block(crate::task::block_push::BLOCK_START_M).edge_m,
    });
    let obstacle = m.model.geom("obstacle").ok().map(|g| {
        let centre = data.geom_xpos(g);
        let axis = data.geom_z_axis(g);
        let [radius_m, half_length_m, _] = m.model.geom_size(g);
        let end = |sign: f64| -> [f64; 3] {
            std::array::from_fn(|i| centre[i] + sign * half_length_m * axis[i])
        };
        ObstaclePose {
            from_m: end(-1.0),
            to_m: end(1.0),
            radius_m,
        }
    });
    Ok(SceneFrame {
        time_s: data.time_s(),
        arm_points_m,
        arm_radius_m: m.config.arm.radius_m,
        tip_m: tip,
        target_m: m.task_kind().frame().to_world(env.goal().target_plane_m),
        floor: block.is_some(),
        block,
        obstacle,
        hand: None,
    })
}

/// The numbers of one recorded step of `env` (episode `episode`, step
/// `step` of it): the observation split by the task's named fields, the
/// action (clipped), the command the env held (with its action noise), the
/// applied torques, reward and success; on in_hand_manipulation also the
/// cube's pose and the fingers' points (call after
/// [`scene_frame`], which brings the body poses up to date).
pub fn state_record(
    env: &Env,
    episode: usize,
    step: usize,
    obs: &[f32],
    action: &[f32],
    reward: f64,
    success: bool,
) -> StateRecord {
    let m = env.env_model();
    StateRecord {
        task: m.task_kind().name().into(),
        segments: m.segments,
        episode,
        step,
        observation: m
            .task
            .layout()
            .split(obs)
            .into_iter()
            .map(|(name, v)| (name.to_string(), v.iter().map(|&x| f64::from(x)).collect()))
            .collect(),
        action: action
            .iter()
            .map(|&a| f64::from(a.clamp(-1.0, 1.0)))
            .collect(),
        applied_action: env.held_action().iter().map(|&a| f64::from(a)).collect(),
        applied_torque_n_m: env.applied_torque_n_m().to_vec(),
        reward,
        success,
        hand: if m.task_kind() == TaskKind::InHandManipulation {
            hand_state(env)
        } else {
            None
        },
    }
}

/// Records `episodes` episodes at `segments` into `out` (an `.mcap` file).
pub fn export(
    config: &Config,
    actor: &mut Actor,
    segments: usize,
    episodes: usize,
    seed: u64,
    out: &Path,
) -> Result<RecordSummary> {
    let model = EnvModel::build(config, segments)?;
    let mut env = Env::new(model.clone(), seed, 0)?;
    let mut recorder = McapRecorder::create(out, config.task.name(), segments)?;
    let mut obs = vec![0.0f32; model.obs_dim()];
    for episode in 0..episodes {
        env.reset(&mut obs)?;
        loop {
            let action: Vec<f32> = match actor {
                Actor::Policy(learner) => learner.act(&obs, true)?.actions,
                Actor::Random(rng) => (0..model.act_dim())
                    .map(|_| rng.gen_range(-1.0..=1.0))
                    .collect(),
            };
            let info = env.step_held(&action, &mut obs);
            let frame = scene_frame(&mut env)?;
            let step = env.step_in_episode() - 1;
            let state = state_record(
                &env,
                episode,
                step,
                &obs,
                &action,
                info.reward,
                info.success,
            );
            recorder.write_step(&frame, &state)?;
            if info.done() {
                break;
            }
        }
        recorder.end_episode();
    }
    Ok(recorder.finish()?)
}

/// A random actor seeded for reproducible recordings.
pub fn random_actor(seed: u64) -> Actor<'static> {
    Actor::Random(Box::new(ChaCha8Rng::seed_from_u64(seed ^ 0xA5A5)))
}
