//! `wsmap sweep` for a general cable robot with the spring leg (`[[mechanism.cable]]`,
//! `leg = true`; docs/MODEL.md §10.5): every (k, L_s) candidate over the task, the exact
//! design curve from the capability's lines in k, the design rule, a contour map.
//!
//! At a pose p and free length L_s the rest wrench is c = −k F p̂ − m g e_z (F = L_s + S − |p|),
//! so each facet's capability (h(ν) − ν·c)/m is a line in k ([`capability_lines`]); the
//! pose's capability is their minimum, concave in k. Hence, per L_s: the poses' feasible k
//! form an interval, the task's [k_min, k_max] is the intersection, and the k that maximises
//! the least capability over the task (k_best, with f_max) is the peak of a concave
//! piecewise-linear function, found exactly. For n > 3 the tensions are not unique, so the
//! paper's least-T_max rule has no meaning; the cables must hold the leg's push, so the rule is
//! **among feasible candidates with task height ≥ `--min-height`, the least peak spring force
//! over the task**, k (L_s + S − min |p|): at each L_s that is k_min (for three cables the
//! paper's rule picks k_min too).

mod output;
pub use output::*;

use super::continuous::refine;
use super::rows::{GeneralRow, GENERAL_SWEEP_HEADER};
use super::{Method, SweepPlan, SweepRun};
use crate::backend::{Backend, BackendInfo, CableJob, CandidateReduction};
use crate::error::{Error, Result};
use crate::io::num;
use crate::io::outdir::{write_file, OutputDir};
use crate::model::Design;
use crate::physics::lines::PoseLines;
use crate::physics::{in_spring_range, Vec3};
use crate::render::colormap::ColorScale;
use crate::render::contour::level_segments;
use crate::render::{render_slice, save_png, Legend, Raster, SLICE_SIZE};
use serde::{Deserialize, Serialize};
use std::time::Instant;

/// The exact header of a general robot's `design_curve.csv` (k_max empty where unbounded,
/// k_min … accel_best empty where no k works).
pub const GENERAL_CURVE_HEADER: &str =
    "ls,k_min,k_max,spring_force_max,k_best,accel_best,task_height,feasible,n_points";

impl GeneralRow {
    /// The row of candidate `d` from its reduction over the task's `points` (at most `height`
    /// high, the spring compressed at most `compression` per unit k): the least capability
    /// and where (the first point on ties), the counts.
    fn of(
        d: &Design,
        (height, compression): (f64, f64),
        points: &[Vec3],
        r: &CandidateReduction,
    ) -> GeneralRow {
        let at = points.get(r.accel_min_at as usize);
        let n_feasible = r.n_feasible as usize;
        GeneralRow {
            k: d.k,
            ls: d.ls,
            task_height: height,
            accel_min: at.map_or(f64::NAN, |_| r.accel_min),
            spring_force_max: d.k * compression,
            n_points: points.len(),
            n_reachable: r.n_reachable as usize,
            n_feasible,
            feasible: !points.is_empty() && n_feasible == points.len(),
            accel_min_at: at.map_or([f64::NAN; 3], |&p| p.into()),
        }
    }
}

/// One L_s of the exact design curve.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct GeneralCurvePoint {
    pub ls: f64,
    /// The task's feasible k: [k_min, k_max] (k_max +∞ where unbounded; NaN where none).
    pub k_min: f64,
    pub k_max: f64,
    /// The leg's largest push over the task at k_min, N (the rule's measure).
    pub spring_force_max: f64,
    /// The k in [k_min, k_max] with the largest least capability over the task, and that
    /// capability, m/s² (NaN where it grows without bound: no f_max).
    pub k_best: f64,
    pub accel_best: f64,
    pub task_height: f64,
    pub feasible: bool,
    pub n_points: usize,
    /// Why no k works, when none does.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub reason: Option<String>,
}

/// The peak of A(k) = min over the lines of (α + β k)/m on [lo, hi] (concave, piecewise
/// linear): the envelope's vertex where its slope turns negative, clamped into [lo, hi].
/// (NaN, NaN) when A rises without end (no upper end and no falling line: no f_max).
fn peak(envelope: &Envelope, mass: f64, lo: f64, hi: f64) -> (f64, f64) {
    let turn = envelope
        .lines
        .iter()
        .position(|l| l.1 <= 0.0)
        .map(|i| envelope.from[i]);
    let k = match turn {
        Some(t) => t.clamp(lo, hi),
        None if hi.is_finite() => hi,
        None => return (f64::NAN, f64::NAN),
    };
    match envelope.at(k) {
        Some((v, _)) => (k, v / mass),
        None => (f64::NAN, f64::NAN),
    }
}

