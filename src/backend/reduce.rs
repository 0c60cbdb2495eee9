//! Per-candidate reductions over a masked set of poses: what a sweep needs without
//! candidates × poses values. CPU twin of `shaders/reduce.wgsl` (same tie rule: on equal
//! values the lower pose index wins, so results do not depend on how the work was split).

use crate::physics::PoseEval;
use serde::Serialize;

/// Marker for "no pose" (e.g. no masked non-singular pose), as `NO_INDEX` in WGSL.
pub const NO_INDEX: u32 = u32::MAX;

/// Extremes and counts for one candidate over the masked poses.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct CandidateReduction {
    /// Least t_min over masked non-singular poses, N, and the pose index where it occurs.
    pub t_min: f64,
    pub t_min_at: u32,
    /// Largest t_max, N, and where.
    pub t_max: f64,
    pub t_max_at: u32,
    /// Least accel_max, m/s², and where.
    pub accel_min: f64,
    pub accel_min_at: u32,
    /// Masked poses, and how many of them are reachable, feasible, singular.
    pub n_masked: u64,
    pub n_reachable: u64,
    pub n_feasible: u64,
    pub n_singular: u64,
}

impl Default for CandidateReduction {
    fn default() -> Self {
        CandidateReduction {
            t_min: f64::INFINITY,
            t_min_at: NO_INDEX,
            t_max: f64::NEG_INFINITY,
            t_max_at: NO_INDEX,
            accel_min: f64::INFINITY,
            accel_min_at: NO_INDEX,
            n_masked: 0,
            n_reachable: 0,
            n_feasible: 0,
            n_singular: 0,
        }
    }
}

/// `b` replaces `a` when strictly better, or equal with a lower index.
fn better(a: (f64, u32), b: (f64, u32), less: bool) -> (f64, u32) {
    let wins = if less { b.0 < a.0 } else { b.0 > a.0 };
    if wins || (b.0 == a.0 && b.1 < a.1) {
        b
    } else {
        a
    }
}

impl CandidateReduction {
    /// Adds pose `at` (its evaluation `e`); poses outside the mask are skipped.
    pub fn fold(mut self, at: u32, masked: bool, e: &PoseEval) -> Self {
        if !masked {
            return self;
        }
        self.n_masked += 1;
        if e.singular.is_some() {
            self.n_singular += 1;
            return self;
        }
        (self.t_min, self.t_min_at) = better((self.t_min, self.t_min_at), (e.t_min, at), true);
        (self.t_max, self.t_max_at) = better((self.t_max, self.t_max_at), (e.t_max, at), false);
        (self.accel_min, self.accel_min_at) =
            better((self.accel_min, self.accel_min_at), (e.accel_max, at), true);
        self.n_reachable += u64::from(e.reachable);
        self.n_feasible += u64::from(e.feasible);
        self
    }

    /// Combines two reductions of disjoint pose sets (the GPU's partials are merged with it).
    pub fn merge(self, b: Self) -> Self {
        let (t_min, t_min_at) = better((self.t_min, self.t_min_at), (b.t_min, b.t_min_at), true);
        let (t_max, t_max_at) = better((self.t_max, self.t_max_at), (b.t_max, b.t_max_at), false);
        let (accel_min, accel_min_at) = better(
            (self.accel_min, self.accel_min_at),
            (b.accel_min, b.accel_min_at),
            true,
        );
        CandidateReduction {
            t_min,
            t_min_at,
            t_max,
            t_max_at,
            accel_min,
            accel_min_at,
            n_masked: self.n_masked + b.n_masked,
            n_reachable: self.n_reachable + b.n_reachable,
            n_feasible: self.n_feasible + b.n_feasible,
            n_singular: self.n_singular + b.n_singular,
        }
    }

    /// Every masked pose is reachable (and there is at least one).
    pub fn all_reachable(&self) -> bool {
        self.n_masked > 0 && self.n_reachable == self.n_masked
    }

    /// Every masked pose is feasible (and there is at least one).
    pub fn all_feasible(&self) -> bool {
        self.n_masked > 0 && self.n_feasible == self.n_masked
    }
}
