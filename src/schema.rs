//! The `schema` field of every `summary.json` (and of `eval --json` and the paper's summary):
//! which shape of summary a reader has, and its version. The built-in three-group robot and a
//! general cable robot (`[[mechanism.cable]]`) still write summaries of different shapes for
//! the map, the sweep and the trajectory; the name says which. A version changes when a key
//! is renamed, removed or changes meaning (new keys do not change it).

pub const MAP: &str = "wsmap.map.three-groups/1";
pub const MAP_CABLES: &str = "wsmap.map.cables/1";
pub const SWEEP: &str = "wsmap.sweep.three-groups/1";
pub const SWEEP_CABLES: &str = "wsmap.sweep.cables/1";
pub const TRAJ: &str = "wsmap.traj.three-groups/1";
pub const TRAJ_CABLES: &str = "wsmap.traj.cables/1";
pub const EVAL: &str = "wsmap.eval/1";
pub const PAPER: &str = "wsmap.paper/1";
