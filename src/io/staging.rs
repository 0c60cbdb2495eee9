//! Staging names, the registry of what a run has staged (removed on SIGINT/SIGTERM), and the
//! removal of stale staging left by a killed process (SIGKILL, a node that went down).
//!
//! Every staged file or folder is named `.<target name>.wsmap-<host>-<pid>-<random>`, beside
//! its target. A later run into the same folder removes the staging of processes of *this*
//! host that no longer exist (the host name keeps nodes sharing a file system apart).

use super::stage_name::host;
pub use super::stage_name::{as_target, prefix};
use crate::error::Error;
use std::path::{Path, PathBuf};
use std::sync::Mutex;

static STAGED: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());

/// What the run's output holds, for the last line of an interrupted run. Held locked for the
/// whole of a commit, so a signal that arrives meanwhile waits for the commit to end and then
/// says what the target holds; the handler keeps it locked until it exits, so no commit starts
/// once it has begun to remove the staging.
static OUTPUT: Mutex<Output> = Mutex::new(Output::Staged);

/// See [`OUTPUT`].
#[derive(Clone, Debug, PartialEq)]
enum Output {
    /// Nothing is in place yet: an interruption removes the staging.
    Staged,
    /// The result is complete in its target (the folder or file named).
    Committed(PathBuf),
    /// Data went to standard output: an interruption leaves what was written there.
    Streamed,
}

/// Runs `commit` (the rename that puts `target` in place) so that a SIGINT/SIGTERM cannot
/// interleave with it; on success an interruption says the target holds the new result.
pub fn committing<T>(target: &Path, commit: impl FnOnce() -> crate::Result<T>) -> crate::Result<T> {
    let mut g = OUTPUT.lock().unwrap_or_else(|p| p.into_inner());
    let r = commit();
    if r.is_ok() {
        *g = Output::Committed(target.to_path_buf());
    }
    r
}

/// Marks that output has started to go to standard output (`-o -`).
pub fn streaming() {
    let mut g = OUTPUT.lock().unwrap_or_else(|p| p.into_inner());
    if *g == Output::Staged {
        *g = Output::Streamed;
    }
}

/// Tries to take an exclusive advisory lock on `f` (held until it is closed); an error when
/// another process holds it or locks are not supported.
pub fn try_lock(f: &std::fs::File) -> std::io::Result<()> {
    use std::os::fd::AsRawFd;
    // SAFETY: a valid open descriptor; flock only takes an advisory lock on it.
    let rc = unsafe { libc::flock(f.as_raw_fd(), libc::LOCK_EX | libc::LOCK_NB) };
    if rc == 0 {
        Ok(())
    } else {
        Err(std::io::Error::last_os_error())
    }
}

/// Takes an exclusive lock on the staging entry at `path` for as long as the returned file
/// is open: [`remove_stale`] leaves a locked entry alone even when its PID looks dead (a
/// process of another PID namespace on the same host name, a container). None where locks
/// are not supported (then only the PID check applies).
pub fn lock(path: &Path) -> Option<std::fs::File> {
    let f = std::fs::File::open(path).ok()?;
    try_lock(&f).ok().map(|_| f)
}

/// Whether some process holds the lock of the staging entry at `path` (the probe's own lock,
/// if taken, is released when its file closes).
fn locked(path: &Path) -> bool {
    std::fs::File::open(path)
        .is_ok_and(|f| try_lock(&f).is_err_and(|e| e.raw_os_error() == Some(libc::EWOULDBLOCK)))
}

/// Remembers `path` for removal on SIGINT/SIGTERM.
pub fn register(path: &Path) {
    if let Ok(mut v) = STAGED.lock() {
        v.push(path.to_path_buf());
    }
}

/// Forgets `path` (committed or removed).
pub fn unregister(path: &Path) {
    if let Ok(mut v) = STAGED.lock() {
        v.retain(|p| p != path);
    }
}

fn remove(path: &Path) {
    match std::fs::symlink_metadata(path) {
        Ok(m) if m.is_dir() => {
            let _ = std::fs::remove_dir_all(path);
        }
        Ok(_) => {
            let _ = std::fs::remove_file(path);
        }
        Err(_) => {}
    }
}

