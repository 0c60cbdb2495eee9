//! The cluster path: shards written under Slurm-array variables as Slurm really sets them
//! (plain, stepped, a resubmitted element), merged byte for byte equal to an unsharded run
//! for ranges whose values are 17-digit floats; refusals of malformed variables, of shards
//! of other inputs, and a merge that names exactly what is missing. (The same on a real
//! single-node Slurm: scripts/slurm/ci.sh, run by .ci/run.)

mod common;

use common::{ok, refused};
use std::path::Path;
use std::process::Output;

fn wsmap(args: &[String], dir: &Path, env: &[(&str, String)]) -> Output {
    common::wsmap_env(args, dir, env)
}

fn strings(a: &[&str]) -> Vec<String> {
    a.iter().map(|s| s.to_string()).collect()
}

/// The variables Slurm sets in element `id` of `--array=min-max:step`.
fn element(id: u64, min: u64, max: u64, step: u64) -> Vec<(&'static str, String)> {
    let mut v = vec![
        ("SLURM_ARRAY_TASK_ID", id.to_string()),
        ("SLURM_ARRAY_TASK_MIN", min.to_string()),
        ("SLURM_ARRAY_TASK_MAX", max.to_string()),
        (
            "SLURM_ARRAY_TASK_COUNT",
            ((max - min) / step + 1).to_string(),
        ),
    ];
    if step != 1 {
        v.push(("SLURM_ARRAY_TASK_STEP", step.to_string()));
    }
    v
}

/// Runs `args` unsharded and as the elements of `--array=min-max:step` (each element once),
/// merges, and requires the merged sweep.csv to equal the unsharded one byte for byte.
fn sharded_equals_unsharded(args: &[&str], min: u64, max: u64, step: u64) {
    let dir = tempfile::tempdir().unwrap();
    let with = |extra: &[&str]| strings(&[args, extra, &["--backend", "cpu", "--quiet"]].concat());
    ok(&wsmap(&with(&["-o", "whole"]), dir.path(), &[]));
    for id in (min..=max).step_by(step as usize) {
        ok(&wsmap(
            &with(&["-o", "shards"]),
            dir.path(),
            &element(id, min, max, step),
        ));
    }
    let n = (max - min) / step + 1;
    assert_eq!(
        std::fs::read_dir(dir.path().join("shards"))
            .unwrap()
            .count() as u64,
        n
    );
    ok(&wsmap(
        &strings(&["merge", "shards", "-o", "merged", "--quiet"]),
        dir.path(),
        &[],
    ));
    let a = std::fs::read(dir.path().join("whole/sweep.csv")).unwrap();
    let b = std::fs::read(dir.path().join("merged/sweep.csv")).unwrap();
    assert!(a == b, "merged sweep.csv differs for {args:?}");
}

#[test]
fn seventeen_digit_ranges_merge() {
    // 0.4..=1.2 in 7 points: 0.5333333333333333, 0.6666666666666667, …
    sharded_equals_unsharded(
        &[
            "sweep",
            "--ls",
            "0.4..=1.2",
            "--ls-num",
            "7",
            "--k-num",
            "5",
            "--grid",
            "4",
        ],
        0,
        3,
        1,
    );
    // Lists, 64 Fibonacci directions (their components are 17-digit floats), a stepped array.
    sharded_equals_unsharded(
        &[
            "sweep",
            "--k",
            "800,1000,1300",
            "--ls",
            "0.5,0.6",
            "--dirs",
            "64",
            "--grid",
            "4",
        ],
        0,
        4,
        2,
    );
    // The default ranges (96 × 64 candidates), an array counted from 1.
    sharded_equals_unsharded(&["sweep", "--grid", "2"], 1, 5, 1);
}

