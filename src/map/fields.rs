//! The seed robot's grid evaluated part by part ([`stream_fields`]): its six fields and the
//! workspaces' margins, handed on as each z plane (CPU) or slab (GPU) is done, or collected in
//! memory ([`evaluate_fields`]) for library use.

use crate::backend::{Backend, EvalJob, Poses};
use crate::error::Result;
use crate::model::Config;
use crate::physics::Directions;
use crate::workspace::grid::Grid;

/// Positions evaluated per slab (bounds the working memory, independent of the grid size).
pub(crate) const SLAB_POINTS: usize = 1 << 20;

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
/// the next plane), on a GPU each slab of planes, in order. Returns how many points have each
/// flag set ([`FLAG_FIELDS`] order).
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
pub(crate) fn slabs(grid: &Grid) -> impl Iterator<Item = (usize, usize)> {
    let [nx, ny, nz] = grid.dims;
    let planes = (SLAB_POINTS / (nx * ny)).max(1);
    (0..nz)
        .step_by(planes)
        .map(move |z0| (z0, (z0 + planes).min(nz)))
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
