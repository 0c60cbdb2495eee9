// reduce.wgsl: per candidate, the extremes over the masked poses of a chunk, without writing
// candidates × poses values: least t_min, largest t_max, least accel_max (each with the pose
// index where it occurs, least index on ties) and counts of masked / reachable / feasible /
// singular poses. Lanes are candidates, so every lane of a workgroup reads the same pose
// terms at once; each x workgroup covers a contiguous run of poses and writes one partial per
// candidate, which the host merges (`CandidateReduction::merge`, ties to the lower index).
// Rust twin: `CandidateReduction::fold` (src/backend/reduce.rs).

@group(0) @binding(1) var<storage, read> terms: array<PoseTerms>;
@group(0) @binding(2) var<storage, read> candidates: array<Candidate>;
@group(0) @binding(3) var<storage, read_write> partials: array<ReducePartial>;

// Lane = candidate (RWG candidates per workgroup row y); the x workgroups split the poses into
// contiguous runs. All lanes read the same pose at the same time (a broadcast, no gather),
// and each lane walks its run in increasing order, so a strictly better value is the only
// one that moves an extreme (ties keep the lower index, as on the CPU).
@compute @workgroup_size(RWG)
fn main(@builtin(workgroup_id) wid: vec3<u32>, @builtin(local_invocation_index) lid: u32,
        @builtin(num_workgroups) nwg: vec3<u32>) {
    use_geometry(0u);
    let c = wid.y * RWG + lid;
    if c >= params.n_candidates {
        return;
    }
    let cand = candidates[c];
    // The candidate's geometry: its parameters, and its run of the batch's pose terms.
    use_geometry(cand.geometry);
    let base = cand.geometry * params.n_poses;
    var acc = empty_partial();
    let run = pose_run(wid.x, nwg.x);
    for (var j = run.x; j < run.y; j++) {
        let t = terms[base + j];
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
    partials[c * nwg.x + wid.x] = acc;
}
