//! Where a trajectory's tensions jump: at the path's breakpoints (a discontinuous
//! acceleration) and where a group goes slack or past f_max ([`jumps`]).

use super::*;

/// A discontinuity of the path at a breakpoint (from rest before the start, to rest after
/// the end) and what it asks of the cables — for every robot.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Jump {
    pub t: f64,
    pub at: [f64; 3],
    pub accel_jump: [f64; 3],
    pub accel_jump_norm: f64,
    /// How the tensions change across it, N: the three groups' (the square case's unique
    /// tensions), or a cable robot's least-norm ones (empty where either side has none).
    pub tension_jump: Vec<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub velocity_jump: Option<[f64; 3]>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub velocity_jump_norm: Option<f64>,
    /// A rigid platform's angular velocity jump (base frame), rad/s.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub angular_velocity_jump: Option<[f64; 3]>,
    /// N·s, of the whole platform (its linear impulse) and, for the three groups, per group
    /// (a cable robot's split among its cables is not unique).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub impulse: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub group_impulses: Option<[f64; 3]>,
    pub meaning: String,
}

/// One smooth stretch of the forward-dynamics check.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Stretch {
    pub t0: f64,
    pub t1: f64,
    pub max_error_m: f64,
    /// A rigid platform's largest orientation error, degrees.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_angle_error_deg: Option<f64>,
    pub within_tolerance: bool,
}

/// The states on both sides of every breakpoint where the path jumps in velocity or
/// acceleration (from rest before the start, to rest after the end): (t, before, after).
pub fn breakpoint_jumps(path: &dyn Path) -> Vec<(f64, State, State)> {
    let (t0, t1) = path.span();
    let mut out = Vec::new();
    for b in path.breakpoints() {
        let after = if b >= t1 {
            let end = path.state_before(b);
            State {
                v: Vec3::zeros(),
                a: Vec3::zeros(),
                o: end.o.at_rest(),
                ..end
            }
        } else {
            path.state(b)
        };
        let before = if b <= t0 {
            State {
                v: Vec3::zeros(),
                a: Vec3::zeros(),
                o: after.o.at_rest(),
                ..after
            }
        } else {
            path.state_before(b)
        };
        let still = |a: Vec3, b: Vec3| (a - b).norm() < 1e-9;
        if still(after.v, before.v)
            && still(after.a, before.a)
            && still(after.o.rate, before.o.rate)
            && still(after.o.accel, before.o.accel)
        {
            continue;
        }
        out.push((b, before, after));
    }
    out
}

/// Jumps at the breakpoints (from rest before the start, to rest after the end).
pub fn jumps(dy: &Dynamics, path: &dyn Path) -> Vec<Jump> {
    let mut out = Vec::new();
    for (b, before, after) in breakpoint_jumps(path) {
        let (dv, da) = (after.v - before.v, after.a - before.a);
        let (_, geom) = dy.inverse(&after.p, &after.a);
        let w = |f: Vec3| [geom.w[0].dot(&f), geom.w[1].dot(&f), geom.w[2].dot(&f)];
        let mut j = Jump {
            t: b,
            at: [after.p.x, after.p.y, after.p.z],
            accel_jump: [da.x, da.y, da.z],
            accel_jump_norm: da.norm(),
            tension_jump: w(da * dy.inertia()).to_vec(),
            velocity_jump: None,
            velocity_jump_norm: None,
            angular_velocity_jump: None,
            impulse: None,
            group_impulses: None,
            meaning: String::new(),
        };
        if dv.norm() >= 1e-9 {
            let imp = w(dv * dy.inertia());
            j.velocity_jump = Some([dv.x, dv.y, dv.z]);
            j.velocity_jump_norm = Some(dv.norm());
            j.impulse = Some(dv.norm() * dy.inertia());
            j.group_impulses = Some(imp);
            let worst = imp.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            j.meaning = format!(
                "a velocity jump of {:.4} m/s needs an impulse of {:.4} N·s (groups: {:.4}, \
                    {:.4}, {:.4} N·s): unbounded tension for an instant; spread over 10 ms it \
                    still needs about {:.0} N extra in the worst group",
                dv.norm(),
                dv.norm() * dy.inertia(),
                imp[0],
                imp[1],
                imp[2],
                worst / 0.01
            );
        } else {
            let tj = w(da * dy.inertia());
            j.meaning = format!(
                "an acceleration jump of {:.3} m/s² makes the group tensions \
                jump by {:.3}, {:.3}, {:.3} N instantly",
                da.norm(),
                tj[0],
                tj[1],
                tj[2]
            );
        }
        out.push(j);
    }
    out
}
