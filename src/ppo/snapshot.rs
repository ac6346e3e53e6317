//! A rollout worker's own frozen copy of the acting policy: weights, log-std
//! and observation statistics, refreshed from the learner once per update.
//!
//! Why a copy and not a shared reference: a worker acts for its envs over a
//! whole rollout without waiting for the other workers. Each worker touches
//! only its own copy per step (no lock, no shared cache line), so the design
//! scales with the core count; the only shared work per update is one copy
//! of the ~20k parameters per worker.

use super::acting::{gaussian_log_probs, sample_actions, ActOutput};
use super::error::PpoError;
use super::learner::Learner;
use super::normalize::RunningMeanStd;
use super::policy::Policy;
use super::random::ActionNoise;

/// The acting half of a learner, frozen at one update.
#[derive(Debug)]
pub struct ActorSnapshot {
    policy: Policy,
    obs_rms: RunningMeanStd,
    log_std: Vec<f32>,
    norm_obs: bool,
    obs_clip: f64,
    /// The learner's update count when the copy was taken.
    taken_at_update: u64,
}

impl ActorSnapshot {
    /// A snapshot of `learner` as it is now.
    pub fn of(learner: &Learner, update: u64) -> Result<ActorSnapshot, PpoError> {
        let policy = learner.policy().clone();
        Ok(ActorSnapshot {
            log_std: policy.log_std_values(),
            policy,
            obs_rms: learner.obs_rms().clone(),
            norm_obs: learner.config().norm_obs,
            obs_clip: learner.config().obs_clip,
            taken_at_update: update,
        })
    }

    /// Copies the learner's current weights and statistics into this
    /// snapshot (no allocation for the weights).
    pub fn refresh(&mut self, learner: &Learner, update: u64) -> Result<(), PpoError> {
        check_same_shape(&self.policy, learner)?;
        self.policy
            .theta_mut()
            .copy_from_slice(learner.policy().theta());
        self.obs_rms.clone_from(learner.obs_rms());
        self.log_std = self.policy.log_std_values();
        self.norm_obs = learner.config().norm_obs;
        self.obs_clip = learner.config().obs_clip;
        self.taken_at_update = update;
        Ok(())
    }

    /// The learner's update count when this copy was taken.
    pub fn taken_at_update(&self) -> u64 {
        self.taken_at_update
    }

    fn normalize(&self, obs: &[f32]) -> Vec<f32> {
        if self.norm_obs {
            self.obs_rms.normalize(obs, self.obs_clip)
        } else {
            obs.to_vec()
        }
    }

    fn rows(&self, obs: &[f32]) -> Result<usize, PpoError> {
        let dim = self.policy.obs_dim();
        if obs.is_empty() || !obs.len().is_multiple_of(dim) {
            return Err(PpoError::Length {
                what: "obs",
                expected: dim * (obs.len() / dim).max(1),
                got: obs.len(),
            });
        }
        Ok(obs.len() / dim)
    }

    /// Acts on RAW observations like [`Learner::act`], with the frozen
    /// statistics and weights; samples row i with `noise`'s stream i (the
    /// mean action when `None`).
    pub fn act(&self, obs: &[f32], noise: Option<&mut ActionNoise>) -> Result<ActOutput, PpoError> {
        let n = self.rows(obs)?;
        let ad = self.policy.act_dim();
        let noise = match noise {
            Some(noise) if noise.envs() != n => {
                return Err(PpoError::Length {
                    what: "action noise streams",
                    expected: n,
                    got: noise.envs(),
                })
            }
            Some(noise) => Some(noise.draw(ad)),
            None => None,
        };
        let norm_obs = self.normalize(obs);
        let heads = self.policy.heads(&norm_obs, n);
        let (actions, log_probs) = sample_actions(&heads.mean, &self.log_std, noise.as_deref());
        Ok(ActOutput {
            actions,
            log_probs,
            values: heads.value,
            norm_obs,
        })
    }

