//! `wsmap --k 1300 --ls 0.6`: map one design's workspace over a dense 3-D grid, explain where
//! the task cylinder fails, and write PNG slices, `.npy` / `.vti` fields, a slice CSV and
//! `summary.json`.
//!
//! Plan → compute → write: [`MapPlan`] (checked inputs), [`compute`] (the grid's fields, the
//! task cylinder's extremes and diagnosis, the slices, all on the backend) and [`write`] (the
//! files and [`MapSummary`], the typed `summary.json`).

pub mod general;
pub mod slices;
pub mod solid;

use crate::backend::{self, Backend, CandidateReduction, EvalJob, Poses};
use crate::error::{Error, Result};
use crate::io::outdir::OutputDir;
use crate::model::{Config, Design};
use crate::physics::{Directions, Vec3};
use crate::ui::RunOptions;
use crate::why::Finding;
use crate::workspace::grid::Cylinder;
use crate::workspace::grid::{reachable_box, Grid};
use crate::workspace::task::{
    initial_height, task_cylinder, task_height, task_height_eq12, task_points,
};
use serde::{Deserialize, Serialize};
use std::path::PathBuf;
use std::time::Instant;

/// Bytes of the data files per grid point: three flags and three f64 values, each in its
/// `.npy` and again in the `.vti`.
const FILE_BYTES_PER_POINT: u64 = 2 * (3 + 3 * 8);
/// A general robot's data files per grid point (two flags and one f64, twice).
const GENERAL_FILE_BYTES_PER_POINT: u64 = 2 * (2 + 8);
/// Bytes of `slices.csv` per slice sample: its name and three coordinates and three values in
/// full precision and three flags (about 140 bytes; generously 160).
const SLICE_CSV_BYTES_PER_SAMPLE: u64 = 160;
/// Slices of a map: the seed's eight (x–z, y–z and six depths); a general robot's three.
const SEED_SLICES: u64 = 8;
const GENERAL_SLICES: u64 = 3;
/// The PNGs of a slice (four images at most, with the contact sheet's share), generously.
const SLICE_PNG_BYTES: u64 = 4 << 20;
/// Positions evaluated per slab (bounds the working memory, independent of the grid size).
const SLAB_POINTS: usize = 1 << 20;
/// Working memory besides: a slab's evaluations on a GPU and their staging (generously 512 B
/// a point), and the data files' blocks in flight (about 100 MiB, see [`crate::io::blocks`]).
const WORKING_BYTES: u64 = SLAB_POINTS as u64 * 512 + (128 << 20);

/// The memory (bytes) the map of an n³ grid needs; refuses grids whose evaluation does not
/// fit in the memory available or whose files (with `solids` bytes of meshes and views, see
/// [`solid::file_bytes`]) do not fit on the file system that is to hold `target`.
pub fn check_resources(
    n: usize,
    general: bool,
    slice_res: usize,
    solids: u64,
    target: &std::path::Path,
) -> Result<u64> {
    let points = (n as u64)
        .checked_pow(3)
        .ok_or_else(|| Error::input(format!("--grid {n}: too large")))?;
    if points >= u64::from(u32::MAX) {
        return Err(Error::input(format!(
            "--grid {n}: {points} positions exceed the {} a map supports",
            u32::MAX - 1
        )));
    }
    let threads = rayon::current_num_threads() as u64;
    // Both maps stream (nothing per grid point is kept): each thread's plane of the fields
    // and its margins on the CPU, and a slab at a time besides.
    let planes = threads * (n as u64).pow(2) * (3 + 5 * 8);
    let need = planes + WORKING_BYTES;
    if let Some(avail) = available_memory() {
        if need > avail / 10 * 8 {
            return Err(Error::input(format!(
                "--grid {n}: the map needs about {} of memory and only {} is available",
                crate::io::size(need as f64),
                crate::io::size(avail as f64)
            )));
        }
    }
    let (per_point, n_slices) = if general {
        (GENERAL_FILE_BYTES_PER_POINT, GENERAL_SLICES)
    } else {
        (FILE_BYTES_PER_POINT, SEED_SLICES)
    };
    // The fields' files, and the slices' images and (seed) slices.csv.
    let slice_csv = if general {
        0
    } else {
        n_slices * (slice_res as u64).pow(2) * SLICE_CSV_BYTES_PER_SAMPLE
    };
    let files = points * per_point + slice_csv + n_slices * SLICE_PNG_BYTES + solids;
    let dir = target
        .ancestors()
        .map(|a| {
            if a.as_os_str().is_empty() {
                std::path::Path::new(".")
            } else {
                a
            }
        })
        .find(|a| a.is_dir());
    if let Some((dir, free)) = dir.and_then(|d| free_space(d).map(|f| (d, f))) {
        if files > free {
            return Err(Error::input(format!(
                "--grid {n}: the map's files need about {} (the meshes and 3-D views {} of it; --mesh none leaves the meshes out) and only {} is free on the file system of {}",
                crate::io::size(files as f64),
                crate::io::size(solids as f64),
                crate::io::size(free as f64),
                std::fs::canonicalize(dir).unwrap_or(dir.to_path_buf()).display()
            )));
        }
    }
    Ok(need)
}

