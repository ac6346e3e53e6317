//! The discretized arm converges to continuous-beam theory as N grows.

mod common;

use common::{bare_arm, load, settle};
use complexity_curriculum::arm::ArmSpec;
use complexity_curriculum::task::REACH_FRAME;

/// Settled tip (plane coordinates, m) under a constant moment on actuator 0.
fn tip_under_moment(segments: usize, moment_n_m: f64) -> [f64; 2] {
    let (model, mut data) = load(&bare_arm(segments, [0.0; 3]));
    let act0 = model.actuator("act0").unwrap();
    data.ctrl_mut()[act0.index()] = moment_n_m;
    settle(&mut data, 1e-10, 20.0);
    let tip = model.site("tip").unwrap();
    REACH_FRAME.to_plane(data.site_xpos(tip))
}

/// Closed form: a circular arc of curvature M/EI over the first actuator,
/// then a straight part.
fn closed_form_tip(arm: &ArmSpec, moment_n_m: f64) -> [f64; 2] {
    let kappa = moment_n_m / arm.bending_stiffness_n_m2;
    let theta = kappa * arm.actuator_length_m();
    let rest = arm.length_m - arm.actuator_length_m();
    [
        (1.0 - theta.cos()) / kappa + rest * theta.sin(),
        theta.sin() / kappa + rest * theta.cos(),
    ]
}

fn dist(a: [f64; 2], b: [f64; 2]) -> f64 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2)).sqrt()
}

#[test]
fn constant_moment_bends_first_actuator_into_the_beam_arc() {
    let arm = ArmSpec::default();
    let moment = 0.3 * arm.max_torque_n_m();
    let exact = closed_form_tip(&arm, moment);
    let deflection = dist(exact, [0.0, arm.length_m]);

    println!("N   tip error vs closed form (mm)   ratio to previous");
    let mut errors = Vec::new();
    for n in [2usize, 4, 8] {
        let e = dist(tip_under_moment(n, moment), exact);
        let ratio = errors.last().map(|p: &f64| p / e);
        println!(
            "{n:<3} {:<30.5} {}",
            e * 1e3,
            ratio.map_or(String::new(), |r| format!("{r:.2}"))
        );
        errors.push(e);
    }
    // At least second-order convergence: halving the segment length divides
    // the error by ~4 (3.8 leaves room for the settling residual).
    assert!(
        errors[0] / errors[1] >= 3.8,
        "N=2 -> 4 ratio {}",
        errors[0] / errors[1]
    );
    assert!(
        errors[1] / errors[2] >= 3.8,
        "N=4 -> 8 ratio {}",
        errors[1] / errors[2]
    );

    let tip20 = tip_under_moment(20, moment);
    let e20 = dist(tip20, exact);
    println!(
        "N=20 error {:.5} mm, deflection {:.3} mm",
        e20 * 1e3,
        deflection * 1e3
    );
    assert!(
        e20 < 0.01 * deflection,
        "N=20 tip error {e20} m vs deflection {deflection} m"
    );
    for n in [5usize, 10] {
        let d = dist(tip_under_moment(n, moment), tip20);
        println!("N={n} vs N=20: {:.4} mm", d * 1e3);
        assert!(d < 1e-4, "N={n} tip differs from N=20 by {d} m");
    }
}

#[test]
fn each_actuator_bends_by_moment_times_length_over_ei_at_every_n() {
    let arm = ArmSpec::default();
    let moment = 0.5 * arm.max_torque_n_m();
    for n in [1usize, 3, 7] {
        let (model, mut data) = load(&bare_arm(n, [0.0; 3]));
        data.ctrl_mut()[model.actuator("act2").unwrap().index()] = moment;
        settle(&mut data, 1e-10, 20.0);
        let bend: f64 = (0..n)
            .map(|s| data.qpos()[model.jnt_qposadr(model.joint(&format!("a2s{s}")).unwrap())])
            .sum();
        let expected = moment * arm.actuator_length_m() / arm.bending_stiffness_n_m2;
        assert!(
            (bend - expected).abs() < 1e-6,
            "N={n}: bend {bend} vs {expected}"
        );
        let other: f64 = data.qpos().iter().take(n).map(|q| q.abs()).sum();
        assert!(other < 1e-6, "actuator 0 moved by {other} rad");
    }
}

#[test]
fn cantilever_sags_as_small_deflection_beam_theory_predicts() {
    let arm = ArmSpec::default();
    // Gravity across the arm (along the plane's lateral axis), small enough
    // for the small-deflection formula: tip sag = w L^4 / (8 EI).
    let g = 0.5;
    let lateral = REACH_FRAME.lateral;
    let gravity = [lateral[0] * g, lateral[1] * g, lateral[2] * g];
    let (model, mut data) = load(&bare_arm(20, gravity));
    settle(&mut data, 1e-10, 20.0);
    let tip = REACH_FRAME.to_plane(data.site_xpos(model.site("tip").unwrap()));
    let w = arm.mass_kg / arm.length_m * g;
    let theory = w * arm.length_m.powi(4) / (8.0 * arm.bending_stiffness_n_m2);
    println!("sag {:.4} mm, theory {:.4} mm", tip[0] * 1e3, theory * 1e3);
    assert!(
        (tip[0] - theory).abs() < 0.02 * theory,
        "sag {} m vs beam theory {} m",
        tip[0],
        theory
    );
}
