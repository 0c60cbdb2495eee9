//! `wsmap sweep` over a design space (mechanism and requirement parameters with several
//! values): every row equals its single-value run and the per-candidate reference, shards of
//! the whole space merge byte for byte, the GPU agrees with the CPU, the front over the space
//! is non-dominated, the `[sweep]` table's axes equal the flags', bad axes are refused.

mod common;

use common::{ok, refused};
use std::path::Path;
use wsmap::model::{Accel, Design, Mechanism, Requirements};
use wsmap::physics::{evaluate, Directions};
use wsmap::sweep::rows::{Row, SWEEP_HEADER};

const POINTS: &str =
    "x,y,z\n0,0,0.8\n0.1,0,0.8\n0.05,-0.1,0.85\n-0.1,0.1,0.75\n0,0,0.9\n0.15,0.05,0.82\n";

/// The base of every sweep here: three k, three L_s, the task's six points.
const BASE: &[&str] = &[
    "sweep",
    "--k",
    "800,1300,2000",
    "--ls",
    "0.5,0.6,0.8",
    "--task",
    "points:pts.csv",
    "--min-height",
    "0",
    "--quiet",
];

/// The three axes: base radius (outermost), mass, then the required acceleration.
const AXES: &[&str] = &[
    "--base-radius",
    "0.26,0.31,0.36",
    "--mass",
    "0.4,0.8",
    "--accel",
    "3g,5g",
];

fn run(dir: &Path, extra: &[&str], out: &str) {
    let mut a = BASE.to_vec();
    a.extend_from_slice(extra);
    a.extend_from_slice(&["-o", out]);
    ok(&common::wsmap(&a, dir));
}

/// sweep.csv's header and rows as text, the rows split into the axes' values and the rest.
fn table(path: &Path) -> (String, Vec<(Vec<f64>, String)>) {
    let text = std::fs::read_to_string(path).unwrap();
    let header = text.lines().next().unwrap();
    let n_axes = header.split(',').count() - SWEEP_HEADER.split(',').count();
    table_of(path, n_axes)
}

/// [`table`] for a sweep.csv with `n_axes` leading axis columns.
fn table_of(path: &Path, n_axes: usize) -> (String, Vec<(Vec<f64>, String)>) {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let header = lines.next().unwrap().to_string();
    let rows = lines
        .map(|l| {
            let mut parts = l.splitn(n_axes + 1, ',');
            let axes = (0..n_axes)
                .map(|_| parts.next().unwrap().parse().unwrap())
                .collect();
            (axes, parts.next().unwrap().to_string())
        })
        .collect();
    (header, rows)
}

fn setup() -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("pts.csv"), POINTS).unwrap();
    dir
}

