//! The scene a run simulates: the MJCF text of a task at N segments per
//! actuator under a config. Below `env` (which compiles it) and `commands`
//! (which writes it to files).

use crate::arm::write_scene;
use crate::config::Config;
use crate::error::Result;
use crate::task::task_scene;

/// The MJCF text of a task at N under `config`.
pub fn scene_xml(config: &Config, segments: usize) -> Result<String> {
    let scene = task_scene(config.task, segments, &config.scene_params(segments))?;
    Ok(write_scene(&scene)?)
}
