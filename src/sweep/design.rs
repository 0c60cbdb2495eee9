//! The design in closed form (docs/MODEL.md §7). At a fixed position p and free length L_s every
//! group tension is linear in k:
//!
//!   T_i(k) = α_i k + β_i,   α_i = (L_s + S − |p|) ρ_i / (3|p|),
//!   β_i^n = −m w_i·g + a m lo_i   (least over the directions; exact: lo_i = −|w_i|),
//!   β_i^m = −m w_i·g + a m hi_i   (largest),
//!
//! and so is the rest tension T⁰_i(k) = α_i k − m w_i·g. Every requirement of the paper's rule
//! at a task point is therefore a half-line in k, and over the whole task an interval: k_min
//! (the largest lower end) and k_max (the least upper end). T_max over the task is a maximum
//! of lines with slopes ≥ 0, so the rule's optimum for one L_s (least T_max with T_min ≥ f_min)
//! is exactly k = k_min(L_s): one max-reduction over the task per L_s, not a grid point.
//!
//! The requirements per task point and group, as the brute force classifies them
//! (`physics::classify`): spring range, swing limit and no singularity (independent of k);
//! T⁰_i > 0 (strict); T_i^lo ≥ f_min; T_i^hi ≤ f_max when given; and k > 0.

use super::continuous::{refine_from, sup_over_cylinder, sup_over_points, Attained, Starts};
use super::rows::Row;
use super::task::TaskPoses;
use super::SweepPlan;

use crate::backend::reduce::{KBounds, NO_INDEX};
use crate::backend::{Backend, EvalJob};
use crate::error::Result;
use crate::model::Design;
use crate::physics::block::{KLanes, TermsBlock, LANES};
use crate::physics::{
    candidate_tensions, evaluate_candidate, in_spring_range, pose_k, pose_terms, spring_extension,
    spring_force, winch_points, PoseK, Vec3,
};
use serde::Serialize;

/// `design_curve.csv`'s header (its first seven columns are fixed: scripts depend on them).
pub const CURVE_HEADER: &str =
    "ls,k_min,k_max,t_min,t_max,task_height,feasible,k_min_attained,n_points,\
k_min_points,k_min_x,k_min_y,k_min_z,k_max_x,k_max_y,k_max_z,t_max_x,t_max_y,t_max_z";

/// The feasible k of one L_s: the interval (or none) and what bounds it.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CurvePoint {
    pub ls: f64,
    /// Least feasible k over the continuous task, N/m (NaN when no k works).
    pub k_min: f64,
    /// Largest feasible k over the continuous task, N/m (+∞ without an upper bound, NaN when
    /// no k works).
    pub k_max: f64,
    /// The infimum of T_min and the supremum of T_max over the continuous task at k_min, N.
    pub t_min: f64,
    pub t_max: f64,
    /// The backend's max-reduction of the least feasible k over the task points alone, N/m
    /// (NaN when no k works at some point): below `k_min` when the worst point lies between them.
    pub k_min_points: f64,
    /// Where k_min, k_max and T_max are attained (NaN where there is none).
    pub k_min_at: [f64; 3],
    pub k_max_at: [f64; 3],
    pub t_max_at: [f64; 3],
    pub task_height: f64,
    pub feasible: bool,
    /// false when k_min is only approached (a strict bound, T⁰ > 0 or k > 0, binds there).
    pub k_min_attained: bool,
    pub n_points: u64,
    /// What fixes k_min (or why no k works).
    pub reason: String,
}

/// An interval of k with open or closed ends: the stiffnesses that meet the requirements at
/// one task point (`sweep::lines` counts them), or at every point of a task (the curve).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct KInterval {
    pub lo: f64,
    pub lo_strict: bool,
    pub hi: f64,
    pub hi_strict: bool,
}

/// Which end of a [`KInterval`] a constraint moved.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Moved {
    Nothing,
    Lo,
    Hi,
    /// A constraint no k changes (slope 0) and that fails: the interval is now empty.
    Emptied,
}

impl KInterval {
    /// A pose's interval from [`pose_k`]'s form (empty where it says `never`).
    pub fn of(k: &PoseK) -> KInterval {
        match k.never {
            true => KInterval::empty(),
            false => KInterval {
                lo: k.lo,
                lo_strict: k.lo_strict,
                hi: k.hi,
                hi_strict: k.hi_strict,
            },
        }
    }