/// Why the leg cannot reach task point `p` at free length `ls`, with the numbers: |p| against
/// the spring range [p_min, p_max] (the stroke p_max − p_min), or the leg's angle from the
/// vertical against the swing limit.
fn leg_limit_reason(plan: &SweepPlan, ls: f64, p: &Vec3) -> String {
    let mech = &plan.cfg.mechanism;
    let d = Design { k: 1.0, ls };
    let (lo, hi, len) = (d.leg_min(mech), d.leg_max(mech), p.norm());
    let at = format!("({:.4}, {:.4}, {:.4}) m", p.x, p.y, p.z);
    let r = crate::io::readable;
    if !in_spring_range(mech, &d, len) {
        format!(
            "the task point {at} has |p| = {} m, outside the spring range [{}, \
                {}] m of L_s = \
                {} m (stroke {} m)",
            r(len),
            r(lo),
            r(hi),
            r(ls),
            r(hi - lo)
        )
    } else {
        let angle = (p.z / len).clamp(-1.0, 1.0).acos().to_degrees();
        format!(
            "the task point {at} needs the leg at {}° from the vertical, \
                beyond the swing limit \
                of {}°",
            r(angle),
            r(mech.swing_limit_deg)
        )
    }
}

/// The design curve at one L_s from the task's lines.
fn curve_point(plan: &SweepPlan, model: &LsModel) -> GeneralCurvePoint {
    let LsModel {
        ls,
        points,
        shape: (height, compression),
        lines,
        envelope,
        feasible_k,
    } = model;
    let (ls, height, compression) = (*ls, *height, *compression);
    let m = plan.cfg.mechanism.mass;
    let mut none = GeneralCurvePoint {
        ls,
        k_min: f64::NAN,
        k_max: f64::NAN,
        spring_force_max: f64::NAN,
        k_best: f64::NAN,
        accel_best: f64::NAN,
        task_height: height,
        feasible: false,
        n_points: lines.len(),
        reason: None,
    };
    if lines.is_empty() {
        none.reason = Some("the task has no positions".into());
        return none;
    }
    let (mut lo, mut hi) = (0.0f64, f64::INFINITY);
    for ((l, p), k) in lines.iter().zip(points).zip(feasible_k) {
        let at = || format!("({:.4}, {:.4}, {:.4}) m", p.x, p.y, p.z);
        let why = if !l.leg_ok {
            Some(leg_limit_reason(plan, ls, p))
        } else if l.accel.is_none() {
            Some(format!(
                "the task point {} is singular (on an anchor, or every cable in \
                    one plane)",
                at()
            ))
        } else {
            None
        };
        if let Some(w) = why {
            none.reason = Some(w);
            return none;
        }
        match *k {
            Some((a_lo, a_hi)) => {
                lo = lo.max(a_lo);
                hi = hi.min(a_hi);
            }
            None => {
                none.reason = Some(format!(
                    "no stiffness gives the task point {} a capability of {} in every \
                        direction",
                    at(),
                    plan.cfg.requirements.accel
                ));
                return none;
            }
        }
    }
    // The continuous cylinder: the supremum of the points' lower ends, the infimum of their
    // upper ends (docs/MODEL.md §7; `path:`/`points:` tasks are their points).
    let d0 = Design { k: 1.0, ls };
    if let Some(c) = plan.task.cylinder(&plan.cfg.mechanism, &d0) {
        let anchors = plan.cfg.anchors();
        let a = plan.cfg.requirements.accel.value;
        let iv = |p: &Vec3| {
            PoseLines::at(
                (&plan.cfg.mechanism, &plan.cfg.requirements),
                &anchors,
                ls,
                p,
            )
            .k_interval(m, a)
        };
        // Every point's interval is known (a point without one returned above): the searches
        // start from them.
        let ends = |end: fn((f64, f64)) -> f64| -> Vec<f64> {
            feasible_k
                .iter()
                .map(|k| k.map_or(f64::INFINITY, end))
                .collect()
        };
        let (lo_at, hi_at) = (ends(|v| v.0), ends(|v| -v.1));
        let k_lo = refine(&c, plan.grid, points, &lo_at, &|p| {
            iv(p).map_or(f64::INFINITY, |v| v.0)
        });
        let k_hi = refine(&c, plan.grid, points, &hi_at, &|p| {
            iv(p).map_or(f64::INFINITY, |v| -v.1)
        });
        if let (Some(k_lo), Some(k_hi)) = (k_lo, k_hi) {
            if k_lo.value == f64::INFINITY {
                let p = k_lo.at;
                none.reason = Some(format!(
                    "no stiffness gives the task point ({:.4}, {:.4}, {:.4}) m \
                        (between the \
                        task points) a capability of {} in every direction",
                    p.x, p.y, p.z, plan.cfg.requirements.accel
                ));
                return none;
            }
            lo = lo.max(k_lo.value);
            hi = hi.min(-k_hi.value);
        }
    }
    if lo > hi {
        none.reason = Some(format!(
            "the task points' feasible stiffness intervals do not overlap (k ≥ \
                {} N/m at one, ≤ \
                {} N/m at another)",
            num(lo),
            num(hi)
        ));
        return none;
    }
    let (k_best, accel_best) = peak(envelope, m, lo, hi);
    GeneralCurvePoint {
        k_min: lo,
        k_max: hi,
        spring_force_max: lo * compression,
        k_best,
        accel_best,
        feasible: true,
        ..none
    }
}

