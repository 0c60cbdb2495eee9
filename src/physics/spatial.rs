//! Cable robots with a rigid platform, six degrees of freedom (docs/MODEL.md §11). Cable i
//! holds the platform at b_i (platform frame) and runs from p + R b_i to its anchor A_i; its
//! unit wrench about the platform origin is w_i = [u_i; (R b_i) × u_i] with
//! u_i = (A_i − p − R b_i)/|A_i − p − R b_i|. The tensions t_i ∈ [f_min, f_max] make the
//! zonotope Z = {Σ t_i w_i} in wrench space, and the capability is hyperplane shifting in 6-D:
//!
//! ```text
//! accel_max = min over facet normals ν = [ν_f; ν_m] of
//!             (h(ν) − ν·c − A |I_w ν_m|) / (m |ν_f + ν_m × r|)
//! ```
//!
//! with c = [−m g; r × (−m g)] the rest wrench (gravity at the centre of mass r = R com),
//! A the required angular acceleration, I_w = R I Rᵀ, and normals orthogonal to 5-subsets of
//! the w_i. Facets without a force part (ν_f + ν_m × r = 0) bound no acceleration; one that the
//! rest wrench violates makes the pose infeasible for any a (accel_max = −∞).
//!
//! The moment rows are divided by a length L (the largest |b_i|) so that both halves of a
//! wrench are O(1) and one rank threshold fits both; ν·w is unchanged by the scaling.

use super::cables::{Facet, GeneralEval};
use super::Vec3;
use nalgebra::{Matrix3, Matrix6, Vector6};

/// A scaled unit wrench [u; (R b × u)/L].
pub type Wrench = [f64; 6];

/// A pivot below this in the elimination of five scaled wrenches: they span less than a
/// hyperplane and give no facet (the facets of that plane come from other subsets).
pub const RANK_EPS: f64 = 1e-9;

/// Below this |ν·w_k| a wrench lies in the facet's hyperplane (rounding): no share of the
/// support, even with no f_max — the 3-D test's threshold, applied by the same support term
/// (`cables::support_term`).
pub const IN_PLANE_EPS: f64 = super::cables::IN_PLANE_EPS;

/// |ν_f + ν_m × r| below this: the facet has no force part (a pure moment facet).
pub const FORCE_PART_EPS: f64 = 1e-9;

/// A rigid platform: where each cable holds it, its inertia and centre of mass (platform
/// frame).
#[derive(Clone, Debug, PartialEq)]
pub struct Rigid {
    /// b_i, m.
    pub attach: Vec<Vec3>,
    /// Inertia about the centre of mass, kg·m².
    pub inertia: Matrix3<f64>,
    /// Centre of mass, m.
    pub com: Vec3,
}

impl Rigid {
    /// The length L that scales the moment rows: the largest |b_i| (1 m if every b_i = 0).
    pub fn length_scale(&self) -> f64 {
        let l = self.attach.iter().map(|b| b.norm()).fold(0.0, f64::max);
        if l > super::LENGTH_EPS {
            l
        } else {
            1.0
        }
    }
}

/// A platform orientation: roll, pitch, yaw in degrees, R = Rz(yaw)·Ry(pitch)·Rx(roll).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Orientation {
    pub rpy_deg: [f64; 3],
}

impl Orientation {
    pub const IDENTITY: Orientation = Orientation { rpy_deg: [0.0; 3] };

    /// R = Rz(yaw)·Ry(pitch)·Rx(roll).
    pub fn matrix(&self) -> Matrix3<f64> {
        let [r, p, y] = self.rpy_deg.map(f64::to_radians);
        let (sr, cr) = r.sin_cos();
        let (sp, cp) = p.sin_cos();
        let (sy, cy) = y.sin_cos();
        Matrix3::new(
            cy * cp,
            cy * sp * sr - sy * cr,
            cy * sp * cr + sy * sr,
            sy * cp,
            sy * sp * sr + cy * cr,
            sy * sp * cr - cy * sr,
            -sp,
            cp * sr,
            cp * cr,
        )
    }

