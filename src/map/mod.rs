//! `wsmap --k 1300 --ls 0.6`: map one design's workspace over a dense 3-D grid, explain where
//! the task cylinder fails, and write PNG slices, `.npy` / `.vti` fields, a slice CSV and
//! `summary.json`.
//!
//! Plan → compute → write: [`MapPlan`] (checked inputs), [`compute`] (the grid's fields, the
//! task cylinder's extremes and diagnosis, the slices, all on the backend) and [`write`] (the
//! files and [`MapSummary`], the typed `summary.json`).

pub mod general;
pub mod slices;

use crate::backend::{self, Backend, CandidateReduction, EvalJob, Poses};
use crate::error::{Error, Result};
use crate::io::outdir::OutputDir;
use crate::io::vti::VtiArray;
use crate::model::{Config, Design};
use crate::physics::{Directions, Vec3};
use crate::ui::RunOptions;
use crate::workspace::grid::Cylinder;
use crate::workspace::grid::{reachable_box, Grid};
use crate::workspace::task::{
    initial_height, task_cylinder, task_grid, task_height, task_height_eq12,
};
use crate::workspace::why::Finding;
use serde::{Deserialize, Serialize};
use std::path::PathBuf;
use std::time::Instant;

/// Bytes of memory per grid point the map keeps (six fields) plus working space per point of
/// a slab being evaluated.
const BYTES_PER_POINT: u64 = 3 + 3 * 8;
/// Positions evaluated per slab (bounds the working memory, independent of the grid size).
const SLAB_POINTS: usize = 1 << 20;

/// Memory (bytes) the map of an n³ grid needs; refuses grids that do not fit.
pub fn check_memory(n: usize) -> Result<u64> {
    let points = (n as u64)
        .checked_pow(3)
        .ok_or_else(|| Error::input(format!("--grid {n}: too large")))?;
    if points >= u64::from(u32::MAX) {
        return Err(Error::input(format!(
            "--grid {n}: {points} positions exceed the {} a map supports",
            u32::MAX - 1
        )));
    }
    let need = points * BYTES_PER_POINT + (SLAB_POINTS as u64) * 512;
    if let Some(avail) = available_memory() {
        if need > avail / 10 * 8 {
            return Err(Error::input(format!(
                "--grid {n}: the map needs about {:.1} GiB of memory and only {:.1} GiB is available",
                need as f64 / (1u64 << 30) as f64,
                avail as f64 / (1u64 << 30) as f64
            )));
        }
    }
    Ok(need)
}

fn available_memory() -> Option<u64> {
    let text = std::fs::read_to_string("/proc/meminfo").ok()?;
    let line = text.lines().find(|l| l.starts_with("MemAvailable:"))?;
    let kb: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb * 1024)
}

/// The full 3-D fields of one design on a grid (x index fastest, then y, then z).
pub struct Fields {
    pub grid: Grid,
    pub reachable: Vec<u8>,
    pub static_feasible: Vec<u8>,
    pub feasible: Vec<u8>,
    pub t_min: Vec<f64>,
    pub t_max: Vec<f64>,
    pub accel_max: Vec<f64>,
}

impl Fields {
    /// Volume of the cells whose flag is set, m³ (each grid point stands for one cell).
    pub fn volume(&self, flags: &[u8]) -> f64 {
        let cell: f64 = self.grid.step.iter().product();
        flags.iter().filter(|&&f| f != 0).count() as f64 * cell
    }
}

