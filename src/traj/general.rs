//! `wsmap traj` for a cable robot (`[[mechanism.cable]]`, docs/MODEL.md §10.4; a rigid
//! platform's Newton–Euler, §11): per sample the cable lengths and rates, the least 2-norm
//! tensions in [f_min, f_max] (`physics::distribution`), how far the required wrench lies
//! inside the cables' zonotope (the acceleration margin, by hyperplane shifting), the leg's
//! limits where there is a leg, and the forward-dynamics check driven by those tensions.
//!
//! Where no tensions in [f_min, f_max] make the required wrench, the sample takes the least
//! 2-norm tensions in [0, ∞) (the cables stay taut but break a bound: `within_bounds` = 0);
//! where even those do not exist, the least 2-norm tensions without bounds, some negative (a
//! cable would have to push: outside the workspace; for three cables these are the seed
//! model's unique tensions, so the forward check runs through such stretches as it does there).

use super::dynamics::Coords;
use super::{least_margin, swing_margin_deg};
use super::{
    AtTime, FoundCounts, Jump, Limits, TrajBackends, TrajInputs, TrajPlan, TrajSummary, Violation,
};
use super::{Dynamics, ForwardCheck, TrajData};
use crate::backend::Backend;
use crate::error::Result;
use crate::io::outdir::OutputDir;
use crate::physics::cables::{cable_units, hyperplane_shifting};
use crate::physics::distribution::{least_norm, least_norm_unbounded, Bound, Distribution, Found};
use crate::physics::spatial::{spatial_shifting, unit_wrenches, Need, Rigid};
use crate::physics::{in_spring_range, within_swing, Vec3};
use crate::workspace::path::{Attitude, Path, State};
use nalgebra::SVector;
use std::cell::RefCell;

/// A rigid platform's scaled unit wrench as a vector (`physics::spatial::Wrench`).
type Wrench6 = SVector<f64, 6>;

/// The columns of a general robot's `traj.csv`: for `n` cables, with the leg's two where it
/// has a leg; a rigid platform's (docs/MODEL.md §11) add its orientation (roll, pitch, yaw,
/// degrees), angular velocity and acceleration (base frame, rad/s and rad/s²) and the forward
/// check's orientation and its error (degrees).
pub fn header(cfg: &crate::model::Config) -> String {
    let n = cfg.cables.cables.len();
    let rigid = cfg.cables.is_spatial();
    let lead = match rigid {
        true => concat!(
            "t,x,y,z,roll,pitch,yaw,vx,vy,vz,omega_x,omega_y,omega_z,",
            "ax,ay,az,alpha_x,alpha_y,alpha_z"
        ),
        false => "t,x,y,z,vx,vy,vz,ax,ay,az",
    };
    let mut h: Vec<String> = lead.split(',').map(String::from).collect();
    h.extend((1..=n).map(|i| format!("length{i}")));
    h.extend((1..=n).map(|i| format!("length{i}_rate")));
    h.extend((1..=n).map(|i| format!("tension{i}")));
    if cfg.cables.has_leg() {
        h.extend(["leg_length".into(), "spring_force".into()]);
    }
    let tail = match rigid {
        true => concat!(
            "margin_fmin,margin_fmax,accel_margin,within_bounds,in_workspace,",
            "fd_x,fd_y,fd_z,fd_roll,fd_pitch,fd_yaw,fd_error,fd_angle_error"
        ),
        false => concat!(
            "margin_fmin,margin_fmax,accel_margin,within_bounds,in_workspace,",
            "fd_x,fd_y,fd_z,fd_error"
        ),
    };
    h.extend(tail.split(',').map(String::from));
    h.join(",")
}

/// The dynamics of a general robot: the cables at `anchors`, the leg (eq. 42 with its m_r)
/// where there is one, a rigid platform's attach points and inertia (Newton–Euler) where it
/// has them, the tension box.
pub struct CableDynamics {
    /// The leg's model (its spring term, inertia and weight coefficients) and the mass.
    pub dy: Dynamics,
    pub anchors: Vec<Vec3>,
    pub leg: bool,
    /// The rigid platform; `None`: a point mass that only translates.
    pub rigid: Option<Rigid>,
    pub fmin: f64,
    /// +∞ for none.
    pub fmax: f64,
    /// The previous distribution's active set: the next sample tries it first.
    last: RefCell<Option<Vec<Bound>>>,
}

