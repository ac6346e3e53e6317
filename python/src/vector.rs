//! `VecCore`: the Rust [`VecEnv`] for Gymnasium's `VectorEnv`, stepped
//! with the GIL released, under either of Gymnasium's autoreset modes.
//!
//! The Rust envs reset themselves in the step that ends an episode
//! (Gymnasium's SAME_STEP: the row holds the new episode's first
//! observation, the last one is kept aside). NEXT_STEP, Gymnasium 1.x's
//! default, is built on that: the ending step returns the last
//! observation, and the env's next step ignores its action and returns
//! the first observation of the new episode (already there) with reward 0
//! and neither flag set.

use crate::args;
use crate::errors::{busy, py_err, to_py};
use complexity_curriculum::config::Config;
use complexity_curriculum::env::{ChunkWorker, EnvChunk, EnvModel, VecEnv};
use complexity_curriculum::Error;
use numpy::{PyArray1, PyArray2, PyArrayMethods, PyReadonlyArray2, PyUntypedArrayMethods};
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use std::path::PathBuf;
use std::sync::{Arc, Mutex};

/// One env's results of a step, beside its observation row.
#[derive(Debug, Clone, Copy, Default)]
struct EnvOut {
    reward: f64,
    terminated: bool,
    truncated: bool,
    success: bool,
    distance_cm: f64,
    diverged: bool,
    /// The episode ended this step (SAME_STEP: its last observation is in
    /// the final rows).
    ended: bool,
}

/// Steps one chunk of envs once, writing the results for Python.
struct StepChunk<'a> {
    actions: &'a [f32],
    act_dim: usize,
    same_step: bool,
    pending: &'a mut [bool],
    obs: &'a mut [f32],
    final_obs: &'a mut [f32],
    out: &'a mut [EnvOut],
}

impl ChunkWorker for StepChunk<'_> {
    fn run(&mut self, chunk: EnvChunk<'_>) -> complexity_curriculum::Result<()> {
        let n = chunk.envs.len();
        if self.out.len() != n {
            return Err(Error::Internal(format!(
                "a chunk of {n} envs for a worker of {}",
                self.out.len()
            )));
        }
        let dim = chunk.obs.len() / n.max(1);
        let adim = self.act_dim;
        for (k, env) in chunk.envs.iter_mut().enumerate() {
            let row = k * dim..(k + 1) * dim;
            if !self.same_step && self.pending[k] {
                // NEXT_STEP: the reset step of the episode that ended in
                // the last step. The env reset itself then, so its row
                // already holds the new episode's first observation.
                self.pending[k] = false;
                self.obs[row.clone()].copy_from_slice(&chunk.obs[row]);
                let eval = env.evaluation();
                self.out[k] = EnvOut {
                    success: eval.success,
                    distance_cm: eval.distance_cm,
                    ..EnvOut::default()
                };
                continue;
            }
            let info = env.step(
                &self.actions[k * adim..(k + 1) * adim],
                &mut chunk.obs[row.clone()],
                &mut chunk.final_obs[row.clone()],
            )?;
            let ended = info.done();
            if ended && !self.same_step {
                self.obs[row.clone()].copy_from_slice(&chunk.final_obs[row]);
                self.pending[k] = true;
            } else {
                self.obs[row.clone()].copy_from_slice(&chunk.obs[row.clone()]);
                if ended {
                    self.final_obs[row.clone()].copy_from_slice(&chunk.final_obs[row]);
                }
            }
            self.out[k] = EnvOut {
                reward: info.reward,
                terminated: info.terminated,
                truncated: info.truncated,
                success: info.success,
                distance_cm: info.distance_cm,
                diverged: info.diverged,
                ended,
            };
        }
        Ok(())
    }
}

/// Everything behind the lock.
struct Vector {
    config: Config,
    model: Arc<EnvModel>,
    vec: VecEnv,
    num_envs: usize,
    threads: usize,
    same_step: bool,
    seed: u64,
    generation: u64,
    needs_reset: bool,
    pending: Vec<bool>,
    actions: Vec<f32>,
    obs: Vec<f32>,
    final_obs: Vec<f32>,
    out: Vec<EnvOut>,
}

