//! Exact-resume checkpoints as ONE `.safetensors` file: weights (PyTorch
//! names and layouts), normalizer statistics, Adam moments, and the run's
//! bookkeeping plus RNG position in the header's `__metadata__`.
//!
//! Tensors (little-endian, standard dtypes, readable by Python
//! `safetensors`): `actor.{0,2,..}.{weight,bias}` and `critic.*` (F32,
//! weights `[out, in]` as `nn.Linear`), `log_std` (F32 `[1, act_dim]`),
//! `adam.m.<param>`, `adam.v.<param>` (F32), `adam.step` (I64 `[1]`),
//! `obs_rms.{mean,var}` (F64 `[obs_dim]`), `obs_rms.count` (F64 `[1]`),
//! `ret_rms.{mean,var,count}` (F64 `[1]`), `ret_rms.returns` (F64
//! `[num_envs]`, the per-env discounted returns; absent before the first
//! reward).

use super::config::PpoConfig;
use super::error::PpoError;
use super::learner::Learner;
use super::random::{rng_from_meta, rng_to_meta};
use safetensors::tensor::TensorView;
use safetensors::{Dtype, SafeTensors};
use std::collections::{BTreeMap, HashMap};
use std::path::{Path, PathBuf};

/// Value of the `format` metadata key; bump when the layout changes.
const FORMAT: &str = "complexity-curriculum/ppo-checkpoint-v1";

/// The caller's bookkeeping saved with the learner.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct CheckpointMeta {
    /// Environment steps taken so far (all envs).
    pub step: u64,
    /// Updates done so far.
    pub update: u64,
    /// Curriculum stage index.
    pub stage: usize,
    /// Segments per actuator of the stage's arm model.
    pub segments: usize,
    /// Free-form strings (stored under `extra.<key>`).
    pub extra: BTreeMap<String, String>,
}

/// What a checkpoint says about itself, readable without building a learner
/// (e.g. to pick the environment before `Learner::load`).
#[derive(Debug, Clone, PartialEq)]
pub struct CheckpointInfo {
    /// The caller's bookkeeping.
    pub meta: CheckpointMeta,
    /// Observation width of the networks.
    pub obs_dim: usize,
    /// Action width of the networks.
    pub act_dim: usize,
    /// Actor hidden widths.
    pub actor_hidden: Vec<usize>,
    /// Critic hidden widths.
    pub critic_hidden: Vec<usize>,
    /// The PPO config the learner was saved with (YAML).
    pub ppo_config_yaml: String,
}

/// One tensor to write: name, dtype, shape, little-endian bytes.
type Entry = (String, Dtype, Vec<usize>, Vec<u8>);

fn f32_entry(name: String, shape: &[usize], xs: &[f32]) -> Entry {
    let bytes = xs.iter().flat_map(|x| x.to_le_bytes()).collect();
    (name, Dtype::F32, shape.to_vec(), bytes)
}

fn f64_entry(name: &str, xs: &[f64]) -> Entry {
    let bytes = xs.iter().flat_map(|x| x.to_le_bytes()).collect();
    (name.into(), Dtype::F64, vec![xs.len()], bytes)
}

fn widths(ws: &[usize]) -> String {
    ws.iter()
        .map(|w| w.to_string())
        .collect::<Vec<_>>()
        .join(",")
}

