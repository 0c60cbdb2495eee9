//! Sweep rows from the per-position lines in k (docs/MODEL.md §7; see [`super::design`]): at one
//! L_s every group's T_lo, T_hi and capability term is a line in k, so over the task
//! T_min(k) is the lower envelope of lines, T_max(k) the upper envelope and accel_min(k) the
//! lower envelope of the capability lines, and the counts of reachable and feasible points are
//! counts of intervals containing k. One L_s with P task points and K values of k costs
//! O(P log P + K log P) instead of the brute force's O(P · K).
//!
//! The envelope only chooses *which* pose is extreme at each k; its value is then computed by
//! the brute force's own formula at that pose (`physics::candidate_tensions`), so values agree
//! with the brute force to the last bit whenever the same pose is chosen, and to rounding on
//! near-ties. Where a quantity is not a line (a capability term whose rate is 0: ±∞ by the
//! sign of the margin, possible with sampled direction sets) the L_s falls back to the brute
//! force. Test: tests/design.rs holds both equal on random grids.

use super::design::{group_constraints, rest_constraint, KInterval};
use super::rows::Row;
use super::task::TaskPoses;
use super::SweepPlan;
use crate::backend::reduce::{CandidateReduction, NO_INDEX};
use crate::model::Design;
use crate::physics::block::for_each_pose;
use crate::physics::{
    candidate_tensions, classify, in_spring_range, spring_extension, spring_force, PoseK,
    PoseTerms, RobotTerms, Vec3,
};

/// A line v(k) = slope k + icpt of pose `at` (its index in the task's poses).
#[derive(Clone, Copy, Debug)]
struct Line {
    slope: f64,
    icpt: f64,
    at: u32,
}

/// The lines of one lower envelope (min over lines) over the k range [a, b], collected with the
/// least lines at a, at b and at the middle (the judges of the pruning in [`Envelope::at`]).
/// A line at or above a judge at both ends of the range (ties: a higher pose index) is never
/// the least one there, now or once more lines came: it is not kept at all. Lines come in
/// ascending pose order ([`LsLines::add`]).
struct Envelope {
    lines: Vec<Line>,
    ends: [f64; 3],
    /// The least value at each end so far (+∞ before the first line) and its line.
    least: [f64; 3],
    judges: [Option<Line>; 3],
    /// Each judge's values at a and at b, and its pose.
    judged: [(f64, f64, u32); 3],
}

impl Envelope {
    fn new(ks: &[f64], capacity: usize) -> Envelope {
        let (a, b) = match ks {
            [] => (0.0, 0.0),
            [a, .., b] => (*a, *b),
            [a] => (*a, *a),
        };
        Envelope {
            lines: Vec::with_capacity(capacity),
            ends: [a, b, 0.5 * a + 0.5 * b],
            least: [f64::INFINITY; 3],
            judges: [None; 3],
            judged: [(f64::INFINITY, f64::INFINITY, u32::MAX); 3],
        }
    }

    /// Adds a line (finite: singular poses have none), keeping the least at each judge's k
    /// (ties: the lower pose index, which came first); a line a judge dominates is dropped.
    #[inline(always)]
    fn push(&mut self, slope: f64, icpt: f64, at: u32) {
        let l = Line { slope, icpt, at };
        let v = self.ends.map(|k| slope * k + icpt);
        // Most lines are above every judge (no judge changes) and dominated by one of them.
        if !(v[0] >= self.least[0] && v[1] >= self.least[1] && v[2] >= self.least[2]) {
            for n in 0..3 {
                // Poses come in ascending order: a tie keeps the earlier judge.
                if v[n] < self.least[n] {
                    self.least[n] = v[n];
                    self.judges[n] = Some(l);
                    self.judged[n] = (v[0], v[1], at);
                }
            }
        }
        let dominated = self
            .judged
            .iter()
            .any(|&(ja, jb, j)| v[0] >= ja && v[1] >= jb && (v[0] > ja || v[1] > jb || at > j));
        if !dominated {
            self.lines.push(l);
        }
    }

    /// The pose of the least line at each of the ascending `ks` (the k range of [`Envelope::new`]).
    fn at(self, ks: &[f64]) -> Vec<u32> {
        let Envelope {
            mut lines, judges, ..
        } = self;
        if lines.is_empty() || ks.is_empty() {
            return vec![NO_INDEX; ks.len()];
        }
        lower_envelope(&mut lines, judges.map(|j| j.expect("a line")), ks)
    }
}

