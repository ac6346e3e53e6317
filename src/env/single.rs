//! One environment: a task over one MuJoCo `Data`, with SoMoGym's action
//! handling (held actions, torque ramp) and automatic reset.

use super::model::{EnvModel, SavedState};
use crate::arm::Backbone;
use crate::error::Result;
use crate::mujoco::Data;
use crate::task::{ArmState, Evaluation, Goal, BACKBONE_POINTS};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::sync::Arc;
use std::time::Instant;

/// Where an env's time went since the last [`Env::take_timing`], s: the
/// physics (`mj_step` and the torque ramp) and the observation (backbone,
/// task observation, reward and success), resets included.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct EnvTiming {
    /// Physics steps, s.
    pub physics_s: f64,
    /// Observation, reward and success, s.
    pub observe_s: f64,
}

impl EnvTiming {
    /// Adds another env's or interval's time.
    pub fn add(&mut self, other: EnvTiming) {
        self.physics_s += other.physics_s;
        self.observe_s += other.observe_s;
    }
}

/// Statistics of a finished episode.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EpisodeStats {
    /// Sum of rewards.
    pub episode_return: f64,
    /// Action steps taken.
    pub length: usize,
    /// Success rule at the last step.
    pub success: bool,
    /// Task distance at the last step, cm.
    pub final_distance_cm: f64,
    /// The episode was cut short by a diverged simulation.
    pub diverged: bool,
}

/// What one action step did.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct StepInfo {
    /// SoMoGym's reward for the step.
    pub reward: f64,
    /// The task ended the episode (e.g. block out of bounds).
    pub terminated: bool,
    /// The episode was cut (time limit or divergence).
    pub truncated: bool,
    /// The simulation diverged this step (NaN/Inf or MuJoCo's bad-value
    /// warnings); the episode was truncated and the env reset.
    pub diverged: bool,
    /// Success rule now.
    pub success: bool,
    /// Task distance now, cm.
    pub distance_cm: f64,
    /// Set when the episode ended this step.
    pub episode: Option<EpisodeStats>,
}

impl StepInfo {
    /// Whether the episode ended (and the env was reset).
    pub fn done(&self) -> bool {
        self.terminated || self.truncated
    }
}

/// An env part-way through an episode, to branch several continuations
/// from the same state ([`Env::snapshot`], [`Env::restore`]).
#[derive(Debug, Clone)]
pub struct EnvSnapshot {
    state: SavedState,
    time_s: f64,
    rng: ChaCha8Rng,
    goal: Goal,
    applied_n_m: Vec<f64>,
    held: Vec<f32>,
    step_in_episode: usize,
    episode_return: f64,
    last: Evaluation,
}

/// One environment. Its RNG is its own, so results do not depend on which
/// thread steps it.
pub struct Env {
    model: Arc<EnvModel>,
    data: Data,
    rng: ChaCha8Rng,
    goal: Goal,
    applied_n_m: Vec<f64>,
    /// The command each actuator holds this action step (clipped, noise
    /// added), fraction of max torque.
    held: Vec<f32>,
    torque_frac: Vec<f64>,
    backbone: Backbone,
    pos: Vec<[f64; 2]>,
    vel: Vec<[f64; 2]>,
    /// The 3D arms' points (world), arm after arm.
    pos3: Vec<[f64; 3]>,
    vel3: Vec<[f64; 3]>,
    step_in_episode: usize,
    episode_return: f64,
    divergences: u64,
    last: Evaluation,
    timing: EnvTiming,
}

impl Env {
    /// Creates an env on `model`; `seed` and `stream` select its RNG stream.
    pub fn new(model: Arc<EnvModel>, seed: u64, stream: u64) -> Result<Env> {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        rng.set_stream(stream);
        let nact = model.act_dim();
        let data = Data::new(model.model.clone())?;
        Ok(Env {
            backbone: model.backbone.clone(),
            data,
            rng,
            goal: Goal {
                target_plane_m: [0.0, 0.0],
                target_tip_angle_rad: None,
                turn: Default::default(),
            },
            held: vec![0.0; nact],
            applied_n_m: vec![0.0; nact],
            torque_frac: vec![0.0; nact],
            pos: vec![[0.0; 2]; BACKBONE_POINTS],
            vel: vec![[0.0; 2]; BACKBONE_POINTS],
            pos3: vec![[0.0; 3]; model.fingers.iter().map(|f| f.len()).sum()],
            vel3: vec![[0.0; 3]; model.fingers.iter().map(|f| f.len()).sum()],
            step_in_episode: 0,
            episode_return: 0.0,
            divergences: 0,
            last: Evaluation {
                reward: 0.0,
                distance_cm: 0.0,
                success: false,
                terminated: false,
            },
            timing: EnvTiming::default(),
            model,
        })
    }

    /// The shared scene.
    pub fn env_model(&self) -> &Arc<EnvModel> {
        &self.model
    }

    /// The simulation state (read-only).
    pub fn data(&self) -> &Data {
        &self.data
    }

    /// The current episode's goal.
    pub fn goal(&self) -> Goal {
        self.goal
    }

