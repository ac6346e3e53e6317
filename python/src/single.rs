//! `EnvCore`: one Rust [`Env`] for Gymnasium's `Env` (no automatic reset:
//! the episode's last state stays until `reset`, as Gymnasium wants).

use crate::args;
use crate::errors::{busy, py_err};
use crate::frames::{capture, frame_shape, LiveView, Recorder, StepNumbers};
use complexity_curriculum::config::Config;
use complexity_curriculum::env::{Env, EnvModel, StepInfo};
use complexity_curriculum::task::TaskKind;
use numpy::{PyArray1, PyArray3, PyArrayMethods, PyReadonlyArray1};
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::path::PathBuf;
use std::sync::{Arc, Mutex};

/// Gymnasium's step result: (obs, reward, terminated, truncated, info).
type StepResult<'py> = (
    Bound<'py, PyArray1<f32>>,
    f64,
    bool,
    bool,
    Bound<'py, PyDict>,
);

/// Everything behind the lock.
struct Single {
    config: Config,
    model: Arc<EnvModel>,
    env: Env,
    obs: Vec<f32>,
    /// Seed of the last seeded reset.
    seed: u64,
    /// Scene switches since that reset.
    generation: u64,
    /// Set until the first reset and after a scene switch.
    needs_reset: bool,
    /// Episodes started since the env was made.
    episodes: usize,
    view: Option<LiveView>,
    recorder: Option<Recorder>,
}

/// One environment of a task at N segments per actuator.
#[pyclass(module = "complexity_curriculum._core")]
pub struct EnvCore {
    inner: Mutex<Single>,
}

impl Single {
    fn reset(&mut self, seed: Option<u64>) -> PyResult<()> {
        if let Some(seed) = seed {
            self.seed = seed;
            self.generation = 0;
        }
        if seed.is_some() || self.needs_reset {
            let seed = args::derived_seed(self.seed, self.generation);
            self.env = Env::new(self.model.clone(), seed, 0).map_err(py_err)?;
        }
        self.env.reset(&mut self.obs).map_err(py_err)?;
        self.needs_reset = false;
        self.episodes += 1;
        if let Some(r) = &mut self.recorder {
            r.end_episode();
        }
        if self.view.is_some() {
            let zeros = vec![0.0f32; self.model.act_dim()];
            let numbers = StepNumbers {
                episode: self.episodes - 1,
                step: 0,
                obs: &self.obs,
                action: &zeros,
                reward: 0.0,
                success: self.env.evaluation().success,
            };
            let (frame, state) = capture(&mut self.env, &numbers).map_err(py_err)?;
            if let Some(view) = &mut self.view {
                view.start(self.episodes - 1, frame, state);
            }
        }
        Ok(())
    }

    fn step(&mut self, action: &[f32]) -> PyResult<StepInfo> {
        if self.needs_reset {
            return Err(PyRuntimeError::new_err(
                "call reset() before step() (after creating the env or set_segments)",
            ));
        }
        let info = self.env.step_held(action, &mut self.obs);
        if info.diverged {
            // The diverged state says nothing: hand on a finite one, as the
            // Rust env does, and let the truncation end the episode.
            self.env.reset(&mut self.obs).map_err(py_err)?;
            return Ok(info);
        }
        if self.view.is_some() || self.recorder.is_some() {
            let steps = self.env.step_in_episode();
            let numbers = StepNumbers {
                episode: self.recorder.as_ref().map_or(0, |r| r.episode),
                step: steps - 1,
                obs: &self.obs,
                action,
                reward: info.reward,
                success: info.success,
            };
            let (frame, mut state) = capture(&mut self.env, &numbers).map_err(py_err)?;
            if let Some(r) = &mut self.recorder {
                r.write(&frame, &state)?;
            }
            if let Some(view) = &mut self.view {
                state.episode = self.episodes.saturating_sub(1);
                state.step = steps;
                view.push(frame, state);
            }
        }
        Ok(info)
    }

