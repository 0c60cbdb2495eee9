//! Per-candidate reductions over a masked set of poses: what a sweep needs without
//! candidates × poses values. CPU twin of `shaders/reduce.wgsl` (same tie rule: on equal
//! values the lower pose index wins, so results do not depend on how the work was split).

use crate::physics::lines::PointEval;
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

    /// Adds point `at` of a general robot's candidate (its [`PointEval`]: NaN capability for
    /// a singular point); t_min and t_max stay unset (a redundant robot's tensions are not
    /// unique). Twin of `shaders/cable_reduce.wgsl`.
    pub fn fold_point(mut self, at: u32, e: &PointEval) -> Self {
        self.n_masked += 1;
        if e.accel_max.is_nan() {
            self.n_singular += 1;
            return self;
        }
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

/// The feasible k of a task at one free length: the reduction of every masked pose's
/// [`crate::physics::PoseK`] — the largest lower end, the least upper end (each with the pose
/// where it occurs) and the first pose where no k works. CPU twin of
/// `shaders/k_bounds.wgsl`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct KBounds {
    pub lo: f64,
    pub lo_strict: bool,
    pub lo_at: u32,
    pub hi: f64,
    pub hi_strict: bool,
    pub hi_at: u32,
    /// The least index of a masked pose where no k works (`NO_INDEX`: none).
    pub never_at: u32,
    pub n_masked: u64,
}

impl Default for KBounds {
    /// k > 0: every spring, before any pose.
    fn default() -> Self {
        KBounds {
            lo: 0.0,
            lo_strict: true,
            lo_at: NO_INDEX,
            hi: f64::INFINITY,
            hi_strict: false,
            hi_at: NO_INDEX,
            never_at: NO_INDEX,
            n_masked: 0,
        }
    }
}

/// Which of two bounds binds: the tighter value; on equal values the strict one, then the
/// one already there before any pose (`NO_INDEX`: "k > 0", "no upper limit"), then the lower
/// pose index. The same choice as taking the poses' requirements one by one in pose order,
/// so the result does not depend on how the poses were split.
fn tighter(a: (f64, bool, u32), b: (f64, bool, u32), lower: bool) -> (f64, bool, u32) {
    let beyond = if lower { b.0 > a.0 } else { b.0 < a.0 };
    let take_b = beyond
        || (b.0 == a.0
            && if b.1 != a.1 {
                b.1
            } else {
                a.2 != NO_INDEX && (b.2 == NO_INDEX || b.2 < a.2)
            });
    if take_b {
        b
    } else {
        a
    }
}

impl KBounds {
    /// Adds pose `at`'s interval (a masked pose).
    pub fn fold(mut self, k: &crate::physics::PoseK, at: u32) -> Self {
        self.n_masked += 1;
        if k.never {
            self.never_at = self.never_at.min(at);
            return self;
        }
        (self.lo, self.lo_strict, self.lo_at) = tighter(
            (self.lo, self.lo_strict, self.lo_at),
            (k.lo, k.lo_strict, at),
            true,
        );
        (self.hi, self.hi_strict, self.hi_at) = tighter(
            (self.hi, self.hi_strict, self.hi_at),
            (k.hi, k.hi_strict, at),
            false,
        );
        self
    }

    /// Whether folding interval `k` (at any pose index) may change more than the count: no k
    /// works there, or an end at least as tight as the bound so far — an equal upper end only
    /// where a pose set the bound or the end is strict ([`tighter`]'s rule: most poses' upper
    /// end is +∞, non-strict, as the bound's before any pose). A cheap test before [`fold`]
    /// (`Self::fold`), never false where the fold would change a bound.
    #[inline]
    pub fn may_change(&self, k: &crate::physics::PoseK) -> bool {
        self.may_change_by(k.lo, (k.hi, k.hi_strict), k.never)
    }

