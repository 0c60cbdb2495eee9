//! Sweep rows from the per-position lines in k (docs/MODEL.md §7; see [`super::design`]): at one
//! L_s every group's T_lo, T_hi and capability term is a line in k, so over the task
//! T_min(k) is the lower envelope of lines, T_max(k) the upper envelope and accel_min(k) the
//! lower envelope of the capability lines, and the counts of reachable and feasible points are
//! counts of intervals containing k. One L_s with P task points and K values of k costs about
//! P tests of a few comparisons (the lines that cannot be least anywhere, [`Envelope`]) plus K
//! per line that can, and the interval counts, instead of the brute force's P · K evaluations.
//!
//! The envelope only chooses *which* poses can be extreme at each k: the least line's and the
//! few within a rounding slack of it. Their values are then computed by the brute force's own
//! formula (`physics::candidate_tensions`) and the brute force's choice among them kept, so
//! rows equal the brute force's to the last bit, values and positions, ties included (the
//! mirror-image poses of a symmetric task tie to rounding). Where a quantity is not a line (a
//! capability term whose rate is 0: ±∞ by the sign of the margin, possible with sampled
//! direction sets) the L_s falls back to the brute force. Test: tests/design.rs holds both
//! equal, byte for byte, on random grids.

use super::design::{group_constraints, rest_constraint, KInterval};
use super::rows::Row;
use super::task::TaskPoses;
use super::SweepPlan;
use crate::backend::reduce::{CandidateReduction, NO_INDEX};
use crate::model::Design;
use crate::physics::block::{KLanes, TermsBlock, LANES};
use crate::physics::{
    candidate_tensions, evaluate_candidate, in_spring_range, spring_extension, spring_force,
    RobotTerms, Vec3,
};
use crate::simd::{dispatch, entries};

/// The least of many lines v(k) = slope k + icpt at each of the ascending k values: the pose
/// of the least line there and of the few lines within a rounding slack of it (lines come in
/// any pose order, [`LsLines::add_block`]). The rows evaluate these candidates by the
/// brute force's own formula and keep the brute force's choice among them ([`Envelope::poses`]):
/// the same pose, so the same bits, unless more than [`NEAR`] other poses come that close.
///
/// A line is evaluated at every k only when it may come within the slack of the least values
/// somewhere: the judges, the least lines at [`JUDGES`] evenly placed k values, bound the least
/// values from above by their own lower envelope U(k) (each judge is one of the lines), and a
/// line more than the slack above U at the ends of the k range and at U's corners (where two
/// judges cross) is so everywhere between (a line minus a concave polyline is convex: its least
/// is at a corner or an end). On a task nearly every line falls so, after a handful of
/// comparisons, a whole block of lines at a time ([`Envelope::push_block`]).
struct Envelope {
    ks: Vec<f64>,
    least: Vec<f64>,
    at: Vec<u32>,
    /// Other poses whose lines came within the slack of the least value at each k, and their
    /// values ((+∞, [`NO_INDEX`]) where none).
    near: Vec<[(f64, u32); NEAR]>,
    /// The judges' lines (slope, intercept), where any.
    judges: [Option<(f64, f64)>; JUDGES],
    /// Where U is tested and its value there: the ends and the crossings of two judges within
    /// the range (unused places repeat the first).
    test_k: [f64; TESTS],
    test_u: [f64; TESTS],
    /// How many of the test places are U's own (the first; the others repeat the first).
    n_tests: usize,
    /// How far above U a line may be and still count: [`TIE`] times U's largest magnitude.
    slack: f64,
}

/// The judges of an [`Envelope`], and the places U is tested (both ends and every crossing).
const JUDGES: usize = 3;
const TESTS: usize = 2 + JUDGES * (JUDGES - 1) / 2;
/// Poses kept beside the least one at each k, and how close (relative to the values) their
/// lines must come: far wider than the rounding of a line or of the brute force's formula
/// (a few units in the last place), far narrower than any real difference.
const NEAR: usize = 3;
const TIE: f64 = 1e-12;

impl Envelope {
    fn new(ks: &[f64]) -> Envelope {
        Envelope {
            ks: ks.to_vec(),
            least: vec![f64::INFINITY; ks.len()],
            at: vec![NO_INDEX; ks.len()],
            near: vec![[(f64::INFINITY, NO_INDEX); NEAR]; ks.len()],
            judges: [None; JUDGES],
            // No line yet: none is rejected.
            test_k: [ks.first().copied().unwrap_or(0.0); TESTS],
            test_u: [f64::INFINITY; TESTS],
            n_tests: 1,
            slack: 0.0,
        }
    }

    /// Whether the line may come within the slack of the least value at some k (it is not
    /// more than the slack above U everywhere).
    #[inline(always)]
    fn may_lower(&self, slope: f64, icpt: f64) -> bool {
        !above_u::<TESTS>((slope, icpt), &self.test_k, &self.test_u, self.slack)
    }

    /// Adds a line of pose `at` (finite: singular poses have none).
    #[inline(always)]
    fn push(&mut self, slope: f64, icpt: f64, at: u32) {
        if self.may_lower(slope, icpt) {
            self.take(slope, icpt, at);
        }
    }

    /// The line at every k; a judge where it is the least line at the judge's k.
    #[inline(never)]
    fn take(&mut self, slope: f64, icpt: f64, at: u32) {
        let n = self.ks.len();
        if n == 0 {
            return;
        }
        let places: [usize; JUDGES] = std::array::from_fn(|j| j * (n - 1) / (JUDGES - 1));
        let before = places.map(|i| self.least[i]);
        let slack = self.slack;
        // Which k the line comes within the slack of (one comparison each, without branches),
        // a chunk at a time; the candidates' bookkeeping only there.
        const CHUNK: usize = 64;
        for from in (0..n).step_by(CHUNK) {
            let to = (from + CHUNK).min(n);
            let mut hit = [false; CHUNK];
            let (ks, least) = (&self.ks[from..to], &self.least[from..to]);
            if !within_slack(ks, least, (slope, icpt, slack), &mut hit) {
                continue;
            }
            for i in (from..to).filter(|&i| hit[i - from]) {
                let v = slope * self.ks[i] + icpt;
                let (least, pose, near) = (&mut self.least[i], &mut self.at[i], &mut self.near[i]);
                if v < *least {
                    // The old least stays a candidate if it is still within the slack.
                    let old = (*least, *pose);
                    (*least, *pose) = (v, at);
                    for c in near.iter_mut() {
                        if c.0 > v + slack || c.1 == at {
                            *c = (f64::INFINITY, NO_INDEX);
                        }
                    }
                    if old.1 != NO_INDEX && old.1 != at && old.0 <= v + slack {
                        keep_near(near, old);
                    }
                } else if at != *pose {
                    keep_near(near, (v, at));
                }
            }
        }
        let mut changed = false;
        for (n, &i) in places.iter().enumerate() {
            if self.least[i] < before[n] {
                self.judges[n] = Some((slope, icpt));
                changed = true;
            }
        }
        if changed {
            self.retest();
        }
    }

