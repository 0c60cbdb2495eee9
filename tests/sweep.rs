//! `wsmap sweep` / `wsmap merge`: rows equal per-candidate evaluation, sharded + merged equals
//! unsharded byte for byte, the optimum obeys the rule, GPU and CPU agree, shards from other
//! inputs are refused, reruns skip complete shards.

mod common;

use common::ok;
use std::path::Path;
use std::process::Output;
use wsmap::backend::cpu::CpuBackend;
use wsmap::model::{Design, Mechanism, Requirements};
use wsmap::physics::{evaluate, Directions};
use wsmap::sweep::rows::{optimum, Row, SWEEP_HEADER};

fn wsmap(args: &[&str], dir: &Path, env: &[(&str, &str)]) -> Output {
    common::wsmap_env(args, dir, env)
}

fn rows(path: &Path) -> Vec<Row> {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    assert_eq!(lines.next().unwrap(), SWEEP_HEADER);
    lines.map(|l| Row::from_csv(l).unwrap()).collect()
}

const POINTS: &str =
    "x,y,z\n0,0,0.8\n0.1,0,0.8\n0.05,-0.1,0.85\n-0.1,0.1,0.75\n0,0,0.9\n0.15,0.05,0.82\n";

#[test]
fn sweep_rows_equal_per_candidate_evaluation() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("pts.csv"), POINTS).unwrap();
    let o = wsmap(
        &[
            "sweep",
            "--k",
            "800,1300,2000",
            "--ls",
            "0.5,0.6,0.8",
            "--task",
            "points:pts.csv",
            "--backend",
            "cpu",
            "--min-height",
            "0",
            "-o",
            "out",
            "--quiet",
        ],
        dir.path(),
        &[],
    );
    ok(&o);
    let rows = rows(&dir.path().join("out/sweep.csv"));
    assert_eq!(rows.len(), 9);
    let pts = wsmap::io::points::parse_points(POINTS.as_bytes(), "pts").unwrap();
    let (mech, req) = (Mechanism::default(), Requirements::default());
    for (c, r) in rows.iter().enumerate() {
        // Order: L_s outer, k inner.
        assert_eq!(
            (r.k, r.ls),
            ([800.0, 1300.0, 2000.0][c % 3], [0.5, 0.6, 0.8][c / 3])
        );
        let d = Design { k: r.k, ls: r.ls };
        let e: Vec<_> = pts
            .iter()
            .map(|p| evaluate(&mech, &d, &req, &Directions::Exact, p))
            .collect();
        let t_min = e.iter().map(|e| e.t_min).fold(f64::INFINITY, f64::min);
        let t_max = e.iter().map(|e| e.t_max).fold(f64::NEG_INFINITY, f64::max);
        let a_min = e.iter().map(|e| e.accel_max).fold(f64::INFINITY, f64::min);
        assert_eq!(
            (r.t_min, r.t_max, r.accel_min),
            (t_min, t_max, a_min),
            "candidate {c}"
        );
        let at = e.iter().position(|e| e.t_min == t_min).unwrap();
        assert_eq!(r.at[0], pts[at]);
        assert_eq!(r.task_reachable, e.iter().all(|e| e.reachable));
        assert_eq!(r.feasible, r.task_reachable && t_min >= req.fmin);
        assert_eq!(
            r.n_feasible as usize,
            e.iter().filter(|e| e.feasible).count()
        );
        let (zmin, zmax) = (0.75, 0.9);
        assert!((r.task_height - (zmax - zmin)).abs() < 1e-15);
    }
}

