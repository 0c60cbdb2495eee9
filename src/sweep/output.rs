//! Sweep rows, `sweep.csv`, the design rule and Pareto front, contour maps and `summary.json`
//! of the square case (the shard files and the merge: [`super::merge`]).

use super::plots::{design_map_view, design_overlays, shown_range};
use super::rows::{optimum, Row, SWEEP_HEADER};
use super::summary::{
    Candidate, CurveNote, DesignCurveRecord, ExactOptimum, GridOptimum, Margins, NoFeasibleDesign,
    Refined, SweepSummary, SweepTimings, WhyAtLargest,
};
use super::SweepPlan;
use crate::backend::{Backend, BackendInfo};
use crate::error::Result;
use crate::io::outdir::{write_file, OutputDir};
use crate::model::Design;
use crate::render::colormap::ColorScale;
use crate::render::contour::level_segments;
use crate::render::lines::{render_lines, LinePlot, Series};
use crate::render::{save_png, Legend, Raster, SLICE_SIZE};
use crate::ui::RunOptions;
use std::path::Path;

/// The rule's optimum with k continuous (`summary.json`'s `optimum_exact`): k_min of the L_s
/// with the least T_max over the continuous task ([`super::design::optimum`]).
pub fn exact_optimum(
    plan: &SweepPlan,
    curve: &[super::design::CurvePoint],
) -> Option<ExactOptimum> {
    super::design::optimum(curve, plan.min_height).map(|i| {
        let p = &curve[i];
        ExactOptimum {
            geometry: plan.space.geometry(i / plan.lss.len()),
            k: p.k_min,
            ls: p.ls,
            t_min: Some(p.t_min),
            t_max: Some(p.t_max),
            spring_force_max: None,
            best_capability: None,
            task_height: p.task_height,
            k_max: p.k_max.is_finite().then_some(p.k_max),
            k_attained: Some(p.k_min_attained),
            inside_requested_k_range: plan.requests_k(p.k_min),
            binding: Some(p.reason.clone()),
        }
    })
}

/// Why no candidate meets the rule (`summary.json`'s `no_feasible_design`): how many fail each
/// constraint (each geometry's candidates against its own requirements), and the "why" at the
/// candidate with the largest T_min (in its geometry).
pub fn diagnose(plan: &SweepPlan, rows: &[Row]) -> NoFeasibleDesign {
    let per = plan.per_geometry();
    let mut d = NoFeasibleDesign {
        candidates: rows.len(),
        task_not_reachable: 0,
        t_min_below_fmin: Some(0),
        t_max_above_fmax: None,
        accel_below_a: None,
        height_below_min: 0,
        feasible_but_too_low: 0,
        largest_t_min: None,
        why_at_largest_t_min: None,
    };
    for g in 0..plan.space.len() {
        let sub = plan.geometry(g);
        let req = &sub.cfg.requirements;
        let rows = &rows[g * per..(g + 1) * per];
        let count = |f: &dyn Fn(&Row) -> bool| rows.iter().filter(|r| f(r)).count();
        d.task_not_reachable += count(&|r| !r.task_reachable);
        *d.t_min_below_fmin.get_or_insert(0) += count(&|r| r.t_min.is_nan() || r.t_min < req.fmin);
        if let Some(f) = req.fmax {
            *d.t_max_above_fmax.get_or_insert(0) += count(&|r| r.t_max > f);
        }
        d.height_below_min += count(&|r| r.task_height < plan.min_height);
        d.feasible_but_too_low += count(&|r| r.feasible && r.task_height < plan.min_height);
    }
    let best = rows
        .iter()
        .enumerate()
        .filter(|(_, r)| r.t_min.is_finite())
        .max_by(|a, b| a.1.t_min.total_cmp(&b.1.t_min))
        .map(|(i, _)| i);
    if let Some(i) = best {
        let g = i / per;
        d.largest_t_min = Some(located(plan, &rows[i], i));
        d.why_at_largest_t_min = Some(why_at(&plan.geometry(g), &rows[i], i));
    }
    d
}

/// The candidate `rows[i]` of the whole sweep as the summary lists it: with its geometry.
pub fn located(plan: &SweepPlan, r: &Row, i: usize) -> Candidate {
    Candidate {
        geometry: plan.space.geometry(i / plan.per_geometry()),
        ..Candidate::of(r, i)
    }
}

