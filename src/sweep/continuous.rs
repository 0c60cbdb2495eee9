//! The task as the continuous set it is (docs/MODEL.md §7): the supremum of a per-point
//! quantity over a cylinder task, not only over its sample points.
//!
//! The design curve's k_min is the supremum over the cylinder of each point's least feasible
//! k, k_max the infimum of its largest, T_max the supremum at k_min. Each is a maximum of a
//! few smooth functions of the position, so its local maxima are local maxima of one of them:
//! reduce over the task points ([`crate::workspace::task::task_points`]: grid, rim, axis), then
//! climb from the best of them by a bounded compass search in cylinder coordinates (ρ, θ, z)
//! — the faces and the rim are its bounds, so maxima there are found as well as interior ones —
//! halving the steps until they are 10⁻¹² of the cylinder's extent (the value is then stable far
//! below 10⁻⁹ relative). `+∞` stands for "no k works here" and ends the search at once.

use crate::physics::Vec3;
use crate::workspace::grid::Cylinder;
use rayon::prelude::*;

/// A supremum over the task and the position where it is attained.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Attained {
    pub value: f64,
    pub at: Vec3,
}

/// Starting points of the local searches: the best points overall.
const STARTS: usize = 8;
/// Steps at which a search stops, relative to the cylinder's radius, angle and height.
const STEP_FLOOR: f64 = 1e-12;
/// Moves (or halvings) after which a search stops in any case.
const MAX_MOVES: usize = 20_000;

/// The supremum of `f` over the cylinder `c`, sampled at `points` (a cylinder's task points at
/// `n` levels) and refined from the best of them. NaN values count as −∞ (no information).
pub fn sup_over_cylinder(
    c: &Cylinder,
    n: usize,
    points: &[Vec3],
    f: &(dyn Fn(&Vec3) -> f64 + Sync),
) -> Option<Attained> {
    let values: Vec<f64> = points.par_iter().map(|p| value(f, p)).collect();
    refine(c, n, points, &values, f)
}

/// [`sup_over_cylinder`] where `f` is already known at the points (`values[i]` = f(points[i]),
/// NaN as −∞): the reduction and the searches from the best of them, no second pass.
pub fn refine(
    c: &Cylinder,
    n: usize,
    points: &[Vec3],
    values: &[f64],
    f: &(dyn Fn(&Vec3) -> f64 + Sync),
) -> Option<Attained> {
    refine_from(c, n, &|i| points[i], &Starts::of_values(values), f)
}

/// What the task points say of one value before any search: its [`STARTS`] largest (best
/// first; ties: the lower index; NaN as −∞, compared by `total_cmp`) and its first largest by
/// `>` ([`sup_of_values`]'s choice: of the largest, the lowest index). Gathered one point at a
/// time in any order ([`Starts::push`]: ties go by index, not by arrival), so no pass keeps a
/// value per point.
#[derive(Clone, Debug, Default)]
pub struct Starts {
    best: Vec<(f64, usize)>,
    first_max: Option<(f64, usize)>,
}

impl Starts {
    /// The starts of `values` (at the points of the same indices).
    pub fn of_values(values: &[f64]) -> Starts {
        let mut s = Starts::default();
        for (i, &v) in values.iter().enumerate() {
            s.push(v, i);
        }
        s
    }

    /// Adds the value `v` at point `i` (points in any order, each once).
    #[inline]
    pub fn push(&mut self, v: f64, i: usize) {
        let v = if v.is_nan() { f64::NEG_INFINITY } else { v };
        if self
            .first_max
            .is_none_or(|(m, at)| v > m || (v == m && i < at))
        {
            self.first_max = Some((v, i));
        }
        // Lower indices win ties: (v, i) goes after every entry at least as good.
        let ahead = |&(b, at): &(f64, usize)| match b.total_cmp(&v) {
            std::cmp::Ordering::Greater => true,
            std::cmp::Ordering::Equal => at < i,
            std::cmp::Ordering::Less => false,
        };
        let full = self.best.len() == STARTS;
        if full && ahead(&self.best[STARTS - 1]) {
            return;
        }
        let at = self.best.partition_point(ahead);
        if full {
            self.best.pop();
        }
        self.best.insert(at, (v, i));
    }

    /// Adds the values of points `at[0]`, `at[1]`, … ([`Starts::push`] of each). Once
    /// [`STARTS`] values are held, a value below the last of them (as floats: then below it in
    /// total order too, and below the first largest), or the same bits at a larger index,
    /// changes nothing and is passed over with a comparison or two.
    #[inline]
    pub fn push_block(&mut self, values: &[f64], at: impl IntoIterator<Item = usize>) {
        for (&v, i) in values.iter().zip(at) {
            let v = if v.is_nan() { f64::NEG_INFINITY } else { v };
            if let Some(&(last, last_at)) = self.best.get(STARTS - 1) {
                if v < last || (v.to_bits() == last.to_bits() && last_at < i) {
                    continue;
                }
            }
            self.push(v, i);
        }
    }

