//! `summary.json` of a sweep, typed: what [`super::output::write`] builds, what `merge`
//! writes, and what `paper` reads (its report rows name these fields, not strings).

use super::rows::Row;
use crate::backend::BackendInfo;
use crate::physics::Vec3;
use serde::{Deserialize, Serialize};

/// One candidate as the summary lists it (its index is its row in `sweep.csv`). The square
/// case's unique tensions give T_min and T_max (absent for a redundant robot, whose tensions
/// are not unique); a redundant robot's rule measures the leg's peak push instead.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Candidate {
    pub index: usize,
    pub k: f64,
    pub ls: f64,
    pub task_height: f64,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub t_min: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub t_max: Option<f64>,
    /// The leg's largest push over the task, N (a redundant robot's rule measure).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub spring_force_max: Option<f64>,
    pub accel_min: f64,
    pub task_reachable: bool,
    pub feasible: bool,
    /// Where T_min, T_max and the least acceleration occur (absent or `null` when no point
    /// counts).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub t_min_at: Option<[f64; 3]>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub t_max_at: Option<[f64; 3]>,
    pub accel_min_at: Option<[f64; 3]>,
    /// The values of the design-space axes at this candidate (absent without axes).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub geometry: Option<Geometry>,
}

pub use super::space::Geometry;

impl Candidate {
    pub fn of(r: &Row, index: usize) -> Candidate {
        let at = |v: &Vec3| (!v.x.is_nan()).then_some([v.x, v.y, v.z]);
        Candidate {
            index,
            k: r.k,
            ls: r.ls,
            task_height: r.task_height,
            t_min: Some(r.t_min),
            t_max: Some(r.t_max),
            spring_force_max: None,
            accel_min: r.accel_min,
            task_reachable: r.task_reachable,
            feasible: r.feasible,
            t_min_at: at(&r.at[0]),
            t_max_at: at(&r.at[1]),
            accel_min_at: at(&r.at[2]),
            geometry: None,
        }
    }

    /// A redundant robot's row `r` (index `index` in `sweep.csv`).
    pub fn of_general(r: &super::rows::GeneralRow, index: usize) -> Candidate {
        let at = r.accel_min_at;
        Candidate {
            index,
            k: r.k,
            ls: r.ls,
            task_height: r.task_height,
            t_min: None,
            t_max: None,
            spring_force_max: Some(r.spring_force_max),
            accel_min: r.accel_min,
            task_reachable: r.n_points > 0 && r.n_reachable == r.n_points,
            feasible: r.feasible,
            t_min_at: None,
            t_max_at: None,
            accel_min_at: (!at[0].is_nan()).then_some(at),
            geometry: None,
        }
    }
}

/// How far the chosen design is inside each limit of its robot's rule.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum Margins {
    /// The square case: T_min ≥ f_min, T_max ≤ f_max (`null`: no f_max), the task height.
    Tensions {
        t_min_minus_fmin: f64,
        height_minus_min_height: f64,
        fmax_minus_t_max: Option<f64>,
    },
    /// A redundant robot: the least capability ≥ a, the task height.
    Capability {
        accel_min_minus_a: f64,
        height_minus_min_height: f64,
    },
}

/// The rule's optimum among the grid's candidates.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct GridOptimum {
    pub candidate: Candidate,
    pub margins: Margins,
}

/// The rule's optimum with k continuous: k_min of the L_s (of the grid) with the least T_max
/// (the square case) or the least peak spring force (a redundant robot).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ExactOptimum {
    pub k: f64,
    pub ls: f64,
    /// The infimum and supremum of the tensions over the task at k (the square case).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub t_min: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub t_max: Option<f64>,
    /// The leg's largest push over the task at k, N (a redundant robot's rule measure).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub spring_force_max: Option<f64>,
    /// The stiffness in [k_min, k_max] with the largest guaranteed capability at that L_s,
    /// and that capability (a redundant robot; `null`: it grows without bound, no f_max).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub best_capability: Option<BestCapability>,
    pub task_height: f64,
    /// `null` when no upper bound limits k.
    pub k_max: Option<f64>,
    /// Whether k_min itself is feasible and what binds it (the square case's curve records
    /// both).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub k_attained: Option<bool>,
    pub inside_requested_k_range: bool,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub binding: Option<String>,
    /// The values of the design-space axes at this optimum (absent without axes).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub geometry: Option<Geometry>,
}

