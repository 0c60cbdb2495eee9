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

use super::design::{group_constraints, KInterval, Requirement};
use super::output::Row;
use super::SweepPlan;
use crate::backend::reduce::{CandidateReduction, NO_INDEX};
use crate::model::Design;
use crate::physics::{
    candidate_tensions, in_spring_range, pose_terms, spring_force, winch_points, PoseTerms, Vec3,
};

/// A line v(k) = slope k + icpt of pose `at` (its index in the task's poses).
#[derive(Clone, Copy, Debug)]
struct Line {
    slope: f64,
    icpt: f64,
    at: u32,
}

/// The lower envelope of `lines` (min over lines), queried at ascending `ks`: the pose of the
/// least line at each k (ties: the lower pose index).
fn lower_envelope(mut lines: Vec<Line>, ks: &[f64]) -> Vec<u32> {
    if lines.is_empty() || ks.is_empty() {
        return vec![NO_INDEX; ks.len()];
    }
    // Prune before sorting: a line at or above another one at both ends of the queried range
    // is at or above it everywhere between (both are lines), so it is never the least one.
    // Test each line against the least lines at the two ends and at the middle: on a task most
    // lines fall away, and the sort below sees only the few that can matter.
    let (a, b) = (ks[0], ks[ks.len() - 1]);
    let value = |l: &Line, k: f64| l.slope * k + l.icpt;
    let least_at = |k: f64| {
        *lines
            .iter()
            .min_by(|x, y| value(x, k).total_cmp(&value(y, k)).then(x.at.cmp(&y.at)))
            .expect("lines is not empty")
    };
    let judges = [least_at(a), least_at(b), least_at(0.5 * a + 0.5 * b)];
    let dominated = |l: &Line| {
        judges.iter().any(|j| {
            let (la, lb, ja, jb) = (value(l, a), value(l, b), value(j, a), value(j, b));
            la >= ja && lb >= jb && (la > ja || lb > jb || l.at > j.at)
        })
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
    lines.dedup_by(|b, a| a.slope == b.slope); // keeps the first: least intercept, lowest index
                                               // `b` is useless between `a` and `c` when c overtakes a no later than b does.
    let useless = |a: &Line, b: &Line, c: &Line| {
        (c.icpt - a.icpt) * (a.slope - b.slope) <= (b.icpt - a.icpt) * (a.slope - c.slope)
    };
    let mut hull: Vec<Line> = Vec::with_capacity(lines.len());
    for l in lines {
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

/// How many intervals contain each of the ascending `ks`.
fn count(intervals: &[KInterval], ks: &[f64]) -> Vec<u64> {
    let live: Vec<&KInterval> = intervals.iter().filter(|e| !e.is_empty()).collect();
    let mut lo_open: Vec<f64> = live.iter().filter(|e| e.lo_strict).map(|e| e.lo).collect();
    let mut lo_closed: Vec<f64> = live.iter().filter(|e| !e.lo_strict).map(|e| e.lo).collect();
    let mut hi_open: Vec<f64> = live.iter().filter(|e| e.hi_strict).map(|e| e.hi).collect();
    let mut hi_closed: Vec<f64> = live.iter().filter(|e| !e.hi_strict).map(|e| e.hi).collect();
    for v in [&mut lo_open, &mut lo_closed, &mut hi_open, &mut hi_closed] {
        v.sort_unstable_by(f64::total_cmp);
    }
    let below = |v: &[f64], k: f64| v.partition_point(|&x| x < k) as u64;
    let at_most = |v: &[f64], k: f64| v.partition_point(|&x| x <= k) as u64;
    ks.iter()
        .map(|&k| {
            // Lower end met: lo < k (open) or lo ≤ k (closed). Upper end broken: hi ≤ k (open)
            // or hi < k (closed); a broken upper end implies a met lower end (lo ≤ hi).
            let met = below(&lo_open, k) + at_most(&lo_closed, k);
            let broken = at_most(&hi_open, k) + below(&hi_closed, k);
            met - broken
        })
        .collect()
}

/// Rows of the candidates with free length `ls` and the given `ks` (in the plan's order) over
/// `poses` (the task at this L_s), or `None` when a term is not linear in k (use the brute
/// force then).
///
/// Long on purpose: the lines, their envelopes and the interval counts share the per-position
/// terms of this L_s; split, each stage would recompute or pass them all along.
pub fn rows_for_ls(
    plan: &SweepPlan,
    ls: f64,
    ks: &[f64],
    poses: &crate::backend::Poses,
    height: f64,
) -> Option<Vec<Row>> {
    let (mech, req) = (&plan.cfg.mechanism, &plan.cfg.requirements);
    let (a, fmin) = (req.accel.value, req.fmin);
    let fmax = req.fmax.unwrap_or(f64::INFINITY);
    let winches = winch_points(mech);
    let unit = Design { k: 1.0, ls };
    let (mut t_lo, mut t_hi_neg, mut cap) = (Vec::new(), Vec::new(), Vec::new());
    let (mut reach, mut feas) = (Vec::new(), Vec::new());
    let mut terms: Vec<Option<PoseTerms>> = vec![None; poses.len()];
    let (mut n_masked, mut n_singular) = (0u64, 0u64);
    for j in 0..poses.len() {
        if !poses.masked(j) {
            continue;
        }
        n_masked += 1;
        let t = pose_terms(mech, &winches, &plan.dirs, &poses.point(j));
        if t.singular.is_some() {
            n_singular += 1;
            continue;
        }
        let at = j as u32;
        let ext = spring_force(mech, &unit, t.leg);
        let geom_ok = in_spring_range(mech, &unit, t.leg) && t.swing_ok;
        let (mut r, mut f) = if geom_ok {
            (KInterval::positive(), KInterval::positive())
        } else {
            (KInterval::empty(), KInterval::empty())
        };
        for i in 0..3 {
            let alpha = ext * t.share[i];
            let rest = -t.weight[i];
            t_lo.push(Line {
                slope: alpha,
                icpt: rest + a * t.lo[i],
                at,
            });
            t_hi_neg.push(Line {
                slope: -alpha,
                icpt: -(rest + a * t.hi[i]),
                at,
            });
            if t.inv_lo[i] == 0.0 || (req.fmax.is_some() && t.inv_hi[i] == 0.0) {
                return None;
            }
            cap.push(Line {
                slope: alpha * t.inv_lo[i],
                icpt: (rest - fmin) * t.inv_lo[i],
                at,
            });
            if req.fmax.is_some() {
                cap.push(Line {
                    slope: -alpha * t.inv_hi[i],
                    icpt: (fmax - rest) * t.inv_hi[i],
                    at,
                });
            }
            // Reachable: T⁰ > 0 for every group; feasible: every requirement.
            for c in group_constraints(alpha, t.weight[i], (t.lo[i], t.hi[i]), a, fmin, req.fmax) {
                if c.what == Requirement::Rest {
                    r.and(&c);
                }
                f.and(&c);
            }
        }
        reach.push(r);
        feas.push(f);
        terms[j] = Some(t);
    }
    // Ascending k, remembering each value's place in the plan's order.
    let mut order: Vec<usize> = (0..ks.len()).collect();
    order.sort_by(|&x, &y| ks[x].total_cmp(&ks[y]));
    let sorted: Vec<f64> = order.iter().map(|&i| ks[i]).collect();
    let at_min = lower_envelope(t_lo, &sorted);
    let at_max = lower_envelope(t_hi_neg, &sorted);
    let at_cap = lower_envelope(cap, &sorted);
    let (n_reach, n_feas) = (count(&reach, &sorted), count(&feas, &sorted));
    // The brute force's values at the chosen poses.
    let eval = |j: u32, k: f64| {
        let t = terms[j as usize].expect("a chosen pose has terms");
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
    let mut rows: Vec<Option<Row>> = vec![None; ks.len()];
    for (s, &i) in order.iter().enumerate() {
        let k = ks[i];
        let mut red = CandidateReduction {
            n_masked,
            n_singular,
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