#[test]
fn sharded_and_merged_equals_unsharded_byte_for_byte() {
    let dir = tempfile::tempdir().unwrap();
    let base = [
        "sweep",
        "--k",
        "600..=3000",
        "--k-num",
        "7",
        "--ls",
        "0.5..=1.0",
        "--ls-num",
        "5",
        "--task",
        "cylinder:r=0.12,top=0.75,bottom=0.85",
        "--grid",
        "10",
        "--backend",
        "cpu",
        "--quiet",
    ];
    let with = |extra: &[&str]| -> Vec<String> {
        base.iter().chain(extra).map(|s| s.to_string()).collect()
    };
    let run = |extra: &[&str], env: &[(&str, &str)]| {
        let a = with(extra);
        let a: Vec<&str> = a.iter().map(|s| s.as_str()).collect();
        wsmap(&a, dir.path(), env)
    };
    ok(&run(&["-o", "whole"], &[]));
    for i in 0..3 {
        ok(&run(
            &[
                "-o",
                "shards",
                "--shard-index",
                &i.to_string(),
                "--shard-count",
                "3",
            ],
            &[],
        ));
    }
    assert!(dir.path().join("shards/shard-0002-of-0003.json").exists());
    // A rerun skips a complete shard (Slurm variables pick the shard).
    let o = run(
        &["-o", "shards"],
        &[
            ("SLURM_ARRAY_TASK_ID", "1"),
            ("SLURM_ARRAY_TASK_MIN", "0"),
            ("SLURM_ARRAY_TASK_MAX", "2"),
            ("SLURM_ARRAY_TASK_COUNT", "3"),
        ],
    );
    ok(&o);
    let o = wsmap(
        &["merge", "shards", "-o", "merged", "--quiet"],
        dir.path(),
        &[],
    );
    ok(&o);
    let a = std::fs::read(dir.path().join("whole/sweep.csv")).unwrap();
    let b = std::fs::read(dir.path().join("merged/sweep.csv")).unwrap();
    assert_eq!(a, b, "merged sweep.csv differs from the unsharded one");
    for f in ["t_min.png", "t_max.png", "pareto.png", "summary.json"] {
        assert!(dir.path().join("merged").join(f).exists(), "{f}");
    }
    let sa: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.path().join("whole/summary.json")).unwrap())
            .unwrap();
    let sb: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.path().join("merged/summary.json")).unwrap())
            .unwrap();
    for k in [
        "optimum",
        "pareto_front",
        "fingerprint",
        "inputs",
        "feasible",
    ] {
        assert_eq!(sa[k], sb[k], "{k}");
    }
    // A shard of a different sweep in the same folder is refused when written (without
    // --force) and, forced in, when merged.
    let other = [
        "-o",
        "shards",
        "--shard-index",
        "0",
        "--shard-count",
        "2",
        "--fmin",
        "12",
    ];
    let o = run(&other, &[]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("other inputs"));
    ok(&run(&[&other[..], &["--force"]].concat(), &[]));
    let o = wsmap(&["merge", "shards", "-o", "merged2"], dir.path(), &[]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("other inputs"));
    assert!(!dir.path().join("merged2").exists());
}

#[test]
fn the_optimum_obeys_the_rule() {
    let dir = tempfile::tempdir().unwrap();
    let o = wsmap(
        &[
            "sweep",
            "--k",
            "500..=3000",
            "--k-num",
            "11",
            "--ls",
            "0.45..=1.2",
            "--ls-num",
            "11",
            "--task",
            "cylinder:r=0.15,top=0.75,bottom=0.85",
            "--grid",
            "12",
            "--min-height",
            "0.05",
            "--backend",
            "cpu",
            "--quiet",
            "--json",
            "-o",
            "o",
        ],
        dir.path(),
        &[],
    );
    ok(&o);
    let s: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let rows = rows(&dir.path().join("o/sweep.csv"));
    let i = optimum(&rows, 0.05).expect("a feasible design exists");
    assert_eq!(s["optimum"]["candidate"]["index"], i);
    for (j, r) in rows.iter().enumerate() {
        if r.feasible && r.task_height >= 0.05 {
            assert!(rows[i].t_max <= r.t_max, "candidate {j} has lower T_max");
        }
    }
    assert!(rows[i].t_min >= 10.0 && rows[i].task_reachable);
    // Raising the acceleration to an impossible level leaves no design, and says why.
    let o = wsmap(
        &[
            "sweep",
            "--k",
            "500..=3000",
            "--k-num",
            "4",
            "--ls",
            "0.5..=1.2",
            "--ls-num",
            "4",
            "--accel",
            "50g",
            "--task",
            "cylinder:r=0.15,top=0.75,bottom=0.85",
            "--grid",
            "8",
            "--backend",
            "cpu",
            "--json",
            "-o",
            "none",
        ],
        dir.path(),
        &[],
    );
    ok(&o);
    let s: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert!(s["optimum"].is_null());
    let d = &s["no_feasible_design"];
    assert_eq!(d["candidates"], 16);
    assert!(
        d["t_min_below_fmin"].as_u64().unwrap() + d["task_not_reachable"].as_u64().unwrap() >= 16,
        "{d}"
    );
    assert!(String::from_utf8_lossy(&o.stderr).contains("no candidate meets the rule"));
}

