//! The one place that prints messages: informational lines obey `--quiet`, warnings always
//! print. Every message goes to stderr prefixed `wsmap: ` (data goes to files or stdout).

use std::io::IsTerminal;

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