    /// k > 0: every spring.
    pub fn positive() -> KInterval {
        KInterval {
            lo: 0.0,
            lo_strict: true,
            hi: f64::INFINITY,
            hi_strict: false,
        }
    }

    pub fn empty() -> KInterval {
        KInterval {
            lo: f64::INFINITY,
            lo_strict: true,
            hi: f64::NEG_INFINITY,
            hi_strict: true,
        }
    }

    /// Intersects with {k : c.slope k + c.icpt ≥ c.f} (> with `c.strict`).
    pub fn and(&mut self, c: &Constraint) -> Moved {
        if c.slope > 0.0 {
            let k = (c.f - c.icpt) / c.slope;
            if k > self.lo || (k == self.lo && c.strict && !self.lo_strict) {
                (self.lo, self.lo_strict) = (k, c.strict);
                return Moved::Lo;
            }
        } else if c.slope < 0.0 {
            let k = (c.f - c.icpt) / c.slope;
            if k < self.hi || (k == self.hi && c.strict && !self.hi_strict) {
                (self.hi, self.hi_strict) = (k, c.strict);
                return Moved::Hi;
            }
        } else if !(c.icpt > c.f || (!c.strict && c.icpt == c.f)) {
            *self = KInterval::empty();
            return Moved::Emptied;
        }
        Moved::Nothing
    }
}

/// The requirement a [`Constraint`] states.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Requirement {
    /// T⁰_i > 0 (the cable taut at rest).
    Rest,
    /// T_i^lo ≥ f_min.
    Fmin,
    /// T_i^hi ≤ f_max.
    Fmax,
}

/// slope k + icpt ≥ f (> with `strict`): one requirement at one pose and group, in k.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Constraint {
    pub slope: f64,
    pub icpt: f64,
    pub f: f64,
    pub strict: bool,
    pub what: Requirement,
}

/// T⁰ = α k − m w·g > 0, the first of [`group_constraints`]: the cable taut at rest.
#[inline]
pub(crate) fn rest_constraint(alpha: f64, weight: f64) -> Constraint {
    Constraint {
        slope: alpha,
        icpt: -weight,
        f: 0.0,
        strict: true,
        what: Requirement::Rest,
    }
}

/// The requirements of one group at one pose as half-lines in k (docs/MODEL.md §7), from the
/// group's spring slope α = (L_s + S − p) ρ_i / (3p), its weight term m w_i·g and the
/// mass-scaled direction support [m lo_i, m hi_i]: T⁰ = α k − m w·g > 0,
/// T^lo = T⁰ + a m lo ≥ f_min and, with f_max, T^hi = T⁰ + a m hi ≤ f_max (written as
/// −T^hi ≥ −f_max).
pub(crate) fn group_constraints(
    alpha: f64,
    weight: f64,
    (m_lo, m_hi): (f64, f64),
    accel: f64,
    fmin: f64,
    fmax: Option<f64>,
) -> impl Iterator<Item = Constraint> {
    let rest = -weight;
    [
        Some(rest_constraint(alpha, weight)),
        Some(Constraint {
            slope: alpha,
            icpt: rest + accel * m_lo,
            f: fmin,
            strict: false,
            what: Requirement::Fmin,
        }),
        fmax.map(|fmax| Constraint {
            slope: -alpha,
            icpt: -(rest + accel * m_hi),
            f: -fmax,
            strict: false,
            what: Requirement::Fmax,
        }),
    ]
    .into_iter()
    .flatten()
}

/// The task's feasible k and what bounds it (or why no k works).
struct TaskBound {
    k: KInterval,
    lo_why: String,
    hi_why: String,
    never: Option<String>,
}

impl TaskBound {
    fn new() -> TaskBound {
        TaskBound {
            k: KInterval::positive(),
            lo_why: "k > 0".into(),
            hi_why: "no upper limit".into(),
            never: None,
        }
    }

    fn add(&mut self, c: &Constraint, why: &dyn Fn() -> String) {
        match self.k.and(c) {
            Moved::Lo => self.lo_why = why(),
            Moved::Hi => self.hi_why = why(),
            Moved::Emptied if self.never.is_none() => {
                self.never = Some(format!(
                    "{}: the spring is free there (|p| = p_max within 1e-12, α = 0), \
                        so no k \
                        changes it",
                    why()
                ));
            }
            _ => {}
        }
    }
}

fn at(p: &Vec3) -> String {
    format!("({:.4}, {:.4}, {:.4})", p.x, p.y, p.z)
}

