//! The CPU backend: the f64 reference physics in parallel on all cores (rayon). Pose terms
//! are computed once per position and shared by every candidate, as on the GPU.
//!
//! Reductions run on blocks of poses laid out as structure-of-arrays, so the per-candidate
//! loop (the same [`candidate_tensions`] and [`classify`] that [`evaluate_candidate`] uses)
//! vectorises; on x86-64 that loop is also compiled for AVX2 and AVX-512 and the widest the
//! CPU supports is chosen at run time. Rust never contracts a·b + c into an FMA on its own,
//! so every path gives identical bits.

use super::{Backend, BackendInfo, CableJob, CandidateReduction, EvalJob, GeneralEval, KBounds};
use crate::error::Result;
use crate::model::{Design, Mechanism, Requirements};
use crate::physics::lines::PoseLines;
use crate::physics::{
    candidate_tensions, classify, evaluate_candidate, in_spring_range, pose_k, spring_force,
    PoseEval, PoseTerms, RobotTerms,
};
use crate::simd::{dispatch, entries};
use rayon::prelude::*;

/// f64 reference on a rayon thread pool.
#[derive(Debug, Default)]
pub struct CpuBackend;

impl CpuBackend {
    pub fn new() -> Self {
        CpuBackend
    }
}

/// Design-independent terms of every position of `job`, in parallel.
pub fn all_pose_terms(job: &EvalJob) -> Vec<PoseTerms> {
    let robot = RobotTerms::of(job.mech);
    (0..job.poses.len())
        .into_par_iter()
        .map(|j| robot.at(job.dirs, &job.poses.point(j)))
        .collect()
}

/// Poses per block of the reduction (the block's arrays stay in L1/L2 across candidates).
const BLOCK: usize = 1024;

/// One block of pose terms as structure-of-arrays (the candidate-independent inputs).
struct Block {
    base: u32,
    n: usize,
    leg: Vec<f64>,
    share: [Vec<f64>; 3],
    weight: [Vec<f64>; 3],
    lo: [Vec<f64>; 3],
    hi: [Vec<f64>; 3],
    inv_lo: [Vec<f64>; 3],
    inv_hi: [Vec<f64>; 3],
    swing_ok: Vec<bool>,
    /// Masked and not singular: the poses whose values count.
    counts: Vec<bool>,
    n_masked: u64,
    n_singular: u64,
}

impl Block {
    /// The pose terms of poses [start, end) of `job`, computed straight into the block.
    fn compute(job: &EvalJob, robot: &RobotTerms, start: usize, end: usize) -> Block {
        let n = end - start;
        let v = || Vec::with_capacity(n);
        let v3 = || {
            [
                Vec::with_capacity(n),
                Vec::with_capacity(n),
                Vec::with_capacity(n),
            ]
        };
        let mut b = Block {
            base: start as u32,
            n,
            leg: v(),
            share: v3(),
            weight: v3(),
            lo: v3(),
            hi: v3(),
            inv_lo: v3(),
            inv_hi: v3(),
            swing_ok: Vec::with_capacity(n),
            counts: Vec::with_capacity(n),
            n_masked: 0,
            n_singular: 0,
        };
        for j in start..end {
            let t = robot.at(job.dirs, &job.poses.point(j));
            let m = job.poses.masked(j);
            b.leg.push(t.leg);
            for i in 0..3 {
                b.share[i].push(t.share[i]);
                b.weight[i].push(t.weight[i]);
                b.lo[i].push(t.lo[i]);
                b.hi[i].push(t.hi[i]);
                b.inv_lo[i].push(t.inv_lo[i]);
                b.inv_hi[i].push(t.inv_hi[i]);
            }
            b.swing_ok.push(t.swing_ok);
            b.counts.push(m && t.singular.is_none());
            b.n_masked += u64::from(m);
            b.n_singular += u64::from(m && t.singular.is_some());
        }
        b
    }
}

/// Least value of `v` (+∞ for none).
#[inline(always)]
fn block_min(v: &[f64]) -> f64 {
    // Eight independent accumulators so the minimum vectorises without reassociation issues.
    let min = |a: f64, b: f64| if b < a { b } else { a };
    let mut acc = [f64::INFINITY; 8];
    let chunks = v.chunks_exact(8);
    let rest = chunks.remainder();
    for c in chunks {
        for k in 0..8 {
            acc[k] = min(acc[k], c[k]);
        }
    }
    let mut m = acc.iter().copied().fold(f64::INFINITY, min);
    for &x in rest {
        m = min(m, x);
    }
    m
}

