// k_bounds.wgsl: per candidate (its free length; its k is not used), the feasible k of the
// masked poses of a chunk (docs/MODEL.md §7): the largest lower end and the least upper end
// of the per-pose intervals, each with the pose where it occurs, and the first pose where no
// k works. Lanes are candidates and the x workgroups split the poses into contiguous runs,
// as in reduce.wgsl; the host merges the partials (`KBounds::merge`).
// Rust twins: `pose_k` (src/physics/statics.rs) and `KBounds::fold` (src/backend/reduce.rs).

// Keep in sync with `GpuKPartial` in src/backend/gpu/layout.rs.
struct KPartial {
    lo: f32,
    lo_at: u32,
    hi: f32,
    hi_at: u32,
    never_at: u32,
    n_masked: u32,
    // Bit 0: the lower end is strict (k > lo); bit 1: the upper end is strict.
    strict: u32,
    pad0: u32,
}

struct PoseK {
    lo: f32,
    lo_strict: bool,
    hi: f32,
    hi_strict: bool,
    never: bool,
}

@group(0) @binding(1) var<storage, read> terms: array<PoseTerms>;
@group(0) @binding(2) var<storage, read> candidates: array<Candidate>;
@group(0) @binding(3) var<storage, read_write> partials: array<KPartial>;

// Twin of `spring_extension`: L_s + S − |p|, zero where |p| ≥ p_max (1 − FREE_TOL) (in f32 the
// band is below one ulp: zero from p_max on).
fn spring_extension(ls: f32, leg: f32) -> f32 {
    let free = ls + params.rod_length;
    if leg >= free * (1.0 - FREE_TOL) {
        return 0.0;
    }
    return free - leg;
}

// Twin of `pose_k`: per group the half-lines T⁰ > 0, T^lo ≥ f_min and (with f_max)
// T^hi ≤ f_max in k, in that order.
fn pose_k(t: PoseTerms, ls: f32) -> PoseK {
    var out: PoseK;
    out.lo = 0.0;
    out.lo_strict = true;
    out.hi = params.inf;
    out.hi_strict = false;
    out.never = false;
    if (t.flags & SING_MASK) != 0u || !in_spring_range(ls, t.leg) || (t.flags & POSE_SWING_OK) == 0u {
        out.never = true;
        return out;
    }
    let ext = spring_extension(ls, t.leg);
    let a = params.accel;
    var share = t.share;
    var weight = t.weight;
    var lo = t.lo;
    var hi = t.hi;
    var n = 2u;
    if params.has_fmax != 0u {
        n = 3u;
    }
    for (var i = 0u; i < 3u; i++) {
        let alpha = ext * share[i];
        let rest = -weight[i];
        for (var r = 0u; r < n; r++) {
            var slope = alpha;
            var icpt = rest;
            var f = 0.0;
            var strict = true;
            if r == 1u {
                icpt = rest + a * lo[i];
                f = params.fmin;
                strict = false;
            } else if r == 2u {
                slope = -alpha;
                icpt = -(rest + a * hi[i]);
                f = -params.fmax;
                strict = false;
            }
            if slope > 0.0 {
                let k = (f - icpt) / slope;
                if k > out.lo || (k == out.lo && strict && !out.lo_strict) {
                    out.lo = k;
                    out.lo_strict = strict;
                }
            } else if slope < 0.0 {
                let k = (f - icpt) / slope;
                if k < out.hi || (k == out.hi && strict && !out.hi_strict) {
                    out.hi = k;
                    out.hi_strict = strict;
                }
            } else if !(icpt > f || (!strict && icpt == f)) {
                out.never = true;
            }
        }
    }
    return out;
}

// Twin of `tighter` in src/backend/reduce.rs: whether bound b replaces bound a.
fn take_tighter(a: f32, a_strict: bool, a_at: u32, b: f32, b_strict: bool, b_at: u32, lower: bool) -> bool {
    var beyond = b < a;
    if lower {
        beyond = b > a;
    }
    if beyond {
        return true;
    }
    if b != a {
        return false;
    }
    if b_strict != a_strict {
        return b_strict;
    }
    return a_at != NO_INDEX && (b_at == NO_INDEX || b_at < a_at);
}

@compute @workgroup_size(RWG)
fn main(@builtin(workgroup_id) wid: vec3<u32>, @builtin(local_invocation_index) lid: u32,
        @builtin(num_workgroups) nwg: vec3<u32>) {
    use_geometry(0u);
    let c = wid.y * RWG + lid;
    if c >= params.n_candidates {
        return;
    }
    let ls = candidates[c].ls;
    var acc: KPartial;
    acc.lo = 0.0;
    acc.lo_at = NO_INDEX;
    acc.hi = params.inf;
    acc.hi_at = NO_INDEX;
    acc.never_at = NO_INDEX;
    acc.n_masked = 0u;
    var lo_strict = true;
    var hi_strict = false;
    let run = pose_run(wid.x, nwg.x);
    for (var j = run.x; j < run.y; j++) {
        let t = terms[j];
        if (t.flags & POSE_IN_MASK) == 0u {
            continue;
        }
        acc.n_masked += 1u;
        let at = params.pose_offset + j;
        let k = pose_k(t, ls);
        if k.never {
            acc.never_at = min(acc.never_at, at);
            continue;
        }
        if take_tighter(acc.lo, lo_strict, acc.lo_at, k.lo, k.lo_strict, at, true) {
            acc.lo = k.lo;
            lo_strict = k.lo_strict;
            acc.lo_at = at;
        }
        if take_tighter(acc.hi, hi_strict, acc.hi_at, k.hi, k.hi_strict, at, false) {
            acc.hi = k.hi;
            hi_strict = k.hi_strict;
            acc.hi_at = at;
        }
    }
    acc.strict = select(0u, 1u, lo_strict) | select(0u, 2u, hi_strict);
    partials[c * nwg.x + wid.x] = acc;
}