    /// Log-probabilities of `actions` on already NORMALIZED observations
    /// (rows of a rollout buffer): what the policy that acted assigned them.
    pub fn log_probs_normalized(
        &self,
        norm_obs: &[f32],
        actions: &[f32],
    ) -> Result<Vec<f32>, PpoError> {
        let n = self.rows(norm_obs)?;
        let mean = self.policy.heads(norm_obs, n).mean;
        if actions.len() != mean.len() {
            return Err(PpoError::Length {
                what: "actions",
                expected: mean.len(),
                got: actions.len(),
            });
        }
        Ok(gaussian_log_probs(actions, &mean, &self.log_std))
    }

    /// Critic values of RAW observations (bootstrapping cut episodes and the
    /// rollout's last step).
    pub fn values(&self, obs: &[f32]) -> Result<Vec<f32>, PpoError> {
        let n = self.rows(obs)?;
        let norm_obs = self.normalize(obs);
        Ok(self.policy.heads(&norm_obs, n).value)
    }
}

/// A snapshot fits one learner shape; a stage switch never changes it, so a
/// mismatch is a caller's bug reported as an error rather than a panic.
fn check_same_shape(mine: &Policy, learner: &Learner) -> Result<(), PpoError> {
    let same = mine.obs_dim() == learner.obs_dim()
        && mine.act_dim() == learner.act_dim()
        && mine.theta().len() == learner.policy().theta().len();
    if same {
        Ok(())
    } else {
        Err(PpoError::BufferShape {
            buffer: (mine.obs_dim(), mine.act_dim()),
            learner: (learner.obs_dim(), learner.act_dim()),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ppo::PpoConfig;

    fn config() -> PpoConfig {
        PpoConfig {
            actor_hidden: vec![8],
            critic_hidden: vec![8],
            ..PpoConfig::default()
        }
    }

    #[test]
    fn a_snapshot_acts_as_the_learner_did_when_it_was_taken() -> Result<(), PpoError> {
        let mut learner = Learner::new(3, 2, &config(), 4)?;
        let obs = [0.1, -0.2, 0.3, 1.0, 2.0, 3.0];
        learner.observe_obs(&obs);
        let snap = ActorSnapshot::of(&learner, 7)?;
        assert_eq!(snap.taken_at_update(), 7);
        let mine = snap.act(&obs, None)?;
        let theirs = learner.act(&obs, true)?;
        assert_eq!(mine, theirs, "same mean action, value and log-prob");
        assert_eq!(snap.values(&obs)?, learner.values(&obs)?);
        let sampled = learner.act(&obs, false)?;
        let again = snap.log_probs_normalized(&sampled.norm_obs, &sampled.actions)?;
        for (a, b) in again.iter().zip(&sampled.log_probs) {
            assert!((a - b).abs() < 1e-5, "{a} vs {b}");
        }

        // Changing the learner leaves the snapshot as it was...
        learner.observe_obs(&[5.0, 5.0, 5.0]);
        learner
            .policy
            .theta_mut()
            .iter_mut()
            .for_each(|x| *x += 0.5);
        assert_eq!(snap.act(&obs, None)?, mine);
        assert_ne!(learner.act(&obs, true)?.actions, mine.actions);
        // ...until it is refreshed.
        let mut snap = snap;
        snap.refresh(&learner, 8)?;
        assert_eq!(snap.act(&obs, None)?, learner.act(&obs, true)?);

        // Sampling is seeded by the caller's streams, one per row: a row's
        // action does not depend on the rows beside it.
        let mut a = ActionNoise::for_rollout(1, 5, 0..2);
        let mut b = ActionNoise::for_rollout(1, 5, 0..2);
        let both = snap.act(&obs, Some(&mut a))?;
        assert_eq!(both, snap.act(&obs, Some(&mut b))?);
        let mut second = ActionNoise::for_rollout(1, 5, 1..2);
        let alone = snap.act(&obs[3..], Some(&mut second))?;
        assert_eq!(alone.actions, both.actions[2..]);
        assert_ne!(both.actions[..2], both.actions[2..]);
        assert!(snap.act(&obs[..4], None).is_err());
        assert!(
            snap.act(&obs[..3], Some(&mut a)).is_err(),
            "one stream per row"
        );
        Ok(())
    }
}
