//! Statics: inverse of U, spring force, tensions, their bounds over acceleration directions,
//! acceleration capability and the reachable / feasible classification (docs/MODEL.md §3–5,
//! paper eq. 9, 14–22, 24–27).
//!
//! The work is split the way the GPU kernels split it: [`pose_terms`] computes everything that
//! does not depend on the spring design (group lengths, spring shares ρ_i/(3p), weight terms
//! m w_i · g, the direction support of each row w_i of U⁻¹ and its reciprocal) once per
//! position, and [`evaluate_candidate`] turns those terms into tensions for one design
//! (k, L_s) with a few multiply-adds.
//! WGSL twin: `shaders/common.wgsl` (same function names, same order of operations).

use super::kinematics::{group_lengths, group_vectors, leg_length, swing_cos, unit_vectors};
use super::Vec3;
use crate::model::{Design, Mechanism, Requirements};

/// Poses with a leg or group length below this are singular (u_p or u_i undefined), m.
pub const LENGTH_EPS: f64 = 1e-9;

/// Poses with |det U| below this are singular (U not invertible). U has unit columns, so
/// |det U| ≤ 1; for the paper's base it equals |z| · 3√3 R² / (2 ρ_1 ρ_2 ρ_3), i.e. the rule
/// flags positions within about 4·10⁻¹⁰ m of the base plane z = 0.
pub const DET_EPS: f64 = 1e-9;

/// Why a pose has no tension solution.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Singularity {
    /// |p| < [`LENGTH_EPS`]: the leg direction u_p is undefined.
    LegZero,
    /// ρ_i < [`LENGTH_EPS`] for some group: the platform centre sits on a winch point.
    AtWinch,
    /// |det U| < [`DET_EPS`]: the three cables are coplanar (the base plane z = 0).
    Coplanar,
}

/// Everything about one position that does not depend on the spring design.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PoseGeometry {
    pub p: Vec3,
    /// Leg length |p|, m.
    pub leg: f64,
    /// Group vectors ρ_i = c_i − p, m.
    pub rho: [Vec3; 3],
    /// Group lengths ρ_i, m.
    pub len: [f64; 3],
    /// Unit vectors u_i (columns of U).
    pub u: [Vec3; 3],
    /// Rows w_i of U⁻¹, 1 (see [`inverse_rows`]).
    pub w: [Vec3; 3],
    /// det U (dimensionless, |det U| ≤ 1).
    pub det_u: f64,
    /// `Some` when the pose is singular by the rule of [`singularity`]; `w` is then NaN.
    pub singular: Option<Singularity>,
}

/// Rows w_i of U⁻¹ for U = [u_1 u_2 u_3], and det U.
///
/// With P = [ρ_1 ρ_2 ρ_3] = U diag(ρ_i), U⁻¹ = diag(ρ_i) P⁻¹ and the rows of P⁻¹ are
/// (ρ_j × ρ_k) / det P for (i, j, k) cyclic. Working with the unnormalised ρ_i keeps the
/// result accurate close to the base plane (every term of det P is proportional to z there).
/// WGSL twin: `inverse_rows` in `shaders/common.wgsl`.
#[inline]
pub fn inverse_rows(rho: &[Vec3; 3], len: &[f64; 3]) -> ([Vec3; 3], f64) {
    let c0 = rho[1].cross(&rho[2]);
    let c1 = rho[2].cross(&rho[0]);
    let c2 = rho[0].cross(&rho[1]);
    let det_p = rho[0].dot(&c0);
    let w = [
        c0 * (len[0] / det_p),
        c1 * (len[1] / det_p),
        c2 * (len[2] / det_p),
    ];
    // ρ_1 (ρ_2 ρ_3): the same bits with groups 2 and 3 swapped ([`RobotTerms::mirror_symmetric`]).
    let det_u = det_p / (len[0] * (len[1] * len[2]));
    (w, det_u)
}

/// The singularity rule: a pose is singular when |p| < [`LENGTH_EPS`], some ρ_i <
/// [`LENGTH_EPS`], or |det U| < [`DET_EPS`] (checked in that order).
/// WGSL twin: `singularity` in `shaders/common.wgsl`.
#[inline]
pub fn singularity(leg: f64, len: &[f64; 3], det_u: f64) -> Option<Singularity> {
    // Selects, last rule first, not branches: a loop over positions runs the rule several at
    // a time (`block::TermsBlock::fill`). Each test is one comparison NaN fails: `!(x ≥ ε)`
    // is `x < ε or NaN` (is_nan | < compiles to two).
    #[allow(clippy::neg_cmp_op_on_partial_ord)]
    let below = |x: f64, eps: f64| !(x >= eps);
    let short = |l: f64| below(l, LENGTH_EPS);
    let at_winch = short(len[0]) | short(len[1]) | short(len[2]);
    let coplanar = below(det_u.abs(), DET_EPS);
    let rule = if coplanar {
        Some(Singularity::Coplanar)
    } else {
        None
    };
    let rule = if at_winch {
        Some(Singularity::AtWinch)
    } else {
        rule
    };
    if short(leg) {
        Some(Singularity::LegZero)
    } else {
        rule
    }
}

