//! Which shard a run computes: from the flags, the job array's variables or the folder's fixed
//! count ([`select`]), and its block of rows ([`block`]).

use super::*;

/// What an output folder's existing shards of *this* sweep fix: the shard count and the
/// array geometry of the first shard written.
#[derive(Clone, Debug, PartialEq)]
pub struct Fixed {
    pub count: usize,
    pub array: Option<ArrayGeometry>,
}

/// Looks at the shards already in `dir`: `Ok(None)` when there are none; refuses a folder that
/// mixes shard counts, or (without `force`) holds shards of other inputs.
pub fn fixed_by_folder(dir: &Path, fingerprint: &str, force: bool) -> Result<Option<Fixed>> {
    let files = list(dir)?;
    let mut counts: Vec<usize> = files.iter().map(|f| f.2).collect();
    counts.sort_unstable();
    counts.dedup();
    if counts.len() > 1 && !force {
        return Err(Error::input(format!(
            "{}: holds shards of {} different shard counts ({counts:?}); use \
                another -o folder",
            dir.display(),
            counts.len()
        )));
    }
    // The oldest shard of this sweep fixes the geometry.
    let mut heads = Vec::new();
    for (p, _, _) in &files {
        let modified = std::fs::metadata(p).and_then(|m| m.modified()).ok();
        match read_head(p) {
            Ok(h) if h.fingerprint == fingerprint => heads.push((modified, h)),
            Ok(h) if !force => {
                return Err(Error::input(format!(
                    "{}: a shard of other inputs (fingerprint {}, this sweep's is \
                        {fingerprint}); use another -o folder, or --force to replace it",
                    p.display(),
                    h.fingerprint
                )))
            }
            // Unreadable files are reported by merge; they fix nothing here.
            _ => {}
        }
    }
    heads.sort_by_key(|(m, h)| (*m, h.shard_index));
    Ok(heads.into_iter().next().map(|(_, h)| Fixed {
        count: h.shard_count,
        array: h.array,
    }))
}

/// The shard this process runs.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Selection {
    pub index: usize,
    pub count: usize,
    pub array: Option<ArrayGeometry>,
}

/// Chooses the shard from the flags, the environment (`env` reads a variable) and what the
/// output folder already fixes. In order:
///
/// 1. `--shard-index I` (with `--shard-count N`, or the folder's count).
/// 2. `SLURM_ARRAY_TASK_ID`: the count is the folder's (its first shard's), else
///    `--shard-count`, else this array's (`SLURM_ARRAY_TASK_COUNT`, checked against MIN, MAX and
///    STEP); the index is (ID − MIN) / STEP with the folder's MIN and STEP when it has shards.
///    A one-element array (a resubmitted element) with nothing to fix the count is refused.
/// 3. `JOB_COMPLETION_INDEX` (Kubernetes indexed jobs) with the count as above.
/// 4. `SLURM_PROCID` of a step of `SLURM_STEP_NUM_TASKS` > 1 tasks (`srun --ntasks=N` without
///    an array): shard PROCID of NTASKS. An array element whose step runs several tasks is
///    refused: every task would compute the element's one shard. (The batch step sets
///    `SLURM_NTASKS` but runs the script once, so it is no shard.)
///
/// Every inconsistency or malformed variable is refused with one line.
pub fn select(
    index_flag: Option<usize>,
    count_flag: Option<usize>,
    env: &dyn Fn(&str) -> Option<String>,
    fixed: Option<&Fixed>,
) -> Result<Option<Selection>> {
    let num = |k: &str| env_num(env, k);
    if let (Some(n), Some(f)) = (count_flag, fixed) {
        if n != f.count {
            return Err(Error::input(format!(
                "--shard-count {n}: the output folder already holds shards of {} \
                    for these inputs",
                f.count
            )));
        }
    }
    let fixed_count = fixed.map(|f| f.count).or(count_flag);
    let step_tasks = num("SLURM_STEP_NUM_TASKS")?.filter(|&n| n > 1);
    if let Some(i) = index_flag {
        let n = fixed_count.ok_or_else(|| {
            Error::input(
                "--shard-index needs --shard-count (or a folder that already holds \
                shards of this sweep)",
            )
        })?;
        return checked(i, n, None, &format!("--shard-index {i}"));
    }
    if let Some(id) = num("SLURM_ARRAY_TASK_ID")? {
        if let Some(n) = step_tasks {
            return Err(Error::input(format!(
                "SLURM_STEP_NUM_TASKS={n}: array element {id} runs {n} tasks (srun \
                    --ntasks={n}), and every one would compute its one shard; run one \
                    task per element (no srun, or srun --ntasks=1), or drop the array \
                    and let the {n} tasks be the shards"
            )));
        }
        return array_element(id, env, fixed, fixed_count);
    }
    if let Some(j) = num("JOB_COMPLETION_INDEX")? {
        let n = fixed_count.ok_or_else(|| {
            Error::input(format!(
                "JOB_COMPLETION_INDEX={j} needs --shard-count N (the job's completions)"
            ))
        })?;
        return checked(j as usize, n, None, &format!("JOB_COMPLETION_INDEX={j}"));
    }
    if let Some(n) = step_tasks {
        let id = num("SLURM_PROCID")?.ok_or_else(|| {
            Error::input(format!(
                "SLURM_STEP_NUM_TASKS={n} is set but SLURM_PROCID is not"
            ))
        })?;
        if let Some(f) = fixed_count.filter(|&f| f as u64 != n) {
            return Err(Error::input(format!(
                "SLURM_STEP_NUM_TASKS={n}: the step's tasks are the shards, but \
                    the output \
                    folder or --shard-count says {f}; run {f} tasks (srun --ntasks={f})"
            )));
        }
        return checked(id as usize, n as usize, None, &format!("SLURM_PROCID={id}"));
    }
    if count_flag.is_some() {
        return Err(Error::input(
            "--shard-count needs --shard-index, SLURM_ARRAY_TASK_ID or \
                JOB_COMPLETION_INDEX",
        ));
    }
    Ok(None)
}

