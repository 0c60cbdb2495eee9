//! The paper's task workspace: a vertical cylinder of height H and diameter 4H inscribed in the
//! spring range (docs/MODEL.md §6, eq. 11–13).

use super::grid::{Cylinder, Grid};
use crate::model::{Design, Mechanism};
use crate::physics::Vec3;

/// Task cylinder height H from eq. (11) solved exactly: (p_min + H)² + (2H)² = p_max², so
/// H = (−p_min + √(5 p_max² − 4 p_min²)) / 5, m.
pub fn task_height(mech: &Mechanism, design: &Design) -> f64 {
    let (pmin, pmax) = (design.leg_min(mech), design.leg_max(mech));
    (-pmin + (5.0 * pmax * pmax - 4.0 * pmin * pmin).sqrt()) / 5.0
}

/// The paper's printed closed form eq. (12), H = (√30 − 1) L_s / 10, m. It does not follow
/// from eq. (9) and (11) when S ≠ 0; reported beside [`task_height`], never used for it.
pub fn task_height_eq12(design: &Design) -> f64 {
    (30f64.sqrt() - 1.0) * design.ls / 10.0
}

/// Initial height h = p_min + H of eq. (13), m (the task cylinder's bottom face).
pub fn initial_height(mech: &Mechanism, design: &Design, height: f64) -> f64 {
    design.leg_min(mech) + height
}

/// The paper's task cylinder for a design: radius 2H, top face at p_min, bottom at p_min + H,
/// H from eq. (11) solved exactly.
pub fn task_cylinder(mech: &Mechanism, design: &Design) -> Cylinder {
    let h = task_height(mech, design);
    let top = design.leg_min(mech);
    Cylinder {
        radius: 2.0 * h,
        top,
        bottom: top + h,
    }
}

/// The grid of the task cylinder used for its extremes: `n` points from −r to r on x and y
/// and from the top to the bottom face on z (ends included), masked to x² + y² ≤ r².
pub fn task_grid(c: &Cylinder, n: usize) -> Grid {
    let mut g = Grid::spanning(
        [-c.radius, -c.radius, c.top],
        [c.radius, c.radius, c.bottom],
        [n, n, n],
    );
    g.mask = Some(*c);
    g
}

/// The points of a cylinder task, the sampling of the continuous cylinder every sweep and map
/// reduces over: on each of the `n` z levels of [`task_grid`] (top to bottom), the grid's
/// points inside the cylinder in grid order, then the rim x = r cos θ_j, y = r sin θ_j,
/// θ_j = 2πj / (4(n − 1)), j = 0 … 4(n − 1) − 1 (a rim point within 10⁻¹² r of a grid point
/// left out: odd grids have the four axis crossings), then the axis point (0, 0, z) when the
/// grid has none (even n). An even grid has no point on the rim or the axis, so the grid alone
/// misses the extremes that sit there (the bottom rim reaches p_max on the inscribed task).
///
/// The points are their own mirror image in the plane y = 0, to the bit ([`task_points_mirrored`]).
pub fn task_points(c: &Cylinder, n: usize) -> Vec<Vec3> {
    task_points_mirrored(c, n).0.points()
}

/// A cylinder task's points ([`task_points`]) without the list of them: the patterns of
/// (x, y) each level repeats — the grid's inside the cylinder on the levels it reaches, then
/// the rim's and the axis point's — and each level's z and first index. Any point by its
/// index ([`TaskLevels::point`]), or all of them ([`TaskLevels::points`]), the same bits.
#[derive(Clone, Debug, PartialEq)]
pub struct TaskLevels {
    grid: Vec<(f64, f64)>,
    rim_and_axis: Vec<(f64, f64)>,
    /// Each level's z, its first point's index (ascending) and whether the grid's pattern is
    /// on it.
    levels: Vec<(f64, usize, bool)>,
    len: usize,
}