    /// U's test places and values, and the slack, from the judges.
    fn retest(&mut self) {
        let (a, b) = (self.ks[0], self.ks[self.ks.len() - 1]);
        let judges = self.judges;
        let u = |k: f64| {
            judges
                .iter()
                .flatten()
                .map(|&(s, c)| s * k + c)
                .fold(f64::INFINITY, f64::min)
        };
        // The ends, then every crossing of two judges within the range (at most TESTS places).
        let mut places = [a; TESTS];
        places[1] = b;
        let mut n_places = 2;
        for (x, &(s1, c1)) in judges
            .iter()
            .enumerate()
            .filter_map(|(x, j)| Some((x, j.as_ref()?)))
        {
            for &(s2, c2) in judges[x + 1..].iter().flatten() {
                let k = (c2 - c1) / (s1 - s2);
                if k > a && k < b {
                    places[n_places] = k;
                    n_places += 1;
                }
            }
        }
        self.test_k = places;
        self.test_u = places.map(u);
        self.n_tests = n_places;
        let scale = self.test_u.iter().fold(0.0f64, |m, u| m.max(u.abs()));
        self.slack = TIE * scale;
    }

    /// Adds the first `rows` lines (in that order) of each pose of a block, pose `at[j]` its
    /// j-th (ascending); `live`: the poses that have lines. The test against U runs over the whole
    /// block at once with U and the slack as the block found them (a U bounds the least values
    /// from above for good), then again, line by line, for the few that pass.
    fn push_block(&mut self, lines: &BlockLines, rows: usize, live: &[bool; LANES], at: &[u32]) {
        let mut may = [0u8; LANES];
        let (k, u) = (&self.test_k, &self.test_u);
        may_lower_block(lines, rows, (k, u, self.n_tests), self.slack, &mut may);
        // The poses with a line that may lower (eight at a time: mostly none), then those.
        for (j, &l) in live.iter().enumerate() {
            may[j] &= 0u8.wrapping_sub(u8::from(l));
        }
        for (c, eight) in may.chunks_exact(8).enumerate() {
            if u64::from_ne_bytes(eight.try_into().expect("eight bytes")) == 0 {
                continue;
            }
            for (j, &m) in (8 * c..).zip(eight).filter(|(_, &m)| m != 0) {
                self.push_lines(lines, rows, j, m, at[j]);
            }
        }
    }

    /// Pushes the lines r of pose `at` (its place `j` in the block) whose bit r of `m` is set.
    fn push_lines(&mut self, lines: &BlockLines, rows: usize, j: usize, m: u8, at: u32) {
        for r in 0..rows {
            if m & (1 << r) != 0 {
                self.push(lines.slope[r][j], lines.icpt[r][j], at);
            }
        }
    }

    /// The candidate poses at each k (the ascending k values of [`Envelope::new`]): the least
    /// line's first, then the near ones ([`NO_INDEX`] where none).
    fn poses(self) -> Vec<[u32; 1 + NEAR]> {
        self.at
            .iter()
            .zip(&self.near)
            .map(|(&at, near)| {
                let mut c = [NO_INDEX; 1 + NEAR];
                c[0] = at;
                for (c, n) in c[1..].iter_mut().zip(near) {
                    *c = n.1;
                }
                c
            })
            .collect()
    }
}

entries!(within_slack_body(
    ks: &[f64],
    least: &[f64],
    line: (f64, f64, f64),
    hit: &mut [bool; 64]
) -> bool => within_slack_generic, within_slack_avx512, within_slack_avx2);

/// Whether the line (slope, intercept) comes within `slack` of `least` at `ks` (at most 64 of
/// them), and where: `hit`. In the widest build the CPU runs.
fn within_slack(ks: &[f64], least: &[f64], line: (f64, f64, f64), hit: &mut [bool; 64]) -> bool {
    dispatch!(
        within_slack_generic,
        within_slack_avx512,
        within_slack_avx2,
        ks,
        least,
        line,
        hit
    )
}

#[inline(always)]
fn within_slack_body(
    ks: &[f64],
    least: &[f64],
    (slope, icpt, slack): (f64, f64, f64),
    hit: &mut [bool; 64],
) -> bool {
    let mut any = false;
    for ((h, &k), &l) in hit.iter_mut().zip(ks).zip(least) {
        *h = slope * k + icpt <= l + slack;
        any |= *h;
    }
    any
}

/// Whether `v` is zero (either sign) at some place where `live`: first whether it is anywhere
/// (one pass the compiler vectorises; mostly not), then where.
fn zero_where(live: &[bool; LANES], v: &[f64; LANES]) -> bool {
    let mut anywhere = false;
    for &x in v {
        anywhere |= x == 0.0;
    }
    anywhere && live.iter().zip(v).any(|(&l, &x)| l && x == 0.0)
}

/// Keeps candidate `c` among the near ones of a k: in a free place, else in place of the one
/// with the largest value if `c`'s is smaller.
fn keep_near(near: &mut [(f64, u32); NEAR], c: (f64, u32)) {
    if near.iter().any(|n| n.1 == c.1) {
        return;
    }
    let worst = (0..NEAR)
        .max_by(|&x, &y| near[x].0.total_cmp(&near[y].0))
        .expect("NEAR > 0");
    if c.0 < near[worst].0 {
        near[worst] = c;
    }
}

/// Up to six lines of each pose of a block, line by line ([`block_lines`]).
#[derive(Clone, Copy)]
struct BlockLines {
    slope: [[f64; LANES]; 6],
    icpt: [[f64; LANES]; 6],
}

impl Default for BlockLines {
    fn default() -> Self {
        BlockLines {
            slope: [[0.0; LANES]; 6],
            icpt: [[0.0; LANES]; 6],
        }
    }
}

entries!(block_lines_body(
    cfg: &crate::model::Config,
    ls: f64,
    b: &TermsBlock,
    out: &mut [BlockLines; 3]
) => block_lines_generic, block_lines_avx512, block_lines_avx2);

entries!(may_lower_body<const T: usize, const R: usize>(
    lines: &BlockLines,
    k: &[f64; TESTS],
    u: &[f64; TESTS],
    slack: f64,
    out: &mut [u8; LANES]
) => may_lower_generic, may_lower_avx512, may_lower_avx2);

/// The lines in k of every pose of block `b` at free length `ls` (garbage past its length
/// and where singular), in the order [`LsLines`] takes them, group by group: T^lo_i (row i of
/// `out[0]`), −T^hi_i (row i of `out[1]`) and the capability terms (`out[2]`: from f_min, and
/// with f_max from it too, rows 2i and 2i + 1; rows i without f_max).
fn block_lines(cfg: &crate::model::Config, ls: f64, b: &TermsBlock, out: &mut [BlockLines; 3]) {
    dispatch!(
        block_lines_generic,
        block_lines_avx512,
        block_lines_avx2,
        cfg,
        ls,
        b,
        out
    )
}

