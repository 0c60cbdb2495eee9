// spatial.wgsl: a cable robot with a rigid platform (docs/MODEL.md §11) at every point, one
// thread each: hyperplane shifting in the 6-D wrench space (normals orthogonal to 5-subsets
// of the cables' unit wrenches), the exact capability with the required angular
// acceleration, the rest capability in [0, ∞) (reachable's condition) and the flags.
// Rust twins: `evaluate_spatial`, `unit_wrenches`, `facet_normal`, `facet_support` and
// `facet_accel` (src/physics/spatial.rs). Thresholds are f32's: SPATIAL_RANK_EPS,
// SPATIAL_IN_PLANE_EPS, SPATIAL_FORCE_EPS (src/backend/gpu/layout.rs).

// Keep in sync with `GpuSpatialInfo` in src/backend/gpu/layout.rs (a uniform buffer).
struct SpatialInfo {
    n_cables: u32,
    // 1: one rotation per point (rotations[id]); 0: rotations[0] for every point.
    per_point: u32,
    pad0: u32,
    pad1: u32,
    // The centre of mass, platform frame (xyz), and the moment scale L (w).
    com: vec4<f32>,
    // The inertia about the centre of mass, platform frame, by rows.
    inertia0: vec4<f32>,
    inertia1: vec4<f32>,
    inertia2: vec4<f32>,
    // x: the required angular acceleration A, rad/s².
    angular: vec4<f32>,
}

// Keep in sync with `GpuRotation`: R by rows.
struct Rotation {
    r0: vec4<f32>,
    r1: vec4<f32>,
    r2: vec4<f32>,
}

// Keep in sync with `GpuCableOut` (shared with cables.wgsl).
struct SpatialOut {
    accel_max: f32,
    // The limiting facet's five cables, 5 bits each (s0 | s1 << 5 | …), NO_INDEX when none.
    facet: u32,
    flags: u32,
    rest_accel: f32,
}

struct Normal {
    v: array<f32, 6>,
    ok: bool,
}

// The base-frame quantities of the pose's need (twin of `Need`).
struct Need {
    com: vec3<f32>,
    rest_f: vec3<f32>,
    rest_m: vec3<f32>,
}

@group(0) @binding(1) var<storage, read> anchors: array<vec4<f32>>;
@group(0) @binding(2) var<storage, read> attach: array<vec4<f32>>;
@group(0) @binding(3) var<storage, read> points: array<vec4<f32>>;
@group(0) @binding(4) var<uniform> info: SpatialInfo;
@group(0) @binding(5) var<storage, read> rotations: array<Rotation>;
@group(0) @binding(6) var<storage, read_write> out: array<SpatialOut>;

var<private> w: array<array<f32, 6>, MAX_SPATIAL_CABLES>;
var<private> rot: mat3x3<f32>;

fn dot6(a: array<f32, 6>, b: array<f32, 6>) -> f32 {
    var s = 0.0;
    for (var i = 0u; i < 6u; i++) {
        s += a[i] * b[i];
    }
    return s;
}

// Twin of `facet_normal`: elimination with full pivoting of the five wrenches s, then the
// null vector by back substitution, normalised; ok = false below SPATIAL_RANK_EPS.
fn facet_normal(s: array<u32, 5>) -> Normal {
    var r: Normal;
    r.ok = false;
    var a: array<array<f32, 6>, 5>;
    for (var i = 0u; i < 5u; i++) {
        a[i] = w[s[i]];
    }
    var col: array<u32, 5>;
    var used: array<bool, 6>;
    for (var k = 0u; k < 5u; k++) {
        var bi = k;
        var bj = 0u;
        var best = -1.0;
        for (var i = k; i < 5u; i++) {
            for (var j = 0u; j < 6u; j++) {
                if !used[j] && abs(a[i][j]) > best {
                    bi = i;
                    bj = j;
                    best = abs(a[i][j]);
                }
            }
        }
        if best < SPATIAL_RANK_EPS {
            return r;
        }
        let t = a[k];
        a[k] = a[bi];
        a[bi] = t;
        used[bj] = true;
        col[k] = bj;
        for (var i = k + 1u; i < 5u; i++) {
            let f = a[i][bj] / a[k][bj];
            for (var j = 0u; j < 6u; j++) {
                a[i][j] -= f * a[k][j];
            }
        }
    }
    var free = 0u;
    for (var j = 0u; j < 6u; j++) {
        if !used[j] {
            free = j;
        }
    }
    var x: array<f32, 6>;
    x[free] = 1.0;
    for (var kk = 0u; kk < 5u; kk++) {
        let k = 4u - kk;
        var rest = 0.0;
        for (var j = 0u; j < 6u; j++) {
            if j != col[k] {
                rest += a[k][j] * x[j];
            }
        }
        x[col[k]] = -rest / a[k][col[k]];
    }
    let n = sqrt(dot6(x, x));
    for (var j = 0u; j < 6u; j++) {
        r.v[j] = x[j] / n;
    }
    r.ok = true;
    return r;
}

fn in_subset(k: u32, s: array<u32, 5>) -> bool {
    for (var i = 0u; i < 5u; i++) {
        if s[i] == k {
            return true;
        }
    }
    return false;
}

// Twin of `facet_support` along sign·ν (d[k] = ν·w_k): params.inf when unbounded.
fn facet_support(d: array<f32, MAX_SPATIAL_CABLES>, sign: f32, s: array<u32, 5>, fmin: f32,
                 with_fmax: bool) -> f32 {
    var h = 0.0;
    for (var k = 0u; k < info.n_cables; k++) {
        if in_subset(k, s) {
            continue;
        }
        let s = support_term(sign * d[k], SPATIAL_IN_PLANE_EPS, fmin, with_fmax);
        if s == params.inf {
            return params.inf;
        }
        h += s;
    }
    return h;
}