fn curve_csv(curve: &[GeneralCurvePoint]) -> String {
    let mut s = String::from(GENERAL_CURVE_HEADER);
    s.push('\n');
    let opt = |v: f64| if v.is_finite() { num(v) } else { String::new() };
    for p in curve {
        s.push_str(
            &[
                num(p.ls),
                opt(p.k_min),
                opt(p.k_max),
                opt(p.spring_force_max),
                opt(p.k_best),
                opt(p.accel_best),
                num(p.task_height),
                u8::from(p.feasible).to_string(),
                p.n_points.to_string(),
            ]
            .join(","),
        );
        s.push('\n');
    }
    s
}

/// The task's positions at one L_s, its height and the spring's largest compression over it,
/// L_s + S − min |p| (m).
fn task_points(plan: &SweepPlan, ls: f64) -> (Vec<Vec3>, (f64, f64)) {
    let d = Design { k: plan.ks[0], ls };
    let (tp, height) = plan.task_at(&d);
    let points = tp.into_points();
    let nearest = points
        .iter()
        .map(|p| p.norm())
        .fold(f64::INFINITY, f64::min);
    let compression = d.leg_max(&plan.cfg.mechanism) - nearest;
    (points, (height, compression))
}

/// The lower envelope of lines a + b k (with their owners), for queries at increasing k:
/// the lines sorted by falling slope, each kept only where it is the lowest.
struct Envelope {
    /// (a, b, owner), slopes falling; line i is the lowest on [from[i], from[i + 1]].
    lines: Vec<(f64, f64, usize)>,
    from: Vec<f64>,
}

impl Envelope {
    fn new(mut lines: Vec<(f64, f64, usize)>) -> Envelope {
        // Falling slope; equal slopes: the lower line first (then the earlier owner).
        lines.sort_unstable_by(|x, y| {
            y.1.total_cmp(&x.1)
                .then(x.0.total_cmp(&y.0))
                .then(x.2.cmp(&y.2))
        });
        lines.dedup_by(|later, kept| later.1 == kept.1);
        let cross = |l: &(f64, f64, usize), r: &(f64, f64, usize)| (r.0 - l.0) / (l.1 - r.1);
        let mut hull: Vec<(f64, f64, usize)> = Vec::with_capacity(lines.len());
        let mut from: Vec<f64> = Vec::with_capacity(lines.len());
        for l in lines {
            while let Some(last) = hull.last() {
                let x = cross(last, &l);
                if x <= *from.last().expect("one start per line") {
                    hull.pop();
                    from.pop();
                } else {
                    break;
                }
            }
            let start = hull
                .last()
                .map_or(f64::NEG_INFINITY, |last| cross(last, &l));
            hull.push(l);
            from.push(start);
        }
        Envelope { lines: hull, from }
    }

    /// The lowest line at `k`: (its value a + b k, its owner); `None` without lines.
    fn at(&self, k: f64) -> Option<(f64, usize)> {
        let i = self.from.partition_point(|&x| x <= k).checked_sub(1)?;
        let (a, b, owner) = self.lines[i];
        Some((a + b * k, owner))
    }
}

