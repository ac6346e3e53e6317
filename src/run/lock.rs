//! The lock that keeps two processes from training into one run folder at
//! once (`train --resume DIR` while another `train` writes DIR): without it
//! both train and one's checkpoints silently replace the other's.
//!
//! `DIR/lock` is created atomically (`create_new`) and holds its owner's
//! process id, host and SLURM job. A lock whose process has ended on this
//! host is taken over; one from another host cannot be checked and is
//! refused with how to remove it.

use serde::{Deserialize, Serialize};
use std::io::Write;
use std::path::{Path, PathBuf};
use thiserror::Error;

/// The lock file's name inside a run folder.
pub const LOCK_FILE: &str = "lock";

/// Who holds a run folder: enough to find the process (or SLURM job).
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LockOwner {
    /// Process id on `host`.
    pub pid: u32,
    /// Host name of the machine the process runs on.
    pub host: String,
    /// `SLURM_JOB_ID`, when run under SLURM.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub slurm_job_id: Option<String>,
    /// `SLURM_ARRAY_JOB_ID`, when run as a SLURM array task.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub slurm_array_job_id: Option<String>,
    /// `SLURM_ARRAY_TASK_ID`, when run as a SLURM array task.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub slurm_array_task_id: Option<String>,
}

impl LockOwner {
    /// This process.
    pub fn current() -> LockOwner {
        let env = |k: &str| std::env::var(k).ok().filter(|v| !v.is_empty());
        LockOwner {
            pid: std::process::id(),
            host: host_name(),
            slurm_job_id: env("SLURM_JOB_ID"),
            slurm_array_job_id: env("SLURM_ARRAY_JOB_ID"),
            slurm_array_task_id: env("SLURM_ARRAY_TASK_ID"),
        }
    }

    /// The lock file's text (YAML).
    pub fn to_yaml(&self) -> String {
        serde_yaml::to_string(self).unwrap_or_else(|_| format!("pid: {}\n", self.pid))
    }
}

impl std::fmt::Display for LockOwner {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "process {} on host {}", self.pid, self.host)?;
        if let Some(job) = &self.slurm_job_id {
            write!(f, " (SLURM job {job}")?;
            if let (Some(a), Some(t)) = (&self.slurm_array_job_id, &self.slurm_array_task_id) {
                write!(f, ", array {a}_{t}")?;
            }
            write!(f, ")")?;
        }
        Ok(())
    }
}

/// Why a run folder could not be locked.
#[derive(Debug, Error)]
pub enum LockError {
    /// A live process holds the folder.
    #[error(
        "run folder {} is in use by {owner} (lock file {}); wait for it to end or stop it",
        root(path).display(), path.display()
    )]
    Held {
        /// The lock file.
        path: PathBuf,
        /// Who holds it (boxed: keeps `Result`s small).
        owner: Box<LockOwner>,
    },
    /// The holder runs on another host, where this process cannot look.
    #[error(
        "run folder {} is locked by {owner}, which cannot be checked from host {here}; \
         if that process has ended, remove {}",
        root(path).display(), path.display()
    )]
    OtherHost {
        /// The lock file.
        path: PathBuf,
        /// Who holds it (boxed: keeps `Result`s small).
        owner: Box<LockOwner>,
        /// This host.
        here: String,
    },
    /// The lock file is not one this program wrote.
    #[error(
        "lock file {} is unreadable ({reason}); if no process is training in {}, remove it",
        path.display(), root(path).display()
    )]
    Unreadable {
        /// The lock file.
        path: PathBuf,
        /// What is wrong with it.
        reason: String,
    },
    /// Creating, reading or removing the lock file failed.
    #[error("cannot {action} lock file {}: {source}", path.display())]
    Io {
        /// What was being done.
        action: &'static str,
        /// The lock file.
        path: PathBuf,
        /// The OS error.
        source: std::io::Error,
    },
}

fn root(lock_path: &Path) -> &Path {
    lock_path.parent().unwrap_or(Path::new("."))
}

/// Holds `DIR/lock` while alive; removes it on drop.
#[derive(Debug)]
pub struct RunLock {
    path: PathBuf,
    owner: LockOwner,
    taken_over: Option<LockOwner>,
}

/// Attempts before giving up when other processes keep racing for the lock.
const ATTEMPTS: usize = 4;

