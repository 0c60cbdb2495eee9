//! The CPU sweep in one pass over the L_s values ([`rows_and_curve`]), and over each L_s's task
//! points once ([`one_ls`]): a point's pose terms (everything at a pose that does not depend
//! on k, docs/MODEL.md §7) and its feasible k interval ([`crate::physics::pose_k`]) are
//! computed once, a block of points at a time, and handed to its rows (the lines in k,
//! [`super::lines::LsLines`]) and its design-curve point ([`super::design::CurvePass`]) as they
//! come, so no array of terms is kept; the curve keeps the few numbers per point its tensions
//! at k_min need. A task that is its own mirror image, for a robot that is too, is passed over
//! one point of each pair of images ([`PassPoints`]).

use super::design::{CurvePass, CurvePoint};
use super::lines::LsLines;
use super::rows::Row;
use super::task::PassPoints;
use super::SweepPlan;
use crate::error::Result;
use crate::model::Design;
use crate::physics::RobotTerms;
use rayon::prelude::*;
use std::time::Instant;

/// What one L_s took, thread seconds: its rows (with the pass over the points, which both
/// share) and its curve point's own work.
#[derive(Clone, Copy, Default)]
struct Spent {
    rows: f64,
    curve: f64,
}

/// A geometry's rows, its design curve and the seconds spent on each.
pub type RowsAndCurve = (Vec<Row>, Vec<CurvePoint>, (f64, f64));

/// Every row of the plan (in candidate order) and its design curve, one L_s per task in
/// parallel, each L_s's pose terms computed once for both (the CPU backend's sweep by the
/// lines). An L_s whose terms are not all linear in k (sampled directions with a zero rate)
/// takes its rows from `brute`. Returns the rows, the curve and the wall seconds of the pass
/// split between rows and curve in proportion to the thread time each took ([`one_ls`]).
pub fn rows_and_curve(
    plan: &SweepPlan,
    progress: &dyn crate::progress::Progress,
    brute: &mut dyn FnMut(usize, usize) -> Result<Vec<Row>>,
) -> Result<RowsAndCurve> {
    let started = Instant::now();
    let nk = plan.ks.len();
    let done: Vec<(Option<Vec<Row>>, CurvePoint, Spent)> = plan
        .lss
        .par_iter()
        .map(|&ls| {
            let r = one_ls(plan, ls);
            progress.inc(nk as u64);
            r
        })
        .collect();
    let mut rows = Vec::with_capacity(plan.n_candidates());
    let mut curve = Vec::with_capacity(plan.lss.len());
    let mut spent = Spent::default();
    let mut t_brute = 0.0;
    for (l, (r, point, s)) in done.into_iter().enumerate() {
        match r {
            Some(r) => rows.extend(r),
            None => {
                let t = Instant::now();
                rows.extend(brute(l * nk, (l + 1) * nk)?);
                t_brute += t.elapsed().as_secs_f64();
            }
        }
        curve.push(point);
        spent.rows += s.rows;
        spent.curve += s.curve;
    }
    let wall = started.elapsed().as_secs_f64() - t_brute;
    let own = spent.rows + spent.curve;
    let rows_share = if own > 0.0 { spent.rows / own } else { 0.5 };
    let t_rows = wall * rows_share;
    Ok((rows, curve, (t_rows + t_brute, wall - t_rows)))
}

/// One L_s in one pass over its task points: each point's terms and
/// [`crate::physics::pose_k_and_rest`] once (a block of points at a time), handed
/// to its rows' lines ([`LsLines`]) and its curve point ([`CurvePass`]); then the rows at every
/// k and the curve's searches. Its seconds: the pass and the rows count as the rows', the
/// curve's searches and its tensions at k_min as the curve's.
fn one_ls(plan: &SweepPlan, ls: f64) -> (Option<Vec<Row>>, CurvePoint, Spent) {
    let (mech, req) = (&plan.cfg.mechanism, &plan.cfg.requirements);
    let (tp, height) = plan.task_at(&Design { k: plan.ks[0], ls });
    let robot = RobotTerms::of(mech);
    let mut lines = LsLines::new(plan, ls);
    let t = Instant::now();
    let pass = PassPoints::of(&tp, &robot, &plan.dirs);
    let mut curve = CurvePass::new(pass.len(), &plan.dirs);
    pass.for_each_block(&robot, &plan.dirs, (mech, ls, req), |at, twin, b| {
        lines.add_block(at, twin, b);
        curve.add_block(at, twin, b);
    });
    let rows = lines.rows(&|j| tp.point(j), height);
    let rows_s = t.elapsed().as_secs_f64();
    let t = Instant::now();
    let point = curve.point(plan, ls, &tp, height);
    let spent = Spent {
        rows: rows_s,
        curve: t.elapsed().as_secs_f64(),
    };
    (rows, point, spent)
}