/// The tensions at one state and what they mean.
#[derive(Clone, Debug, PartialEq)]
pub struct Tensions {
    /// Empty at a singular pose.
    pub tension: Vec<f64>,
    /// The tensions lie in [f_min, f_max].
    pub within_bounds: bool,
    /// Every tension ≥ 0 (else some cable would have to push: outside the workspace).
    pub taut: bool,
    /// (h(ν) − ν·w)/inertia over the facets: how much more acceleration, in any direction,
    /// the cables could give at this instant (negative: the wrench is outside the zonotope of
    /// [f_min, f_max]), m/s²; NaN at a singular pose.
    pub accel_margin: f64,
    pub found: Option<Found>,
}

impl Tensions {
    /// At a singular pose: no tensions.
    pub const NONE: Tensions = Tensions {
        tension: Vec::new(),
        within_bounds: false,
        taut: false,
        accel_margin: f64::NAN,
        found: None,
    };
}

impl CableDynamics {
    pub fn new(plan: &TrajPlan) -> CableDynamics {
        let cfg = &plan.cfg;
        CableDynamics {
            dy: plan.dynamics(),
            anchors: cfg.anchors(),
            leg: cfg.cables.has_leg(),
            rigid: cfg.cables.rigid(),
            fmin: cfg.requirements.fmin,
            fmax: cfg.requirements.fmax.unwrap_or(f64::INFINITY),
            last: RefCell::new(None),
        }
    }

    /// The inertia coefficient: m + m_r/l with the leg (eq. 42), m without.
    pub fn inertia(&self) -> f64 {
        if self.leg {
            self.dy.inertia()
        } else {
            self.dy.mech.mass
        }
    }

    /// The force the cables must supply at `q` for acceleration `qdd`: eq. (42)'s with the
    /// leg, m q̈ − m g e_z without. N.
    pub fn cable_force(&self, q: &Vec3, qdd: &Vec3) -> Vec3 {
        if self.leg {
            self.dy.cable_force(q, qdd)
        } else {
            (qdd - Vec3::new(0.0, 0.0, self.dy.mech.gravity)) * self.dy.mech.mass
        }
    }

    /// Inverse dynamics: the least-norm tensions for the state (see the module docs).
    pub fn tensions(&self, s: &State) -> Tensions {
        match &self.rigid {
            None => {
                let Some(u) = cable_units(&self.anchors, &s.p) else {
                    return Tensions::NONE;
                };
                let w = self.cable_force(&s.p, &s.a);
                let e = hyperplane_shifting(&u, &w, self.inertia(), self.fmin, self.fmax);
                if e.singular {
                    return Tensions::NONE;
                }
                // Taut cables at all: the wrench inside the cone of the cables (the zonotope
                // of [0, ∞)), exactly by hyperplane shifting.
                let taut =
                    || hyperplane_shifting(&u, &w, self.inertia(), 0.0, f64::INFINITY).accel_max;
                self.distribute(&u, &w, e.accel_max, taut)
            }
            Some(rigid) => {
                let rot = s.o.orientation().matrix();
                let Some(wr) = unit_wrenches(&self.anchors, rigid, &s.p, &rot) else {
                    return Tensions::NONE;
                };
                let need = self.newton_euler(rigid, &rot, s);
                let e = spatial_shifting(&wr, &need, self.fmin, self.fmax);
                if e.singular {
                    return Tensions::NONE;
                }
                let u: Vec<Wrench6> = wr.iter().map(|w| Wrench6::from(*w)).collect();
                let c = need.rest;
                let scaled = Wrench6::from([
                    c[0],
                    c[1],
                    c[2],
                    c[3] / need.scale,
                    c[4] / need.scale,
                    c[5] / need.scale,
                ]);
                self.distribute(&u, &scaled, e.accel, || e.rest)
            }
        }
    }

