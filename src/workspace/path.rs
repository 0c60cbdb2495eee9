//! Trajectories: the paper's eq. (44), waypoint paths timed by a quintic (minimum-jerk) law
//! such as the pick-and-place "door" path of Table 2, and sampled paths from CSV. Positions,
//! velocities and accelerations are analytic wherever the path is (no finite differences).
//! A rigid platform's path also turns it ([`Attitude`]: roll, pitch, yaw and their rates);
//! the paths that only translate keep it level.

pub use crate::physics::spatial::Attitude;
use crate::physics::Vec3;
use std::f64::consts::PI;

/// Position (m), velocity (m/s) and acceleration (m/s²) at time t (s), and the platform's
/// attitude (level on a path that only translates).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct State {
    pub t: f64,
    pub p: Vec3,
    pub v: Vec3,
    pub a: Vec3,
    pub o: Attitude,
}

/// A timed path.
pub trait Path {
    fn name(&self) -> String;
    /// [t_start, t_end], s.
    fn span(&self) -> (f64, f64);
    /// The state at `t`; at a segment boundary, the state of the segment that starts there
    /// (use [`Path::state_before`] for the one that ends there).
    fn state(&self, t: f64) -> State;
    /// The state at `t` as the segment ending at `t` leaves it.
    fn state_before(&self, t: f64) -> State {
        self.state(t)
    }
    /// Times where segments meet (where jumps may be), including both ends.
    fn breakpoints(&self) -> Vec<f64>;
    /// Whether the path gives the platform an orientation (roll, pitch, yaw).
    fn oriented(&self) -> bool {
        false
    }
}

/// The paper's eq. (44) (docs/MODEL.md §9): a rise from z = 0.95 to 0.8 m in 0.1 s, a dwell, a move
/// from x = 0 to 0.2 m in 0.1 s, a dwell, and a full circle of radius 0.2 m in 0.8 s that
/// starts at 5π/2 · 0.2 = 1.571 m/s from rest (a velocity jump at t = 0.6 s, as printed).
#[derive(Clone, Copy, Debug, Default)]
pub struct PaperPath;

impl PaperPath {
    const BREAKS: [f64; 6] = [0.0, 0.1, 0.3, 0.4, 0.6, 1.4];

    fn segment_state(seg: usize, t: f64) -> State {
        let z0 = 0.8;
        let (p, v, a) = match seg {
            0 => {
                let w = 10.0 * PI;
                let (s, c) = (w * t).sin_cos();
                (
                    Vec3::new(0.0, 0.0, 0.075 * c + 0.875),
                    Vec3::new(0.0, 0.0, -0.075 * w * s),
                    Vec3::new(0.0, 0.0, -0.075 * w * w * c),
                )
            }
            1 => (Vec3::new(0.0, 0.0, z0), Vec3::zeros(), Vec3::zeros()),
            2 => {
                let w = 10.0 * PI;
                let (s, c) = (w * (t - 0.2)).sin_cos();
                (
                    Vec3::new(0.1 * c + 0.1, 0.0, z0),
                    Vec3::new(-0.1 * w * s, 0.0, 0.0),
                    Vec3::new(-0.1 * w * w * c, 0.0, 0.0),
                )
            }
            3 => (Vec3::new(0.2, 0.0, z0), Vec3::zeros(), Vec3::zeros()),
            _ => {
                let w = 2.5 * PI;
                let (s, c) = (w * (t - 0.6)).sin_cos();
                (
                    Vec3::new(0.2 * c, 0.2 * s, z0),
                    Vec3::new(-0.2 * w * s, 0.2 * w * c, 0.0),
                    Vec3::new(-0.2 * w * w * c, -0.2 * w * w * s, 0.0),
                )
            }
        };
        State {
            t,
            p,
            v,
            a,
            o: Attitude::LEVEL,
        }
    }

    fn segment_at(t: f64) -> usize {
        Self::BREAKS[1..5].iter().filter(|&&b| t >= b).count()
    }
}

