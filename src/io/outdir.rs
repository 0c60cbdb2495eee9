//! Output folders written all at once. Files go to a uniquely named hidden staging folder
//! beside the target (same file system); on commit the complete staged folder takes the
//! target's place by rename — with `--force` over an existing result by an atomic exchange
//! (`renameat2(RENAME_EXCHANGE)`), so at every instant the target holds the complete old or
//! the complete new result, never a mix, and no stale file of the old run survives.
//!
//! A target that is itself a mount point (a tmpfs, a container volume) cannot be renamed; then
//! the staging folder lives inside it and the entries are swapped in one by one (each entry
//! atomically; the folder as a whole is not — the only case where it cannot be).
//!
//! A run that fails or is interrupted (SIGINT/SIGTERM) removes its staging folder; one killed
//! outright leaves it, and the next run into the same parent removes it ([`super::staging`]).

use super::staging;
use crate::error::{Error, Result};
use std::os::unix::fs::MetadataExt;
use std::path::{Path, PathBuf};

pub struct OutputDir {
    /// The folder the user named (for messages).
    target: PathBuf,
    /// The real folder (through a symlink).
    real: PathBuf,
    stage: PathBuf,
    /// The target is a mount point: the stage is inside it.
    inside: bool,
    /// `--force`: replace a result already there. Without it the commit never replaces
    /// anything, even what another run put there meanwhile.
    force: bool,
    /// The stage's lock, held for the run: marks the stage as live to other processes
    /// (other PID namespaces too) that clean up stale staging.
    _lock: Option<std::fs::File>,
    committed: bool,
}

/// The permission bits a plain `mkdir` would give (0777 less the umask).
fn dir_mode() -> u32 {
    let umask = std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|s| {
            s.lines()
                .find_map(|l| l.strip_prefix("Umask:"))
                .and_then(|v| u32::from_str_radix(v.trim(), 8).ok())
        })
        .unwrap_or(0o022);
    0o777 & !umask
}

fn is_mount_point(dir: &Path) -> bool {
    let parent = dir.join("..");
    match (std::fs::metadata(dir), std::fs::metadata(parent)) {
        (Ok(a), Ok(b)) => a.dev() != b.dev() || a.ino() == b.ino(),
        _ => false,
    }
}

