//! Progress of a long computation as the compute functions report it: a trait, so the library
//! below the user interface knows no terminal. `ui`'s bar implements it (`indicatif`); a caller
//! that shows nothing (Python, tests, composed commands) passes [`Silent`].

/// Receives the units of work done (candidates, grid planes, slices).
pub trait Progress: Sync {
    /// `n` more units done.
    fn inc(&self, n: u64);
}

/// Shows nothing.
#[derive(Clone, Copy, Debug, Default)]
pub struct Silent;

impl Progress for Silent {
    fn inc(&self, _: u64) {}
}