/// Bytes free to an unprivileged writer on the file system holding `dir`.
fn free_space(dir: &std::path::Path) -> Option<u64> {
    use std::os::unix::ffi::OsStrExt;
    let c = std::ffi::CString::new(dir.as_os_str().as_bytes()).ok()?;
    // SAFETY: statvfs is a plain C struct, valid all zeros; the call gets a NUL-terminated
    // path and the struct to fill in.
    let mut st: libc::statvfs = unsafe { std::mem::zeroed() };
    if unsafe { libc::statvfs(c.as_ptr(), &mut st) } != 0 {
        return None;
    }
    Some(st.f_bavail as u64 * st.f_frsize as u64)
}

fn available_memory() -> Option<u64> {
    let text = std::fs::read_to_string("/proc/meminfo").ok()?;
    let line = text.lines().find(|l| l.starts_with("MemAvailable:"))?;
    let kb: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb * 1024)
}

/// The full 3-D fields of one design on a grid (x index fastest, then y, then z), as
/// [`evaluate_fields`] collects them in memory. (The map itself keeps none of them: it streams
/// each finished part to its files, see [`stream_fields`].)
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
        let set = flags.iter().filter(|&&f| f != 0).count() as u64;
        set as f64 * self.grid.step.iter().product::<f64>()
    }
}

/// The flag fields' names (`<name>.npy`, and the `.vti`'s arrays).
pub const FLAG_FIELDS: [&str; 3] = ["reachable", "static_feasible", "feasible"];
/// The value fields' names.
pub const VALUE_FIELDS: [&str; 3] = ["t_min", "t_max", "accel_max"];