#[inline(always)]
fn block_lines_body(
    cfg: &crate::model::Config,
    ls: f64,
    b: &TermsBlock,
    out: &mut [BlockLines; 3],
) {
    let (mech, req) = (&cfg.mechanism, &cfg.requirements);
    let (a, fmin) = (req.accel.value, req.fmin);
    let unit = Design { k: 1.0, ls };
    let [lo, hi, cap] = out;
    let per_group = if req.fmax.is_some() { 2 } else { 1 };
    for i in 0..3 {
        let c = per_group * i;
        for j in 0..LANES {
            // The brute force's spring force per unit k (not clamped at the free length).
            let alpha = spring_force(mech, &unit, b.leg[j]) * b.share[i][j];
            let rest = -b.weight[i][j];
            lo.slope[i][j] = alpha;
            lo.icpt[i][j] = rest + a * b.lo[i][j];
            hi.slope[i][j] = -alpha;
            hi.icpt[i][j] = -(rest + a * b.hi[i][j]);
            cap.slope[c][j] = alpha * b.inv_lo[i][j];
            cap.icpt[c][j] = (rest - fmin) * b.inv_lo[i][j];
            if let Some(fmax) = req.fmax {
                cap.slope[c + 1][j] = -alpha * b.inv_hi[i][j];
                cap.icpt[c + 1][j] = (fmax - rest) * b.inv_hi[i][j];
            }
        }
    }
}

/// Whether the line (slope, intercept) is more than `slack` above U at each of the first `T`
/// test places `k` (U's values `u` there): then it is so everywhere in the range
/// ([`Envelope`]; the places past U's own repeat the first).
#[inline(always)]
fn above_u<const T: usize>(
    (slope, icpt): (f64, f64),
    k: &[f64; TESTS],
    u: &[f64; TESTS],
    slack: f64,
) -> bool {
    let mut above = true;
    for (&k, &u) in k[..T].iter().zip(&u[..T]) {
        above &= slope * k + icpt > u + slack;
    }
    above
}

/// [`may_lower_body`] in the widest build the CPU runs, over U's own test places (`n` of
/// them) only.
fn may_lower_block(
    lines: &BlockLines,
    rows: usize,
    (k, u, n): (&[f64; TESTS], &[f64; TESTS], usize),
    slack: f64,
    out: &mut [u8; LANES],
) {
    const { assert!(TESTS == 5, "one arm per count of places") };
    // Each count of places and of rows (three lines a pose, six with f_max) its own loop.
    macro_rules! rows {
        ($t:literal) => {
            match rows {
                3 => may_lower_tests::<$t, 3>(lines, k, u, slack, out),
                6 => may_lower_tests::<$t, 6>(lines, k, u, slack, out),
                _ => unreachable!("three or six lines a pose, not {rows}"),
            }
        };
    }
    match n {
        1 => rows!(1),
        2 => rows!(2),
        3 => rows!(3),
        4 => rows!(4),
        _ => rows!(5),
    }
}

fn may_lower_tests<const T: usize, const R: usize>(
    lines: &BlockLines,
    k: &[f64; TESTS],
    u: &[f64; TESTS],
    slack: f64,
    out: &mut [u8; LANES],
) {
    dispatch!(
        may_lower_generic::<T, R>,
        may_lower_avx512::<T, R>,
        may_lower_avx2::<T, R>,
        lines,
        k,
        u,
        slack,
        out
    )
}

/// Bit r of `out[j]`: line r (of the first `R`) of pose j may be below U somewhere
/// ([`Envelope::may_lower`]), U tested at the first `T` places `k` with values `u`; each lane's
/// bits gathered before it is stored.
#[inline(always)]
fn may_lower_body<const T: usize, const R: usize>(
    lines: &BlockLines,
    k: &[f64; TESTS],
    u: &[f64; TESTS],
    slack: f64,
    out: &mut [u8; LANES],
) {
    for (j, o) in out.iter_mut().enumerate() {
        let mut bits = 0u8;
        for r in 0..R {
            let line = (lines.slope[r][j], lines.icpt[r][j]);
            bits |= u8::from(!above_u::<T>(line, k, u, slack)) << r;
        }
        *o = bits;
    }
}

/// Where a value falls among ascending k values: by their spacing when they are evenly
/// spaced (a `linspace` range: the index computed, then corrected by a step or two against
/// the values themselves), else by binary search. The same index as `partition_point` either
/// way.
struct Search {
    ks: Vec<f64>,
    /// k₀ and the reciprocal of the spacing, for evenly spaced values.
    even: Option<(f64, f64)>,
}

impl Search {
    fn of(ks: &[f64]) -> Search {
        let even = match ks {
            [a, .., b] if b > a => {
                let step = (b - a) / (ks.len() - 1) as f64;
                let close = ks
                    .iter()
                    .enumerate()
                    .all(|(i, &k)| (k - (a + step * i as f64)).abs() <= 0.25 * step);
                close.then_some((*a, 1.0 / step))
            }
            _ => None,
        };
        Search {
            ks: ks.to_vec(),
            even,
        }
    }

    /// The first index whose value fails `before` (`before` true on a prefix: k below or at
    /// `v`), as `partition_point(before)`.
    #[inline]
    fn first(&self, v: f64, before: impl Fn(f64) -> bool) -> usize {
        let ks = &self.ks;
        let Some((k0, per_step)) = self.even else {
            return ks.partition_point(|&k| before(k));
        };
        // Any start gives the same index (the steps below correct it); truncating a
        // non-negative guess is its floor (`as` takes NaN to 0).
        let guess = (v - k0) * per_step + 1.0;
        let mut i = (guess as i64).clamp(0, ks.len() as i64) as usize;
        while i > 0 && !before(ks[i - 1]) {
            i -= 1;
        }
        while i < ks.len() && before(ks[i]) {
            i += 1;
        }
        i
    }
}

/// How many of the poses' k intervals contain each of the ascending k values: each interval
/// adds one over the run of k values it contains (two searches), summed once over the runs'
/// ends ([`Counter::counts`]). An interval's ends are computed ((f − β)/α), and a pose's
/// tensions at a k value on an end round either way: a k within 10⁻⁹ of an end is decided by
/// the brute force's own test (`exact`), so the counts equal the brute force's there too.
struct Counter {
    search: Search,
    steps: Vec<i64>,
    /// For k values evenly spaced to within a small part of a step: how far an end must lie
    /// from the nearest place of the even spacing, in steps, to be clear of the k values
    /// beside it ([`Counter::add_lanes`]; None: every lane is left to [`Counter::add`]).
    margin: Option<f64>,
    /// The k values' largest magnitude, and the bounds beyond which an end is near no k value
    /// (the least times 1 − tol, the largest times 1 + tol).
    k_abs: f64,
    below: f64,
    above: f64,
    /// [`run_lanes`]' output, every lane written at each block (kept: no zeroing per block).
    runs: Box<Runs>,
}

