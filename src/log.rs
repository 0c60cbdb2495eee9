//! The one place that prints messages: informational lines obey `--quiet`, warnings always
//! print. Every message goes to stderr prefixed `wsmap: ` (data goes to files or stdout).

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
