//! Sharded sweeps: which shard this process runs (flags, Slurm job arrays, indexed jobs, the
//! tasks of a step), the typed shard file and the checks `wsmap merge` makes before combining.
//! Shard files are read with serde_json's exact float parser, so a shard read back always
//! reproduces the fingerprint of its inputs ([`super::inputs`]).

mod gather;
mod select;

pub use gather::*;
pub use select::*;

use super::inputs::{Fnv, SweepInputs};
use super::rows::{Row, SWEEP_HEADER};
use super::SweepPlan;
use crate::error::{Error, Result};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// Version of the shard file format (2: typed inputs, array geometry, thread count).
pub const SHARD_FORMAT: u32 = 3;

/// How a Slurm job array numbers its elements: IDs `min, min + step, …`; shard index
/// (ID − min) / step. Recorded in every shard so that a resubmitted element (whose own
/// SLURM_ARRAY_TASK_MIN is its ID) finds its place in the original array.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct ArrayGeometry {
    pub min: u64,
    pub step: u64,
}

/// A shard file: one contiguous block of candidates of one sweep.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct ShardFile {
    pub wsmap_shard: u32,
    pub fingerprint: String,
    pub shard_index: usize,
    pub shard_count: usize,
    /// Candidates [c0, c1).
    pub candidates: [usize; 2],
    /// The job array this shard was computed in, if any.
    pub array: Option<ArrayGeometry>,
    pub inputs: SweepInputs,
    /// What ran it, and how the rows were computed (`lines` or `brute`): shards that differ in
    /// either are not merged unless asked (`--allow-mixed`), their rows can differ in the last
    /// digits (f32 on a GPU, another tie rule for the positions of extremes).
    pub backend: crate::backend::BackendInfo,
    pub method: String,
    /// FNV-1a (64 bit, hex) of the rows, each followed by a newline: an edited row is refused.
    pub rows_checksum: String,
    /// Worker threads used.
    pub threads: usize,
    pub seconds: f64,
    pub header: String,
    /// `sweep.csv` lines of the block, in candidate order.
    pub rows: Vec<String>,
}

/// The part of a shard file that says which sweep and which block it is (the rows are skipped).
#[derive(Clone, Debug, Deserialize)]
pub struct ShardHead {
    pub fingerprint: String,
    pub shard_index: usize,
    pub shard_count: usize,
    pub array: Option<ArrayGeometry>,
}

/// `shard-IIII-of-NNNN.json`.
pub fn shard_name(i: usize, n: usize) -> String {
    format!("shard-{i:04}-of-{n:04}.json")
}

/// (index, count) from a file name written by [`shard_name`].
pub fn parse_shard_name(name: &str) -> Option<(usize, usize)> {
    let rest = name.strip_prefix("shard-")?.strip_suffix(".json")?;
    let (i, n) = rest.split_once("-of-")?;
    let digits = |s: &str| !s.is_empty() && s.bytes().all(|b| b.is_ascii_digit());
    if !digits(i) || !digits(n) {
        return None;
    }
    Some((i.parse().ok()?, n.parse().ok()?))
}

