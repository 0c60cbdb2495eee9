//! Numbers as wsmap writes them: shortest round-trip digits for data files, a few readable
//! digits for messages, byte sizes. A leaf (the standard library and `ryu` only), used by the
//! model's messages, the writers and the user interface alike.

/// Formats an f64 in its shortest round-trip form (`NaN`, `inf`, `-inf` for non-finite): plain
/// digits for magnitudes in [1e-5, 1e16) and zero, else with an exponent (`1e300`, `2.5e-12`,
/// never 300 digits), as Python's `repr` does.
pub fn num(v: f64) -> String {
    let mut s = String::new();
    push_num(&mut s, v);
    s
}

/// [`num`] appended to `out` (no allocation of its own: for the CSV writers' hot loops).
///
/// The digits are the standard library's (`{v}`: the shortest string that reads back as the
/// value, the closest such string to it). `ryu` finds the same string three times faster
/// except where two shortest strings are equally close, which it breaks the other way
/// (2621015684861.03125: std `…861.0313`, ryu `…861.0312`); so it is used only where no tie
/// can occur: a tie (or a string on the edge of the rounding interval) needs an exact decimal
/// expansion of at most 18 significant digits, and a value of at least 1e-5 with 24 or more
/// binary fractional digits (m 2^-k, m odd, k ≥ 24) has at least k − 4 > 18.
pub fn push_num(out: &mut String, v: f64) {
    use std::fmt::Write;
    let a = v.abs();
    if (1e-5..1e15).contains(&a) && binary_fraction_digits(v) >= 24 {
        let mut buf = ryu::Buffer::new();
        let s = buf.format_finite(v);
        out.push_str(s.strip_suffix(".0").unwrap_or(s));
        return;
    }
    let _ = if v == 0.0 || !v.is_finite() || (1e-5..1e16).contains(&a) {
        write!(out, "{v}")
    } else {
        write!(out, "{v:e}")
    };
}

/// [`push_num`] with a memory of the values it wrote: a table indexed by a hash of a value's
/// bits keeps the text last written from its slot; a value whose bits are its slot's is copied
/// from there, any other formatted and kept in its place. The text is push_num's whatever the
/// values; fast where values recur (a sweep's k values, its L_s, the task points where the
/// extremes lie: most of `sweep.csv`'s numbers).
pub struct NumCache {
    /// Each slot's value bits and text (empty: the slot holds nothing yet).
    slots: Vec<(u64, String)>,
}

impl NumCache {
    /// Slots in the table (a power of two): room for a few thousand recurring values.
    const SLOTS: usize = 2048;

    pub fn new() -> NumCache {
        NumCache {
            slots: vec![(0, String::new()); Self::SLOTS],
        }
    }

    /// [`push_num`]`(out, v)`.
    pub fn push(&mut self, out: &mut String, v: f64) {
        let bits = v.to_bits();
        // Fibonacci hashing: the top bits of the product depend on every bit of the value.
        let i = (bits.wrapping_mul(0x9E37_79B9_7F4A_7C15) >> 53) as usize & (Self::SLOTS - 1);
        let (slot_bits, text) = &mut self.slots[i];
        if !text.is_empty() && *slot_bits == bits {
            out.push_str(text);
            return;
        }
        let start = out.len();
        push_num(out, v);
        *slot_bits = bits;
        text.clear();
        text.push_str(&out[start..]);
    }
}

impl Default for NumCache {
    fn default() -> Self {
        NumCache::new()
    }
}

/// A size in bytes for people: `3.2 GiB`, `64 MiB`, `12 kiB` (never "0.0 GiB").
pub fn size(bytes: f64) -> String {
    let (kib, mib, gib) = (1024.0, 1024.0 * 1024.0, 1024.0 * 1024.0 * 1024.0);
    if bytes >= gib {
        format!("{:.1} GiB", bytes / gib)
    } else if bytes >= mib {
        format!("{:.0} MiB", bytes / mib)
    } else {
        format!("{:.0} kiB", (bytes / kib).max(1.0))
    }
}

/// A number for people (stderr lines): 7 significant digits at most, trailing zeros dropped,
/// plain between 1e-4 and 1e6, scientific beyond (`187901.7`, `1.299218e18`, `0.0001234`).
/// Files keep [`num`]'s full precision.
pub fn readable(v: f64) -> String {
    let a = v.abs();
    if v == 0.0 || !v.is_finite() {
        return num(v);
    }
    let trim = |s: &str| {
        if s.contains('.') {
            s.trim_end_matches('0').trim_end_matches('.').to_string()
        } else {
            s.to_string()
        }
    };
    let sci = || {
        let s = format!("{v:.6e}");
        let (m, e) = s.split_once('e').unwrap_or((&s, "0"));
        format!("{}e{e}", trim(m))
    };
    if !(1e-4..1e6).contains(&a) {
        return sci();
    }
    let decimals = (6 - a.log10().floor() as i32).max(0) as usize;
    let s = trim(&format!("{v:.decimals$}"));
    // 999999.96 rounds to 1000000: said the scientific way, as every value from 1e6 on.
    if s.parse::<f64>().is_ok_and(|x| x.abs() >= 1e6) {
        return sci();
    }
    s
}

