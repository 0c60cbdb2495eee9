//! Pose terms of a block of positions at once, one array per term ([`TermsBlock`]): the same
//! arithmetic as [`RobotTerms::at`], bit for bit, run over many positions per instruction
//! where the CPU has wide vector units ([`crate::simd`]).

use super::{
    half_lines, pose_k_from, Directions, HalfLines, PoseK, PoseTerms, RobotTerms, Singularity, Vec3,
};
use crate::model::{Mechanism, Requirements};
use crate::simd::{dispatch, entries};

/// Positions per block.
pub const LANES: usize = 64;

/// The [`PoseTerms`] of up to [`LANES`] positions, term by term.
#[derive(Clone)]
pub struct TermsBlock {
    pub(crate) n: usize,
    pub(crate) leg: [f64; LANES],
    pub(crate) len: [[f64; LANES]; 3],
    pub(crate) share: [[f64; LANES]; 3],
    pub(crate) weight: [[f64; LANES]; 3],
    pub(crate) lo: [[f64; LANES]; 3],
    pub(crate) hi: [[f64; LANES]; 3],
    pub(crate) inv_lo: [[f64; LANES]; 3],
    pub(crate) inv_hi: [[f64; LANES]; 3],
    pub(crate) swing_ok: [bool; LANES],
    pub(crate) singular: [Option<Singularity>; LANES],
    /// [`pose_k_and_rest`](super::pose_k_and_rest) of each position ([`TermsBlock::fill_k`]).
    pub(crate) k: [(PoseK, PoseK); LANES],
    /// [`TermsBlock::fill_k`]'s scratch, kept between blocks (not set up again each time).
    half: Option<Box<[HalfLines; LANES]>>,
}

impl Default for TermsBlock {
    fn default() -> Self {
        let z = [[0.0; LANES]; 3];
        TermsBlock {
            n: 0,
            leg: [0.0; LANES],
            len: z,
            share: z,
            weight: z,
            lo: z,
            hi: z,
            inv_lo: z,
            inv_hi: z,
            swing_ok: [false; LANES],
            singular: [None; LANES],
            k: [(PoseK::default(), PoseK::default()); LANES],
            half: None,
        }
    }
}

entries!(fill_body(b: &mut TermsBlock, robot: &RobotTerms, points: &[Vec3]) => fill_generic, fill_avx512, fill_avx2);
entries!(fill_k_body(
    b: &mut TermsBlock,
    mech: &Mechanism,
    ls: f64,
    req: &Requirements,
    h: &mut [HalfLines; LANES]
) => k_generic, k_avx512, k_avx2);

/// The exact-direction terms of `points` into `b`, position by position in one loop the
/// compiler vectorises (no call, no early exit in [`RobotTerms::at`]).
#[inline(always)]
fn fill_body(b: &mut TermsBlock, robot: &RobotTerms, points: &[Vec3]) {
    for (j, p) in points.iter().enumerate() {
        b.set(j, &robot.at(&Directions::Exact, p));
    }
}

/// The [`HalfLines`] of the block's positions at free length `ls` (the loop that vectorises:
/// the divisions), into `h`.
#[inline(always)]
fn fill_k_body(
    b: &mut TermsBlock,
    mech: &Mechanism,
    ls: f64,
    req: &Requirements,
    h: &mut [HalfLines; LANES],
) {
    for (j, h) in h.iter_mut().enumerate().take(b.n) {
        *h = half_lines(mech, ls, &b.get(j), req);
    }
}

impl TermsBlock {
    /// The terms of `points` (at most [`LANES`]) for the direction set `dirs`.
    pub fn fill(&mut self, robot: &RobotTerms, dirs: &Directions, points: &[Vec3]) {
        assert!(points.len() <= LANES, "a block holds {LANES} positions");
        self.n = points.len();
        if let Directions::Sampled(_) = dirs {
            // The direction loop does not vectorise over positions: one at a time.
            for (j, p) in points.iter().enumerate() {
                self.set(j, &robot.at(dirs, p));
            }
            return;
        }
        dispatch!(fill_generic, fill_avx512, fill_avx2, self, robot, points)
    }

    /// [`pose_k_and_rest`] of every position of the block (after [`TermsBlock::fill`]) at free
    /// length `ls`: see [`TermsBlock::k`].
    pub fn fill_k(&mut self, mech: &Mechanism, ls: f64, req: &Requirements) {
        let mut h = (self.half.take()).unwrap_or_else(|| Box::new([HalfLines::default(); LANES]));
        self.half_lines(mech, ls, req, &mut h);
        for (j, h) in h.iter().enumerate().take(self.n) {
            self.k[j] = pose_k_from(mech, ls, &self.get(j), req, h);
        }
        self.half = Some(h);
    }