/// The lower envelope of every task point's facet lines (owner: the point's index).
fn task_envelope(lines: &[PoseLines]) -> Envelope {
    Envelope::new(
        lines
            .iter()
            .enumerate()
            .flat_map(|(i, l)| l.accel.iter().flatten().map(move |&(al, be)| (al, be, i)))
            .collect(),
    )
}

/// Closed k intervals of the points, counted at any k by two sorted lists of ends.
struct Intervals {
    lo: Vec<f64>,
    hi: Vec<f64>,
}

impl Intervals {
    fn new(iv: impl Iterator<Item = (f64, f64)>) -> Intervals {
        let (mut lo, mut hi): (Vec<f64>, Vec<f64>) = iv.unzip();
        lo.sort_by(f64::total_cmp);
        hi.sort_by(f64::total_cmp);
        Intervals { lo, hi }
    }

    /// How many intervals hold `k`: those starting at or before it less those ending before.
    fn count(&self, k: f64) -> usize {
        self.lo.partition_point(|&x| x <= k) - self.hi.partition_point(|&x| x < k)
    }
}

/// [`Method::Lines`]: every k of one L_s from the task's lines at once — accel_min from the
/// lower envelope of every point's facet lines, the reachable and feasible counts from the
/// points' k intervals — in O(L log L + K log P) for L lines, P points, K values of k (flat
/// in K). Equals the evaluation of every candidate (tests/general_sweep.rs).
fn rows_from_lines(plan: &SweepPlan, model: &LsModel) -> Vec<GeneralRow> {
    let LsModel {
        ls,
        points,
        shape,
        lines,
        envelope,
        feasible_k,
    } = model;
    let (ls, shape, m) = (*ls, *shape, plan.cfg.mechanism.mass);
    // A non-singular point with no bounding facet has accel_max = +∞ at every k.
    let unbounded = lines
        .iter()
        .position(|l| l.accel.as_ref().is_some_and(|v| v.is_empty()));
    let reachable = Intervals::new(lines.iter().filter_map(PoseLines::reach_interval));
    let feasible = Intervals::new(feasible_k.iter().flatten().copied());
    plan.ks
        .iter()
        .map(|&k| {
            let (accel_min, at) = match (envelope.at(k), unbounded) {
                (Some((v, i)), _) => (v / m, points[i].into()),
                (None, Some(i)) => (f64::INFINITY, points[i].into()),
                (None, None) => (f64::NAN, [f64::NAN; 3]),
            };
            let n_feasible = feasible.count(k);
            GeneralRow {
                k,
                ls,
                task_height: shape.0,
                accel_min,
                spring_force_max: k * shape.1,
                n_points: points.len(),
                n_reachable: reachable.count(k),
                n_feasible,
                feasible: !points.is_empty() && n_feasible == points.len(),
                accel_min_at: at,
            }
        })
        .collect()
}

/// Everything a general sweep computes: rows in candidate order and the exact curve.
pub struct GeneralSweep {
    pub rows: Vec<GeneralRow>,
    pub curve: Vec<GeneralCurvePoint>,
    pub method: Method,
    /// The wall seconds on the rows (with the task's lines) and on the curve
    /// ([`split_wall`](crate::sweep::split_wall) where both ran in parallel).
    pub seconds: (f64, f64),
}

/// One L_s of the task: its positions, (height, largest compression), every point's lines in
/// k and their lower envelope.
struct LsModel {
    ls: f64,
    points: Vec<Vec3>,
    shape: (f64, f64),
    lines: Vec<PoseLines>,
    envelope: Envelope,
    /// Each point's feasible k interval ([`PoseLines::k_interval`]).
    feasible_k: Vec<Option<(f64, f64)>>,
}

impl LsModel {
    fn new(plan: &SweepPlan, anchors: &[Vec3], ls: f64) -> LsModel {
        use rayon::prelude::*;
        let (points, shape) = task_points(plan, ls);
        let lines: Vec<PoseLines> = points
            .par_iter()
            .map(|p| {
                PoseLines::at(
                    (&plan.cfg.mechanism, &plan.cfg.requirements),
                    anchors,
                    ls,
                    p,
                )
            })
            .collect();
        let envelope = task_envelope(&lines);
        let (m, a) = (plan.cfg.mechanism.mass, plan.cfg.requirements.accel.value);
        let feasible_k = lines.iter().map(|l| l.k_interval(m, a)).collect();
        LsModel {
            ls,
            points,
            shape,
            lines,
            envelope,
            feasible_k,
        }
    }

    fn curve_point(&self, plan: &SweepPlan) -> GeneralCurvePoint {
        curve_point(plan, self)
    }