/// What [`run_lanes`] takes of a [`Counter`]: its bounds beyond which an end is near no k
/// value, the k values' k₀, reciprocal spacing and count, and its margin in steps.
struct RunConstants {
    below: f64,
    above: f64,
    k0: f64,
    per_step: f64,
    n: usize,
    margin: f64,
}

/// Per lane, the run of k values an interval holds, `from..to` (`from` = `to` where none),
/// and 1 in `left` where [`Counter::add`] must count it instead (then `from` = `to` = 0).
struct Runs {
    from: [u32; LANES],
    to: [u32; LANES],
    /// The lane's weight where it counts here, else 0.
    weight: [i64; LANES],
    left: [u64; LANES],
}

entries!(run_lanes_body(
    k: &KLanes,
    weight: &[u64; LANES],
    take: &[u64; LANES],
    c: &RunConstants,
    out: &mut Runs
) => runs_generic, runs_avx512, runs_avx2);

fn run_lanes(
    k: &KLanes,
    weight: &[u64; LANES],
    take: &[u64; LANES],
    c: &RunConstants,
    out: &mut Runs,
) {
    dispatch!(
        runs_generic,
        runs_avx512,
        runs_avx2,
        k,
        weight,
        take,
        c,
        out
    )
}

/// [`Counter::add`] of every lane at once, up to its exact tests: the same tests (an interval
/// with no k value, one with every k value, each end's first k value past it) without a
/// branch or a look at the k values: an end's place on the even spacing, (v − k₀)/step + 1,
/// is that index where it lies farther than the margin from the places of a whole number
/// (then the k values beside it, within the spacing's deviation of those places, confirm
/// the index and lie farther than the nearness tolerance from the end); a lane where that
/// does not hold is left to `add`.
#[inline(always)]
fn run_lanes_body(
    k: &KLanes,
    weight: &[u64; LANES],
    take: &[u64; LANES],
    c: &RunConstants,
    out: &mut Runs,
) {
    let n = c.n;
    assert!(n <= i32::MAX as usize, "k values in the guesses' range");
    // The first index i with ks[i] ≥ v, and whether v is clear of ks[i − 1] and ks[i] (there
    // is no k before 0 or from n on). An end on a k value is never clear of it, so where the
    // lanes count, an open and a closed end have this same index ([`Counter::add`]'s `k <= lo`
    // against `k < lo`).
    let first = |v: f64| {
        let place = (v - c.k0) * c.per_step + 1.0;
        // Clamped to [0, n] (NaN to 0) and truncated: `Search::first`'s start, (place as
        // i64).clamp(0, n), in the conversion that vectorises; its fraction exact.
        let place = if place > 0.0 { place } else { 0.0 };
        let place = if place < n as f64 { place } else { n as f64 };
        // SAFETY: 0 ≤ place ≤ n ≤ i32::MAX (the assert above): in range of i32.
        let i = unsafe { place.to_int_unchecked::<i32>() };
        let frac = place - f64::from(i);
        let clear = ((i == 0) | (frac > c.margin)) & ((i == n as i32) | (frac < 1.0 - c.margin));
        (i as u32, clear)
    };
    for j in 0..LANES {
        let Lane {
            lo,
            hi,
            none,
            lo_beyond,
            hi_beyond,
        } = Lane::of(k, j, (c.below, c.above));
        // The first k past the lower end and the first past the upper end.
        let (from, from_ok) = first(lo);
        let (to, to_ok) = first(hi);
        let from = if lo_beyond { 0 } else { from };
        let to = if hi_beyond { n as u32 } else { to };
        let sure = (lo_beyond | from_ok) & (hi_beyond | to_ok);
        let left = (take[j] != 0) & !none & !sure;
        let count = (take[j] != 0) & !none & sure;
        out.from[j] = if count { from } else { 0 };
        // (from ≤ to where both ends are clear of the k values and lo ≤ hi: `max` only guards.)
        out.to[j] = if count { to.max(from) } else { 0 };
        out.weight[j] = if count { weight[j] as i64 } else { 0 };
        out.left[j] = u64::from(left);
    }
}

/// Lane `j`'s interval of a block's [`KLanes`] as the counts see it, against a
/// [`Counter`]'s bounds (below, above): its ends (`KInterval::of`: empty where no k works),
/// whether it holds no k value, and which ends lie beyond the k values.
struct Lane {
    lo: f64,
    hi: f64,
    none: bool,
    lo_beyond: bool,
    hi_beyond: bool,
}

impl Lane {
    #[inline(always)]
    fn of(k: &KLanes, j: usize, (below, above): (f64, f64)) -> Lane {
        let never = k.never[j] != 0.0;
        let lo = if never { f64::INFINITY } else { k.lo[j] };
        let hi = if never { f64::NEG_INFINITY } else { k.hi[j] };
        Lane {
            lo,
            hi,
            none: (lo > above) | (hi < below) | (lo > hi),
            lo_beyond: lo < below,
            hi_beyond: hi > above,
        }
    }
}

entries!(every_or_none_body(
    k: &KLanes,
    weight: &[u64; LANES],
    take: &[u64; LANES],
    bounds: (f64, f64)
) -> Option<i64> => every_or_none_generic, every_or_none_avx512, every_or_none_avx2);

/// Whether every lane [`run_lanes`] would count holds every k value (both ends beyond
/// `bounds`, a [`Counter`]'s below and above) or none, and then the weight of those that
/// hold every one: what `run_lanes` would add at the first run end and take at the last,
/// with nothing left. In the widest build the CPU runs.
fn every_or_none(
    k: &KLanes,
    weight: &[u64; LANES],
    take: &[u64; LANES],
    bounds: (f64, f64),
) -> Option<i64> {
    dispatch!(
        every_or_none_generic,
        every_or_none_avx512,
        every_or_none_avx2,
        k,
        weight,
        take,
        bounds
    )
}

/// [`every_or_none`]: [`run_lanes_body`]'s `none` and its ends beyond the bounds, without the
/// searches, in one loop that vectorises.
#[inline(always)]
fn every_or_none_body(
    k: &KLanes,
    weight: &[u64; LANES],
    take: &[u64; LANES],
    (below, above): (f64, f64),
) -> Option<i64> {
    let (mut other, mut every) = (0u64, 0u64);
    for j in 0..LANES {
        let l = Lane::of(k, j, (below, above));
        let (none, all) = (l.none, !l.none & l.lo_beyond & l.hi_beyond);
        let counted = take[j] != 0;
        other |= u64::from(counted & !none & !all);
        every += if counted & all { weight[j] } else { 0 };
    }
    (other == 0).then_some(every as i64)
}

impl Counter {
    const TOL: f64 = 1e-9;

