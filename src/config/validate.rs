//! The allowed range of every field, checked with messages that name it.

use super::{embedded_unvalidated, Auto, Config, ConfigError};
use crate::task::TaskKind;
use crate::value_error::OutOfRange;

fn check_dt(dt: f64, action_time_s: f64) -> Result<(), ConfigError> {
    if !(dt > 0.0 && dt <= action_time_s) {
        return Err(out_of_range(
            "physics.physics_dt_s",
            dt,
            format!("0 < x <= env.action_time_s ({action_time_s}), or auto"),
        ));
    }
    let ratio = action_time_s / dt;
    if (ratio - ratio.round()).abs() > 1e-6 * ratio {
        return Err(out_of_range(
            "physics.physics_dt_s",
            dt,
            format!("a divisor of env.action_time_s ({action_time_s}), or auto"),
        ));
    }
    Ok(())
}

fn out_of_range(field: &str, value: impl ToString, allowed: impl ToString) -> ConfigError {
    ConfigError::OutOfRange(OutOfRange::new(field, value, allowed))
}

impl Config {
    /// The auto step table (`physics_table::default_physics`) was measured on the
    /// default arm, the task's ramp and the default spring-midpoint
    /// correction; a faster ramp or another arm moves faster or rings
    /// higher, and the table's step could be unfaithful (measured: the
    /// relaxed ramp of 20/s needs 0.5 ms at N=5 where the default needs
    /// 5 ms). A slower ramp is covered: it only moves slower.
    fn check_auto_step_is_measured(&self) -> Result<(), ConfigError> {
        let defaults = embedded_unvalidated(self.task);
        let midpoints = crate::physics_table::spring_midpoints_measured(self.task);
        let measured_for = format!(
            "the default arm, env.torque_rate_per_s <= {}, physics.spring_midpoint {} and the contact schemes of physics_table::contact_scheme_measured (the defaults: physics.fold_damping {}, contact.impedance up to {:?})",
            defaults.env.torque_rate_per_s,
            midpoints
                .iter()
                .map(f64::to_string)
                .collect::<Vec<_>>()
                .join(" or "),
            defaults.physics.fold_damping,
            defaults.contact.impedance
        );
        let differs = |field: &str, value: String| ConfigError::AutoNotMeasured {
            field: field.into(),
            value,
            measured_for: measured_for.clone(),
        };
        if self.env.torque_rate_per_s > defaults.env.torque_rate_per_s {
            return Err(differs(
                "env.torque_rate_per_s",
                self.env.torque_rate_per_s.to_string(),
            ));
        }
        if !midpoints.contains(&self.physics.spring_midpoint) {
            return Err(differs(
                "physics.spring_midpoint",
                self.physics.spring_midpoint.to_string(),
            ));
        }
        let measured = crate::physics_table::contact_scheme_measured(
            self.task,
            self.physics.fold_damping,
            self.contact.impedance,
            defaults.physics.fold_damping,
        );
        if !measured {
            return Err(
                if self.physics.fold_damping == defaults.physics.fold_damping {
                    differs("contact.impedance", format!("{:?}", self.contact.impedance))
                } else {
                    differs(
                        "physics.fold_damping",
                        self.physics.fold_damping.to_string(),
                    )
                },
            );
        }
        if self.arm != defaults.arm {
            // Name the first field that differs (the arm serializes as a map).
            let ours = serde_yaml::to_value(&self.arm).ok();
            let theirs = serde_yaml::to_value(&defaults.arm).ok();
            let field = match (ours.as_ref(), theirs.as_ref()) {
                (Some(serde_yaml::Value::Mapping(a)), Some(serde_yaml::Value::Mapping(b))) => {
                    a.iter().find(|(k, v)| b.get(k) != Some(v)).map(|(k, v)| {
                        let key = k.as_str().unwrap_or("?");
                        let value = serde_yaml::to_string(v).unwrap_or_default();
                        (format!("arm.{key}"), value.trim().to_string())
                    })
                }
                _ => None,
            };
            let (field, value) = field.unwrap_or_else(|| ("arm".into(), format!("{:?}", self.arm)));
            return Err(differs(&field, value));
        }
        Ok(())
    }

    /// The arm the task's observation is written for: a planar task's
    /// backbone is a plane curve (no side axis, no neutral-axis offset, which
    /// its 2D kinematics leave out); the hand's fingers are one actuator
    /// with a side axis each.
    fn check_arm_shape(&self) -> Result<(), ConfigError> {
        if self.task.is_3d() {
            if self.arm.actuators != 1 {
                return Err(out_of_range(
                    "arm.actuators",
                    self.arm.actuators,
                    "1 (a finger of in_hand_manipulation is one actuator)",
                ));
            }
            if self.arm.side_axis.is_none() {
                return Err(out_of_range(
                    "arm.side_axis",
                    "null",
                    "a side axis (in_hand_manipulation's fingers bend about two axes)",
                ));
            }
        } else {
            if self.physics.resting_island && self.task != TaskKind::BlockPush {
                return Err(out_of_range(
                    "physics.resting_island",
                    "true",
                    format!(
                        "false on {} (only in_hand_manipulation's cube and block_push's block \
                         have resting islands)",
                        self.task
                    ),
                ));
            }
            if self.physics.resting_island && self.contact.skin_spheres == 0 {
                return Err(out_of_range(
                    "physics.resting_island",
                    "true",
                    "false without a skin (contact.skin_spheres 0: the block's island needs \
                     the scene's explicit contact pairs)",
                ));
            }
            if self.arm.side_axis.is_some() {
                return Err(out_of_range(
                    "arm.side_axis",
                    "a side axis",
                    format!(
                        "null on {} (a planar task's arm bends in its plane)",
                        self.task
                    ),
                ));
            }
            if self.arm.neutral_axis_offset_m != 0.0 {
                return Err(out_of_range(
                    "arm.neutral_axis_offset_m",
                    self.arm.neutral_axis_offset_m,
                    format!("0 on {} (its planar backbone has no offset)", self.task),
                ));
            }
        }
        Ok(())
    }