impl RunLock {
    /// Locks the run folder `root` for this process. Refuses when a live
    /// process (this one included) holds it; takes over a lock whose
    /// process has ended on this host (see [`RunLock::taken_over`]).
    pub fn acquire(root: &Path) -> Result<RunLock, LockError> {
        let path = root.join(LOCK_FILE);
        let owner = LockOwner::current();
        let mut taken_over = None;
        for _ in 0..ATTEMPTS {
            if create(&path, &owner)? {
                return Ok(RunLock {
                    path,
                    owner,
                    taken_over,
                });
            }
            let Some(held) = read_owner(&path)? else {
                continue; // released meanwhile: try again
            };
            match liveness(&held, &owner.host) {
                Liveness::Alive => {
                    return Err(LockError::Held {
                        path,
                        owner: Box::new(held),
                    })
                }
                Liveness::Unknown => {
                    return Err(LockError::OtherHost {
                        path,
                        owner: Box::new(held),
                        here: owner.host,
                    })
                }
                Liveness::Gone => {
                    if take_over(&path, &held)? {
                        taken_over = Some(held);
                    }
                }
            }
        }
        match read_owner(&path)? {
            Some(held) => Err(LockError::Held {
                path,
                owner: Box::new(held),
            }),
            None => Err(LockError::Io {
                action: "create",
                path,
                source: std::io::Error::other("other processes keep taking it"),
            }),
        }
    }

    /// The lock file.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// The owner written into the lock (this process).
    pub fn owner(&self) -> &LockOwner {
        &self.owner
    }

    /// The owner of a stale lock this one replaced, if any.
    pub fn taken_over(&self) -> Option<&LockOwner> {
        self.taken_over.as_ref()
    }
}

impl Drop for RunLock {
    fn drop(&mut self) {
        // Only remove the file while it is still ours.
        if let Ok(Some(held)) = read_owner(&self.path) {
            if held == self.owner {
                let _ = std::fs::remove_file(&self.path);
            }
        }
    }
}

/// Creates the lock with `owner` in it; `false` when it exists.
fn create(path: &Path, owner: &LockOwner) -> Result<bool, LockError> {
    let io = |action, source| LockError::Io {
        action,
        path: path.to_path_buf(),
        source,
    };
    let mut file = match std::fs::OpenOptions::new()
        .write(true)
        .create_new(true)
        .open(path)
    {
        Ok(f) => f,
        Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => return Ok(false),
        Err(e) => return Err(io("create", e)),
    };
    if let Err(e) = file
        .write_all(owner.to_yaml().as_bytes())
        .and_then(|()| file.sync_all())
    {
        let _ = std::fs::remove_file(path);
        return Err(io("write", e));
    }
    Ok(true)
}

/// The owner named in the lock file; `None` when there is no file.
fn read_owner(path: &Path) -> Result<Option<LockOwner>, LockError> {
    // A lock being created is empty for an instant: look twice.
    let mut reason = String::new();
    for attempt in 0..2 {
        if attempt > 0 {
            std::thread::sleep(std::time::Duration::from_millis(200));
        }
        let text = match std::fs::read_to_string(path) {
            Ok(t) => t,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
            Err(e) => {
                return Err(LockError::Io {
                    action: "read",
                    path: path.to_path_buf(),
                    source: e,
                })
            }
        };
        match serde_yaml::from_str::<LockOwner>(&text) {
            Ok(owner) => return Ok(Some(owner)),
            Err(e) => reason = e.to_string(),
        }
    }
    Err(LockError::Unreadable {
        path: path.to_path_buf(),
        reason,
    })
}

/// Removes the stale lock of `stale`, unless another process replaced it
/// meanwhile. Moves it aside first (atomic), then checks what was moved.
fn take_over(path: &Path, stale: &LockOwner) -> Result<bool, LockError> {
    let aside = path.with_file_name(format!(".{LOCK_FILE}.stale-{}", std::process::id()));
    match std::fs::rename(path, &aside) {
        Ok(()) => {}
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(false),
        Err(source) => {
            return Err(LockError::Io {
                action: "move aside",
                path: path.to_path_buf(),
                source,
            })
        }
    }
    let moved = read_owner(&aside).ok().flatten();
    if moved.as_ref() != Some(stale) {
        // A live process's fresh lock: put it back (fails if yet another
        // process has locked meanwhile; then that lock stands).
        let _ = std::fs::hard_link(&aside, path);
        let _ = std::fs::remove_file(&aside);
        return Ok(false);
    }
    let _ = std::fs::remove_file(&aside);
    Ok(true)
}