    /// The roll, pitch, yaw of a rotation matrix (pitch in [−90°, 90°]).
    pub fn of_matrix(m: &Matrix3<f64>) -> Orientation {
        let pitch = (-m[(2, 0)]).clamp(-1.0, 1.0).asin();
        let roll = m[(2, 1)].atan2(m[(2, 2)]);
        let yaw = m[(1, 0)].atan2(m[(0, 0)]);
        Orientation {
            rpy_deg: [roll, pitch, yaw].map(f64::to_degrees),
        }
    }

    /// The rotation by `deg` about the horizontal axis at `azimuth_deg` from x.
    pub fn tilt(deg: f64, azimuth_deg: f64) -> Orientation {
        let (s, c) = azimuth_deg.to_radians().sin_cos();
        let axis = nalgebra::Unit::new_normalize(Vec3::new(c, s, 0.0));
        let r = nalgebra::Rotation3::from_axis_angle(&axis, deg.to_radians());
        Orientation::of_matrix(r.matrix())
    }
}

/// A rigid platform's orientation along a path: roll, pitch, yaw in degrees
/// (R = Rz(yaw)·Ry(pitch)·Rx(roll), docs/MODEL.md §11) and their first and second time
/// derivatives, deg/s and deg/s² (the world-frame angular velocity and acceleration follow,
/// [`Attitude::angular_velocity`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Attitude {
    pub rpy: Vec3,
    pub rate: Vec3,
    pub accel: Vec3,
}

impl Attitude {
    /// Level and still: roll = pitch = yaw = 0.
    pub const LEVEL: Attitude = Attitude {
        rpy: Vec3::new(0.0, 0.0, 0.0),
        rate: Vec3::new(0.0, 0.0, 0.0),
        accel: Vec3::new(0.0, 0.0, 0.0),
    };

    /// The same attitude with no rates (the platform held still at it).
    pub fn at_rest(self) -> Attitude {
        Attitude {
            rpy: self.rpy,
            ..Attitude::LEVEL
        }
    }

    /// The orientation it holds.
    pub fn orientation(&self) -> Orientation {
        Orientation {
            rpy_deg: self.rpy.into(),
        }
    }

    /// The axes the three angles turn about, in the base frame: roll about R's own x axis
    /// Rz(ψ)Ry(θ) e_x, pitch about Rz(ψ) e_y, yaw about e_z; ω = Σ axis_k · rate_k.
    fn axes(&self) -> [Vec3; 3] {
        let [_, pitch, yaw] = [self.rpy.x, self.rpy.y, self.rpy.z].map(f64::to_radians);
        let (sp, cp) = pitch.sin_cos();
        let (sy, cy) = yaw.sin_cos();
        [
            Vec3::new(cy * cp, sy * cp, -sp),
            Vec3::new(-sy, cy, 0.0),
            Vec3::z(),
        ]
    }

    /// The rates in rad/s.
    fn rate_rad(&self) -> Vec3 {
        self.rate.map(f64::to_radians)
    }

    /// The part of the angular acceleration the rates make as the axes turn (Ė ṙ): the roll
    /// axis turns with the pitch and yaw rates, the pitch axis with the yaw rate, rad/s².
    fn axes_turning(&self) -> Vec3 {
        let [roll, pitch, yaw] = self.axes();
        let r = self.rate_rad();
        (yaw * r.z + pitch * r.y).cross(&roll) * r.x + yaw.cross(&pitch) * (r.y * r.z)
    }

    /// ω = E(rpy) ṙ, the angular velocity in the base frame, rad/s.
    pub fn angular_velocity(&self) -> Vec3 {
        let [roll, pitch, yaw] = self.axes();
        let r = self.rate_rad();
        roll * r.x + pitch * r.y + yaw * r.z
    }

    /// α = E(rpy) r̈ + Ė ṙ, the angular acceleration in the base frame, rad/s².
    pub fn angular_acceleration(&self) -> Vec3 {
        let [roll, pitch, yaw] = self.axes();
        let a = self.accel.map(f64::to_radians);
        roll * a.x + pitch * a.y + yaw * a.z + self.axes_turning()
    }

