// cable_lines.wgsl: a general translational cable robot with the leg (docs/MODEL.md §10.5) at
// every point, one thread each: the point's facets as lines in the leg's force F, for
// cable_reduce.wgsl to judge every candidate (k, L_s) from, so the facets are found once per
// point and not once per candidate. At p the rest wrench is c = −F p̂ − m g e_z, so facet ν's
// capability (h(ν) − ν·c)/m is (A + F B)/m with A = h(ν) + m g ν_z and B = ν·p̂.
// Per point `1 + n (n − 1)` vec4s: the header (|p|, within the swing limit, singular, 0), then
// one slot per facet (i < j, both signs) (A with [f_min, f_max], A with [0, ∞) — the
// reachability test —, B, 0), A = +∞ where that support is unbounded or the facet is none.
// Rust twin: `PoseLines::at` (src/physics/lines.rs).

@group(0) @binding(1) var<storage, read> anchors: array<vec4<f32>>;
@group(0) @binding(2) var<storage, read> points: array<vec4<f32>>;
@group(0) @binding(3) var<uniform> info: CableInfo;
@group(0) @binding(4) var<storage, read_write> lines: array<vec4<f32>>;

@compute @workgroup_size(WG)
fn main(@builtin(workgroup_id) wid: vec3<u32>, @builtin(local_invocation_index) lid: u32,
        @builtin(num_workgroups) nwg: vec3<u32>) {
    use_geometry(0u);
    let id = linear_id(wid, lid, nwg);
    if id >= params.n_poses {
        return;
    }
    let base = id * cable_lines_stride(info.n_cables);
    let p = points[id].xyz;
    let len = length(p);
    let swing = select(0.0, 1.0, within_swing(p, len));
    // Singular (as `PoseLines::at`): at the base centre, on an anchor, or no facet at all.
    if len <= LENGTH_EPS {
        lines[base] = vec4<f32>(len, swing, 1.0, 0.0);
        return;
    }
    if !fill_units(p) {
        lines[base] = vec4<f32>(len, swing, 1.0, 0.0);
        return;
    }
    let p_hat = p / len;
    let mg = params.mass * params.gravity;
    var any = false;
    var slot = base + 1u;
    let n = info.n_cables;
    for (var i = 0u; i < n; i++) {
        for (var j = i + 1u; j < n; j++) {
            for (var sign = 0u; sign < 2u; sign++) {
                var line = vec4<f32>(params.inf, params.inf, 0.0, 0.0);
                let f = facet_normal(i, j, sign);
                if f.ok {
                    any = true;
                    let h = facet_support(f.nu, i, j, params.fmin, true);
                    if h < params.inf {
                        line.x = h + mg * f.nu.z;
                    }
                    let h_rest = facet_support(f.nu, i, j, 0.0, false);
                    if h_rest < params.inf {
                        line.y = h_rest + mg * f.nu.z;
                    }
                    line.z = dot(f.nu, p_hat);
                }
                lines[slot] = line;
                slot += 1u;
            }
        }
    }
    lines[base] = vec4<f32>(len, swing, select(1.0, 0.0, any), 0.0);
}