    /// Torque each actuator applies now, N m.
    pub fn applied_torque_n_m(&self) -> &[f64] {
        &self.applied_n_m
    }

    /// Action steps taken in the current episode.
    pub fn step_in_episode(&self) -> usize {
        self.step_in_episode
    }

    /// Reward, distance and success as of the last observation (a reset's
    /// too, which [`StepInfo`] does not cover): what bindings report after
    /// `reset`.
    pub fn evaluation(&self) -> Evaluation {
        self.last
    }

    /// Diverged episodes so far.
    pub fn divergences(&self) -> u64 {
        self.divergences
    }

    /// The time spent since the last call, and restarts the count.
    pub fn take_timing(&mut self) -> EnvTiming {
        std::mem::take(&mut self.timing)
    }

    /// The 20 backbone points (plane coordinates, m) as of the last
    /// observation.
    pub fn backbone_pos_m(&self) -> &[[f64; 2]] {
        &self.pos
    }

    /// Every 3D arm's backbone points (world, m; the hand: 10 per finger,
    /// finger after finger) as of the last observation; empty on the planar
    /// tasks.
    pub fn points_m(&self) -> &[[f64; 3]] {
        &self.pos3
    }

    /// Recomputes MuJoCo's derived quantities (body and site positions) for
    /// the current state. `mj_step` leaves them one step behind the state the
    /// observation describes; recording and tests that read them call this.
    /// It leaves the solver's warm start alone, so a recorded run steps as
    /// an unrecorded one to rounding (`python/tests/test_parity.py`).
    pub fn sync_derived(&mut self) -> Result<()> {
        Ok(self.data.forward_for_reading()?)
    }

    /// Starts a new episode: restores the settled rest state, samples the
    /// goal, and writes the first observation. The observation needs only
    /// the state, and `mj_step` begins with its own forward pass, so
    /// derived quantities stay stale until the next step ([`Env::sync_derived`]).
    pub fn reset(&mut self, obs: &mut [f32]) -> Result<()> {
        self.model.settled.restore(&mut self.data);
        self.goal = self.model.task.start_episode(&mut self.data, &mut self.rng);
        self.applied_n_m.iter_mut().for_each(|t| *t = 0.0);
        // Nothing is held before the first step (what a reset's record
        // shows); `hold` sets every entry before the physics reads it.
        self.held.iter_mut().for_each(|h| *h = 0.0);
        self.step_in_episode = 0;
        self.episode_return = 0.0;
        let t = Instant::now();
        self.observe(obs);
        self.timing.observe_s += t.elapsed().as_secs_f64();
        Ok(())
    }

    /// Captures the episode so far: the simulation state, the ramp's
    /// applied torques, the step count and the RNG.
    pub fn snapshot(&self) -> EnvSnapshot {
        EnvSnapshot {
            state: SavedState::capture(&self.data),
            time_s: self.data.time_s(),
            rng: self.rng.clone(),
            goal: self.goal,
            applied_n_m: self.applied_n_m.clone(),
            held: self.held.clone(),
            step_in_episode: self.step_in_episode,
            episode_return: self.episode_return,
            last: self.last,
        }
    }

    /// Returns to a [`Env::snapshot`] of this env's scene: the steps that
    /// follow are those that followed the snapshot (bit for bit), and
    /// `obs` gets its observation.
    pub fn restore(&mut self, snapshot: &EnvSnapshot, obs: &mut [f32]) {
        snapshot.state.restore(&mut self.data);
        self.data.set_time_s(snapshot.time_s);
        self.rng = snapshot.rng.clone();
        self.goal = snapshot.goal;
        self.applied_n_m.copy_from_slice(&snapshot.applied_n_m);
        self.held.copy_from_slice(&snapshot.held);
        self.step_in_episode = snapshot.step_in_episode;
        self.episode_return = snapshot.episode_return;
        self.observe(obs);
        self.last = snapshot.last;
    }

    fn observe(&mut self, obs: &mut [f32]) {
        let m = &self.model;
        let n = m.hinge_count;
        let q = &self.data.qpos()[m.arm_qpos..m.arm_qpos + n];
        let qd = &self.data.qvel()[m.arm_dof..m.arm_dof + n];
        if m.fingers.is_empty() {
            self.backbone.evaluate(q, qd, &mut self.pos, &mut self.vel);
        } else {
            let (mut hinge, mut point) = (0, 0);
            for finger in &m.fingers {
                let (h, p) = (finger.hinge_count(), finger.len());
                finger.evaluate(
                    &q[hinge..hinge + h],
                    &qd[hinge..hinge + h],
                    &mut self.pos3[point..point + p],
                    &mut self.vel3[point..point + p],
                );
                hinge += h;
                point += p;
            }
        }
        for ((f, t), max) in self
            .torque_frac
            .iter_mut()
            .zip(&self.applied_n_m)
            .zip(&m.max_torque_n_m)
        {
            *f = t / max;
        }
        let arm = ArmState {
            backbone_pos_m: if m.fingers.is_empty() { &self.pos } else { &[] },
            backbone_vel_m_s: if m.fingers.is_empty() { &self.vel } else { &[] },
            points_m: &self.pos3,
            points_vel_m_s: &self.vel3,
            applied_torque_frac: &self.torque_frac,
            tip_angle_rad: q.iter().sum(),
        };
        m.task.track(&self.data, &mut self.goal);
        m.task.observe(&arm, &self.data, &self.goal, obs);
        self.last = m.task.evaluate(&arm, &self.data, &self.goal);
    }

