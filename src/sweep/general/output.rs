//! A general robot's sweep written: the optima (grid and exact), `summary.json` (the one
//! [`SweepSummary`] shape, with a redundant robot's parts), the contour map, and the merge of
//! its shards.

use super::*;
use crate::sweep::output::HowRun;
use crate::sweep::summary::{
    BestCapability, Candidate, CurveNote, DesignCurveRecord, ExactOptimum, GridOptimum, Margins,
    NoFeasibleDesign, SweepSummary, SweepTimings,
};
/// The rule's choice among the rows: feasible, task height ≥ `min_height`, the least peak
/// spring force (the load the cables must hold; for three cables the paper's least T_max
/// picks the same k at each L_s, k_min); ties: the larger accel_min, then the first in
/// candidate order.
pub fn grid_optimum(rows: &[GeneralRow], min_height: f64) -> Option<usize> {
    rows.iter()
        .enumerate()
        .filter(|(_, r)| r.feasible && r.task_height >= min_height)
        .fold(None, |best: Option<usize>, (i, r)| match best {
            Some(b)
                if (rows[b].spring_force_max, -rows[b].accel_min)
                    <= (r.spring_force_max, -r.accel_min) =>
            {
                Some(b)
            }
            _ => Some(i),
        })
}

/// The exact optimum over the L_s values: k = k_min(L_s) (the softest spring that works, the
/// least push at that L_s) at the L_s with the least peak spring force (task height ≥
/// `min_height`; ties: the first).
pub fn exact_optimum(curve: &[GeneralCurvePoint], min_height: f64) -> Option<usize> {
    curve
        .iter()
        .enumerate()
        .filter(|(_, p)| p.feasible && p.task_height >= min_height)
        .fold(None, |best: Option<usize>, (i, p)| match best {
            Some(b) if curve[b].spring_force_max <= p.spring_force_max => Some(b),
            _ => Some(i),
        })
}

/// `summary.json`'s `optimum_exact`: [`exact_optimum`] with its numbers.
pub fn exact_optimum_record(plan: &SweepPlan, curve: &[GeneralCurvePoint]) -> Option<ExactOptimum> {
    exact_optimum(curve, plan.min_height).map(|i| {
        let p = &curve[i];
        let finite = |v: f64| v.is_finite().then_some(v);
        ExactOptimum {
            k: p.k_min,
            ls: p.ls,
            t_min: None,
            t_max: None,
            spring_force_max: Some(p.spring_force_max),
            best_capability: Some(BestCapability {
                k: finite(p.k_best),
                accel: finite(p.accel_best),
            }),
            task_height: p.task_height,
            k_max: finite(p.k_max),
            k_attained: None,
            inside_requested_k_range: plan.requests_k(p.k_min),
            binding: None,
            geometry: plan.space.geometry(i / plan.lss.len()),
        }
    })
}

/// What `summary.json` says of a redundant robot's rows and curve (and what the Python
/// module returns): the rule's optimum on the grid with its margins, the exact optimum, and
/// why no candidate meets the rule when none does.
pub struct Results {
    pub optimum: Option<GridOptimum>,
    pub optimum_exact: Option<ExactOptimum>,
    pub no_feasible_design: Option<NoFeasibleDesign>,
}

