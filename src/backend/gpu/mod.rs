//! The GPU backend: WGSL compute kernels (f32) run by wgpu.
//!
//! Per pose chunk, `pose_terms.wgsl` computes the design-independent terms once (positions
//! from a buffer or generated from a grid description); then `evaluate.wgsl` (every pair) or
//! `reduce.wgsl` (per-candidate extremes, reduced on the GPU) runs over candidate chunks.
//! Chunks are sized so every binding fits `max_storage_buffer_binding_size` and
//! `max_buffer_size`, and dispatches are 2-D so none exceeds 65 535 workgroups per dimension.

pub mod assigned;
pub mod context;
pub mod layout;
pub mod raster;

use super::{
    Backend, BackendInfo, CableJob, CandidateReduction, EvalJob, GeneralEval, KBounds, Poses,
};
use crate::error::Error;
use crate::error::Result;
use crate::model::Design;
use crate::physics::cables::Facet;
use crate::physics::{winch_points, Directions, PoseEval, Singularity, Vec3};
use context::{workgroups_2d, Context};
use layout::*;

/// wgpu device and pipelines; see the module docs.
pub struct GpuBackend {
    ctx: Context,
    max_binding_override: Option<u64>,
}

impl GpuBackend {
    /// Opens the adapter chosen by `WGPU_BACKEND` / `WGPU_ADAPTER_NAME` (else the best one)
    /// and compiles the kernels.
    pub fn new() -> Result<GpuBackend> {
        Ok(GpuBackend {
            ctx: Context::new()?,
            max_binding_override: None,
        })
    }

    /// As [`GpuBackend::new`], but refuses a software adapter (device type Cpu) unless
    /// `WGPU_ADAPTER_NAME` asked for it: what `--backend auto` wants.
    pub fn new_unless_software() -> Result<GpuBackend> {
        if std::env::var_os("WGPU_ADAPTER_NAME").is_none() {
            if let Some(info) = context::preferred_adapter_info() {
                if info.device_type == wgpu::DeviceType::Cpu {
                    return Err(crate::error::Error::gpu(format!(
                        "the best adapter found, {}, is a software implementation on the CPU \
                            (slower than the CPU backend; --backend gpu uses it anyway)",
                        info.name
                    )));
                }
            }
        }
        GpuBackend::new()
    }

    /// Caps the bytes of one binding below the device limit, to exercise chunking in tests.
    pub fn with_max_binding(mut self, bytes: u64) -> Self {
        self.max_binding_override = Some(bytes);
        self
    }

    pub fn context(&self) -> &Context {
        &self.ctx
    }

    fn max_binding(&self) -> u64 {
        let dev = self.ctx.max_binding();
        self.max_binding_override.map_or(dev, |o| o.min(dev))
    }

    /// Poses per chunk: the terms buffer (96 B each) must fit one binding.
    fn pose_chunk(&self) -> usize {
        (self.max_binding() / std::mem::size_of::<GpuPoseTerms>() as u64).max(1) as usize
    }

    fn base_params(job: &EvalJob) -> GpuParams {
        let (m, r) = (job.mech, job.req);
        let w = winch_points(m);
        let v4 = |v: &crate::physics::Vec3| [v.x as f32, v.y as f32, v.z as f32, 0.0];
        let mut p = GpuParams {
            winch0: v4(&w[0]),
            winch1: v4(&w[1]),
            winch2: v4(&w[2]),
            anchor_sum: v4(&m.anchor_sum().map_or(Vec3::zeros(), Vec3::from)),
            gravity: m.gravity as f32,
            mass: m.mass as f32,
            rod_length: m.rod_length as f32,
            swing_cos: m.swing_cos() as f32,
            compression_limit: m.compression_limit as f32,
            accel: r.accel.value as f32,
            fmin: r.fmin as f32,
            fmax: r.fmax.unwrap_or(0.0) as f32,
            has_fmax: u32::from(r.fmax.is_some()),
            inf: f32::INFINITY,
            ..Default::default()
        };
        match job.dirs {
            Directions::Exact => p.exact_dirs = 1,
            Directions::Sampled(d) => p.n_dirs = d.len() as u32,
        }
        if let Poses::Grid(g) = job.poses {
            p.grid_origin = [
                g.origin[0] as f32,
                g.origin[1] as f32,
                g.origin[2] as f32,
                0.0,
            ];
            p.grid_step = [g.step[0] as f32, g.step[1] as f32, g.step[2] as f32, 0.0];
            p.grid_dims = [g.dims[0] as u32, g.dims[1] as u32, g.dims[2] as u32, 1];
            if let Some(c) = g.mask {
                p.mask_cylinder = [c.radius as f32, c.top as f32, c.bottom as f32, 1.0];
            }
        }
        p
    }