impl TaskLevels {
    pub fn len(&self) -> usize {
        self.len
    }

    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// Point `j` (< [`TaskLevels::len`]).
    pub fn point(&self, j: usize) -> Vec3 {
        assert!(j < self.len, "task point {j} of {}", self.len);
        // The last level starting at or before j (a level with no points starts where the
        // next one does).
        let l = self.levels.partition_point(|&(_, start, _)| start <= j) - 1;
        let (z, start, with_grid) = self.levels[l];
        let q = j - start;
        let (x, y) = match with_grid {
            true if q < self.grid.len() => self.grid[q],
            true => self.rim_and_axis[q - self.grid.len()],
            false => self.rim_and_axis[q],
        };
        Vec3::new(x, y, z)
    }

    /// Every point, in index order.
    pub fn points(&self) -> Vec<Vec3> {
        let mut out = Vec::with_capacity(self.len);
        for &(z, _, with_grid) in &self.levels {
            let grid = if with_grid { &self.grid[..] } else { &[] };
            out.extend(
                grid.iter()
                    .chain(&self.rim_and_axis)
                    .map(|&(x, y)| Vec3::new(x, y, z)),
            );
        }
        out
    }
}

/// One point of each pair of mirror images (x, ±y, z) of a task's points, the one of lower
/// index, with its image's index (its own on the plane y = 0): the positions a sweep over a
/// robot that is its own mirror image evaluates ([`crate::sweep::task::PassPoints`]).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Halves {
    /// Each level's run of each pattern's halves, in task order (none empty).
    runs: Vec<HalfRun>,
    /// Each pattern's points of lower index than their images (or their own): (x, y, place in
    /// the pattern, its image's place). The grid's, the rim's and the axis's.
    patterns: [Vec<(f64, f64, u32, u32)>; 3],
    len: usize,
}

/// One level's halves of one pattern: the level's z, the task index of the pattern's first
/// point there, which pattern, and the run's first half.
#[derive(Clone, Copy, Debug, PartialEq)]
struct HalfRun {
    z: f64,
    base: u32,
    pattern: usize,
    start: usize,
}

impl Halves {
    /// How many halves (positions a pass evaluates).
    pub fn len(&self) -> usize {
        self.len
    }

    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// Halves `first`, `first + 1`, … (as many as `points` holds, from `first` < `len`): each
    /// position, its task index (ascending) and its image's (its own on the plane y = 0).
    pub fn fill(&self, first: usize, points: &mut [Vec3], at: &mut [u32], twin: &mut [u32]) {
        let mut r = self.runs.partition_point(|run| run.start <= first) - 1;
        let mut h = first;
        let mut j = 0;
        while j < points.len() {
            let run = self.runs[r];
            let pattern = &self.patterns[run.pattern];
            let from = h - run.start;
            let take = (pattern.len() - from).min(points.len() - j);
            let out = points[j..j + take]
                .iter_mut()
                .zip(&mut at[j..j + take])
                .zip(&mut twin[j..j + take]);
            for (((p, a), t), &(x, y, q, m)) in out.zip(&pattern[from..from + take]) {
                *p = Vec3::new(x, y, run.z);
                (*a, *t) = (run.base + q, run.base + m);
            }
            (j, h, r) = (j + take, h + take, r + 1);
        }
    }
}

