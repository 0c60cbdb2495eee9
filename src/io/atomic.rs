//! Atomic file output: write to a uniquely named hidden temporary file beside the target,
//! rename it over the target on commit. A run that fails, is interrupted (SIGINT/SIGTERM) or
//! whose commit fails leaves no partial file and no temporary behind; one killed outright
//! leaves a temporary that the next run into the same folder removes.
//!
//! Only regular files are ever replaced: a symlink is followed (the file it points to is
//! replaced, the link stays); a FIFO, device node, socket or folder is refused.

use super::staging;
use crate::error::{Error, Result};
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};
use tempfile::NamedTempFile;

/// A file being written; it appears under its final name only on [`AtomicFile::commit`].
pub struct AtomicFile {
    target: PathBuf,
    writer: Option<BufWriter<NamedTempFile>>,
    /// The permission bits of the file this replaces (kept on the new one).
    replaced_mode: Option<u32>,
    /// Without `--force` the commit never replaces a file, even one created meanwhile.
    force: bool,
}

/// The regular file that writing `target` replaces (through symlinks), or a refusal.
fn resolve_target(target: &Path, force: bool) -> Result<PathBuf> {
    let Ok(m) = std::fs::symlink_metadata(target) else {
        return Ok(target.to_path_buf());
    };
    // A FIFO, device or socket is never replaced, --force or not: say so first.
    if let Some(kind) = std::fs::metadata(target)
        .ok()
        .and_then(|m| staging::special_kind(&m))
    {
        return Err(Error::input(format!(
            "{}: is {kind}, not a regular file; refusing to replace it",
            target.display()
        )));
    }
    if !force {
        return Err(Error::input(format!(
            "{}: output exists (use --force to overwrite)",
            target.display()
        )));
    }
    let real = if m.file_type().is_symlink() {
        std::fs::canonicalize(target).map_err(|_| {
            Error::input(format!(
                "{}: a symlink to nothing; refusing to replace it",
                target.display()
            ))
        })?
    } else {
        target.to_path_buf()
    };
    let m = std::fs::metadata(&real).map_err(|e| Error::io(target, e))?;
    if let Some(kind) = staging::special_kind(&m) {
        return Err(Error::input(format!(
            "{}: is {kind}, not a regular file; refusing to replace it",
            target.display()
        )));
    }
    if m.is_dir() {
        return Err(Error::input(format!(
            "{}: is a folder, not a file",
            target.display()
        )));
    }
    Ok(real)
}

impl AtomicFile {
    /// Opens the temporary file now, so an unwritable folder, an existing target (without
    /// `force`) or a non-regular target is refused before any work is done.
    pub fn create(target: &Path, force: bool) -> Result<AtomicFile> {
        let real = resolve_target(target, force)?;
        let name = real
            .file_name()
            .ok_or_else(|| Error::input(format!("{}: not a file name", target.display())))?
            .to_os_string();
        let dir = real
            .parent()
            .filter(|d| !d.as_os_str().is_empty())
            .unwrap_or(Path::new("."))
            .to_path_buf();
        if !dir.is_dir() {
            return Err(Error::input(format!(
                "{}: the folder {} does not exist",
                target.display(),
                dir.display()
            )));
        }
        staging::remove_stale(&dir);
        use std::os::unix::fs::PermissionsExt;
        let tmp = tempfile::Builder::new()
            .prefix(&staging::prefix(&name))
            // As File::create would (the umask applies), not tempfile's private 0600.
            .permissions(std::fs::Permissions::from_mode(0o666))
            .tempfile_in(&dir)
            .map_err(|e| staging::io_error(target, e))?;
        staging::register(tmp.path());
        // Held while the file is written: the temporary is live to other PID namespaces.
        let _ = staging::try_lock(tmp.as_file());
        use std::os::unix::fs::MetadataExt;
        let replaced_mode = std::fs::metadata(&real).ok().map(|m| m.mode() & 0o7777);
        Ok(AtomicFile {
            target: real,
            writer: Some(BufWriter::new(tmp)),
            replaced_mode,
            force,
        })
    }

    /// The file this will become.
    pub fn target(&self) -> &Path {
        &self.target
    }

    /// The buffered writer of the temporary file.
    pub fn writer(&mut self) -> &mut BufWriter<NamedTempFile> {
        self.writer
            .as_mut()
            .expect("writer is present until commit")
    }

    /// Flushes, syncs and renames the temporary file to the target. On failure the temporary
    /// is removed.
    pub fn commit(mut self) -> Result<()> {
        let w = self.writer.take().expect("writer is present until commit");
        let tmp = w
            .into_inner()
            .map_err(|e| Error::io(&self.target, e.into_error()))?;
        staging::unregister(tmp.path());
        tmp.as_file()
            .sync_all()
            .map_err(|e| Error::io(&self.target, e))?;
        if let Some(mode) = self.replaced_mode {
            use std::os::unix::fs::PermissionsExt;
            tmp.as_file()
                .set_permissions(std::fs::Permissions::from_mode(mode))
                .map_err(|e| Error::io(&self.target, e))?;
        }
        // On error `persist` hands the temporary back; dropping it removes the file.
        let target = self.target.clone();
        staging::committing(&target, || self.persist(tmp))
    }

    fn persist(&self, tmp: NamedTempFile) -> Result<()> {
        if self.force {
            tmp.persist(&self.target)
                .map(|_| ())
                .map_err(|e| staging::io_error(&self.target, e.error))
        } else {
            tmp.persist_noclobber(&self.target)
                .map(|_| ())
                .map_err(|e| {
                    if e.error.kind() == std::io::ErrorKind::AlreadyExists {
                        Error::input(format!(
                            "{}: the file was created by another run or user while this one ran; \
                            nothing was written (use --force to replace it)",
                            self.target.display()
                        ))
                    } else {
                        staging::io_error(&self.target, e.error)
                    }
                })
        }
    }
}