/// Geometry of the pose at `p` for winch points `winches` (eq. 2–8).
#[inline(always)]
pub fn pose_geometry(winches: &[Vec3; 3], p: &Vec3) -> PoseGeometry {
    let rho = group_vectors(winches, p);
    let len = group_lengths(&rho);
    let leg = leg_length(p);
    let (mut w, det_u) = inverse_rows(&rho, &len);
    let singular = singularity(leg, &len, det_u);
    if singular.is_some() {
        w = [Vec3::repeat(f64::NAN); 3];
    }
    let u = unit_vectors(&rho, &len);
    PoseGeometry {
        p: *p,
        leg,
        rho,
        len,
        u,
        w,
        det_u,
        singular,
    }
}

/// The range of w_i · ε over a set of acceleration directions ε, per group.
///
/// Over every direction (the exact case) it is [−|w_i|, +|w_i|]; over a finite set {e_j} it is
/// [min_j w_i · e_j, max_j w_i · e_j], which lies inside the exact range.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Support {
    pub lo: [f64; 3],
    pub hi: [f64; 3],
}

/// Acceleration directions over which tension bounds are taken.
#[derive(Clone, Debug, PartialEq)]
pub enum Directions {
    /// Every direction on the unit sphere (closed form, eq. 20–22).
    Exact,
    /// A finite list of unit vectors.
    Sampled(Vec<Vec3>),
}

impl Directions {
    /// Refuses sampled directions for a general cable robot, whose capability is exact (every
    /// direction, hyperplane shifting): one line naming `flag` (`--dirs`, Python's
    /// `directions=`) and what the command does (`verb`: evaluated, mapped, swept).
    pub fn exact_for_general_robot(&self, flag: &str, verb: &str) -> crate::Result<()> {
        match self {
            Directions::Exact => Ok(()),
            Directions::Sampled(_) => Err(crate::Error::input(format!(
                "{flag}: a cable robot with more cables than three, or no leg, is \
                    {verb} \
                    exactly (every direction, hyperplane shifting); sampled \
                    directions apply \
                    to three cables with the leg (unique tensions)"
            ))),
        }
    }
}

/// Support of every row over the whole unit sphere: lo = −|w_i|, hi = |w_i| (eq. 20–22).
/// WGSL twin: `exact_support` in `shaders/common.wgsl`.
#[inline]
pub fn exact_support(w: &[Vec3; 3]) -> Support {
    let n = [w[0].norm(), w[1].norm(), w[2].norm()];
    Support {
        lo: [-n[0], -n[1], -n[2]],
        hi: n,
    }
}

/// Support of every row over a finite direction set: lo_i = min_j w_i·e_j, hi_i = max_j w_i·e_j.
/// An empty set gives lo = +∞, hi = −∞ (no direction, no constraint).
/// WGSL twin: the direction loop in `shaders/pose_terms.wgsl`.
pub fn sampled_support(w: &[Vec3; 3], dirs: &[Vec3]) -> Support {
    let mut s = Support {
        lo: [f64::INFINITY; 3],
        hi: [f64::NEG_INFINITY; 3],
    };
    for e in dirs {
        for i in 0..3 {
            let d = w[i].dot(e);
            s.lo[i] = s.lo[i].min(d);
            s.hi[i] = s.hi[i].max(d);
        }
    }
    s
}

/// The design-independent terms of one position: what a candidate evaluation needs, arranged
/// so that a candidate costs only multiply-adds (no division, no square root).
/// Rust twin of the WGSL struct `PoseTerms` in `shaders/common.wgsl`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PoseTerms {
    /// Leg length |p|, m.
    pub leg: f64,
    /// Group lengths ρ_i, m.
    pub len: [f64; 3],
    /// Spring share −w_i · p̂ of group i (ρ_i / (3p) at the winch points): T_i gets F_k times
    /// this (eq. 19, [`spring_shares`]), 1.
    pub share: [f64; 3],
    /// Weight term m w_i · g, N: T_i at rest gets minus this.
    pub weight: [f64; 3],
    /// m lo_i and m hi_i (the direction support of w_i times the mass), kg: T_i ranges over
    /// [T⁰_i + a m lo_i, T⁰_i + a m hi_i] for accelerations of magnitude a.
    pub lo: [f64; 3],
    pub hi: [f64; 3],
    /// Reciprocal rates 1 / (−m lo_i) and 1 / (m hi_i), 1/kg; 0 where the rate is ≤ 0 (no
    /// direction moves T_i towards that limit).
    pub inv_lo: [f64; 3],
    pub inv_hi: [f64; 3],
    /// Leg within the swing limit (z / |p| ≥ cos limit).
    pub swing_ok: bool,
    pub singular: Option<Singularity>,
}

/// Terms of position `p` for the direction set `dirs` (one position; loops over many take
/// [`RobotTerms`], which reads the robot once).
#[inline(always)]
pub fn pose_terms(mech: &Mechanism, winches: &[Vec3; 3], dirs: &Directions, p: &Vec3) -> PoseTerms {
    let geom = pose_geometry(winches, p);
    terms_from_geometry(mech, &geom, dirs)
}

/// 1 / rate, or 0 when the rate is not positive (the limit then never binds).
/// WGSL twin: `reciprocal_rate` in `shaders/common.wgsl`.
pub fn reciprocal_rate(rate: f64) -> f64 {
    if rate > 0.0 {
        1.0 / rate
    } else {
        0.0
    }
}