#[test]
fn every_row_equals_its_single_value_run_and_the_reference() {
    let dir = setup();
    run(
        dir.path(),
        &[AXES, &["--fmax", "400", "--backend", "cpu"]].concat(),
        "space",
    );
    let (header, rows) = table(&dir.path().join("space/sweep.csv"));
    assert_eq!(header, format!("base_radius,mass,accel,{SWEEP_HEADER}"));
    assert_eq!(rows.len(), 3 * 2 * 2 * 9);
    let pts = wsmap::io::points::parse_points(POINTS.as_bytes(), "pts").unwrap();
    let mut g = 0;
    for r in ["0.26", "0.31", "0.36"] {
        for m in ["0.4", "0.8"] {
            for a in ["3g", "5g"] {
                let out = format!("one_{g}");
                let flags = [
                    "--base-radius",
                    r,
                    "--mass",
                    m,
                    "--accel",
                    a,
                    "--fmax",
                    "400",
                ];
                run(
                    dir.path(),
                    &[&flags[..], &["--backend", "cpu"]].concat(),
                    &out,
                );
                let (h, single) = table(&dir.path().join(&out).join("sweep.csv"));
                assert_eq!(h, SWEEP_HEADER, "a single value is no axis");
                let accel: Accel = a.parse().unwrap();
                let (r, m): (f64, f64) = (r.parse().unwrap(), m.parse().unwrap());
                let mech = Mechanism {
                    base_radius: r,
                    mass: m,
                    ..Default::default()
                };
                let req = Requirements {
                    accel,
                    fmax: Some(400.0),
                    ..Default::default()
                };
                for (c, (axes, line)) in rows[g * 9..(g + 1) * 9].iter().enumerate() {
                    assert_eq!(axes, &vec![r, m, accel.value], "row {} of geometry {g}", c);
                    assert_eq!(line, &single[c].1, "geometry {g}, candidate {c}");
                    // The per-candidate reference: the f64 evaluation at each task point.
                    let row = Row::from_csv(line).unwrap();
                    let d = Design {
                        k: row.k,
                        ls: row.ls,
                    };
                    let e: Vec<_> = pts
                        .iter()
                        .map(|p| evaluate(&mech, &d, &req, &Directions::Exact, p))
                        .collect();
                    let t_min = e.iter().map(|e| e.t_min).fold(f64::INFINITY, f64::min);
                    let t_max = e.iter().map(|e| e.t_max).fold(f64::NEG_INFINITY, f64::max);
                    let a_min = e.iter().map(|e| e.accel_max).fold(f64::INFINITY, f64::min);
                    for (x, y) in [
                        (row.t_min, t_min),
                        (row.t_max, t_max),
                        (row.accel_min, a_min),
                    ] {
                        assert!((x - y).abs() <= 1e-12 * y.abs().max(1.0), "{x} vs {y}");
                    }
                    assert_eq!(row.task_reachable, e.iter().all(|e| e.reachable));
                }
                g += 1;
            }
        }
    }
    // design_curve.csv: one row per (geometry, L_s), the geometry's values first.
    let curve = std::fs::read_to_string(dir.path().join("space/design_curve.csv")).unwrap();
    let mut lines = curve.lines();
    assert!(lines
        .next()
        .unwrap()
        .starts_with("base_radius,mass,accel,ls,k_min,"));
    assert_eq!(lines.count(), 12 * 3);
    // summary.json lists the axes; the optimum and the exact optimum name their geometry.
    let s: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.path().join("space/summary.json")).unwrap())
            .unwrap();
    let axes = s["inputs"]["axes"].as_array().unwrap();
    let names: Vec<&str> = axes.iter().map(|a| a["name"].as_str().unwrap()).collect();
    assert_eq!(names, ["base_radius", "mass", "accel"]);
    let o = &s["optimum"]["candidate"];
    let i = o["index"].as_u64().unwrap() as usize;
    assert_eq!(o["geometry"]["mass"].as_f64().unwrap(), rows[i].0[1]);
    assert!(
        s["optimum_exact"]["geometry"].is_object(),
        "{}",
        s["optimum_exact"]
    );
    for f in [
        "k_min_base_radius.png",
        "k_min_mass.png",
        "k_min_accel.png",
        "pareto.png",
    ] {
        assert!(dir.path().join("space").join(f).exists(), "{f}");
    }
}

/// The front over the space is what brute force says: no feasible candidate dominates one of
/// it in (T_max, task height, mass, base radius, required acceleration as a benefit), and every
/// feasible candidate off it is dominated by one.
#[test]
fn the_front_over_the_space_is_non_dominated() {
    let dir = setup();
    run(dir.path(), &[AXES, &["--backend", "cpu"]].concat(), "space");
    let (_, rows) = table(&dir.path().join("space/sweep.csv"));
    let s: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.path().join("space/summary.json")).unwrap())
            .unwrap();
    let front: Vec<usize> = s["pareto_front"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| c["index"].as_u64().unwrap() as usize)
        .collect();
    let key = |i: usize| {
        let r = Row::from_csv(&rows[i].1).unwrap();
        let a = &rows[i].0;
        (r.feasible, vec![r.t_max, -r.task_height, a[0], a[1], -a[2]])
    };
    let dominates = |a: &[f64], b: &[f64]| a.iter().zip(b).all(|(x, y)| x <= y) && a != b;
    let feasible: Vec<usize> = (0..rows.len()).filter(|&i| key(i).0).collect();
    assert!(feasible.len() > 10, "{} feasible", feasible.len());
    for &i in &feasible {
        let dominated = feasible.iter().any(|&j| dominates(&key(j).1, &key(i).1));
        assert_eq!(front.contains(&i), !dominated, "candidate {i}");
    }
}