/// Points `start..start + len` of every field, once they are computed: what
/// [`stream_fields`] hands its `on_part` as each z plane or slab of planes is done.
pub struct FieldSlab<'a> {
    pub start: usize,
    /// In [`FLAG_FIELDS`] order.
    pub flags: [&'a [u8]; 3],
    /// In [`VALUE_FIELDS`] order.
    pub values: [&'a [f64]; 3],
    /// The reachable and feasible margins ([`crate::physics::workspace_margins`]), from which
    /// the boundary meshes are extracted.
    pub margins: [&'a [f64]; 2],
}

/// The six fields of a run of consecutive grid points (a plane or a slab), reused from one
/// run to the next.
#[derive(Default)]
struct Part {
    flags: [Vec<u8>; 3],
    values: [Vec<f64>; 3],
    margins: [Vec<f64>; 2],
}

impl Part {
    fn resize(&mut self, n: usize) {
        self.flags.iter_mut().for_each(|v| v.resize(n, 0));
        self.values.iter_mut().for_each(|v| v.resize(n, 0.0));
        self.margins.iter_mut().for_each(|v| v.resize(n, 0.0));
    }
    fn slab(&self, start: usize) -> FieldSlab<'_> {
        FieldSlab {
            start,
            flags: [&self.flags[0], &self.flags[1], &self.flags[2]],
            values: [&self.values[0], &self.values[1], &self.values[2]],
            margins: [&self.margins[0], &self.margins[1]],
        }
    }
    fn set(&mut self, i: usize, e: &crate::physics::PoseEval, margins: [f64; 2]) {
        self.margins[0][i] = margins[0];
        self.margins[1][i] = margins[1];
        let flags = [e.reachable, e.static_feasible, e.feasible];
        for (f, v) in self.flags.iter_mut().zip(flags) {
            f[i] = u8::from(v);
        }
        for (f, v) in self.values.iter_mut().zip([e.t_min, e.t_max, e.accel_max]) {
            f[i] = v;
        }
    }
    /// How many of its points have each flag set.
    fn counts(&self) -> [u64; 3] {
        self.flags
            .each_ref()
            .map(|f| f.iter().filter(|&&b| b != 0).count() as u64)
    }
}

/// Evaluates `design` on `grid` into [`Fields`] held in memory (for library use and tests;
/// the same evaluation as the map's, see [`stream_fields`]).
pub fn evaluate_fields(
    be: &mut dyn Backend,
    cfg: &Config,
    dirs: &Directions,
    grid: &Grid,
    progress: &dyn crate::progress::Progress,
) -> Result<Fields> {
    let n = grid.len();
    let fields = std::sync::Mutex::new(Fields {
        grid: *grid,
        reachable: vec![0; n],
        static_feasible: vec![0; n],
        feasible: vec![0; n],
        t_min: vec![0.0; n],
        t_max: vec![0.0; n],
        accel_max: vec![0.0; n],
    });
    stream_fields(be, cfg, dirs, grid, progress, &|part| {
        let mut f = fields.lock().expect("no copy panics holding the lock");
        let at = part.start..part.start + part.flags[0].len();
        let f = &mut *f;
        for (to, from) in [&mut f.reachable, &mut f.static_feasible, &mut f.feasible]
            .into_iter()
            .zip(part.flags)
        {
            to[at.clone()].copy_from_slice(from);
        }
        for (to, from) in [&mut f.t_min, &mut f.t_max, &mut f.accel_max]
            .into_iter()
            .zip(part.values)
        {
            to[at.clone()].copy_from_slice(from);
        }
        Ok(())
    })?;
    Ok(fields.into_inner().expect("no copy panicked"))
}

/// Evaluates `design` on `grid` part by part, handing each finished part of the fields to
/// `on_part` at once and keeping none of them (memory O(part), not O(grid)): on the CPU
/// backend each z plane, from the thread that computed it (nearly in order: each worker takes
/// the next plane), on a GPU each slab of planes, in order. Returns how many points have each flag set
/// ([`FLAG_FIELDS`] order).
pub fn stream_fields(
    be: &mut dyn Backend,
    cfg: &Config,
    dirs: &Directions,
    grid: &Grid,
    progress: &dyn crate::progress::Progress,
    on_part: &(dyn Fn(FieldSlab) -> Result<()> + Sync),
) -> Result<[u64; 3]> {
    if be.info().kind == crate::backend::BackendKind::Cpu {
        return stream_cpu(cfg, dirs, grid, progress, on_part);
    }
    let [nx, ny, _] = grid.dims;
    let designs = [cfg.design];
    let mut part = Part::default();
    let mut counts = [0u64; 3];
    for (z0, z1) in slabs(grid) {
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
        let evals = be.evaluate(&job)?;
        part.resize(evals.len());
        let (mech, design, req) = (&cfg.mechanism, &cfg.design, &cfg.requirements);
        for (i, e) in evals.iter().enumerate() {
            let m = crate::physics::workspace_margins(mech, design, req, &slab.point(i), e);
            part.set(i, e, m);
        }
        add(&mut counts, part.counts());
        on_part(part.slab(z0 * nx * ny))?;
        progress.inc((z1 - z0) as u64);
    }
    Ok(counts)
}

fn add(to: &mut [u64; 3], more: [u64; 3]) {
    to.iter_mut().zip(more).for_each(|(a, b)| *a += b);
}

/// The grid's slabs of whole z planes, `(first plane, plane past the last)`, of about
/// [`SLAB_POINTS`] positions each.
fn slabs(grid: &Grid) -> impl Iterator<Item = (usize, usize)> {
    let [nx, ny, nz] = grid.dims;
    let planes = (SLAB_POINTS / (nx * ny)).max(1);
    (0..nz)
        .step_by(planes)
        .map(move |z0| (z0, (z0 + planes).min(nz)))
}

/// The grid's data files — the six fields as `.npy`, the axes, and `workspace.vti` (the same
/// arrays) — written while the grid is computed: [`DataFiles::start`] creates them and puts
/// what is known before (headers, axes, the `.vti`'s XML), [`DataFiles::put`] each finished
/// slab at its offsets in the `.npy` and the `.vti`, [`DataFiles::finish`] waits for the last
/// block (see [`crate::io::blocks`]).
pub struct DataFiles {
    writer: crate::io::blocks::StreamWriter,
    /// Header bytes of the flag and of the value `.npy` files.
    npy_head: [u64; 2],
    vti: crate::io::vti::VtiLayout,
    /// How many flag and value fields (the file indices: the flag `.npy`s, the value `.npy`s,
    /// the three axes, the `.vti`).
    n_flags: usize,
    n_values: usize,
}

impl DataFiles {
    /// The seed robot's six fields ([`FLAG_FIELDS`], [`VALUE_FIELDS`]).
    pub fn start(out: &OutputDir, grid: &Grid) -> Result<DataFiles> {
        DataFiles::start_fields(out, grid, &FLAG_FIELDS, &VALUE_FIELDS)
    }

    /// Fields named `flags` (u8) and `values` (f64): `<name>.npy` each, and the `.vti`'s
    /// arrays in that order.
    pub fn start_fields(
        out: &OutputDir,
        grid: &Grid,
        flags: &[&str],
        values: &[&str],
    ) -> Result<DataFiles> {
        use crate::io::npy::npy_header;
        use crate::io::vti::{vti_layout, VtiSpec, VTI_TAIL};
        let (nf, nv) = (flags.len(), values.len());
        let n = grid.len();
        let shape = [grid.dims[2], grid.dims[1], grid.dims[0]];
        let (head_u8, head_f64) = (npy_header::<u8>(&shape), npy_header::<f64>(&shape));
        let specs: Vec<VtiSpec> = flags
            .iter()
            .map(|name| VtiSpec::u8(name, n))
            .chain(values.iter().map(|name| VtiSpec::f64(name, n)))
            .collect();
        let vti = vti_layout(grid.dims, grid.origin, grid.step, &specs);
        let axes = axis_files(grid);
        let axis_pieces: Vec<_> = axes
            .iter()
            .map(|(_, axis)| npy_pieces(&[axis.len()], axis))
            .collect();
        let mut files: Vec<(PathBuf, u64)> = Vec::new();
        for name in flags {
            files.push((out.file(&format!("{name}.npy")), (head_u8.len() + n) as u64));
        }
        for name in values {
            files.push((
                out.file(&format!("{name}.npy")),
                (head_f64.len() + 8 * n) as u64,
            ));
        }
        for ((name, _), pieces) in axes.iter().zip(&axis_pieces) {
            files.push((out.file(name), pieces.iter().map(|p| p.len() as u64).sum()));
        }
        files.push((out.file("workspace.vti"), vti.len));
        let (axis_files, vti_file) = (nf + nv, nf + nv + 3);
        debug_assert_eq!(files.len(), vti_file + 1);
        let writer = crate::io::blocks::StreamWriter::create(&files)?;
        for i in 0..nf {
            writer.put(i, 0, &head_u8)?;
        }
        for i in 0..nv {
            writer.put(nf + i, 0, &head_f64)?;
        }
        for (i, pieces) in axis_pieces.iter().enumerate() {
            let mut at = 0;
            for p in pieces {
                writer.put(axis_files + i, at, p)?;
                at += p.len() as u64;
            }
        }
        writer.put(vti_file, 0, &vti.head)?;
        for &(at, bytes) in &vti.arrays {
            writer.put(vti_file, at, &bytes.to_le_bytes())?;
        }
        writer.put(vti_file, vti.len - VTI_TAIL.len() as u64, VTI_TAIL)?;
        Ok(DataFiles {
            writer,
            npy_head: [head_u8.len() as u64, head_f64.len() as u64],
            vti,
            n_flags: nf,
            n_values: nv,
        })
    }

    /// Puts a finished slab of the seed robot's fields into the `.npy` files and the `.vti`.
    pub fn put(&self, slab: &FieldSlab) -> Result<()> {
        self.put_fields(slab.start, &slab.flags, &slab.values)
    }

    /// Points `start..` of every flag and value field (in the order given to
    /// [`DataFiles::start_fields`]).
    pub fn put_fields(&self, start: usize, flags: &[&[u8]], values: &[&[f64]]) -> Result<()> {
        use crate::io::npy::le_bytes;
        debug_assert_eq!((flags.len(), values.len()), (self.n_flags, self.n_values));
        let w = &self.writer;
        let vti_file = self.n_flags + self.n_values + 3;
        let start = start as u64;
        // In the `.vti` the flags come first, then the values; each array after its length.
        for (j, d) in flags.iter().enumerate() {
            w.put(j, self.npy_head[0] + start, d)?;
            w.put(vti_file, self.vti.arrays[j].0 + 8 + start, d)?;
        }
        for (j, d) in values.iter().enumerate() {
            let bytes = le_bytes(d);
            w.put(self.n_flags + j, self.npy_head[1] + 8 * start, &bytes)?;
            w.put(
                vti_file,
                self.vti.arrays[self.n_flags + j].0 + 8 + 8 * start,
                &bytes,
            )?;
        }
        Ok(())
    }

    /// Waits until every file is written in full.
    pub fn finish(self) -> Result<()> {
        self.writer.finish()
    }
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

/// Writes files given as byte pieces into `out` (see [`crate::io::blocks`]).
pub fn write_pieces(
    out: &OutputDir,
    files: &[(String, Vec<std::borrow::Cow<[u8]>>)],
) -> Result<()> {
    let files: Vec<_> = files
        .iter()
        .map(|(name, pieces)| (out.file(name), &pieces[..]))
        .collect();
    crate::io::blocks::write_files(&files)
}

/// The CPU backend's evaluation (`pose_terms` and `evaluate_candidate`, the same f64 functions,
/// so the same bits): the z planes in parallel, each evaluated straight into its thread's
/// reused [`Part`] (no per-position structs in between) and handed to `on_part`.
fn stream_cpu(
    cfg: &Config,
    dirs: &Directions,
    grid: &Grid,
    progress: &dyn crate::progress::Progress,
    on_part: &(dyn Fn(FieldSlab) -> Result<()> + Sync),
) -> Result<[u64; 3]> {
    use crate::physics::{evaluate_candidate, pose_terms, winch_points, workspace_margins};
    use rayon::prelude::*;
    let plane = grid.dims[0] * grid.dims[1];
    let winches = winch_points(&cfg.mechanism);
    // Each worker takes the next plane up: the planes finish nearly in order, so the meshes'
    // extractors (which need them in order) hold at most a plane per worker back, and the
    // files are written front to back.
    let next = std::sync::atomic::AtomicUsize::new(0);
    let nz = grid.dims[2];
    let counts = (0..rayon::current_num_threads().min(nz))
        .into_par_iter()
        .map(|_| -> Result<[u64; 3]> {
            let mut part = Part::default();
            part.resize(plane);
            let mut counts = [0; 3];
            // Local copies: LLVM then sees them unchanged across the loop and hoists what
            // depends on them alone (the swing limit's cosine) out of it.
            let (mech, design, req) = (cfg.mechanism, cfg.design, cfg.requirements);
            loop {
                let iz = next.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                if iz >= nz {
                    return Ok(counts);
                }
                let first = iz * plane;
                for i in 0..plane {
                    let p = grid.point(first + i);
                    let t = pose_terms(&mech, &winches, dirs, &p);
                    let e = evaluate_candidate(&mech, &design, &req, &t);
                    part.set(i, &e, workspace_margins(&mech, &design, &req, &p, &e));
                }
                progress.inc(1);
                on_part(part.slab(first))?;
                add(&mut counts, part.counts());
            }
        })
        .try_reduce(
            || [0; 3],
            |mut a, b| {
                add(&mut a, b);
                Ok(a)
            },
        )?;
    Ok(counts)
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
    /// What the grid's box is, in words (`summary.json`'s `inputs.grid.note`).
    pub box_note: &'static str,
    /// The box's corners as given (the grid's first and last points).
    pub bounds: ([f64; 3], [f64; 3]),
    /// The boundary meshes' format (`--mesh`) and the orbiting views (`--views`).
    pub mesh: crate::mesh::MeshFormat,
    pub views: usize,
    pub run: RunOptions,
}

/// What a map draws besides its fields: `--slice-res`, `--mesh` and `--views`.
#[derive(Clone, Copy, Debug)]
pub struct Drawings {
    pub slice_res: usize,
    pub mesh: crate::mesh::MeshFormat,
    pub views: usize,
}

impl Drawings {
    /// The slices at `slice_res`, STL meshes and the one view (the defaults).
    pub fn slices(slice_res: usize) -> Drawings {
        Drawings {
            slice_res,
            mesh: crate::mesh::MeshFormat::Stl,
            views: 0,
        }
    }
}

impl MapPlan {
    /// `output` `None` is [`default_dir`] (`outputs/map_<n>cables` for a general cable
    /// robot); `bbox` (`--box`) is the grid's box, which by default is the reachable box of the
    /// seed robot, or for a general cable robot the anchors' bounding box
    /// ([`general::default_box`]).
    pub fn new(
        config: Config,
        dirs: Directions,
        points_per_axis: usize,
        drawings: Drawings,
        output: Option<PathBuf>,
        bbox: Option<([f64; 3], [f64; 3])>,
        run: RunOptions,
    ) -> Result<MapPlan> {
        let Drawings {
            slice_res,
            mesh,
            views,
        } = drawings;
        let n = points_per_axis;
        solid::check_views(views)?;
        if n < 2 {
            return Err(Error::input(format!(
                "--grid {n}: need at least 2 points per axis"
            )));
        }
        if !(8..=2000).contains(&slice_res) {
            return Err(Error::input(format!(
                "--slice-res {slice_res}: must be between 8 and 2000"
            )));
        }
        let general = !config.cables.is_seed();
        if general {
            dirs.exact_for_general_robot("--dirs", "mapped")?;
        }
        let robot_box = match general {
            true => general::default_box(&config),
            false => Ok(reachable_box(&config.mechanism, &config.design)),
        };
        let ((lo, hi), box_note) = match bbox {
            Some(b) => {
                coarse_box_warning(b, robot_box.ok(), n, &run);
                (b, "the box given by --box")
            }
            None if general && !config.cables.has_leg() => {
                (robot_box?, "the anchors' bounding box")
            }
            None => (
                robot_box?,
                "bounding box of the spring range and swing limit",
            ),
        };
        let target = match output {
            Some(o) => o,
            None if general => format!("outputs/map_{}cables", config.cables.cables.len()).into(),
            None => default_dir(&config.design),
        };
        let solids = solid::file_bytes(n, mesh, views);
        let memory = check_resources(n, general, slice_res, solids, &target)?;
        Ok(MapPlan {
            mesh,
            views,
            target,
            grid: Grid::spanning(lo, hi, [n, n, n]),
            config,
            dirs,
            points_per_axis: n,
            memory,
            slice_res,
            box_note,
            bounds: (lo, hi),
            run,
        })
    }
}

/// A warning when `--box` puts the grid's points farther apart than the robot is large (its
/// default box, `robot`): the volumes then count a handful of points, each standing for a
/// cell larger than the robot.
fn coarse_box_warning(
    (lo, hi): ([f64; 3], [f64; 3]),
    robot: Option<([f64; 3], [f64; 3])>,
    n: usize,
    run: &RunOptions,
) {
    let Some((rlo, rhi)) = robot else { return };
    let coarse = (0..3).find(|&a| (hi[a] - lo[a]) / (n - 1) as f64 > rhi[a] - rlo[a]);
    if let Some(a) = coarse {
        let r = crate::io::readable;
        crate::ui::Log::new(run.quiet).warn(format!(
            "--box with --grid {n}: grid points {} m apart along {}, more than the robot's own box spans ({} m): the volumes and slices count a handful of points; use a smaller box or more points",
            r((hi[a] - lo[a]) / (n - 1) as f64),
            ["x", "y", "z"][a],
            r(rhi[a] - rlo[a])
        ));
    }
}

/// The largest box `--box` may give, m³ (a cube 1 km on a side): beyond any cable robot, and
/// small enough that a cell's volume stays a meaningful number.
pub const BOX_MAX_VOLUME: f64 = 1e9;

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
    if v.iter()
        .any(|x| x.abs() > crate::model::config::MAGNITUDE_LIMIT)
    {
        return Err(Error::input(format!(
            "--box `{text}`: a coordinate beyond 1e9 m; results would overflow"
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
    let volume = (v[1] - v[0]) * (v[3] - v[2]) * (v[5] - v[4]);
    if volume > BOX_MAX_VOLUME {
        return Err(Error::input(format!(
            "--box `{text}`: spans {} m³, more than {BOX_MAX_VOLUME:e} m³ (a cube 1 km on a side, beyond any cable robot); give the region to map",
            crate::io::readable(volume)
        )));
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
    fn of(value: f64, at: u32, points: &[Vec3]) -> Extreme {
        if at == backend::reduce::NO_INDEX {
            return Extreme {
                value: None,
                at: None,
            };
        }
        Extreme {
            value: Some(value),
            at: Some(xyz(&points[at as usize])),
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

/// What [`compute`] returns: the grid's volumes (its fields went to `on_part`), the task
/// cylinder, the slices, and how long each stage took.
pub struct MapResult {
    pub volumes_m3: Volumes,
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
pub fn compute(
    plan: &MapPlan,
    be: &mut dyn Backend,
    on_part: &(dyn Fn(FieldSlab) -> Result<()> + Sync),
) -> Result<MapResult> {
    let (cfg, dirs, n) = (&plan.config, &plan.dirs, plan.points_per_axis);
    let (mech, design) = (&cfg.mechanism, &cfg.design);
    let mut seconds = MapTimings::default();

    let pb = crate::ui::progress_bar(n as u64, plan.run.quiet, "grid planes");
    let t = Instant::now();
    let counts = stream_fields(be, cfg, dirs, &plan.grid, &pb, on_part)?;
    pb.finish_and_clear();
    seconds.grid = t.elapsed().as_secs_f64();

    let t = Instant::now();
    let cylinder = task_cylinder(mech, design);
    // The task's points: its grid, rim and axis on every level (as a sweep samples it).
    let n_task = n.clamp(8, 96);
    let tpoints = task_points(&cylinder, n_task);
    let tposes = Poses::Points {
        points: &tpoints,
        mask: None,
    };
    let designs = [*design];
    let job = EvalJob {
        mech,
        req: &cfg.requirements,
        dirs,
        designs: &designs,
        poses: tposes,
    };
    let red: CandidateReduction = be.reduce(&job)?[0];
    let why = crate::why::explain(cfg, dirs, &tposes, &red);
    let h = task_height(mech, design);
    let task = TaskCylinderResult {
        height_eq11: h,
        height_eq12_as_printed: task_height_eq12(design),
        radius: cylinder.radius,
        top: cylinder.top,
        bottom: cylinder.bottom,
        initial_height_h: initial_height(mech, design, h),
        grid_points_per_axis: n_task,
        points: red.n_masked,
        reachable_points: red.n_reachable,
        feasible_points: red.n_feasible,
        feasible: red.all_feasible(),
        t_min: Extreme::of(red.t_min, red.t_min_at, &tpoints),
        t_max: Extreme::of(red.t_max, red.t_max_at, &tpoints),
        accel_min: Extreme::of(red.accel_min, red.accel_min_at, &tpoints),
    };
    seconds.task = t.elapsed().as_secs_f64();

    let t = Instant::now();
    let specs = slices::standard_slices(mech, design, &cylinder);
    let pb = crate::ui::progress_bar(specs.len() as u64, plan.run.quiet, "slices");
    let slices = slices::evaluate_all(be, cfg, dirs, &specs, plan.slice_res, &pb)?;
    pb.finish_and_clear();
    seconds.slices = t.elapsed().as_secs_f64();
    let cell: f64 = plan.grid.step.iter().product();
    let [reachable, static_feasible, feasible] = counts.map(|c| c as f64 * cell);
    Ok(MapResult {
        volumes_m3: Volumes {
            reachable,
            static_feasible,
            feasible,
        },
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
    /// The boundary meshes' enclosed volumes (divergence theorem), beside the voxel volumes.
    #[serde(default)]
    pub mesh_volumes_m3: Option<solid::MeshVolumes>,
    /// The meshes and the 3-D views.
    #[serde(default)]
    pub meshes: Option<solid::SolidRecord>,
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

/// Writes the map into `out` (staged): the slices drawn while the last blocks of the data
/// files (started by [`run_on`], filled by [`compute`]) reach the disk; returns the summary
/// (`summary.json` is written by the caller, see [`crate::ui::finish`]).
pub fn write(
    plan: &MapPlan,
    r: &MapResult,
    data: DataFiles,
    meshes: &[crate::mesh::Mesh; 2],
    be: &mut dyn Backend,
    out: &OutputDir,
    started: Instant,
) -> Result<MapSummary> {
    let (cfg, grid, n) = (&plan.config, &plan.grid, plan.points_per_axis);
    let t = Instant::now();
    let records = slices::write_all(cfg, &plan.dirs, &r.cylinder, &r.slices, out)?;
    let (solids, mesh_volumes) = solid::write(
        be,
        out,
        plan.mesh,
        plan.views,
        meshes,
        &seed_extras(plan, &r.cylinder),
    )?;
    data.finish()?;
    let mut seconds = r.seconds;
    seconds.write = t.elapsed().as_secs_f64();
    seconds.total = started.elapsed().as_secs_f64();
    let (lo, hi) = plan.bounds;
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
                note: format!("{}; arrays are indexed [iz][iy][ix]", plan.box_note),
            },
            slice_resolution: plan.slice_res,
            memory_estimate_bytes: plan.memory,
        },
        backend: r.backend.clone(),
        threads: rayon::current_num_threads(),
        timings_s: seconds,
        results: MapResults {
            volumes_m3: r.volumes_m3,
            mesh_volumes_m3: Some(mesh_volumes),
            meshes: Some(solids),
            task_cylinder: r.task.clone(),
            why: r.why.clone(),
        },
        slices: records,
    })
}

/// What the seed robot's meshes and 3-D view show besides the workspaces: the winch points,
/// the leg's base, the task cylinder and the base circle.
fn seed_extras(plan: &MapPlan, c: &Cylinder) -> solid::Extras {
    let cfg = &plan.config;
    let winches = crate::physics::winch_points(&cfg.mechanism);
    solid::Extras {
        anchors: winches
            .iter()
            .enumerate()
            .map(|(i, w)| (format!("B{}", i + 1), xyz(w)))
            .collect(),
        leg_base: Some([0.0; 3]),
        cylinder: Some((c.radius, c.top, c.bottom)),
        base_circle: Some(cfg.mechanism.base_radius),
        frame: plan.bounds,
        title: format!(
            "workspace in 3-D | k = {} N/m, L_s = {} m, a = {}",
            crate::io::readable(cfg.design.k),
            crate::io::readable(cfg.design.ls),
            cfg.requirements.accel
        ),
        accel: cfg.requirements.accel.to_string(),
    }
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
    let data = DataFiles::start(&out, &plan.grid)?;
    let meshes = crate::mesh::WorkspaceMeshes::new(&plan.grid);
    let result = compute(plan, be, &|slab| {
        meshes.put(slab.start, slab.margins);
        data.put(&slab)
    })?;
    let meshes = meshes.finish();
    let summary = write(plan, &result, data, &meshes, be, &out, started)?;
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
    let mut be = backend::select_for(plan.run.backend, plan.run.quiet, &plan.config)?;
    if !plan.config.cables.is_seed() {
        return general::run_on(plan, be.as_mut(), out).map(|_| ());
    }
    run_on(plan, be.as_mut(), out).map(|_| ())
}
