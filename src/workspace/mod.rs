//! Workspace shapes and direction sets: acceleration direction samples, position grids and
//! the task cylinder.

pub mod directions;
pub mod grid;
pub mod task;
pub mod why;