    /// `info` of Gymnasium: success (also as SB3's `is_success`), the
    /// task's distance, for pushing the tip-block distance, divergence.
    fn info<'py>(
        &self,
        py: Python<'py>,
        success: bool,
        distance_cm: f64,
        diverged: bool,
    ) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        d.set_item("success", success)?;
        d.set_item("is_success", success)?;
        d.set_item("distance_cm", distance_cm)?;
        if let Some(r) = self.model.task.layout().range("tip_to_block_m") {
            let v = &self.obs[r];
            let m = f64::from(v[0]).hypot(f64::from(v[1]));
            d.set_item("tip_to_block_cm", 100.0 * m)?;
        }
        d.set_item("diverged", diverged)?;
        Ok(d)
    }
}

#[pymethods]
impl EnvCore {
    /// `task` (planar_reach, block_push, planar_reach_obstacle,
    /// in_hand_manipulation) at
    /// `segments` per actuator under the task's defaults, with
    /// `config_yaml` (a YAML or JSON mapping) or the file `config_path`
    /// merged over them; `render` keeps the episode's frames for
    /// `render()`.
    #[new]
    #[pyo3(signature = (task, segments, config_yaml=None, config_path=None, render=false))]
    fn new(
        task: &str,
        segments: i64,
        config_yaml: Option<&str>,
        config_path: Option<PathBuf>,
        render: bool,
    ) -> PyResult<Self> {
        let task = args::task(task)?;
        let segments = args::segments(segments)?;
        let config = args::config(task, config_yaml, config_path.as_deref())?;
        let model = EnvModel::build(&config, segments).map_err(py_err)?;
        let env = Env::new(model.clone(), 0, 0).map_err(py_err)?;
        Ok(EnvCore {
            inner: Mutex::new(Single {
                obs: vec![0.0; model.obs_dim()],
                view: render.then(|| LiveView::new(&model)),
                config,
                model,
                env,
                seed: 0,
                generation: 0,
                needs_reset: true,
                episodes: 0,
                recorder: None,
            }),
        })
    }