    /// Adds the values of points `at[j]` and, where it differs, `twin[j]` (a point and its mirror
    /// image, the same value: [`super::task::PassPoints`]). Once [`STARTS`] values are held, a
    /// block none of whose values can enter — each below the last held (as floats: then in
    /// total order too), or its bits at larger indices — is passed over after one loop for its
    /// largest value.
    pub fn push_pairs(&mut self, values: &[f64], at: &[u32], twin: &[u32]) {
        let nan_low = |v: f64| if v.is_nan() { f64::NEG_INFINITY } else { v };
        if let Some(&(last, last_at)) = self.best.get(STARTS - 1) {
            // The block's largest value (eight lanes at a time): mostly below the last held.
            // NaN is −∞ here: `v > t` is false for it, and f64::max passes it over.
            let mut top = [f64::NEG_INFINITY; 8];
            let chunks = values.chunks_exact(8);
            let rest = chunks.remainder();
            for c in chunks {
                for (t, &v) in top.iter_mut().zip(c) {
                    *t = if v > *t { v } else { *t };
                }
            }
            let top = rest
                .iter()
                .chain(&top)
                .fold(f64::NEG_INFINITY, |t, &v| t.max(v));
            if top < last {
                return;
            }
            // At most equal to a last held that is not zero (so of the same bits): only a lower
            // index enters.
            if top == last && last != 0.0 {
                // Mostly every index is past the last held one's (blocks come in index order
                // within a pass): then none enters, whatever its value. (Each slice's least on
                // its own: a loop that runs several lanes at a time.)
                let least_of = |s: &[u32]| s.iter().fold(u32::MAX, |m, &i| m.min(i));
                let least = least_of(at).min(least_of(twin));
                if least as usize >= last_at {
                    return;
                }
                // (Every lane, no early exit: the loop runs several lanes at a time.)
                let lower = values
                    .iter()
                    .zip(at)
                    .zip(twin)
                    .fold(false, |any, ((&v, &a), &t)| {
                        any | ((nan_low(v) == last) & ((a.min(t) as usize) < last_at))
                    });
                if !lower {
                    return;
                }
            }
        }
        for ((&v, &a), &t) in values.iter().zip(at).zip(twin) {
            self.push_block(&[v], [a as usize]);
            if t != a {
                self.push_block(&[v], [t as usize]);
            }
        }
    }

    /// The best values and their points' indices, best first (at most [`STARTS`]).
    pub fn best(&self) -> &[(f64, usize)] {
        &self.best
    }

    /// The first largest value and its point (`point` of its index: [`sup_of_values`]); None
    /// without points.
    pub fn first_max(&self, point: &dyn Fn(usize) -> Vec3) -> Option<Attained> {
        self.first_max.map(|(value, i)| Attained {
            value,
            at: point(i),
        })
    }
}

/// [`refine`] from the points' [`Starts`], the points by index `point`.
pub fn refine_from(
    c: &Cylinder,
    n: usize,
    point: &(dyn Fn(usize) -> Vec3 + Sync),
    starts: &Starts,
    f: &(dyn Fn(&Vec3) -> f64 + Sync),
) -> Option<Attained> {
    let &(value, i0) = starts.best.first()?;
    let best = Attained {
        value,
        at: point(i0),
    };
    if best.value == f64::INFINITY {
        return Some(best);
    }
    let climbs: Vec<Attained> = starts
        .best
        .par_iter()
        .map(|&(_, i)| climb(c, n, point(i), f))
        .collect();
    Some(
        climbs
            .into_iter()
            .fold(best, |a, b| if b.value > a.value { b } else { a }),
    )
}

/// The largest of `f` at `points` (the first on ties); None without points.
pub fn sup_over_points(points: &[Vec3], f: &(dyn Fn(&Vec3) -> f64 + Sync)) -> Option<Attained> {
    points
        .par_iter()
        .enumerate()
        .map(|(i, p)| (value(f, p), i))
        .reduce_with(|a, b| {
            if b.0 > a.0 || (b.0 == a.0 && b.1 < a.1) {
                b
            } else {
                a
            }
        })
        .map(|(value, i)| Attained {
            value,
            at: points[i],
        })
}

/// [`sup_over_points`] of values already known at the points (`values[i]` at `points[i]`,
/// NaN as −∞).
pub fn sup_of_values(points: &[Vec3], values: &[f64]) -> Option<Attained> {
    let v = |i: usize| {
        if values[i].is_nan() {
            f64::NEG_INFINITY
        } else {
            values[i]
        }
    };
    (0..points.len())
        .reduce(|a, b| if v(b) > v(a) { b } else { a })
        .map(|i| Attained {
            value: v(i),
            at: points[i],
        })
}

