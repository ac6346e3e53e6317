//! [`McapRecorder`]: writes rollouts step by step into an MCAP file that
//! Foxglove opens directly.
//!
//! The file is written under a hidden temporary name next to the final
//! path and renamed on [`McapRecorder::finish`]; dropping the recorder
//! without finishing deletes the temporary file, so an aborted export
//! never leaves a half file under the final name.

use super::foxglove::{
    Timestamp, MESSAGE_ENCODING, SCENE_UPDATE_SCHEMA, SCENE_UPDATE_SCHEMA_NAME, SCHEMA_ENCODING,
};
use super::scene_update::{check_frame, scene_update, SCENE_TOPIC};
use super::state::{check_state, state_schema, StateMessage, STATE_SCHEMA_NAME, STATE_TOPIC};
use super::{RecordError, SceneFrame, StateRecord};
use mcap::records::{MessageHeader, Metadata};
use std::collections::BTreeMap;
use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};

/// Pause in file time between episodes, so Foxglove's timeline shows them
/// apart and times stay monotone.
pub const EPISODE_GAP_S: f64 = 0.5;

/// Name of the MCAP metadata record holding task, segments and format.
pub const METADATA_NAME: &str = "complexity_curriculum";

/// Format version written into the metadata record.
pub(crate) const FORMAT_VERSION: &str = "1";

/// What a finished recording holds.
#[derive(Debug, Clone, PartialEq)]
pub struct RecordSummary {
    /// Messages written (two per step: `/scene` and `/state`).
    pub messages: usize,
    /// File time from the first to the last message, gaps included.
    pub duration_s: f64,
    /// Size of the final file.
    pub bytes: u64,
    /// Episodes with at least one step.
    pub episodes: usize,
}

type Mcap = mcap::Writer<BufWriter<File>>;

/// Streams steps of one task and segment count into an MCAP file.
pub struct McapRecorder {
    /// `None` once finished (so `Drop` knows there is nothing to clean).
    writer: Option<Mcap>,
    final_path: PathBuf,
    temp_path: PathBuf,
    task: String,
    segments: usize,
    scene_channel: u16,
    /// Channel of `/state` and the observation layout of its schema (and
    /// whether it lists the hand), created at the first step when the names
    /// are known.
    state_channel: Option<(u16, (Vec<String>, bool))>,
    /// File time at which the current episode's time 0 lies.
    episode_origin_ns: u64,
    /// Whether the current episode has steps yet.
    episode_open: bool,
    last_episode: Option<usize>,
    first_ns: Option<u64>,
    last_ns: u64,
    sequence: u32,
    messages: usize,
    episodes: usize,
}

impl McapRecorder {
    /// Starts a recording of `task` at `segments` per actuator, to be
    /// renamed to `path` on [`finish`](Self::finish).
    pub fn create(path: &Path, task: &str, segments: usize) -> Result<Self, RecordError> {
        let temp_path = temp_path_for(path)?;
        let file = File::create(&temp_path).map_err(|source| RecordError::Io {
            action: "create",
            path: temp_path.clone(),
            source,
        })?;
        let mcap_err = |source| RecordError::Mcap {
            path: path.to_path_buf(),
            source,
        };
        let opened = (|| {
            let mut w = mcap::WriteOptions::new()
                .library(concat!("complexity-curriculum ", env!("CARGO_PKG_VERSION")))
                // The machine is shared; one compression thread is plenty.
                .compression_threads(0)
                .create(BufWriter::new(file))
                .map_err(mcap_err)?;
            let schema = w
                .add_schema(
                    SCENE_UPDATE_SCHEMA_NAME,
                    SCHEMA_ENCODING,
                    SCENE_UPDATE_SCHEMA.as_bytes(),
                )
                .map_err(mcap_err)?;
            let scene_channel = w
                .add_channel(schema, SCENE_TOPIC, MESSAGE_ENCODING, &BTreeMap::new())
                .map_err(mcap_err)?;
            let metadata = BTreeMap::from([
                ("task".to_string(), task.to_string()),
                ("segments".to_string(), segments.to_string()),
                ("episode_gap_s".to_string(), EPISODE_GAP_S.to_string()),
                ("format_version".to_string(), FORMAT_VERSION.to_string()),
            ]);
            w.write_metadata(&Metadata {
                name: METADATA_NAME.to_string(),
                metadata,
            })
            .map_err(mcap_err)?;
            Ok((w, scene_channel))
        })();
        let (writer, scene_channel) = match opened {
            Ok(v) => v,
            Err(e) => {
                let _ = std::fs::remove_file(&temp_path);
                return Err(e);
            }
        };
        Ok(McapRecorder {
            writer: Some(writer),
            final_path: path.to_path_buf(),
            temp_path,
            task: task.to_string(),
            segments,
            scene_channel,
            state_channel: None,
            episode_origin_ns: 0,
            episode_open: false,
            last_episode: None,
            first_ns: None,
            last_ns: 0,
            sequence: 0,
            messages: 0,
            episodes: 0,
        })
    }