impl Path for PaperPath {
    fn name(&self) -> String {
        "paper".into()
    }
    fn span(&self) -> (f64, f64) {
        (0.0, 1.4)
    }
    fn state(&self, t: f64) -> State {
        Self::segment_state(Self::segment_at(t), t)
    }
    fn state_before(&self, t: f64) -> State {
        let seg = Self::segment_at(t);
        if seg > 0 && Self::BREAKS[seg] == t {
            Self::segment_state(seg - 1, t)
        } else {
            self.state(t)
        }
    }
    fn breakpoints(&self) -> Vec<f64> {
        Self::BREAKS.to_vec()
    }
}

/// Quintic (minimum-jerk) blend s(τ) = 10τ³ − 15τ⁴ + 6τ⁵ and its first two derivatives in τ:
/// rest to rest, zero acceleration at both ends.
pub fn quintic(tau: f64) -> (f64, f64, f64) {
    let t = tau.clamp(0.0, 1.0);
    let (t2, t3) = (t * t, t * t * t);
    (
        t3 * (10.0 - 15.0 * t + 6.0 * t2),
        30.0 * t2 * (1.0 - t).powi(2),
        60.0 * t * (1.0 - t) * (1.0 - 2.0 * t),
    )
}

/// Peak |ds/dτ| and |d²s/dτ²| of [`quintic`]: 15/8 and 10/√3.
pub const QUINTIC_PEAK_VEL: f64 = 1.875;
pub const QUINTIC_PEAK_ACC: f64 = 5.773_502_691_896_258;

/// Straight segments between waypoints, each timed by the quintic law (the platform stops at
/// every waypoint; velocity and acceleration are continuous everywhere). A rigid platform's
/// waypoints may carry an orientation: roll, pitch and yaw then move by the same law.
#[derive(Clone, Debug)]
pub struct Waypoints {
    pub name: String,
    pub points: Vec<Vec3>,
    /// Arrival time at each point (strictly increasing, first = start).
    pub times: Vec<f64>,
    /// Roll, pitch, yaw (degrees) at each point; `None`: level throughout.
    pub angles: Option<Vec<Vec3>>,
}

impl Waypoints {
    /// Times for a total `duration`, shared between segments in proportion to their lengths.
    pub fn with_duration(name: &str, points: Vec<Vec3>, duration: f64) -> Waypoints {
        let lens: Vec<f64> = points.windows(2).map(|w| (w[1] - w[0]).norm()).collect();
        let total: f64 = lens.iter().sum();
        let mut times = vec![0.0];
        for l in &lens {
            let dt = if total > 0.0 {
                duration * l / total
            } else {
                duration / lens.len() as f64
            };
            times.push(times.last().copied().unwrap_or(0.0) + dt);
        }
        Waypoints {
            name: name.into(),
            points,
            times,
            angles: None,
        }
    }

    /// Times from speed and acceleration limits: each segment of length L takes
    /// T = max(1.875 L / v_max, √(5.7735 L / a_max)) (the quintic's peaks).
    pub fn with_limits(name: &str, points: Vec<Vec3>, vmax: f64, amax: f64) -> Waypoints {
        let mut times = vec![0.0];
        for w in points.windows(2) {
            let l = (w[1] - w[0]).norm();
            let dt = (QUINTIC_PEAK_VEL * l / vmax).max((QUINTIC_PEAK_ACC * l / amax).sqrt());
            times.push(times.last().copied().unwrap_or(0.0) + dt.max(1e-9));
        }
        Waypoints {
            name: name.into(),
            points,
            times,
            angles: None,
        }
    }

    fn segment(&self, t: f64) -> usize {
        let n = self.points.len() - 1;
        (self.times[1..n].iter().filter(|&&b| t >= b).count()).min(n - 1)
    }
}