/// What holds candidate `r` (index `i` of the whole sweep) back, on its geometry's plan: its
/// row's own counts and extremes ([`crate::why::Outcome`]), explained at their positions.
fn why_at(plan: &SweepPlan, r: &Row, i: usize) -> WhyAtLargest {
    let d = Design { k: r.k, ls: r.ls };
    let cfg = crate::model::Config {
        design: d,
        ..plan.cfg.clone()
    };
    let tp = plan.task.poses(&cfg.mechanism, &d, plan.grid);
    let found = |v: &crate::vec3::Vec3| (!v.x.is_nan()).then_some(*v);
    let outcome = crate::why::Outcome {
        n_masked: r.n_points,
        n_reachable: r.n_reachable,
        t_min: (r.t_min, found(&r.at[0])),
        t_max: (r.t_max, found(&r.at[1])),
    };
    WhyAtLargest {
        candidate: Box::new(Candidate {
            geometry: None,
            ..Candidate::of(r, i)
        }),
        findings: crate::why::explain(&cfg, &plan.dirs, &tp.as_poses(), &outcome),
    }
}

/// `--refine` over the whole sweep: [`refine`] on the geometry of the grid optimum (of the
/// exact optimum when the grid has none; the first geometry when neither exists).
pub fn refine_over_space(
    plan: &SweepPlan,
    be: &mut dyn Backend,
    rows: &[Row],
    curve: &[super::design::CurvePoint],
) -> Result<Refined> {
    if plan.space.is_empty() {
        return refine(plan, be, rows, curve);
    }
    let (per, nl) = (plan.per_geometry(), plan.lss.len());
    let g = optimum(rows, plan.min_height)
        .map(|o| o / per)
        .or_else(|| super::design::optimum(curve, plan.min_height).map(|j| j / nl))
        .unwrap_or(0);
    let sub = plan.geometry(g);
    let mut r = refine(
        &sub,
        be,
        &rows[g * per..(g + 1) * per],
        &curve[g * nl..(g + 1) * nl],
    )?;
    if let Refined::Found { optimum, .. } = &mut r {
        optimum.geometry = plan.space.geometry(g);
    }
    Ok(r)
}

/// Refines the optimum on a 9 × 9 local grid one original step either side, and searches
/// L_s along the exact curve (`--refine`).
pub fn refine(
    plan: &SweepPlan,
    be: &mut dyn Backend,
    rows: &[Row],
    curve: &[super::design::CurvePoint],
) -> Result<Refined> {
    let Some(o) = optimum(rows, plan.min_height) else {
        return Ok(Refined::Note {
            note: "no optimum to refine".into(),
            exact_ls_continuous: super::design::refine_ls(plan, be, curve)?,
        });
    };
    let step = |v: &[f64], x: f64| -> f64 {
        let i = v.iter().position(|&y| y == x).unwrap_or(0);
        let l = if i > 0 { x - v[i - 1] } else { 0.0 };
        let r = if i + 1 < v.len() { v[i + 1] - x } else { 0.0 };
        l.max(r)
    };
    let (dk, dl) = (step(&plan.ks, rows[o].k), step(&plan.lss, rows[o].ls));
    // Nine points one step either side, kept inside the requested range (the refined optimum
    // never leaves the range the user asked for).
    let span = |v: &[f64]| {
        let lo = v.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = v.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        (lo, hi)
    };
    let around = |x: f64, d: f64, (lo, hi): (f64, f64)| -> Vec<f64> {
        let (a, b) = ((x - d).max(lo), (x + d).min(hi));
        let mut v: Vec<f64> = (0..9).map(|i| a + (b - a) * i as f64 / 8.0).collect();
        v.dedup();
        v
    };
    let sub = SweepPlan {
        ks: around(rows[o].k, dk, span(&plan.ks)),
        lss: around(rows[o].ls, dl, span(&plan.lss)),
        ..plan.clone()
    };
    let sub_rows = super::evaluate(&sub, be, 0, sub.n_candidates(), &crate::progress::Silent)?;
    let exact_ls_continuous = super::design::refine_ls(plan, be, curve)?;
    Ok(match optimum(&sub_rows, plan.min_height) {
        Some(i) => Refined::Found {
            grid: [sub.ks.len(), sub.lss.len()],
            k_range: [sub.ks[0], sub.ks[sub.ks.len() - 1]],
            ls_range: [sub.lss[0], sub.lss[sub.lss.len() - 1]],
            optimum: Box::new(Candidate::of(&sub_rows[i], i)),
            exact_ls_continuous,
        },
        None => Refined::Note {
            note: "no feasible candidate on the refined grid".into(),
            exact_ls_continuous,
        },
    })
}

