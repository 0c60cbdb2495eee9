//! Why a task workspace fails: where, which cable group, in which acceleration direction, and
//! the physical reason where one applies. Worked in f64 at the failing positions, whatever
//! backend found them.

use crate::backend::reduce::NO_INDEX;
use crate::backend::CandidateReduction;
use crate::backend::Poses;
use crate::model::Config;
use crate::physics::*;
use serde::{Deserialize, Serialize};

/// One reason a task workspace is not feasible, with where it happens. The JSON form (in
/// `summary.json`) has `kind`, `at`, `reason` always and the other keys where they apply.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Finding {
    /// `unreachable task points`, `t_min below f_min` or `t_max above f_max`.
    pub kind: String,
    /// The (first or worst) position, m.
    pub at: [f64; 3],
    /// How many task points are unreachable, of how many (unreachable points only).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub count: Option<u64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub of: Option<u64>,
    /// The failing cable group (1-based), its tension, N, and the acceleration direction.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub group: Option<usize>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tension: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub direction: Option<[f64; 3]>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub spring_force: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub leg_length: Option<f64>,
    /// The explanation in words.
    pub reason: String,
}

impl Finding {
    /// The line printed on stderr.
    pub fn line(&self) -> String {
        format!(
            "task workspace infeasible: {} at ({:.4}, {:.4}, {:.4}): {}",
            self.kind, self.at[0], self.at[1], self.at[2], self.reason
        )
    }
}

fn v3(v: &Vec3) -> [f64; 3] {
    [v.x, v.y, v.z]
}

/// The direction among `dirs` that makes w · ε least (sign −1) or largest (sign +1).
fn worst_direction(w: &Vec3, dirs: &Directions, sign: f64) -> Vec3 {
    match dirs {
        Directions::Exact => w.normalize() * sign,
        Directions::Sampled(d) => *d
            .iter()
            .max_by(|a, b| (sign * w.dot(a)).total_cmp(&(sign * w.dot(b))))
            .unwrap_or(&Vec3::zeros()),
    }
}

/// Why position `p` is outside the reachable workspace.
pub fn unreachable_reason(cfg: &Config, p: &Vec3) -> String {
    let (m, d) = (&cfg.mechanism, &cfg.design);
    let e = evaluate(m, d, &cfg.requirements, &Directions::Exact, p);
    if let Some(s) = e.singular {
        return format!("singular pose ({s:?})");
    }
    // The same limit tests (and boundary rule) as the classification itself.
    let (pmin, pmax) = (d.leg_min(m), d.leg_max(m));
    if !in_spring_range(m, d, e.leg) && e.leg < pmin {
        return format!(
            "leg |p| = {:.4} m is shorter than p_min = {pmin:.4} m (spring \
            compressed beyond {:.0} % of L_s)",
            e.leg,
            100.0 * m.compression_limit
        );
    }
    if !in_spring_range(m, d, e.leg) {
        return format!(
            "leg |p| = {:.4} m is longer than p_max = L_s + S = {pmax:.4} m \
                (spring \
            would be stretched)",
            e.leg
        );
    }
    if !within_swing(m, p, e.leg) {
        let ang = swing_cos(p, e.leg).clamp(-1.0, 1.0).acos().to_degrees();
        return format!(
            "leg swing {ang:.2}° exceeds the {}° limit",
            m.swing_limit_deg
        );
    }
    format!(
        "a cable group is slack at rest (least rest tension {:.4} N ≤ 0)",
        e.t_rest_min
    )
}