/// Evaluates `design` on `grid` slab by slab (so memory stays O(grid), not O(grid × result)).
pub fn evaluate_fields(
    be: &mut dyn Backend,
    cfg: &Config,
    dirs: &Directions,
    grid: &Grid,
    progress: &indicatif::ProgressBar,
) -> Result<Fields> {
    if be.info().kind == "cpu" {
        return Ok(fields_cpu(cfg, dirs, grid, progress));
    }
    let [nx, ny, nz] = grid.dims;
    let n = grid.len();
    let mut f = Fields {
        grid: *grid,
        reachable: Vec::with_capacity(n),
        static_feasible: Vec::with_capacity(n),
        feasible: Vec::with_capacity(n),
        t_min: Vec::with_capacity(n),
        t_max: Vec::with_capacity(n),
        accel_max: Vec::with_capacity(n),
    };
    let planes = (SLAB_POINTS / (nx * ny)).max(1);
    let designs = [cfg.design];
    for z0 in (0..nz).step_by(planes) {
        let z1 = (z0 + planes).min(nz);
        let slab = Grid {
            origin: [
                grid.origin[0],
                grid.origin[1],
                grid.origin[2] + z0 as f64 * grid.step[2],
            ],
            dims: [nx, ny, z1 - z0],
            ..*grid
        };
        let job = EvalJob {
            mech: &cfg.mechanism,
            req: &cfg.requirements,
            dirs,
            designs: &designs,
            poses: Poses::Grid(&slab),
        };
        for e in be.evaluate(&job)? {
            f.reachable.push(u8::from(e.reachable));
            f.static_feasible.push(u8::from(e.static_feasible));
            f.feasible.push(u8::from(e.feasible));
            f.t_min.push(e.t_min);
            f.t_max.push(e.t_max);
            f.accel_max.push(e.accel_max);
        }
        progress.inc((z1 - z0) as u64);
    }
    Ok(f)
}

/// The grid's data files: the six fields as `.npy`, the axes, and `workspace.vti` (the same
/// arrays). Each file is a list of byte pieces (headers, and views of the field arrays
/// themselves: no copy in user space), and their pieces, cut
/// into blocks of 16 MiB, written at their offsets by every thread at once, so the largest
/// file does not finish alone.
fn write_data_files(out: &OutputDir, fields: &Fields, grid: &Grid, n: usize) -> Result<()> {
    use std::borrow::Cow;
    let shape = [n, n, n];
    let f = fields;
    let npy_u8 = |d| npy_pieces::<u8>(&shape, d);
    let npy_f64 = |d| npy_pieces::<f64>(&shape, d);
    let mut files: Vec<(String, Vec<Cow<[u8]>>)> = vec![
        ("reachable.npy".into(), npy_u8(&f.reachable)),
        ("static_feasible.npy".into(), npy_u8(&f.static_feasible)),
        ("feasible.npy".into(), npy_u8(&f.feasible)),
        ("t_min.npy".into(), npy_f64(&f.t_min)),
        ("t_max.npy".into(), npy_f64(&f.t_max)),
        ("accel_max.npy".into(), npy_f64(&f.accel_max)),
    ];
    let axes = axis_files(grid);
    files.extend(
        axes.iter()
            .map(|(name, axis)| (name.clone(), npy_pieces(&[axis.len()], axis))),
    );
    files.push((
        "workspace.vti".into(),
        crate::io::vti::vti_pieces(
            grid.dims,
            grid.origin,
            grid.step,
            &[
                VtiArray::U8("reachable", &f.reachable),
                VtiArray::U8("static_feasible", &f.static_feasible),
                VtiArray::U8("feasible", &f.feasible),
                VtiArray::F64("t_min", &f.t_min),
                VtiArray::F64("t_max", &f.t_max),
                VtiArray::F64("accel_max", &f.accel_max),
            ],
        ),
    ));
    write_pieces(out, &files)
}

/// A `.npy` file of `d` with `shape` as byte pieces: its header and a view of the data.
pub fn npy_pieces<'a, T: crate::io::npy::NpyElem>(
    shape: &[usize],
    d: &'a [T],
) -> Vec<std::borrow::Cow<'a, [u8]>> {
    use crate::io::npy::{le_bytes, npy_header};
    vec![std::borrow::Cow::Owned(npy_header::<T>(shape)), le_bytes(d)]
}

/// The grid's axes as (`x.npy`, values), (`y.npy`, …), (`z.npy`, …).
pub fn axis_files(grid: &Grid) -> Vec<(String, Vec<f64>)> {
    ["x", "y", "z"]
        .iter()
        .enumerate()
        .map(|(a, name)| (format!("{name}.npy"), grid.axis(a)))
        .collect()
}

