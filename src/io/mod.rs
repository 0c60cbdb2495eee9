//! File formats and safe output: position CSV input, atomic writes.

pub mod atomic;
pub mod blocks;
pub mod npy;
pub mod outdir;
pub mod points;
pub mod stage_name;
pub mod staging;
pub mod vti;

pub use atomic::AtomicFile;
// Number formatting lives in the leaf `crate::num`; re-exported where the writers use it.
pub use crate::num::{num, push_num, readable, size};
