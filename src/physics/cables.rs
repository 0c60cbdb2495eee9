//! General translational cable robots (docs/MODEL.md §10): n cables from the platform centre p
//! to anchors a_i (every cable line through the centre: the platform only translates), an
//! optional spring leg from the origin. With unit directions u_i = (a_i − p)/|a_i − p| and
//! tensions T_i ∈ [f_min, f_max], Newton reads U T = m a ε + c with the rest wrench
//! c = −F_k p̂ − m g. The cables can make the zonotope Z = {U T : T in the box}; acceleration a
//! is possible in every direction iff the ball of radius m a about c lies in Z. The exact
//! capability is the hyperplane-shifting distance from c to Z's facets:
//!
//! ```text
//! accel_max(p) = min over facet normals ν of (h(ν) − ν·c) / m
//! ```
//!
//! with normals ±(u_i × u_j)/|u_i × u_j| over pairs and the support
//! h(ν) = Σ_k max(f_min ν·u_k, f_max ν·u_k) (+∞ along ν when some ν·u_k > 0 and there is no
//! f_max: that facet does not bound Z). For three cables and no f_max it is eq. (24)–(27)'s
//! min_i (T⁰_i − f_min) / (m |w_i|) (tests/cables.rs shows it).

use super::Vec3;

/// Pairs whose directions are this close to parallel (|u_i × u_j| below it) give no facet:
/// their facets are those of the other pairs (the generators still span space) or none (then
/// the pose is singular: every cable in one plane).
pub const PARALLEL_EPS: f64 = 1e-9;

/// What the exact test says at one pose.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CableEval {
    /// The largest a such that every direction is possible, m/s² (negative: even the rest
    /// wrench is outside Z; −∞ when the pose is singular).
    pub accel_max: f64,
    /// The cable pair whose facet limits it (indices into the cables), if any.
    pub facet: Option<(usize, usize)>,
    /// No facet bounds the capability: the cables alone cannot limit it (no f_max and the
    /// rest wrench strictly inside the cone), so accel_max = +∞.
    pub unbounded: bool,
    /// The platform is on an anchor, or every cable lies in one plane.
    pub singular: bool,
}

/// Unit cable directions u_i = (a_i − p)/|a_i − p|, or `None` when p is on an anchor.
pub fn cable_units(anchors: &[Vec3], p: &Vec3) -> Option<Vec<Vec3>> {
    anchors
        .iter()
        .map(|a| {
            let d = a - p;
            let n = d.norm();
            (n > super::LENGTH_EPS).then(|| d / n)
        })
        .collect()
}

/// Below this |ν·u_k| a generator lies in the facet's plane (the pair's own directions give
/// ±1e-17 by rounding): it adds nothing to the support, even with no f_max.
pub const IN_PLANE_EPS: f64 = 1e-12;

/// Support of Z along the unit vector `nu`: Σ_k max(f_min ν·u_k, f_max ν·u_k); +∞ when some
/// ν·u_k > 0 (beyond [`IN_PLANE_EPS`]) and `fmax` is +∞.
pub fn zonotope_support(u: &[Vec3], nu: &Vec3, fmin: f64, fmax: f64) -> f64 {
    u.iter()
        .map(|uk| support_term(nu.dot(uk), fmin, fmax))
        .sum()
}

/// One generator's share of the support: max(f_min d, f_max d) for d = ν·u_k, 0 in the
/// plane (|d| ≤ [`IN_PLANE_EPS`]); the 6-D facets' too (`spatial::facet_support`).
/// WGSL twin: `support_term` in `shaders/common.wgsl` (both kernels').
pub(crate) fn support_term(d: f64, fmin: f64, fmax: f64) -> f64 {
    if d.abs() <= IN_PLANE_EPS {
        0.0
    } else if d > 0.0 {
        fmax * d
    } else {
        fmin * d
    }
}

/// [`zonotope_support`] along the normal of the facet spanned by cables `i` and `j`: those
/// two lie in the plane by construction and add nothing (whatever rounding says).
/// WGSL twin: `facet_support` in `shaders/cables.wgsl`.
pub fn facet_support(u: &[Vec3], nu: &Vec3, (i, j): (usize, usize), fmin: f64, fmax: f64) -> f64 {
    u.iter()
        .enumerate()
        .filter(|&(k, _)| k != i && k != j)
        .map(|(_, uk)| support_term(nu.dot(uk), fmin, fmax))
        .sum()
}

