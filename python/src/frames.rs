//! What the single env draws and records: the scene and numbers of a step
//! (as the CLI's `export` writes them), a live view for `rgb_array`, an
//! MCAP recorder, and reading recordings back with the crate's reader.

use crate::errors::py_err;
use complexity_curriculum::env::{Env, EnvModel};
use complexity_curriculum::record::{
    read_recording as read_mcap, render_frame_rgb, EpisodeRecording, McapRecorder, RecordSummary,
    Recording, SceneFrame, StateRecord, FRAME_SIZE_PX,
};
use complexity_curriculum::record::{scene_frame, state_record};
use numpy::{PyArray1, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use std::path::{Path, PathBuf};

/// The numbers of a step as `export` records them.
pub struct StepNumbers<'a> {
    /// Episode index (the caller's count).
    pub episode: usize,
    /// Step index within the episode.
    pub step: usize,
    /// The observation after the step.
    pub obs: &'a [f32],
    /// The action held (clipped to [-1, 1]); zeros for a reset.
    pub action: &'a [f32],
    /// Reward of the step.
    pub reward: f64,
    /// Success rule now.
    pub success: bool,
}

/// The scene and numbers of `env` now. Runs `mj_forward` (through
/// `scene_frame`), which does not change the trajectory.
pub fn capture(
    env: &mut Env,
    n: &StepNumbers<'_>,
) -> complexity_curriculum::Result<(SceneFrame, StateRecord)> {
    let frame = scene_frame(env)?;
    let state = state_record(env, n.episode, n.step, n.obs, n.action, n.reward, n.success);
    Ok((frame, state))
}

/// The current episode's frames, drawn on demand (Gymnasium's
/// `rgb_array`). The window also fits the square of side twice the arm's
/// length around its base, so the scale stays put while the episode grows.
pub struct LiveView {
    rec: Recording,
    also_fit: Vec<SceneFrame>,
}

impl LiveView {
    /// An empty view of `model`'s scene.
    pub fn new(model: &EnvModel) -> LiveView {
        let frame = model.task_kind().frame();
        let l = model.config.arm.length_m;
        let corners: Vec<[f64; 3]> = [[-l, -l], [l, -l], [l, l], [-l, l]]
            .into_iter()
            .map(|p| frame.to_world(p))
            .collect();
        let extent = SceneFrame {
            time_s: 0.0,
            arm_points_m: corners.clone(),
            arm_radius_m: model.config.arm.radius_m,
            tip_m: corners[0],
            target_m: corners[2],
            block: None,
            obstacle: None,
            floor: model.model.body("block").is_ok(),
            hand: None,
        };
        LiveView {
            rec: Recording {
                path: PathBuf::from("<live>"),
                task: model.task_kind().name().into(),
                segments: model.segments,
                episodes: Vec::new(),
            },
            also_fit: vec![extent],
        }
    }

    /// Starts episode `episode` with its first frame.
    pub fn start(&mut self, episode: usize, frame: SceneFrame, state: StateRecord) {
        self.rec.episodes.clear();
        self.rec.episodes.push(EpisodeRecording {
            episode,
            start_s: 0.0,
            frames: vec![frame],
            states: vec![state],
        });
    }

    /// Appends a step's frame.
    pub fn push(&mut self, frame: SceneFrame, state: StateRecord) {
        if let Some(ep) = self.rec.episodes.last_mut() {
            ep.frames.push(frame);
            ep.states.push(state);
        }
    }

    /// The latest frame as (height, width, 3) RGB bytes, or None before the
    /// first reset.
    pub fn render(&self) -> complexity_curriculum::Result<Option<Vec<u8>>> {
        let Some(ep) = self.rec.episodes.last() else {
            return Ok(None);
        };
        let last = ep.frames.len().saturating_sub(1);
        Ok(Some(render_frame_rgb(&self.rec, 0, last, &self.also_fit)?))
    }
}

/// Frame height and width, pixels.
pub fn frame_shape() -> [usize; 3] {
    [FRAME_SIZE_PX.1 as usize, FRAME_SIZE_PX.0 as usize, 3]
}

/// An MCAP recording of the episodes a Python policy plays, in the format
/// of the CLI's `export` (so `render --in` and the reader take it).
pub struct Recorder {
    mcap: McapRecorder,
    /// Index of the episode being recorded.
    pub episode: usize,
    /// Whether the current episode has steps yet.
    open: bool,
    path: PathBuf,
}