    /// Starts an episode (a new seed restarts the env's random stream);
    /// returns the first observation and its info.
    #[pyo3(signature = (seed=None))]
    fn reset<'py>(
        &self,
        py: Python<'py>,
        seed: Option<u64>,
    ) -> PyResult<(Bound<'py, PyArray1<f32>>, Bound<'py, PyDict>)> {
        let mut s = self.inner.try_lock().map_err(|_| busy())?;
        s.reset(seed)?;
        let eval = s.env.evaluation();
        let info = s.info(py, eval.success, eval.distance_cm, false)?;
        Ok((PyArray1::from_slice(py, &s.obs), info))
    }

    /// Holds `action` (float32, one entry per actuator in [-1, 1], clipped)
    /// for one action step: (obs, reward, terminated, truncated, info).
    fn step<'py>(
        &self,
        py: Python<'py>,
        action: PyReadonlyArray1<'py, f32>,
    ) -> PyResult<StepResult<'py>> {
        let mut s = self.inner.try_lock().map_err(|_| busy())?;
        let adim = s.model.act_dim();
        let action = action.as_slice().map_err(|e| {
            PyValueError::new_err(format!("action must be a contiguous array: {e}"))
        })?;
        if action.len() != adim {
            return Err(PyValueError::new_err(format!(
                "action has {} entries, expected {adim} (one per actuator)",
                action.len()
            )));
        }
        args::finite_actions(action, adim, false)?;
        let info = s.step(action)?;
        let d = s.info(py, info.success, info.distance_cm, info.diverged)?;
        Ok((
            PyArray1::from_slice(py, &s.obs),
            info.reward,
            info.terminated,
            info.truncated,
            d,
        ))
    }

    /// Regenerates the scene at `segments` per actuator under the same
    /// config (a curriculum from Python); the next call must be `reset`.
    fn set_segments(&self, segments: i64) -> PyResult<()> {
        let mut s = self.inner.try_lock().map_err(|_| busy())?;
        let segments = args::segments(segments)?;
        if s.recorder.is_some() {
            return Err(PyRuntimeError::new_err(
                "stop_recording() before set_segments(): a recording holds one N",
            ));
        }
        let model = EnvModel::build(&s.config, segments).map_err(py_err)?;
        s.env = Env::new(model.clone(), 0, 0).map_err(py_err)?;
        if s.view.is_some() {
            s.view = Some(LiveView::new(&model));
        }
        s.model = model;
        s.generation += 1;
        s.needs_reset = true;
        Ok(())
    }

    /// The scene's MJCF text (what MuJoCo compiled).
    fn mjcf(&self) -> PyResult<String> {
        let s = self.inner.try_lock().map_err(|_| busy())?;
        Ok(s.model.xml.clone())
    }

    /// The latest frame as a (height, width, 3) uint8 array (None before
    /// the first reset); needs `render=True` at creation.
    fn render<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyArray3<u8>>>> {
        let s = self.inner.try_lock().map_err(|_| busy())?;
        let view = s.view.as_ref().ok_or_else(|| {
            PyRuntimeError::new_err("render needs the env made with render_mode=\"rgb_array\"")
        })?;
        match view.render().map_err(py_err)? {
            None => Ok(None),
            Some(rgb) => Ok(Some(PyArray1::from_vec(py, rgb).reshape(frame_shape())?)),
        }
    }

    /// Shape of `render()`'s frames: (height, width, 3).
    #[staticmethod]
    fn frame_shape() -> [usize; 3] {
        frame_shape()
    }

    /// Records every step from now on into the MCAP file `path` (written
    /// under a temporary name, renamed by `stop_recording`).
    fn start_recording(&self, path: PathBuf) -> PyResult<()> {
        let mut s = self.inner.try_lock().map_err(|_| busy())?;
        if s.recorder.is_some() {
            return Err(PyRuntimeError::new_err("already recording"));
        }
        let r = Recorder::create(&path, &s.model)?;
        s.recorder = Some(r);
        Ok(())
    }

    /// Finishes the recording: {"path", "episodes", "messages", "bytes",
    /// "duration_s"}, or None when none was started.
    fn stop_recording<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyDict>>> {
        let mut s = self.inner.try_lock().map_err(|_| busy())?;
        let Some(r) = s.recorder.take() else {
            return Ok(None);
        };
        let (path, summary) = r.finish()?;
        let d = PyDict::new(py);
        d.set_item("path", path)?;
        d.set_item("episodes", summary.episodes)?;
        d.set_item("messages", summary.messages)?;
        d.set_item("bytes", summary.bytes)?;
        d.set_item("duration_s", summary.duration_s)?;
        Ok(Some(d))
    }

    /// Segments per actuator of the current scene.
    #[getter]
    fn segments(&self) -> PyResult<usize> {
        Ok(self.inner.try_lock().map_err(|_| busy())?.model.segments)
    }

    /// The task's name.
    #[getter]
    fn task(&self) -> PyResult<&'static str> {
        let s = self.inner.try_lock().map_err(|_| busy())?;
        Ok(TaskKind::name(s.model.task_kind()))
    }

    /// Observation length.
    #[getter]
    fn obs_dim(&self) -> PyResult<usize> {
        Ok(self.inner.try_lock().map_err(|_| busy())?.model.obs_dim())
    }

    /// Action length (one per actuator).
    #[getter]
    fn act_dim(&self) -> PyResult<usize> {
        Ok(self.inner.try_lock().map_err(|_| busy())?.model.act_dim())
    }

    /// Action steps per episode (the time limit).
    #[getter]
    fn episode_steps(&self) -> PyResult<usize> {
        Ok(self
            .inner
            .try_lock()
            .map_err(|_| busy())?
            .config
            .env
            .episode_steps)
    }

    /// Action steps taken in the current episode.
    #[getter]
    fn step_in_episode(&self) -> PyResult<usize> {
        Ok(self
            .inner
            .try_lock()
            .map_err(|_| busy())?
            .env
            .step_in_episode())
    }

    /// The resolved configuration as YAML (every field).
    #[getter]
    fn config_yaml(&self) -> PyResult<String> {
        Ok(self.inner.try_lock().map_err(|_| busy())?.config.to_yaml())
    }

    /// Diverged episodes since the last seeded reset or scene switch.
    #[getter]
    fn divergences(&self) -> PyResult<u64> {
        Ok(self.inner.try_lock().map_err(|_| busy())?.env.divergences())
    }
}
