//! The fidelity curriculum: a schedule of stages, each a segment count N,
//! and the rule that says when to move to the next.
//!
//! Three rules. *Fixed*: each stage gets a share of the step budget.
//! *Adaptive*: leave a stage when the training episodes' success rate
//! (smoothed over `window_updates` updates) reaches `success_threshold`, or
//! when the smoothed return has not improved by `plateau_min_gain` over
//! `window_updates` updates. *Gap* (transfer gap): stay while the policy's
//! success at the top N keeps up with its success at the current N, both
//! measured on the run's fixed evaluation episodes (`train.eval_*`); leave
//! when the gap opens beyond `gap_tolerance`, or when the top-N evaluation
//! return has gained less than `gap_plateau_min_gain` over the last
//! `gap_patience_evals` evaluations (the cheap N has taught what transfers,
//! after Cutler et al.'s multi-fidelity RL, measured rather than modelled).
//! Adaptive and gap never leave before `min_stage_fraction` of the budget
//! and always by `max_stage_fraction`. Both fractions are of the whole
//! budget, so every stage is reached within `--steps`; the last stage takes
//! what is left.

mod mix;
mod rules;

pub use mix::{env_counts, StageMix};
pub use rules::{AdaptiveRule, CurriculumConfig, GapRule, StageBounds, SwitchRule};

/// One update's figures the switch rule looks at.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StageProgress {
    /// Env steps so far in the whole run.
    pub step: u64,
    /// Mean return of the update's finished episodes (NaN if none).
    pub mean_return: f64,
    /// Success rate of the update's finished episodes (NaN if none).
    pub success_rate: f64,
    /// Deterministic success at the top N on the fixed evaluation episodes
    /// (NaN when this update did not evaluate).
    pub eval_top_success: f64,
    /// Mean return of that evaluation (NaN when none ran).
    pub eval_top_return: f64,
    /// Deterministic success on the same episodes at the current N (NaN
    /// when none ran).
    pub eval_current_success: f64,
}

impl StageProgress {
    /// An update's training figures without an evaluation.
    pub fn training(step: u64, mean_return: f64, success_rate: f64) -> StageProgress {
        StageProgress {
            step,
            mean_return,
            success_rate,
            eval_top_success: f64::NAN,
            eval_top_return: f64::NAN,
            eval_current_success: f64::NAN,
        }
    }
}

/// Where a run is in its schedule, and the switch decision.
#[derive(Debug, Clone)]
pub struct Schedule {
    config: CurriculumConfig,
    total_steps: u64,
    stage: usize,
    stage_start_step: u64,
    history: Vec<StageProgress>,
}

fn mean(xs: impl Iterator<Item = f64>) -> f64 {
    let (s, n) = xs
        .filter(|x| x.is_finite())
        .fold((0.0, 0usize), |(s, n), x| (s + x, n + 1));
    if n == 0 {
        f64::NAN
    } else {
        s / n as f64
    }
}

impl Schedule {
    /// A schedule at the start of `stage`, which began at `stage_start_step`.
    pub fn new(
        config: CurriculumConfig,
        total_steps: u64,
        stage: usize,
        stage_start_step: u64,
    ) -> Schedule {
        Schedule {
            stage: stage.min(config.stages.len().saturating_sub(1)),
            config,
            total_steps,
            stage_start_step,
            history: Vec::new(),
        }
    }

    /// A one-stage schedule at constant N (no switch ever).
    pub fn constant(segments: usize, total_steps: u64) -> Schedule {
        let config = CurriculumConfig {
            enabled: false,
            stages: vec![segments],
            rule: SwitchRule::Fixed {
                stage_fractions: vec![1.0],
            },
            mix: Vec::new(),
            restart_lr: false,
        };
        Schedule::new(config, total_steps, 0, 0)
    }

    /// The rule in force.
    pub fn rule(&self) -> &SwitchRule {
        &self.config.rule
    }

    /// Current stage index.
    pub fn stage(&self) -> usize {
        self.stage
    }

