//! File formats and safe output: position CSV input, atomic writes.

pub mod atomic;
pub mod npy;
pub mod outdir;
pub mod points;
pub mod vti;

pub use atomic::AtomicFile;

/// Formats an f64 in its shortest round-trip form (`NaN`, `inf`, `-inf` for non-finite).
pub fn num(v: f64) -> String {
    format!("{v}")
}
