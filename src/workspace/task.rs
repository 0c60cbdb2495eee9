//! The paper's task workspace: a vertical cylinder of height H and diameter 4H inscribed in the
//! spring range (docs/MODEL.md §6, eq. 11–13).

use super::grid::{Cylinder, Grid};
use crate::model::{Design, Mechanism};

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

#[cfg(test)]
mod tests {
    use super::*;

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
