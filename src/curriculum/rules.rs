//! The `curriculum:` section: the stages and the switch rule with its own
//! settings, read from and written to the flat YAML form, and validated.

use super::mix::{validate_mixes, StageMix};
use crate::value_error::OutOfRange;
use serde::{Deserialize, Serialize};

/// When to switch stages, with the settings of that rule alone.
#[derive(Debug, Clone, PartialEq)]
pub enum SwitchRule {
    /// A fixed share of the budget per stage.
    Fixed {
        /// Share of the step budget per stage (normalized to sum 1; one
        /// entry per stage).
        stage_fractions: Vec<f64>,
    },
    /// On a success threshold or a plateau, within min/max stage lengths.
    Adaptive(AdaptiveRule),
    /// When the top-N success falls behind the current-N success, or the
    /// top-N evaluation stops improving, within min/max stage lengths.
    Gap(GapRule),
}

/// The shortest and longest stage of the adaptive and gap rules, as
/// fractions of the whole budget (so every stage is reached).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StageBounds {
    /// Shortest stage, fraction of the whole budget.
    pub min_stage_fraction: f64,
    /// Longest non-final stage, fraction of the whole budget.
    pub max_stage_fraction: f64,
}

/// The adaptive rule's settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AdaptiveRule {
    /// Smoothed training success rate (0..1) that ends a stage.
    pub success_threshold: f64,
    /// Updates averaged for the success rate and the plateau test.
    pub window_updates: usize,
    /// A stage has plateaued when its smoothed return gained less than this
    /// (return units) over the last `window_updates` updates.
    pub plateau_min_gain: f64,
    /// Shortest and longest stage.
    pub bounds: StageBounds,
}

/// The transfer-gap rule's settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GapRule {
    /// Leave a stage when success at the current N exceeds success at the
    /// top N by more than this (fraction of episodes, 0..1).
    pub gap_tolerance: f64,
    /// Evaluations over which the top-N return must gain
    /// `gap_plateau_min_gain`, or the stage has taught what it can (count).
    pub gap_patience_evals: usize,
    /// The gain of the best top-N evaluation return over the last
    /// `gap_patience_evals` evaluations below which the stage ends (return
    /// units).
    pub gap_plateau_min_gain: f64,
    /// Shortest and longest stage.
    pub bounds: StageBounds,
}

impl SwitchRule {
    /// The rule's name in config files (`curriculum.rule`).
    pub fn name(&self) -> &'static str {
        match self {
            SwitchRule::Fixed { .. } => "fixed",
            SwitchRule::Adaptive(_) => "adaptive",
            SwitchRule::Gap(_) => "gap",
        }
    }

    /// Whether the rule decides at the top-N evaluations (it needs
    /// `train.eval_every_steps`).
    pub fn needs_evaluations(&self) -> bool {
        matches!(self, SwitchRule::Gap(_))
    }
}

/// The `curriculum:` section of a config. In YAML the rule's settings sit
/// flat beside `rule:` (`rule: gap` with `gap_tolerance: 0.1`, ...); the
/// settings of the other rules may stand there too (the embedded defaults
/// give every one) and are not used.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "CurriculumFile", into = "CurriculumFile")]
pub struct CurriculumConfig {
    /// Train through the stages when `--segments` is not given.
    pub enabled: bool,
    /// Segments per actuator of each stage, strictly rising.
    pub stages: Vec<usize>,
    /// The switch rule and its settings.
    pub rule: SwitchRule,
    /// Mixed-fidelity stages: per stage, the share of the rollout's envs at
    /// each N (empty: every env at the stage's N).
    pub mix: Vec<StageMix>,
    /// With `ppo.anneal_lr`: at every stage switch the step size restarts
    /// at `ppo.learning_rate` and anneals linearly to 0 over the rest of the
    /// run (a warm restart), instead of one anneal over the whole run that
    /// leaves the last stage a fraction of it.
    pub restart_lr: bool,
}

/// The rule names of a config file.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
enum RuleName {
    Fixed,
    Adaptive,
    Gap,
}