    /// The wrench a rigid platform's cables must make at state `s` (Newton–Euler about the
    /// platform origin, at rotation `rot`), as the [`Need`] whose rest wrench it is:
    /// F = m (a_c − g e_z) with the centre of mass's acceleration a_c = a + α × r + ω × (ω × r),
    /// M = I_w α + ω × I_w ω + r × F (r = R com, I_w = R I Rᵀ; docs/MODEL.md §11).
    pub fn newton_euler(&self, rigid: &Rigid, rot: &nalgebra::Matrix3<f64>, s: &State) -> Need {
        let mech = &self.dy.mech;
        let need = Need::at(rigid, rot, mech.mass, mech.gravity, 0.0);
        let (omega, alpha) = (s.o.angular_velocity(), s.o.angular_acceleration());
        let r = need.com;
        let a_c = s.a + alpha.cross(&r) + omega.cross(&omega.cross(&r));
        let f = (a_c - Vec3::new(0.0, 0.0, mech.gravity)) * mech.mass;
        let m = need.inertia * alpha + omega.cross(&(need.inertia * omega)) + r.cross(&f);
        Need {
            rest: [f.x, f.y, f.z, m.x, m.y, m.z],
            ..need
        }
    }

    /// The least-norm tensions making `w` with the cables' (scaled) unit wrenches `u`, given
    /// how far inside the box's zonotope `w` lies (`margin`, by hyperplane shifting) and, when
    /// asked, how far inside the cables' cone (`taut`).
    fn distribute<const D: usize>(
        &self,
        u: &[SVector<f64, D>],
        w: &SVector<f64, D>,
        margin: f64,
        taut: impl Fn() -> f64,
    ) -> Tensions {
        let guess = self.last.borrow().clone();
        let solve = |lo: f64, hi: f64| {
            let d = least_norm(u, w, lo, hi, guess.as_deref())?;
            *self.last.borrow_mut() = Some(d.bounds.clone());
            Some(d)
        };
        let found = |d: Distribution, within_bounds: bool| Tensions {
            tension: d.tension,
            within_bounds,
            taut: true,
            accel_margin: margin,
            found: Some(d.found),
        };
        if margin >= 0.0 {
            if let Some(d) = solve(self.fmin, self.fmax) {
                return found(d, true);
            }
        }
        if taut() >= 0.0 {
            if let Some(d) = solve(0.0, f64::INFINITY) {
                return found(d, false);
            }
        }
        // Some cable would have to push: the least-norm tensions without bounds.
        match least_norm_unbounded(u, w) {
            Some(tension) => Tensions {
                tension,
                within_bounds: false,
                taut: false,
                accel_margin: margin,
                found: Some(Found::Unbounded),
            },
            None => Tensions::NONE,
        }
    }

