//! Where a training run's wall time goes, per thread: physics, observation,
//! inference, update and waiting, so a user sees what sets the pace.

use super::rollout::WorkerTiming;
use std::fmt::Write;

/// Time spent by the main (learner) thread and by each rollout worker, s,
/// over the steps trained in this session.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct TrainTiming {
    /// Env steps trained in this session.
    pub steps: u64,
    /// Main thread: PPO updates.
    pub main_update_s: f64,
    /// Main thread: replaying worker rollouts through the normalizers and GAE.
    pub main_assemble_s: f64,
    /// Main thread: waiting for the workers' rollout.
    pub main_wait_s: f64,
    /// Main thread, synchronous path: policy inference between env steps.
    pub main_inference_s: f64,
    /// Main thread, synchronous path: stepping the envs (its share and the
    /// wait for the env threads, joined at every step).
    pub main_env_s: f64,
    /// Each rollout worker (empty on the synchronous path).
    pub workers: Vec<WorkerTiming>,
}

impl TrainTiming {
    /// Microseconds per trained env step.
    fn per_step_us(&self, s: f64) -> f64 {
        if self.steps == 0 {
            f64::NAN
        } else {
            1e6 * s / self.steps as f64
        }
    }

    /// Core time per env step, us: the work of every thread, waits excluded.
    pub fn core_us_per_step(&self) -> f64 {
        let main = self.main_update_s + self.main_assemble_s + self.main_inference_s;
        let workers: f64 = self.workers.iter().map(|w| w.busy_s()).sum();
        let env = if self.workers.is_empty() {
            self.main_env_s
        } else {
            0.0
        };
        self.per_step_us(main + workers + env)
    }

    /// A table, one row per thread, in us per trained env step.
    pub fn table(&self) -> String {
        let us = |s: f64| self.per_step_us(s);
        let mut t = String::new();
        let _ = writeln!(
            t,
            "| thread | physics | observation | inference | update | other | waiting |"
        );
        let _ = writeln!(t, "|---|---|---|---|---|---|---|");
        if self.workers.is_empty() {
            let _ = writeln!(
                t,
                "| main (sync) | {:.1} (env threads, joined per step) | | {:.1} | {:.1} | | |",
                us(self.main_env_s),
                us(self.main_inference_s),
                us(self.main_update_s),
            );
        } else {
            let _ = writeln!(
                t,
                "| main (learner) | | | | {:.1} | {:.1} | {:.1} |",
                us(self.main_update_s),
                us(self.main_assemble_s),
                us(self.main_wait_s),
            );
            for (k, w) in self.workers.iter().enumerate() {
                let _ = writeln!(
                    t,
                    "| worker {k} | {:.1} | {:.1} | {:.1} | | {:.1} | {:.1} |",
                    us(w.env.physics_s),
                    us(w.env.observe_s),
                    us(w.inference_s),
                    us(w.other_s),
                    us((w.wall_s - w.busy_s()).max(0.0)),
                );
            }
        }
        t
    }
}