/// Writes files given as byte pieces into `out`: every piece cut into 16 MiB blocks written
/// at their offsets by every thread at once (so the largest file does not finish alone),
/// then each file's writeback started, so the sync before the folder is committed finds
/// little left to do.
pub fn write_pieces(
    out: &OutputDir,
    files: &[(String, Vec<std::borrow::Cow<[u8]>>)],
) -> Result<()> {
    use rayon::prelude::*;
    const BLOCK: usize = 16 << 20;
    let mut handles = Vec::new();
    let mut blocks: Vec<(usize, u64, &[u8])> = Vec::new();
    for (i, (name, pieces)) in files.iter().enumerate() {
        let path = out.file(name);
        let file = std::fs::File::create(&path).map_err(|e| Error::io(&path, e))?;
        handles.push((path, file));
        let mut offset = 0u64;
        for p in pieces {
            for b in p.chunks(BLOCK) {
                blocks.push((i, offset, b));
                offset += b.len() as u64;
            }
        }
    }
    blocks
        .par_iter()
        .try_for_each(|&(i, offset, bytes)| -> Result<()> {
            use std::os::unix::fs::FileExt;
            let (path, file) = &handles[i];
            file.write_all_at(bytes, offset)
                .map_err(|e| Error::io(path, e))
        })?;
    for (_, file) in &handles {
        crate::io::outdir::start_writeback(file);
    }
    Ok(())
}

/// The CPU backend's evaluation (`pose_terms` and `evaluate_candidate`, the same f64 functions,
/// so the same bits), written straight into the six field arrays plane by plane in parallel:
/// no per-position structs in between.
fn fields_cpu(
    cfg: &Config,
    dirs: &Directions,
    grid: &Grid,
    progress: &indicatif::ProgressBar,
) -> Fields {
    use crate::physics::{evaluate_candidate, pose_terms, winch_points};
    use rayon::prelude::*;
    let n = grid.len();
    let plane = grid.dims[0] * grid.dims[1];
    let winches = winch_points(&cfg.mechanism);
    let (mut reachable, mut static_feasible, mut feasible) =
        (vec![0u8; n], vec![0u8; n], vec![0u8; n]);
    let (mut t_min, mut t_max, mut accel_max) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    reachable
        .par_chunks_mut(plane)
        .zip(static_feasible.par_chunks_mut(plane))
        .zip(feasible.par_chunks_mut(plane))
        .zip(t_min.par_chunks_mut(plane))
        .zip(t_max.par_chunks_mut(plane))
        .zip(accel_max.par_chunks_mut(plane))
        .enumerate()
        .for_each(|(iz, (((((r, s), f), lo), hi), a))| {
            for i in 0..r.len() {
                let p = grid.point(iz * plane + i);
                let t = pose_terms(&cfg.mechanism, &winches, dirs, &p);
                let e = evaluate_candidate(&cfg.mechanism, &cfg.design, &cfg.requirements, &t);
                (r[i], s[i], f[i]) = (
                    u8::from(e.reachable),
                    u8::from(e.static_feasible),
                    u8::from(e.feasible),
                );
                (lo[i], hi[i], a[i]) = (e.t_min, e.t_max, e.accel_max);
            }
            progress.inc(1);
        });
    Fields {
        grid: *grid,
        reachable,
        static_feasible,
        feasible,
        t_min,
        t_max,
        accel_max,
    }
}

fn xyz(v: &Vec3) -> [f64; 3] {
    [v.x, v.y, v.z]
}

/// The default output folder for a design: `outputs/k<k>_ls<L_s>`.
pub fn default_dir(d: &Design) -> PathBuf {
    PathBuf::from(format!("outputs/k{}_ls{}", d.k, d.ls))
}

/// What `wsmap` (the map) is asked to do, checked before any work or output.
#[derive(Clone, Debug)]
pub struct MapPlan {
    pub config: Config,
    pub dirs: Directions,
    /// Points per axis of the dense grid over the reachable box, and that grid.
    pub points_per_axis: usize,
    pub grid: Grid,
    /// What the fields need, bytes (checked against the memory available).
    pub memory: u64,
    /// Points per axis of each slice image's own grid.
    pub slice_res: usize,
    pub target: PathBuf,
    pub run: RunOptions,
}