    /// Segments per actuator of the current stage.
    pub fn segments(&self) -> usize {
        self.config.stages[self.stage]
    }

    /// The current stage's envs: (N, how many) for `num_envs` envs, the
    /// stage's own N first (all of them at it without a mix). `None` when
    /// the mix has more N than there are envs.
    pub fn env_mix(&self, num_envs: usize) -> Option<Vec<(usize, usize)>> {
        match self.config.mix.get(self.stage) {
            Some(mix) => env_counts(mix, self.segments(), num_envs),
            None => Some(vec![(self.segments(), num_envs)]),
        }
    }

    /// Segments of every stage.
    pub fn stages(&self) -> &[usize] {
        &self.config.stages
    }

    /// Step at which the current stage began.
    pub fn stage_start_step(&self) -> u64 {
        self.stage_start_step
    }

    /// Whether the learning rate restarts at every switch
    /// (`curriculum.restart_lr`, on a curriculum).
    pub fn restarts_lr(&self) -> bool {
        self.config.restart_lr
    }

    /// How far the learning-rate anneal is at `step` (0..1; the step size
    /// is `(1 - progress) x ppo.learning_rate`): through the whole run, or
    /// with `restart_lr` through the part from the current stage's start to
    /// the end of the run.
    pub fn lr_progress(&self, step: u64) -> f64 {
        let start = if self.config.restart_lr {
            self.stage_start_step.min(self.total_steps)
        } else {
            0
        };
        let span = self.total_steps.saturating_sub(start).max(1);
        (step.saturating_sub(start) as f64 / span as f64).clamp(0.0, 1.0)
    }

    /// Whether the current stage is the last.
    pub fn is_last(&self) -> bool {
        self.stage + 1 >= self.config.stages.len()
    }

    /// Fixed rule: the step at which the current stage ends.
    fn fixed_end(&self, fractions: &[f64]) -> u64 {
        let total: f64 = fractions.iter().sum();
        let upto: f64 = fractions[..=self.stage].iter().sum();
        (self.total_steps as f64 * upto / total).round() as u64
    }

    /// Records an update; returns true when the run should move to the next
    /// stage now (the caller then calls [`Schedule::advance`]).
    pub fn observe(&mut self, p: StageProgress) -> bool {
        self.history.push(p);
        if self.is_last() {
            return false;
        }
        let in_stage = p.step.saturating_sub(self.stage_start_step) as f64;
        let total = self.total_steps as f64;
        let bounds = match &self.config.rule {
            SwitchRule::Fixed { stage_fractions } => {
                return p.step >= self.fixed_end(stage_fractions)
            }
            SwitchRule::Adaptive(a) => a.bounds,
            SwitchRule::Gap(g) => g.bounds,
        };
        if in_stage < bounds.min_stage_fraction * total {
            return false;
        }
        if in_stage >= bounds.max_stage_fraction * total {
            return true;
        }
        match &self.config.rule {
            SwitchRule::Fixed { .. } => false,
            SwitchRule::Gap(g) => self.gap_says_move(g),
            SwitchRule::Adaptive(a) => {
                let w = a.window_updates;
                let h = &self.history;
                if h.len() < w {
                    return false;
                }
                let recent = &h[h.len() - w..];
                if mean(recent.iter().map(|r| r.success_rate)) >= a.success_threshold {
                    return true;
                }
                if h.len() < 2 * w {
                    return false;
                }
                let before = mean(
                    h[h.len() - 2 * w..h.len() - w]
                        .iter()
                        .map(|r| r.mean_return),
                );
                let now = mean(recent.iter().map(|r| r.mean_return));
                now - before < a.plateau_min_gain
            }
        }
    }

