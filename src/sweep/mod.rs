//! `wsmap sweep`: many (k, L_s) candidates at once over a task workspace, the paper's design
//! rule and the Pareto front, contour maps, and sharded runs merged by `wsmap merge`.
//!
//! Candidates are the product L_s × k in a fixed order (L_s outer, k inner); candidate c is
//! row c of `sweep.csv`. Shards take contiguous blocks of that order, so `merge` rebuilds the
//! unsharded `sweep.csv` byte for byte.

pub mod continuous;
pub mod design;
pub mod general;
pub mod inputs;
pub mod lines;
pub mod merge;
pub mod multiples;
pub mod output;
pub mod pass;
pub mod plots;
pub mod rows;
pub mod shard;
pub mod space;
pub mod summary;
pub mod task;
pub mod values;

use crate::backend::{self, Backend, EvalJob};
use crate::error::{Error, Result};
use crate::model::{Config, Design};
use crate::physics::{Directions, Vec3};
use crate::ui::RunOptions;
use rows::Row;
use std::time::Instant;
use task::TaskSpec;

/// Everything that defines a sweep's rows (the shard fingerprint covers all of it).
#[derive(Clone, Debug)]
pub struct SweepPlan {
    pub cfg: Config,
    pub dirs: Directions,
    pub ks: Vec<f64>,
    pub lss: Vec<f64>,
    pub task_text: String,
    pub task: TaskSpec,
    pub grid: usize,
    pub min_height: f64,
    /// The mechanism and requirement parameters with several values (empty: a (k, L_s) sweep
    /// of `cfg` alone). Each geometry's (k, L_s) sweep runs on [`SweepPlan::geometry`].
    pub space: space::Space,
}

impl SweepPlan {
    /// Candidates of the whole sweep: geometries × L_s × k.
    pub fn n_candidates(&self) -> usize {
        self.space.len() * self.per_geometry()
    }

    /// Candidates of one geometry: L_s × k.
    pub fn per_geometry(&self) -> usize {
        self.ks.len() * self.lss.len()
    }

    /// The (k, L_s) sweep of geometry `g`: its configuration, no axes.
    pub fn geometry(&self, g: usize) -> SweepPlan {
        SweepPlan {
            cfg: self.space.config(&self.cfg, g),
            space: space::Space::default(),
            ..self.clone()
        }
    }

    /// Candidate c of one geometry: L_s index c / n_k, k index c % n_k (of the whole sweep:
    /// its place in its geometry, c % [`per_geometry`](Self::per_geometry)).
    pub fn design(&self, c: usize) -> Design {
        let c = c % self.per_geometry();
        Design {
            k: self.ks[c % self.ks.len()],
            ls: self.lss[c / self.ks.len()],
        }
    }

    /// The task positions for `design` (they depend on its L_s only for the inscribed task) and
    /// the task height, m.
    pub fn task_at(&self, design: &Design) -> (task::TaskPoses, f64) {
        let mech = &self.cfg.mechanism;
        let tp = self.task.poses(mech, design, self.grid);
        let height = self.task.height_of(mech, design, &tp);
        (tp, height)
    }

    /// Whether `k` lies within the requested k values' range.
    pub fn requests_k(&self, k: f64) -> bool {
        let (lo, hi) = values::span(&self.ks);
        k >= lo && k <= hi
    }

    /// The inputs as stored in shards and summaries.
    pub fn inputs(&self) -> inputs::SweepInputs {
        inputs::SweepInputs::of(self)
    }

    /// The inputs' fingerprint (over their values, see [`inputs::SweepInputs::fingerprint`]).
    pub fn fingerprint(&self) -> String {
        self.inputs().fingerprint()
    }
}

/// A sweep as a command runs it: the rows' definition and how to run and write them.
#[derive(Clone, Debug)]
pub struct SweepRun {
    pub plan: SweepPlan,
    pub method: Method,
    /// `--refine`: refine the grid optimum locally and search L_s along the exact curve.
    pub refine: bool,
    /// `--shard-index`, `--shard-count` (the Slurm array variables are read when run).
    pub shard_index: Option<usize>,
    pub shard_count: Option<usize>,
    /// `--merge OUT`: merge this sweep's shards (in `target`) into OUT instead of running.
    pub merge_into: Option<std::path::PathBuf>,
    /// `--allow-mixed` with `--merge`.
    pub allow_mixed: bool,
    pub target: std::path::PathBuf,
    pub run: RunOptions,
}

