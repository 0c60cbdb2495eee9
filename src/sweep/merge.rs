//! The shard files of a sweep written, and `wsmap merge`: every shard of one sweep checked
//! ([`super::shard::gather`]) and combined into the unsharded run's files.

use super::output::{finish, HowRun};
use super::summary::{SweepSummary, SweepTimings};
use super::SweepPlan;
use crate::backend::BackendInfo;
use crate::error::{Error, Result};
use crate::io::outdir::OutputDir;
use crate::ui::RunOptions;

/// Writes one shard file (typed: [`super::shard::ShardFile`]).
pub fn write_shard(
    mut file: crate::io::AtomicFile,
    plan: &SweepPlan,
    sel: super::shard::Selection,
    (c0, c1): (usize, usize),
    (header, rows): (&str, Vec<String>),
    (be, method): (&BackendInfo, super::Method),
    seconds: f64,
) -> Result<()> {
    let s = super::shard::ShardFile {
        wsmap_shard: super::shard::SHARD_FORMAT,
        fingerprint: plan.fingerprint(),
        shard_index: sel.index,
        shard_count: sel.count,
        candidates: [c0, c1],
        array: sel.array,
        inputs: plan.inputs(),
        backend: be.clone(),
        method: method.name().into(),
        rows_checksum: super::shard::rows_checksum(&rows),
        threads: rayon::current_num_threads(),
        seconds,
        header: header.to_string(),
        rows,
    };
    serde_json::to_writer(file.writer(), &s).map_err(|e| {
        if e.is_io() {
            Error::io(file.target(), e.into())
        } else {
            Error::json("shard", e)
        }
    })?;
    file.commit()
}

/// What `wsmap merge` is asked to do.
#[derive(Clone, Debug)]
pub struct MergePlan {
    /// Folders holding the shards.
    pub dirs: Vec<std::path::PathBuf>,
    /// `None`: `merged` inside the first folder.
    pub output: Option<std::path::PathBuf>,
    /// The fingerprint of the one sweep to merge (`wsmap sweep … --merge`): a shard of any
    /// other sweep in the folders is refused, named. `None` (`wsmap merge`): whatever sweep
    /// the shards agree on.
    pub expect: Option<String>,
    /// `--allow-mixed`: merge shards computed on different backends or by different methods.
    pub allow_mixed: bool,
    pub run: RunOptions,
}

/// `wsmap merge DIR…`: every shard of one sweep, checked and combined.
/// Merges the shards into one sweep's files; returns the summary.
pub fn merge(plan: &MergePlan) -> Result<SweepSummary> {
    let g = super::shard::gather(&plan.dirs, plan.expect.as_deref(), plan.allow_mixed)?;
    let target = plan
        .output
        .clone()
        .unwrap_or_else(|| plan.dirs[0].join("merged"));
    let out = OutputDir::create(&target, plan.run.force)?;
    debug_assert_eq!(g.fingerprint, g.plan.fingerprint());
    let rows = match g.rows {
        super::shard::ShardRows::Seed(r) => r,
        super::shard::ShardRows::General(r) => {
            // A general cable robot's shards: its files from the rows, the curve recomputed.
            let how = super::general::Merged {
                shards: g.count,
                threads_per_shard: g.threads,
                backends: g.backends,
            };
            return super::general::write_merged(&g.plan, r, how, out, &plan.run);
        }
    };
    // The design curve from the shards' inputs, on the f64 CPU reference (merge has no GPU).
    let curve = super::curve_over_space(&g.plan, &mut crate::backend::cpu::CpuBackend::new())?;
    finish(
        &g.plan,
        &rows,
        &curve,
        out,
        HowRun {
            backends: g.backends,
            timings: SweepTimings::Merged {
                shards: g.count,
                threads_per_shard: g.threads,
            },
            refined: None,
        },
        &plan.run,
    )
}