/// The lower envelope of `lines` (min over lines), queried at ascending `ks`: the pose of the
/// least line at each k (ties: the lower pose index). `judges`: the least lines at the two ends
/// of the range and at its middle.
fn lower_envelope(lines: &mut Vec<Line>, judges: [Line; 3], ks: &[f64]) -> Vec<u32> {
    // Prune before sorting: a line at or above another one at both ends of the queried range
    // is at or above it everywhere between (both are lines), so it is never the least one.
    // Test each line against the least lines at the two ends and at the middle: on a task most
    // lines fall away, and the sort below sees only the few that can matter.
    let (a, b) = (ks[0], ks[ks.len() - 1]);
    let value = |l: &Line, k: f64| l.slope * k + l.icpt;
    let ends = judges.map(|j| (value(&j, a), value(&j, b), j.at));
    let dominated = |l: &Line| {
        let (la, lb) = (value(l, a), value(l, b));
        ends.iter()
            .any(|&(ja, jb, at)| la >= ja && lb >= jb && (la > ja || lb > jb || l.at > at))
    };
    lines.retain(|l| !dominated(l));
    // Slopes descending (the least line at small k has the largest slope), then intercepts
    // ascending, then pose index ascending.
    lines.sort_unstable_by(|a, b| {
        b.slope
            .total_cmp(&a.slope)
            .then(a.icpt.total_cmp(&b.icpt))
            .then(a.at.cmp(&b.at))
    });
    // Keeps the first of equal slopes: the least intercept, the lowest index.
    lines.dedup_by(|b, a| a.slope == b.slope);
    // `b` is useless between `a` and `c` when c overtakes a no later than b does.
    let useless = |a: &Line, b: &Line, c: &Line| {
        (c.icpt - a.icpt) * (a.slope - b.slope) <= (b.icpt - a.icpt) * (a.slope - c.slope)
    };
    let mut hull: Vec<Line> = Vec::with_capacity(lines.len());
    for &l in lines.iter() {
        while hull.len() >= 2 && useless(&hull[hull.len() - 2], &hull[hull.len() - 1], &l) {
            hull.pop();
        }
        hull.push(l);
    }
    let mut i = 0;
    ks.iter()
        .map(|&k| {
            while i + 1 < hull.len() && value(&hull[i + 1], k) <= value(&hull[i], k) {
                i += 1;
            }
            hull[i].at
        })
        .collect()
}

/// Where a value falls among ascending k values: by their spacing when they are evenly
/// spaced (a `linspace` range: the index computed, then corrected by a step or two against
/// the values themselves), else by binary search. The same index as `partition_point` either
/// way.
struct Search {
    ks: Vec<f64>,
    /// k₀ and the spacing, for evenly spaced values.
    even: Option<(f64, f64)>,
}

impl Search {
    fn of(ks: &[f64]) -> Search {
        let even = match ks {
            [a, .., b] if b > a => {
                let step = (b - a) / (ks.len() - 1) as f64;
                let close = ks
                    .iter()
                    .enumerate()
                    .all(|(i, &k)| (k - (a + step * i as f64)).abs() <= 0.25 * step);
                close.then_some((*a, step))
            }
            _ => None,
        };
        Search {
            ks: ks.to_vec(),
            even,
        }
    }

    /// The first index whose value fails `before` (`before` true on a prefix: k below or at
    /// `v`), as `partition_point(before)`.
    #[inline]
    fn first(&self, v: f64, before: impl Fn(f64) -> bool) -> usize {
        let ks = &self.ks;
        let Some((k0, step)) = self.even else {
            return ks.partition_point(|&k| before(k));
        };
        // Any start gives the same index (the steps below correct it); truncating a
        // non-negative guess is its floor.
        let guess = (v - k0) / step + 1.0;
        let mut i = if guess.is_nan() {
            0
        } else {
            guess.clamp(0.0, ks.len() as f64) as usize
        };
        while i > 0 && !before(ks[i - 1]) {
            i -= 1;
        }
        while i < ks.len() && before(ks[i]) {
            i += 1;
        }
        i
    }
}