/// [`PoseTerms`] from an already computed [`PoseGeometry`].
/// WGSL twin: the body of `shaders/pose_terms.wgsl`.
#[inline(always)]
pub fn terms_from_geometry(mech: &Mechanism, geom: &PoseGeometry, dirs: &Directions) -> PoseTerms {
    RobotTerms::of(mech).from_geometry(geom, dirs)
}

/// What [`pose_terms`] reads of the robot besides the position — winch points, mass, gravity,
/// the anchors' sum and the swing limit's cosine (a `cos` per call otherwise) — read once, for
/// loops over many positions. The same arithmetic as [`pose_terms`], bit for bit.
#[derive(Clone, Copy, Debug)]
pub struct RobotTerms {
    pub winches: [Vec3; 3],
    mass: f64,
    gravity: Vec3,
    anchor_sum: Option<[f64; 3]>,
    /// [`swing_floor`]: [`within_swing`]'s bound.
    swing_floor: f64,
}

impl RobotTerms {
    pub fn of(mech: &Mechanism) -> RobotTerms {
        RobotTerms {
            winches: super::winch_points(mech),
            mass: mech.mass,
            gravity: Vec3::from(mech.gravity_vector()),
            anchor_sum: mech.anchor_sum(),
            swing_floor: swing_floor(mech),
        }
    }

    /// Whether the robot is its own mirror image in the plane y = 0, groups 2 and 3 swapped, to
    /// the bit (the seed robot: winch 1 on the x axis, winches 2 and 3 at ±120°, gravity along
    /// z), with the exact direction set. Then the terms of a position's image (x, −y, z) are
    /// its own with groups 2 and 3 swapped, bit for bit — IEEE arithmetic is symmetric in sign
    /// (a − b = −(b − a), (−a) b = −(a b)), every cross product and dot product of
    /// [`pose_geometry`] maps onto its twin, and no sum runs over the groups in an order
    /// the swap changes — so everything a pose decides (its k interval, its tensions at a k,
    /// its category) is its image's too. The sweep's pass evaluates one of each pair of a
    /// task that is its own image ([`crate::sweep::pass`]; test: tests/blocks.rs).
    pub fn mirror_symmetric(&self, dirs: &Directions) -> bool {
        let [c1, c2, c3] = self.winches;
        let same = |a: f64, b: f64| a.to_bits() == b.to_bits();
        matches!(dirs, Directions::Exact)
            && self.anchor_sum.is_none()
            && c1.y == 0.0
            && same(c2.x, c3.x)
            && same(c2.y, -c3.y)
            && same(c2.z, c3.z)
            && self.gravity.x == 0.0
            && self.gravity.y == 0.0
    }

    /// [`pose_terms`] of position `p`.
    #[inline(always)]
    pub fn at(&self, dirs: &Directions, p: &Vec3) -> PoseTerms {
        self.from_geometry(&pose_geometry(&self.winches, p), dirs)
    }

    /// [`terms_from_geometry`].
    #[inline(always)]
    pub fn from_geometry(&self, geom: &PoseGeometry, dirs: &Directions) -> PoseTerms {
        let (m, g) = (self.mass, self.gravity);
        let w = &geom.w;
        let support = match dirs {
            Directions::Exact => exact_support(w),
            Directions::Sampled(e) => sampled_support(w, e),
        };
        let lo = support.lo.map(|v| m * v);
        let hi = support.hi.map(|v| m * v);
        let inv_hi = hi.map(reciprocal_rate);
        // Over every direction lo = m (−|w|) = −hi to the bit (IEEE products are symmetric in
        // sign), so −lo's reciprocal rate is hi's (NaN's too: 0).
        let inv_lo = match dirs {
            Directions::Exact => inv_hi,
            Directions::Sampled(_) => lo.map(|v| reciprocal_rate(-v)),
        };
        PoseTerms {
            leg: geom.leg,
            len: geom.len,
            share: spring_shares(geom, self.anchor_sum),
            weight: [m * w[0].dot(&g), m * w[1].dot(&g), m * w[2].dot(&g)],
            lo,
            hi,
            inv_lo,
            inv_hi,
            swing_ok: swing_cos(&geom.p, geom.leg) >= self.swing_floor,
            singular: geom.singular,
        }
    }
}

/// Spring shares −w_i · p̂ of the three cables: T_i gets F_k times share_i (eq. 19), 1.
///
/// From ρ_i = c_i − p, p = (Σc_j − Σρ_j)/3, and U⁻¹ρ_j = ρ_j e_j, so −w_i · p =
/// (ρ_i − w_i · Σc_j)/3 and share_i = (ρ_i − w_i · Σc_j) / (3p). The winch points sum to zero
/// (eq. 3), leaving the paper's ρ_i / (3p); `anchor_sum` is Σc_j where it is not zero
/// ([`Mechanism::anchor_sum`]: a file's three anchors off centre).
/// WGSL twin: `spring_shares` in `shaders/pose_terms.wgsl`.
#[inline]
pub fn spring_shares(geom: &PoseGeometry, anchor_sum: Option<[f64; 3]>) -> [f64; 3] {
    let three_leg = 3.0 * geom.leg;
    match anchor_sum {
        None => geom.len.map(|l| l / three_leg),
        Some(s) => {
            let s = Vec3::from(s);
            std::array::from_fn(|i| (geom.len[i] - geom.w[i].dot(&s)) / three_leg)
        }
    }
}