/// k of a finite nonzero `v` = m 2^-k with m odd: its digits after the binary point.
fn binary_fraction_digits(v: f64) -> i64 {
    let bits = v.to_bits();
    let exp = ((bits >> 52) & 0x7ff) as i64;
    let frac = bits & ((1u64 << 52) - 1);
    let (m, e) = if exp == 0 {
        (frac, -1074)
    } else {
        (frac | 1 << 52, exp - 1075)
    };
    -(e + i64::from(m.trailing_zeros()))
}

#[cfg(test)]
mod tests {
    #[test]
    fn sizes_never_read_zero() {
        assert_eq!(super::size(3725.3 * (1u64 << 30) as f64), "3725.3 GiB");
        assert_eq!(super::size(64.0 * (1u64 << 20) as f64), "64 MiB");
        assert_eq!(super::size(12.0 * 1024.0), "12 kiB");
        assert_eq!(super::size(5.0), "1 kiB");
    }

    #[test]
    fn readable_numbers_have_at_most_seven_digits() {
        for (v, want) in [
            (1299217885395792128.0, "1.299218e18"),
            (187901.70990000001, "187901.7"),
            (1130.7894968150547, "1130.789"),
            (0.33999999999999997, "0.34"),
            (0.7, "0.7"),
            (0.0, "0"),
            (1e6, "1e6"),
            (999999.94, "999999.9"),
            (-41.18, "-41.18"),
            (0.000012345678, "1.234568e-5"),
            (2.5e-300, "2.5e-300"),
        ] {
            assert_eq!(super::readable(v), want, "{v}");
        }
    }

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

    /// The cache writes push_num's text: values that recur (hits), values whose slots collide
    /// (the same slot, other bits: misses that replace), NaN payloads, signed zeros and long texts.
    #[test]
    fn the_cache_writes_what_push_num_writes() {
        let mut cache = super::NumCache::new();
        let mut rng = crate::testing::XorShift::new(0x2545_F491_4F6C_DD1D);
        let recurring: Vec<f64> = (0..300)
            .map(|i| 200.0 + 92.063_492_063_492_06 * i as f64)
            .collect();
        let odd = [
            f64::NAN,
            f64::from_bits(0x7ff8_0000_0000_0001),
            -0.0,
            0.0,
            f64::INFINITY,
            -2.2250738585072014e-308,
            -1.2345678901234567e-300,
            -0.000012345678901234567,
        ];
        let (mut hits, mut writes) = (0, 0);
        for i in 0..200_000u64 {
            let r = rng.next_u64();
            let v = match i % 4 {
                0 | 1 => recurring[(r % 300) as usize],
                2 => f64::from_bits(r),
                _ => odd[(r % odd.len() as u64) as usize],
            };
            let (mut a, mut b) = (String::from("x,"), String::from("x,"));
            let before = cache
                .slots
                .iter()
                .filter(|s| !s.1.is_empty() && s.0 == v.to_bits())
                .count();
            cache.push(&mut a, v);
            super::push_num(&mut b, v);
            assert_eq!(a, b, "{v:e} ({:#x})", v.to_bits());
            hits += before;
            writes += 1;
        }
        assert!(hits > writes / 3, "{hits} hits of {writes}");
    }

    /// The fast path gives the standard library's text: random bit patterns, values spread
    /// over the magnitudes, decimal steps, fractions, and short mantissas at every scale
    /// (where ryu and std break ties differently, e.g. 2621015684861.03125).
    #[test]
    fn numbers_match_the_standard_library() {
        fn standard(v: f64) -> String {
            let a = v.abs();
            if v == 0.0 || !v.is_finite() || (1e-5..1e16).contains(&a) {
                format!("{v}")
            } else {
                format!("{v:e}")
            }
        }
        let mut rng = crate::testing::XorShift::new(0x9E37_79B9_7F4A_7C15);
        let mut next = || rng.next_u64();
        assert_eq!(
            super::num(2621015684861.0 + 1.0 / 32.0),
            "2621015684861.0313"
        );
        for i in 0..600_000u64 {
            let r = next();
            let v = match i % 6 {
                0 => f64::from_bits(r),
                1 => {
                    let e = (r >> 52) as f64 / 4096.0 * 20.0 - 5.0;
                    (1.0 + (r & ((1 << 52) - 1)) as f64 / (1u64 << 52) as f64) * 10f64.powf(e)
                }
                2 => ((r % 2_000_000) as f64 - 1e6) * 1e-3,
                3 => (r % 100_000) as f64 / 7.0,
                4 => ((r >> 10) as f64) * 2f64.powi(-((r >> 58) as i32) - 10),
                _ => ((r >> 40) as f64 + 0.5) * 2f64.powi((r % 60) as i32 - 30),
            };
            assert_eq!(super::num(v), standard(v), "{v:e}");
        }
    }
}