    /// Forward dynamics: the acceleration ([`Coords`]) of the platform at configuration `q`
    /// moving at `v` under tensions `t` (NaN without them). A point mass:
    /// q̈ = [U(q) T − k (1 − l/|q|) q (with the leg) + weight · g e_z] / inertia. A rigid
    /// platform: Newton–Euler solved for the accelerations, α = I_w⁻¹ (M − r × F − ω × I_w ω)
    /// about the centre of mass and a = F/m + g e_z − α × r − ω × (ω × r), then the angles'
    /// accelerations that make α ([`Attitude::rates_for`]).
    pub fn acceleration(&self, q: &Coords, v: &Coords, t: &[f64]) -> Coords {
        let nan = Coords::repeat(f64::NAN);
        let p: Vec3 = q.fixed_rows::<3>(0).into();
        let Some(rigid) = &self.rigid else {
            let Some(u) = cable_units(&self.anchors, &p) else {
                return nan;
            };
            if t.len() != u.len() {
                return nan;
            }
            let ut: Vec3 = u.iter().zip(t).map(|(uk, tk)| uk * *tk).sum();
            let (spring, weight) = if self.leg {
                (self.dy.spring_term(&p), self.dy.weight_mass())
            } else {
                (Vec3::zeros(), self.dy.mech.mass)
            };
            let a =
                (ut - spring + Vec3::new(0.0, 0.0, weight * self.dy.mech.gravity)) / self.inertia();
            return Coords::new(a.x, a.y, a.z, 0.0, 0.0, 0.0);
        };
        let o = Attitude {
            rpy: q.fixed_rows::<3>(3).into(),
            rate: v.fixed_rows::<3>(3).into(),
            accel: Vec3::zeros(),
        };
        let rot = o.orientation().matrix();
        let Some(wr) = unit_wrenches(&self.anchors, rigid, &p, &rot) else {
            return nan;
        };
        if t.len() != wr.len() {
            return nan;
        }
        let scale = rigid.length_scale();
        let (mut f, mut m) = (Vec3::zeros(), Vec3::zeros());
        for (w, tk) in wr.iter().zip(t) {
            f += Vec3::new(w[0], w[1], w[2]) * *tk;
            m += Vec3::new(w[3], w[4], w[5]) * (*tk * scale);
        }
        let mech = &self.dy.mech;
        let need = Need::at(rigid, &rot, mech.mass, mech.gravity, 0.0);
        let (r, iw) = (need.com, need.inertia);
        let omega = o.angular_velocity();
        let Some(alpha) = iw
            .lu()
            .solve(&(m - r.cross(&f) - omega.cross(&(iw * omega))))
        else {
            return nan;
        };
        let a = f / mech.mass + Vec3::new(0.0, 0.0, mech.gravity)
            - alpha.cross(&r)
            - omega.cross(&omega.cross(&r));
        let Some((_, angles)) = o.rates_for(&omega, &alpha) else {
            return nan;
        };
        Coords::new(a.x, a.y, a.z, angles.x, angles.y, angles.z)
    }
}

/// One sample of a general robot's trajectory.
#[derive(Clone, Debug)]
pub struct CableSample {
    pub s: State,
    pub length: Vec<f64>,
    pub rate: Vec<f64>,
    pub t: Tensions,
    /// The leg's length and spring force, with a leg.
    pub leg: Option<(f64, f64)>,
    pub in_workspace: bool,
    /// The forward check's position, and a rigid platform's roll, pitch, yaw (degrees).
    pub fd: Vec3,
    pub fd_rpy: Vec3,
}

impl CableSample {
    pub fn least_tension(&self) -> f64 {
        self.t.tension.iter().copied().fold(f64::NAN, f64::min)
    }
    pub fn largest_tension(&self) -> f64 {
        self.t.tension.iter().copied().fold(f64::NAN, f64::max)
    }
}

/// Inverse dynamics and kinematics at one state.
pub fn inverse_sample(cd: &CableDynamics, s: State) -> CableSample {
    // Where each cable holds the platform (p + R b_i) and how fast that point moves
    // (v + ω × R b_i); the point itself for a point mass.
    let held: Vec<(Vec3, Vec3)> = match &cd.rigid {
        None => vec![(s.p, s.v); cd.anchors.len()],
        Some(r) => {
            let (rot, omega) = (s.o.orientation().matrix(), s.o.angular_velocity());
            r.attach
                .iter()
                .map(|b| {
                    let rb = rot * b;
                    (s.p + rb, s.v + omega.cross(&rb))
                })
                .collect()
        }
    };
    let d: Vec<Vec3> = cd.anchors.iter().zip(&held).map(|(a, h)| a - h.0).collect();
    let length: Vec<f64> = d.iter().map(|di| di.norm()).collect();
    // dρ/dt = −u·v (the cable shortens as its end moves towards its anchor).
    let rate = d
        .iter()
        .zip(&length)
        .zip(&held)
        .map(|((di, l), h)| -(di / *l).dot(&h.1))
        .collect();
    let t = cd.tensions(&s);
    let mech = &cd.dy.mech;
    let leg = cd.leg.then(|| {
        let l = s.p.norm();
        (l, crate::physics::spring_force(mech, &cd.dy.design, l))
    });
    let leg_ok = leg.is_none_or(|(l, _)| {
        in_spring_range(mech, &cd.dy.design, l) && within_swing(mech, &s.p, l)
    });
    CableSample {
        in_workspace: leg_ok && t.taut,
        s,
        length,
        rate,
        t,
        leg,
        fd: Vec3::repeat(f64::NAN),
        fd_rpy: Vec3::repeat(f64::NAN),
    }
}