    fn half_lines(
        &mut self,
        mech: &Mechanism,
        ls: f64,
        req: &Requirements,
        h: &mut [HalfLines; LANES],
    ) {
        dispatch!(k_generic, k_avx512, k_avx2, self, mech, ls, req, h)
    }

    /// [`pose_k`](super::pose_k) of position `j` and its rest requirements' interval.
    #[inline(always)]
    pub fn k(&self, j: usize) -> &(PoseK, PoseK) {
        &self.k[j]
    }

    #[inline(always)]
    fn set(&mut self, j: usize, t: &PoseTerms) {
        self.leg[j] = t.leg;
        for i in 0..3 {
            self.len[i][j] = t.len[i];
            self.share[i][j] = t.share[i];
            self.weight[i][j] = t.weight[i];
            self.lo[i][j] = t.lo[i];
            self.hi[i][j] = t.hi[i];
            self.inv_lo[i][j] = t.inv_lo[i];
            self.inv_hi[i][j] = t.inv_hi[i];
        }
        self.swing_ok[j] = t.swing_ok;
        self.singular[j] = t.singular;
    }

    /// How many positions the block holds.
    pub fn len(&self) -> usize {
        self.n
    }

    pub fn is_empty(&self) -> bool {
        self.n == 0
    }

    /// The terms of the block's position `j`.
    #[inline(always)]
    pub fn get(&self, j: usize) -> PoseTerms {
        let g = |a: &[[f64; LANES]; 3]| [a[0][j], a[1][j], a[2][j]];
        PoseTerms {
            leg: self.leg[j],
            len: g(&self.len),
            share: g(&self.share),
            weight: g(&self.weight),
            lo: g(&self.lo),
            hi: g(&self.hi),
            inv_lo: g(&self.inv_lo),
            inv_hi: g(&self.inv_hi),
            swing_ok: self.swing_ok[j],
            singular: self.singular[j],
        }
    }
}

/// Every block of `points`, filled with its terms and
/// [`pose_k_and_rest`](super::pose_k_and_rest) at free length `ls` — `f(index of the block's
/// first position, block)` — in [`spread_order`]: the reductions over the blocks do not depend
/// on their order, and the envelopes of the sweep's lines see their least lines sooner, so
/// fewer lines pass their filter (`sweep::lines`).
pub fn for_each_block(
    robot: &RobotTerms,
    dirs: &Directions,
    (mech, ls, req): (&Mechanism, f64, &Requirements),
    points: &[Vec3],
    mut f: impl FnMut(usize, &TermsBlock),
) {
    let mut block = TermsBlock::default();
    for b in spread_order(points.len().div_ceil(LANES)) {
        let chunk = &points[b * LANES..((b + 1) * LANES).min(points.len())];
        block.fill(robot, dirs, chunk);
        block.fill_k(mech, ls, req);
        f(b * LANES, &block);
    }
}

/// The numbers 0 … n − 1, each once, coarse to fine: n − 1 − r(i) for i = 0, 1, 2, … where
/// r reverses the bits of i (the van der Corput order), those below n kept — the last, then
/// one halfway, then the quarters, …: every stretch of the order spreads over the whole range.
pub fn spread_order(n: usize) -> impl Iterator<Item = usize> {
    let bits = usize::BITS - n.saturating_sub(1).leading_zeros();
    (0..1usize << bits)
        .map(move |i| match bits {
            0 => i,
            _ => i.reverse_bits() >> (usize::BITS - bits),
        })
        .filter(move |&r| r < n)
        .map(move |r| n - 1 - r)
}

#[cfg(test)]
mod tests {
    use super::spread_order;

    /// Every number once; the last first; any first 2^j of the order fall one in each of 2^j
    /// equal stretches of a power-of-two range (the order spreads from the start).
    #[test]
    fn the_spread_order_visits_each_block_once_coarse_to_fine() {
        for n in 0..300 {
            let mut seen: Vec<usize> = spread_order(n).collect();
            assert_eq!(seen.first().copied(), n.checked_sub(1), "n = {n}");
            seen.sort_unstable();
            assert_eq!(seen, (0..n).collect::<Vec<_>>(), "n = {n}");
        }
        let order: Vec<usize> = spread_order(256).collect();
        for j in 0..=8 {
            let mut stretches: Vec<usize> = order[..1 << j].iter().map(|b| b >> (8 - j)).collect();
            stretches.sort_unstable();
            assert_eq!(
                stretches,
                (0..1 << j).collect::<Vec<_>>(),
                "first {}",
                1 << j
            );
        }
    }
}