impl OutputDir {
    /// Checks the target and creates the staging folder (so an unwritable or read-only
    /// location fails now, before any work).
    pub fn create(target: &Path, force: bool) -> Result<OutputDir> {
        let shown = target.to_path_buf();
        // `-o .`, `-o out/.`, `-o q/r/..` name no folder of their own to put the result in.
        // (As typed: `Path::components` would drop a trailing `.`, which rename(2) refuses.)
        use std::os::unix::ffi::OsStrExt;
        let last = target
            .as_os_str()
            .as_bytes()
            .split(|&b| b == b'/')
            .rfind(|seg| !seg.is_empty());
        if target.as_os_str() == "-" {
            return Err(Error::input(
                "-o -: this command writes a folder of files; only eval writes to standard \
                    output (-o -)",
            ));
        }
        if matches!(last, None | Some(b".") | Some(b"..")) {
            return Err(Error::input(format!(
                "-o {}: name the output folder itself (e.g. -o out), not `.`, `..` or a root",
                target.display()
            )));
        }
        let mut real = target.to_path_buf();
        if let Ok(m) = std::fs::symlink_metadata(target) {
            if m.file_type().is_symlink() {
                real = std::fs::canonicalize(target).map_err(|_| {
                    Error::input(format!(
                        "{}: a symlink to nothing; refusing to replace it",
                        target.display()
                    ))
                })?;
            }
            let m = std::fs::metadata(&real).map_err(|e| Error::io(target, e))?;
            if !m.is_dir() {
                return Err(Error::input(format!(
                    "{}: exists and is not a folder",
                    target.display()
                )));
            }
            let non_empty = std::fs::read_dir(&real)
                .map_err(|e| staging::io_error(target, e))?
                .flatten()
                .any(|e| !is_our_stale(&e.file_name().to_string_lossy()));
            if non_empty && !force {
                return Err(Error::input(format!(
                    "{}: output folder exists and is not empty (use --force to replace it, or \
                        -o another folder)",
                    target.display()
                )));
            }
        }
        let name = real
            .file_name()
            .map(|n| n.to_os_string())
            .unwrap_or_else(|| "out".into());
        let parent = real
            .parent()
            .filter(|p| !p.as_os_str().is_empty())
            .unwrap_or(Path::new("."))
            .to_path_buf();
        // A part of the path that is a file (`-o file/sub`): named, not "File exists".
        if let Some(f) = parent.ancestors().find(|a| a.is_file()) {
            return Err(Error::input(format!(
                "-o {}: {} is a file, not a folder",
                target.display(),
                f.display()
            )));
        }
        std::fs::create_dir_all(&parent).map_err(|e| staging::io_error(&parent, e))?;
        let inside = real.is_dir() && is_mount_point(&real);
        if inside && force {
            // Its entries are moved aside one by one on commit; a mount inside cannot be.
            if let Some(m) = nested_mount(&real) {
                return Err(Error::input(format!(
                    "{}: holds the mount point `{m}`, which --force cannot move aside (unmount \
                        it, or -o another folder); nothing was touched",
                    target.display()
                )));
            }
        }
        let home = if inside { real.clone() } else { parent };
        staging::remove_stale(&home);
        let stage = tempfile::Builder::new()
            .prefix(&staging::prefix(&name))
            .tempdir_in(&home)
            .map_err(|e| staging::io_error(target, e))?
            .keep();
        staging::register(&stage);
        let lock = staging::lock(&stage);
        Ok(OutputDir {
            target: shown,
            real,
            stage,
            inside,
            force,
            _lock: lock,
            committed: false,
        })
    }

    /// Where to write file `name` now (inside the staging folder).
    pub fn file(&self, name: &str) -> PathBuf {
        self.stage.join(name)
    }

    /// The final folder, as the user named it.
    pub fn target(&self) -> &Path {
        &self.target
    }

    /// Puts the staged folder in the target's place; returns the file names.
    pub fn commit(mut self) -> Result<Vec<String>> {
        use std::os::unix::fs::PermissionsExt;
        let mut names: Vec<String> = std::fs::read_dir(&self.stage)
            .map_err(|e| Error::io(&self.stage, e))?
            .flatten()
            .map(|e| e.file_name().to_string_lossy().into_owned())
            .collect();
        names.sort();
        if !self.inside {
            std::fs::set_permissions(&self.stage, std::fs::Permissions::from_mode(dir_mode()))
                .map_err(|e| Error::io(&self.stage, e))?;
            // Flush the staged files' data before they become visible under the target, several
            // at once (waits on the disk, not work: the file system writes them out together).
            // (Where no thread can be started, this one flushes that share.)
            const AT_ONCE: usize = 8;
            let flush = |first: usize| {
                for n in names.iter().skip(first).step_by(AT_ONCE) {
                    if let Ok(f) = std::fs::File::open(self.stage.join(n)) {
                        let _ = f.sync_all();
                    }
                }
            };
            std::thread::scope(|s| {
                for first in 0..AT_ONCE.min(names.len()) {
                    if std::thread::Builder::new()
                        .spawn_scoped(s, move || flush(first))
                        .is_err()
                    {
                        flush(first);
                    }
                }
            });
        }
        staging::committing(&self.target, || {
            if self.inside {
                self.swap_entries()
            } else {
                self.swap_folder()
            }
        })?;
        staging::unregister(&self.stage);
        self.committed = true;
        Ok(names)
    }