/// What bounds k at one task point, in words (f64, replayed where a reduction pointed):
/// the bound the point's own requirements set, or why no k works there.
fn pose_reasons(plan: &SweepPlan, ls: f64, p: &Vec3) -> TaskBound {
    let (mech, req) = (&plan.cfg.mechanism, &plan.cfg.requirements);
    let design = Design { k: 1.0, ls };
    let (a, fmin) = (req.accel.value, req.fmin);
    let t = pose_terms(mech, &winch_points(mech), &plan.dirs, p);
    let mut b = TaskBound::new();
    if let Some(s) = t.singular {
        b.never = Some(format!("task point {} is singular ({s:?})", at(p)));
        return b;
    }
    if !in_spring_range(mech, &design, t.leg) {
        b.never = Some(format!(
            "task point {} has |p| = {:.4} m outside the spring range [{:.4}, \
                {:.4}] m of L_s = \
                {ls} m",
            at(p),
            t.leg,
            design.leg_min(mech),
            design.leg_max(mech)
        ));
        return b;
    }
    if !t.swing_ok {
        b.never = Some(format!("task point {} is beyond the swing limit", at(p)));
        return b;
    }
    // α_i = (L_s + S − |p|) ρ_i / (3|p|): the spring force per unit k times the share.
    let ext = spring_extension(mech, ls, t.leg);
    for i in 0..3 {
        let alpha = ext * t.share[i];
        let g = i + 1;
        let support = (t.lo[i], t.hi[i]);
        for c in group_constraints(alpha, t.weight[i], support, a, fmin, req.fmax) {
            b.add(&c, &|| match c.what {
                Requirement::Rest => {
                    format!("group {g} at {} goes slack at rest (T⁰ > 0)", at(p))
                }
                Requirement::Fmin => format!("group {g} at {} reaches f_min = {fmin} N", at(p)),
                Requirement::Fmax => format!(
                    "group {g} at {} reaches f_max = {} N",
                    at(p),
                    req.fmax.unwrap_or(f64::NAN)
                ),
            });
        }
    }
    b
}

/// The backend's max-reduction over the task points ([`Backend::k_bounds`]) for free length
/// `ls`: the largest least feasible k (NaN when no k works at some point) and the number of
/// points. The curve's own values are over the continuous task ([`point`]).
fn points_k_min(
    plan: &SweepPlan,
    be: &mut dyn Backend,
    ls: f64,
    tp: &TaskPoses,
) -> Result<(f64, u64)> {
    let designs = [Design { k: 1.0, ls }];
    let kb = be.k_bounds(&EvalJob {
        mech: &plan.cfg.mechanism,
        req: &plan.cfg.requirements,
        dirs: &plan.dirs,
        designs: &designs,
        poses: tp.as_poses(),
    })?[0];
    let lo = if kb.never_at != NO_INDEX {
        f64::NAN
    } else {
        kb.lo
    };
    Ok((lo, kb.n_masked))
}

/// The exact design curve: one point per L_s of the plan (see [`point`]).
pub fn curve(plan: &SweepPlan, be: &mut dyn Backend) -> Result<Vec<CurvePoint>> {
    plan.lss.iter().map(|&ls| point(plan, be, ls)).collect()
}

/// The supremum of `f` over the task: over the continuous cylinder for cylinder tasks
/// ([`super::continuous`]), over the points for `path:`/`points:` tasks. `known`: what the
/// points already say of `f` (its [`Starts`]), so only the searches between them evaluate `f`.
fn sup_over_task(
    plan: &SweepPlan,
    ls: f64,
    task: &TaskPoses,
    known: Option<&Starts>,
    f: &(dyn Fn(&Vec3) -> f64 + Sync),
) -> Option<Attained> {
    let d0 = Design { k: 1.0, ls };
    let point = |j: usize| task.point(j);
    match (plan.task.cylinder(&plan.cfg.mechanism, &d0), known) {
        (Some(c), Some(s)) => refine_from(&c, plan.grid, &point, s, f),
        (Some(c), None) => sup_over_cylinder(&c, plan.grid, task.points(), f),
        (None, Some(s)) => s.first_max(&point),
        (None, None) => sup_over_points(task.points(), f),
    }
}