    fn new(ks: &[f64]) -> Counter {
        let (first, last) = match ks {
            [] => (f64::NAN, f64::NAN),
            [a, .., b] => (*a, *b),
            [a] => (*a, *a),
        };
        let search = Search::of(ks);
        let k_abs = first.abs().max(last.abs());
        // How far the k values lie from the even spacing's places k₀ + i step (a bound: the
        // largest computed distance and the rounding of computing the places, 4 ε |k|), and
        // the margin that covers it, the nearness tolerance (at most tol times the largest
        // |k| the counted ends can have, about k_abs) and the rounding of an end's place, both
        // twice over; none where it is not well inside half a step.
        let margin = search.even.and_then(|(k0, per_step)| {
            let step = (last - first) / (ks.len() - 1) as f64;
            let off = ks
                .iter()
                .enumerate()
                .map(|(i, &k)| (k - (k0 + step * i as f64)).abs())
                .fold(0.0, f64::max);
            let off = off + 4.0 * f64::EPSILON * k_abs;
            let place_error = 8.0 * f64::EPSILON * (ks.len() + 2) as f64;
            let m = 2.0 * ((off + Self::TOL * k_abs) * per_step + place_error);
            (m < 0.25).then_some(m)
        });
        Counter {
            search,
            steps: vec![0; ks.len() + 1],
            margin,
            k_abs,
            below: first * (1.0 - Self::TOL),
            above: last * (1.0 + Self::TOL),
            runs: Box::new(Runs {
                from: [0; LANES],
                to: [0; LANES],
                weight: [0; LANES],
                left: [0; LANES],
            }),
        }
    }

    /// [`Counter::add`] of the intervals of a block's lanes `k` (a block's
    /// [`PoseK`](crate::physics::PoseK)s) where `take` is 1, each `weight` times, a block at a
    /// time where the k values are evenly spaced: each end's first k value past it from its
    /// spacing, checked against the k values beside it ([`run_lanes`], vectorised); returns 1
    /// at the lanes left for [`Counter::add`] (a guess that does not check, an end near a k
    /// value, any lane where the k values are not evenly spaced).
    #[inline]
    fn add_lanes(
        &mut self,
        k: &KLanes,
        weight: &[u64; LANES],
        take: &[u64; LANES],
    ) -> [u64; LANES] {
        let Some((k0, per_step)) = self.search.even else {
            return *take;
        };
        // Mostly every lane's interval holds every k value or none: then no search.
        let n = self.search.ks.len();
        if let Some(w) = every_or_none(k, weight, take, (self.below, self.above)) {
            self.steps[0] += w;
            self.steps[n] -= w;
            return [0; LANES];
        }
        let Some(margin) = self.margin else {
            return *take;
        };
        let c = RunConstants {
            below: self.below,
            above: self.above,
            k0,
            per_step,
            n,
            margin,
        };
        let runs = &mut self.runs;
        run_lanes(k, weight, take, &c, runs);
        let steps = &mut self.steps[..n + 1];
        for ((&from, &to), &w) in runs.from.iter().zip(&runs.to).zip(&runs.weight) {
            steps[from as usize] += w;
            steps[to as usize] -= w;
        }
        runs.left
    }

    /// Counts interval `e` of `weight` poses (a pose, or a pose and its mirror image: the same
    /// interval); `exact(k)`: the brute force's test of that pose at k.
    #[inline]
    fn add(&mut self, e: KInterval, weight: i64, exact: impl Fn(f64) -> bool) {
        let (below, above, tol) = (self.below, self.above, Self::TOL);
        // Most intervals hold every k value or none, away from their ends: no search for those
        // (the k values are positive).
        if e.lo > above || e.hi < below || e.lo > e.hi {
            return;
        }
        // An end beyond every k value (near none: no search, no exact test for it).
        let (lo_beyond, hi_beyond) = (e.lo < below, e.hi > above);
        if lo_beyond && hi_beyond {
            self.steps[0] += weight;
            return;
        }
        let (ks, search) = (&self.search.ks, &self.search);
        // The first k past the lower end (lo < k open, lo ≤ k closed) and the first past the
        // upper end (hi ≤ k open, hi < k closed).
        let from = match (lo_beyond, e.lo_strict) {
            (true, _) => 0,
            (false, true) => search.first(e.lo, |k| k <= e.lo),
            (false, false) => search.first(e.lo, |k| k < e.lo),
        };
        let to = match (hi_beyond, e.hi_strict) {
            (true, _) => ks.len(),
            (false, true) => search.first(e.hi, |k| k < e.hi),
            (false, false) => search.first(e.hi, |k| k <= e.hi),
        };
        if from < to {
            self.steps[from] += weight;
            self.steps[to] -= weight;
        }
        // The k values beside each end, decided by the brute force's test where they are on it,
        // each k once. (An infinite end is near no k: ∞ − k ≤ tol ∞ would say it is.)
        let near =
            |k: f64, end: f64| end.is_finite() && (k - end).abs() <= tol * k.abs().max(end.abs());
        // Mostly an end is near neither k value beside it: both ruled out at once, each farther
        // than tol times the largest magnitude there is (|k − end| as `near` computes it).
        let clear = |end: f64, i: usize| {
            let before = if i > 0 {
                (end - ks[i - 1]).abs()
            } else {
                f64::INFINITY
            };
            let after = if i < ks.len() {
                (ks[i] - end).abs()
            } else {
                f64::INFINITY
            };
            before.min(after) > tol * self.k_abs.max(end.abs())
        };
        if (lo_beyond || clear(e.lo, from)) && (hi_beyond || clear(e.hi, to)) {
            return;
        }
        let mut beside = [(usize::MAX, 0.0); 4];
        if !lo_beyond {
            beside[..2].copy_from_slice(&[(from.wrapping_sub(1), e.lo), (from, e.lo)]);
        }
        if !hi_beyond {
            beside[2..].copy_from_slice(&[(to.wrapping_sub(1), e.hi), (to, e.hi)]);
        }
        let mut decided = [usize::MAX; 4];
        for (n, &(i, end)) in beside.iter().enumerate() {
            if i >= ks.len() || !near(ks[i], end) || decided.contains(&i) {
                continue;
            }
            decided[n] = i;
            let counted = from <= i && i < to;
            let truth = exact(ks[i]);
            if truth != counted {
                let d = if truth { weight } else { -weight };
                self.steps[i] += d;
                self.steps[i + 1] -= d;
            }
        }
    }

    /// The count at each k value, ascending.
    fn counts(&self) -> Vec<u64> {
        let mut live = 0i64;
        self.steps[..self.search.ks.len()]
            .iter()
            .map(|&d| {
                live += d;
                live as u64
            })
            .collect()
    }
}