#[test]
fn gpu_and_cpu_sweeps_agree() {
    let Some(mut gpu) = common::gpu_or_skip("the sweep, GPU against CPU") else {
        return;
    };
    use clap::Parser;
    let cli = wsmap::cli::Cli::parse_from([
        "wsmap",
        "sweep",
        "--k",
        "300..=5000",
        "--k-num",
        "12",
        "--ls",
        "0.3..=1.4",
        "--ls-num",
        "10",
        "--grid",
        "16",
    ]);
    let Some(wsmap::cli::Command::Sweep(args)) = cli.command else {
        panic!("not a sweep")
    };
    let plan = args.plan().unwrap().plan;
    let pb = indicatif::ProgressBar::hidden();
    let c =
        wsmap::sweep::evaluate(&plan, &mut CpuBackend::new(), 0, plan.n_candidates(), &pb).unwrap();
    let g = wsmap::sweep::evaluate(&plan, &mut gpu, 0, plan.n_candidates(), &pb).unwrap();
    let close = |a: f64, b: f64| (a - b).abs() <= (1e-4 * b.abs()).max(1e-3) + 4e-6 * 6000.0 * 3.0;
    for (a, b) in g.iter().zip(&c) {
        assert!(
            close(a.t_min, b.t_min) && close(a.t_max, b.t_max),
            "{a:?} vs {b:?}"
        );
        assert_eq!(a.n_points, b.n_points);
        assert!(a.n_reachable.abs_diff(b.n_reachable) <= 2, "{a:?} vs {b:?}");
        if a.feasible != b.feasible {
            assert!(
                (b.t_min - 10.0).abs() < 1e-2,
                "feasibility differs away from the threshold: {a:?} vs {b:?}"
            );
        }
    }
}