/// How many of the poses' k intervals contain each of the ascending k values: each interval
/// adds one over the run of k values it contains (two searches), summed once over the runs'
/// ends ([`Counter::counts`]). An interval's ends are computed ((f − β)/α), and a pose's
/// tensions at a k value on an end round either way: a k within 10⁻⁹ of an end is decided by
/// the brute force's own test (`exact`), so the counts equal the brute force's there too.
struct Counter {
    search: Search,
    steps: Vec<i64>,
    /// The least and the largest k value.
    first: f64,
    last: f64,
}

impl Counter {
    const TOL: f64 = 1e-9;

    fn new(ks: &[f64]) -> Counter {
        let (first, last) = match ks {
            [] => (f64::NAN, f64::NAN),
            [a, .., b] => (*a, *b),
            [a] => (*a, *a),
        };
        Counter {
            search: Search::of(ks),
            steps: vec![0; ks.len() + 1],
            first,
            last,
        }
    }

    /// Counts interval `e` of one pose; `exact(k)`: the brute force's test of that pose at k.
    #[inline]
    fn add(&mut self, e: KInterval, exact: impl Fn(f64) -> bool) {
        let (first, last, tol) = (self.first, self.last, Self::TOL);
        // Most intervals hold every k value or none, away from their ends: no search for those
        // (the k values are positive).
        if e.lo > last * (1.0 + tol) || e.hi < first * (1.0 - tol) || e.lo > e.hi {
            return;
        }
        if e.lo < first * (1.0 - tol) && e.hi > last * (1.0 + tol) {
            self.steps[0] += 1;
            return;
        }
        let (ks, search) = (&self.search.ks, &self.search);
        // The first k past the lower end (lo < k open, lo ≤ k closed) and the first past the
        // upper end (hi ≤ k open, hi < k closed).
        let from = match e.lo_strict {
            true => search.first(e.lo, |k| k <= e.lo),
            false => search.first(e.lo, |k| k < e.lo),
        };
        let to = match e.hi_strict {
            true => search.first(e.hi, |k| k < e.hi),
            false => search.first(e.hi, |k| k <= e.hi),
        };
        if from < to {
            self.steps[from] += 1;
            self.steps[to] -= 1;
        }
        // The k values beside each end, decided by the brute force's test where they are on it.
        let near = |k: f64, end: f64| (k - end).abs() <= tol * k.abs().max(end.abs());
        let beside = [
            (from.wrapping_sub(1), e.lo),
            (from, e.lo),
            (to.wrapping_sub(1), e.hi),
            (to, e.hi),
        ];
        for (n, &(i, end)) in beside.iter().enumerate() {
            if i >= ks.len() || !near(ks[i], end) || beside[..n].iter().any(|b| b.0 == i) {
                continue;
            }
            let counted = from <= i && i < to;
            let truth = exact(ks[i]);
            if truth != counted {
                let d = if truth { 1 } else { -1 };
                self.steps[i] += d;
                self.steps[i + 1] -= d;
            }
        }
    }

    /// The count at each k value, ascending.
    fn counts(&self) -> Vec<u64> {
        let mut live = 0i64;
        self.steps[..self.search.ks.len()]
            .iter()
            .map(|&d| {
                live += d;
                live as u64
            })
            .collect()
    }
}

/// The rows of one L_s from its task points' lines, gathered one pose at a time in task order
/// ([`LsLines::add`]), then read at every k ([`LsLines::rows`]).
pub struct LsLines<'a> {
    plan: &'a SweepPlan,
    ls: f64,
    /// The plan's k values ascending, and each one's place in the plan's order.
    sorted: Vec<f64>,
    order: Vec<usize>,
    t_lo: Envelope,
    t_hi_neg: Envelope,
    cap: Envelope,
    reach: Counter,
    feas: Counter,
    n_masked: u64,
    n_singular: u64,
    /// A capability term is not a line in k (its rate is 0): the brute force's L_s.
    nonlinear: bool,
}

