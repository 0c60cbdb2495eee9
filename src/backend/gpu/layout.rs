//! `#[repr(C)]` Pod mirrors of the WGSL structs in `shaders/common.wgsl` and
//! `shaders/reduce.wgsl` (keep in sync; `tests/gpu_layout.rs` parses the WGSL with naga and
//! holds every offset and size equal), the constants prepended to every kernel, and the
//! assembly of each kernel's source.

use crate::backend::reduce::NO_INDEX;
use crate::physics::{DET_EPS, LENGTH_EPS};
use bytemuck::{Pod, Zeroable};

/// Invocations per workgroup (1-D), `WG` in WGSL.
pub const WG: u32 = 256;
/// Candidate lanes per workgroup of the reduction kernel, `RWG` in WGSL (two warps: sweeps
/// group candidates by L_s, often fewer than 256 at a time).
pub const RWG: u32 = 64;
/// Most workgroups per dispatch dimension (WebGPU / Vulkan minimum limit).
pub const MAX_WORKGROUPS_PER_DIM: u32 = 65_535;

/// Pose flags (`PoseTerms.flags`): bits 0–1 the singularity (0 none).
pub const SING_LEG: u32 = 1;
pub const SING_WINCH: u32 = 2;
pub const SING_COPLANAR: u32 = 3;
pub const SING_MASK: u32 = 3;
pub const POSE_SWING_OK: u32 = 4;
pub const POSE_IN_MASK: u32 = 8;
/// Result flags (`EvalOut.flags`).
pub const OUT_REACHABLE: u32 = 1;
pub const OUT_STATIC_FEASIBLE: u32 = 2;
pub const OUT_FEASIBLE: u32 = 4;
pub const OUT_SINGULAR: u32 = 8;
/// `CableOut.flags` of `shaders/cables.wgsl`.
pub const CABLE_REACHABLE: u32 = 1;
pub const CABLE_FEASIBLE: u32 = 2;
pub const CABLE_SINGULAR: u32 = 4;
/// Most cables the GPU kernel holds per thread (the CPU has no limit).
pub const MAX_CABLES: u32 = 16;
/// The f32 kernel's thresholds for parallel pairs and in-plane generators: f32 rounding of
/// unit vectors is ~1e-7, so the f64 reference's 1e-9 and 1e-12 would read noise as geometry.
pub const CABLE_PARALLEL_EPS: f64 = 1e-5;
pub const CABLE_IN_PLANE_EPS: f64 = 1e-6;
/// Most cables `shaders/spatial.wgsl` holds per thread: C(12, 5) = 792 facet pairs per pose.
pub const MAX_SPATIAL_CABLES: u32 = 12;
/// The f32 twins of `physics::spatial::{RANK_EPS, IN_PLANE_EPS, FORCE_PART_EPS}`: the
/// elimination of five f32 wrenches leaves ~1e-6 where the f64 one leaves 1e-15, so a pivot
/// below 1e-4 counts as rank-deficient, a |ν·w| below 1e-5 as in the plane and a force part
/// below 1e-4 as none.
pub const SPATIAL_RANK_EPS: f64 = 1e-4;
pub const SPATIAL_IN_PLANE_EPS: f64 = 1e-5;
pub const SPATIAL_FORCE_EPS: f64 = 1e-4;

/// Keep in sync with `Params` in shaders/common.wgsl (a uniform buffer).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, Pod, Zeroable)]
pub struct GpuParams {
    pub winch0: [f32; 4],
    pub winch1: [f32; 4],
    pub winch2: [f32; 4],
    pub grid_origin: [f32; 4],
    pub grid_step: [f32; 4],
    pub grid_dims: [u32; 4],
    pub mask_cylinder: [f32; 4],
    pub anchor_sum: [f32; 4],
    pub gravity: f32,
    pub mass: f32,
    pub rod_length: f32,
    pub swing_cos: f32,
    pub compression_limit: f32,
    pub accel: f32,
    pub fmin: f32,
    pub fmax: f32,
    pub inf: f32,
    pub has_fmax: u32,
    pub n_poses: u32,
    pub n_candidates: u32,
    pub n_dirs: u32,
    pub exact_dirs: u32,
    pub pose_offset: u32,
    /// Geometries of a design-space batch (one `GpuParams` each in the binding).
    pub n_geometries: u32,
}

/// Keep in sync with `PoseTerms` in shaders/common.wgsl (twin of `physics::PoseTerms`).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, Pod, Zeroable)]
pub struct GpuPoseTerms {
    pub leg: f32,
    pub len: [f32; 3],
    pub share: [f32; 3],
    pub weight: [f32; 3],
    pub lo: [f32; 3],
    pub hi: [f32; 3],
    pub inv_lo: [f32; 3],
    pub inv_hi: [f32; 3],
    pub flags: u32,
    pub pad0: u32,
}