impl SweepRun {
    /// A shard was asked for: `--shard-index`/`--shard-count`, or a job array's index
    /// (Slurm's `SLURM_ARRAY_TASK_ID`, a Kubernetes indexed job's `JOB_COMPLETION_INDEX`).
    pub fn sharded(&self) -> bool {
        let env = |k: &str| std::env::var_os(k).is_some();
        self.shard_index.is_some()
            || self.shard_count.is_some()
            || env("SLURM_ARRAY_TASK_ID")
            || env("JOB_COMPLETION_INDEX")
            || std::env::var("SLURM_STEP_NUM_TASKS")
                .is_ok_and(|n| n.trim().parse::<u64>().map_or(true, |n| n > 1))
    }
}

impl SweepPlan {
    /// Checks the parts of a plan its fields cannot check themselves.
    pub fn new(
        cfg: Config,
        dirs: Directions,
        ks: Vec<f64>,
        lss: Vec<f64>,
        task_text: String,
        grid: usize,
        min_height: f64,
    ) -> Result<SweepPlan> {
        cfg.validate()?;
        if !cfg.cables.has_leg() {
            return Err(Error::input(format!(
                "mechanism.leg = false: this {}-cable robot has no spring leg, so there is no k \
                    or L_s to sweep; map its workspace with `wsmap --config FILE`",
                cfg.cables.cables.len()
            )));
        }
        let task = TaskSpec::parse(&task_text)?;
        if !(2..=512).contains(&grid) {
            return Err(Error::input(format!(
                "--grid {grid}: must be between 2 and 512"
            )));
        }
        if !(min_height >= 0.0 && min_height.is_finite()) {
            return Err(Error::input(format!(
                "--min-height {min_height}: must be a finite number ≥ 0"
            )));
        }
        let n = ks.len() * lss.len();
        if n > MAX_CANDIDATES {
            return Err(Error::input(format!(
                "{n} candidates: at most 50 000 000 per sweep (shard the range)"
            )));
        }
        Ok(SweepPlan {
            cfg,
            dirs,
            ks,
            lss,
            task_text,
            task,
            grid,
            min_height,
            space: space::Space::default(),
        })
    }

    /// This plan over the design space `space` (every geometry checked, the whole sweep's
    /// size too); returns the notes of axes that change nothing.
    pub fn with_space(mut self, space: space::Space) -> Result<(SweepPlan, Vec<String>)> {
        if space.is_empty() {
            return Ok((self, Vec::new()));
        }
        let notes = space.check(&self.cfg)?;
        let n = (space.len() as u128) * (self.per_geometry() as u128);
        if n > MAX_CANDIDATES as u128 {
            return Err(Error::input(format!(
                "{} × {} (k, L_s) candidates = {n} candidates: at most {MAX_CANDIDATES} per \
                    sweep (fewer values, or several sweeps)",
                space.describe(),
                self.per_geometry()
            )));
        }
        self.space = space;
        Ok((self, notes))
    }
}

/// The most candidates one sweep holds (its rows are kept in memory, ~200 B each).
pub const MAX_CANDIDATES: usize = 50_000_000;

/// How a sweep's rows are computed (`--method`; the flag's values are listed in `cli`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Method {
    /// `lines` on the CPU backend, `brute` on the GPU.
    Auto,
    /// From the per-position lines in k: cost flat in the number of k values (f64, host).
    Lines,
    /// Every (k, L_s) pair evaluated and reduced on the backend.
    Brute,
}

impl Method {
    /// The name shards record (`lines`, `brute`; `auto` before it is resolved).
    pub fn name(self) -> &'static str {
        match self {
            Method::Auto => "auto",
            Method::Lines => "lines",
            Method::Brute => "brute",
        }
    }

    /// The method `auto` stands for on `be`.
    pub fn resolve(self, be: &dyn Backend) -> Method {
        match self {
            Method::Auto if be.info().kind == backend::BackendKind::Cpu => Method::Lines,
            Method::Auto => Method::Brute,
            m => m,
        }
    }
}

/// Evaluates candidates [c0, c1) of `plan` on `be` (method `auto`); `progress` counts
/// candidates.
pub fn evaluate(
    plan: &SweepPlan,
    be: &mut dyn Backend,
    c0: usize,
    c1: usize,
    progress: &dyn crate::progress::Progress,
) -> Result<Vec<Row>> {
    evaluate_with(plan, be, c0, c1, progress, Method::Auto)
}

