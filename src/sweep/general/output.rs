//! A general robot's sweep written: the optima (grid and exact), `summary.json`
//! ([`GeneralSweepSummary`]), the contour map, and the merge of its shards.

use super::*;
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
pub fn exact_optimum_record(
    plan: &SweepPlan,
    curve: &[GeneralCurvePoint],
) -> Option<GeneralExactOptimum> {
    exact_optimum(curve, plan.min_height).map(|i| {
        let p = &curve[i];
        GeneralExactOptimum {
            k: p.k_min,
            ls: p.ls,
            spring_force_max: p.spring_force_max,
            k_best: p.k_best.is_finite().then_some(p.k_best),
            accel_best: p.accel_best.is_finite().then_some(p.accel_best),
            k_max: p.k_max.is_finite().then_some(p.k_max),
            task_height: p.task_height,
            inside_requested_k_range: plan.requests_k(p.k_min),
            geometry: plan.space.geometry(i / plan.lss.len()),
        }
    })
}

/// `summary.json` of a general robot's sweep.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct GeneralSweepSummary {
    pub command: String,
    /// Which summary this is, and its version ([`crate::schema`]).
    #[serde(default)]
    pub schema: String,
    pub wsmap_version: String,
    pub model: String,
    pub config: crate::model::Config,
    pub ks: Vec<f64>,
    pub lss: Vec<f64>,
    /// The design-space axes (absent for a (k, L_s) sweep), as the closed form's
    /// `inputs.axes`.
    #[serde(default, skip_serializing_if = "crate::sweep::space::Space::is_empty")]
    pub axes: crate::sweep::space::Space,
    pub task: String,
    pub grid: usize,
    pub min_height: f64,
    /// How the rows were computed (`None` for a merge: each shard chose).
    pub method: Option<Method>,
    /// What ran them (one per shard for a merge).
    pub backends: Vec<BackendInfo>,
    /// The number of shards merged, if any.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub shards: Option<usize>,
    pub rule: String,
    pub candidates: usize,
    pub feasible: usize,
    pub optimum: Option<GeneralRow>,
    /// The grid optimum's geometry (absent without axes).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub optimum_geometry: Option<crate::sweep::summary::Geometry>,
    pub optimum_exact: Option<GeneralExactOptimum>,
    pub design_curve: Vec<GeneralCurvePoint>,
    pub plots: Vec<String>,
    pub notes: Vec<String>,
    pub seconds: f64,
}

/// The rule's optimum with k continuous: k = k_min at the best L_s.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct GeneralExactOptimum {
    pub k: f64,
    pub ls: f64,
    pub spring_force_max: f64,
    /// The stiffness with the largest guaranteed capability at that L_s and the capability
    /// (`None`: it grows without bound, no f_max).
    pub k_best: Option<f64>,
    pub accel_best: Option<f64>,
    /// `None`: unbounded.
    pub k_max: Option<f64>,
    pub task_height: f64,
    pub inside_requested_k_range: bool,
    /// The values of the design-space axes at this optimum (absent without axes).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub geometry: Option<crate::sweep::summary::Geometry>,
}