impl Recorder {
    /// Starts a recording of `model`'s task and N into `path`.
    pub fn create(path: &Path, model: &EnvModel) -> PyResult<Recorder> {
        let mcap =
            McapRecorder::create(path, model.task_kind().name(), model.segments).map_err(py_err)?;
        Ok(Recorder {
            mcap,
            episode: 0,
            open: false,
            path: path.to_path_buf(),
        })
    }

    /// Writes one step.
    pub fn write(&mut self, frame: &SceneFrame, state: &StateRecord) -> PyResult<()> {
        self.mcap.write_step(frame, state).map_err(py_err)?;
        self.open = true;
        Ok(())
    }

    /// Closes the current episode (a reset); the next one gets the next
    /// index if this one had steps.
    pub fn end_episode(&mut self) {
        if self.open {
            self.mcap.end_episode();
            self.episode += 1;
            self.open = false;
        }
    }

    /// Finishes the file (footer, rename into place).
    pub fn finish(self) -> PyResult<(PathBuf, RecordSummary)> {
        let path = self.path.clone();
        Ok((path, self.mcap.finish().map_err(py_err)?))
    }
}

/// Reads a recording with the crate's reader (the one `render --in`
/// uses): `{"task", "segments", "fields", "episodes": [{"episode",
/// "observations" (T, dim), "actions" (T, act), "applied_actions" (T, act:
/// the commands held, with the task's action noise; (T, 0) from files made
/// before they were recorded), "rewards", "success", "steps", "time_s"}]}`.
#[pyfunction]
pub fn read_recording<'py>(py: Python<'py>, path: PathBuf) -> PyResult<Bound<'py, PyDict>> {
    let rec = read_mcap(&path).map_err(py_err)?;
    let out = PyDict::new(py);
    out.set_item("task", &rec.task)?;
    out.set_item("segments", rec.segments)?;
    let fields: Vec<String> = rec
        .episodes
        .first()
        .and_then(|e| e.states.first())
        .map(|s| s.observation.iter().map(|(n, _)| n.clone()).collect())
        .unwrap_or_default();
    out.set_item("fields", fields)?;
    let episodes = PyList::empty(py);
    for ep in &rec.episodes {
        let d = PyDict::new(py);
        d.set_item("episode", ep.episode)?;
        let t = ep.states.len();
        let obs: Vec<f64> = ep
            .states
            .iter()
            .flat_map(|s| s.observation.iter().flat_map(|(_, v)| v.iter().copied()))
            .collect();
        let dim = obs.len().checked_div(t).unwrap_or(0);
        let rows = |get: fn(&StateRecord) -> &[f64]| -> Vec<f64> {
            ep.states
                .iter()
                .flat_map(|s| get(s).iter().copied())
                .collect()
        };
        let act = rows(|s| &s.action);
        let adim = act.len().checked_div(t).unwrap_or(0);
        let applied = rows(|s| &s.applied_action);
        let applied_dim = applied.len().checked_div(t).unwrap_or(0);
        d.set_item(
            "observations",
            PyArray1::from_vec(py, obs).reshape([t, dim])?,
        )?;
        d.set_item("actions", PyArray1::from_vec(py, act).reshape([t, adim])?)?;
        d.set_item(
            "applied_actions",
            PyArray1::from_vec(py, applied).reshape([t, applied_dim])?,
        )?;
        let rewards: Vec<f64> = ep.states.iter().map(|s| s.reward).collect();
        d.set_item("rewards", PyArray1::from_vec(py, rewards))?;
        let success: Vec<bool> = ep.states.iter().map(|s| s.success).collect();
        d.set_item("success", PyArray1::from_vec(py, success))?;
        let steps: Vec<usize> = ep.states.iter().map(|s| s.step).collect();
        d.set_item("steps", PyArray1::from_vec(py, steps))?;
        let time_s: Vec<f64> = ep.frames.iter().map(|f| f.time_s).collect();
        d.set_item("time_s", PyArray1::from_vec(py, time_s))?;
        episodes.append(d)?;
    }
    out.set_item("episodes", episodes)?;
    Ok(out)
}