/// Spring force magnitude F_k = k (L_s + S − |p|), N (positive = pushing P away from O).
/// The linear law as printed; it turns negative beyond the free length p > L_s + S.
/// WGSL twin: `spring_force` in `shaders/common.wgsl`.
#[inline]
pub fn spring_force(mech: &Mechanism, design: &Design, leg: f64) -> f64 {
    design.k * (design.ls + mech.rod_length - leg)
}

/// Group tension at rest, T⁰_i = F_k ρ_i / (3p) − m w_i · g, N (eq. 19 with a = 0), from the
/// spring share ρ_i / (3p) and the weight term m w_i · g.
/// WGSL twin: `rest_tension` in `shaders/common.wgsl`.
#[inline]
pub fn rest_tension(fk: f64, share_i: f64, weight_i: f64) -> f64 {
    fk * share_i - weight_i
}

/// Full tension decomposition for acceleration `accel` = a ε (m/s²):
/// T_i = F_k ρ_i / (3p) + w_i · (m a ε − m g), N (the correct form of eq. 19).
pub fn tensions(mech: &Mechanism, design: &Design, geom: &PoseGeometry, accel: &Vec3) -> [f64; 3] {
    let fk = spring_force(mech, design, geom.leg);
    let (m, g) = (mech.mass, Vec3::from(mech.gravity_vector()));
    let share = spring_shares(geom, mech.anchor_sum());
    std::array::from_fn(|i| {
        let t0 = rest_tension(fk, share[i], m * geom.w[i].dot(&g));
        t0 + m * geom.w[i].dot(accel)
    })
}

/// Newton's law residual U T + F_k u_p + m g − m a ε, N: zero for the right tensions (eq. 14).
pub fn newton_residual(
    mech: &Mechanism,
    design: &Design,
    geom: &PoseGeometry,
    t: &[f64; 3],
    accel: &Vec3,
) -> Vec3 {
    let fk = spring_force(mech, design, geom.leg);
    let u_p = geom.p / geom.leg;
    let g = Vec3::from(mech.gravity_vector());
    geom.u[0] * t[0] + geom.u[1] * t[1] + geom.u[2] * t[2] + u_p * fk + (g - accel) * mech.mass
}

/// Bounds of T_i for accelerations of magnitude `accel` over the directions behind the
/// mass-scaled support [m lo_i, m hi_i]: T⁰_i + a m lo_i ≤ T_i ≤ T⁰_i + a m hi_i, N
/// (eq. 20–22 in the exact case, where m lo_i = −m |w_i| and m hi_i = m |w_i|).
/// WGSL twin: `tension_bounds` in `shaders/common.wgsl`.
#[inline]
pub fn tension_bounds(t0: f64, accel: f64, m_lo: f64, m_hi: f64) -> (f64, f64) {
    (t0 + accel * m_lo, t0 + accel * m_hi)
}

/// How far the acceleration magnitude can grow before one tension limit is reached: the
/// tension margin at rest (≥ 0 when rest is inside the limit) times the reciprocal of the
/// rate at which the worst direction moves the tension towards it, m/s². A limit no
/// direction approaches (reciprocal 0) never binds: +∞ when rest meets it, −∞ when not.
/// WGSL twin: `capability_term` in `shaders/common.wgsl`.
#[inline]
pub fn capability_term(margin: f64, inv_rate: f64) -> f64 {
    if inv_rate > 0.0 {
        margin * inv_rate
    } else if margin >= 0.0 {
        f64::INFINITY
    } else {
        f64::NEG_INFINITY
    }
}

/// Acceleration capability (eq. 24–27): the largest magnitude a for which f_min ≤ T_i
/// (and T_i ≤ f_max; pass +∞ for no upper limit) holds for every direction, m/s². With the
/// exact support, a_i^n = (T⁰_i − f_min) / (m |w_i|) and a_i^m = (f_max − T⁰_i) / (m |w_i|),
/// and a_max = min_i min(a_i^n, a_i^m); negative when rest already violates a limit.
/// `UPPER = false` leaves out the f_max terms (the same result as f_max = +∞, less work).
/// WGSL twin: `accel_capability` in `shaders/common.wgsl`.
#[inline(always)]
pub fn accel_capability<const UPPER: bool>(
    t0: &[f64; 3],
    inv_lo: &[f64; 3],
    inv_hi: &[f64; 3],
    fmin: f64,
    fmax: f64,
) -> f64 {
    let mut a = f64::INFINITY;
    for i in 0..3 {
        a = min2(a, capability_term(t0[i] - fmin, inv_lo[i]));
        if UPPER {
            a = min2(a, capability_term(fmax - t0[i], inv_hi[i]));
        }
    }
    a
}

/// min(a, b) as one compare-and-select (vectorises to a single instruction). The tension
/// chain never sees NaN: singular poses are handled before it.
#[inline(always)]
fn min2(a: f64, b: f64) -> f64 {
    if a < b {
        a
    } else {
        b
    }
}

/// max(a, b) as one compare-and-select; see [`min2`].
#[inline(always)]
fn max2(a: f64, b: f64) -> f64 {
    if a > b {
        a
    } else {
        b
    }
}

