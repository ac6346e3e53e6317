//! Where a training run's wall time goes, per thread: physics, observation,
//! inference, update and waiting, so a user sees what sets the pace.

use super::worker::WorkerTiming;
use std::fmt::Write;

/// Time spent by the main (learner) thread and by each rollout worker, s,
/// over the steps trained in this session.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct TrainTiming {
    /// Env steps trained in this session.
    pub steps: u64,
    /// Main thread: PPO updates, wall clock.
    pub main_update_s: f64,
    /// PPO updates, CPU time of the thread that ran them.
    pub main_update_cpu_s: f64,
    /// Main thread: replaying worker rollouts through the normalizers and GAE.
    pub main_assemble_s: f64,
    /// Main thread: waiting for the workers' rollout.
    pub main_wait_s: f64,
    /// Each rollout worker.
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

    /// The work per env step, us, waits excluded: physics, observation,
    /// inference and update, as core (CPU) time where it is measured so.
    /// Cores / this is the fastest the cores could train.
    pub fn work_us_per_step(&self) -> f64 {
        let work = self.workers.iter().map(|w| w.cpu_s).sum::<f64>()
            + self.main_update_cpu_s
            + self.main_assemble_s;
        self.per_step_us(work)
    }

    /// A table, one row per thread, in us per trained env step (wall clock
    /// on that thread; `cpu` is its core time).
    pub fn table(&self) -> String {
        let us = |s: f64| self.per_step_us(s);
        let mut t = String::new();
        let _ = writeln!(
            t,
            "| thread | physics | observation | inference | update | other | waiting | cpu |"
        );
        let _ = writeln!(t, "|---|---|---|---|---|---|---|---|");
        let _ = writeln!(
            t,
            "| main (learner) | | | | {:.1} | {:.1} | {:.1} | {:.1} (update) |",
            us(self.main_update_s),
            us(self.main_assemble_s),
            us(self.main_wait_s),
            us(self.main_update_cpu_s),
        );
        for (k, w) in self.workers.iter().enumerate() {
            let _ = writeln!(
                t,
                "| worker {k} | {:.1} | {:.1} | {:.1} | | {:.1} | {:.1} | {:.1} |",
                us(w.env.physics_s),
                us(w.env.observe_s),
                us(w.inference_s),
                us(w.other_s),
                us((w.wall_s - w.busy_s()).max(0.0)),
                us(w.cpu_s),
            );
        }
        t
    }
}