    /// The transfer-gap decision at the latest evaluation of this stage.
    fn gap_says_move(&self, g: &GapRule) -> bool {
        let evals: Vec<&StageProgress> = self
            .history
            .iter()
            .filter(|p| p.eval_top_success.is_finite() && p.eval_current_success.is_finite())
            .collect();
        let Some(last) = evals.last() else {
            return false;
        };
        if !self
            .history
            .last()
            .is_some_and(|p| p.eval_top_success.is_finite())
        {
            // Decide at evaluations only.
            return false;
        }
        if last.eval_current_success - last.eval_top_success > g.gap_tolerance {
            return true;
        }
        let k = g.gap_patience_evals;
        if evals.len() <= k {
            return false;
        }
        let best = |ps: &[&StageProgress]| {
            ps.iter()
                .map(|p| p.eval_top_return)
                .fold(f64::NEG_INFINITY, f64::max)
        };
        let (before, recent) = evals.split_at(evals.len() - k);
        best(recent) - best(before) < g.gap_plateau_min_gain
    }

    /// Moves to the next stage, starting at `step`.
    pub fn advance(&mut self, step: u64) {
        if !self.is_last() {
            self.stage += 1;
            self.stage_start_step = step;
            self.history.clear();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const BOUNDS: StageBounds = StageBounds {
        min_stage_fraction: 0.1,
        max_stage_fraction: 0.4,
    };

    fn adaptive() -> CurriculumConfig {
        CurriculumConfig {
            enabled: true,
            stages: vec![2, 4, 8],
            rule: SwitchRule::Adaptive(AdaptiveRule {
                success_threshold: 0.8,
                window_updates: 3,
                plateau_min_gain: 1.0,
                bounds: BOUNDS,
            }),
            mix: Vec::new(),
            restart_lr: false,
        }
    }

    #[test]
    fn a_warm_restart_anneals_from_the_stage_start_to_the_end() {
        let mut c = adaptive();
        c.restart_lr = true;
        let mut s = Schedule::new(c.clone(), 1000, 0, 0);
        assert_eq!(s.lr_progress(500), 0.5);
        s.advance(600);
        assert_eq!(s.lr_progress(600), 0.0);
        assert_eq!(s.lr_progress(800), 0.5);
        c.restart_lr = false;
        let s = Schedule::new(c, 1000, 1, 600);
        assert_eq!(s.lr_progress(800), 0.8);
    }

    fn gap_rule() -> SwitchRule {
        SwitchRule::Gap(GapRule {
            gap_tolerance: 0.1,
            gap_patience_evals: 2,
            gap_plateau_min_gain: 10.0,
            bounds: BOUNDS,
        })
    }

    fn feed(s: &mut Schedule, step: u64, ret: f64, succ: f64) -> bool {
        s.observe(StageProgress::training(step, ret, succ))
    }

    fn gap() -> Schedule {
        let mut c = adaptive();
        c.rule = gap_rule();
        c.validate().unwrap();
        Schedule::new(c, 1000, 0, 0)
    }

    /// An update at `step` that evaluated: top-N success and return, and
    /// current-N success.
    fn eval(s: &mut Schedule, step: u64, top: f64, top_return: f64, current: f64) -> bool {
        s.observe(StageProgress {
            eval_top_success: top,
            eval_top_return: top_return,
            eval_current_success: current,
            ..StageProgress::training(step, 0.0, 0.0)
        })
    }

    #[test]
    fn gap_rule_stays_while_the_top_n_keeps_up_and_improves() {
        let mut s = gap();
        // Evaluations every 20 steps, both N alike, top-N return rising.
        for (k, step) in (20..400).step_by(20).enumerate() {
            let ret = 100.0 * k as f64;
            let frac = (k as f64 / 30.0).min(0.9);
            assert!(
                !eval(&mut s, step, frac, ret, frac + 0.05),
                "moved at {step} though the top N keeps up"
            );
            assert!(
                !feed(&mut s, step + 10, -5.0, 0.0),
                "decides at evaluations only"
            );
        }
        assert!(
            eval(&mut s, 400, 0.5, 9999.0, 0.5),
            "the maximum must switch"
        );
    }

    #[test]
    fn gap_rule_moves_up_when_the_gap_opens_but_not_before_its_minimum() {
        let mut s = gap();
        // The current N succeeds, the top N does not: a gap of 0.6.
        assert!(!eval(&mut s, 50, 0.1, 0.0, 0.7), "before the minimum");
        assert!(eval(&mut s, 100, 0.1, 0.0, 0.7), "the gap opened");
        s.advance(100);
        // A gap within the tolerance does not move.
        assert!(!eval(&mut s, 200, 0.6, 10.0, 0.68));
        assert!(!eval(&mut s, 220, 0.62, 30.0, 0.7));
    }

    #[test]
    fn gap_rule_moves_up_when_the_top_n_stops_improving() {
        let mut s = gap();
        assert!(!eval(&mut s, 100, 0.3, 100.0, 0.3));
        assert!(!eval(&mut s, 120, 0.3, 200.0, 0.3));
        assert!(
            !eval(&mut s, 140, 0.3, 205.0, 0.3),
            "gained 105 over the last 2"
        );
        assert!(
            eval(&mut s, 160, 0.3, 201.0, 0.3),
            "best of the last 2 (205) is within 10 of the best before (200)"
        );
    }

    #[test]
    fn adaptive_switches_on_a_plateau_but_not_before_its_minimum() {
        let mut s = Schedule::new(adaptive(), 1000, 0, 0);
        // A flat return from the start: a plateau, but the minimum is 100 steps.
        for step in (10..100).step_by(10) {
            assert!(
                !feed(&mut s, step, -50.0, 0.0),
                "switched at {step} before the minimum"
            );
        }
        assert!(
            feed(&mut s, 100, -50.0, 0.0),
            "a plateau past the minimum must switch"
        );
        s.advance(100);
        assert_eq!((s.stage(), s.segments(), s.stage_start_step()), (1, 4, 100));
        // Still improving: no switch until the maximum (400 steps into the stage).
        let mut ret = -50.0;
        for step in (110..500).step_by(10) {
            ret += 5.0;
            assert!(
                !feed(&mut s, step, ret, 0.0),
                "switched at {step} while improving"
            );
        }
        assert!(feed(&mut s, 500, ret + 5.0, 0.0), "the maximum must switch");
        s.advance(500);
        assert!(s.is_last());
        assert!(
            !feed(&mut s, 990, 0.0, 1.0),
            "the last stage never switches"
        );
    }

    #[test]
    fn adaptive_switches_on_success() {
        let mut s = Schedule::new(adaptive(), 1000, 0, 0);
        let mut ret = 0.0;
        let mut switched_at = None;
        for step in (110..400).step_by(10) {
            ret += 10.0;
            if feed(&mut s, step, ret, 0.9) {
                switched_at = Some(step);
                break;
            }
        }
        assert_eq!(
            switched_at,
            Some(130),
            "three updates at 0.9 >= 0.8 past the minimum"
        );
    }

    #[test]
    fn fixed_rule_follows_its_shares_and_reaches_every_stage() {
        let mut c = adaptive();
        c.rule = SwitchRule::Fixed {
            stage_fractions: vec![1.0, 1.0, 2.0],
        };
        c.validate().unwrap();
        let mut s = Schedule::new(c, 1000, 0, 0);
        let mut switches = vec![];
        for step in (50..=1000).step_by(50) {
            if feed(&mut s, step, 0.0, 0.0) {
                switches.push(step);
                s.advance(step);
            }
        }
        assert_eq!(switches, vec![250, 500]);
        assert_eq!(s.segments(), 8);
    }

    #[test]
    fn invalid_sections_name_their_field() {
        let mut c = adaptive();
        c.stages = vec![4, 2];
        assert_eq!(c.validate().unwrap_err().field, "curriculum.stages");
        let mut c = adaptive();
        if let SwitchRule::Adaptive(a) = &mut c.rule {
            a.bounds.max_stage_fraction = 0.6;
        }
        assert_eq!(
            c.validate().unwrap_err().field,
            "curriculum.max_stage_fraction"
        );
        let mut c = adaptive();
        c.rule = gap_rule();
        if let SwitchRule::Gap(g) = &mut c.rule {
            g.gap_tolerance = 1.5;
        }
        assert_eq!(c.validate().unwrap_err().field, "curriculum.gap_tolerance");
    }
}
