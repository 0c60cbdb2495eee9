//! Marching squares: the boundary of a region given as a boolean field on a regular grid,
//! as line segments through the edge midpoints between inside and outside samples.

/// Segments (in sample coordinates: u index, v index) separating `inside` cells from the rest.
/// `inside` is row-major, `nu` samples per row.
pub fn boundary_segments(inside: &[bool], nu: usize, nv: usize) -> Vec<[(f64, f64); 2]> {
    let mut out = Vec::new();
    if nu < 2 || nv < 2 {
        return out;
    }
    let at = |u: usize, v: usize| inside[v * nu + u];
    for v in 0..nv - 1 {
        for u in 0..nu - 1 {
            let (uf, vf) = (u as f64, v as f64);
            // Corners: a (u, v), b (u+1, v), c (u+1, v+1), d (u, v+1).
            let code = (at(u, v) as u8)
                | (at(u + 1, v) as u8) << 1
                | (at(u + 1, v + 1) as u8) << 2
                | (at(u, v + 1) as u8) << 3;
            let bottom = (uf + 0.5, vf);
            let right = (uf + 1.0, vf + 0.5);
            let top = (uf + 0.5, vf + 1.0);
            let left = (uf, vf + 0.5);
            let segs: &[[(f64, f64); 2]] = match code {
                0 | 15 => &[],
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
}