/// Folds one block into one design's running reduction `acc` (blocks arrive in increasing
/// pose order, so a strictly better value is the only one that moves an extreme: ties keep
/// the lower index). Inlined into the generic, AVX2 and AVX-512 entry points.
#[inline(always)]
fn reduce_block_body<const UPPER: bool>(
    b: &Block,
    mech: &Mechanism,
    d: &Design,
    req: &Requirements,
    scratch: &mut [Vec<f64>; 3],
    mut acc: CandidateReduction,
) -> CandidateReduction {
    let (a, fmin, fmax) = (req.accel.value, req.fmin, req.fmax.unwrap_or(f64::INFINITY));
    let n = b.n;
    // Slices of exactly n elements: the indexing below needs no bounds checks, so it vectorises.
    fn s3(c: &[Vec<f64>; 3], n: usize) -> [&[f64]; 3] {
        [&c[0][..n], &c[1][..n], &c[2][..n]]
    }
    let (leg, swing_ok, counts) = (&b.leg[..n], &b.swing_ok[..n], &b.counts[..n]);
    let (share, weight, lo, hi, inv_lo, inv_hi) = (
        s3(&b.share, n),
        s3(&b.weight, n),
        s3(&b.lo, n),
        s3(&b.hi, n),
        s3(&b.inv_lo, n),
        s3(&b.inv_hi, n),
    );
    let [tmin, tmax_neg, amin] = scratch;
    let (tmin, tmax_neg, amin) = (&mut tmin[..n], &mut tmax_neg[..n], &mut amin[..n]);
    let (mut n_reachable, mut n_feasible) = (0u64, 0u64);
    for j in 0..n {
        let g = |c: &[&[f64]; 3]| [c[0][j], c[1][j], c[2][j]];
        let fk = spring_force(mech, d, leg[j]);
        let c = candidate_tensions::<UPPER>(
            fk,
            g(&share),
            g(&weight),
            g(&lo),
            g(&hi),
            g(&inv_lo),
            g(&inv_hi),
            a,
            fmin,
            fmax,
        );
        let (reach, _, feas) = classify(
            in_spring_range(mech, d, leg[j]),
            swing_ok[j],
            &c,
            fmin,
            fmax,
        );
        let ok = counts[j];
        tmin[j] = if ok { c.t_min } else { f64::INFINITY };
        tmax_neg[j] = if ok { -c.t_max } else { f64::INFINITY };
        amin[j] = if ok { c.accel_max } else { f64::INFINITY };
        n_reachable += u64::from(ok & reach);
        n_feasible += u64::from(ok & feas);
    }
    // The first index of a new extreme: scanned only when the block improves on `acc`.
    let first = |v: &[f64], m: f64| b.base + v.iter().position(|&x| x == m).unwrap_or(0) as u32;
    let m = block_min(tmin);
    if m < acc.t_min {
        (acc.t_min, acc.t_min_at) = (m, first(tmin, m));
    }
    let m = block_min(tmax_neg);
    if -m > acc.t_max {
        (acc.t_max, acc.t_max_at) = (-m, first(tmax_neg, m));
    }
    let m = block_min(amin);
    if m < acc.accel_min {
        (acc.accel_min, acc.accel_min_at) = (m, first(amin, m));
    }
    acc.n_masked += b.n_masked;
    acc.n_reachable += n_reachable;
    acc.n_feasible += n_feasible;
    acc.n_singular += b.n_singular;
    acc
}

// One entry point per instruction set, each a copy of [`reduce_block_body`] compiled with
// those target features.
entries!(reduce_block_body<const UPPER: bool>(
    b: &Block,
    mech: &Mechanism,
    d: &Design,
    req: &Requirements,
    s: &mut [Vec<f64>; 3],
    acc: CandidateReduction
) -> CandidateReduction => reduce_block_generic, reduce_block_avx512, reduce_block_avx2);