/// What one candidate makes of one pose's terms, before the flags: the per-group bounds,
/// their extremes, the rest tensions' extremes and the acceleration capability.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CandidateTensions {
    pub t_lo: [f64; 3],
    pub t_hi: [f64; 3],
    pub t_min: f64,
    pub t_max: f64,
    pub rest_min: f64,
    pub rest_max: f64,
    pub accel_max: f64,
}

/// The tension chain of eq. (19)–(27) for spring force `fk` on the groups' design-independent
/// terms (each argument holds the three groups' values); `fmax` = +∞ for no upper limit, and
/// `UPPER` whether there is one (see [`accel_capability`]).
/// The single composition of the tension functions: [`evaluate_candidate`] and the CPU
/// backend's vectorised reduction both call it.
/// WGSL twin: the body of `evaluate_candidate` in `shaders/common.wgsl`.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
pub fn candidate_tensions<const UPPER: bool>(
    fk: f64,
    share: [f64; 3],
    weight: [f64; 3],
    m_lo: [f64; 3],
    m_hi: [f64; 3],
    inv_lo: [f64; 3],
    inv_hi: [f64; 3],
    accel: f64,
    fmin: f64,
    fmax: f64,
) -> CandidateTensions {
    let t0: [f64; 3] = std::array::from_fn(|i| rest_tension(fk, share[i], weight[i]));
    let mut c = CandidateTensions {
        t_lo: [0.0; 3],
        t_hi: [0.0; 3],
        t_min: f64::INFINITY,
        t_max: f64::NEG_INFINITY,
        rest_min: f64::INFINITY,
        rest_max: f64::NEG_INFINITY,
        accel_max: accel_capability::<UPPER>(&t0, &inv_lo, &inv_hi, fmin, fmax),
    };
    for i in 0..3 {
        (c.t_lo[i], c.t_hi[i]) = tension_bounds(t0[i], accel, m_lo[i], m_hi[i]);
        c.t_min = min2(c.t_min, c.t_lo[i]);
        c.t_max = max2(c.t_max, c.t_hi[i]);
        c.rest_min = min2(c.rest_min, t0[i]);
        c.rest_max = max2(c.rest_max, t0[i]);
    }
    c
}

/// The flags (reachable, statically feasible, feasible) from the spring-range and swing tests
/// and a candidate's tensions; `fmax` = +∞ for no upper limit.
/// WGSL twin: `classify` in `shaders/common.wgsl`.
#[inline(always)]
pub fn classify(
    in_range: bool,
    swing_ok: bool,
    c: &CandidateTensions,
    fmin: f64,
    fmax: f64,
) -> (bool, bool, bool) {
    let reachable = in_range & swing_ok & (c.rest_min > 0.0);
    let static_feasible = reachable & (c.rest_min >= fmin) & (c.rest_max <= fmax);
    let feasible = reachable & (c.t_min >= fmin) & (c.t_max <= fmax);
    (reachable, static_feasible, feasible)
}

/// The largest margin [`margin_agreeing`] gives: a margin this large stands for an unbounded
/// one (no f_max where the cables surround the platform: accel_max = +∞), so a boundary
/// beside it is a jump, which the meshes place midway between the grid points.
pub const MARGIN_CEILING: f64 = 1e6;

/// The smallest margin of a set of signed margins, with its sign forced to agree with `flag`
/// (a tolerance of [`LIMIT_TOL`], NaN where a value is undefined): positive inside, negative
/// outside, never zero, at most 10⁶ in size, so a boundary mesh of it separates exactly the
/// grid points the flag sets.
#[inline]
pub fn margin_agreeing(margins: &[f64], flag: bool) -> f64 {
    const FLOOR: f64 = 1e-12;
    let m = margins.iter().copied().fold(f64::INFINITY, min2);
    let m = if m.is_nan() {
        m
    } else {
        m.clamp(-MARGIN_CEILING, MARGIN_CEILING)
    };
    match (flag, m.is_nan()) {
        (true, true) => FLOOR,
        (true, false) => m.max(FLOOR),
        (false, true) => -FLOOR,
        (false, false) => m.min(-FLOOR),
    }
}

/// The continuous margins of a position whose zero sets bound its workspaces (docs/MODEL.md
/// §3), `[reachable, feasible]`: dimensionless, positive inside, negative outside, each the
/// smallest of its conditions' margins — the spring range (p − p_min)/p_min and
/// (p_max − p)/p_max, the swing z/p − cos 45°, the least rest tension over the force scale
/// F = m (g + a); feasible also (t_min − f_min)/F and (f_max − t_max)/F. Their signs agree
/// with `e`'s flags ([`margin_agreeing`]). What the boundary meshes are extracted from.
#[inline]
pub fn workspace_margins(
    mech: &Mechanism,
    design: &Design,
    req: &Requirements,
    p: &Vec3,
    e: &PoseEval,
) -> [f64; 2] {
    let force = mech.mass * (mech.gravity + req.accel.value);
    let (lo, hi) = (design.leg_min(mech), design.leg_max(mech));
    let reach = [
        (e.leg - lo) / lo,
        (hi - e.leg) / hi,
        swing_cos(p, e.leg) - mech.swing_cos(),
        e.t_rest_min / force,
    ];
    let fmax = req.fmax.unwrap_or(f64::INFINITY);
    let feasible = [
        margin_agreeing(&reach, e.reachable),
        (e.t_min - req.fmin) / force,
        (fmax - e.t_max) / force,
    ];
    [
        margin_agreeing(&reach, e.reachable),
        margin_agreeing(&feasible, e.feasible),
    ]
}

