//! `render`: PNG frames and a filmstrip of one episode, from an MCAP
//! recording or from a run (one episode of its policy is recorded first).

use super::export::{export, Actor};
use crate::error::{Error, Result};
use crate::eval::load_policy;
use crate::fsutil;
use crate::record::{read_recording, render_recording, RenderOptions, RenderSummary};
use std::path::{Path, PathBuf};

/// Where the episode comes from.
#[derive(Debug, Clone)]
pub enum RenderSource {
    /// An MCAP recording (`--in`).
    Recording(PathBuf),
    /// A run folder whose newest policy is recorded first (`--run`).
    Run(PathBuf),
}

/// What `render` drew, and from which recording.
#[derive(Debug, Clone)]
pub struct RenderOutcome {
    /// Frames and filmstrip written.
    pub summary: RenderSummary,
    /// The recording drawn from.
    pub recording: PathBuf,
}

impl RenderOutcome {
    /// The line `render` prints.
    pub fn summary_line(&self) -> String {
        format!(
            "drew {} frames and {} from episode {} of {}",
            self.summary.frames.len(),
            self.summary.filmstrip.display(),
            self.summary.episode,
            self.recording.display()
        )
    }
}

/// Draws episode `episode` (every `every`-th step) into `out`.
pub fn run_render(
    source: &RenderSource,
    out: &Path,
    episode: usize,
    every: usize,
) -> Result<RenderOutcome> {
    let recording = match source {
        RenderSource::Recording(path) => path.clone(),
        RenderSource::Run(run) => {
            let mut policy = load_policy(run, None)?;
            let n = policy.meta.segments.max(1);
            fsutil::create_dir_all(out)?;
            let path = out.join("rollout.mcap");
            let mut actor = Actor::Policy(&mut policy.learner);
            export(&policy.config, &mut actor, n, episode + 1, 0, &path)?;
            path
        }
    };
    // Whatever is wrong with the file is the user's input, not our failure.
    let rec = read_recording(&recording).map_err(Error::input)?;
    let summary = render_recording(&rec, out, &RenderOptions { episode, every })?;
    Ok(RenderOutcome { summary, recording })
}