/// Keep in sync with `Candidate` in shaders/common.wgsl (twin of `model::Design`).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, Pod, Zeroable)]
pub struct GpuCandidate {
    pub k: f32,
    pub ls: f32,
    /// Which geometry of the batch (0 for one robot).
    pub geometry: u32,
    pub pad0: u32,
}

/// Keep in sync with `EvalOut` in shaders/common.wgsl (twin of `physics::PoseEval`).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, Pod, Zeroable)]
pub struct GpuEvalOut {
    pub t_lo: [f32; 3],
    pub t_hi: [f32; 3],
    pub t_min: f32,
    pub t_max: f32,
    pub t_rest_min: f32,
    pub accel_max: f32,
    pub spring_force: f32,
    pub flags: u32,
}

/// Keep in sync with `ReducePartial` in shaders/reduce.wgsl (twin of `CandidateReduction`).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, Pod, Zeroable)]
pub struct GpuReducePartial {
    pub t_min: f32,
    pub t_min_at: u32,
    pub t_max: f32,
    pub t_max_at: u32,
    pub accel_min: f32,
    pub accel_min_at: u32,
    pub n_masked: u32,
    pub n_reachable: u32,
    pub n_feasible: u32,
    pub n_singular: u32,
    pub pad0: u32,
    pub pad1: u32,
}

const _: () = assert!(std::mem::size_of::<GpuParams>() == 192);
const _: () = assert!(std::mem::size_of::<GpuPoseTerms>() == 96);
const _: () = assert!(std::mem::size_of::<GpuCandidate>() == 16);
const _: () = assert!(std::mem::size_of::<GpuEvalOut>() == 48);
const _: () = assert!(std::mem::size_of::<GpuReducePartial>() == 48);

/// Keep in sync with `KPartial` in shaders/k_bounds.wgsl (twin of `backend::KBounds`).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, Pod, Zeroable)]
pub struct GpuKPartial {
    pub lo: f32,
    pub lo_at: u32,
    pub hi: f32,
    pub hi_at: u32,
    pub never_at: u32,
    pub n_masked: u32,
    /// Bit 0: the lower end is strict; bit 1: the upper end is strict.
    pub strict: u32,
    pub pad0: u32,
}
const _: () = assert!(std::mem::size_of::<GpuKPartial>() == 32);

/// Keep in sync with `CableInfo` in shaders/cables.wgsl (a uniform buffer).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, Pod, Zeroable)]
pub struct GpuCableInfo {
    pub n_cables: u32,
    pub leg: u32,
    pub pad0: u32,
    pub pad1: u32,
}

/// Keep in sync with `SpatialInfo` in shaders/spatial.wgsl (a uniform buffer).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, Pod, Zeroable)]
pub struct GpuSpatialInfo {
    pub n_cables: u32,
    /// 1: one rotation per point; 0: the first for every point.
    pub per_point: u32,
    pub pad0: u32,
    pub pad1: u32,
    /// The centre of mass (xyz, platform frame) and the moment scale L (w).
    pub com: [f32; 4],
    pub inertia0: [f32; 4],
    pub inertia1: [f32; 4],
    pub inertia2: [f32; 4],
    /// x: the required angular acceleration, rad/s².
    pub angular: [f32; 4],
}
const _: () = assert!(std::mem::size_of::<GpuSpatialInfo>() == 96);

/// Keep in sync with `Rotation` in shaders/spatial.wgsl: R by rows.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, Pod, Zeroable)]
pub struct GpuRotation {
    pub r0: [f32; 4],
    pub r1: [f32; 4],
    pub r2: [f32; 4],
}

/// Keep in sync with `CableOut` in shaders/cables.wgsl (twin of `physics::cables::GeneralEval`).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, Pod, Zeroable)]
pub struct GpuCableOut {
    pub accel_max: f32,
    /// (i << 16) | j of the limiting facet's cables, `NO_INDEX` when none.
    pub facet: u32,
    pub flags: u32,
    /// The capability with tensions in [0, ∞) (`GeneralEval::rest_accel`).
    pub rest_accel: f32,
}

/// The compute kernels, one WGSL file each.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kernel {
    PoseTerms,
    Evaluate,
    Reduce,
    KBounds,
    Cables,
    CableLines,
    CableReduce,
    Spatial,
}

impl Kernel {
    pub const ALL: [Kernel; 8] = [
        Kernel::PoseTerms,
        Kernel::Evaluate,
        Kernel::Reduce,
        Kernel::KBounds,
        Kernel::Cables,
        Kernel::CableLines,
        Kernel::CableReduce,
        Kernel::Spatial,
    ];

