//! File formats and safe output: position CSV input, atomic writes.

pub mod atomic;
pub mod blocks;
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
    let mut s = String::new();
    push_num(&mut s, v);
    s
}

/// [`num`] appended to `out` (no allocation of its own: for the CSV writers' hot loops).
/// (`ryu` would be faster, but its digits differ from the standard library's in ties, e.g.
/// 1658206780088562.2 against …562.3: the files keep the standard digits.)
pub fn push_num(out: &mut String, v: f64) {
    use std::fmt::Write;
    let a = v.abs();
    let _ = if v == 0.0 || !v.is_finite() || (1e-5..1e16).contains(&a) {
        write!(out, "{v}")
    } else {
        write!(out, "{v:e}")
    };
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