/// The design curve at one free length: the task points' reduction on `be`, then k_min, k_max
/// and T_max over the continuous task in f64 (the supremum of each point's least feasible k,
/// the infimum of its largest, the supremum of T_max at k_min; docs/MODEL.md §7).
pub fn point(plan: &SweepPlan, be: &mut dyn Backend, ls: f64) -> Result<CurvePoint> {
    let d0 = Design { k: 1.0, ls };
    let (tp, task_height) = plan.task_at(&d0);
    let reduced = points_k_min(plan, be, ls, &tp)?;
    Ok(point_over(plan, ls, &tp, task_height, reduced, None))
}

/// `kb` with the [`pose_k`]s `k` of a block's positions `at` folded in order ([`KBounds::fold`],
/// but the count), and each lane's least feasible k and largest, negated ([`may_change_lanes`]).
fn fold_block(
    mut kb: KBounds,
    k: &KLanes,
    at: &[u32],
    (lo, neg_hi): (&mut [f64; LANES], &mut [f64; LANES]),
) -> KBounds {
    let may = may_change_lanes(&kb, k, lo, neg_hi);
    for (j, &at) in at.iter().enumerate().filter(|&(j, _)| may[j]) {
        let pk = &k.get(j);
        if kb.may_change(pk) {
            kb = kb.fold(pk, at);
        }
    }
    kb
}

/// [`KBounds::may_change`] of every lane of a block's [`pose_k`]s `k` with the bounds `kb`, and
/// each lane's least feasible k (+∞ where none: `lo`) and its largest, negated (`neg_hi`), in
/// one loop that vectorises.
fn may_change_lanes(
    kb: &KBounds,
    k: &KLanes,
    lo: &mut [f64; LANES],
    neg_hi: &mut [f64; LANES],
) -> [bool; LANES] {
    std::array::from_fn(|j| {
        let (never, hi_strict) = (k.never[j] != 0.0, k.hi_strict[j] != 0.0);
        lo[j] = if never { f64::INFINITY } else { k.lo[j] };
        neg_hi[j] = -k.hi[j];
        kb.may_change_by(k.lo[j], (k.hi[j], hi_strict), never)
    })
}

/// [`point`] gathered one task point at a time in the sweep's single pass over the points
/// ([`super::pass`]), from the terms and [`pose_k`] the rows use too: the points' reduction
/// is the CPU backend's ([`Backend::k_bounds`] folds the same [`pose_k`] of the same terms),
/// and the searches start from the points' [`Starts`] without evaluating them again.
pub struct CurvePass {
    kb: KBounds,
    /// Each point's least feasible k (+∞ where none) and its largest, negated.
    lo: Starts,
    neg_hi: Starts,
    /// What T_min and T_max at the curve's k_min need of each position of the pass (its terms'
    /// leg, shares, weight terms and supports; NaN leg where singular), one array per term, and
    /// the task points it stands for (itself and its mirror image, the same where equal).
    tensions: [Vec<f64>; 13],
    /// The direction set is exact: m lo = −m hi to the bit, and the lo arrays stay empty.
    lo_is_minus_hi: bool,
    at: Vec<u32>,
    twin: Vec<u32>,
    /// The tensions are no longer kept: the curve cannot need them.
    let_go: bool,
}

impl CurvePass {
    /// For `n` positions with the direction set `dirs`.
    pub fn new(n: usize, dirs: &crate::physics::Directions) -> CurvePass {
        let exact = matches!(dirs, crate::physics::Directions::Exact);
        CurvePass {
            kb: KBounds::default(),
            lo: Starts::default(),
            neg_hi: Starts::default(),
            tensions: std::array::from_fn(|i| match exact && (7..10).contains(&i) {
                true => Vec::new(),
                false => Vec::with_capacity(n),
            }),
            lo_is_minus_hi: exact,
            at: Vec::with_capacity(n),
            twin: Vec::with_capacity(n),
            let_go: false,
        }
    }