    fn directions_buffer(&self, dirs: &Directions) -> wgpu::Buffer {
        let data: Vec<[f32; 4]> = match dirs {
            Directions::Exact => Vec::new(),
            Directions::Sampled(d) => d
                .iter()
                .map(|e| [e.x as f32, e.y as f32, e.z as f32, 0.0])
                .collect(),
        };
        self.ctx
            .storage_init("directions", bytemuck::cast_slice(&data))
    }

    /// The positions [offset, offset + count) of `job` (xyz, w = mask), or a dummy for a grid.
    fn points_buffer(&self, job: &EvalJob, offset: usize, count: usize) -> wgpu::Buffer {
        let points: Vec<[f32; 4]> = match job.poses {
            Poses::Points { points, .. } => (offset..offset + count)
                .map(|j| {
                    let p = points[j];
                    [
                        p.x as f32,
                        p.y as f32,
                        p.z as f32,
                        if job.poses.masked(j) { 1.0 } else { 0.0 },
                    ]
                })
                .collect(),
            Poses::Grid(_) => Vec::new(),
        };
        self.ctx
            .storage_init("points", bytemuck::cast_slice(&points))
    }

    /// Records the pose-terms kernel for poses [offset, offset + count) and returns the
    /// terms buffer.
    fn pose_terms(
        &self,
        enc: &mut wgpu::CommandEncoder,
        job: &EvalJob,
        base: &GpuParams,
        dirs: &wgpu::Buffer,
        offset: usize,
        count: usize,
    ) -> wgpu::Buffer {
        let params = GpuParams {
            n_poses: count as u32,
            pose_offset: offset as u32,
            ..*base
        };
        self.batch_terms(enc, job, &[params], dirs, (offset, count))
    }

    /// The params of one (pose chunk, candidate chunk) dispatch.
    fn chunk_params(
        &self,
        base: &GpuParams,
        poses: usize,
        candidates: usize,
        offset: usize,
    ) -> wgpu::Buffer {
        let p = GpuParams {
            n_poses: poses as u32,
            n_candidates: candidates as u32,
            pose_offset: offset as u32,
            ..*base
        };
        self.ctx.storage_init("params", bytemuck::bytes_of(&p))
    }

