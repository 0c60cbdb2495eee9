// reduce.wgsl: per candidate, the extremes over the masked poses of a chunk, without writing
// candidates × poses values: least t_min, largest t_max, least accel_max (each with the pose
// index where it occurs, least index on ties) and counts of masked / reachable / feasible /
// singular poses. One workgroup row (y) per candidate; the x workgroups stride over the poses
// and each writes one partial, which the host merges.
// Rust twin: `CandidateReduction::fold` / `merge` (src/backend/reduce.rs).

// Keep in sync with `GpuReducePartial` in src/backend/gpu/layout.rs.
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

@group(0) @binding(1) var<storage, read> terms: array<PoseTerms>;
@group(0) @binding(2) var<storage, read> candidates: array<Candidate>;
@group(0) @binding(3) var<storage, read_write> partials: array<ReducePartial>;

var<workgroup> s: array<ReducePartial, WG>;

// The better of two partials for each extreme (ties: the lower pose index), counts summed.
fn combine(a: ReducePartial, b: ReducePartial) -> ReducePartial {
    var r = a;
    if b.t_min < a.t_min || (b.t_min == a.t_min && b.t_min_at < a.t_min_at) {
        r.t_min = b.t_min;
        r.t_min_at = b.t_min_at;
    }
    if b.t_max > a.t_max || (b.t_max == a.t_max && b.t_max_at < a.t_max_at) {
        r.t_max = b.t_max;
        r.t_max_at = b.t_max_at;
    }
    if b.accel_min < a.accel_min || (b.accel_min == a.accel_min && b.accel_min_at < a.accel_min_at) {
        r.accel_min = b.accel_min;
        r.accel_min_at = b.accel_min_at;
    }
    r.n_masked = a.n_masked + b.n_masked;
    r.n_reachable = a.n_reachable + b.n_reachable;
    r.n_feasible = a.n_feasible + b.n_feasible;
    r.n_singular = a.n_singular + b.n_singular;
    return r;
}

@compute @workgroup_size(WG)
fn main(@builtin(workgroup_id) wid: vec3<u32>, @builtin(local_invocation_index) lid: u32,
        @builtin(num_workgroups) nwg: vec3<u32>) {
    let c = wid.y;
    var acc: ReducePartial;
    acc.t_min = params.inf;
    acc.t_max = -params.inf;
    acc.accel_min = params.inf;
    acc.t_min_at = NO_INDEX;
    acc.t_max_at = NO_INDEX;
    acc.accel_min_at = NO_INDEX;
    if c < params.n_candidates {
        let cand = candidates[c];
        for (var j = wid.x * WG + lid; j < params.n_poses; j += nwg.x * WG) {
            let t = terms[j];
            if (t.flags & POSE_IN_MASK) == 0u {
                continue;
            }
            acc.n_masked += 1u;
            if (t.flags & SING_MASK) != 0u {
                acc.n_singular += 1u;
                continue;
            }
            let e = evaluate_candidate(t, cand);
            let at = params.pose_offset + j;
            if e.t_min < acc.t_min {
                acc.t_min = e.t_min;
                acc.t_min_at = at;
            }
            if e.t_max > acc.t_max {
                acc.t_max = e.t_max;
                acc.t_max_at = at;
            }
            if e.accel_max < acc.accel_min {
                acc.accel_min = e.accel_max;
                acc.accel_min_at = at;
            }
            if (e.flags & OUT_REACHABLE) != 0u {
                acc.n_reachable += 1u;
            }
            if (e.flags & OUT_FEASIBLE) != 0u {
                acc.n_feasible += 1u;
            }
        }
    }
    s[lid] = acc;
    workgroupBarrier();
    for (var stride = WG / 2u; stride > 0u; stride /= 2u) {
        if lid < stride {
            s[lid] = combine(s[lid], s[lid + stride]);
        }
        workgroupBarrier();
    }
    if lid == 0u && c < params.n_candidates {
        partials[c * nwg.x + wid.x] = s[0];
    }
}
