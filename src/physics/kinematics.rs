//! Kinematics of the 3T cable robot (docs/MODEL.md §1–2, paper eq. 2–8).

use super::Vec3;
use crate::model::Mechanism;

/// Winch points C_1..C_3 on the base (eq. 3): c_1 = (R, 0, 0), c_2 = Rz(−120°) c_1,
/// c_3 = Rz(+120°) c_1, m — or a square robot's three anchors where its file gives them
/// ([`Mechanism::anchors`]).
pub fn winch_points(mech: &Mechanism) -> [Vec3; 3] {
    if let Some(a) = mech.anchors {
        return a.map(Vec3::from);
    }
    let r = mech.base_radius;
    let (s, c) = (120f64.to_radians().sin(), 120f64.to_radians().cos());
    [
        Vec3::new(r, 0.0, 0.0),
        Vec3::new(r * c, -r * s, 0.0),
        Vec3::new(r * c, r * s, 0.0),
    ]
}

/// Rotation of a vector about the z axis by `deg` degrees (right-handed).
pub fn rotate_z(v: &Vec3, deg: f64) -> Vec3 {
    let (s, c) = deg.to_radians().sin_cos();
    Vec3::new(c * v.x - s * v.y, s * v.x + c * v.y, v.z)
}

/// Virtual cable vectors ρ_i = c_i − p, from the platform centre P to the winch C_i, m (eq. 2).
#[inline]
pub fn group_vectors(winches: &[Vec3; 3], p: &Vec3) -> [Vec3; 3] {
    [winches[0] - p, winches[1] - p, winches[2] - p]
}

/// Inverse kinematics: group lengths ρ_i = |c_i − p|, m (eq. 5). Each physical cable of
/// group i has this length too (the parallelogram).
#[inline]
pub fn group_lengths(rho: &[Vec3; 3]) -> [f64; 3] {
    [rho[0].norm(), rho[1].norm(), rho[2].norm()]
}

/// Unit vectors u_i = ρ_i / ρ_i along the virtual cables (towards the winches).
#[inline]
pub fn unit_vectors(rho: &[Vec3; 3], len: &[f64; 3]) -> [Vec3; 3] {
    [rho[0] / len[0], rho[1] / len[1], rho[2] / len[2]]
}

/// The Jacobian J = U = [u_1 u_2 u_3] (unit vectors as columns, eq. 8).
pub fn jacobian(u: &[Vec3; 3]) -> nalgebra::Matrix3<f64> {
    nalgebra::Matrix3::from_columns(u)
}

/// Cable-length rates ρ̇_i = −u_i · ṗ, m/s (eq. 8: ρ̇ = −Jᵀ ṗ).
pub fn cable_rates(u: &[Vec3; 3], velocity: &Vec3) -> [f64; 3] {
    [
        -u[0].dot(velocity),
        -u[1].dot(velocity),
        -u[2].dot(velocity),
    ]
}

/// Horizontal unit vector e_i of group i: the line B_{2i−1}B_{2i} on the platform and
/// A_{2i−1}A_{2i} on the base. It is chosen tangent to the base circle at C_i (c_i rotated by
/// +90°), so the three platform lines through P are 60° apart as the paper's Fig. 1b shows.
pub fn group_direction(winches: &[Vec3; 3], i: usize) -> Vec3 {
    rotate_z(&winches[i], 90.0).normalize()
}

/// The six physical cables' end points (Fig. 1): base points A_{2i−1}, A_{2i} = c_i ± r e_i
/// and platform points B_{2i−1}, B_{2i} = p ± r e_i, m. Index 2i−2 and 2i−1 (zero-based)
/// are the two cables of group i.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CableEnds {
    pub base: [Vec3; 6],
    pub platform: [Vec3; 6],
}

/// Physical cable end points for platform position `p` (see [`CableEnds`]).
pub fn cable_end_points(mech: &Mechanism, p: &Vec3) -> CableEnds {
    let c = winch_points(mech);
    let r = mech.platform_radius;
    let mut base = [Vec3::zeros(); 6];
    let mut platform = [Vec3::zeros(); 6];
    for i in 0..3 {
        let e = group_direction(&c, i) * r;
        base[2 * i] = c[i] + e;
        base[2 * i + 1] = c[i] - e;
        platform[2 * i] = p + e;
        platform[2 * i + 1] = p - e;
    }
    CableEnds { base, platform }
}

/// Leg length |p| = |OP|, m.
#[inline]
pub fn leg_length(p: &Vec3) -> f64 {
    p.norm()
}

/// Cosine of the angle between the leg OP and the z axis, z / |p| (1 on the axis).
pub fn swing_cos(p: &Vec3, leg: f64) -> f64 {
    p.z / leg
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn winch_points_sum_to_zero_and_lie_on_the_base_circle() {
        let m = Mechanism::default();
        let c = winch_points(&m);
        assert_relative_eq!((c[0] + c[1] + c[2]).norm(), 0.0, epsilon = 1e-15);
        for ci in &c {
            assert_relative_eq!(ci.norm(), 0.3, epsilon = 1e-15);
            assert_eq!(ci.z, 0.0);
        }
        assert_relative_eq!(rotate_z(&c[0], -120.0), c[1], epsilon = 1e-15);
        assert_relative_eq!(rotate_z(&c[0], 120.0), c[2], epsilon = 1e-15);
    }

    #[test]
    fn parallelogram_cables_have_the_virtual_length_and_lines_are_60_degrees_apart() {
        let m = Mechanism::default();
        let p = Vec3::new(0.07, -0.12, 0.83);
        let ends = cable_end_points(&m, &p);
        let len = group_lengths(&group_vectors(&winch_points(&m), &p));
        for i in 0..3 {
            for j in [2 * i, 2 * i + 1] {
                assert_relative_eq!(
                    (ends.base[j] - ends.platform[j]).norm(),
                    len[i],
                    epsilon = 1e-14
                );
                assert_relative_eq!(
                    (ends.platform[j] - p).norm(),
                    m.platform_radius,
                    epsilon = 1e-15
                );
            }
        }
        let c = winch_points(&m);
        for (i, j) in [(0, 1), (1, 2), (2, 0)] {
            let cos = group_direction(&c, i).dot(&group_direction(&c, j)).abs();
            assert_relative_eq!(cos, 0.5, epsilon = 1e-15);
        }
    }

    #[test]
    fn cable_rates_match_finite_differences_of_inverse_kinematics() {
        let m = Mechanism::default();
        let c = winch_points(&m);
        let p = Vec3::new(-0.05, 0.1, 0.9);
        let v = Vec3::new(0.3, -0.7, 1.1);
        let rho = group_vectors(&c, &p);
        let len = group_lengths(&rho);
        let rates = cable_rates(&unit_vectors(&rho, &len), &v);
        let h = 1e-6;
        let lp = group_lengths(&group_vectors(&c, &(p + v * h)));
        let lm = group_lengths(&group_vectors(&c, &(p - v * h)));
        for i in 0..3 {
            assert_relative_eq!(rates[i], (lp[i] - lm[i]) / (2.0 * h), epsilon = 1e-8);
        }
    }
}