/// Evaluates candidates [c0, c1) of `plan` by `method`.
pub fn evaluate_with(
    plan: &SweepPlan,
    be: &mut dyn Backend,
    c0: usize,
    c1: usize,
    progress: &dyn crate::progress::Progress,
    method: Method,
) -> Result<Vec<Row>> {
    if method.resolve(be) == Method::Lines {
        return evaluate_lines(plan, be, c0, c1, progress);
    }
    let mut rows = brute_rows(std::slice::from_ref(plan), be, (c0, c1), progress)?;
    Ok(rows.remove(0))
}

/// [`Method::Lines`]: one L_s at a time from the per-position lines; an L_s whose terms are
/// not all linear in k falls back to the brute force on `be`.
fn evaluate_lines(
    plan: &SweepPlan,
    be: &mut dyn Backend,
    c0: usize,
    c1: usize,
    progress: &dyn crate::progress::Progress,
) -> Result<Vec<Row>> {
    use rayon::prelude::*;
    let nk = plan.ks.len();
    // The candidate blocks [c, end) of one L_s each, computed in parallel.
    let mut blocks = Vec::new();
    let mut c = c0;
    while c < c1 {
        let end = ((c / nk + 1) * nk).min(c1);
        blocks.push((c, end));
        c = end;
    }
    let done: Vec<Option<Vec<Row>>> = blocks
        .par_iter()
        .map(|&(c, end)| {
            let (l, k_from) = (c / nk, c % nk);
            let ls = plan.lss[l];
            let d0 = Design {
                k: plan.ks[k_from],
                ls,
            };
            let (tp, height) = plan.task_at(&d0);
            // Always every k of this L_s (then the block's part): the envelopes, and so the
            // last bits of near-ties, must not depend on how shards split the k values.
            let r = lines::rows_for_ls(plan, ls, &tp, height)
                .map(|all| all[k_from..k_from + (end - c)].to_vec());
            progress.inc((end - c) as u64);
            r
        })
        .collect();
    let mut rows = Vec::with_capacity(c1 - c0);
    for (&(c, end), r) in blocks.iter().zip(done) {
        match r {
            Some(r) => rows.extend(r),
            // A term that is not linear in k: this L_s by the brute force.
            None => rows.extend(evaluate_with(
                plan,
                be,
                c,
                end,
                &crate::progress::Silent,
                Method::Brute,
            )?),
        }
    }
    Ok(rows)
}

/// The shard this process runs, if any (see [`shard::select`] for the rules).
fn shard_selection(job: &SweepRun) -> Result<Option<shard::Selection>> {
    let env = |k: &str| std::env::var(k).ok();
    if !job.sharded() {
        return Ok(None);
    }
    let fixed = shard::fixed_by_folder(&job.target, &job.plan.fingerprint(), job.run.force)?;
    shard::select(job.shard_index, job.shard_count, &env, fixed.as_ref())
}

/// Computes one shard into `target/shard-IIII-of-NNNN.json`, unless a complete shard of the
/// same inputs is already there; a shard of other inputs under that name is refused (without
/// `--force`).
fn run_shard(job: &SweepRun, sel: shard::Selection, t_start: Instant) -> Result<()> {
    let (plan, target) = (&job.plan, job.target.as_path());
    let log = crate::ui::Log::new(job.run.quiet);
    if job.refine {
        return Err(Error::input(
            "--refine needs the whole sweep: run it on the merged result's \
            range instead of a shard",
        ));
    }
    let (i, count) = (sel.index, sel.count);
    let (c0, c1) = shard::block(i, count, plan.n_candidates());
    let path = target.join(shard::shard_name(i, count));
    let fp = plan.fingerprint();
    if path.exists() {
        match shard::read_shard(&path) {
            Ok((s, _)) if s.fingerprint == fp => {
                log.info(format!(
                    "shard {i} of {count} is already complete in {} ({} candidates); skipping",
                    path.display(),
                    s.rows.len()
                ));
                return Ok(());
            }
            Ok((s, _)) if !job.run.force => {
                return Err(Error::input(format!(
                    "{}: a complete shard of other inputs (fingerprint {}, this sweep's is \
                        {fp}); use another -o folder, or --force to replace it",
                    path.display(),
                    s.fingerprint
                )));
            }
            Ok(_) => {}
            Err(e) => log.info(format!("{e}; computing it again")),
        }
    }
    std::fs::create_dir_all(target).map_err(|e| Error::io(target, e))?;
    let file = crate::io::AtomicFile::create(&path, true)?;
    let mut be = backend::select_for(job.run.backend, job.run.quiet, &job.plan.cfg)?;
    let pb = crate::ui::progress_bar((c1 - c0) as u64, job.run.quiet, "candidates");
    let method = job.method.resolve(be.as_ref());
    let rows = if plan.cfg.cables.is_square() {
        let rows = rows_over_space(plan, be.as_mut(), (c0, c1), &pb, job.method)?;
        (rows::SWEEP_HEADER, Row::csv_lines(&rows).collect())
    } else {
        let rows = general::rows_range_over_space(plan, be.as_mut(), job.method, (c0, c1), &pb)?;
        let lines = rows.iter().map(rows::GeneralRow::to_csv).collect();
        (rows::GENERAL_SWEEP_HEADER, lines)
    };
    pb.finish_and_clear();
    merge::write_shard(
        file,
        plan,
        sel,
        (c0, c1),
        rows,
        (&be.info(), method),
        t_start.elapsed().as_secs_f64(),
    )?;
    log.info(format!(
        "shard {i} of {count}: candidates {c0}..{c1} written to {}",
        path.display()
    ));
    Ok(())
}

