//! `mjcf`: write the scene a task simulates at N segments per actuator.

use crate::config::Config;
use crate::error::Result;
use crate::fsutil;
pub use crate::scene::scene_xml;
use crate::task::TaskKind;
use std::path::{Path, PathBuf};

/// The file name of a task's scene at N: `planar_reach_n05.xml`.
pub fn scene_file_name(task: TaskKind, segments: usize) -> String {
    format!("{}_n{segments:02}.xml", task.name())
}

/// Writes `DIR/<task>_nNN.xml` atomically and returns its path.
pub fn write_mjcf(config: &Config, segments: usize, out_dir: &Path) -> Result<PathBuf> {
    // Build the text first: a bad N must not leave a folder or file behind.
    let xml = scene_xml(config, segments)?;
    fsutil::create_dir_all(out_dir)?;
    let path = out_dir.join(scene_file_name(config.task, segments));
    fsutil::write_atomic(&path, xml.as_bytes())?;
    Ok(path)
}

/// The segment counts whose scenes are committed under `mjcf/`.
pub const COMMITTED_SEGMENTS: [usize; 8] = [1, 2, 4, 5, 8, 10, 15, 20];