/// The stiffnesses that meet the requirements at one pose for one free length (docs/MODEL.md
/// §7): every group tension is α_i k + β_i with α_i ≥ 0, so each requirement is a half-line
/// in k. `lo` (> with `lo_strict`) and `hi` (< with `hi_strict`) bound the interval; `never`
/// when no k works here (singular, outside the spring range or the swing limit, or a
/// requirement with α_i = 0 that fails).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PoseK {
    pub lo: f64,
    pub lo_strict: bool,
    pub hi: f64,
    pub hi_strict: bool,
    pub never: bool,
}

/// [`PoseK`] from a pose's terms at free length `ls`: per group, T⁰ = α k − m w·g > 0,
/// T^lo = T⁰ + a m lo ≥ f_min and, with f_max, T^hi = T⁰ + a m hi ≤ f_max; in order, group
/// by group (a tie keeps the earlier bound unless the later one is strict).
/// WGSL twin: `pose_k` in `shaders/k_bounds.wgsl`.
#[inline]
pub fn pose_k(mech: &Mechanism, ls: f64, t: &PoseTerms, req: &Requirements) -> PoseK {
    pose_k_and_rest(mech, ls, t, req).0
}

/// [`pose_k`], and the same intersection of the rest requirements T⁰ > 0 alone (the k for which
/// the pose is reachable), from the same divisions.
#[inline(always)]
pub fn pose_k_and_rest(
    mech: &Mechanism,
    ls: f64,
    t: &PoseTerms,
    req: &Requirements,
) -> (PoseK, PoseK) {
    pose_k_at(&KConstants::of(mech, ls, req), t)
}

/// What [`pose_k_and_rest`] takes of the mechanism, the free length and the requirements: the
/// same numbers for every pose of one L_s, computed once.
#[derive(Clone, Copy, Debug)]
pub struct KConstants {
    /// L_s + S, and the leg length from which the spring counts as free ([`spring_extension`]).
    free: f64,
    free_from: f64,
    /// The spring range's ends with its boundary rule ([`in_spring_range`]).
    leg_from: f64,
    leg_to: f64,
    accel: f64,
    fmin: f64,
    fmax: Option<f64>,
}

impl KConstants {
    pub fn of(mech: &Mechanism, ls: f64, req: &Requirements) -> KConstants {
        let free = ls + mech.rod_length;
        let (leg_from, leg_to) = spring_range(mech, &Design { k: 1.0, ls });
        KConstants {
            free,
            free_from: free_from(free),
            leg_from,
            leg_to,
            accel: req.accel.value,
            fmin: req.fmin,
            fmax: req.fmax,
        }
    }
}

/// A [`PoseK`] while its half-lines are folded in, its flags as 1 or 0 (true or false): a
/// loop over positions then keeps every lane's bounds and flags in the same wide registers.
#[derive(Clone, Copy, Debug)]
pub struct KFold {
    pub lo: f64,
    pub lo_strict: f64,
    pub hi: f64,
    pub hi_strict: f64,
    pub never: f64,
}

impl KFold {
    /// Where every pose's intersection starts: k > 0.
    const POSITIVE: KFold = KFold {
        lo: 0.0,
        lo_strict: 1.0,
        hi: f64::INFINITY,
        hi_strict: 0.0,
        never: 0.0,
    };

    /// The same where no k works.
    const NEVER: KFold = KFold {
        never: 1.0,
        ..KFold::POSITIVE
    };

    /// `self` and the half-line slope k + icpt ≥ f (> when `strict`), which meets f at `k`:
    /// a positive slope may raise the lower end, a negative one lower the upper end (at a tie
    /// the later bound wins only when it is strict and the earlier one is not), a zero (or NaN)
    /// slope rules every k out when the intercept fails. No branch, so a loop over positions
    /// runs it several at a time ([`crate::physics::block::TermsBlock::fill_k`]).
    #[inline(always)]
    fn and(self, slope: f64, icpt: f64, f: f64, strict: bool, k: f64) -> KFold {
        let (up, down) = (slope > 0.0, slope < 0.0);
        let raise = up & ((k > self.lo) | (strict & (k == self.lo) & (self.lo_strict == 0.0)));
        let lower = down & ((k < self.hi) | (strict & (k == self.hi) & (self.hi_strict == 0.0)));
        let holds = (icpt > f) | (!strict & (icpt == f));
        let flag = if strict { 1.0 } else { 0.0 };
        KFold {
            lo: if raise { k } else { self.lo },
            lo_strict: if raise { flag } else { self.lo_strict },
            hi: if lower { k } else { self.hi },
            hi_strict: if lower { flag } else { self.hi_strict },
            never: if !up & !down & !holds {
                1.0
            } else {
                self.never
            },
        }
    }

