//! The 3-vector every part of wsmap speaks in: a leaf, so that the model's configuration, the
//! physics and the writers share it without importing each other.

/// 3-vector in the frame of docs/MODEL.md (origin at the base centre O, x towards C_1, z down), m.
pub type Vec3 = nalgebra::Vector3<f64>;
