//! The domain below the commands: acceleration direction sets, position grids and the
//! reachable box, the task cylinder and task grids, paths through the workspace, and why a
//! task fails where it does. Every command uses these; none of them knows a command.

pub mod directions;
pub mod grid;
pub mod path;
pub mod task;
