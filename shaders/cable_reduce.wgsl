// cable_reduce.wgsl: per candidate (k, L_s), over a run of cable_lines.wgsl's points: the
// least capability (and where, the least index on ties) and the counts of points, reachable,
// feasible and singular ones (t_min, t_max unused: a redundant robot's tensions are not
// unique). Lanes are candidates, so every lane of a workgroup reads the same point's lines
// at once; each x workgroup covers a contiguous run of points and writes one partial per
// candidate, merged on the host (`CandidateReduction::merge`).
// Rust twin: `CandidateReduction::fold_point` over `PoseLines::at_k` (src/backend/reduce.rs,
// src/physics/lines.rs).

@group(0) @binding(1) var<storage, read> lines: array<vec4<f32>>;
@group(0) @binding(2) var<storage, read> candidates: array<Candidate>;
@group(0) @binding(3) var<storage, read_write> partials: array<ReducePartial>;
@group(0) @binding(4) var<uniform> info: CableInfo;

@compute @workgroup_size(RWG)
fn main(@builtin(workgroup_id) wid: vec3<u32>, @builtin(local_invocation_index) lid: u32,
        @builtin(num_workgroups) nwg: vec3<u32>) {
    use_geometry(0u);
    let c = wid.y * RWG + lid;
    if c >= params.n_candidates {
        return;
    }
    let cand = candidates[c];
    let stride = cable_lines_stride(info.n_cables);
    let n_facets = stride - 1u;
    var acc = empty_partial();
    let run = pose_run(wid.x, nwg.x);
    for (var j = run.x; j < run.y; j++) {
        let head = lines[j * stride];
        acc.n_masked += 1u;
        if head.z != 0.0 {
            acc.n_singular += 1u;
            continue;
        }
        var force = 0.0;
        var leg_ok = true;
        if info.leg != 0u {
            leg_ok = in_spring_range(cand.ls, head.x) && head.y != 0.0;
            force = spring_force(cand.k, cand.ls, head.x);
        }
        var accel = params.inf;
        var rest = params.inf;
        for (var f = 1u; f <= n_facets; f++) {
            let l = lines[j * stride + f];
            let slope = force * l.z;
            accel = min(accel, (l.x + slope) / params.mass);
            rest = min(rest, (l.y + slope) / params.mass);
        }
        let at = params.pose_offset + j;
        if acc.accel_min_at == NO_INDEX || accel < acc.accel_min {
            acc.accel_min = accel;
            acc.accel_min_at = at;
        }
        // Reachable: the rest wrench strictly inside the cone of [0, ∞) (docs/MODEL.md §3).
        if leg_ok && rest > 0.0 {
            acc.n_reachable += 1u;
            if accel >= params.accel {
                acc.n_feasible += 1u;
            }
        }
    }
    partials[c * nwg.x + wid.x] = acc;
}
