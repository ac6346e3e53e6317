//! Where the time of the update's minibatch steps goes, phase by phase
//! (`bench-update` prints it per minibatch).

use serde::Serialize;
use std::time::Instant;

/// Time spent in each phase of the update's minibatch steps, summed over
/// the minibatches (s). Each is the wall time of the thread that drives
/// the update.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct UpdatePhases {
    /// Minibatch steps run.
    pub minibatches: u64,
    /// Gathering the minibatch's rows and making its tensors (copies in).
    pub gather_s: f64,
    /// The loss: networks and PPO objective, forward.
    pub forward_s: f64,
    /// `backward()`: the gradients.
    pub backward_s: f64,
    /// Getting the gradient into one flat buffer: copying it out of
    /// candle, or (data-parallel) summing the halves' with the norm.
    pub grads_out_s: f64,
    /// The global gradient-norm clip (its norm pass, where separate).
    pub clip_s: f64,
    /// Adam's arithmetic.
    pub adam_s: f64,
    /// Copying θ out of the update's candle variable at its end.
    pub params_in_s: f64,
    /// Waiting for another thread's share of the minibatch.
    pub join_s: f64,
    /// Diagnostics and the rest of the loop.
    pub other_s: f64,
}

impl UpdatePhases {
    /// The phases as (name, seconds), in the order they run.
    pub fn named(&self) -> [(&'static str, f64); 9] {
        [
            ("gather", self.gather_s),
            ("forward", self.forward_s),
            ("backward", self.backward_s),
            ("grads out", self.grads_out_s),
            ("clip", self.clip_s),
            ("adam", self.adam_s),
            ("params in", self.params_in_s),
            ("join", self.join_s),
            ("other", self.other_s),
        ]
    }

    /// Sum of all phases (s).
    pub fn total_s(&self) -> f64 {
        self.named().iter().map(|(_, s)| s).sum()
    }

    /// `self - earlier`, phase by phase (the phases of the updates between).
    pub fn since(&self, earlier: &UpdatePhases) -> UpdatePhases {
        UpdatePhases {
            minibatches: self.minibatches - earlier.minibatches,
            gather_s: self.gather_s - earlier.gather_s,
            forward_s: self.forward_s - earlier.forward_s,
            backward_s: self.backward_s - earlier.backward_s,
            grads_out_s: self.grads_out_s - earlier.grads_out_s,
            clip_s: self.clip_s - earlier.clip_s,
            adam_s: self.adam_s - earlier.adam_s,
            params_in_s: self.params_in_s - earlier.params_in_s,
            join_s: self.join_s - earlier.join_s,
            other_s: self.other_s - earlier.other_s,
        }
    }
}

/// A stopwatch that books the time since its last lap to a phase.
pub(crate) struct PhaseClock {
    last: Instant,
}

impl PhaseClock {
    pub(crate) fn start() -> Self {
        PhaseClock {
            last: Instant::now(),
        }
    }

    /// Adds the time since the previous lap to `phase`.
    pub(crate) fn lap(&mut self, phase: &mut f64) {
        let now = Instant::now();
        *phase += (now - self.last).as_secs_f64();
        self.last = now;
    }
}
