// common.wgsl: the structs shared with the host and the tension math, in f32.
//
// Rust twins: the functions of src/physics/statics.rs (same names, same order of operations)
// and the #[repr(C)] structs of src/backend/gpu/layout.rs (keep in sync; a naga test holds
// their offsets equal). The host prepends the constants WG, LENGTH_EPS, DET_EPS and the flag
// bits (generated from Rust, so the two cannot drift) and then one kernel file.

// Keep in sync with `GpuParams` in src/backend/gpu/layout.rs.
struct Params {
    winch0: vec4<f32>,
    winch1: vec4<f32>,
    winch2: vec4<f32>,
    // Regular grid of positions (used when grid_dims.w != 0): origin + (ix, iy, iz) * step.
    grid_origin: vec4<f32>,
    grid_step: vec4<f32>,
    grid_dims: vec4<u32>,
    // Mask cylinder for grid poses (x² + y² ≤ r², top ≤ z ≤ bottom): (r, top, bottom, on).
    mask_cylinder: vec4<f32>,
    // Σ c_i of the three anchors (xyz; 0 for the winch points): the spring shares' correction.
    anchor_sum: vec4<f32>,
    gravity: f32,
    mass: f32,
    rod_length: f32,
    swing_cos: f32,
    compression_limit: f32,
    accel: f32,
    fmin: f32,
    fmax: f32,
    // +∞, passed at run time (WGSL has no infinity literal).
    inf: f32,
    has_fmax: u32,
    n_poses: u32,
    n_candidates: u32,
    n_dirs: u32,
    exact_dirs: u32,
    pose_offset: u32,
    // Geometries of the batch (the binding holds one Params each; n_poses per geometry).
    n_geometries: u32,
}

// Keep in sync with `GpuPoseTerms` (Rust twin of physics::PoseTerms; see its field docs).
struct PoseTerms {
    leg: f32,
    len: array<f32, 3>,
    share: array<f32, 3>,
    weight: array<f32, 3>,
    lo: array<f32, 3>,
    hi: array<f32, 3>,
    inv_lo: array<f32, 3>,
    inv_hi: array<f32, 3>,
    // Bits 0–1: singularity (0 none); POSE_SWING_OK; POSE_IN_MASK.
    flags: u32,
    pad0: u32,
}

// Keep in sync with `GpuCandidate` (Rust twin of model::Design).
struct Candidate {
    k: f32,
    ls: f32,
    // Which geometry of the batch (index into `geometries`; 0 for one geometry).
    geometry: u32,
    pad0: u32,
}

// Keep in sync with `GpuReducePartial` in src/backend/gpu/layout.rs: one candidate's
// extremes and counts over a run of poses (reduce.wgsl, cable_reduce.wgsl).
struct ReducePartial {
    t_min: f32,
    t_min_at: u32,
    t_max: f32,
    t_max_at: u32,
    accel_min: f32,
    accel_min_at: u32,
    n_masked: u32,
    n_reachable: u32,
    n_feasible: u32,
    n_singular: u32,
    pad0: u32,
    pad1: u32,
}

// Keep in sync with `GpuCableInfo` in src/backend/gpu/layout.rs: the cable kernels' robot
// (cables.wgsl, cable_lines.wgsl, cable_reduce.wgsl).
struct CableInfo {
    n_cables: u32,
    leg: u32,
    pad0: u32,
    pad1: u32,
}

// The vec4s one point's lines take in cable_lines.wgsl: a header and one slot per facet (each
// pair of cables, both signs). Twin of `cable_lines_stride` (src/backend/gpu/layout.rs).
fn cable_lines_stride(n_cables: u32) -> u32 {
    return 1u + n_cables * (n_cables - 1u);
}

// A partial of no pose yet: +∞ / −∞ extremes at no index, zero counts.
fn empty_partial() -> ReducePartial {
    var acc: ReducePartial;
    acc.t_min = params.inf;
    acc.t_max = -params.inf;
    acc.accel_min = params.inf;
    acc.t_min_at = NO_INDEX;
    acc.t_max_at = NO_INDEX;
    acc.accel_min_at = NO_INDEX;
    return acc;
}

// Keep in sync with `GpuEvalOut` (Rust twin of physics::PoseEval).
struct EvalOut {
    t_lo: array<f32, 3>,
    t_hi: array<f32, 3>,
    t_min: f32,
    t_max: f32,
    t_rest_min: f32,
    accel_max: f32,
    spring_force: f32,
    // REACHABLE, STATIC_FEASIBLE, FEASIBLE, SINGULAR.
    flags: u32,
}

