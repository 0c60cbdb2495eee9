//! A translating platform's pose at one free length L_s as lines in the stiffness k: at p the
//! rest wrench is c = −k F p̂ − m g e_z (F = L_s + S − |p|), so each facet's capability
//! (h(ν) − ν·c)/m is a line α + β k ([`capability_lines`]), and every candidate k of that L_s
//! is judged from the same lines (docs/MODEL.md §10.5). The CPU twin of
//! `shaders/cable_lines.wgsl` + `shaders/cable_reduce.wgsl`.

use super::cables::{cable_units, capability_lines};
use super::{in_spring_range, within_swing, Vec3};
use crate::model::{Design, Mechanism, Requirements};

/// What one task point gives at one candidate (as `GeneralEval`, without the facet).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PointEval {
    pub accel_max: f64,
    pub reachable: bool,
    pub feasible: bool,
}

/// Lines (α, β) in k: the capability (α + β k)/m of one facet each.
pub type Lines = Vec<(f64, f64)>;

/// One task point at one L_s as lines in k: the capability with [f_min, f_max] and with
/// [0, ∞) (reachability), and whether the leg's limits hold there.
#[derive(Clone, Debug)]
pub struct PoseLines {
    pub leg_ok: bool,
    /// `None`: a singular pose.
    pub accel: Option<Lines>,
    pub rest: Option<Lines>,
    /// At and beyond the spring's free length the lines take the spring as free
    /// ([`spring_extension`](super::spring_extension)); the exact test's linear law
    /// F_k = k (L_s + S − |p|) there, as (accel, rest) lines, for [`PoseLines::at_k`].
    pub linear: Option<(Lines, Lines)>,
}

impl PoseLines {
    /// The lines of `p` for the robot of `anchors` with the leg at free length `ls`.
    pub fn at(
        (mech, req): (&Mechanism, &Requirements),
        anchors: &[Vec3],
        ls: f64,
        p: &Vec3,
    ) -> PoseLines {
        let design = Design { k: 1.0, ls };
        let len = p.norm();
        let leg_ok = in_spring_range(mech, &design, len) && within_swing(mech, p, len);
        let Some(u) = cable_units(anchors, p).filter(|_| len > super::LENGTH_EPS) else {
            return PoseLines {
                leg_ok,
                accel: None,
                rest: None,
                linear: None,
            };
        };
        let p_hat = p / len;
        // The spring's compression per unit k, zero where it is free to rounding (FREE_TOL).
        let compression = super::spring_extension(mech, ls, len);
        let fmax = req.fmax.unwrap_or(f64::INFINITY);
        let mg = (mech.mass, mech.gravity);
        let lines = |c: f64| {
            (
                capability_lines(&u, &p_hat, c, mg, req.fmin, fmax),
                // Reachable: every cable taut at rest, no upper limit (docs/MODEL.md §3).
                capability_lines(&u, &p_hat, c, mg, 0.0, f64::INFINITY),
            )
        };
        let (accel, rest) = lines(compression);
        let free = ls + mech.rod_length - len;
        let linear = (free != compression).then(|| {
            let (a, r) = lines(free);
            (a.unwrap_or_default(), r.unwrap_or_default())
        });
        PoseLines {
            leg_ok,
            accel,
            rest,
            linear,
        }
    }

    /// What the point is at stiffness `k`: the least of its capability lines (+∞ without one:
    /// no f_max bounds it), reachable where its rest lines are all > 0 inside the leg's
    /// limits, feasible where moreover the capability reaches `accel` (NaN and neither for a
    /// singular pose). The brute force's evaluation of one candidate from the pose's lines:
    /// equal to [`evaluate_general`](super::cables::evaluate_general) at that k to
    /// rounding (its facets' distances, regrouped as lines in k; with its linear spring law
    /// beyond the free length).
    pub fn at_k(&self, k: f64, mass: f64, accel: f64) -> PointEval {
        let least = |lines: &[(f64, f64)]| {
            lines
                .iter()
                .map(|&(al, be)| (al + be * k) / mass)
                .fold(f64::INFINITY, f64::min)
        };
        let (Some(acc), Some(rest)) = (&self.accel, &self.rest) else {
            return PointEval {
                accel_max: f64::NAN,
                reachable: false,
                feasible: false,
            };
        };
        let (acc, rest) = match &self.linear {
            Some((a, r)) => (a, r),
            None => (acc, rest),
        };
        let accel_max = least(acc);
        let reachable = self.leg_ok && least(rest) > 0.0;
        PointEval {
            accel_max,
            reachable,
            feasible: reachable && accel_max >= accel,
        }
    }

    /// The closed interval of k where the point is reachable: inside the leg's limits, every
    /// rest line ≥ 0 (the test itself is strict; its end is a single k). None: no k.
    pub fn reach_interval(&self) -> Option<(f64, f64)> {
        if !self.leg_ok {
            return None;
        }
        interval_of(self.rest.as_deref()?, 0.0)
    }

    /// The closed interval of k ≥ 0 where the point is feasible: reachable and every accel
    /// line ≥ m a. None: no k.
    pub fn k_interval(&self, mass: f64, accel: f64) -> Option<(f64, f64)> {
        let (r0, r1) = self.reach_interval()?;
        let (f0, f1) = interval_of(self.accel.as_deref()?, mass * accel)?;
        let (lo, hi) = (r0.max(f0).max(0.0), r1.min(f1));
        (lo <= hi).then_some((lo, hi))
    }
}

/// The k interval where every line a + b k (shifted by `shift`) is ≥ 0 (None: empty).
fn interval_of(lines: &[(f64, f64)], shift: f64) -> Option<(f64, f64)> {
    let (mut lo, mut hi) = (f64::NEG_INFINITY, f64::INFINITY);
    for &(al, be) in lines {
        let al = al - shift;
        if be > 0.0 {
            lo = lo.max(-al / be);
        } else if be < 0.0 {
            hi = hi.min(-al / be);
        } else if al < 0.0 {
            return None;
        }
    }
    (lo <= hi).then_some((lo, hi))
}