impl Write for AtomicFile {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        self.writer().write(buf)
    }
    fn flush(&mut self) -> std::io::Result<()> {
        self.writer().flush()
    }
}

impl Drop for AtomicFile {
    fn drop(&mut self) {
        if let Some(w) = &self.writer {
            staging::unregister(w.get_ref().path());
        }
        // Dropping the NamedTempFile removes the temporary.
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_file_created_during_the_run_is_never_replaced_without_force() {
        let dir = tempfile::tempdir().unwrap();
        let t = dir.path().join("out.csv");
        let mut f = AtomicFile::create(&t, false).unwrap();
        f.writer().write_all(b"new").unwrap();
        std::fs::write(&t, b"someone else's").unwrap();
        let e = f.commit().unwrap_err().to_string();
        assert!(e.contains("created by another run or user"), "{e}");
        assert_eq!(std::fs::read(&t).unwrap(), b"someone else's");
        assert_eq!(entries(dir.path()), 1, "no temporary left");
    }

    #[test]
    fn a_replaced_file_keeps_its_mode() {
        use std::os::unix::fs::PermissionsExt;
        let dir = tempfile::tempdir().unwrap();
        let t = dir.path().join("private.csv");
        std::fs::write(&t, b"old").unwrap();
        std::fs::set_permissions(&t, std::fs::Permissions::from_mode(0o600)).unwrap();
        let mut f = AtomicFile::create(&t, true).unwrap();
        f.writer().write_all(b"new").unwrap();
        f.commit().unwrap();
        assert_eq!(std::fs::read(&t).unwrap(), b"new");
        let mode = std::fs::metadata(&t).unwrap().permissions().mode() & 0o777;
        assert_eq!(mode, 0o600);
    }

    #[test]
    fn a_name_of_255_bytes_gets_a_staging_name() {
        let dir = tempfile::tempdir().unwrap();
        for len in [234usize, 250, 255] {
            let t = dir.path().join("é".repeat(len / 2) + &"x".repeat(len % 2));
            let mut f = AtomicFile::create(&t, false).unwrap();
            f.writer().write_all(b"1").unwrap();
            f.commit().unwrap();
            assert_eq!(std::fs::read(&t).unwrap(), b"1", "{len} bytes");
        }
    }

    fn entries(d: &Path) -> usize {
        std::fs::read_dir(d).unwrap().count()
    }

    #[test]
    fn nothing_appears_until_commit_and_drop_cleans_up() {
        let dir = tempfile::tempdir().unwrap();
        let target = dir.path().join("out.csv");
        {
            let mut f = AtomicFile::create(&target, false).unwrap();
            writeln!(f, "half").unwrap();
        }
        assert!(!target.exists());
        assert_eq!(entries(dir.path()), 0);
        let mut f = AtomicFile::create(&target, false).unwrap();
        writeln!(f, "whole").unwrap();
        f.commit().unwrap();
        assert_eq!(std::fs::read_to_string(&target).unwrap(), "whole\n");
        assert!(AtomicFile::create(&target, false).is_err());
        assert!(AtomicFile::create(&target, true).is_ok());
        assert_eq!(entries(dir.path()), 1);
    }

    #[test]
    fn a_failed_commit_leaves_no_temporary() {
        let dir = tempfile::tempdir().unwrap();
        let target = dir.path().join("out.csv");
        let mut f = AtomicFile::create(&target, false).unwrap();
        writeln!(f, "x").unwrap();
        // The target becomes a non-empty folder: the rename must fail.
        std::fs::create_dir(&target).unwrap();
        std::fs::write(target.join("inside"), "y").unwrap();
        assert!(f.commit().is_err());
        assert_eq!(entries(dir.path()), 1, "only the folder remains");
    }

    #[test]
    fn symlinks_are_followed_and_special_files_refused() {
        use std::os::unix::fs::symlink;
        let dir = tempfile::tempdir().unwrap();
        let real = dir.path().join("real.csv");
        std::fs::write(&real, "old").unwrap();
        let link = dir.path().join("link.csv");
        symlink(&real, &link).unwrap();
        let mut f = AtomicFile::create(&link, true).unwrap();
        write!(f, "new").unwrap();
        f.commit().unwrap();
        assert!(std::fs::symlink_metadata(&link)
            .unwrap()
            .file_type()
            .is_symlink());
        assert_eq!(std::fs::read_to_string(&real).unwrap(), "new");
        // A FIFO made here (never under /dev) is refused, and stays a FIFO.
        let fifo = dir.path().join("pipe");
        let c = std::ffi::CString::new(fifo.to_str().unwrap()).unwrap();
        // SAFETY: c is a valid NUL-terminated path.
        assert_eq!(unsafe { libc::mkfifo(c.as_ptr(), 0o644) }, 0);
        let e = AtomicFile::create(&fifo, true).err().unwrap().to_string();
        assert!(e.contains("FIFO"), "{e}");
        use std::os::unix::fs::FileTypeExt;
        assert!(std::fs::symlink_metadata(&fifo)
            .unwrap()
            .file_type()
            .is_fifo());
        // A dangling symlink is refused.
        let dangling = dir.path().join("dangling");
        symlink(dir.path().join("nowhere"), &dangling).unwrap();
        assert!(AtomicFile::create(&dangling, true).is_err());
    }
}