/// The `curriculum:` section as the file spells it: flat, every rule's
/// settings beside `rule` (see the embedded defaults for their docs).
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct CurriculumFile {
    enabled: bool,
    stages: Vec<usize>,
    rule: RuleName,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    stage_fractions: Option<Vec<f64>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    success_threshold: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    window_updates: Option<usize>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    plateau_min_gain: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    min_stage_fraction: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    max_stage_fraction: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    gap_tolerance: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    gap_patience_evals: Option<usize>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    gap_plateau_min_gain: Option<f64>,
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    mix: Vec<StageMix>,
    #[serde(default)]
    restart_lr: bool,
}

/// Gap rule defaults for files written before the rule existed.
const DEFAULT_GAP_TOLERANCE: f64 = 0.1;
const DEFAULT_GAP_PATIENCE_EVALS: usize = 3;
const DEFAULT_GAP_MIN_GAIN: f64 = 50.0;

impl TryFrom<CurriculumFile> for CurriculumConfig {
    type Error = String;
    fn try_from(f: CurriculumFile) -> Result<Self, String> {
        fn need<T>(rule: &str, field: &str, v: Option<T>) -> Result<T, String> {
            v.ok_or_else(|| format!("curriculum.rule {rule} needs curriculum.{field}"))
        }
        let bounds = |rule: &str| -> Result<StageBounds, String> {
            Ok(StageBounds {
                min_stage_fraction: need(rule, "min_stage_fraction", f.min_stage_fraction)?,
                max_stage_fraction: need(rule, "max_stage_fraction", f.max_stage_fraction)?,
            })
        };
        let rule = match f.rule {
            RuleName::Fixed => SwitchRule::Fixed {
                stage_fractions: need("fixed", "stage_fractions", f.stage_fractions.clone())?,
            },
            RuleName::Adaptive => SwitchRule::Adaptive(AdaptiveRule {
                success_threshold: need("adaptive", "success_threshold", f.success_threshold)?,
                window_updates: need("adaptive", "window_updates", f.window_updates)?,
                plateau_min_gain: need("adaptive", "plateau_min_gain", f.plateau_min_gain)?,
                bounds: bounds("adaptive")?,
            }),
            RuleName::Gap => SwitchRule::Gap(GapRule {
                gap_tolerance: f.gap_tolerance.unwrap_or(DEFAULT_GAP_TOLERANCE),
                gap_patience_evals: f.gap_patience_evals.unwrap_or(DEFAULT_GAP_PATIENCE_EVALS),
                gap_plateau_min_gain: f.gap_plateau_min_gain.unwrap_or(DEFAULT_GAP_MIN_GAIN),
                bounds: bounds("gap")?,
            }),
        };
        Ok(CurriculumConfig {
            enabled: f.enabled,
            stages: f.stages,
            rule,
            mix: f.mix,
            restart_lr: f.restart_lr,
        })
    }
}

impl From<CurriculumConfig> for CurriculumFile {
    fn from(c: CurriculumConfig) -> Self {
        let mut f = CurriculumFile {
            enabled: c.enabled,
            stages: c.stages,
            rule: RuleName::Fixed,
            stage_fractions: None,
            success_threshold: None,
            window_updates: None,
            plateau_min_gain: None,
            min_stage_fraction: None,
            max_stage_fraction: None,
            gap_tolerance: None,
            gap_patience_evals: None,
            gap_plateau_min_gain: None,
            mix: c.mix,
            restart_lr: c.restart_lr,
        };
        let mut bounds = |b: StageBounds| {
            f.min_stage_fraction = Some(b.min_stage_fraction);
            f.max_stage_fraction = Some(b.max_stage_fraction);
        };
        match c.rule {
            SwitchRule::Fixed { stage_fractions } => {
                f.stage_fractions = Some(stage_fractions);
            }
            SwitchRule::Adaptive(a) => {
                bounds(a.bounds);
                f.rule = RuleName::Adaptive;
                f.success_threshold = Some(a.success_threshold);
                f.window_updates = Some(a.window_updates);
                f.plateau_min_gain = Some(a.plateau_min_gain);
            }
            SwitchRule::Gap(g) => {
                bounds(g.bounds);
                f.rule = RuleName::Gap;
                f.gap_tolerance = Some(g.gap_tolerance);
                f.gap_patience_evals = Some(g.gap_patience_evals);
                f.gap_plateau_min_gain = Some(g.gap_plateau_min_gain);
            }
        }
        f
    }
}