/// A contour map over (k, L_s) of one column, with the T_min = f_min contour, the feasible
/// set, the exact curve and both optima.
fn contour_map(
    plan: &SweepPlan,
    rows: &[Row],
    metric: &str,
    (opt, curve): (Option<usize>, &[super::design::CurvePoint]),
    path: &Path,
) -> Result<()> {
    let (rgb, _) = contour_image(plan, rows, metric, (opt, curve), ("", None))?;
    save_png(path, &rgb, SLICE_SIZE)
}

/// The colour range of a contour map of `metric` over `rows`: that of the candidates whose task
/// is reachable (of all where none is). Small multiples share the range of all their rows.
fn metric_range(rows: &[Row], metric: &str) -> (f64, f64) {
    let value = |r: &Row| if metric == "t_min" { r.t_min } else { r.t_max };
    let values: Vec<f64> = rows.iter().map(value).collect();
    let reachable: Vec<bool> = rows.iter().map(|r| r.task_reachable).collect();
    shown_range(&values, &reachable)
}

/// [`contour_map`]'s pixels, and where its data coordinates lie in them; `title` goes before
/// the title, `range` is the colour range (`None`: this map's own).
fn contour_image(
    plan: &SweepPlan,
    rows: &[Row],
    metric: &str,
    (opt, curve): (Option<usize>, &[super::design::CurvePoint]),
    (title, range): (&str, Option<(f64, f64)>),
) -> Result<(Vec<u8>, crate::render::PixelMap)> {
    let req = &plan.cfg.requirements;
    let (nu, nv) = (plan.ks.len(), plan.lss.len());
    let value = |r: &Row| if metric == "t_min" { r.t_min } else { r.t_max };
    let values: Vec<f64> = rows.iter().map(value).collect();
    let shown: Vec<bool> = values.iter().map(|v| v.is_finite()).collect();
    let reachable: Vec<bool> = rows.iter().map(|r| r.task_reachable).collect();
    let (lo, hi) = range.unwrap_or_else(|| metric_range(rows, metric));
    let tmin: Vec<f64> = rows.iter().map(|r| r.t_min).collect();
    let raster = Raster {
        nu,
        nv,
        values,
        shown,
    };
    let r = crate::io::readable;
    let marker = opt.map(|i| {
        (
            (rows[i].k, rows[i].ls),
            format!(
                ": k = {} N/m, L_s = {} m, T_max = {} N",
                r(rows[i].k),
                r(rows[i].ls),
                r(rows[i].t_max)
            ),
        )
    });
    let exact = super::design::optimum(curve, plan.min_height).map(|i| {
        let c = &curve[i];
        (
            (c.k_min, c.ls),
            format!(": k = {} N/m, T_max = {} N", r(c.k_min), r(c.t_max)),
        )
    });
    let k_curve: Vec<(f64, f64)> = curve.iter().map(|c| (c.ls, c.k_min)).collect();
    let feasible: Vec<bool> = rows.iter().map(|r| r.feasible).collect();
    let mut view = design_map_view(
        plan,
        format!(
            "{title}{} over the task workspace | a = {} | f_min = {} N | task: {}",
            if metric == "t_min" { "T_min" } else { "T_max" },
            req.accel,
            req.fmin,
            plan.task_text
        ),
        marker,
        format!("T_min = f_min = {} N", req.fmin),
    );
    view.segments_from_samples(&level_segments(&tmin, nu, nv, req.fmin), &raster);
    view.extras = design_overlays(plan, &reachable, &feasible, &k_curve, exact);
    let legend = if metric == "t_min" {
        Legend::Scale {
            scale: ColorScale::Diverging {
                min: lo.min(req.fmin),
                max: hi.max(req.fmin),
                center: req.fmin,
            },
            label: format!("T_min (N), white: {} N", req.fmin),
        }
    } else {
        Legend::Scale {
            scale: ColorScale::Sequential { min: lo, max: hi },
            label: "T_max (N)".into(),
        }
    };
    crate::render::render_slice_mapped(&view, &raster, &legend)
}