/// The pick-and-place path of the paper's Table 2, N0 … N6, m.
pub fn door_points() -> Vec<Vec3> {
    [
        (0.0, 0.0, 0.950),
        (0.0, 0.0, 0.875),
        (0.0, 0.0, 0.800),
        (0.1, 0.0, 0.800),
        (0.2, 0.0, 0.800),
        (0.2, 0.0, 0.875),
        (0.2, 0.0, 0.950),
    ]
    .iter()
    .map(|&(x, y, z)| Vec3::new(x, y, z))
    .collect()
}

impl Path for Waypoints {
    fn name(&self) -> String {
        self.name.clone()
    }
    fn span(&self) -> (f64, f64) {
        (self.times[0], *self.times.last().unwrap_or(&0.0))
    }
    fn state(&self, t: f64) -> State {
        let i = self.segment(t);
        let (t0, t1) = (self.times[i], self.times[i + 1]);
        let d = t1 - t0;
        let (s, ds, dds) = quintic((t - t0) / d);
        let delta = self.points[i + 1] - self.points[i];
        let o = match &self.angles {
            Some(r) => {
                let turn = r[i + 1] - r[i];
                Attitude {
                    rpy: r[i] + turn * s,
                    rate: turn * (ds / d),
                    accel: turn * (dds / (d * d)),
                }
            }
            None => Attitude::LEVEL,
        };
        State {
            t,
            p: self.points[i] + delta * s,
            v: delta * (ds / d),
            a: delta * (dds / (d * d)),
            o,
        }
    }
    fn breakpoints(&self) -> Vec<f64> {
        self.times.clone()
    }
    fn oriented(&self) -> bool {
        self.angles.is_some()
    }
}

/// Samples of every path at step `dt` from its start to its end (end included).
pub fn sample(path: &dyn Path, dt: f64) -> Vec<State> {
    let (t0, t1) = path.span();
    let n = ((t1 - t0) / dt).round().max(1.0) as usize;
    (0..=n)
        .map(|i| path.state(t0 + (t1 - t0) * i as f64 / n as f64))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paper_path_hits_its_printed_points_and_derivatives_are_consistent() {
        let p = PaperPath;
        assert!((p.state(0.0).p.z - 0.95).abs() < 1e-15);
        assert!((p.state(0.1).p.z - 0.8).abs() < 1e-12);
        assert!((p.state(0.4).p.x - 0.2).abs() < 1e-12);
        assert!((p.state(1.4).p - Vec3::new(0.2, 0.0, 0.8)).norm() < 1e-12);
        assert!(
            (p.state(0.6).v.norm() - 0.5 * PI).abs() < 1e-12,
            "circle starts at 1.571 m/s"
        );
        assert!(p.state_before(0.6).v.norm() == 0.0);
        // Central differences inside every segment.
        for t in [0.05, 0.2, 0.35, 0.5, 0.9, 1.3] {
            let h = 1e-6;
            let (a, b) = (p.state(t - h), p.state(t + h));
            assert!(((b.p - a.p) / (2.0 * h) - p.state(t).v).norm() < 1e-6);
            assert!(((b.v - a.v) / (2.0 * h) - p.state(t).a).norm() < 1e-4);
        }
    }

    #[test]
    fn quintic_waypoints_stop_at_each_point() {
        let w = Waypoints::with_duration("door", door_points(), 3.0);
        for (i, &t) in w.times.iter().enumerate() {
            let s = w.state(t);
            assert!((s.p - w.points[i]).norm() < 1e-12);
            assert!(s.v.norm() < 1e-12 && s.a.norm() < 1e-9);
        }
        let l = Waypoints::with_limits("door", door_points(), 0.5, 5.0);
        for t in (0..1000).map(|k| l.span().1 * k as f64 / 999.0) {
            let s = l.state(t);
            assert!(s.v.norm() <= 0.5 * (1.0 + 1e-9) && s.a.norm() <= 5.0 * (1.0 + 1e-6));
        }
    }
}