    /// Appends one step: a `/scene` and a `/state` message at the file time
    /// of `frame.time_s` in the current episode.
    ///
    /// A change of `state.episode` starts a new episode as if
    /// [`end_episode`](Self::end_episode) had been called. Time must not
    /// run backwards within an episode; the task, segment count and
    /// observation layout must stay those of the file.
    pub fn write_step(
        &mut self,
        frame: &SceneFrame,
        state: &StateRecord,
    ) -> Result<(), RecordError> {
        check_frame(frame)?;
        check_state(state)?;
        if state.task != self.task || state.segments != self.segments {
            return Err(RecordError::InvalidStep(format!(
                "step of {} N={} in a recording of {} N={}",
                state.task, state.segments, self.task, self.segments
            )));
        }
        if self.episode_open && self.last_episode != Some(state.episode) {
            self.end_episode();
        }
        let ns = self
            .episode_origin_ns
            .checked_add(secs_to_ns(frame.time_s))
            .filter(|&ns| ns >= self.last_ns || self.first_ns.is_none())
            .ok_or_else(|| {
                RecordError::InvalidStep(format!(
                    "time {} s of episode {} runs backwards",
                    frame.time_s, state.episode
                ))
            })?;
        let stamp = Timestamp::from_ns(ns)
            .ok_or_else(|| RecordError::InvalidStep(format!("time {ns} ns is out of range")))?;
        let state_channel = self.state_channel_for(state)?;

        let scene = serde_json::to_vec(&scene_update(frame, stamp))
            .map_err(|e| RecordError::InvalidStep(format!("scene to JSON: {e}")))?;
        let numbers = serde_json::to_vec(&StateMessage::new(state, frame.time_s, stamp))
            .map_err(|e| RecordError::InvalidStep(format!("state to JSON: {e}")))?;
        let sequence = self.sequence;
        let scene_channel = self.scene_channel;
        let path = self.final_path.clone();
        let w = self.mcap()?;
        for (channel_id, data) in [(scene_channel, &scene), (state_channel, &numbers)] {
            let header = MessageHeader {
                channel_id,
                sequence,
                log_time: ns,
                publish_time: ns,
            };
            w.write_to_known_channel(&header, data)
                .map_err(|source| RecordError::Mcap {
                    path: path.clone(),
                    source,
                })?;
        }
        self.sequence = self
            .sequence
            .checked_add(1)
            .ok_or_else(|| RecordError::InvalidStep("more than 2^32 steps".into()))?;
        self.messages += 2;
        if !self.episode_open {
            self.episodes += 1;
            self.episode_open = true;
        }
        self.last_episode = Some(state.episode);
        self.first_ns.get_or_insert(ns);
        self.last_ns = ns;
        Ok(())
    }

    /// Closes the current episode: the next step's time 0 lies
    /// [`EPISODE_GAP_S`] after this episode's last step. Does nothing if
    /// the episode has no steps.
    pub fn end_episode(&mut self) {
        if self.episode_open {
            self.episode_origin_ns = self.last_ns.saturating_add(secs_to_ns(EPISODE_GAP_S));
            self.episode_open = false;
        }
    }