    /// The angle rates (deg/s) that make the angular velocity `omega`, and the angle
    /// accelerations (deg/s²) that make `alpha` at those rates: r = E⁻¹ ω, r̈ = E⁻¹ (α − Ė ṙ).
    /// `None` at pitch ±90° (gimbal lock: E is singular there).
    pub fn rates_for(&self, omega: &Vec3, alpha: &Vec3) -> Option<(Vec3, Vec3)> {
        let [roll, pitch, yaw] = self.axes();
        let e = Matrix3::from_columns(&[roll, pitch, yaw]);
        if e.determinant().abs() < 1e-9 {
            return None;
        }
        let lu = e.lu();
        let rate = lu.solve(omega)?;
        let with_rate = Attitude {
            rate: rate.map(f64::to_degrees),
            ..*self
        };
        let accel = lu.solve(&(alpha - with_rate.axes_turning()))?;
        Some((with_rate.rate, accel.map(f64::to_degrees)))
    }
}

/// Scaled unit wrenches of the cables at position `p` and rotation `r`, or `None` when an
/// attachment point is on its anchor.
pub fn unit_wrenches(
    anchors: &[Vec3],
    rigid: &Rigid,
    p: &Vec3,
    r: &Matrix3<f64>,
) -> Option<Vec<Wrench>> {
    let scale = rigid.length_scale();
    anchors
        .iter()
        .zip(&rigid.attach)
        .map(|(a, b)| {
            let rb = r * b;
            let d = a - p - rb;
            let n = d.norm();
            (n > super::LENGTH_EPS).then(|| {
                let u = d / n;
                let m = rb.cross(&u) / scale;
                [u.x, u.y, u.z, m.x, m.y, m.z]
            })
        })
        .collect()
}

fn dot(a: &Wrench, b: &Wrench) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// The unit normal of the hyperplane spanned by the five wrenches `w[s]`, or `None` when they
/// span less (a pivot below [`RANK_EPS`]): Gaussian elimination with full pivoting, then the
/// null vector by back substitution. Its sign is arbitrary (both are facets' normals).
/// WGSL twin: `facet_normal` in `shaders/spatial.wgsl`.
pub fn facet_normal(w: &[Wrench], s: &[usize; 5]) -> Option<Wrench> {
    let mut a = s.map(|i| w[i]);
    let mut col = [0usize; 5];
    let mut used = [false; 6];
    for k in 0..5 {
        let (mut bi, mut bj, mut best) = (k, 0, -1.0);
        for i in k..5 {
            for j in (0..6).filter(|&j| !used[j]) {
                if a[i][j].abs() > best {
                    (bi, bj, best) = (i, j, a[i][j].abs());
                }
            }
        }
        if best < RANK_EPS {
            return None;
        }
        a.swap(k, bi);
        used[bj] = true;
        col[k] = bj;
        for i in k + 1..5 {
            let f = a[i][bj] / a[k][bj];
            for j in 0..6 {
                a[i][j] -= f * a[k][j];
            }
        }
    }
    let free = (0..6).find(|&j| !used[j])?;
    let mut x = [0.0; 6];
    x[free] = 1.0;
    for k in (0..5).rev() {
        let rest: f64 = (0..6)
            .filter(|&j| j != col[k])
            .map(|j| a[k][j] * x[j])
            .sum();
        x[col[k]] = -rest / a[k][col[k]];
    }
    let n = dot(&x, &x).sqrt();
    Some(x.map(|v| v / n))
}

/// Every 5-subset of 0..n in lexicographic order.
pub fn subsets5(n: usize) -> impl Iterator<Item = [usize; 5]> {
    let mut next = (n >= 5).then_some([0, 1, 2, 3, 4]);
    std::iter::from_fn(move || {
        let cur = next?;
        let mut s = cur;
        next = (0..5).rev().find(|&i| s[i] < n - 5 + i).map(|i| {
            s[i] += 1;
            for j in i + 1..5 {
                s[j] = s[j - 1] + 1;
            }
            s
        });
        Some(cur)
    })
}