fn cable_jumps(cd: &CableDynamics, path: &dyn Path) -> Vec<Jump> {
    super::breakpoint_jumps(path)
        .into_iter()
        .map(|(b, before, after)| {
            let (dv, da) = (after.v - before.v, after.a - before.a);
            let dw = after.o.angular_velocity() - before.o.angular_velocity();
            let (t0, t1) = (cd.tensions(&before).tension, cd.tensions(&after).tension);
            let tension_jump: Vec<f64> = if t0.len() == t1.len() {
                t1.iter().zip(&t0).map(|(a, b)| a - b).collect()
            } else {
                Vec::new()
            };
            let worst = tension_jump.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            let (moving, turning) = (dv.norm() >= 1e-9, dw.norm() >= 1e-9);
            let meaning = if moving || turning {
                let turn = match turning {
                    true => format!(" and an angular velocity jump of {:.4} rad/s", dw.norm()),
                    false => String::new(),
                };
                format!(
                    "a velocity jump of {:.4} m/s{turn} needs an impulse of {:.4} N·s: \
                        unbounded tension for an instant",
                    dv.norm(),
                    dv.norm() * cd.inertia()
                )
            } else {
                format!(
                    "an acceleration jump of {:.3} m/s² changes the least-norm \
                        tensions by up \
                        to {worst:.3} N instantly",
                    da.norm()
                )
            };
            Jump {
                t: b,
                at: after.p.into(),
                accel_jump: da.into(),
                accel_jump_norm: da.norm(),
                tension_jump,
                velocity_jump: (moving || turning).then(|| dv.into()),
                velocity_jump_norm: (moving || turning).then(|| dv.norm()),
                angular_velocity_jump: turning.then(|| dw.into()),
                impulse: (moving || turning).then(|| dv.norm() * cd.inertia()),
                group_impulses: None,
                meaning,
            }
        })
        .collect()
}

fn limits(plan: &TrajPlan, samples: &[CableSample]) -> Limits {
    let (cfg, req) = (&plan.cfg, &plan.cfg.requirements);
    // NaN margins (a singular pose, no leg) are left out.
    let worst = |f: &dyn Fn(&CableSample) -> f64| {
        least_margin(
            samples
                .iter()
                .map(|x| (f(x), x.s.t))
                .filter(|(v, _)| !v.is_nan()),
        )
    };
    let violation = |x: &CableSample| -> Option<String> {
        if x.t.tension.is_empty() {
            return Some("singular pose (on an anchor, or every cable in one plane)".into());
        }
        if !x.t.taut {
            return Some(format!(
                "a cable would have to push (least-norm tensions {:.3}..{:.3} N; \
                    the wrench \
                    lies {:.4} m/s² outside the cables' reach in [f_min, f_max])",
                x.least_tension(),
                x.largest_tension(),
                -x.t.accel_margin
            ));
        }
        if !x.in_workspace {
            let (l, _) = x.leg.unwrap_or_default();
            return Some(format!(
                "outside the leg's limits (leg {l:.4} m: spring range or swing)"
            ));
        }
        (!x.t.within_bounds).then(|| {
            format!(
                "no tensions in [f_min, f_max] make the required wrench (accel \
                    margin {:.4} \
                    m/s²); least-norm tensions ≥ 0 span {:.3}..{:.3} N",
                x.t.accel_margin,
                x.least_tension(),
                x.largest_tension()
            )
        })
    };
    let first = samples.iter().find_map(|x| {
        violation(x).map(|what| Violation {
            t: x.s.t,
            at: x.s.p.into(),
            what,
        })
    });
    let (mech, design) = (&cfg.mechanism, &cfg.design);
    let leg = cfg.cables.has_leg();
    let leg_len = |x: &CableSample| x.leg.map_or(f64::NAN, |(l, _)| l);
    Limits {
        first_violation: first,
        worst_accel_margin: worst(&|x| x.t.accel_margin),
        worst_margin_fmin: worst(&|x| x.least_tension() - req.fmin),
        worst_margin_fmax: req.fmax.and_then(|f| worst(&|x| f - x.largest_tension())),
        worst_margin_leg_min: leg
            .then(|| worst(&|x| leg_len(x) - design.leg_min(mech)))
            .flatten(),
        worst_margin_leg_max: leg
            .then(|| worst(&|x| design.leg_max(mech) - leg_len(x)))
            .flatten(),
        worst_margin_swing_deg: leg
            .then(|| worst(&|x| swing_margin_deg(mech, &x.s.p, leg_len(x))))
            .flatten(),
        samples_outside_workspace: samples.iter().filter(|x| !x.in_workspace).count(),
        samples_outside_bounds: Some(
            samples
                .iter()
                .filter(|x| x.in_workspace && !x.t.within_bounds)
                .count(),
        ),
    }
}