impl MapPlan {
    /// `output` `None` is [`default_dir`] (`outputs/map_<n>cables` for a general cable
    /// robot); `bbox` (`--box`) is the grid's box, which by
    /// default is the reachable box of the seed robot, or for a general cable robot the
    /// anchors' bounding box ([`general::default_box`]).
    pub fn new(
        config: Config,
        dirs: Directions,
        points_per_axis: usize,
        slice_res: usize,
        output: Option<PathBuf>,
        bbox: Option<([f64; 3], [f64; 3])>,
        run: RunOptions,
    ) -> Result<MapPlan> {
        let n = points_per_axis;
        if n < 2 {
            return Err(Error::input(format!(
                "--grid {n}: need at least 2 points per axis"
            )));
        }
        let memory = check_memory(n)?;
        if !(8..=2000).contains(&slice_res) {
            return Err(Error::input(format!(
                "--slice-res {slice_res}: must be between 8 and 2000"
            )));
        }
        let general = !config.cables.is_seed();
        if general && matches!(dirs, Directions::Sampled(_)) {
            return Err(Error::input(
                "--dirs: a general cable robot is mapped exactly (every direction); sampled directions apply to the three-group model",
            ));
        }
        let (lo, hi) = match bbox {
            Some(b) => b,
            None if general => general::default_box(&config)?,
            None => reachable_box(&config.mechanism, &config.design),
        };
        let target = match output {
            Some(o) => o,
            None if general => format!("outputs/map_{}cables", config.cables.cables.len()).into(),
            None => default_dir(&config.design),
        };
        Ok(MapPlan {
            target,
            grid: Grid::spanning(lo, hi, [n, n, n]),
            config,
            dirs,
            points_per_axis: n,
            memory,
            slice_res,
            run,
        })
    }
}

/// `--box X0,X1,Y0,Y1,Z0,Z1` (m): the map's box, each pair increasing and finite.
pub fn parse_box(text: &str) -> Result<([f64; 3], [f64; 3])> {
    let v: Vec<f64> = text
        .split(',')
        .map(|t| t.trim().parse::<f64>())
        .collect::<std::result::Result<_, _>>()
        .map_err(|_| {
            Error::input(format!(
                "--box `{text}`: expected six numbers X0,X1,Y0,Y1,Z0,Z1 (m)"
            ))
        })?;
    if v.len() != 6 || v.iter().any(|x| !x.is_finite()) {
        return Err(Error::input(format!(
            "--box `{text}`: expected six finite numbers X0,X1,Y0,Y1,Z0,Z1 (m)"
        )));
    }
    for (k, name) in ["x", "y", "z"].iter().enumerate() {
        if v[2 * k + 1] <= v[2 * k] {
            return Err(Error::input(format!(
                "--box `{text}`: {name} from {} to {} is empty (the second must be larger)",
                v[2 * k],
                v[2 * k + 1]
            )));
        }
    }
    Ok(([v[0], v[2], v[4]], [v[1], v[3], v[5]]))
}

/// One extreme over the task cylinder and where it occurs (`null`s when no point counts).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Extreme {
    pub value: Option<f64>,
    pub at: Option<[f64; 3]>,
}

impl Extreme {
    fn of(value: f64, at: u32, grid: &Grid) -> Extreme {
        if at == backend::reduce::NO_INDEX {
            return Extreme {
                value: None,
                at: None,
            };
        }
        Extreme {
            value: Some(value),
            at: Some(xyz(&grid.point(at as usize))),
        }
    }
}

/// The task cylinder of the design and what the backend found over it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TaskCylinderResult {
    pub height_eq11: f64,
    pub height_eq12_as_printed: f64,
    pub radius: f64,
    pub top: f64,
    pub bottom: f64,
    pub initial_height_h: f64,
    pub grid_points_per_axis: usize,
    pub points: u64,
    pub reachable_points: u64,
    pub feasible_points: u64,
    pub feasible: bool,
    pub t_min: Extreme,
    pub t_max: Extreme,
    pub accel_min: Extreme,
}