    /// Adds the points of block `b` (every point, blocks in any order, each once): position
    /// j is task point `at[j]` and its mirror image `twin[j]` (the same point where equal:
    /// [`super::task::PassPoints`]), with its [`pose_k`] and its terms' leg (NaN where
    /// singular), shares, weight terms and supports.
    pub fn add_block(&mut self, at: &[u32], twin: &[u32], b: &TermsBlock) {
        let n = b.len();
        let (mut lo, mut neg_hi) = ([0.0; LANES], [0.0; LANES]);
        // Each point and its image count; an image has the same interval at a larger index,
        // so it binds nowhere its point does not (ties go to the lower index).
        let images = (0..n).filter(|&j| twin[j] != at[j]).count();
        let masked = self.kb.n_masked + (n + images) as u64;
        // Most points change nothing but the count (set after the loop): those the bounds as
        // the block found them rule out ([`KBounds::may_change`]; the bounds only tighten, and
        // an upper end equal to one no pose set changes nothing unless strict, so a point they
        // rule out changes nothing later in the block either), tested a block at a time; the
        // others folded in order as one by one.
        self.kb = fold_block(self.kb, &b.k_lanes()[0], &at[..n], (&mut lo, &mut neg_hi));
        self.kb.n_masked = masked;
        self.lo.push_pairs(&lo[..n], at, twin);
        self.neg_hi.push_pairs(&neg_hi[..n], at, twin);
        if !self.let_go && !self.may_need_tensions() {
            self.tensions.iter_mut().for_each(|v| *v = Vec::new());
            (self.at, self.twin) = (Vec::new(), Vec::new());
            self.let_go = true;
        }
        if self.let_go {
            return;
        }
        self.at.extend_from_slice(&at[..n]);
        self.twin.extend_from_slice(&twin[..n]);
        let v = &mut self.tensions;
        v[0].extend((0..n).map(|j| match b.singular[j] {
            Some(_) => f64::NAN,
            None => b.leg[j],
        }));
        for i in 0..3 {
            v[1 + i].extend_from_slice(&b.share[i][..n]);
            v[4 + i].extend_from_slice(&b.weight[i][..n]);
            if !self.lo_is_minus_hi {
                v[7 + i].extend_from_slice(&b.lo[i][..n]);
            }
            v[10 + i].extend_from_slice(&b.hi[i][..n]);
        }
    }

    /// Whether the curve may still need the tensions at k_min: not once no k works at some
    /// point (k_min = +∞) or the points' least feasible k exceeds their largest (k_min >
    /// k_max): [`point_over`] then says why without them.
    fn may_need_tensions(&self) -> bool {
        let (Some(lo), Some(neg_hi)) = (self.lo.best().first(), self.neg_hi.best().first()) else {
            return true;
        };
        !(lo.0 == f64::INFINITY || lo.0 > -neg_hi.0)
    }

    /// T_max and −T_min of every point at stiffness `k` ([`evaluate_candidate`]'s, NaN where
    /// singular), as the searches' [`Starts`]; None where the terms were let go
    /// ([`CurvePass::may_need_tensions`]: then the searches evaluate the points themselves).
    fn at_k(&self, plan: &SweepPlan, ls: f64, k: f64) -> Option<(Starts, Starts)> {
        if self.let_go {
            return None;
        }
        let (mech, req) = (&plan.cfg.mechanism, &plan.cfg.requirements);
        let design = Design { k, ls };
        let (a, fmin) = (req.accel.value, req.fmin);
        let fmax = req.fmax.unwrap_or(f64::INFINITY);
        let v = &self.tensions;
        let (mut t_max, mut neg_t_min) = (Starts::default(), Starts::default());
        let tensions = |j: usize| {
            let leg = v[0][j];
            if leg.is_nan() {
                return (f64::NAN, f64::NAN);
            }
            let g = |o: usize| [v[o][j], v[o + 1][j], v[o + 2][j]];
            let hi = g(10);
            // The exact directions' supports are symmetric, lo = −hi to the bit (not kept).
            let lo = if self.lo_is_minus_hi {
                hi.map(|h| -h)
            } else {
                g(7)
            };
            let fk = spring_force(mech, &design, leg);
            let zero = [0.0; 3];
            let c = candidate_tensions::<false>(fk, g(1), g(4), lo, hi, zero, zero, a, fmin, fmax);
            (c.t_max, -c.t_min)
        };
        for from in (0..v[0].len()).step_by(LANES) {
            let to = (from + LANES).min(v[0].len());
            let (mut hi, mut neg_lo) = ([0.0; LANES], [0.0; LANES]);
            for j in from..to {
                (hi[j - from], neg_lo[j - from]) = tensions(j);
            }
            let (at, twin) = (&self.at[from..to], &self.twin[from..to]);
            t_max.push_pairs(&hi[..to - from], at, twin);
            neg_t_min.push_pairs(&neg_lo[..to - from], at, twin);
        }
        Some((t_max, neg_t_min))
    }

