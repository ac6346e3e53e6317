//! Rollout storage and generalized advantage estimation (GAE), laid out and
//! computed exactly as CleanRL's `ppo_continuous_action.py`.

use super::error::PpoError;

/// One rollout: `num_steps` steps of `num_envs` envs, step-major
/// (`[step][env][...]`), plus the advantages and returns GAE derives.
#[derive(Debug, Clone)]
pub struct RolloutBuffer {
    num_steps: usize,
    num_envs: usize,
    obs_dim: usize,
    act_dim: usize,
    len: usize,
    /// Observations as the policy saw them (normalized), `[T*N*obs_dim]`.
    pub(crate) obs: Vec<f32>,
    /// Sampled (unclipped) actions, `[T*N*act_dim]`.
    pub(crate) actions: Vec<f32>,
    /// Log-probabilities of the actions when sampled, `[T*N]`.
    pub(crate) log_probs: Vec<f32>,
    /// Rewards of each step, `[T*N]`.
    pub(crate) rewards: Vec<f32>,
    /// CleanRL's `dones[t]`: 1 when `obs[t]` starts a new episode, `[T*N]`.
    pub(crate) prev_dones: Vec<f32>,
    /// Critic values of `obs[t]`, `[T*N]`.
    pub(crate) values: Vec<f32>,
    /// GAE advantages, `[T*N]` (valid after `compute_gae`).
    pub(crate) advantages: Vec<f32>,
    /// Value targets `advantages + values`, `[T*N]` (valid after `compute_gae`).
    pub(crate) returns: Vec<f32>,
    gae_done: bool,
}

fn check_len(what: &'static str, got: usize, expected: usize) -> Result<(), PpoError> {
    if got == expected {
        Ok(())
    } else {
        Err(PpoError::Length {
            what,
            expected,
            got,
        })
    }
}

impl RolloutBuffer {
    /// An empty buffer for `num_steps` steps of `num_envs` envs.
    pub fn new(num_steps: usize, num_envs: usize, obs_dim: usize, act_dim: usize) -> Self {
        let n = num_steps * num_envs;
        RolloutBuffer {
            num_steps,
            num_envs,
            obs_dim,
            act_dim,
            len: 0,
            obs: vec![0.0; n * obs_dim],
            actions: vec![0.0; n * act_dim],
            log_probs: vec![0.0; n],
            rewards: vec![0.0; n],
            prev_dones: vec![0.0; n],
            values: vec![0.0; n],
            advantages: vec![0.0; n],
            returns: vec![0.0; n],
            gae_done: false,
        }
    }

    /// Steps stored so far.
    pub fn len(&self) -> usize {
        self.len
    }

    /// True before the first push.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// True once `num_steps` steps are stored.
    pub fn is_full(&self) -> bool {
        self.len == self.num_steps
    }

    /// Transitions held when full: `num_steps * num_envs`.
    pub fn capacity(&self) -> usize {
        self.num_steps * self.num_envs
    }

    /// Observation width.
    pub fn obs_dim(&self) -> usize {
        self.obs_dim
    }

    /// Action width.
    pub fn act_dim(&self) -> usize {
        self.act_dim
    }

    /// Empties the buffer for the next rollout (storage is kept).
    pub fn clear(&mut self) {
        self.len = 0;
        self.gae_done = false;
    }

    /// Stores one step of all envs.
    ///
    /// - `obs`: the NORMALIZED observations the policy acted on
    ///   (`ActOutput::norm_obs`), `[num_envs * obs_dim]`.
    /// - `actions`, `log_probs`, `values`: from the same `Learner::act` call.
    /// - `rewards`: this step's (scaled) rewards. For an episode cut by a time
    ///   limit, add `gamma * Learner::values(final_obs)` to its reward here.
    /// - `prev_dones`: CleanRL's `dones[step]`: true when the PREVIOUS step
    ///   ended env i's episode, i.e. `obs` is a reset observation.
    pub fn push(
        &mut self,
        obs: &[f32],
        actions: &[f32],
        log_probs: &[f32],
        rewards: &[f32],
        prev_dones: &[bool],
        values: &[f32],
    ) -> Result<(), PpoError> {
        if self.is_full() {
            return Err(PpoError::BufferFull {
                num_steps: self.num_steps,
            });
        }
        let n = self.num_envs;
        check_len("obs", obs.len(), n * self.obs_dim)?;
        check_len("actions", actions.len(), n * self.act_dim)?;
        check_len("log_probs", log_probs.len(), n)?;
        check_len("rewards", rewards.len(), n)?;
        check_len("prev_dones", prev_dones.len(), n)?;
        check_len("values", values.len(), n)?;
        let t = self.len;
        let (od, ad) = (self.obs_dim, self.act_dim);
        self.obs[t * n * od..(t + 1) * n * od].copy_from_slice(obs);
        self.actions[t * n * ad..(t + 1) * n * ad].copy_from_slice(actions);
        let row = t * n..(t + 1) * n;
        self.log_probs[row.clone()].copy_from_slice(log_probs);
        self.rewards[row.clone()].copy_from_slice(rewards);
        self.values[row.clone()].copy_from_slice(values);
        for (d, &b) in self.prev_dones[row].iter_mut().zip(prev_dones) {
            *d = if b { 1.0 } else { 0.0 };
        }
        self.len += 1;
        self.gae_done = false;
        Ok(())
    }

