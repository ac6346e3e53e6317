//! Episode figures gathered over one rollout.

use crate::env::EpisodeStats;

/// Sums over the episodes that ended in a rollout.
#[derive(Debug, Clone, Default)]
pub struct EpisodeTally {
    episodes: usize,
    return_sum: f64,
    successes: usize,
    distance_sum: f64,
}

impl EpisodeTally {
    /// Adds a finished episode.
    pub fn add(&mut self, e: &EpisodeStats) {
        self.episodes += 1;
        self.return_sum += e.episode_return;
        self.successes += usize::from(e.success);
        self.distance_sum += e.final_distance_cm;
    }

    /// Episodes counted.
    pub fn episodes(&self) -> usize {
        self.episodes
    }

    /// Mean return (NaN with no episode).
    pub fn mean_return(&self) -> f64 {
        self.mean(self.return_sum)
    }

    /// Success fraction (NaN with no episode).
    pub fn success_rate(&self) -> f64 {
        self.mean(self.successes as f64)
    }

    /// Mean final distance, cm (NaN with no episode).
    pub fn mean_final_distance_cm(&self) -> f64 {
        self.mean(self.distance_sum)
    }

    fn mean(&self, sum: f64) -> f64 {
        if self.episodes == 0 {
            f64::NAN
        } else {
            sum / self.episodes as f64
        }
    }
}
