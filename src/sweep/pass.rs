//! The CPU sweep in one pass over the L_s values ([`rows_and_curve`]): each L_s's pose terms
//! ([`super::task::TaskTerms`], everything at a pose that does not depend on k, docs/MODEL.md
//! §7) are computed once and shared by its rows (the lines in k, [`super::lines`]) and its
//! design-curve point ([`super::design::point_from_terms`]), instead of once for the rows and
//! five times for the curve.

use super::design::CurvePoint;
use super::rows::Row;
use super::task::TaskTerms;
use super::SweepPlan;
use crate::error::Result;
use crate::model::Design;
use rayon::prelude::*;
use std::time::Instant;

/// What one L_s took, thread seconds: its rows and its curve point (the task and its pose
/// terms, shared by both, are split between them in the same proportion).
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
/// split between rows and curve in proportion to the thread time each took (the pose terms
/// shared in proportion too).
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
            let (tp, height) = plan.task_at(&Design { k: plan.ks[0], ls });
            let terms = TaskTerms::of(&plan.cfg.mechanism, &plan.dirs, &tp.0);
            let mut spent = Spent::default();
            let t = Instant::now();
            let rows =
                super::lines::rows_for_ls(plan, ls, &plan.ks, &tp.as_poses(), height, &terms);
            spent.rows = t.elapsed().as_secs_f64();
            let t = Instant::now();
            let point = super::design::point_from_terms(plan, ls, &tp.0, height, &terms);
            spent.curve = t.elapsed().as_secs_f64();
            progress.inc(nk as u64);
            (rows, point, spent)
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