/// Runs `wsmap sweep`: one shard into the shard folder when sharded, else the whole sweep
/// (see [`run_on`]).
pub fn run(job: &SweepRun) -> Result<()> {
    let t_start = Instant::now();
    if let Some(out) = &job.merge_into {
        if job.shard_index.is_some() || job.shard_count.is_some() {
            return Err(Error::input(
                "--merge merges every shard of the sweep: give it without \
                    --shard-index/--shard-count",
            ));
        }
        return merge::merge(&merge::MergePlan {
            dirs: vec![job.target.clone()],
            output: Some(out.clone()),
            expect: Some(job.plan.fingerprint()),
            allow_mixed: job.allow_mixed,
            run: job.run,
        })
        .map(|_| ());
    }
    if !job.plan.cfg.cables.is_square() {
        // A general cable robot with the leg (--refine, --dirs refused in check).
        general::check(job)?;
        if let Some(sel) = shard_selection(job)? {
            return run_shard(job, sel, t_start);
        }
        let out = crate::io::outdir::OutputDir::create(&job.target, job.run.force)?;
        let mut be = backend::select_for(job.run.backend, job.run.quiet, &job.plan.cfg)?;
        return general::run_on(job, be.as_mut(), out).map(|_| ());
    }
    if let Some(sel) = shard_selection(job)? {
        return run_shard(job, sel, t_start);
    }
    let out = crate::io::outdir::OutputDir::create(&job.target, job.run.force)?;
    let mut be = backend::select_for(job.run.backend, job.run.quiet, &job.plan.cfg)?;
    run_on(job, be.as_mut(), out).map(|_| ())
}

/// A wall time spent on rows and curve in parallel, split in proportion to the threads' own
/// time on each: (evaluate, design_curve) of `timings_s`.
pub(crate) fn split_wall(wall: f64, (own_eval, own_curve): (f64, f64)) -> (f64, f64) {
    let share = own_eval / (own_eval + own_curve).max(f64::MIN_POSITIVE);
    (wall * share, wall * (1.0 - share))
}