    /// Where `ok`, `self`, else [`KFold::NEVER`].
    #[inline(always)]
    fn or_never(self, ok: bool) -> KFold {
        let n = KFold::NEVER;
        KFold {
            lo: if ok { self.lo } else { n.lo },
            lo_strict: if ok { self.lo_strict } else { n.lo_strict },
            hi: if ok { self.hi } else { n.hi },
            hi_strict: if ok { self.hi_strict } else { n.hi_strict },
            never: if ok { self.never } else { n.never },
        }
    }

    #[inline(always)]
    pub fn pose_k(&self) -> PoseK {
        PoseK {
            lo: self.lo,
            lo_strict: self.lo_strict != 0.0,
            hi: self.hi,
            hi_strict: self.hi_strict != 0.0,
            never: self.never != 0.0,
        }
    }
}

/// [`pose_k_and_rest`] with its constants `c` ([`pose_k_fold`]).
#[inline(always)]
pub fn pose_k_at(c: &KConstants, t: &PoseTerms) -> (PoseK, PoseK) {
    let (k, rest) = pose_k_fold(c, t);
    (k.pose_k(), rest.pose_k())
}

/// [`pose_k_and_rest`] with its constants `c`, as [`KFold`]s: per group i, with α_i = e ρ_i /
/// (3p) (e the spring extension clamped at the free length, [`spring_extension`]) and β_i =
/// −m w_i · g, the half-lines T⁰ = α_i k + β_i > 0, T^lo = T⁰ + a m lo_i ≥ f_min and, with
/// f_max, −T^hi ≥ −f_max, each meeting its bound at (bound − intercept) / slope, folded in that
/// order group by group ([`KFold::and`]); no k where the pose is singular, outside the spring
/// range or the swing limit.
#[inline(always)]
pub fn pose_k_fold(c: &KConstants, t: &PoseTerms) -> (KFold, KFold) {
    let ext = free_extension(c.free, c.free_from, t.leg);
    let (mut out, mut rest) = (KFold::POSITIVE, KFold::POSITIVE);
    for i in 0..3 {
        let alpha = ext * t.share[i];
        let beta = -t.weight[i];
        let (t_lo, neg_t_hi) = (beta + c.accel * t.lo[i], -(beta + c.accel * t.hi[i]));
        let k_rest = (0.0 - beta) / alpha;
        out = out.and(alpha, beta, 0.0, true, k_rest);
        rest = rest.and(alpha, beta, 0.0, true, k_rest);
        out = out.and(alpha, t_lo, c.fmin, false, (c.fmin - t_lo) / alpha);
        if let Some(fmax) = c.fmax {
            out = out.and(-alpha, neg_t_hi, -fmax, false, (-fmax - neg_t_hi) / -alpha);
        }
    }
    let in_range = (t.leg >= c.leg_from) & (t.leg <= c.leg_to);
    let ok = t.singular.is_none() & in_range & t.swing_ok;
    (out.or_never(ok), rest.or_never(ok))
}

/// What a position is for one design: the categories of the map's category images.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(u8)]
pub enum Category {
    Unreachable = 0,
    /// Reachable, but some tension bound fails at the asked acceleration.
    Infeasible = 1,
    Feasible = 2,
}

impl Category {
    pub fn of(e: &PoseEval) -> Category {
        Category::from_flags(e.reachable, e.feasible)
    }

    /// The category of a pose's flags (any robot).
    pub fn from_flags(reachable: bool, feasible: bool) -> Category {
        match (reachable, feasible) {
            (false, _) => Category::Unreachable,
            (true, false) => Category::Infeasible,
            (true, true) => Category::Feasible,
        }
    }

    /// As a raster value: its index in the category images' names and colours
    /// (`render::colormap::CATEGORY_NAMES`).
    pub fn raster_value(self) -> f64 {
        self as u8 as f64
    }
}

/// The boundary rule of the limit tests (spring range and swing limit), the same on every
/// backend: a position passes a limit when it is beyond it by at most `LIMIT_TOL` of the limit
/// (1 µm per metre of leg; 10⁻⁶ in z/|p|). Positions exactly on a limit — the inscribed task's
/// top-face centre at |p| = p_min, its rim at p_max — are inside on both backends: f32 places
/// |p| within a few 10⁻⁸ of its f64 value, far inside the tolerance. The backends can differ
/// only for positions between about 0.8 and 1.2 µm/m beyond a limit.
pub const LIMIT_TOL: f64 = 1e-6;

/// Relative band below p_max in which the spring counts as free in the design's lines in k:
/// at |p| ≥ p_max (1 − `FREE_TOL`) the extension L_s + S − |p| is zero to rounding (the
/// inscribed task's bottom rim lies on p_max, but its computed |p| is off by ~10⁻¹⁶), and
/// dividing by it would turn "no k works" into k = 10¹⁸ N/m.
pub const FREE_TOL: f64 = 1e-12;

/// The spring's extension per unit k for the lines in k, L_s + S − |p| (m), zero where the
/// spring is free within [`FREE_TOL`].
/// WGSL twin: `spring_extension` in `shaders/k_bounds.wgsl`.
#[inline]
pub fn spring_extension(mech: &Mechanism, ls: f64, leg: f64) -> f64 {
    let free = ls + mech.rod_length;
    free_extension(free, free_from(free), leg)
}

/// The leg length from which the spring counts as free: `free` = L_s + S times 1 − [`FREE_TOL`].
#[inline(always)]
fn free_from(free: f64) -> f64 {
    free * (1.0 - FREE_TOL)
}