    pub fn file(self) -> &'static str {
        match self {
            Kernel::PoseTerms => "pose_terms.wgsl",
            Kernel::Evaluate => "evaluate.wgsl",
            Kernel::Reduce => "reduce.wgsl",
            Kernel::KBounds => "k_bounds.wgsl",
            Kernel::Cables => "cables.wgsl",
            Kernel::CableLines => "cable_lines.wgsl",
            Kernel::CableReduce => "cable_reduce.wgsl",
            Kernel::Spatial => "spatial.wgsl",
        }
    }

    /// The kernel's WGSL after common.wgsl: the files it shares with other kernels, then its
    /// own.
    fn body(self) -> Vec<&'static str> {
        const FACETS: &str = include_str!("../../../shaders/facets.wgsl");
        match self {
            Kernel::PoseTerms => vec![include_str!("../../../shaders/pose_terms.wgsl")],
            Kernel::Evaluate => vec![include_str!("../../../shaders/evaluate.wgsl")],
            Kernel::Reduce => vec![include_str!("../../../shaders/reduce.wgsl")],
            Kernel::KBounds => vec![include_str!("../../../shaders/k_bounds.wgsl")],
            Kernel::Cables => vec![FACETS, include_str!("../../../shaders/cables.wgsl")],
            Kernel::CableLines => {
                vec![FACETS, include_str!("../../../shaders/cable_lines.wgsl")]
            }
            Kernel::CableReduce => vec![include_str!("../../../shaders/cable_reduce.wgsl")],
            Kernel::Spatial => vec![include_str!("../../../shaders/spatial.wgsl")],
        }
    }
}

/// The vec4s one point's lines take in `cable_lines.wgsl`: a header and one slot per facet of
/// `n_cables` cables (each pair, both signs). WGSL twin: `cable_lines_stride` in common.wgsl.
pub fn cable_lines_stride(n_cables: usize) -> usize {
    1 + n_cables * n_cables.saturating_sub(1)
}

/// The shared WGSL (`shaders/common.wgsl`).
pub const COMMON_WGSL: &str = include_str!("../../../shaders/common.wgsl");

/// The constants every kernel sees, generated from the Rust definitions.
pub fn constants_wgsl() -> String {
    let u = |name: &str, v: u32| format!("const {name}: u32 = {v}u;\n");
    let f = |name: &str, v: f64| format!("const {name}: f32 = {v:e};\n");
    [
        u("WG", WG),
        u("RWG", RWG),
        f("LENGTH_EPS", LENGTH_EPS),
        f("DET_EPS", DET_EPS),
        f("LIMIT_TOL", crate::physics::statics::LIMIT_TOL),
        f("FREE_TOL", crate::physics::statics::FREE_TOL),
        f("CYLINDER_TOL", crate::workspace::grid::CYLINDER_TOL),
        u("SING_LEG", SING_LEG),
        u("SING_WINCH", SING_WINCH),
        u("SING_COPLANAR", SING_COPLANAR),
        u("SING_MASK", SING_MASK),
        u("POSE_SWING_OK", POSE_SWING_OK),
        u("POSE_IN_MASK", POSE_IN_MASK),
        u("OUT_REACHABLE", OUT_REACHABLE),
        u("OUT_STATIC_FEASIBLE", OUT_STATIC_FEASIBLE),
        u("OUT_FEASIBLE", OUT_FEASIBLE),
        u("OUT_SINGULAR", OUT_SINGULAR),
        u("NO_INDEX", NO_INDEX),
        u("CABLE_REACHABLE", CABLE_REACHABLE),
        u("CABLE_FEASIBLE", CABLE_FEASIBLE),
        u("CABLE_SINGULAR", CABLE_SINGULAR),
        u("MAX_CABLES", MAX_CABLES),
        f("CABLE_PARALLEL_EPS", CABLE_PARALLEL_EPS),
        f("CABLE_IN_PLANE_EPS", CABLE_IN_PLANE_EPS),
        u("MAX_SPATIAL_CABLES", MAX_SPATIAL_CABLES),
        f("SPATIAL_RANK_EPS", SPATIAL_RANK_EPS),
        f("SPATIAL_IN_PLANE_EPS", SPATIAL_IN_PLANE_EPS),
        f("SPATIAL_FORCE_EPS", SPATIAL_FORCE_EPS),
    ]
    .concat()
}

/// Full source of one kernel: constants, common.wgsl, the kernel file.
pub fn shader_source(kernel: Kernel) -> String {
    format!(
        "{}\n{}\n{}",
        constants_wgsl(),
        COMMON_WGSL,
        kernel.body().join("\n")
    )
}
