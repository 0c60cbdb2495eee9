//! `summary.json` of a map, typed: [`MapSummary`] and its parts — one shape for every robot
//! (the three-group model's adds its task cylinder, `why` and the statically feasible volume).

use super::{slices, solid};
use crate::backend;
use crate::model::Config;
use crate::physics::Vec3;
use crate::why::Finding;
use serde::{Deserialize, Serialize};

/// One extreme over the task cylinder and where it occurs (`null`s when no point counts).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Extreme {
    pub value: Option<f64>,
    pub at: Option<[f64; 3]>,
}

impl Extreme {
    pub(crate) fn of(value: f64, at: u32, points: &[Vec3]) -> Extreme {
        if at == backend::reduce::NO_INDEX {
            return Extreme {
                value: None,
                at: None,
            };
        }
        Extreme {
            value: Some(value),
            at: Some(points[at as usize].into()),
        }
    }
}

/// The task cylinder of the design and what the backend found over it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TaskCylinderResult {
    pub height_eq11: f64,
    pub height_eq12_as_printed: f64,
    pub radius: f64,
    pub top: f64,
    pub bottom: f64,
    pub initial_height_h: f64,
    pub grid_points_per_axis: usize,
    pub points: u64,
    pub reachable_points: u64,
    pub feasible_points: u64,
    pub feasible: bool,
    pub t_min: Extreme,
    pub t_max: Extreme,
    pub accel_min: Extreme,
}

/// The grid as `summary.json` describes it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct GridRecord {
    pub points_per_axis: usize,
    pub origin: [f64; 3],
    pub step: [f64; 3],
    pub dims: [usize; 3],
    #[serde(rename = "box")]
    pub bounds: BoxRecord,
    pub note: String,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct BoxRecord {
    pub lo: [f64; 3],
    pub hi: [f64; 3],
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct MapInputs {
    pub config: Config,
    pub directions: serde_json::Value,
    pub grid: GridRecord,
    pub slice_resolution: usize,
    pub memory_estimate_bytes: u64,
}

#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Volumes {
    pub reachable: f64,
    /// The three-group model's: f_min ≤ T_i at rest.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub static_feasible: Option<f64>,
    pub feasible: f64,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct MapResults {
    pub volumes_m3: Volumes,
    /// The boundary meshes' enclosed volumes (divergence theorem), beside the voxel volumes.
    #[serde(default)]
    pub mesh_volumes_m3: Option<solid::MeshVolumes>,
    /// The meshes and the 3-D views.
    #[serde(default)]
    pub meshes: Option<solid::SolidRecord>,
    /// The three-group model's task cylinder (eq. 11–13) and what the map found over it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub task_cylinder: Option<TaskCylinderResult>,
    /// Where the task cylinder fails and why (empty for a cable robot: no task cylinder).
    #[serde(default)]
    pub why: Vec<Finding>,
    /// A rigid platform's orientations (docs/MODEL.md §11).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub orientations: Option<super::OrientationSet>,
    /// What a reader of the numbers must know (e.g. accel_max = inf without f_max).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub notes: Vec<String>,
}

/// `summary.json` of a map.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct MapSummary {
    pub command: String,
    /// Which summary this is, and its version ([`crate::schema`]).
    #[serde(default)]
    pub schema: String,
    pub wsmap_version: String,
    /// The robot and the analysis its poses get, in words.
    #[serde(default)]
    pub model: String,
    pub inputs: MapInputs,
    pub backend: crate::backend::BackendInfo,
    pub threads: usize,
    pub timings_s: MapTimings,
    pub results: MapResults,
    pub slices: Vec<slices::SliceRecord>,
}

/// Wall-clock seconds of each stage (`timings_s` in `summary.json`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct MapTimings {
    pub grid: f64,
    pub task: f64,
    pub slices: f64,
    pub write: f64,
    pub total: f64,
}
