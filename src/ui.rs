//! What a command shows and how it ends: messages (informational lines obey `--quiet`,
//! warnings always print; all go to stderr prefixed `wsmap: `), progress bars, results on
//! stdout, and the shared tail of every command that writes a folder ([`finish`]).

use crate::backend::BackendChoice;
use crate::io::outdir::{write_file, OutputDir};
use serde::Serialize;
use std::io::IsTerminal;

/// How a command runs, whatever it computes: `--backend`, `--quiet`, `--json`, `--force`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct RunOptions {
    pub backend: BackendChoice,
    pub quiet: bool,
    pub json: bool,
    pub force: bool,
}

impl Default for RunOptions {
    fn default() -> Self {
        RunOptions {
            backend: BackendChoice::Auto,
            quiet: false,
            json: false,
            force: false,
        }
    }
}

/// The end of every command that writes a folder: `summary.json` (pretty, keys in sorted
/// order) into the staged folder, the folder committed (all or nothing), then `report`'s
/// lines (given the files written), then the summary on stdout with `--json`. A summary that
/// cannot be serialised fails before anything is committed, so no empty or partial file is
/// ever left.
pub fn finish<S: Serialize>(
    out: OutputDir,
    summary: &S,
    run: &RunOptions,
    report: impl FnOnce(&Log, &[String]),
) -> crate::Result<()> {
    let value = serde_json::to_value(summary).map_err(|e| crate::Error::json("summary.json", e))?;
    let text =
        serde_json::to_string_pretty(&value).map_err(|e| crate::Error::json("summary.json", e))?;
    write_file(&out.file("summary.json"), text.as_bytes())?;
    let files = out.commit()?;
    report(&Log::new(run.quiet), &files);
    if run.json {
        stdout(&text)?;
    }
    Ok(())
}

/// Where a command's messages go.
#[derive(Clone, Copy, Debug)]
pub struct Log {
    quiet: bool,
}

impl Log {
    pub fn new(quiet: bool) -> Log {
        Log { quiet }
    }

    /// `--quiet` in effect.
    pub fn quiet(&self) -> bool {
        self.quiet
    }

    /// A result or progress note; silent with `--quiet`.
    pub fn info(&self, msg: impl AsRef<str>) {
        if !self.quiet {
            eprintln!("wsmap: {}", msg.as_ref());
        }
    }

    /// Something the user must see even with `--quiet` (a violated limit, a fallback).
    pub fn warn(&self, msg: impl AsRef<str>) {
        eprintln!("wsmap: warning: {}", msg.as_ref());
    }
}

/// Prints `text` and a newline on standard output: the one place results go to stdout. A
/// reader that stopped reading (`| head`, `| grep -q`) gives [`Error::StdoutClosed`] instead of
/// the panic `println!` would raise; any other write error names stdout.
///
/// [`Error::StdoutClosed`]: crate::Error::StdoutClosed
pub fn stdout(text: impl AsRef<str>) -> crate::Result<()> {
    use std::io::Write;
    let mut out = std::io::stdout().lock();
    writeln!(out, "{}", text.as_ref())
        .and_then(|_| out.flush())
        .map_err(stdout_error)
}

/// A write error on standard output as the library reports it.
pub fn stdout_error(e: std::io::Error) -> crate::Error {
    if e.kind() == std::io::ErrorKind::BrokenPipe {
        crate::Error::StdoutClosed
    } else {
        crate::Error::io(std::path::Path::new("<stdout>"), e)
    }
}

/// The terminal's bar reports a computation's [`crate::progress::Progress`].
impl crate::progress::Progress for indicatif::ProgressBar {
    fn inc(&self, n: u64) {
        indicatif::ProgressBar::inc(self, n);
    }
}

pub fn progress_bar(len: u64, quiet: bool, what: &str) -> indicatif::ProgressBar {
    if quiet || !std::io::stderr().is_terminal() {
        return indicatif::ProgressBar::hidden();
    }
    let pb = indicatif::ProgressBar::new(len);
    pb.set_style(
        indicatif::ProgressStyle::with_template("{msg} [{bar:40}] {pos}/{len} {per_sec} eta {eta}")
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    pb.set_message(what.to_string());
    pb
}
