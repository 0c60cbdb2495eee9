// cables.wgsl: a general translational cable robot (docs/MODEL.md §10) at every point, one
// thread each: the exact acceleration capability by hyperplane shifting, and the flags.
// Rust twins: `evaluate_general` and `hyperplane_shifting` (src/physics/cables.rs); the
// facets come from facets.wgsl.

// Keep in sync with `GpuCableOut` (twin of physics::cables::GeneralEval).
struct CableOut {
    accel_max: f32,
    // (i << 16) | j of the limiting facet's cables, NO_INDEX when none.
    facet: u32,
    // CABLE_REACHABLE, CABLE_FEASIBLE, CABLE_SINGULAR.
    flags: u32,
    // The capability with tensions in [0, ∞): positive where every cable can be taut at rest.
    rest_accel: f32,
}

struct Shift {
    accel_max: f32,
    facet: u32,
    singular: bool,
}

@group(0) @binding(1) var<storage, read> anchors: array<vec4<f32>>;
@group(0) @binding(2) var<storage, read> points: array<vec4<f32>>;
@group(0) @binding(3) var<storage, read> candidates: array<Candidate>;
@group(0) @binding(4) var<uniform> info: CableInfo;
@group(0) @binding(5) var<storage, read_write> out: array<CableOut>;

// Twin of `hyperplane_shifting`.
fn hyperplane_shifting(c: vec3<f32>, fmin: f32, with_fmax: bool) -> Shift {
    var s: Shift;
    s.accel_max = params.inf;
    s.facet = NO_INDEX;
    s.singular = true;
    let n = info.n_cables;
    for (var i = 0u; i < n; i++) {
        for (var j = i + 1u; j < n; j++) {
            for (var sign = 0u; sign < 2u; sign++) {
                let f = facet_normal(i, j, sign);
                if !f.ok {
                    continue;
                }
                let nu = f.nu;
                s.singular = false;
                let h = facet_support(nu, i, j, fmin, with_fmax);
                if h >= params.inf {
                    continue;
                }
                let a = (h - dot(nu, c)) / params.mass;
                if a < s.accel_max {
                    s.accel_max = a;
                    s.facet = (i << 16u) | j;
                }
            }
        }
    }
    return s;
}

// Twin of `rest_wrench`: c = −F_k p̂ − m g (the leg's push along p̂, gravity along +z).
fn rest_wrench(p: vec3<f32>, leg_force: f32) -> vec3<f32> {
    let len = length(p);
    var push = vec3<f32>(0.0);
    if len > LENGTH_EPS {
        push = p * (leg_force / len);
    }
    return -push - vec3<f32>(0.0, 0.0, params.mass * params.gravity);
}

@compute @workgroup_size(WG)
fn main(@builtin(workgroup_id) wid: vec3<u32>, @builtin(local_invocation_index) lid: u32,
        @builtin(num_workgroups) nwg: vec3<u32>) {
    use_geometry(0u);
    let id = linear_id(wid, lid, nwg);
    if id >= params.n_poses {
        return;
    }
    let p = points[id].xyz;
    var o: CableOut;
    o.facet = NO_INDEX;
    o.flags = CABLE_SINGULAR;
    o.accel_max = 0.0;
    o.rest_accel = 0.0;
    if !fill_units(p) {
        out[id] = o;
        return;
    }
    let len = length(p);
    var force = 0.0;
    var leg_ok = true;
    if info.leg != 0u {
        // |p| = 0 is singular with the leg: it has no direction (twin of the f64 test).
        if len <= LENGTH_EPS {
            out[id] = o;
            return;
        }
        let cand = candidates[0];
        leg_ok = in_spring_range(cand.ls, len) && within_swing(p, len);
        force = spring_force(cand.k, cand.ls, len);
    }
    let c = rest_wrench(p, force);
    let e = hyperplane_shifting(c, params.fmin, true);
    if e.singular {
        out[id] = o;
        return;
    }
    // Reachable: the rest wrench strictly inside the cone of [0, ∞) (docs/MODEL.md §3).
    let rest = hyperplane_shifting(c, 0.0, false);
    var flags = 0u;
    if leg_ok && rest.accel_max > 0.0 {
        flags |= CABLE_REACHABLE;
        if e.accel_max >= params.accel {
            flags |= CABLE_FEASIBLE;
        }
    }
    o.accel_max = e.accel_max;
    o.rest_accel = rest.accel_max;
    o.facet = e.facet;
    o.flags = flags;
    out[id] = o;
}
