//! The f64 reference physics (docs/MODEL.md §2–5): one function per equation.
//!
//! These functions are the single source of truth that the WGSL kernels in `shaders/` are
//! tested against (each kernel names its Rust twin here).

pub mod cables;
pub mod distribution;
pub mod kinematics;
pub mod statics;

pub use kinematics::*;
pub use statics::*;

/// 3-vector in the frame of docs/MODEL.md (origin at the base centre O, x towards C_1, z down), m.
pub type Vec3 = nalgebra::Vector3<f64>;
