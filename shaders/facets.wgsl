// facets.wgsl: the facets of a translating platform's tension zonotope, shared by
// cables.wgsl (the exact test at one candidate) and cable_lines.wgsl (every candidate's
// lines in k). Each kernel declares its `info` and `anchors` bindings and fills `units` first
// (`fill_units`).
// Rust twins: `facet_normals` and `facet_support` (src/physics/cables.rs).

// The cables' unit vectors from the point at hand towards their anchors.
var<private> units: array<vec3<f32>, MAX_CABLES>;

// Twin of `cable_units`: the unit vectors from `p` towards the anchors into `units`; false
// (singular) when `p` is on an anchor. Each kernel binds its `anchors`.
fn fill_units(p: vec3<f32>) -> bool {
    for (var k = 0u; k < info.n_cables; k++) {
        let d = anchors[k].xyz - p;
        let l = length(d);
        if l <= LENGTH_EPS {
            return false;
        }
        units[k] = d / l;
    }
    return true;
}

// Twin of `facet_support`: Σ over the other cables of max(f_min ν·u_k, f_max ν·u_k); +∞
// (returned as params.inf) when some ν·u_k > 0 and there is no f_max (or `with_fmax` is false:
// the reachability test, tensions in [0, ∞)).
fn facet_support(nu: vec3<f32>, i: u32, j: u32, fmin: f32, with_fmax: bool) -> f32 {
    var h = 0.0;
    for (var k = 0u; k < info.n_cables; k++) {
        if k == i || k == j {
            continue;
        }
        let s = support_term(dot(nu, units[k]), CABLE_IN_PLANE_EPS, fmin, with_fmax);
        if s == params.inf {
            return params.inf;
        }
        h += s;
    }
    return h;
}

// A facet of the zonotope: ±(u_i × u_j)/|u_i × u_j| (`sign` 1: minus), a facet where the
// pair is not parallel and some cable leaves its plane (twin of `facet_normals`).
struct FacetNormal {
    nu: vec3<f32>,
    ok: bool,
}

fn facet_normal(i: u32, j: u32, sign: u32) -> FacetNormal {
    var f: FacetNormal;
    f.ok = false;
    let x = cross(units[i], units[j]);
    let len = length(x);
    if len < CABLE_PARALLEL_EPS {
        return f;
    }
    f.nu = x / len;
    if sign == 1u {
        f.nu = -f.nu;
    }
    for (var k = 0u; k < info.n_cables; k++) {
        if abs(dot(f.nu, units[k])) >= CABLE_PARALLEL_EPS {
            f.ok = true;
        }
    }
    return f;
}
