//! Regular 3-D grids of platform positions and the vertical cylinders used as masks.
//! WGSL twins: `grid_point` and `in_mask_cylinder` in `shaders/common.wgsl`.

use crate::model::{Design, Mechanism};
use crate::physics::Vec3;
use serde::Serialize;

/// A vertical cylinder on the z axis: x² + y² ≤ radius², top ≤ z ≤ bottom (z down), m.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Cylinder {
    pub radius: f64,
    pub top: f64,
    pub bottom: f64,
}

/// Relative tolerance of [`Cylinder::contains`]: grid points generated on the faces and the
/// rim (in f64 on the CPU, in f32 on the GPU) count as inside on both.
pub const CYLINDER_TOL: f64 = 1e-6;

impl Cylinder {
    /// Inside or on the boundary (to [`CYLINDER_TOL`] relative).
    /// Twin of `in_mask_cylinder` in `shaders/common.wgsl`.
    pub fn contains(&self, p: &Vec3) -> bool {
        let t = CYLINDER_TOL;
        p.x * p.x + p.y * p.y <= self.radius * self.radius * (1.0 + t)
            && p.z >= self.top - t * self.top.abs()
            && p.z <= self.bottom + t * self.bottom.abs()
    }
}

/// Points origin + (ix, iy, iz) ∘ step for ix < nx, iy < ny, iz < nz; index
/// g = ix + nx (iy + ny iz).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Grid {
    pub origin: [f64; 3],
    pub step: [f64; 3],
    pub dims: [usize; 3],
    /// Poses outside this cylinder are left out of reductions (all poses count when `None`).
    pub mask: Option<Cylinder>,
}

impl Grid {
    /// `n` points per axis spanning [lo, hi] on each axis, ends included.
    pub fn spanning(lo: [f64; 3], hi: [f64; 3], n: [usize; 3]) -> Grid {
        let step = std::array::from_fn(|a| {
            if n[a] > 1 {
                (hi[a] - lo[a]) / (n[a] - 1) as f64
            } else {
                0.0
            }
        });
        Grid {
            origin: lo,
            step,
            dims: n,
            mask: None,
        }
    }

    pub fn len(&self) -> usize {
        self.dims.iter().product()
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Twin of `grid_point` in `shaders/common.wgsl`.
    pub fn point(&self, g: usize) -> Vec3 {
        let [nx, ny, _] = self.dims;
        let i = [g % nx, (g / nx) % ny, g / (nx * ny)];
        Vec3::from(std::array::from_fn(|a| {
            self.origin[a] + i[a] as f64 * self.step[a]
        }))
    }

    /// The coordinates along axis `a` (0 x, 1 y, 2 z), m: the `{x,y,z}.npy` axes of a map.
    pub fn axis(&self, a: usize) -> Vec<f64> {
        (0..self.dims[a])
            .map(|i| self.origin[a] + i as f64 * self.step[a])
            .collect()
    }

    /// Whether pose `g` counts in reductions.
    pub fn masked(&self, g: usize) -> bool {
        self.mask.is_none_or(|c| c.contains(&self.point(g)))
    }
}

/// `res` × `res` points of a plane through the box (`lo`, `hi`), ends included: axis `ua`
/// fastest, then `va`, axis `fa` fixed at `at` (a slice's positions, for any robot).
pub fn plane_points(
    (lo, hi): ([f64; 3], [f64; 3]),
    (ua, va, fa): (usize, usize, usize),
    at: f64,
    res: usize,
) -> Vec<Vec3> {
    let coord = |i: usize, a: usize| lo[a] + (hi[a] - lo[a]) * i as f64 / (res - 1) as f64;
    (0..res * res)
        .map(|k| {
            let mut p = [0.0; 3];
            p[ua] = coord(k % res, ua);
            p[va] = coord(k / res, va);
            p[fa] = at;
            Vec3::from(p)
        })
        .collect()
}

/// The bounding box of the spring range and swing limit (docs/MODEL.md §3): the reachable
/// workspace lies inside it. Returns (lo, hi), m.
pub fn reachable_box(mech: &Mechanism, design: &Design) -> ([f64; 3], [f64; 3]) {
    let (pmin, pmax) = (design.leg_min(mech), design.leg_max(mech));
    let th = mech.swing_limit_deg.to_radians();
    let s = pmax * th.sin();
    ([-s, -s, pmin * th.cos()], [s, s, pmax])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn grid_index_order_and_ends() {
        let g = Grid::spanning([-1.0, 0.0, 2.0], [1.0, 1.0, 3.0], [3, 2, 5]);
        assert_eq!(g.len(), 30);
        assert_eq!(g.point(0), Vec3::new(-1.0, 0.0, 2.0));
        assert_eq!(g.point(1), Vec3::new(0.0, 0.0, 2.0));
        assert_eq!(g.point(3), Vec3::new(-1.0, 1.0, 2.0));
        assert_eq!(g.point(29), Vec3::new(1.0, 1.0, 3.0));
    }
}