/// The whole sweep on `be` into `out` (staged: all or nothing): the rows, the exact design
/// curve, `--refine`, the files; returns the summary.
pub fn run_on(
    job: &SweepRun,
    be: &mut dyn Backend,
    out: crate::io::outdir::OutputDir,
) -> Result<summary::SweepSummary> {
    let t_start = Instant::now();
    let plan = &job.plan;
    plan.cfg.require_square("sweep::run_on")?;
    let n = plan.n_candidates();
    let pb = crate::ui::progress_bar(n as u64, job.run.quiet, "candidates");
    let method = job.method.resolve(be);
    let (mut rows, mut curve) = (Vec::with_capacity(n), Vec::new());
    let (mut t_eval, mut t_curve) = (0.0, 0.0);
    let by_lines = method == Method::Lines && be.info().kind == backend::BackendKind::Cpu;
    if by_lines && plan.space.len() > 1 {
        // The geometries' pose terms in parallel on the CPU (each geometry's L_s values in
        // parallel inside it); an L_s that needs the brute force takes it on a CPU backend of
        // its own geometry.
        use rayon::prelude::*;
        let t = Instant::now();
        let done: Vec<_> = (0..plan.space.len())
            .into_par_iter()
            .map(|g| {
                let mut cpu = crate::backend::cpu::CpuBackend::new();
                geometry_rows_and_curve(&plan.geometry(g), &mut cpu, method, &pb)
            })
            .collect::<Result<_>>()?;
        let (mut own_eval, mut own_curve) = (0.0, 0.0);
        for (r, c, (te, tc)) in done {
            rows.extend(r);
            curve.extend(c);
            own_eval += te;
            own_curve += tc;
        }
        (t_eval, t_curve) = split_wall(t.elapsed().as_secs_f64(), (own_eval, own_curve));
    } else if method == Method::Brute && plan.space.len() > 1 {
        // The brute force over a design space: batches of geometries, each candidate group
        // of a batch one `reduce_space` (on a GPU one dispatch for the batch), then each
        // geometry's design curve.
        let all: Vec<usize> = (0..plan.space.len()).collect();
        for batch in all.chunks(GEOMETRY_BATCH) {
            let t = Instant::now();
            rows.extend(
                evaluate_geometries(plan, be, batch, &pb)?
                    .into_iter()
                    .flatten(),
            );
            t_eval += t.elapsed().as_secs_f64();
            let t = Instant::now();
            for &g in batch {
                curve.extend(design::curve(&plan.geometry(g), be)?);
            }
            t_curve += t.elapsed().as_secs_f64();
        }
    } else {
        for g in 0..plan.space.len() {
            let sub = plan.geometry(g);
            let (r, c, (te, tc)) = geometry_rows_and_curve(&sub, be, method, &pb)?;
            rows.extend(r);
            curve.extend(c);
            t_eval += te;
            t_curve += tc;
        }
    }
    pb.finish_and_clear();
    let refined = if job.refine {
        Some(output::refine_over_space(plan, be, &rows, &curve)?)
    } else {
        None
    };
    let timings = summary::SweepTimings::Run {
        method,
        evaluate: t_eval,
        design_curve: t_curve,
        total: t_start.elapsed().as_secs_f64(),
        candidate_positions_per_s: rows.iter().map(|r| r.n_points as f64).sum::<f64>() / t_eval,
    };
    output::finish(
        plan,
        &rows,
        &curve,
        out,
        output::HowRun {
            backends: vec![be.info()],
            timings,
            refined,
        },
        &job.run,
    )
}

/// The rows and the exact design curve of one geometry's (k, L_s) sweep `plan` by `method`
/// (resolved), and the seconds each took: on the CPU by lines, one pass in which each L_s's
/// pose terms serve its rows and its curve point; else the rows on `be`, then the curve.
fn geometry_rows_and_curve(
    plan: &SweepPlan,
    be: &mut dyn Backend,
    method: Method,
    pb: &dyn crate::progress::Progress,
) -> Result<pass::RowsAndCurve> {
    debug_assert!(plan.space.is_empty(), "one geometry at a time");
    if method == Method::Lines && be.info().kind == backend::BackendKind::Cpu {
        let mut brute = |c0, c1| {
            let hidden = crate::progress::Silent;
            evaluate_with(plan, be, c0, c1, &hidden, Method::Brute)
        };
        return pass::rows_and_curve(plan, pb, &mut brute);
    }
    let t = Instant::now();
    let rows = evaluate_with(plan, be, 0, plan.n_candidates(), pb, method)?;
    let t_eval = t.elapsed().as_secs_f64();
    let t = Instant::now();
    let curve = design::curve(plan, be)?;
    Ok((rows, curve, (t_eval, t.elapsed().as_secs_f64())))
}

/// The most geometries one brute-force batch holds (their candidates and pose terms share
/// one reduction per candidate group; the GPU chunks the poses to fit a binding).
pub const GEOMETRY_BATCH: usize = 64;

/// Every row of the geometries `batch` of `plan` by the brute force, one list per geometry
/// (each in its candidate order); see [`brute_rows`]. The rows equal [`evaluate_with`]'s for
/// each geometry (`tests/gpu.rs` holds the batch equal to each geometry's own reduction).
pub fn evaluate_geometries(
    plan: &SweepPlan,
    be: &mut dyn Backend,
    batch: &[usize],
    progress: &dyn crate::progress::Progress,
) -> Result<Vec<Vec<Row>>> {
    let subs: Vec<SweepPlan> = batch.iter().map(|&g| plan.geometry(g)).collect();
    brute_rows(&subs, be, (0, plan.per_geometry()), progress)
}