    /// A per-candidate reduction on the GPU (`reduce.wgsl`, `k_bounds.wgsl`) of one job or a
    /// batch of a design space's geometries (`jobs` sharing poses, directions and designs):
    /// per chunk of poses one pose-terms dispatch for every geometry (terms geometry-major,
    /// each geometry's `GpuParams` one element of the params binding), then `kernel` over rows
    /// of candidate lanes (each carrying its geometry) × pose runs; its partials `P` read back,
    /// converted and merged on the host in f64. Returns each job's results.
    fn reduce_partials<P: bytemuck::Pod, R: Copy + Default>(
        &mut self,
        jobs: &[EvalJob],
        kernel: Kernel,
        convert: fn(&P) -> R,
        merge: fn(R, R) -> R,
    ) -> Result<Vec<Vec<R>>> {
        let Some(first) = jobs.first() else {
            return Ok(Vec::new());
        };
        first.check()?;
        let same = |j: &EvalJob| {
            j.designs == first.designs && j.dirs == first.dirs && j.poses == first.poses
        };
        if !jobs.iter().all(same) {
            return Err(Error::gpu(
                "internal: a batch of geometries must share its poses, directions and designs",
            ));
        }
        let (g_n, n, nc) = (jobs.len(), first.poses.len(), first.designs.len());
        let bases: Vec<GpuParams> = jobs.iter().map(Self::base_params).collect();
        let dirs = self.directions_buffer(first.dirs);
        let one = Self::candidates(first.designs);
        let cands: Vec<GpuCandidate> = (0..g_n as u32)
            .flat_map(|g| one.iter().map(move |c| GpuCandidate { geometry: g, ..*c }))
            .collect();
        let mut out = vec![vec![R::default(); nc]; g_n];
        let chunk = (self.pose_chunk() / g_n).max(1);
        let mut offset = 0;
        while offset < n {
            let count = chunk.min(n - offset);
            let all = |n_candidates: usize| -> Vec<GpuParams> {
                (bases.iter())
                    .map(|b| GpuParams {
                        n_poses: count as u32,
                        n_candidates: n_candidates as u32,
                        pose_offset: offset as u32,
                        n_geometries: g_n as u32,
                        ..*b
                    })
                    .collect()
            };
            let mut enc = self.ctx.encoder();
            let terms = self.batch_terms(&mut enc, first, &all(0), &dirs, (offset, count));
            self.ctx.queue.submit([enc.finish()]);
            let params = |n| {
                self.ctx
                    .storage_init("params", bytemuck::cast_slice(&all(n)))
            };
            self.reduce_chunk::<P>(kernel, (&cands, count), &params, (&terms, &[]), |c, p| {
                let (g, i) = (c / nc, c % nc);
                out[g][i] = merge(out[g][i], convert(p));
            })?;
            offset += count;
        }
        Ok(out)
    }

    /// One chunk of `count` poses reduced per candidate: `kernel` bound to [params, `data`,
    /// candidates, partials, `extra`…] (`params(n)`: the params of a dispatch of n candidates)
    /// over rows of RWG candidate lanes × pose runs, in as many dispatches as the partials'
    /// binding needs; `put(candidate, partial)` takes each partial read back.
    fn reduce_chunk<P: bytemuck::Pod>(
        &self,
        kernel: Kernel,
        (cands, count): (&[GpuCandidate], usize),
        params: &dyn Fn(usize) -> wgpu::Buffer,
        (data, extra): (&wgpu::Buffer, &[&wgpu::Buffer]),
        mut put: impl FnMut(usize, &P),
    ) -> Result<()> {
        let part_size = std::mem::size_of::<P>() as u64;
        let total = cands.len();
        let (gx, per) = self.reduction_shape(total, count, part_size);
        for c0 in (0..total).step_by(per) {
            let c1 = (c0 + per).min(total);
            let parts = (c1 - c0) * gx as usize;
            let mut enc = self.ctx.encoder();
            let cand_buf = self
                .ctx
                .storage_init("candidates", bytemuck::cast_slice(&cands[c0..c1]));
            let part_buf = self.ctx.storage_out("partials", parts as u64 * part_size);
            let params = params(c1 - c0);
            let mut buffers = vec![&params, data, &cand_buf, &part_buf];
            buffers.extend_from_slice(extra);
            let rows = ((c1 - c0) as u32).div_ceil(RWG);
            self.ctx.dispatch(&mut enc, kernel, &buffers, [gx, rows]);
            let res: Vec<P> = self.ctx.read_back(enc, &part_buf, parts)?;
            for (k, p) in res.iter().enumerate() {
                put(c0 + k / gx as usize, p);
            }
        }
        Ok(())
    }