/// One failing bound at pose `at` of `grid`: group, direction, tensions and the reason.
fn bound_failure(cfg: &Config, dirs: &Directions, p: &Vec3, lower: bool) -> Finding {
    let (mech, design, req) = (&cfg.mechanism, &cfg.design, &cfg.requirements);
    let winches = winch_points(mech);
    let geom = pose_geometry(&winches, p);
    let terms = terms_from_geometry(mech, &geom, dirs);
    let e = evaluate_candidate(mech, design, req, &terms);
    let vals = if lower { e.t_lo } else { e.t_hi };
    let pick = |a: &f64, b: &f64| {
        if lower {
            a.total_cmp(b)
        } else {
            b.total_cmp(a)
        }
    };
    let i = (0..3)
        .min_by(|&a, &b| pick(&vals[a], &vals[b]))
        .unwrap_or(0);
    let eps = worst_direction(&geom.w[i], dirs, if lower { -1.0 } else { 1.0 });
    let fk = spring_force(mech, design, geom.leg);
    let t0 = rest_tension(fk, terms.share[i], terms.weight[i]);
    let a = req.accel.value;
    let inertial = mech.mass * a * geom.w[i].dot(&eps);
    let (pmin, pmax) = (design.leg_min(mech), design.leg_max(mech));
    let mut reason = if lower {
        format!(
            "group {} would need T = {:.3} N < f_min = {} N: at rest it \
                carries {t0:.3} N \
                (spring share {:.3} N of F_k = {fk:.3} N, weight term {:.3} N), \
                and accelerating at {a:.4} m/s² along ε = ({:.3}, {:.3}, {:.3}) \
                removes {:.3} N",
            i + 1,
            vals[i],
            req.fmin,
            fk * terms.share[i],
            -terms.weight[i],
            eps.x,
            eps.y,
            eps.z,
            -inertial
        )
    } else {
        format!(
            "group {} would need T = {:.3} N > f_max = {} N: at rest it \
                carries {t0:.3} N and \
                accelerating at {a:.4} m/s² along ε = ({:.3}, {:.3}, {:.3}) adds \
                {:.3} N",
            i + 1,
            vals[i],
            req.fmax.unwrap_or(f64::NAN),
            eps.x,
            eps.y,
            eps.z,
            inertial
        )
    };
    if lower && pmax - geom.leg <= 0.05 * (pmax - pmin) && a <= mech.gravity {
        // No acceleration beyond g is asked: the limit is the rest tension itself.
        reason.push_str(&format!(
            ". Physical limit: |p| = {:.4} m is at or near the spring's free \
                length p_max = \
                {pmax:.4} m, where F_k = k (p_max − |p|) ≈ 0. Without the \
                spring's push the cables only hold up the platform's weight (m g \
                = {:.3} N shared by the three groups), so a group's tension \
                cannot reach f_min = {} N there, whatever the acceleration a = \
                {a:.4} m/s² ≤ g asks",
            geom.leg,
            mech.mass * mech.gravity,
            req.fmin
        ));
    } else if lower && pmax - geom.leg <= 0.05 * (pmax - pmin) {
        reason.push_str(&format!(
            ". Physical limit: |p| = {:.4} m is at or near the spring's free \
                length p_max = \
                {pmax:.4} m, where F_k = k (p_max − |p|) ≈ 0. Without the \
                spring's push every cable pulls towards the base (upwards) and \
                only gravity pulls down, so no downward acceleration larger than \
                g = {} m/s² can be produced there (a = {a:.4} m/s² is asked in \
                every direction); the task cylinder of eq. (11) touches p_max at \
                its bottom rim",
            geom.leg, mech.gravity
        ));
    }
    Finding {
        kind: if lower {
            "t_min below f_min"
        } else {
            "t_max above f_max"
        }
        .into(),
        at: v3(p),
        count: None,
        of: None,
        group: Some(i + 1),
        tension: Some(vals[i]),
        direction: Some(v3(&eps)),
        spring_force: Some(fk),
        leg_length: Some(geom.leg),
        reason,
    }
}

/// What [`explain`] reads of a candidate's evaluation over its task: the counts, and each
/// tension bound with the position where it occurs (`None`: no task point has one).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Outcome {
    pub n_masked: u64,
    pub n_reachable: u64,
    pub t_min: (f64, Option<Vec3>),
    pub t_max: (f64, Option<Vec3>),
}

impl Outcome {
    /// A backend's reduction over `grid`, its indices as positions.
    pub fn of(red: &CandidateReduction, grid: &Poses) -> Outcome {
        let at = |j: u32| (j != NO_INDEX).then(|| grid.point(j as usize));
        Outcome {
            n_masked: red.n_masked,
            n_reachable: red.n_reachable,
            t_min: (red.t_min, at(red.t_min_at)),
            t_max: (red.t_max, at(red.t_max_at)),
        }
    }
}

/// The first of `grid`'s masked positions (in index order) that is not reachable for `cfg`'s
/// design: [`evaluate`]'s verdict, from the pose terms of a block of positions at a time
/// ([`TermsBlock`], the same bits as [`pose_terms`]) and the blocks in parallel.
pub fn first_unreachable(cfg: &Config, grid: &Poses) -> Option<usize> {
    use rayon::prelude::*;
    let (mech, design, req) = (&cfg.mechanism, &cfg.design, &cfg.requirements);
    let robot = RobotTerms::of(mech);
    let blocks = grid.len().div_ceil(block::LANES);
    // One block and one list of positions per task of the pool, not per block.
    let scratch = || {
        (
            Box::<block::TermsBlock>::default(),
            Vec::with_capacity(block::LANES),
        )
    };
    (0..blocks)
        .into_par_iter()
        .map_init(scratch, |(terms, points), b| {
            let js = b * block::LANES..((b + 1) * block::LANES).min(grid.len());
            points.clear();
            points.extend(js.clone().map(|j| grid.point(j)));
            terms.fill(&robot, &Directions::Exact, points);
            js.enumerate().find_map(|(q, j)| {
                let reachable = evaluate_candidate(mech, design, req, &terms.get(q)).reachable;
                (grid.masked(j) && !reachable).then_some(j)
            })
        })
        .find_map_first(|j| j)
}