    /// Holds `action` (in [-1, 1] per actuator, clipped) for one action step,
    /// ramping the applied torques toward it within the physics steps.
    /// When the episode ends, `final_obs` gets its last observation, the env
    /// resets and `obs` gets the new episode's first one.
    pub fn step(
        &mut self,
        action: &[f32],
        obs: &mut [f32],
        final_obs: &mut [f32],
    ) -> Result<StepInfo> {
        let info = self.step_held(action, obs);
        if info.done() {
            final_obs.copy_from_slice(obs);
            self.reset(obs)?;
            if info.diverged {
                // The diverged state says nothing; hand on a finite one.
                final_obs.copy_from_slice(obs);
            }
        }
        Ok(info)
    }

    /// The commands of this action step: `action` clipped to [-1, 1] (a
    /// missing or non-finite entry is 0), plus the config's action noise
    /// (one Gaussian draw per actuator from the env's own RNG, as
    /// SoMoGym's PlanarReachingObstacle adds it), clipped again. Without
    /// noise nothing is drawn, so the other tasks' streams are untouched.
    fn hold(&mut self, action: &[f32]) {
        let std = self.model.config.env.action_noise_std;
        for (a, held) in self.held.iter_mut().enumerate() {
            let cmd = action.get(a).copied().unwrap_or(0.0);
            let cmd = if cmd.is_finite() {
                cmd.clamp(-1.0, 1.0)
            } else {
                0.0
            };
            *held = if std > 0.0 {
                let noise: f64 = self.rng.sample(rand_distr::StandardNormal);
                (f64::from(cmd) + std * noise).clamp(-1.0, 1.0) as f32
            } else {
                cmd
            };
        }
    }

    /// The commands the env holds in the current action step (the last
    /// action, clipped, with the action noise; zeros after a reset),
    /// fraction of max torque.
    pub fn held_action(&self) -> &[f32] {
        &self.held
    }

    /// Like [`Env::step`] but without the automatic reset: after a done step
    /// the env keeps the episode's last state (to record it) until `reset`.
    pub fn step_held(&mut self, action: &[f32], obs: &mut [f32]) -> StepInfo {
        self.step_held_watched(action, obs, |_| {})
    }

    /// Like [`Env::step_held`], calling `watch` with the state after every
    /// physics step of the action step (what contact reports read: a contact
    /// can come and go within one action step).
    pub fn step_held_watched(
        &mut self,
        action: &[f32],
        obs: &mut [f32],
        mut watch: impl FnMut(&Data),
    ) -> StepInfo {
        let m = self.model.clone();
        let mut diverged = false;
        let t_physics = Instant::now();
        self.hold(action);
        for _ in 0..m.substeps {
            for ((((&ctrl, applied), &cmd), &max), &max_step) in m
                .ctrl_index
                .iter()
                .zip(self.applied_n_m.iter_mut())
                .zip(&self.held)
                .zip(&m.max_torque_n_m)
                .zip(&m.torque_step_n_m)
            {
                let target = f64::from(cmd) * max;
                let before = *applied;
                *applied += (target - before).clamp(-max_step, max_step);
                // The ramp is continuous in time: a physics step applies its
                // mean over the step, so the torque's timing does not depend
                // on the step size (the end value would lead by dt / 2).
                self.data.ctrl_mut()[ctrl] = 0.5 * (before + *applied);
            }
            // A MuJoCo error leaves reset data: count it as a divergence.
            if self.data.step().is_err() || self.data.warnings().diverged() {
                diverged = true;
                break;
            }
            watch(&self.data);
        }
        if !diverged {
            diverged = !self
                .data
                .qpos()
                .iter()
                .chain(self.data.qvel())
                .all(|x| x.is_finite());
        }
        self.step_in_episode += 1;
        let t_observe = Instant::now();
        self.observe(obs);
        self.timing.physics_s += (t_observe - t_physics).as_secs_f64();
        self.timing.observe_s += t_observe.elapsed().as_secs_f64();
        let eval = self.last;
        let reward = if diverged { 0.0 } else { eval.reward };
        self.episode_return += reward;
        let terminated = !diverged && eval.terminated;
        let truncated =
            diverged || (!terminated && self.step_in_episode >= m.config.env.episode_steps);
        let mut info = StepInfo {
            reward,
            terminated,
            truncated,
            diverged,
            success: eval.success && !diverged,
            distance_cm: eval.distance_cm,
            episode: None,
        };
        if info.done() {
            if diverged {
                self.divergences += 1;
            }
            info.episode = Some(EpisodeStats {
                episode_return: self.episode_return,
                length: self.step_in_episode,
                success: info.success,
                final_distance_cm: eval.distance_cm,
                diverged,
            });
        }
        info
    }
}