fn pareto_plot(
    plan: &SweepPlan,
    rows: &[Row],
    front: &[usize],
    opt: Option<usize>,
    path: &Path,
) -> Result<()> {
    let feasible: Vec<(f64, f64)> = rows
        .iter()
        .filter(|r| r.feasible)
        .map(|r| (r.task_height, r.t_max))
        .collect();
    let mut series = vec![
        Series {
            name: "feasible candidates".into(),
            data: feasible,
            points_only: true,
        },
        Series {
            name: "Pareto front".into(),
            data: front
                .iter()
                .map(|&i| (rows[i].task_height, rows[i].t_max))
                .collect(),
            points_only: false,
        },
    ];
    if let Some(i) = opt {
        series.push(Series {
            name: format!(
                "optimum (k = {:.0} N/m, L_s = {:.3} m)",
                rows[i].k, rows[i].ls
            ),
            data: vec![(rows[i].task_height, rows[i].t_max)],
            points_only: true,
        });
    }
    let plot = LinePlot {
        title: format!(
            "T_max against task height, feasible designs (a = {}, f_min = {} N)",
            plan.cfg.requirements.accel, plan.cfg.requirements.fmin
        ),
        x_label: "task height H (m)".into(),
        y_label: "T_max over the task (N)".into(),
        series,
        hlines: Vec::new(),
        vlines: vec![(
            plan.min_height,
            format!(" min height {} m", plan.min_height),
        )],
        x_categories: None,
        empty_message: format!(
            "no feasible design: none of the {} candidates keeps T_min ≥ \
                f_min\nwith every task \
                point reachable, so there is nothing to plot\n(why: \
                no_feasible_design in summary.json)",
            rows.len()
        ),
    };
    let size = (900, 640);
    save_png(path, &render_lines(&plot, size)?, size)
}

/// How the rows came to be: what ran them, how long it took, and `--refine`'s result.
pub struct HowRun {
    pub backends: Vec<BackendInfo>,
    pub timings: SweepTimings,
    pub refined: Option<Refined>,
}

/// Writes `sweep.csv`, `design_curve.csv` and the plots into `out` (staged), then
/// `summary.json` and commits (see [`crate::ui::finish`]); returns the summary.
pub fn finish(
    plan: &SweepPlan,
    rows: &[Row],
    curve: &[super::design::CurvePoint],
    out: OutputDir,
    how: HowRun,
    run: &RunOptions,
) -> Result<SweepSummary> {
    let summary = write(plan, rows, curve, &out, how)?;
    let target = out.target().to_path_buf();
    crate::ui::finish(out, &summary, run, |log, _| {
        report(log, plan, curve, &summary, &target)
    })?;
    Ok(summary)
}

/// The contour maps of a sweep (`t_min.png`, `t_max.png`: one map, or small multiples over a
/// design space) and the k_min plots of its axes; returns the files and the notes.
fn contour_maps(
    plan: &SweepPlan,
    rows: &[Row],
    curve: &[super::design::CurvePoint],
    opt: Option<usize>,
    out: &OutputDir,
) -> Result<(Vec<String>, Vec<String>)> {
    let space = &plan.space;
    let (per, nl) = (plan.per_geometry(), plan.lss.len());
    let mut plots = Vec::new();
    let mut notes = space.notes(&plan.cfg)?;
    use super::multiples::{figure, save_panels, Figure};
    match figure(plan) {
        Figure::Skip(note) => notes.push(note),
        Figure::Single => {
            // Both maps at once (their drawing and PNG encoding are most of a small sweep).
            let (a, b) = rayon::join(
                || contour_map(plan, rows, "t_min", (opt, curve), &out.file("t_min.png")),
                || contour_map(plan, rows, "t_max", (opt, curve), &out.file("t_max.png")),
            );
            a?;
            b?;
            plots.extend(["t_min.png".to_string(), "t_max.png".to_string()]);
        }
        Figure::Panels => {
            for m in ["t_min", "t_max"] {
                let range = Some(metric_range(rows, m));
                let panels = (0..space.len())
                    .map(|g| {
                        let (r, c) = (&rows[g * per..(g + 1) * per], &curve[g * nl..(g + 1) * nl]);
                        let title = format!("{} | ", space.label(g));
                        let opt = optimum(r, plan.min_height);
                        contour_image(&plan.geometry(g), r, m, (opt, c), (&title, range))
                            .map(|(rgb, _)| rgb)
                    })
                    .collect::<Result<Vec<_>>>()?;
                let what = if m == "t_min" { "T_min" } else { "T_max" };
                let path = out.file(&format!("{m}.png"));
                save_panels(plan, &panels, SLICE_SIZE, what, &path)?;
                plots.push(format!("{m}.png"));
            }
        }
    }
    if !space.is_empty() {
        plots.extend(super::multiples::k_min_plots(plan, curve, out)?);
    }
    Ok((plots, notes))
}

