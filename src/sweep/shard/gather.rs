//! The shards of one sweep gathered for a merge ([`gather`]): only this sweep's, all of them,
//! computed one way.

use super::*;

/// The shards of one sweep gathered from folders, checked to cover every candidate once.
pub struct Gathered {
    pub plan: SweepPlan,
    pub fingerprint: String,
    pub count: usize,
    pub rows: ShardRows,
    pub backends: Vec<crate::backend::BackendInfo>,
    pub threads: Vec<usize>,
}

/// The shards read, each with its file and rows.
type ReadShard = (PathBuf, ShardFile, ShardRows);

/// `wsmap sweep … --merge`: every shard in the folders is of the sweep fingerprinted `want`.
fn only_this_sweep(
    good: &[ReadShard],
    want: &str,
    dirs: &[PathBuf],
    none_unreadable: bool,
) -> Result<()> {
    let other: Vec<&PathBuf> = good
        .iter()
        .filter(|(_, s, _)| s.fingerprint != want)
        .map(|(p, _, _)| p)
        .collect();
    if let Some(p) = other.first() {
        let mine = good.len() - other.len();
        return Err(Error::input(format!(
            "merge: {} belongs to another sweep ({} of the {} shard files \
                there do; {mine} are \
                this sweep's, fingerprint {want}); refusing to merge: use a \
                folder of this sweep's own",
            p.display(),
            other.len(),
            good.len()
        )));
    }
    if good.is_empty() && none_unreadable {
        return Err(Error::input(format!(
            "merge: no shard of this sweep (fingerprint {want}) in {}",
            dirs.iter()
                .map(|d| d.display().to_string())
                .collect::<Vec<_>>()
                .join(", ")
        )));
    }
    Ok(())
}

/// One way of computing the rows (the backend's precision and the method), unless asked.
fn one_way(good: &[ReadShard]) -> Result<()> {
    let how = |s: &ShardFile| format!("{} {} {}", s.backend.kind, s.backend.precision, s.method);
    let Some((p0, first, _)) = good.first() else {
        return Ok(());
    };
    match good.iter().find(|(_, s, _)| how(s) != how(first)) {
        Some((p, s, _)) => Err(Error::input(format!(
            "merge: {} was computed as {} and {} as {}: their rows can differ \
                in the last \
                digits; rerun the shards one way, or --allow-mixed to merge them \
                anyway",
            p0.display(),
            how(first),
            p.display(),
            how(s)
        ))),
        None => Ok(()),
    }
}

/// Reads every shard file in `dirs`; refuses, naming them, missing or incomplete shards, and
/// shards of other inputs or counts.
pub fn gather(dirs: &[PathBuf], expect: Option<&str>, allow_mixed: bool) -> Result<Gathered> {
    let mut good: Vec<(PathBuf, ShardFile, ShardRows)> = Vec::new();
    let mut incomplete: Vec<String> = Vec::new();
    for d in dirs {
        if !d.is_dir() {
            return Err(Error::input(format!(
                "merge: {}: not a folder",
                d.display()
            )));
        }
        for (p, _, _) in list(d)? {
            match read_shard(&p) {
                Ok((s, rows)) => good.push((p, s, rows)),
                Err(e) => incomplete.push(e.to_string()),
            }
        }
    }
    if let Some(want) = expect {
        only_this_sweep(&good, want, dirs, incomplete.is_empty())?;
    }
    let Some((_, first, _)) = good.first() else {
        return Err(Error::input(if incomplete.is_empty() {
            "merge: no shard files (shard-*.json) in the given folders".to_string()
        } else {
            format!("merge: no complete shard: {}", incomplete.join("; "))
        }));
    };
    let (fp, count) = (first.fingerprint.clone(), first.shard_count);
    if let Some((p, s, _)) = good.iter().find(|(_, s, _)| s.fingerprint != fp) {
        return Err(Error::input(format!(
            "merge: {} comes from other inputs (fingerprint {} where the \
                others have {fp}); \
                refusing to combine them",
            p.display(),
            s.fingerprint
        )));
    }
    if !allow_mixed {
        one_way(&good)?;
    }
    if let Some((p, s, _)) = good.iter().find(|(_, s, _)| s.shard_count != count) {
        return Err(Error::input(format!(
            "merge: {} is one of {} shards where the others are of {count}",
            p.display(),
            s.shard_count
        )));
    }
    let plan = first.inputs.to_plan()?;
    let n = plan.n_candidates();
    let mut slots: Vec<Option<usize>> = vec![None; count];
    for (g, (p, s, _)) in good.iter().enumerate() {
        if s.shard_index >= count
            || s.candidates != <[usize; 2]>::from(block(s.shard_index, count, n))
        {
            return Err(Error::input(format!(
                "merge: {}: candidates {:?} are not block {} of {count} of {n}",
                p.display(),
                s.candidates,
                s.shard_index
            )));
        }
        match slots[s.shard_index] {
            Some(h) if good[h].1.rows != s.rows => {
                return Err(Error::input(format!(
                    "merge: {} and {} hold different rows for shard {}",
                    good[h].0.display(),
                    p.display(),
                    s.shard_index
                )))
            }
            Some(_) => {}
            None => slots[s.shard_index] = Some(g),
        }
    }
    let missing: Vec<usize> = (0..count).filter(|&i| slots[i].is_none()).collect();
    if !missing.is_empty() || !incomplete.is_empty() {
        let join = |f: &dyn Fn(usize) -> u64| {
            missing
                .iter()
                .map(|&i| f(i).to_string())
                .collect::<Vec<_>>()
                .join(",")
        };
        let mut msg = format!("merge: {} of {count} shards missing", missing.len());
        if !missing.is_empty() {
            let (one, many) = ("shard index", "shard indices");
            let word = |n: usize, a: &'static str, b: &'static str| if n == 1 { a } else { b };
            msg.push_str(&format!(
                " ({} {}",
                word(missing.len(), one, many),
                join(&|i| i as u64)
            ));
            // The array IDs that compute them, from the geometry the present shards recorded:
            // named beside the indices (a 1-based array's ID 6 computes shard 5).
            match good.iter().find_map(|(_, s, _)| s.array) {
                Some(g) => msg.push_str(&format!(
                    " = array task {} {}; rerun them with sbatch --array={} and the \
                        same script \
                        and -o folder",
                    word(missing.len(), "ID", "IDs"),
                    join(&|i| g.min + i as u64 * g.step),
                    join(&|i| g.min + i as u64 * g.step)
                )),
                None => msg.push_str(
                    "; rerun them with --shard-index I --shard-count N into the same \
                        -o folder",
                ),
            }
            msg.push(')');
        }
        if !incomplete.is_empty() {
            msg.push_str(&format!("; unreadable: {}", incomplete.join("; ")));
        }
        return Err(Error::input(msg));
    }
    let mut rows = if plan.cfg.cables.is_square() {
        ShardRows::Seed(Vec::with_capacity(n))
    } else {
        ShardRows::General(Vec::with_capacity(n))
    };
    let (mut backends, mut threads) = (Vec::new(), Vec::new());
    for g in slots.into_iter().flatten() {
        let (_, s, r) = &good[g];
        rows.extend(r);
        backends.push(s.backend.clone());
        threads.push(s.threads);
    }
    Ok(Gathered {
        plan,
        fingerprint: fp,
        count,
        rows,
        backends,
        threads,
    })
}
