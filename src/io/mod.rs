//! File formats and safe output: position CSV input, atomic writes.

pub mod atomic;
pub mod npy;
pub mod outdir;
pub mod points;
pub mod staging;
pub mod vti;

pub use atomic::AtomicFile;

/// Formats an f64 in its shortest round-trip form (`NaN`, `inf`, `-inf` for non-finite): plain
/// digits for magnitudes in [1e-5, 1e16) and zero, else with an exponent (`1e300`, `2.5e-12`,
/// never 300 digits), as Python's `repr` does.
pub fn num(v: f64) -> String {
    let a = v.abs();
    if v == 0.0 || !v.is_finite() || (1e-5..1e16).contains(&a) {
        format!("{v}")
    } else {
        format!("{v:e}")
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn numbers_are_short_and_round_trip() {
        for (v, s) in [
            (1e300, "1e300"),
            (-2.5e-12, "-2.5e-12"),
            (0.1, "0.1"),
            (1300.0, "1300"),
            (-41.18262700326492, "-41.18262700326492"),
            (f64::NAN, "NaN"),
        ] {
            assert_eq!(super::num(v), s);
            if v.is_finite() {
                assert_eq!(s.parse::<f64>().unwrap(), v);
            }
        }
        assert!(super::num(f64::MAX).len() < 30);
    }
}