/// [`spring_extension`] from the free leg length `free` = L_s + S and [`free_from`]'s.
#[inline(always)]
fn free_extension(free: f64, free_from: f64, leg: f64) -> f64 {
    if leg >= free_from {
        0.0
    } else {
        free - leg
    }
}

/// Spring range of eq. (9): p_min ≤ |p| ≤ p_max, with the boundary rule of [`LIMIT_TOL`].
/// WGSL twin: `in_spring_range` in `shaders/common.wgsl`.
#[inline]
pub fn in_spring_range(mech: &Mechanism, design: &Design, leg: f64) -> bool {
    let (from, to) = spring_range(mech, design);
    leg >= from && leg <= to
}

/// The least and the largest leg length [`in_spring_range`] lets pass (p_min and p_max with the
/// boundary rule).
#[inline]
pub fn spring_range(mech: &Mechanism, design: &Design) -> (f64, f64) {
    (
        design.leg_min(mech) * (1.0 - LIMIT_TOL),
        design.leg_max(mech) * (1.0 + LIMIT_TOL),
    )
}

/// Swing limit: z / |p| ≥ cos(limit), with the boundary rule of [`LIMIT_TOL`].
/// WGSL twin: `within_swing` in `shaders/common.wgsl`.
#[inline]
pub fn within_swing(mech: &Mechanism, p: &Vec3, leg: f64) -> bool {
    swing_cos(p, leg) >= swing_floor(mech)
}

/// The least z / |p| within the swing limit: cos(limit) − [`LIMIT_TOL`].
#[inline]
pub fn swing_floor(mech: &Mechanism) -> f64 {
    mech.swing_cos() - LIMIT_TOL
}

/// Everything `eval` reports about one position for one design.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PoseEval {
    /// |p|, m.
    pub leg: f64,
    /// k (L_s + S − |p|), N.
    pub spring_force: f64,
    /// Group lengths ρ_i, m.
    pub len: [f64; 3],
    /// Least and largest T_i over the directions, N (NaN when singular).
    pub t_lo: [f64; 3],
    pub t_hi: [f64; 3],
    /// min_i t_lo, max_i t_hi, N.
    pub t_min: f64,
    pub t_max: f64,
    /// Least rest tension min_i T⁰_i, N.
    pub t_rest_min: f64,
    /// Acceleration capability, m/s².
    pub accel_max: f64,
    /// Spring range, swing limit and T_i > 0 at rest all hold.
    pub reachable: bool,
    /// Reachable and f_min ≤ T_i at rest (and ≤ f_max when given).
    pub static_feasible: bool,
    /// Reachable, t_min ≥ f_min and (no f_max or t_max ≤ f_max).
    pub feasible: bool,
    pub singular: Option<Singularity>,
}

impl PoseEval {
    /// All fields NaN / false: a placeholder before a result is written.
    pub fn nan() -> PoseEval {
        PoseEval {
            leg: f64::NAN,
            spring_force: f64::NAN,
            len: [f64::NAN; 3],
            t_lo: [f64::NAN; 3],
            t_hi: [f64::NAN; 3],
            t_min: f64::NAN,
            t_max: f64::NAN,
            t_rest_min: f64::NAN,
            accel_max: f64::NAN,
            reachable: false,
            static_feasible: false,
            feasible: false,
            singular: None,
        }
    }
}

/// Tensions, capability and flags of one design at one position.
/// WGSL twin: `evaluate_candidate` in `shaders/common.wgsl`.
#[inline(always)]
pub fn evaluate_candidate(
    mech: &Mechanism,
    design: &Design,
    req: &Requirements,
    terms: &PoseTerms,
) -> PoseEval {
    let fk = spring_force(mech, design, terms.leg);
    let mut out = PoseEval {
        leg: terms.leg,
        spring_force: fk,
        len: terms.len,
        singular: terms.singular,
        ..PoseEval::nan()
    };
    if terms.singular.is_some() {
        return out;
    }
    let fmax = req.fmax.unwrap_or(f64::INFINITY);
    let chain = if req.fmax.is_some() {
        candidate_tensions::<true>
    } else {
        candidate_tensions::<false>
    };
    let c = chain(
        fk,
        terms.share,
        terms.weight,
        terms.lo,
        terms.hi,
        terms.inv_lo,
        terms.inv_hi,
        req.accel.value,
        req.fmin,
        fmax,
    );
    (out.reachable, out.static_feasible, out.feasible) = classify(
        in_spring_range(mech, design, terms.leg),
        terms.swing_ok,
        &c,
        req.fmin,
        fmax,
    );
    out.t_lo = c.t_lo;
    out.t_hi = c.t_hi;
    out.t_min = c.t_min;
    out.t_max = c.t_max;
    out.t_rest_min = c.rest_min;
    out.accel_max = c.accel_max;
    out
}

/// One design at one position, from scratch (pose terms and candidate evaluation together).
pub fn evaluate(
    mech: &Mechanism,
    design: &Design,
    req: &Requirements,
    dirs: &Directions,
    p: &Vec3,
) -> PoseEval {
    let winches = super::winch_points(mech);
    evaluate_candidate(mech, design, req, &pose_terms(mech, &winches, dirs, p))
}