    /// The refusal when the target was filled during the run (without `--force`).
    fn filled_meanwhile(&self) -> Error {
        Error::input(format!(
            "{}: the output folder was filled by another run or user while this one ran; \
                nothing was written (use --force to replace it, or -o another folder)",
            self.target.display()
        ))
    }

    /// The staged folder takes the target's place; the old result (if any) is removed after.
    /// Without `--force` a plain rename, which replaces at most an empty folder: a result
    /// that another run committed meanwhile is never replaced.
    fn swap_folder(&self) -> Result<()> {
        if !self.force || !self.real.exists() {
            return std::fs::rename(&self.stage, &self.real).map_err(|e| match e.raw_os_error() {
                Some(libc::ENOTEMPTY) | Some(libc::EEXIST) => self.filled_meanwhile(),
                _ => staging::io_error(&self.target, e),
            });
        }
        match exchange(&self.stage, &self.real) {
            Ok(()) => {
                // The stage now holds the old result.
                let _ = std::fs::remove_dir_all(&self.stage);
                Ok(())
            }
            Err(e) if matches!(e.raw_os_error(), Some(libc::EINVAL) | Some(libc::ENOSYS)) => {
                // No atomic exchange on this file system: two renames (the target is missing
                // only between them).
                let old = PathBuf::from(format!("{}-old", self.stage.display()));
                std::fs::rename(&self.real, &old)
                    .map_err(|e| staging::io_error(&self.target, e))?;
                staging::register(&old);
                if let Err(e) = std::fs::rename(&self.stage, &self.real) {
                    let _ = std::fs::rename(&old, &self.real);
                    staging::unregister(&old);
                    return Err(staging::io_error(&self.target, e));
                }
                let _ = std::fs::remove_dir_all(&old);
                staging::unregister(&old);
                Ok(())
            }
            Err(e) => Err(staging::io_error(&self.target, e)),
        }
    }

    /// Mount-point target: the old entries move into a hidden folder, the new ones move in,
    /// the old ones are removed. Any failure puts back everything moved so far, so the target
    /// holds the old result, whole, and the hidden folder is empty and removed.
    fn swap_entries(&self) -> Result<()> {
        let stage_name = self.stage.file_name().unwrap_or_default().to_os_string();
        let user_entries = || -> Result<Vec<std::ffi::OsString>> {
            Ok(std::fs::read_dir(&self.real)
                .map_err(|e| Error::io(&self.target, e))?
                .flatten()
                .map(|e| e.file_name())
                .filter(|n| *n != stage_name && !is_our_stale(&n.to_string_lossy()))
                .collect())
        };
        let present = user_entries()?;
        if !self.force && !present.is_empty() {
            return Err(self.filled_meanwhile());
        }
        let old = PathBuf::from(format!("{}-old", self.stage.display()));
        std::fs::create_dir(&old).map_err(|e| staging::io_error(&self.target, e))?;
        staging::register(&old);
        let (mut moved_out, mut moved_in) = (Vec::new(), Vec::new());
        let result = (|| -> Result<()> {
            for n in &present {
                std::fs::rename(self.real.join(n), old.join(n))
                    .map_err(|e| Error::io(&self.real.join(n), e))?;
                moved_out.push(n.clone());
            }
            for e in std::fs::read_dir(&self.stage)
                .map_err(|e| Error::io(&self.stage, e))?
                .flatten()
            {
                std::fs::rename(e.path(), self.real.join(e.file_name()))
                    .map_err(|e| Error::io(&self.target, e))?;
                moved_in.push(e.file_name());
            }
            Ok(())
        })();
        if let Err(e) = result {
            for n in &moved_in {
                let _ = std::fs::rename(self.real.join(n), self.stage.join(n));
            }
            for n in &moved_out {
                let _ = std::fs::rename(old.join(n), self.real.join(n));
            }
            if std::fs::remove_dir(&old).is_ok() {
                staging::unregister(&old);
            }
            return Err(e);
        }
        let _ = std::fs::remove_dir(&self.stage);
        let _ = std::fs::remove_dir_all(&old);
        staging::unregister(&old);
        Ok(())
    }
}