// Twin of `facet_accel`; `bounds` false when the facet bounds no acceleration.
struct FacetAccel {
    a: f32,
    bounds: bool,
}

fn facet_accel(nu: array<f32, 6>, sign: f32, h: f32, need: Need, angular: f32) -> FacetAccel {
    var r: FacetAccel;
    r.bounds = true;
    let nf = sign * vec3<f32>(nu[0], nu[1], nu[2]);
    let nm = sign * vec3<f32>(nu[3], nu[4], nu[5]) / info.com.w;
    let nc = dot(nf, need.rest_f) + dot(nm, need.rest_m);
    // I_w ν_m = R I Rᵀ ν_m.
    let b = transpose(rot) * nm;
    let ib = vec3<f32>(dot(info.inertia0.xyz, b), dot(info.inertia1.xyz, b),
                       dot(info.inertia2.xyz, b));
    let ang = angular * length(rot * ib);
    let margin = h - nc - ang;
    let lin = length(nf + cross(nm, need.com));
    if lin > SPATIAL_FORCE_EPS {
        r.a = margin / (params.mass * lin);
        return r;
    }
    let tol = 1e-4 * (abs(h) + abs(nc) + ang + params.mass);
    if margin > tol {
        r.bounds = false;
    } else if margin < -tol {
        r.a = -params.inf;
    } else {
        r.a = 0.0;
    }
    return r;
}

struct Shift {
    accel: f32,
    rest: f32,
    facet: u32,
    singular: bool,
}

// Twin of `spatial_shifting`, both tests in one pass over the facets: the capability with the
// tension box and the angular acceleration, and the rest capability in [0, ∞).
fn spatial_shifting(need: Need) -> Shift {
    var r: Shift;
    r.accel = params.inf;
    r.rest = params.inf;
    r.facet = NO_INDEX;
    r.singular = true;
    let n = info.n_cables;
    if n < 5u {
        return r;
    }
    var s = array<u32, 5>(0u, 1u, 2u, 3u, 4u);
    loop {
        let nu = facet_normal(s);
        if nu.ok {
            var d: array<f32, MAX_SPATIAL_CABLES>;
            var off = false;
            for (var k = 0u; k < n; k++) {
                d[k] = dot6(nu.v, w[k]);
                if abs(d[k]) >= SPATIAL_RANK_EPS {
                    off = true;
                }
            }
            if off {
                r.singular = false;
                for (var side = 0u; side < 2u; side++) {
                    let sign = select(1.0, -1.0, side == 1u);
                    let h = facet_support(d, sign, s, params.fmin, true);
                    if h < params.inf {
                        let f = facet_accel(nu.v, sign, h, need, info.angular.x);
                        if f.bounds && f.a < r.accel {
                            r.accel = f.a;
                            r.facet = s[0] | (s[1] << 5u) | (s[2] << 10u) | (s[3] << 15u)
                                | (s[4] << 20u);
                        }
                    }
                    let h0 = facet_support(d, sign, s, 0.0, false);
                    if h0 < params.inf {
                        let f = facet_accel(nu.v, sign, h0, need, 0.0);
                        if f.bounds && f.a < r.rest {
                            r.rest = f.a;
                        }
                    }
                }
            }
        }
        // The next 5-subset in lexicographic order.
        var i = 5u;
        for (var kk = 0u; kk < 5u; kk++) {
            let k = 4u - kk;
            if s[k] < n - 5u + k {
                i = k;
                break;
            }
        }
        if i == 5u {
            break;
        }
        s[i] += 1u;
        for (var j = i + 1u; j < 5u; j++) {
            s[j] = s[j - 1u] + 1u;
        }
    }
    return r;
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
    let ri = select(0u, id, info.per_point != 0u);
    let q = rotations[ri];
    rot = transpose(mat3x3<f32>(q.r0.xyz, q.r1.xyz, q.r2.xyz));
    var o: SpatialOut;
    o.facet = NO_INDEX;
    o.flags = CABLE_SINGULAR;
    o.accel_max = 0.0;
    o.rest_accel = 0.0;
    // Twin of `unit_wrenches`: [u; (R b × u)/L].
    for (var k = 0u; k < info.n_cables; k++) {
        let rb = rot * attach[k].xyz;
        let dv = anchors[k].xyz - p - rb;
        let l = length(dv);
        if l <= LENGTH_EPS {
            out[id] = o;
            return;
        }
        let u = dv / l;
        let m = cross(rb, u) / info.com.w;
        w[k] = array<f32, 6>(u.x, u.y, u.z, m.x, m.y, m.z);
    }
    // Twin of `Need::at`: gravity at the centre of mass r = R com.
    var need: Need;
    need.com = rot * info.com.xyz;
    need.rest_f = vec3<f32>(0.0, 0.0, -params.mass * params.gravity);
    need.rest_m = cross(need.com, need.rest_f);
    let e = spatial_shifting(need);
    if e.singular {
        out[id] = o;
        return;
    }
    var flags = 0u;
    if e.rest > 0.0 {
        flags |= CABLE_REACHABLE;
        if e.accel >= params.accel {
            flags |= CABLE_FEASIBLE;
        }
    }
    o.accel_max = e.accel;
    o.rest_accel = e.rest;
    o.facet = e.facet;
    o.flags = flags;
    out[id] = o;
}