/// [`Results`] of `rows` and `curve` (each geometry's candidates against its own
/// requirements).
pub fn results(plan: &SweepPlan, rows: &[GeneralRow], curve: &[GeneralCurvePoint]) -> Results {
    let per = plan.per_geometry();
    let space = &plan.space;
    let accel = |g: usize| space.config(&plan.cfg, g).requirements.accel.value;
    let opt = grid_optimum(rows, plan.min_height);
    let optimum = opt.map(|i| {
        let r = &rows[i];
        GridOptimum {
            candidate: Candidate {
                geometry: space.geometry(i / per),
                ..Candidate::of_general(r, i)
            },
            margins: Margins::Capability {
                accel_min_minus_a: r.accel_min - accel(i / per),
                height_minus_min_height: r.task_height - plan.min_height,
            },
        }
    });
    let reachable = |r: &GeneralRow| r.n_points > 0 && r.n_reachable == r.n_points;
    let count = |f: &dyn Fn(&GeneralRow) -> bool| rows.iter().filter(|r| f(r)).count();
    let no_feasible_design = opt.is_none().then(|| NoFeasibleDesign {
        candidates: rows.len(),
        task_not_reachable: count(&|r| !reachable(r)),
        t_min_below_fmin: None,
        t_max_above_fmax: None,
        accel_below_a: Some(count(&|r| reachable(r) && !r.feasible)),
        height_below_min: count(&|r| r.task_height < plan.min_height),
        feasible_but_too_low: count(&|r| r.feasible && r.task_height < plan.min_height),
        largest_t_min: None,
        why_at_largest_t_min: None,
    });
    Results {
        optimum,
        optimum_exact: exact_optimum_record(plan, curve),
        no_feasible_design,
    }
}

/// Refuses what a general robot's sweep does not do (rather than ignore it; a robot without
/// a leg is refused by `SweepPlan::new`).
pub fn check(job: &SweepRun) -> Result<()> {
    job.plan.dirs.exact_for_general_robot("--dirs", "swept")?;
    if job.refine {
        return Err(Error::input(
            "--refine: a general cable robot's design curve is exact in k \
            already (design_curve.csv: k_min, k_max, k_best per L_s); \
            refining L_s continuously applies to the three-group model so far",
        ));
    }
    Ok(())
}

/// The accel_min contour map over (k, L_s), with the accel_min = a contour and the optimum.
fn contour(
    plan: &SweepPlan,
    rows: &[GeneralRow],
    (opt, curve): (Option<usize>, &[GeneralCurvePoint]),
    path: &std::path::Path,
) -> Result<()> {
    let rgb = contour_image(plan, rows, (opt, curve), ("", None))?;
    save_png(path, &rgb, SLICE_SIZE)
}

/// The colour range of the accel_min map over `rows`: that of the candidates whose every task
/// point is reachable (small multiples share the range of all their rows).
fn accel_range(rows: &[GeneralRow]) -> (f64, f64) {
    let values: Vec<f64> = rows.iter().map(|r| r.accel_min).collect();
    let reachable: Vec<bool> = rows
        .iter()
        .map(|r| r.n_points > 0 && r.n_reachable == r.n_points)
        .collect();
    crate::sweep::plots::shown_range(&values, &reachable)
}

/// [`contour`]'s pixels; `title` goes before the title, `range` is the colour range (`None`:
/// this map's own).
fn contour_image(
    plan: &SweepPlan,
    rows: &[GeneralRow],
    (opt, curve): (Option<usize>, &[GeneralCurvePoint]),
    (title, range): (&str, Option<(f64, f64)>),
) -> Result<Vec<u8>> {
    let req = &plan.cfg.requirements;
    let (nu, nv) = (plan.ks.len(), plan.lss.len());
    let values: Vec<f64> = rows.iter().map(|r| r.accel_min).collect();
    // In colour: the candidates whose every task point is reachable.
    let reachable: Vec<bool> = rows
        .iter()
        .map(|r| r.n_points > 0 && r.n_reachable == r.n_points)
        .collect();
    let (lo, hi) = range.unwrap_or_else(|| accel_range(rows));
    let a = req.accel.value;
    let raster = Raster {
        nu,
        nv,
        shown: values.iter().map(|v| v.is_finite()).collect(),
        values: values.clone(),
    };
    let rd = crate::io::readable;
    let marker = opt.map(|i| {
        let r = &rows[i];
        (
            (r.k, r.ls),
            format!(
                ": k = {} N/m, L_s = {} m, peak spring force {} N",
                rd(r.k),
                rd(r.ls),
                rd(r.spring_force_max)
            ),
        )
    });
    let exact = exact_optimum(curve, plan.min_height).map(|i| {
        let c = &curve[i];
        (
            (c.k_min, c.ls),
            format!(
                ": k = {} N/m, peak spring force {} N",
                rd(c.k_min),
                rd(c.spring_force_max)
            ),
        )
    });
    let k_curve: Vec<(f64, f64)> = curve.iter().map(|c| (c.ls, c.k_min)).collect();
    let feasible: Vec<bool> = rows.iter().map(|r| r.feasible).collect();
    let mut view = crate::sweep::plots::design_map_view(
        plan,
        format!(
            "{title}least capability over the task | {} cables and the leg | a \
                = {} | task: {}",
            plan.cfg.anchors().len(),
            req.accel,
            plan.task_text
        ),
        marker,
        format!("accel_min = a = {} m/s²", num(a)),
    );
    view.segments_from_samples(&level_segments(&values, nu, nv, a), &raster);
    view.extras =
        crate::sweep::plots::design_overlays(plan, &reachable, &feasible, &k_curve, exact);
    let legend = Legend::Scale {
        scale: ColorScale::Diverging {
            min: lo.min(a),
            max: hi.max(a),
            center: a,
        },
        label: format!("accel_min (m/s²), white: a = {}", num(a)),
    };
    render_slice(&view, &raster, &legend)
}