/// Findings (possibly empty) explaining why the task's masked poses `grid` are not all
/// feasible, given the candidate's `outcome` over them.
pub fn explain(cfg: &Config, dirs: &Directions, grid: &Poses, outcome: &Outcome) -> Vec<Finding> {
    let req = &cfg.requirements;
    let mut out = Vec::new();
    if outcome.n_masked > outcome.n_reachable {
        if let Some(j) = first_unreachable(cfg, grid) {
            let p = grid.point(j);
            out.push(Finding {
                kind: "unreachable task points".into(),
                at: v3(&p),
                count: Some(outcome.n_masked - outcome.n_reachable),
                of: Some(outcome.n_masked),
                group: None,
                tension: None,
                direction: None,
                spring_force: None,
                leg_length: None,
                reason: unreachable_reason(cfg, &p),
            });
        }
    }
    if let (t, Some(p)) = outcome.t_min {
        if t < req.fmin {
            out.push(bound_failure(cfg, dirs, &p, true));
        }
    }
    if let Some(fmax) = req.fmax {
        if let (t, Some(p)) = outcome.t_max {
            if t > fmax {
                out.push(bound_failure(cfg, dirs, &p, false));
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::Design;
    use crate::testing::XorShift;

    /// The first masked position [`evaluate`] finds unreachable, one position after another.
    fn first_unreachable_by_scan(cfg: &Config, grid: &Poses) -> Option<usize> {
        let (m, d, req) = (&cfg.mechanism, &cfg.design, &cfg.requirements);
        (0..grid.len()).find(|&j| {
            grid.masked(j) && !evaluate(m, d, req, &Directions::Exact, &grid.point(j)).reachable
        })
    }

    /// The block scan finds the point the position-by-position scan finds: over positions in
    /// and around the workspace, on the spring's limits |p| = p_min and p_max to the bit, at
    /// the winch points and the base centre (singular), with masks that hide the first ones,
    /// and for tasks that are all reachable (no point).
    #[test]
    fn the_first_unreachable_point_is_the_scans() {
        let mut rng = XorShift::new(0x5eed_f00d);
        for case in 0..24 {
            let cfg = Config {
                design: Design {
                    k: rng.uniform(100.0, 6000.0),
                    ls: rng.uniform(0.3, 1.5),
                },
                ..Config::default()
            };
            let (m, d) = (&cfg.mechanism, &cfg.design);
            let (pmin, pmax) = (d.leg_min(m), d.leg_max(m));
            let winches = winch_points(m);
            let n = 1 + rng.below(700) as usize;
            let mut points: Vec<Vec3> = (0..n)
                .map(|_| match rng.below(5) {
                    // On the limits' spheres, near the axis: |p| is the limit or next to it.
                    0 | 1 => {
                        let r = if rng.below(2) == 0 { pmin } else { pmax };
                        let e = Vec3::new(rng.uniform(-0.2, 0.2), rng.uniform(-0.2, 0.2), 1.0);
                        e * (r / e.norm())
                    }
                    2 => winches[rng.below(3) as usize],
                    _ => Vec3::new(
                        rng.uniform(-0.3, 0.3),
                        rng.uniform(-0.3, 0.3),
                        rng.uniform(0.0, 1.6 * pmax),
                    ),
                })
                .collect();
            if case % 6 == 0 {
                points[0] = Vec3::zeros();
            }
            // Every third case keeps only the reachable points: nothing to find.
            if case % 3 == 2 {
                let (req, dirs) = (&cfg.requirements, &Directions::Exact);
                points.retain(|p| evaluate(m, d, req, dirs, p).reachable);
            }
            let mask: Vec<bool> = (0..points.len())
                .map(|j| j > n / 3 || rng.below(2) == 0)
                .collect();
            for mask in [None, Some(&mask[..])] {
                let grid = Poses::Points {
                    points: &points,
                    mask,
                };
                let want = first_unreachable_by_scan(&cfg, &grid);
                assert_eq!(first_unreachable(&cfg, &grid), want, "case {case}");
                if case % 3 == 2 {
                    assert_eq!(want, None, "case {case}");
                }
            }
        }
    }
}