    /// The shape of a per-candidate reduction over `count` poses: x workgroups (pose runs) and
    /// candidates per dispatch. Rows of RWG candidate lanes (y) × pose runs (x): enough in all
    /// to fill the device (a few per core on a CPU adapter such as lavapipe, thousands on a
    /// GPU), few enough that each lane walks a long run per partial; the partials of one
    /// dispatch must fit a binding and the rows 65 535.
    fn reduction_shape(&self, nc: usize, count: usize, part_size: u64) -> (u32, usize) {
        let target: u32 = if self.ctx.adapter.get_info().device_type == wgpu::DeviceType::Cpu {
            32
        } else {
            4096
        };
        let rows = (nc as u32).div_ceil(RWG);
        let fit = (self.max_binding() / (part_size * u64::from(RWG))).clamp(1, 65_535) as u32;
        let gx = (target / rows.max(1)).clamp(1, (count as u32).div_ceil(64).clamp(1, fit));
        let per = ((self.max_binding() / (part_size * u64::from(gx))).max(1) as usize)
            .min(self.max_wg() as usize * RWG as usize)
            .max(RWG as usize)
            / RWG as usize
            * RWG as usize;
        (gx, per)
    }

    fn max_wg(&self) -> u32 {
        self.ctx
            .limits
            .max_compute_workgroups_per_dimension
            .min(MAX_WORKGROUPS_PER_DIM)
    }

    fn candidates(designs: &[Design]) -> Vec<GpuCandidate> {
        designs
            .iter()
            .map(|d| GpuCandidate {
                k: d.k as f32,
                ls: d.ls as f32,
                ..Default::default()
            })
            .collect()
    }
}

/// f32 kernel output to the f64 result type (singular poses get NaN as on the CPU).
fn to_pose_eval(t: &GpuPoseTerms, o: &GpuEvalOut) -> PoseEval {
    let singular = match t.flags & SING_MASK {
        0 => None,
        SING_LEG => Some(Singularity::LegZero),
        SING_WINCH => Some(Singularity::AtWinch),
        _ => Some(Singularity::Coplanar),
    };
    let f = |v: f32| {
        if singular.is_some() {
            f64::NAN
        } else {
            f64::from(v)
        }
    };
    PoseEval {
        leg: f64::from(t.leg),
        spring_force: f64::from(o.spring_force),
        len: t.len.map(f64::from),
        t_lo: o.t_lo.map(f),
        t_hi: o.t_hi.map(f),
        t_min: f(o.t_min),
        t_max: f(o.t_max),
        t_rest_min: f(o.t_rest_min),
        accel_max: f(o.accel_max),
        reachable: o.flags & OUT_REACHABLE != 0,
        static_feasible: o.flags & OUT_STATIC_FEASIBLE != 0,
        feasible: o.flags & OUT_FEASIBLE != 0,
        singular,
    }
}

fn from_partial(p: &GpuReducePartial) -> CandidateReduction {
    CandidateReduction {
        t_min: f64::from(p.t_min),
        t_min_at: p.t_min_at,
        t_max: f64::from(p.t_max),
        t_max_at: p.t_max_at,
        accel_min: f64::from(p.accel_min),
        accel_min_at: p.accel_min_at,
        n_masked: u64::from(p.n_masked),
        n_reachable: u64::from(p.n_reachable),
        n_feasible: u64::from(p.n_feasible),
        n_singular: u64::from(p.n_singular),
    }
}

/// A partial of `k_bounds.wgsl` as the f64 type (+∞ comes back as f32 +∞).
fn from_k_partial(p: &GpuKPartial) -> KBounds {
    KBounds {
        lo: f64::from(p.lo),
        lo_strict: p.strict & 1 != 0,
        lo_at: p.lo_at,
        hi: f64::from(p.hi),
        hi_strict: p.strict & 2 != 0,
        hi_at: p.hi_at,
        never_at: p.never_at,
        n_masked: u64::from(p.n_masked),
    }
}