/// The files of a sweep and its summary.
fn write(
    plan: &SweepPlan,
    rows: &[Row],
    curve: &[super::design::CurvePoint],
    out: &OutputDir,
    how: HowRun,
) -> Result<SweepSummary> {
    let HowRun {
        backends,
        timings,
        refined,
    } = how;
    let req = &plan.cfg.requirements;
    let space = &plan.space;
    let (per, nl) = (plan.per_geometry(), plan.lss.len());
    let opt = optimum(rows, plan.min_height);
    let front = super::rows::pareto_over_space(rows, space, per);
    // The data files beside the figures (each figure's drawing and encoding is one thread's),
    // then, where no candidate is feasible, why (the task points of one candidate again, and
    // its unreachable ones sought: while the figures are still drawn).
    let (data, figures) = rayon::join(
        || -> Result<Option<NoFeasibleDesign>> {
            let csv = space.prefixed_csv(SWEEP_HEADER, Row::csv_lines(rows), per);
            write_file(&out.file("sweep.csv"), csv.as_bytes())?;
            // One row per (geometry, L_s): the geometry's values before the columns.
            let curve_csv = space.prefixed_text(&super::design::to_csv(curve), nl);
            write_file(&out.file("design_curve.csv"), curve_csv.as_bytes())?;
            Ok(opt.is_none().then(|| diagnose(plan, rows)))
        },
        || {
            rayon::join(
                || contour_maps(plan, rows, curve, opt, out),
                || pareto_plot(plan, rows, &front, opt, &out.file("pareto.png")),
            )
        },
    );
    let no_feasible_design = data?;
    let ((mut plots, mut notes), ()) = (figures.0?, figures.1?);
    plots.push("pareto.png".into());
    let exact = exact_optimum(plan, curve);
    let curve_notes: Vec<CurveNote> = curve
        .iter()
        .enumerate()
        .filter(|(_, p)| !p.feasible)
        .map(|(j, p)| CurveNote {
            geometry: space.geometry(j / nl),
            ls: p.ls,
            reason: p.reason.clone(),
        })
        .collect();
    let unusable = rows.iter().filter(|r| r.no_usable_point()).count();
    notes.extend(super::summary::no_usable_point_note(
        unusable,
        rows.len(),
        "t_min, t_max, accel_min",
    ));
    // A grid optimum feasible at its task points may still fail between them.
    if let Some(i) = opt {
        let (r, g) = (&rows[i], i / per);
        if let Some(c) = curve[g * nl..(g + 1) * nl].iter().find(|c| c.ls == r.ls) {
            let continuous = c.feasible.then_some((c.k_min, c.k_max, Some(c.k_min_at)));
            notes.extend(super::summary::off_continuous_note(
                (r.k, r.ls),
                continuous,
                &c.reason,
            ));
        }
    }
    let optimum = opt.map(|i| {
        let r = &rows[i];
        let req = space.config(&plan.cfg, i / per).requirements;
        GridOptimum {
            candidate: located(plan, r, i),
            margins: Margins::Tensions {
                t_min_minus_fmin: r.t_min - req.fmin,
                height_minus_min_height: r.task_height - plan.min_height,
                fmax_minus_t_max: req.fmax.map(|f| f - r.t_max),
            },
        }
    });
    Ok(SweepSummary {
        command: "sweep".into(),
        schema: crate::schema::SWEEP.into(),
        wsmap_version: env!("CARGO_PKG_VERSION").into(),
        model: "three cable groups (or three anchors) and the spring leg: the \
            square case, \
            unique tensions linear in k (docs/MODEL.md §4–7)"
            .into(),
        inputs: plan.inputs(),
        threads: timings.threads(),
        task: plan.task.describe(),
        fingerprint: plan.fingerprint(),
        backend: backends,
        timings_s: timings,
        rule: format!(
            "feasible (every task point reachable, T_min ≥ f_min = {} N{}) and \
            task \
            height ≥ {} m; least T_max{}",
            req.fmin,
            req.fmax
                .map_or(String::new(), |f| format!(", T_max ≤ f_max = {f} N")),
            plan.min_height,
            space.rule_note()
        ),
        candidates: rows.len(),
        feasible: rows.iter().filter(|r| r.feasible).count(),
        optimum,
        optimum_exact: exact,
        design_curve: DesignCurveRecord {
            file: "design_curve.csv".into(),
            method: "k_min(L_s) = the supremum over the continuous task of each position's \
                least feasible k (tensions are linear in k, docs/MODEL.md §7): \
                the task points' max-reduction (k_min_points, on the backend), \
                then local searches in f64 on the cylinder's faces, rim and \
                interior from the best points; k_max the infimum of the upper \
                ends, t_min and t_max the infimum and supremum over the task at \
                k_min, each with where it is attained; the optimum with k \
                continuous is at k_min of the L_s with the least t_max"
                .into(),
            infeasible: curve_notes,
        },
        no_feasible_design,
        pareto_front: Some(front.iter().map(|&i| located(plan, &rows[i], i)).collect()),
        refined,
        plots,
        notes,
    })
}

