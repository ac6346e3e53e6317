//! What the curriculum experiments measured about training at a low N and
//! judging at a higher one (EXPERIMENTS.md, issue 13): the table behind
//! `train`'s advice. A constant-N run at a costly N on a task where a much
//! cheaper N was measured to train a policy that does as well there is told
//! so before it starts; the advice holds for the scene it was measured on,
//! so it is given only for the task's default arm, physics and env.

use crate::config::Config;

/// One measured transfer: policies trained at `trained_segments` and judged
/// at `judged_segments` against policies trained there.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TransferRecord {
    /// The task.
    pub task: crate::task::TaskKind,
    /// N the cheap policies were trained at.
    pub trained_segments: usize,
    /// N both were judged at (the experiment's top N).
    pub judged_segments: usize,
    /// Mean final success of the cheap policies at the judged N (0..1).
    pub trained_success: f64,
    /// Mean final success of the policies trained at the judged N (0..1).
    pub judged_success: f64,
    /// Seeds per arm.
    pub seeds: usize,
    /// Mean training wall time of the cheap arm over the costly one.
    pub wall_ratio: f64,
}

/// The measured transfers that held (the cheap arm's final success at the
/// top N not lower by more than the 3 points); where they did not
/// (pushing), there is no row and no advice.
pub const TRANSFERS: &[TransferRecord] = &[
    // `compare --task planar_reach --arms constant,low,fixed,gap --seeds 5 --steps 2500000`
    // (experiments/curriculum/reach_top15): low N=2 74 +- 4 %, constant N=15 70 +- 5 % at N=15;
    // training wall 71 s vs 201 s.
    TransferRecord {
        task: crate::task::TaskKind::PlanarReach,
        trained_segments: 2,
        judged_segments: 15,
        trained_success: 0.74,
        judged_success: 0.70,
        seeds: 5,
        wall_ratio: 0.35,
    },
];

/// The advice for a fresh run of `config`, if a measured transfer covers
/// it: a constant N above the cheap N, up to the judged N, on the default
/// scene of its task.
pub fn advice(config: &Config) -> Option<String> {
    if config.curriculum.enabled {
        return None;
    }
    let defaults = Config::default_for(config.task);
    if config.arm != defaults.arm
        || config.physics != defaults.physics
        || config.env != defaults.env
    {
        return None;
    }
    let n = config.train.segments;
    TRANSFERS
        .iter()
        .find(|t| t.task == config.task && t.trained_segments < n && n <= t.judged_segments)
        .map(|t| {
            format!(
                "note: on {} policies trained at N={} scored {:.0} % at N={} against {:.0} % for \
                 policies trained there ({} seeds each, {:.2}x the wall time; EXPERIMENTS.md, \
                 issue 13): `--segments {}` or the default curriculum trains the same behaviour \
                 for less",
                t.task,
                t.trained_segments,
                100.0 * t.trained_success,
                t.judged_segments,
                100.0 * t.judged_success,
                t.seeds,
                t.wall_ratio,
                t.trained_segments
            )
        })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::task::TaskKind;

    fn constant(task: TaskKind, n: usize) -> Config {
        let mut c = Config::default_for(task);
        c.curriculum.enabled = false;
        c.train.segments = n;
        c
    }

    #[test]
    fn a_costly_constant_n_on_the_default_reaching_scene_is_advised_the_cheap_n() {
        let note = advice(&constant(TaskKind::PlanarReach, 15)).expect("advice at N=15");
        assert!(note.contains("`--segments 2`"), "{note}");
        assert!(note.contains("N=15"), "{note}");
        assert!(advice(&constant(TaskKind::PlanarReach, 10)).is_some());
    }

    #[test]
    fn no_advice_where_nothing_was_measured_to_transfer() {
        // At or below the cheap N, above the judged N, with the curriculum.
        assert_eq!(advice(&constant(TaskKind::PlanarReach, 2)), None);
        assert_eq!(advice(&constant(TaskKind::PlanarReach, 20)), None);
        assert_eq!(advice(&Config::default_for(TaskKind::PlanarReach)), None);
        // Pushing: the low N did not keep up (no row).
        assert_eq!(advice(&constant(TaskKind::BlockPush, 10)), None);
        // Another arm is another experiment.
        let mut stiff = constant(TaskKind::PlanarReach, 15);
        stiff.arm.bending_stiffness_n_m2 *= 2.0;
        assert_eq!(advice(&stiff), None);
    }
}