fn value(f: &(dyn Fn(&Vec3) -> f64 + Sync), p: &Vec3) -> f64 {
    let v = f(p);
    if v.is_nan() {
        f64::NEG_INFINITY
    } else {
        v
    }
}

/// One bounded compass search for a local maximum from `start`, in (ρ, θ, z) with
/// 0 ≤ ρ ≤ r, top ≤ z ≤ bottom; first steps one grid spacing.
fn climb(c: &Cylinder, n: usize, start: Vec3, f: &(dyn Fn(&Vec3) -> f64 + Sync)) -> Attained {
    let cells = n.saturating_sub(1).max(1) as f64;
    let height = c.bottom - c.top;
    let extent = [c.radius, std::f64::consts::TAU, height];
    let mut step = [
        2.0 * c.radius / cells,
        std::f64::consts::TAU / (4.0 * cells),
        height / cells,
    ];
    let clamp = |q: [f64; 3]| [q[0].clamp(0.0, c.radius), q[1], q[2].clamp(c.top, c.bottom)];
    let at = |q: &[f64; 3]| Vec3::new(q[0] * q[1].cos(), q[0] * q[1].sin(), q[2]);
    let mut q = clamp([start.x.hypot(start.y), start.y.atan2(start.x), start.z]);
    // The start itself, unchanged (its cylinder coordinates may round it by an ulp).
    let (mut best, mut best_at) = (value(f, &start), start);
    let mut here = best;
    for _ in 0..MAX_MOVES {
        if here == f64::INFINITY
            || (0..3).all(|a| step[a] <= STEP_FLOOR * extent[a].max(f64::MIN_POSITIVE))
        {
            break;
        }
        let mut moved = None;
        for a in 0..3 {
            for s in [1.0, -1.0] {
                let mut t = q;
                t[a] += s * step[a];
                let t = clamp(t);
                if t == q {
                    continue;
                }
                let v = value(f, &at(&t));
                if v > moved.map_or(here, |(mv, _)| mv) {
                    moved = Some((v, t));
                }
            }
        }
        match moved {
            Some((v, t)) => {
                (here, q) = (v, t);
                if v > best {
                    (best, best_at) = (v, at(&t));
                }
            }
            None => step.iter_mut().for_each(|s| *s *= 0.5),
        }
    }
    Attained {
        value: best,
        at: best_at,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::workspace::task::task_points;

    fn cyl() -> Cylinder {
        Cylinder {
            radius: 0.17,
            top: 0.75,
            bottom: 0.9,
        }
    }

    #[test]
    fn finds_a_maximum_between_the_points_on_the_rim_on_a_face_and_inside() {
        let c = cyl();
        // Peaks: on the rim at θ = 0.3 rad, bottom face; on the top face at radius 0.05; inside.
        let peaks = [
            Vec3::new(0.17 * 0.3f64.cos(), 0.17 * 0.3f64.sin(), 0.9),
            Vec3::new(0.05 * 2.0f64.cos(), 0.05 * 2.0f64.sin(), 0.75),
            Vec3::new(-0.031, 0.077, 0.8123),
        ];
        for (n, peak) in [8usize, 9, 24].into_iter().zip(peaks.iter().cycle()) {
            let f = |p: &Vec3| 5.0 - (p - peak).norm_squared();
            let pts = task_points(&c, n);
            let grid = sup_over_points(&pts, &f).unwrap();
            let s = sup_over_cylinder(&c, n, &pts, &f).unwrap();
            assert!(grid.value < 5.0 - 1e-8, "the points miss the peak ({n})");
            assert!((s.value - 5.0).abs() < 1e-12, "{n}: {}", s.value);
            assert!((s.at - peak).norm() < 1e-6, "{n}: {:?}", s.at);
        }
    }

    #[test]
    fn infinity_stops_the_search_and_nan_counts_as_nothing() {
        let c = cyl();
        let pts = task_points(&c, 8);
        let inf = |p: &Vec3| if p.z > 0.89 { f64::INFINITY } else { p.z };
        assert_eq!(
            sup_over_cylinder(&c, 8, &pts, &inf).unwrap().value,
            f64::INFINITY
        );
        let nan = |p: &Vec3| if p.x > 0.0 { f64::NAN } else { -p.x };
        let s = sup_over_cylinder(&c, 8, &pts, &nan).unwrap();
        assert!((s.value - 0.17).abs() < 1e-12, "{}", s.value);
        assert!(sup_over_cylinder(&c, 8, &[], &nan).is_none());
    }
}