/// The facet normals of the zonotope of the generators `u`: for every pair (i, j) not within
/// [`PARALLEL_EPS`] of parallel, ±(u_i × u_j)/|u_i × u_j|, unless every generator lies in that
/// plane (then Z is flat, no facet). In pair order, + before −.
pub fn facet_normals(u: &[Vec3]) -> impl Iterator<Item = ((usize, usize), Vec3)> + '_ {
    (0..u.len())
        .flat_map(move |i| (i + 1..u.len()).map(move |j| (i, j)))
        .filter_map(move |(i, j)| {
            let n = u[i].cross(&u[j]);
            let len = n.norm();
            (len >= PARALLEL_EPS).then(|| [((i, j), n / len), ((i, j), -n / len)])
        })
        .flatten()
        .filter(move |(_, nu)| u.iter().any(|uk| nu.dot(uk).abs() >= PARALLEL_EPS))
}

/// The exact capability at one pose by hyperplane shifting (see the module docs): `u` the
/// unit directions, `c` the rest wrench (−F_k p̂ − m g), `mass` m; `fmax` +∞ for none.
/// WGSL twin: `hyperplane_shifting` in `shaders/cables.wgsl`.
pub fn hyperplane_shifting(u: &[Vec3], c: &Vec3, mass: f64, fmin: f64, fmax: f64) -> CableEval {
    let mut best = CableEval {
        accel_max: f64::INFINITY,
        facet: None,
        unbounded: true,
        singular: true,
    };
    for (pair, nu) in facet_normals(u) {
        best.singular = false;
        let h = facet_support(u, &nu, pair, fmin, fmax);
        if !h.is_finite() {
            continue;
        }
        let a = (h - nu.dot(c)) / mass;
        if a < best.accel_max {
            (best.accel_max, best.facet, best.unbounded) = (a, Some(pair), false);
        }
    }
    if best.singular {
        best.accel_max = f64::NEG_INFINITY;
        best.unbounded = false;
    }
    best
}

/// The capability at one pose as lines in the leg's stiffness k (docs/MODEL.md §10.5): with the
/// rest wrench c = −k F p̂ − m g e_z (F = L_s + S − |p|, the spring's compression), each facet
/// ν gives (h(ν) − ν·c)/m = (α + β k)/m with α = h(ν) + m g ν_z and β = F ν·p̂. Facets with an
/// unbounded support give none. `None` when the pose is singular (no facet).
/// Its value at any k equals [`hyperplane_shifting`] with that k's rest wrench (tested).
pub fn capability_lines(
    u: &[Vec3],
    p_hat: &Vec3,
    compression: f64,
    (mass, gravity): (f64, f64),
    fmin: f64,
    fmax: f64,
) -> Option<Vec<(f64, f64)>> {
    let mut any = false;
    let mut lines = Vec::new();
    for (pair, nu) in facet_normals(u) {
        any = true;
        let h = facet_support(u, &nu, pair, fmin, fmax);
        if h.is_finite() {
            lines.push((h + mass * gravity * nu.z, compression * nu.dot(p_hat)));
        }
    }
    any.then_some(lines)
}

/// The rest wrench c = −F_k p̂ − m g at `p` (the leg's push F_k along p̂ = p/|p|, 0 without
/// a leg; gravity along +z).
/// WGSL twin: `rest_wrench` in `shaders/cables.wgsl`.
pub fn rest_wrench(p: &Vec3, leg_force: f64, mass: f64, gravity: f64) -> Vec3 {
    let n = p.norm();
    let push = if n > super::LENGTH_EPS {
        p * (leg_force / n)
    } else {
        Vec3::zeros()
    };
    -push - Vec3::new(0.0, 0.0, mass * gravity)
}

/// One pose of a general robot, as `eval` reports it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GeneralEval {
    /// Exact capability with the tension box [f_min, f_max], m/s².
    pub accel_max: f64,
    /// The capability with tensions in [0, ∞), m/s²: positive exactly where every cable can be
    /// taut at rest (reachable's condition on the cables); the continuous margin the
    /// reachable mesh is extracted from.
    pub rest_accel: f64,
    /// The cables whose facet limits accel_max: a pair for a translating platform, five for
    /// a rigid one (docs/MODEL.md §11).
    pub facet: Option<Facet>,
    /// The platform can hang at rest with every cable taut (the rest wrench strictly inside
    /// the cone of tensions t_i ≥ 0, no upper limit: docs/MODEL.md §3) and, with a leg, inside
    /// its spring range and swing limit.
    pub reachable: bool,
    /// Reachable, and accel_max ≥ the required acceleration.
    pub feasible: bool,
    pub singular: bool,
    /// A rigid platform's least distance between two cable segments that share no end, m
    /// (`None` for a translating platform, whose cables all meet at its centre).
    pub clearance: Option<f64>,
}

/// The cables spanning a facet of the zonotope (0-based indices): two in 3-D, five in 6-D.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Facet {
    len: u8,
    cables: [u16; 5],
}