impl GpuBackend {
    /// A rigid platform's cables (`shaders/spatial.wgsl`): one dispatch per chunk of points
    /// and, for a set of orientations, per orientation (the results combined on the host as
    /// the CPU combines them), then the clearances.
    fn evaluate_spatial(
        &mut self,
        job: &CableJob,
        rigid: &crate::physics::spatial::Rigid,
    ) -> Result<Vec<GeneralEval>> {
        use crate::backend::Orientations;
        use crate::physics::spatial::{apply_clearance, combine};
        let n_cables = job.anchors.len();
        if n_cables > MAX_SPATIAL_CABLES as usize {
            return Err(Error::input(format!(
                "mechanism.cable: {n_cables} cables with attach points; the GPU's 6-DOF kernel \
                    holds at most {MAX_SPATIAL_CABLES} (the CPU backend takes any number: \
                    --backend cpu)"
            )));
        }
        let anchors = self.vec4_buffer("anchors", job.anchors);
        let attach = self.vec4_buffer("attach", &rigid.attach);
        let row = |m: &nalgebra::Matrix3<f64>, i: usize| {
            [m[(i, 0)] as f32, m[(i, 1)] as f32, m[(i, 2)] as f32, 0.0]
        };
        let c = rigid.com;
        let info = |per_point: bool| GpuSpatialInfo {
            n_cables: n_cables as u32,
            per_point: u32::from(per_point),
            com: [
                c.x as f32,
                c.y as f32,
                c.z as f32,
                rigid.length_scale() as f32,
            ],
            inertia0: row(&rigid.inertia, 0),
            inertia1: row(&rigid.inertia, 1),
            inertia2: row(&rigid.inertia, 2),
            angular: [job.req.angular_accel as f32, 0.0, 0.0, 0.0],
            ..Default::default()
        };
        let rotation = |o: &crate::physics::spatial::Orientation| {
            let m = o.matrix();
            GpuRotation {
                r0: row(&m, 0),
                r1: row(&m, 1),
                r2: row(&m, 2),
            }
        };
        let chunk = (self.max_binding() / 48).max(1) as usize;
        let passes: Vec<(bool, Vec<GpuRotation>)> = match job.orientations {
            Orientations::Each(o) => vec![(true, o.iter().map(rotation).collect())],
            Orientations::Every(o) => o.iter().map(|o| (false, vec![rotation(o)])).collect(),
        };
        let mut out: Vec<GeneralEval> = Vec::new();
        for (pass, (per_point, rots)) in passes.iter().enumerate() {
            let info = self.ctx.uniform(bytemuck::bytes_of(&info(*per_point)));
            let got = self.cable_chunks(
                job,
                Kernel::Spatial,
                chunk,
                |ctx, [params, points, res], start, len| {
                    let r = match per_point {
                        true => &rots[start..start + len],
                        false => &rots[..],
                    };
                    let r = ctx.storage_init("rotations", bytemuck::cast_slice(r));
                    vec![
                        params,
                        anchors.clone(),
                        attach.clone(),
                        points,
                        info.clone(),
                        r,
                        res,
                    ]
                },
            )?;
            let got_all: Vec<GeneralEval> = got.iter().map(from_spatial_out).collect();
            out = match pass {
                0 => got_all,
                _ => out
                    .into_iter()
                    .zip(got_all)
                    .map(|(a, b)| combine(a, b))
                    .collect(),
            };
        }
        for (j, (p, e)) in job.points.iter().zip(out.iter_mut()).enumerate() {
            if !e.singular {
                let os = job.orientations.of(j);
                apply_clearance(job.anchors, rigid, job.req, os.iter().map(|o| (*p, *o)), e);
            }
        }
        Ok(out)
    }
}

