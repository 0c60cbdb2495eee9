//! Acceleration direction sets: the Fibonacci sphere and user lists of unit vectors.

use crate::error::{Error, Result};
use crate::physics::Vec3;
use std::path::Path;

/// N nearly uniform unit vectors on the sphere (Fibonacci / golden-angle lattice):
/// z_j = 1 − (2j + 1)/N, φ_j = j · π (3 − √5), j = 0..N.
pub fn fibonacci_sphere(n: usize) -> Vec<Vec3> {
    let golden = std::f64::consts::PI * (3.0 - 5f64.sqrt());
    (0..n)
        .map(|j| {
            let z = 1.0 - (2 * j + 1) as f64 / n as f64;
            let r = (1.0 - z * z).max(0.0).sqrt();
            let (s, c) = (j as f64 * golden).sin_cos();
            Vec3::new(r * c, r * s, z)
        })
        .collect()
}

/// Checks and normalises a user list of directions; a zero or non-finite vector is an error
/// naming its index (`what` names the source, e.g. the file).
pub fn normalised(dirs: &[Vec3], what: &str) -> Result<Vec<Vec3>> {
    if dirs.is_empty() {
        return Err(Error::input(format!("{what}: the direction list is empty")));
    }
    dirs.iter()
        .enumerate()
        .map(|(j, d)| {
            let n = d.norm();
            if !n.is_finite() || n < 1e-12 {
                Err(Error::input(format!(
                    "{what}: direction {} = ({}, {}, {}) is not a non-zero finite vector",
                    j + 1,
                    d.x,
                    d.y,
                    d.z
                )))
            } else {
                Ok(d / n)
            }
        })
        .collect()
}

/// Reads directions from a CSV file with header `x,y,z` (any length; normalised on read).
pub fn read_directions(path: &Path) -> Result<Vec<Vec3>> {
    let pts = crate::io::points::read_points(path)?;
    normalised(&pts, &path.display().to_string())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fibonacci_vectors_are_unit_and_balanced() {
        for n in [1, 2, 7, 256] {
            let d = fibonacci_sphere(n);
            assert_eq!(d.len(), n);
            for v in &d {
                assert!((v.norm() - 1.0).abs() < 1e-14);
            }
        }
        let d = fibonacci_sphere(4096);
        let mean: Vec3 = d.iter().sum::<Vec3>() / d.len() as f64;
        assert!(mean.norm() < 1e-3, "mean {mean}");
    }

    #[test]
    fn user_lists_are_normalised_and_zero_vectors_refused() {
        let d = normalised(&[Vec3::new(0.0, 0.0, 2.0)], "t").unwrap();
        assert_eq!(d[0], Vec3::new(0.0, 0.0, 1.0));
        assert!(normalised(&[Vec3::zeros()], "t").is_err());
        assert!(normalised(&[], "t").is_err());
    }
}