impl Vector {
    /// One step of every env (runs without the GIL).
    fn step_all(&mut self) -> complexity_curriculum::Result<()> {
        let per = self.num_envs.div_ceil(self.vec.threads());
        let dim = self.vec.obs_dim();
        let adim = self.vec.act_dim();
        let same_step = self.same_step;
        let mut workers: Vec<StepChunk<'_>> = self
            .actions
            .chunks(per * adim)
            .zip(self.pending.chunks_mut(per))
            .zip(self.obs.chunks_mut(per * dim))
            .zip(self.final_obs.chunks_mut(per * dim))
            .zip(self.out.chunks_mut(per))
            .map(|((((actions, pending), obs), final_obs), out)| StepChunk {
                actions,
                act_dim: adim,
                same_step,
                pending,
                obs,
                final_obs,
                out,
            })
            .collect();
        self.vec.run_chunks(&mut workers)
    }

    fn reset(&mut self, seed: Option<u64>) -> PyResult<()> {
        if let Some(seed) = seed {
            self.seed = seed;
            self.generation = 0;
        }
        if seed.is_some() || self.needs_reset {
            let seed = args::derived_seed(self.seed, self.generation);
            self.vec = VecEnv::new(self.model.clone(), self.num_envs, self.threads, seed)
                .map_err(py_err)?;
        }
        let first = self.vec.reset().map_err(py_err)?;
        self.obs.copy_from_slice(first);
        self.pending.iter_mut().for_each(|p| *p = false);
        for (o, env) in self.out.iter_mut().zip(self.vec.envs()) {
            let eval = env.evaluation();
            *o = EnvOut {
                success: eval.success,
                distance_cm: eval.distance_cm,
                ..EnvOut::default()
            };
        }
        self.needs_reset = false;
        Ok(())
    }
}

/// Per-env results handed to Python: rewards, terminated, truncated,
/// success, distance_cm, diverged, ended.
type Results<'py> = (
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray1<bool>>,
    Bound<'py, PyArray1<bool>>,
    Bound<'py, PyArray1<bool>>,
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray1<bool>>,
    Bound<'py, PyArray1<bool>>,
);

fn results<'py>(py: Python<'py>, out: &[EnvOut]) -> Results<'py> {
    let f = |g: fn(&EnvOut) -> f64| PyArray1::from_iter(py, out.iter().map(g));
    let b = |g: fn(&EnvOut) -> bool| PyArray1::from_iter(py, out.iter().map(g));
    (
        f(|o| o.reward),
        b(|o| o.terminated),
        b(|o| o.truncated),
        b(|o| o.success),
        f(|o| o.distance_cm),
        b(|o| o.diverged),
        b(|o| o.ended),
    )
}

/// `num_envs` environments of one task and N, stepped in Rust.
#[pyclass(module = "complexity_curriculum._core")]
pub struct VecCore {
    inner: Mutex<Vector>,
}

