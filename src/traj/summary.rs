//! `summary.json` of a trajectory, typed ([`TrajSummary`] and its parts).

use super::*;

impl TrajInputs {
    /// The inputs of `plan` as its summary records them (with a leg, eq. 42's m_r note).
    pub(crate) fn of(plan: &TrajPlan) -> TrajInputs {
        let (t0, t1) = plan.path.span();
        let cables = &plan.cfg.cables;
        TrajInputs {
            config: plan.cfg.clone(),
            path: plan.path_text.clone(),
            span_s: [t0, t1],
            dt: plan.dt,
            fd_dt: plan.fd_dt,
            leg_mass: plan.leg_mass,
            timing: plan.timing,
            leg_mass_note: if cables.has_leg() {
                "eq. (42) as printed: inertia m + m_r/l (mixes kg and kg/m; eq. 29 has m + \
                    m_r/l²), weight m + m_r/2; default m_r = 0"
                    .into()
            } else {
                "no leg: inertia and weight m".into()
            },
        }
    }
}

impl ForwardCheck {
    /// The check's record: `integrator` described, its stretches, the resynchronisations.
    pub(crate) fn new(integrator: &str, stretches: Vec<Stretch>, velocity_jumps: Vec<f64>) -> Self {
        ForwardCheck {
            integrator: integrator.into(),
            tolerance_m: FD_TOLERANCE,
            tolerance_deg: stretches
                .iter()
                .any(|s| s.max_angle_error_deg.is_some())
                .then_some(FD_ANGLE_TOLERANCE_DEG),
            smooth_stretches_within_tolerance: stretches.iter().all(|s| s.within_tolerance),
            stretches,
            resynchronised_at_velocity_jumps: velocity_jumps,
        }
    }
}

/// The lines every trajectory prints after its first: each discontinuity, the first limit
/// violation, and a forward check that left the path.
pub(crate) fn report_tail<'a>(
    log: &crate::ui::Log,
    jumps: impl Iterator<Item = (f64, &'a str)>,
    first_violation: Option<&Violation>,
    fd: &ForwardCheck,
) {
    for (t, meaning) in jumps {
        log.info(format!("discontinuity at t = {t} s: {meaning}"));
    }
    if let Some(f) = first_violation {
        log.warn(format!(
            "first limit violation at t = {} s: {}",
            f.t, f.what
        ));
    }
    if !fd.smooth_stretches_within_tolerance {
        log.warn(format!(
            "forward dynamics left the trajectory by more than {FD_TOLERANCE} m on \
            a smooth stretch"
        ));
    }
}

/// A value and when it occurs.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct AtTime {
    pub value: f64,
    pub t: f64,
}

/// The least margin to a limit along the path, and when.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Margin {
    pub margin: f64,
    pub t: f64,
}

/// The first sample that breaks a limit.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Violation {
    pub t: f64,
    pub at: [f64; 3],
    pub what: String,
}

/// The limits along a path: the first sample that breaks one, the least margins (`null`
/// where the robot has no such limit: no f_max, no leg).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Limits {
    pub first_violation: Option<Violation>,
    /// A cable robot's least acceleration margin (how far inside the zonotope the wrench
    /// stays), m/s².
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub worst_accel_margin: Option<Margin>,
    pub worst_margin_fmin: Option<Margin>,
    pub worst_margin_fmax: Option<Margin>,
    pub worst_margin_leg_min: Option<Margin>,
    pub worst_margin_leg_max: Option<Margin>,
    pub worst_margin_swing_deg: Option<Margin>,
    pub samples_outside_workspace: usize,
    /// A cable robot's samples whose tensions break [f_min, f_max] inside the workspace.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub samples_outside_bounds: Option<usize>,
}

/// How many samples' tensions each route found (a cable robot's least-norm distribution,
/// `physics::distribution`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct FoundCounts {
    pub previous_active_set: usize,
    pub qp_polished: usize,
    pub qp_unpolished: usize,
    /// Least-norm without bounds (a cable would push).
    pub unbounded: usize,
    /// Singular poses.
    pub none: usize,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TrajInputs {
    pub config: crate::model::Config,
    pub path: String,
    pub span_s: [f64; 2],
    pub dt: f64,
    pub fd_dt: f64,
    pub leg_mass: f64,
    #[serde(flatten)]
    pub timing: Timing,
    pub leg_mass_note: String,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TrajBackends {
    pub dynamics: String,
    pub workspace_slices: crate::backend::BackendInfo,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ForwardCheck {
    pub integrator: String,
    pub tolerance_m: f64,
    /// A rigid platform's orientation tolerance, degrees.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tolerance_deg: Option<f64>,
    pub stretches: Vec<Stretch>,
    pub smooth_stretches_within_tolerance: bool,
    pub resynchronised_at_velocity_jumps: Vec<f64>,
}

/// The group lengths at one waypoint (Table 2, Fig. 13 for the door path).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct WaypointLength {
    pub point: String,
    pub at: [f64; 3],
    pub rho: [f64; 3],
}

/// `summary.json` of a trajectory.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TrajSummary {
    pub command: String,
    /// Which summary this is, and its version ([`crate::schema`]).
    #[serde(default)]
    pub schema: String,
    pub wsmap_version: String,
    pub threads: usize,
    /// The robot and its dynamics, in words.
    #[serde(default)]
    pub model: String,
    /// How the tensions are found.
    #[serde(default)]
    pub tension_method: String,
    pub inputs: TrajInputs,
    pub samples: usize,
    pub backend: TrajBackends,
    /// A cable robot's: how many samples' tensions each route found.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tensions_found: Option<FoundCounts>,
    pub jumps: Vec<Jump>,
    pub limits: Limits,
    pub peak_tension: Option<AtTime>,
    pub least_tension: Option<AtTime>,
    pub forward_dynamics: ForwardCheck,
    pub waypoint_lengths: Option<Vec<WaypointLength>>,
    pub files: Vec<String>,
}