/// The rows of one L_s from its task points' lines, gathered a block of poses at a time in task
/// order ([`LsLines::add_block`]), then read at every k ([`LsLines::rows`]).
pub struct LsLines<'a> {
    plan: &'a SweepPlan,
    ls: f64,
    /// The plan's k values ascending, and each one's place in the plan's order.
    sorted: Vec<f64>,
    order: Vec<usize>,
    t_lo: Envelope,
    t_hi_neg: Envelope,
    cap: Envelope,
    reach: Counter,
    feas: Counter,
    n_masked: u64,
    n_singular: u64,
    /// A capability term is not a line in k (its rate is 0): the brute force's L_s.
    nonlinear: bool,
    /// The lines of the block at hand.
    scratch: Box<[BlockLines; 3]>,
}

impl<'a> LsLines<'a> {
    pub fn new(plan: &'a SweepPlan, ls: f64) -> LsLines<'a> {
        let ks = &plan.ks;
        let mut order: Vec<usize> = (0..ks.len()).collect();
        order.sort_by(|&x, &y| ks[x].total_cmp(&ks[y]));
        let sorted: Vec<f64> = order.iter().map(|&i| ks[i]).collect();
        LsLines {
            plan,
            ls,
            t_lo: Envelope::new(&sorted),
            t_hi_neg: Envelope::new(&sorted),
            cap: Envelope::new(&sorted),
            reach: Counter::new(&sorted),
            feas: Counter::new(&sorted),
            sorted,
            order,
            n_masked: 0,
            n_singular: 0,
            nonlinear: false,
            scratch: Box::new([BlockLines::default(); 3]),
        }
    }

    /// Adds the poses of block `b` (blocks in any order, each once; masked poses only):
    /// position j is task pose `at[j]` and its mirror image `twin[j]` (the same pose where equal:
    /// [`super::task::PassPoints`]), with their terms, their [`pose_k`](crate::physics::pose_k)
    /// (the feasible k interval the curve folds too) and the same of their rest requirements
    /// alone ([`pose_k_and_rest`](crate::physics::pose_k_and_rest)).
    pub fn add_block(&mut self, at: &[u32], twin: &[u32], b: &TermsBlock) {
        let n = b.len();
        let mut weight = [0u64; LANES];
        for ((w, &a), &t) in weight.iter_mut().zip(&at[..n]).zip(&twin[..n]) {
            *w = 1 + u64::from(a != t);
        }
        self.n_masked += weight.iter().sum::<u64>();
        let live: [bool; LANES] = std::array::from_fn(|j| (j < n) & b.singular[j].is_none());
        self.n_singular += (0..n).filter(|&j| !live[j]).map(|j| weight[j]).sum::<u64>();
        let req = &self.plan.cfg.requirements;
        // A capability term whose rate is 0 is not a line in k: the brute force's L_s.
        let flat = |rates: &[[f64; LANES]; 3]| rates.iter().any(|r| zero_where(&live, r));
        self.nonlinear |= flat(&b.inv_lo) || (req.fmax.is_some() && flat(&b.inv_hi));
        if self.nonlinear {
            return;
        }
        let lines = &mut self.scratch;
        block_lines(&self.plan.cfg, self.ls, b, lines);
        let cap_rows = if req.fmax.is_some() { 6 } else { 3 };
        for (env, (lines, rows)) in [&mut self.t_lo, &mut self.t_hi_neg, &mut self.cap]
            .into_iter()
            .zip(lines.iter().zip([3, 3, cap_rows]))
        {
            env.push_block(lines, rows, &live, at);
        }
        self.count_block(b, &live, &weight);
    }

    /// Counts the live poses of block `b` (`live`), each `weight` times, among the reachable
    /// and the feasible poses at each k: a block at a time ([`Counter::add_lanes`]), the lanes
    /// that leaves one by one ([`Counter::add`]).
    /// Reachable: T⁰ > 0 for every group; feasible: every requirement. `pose_k`'s intervals
    /// are these intersections where its spring extension is this one (everywhere but within
    /// 10⁻¹² of the free length, where it is clamped to 0); there, intersect again
    /// ([`LsLines::count_clamped`]).
    fn count_block(&mut self, b: &TermsBlock, live: &[bool; LANES], weight: &[u64; LANES]) {
        let (mech, ls) = (&self.plan.cfg.mechanism, self.ls);
        let unit = Design { k: 1.0, ls };
        // The brute force's spring force per unit k (not clamped at the free length) is the
        // intervals' extension but near the free length.
        let clamped: [bool; LANES] = std::array::from_fn(|j| {
            live[j] & (spring_extension(mech, ls, b.leg[j]) != spring_force(mech, &unit, b.leg[j]))
        });
        let take: [u64; LANES] = std::array::from_fn(|j| u64::from(live[j] & !clamped[j]));
        let [pk, rest] = b.k_lanes();
        let reach_left = self.reach.add_lanes(rest, weight, &take);
        let feas_left = self.feas.add_lanes(pk, weight, &take);
        // Mostly every lane is counted by now (one loop over the lanes to say so).
        let rest_to_do = (0..LANES).fold(0, |any, j| {
            any | reach_left[j] | feas_left[j] | u64::from(clamped[j])
        });
        if rest_to_do == 0 {
            return;
        }
        for j in 0..b.len() {
            let w = weight[j] as i64;
            if clamped[j] {
                self.count_clamped(b, j, w);
            }
            if reach_left[j] | feas_left[j] == 0 {
                continue;
            }
            let (pk, rest) = b.k(j);
            let flags = |k: f64| exact_flags(self.plan, self.ls, b, j, k);
            if reach_left[j] != 0 {
                self.reach.add(KInterval::of(&rest), w, |k| flags(k).0);
            }
            if feas_left[j] != 0 {
                self.feas.add(KInterval::of(&pk), w, |k| flags(k).1);
            }
        }
    }

    /// [`LsLines::count_block`] of pose `j` of block `b` where the intervals' spring extension
    /// is clamped at the free length: the intersections again with the brute force's.
    #[cold]
    fn count_clamped(&mut self, b: &TermsBlock, j: usize, weight: i64) {
        let (mech, req) = (&self.plan.cfg.mechanism, &self.plan.cfg.requirements);
        let (a, fmin) = (req.accel.value, req.fmin);
        let ls = self.ls;
        let unit = Design { k: 1.0, ls };
        let t = b.get(j);
        let ext = spring_force(mech, &unit, t.leg);
        let geom_ok = in_spring_range(mech, &unit, t.leg) && t.swing_ok;
        let start = match geom_ok {
            true => KInterval::positive(),
            false => KInterval::empty(),
        };
        let (mut r, mut f) = (start, start);
        for i in 0..3 {
            let alpha = ext * t.share[i];
            r.and(&rest_constraint(alpha, t.weight[i]));
            for c in group_constraints(alpha, t.weight[i], (t.lo[i], t.hi[i]), a, fmin, req.fmax) {
                f.and(&c);
            }
        }
        // The brute force's flags of this pose at k (for k values on an interval's end).
        let flags = |k: f64| exact_flags(self.plan, ls, b, j, k);
        self.reach.add(r, weight, |k| flags(k).0);
        self.feas.add(f, weight, |k| flags(k).1);
    }

    /// The rows (in the plan's k order) over the task whose positions by index are `point`
    /// (those [`LsLines::add_block`] saw), or `None` when a term is not linear in k (use the
    /// brute force then).
    pub fn rows(self, point: &dyn Fn(usize) -> Vec3, height: f64) -> Option<Vec<Row>> {
        if self.nonlinear {
            return None;
        }
        let (plan, ls, sorted) = (self.plan, self.ls, &self.sorted);
        let (mech, req) = (&plan.cfg.mechanism, &plan.cfg.requirements);
        let (a, fmin) = (req.accel.value, req.fmin);
        let fmax = req.fmax.unwrap_or(f64::INFINITY);
        let (at_min, at_max, at_cap) = (self.t_lo.poses(), self.t_hi_neg.poses(), self.cap.poses());
        let (n_reach, n_feas) = (self.reach.counts(), self.feas.counts());
        // The brute force's values at the chosen poses (their terms again: the same bits).
        let robot = RobotTerms::of(mech);
        let eval = |j: u32, k: f64| {
            let t = robot.at(&plan.dirs, &point(j as usize));
            let fk = spring_force(mech, &Design { k, ls }, t.leg);
            candidate_tensions::<true>(
                fk, t.share, t.weight, t.lo, t.hi, t.inv_lo, t.inv_hi, a, fmin, fmax,
            )
        };
        let point = |j: u32| {
            if j == NO_INDEX {
                Vec3::repeat(f64::NAN)
            } else {
                point(j as usize)
            }
        };
        let mut rows: Vec<Option<Row>> = vec![None; sorted.len()];
        for (s, &i) in self.order.iter().enumerate() {
            let k = plan.ks[i];
            let mut red = CandidateReduction {
                n_masked: self.n_masked,
                n_singular: self.n_singular,
                n_reachable: n_reach[s],
                n_feasible: n_feas[s],
                ..Default::default()
            };
            if at_min[s][0] != NO_INDEX {
                // The brute force's choice among the candidates: the least value (the largest
                // T_max), ties to the lower pose index.
                let pick = |cands: &[u32; 1 + NEAR], value: &dyn Fn(u32) -> f64, less: bool| {
                    cands
                        .iter()
                        .filter(|&&c| c != NO_INDEX)
                        .map(|&c| (value(c), c))
                        .reduce(|x, y| {
                            let wins = if less { y.0 < x.0 } else { y.0 > x.0 };
                            if wins || (y.0 == x.0 && y.1 < x.1) {
                                y
                            } else {
                                x
                            }
                        })
                        .expect("a candidate")
                };
                (red.t_min, red.t_min_at) = pick(&at_min[s], &|c| eval(c, k).t_min, true);
                (red.t_max, red.t_max_at) = pick(&at_max[s], &|c| eval(c, k).t_max, false);
                // With fmax = +∞ the upper terms are +∞ and change no minimum: the same value as
                // the brute force's f_max-free loop.
                (red.accel_min, red.accel_min_at) =
                    pick(&at_cap[s], &|c| eval(c, k).accel_max, true);
            }
            let at = [
                point(red.t_min_at),
                point(red.t_max_at),
                point(red.accel_min_at),
            ];
            rows[i] = Some(Row::new(&Design { k, ls }, height, &red, req, at));
        }
        Some(
            rows.into_iter()
                .map(|r| r.expect("every k has a row"))
                .collect(),
        )
    }
}

/// The brute force's flags (reachable, feasible) of pose `j` of block `b` at stiffness `k`:
/// its own test ([`evaluate_candidate`]) for the k values on an interval's end (rare, so out of
/// the counting loop).
#[cold]
#[inline(never)]
fn exact_flags(plan: &SweepPlan, ls: f64, b: &TermsBlock, j: usize, k: f64) -> (bool, bool) {
    let req = &plan.cfg.requirements;
    let e = evaluate_candidate(&plan.cfg.mechanism, &Design { k, ls }, req, &b.get(j));
    (e.reachable, e.feasible)
}

/// The rows of the candidates with free length `ls` and every k of the plan (in the plan's
/// order) over `task` (the task at this L_s, every point of which counts), or `None` when a
/// term is not linear in k (use the brute force then).
pub fn rows_for_ls(plan: &SweepPlan, ls: f64, task: &TaskPoses, height: f64) -> Option<Vec<Row>> {
    let (mech, req) = (&plan.cfg.mechanism, &plan.cfg.requirements);
    let mut lines = LsLines::new(plan, ls);
    let robot = RobotTerms::of(mech);
    let pass = super::task::PassPoints::of(task, &robot, &plan.dirs);
    pass.for_each_block(&robot, &plan.dirs, (mech, ls, req), |at, twin, b| {
        lines.add_block(at, twin, b)
    });
    lines.rows(&|j| task.point(j), height)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testing::XorShift;

    /// n evenly spaced values from a to b, as a linspace computes them (17-digit points).
    fn linspace(a: f64, b: f64, n: usize) -> Vec<f64> {
        (0..n)
            .map(|i| a + (b - a) * i as f64 / (n - 1) as f64)
            .collect()
    }

    /// A k value beside both ends of a narrow interval, on its upper end only, is decided by
    /// the exact test (it was passed over once the lower end had listed it, not being on that
    /// end), and a k value on both ends is decided once.
    #[test]
    fn a_k_beside_both_ends_is_decided_by_the_exact_test_once() {
        let ks: Vec<f64> = (0..8).map(|i| 100.0 * (i + 1) as f64).collect();
        let interval = |lo: f64, hi: f64| KInterval {
            lo,
            lo_strict: false,
            hi,
            hi_strict: false,
        };
        // [310, 400·(1 + 1e-12)]: holds k = 400 as computed, the exact test says it does not.
        let mut c = Counter::new(&ks);
        c.add(interval(310.0, 400.0 * (1.0 + 1e-12)), 1, |k| k != 400.0);
        assert_eq!(c.counts(), vec![0; 8]);
        // [400·(1 − 1e-12), 400·(1 + 1e-12)]: k = 400 on both ends, truly in: counted once (for
        // a pose and its mirror image, twice).
        let mut c = Counter::new(&ks);
        c.add(
            interval(400.0 * (1.0 - 1e-12), 400.0 * (1.0 + 1e-12)),
            2,
            |k| k == 400.0,
        );
        assert_eq!(c.counts(), vec![0, 0, 0, 2, 0, 0, 0, 0]);
        // The same two, with the exact test agreeing with the computed ends.
        let mut c = Counter::new(&ks);
        c.add(interval(310.0, 400.0 * (1.0 + 1e-12)), 1, |k| k == 400.0);
        c.add(interval(50.0, 1e9), 1, |_| {
            panic!("no k value is near either end")
        });
        assert_eq!(c.counts(), vec![1, 1, 1, 2, 1, 1, 1, 1]);
    }

    /// The spacing's index is `partition_point`'s, for values on, beside and between the k
    /// values of even ranges (17-digit linspace points), uneven lists and one value.
    #[test]
    fn search_by_spacing_is_partition_point() {
        let lists = [
            linspace(200.0, 6000.0, 64),
            linspace(0.3, 1.5, 7),
            vec![200.0, 300.0, 1000.0, 1001.0, 6000.0],
            vec![42.0],
            vec![1.0, 1.0, 2.0],
        ];
        for ks in &lists {
            let s = Search::of(ks);
            let mut probes: Vec<f64> = vec![f64::NEG_INFINITY, f64::INFINITY, f64::NAN, 0.0];
            for &k in ks.iter() {
                probes.extend([k, k.next_up(), k.next_down(), k * (1.0 + 1e-9), k + 17.3]);
            }
            for v in probes {
                for strict in [false, true] {
                    let before = |k: f64| if strict { k <= v } else { k < v };
                    assert_eq!(
                        s.first(v, before),
                        ks.partition_point(|&k| before(k)),
                        "{ks:?} at {v} (strict {strict})"
                    );
                }
            }
        }
    }

    /// A block's intervals counted a block at a time ([`Counter::add_lanes`], then
    /// [`Counter::add`] for the lanes it leaves) give [`Counter::add`]'s counts of each interval:
    /// ends on, one ulp beside, within and beyond the nearness tolerance of the k values,
    /// between them, beyond all of them, infinite and NaN; open and closed ends; empty
    /// (`never`) and reversed intervals; lanes not taken; even ranges (17-digit linspace
    /// points, where the lanes count most) and lists that are not.
    #[test]
    fn a_block_of_intervals_counts_as_each_interval_does() {
        let lists = [
            linspace(200.0, 6000.0, 64),
            linspace(0.3, 1.5, 7),
            // Evenly spaced to within a fifth of a step: guesses off by one.
            vec![100.0, 220.0, 300.0, 380.0, 500.0, 600.0, 720.0, 800.0],
            vec![200.0, 300.0, 1000.0, 1001.0, 6000.0],
            vec![42.0],
        ];
        let mut rng = XorShift::new(0x9e37_79b9_7f4a_7c15);
        let mut next = move || rng.next_u64();
        for ks in &lists {
            let mut ends = vec![f64::NEG_INFINITY, f64::INFINITY, f64::NAN, 0.0, -5.0, 1e12];
            for &k in ks {
                ends.extend([
                    k,
                    k.next_up(),
                    k.next_down(),
                    k * (1.0 + 3e-10),
                    k * (1.0 - 3e-10),
                ]);
                ends.extend([k * (1.0 + 3e-9), k * (1.0 - 3e-9), k + 17.3, 0.5 * k]);
            }
            // Ends that put an interval around every k value or beside all of them: every
            // fourth block has only such intervals (most of a sweep's blocks: no search).
            let (first, last) = (ks[0], ks[ks.len() - 1]);
            let outer_lo = [
                f64::NEG_INFINITY,
                -5.0,
                0.0,
                0.5 * first,
                first * (1.0 - 3e-9),
            ];
            let outer_hi = [f64::INFINITY, 1e12, last * (1.0 + 3e-9), 2.0 * last];
            let (mut left_over, mut taken) = (0, 0);
            for round in 0..400 {
                let mut lanes = KLanes::ZERO;
                let (mut weight, mut take) = ([0u64; LANES], [0u64; LANES]);
                for j in 0..LANES {
                    let how = next() % 4;
                    let mut pick = |from: &[f64]| from[(next() % from.len() as u64) as usize];
                    let (a, b) = match round % 4 {
                        3 => match how {
                            0 => (pick(&outer_hi), pick(&outer_hi)),
                            1 => (pick(&outer_lo), pick(&outer_lo)),
                            _ => (pick(&outer_lo), pick(&outer_hi)),
                        },
                        _ => (pick(&ends), pick(&ends)),
                    };
                    // Mostly ordered ends; some reversed.
                    let (lo, hi) = if next() % 8 == 0 || a.is_nan() || b.is_nan() {
                        (a, b)
                    } else {
                        (a.min(b), a.max(b))
                    };
                    lanes.lo[j] = lo;
                    lanes.hi[j] = hi;
                    lanes.lo_strict[j] = (next() % 2) as f64;
                    lanes.hi_strict[j] = (next() % 2) as f64;
                    lanes.never[j] = f64::from(next() % 16 == 0);
                    weight[j] = 1 + next() % 2;
                    take[j] = u64::from(next() % 8 != 0);
                }
                // The exact test: any fixed answer per lane and k (here from their bits).
                let exact = |j: usize, k: f64| (k.to_bits() >> 7 ^ j as u64 ^ round) & 1 == 0;
                let pose_k = |j: usize| KInterval {
                    lo: if lanes.never[j] != 0.0 {
                        f64::INFINITY
                    } else {
                        lanes.lo[j]
                    },
                    lo_strict: lanes.never[j] != 0.0 || lanes.lo_strict[j] != 0.0,
                    hi: if lanes.never[j] != 0.0 {
                        f64::NEG_INFINITY
                    } else {
                        lanes.hi[j]
                    },
                    hi_strict: lanes.never[j] != 0.0 || lanes.hi_strict[j] != 0.0,
                };
                let mut each = Counter::new(ks);
                for j in (0..LANES).filter(|&j| take[j] != 0) {
                    each.add(pose_k(j), weight[j] as i64, |k| exact(j, k));
                }
                let mut block = Counter::new(ks);
                let left = block.add_lanes(&lanes, &weight, &take);
                for j in (0..LANES).filter(|&j| left[j] != 0) {
                    assert!(take[j] != 0, "a lane not taken is left");
                    block.add(pose_k(j), weight[j] as i64, |k| exact(j, k));
                }
                assert_eq!(block.counts(), each.counts(), "{ks:?} round {round}");
                if round % 4 == 3 && Search::of(ks).even.is_some() {
                    assert!(left.iter().all(|&l| l == 0), "{ks:?} round {round}: left");
                }
                if round % 4 != 3 {
                    taken += take.iter().filter(|&&t| t != 0).count();
                    left_over += left.iter().filter(|&&l| l != 0).count();
                }
            }
            if Counter::new(ks).margin.is_some() {
                // The lanes count intervals of an even range themselves (those with ends clear
                // of every k value: a quarter of these, most of a sweep's).
                assert!(
                    left_over * 10 < taken * 9,
                    "{ks:?}: {left_over} of {taken} left"
                );
            } else {
                // Not even, or even only to within a fifth of a step (no place on the
                // spacing says where an end lies): every lane that needs a search is left.
                assert_eq!(left_over, taken, "{ks:?}: every lane left");
            }
        }
    }
}
