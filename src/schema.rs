//! The `schema` field of every `summary.json` (and of `eval --json` and the paper's summary):
//! which shape of summary a reader has, and its version. The map, the sweep and the trajectory
//! write one shape for every robot (`wsmap.map/2`, `wsmap.sweep/2`, `wsmap.traj/2`: the keys
//! of the three-group robot's `…three-groups/1`, a cable robot's in the same places, each
//! robot's own parts optional: the square case's tensions and Pareto front, a redundant
//! robot's peak spring force and best capability). A version changes when a key is renamed,
//! removed or changes meaning (new keys do not change it).

pub const MAP: &str = "wsmap.map/2";
pub const SWEEP: &str = "wsmap.sweep/2";
pub const TRAJ: &str = "wsmap.traj/2";
pub const EVAL: &str = "wsmap.eval/1";
pub const PAPER: &str = "wsmap.paper/1";
