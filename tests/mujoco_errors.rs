//! MuJoCo errors and warnings come back to Rust; nothing blocks or aborts.

use complexity_curriculum::mujoco::{Data, MjError, Model};
use std::sync::Arc;

const PENDULUM: &str = r#"<mujoco>
  <option timestep="0.001"/>
  <worldbody>
    <body name="link">
      <joint name="hinge" type="hinge" axis="1 0 0"/>
      <geom type="capsule" fromto="0 0 0 0 0 -0.1" size="0.01"/>
      <site name="end" pos="0 0 -0.1"/>
    </body>
  </worldbody>
</mujoco>"#;

/// Twenty boxes above a floor: the model compiles (no contact at the
/// reference pose) but contacts on landing need more stack than `nstack`.
fn falling_boxes_with_stack(nstack: usize) -> String {
    let boxes: String = (0..20)
        .map(|i| {
            format!(
                "<body pos=\"{} 0 0.011\"><freejoint/><geom type=\"box\" size=\"0.01 0.01 0.01\"/></body>",
                i as f64 * 0.03
            )
        })
        .collect();
    format!(
        "<mujoco><size nstack=\"{nstack}\"/><worldbody><geom type=\"plane\" size=\"1 1 0.1\"/>{boxes}</worldbody></mujoco>"
    )
}

#[test]
fn a_too_small_stack_is_an_err_with_mujocos_message_and_others_keep_stepping() {
    let small = Arc::new(Model::from_xml(&falling_boxes_with_stack(3000)).unwrap());
    let good = Arc::new(Model::from_xml(PENDULUM).unwrap());
    let mut good_data = Data::new(good.clone()).unwrap();
    good_data.qpos_mut()[0] = 0.3;

    let mut small_data = Data::new(small.clone()).unwrap();
    let result = (0..100).try_for_each(|_| small_data.step());
    match result {
        Err(MjError::Runtime { message, .. }) => {
            assert!(
                message.to_lowercase().contains("stack"),
                "message: {message}"
            )
        }
        other => panic!("expected a runtime error, got {other:?}"),
    }
    // The failure left no damage: other models step on.
    for _ in 0..1000 {
        good_data.step().unwrap();
    }
    assert!(good_data.qpos()[0].is_finite() && good_data.time_s() > 0.99);
    // The failed data was reset to the reference pose, not left corrupted.
    assert_eq!(small_data.time_s(), 0.0);
    assert!(small_data.qvel().iter().all(|&v| v == 0.0));
    assert!((small_data.qpos()[2] - 0.011).abs() < 1e-12);
}

#[test]
fn compile_errors_carry_the_parser_message() {
    match Model::from_xml("<mujoco><worldbody><body></mujoco>") {
        Err(MjError::Compile(msg)) => assert!(!msg.is_empty()),
        other => panic!("expected a compile error, got {other:?}"),
    }
}

#[test]
fn lookups_by_name_are_typed_and_absent_names_are_errors() {
    let model = Model::from_xml(PENDULUM).unwrap();
    assert_eq!(model.body("link").unwrap().index(), 1);
    assert_eq!(model.site("end").unwrap().index(), 0);
    assert_eq!(model.joint("hinge").unwrap().index(), 0);
    let err = model.site("nope").unwrap_err();
    assert_eq!(err.to_string(), "the model has no site named 'nope'");
    assert!(model.actuator("x").is_err() && model.tendon("x").is_err());
}

#[test]
fn instability_is_counted_and_warned_without_a_log_file() {
    let dir = tempfile::tempdir().unwrap();
    std::env::set_current_dir(dir.path()).unwrap();
    let model = Arc::new(Model::from_xml(PENDULUM).unwrap());
    let mut data = Data::new(model).unwrap();
    Data::take_thread_warnings();
    data.qvel_mut()[0] = f64::NAN;
    data.step().unwrap();
    assert!(data.warnings().diverged(), "{:?}", data.warnings());
    let (count, message) = Data::take_thread_warnings();
    assert!(count >= 1, "no warning reached the handler");
    assert!(
        message.to_lowercase().contains("qvel") || message.to_lowercase().contains("nan"),
        "{message}"
    );
    // MuJoCo reset the data by itself; it is finite again.
    assert!(data.qvel().iter().all(|v| v.is_finite()));
    assert!(!dir.path().join("MUJOCO_LOG.TXT").exists());
}