/// The facets of the zonotope of `w`: for each 5-subset spanning a hyperplane that some other
/// wrench leaves, ±its unit normal (+ first).
pub fn facet_normals(w: &[Wrench]) -> impl Iterator<Item = ([usize; 5], Wrench)> + '_ {
    subsets5(w.len())
        .filter_map(move |s| facet_normal(w, &s).map(|nu| (s, nu)))
        .filter(move |(_, nu)| w.iter().any(|wk| dot(nu, wk).abs() >= RANK_EPS))
        .flat_map(|(s, nu)| [(s, nu), (s, nu.map(|v| -v))])
}

/// Σ over the wrenches outside `s` of max(f_min ν·w_k, f_max ν·w_k) (in-plane ones add 0);
/// +∞ when one has ν·w_k > 0 and `fmax` is +∞. WGSL twin: `facet_support`.
pub fn facet_support(w: &[Wrench], nu: &Wrench, s: &[usize; 5], fmin: f64, fmax: f64) -> f64 {
    w.iter()
        .enumerate()
        .filter(|(k, _)| !s.contains(k))
        .map(|(_, wk)| super::cables::support_term(dot(nu, wk), fmin, fmax))
        .sum()
}

/// What the platform must do at one pose: its mass, gravity, the rest wrench, the centre of
/// mass and inertia in the base frame, the angular acceleration required, the moment scale.
#[derive(Clone, Copy, Debug)]
pub struct Need {
    pub mass: f64,
    /// The rest wrench c = [−m g; r × (−m g)], unscaled.
    pub rest: [f64; 6],
    /// r = R com, m.
    pub com: Vec3,
    /// I_w = R I Rᵀ, kg·m².
    pub inertia: Matrix3<f64>,
    /// A, rad/s².
    pub angular_accel: f64,
    /// L, m.
    pub scale: f64,
}

impl Need {
    /// The need of a platform of `mass` under `gravity` (+z) rotated by `r`.
    pub fn at(rigid: &Rigid, r: &Matrix3<f64>, mass: f64, gravity: f64, angular: f64) -> Need {
        let com = r * rigid.com;
        let f = Vec3::new(0.0, 0.0, -mass * gravity);
        let m = com.cross(&f);
        Need {
            mass,
            rest: [f.x, f.y, f.z, m.x, m.y, m.z],
            com,
            inertia: r * rigid.inertia * r.transpose(),
            angular_accel: angular,
            scale: rigid.length_scale(),
        }
    }
}

/// The acceleration a facet ν (scaled space) allows, given its support `h`: `None` when it
/// bounds no acceleration (a pure moment facet the required wrenches keep inside).
/// WGSL twin: `facet_accel`.
pub fn facet_accel(nu: &Wrench, h: f64, need: &Need, with_angular: bool) -> Option<f64> {
    let nf = Vec3::new(nu[0], nu[1], nu[2]);
    let nm = Vec3::new(nu[3], nu[4], nu[5]) / need.scale;
    let c = &need.rest;
    let nc = nf.dot(&Vec3::new(c[0], c[1], c[2])) + nm.dot(&Vec3::new(c[3], c[4], c[5]));
    let ang = if with_angular {
        need.angular_accel * (need.inertia * nm).norm()
    } else {
        0.0
    };
    let margin = h - nc - ang;
    let lin = (nf + nm.cross(&need.com)).norm();
    if lin > FORCE_PART_EPS {
        return Some(margin / (need.mass * lin));
    }
    let tol = 1e-9 * (h.abs() + nc.abs() + ang + need.mass);
    if margin > tol {
        None
    } else if margin < -tol {
        Some(f64::NEG_INFINITY)
    } else {
        Some(0.0)
    }
}