    /// Checks every range; the error names the field.
    pub fn validate(&self) -> Result<(), ConfigError> {
        self.arm.validate()?;
        self.check_arm_shape()?;
        let p = &self.physics;
        let e = &self.env;
        if !(e.action_time_s > 0.0 && e.action_time_s <= 1.0) {
            return Err(out_of_range(
                "env.action_time_s",
                e.action_time_s,
                "0 < x <= 1",
            ));
        }
        match p.physics_dt_s {
            Auto::Fixed(dt) => check_dt(dt, e.action_time_s)?,
            Auto::Auto(_) => self.check_auto_step_is_measured()?,
        }
        if !(1..=10_000).contains(&p.solver_iterations) {
            return Err(out_of_range(
                "physics.solver_iterations",
                p.solver_iterations,
                "1..=10000",
            ));
        }
        if !(p.solver_tolerance >= 0.0 && p.solver_tolerance < 1.0) {
            return Err(out_of_range(
                "physics.solver_tolerance",
                p.solver_tolerance,
                "0 <= x < 1",
            ));
        }
        if !(0.0..=1.0).contains(&p.spring_midpoint) {
            return Err(out_of_range(
                "physics.spring_midpoint",
                p.spring_midpoint,
                "0 <= x <= 1",
            ));
        }
        let c = &self.contact;
        if c.skin_spheres > 400 {
            return Err(out_of_range(
                "contact.skin_spheres",
                c.skin_spheres,
                "0..=400 (0 = the segment capsules collide)",
            ));
        }
        if !(c.timeconst_s > 0.0 && c.timeconst_s <= 1.0) {
            return Err(out_of_range(
                "contact.timeconst_s",
                c.timeconst_s,
                "0 < x <= 1",
            ));
        }
        let [dmin, dmax] = c.impedance;
        if !(dmin > 0.0 && dmin <= dmax && dmax < 1.0) {
            return Err(out_of_range(
                "contact.impedance",
                format!("[{dmin}, {dmax}]"),
                "[dmin, dmax] with 0 < dmin <= dmax < 1",
            ));
        }
        if !(1..=100_000).contains(&e.episode_steps) {
            return Err(out_of_range(
                "env.episode_steps",
                e.episode_steps,
                "1..=100000",
            ));
        }
        if !(e.torque_rate_per_s > 0.0 && e.torque_rate_per_s.is_finite()) {
            return Err(out_of_range(
                "env.torque_rate_per_s",
                e.torque_rate_per_s,
                "x > 0",
            ));
        }
        if !(e.settle_time_s >= 0.0 && e.settle_time_s <= 100.0) {
            return Err(out_of_range(
                "env.settle_time_s",
                e.settle_time_s,
                "0 <= x <= 100",
            ));
        }
        if !(e.gravity_factor >= 0.0 && e.gravity_factor <= 10.0) {
            return Err(out_of_range(
                "env.gravity_factor",
                e.gravity_factor,
                "0 <= x <= 10",
            ));
        }
        if !(e.block_start_noise_m >= 0.0 && e.block_start_noise_m <= 0.02) {
            return Err(out_of_range(
                "env.block_start_noise_m",
                e.block_start_noise_m,
                "0 <= x <= 0.02",
            ));
        }
        if !(e.action_noise_std >= 0.0 && e.action_noise_std <= 1.0) {
            return Err(out_of_range(
                "env.action_noise_std",
                e.action_noise_std,
                "0 <= x <= 1",
            ));
        }
        self.ppo.validate()?;
        self.curriculum.validate()?;
        if let Some(mix) = self
            .curriculum
            .mix
            .iter()
            .find(|m| m.len() > self.ppo.num_envs)
        {
            return Err(out_of_range(
                "curriculum.mix",
                format!("{mix:?}"),
                format!(
                    "at most ppo.num_envs ({}) N per stage: each N needs an env",
                    self.ppo.num_envs
                ),
            ));
        }
        let t = &self.train;
        if t.total_steps == 0 {
            return Err(out_of_range("train.total_steps", t.total_steps, "x >= 1"));
        }
        if !(1..=crate::arm::MAX_SEGMENTS).contains(&t.segments) {
            return Err(out_of_range(
                "train.segments",
                t.segments,
                format!("1..={}", crate::arm::MAX_SEGMENTS),
            ));
        }
        if !(1..=256).contains(&t.env_threads) {
            return Err(out_of_range("train.env_threads", t.env_threads, "1..=256"));
        }
        if t.checkpoint_every_updates == 0 {
            return Err(out_of_range("train.checkpoint_every_updates", 0, "x >= 1"));
        }
        if t.keep_checkpoints == 0 {
            return Err(out_of_range("train.keep_checkpoints", 0, "x >= 1"));
        }
        if t.plot_every_updates == 0 {
            return Err(out_of_range("train.plot_every_updates", 0, "x >= 1"));
        }
        t.validate_eval()?;
        if self.curriculum.enabled
            && self.curriculum.rule.needs_evaluations()
            && t.eval_every_steps == 0
        {
            return Err(out_of_range(
                "train.eval_every_steps",
                0,
                "x >= 1 (curriculum.rule gap decides at evaluations)",
            ));
        }
        Ok(())
    }
}