    /// Writes the summary and footer, syncs, and renames the file to its
    /// final path.
    pub fn finish(mut self) -> Result<RecordSummary, RecordError> {
        let mcap_err = |source| RecordError::Mcap {
            path: self.final_path.clone(),
            source,
        };
        let mut w = self
            .writer
            .take()
            .ok_or_else(|| RecordError::InvalidStep("the recording was already finished".into()))?;
        w.finish().map_err(mcap_err)?;
        let io_err = |action, source| RecordError::Io {
            action,
            path: self.temp_path.clone(),
            source,
        };
        let file = w
            .into_inner()
            .into_inner()
            .map_err(|e| io_err("write", e.into_error()))?;
        file.sync_all().map_err(|e| io_err("sync", e))?;
        let bytes = file.metadata().map_err(|e| io_err("stat", e))?.len();
        drop(file);
        std::fs::rename(&self.temp_path, &self.final_path).map_err(|e| io_err("rename", e))?;
        let duration_ns = self.last_ns - self.first_ns.unwrap_or(self.last_ns);
        Ok(RecordSummary {
            messages: self.messages,
            duration_s: duration_ns as f64 * 1e-9,
            bytes,
            episodes: self.episodes,
        })
    }

    fn mcap(&mut self) -> Result<&mut Mcap, RecordError> {
        self.writer
            .as_mut()
            .ok_or_else(|| RecordError::InvalidStep("the recording was already finished".into()))
    }

    /// The `/state` channel, created with the layout of the first step;
    /// later steps must keep that layout.
    fn state_channel_for(&mut self, state: &StateRecord) -> Result<u16, RecordError> {
        let names: Vec<String> = state.observation.iter().map(|(n, _)| n.clone()).collect();
        let hand = state.hand.is_some();
        if let Some((id, (layout, layout_hand))) = &self.state_channel {
            if *layout != names || *layout_hand != hand {
                return Err(RecordError::InvalidStep(format!(
                    "observation fields {names:?} (hand: {hand}) differ from the file's {layout:?} (hand: {layout_hand})"
                )));
            }
            return Ok(*id);
        }
        let path = self.final_path.clone();
        let mcap_err = |source| RecordError::Mcap {
            path: path.clone(),
            source,
        };
        let w = self.mcap()?;
        let schema = state_schema(&names, hand);
        let schema_id = w
            .add_schema(STATE_SCHEMA_NAME, SCHEMA_ENCODING, schema.as_bytes())
            .map_err(&mcap_err)?;
        let id = w
            .add_channel(schema_id, STATE_TOPIC, MESSAGE_ENCODING, &BTreeMap::new())
            .map_err(&mcap_err)?;
        self.state_channel = Some((id, (names, hand)));
        Ok(id)
    }
}

impl Drop for McapRecorder {
    /// An unfinished recording is abandoned: its temporary file is removed.
    fn drop(&mut self) {
        if let Some(w) = self.writer.take() {
            // `into_inner` skips the summary the mcap writer's own drop writes.
            drop(w.into_inner());
            let _ = std::fs::remove_file(&self.temp_path);
        }
    }
}

/// Hidden sibling of `path` (same folder, so the rename is atomic).
fn temp_path_for(path: &Path) -> Result<PathBuf, RecordError> {
    let name = path.file_name().ok_or_else(|| RecordError::Io {
        action: "create",
        path: path.to_path_buf(),
        source: std::io::Error::new(std::io::ErrorKind::InvalidInput, "not a file path"),
    })?;
    let dir = path
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    Ok(dir.join(format!(
        ".{}.tmp-{}",
        name.to_string_lossy(),
        std::process::id()
    )))
}

/// Seconds to nanoseconds (callers checked `s` is finite and >= 0).
pub(crate) fn secs_to_ns(s: f64) -> u64 {
    (s * 1e9).round() as u64
}