#[test]
fn the_readme_job_script_at_a_tiny_grid() {
    let readme =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/README.md")).unwrap();
    let script = readme
        .split("```sh\n")
        .find(|b| b.starts_with("#!/bin/bash\n# sweep.sbatch"))
        .expect("README has the sweep.sbatch block")
        .split("```")
        .next()
        .unwrap();
    let array = script
        .lines()
        .find_map(|l| l.strip_prefix("#SBATCH --array="))
        .expect("an --array line");
    let (min, max) = array.split_once('-').unwrap();
    let (min, max): (u64, u64) = (min.parse().unwrap(), max.parse().unwrap());
    let cmd = script
        .lines()
        .find(|l| l.starts_with("wsmap sweep"))
        .unwrap();
    let mut args: Vec<&str> = cmd.split_whitespace().skip(1).collect();
    let o = args.iter().position(|a| *a == "-o").unwrap();
    args.drain(o..o + 2);
    args.retain(|a| *a != "--quiet");
    args.extend(["--grid", "2"]);
    sharded_equals_unsharded(&args, min, max, 1);
}

#[test]
fn a_resubmitted_element_computes_its_own_shard() {
    let dir = tempfile::tempdir().unwrap();
    let args = strings(&[
        "sweep",
        "--ls",
        "0.4..=1.2",
        "--ls-num",
        "7",
        "--k-num",
        "3",
        "--grid",
        "3",
        "-o",
        "shards",
        "--backend",
        "cpu",
        "--quiet",
    ]);
    // --array=0-6:2 (IDs 0, 2, 4, 6); element 4 failed.
    for id in [0, 2, 6] {
        ok(&wsmap(&args, dir.path(), &element(id, 0, 6, 2)));
    }
    let o = wsmap(&strings(&["merge", "shards", "-o", "m"]), dir.path(), &[]);
    refused(
        &o,
        "shard index 2 = array task ID 4; rerun them with sbatch --array=4 ",
    );
    assert!(!dir.path().join("m").exists());
    // `sbatch --array=4` runs it with ID = MIN = MAX = 4, COUNT = 1.
    ok(&wsmap(&args, dir.path(), &element(4, 4, 4, 1)));
    assert!(dir.path().join("shards/shard-0002-of-0004.json").exists());
    assert_eq!(
        std::fs::read_dir(dir.path().join("shards"))
            .unwrap()
            .count(),
        4
    );
    ok(&wsmap(
        &strings(&["merge", "shards", "-o", "m", "--quiet"]),
        dir.path(),
        &[],
    ));
    // Into an empty folder the lone element is refused (it would be the whole sweep) …
    let o = wsmap(
        &[
            &args[..args.len() - 5],
            &strings(&["-o", "fresh", "--backend", "cpu", "--quiet"]),
        ]
        .concat(),
        dir.path(),
        &element(4, 4, 4, 1),
    );
    refused(&o, "--shard-count");
    assert!(!dir.path().join("fresh").exists());
    // … unless --shard-count says how many shards the sweep has.
    let mut with_count = args.clone();
    with_count[10] = "fresh".into();
    with_count.extend(strings(&["--shard-count", "7"]));
    ok(&wsmap(&with_count, dir.path(), &element(4, 4, 4, 1)));
    assert!(dir.path().join("fresh/shard-0004-of-0007.json").exists());
}

#[test]
fn malformed_or_inconsistent_array_variables_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let args = strings(&[
        "sweep",
        "--k-num",
        "3",
        "--ls-num",
        "2",
        "--grid",
        "2",
        "-o",
        "s",
        "--backend",
        "cpu",
    ]);
    let cases: Vec<(Vec<(&str, String)>, &str)> = vec![
        (
            vec![("SLURM_ARRAY_TASK_ID", "abc".into())],
            "SLURM_ARRAY_TASK_ID=abc",
        ),
        (
            [
                element(3, 0, 7, 1),
                vec![("SLURM_ARRAY_TASK_MIN", "5".into())],
            ]
            .concat(),
            "outside",
        ),
        (
            [
                element(3, 0, 7, 1),
                vec![("SLURM_ARRAY_TASK_COUNT", "3".into())],
            ]
            .concat(),
            "does not match",
        ),
        (
            [
                element(3, 0, 7, 1),
                vec![("SLURM_ARRAY_TASK_STEP", "x".into())],
            ]
            .concat(),
            "SLURM_ARRAY_TASK_STEP=x",
        ),
        (
            vec![("SLURM_ARRAY_TASK_ID", "2".into())],
            "SLURM_ARRAY_TASK_MIN",
        ),
        (vec![("JOB_COMPLETION_INDEX", "1".into())], "--shard-count"),
        (
            [
                element(1, 0, 3, 1),
                vec![("SLURM_CPUS_PER_TASK", "two".into())],
            ]
            .concat(),
            "SLURM_CPUS_PER_TASK=two",
        ),
    ];
    for (env, needle) in cases {
        // Later entries override earlier ones.
        let mut e: Vec<(&str, String)> = Vec::new();
        for (k, v) in env {
            e.retain(|(a, _)| *a != k);
            e.push((k, v));
        }
        refused(&wsmap(&args, dir.path(), &e), needle);
        assert!(!dir.path().join("s").exists(), "{needle}");
    }
}