/// What [`compute`] returns: the fields, the task cylinder, the slices, and how long each
/// stage took.
pub struct MapResult {
    pub fields: Fields,
    pub cylinder: Cylinder,
    pub task: TaskCylinderResult,
    pub why: Vec<Finding>,
    pub slices: Vec<slices::SliceData>,
    pub backend: crate::backend::BackendInfo,
    pub seconds: MapTimings,
}

/// Wall-clock seconds of each stage (`timings_s` in `summary.json`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct MapTimings {
    pub grid: f64,
    pub task: f64,
    pub slices: f64,
    pub write: f64,
    pub total: f64,
}

/// Computes the map on `be`: 1. the dense grid's fields, 2. the task cylinder's extremes
/// (reduced on the backend) and why it fails where it does, 3. the slices.
pub fn compute(plan: &MapPlan, be: &mut dyn Backend) -> Result<MapResult> {
    let (cfg, dirs, n) = (&plan.config, &plan.dirs, plan.points_per_axis);
    let (mech, design) = (&cfg.mechanism, &cfg.design);
    let mut seconds = MapTimings::default();

    let pb = crate::ui::progress_bar(n as u64, plan.run.quiet, "grid planes");
    let t = Instant::now();
    let fields = evaluate_fields(be, cfg, dirs, &plan.grid, &pb)?;
    pb.finish_and_clear();
    seconds.grid = t.elapsed().as_secs_f64();

    let t = Instant::now();
    let cylinder = task_cylinder(mech, design);
    let tgrid = task_grid(&cylinder, n.clamp(8, 96));
    let designs = [*design];
    let job = EvalJob {
        mech,
        req: &cfg.requirements,
        dirs,
        designs: &designs,
        poses: Poses::Grid(&tgrid),
    };
    let red: CandidateReduction = be.reduce(&job)?[0];
    let why = crate::workspace::why::explain(cfg, dirs, &Poses::Grid(&tgrid), &red);
    let h = task_height(mech, design);
    let task = TaskCylinderResult {
        height_eq11: h,
        height_eq12_as_printed: task_height_eq12(design),
        radius: cylinder.radius,
        top: cylinder.top,
        bottom: cylinder.bottom,
        initial_height_h: initial_height(mech, design, h),
        grid_points_per_axis: tgrid.dims[0],
        points: red.n_masked,
        reachable_points: red.n_reachable,
        feasible_points: red.n_feasible,
        feasible: red.all_feasible(),
        t_min: Extreme::of(red.t_min, red.t_min_at, &tgrid),
        t_max: Extreme::of(red.t_max, red.t_max_at, &tgrid),
        accel_min: Extreme::of(red.accel_min, red.accel_min_at, &tgrid),
    };
    seconds.task = t.elapsed().as_secs_f64();

    let t = Instant::now();
    let specs = slices::standard_slices(mech, design, &cylinder);
    let pb = crate::ui::progress_bar(specs.len() as u64, plan.run.quiet, "slices");
    let slices = slices::evaluate_all(be, cfg, dirs, &specs, plan.slice_res, &pb)?;
    pb.finish_and_clear();
    seconds.slices = t.elapsed().as_secs_f64();
    Ok(MapResult {
        fields,
        cylinder,
        task,
        why,
        slices,
        backend: be.info(),
        seconds,
    })
}

/// The grid as `summary.json` describes it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct GridRecord {
    pub points_per_axis: usize,
    pub origin: [f64; 3],
    pub step: [f64; 3],
    pub dims: [usize; 3],
    #[serde(rename = "box")]
    pub bounds: BoxRecord,
    pub note: String,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct BoxRecord {
    pub lo: [f64; 3],
    pub hi: [f64; 3],
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct MapInputs {
    pub config: Config,
    pub directions: serde_json::Value,
    pub grid: GridRecord,
    pub slice_resolution: usize,
    pub memory_estimate_bytes: u64,
}

#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Volumes {
    pub reachable: f64,
    pub static_feasible: f64,
    pub feasible: f64,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct MapResults {
    pub volumes_m3: Volumes,
    pub task_cylinder: TaskCylinderResult,
    pub why: Vec<Finding>,
}

/// `summary.json` of a map.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct MapSummary {
    pub command: String,
    pub wsmap_version: String,
    pub inputs: MapInputs,
    pub backend: crate::backend::BackendInfo,
    pub threads: usize,
    pub timings_s: MapTimings,
    pub results: MapResults,
    pub slices: Vec<slices::SliceRecord>,
}

