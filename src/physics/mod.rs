//! The f64 reference physics (docs/MODEL.md §2–5): one function per equation.
//!
//! These functions are the single source of truth that the WGSL kernels in `shaders/` are
//! tested against (each kernel names its Rust twin here).

pub mod block;
pub mod cables;
pub mod distribution;
pub mod kinematics;
pub mod lines;
pub mod spatial;
pub mod statics;

pub use kinematics::*;
pub use statics::*;

pub use crate::vec3::Vec3;
