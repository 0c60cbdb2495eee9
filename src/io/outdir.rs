//! Output folders written all at once: files go to a hidden staging folder beside the target
//! and are moved in only when the whole run succeeded, so a failure leaves no half-written
//! output. An existing non-empty target is refused before any work unless `force`.

use crate::error::{Error, Result};
use std::path::{Path, PathBuf};

pub struct OutputDir {
    target: PathBuf,
    stage: PathBuf,
    force: bool,
    committed: bool,
}

impl OutputDir {
    /// Checks the target and creates the staging folder (so an unwritable location fails now).
    pub fn create(target: &Path, force: bool) -> Result<OutputDir> {
        if target.exists() {
            if !target.is_dir() {
                return Err(Error::input(format!(
                    "{}: exists and is not a folder",
                    target.display()
                )));
            }
            let non_empty = std::fs::read_dir(target)
                .map_err(|e| Error::io(target, e))?
                .next()
                .is_some();
            if non_empty && !force {
                return Err(Error::input(format!(
                    "{}: output folder exists and is not empty (use --force to overwrite its files, or -o another folder)",
                    target.display()
                )));
            }
        }
        let name = target
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_else(|| "out".into());
        let parent = target
            .parent()
            .filter(|p| !p.as_os_str().is_empty())
            .unwrap_or(Path::new("."));
        std::fs::create_dir_all(parent).map_err(|e| Error::io(parent, e))?;
        let stage = parent.join(format!(".{name}.tmp-{}", std::process::id()));
        if stage.exists() {
            let _ = std::fs::remove_dir_all(&stage);
        }
        std::fs::create_dir(&stage).map_err(|e| Error::io(target, e))?;
        Ok(OutputDir {
            target: target.to_path_buf(),
            stage,
            force,
            committed: false,
        })
    }

    /// Where to write file `name` now (inside the staging folder).
    pub fn file(&self, name: &str) -> PathBuf {
        self.stage.join(name)
    }

    /// The final folder.
    pub fn target(&self) -> &Path {
        &self.target
    }

    /// Moves every staged file into the target folder.
    pub fn commit(mut self) -> Result<Vec<String>> {
        std::fs::create_dir_all(&self.target).map_err(|e| Error::io(&self.target, e))?;
        let mut names = Vec::new();
        let entries = std::fs::read_dir(&self.stage).map_err(|e| Error::io(&self.stage, e))?;
        for e in entries {
            let e = e.map_err(|e| Error::io(&self.stage, e))?;
            let dest = self.target.join(e.file_name());
            if dest.exists() && !self.force {
                return Err(Error::input(format!(
                    "{}: exists (use --force)",
                    dest.display()
                )));
            }
            std::fs::rename(e.path(), &dest).map_err(|err| Error::io(&dest, err))?;
            names.push(e.file_name().to_string_lossy().into_owned());
        }
        let _ = std::fs::remove_dir(&self.stage);
        self.committed = true;
        names.sort();
        Ok(names)
    }
}

impl Drop for OutputDir {
    fn drop(&mut self) {
        if !self.committed {
            let _ = std::fs::remove_dir_all(&self.stage);
        }
    }
}

/// Writes `bytes` to `path` (inside a staging folder), naming the file on error.
pub fn write_file(path: &Path, bytes: &[u8]) -> Result<()> {
    std::fs::write(path, bytes).map_err(|e| Error::io(path, e))
}