impl GpuBackend {
    /// A cable kernel (`cables.wgsl` or `spatial.wgsl`) over the points of `job`, in chunks
    /// of at most `chunk`: per chunk the points and the params (its offset among the points)
    /// uploaded and a results buffer made, `bindings(ctx, [params, points, results], start,
    /// len)` the kernel's buffers in binding order, one dispatch, the results read back.
    fn cable_chunks(
        &mut self,
        job: &CableJob,
        kernel: Kernel,
        chunk: usize,
        mut bindings: impl FnMut(&Context, [wgpu::Buffer; 3], usize, usize) -> Vec<wgpu::Buffer>,
    ) -> Result<Vec<GpuCableOut>> {
        let base = Self::cable_params(job);
        let mut out = Vec::with_capacity(job.points.len());
        for (c, pts) in job.points.chunks(chunk).enumerate() {
            let points = self.vec4_buffer("points", pts);
            let params = GpuParams {
                n_poses: pts.len() as u32,
                pose_offset: (c * chunk) as u32,
                ..base
            };
            let params = self.ctx.storage_init("params", bytemuck::bytes_of(&params));
            let res = self.ctx.storage_out(
                "cable results",
                (pts.len() * std::mem::size_of::<GpuCableOut>()) as u64,
            );
            let buffers = bindings(
                &self.ctx,
                [params, points, res.clone()],
                c * chunk,
                pts.len(),
            );
            let mut enc = self.ctx.encoder();
            self.ctx.dispatch(
                &mut enc,
                kernel,
                &buffers.iter().collect::<Vec<_>>(),
                workgroups_2d((pts.len() as u32).div_ceil(WG), self.max_wg()),
            );
            out.extend(self.ctx.read_back::<GpuCableOut>(enc, &res, pts.len())?);
        }
        Ok(out)
    }
}

impl GpuBackend {
    /// The params every cable kernel reads of `job` (mechanism, requirements, exact
    /// directions; the pose counts are the chunk's).
    fn cable_params(job: &CableJob) -> GpuParams {
        Self::base_params(&EvalJob {
            mech: job.mech,
            req: job.req,
            dirs: &Directions::Exact,
            designs: &[job.design],
            poses: Poses::Points {
                points: job.points,
                mask: None,
            },
        })
    }

    /// Vectors as a storage buffer of vec4<f32> (w = 0): positions, anchors.
    fn vec4_buffer(&self, label: &str, v: &[Vec3]) -> wgpu::Buffer {
        let data: Vec<[f32; 4]> = v
            .iter()
            .map(|v| [v.x as f32, v.y as f32, v.z as f32, 0.0])
            .collect();
        self.ctx.storage_init(label, bytemuck::cast_slice(&data))
    }

    /// Refuses more cables than the translational kernels hold.
    fn check_cable_count(n_cables: usize) -> Result<()> {
        if n_cables > MAX_CABLES as usize {
            return Err(Error::input(format!(
                "mechanism.cable: {n_cables} cables; the GPU kernel holds at most {MAX_CABLES} \
                    (use --backend cpu)"
            )));
        }
        Ok(())
    }
}

/// A [`GeneralEval`] from the output of `shaders/cables.wgsl` or `shaders/spatial.wgsl`
/// (`CableOut`, shared), `facet` unpacking the kernel's facet word.
fn from_cable_out(o: &GpuCableOut, facet: impl Fn(u32) -> Facet) -> GeneralEval {
    if o.flags & CABLE_SINGULAR != 0 {
        return GeneralEval::singular();
    }
    GeneralEval {
        accel_max: f64::from(o.accel_max),
        rest_accel: f64::from(o.rest_accel),
        facet: (o.facet != crate::backend::reduce::NO_INDEX).then(|| facet(o.facet)),
        reachable: o.flags & CABLE_REACHABLE != 0,
        feasible: o.flags & CABLE_FEASIBLE != 0,
        singular: false,
        clearance: None,
    }
}

/// A rigid platform's [`GeneralEval`]: five cables of 5 bits each in the facet word.
fn from_spatial_out(o: &GpuCableOut) -> GeneralEval {
    from_cable_out(o, |f| {
        Facet::of(&[0, 5, 10, 15, 20].map(|s| ((f >> s) & 31) as usize))
    })
}

impl Backend for GpuBackend {
    fn rasterize_view(
        &mut self,
        scene: &crate::render::view3d::Scene3d,
        cam: &crate::render::view3d::Camera,
        size: (usize, usize),
    ) -> Option<Result<crate::render::view3d::Layers>> {
        Some(raster::rasterize(&self.ctx, scene, cam, size))
    }