    /// GAE(gamma, lambda) over the full buffer, as CleanRL: `last_values`
    /// are the critic's values of the observations after the last step and
    /// `last_dones` whether the last step ended each env's episode.
    pub fn compute_gae(
        &mut self,
        last_values: &[f32],
        last_dones: &[bool],
        gamma: f64,
        lambda: f64,
    ) -> Result<(), PpoError> {
        if !self.is_full() {
            return Err(PpoError::BufferNotFull {
                len: self.len,
                num_steps: self.num_steps,
            });
        }
        let n = self.num_envs;
        check_len("last_values", last_values.len(), n)?;
        check_len("last_dones", last_dones.len(), n)?;
        for e in 0..n {
            let mut last_gae = 0.0f64;
            for t in (0..self.num_steps).rev() {
                let (next_nonterminal, next_value) = if t + 1 == self.num_steps {
                    let done = if last_dones[e] { 1.0 } else { 0.0 };
                    (1.0 - done, last_values[e] as f64)
                } else {
                    let i = (t + 1) * n + e;
                    (1.0 - self.prev_dones[i] as f64, self.values[i] as f64)
                };
                let i = t * n + e;
                let value = self.values[i] as f64;
                let delta = self.rewards[i] as f64 + gamma * next_value * next_nonterminal - value;
                last_gae = delta + gamma * lambda * next_nonterminal * last_gae;
                self.advantages[i] = last_gae as f32;
                self.returns[i] = (last_gae + value) as f32;
            }
        }
        self.gae_done = true;
        Ok(())
    }

    /// True once `compute_gae` ran on the current contents.
    pub fn has_advantages(&self) -> bool {
        self.gae_done
    }

    /// GAE advantages, step-major `[num_steps * num_envs]`.
    pub fn advantages(&self) -> &[f32] {
        &self.advantages
    }

    /// Value targets (advantages + values), step-major.
    pub fn returns(&self) -> &[f32] {
        &self.returns
    }

    /// Rewards as pushed, step-major.
    pub fn rewards(&self) -> &[f32] {
        &self.rewards
    }

    /// Critic values as pushed, step-major.
    pub fn values(&self) -> &[f32] {
        &self.values
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Two envs, three steps, gamma 0.9, lambda 0.8. Env 0's episode ends
    /// after step 0 (so step 1 starts a new one) and its last step is
    /// bootstrapped with V = 10; env 1 runs through, and its final step is
    /// terminal (no bootstrap).
    #[test]
    fn gae_matches_hand_computation() -> Result<(), PpoError> {
        let mut b = RolloutBuffer::new(3, 2, 1, 1);
        let z2 = [0.0, 0.0];
        // (rewards, prev_dones, values) per step for envs [0, 1].
        b.push(&z2, &z2, &z2, &[1.0, 0.0], &[false, false], &[0.5, 1.0])?;
        b.push(&z2, &z2, &z2, &[2.0, 0.0], &[true, false], &[1.0, 2.0])?;
        b.push(&z2, &z2, &z2, &[3.0, 1.0], &[false, false], &[2.0, 3.0])?;
        b.compute_gae(&[10.0, 99.0], &[false, true], 0.9, 0.8)?;

        // Env 0:
        // t=2: delta = 3 + 0.9*10 - 2 = 10;          A = 10
        // t=1: delta = 2 + 0.9*2 - 1 = 2.8;          A = 2.8 + 0.72*10 = 10
        // t=0: next obs starts an episode: delta = 1 - 0.5 = 0.5; A = 0.5
        // Env 1:
        // t=2: terminal: delta = 1 - 3 = -2;         A = -2
        // t=1: delta = 0 + 0.9*3 - 2 = 0.7;          A = 0.7 + 0.72*(-2) = -0.74
        // t=0: delta = 0 + 0.9*2 - 1 = 0.8;          A = 0.8 + 0.72*(-0.74) = 0.2672
        let expect_adv = [0.5, 0.2672, 10.0, -0.74, 10.0, -2.0];
        let values = [0.5, 1.0, 1.0, 2.0, 2.0, 3.0];
        for i in 0..6 {
            assert!(
                (b.advantages()[i] - expect_adv[i]).abs() < 1e-6,
                "adv[{i}] = {}",
                b.advantages()[i]
            );
            assert!((b.returns()[i] - (expect_adv[i] + values[i])).abs() < 1e-6);
        }
        Ok(())
    }

    #[test]
    fn push_checks_lengths_and_capacity() -> Result<(), PpoError> {
        let mut b = RolloutBuffer::new(1, 2, 3, 1);
        let e = b.push(
            &[0.0; 5],
            &[0.0; 2],
            &[0.0; 2],
            &[0.0; 2],
            &[false; 2],
            &[0.0; 2],
        );
        assert!(matches!(e, Err(PpoError::Length { what: "obs", .. })));
        assert!(matches!(
            b.compute_gae(&[0.0; 2], &[false; 2], 0.99, 0.95),
            Err(PpoError::BufferNotFull { .. })
        ));
        b.push(
            &[0.0; 6],
            &[0.0; 2],
            &[0.0; 2],
            &[0.0; 2],
            &[false; 2],
            &[0.0; 2],
        )?;
        let e = b.push(
            &[0.0; 6],
            &[0.0; 2],
            &[0.0; 2],
            &[0.0; 2],
            &[false; 2],
            &[0.0; 2],
        );
        assert!(matches!(e, Err(PpoError::BufferFull { .. })));
        b.clear();
        assert!(b.is_empty());
        Ok(())
    }
}