/// A redundant robot's exact optimum: the k of the largest least capability and that value.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct BestCapability {
    pub k: Option<f64>,
    pub accel: Option<f64>,
}

/// Where the exact optimum k (with the feasible interval [k_min, k_max] of its L_s) stands
/// against the requested k values, in words for stderr, and whether no requested k works (a
/// warning, shown even with `--quiet`); None inside the range.
pub fn k_range_note(k_min: f64, k_max: f64, ks: &[f64]) -> Option<(bool, String)> {
    use crate::io::readable as r;
    let (lo, hi) = super::values::span(ks);
    let range = if lo == hi {
        format!("the requested k = {} N/m", r(lo))
    } else {
        format!("the requested k range {}–{} N/m", r(lo), r(hi))
    };
    if k_min > hi {
        Some((
            true,
            format!(
                "outside {range}: no spring in that range meets the requirements \
                    (the softest \
                    that does is {} N/m)",
                r(k_min)
            ),
        ))
    } else if k_max < lo {
        Some((
            true,
            format!(
                "outside {range}: no spring in that range meets the requirements \
                    (the stiffest \
                    that does is {} N/m)",
                r(k_max)
            ),
        ))
    } else if k_min < lo {
        Some((
            false,
            format!(
                "below {range}: its softest spring {} N/m also works, with a \
                    larger T_max",
                r(lo)
            ),
        ))
    } else {
        None
    }
}

/// The note of a summary when `n` of `total` sweep rows have no task point with defined
/// tensions (every task point singular): their `columns` and the positions are empty.
pub fn no_usable_point_note(n: usize, total: usize, columns: &str) -> Option<String> {
    (n > 0).then(|| {
        format!(
            "{NO_USABLE} {n} of {total} rows: every task point is singular \
                there (|p| = 0, on a \
                winch point or anchor, or the cables coplanar, e.g. on the base \
                plane z = 0), so {columns} and where they occur are empty in \
                sweep.csv"
        )
    })
}

const NO_USABLE: &str = "no task point has defined tensions in";

/// The summary notes a sweep also prints on stderr as warnings.
pub fn is_warning(note: &str) -> bool {
    note.starts_with("the grid optimum") || note.starts_with(NO_USABLE)
}

/// The note of a summary when the grid optimum k at L_s meets the rule at the task points but
/// not on the continuous task (both robots): `continuous` is that L_s's feasible k interval
/// on the continuous task and where k_min is attained (None: no k works there, `reason`).
pub fn off_continuous_note(
    (k, ls): (f64, f64),
    continuous: Option<(f64, f64, Option<[f64; 3]>)>,
    reason: &str,
) -> Option<String> {
    let r = crate::io::readable;
    let head = format!("the grid optimum k = {} N/m at L_s = {} m", r(k), r(ls));
    let Some((k_min, k_max, at)) = continuous else {
        return Some(format!(
            "{head} meets the rule at the task points, but no k works on the \
                continuous task: \
                {reason}"
        ));
    };
    let side = if k < k_min {
        format!("below the continuous k_min = {} N/m", r(k_min))
    } else if k > k_max {
        format!("above the continuous k_max = {} N/m", r(k_max))
    } else {
        return None;
    };
    let between = match at.filter(|_| k < k_min) {
        Some(p) => format!(
            " (at ({}, {}, {}) m, between the task points)",
            r(p[0]),
            r(p[1]),
            r(p[2])
        ),
        None => " (between the task points)".into(),
    };
    Some(format!(
        "{head} lies {side}: it is infeasible on the continuous task{between}"
    ))
}