/// [`task_points`] and their [`Halves`]. The y values of the grid and of the rim are computed
/// on the half y < 0 (the grid's −r + i·step, the rim's r sin θ_j for θ_j ≤ π) and negated on
/// the other, the middle ones 0, so the image of every point is one of the points to the bit —
/// the task is as symmetric as the cylinder. Each level repeats one pattern of (x, y), whose
/// images are checked to the bit (None if one were not: no halves then).
pub fn task_points_mirrored(c: &Cylinder, n: usize) -> (TaskLevels, Option<Halves>) {
    let g = task_grid(c, n);
    let [nx, ny, nz] = g.dims;
    let n_rim = 4 * n.saturating_sub(1);
    let r = c.radius;
    // Row iy's y: the lower half's grid value, negated for the upper half, 0 in the middle.
    let y_at = |iy: usize| {
        let m = ny - 1 - iy;
        match iy.cmp(&m) {
            std::cmp::Ordering::Less => g.origin[1] + iy as f64 * g.step[1],
            std::cmp::Ordering::Equal => 0.0,
            std::cmp::Ordering::Greater => -(g.origin[1] + m as f64 * g.step[1]),
        }
    };
    let x_at = |ix: usize| g.origin[0] + ix as f64 * g.step[0];
    // The grid point nearest to (x, y) on one level, as a distance.
    let off_grid = |x: f64, y: f64| {
        let nearest = |v: f64, a: usize, len: usize| {
            ((v - g.origin[a]) / g.step[a])
                .round()
                .clamp(0.0, (len - 1) as f64) as usize
        };
        let dx = x_at(nearest(x, 0, nx)) - x;
        let dy = y_at(nearest(y, 1, ny)) - y;
        dx.hypot(dy) > 1e-12 * r
    };
    // What repeats on every level, computed once, each (x, y) with its image's place: the
    // grid's points inside the cylinder (the mask's radial test; its z test per level), the
    // rim points off the grid, the axis point where the grid has none.
    let mut place = vec![u32::MAX; nx * ny];
    let mut grid: Vec<(f64, f64, usize)> = Vec::new();
    for iy in 0..ny {
        for ix in 0..nx {
            let (x, y) = (x_at(ix), y_at(iy));
            if c.contains(&Vec3::new(x, y, c.top)) {
                place[ix + nx * iy] = grid.len() as u32;
                grid.push((x, y, ix + nx * (ny - 1 - iy)));
            }
        }
    }
    let grid: Vec<(f64, f64, u32)> = grid.iter().map(|&(x, y, m)| (x, y, place[m])).collect();
    let half = n_rim / 2;
    let on_rim = |j: usize| {
        let th = std::f64::consts::TAU * j as f64 / n_rim as f64;
        let (x, y) = (r * th.cos(), r * th.sin());
        if j == 0 || j == half {
            (x, 0.0)
        } else {
            (x, y)
        }
    };
    let mut rim_place = vec![u32::MAX; n_rim];
    let mut rim: Vec<(f64, f64, usize)> = Vec::new();
    for j in 0..n_rim {
        let (x, y) = if j <= half {
            on_rim(j)
        } else {
            let (x, y) = on_rim(n_rim - j);
            (x, -y)
        };
        if n < 2 || off_grid(x, y) {
            rim_place[j] = rim.len() as u32;
            rim.push((x, y, (n_rim - j) % n_rim));
        }
    }
    let rim: Vec<(f64, f64, u32)> = rim.iter().map(|&(x, y, m)| (x, y, rim_place[m])).collect();
    let axis: Vec<(f64, f64, u32)> = match n >= 2 && off_grid(0.0, 0.0) {
        true => vec![(0.0, 0.0, 0)],
        false => Vec::new(),
    };
    let symmetric = [&grid, &rim, &axis].iter().all(|p| mirrored(p));
    // Each pattern's points of lower index than their images (or their own), with their places.
    let firsts = |p: &[(f64, f64, u32)]| -> Vec<(f64, f64, u32, u32)> {
        let q = 0u32..;
        q.zip(p)
            .filter(|(q, p)| p.2 >= *q)
            .map(|(q, &(x, y, m))| (x, y, q, m))
            .collect()
    };
    let patterns = [
        (&grid, firsts(&grid)),
        (&rim, firsts(&rim)),
        (&axis, firsts(&axis)),
    ];
    let mut levels = Vec::with_capacity(nz);
    let mut len = 0;
    let mut halves = Halves::default();
    for iz in 0..nz {
        let z = g.origin[2] + iz as f64 * g.step[2];
        let with_grid = c.contains(&Vec3::new(0.0, 0.0, z));
        levels.push((z, len, with_grid));
        for (pattern, (pts, first)) in patterns.iter().enumerate().skip(usize::from(!with_grid)) {
            if !first.is_empty() {
                halves.runs.push(HalfRun {
                    z,
                    base: len as u32,
                    pattern,
                    start: halves.len,
                });
                halves.len += first.len();
            }
            len += pts.len();
        }
    }
    halves.patterns = patterns.map(|(_, first)| first);
    let xy = |p: &[(f64, f64, u32)]| p.iter().map(|&(x, y, _)| (x, y)).collect::<Vec<_>>();
    let task = TaskLevels {
        grid: xy(&grid),
        rim_and_axis: [xy(&rim), xy(&axis)].concat(),
        levels,
        len,
    };
    (task, symmetric.then_some(halves))
}

