//! SoMoGym's reward terms (distances in cm, where its weights are defined).

/// Distance (cm) at or under which an episode step counts as a success.
pub const SUCCESS_DISTANCE_CM: f64 = 1.0;

/// SoMoGym's bonus bands on a distance d (cm); they add up:
/// +50 under 2 cm, +100 under 1 cm, +150 under 0.5 cm.
pub fn distance_bonus(d_cm: f64) -> f64 {
    let mut bonus = 0.0;
    if d_cm < 2.0 {
        bonus += 50.0;
    }
    if d_cm < 1.0 {
        bonus += 100.0;
    }
    if d_cm < 0.5 {
        bonus += 150.0;
    }
    bonus
}

/// Planar reaching: -10 d + bonuses, d = tip-target distance (cm).
pub fn reach_reward(d_cm: f64) -> f64 {
    -10.0 * d_cm + distance_bonus(d_cm)
}

/// Reaching around the obstacle: reaching's reward and -0.1 x the size of
/// the tip orientation error (rad), SoMoGym's `tip_orientation_reward`.
pub fn reach_obstacle_reward(d_cm: f64, orientation_error_rad: f64) -> f64 {
    reach_reward(d_cm) - 0.1 * orientation_error_rad.abs()
}

/// Block pushing: -10 m - 10 d + bonuses on d; d = block-target and
/// m = tip-block distance (cm).
pub fn push_reward(tip_block_cm: f64, block_target_cm: f64) -> f64 {
    -10.0 * tip_block_cm - 10.0 * block_target_cm + distance_bonus(block_target_cm)
}

/// SoMoGym's success rule: distance <= 1 cm.
pub fn is_success(d_cm: f64) -> bool {
    d_cm <= SUCCESS_DISTANCE_CM
}