/// The whole sweep of a general robot into `out` (staged: all or nothing).
pub fn run_on(job: &SweepRun, be: &mut dyn Backend, out: OutputDir) -> Result<SweepSummary> {
    check(job)?;
    let started = Instant::now();
    let plan = &job.plan;
    let pb = crate::ui::progress_bar(plan.n_candidates() as u64, job.run.quiet, "candidates");
    let GeneralSweep {
        rows,
        curve,
        method,
        seconds: (evaluate, design_curve),
    } = compute_over_space(plan, be, job.method, &pb)?;
    pb.finish_and_clear();
    let how = HowRun {
        backends: vec![be.info()],
        timings: SweepTimings::Run {
            method,
            evaluate,
            design_curve,
            // As the square case's: the computation's, before any file is written.
            total: started.elapsed().as_secs_f64(),
            candidate_positions_per_s: rows.iter().map(|r| r.n_points as f64).sum::<f64>()
                / evaluate,
        },
        refined: None,
    };
    write(plan, (&rows, curve), how, out, &job.run)
}

/// What the shards of a merged sweep record.
pub struct Merged {
    pub shards: usize,
    pub threads_per_shard: Vec<usize>,
    pub backends: Vec<BackendInfo>,
}

/// `wsmap merge` of a general robot's shards: the files from the gathered rows (byte-identical
/// to the unsharded run's `sweep.csv` and `design_curve.csv`), the curve recomputed (f64).
pub fn write_merged(
    plan: &SweepPlan,
    rows: Vec<GeneralRow>,
    m: Merged,
    out: OutputDir,
    run: &crate::ui::RunOptions,
) -> Result<SweepSummary> {
    let curve = curve_over_space(plan);
    let how = HowRun {
        backends: m.backends,
        timings: SweepTimings::Merged {
            shards: m.shards,
            threads_per_shard: m.threads_per_shard,
        },
        refined: None,
    };
    write(plan, (&rows, curve), how, out, run)
}