    /// The curve point at `ls` over the task `points` (those [`CurvePass::add_block`] saw).
    pub fn point(
        self,
        plan: &SweepPlan,
        ls: f64,
        task: &TaskPoses,
        task_height: f64,
    ) -> CurvePoint {
        let kb = self.kb;
        let k_min_points = if kb.never_at != NO_INDEX {
            f64::NAN
        } else {
            kb.lo
        };
        point_over(
            plan,
            ls,
            task,
            task_height,
            (k_min_points, kb.n_masked),
            Some(&self),
        )
    }
}

/// The curve point at `ls` over the task `task` with the points' reduction `reduced`
/// (k_min_points and the number of points) and, when `known`, the points' terms.
fn point_over(
    plan: &SweepPlan,
    ls: f64,
    task: &TaskPoses,
    task_height: f64,
    (k_min_points, n): (f64, u64),
    known: Option<&CurvePass>,
) -> CurvePoint {
    let (mech, req) = (&plan.cfg.mechanism, &plan.cfg.requirements);
    let nan = f64::NAN;
    let mut pt = CurvePoint {
        ls,
        k_min: nan,
        k_max: nan,
        t_min: nan,
        t_max: nan,
        k_min_points,
        k_min_at: [nan; 3],
        k_max_at: [nan; 3],
        t_max_at: [nan; 3],
        task_height,
        feasible: false,
        k_min_attained: false,
        n_points: n,
        reason: String::new(),
    };
    let winches = winch_points(mech);
    let bounds = |p: &Vec3| pose_k(mech, ls, &pose_terms(mech, &winches, &plan.dirs, p), req);
    let lo_of = |b: &crate::physics::PoseK| if b.never { f64::INFINITY } else { b.lo };
    let lo = |p: &Vec3| lo_of(&bounds(p));
    // The points' values from what is known (None: the searches evaluate them too).
    let Some(k_lo) = sup_over_task(plan, ls, task, known.map(|k| &k.lo), &lo) else {
        pt.reason = "the task has no points".into();
        return pt;
    };
    if k_lo.value == f64::INFINITY {
        pt.reason = pose_reasons(plan, ls, &k_lo.at)
            .never
            .unwrap_or_else(|| format!("no k works at {}", at(&k_lo.at)));
        return pt;
    }
    let neg_hi = |p: &Vec3| -bounds(p).hi;
    let k_hi = sup_over_task(plan, ls, task, known.map(|k| &k.neg_hi), &neg_hi).expect("points");
    let (k_min, k_max) = (k_lo.value, -k_hi.value);
    let (lo_strict, hi_strict) = (bounds(&k_lo.at).lo_strict, bounds(&k_hi.at).hi_strict);
    let why_lo = pose_reasons(plan, ls, &k_lo.at).lo_why;
    let why_hi = if k_max.is_finite() {
        pose_reasons(plan, ls, &k_hi.at).hi_why
    } else {
        "no upper limit".into()
    };
    if k_min > k_max || (k_min == k_max && (lo_strict || hi_strict)) {
        pt.reason = format!(
            "no k works: the lower bound {} N/m ({why_lo}) exceeds the upper \
                bound {} N/m \
                ({why_hi})",
            crate::io::num(k_min),
            crate::io::num(k_max),
        );
        return pt;
    }
    let design = Design { k: k_min, ls };
    let eval = |p: &Vec3| {
        evaluate_candidate(
            mech,
            &design,
            req,
            &pose_terms(mech, &winches, &plan.dirs, p),
        )
    };
    let at_k = known.and_then(|k| k.at_k(plan, ls, k_min));
    let (known_t_max, known_t_min) = (at_k.as_ref().map(|s| &s.0), at_k.as_ref().map(|s| &s.1));
    let t_max = sup_over_task(plan, ls, task, known_t_max, &|p| eval(p).t_max).expect("points");
    let t_min = sup_over_task(plan, ls, task, known_t_min, &|p| -eval(p).t_min).expect("points");
    let xyz = |p: &Vec3| [p.x, p.y, p.z];
    pt.k_min = k_min;
    pt.k_max = k_max;
    pt.t_min = -t_min.value;
    pt.t_max = t_max.value;
    pt.k_min_at = xyz(&k_lo.at);
    if k_max.is_finite() {
        pt.k_max_at = xyz(&k_hi.at);
    }
    pt.t_max_at = xyz(&t_max.at);
    pt.feasible = true;
    pt.k_min_attained = !lo_strict;
    pt.reason = format!("k_min set by: {why_lo}; k_max by: {why_hi}");
    pt
}