// One Params per geometry of a design-space batch (one element for a single robot); every
// kernel first takes its geometry's into `params` (`use_geometry`), so every function below
// reads the parameters of the pose or candidate at hand.
@group(0) @binding(0) var<storage, read> geometries: array<Params>;
var<private> params: Params;

fn use_geometry(g: u32) {
    params = geometries[g];
}

// Thread index over a 2-D dispatch (x up to 65 535 workgroups, then rows in y).
fn linear_id(wid: vec3<u32>, lid: u32, nwg: vec3<u32>) -> u32 {
    return (wid.y * nwg.x + wid.x) * WG + lid;
}

// The contiguous run of poses [start, end) that x workgroup `x` of `n` reduces (reduce.wgsl,
// k_bounds.wgsl); the host merges the runs' partials in order (`reduce_partials`).
fn pose_run(x: u32, n: u32) -> vec2<u32> {
    let per = (params.n_poses + n - 1u) / n;
    let start = x * per;
    return vec2<u32>(start, min(start + per, params.n_poses));
}

// Twin of `Grid::point` (src/workspace/grid.rs).
fn grid_point(g: u32) -> vec3<f32> {
    let nx = params.grid_dims.x;
    let ny = params.grid_dims.y;
    let i = vec3<f32>(f32(g % nx), f32((g / nx) % ny), f32(g / (nx * ny)));
    return params.grid_origin.xyz + i * params.grid_step.xyz;
}

// Twin of `Cylinder::contains` (src/workspace/grid.rs).
fn in_mask_cylinder(p: vec3<f32>) -> bool {
    let c = params.mask_cylinder;
    if c.w == 0.0 {
        return true;
    }
    let t = CYLINDER_TOL;
    return p.x * p.x + p.y * p.y <= c.x * c.x * (1.0 + t) && p.z >= c.y - t * abs(c.y) && p.z <= c.z + t * abs(c.z);
}

struct InverseRows {
    w0: vec3<f32>,
    w1: vec3<f32>,
    w2: vec3<f32>,
    det_u: f32,
}

// Twin of `inverse_rows`: w_i = ρ_i (ρ_j × ρ_k) / det[ρ_1 ρ_2 ρ_3], det U = det P / Π ρ_i.
fn inverse_rows(rho0: vec3<f32>, rho1: vec3<f32>, rho2: vec3<f32>, len: vec3<f32>) -> InverseRows {
    let c0 = cross(rho1, rho2);
    let c1 = cross(rho2, rho0);
    let c2 = cross(rho0, rho1);
    let det_p = dot(rho0, c0);
    var r: InverseRows;
    r.w0 = c0 * (len.x / det_p);
    r.w1 = c1 * (len.y / det_p);
    r.w2 = c2 * (len.z / det_p);
    r.det_u = det_p / (len.x * (len.y * len.z));
    return r;
}

// Twin of `singularity`: 0 none, SING_LEG, SING_WINCH, SING_COPLANAR (checked in that order).
fn singularity(leg: f32, len: vec3<f32>, det_u: f32) -> u32 {
    if !(leg >= LENGTH_EPS) {
        return SING_LEG;
    }
    if !(min(min(len.x, len.y), len.z) >= LENGTH_EPS) {
        return SING_WINCH;
    }
    if !(abs(det_u) >= DET_EPS) {
        return SING_COPLANAR;
    }
    return 0u;
}

// Twin of `spring_force`: F_k = k (L_s + S − |p|).
fn spring_force(k: f32, ls: f32, leg: f32) -> f32 {
    return k * (ls + params.rod_length - leg);
}

// The tension functions below work on vec3s holding the three groups' values at once; each
// component follows its Rust twin (which works on one group) operation for operation.

fn load3(a: array<f32, 3>) -> vec3<f32> {
    return vec3<f32>(a[0], a[1], a[2]);
}

fn min3(v: vec3<f32>) -> f32 {
    return min(min(v.x, v.y), v.z);
}

fn max3(v: vec3<f32>) -> f32 {
    return max(max(v.x, v.y), v.z);
}

// Twin of `reciprocal_rate`: 1 / rate, or 0 when the rate is not positive.
fn reciprocal_rate(rate: vec3<f32>) -> vec3<f32> {
    return select(vec3<f32>(0.0), 1.0 / rate, rate > vec3<f32>(0.0));
}

// Twin of `rest_tension`: T⁰_i = F_k ρ_i / (3p) − m w_i · g.
fn rest_tension(fk: f32, share: vec3<f32>, weight: vec3<f32>) -> vec3<f32> {
    return fk * share - weight;
}

// Twin of `tension_bounds`: [T⁰ + a m lo, T⁰ + a m hi].
struct Bounds {
    lo: vec3<f32>,
    hi: vec3<f32>,
}

