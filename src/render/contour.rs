//! Marching squares: the boundary of a region given as a boolean field on a regular grid,
//! as line segments through the edge midpoints between inside and outside samples.

/// Segments (in sample coordinates: u index, v index) separating `inside` cells from the rest,
/// through edge midpoints. `inside` is row-major, `nu` samples per row.
pub fn boundary_segments(inside: &[bool], nu: usize, nv: usize) -> Vec<[(f64, f64); 2]> {
    march(nu, nv, |u, v| inside[v * nu + u], |_, _| 0.5)
}

/// The contour `values = level` (sample coordinates), with crossings interpolated linearly
/// along cell edges; NaN samples count as below the level.
pub fn level_segments(values: &[f64], nu: usize, nv: usize, level: f64) -> Vec<[(f64, f64); 2]> {
    let at = |k: usize| values[k];
    march(
        nu,
        nv,
        |u, v| at(v * nu + u) >= level,
        |a, b| {
            let (va, vb) = (at(a), at(b));
            let t = (level - va) / (vb - va);
            if t.is_finite() {
                t.clamp(0.0, 1.0)
            } else {
                0.5
            }
        },
    )
}

/// Marching squares: `inside(u, v)` classifies samples; `frac(a, b)` places the crossing on
/// the edge from sample index a to b (0 at a, 1 at b).
fn march(
    nu: usize,
    nv: usize,
    inside: impl Fn(usize, usize) -> bool,
    frac: impl Fn(usize, usize) -> f64,
) -> Vec<[(f64, f64); 2]> {
    let mut out = Vec::new();
    if nu < 2 || nv < 2 {
        return out;
    }
    for v in 0..nv - 1 {
        for u in 0..nu - 1 {
            let (uf, vf) = (u as f64, v as f64);
            // Corners: a (u, v), b (u+1, v), c (u+1, v+1), d (u, v+1).
            let code = (inside(u, v) as u8)
                | (inside(u + 1, v) as u8) << 1
                | (inside(u + 1, v + 1) as u8) << 2
                | (inside(u, v + 1) as u8) << 3;
            if code == 0 || code == 15 {
                continue;
            }
            let (ia, ib, ic, id) = (
                v * nu + u,
                v * nu + u + 1,
                (v + 1) * nu + u + 1,
                (v + 1) * nu + u,
            );
            let bottom = (uf + frac(ia, ib), vf);
            let right = (uf + 1.0, vf + frac(ib, ic));
            let top = (uf + 1.0 - frac(ic, id), vf + 1.0);
            let left = (uf, vf + 1.0 - frac(id, ia));
            let segs: &[[(f64, f64); 2]] = match code {
                1 | 14 => &[[left, bottom]],
                2 | 13 => &[[bottom, right]],
                3 | 12 => &[[left, right]],
                4 | 11 => &[[right, top]],
                6 | 9 => &[[bottom, top]],
                7 | 8 => &[[left, top]],
                5 => &[[left, top], [bottom, right]],
                10 => &[[left, bottom], [right, top]],
                _ => unreachable!("4-bit code"),
            };
            out.extend_from_slice(segs);
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_disc_has_a_closed_boundary_of_the_right_length() {
        let n = 101;
        let r = 30.0;
        let inside: Vec<bool> = (0..n * n)
            .map(|k| {
                let (u, v) = ((k % n) as f64 - 50.0, (k / n) as f64 - 50.0);
                u * u + v * v <= r * r
            })
            .collect();
        let segs = boundary_segments(&inside, n, n);
        let len: f64 = segs
            .iter()
            .map(|[a, b]| ((a.0 - b.0).powi(2) + (a.1 - b.1).powi(2)).sqrt())
            .sum();
        let circ = 2.0 * std::f64::consts::PI * r;
        assert!((len - circ).abs() / circ < 0.1, "{len} vs {circ}");
        assert!(boundary_segments(&[true; 16], 4, 4).is_empty());
    }

    #[test]
    fn level_crossings_are_interpolated() {
        // f(u, v) = u on a 5 × 3 grid: the level 1.25 is the vertical line u = 1.25.
        let vals: Vec<f64> = (0..15).map(|k| (k % 5) as f64).collect();
        let segs = level_segments(&vals, 5, 3, 1.25);
        assert_eq!(segs.len(), 2);
        for s in &segs {
            for p in s {
                assert!((p.0 - 1.25).abs() < 1e-12, "{p:?}");
            }
        }
    }
}
