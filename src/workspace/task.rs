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
pub fn task_points(c: &Cylinder, n: usize) -> Vec<Vec3> {
    let g = task_grid(c, n);
    let [nx, ny, nz] = g.dims;
    let n_rim = 4 * n.saturating_sub(1);
    let mut out = Vec::with_capacity(g.len() + nz * (n_rim + 1));
    let r = c.radius;
    // The grid point nearest to (x, y) on one level, as a distance.
    let off_grid = |x: f64, y: f64| {
        let near = |v: f64, a: usize, len: usize| {
            let i = ((v - g.origin[a]) / g.step[a])
                .round()
                .clamp(0.0, (len - 1) as f64);
            (g.origin[a] + i * g.step[a] - v).abs()
        };
        near(x, 0, nx).hypot(near(y, 1, ny)) > 1e-12 * r
    };
    // What repeats on every level, computed once: the grid's (x, y) inside the cylinder (the
    // mask's radial test; its z test per level) and the rim points off the grid.
    let first: Vec<Vec3> = (0..nx * ny)
        .map(|j| g.point(j))
        .filter(|p| c.contains(&Vec3::new(p.x, p.y, c.top)))
        .collect();
    let rim: Vec<(f64, f64)> = (0..n_rim)
        .map(|j| {
            let th = std::f64::consts::TAU * j as f64 / n_rim as f64;
            (r * th.cos(), r * th.sin())
        })
        .filter(|&(x, y)| n < 2 || off_grid(x, y))
        .collect();
    let axis = n >= 2 && off_grid(0.0, 0.0);
    for iz in 0..nz {
        let z = g.origin[2] + iz as f64 * g.step[2];
        if c.contains(&Vec3::new(0.0, 0.0, z)) {
            out.extend(first.iter().map(|p| Vec3::new(p.x, p.y, z)));
        }
        out.extend(rim.iter().map(|&(x, y)| Vec3::new(x, y, z)));
        if axis {
            out.push(Vec3::new(0.0, 0.0, z));
        }
    }
    out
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