fn tension_bounds(t0: vec3<f32>, accel: f32, m_lo: vec3<f32>, m_hi: vec3<f32>) -> Bounds {
    return Bounds(t0 + accel * m_lo, t0 + accel * m_hi);
}

// Twin of `support_term`: one generator's share max(f_min d, f_max d) of a zonotope's support,
// 0 in the plane (|d| ≤ `in_plane`, the kernel's f32 threshold), params.inf where d > 0 and
// there is no f_max (or `with_fmax` is false: tensions in [0, ∞)).
fn support_term(d: f32, in_plane: f32, fmin: f32, with_fmax: bool) -> f32 {
    if abs(d) <= in_plane {
        return 0.0;
    }
    if d > 0.0 {
        if params.has_fmax == 0u || !with_fmax {
            return params.inf;
        }
        return params.fmax * d;
    }
    return fmin * d;
}

// Twin of `capability_term`: margin / rate, or ±∞ when no direction approaches the limit.
fn capability_term(margin: vec3<f32>, inv_rate: vec3<f32>) -> vec3<f32> {
    let never = select(vec3<f32>(-params.inf), vec3<f32>(params.inf), margin >= vec3<f32>(0.0));
    return select(never, margin * inv_rate, inv_rate > vec3<f32>(0.0));
}

// Twin of `accel_capability`: min over groups of the f_min (and f_max) terms.
fn accel_capability(t0: vec3<f32>, t: PoseTerms) -> f32 {
    var a = min3(capability_term(t0 - params.fmin, load3(t.inv_lo)));
    if params.has_fmax != 0u {
        a = min(a, min3(capability_term(params.fmax - t0, load3(t.inv_hi))));
    }
    return a;
}

// Twin of `in_spring_range`: (1 − c) L_s + S ≤ |p| ≤ L_s + S, with the boundary rule of
// LIMIT_TOL (a limit passed by at most LIMIT_TOL of itself still holds).
fn in_spring_range(ls: f32, leg: f32) -> bool {
    let p_min = (1.0 - params.compression_limit) * ls + params.rod_length;
    let p_max = ls + params.rod_length;
    return leg >= p_min * (1.0 - LIMIT_TOL) && leg <= p_max * (1.0 + LIMIT_TOL);
}

// Twin of `within_swing`: z / |p| ≥ cos(limit) − LIMIT_TOL.
fn within_swing(p: vec3<f32>, leg: f32) -> bool {
    return p.z / leg >= params.swing_cos - LIMIT_TOL;
}

// Twin of `classify`: the OUT_REACHABLE, OUT_STATIC_FEASIBLE and OUT_FEASIBLE flags from the
// limit tests and a candidate's rest and extreme tensions (no f_max when params.has_fmax = 0).
fn classify(in_range: bool, swing_ok: bool, rest_min: f32, rest_max: f32, t_min: f32, t_max: f32) -> u32 {
    let reachable = in_range && swing_ok && rest_min > 0.0;
    let no_fmax = params.has_fmax == 0u;
    var flags = 0u;
    if reachable {
        flags |= OUT_REACHABLE;
        if rest_min >= params.fmin && (no_fmax || rest_max <= params.fmax) {
            flags |= OUT_STATIC_FEASIBLE;
        }
        if t_min >= params.fmin && (no_fmax || t_max <= params.fmax) {
            flags |= OUT_FEASIBLE;
        }
    }
    return flags;
}

// Twin of `evaluate_candidate`.
fn evaluate_candidate(t: PoseTerms, c: Candidate) -> EvalOut {
    var out: EvalOut;
    let fk = spring_force(c.k, c.ls, t.leg);
    out.spring_force = fk;
    if (t.flags & SING_MASK) != 0u {
        out.flags = OUT_SINGULAR;
        return out;
    }
    let t0 = rest_tension(fk, load3(t.share), load3(t.weight));
    let b = tension_bounds(t0, params.accel, load3(t.lo), load3(t.hi));
    out.t_lo = array<f32, 3>(b.lo.x, b.lo.y, b.lo.z);
    out.t_hi = array<f32, 3>(b.hi.x, b.hi.y, b.hi.z);
    out.t_min = min3(b.lo);
    out.t_max = max3(b.hi);
    let rest_min = min3(t0);
    let rest_max = max3(t0);
    out.t_rest_min = rest_min;
    out.accel_max = accel_capability(t0, t);
    out.flags = classify(in_spring_range(c.ls, t.leg), (t.flags & POSE_SWING_OK) != 0u, rest_min, rest_max, out.t_min, out.t_max);
    return out;
}
