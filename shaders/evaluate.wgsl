// evaluate.wgsl: every (pose, candidate) pair of a chunk, one thread each.
// Rust twin: `physics::evaluate_candidate` (src/physics/statics.rs), run by
// `backend::cpu::CpuBackend::evaluate`.
// Output index: candidate-major, c * n_poses + j.

@group(0) @binding(1) var<storage, read> terms: array<PoseTerms>;
@group(0) @binding(2) var<storage, read> candidates: array<Candidate>;
@group(0) @binding(3) var<storage, read_write> out: array<EvalOut>;

@compute @workgroup_size(WG)
fn main(@builtin(workgroup_id) wid: vec3<u32>, @builtin(local_invocation_index) lid: u32,
        @builtin(num_workgroups) nwg: vec3<u32>) {
    use_geometry(0u);
    let id = linear_id(wid, lid, nwg);
    if id >= params.n_poses * params.n_candidates {
        return;
    }
    let c = id / params.n_poses;
    let j = id % params.n_poses;
    out[id] = evaluate_candidate(terms[j], candidates[c]);
}