fn reduce_block(
    b: &Block,
    mech: &Mechanism,
    d: &Design,
    req: &Requirements,
    s: &mut [Vec<f64>; 3],
    acc: CandidateReduction,
) -> CandidateReduction {
    match req.fmax {
        Some(_) => reduce_block_dispatch::<true>(b, mech, d, req, s, acc),
        None => reduce_block_dispatch::<false>(b, mech, d, req, s, acc),
    }
}

/// The widest build of the block loop this CPU runs.
fn reduce_block_dispatch<const UPPER: bool>(
    b: &Block,
    mech: &Mechanism,
    d: &Design,
    req: &Requirements,
    s: &mut [Vec<f64>; 3],
    acc: CandidateReduction,
) -> CandidateReduction {
    dispatch!(
        reduce_block_generic::<UPPER>,
        reduce_block_avx512::<UPPER>,
        reduce_block_avx2::<UPPER>,
        b,
        mech,
        d,
        req,
        s,
        acc
    )
}

impl Backend for CpuBackend {
    fn info(&self) -> BackendInfo {
        BackendInfo {
            kind: super::BackendKind::Cpu,
            name: format!("CPU, {} threads (rayon, f64)", rayon::current_num_threads()),
            precision: "f64".into(),
            adapter: None,
            scheduler_gpu: super::gpu::assigned::from_env(&|k| std::env::var(k).ok())
                .ok()
                .flatten()
                .map(|a| format!("{} (not used: the CPU backend ran)", a.text())),
        }
    }

    fn evaluate(&mut self, job: &EvalJob) -> Result<Vec<PoseEval>> {
        job.check()?;
        let terms = all_pose_terms(job);
        let mut out = Vec::with_capacity(terms.len() * job.designs.len());
        for d in job.designs {
            out.par_extend(
                terms
                    .par_iter()
                    .map(|t| evaluate_candidate(job.mech, d, job.req, t)),
            );
        }
        Ok(out)
    }

    fn evaluate_cables(&mut self, job: &CableJob) -> Result<Vec<GeneralEval>> {
        job.check()?;
        if let Some(rigid) = job.rigid {
            return Ok(evaluate_spatial_cpu(job, rigid));
        }
        Ok(job
            .points
            .par_iter()
            .map(|p| {
                crate::physics::cables::evaluate_general(
                    job.mech,
                    &job.design,
                    job.req,
                    job.anchors,
                    job.leg,
                    p,
                )
            })
            .collect())
    }

    fn reduce_cables(
        &mut self,
        job: &CableJob,
        ks: &[f64],
        lines: Option<&[PoseLines]>,
    ) -> Result<Vec<CandidateReduction>> {
        job.check_lines()?;
        let ls = job.design.ls;
        let own: Vec<PoseLines>;
        let lines = match lines {
            Some(l) if l.len() == job.points.len() => l,
            _ => {
                own = (job.points.par_iter())
                    .map(|p| PoseLines::at((job.mech, job.req), job.anchors, ls, p))
                    .collect();
                &own
            }
        };
        let (m, a) = (job.mech.mass, job.req.accel.value);
        Ok(ks
            .par_iter()
            .map(|&k| {
                (lines.iter().enumerate()).fold(CandidateReduction::default(), |r, (j, l)| {
                    r.fold_point(j as u32, &l.at_k(k, m, a))
                })
            })
            .collect())
    }

    fn k_bounds(&mut self, job: &EvalJob) -> Result<Vec<KBounds>> {
        job.check()?;
        let robot = RobotTerms::of(job.mech);
        let nd = job.designs.len();
        let empty = || vec![KBounds::default(); nd];
        Ok((0..job.poses.len())
            .into_par_iter()
            .filter(|&j| job.poses.masked(j))
            .fold(empty, |mut acc, j| {
                let t = robot.at(job.dirs, &job.poses.point(j));
                for (a, d) in acc.iter_mut().zip(job.designs) {
                    *a = a.fold(&pose_k(job.mech, d.ls, &t, job.req), j as u32);
                }
                acc
            })
            .reduce(empty, |a, b| {
                a.into_iter().zip(b).map(|(x, y)| x.merge(y)).collect()
            }))
    }