/// Whether each (x, y, image) of a level's pattern names its mirror image (x, −y) to the bit,
/// images pairing up (itself on y = 0).
fn mirrored(pattern: &[(f64, f64, u32)]) -> bool {
    pattern.iter().enumerate().all(|(q, &(x, y, m))| {
        let Some(&(xm, ym, back)) = pattern.get(m as usize) else {
            return false;
        };
        let same = |a: f64, b: f64| a.to_bits() == b.to_bits();
        let y_ok = match m as usize == q {
            true => y == 0.0,
            false => same(ym, -y),
        };
        back as usize == q && same(x, xm) && y_ok
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn task_points_add_the_rim_and_the_axis_exactly_once() {
        let c = Cylinder {
            radius: 0.17,
            top: 0.75,
            bottom: 0.9,
        };
        for n in [2usize, 3, 8, 9, 24, 41] {
            let pts = task_points(&c, n);
            let g = task_grid(&c, n);
            let kept = (0..g.len()).filter(|&j| g.masked(j)).count();
            let n_rim = 4 * (n - 1);
            for z in g.axis(2) {
                let level: Vec<&Vec3> = pts.iter().filter(|p| p.z == z).collect();
                let near = |x: f64, y: f64| {
                    level
                        .iter()
                        .filter(|p| (p.x - x).hypot(p.y - y) <= 1e-12 * c.radius)
                        .count()
                };
                for j in 0..n_rim {
                    let th = std::f64::consts::TAU * j as f64 / n_rim as f64;
                    assert_eq!(
                        near(c.radius * th.cos(), c.radius * th.sin()),
                        1,
                        "n = {n}, j = {j}"
                    );
                }
                assert_eq!(near(0.0, 0.0), 1, "n = {n}: the axis");
            }
            // Added: the rim less the four grid crossings of an odd grid, the axis of an even one.
            let added = if n % 2 == 1 {
                n * (n_rim - 4)
            } else {
                n * (n_rim + 1)
            };
            assert_eq!(pts.len(), kept + added, "n = {n}");
        }
    }

    /// The halves hold every point once, as itself or as the image of one, and each pair is
    /// one of mirror images (x, ±y, z) to the bit (a point on the plane its own image); the
    /// points are the grid's and the rim's values to rounding, and each point by its index is
    /// the list's, to the bit.
    #[test]
    fn task_points_are_their_own_mirror_image_to_the_bit() {
        let c = Cylinder {
            radius: 0.1734567891234567,
            top: 0.7512345678901234,
            bottom: 0.9,
        };
        for n in [1usize, 2, 3, 8, 9, 24, 41] {
            let (task, halves) = task_points_mirrored(&c, n);
            let pts = task.points();
            assert_eq!(task.len(), pts.len());
            for (j, p) in pts.iter().enumerate() {
                let q = task.point(j);
                assert_eq!(
                    [q.x, q.y, q.z].map(f64::to_bits),
                    [p.x, p.y, p.z].map(f64::to_bits)
                );
            }
            let h = halves.expect("a cylinder's points are their own image");
            assert_eq!(pts, task_points(&c, n));
            // Every half at once: positions, task indices, images' indices.
            let n_h = h.len();
            let (mut points, mut at, mut twin) =
                (vec![Vec3::zeros(); n_h], vec![0; n_h], vec![0; n_h]);
            if n_h > 0 {
                h.fill(0, &mut points, &mut at, &mut twin);
            }
            // Filled a stretch at a time from any first half: the same.
            for first in (0..h.len()).step_by(7) {
                let k = 13.min(h.len() - first);
                let (mut p, mut a, mut t) = (vec![Vec3::zeros(); k], vec![0; k], vec![0; k]);
                h.fill(first, &mut p, &mut a, &mut t);
                assert_eq!(p, points[first..first + k], "n = {n}, from {first}");
                assert_eq!(
                    (a, t),
                    (
                        at[first..first + k].to_vec(),
                        twin[first..first + k].to_vec()
                    )
                );
            }
            let mut seen = vec![0; pts.len()];
            assert!(at.windows(2).all(|w| w[0] < w[1]), "n = {n}: ascending");
            for ((p, &j), &m) in points.iter().zip(&at).zip(&twin) {
                let (j, m) = (j as usize, m as usize);
                assert_eq!(*p, pts[j]);
                seen[j] += 1;
                let q = pts[m];
                assert_eq!(q.x.to_bits(), p.x.to_bits(), "n = {n}, point {j}");
                assert_eq!(q.z.to_bits(), p.z.to_bits(), "n = {n}, point {j}");
                if m == j {
                    assert_eq!(p.y, 0.0, "n = {n}, point {j} is on the plane");
                } else {
                    seen[m] += 1;
                    assert!(m > j && p.y != 0.0, "n = {n}, point {j}");
                    assert_eq!(q.y.to_bits(), (-p.y).to_bits(), "n = {n}, point {j}");
                }
            }
            assert!(seen.iter().all(|&s| s == 1), "n = {n}: every point once");
            // Within rounding of the grid's own values and of r (cos θ, sin θ).
            let g = task_grid(&c, n);
            for p in &pts {
                let on_grid =
                    (0..g.dims[1]).any(|i| (g.point(i * g.dims[0]).y - p.y).abs() < 1e-15);
                let on_rim = (p.x.hypot(p.y) - c.radius).abs() < 1e-15;
                let axis = p.x == 0.0 && p.y == 0.0;
                assert!(on_grid || on_rim || axis || n < 2, "n = {n}: {p:?}");
            }
        }
        // A pattern whose images are off by a bit has none.
        assert!(mirrored(&[(0.1, 0.2, 1), (0.1, -0.2, 0), (0.3, 0.0, 2)]));
        assert!(!mirrored(&[(0.1, 0.2, 1), (0.1, -0.2000000000000001, 0)]));
        assert!(!mirrored(&[(0.1, 0.2, 1), (0.1, -0.2, 1)]));
        assert!(!mirrored(&[(0.3, 1e-300, 0)]));
    }

    #[test]
    fn exact_height_satisfies_eq11_and_matches_model_md() {
        let m = Mechanism::default();
        let d = Design::default();
        let h = task_height(&m, &d);
        let (pmin, pmax) = (d.leg_min(&m), d.leg_max(&m));
        assert!(((pmin + h).powi(2) + (2.0 * h).powi(2) - pmax * pmax).abs() < 1e-14);
        assert!((h - 0.2087).abs() < 5e-5, "{h}");
        assert!((task_height_eq12(&d) - 0.2686).abs() < 5e-5);
    }

    #[test]
    fn eq12_does_not_follow_from_eq11_even_without_the_rod() {
        // With S = 0, eq. (11) gives (p_min + H)² + 4H² = L_s² with p_min = L_s/2, so
        // 5H² + L_s H − 0.75 L_s² = 0 and H = 0.3 L_s exactly, not 0.4477 L_s.
        let m = Mechanism {
            rod_length: 0.0,
            ..Mechanism::default()
        };
        let d = Design { k: 1.0, ls: 0.8 };
        assert!((task_height(&m, &d) - 0.3 * d.ls).abs() < 1e-14);
        assert!((task_height_eq12(&d) - 0.3 * d.ls).abs() > 0.1);
    }
}
