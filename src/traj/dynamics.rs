//! Inverse and forward dynamics of the platform (paper eq. 42–43, docs/MODEL.md §8).
//!
//! Lagrangian model with q = p, l = p_max = L_s + S and a leg parameter m_r:
//!   (m + m_r/l) q̈ + k (1 − l/|q|) q + Q = 0,  Q = −U T − (m + m_r/2) g e_z,
//! so T = U⁻¹ [(m + m_r/l) q̈ + k (1 − l/|q|) q − (m + m_r/2) g e_z].
//! With m_r = 0 this is eq. (15) with a ε = q̈ (tested). The paper gives no value of m_r, and
//! its m + m_r/l adds kg to kg/m (its own eq. 29 has m + m_r/l², which would make m_r a moment
//! of inertia about O in kg·m²); wsmap implements eq. (42) as printed, with m_r in kg and
//! default 0, and says so wherever m_r ≠ 0 is used.

use crate::model::{Design, Mechanism};
use crate::physics::{pose_geometry, winch_points, PoseGeometry, Vec3};

/// The dynamic model's parameters.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Dynamics {
    pub mech: Mechanism,
    pub design: Design,
    /// Leg parameter m_r of eq. (42), kg (default 0).
    pub leg_mass: f64,
}

impl Dynamics {
    /// l = p_max = L_s + S, m.
    pub fn l(&self) -> f64 {
        self.design.leg_max(&self.mech)
    }

    /// Inertia coefficient m + m_r / l of eq. (42), "kg" as printed.
    pub fn inertia(&self) -> f64 {
        self.mech.mass + self.leg_mass / self.l()
    }

    /// Weight coefficient m + m_r / 2 of eq. (42), kg.
    pub fn weight_mass(&self) -> f64 {
        self.mech.mass + self.leg_mass / 2.0
    }

    /// The spring's term k (1 − l/|q|) q of eq. (42), N (= −F_k u_p).
    pub fn spring_term(&self, q: &Vec3) -> Vec3 {
        q * (self.design.k * (1.0 - self.l() / q.norm()))
    }

    /// The force the cables must supply, N:
    /// U T = (m + m_r/l) q̈ + k (1 − l/|q|) q − (m + m_r/2) g e_z.
    pub fn cable_force(&self, q: &Vec3, qdd: &Vec3) -> Vec3 {
        qdd * self.inertia() + self.spring_term(q)
            - Vec3::new(0.0, 0.0, self.weight_mass() * self.mech.gravity)
    }

    /// Inverse dynamics: group tensions T = U⁻¹ (cable force), N, with the pose geometry.
    pub fn inverse(&self, q: &Vec3, qdd: &Vec3) -> ([f64; 3], PoseGeometry) {
        let geom = pose_geometry(&winch_points(&self.mech), q);
        let f = self.cable_force(q, qdd);
        (
            [geom.w[0].dot(&f), geom.w[1].dot(&f), geom.w[2].dot(&f)],
            geom,
        )
    }

    /// Forward dynamics: q̈ = [U T − k (1 − l/|q|) q + (m + m_r/2) g e_z] / (m + m_r/l), m/s².
    pub fn acceleration(&self, q: &Vec3, t: &[f64; 3]) -> Vec3 {
        let geom = pose_geometry(&winch_points(&self.mech), q);
        let ut = geom.u[0] * t[0] + geom.u[1] * t[1] + geom.u[2] * t[2];
        (ut - self.spring_term(q) + Vec3::new(0.0, 0.0, self.weight_mass() * self.mech.gravity))
            / self.inertia()
    }
}

/// The forward check's configuration (or its rate): position (m) and roll, pitch, yaw
/// (degrees) of the platform — velocity (m/s) and angle rates (deg/s) for the rate. A platform
/// that only translates keeps its angles at 0.
pub type Coords = nalgebra::Vector6<f64>;

/// The configuration of a path state, and its rate.
pub fn coords_of(s: &crate::workspace::path::State) -> (Coords, Coords) {
    let join = |a: &Vec3, b: &Vec3| Coords::new(a.x, a.y, a.z, b.x, b.y, b.z);
    (join(&s.p, &s.o.rpy), join(&s.v, &s.o.rate))
}

/// One classical Runge–Kutta step of q̈ = f(t, q, q̇) for the state (q, q̇) over `h`.
pub fn rk4_step(
    f: &dyn Fn(f64, &Coords, &Coords) -> Coords,
    t: f64,
    q: Coords,
    v: Coords,
    h: f64,
) -> (Coords, Coords) {
    let a1 = f(t, &q, &v);
    let (q2, v2) = (q + v * (h / 2.0), v + a1 * (h / 2.0));
    let a2 = f(t + h / 2.0, &q2, &v2);
    let (q3, v3) = (q + v2 * (h / 2.0), v + a2 * (h / 2.0));
    let a3 = f(t + h / 2.0, &q3, &v3);
    let (q4, v4) = (q + v3 * h, v + a3 * h);
    let a4 = f(t + h, &q4, &v4);
    (
        q + (v + v2 * 2.0 + v3 * 2.0 + v4) * (h / 6.0),
        v + (a1 + a2 * 2.0 + a3 * 2.0 + a4) * (h / 6.0),
    )
}