/// Writes the map into `out` (staged): the slices drawn and, at the same time on another
/// thread, the grid's data files; returns the summary (`summary.json` is written by the
/// caller, see [`crate::ui::finish`]).
pub fn write(
    plan: &MapPlan,
    r: &MapResult,
    out: &OutputDir,
    started: Instant,
) -> Result<MapSummary> {
    let (cfg, grid, n) = (&plan.config, &plan.grid, plan.points_per_axis);
    let t = Instant::now();
    let (records, written) = std::thread::scope(|scope| {
        let writer = scope.spawn(|| write_data_files(out, &r.fields, grid, n));
        let records = slices::write_all(cfg, &plan.dirs, &r.cylinder, &r.slices, out);
        (
            records,
            writer.join().expect("the data-file writer does not panic"),
        )
    });
    let records = records?;
    written?;
    let mut seconds = r.seconds;
    seconds.write = t.elapsed().as_secs_f64();
    seconds.total = started.elapsed().as_secs_f64();
    let (lo, hi) = reachable_box(&cfg.mechanism, &cfg.design);
    let f = &r.fields;
    Ok(MapSummary {
        command: "map".into(),
        wsmap_version: env!("CARGO_PKG_VERSION").into(),
        inputs: MapInputs {
            config: cfg.clone(),
            directions: slices::directions_label(&plan.dirs),
            grid: GridRecord {
                points_per_axis: n,
                origin: grid.origin,
                step: grid.step,
                dims: grid.dims,
                bounds: BoxRecord { lo, hi },
                note: "bounding box of the spring range and swing limit; arrays are indexed [iz][iy][ix]".into(),
            },
            slice_resolution: plan.slice_res,
            memory_estimate_bytes: plan.memory,
        },
        backend: r.backend.clone(),
        threads: rayon::current_num_threads(),
        timings_s: seconds,
        results: MapResults {
            volumes_m3: Volumes {
                reachable: f.volume(&f.reachable),
                static_feasible: f.volume(&f.static_feasible),
                feasible: f.volume(&f.feasible),
            },
            task_cylinder: r.task.clone(),
            why: r.why.clone(),
        },
        slices: records,
    })
}

/// Runs the map on `be` into `out` (the staged `plan.target`: all or nothing) and returns
/// its summary.
pub fn run_on(plan: &MapPlan, be: &mut dyn Backend, out: OutputDir) -> Result<MapSummary> {
    if !plan.config.cables.is_seed() {
        return Err(Error::input(
            "internal: a general cable robot's map is general::run_on",
        ));
    }
    let started = Instant::now();
    let result = compute(plan, be)?;
    let summary = write(plan, &result, &out, started)?;
    crate::ui::finish(out, &summary, &plan.run, |log, files| {
        log.info(format!(
            "wrote {} files to {} in {:.1} s",
            files.len(),
            plan.target.display(),
            started.elapsed().as_secs_f64()
        ));
        for f in &summary.results.why {
            log.info(f.line());
        }
    })?;
    Ok(summary)
}

/// Runs `wsmap` (the map) on the backend the plan names.
pub fn run(plan: &MapPlan) -> Result<()> {
    // The output folder is refused (exists, unwritable) before a GPU is sought.
    let out = OutputDir::create(&plan.target, plan.run.force)?;
    let mut be = backend::select(plan.run.backend, plan.run.quiet)?;
    if !plan.config.cables.is_seed() {
        return general::run_on(plan, be.as_mut(), out).map(|_| ());
    }
    run_on(plan, be.as_mut(), out).map(|_| ())
}