/// The brute force's rows of candidates [c0, c1) of each of `subs` (one geometry's plans,
/// sharing their candidates, directions and task), one list per plan. Candidates go in
/// groups that share their task positions — one L_s each for the inscribed task, blocks of
/// 4096 otherwise (to keep progress moving) —; per group, the plans whose task positions
/// are the first one's are reduced together by [`Backend::reduce_space`] (on a GPU one
/// dispatch), any others one by one.
fn brute_rows(
    subs: &[SweepPlan],
    be: &mut dyn Backend,
    (c0, c1): (usize, usize),
    progress: &dyn crate::progress::Progress,
) -> Result<Vec<Vec<Row>>> {
    let plan = &subs[0];
    let nk = plan.ks.len();
    let mut rows: Vec<Vec<Row>> = subs.iter().map(|_| Vec::with_capacity(c1 - c0)).collect();
    let mut c = c0;
    while c < c1 {
        let end = if plan.task.depends_on_ls() {
            ((c / nk + 1) * nk).min(c1)
        } else {
            (c + 4096).min(c1)
        };
        let designs: Vec<Design> = (c..end).map(|i| plan.design(i)).collect();
        // A group shares its task, hence its height (one L_s, or a fixed task).
        let tasks: Vec<(task::TaskPoses, f64)> =
            subs.iter().map(|s| s.task_at(&designs[0])).collect();
        let job = |i: usize| EvalJob {
            mech: &subs[i].cfg.mechanism,
            req: &subs[i].cfg.requirements,
            dirs: &plan.dirs,
            designs: &designs,
            poses: tasks[i].0.as_poses(),
        };
        let (shared, own): (Vec<usize>, Vec<usize>) =
            (0..subs.len()).partition(|&i| tasks[i].0.points() == tasks[0].0.points());
        let jobs: Vec<EvalJob> = shared.iter().map(|&i| job(i)).collect();
        let mut reds: Vec<(usize, Vec<backend::reduce::CandidateReduction>)> = shared
            .iter()
            .copied()
            .zip(be.reduce_space(&jobs)?)
            .collect();
        for i in own {
            reds.push((i, be.reduce(&job(i))?));
        }
        for (i, red) in reds {
            let (poses, height) = (tasks[i].0.as_poses(), tasks[i].1);
            let req = &subs[i].cfg.requirements;
            let at = |j: u32| match j {
                backend::reduce::NO_INDEX => Vec3::repeat(f64::NAN),
                _ => poses.point(j as usize),
            };
            for (d, r) in designs.iter().zip(&red) {
                let where_ = [at(r.t_min_at), at(r.t_max_at), at(r.accel_min_at)];
                rows[i].push(Row::new(d, height, r, req, where_));
            }
        }
        progress.inc(((end - c) * subs.len()) as u64);
        c = end;
    }
    Ok(rows)
}

/// Candidates [c0, c1) of the whole sweep `plan`, geometry by geometry: `part` gives the
/// items of one geometry's plan for its local range [from, to) (a shard's block may span
/// several geometries); the items in candidate order.
pub fn over_space<T>(
    plan: &SweepPlan,
    (c0, c1): (usize, usize),
    mut part: impl FnMut(&SweepPlan, (usize, usize)) -> Result<Vec<T>>,
) -> Result<Vec<T>> {
    let per = plan.per_geometry();
    let mut out = Vec::with_capacity(c1.saturating_sub(c0));
    let mut c = c0;
    while c < c1 {
        let g = c / per;
        let end = ((g + 1) * per).min(c1);
        out.extend(part(&plan.geometry(g), (c - g * per, end - g * per))?);
        c = end;
    }
    Ok(out)
}

/// The rows of candidates [c0, c1) of the whole sweep `plan` (every geometry they span) by
/// `method`.
pub fn rows_over_space(
    plan: &SweepPlan,
    be: &mut dyn Backend,
    range: (usize, usize),
    progress: &dyn crate::progress::Progress,
    method: Method,
) -> Result<Vec<Row>> {
    over_space(plan, range, |sub, (from, to)| {
        evaluate_with(sub, be, from, to, progress, method)
    })
}

/// The exact design curve of every geometry of `plan`, one after another (L_s inner).
pub fn curve_over_space(plan: &SweepPlan, be: &mut dyn Backend) -> Result<Vec<design::CurvePoint>> {
    let mut curve = Vec::with_capacity(plan.space.len() * plan.lss.len());
    for g in 0..plan.space.len() {
        curve.extend(design::curve(&plan.geometry(g), be)?);
    }
    Ok(curve)
}

/// Runs `wsmap merge DIR…`.
pub fn merge(plan: &merge::MergePlan) -> Result<()> {
    merge::merge(plan).map(|_| ())
}