/// The samples (inverse dynamics, the forward check filled in), the jumps and the
/// forward-check stretches of a general robot.
pub fn simulate(plan: &TrajPlan) -> TrajData<CableSample, Jump> {
    super::simulate_model(&CableDynamics::new(plan), plan)
}

impl super::TrajModel for CableDynamics {
    type Sample = CableSample;
    type Jump = Jump;
    fn inverse_sample(&self, s: State) -> CableSample {
        inverse_sample(self, s)
    }
    fn jumps(&self, path: &dyn crate::workspace::path::Path) -> Vec<Jump> {
        cable_jumps(self, path)
    }
    fn velocity_jump_at(j: &Jump) -> Option<f64> {
        j.velocity_jump.map(|_| j.t)
    }
    fn acceleration(&self, s: &State, q: &Coords, v: &Coords) -> Coords {
        CableDynamics::acceleration(self, q, v, &self.tensions(s).tension)
    }
    fn rotates(&self) -> bool {
        self.rigid.is_some()
    }
    fn state(x: &CableSample) -> State {
        x.s
    }
    fn set_forward(x: &mut CableSample, q: Coords) {
        x.fd = q.fixed_rows::<3>(0).into();
        x.fd_rpy = q.fixed_rows::<3>(3).into();
    }
}

/// One sample's `traj.csv` values in [`header`] order (flags as 0 or 1) for the robot of
/// `cfg`.
pub fn row_values(x: &CableSample, cfg: &crate::model::Config) -> Vec<f64> {
    let (n, rigid) = (cfg.cables.cables.len(), cfg.cables.is_spatial());
    let req = &cfg.requirements;
    let s = &x.s;
    let mut f: Vec<f64> = vec![s.t];
    let turning = [s.o.rpy, s.o.angular_velocity(), s.o.angular_acceleration()];
    for (k, v) in [s.p, s.v, s.a].into_iter().enumerate() {
        f.extend([v.x, v.y, v.z]);
        if rigid {
            f.extend(turning[k].iter());
        }
    }
    f.extend(&x.length);
    f.extend(&x.rate);
    if x.t.tension.is_empty() {
        f.extend(std::iter::repeat_n(f64::NAN, n));
    } else {
        f.extend(&x.t.tension);
    }
    if let Some((l, force)) = x.leg {
        f.extend([l, force]);
    }
    f.extend([
        x.least_tension() - req.fmin,
        req.fmax.map_or(f64::NAN, |m| m - x.largest_tension()),
        x.t.accel_margin,
        f64::from(u8::from(x.t.within_bounds)),
        f64::from(u8::from(x.in_workspace)),
        x.fd.x,
        x.fd.y,
        x.fd.z,
    ]);
    if rigid {
        f.extend(x.fd_rpy.iter());
    }
    f.push((x.fd - s.p).norm());
    if rigid {
        f.push(super::rotation_error_deg(&x.fd_rpy, &s.o.rpy));
    }
    f
}