    fn info(&self) -> BackendInfo {
        let i = self.ctx.adapter.get_info();
        BackendInfo {
            kind: super::BackendKind::Gpu,
            name: format!("{} ({:?}, {:?})", i.name, i.backend, i.device_type),
            precision: "f32".into(),
            adapter: Some(context::describe_adapter(&self.ctx.adapter)),
            scheduler_gpu: self.ctx.pinned.clone(),
        }
    }

    fn evaluate(&mut self, job: &EvalJob) -> Result<Vec<PoseEval>> {
        job.check()?;
        let n = job.poses.len();
        let nc = job.designs.len();
        let mut out = vec![PoseEval::nan(); n * nc];
        let base = Self::base_params(job);
        let dirs = self.directions_buffer(job.dirs);
        let cands = Self::candidates(job.designs);
        let pairs_per_binding =
            (self.max_binding() / std::mem::size_of::<GpuEvalOut>() as u64).max(1) as usize;
        let mut offset = 0;
        while offset < n {
            let count = self.pose_chunk().min(pairs_per_binding).min(n - offset);
            let mut enc = self.ctx.encoder();
            let terms_buf = self.pose_terms(&mut enc, job, &base, &dirs, offset, count);
            let terms: Vec<GpuPoseTerms> = self.ctx.read_back(enc, &terms_buf, count)?;
            let per = (pairs_per_binding / count).max(1);
            for c0 in (0..nc).step_by(per) {
                let c1 = (c0 + per).min(nc);
                let pairs = count * (c1 - c0);
                let mut enc = self.ctx.encoder();
                let cand_buf = self
                    .ctx
                    .storage_init("candidates", bytemuck::cast_slice(&cands[c0..c1]));
                let res_buf = self.ctx.storage_out(
                    "results",
                    (pairs * std::mem::size_of::<GpuEvalOut>()) as u64,
                );
                let params = self.chunk_params(&base, count, c1 - c0, offset);
                let wgs = workgroups_2d((pairs as u32).div_ceil(WG), self.max_wg());
                self.ctx.dispatch(
                    &mut enc,
                    Kernel::Evaluate,
                    &[&params, &terms_buf, &cand_buf, &res_buf],
                    wgs,
                );
                let res: Vec<GpuEvalOut> = self.ctx.read_back(enc, &res_buf, pairs)?;
                for (k, r) in res.iter().enumerate() {
                    let (c, j) = (c0 + k / count, k % count);
                    out[c * n + offset + j] = to_pose_eval(&terms[j], r);
                }
            }
            offset += count;
        }
        Ok(out)
    }

    fn evaluate_cables(&mut self, job: &CableJob) -> Result<Vec<GeneralEval>> {
        job.check()?;
        if let Some(rigid) = job.rigid {
            return self.evaluate_spatial(job, rigid);
        }
        let n_cables = job.anchors.len();
        Self::check_cable_count(n_cables)?;
        let anchors = self.vec4_buffer("anchors", job.anchors);
        let cand = self.ctx.storage_init(
            "design",
            bytemuck::cast_slice(&Self::candidates(&[job.design])),
        );
        let info = GpuCableInfo {
            n_cables: n_cables as u32,
            leg: u32::from(job.leg),
            ..Default::default()
        };
        let info = self.ctx.uniform(bytemuck::bytes_of(&info));
        let chunk = (self.max_binding() / 16).max(1) as usize;
        let got = self.cable_chunks(
            job,
            Kernel::Cables,
            chunk,
            |_, [params, points, res], _, _| {
                vec![
                    params,
                    anchors.clone(),
                    points,
                    cand.clone(),
                    info.clone(),
                    res,
                ]
            },
        )?;
        Ok(got
            .iter()
            .map(|o| {
                from_cable_out(o, |f| {
                    Facet::pair((f >> 16) as usize, (f & 0xffff) as usize)
                })
            })
            .collect())
    }

