// pose_terms.wgsl: the design-independent terms of each position, once per pose.
// Rust twin: `physics::pose_terms` / `terms_from_geometry` (src/physics/statics.rs), with
// `exact_support`, `sampled_support` and `reciprocal_rate`.
//
// Positions come from `points` (xyz, w = mask) or, when params.grid_dims.w != 0, from the
// grid description in params (no position buffer needed; `points` is then a dummy).

@group(0) @binding(1) var<storage, read> points: array<vec4<f32>>;
@group(0) @binding(2) var<storage, read> dirs: array<vec4<f32>>;
@group(0) @binding(3) var<storage, read_write> terms: array<PoseTerms>;

// Twin of `spring_shares`: −w_i · p̂ = (ρ_i − w_i · Σc_j) / (3p); Σc_j = 0 at the winch points.
fn spring_shares(len: vec3<f32>, w: array<vec3<f32>, 3>, leg: f32) -> vec3<f32> {
    let s = params.anchor_sum.xyz;
    return (len - vec3<f32>(dot(w[0], s), dot(w[1], s), dot(w[2], s))) / (3.0 * leg);
}

@compute @workgroup_size(WG)
fn main(@builtin(workgroup_id) wid: vec3<u32>, @builtin(local_invocation_index) lid: u32,
        @builtin(num_workgroups) nwg: vec3<u32>) {
    // Pose j of the batch: pose j % n_poses of geometry j / n_poses (terms geometry-major).
    use_geometry(0u);
    let id = linear_id(wid, lid, nwg);
    let n = params.n_poses;
    if id >= n * max(params.n_geometries, 1u) {
        return;
    }
    use_geometry(id / n);
    let j = id % n;
    var p: vec3<f32>;
    var mask: bool;
    if params.grid_dims.w != 0u {
        p = grid_point(params.pose_offset + j);
        mask = in_mask_cylinder(p);
    } else {
        let q = points[j];
        p = q.xyz;
        mask = q.w != 0.0;
    }
    let rho0 = params.winch0.xyz - p;
    let rho1 = params.winch1.xyz - p;
    let rho2 = params.winch2.xyz - p;
    let len = vec3<f32>(length(rho0), length(rho1), length(rho2));
    let leg = length(p);
    let inv = inverse_rows(rho0, rho1, rho2, len);
    var t: PoseTerms;
    t.leg = leg;
    t.len[0] = len.x;
    t.len[1] = len.y;
    t.len[2] = len.z;
    var flags = singularity(leg, len, inv.det_u);
    if within_swing(p, leg) {
        flags |= POSE_SWING_OK;
    }
    if mask {
        flags |= POSE_IN_MASK;
    }
    t.flags = flags;
    if (flags & SING_MASK) != 0u {
        terms[id] = t;
        return;
    }
    let w = array<vec3<f32>, 3>(inv.w0, inv.w1, inv.w2);
    let g = vec3<f32>(0.0, 0.0, params.gravity);
    let m = params.mass;
    var lo: vec3<f32>;
    var hi: vec3<f32>;
    if params.exact_dirs != 0u {
        // Twin of `exact_support`: [−|w_i|, |w_i|].
        hi = vec3<f32>(length(w[0]), length(w[1]), length(w[2]));
        lo = -hi;
    } else {
        // Twin of `sampled_support`: [min_j w_i · e_j, max_j w_i · e_j].
        lo = vec3<f32>(params.inf);
        hi = vec3<f32>(-params.inf);
        for (var d = 0u; d < params.n_dirs; d++) {
            let e = dirs[d].xyz;
            let s = vec3<f32>(dot(w[0], e), dot(w[1], e), dot(w[2], e));
            lo = min(lo, s);
            hi = max(hi, s);
        }
    }
    let share = spring_shares(len, w, leg);
    let weight = m * vec3<f32>(dot(w[0], g), dot(w[1], g), dot(w[2], g));
    let m_lo = m * lo;
    let m_hi = m * hi;
    let inv_lo = reciprocal_rate(-m_lo);
    let inv_hi = reciprocal_rate(m_hi);
    t.share = array<f32, 3>(share.x, share.y, share.z);
    t.weight = array<f32, 3>(weight.x, weight.y, weight.z);
    t.lo = array<f32, 3>(m_lo.x, m_lo.y, m_lo.z);
    t.hi = array<f32, 3>(m_hi.x, m_hi.y, m_hi.z);
    t.inv_lo = array<f32, 3>(inv_lo.x, inv_lo.y, inv_lo.z);
    t.inv_hi = array<f32, 3>(inv_hi.x, inv_hi.y, inv_hi.z);
    terms[id] = t;
}