/// `design_curve.csv`: one row per L_s (`k_max` empty without an upper bound).
pub fn to_csv(points: &[CurvePoint]) -> String {
    let num = crate::io::num;
    let mut s = String::from(CURVE_HEADER);
    s.push('\n');
    for p in points {
        let opt = |v: f64| if v.is_finite() { num(v) } else { String::new() };
        s.push_str(&format!(
            "{},{},{},{},{},{},{},{},{},{}",
            num(p.ls),
            opt(p.k_min),
            opt(p.k_max),
            opt(p.t_min),
            opt(p.t_max),
            num(p.task_height),
            u8::from(p.feasible),
            u8::from(p.k_min_attained),
            p.n_points,
            opt(p.k_min_points),
        ));
        for v in p.k_min_at.iter().chain(&p.k_max_at).chain(&p.t_max_at) {
            s.push(',');
            s.push_str(&opt(*v));
        }
        s.push('\n');
    }
    s
}

/// The rule's optimum with k continuous: the feasible point with task height ≥ `min_height`
/// and the least T_max (ties: the lower L_s).
pub fn optimum(points: &[CurvePoint], min_height: f64) -> Option<usize> {
    points
        .iter()
        .enumerate()
        .filter(|(_, p)| p.feasible && p.task_height >= min_height)
        .min_by(|a, b| a.1.t_max.total_cmp(&b.1.t_max).then(a.0.cmp(&b.0)))
        .map(|(i, _)| i)
}

/// The brute-force rows agree with the curve: a row (k, L_s) is feasible only if
/// k_min(L_s) ≤ k ≤ k_max(L_s) (to rounding). Used by the tests.
pub fn consistent(rows: &[Row], points: &[CurvePoint]) -> bool {
    rows.iter().all(|r| {
        let Some(p) = points.iter().find(|p| p.ls == r.ls) else {
            return true;
        };
        let tol = 1e-9 * p.k_min.abs().max(1.0);
        !r.feasible || (p.feasible && r.k >= p.k_min - tol && r.k <= p.k_max + tol)
    })
}