/// The first entry of `dir` that is a mount point of its own (another file system).
fn nested_mount(dir: &Path) -> Option<String> {
    let dev = std::fs::metadata(dir).ok()?.dev();
    std::fs::read_dir(dir).ok()?.flatten().find_map(|e| {
        let m = std::fs::symlink_metadata(e.path()).ok()?;
        (m.is_dir() && m.dev() != dev).then(|| e.file_name().to_string_lossy().into_owned())
    })
}

/// Is `name` a staging entry of a dead process of this host (ignored when deciding whether a
/// target folder is empty; removed by [`staging::remove_stale`])?
fn is_our_stale(name: &str) -> bool {
    name.starts_with('.') && name.contains(".wsmap-")
}

/// Atomically exchanges two paths (Linux `renameat2(RENAME_EXCHANGE)`).
fn exchange(a: &Path, b: &Path) -> std::io::Result<()> {
    use std::os::unix::ffi::OsStrExt;
    let ca = std::ffi::CString::new(a.as_os_str().as_bytes())?;
    let cb = std::ffi::CString::new(b.as_os_str().as_bytes())?;
    // SAFETY: both are valid NUL-terminated paths; AT_FDCWD resolves them as given.
    let rc = unsafe {
        libc::syscall(
            libc::SYS_renameat2,
            libc::AT_FDCWD,
            ca.as_ptr(),
            libc::AT_FDCWD,
            cb.as_ptr(),
            libc::RENAME_EXCHANGE,
        )
    };
    if rc == 0 {
        Ok(())
    } else {
        Err(std::io::Error::last_os_error())
    }
}

impl Drop for OutputDir {
    fn drop(&mut self) {
        if !self.committed {
            let _ = std::fs::remove_dir_all(&self.stage);
            staging::unregister(&self.stage);
        }
    }
}

/// Starts making `file` durable without waiting for it: a handle to it goes to one
/// background thread that syncs the files it is given one after another ([`sync_soon`]), so
/// that the commit's flush, which syncs every staged file and waits for each, finds most
/// already on disk. (An fsync waits until the device holds what it was given: on the bench
/// sweep's 2.5 MB the commit's flush took 4–5 ms with all of it left to it, 1.2–2.8 ms now.)
/// Where no handle or thread can be had, the kernel is asked to start the
/// writeback (`sync_file_range(SYNC_FILE_RANGE_WRITE)`). A hint only: the commit syncs every
/// file itself.
pub fn start_writeback(file: &std::fs::File) {
    use std::os::fd::AsRawFd;
    if file.try_clone().is_ok_and(sync_soon) {
        return;
    }
    // SAFETY: a valid open descriptor and a whole-file range; the call only schedules I/O.
    unsafe {
        libc::sync_file_range(file.as_raw_fd(), 0, 0, libc::SYNC_FILE_RANGE_WRITE);
    }
}

/// Hands `file` to the background thread that syncs files' data (started on first use, for
/// the life of the process); false where that thread cannot be started, has gone, or has
/// [`SYNC_QUEUE`] files waiting (a process forked from one that started it has the queue but
/// not the thread: it keeps at most that many handles).
fn sync_soon(file: std::fs::File) -> bool {
    use std::sync::mpsc::{sync_channel, SyncSender};
    use std::sync::OnceLock;
    static SYNCER: OnceLock<Option<SyncSender<std::fs::File>>> = OnceLock::new();
    let syncer = SYNCER.get_or_init(|| {
        let (tx, rx) = sync_channel::<std::fs::File>(SYNC_QUEUE);
        std::thread::Builder::new()
            .name("wsmap-sync".into())
            .spawn(move || {
                for f in rx {
                    let _ = f.sync_data();
                }
            })
            .ok()
            .map(|_| tx)
    });
    syncer.as_ref().is_some_and(|tx| tx.try_send(file).is_ok())
}