#[pymethods]
impl VecCore {
    /// `num_envs` envs of `task` at `segments` (config as for `EnvCore`),
    /// stepped on `threads` threads; `same_step` picks Gymnasium's
    /// SAME_STEP autoreset instead of NEXT_STEP.
    #[new]
    #[pyo3(signature = (task, segments, num_envs, threads=1, config_yaml=None, config_path=None, same_step=false))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        task: &str,
        segments: i64,
        num_envs: i64,
        threads: i64,
        config_yaml: Option<&str>,
        config_path: Option<PathBuf>,
        same_step: bool,
    ) -> PyResult<Self> {
        let task = args::task(task)?;
        let segments = args::segments(segments)?;
        let num_envs = usize::try_from(num_envs)
            .ok()
            .filter(|&n| n >= 1)
            .ok_or_else(|| {
                PyValueError::new_err(format!("num_envs = {num_envs} must be at least 1"))
            })?;
        let threads = usize::try_from(threads)
            .ok()
            .filter(|&n| n >= 1)
            .ok_or_else(|| {
                PyValueError::new_err(format!("threads = {threads} must be at least 1"))
            })?;
        let config = args::config(task, config_yaml, config_path.as_deref())?;
        let model = EnvModel::build(&config, segments).map_err(py_err)?;
        let vec = VecEnv::new(model.clone(), num_envs, threads, 0).map_err(py_err)?;
        let dim = vec.obs_dim();
        let adim = vec.act_dim();
        Ok(VecCore {
            inner: Mutex::new(Vector {
                threads: vec.threads(),
                config,
                model,
                vec,
                num_envs,
                same_step,
                seed: 0,
                generation: 0,
                needs_reset: true,
                pending: vec![false; num_envs],
                actions: vec![0.0; num_envs * adim],
                obs: vec![0.0; num_envs * dim],
                final_obs: vec![0.0; num_envs * dim],
                out: vec![EnvOut::default(); num_envs],
            }),
        })
    }

    /// Starts fresh episodes in every env (env i on stream i of `seed`):
    /// (obs, success, distance_cm).
    #[pyo3(signature = (seed=None))]
    #[allow(clippy::type_complexity)]
    fn reset<'py>(
        &self,
        py: Python<'py>,
        seed: Option<u64>,
    ) -> PyResult<(
        Bound<'py, PyArray2<f32>>,
        Bound<'py, PyArray1<bool>>,
        Bound<'py, PyArray1<f64>>,
    )> {
        let mut v = self.inner.try_lock().map_err(|_| busy())?;
        v.reset(seed)?;
        let (n, dim) = (v.num_envs, v.vec.obs_dim());
        let obs = PyArray1::from_slice(py, &v.obs).reshape([n, dim])?;
        let r = results(py, &v.out);
        Ok((obs, r.3, r.4))
    }

    /// Steps every env with its row of `actions` ((num_envs, act_dim)
    /// float32, C-contiguous): (obs, final_obs or None, rewards,
    /// terminated, truncated, success, distance_cm, diverged, ended).
    #[allow(clippy::type_complexity)]
    fn step<'py>(
        &self,
        py: Python<'py>,
        actions: PyReadonlyArray2<'py, f32>,
    ) -> PyResult<(
        Bound<'py, PyArray2<f32>>,
        Option<Bound<'py, PyArray2<f32>>>,
        Results<'py>,
    )> {
        let mut guard = self.inner.try_lock().map_err(|_| busy())?;
        let v = &mut *guard;
        if v.needs_reset {
            return Err(PyRuntimeError::new_err(
                "call reset() before step() (after creating the env or set_segments)",
            ));
        }
        let (n, dim, adim) = (v.num_envs, v.vec.obs_dim(), v.vec.act_dim());
        let shape = actions.shape();
        if shape != [n, adim] {
            return Err(PyValueError::new_err(format!(
                "actions have shape {shape:?}, expected ({n}, {adim})"
            )));
        }
        let a = actions.as_slice().map_err(|e| {
            PyValueError::new_err(format!("actions must be a C-contiguous array: {e}"))
        })?;
        args::finite_actions(a, adim, true)?;
        v.actions.copy_from_slice(a);
        py.detach(|| v.step_all()).map_err(to_py)?;
        let obs = PyArray1::from_slice(py, &v.obs).reshape([n, dim])?;
        let final_obs = if v.same_step {
            Some(PyArray1::from_slice(py, &v.final_obs).reshape([n, dim])?)
        } else {
            None
        };
        Ok((obs, final_obs, results(py, &v.out)))
    }

    /// Regenerates every env's scene at `segments` (same config); the next
    /// call must be `reset`.
    fn set_segments(&self, segments: i64) -> PyResult<()> {
        let mut v = self.inner.try_lock().map_err(|_| busy())?;
        let segments = args::segments(segments)?;
        let model = EnvModel::build(&v.config, segments).map_err(py_err)?;
        v.vec = VecEnv::new(model.clone(), v.num_envs, v.threads, 0).map_err(py_err)?;
        v.model = model;
        v.generation += 1;
        v.needs_reset = true;
        Ok(())
    }

    /// The scene's MJCF text.
    fn mjcf(&self) -> PyResult<String> {
        Ok(self.inner.try_lock().map_err(|_| busy())?.model.xml.clone())
    }

    /// Segments per actuator of the current scene.
    #[getter]
    fn segments(&self) -> PyResult<usize> {
        Ok(self.inner.try_lock().map_err(|_| busy())?.model.segments)
    }

    /// Observation length per env.
    #[getter]
    fn obs_dim(&self) -> PyResult<usize> {
        Ok(self.inner.try_lock().map_err(|_| busy())?.vec.obs_dim())
    }

    /// Action length per env.
    #[getter]
    fn act_dim(&self) -> PyResult<usize> {
        Ok(self.inner.try_lock().map_err(|_| busy())?.vec.act_dim())
    }

    /// Worker threads stepping the envs.
    #[getter]
    fn threads(&self) -> PyResult<usize> {
        Ok(self.inner.try_lock().map_err(|_| busy())?.threads)
    }

    /// Diverged episodes since the last seeded reset or scene switch.
    #[getter]
    fn divergences(&self) -> PyResult<u64> {
        Ok(self.inner.try_lock().map_err(|_| busy())?.vec.divergences())
    }
}