impl Facet {
    /// The facet of cables `i` and `j` (a translating platform).
    pub fn pair(i: usize, j: usize) -> Facet {
        Facet::of(&[i, j])
    }

    /// The facet of `cables` (at most five, each below 65 536).
    pub fn of(cables: &[usize]) -> Facet {
        let mut c = [0u16; 5];
        for (slot, &i) in c.iter_mut().zip(cables) {
            *slot = i as u16;
        }
        Facet {
            len: cables.len().min(5) as u8,
            cables: c,
        }
    }

    /// The cables, 0-based.
    pub fn cables(&self) -> impl Iterator<Item = usize> + '_ {
        self.cables[..self.len as usize].iter().map(|&i| i as usize)
    }
}

impl GeneralEval {
    /// A singular pose: on an anchor, or cables that do not span the wrench space.
    pub fn singular() -> GeneralEval {
        GeneralEval {
            accel_max: f64::NAN,
            rest_accel: f64::NAN,
            facet: None,
            reachable: false,
            feasible: false,
            singular: true,
            clearance: None,
        }
    }

    /// What the pose is, for the category images.
    pub fn category(&self) -> super::Category {
        super::Category::from_flags(self.reachable, self.feasible)
    }
}

/// A general robot's margins for its boundary meshes, `[reachable, feasible]` (the twin of
/// [`super::workspace_margins`]): the rest capability over the acceleration scale
/// max(a, g) and, with the leg, its spring range and swing margins; feasible also
/// (accel_max − a) / max(a, g). Signs agree with `e`'s flags.
pub fn general_margins(
    mech: &crate::model::Mechanism,
    design: &crate::model::Design,
    req: &crate::model::Requirements,
    leg: bool,
    p: &Vec3,
    e: &GeneralEval,
) -> [f64; 2] {
    let scale = req.accel.value.max(mech.gravity);
    let mut reach = vec![e.rest_accel / scale];
    if leg {
        let len = p.norm();
        let (lo, hi) = (design.leg_min(mech), design.leg_max(mech));
        reach.extend([
            (len - lo) / lo,
            (hi - len) / hi,
            super::swing_cos(p, len) - mech.swing_cos(),
        ]);
    }
    let reach = super::margin_agreeing(&reach, e.reachable);
    let feasible = [reach, (e.accel_max - req.accel.value) / scale];
    [reach, super::margin_agreeing(&feasible, e.feasible)]
}

/// The note when `n` of `total` poses have accel_max = +inf: with no f_max the tension box is
/// unbounded above, and cables that surround the platform (wrench closure) balance any force.
pub fn unbounded_note(n: usize, total: usize) -> Option<String> {
    (n > 0).then(|| {
        format!(
            "{n} of {total} positions have accel_max = inf: with no f_max the \
                cables there \
                surround the platform and balance any force, so every \
                acceleration is feasible; give --fmax (fmax in the config) for a \
                finite capability"
        )
    })
}

/// [`GeneralEval`] at `p` for cables at `anchors`; with `leg`, the seed's spring leg (its
/// force from `design`, its spring range and swing limit).
/// WGSL twin: `main` in `shaders/cables.wgsl`.
pub fn evaluate_general(
    mech: &crate::model::Mechanism,
    design: &crate::model::Design,
    req: &crate::model::Requirements,
    anchors: &[Vec3],
    leg: bool,
    p: &Vec3,
) -> GeneralEval {
    let singular = GeneralEval::singular();
    let len = p.norm();
    // With the leg, |p| = 0 is singular: the leg has no direction (as the three-group
    // model's LegZero).
    let Some(u) = cable_units(anchors, p).filter(|_| !leg || len > super::LENGTH_EPS) else {
        return singular;
    };
    let (force, leg_ok) = if leg {
        let ok = super::in_spring_range(mech, design, len) && super::within_swing(mech, p, len);
        (super::spring_force(mech, design, len), ok)
    } else {
        (0.0, true)
    };
    let c = rest_wrench(p, force, mech.mass, mech.gravity);
    let fmax = req.fmax.unwrap_or(f64::INFINITY);
    let e = hyperplane_shifting(&u, &c, mech.mass, req.fmin, fmax);
    if e.singular {
        return singular;
    }
    // Reachable: every cable taut at rest, t_i > 0 with no upper limit (docs/MODEL.md §3).
    let rest = hyperplane_shifting(&u, &c, mech.mass, 0.0, f64::INFINITY);
    let reachable = leg_ok && rest.accel_max > 0.0;
    GeneralEval {
        accel_max: e.accel_max,
        rest_accel: rest.accel_max,
        facet: e.facet.map(|(i, j)| Facet::pair(i, j)),
        reachable,
        feasible: reachable && e.accel_max >= req.accel.value,
        singular: false,
        clearance: None,
    }
}