/// `--refine` for the exact curve: L_s continuous inside the requested range. From the best
/// L_s of the curve, a golden-section search on the bracket of its neighbours (to 1e-6 m) of
/// T_max(k_min(L_s)) over the L_s that are feasible with task height ≥ `min_height`. Says
/// whether the optimum sits on a range end or on a constraint boundary (the next L_s outward
/// is infeasible: e.g. p_min passing the task's top face, or the height falling below the
/// minimum).
pub fn refine_ls(
    plan: &SweepPlan,
    be: &mut dyn Backend,
    points: &[CurvePoint],
) -> Result<super::summary::LsSearch> {
    use super::summary::LsSearch;
    let Some(best) = optimum(points, plan.min_height) else {
        return Ok(LsSearch::Note {
            note: "no feasible L_s to refine".into(),
        });
    };
    let mut lss = plan.lss.clone();
    lss.sort_by(f64::total_cmp);
    let (lo_end, hi_end) = (lss[0], lss[lss.len() - 1]);
    let x0 = points[best].ls;
    let i = lss.iter().position(|&v| v == x0).unwrap_or(0);
    let (mut a, mut b) = (lss[i.saturating_sub(1)], lss[(i + 1).min(lss.len() - 1)]);
    let cost = |ls: f64, be: &mut dyn Backend| -> Result<(f64, CurvePoint)> {
        let p = point(plan, be, ls)?;
        let ok = p.feasible && p.task_height >= plan.min_height;
        Ok((if ok { p.t_max } else { f64::INFINITY }, p))
    };
    // The best feasible point seen: the objective jumps to +∞ at a constraint boundary, where
    // the search's last bracket may end on the infeasible side.
    let mut best_seen = cost(x0, be)?;
    let mut eval = |x: f64, be: &mut dyn Backend| -> Result<f64> {
        let (f, p) = cost(x, be)?;
        if f < best_seen.0 {
            best_seen = (f, p);
        }
        Ok(f)
    };
    let phi = 0.5 * (5f64.sqrt() - 1.0);
    let (mut c, mut d) = (b - phi * (b - a), a + phi * (b - a));
    let (mut fc, mut fd) = (eval(c, be)?, eval(d, be)?);
    let mut steps = 0;
    while b - a > 1e-6 && steps < 100 {
        if fc <= fd {
            (b, d, fd) = (d, c, fc);
            c = b - phi * (b - a);
            fc = eval(c, be)?;
        } else {
            (a, c, fc) = (c, d, fd);
            d = a + phi * (b - a);
            fd = eval(d, be)?;
        }
        steps += 1;
    }
    eval(0.5 * (a + b), be)?;
    let (f, p) = best_seen;
    if !f.is_finite() {
        return Ok(LsSearch::Note {
            note: "the refined search found no feasible L_s".into(),
        });
    }
    let outward = |dx: f64, be: &mut dyn Backend| -> Result<Option<String>> {
        let q = point(plan, be, (p.ls + dx).clamp(lo_end, hi_end))?;
        Ok(if !q.feasible {
            Some(q.reason)
        } else if q.task_height < plan.min_height {
            Some(format!(
                "task height {} m < --min-height {} m",
                q.task_height, plan.min_height
            ))
        } else {
            None
        })
    };
    let (below, above) = (outward(-2e-6, be)?, outward(2e-6, be)?);
    let at_end = (p.ls - lo_end).abs() < 2e-6 || (hi_end - p.ls).abs() < 2e-6;
    Ok(LsSearch::Found {
        ls: p.ls,
        k: p.k_min,
        t_min: p.t_min,
        t_max: p.t_max,
        task_height: p.task_height,
        tolerance_m: 1e-6,
        search_steps: steps,
        on_range_end: at_end,
        constraint_boundary: below.or(above),
        binding: p.reason,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::physics::PoseK;
    use crate::testing::XorShift;

    /// Blocks of intervals folded a block at a time — the lanes the bounds as the block found
    /// them rule out passed over — give the bounds of folding every interval one by one, in
    /// the same order: on ends drawn from a few levels (ties, equal upper ends of +∞ that no
    /// pose set, strict and not), points where no k works, and positions in no order across
    /// blocks (the pass's spread order), ascending within each.
    #[test]
    fn a_block_of_intervals_folds_as_each_interval_does() {
        let mut rng = XorShift::new(0x2545_f491_4f6c_dd1d);
        let levels = [0.0, 150.0, 900.0, 900.0, 2500.0, f64::INFINITY];
        let mut changed = 0;
        for case in 0..400 {
            let blocks = 1 + rng.below(12) as usize;
            let mut order: Vec<u32> = (0..(blocks * LANES) as u32).collect();
            for i in (1..order.len()).rev() {
                order.swap(i, rng.below(i as u64 + 1) as usize);
            }
            let (mut each, mut block) = (KBounds::default(), KBounds::default());
            for b in 0..blocks {
                let n = 1 + rng.below(LANES as u64) as usize;
                let mut at = order[b * LANES..b * LANES + n].to_vec();
                at.sort_unstable();
                let mut k = KLanes::ZERO;
                for j in 0..LANES {
                    let a = levels[rng.below(levels.len() as u64 - 1) as usize];
                    // Mostly no upper end (+∞, not strict), as at most points of a task.
                    let h = match rng.below(3) {
                        0 => levels[1 + rng.below(levels.len() as u64 - 1) as usize],
                        _ => f64::INFINITY,
                    };
                    k.lo[j] = a.min(h);
                    k.hi[j] = h;
                    k.lo_strict[j] = (rng.below(2)) as f64;
                    k.hi_strict[j] = u8::from(case % 2 == 0 && rng.below(4) == 0) as f64;
                    k.never[j] = u8::from(rng.below(40) == 0) as f64;
                }
                for (j, &a) in at.iter().enumerate() {
                    each = each.fold(&k.get(j), a);
                }
                let before = block;
                let (mut lo, mut neg_hi) = ([0.0; LANES], [0.0; LANES]);
                block = fold_block(block, &k, &at, (&mut lo, &mut neg_hi));
                changed += usize::from(block != before);
                for (j, p) in (0..n).map(|j| (j, k.get(j))) {
                    let want: PoseK = p;
                    assert_eq!(
                        lo[j].to_bits(),
                        if want.never { f64::INFINITY } else { want.lo }.to_bits()
                    );
                    assert_eq!(neg_hi[j].to_bits(), (-want.hi).to_bits());
                }
            }
            let strip = |kb: KBounds| KBounds { n_masked: 0, ..kb };
            assert_eq!(strip(block), strip(each), "case {case}");
        }
        assert!(changed > 400, "blocks that changed the bounds: {changed}");
    }
}