    fn rows(&self, plan: &SweepPlan) -> Vec<GeneralRow> {
        rows_from_lines(plan, self)
    }

    /// Candidates `ks` of this L_s, each evaluated at every task point by the backend from
    /// the point's lines in k (its facets found once for every candidate,
    /// [`Backend::reduce_cables`]) and reduced there.
    fn brute_rows(
        &self,
        plan: &SweepPlan,
        be: &mut dyn Backend,
        anchors: &[Vec3],
        ks: &[f64],
        progress: &dyn crate::progress::Progress,
    ) -> Result<Vec<GeneralRow>> {
        let job = CableJob {
            design: Design {
                k: 1.0,
                ls: self.ls,
            },
            ..CableJob::of(&plan.cfg, anchors, &self.points)
        };
        let reduced = be.reduce_cables(&job, ks, Some(&self.lines))?;
        progress.inc(ks.len() as u64);
        Ok(ks
            .iter()
            .zip(&reduced)
            .map(|(&k, r)| GeneralRow::of(&Design { k, ls: self.ls }, self.shape, &self.points, r))
            .collect())
    }
}

/// The exact design curve (f64, from the lines), one point per L_s.
pub fn curve(plan: &SweepPlan) -> Vec<GeneralCurvePoint> {
    use rayon::prelude::*;
    let anchors = plan.cfg.anchors();
    plan.lss
        .par_iter()
        .map(|&ls| LsModel::new(plan, &anchors, ls).curve_point(plan))
        .collect()
}

/// The rows by `method` (lines: from the per-point lines, f64; brute: every candidate on
/// `be`) and the exact design curve (f64, from the lines).
pub fn compute(
    plan: &SweepPlan,
    be: &mut dyn Backend,
    method: Method,
    progress: &dyn crate::progress::Progress,
) -> Result<GeneralSweep> {
    use rayon::prelude::*;
    let anchors = plan.cfg.anchors();
    let method = method.resolve(be);
    let mut rows = Vec::with_capacity(plan.n_candidates());
    let mut curve = Vec::with_capacity(plan.lss.len());
    let secs = |t: Instant| t.elapsed().as_secs_f64();
    let started = Instant::now();
    let (mut own_rows, mut own_curve) = (0.0, 0.0);
    if method != Method::Brute {
        // The L_s values in parallel, each flat in the number of k values.
        let done: Vec<_> = plan
            .lss
            .par_iter()
            .map(|&ls| {
                let t = Instant::now();
                let m = LsModel::new(plan, &anchors, ls);
                let r = m.rows(plan);
                let (t_rows, t) = (secs(t), Instant::now());
                progress.inc(plan.ks.len() as u64);
                (m.curve_point(plan), r, (t_rows, secs(t)))
            })
            .collect();
        for (point, r, (tr, tc)) in done {
            curve.push(point);
            rows.extend(r);
            (own_rows, own_curve) = (own_rows + tr, own_curve + tc);
        }
    } else {
        for &ls in &plan.lss {
            let t = Instant::now();
            let m = LsModel::new(plan, &anchors, ls);
            rows.extend(m.brute_rows(plan, be, &anchors, &plan.ks, progress)?);
            let (t_rows, t) = (secs(t), Instant::now());
            curve.push(m.curve_point(plan));
            (own_rows, own_curve) = (own_rows + t_rows, own_curve + secs(t));
        }
    }
    Ok(GeneralSweep {
        rows,
        curve,
        method,
        seconds: crate::sweep::split_wall(secs(started), (own_rows, own_curve)),
    })
}

/// Candidates [c0, c1) only (a shard), by `method`: each L_s it touches is modelled whole, so
/// the rows do not depend on how the candidates are split.
pub fn rows_range(
    plan: &SweepPlan,
    be: &mut dyn Backend,
    method: Method,
    (c0, c1): (usize, usize),
    progress: &dyn crate::progress::Progress,
) -> Result<Vec<GeneralRow>> {
    use rayon::prelude::*;
    let anchors = plan.cfg.anchors();
    let nk = plan.ks.len();
    if c0 >= c1 {
        return Ok(Vec::new());
    }
    let ls_range = c0 / nk..=(c1 - 1) / nk;
    // The part [from, to) of L_s index l's k values inside the range.
    let part = |l: usize| (c0.max(l * nk) - l * nk, c1.min((l + 1) * nk) - l * nk);
    if method.resolve(be) != Method::Brute {
        let done: Vec<Vec<GeneralRow>> = ls_range
            .into_par_iter()
            .map(|l| {
                let (from, to) = part(l);
                let rows = LsModel::new(plan, &anchors, plan.lss[l]).rows(plan);
                progress.inc((to - from) as u64);
                rows[from..to].to_vec()
            })
            .collect();
        return Ok(done.into_iter().flatten().collect());
    }
    let mut rows = Vec::with_capacity(c1 - c0);
    for l in ls_range {
        let (from, to) = part(l);
        let m = LsModel::new(plan, &anchors, plan.lss[l]);
        rows.extend(m.brute_rows(plan, be, &anchors, &plan.ks[from..to], progress)?);
    }
    Ok(rows)
}

