//! Mechanism parameters, the spring design and the requirements (plain data, SI units).
//!
//! Defaults are the paper's Table 1 (ZHU et al. 2021) and its chosen design; every field can be
//! set from a TOML file (`--config FILE`, see [`config`]) and overridden by command-line flags.

pub mod accel;
pub mod config;
pub mod param;

pub use accel::Accel;
pub use config::Config;

use serde::{Deserialize, Serialize};

/// Fixed geometry and inertia of the robot (paper Table 1).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Mechanism {
    /// Base circle radius R on which the winch points C_i lie, m.
    pub base_radius: f64,
    /// Moving-platform radius r (half the spacing of a group's two cables), m.
    pub platform_radius: f64,
    /// Platform mass m, kg.
    pub mass: f64,
    /// Guide rod length S of the middle leg, m.
    pub rod_length: f64,
    /// Gravitational acceleration g, m/s² (acts along +z, which points down).
    pub gravity: f64,
    /// Largest angle between the leg and the z axis, degrees.
    pub swing_limit_deg: f64,
    /// Largest spring compression as a fraction of its free length L_s (0.5 = 50 %).
    pub compression_limit: f64,
    /// The three anchors of a square robot written as `[[mechanism.cable]]` entries (three
    /// cables and the leg), m; `None`: the winch points on the base circle (eq. 3). Set from
    /// the configuration's cables where a [`Config`](config::Config) is built (the file
    /// writes them as cable entries, so serde skips this field).
    #[serde(skip)]
    pub anchors: Option<[[f64; 3]; 3]>,
}

impl Default for Mechanism {
    fn default() -> Self {
        Mechanism {
            base_radius: 0.3,
            platform_radius: 0.1,
            mass: 0.6,
            rod_length: 0.4,
            gravity: 9.81,
            swing_limit_deg: 45.0,
            compression_limit: 0.5,
            anchors: None,
        }
    }
}

/// One spring design candidate.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Design {
    /// Spring stiffness k, N/m.
    pub k: f64,
    /// Spring free length L_s, m.
    pub ls: f64,
}

impl Default for Design {
    /// The paper's chosen design: k = 1300 N/m, L_s = 0.6 m.
    fn default() -> Self {
        Design { k: 1300.0, ls: 0.6 }
    }
}

impl Design {
    /// Shortest leg length allowed by the compression limit, p_min = (1 − c) L_s + S, m (eq. 9).
    pub fn leg_min(&self, mech: &Mechanism) -> f64 {
        (1.0 - mech.compression_limit) * self.ls + mech.rod_length
    }

    /// Leg length at which the spring is free, p_max = L_s + S, m (eq. 9).
    pub fn leg_max(&self, mech: &Mechanism) -> f64 {
        self.ls + mech.rod_length
    }
}

/// What the design must deliver.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Requirements {
    /// Acceleration magnitude that must be reachable in every direction, m/s².
    pub accel: Accel,
    /// Least group tension f_min, N.
    pub fmin: f64,
    /// Largest group tension f_max, N (`None`: no upper limit).
    pub fmax: Option<f64>,
    /// A rigid platform's angular acceleration magnitude that must be possible in every
    /// direction at once with the linear one, rad/s² (docs/MODEL.md §11; 0: none).
    #[serde(skip_serializing_if = "is_zero")]
    pub angular_accel: f64,
    /// The least distance two cable segments of a rigid platform may come to, m; closer poses
    /// count as infeasible (`None`: not checked).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub cable_clearance: Option<f64>,
}

fn is_zero(v: &f64) -> bool {
    *v == 0.0
}

impl Default for Requirements {
    fn default() -> Self {
        Requirements {
            accel: Accel::from_g(5.0),
            fmin: 10.0,
            fmax: None,
            angular_accel: 0.0,
            cable_clearance: None,
        }
    }
}

impl Mechanism {
    /// Gravity vector g = (0, 0, +g) in the frame of docs/MODEL.md (z down), m/s².
    pub fn gravity_vector(&self) -> [f64; 3] {
        [0.0, 0.0, self.gravity]
    }

    /// Cosine of the swing limit: a pose is inside it when z / |p| ≥ this value.
    #[inline]
    pub fn swing_cos(&self) -> f64 {
        self.swing_limit_deg.to_radians().cos()
    }

    /// Σ c_i of a file's three anchors where it is not zero, m: the spring shares'
    /// correction (`physics::spring_shares`). `None` for the winch points on the base circle,
    /// whose sum is zero by symmetry (eq. 3), and for anchors whose sum is zero to within the
    /// rounding of adding three numbers (|Σ| ≤ 4ε Σ|c|: the winch points written out in f64,
    /// as examples/seed.toml does, sum to ~10⁻¹⁷ m, not 0).
    pub fn anchor_sum(&self) -> Option<[f64; 3]> {
        let a = self.anchors?;
        let s = [0, 1, 2].map(|k| a[0][k] + a[1][k] + a[2][k]);
        let rounding =
            |k: usize| 4.0 * f64::EPSILON * (a[0][k].abs() + a[1][k].abs() + a[2][k].abs());
        (0..3).any(|k| s[k].abs() > rounding(k)).then_some(s)
    }
}

/// How a robot's poses are analysed, chosen once per robot from its cables
/// ([`config::Cables::analysis`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Analysis {
    /// As many cables as the platform has degrees of freedom (three) and the spring leg: the
    /// tensions are unique, T = U⁻¹(m a ε − m g − F_k p̂), and everything has a closed form —
    /// tensions, their exact and sampled bounds, the capability, lines in k (docs/MODEL.md
    /// §4–7). The built-in three-group robot is this case with its anchors at the winch points.
    Square,
    /// More cables than degrees of freedom, or no leg: the tensions are not unique (or carry
    /// no spring), and the capability is hyperplane shifting over the zonotope of tensions in
    /// [f_min, f_max] (docs/MODEL.md §10; for three cables without a leg it is exact too).
    Zonotope,
}