/// The lines a sweep prints on stderr: where it went, the exact and the grid optimum, or why
/// there is none.
fn report(
    log: &crate::ui::Log,
    plan: &SweepPlan,
    curve: &[super::design::CurvePoint],
    s: &SweepSummary,
    target: &Path,
) {
    log.info(format!(
        "sweep of {} candidates written to {}",
        s.candidates,
        target.display()
    ));
    if let Some(i) = super::design::optimum(curve, plan.min_height) {
        let p = &curve[i];
        let r = crate::io::readable;
        // k_min = 0 not attained: only k > 0 binds, every spring works and the softest wins.
        let k = if p.k_min == 0.0 && !p.k_min_attained {
            "k → 0 (any k > 0 works; T_max falls with k)".to_string()
        } else {
            format!("k = {} N/m", r(p.k_min))
        };
        let at = match plan.space.is_empty() {
            true => String::new(),
            false => format!(", {}", plan.space.label(i / plan.lss.len())),
        };
        let line = format!(
            "exact optimum (k continuous, design_curve.csv): {k} at L_s = {} \
                m{at} (T_max = {} \
                N)",
            r(p.ls),
            r(p.t_max)
        );
        match super::summary::k_range_note(p.k_min, p.k_max, &plan.ks) {
            Some((true, note)) => log.warn(format!("{line}, {note}")),
            Some((false, note)) => log.info(format!("{line}, {note}")),
            None => log.info(line),
        }
    }
    match (&s.optimum, &s.no_feasible_design) {
        (Some(o), _) => {
            let c = &o.candidate;
            let r = crate::io::readable;
            let at = match plan.space.is_empty() {
                true => String::new(),
                false => format!(", {}", plan.space.label(c.index / plan.per_geometry())),
            };
            log.info(format!(
                "design rule optimum: k = {} N/m, L_s = {} m{at} (T_min = {} N, \
                    T_max = {} N, \
                    task height {} m)",
                r(c.k),
                r(c.ls),
                r(c.t_min.unwrap_or(f64::NAN)),
                r(c.t_max.unwrap_or(f64::NAN)),
                r(c.task_height)
            ))
        }
        (None, Some(d)) => {
            log.info(format!(
                "no candidate meets the rule: {} of {} have T_min < f_min, {} \
                    leave task points \
                    unreachable, {} have task height < {} m{}",
                d.t_min_below_fmin.unwrap_or(0),
                s.candidates,
                d.task_not_reachable,
                d.height_below_min,
                plan.min_height,
                d.t_max_above_fmax
                    .map_or(String::new(), |n| format!(", {n} have T_max > f_max"))
            ));
            if let Some(WhyAtLargest { findings, .. }) = &d.why_at_largest_t_min {
                for f in findings {
                    log.info(format!(
                        "at the candidate with the largest T_min: {}",
                        f.line()
                    ));
                }
            }
        }
        (None, None) => {}
    }
    for n in s.notes.iter().filter(|n| super::summary::is_warning(n)) {
        log.warn(n);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::backend::cpu::CpuBackend;

    /// The sweep's T_min map read back from its PNG: at the centre of a candidate whose task is
    /// not fully reachable the hatch's ink is drawn, at a reachable candidate's it is not; the
    /// colour there is the scale's colour of its T_min, from a range over reachable candidates.
    #[test]
    fn unreachable_candidates_are_hatched_in_the_png() {
        let task = "cylinder:r=0.15,top=0.75,bottom=0.85";
        let plan = SweepPlan {
            cfg: Default::default(),
            dirs: crate::physics::Directions::Exact,
            ks: (0..16).map(|i| 200.0 + 380.0 * i as f64).collect(),
            lss: (0..24).map(|i| 0.3 + 0.05 * i as f64).collect(),
            task_text: task.into(),
            task: super::super::task::TaskSpec::parse(task).unwrap(),
            grid: 8,
            min_height: 0.05,
            space: Default::default(),
        };
        let mut be = CpuBackend::new();
        let hidden = crate::progress::Silent;
        let rows = super::super::evaluate_with(
            &plan,
            &mut be,
            0,
            plan.n_candidates(),
            &hidden,
            super::super::Method::Lines,
        )
        .unwrap();
        let curve = super::super::design::curve(&plan, &mut be).unwrap();
        let opt = optimum(&rows, plan.min_height);
        let (rgb, map) = contour_image(&plan, &rows, "t_min", (opt, &curve), ("", None)).unwrap();
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("t_min.png");
        save_png(&path, &rgb, SLICE_SIZE).unwrap();
        let img = image::open(&path).unwrap().to_rgb8();
        // Hatched: the 7 × 7 pixels about the cell's centre hold a stroke (antialiased ink,
        // far darker than the rest); a clear cell is one flat colour there.
        let ink = |iu: usize, iv: usize| {
            let (x, y) = map.pixel(plan.ks[iu], plan.lss[iv]);
            let lum: Vec<i32> = (-3..=3)
                .flat_map(|dy| (-3..=3).map(move |dx| (dx, dy)))
                .map(|(dx, dy)| {
                    let p = img.get_pixel((x + dx) as u32, (y + dy) as u32).0;
                    p.iter().map(|&c| i32::from(c)).sum()
                })
                .collect();
            lum.iter().max().unwrap() - lum.iter().min().unwrap() > 60
        };
        let nu = plan.ks.len();
        let (mut hatched, mut clear) = (0, 0);
        for (c, r) in rows.iter().enumerate() {
            let (iu, iv) = (c % nu, c / nu);
            // Away from the lines drawn over the cells: every neighbour in the same state.
            let same = |du: i64, dv: i64| {
                let (u, v) = (iu as i64 + du, iv as i64 + dv);
                u < 0
                    || v < 0
                    || u >= nu as i64
                    || v >= plan.lss.len() as i64
                    || (rows[v as usize * nu + u as usize].task_reachable == r.task_reachable
                        && rows[v as usize * nu + u as usize].feasible == r.feasible)
            };
            // (The legend covers the lower right, below L_s = 0.45 m in this plot.)
            let under_legend = plan.lss[iv] < 0.5;
            if under_legend || !(-1..=1).all(|du| (-1..=1).all(|dv| same(du, dv))) {
                continue;
            }
            assert_eq!(ink(iu, iv), !r.task_reachable, "candidate {c}: {r:?}");
            if r.task_reachable {
                clear += 1;
            } else {
                hatched += 1;
            }
        }
        assert!(hatched > 0 && clear > 0, "{hatched} hatched, {clear} clear");
    }
}
