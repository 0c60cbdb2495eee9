//! `wsmap --k 1300 --ls 0.6`: map one design's workspace over a dense 3-D grid, explain where
//! the task cylinder fails, and write PNG slices, `.npy` / `.vti` fields, a slice CSV and
//! `summary.json`.

pub mod slices;
pub mod why;

use crate::backend::{self, Backend, CandidateReduction, EvalJob, Poses};
use crate::cli::MapArgs;
use crate::error::{Error, Result};
use crate::io::npy::write_npy;
use crate::io::outdir::OutputDir;
use crate::io::vti::{write_vti, VtiArray};
use crate::model::{Config, Design};
use crate::physics::{Directions, Vec3};
use crate::workspace::grid::{reachable_box, Grid};
use crate::workspace::task::{
    initial_height, task_cylinder, task_grid, task_height, task_height_eq12,
};
use serde_json::{json, Value};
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

/// The grid's data files: the six fields as `.npy`, the axes, and `workspace.vti`, written
/// concurrently (the VTI, the largest, first), each through a 1 MiB buffer.
fn write_data_files(out: &OutputDir, fields: &Fields, grid: &Grid, n: usize) -> Result<()> {
    let shape = [n, n, n];
    type Job<'a> =
        Box<dyn Fn(&mut std::io::BufWriter<std::fs::File>) -> std::io::Result<()> + Sync + 'a>;
    let mut jobs: Vec<(String, Job)> = Vec::new();
    for (name, data) in [
        ("reachable", &fields.reachable),
        ("static_feasible", &fields.static_feasible),
        ("feasible", &fields.feasible),
    ] {
        jobs.push((
            format!("{name}.npy"),
            Box::new(move |w| write_npy(w, &shape, data)),
        ));
    }
    for (name, data) in [
        ("t_min", &fields.t_min),
        ("t_max", &fields.t_max),
        ("accel_max", &fields.accel_max),
    ] {
        jobs.push((
            format!("{name}.npy"),
            Box::new(move |w| write_npy(w, &shape, data)),
        ));
    }
    for (a, name) in ["x", "y", "z"].iter().enumerate() {
        let axis = grid.axis(a);
        jobs.push((
            format!("{name}.npy"),
            Box::new(move |w| write_npy(w, &[axis.len()], &axis)),
        ));
    }
    let f = fields;
    jobs.push((
        "workspace.vti".into(),
        Box::new(move |w| {
            write_vti(
                w,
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
            )
        }),
    ));
    // The files are independent: written concurrently (the VTI, the largest, first), each
    // through a 1 MiB buffer.
    jobs.rotate_right(1);
    {
        use rayon::prelude::*;
        jobs.par_iter().try_for_each(|(name, job)| -> Result<()> {
            let path = out.file(name);
            let file = std::fs::File::create(&path).map_err(|e| Error::io(&path, e))?;
            let mut w = std::io::BufWriter::with_capacity(1 << 20, file);
            job(&mut w)
                .and_then(|_| std::io::Write::flush(&mut w))
                .map_err(|e| Error::io(&path, e))
        })?;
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

/// JSON of one extreme over the task cylinder.
fn extreme(value: f64, at: u32, grid: &Grid) -> Value {
    if at == backend::reduce::NO_INDEX {
        return json!({ "value": null, "at": null });
    }
    json!({ "value": value, "at": xyz(&grid.point(at as usize)) })
}

/// The default output folder for a design: `outputs/k<k>_ls<L_s>`.
pub fn default_dir(d: &Design) -> PathBuf {
    PathBuf::from(format!("outputs/k{}_ls{}", d.k, d.ls))
}

/// Runs the map.
/// The design, the direction set and the dense grid over the reachable box, checked (the
/// grid against the memory it needs, which is returned too).
pub fn grid_plan(args: &MapArgs) -> Result<(Config, Directions, Grid, u64)> {
    let cfg = args.model.to_config()?;
    let dirs = args.dirs.to_directions()?;
    if args.grid < 2 {
        return Err(Error::input(format!(
            "--grid {}: need at least 2 points per axis",
            args.grid
        )));
    }
    let memory = check_memory(args.grid)?;
    let (lo, hi) = reachable_box(&cfg.mechanism, &cfg.design);
    let n = args.grid;
    Ok((cfg, dirs, Grid::spanning(lo, hi, [n, n, n]), memory))
}

pub fn run(args: &MapArgs) -> Result<()> {
    let t_start = Instant::now();
    let (cfg, dirs, grid, memory) = grid_plan(args)?;
    if args.slice_res < 8 || args.slice_res > 2000 {
        return Err(Error::input(format!(
            "--slice-res {}: must be between 8 and 2000",
            args.slice_res
        )));
    }
    let (mech, design, req) = (cfg.mechanism, cfg.design, cfg.requirements);
    let target = args.output.clone().unwrap_or_else(|| default_dir(&design));
    let out = OutputDir::create(&target, args.run.force)?;
    let mut be = backend::select(args.run.backend, args.run.quiet)?;

    // 1. The dense grid over the reachable box.
    let n = args.grid;
    let (lo, hi) = reachable_box(&mech, &design);
    let pb = crate::log::progress_bar(n as u64, args.run.quiet, "grid planes");
    let t = Instant::now();
    let fields = evaluate_fields(be.as_mut(), &cfg, &dirs, &grid, &pb)?;
    pb.finish_and_clear();
    let t_grid = t.elapsed().as_secs_f64();

    // 2. The task cylinder: extremes and where they occur (reduced on the backend).
    let t = Instant::now();
    let cyl = task_cylinder(&mech, &design);
    let tgrid = task_grid(&cyl, n.clamp(8, 96));
    let designs = [design];
    let job = EvalJob {
        mech: &mech,
        req: &req,
        dirs: &dirs,
        designs: &designs,
        poses: Poses::Grid(&tgrid),
    };
    let red: CandidateReduction = be.reduce(&job)?[0];
    let why = why::explain(&cfg, &dirs, &Poses::Grid(&tgrid), &red);
    let t_task = t.elapsed().as_secs_f64();

    // 3 and 4. The slices (on the backend, then drawn) and, at the same time on another
    // thread, the data files of the grid: writing overlaps rendering.
    let (slices_result, write_result) = std::thread::scope(|scope| {
        let writer = scope.spawn(|| -> (Result<()>, f64) {
            let t = Instant::now();
            (
                write_data_files(&out, &fields, &grid, n),
                t.elapsed().as_secs_f64(),
            )
        });
        let slices = (|| -> Result<(Value, f64)> {
            let t = Instant::now();
            let specs = slices::standard_slices(&mech, &design, &cyl);
            let pb = crate::log::progress_bar(specs.len() as u64, args.run.quiet, "slices");
            let rendered = slices::render_all(
                be.as_mut(),
                &cfg,
                &dirs,
                &cyl,
                &specs,
                args.slice_res,
                &out,
                &pb,
            )?;
            pb.finish_and_clear();
            let t_slices = t.elapsed().as_secs_f64();

            Ok((rendered, t_slices))
        })();
        (
            slices,
            writer.join().expect("the data-file writer does not panic"),
        )
    });
    let (rendered, t_slices) = slices_result?;
    let (written, t_write) = write_result;
    written?;

    let summary = json!({
        "command": "map",
        "wsmap_version": env!("CARGO_PKG_VERSION"),
        "inputs": {
            "config": cfg,
            "directions": slices::directions_label(&dirs),
            "grid": { "points_per_axis": n, "origin": grid.origin, "step": grid.step, "dims": grid.dims,
                      "box": { "lo": lo, "hi": hi }, "note": "bounding box of the spring range and swing limit; arrays are indexed [iz][iy][ix]" },
            "slice_resolution": args.slice_res,
            "memory_estimate_bytes": memory,
        },
        "backend": be.info(),
        "threads": rayon::current_num_threads(),
        "timings_s": { "grid": t_grid, "task": t_task, "slices": t_slices, "write": t_write, "total": t_start.elapsed().as_secs_f64() },
        "results": {
            "volumes_m3": {
                "reachable": fields.volume(&fields.reachable),
                "static_feasible": fields.volume(&fields.static_feasible),
                "feasible": fields.volume(&fields.feasible),
            },
            "task_cylinder": {
                "height_eq11": task_height(&mech, &design),
                "height_eq12_as_printed": task_height_eq12(&design),
                "radius": cyl.radius,
                "top": cyl.top,
                "bottom": cyl.bottom,
                "initial_height_h": initial_height(&mech, &design, task_height(&mech, &design)),
                "grid_points_per_axis": tgrid.dims[0],
                "points": red.n_masked,
                "reachable_points": red.n_reachable,
                "feasible_points": red.n_feasible,
                "feasible": red.all_feasible(),
                "t_min": extreme(red.t_min, red.t_min_at, &tgrid),
                "t_max": extreme(red.t_max, red.t_max_at, &tgrid),
                "accel_min": extreme(red.accel_min, red.accel_min_at, &tgrid),
            },
            "why": why,
        },
        "slices": rendered,
    });
    let text =
        serde_json::to_string_pretty(&summary).map_err(|e| Error::json("summary.json", e))?;
    crate::io::outdir::write_file(&out.file("summary.json"), text.as_bytes())?;
    let files = out.commit()?;
    let log = crate::log::Log::new(args.run.quiet);
    log.info(format!(
        "wrote {} files to {} in {:.1} s",
        files.len(),
        target.display(),
        t_start.elapsed().as_secs_f64()
    ));
    for line in why::lines(&summary["results"]["why"]) {
        log.info(line);
    }
    if args.run.json {
        crate::log::stdout(&text)?;
    }
    Ok(())
}