/// The accel_min map of a general robot's sweep (one map, or small multiples over a design
/// space) and the k_min plots of its axes; returns the files and the notes.
fn contour_maps(
    plan: &SweepPlan,
    rows: &[GeneralRow],
    curve: &[GeneralCurvePoint],
    opt: Option<usize>,
    out: &OutputDir,
) -> Result<(Vec<String>, Vec<String>)> {
    let space = &plan.space;
    let (per, nl) = (plan.per_geometry(), plan.lss.len());
    let (mut plots, mut notes) = (Vec::new(), space.notes(&plan.cfg)?);
    use crate::sweep::multiples::{figure, save_panels, Figure};
    match figure(plan) {
        Figure::Skip(note) => notes.push(note),
        Figure::Single => {
            contour(plan, rows, (opt, curve), &out.file("accel_min.png"))?;
            plots.push("accel_min.png".to_string());
        }
        Figure::Panels => {
            let range = Some(accel_range(rows));
            let panels = (0..space.len())
                .map(|g| {
                    let (r, c) = (&rows[g * per..(g + 1) * per], &curve[g * nl..(g + 1) * nl]);
                    let title = format!("{} | ", space.label(g));
                    let opt = grid_optimum(r, plan.min_height);
                    contour_image(&plan.geometry(g), r, (opt, c), (&title, range))
                })
                .collect::<Result<Vec<_>>>()?;
            let path = out.file("accel_min.png");
            save_panels(plan, &panels, SLICE_SIZE, "accel_min", &path)?;
            plots.push("accel_min.png".to_string());
        }
    }
    if !space.is_empty() {
        let best: Vec<Option<f64>> = (0..space.len())
            .map(|g| {
                let c = &curve[g * nl..(g + 1) * nl];
                exact_optimum(c, plan.min_height).map(|j| c[j].k_min)
            })
            .collect();
        let overall = exact_optimum(curve, plan.min_height).map(|j| j / nl);
        plots.extend(crate::sweep::multiples::k_min_plots_of(
            plan, &best, overall, out,
        )?);
    }
    Ok((plots, notes))
}

/// The files of a general sweep from its rows and curve, and its summary.
fn write(
    plan: &SweepPlan,
    (rows, curve): (&[GeneralRow], Vec<GeneralCurvePoint>),
    how: HowRun,
    out: OutputDir,
    run: &crate::ui::RunOptions,
) -> Result<SweepSummary> {
    let space = &plan.space;
    let (per, nl) = (plan.per_geometry(), plan.lss.len());
    let csv = space.prefixed_csv(
        GENERAL_SWEEP_HEADER,
        rows.iter().map(GeneralRow::to_csv),
        per,
    );
    write_file(&out.file("sweep.csv"), csv.as_bytes())?;
    // One row per (geometry, L_s): the geometry's values before the columns.
    let curve_text = space.prefixed_text(&curve_csv(&curve), nl);
    write_file(&out.file("design_curve.csv"), curve_text.as_bytes())?;
    let opt = grid_optimum(rows, plan.min_height);
    let (plots, mut notes) = contour_maps(plan, rows, &curve, opt, &out)?;
    let unusable = rows.iter().filter(|r| r.accel_min.is_nan()).count();
    notes.extend(crate::sweep::summary::no_usable_point_note(
        unusable,
        rows.len(),
        "accel_min",
    ));
    // A grid optimum feasible at its task points may still fail between them.
    if let Some(i) = opt {
        let (r, g) = (&rows[i], i / per);
        if let Some(c) = curve[g * nl..(g + 1) * nl].iter().find(|c| c.ls == r.ls) {
            let continuous = c.feasible.then_some((c.k_min, c.k_max, None));
            let reason = c.reason.as_deref().unwrap_or("");
            notes.extend(crate::sweep::summary::off_continuous_note(
                (r.k, r.ls),
                continuous,
                reason,
            ));
        }
    }
    let Results {
        optimum,
        optimum_exact,
        no_feasible_design,
    } = results(plan, rows, &curve);
    let infeasible = (curve.iter().enumerate())
        .filter(|(_, p)| !p.feasible)
        .map(|(j, p)| CurveNote {
            geometry: space.geometry(j / nl),
            ls: p.ls,
            reason: p.reason.clone().unwrap_or_default(),
        })
        .collect();
    let cfg = &plan.cfg;
    let timings = how.timings;
    let summary = SweepSummary {
        command: "sweep".into(),
        schema: crate::schema::SWEEP.into(),
        wsmap_version: env!("CARGO_PKG_VERSION").into(),
        model: format!(
            "{} cables and the spring leg: a redundant robot, exact capability \
                by hyperplane \
                shifting, linear in k per facet (docs/MODEL.md §10.5)",
            cfg.cables.cables.len()
        ),
        inputs: plan.inputs(),
        threads: timings.threads(),
        task: plan.task.describe(),
        fingerprint: plan.fingerprint(),
        backend: how.backends,
        timings_s: timings,
        rule: format!(
            "feasible (every task point inside the leg's limits with accel_max \
                ≥ a = {} in \
                every direction, tensions in [{}, {}] N) and task height ≥ {} m; \
                the least peak spring force k (L_s + S − min |p|) over the task, \
                which the cables must hold (ties: the larger accel_min, then the \
                first candidate, L_s outer, k inner); exactly: k = k_min(L_s) at \
                the L_s with the least peak force{}",
            cfg.requirements.accel,
            cfg.requirements.fmin,
            cfg.requirements.fmax.map_or("∞".to_string(), num),
            plan.min_height,
            space.rule_note()
        ),
        candidates: rows.len(),
        feasible: rows.iter().filter(|r| r.feasible).count(),
        optimum,
        optimum_exact,
        design_curve: DesignCurveRecord {
            file: "design_curve.csv".into(),
            method: "k_min(L_s), k_max(L_s): the intersection over the task of each \
                position's \
                feasible k interval (every facet's capability is a line in k, \
                docs/MODEL.md §10.5), the ends refined on the continuous \
                cylinder's faces, rim and interior from the best points; \
                spring_force_max the leg's peak push at k_min; k_best, accel_best \
                the peak of the concave least capability on [k_min, k_max]; the \
                optimum with k continuous is k_min at the L_s with the least peak \
                force"
                .into(),
            infeasible,
        },
        no_feasible_design,
        pareto_front: None,
        refined: how.refined,
        plots,
        notes,
    };
    let target = out.target().to_path_buf();
    crate::ui::finish(out, &summary, run, |log, _| {
        report(log, plan, &curve, &summary, &target)
    })?;
    Ok(summary)
}