/// Installs the SIGINT/SIGTERM handler: removes everything staged, then exits with 130.
pub fn install_signal_cleanup() {
    let _ = ctrlc::set_handler(|| {
        // Wait for a commit in progress to end (it only renames); keep the lock to the end.
        let guard = (0..3000).find_map(|_| match OUTPUT.try_lock() {
            Ok(g) => Some(g),
            Err(std::sync::TryLockError::Poisoned(p)) => Some(p.into_inner()),
            Err(_) => {
                std::thread::sleep(std::time::Duration::from_millis(10));
                None
            }
        });
        match guard.as_deref() {
            Some(Output::Committed(t)) => {
                eprintln!(
                    "wsmap: interrupted after the output was complete: {} holds this run's \
                        whole result",
                    as_target(t).display()
                );
                std::process::exit(130);
            }
            Some(Output::Streamed) => {
                eprintln!("wsmap: interrupted; what was written to standard output is incomplete");
                std::process::exit(130);
            }
            _ => {}
        }
        // try_lock: the signal may arrive while the main thread holds the lock.
        for _ in 0..100 {
            if let Ok(v) = STAGED.try_lock() {
                // Other threads may still be writing into a staging folder: move it away
                // first (no new file can then appear under its name), then remove it, again
                // if a file landed in it meanwhile.
                for p in v.iter() {
                    // A mount-point swap's `-old` folder holds the user's previous entries:
                    // never removed here (the next run says where it is).
                    if p.to_string_lossy().ends_with("-old") {
                        continue;
                    }
                    let dead = PathBuf::from(format!("{}-dead", p.display()));
                    let target = if std::fs::rename(p, &dead).is_ok() {
                        dead
                    } else {
                        p.clone()
                    };
                    for _ in 0..5 {
                        remove(&target);
                        if std::fs::symlink_metadata(&target).is_err() {
                            break;
                        }
                    }
                }
                break;
            }
            std::thread::sleep(std::time::Duration::from_millis(10));
        }
        eprintln!("wsmap: interrupted; staged output removed, nothing was written");
        std::process::exit(130);
    });
}

fn alive(pid: i32) -> bool {
    // SAFETY: kill with signal 0 only checks whether the process exists.
    let rc = unsafe { libc::kill(pid, 0) };
    rc == 0 || std::io::Error::last_os_error().raw_os_error() == Some(libc::EPERM)
}

/// Removes, in `dir`, staging entries of this host's processes that have died.
pub fn remove_stale(dir: &Path) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    let tag = format!(".wsmap-{}-", host());
    for e in entries.flatten() {
        let name = e.file_name().to_string_lossy().into_owned();
        if !name.starts_with('.') {
            continue;
        }
        let Some(at) = name.rfind(&tag) else {
            continue;
        };
        let rest = &name[at + tag.len()..];
        let Some(pid) = rest.split('-').next().and_then(|p| p.parse::<i32>().ok()) else {
            continue;
        };
        if pid == std::process::id() as i32 || alive(pid) || locked(&e.path()) {
            continue;
        }
        // An interrupted mount-point swap left the user's entries here: kept, and said.
        let holds_entries = name.ends_with("-old")
            && std::fs::read_dir(e.path()).is_ok_and(|mut d| d.next().is_some());
        if holds_entries {
            eprintln!(
                "wsmap: warning: {} holds the entries of an interrupted --force onto a mount \
                    point; move them back by hand (they are not removed)",
                e.path().display()
            );
            continue;
        }
        remove(&e.path());
    }
}

/// A clearer error for an output location: read-only file systems and permissions named.
pub fn io_error(path: &Path, e: std::io::Error) -> Error {
    // tempfile wraps the OS error (adding its path), so match on the kind, not the errno.
    use std::io::ErrorKind::*;
    match e.kind() {
        ReadOnlyFilesystem => Error::input(format!(
            "{}: the file system is read-only; choose another -o",
            path.display()
        )),
        PermissionDenied => Error::input(format!(
            "{}: permission denied (not writable); choose another -o",
            path.display()
        )),
        _ if e.raw_os_error() == Some(libc::EROFS) => Error::input(format!(
            "{}: the file system is read-only; choose another -o",
            path.display()
        )),
        _ => Error::io(path, e),
    }
}

/// What is at `path` when it is not a regular file or a folder, in words.
pub fn special_kind(m: &std::fs::Metadata) -> Option<&'static str> {
    use std::os::unix::fs::FileTypeExt;
    let t = m.file_type();
    if t.is_fifo() {
        Some("a FIFO (named pipe)")
    } else if t.is_char_device() {
        Some("a character device")
    } else if t.is_block_device() {
        Some("a block device")
    } else if t.is_socket() {
        Some("a socket")
    } else {
        None
    }
}

#[cfg(test)]
mod tests {
    use super::super::stage_name::target_name;
    use super::*;
    use std::ffi::OsStr;

    #[test]
    fn staging_names_read_as_their_targets() {
        let p = Path::new("/tmp/./.out.v2.wsmap-node_1-4242-aB3xYz/sub/t_min.npy");
        assert_eq!(as_target(p), Path::new("/tmp/out.v2/sub/t_min.npy"));
        let s = format!("{}XYZ", prefix(OsStr::new("k1300_ls0.6")));
        assert_eq!(target_name(OsStr::new(&s)), Some("k1300_ls0.6"));
        for plain in [
            "outputs/.hidden/a",
            "x/.y.wsmap-host-notapid-r/z",
            "a/.wsmap-h-1-r",
        ] {
            assert_eq!(as_target(Path::new(plain)), Path::new(plain), "{plain}");
        }
    }
}