/// Shards split the whole space (their blocks cross geometries) and merge into the unsharded
/// files byte for byte.
#[test]
fn a_multi_axis_sweep_shards_and_merges_byte_for_byte() {
    let dir = setup();
    let cpu = ["--backend", "cpu"];
    run(dir.path(), &[AXES, &cpu].concat(), "whole");
    for i in ["0", "1", "2", "3", "4"] {
        let shard = ["--shard-index", i, "--shard-count", "5"];
        run(dir.path(), &[AXES, &cpu, &shard].concat(), "shards");
    }
    ok(&common::wsmap(
        &["merge", "shards", "-o", "merged", "--quiet"],
        dir.path(),
    ));
    let files = |d: &str| {
        let mut v: Vec<String> = std::fs::read_dir(dir.path().join(d))
            .unwrap()
            .map(|e| e.unwrap().file_name().into_string().unwrap())
            .collect();
        v.sort();
        v
    };
    assert_eq!(files("whole"), files("merged"));
    for f in files("whole").iter().filter(|f| *f != "summary.json") {
        let a = std::fs::read(dir.path().join("whole").join(f)).unwrap();
        let b = std::fs::read(dir.path().join("merged").join(f)).unwrap();
        assert!(a == b, "{f}: merged differs from whole");
    }
}

/// The `[sweep]` table's axes are the flags' (a file's range with its count included).
#[test]
fn the_config_files_axes_equal_the_flags() {
    let dir = setup();
    std::fs::write(
        dir.path().join("space.toml"),
        "[sweep]\nbase_radius = \"0.26,0.31,0.36\"\nmass = \"0.4..=0.8\"\nmass_num = 2\n\
            accel = \"3g,5g\"\n",
    )
    .unwrap();
    run(dir.path(), &[AXES, &["--backend", "cpu"]].concat(), "flags");
    run(
        dir.path(),
        &["--config", "space.toml", "--backend", "cpu"],
        "file",
    );
    let read = |d: &str| std::fs::read(dir.path().join(d).join("sweep.csv")).unwrap();
    assert!(read("flags") == read("file"));
    std::fs::write(
        dir.path().join("typo.toml"),
        "[sweep]\nbase_radus = \"0.3\"\n",
    )
    .unwrap();
    refused(
        &common::wsmap(&["sweep", "--config", "typo.toml"], dir.path()),
        "base_radus",
    );
}

/// The GPU computes the geometries in batches (one pose-terms and one reduction dispatch per
/// candidate group for all of them): every row equals that geometry's own GPU sweep byte for
/// byte, and the CPU's within f32.
#[test]
fn the_gpu_agrees_with_the_cpu_over_the_space() {
    if common::gpu_or_skip("a design-space sweep on the GPU").is_none() {
        return;
    }
    let dir = setup();
    run(dir.path(), &[AXES, &["--backend", "cpu"]].concat(), "cpu");
    run(dir.path(), &[AXES, &["--backend", "gpu"]].concat(), "gpu");
    let (_, batched) = table(&dir.path().join("gpu/sweep.csv"));
    let one = [
        "--base-radius",
        "0.31",
        "--mass",
        "0.8",
        "--accel",
        "5g",
        "--backend",
        "gpu",
    ];
    run(dir.path(), &one, "gpu_one");
    let (_, single) = table(&dir.path().join("gpu_one/sweep.csv"));
    // Geometry (0.31, 0.8, 5g) is the fourth of the second base radius: index 1·4 + 1·2 + 1.
    let g = 7;
    for (c, s) in single.iter().enumerate() {
        assert_eq!(
            batched[g * 9 + c].1,
            s.1,
            "candidate {c}: batched differs from alone"
        );
    }
    let (hc, c) = table(&dir.path().join("cpu/sweep.csv"));
    let (hg, g) = table(&dir.path().join("gpu/sweep.csv"));
    assert_eq!(hc, hg);
    let close = |a: f64, b: f64| (a - b).abs() <= (1e-4 * b.abs()).max(1e-3) + 4e-6 * 2000.0 * 3.0;
    for ((ac, lc), (ag, lg)) in c.iter().zip(&g) {
        assert_eq!(ac, ag);
        let (a, b) = (Row::from_csv(lg).unwrap(), Row::from_csv(lc).unwrap());
        assert!(
            close(a.t_min, b.t_min) && close(a.t_max, b.t_max),
            "{a:?} vs {b:?}"
        );
        if a.feasible != b.feasible {
            assert!((b.t_min - 10.0).abs() < 1e-2, "{a:?} vs {b:?}");
        }
    }
}