impl Learner {
    /// The checkpoint as bytes (see the module docs for the layout).
    pub fn to_safetensors(&self, meta: &CheckpointMeta) -> Result<Vec<u8>, PpoError> {
        let mut entries: Vec<Entry> = Vec::new();
        let layout = self.policy.layout();
        let adam = self.engine.adam();
        for (i, p) in self.policy.params().iter().enumerate() {
            entries.push(f32_entry(p.name.to_string(), p.shape, p.values));
            let (m, v) = (layout.block(&adam.m, i), layout.block(&adam.v, i));
            entries.push(f32_entry(format!("adam.m.{}", p.name), p.shape, m));
            entries.push(f32_entry(format!("adam.v.{}", p.name), p.shape, v));
        }
        let step = (self.adam().step as i64).to_le_bytes().to_vec();
        entries.push(("adam.step".into(), Dtype::I64, vec![1], step));
        entries.push(f64_entry("obs_rms.mean", &self.obs_rms.mean));
        entries.push(f64_entry("obs_rms.var", &self.obs_rms.var));
        entries.push(f64_entry("obs_rms.count", &[self.obs_rms.count]));
        let rs = &self.reward_scaler;
        entries.push(f64_entry("ret_rms.mean", &rs.return_rms.mean));
        entries.push(f64_entry("ret_rms.var", &rs.return_rms.var));
        entries.push(f64_entry("ret_rms.count", &[rs.return_rms.count]));
        if !rs.returns.is_empty() {
            entries.push(f64_entry("ret_rms.returns", &rs.returns));
        }

        let mut m: BTreeMap<String, String> = BTreeMap::new();
        m.insert("format".into(), FORMAT.into());
        m.insert("step".into(), meta.step.to_string());
        m.insert("update".into(), meta.update.to_string());
        m.insert("stage".into(), meta.stage.to_string());
        m.insert("segments".into(), meta.segments.to_string());
        m.insert("obs_dim".into(), self.obs_dim().to_string());
        m.insert("act_dim".into(), self.act_dim().to_string());
        m.insert("actor_hidden".into(), widths(&self.config.actor_hidden));
        m.insert("critic_hidden".into(), widths(&self.config.critic_hidden));
        m.insert("seed".into(), self.seed.to_string());
        let yaml = serde_yaml::to_string(&self.config).map_err(|e| PpoError::Checkpoint {
            path: PathBuf::new(),
            message: format!("cannot serialize the config: {e}"),
        })?;
        m.insert("ppo_config".into(), yaml);
        rng_to_meta(&self.rng, &mut m);
        for (k, v) in &meta.extra {
            m.insert(format!("extra.{k}"), v.clone());
        }

        let views = entries
            .iter()
            .map(|(name, dtype, shape, bytes)| {
                TensorView::new(*dtype, shape.clone(), bytes).map(|v| (name.as_str(), v))
            })
            .collect::<Result<Vec<_>, _>>()
            .map_err(|e| PpoError::Checkpoint {
                path: PathBuf::new(),
                message: format!("cannot lay out tensors: {e}"),
            })?;
        let header: HashMap<String, String> = m.into_iter().collect();
        safetensors::serialize(views, Some(header)).map_err(|e| PpoError::Checkpoint {
            path: PathBuf::new(),
            message: format!("cannot serialize: {e}"),
        })
    }

    /// Writes the checkpoint to `path` atomically (temp file in the same
    /// folder, fsync, rename, fsync of the folder): a crash at any moment
    /// leaves either the old file or the complete new one.
    pub fn save(&self, path: &Path, meta: &CheckpointMeta) -> Result<(), PpoError> {
        let bytes = self.to_safetensors(meta).map_err(|e| with_path(e, path))?;
        write_atomic(path, &bytes)
    }

    /// Restores a learner saved by `save`, ready to continue exactly where
    /// it stopped (same weights, statistics, optimizer state and random
    /// stream). Fails clearly when the file's `obs_dim`/`act_dim` differ
    /// from the given ones or its hidden widths from `config`'s; the other
    /// hyper-parameters are taken from `config`.
    pub fn load(
        path: &Path,
        config: &PpoConfig,
        obs_dim: usize,
        act_dim: usize,
    ) -> Result<(Learner, CheckpointMeta), PpoError> {
        let bytes = read(path)?;
        decode(&bytes, path, config, obs_dim, act_dim)
    }
}

/// Reads a checkpoint's metadata (dims, widths, bookkeeping, config).
pub fn read_info(path: &Path) -> Result<CheckpointInfo, PpoError> {
    let bytes = read(path)?;
    let meta = header(&bytes, path)?;
    info_from(&meta, path)
}

fn read(path: &Path) -> Result<Vec<u8>, PpoError> {
    std::fs::read(path).map_err(|source| PpoError::Io {
        action: "read checkpoint",
        path: path.into(),
        source,
    })
}

/// Fills in the path of errors raised before it was known.
fn with_path(e: PpoError, path: &Path) -> PpoError {
    match e {
        PpoError::Checkpoint { message, .. } => PpoError::Checkpoint {
            path: path.into(),
            message,
        },
        other => other,
    }
}

