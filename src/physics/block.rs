//! Pose terms of a block of positions at once, one array per term ([`TermsBlock`]): the same
//! arithmetic as [`RobotTerms::at`], bit for bit, run over many positions per instruction
//! where the CPU has wide vector units ([`crate::simd`]).

use super::{
    pose_k_fold, Directions, KConstants, KFold, PoseK, PoseTerms, RobotTerms, Singularity, Vec3,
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
    /// [`pose_k_and_rest`](super::pose_k_and_rest) of each position, its [`PoseK`] and then
    /// that of its rest requirements ([`TermsBlock::fill_k`], [`TermsBlock::k`]).
    k: [KLanes; 2],
}

/// The [`KFold`]s of a block's positions, field by field.
#[derive(Clone, Copy)]
pub(crate) struct KLanes {
    pub lo: [f64; LANES],
    pub lo_strict: [f64; LANES],
    pub hi: [f64; LANES],
    pub hi_strict: [f64; LANES],
    pub never: [f64; LANES],
}

impl KLanes {
    /// Every lane 0.
    pub(crate) const ZERO: KLanes = KLanes {
        lo: [0.0; LANES],
        lo_strict: [0.0; LANES],
        hi: [0.0; LANES],
        hi_strict: [0.0; LANES],
        never: [0.0; LANES],
    };

    #[inline(always)]
    fn set(&mut self, j: usize, k: KFold) {
        self.lo[j] = k.lo;
        self.lo_strict[j] = k.lo_strict;
        self.hi[j] = k.hi;
        self.hi_strict[j] = k.hi_strict;
        self.never[j] = k.never;
    }

    /// Lane `j`'s [`PoseK`].
    #[inline(always)]
    pub(crate) fn get(&self, j: usize) -> PoseK {
        KFold {
            lo: self.lo[j],
            lo_strict: self.lo_strict[j],
            hi: self.hi[j],
            hi_strict: self.hi_strict[j],
            never: self.never[j],
        }
        .pose_k()
    }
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
            k: [KLanes::ZERO; 2],
        }
    }
}

entries!(fill_body(b: &mut TermsBlock, robot: &RobotTerms, points: &[Vec3]) => fill_generic, fill_avx512, fill_avx2);
entries!(fill_k_body(b: &mut TermsBlock, c: &KConstants) => k_generic, k_avx512, k_avx2);

/// The exact-direction terms of `points` into `b`, position by position in one loop the
/// compiler vectorises (no call, no early exit in [`RobotTerms::at`]).
#[inline(always)]
fn fill_body(b: &mut TermsBlock, robot: &RobotTerms, points: &[Vec3]) {
    for (j, p) in points.iter().enumerate() {
        b.set(j, &robot.at(&Directions::Exact, p));
    }
}

/// [`pose_k_fold`] of every lane of the block with constants `c`, in one loop the compiler
/// vectorises (no branch in it); lanes past the block's positions hold numbers of no use.
#[inline(always)]
fn fill_k_body(b: &mut TermsBlock, c: &KConstants) {
    for j in 0..LANES {
        let (k, rest) = pose_k_fold(c, &b.get(j));
        b.k[0].set(j, k);
        b.k[1].set(j, rest);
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

    /// Terms computed elsewhere (at most [`LANES`]), as [`TermsBlock::fill`] would hold them.
    pub fn fill_from(&mut self, terms: &[PoseTerms]) {
        assert!(terms.len() <= LANES, "a block holds {LANES} positions");
        self.n = terms.len();
        for (j, t) in terms.iter().enumerate() {
            self.set(j, t);
        }
    }

    /// [`pose_k_and_rest`] of every position of the block (after [`TermsBlock::fill`]) at free
    /// length `ls`: see [`TermsBlock::k`].
    pub fn fill_k(&mut self, mech: &Mechanism, ls: f64, req: &Requirements) {
        let c = KConstants::of(mech, ls, req);
        dispatch!(k_generic, k_avx512, k_avx2, self, &c)
    }

    /// [`pose_k`](super::pose_k) of position `j` and its rest requirements' interval.
    #[inline(always)]
    pub fn k(&self, j: usize) -> (PoseK, PoseK) {
        (self.k[0].get(j), self.k[1].get(j))
    }

    /// The same of every lane, field by field: the [`pose_k`](super::pose_k) lanes, then the
    /// rest requirements'.
    #[inline(always)]
    pub(crate) fn k_lanes(&self) -> &[KLanes; 2] {
        &self.k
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

/// Every block of `n` positions, filled with its terms and
/// [`pose_k_and_rest`](super::pose_k_and_rest) at free length `ls` — `f(index of the block's
/// first position, block)` — in [`spread_order`]: the reductions over the blocks do not depend
/// on their order, and the envelopes of the sweep's lines see their least lines sooner, so
/// fewer lines pass their filter (`sweep::lines`). `positions(state, first, out)` writes
/// positions `first`, `first + 1`, … into `out` (as many as it holds, at most [`LANES`]);
/// `state` goes to both (what the positions' source says of a block beside them).
pub fn for_each_block<S>(
    robot: &RobotTerms,
    dirs: &Directions,
    (mech, ls, req): (&Mechanism, f64, &Requirements),
    (n, state): (usize, &mut S),
    positions: impl Fn(&mut S, usize, &mut [Vec3]),
    mut f: impl FnMut(&mut S, usize, &TermsBlock),
) {
    let mut block = TermsBlock::default();
    let mut points = [Vec3::zeros(); LANES];
    for b in spread_order(n.div_ceil(LANES)) {
        let chunk = &mut points[..LANES.min(n - b * LANES)];
        positions(state, b * LANES, chunk);
        block.fill(robot, dirs, chunk);
        block.fill_k(mech, ls, req);
        f(state, b * LANES, &block);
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