    /// [`KBounds::may_change`] of an interval's lower end, upper end and its strictness, and
    /// whether no k works, without a branch (a loop over lanes runs it several at a time).
    #[inline(always)]
    pub fn may_change_by(&self, lo: f64, (hi, hi_strict): (f64, bool), never: bool) -> bool {
        let tighter_hi =
            (hi < self.hi) | ((hi == self.hi) & ((self.hi_at != NO_INDEX) | hi_strict));
        never | (lo >= self.lo) | tighter_hi
    }

    /// Combines the bounds of two disjoint pose sets.
    pub fn merge(self, b: Self) -> Self {
        let (lo, lo_strict, lo_at) = tighter(
            (self.lo, self.lo_strict, self.lo_at),
            (b.lo, b.lo_strict, b.lo_at),
            true,
        );
        let (hi, hi_strict, hi_at) = tighter(
            (self.hi, self.hi_strict, self.hi_at),
            (b.hi, b.hi_strict, b.hi_at),
            false,
        );
        KBounds {
            lo,
            lo_strict,
            lo_at,
            hi,
            hi_strict,
            hi_at,
            never_at: self.never_at.min(b.never_at),
            n_masked: self.n_masked + b.n_masked,
        }
    }

    /// No k works: a pose where none does, or bounds that cross.
    pub fn is_empty(&self) -> bool {
        self.never_at != NO_INDEX
            || self.lo > self.hi
            || (self.lo == self.hi && (self.lo_strict || self.hi_strict))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::physics::PoseK;
    use crate::testing::XorShift;

    /// A pose's interval from a few levels of each end, so that folds tie often.
    fn draw(rng: &mut XorShift) -> PoseK {
        PoseK {
            lo: [0.0, 1.0, 2.0, 3.0][rng.below(4) as usize],
            lo_strict: rng.below(2) == 0,
            hi: [3.0, 4.0, f64::INFINITY][rng.below(3) as usize],
            hi_strict: rng.below(2) == 0,
            never: rng.below(20) == 0,
        }
    }

    /// Folding the poses in order and merging folds of any split give the same bounds and
    /// the same indices, ties included (values drawn from a few levels so they tie often).
    #[test]
    fn k_bounds_do_not_depend_on_the_split() {
        let mut rng = XorShift::new(0x2545_F491_4F6C_DD1D);
        for _ in 0..200 {
            let poses: Vec<PoseK> = (0..40).map(|_| draw(&mut rng)).collect();
            let whole = poses
                .iter()
                .enumerate()
                .fold(KBounds::default(), |a, (j, k)| a.fold(k, j as u32));
            let cut = rng.below(41) as usize;
            let part = |r: std::ops::Range<usize>| {
                r.fold(KBounds::default(), |a, j| a.fold(&poses[j], j as u32))
            };
            assert_eq!(part(0..cut).merge(part(cut..40)), whole);
            assert_eq!(part(cut..40).merge(part(0..cut)), whole);
        }
    }

    /// Where `may_change` says no, folding the interval (at any index) changes only the
    /// count; and it says yes for some poses of every draw (the test tests something).
    #[test]
    fn may_change_is_false_only_where_a_fold_changes_nothing_but_the_count() {
        let mut rng = XorShift::new(0x9E37_79B9_7F4A_7C15);
        let (mut skipped, mut kept) = (0, 0);
        for _ in 0..500 {
            let mut kb = KBounds::default();
            for _ in 0..30 {
                let k = draw(&mut rng);
                let at = rng.below(40) as u32;
                let folded = kb.fold(&k, at);
                if kb.may_change(&k) {
                    kept += 1;
                } else {
                    skipped += 1;
                    let counted = KBounds {
                        n_masked: kb.n_masked + 1,
                        ..kb
                    };
                    assert_eq!(folded, counted, "{k:?} at {at} into {kb:?}");
                }
                kb = folded;
            }
        }
        assert!(
            skipped > 1000 && kept > 1000,
            "skipped {skipped}, kept {kept}"
        );
    }
}