/// An L_s of the design curve where no k works, and why.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CurveNote {
    /// The geometry of the point (absent without design-space axes).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub geometry: Option<Geometry>,
    pub ls: f64,
    pub reason: String,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct DesignCurveRecord {
    pub file: String,
    pub method: String,
    pub infeasible: Vec<CurveNote>,
}

/// The diagnosis at the candidate with the largest T_min when no candidate meets the rule.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct WhyAtLargest {
    pub candidate: Box<Candidate>,
    pub findings: Vec<crate::why::Finding>,
}

/// Why no candidate meets the rule: how many fail each constraint.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct NoFeasibleDesign {
    pub candidates: usize,
    pub task_not_reachable: usize,
    /// The square case's tension limits (`t_max_above_fmax` `null`: no f_max).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub t_min_below_fmin: Option<usize>,
    pub t_max_above_fmax: Option<usize>,
    /// A redundant robot: candidates whose task is reachable but whose least capability is
    /// below a.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub accel_below_a: Option<usize>,
    pub height_below_min: usize,
    pub feasible_but_too_low: usize,
    pub largest_t_min: Option<Candidate>,
    pub why_at_largest_t_min: Option<WhyAtLargest>,
}

/// The golden-section search over L_s along the exact curve (`--refine`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum LsSearch {
    Found {
        ls: f64,
        k: f64,
        t_min: f64,
        t_max: f64,
        task_height: f64,
        tolerance_m: f64,
        search_steps: usize,
        on_range_end: bool,
        constraint_boundary: Option<String>,
        binding: String,
    },
    Note {
        note: String,
    },
}

/// `--refine`: the grid optimum refined on a 9 × 9 local grid, and the L_s search.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum Refined {
    Found {
        grid: [usize; 2],
        k_range: [f64; 2],
        ls_range: [f64; 2],
        optimum: Box<Candidate>,
        exact_ls_continuous: LsSearch,
    },
    Note {
        note: String,
        exact_ls_continuous: LsSearch,
    },
}

/// `timings_s`: of a sweep run here, or of the shards a merge combined.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum SweepTimings {
    Run {
        method: super::Method,
        evaluate: f64,
        design_curve: f64,
        total: f64,
        candidate_positions_per_s: f64,
    },
    Merged {
        shards: usize,
        threads_per_shard: Vec<usize>,
    },
}

impl SweepTimings {
    /// The threads that computed the rows: this process's, or for a merge its shards' (the
    /// most any ran on).
    pub fn threads(&self) -> usize {
        match self {
            SweepTimings::Merged {
                threads_per_shard, ..
            } => threads_per_shard.iter().copied().max().unwrap_or(0),
            SweepTimings::Run { .. } => rayon::current_num_threads(),
        }
    }
}

/// `summary.json` of a sweep (or of a merge of its shards), one shape for every robot: the
/// square case's tensions, Pareto front and refinement, a redundant robot's peak spring force
/// and best capability, each present where the robot has it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SweepSummary {
    pub command: String,
    /// Which summary this is, and its version ([`crate::schema`]).
    #[serde(default)]
    pub schema: String,
    pub wsmap_version: String,
    /// The robot and its analysis, in words.
    #[serde(default)]
    pub model: String,
    pub inputs: super::inputs::SweepInputs,
    pub threads: usize,
    pub task: String,
    pub fingerprint: String,
    pub backend: Vec<BackendInfo>,
    pub timings_s: SweepTimings,
    pub rule: String,
    pub candidates: usize,
    pub feasible: usize,
    pub optimum: Option<GridOptimum>,
    pub optimum_exact: Option<ExactOptimum>,
    pub design_curve: DesignCurveRecord,
    pub no_feasible_design: Option<NoFeasibleDesign>,
    /// The square case's feasible candidates not dominated in (least T_max, largest task
    /// height); absent for a redundant robot (one objective).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub pareto_front: Option<Vec<Candidate>>,
    pub refined: Option<Refined>,
    pub plots: Vec<String>,
    pub notes: Vec<String>,
}