    fn reduce_cables(
        &mut self,
        job: &CableJob,
        ks: &[f64],
        _lines: Option<&[crate::physics::lines::PoseLines]>,
    ) -> Result<Vec<CandidateReduction>> {
        job.check_lines()?;
        let n_cables = job.anchors.len();
        Self::check_cable_count(n_cables)?;
        let anchors = self.vec4_buffer("anchors", job.anchors);
        let info = GpuCableInfo {
            n_cables: n_cables as u32,
            leg: 1,
            ..Default::default()
        };
        let info = self.ctx.uniform(bytemuck::bytes_of(&info));
        let ls = job.design.ls;
        let designs: Vec<Design> = ks.iter().map(|&k| Design { k, ls }).collect();
        let cands = Self::candidates(&designs);
        let base = Self::cable_params(job);
        // Each point's lines once per chunk (a chunk's lines fill at most one binding), then
        // every candidate from them.
        let stride = (cable_lines_stride(n_cables) * 16) as u64;
        let chunk = (self.max_binding() / stride).max(1) as usize;
        let mut out = vec![CandidateReduction::default(); ks.len()];
        for (c, pts) in job.points.chunks(chunk).enumerate() {
            let at = |n: usize| GpuParams {
                n_poses: pts.len() as u32,
                n_candidates: n as u32,
                pose_offset: (c * chunk) as u32,
                ..base
            };
            let points = self.vec4_buffer("points", pts);
            let lines = self
                .ctx
                .storage_out("cable lines", pts.len() as u64 * stride);
            let mut enc = self.ctx.encoder();
            let params = self.ctx.storage_init("params", bytemuck::bytes_of(&at(0)));
            self.ctx.dispatch(
                &mut enc,
                Kernel::CableLines,
                &[&params, &anchors, &points, &info, &lines],
                workgroups_2d((pts.len() as u32).div_ceil(WG), self.max_wg()),
            );
            self.ctx.queue.submit([enc.finish()]);
            let params = |n| self.ctx.storage_init("params", bytemuck::bytes_of(&at(n)));
            let data = (&lines, &[&info][..]);
            let cands = (&cands[..], pts.len());
            self.reduce_chunk::<GpuReducePartial>(
                Kernel::CableReduce,
                cands,
                &params,
                data,
                |i, p| {
                    out[i] = out[i].merge(from_partial(p));
                },
            )?;
        }
        Ok(out)
    }

    fn k_bounds(&mut self, job: &EvalJob) -> Result<Vec<KBounds>> {
        let jobs = std::slice::from_ref(job);
        let mut r = self.reduce_partials::<GpuKPartial, _>(
            jobs,
            Kernel::KBounds,
            from_k_partial,
            KBounds::merge,
        )?;
        Ok(r.remove(0))
    }

    fn reduce(&mut self, job: &EvalJob) -> Result<Vec<CandidateReduction>> {
        Ok(self.reduce_space(std::slice::from_ref(job))?.remove(0))
    }

    fn reduce_space(&mut self, jobs: &[EvalJob]) -> Result<Vec<Vec<CandidateReduction>>> {
        self.reduce_partials::<GpuReducePartial, _>(
            jobs,
            Kernel::Reduce,
            from_partial,
            CandidateReduction::merge,
        )
    }
}

impl GpuBackend {
    /// The pose-terms dispatch of a batch: poses [offset, offset + count) of `job` for every
    /// geometry of `params` (one element each), into one geometry-major terms buffer.
    fn batch_terms(
        &self,
        enc: &mut wgpu::CommandEncoder,
        job: &EvalJob,
        params: &[GpuParams],
        dirs: &wgpu::Buffer,
        (offset, count): (usize, usize),
    ) -> wgpu::Buffer {
        let points = self.points_buffer(job, offset, count);
        let threads = (params.len() * count) as u32;
        let terms = self.ctx.storage_out(
            "pose terms",
            u64::from(threads) * std::mem::size_of::<GpuPoseTerms>() as u64,
        );
        let params = self
            .ctx
            .storage_init("params", bytemuck::cast_slice(params));
        let wgs = workgroups_2d(threads.div_ceil(WG), self.max_wg());
        self.ctx.dispatch(
            enc,
            Kernel::PoseTerms,
            &[&params, &points, dirs, &terms],
            wgs,
        );
        terms
    }
}