fn bad(path: &Path, message: impl Into<String>) -> PpoError {
    PpoError::Checkpoint {
        path: path.into(),
        message: message.into(),
    }
}

/// The `__metadata__` map, checked for the format tag.
fn header(bytes: &[u8], path: &Path) -> Result<BTreeMap<String, String>, PpoError> {
    let (_, metadata) = SafeTensors::read_metadata(bytes)
        .map_err(|e| bad(path, format!("not a safetensors file: {e}")))?;
    let meta: BTreeMap<String, String> = metadata
        .metadata()
        .clone()
        .unwrap_or_default()
        .into_iter()
        .collect();
    match meta.get("format") {
        Some(f) if f == FORMAT => Ok(meta),
        Some(f) => Err(bad(path, format!("format {f:?}, expected {FORMAT:?}"))),
        None => Err(bad(path, "no format tag; not a learner checkpoint")),
    }
}

fn parse<T: std::str::FromStr>(
    meta: &BTreeMap<String, String>,
    key: &str,
    path: &Path,
) -> Result<T, PpoError> {
    let text = meta
        .get(key)
        .ok_or_else(|| bad(path, format!("metadata lacks {key}")))?;
    text.parse()
        .map_err(|_| bad(path, format!("metadata {key} = {text:?} is not a number")))
}

fn parse_widths(
    meta: &BTreeMap<String, String>,
    key: &str,
    path: &Path,
) -> Result<Vec<usize>, PpoError> {
    let text = meta
        .get(key)
        .ok_or_else(|| bad(path, format!("metadata lacks {key}")))?;
    text.split(',')
        .map(|w| w.trim().parse::<usize>())
        .collect::<Result<_, _>>()
        .map_err(|_| {
            bad(
                path,
                format!("metadata {key} = {text:?} is not a width list"),
            )
        })
}

fn info_from(meta: &BTreeMap<String, String>, path: &Path) -> Result<CheckpointInfo, PpoError> {
    let extra = meta
        .iter()
        .filter_map(|(k, v)| k.strip_prefix("extra.").map(|k| (k.to_string(), v.clone())))
        .collect();
    Ok(CheckpointInfo {
        meta: CheckpointMeta {
            step: parse(meta, "step", path)?,
            update: parse(meta, "update", path)?,
            stage: parse(meta, "stage", path)?,
            segments: parse(meta, "segments", path)?,
            extra,
        },
        obs_dim: parse(meta, "obs_dim", path)?,
        act_dim: parse(meta, "act_dim", path)?,
        actor_hidden: parse_widths(meta, "actor_hidden", path)?,
        critic_hidden: parse_widths(meta, "critic_hidden", path)?,
        ppo_config_yaml: meta.get("ppo_config").cloned().unwrap_or_default(),
    })
}

/// A tensor's data, checked for dtype and shape.
fn tensor_bytes<'a>(
    st: &SafeTensors<'a>,
    name: &str,
    dtype: Dtype,
    shape: &[usize],
    path: &Path,
) -> Result<&'a [u8], PpoError> {
    let view = st
        .tensor(name)
        .map_err(|_| bad(path, format!("missing tensor {name}")))?;
    if view.dtype() != dtype || view.shape() != shape {
        return Err(bad(
            path,
            format!(
                "tensor {name} is {:?} {:?}, expected {dtype:?} {shape:?}",
                view.dtype(),
                view.shape()
            ),
        ));
    }
    Ok(view.data())
}

fn read_f32(
    st: &SafeTensors,
    name: &str,
    shape: &[usize],
    path: &Path,
) -> Result<Vec<f32>, PpoError> {
    let b = tensor_bytes(st, name, Dtype::F32, shape, path)?;
    Ok(b.chunks_exact(4)
        .map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]]))
        .collect())
}

fn read_f64(st: &SafeTensors, name: &str, len: usize, path: &Path) -> Result<Vec<f64>, PpoError> {
    let b = tensor_bytes(st, name, Dtype::F64, &[len], path)?;
    Ok(b.chunks_exact(8)
        .map(|c| {
            let mut a = [0u8; 8];
            a.copy_from_slice(c);
            f64::from_le_bytes(a)
        })
        .collect())
}

