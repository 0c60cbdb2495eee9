//! Workspace shapes and direction sets: acceleration direction samples and the task cylinder.

pub mod directions;
pub mod task;