/// The lines a general robot's sweep prints on stderr: where it went, the exact optimum or
/// that there is none, the warnings among the notes.
fn report(
    log: &crate::ui::Log,
    plan: &SweepPlan,
    curve: &[GeneralCurvePoint],
    s: &SweepSummary,
    target: &std::path::Path,
) {
    let space = &plan.space;
    log.info(format!(
        "{} candidates ({} feasible) of the {}-cable robot written to {}",
        s.candidates,
        s.feasible,
        plan.cfg.cables.cables.len(),
        target.display()
    ));
    match (&s.optimum_exact, exact_optimum(curve, plan.min_height)) {
        (Some(e), Some(j)) => {
            let r = crate::io::readable;
            let at = match &e.geometry {
                Some(_) => format!(", {}", space.label(j / plan.lss.len())),
                None => String::new(),
            };
            let line = format!(
                "exact optimum: k = {} N/m at L_s = {} m{at} (peak spring force {} \
                    N; feasible \
                    k up to {} N/m)",
                r(e.k),
                r(e.ls),
                r(e.spring_force_max.unwrap_or(f64::NAN)),
                e.k_max.map_or("∞".into(), r)
            );
            let k_max = e.k_max.unwrap_or(f64::INFINITY);
            match crate::sweep::summary::k_range_note(e.k, k_max, &plan.ks) {
                Some((true, note)) => log.warn(format!("{line}, {note}")),
                Some((false, note)) => log.info(format!("{line}, {note}")),
                None => log.info(line),
            }
        }
        _ => log.warn(
            "no L_s value has a stiffness that makes every task point feasible \
            (design_curve.csv and summary.json say why for each)",
        ),
    }
    for n in s
        .notes
        .iter()
        .filter(|n| crate::sweep::summary::is_warning(n))
    {
        log.warn(n);
    }
}