/// Hyperplane shifting in 6-D, both tests in one pass over the facets.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Shift {
    /// The least [`facet_accel`] with the tension box [f_min, f_max] and the required angular
    /// acceleration, m/s² (+∞ when no facet bounds it).
    pub accel: f64,
    /// The facet that gives it.
    pub facet: Option<[usize; 5]>,
    /// The least with tensions in [0, ∞) and no angular acceleration: positive exactly where
    /// the platform can hang at rest with every cable taut.
    pub rest: f64,
    /// No facet: the wrenches do not span the wrench space.
    pub singular: bool,
}

/// [`Shift`] of the wrenches `w` for `need`; `fmax` +∞ for none.
/// WGSL twin: `spatial_shifting` in `shaders/spatial.wgsl`.
pub fn spatial_shifting(w: &[Wrench], need: &Need, fmin: f64, fmax: f64) -> Shift {
    let mut r = Shift {
        accel: f64::INFINITY,
        facet: None,
        rest: f64::INFINITY,
        singular: true,
    };
    for (s, nu) in facet_normals(w) {
        r.singular = false;
        let h = facet_support(w, &nu, &s, fmin, fmax);
        if h.is_finite() {
            if let Some(a) = facet_accel(&nu, h, need, true) {
                if a < r.accel {
                    (r.accel, r.facet) = (a, Some(s));
                }
            }
        }
        let h0 = facet_support(w, &nu, &s, 0.0, f64::INFINITY);
        if h0.is_finite() {
            if let Some(a) = facet_accel(&nu, h0, need, false) {
                r.rest = r.rest.min(a);
            }
        }
    }
    r
}

/// The unique tensions of six cables making `wrench` (unscaled [force; moment]): t = W⁻¹ w;
/// `None` when W is singular.
pub fn square_tensions(w: &[Wrench], scale: f64, wrench: &[f64; 6]) -> Option<[f64; 6]> {
    if w.len() != 6 {
        return None;
    }
    let m = Matrix6::from_fn(|i, j| w[j][i]);
    let b = Vector6::from_fn(|i, _| if i < 3 { wrench[i] } else { wrench[i] / scale });
    let t = m.lu().solve(&b)?;
    Some([t[0], t[1], t[2], t[3], t[4], t[5]])
}

/// The exact test at one pose of a rigid platform: capability with the tension box and the
/// required angular acceleration, the rest capability in [0, ∞) (reachable's condition), the
/// flags. WGSL twin: `main` in `shaders/spatial.wgsl`.
pub fn evaluate_spatial(
    mech: &crate::model::Mechanism,
    req: &crate::model::Requirements,
    anchors: &[Vec3],
    rigid: &Rigid,
    p: &Vec3,
    o: &Orientation,
) -> GeneralEval {
    let r = o.matrix();
    let singular = GeneralEval::singular();
    let Some(w) = unit_wrenches(anchors, rigid, p, &r) else {
        return singular;
    };
    let need = Need::at(rigid, &r, mech.mass, mech.gravity, req.angular_accel);
    let fmax = req.fmax.unwrap_or(f64::INFINITY);
    let e = spatial_shifting(&w, &need, req.fmin, fmax);
    if e.singular {
        return singular;
    }
    let reachable = e.rest > 0.0;
    GeneralEval {
        accel_max: e.accel,
        rest_accel: e.rest,
        facet: e.facet.map(|s| Facet::of(&s)),
        reachable,
        feasible: reachable && e.accel >= req.accel.value,
        singular: false,
        clearance: None,
    }
}

/// The tensions of a square (six-cable) rigid platform at rest, N: W⁻¹ c.
pub fn rest_tensions(
    mech: &crate::model::Mechanism,
    anchors: &[Vec3],
    rigid: &Rigid,
    p: &Vec3,
    o: &Orientation,
) -> Option<[f64; 6]> {
    let r = o.matrix();
    let w = unit_wrenches(anchors, rigid, p, &r)?;
    let need = Need::at(rigid, &r, mech.mass, mech.gravity, 0.0);
    square_tensions(&w, need.scale, &need.rest)
}

