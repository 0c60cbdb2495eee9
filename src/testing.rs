//! What the crate's unit tests share.

/// Marsaglia's xorshift64 generator (13, 7, 17): a fixed, seedable stream of draws for the
/// unit tests' random cases.
pub(crate) struct XorShift(u64);

impl XorShift {
    /// A stream from `seed` (not 0).
    pub fn new(seed: u64) -> XorShift {
        XorShift(seed)
    }

    pub fn next_u64(&mut self) -> u64 {
        let x = &mut self.0;
        *x ^= *x << 13;
        *x ^= *x >> 7;
        *x ^= *x << 17;
        *x
    }

    /// A draw in 0 … m − 1.
    pub fn below(&mut self, m: u64) -> u64 {
        self.next_u64() % m
    }

    /// A draw in [lo, hi) from the top 53 bits.
    pub fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }
}