    fn reduce(&mut self, job: &EvalJob) -> Result<Vec<CandidateReduction>> {
        job.check()?;
        let robot = RobotTerms::of(job.mech);
        let n = job.poses.len();
        // Runs of blocks in parallel, every candidate per block (its terms stay in cache);
        // each run folds its blocks in pose order, and runs merge with the lower index
        // winning ties, so the result does not depend on the split (as on the GPU).
        let nc = job.designs.len();
        let empty = || vec![CandidateReduction::default(); nc];
        Ok((0..n.div_ceil(BLOCK))
            .into_par_iter()
            .fold(
                || {
                    (
                        empty(),
                        std::array::from_fn::<Vec<f64>, 3, _>(|_| vec![0.0; BLOCK]),
                    )
                },
                |(mut acc, mut scratch), k| {
                    let block = Block::compute(job, &robot, k * BLOCK, ((k + 1) * BLOCK).min(n));
                    for (a, d) in acc.iter_mut().zip(job.designs) {
                        *a = reduce_block(&block, job.mech, d, job.req, &mut scratch, *a);
                    }
                    (acc, scratch)
                },
            )
            .map(|(acc, _)| acc)
            .reduce(empty, |a, b| {
                a.into_iter().zip(b).map(|(x, y)| x.merge(y)).collect()
            }))
    }
}

/// A rigid platform's cables at every point (and orientation), then the clearances.
fn evaluate_spatial_cpu(
    job: &CableJob,
    rigid: &crate::physics::spatial::Rigid,
) -> Vec<GeneralEval> {
    use crate::physics::spatial::{apply_clearance, combine, evaluate_spatial};
    job.points
        .par_iter()
        .enumerate()
        .map(|(j, p)| {
            let os = job.orientations.of(j);
            let mut e = os
                .iter()
                .map(|o| evaluate_spatial(job.mech, job.req, job.anchors, rigid, p, o))
                .reduce(combine)
                .unwrap_or_else(GeneralEval::singular);
            if !e.singular {
                apply_clearance(
                    job.anchors,
                    rigid,
                    job.req,
                    os.iter().map(|o| (*p, *o)),
                    &mut e,
                );
            }
            e
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::backend::Poses;
    use crate::model::Accel;
    use crate::physics::{Directions, Vec3};
    use crate::workspace::directions::fibonacci_sphere;

    /// The vectorised block reduction equals folding the scalar reference, bit for bit, on
    /// poses that include singular, masked-out and unreachable ones and ties.
    #[test]
    fn block_reduction_equals_the_scalar_fold() {
        let mech = Mechanism::default();
        let mut rng = crate::testing::XorShift::new(0x2545_f491_4f6c_dd1d);
        let mut r = || rng.uniform(0.0, 1.0);
        let mut points: Vec<Vec3> = (0..5000)
            .map(|_| Vec3::new(r() - 0.5, r() - 0.5, 1.3 * r() - 0.1))
            .collect();
        points.extend([
            Vec3::zeros(),
            Vec3::new(0.1, 0.1, 0.0),
            Vec3::new(0.0, 0.0, 0.9),
            Vec3::new(0.0, 0.0, 0.9),
        ]);
        let mask: Vec<bool> = (0..points.len()).map(|j| j % 7 != 3).collect();
        let designs = [
            Design { k: 900.0, ls: 0.5 },
            Design::default(),
            Design { k: 4000.0, ls: 1.1 },
        ];
        for (dirs, fmax) in [
            (Directions::Exact, None),
            (Directions::Sampled(fibonacci_sphere(40)), Some(150.0)),
        ] {
            let req = Requirements {
                accel: Accel::from_g(3.0),
                fmin: 10.0,
                fmax,
                ..Default::default()
            };
            let job = EvalJob {
                mech: &mech,
                req: &req,
                dirs: &dirs,
                designs: &designs,
                poses: Poses::Points {
                    points: &points,
                    mask: Some(&mask),
                },
            };
            let fast = CpuBackend::new().reduce(&job).unwrap();
            let full = CpuBackend::new().evaluate(&job).unwrap();
            for (c, f) in fast.iter().enumerate() {
                let slow = (0..points.len()).fold(CandidateReduction::default(), |a, j| {
                    a.fold(j as u32, mask[j], &full[c * points.len() + j])
                });
                assert_eq!(*f, slow, "design {c}");
            }
        }
    }
}