/// The path drawn over a slice of the robot's feasibility categories: x–z at y = `at` or
/// x–y at z = `at`, over the box of the path and the anchors.
fn path_projection(
    be: &mut dyn Backend,
    plan: &TrajPlan,
    samples: &[CableSample],
    xz: bool,
    at: f64,
    out: &std::path::Path,
) -> Result<()> {
    let cfg = &plan.cfg;
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    for p in samples.iter().map(|x| x.s.p).chain(cfg.anchors()) {
        for a in 0..3 {
            lo[a] = lo[a].min(p[a]);
            hi[a] = hi[a].max(p[a]);
        }
    }
    for a in 0..3 {
        let pad = 0.05 * (hi[a] - lo[a]).max(0.2);
        (lo[a], hi[a]) = (lo[a] - pad, hi[a] + pad);
    }
    let slice = super::write::PathSlice { lo, hi, xz, at };
    let points = slice.points();
    let anchors = cfg.anchors();
    let job = crate::backend::CableJob::of(cfg, &anchors, &points);
    // A rigid platform's slice at the orientation it holds mid-path.
    let rigid = cfg.cables.rigid();
    let mid = [samples[samples.len() / 2].s.o.orientation()];
    let job = match &rigid {
        Some(r) => job.rigid(r, crate::backend::Orientations::Every(&mid)),
        None => job,
    };
    let evals = be.evaluate_cables(&job)?;
    let view = super::write::PathView {
        title: format!(
            "path over the {} slice at {} = {:.3} m ({} cables, a = {}{})",
            if xz { "x–z" } else { "x–y" },
            if xz { "y" } else { "z" },
            at,
            anchors.len(),
            cfg.requirements.accel,
            match rigid {
                Some(_) => {
                    let [r, p, y] = mid[0].rpy_deg;
                    format!(", 6-DOF at roll, pitch, yaw = {r:.1}°, {p:.1}°, {y:.1}°")
                }
                None => String::new(),
            }
        ),
        slice,
        values: evals.iter().map(|e| e.category().raster_value()).collect(),
        track: samples.iter().map(|x| x.s.p).collect(),
        ok: samples
            .iter()
            .map(|x| x.in_workspace && x.t.within_bounds)
            .collect(),
        markers: (anchors.iter().enumerate())
            .map(|(i, a)| (*a, format!("A{}", i + 1)))
            .collect(),
        markers_label: "anchors (projected)".into(),
        background: format!(
            "categories at a = {} in every direction",
            cfg.requirements.accel
        ),
    };
    super::write::save_path_view(view, out)
}

/// `traj.csv`, the tension and length plots and the two path projections.
fn write_series(
    plan: &TrajPlan,
    samples: &[CableSample],
    jumps: &[Jump],
    be: &mut dyn Backend,
    out: &OutputDir,
) -> Result<()> {
    let cfg = &plan.cfg;
    let n = cfg.anchors().len();
    let rows = samples.iter().map(|x| row_values(x, cfg));
    super::write::write_table(out, &header(cfg), rows)?;
    let time = |x: &CableSample| x.s.t;
    super::write::write_plots(
        plan,
        out,
        jumps.iter().map(|j| (j.t, j.velocity_jump.is_some())),
        super::write::Curves {
            title: format!(
                "cable tensions along the {} path (least 2-norm in [f_min, f_max], \
                    {n} cables)",
                plan.path.name()
            ),
            y_label: "cable tension T_i (N)".into(),
            series: super::write::curves(
                samples,
                time,
                n,
                |i| format!("T{}", i + 1),
                |x, i| x.t.tension.get(i).copied().unwrap_or(f64::NAN),
            ),
            bounds: true,
        },
        super::write::Curves {
            title: format!("cable lengths along the {} path", plan.path.name()),
            y_label: "cable length (m)".into(),
            series: super::write::curves(
                samples,
                time,
                n,
                |i| format!("cable {}", i + 1),
                |x, i| x.length[i],
            ),
            bounds: false,
        },
    )?;
    let mid = samples[samples.len() / 2].s.p;
    path_projection(be, plan, samples, true, mid.y, &out.file("path_xz.png"))?;
    path_projection(be, plan, samples, false, mid.z, &out.file("path_xy.png"))
}