#[test]
fn bad_sweep_input_is_one_line_and_exit_2() {
    let dir = tempfile::tempdir().unwrap();
    for args in [
        &["sweep", "--k", "1..=2", "--k-num", "3", "--k-step", "0.5"][..],
        &["sweep", "--k", "2..=1", "--k-num", "3"],
        &["sweep", "--task", "cone:r=1"],
        &["sweep", "--task", "cylinder:r=0.1,top=0.9"],
        &["sweep", "--shard-index", "3", "--shard-count", "2"],
        &["merge", "nowhere"],
    ] {
        let o = wsmap(args, dir.path(), &[]);
        assert_eq!(o.status.code(), Some(2), "{args:?}");
        assert_eq!(
            String::from_utf8_lossy(&o.stderr).lines().count(),
            1,
            "{args:?}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
    }
}

/// `--refine` around an optimum at the edge of the requested range stays inside it, and
/// `--quiet` silences the sweep's closing messages (they go through one place that knows it).
#[test]
fn refine_stays_in_range_and_quiet_is_quiet() {
    let dir = tempfile::tempdir().unwrap();
    let args = [
        "sweep",
        "--task",
        "cylinder:r=0.15,top=0.75,bottom=0.85",
        "--k",
        "1000..=2000",
        "--k-num",
        "5",
        "--ls",
        "0.5..=0.9",
        "--ls-num",
        "5",
        "--min-height",
        "0.05",
        "--refine",
        "--backend",
        "cpu",
        "-o",
        "r",
        "--quiet",
    ];
    let o = wsmap(&args, dir.path(), &[]);
    ok(&o);
    assert!(
        o.stderr.is_empty(),
        "--quiet printed: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    let v: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.path().join("r/summary.json")).unwrap()).unwrap();
    assert_eq!(
        v["optimum"]["candidate"]["k"], 1000.0,
        "the optimum sits at the range's lower end"
    );
    let r = &v["refined"];
    let (k0, k1) = (
        r["k_range"][0].as_f64().unwrap(),
        r["k_range"][1].as_f64().unwrap(),
    );
    let (l0, l1) = (
        r["ls_range"][0].as_f64().unwrap(),
        r["ls_range"][1].as_f64().unwrap(),
    );
    assert!(
        k0 >= 1000.0 && k1 <= 2000.0 && l0 >= 0.5 && l1 <= 0.9,
        "{r}"
    );
    let k = r["optimum"]["k"].as_f64().unwrap();
    assert!((1000.0..=2000.0).contains(&k), "refined k = {k}");
    // Without --quiet the optimum is reported.
    let mut loud: Vec<&str> = args.to_vec();
    loud.pop();
    loud[17] = "r2";
    let o = wsmap(&loud, dir.path(), &[]);
    ok(&o);
    assert!(String::from_utf8_lossy(&o.stderr).contains("design rule optimum"));
}

/// The exact optimum outside the requested k range is said on stderr, even with `--quiet`, in
/// numbers of at most 7 significant digits (files keep full precision); inside the range the
/// line is plain.
#[test]
fn out_of_range_optimum_is_said_in_readable_numbers() {
    let dir = tempfile::tempdir().unwrap();
    let run = |k: &str, extra: &[&str]| {
        let mut args = vec![
            "sweep",
            "--task",
            "cylinder:r=0.17,top=0.75,bottom=0.9",
            "--k",
            k,
            "--ls",
            "0.7",
            "--grid",
            "8",
            "--min-height",
            "0.05",
            "--backend",
            "cpu",
            "--force",
            "-o",
            "o",
        ];
        args.extend_from_slice(extra);
        let o = wsmap(&args, dir.path(), &[]);
        ok(&o);
        String::from_utf8_lossy(&o.stderr).into_owned()
    };
    let long_number = |s: &str| {
        s.split(|c: char| !(c.is_ascii_digit() || c == '.'))
            .any(|w| w.chars().filter(|c| c.is_ascii_digit()).count() > 7)
    };
    let below = run("500..=1000", &["--quiet"]);
    assert!(
        below.contains("k = 1130.789 N/m")
            && below.contains(
                "outside the requested k range 500–1000 N/m: no spring in that range meets the requirements"
            ),
        "{below}"
    );
    assert!(!long_number(&below), "{below}");
    let curve = std::fs::read_to_string(dir.path().join("o/design_curve.csv")).unwrap();
    assert!(curve.contains("1130.789496815"), "{curve}");
    let above = run("1200..=3000", &[]);
    assert!(
        above.contains(
            "below the requested k range 1200–3000 N/m: its softest spring 1200 N/m also works"
        ),
        "{above}"
    );
    assert!(!long_number(&above), "{above}");
    let inside = run("1000..=1200", &[]);
    assert!(
        inside.contains("exact optimum") && !inside.contains("requested k range"),
        "{inside}"
    );
}

/// With 12 sampled directions the worst point for k_min lies on the bottom rim between the
/// task points of an 8-point grid: k = 1119.1 N/m meets the rule at every task point but not
/// between them (continuous k_min = 1119.2209 N/m). The summary's notes and stderr say so.
#[test]
fn a_grid_optimum_below_the_continuous_k_min_is_named() {
    let dir = tempfile::tempdir().unwrap();
    let args = [
        "sweep",
        "--task",
        "cylinder:r=0.17,top=0.75,bottom=0.9",
        "--k",
        "1119.1,1119.15,1200",
        "--ls",
        "0.7",
        "--grid",
        "8",
        "--dirs",
        "12",
        "--min-height",
        "0.05",
        "--backend",
        "cpu",
        "--quiet",
        "-o",
        "o",
    ];
    let o = wsmap(&args, dir.path(), &[]);
    ok(&o);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("the grid optimum k = 1119.1 N/m at L_s = 0.7 m lies below the continuous k_min = 1119.221 N/m"),
        "{err}"
    );
    let v: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.path().join("o/summary.json")).unwrap()).unwrap();
    assert_eq!(v["optimum"]["candidate"]["k"], 1119.1);
    let notes = v["notes"].as_array().unwrap();
    assert!(notes.iter().any(|n| n
        .as_str()
        .unwrap()
        .contains("infeasible on the continuous task")));
    let c = &v["optimum_exact"];
    assert!(
        (c["k"].as_f64().unwrap() - 1119.220922078157).abs() < 1e-6,
        "{c}"
    );
}

/// Where only k > 0 bounds the design (no acceleration asked, a tiny f_min), the exact optimum
/// is said as k → 0, not "k = 0 N/m".
#[test]
fn an_optimum_at_k_zero_is_said_as_a_limit() {
    let dir = tempfile::tempdir().unwrap();
    let args = [
        "sweep",
        "--k",
        "200..=600",
        "--k-num",
        "3",
        "--ls",
        "0.7",
        "--task",
        "cylinder:r=0.02,top=0.75,bottom=0.76",
        "--grid",
        "4",
        "--min-height",
        "0.001",
        "--accel",
        "0",
        "--fmin",
        "0.001",
        "--backend",
        "cpu",
        "-o",
        "o",
    ];
    let o = wsmap(&args, dir.path(), &[]);
    ok(&o);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("k → 0 (any k > 0 works"), "{err}");
    assert!(!err.contains("k = 0 N/m"), "{err}");
}
