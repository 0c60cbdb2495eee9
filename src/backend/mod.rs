//! Compute backends: the CPU (rayon over the f64 reference) and the GPU (wgpu, WGSL f32).
//!
//! Both split the work the same way: design-independent pose terms once per position, then a
//! few multiply-adds per (position, candidate) pair; both offer the full per-pair result
//! ([`Backend::evaluate`]) and per-candidate reductions ([`Backend::reduce`]).

pub mod cpu;
pub mod gpu;
pub mod reduce;

pub use crate::physics::cables::GeneralEval;
pub use reduce::{CandidateReduction, KBounds};

use crate::error::{Error, Result};
use crate::model::{Design, Mechanism, Requirements};
use crate::physics::{Directions, PoseEval, Vec3};
use crate::workspace::grid::Grid;
use serde::Serialize;

/// `--backend auto|gpu|cpu` (the flag's values are listed in `cli`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum BackendChoice {
    /// The GPU when an adapter and device can be had, else the CPU (says which on stderr).
    Auto,
    /// wgpu compute shaders (f32); fails when no adapter or device can be had.
    Gpu,
    /// The f64 reference on all cores (rayon); never touches wgpu.
    Cpu,
}

/// Which kind of backend ran a computation (written `cpu` / `gpu` in manifests).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum BackendKind {
    Cpu,
    Gpu,
}

impl std::fmt::Display for BackendKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            BackendKind::Cpu => "cpu",
            BackendKind::Gpu => "gpu",
        })
    }
}

/// What ran a computation, recorded in every output manifest.
#[derive(Clone, Debug, PartialEq, Serialize, serde::Deserialize)]
pub struct BackendInfo {
    pub kind: BackendKind,
    /// Human description: thread count for the CPU, adapter name for the GPU.
    pub name: String,
    /// Floating-point precision of the arithmetic (`f64` or `f32`).
    pub precision: String,
    /// Adapter details (backend, device type, driver) for the GPU.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub adapter: Option<serde_json::Value>,
    /// The GPU a scheduler assigned (`SLURM_JOB_GPUS=1 → GPU 1 at 0000:5d:00.0`) and how it
    /// was used; absent without an assignment.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub scheduler_gpu: Option<String>,
}

/// Where a batch's positions come from.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Poses<'a> {
    /// Arbitrary positions; `mask` (same length) selects those that count in reductions.
    Points {
        points: &'a [Vec3],
        mask: Option<&'a [bool]>,
    },
    /// A regular grid, generated where it is used (no position buffer on the GPU).
    Grid(&'a Grid),
}

impl Poses<'_> {
    pub fn len(&self) -> usize {
        match self {
            Poses::Points { points, .. } => points.len(),
            Poses::Grid(g) => g.len(),
        }
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    pub fn point(&self, j: usize) -> Vec3 {
        match self {
            Poses::Points { points, .. } => points[j],
            Poses::Grid(g) => g.point(j),
        }
    }

    pub fn masked(&self, j: usize) -> bool {
        match self {
            Poses::Points { mask, .. } => mask.is_none_or(|m| m[j]),
            Poses::Grid(g) => g.masked(j),
        }
    }
}

/// One batch: every design at every position.
#[derive(Clone, Copy, Debug)]
pub struct EvalJob<'a> {
    pub mech: &'a Mechanism,
    pub req: &'a Requirements,
    pub dirs: &'a Directions,
    pub designs: &'a [Design],
    pub poses: Poses<'a>,
}

impl EvalJob<'_> {
    /// Checks the batch shape (pose indices must fit the u32 indices of the kernels).
    pub fn check(&self) -> Result<()> {
        if self.poses.len() >= u32::MAX as usize {
            return Err(Error::input(format!(
                "{} positions in one batch: at most {} are supported",
                self.poses.len(),
                u32::MAX - 1
            )));
        }
        if let Poses::Points {
            points,
            mask: Some(m),
        } = self.poses
        {
            if m.len() != points.len() {
                return Err(Error::input(
                    "mask length differs from the number of points",
                ));
            }
        }
        Ok(())
    }
}