/// A general robot's trajectory written into `out` (staged: all or nothing), its slices
/// evaluated on `be`.
pub fn run_on(plan: &TrajPlan, be: &mut dyn Backend, out: OutputDir) -> Result<TrajSummary> {
    let TrajData {
        samples,
        jumps,
        velocity_jumps: vjumps,
        stretches,
    } = simulate(plan);
    write_series(plan, &samples, &jumps, be, &out)?;
    let cfg = &plan.cfg;
    let mut found = FoundCounts::default();
    for x in &samples {
        match x.t.found {
            Some(Found::ActiveSet) => found.previous_active_set += 1,
            Some(Found::Polished) => found.qp_polished += 1,
            Some(Found::InteriorPoint) => found.qp_unpolished += 1,
            Some(Found::Unbounded) => found.unbounded += 1,
            None => found.none += 1,
        }
    }
    let at_time = |(value, t): (f64, f64)| AtTime { value, t };
    let extreme = |f: fn(&CableSample) -> f64, most: bool| {
        let it = samples
            .iter()
            .map(|x| (f(x), x.s.t))
            .filter(|(v, _)| !v.is_nan());
        if most {
            it.max_by(|a, b| a.0.total_cmp(&b.0)).map(at_time)
        } else {
            it.min_by(|a, b| a.0.total_cmp(&b.0)).map(at_time)
        }
    };
    let n = cfg.anchors().len();
    let summary = TrajSummary {
        command: "traj".into(),
        schema: crate::schema::TRAJ.into(),
        wsmap_version: env!("CARGO_PKG_VERSION").into(),
        threads: rayon::current_num_threads(),
        model: match cfg.cables.is_spatial() {
            true => format!(
                "cable robot with a rigid platform (6-DOF): {n} cables, \
                    Newton–Euler with the \
                    platform's inertia about its centre of mass (docs/MODEL.md §11)"
            ),
            false => format!(
                "general translational cable robot: {n} cables{} (docs/MODEL.md §10)",
                if cfg.cables.has_leg() {
                    " and the spring leg (eq. 42)"
                } else {
                    ", no leg"
                }
            ),
        },
        tension_method: "least 2-norm tensions with U T = the required wrench and f_min ≤ T ≤ \
            f_max (a strictly convex QP: unique, continuous along the path), \
            by the previous \
            sample's active set or clarabel's interior point, polished to U T \
            = w on its active \
            set; where no tensions in [f_min, f_max] exist, the least 2-norm \
            tensions ≥ 0 \
            (within_bounds = 0); where none ≥ 0 exist, the least 2-norm \
            tensions without \
            bounds, some negative (a cable would push: outside the workspace)"
            .into(),
        inputs: TrajInputs::of(plan),
        samples: samples.len(),
        backend: TrajBackends {
            dynamics: "f64 CPU reference (per sample)".into(),
            workspace_slices: be.info(),
        },
        tensions_found: Some(found),
        limits: limits(plan, &samples),
        peak_tension: extreme(CableSample::largest_tension, true),
        least_tension: extreme(CableSample::least_tension, false),
        forward_dynamics: ForwardCheck::new(
            match cfg.cables.is_spatial() {
                true => {
                    "classical RK4 in position and roll, pitch, yaw, fixed step ≤ fd_dt, \
                    steps aligned with samples and breakpoints; tensions re-solved at \
                        every stage"
                }
                false => {
                    "classical RK4, fixed step ≤ fd_dt, steps aligned with samples and \
                    breakpoints; tensions re-solved at every stage"
                }
            },
            stretches,
            vjumps,
        ),
        jumps,
        waypoint_lengths: None,
        files: super::write::FILES.map(String::from).to_vec(),
    };
    super::write::finish(plan, out, &summary, &format!(" ({n} cables)"))?;
    Ok(summary)
}