fn decode(
    bytes: &[u8],
    path: &Path,
    config: &PpoConfig,
    obs_dim: usize,
    act_dim: usize,
) -> Result<(Learner, CheckpointMeta), PpoError> {
    let meta = header(bytes, path)?;
    let info = info_from(&meta, path)?;
    let mismatch = |what, file: String, expected: String| PpoError::CheckpointMismatch {
        path: path.into(),
        what,
        file,
        expected,
    };
    if info.obs_dim != obs_dim {
        return Err(mismatch(
            "obs_dim",
            info.obs_dim.to_string(),
            obs_dim.to_string(),
        ));
    }
    if info.act_dim != act_dim {
        return Err(mismatch(
            "act_dim",
            info.act_dim.to_string(),
            act_dim.to_string(),
        ));
    }
    if info.actor_hidden != config.actor_hidden {
        return Err(mismatch(
            "ppo.actor_hidden",
            format!("{:?}", info.actor_hidden),
            format!("{:?}", config.actor_hidden),
        ));
    }
    if info.critic_hidden != config.critic_hidden {
        return Err(mismatch(
            "ppo.critic_hidden",
            format!("{:?}", info.critic_hidden),
            format!("{:?}", config.critic_hidden),
        ));
    }
    let seed: u64 = parse(&meta, "seed", path)?;
    let st = SafeTensors::deserialize(bytes).map_err(|e| bad(path, e.to_string()))?;
    let mut learner = Learner::new(obs_dim, act_dim, config, seed)?;

    let layout = learner.policy.layout().clone();
    for (i, (name, _, dims)) in layout.named.iter().enumerate() {
        let w = read_f32(&st, name, dims, path)?;
        learner.policy.param_mut(i).copy_from_slice(&w);
        let state = learner.engine.adam_mut();
        let m = read_f32(&st, &format!("adam.m.{name}"), dims, path)?;
        layout.block_mut(&mut state.m, i).copy_from_slice(&m);
        let v = read_f32(&st, &format!("adam.v.{name}"), dims, path)?;
        layout.block_mut(&mut state.v, i).copy_from_slice(&v);
    }
    let step = tensor_bytes(&st, "adam.step", Dtype::I64, &[1], path)?;
    let mut a = [0u8; 8];
    a.copy_from_slice(step);
    learner.engine.adam_mut().step =
        u64::try_from(i64::from_le_bytes(a)).map_err(|_| bad(path, "adam.step is negative"))?;

    learner.obs_rms.mean = read_f64(&st, "obs_rms.mean", obs_dim, path)?;
    learner.obs_rms.var = read_f64(&st, "obs_rms.var", obs_dim, path)?;
    learner.obs_rms.count = read_f64(&st, "obs_rms.count", 1, path)?[0];
    let rs = &mut learner.reward_scaler;
    rs.return_rms.mean = read_f64(&st, "ret_rms.mean", 1, path)?;
    rs.return_rms.var = read_f64(&st, "ret_rms.var", 1, path)?;
    rs.return_rms.count = read_f64(&st, "ret_rms.count", 1, path)?[0];
    rs.returns = match st.tensor("ret_rms.returns") {
        Ok(view) => {
            let n = view.shape().first().copied().unwrap_or(0);
            read_f64(&st, "ret_rms.returns", n, path)?
        }
        Err(_) => Vec::new(),
    };
    learner.rng = rng_from_meta(&meta).map_err(|m| bad(path, m))?;
    Ok((learner, info.meta))
}

/// Writes `bytes` atomically (see [`crate::fsutil::write_atomic_io`]),
/// creating the folder first.
fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), PpoError> {
    let io = |action: &'static str, p: &Path| {
        let p = p.to_path_buf();
        move |source| PpoError::Io {
            action,
            path: p,
            source,
        }
    };
    let dir = path
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    std::fs::create_dir_all(dir).map_err(io("create folder", dir))?;
    crate::fsutil::write_atomic_io(path, bytes).map_err(|(action, e)| io(action, path)(e))
}
