//! Rollouts as MCAP files for Foxglove, and PNG renders of them.
//!
//! The environment fills a [`SceneFrame`] (geometry) and a [`StateRecord`]
//! (numbers) per step; [`McapRecorder`] writes them as a `/scene` topic of
//! Foxglove `SceneUpdate`s and a `/state` topic of plain JSON;
//! [`read_recording`] decodes such a file back and [`render_recording`]
//! draws one episode of it as PNG frames plus a filmstrip.

mod action_bars;
mod episodes;
mod filmstrip;
pub mod foxglove;
mod frame;
mod hand_capture;
mod hand_render;
mod hand_scene;
mod reader;
mod render;
mod scene_update;
mod state;
mod view;
mod writer;

pub use action_bars::{ActionBars, FRAME_BARS_PX};
pub use episodes::{export, random_actor, scene_frame, state_record, Actor};
pub use frame::{
    BlockPose, BoxPose, CylinderPose, FingerPiece, FingerPose, HandFrame, HandState, ObstaclePose,
    SceneFrame, StateRecord,
};
pub use hand_render::{HAND_FILMSTRIP_COLUMNS, HAND_FILMSTRIP_ROWS, HAND_VIEW_SPLIT_PX};
pub use hand_scene::{base_entity, finger_entity, fingertip_entity, CUBE_ENTITY, PALM_ENTITY};
pub use reader::{read_recording, EpisodeRecording, Recording};
pub use render::{
    render_frame_rgb, render_recording, RenderOptions, RenderSummary, FILMSTRIP_COLUMNS,
    FILMSTRIP_PANEL_PX, FILMSTRIP_ROWS, FILMSTRIP_SIZE_PX, FRAME_SIZE_PX, FRAME_TITLE_PX,
};
pub use scene_update::{
    ARM_ENTITY, BLOCK_ENTITY, FLOOR_ENTITY, OBSTACLE_ENTITY, SCENE_TOPIC, TARGET_ENTITY,
    TIP_ENTITY, WORLD_FRAME,
};
pub use state::{state_schema, STATE_SCHEMA_NAME, STATE_TOPIC};
pub use writer::{McapRecorder, RecordSummary, EPISODE_GAP_S, METADATA_NAME};

use std::path::PathBuf;
use thiserror::Error;

/// Failures writing, reading or rendering recordings.
#[derive(Debug, Error)]
pub enum RecordError {
    /// A file or folder could not be created, written, read or renamed.
    #[error("cannot {action} {}: {source}", path.display())]
    Io {
        /// What was being done ("create", "read", "rename").
        action: &'static str,
        /// The path involved.
        path: PathBuf,
        /// The OS error.
        source: std::io::Error,
    },
    /// The MCAP container is malformed or truncated (or could not be written).
    #[error("MCAP file {}: {source}", path.display())]
    Mcap {
        /// The file.
        path: PathBuf,
        /// What the `mcap` crate reported.
        source: mcap::McapError,
    },
    /// The container is fine but its content is not a recording of ours.
    #[error("{}: not a usable recording: {what}", path.display())]
    Malformed {
        /// The file.
        path: PathBuf,
        /// What is wrong with it.
        what: String,
    },
    /// The step handed to the recorder cannot be recorded (non-finite
    /// numbers, time running backwards, task or layout changing mid-file).
    #[error("cannot record step: {0}")]
    InvalidStep(String),
    /// The renderer was asked for something the recording does not have.
    #[error("cannot render: {0}")]
    InvalidRender(String),
    /// Drawing or encoding a PNG failed (fonts missing, disk full).
    #[error("rendering {}: {what}", path.display())]
    Render {
        /// The image being drawn.
        path: PathBuf,
        /// What plotters reported.
        what: String,
    },
}