/// Files [`sync_soon`] holds for its thread at most.
const SYNC_QUEUE: usize = 16;

/// Writes `bytes` to `path` (inside a staging folder), naming the file on error, and starts
/// its flush ([`start_writeback`]: the commit's then waits on less).
pub fn write_file(path: &Path, bytes: &[u8]) -> Result<()> {
    use std::io::Write;
    let mut file = std::fs::File::create(path).map_err(|e| Error::io(path, e))?;
    file.write_all(bytes).map_err(|e| Error::io(path, e))?;
    start_writeback(&file);
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn names(d: &Path) -> Vec<String> {
        let mut v: Vec<String> = std::fs::read_dir(d)
            .unwrap()
            .flatten()
            .map(|e| e.file_name().to_string_lossy().into_owned())
            .collect();
        v.sort();
        v
    }

    #[test]
    fn force_replaces_the_whole_folder_and_leaves_nothing_stale() {
        let dir = tempfile::tempdir().unwrap();
        let t = dir.path().join("out");
        let o = OutputDir::create(&t, false).unwrap();
        write_file(&o.file("a"), b"1").unwrap();
        write_file(&o.file("old_only"), b"1").unwrap();
        assert!(!t.exists(), "nothing before commit");
        o.commit().unwrap();
        assert_eq!(names(&t), ["a", "old_only"]);
        assert!(OutputDir::create(&t, false).is_err());
        let o = OutputDir::create(&t, true).unwrap();
        write_file(&o.file("a"), b"2").unwrap();
        assert_eq!(
            std::fs::read(t.join("a")).unwrap(),
            b"1",
            "old until commit"
        );
        o.commit().unwrap();
        assert_eq!(names(&t), ["a"], "the old run's other files are gone");
        assert_eq!(std::fs::read(t.join("a")).unwrap(), b"2");
        assert_eq!(names(dir.path()), ["out"], "no staging left");
    }

    #[test]
    fn a_folder_filled_during_the_run_is_never_replaced_without_force() {
        let dir = tempfile::tempdir().unwrap();
        let t = dir.path().join("out");
        // Two runs into one folder: the later commit refuses, the earlier result stays.
        let (a, b) = (
            OutputDir::create(&t, false).unwrap(),
            OutputDir::create(&t, false).unwrap(),
        );
        write_file(&a.file("a"), b"first").unwrap();
        write_file(&b.file("b"), b"second").unwrap();
        a.commit().unwrap();
        std::fs::write(t.join("added_by_the_user"), b"mine").unwrap();
        let e = b.commit().unwrap_err().to_string();
        assert!(e.contains("filled by another run or user"), "{e}");
        assert_eq!(names(&t), ["a", "added_by_the_user"]);
        assert_eq!(
            names(dir.path()),
            ["out"],
            "the refused run's staging is gone"
        );
        // An empty folder made meanwhile is fine to fill.
        let t2 = dir.path().join("empty");
        let c = OutputDir::create(&t2, false).unwrap();
        std::fs::create_dir(&t2).unwrap();
        write_file(&c.file("c"), b"1").unwrap();
        c.commit().unwrap();
        assert_eq!(names(&t2), ["c"]);
    }

    #[test]
    fn dot_and_dotdot_targets_are_refused_up_front() {
        let dir = tempfile::tempdir().unwrap();
        for t in [".", "out/.", "q/r/..", "/", "out/./"] {
            let path = if t == "/" {
                Path::new(t).to_path_buf()
            } else {
                dir.path().join(t)
            };
            let e = OutputDir::create(&path, true).err().map(|e| e.to_string());
            let e = e.unwrap_or_default();
            assert!(e.contains("name the output folder itself"), "{t}: {e}");
        }
        assert!(names(dir.path()).is_empty(), "nothing created");
    }

    #[test]
    fn long_names_and_live_staging_of_other_namespaces() {
        let dir = tempfile::tempdir().unwrap();
        let t = dir.path().join("n".repeat(250));
        let o = OutputDir::create(&t, false).unwrap();
        write_file(&o.file("a"), b"1").unwrap();
        o.commit().unwrap();
        assert_eq!(names(&t), ["a"]);
        // A staging folder of this host whose PID is dead here but which is locked (a live
        // process in another PID namespace) is left alone; unlocked, it is stale.
        let host = staging::prefix(std::ffi::OsStr::new("x"));
        let tail = host.split(".wsmap-").nth(1).unwrap();
        let host = tail.rsplitn(3, '-').nth(2).unwrap().to_string();
        let live = dir.path().join(format!(".out.wsmap-{host}-99999998-abc"));
        std::fs::create_dir(&live).unwrap();
        let held = staging::lock(&live).expect("flock on a folder");
        staging::remove_stale(dir.path());
        assert!(live.exists(), "a locked staging folder is live");
        drop(held);
        // An interrupted mount-point swap's folder holding entries is never removed.
        let old = dir
            .path()
            .join(format!(".out.wsmap-{host}-99999997-abc-old"));
        std::fs::create_dir(&old).unwrap();
        std::fs::write(old.join("users_file"), b"keep").unwrap();
        staging::remove_stale(dir.path());
        assert!(!live.exists(), "unlocked and dead: stale");
        assert!(old.join("users_file").exists());
    }

    #[test]
    fn failure_leaves_the_old_result_and_no_staging() {
        let dir = tempfile::tempdir().unwrap();
        let t = dir.path().join("out");
        std::fs::create_dir(&t).unwrap();
        std::fs::write(t.join("keep"), b"old").unwrap();
        {
            let o = OutputDir::create(&t, true).unwrap();
            write_file(&o.file("new"), b"x").unwrap();
            // dropped without commit: a failed run
        }
        assert_eq!(names(&t), ["keep"]);
        assert_eq!(names(dir.path()), ["out"]);
    }

    #[test]
    fn a_symlinked_target_is_written_through() {
        let dir = tempfile::tempdir().unwrap();
        let real = dir.path().join("real");
        std::fs::create_dir(&real).unwrap();
        std::fs::write(real.join("stale"), b"old").unwrap();
        let link = dir.path().join("link");
        std::os::unix::fs::symlink(&real, &link).unwrap();
        let o = OutputDir::create(&link, true).unwrap();
        write_file(&o.file("new"), b"x").unwrap();
        o.commit().unwrap();
        assert!(std::fs::symlink_metadata(&link)
            .unwrap()
            .file_type()
            .is_symlink());
        assert_eq!(names(&real), ["new"]);
    }

    #[test]
    fn stale_staging_of_a_dead_process_is_removed() {
        let dir = tempfile::tempdir().unwrap();
        // A pid that cannot exist (above the kernel's pid_max of 2^22).
        let host = staging::prefix(std::ffi::OsStr::new("x"));
        let host = host
            .split(".wsmap-")
            .nth(1)
            .unwrap()
            .rsplitn(3, '-')
            .nth(2)
            .unwrap()
            .to_string();
        let stale = dir.path().join(format!(".out.wsmap-{host}-99999999-abc"));
        std::fs::create_dir(&stale).unwrap();
        std::fs::write(stale.join("big.npy"), b"x").unwrap();
        let other_host = dir.path().join(".out.wsmap-elsewhere-99999999-abc");
        std::fs::create_dir(&other_host).unwrap();
        let o = OutputDir::create(&dir.path().join("out"), false).unwrap();
        o.commit().unwrap();
        assert!(!stale.exists());
        assert!(other_host.exists(), "another node's staging is left alone");
    }
}