/// A general cable robot's evaluation: the mechanism's mass, gravity and (with `leg`) its
/// leg limits, the design (the leg's spring), the requirements, the anchors, the points; for a
/// rigid platform (docs/MODEL.md §11) also its attachment points, inertia and orientations.
#[derive(Clone, Copy, Debug)]
pub struct CableJob<'a> {
    pub mech: &'a Mechanism,
    pub design: Design,
    pub req: &'a Requirements,
    pub anchors: &'a [Vec3],
    pub leg: bool,
    pub points: &'a [Vec3],
    /// The rigid platform; `None`: a translating point mass.
    pub rigid: Option<&'a Rigid>,
    /// Its orientations (ignored without `rigid`).
    pub orientations: Orientations<'a>,
    /// Whether the configuration's platform is rigid: a job built for one without `rigid` is
    /// refused rather than computed as a point mass.
    pub spatial: bool,
}

/// The orientations of a rigid platform's poses.
#[derive(Clone, Copy, Debug)]
pub enum Orientations<'a> {
    /// One per point.
    Each(&'a [Orientation]),
    /// Every point at each of them, combined (the total-orientation workspace:
    /// [`crate::physics::spatial::combine`]).
    Every(&'a [Orientation]),
}

impl Orientations<'_> {
    /// The platform at its reference orientation (roll = pitch = yaw = 0).
    pub const REFERENCE: Orientations<'static> = Orientations::Every(&[Orientation::IDENTITY]);

    /// The orientations of point `j`.
    pub fn of(&self, j: usize) -> &[Orientation] {
        match *self {
            Orientations::Each(o) => std::slice::from_ref(&o[j]),
            Orientations::Every(o) => o,
        }
    }
}

impl<'a> CableJob<'a> {
    /// The robot of `cfg` (its cable entries' anchors, given as `anchors`) at `points`.
    pub fn of(cfg: &'a crate::model::Config, anchors: &'a [Vec3], points: &'a [Vec3]) -> Self {
        CableJob {
            mech: &cfg.mechanism,
            design: cfg.design,
            req: &cfg.requirements,
            anchors,
            leg: cfg.cables.has_leg(),
            points,
            rigid: None,
            orientations: Orientations::REFERENCE,
            spatial: cfg.cables.is_spatial(),
        }
    }

    /// This job for the rigid platform `rigid` at `orientations`.
    pub fn rigid(self, rigid: &'a Rigid, orientations: Orientations<'a>) -> Self {
        CableJob {
            rigid: Some(rigid),
            orientations,
            ..self
        }
    }

    /// Refuses what [`Backend::reduce_cables`] does not take: a rigid platform or a robot
    /// without the leg (no k to sweep).
    pub fn check_lines(&self) -> Result<()> {
        self.check()?;
        if self.rigid.is_some() || self.spatial || !self.leg {
            return Err(Error::input(
                "internal: the candidates' lines in k are those of a translating platform with \
                    the leg",
            ));
        }
        Ok(())
    }

    /// Refuses a rigid platform's job without its platform, orientations that do not match
    /// the points, and an empty orientation set.
    pub fn check(&self) -> Result<()> {
        if self.spatial && self.rigid.is_none() {
            return Err(Error::input(
                "internal: a rigid platform's cables evaluated as a point mass (build the job \
                    with CableJob::rigid)",
            ));
        }
        match self.orientations {
            Orientations::Each(o) if o.len() != self.points.len() => {
                Err(Error::input("internal: one orientation per point expected"))
            }
            Orientations::Every([]) => Err(Error::input("no orientations to evaluate")),
            _ => Ok(()),
        }
    }
}

use crate::physics::spatial::{Orientation, Rigid};

/// A compute backend.
pub trait Backend {
    fn info(&self) -> BackendInfo;

    /// Evaluates every design at every position; the result is candidate-major:
    /// index `c * poses.len() + j` holds design `c` at position `j`.
    fn evaluate(&mut self, job: &EvalJob) -> Result<Vec<PoseEval>>;

    /// Per design, the extremes and counts over the masked positions (pose indices are
    /// indices into `job.poses`).
    fn reduce(&mut self, job: &EvalJob) -> Result<Vec<CandidateReduction>>;

    /// [`reduce`](Backend::reduce) for several geometries of a design space at once: `jobs`
    /// share their poses, directions and designs and differ in the mechanism and requirements
    /// (one job per geometry); returns each job's reductions. The GPU runs a batch in one
    /// dispatch of the pose terms and one of the reduction per chunk (the geometry an index of
    /// the candidates and of the terms); this default, one job at a time, is the CPU's.
    fn reduce_space(&mut self, jobs: &[EvalJob]) -> Result<Vec<Vec<CandidateReduction>>> {
        jobs.iter().map(|j| self.reduce(j)).collect()
    }