#[test]
fn bad_axes_are_one_line_and_nothing_is_written() {
    let dir = setup();
    for (flags, needle) in [
        (&["--mass", "0.4,0.4"][..], "--mass"),
        (&["--mass", "0.8..=0.4", "--mass-num", "3"], "--mass"),
        (&["--mass", "0.4..=0.8"], "--mass-num"),
        (&["--mass-num", "3"], "--mass-num"),
        (&["--base-radius", "0.3,inf"], "--base-radius"),
        (&["--accel", "3g,fast"], "--accel"),
        (&["--anchor-scale", "1,2"], "--anchor-scale"),
        (&["--fmin", "10,300", "--fmax", "200"], "fmax"),
        (
            &[
                "--mass",
                "0.1..=1",
                "--mass-num",
                "400",
                "--gravity",
                "1..=10",
                "--gravity-num",
                "400",
            ],
            "160000 geometries",
        ),
    ] {
        let mut a = BASE.to_vec();
        a.extend_from_slice(flags);
        a.extend_from_slice(&["-o", "bad"]);
        refused(&common::wsmap(&a, dir.path()), needle);
        assert!(!dir.path().join("bad").exists(), "{flags:?} wrote output");
    }
    // A scale for the built-in robot's winch points, and the platform radius of a file.
    let leg4 = concat!(env!("CARGO_MANIFEST_DIR"), "/examples/leg4.toml");
    refused(
        &common::wsmap(
            &[
                "sweep",
                "--config",
                leg4,
                "--base-radius",
                "0.3,0.4",
                "-o",
                "bad",
            ],
            dir.path(),
        ),
        "--anchor-scale",
    );
}

/// A robot with more cables than three (examples/leg4.toml: the zonotope pipeline) over a
/// space of its anchors' scale and the platform's mass: every row equals its single-value run
/// (the anchors scaled about the base centre as `--anchor-scale` with one value scales them),
/// the optimum names its geometry, and shards merge byte for byte.
#[test]
fn a_cable_robots_space_equals_its_single_value_runs() {
    let dir = setup();
    let leg4 = concat!(env!("CARGO_MANIFEST_DIR"), "/examples/leg4.toml");
    let base = [
        "sweep",
        "--config",
        leg4,
        "--task",
        "cylinder:r=0.1,top=0.75,bottom=0.85",
        "--accel",
        "1g",
        "--fmax",
        "200",
        "--min-height",
        "0.05",
        "--k",
        "200..=6000",
        "--k-num",
        "12",
        "--ls",
        "0.4..=1.2",
        "--ls-num",
        "7",
        "--grid",
        "8",
        "--backend",
        "cpu",
        "--quiet",
    ];
    let go = |extra: &[&str], out: &str| {
        let mut a = base.to_vec();
        a.extend_from_slice(extra);
        a.extend_from_slice(&["-o", out]);
        ok(&common::wsmap(&a, dir.path()));
    };
    go(&["--mass", "0.4,0.6", "--anchor-scale", "0.9,1.2"], "space");
    let (header, rows) = table_of(&dir.path().join("space/sweep.csv"), 2);
    assert!(header.starts_with("mass,anchor_scale,k,ls,"), "{header}");
    let per = 12 * 7;
    assert_eq!(rows.len(), 4 * per);
    let mut g = 0;
    for m in ["0.4", "0.6"] {
        for s in ["0.9", "1.2"] {
            let out = format!("one_{g}");
            go(&["--mass", m, "--anchor-scale", s], &out);
            let (_, single) = table_of(&dir.path().join(&out).join("sweep.csv"), 0);
            for (c, (axes, line)) in rows[g * per..(g + 1) * per].iter().enumerate() {
                assert_eq!(axes, &vec![m.parse::<f64>().unwrap(), s.parse().unwrap()]);
                assert_eq!(line, &single[c].1, "geometry {g}, candidate {c}");
            }
            g += 1;
        }
    }
    let s: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.path().join("space/summary.json")).unwrap())
            .unwrap();
    assert!(
        s["optimum_exact"]["geometry"].is_object(),
        "{}",
        s["optimum_exact"]
    );
    assert_eq!(s["inputs"]["axes"].as_array().unwrap().len(), 2);
    for i in ["0", "1", "2"] {
        let shard = ["--shard-index", i, "--shard-count", "3"];
        go(
            &[
                &["--mass", "0.4,0.6", "--anchor-scale", "0.9,1.2"][..],
                &shard,
            ]
            .concat(),
            "shards",
        );
    }
    ok(&common::wsmap(
        &["merge", "shards", "-o", "merged", "--quiet"],
        dir.path(),
    ));
    for f in [
        "sweep.csv",
        "design_curve.csv",
        "accel_min.png",
        "k_min_mass.png",
    ] {
        let a = std::fs::read(dir.path().join("space").join(f)).unwrap();
        let b = std::fs::read(dir.path().join("merged").join(f)).unwrap();
        assert!(a == b, "{f}: merged differs from whole");
    }
}