#[test]
fn shards_of_other_inputs_are_never_overwritten_or_mixed() {
    let dir = tempfile::tempdir().unwrap();
    let run = |fmin: &str, extra: &[&str]| {
        let a = strings(
            &[
                &[
                    "sweep", "--k-num", "4", "--ls-num", "3", "--grid", "3", "--fmin", fmin, "-o",
                    "s",
                ][..],
                extra,
                &[
                    "--backend",
                    "cpu",
                    "--quiet",
                    "--shard-index",
                    "1",
                    "--shard-count",
                    "2",
                ],
            ]
            .concat(),
        );
        wsmap(&a, dir.path(), &[])
    };
    ok(&run("10", &[]));
    let path = dir.path().join("s/shard-0001-of-0002.json");
    let before = std::fs::read(&path).unwrap();
    let o = run("12", &[]);
    refused(&o, "other inputs");
    assert_eq!(
        std::fs::read(&path).unwrap(),
        before,
        "a complete shard was overwritten"
    );
    // --force replaces it; merge then refuses the folder as incomplete, naming shard 0.
    ok(&run("12", &["--force"]));
    assert_ne!(std::fs::read(&path).unwrap(), before);
    let o = wsmap(&strings(&["merge", "s", "-o", "m"]), dir.path(), &[]);
    refused(&o, "shard index 0");
    // A truncated shard is named as unreadable, not taken.
    let text = std::fs::read(&path).unwrap();
    std::fs::write(&path, &text[..text.len() / 2]).unwrap();
    let o = wsmap(&strings(&["merge", "s", "-o", "m"]), dir.path(), &[]);
    refused(&o, "shard-0001-of-0002.json: not a complete wsmap shard");
    assert!(!dir.path().join("m").exists());
}

#[test]
fn summaries_and_shards_say_how_many_threads_ran() {
    let dir = tempfile::tempdir().unwrap();
    let a = strings(&[
        "sweep",
        "--k-num",
        "3",
        "--ls-num",
        "2",
        "--grid",
        "2",
        "-o",
        "s",
        "--backend",
        "cpu",
        "--quiet",
    ]);
    ok(&wsmap(
        &a,
        dir.path(),
        &[("SLURM_CPUS_PER_TASK", "1".into())],
    ));
    let s: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.path().join("s/summary.json")).unwrap()).unwrap();
    assert_eq!(s["threads"], 1);
    let mut a2 = a.clone();
    a2[8] = "t".into();
    ok(&wsmap(
        &a2,
        dir.path(),
        &[
            ("SLURM_CPUS_PER_TASK", "2".into()),
            ("SLURM_ARRAY_TASK_ID", "0".into()),
            ("SLURM_ARRAY_TASK_MIN", "0".into()),
            ("SLURM_ARRAY_TASK_MAX", "1".into()),
            ("SLURM_ARRAY_TASK_COUNT", "2".into()),
        ],
    ));
    let s: serde_json::Value = serde_json::from_slice(
        &std::fs::read(dir.path().join("t/shard-0000-of-0002.json")).unwrap(),
    )
    .unwrap();
    assert_eq!(s["threads"], 2);
    // A merge's summary gives the threads its shards ran on, not the merging process's.
    let mut a3 = a.clone();
    a3[8] = "u".into();
    for id in ["0", "1"] {
        ok(&wsmap(
            &a3,
            dir.path(),
            &[
                ("SLURM_CPUS_PER_TASK", "1".into()),
                ("SLURM_ARRAY_TASK_ID", id.into()),
                ("SLURM_ARRAY_TASK_MIN", "0".into()),
                ("SLURM_ARRAY_TASK_MAX", "1".into()),
                ("SLURM_ARRAY_TASK_COUNT", "2".into()),
            ],
        ));
    }
    ok(&wsmap(
        &strings(&["merge", "u", "-o", "um", "--quiet"]),
        dir.path(),
        &[("RAYON_NUM_THREADS", "2".into())],
    ));
    let s: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.path().join("um/summary.json")).unwrap())
            .unwrap();
    assert_eq!(s["threads"], 1);
}