/// The cable segments from p + R b_i to A_i.
pub fn segments(anchors: &[Vec3], rigid: &Rigid, p: &Vec3, o: &Orientation) -> Vec<(Vec3, Vec3)> {
    let r = o.matrix();
    anchors
        .iter()
        .zip(&rigid.attach)
        .map(|(a, b)| (p + r * b, *a))
        .collect()
}

/// The least distance between two cable segments that share no end point (two cables from
/// one attachment point or to one anchor meet there by design), m; +∞ for none.
pub fn min_clearance(segs: &[(Vec3, Vec3)]) -> f64 {
    let near = |a: &Vec3, b: &Vec3| (a - b).norm() <= super::LENGTH_EPS;
    let mut best = f64::INFINITY;
    for i in 0..segs.len() {
        for j in i + 1..segs.len() {
            let (a, b) = (&segs[i], &segs[j]);
            let shared = [(&a.0, &b.0), (&a.0, &b.1), (&a.1, &b.0), (&a.1, &b.1)]
                .iter()
                .any(|(x, y)| near(x, y));
            if !shared {
                best = best.min(segment_distance(a, b));
            }
        }
    }
    best
}

/// The distance between segments [p1, q1] and [p2, q2] (closest points by the clamped
/// parameters, Ericson's Real-Time Collision Detection §5.1.9).
pub fn segment_distance((p1, q1): &(Vec3, Vec3), (p2, q2): &(Vec3, Vec3)) -> f64 {
    let (d1, d2, r) = (q1 - p1, q2 - p2, p1 - p2);
    let (a, e, f) = (d1.dot(&d1), d2.dot(&d2), d2.dot(&r));
    let c = d1.dot(&r);
    let b = d1.dot(&d2);
    let denom = a * e - b * b;
    let mut s = if denom > 1e-18 * a * e {
        ((b * f - c * e) / denom).clamp(0.0, 1.0)
    } else {
        0.0
    };
    let mut t = (b * s + f) / e;
    if t < 0.0 {
        t = 0.0;
        s = (-c / a).clamp(0.0, 1.0);
    } else if t > 1.0 {
        t = 1.0;
        s = ((b - c) / a).clamp(0.0, 1.0);
    }
    ((p1 + d1 * s) - (p2 + d2 * t)).norm()
}

/// [`GeneralEval`] over a set of orientations (the total-orientation workspace): singular
/// if any is, accel_max and the rest capability the least, reachable and feasible where every
/// orientation is, the facet of the least capability, the least clearance.
pub fn combine(a: GeneralEval, b: GeneralEval) -> GeneralEval {
    if a.singular || b.singular {
        return GeneralEval::singular();
    }
    let clearance = match (a.clearance, b.clearance) {
        (Some(x), Some(y)) => Some(x.min(y)),
        (x, y) => x.or(y),
    };
    GeneralEval {
        accel_max: a.accel_max.min(b.accel_max),
        rest_accel: a.rest_accel.min(b.rest_accel),
        facet: if b.accel_max < a.accel_max {
            b.facet
        } else {
            a.facet
        },
        reachable: a.reachable && b.reachable,
        feasible: a.feasible && b.feasible,
        singular: false,
        clearance,
    }
}

/// Sets each pose's least cable clearance and, with `--cable-clearance D`, counts poses with
/// two segments closer than D as infeasible. Both backends call it on their results (a few
/// segment distances per pose beside hundreds of facets).
pub fn apply_clearance(
    anchors: &[Vec3],
    rigid: &Rigid,
    req: &crate::model::Requirements,
    poses: impl Iterator<Item = (Vec3, Orientation)>,
    e: &mut GeneralEval,
) {
    for (p, o) in poses {
        let c = min_clearance(&segments(anchors, rigid, &p, &o));
        e.clearance = Some(e.clearance.map_or(c, |x| x.min(c)));
    }
    if let (Some(d), Some(c)) = (req.cable_clearance, e.clearance) {
        if c < d {
            e.feasible = false;
        }
    }
}