/// A whole number ≥ 0 from the variable `k`, `None` when unset.
fn env_num(env: &dyn Fn(&str) -> Option<String>, k: &str) -> Result<Option<u64>> {
    match env(k) {
        None => Ok(None),
        Some(v) => v.trim().parse::<u64>().map(Some).map_err(|_| {
            Error::input(format!(
                "{k}={v}: not a whole number ≥ 0 (is this a Slurm job array element?)"
            ))
        }),
    }
}

/// Shard `index` of `count`, both checked (`what` names where the index came from).
fn checked(
    index: usize,
    count: usize,
    array: Option<ArrayGeometry>,
    what: &str,
) -> Result<Option<Selection>> {
    if count == 0 {
        return Err(Error::input("--shard-count 0: need at least one shard"));
    }
    if index >= count {
        return Err(Error::input(format!(
            "{what}: shard index {index} is not below the shard count {count}"
        )));
    }
    Ok(Some(Selection {
        index,
        count,
        array,
    }))
}

/// The shard of job array element `id` (step 2 of [`select`]): the array's MIN, MAX, STEP and
/// COUNT checked, the count and geometry the folder's when it already holds shards.
fn array_element(
    id: u64,
    env: &dyn Fn(&str) -> Option<String>,
    fixed: Option<&Fixed>,
    fixed_count: Option<usize>,
) -> Result<Option<Selection>> {
    let num = |k: &str| env_num(env, k);
    let need = |k: &str| -> Result<u64> {
        num(k)?
            .ok_or_else(|| Error::input(format!("SLURM_ARRAY_TASK_ID={id} is set but {k} is not")))
    };
    let (min, max) = (need("SLURM_ARRAY_TASK_MIN")?, need("SLURM_ARRAY_TASK_MAX")?);
    let step = num("SLURM_ARRAY_TASK_STEP")?.unwrap_or(1);
    let n_env = need("SLURM_ARRAY_TASK_COUNT")?;
    if step == 0 {
        return Err(Error::input(
            "SLURM_ARRAY_TASK_STEP=0: not a valid array step",
        ));
    }
    if !(min <= id && id <= max) {
        return Err(Error::input(format!(
            "SLURM_ARRAY_TASK_ID={id} lies outside SLURM_ARRAY_TASK_MIN={min} .. \
                SLURM_ARRAY_TASK_MAX={max}"
        )));
    }
    // A stepped array 0-15:2 runs IDs 0, 2, …, 14: COUNT = (MAX − MIN) / STEP + 1.
    // (Slurm gives no STEP for an irregular list such as 1,4,9; its COUNT then differs.)
    let regular = (max - min) % step == 0 && (max - min) / step + 1 == n_env;
    let this_array = ArrayGeometry { min, step };
    let geometry = match fixed.and_then(|f| f.array) {
        Some(g) => g,
        None if fixed_count.is_some_and(|n| n as u64 != n_env) => {
            // A partial resubmission with --shard-count into a folder with no array
            // shards: array IDs count from 0.
            ArrayGeometry { min: 0, step }
        }
        None => this_array,
    };
    let count = match fixed_count {
        Some(n) => n,
        None => {
            if !regular {
                return Err(Error::input(format!(
                    "SLURM_ARRAY_TASK_COUNT={n_env} does not match MIN={min}, MAX={max}, \
                        STEP={step}: for an irregular array give --shard-count N"
                )));
            }
            if n_env == 1 && id > 0 {
                return Err(Error::input(format!(
                    "SLURM_ARRAY_TASK_ID={id} is the only element of its array (a \
                        resubmitted element?) and the output folder holds no shards of \
                        this sweep to fix the shard count: give --shard-count N, the \
                        original array's count"
                )));
            }
            n_env as usize
        }
    };
    if id < geometry.min || !(id - geometry.min).is_multiple_of(geometry.step) {
        return Err(Error::input(format!(
            "SLURM_ARRAY_TASK_ID={id} is not an element of the original array \
                (IDs {}, {}, \
                … step {}) that wrote this folder's shards",
            geometry.min,
            geometry.min + geometry.step,
            geometry.step
        )));
    }
    let index = ((id - geometry.min) / geometry.step) as usize;
    checked(
        index,
        count,
        Some(geometry),
        &format!("SLURM_ARRAY_TASK_ID={id}"),
    )
}

/// Candidates [c0, c1) of shard `index` of `count` over `n` candidates.
pub fn block(index: usize, count: usize, n: usize) -> (usize, usize) {
    let at = |i: usize| ((i as u128 * n as u128) / count as u128) as usize;
    (at(index), at(index + 1))
}