/// Shards computed two ways (here the lines and the brute force, both f64) are not merged
/// unless asked: the refusal names both shard files and how each was computed; the sweep's own
/// `--merge` refuses the same and `--allow-mixed` merges. A shard whose rows were edited — a
/// value changed (checksum), or a k that is not its candidate's (checksum recomputed) — is
/// refused, named.
#[test]
fn mixed_or_edited_shards_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let sweep = [
        "sweep",
        "--k",
        "500..=1500",
        "--k-num",
        "4",
        "--ls",
        "0.5..=0.9",
        "--ls-num",
        "3",
        "--task",
        "cylinder:r=0.1,top=0.75,bottom=0.85",
        "--grid",
        "6",
        "--backend",
        "cpu",
        "--quiet",
        "-o",
        "shards",
        "--shard-count",
        "2",
    ];
    let run = |extra: &[&str]| wsmap(&strings(&[&sweep[..], extra].concat()), dir.path(), &[]);
    ok(&run(&["--shard-index", "0"]));
    ok(&run(&["--shard-index", "1", "--method", "brute"]));
    let merge = |extra: &[&str]| {
        wsmap(
            &strings(&[&["merge", "shards", "-o", "m", "--quiet"][..], extra].concat()),
            dir.path(),
            &[],
        )
    };
    let err = refused(&merge(&[]), "can differ in the last digits");
    assert!(
        err.contains("cpu f64 lines") && err.contains("cpu f64 brute"),
        "{err}"
    );
    assert!(err.contains("shard-0000-of-0002.json") && err.contains("shard-0001-of-0002.json"));
    let own = |extra: &[&str]| {
        let cmd: Vec<&str> = sweep[..sweep.len() - 2].to_vec();
        wsmap(
            &strings(&[&cmd[..], &["--merge", "m2"], extra].concat()),
            dir.path(),
            &[],
        )
    };
    refused(&own(&[]), "--allow-mixed");
    ok(&own(&["--allow-mixed"]));
    ok(&merge(&["--allow-mixed"]));
    // Edited rows.
    let path = dir.path().join("shards/shard-0001-of-0002.json");
    let original = std::fs::read_to_string(&path).unwrap();
    let mut v: serde_json::Value = serde_json::from_str(&original).unwrap();
    let row = v["rows"][0].as_str().unwrap().to_string();
    let mut fields: Vec<&str> = row.split(',').collect();
    fields[3] = "999";
    v["rows"][0] = fields.join(",").into();
    std::fs::write(&path, v.to_string()).unwrap();
    let err = refused(&merge(&["--allow-mixed", "--force"]), "checksum");
    assert!(err.contains("shard-0001-of-0002.json"), "{err}");
    // A k that is not the candidate's, with the checksum made to fit.
    let mut v: serde_json::Value = serde_json::from_str(&original).unwrap();
    let row = v["rows"][0].as_str().unwrap().to_string();
    let mut fields: Vec<&str> = row.split(',').collect();
    fields[0] = "777";
    v["rows"][0] = fields.join(",").into();
    let rows: Vec<String> = v["rows"]
        .as_array()
        .unwrap()
        .iter()
        .map(|r| r.as_str().unwrap().to_string())
        .collect();
    v["rows_checksum"] = wsmap::sweep::shard::rows_checksum(&rows).into();
    std::fs::write(&path, v.to_string()).unwrap();
    refused(&merge(&["--allow-mixed", "--force"]), "is not candidate");
}