impl<'a> LsLines<'a> {
    pub fn new(plan: &'a SweepPlan, ls: f64) -> LsLines<'a> {
        let ks = &plan.ks;
        let mut order: Vec<usize> = (0..ks.len()).collect();
        order.sort_by(|&x, &y| ks[x].total_cmp(&ks[y]));
        let sorted: Vec<f64> = order.iter().map(|&i| ks[i]).collect();
        LsLines {
            plan,
            ls,
            t_lo: Envelope::new(&sorted, 256),
            t_hi_neg: Envelope::new(&sorted, 256),
            cap: Envelope::new(&sorted, 256),
            reach: Counter::new(&sorted),
            feas: Counter::new(&sorted),
            sorted,
            order,
            n_masked: 0,
            n_singular: 0,
            nonlinear: false,
        }
    }

    /// Adds task pose `at` (poses in ascending order, masked ones only): its terms `t`, its
    /// [`pose_k`](crate::physics::pose_k) `pk` (the feasible k interval the curve folds too)
    /// and `rest`, the same of its rest requirements alone
    /// ([`pose_k_and_rest`](crate::physics::pose_k_and_rest)).
    #[inline]
    pub fn add(&mut self, at: u32, t: &PoseTerms, (pk, rest): &(PoseK, PoseK)) {
        self.n_masked += 1;
        if t.singular.is_some() {
            self.n_singular += 1;
            return;
        }
        if self.nonlinear {
            return;
        }
        let (mech, req) = (&self.plan.cfg.mechanism, &self.plan.cfg.requirements);
        let (a, fmin) = (req.accel.value, req.fmin);
        let fmax = req.fmax.unwrap_or(f64::INFINITY);
        let ls = self.ls;
        let unit = Design { k: 1.0, ls };
        // The brute force's spring force per unit k (not clamped at the free length).
        let ext = spring_force(mech, &unit, t.leg);
        let geom_ok = in_spring_range(mech, &unit, t.leg) && t.swing_ok;
        for i in 0..3 {
            let alpha = ext * t.share[i];
            let rest = -t.weight[i];
            self.t_lo.push(alpha, rest + a * t.lo[i], at);
            self.t_hi_neg.push(-alpha, -(rest + a * t.hi[i]), at);
            if t.inv_lo[i] == 0.0 || (req.fmax.is_some() && t.inv_hi[i] == 0.0) {
                self.nonlinear = true;
                return;
            }
            self.cap
                .push(alpha * t.inv_lo[i], (rest - fmin) * t.inv_lo[i], at);
            if req.fmax.is_some() {
                self.cap
                    .push(-alpha * t.inv_hi[i], (fmax - rest) * t.inv_hi[i], at);
            }
        }
        // Reachable: T⁰ > 0 for every group; feasible: every requirement. `pose_k`'s intervals
        // are these intersections where its spring extension is this one (everywhere but
        // within 10⁻¹² of the free length, where it is clamped to 0); there, intersect again.
        let (r, f) = if spring_extension(mech, ls, t.leg) == ext {
            (KInterval::of(rest), KInterval::of(pk))
        } else {
            let start = match geom_ok {
                true => KInterval::positive(),
                false => KInterval::empty(),
            };
            let (mut r, mut f) = (start, start);
            for i in 0..3 {
                let alpha = ext * t.share[i];
                r.and(&rest_constraint(alpha, t.weight[i]));
                for c in
                    group_constraints(alpha, t.weight[i], (t.lo[i], t.hi[i]), a, fmin, req.fmax)
                {
                    f.and(&c);
                }
            }
            (r, f)
        };
        // The brute force's flags of this pose at k (for k values on an interval's end).
        let flags = |k: f64| {
            let fk = spring_force(mech, &Design { k, ls }, t.leg);
            let c = candidate_tensions::<true>(
                fk, t.share, t.weight, t.lo, t.hi, t.inv_lo, t.inv_hi, a, fmin, fmax,
            );
            let (r, _, f) = classify(
                in_spring_range(mech, &unit, t.leg),
                t.swing_ok,
                &c,
                fmin,
                fmax,
            );
            (r, f)
        };
        self.reach.add(r, |k| flags(k).0);
        self.feas.add(f, |k| flags(k).1);
    }

    /// The rows (in the plan's k order) over the task `poses` (those [`LsLines::add`] saw), or
    /// `None` when a term is not linear in k (use the brute force then).
    pub fn rows(self, poses: &crate::backend::Poses, height: f64) -> Option<Vec<Row>> {
        if self.nonlinear {
            return None;
        }
        let (plan, ls, sorted) = (self.plan, self.ls, &self.sorted);
        let (mech, req) = (&plan.cfg.mechanism, &plan.cfg.requirements);
        let (a, fmin) = (req.accel.value, req.fmin);
        let fmax = req.fmax.unwrap_or(f64::INFINITY);
        let (at_min, at_max, at_cap) = (
            self.t_lo.at(sorted),
            self.t_hi_neg.at(sorted),
            self.cap.at(sorted),
        );
        let (n_reach, n_feas) = (self.reach.counts(), self.feas.counts());
        // The brute force's values at the chosen poses (their terms again: the same bits).
        let robot = RobotTerms::of(mech);
        let eval = |j: u32, k: f64| {
            let t = robot.at(&plan.dirs, &poses.point(j as usize));
            let fk = spring_force(mech, &Design { k, ls }, t.leg);
            candidate_tensions::<true>(
                fk, t.share, t.weight, t.lo, t.hi, t.inv_lo, t.inv_hi, a, fmin, fmax,
            )
        };
        let point = |j: u32| {
            if j == NO_INDEX {
                Vec3::repeat(f64::NAN)
            } else {
                poses.point(j as usize)
            }
        };
        let mut rows: Vec<Option<Row>> = vec![None; sorted.len()];
        for (s, &i) in self.order.iter().enumerate() {
            let k = plan.ks[i];
            let mut red = CandidateReduction {
                n_masked: self.n_masked,
                n_singular: self.n_singular,
                n_reachable: n_reach[s],
                n_feasible: n_feas[s],
                ..Default::default()
            };
            if at_min[s] != NO_INDEX {
                (red.t_min, red.t_min_at) = (eval(at_min[s], k).t_min, at_min[s]);
                (red.t_max, red.t_max_at) = (eval(at_max[s], k).t_max, at_max[s]);
                // With fmax = +∞ the upper terms are +∞ and change no minimum: the same value as
                // the brute force's f_max-free loop.
                (red.accel_min, red.accel_min_at) = (eval(at_cap[s], k).accel_max, at_cap[s]);
            }
            let at = [
                point(red.t_min_at),
                point(red.t_max_at),
                point(red.accel_min_at),
            ];
            rows[i] = Some(Row::new(&Design { k, ls }, height, &red, req, at));
        }
        Some(
            rows.into_iter()
                .map(|r| r.expect("every k has a row"))
                .collect(),
        )
    }
}

/// The rows of the candidates with free length `ls` and every k of the plan (in the plan's
/// order) over `task` (the task at this L_s, every point of which counts), or `None` when a
/// term is not linear in k (use the brute force then).
pub fn rows_for_ls(plan: &SweepPlan, ls: f64, task: &TaskPoses, height: f64) -> Option<Vec<Row>> {
    let (mech, req) = (&plan.cfg.mechanism, &plan.cfg.requirements);
    let mut lines = LsLines::new(plan, ls);
    let robot = RobotTerms::of(mech);
    for_each_pose(&robot, &plan.dirs, (mech, ls, req), &task.0, |j, t, k| {
        lines.add(j as u32, t, k)
    });
    lines.rows(&task.as_poses(), height)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The spacing's index is `partition_point`'s, for values on, beside and between the k
    /// values of even ranges (17-digit linspace points), uneven lists and one value.
    #[test]
    fn search_by_spacing_is_partition_point() {
        let linspace = |a: f64, b: f64, n: usize| -> Vec<f64> {
            (0..n)
                .map(|i| a + (b - a) * i as f64 / (n - 1) as f64)
                .collect()
        };
        let lists = [
            linspace(200.0, 6000.0, 64),
            linspace(0.3, 1.5, 7),
            vec![200.0, 300.0, 1000.0, 1001.0, 6000.0],
            vec![42.0],
            vec![1.0, 1.0, 2.0],
        ];
        for ks in &lists {
            let s = Search::of(ks);
            let mut probes: Vec<f64> = vec![f64::NEG_INFINITY, f64::INFINITY, f64::NAN, 0.0];
            for &k in ks.iter() {
                probes.extend([k, k.next_up(), k.next_down(), k * (1.0 + 1e-9), k + 17.3]);
            }
            for v in probes {
                for strict in [false, true] {
                    let before = |k: f64| if strict { k <= v } else { k < v };
                    assert_eq!(
                        s.first(v, before),
                        ks.partition_point(|&k| before(k)),
                        "{ks:?} at {v} (strict {strict})"
                    );
                }
            }
        }
    }
}