/// Refuses what a general robot's sweep does not do (rather than ignore it; a robot without
/// a leg is refused by `SweepPlan::new`).
pub fn check(job: &SweepRun) -> Result<()> {
    job.plan.dirs.exact_for_general_robot("--dirs", "swept")?;
    if job.refine {
        return Err(Error::input("--refine: a general cable robot's design curve is exact in k \
            already (design_curve.csv: k_min, k_max, k_best per L_s); refining L_s continuously applies to the three-group model so far"));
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
            "{title}least capability over the task | {} cables and the leg | a = {} | task: {}",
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
pub fn run_on(job: &SweepRun, be: &mut dyn Backend, out: OutputDir) -> Result<GeneralSweepSummary> {
    check(job)?;
    let started = Instant::now();
    let plan = &job.plan;
    let pb = crate::ui::progress_bar(plan.n_candidates() as u64, job.run.quiet, "candidates");
    let GeneralSweep {
        rows,
        curve,
        method,
    } = compute_over_space(plan, be, job.method, &pb)?;
    pb.finish_and_clear();
    let how = HowRun {
        method: Some(method),
        backends: vec![be.info()],
        shards: None,
        started,
    };
    write(plan, (&rows, curve), how, out, &job.run)
}

/// What the shards of a merged sweep record.
pub struct Merged {
    pub shards: usize,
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
) -> Result<GeneralSweepSummary> {
    let started = Instant::now();
    let curve = curve_over_space(plan);
    let how = HowRun {
        method: None,
        backends: m.backends,
        shards: Some(m.shards),
        started,
    };
    write(plan, (&rows, curve), how, out, run)
}

/// How the rows were made, for the summary.
struct HowRun {
    method: Option<Method>,
    backends: Vec<BackendInfo>,
    shards: Option<usize>,
    started: Instant,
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
) -> Result<GeneralSweepSummary> {
    let started = how.started;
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
    let exact = exact_optimum_record(plan, &curve);
    let cfg = &plan.cfg;
    let summary = GeneralSweepSummary {
        command: "sweep".into(),
        schema: crate::schema::SWEEP_CABLES.into(),
        wsmap_version: env!("CARGO_PKG_VERSION").into(),
        model: format!(
            "general translational cable robot: {} cables and the spring leg; exact capability \
                by hyperplane shifting, linear in k per facet (docs/MODEL.md §10.5)",
            cfg.cables.cables.len()
        ),
        config: cfg.clone(),
        ks: plan.ks.clone(),
        lss: plan.lss.clone(),
        axes: space.clone(),
        task: plan.task.describe(),
        grid: plan.grid,
        min_height: plan.min_height,
        method: how.method,
        backends: how.backends,
        shards: how.shards,
        rule: format!(
            "feasible (every task point inside the leg's limits with accel_max ≥ a = {} in \
                every direction, tensions in [{}, {}] N) and task height ≥ {} m; the least peak spring force k (L_s + S − min |p|) over the task, which the cables must hold (ties: the larger accel_min, then the first candidate, L_s outer, k inner); exactly: k = k_min(L_s) at the L_s with the least peak force{}",
            cfg.requirements.accel,
            cfg.requirements.fmin,
            cfg.requirements.fmax.map_or("∞".to_string(), num),
            plan.min_height,
            space.rule_note()
        ),
        candidates: rows.len(),
        feasible: rows.iter().filter(|r| r.feasible).count(),
        optimum: opt.map(|i| rows[i].clone()),
        optimum_geometry: opt.and_then(|i| space.geometry(i / per)),
        optimum_exact: exact,
        design_curve: curve,
        plots,
        notes,
        seconds: started.elapsed().as_secs_f64(),
    };
    let target = out.target().to_path_buf();
    crate::ui::finish(out, &summary, run, |log, _| {
        log.info(format!(
            "{} candidates ({} feasible) of the {}-cable robot written to {}",
            summary.candidates,
            summary.feasible,
            cfg.cables.cables.len(),
            target.display()
        ));
        match &summary.optimum_exact {
            Some(e) => {
                let r = crate::io::readable;
                let at = match &e.geometry {
                    Some(_) => format!(
                        ", {}",
                        space.label(
                            exact_optimum(&summary.design_curve, plan.min_height)
                                .map_or(0, |j| j / nl)
                        )
                    ),
                    None => String::new(),
                };
                let line = format!(
                    "exact optimum: k = {} N/m at L_s = {} m{at} (peak spring force {} N; \
                        feasible k up to {} N/m)",
                    r(e.k),
                    r(e.ls),
                    r(e.spring_force_max),
                    e.k_max.map_or("∞".into(), r)
                );
                let k_max = e.k_max.unwrap_or(f64::INFINITY);
                match crate::sweep::summary::k_range_note(e.k, k_max, &plan.ks) {
                    Some((true, note)) => log.warn(format!("{line}, {note}")),
                    Some((false, note)) => log.info(format!("{line}, {note}")),
                    None => log.info(line),
                }
            }
            None => log.warn(
                "no L_s value has a stiffness that makes every task point feasible \
                (design_curve.csv and summary.json say why for each)",
            ),
        }
        for n in summary
            .notes
            .iter()
            .filter(|n| crate::sweep::summary::is_warning(n))
        {
            log.warn(n);
        }
    })?;
    Ok(summary)
}