/// [`compute`] over every geometry of `plan`'s design space, one after another (rows: the
/// geometries outermost; curve: one point per geometry and L_s).
pub fn compute_over_space(
    plan: &SweepPlan,
    be: &mut dyn Backend,
    method: Method,
    progress: &dyn crate::progress::Progress,
) -> Result<GeneralSweep> {
    if plan.space.is_empty() {
        return compute(plan, be, method, progress);
    }
    let mut all = GeneralSweep {
        rows: Vec::with_capacity(plan.n_candidates()),
        curve: Vec::new(),
        method: method.resolve(be),
        seconds: (0.0, 0.0),
    };
    for g in 0..plan.space.len() {
        let s = compute(&plan.geometry(g), be, method, progress)?;
        all.rows.extend(s.rows);
        all.curve.extend(s.curve);
        all.seconds = (all.seconds.0 + s.seconds.0, all.seconds.1 + s.seconds.1);
    }
    Ok(all)
}

/// [`rows_range`] over the whole design space: candidates [c0, c1) of every geometry they
/// span.
pub fn rows_range_over_space(
    plan: &SweepPlan,
    be: &mut dyn Backend,
    method: Method,
    range: (usize, usize),
    progress: &dyn crate::progress::Progress,
) -> Result<Vec<GeneralRow>> {
    crate::sweep::over_space(plan, range, |sub, part| {
        rows_range(sub, be, method, part, progress)
    })
}

/// [`curve`] of every geometry, one after another.
pub fn curve_over_space(plan: &SweepPlan) -> Vec<GeneralCurvePoint> {
    (0..plan.space.len())
        .flat_map(|g| curve(&plan.geometry(g)))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The envelope against the minimum over every line, on random lines (equal slopes and
    /// queries exactly at vertices included), and the interval counts against a direct count.
    #[test]
    fn envelope_and_intervals_equal_the_direct_minimum_and_count() {
        let mut rng = crate::testing::XorShift::new(0x2545_f491_4f6c_dd1d);
        let mut uniform = |lo: f64, hi: f64| rng.uniform(lo, hi);
        for round in 0..50 {
            let n = 1 + round * 7;
            let lines: Vec<(f64, f64, usize)> = (0..n)
                .map(|i| {
                    let b = if i % 5 == 0 { 1.5 } else { uniform(-3.0, 3.0) };
                    (uniform(-50.0, 50.0), b, i)
                })
                .collect();
            let env = Envelope::new(lines.clone());
            let mut ks: Vec<f64> = (0..200).map(|_| uniform(-40.0, 40.0)).collect();
            ks.extend(env.from.iter().copied().filter(|x| x.is_finite()));
            for k in ks {
                let direct = lines
                    .iter()
                    .map(|l| l.0 + l.1 * k)
                    .fold(f64::INFINITY, f64::min);
                let (v, owner) = env.at(k).unwrap();
                assert!(
                    (v - direct).abs() <= 1e-12 * direct.abs().max(1.0),
                    "{k}: {v} vs {direct}"
                );
                let l = lines[owner];
                assert!((l.0 + l.1 * k - direct).abs() <= 1e-12 * direct.abs().max(1.0));
            }
            let iv: Vec<(f64, f64)> = (0..n)
                .map(|_| {
                    let a = uniform(-10.0, 10.0);
                    (a, a + uniform(0.0, 8.0))
                })
                .collect();
            let counted = Intervals::new(iv.iter().copied());
            for k in (0..100)
                .map(|_| uniform(-12.0, 20.0))
                .chain(iv.iter().map(|v| v.1))
            {
                let direct = iv.iter().filter(|(lo, hi)| *lo <= k && k <= *hi).count();
                assert_eq!(counted.count(k), direct, "{k}");
            }
        }
    }
}
