//! One run (or sweep) per result folder: a lock file that names its owner, taken before the
//! first file is written and released when the owner ends. A lock whose process is gone (a
//! run killed with SIGKILL, a machine that rebooted) is stale and taken over, and so are the
//! temporary files that process left.

use std::fs::OpenOptions;
use std::io::{self, Write};
use std::path::{Path, PathBuf};

/// The lock's file name in the folder.
pub const LOCK_FILE: &str = ".tram.lock";

/// A held lock on a folder; released (the file removed) when dropped.
#[derive(Debug)]
pub struct FolderLock {
    path: PathBuf,
}

impl FolderLock {
    /// Locks `dir` (created if missing) for this process, doing `what` (for the message a
    /// second run gets). Refused while another live process holds it.
    pub fn take(dir: &Path, what: &str) -> Result<FolderLock, String> {
        let cannot = |e: io::Error| format!("cannot lock {}: {e}", dir.display());
        std::fs::create_dir_all(dir).map_err(cannot)?;
        let path = dir.join(LOCK_FILE);
        for _ in 0..2 {
            match OpenOptions::new().write(true).create_new(true).open(&path) {
                Ok(mut file) => {
                    writeln!(file, "{} {what}", std::process::id()).map_err(cannot)?;
                    remove_stale_temporaries(dir);
                    return Ok(FolderLock { path });
                }
                Err(e) if e.kind() == io::ErrorKind::AlreadyExists => {
                    let owner = std::fs::read_to_string(&path).unwrap_or_default();
                    match owner_pid(&owner) {
                        Some(pid) if is_alive(pid) => {
                            return Err(format!(
                                "{} is in use by another tram process (pid {pid}: {}); wait for it to end, or choose another --out",
                                dir.display(),
                                owner.split_once(' ').map_or("", |(_, w)| w.trim())
                            ));
                        }
                        // Stale: its owner is gone. Remove it and try once more (another
                        // process may take it first; then that one holds it).
                        _ => std::fs::remove_file(&path)
                            .or_else(ignore_missing)
                            .map_err(cannot)?,
                    }
                }
                Err(e) => return Err(cannot(e)),
            }
        }
        Err(format!(
            "{} is being locked by another tram process at the same moment; choose another --out",
            dir.display()
        ))
    }
}

impl Drop for FolderLock {
    fn drop(&mut self) {
        let _ = std::fs::remove_file(&self.path);
    }
}

fn ignore_missing(e: io::Error) -> io::Result<()> {
    if e.kind() == io::ErrorKind::NotFound {
        Ok(())
    } else {
        Err(e)
    }
}

fn owner_pid(text: &str) -> Option<u32> {
    text.split_whitespace().next()?.parse().ok()
}

/// Whether process `pid` exists. Linux's /proc tells; elsewhere a lock is taken as live
/// (never taken over from a process that might still write).
fn is_alive(pid: u32) -> bool {
    let proc = Path::new("/proc");
    !proc.exists() || proc.join(pid.to_string()).exists()
}

/// The temporary name a file is written under before its rename: hidden, with the writer's
/// process id, so that two processes never share one and a dead one's are recognised.
pub fn temporary_path(path: &Path) -> PathBuf {
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    path.with_file_name(format!(".{name}.{}.tmp", std::process::id()))
}

/// Removes the temporaries of dead processes under `dir` (one level of subfolders: a run's
/// bogie folders), so that an interrupted or killed run does not keep the disk full.
fn remove_stale_temporaries(dir: &Path) {
    let folders = std::iter::once(dir.to_path_buf()).chain(
        std::fs::read_dir(dir)
            .into_iter()
            .flatten()
            .flatten()
            .map(|e| e.path())
            .filter(|p| p.is_dir()),
    );
    for folder in folders {
        for entry in std::fs::read_dir(&folder).into_iter().flatten().flatten() {
            let name = entry.file_name().to_string_lossy().into_owned();
            if temporary_owner(&name).is_some_and(|pid| !is_alive(pid)) {
                let _ = std::fs::remove_file(entry.path());
            }
        }
    }
}

/// The process id in a temporary file's name (`.wheels.csv.1234.tmp`).
fn temporary_owner(name: &str) -> Option<u32> {
    let stem = name.strip_prefix('.')?.strip_suffix(".tmp")?;
    stem.rsplit_once('.')?.1.parse().ok()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn dir(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("tram-lock-{}-{name}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        d
    }

    /// A pid no process has: above Linux's largest (2^22).
    const DEAD: u32 = 4_194_305;

    #[test]
    fn a_second_lock_is_refused_while_the_first_is_held_and_taken_after() {
        let d = dir("held");
        let first = FolderLock::take(&d, "tram run --speed 5").unwrap();
        let e = FolderLock::take(&d, "tram run --speed 7").unwrap_err();
        assert!(
            e.contains(&format!(
                "is in use by another tram process (pid {}: tram run --speed 5)",
                std::process::id()
            )),
            "{e}"
        );
        drop(first);
        assert!(!d.join(LOCK_FILE).exists());
        FolderLock::take(&d, "tram run --speed 7").unwrap();
    }

    #[test]
    fn a_dead_owners_lock_and_temporaries_are_taken_over() {
        let d = dir("stale");
        std::fs::create_dir_all(d.join("bw")).unwrap();
        std::fs::write(d.join(LOCK_FILE), format!("{DEAD} tram run\n")).unwrap();
        let dead_tmp = d.join("bw").join(format!(".wheels.csv.{DEAD}.tmp"));
        let live_tmp = d
            .join("bw")
            .join(format!(".wheels.csv.{}.tmp", std::process::id()));
        let other = d.join("bw").join("wheels.csv");
        for p in [&dead_tmp, &live_tmp, &other] {
            std::fs::write(p, "x").unwrap();
        }
        let lock = FolderLock::take(&d, "tram run").unwrap();
        assert!(!dead_tmp.exists(), "a dead run's temporary is removed");
        assert!(live_tmp.exists() && other.exists(), "nothing else is");
        let owner = std::fs::read_to_string(d.join(LOCK_FILE)).unwrap();
        assert_eq!(owner_pid(&owner), Some(std::process::id()));
        drop(lock);
    }

    #[test]
    fn temporary_names_carry_the_process() {
        let p = temporary_path(Path::new("out/bw/wheels.csv"));
        let name = p.file_name().unwrap().to_str().unwrap();
        assert_eq!(name, format!(".wheels.csv.{}.tmp", std::process::id()));
        assert_eq!(temporary_owner(name), Some(std::process::id()));
        assert_eq!(temporary_owner("wheels.csv"), None);
        assert_eq!(temporary_owner(".notes.tmp"), None);
    }
}