/// `curriculum.<field> = value` must satisfy `ok`, else it is out of `allowed`.
fn check(field: &str, value: impl ToString, ok: bool, allowed: &str) -> Result<(), OutOfRange> {
    if ok {
        Ok(())
    } else {
        Err(OutOfRange::new(
            format!("curriculum.{field}"),
            value,
            allowed,
        ))
    }
}

impl StageBounds {
    fn validate(&self, stages: usize) -> Result<(), OutOfRange> {
        let k = (stages.max(2) - 1) as f64;
        if !(self.min_stage_fraction >= 0.0 && self.min_stage_fraction <= self.max_stage_fraction) {
            return Err(OutOfRange::new(
                "curriculum.min_stage_fraction",
                self.min_stage_fraction,
                "0 <= x <= max_stage_fraction",
            ));
        }
        if !(self.max_stage_fraction > 0.0 && self.max_stage_fraction * k < 1.0) {
            return Err(OutOfRange::new(
                "curriculum.max_stage_fraction",
                self.max_stage_fraction,
                "x > 0 and (stages - 1) * x < 1, so the last stage is reached",
            ));
        }
        Ok(())
    }
}

impl CurriculumConfig {
    /// Checks the section (the stages and the rule's own settings); the
    /// error names the field.
    pub fn validate(&self) -> Result<(), OutOfRange> {
        let err =
            |f: &str, v: String, a: String| Err(OutOfRange::new(format!("curriculum.{f}"), v, a));
        let max = crate::arm::MAX_SEGMENTS;
        if self.stages.is_empty()
            || self.stages.iter().any(|&n| n == 0 || n > max)
            || self.stages.windows(2).any(|w| w[1] <= w[0])
        {
            return err(
                "stages",
                format!("{:?}", self.stages),
                format!("a strictly rising list of segment counts in 1..={max}"),
            );
        }
        validate_mixes(&self.mix, &self.stages)?;
        match &self.rule {
            SwitchRule::Fixed { stage_fractions } => {
                if stage_fractions.len() != self.stages.len()
                    || stage_fractions.iter().any(|f| !(f.is_finite() && *f > 0.0))
                {
                    return err(
                        "stage_fractions",
                        format!("{stage_fractions:?}"),
                        "one positive share per stage".into(),
                    );
                }
            }
            SwitchRule::Adaptive(a) => {
                let threshold = a.success_threshold;
                check(
                    "success_threshold",
                    threshold,
                    (0.0..=1.0).contains(&threshold),
                    "0..=1",
                )?;
                let w = a.window_updates;
                check("window_updates", w, (1..=10_000).contains(&w), "1..=10000")?;
                let gain = a.plateau_min_gain;
                check(
                    "plateau_min_gain",
                    gain,
                    gain >= 0.0 && gain.is_finite(),
                    "x >= 0",
                )?;
                a.bounds.validate(self.stages.len())?;
            }
            SwitchRule::Gap(g) => {
                let tolerance = g.gap_tolerance;
                check(
                    "gap_tolerance",
                    tolerance,
                    (0.0..=1.0).contains(&tolerance),
                    "0..=1",
                )?;
                let k = g.gap_patience_evals;
                check("gap_patience_evals", k, (1..=1000).contains(&k), "1..=1000")?;
                let gain = g.gap_plateau_min_gain;
                check(
                    "gap_plateau_min_gain",
                    gain,
                    gain >= 0.0 && gain.is_finite(),
                    "x >= 0",
                )?;
                g.bounds.validate(self.stages.len())?;
            }
        }
        Ok(())
    }
}