/// Reads and checks a whole shard file: format, header, row count, rows parse, and the
/// fingerprint recomputed from the stored inputs.
pub fn read_shard(path: &Path) -> Result<(ShardFile, ShardRows)> {
    let bad = |m: &str| {
        Error::input(format!(
            "{}: not a complete wsmap shard ({m})",
            path.display()
        ))
    };
    let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
    let s: ShardFile = serde_json::from_str(&text).map_err(|e| bad(&e.to_string()))?;
    if s.wsmap_shard != SHARD_FORMAT {
        return Err(bad(&format!(
            "format {} where this wsmap writes {SHARD_FORMAT}; rerun that shard",
            s.wsmap_shard
        )));
    }
    let general = !s.inputs.cables().is_square();
    let header = if general {
        super::rows::GENERAL_SWEEP_HEADER
    } else {
        SWEEP_HEADER
    };
    if s.header != header {
        return Err(bad("header"));
    }
    let [c0, c1] = s.candidates;
    if c1 < c0 || s.rows.len() != c1 - c0 {
        return Err(bad("row count"));
    }
    let rows = if general {
        ShardRows::General(
            s.rows
                .iter()
                .map(|l| super::rows::GeneralRow::from_csv(l))
                .collect::<Option<_>>()
                .ok_or_else(|| bad("malformed row"))?,
        )
    } else {
        ShardRows::Seed(
            s.rows
                .iter()
                .map(|l| Row::from_csv(l))
                .collect::<Option<_>>()
                .ok_or_else(|| bad("malformed row"))?,
        )
    };
    if s.inputs.fingerprint() != s.fingerprint {
        return Err(bad("its stored inputs do not match its fingerprint"));
    }
    if rows_checksum(&s.rows) != s.rows_checksum {
        return Err(bad(
            "its rows do not match their checksum: edited after it was written?",
        ));
    }
    // Each row is the candidate its place says, with counts that can be.
    let plan = s.inputs.to_plan()?;
    let designs = |j: usize| plan.design(c0 + j);
    let row_ok = |j: usize, (k, ls): (f64, f64), counts: [u64; 3], flags: (bool, bool)| {
        let d = designs(j);
        let [n, reach, feas] = counts;
        k.to_bits() == d.k.to_bits()
            && ls.to_bits() == d.ls.to_bits()
            && reach <= n
            && feas <= reach
            && (!flags.1 || flags.0)
    };
    let bad_row = match &rows {
        ShardRows::Seed(r) => r.iter().enumerate().position(|(j, r)| {
            !row_ok(
                j,
                (r.k, r.ls),
                [r.n_points, r.n_reachable, r.n_feasible],
                (r.task_reachable, r.feasible),
            ) || (r.t_min > r.t_max && !r.no_usable_point())
        }),
        ShardRows::General(r) => r.iter().enumerate().position(|(j, r)| {
            !row_ok(
                j,
                (r.k, r.ls),
                [r.n_points as u64, r.n_reachable as u64, r.n_feasible as u64],
                (true, r.feasible),
            )
        }),
    };
    if let Some(j) = bad_row {
        return Err(bad(&format!(
            "row {} is not candidate {} of its inputs (k, L_s or counts do not fit)",
            j + 1,
            c0 + j
        )));
    }
    Ok((s, rows))
}

/// [`ShardFile::rows_checksum`] of `rows`.
pub fn rows_checksum(rows: &[String]) -> String {
    let mut h = Fnv(0xcbf2_9ce4_8422_2325);
    for r in rows {
        h.bytes(r.as_bytes());
        h.bytes(b"\n");
    }
    format!("{:016x}", h.0)
}

/// A shard's rows: the three-group robot's, or a general cable robot's.
#[derive(Clone, Debug, PartialEq)]
pub enum ShardRows {
    Seed(Vec<Row>),
    General(Vec<super::rows::GeneralRow>),
}

impl ShardRows {
    fn extend(&mut self, other: &ShardRows) {
        match (self, other) {
            (ShardRows::Seed(a), ShardRows::Seed(b)) => a.extend(b.iter().cloned()),
            (ShardRows::General(a), ShardRows::General(b)) => a.extend(b.iter().cloned()),
            // One fingerprint covers the cables, so the shards of one sweep are one kind.
            _ => unreachable!("shards of one fingerprint hold one kind of row"),
        }
    }
}

/// Reads only the identifying part of a shard file.
pub fn read_head(path: &Path) -> Result<ShardHead> {
    let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
    serde_json::from_str(&text).map_err(|e| {
        Error::input(format!(
            "{}: not a complete wsmap shard ({e})",
            path.display()
        ))
    })
}