    /// Per design (its k is ignored: the free length `ls` is what counts), the feasible k of
    /// the masked poses (docs/MODEL.md §7): a max-reduction of the per-pose lower ends and a
    /// min-reduction of the upper ends. The exact design curve is made of it.
    fn k_bounds(&mut self, job: &EvalJob) -> Result<Vec<KBounds>>;

    /// A general translational cable robot (docs/MODEL.md §10) at every one of `points`: the
    /// exact capability by hyperplane shifting and the flags.
    fn evaluate_cables(&mut self, job: &CableJob) -> Result<Vec<GeneralEval>>;

    /// A translating platform with the leg at every stiffness of `ks` at the free length
    /// `job.design.ls` (its k is ignored), over `job.points`: per candidate the least
    /// capability (and where) and the counts of reachable, feasible and singular points
    /// (t_min, t_max unset: a redundant robot's tensions are not unique). Each point's facets
    /// are found once, as lines in k ([`PoseLines`](crate::physics::lines::PoseLines)), and
    /// shared by every candidate: the zonotope case's brute-force sweep. `lines`: the points'
    /// lines where the caller has them already (the CPU judges from them; a GPU finds its own
    /// on the device).
    fn reduce_cables(
        &mut self,
        job: &CableJob,
        ks: &[f64],
        lines: Option<&[crate::physics::lines::PoseLines]>,
    ) -> Result<Vec<CandidateReduction>>;

    /// Rasterizes the 3-D view's surfaces with wgpu's render pipeline offscreen
    /// (`shaders/view3d.wgsl`); `None` where the backend has no device, and the CPU rasterizer
    /// ([`crate::render::view3d::rasterize`]) draws them.
    fn rasterize_view(
        &mut self,
        _scene: &crate::render::view3d::Scene3d,
        _cam: &crate::render::view3d::Camera,
        _size: (usize, usize),
    ) -> Option<Result<crate::render::view3d::Layers>> {
        None
    }

    /// One design at every one of `points` (the common case of `eval`, slices and paths).
    fn evaluate_points(
        &mut self,
        mech: &Mechanism,
        req: &Requirements,
        dirs: &Directions,
        design: Design,
        points: &[Vec3],
    ) -> Result<Vec<PoseEval>> {
        self.evaluate(&EvalJob {
            mech,
            req,
            dirs,
            designs: &[design],
            poses: Poses::Points { points, mask: None },
        })
    }
}

/// Chooses the backend for `choice`; with `auto`, says on stderr (unless `quiet`) which one it
/// chose and why. `auto` passes over software adapters (device type Cpu, e.g. lavapipe): the
/// native CPU backend is faster than a software GPU on the same cores (BENCHMARKS.md); name
/// one with `WGPU_ADAPTER_NAME` or use `--backend gpu` to run on it anyway.
pub fn select(choice: BackendChoice, quiet: bool) -> Result<Box<dyn Backend>> {
    select_for(choice, quiet, &crate::model::Config::default())
}

/// [`select`] for the robot of `cfg`: `auto` takes the CPU, and says why, for a robot with
/// more cables than the GPU kernel holds (it would fail there).
pub fn select_for(
    choice: BackendChoice,
    quiet: bool,
    cfg: &crate::model::Config,
) -> Result<Box<dyn Backend>> {
    let cables = cfg.cables.cables.len();
    let max = match cfg.cables.is_spatial() {
        true => gpu::layout::MAX_SPATIAL_CABLES as usize,
        false => gpu::layout::MAX_CABLES as usize,
    };
    match choice {
        BackendChoice::Cpu => Ok(Box::new(cpu::CpuBackend::new())),
        BackendChoice::Gpu => Ok(Box::new(gpu::GpuBackend::new()?)),
        BackendChoice::Auto if cables > max => {
            let c = cpu::CpuBackend::new();
            if !quiet {
                eprintln!(
                    "wsmap: backend auto: using the {} because the GPU kernel holds at most \
                        {max} cables and this robot has {cables}",
                    c.info().name
                );
            }
            Ok(Box::new(c))
        }
        BackendChoice::Auto => match gpu::GpuBackend::new_unless_software() {
            Ok(g) => {
                if !quiet {
                    eprintln!("wsmap: backend auto: using the GPU, {}", g.info().name);
                }
                Ok(Box::new(g))
            }
            Err(e) => {
                let c = cpu::CpuBackend::new();
                if !quiet {
                    eprintln!(
                        "wsmap: backend auto: using the {} because no GPU could be used ({e})",
                        c.info().name
                    );
                }
                Ok(Box::new(c))
            }
        },
    }
}