enum Liveness {
    Alive,
    Gone,
    Unknown,
}

fn liveness(owner: &LockOwner, here: &str) -> Liveness {
    let proc = Path::new("/proc");
    if owner.host != here || !proc.join("self").exists() {
        return Liveness::Unknown;
    }
    if proc.join(owner.pid.to_string()).exists() {
        Liveness::Alive
    } else {
        Liveness::Gone
    }
}

/// This machine's host name (Linux), as SLURM and `hostname` print it.
fn host_name() -> String {
    ["/proc/sys/kernel/hostname", "/etc/hostname"]
        .iter()
        .find_map(|p| {
            std::fs::read_to_string(p)
                .ok()
                .map(|s| s.trim().to_string())
                .filter(|s| !s.is_empty())
        })
        .or_else(|| std::env::var("HOSTNAME").ok().filter(|s| !s.is_empty()))
        .unwrap_or_else(|| "unknown-host".into())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn write_lock(dir: &Path, owner: &LockOwner) {
        std::fs::write(dir.join(LOCK_FILE), owner.to_yaml()).unwrap();
    }

    #[test]
    fn a_second_lock_on_a_held_folder_is_refused_naming_the_owner() {
        let dir = tempfile::tempdir().unwrap();
        let lock = RunLock::acquire(dir.path()).unwrap();
        let text = std::fs::read_to_string(lock.path()).unwrap();
        assert!(
            text.contains(&format!("pid: {}", std::process::id())),
            "{text}"
        );
        let err = RunLock::acquire(dir.path()).unwrap_err();
        let msg = err.to_string();
        assert!(matches!(err, LockError::Held { .. }), "{msg}");
        assert!(msg.contains(&std::process::id().to_string()), "{msg}");
        drop(lock);
        assert!(!dir.path().join(LOCK_FILE).exists(), "released on drop");
        RunLock::acquire(dir.path()).unwrap();
    }

    #[test]
    fn a_lock_of_a_live_child_process_is_refused() {
        let dir = tempfile::tempdir().unwrap();
        let mut child = std::process::Command::new("sleep")
            .arg("30")
            .spawn()
            .unwrap();
        let owner = LockOwner {
            pid: child.id(),
            ..LockOwner::current()
        };
        write_lock(dir.path(), &owner);
        let err = RunLock::acquire(dir.path()).unwrap_err();
        child.kill().unwrap();
        child.wait().unwrap();
        assert!(matches!(err, LockError::Held { .. }), "{err}");
        assert!(err.to_string().contains(&child.id().to_string()));
        // The child has ended: its lock is now stale and taken over.
        let lock = RunLock::acquire(dir.path()).unwrap();
        assert_eq!(lock.taken_over(), Some(&owner));
    }

    #[test]
    fn a_stale_lock_is_taken_over_and_another_hosts_is_refused() {
        let dir = tempfile::tempdir().unwrap();
        // Larger than any pid_max: no such process.
        let gone = LockOwner {
            pid: u32::MAX - 1,
            slurm_job_id: Some("77".into()),
            ..LockOwner::current()
        };
        write_lock(dir.path(), &gone);
        let lock = RunLock::acquire(dir.path()).unwrap();
        assert_eq!(lock.taken_over(), Some(&gone));
        assert_eq!(lock.owner(), &LockOwner::current());
        drop(lock);

        let elsewhere = LockOwner {
            host: "some-other-node".into(),
            ..gone
        };
        write_lock(dir.path(), &elsewhere);
        let err = RunLock::acquire(dir.path()).unwrap_err();
        let msg = err.to_string();
        assert!(matches!(err, LockError::OtherHost { .. }), "{msg}");
        assert!(
            msg.contains("some-other-node") && msg.contains("SLURM job 77"),
            "{msg}"
        );
        assert!(msg.contains("remove"), "{msg}");
        assert!(dir.path().join(LOCK_FILE).exists(), "a refused lock stays");
    }

    #[test]
    fn a_lock_file_of_unknown_content_is_refused_not_deleted() {
        let dir = tempfile::tempdir().unwrap();
        std::fs::write(dir.path().join(LOCK_FILE), "not a lock\n").unwrap();
        let err = RunLock::acquire(dir.path()).unwrap_err();
        assert!(matches!(err, LockError::Unreadable { .. }), "{err}");
        assert!(dir.path().join(LOCK_FILE).exists());
    }
}
