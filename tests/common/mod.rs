//! Shared helpers for the integration tests: a small deterministic PRNG and position samplers.
#![allow(dead_code)]

use wsmap::model::{Design, Mechanism};
use wsmap::physics::Vec3;

/// SplitMix64: deterministic, dependency-free random numbers for reproducible tests.
pub struct Rng(u64);

impl Rng {
    pub fn new(seed: u64) -> Self {
        Rng(seed)
    }
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    /// Uniform in [lo, hi).
    pub fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }
    /// Uniform on the unit sphere.
    pub fn unit(&mut self) -> Vec3 {
        loop {
            let v = Vec3::new(
                self.uniform(-1.0, 1.0),
                self.uniform(-1.0, 1.0),
                self.uniform(-1.0, 1.0),
            );
            let n = v.norm();
            if n > 1e-3 && n <= 1.0 {
                return v / n;
            }
        }
    }
}

/// A random position inside the spring range and the swing limit of `design` (the set where
/// the reachable workspace lies), uniform in leg length and direction within the cone.
pub fn in_range_position(rng: &mut Rng, mech: &Mechanism, design: &Design) -> Vec3 {
    let leg = rng.uniform(design.leg_min(mech), design.leg_max(mech));
    let cos_min = mech.swing_cos();
    let c = rng.uniform(cos_min, 1.0);
    let s = (1.0 - c * c).sqrt();
    let phi = rng.uniform(0.0, std::f64::consts::TAU);
    Vec3::new(leg * s * phi.cos(), leg * s * phi.sin(), leg * c)
}
