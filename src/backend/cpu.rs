//! The CPU backend: the f64 reference physics in parallel on all cores (rayon). Pose terms
//! are computed once per position and shared by every candidate, as on the GPU.

use super::{Backend, BackendInfo, CandidateReduction, EvalJob};
use crate::error::Result;
use crate::physics::{evaluate_candidate, pose_terms, winch_points, PoseEval, PoseTerms};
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
    let winches = winch_points(job.mech);
    (0..job.poses.len())
        .into_par_iter()
        .map(|j| pose_terms(job.mech, &winches, job.dirs, &job.poses.point(j)))
        .collect()
}

impl Backend for CpuBackend {
    fn info(&self) -> BackendInfo {
        BackendInfo {
            kind: "cpu",
            name: format!("CPU, {} threads (rayon, f64)", rayon::current_num_threads()),
            precision: "f64",
            adapter: None,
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

    fn reduce(&mut self, job: &EvalJob) -> Result<Vec<CandidateReduction>> {
        job.check()?;
        let terms = all_pose_terms(job);
        let masked: Vec<bool> = (0..terms.len())
            .into_par_iter()
            .map(|j| job.poses.masked(j))
            .collect();
        Ok(job
            .designs
            .iter()
            .map(|d| {
                terms
                    .par_iter()
                    .zip(&masked)
                    .enumerate()
                    .fold(CandidateReduction::default, |acc, (j, (t, &m))| {
                        acc.fold(j as u32, m, &evaluate_candidate(job.mech, d, job.req, t))
                    })
                    .reduce(CandidateReduction::default, CandidateReduction::merge)
            })
            .collect())
    }
}