/// The shard files in `dir` (by name), sorted by name.
pub fn list(dir: &Path) -> Result<Vec<(PathBuf, usize, usize)>> {
    let mut out = Vec::new();
    let entries = match std::fs::read_dir(dir) {
        Ok(e) => e,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(out),
        Err(e) => return Err(Error::io(dir, e)),
    };
    for e in entries {
        let p = e.map_err(|e| Error::io(dir, e))?.path();
        let name = p
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        if let Some((i, n)) = parse_shard_name(&name) {
            out.push((p, i, n));
        }
    }
    out.sort();
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::{Mechanism, Requirements};
    use crate::sweep::inputs::DirectionsInput;

    fn env_of(pairs: &[(&str, &str)]) -> impl Fn(&str) -> Option<String> {
        let v: Vec<(String, String)> = pairs
            .iter()
            .map(|(a, b)| (a.to_string(), b.to_string()))
            .collect();
        move |k| v.iter().find(|(a, _)| a == k).map(|(_, b)| b.clone())
    }

    fn slurm(id: u64, min: u64, max: u64, step: Option<u64>, count: u64) -> Vec<(String, String)> {
        let mut v = vec![
            ("SLURM_ARRAY_TASK_ID".to_string(), id.to_string()),
            ("SLURM_ARRAY_TASK_MIN".into(), min.to_string()),
            ("SLURM_ARRAY_TASK_MAX".into(), max.to_string()),
            ("SLURM_ARRAY_TASK_COUNT".into(), count.to_string()),
        ];
        if let Some(s) = step {
            v.push(("SLURM_ARRAY_TASK_STEP".into(), s.to_string()));
        }
        v
    }

    fn sel(
        env: &[(String, String)],
        count: Option<usize>,
        fixed: Option<&Fixed>,
    ) -> Result<Option<Selection>> {
        let pairs: Vec<(&str, &str)> = env.iter().map(|(a, b)| (a.as_str(), b.as_str())).collect();
        select(None, count, &env_of(&pairs), fixed)
    }

    /// The variables as a real Slurm 22.05 sets them (seen with scripts/slurm): the batch step
    /// of `sbatch --ntasks=2` has SLURM_NTASKS=2 and SLURM_PROCID=0 but runs once; the tasks of
    /// `srun --ntasks=2` add SLURM_STEP_NUM_TASKS=2 and SLURM_PROCID 0 and 1.
    #[test]
    fn the_tasks_of_a_step_are_the_shards_and_an_array_element_runs_one() {
        let v = |pairs: &[(&str, &str)]| -> Vec<(String, String)> {
            pairs
                .iter()
                .map(|(a, b)| (a.to_string(), b.to_string()))
                .collect()
        };
        let batch = v(&[("SLURM_NTASKS", "2"), ("SLURM_PROCID", "0")]);
        assert_eq!(sel(&batch, None, None).unwrap(), None);
        for id in 0..2 {
            let procid = id.to_string();
            let task = v(&[
                ("SLURM_NTASKS", "2"),
                ("SLURM_STEP_NUM_TASKS", "2"),
                ("SLURM_PROCID", &procid),
            ]);
            let s = sel(&task, None, None).unwrap().unwrap();
            assert_eq!((s.index, s.count, s.array), (id, 2, None));
            let e = sel(&task, Some(3), None).unwrap_err().to_string();
            assert!(
                e.contains("SLURM_STEP_NUM_TASKS=2") && e.contains("says 3"),
                "{e}"
            );
        }
        let mut element = slurm(1, 0, 3, None, 4);
        element.extend(v(&[("SLURM_STEP_NUM_TASKS", "2"), ("SLURM_PROCID", "1")]));
        let e = sel(&element, None, None).unwrap_err().to_string();
        assert!(e.contains("array element 1 runs 2 tasks"), "{e}");
        // One task per element, as usual.
        let mut element = slurm(1, 0, 3, None, 4);
        element.extend(v(&[("SLURM_STEP_NUM_TASKS", "1"), ("SLURM_PROCID", "0")]));
        assert_eq!(sel(&element, None, None).unwrap().unwrap().index, 1);
    }

    #[test]
    fn plain_and_stepped_arrays() {
        let s = sel(&slurm(3, 0, 15, None, 16), None, None)
            .unwrap()
            .unwrap();
        assert_eq!((s.index, s.count), (3, 16));
        // --array=0-15:2 → IDs 0, 2, …, 14, eight elements.
        let s = sel(&slurm(6, 0, 14, Some(2), 8), None, None)
            .unwrap()
            .unwrap();
        assert_eq!((s.index, s.count), (3, 8));
        assert_eq!(s.array, Some(ArrayGeometry { min: 0, step: 2 }));
        // --array=1-16 (people who count from 1).
        let s = sel(&slurm(16, 1, 16, None, 16), None, None)
            .unwrap()
            .unwrap();
        assert_eq!((s.index, s.count), (15, 16));
    }

    #[test]
    fn resubmitted_element_takes_its_place_in_the_original_array() {
        let fixed = Fixed {
            count: 16,
            array: Some(ArrayGeometry { min: 0, step: 1 }),
        };
        // sbatch --array=2 gives ID = MIN = MAX = 2, COUNT = 1.
        let s = sel(&slurm(2, 2, 2, None, 1), None, Some(&fixed))
            .unwrap()
            .unwrap();
        assert_eq!((s.index, s.count), (2, 16));
        // With nothing in the folder it is refused, not run as the whole sweep.
        let e = sel(&slurm(2, 2, 2, None, 1), None, None)
            .unwrap_err()
            .to_string();
        assert!(e.contains("--shard-count"), "{e}");
        // With --shard-count it is shard 2 of 16.
        let s = sel(&slurm(2, 2, 2, None, 1), Some(16), None)
            .unwrap()
            .unwrap();
        assert_eq!((s.index, s.count), (2, 16));
        // Element 4 of a stepped array 0-15:2 resubmitted: index 2 of 8.
        let fixed = Fixed {
            count: 8,
            array: Some(ArrayGeometry { min: 0, step: 2 }),
        };
        let s = sel(&slurm(4, 4, 4, None, 1), None, Some(&fixed))
            .unwrap()
            .unwrap();
        assert_eq!((s.index, s.count), (2, 8));
        // An ID that is not an element of the original array.
        assert!(sel(&slurm(5, 5, 5, None, 1), None, Some(&fixed)).is_err());
        // The folder's count wins over a disagreeing flag: refused.
        assert!(sel(&slurm(4, 4, 4, None, 1), Some(16), Some(&fixed)).is_err());
    }

    #[test]
    fn malformed_variables_are_refused() {
        for (k, v) in [
            ("SLURM_ARRAY_TASK_ID", "abc"),
            ("SLURM_ARRAY_TASK_ID", "-1"),
            ("SLURM_ARRAY_TASK_MIN", "x"),
            ("SLURM_ARRAY_TASK_STEP", "0"),
            ("SLURM_ARRAY_TASK_COUNT", "1.5"),
        ] {
            let mut e = slurm(3, 0, 15, None, 16);
            e.retain(|(a, _)| a != k);
            e.push((k.into(), v.into()));
            assert!(sel(&e, None, None).is_err(), "{k}={v}");
        }
        // MIN > ID, ID > MAX, COUNT inconsistent with MIN/MAX/STEP.
        assert!(sel(&slurm(3, 4, 15, None, 12), None, None).is_err());
        assert!(sel(&slurm(16, 0, 15, None, 16), None, None).is_err());
        assert!(sel(&slurm(3, 0, 15, None, 9), None, None).is_err());
        // ID without MIN.
        let e = env_of(&[("SLURM_ARRAY_TASK_ID", "3")]);
        assert!(select(None, None, &e, None).is_err());
        // Not in an array: no shard; a lone --shard-count is refused.
        let none = env_of(&[]);
        assert_eq!(select(None, None, &none, None).unwrap(), None);
        assert!(select(None, Some(4), &none, None).is_err());
        assert!(select(Some(4), Some(4), &none, None).is_err());
        assert_eq!(
            select(Some(1), Some(4), &none, None)
                .unwrap()
                .unwrap()
                .index,
            1
        );
    }

    #[test]
    fn blocks_cover_every_candidate_once() {
        for (n, count) in [(0, 3), (7, 3), (614_400, 16), (5, 8)] {
            let mut at = 0;
            for i in 0..count {
                let (a, b) = block(i, count, n);
                assert_eq!(a, at);
                at = b;
            }
            assert_eq!(at, n);
        }
    }

    #[test]
    fn names_round_trip() {
        assert_eq!(parse_shard_name(&shard_name(3, 16)), Some((3, 16)));
        assert_eq!(parse_shard_name("shard-0003-of-0016.json.tmp"), None);
        assert_eq!(parse_shard_name(".shard-0003-of-0016.json.tmp-1"), None);
        assert_eq!(parse_shard_name("shard--of-0016.json"), None);
    }

    #[test]
    fn fingerprint_survives_text_round_trip_of_awkward_floats() {
        let plan = |ks: Vec<f64>, lss: Vec<f64>| SweepInputs {
            axes: Default::default(),
            cables: None,
            directions: DirectionsInput::Vectors(vec![[0.1 + 0.2, 1.0 / 3.0, 2f64.sqrt() / 7.0]]),
            grid: 24,
            k: ks,
            ls: lss,
            mechanism: Mechanism::default(),
            min_height: 0.25,
            requirements: Requirements::default(),
            task: "inscribed".into(),
            task_points: None,
        };
        let lss: Vec<f64> = (0..7).map(|i| 0.4 + i as f64 * (0.8 / 6.0)).collect();
        let ks: Vec<f64> = (0..960)
            .map(|i| 200.0 + i as f64 * (5800.0 / 959.0))
            .collect();
        let a = plan(ks, lss);
        let text = serde_json::to_string(&a).unwrap();
        let b: SweepInputs = serde_json::from_str(&text).unwrap();
        assert_eq!(a, b);
        assert_eq!(a.fingerprint(), b.fingerprint());
        // A one-ulp change changes the fingerprint.
        let mut c = b.clone();
        c.ls[3] = f64::from_bits(c.ls[3].to_bits() + 1);
        assert_ne!(a.fingerprint(), c.fingerprint());
    }
}
